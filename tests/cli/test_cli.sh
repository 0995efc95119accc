#!/bin/sh
# The geobound command end to end: every subcommand on the shipped scan, the files it
# writes, and its answers to bad input (exit status 1 for failed work, 2 for a bad
# command line, with the message naming what is wrong and where).
#   test_cli.sh GEOBOUND EXAMPLE_DATA_DIR TMP_DIR
set -u
. "$(dirname "$0")/lib.sh"
take_arguments cli "$@"

expect 0 "rim loops             1" -- "$geobound" info "$mesh"
expect 0 '"rim_loops": 1' -- "$geobound" info "$mesh" --json
expect 0 '"non_manifold_vertices": 0' -- "$geobound" info "$mesh" --json
expect 2 "unknown command 'infos'" -- "$geobound" infos "$mesh"
expect 1 "cannot open" -- "$geobound" info "$tmp/none.ply"

# a mesh with an error: info lists it and fails; distance refuses it
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n' > "$tmp/bad.ply"
expect 1 "bad.ply: line 14: face 1 uses vertex 7 of 3" -- "$geobound" info "$tmp/bad.ply"
expect 1 "face 1 uses vertex 7 of 3" -- "$geobound" distance "$tmp/bad.ply" --source 0

expect 0 "wrote $tmp/d.ply" -- "$geobound" distance "$mesh" --source 0 -o "$tmp/d.ply" --tsv "$tmp/d.tsv"
check "distance TSV header and one row per vertex" -- \
    sh -c "head -1 '$tmp/d.tsv' | grep -qx 'vertex	distance	edges	rim_edges' && [ \$(wc -l < '$tmp/d.tsv') -eq 8395 ]"
