/*
 * The dissimilarity store: symmetric, zero diagonal, equal to the marches it is made
 * of; weights from the rim counts; infinite across components; the memory limit;
 * bad samples; allocation failures.
 */
#include "check.h"
#include "shapes.h"

#include "core/core.h"

#include <stdlib.h>

static void test_store(void)
{
    printf("-- a store on a holed plane\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    geob_id samples[30];
    CHECK_STATUS(geob_sample_farthest(plane, 30, 4, NULL, samples, NULL), GEOB_OK, NULL);
    geob_dissim *d = NULL;
    CHECK_STATUS(geob_dissim_create(plane, samples, 30, NULL, 0, &d), GEOB_OK, NULL);
    if (!d)
        return;
    const double *delta = geob_dissim_delta(d), *w = geob_dissim_weight(d);
    int asym = 0, diag = 0, range = 0;
    for (int i = 0; i < 30; i++) {
        diag += delta[31 * i] != 0 || w[31 * i] != 0;
        for (int j = 0; j < 30; j++) {
            asym += delta[30 * i + j] != delta[30 * j + i] || w[30 * i + j] != w[30 * j + i];
            range += i != j && (!(delta[30 * i + j] > 0) || w[30 * i + j] < 0 || w[30 * i + j] > 1);
        }
    }
    CHECK(geob_dissim_n(d) == 30 && asym == 0 && diag == 0 && range == 0,
          "symmetric, zero diagonal with weight 0, delta > 0 and w in [0, 1] elsewhere");

    /* each entry: the mean of the marches from both ends, the smaller weight */
    size_t n = geob_mesh_n_verts(plane);
    double *from = malloc(30 * n * sizeof *from);
    uint32_t *m = malloc(30 * n * sizeof *m), *mh = malloc(30 * n * sizeof *mh);
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(plane, &ws);
    for (int i = 0; i < 30; i++)
        geob_fmm_distance(plane, samples[i], NULL, ws, from + i * n, m + i * n, mh + i * n);
    double worst = 0;
    int hugging = 0;
    for (int i = 0; i < 30; i++)
        for (int j = i + 1; j < 30; j++) {
            double want = 0.5 * (from[i * n + samples[j]] + from[j * n + samples[i]]);
            double wi = 1.0 - (double)mh[i * n + samples[j]] / m[i * n + samples[j]];
            double wj = 1.0 - (double)mh[j * n + samples[i]] / m[j * n + samples[i]];
            worst = fmax(worst, fabs(delta[30 * i + j] - want));
            worst = fmax(worst, fabs(w[30 * i + j] - fmin(wi, wj)));
            hugging += w[30 * i + j] < 1;
        }
    CHECK(worst < 1e-15, "entries equal the mean of the two marches, weights the smaller (worst "
          "difference %.2g)", worst);
    CHECK(hugging > 10, "pairs whose path hugs the hole's rim have weight < 1: %d of 435", hugging);
    geob_fmm_workspace_free(ws);
    free(from);
    free(m);
    free(mh);
    geob_dissim_free(d);
    geob_mesh_free(plane);
}

static void test_refusals(void)
{
    printf("-- refusals\n");
    geob_mesh *grid = shape_grid(11, 11, 1.0, 1.0, 0.0, 1, 1);
    geob_id s[4] = {0, 5, 60, 120};
    geob_dissim *d = NULL;
    CHECK(geob_dissim_bytes(4000) == 256000000u, "4000 samples need 256,000,000 bytes");
    CHECK(geob_dissim_bytes(SIZE_MAX / 2) == SIZE_MAX, "overflow gives SIZE_MAX");
    CHECK_STATUS(geob_dissim_create(grid, s, 4, NULL, 100, &d), GEOB_ELIMIT,
                 "4 samples need 0.0 MiB");
    geob_id big[3000];
    for (int i = 0; i < 3000; i++)
        big[i] = (geob_id)(i % 121);
    CHECK_STATUS(geob_dissim_create(grid, big, 3000, NULL, 1000000, &d), GEOB_ELIMIT,
                 "3000 samples need 137.3 MiB");
    geob_id repeat[3] = {4, 9, 4};
    CHECK_STATUS(geob_dissim_create(grid, repeat, 3, NULL, 0, &d), GEOB_EINVAL,
                 "sample 2 repeats vertex 4");
    geob_id out[2] = {4, 121};
    CHECK_STATUS(geob_dissim_create(grid, out, 2, NULL, 0, &d), GEOB_EINVAL,
                 "sample 1 is vertex 121 of 121");
    CHECK(d == NULL, "nothing made");

    size_t k, failures = 0;
    for (k = 1; k < 100; k++) {
        geob_alloc_fail_after(k);
        geob_status st = geob_dissim_create(grid, s, 4, NULL, 0, &d);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        failures += st == GEOB_ENOMEM && d == NULL;
    }
    CHECK(failures == k - 1 && k > 4, "allocations 1..%zu failing each give GEOB_ENOMEM", k - 1);
    geob_dissim_free(d);
    geob_mesh_free(grid);
}

int main(void)
{
    test_store();
    test_refusals();
    return check_report("test_dissim");
}
