#!/usr/bin/python3
"""evaluate: geobound on the evaluation cases, scored against the true geodesics.

  bench/evaluate.py [--geobound build/geobound] [--cases ../shared/eval/cases]
                    [--samples 1000] [--dims 3,4] [--out docs/evaluation.md] [--work DIR]

For every case folder (incomplete.ply, pairs.tsv, pairs_all.tsv) and every dimension:
builds the canonical form of the incomplete mesh with `geobound build` (which also
fills its holes), answers all pairs of pairs.tsv and pairs_all.tsv with `geobound
pairs` in several configurations (CONFIGS: bounds, estimate, geodesics on the scan):
the paper's (paper bounds, the form's estimate, fast marching), tight bounds with the
form's or the filled scan's estimate, on fast marching and on exact geodesics (the
default: tight, filled, exact); those that do not depend on the form's dimension, and
the slower exact ones, once, at the first dimension. It runs the case's scorer
(score.py, next to the cases folder) and collects its JSON summary. Writes a Markdown
report: coverage per set, the paper's Table 1 percentages, the true relative error of
each estimate against the two naive answers (the incomplete mesh's geodesic and the
straight segment), and the fast-marching error behind each miss.
Only the incomplete mesh is read by geobound; the truth is read by the scorer.
"""
import argparse
import json
import os
import subprocess
import sys
import time

SETS = ["hole", "hole_b>=20", "detour>=5%", "all_sample"]
# (bounds, estimate, geodesics) answered for each case; the first is the paper's method,
# the last geobound's defaults
CONFIGS = [("paper", "form", "fmm"), ("paper", "form", "exact"), ("tight", "form", "fmm"),
           ("tight", "form", "exact"), ("tight", "filled", "fmm"), ("tight", "filled", "exact")]
DEFAULT = ("tight", "filled", "exact")


def label(config):
    return ", ".join(config)


def first_dim_only(config):
    """Answered once per case: the filled estimate does not use the form, and exact
    geodesics cost a window propagation per vertex."""
    return config[1] == "filled" or config[2] == "exact"


def run(cmd):
    t0 = time.time()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("evaluate: %s failed (%d):\n%s%s" % (" ".join(cmd), r.returncode, r.stdout, r.stderr))
    return time.time() - t0, r.stdout + r.stderr


def read_tsv(path):
    with open(path) as f:
        head = f.readline().split()
        rows = [line.rstrip("\n").split("\t") for line in f if line.strip()]
    return head, rows


def pairs_file(case, work):
    """i j of pairs.tsv then pairs_all.tsv, each pair once."""
    out = os.path.join(work, os.path.basename(case) + "_pairs.tsv")
    seen = set()
    with open(out, "w") as f:
        f.write("i\tj\n")
        for name in ("pairs.tsv", "pairs_all.tsv"):
            path = os.path.join(case, name)
            if not os.path.exists(path):
                continue
            _, rows = read_tsv(path)
            for r in rows:
                key = (min(int(r[0]), int(r[1])), max(int(r[0]), int(r[1])))
                if key not in seen:
                    seen.add(key)
                    f.write("%s\t%s\n" % (r[0], r[1]))
    return out, len(seen)


