#!/bin/sh
# geobound batch end to end: a manifest of scans, one of them broken; every scan's
# outputs byte for byte those of the single commands; the summary; a rerun that skips
# what is done and redoes what was damaged; a batch killed in the middle of a scan,
# resumed; and the manifest's errors, named with their lines.
#   test_batch.sh GEOBOUND EXAMPLE_DATA_DIR TMP_DIR
set -u
. "$(dirname "$0")/lib.sh"
take_arguments batch "$@"

# status NAME: the summary's status of scan NAME
status() { awk -F'\t' -v n="$1" '$1 == n { print $2 }' "$tmp/out/summary.tsv"; }

cp "$mesh" "$tmp/demo.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n' > "$tmp/broken.ply"
printf 'i j\n0 100\n5 900\n17 3000\n' > "$tmp/pairs.tsv"
printf 'mesh\tname\tpairs\tsources\ndemo.ply\tdemo\tpairs.tsv\t0,11\nbroken.ply\t\t\t\n# a comment line\n\ndemo.ply\tplain\t\t\n' > "$tmp/manifest.tsv"
run() { "$geobound" batch "$tmp/manifest.tsv" -o "$tmp/out" --samples 60 --threads 1 "$@" 2> "$tmp/batch.err"; }

run
rc=$?
check "one broken scan of three: exit status 1, the number that failed (got $rc)" -- [ "$rc" -eq 1 ]
check "summary: demo ok, broken failed with the parser's reason, plain ok" -- \
    sh -c "[ '$(status demo)' = ok ] && [ '$(status broken)' = failed ] && [ '$(status plain)' = ok ] &&
           grep -q 'broken.ply: line 3: the vertex element has no y property' '$tmp/out/summary.tsv'"
check "summary: vertices, loops, samples and stress of a scan done" -- \
    sh -c "awk -F'\t' '\$1 == \"demo\" && \$4 == 8394 && \$5 == 1 && \$6 == 1 && \$7 == 60 && \$8 > 0 && \$10 > 0' '$tmp/out/summary.tsv' | grep -q ."
"$geobound" build "$tmp/demo.ply" -o "$tmp/single.form" --samples 60 --threads 1 -q
"$geobound" pairs "$tmp/single.form" --pairs "$tmp/pairs.tsv" -o "$tmp/single.tsv" --threads 1 -q
"$geobound" field "$tmp/single.form" --source 11 -o "$tmp/single11.ply" --threads 1 -q
check "the form, the answers and a field byte for byte those of build, pairs and field" -- \
    sh -c "cmp -s '$tmp/single.form' '$tmp/out/demo/demo.form' && cmp -s '$tmp/single.tsv' '$tmp/out/demo/answers.tsv' &&
           cmp -s '$tmp/single11.ply' '$tmp/out/demo/field-11.ply' && [ -s '$tmp/out/demo/field-0.ply' ]"
check "fill.tsv: a header and the scan's one loop, filled" -- \
    sh -c "[ \$(wc -l < '$tmp/out/demo/fill.tsv') -eq 2 ] && awk -F'\t' 'NR == 2 && \$4 == 1' '$tmp/out/demo/fill.tsv' | grep -q ."
check "the broken scan: its log says why, no record of it done" -- \
    sh -c "grep -q 'no y property' '$tmp/out/broken/log.txt' && [ ! -e '$tmp/out/broken/done.tsv' ]"
check "no temporary left anywhere" -- sh -c "! find '$tmp/out' -name '*geobound-tmp*' -o -name '*.tmp' | grep -q ."

# a rerun skips what is done; a damaged output is redone
touch -d '2000-01-01' "$tmp/out/plain/plain.form"
printf 'x' >> "$tmp/out/demo/answers.tsv"
run
rc=$?
check "rerun: the damaged demo redone, plain skipped, broken failed again (exit $rc)" -- \
    sh -c "[ $rc -eq 1 ] && [ '$(status demo)' = ok ] && [ '$(status plain)' = skipped ] && [ '$(status broken)' = failed ] &&
           cmp -s '$tmp/single.tsv' '$tmp/out/demo/answers.tsv'"
check "rerun: the skipped scan's form not written again" -- \
    sh -c "[ \$(find '$tmp/out/plain/plain.form' -newermt '2001-01-01' | wc -l) -eq 0 ]"
