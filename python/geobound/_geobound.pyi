# Type stubs of the extension module (python/src/_geobound.c); the package re-exports
# these names (geobound/__init__.py). docs/python.md describes each.
from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, bytes, "PathLike[str]", "PathLike[bytes]"]
_Ids = Union[int, Sequence[int], npt.ArrayLike]
_Progress = Optional[Callable[[Any], Any]]

__version__: str
EXACT_ROUNDING: float
HEADER_VERSION: int
LIBRARY_VERSION: int

class Error(Exception):
    status: int
    status_name: str
    message: str
class InvalidArgumentError(Error, ValueError): ...
class NoMemoryError(Error, MemoryError): ...
class FileError(Error, OSError): ...
class ParseError(Error, ValueError): ...
class MeshError(Error): ...
class CorruptError(Error): ...
class LimitError(Error): ...
class CanceledError(Error): ...
class MismatchError(Error): ...

class RimLoop(tuple):
    verts: np.ndarray
    n_edges: int
    length: float
    closed: bool

class Problem(tuple):
    kind: str
    is_error: bool
    element: int
    other: Optional[int]
    message: str

class FillLoop(tuple):
    loop: int
    n_rim_edges: int
    n_verts_added: int
    n_faces_added: int
    filled: bool
    reason: str
    n_crossings: int
    crossing: str
    joined: Optional[int]

class Fill(tuple):
    mesh: "Mesh"
    patch_verts: np.ndarray
    patch_faces: np.ndarray
    loops: list[FillLoop]
    n_filled: int

class Mesh:
    def __init__(self, V: npt.ArrayLike, F: npt.ArrayLike, *, keep_invalid: bool = ...,
                 allow_nonmanifold: bool = ...) -> None: ...
    n_verts: int
    n_faces: int
    n_edges: int
    n_rim_edges: int
    n_rim_loops: int
    n_components: int
    n_errors: int
    n_nonmanifold_edges: int
    n_nonmanifold_vertices: int
    mean_edge_length: float
    vertices: np.ndarray
    faces: np.ndarray
    components: np.ndarray
    rim_loops: list[RimLoop]
    problems: list[Problem]
    problem_counts: dict[str, int]
    def distance(self, source: _Ids, *, geodesics: str = ..., counts: bool = ...,
                 stop_radius: Optional[float] = ..., targets: Optional[_Ids] = ...) -> Any: ...
    def distances(self, sources: _Ids, *, geodesics: str = ..., threads: int = ...,
                  weights: bool = ..., progress: _Progress = ...,
                  progress_interval: float = ...) -> Any: ...
    def geodesic_path(self, source: int, target: int, *, edges: bool = ...) -> Any: ...
    def fill(self, *, fair: bool = ..., cotangent: bool = ..., fixed_rings: int = ...,
             density: float = ..., max_loop_edges: int = ..., progress: _Progress = ...,
             keep_crossing: bool = ...) -> Fill: ...
    def write_ply(self, path: _Path, *, scalars: Optional[dict[str, npt.ArrayLike]] = ...,
                  rgb: Optional[npt.ArrayLike] = ..., ascii: bool = ...,
                  comment: Optional[str] = ...) -> None: ...
    def render_png(self, path: _Path, rgb: npt.ArrayLike, *, width: int = ..., height: int = ...,
                   views: int = ..., title: Optional[str] = ..., bar_lo: float = ...,
                   bar_hi: float = ..., bar_label: Optional[str] = ...) -> None: ...

class Form:
    @classmethod
    def build(cls, mesh: Mesh, *, samples: int = ..., dim: int = ..., solver: str = ...,
              seed: int = ..., fill: bool = ..., threads: int = ..., max_iter: int = ...,
              rel_tol: float = ..., grad_tol: float = ..., memory_limit: int = ...,
              progress: _Progress = ...) -> "Form": ...
    @classmethod
    def load(cls, path: _Path) -> "Form": ...
    def save(self, path: _Path) -> None: ...
    def check_mesh(self, mesh: Mesh) -> None: ...
    mesh: Mesh
    filled: Optional[Mesh]
    n_samples: int
    dim: int
    samples: np.ndarray
    embedding: np.ndarray
    coordinates: np.ndarray
    options: dict[str, Any]
    report: dict[str, Any]

class Answer(tuple):
    i: int
    j: int
    estimate: float
    lower: float
    upper: float
    error_bound: float
    holed_geodesic: float
    fmm_distance: float
    n_edges: int
    n_rim: int
    exact: bool
    source: str
    certified: bool

class Answers(tuple):
    i: np.ndarray
    j: np.ndarray
    estimate: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    error_bound: np.ndarray
    holed_geodesic: np.ndarray
    fmm_distance: np.ndarray
    n_edges: np.ndarray
    n_rim: np.ndarray
    exact: np.ndarray
    source: np.ndarray
    certified: np.ndarray

class Field(tuple):
    estimate: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

class Pairwise(tuple):
    estimate: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    error_bound: np.ndarray
    exact: np.ndarray

_Model = Union[Form, Mesh]

def read_mesh(path: _Path, *, keep_invalid: bool = ..., allow_nonmanifold: bool = ...,
              format: str = ...) -> Mesh: ...
def query_pairs(model: _Model, pairs: npt.ArrayLike, *, bounds: str = ..., estimate: str = ...,
                geodesics: str = ..., threads: int = ..., slack: Optional[float] = ...,
                progress: _Progress = ...) -> Answers: ...
def query_pair(model: _Model, i: int, j: int, *, bounds: str = ..., estimate: str = ...,
               geodesics: str = ..., threads: int = ..., slack: Optional[float] = ...) -> Answer: ...
def query_field(model: _Model, source: int, *, bounds: str = ..., estimate: str = ...,
                geodesics: str = ..., threads: int = ..., slack: Optional[float] = ...) -> Field: ...
def pairwise(model: _Model, ids: npt.ArrayLike, *, bounds: str = ..., estimate: str = ...,
             geodesics: str = ..., threads: int = ..., slack: Optional[float] = ...,
             progress: _Progress = ...) -> Pairwise: ...
def colormap(values: npt.ArrayLike, lo: float, hi: float) -> np.ndarray: ...
