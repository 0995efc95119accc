/*
 * The dissimilarity store: delta and w for every pair of samples, from one fast
 * march per sample (fmm_many, all threads, each march stopping once all samples are
 * settled). For a form, the marches run over the whole mesh and also keep, for every
 * vertex, its k nearest samples: a max-heap of k entries per vertex, filled under a
 * lock as each march ends, sorted at the end.
 *
 * Fast marching is not exactly symmetric, so the store is symmetrised: delta(i, j) is
 * the mean of the marches from i and from j, w(i, j) the smaller of their weights
 * (the path that hugged a rim more decides the confidence). The memory is checked
 * against the caller's limit before anything is allocated.
 * Cost: n marches, 16 n^2 bytes.
 */
#include "dissim/dissim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

size_t geob_dissim_bytes(size_t n_samples)
{
    size_t cells, bytes;
    if (!geob_mul_ok(n_samples, n_samples, &cells) || !geob_mul_ok(cells, 2 * sizeof(double), &bytes))
        return SIZE_MAX;
    return bytes;
}

/* Forwards the marches' progress as the dissimilarity stage. */
typedef struct stage_relay {
    geob_progress_fn fn;
    void *user;
} stage_relay;

static int relay_progress(void *user, const geob_progress *p)
{
    const stage_relay *r = user;
    geob_progress q = *p;
    q.stage = GEOB_STAGE_DISSIM;
    return r->fn(r->user, &q);
}

static void format_bytes(char *buf, size_t size, size_t bytes)
{
    if (bytes >= (size_t)1 << 30)
        snprintf(buf, size, "%.2f GiB", (double)bytes / (double)((size_t)1 << 30));
    else
        snprintf(buf, size, "%.1f MiB", (double)bytes / (double)((size_t)1 << 20));
}

/* What the row hook of the marches needs. */
typedef struct knn_fill {
    dissim_knn *knn;
} knn_fill;

/* The heap's order: by delta, ties by sample. A total order, so that the k kept are
 * the same whatever order the marches end in (threads): forms are reproducible. */
static bool knn_before(dissim_neighbor a, dissim_neighbor b)
{
    return a.delta < b.delta || (a.delta == b.delta && a.sample < b.sample);
}

/* Sift a vertex's heap (max-heap in knn_before's order) after its top was replaced. */
static void knn_sift_down(dissim_neighbor *h, int n, int i)
{
    dissim_neighbor x = h[i];
    for (;;) {
        int c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && knn_before(h[c], h[c + 1]))
            c++;
        if (!knn_before(x, h[c]))
            break;
        h[i] = h[c];
        i = c;
    }
    h[i] = x;
}

static void knn_add(dissim_knn *knn, size_t v, dissim_neighbor e)
{
    dissim_neighbor *h = knn->nb + v * (size_t)knn->k;
    int n = knn->count[v];
    if (n < knn->k) {
        int i = n;
        while (i > 0 && knn_before(h[(i - 1) / 2], e)) {
            h[i] = h[(i - 1) / 2];
            i = (i - 1) / 2;
        }
        h[i] = e;
        knn->count[v] = (uint8_t)(n + 1);
    } else if (knn_before(e, h[0])) {
        h[0] = e;
        knn_sift_down(h, n, 0);
    }
}

static void collect_neighbors(void *user, size_t row, const geob_fmm_workspace *ws)
{
    dissim_knn *knn = ((knn_fill *)user)->knn;
#pragma omp critical(geob_dissim_knn)
    for (size_t i = 0; i < ws->n_settled; i++) {
        geob_id v = ws->settled[i];
        const fmm_node *n = &ws->node[v];
        float w = n->n_edges ? (float)(1.0 - (double)n->n_rim / (double)n->n_edges) : 1.0f;
        knn_add(knn, v, (dissim_neighbor){n->dist, w, (uint32_t)row});
    }
}

static int compare_neighbors(const void *pa, const void *pb)
{
    const dissim_neighbor *a = pa, *b = pb;
    if (a->delta != b->delta)
        return a->delta < b->delta ? -1 : 1;
    return a->sample < b->sample ? -1 : a->sample > b->sample;
}

void dissim_knn_release(dissim_knn *knn)
{
    geob_free(knn->nb);
    geob_free(knn->count);
    memset(knn, 0, sizeof *knn);
}

