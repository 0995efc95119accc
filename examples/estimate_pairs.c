/*
 * Estimates, with bounds, of geodesics on a scan with holes.
 *
 *   estimate_pairs MESH [I J]...
 *
 * Builds the canonical form of the scan (farthest point samples embedded in R^3),
 * then answers each pair: the estimate of the geodesic on the complete surface and an
 * interval that contains it. Without pairs it picks a few. A form takes seconds to
 * build: save it (geob_form_save) and load it (geob_form_load) to answer later.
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
    geob_form *form = NULL;
    geob_query_workspace *ws = NULL;
    int code = 1;
    if (geob_mesh_read(argv[1], NULL, &mesh) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 500; /* more samples: a finer form, built more slowly */
    if (geob_form_build(mesh, &fo, &form) != GEOB_OK ||
        geob_query_workspace_create(form, &ws) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    size_t n = geob_mesh_n_verts(mesh);
    printf("%s: %zu vertices, %zu rim loops; form of %zu samples in R^%d\n", argv[1], n,
           geob_mesh_n_rim_loops(mesh), geob_form_n_samples(form), geob_form_dim(form));
    printf("%6s %6s %10s  %-23s %8s %s\n", "i", "j", "estimate", "bounds", "error", "on the scan");

    int n_pairs = argc > 2 ? (argc - 2) / 2 : 5;
    for (int p = 0; p < n_pairs; p++) {
        geob_id i = argc > 2 ? (geob_id)atol(argv[2 + 2 * p]) : (geob_id)(p * 1777 % n);
        geob_id j = argc > 2 ? (geob_id)atol(argv[3 + 2 * p]) : (geob_id)((p * 3911 + n / 2) % n);
        geob_answer a;
        /* NULL options: tight bounds; one workspace per thread */
        if (geob_query_pair(form, i, j, NULL, ws, &a) != GEOB_OK) {
            printf("%6u %6u  %s\n", i, j, geob_errmsg());
            continue;
        }
        char bounds[64];
        snprintf(bounds, sizeof bounds, "[%.4f, %.4f]", a.lower, a.upper);
        printf("%6u %6u %10.4f  %-23s %7.1f%% %.4f%s\n", i, j, a.estimate, bounds,
               100 * a.error_bound, a.holed_geodesic, a.exact ? " (certified exact)" : "");
    }
    code = 0;
done:
    geob_query_workspace_free(ws);
    geob_form_free(form);
    geob_mesh_free(mesh);
    return code;
}
