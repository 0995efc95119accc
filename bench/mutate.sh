#!/bin/sh
# Whether the test suite catches small wrong changes to the bounds, the exact solver and
# the fill: each mutation below is applied alone to a copy of the tree at HEAD (a git
# worktree, so the working tree is never touched), the copy is rebuilt and CTest runs
# the whole suite, as tests/run does. A mutation is caught when some test fails. Prints
# one line a mutation and exits 1 if any went uncaught (or could not be applied: its
# text is no longer in the file). From the repository root:
#   bench/mutate.sh [NAME...]        all mutations, or those named
# About a minute a mutation on 2 cores (one file rebuilt, the suite run); docs/testing.md
# lists them and what caught each.
set -eu
cd "$(dirname "$0")/.."
root=$(pwd)
work=${GEOB_MUTATE_DIR:-$root/build-mutate}
tree=$work/tree
build=$work/build
jobs=$(nproc 2>/dev/null || echo 2)

# name ~ file ~ text as it is ~ text mutated ~ what it breaks
mutations=$(cat <<'EOF'
rim_term_2pc~src/bounds/bounds.c~    return best;\n}\n\ndouble bounds_rim_term~    return best * 1.02;\n}\n\ndouble bounds_rim_term~the tight lower bound's rim term of a pair 2 % too large
rim_reach_gap~src/bounds/bounds.c~double c = lb[e] + mesh_rim_gap(mesh, t, e, f);~double c = lb[e] + 1.02 * mesh_rim_gap(mesh, t, e, f);~the gap between rim edges 2 % too long in a field's reach
rim_lower_half~src/bounds/bounds.c~fmax(0.0, 0.5 * (scale * (du + dv) - t->len[e]))~fmax(0.0, 0.5 * (scale * (du + dv) - 0.9 * t->len[e]))~lb_e(i) of a rim edge with its length 10 % short
held_max~src/bounds/bounds.c~double held = fmin(fmin(f->fmm, f->traced) / (1 + plan->slack), f->rim);~double held = fmax(fmin(f->fmm, f->traced) / (1 + plan->slack), f->rim);~the lower bound takes the larger of the geodesic and the rim term
no_slack~src/bounds/bounds.c~double slack = o->geodesics == GEOB_GEODESICS_EXACT ? GEOB_EXACT_ROUNDING : o->fmm_slack;~double slack = o->geodesics == GEOB_GEODESICS_EXACT ? GEOB_EXACT_ROUNDING : 0.0;~fast marching's slack dropped from the bounds
stop_j_half~src/bounds/bounds.c~double radius_j = (bar + plan->rim_longest - least) / plan->scale * pad;~double radius_j = 0.5 * (bar + plan->rim_longest - least) / plan->scale * pad;~a pair alone stops j's exact run at half the radius its rim term needs
stop_i_no_rim~src/bounds/bounds.c~double radius = (bar + plan->rim_longest) / plan->scale * pad;~double radius = bar / plan->scale * pad;~a pair alone stops i's exact run at its path, short of the rim edges an edge beyond
stop_j_none~src/bounds/bounds.c~    if (radius_j > 0) {~    if (radius_j > 1e300) {~a pair alone takes no exact run from j: lb_j unknown, INFINITY
window_2pc~src/exact/exact.h~return w->sigma + sqrt(dx * dx + w->sy * w->sy);~return w->sigma + 1.02 * sqrt(dx * dx + w->sy * w->sy);~every window's distance 2 % too long past its pseudo-source
drop_child~src/exact/exact.c~        if (w.b1 > xc && (st = make_child(ws, &w, f, a.e_v1, a.pos, a.corner, fmax(w.b0, xc),~        if (0 && w.b1 > xc && (st = make_child(ws, &w, f, a.e_v1, a.pos, a.corner, fmax(w.b0, xc),~a dropped window: no child across a face's second edge
tie_flipped~src/exact/exact.c~        bool wins = dw < dout * (1 - EXACT_TIE);~        bool wins = dw > dout * (1 - EXACT_TIE);~a flipped comparison: a newcomer takes the pieces where it is longer
no_cap_spread~src/exact/exact.c~        if (!(ch.h > near) && ch.cx >= -near && ch.cx <= len + near &&~        if (0 && !(ch.h > near) && ch.cx >= -near && ch.cx <= len + near &&~a cap's vertex no longer spreads across its far edge at once
no_saddles~src/exact/exact.c~ws->is_source[v] = mesh->can_bend[v] || angle[v] > 2 * GEOB_PI * (1 + EXACT_SADDLE);~ws->is_source[v] = mesh->is_rim_vertex[v];~saddles (and non-manifold vertices) no longer opened as pseudo-sources
vertex_reach~src/exact/exact.c~    if (!(d < ws->dist[v]))\n        return GEOB_OK;\n    ws->dist[v] = d;~    if (!(d < ws->dist[v]))\n        return GEOB_OK;\n    ws->dist[v] = 0.98 * d;~a vertex reached 2 % short of its window's distance
lost_crossing~src/exact/exact.c~                t[n++] = -qb / (2 * qa);~                (void)qb;~a crossing of two nearly equal windows lost to rounding (a needle's ends)
fan_dropped~src/exact/exact.c~    return fan_at_once(ws, c);~    return st;~a child whose image sits on its edge crosses only where it wins there: the fan past a needle lost
tie_middle_only~src/exact/exact.c~        if (!wins && dw <= dout) {~        if (0 && !wins && dw <= dout) {~a newcomer takes a piece by its middle only: a needle's nearer end loses what it won at the piece's end
trace_stalled~src/exact/exact_path.c~        if (stalled == TRACE_STALLED) {~        if (0 && stalled == TRACE_STALLED) {~a trace that steps a hair's breadth to and fro between a needle's edges goes on until it gives up
cluster_fallback~src/exact/exact_path.c~    for (int in_cluster = 0; in_cluster < 2 && best == GEOB_NONE; in_cluster++) {~    for (int in_cluster = 0; in_cluster < 1 && best == GEOB_NONE; in_cluster++) {~a trace in a cluster of vertices a hair apart, none of them nearer the source, gives up
twins_unreached~src/exact/exact.c~        if (mesh_nbr_length(mesh, v, i) == 0 && (st = reach_vertex(ws, mesh->nbr[i], d)))~        if (0 && (st = reach_vertex(ws, mesh->nbr[i], d)))~a twin whose every face is degenerate no longer takes its twin's distance
fill_density~src/fill/fill_refine.c~        double d = alpha * vec3_dist(c, corner[m]);~        double d = 0.5 * alpha * vec3_dist(c, corner[m]);~the patch refined to half the rim's density
fill_crossing~src/fill/fill_check.c~        return false; /* both on one side, or touching the plane only */~        return true; /* both on one side, or touching the plane only */~the crossing check sees every patch cross the scan
EOF
)

mkdir -p "$work"
if [ ! -d "$tree" ]; then
    git worktree add --detach "$tree" HEAD >/dev/null 2>&1
fi
git -C "$tree" checkout --detach -q HEAD 2>/dev/null || true
git -C "$tree" reset -q --hard "$(git rev-parse HEAD)"
cmake -S "$tree" -B "$build" -DCMAKE_BUILD_TYPE=Release -DGEOB_BUILD_BENCH=OFF \
      -DGEOB_BUILD_EXAMPLES=OFF -DGEOB_SHARED_DIR="$root/../shared" >/dev/null
cmake --build "$build" -j "$jobs" >/dev/null

# apply FILE OLD NEW: replace the one occurrence of OLD (\n for a line break) by NEW
apply() {
    python3 - "$1" "$2" "$3" <<'PY'
import sys
path, old, new = sys.argv[1], sys.argv[2].replace('\\n', '\n'), sys.argv[3].replace('\\n', '\n')
text = open(path).read()
if text.count(old) != 1:
    sys.exit(f"{path}: the text to mutate occurs {text.count(old)} times, not once")
open(path, 'w').write(text.replace(old, new))
PY
}

rm -f "$work/tally"
printf '%-16s %-8s %s\n' mutation result "failed tests (what it breaks)"
# the list comes on descriptor 3: the builds and tests below must not read it from stdin
printf '%s\n' "$mutations" | while IFS='~' read -r name file old new what <&3; do
    [ -n "$name" ] || continue
    if [ $# -gt 0 ]; then
        case " $* " in *" $name "*) ;; *) continue ;; esac
    fi
    git -C "$tree" checkout -q -- .
    if ! apply "$tree/$file" "$old" "$new"; then
        printf '%-16s %-8s %s\n' "$name" "STALE" "($what)"
        echo missed >> "$work/tally"
        continue
    fi
    if ! cmake --build "$build" -j "$jobs" >"$work/$name.build.log" 2>&1; then
        printf '%-16s %-8s %s\n' "$name" "caught" "the build ($what)"
        echo caught >> "$work/tally"
        continue
    fi
    # the tree's shape (its layout, its functions' lengths) is not behaviour: a mutation
    # that only test_format noticed would not be caught
    if ctest --test-dir "$build" -j "$jobs" --timeout 300 \
        -E '^(test_format|test_function_lengths)$' >"$work/$name.log" 2>&1; then
        printf '%-16s %-8s %s\n' "$name" "MISSED" "($what)"
        echo missed >> "$work/tally"
    else
        failed=$(sed -n 's/^[[:space:]]*[0-9]* - \([a-z_0-9]*\) .*/\1/p' "$work/$name.log" | tr '\n' ' ')
        printf '%-16s %-8s %s\n' "$name" "caught" "$failed($what)"
        echo caught >> "$work/tally"
    fi
done 3<&0 </dev/null
git -C "$tree" checkout -q -- .
caught=$(grep -c caught "$work/tally" 2>/dev/null || true)
missed=$(grep -c missed "$work/tally" 2>/dev/null || true)
rm -f "$work/tally"
echo "$caught caught, $missed missed"
[ "$missed" -eq 0 ]
