/*
 * Loops that together bound one missing region: an island inside a hole, or the rims
 * of two components that a hole cut apart (a head seen from two sides only). Capping
 * each loop on its own makes two sheets where the true surface is one tube, and leaves
 * the components apart; such loops get one patch, a strip joining them, refined and
 * faired like any patch.
 *
 * Two loops are joined when, for their strip of least area (fill_triangulate.c):
 *   - its area is less than the two caps' (each as fill_triangulate() makes it): the
 *     soap film's choice between a tube and two disks, so an island (tube: the annulus;
 *     caps: the outer disk and the island's) is joined, two holes side by side are not;
 *   - it leaves each loop the way the scan comes in (mean fold against the rim's scan
 *     faces under FILL_JOIN_MAX_FOLD): a strip from a range scan's outer border to a
 *     hole in it runs under the scan, folded back against both rims;
 * The strip is then refined, faired and checked like a cap (fill_finish_patch()), and
 * kept on the same terms: a strip that crosses the scan or itself is kept and reported
 * under keep_crossing, and refused otherwise, when the two loops get caps instead.
 * Candidates are pairs of loops whose boxes come near, with no vertex on another loop
 * (bow-ties are cut by the caps' own rule instead), fins' loops left out; the pairs
 * that gain most area are joined first, each loop at most once. Pants (three loops
 * bounding one region) are not joined: each of their loops is capped.
 * Cost: O(L^2) box tests for L loops; for each candidate O(n m), the strip programme
 * (bounded: FILL_JOIN_MAX_CELLS, fill_limits.join_cells), and where its folds pass, the
 * caps' triangulations, once a loop (fill_triangulate.c's cost).
 */
#include "fill/fill.h"
#include "core/vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A strip's mean fold against the scan beside its rims, past which it runs back along
 * the scan rather than across a hole. */
#define FILL_JOIN_MAX_FOLD (GEOB_PI / 2)
/* Cells of one strip programme, (n + 1)(m + 1): 9 bytes each. */
#define FILL_JOIN_MAX_CELLS 4000000
/* How near two loops' boxes must come, in their larger diagonal. */
#define FILL_JOIN_NEAR 0.25

/* A closed loop as the join sees it. */
typedef struct loop_shape {
    double lo[3], hi[3], diag;
    double cap;  /* the area of its cap as triangulated (NAN until needed) */
    bool usable; /* closed, within max_loop_edges, no vertex on another loop */
} loop_shape;

typedef struct join_candidate {
    size_t a, b;
    double gain; /* the caps' least area less the strip's */
} join_candidate;

static void shape_of(const geob_mesh *scan, size_t k, loop_shape *s)
{
    const geob_id *v = scan->loop_verts + scan->loop_start[k];
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    for (int c = 0; c < 3; c++) {
        s->lo[c] = INFINITY;
        s->hi[c] = -INFINITY;
    }
    for (size_t q = 0; q < n; q++)
        for (int c = 0; c < 3; c++) {
            s->lo[c] = fmin(s->lo[c], scan->xyz[3 * (size_t)v[q] + c]);
            s->hi[c] = fmax(s->hi[c], scan->xyz[3 * (size_t)v[q] + c]);
        }
    s->cap = NAN;
    s->diag = vec3_dist(s->lo, s->hi);
}

static bool boxes_near(const loop_shape *a, const loop_shape *b)
{
    double margin = FILL_JOIN_NEAR * fmax(a->diag, b->diag);
    for (int c = 0; c < 3; c++)
        if (a->lo[c] > b->hi[c] + margin || b->lo[c] > a->hi[c] + margin)
            return false;
    return true;
}

/* The shapes of the scan's loops; a vertex on two loops, or twice on one, makes them
 * unusable. */