def misses(case, answers):
    """Pairs of the case whose truth falls outside [lower, upper], with the relative
    fast-marching error of their incomplete-mesh geodesic (fmm = the answer's
    holed_geodesic is a traced path; the case's holed_dist is exact)."""
    ans = {}
    head, rows = read_tsv(answers)
    col = {h: k for k, h in enumerate(head)}
    for r in rows:
        i, j = int(r[0]), int(r[1])
        ans[(min(i, j), max(i, j))] = r
    out = []
    for name in ("pairs.tsv", "pairs_all.tsv"):
        h, rows = read_tsv(os.path.join(case, name))
        c = {x: k for k, x in enumerate(h)}
        for r in rows:
            i, j = int(r[c["i"]]), int(r[c["j"]])
            a = ans.get((min(i, j), max(i, j)))
            if a is None:
                continue
            true = float(r[c["true_dist"]])
            lo, up = float(a[col["lower"]]), float(a[col["upper"]])
            if not (lo <= true * (1 + 1e-6) and true <= up * (1 + 1e-6)):
                holed = float(r[c["holed_dist"]])
                out.append({"i": i, "j": j, "true": true, "lower": lo, "upper": up,
                            "holed_exact": holed, "traced": float(a[col["holed_geodesic"]]),
                            "side": "lower" if lo > true else "upper",
                            "flagged": a[col["exact"]] == "1"})
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geobound", default=os.path.join(root, "build", "geobound"))
    ap.add_argument("--cases", default=os.path.join(root, "..", "shared", "eval", "cases"))
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--dims", default="3,4")
    ap.add_argument("--out", default=os.path.join(root, "docs", "evaluation.md"))
    ap.add_argument("--work", default=os.path.join(root, "build", "evaluation"))
    args = ap.parse_args()
    scorer = os.path.join(os.path.dirname(os.path.normpath(args.cases)), "score.py")
    if not os.path.isdir(args.cases) or not os.path.exists(scorer):
        sys.exit("evaluate: no cases at %s (or no scorer at %s)" % (args.cases, scorer))
    os.makedirs(args.work, exist_ok=True)
    dims = [int(d) for d in args.dims.split(",")]
    cases = sorted(d for d in os.listdir(args.cases) if os.path.isdir(os.path.join(args.cases, d)))
    results, fills = {}, {}
    for name in cases:
        case = os.path.join(args.cases, name)
        pairs, n_pairs = pairs_file(case, args.work)
        for dim in dims:
            form = os.path.join(args.work, "%s_k%d.form" % (name, dim))
            t_build, log = run([args.geobound, "build", os.path.join(case, "incomplete.ply"), "-o", form,
                                "--samples", str(args.samples), "--dim", str(dim)])
            fills[name] = [line.split(": ", 1)[1] for line in log.splitlines() if "rim loops filled" in line]
            for config in CONFIGS:
                if first_dim_only(config) and dim != dims[0]:
                    continue
                tag = "%s_k%d_%s" % (name, dim, "_".join(config))
                answers = os.path.join(args.work, tag + ".tsv")
                t_query, _ = run([args.geobound, "pairs", form, "--pairs", pairs, "-o", answers,
                                  "--bounds", config[0], "--estimate", config[1],
                                  "--geodesics", config[2]])
                summary = os.path.join(args.work, tag + ".json")
                run(["/usr/bin/python3", scorer, case, answers, "--quiet", "--json", summary])
                with open(summary) as f:
                    results[(name, dim, config)] = {"score": json.load(f), "build_s": t_build,
                                                    "query_s": t_query, "n_pairs": n_pairs,
                                                    "misses": misses(case, answers)}
                print("%s k=%d %s: built in %.1f s, %d pairs in %.1f s" % (
                    name, dim, label(config), t_build, n_pairs, t_query))
    write_report(args, cases, dims, results, fills)


def pct(x):
    return "%.2f" % (100 * x)


