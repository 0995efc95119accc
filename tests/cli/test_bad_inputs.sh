#!/bin/sh
# Bad input to every command, case after case: broken meshes of each format, damaged
# forms, files that are not files, wrong ids, wrong options. Each case must exit with 1
# (the input is wrong), 2 (the command line is) or 255 (batch's own error), say what is
# wrong in one line (a command-line error adds the usage and where to find more), print
# nothing on stdout, and leave the output directory as it was: old outputs intact, no new
# file, no temporary.
#   test_bad_inputs.sh GEOBOUND EXAMPLE_DATA_DIR TMP_DIR
set -u
. "$(dirname "$0")/lib.sh"
take_arguments bad_inputs "$@"
mkdir -p "$tmp/in" "$tmp/out" "$tmp/old"
in=$tmp/in
out=$tmp/out

# the outputs every case may aim at, with their old contents kept aside to compare
printf 'old answers\n' > "$tmp/old/old.tsv"
printf 'old mesh\n' > "$tmp/old/old.ply"
printf 'old form\n' > "$tmp/old/old.form"
"$geobound" build "$mesh" -o "$in/good.form" --samples 20 -q || exit 1
printf 'i\tj\n0\t5\n' > "$in/pairs.tsv"

# bad CODE NEEDLE -- command...: the case behaves (see the top) and its message holds NEEDLE
cases=0
bad() {
    want=$1
    needle=$2
    shift 3
    cases=$((cases + 1))
    rm -rf "$out"
    cp -r "$tmp/old" "$out"
    "$@" >"$tmp/stdout" 2>"$tmp/stderr"
    code=$?
    lines=$(grep -cv '^usage: \|^(geobound help' "$tmp/stderr")
    first=$(head -1 "$tmp/stderr")
    why=""
    [ "$code" -eq "$want" ] || why="exit $code, not $want;"
    [ "$lines" -eq 1 ] || why="$why $lines lines of message;"
    case $first in "geobound: "*) ;; *) why="$why the message does not start 'geobound: ';" ;; esac
    printf '%s' "$first" | grep -qF -- "$needle" || why="$why no '$needle' in the message;"
    [ -s "$tmp/stdout" ] && why="$why output on stdout;"
    [ "$(ls -A "$out" | sort | tr '\n' ' ')" = "old.form old.ply old.tsv " ] ||
        why="$why the output directory holds $(ls -A "$out" | tr '\n' ' ');"
    for f in old.tsv old.ply old.form; do
        cmp -s "$out/$f" "$tmp/old/$f" || why="$why $f changed;"
    done
    if [ -z "$why" ]; then
        passed "$first"
    else
        failed "${why# }: $*"
        sed 's/^/     /' "$tmp/stderr" | head -5
    fi
}

