/*
 * Geodesic distances from one vertex of a scan to a few others, with how much of each
 * path runs along a hole's rim.
 *
 *   geodesics_from_vertex MESH SOURCE TARGET...
 *
 * A path that hugs a rim (m_h of its m edges) is where the scan's hole made the
 * geodesic too long; its confidence weight w = 1 - m_h / m says how far to trust it.
 */
#include <geobound.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: %s MESH SOURCE TARGET...\n", argv[0]);
        return 2;
    }
    geob_mesh *mesh = NULL;
    geob_fmm_workspace *ws = NULL;
    double *dist = NULL;
    uint32_t *edges = NULL, *rim_edges = NULL;
    int code = 1;

    geob_status st = geob_mesh_read(argv[1], NULL, &mesh);
    if (st) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    size_t n = geob_mesh_n_verts(mesh);
    long source = atol(argv[2]);
    if (source < 0 || (size_t)source >= n) {
        fprintf(stderr, "source %ld: the mesh has vertices 0..%zu\n", source, n - 1);
        goto done;
    }
    dist = malloc(n * sizeof *dist);
    edges = malloc(n * sizeof *edges);
    rim_edges = malloc(n * sizeof *rim_edges);
    if (!dist || !edges || !rim_edges) {
        fprintf(stderr, "out of memory\n");
        goto done;
    }
    /* one workspace per thread; reusing it, repeated runs allocate nothing */
    if ((st = geob_fmm_workspace_create(mesh, &ws)) ||
        (st = geob_fmm_distance(mesh, (geob_id)source, NULL, ws, dist, edges, rim_edges))) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    printf("%zu vertices, %zu rim edges in %zu loops\n", n, geob_mesh_n_rim_edges(mesh),
           geob_mesh_n_rim_loops(mesh));
    printf("%8s %12s %6s %9s %7s\n", "target", "geodesic", "edges", "rim edges", "weight");
    for (int a = 3; a < argc; a++) {
        long t = atol(argv[a]);
        if (t < 0 || (size_t)t >= n) {
            printf("%8ld  (no such vertex)\n", t);
            continue;
        }
        if (!isfinite(dist[t])) {
            printf("%8ld %12s %6s %9s %7.3f\n", t, "unreachable", "-", "-", 0.0);
            continue;
        }
        double w = edges[t] ? 1.0 - (double)rim_edges[t] / edges[t] : 1.0;
        printf("%8ld %12.6f %6u %9u %7.3f\n", t, dist[t], edges[t], rim_edges[t], w);
    }
    code = 0;
done:
    free(dist);
    free(edges);
    free(rim_edges);
    geob_fmm_workspace_free(ws);
    geob_mesh_free(mesh);
    return code;
}
