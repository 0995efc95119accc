#!/bin/sh
# Every C source is laid out as .clang-format says (docs/contributing.md): fails naming
# each file clang-format would change, and how to fix it. Run only with the clang-format
# the layout was made with (its major version is in CMake's GEOB_CLANG_FORMAT check).
#   tests/check_format.sh CLANG_FORMAT SOURCE_DIR
set -eu
format=$1
cd "$2"
if [ -d .git ] || [ -f .git ]; then
    files=$(git ls-files '*.c' '*.h')
else
    files=$(find include src tests bench examples python -name '*.[ch]' | sort)
fi
bad=0
n=0
for f in $files; do
    case $f in tests/data/*) continue ;; esac
    n=$((n + 1))
    if ! "$format" --style=file "$f" | cmp -s "$f" -; then
        echo "check_format: $f is not laid out as .clang-format says ($format -i $f)" >&2
        bad=1
    fi
done
[ "$bad" -eq 0 ] && echo "check_format: $n files as .clang-format says"
exit $bad
