/*
 * Classical MDS: seeded point sets in R^2, R^3 and R^4 with exact distances are
 * recovered up to a rigid motion (all pairwise distances of the result against the
 * input), by DSYEVR and by subspace iteration, which agree with each other; surplus
 * dimensions get eigenvalue 0; non-Euclidean (great-circle) dissimilarities, where
 * B has negative eigenvalues; infinite entries, component by component; every bad input and
 * allocation failure.
 */
#include "check.h"

#include "cmds/cmds.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* n points in [-half, half]^dim, seeded. */
static double *random_points(size_t n, int dim, double half, uint64_t seed)
{
    double *p = malloc(n * (size_t)dim * sizeof *p);
    for (size_t i = 0; i < n * (size_t)dim; i++)
        p[i] = half * cmds_random(&seed);
    return p;
}

static double distance(const double *a, const double *b, int dim)
{
    double s = 0;
    for (int c = 0; c < dim; c++)
        s += (a[c] - b[c]) * (a[c] - b[c]);
    return sqrt(s);
}

/* n by n Euclidean distances of n points in R^dim. */
static double *distances(const double *p, size_t n, int dim)
{
    double *d = malloc(n * n * sizeof *d);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            d[i * n + j] = i == j ? 0.0 : distance(p + i * (size_t)dim, p + j * (size_t)dim, dim);
    return d;
}

/* Largest |d_X(i, j) - delta(i, j)| over pairs with a finite delta, relative to the
 * largest finite delta; only pairs with both ends in [lo, hi) when hi > lo. */
static double distance_error(const double *x, int k, const double *delta, size_t n, size_t lo,
                             size_t hi)
{
    double worst = 0, big = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            if (hi > lo && (i < lo || i >= hi || j < lo || j >= hi))
                continue;
            double want = delta[i * n + j];
            if (!isfinite(want))
                continue;
            big = fmax(big, want);
            worst = fmax(worst, fabs(distance(x + i * (size_t)k, x + j * (size_t)k, k) - want));
        }
    return worst / big;
}

/* Largest |d_X(i, j) - d_Y(i, j)| over all pairs, relative to the largest d_Y. */
static double distance_mismatch(const double *x, const double *y, int k, size_t n)
{
    double worst = 0, big = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            double dx = distance(x + i * (size_t)k, x + j * (size_t)k, k);
            double dy = distance(y + i * (size_t)k, y + j * (size_t)k, k);
            big = fmax(big, dy);
            worst = fmax(worst, fabs(dx - dy));
        }
    return worst / big;
}

static double eigen_mismatch(const double *a, const double *b, int k)
{
    double worst = 0;
    for (int c = 0; c < k; c++)
        worst = fmax(worst, fabs(a[c] - b[c]) / fabs(a[0]));
    return worst;
}

static void test_known_configurations(void)
{
    printf("-- points in R^2, R^3, R^4 recovered up to a rigid motion\n");
    for (int dim = 2; dim <= 4; dim++) {
        size_t n = 40 + 20 * (size_t)dim;
        double *p = random_points(n, dim, 2.385, 100 + (uint64_t)dim);
        double *delta = distances(p, n, dim);
        int k = dim;
        double *xe = malloc(n * 16 * sizeof *xe), *xs = malloc(n * 16 * sizeof *xs);
        double ee[16], es[16];
        cmds_info info = {0};
        CHECK_STATUS(cmds_run(delta, n, n, k, GEOB_CMDS_DSYEVR, xe, ee, NULL), GEOB_OK, NULL);
        CHECK_STATUS(cmds_run(delta, n, n, k, GEOB_CMDS_SUBSPACE, xs, es, &info), GEOB_OK, NULL);
        double err_e = distance_error(xe, k, delta, n, 0, 0);
        double err_s = distance_error(xs, k, delta, n, 0, 0);
        CHECK(err_e < 1e-10,
              "R^%d, n = %zu, DSYEVR: max |d_X - delta| / max delta = %.2e "
              "(< 1e-10)",
              dim, n, err_e);
        CHECK(err_s < 1e-10 && info.method == GEOB_CMDS_SUBSPACE && !info.fell_back,
              "R^%d, SUBSPACE (%d iterations, block %d): max |d_X - delta| / max delta = %.2e "
              "(< 1e-10)",
              dim, info.iterations, info.block, err_s);
        double de = eigen_mismatch(ee, es, k), dx = distance_mismatch(xs, xe, k, n);
        CHECK(de < 1e-10,
              "R^%d: eigenvalues DSYEVR vs SUBSPACE differ by %.2e of the largest "
              "(%.6g) (< 1e-10)",
              dim, de, ee[0]);
        CHECK(dx < 1e-10, "R^%d: distances of the two results differ by %.2e (< 1e-10)", dim, dx);
        bool descending = true;
        for (int c = 1; c < k; c++)
            descending = descending && ee[c] <= ee[c - 1];
        CHECK(descending && ee[k - 1] > 0,
              "R^%d: eigenvalues descending and positive: %.6g .. "
              "%.6g",
              dim, ee[0], ee[k - 1]);

        /* one dimension more than the points have: its eigenvalue is 0 (clamped) */
        k = dim + 1;
        CHECK_STATUS(geob_cmds(delta, n, n, k, GEOB_CMDS_AUTO, xe, ee), GEOB_OK, NULL);
        double err = distance_error(xe, k, delta, n, 0, 0);
        CHECK(fabs(ee[dim]) < 1e-10 * ee[0] && err < 1e-10,
              "R^%d with k = %d: surplus "
              "eigenvalue %.2e (|.| < 1e-10 x %.4g), distances still exact (%.2e)",
              dim, k, ee[dim], ee[0], err);
        free(xe);
        free(xs);
        free(delta);
        free(p);
    }
}

