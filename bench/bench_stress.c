/*
 * The stress kernel and classical MDS, timed.
 *
 *   bench_stress [--sizes 500,1000,2000,4000] [--cmds-sizes 100,...,4000] [--k 3]
 *                [--seconds S] [--shared DIR] [--no-kernel] [--no-cmds]
 *
 * Part 1, the stress + gradient kernel alone (stress_eval on a workspace made once,
 * as geob_lsmds uses it), weighted, k = 3: FUSED against BLAS on 1 and 2 threads
 * (BLAS: the pass that forms C on those threads, OpenBLAS set to as many), plus the
 * FUSED any-k loop and the unweighted case. For each: ms per evaluation (best of
 * repeats over about S seconds, default 0.5), ns per pair, the achieved bandwidth
 * (delta and w read once: 2 x 8 bytes x n (n - 1) / 2 per evaluation) and the ratio to
 * FUSED on the same threads, measured in the same run.
 *
 * Part 2, classical MDS: DSYEVR against SUBSPACE at each size, k = 3 and 5, on the
 * geodesics of farthest-point samples of DIR/data/meshes/spot.ply (default DIR
 * ../shared; the n-sample set is the first n of the largest) and on a worst case
 * (distances on a bent sheet, each stretched at random by up to 5 %): seconds (best
 * of 3 below n = 2000, else 1), subspace iterations, the largest eigenvalue
 * difference, and the smallest size from which SUBSPACE stays faster, against the
 * crossover AUTO uses (CMDS_AUTO_CROSSOVER).
 * Timings on a shared machine are noisy: read ratios within one run.
 */
#include "cmds/cmds.h"
#include "stress/stress.h"

#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_SIZES = 32 };

/* "500,1000,2000" into sizes; returns how many. */
static int parse_sizes(const char *text, size_t *sizes)
{
    int count = 0;
    for (const char *s = text; *s && count < MAX_SIZES;) {
        char *end;
        unsigned long v = strtoul(s, &end, 10);
        if (end == s || v < 2)
            return 0;
        sizes[count++] = v;
        s = *end == ',' ? end + 1 : end;
    }
    return count;
}

/* Dissimilarities of n samples on the sheet z = sin(u) cos(v), stretched by up to
 * `stretch`; weights in [0.5, 1] (NULL for none) with 1 pair in 10 at w = 0. */
static double *sheet(size_t n, double stretch, double **weight, uint64_t seed)
{
    double *p = malloc(n * 3 * sizeof *p), *d = malloc(n * n * sizeof *d);
    double *w = weight ? malloc(n * n * sizeof *w) : NULL;
    for (size_t i = 0; i < n; i++) {
        double u = 3.0 * cmds_random(&seed), v = 2.0 * cmds_random(&seed);
        p[i * 3] = u;
        p[i * 3 + 1] = v;
        p[i * 3 + 2] = sin(u) * cos(v);
    }
    for (size_t i = 0; i < n; i++) {
        d[i * n + i] = 0;
        if (w)
            w[i * n + i] = 0;
        for (size_t j = i + 1; j < n; j++) {
            double s = 0;
            for (int c = 0; c < 3; c++)
                s += (p[i * 3 + c] - p[j * 3 + c]) * (p[i * 3 + c] - p[j * 3 + c]);
            d[i * n + j] = d[j * n + i] = sqrt(s) * (1 + stretch * cmds_random(&seed));
            if (w) {
                double r = cmds_random(&seed);
                w[i * n + j] = w[j * n + i] = r < -0.8 ? 0.0 : 0.75 + 0.25 * r;
            }
        }
    }
    free(p);
    if (weight)
        *weight = w;
    return d;
}

/* Best seconds per evaluation over repeats filling about `budget` seconds. */
static double time_eval(stress_workspace *ws, const double *x, double *g, double budget)
{
    double best = INFINITY, start = geob_seconds();
    int reps = 0;
    do {
        double t0 = geob_seconds();
        stress_eval(ws, x, g);
        best = fmin(best, geob_seconds() - t0);
    } while (++reps < 3 || (geob_seconds() - start < budget && reps < 1000));
    return best;
}

typedef struct variant {
    const char *name;
    geob_stress_kernel kernel;
    int generic, weighted;
} variant;

