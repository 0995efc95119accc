"""Meshes from arrays and files: layouts and dtypes accepted, wrong ones refused naming
the argument, the topology report as Python objects, the views' lifetimes."""
import gc

import numpy as np
import pytest

import geobound
from conftest import SCAN, grid


def test_arrays_any_layout_and_dtype():
    V, F = grid(6, 5)
    ref = geobound.Mesh(V, F)
    variants = [
        (V.astype(np.float32).astype(np.float64), F),  # values as float32 would give
        (np.asfortranarray(V), np.asfortranarray(F)),
        (np.hstack([V, V])[:, :3], F.astype(np.int32)),  # strided rows
        (V, F.astype(np.uint32)),
        (V.tolist(), F.tolist()),
    ]
    for v, f in variants:
        m = geobound.Mesh(v, f)
        assert m.n_verts == ref.n_verts and m.n_faces == ref.n_faces
        assert np.array_equal(m.faces, ref.faces)
    m32 = geobound.Mesh(V.astype(np.float32), F)
    assert np.array_equal(m32.vertices, V.astype(np.float32).astype(np.float64))
    print("6 layouts and dtypes of V and F give the same mesh")


@pytest.mark.parametrize(
    "V, F, needle",
    [
        (np.zeros((3, 2)), [[0, 1, 2]], "V: shape (3, 2)"),
        (np.zeros((3, 3), dtype=complex), [[0, 1, 2]], "V: dtype complex128"),
        (np.array([["a"] * 3] * 3), [[0, 1, 2]], "V: dtype <U1"),
        (np.eye(3), [[0.0, 1.0, 2.0]], "F: dtype float64"),
        (np.eye(3), [[0, 1, 2, 3]], "F: shape (1, 4)"),
        (np.eye(3), [[0, -1, 2]], "F: [0, 1] = -1 is not a vertex id"),
        (np.eye(3), [0, 1, 2], "F: shape (3,)"),
    ],
)
def test_bad_arrays_name_the_argument(V, F, needle):
    with pytest.raises(ValueError) as e:
        geobound.Mesh(V, F)
    assert needle in str(e.value), str(e.value)
    print(f"refused: {e.value}")


def test_library_checks_raise_error_with_status():
    with pytest.raises(geobound.ParseError) as e:
        geobound.Mesh(np.eye(3), [[0, 1, 7]])
    assert e.value.status == 4 and "face 0 uses vertex 7 of 3" in e.value.message
    assert isinstance(e.value, geobound.Error)
    assert isinstance(e.value, ValueError)  # a bad file's content, as numpy's parsers say
    m = geobound.Mesh(np.eye(3), [[0, 1, 7], [0, 1, 2]], keep_invalid=True)
    assert m.n_errors == 1 and m.n_faces == 1
    p = m.problems[0]
    assert p.kind == "index_out_of_range" and p.is_error and "vertex 7" in p.message
    with pytest.raises(geobound.MeshError):
        m.distance(0, geodesics="fmm")
    print(f"kept with 1 error: {p.message}")


def test_read_mesh_errors(tmp):
    with pytest.raises(geobound.FileError) as e:
        geobound.read_mesh(tmp / "none.ply")
    assert e.value.status == 3 and "none.ply" in e.value.message
    assert isinstance(e.value, OSError)
    bad = tmp / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                   "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n")
    with pytest.raises(geobound.ParseError) as e:
        geobound.read_mesh(bad)
    assert "bad.ply: line 14: face 1 uses vertex 7 of 3" in e.value.message
    with pytest.raises(ValueError, match="format: 'xyz'"):
        geobound.read_mesh(bad, format="xyz")
    with pytest.raises(geobound.ParseError, match="not binary STL"):
        geobound.read_mesh(bad, format="stl")  # read as the format it is told
    print(f"read errors: {e.value.message}")


