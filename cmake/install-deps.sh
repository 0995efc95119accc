#!/bin/sh
# Installs, from Debian's archive, what geobound needs and a fresh machine lacks.
#   cmake/install-deps.sh          to build and test: compiler, CMake, OpenBLAS, LAPACKE, libLBFGS,
#                                  CHOLMOD (SuiteSparse), zlib; the locale sources (a test
#                                  reads meshes under a comma locale); Python's headers, numpy
#                                  and pytest for the Python package; doxygen for the API
#                                  reference; Open MPI for geobound_mpi
#   cmake/install-deps.sh eval     also what the evaluation and benchmarks use (Python, numpy,
#                                  scikit-learn, matplotlib)
#   cmake/install-deps.sh --check  installs nothing: names what is missing and exits 1 if
#                                  anything is (nothing to check without dpkg: CMake's own
#                                  checks then say what is missing)
# Packages already installed are left alone; nothing is fetched when none is missing.
set -eu
check=no
if [ "${1:-}" = --check ]; then
    check=yes
    shift
    command -v dpkg-query >/dev/null 2>&1 || exit 0
fi

packages="build-essential cmake pkg-config libopenblas-dev liblapacke-dev liblbfgs-dev libsuitesparse-dev"
# zlib for the PNG pictures; locales: the locale sources test_locale compiles a comma locale from
packages="$packages zlib1g-dev locales"
# the Python package (python/, GEOB_BUILD_PYTHON) and its tests under CTest
packages="$packages python3-dev python3-numpy python3-pytest"
# pip's route to it (python/pyproject.toml, test_pip): a venv, pip, setuptools, wheel
packages="$packages python3-venv python3-pip python3-setuptools python3-wheel"
# doxygen: the API reference (target docs) and test_docs, which fails on an undocumented
# member of geobound.h
packages="$packages doxygen"
# Open MPI: geobound_mpi, the batch across the ranks of a cluster job, and test_mpi
# (optional: without it everything else builds as it does)
packages="$packages libopenmpi-dev openmpi-bin"
if [ "${1:-}" = eval ]; then
    packages="$packages python3 python3-numpy python3-sklearn python3-matplotlib"
fi

missing=""
for p in $packages; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
        missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$check" = yes ]; then
    echo "geobound: missing packages:$missing; tests/run --install-deps (or" \
         "cmake/install-deps.sh) installs them" >&2
    exit 1
fi

if [ "$(id -u)" -eq 0 ]; then
    sudo=""
elif command -v sudo >/dev/null 2>&1; then
    sudo="sudo"
else
    echo "geobound: missing packages:$missing; run as root: apt-get install$missing" >&2
    exit 1
fi
echo "geobound: installing$missing"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing
