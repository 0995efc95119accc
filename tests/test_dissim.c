/*
 * The dissimilarity store: symmetric, zero diagonal, equal to the marches it is made
 * of (where a march stopped early, the other one); weights from the rim counts; infinite
 * across components; every vertex's nearest samples those of whole marches; the memory limit;
 * bad samples; allocation failures. With exact geodesics: the entries equal exact
 * runs, the weights the exact paths' counts, every vertex's nearest samples those of
 * the exact distances with their paths' weights.
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"
#include "dissim/dissim.h"

#include <stdlib.h>
#include <string.h>

/* Whole runs from each of the ns samples, by fast marching with `o` (NULL: defaults) or
 * exact: ns rows of n_verts distances in *from, their paths' edge counts in *m and rim
 * edge counts in *mh (free all three). */
static void whole_runs(const geob_mesh *mesh, const geob_id *samples, int ns,
                       const geob_fmm_options *o, int exact, double **from, uint32_t **m,
                       uint32_t **mh)
{
    size_t n = geob_mesh_n_verts(mesh);
    *from = malloc((size_t)ns * n * sizeof **from);
    *m = malloc((size_t)ns * n * sizeof **m);
    *mh = malloc((size_t)ns * n * sizeof **mh);
    geob_fmm_workspace *fws = NULL;
    geob_exact_workspace *ews = NULL;
    if (exact)
        geob_exact_workspace_create(mesh, &ews);
    else
        geob_fmm_workspace_create(mesh, &fws);
    for (int i = 0; i < ns; i++) {
        size_t row = (size_t)i * n;
        test_distance(mesh, samples[i], exact, o, fws, ews, *from + row, *m + row, *mh + row);
    }
    geob_exact_workspace_free(ews);
    geob_fmm_workspace_free(fws);
}

/* How the store's entries compare with whole marches from every sample: each should
 * be the mean of the marches from both ends with the smaller weight, or, where one
 * march stopped before the other sample, the other march's. Returns the worst
 * difference; *one_sided: the entries from one march, *hugging: weights below 1. */
static double store_against_marches(const geob_mesh *mesh, const geob_id *samples, int ns,
                                    const geob_fmm_options *o, const geob_dissim *d, int *one_sided,
                                    int *hugging)
{
    const double *delta = geob_dissim_delta(d), *w = geob_dissim_weight(d);
    size_t n = geob_mesh_n_verts(mesh);
    double *from;
    uint32_t *m, *mh;
    whole_runs(mesh, samples, ns, o, 0, &from, &m, &mh);
    double worst = 0;
    *one_sided = *hugging = 0;
    for (int i = 0; i < ns; i++)
        for (int j = i + 1; j < ns; j++) {
            double dij = from[i * n + samples[j]], dji = from[j * n + samples[i]];
            double got = delta[ns * i + j], got_w = w[ns * i + j];
            if (isinf(dij) && isinf(dji)) { /* beyond a stop radius both ways */
                worst = fmax(worst, isinf(got) && got_w == 0 ? 0.0 : INFINITY);
                continue;
            }
            double wi = 1.0 - (double)mh[i * n + samples[j]] / m[i * n + samples[j]];
            double wj = 1.0 - (double)mh[j * n + samples[i]] / m[j * n + samples[i]];
            double as_mean = fmax(fabs(got - 0.5 * (dij + dji)), fabs(got_w - fmin(wi, wj)));
            double as_i = fmax(fabs(got - dij), fabs(got_w - wi));
            double as_j = fmax(fabs(got - dji), fabs(got_w - wj));
            worst = fmax(worst, fmin(as_mean, fmin(as_i, as_j)));
            *one_sided += as_mean > 1e-15;
            *hugging += got_w < 1;
        }
    free(from);
    free(m);
    free(mh);
    return worst;
}

/* The holed plane the stores are tested on, and its first n farthest samples (seed 4):
 * its hole makes paths that hug the rim. */
static geob_mesh *sampled_holed_plane(int n, geob_id *samples)
{
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    CHECK_STATUS(geob_sample_farthest(plane, (size_t)n, 4, NULL, samples, NULL), GEOB_OK, NULL);
    return plane;
}

