#!/bin/sh
# Runs libFuzzer targets one after the other, each on a copy of its corpus
# (tests/fuzz/corpus/<target>/ is only read), and prints the runs each reached.
# From the repository root:
#   bench/fuzz_all.sh [--runs N] [--seconds S] [--jobs J] [TARGET...]
# Each target runs until N runs (-runs) or S seconds (default 60), whichever comes
# first; all nine targets unless some are named. Builds with clang in build-fuzz
# (-DGEOB_FUZZ=ON: libFuzzer, and ASan + UBSan with asserts on in the library too,
# which fuzz_build_instrumented checks). J > 1 runs that many fuzzing processes per
# target (-fork), for machines with the cores; -runs counts one process then. Findings
# (crash-*, leak-*, timeout-* files) land in build-fuzz/findings/<target>/.
set -eu
cd "$(dirname "$0")/.."
seconds=60
jobs=1
runs=
targets=
while [ $# -gt 0 ]; do
    case "$1" in
    --runs) runs=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -*) echo "usage: bench/fuzz_all.sh [--runs N] [--seconds S] [--jobs J] [TARGET...]" >&2; exit 2 ;;
    *) targets="$targets $1"; shift ;;
    esac
done
targets=${targets:-ply off obj stl form pairs detect create pipeline}
build=${GEOB_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DGEOB_FUZZ=ON -DGEOB_BUILD_EXAMPLES=OFF -DGEOB_BUILD_BENCH=OFF \
      -DGEOB_BUILD_PYTHON=OFF >/dev/null
for t in $targets; do
    cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target "fuzz_$t" >/dev/null
done
ctest --test-dir "$build" -R fuzz_build_instrumented --output-on-failure >/dev/null ||
    { echo "geobound: the fuzz build does not instrument the library" >&2; exit 1; }
printf '%-10s %12s %10s %8s  %s\n' target runs runs/s corpus result
for t in $targets; do
    work="$build/fuzz-corpus/$t"
    findings="$build/findings/$t"
    mkdir -p "$work" "$findings"
    cp -n tests/fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
    log="$build/findings/$t.log"
    fork=
    [ "$jobs" -gt 1 ] && fork="-fork=$jobs"
    # one thread inside the library: the fuzzer measures inputs, not OpenMP
    status=ok
    limit=
    [ -n "$runs" ] && limit="-runs=$runs"
    start=$(date +%s)
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 \
        "$build/tests/fuzz_$t" $fork $limit -max_total_time="$seconds" -max_len=8192 \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$findings/" "$work" >"$log" 2>&1 || status="FINDING (see $log)"
    done_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    [ -n "$done_runs" ] || done_runs=$(grep -o '#[0-9]*' "$log" | tail -1 | tr -d '#')
    took=$(( $(date +%s) - start ))
    [ "$took" -gt 0 ] || took=1
    rate=$(( ${done_runs:-0} / took ))
    printf '%-10s %12s %10s %8s  %s\n' "$t" "${done_runs:-?}" "$rate" "$(ls "$work" | wc -l)" "$status"
done
