/*
 * Weighted SMACOF against L-BFGS: the same stationary stress from the same classical
 * MDS start (weighted and unweighted); the stress never rises (majorisation); the
 * uniform-weight fast path equals the general V+; disconnected weight graphs (two
 * clusters and a lone sample) are solved per block, each block's centroid kept; a
 * numerically singular V is refused with its block named.
 */
#include "check.h"

#include "cmds/cmds.h"
#include "smacof/smacof.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

/* n samples on a bent sheet in R^3 (z = sin u cos v) with distances stretched by up to
 * +-8 %; weights in [0.3, 1], one pair in 8 at w = 0 with delta = inf. Samples with
 * index >= split (if split < n) form a second cluster: w = 0, delta = inf to the first. */
typedef struct problem {
    size_t n;
    double *delta, *weight;
    double *full; /* delta before the w = 0 pairs became inf */
} problem;

static problem make_problem(size_t n, size_t split, uint64_t seed)
{
    problem p = {.n = n};
    double *pts = malloc(n * 3 * sizeof *pts);
    p.delta = malloc(n * n * sizeof *p.delta);
    p.weight = malloc(n * n * sizeof *p.weight);
    p.full = malloc(n * n * sizeof *p.full);
    for (size_t i = 0; i < n; i++) {
        double u = 2.385 * cmds_random(&seed), v = 1.7 * cmds_random(&seed);
        pts[i * 3] = u + (i >= split ? 9.0 : 0.0);
        pts[i * 3 + 1] = v;
        pts[i * 3 + 2] = sin(u) * cos(v);
    }
    for (size_t i = 0; i < n; i++) {
        p.delta[i * n + i] = p.weight[i * n + i] = p.full[i * n + i] = 0;
        for (size_t j = i + 1; j < n; j++) {
            double s = 0;
            for (int c = 0; c < 3; c++)
                s += (pts[i * 3 + c] - pts[j * 3 + c]) * (pts[i * 3 + c] - pts[j * 3 + c]);
            double d = sqrt(s) * (1 + 0.08 * cmds_random(&seed));
            double w = 0.65 + 0.35 * cmds_random(&seed);
            p.full[i * n + j] = p.full[j * n + i] = d;
            if (cmds_random(&seed) < -0.75 || (i < split) != (j < split)) {
                w = 0;
                d = INFINITY;
            }
            p.delta[i * n + j] = p.delta[j * n + i] = d;
            p.weight[i * n + j] = p.weight[j * n + i] = w;
        }
    }
    free(pts);
    return p;
}

static void problem_free(problem *p)
{
    free(p->delta);
    free(p->weight);
    free(p->full);
}

/* Every stress SMACOF reports, to check that none rises. */
typedef struct trace {
    int n;
    double last, worst_rise;
} trace;

static int record(void *user, const geob_progress *pr)
{
    trace *t = user;
    if (t->n++ > 0)
        t->worst_rise = fmax(t->worst_rise, (pr->stress - t->last) / t->last);
    t->last = pr->stress;
    return 0;
}

static geob_stress_report solve(const problem *p, const double *weight, geob_solver solver,
                                const double *start, double *x, trace *t)
{
    geob_stress_options o;
    geob_stress_options_init(&o);
    o.solver = solver;
    o.rel_tol = 0; /* stop by the gradient rule only */
    o.grad_tol = 1e-10;
    o.max_iter = 100000;
    o.progress = t ? record : NULL;
    o.progress_user = t;
    geob_stress_report r;
    geob_stress_report_init(&r);
    memcpy(x, start, p->n * 3 * sizeof *x);
    geob_status st = geob_lsmds(p->delta, weight, p->n, p->n, 3, &o, x, &r);
    if (st)
        printf("FAIL geob_lsmds: %s\n", geob_errmsg());
    return r;
}

/* Stopped by the gradient rule, or where floating point allows no further decrease
 * (grad_tol 1e-10 is close to what rounding allows). */
static bool converged(const geob_stress_report *r)
{
    return r->reason == GEOB_STOP_GRADIENT || r->reason == GEOB_STOP_STALLED;
}