def write_report(args, cases, dims, results, fills):
    L = []
    L.append("# Evaluation on the cases of ../shared/eval")
    L.append("")
    L.append("Made by `bench/evaluate.py --samples %d --dims %s`: for each case, the canonical form of the"
             " incomplete mesh (%d farthest point samples, L-BFGS) and the fill of its holes, every pair of"
             " pairs.tsv and pairs_all.tsv answered in six configurations (bounds, estimate, geodesics on"
             " the scan: the paper's method is paper, form, fmm; geobound's defaults tight, filled, exact;"
             " the filled and the exact ones at the first dimension only), scored by the case's score.py"
             " against the"
             " true geodesic on the complete mesh. Sets: `hole` = pairs whose incomplete-mesh geodesic"
             " goes around a hole; `hole_b>=20` = those with at least 20 rim edges on the path (the"
             " paper's test set); `detour>=5%%` = those whose incomplete-mesh geodesic is at least 5 %%"
             " too long; `all_sample` = a random sample of all pairs." % (args.samples, args.dims, args.samples))
    L.append("")
    L.append("## Which to use")
    L.append("")
    L.append("Use **tight bounds, the filled estimate and exact geodesics** (the defaults). Both bound modes"
             " share the upper bound, the length of a path on the scan (certified); tight's lower bound takes"
             " the paths that may leave the scan through its holes into account, so its intervals are"
             " narrower, and its \"exact\" flag is certified rather than guessed. On exact geodesics the tight"
             " bounds need no slack (a rounding allowance of 1e-9 only) and hold unconditionally; on fast"
             " marching they assume it runs at most fmm_slack (5 %) long. The estimate never moves a bound:"
             " it is clamped into the interval, and the filled scan's geodesic (exact on exact geodesics) is"
             " far closer to the truth"
             " than the canonical form's distance (tables below). Paper mode with the form's estimate is the"
             " paper's method, its rule that a path along no rim edge is exact (error bound 0) included: a"
             " heuristic, whose misses the coverage table counts. The form's estimate stays for pairs the fill"
             " cannot join (separate components that no patch joins) and as a shape descriptor. Fast"
             " marching stays for speed: answering is 10-50 times faster (the time table).")
    L.append("")
    L.append("Fill of each case's incomplete mesh: " + "; ".join(
        "%s %s" % (name, ", ".join(fills.get(name, [])) or "-") for name in cases) + ".")
    L.append("")
    for dim in dims:
        L.append("## R^%d" % dim)
        L.append("")
        L.append("### Coverage: the truth inside [lower, upper] (relative tolerance 1e-6)")
        L.append("")
        L.append("| case | bounds, estimate, geodesics | " + " | ".join(SETS) + " |")
        L.append("|---|---|" + "---|" * len(SETS))
        for name in cases:
            for config in CONFIGS:
                r = results.get((name, dim, config))
                if not r:
                    continue
                sets = r["score"]["sets"]
                cells = []
                for s in SETS:
                    v = sets.get(s, {})
                    cells.append("%s %% (%d pairs)" % (pct(v["coverage_tol"]), v["answered"]) if "coverage_tol" in v else "-")
                L.append("| %s | %s | %s |" % (name, label(config), " | ".join(cells)))
        L.append("")
        L.append("### The paper's Table 1: share of pairs with error bound e under 0.25 / 0.5 / 0.75 / 1 (%)")
        L.append("")
        L.append("| case | set | bounds, estimate, geodesics | < 0.25 | < 0.5 | < 0.75 | < 1 |")
        L.append("|---|---|---|---|---|---|---|")
        for name in cases:
            for s in ("hole", "hole_b>=20", "detour>=5%"):
                for config in CONFIGS:
                    r = results.get((name, dim, config))
                    if not r or s not in r["score"]["sets"] or "table1_answer_bounds" not in r["score"]["sets"][s]:
                        continue
                    t = r["score"]["sets"][s]["table1_answer_bounds"]
                    L.append("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f |" % (
                        name, s, label(config), t["0.25"], t["0.5"], t["0.75"], t["1.0"]))
        L.append("")
        L.append("### True relative error |d - true| / true, median (p90)")
        L.append("")
        L.append("| case | set | tight, filled, exact | tight, form, fmm | paper, form, fmm | incomplete-mesh"
                 " geodesic | straight segment | filled / better naive |")
        L.append("|---|---|---|---|---|---|---|---|")
        for name in cases:
            for s in ("hole", "detour>=5%", "all_sample"):
                rs = [results.get((name, dims[0], DEFAULT)), results.get((name, dim, ("tight", "form", "fmm"))),
                      results.get((name, dim, ("paper", "form", "fmm")))]
                if not all(rs) or s not in rs[0]["score"]["sets"]:
                    continue
                e = [r["score"]["sets"][s]["true_rel_error"] for r in rs]
                f = lambda x: "%.4f (%.4f)" % (x["median"], x["p90"])
                better = min(e[0]["holed_dist"]["median"], e[0]["euclid"]["median"])
                ratio = "%.2f" % (e[0]["estimate"]["median"] / better) if better > 0 else "-"
                L.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
                    name, s, f(e[0]["estimate"]), f(e[1]["estimate"]), f(e[2]["estimate"]),
                    f(e[0]["holed_dist"]), f(e[0]["euclid"]), ratio))
        L.append("")
        L.append("### Misses")
        L.append("")
        any_miss = False
        for name in cases:
            for config in CONFIGS:
                r = results.get((name, dim, config))
                if not r or not r["misses"]:
                    continue
                any_miss = True
                m = r["misses"]
                lows = [x for x in m if x["side"] == "lower"]
                ups = [x for x in m if x["side"] == "upper"]
                flagged = sum(x["flagged"] for x in m)
                L.append("- %s, %s: %d pairs (%d with the lower bound above the truth, %d with the upper"
                         " below it; %d flagged exact%s)." % (
                             name, label(config), len(m), len(lows), len(ups), flagged,
                             ", by the paper's rule m_h = 0: its heuristic" if config[0] == "paper" else ""))
                for x in m[:5]:
                    L.append("  - %d-%d: true %.6g, interval [%.6g, %.6g]; exact incomplete-mesh geodesic"
                             " %.6g, traced %.6g (%+.3f %%)" % (x["i"], x["j"], x["true"], x["lower"], x["upper"],
                                                             x["holed_exact"], x["traced"],
                                                             100 * (x["traced"] / x["holed_exact"] - 1)))
        if not any_miss:
            L.append("None: every true geodesic lies in its interval, in every configuration, for every case.")
        L.append("")
    L.append("## Time")
    L.append("")
    L.append("Wall-clock seconds on the 2-core machine that ran the evaluation, with other work running beside it:"
             " compare within a row, not across runs.")
    L.append("")
    L.append("| case | k | form build and fill (s) | pairs | " +
             " | ".join("answering, %s (s)" % label(c) for c in CONFIGS) + " |")
    L.append("|---|---|---|---|" + "---|" * len(CONFIGS))
    for name in cases:
        for dim in dims:
            rs = [results.get((name, dim, c)) for c in CONFIGS]
            if rs[0]:
                L.append("| %s | %d | %.1f | %d | %s |" % (name, dim, rs[0]["build_s"], rs[0]["n_pairs"],
                                                          " | ".join("%.1f" % r["query_s"] if r else "-"
                                                                     for r in rs)))
    L.append("")
    with open(args.out, "w") as f:
        f.write("\n".join(L) + "\n")
    print("wrote", args.out)


if __name__ == "__main__":
    main()