static void test_store(void)
{
    printf("-- a store on a holed plane\n");
    geob_id samples[30];
    geob_mesh *plane = sampled_holed_plane(30, samples);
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
    int one_sided, hugging;
    double worst = store_against_marches(plane, samples, 30, NULL, d, &one_sided, &hugging);
    CHECK(worst < 1e-15 && one_sided > 30,
          "entries equal the mean of the two marches with the "
          "smaller weight, or one march's (worst difference %.2g); %d of 435 from one march",
          worst, one_sided);
    CHECK(hugging > 10, "pairs whose path hugs the hole's rim have weight < 1: %d of 435", hugging);
    geob_dissim_free(d);
    geob_mesh_free(plane);

    /* 200 samples on a long strip: 12 foci, and 188 rows in corridors */
    printf("-- a store on a strip\n");
    geob_mesh *strip = shape_grid(161, 21, 8.0, 1.0, 0.2, 0, 3);
    geob_id many[200];
    geob_sample_farthest(strip, 200, 4, NULL, many, NULL);
    CHECK_STATUS(geob_dissim_create(strip, many, 200, NULL, 0, &d), GEOB_OK, NULL);
    worst = d ? store_against_marches(strip, many, 200, NULL, d, &one_sided, &hugging) : 1.0;
    CHECK(worst < 1e-15, "entries as whole marches give them (worst difference %.2g)", worst);
    geob_dissim_free(d);
    /* a stop radius: the pairs beyond it infinite with weight 0, the others as before */
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fo.stop_radius = 3.0;
    d = NULL;
    CHECK_STATUS(geob_dissim_create(strip, many, 200, &fo, 0, &d), GEOB_OK, NULL);
    worst = d ? store_against_marches(strip, many, 200, &fo, d, &one_sided, &hugging) : 1.0;
    CHECK(worst < 1e-15,
          "stop radius 3 of 8: entries as marches stopped there give them "
          "(worst difference %.2g)",
          worst);
    geob_dissim_free(d);
    /* corridors too short for their targets: those rows are marched again, whole */
    d = NULL;
    CHECK_STATUS(dissim_create_with_margin(strip, many, 200, NULL,
                                           &(dissim_margin){.slack = -0.3, .edges = 0.0}, &d),
                 GEOB_OK, NULL);
    worst = d ? store_against_marches(strip, many, 200, NULL, d, &one_sided, &hugging) : 1.0;
    CHECK(worst < 1e-15, "with ellipses 30 %% short, the same (worst difference %.2g)", worst);
    geob_dissim_free(d);
    geob_mesh_free(strip);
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
                 "3000 samples need 137.4 MiB");
    geob_id repeat[3] = {4, 9, 4};
    CHECK_STATUS(geob_dissim_create(grid, repeat, 3, NULL, 0, &d), GEOB_EINVAL,
                 "sample 2 repeats vertex 4");
    geob_id out[2] = {4, 121};
    CHECK_STATUS(geob_dissim_create(grid, out, 2, NULL, 0, &d), GEOB_EINVAL,
                 "sample 1 is vertex 121 of 121");
    CHECK(d == NULL, "nothing made");

    CHECK_ALLOC_FAILURES("the store", 100, 4, d = NULL, geob_dissim_create(grid, s, 4, NULL, 0, &d),
                         d == NULL, (void)0);
    geob_dissim_free(d);
    geob_mesh_free(grid);
}

/* The k nearest samples of vertex v from the exact rows: by distance, ties by sample. */
static int nearer(const double *dist, size_t n, const geob_id *samples, int a, int b, size_t v)
{
    double da = dist[(size_t)a * n + v], db = dist[(size_t)b * n + v];
    (void)samples;
    return da < db || (da == db && a < b);
}

typedef struct cancel_state {
    int calls, wrong_stage;
    int cancel_at; /* the call that cancels (cancel_on_call) */
} cancel_state;

static int cancel_at_once(void *user, const geob_progress *p)
{
    cancel_state *c = user;
    c->calls++;
    c->wrong_stage += p->stage != GEOB_STAGE_DISSIM;
    return 1;
}

static int cancel_on_call(void *user, const geob_progress *p)
{
    cancel_state *c = user;
    c->wrong_stage += p->stage != GEOB_STAGE_DISSIM;
    return ++c->calls >= c->cancel_at;
}