static geob_status create_store(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                const geob_fmm_options *options, size_t memory_limit, int knn_k,
                                geob_dissim **out, dissim_knn *knn)
{
    geob_status st = GEOB_OK;
    geob_dissim *d = NULL;
    uint8_t *is_sample = NULL;
    geob_fmm_options o;
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_dissim_create: dissim (the output) is NULL");
    *out = NULL;
    if (!mesh || (n_samples && !samples))
        return geob_fail(GEOB_EINVAL, "geob_dissim_create: %s is NULL", mesh ? "samples" : "mesh");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "dissim")))
        return st;
    if (n_samples < 2)
        return geob_fail(GEOB_EINVAL, "dissim: n_samples = %zu; at least 2", n_samples);

    size_t limit = memory_limit ? memory_limit : geob_physical_memory() / 2;
    size_t bytes = geob_dissim_bytes(n_samples), knn_bytes = 0;
    if (knn && (!geob_mul_ok(mesh->n_verts, (size_t)knn_k * (sizeof(dissim_neighbor) + 1),
                             &knn_bytes) || !geob_add_ok(bytes, knn_bytes, &bytes)))
        bytes = SIZE_MAX;
    if (bytes == SIZE_MAX || (limit && bytes > limit)) {
        char need[32], have[32];
        format_bytes(need, sizeof need, bytes);
        format_bytes(have, sizeof have, limit);
        return geob_fail(GEOB_ELIMIT, "dissim: %zu samples need %s (two %zu x %zu matrices of "
                         "doubles%s), over the limit of %s", n_samples, need, n_samples, n_samples,
                         knn ? ", and the nearest samples of every vertex" : "", have);
    }
    if (!(is_sample = geob_calloc(mesh->n_verts + 1, 1))) {
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory to check the samples");
        goto done;
    }
    for (size_t i = 0; i < n_samples; i++) {
        if (samples[i] >= mesh->n_verts) {
            st = geob_fail(GEOB_EINVAL, "dissim: sample %zu is vertex %u of %zu", i, samples[i],
                           mesh->n_verts);
            goto done;
        }
        if (is_sample[samples[i]]) {
            st = geob_fail(GEOB_EINVAL, "dissim: sample %zu repeats vertex %u", i, samples[i]);
            goto done;
        }
        is_sample[samples[i]] = 1;
    }
    size_t matrix = geob_dissim_bytes(n_samples) / 2;
    if (!(d = geob_calloc(1, sizeof *d)) || !(d->delta = geob_malloc(matrix)) ||
        !(d->weight = geob_malloc(matrix))) {
        char need[32];
        format_bytes(need, sizeof need, bytes);
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory for %zu samples (%s)", n_samples, need);
        goto done;
    }
    d->n = n_samples;
    knn_fill fill = {knn};
    if (knn) {
        memset(knn, 0, sizeof *knn);
        knn->n_verts = mesh->n_verts;
        knn->k = knn_k;
        if (!(knn->nb = geob_alloc_array(mesh->n_verts + 1, (size_t)knn_k * sizeof *knn->nb)) ||
            !(knn->count = geob_calloc(mesh->n_verts + 1, 1))) {
            st = geob_fail(GEOB_ENOMEM, "dissim: no memory for the nearest samples of %zu "
                           "vertices", mesh->n_verts);
            goto done;
        }
    }

    stage_relay relay = {o.progress, o.progress_user};
    if (o.progress) {
        o.progress = relay_progress;
        o.progress_user = &relay;
    }
    o.stop_at_targets = knn == NULL; /* the neighbours need whole marches */
    if ((st = fmm_many(mesh, samples, n_samples, samples, n_samples, &o, d->delta, n_samples,
                       d->weight, n_samples, knn ? collect_neighbors : NULL, &fill)))
        goto done;

    size_t n = n_samples;
    for (size_t i = 0; i < n; i++) {
        d->delta[i * n + i] = 0.0;
        d->weight[i * n + i] = 0.0;
        for (size_t j = i + 1; j < n; j++) {
            double *dij = &d->delta[i * n + j], *dji = &d->delta[j * n + i];
            double *wij = &d->weight[i * n + j], *wji = &d->weight[j * n + i];
            double mean = isfinite(*dij) && isfinite(*dji) ? 0.5 * (*dij + *dji) : INFINITY;
            double w = isfinite(mean) ? fmin(*wij, *wji) : 0.0;
            *dij = *dji = mean;
            *wij = *wji = w;
        }
    }
    for (size_t v = 0; knn && v < knn->n_verts; v++)
        qsort(knn->nb + v * (size_t)knn->k, knn->count[v], sizeof *knn->nb, compare_neighbors);
    *out = d;
    d = NULL;
done:
    if (st && knn)
        dissim_knn_release(knn);
    geob_free(is_sample);
    geob_dissim_free(d);
    return st;
}

geob_status geob_dissim_create(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                               const geob_fmm_options *options, size_t memory_limit,
                               geob_dissim **out)
{
    return create_store(mesh, samples, n_samples, options, memory_limit, 0, out, NULL);
}

geob_status dissim_create_with_knn(const geob_mesh *mesh, const geob_id *samples,
                                   size_t n_samples, const geob_fmm_options *options,
                                   size_t memory_limit, int k, geob_dissim **out,
                                   dissim_knn *knn)
{
    if (k < 1 || k > 255)
        return geob_fail(GEOB_EINVAL, "dissim: %d nearest samples; 1..255", k);
    return create_store(mesh, samples, n_samples, options, memory_limit, k, out, knn);
}

void geob_dissim_free(geob_dissim *d)
{
    if (!d)
        return;
    geob_free(d->delta);
    geob_free(d->weight);
    geob_free(d);
}

size_t geob_dissim_n(const geob_dissim *d) { return d->n; }
const double *geob_dissim_delta(const geob_dissim *d) { return d->delta; }
const double *geob_dissim_weight(const geob_dissim *d) { return d->weight; }