def test_topology_of_holed_plane(holed, plane):
    assert plane.n_rim_loops == 1 and holed.n_rim_loops == 2
    lengths = sorted(loop.length for loop in holed.rim_loops)
    step = 2.385 / 20
    assert lengths[0] == pytest.approx(16 * step, rel=1e-12)  # the 4 x 4 cell hole
    assert lengths[1] == pytest.approx(4 * 2.385, rel=1e-12)  # the border
    for loop in holed.rim_loops:
        assert loop.closed and loop.n_edges == len(loop.verts)
    # the 3 x 3 vertices inside the hole are unreferenced: a component each
    assert holed.n_components == 10 and holed.problem_counts["unreferenced_vertex"] == 9
    assert np.count_nonzero(holed.components == holed.components[0]) == 441 - 9
    assert holed.mean_edge_length > step
    print(f"holed plane: rim loops of length {lengths[0]:.4f} and {lengths[1]:.4f}")


def test_components_and_warnings():
    V, F = grid(4, 4)
    V2 = np.vstack([V, V + [10, 0, 0], [[50, 50, 50]]])
    F2 = np.vstack([F, F + 16])
    m = geobound.Mesh(V2, F2)
    assert m.n_components == 3
    assert m.problem_counts["unreferenced_vertex"] == 1
    assert m.n_errors == 0 and not m.problems[0].is_error
    assert m.problems[0].other is None
    d = m.distance(0, geodesics="fmm")
    assert np.isinf(d[16:]).all() and np.isfinite(d[:16]).all()
    print(f"3 components, warning: {m.problems[0].message}")


def test_views_are_read_only_and_outlive_the_mesh():
    m = geobound.read_mesh(SCAN)
    V, F = m.vertices, m.faces
    assert not V.flags.writeable and not F.flags.writeable
    assert V.shape == (m.n_verts, 3) and F.shape == (m.n_faces, 3) and F.dtype == np.uint32
    del m
    gc.collect()
    assert np.isfinite(V).all() and F.max() < len(V)
    m2 = geobound.Mesh(V, F)
    assert np.array_equal(m2.vertices, V)
    print(f"views of {len(V)} vertices survive their Mesh")


def test_distance_stop_radius(plane):
    # gdist's max_distance: the values within the radius as the whole run's, inf past it
    for geodesics in ("exact", "fmm"):
        full = plane.distance(0, geodesics=geodesics)
        near = plane.distance(0, geodesics=geodesics, stop_radius=1.0)
        inside = full <= 1.0
        assert inside.sum() > 10 and (~inside).sum() > 10
        assert np.array_equal(near[inside], full[inside])
        assert np.isinf(near[full > 1.0 + 1e-9]).all()
    assert np.array_equal(plane.distance(0, stop_radius=None), plane.distance(0))
    with pytest.raises(ValueError, match="stop_radius: 0; a distance > 0"):
        plane.distance(0, stop_radius=0)
    with pytest.raises(TypeError, match="stop_radius: a number"):
        plane.distance(0, stop_radius="far")
    with pytest.raises(TypeError, match="stop_radius: a number"):
        plane.distance(0, stop_radius=True)


def test_write_ply_roundtrip(plane, tmp):
    d = plane.distance(0)
    path = tmp / "d.ply"
    plane.write_ply(path, scalars={"distance": d}, rgb=geobound.colormap(d, 0, d.max()))
    back = geobound.read_mesh(path)
    assert np.array_equal(back.vertices, plane.vertices)
    assert np.array_equal(back.faces, plane.faces)
    with pytest.raises(ValueError, match="scalars: 5 rows"):
        plane.write_ply(path, scalars={"x": np.zeros(5)})
    with pytest.raises(geobound.InvalidArgumentError):
        plane.write_ply(path, scalars={"bad name": d})
    png = tmp / "d.png"
    plane.render_png(png, geobound.colormap(d, 0, d.max()), width=64, height=64, views=2,
                     title="distance", bar_lo=0, bar_hi=float(d.max()), bar_label="d")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    print("PLY written and read back; PNG rendered")


