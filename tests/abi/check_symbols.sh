#!/bin/sh
# The libraries as installed export the public API and nothing else: every global
# symbol defined in the static and the shared library is a function declared GEOB_API
# in geobound.h, and every such function is defined in both. An internal symbol left
# global would clash with a program's own function of that name (issue: mesh_copy).
#   check_symbols.sh NM HEADER STATIC_LIBRARY SHARED_LIBRARY
set -eu
nm=$1 header=$2 static=$3 shared=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# one declaration a line: GEOB_API <type> [*]geob_name(...
n_decl=$(grep -c '^GEOB_API ' "$header")
sed -n 's/^GEOB_API[^(]*[ *]\(geob_[A-Za-z0-9_]*\)(.*/\1/p' "$header" | sort -u >"$tmp/api"
n_api=$(wc -l <"$tmp/api")
if [ "$n_decl" -ne "$n_api" ]; then
    echo "check_symbols: $n_decl GEOB_API lines in $header but $n_api names read from them"
    exit 1
fi
echo "public API: $n_api functions declared GEOB_API in $(basename "$header")"

status=0
check() { # what, file of defined global symbols
    sort -u "$2" >"$2.sorted"
    extra=$(comm -23 "$2.sorted" "$tmp/api")
    missing=$(comm -13 "$2.sorted" "$tmp/api")
    echo "$1: $(wc -l <"$2.sorted") global symbols defined"
    if [ -n "$extra" ]; then
        echo "$1: FAIL: exported but not public API:"
        echo "$extra" | sed 's/^/    /'
        status=1
    fi
    if [ -n "$missing" ]; then
        echo "$1: FAIL: declared GEOB_API but not exported:"
        echo "$missing" | sed 's/^/    /'
        status=1
    fi
    [ -z "$extra" ] && [ -z "$missing" ] && echo "$1: ok, exactly the public API"
    return 0
}
# "addr type name" lines; the archive's member headers have one field
"$nm" -g --defined-only "$static" | awk 'NF == 3 { print $3 }' >"$tmp/static"
check "static $(basename "$static")" "$tmp/static"
"$nm" -D --defined-only "$shared" | awk 'NF == 3 { print $3 }' >"$tmp/shared"
check "shared $(basename "$shared")" "$tmp/shared"
exit $status
