/*
 * Least-squares MDS by L-BFGS and its stress kernels: gradients against central
 * finite differences (weighted and unweighted, both kernels, the any-k loop, k = 1..5);
 * FUSED against BLAS; 1 against 2 threads, and repeated runs bit for bit; a known
 * configuration stays at stress 0 and a perturbed start returns to it; pairs of weight
 * 0 do not count (whatever their delta, inf included); the one-point stress of query;
 * the libLBFGS driver on another objective; the stopping rules and the report; every
 * bad input and option, named; cancellation; allocation failures.
 */
#include "check.h"
#include "util.h"

#include "cmds/cmds.h"
#include "lsmds/lsmds.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* A test problem: n points on a curved surface in R^3 (a saddle z = (x^2 - y^2) / 3),
 * delta their distances stretched by up to +-10 % (not exactly embeddable), weights in
 * [0.2, 1] with about one pair in 7 at w = 0 and delta = inf. */
typedef struct problem {
    size_t n;
    double *points; /* n by 3 */
    double *delta, *weight;
} problem;

static problem make_problem(size_t n, uint64_t seed, int with_inf)
{
    problem p = {.n = n};
    p.points = malloc(n * 3 * sizeof *p.points);
    p.delta = malloc(n * n * sizeof *p.delta);
    p.weight = malloc(n * n * sizeof *p.weight);
    for (size_t i = 0; i < n; i++) {
        double u = 2.385 * cmds_random(&seed), v = 2.385 * cmds_random(&seed);
        p.points[i * 3] = u;
        p.points[i * 3 + 1] = v;
        p.points[i * 3 + 2] = (u * u - v * v) / 3;
    }
    for (size_t i = 0; i < n; i++) {
        p.delta[i * n + i] = 0;
        p.weight[i * n + i] = 0;
        for (size_t j = i + 1; j < n; j++) {
            double s = 0;
            for (int c = 0; c < 3; c++)
                s += (p.points[i * 3 + c] - p.points[j * 3 + c]) *
                     (p.points[i * 3 + c] - p.points[j * 3 + c]);
            double d = sqrt(s) * (1 + 0.1 * cmds_random(&seed));
            double w = 0.6 + 0.4 * cmds_random(&seed);
            if (cmds_random(&seed) < -0.72) {
                w = 0;
                if (with_inf)
                    d = INFINITY;
            }
            p.delta[i * n + j] = p.delta[j * n + i] = d;
            p.weight[i * n + j] = p.weight[j * n + i] = w;
        }
    }
    return p;
}

static void problem_free(problem *p)
{
    free(p->points);
    free(p->delta);
    free(p->weight);
}

/* A start: the points' first k coordinates (zero-padded) plus noise of `amp`. */
static double *start_from(const problem *p, int k, double amp, uint64_t seed)
{
    double *x = malloc(p->n * (size_t)k * sizeof *x);
    for (size_t i = 0; i < p->n; i++)
        for (int c = 0; c < k; c++)
            x[i * (size_t)k + (size_t)c] =
                (c < 3 ? p->points[i * 3 + c] : 0.5) + amp * cmds_random(&seed);
    return x;
}

