#!/usr/bin/env python3
"""The Python package's overhead over the C library, both measured in this one run.

    PYTHONPATH=build/python python3 bench/bench_python.py [--build build] [--mesh M]
                                                           [--repeat 5] [--exact]

1. mesh.distances() of 100 sources against geob_fmm_distance_many() called through ctypes
   on the build's libgeobound.so (same process, same threads, same output layout); with
   --exact also geob_exact_distance_many() (about 0.2 s a source on the shipped scan).
   Target: within 5 %.
2. query_pairs() of 100,000 pairs (among 1,000 vertices, fast marching) on a saved form
   against `geobound pairs` on the same form and pairs file (the command's wall time:
   start, loading the form, reading the pairs, the query, writing the answers), and
   against geob_query_pairs() through ctypes. Target: within 10 % of the command.
Timings: the minimum over --repeat runs, C and Python interleaved.
"""
import argparse
import ctypes as C
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


class Answer(C.Structure):
    """geob_answer, as geobound.h declares it."""

    _fields_ = [("i", C.c_uint32), ("j", C.c_uint32), ("estimate", C.c_double),
                ("lower", C.c_double), ("upper", C.c_double), ("error_bound", C.c_double),
                ("holed_geodesic", C.c_double), ("fmm_distance", C.c_double),
                ("n_edges", C.c_uint32), ("n_rim", C.c_uint32), ("exact", C.c_int),
                ("source", C.c_int)]


class QueryOptions(C.Structure):
    """geob_query_options, as geobound.h declares it."""

    _fields_ = [("struct_size", C.c_size_t), ("bounds", C.c_int), ("fmm_slack", C.c_double),
                ("n_threads", C.c_int), ("progress", C.c_void_p), ("progress_user", C.c_void_p),
                ("estimate", C.c_int), ("geodesics", C.c_int)]


class FmmOptions(C.Structure):
    """geob_fmm_options, as geobound.h declares it (progress left NULL)."""

    _fields_ = [("struct_size", C.c_size_t), ("update", C.c_int), ("unfold_obtuse", C.c_int),
                ("stop_radius", C.c_double), ("stop_at_targets", C.c_int),
                ("n_threads", C.c_int), ("progress", C.c_void_p), ("progress_user", C.c_void_p)]


class ExactOptions(C.Structure):
    """geob_exact_options, as geobound.h declares it."""

    _fields_ = [("struct_size", C.c_size_t), ("stop_radius", C.c_double),
                ("n_threads", C.c_int), ("progress", C.c_void_p), ("progress_user", C.c_void_p)]


def load_library(build):
    lib = C.CDLL(str(build / "libgeobound.so"))
    vp, u32p, dp = C.c_void_p, C.POINTER(C.c_uint32), C.POINTER(C.c_double)
    lib.geob_mesh_read.argtypes = [C.c_char_p, vp, C.POINTER(vp)]
    lib.geob_mesh_free.argtypes = [vp]
    lib.geob_mesh_n_verts.argtypes = [vp]
    lib.geob_mesh_n_verts.restype = C.c_size_t
    lib.geob_fmm_distance_many.argtypes = [vp, u32p, C.c_size_t, u32p, C.c_size_t, vp, dp,
                                           C.c_size_t, dp, C.c_size_t]
    lib.geob_exact_distance_many.argtypes = [vp, u32p, C.c_size_t, vp, dp, C.c_size_t]
    lib.geob_fmm_options_init_sized.argtypes = [vp, C.c_size_t]
    lib.geob_exact_options_init_sized.argtypes = [vp, C.c_size_t]
    lib.geob_form_load.argtypes = [C.c_char_p, C.POINTER(vp)]
    lib.geob_form_free.argtypes = [vp]
    lib.geob_query_options_init_sized.argtypes = [vp, C.c_size_t]
    lib.geob_query_pairs.argtypes = [vp, u32p, C.c_size_t, vp, C.POINTER(Answer)]
    lib.geob_errmsg.restype = C.c_char_p
    return lib