static void bench_kernel(const size_t *sizes, int n_sizes, int k, double budget)
{
    /* BLAS last: OpenBLAS's threads spin for a while after a call and slow down an
     * OpenMP team that runs right after them on 2 cores */
    static const variant variants[] = {
        {"FUSED", GEOB_KERNEL_FUSED, 0, 1},
        {"FUSED any-k loop", GEOB_KERNEL_FUSED, 1, 1},
        {"FUSED unweighted", GEOB_KERNEL_FUSED, 0, 0},
        {"BLAS", GEOB_KERNEL_BLAS, 0, 1},
    };
    printf("== stress + gradient kernel, k = %d, weighted unless said (best of repeats over "
           "%.2g s)\n",
           k, budget);
    printf("%6s %-18s %3s %10s %9s %8s %10s\n", "n", "kernel", "T", "ms/eval", "ns/pair", "GB/s",
           "vs FUSED");
    for (int s = 0; s < n_sizes; s++) {
        size_t n = sizes[s];
        double *w, *d = sheet(n, 0.1, &w, 7 + n), pairs = 0.5 * (double)n * (double)(n - 1);
        double *x = malloc(n * (size_t)k * sizeof *x), *g = malloc(n * (size_t)k * sizeof *g);
        uint64_t seed = 3;
        for (size_t i = 0; i < n * (size_t)k; i++)
            x[i] = 2 * cmds_random(&seed);
        for (int threads = 1; threads <= 2; threads++) {
            double fused = 0;
            for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
                if (variants[v].kernel == GEOB_KERNEL_BLAS)
                    openblas_set_num_threads(threads);
                stress_problem p = {.delta = d,
                                    .weight = variants[v].weighted ? w : NULL,
                                    .n = n,
                                    .ld = n,
                                    .k = k};
                stress_workspace *ws = NULL;
                if (stress_workspace_create(&p, variants[v].kernel, threads, variants[v].generic,
                                            &ws)) {
                    printf("%6zu %-18s: %s\n", n, variants[v].name, geob_errmsg());
                    continue;
                }
                double t = time_eval(ws, x, g, budget);
                double bytes = (variants[v].weighted ? 16.0 : 8.0) * pairs;
                if (v == 0)
                    fused = t;
                printf("%6zu %-18s %3d %10.3f %9.3f %8.2f %9.2fx\n", n, variants[v].name,
                       stress_workspace_threads(ws), 1e3 * t, 1e9 * t / pairs, bytes / t / 1e9,
                       t / fused);
                stress_workspace_free(ws);
            }
        }
        free(g);
        free(x);
        free(w);
        free(d);
    }
}

/* Best seconds of cmds_run over `reps` runs, on the leading n by n of d (ld). */
static double time_cmds(const double *d, size_t n, size_t ld, int k, geob_cmds_method method,
                        int reps, double *x, double *ev, cmds_info *info)
{
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        double t0 = geob_seconds();
        if (cmds_run(d, n, ld, k, method, x, ev, info)) {
            printf("cmds failed: %s\n", geob_errmsg());
            return NAN;
        }
        best = fmin(best, geob_seconds() - t0);
    }
    return best;
}

/* Geodesic dissimilarities of the first n_max farthest-point samples of a mesh (the
 * first n of them are the n-sample set), or NULL if the mesh cannot be read. */
static double *mesh_geodesics(const char *path, size_t *n_max)
{
    geob_mesh *mesh = NULL;
    geob_dissim *dissim = NULL;
    double *d = NULL;
    geob_id *samples = NULL;
    if (geob_mesh_read(path, NULL, &mesh)) {
        printf("(%s: %s; skipped)\n", path, geob_errmsg());
        return NULL;
    }
    if (*n_max > geob_mesh_n_verts(mesh))
        *n_max = geob_mesh_n_verts(mesh);
    size_t n = *n_max;
    double t0 = geob_seconds();
    samples = malloc(n * sizeof *samples);
    if (!geob_sample_farthest(mesh, n, 1, NULL, samples, NULL) &&
        !geob_dissim_create(mesh, samples, n, NULL, 0, &dissim)) {
        d = malloc(n * n * sizeof *d);
        memcpy(d, geob_dissim_delta(dissim), n * n * sizeof *d);
        printf("(%s: %zu vertices, %zu samples and their geodesics in %.1f s)\n", path,
               geob_mesh_n_verts(mesh), n, geob_seconds() - t0);
    } else {
        printf("(%s: %s; skipped)\n", path, geob_errmsg());
    }
    geob_dissim_free(dissim);
    free(samples);
    geob_mesh_free(mesh);
    return d;
}