run --samples 61
check "other options: nothing skipped" -- sh -c "[ '$(status demo)' = ok ] && [ '$(status plain)' = ok ]"

# killed in the middle of a scan: the summary holds the scans before, the scan's own
# folder no record and no temporary; the rerun does only what is missing
printf 'mesh\tname\nbroken.ply\tfirst\ndemo.ply\tbig\ndemo.ply\tlast\n' > "$tmp/kill.tsv"
rm -rf "$tmp/out"
env --default-signal=INT "$geobound" batch "$tmp/kill.tsv" -o "$tmp/out" --samples 3000 --threads 1 \
    >/dev/null 2>"$tmp/kill.err" &
p=$!
wait_for 60 grep -qs geodesics "$tmp/out/big/.log.txt.tmp"
seen=$?
kill -TERM "$p"
wait "$p"
rc=$?
check "SIGTERM in the middle of a scan (seen: $seen): the batch ends by it (status $rc)" -- \
    sh -c "[ $seen -eq 0 ] && [ $rc -gt 128 ]"
check "killed: the summary has the scan before it, the scan no record, no temporary" -- \
    sh -c "[ '$(status first)' = failed ] && [ -z '$(status big)' ] && [ ! -e '$tmp/out/big/done.tsv' ] &&
           ! find '$tmp/out' -name '*geobound-tmp*' | grep -q ."
"$geobound" batch "$tmp/kill.tsv" -o "$tmp/out" --samples 60 --threads 1 2>/dev/null
check "resumed: big and last done" -- sh -c "[ '$(status big)' = ok ] && [ '$(status last)' = ok ]"

# the manifest's errors, with their lines; usage
printf 'mesh\tname\ndemo.ply\tx\ndemo.ply\tx\n' > "$tmp/twice.tsv"
"$geobound" batch "$tmp/twice.tsv" -o "$tmp/o2" > "$tmp/e.txt" 2>&1
rc=$?
check "two scans of one name: exit 255, both lines named" -- \
    sh -c "[ $rc -eq 255 ] && grep -q 'lines 2 and 3 both name the scan .x.' '$tmp/e.txt' && [ ! -e '$tmp/o2' ]"
printf 'mesh\tcolour\ndemo.ply\tred\n' > "$tmp/unknown.tsv"
"$geobound" batch "$tmp/unknown.tsv" -o "$tmp/o2" > "$tmp/e.txt" 2>&1
check "an unknown column: named, with its line" -- grep -q "line 1: column 'colour' unknown" "$tmp/e.txt"
printf 'name\nx\n' > "$tmp/nomesh.tsv"
"$geobound" batch "$tmp/nomesh.tsv" -o "$tmp/o2" > "$tmp/e.txt" 2>&1
check "no mesh column: said" -- grep -q "no 'mesh' column" "$tmp/e.txt"
printf 'mesh\tname\ndemo.ply\tsummary.tsv\n' > "$tmp/clash.tsv"
"$geobound" batch "$tmp/clash.tsv" -o "$tmp/o2" > "$tmp/e.txt" 2>&1
check "a scan named summary.tsv: refused, with the line" -- grep -q "line 2: 'summary.tsv' cannot name" "$tmp/e.txt"
mkdir -p "$tmp/pairsdir"
printf 'mesh\tpairs\ndemo.ply\tpairsdir\n' > "$tmp/dirpairs.tsv"
"$geobound" batch "$tmp/dirpairs.tsv" -o "$tmp/o4" --samples 40 > /dev/null 2>&1
check "a folder given as the pairs: the scan failed, saying so" -- \
    grep -q "a directory, not a file of pairs" "$tmp/o4/summary.tsv"
printf 'mesh\tsources\ndemo.ply\t0,x\n' > "$tmp/badsource.tsv"
"$geobound" batch "$tmp/badsource.tsv" -o "$tmp/o3" --samples 60 > /dev/null 2>&1
rc=$?
check "a source that is no id: the scan failed with why (exit $rc)" -- \
    sh -c "[ $rc -eq 1 ] && grep -q \"sources: 'x' is not a vertex id\" '$tmp/o3/summary.tsv'"
"$geobound" batch "$tmp/manifest.tsv" > "$tmp/e.txt" 2>&1
rc=$?
check "no -o: a usage error, exit 255" -- sh -c "[ $rc -eq 255 ] && grep -q -- '-o DIR is needed' '$tmp/e.txt'"

summary test_batch