/* Great-circle distances between points on a sphere of radius r: not Euclidean, so
 * B has negative eigenvalues (clamped in X, reported in the eigenvalues). */
static double *sphere_geodesics(size_t n, double r, uint64_t seed)
{
    double *p = malloc(n * 3 * sizeof *p);
    for (size_t i = 0; i < n; i++) {
        double v[3], s = 0;
        do {
            s = 0;
            for (int c = 0; c < 3; c++) {
                v[c] = cmds_random(&seed);
                s += v[c] * v[c];
            }
        } while (s > 1 || s < 1e-6);
        for (int c = 0; c < 3; c++)
            p[i * 3 + c] = v[c] / sqrt(s);
    }
    double *d = malloc(n * n * sizeof *d);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) {
            double dot = 0;
            for (int c = 0; c < 3; c++)
                dot += p[i * 3 + c] * p[j * 3 + c];
            d[i * n + j] = i == j ? 0.0 : r * acos(fmax(-1.0, fmin(1.0, dot)));
        }
    for (size_t i = 0; i < n; i++) /* exactly symmetric */
        for (size_t j = 0; j < i; j++)
            d[i * n + j] = d[j * n + i];
    free(p);
    return d;
}

static void test_non_euclidean(void)
{
    printf("-- great-circle distances (non-Euclidean): the two methods agree\n");
    const size_t n = 300;
    double *delta = sphere_geodesics(n, 1.7, 5);
    for (int k = 3; k <= 5; k += 2) {
        double *xe = malloc(n * (size_t)k * sizeof *xe), *xs = malloc(n * (size_t)k * sizeof *xs);
        double ee[16], es[16];
        cmds_info info = {0};
        CHECK_STATUS(cmds_run(delta, n, n, k, GEOB_CMDS_DSYEVR, xe, ee, NULL), GEOB_OK, NULL);
        CHECK_STATUS(cmds_run(delta, n, n, k, GEOB_CMDS_SUBSPACE, xs, es, &info), GEOB_OK, NULL);
        double de = eigen_mismatch(ee, es, k), dx = distance_mismatch(xs, xe, k, n);
        if (k == 3) {
            CHECK(de < 1e-10 && info.method == GEOB_CMDS_SUBSPACE,
                  "sphere, n = %zu, k = 3: "
                  "eigenvalues differ by %.2e of the largest (< 1e-10; %d subspace "
                  "iterations)",
                  n, de, info.iterations);
            /* Ritz vectors converge at half the rate of the values (see cmds.c) */
            CHECK(dx < 1e-5,
                  "sphere, k = 3: distances of the two results differ by %.2e of "
                  "the largest (< 1e-5)",
                  dx);
        } else {
            /* eigenvalues 4..16 of the sphere cluster (spherical harmonics): too slow */
            CHECK(info.fell_back && info.method == GEOB_CMDS_DSYEVR &&
                      info.iterations <= info.iteration_cap && de == 0 && dx == 0,
                  "sphere, k = 5: the subspace iteration gave up after %d iterations (it "
                  "would not converge within its cap of %d), DSYEVR finished: eigenvalues and "
                  "X equal DSYEVR's (%.2g, %.2g)",
                  info.iterations, info.iteration_cap, de, dx);
        }
        free(xe);
        free(xs);
    }
    /* the spectrum's negative part: the smallest of many eigenvalues is negative */
    int k = 16;
    double *x = malloc(n * (size_t)k * sizeof *x), ev[16];
    CHECK_STATUS(geob_cmds(delta, n, n, k, GEOB_CMDS_DSYEVR, x, ev), GEOB_OK, NULL);
    bool finite = true;
    for (size_t i = 0; i < n * (size_t)k; i++)
        finite = finite && isfinite(x[i]);
    printf("     eigenvalues 1..16 of B: %.4g %.4g %.4g ... %.4g\n", ev[0], ev[1], ev[2], ev[15]);
    CHECK(finite, "k = 16 on non-Euclidean input: X finite (negative eigenvalues clamped)");
    free(x);
    free(delta);
}

