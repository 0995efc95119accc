/*
 * Hole filling: the time of geob_fill_create() against one fast-marching pass of the
 * same scan (the baseline, measured in the same run), and on the evaluation cases the
 * accuracy of fast marching on the filled mesh against the true geodesic.
 *
 *   bench_fill [--shared DIR] [--write-punched PLY]
 *
 * 1. Open cylinders of radius 1 with 300 / 1,000 / 2,000 vertices around and square
 *    cells: two rim loops of that length, each closed by a disk of about (n / pi)^2
 *    vertices at the rim's density: fill time.
 * 2. The real scans of DIR/data/meshes (default ../shared): loops, filled, non-manifold
 *    elements before and after, fill time and its ratio to one march.
 * 3. Holes at scale: 1,000 one-ring holes punched into igea subdivided once (537K
 *    vertices): fill time (--write-punched PLY writes that scan, for the fill peer).
 * 4. DIR/eval/cases/ *: median relative error of fast marching on the filled
 *    incomplete mesh against the cases' true geodesics, over all pairs of pairs.tsv
 *    and over those whose geodesic on the scan is at least 5 % too long, beside the
 *    scan's own error on the latter.
 * Options are the library's defaults (geob_fill_options_init()).
 */
#include "core/core.h"
#include "mesh/mesh.h"
#include "shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double one_march(const geob_mesh *mesh)
{
    geob_fmm_workspace *ws = NULL;
    double *dist = malloc(geob_mesh_n_verts(mesh) * sizeof *dist), best = INFINITY;
    if (dist && geob_fmm_workspace_create(mesh, &ws) == GEOB_OK)
        for (int round = 0; round < 3; round++) {
            double t0 = geob_seconds();
            geob_fmm_distance(mesh, 0, NULL, ws, dist, NULL, NULL);
            best = fmin(best, geob_seconds() - t0);
        }
    geob_fmm_workspace_free(ws);
    free(dist);
    return best;
}

static void bench_mesh(const char *name, const geob_mesh *scan)
{
    geob_fill *fill = NULL;
    double t0 = geob_seconds();
    geob_status st = geob_fill_create(scan, NULL, &fill);
    double seconds = geob_seconds() - t0;
    if (st) {
        printf("%-32s fill failed: %s\n", name, geob_errmsg());
        return;
    }
    const geob_mesh *m = geob_fill_mesh(fill);
    double march = one_march(scan);
    printf("%-32s %5zu loops, %5zu filled, non-manifold E/V %zu/%zu -> %zu/%zu, %8.3f s = %6.0f "
           "marches (one: %.4f s)\n",
           name, geob_fill_n_loops(fill), geob_fill_n_filled(fill),
           geob_mesh_n_nonmanifold_edges(scan), geob_mesh_n_nonmanifold_vertices(scan),
           geob_mesh_n_nonmanifold_edges(m), geob_mesh_n_nonmanifold_vertices(m), seconds,
           seconds / march, march);
    geob_fill_free(fill);
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void bench_case(const char *dir, const char *name)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s/incomplete.ply", dir, name);
    geob_mesh *scan = NULL;
    geob_fill *fill = NULL;
    if (geob_mesh_read(path, NULL, &scan) || geob_fill_create(scan, NULL, &fill)) {
        printf("%-18s skipped: %s\n", name, geob_errmsg());
        geob_mesh_free(scan);
        return;
    }
    snprintf(path, sizeof path, "%s/%s/pairs.tsv", dir, name);
    FILE *f = fopen(path, "r");
    const geob_mesh *m = geob_fill_mesh(fill);
    size_t cap = 1 << 17, n = 0, n_detour = 0;
    unsigned *pi = malloc(cap * sizeof *pi), *pj = malloc(cap * sizeof *pj);
    double *truth = malloc(cap * sizeof *truth), *holed = malloc(cap * sizeof *holed);
    double *err = malloc(cap * sizeof *err), *err_detour = malloc(cap * sizeof *err_detour);
    double *err_scan = malloc(cap * sizeof *err_scan);
    double *dist = malloc(geob_mesh_n_verts(m) * sizeof *dist);
    geob_fmm_workspace *ws = NULL;
    char line[1024];
    if (f && fgets(line, sizeof line, f))
        while (n < cap && fgets(line, sizeof line, f))
            n += sscanf(line, "%u %u %lf %lf", &pi[n], &pj[n], &truth[n], &holed[n]) == 4;
    if (f)
        fclose(f);
    geob_fmm_workspace_create(m, &ws);
    unsigned marched = 0xffffffffu;
    for (size_t k = 0; k < n; k++) {
        if (pi[k] != marched)
            geob_fmm_distance(m, (geob_id)(marched = pi[k]), NULL, ws, dist, NULL, NULL);
        err[k] = fabs(dist[pj[k]] / truth[k] - 1);
        if (holed[k] >= 1.05 * truth[k]) {
            err_scan[n_detour] = holed[k] / truth[k] - 1;
            err_detour[n_detour++] = err[k];
        }
    }
    qsort(err, n, sizeof *err, compare_doubles);
    qsort(err_detour, n_detour, sizeof *err_detour, compare_doubles);
    qsort(err_scan, n_detour, sizeof *err_scan, compare_doubles);
    if (n && n_detour)
        printf("%-18s %6zu pairs: median error %.3f %%; %5zu detour>=5%% pairs: %.3f %% "
               "(p90 %.2f %%), the scan's own %.2f %%\n",
               name, n, 100 * err[n / 2], n_detour, 100 * err_detour[n_detour / 2],
               100 * err_detour[n_detour * 9 / 10], 100 * err_scan[n_detour / 2]);
    geob_fmm_workspace_free(ws);
    free(dist);
    free(err_scan);
    free(err_detour);
    free(err);
    free(holed);
    free(truth);
    free(pj);
    free(pi);
    geob_fill_free(fill);
    geob_mesh_free(scan);
}

