#!/bin/sh
# Runs every libFuzzer target for N seconds each (default 60), one after the other,
# each on a copy of its corpus (tests/fuzz/corpus/<target>/ is only read), and prints
# the runs each reached. From the repository root:  bench/fuzz_all.sh [N] [JOBS]
# Builds with clang in build-fuzz (-DGEOB_FUZZ=ON: ASan + UBSan + libFuzzer). JOBS > 1
# runs that many fuzzing processes per target (-fork), for machines with the cores.
# Findings (crash-*, leak-*, timeout-* files) land in build-fuzz/findings/<target>/.
set -eu
cd "$(dirname "$0")/.."
seconds=${1:-60}
jobs=${2:-1}
build=${GEOB_FUZZ_BUILD_DIR:-build-fuzz}
targets="ply off obj stl form pairs detect create pipeline"
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DGEOB_FUZZ=ON -DGEOB_BUILD_EXAMPLES=OFF -DGEOB_BUILD_BENCH=OFF >/dev/null
for t in $targets; do
    cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target "fuzz_$t" >/dev/null
done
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
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 \
        "$build/tests/fuzz_$t" $fork -max_total_time="$seconds" -max_len=8192 \
        -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$findings/" "$work" >"$log" 2>&1 || status="FINDING (see $log)"
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    [ -n "$runs" ] || runs=$(grep -o '#[0-9]*' "$log" | tail -1 | tr -d '#')
    rate=$(( ${runs:-0} / seconds ))
    printf '%-10s %12s %10s %8s  %s\n' "$t" "${runs:-?}" "$rate" "$(ls "$work" | wc -l)" "$status"
done