static void test_same_stress(void)
{
    printf("-- SMACOF and L-BFGS reach the same stress from the same classical MDS start\n");
    const size_t n = 150;
    problem p = make_problem(n, n, 3);
    double *start = malloc(n * 3 * sizeof *start), *xs = malloc(n * 3 * sizeof *xs);
    double *xl = malloc(n * 3 * sizeof *xl);
    CHECK_STATUS(geob_cmds(p.delta, n, n, 3, GEOB_CMDS_AUTO, start, NULL), GEOB_OK, NULL);
    for (int weighted = 1; weighted >= 0; weighted--) {
        const double *w = weighted ? p.weight : NULL;
        problem q = p;
        if (!weighted) /* the w = 0 pairs get their distances back */
            q.delta = p.full;
        trace t = {0};
        geob_stress_report rs = solve(&q, w, GEOB_SOLVER_SMACOF, start, xs, &t);
        geob_stress_report rl = solve(&q, w, GEOB_SOLVER_LBFGS, start, xl, NULL);
        /* Both stop where |grad E| < 1e-10 sqrt(sum w delta^2): at a non-degenerate
         * minimum the stress then exceeds the minimum by O(|grad|^2 / curvature), far
         * below 1e-12 relative, so the two agree to rounding when they find the same
         * minimum (the same basin: both descend from the same start). */
        double rel = fabs(rs.stress - rl.stress) / rl.stress;
        CHECK(rel < 1e-10 && converged(&rs) && converged(&rl),
              "%s, n = %zu: SMACOF %.12g (%d "
              "iterations, reason %d), L-BFGS %.12g (%d iterations, %d evaluations, reason %d): "
              "relative difference %.2e (< 1e-10)",
              weighted ? "weighted" : "unweighted", n, rs.stress, rs.iterations, (int)rs.reason,
              rl.stress, rl.iterations, rl.evaluations, (int)rl.reason, rel);
        CHECK(t.n == rs.iterations && t.worst_rise <= 1e-13,
              "%s: SMACOF's stress never "
              "rises over %d iterations (largest relative rise %.2e, rounding: <= 1e-13)",
              weighted ? "weighted" : "unweighted", t.n, t.worst_rise);
    }
    free(xl);
    free(xs);
    free(start);
    problem_free(&p);
}

/* SMACOF for a fixed number of iterations through the private entry. */
static double smacof_steps(const problem *p, const double *weight, int allow_uniform, int steps,
                           const double *start, double *x)
{
    stress_problem sp = {.delta = p->delta, .weight = weight, .n = p->n, .ld = p->n, .k = 3};
    stress_workspace *ws = NULL;
    stress_rules rules = {.rel_tol = 0,
                          .grad_stop = 0,
                          .max_iter = steps,
                          .stage = GEOB_STAGE_LSMDS,
                          .who = "smacof"};
    stress_outcome out = {0};
    memcpy(x, start, p->n * 3 * sizeof *x);
    if (stress_workspace_create(&sp, GEOB_KERNEL_FUSED, 1, 0, &ws) ||
        smacof_minimize(&sp, ws, &rules, allow_uniform, x, &out))
        printf("FAIL smacof: %s\n", geob_errmsg());
    stress_workspace_free(ws);
    return out.stress;
}

static void test_uniform_path(void)
{
    printf("-- uniform weights: the fast path J / (w n) equals the general V+\n");
    const size_t n = 90;
    problem p = make_problem(n, n, 8);
    for (size_t i = 0; i < n * n; i++)
        if (isinf(p.delta[i]))
            p.delta[i] = 2.2;
    double *w = malloc(n * n * sizeof *w), *start = malloc(n * 3 * sizeof *start);
    double *fast = malloc(n * 3 * sizeof *fast), *general = malloc(n * 3 * sizeof *general);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            w[i * n + j] = i == j ? 0.0 : 0.7;
    geob_cmds(p.delta, n, n, 3, GEOB_CMDS_DSYEVR, start, NULL);
    for (int c = 0; c < 2; c++) {
        const double *weight = c ? w : NULL;
        double ef = smacof_steps(&p, weight, 1, 60, start, fast);
        double eg = smacof_steps(&p, weight, 0, 60, start, general);
        double dx = 0, big = 0;
        for (size_t i = 0; i < n * 3; i++) {
            dx = fmax(dx, fabs(fast[i] - general[i]));
            big = fmax(big, fabs(general[i]));
        }
        CHECK(fabs(ef - eg) <= 1e-11 * eg && dx <= 1e-10 * big,
              "%s: 60 iterations, fast path "
              "stress %.12g, general %.12g; coordinates differ by %.2e of %.3g (<= 1e-10)",
              c ? "all weights 0.7" : "weight NULL", ef, eg, dx, big);
    }
    free(general);
    free(fast);
    free(start);
    free(w);
    problem_free(&p);
}