static double max_abs(const double *v, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

static double max_diff(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

/* Relative error |g - g_fd| / |g| of the kernel's gradient against central differences
 * with step h. */
static double fd_error(stress_workspace *ws, const double *x0, size_t nk, double h)
{
    double *x = malloc(nk * sizeof *x), *g = malloc(nk * sizeof *g), num = 0, den = 0;
    memcpy(x, x0, nk * sizeof *x);
    stress_eval(ws, x, g);
    for (size_t v = 0; v < nk; v++) {
        double keep = x[v];
        x[v] = keep + h;
        double up = stress_eval(ws, x, NULL);
        x[v] = keep - h;
        double down = stress_eval(ws, x, NULL);
        x[v] = keep;
        double fd = (up - down) / (2 * h);
        num += (fd - g[v]) * (fd - g[v]);
        den += g[v] * g[v];
    }
    free(g);
    free(x);
    return sqrt(num / den);
}

static void test_gradients(void)
{
    printf("-- gradient against central differences (step 1e-5, coordinates ~2)\n");
    problem p = make_problem(25, 11, 1);
    const char *kernel_name[3] = {"", "FUSED", "BLAS"};
    for (int k = 1; k <= 5; k++) {
        double *x = start_from(&p, k, 0.3, 20 + (uint64_t)k);
        for (int weighted = 0; weighted < 2; weighted++)
            for (int variant = 0; variant < 3; variant++) {
                geob_stress_kernel kernel = variant == 2 ? GEOB_KERNEL_BLAS : GEOB_KERNEL_FUSED;
                /* unweighted: the finite deltas of the weighted problem's w = 0 pairs */
                problem q = p;
                if (!weighted) {
                    q.delta = malloc(p.n * p.n * sizeof *q.delta);
                    for (size_t i = 0; i < p.n * p.n; i++)
                        q.delta[i] = isinf(p.delta[i]) ? 1.5 : p.delta[i];
                }
                stress_problem sp = {.delta = q.delta,
                                     .weight = weighted ? p.weight : NULL,
                                     .n = p.n,
                                     .ld = p.n,
                                     .k = k};
                stress_workspace *ws = NULL;
                geob_status st = stress_workspace_create(&sp, kernel, 1, variant == 1, &ws);
                double err = st ? INFINITY : fd_error(ws, x, p.n * (size_t)k, 1e-5);
                CHECK(err < 1e-6, "k = %d, %s, %s%s: |g - g_fd| / |g| = %.2e (< 1e-6)", k,
                      weighted ? "weighted (w = 0 pairs with delta inf)" : "unweighted",
                      kernel_name[kernel], variant == 1 ? " (any-k loop)" : "", err);
                stress_workspace_free(ws);
                if (!weighted)
                    free(q.delta);
            }
        free(x);
    }
    problem_free(&p);
}

static void test_kernels_agree(void)
{
    printf("-- FUSED and BLAS, 1 and 2 threads, repeated runs\n");
    const size_t n = 300;
    problem p = make_problem(n, 5, 1);
    for (int k = 2; k <= 4; k++) {
        const size_t nk = n * (size_t)k;
        double *x = start_from(&p, k, 0.2, 3);
        x[7 * (size_t)k] = x[3 * (size_t)k]; /* two samples at one place: d = 0 */
        for (int c = 1; c < k; c++)
            x[7 * (size_t)k + (size_t)c] = x[3 * (size_t)k + (size_t)c];
        double *gf = malloc(nk * sizeof *gf), *gb = malloc(nk * sizeof *gb);
        double *g1 = malloc(nk * sizeof *g1), *g2 = malloc(nk * sizeof *g2);
        double ef, eb, e1, e2, e3;
        CHECK_STATUS(geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_FUSED, 2, &ef, gf),
                     GEOB_OK, NULL);
        CHECK_STATUS(geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_BLAS, 2, &eb, gb),
                     GEOB_OK, NULL);
        double scale = max_abs(gf, nk);
        CHECK(fabs(ef - eb) <= 1e-12 * ef && max_diff(gf, gb, nk) <= 1e-12 * scale,
              "k = %d: FUSED vs BLAS: E %.12g vs %.12g, largest gradient difference %.2e "
              "(<= 1e-12 x %.4g)",
              k, ef, eb, max_diff(gf, gb, nk), scale);
        geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_FUSED, 1, &e1, g1);
        CHECK(fabs(ef - e1) <= 1e-12 * ef && max_diff(gf, g1, nk) <= 1e-12 * scale,
              "k = %d: FUSED 1 vs 2 threads: E differs by %.2e, gradient by %.2e", k, fabs(ef - e1),
              max_diff(gf, g1, nk));
        geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_FUSED, 2, &e2, g2);
        geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_FUSED, 2, &e3, g1);
        CHECK(e2 == ef && e3 == ef && memcmp(g2, gf, nk * sizeof *gf) == 0 &&
                  memcmp(g1, gf, nk * sizeof *gf) == 0,
              "k = %d: three runs on 2 threads give the same E and gradient bit for bit", k);
        double *none = NULL;
        CHECK_STATUS(geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_AUTO, 0, &e2, none),
                     GEOB_OK, NULL);
        CHECK(fabs(e2 - ef) <= 1e-12 * ef,
              "k = %d: AUTO kernel, all threads, no gradient: E "
              "%.12g",
              k, e2);
        free(g2);
        free(g1);
        free(gb);
        free(gf);
        free(x);
    }
    problem_free(&p);
}

