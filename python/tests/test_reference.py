"""The package's results equal the C API's bit for bit on the same inputs: the C program
tests/reference.c (built as geob_python_reference) writes raw arrays, compared here with
np.array_equal (NaN-free; inf equals inf); and the command's `pairs` output equals the
package's answers printed with %.17g, but for the bounds: rounded outward, they read
back at or just beyond the package's."""
import os
import subprocess

import numpy as np
import pytest

import geobound
from conftest import SCAN

REFERENCE = os.environ.get("GEOB_REFERENCE")
CLI = os.environ.get("GEOB_CLI")
SOURCES = np.array([0, 4000, 8393], dtype=np.uint32)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    if not REFERENCE or not os.path.exists(REFERENCE):
        pytest.skip("GEOB_REFERENCE (the build's geob_python_reference) is not set: run via ctest")
    out = tmp_path_factory.mktemp("reference")
    rng = np.random.default_rng(11)
    pairs = rng.integers(0, 8394, size=(150, 2)).astype(np.uint32)
    SOURCES.tofile(out / "sources.u32")
    pairs.tofile(out / "pairs.u32")
    subprocess.run([REFERENCE, str(SCAN), str(out)], check=True)

    def read(name, dtype):
        return np.fromfile(out / name, dtype=dtype)

    return read, pairs


def test_distances_bit_for_bit(reference, scan):
    read, _ = reference
    for k, s in enumerate(SOURCES):
        for kind in ("fmm", "exact"):
            d, m, m_h = scan.distance(int(s), geodesics=kind, counts=True)
            assert np.array_equal(d, read(f"{kind}_{k}.f64", np.float64)), (kind, k)
            assert np.array_equal(m, read(f"{kind}_{k}_m.u32", np.uint32))
            assert np.array_equal(m_h, read(f"{kind}_{k}_mh.u32", np.uint32))
    n = scan.n_verts
    D, W = scan.distances(SOURCES, geodesics="fmm", weights=True)
    assert np.array_equal(D.ravel(), read("many_fmm.f64", np.float64))
    assert np.array_equal(W.ravel(), read("many_fmm_w.f64", np.float64))
    E = scan.distances(SOURCES)
    assert np.array_equal(E.ravel(), read("many_exact.f64", np.float64))
    assert D.shape == (3, n)
    print("fmm and exact, single and many sources, counts and weights: equal bit for bit")


def test_fill_bit_for_bit(reference, scan):
    read, _ = reference
    f = scan.fill()
    assert np.array_equal(f.mesh.vertices.ravel(), read("fill_xyz.f64", np.float64))
    assert np.array_equal(f.mesh.faces.ravel(), read("fill_faces.u32", np.uint32))
    print(f"filled mesh of {f.mesh.n_verts} vertices: equal bit for bit")


def test_queries_bit_for_bit(reference, scan_model):
    read, pairs = reference
    fields = ("estimate", "lower", "upper", "error_bound", "holed_geodesic", "fmm_distance")
    for prefix, p, kind in (("pairs", pairs[:2], "exact"), ("pairs_fmm", pairs, "fmm")):
        a = geobound.query_pairs(scan_model, p, geodesics=kind)
        for name in fields:
            assert np.array_equal(getattr(a, name), read(f"{prefix}_{name}.f64", np.float64)), name
        assert np.array_equal(a.exact, read(f"{prefix}_exact.u32", np.uint32).astype(bool))
        assert np.array_equal(a.source, read(f"{prefix}_source.u32", np.uint32))
    F = geobound.query_field(scan_model, int(SOURCES[0]))
    for name in ("estimate", "lower", "upper"):
        assert np.array_equal(getattr(F, name), read(f"field_{name}.f64", np.float64)), name
    print(f"{len(pairs)} pairs (fmm), 2 (exact) and a field: equal bit for bit")


def test_form_bit_for_bit(reference, scan):
    read, _ = reference
    form = geobound.Form.build(scan, samples=60)
    assert np.array_equal(form.embedding.ravel(), read("embedding.f64", np.float64))
    assert np.array_equal(form.samples, read("samples.u32", np.uint32))
    print("a form of 60 samples: embedding equal bit for bit")


def test_cli_pairs_agree(tmp, scan_model):
    if not CLI or not os.path.exists(CLI):
        pytest.skip("GEOB_CLI (the build's geobound) is not set: run via ctest")
    rng = np.random.default_rng(5)
    pairs = rng.integers(0, 8394, size=(100, 2))
    path = tmp / "pairs.tsv"
    np.savetxt(path, pairs, fmt="%d", delimiter="\t", header="i\tj", comments="")
    subprocess.run([CLI, "pairs", str(SCAN), "--pairs", str(path), "-o", str(tmp / "a.tsv"),
                    "--geodesics", "fmm"], check=True, capture_output=True)
    rows = [line.split("\t") for line in (tmp / "a.tsv").read_text().splitlines()[1:]]
    a = geobound.query_pairs(scan_model, pairs, geodesics="fmm")

    def g(x):
        return "inf" if np.isinf(x) else "%.17g" % x

    for p, row in enumerate(rows):
        mine = [str(a.i[p]), str(a.j[p]), g(a.estimate[p]), g(a.holed_geodesic[p]),
                str(int(a.exact[p])), str(geobound.SOURCE_NAMES[a.source[p]]),
                g(a.fmm_distance[p]), str(a.n_edges[p]), str(a.n_rim[p])]
        assert [row[k] for k in (0, 1, 2, 6, 7, 8, 10, 11, 12)] == mine, (p, row, mine)
        # the bounds rounded outward (docs/formats.md): they read back at or beyond the
        # package's, by at most two units of their 17th digit (two doubles)
        lower, upper, err = (float(row[k]) for k in (3, 4, 5))
        for got, want, side in ((lower, a.lower[p], -1), (upper, a.upper[p], 1),
                                (err, a.error_bound[p], 1)):
            assert got == want or 0 <= side * (got - want) <= 2 * np.spacing(want), (p, row, want)
    print(f"geobound pairs and query_pairs agree on {len(rows)} answers, as printed")
