/*
 * Exact geodesics on generated degenerate meshes, checked by properties that need no
 * second solver (tests/degenerate.h): on flat sheets full of zero-area caps, vertices on
 * edges, slivers, needles and twins, every distance is the straight segment; on bumpy
 * sheets with the same defects, d(a, b) = d(b, a), the triangle inequality holds, and
 * no traced path (exact's own, fast marching's) is shorter than the exact distance.
 * Every check within 1e-12 relative (EXACT_PROPERTY_TOL). Exits 1 on any violation.
 *
 *   bench_exact_props [--cases N] [--seed S] [--sources K] [--only KIND] [--keep DIR]
 *                     [--quiet]
 * N sheets (default 10000), flat for odd seeds, bumpy for even, from seeds S .. S + N - 1
 * (default 1); K sources a sheet (default 8: its moved vertices first). --keep writes
 * each sheet with a violation as DIR/sheet-SEED.ply (ASCII, full precision). --only
 * gives the sheets defects of one kind: cap, on_edge, sliver, needle or twin.
 */
#include "degenerate.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const defect_keys[SHEET_DEFECT_COUNT] = {[SHEET_CAP] = "cap",
                                                            [SHEET_ON_EDGE] = "on_edge",
                                                            [SHEET_SLIVER] = "sliver",
                                                            [SHEET_NEEDLE] = "needle",
                                                            [SHEET_TWIN] = "twin"};
static const char *const defect_names[SHEET_DEFECT_COUNT] = {[SHEET_CAP] = "caps",
                                                             [SHEET_ON_EDGE] = "vertices on edges",
                                                             [SHEET_SLIVER] = "slivers",
                                                             [SHEET_NEEDLE] = "needles",
                                                             [SHEET_TWIN] = "twins"};

int main(int argc, char **argv)
{
    size_t n_cases = 10000, n_sources = 8;
    uint64_t seed = 1;
    int quiet = 0;
    const char *keep = NULL;
    sheet_defect only = SHEET_DEFECT_COUNT;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--cases") && i + 1 < argc)
            n_cases = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
            seed = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--sources") && i + 1 < argc)
            n_sources = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) {
            const char *kind = argv[++i];
            for (only = 0; only < SHEET_DEFECT_COUNT && strcmp(kind, defect_keys[only]); only++)
                ;
            if (only == SHEET_DEFECT_COUNT) {
                fprintf(stderr,
                        "bench_exact_props: --only %s: not cap, on_edge, sliver, "
                        "needle or twin\n",
                        kind);
                return 2;
            }
        } else if (!strcmp(argv[i], "--keep") && i + 1 < argc)
            keep = argv[++i];
        else if (!strcmp(argv[i], "--quiet"))
            quiet = 1;
        else {
            fprintf(stderr, "usage: bench_exact_props [--cases N] [--seed S] [--sources K] "
                            "[--only KIND] [--keep DIR] [--quiet]\n");
            return 2;
        }
    }
    exact_properties found[2];
    memset(found, 0, sizeof found);
    size_t defects[SHEET_DEFECT_COUNT] = {0}, n_verts = 0, bad_cases = 0;
    for (size_t c = 0; c < n_cases; c++) {
        int flat =
            (seed + c) % 2 == 1; /* odd seeds flat, as in test_exact: a seed names its sheet */
        degenerate_sheet sheet = shape_degenerate_sheet(seed + c, flat, only);
        size_t before = exact_properties_violations(&found[flat]);
        check_exact_properties(&sheet, n_sources, seed + c, &found[flat]);
        if (exact_properties_violations(&found[flat]) > before) {
            bad_cases++;
            if (!quiet) {
                printf("seed %llu (%s): %s; defects:", (unsigned long long)(seed + c),
                       flat ? "flat" : "bumpy", found[flat].first);
                for (size_t k = 0; k < sheet.n_moved; k++)
                    printf(" %u %s %u-%u", sheet.moved[k], defect_names[sheet.moved_kind[k]],
                           sheet.moved_onto[k][0], sheet.moved_onto[k][1]);
                printf("\n");
            }
            found[flat].first[0] = '\0';
            if (keep && sheet.mesh) {
                char path[4096];
                snprintf(path, sizeof path, "%s/sheet-%llu.ply", keep,
                         (unsigned long long)(seed + c));
                geob_ply_options po;
                geob_ply_options_init(&po);
                po.ascii = 1;
                if (geob_mesh_write_ply(sheet.mesh, path, &po) != GEOB_OK)
                    fprintf(stderr, "bench_exact_props: %s\n", geob_errmsg());
            }
        }
        for (int k = 0; k < SHEET_DEFECT_COUNT; k++)
            defects[k] += sheet.n_defects[k];
        n_verts += sheet.mesh ? geob_mesh_n_verts(sheet.mesh) : 0;
        degenerate_sheet_free(&sheet);
    }
    printf("%zu sheets (seeds %llu .. %llu), %zu vertices; defects:", n_cases,
           (unsigned long long)seed, (unsigned long long)(seed + n_cases - 1), n_verts);
    for (int k = 0; k < SHEET_DEFECT_COUNT; k++)
        printf("%s %zu %s", k ? "," : "", defects[k], defect_names[k]);
    printf("\n");
    for (int flat = 1; flat >= 0; flat--) {
        const exact_properties *r = &found[flat];
        printf("%-6s %zu exact runs, %zu comparisons: straight segment %zu over (worst %.3g), "
               "symmetry %zu (worst %.3g), triangle inequality %zu (worst %.3g), paths shorter "
               "than exact %zu (worst %.3g), failed calls %zu; exact's traced paths at most "
               "%.3g longer\n",
               flat ? "flat" : "bumpy", r->n_sources, r->n_compared, r->flat, r->worst_flat,
               r->symmetry, r->worst_symmetry, r->triangle, r->worst_triangle, r->path,
               r->worst_path, r->failed, r->worst_trace);
    }
    size_t violations =
        exact_properties_violations(&found[0]) + exact_properties_violations(&found[1]);
    printf("%zu violations in %zu of %zu sheets (tolerance %g relative)\n", violations, bad_cases,
           n_cases, EXACT_PROPERTY_TOL);
    return violations ? 1 : 0;
}
