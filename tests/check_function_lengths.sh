#!/bin/sh
# No function in the library's sources runs over 120 lines, from the first line of its
# signature to its closing brace (docs/contributing.md): a longer one is split along the
# comments that head its phases. Functions are found by the layout the sources keep:
# the signature starts at column 0, the body's braces stand alone at column 0. Fails
# naming each function over the limit, with its file and line.
#   tests/check_function_lengths.sh SOURCE_DIR [LIMIT]
set -eu
limit=${2:-120}
files=$(find "$1/src" -name '*.c' | sort)
[ -n "$files" ] || { echo "check_function_lengths: no sources under $1/src" >&2; exit 1; }
# shellcheck disable=SC2086
awk -v limit="$limit" '
    FNR == 1 { start = 0; signature = 0 }
    # outside a body: a signature starts at a name in column 0 and runs to the brace;
    # blank lines, comments, directives and declarations end what came before
    !start && (/^$/ || /^#/ || /^\// || /^ \*/ || /;[ \t]*$/ || /\*\/[ \t]*$/) { signature = 0; next }
    !start && /^[A-Za-z_]/ && !signature { signature = FNR; name = $0 }
    /^\{/ && !start { start = signature ? signature : FNR }
    /^\}/ && start {
        n = FNR - start + 1
        if (n > limit) {
            sub(/\(.*/, "", name)
            printf "check_function_lengths: %s:%d: %s is %d lines (at most %d)\n",
                   FILENAME, start, name, n, limit > "/dev/stderr"
            bad = 1
        }
        if (n > longest) longest = n
        start = 0; signature = 0; count++
    }
    END {
        if (!bad) printf "check_function_lengths: %d functions, the longest %d lines\n", count, longest
        exit bad
    }' $files
