"""Fixtures of the geobound Python tests: meshes of known shape, the shipped scan, and
where the build put the C reference program and the command (CTest sets GEOB_*)."""
import os
import pathlib

import numpy as np
import pytest

import geobound

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(os.environ.get("GEOB_EXAMPLE_DATA", ROOT / "examples" / "data"))
SCAN = DATA / "demosthenes_photoscan_lowres.ply"
SANITIZED = os.environ.get("GEOB_SANITIZED") == "1"


def grid(nx, ny, size=2.385, hole=None):
    """A flat nx by ny grid of vertices on [0, size]^2 (z = 0), two triangles a cell;
    `hole` = (i0, i1, j0, j1) leaves out the cells i0 <= i < i1, j0 <= j < j1."""
    xs, ys = np.meshgrid(np.linspace(0, size, nx), np.linspace(0, size, ny), indexing="ij")
    V = np.stack([xs.ravel(), ys.ravel(), np.zeros(nx * ny)], axis=1)
    faces = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            if hole and hole[0] <= i < hole[1] and hole[2] <= j < hole[3]:
                continue
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            faces += [(a, b, c), (a, c, d)]
    return V, np.array(faces, dtype=np.int64)


@pytest.fixture(scope="session")
def plane():
    V, F = grid(21, 21)
    return geobound.Mesh(V, F)


@pytest.fixture(scope="session")
def holed():
    V, F = grid(21, 21, hole=(8, 12, 8, 12))
    return geobound.Mesh(V, F)


@pytest.fixture(scope="session")
def scan():
    return geobound.read_mesh(SCAN)


@pytest.fixture(scope="session")
def scan_model(scan):
    return geobound.Form.build(scan, samples=0)


@pytest.fixture
def tmp(tmp_path):
    return tmp_path