# ---- meshes: each format's ways of being broken ----------------------------------------
ply='ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n'
mk() { printf "$2" > "$in/$1"; }
mk ply_no_end.ply 'ply\nformat ascii 1.0\nelement vertex 3\n'
mk ply_format.ply 'ply\nformat ebcdic 1.0\nend_header\n'
mk ply_short.ply "$ply"'0 0 0\n1 0 0\n'
mk ply_extra.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n'
mk ply_nan.ply "$ply"'0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n'
mk ply_inf.ply "$ply"'0 0 inf\n1 0 0\n0 1 0\n3 0 1 2\n'
mk ply_huge.ply "$ply"'0 0 1e300\n1 0 0\n0 1 0\n3 0 1 2\n'
mk ply_negative_id.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n'
mk ply_range.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n'
mk ply_two_corners.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n2 0 1\n'
mk ply_repeated.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n3 0 0 1\n'
mk ply_word.ply "$ply"'0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n'
mk ply_no_x.ply 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float y\nproperty float z\nend_header\n0 0\n1 0\n0 1\n'
mk ply_count_overflow.ply 'ply\nformat ascii 1.0\nelement vertex 99999999999999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n'
mk ply_count_big.ply 'ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n'
mk ply_binary_cut.ply 'ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0'
mk ply_list_float.ply 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list float int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n'
mk ply_no_faces.ply 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n'
mk off_header.off 'OFF\n'
mk off_short.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n'
mk off_negative.off 'OFF\n-3 1 0\n'
mk off_overflow.off 'OFF\n18446744073709551615 1 0\n'
mk off_range.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n'
mk off_word.off 'OFF\n3 1 0\n0 0 0\n1 0 zz\n0 1 0\n3 0 1 2\n'
mk off_face_short.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n'
mk off_zero_corners.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n0\n'
mk obj_range.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n'
mk obj_zero.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n'
mk obj_back_too_far.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n'
mk obj_two_coords.obj 'v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
mk obj_nan.obj 'v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n'
mk obj_two_corners.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n'
mk obj_texture_word.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n'
mk obj_no_faces.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\n'
mk stl_cut.stl 'solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n'
mk stl_nan.stl 'solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n'
{ head -c 80 /dev/zero; printf '\005\000\000\000'; head -c 50 /dev/zero; } > "$in/stl_binary_cut.stl"
head -c 5000 /dev/urandom > "$in/random.bin"
: > "$in/empty.ply"
expect_line() { # the message of each broken mesh, as build reports it
    bad 1 "$2" -- "$geobound" build "$in/$1" -o "$out/old.form" --samples 4
}
expect_line ply_no_end.ply "line 3: the file ends before end_header"
expect_line ply_format.ply "line 2: unknown PLY format 'ebcdic'"
expect_line ply_short.ply "line 11: expected 3 vertices, the file ends after 2"
expect_line ply_extra.ply "line 14: data after the last element"
expect_line ply_nan.ply "line 10: vertex 0 has a non-finite coordinate"
expect_line ply_inf.ply "line 10: vertex 0 has a non-finite coordinate"
expect_line ply_huge.ply "line 10: vertex 0 has a coordinate beyond"
expect_line ply_negative_id.ply "line 13: face 0 uses vertex -1 of 3"
expect_line ply_range.ply "line 13: face 0 uses vertex 3 of 3"
expect_line ply_two_corners.ply "line 13: face 0 has 2 vertices"
expect_line ply_repeated.ply "line 13: face 0 uses vertex 0 twice"
expect_line ply_word.ply "line 13: face 0: vertex index 'x' is not an integer"
expect_line ply_no_x.ply "line 3: the vertex element has no x property"
expect_line ply_count_overflow.ply "line 3: element count '99999999999999999999'"
expect_line ply_count_big.ply "expected 1000000000 vertices, the file ends after 1"
expect_line ply_binary_cut.ply "byte 115: expected 3 vertices, the file ends after 0"
expect_line ply_list_float.ply "line 8: list count type 'float' is not an integer type"
expect_line ply_no_faces.ply "no faces: no surface to sample"
expect_line off_header.off "line 1: the file ends before the counts"
expect_line off_short.off "line 4: expected 3 vertices, the file ends after 2"
expect_line off_negative.off "line 2: vertex count '-3' is not a non-negative integer"
expect_line off_overflow.off "line 2: vertex count '18446744073709551615'"
expect_line off_range.off "line 6: face 0 uses vertex 5 of 3"
expect_line off_word.off "line 4: vertex 1: 'zz' is not a number"
expect_line off_face_short.off "line 6: face 0 says 3 vertices but the line has 2"
expect_line off_zero_corners.off "line 6: face 0 has 0 vertices"
expect_line obj_range.obj "line 4: face 0 uses vertex 4 of 3"
expect_line obj_zero.obj "line 4: face 0: vertex index 0"
expect_line obj_back_too_far.obj "line 4: face 0 uses vertex -5 of 3"
expect_line obj_two_coords.obj "line 1: vertex 1 has 2 coordinates"
expect_line obj_nan.obj "line 3: vertex 3 has a non-finite coordinate"
expect_line obj_two_corners.obj "line 4: face 0 has 2 vertices"
expect_line obj_texture_word.obj "line 4: face 0: corner '1/x'"
expect_line obj_no_faces.obj "no faces: no surface to sample"
expect_line stl_cut.stl "line 6: the file ends inside facet 0"
expect_line stl_nan.stl "line 5: vertex 1 has a non-finite coordinate"
expect_line stl_binary_cut.stl "byte 134: the file ends inside triangle 1"
expect_line random.bin "not a PLY, OFF, OBJ or STL file"
expect_line empty.ply "empty.ply: not a PLY file"