def check(lib, st):
    if st:
        sys.exit(f"bench_python: C call failed: {lib.geob_errmsg().decode()}")


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.environ.get("GEOB_BUILD_DIR", ROOT / "build"),
                    type=pathlib.Path)
    ap.add_argument("--mesh", default=ROOT / "examples/data/demosthenes_photoscan_lowres.ply",
                    type=pathlib.Path)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--exact", action="store_true", help="also exact geodesics (slow)")
    ap.add_argument("--pairs", type=int, default=100_000)
    args = ap.parse_args()
    sys.path.insert(0, str(args.build / "python"))
    import geobound

    lib = load_library(args.build)
    mesh_c = C.c_void_p()
    check(lib, lib.geob_mesh_read(str(args.mesh).encode(), None, C.byref(mesh_c)))
    mesh = geobound.read_mesh(args.mesh)
    n = mesh.n_verts
    sources = np.linspace(0, n - 1, 100).astype(np.uint32)
    out = np.empty((100, n))
    u32 = C.POINTER(C.c_uint32)
    src_p = sources.ctypes.data_as(u32)
    out_p = out.ctypes.data_as(C.POINTER(C.c_double))
    print(f"{args.mesh.name}: {n} vertices; geobound {geobound.__version__}, "
          f"{os.cpu_count()} CPUs, min of {args.repeat}")

    fo, eo = FmmOptions(), ExactOptions()
    lib.geob_fmm_options_init_sized(C.byref(fo), C.sizeof(fo))
    lib.geob_exact_options_init_sized(C.byref(eo), C.sizeof(eo))
    kinds = [("fmm", lambda: check(lib, lib.geob_fmm_distance_many(
        mesh_c, src_p, 100, None, n, C.byref(fo), out_p, n, None, 0)))]
    if args.exact:
        kinds.append(("exact", lambda: check(lib, lib.geob_exact_distance_many(
            mesh_c, src_p, 100, C.byref(eo), out_p, n))))
    for kind, c_call in kinds:
        for threads in (0, 1):
            fo.n_threads = eo.n_threads = threads
            repeat = args.repeat if kind == "fmm" else max(1, args.repeat // 2)
            t_c, t_py = [], []
            for _ in range(repeat):  # interleaved, so drift hits both
                t_c.append(best(c_call, 1))
                t_py.append(best(lambda: mesh.distances(sources, geodesics=kind,
                                                        threads=threads), 1))
            ref = out.copy()
            same = np.array_equal(mesh.distances(sources, geodesics=kind), ref)
            c, py = min(t_c), min(t_py)
            print(f"distances, 100 sources, {kind:5s}, threads {threads or 'all'}: C "
                  f"{1e3 * c:9.2f} ms   Python {1e3 * py:9.2f} ms   overhead "
                  f"{100 * (py / c - 1):+6.2f} %   (target 5 %; equal: {same})")

    # query_pairs against the command on one form and one pairs file
    rng = np.random.default_rng(1)
    verts = rng.choice(n, size=1000, replace=False)
    pairs = verts[rng.integers(0, 1000, size=(args.pairs, 2))].astype(np.uint32)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        form_path, pairs_path = tmp / "scan.form", tmp / "pairs.tsv"
        geobound.Form.build(mesh, samples=0).save(form_path)
        np.savetxt(pairs_path, pairs, fmt="%d", delimiter="\t", header="i\tj", comments="")
        cli = [str(args.build / "geobound"), "pairs", str(form_path), "--pairs", str(pairs_path),
               "-o", str(tmp / "answers.tsv"), "--geodesics", "fmm"]
        form_c = C.c_void_p()
        check(lib, lib.geob_form_load(str(form_path).encode(), C.byref(form_c)))
        opts = QueryOptions()
        lib.geob_query_options_init_sized(C.byref(opts), C.sizeof(opts))
        opts.geodesics = 0  # GEOB_GEODESICS_FMM
        answers = (Answer * len(pairs))()
        pairs_p = pairs.ctypes.data_as(u32)
        form = geobound.Form.load(form_path)
        t_cli, t_load_query, t_query, t_c = [], [], [], []
        for _ in range(args.repeat):
            t_cli.append(best(lambda: subprocess.run(cli, check=True, capture_output=True), 1))
            t_load_query.append(best(lambda: geobound.query_pairs(
                geobound.Form.load(form_path), pairs, geodesics="fmm"), 1))
            t_query.append(best(lambda: geobound.query_pairs(form, pairs, geodesics="fmm"), 1))
            t_c.append(best(lambda: check(lib, lib.geob_query_pairs(
                form_c, pairs_p, len(pairs), C.byref(opts), answers)), 1))
        a = geobound.query_pairs(form, pairs, geodesics="fmm")
        same = all(a.estimate[k] == answers[k].estimate and a.upper[k] == answers[k].upper
                   for k in range(0, len(pairs), 97))
        cli_t, lq, q, c = min(t_cli), min(t_load_query), min(t_query), min(t_c)
        print(f"query_pairs, {len(pairs)} pairs, fmm: geobound pairs {1e3 * cli_t:8.1f} ms   "
              f"Form.load + query_pairs {1e3 * lq:8.1f} ms ({100 * (lq / cli_t - 1):+.1f} %, "
              f"target 10 %)")
        print(f"    query alone: C geob_query_pairs {1e3 * c:8.1f} ms   Python query_pairs "
              f"{1e3 * q:8.1f} ms   overhead {100 * (q / c - 1):+.2f} %   (equal: {same})")
        lib.geob_form_free(form_c)
    lib.geob_mesh_free(mesh_c)


if __name__ == "__main__":
    main()
