#!/usr/bin/env python3
"""scikit-learn's SMACOF on a problem written by bench_solvers, timed.

    sklearn_smacof.py DELTA.f64 INIT.f64 OUT.f64 [EPS_REL [MAX_ITER]]

Reads the n by n dissimilarities and the n by k start (each file: a text line
"f64 ROWS COLS", then ROWS x COLS little-endian float64), runs
sklearn.manifold.smacof(metric=True, n_init=1, init=start, unweighted,
normalized_stress off, eps, max_iter) and writes the result X to OUT.f64. Prints one
line: "result stress E seconds T iterations N sklearn_stress S version V".

Like for like: E is recomputed here from the returned X as sum_{i<j} (delta_ij -
|x_i - x_j|)^2, with exact differences (scipy's pdist), the stress geobound reports.
sklearn's own stress (S) is computed from its Gram-trick euclidean_distances over the
full n by n matrix and halved, i.e. also the sum over i < j (checked below in the
installed version's source, and printed), but at the iterate before its last Guttman
transform, so it is a little above the stress of the X it returns.

The stopping test of sklearn is (previous - stress / sum_i |x_i|) < eps, a quantity
with the units of the data: EPS_REL (default 1e-8) is taken relative to its value at
the start, so that the run is as tight for every data scale; MAX_ITER defaults to
3000. Only the call to smacof is timed.
"""
import inspect
import sys
import time

import numpy as np
import sklearn
from scipy.spatial.distance import pdist, squareform
from sklearn.manifold import smacof
from sklearn.manifold import _mds


def read_f64(path):
    with open(path, "rb") as f:
        tag, rows, cols = f.readline().split()
        if tag != b"f64":
            raise ValueError(f"{path}: not an f64 file")
        rows, cols = int(rows), int(cols)
        data = np.frombuffer(f.read(rows * cols * 8), dtype="<f8")
    if data.size != rows * cols:
        raise ValueError(f"{path}: truncated")
    return data.reshape(rows, cols).astype(np.float64)


def write_f64(path, a):
    a = np.ascontiguousarray(a, dtype="<f8")
    with open(path, "wb") as f:
        f.write(f"f64 {a.shape[0]} {a.shape[1]}\n".encode())
        f.write(a.tobytes())


def stress_upper(x, delta):
    """sum over i < j of (delta_ij - |x_i - x_j|)^2, exact differences."""
    d = pdist(x)
    iu = np.triu_indices(delta.shape[0], 1)
    return float(((delta[iu] - d) ** 2).sum())


def stress_definition():
    """How the installed sklearn sums its stress, from its source."""
    source = inspect.getsource(_mds._smacof_single)
    if "** 2).sum() / 2" in source:
        return "full matrix sum / 2 = sum over i<j"
    return "unknown (not '** 2).sum() / 2'): compare the recomputed stress only"


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    delta = read_f64(argv[1])
    start = read_f64(argv[2])
    eps_rel = float(argv[4]) if len(argv) > 4 else 1e-8
    max_iter = int(argv[5]) if len(argv) > 5 else 3000
    # sklearn's convergence quantity at the start: stress / sum of the norms of X
    e0 = stress_upper(start, delta)
    eps = eps_rel * e0 / np.sqrt((start ** 2).sum(axis=1)).sum()
    kwargs = dict(metric=True, n_components=start.shape[1], init=start.copy(), n_init=1,
                  max_iter=max_iter, eps=eps, return_n_iter=True)
    if "normalized_stress" in inspect.signature(smacof).parameters:
        kwargs["normalized_stress"] = False
    at_start = e0 / np.sqrt((start ** 2).sum(axis=1)).sum()
    print(f"sklearn {sklearn.__version__}: stress definition {stress_definition()}; "
          f"eps {eps:.3g} ({eps_rel:g} of the start's {at_start:.4g}), max_iter {max_iter}")
    t0 = time.perf_counter()
    x, own, n_iter = smacof(delta, **kwargs)
    seconds = time.perf_counter() - t0
    write_f64(argv[3], x)
    print(f"result stress {stress_upper(x, delta):.17g} seconds {seconds:.6f} iterations "
          f"{n_iter} sklearn_stress {own:.17g} version {sklearn.__version__}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