def test_vertex_ids_refused_plainly():
    m = geobound.Mesh(np.eye(3), [[0, 1, 2]])
    with pytest.raises(TypeError, match="a vertex id"):
        m.distance(True)  # an int to Python, but vertex 1 by a slip
    assert m.distance(np.int64(1)).shape == (3,)
    empty = geobound.Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="the mesh has no vertices$"):
        empty.distance(0)
    with pytest.raises(ValueError, match="3 is not a vertex id: the mesh has 3 vertices \\(0..2\\)"):
        m.distance(3)
    print("ids: a bool refused, an empty mesh has no range")


def test_every_signature_reads():
    import inspect
    for cls in (geobound.Mesh, geobound.Form):
        for name in dir(cls):
            member = getattr(cls, name)
            if not name.startswith("_") and callable(member):
                inspect.signature(member)  # a text signature that does not parse raises
    assert inspect.signature(geobound.Mesh.fill).parameters["density"].default == 2 ** 0.5
    print("every method's signature reads")


def _first_distances(mesh):
    return mesh.distance(0, geodesics="fmm")[:5]


def test_arrays_and_pickling(tmp_path):
    import multiprocessing
    import pickle
    V, F = geobound.read_arrays(SCAN)
    assert V.shape[1] == 3 and V.dtype == np.float64 and F.dtype == np.uint32
    V[0, 0] += 1  # a copy: the file's mesh is not touched
    mesh = geobound.read_mesh(SCAN)
    back = pickle.loads(pickle.dumps(mesh))
    assert np.array_equal(back.vertices, mesh.vertices) and np.array_equal(back.faces, mesh.faces)
    assert np.array_equal(back.distance(3), mesh.distance(3))
    # a non-manifold mesh comes back as it was accepted
    fin = geobound.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0]],
                        [[0, 1, 2], [0, 1, 3], [0, 1, 4]], allow_nonmanifold=True)
    assert pickle.loads(pickle.dumps(fin)).n_nonmanifold_edges == 1
    form = geobound.Form.build(mesh, samples=40)
    again = pickle.loads(pickle.dumps(form))
    assert np.array_equal(again.embedding, form.embedding)
    assert np.array_equal(again.coordinates, form.coordinates)
    # the way joblib and multiprocessing hand meshes to their workers
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        rows = pool.map(_first_distances, [mesh, back])
    assert np.array_equal(rows[0], rows[1])
    assert np.array_equal(rows[0], mesh.distance(0, geodesics="fmm")[:5])
    print("read_arrays gives copies; Mesh and Form pickle and come back equal, across processes")


def test_stubs_cover_the_module():
    """The type stubs (_geobound.pyi, PEP 561) name every public name of the extension,
    and every method and attribute of Mesh and Form, and nothing it lacks."""
    import ast
    import os
    from geobound import _geobound
    stub = ast.parse(open(os.path.join(os.path.dirname(_geobound.__file__),
                                       "_geobound.pyi")).read())

    def names(body):
        out = set()
        for node in body:
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                out.add(node.name)
            elif isinstance(node, ast.AnnAssign):
                out.add(node.target.id)
        return out

    top = {n for n in names(stub.body) if not n.startswith("_")}
    public = {n for n in dir(_geobound) if not n.startswith("_")}
    assert top == public, (top ^ public)
    classes = {node.name: names(node.body) for node in stub.body if isinstance(node, ast.ClassDef)}
    for cls in (geobound.Mesh, geobound.Form):
        members = {n for n in dir(cls) if not n.startswith("_")}
        assert classes[cls.__name__] - {"__init__"} == members, (cls, classes[cls.__name__] ^ members)
    assert os.path.exists(os.path.join(os.path.dirname(_geobound.__file__), "py.typed"))
    print("the stubs name the extension's public names, Mesh's and Form's members")