static geob_status shape_loops(const geob_mesh *scan, size_t max_edges, loop_shape *shapes)
{
    size_t n_loops = scan->n_rim_loops;
    size_t *owner = geob_alloc_array(scan->n_verts + 1, sizeof *owner);
    if (!owner)
        return geob_fail(GEOB_ENOMEM, "fill: no memory to join loops of %zu vertices",
                         scan->n_verts);
    for (size_t v = 0; v < scan->n_verts; v++)
        owner[v] = SIZE_MAX;
    for (size_t k = 0; k < n_loops; k++) {
        size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
        const geob_id *loop = scan->loop_verts + scan->loop_start[k];
        bool fin = n == 3 && fill_scan_face(scan, loop[0], loop[1], loop[2]) != GEOB_NONE;
        shapes[k].usable = scan->loop_closed[k] && n >= 3 && !fin && (!max_edges || n <= max_edges);
        shape_of(scan, k, &shapes[k]);
        for (size_t q = 0; q < n; q++) {
            if (owner[loop[q]] != SIZE_MAX) {
                shapes[k].usable = false;
                shapes[owner[loop[q]]].usable = false;
            }
            owner[loop[q]] = k;
        }
    }
    geob_free(owner);
    return GEOB_OK;
}

/* The patch joining loops a and b, each in its patch order, triangulated as a strip. */
static geob_status strip_patch(const geob_mesh *scan, size_t a, size_t b, fill_shared *shared,
                               fill_patch *p, fill_strip *strip)
{
    size_t na = scan->loop_start[a + 1] - scan->loop_start[a];
    size_t nb = scan->loop_start[b + 1] - scan->loop_start[b];
    memset(p, 0, sizeof *p);
    *strip = (fill_strip){INFINITY, {GEOB_PI, GEOB_PI}};
    geob_id *rim = geob_alloc_array(na + nb, sizeof *rim);
    if (!rim)
        return geob_fail(GEOB_ENOMEM, "fill: no memory to join loops of %zu and %zu vertices", na,
                         nb);
    const size_t loops[2] = {a, b}, sizes[2] = {na, nb};
    for (size_t l = 0, at = 0; l < 2; at += sizes[l++]) {
        const geob_id *v = scan->loop_verts + scan->loop_start[loops[l]];
        size_t n = sizes[l];
        bool reverse = fill_loop_runs_with_scan(scan, v, NULL, n);
        for (size_t q = 0; q < n; q++)
            rim[at + q] = v[reverse ? (n - q) % n : q];
    }
    geob_status st = fill_patch_init(p, scan, rim, NULL, na + nb, false);
    geob_free(rim);
    p->shared = shared;
    if (!st)
        st = fill_triangulate_strip(p, na, strip);
    return st;
}

/* The area of loop k's cap as fill_triangulate() makes it, into shapes[k].cap; INFINITY
 * where it makes none. */
static geob_status cap_area(const geob_mesh *scan, size_t k, fill_shared *shared, loop_shape *shape)
{
    if (!isnan(shape->cap))
        return GEOB_OK;
    const geob_id *v = scan->loop_verts + scan->loop_start[k];
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    fill_patch p;
    char reason[FILL_CROSSING_SIZE * 3];
    geob_status st =
        fill_patch_init(&p, scan, v, NULL, n, fill_loop_runs_with_scan(scan, v, NULL, n));
    p.shared = shared;
    if (!st)
        st = fill_triangulate(&p, FILL_MAX_DP_VERTS, reason, sizeof reason);
    shape->cap = p.n_faces ? fill_patch_area(&p) : INFINITY;
    fill_patch_release(&p);
    return st;
}

/* Whether the strip of loops a and b is worth joining them (the rules above), its gain
 * into *gain. */
static geob_status judge_pair(const geob_mesh *scan, loop_shape *shapes, size_t a, size_t b,
                              fill_shared *shared, bool *worth, double *gain)
{
    fill_patch p;
    fill_strip strip;
    *worth = false;
    geob_status st = strip_patch(scan, a, b, shared, &p, &strip);
    bool leaves_well = strip.fold[0] < FILL_JOIN_MAX_FOLD && strip.fold[1] < FILL_JOIN_MAX_FOLD;
    if (!st && p.n_faces && leaves_well && !(st = cap_area(scan, a, shared, &shapes[a])) &&
        !(st = cap_area(scan, b, shared, &shapes[b])) &&
        strip.area < shapes[a].cap + shapes[b].cap) {
        *worth = true;
        *gain = shapes[a].cap + shapes[b].cap - strip.area;
    }
    fill_patch_release(&p);
    return st;
}