# ---- forms: damaged, cut, from elsewhere ---------------------------------------------
size=$(wc -c < "$in/good.form")
head -c $((size - 1)) "$in/good.form" > "$in/cut.form"
head -c 40 "$in/good.form" > "$in/header_cut.form"
cp "$in/good.form" "$in/flipped.form"
printf '\377' | dd of="$in/flipped.form" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
{ printf 'GEOBFORM\011\000\000\000'; tail -c +13 "$in/good.form"; } > "$in/newer.form"
{ printf 'GEOBFORN'; tail -c +9 "$in/good.form"; } > "$in/magic.form"
bad 1 "cut.form: truncated form file" -- "$geobound" query "$in/cut.form" 0 5
bad 1 "header_cut.form" -- "$geobound" query "$in/header_cut.form" 0 5
bad 1 "flipped.form: damaged form file" -- "$geobound" pairs "$in/flipped.form" --pairs "$in/pairs.tsv" -o "$out/old.tsv"
bad 1 "newer.form: form format version 9 is newer than this geobound's" -- "$geobound" field "$in/newer.form" --source 0 -o "$out/old.ply"
bad 1 "magic.form: not a PLY, OFF, OBJ or STL file" -- "$geobound" query "$in/magic.form" 0 5

# ---- files that are not meshes, outputs that cannot be ---------------------------------
bad 1 "none.ply: cannot open" -- "$geobound" build "$in/none.ply" -o "$out/old.form"
bad 1 "not a regular file (a directory)" -- "$geobound" build "$in" -o "$out/old.form"
if mkfifo "$in/fifo.ply" 2>/dev/null; then
    bad 1 "not a regular file (a fifo)" -- timeout 20 "$geobound" build "$in/fifo.ply" -o "$out/old.form"
fi
bad 1 "cannot create a temporary file beside it" -- "$geobound" build "$mesh" -o "$out/no/dir/x.form"
bad 1 "is a directory" -- "$geobound" distance "$mesh" --source 0 --tsv "$out"
bad 2 "the same file" -- "$geobound" distance "$mesh" --source 0 --tsv "$out/old.ply" -o "$out/old.ply"

