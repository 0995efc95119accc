"""Distances from one and many sources: analytic answers on a plane, scaling, the many-
sources calls against the single ones, progress callbacks, cancelling and Ctrl-C."""
import _thread
import threading
import time

import numpy as np
import pytest

import geobound
from conftest import grid


def test_exact_on_plane_is_euclidean(plane):
    V = plane.vertices
    for source in (0, 220, 437):
        d = plane.distance(source)
        euclid = np.linalg.norm(V - V[source], axis=1)
        assert np.max(np.abs(d - euclid)) < 1e-12 * 2.385
    fmm = plane.distance(220, geodesics="fmm")
    euclid = np.linalg.norm(V - V[220], axis=1)
    away = euclid > 0
    rel = np.abs(fmm - euclid)[away] / euclid[away]
    assert rel.max() < 0.02
    print(f"exact = |p - q| to 1e-12 on a plane; fmm within {100 * rel.max():.2f} %")


def test_geodesic_path_on_plane_is_the_segment(plane):
    V = plane.vertices
    for source, target in ((0, 440), (23, 400), (220, 5)):
        length, points = plane.geodesic_path(source, target)
        chord = np.linalg.norm(V[target] - V[source])
        assert points.shape[1] == 3 and points.dtype == np.float64 and len(points) >= 2
        assert np.array_equal(points[0], V[source]) and np.array_equal(points[-1], V[target])
        assert abs(length - chord) <= 1e-13 * chord
        along = (V[target] - V[source]) / chord
        off = points - V[source]
        off -= np.outer(off @ along, along)
        assert np.abs(off).max() < 1e-12 * 2.385
        assert abs(length - plane.distance(source)[target]) <= 1e-13 * chord
    print("geodesic_path on a plane: the straight segment, its length to 1e-13")


def test_geodesic_path_around_a_hole(holed):
    source, target = 10 * 21 + 5, 10 * 21 + 15  # either side of the square hole
    length, points = holed.geodesic_path(source, target)
    same, again, ends = holed.geodesic_path(source, target, edges=True)
    assert same == length and np.array_equal(again, points) and ends.dtype == np.uint32
    assert tuple(ends[0]) == (source, source) and tuple(ends[-1]) == (target, target)
    a, b = holed.vertices[ends[:, 0]], holed.vertices[ends[:, 1]]
    t = np.einsum("ij,ij->i", points - a, b - a) / np.maximum(np.einsum("ij,ij->i", b - a, b - a),
                                                             1e-300)
    assert ((t >= -1e-12) & (t <= 1 + 1e-12)).all()
    assert np.abs(a + t[:, None] * (b - a) - points).max() < 1e-12  # each on its edge
    V = holed.vertices
    assert length > 1.05 * np.linalg.norm(V[target] - V[source])
    assert abs(length - np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1))) < 1e-12
    assert abs(length - holed.distance(source)[target]) < 1e-12 * length


def test_geodesic_path_refusals(plane):
    two = geobound.Mesh(np.vstack([plane.vertices, plane.vertices + [5, 0, 0]]),
                        np.vstack([plane.faces, plane.faces + len(plane.vertices)]))
    length, points = two.geodesic_path(0, len(plane.vertices))
    assert length == np.inf and points.shape == (0, 3)
    with pytest.raises(ValueError, match="target"):
        plane.geodesic_path(0, 10**6)
    with pytest.raises(TypeError):
        plane.geodesic_path(True, 3)


def test_several_sources_and_targets(scan):
    both = scan.distance([5, 900])
    assert np.max(np.abs(both - np.minimum(scan.distance(5), scan.distance(900)))) < 1e-12
    # the order of the sources, and a repeat, change only the rounding
    assert np.allclose(scan.distance(np.array([900, 5, 900])), both, rtol=1e-12, atol=0)
    d, m, m_h = scan.distance([5, 900], geodesics="fmm", counts=True)
    assert d[5] == 0 and d[900] == 0 and m[900] == 0 and (m_h <= m).all()
    full = scan.distance(5)
    picked = scan.distance(5, targets=[900, 17, 900])
    assert np.array_equal(picked, full[[900, 17, 900]])
    d, m, m_h = scan.distance(5, counts=True, targets=np.array([3, 4]))
    assert d.shape == m.shape == m_h.shape == (2,)
    with pytest.raises(ValueError, match="one source"):
        scan.distance([5, 900], counts=True)
    with pytest.raises(ValueError, match="no vertex ids"):
        scan.distance([])
    with pytest.raises(ValueError, match="targets"):
        scan.distance(5, targets=[10**7])
    print("several sources: the smaller of the two runs to 1e-12; targets pick the values")


def test_scaling_scales_distances():
    V, F = grid(15, 11)
    a = geobound.Mesh(V, F).distance(3, geodesics="fmm")
    b = geobound.Mesh(2.5 * V, F).distance(3, geodesics="fmm")
    assert np.allclose(b, 2.5 * a, rtol=1e-13, atol=0)
    print("scaling the mesh by 2.5 scales fast marching by 2.5")


