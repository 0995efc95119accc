/*
 * Query timing, and the fast-marching error the tight bound allows for.
 *
 *   bench_query [--mesh MESH] [--samples N] [--pairs P]
 *   bench_query --case DIR [--samples N]
 *   bench_query --scan MESH [--pairs P] [--fmm-only]
 *
 * Without --case: builds the form of MESH (default ../shared/data/meshes/igea.ply, the
 * largest shipped mesh), then times pair queries (one workspace, P random pairs), a
 * batch of the same pairs on all threads, and the field from one vertex to all.
 * With --case: for every pair of DIR/pairs_all.tsv, compares fast marching's geodesic
 * and the traced path's length with the exact geodesic on the incomplete mesh
 * (holed_dist) and prints their relative excess: on fast marching, the tight lower
 * bound stays a bound while those distances exceed the exact ones by at most
 * fmm_slack (the library's default, printed).
 * With --scan: queries on a mesh itself (its fill made once, no canonical form), one
 * pair at a time, on fast marching and on exact geodesics (a tenth of the pairs), as a
 * multiple of one fast-marching pass of the mesh timed beside each query: all pairs,
 * and the pairs that are not exact (those march the filled mesh too); --fmm-only skips
 * the exact geodesics.
 */
#include "core/core.h"
#include "query/query.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double quantile(const double *sorted, size_t n, double q)
{
    size_t k = (size_t)(q * (double)(n - 1));
    return sorted[k];
}

static geob_form *build_form(const char *path, size_t n_samples, geob_mesh **mesh_out)
{
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = n_samples;
    geob_form *form = NULL;
    double t0 = geob_seconds();
    if (geob_mesh_read(path, &mo, mesh_out) || geob_form_build(*mesh_out, &fo, &form)) {
        fprintf(stderr, "bench_query: %s\n", geob_errmsg());
        return NULL;
    }
    printf("%s: %zu vertices, %zu rim edges; form of %zu samples built in %.2f s\n", path,
           geob_mesh_n_verts(*mesh_out), geob_mesh_n_rim_edges(*mesh_out), n_samples,
           geob_seconds() - t0);
    return form;
}

static int time_queries(const char *path, size_t n_samples, size_t n_pairs)
{
    geob_mesh *mesh = NULL;
    geob_form *form = build_form(path, n_samples, &mesh);
    if (!form)
        return 1;
    size_t n = geob_mesh_n_verts(mesh);
    geob_id *pairs = malloc(2 * n_pairs * sizeof *pairs);
    geob_answer *answers = malloc(n_pairs * sizeof *answers);
    double *est = malloc(n * sizeof *est), *lo = malloc(n * sizeof *lo),
           *hi = malloc(n * sizeof *hi);
    uint64_t state = 12345;
    for (size_t p = 0; p < 2 * n_pairs; p++) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        pairs[p] = (geob_id)((state >> 33) % n);
    }
    geob_query_workspace *ws = NULL;
    geob_query_workspace_create(form, &ws);
    for (int mode = 0; mode < 2; mode++) {
        geob_query_options o;
        geob_query_options_init(&o);
        o.bounds = mode ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        const char *name = mode ? "paper" : "tight";
        double t0 = geob_seconds();
        for (size_t p = 0; p < n_pairs; p++)
            geob_query_pair(form, pairs[2 * p], pairs[2 * p + 1], &o, ws, &answers[p]);
        double t_pair = (geob_seconds() - t0) / (double)n_pairs;
        t0 = geob_seconds();
        geob_query_pairs(form, pairs, n_pairs, &o, answers);
        double t_batch = geob_seconds() - t0;
        double t_field = INFINITY;
        for (int round = 0; round < 3; round++) {
            t0 = geob_seconds();
            geob_query_field(form, pairs[round], &o, NULL, est, lo, hi);
            t_field = fmin(t_field, geob_seconds() - t0);
        }
        printf("  %s: pair query %.1f ms (one thread; two marches per pair, and one on the filled "
               "mesh for pairs that are not exact); batch of %zu pairs "
               "%.2f s on all threads (%.1f ms per pair); field from one vertex to all %.0f ms\n",
               name, 1e3 * t_pair, n_pairs, t_batch, 1e3 * t_batch / (double)n_pairs,
               1e3 * t_field);
    }
    geob_query_workspace_free(ws);
    free(pairs);
    free(answers);
    free(est);
    free(lo);
    free(hi);
    geob_form_free(form);
    geob_mesh_free(mesh);
    return 0;
}

