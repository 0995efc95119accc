#!/bin/sh
# The include graph of the library's modules follows src/README.md: each module's files
# include private headers of modules above it in that table (or its own) only, so the
# graph has no cycle, and the bounds (src/bounds, above fill and form) cannot read a
# form, a fill or an estimate. Fails naming each include that breaks the order, and a
# module that the table does not list.
#   tests/check_modules.sh SOURCE_DIR
set -eu
src=$1/src
order=$(sed -n 's/^| \([a-z]*\)\/ |.*/\1/p' "$src/README.md")
[ -n "$order" ] || { echo "check_modules: no module table in $src/README.md" >&2; exit 1; }
rank() {
    i=0
    for m in $order; do
        [ "$m" = "$1" ] && { echo $i; return; }
        i=$((i + 1))
    done
    echo -1
}
bad=0
for dir in "$src"/*/; do
    module=$(basename "$dir")
    own=$(rank "$module")
    if [ "$own" -lt 0 ]; then
        echo "check_modules: src/$module/ is not in src/README.md's table" >&2
        bad=1
        continue
    fi
    for file in "$dir"*.c "$dir"*.h; do
        [ -f "$file" ] || continue
        for used in $(sed -n 's/^#include "\([a-z]*\)\/.*/\1/p' "$file" | sort -u); do
            r=$(rank "$used")
            if [ "$r" -lt 0 ] || [ "$r" -gt "$own" ]; then
                echo "check_modules: src/$module/$(basename "$file") includes $used/, which" \
                     "src/README.md puts below $module/" >&2
                bad=1
            fi
        done
    done
done
[ "$bad" -eq 0 ] && echo "check_modules: $(echo $order | wc -w) modules, every include upward"
exit $bad