static double distance(const double *a, const double *b, int k)
{
    double s = 0;
    for (int c = 0; c < k; c++)
        s += (a[c] - b[c]) * (a[c] - b[c]);
    return sqrt(s);
}

static void test_known_configuration(void)
{
    printf("-- a known configuration: stress 0 kept, and found again from a perturbed start\n");
    const size_t n = 60;
    const int k = 3;
    problem p = make_problem(n, 8, 0);
    /* exact distances of the points */
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            p.delta[i * n + j] = distance(p.points + i * 3, p.points + j * 3, 3);
    double *x = start_from(&p, k, 0, 1);
    geob_stress_report r;
    geob_stress_report_init(&r);
    CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, NULL, x, &r), GEOB_OK, NULL);
    CHECK(r.iterations == 0 && r.reason == GEOB_STOP_GRADIENT && r.stress < 1e-24,
          "start at the points: %d iterations, reason %d (GRADIENT), stress %.3g", r.iterations,
          (int)r.reason, r.stress);

    for (int solver = 0; solver < 2; solver++) {
        double *y = start_from(&p, k, 0.15, 2);
        geob_stress_options o;
        geob_stress_options_init(&o);
        o.solver = (geob_solver)solver;
        o.rel_tol = 0;
        o.grad_tol = 1e-10;
        o.max_iter = 20000;
        geob_stress_report_init(&r);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, y, &r), GEOB_OK, NULL);
        double worst = 0;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i + 1; j < n; j++)
                worst = fmax(worst, fabs(distance(y + i * 3, y + j * 3, 3) - p.delta[i * n + j]));
        CHECK(r.normalized_stress < 1e-16 && worst < 1e-7 && r.initial_stress > 1,
              "%s from a start 0.15 off: stress %.3g -> %.3g (normalised %.2g) in %d "
              "iterations, %d evaluations, reason %d; distances within %.2e",
              solver ? "SMACOF" : "L-BFGS", r.initial_stress, r.stress, r.normalized_stress,
              r.iterations, r.evaluations, (int)r.reason, worst);
        free(y);
    }
    free(x);
    problem_free(&p);
}

static void test_zero_weights(void)
{
    printf("-- pairs of weight 0 do not count\n");
    const size_t n = 80;
    const int k = 3;
    problem p = make_problem(n, 21, 1);
    double *x1 = start_from(&p, k, 0.3, 4), *x2 = malloc(n * 3 * sizeof *x2);
    memcpy(x2, x1, n * 3 * sizeof *x2);
    geob_stress_report r1, r2;
    geob_stress_report_init(&r1);
    geob_stress_report_init(&r2);
    size_t n_inf = 0;
    for (size_t i = 0; i < n * n; i++)
        n_inf += isinf(p.delta[i]);
    CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, NULL, x1, &r1), GEOB_OK, NULL);
    /* every w = 0 pair gets another delta: finite, arbitrary */
    uint64_t seed = 9;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++)
            if (p.weight[i * n + j] == 0)
                p.delta[i * n + j] = p.delta[j * n + i] = 50 + 40 * cmds_random(&seed);
    CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, NULL, x2, &r2), GEOB_OK, NULL);
    CHECK(n_inf > 0 && memcmp(x1, x2, n * 3 * sizeof *x1) == 0 && r1.stress == r2.stress,
          "%zu entries inf (w = 0) accepted; the same pairs with other finite deltas: same x "
          "bit for bit, stress %.10g",
          n_inf, r1.stress);
    free(x2);
    free(x1);
    problem_free(&p);
}

