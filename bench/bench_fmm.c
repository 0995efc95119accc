/*
 * Fast marching throughput against a plain Dijkstra over the edge graph, measured in
 * the same run on the same meshes, and the speed-up of the many-sources call on
 * 2 threads over 1.
 *
 *   bench_fmm [--shared DIR] [--sources N]
 *
 * Meshes: jittered planar grids of about 20K, 100K and 250K vertices, and the real
 * meshes of DIR/data/meshes that are present (default ../shared). For each it prints
 * the time per source (thread CPU time) and ns per vertex of both methods and their
 * ratio, best of three rounds of N sources (default 20) spread over the mesh.
 */
#include "fmm/fmm.h"
#include "shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- the baseline: Dijkstra with the marches' heap, keys inline ------------------- */

typedef struct dijkstra {
    size_t n;
    double *dist;
    mesh_arc *arc;   /* the one-rings with their lengths, found once, as fast marching's
                      graph has them */
    index_heap heap; /* heap.pos[v]: also FAR before v is reached, DONE once settled */
} dijkstra;

enum { FAR = 0xffffffffu, DONE = 0xfffffffeu };

static void dijkstra_run(const geob_mesh *mesh, dijkstra *d, geob_id source)
{
    uint32_t *state = d->heap.pos;
    for (size_t v = 0; v < d->n; v++) {
        d->dist[v] = INFINITY;
        state[v] = FAR;
    }
    d->heap.size = 0;
    d->dist[source] = 0;
    index_heap_push(&d->heap, 0.0, source);
    while (d->heap.size) {
        geob_id v = index_heap_pop(&d->heap).v;
        state[v] = DONE;
        double dv = d->dist[v];
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
            const mesh_arc *e = &d->arc[i];
            double nd = dv + e->length;
            if (state[e->v] == DONE || nd >= d->dist[e->v])
                continue;
            d->dist[e->v] = nd;
            if (state[e->v] == FAR)
                index_heap_push(&d->heap, nd, e->v);
            else
                index_heap_lower(&d->heap, e->v, nd);
        }
    }
}

/* ---- timing ------------------------------------------------------------------------ */

/* CPU time of the calling thread: on a shared machine the single-thread ratio should
 * not count the time other processes hold the core (the many-sources call is timed
 * on the wall clock, as its threads must be). */
static double thread_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double time_fmm(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                       geob_fmm_workspace *ws, double *dist)
{
    double best = INFINITY;
    for (int round = 0; round < 3; round++) {
        double t0 = thread_seconds();
        for (size_t s = 0; s < n_sources; s++)
            geob_fmm_distance(mesh, sources[s], NULL, ws, dist, NULL, NULL);
        best = fmin(best, thread_seconds() - t0);
    }
    return best / (double)n_sources;
}

static double time_dijkstra(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                            dijkstra *d)
{
    double best = INFINITY;
    for (int round = 0; round < 3; round++) {
        double t0 = thread_seconds();
        for (size_t s = 0; s < n_sources; s++)
            dijkstra_run(mesh, d, sources[s]);
        best = fmin(best, thread_seconds() - t0);
    }
    return best / (double)n_sources;
}

static double time_many(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                        int threads, double *rows)
{
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.n_threads = threads;
    double best = INFINITY;
    size_t n = mesh->n_verts;
    for (int round = 0; round < 3; round++) {
        double t0 = geob_seconds();
        geob_fmm_distance_many(mesh, sources, n_sources, NULL, n, &o, rows, n, NULL, 0);
        best = fmin(best, geob_seconds() - t0);
    }
    return best;
}

static void bench_mesh(const char *name, const geob_mesh *mesh, size_t n_sources)
{
    size_t n = mesh->n_verts;
    geob_id *sources = malloc(n_sources * sizeof *sources);
    double *dist = malloc(n * sizeof *dist);
    double *rows = malloc(n_sources * n * sizeof *rows);
    dijkstra d = {.n = n,
                  .dist = malloc(n * sizeof(double)),
                  .arc = malloc((mesh->nbr_start[n] + 1) * sizeof(mesh_arc))};
    bool heap_ok = index_heap_init(&d.heap, n);
    geob_fmm_workspace *ws = NULL;
    for (size_t v = 0; d.arc && v < n; v++)
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++)
            d.arc[i] = (mesh_arc){mesh->nbr[i], mesh_nbr_is_rim(mesh, i),
                                  mesh_nbr_length(mesh, (geob_id)v, i)};
    if (!sources || !dist || !rows || !d.dist || !d.arc || !heap_ok ||
        geob_fmm_workspace_create(mesh, &ws)) {
        printf("%-34s skipped: out of memory\n", name);
        goto done;
    }
    for (size_t s = 0; s < n_sources; s++)
        sources[s] = (geob_id)((s * 2654435761u) % n);

    double t_fmm = time_fmm(mesh, sources, n_sources, ws, dist);
    double t_dj = time_dijkstra(mesh, sources, n_sources, &d);
    double t1 = time_many(mesh, sources, n_sources, 1, rows);
    double t2 = time_many(mesh, sources, n_sources, 2, rows);
    printf("%-34s %8zu  %8.2f %7.1f  %8.2f %7.1f  %6.2f   %5.2f\n", name, n, 1e3 * t_fmm,
           1e9 * t_fmm / (double)n, 1e3 * t_dj, 1e9 * t_dj / (double)n, t_fmm / t_dj, t1 / t2);
done:
    geob_fmm_workspace_free(ws);
    free(sources);
    free(dist);
    free(rows);
    free(d.dist);
    free(d.arc);
    index_heap_release(&d.heap);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared";
    size_t n_sources = 20;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--sources") == 0 && a + 1 < argc)
            n_sources = (size_t)atol(argv[++a]);
        else {
            fprintf(stderr, "usage: bench_fmm [--shared DIR] [--sources N]\n");
            return 2;
        }
    }
    printf("fast marching (point-source update, obtuse corners unfolded) against Dijkstra\n"
           "over the edge graph (the same heap); thread CPU time, best of 3 rounds of %zu\n"
           "sources; speed-up: distance_many on 2 threads over 1 (wall clock)\n\n",
           n_sources);
    printf("%-34s %8s  %8s %7s  %8s %7s  %6s   %5s\n", "mesh", "vertices", "fmm ms", "ns/v",
           "dijk ms", "ns/v", "ratio", "2T/1T");
    const size_t sizes[] = {141, 317, 500}; /* ~20K, ~100K, ~250K vertices */
    for (int k = 0; k < 3; k++) {
        geob_mesh *grid = shape_grid(sizes[k], sizes[k], 1.0, 1.0, 0.25, 0, 11);
        char name[64];
        snprintf(name, sizeof name, "jittered grid %zux%zu", sizes[k], sizes[k]);
        if (grid)
            bench_mesh(name, grid, n_sources);
        geob_mesh_free(grid);
    }
    const char *files[] = {"armadillo_remeshed.ply", "stanford_bunny_zipper.ply",
                           "stanford_bun000_rangescan.ply", "igea.ply"};
    for (int k = 0; k < 4; k++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/data/meshes/%s", shared, files[k]);
        geob_mesh_options o;
        geob_mesh_options_init(&o);
        o.allow_nonmanifold = 1;
        geob_mesh *mesh = NULL;
        if (geob_mesh_read(path, &o, &mesh) != GEOB_OK) {
            printf("%-34s skipped: %s\n", files[k], geob_errmsg());
            continue;
        }
        bench_mesh(files[k], mesh, n_sources);
        geob_mesh_free(mesh);
    }
    return 0;
}
