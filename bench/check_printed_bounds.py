#!/usr/bin/env python3
"""Whether the intervals `geobound pairs` prints hold the true geodesics, to the last digit.

For each evaluation case (a directory with incomplete.ply, pairs.tsv and pairs_all.tsv,
whose true_dist column is the geodesic on the complete mesh), runs

    geobound pairs CASE/incomplete.ply --pairs CASE/PAIRS.tsv -o OUT/CASE.PAIRS.answers.tsv

with default options (tight bounds, exact geodesics), for PAIRS = pairs and pairs_all,
and counts the pairs whose printed interval [lower, upper] excludes true_dist. The
comparison is exact: the printed decimals and true_dist's are read as fractions, never
as floats, so an interval that misses by one unit of its 17th digit counts. Exact pairs
(the exact column) are counted apart: their interval is a point up to the 1e-9 rounding
allowance of the lower bound.

A miss is the printing's when the computed upper bound holds the truth and the printed
one does not. The computed upper bound is taken as holed_geodesic (the path's length,
with these options; the library's upper bound is that rounded up by GEOB_EXACT_ROUNDING,
so this attribution errs towards blaming the printing), which geobound prints to the
nearest with 17 digits, reading back as the very double; --computed takes it from another run's answers, for answers printed with fewer
digits. Columns: pairs checked (true_dist finite), exact pairs, printed intervals that
exclude the truth (all; exact pairs'), printed lower bounds above it, computed upper
bounds below it, misses of the printing, and the largest miss relative to the truth.

    bench/check_printed_bounds.py build/geobound [CASES] [--out DIR] [--reuse]
                                  [--computed DIR]

CASES defaults to ../shared/eval/cases beside the repository. --reuse checks the
answers already in --out (an earlier run, or another build's answers put there under
the same names) instead of running geobound. Exits 1 if the printing misses the truth
anywhere or a printed lower bound lies above it.
"""

import argparse
import csv
import glob
import os
import subprocess
import sys
import tempfile
from fractions import Fraction

DEFAULT_CASES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                             "shared", "eval", "cases")


def number(text):
    """A printed number as an exact fraction; None for inf (an upper bound across components)."""
    if text in ("inf", "+inf"):
        return None
    return Fraction(text)


def read_tsv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f, delimiter="\t"))
    return rows[0], rows[1:]