/* What query minimises: one point against anchors. */
typedef struct point_anchors {
    const double *y, *delta, *w;
    size_t m;
    int k;
} point_anchors;

static double point_stress(void *ctx, const double *x, double *grad)
{
    const point_anchors *a = ctx;
    return stress_point(a->y, (size_t)a->k, a->delta, a->w, a->m, a->k, x, grad);
}

static void test_point(void)
{
    printf("-- the one-point stress (out-of-sample insertion)\n");
    const size_t m = 40;
    const int k = 3;
    problem p = make_problem(m, 31, 0);
    double delta[40], w[40], x[3] = {0.31, -0.72, 0.2}, g[3], xp[3];
    uint64_t seed = 4;
    for (size_t r = 0; r < m; r++) {
        delta[r] = distance(x, p.points + r * 3, 3) * (1 + 0.05 * cmds_random(&seed));
        w[r] = r % 5 == 0 ? 0.0 : 0.5 + 0.5 * cmds_random(&seed);
    }
    delta[5] = INFINITY; /* w[5] = 0 */
    double e = stress_point(p.points, 3, delta, w, m, k, x, g), err = 0, gn = 0;
    for (int c = 0; c < k; c++) {
        memcpy(xp, x, sizeof xp);
        xp[c] += 1e-6;
        double up = stress_point(p.points, 3, delta, w, m, k, xp, NULL);
        xp[c] -= 2e-6;
        double down = stress_point(p.points, 3, delta, w, m, k, xp, NULL);
        err = fmax(err, fabs((up - down) / 2e-6 - g[c]));
        gn = fmax(gn, fabs(g[c]));
    }
    CHECK(isfinite(e) && err < 1e-6 * gn,
          "stress_point: E = %.6g, gradient vs central "
          "differences %.2e (< 1e-6 x %.3g); an inf delta with w = 0 ignored",
          e, err, gn);

    /* minimised by the libLBFGS driver, as query will: exact deltas, a start 0.4 off */
    for (size_t r = 0; r < m; r++)
        delta[r] = distance(x, p.points + r * 3, 3);
    delta[5] = INFINITY;
    point_anchors a = {.y = p.points, .delta = delta, .w = w, .m = m, .k = k};
    double found[3] = {x[0] + 0.4, x[1] - 0.3, x[2] + 0.25};
    stress_rules rules = {.rel_tol = 0,
                          .grad_stop = 1e-12,
                          .max_iter = 200,
                          .stage = GEOB_STAGE_QUERY,
                          .who = "query"};
    stress_outcome out;
    double scratch[6];
    CHECK_STATUS(lsmds_lbfgs(point_stress, &a, (size_t)k, &rules, scratch, found, &out), GEOB_OK,
                 NULL);
    CHECK(distance(found, x, 3) < 1e-9 && out.stress < 1e-20,
          "one point from 0.56 away: found "
          "within %.2e of the true position in %d iterations (stress %.2e, reason %d)",
          distance(found, x, 3), out.iterations, out.stress, (int)out.reason);
    problem_free(&p);
}

/* The driver on another objective: sum_i c_i (x_i - i / 3)^2 + (x_0 x_1 - 1/9)^2. */
static double bowl(void *ctx, const double *x, double *grad)
{
    const size_t n = *(const size_t *)ctx;
    double e = 0;
    for (size_t i = 0; i < n; i++) {
        double t = x[i] - (double)i / 3, c = 1 + (double)i;
        e += c * t * t;
        grad[i] = 2 * c * t;
    }
    double q = x[0] * x[1] - 1.0 / 9;
    e += q * q;
    grad[0] += 2 * q * x[1];
    grad[1] += 2 * q * x[0];
    return e;
}