static void test_infinite(void)
{
    printf("-- infinite entries: each component embedded on its own, then laid apart\n");
    const size_t na = 30, nb = 25, n = na + nb;
    const int k = 3;
    double *p = random_points(n, 3, 1.25, 77);
    for (size_t i = na; i < n; i++)
        p[i * 3] += 40.0; /* far apart; the distances between clusters are dropped anyway */
    double *delta = distances(p, n, 3);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            if ((i < na) != (j < na))
                delta[i * n + j] = INFINITY;
    double *x = malloc(n * 8 * sizeof *x), ex[8];
    for (int m = 1; m <= 2; m++) {
        geob_cmds_method method = m == 1 ? GEOB_CMDS_DSYEVR : GEOB_CMDS_SUBSPACE;
        CHECK_STATUS(geob_cmds(delta, n, n, k, method, x, ex), GEOB_OK, NULL);
        double ea = distance_error(x, k, delta, n, 0, na),
               eb = distance_error(x, k, delta, n, na, n);
        CHECK(ea < 1e-10 && eb < 1e-10,
              "%s: two clusters with inf between them: each cluster's "
              "distances recovered (%.2g, %.2g; < 1e-10)",
              m == 1 ? "DSYEVR" : "SUBSPACE", ea, eb);
        double closest = INFINITY, widest = 0;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i + 1; j < n; j++) {
                double d = distance(x + i * (size_t)k, x + j * (size_t)k, k);
                if ((i < na) != (j < na))
                    closest = fmin(closest, d);
                else
                    widest = fmax(widest, d);
            }
        CHECK(closest > 0.5 * widest && ex[0] > 0,
              "the clusters are placed apart: closest pair across %.4g, widest within %.4g",
              closest, widest);
    }

    /* no finite positive entry at all: every sample is its own component */
    double lone[9] = {0, INFINITY, INFINITY, INFINITY, 0, INFINITY, INFINITY, INFINITY, 0};
    double xl[3];
    CHECK_STATUS(geob_cmds(lone, 3, 3, 1, GEOB_CMDS_AUTO, xl, NULL), GEOB_OK, NULL);
    CHECK(isfinite(xl[0]) && isfinite(xl[1]) && isfinite(xl[2]) && xl[0] != xl[1] && xl[1] != xl[2],
          "all entries infinite: finite X, samples apart (%.4g %.4g %.4g)", xl[0], xl[1], xl[2]);
    free(x);
    free(delta);
    free(p);
}

