/*
 * Exact geodesics (window propagation) against fast marching, in the same run on the
 * same meshes: seconds per source on one thread, the windows and memory one run needs,
 * the ratio of the two times, and exact's speed-up on 2 threads.
 *
 *   bench_exact [--shared DIR] [--sources N]
 *
 * Meshes: examples/data/makehuman_body.ply (closed, 13,380 vertices) and the same
 * subdivided once at edge midpoints (53,516 vertices: the 50K closed mesh of the
 * target, one run in at most 1 s on one thread, at most 200 MB), a jittered planar grid,
 * and the meshes of DIR/data/meshes that are present (default ../shared). N sources
 * (default 5) spread over each mesh; best of 2 rounds.
 */
#include "exact/exact.h"
#include "shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef GEOB_EXAMPLE_DATA_DIR
#define GEOB_EXAMPLE_DATA_DIR "examples/data"
#endif

static double time_exact(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                         geob_exact_workspace *ws, double *dist, size_t *peak_windows,
                         size_t *bytes)
{
    double best = INFINITY;
    *peak_windows = 0;
    for (int round = 0; round < 2; round++) {
        double t0 = geob_seconds();
        for (size_t s = 0; s < n_sources; s++) {
            if (geob_exact_distance(mesh, sources[s], NULL, ws, dist, NULL, NULL) != GEOB_OK) {
                printf("exact failed: %s\n", geob_errmsg());
                return NAN;
            }
            if (ws->peak_live > *peak_windows)
                *peak_windows = ws->peak_live;
        }
        best = fmin(best, geob_seconds() - t0);
    }
    *bytes = exact_workspace_bytes(ws);
    return best / (double)n_sources;
}

static double time_fmm(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                       double *dist)
{
    geob_fmm_workspace *ws = NULL;
    if (geob_fmm_workspace_create(mesh, &ws))
        return NAN;
    double best = INFINITY;
    for (int round = 0; round < 2; round++) {
        double t0 = geob_seconds();
        for (size_t s = 0; s < n_sources; s++)
            geob_fmm_distance(mesh, sources[s], NULL, ws, dist, NULL, NULL);
        best = fmin(best, geob_seconds() - t0);
    }
    geob_fmm_workspace_free(ws);
    return best / (double)n_sources;
}

static double time_many(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                        int threads, double *rows)
{
    geob_exact_options o;
    geob_exact_options_init(&o);
    o.n_threads = threads;
    double t0 = geob_seconds();
    if (geob_exact_distance_many(mesh, sources, n_sources, &o, rows, mesh->n_verts) != GEOB_OK)
        return NAN;
    return geob_seconds() - t0;
}

static void bench_mesh(const char *name, const geob_mesh *mesh, size_t n_sources)
{
    size_t n = mesh->n_verts;
    geob_id *sources = malloc(n_sources * sizeof *sources);
    double *dist = malloc(n * sizeof *dist);
    double *rows = malloc(n_sources * n * sizeof *rows);
    geob_exact_workspace *ws = NULL;
    if (!sources || !dist || !rows || geob_exact_workspace_create(mesh, &ws)) {
        printf("%-30s skipped: out of memory\n", name);
        goto done;
    }
    for (size_t s = 0; s < n_sources; s++)
        sources[s] = (geob_id)((s * 2654435761u) % n);
    size_t peak = 0, bytes = 0;
    double t_exact = time_exact(mesh, sources, n_sources, ws, dist, &peak, &bytes);
    double t_fmm = time_fmm(mesh, sources, n_sources, dist);
    double t1 = time_many(mesh, sources, n_sources, 1, rows);
    double t2 = time_many(mesh, sources, n_sources, 2, rows);
    size_t n_bend = 0;
    for (size_t v = 0; v < n; v++)
        n_bend += ws->is_source[v] != 0;
    printf("%-30s %7zu %6.1f%%  %8.3f  %8.4f  %6.0f  %9zu %5.1f  %7.1f   %5.2f\n", name, n,
           100.0 * (double)n_bend / (double)n, t_exact, t_fmm, t_exact / t_fmm, peak,
           (double)peak / (double)n, (double)bytes / 1e6, t1 / t2);
done:
    geob_exact_workspace_free(ws);
    free(sources);
    free(dist);
    free(rows);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared";
    size_t n_sources = 5;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--sources") == 0 && a + 1 < argc)
            n_sources = (size_t)atol(argv[++a]);
        else {
            fprintf(stderr, "usage: bench_exact [--shared DIR] [--sources N]\n");
            return 2;
        }
    }
    printf("exact geodesics (window propagation) against fast marching (default options),\n"
           "one thread, best of 2 rounds of %zu sources; bend: share of vertices where paths\n"
           "may bend (rims, saddles); windows: most held by one run; MB: the exact\n"
           "workspace after the runs; 2T/1T: distance_many's speed-up on 2 threads\n\n",
           n_sources);
    printf("%-30s %7s %7s  %8s  %8s  %6s  %9s %5s  %7s   %5s\n", "mesh", "verts", "bend", "exact s",
           "fmm s", "ratio", "windows", "/vert", "MB", "2T/1T");
    geob_mesh *grid = shape_grid(224, 224, 1.0, 1.0, 0.2, 0, 11);
    if (grid)
        bench_mesh("jittered grid 224x224", grid, n_sources);
    geob_mesh_free(grid);

    char path[2048];
    snprintf(path, sizeof path, "%s/makehuman_body.ply", GEOB_EXAMPLE_DATA_DIR);
    geob_mesh *body = NULL;
    if (geob_mesh_read(path, NULL, &body) == GEOB_OK) {
        bench_mesh("makehuman_body (closed)", body, n_sources);
        geob_mesh *fine = shape_subdivide(body, NULL);
        if (fine)
            bench_mesh("makehuman_body subdivided", fine, n_sources);
        else
            printf("%-30s skipped: %s\n", "makehuman_body subdivided", geob_errmsg());
        geob_mesh_free(fine);
    } else {
        printf("%-30s skipped: %s\n", path, geob_errmsg());
    }
    geob_mesh_free(body);

    const char *files[] = {"stanford_bunny_zipper.ply", "armadillo_remeshed.ply", "spot.ply"};
    for (int k = 0; k < 3; k++) {
        snprintf(path, sizeof path, "%s/data/meshes/%s", shared, files[k]);
        geob_mesh_options o;
        geob_mesh_options_init(&o);
        o.allow_nonmanifold = 1;
        geob_mesh *mesh = NULL;
        if (geob_mesh_read(path, &o, &mesh) != GEOB_OK) {
            printf("%-30s skipped: %s\n", files[k], geob_errmsg());
            continue;
        }
        bench_mesh(files[k], mesh, n_sources);
        geob_mesh_free(mesh);
    }
    return 0;
}