def check(pairs_path, answers_path, computed_path):
    """Counts for one pairs file: pairs, exact pairs, printed intervals that exclude the
    truth (all, exact pairs'), printed lower bounds above it, computed upper bounds below
    it, printed intervals that exclude it though the computed one holds it (the
    printing's misses), and the largest miss relative to the truth."""
    head, pairs = read_tsv(pairs_path)
    ahead, answers = read_tsv(answers_path)
    chead, computed = read_tsv(computed_path)
    ti, tj, tt = head.index("i"), head.index("j"), head.index("true_dist")
    ai, aj = ahead.index("i"), ahead.index("j")
    alo, ahi, aexact = ahead.index("lower"), ahead.index("upper"), ahead.index("exact")
    choled = chead.index("holed_geodesic")
    if not len(pairs) == len(answers) == len(computed):
        sys.exit(f"{answers_path}: {len(answers)} answers ({len(computed)} in {computed_path}) "
                 f"for {len(pairs)} pairs")
    c = dict(pairs=0, exact=0, excluded=0, excluded_exact=0, lower_above=0,
             computed_upper_below=0, by_printing=0, worst=Fraction(0))
    for p, a, k in zip(pairs, answers, computed):
        if (p[ti], p[tj]) != (a[ai], a[aj]) or (k[ai], k[aj]) != (a[ai], a[aj]):
            sys.exit(f"{answers_path}: answer {a[ai]} {a[aj]} for pair {p[ti]} {p[tj]}")
        truth = number(p[tt])
        if truth is None:
            continue
        lower, upper = number(a[alo]), number(a[ahi])
        # the computed upper bound exactly: holed_geodesic, printed to the nearest with
        # 17 digits, reads back as the double the library returned (tight bounds on exact
        # geodesics: the path's length is the upper bound)
        holed = number(k[choled])
        computed_upper = None if holed is None else Fraction(float(holed))
        exact = a[aexact] == "1"
        c["pairs"] += 1
        c["exact"] += exact
        miss = max(lower - truth, Fraction(0) if upper is None else truth - upper)
        if miss > 0:
            c["excluded"] += 1
            c["excluded_exact"] += exact
            c["worst"] = max(c["worst"], miss / truth)
            if lower > truth:
                c["lower_above"] += 1
        upper_below = computed_upper is not None and computed_upper < truth
        c["computed_upper_below"] += upper_below
        if upper is not None and upper < truth and not upper_below:
            c["by_printing"] += 1
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("geobound", help="the geobound command to run")
    ap.add_argument("cases", nargs="?", default=DEFAULT_CASES,
                    help="directory of evaluation cases (default: ../shared/eval/cases)")
    ap.add_argument("--out", help="where the answers go (default: a temporary directory)")
    ap.add_argument("--reuse", action="store_true",
                    help="check the answers already in --out instead of running geobound")
    ap.add_argument("--computed", help="take the computed upper bounds (holed_geodesic) from "
                    "the answers in this directory, of the same library printed with 17 "
                    "digits (default: --out's own)")
    args = ap.parse_args()
    if args.reuse and not args.out:
        sys.exit("--reuse needs --out DIR")
    out = args.out or tempfile.mkdtemp(prefix="check_printed_bounds.")
    os.makedirs(out, exist_ok=True)
    cases = sorted(c for c in glob.glob(os.path.join(args.cases, "*"))
                   if os.path.exists(os.path.join(c, "incomplete.ply")))
    if not cases:
        sys.exit(f"{args.cases}: no evaluation cases (directories with incomplete.ply)")
    columns = ("pairs", "exact", "excluded", "excluded_exact", "lower_above",
               "computed_upper_below", "by_printing")
    total = dict.fromkeys(columns, 0)
    print(f"{'case':<19} {'pairs file':<14} {'pairs':>6} {'exact':>6} {'excluded':>8} "
          f"{'of exact':>8} {'lower>truth':>11} {'computed upper<truth':>20} "
          f"{'by printing':>11} {'worst miss':>10}")
    for case in cases:
        name = os.path.basename(case)
        for pairs_name in ("pairs", "pairs_all"):
            pairs_path = os.path.join(case, pairs_name + ".tsv")
            if not os.path.exists(pairs_path):
                continue
            file_name = f"{name}.{pairs_name}.answers.tsv"
            answers = os.path.join(out, file_name)
            if not args.reuse:
                run = subprocess.run([args.geobound, "pairs", os.path.join(case, "incomplete.ply"),
                                      "--pairs", pairs_path, "-o", answers, "-q"],
                                     stderr=subprocess.PIPE, text=True)
                if run.returncode:  # its warnings (a loop left open) only when it failed
                    sys.exit(f"{args.geobound} pairs on {name}/{pairs_name}.tsv failed:\n"
                             f"{run.stderr}")
            computed = os.path.join(args.computed, file_name) if args.computed else answers
            c = check(pairs_path, answers, computed)
            for k in columns:
                total[k] += c[k]
            print(f"{name:<19} {pairs_name + '.tsv':<14} {c['pairs']:>6} {c['exact']:>6} "
                  f"{c['excluded']:>8} {c['excluded_exact']:>8} {c['lower_above']:>11} "
                  f"{c['computed_upper_below']:>20} {c['by_printing']:>11} "
                  f"{float(c['worst']):>10.2e}")
    print(f"{total['excluded']} of {total['pairs']} printed intervals exclude the truth "
          f"({total['excluded_exact']} of {total['exact']} exact pairs'), "
          f"{total['by_printing']} of them where the computed interval holds it; "
          f"{total['lower_above']} lower bounds above it, "
          f"{total['computed_upper_below']} computed upper bounds below it "
          f"(answers in {out})")
    return 1 if total["by_printing"] or total["lower_above"] else 0


if __name__ == "__main__":
    sys.exit(main())