# ---- the command line ------------------------------------------------------------------
bad 2 "--samples: 'abc' is not an integer" -- "$geobound" build "$mesh" -o "$out/old.form" --samples abc
bad 2 "--samples: '-1' is not an integer" -- "$geobound" build "$mesh" -o "$out/old.form" --samples -1
bad 2 "--samples 3: an embedding in R^3 needs at least 4 samples" -- "$geobound" build "$mesh" -o "$out/old.form" --samples 3
bad 2 "--dim: '0' is not an integer in 1..16" -- "$geobound" build "$mesh" -o "$out/old.form" --dim 0
bad 2 "--dim: '17' is not an integer in 1..16" -- "$geobound" build "$mesh" -o "$out/old.form" --dim 17
bad 2 "--threads: '-1' is not an integer" -- "$geobound" build "$mesh" -o "$out/old.form" --threads -1
bad 2 "--max-iter: '-1' is not an integer" -- "$geobound" build "$mesh" -o "$out/old.form" --max-iter -1
bad 2 "--rel-tol -1: a number >= 0" -- "$geobound" build "$mesh" -o "$out/old.form" --rel-tol -1
bad 2 "--solver newton: use lbfgs or smacof" -- "$geobound" build "$mesh" -o "$out/old.form" --solver newton
bad 2 "--geodesics" -- "$geobound" build "$mesh" -o "$out/old.form" --geodesics straight
bad 2 "--memory-limit 0.5: under 1K" -- "$geobound" build "$mesh" -o "$out/old.form" --memory-limit 0.5
bad 2 "a size such as 500M" -- "$geobound" build "$mesh" -o "$out/old.form" --memory-limit lots
bad 1 "over the memory limit of 0.009766 MiB" -- "$geobound" build "$mesh" -o "$out/old.form" --memory-limit 10K
bad 2 "-o FORM is needed" -- "$geobound" build "$mesh"
bad 2 "one mesh at a time" -- "$geobound" build "$mesh" "$mesh" -o "$out/old.form"
bad 2 "unknown or ambiguous option '--fast'" -- "$geobound" build "$mesh" -o "$out/old.form" --fast
bad 2 "--embedded-mesh needs an embedding" -- "$geobound" build "$mesh" -o "$out/old.form" --samples 0 --embedded-mesh "$out/old.ply"
bad 2 "unknown command 'bulid'; did you mean 'build'?" -- "$geobound" bulid "$mesh"
bad 2 "vertex 99999 does not exist" -- "$geobound" distance "$mesh" --source 99999 --tsv "$out/old.tsv"
bad 2 "'-1' is not a vertex id" -- "$geobound" distance "$mesh" --source -1 --tsv "$out/old.tsv"
bad 2 "'x' is not a vertex id" -- "$geobound" distance "$mesh" --source x --tsv "$out/old.tsv"
bad 2 "--source V is needed" -- "$geobound" distance "$mesh" --tsv "$out/old.tsv"
bad 2 "--source needs a value" -- "$geobound" distance "$mesh" --source
printf 'i\tj\n0\tfive\n' > "$in/word_pairs.tsv"
printf 'i\tj\n0\t5\n0\t99999\n' > "$in/range_pairs.tsv"
printf 'i\n0\n' > "$in/one_column.tsv"
bad 1 "word_pairs.tsv: line 2" -- "$geobound" pairs "$in/good.form" --pairs "$in/word_pairs.tsv" -o "$out/old.tsv"
bad 1 "range_pairs.tsv: line 3" -- "$geobound" pairs "$in/good.form" --pairs "$in/range_pairs.tsv" -o "$out/old.tsv"
bad 1 "one_column.tsv: line 1: one column only" -- "$geobound" pairs "$in/good.form" --pairs "$in/one_column.tsv" -o "$out/old.tsv"
bad 1 "a directory, not a file of pairs" -- "$geobound" pairs "$in/good.form" --pairs "$in" -o "$out/old.tsv"
bad 1 "no_pairs.tsv: cannot open" -- "$geobound" pairs "$in/good.form" --pairs "$in/no_pairs.tsv" -o "$out/old.tsv"
bad 2 "--bounds" -- "$geobound" pairs "$in/good.form" --pairs "$in/pairs.tsv" -o "$out/old.tsv" --bounds loose
bad 2 "vertex 99999 does not exist" -- "$geobound" query "$in/good.form" 0 99999
bad 2 "two vertex ids I J are needed" -- "$geobound" query "$in/good.form" 0
bad 2 "vertex 99999 does not exist" -- "$geobound" field "$in/good.form" --source 99999 -o "$out/old.ply"
bad 2 "-o FILLED.ply is needed" -- "$geobound" fill "$mesh"
bad 2 "vertex 99999 does not exist" -- "$geobound" path "$mesh" 0 99999 -o "$out/old.tsv"
bad 255 "manifest.tsv: cannot open" -- "$geobound" batch "$in/manifest.tsv" -o "$out/batch"

summary "test_bad_inputs: $cases cases"