static int time_scan_queries(const char *path, size_t n_pairs, bool fmm_only)
{
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    geob_form *model = NULL;
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    if (geob_mesh_read(path, &mo, &mesh)) {
        fprintf(stderr, "bench_query: %s\n", geob_errmsg());
        return 1;
    }
    double t0 = geob_seconds();
    if (geob_form_build(mesh, &fo, &model)) {
        fprintf(stderr, "bench_query: %s\n", geob_errmsg());
        geob_mesh_free(mesh);
        return 1;
    }
    double t_fill = geob_seconds() - t0;
    const geob_fill *fill = geob_form_fill(model);
    size_t n = geob_mesh_n_verts(mesh);
    printf("%s: %zu vertices, %zu of %zu rim loops filled in %.3f s (%zu vertices added)\n", path,
           n, geob_fill_n_filled(fill), geob_fill_n_loops(fill), t_fill,
           geob_mesh_n_verts(geob_fill_mesh(fill)) - n);

    double *dist = malloc(n * sizeof *dist);
    geob_fmm_workspace *fws = NULL;
    geob_fmm_workspace_create(mesh, &fws);
    double t_fmm = INFINITY;
    for (int round = 0; round < 5; round++) {
        t0 = geob_seconds();
        geob_fmm_distance(mesh, (geob_id)(round * 7919 % n), NULL, fws, dist, NULL, NULL);
        t_fmm = fmin(t_fmm, geob_seconds() - t0);
    }
    geob_query_workspace *ws = NULL;
    geob_query_workspace_create(model, &ws);
    printf("  one fast-marching pass %.2f ms (best of 5)\n", 1e3 * t_fmm);
    for (int kind = 0; kind < (fmm_only ? 1 : 2); kind++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.geodesics = kind ? GEOB_GEODESICS_EXACT : GEOB_GEODESICS_FMM;
        uint64_t state = 2024;
        double t_all = 0, t_detoured = 0, t_passes = 0;
        size_t n_detoured = 0, n_run = kind ? (n_pairs + 9) / 10 : n_pairs; /* exact: slower */
        for (size_t p = 0; p < n_run; p++) {
            geob_id ij[2];
            for (int k = 0; k < 2; k++) {
                state = state * 6364136223846793005ull + 1442695040888963407ull;
                ij[k] = (geob_id)((state >> 33) % n);
            }
            /* a pass from a random vertex beside each query: load that drifts during
             * the run weighs on both sides of the ratio alike */
            t0 = geob_seconds();
            geob_fmm_distance(mesh, ij[1], NULL, fws, dist, NULL, NULL);
            t_passes += geob_seconds() - t0;
            geob_answer a;
            t0 = geob_seconds();
            geob_query_pair(model, ij[0], ij[1], &qo, ws, &a);
            double t = geob_seconds() - t0;
            t_all += t;
            if (!a.exact) {
                t_detoured += t;
                n_detoured++;
            }
        }
        double t_pass = t_passes / (double)n_run;
        printf("  pair query on the mesh, %s geodesics: %.2f ms = %.2f passes over %zu pairs; "
               "%.2f ms = %.2f passes over the %zu that are not exact (one pass: %.2f ms, "
               "the mean of one beside each query)\n",
               kind ? "exact" : "fast-marching", 1e3 * t_all / (double)n_run,
               t_all / (double)n_run / t_pass, n_run,
               n_detoured ? 1e3 * t_detoured / (double)n_detoured : 0.0,
               n_detoured ? t_detoured / (double)n_detoured / t_pass : 0.0, n_detoured,
               1e3 * t_pass);
    }
    /* the estimate's march kept to its ellipse against the whole ball, on the pairs that
     * are not exact (QUERY_FILLED_MARGIN) */
    if (geob_form_fill(model)) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.geodesics = GEOB_GEODESICS_FMM;
        uint64_t state = 2024;
        size_t n_cmp = 0, n_same = 0, settled_ellipse = 0, settled_all = 0;
        double worst = 0;
        for (size_t p = 0; p < n_pairs; p++) {
            geob_id ij[2];
            for (int k = 0; k < 2; k++) {
                state = state * 6364136223846793005ull + 1442695040888963407ull;
                ij[k] = (geob_id)((state >> 33) % n);
            }
            geob_answer a;
            geob_query_pair(model, ij[0], ij[1], &qo, ws, &a);
            if (a.exact || !isfinite(a.upper))
                continue;
            double pruned;
            query_filled_pair(ws, &qo, ij[0], ij[1], a.upper, &pruned);
            settled_ellipse += ws->filled_fmm->n_settled;
            query_filled_march(ws, &qo, ij[0]);
            double ball = query_filled_dist(ws, ij[1]);
            settled_all += ws->filled_fmm->n_settled;
            n_cmp++;
            n_same += pruned == ball;
            worst = fmax(worst, fabs(pruned - ball) / ball);
        }
        printf("  filled estimate in the ellipse against the whole ball: %zu of %zu pairs the "
               "same bit for bit, largest relative difference %.3g; the ellipses settle %.1f %% "
               "of the filled mesh's vertices\n",
               n_same, n_cmp, worst,
               100.0 * (double)settled_ellipse / (double)(settled_all ? settled_all : 1));
    }
    geob_query_workspace_free(ws);
    geob_fmm_workspace_free(fws);
    free(dist);
    geob_form_free(model);
    geob_mesh_free(mesh);
    return 0;
}

