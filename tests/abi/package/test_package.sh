#!/bin/sh
# Install geobound from a build tree to a temporary prefix, then build a program against
# it three ways and run each: CMake's find_package with the shared and with the static
# target (package/CMakeLists.txt), and pkg-config's flags for both libraries.
#   test_package.sh CMAKE BUILD_DIR WORK_DIR C_COMPILER LIBDIR [LINK_FLAGS [CXX_COMPILER]]
# LIBDIR is CMAKE_INSTALL_LIBDIR, relative to the prefix. DESTDIR keeps every file under
# WORK_DIR, even one whose destination would be absolute: the check that none is (the
# Python package goes to lib/pythonX.Y/site-packages of the prefix), and that each
# component installs its own files only.
set -eu
cmake=$1 build=$2 work=$3 cc=$4 libdir=$5 flags=${6:-} cxx=${7:-}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
prefix=/geobound-prefix
root=$work/root
DESTDIR=$root "$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"
inst=$root$prefix
for f in include/geobound.h share/doc/geobound/LICENSE; do
    [ -f "$inst/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
outside=$(find "$root" -type f | grep -v "^$inst/" || true)
[ -z "$outside" ] || { echo "FAIL: installed outside the prefix: $outside"; exit 1; }
echo "installed to $inst, nothing outside it"
# the Python package, where it was built: under the prefix, importable from there
site=$(find "$inst" -path '*/site-packages/geobound/__init__.py' | head -1)
sanitized=$(sed -n 's/^GEOB_SANITIZE:[A-Z]*=//p' "$build/CMakeCache.txt")
if [ -n "$site" ] && [ "${sanitized:-OFF}" != OFF ]; then
    # an instrumented extension needs its sanitizer's runtime preloaded into the
    # interpreter (test_python does that); the plain build checks the import
    echo "the Python package is under the prefix (its import checked in the plain build)"
elif [ -n "$site" ]; then
    site=$(dirname "$(dirname "$site")")
    python=$(cat "$build/python/interpreter.txt")
    got=$(cd "$work" && PYTHONPATH="$site" "$python" -c 'import geobound; print(geobound.__file__)')
    case "$got" in "$site"/*) echo "the Python package imports from $site" ;;
    *) echo "FAIL: import geobound found $got, not the prefix's"; exit 1 ;; esac
fi
# components: each its own files
for component in lib dev python docs; do
    DESTDIR=$work/$component "$cmake" --install "$build" --prefix "$prefix" \
        --component "$component" >/dev/null
done
check_component() { # COMPONENT PATTERN: every file of COMPONENT matches PATTERN
    bad=$(cd "$work/$1$prefix" 2>/dev/null && find . -type f | grep -Ev "$2" || true)
    [ -z "$bad" ] || { echo "FAIL: component $1 installs $bad"; exit 1; }
}
check_component lib '^\./(bin/geobound(_mpi)?|lib[^/]*/libgeobound\.so[.0-9]*)$'
check_component dev '^\./(include/|lib[^/]*/(libgeobound(_mpi)?\.a|cmake/|pkgconfig/))'
check_component python '^\./lib/python[0-9.]+/site-packages/geobound/'
check_component docs '^\./share/doc/'
[ -f "$work/lib$prefix/bin/geobound" ] && [ -f "$work/dev$prefix/include/geobound.h" ] &&
    [ -f "$work/docs$prefix/share/doc/geobound/LICENSE" ] ||
    { echo "FAIL: a component lacks its files"; exit 1; }
echo "components lib, dev, python and docs: each its own files"

echo "== CMake: find_package(geobound), the shared and the static target"
"$cmake" -S "$here" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$inst" \
    -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$work/configure.log" 2>&1 ||
    { cat "$work/configure.log"; exit 1; }
grep "found geobound" "$work/configure.log"
"$cmake" --build "$work/consumer" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
for kind in shared static; do
    echo "-- consumer_$kind"
    "$work/consumer/consumer_$kind"
done
# the shared one runs the installed library, not the build tree's
ldd "$work/consumer/consumer_shared" | grep libgeobound

if [ -n "$cxx" ]; then
    echo "== CMake, a C++-only project"
    "$cmake" -S "$here/cxx" -B "$work/consumer_cxx" -DCMAKE_PREFIX_PATH="$inst" \
        -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$work/configure_cxx.log" 2>&1 ||
        { cat "$work/configure_cxx.log"; exit 1; }
    "$cmake" --build "$work/consumer_cxx" >"$work/build_cxx.log" 2>&1 ||
        { cat "$work/build_cxx.log"; exit 1; }
    "$work/consumer_cxx/consumer_cxx_shared"
    "$work/consumer_cxx/consumer_cxx_static"
fi

if command -v pkg-config >/dev/null 2>&1; then
    echo "== pkg-config geobound"
    export PKG_CONFIG_PATH="$inst/$libdir/pkgconfig"
    # shellcheck disable=SC2046 # pkg-config prints several words
    "$cc" $flags "$here/../clash.c" -o "$work/pc_shared" $(pkg-config --cflags --libs geobound) \
        -lm -Wl,-rpath,"$(pkg-config --variable=libdir geobound)"
    echo "-- shared: pkg-config --cflags --libs geobound"
    "$work/pc_shared"
    # --static: the archive by path (a plain -l would take the shared library)
    # shellcheck disable=SC2046
    "$cc" $flags "$here/../clash.c" -o "$work/pc_static" $(pkg-config --cflags geobound) \
        "$(pkg-config --variable=libdir geobound)/libgeobound.a" \
        $(pkg-config --libs --static geobound | sed 's/-lgeobound//')
    echo "-- static: the archive and pkg-config --libs --static geobound"
    "$work/pc_static"
fi
echo "ok"