/* Vertices whose counts differ plus entries that differ between two neighbour sets. */
static size_t knn_entries_differing(const dissim_knn *x, const dissim_knn *y)
{
    size_t differ = 0;
    for (size_t v = 0; v < x->n_verts; v++) {
        differ += x->count[v] != y->count[v];
        for (int r = 0; r < x->count[v] && r < y->count[v]; r++) {
            const dissim_neighbor *a = &x->nb[v * (size_t)x->k + (size_t)r];
            const dissim_neighbor *b = &y->nb[v * (size_t)y->k + (size_t)r];
            differ += a->delta != b->delta || a->weight != b->weight || a->sample != b->sample;
        }
    }
    return differ;
}

/* The store and the nearest samples built again with fo, on one thread: the bytes of d
 * and knn, which two threads built. */
static void check_one_thread_same(const geob_mesh *plane, const geob_id *samples, int n, int k,
                                  const geob_fmm_options *fo, geob_geodesics geodesics,
                                  const geob_dissim *d, const dissim_knn *knn)
{
    geob_dissim *d1 = NULL;
    dissim_knn knn1;
    dissim_create_with_knn(plane, samples, (size_t)n, fo, geodesics, 0, k, &d1, &knn1);
    size_t differ = d1 ? knn_entries_differing(knn, &knn1) : 0;
    size_t bytes = (size_t)n * (size_t)n * sizeof(double);
    CHECK(d1 && memcmp(geob_dissim_delta(d1), geob_dissim_delta(d), bytes) == 0 &&
              memcmp(geob_dissim_weight(d1), geob_dissim_weight(d), bytes) == 0 && differ == 0,
          "1 thread gives the same store and nearest samples as 2 (%zu nearest samples differ)",
          differ);
    dissim_knn_release(&knn1);
    geob_dissim_free(d1);
}

/* The fast-marching and exact tests below share this: every vertex not a sample gets
 * its K nearest samples by `from` (N rows of n), nearest first, with the weights of
 * their paths (counts m, mh). Returns the number of entries that differ; *checked: the
 * vertices looked at. */
static size_t knn_differences(const dissim_knn *knn, const double *from, const uint32_t *m,
                              const uint32_t *mh, size_t n, const geob_id *samples, int N, int K,
                              size_t *checked, size_t *weight_below_1, size_t *wrong_w)
{
    uint8_t *is_sample = calloc(n, 1);
    for (int i = 0; i < N; i++)
        is_sample[samples[i]] = 1;
    size_t wrong_set = 0;
    *checked = *weight_below_1 = *wrong_w = 0;
    for (size_t v = 0; v < n; v++) {
        if (is_sample[v] || !isfinite(from[v]))
            continue;
        int best[64];
        for (int r = 0; r < K; r++) {
            int pick = -1;
            for (int i = 0; i < N; i++) {
                int used = 0;
                for (int q = 0; q < r; q++)
                    used |= best[q] == i;
                if (!used && (pick < 0 || nearer(from, n, samples, i, pick, v)))
                    pick = i;
            }
            best[r] = pick;
        }
        (*checked)++;
        wrong_set += knn->count[v] != K;
        for (int r = 0; r < K && r < knn->count[v]; r++) {
            const dissim_neighbor *e = &knn->nb[v * (size_t)K + (size_t)r];
            size_t i = (size_t)best[r];
            float want_w = (float)(m[i * n + v] ? 1.0 - (double)mh[i * n + v] / m[i * n + v] : 1.0);
            wrong_set += e->sample != i || e->delta != from[i * n + v];
            *wrong_w += e->weight != want_w;
            *weight_below_1 += e->weight < 1;
        }
    }
    free(is_sample);
    return wrong_set;
}

/* Fast-marching store for a form: the marches stop once past the samples after theirs
 * in the order and the nearest-sample radius, and still give every vertex the nearest
 * samples that whole marches give. */
