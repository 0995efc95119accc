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


__all__ = [
    "Answer", "Answers", "CanceledError", "CorruptError", "Error", "Field", "FileError", "Fill",
    "FillLoop", "Form", "InvalidArgumentError", "LimitError", "Mesh", "MeshError",
    "MismatchError", "NoMemoryError", "Pairwise", "ParseError", "Problem", "RimLoop", "Source",
    "SOURCE_NAMES", "colormap", "pairwise", "query_field", "query_pair", "query_pairs",
    "read_mesh", "source_names",
]

if LIBRARY_VERSION != HEADER_VERSION:  # pragma: no cover - a broken install
    raise ImportError(
        f"geobound: the extension was built against geobound {HEADER_VERSION} "
        f"but links {LIBRARY_VERSION}"
    )