expect 2 "vertex 99999 does not exist; the mesh has 8394" -- "$geobound" distance "$mesh" --source 99999 -o "$tmp/x.ply"
# distances with 17 significant digits (they read back as the same doubles), never more
check "distance TSV: distances of up to 17 significant digits, most of them 17" -- \
    sh -c "tail -n +2 '$tmp/d.tsv' | LC_ALL=C awk '\$2 != \"inf\" { s = \$2; sub(/^-/, \"\", s); sub(/e.*/, \"\", s);
        sub(/\\./, \"\", s); sub(/^0+/, \"\", s); sub(/0+\$/, \"\", s); n = length(s); if (n > 17) more++; if (n == 17) full++ }
        END { exit !(more == 0 && full > NR / 2) }'"
expect 2 "'abc' is not a vertex id" -- "$geobound" distance "$mesh" --source abc -o "$tmp/x.ply"

expect 0 "60 samples in R^3" -- "$geobound" build "$mesh" -o "$tmp/d.form" --samples 60 --seed 3
expect 0 "samples               60" -- "$geobound" info "$tmp/d.form"
expect 0 "20 samples in R^3" -- "$geobound" build "$mesh" -o "$tmp/x.form" --samples 20 --geodesics exact
expect 0 '"geodesics": "exact"' -- "$geobound" info "$tmp/x.form" --json
expect 2 "--dim: '17' is not an integer in 1..16" -- "$geobound" build "$mesh" -o "$tmp/e.form" --dim 17
# the canonical form as a mesh, written with the form as a set
expect 0 "20 samples in R^2" -- "$geobound" build "$mesh" -o "$tmp/em.form" --samples 20 --dim 2 \
    --embedded-mesh "$tmp/em.ply"
expect 0 "vertices              8394" -- "$geobound" info "$tmp/em.ply"
expect 0 "samples               20" -- "$geobound" info "$tmp/em.form"
expect 2 "--embedded-mesh needs an embedding" -- "$geobound" build "$mesh" -o "$tmp/en.form" \
    --samples 0 --embedded-mesh "$tmp/en.ply"
expect 1 "cannot create a temporary file beside it" -- "$geobound" build "$mesh" \
    -o "$tmp/eo.form" --samples 20 --embedded-mesh "$tmp/missing/dir/eo.ply"
check "an embedded mesh that cannot be written: no form written either" -- \
    test ! -e "$tmp/eo.form"
# --memory-limit bounds the whole build, refused up front with the figure
expect 1 "the mesh read holds about" -- "$geobound" build "$mesh" -o "$tmp/lim.form" --memory-limit 1M
expect 1 "plans about" -- "$geobound" build "$mesh" -o "$tmp/lim.form" --samples 100 --memory-limit 6M
check "a build refused by --memory-limit writes no form" -- test ! -e "$tmp/lim.form"
expect 0 "100 samples" -- "$geobound" build "$mesh" -o "$tmp/lim.form" --samples 100 --memory-limit 200M

# two outputs naming one file: the second rename would replace the first
expect 2 "name the same file" -- "$geobound" build "$mesh" -o "$tmp/same.x" --samples 20 \
    --embedded-mesh "$tmp/same.x"
expect 2 "name the same file" -- "$geobound" fill "$mesh" -o "$tmp/same.ply" --png "$tmp/./same.ply"
check "outputs naming one file: nothing written" -- test ! -e "$tmp/same.x" -a ! -e "$tmp/same.ply"
head -c 500 "$tmp/d.form" > "$tmp/cut.form"
expect 1 "truncated form file" -- "$geobound" info "$tmp/cut.form"

printf 'i\tj\tnote\n0\t100\tfirst\n# a comment\n\n5 8000 extra\n8393\t0\n' > "$tmp/pairs.tsv"
expect 0 "3 pairs answered" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/answers.tsv"
check "answers: the header and 3 rows" -- \
    sh -c "head -1 '$tmp/answers.tsv' | grep -qx 'i	j	estimate	lower	upper	error_bound	holed_geodesic	exact	source	certified	fmm_distance	n_edges	n_rim' && [ \$(wc -l < '$tmp/answers.tsv') -eq 4 ]"
check "answers: tight bounds with exact geodesics on a manifold scan, every one certified" -- \
    sh -c "[ \$(tail -n +2 '$tmp/answers.tsv' | cut -f 10 | grep -cx 1) -eq 3 ]"
expect 0 "3 pairs answered" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/answers_fmm.tsv" --geodesics fmm
check "answers: with fast marching's proviso, none certified" -- \
    sh -c "[ \$(tail -n +2 '$tmp/answers_fmm.tsv' | cut -f 10 | grep -cx 0) -eq 3 ]"
expect 0 "3 pairs answered (paper bounds)" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/answers_paper.tsv" --bounds paper
printf 'i\tj\n0\t1\n2\tthree\n' > "$tmp/junk.tsv"
expect 1 "junk.tsv: line 3: 'three' is not a vertex id" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/junk.tsv" -o "$tmp/a.tsv"
printf '0\t1\n2\t9000\n' > "$tmp/far.tsv"
expect 1 "far.tsv: line 2: vertex 9000 does not exist" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/far.tsv" -o "$tmp/a.tsv"
check "no answers file after a failure" -- test ! -e "$tmp/a.tsv"
expect 1 "the form was built from a mesh of 8394 vertices" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/a.tsv" --mesh "$data/makehuman_body.ply"
expect 0 "3 pairs answered" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/a.tsv" --mesh "$mesh"
expect 1 "cannot" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/no/dir/a.tsv"

expect 0 "estimate" -- "$geobound" query "$tmp/d.form" 0 100
expect 0 "from the canonical form" -- "$geobound" query "$tmp/d.form" 4391 1161 --estimate form

# on a mesh directly: its holes are filled, then the pairs answered from the filled scan
expect 0 "3 pairs answered" -- "$geobound" pairs "$mesh" --pairs "$tmp/pairs.tsv" -o "$tmp/mesh_answers.tsv"
check "answers on the mesh: every estimate from the filled scan or the scan itself" -- \
    sh -c "! tail -n +2 '$tmp/mesh_answers.tsv' | cut -f9 | grep -qvx -e filled -e scan"
check "answers on the mesh: the same bounds as the form's" -- \
    sh -c "[ \"\$(cut -f1,2,4,5 '$tmp/answers.tsv')\" = \"\$(cut -f1,2,4,5 '$tmp/mesh_answers.tsv')\" ]"
expect 0 "from the geodesic on the scan with its holes filled" -- "$geobound" query "$mesh" 4391 1161
expect 1 "this form has none (built with n_samples = 0)" -- "$geobound" query "$mesh" 4391 1161 --estimate form
expect 2 "--estimate guess: use filled or form" -- "$geobound" query "$mesh" 4391 1161 --estimate guess
expect 0 "estimate" -- "$geobound" query "$mesh" 4391 1161 --geodesics fmm
expect 2 "--geodesics mmp: use exact or fmm" -- "$geobound" query "$mesh" 4391 1161 --geodesics mmp
expect 0 "exact distance from vertex 0" -- "$geobound" distance "$mesh" --source 0
expect 0 "fast-marching distance from vertex 0" -- "$geobound" distance "$mesh" --source 0 --geodesics fmm
expect 0 "the scan and its fill, no embedding" -- "$geobound" build "$mesh" -o "$tmp/fill.form" --samples 0
expect 0 "3 pairs answered" -- "$geobound" pairs "$tmp/fill.form" --pairs "$tmp/pairs.tsv" -o "$tmp/fill_answers.tsv"
check "a fill-only form answers as the mesh does" -- cmp -s "$tmp/fill_answers.tsv" "$tmp/mesh_answers.tsv"
expect 2 "vertex 8394 does not exist" -- "$geobound" query "$tmp/d.form" 0 8394
expect 0 "wrote $tmp/f.png" -- "$geobound" field "$tmp/d.form" --source 0 -o "$tmp/f.ply" --png "$tmp/f.png"
check "the PNG has a PNG signature" -- sh -c "head -c 4 '$tmp/f.png' | od -c | grep -q 'P   N   G'"
# png_size FILE: "WIDTH HEIGHT" from the IHDR chunk
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'; }
size=$(png_size "$tmp/f.png")
check "the field's PNG: 3 views of 480, two panels (the estimate, the error bound) and their bars: $size" -- \
    [ "$size" = "1440 1152" ]
"$geobound" field "$tmp/d.form" --source 0 --png "$tmp/f2.png" --views 2 --size 200 -q
check "field --views 2 --size 200: 400 wide (got $(png_size "$tmp/f2.png"))" -- \
    sh -c "[ '$(png_size "$tmp/f2.png" | cut -d' ' -f1)' = 400 ]"
expect 2 "--views: '9'" -- "$geobound" field "$tmp/d.form" --source 0 --png "$tmp/f3.png" --views 9
"$geobound" path "$mesh" 261 5342 --png "$tmp/path.png" --size 160 -q > /dev/null
"$geobound" path "$mesh" 261 5342 --png - --size 160 -q > "$tmp/path_stdout.png"
check "path --png -: standard output is the picture alone, no summary line in it" -- \
    cmp -s "$tmp/path.png" "$tmp/path_stdout.png"
check "path --png: 3 views of 160 (got $(png_size "$tmp/path.png"))" -- \
    sh -c "[ '$(png_size "$tmp/path.png" | cut -d' ' -f1)' = 480 ]"
check "the field PLY carries estimate, lower, upper, error_bound and colours" -- \
    sh -c "grep -a -q 'property double error_bound' '$tmp/f.ply' && grep -a -q 'property uchar red' '$tmp/f.ply'"

# fill: the holes closed, scan vertices first with their ids; info then shows no loop
expect 0 "1 of 1 rim loops filled" -- "$geobound" fill "$mesh" -o "$tmp/filled.ply" --png "$tmp/filled.png"
expect 0 "rim loops             0" -- "$geobound" info "$tmp/filled.ply"
check "the filled PLY carries the patch property and colours" -- \
    sh -c "grep -a -q 'property double patch' '$tmp/filled.ply' && grep -a -q 'property uchar red' '$tmp/filled.ply'"
check "the fill's PNG has a PNG signature" -- sh -c "head -c 4 '$tmp/filled.png' | od -c | grep -q 'P   N   G'"
size=$(png_size "$tmp/filled.png")
check "the fill's PNG: one view from the one patch's side, 480 wide: $size" -- [ "${size% *}" = 480 ]
expect 0 "nothing to fill" -- "$geobound" fill "$data/makehuman_body.ply" -o "$tmp/closed.ply"
expect 0 "vertices              13380" -- "$geobound" info "$tmp/closed.ply"
expect 2 "usage: geobound fill" -- "$geobound" fill "$mesh"
expect 1 "face 1 uses vertex 7 of 3" -- "$geobound" fill "$tmp/bad.ply" -o "$tmp/x.ply"

# reliability (issue 8): outputs checked before work, garbage refused, signals clean
expect 1 "cannot create a temporary file beside it" -- "$geobound" build "$mesh" -o "$tmp/missing/dir/x.form"
expect 1 "cannot create a temporary file beside it" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/pairs.tsv" -o "$tmp/missing/a.tsv"
head -c 100000 /dev/urandom > "$tmp/random.obj"
expect 1 "random.obj: byte" -- "$geobound" info "$tmp/random.obj"
: > "$tmp/empty.obj"
expect 1 "empty.obj: no vertex" -- "$geobound" info "$tmp/empty.obj"
dd if=/dev/zero of="$tmp/zeros.ply" bs=1 count=0 seek=1G 2>/dev/null
expect 1 "zeros.ply: not a PLY file" -- "$geobound" info "$tmp/zeros.ply"
rm -f "$tmp/zeros.ply"
expect 2 "'-1' is not a vertex id" -- "$geobound" query "$tmp/d.form" -1 5
printf 'x\ty\n0\t1\n' > "$tmp/noheader.tsv"
expect 1 "noheader.tsv: line 1: 'x' is not a vertex id" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/noheader.tsv" -o "$tmp/a.tsv"
printf 'source,target\n0,1\n2,3\n' > "$tmp/words.tsv"
expect 0 "2 pairs answered" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv"
expect 0 "2 pairs answered" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv" --memory-limit 1M
expect 1 "more than" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv" --memory-limit 10K
expect 2 "a size such as 500M" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv" --memory-limit lots
expect 2 "--memory-limit 0.5: under 1K" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv" --memory-limit 0.5
expect 1 "a directory, not a file of pairs" -- "$geobound" pairs "$tmp/d.form" --pairs "$tmp" -o "$tmp/a.tsv"
# a fifo or a directory as the mesh: refused at once (a fifo's open would wait for a writer)
if mkfifo "$tmp/mesh_fifo.ply" 2>/dev/null; then
    expect 1 "mesh_fifo.ply: not a regular file (a fifo)" -- timeout 20 "$geobound" info "$tmp/mesh_fifo.ply"
    expect 1 "not a regular file (a fifo)" -- timeout 20 "$geobound" pairs "$tmp/mesh_fifo.ply" --pairs "$tmp/words.tsv" -o "$tmp/a.tsv"
    rm -f "$tmp/mesh_fifo.ply"
fi
expect 1 "not a regular file (a directory)" -- "$geobound" distance "$tmp" --source 0
# SIGTERM and SIGINT in the middle of work: the process ends by the signal, no temporary
# stays, the old output stays. Each signal is sent once the process is seen mid-work,
# never after a fixed delay, so that no speed of the machine lets the work end first. A
# background job of a script starts with SIGINT ignored (and geobound keeps it so): env
# --default-signal gives it back its default.
sigs=TERM
env --default-signal=INT true 2>/dev/null && sigs="TERM INT"
has_temporary() { ls -A "$tmp" | grep -q geobound-tmp; }
cp "$tmp/d.form" "$tmp/old.form"
printf 'old answers\n' > "$tmp/old.tsv"
for sig in $sigs; do
    # a build, signalled once it reports its geodesics stage (seconds of work left)
    cp "$tmp/old.form" "$tmp/d.form"
    rm -f "$tmp/build.err"
    env --default-signal=INT "$geobound" build "$mesh" -o "$tmp/d.form" --samples 3000 \
        --threads 1 >/dev/null 2>"$tmp/build.err" &
    p=$!
    wait_for 60 grep -q geodesics "$tmp/build.err"
    kill -"$sig" "$p"
    wait "$p"
    rc=$?
    check "SIG$sig during a build's geodesics: ended by it (status $rc), no temporary, old form intact" -- \
        sh -c "[ $rc -gt 128 ] && ! ls -A '$tmp' | grep -q geobound-tmp && cmp -s '$tmp/d.form' '$tmp/old.form'"
    # pairs with half its answers written: its input stays open, so it waits for more
    # with the output's temporary in place until the signal comes
    cp "$tmp/old.tsv" "$tmp/s.tsv"
    rm -f "$tmp/in"
    mkfifo "$tmp/in"
    env --default-signal=INT "$geobound" pairs "$tmp/d.form" --pairs - -o "$tmp/s.tsv" \
        <"$tmp/in" >/dev/null 2>&1 &
    p=$!
    exec 3>"$tmp/in"
    printf 'i\tj\n0\t5\n1\t7\n' >&3
    wait_for 60 has_temporary
    seen=$?
    kill -"$sig" "$p"
    # then its input ends: a ThreadSanitizer build holds a signal back until the read
    # it arrived in returns (the signal is pending by now, so it still ends the process)
    exec 3>&-
    wait "$p"
    rc=$?
    rm -f "$tmp/in"
    check "SIG$sig while pairs waits with its output's temporary open (seen: $([ $seen -eq 0 ] && echo yes || echo no)): ended by it (status $rc), no temporary, old answers intact" -- \
        sh -c "[ $seen -eq 0 ] && [ $rc -gt 128 ] && ! ls -A '$tmp' | grep -q geobound-tmp && cmp -s '$tmp/s.tsv' '$tmp/old.tsv'"
done

# a symbolic link planted by another user in a sticky world-writable directory (as
# /tmp) is not followed, as the kernel's protected_symlinks would not; the caller's own
# link there is. Needs root, to plant a link owned by another user.
if [ "$(id -u)" -eq 0 ] && id nobody >/dev/null 2>&1; then
    mkdir -p "$tmp/public"
    chmod 1777 "$tmp/public"
    printf 'precious\n' > "$tmp/precious.txt"
    ln -sf "$tmp/precious.txt" "$tmp/public/planted.tsv"
    chown -h nobody "$tmp/public/planted.tsv"
    expect 1 "is in a sticky world-writable directory and owned by another user: not followed" -- \
        "$geobound" distance "$mesh" --source 0 --tsv "$tmp/public/planted.tsv"
    check "the planted link's target intact" -- grep -qx precious "$tmp/precious.txt"
    ln -sf "$tmp/own.tsv" "$tmp/public/own.tsv"
    expect 0 "wrote" -- "$geobound" distance "$mesh" --source 0 --tsv "$tmp/public/own.tsv" --geodesics fmm
    check "the caller's own link in it: followed, its target written" -- \
        sh -c "[ -L '$tmp/public/own.tsv' ] && head -1 '$tmp/own.tsv' | grep -q '^vertex'"
    rm -rf "$tmp/public"
else
    echo "skipped: the planted-symlink case needs root (uid $(id -u))"
fi

# an output with another hard link is not split by the rename unless --force; a
# read-only one is refused to a caller who may not write it (root may, as with >)
printf 'linked\n' > "$tmp/linked.tsv"
ln -f "$tmp/linked.tsv" "$tmp/other_name.tsv"
expect 1 "linked.tsv: has 1 other hard links, which would keep the old content: not replaced" -- \
    "$geobound" distance "$mesh" --source 0 --tsv "$tmp/linked.tsv" --geodesics fmm
check "both names of the hard link still the old file" -- \
    sh -c "grep -qx linked '$tmp/linked.tsv' && grep -qx linked '$tmp/other_name.tsv'"
expect 0 "wrote" -- "$geobound" distance "$mesh" --source 0 --tsv "$tmp/linked.tsv" --geodesics fmm --force
check "with --force: replaced, the other name keeps the old content" -- \
    sh -c "head -1 '$tmp/linked.tsv' | grep -q '^vertex' && grep -qx linked '$tmp/other_name.tsv'"
rm -f "$tmp/linked.tsv" "$tmp/other_name.tsv"

# several outputs are one set: with the file size limit between the TSV (245 KB) and
# the PLY (645 KB), the PLY's write fails (EFBIG; SIGXFSZ ignored, as a shell's trap
# leaves it) and neither old file is replaced, no temporary stays
printf 'old tsv\n' > "$tmp/set.tsv"
printf 'old ply\n' > "$tmp/set.ply"
expect 1 "set.ply: cannot write" -- sh -c "trap '' XFSZ; ulimit -f 600; exec '$geobound' distance '$mesh' --source 0 --tsv '$tmp/set.tsv' -o '$tmp/set.ply'"
check "a full disk on the second output: both old files intact, no temporary" -- \
    sh -c "grep -qx 'old tsv' '$tmp/set.tsv' && grep -qx 'old ply' '$tmp/set.ply' && ! ls -A '$tmp' | grep -q geobound-tmp"
expect 0 "wrote" -- "$geobound" distance "$mesh" --source 0 --tsv "$tmp/set.tsv" -o "$tmp/set.ply"
check "without the limit: both written" -- \
    sh -c "head -1 '$tmp/set.tsv' | grep -q '^vertex' && head -1 '$tmp/set.ply' | grep -qx ply"
# a signal between the outputs: the TSV complete in its temporary, the PLY a fifo whose
# open waits for a reader that never comes. SIGTERM ends the command there (a fifo is
# written in place, so its open is not shielded), the old TSV intact, no temporary.
printf 'old tsv\n' > "$tmp/set.tsv"
if mkfifo "$tmp/set_fifo.ply" 2>/dev/null; then
    # timeout passes the signal on, and ends a command that would wait for ever
    timeout -s KILL 60 "$geobound" distance "$mesh" --source 0 --geodesics fmm \
        --tsv "$tmp/set.tsv" -o "$tmp/set_fifo.ply" >/dev/null 2>&1 &
    p=$!
    wait_for 60 has_temporary
    seen=$?
    kill -TERM "$p"
    # then a reader comes (a read-write open does not wait): a ThreadSanitizer build
    # holds a signal back until the call it arrived in, the fifo's open, returns
    exec 4<>"$tmp/set_fifo.ply"
    wait "$p"
    rc=$?
    exec 4>&-
    check "SIGTERM between two outputs (TSV's temporary seen: $([ $seen -eq 0 ] && echo yes || echo no)): ended by it (status $rc), old TSV intact, no temporary" -- \
        sh -c "[ $seen -eq 0 ] && [ $rc -eq 143 ] && grep -qx 'old tsv' '$tmp/set.tsv' && ! ls -A '$tmp' | grep -q geobound-tmp"
    rm -f "$tmp/set_fifo.ply"
fi

# the command line (issue 11): help, --version, --opt=value, missing values
expect 0 "usage: geobound distance MESH --source V" -- "$geobound" help distance
expect 0 "usage: geobound fill MESH -o FILLED.ply" -- "$geobound" fill --help
expect 0 "--allow-nonmanifold" -- "$geobound" pairs --help
check "a command's help goes to stdout" -- sh -c "'$geobound' help build 2>/dev/null | grep -q -- '--samples N'"
expect 0 "geobound 0." -- "$geobound" --version
expect 2 "help: unknown command 'nope'" -- "$geobound" help nope
expect 2 "distance: --source needs a value" -- "$geobound" distance "$mesh" --source
expect 2 "fill: --output needs a value" -- "$geobound" fill "$mesh" --output
expect 2 "unknown or ambiguous option '--bogus'" -- "$geobound" distance "$mesh" --bogus 1
expect 2 "--no-unfold takes no value" -- "$geobound" distance "$mesh" --source 0 --no-unfold=1
expect 2 "--source V is needed" -- "$geobound" distance "$mesh"
expect 0 "exact distance from vertex 5 " -- "$geobound" distance "$mesh" --source=5
expect 0 "3 pairs answered (paper bounds)" -- "$geobound" pairs "$tmp/d.form" --pairs="$tmp/pairs.tsv" --output="$tmp/a.tsv" --bounds=paper

# data to stdout or files, summaries to stderr; -q: no summaries
for cmd in "distance $mesh --source 0 --geodesics fmm --tsv $tmp/q.tsv" \
           "fill $mesh -o $tmp/q.ply" "field $tmp/d.form --source 0 -o $tmp/q.ply" \
           "pairs $tmp/d.form --pairs $tmp/pairs.tsv -o $tmp/q.tsv" \
           "build $mesh -o $tmp/q.form --samples 0"; do
    check "nothing on stdout: geobound $cmd" -- sh -c "[ -z \"\$('$geobound' $cmd 2>/dev/null)\" ]"
    check "nothing at all with -q: geobound $cmd" -- sh -c "[ -z \"\$('$geobound' $cmd -q 2>&1)\" ]"
done

# outputs: '-' is standard output (no file named '-'), --pairs - standard input
(cd "$tmp" && "$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv - > "$tmp/stdout.tsv" 2>/dev/null)
"$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/file.tsv" -q
check "distance --tsv - writes the TSV to stdout, no file named '-'" -- \
    sh -c "cmp -s '$tmp/stdout.tsv' '$tmp/file.tsv' && [ ! -e '$tmp/-' ]"
(cd "$tmp" && "$geobound" fill "$mesh" -o - -q > "$tmp/stdout.ply")
check "fill -o - writes the PLY to stdout, as to a file" -- cmp -s "$tmp/stdout.ply" "$tmp/filled.ply"
"$geobound" build "$mesh" -o - --samples 0 -q > "$tmp/stdout.form"
expect 0 "fill                  1 of 1 rim loops filled" -- "$geobound" info "$tmp/stdout.form"
printf '0 100\n5 8000\n' | "$geobound" pairs "$tmp/d.form" --pairs - -o - > "$tmp/piped.tsv" 2> "$tmp/piped.err"
check "pairs --pairs - -o -: stdin to stdout, the summary on stderr" -- \
    sh -c "[ \$(wc -l < '$tmp/piped.tsv') -eq 3 ] && grep -q 'standard output: 2 pairs answered' '$tmp/piped.err'"
printf '0 1\n2 x\n' > "$tmp/x.tsv"
expect 1 "standard input: line 2: 'x' is not a vertex id" -- sh -c "'$geobound' pairs '$tmp/d.form' --pairs - -o '$tmp/a.tsv' < '$tmp/x.tsv'"
"$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv - >> "$tmp/stdout.tsv" 2>/dev/null
check "-o - to a file opened for appending appends" -- sh -c "[ \$(wc -l < '$tmp/stdout.tsv') -eq 16790 ]"
expect 2 "one output at a time can go to standard output" -- "$geobound" field "$tmp/d.form" --source 0 -o - --png -

# a symbolic link is followed: its target is replaced, the link stays
rm -f "$tmp/real.tsv" "$tmp/link.tsv"
printf 'old\n' > "$tmp/real.tsv"
ln -s real.tsv "$tmp/link.tsv"
"$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/link.tsv" -q
check "a symlink output: the link kept, its target written" -- \
    sh -c "[ -L '$tmp/link.tsv' ] && cmp -s '$tmp/real.tsv' '$tmp/file.tsv'"
ln -s dangling_target.tsv "$tmp/dangling.tsv"
"$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/dangling.tsv" -q
check "a dangling symlink output: the link kept, the file made where it points" -- \
    sh -c "[ -L '$tmp/dangling.tsv' ] && cmp -s '$tmp/dangling_target.tsv' '$tmp/file.tsv'"
# a device or a fifo is written in place, never replaced by a regular file
ln -s /dev/null "$tmp/null.ply"
expect 0 "wrote $tmp/null.ply" -- "$geobound" distance "$mesh" --source 0 --geodesics fmm -o "$tmp/null.ply"
check "a symlink to /dev/null: still the link, /dev/null still a device, no temporary" -- \
    sh -c "[ -L '$tmp/null.ply' ] && [ -c /dev/null ] && ! ls -A '$tmp' | grep -q geobound-tmp"
if mkfifo "$tmp/fifo" 2>/dev/null; then
    cat "$tmp/fifo" > "$tmp/from_fifo.tsv" &
    reader=$!
    "$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/fifo" -q
    wait $reader
    check "a fifo output: written through, still a fifo" -- \
        sh -c "[ -p '$tmp/fifo' ] && cmp -s '$tmp/from_fifo.tsv' '$tmp/file.tsv'"
fi
# permissions: a new file gets 0666 less the umask, an old one keeps its own
rm -f "$tmp/m1.tsv" "$tmp/m2.tsv"
(umask 027 && "$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/m1.tsv" -q)
(umask 002 && "$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/m2.tsv" -o "$tmp/m2.ply" -q)
check "new outputs: mode 0666 & ~umask (027: 640, 002: 664 for TSV and PLY)" -- \
    sh -c "[ \$(stat -c %a '$tmp/m1.tsv') = 640 ] && [ \$(stat -c %a '$tmp/m2.tsv') = 664 ] && [ \$(stat -c %a '$tmp/m2.ply') = 664 ]"
chmod 600 "$tmp/m2.tsv"
"$geobound" distance "$mesh" --source 0 --geodesics fmm --tsv "$tmp/m2.tsv" -q
check "an old output keeps its mode (600)" -- sh -c "[ \$(stat -c %a '$tmp/m2.tsv') = 600 ]"

# info --json on a broken mesh: valid JSON (null, not nan), each problem's fields
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n3 0 1 2\n3 0 1 7\n' > "$tmp/broken.ply"
"$geobound" info "$tmp/broken.ply" --json > "$tmp/broken.json"
# a file name that is not UTF-8 (byte 0xe9): still valid JSON, the byte as U+FFFD
latin1="$tmp/caf$(printf '\351').ply"
cp "$tmp/broken.ply" "$latin1"
"$geobound" info "$latin1" --json > "$tmp/latin1.json"
if command -v python3 >/dev/null 2>&1; then
    check "info --json of a file name that is not UTF-8 parses as UTF-8 JSON, the byte as U+FFFD" -- \
        python3 -c "import json, sys; d = json.load(open(sys.argv[1], encoding='utf-8')); assert '\ufffd' in json.dumps(d, ensure_ascii=False)" "$tmp/latin1.json"
fi
rm -f "$latin1"
check "info --json: null where not finite, no nan or inf" -- \
    sh -c "grep -q '\"mean_edge_length\": null' '$tmp/broken.json' && ! sed 's/\"message\": \"[^\"]*\"//g' '$tmp/broken.json' | grep -q -w -e nan -e inf"
check "info --json: a problem's kind, ids and line beside its message" -- \
    sh -c "grep -q '{\"kind\": \"nonfinite_coordinate\", \"severity\": \"error\", \"vertex\": 2, \"line\": 12, \"message\": ' '$tmp/broken.json' && grep -q '\"kind\": \"index_out_of_range\", \"severity\": \"error\", \"face\": 1, \"line\": 15' '$tmp/broken.json'"
if command -v python3 >/dev/null 2>&1; then
    check "info --json on a broken mesh parses as JSON" -- python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$tmp/broken.json"
fi

# --allow-nonmanifold: three faces on edge 0-1
printf 'OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n' > "$tmp/nm.off"
expect 1 "--allow-nonmanifold runs on it" -- "$geobound" distance "$tmp/nm.off" --source 0
expect 0 "exact distance from vertex 0" -- "$geobound" distance "$tmp/nm.off" --source 0 --allow-nonmanifold
expect 1 "edge 0-1 has 3 faces" -- "$geobound" query "$tmp/nm.off" 2 3
expect 0 "estimate        2," -- "$geobound" query "$tmp/nm.off" 2 3 --allow-nonmanifold
expect 0 "certified       no: the mesh is not a manifold" -- "$geobound" query "$tmp/nm.off" 2 3 --allow-nonmanifold
printf '2\t3\n2\t4\n' > "$tmp/nm_pairs.tsv"
expect 0 "1 non-manifold edges and 0 non-manifold vertices: the bounds assume a manifold surface" -- \
    "$geobound" pairs "$tmp/nm.off" --pairs "$tmp/nm_pairs.tsv" -o "$tmp/nm_answers.tsv" --allow-nonmanifold
check "answers on a non-manifold mesh: none certified" -- \
    sh -c "[ \$(tail -n +2 '$tmp/nm_answers.tsv' | cut -f 10 | grep -cx 0) -eq 2 ]"
expect 0 "certified       yes" -- "$geobound" query "$tmp/d.form" 0 100
expect 0 "4 samples in R^3" -- "$geobound" build "$tmp/nm.off" -o "$tmp/nm.form" --samples 4 --allow-nonmanifold
# the chain closed by face 0-1-4's twin is a fin, not a hole: left open, no face repeated
expect 0 "1 of 2 rim loops filled" -- "$geobound" fill "$tmp/nm.off" -o "$tmp/nm.ply" --allow-nonmanifold
expect 0 "1 of the loops left open are fins, not holes" -- "$geobound" fill "$tmp/nm.off" -o "$tmp/nm.ply" --allow-nonmanifold

# printed bounds are still bounds: on a flat grid the geodesic is the straight segment,
# and tight bounds are its length on both sides (lower |p_i - p_j|, upper the path), so
# the printed lower must read back <= the length and the printed upper >= it, up to the
# library's own rounding (1e-13 relative; 10 digits to the nearest missed by up to 5e-11),
# and neither looser than the bounds' allowance for rounding (GEOB_EXACT_ROUNDING, 1e-9)
LC_ALL=C awk 'BEGIN { n = 8
    printf "ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\n", n * n
    printf "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n", 2 * (n - 1) * (n - 1)
    for (j = 0; j < n; j++) for (i = 0; i < n; i++) printf "%.2f %.2f 0\n", 0.37 * i, 0.29 * j
    for (j = 0; j < n - 1; j++) for (i = 0; i < n - 1; i++) { v = j * n + i
        printf "3 %d %d %d\n3 %d %d %d\n", v, v + 1, v + n + 1, v, v + n + 1, v + n } }' > "$tmp/flat.ply"
LC_ALL=C awk 'BEGIN { print "i\tj"; for (k = 1; k < 64; k++) print 0 "\t" k
    for (k = 0; k < 40; k++) print (k * 17 + 5) % 64 "\t" (k * 29 + 11) % 64 }' > "$tmp/flat_pairs.tsv"