static void test_fmm_knn(void)
{
    printf("-- fast marching: a store and every vertex's nearest samples on a holed plane\n");
    enum { N = 30, K = 6 };
    geob_id samples[N];
    geob_mesh *plane = sampled_holed_plane(N, samples);
    size_t n = geob_mesh_n_verts(plane);
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fo.n_threads = 2;
    geob_dissim *d = NULL, *plain = NULL;
    dissim_knn knn;
    CHECK_STATUS(dissim_create_with_knn(plane, samples, N, &fo, GEOB_GEODESICS_FMM, 0, K, &d, &knn),
                 GEOB_OK, NULL);
    CHECK_STATUS(geob_dissim_create(plane, samples, N, &fo, 0, &plain), GEOB_OK, NULL);
    if (!d || !plain)
        return;
    double *from;
    uint32_t *m, *mh;
    whole_runs(plane, samples, N, NULL, 0, &from, &m, &mh);
    size_t checked, below_1, wrong_w;
    size_t wrong_set =
        knn_differences(&knn, from, m, mh, n, samples, N, K, &checked, &below_1, &wrong_w);
    CHECK(checked == n - N - 9 * 9 && wrong_set == 0 && wrong_w == 0 && below_1 > 50,
          "%zu vertices: the %d nearest samples of whole marches, nearest first, with their "
          "paths' weights (%zu samples and %zu weights differ; %zu weights below 1)",
          checked, K, wrong_set, wrong_w, below_1);
    /* the marches go on to the nearest-sample radius, so more entries have both ends than
     * in the store alone (test_store checks what each entry is) */
    size_t one_sided = 0, plain_one_sided = 0;
    const double *delta = geob_dissim_delta(d);
    for (int i = 0; i < N; i++)
        for (int j = i + 1; j < N; j++) {
            double mean = 0.5 * (from[i * n + samples[j]] + from[j * n + samples[i]]);
            one_sided += fabs(delta[N * i + j] - mean) > 1e-15;
            plain_one_sided += fabs(geob_dissim_delta(plain)[N * i + j] - mean) > 1e-15;
        }
    CHECK(one_sided > 30 && plain_one_sided > one_sided,
          "%zu of %d entries from one march (%zu "
          "in the store alone)",
          one_sided, N * (N - 1) / 2, plain_one_sided);

    /* one thread: the same bytes */
    fo.n_threads = 1;
    check_one_thread_same(plane, samples, N, K, &fo, GEOB_GEODESICS_FMM, d, &knn);
    free(from);
    free(m);
    free(mh);
    dissim_knn_release(&knn);
    geob_dissim_free(d);
    geob_dissim_free(plain);

    /* allocation failures: GEOB_ENOMEM, nothing leaked (ASan); a cancel in any pass */
    geob_mesh *grid = shape_holed_plane(12, 1.0, 0.3);
    geob_id s12[12];
    geob_sample_farthest(grid, 12, 4, NULL, s12, NULL);
    CHECK_ALLOC_FAILURES("fmm store with nearest samples", 300, 10, d = NULL,
                         dissim_create_with_knn(grid, s12, 12, &fo, GEOB_GEODESICS_FMM, 0, 3, &d,
                                                &knn),
                         d == NULL, (void)0);
    dissim_knn_release(&knn);
    geob_dissim_free(d);
    geob_mesh_free(grid);
    /* a report after every march (progress_interval 0), whatever the machine's speed */
    geob_mesh *big = shape_holed_plane(60, 2.0, 0.5);
    geob_sample_farthest(big, N, 4, NULL, samples, NULL);
    size_t canceled = 0, named = 0;
    for (int at = 1; at <= 3; at++) {
        cancel_state cs = {0, 0, at};
        fo.progress = cancel_on_call;
        fo.progress_user = &cs;
        fo.progress_interval = 0;
        d = NULL;
        geob_status st =
            dissim_create_with_knn(big, samples, N, &fo, GEOB_GEODESICS_FMM, 0, K, &d, &knn);
        canceled += st == GEOB_ECANCELED && d == NULL && cs.wrong_stage == 0;
        named += strstr(geob_errmsg(), "canceled after") != NULL &&
                 strstr(geob_errmsg(), "of 30 marches") != NULL && cs.calls == at;
    }
    fo.progress = NULL;
    fo.progress_interval = 0.05;
    CHECK(canceled == 3 && named == 3,
          "canceled at the 1st, 2nd or 3rd report: GEOB_ECANCELED, "
          "nothing made, \"canceled after M of 30 marches\", no report after the cancel");
    geob_mesh_free(big);
    geob_mesh_free(plane);
}

/* Two grids apart: entries across them are infinite with weight 0; within each, the
 * geodesics (both kinds). */
