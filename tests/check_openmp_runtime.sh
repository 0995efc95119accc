#!/bin/sh
# Under ThreadSanitizer (clang, libomp, archer) CHOLMOD's OpenMP must run on libomp, whose
# synchronisation archer shows TSan: Debian's CHOLMOD links GCC's libgomp, which is
# loaded beside libomp and not instrumented, but its GOMP_parallel entry point must bind
# to libomp's (libomp implements GCC's OpenMP ABI and comes first in the load order).
# Fails naming the library it bound to otherwise.
#   check_openmp_runtime.sh PROGRAM   (a program linked with the library)
set -eu
bound=$(LD_BIND_NOW=1 LD_DEBUG=bindings "$1" 2>&1 >/dev/null |
        sed -n "s/.*binding file \([^ ]*libcholmod[^ ]*\) \[0\] to \([^ ]*\) \[0\]: normal symbol \`GOMP_parallel'.*/\2/p" |
        head -1)
if [ -z "$bound" ]; then
    echo "check_openmp_runtime: CHOLMOD calls no GOMP_parallel here (nothing to account for)"
    exit 0
fi
case "$bound" in
*libomp*) echo "check_openmp_runtime: CHOLMOD's GOMP_parallel runs on $bound (archer sees it)" ;;
*) echo "check_openmp_runtime: CHOLMOD's GOMP_parallel binds to $bound, not libomp:" \
        "TSan cannot see its synchronisation"; exit 1 ;;
esac
