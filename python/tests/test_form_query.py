"""The fill, forms (build, save, load) and queries: pairs, one pair, fields and the
pairwise matrices, checked against each other bit for bit and against the bounds."""
import numpy as np
import pytest

import geobound


def test_fill(scan):
    f = scan.fill()
    assert f.n_filled == 1 and len(f.loops) == 1 and f.loops[0].filled
    assert f.loops[0].reason == "" and f.loops[0].n_rim_edges == 67
    mesh, patch_verts, patch_faces = f.mesh, f.patch_verts, f.patch_faces
    assert mesh.n_rim_loops == 0
    assert patch_verts.sum() == f.loops[0].n_verts_added == mesh.n_verts - scan.n_verts
    assert patch_faces.sum() == f.loops[0].n_faces_added
    assert np.array_equal(mesh.vertices[: scan.n_verts], scan.vertices)
    assert np.array_equal(mesh.faces[: scan.n_faces], scan.faces)
    del f
    assert mesh.distance(0, geodesics="fmm").shape == (mesh.n_verts,)  # keeps its fill alive
    print(f"1 loop of 67 edges filled with {patch_verts.sum()} vertices")


def test_fill_keeps_a_crossing_patch():
    # a triangle standing through the hole of a plane: every patch across it crosses it
    from conftest import grid

    V, F = grid(11, 11, size=2.0, hole=(3, 7, 3, 7))
    V = np.vstack([V, [(1.0, 0.9, -0.5), (1.0, 1.1, -0.5), (1.0, 1.0, 0.5)]])
    F = np.vstack([F, [(121, 122, 123)]])
    mesh = geobound.Mesh(V, F)
    f = mesh.fill()
    hole = [lp for lp in f.loops if lp.n_rim_edges == 16][0]
    assert hole.filled and hole.n_crossings > 0
    assert hole.crossing == f"it crosses scan face {len(F) - 1}"
    assert len(tuple(hole)) == 6  # the attributes added later are not in the tuple
    refused = mesh.fill(keep_crossing=False)
    hole = [lp for lp in refused.loops if lp.n_rim_edges == 16][0]
    assert not hole.filled and hole.n_crossings == 0 and "keep_crossing = 0" in hole.reason


def test_fill_joins_an_island():
    # a plane with a square annulus cut out: the hole's loop and the island's, joined
    from conftest import grid

    V, F = grid(21, 21, size=2.0)
    c = V[F].mean(axis=1)
    r = np.maximum(abs(c[:, 0] - 1), abs(c[:, 1] - 1))
    mesh = geobound.Mesh(V, F[(r < 0.3) | (r > 0.7)])
    f = mesh.fill()
    joined = {lp.loop: lp.joined for lp in f.loops if lp.joined is not None}
    assert len(joined) == 2 and all(joined[joined[k]] == k for k in joined)
    assert f.n_filled == 2 and f.mesh.n_rim_loops == 1  # the outer border is left open


def test_form_build_save_load(scan, tmp):
    stages = set()
    form = geobound.Form.build(scan, samples=60, dim=3, seed=7,
                               progress=lambda s, f, e: stages.add(s))
    assert {"fill", "dissim", "cmds", "lsmds", "vertices"} <= stages
    assert form.n_samples == 60 and form.dim == 3
    assert form.embedding.shape == (60, 3) and form.samples.shape == (60,)
    assert form.coordinates.shape == (scan.n_verts, 3)
    assert np.array_equal(form.coordinates[form.samples], form.embedding)
    assert len(set(form.samples.tolist())) == 60
    assert form.options["seed"] == 7 and form.options["samples"] == 60
    assert form.report["stress"] <= form.report["initial_stress"]
    path = tmp / "scan.form"
    form.save(path)
    back = geobound.Form.load(path)
    assert np.array_equal(back.embedding, form.embedding)
    assert np.array_equal(back.samples, form.samples)
    assert np.array_equal(back.coordinates, form.coordinates)
    back.check_mesh(scan)
    other = geobound.Mesh(scan.vertices * 2, scan.faces)
    with pytest.raises(geobound.MismatchError):
        back.check_mesh(other)
    again = geobound.Form.build(scan, samples=60, dim=3, seed=7)
    assert np.array_equal(again.embedding, form.embedding)
    print(f"form of 60 samples, stages {sorted(stages)}; saved, loaded and rebuilt equal")


def test_form_errors(scan, tmp):
    bad = tmp / "bad.form"
    bad.write_bytes(b"GEOBFORM" + b"\0" * 40)
    with pytest.raises(geobound.CorruptError) as e:
        geobound.Form.load(bad)
    assert e.value.status == 8
    with pytest.raises(geobound.InvalidArgumentError, match="dim"):
        geobound.Form.build(scan, samples=10, dim=0)
    with pytest.raises(ValueError, match="solver: 'adam'"):
        geobound.Form.build(scan, solver="adam")
    with pytest.raises(TypeError):
        geobound.Form()
    with pytest.raises(TypeError):
        geobound.Form.build("scan.ply")
    print(f"corrupt form: {e.value.message}")


