"""Reference counts and buffers: a loop of 10,000 calls (770 rounds of the 13 kinds below,
successes and every error path) leaves Python's heap (tracemalloc) and the process (RSS)
where they were. threads=1: the library's pool costs 25 ms a call on all threads."""
import gc
import os
import tracemalloc

import numpy as np
import pytest

import geobound
from conftest import SANITIZED, grid

ROUNDS = 770  # x 13 calls = 10,010


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def workload(mesh, model, V, F, pairs):
    """One round of every kind of call, errors included."""
    geobound.Mesh(V, F)
    mesh.distance(5, geodesics="fmm", counts=True)
    mesh.distances([1, 7], geodesics="fmm", weights=True, threads=1)
    geobound.query_pairs(model, pairs, geodesics="fmm", threads=1)
    geobound.query_field(model, 3, geodesics="fmm", threads=1)
    geobound.pairwise(model, [0, 9, 30], geodesics="fmm", threads=1)
    mesh.rim_loops, mesh.problems, mesh.vertices, mesh.components
    model.filled
    for call in (lambda: geobound.Mesh(V[:, :2], F),         # ValueError in the binding
                 lambda: geobound.Mesh(V, F + 1000),          # geobound.ParseError
                 lambda: mesh.distance(10 ** 6),
                 lambda: geobound.query_pairs(model, [[0, 10 ** 6]]),
                 lambda: mesh.distances([0], threads=1, progress=lambda *a: True)):
        try:
            call()
        except (ValueError, geobound.Error):
            pass


def test_no_leaks():
    V, F = grid(12, 12, hole=(4, 7, 4, 7))
    mesh = geobound.Mesh(V, F)
    model = geobound.Form.build(mesh, samples=0)
    pairs = np.array([[0, 100], [7, 140], [50, 51]])
    for _ in range(50):  # warm up: caches, the allocator's pools, numpy's
        workload(mesh, model, V, F, pairs)
    gc.collect()
    tracemalloc.start()
    rss0 = rss_bytes()
    snap0 = tracemalloc.take_snapshot()
    for _ in range(ROUNDS):
        workload(mesh, model, V, F, pairs)
    gc.collect()
    snap1 = tracemalloc.take_snapshot()
    rss1 = rss_bytes()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in snap1.compare_to(snap0, "filename"))
    per_round = (rss1 - rss0) / ROUNDS
    print(f"{ROUNDS} rounds of 13 calls: Python heap {grown:+d} bytes, RSS {rss1 - rss0:+d} bytes "
          f"({per_round:+.1f} a round)")
    assert grown < 64 * 1024
    if SANITIZED:
        pytest.skip("RSS not checked: AddressSanitizer's quarantine grows it by design "
                    f"(Python heap {grown:+d} bytes: checked)")
    # a leak of one 8-byte object a round would show as 80 KB; an array of one row 800 KB
    assert rss1 - rss0 < 2 * 1024 * 1024
