#!/bin/sh
# The batch engine's cost: 20 scans (the two shipped meshes, alternating) as one
# process with 2 threads against 2 MPI ranks of 1 thread each, in the same run, and
# the one-process batch with 1 thread for the per-scan cost the scaling model of
# docs/distributed.md uses. From the repository root, after a build with MPI:
#   bench/bench_batch.sh [--samples N] [--scans K] [BUILD_DIR]
# Prints each run's wall time, the ratio of the two 2-core runs, and whether their
# forms and answers are the same bytes.
set -eu
samples=500
scans=20
while [ $# -gt 0 ]; do
    case "$1" in
    --samples) samples=$2; shift 2 ;;
    --scans) scans=$2; shift 2 ;;
    *) break ;;
    esac
done
build=${1:-build}
root=$(pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/bench_batch.XXXXXX")
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
cp "$root/examples/data/demosthenes_photoscan_lowres.ply" "$work/demo.ply"
cp "$root/examples/data/makehuman_body.ply" "$work/body.ply"
printf 'i j\n0 100\n5 900\n17 3000\n200 8000\n' > "$work/pairs.tsv"
{
    printf 'mesh\tname\tpairs\tsources\n'
    k=1
    while [ "$k" -le "$scans" ]; do
        if [ $((k % 2)) -eq 1 ]; then m=demo.ply; else m=body.ply; fi
        printf '%s\ts%02d\tpairs.tsv\t%d\n' "$m" "$k" "$k"
        k=$((k + 1))
    done
} > "$work/scans.tsv"

# run NAME COMMAND...: the wall time of the command, in seconds
run() {
    name=$1
    shift
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1 || true
    t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l > "$work/$name.seconds"
}
run one_by_two "$build/geobound" batch "$work/scans.tsv" -o "$work/one_by_two" \
    --samples "$samples" --threads 2
run two_by_one mpirun -np 2 "$build/geobound_mpi" batch "$work/scans.tsv" \
    -o "$work/two_by_one" --samples "$samples" --threads 1
run one_by_one "$build/geobound" batch "$work/scans.tsv" -o "$work/one_by_one" \
    --samples "$samples" --threads 1
a=$(cat "$work/one_by_two.seconds")
b=$(cat "$work/two_by_one.seconds")
c=$(cat "$work/one_by_one.seconds")
same=0
for d in "$work"/one_by_one/s*/; do
    s=$(basename "$d")
    cmp -s "$d/$s.form" "$work/two_by_one/$s/$s.form" && cmp -s "$d/answers.tsv" "$work/two_by_one/$s/answers.tsv" &&
        same=$((same + 1))
done
printf '%d scans, %d samples each\n' "$scans" "$samples"
printf '  1 process x 2 threads  %8.1f s\n' "$a"
printf '  2 ranks x 1 thread     %8.1f s   (%.3f of 1 x 2)\n' "$b" "$(echo "$b / $a" | bc -l)"
printf '  1 process x 1 thread   %8.1f s   (%.2f s a scan)\n' "$c" "$(echo "$c / $scans" | bc -l)"
printf '  2 ranks against 1 x 1 thread: %d of %d scans with the same form and answers bytes\n' \
    "$same" "$scans"
awk -F'\t' 'NR > 1 { n++; s += $9; if ($10 > m) m = $10 } END {
    printf "  per scan (1 x 1 thread): %.2f s on average, peak memory up to %.0f MiB\n", s / n, m }' \
    "$work/one_by_one/summary.tsv"