def test_counts_around_a_hole(holed):
    d, m, m_h = holed.distance(8 * 21 + 10, geodesics="fmm", counts=True)
    assert d.dtype == np.float64 and m.dtype == np.uint32 and m_h.dtype == np.uint32
    assert m[8 * 21 + 10] == 0 and (m_h <= m).all()
    across = 12 * 21 + 10  # the far side of the hole: the path hugs its rim
    assert m_h[across] > 0
    de, me, mhe = holed.distance(8 * 21 + 10, counts=True)
    assert de[across] <= d[across] and mhe[across] > 0
    print(f"across the hole: m = {m[across]}, m_h = {m_h[across]} (fmm), m_h = {mhe[across]} (exact)")


@pytest.mark.parametrize("geodesics", ["fmm", "exact"])
def test_many_equals_single(scan, geodesics):
    sources = np.array([0, 17, 4000, 8393], dtype=np.int32)
    D = scan.distances(sources, geodesics=geodesics)
    assert D.shape == (4, scan.n_verts) and D.flags.c_contiguous
    for r, s in enumerate(sources):
        assert np.array_equal(D[r], scan.distance(int(s), geodesics=geodesics))
    D1 = scan.distances(sources, geodesics=geodesics, threads=1)
    assert np.array_equal(D, D1)
    print(f"{geodesics}: the many-sources rows equal the single calls bit for bit, any threads")


def test_weights(scan):
    D, W = scan.distances([0, 5], geodesics="fmm", weights=True)
    _, m, m_h = scan.distance(0, geodesics="fmm", counts=True)
    ok = m > 0
    assert np.allclose(W[0][ok], 1 - m_h[ok] / m[ok], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="weights"):
        scan.distances([0], weights=True)
    print("weights are 1 - m_h / m")


def test_bad_arguments(plane):
    for call, needle in [
        (lambda: plane.distance(441), "source: 441 is not a vertex id"),
        (lambda: plane.distance(-1), "source: -1"),
        (lambda: plane.distance(0, geodesics="dijkstra"), "geodesics: 'dijkstra'"),
        (lambda: plane.distances([[0, 1]]), "sources: shape (1, 2)"),
        (lambda: plane.distances([0.5]), "sources: dtype float64"),
        (lambda: plane.distances([0, 999]), "sources: [1] = 999 is not a vertex id"),
        (lambda: plane.distances([0], threads=-2), "threads: -2"),
    ]:
        with pytest.raises(ValueError) as e:
            call()
        assert needle in str(e.value), str(e.value)
    with pytest.raises(TypeError, match="source: a vertex id"):
        plane.distance(1.5)
    with pytest.raises(TypeError, match="progress"):
        plane.distances([0], progress=3)
    assert plane.distances([]).shape == (0, plane.n_verts)
    print("bad sources, geodesics and threads are refused by name")


def test_progress_reports(scan):
    seen = []
    # a report after every source: as many reports on a fast machine as on a slow one
    D = scan.distances(np.arange(0, 8000, 40), geodesics="fmm", threads=1, progress_interval=0,
                       progress=lambda stage, fraction, stress: seen.append((stage, fraction)))
    assert D.shape == (200, scan.n_verts)
    assert len(seen) == 200 and all(s == "fmm" for s, _ in seen)
    fractions = [f for _, f in seen]
    assert fractions == sorted(fractions) and 0 <= fractions[0] and fractions[-1] <= 1
    print(f"{len(seen)} progress reports, fraction {fractions[0]:.2f}..{fractions[-1]:.2f}")


def test_cancel_and_callback_errors(scan):
    with pytest.raises(geobound.CanceledError) as e:
        scan.distances(np.arange(300), threads=1, progress=lambda *a: True, progress_interval=0)
    assert e.value.status == 6 and "canceled after 1 of 300" in str(e.value)
    with pytest.raises(ValueError, match="progress_interval"):
        scan.distances([0], progress_interval=-1)

    def boom(*args):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        geobound.Form.build(scan, samples=50, progress=boom)
    print("True from the callback raises CanceledError; its exception propagates")


def test_ctrl_c_cancels(scan):
    # Ctrl-C arrives during the call, at its first report (all 8394 sources, exact: tens
    # of seconds were it not stopped); the hook that forwards reports also checks for
    # signals, so the call stops there, whatever the machine's speed
    reports = []

    def press_ctrl_c(*args):
        reports.append(args)
        if len(reports) == 1:
            _thread.interrupt_main()
        return False

    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        scan.distances(np.arange(scan.n_verts), progress=press_ctrl_c, progress_interval=0)
    assert len(reports) == 1
    print(f"Ctrl-C stopped a many-sources call at its first report, "
          f"{time.perf_counter() - t0:.2f} s in")


def test_threads_run_beside_the_gil(scan):
    # distances() releases the GIL: another Python thread ticks meanwhile, and the call
    # is canceled once it has ticked 5 times; were the GIL held, the ticks would wait
    # and the call would run through all its sources
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        with pytest.raises(geobound.CanceledError):
            scan.distances(np.arange(scan.n_verts), geodesics="fmm", threads=1,
                           progress_interval=0, progress=lambda *a: len(ticks) > 5)
    finally:
        stop.set()
        t.join()
    print(f"{len(ticks)} ticks of another thread during the call")