static void test_driver(void)
{
    printf("-- the libLBFGS driver on another objective\n");
    size_t n = 7;
    double x[7] = {2.385, -1, 0.5, 3, 0, 1, -2}, scratch[14];
    stress_rules rules = {.rel_tol = 0,
                          .grad_stop = 1e-7,
                          .max_iter = 500,
                          .stage = GEOB_STAGE_QUERY,
                          .who = "query"};
    stress_outcome out;
    CHECK_STATUS(lsmds_lbfgs(bowl, &n, n, &rules, scratch, x, &out), GEOB_OK, NULL);
    double g[7], e = bowl(&n, x, g), gnorm = 0;
    for (size_t i = 0; i < n; i++)
        gnorm += g[i] * g[i];
    CHECK(out.reason == GEOB_STOP_GRADIENT && sqrt(gnorm) < 1e-7 && out.stress == e &&
              out.iterations > 3,
          "bowl: reason %d (GRADIENT), |g| = %.2e, E %.10g = reported "
          "%.10g, %d iterations, %d evaluations",
          (int)out.reason, sqrt(gnorm), e, out.stress, out.iterations, out.evaluations);
    /* a tolerance that floating point cannot meet: the line search gives up (STALLED) */
    double y[7] = {2.385, -1, 0.5, 3, 0, 1, -2};
    rules.grad_stop = 0;
    rules.max_iter = 0;
    CHECK_STATUS(lsmds_lbfgs(bowl, &n, n, &rules, NULL, y, &out), GEOB_OK, NULL);
    double ey = bowl(&n, y, g);
    CHECK((out.reason == GEOB_STOP_STALLED || out.reason == GEOB_STOP_GRADIENT) && out.stress == ey,
          "no tolerance: stops with reason %d (STALLED or an exact zero "
          "gradient), x is the last accepted iterate (E %.6g = reported %.6g)",
          (int)out.reason, ey, out.stress);
}

/* Records the progress; cancels at iteration `cancel_at` (0: never). */
typedef struct listener {
    int calls, cancel_at;
    double last_fraction, last_stress;
    int monotone, right_stage;
} listener;

static int listen(void *user, const geob_progress *pr)
{
    listener *l = user;
    l->calls++;
    l->monotone = l->monotone && pr->fraction >= l->last_fraction && pr->fraction <= 1;
    l->right_stage = l->right_stage && pr->stage == GEOB_STAGE_LSMDS;
    l->last_fraction = pr->fraction;
    l->last_stress = pr->stress;
    return l->cancel_at && l->calls >= l->cancel_at;
}