static void test_disconnected(void)
{
    printf("-- a disconnected weight graph: two clusters and a lone sample\n");
    const size_t n = 121, split = 70, lone = 120;
    problem p = make_problem(n, split, 13);
    for (size_t j = 0; j < n; j++) /* sample 120 has weight 0 to every other */
        if (j != lone) {
            p.weight[lone * n + j] = p.weight[j * n + lone] = 0;
            p.delta[lone * n + j] = p.delta[j * n + lone] = INFINITY;
        }
    double *start = malloc(n * 3 * sizeof *start), *xs = malloc(n * 3 * sizeof *xs);
    double *xl = malloc(n * 3 * sizeof *xl);
    CHECK_STATUS(geob_cmds(p.delta, n, n, 3, GEOB_CMDS_AUTO, start, NULL), GEOB_OK, NULL);
    geob_stress_report rs = solve(&p, p.weight, GEOB_SOLVER_SMACOF, start, xs, NULL);
    geob_stress_report rl = solve(&p, p.weight, GEOB_SOLVER_LBFGS, start, xl, NULL);
    double rel = fabs(rs.stress - rl.stress) / rl.stress;
    CHECK(rel < 1e-10 && converged(&rs) && converged(&rl),
          "SMACOF per block %.12g (%d "
          "iterations, reason %d), L-BFGS %.12g (reason %d): relative difference %.2e "
          "(< 1e-10)",
          rs.stress, rs.iterations, (int)rs.reason, rl.stress, (int)rl.reason, rel);
    double moved = 0;
    for (int b = 0; b < 2; b++) {
        size_t lo = b ? split : 0, hi = b ? lone : split;
        for (int c = 0; c < 3; c++) {
            double before = 0, after = 0;
            for (size_t i = lo; i < hi; i++) {
                before += start[i * 3 + (size_t)c];
                after += xs[i * 3 + (size_t)c];
            }
            moved = fmax(moved, fabs(after - before) / (double)(hi - lo));
        }
    }
    CHECK(moved < 1e-12,
          "each cluster's centroid stays where classical MDS put it (moved by "
          "%.2e)",
          moved);
    CHECK(memcmp(xs + lone * 3, start + lone * 3, 3 * sizeof *xs) == 0,
          "the lone sample never moves: (%.4g, %.4g, %.4g)", xs[lone * 3], xs[lone * 3 + 1],
          xs[lone * 3 + 2]);
    free(xl);
    free(xs);
    free(start);
    problem_free(&p);
}

static void test_singular(void)
{
    printf("-- a weight too small for V to be inverted in floating point\n");
    double delta[9] = {0, 1, 1.5, 1, 0, 1.2, 1.5, 1.2, 0};
    double w[9] = {0, 1e-300, 1e-300, 1e-300, 0, 1e-300, 1e-300, 1e-300, 0};
    w[1] = w[3] = 2e-300; /* not uniform: the general path */
    double x[6] = {0, 0, 1, 0, 0, 1.2};
    geob_stress_options o;
    geob_stress_options_init(&o);
    o.solver = GEOB_SOLVER_SMACOF;
    CHECK_STATUS(geob_lsmds(delta, w, 3, 3, 2, &o, x, NULL), GEOB_EINVAL,
                 "not positive definite in numbers for the block of sample 0 (3 samples)");
}

int main(void)
{
    test_same_stress();
    test_uniform_path();
    test_disconnected();
    test_singular();
    return check_report("test_smacof");
}