static void test_two_components(void)
{
    printf("-- two components\n");
    geob_mesh *grid = shape_grid(15, 15, 1.0, 1.0, 0.1, 7, 1);
    size_t nv = geob_mesh_n_verts(grid), nf = geob_mesh_n_faces(grid);
    double *xyz = malloc(2 * nv * 3 * sizeof *xyz);
    geob_id *faces = malloc(2 * nf * 3 * sizeof *faces);
    for (size_t i = 0; i < 3 * nv; i++) {
        xyz[i] = geob_mesh_coords(grid)[i];
        xyz[3 * nv + i] = xyz[i] + (i % 3 == 2 ? 5.0 : 0.0);
    }
    for (size_t i = 0; i < 3 * nf; i++) {
        faces[i] = geob_mesh_faces(grid)[i];
        faces[3 * nf + i] = faces[i] + (geob_id)nv;
    }
    geob_mesh *two = NULL;
    geob_mesh_create(2 * nv, xyz, 2 * nf, faces, NULL, &two);
    enum { N = 24 };
    geob_id samples[N];
    geob_sample_farthest(two, N, 3, NULL, samples, NULL);
    geob_fmm_workspace *fws = NULL;
    geob_exact_workspace *ews = NULL;
    geob_fmm_workspace_create(two, &fws);
    geob_exact_workspace_create(two, &ews);
    double *from = malloc(2 * nv * sizeof *from);
    for (int exact = 0; exact < 2; exact++) {
        geob_dissim *d = NULL;
        dissim_knn knn;
        CHECK_STATUS(dissim_create_with_knn(two, samples, N, NULL,
                                            exact ? GEOB_GEODESICS_EXACT : GEOB_GEODESICS_FMM, 0, 4,
                                            &d, &knn),
                     GEOB_OK, NULL);
        if (!d)
            continue;
        size_t wrong = 0, n_across = 0;
        for (int i = 0; i < N; i++) {
            test_distance(two, samples[i], exact, NULL, fws, ews, from, NULL, NULL);
            for (int j = 0; j < N; j++) {
                double got = geob_dissim_delta(d)[N * i + j];
                double gw = geob_dissim_weight(d)[N * i + j];
                bool across = (samples[i] < nv) != (samples[j] < nv);
                n_across += across;
                if (across) /* else the march's, within its asymmetry (exact: rounding) */
                    wrong += !(isinf(got) && gw == 0);
                else
                    wrong += !(fabs(got - from[samples[j]]) <= (exact ? 1e-12 : 1e-3) * got);
            }
        }
        CHECK(n_across > 100 && wrong == 0,
              "%s: %zu entries across the components infinite "
              "with weight 0, the others the geodesics (%zu wrong)",
              exact ? "exact" : "fmm", n_across, wrong);
        dissim_knn_release(&knn);
        geob_dissim_free(d);
    }
    free(from);
    free(xyz);
    free(faces);
    geob_fmm_workspace_free(fws);
    geob_exact_workspace_free(ews);
    geob_mesh_free(two);
    geob_mesh_free(grid);
}