# flat.ply's vertices, then rows of lower in $lo, upper in $hi: exits 1 if a bound misses
flat_lengths='NR == FNR { if (body && nv < 64) { x[nv] = $1; y[nv] = $2; nv++ } if ($1 == "end_header") body = 1; next }
    { dx = x[$2] - x[$1]; dy = y[$2] - y[$1]; t = sqrt(dx * dx + dy * dy); n++
      if (!($lo + 0 <= t * (1 + 1e-13) && $hi + 0 >= t * (1 - 1e-13))) { missed++; print "missed", $0, t }
      if (!($lo + 0 >= t * (1 - tight) && $hi + 0 <= t * (1 + tight))) { loose++; print "loose", $0, t } }
    END { printf "%d pairs, %d bounds missed the length, %d looser than %g\n", n, missed, loose, tight
          exit !(n > 0 && missed + loose == 0) }'
expect 0 "103 pairs answered" -- "$geobound" pairs "$tmp/flat.ply" --pairs "$tmp/flat_pairs.tsv" -o "$tmp/flat_answers.tsv"
check "flat grid: every printed lower bound reads back <= the segment's length, every upper >= it" -- \
    sh -c "tail -n +2 '$tmp/flat_answers.tsv' | LC_ALL=C awk -v lo=4 -v hi=5 -v tight=2e-9 '$flat_lengths' '$tmp/flat.ply' -"