def test_samples_zero_is_the_fill_only(scan_model, scan):
    assert scan_model.n_samples == 0 and scan_model.embedding.shape == (0, 0)
    assert scan_model.filled.n_filled == 1
    assert geobound.Form.build(scan, samples=20, fill=False).filled is None
    with pytest.raises(geobound.InvalidArgumentError, match="fill"):
        geobound.Form.build(scan, samples=0, fill=False)


def pairs_of(n, count, seed=3):
    rng = np.random.default_rng(seed)
    return rng.integers(0, n, size=(count, 2))


def test_query_pairs(scan_model, scan):
    # fast marching for the many; exact geodesics (the default) cost 0.2 s a vertex here
    pairs = pairs_of(scan.n_verts, 300)
    a = geobound.query_pairs(scan_model, pairs, geodesics="fmm")
    assert len(a.estimate) == 300 and a.exact.dtype == bool and a.source.dtype == np.uint8
    assert np.array_equal(a.i, pairs[:, 0]) and np.array_equal(a.j, pairs[:, 1])
    assert (a.lower <= a.estimate).all() and (a.estimate <= a.upper).all()
    names = set(geobound.source_names(a.source))
    assert names <= {"filled", "scan"} and "filled" in names
    assert geobound.Source.SCAN == 2 and geobound.SOURCE_NAMES[geobound.Source.FILLED] == "filled"
    # the mesh as model: its fill, made once and kept
    b = geobound.query_pairs(scan, pairs, geodesics="fmm")
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    one = geobound.query_pair(scan_model, int(pairs[5, 0]), int(pairs[5, 1]), geodesics="fmm")
    assert one.estimate == a.estimate[5] and one.upper == a.upper[5]
    assert one.source == geobound.SOURCE_NAMES[a.source[5]]
    p = geobound.query_pairs(scan_model, pairs[:50], bounds="paper", estimate="filled",
                             geodesics="fmm", threads=1, slack=0.04)
    e = geobound.query_pairs(scan_model, pairs[:1])  # exact geodesics
    assert e.upper[0] <= a.upper[0] * (1 + 1e-12)
    assert (p.lower <= p.upper).all()
    print(f"300 pairs: {np.count_nonzero(a.exact)} exact, sources {sorted(names)}")


def test_query_errors(scan_model):
    for kwargs, needle in [
        (dict(pairs=[[0, 1, 2]]), "pairs: shape (1, 3)"),
        (dict(pairs=[[0, 99999]]), "pairs: [0, 1] = 99999 is not a vertex id"),
        (dict(pairs=[[0, 1]], bounds="loose"), "bounds: 'loose'"),
        (dict(pairs=[[0, 1]], estimate="scan"), "estimate: 'scan'"),
        (dict(pairs=np.zeros((2, 2), dtype=bool)), "pairs: dtype bool"),
    ]:
        with pytest.raises(ValueError) as e:
            geobound.query_pairs(scan_model, **kwargs)
        assert needle in str(e.value), str(e.value)
    with pytest.raises(TypeError, match="model"):
        geobound.query_pairs("scan.form", [[0, 1]])
    with pytest.raises(geobound.InvalidArgumentError):
        geobound.query_pairs(scan_model, [[0, 1]], slack=-1.0)
    with pytest.raises(geobound.Error):  # the form's estimate needs an embedding
        geobound.query_pairs(scan_model, [[0, 1]], estimate="form")
    assert len(geobound.query_pairs(scan_model, np.zeros((0, 2), dtype=int)).estimate) == 0
    print("bad pairs and options are refused by name")


def test_pairwise_equals_query_pairs_both_orders(scan_model):
    ids = np.array([0, 17, 300, 4000, 4001, 8393, 17])
    P = geobound.pairwise(scan_model, ids, geodesics="fmm")
    assert P.estimate.shape == (7, 7)
    r, c = np.meshgrid(np.arange(7), np.arange(7), indexing="ij")
    a = geobound.query_pairs(scan_model, np.stack([ids[r.ravel()], ids[c.ravel()]], axis=1),
                             geodesics="fmm")
    for name in ("estimate", "lower", "upper", "error_bound", "exact"):
        assert np.array_equal(getattr(P, name).ravel(), getattr(a, name)), name
    assert (np.diag(P.estimate) == 0).all()
    print("pairwise matrices equal query_pairs of every ordered pair, bit for bit")


def test_query_field(scan_model, scan):
    F = geobound.query_field(scan_model, 0, geodesics="fmm")
    assert F.estimate.shape == (scan.n_verts,)
    ok = np.isfinite(F.upper)
    assert (F.lower[ok] <= F.estimate[ok]).all() and (F.estimate[ok] <= F.upper[ok]).all()
    assert F.estimate[0] == 0
    with pytest.raises(ValueError, match="source: 8394"):
        geobound.query_field(scan_model, 8394)
    print(f"field: estimate up to {F.estimate[ok].max():.4f}")


def test_form_estimate_with_embedding(scan):
    form = geobound.Form.build(scan, samples=40)
    a = geobound.query_pairs(form, [[0, 100], [5, 4000]], estimate="form", bounds="paper",
                             geodesics="fmm")
    assert set(geobound.source_names(a.source)) <= {"form", "scan"}
    print(f"form estimates: {a.estimate}")
