/*
 * Estimates, with bounds, of geodesics on a scan with holes.
 *
 *   estimate_pairs MESH [I J]...
 *
 * Fills the scan's holes (geobound keeps the scan for the bounds and takes the
 * estimates from the filled surface), then answers each pair: the estimate of the
 * geodesic on the complete surface, what it came from, and an interval that contains
 * it, whose upper end is the scan's own geodesic (too long where a hole is in the way).
 * Without pairs it picks pairs across and along the first hole, and one from it to the
 * far side. No canonical form is
 * needed for this: the form (geob_form_build with samples) is the paper's model, for
 * the form's estimate (GEOB_ESTIMATE_FORM) and as a shape descriptor.
 */
#include <geobound.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 2 || argc % 2 != 0) {
        fprintf(stderr, "usage: %s MESH [I J]...\n", argv[0]);
        return 2;
    }
    geob_mesh *mesh = NULL;
    geob_form *model = NULL;
    geob_query_workspace *ws = NULL;
    int code = 1;
    if (geob_mesh_read(argv[1], NULL, &mesh) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0; /* the scan and its fill only: all the default estimates need */
    if (geob_form_build(mesh, &fo, &model) != GEOB_OK ||
        geob_query_workspace_create(model, &ws) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    const geob_fill *fill = geob_form_fill(model);
    size_t n = geob_mesh_n_verts(mesh);
    printf("%s: %zu vertices, %zu of %zu rim loops filled (%zu vertices added)\n", argv[1], n,
           geob_fill_n_filled(fill), geob_fill_n_loops(fill),
           geob_mesh_n_verts(geob_fill_mesh(fill)) - n);

    /* the default pairs, all about the first hole: three across it (opposite vertices
     * of its rim loop), whose path on the scan must run around the rim; one along it
     * (a quarter of the loop apart), whose path follows the rim; and one from the rim
     * to the far side of the scan */
    enum { DEFAULT_PAIRS = 5, ACROSS = 3 };
    geob_id picked[2 * DEFAULT_PAIRS];
    int n_pairs = (argc - 2) / 2;
    geob_rim_loop loop;
    if (n_pairs == 0 && geob_mesh_rim_loop(mesh, 0, &loop) == GEOB_OK && loop.n_verts >= 8) {
        size_t m = loop.n_verts;
        for (int p = 0; p < ACROSS; p++) {
            size_t k = (size_t)p * m / (2 * ACROSS);
            picked[2 * p] = loop.verts[k];
            picked[2 * p + 1] = loop.verts[(k + m / 2) % m];
        }
        picked[2 * ACROSS] = loop.verts[m / 8];
        picked[2 * ACROSS + 1] = loop.verts[m / 8 + m / 4];
        picked[2 * ACROSS + 2] = loop.verts[0];
        picked[2 * ACROSS + 3] = (geob_id)(n / 2);
        n_pairs = DEFAULT_PAIRS;
    }
    /* every column named for what it is; in tight bounds (the default) the upper bound
     * is the length of the scan's own geodesic path, so it is shown once, and the
     * scan's excess over the estimate beside it */
    printf("%6s %6s  %9s  %-6s  %9s  %13s  %11s  %10s  %s\n", "i", "j", "estimate", "source",
           "lower", "upper = scan", "error bound", "scan path", "scan path on");
    printf("%6s %6s  %9s  %-6s  %9s  %13s  %11s  %10s  %s\n", "", "", "", "", "bound", "geodesic",
           "(relative)", "longer by", "the rim");
    for (int p = 0; p < n_pairs; p++) {
        geob_id i = argc > 2 ? (geob_id)atol(argv[2 + 2 * p]) : picked[2 * p];
        geob_id j = argc > 2 ? (geob_id)atol(argv[3 + 2 * p]) : picked[2 * p + 1];
        geob_answer a;
        /* NULL options: tight bounds, the estimate from the filled scan; one workspace
         * per thread */
        if (geob_query_pair(model, i, j, NULL, ws, &a) != GEOB_OK) {
            printf("%6u %6u  %s\n", i, j, geob_errmsg());
            continue;
        }
        char rim[32];
        snprintf(rim, sizeof rim, "%u of %u edges", a.n_rim, a.n_edges);
        printf("%6u %6u  %9.4f  %-6s  %9.4f  %13.4f  %10.1f%%  %+9.1f%%  %s\n", i, j, a.estimate,
               geob_answer_source_name(a.source), a.lower, a.upper, 100 * a.error_bound,
               100 * (a.holed_geodesic / a.estimate - 1), rim);
    }
    printf("estimate: of the geodesic on the complete surface, from the source (filled: the\n"
           "scan with its holes filled); the true geodesic lies in [lower bound, upper bound];\n"
           "the upper bound is the scan's own geodesic, and the error bound the largest\n"
           "relative distance from the estimate to a bound. A scan path that runs along the\n"
           "rim is one the hole may lengthen; the estimate then comes from the filled scan.\n");
    code = 0;
done:
    geob_query_workspace_free(ws);
    geob_form_free(model);
    geob_mesh_free(mesh);
    return code;
}
