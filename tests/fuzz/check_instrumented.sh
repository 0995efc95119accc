#!/bin/sh
# Whether a fuzz build (GEOB_FUZZ) instruments the library itself, not only the
# harnesses: every object of the library references AddressSanitizer and libFuzzer's
# coverage, and the asserts are compiled in (some object calls __assert_fail).
#   check_instrumented.sh OBJECT...
set -u
nm=${NM:-nm}
asserts=0
for o in "$@"; do
    syms=$("$nm" "$o" 2>/dev/null) || { echo "FAIL $o: nm cannot read it"; exit 1; }
    printf '%s\n' "$syms" | grep -q __asan_ || { echo "FAIL $o: no AddressSanitizer"; exit 1; }
    printf '%s\n' "$syms" | grep -q __sanitizer_cov || { echo "FAIL $o: no fuzzer coverage"; exit 1; }
    printf '%s\n' "$syms" | grep -q __assert_fail && asserts=$((asserts + 1))
done
[ "$asserts" -gt 0 ] || { echo "FAIL no object calls __assert_fail: NDEBUG is on"; exit 1; }
echo "ok   $# library objects under ASan with fuzzer coverage, asserts in $asserts"