# the same for a person: query's 6 digits, rounded outward
"$geobound" query "$tmp/flat.ply" 0 62 -q > "$tmp/flat_query.txt" 2>&1
check "flat grid: query 0 62 prints bounds [down, up] around the length at 6 digits" -- \
    sh -c "sed -n 's/^  bounds *\\[\\([^,]*\\), \\([^]]*\\)\\].*/0 62 \\1 \\2/p' '$tmp/flat_query.txt' |
           LC_ALL=C awk -v lo=3 -v hi=4 -v tight=2e-5 '$flat_lengths' '$tmp/flat.ply' -"

# path: on the flat grid the shortest path from 0 to 62 is the straight segment: its
# length to 1e-13, every point on the segment; the three formats; refusals
"$geobound" path "$tmp/flat.ply" 0 62 -o "$tmp/flat_path.tsv" -q > "$tmp/flat_path.txt"
check "path 0 62 on the flat grid: the segment's length to 1e-13, every point on it" -- \
    sh -c "LC_ALL=C awk 'NR == FNR { if (FNR == 1) next; n++; off = \$1 * 2.03 - \$2 * 2.22
               if (off < 0) off = -off; if (off > 1e-12) bad++; next }
           { for (k = 1; k < NF; k++) if (\$k == \"length\") got = \$(k + 1) + 0 }
           END { want = sqrt(2.22 * 2.22 + 2.03 * 2.03); d = got - want; if (d < 0) d = -d
                 exit !(n >= 2 && bad == 0 && d <= 1e-13 * want) }' '$tmp/flat_path.tsv' '$tmp/flat_path.txt'"
"$geobound" path "$mesh" 5 900 -o "$tmp/path.obj" -q > /dev/null
"$geobound" path "$mesh" 5 900 -o "$tmp/path.ply" -q > /dev/null
check "path as OBJ: v lines and one l line through them; as PLY: its points and segments" -- \
    sh -c "[ \$(grep -c '^v ' '$tmp/path.obj') -ge 2 ] && [ \$(grep -c '^l ' '$tmp/path.obj') -eq 1 ] &&
           '$geobound' info '$tmp/path.ply' 2>&1 | grep -q 'vertices *'\$(grep -c '^v ' '$tmp/path.obj')"
expect 2 "the points go to a .tsv, .obj or .ply file" -- "$geobound" path "$mesh" 5 900 -o "$tmp/p.xyz"
expect 2 "J: vertex 99999 does not exist" -- "$geobound" path "$mesh" 5 99999
expect 0 "on the filled scan" -- "$geobound" path "$mesh" 5 900 --filled

# progress off a terminal: lines, not \r redraws
"$geobound" build "$mesh" -o "$tmp/p.form" --samples 100 2> "$tmp/progress.err" < /dev/null
check "build's progress off a terminal: a line per stage (its start, then percentages), no \\r, no 0%" -- \
    sh -c "grep -q '^  geodesics  *start  (' '$tmp/progress.err' && ! grep -q ' 0%' '$tmp/progress.err' &&
           ! grep -q \"\$(printf '\\r')\" '$tmp/progress.err'"

summary test_cli
