#!/bin/sh
# pip's route: a venv with the system's packages (numpy, setuptools), the package
# installed into it from python/ offline (the extension built by geobound's CMake build,
# setup.py), then imported from the venv, not from the build tree, and used.
#   test_pip.sh PYTHON SOURCE_DIR WORK_DIR
set -eu
python=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
"$python" -m venv --system-site-packages "$work/venv"
(cd "$work" && "$work/venv/bin/python" -m pip install --no-build-isolation --no-index \
    "$src/python" >"$work/pip.log" 2>&1) || { tail -20 "$work/pip.log"; exit 1; }
cd "$work"
env -u PYTHONPATH "$work/venv/bin/python" - "$src" <<'PY'
import sys
import geobound
import numpy as np
assert geobound.__file__.startswith(sys.prefix), geobound.__file__
mesh = geobound.read_mesh(sys.argv[1] + "/examples/data/demosthenes_photoscan_lowres.ply")
d = mesh.distance(0)
assert d.shape == (mesh.n_verts,) and d[0] == 0 and np.isfinite(d).all()
print(f"pip install ./python into a venv: geobound {geobound.LIBRARY_VERSION} from "
      f"{geobound.__file__}, {mesh.n_verts} distances")
PY