static void test_auto(void)
{
    printf("-- AUTO picks by size\n");
    const size_t small = CMDS_AUTO_CROSSOVER - 1, large = CMDS_AUTO_CROSSOVER;
    for (int s = 0; s < 2; s++) {
        size_t n = s ? large : small;
        double *p = random_points(n, 3, 3.1, 9);
        double *delta = distances(p, n, 3), *x = malloc(n * 3 * sizeof *x);
        cmds_info info = {0};
        CHECK_STATUS(cmds_run(delta, n, n, 3, GEOB_CMDS_AUTO, x, NULL, &info), GEOB_OK, NULL);
        geob_cmds_method want = s ? GEOB_CMDS_SUBSPACE : GEOB_CMDS_DSYEVR;
        CHECK(info.method == want, "n = %zu: AUTO used %s (crossover %d)", n,
              info.method == GEOB_CMDS_SUBSPACE ? "SUBSPACE" : "DSYEVR", CMDS_AUTO_CROSSOVER);
        free(x);
        free(delta);
        free(p);
    }
    /* a block of k + 8 as large as n: SUBSPACE runs DSYEVR */
    double *p = random_points(10, 2, 1.5, 3), *delta = distances(p, 10, 2), x[20];
    cmds_info info = {0};
    CHECK_STATUS(cmds_run(delta, 10, 10, 2, GEOB_CMDS_SUBSPACE, x, NULL, &info), GEOB_OK, NULL);
    CHECK(info.method == GEOB_CMDS_DSYEVR && distance_error(x, 2, delta, 10, 0, 0) < 1e-10,
          "n = 10, k = 2: SUBSPACE with block >= n runs DSYEVR, distances exact");
    free(delta);
    free(p);
}

static void test_errors(void)
{
    printf("-- bad inputs\n");
    const size_t n = 6;
    double *p = random_points(n, 2, 1.0, 4), *good = distances(p, n, 2);
    double *d = malloc(n * n * sizeof *d), x[6 * 16];
    CHECK_STATUS(geob_cmds(NULL, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "delta is NULL");
    CHECK_STATUS(geob_cmds(good, n, n, 2, GEOB_CMDS_AUTO, NULL, NULL), GEOB_EINVAL, "x is NULL");
    CHECK_STATUS(geob_cmds(good, 1, 1, 1, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "n = 1");
    CHECK_STATUS(geob_cmds(good, n, n - 1, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "ld = 5");
    CHECK_STATUS(geob_cmds(good, n, n, 0, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "k = 0");
    CHECK_STATUS(geob_cmds(good, n, n, 17, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "k = 17");
    CHECK_STATUS(geob_cmds(good, n, n, 6, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "less than n");
    CHECK_STATUS(geob_cmds(good, n, n, 2, (geob_cmds_method)7, x, NULL), GEOB_EINVAL, "method = 7");
    /* sizes are refused before any entry is read */
    size_t huge = (size_t)1 << 31;
    CHECK_STATUS(geob_cmds(good, huge, huge, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_ELIMIT,
                 "too large for LAPACK");

    memcpy(d, good, n * n * sizeof *d);
    d[3 * n + 5] = NAN;
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "delta(3, 5) is NaN");
    memcpy(d, good, n * n * sizeof *d);
    d[4 * n + 1] = -2.385;
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL,
                 "delta(4, 1) = -2.385 is negative");
    memcpy(d, good, n * n * sizeof *d);
    d[2 * n + 2] = 0.5;
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL, "delta(2, 2) = 0.5");
    memcpy(d, good, n * n * sizeof *d);
    d[1 * n + 4] *= 1 + 1e-9;
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL,
                 "not symmetric: delta(1, 4)");
    memcpy(d, good, n * n * sizeof *d);
    d[1 * n + 4] *= 1 + 1e-14; /* rounding: accepted */
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_OK, NULL);
    memcpy(d, good, n * n * sizeof *d);
    d[0 * n + 3] = INFINITY; /* on one side only */
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL,
                 "delta(0, 3) = inf but delta(3, 0)");
    for (size_t i = 0; i < n * n; i++)
        d[i] = good[i] * 1e160;
    CHECK_STATUS(geob_cmds(d, n, n, 2, GEOB_CMDS_AUTO, x, NULL), GEOB_EINVAL,
                 "too large to square");
    free(d);
    free(good);
    free(p);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    const size_t n = 60;
    double *p = random_points(n, 3, 2.0, 12), *delta = distances(p, n, 3), *x = malloc(n * 3 * 8);
    const geob_cmds_method methods[2] = {GEOB_CMDS_DSYEVR, GEOB_CMDS_SUBSPACE};
    for (int m = 0; m < 2; m++)
        CHECK_ALLOC_FAILURES(m ? "SUBSPACE, with a message" : "DSYEVR, with a message", 100, 3,
                             (void)0, geob_cmds(delta, n, n, 3, methods[m], x, NULL),
                             strstr(geob_errmsg(), "no memory") != NULL, (void)0);
    free(x);
    free(delta);
    free(p);
}

int main(void)
{
    test_known_configurations();
    test_non_euclidean();
    test_infinite();
    test_auto();
    test_errors();
    test_alloc_failures();
    return check_report("test_cmds");
}
