/*
 * Farthest point sampling: determinism, every component sampled, the farthest-point
 * property against brute force, radii that never grow, and bad requests.
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"

#include <stdlib.h>

/* Distance of every vertex to its nearest sample, by one full march per sample. */
static void nearest_by_brute_force(const geob_mesh *mesh, const geob_id *samples, size_t k,
                                   double *nearest)
{
    size_t n = geob_mesh_n_verts(mesh);
    double *d = malloc(n * sizeof *d);
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(mesh, &ws);
    for (size_t v = 0; v < n; v++)
        nearest[v] = INFINITY;
    for (size_t s = 0; s < k; s++) {
        geob_fmm_distance(mesh, samples[s], NULL, ws, d, NULL, NULL);
        for (size_t v = 0; v < n; v++)
            nearest[v] = fmin(nearest[v], d[v]);
    }
    geob_fmm_workspace_free(ws);
    free(d);
}

static void test_farthest(void)
{
    printf("-- farthest point sampling on a plane\n");
    geob_mesh *grid = shape_grid(31, 31, 2.385, 2.385, 0.2, 0, 5);
    size_t n = geob_mesh_n_verts(grid);
    geob_id a[40], b[40], c[40];
    double radius[40];
    CHECK_STATUS(geob_sample_farthest(grid, 40, 7, NULL, a, radius), GEOB_OK, NULL);
    geob_sample_farthest(grid, 40, 7, NULL, b, NULL);
    geob_sample_farthest(grid, 40, 8, NULL, c, NULL);
    CHECK(memcmp(a, b, sizeof a) == 0, "the same seed gives the same samples");
    CHECK(memcmp(a, c, sizeof a) != 0, "another seed gives other samples (first %u vs %u)", a[0],
          c[0]);
    CHECK(isinf(radius[0]), "the first sample's radius is inf");
    int grows = 0;
    for (int k = 2; k < 40; k++)
        grows += radius[k] > radius[k - 1] * (1 + 1e-12);
    CHECK(grows == 0, "radii never grow: %.4f, %.4f, ..., %.4f", radius[1], radius[2], radius[39]);

    /* each pick is the farthest vertex from the picks before it, by full marches */
    double *nearest = malloc(n * sizeof *nearest);
    int wrong = 0;
    for (int k = 1; k < 40; k++) {
        nearest_by_brute_force(grid, a, (size_t)k, nearest);
        double far = 0;
        for (size_t v = 0; v < n; v++)
            far = fmax(far, nearest[v]);
        wrong += fabs(nearest[a[k]] - far) > 1e-9 * far || fabs(radius[k] - far) > 1e-9 * far;
    }
    CHECK(wrong == 0, "each of 39 picks is the farthest vertex by full marches (%d wrong)", wrong);
    free(nearest);
    geob_mesh_free(grid);
}

/* A progress callback that counts its reports. */
static int count_reports(void *user, const geob_progress *p)
{
    (void)p;
    ++*(size_t *)user;
    return 0;
}

static void test_components(void)
{
    printf("-- components\n");
    /* two grids side by side, not joined, and a lone vertex */
    geob_mesh *g = shape_grid(6, 6, 1.0, 1.0, 0.0, 1, 1);
    size_t nv = geob_mesh_n_verts(g), nf = geob_mesh_n_faces(g);
    double *xyz = malloc((2 * nv + 1) * 3 * sizeof *xyz);
    geob_id *faces = malloc(2 * nf * 3 * sizeof *faces);
    memcpy(xyz, geob_mesh_coords(g), nv * 3 * sizeof *xyz);
    for (size_t v = 0; v < nv; v++) {
        xyz[3 * (nv + v)] = geob_mesh_coords(g)[3 * v] + 5;
        xyz[3 * (nv + v) + 1] = geob_mesh_coords(g)[3 * v + 1];
        xyz[3 * (nv + v) + 2] = 0;
    }
    xyz[3 * 2 * nv] = 9, xyz[3 * 2 * nv + 1] = 9, xyz[3 * 2 * nv + 2] = 9;
    for (size_t k = 0; k < 3 * nf; k++) {
        faces[k] = geob_mesh_faces(g)[k];
        faces[3 * nf + k] = geob_mesh_faces(g)[k] + (geob_id)nv;
    }
    geob_mesh *two = NULL;
    geob_mesh_create(2 * nv + 1, xyz, 2 * nf, faces, NULL, &two);
    geob_id s[6];
    CHECK_STATUS(geob_sample_farthest(two, 6, 3, NULL, s, NULL), GEOB_OK, NULL);
    int left = 0, right = 0, lone = 0;
    for (int k = 0; k < 6; k++) {
        left += s[k] < nv;
        right += s[k] >= nv && s[k] < 2 * nv;
        lone += s[k] == 2 * nv;
    }
    CHECK(left >= 1 && right >= 1 && lone == 0 && (s[0] < nv) != (s[1] < nv),
          "both components sampled, the second sample in the other one, the lone vertex never "
          "(%d left, %d right)",
          left, right);
    CHECK_STATUS(geob_sample_farthest(two, 1, 3, NULL, s, NULL), GEOB_EINVAL,
                 "n_samples = 1, fewer than the mesh's 2 components (one sample each)");
    CHECK_STATUS(geob_sample_farthest(two, 73, 3, NULL, s, NULL), GEOB_EINVAL,
                 "n_samples = 73, more than the 72 vertices that faces use");
    /* the form refuses the same count before its fill: nothing reported as filled */
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 73;
    fo.progress_interval = 0;
    fo.progress = count_reports;
    size_t reports = 0;
    fo.progress_user = &reports;
    geob_form *form = NULL;
    CHECK_STATUS(geob_form_build(two, &fo, &form), GEOB_EINVAL,
                 "n_samples = 73, more than the 72 vertices that faces use");
    CHECK(form == NULL && reports == 0, "no form, and no stage reported (%zu reports)", reports);
    free(xyz);
    free(faces);
    geob_mesh_free(g);
    geob_mesh_free(two);
}

static void test_cancel_and_alloc(void)
{
    printf("-- cancel, allocation failures\n");
    geob_mesh *grid = shape_grid(41, 41, 1.0, 1.0, 0.0, 1, 1);
    geob_id *s = malloc(200 * sizeof *s);
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.progress = test_stop_at_stage;
    o.progress_user = &(geob_stage){GEOB_STAGE_SAMPLE};
    o.progress_interval = 0; /* a report after every sample, whatever the machine's speed */
    geob_status st = geob_sample_farthest(grid, 200, 1, &o, s, NULL);
    CHECK(st == GEOB_ECANCELED && strstr(geob_errmsg(), "canceled after 1 of 200"),
          "a callback that asks to stop at the first report: %s (%s)", geob_strerror(st),
          geob_errmsg());
    geob_mesh_free(grid);
    free(s);

    geob_mesh *small = shape_grid(9, 9, 1.0, 1.0, 0.1, 0, 2);
    geob_id t[10];
    CHECK_ALLOC_FAILURES("sampling", 100, 2, (void)0,
                         geob_sample_farthest(small, 10, 1, NULL, t, NULL), 1, (void)0);
    geob_mesh_free(small);
}

int main(void)
{
    test_farthest();
    test_components();
    test_cancel_and_alloc();
    return check_report("test_sample");
}