static int measure_case(const char *dir, size_t n_samples)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/incomplete.ply", dir);
    geob_mesh *mesh = NULL;
    geob_form *form = build_form(path, n_samples, &mesh);
    if (!form)
        return 1;
    snprintf(path, sizeof path, "%s/pairs_all.tsv", dir);
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "bench_query: cannot open %s\n", path);
        return 1;
    }
    size_t cap = 1 << 16, n = 0;
    geob_id *pairs = malloc(2 * cap * sizeof *pairs);
    double *exact = malloc(cap * sizeof *exact);
    char line[512];
    if (!fgets(line, sizeof line, f))
        n = 0;
    while (n < cap && fgets(line, sizeof line, f)) {
        long i, j;
        double t, h;
        if (sscanf(line, "%ld %ld %lf %lf", &i, &j, &t, &h) == 4 && isfinite(h) && h > 0) {
            pairs[2 * n] = (geob_id)i;
            pairs[2 * n + 1] = (geob_id)j;
            exact[n++] = h;
        }
    }
    fclose(f);
    geob_answer *a = malloc(n * sizeof *a);
    geob_query_options qo;
    geob_query_options_init(&qo);
    qo.geodesics = GEOB_GEODESICS_FMM;
    double slack = qo.fmm_slack;
    geob_query_pairs(form, pairs, n, &qo, a);
    double *ex_fmm = malloc(n * sizeof *ex_fmm), *ex_tr = malloc(n * sizeof *ex_tr),
           *ex_min = malloc(n * sizeof *ex_min);
    size_t over = 0;
    for (size_t p = 0; p < n; p++) {
        ex_fmm[p] = a[p].fmm_distance / exact[p] - 1;
        ex_tr[p] = a[p].holed_geodesic / exact[p] - 1;
        ex_min[p] = fmin(a[p].fmm_distance, a[p].holed_geodesic) / exact[p] - 1;
        over += ex_fmm[p] > slack;
    }
    qsort(ex_fmm, n, sizeof *ex_fmm, compare_doubles);
    qsort(ex_tr, n, sizeof *ex_tr, compare_doubles);
    qsort(ex_min, n, sizeof *ex_min, compare_doubles);
    const char *names[] = {"fast marching", "traced path", "the smaller"};
    double *sets[] = {ex_fmm, ex_tr, ex_min};
    for (int s = 0; s < 3; s++)
        printf("  %-14s excess over the exact geodesic: min %+.3f%%  median %+.3f%%  p99 %+.3f%%  "
               "p99.9 %+.3f%%  max %+.3f%%\n",
               names[s], 100 * sets[s][0], 100 * quantile(sets[s], n, 0.5),
               100 * quantile(sets[s], n, 0.99), 100 * quantile(sets[s], n, 0.999),
               100 * sets[s][n - 1]);
    printf("  %zu pairs; %zu (%.3f%%) with fast marching more than the default fmm_slack "
           "(%.0f%%) over\n",
           n, over, 100.0 * (double)over / (double)n, 100 * slack);
    free(pairs);
    free(exact);
    free(a);
    free(ex_fmm);
    free(ex_tr);
    free(ex_min);
    geob_form_free(form);
    geob_mesh_free(mesh);
    return 0;
}

int main(int argc, char **argv)
{
    const char *mesh = "../shared/data/meshes/igea.ply", *case_dir = NULL, *scan = NULL;
    size_t n_samples = 1000, n_pairs = 200;
    bool fmm_only = false;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--mesh") == 0 && a + 1 < argc)
            mesh = argv[++a];
        else if (strcmp(argv[a], "--case") == 0 && a + 1 < argc)
            case_dir = argv[++a];
        else if (strcmp(argv[a], "--scan") == 0 && a + 1 < argc)
            scan = argv[++a];
        else if (strcmp(argv[a], "--samples") == 0 && a + 1 < argc)
            n_samples = (size_t)atol(argv[++a]);
        else if (strcmp(argv[a], "--pairs") == 0 && a + 1 < argc)
            n_pairs = (size_t)atol(argv[++a]);
        else if (strcmp(argv[a], "--fmm-only") == 0)
            fmm_only = true;
        else {
            fprintf(stderr, "usage: bench_query [--mesh MESH] [--samples N] [--pairs P] | "
                            "--case DIR [--samples N] | --scan MESH [--pairs P] [--fmm-only]\n");
            return 2;
        }
    }
    if (scan)
        return time_scan_queries(scan, n_pairs, fmm_only);
    return case_dir ? measure_case(case_dir, n_samples) : time_queries(mesh, n_samples, n_pairs);
}
