"""geobound: geodesic distances on triangle meshes with holes, with a bound on the error
of every estimate. numpy in, numpy out.

    import geobound, numpy as np
    mesh = geobound.read_mesh("scan.ply")          # or geobound.Mesh(V, F)
    d = mesh.distance(0)                            # (n_verts,) float64, exact geodesics
    D = mesh.distances([0, 10, 20], geodesics="fmm")  # (3, n_verts), GIL released
    form = geobound.Form.build(mesh, samples=500)   # the fill and the canonical form
    a = geobound.query_pairs(form, np.array([[0, 10], [5, 7]]))
    a.estimate, a.lower, a.upper, a.exact, a.source  # arrays
    P = geobound.pairwise(form, ids)                # (len, len) matrices, one query call

Errors raise geobound.Error subclasses with .status (the C geob_status), .status_name
and .message; wrong dtypes and shapes raise ValueError naming the argument. Long calls
release the GIL; Ctrl-C cancels them. docs/python.md has the whole API.
"""
import enum as _enum
import os as _os
import tempfile as _tempfile

import numpy as _np

from ._geobound import (  # noqa: F401
    EXACT_ROUNDING,
    HEADER_VERSION,
    LIBRARY_VERSION,
    Answer,
    Answers,
    CanceledError,
    CorruptError,
    Error,
    Field,
    FileError,
    Fill,
    FillLoop,
    Form,
    InvalidArgumentError,
    LimitError,
    Mesh,
    MeshError,
    MismatchError,
    NoMemoryError,
    Pairwise,
    ParseError,
    Problem,
    RimLoop,
    __version__,
    colormap,
    pairwise,
    query_field,
    query_pair,
    query_pairs,
    read_mesh,
)


class Source(_enum.IntEnum):
    """What produced an answer's estimate (Answers.source holds these codes)."""

    FILLED = 0  #: the geodesic on the filled scan, clamped into the bounds
    FORM = 1  #: the canonical form's distance, clamped into the bounds
    SCAN = 2  #: exact: the scan's own geodesic
    BRIDGE = 3  #: across components: the shortest bridge over the gap


#: Names of the Source codes, indexable by Answers.source: SOURCE_NAMES[answers.source].
SOURCE_NAMES = _np.array(["filled", "form", "scan", "bridge"])


def source_names(codes):
    """The names ('filled', 'form', 'scan', 'bridge') of an array of Source codes."""
    return SOURCE_NAMES[_np.asarray(codes)]


def read_arrays(path, **options):
    """The vertices (n, 3) float64 and faces (m, 3) uint32 of a mesh file, as new arrays:
    V, F = geobound.read_arrays("scan.ply"), the habit of potpourri3d and libigl. The
    options are read_mesh's (keep_invalid, allow_nonmanifold, format)."""
    mesh = read_mesh(path, **options)
    return _np.array(mesh.vertices), _np.array(mesh.faces)


def _mesh_from_arrays(vertices, faces, keep_invalid, allow_nonmanifold):
    return Mesh(vertices, faces, keep_invalid=keep_invalid, allow_nonmanifold=allow_nonmanifold)


def _reduce_mesh(mesh):
    """A Mesh pickles as its arrays: rebuilt, it is the same mesh, with the flags that
    let it be made again (its problems' places name faces, not a file's lines)."""
    return (_mesh_from_arrays, (_np.array(mesh.vertices), _np.array(mesh.faces),
                                mesh.n_errors > 0,
                                mesh.n_nonmanifold_edges + mesh.n_nonmanifold_vertices > 0))


def _form_from_bytes(data):
    with _tempfile.TemporaryDirectory() as folder:
        path = _os.path.join(folder, "pickled.form")
        with open(path, "wb") as f:
            f.write(data)
        return Form.load(path)


def _reduce_form(form):
    """A Form pickles as its form file's bytes (checksummed; loading fills the holes
    again, as Form.load does)."""
    with _tempfile.TemporaryDirectory() as folder:
        path = _os.path.join(folder, "pickled.form")
        form.save(path)
        with open(path, "rb") as f:
            return (_form_from_bytes, (f.read(),))


Mesh.__reduce__ = _reduce_mesh
Form.__reduce__ = _reduce_form

__all__ = [
    "Answer", "Answers", "CanceledError", "CorruptError", "Error", "Field", "FileError", "Fill",
    "FillLoop", "Form", "InvalidArgumentError", "LimitError", "Mesh", "MeshError",
    "MismatchError", "NoMemoryError", "Pairwise", "ParseError", "Problem", "RimLoop", "Source",
    "SOURCE_NAMES", "colormap", "pairwise", "query_field", "query_pair", "query_pairs",
    "read_arrays", "read_mesh", "source_names",
]

if LIBRARY_VERSION != HEADER_VERSION:  # pragma: no cover - a broken install
    raise ImportError(
        f"geobound: the extension was built against geobound {HEADER_VERSION} "
        f"but links {LIBRARY_VERSION}"
    )