static void test_rules_and_report(void)
{
    printf("-- stopping rules, progress, cancel, the report\n");
    const size_t n = 100;
    const int k = 3;
    problem p = make_problem(n, 14, 1);
    double *x0 = start_from(&p, k, 0.4, 6), *x = malloc(n * 3 * sizeof *x);
    for (int solver = 0; solver < 2; solver++) {
        const char *name = solver ? "SMACOF" : "L-BFGS";
        geob_stress_options o;
        geob_stress_options_init(&o);
        o.solver = (geob_solver)solver;
        geob_stress_report r;

        listener l = {.monotone = 1, .right_stage = 1};
        o.progress = listen;
        o.progress_user = &l;
        memcpy(x, x0, n * 3 * sizeof *x);
        geob_stress_report_init(&r);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &r), GEOB_OK, NULL);
        double e;
        geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_AUTO, 0, &e, NULL);
        CHECK(l.calls == r.iterations && l.monotone && l.right_stage && l.last_fraction == 1 &&
                  l.last_stress == r.stress && fabs(e - r.stress) <= 1e-12 * e && r.seconds > 0,
              "%s defaults: %d iterations, %d progress calls (fractions rising to %.2f, stage "
              "LSMDS), reason %d, stress %.8g = E(x) %.8g, normalised %.4g, %.3f s",
              name, r.iterations, l.calls, l.last_fraction, (int)r.reason, r.stress, e,
              r.normalized_stress, r.seconds);
        CHECK(r.reason == GEOB_STOP_REL_DECREASE || r.reason == GEOB_STOP_GRADIENT,
              "%s defaults stop by the decrease or gradient rule (reason %d)", name, (int)r.reason);

        o.progress = NULL;
        o.max_iter = 5;
        memcpy(x, x0, n * 3 * sizeof *x);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &r), GEOB_OK, NULL);
        CHECK(r.iterations == 5 && r.reason == GEOB_STOP_MAX_ITER,
              "%s max_iter = 5: %d "
              "iterations, reason %d (MAX_ITER)",
              name, r.iterations, (int)r.reason);

        o.max_iter = 1000;
        o.rel_tol = 0.05;
        memcpy(x, x0, n * 3 * sizeof *x);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &r), GEOB_OK, NULL);
        CHECK(r.reason == GEOB_STOP_REL_DECREASE && r.iterations < 100,
              "%s rel_tol = 0.05: "
              "reason %d (REL_DECREASE) after %d iterations",
              name, (int)r.reason, r.iterations);

        o.rel_tol = 1e-6;
        o.grad_tol = 0.5;
        memcpy(x, x0, n * 3 * sizeof *x);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &r), GEOB_OK, NULL);
        CHECK(r.reason == GEOB_STOP_GRADIENT,
              "%s grad_tol = 0.5: reason %d (GRADIENT) after "
              "%d iterations",
              name, (int)r.reason, r.iterations);

        o.grad_tol = 1e-7;
        l = (listener){.cancel_at = 3, .monotone = 1, .right_stage = 1};
        o.progress = listen;
        memcpy(x, x0, n * 3 * sizeof *x);
        geob_stress_report_init(&r);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &r), GEOB_ECANCELED,
                     "canceled by the progress callback after 3 iterations");
        geob_stress(p.delta, p.weight, n, n, k, x, GEOB_KERNEL_AUTO, 0, &e, NULL);
        CHECK(r.iterations == 3 && fabs(e - l.last_stress) <= 1e-12 * e &&
                  r.stress == l.last_stress,
              "%s canceled at iteration 3: x holds that iterate "
              "(E(x) %.8g, last reported %.8g)",
              name, e, l.last_stress);
        o.progress = NULL;

        /* an older, shorter report: nothing written past its struct_size */
        geob_stress_report old;
        memset(&old, 0x5a, sizeof old);
        geob_stress_report_init_sized(&old, offsetof(geob_stress_report, stress));
        unsigned char tail[sizeof old];
        memcpy(tail, &old, sizeof old);
        memcpy(x, x0, n * 3 * sizeof *x);
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, k, &o, x, &old), GEOB_OK, NULL);
        size_t cut = offsetof(geob_stress_report, stress);
        CHECK(memcmp((unsigned char *)&old + cut, tail + cut, sizeof old - cut) == 0 &&
                  old.iterations > 0 && old.struct_size == cut,
              "%s: a report of struct_size %zu "
              "gets %d iterations, nothing past its end",
              name, cut, old.iterations);
    }
    free(x);
    free(x0);
    problem_free(&p);
}