/* Holes at scale: `n_holes` one-ring holes punched into `mesh` (vertices spread by a
 * stride, their rings apart), filled; the punched mesh written to `out` when given (for
 * the fill peer). */
static void bench_punched(const char *name, const geob_mesh *mesh, size_t n_holes, const char *out)
{
    size_t n = mesh->n_verts;
    uint8_t *inside = calloc(n, 1), *near = calloc(n, 1);
    size_t stride = n / n_holes, made = 0;
    for (size_t v = stride / 2; v < n && made < n_holes; v += stride) {
        bool apart = !near[v];
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1] && apart; i++)
            apart = !near[mesh->nbr[i]];
        if (!apart)
            continue;
        inside[v] = near[v] = 1;
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
            geob_id u = mesh->nbr[i];
            inside[u] = near[u] = 1;
            for (size_t k = mesh->nbr_start[u]; k < mesh->nbr_start[u + 1]; k++)
                near[mesh->nbr[k]] = 1; /* the next hole's ring keeps off this one */
        }
        made++;
    }
    geob_mesh *punched = shape_punch(mesh, inside, NULL);
    free(inside);
    free(near);
    if (!punched) {
        printf("%-32s punching failed\n", name);
        return;
    }
    char label[96];
    snprintf(label, sizeof label, "%s, %zu one-ring holes", name, made);
    bench_mesh(label, punched);
    if (out && geob_mesh_write_ply(punched, out, NULL))
        printf("  could not write %s: %s\n", out, geob_errmsg());
    geob_mesh_free(punched);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared", *punched_out = NULL;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--write-punched") == 0 && a + 1 < argc)
            punched_out = argv[++a];
        else {
            fprintf(stderr, "usage: bench_fill [--shared DIR] [--write-punched PLY]\n");
            return 2;
        }
    }
    geob_fill_options o;
    geob_fill_options_init(&o);
    printf("defaults: fair %d, cotangent %d, fixed_rings %d, density %.4g, max_loop_edges %zu\n",
           o.fair, o.cotangent, o.fixed_rings, o.density, o.max_loop_edges);

    printf("-- open cylinders (two rim loops of n edges)\n");
    const size_t around[] = {300, 1000, 2000};
    for (size_t i = 0; i < sizeof around / sizeof *around; i++) {
        /* square cells: the disk patch has about (n / pi)^2 vertices */
        geob_mesh *cylinder =
            shape_cylinder(around[i], 8, 1.0, 7 * 2 * SHAPE_PI / (double)around[i]);
        char name[64];
        snprintf(name, sizeof name, "cylinder, loops of %zu", around[i]);
        bench_mesh(name, cylinder);
        geob_mesh_free(cylinder);
    }

    printf("-- real scans (%s/data/meshes)\n", shared);
    const char *scans[] = {"stanford_bun000_rangescan.ply", "stanford_bunny_zipper.ply",
                           "stanford_bunny_zipper_res3.ply", "demosthenes_photoscan_lowres.ply"};
    for (size_t i = 0; i < sizeof scans / sizeof *scans; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/data/meshes/%s", shared, scans[i]);
        geob_mesh_options mo;
        geob_mesh_options_init(&mo);
        mo.allow_nonmanifold = 1;
        geob_mesh *scan = NULL;
        if (geob_mesh_read(path, &mo, &scan)) {
            printf("%-32s skipped: %s\n", scans[i], geob_errmsg());
            continue;
        }
        bench_mesh(scans[i], scan);
        geob_mesh_free(scan);
    }

    printf("-- holes at scale: igea subdivided once (%s/data/meshes/igea.ply)\n", shared);
    char igea_path[4096];
    snprintf(igea_path, sizeof igea_path, "%s/data/meshes/igea.ply", shared);
    geob_mesh *igea = NULL;
    if (geob_mesh_read(igea_path, NULL, &igea)) {
        printf("%-32s skipped: %s\n", "igea", geob_errmsg());
    } else {
        geob_mesh *fine = shape_subdivide(igea, NULL);
        if (fine)
            bench_punched("igea subdivided", fine, 1000, punched_out);
        geob_mesh_free(fine);
        geob_mesh_free(igea);
    }

    printf("-- evaluation cases (%s/eval/cases): fast marching on the filled mesh\n", shared);
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/eval/cases", shared);
    const char *cases[] = {"armadillo_scanner", "makehuman_scanner", "spot_balls"};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++)
        bench_case(dir, cases[i]);
    return 0;
}