static int by_gain(const void *pa, const void *pb)
{
    const join_candidate *a = pa, *b = pb;
    if (a->gain != b->gain)
        return a->gain > b->gain ? -1 : 1;
    return a->a != b->a ? (a->a < b->a ? -1 : 1) : (a->b < b->b ? -1 : a->b > b->b);
}

/* The pairs worth joining, into *out (n_out of them). */
static geob_status find_candidates(const geob_mesh *scan, loop_shape *shapes, fill_shared *shared,
                                   join_candidate **out, size_t *n_out)
{
    size_t n_loops = scan->n_rim_loops, n = 0, cap = 0, work = 0;
    join_candidate *c = NULL;
    geob_status st = GEOB_OK;
    for (size_t a = 0; a < n_loops && !st; a++)
        for (size_t b = a + 1; b < n_loops && !st; b++) {
            if (!shapes[a].usable || !shapes[b].usable || !boxes_near(&shapes[a], &shapes[b]))
                continue;
            size_t cells = (scan->loop_start[a + 1] - scan->loop_start[a] + 1) *
                           (scan->loop_start[b + 1] - scan->loop_start[b] + 1);
            if (cells > FILL_JOIN_MAX_CELLS || work + cells > shared->limits->join_cells)
                continue;
            work += cells;
            bool worth;
            double gain = 0;
            if ((st = judge_pair(scan, shapes, a, b, shared, &worth, &gain)) || !worth)
                continue;
            if (n == cap) {
                size_t grown_cap = cap ? 2 * cap : 8;
                join_candidate *grown = geob_realloc_array(c, grown_cap, sizeof *grown);
                if (!grown) {
                    st = geob_fail(GEOB_ENOMEM, "fill: no memory for the loops to join");
                    break;
                }
                c = grown;
                cap = grown_cap;
            }
            c[n++] = (join_candidate){a, b, gain};
        }
    if (st) {
        geob_free(c);
        return st;
    }
    if (n)
        qsort(c, n, sizeof *c, by_gain);
    *out = c;
    *n_out = n;
    return GEOB_OK;
}

geob_status fill_join_loops(const geob_mesh *scan, const geob_fill_options *o, fill_shared *shared,
                            size_t *partner, fill_patch *joined)
{
    size_t n_loops = scan->n_rim_loops, n_candidates = 0;
    join_candidate *candidates = NULL;
    for (size_t k = 0; k < n_loops; k++)
        partner[k] = SIZE_MAX;
    loop_shape *shapes = geob_calloc(n_loops + 1, sizeof *shapes);
    if (!shapes)
        return geob_fail(GEOB_ENOMEM, "fill: no memory to join %zu loops", n_loops);
    geob_status st = shape_loops(scan, o->max_loop_edges, shapes);
    if (!st)
        st = find_candidates(scan, shapes, shared, &candidates, &n_candidates);
    for (size_t i = 0; i < n_candidates && !st; i++) {
        size_t a = candidates[i].a, b = candidates[i].b;
        if (partner[a] != SIZE_MAX || partner[b] != SIZE_MAX)
            continue;
        fill_patch p;
        fill_strip strip;
        bool refused = false;
        char reason[FILL_CROSSING_SIZE * 3];
        reason[0] = '\0';
        st = strip_patch(scan, a, b, shared, &p, &strip);
        if (!st && p.n_faces)
            st = fill_finish_patch(&p, o, &refused, reason, sizeof reason);
        if (!st && p.n_faces && !refused) {
            st = fill_shared_add_patch(shared, &p);
            partner[a] = b;
            partner[b] = a;
            joined[a] = p; /* the caller owns it now */
            continue;
        }
        fill_patch_release(&p);
    }
    geob_free(candidates);
    geob_free(shapes);
    return st;
}