static void test_errors(void)
{
    printf("-- bad inputs and options, named\n");
    const size_t n = 8;
    const int k = 2;
    problem p = make_problem(n, 2, 0);
    double *x = start_from(&p, k, 0.1, 3), e, g[16];
    double *d = malloc(n * n * sizeof *d), *w = malloc(n * n * sizeof *w);
    geob_stress_options o;
    geob_stress_report r;
    geob_stress_report_init(&r);

    CHECK_STATUS(geob_lsmds(NULL, NULL, n, n, k, NULL, x, NULL), GEOB_EINVAL, "delta is NULL");
    CHECK_STATUS(geob_lsmds(p.delta, NULL, n, n, k, NULL, NULL, NULL), GEOB_EINVAL, "x is NULL");
    CHECK_STATUS(geob_lsmds(p.delta, NULL, 1, 1, k, NULL, x, NULL), GEOB_EINVAL, "n = 1");
    CHECK_STATUS(geob_lsmds(p.delta, NULL, n, 3, k, NULL, x, NULL), GEOB_EINVAL, "ld = 3");
    CHECK_STATUS(geob_lsmds(p.delta, NULL, n, n, 0, NULL, x, NULL), GEOB_EINVAL, "k = 0");
    CHECK_STATUS(geob_lsmds(p.delta, NULL, n, n, 17, NULL, x, NULL), GEOB_EINVAL, "k = 17");
    size_t huge = (size_t)1 << 40;
    CHECK_STATUS(geob_lsmds(p.delta, NULL, huge, huge, 16, NULL, x, NULL), GEOB_ELIMIT,
                 "too large");
    CHECK_STATUS(geob_stress(p.delta, NULL, n, n, k, NULL, GEOB_KERNEL_AUTO, 0, &e, g), GEOB_EINVAL,
                 "x is NULL");
    CHECK_STATUS(geob_stress(p.delta, NULL, n, n, k, x, GEOB_KERNEL_AUTO, 0, NULL, g), GEOB_EINVAL,
                 "stress is NULL");
    CHECK_STATUS(geob_stress(p.delta, NULL, n, n, k, x, (geob_stress_kernel)9, 0, &e, g),
                 GEOB_EINVAL, "kernel = 9");
    CHECK_STATUS(geob_stress(p.delta, NULL, n, n, k, x, GEOB_KERNEL_AUTO, -2, &e, g), GEOB_EINVAL,
                 "n_threads = -2");

    memcpy(d, p.delta, n * n * sizeof *d);
    memcpy(w, p.weight, n * n * sizeof *w);
    d[2 * n + 6] = NAN;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL, "delta(2, 6) is NaN");
    d[2 * n + 6] = p.delta[2 * n + 6];
    w[1 * n + 5] = 1.5;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "weight(1, 5) = 1.5, must be in [0, 1]");
    w[1 * n + 5] = NAN;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL, "weight(1, 5) = nan");
    w[1 * n + 5] = p.weight[1 * n + 5];
    d[3 * n + 4] = d[4 * n + 3] = INFINITY;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "delta(3, 4) is infinite but weight(3, 4)");
    CHECK_STATUS(geob_stress(d, w, n, n, k, x, GEOB_KERNEL_FUSED, 1, &e, g), GEOB_EINVAL,
                 "delta(3, 4) is infinite");
    w[3 * n + 4] = w[4 * n + 3] = 0;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_OK, NULL);
    CHECK_STATUS(geob_lsmds(d, NULL, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "delta(3, 4) is infinite but weight(3, 4) = 1");
    memcpy(d, p.delta, n * n * sizeof *d);
    memcpy(w, p.weight, n * n * sizeof *w);
    d[0 * n + 7] = d[7 * n + 0] = -2.385;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "delta(0, 7) = -2.385 is negative");
    d[0 * n + 7] = p.delta[7];
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "delta is not symmetric: delta(0, 7)");
    d[7 * n + 0] = p.delta[7];
    w[6 * n + 2] *= 0.5;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL,
                 "weight is not symmetric: weight(2, 6)");
    w[6 * n + 2] = p.weight[6 * n + 2];
    double keep = x[5];
    x[5] = INFINITY;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, NULL), GEOB_EINVAL, "x(2, 1) = inf");
    x[5] = keep;

    geob_stress_options_init(&o);
    o.solver = (geob_solver)4;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL, "stress options: solver = 4");
    geob_stress_options_init(&o);
    o.kernel = (geob_stress_kernel)-1;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL, "stress options: kernel = -1");
    geob_stress_options_init(&o);
    o.rel_tol = -1;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL,
                 "stress options: rel_tol = -1, must be >= 0");
    o.rel_tol = NAN;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL, "rel_tol = nan");
    geob_stress_options_init(&o);
    o.grad_tol = -0.25;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL,
                 "stress options: grad_tol = -0.25");
    o.grad_tol = INFINITY;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL, "grad_tol = inf");
    geob_stress_options_init(&o);
    o.max_iter = -3;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL,
                 "stress options: max_iter = -3");
    geob_stress_options_init(&o);
    o.n_threads = -1;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL,
                 "stress options: n_threads = -1");
    memset(&o, 0, sizeof o);
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL,
                 "stress options: struct_size = 0");
    geob_stress_options_init(&o);
    o.struct_size = sizeof o + 8;
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_EINVAL, "larger than this library");
    geob_stress_report bad;
    memset(&bad, 0, sizeof bad);
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, NULL, x, &bad), GEOB_EINVAL,
                 "stress report: struct_size = 0");
    /* an older options struct, without max_iter and after: defaults there */
    geob_stress_options_init_sized(&o, offsetof(geob_stress_options, max_iter));
    CHECK_STATUS(geob_lsmds(d, w, n, n, k, &o, x, &r), GEOB_OK, NULL);

    free(w);
    free(d);
    free(x);
    problem_free(&p);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    const size_t n = 40;
    const int k = 3;
    problem p = make_problem(n, 17, 1);
    double *x0 = start_from(&p, k, 0.3, 5), *x = malloc(n * 3 * sizeof *x), e;
    for (int variant = 0; variant < 4; variant++) {
        geob_stress_options o;
        geob_stress_options_init(&o);
        o.solver = variant & 1 ? GEOB_SOLVER_SMACOF : GEOB_SOLVER_LBFGS;
        o.kernel = variant & 2 ? GEOB_KERNEL_BLAS : GEOB_KERNEL_FUSED;
        o.n_threads = 1;
        char what[64];
        snprintf(what, sizeof what, "geob_lsmds, %s, %s kernel, x untouched",
                 o.solver ? "SMACOF" : "L-BFGS", o.kernel == GEOB_KERNEL_BLAS ? "BLAS" : "FUSED");
        CHECK_ALLOC_FAILURES(what, 100, 3, memcpy(x, x0, n * 3 * sizeof *x),
                             geob_lsmds(p.delta, p.weight, n, n, k, &o, x, NULL),
                             memcmp(x, x0, n * 3 * sizeof *x) == 0, (void)0);
    }
    CHECK_ALLOC_FAILURES("geob_stress", 100, 3, (void)0,
                         geob_stress(p.delta, p.weight, n, n, k, x0, GEOB_KERNEL_BLAS, 2, &e, x), 1,
                         (void)0);
    free(x);
    free(x0);
    problem_free(&p);
}