/* DSYEVR against SUBSPACE on the leading n by n of d (ld = n_max) for each size. */
static void bench_cmds_on(const char *name, const double *d, size_t n_max, const size_t *sizes,
                          int n_sizes)
{
    printf("\n-- %s\n", name);
    printf("%6s %2s %11s %11s %8s %6s %10s %12s\n", "n", "k", "DSYEVR s", "SUBSPACE s", "speed-up",
           "iters", "fell back", "max |dl|/l1");
    for (int k = 3; k <= 5; k += 2) {
        size_t crossover = 0;
        for (int s = 0; s < n_sizes; s++) {
            size_t n = sizes[s];
            if ((size_t)k >= n || n > n_max)
                continue;
            double *xe = malloc(n * (size_t)k * sizeof *xe);
            double *xs = malloc(n * (size_t)k * sizeof *xs);
            double ee[16], es[16];
            cmds_info info = {0};
            int reps = n < 2000 ? 3 : 1;
            double te = time_cmds(d, n, n_max, k, GEOB_CMDS_DSYEVR, reps, xe, ee, NULL);
            double ts = time_cmds(d, n, n_max, k, GEOB_CMDS_SUBSPACE, reps, xs, es, &info);
            double diff = 0;
            for (int c = 0; c < k; c++)
                diff = fmax(diff, fabs(ee[c] - es[c]) / fabs(ee[0]));
            printf("%6zu %2d %11.4f %11.4f %7.2fx %6d %10s %12.2e\n", n, k, te, ts, te / ts,
                   info.iterations, info.fell_back ? "yes" : "no", diff);
            if (ts >= te)
                crossover = 0;
            else if (crossover == 0)
                crossover = n;
            free(xs);
            free(xe);
        }
        if (crossover)
            printf("k = %d: SUBSPACE faster from n = %zu on (of the sizes run)\n", k, crossover);
        else
            printf("k = %d: SUBSPACE not faster at the largest size run\n", k);
    }
}

static void bench_cmds(const size_t *sizes, int n_sizes, const char *shared)
{
    size_t n_max = 0;
    for (int s = 0; s < n_sizes; s++)
        n_max = sizes[s] > n_max ? sizes[s] : n_max;
    printf("\n== classical MDS: DSYEVR vs SUBSPACE (block k + %d); seconds include forming B\n",
           CMDS_SUBSPACE_EXTRA);
    char path[4096];
    snprintf(path, sizeof path, "%s/data/meshes/spot.ply", shared);
    size_t n_mesh = n_max;
    double *geo = mesh_geodesics(path, &n_mesh);
    if (geo)
        bench_cmds_on("geodesics on spot.ply (typical: a fast-decaying spectrum)", geo, n_mesh,
                      sizes, n_sizes);
    free(geo);
    double *d = sheet(n_max, 0.05, NULL, 11);
    bench_cmds_on("bent sheet, each distance stretched at random by up to 5 % (worst case: "
                  "eigenvalues 4.. in a noise bulk)",
                  d, n_max, sizes, n_sizes);
    free(d);
    printf("crossover used by GEOB_CMDS_AUTO: SUBSPACE from n = %d (CMDS_AUTO_CROSSOVER)\n",
           CMDS_AUTO_CROSSOVER);
}

int main(int argc, char **argv)
{
    size_t sizes[MAX_SIZES] = {500, 1000, 2000, 4000};
    size_t cmds_sizes[MAX_SIZES] = {100, 200, 300, 400, 500, 700, 1000, 2000, 4000};
    int n_sizes = 4, n_cmds = 9, k = 3, kernel = 1, cmds = 1;
    const char *shared = "../shared";
    double budget = 0.5;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--sizes") == 0 && a + 1 < argc)
            n_sizes = parse_sizes(argv[++a], sizes);
        else if (strcmp(argv[a], "--cmds-sizes") == 0 && a + 1 < argc)
            n_cmds = parse_sizes(argv[++a], cmds_sizes);
        else if (strcmp(argv[a], "--k") == 0 && a + 1 < argc)
            k = atoi(argv[++a]);
        else if (strcmp(argv[a], "--seconds") == 0 && a + 1 < argc)
            budget = atof(argv[++a]);
        else if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--no-kernel") == 0)
            kernel = 0;
        else if (strcmp(argv[a], "--no-cmds") == 0)
            cmds = 0;
        else
            n_sizes = 0;
        if (n_sizes == 0 || n_cmds == 0 || k < 1 || k > 16) {
            fprintf(stderr, "usage: bench_stress [--sizes N,N,...] [--cmds-sizes N,N,...] "
                            "[--k K] [--seconds S] [--shared DIR] [--no-kernel] [--no-cmds]\n");
            return 2;
        }
    }
    setvbuf(stdout, NULL, _IOLBF, 0); /* progress shows when piped to a file */
    printf("bench_stress: OpenBLAS %s, core %s\n", openblas_get_config(), openblas_get_corename());
    if (kernel)
        bench_kernel(sizes, n_sizes, k, budget);
    if (cmds)
        bench_cmds(cmds_sizes, n_cmds, shared);
    return 0;
}
