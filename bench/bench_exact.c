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
 *
 * Where CMake found CGAL (bench/peers/cgal_exact.cpp), CGAL's exact geodesics from the
 * first source too, on meshes of at most --cgal-max vertices (default 60,000: CGAL
 * takes about 2.3 GB at 50K): its seconds and peak megabytes, exact / CGAL (geobound's
 * time over CGAL's), and the largest relative difference of the two distance fields.
 */
#include "exact/exact.h"
#include "shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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

/* CGAL's run from `source`: its seconds and peak MB, and the largest relative difference
 * from geobound's distances `dist` from the same source; false where it did not run
 * (cgal_exact says why on stderr). */
static bool time_cgal(const geob_mesh *mesh, geob_id source, const double *dist, double *seconds,
                      double *megabytes, double *difference)
{
#ifdef GEOB_CGAL_EXACT
    const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    char ply[1024], bin[1024], command[4096];
    snprintf(ply, sizeof ply, "%s/bench_exact_%ld.ply", tmp, (long)getpid());
    snprintf(bin, sizeof bin, "%s/bench_exact_%ld.bin", tmp, (long)getpid());
    snprintf(command, sizeof command, "'%s' '%s' %u '%s'", GEOB_CGAL_EXACT, ply, source, bin);
    bool ran = false;
    size_t n = mesh->n_verts;
    double *theirs = malloc(n * sizeof *theirs);
    FILE *out = NULL, *in = NULL;
    if (theirs && geob_mesh_write_ply(mesh, ply, NULL) == GEOB_OK && (out = popen(command, "r"))) {
        int got = fscanf(out, "%lf %lf", seconds, megabytes);
        if (pclose(out) == 0 && got == 2 && (in = fopen(bin, "rb")) &&
            fread(theirs, sizeof *theirs, n, in) == n) {
            *difference = 0;
            for (size_t v = 0; v < n; v++)
                if (dist[v] != theirs[v])
                    *difference = isfinite(dist[v]) && isfinite(theirs[v]) && theirs[v] > 0
                                      ? fmax(*difference, fabs(dist[v] - theirs[v]) / theirs[v])
                                      : INFINITY; /* reached by one alone */
            ran = true;
        }
    }
    if (in)
        fclose(in);
    remove(ply);
    remove(bin);
    free(theirs);
    return ran;
#else
    (void)mesh, (void)source, (void)dist, (void)seconds, (void)megabytes, (void)difference;
    return false;
#endif
}

static void bench_mesh(const char *name, const geob_mesh *mesh, size_t n_sources, size_t cgal_max)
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
    printf("%-30s %7zu %6.1f%%  %8.3f  %8.4f  %6.0f  %9zu %5.1f  %7.1f   %5.2f", name, n,
           100.0 * (double)n_bend / (double)n, t_exact, t_fmm, t_exact / t_fmm, peak,
           (double)peak / (double)n, (double)bytes / 1e6, t1 / t2);
    double t_cgal, mb_cgal, difference;
    if (n <= cgal_max && geob_exact_distance(mesh, sources[0], NULL, ws, dist, NULL, NULL) == 0 &&
        time_cgal(mesh, sources[0], dist, &t_cgal, &mb_cgal, &difference))
        printf("  %8.2f  %7.3f  %7.0f  %7.1e", t_cgal, t_exact / t_cgal, mb_cgal, difference);
    printf("\n");
done:
    geob_exact_workspace_free(ws);
    free(sources);
    free(dist);
    free(rows);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared";
    size_t n_sources = 5, cgal_max = 60000;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--sources") == 0 && a + 1 < argc)
            n_sources = (size_t)atol(argv[++a]);
        else if (strcmp(argv[a], "--cgal-max") == 0 && a + 1 < argc)
            cgal_max = (size_t)atol(argv[++a]);
        else {
            fprintf(stderr, "usage: bench_exact [--shared DIR] [--sources N] [--cgal-max V]\n");
            return 2;
        }
    }
    printf("exact geodesics (window propagation) against fast marching (default options),\n"
           "one thread, best of 2 rounds of %zu sources; bend: share of vertices where paths\n"
           "may bend (rims, saddles); windows: most held by one run; MB: the exact\n"
           "workspace after the runs; 2T/1T: distance_many's speed-up on 2 threads\n\n",
           n_sources);
    printf("%-30s %7s %7s  %8s  %8s  %6s  %9s %5s  %7s   %5s  %8s  %7s  %7s  %7s\n", "mesh",
           "verts", "bend", "exact s", "fmm s", "ratio", "windows", "/vert", "MB", "2T/1T",
           "CGAL s", "ex/CGAL", "CGAL MB", "diff");
    geob_mesh *grid = shape_grid(224, 224, 1.0, 1.0, 0.2, 0, 11);
    if (grid)
        bench_mesh("jittered grid 224x224", grid, n_sources, cgal_max);
    geob_mesh_free(grid);

    char path[2048];
    snprintf(path, sizeof path, "%s/makehuman_body.ply", GEOB_EXAMPLE_DATA_DIR);
    geob_mesh *body = NULL;
    if (geob_mesh_read(path, NULL, &body) == GEOB_OK) {
        bench_mesh("makehuman_body (closed)", body, n_sources, cgal_max);
        geob_mesh *fine = shape_subdivide(body, NULL);
        geob_mesh *finer = fine ? shape_subdivide(fine, NULL) : NULL;
        if (fine)
            bench_mesh("makehuman_body subdivided", fine, n_sources, cgal_max);
        if (finer)
            bench_mesh("makehuman_body subdivided 2x", finer, n_sources, cgal_max);
        else
            printf("%-30s skipped: %s\n", "makehuman_body subdivided", geob_errmsg());
        geob_mesh_free(finer);
        geob_mesh_free(fine);
    } else {
        printf("%-30s skipped: %s\n", path, geob_errmsg());
    }
    geob_mesh_free(body);

    const char *files[] = {"stanford_bunny_zipper.ply", "stanford_bun000_rangescan.ply",
                           "armadillo_remeshed.ply", "spot.ply", "igea.ply"};
    for (size_t k = 0; k < sizeof files / sizeof *files; k++) {
        snprintf(path, sizeof path, "%s/data/meshes/%s", shared, files[k]);
        geob_mesh_options o;
        geob_mesh_options_init(&o);
        o.allow_nonmanifold = 1;
        geob_mesh *mesh = NULL;
        if (geob_mesh_read(path, &o, &mesh) != GEOB_OK) {
            printf("%-30s skipped: %s\n", files[k], geob_errmsg());
            continue;
        }
        bench_mesh(files[k], mesh, n_sources, cgal_max);
        geob_mesh_free(mesh);
    }
    return 0;
}