static void test_blas_threads(void)
{
    printf("-- n_threads bounds OpenBLAS, on both solvers\n");
    if (!test_openblas_threads()) {
        printf("  (not OpenBLAS: skipped)\n");
        return;
    }
    int before = test_openblas_set_threads(3);
    const size_t n = 60;
    problem p = make_problem(n, 8, 0);
    for (int solver = 0; solver < 2; solver++) {
        double *x = start_from(&p, 3, 0.15, 2);
        geob_stress_options o;
        geob_stress_options_init(&o);
        o.solver = (geob_solver)solver;
        o.n_threads = 1;
        o.max_iter = 20;
        int most = 0;
        o.progress = test_openblas_seen;
        o.progress_user = &most;
        CHECK_STATUS(geob_lsmds(p.delta, p.weight, n, n, 3, &o, x, NULL), GEOB_OK, NULL);
        CHECK(most == 1 && test_openblas_threads() == 3,
              "%s, n_threads = 1: OpenBLAS ran %d thread(s), the program's 3 back after it (%d)",
              solver ? "SMACOF" : "L-BFGS", most, test_openblas_threads());
        free(x);
    }
    problem_free(&p);
    test_openblas_set_threads(before);
}

int main(void)
{
    test_blas_threads();
    test_gradients();
    test_kernels_agree();
    test_known_configuration();
    test_zero_weights();
    test_point();
    test_driver();
    test_rules_and_report();
    test_errors();
    test_alloc_failures();
    return check_report("test_lsmds");
}
