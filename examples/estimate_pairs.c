/*
 * Estimates, with bounds, of geodesics on a scan with holes.
 *
 *   estimate_pairs MESH [I J]...
 *
 * Fills the scan's holes (geobound keeps the scan for the bounds and takes the
 * estimates from the filled surface), then answers each pair: the estimate of the
 * geodesic on the complete surface, what it came from, and an interval that contains
 * it, beside the scan's own geodesic (too long where a hole is in the way). Without
 * pairs it picks pairs across the first hole, and one beside it. No canonical form is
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

    /* the default pairs: opposite vertices of the first rim loop, whose path on the
     * scan must run around the hole, and one pair from the loop to the far side */
    enum { DEFAULT_PAIRS = 5 };
    geob_id picked[2 * DEFAULT_PAIRS];
    int n_pairs = (argc - 2) / 2;
    geob_rim_loop loop;
    if (n_pairs == 0 && geob_mesh_rim_loop(mesh, 0, &loop) == GEOB_OK && loop.n_verts >= 8) {
        for (int p = 0; p < DEFAULT_PAIRS - 1; p++) {
            size_t k = (size_t)p * loop.n_verts / (2 * (DEFAULT_PAIRS - 1));
            picked[2 * p] = loop.verts[k];
            picked[2 * p + 1] = loop.verts[(k + loop.n_verts / 2) % loop.n_verts];
        }
        picked[2 * DEFAULT_PAIRS - 2] = loop.verts[0];
        picked[2 * DEFAULT_PAIRS - 1] = (geob_id)(n / 2);
        n_pairs = DEFAULT_PAIRS;
    }
    printf("%6s %6s  %9s %-7s %-21s %6s  %s\n", "i", "j", "estimate", "from",
           "true geodesic within", "error", "scan geodesic");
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
        char bounds[64];
        snprintf(bounds, sizeof bounds, "[%.4f, %.4f]", a.lower, a.upper);
        printf("%6u %6u  %9.4f %-7s %-21s %5.1f%%  %.4f (%+.1f%%)\n", i, j, a.estimate,
               geob_answer_source_name(a.source), bounds, 100 * a.error_bound,
               a.holed_geodesic, 100 * (a.holed_geodesic / a.estimate - 1));
    }
    printf("error: the largest relative distance from the estimate to a bound; scan "
           "geodesic: the\nshortest path on the scan itself, and how much longer it is "
           "than the estimate\n");
    code = 0;
done:
    geob_query_workspace_free(ws);
    geob_form_free(model);
    geob_mesh_free(mesh);
    return code;
}
