#!/bin/sh
# geobound_mpi batch on 3 ranks of one machine: 8 scans, one of them broken, give the
# one-process batch's outputs byte for byte and its summary rows; killed in the middle
# and run again, it does only what is missing.
#   test_mpi.sh GEOBOUND GEOBOUND_MPI MPIEXEC EXAMPLE_DATA_DIR TMP_DIR
set -u
. "$(dirname "$0")/lib.sh"
geobound=$1
geobound_mpi=$2
mpiexec=$3
data=$4
tmp=$5/mpi
rm -rf "$tmp"
mkdir -p "$tmp"
# root in CI: Open MPI refuses it unless told
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# one machine: ranks beyond its cores, and no network transport to look for
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl=self,vader

# rows FILE: the summary's name, status and reason, sorted
rows() { cut -f1-3 "$1" | sort; }

cp "$data/demosthenes_photoscan_lowres.ply" "$tmp/demo.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n' > "$tmp/broken.ply"
printf 'i j\n0 100\n5 900\n17 3000\n' > "$tmp/pairs.tsv"
{
    printf 'mesh\tname\tpairs\tsources\n'
    printf 'demo.ply\ts1\tpairs.tsv\t0\nbroken.ply\ts2\t\t\n'
    for k in 3 4 5 6 7 8; do printf 'demo.ply\ts%s\tpairs.tsv\t%s\n' "$k" "$k"; done
} > "$tmp/scans.tsv"
options="--samples 40 --threads 1"

"$geobound" batch "$tmp/scans.tsv" -o "$tmp/one" $options 2>/dev/null
one=$?
"$mpiexec" -np 3 "$geobound_mpi" batch "$tmp/scans.tsv" -o "$tmp/three" $options \
    >/dev/null 2>"$tmp/three.err"
three=$?
check "exit status 1 (one scan failed) on one process ($one) and on 3 ranks ($three)" -- \
    sh -c "[ $one -eq 1 ] && [ $three -eq 1 ]"
same=yes
for s in s1 s3 s4 s5 s6 s7 s8; do
    for f in "$s.form" answers.tsv fill.tsv; do
        cmp -s "$tmp/one/$s/$f" "$tmp/three/$s/$f" || same="no: $s/$f"
    done
done
cmp -s "$tmp/one/s5/field-5.ply" "$tmp/three/s5/field-5.ply" || same="no: s5/field-5.ply"
check "3 ranks: every form, answers, fill report and field as one process writes them ($same)" -- \
    [ "$same" = yes ]
check "3 ranks: the summary's rows as one process's, the broken scan with its reason" -- \
    sh -c "[ \"\$(cut -f1-3 '$tmp/one/summary.tsv')\" = \"\$(cut -f1-3 '$tmp/three/summary.tsv')\" ] &&
           grep -q 'no y property' '$tmp/three/summary.tsv'"
"$mpiexec" -np 3 "$geobound_mpi" batch "$tmp/scans.tsv" -o "$tmp/three" $options >/dev/null 2>&1
check "run again: every scan done skipped" -- \
    sh -c "[ \$(awk -F'\t' '\$2 == \"skipped\"' '$tmp/three/summary.tsv' | wc -l) -eq 7 ]"

# killed while the scans run: the rerun does only what is missing
rm -rf "$tmp/kill"
"$mpiexec" -np 3 "$geobound_mpi" batch "$tmp/scans.tsv" -o "$tmp/kill" --samples 1500 --threads 1 \
    >/dev/null 2>&1 &
p=$!
wait_for 120 sh -c "[ \$(ls '$tmp'/kill/*/done.tsv 2>/dev/null | wc -l) -ge 1 ]"
seen=$?
kill -TERM "$p"
wait "$p"
n_done=$(ls "$tmp"/kill/*/done.tsv 2>/dev/null | wc -l)
check "killed with $n_done scans done (seen: $seen): no temporary left" -- \
    sh -c "[ $seen -eq 0 ] && ! find '$tmp/kill' -name '*geobound-tmp*' | grep -q ."
"$mpiexec" -np 3 "$geobound_mpi" batch "$tmp/scans.tsv" -o "$tmp/kill" --samples 1500 --threads 1 \
    >/dev/null 2>&1
n_skipped=$(awk -F'\t' '$2 == "skipped"' "$tmp/kill/summary.tsv" | wc -l)
n_ok=$(awk -F'\t' '$2 == "ok"' "$tmp/kill/summary.tsv" | wc -l)
check "resumed: the $n_done scans done skipped ($n_skipped), the rest done now ($n_ok)" -- \
    sh -c "[ $n_skipped -ge $n_done ] && [ $((n_skipped + n_ok)) -eq 7 ]"

# one form built by the ranks together: the file one process writes, byte for byte
"$geobound" build "$tmp/demo.ply" -o "$tmp/one.form" --samples 150 --threads 1 -q
"$mpiexec" -np 2 "$geobound_mpi" build "$tmp/demo.ply" -o "$tmp/two.form" --samples 150 --threads 1 -q
"$mpiexec" -np 3 "$geobound_mpi" build "$tmp/demo.ply" -o "$tmp/three.form" --samples 150 --threads 1 -q
check "build on 2 and on 3 ranks: the form file of one process, byte for byte" -- \
    sh -c "cmp -s '$tmp/one.form' '$tmp/two.form' && cmp -s '$tmp/one.form' '$tmp/three.form'"
"$geobound" build "$tmp/demo.ply" -o "$tmp/one_exact.form" --samples 40 --geodesics exact --threads 2 -q
"$mpiexec" -np 2 "$geobound_mpi" build "$tmp/demo.ply" -o "$tmp/two_exact.form" --samples 40 \
    --geodesics exact --threads 2 -q
check "build on exact geodesics, 2 ranks of 2 threads: the same bytes as one process of 2" -- \
    cmp -s "$tmp/one_exact.form" "$tmp/two_exact.form"
"$mpiexec" -np 2 "$geobound_mpi" build "$tmp/broken.ply" -o "$tmp/broken.form" > "$tmp/e.txt" 2>&1
rc=$?
check "build of a broken mesh on 2 ranks: exit 1, why, no form" -- \
    sh -c "[ $rc -eq 1 ] && grep -q 'no y property' '$tmp/e.txt' && [ ! -e '$tmp/broken.form' ]"

summary test_mpi