static void test_exact_store(void)
{
    printf("-- exact geodesics: a store and every vertex's nearest samples on a holed plane\n");
    enum { N = 30, K = 6 };
    geob_id samples[N];
    geob_mesh *plane = sampled_holed_plane(N, samples);
    size_t n = geob_mesh_n_verts(plane);
    geob_dissim *d = NULL;
    dissim_knn knn;
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fo.n_threads = 2;
    CHECK_STATUS(dissim_create_with_knn(plane, samples, N, &fo, GEOB_GEODESICS_EXACT, 0, K, &d,
                                        &knn),
                 GEOB_OK, NULL);
    if (!d)
        return;
    const double *delta = geob_dissim_delta(d), *w = geob_dissim_weight(d);

    /* the reference: one exact run per sample, every vertex's counts */
    double *from;
    uint32_t *m, *mh;
    whole_runs(plane, samples, N, NULL, 1, &from, &m, &mh);
    double worst = 0, worst_w = 0;
    int hugging = 0, asym = 0;
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            asym += delta[N * i + j] != delta[N * j + i] || w[N * i + j] != w[N * j + i];
            if (i == j)
                continue;
            double want = from[i * n + samples[j]];
            worst = fmax(worst, fabs(delta[N * i + j] - want) / want);
            double wi = 1.0 - (double)mh[i * n + samples[j]] / m[i * n + samples[j]];
            double wj = 1.0 - (double)mh[j * n + samples[i]] / m[j * n + samples[i]];
            worst_w = fmax(worst_w, fabs(w[N * i + j] - fmin(wi, wj)));
            hugging += i < j && w[N * i + j] < 1;
        }
    CHECK(worst <= 1e-12 && asym == 0,
          "entries equal the exact distances (worst relative "
          "difference %.2g, <= 1e-12), symmetric",
          worst);
    CHECK(worst_w == 0 && hugging > 10,
          "weights 1 - m_h/m of the exact paths, the smaller of "
          "the two (worst difference %.2g); %d of %d pairs hug the rim (w < 1)",
          worst_w, hugging, N * (N - 1) / 2);

    /* every vertex not a sample: its K nearest by the exact distances, in order, with the
     * weights of their exact paths (traced for these only) */
    size_t checked, weight_below_1, wrong_w;
    size_t wrong_set =
        knn_differences(&knn, from, m, mh, n, samples, N, K, &checked, &weight_below_1, &wrong_w);
    CHECK(checked == n - N - 9 * 9 && wrong_set == 0,
          "%zu vertices: the %d nearest samples by "
          "the exact distances, nearest first (%zu differ)",
          checked, K, wrong_set);
    CHECK(wrong_w == 0 && weight_below_1 > 50,
          "their weights are the exact paths' 1 - m_h/m "
          "(%zu differ; %zu below 1)",
          wrong_w, weight_below_1);

    /* the same store with one thread; and fmm, then a bad kind, named */
    fo.n_threads = 1;
    check_one_thread_same(plane, samples, N, K, &fo, GEOB_GEODESICS_EXACT, d, &knn);
    geob_dissim *bad = NULL;
    dissim_knn knn_bad;
    CHECK_STATUS(dissim_create_with_knn(plane, samples, N, &fo, (geob_geodesics)7, 0, K, &bad,
                                        &knn_bad),
                 GEOB_EINVAL, "geodesics = 7");
    free(from);
    free(m);
    free(mh);
    dissim_knn_release(&knn);
    geob_dissim_free(d);

    /* allocation failures: GEOB_ENOMEM, nothing leaked (ASan) */
    geob_mesh *grid = shape_holed_plane(12, 1.0, 0.3);
    geob_id s4[4] = {0, 20, 60, 100};
    size_t k, failures = 0, in_rows = 0;
    for (k = 1; k < 200; k++) {
        geob_alloc_fail_after(k);
        geob_status st =
            dissim_create_with_knn(grid, s4, 4, &fo, GEOB_GEODESICS_EXACT, 0, 3, &d, &knn);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        failures += st == GEOB_ENOMEM && d == NULL;
        in_rows += strstr(geob_errmsg(), "no memory for the exact geodesics from sample") != NULL;
    }
    CHECK(failures == k - 1 && k > 6 && in_rows > 0,
          "exact store: allocations 1..%zu failing "
          "each give GEOB_ENOMEM; %zu in a row, named with its sample and vertex",
          k - 1, in_rows);
    dissim_knn_release(&knn);
    geob_dissim_free(d);
    geob_mesh_free(grid);

    /* cancel from the progress callback, on the calling thread, stage dissim */
    geob_mesh *big = shape_holed_plane(80, 2.0, 0.5);
    geob_id s60[60];
    geob_sample_farthest(big, 60, 4, NULL, s60, NULL);
    cancel_state cs = {0, 0, 1};
    fo.progress = cancel_at_once;
    fo.progress_user = &cs;
    fo.progress_interval = 0;
    d = NULL;
    CHECK_STATUS(dissim_create_with_knn(big, s60, 60, &fo, GEOB_GEODESICS_EXACT, 0, 8, &d, &knn),
                 GEOB_ECANCELED, "canceled after");
    CHECK(d == NULL && cs.calls == 1 && cs.wrong_stage == 0, "nothing made; the callback was "
                                                             "called once, with GEOB_STAGE_DISSIM");
    geob_mesh_free(big);
    geob_mesh_free(plane);
}

int main(void)
{
    test_store();
    test_refusals();
    test_exact_store();
    test_fmm_knn();
    test_two_components();
    return check_report("test_dissim");
}
