#!/bin/sh
# One form built on 2 MPI ranks of 1 thread against one process of 2 threads, in the
# same run, at the paper's setting: makehuman_body subdivided twice (214,050 vertices,
# bench_build --write-mesh), 3,707 samples; then one process of 1 thread, whose form the
# ranks' must equal byte for byte. From the repository root, after a build with MPI:
#   bench/bench_mpi_build.sh [--samples N] [BUILD_DIR]
# Prints each build's wall time and peak resident memory (GNU time: for mpirun, the
# largest rank's), and whether the forms are the same bytes.
set -eu
samples=3707
if [ "${1:-}" = --samples ]; then samples=$2; shift 2; fi
build=${1:-build}
work=$(mktemp -d "${TMPDIR:-/tmp}/bench_mpi_build.XXXXXX")
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
"$build/bench/bench_build" --write-mesh "$work/body.ply" >/dev/null
timed() { /usr/bin/time -f "%e %M" -o "$work/time" "$@" >/dev/null 2>&1; cat "$work/time"; }
uptime
set -- $(timed "$build/geobound" build "$work/body.ply" -o "$work/t2.form" --samples "$samples" --threads 2 -q)
printf '1 process x 2 threads  %8.1f s  %6.0f MiB\n' "$1" "$(echo "$2 / 1024" | bc -l)"
t2=$1
set -- $(timed mpirun -np 2 "$build/geobound_mpi" build "$work/body.ply" -o "$work/r2.form" \
    --samples "$samples" --threads 1 -q)
printf '2 ranks x 1 thread     %8.1f s  %6.0f MiB  (%.3f of 1 x 2)\n' "$1" \
    "$(echo "$2 / 1024" | bc -l)" "$(echo "$1 / $t2" | bc -l)"
set -- $(timed "$build/geobound" build "$work/body.ply" -o "$work/t1.form" --samples "$samples" --threads 1 -q)
printf '1 process x 1 thread   %8.1f s  %6.0f MiB\n' "$1" "$(echo "$2 / 1024" | bc -l)"
uptime
if cmp -s "$work/t1.form" "$work/r2.form"; then
    echo "the 2 ranks' form: the same bytes as 1 process x 1 thread's"
else
    echo "the 2 ranks' form DIFFERS from 1 process x 1 thread's"
    exit 1
fi
