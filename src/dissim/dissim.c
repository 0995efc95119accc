/*
 * The dissimilarity store: delta and w for every pair of samples, from one fast
 * march per sample (fmm_many, all threads, each march stopping once all samples are
 * settled). For a form, the marches run over the whole mesh and also keep, for every
 * vertex, its k nearest samples: a max-heap of k entries per vertex, filled under a
 * lock as each march ends with only the vertices the march comes nearer to than their
 * k-th so far (read from its settled list, nearest first, without the lock), sorted at
 * the end. The store and the neighbours are those of offering every vertex.
 *
 * Fast marching is not exactly symmetric, so the store is symmetrised: delta(i, j) is
 * the mean of the marches from i and from j, w(i, j) the smaller of their weights
 * (the path that hugged a rim more decides the confidence). The memory is checked
 * against the caller's limit before anything is allocated.
 *
 * With exact geodesics (forms built with GEOB_GEODESICS_EXACT) each row is one exact
 * run (exact.h) on threads like fmm_many, and the weights come from the exact paths'
 * counts, traced only where needed: to the other samples, and to the vertices whose
 * nearest samples the row's sample would join at that moment (exact_row): on
 * makehuman_scanner, 500 samples, 78 CPU seconds against 106 for tracing every vertex,
 * the same form byte for byte (docs/exact.md). Symmetrising leaves the
 * distances as they are (both ends agree to rounding) and keeps the smaller weight.
 * Cost: n marches (or exact runs), 16 n^2 bytes, and with exact runs one workspace
 * per thread (the windows of one run: 20-45 per vertex on scans, 56 bytes each).
 */
#include "dissim/dissim.h"

#include "exact/exact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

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

/* What the row hook of the marches needs. reach[v] is the distance of v's k-th
 * nearest sample so far (INFINITY until it has k): it only decreases, so a value read
 * while another thread lowers it is never below the true one, and a vertex farther
 * than it can be passed over without the lock. Most are: on a march over the whole
 * mesh only a few vertices in a hundred take the sample, and reach is 8 bytes a vertex
 * where the heaps are k * 16. The settled list is in the march's order, nearest
 * first, so a row stops reading it beyond its component's largest reach (with a
 * margin for the vertices a later corner lowered after they were listed: such a gain
 * is second order, far below the margin). */
typedef struct knn_fill {
    dissim_knn *knn;
    const geob_mesh *mesh;
    double *reach;        /* n_verts; 0 for vertices no face uses (never settled) */
    double *comp_reach;   /* n_components: the largest reach in each; as many aside */
    size_t rows_since;    /* rows since comp_reach was refreshed */
    geob_id **candidate;  /* per thread, n_verts: places in the settled list reach lets through */
    int n_lanes;
} knn_fill;

#define KNN_READ_MARGIN 1.25
enum { KNN_REFRESH_ROWS = 8 };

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

/* The largest reach of every component, gathered aside and then written, so that a
 * row reading it meanwhile never sees a value below the true one. Under the lock. */
static void refresh_comp_reach(knn_fill *fill)
{
    const geob_mesh *mesh = fill->mesh;
    double *next = fill->comp_reach + mesh->n_components;
    for (size_t c = 0; c < mesh->n_components; c++)
        next[c] = 0.0;
    for (size_t v = 0; v < mesh->n_verts; v++) {
        double *m = &next[mesh->component[v]];
        if (fill->reach[v] > *m)
            *m = fill->reach[v];
    }
    for (size_t c = 0; c < mesh->n_components; c++) {
#pragma omp atomic write
        fill->comp_reach[c] = next[c];
    }
}

static void collect_neighbors(void *user, size_t row, const geob_fmm_workspace *ws)
{
    knn_fill *fill = user;
    dissim_knn *knn = fill->knn;
    int me = 0;
#ifdef _OPENMP
    me = omp_get_thread_num();
#endif
    geob_id *cand = fill->candidate[me < fill->n_lanes ? me : 0];
    size_t n_cand = 0;
    double limit = INFINITY;
    if (ws->n_settled) {
        geob_id c = fill->mesh->component[fmm_settled_vertex(ws, 0)];
#pragma omp atomic read
        limit = fill->comp_reach[c];
        limit *= KNN_READ_MARGIN;
    }
    /* without the lock: drop the vertices this sample cannot join (ties go through,
     * for knn_add's order to decide); keep the others' places in the settled list */
    for (size_t i = 0; i < ws->n_settled; i++) {
        geob_id v = fmm_settled_vertex(ws, i);
        double d = fmm_settled_value(ws, i).dist, reach;
        if (d > limit)
            break;
#pragma omp atomic read
        reach = fill->reach[v];
        if (!(d > reach))
            cand[n_cand++] = (geob_id)i;
    }
#pragma omp critical(geob_dissim_knn)
    {
        for (size_t c = 0; c < n_cand; c++) {
            geob_id v = fmm_settled_vertex(ws, cand[c]);
            fmm_value n = fmm_settled_value(ws, cand[c]);
            float w = (float)geob_path_weight(n.n_edges, n.n_rim);
            knn_add(knn, v, (dissim_neighbor){n.dist, w, (uint32_t)row});
            if (knn->count[v] == knn->k) {
#pragma omp atomic write
                fill->reach[v] = knn->nb[(size_t)v * (size_t)knn->k].delta;
            }
        }
        if (++fill->rows_since >= KNN_REFRESH_ROWS) {
            fill->rows_since = 0;
            refresh_comp_reach(fill);
        }
    }
}

/* Whether knn_add(knn, v, e) would keep e now (it may not later: the heap only gets
 * nearer). Call under the lock. */
static bool knn_wants(const dissim_knn *knn, size_t v, dissim_neighbor e)
{
    return knn->count[v] < knn->k || knn_before(e, knn->nb[v * (size_t)knn->k]);
}

/* What one thread of exact_rows needs. */
typedef struct exact_lane {
    geob_exact_workspace *ws;
    geob_id *targets; /* n_verts: the paths whose counts a row needs */
} exact_lane;

/* One row of the store from exact geodesics: one run from sample `row`, its distances
 * to every sample, and (knn) its offer to every vertex not a sample. The weights need
 * each path's counts, traced (exact_vertex_counts) for the samples and for only the
 * vertices whose nearest samples this one would join now: the vertices of the first
 * rows, then fewer and nearer (a quarter less CPU than tracing all, docs/exact.md).
 * A vertex left out could not have kept it (its k kept only get nearer), so the
 * result is that of offering all.
 * Returns a status without a message (a worker). */
static geob_status exact_row(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                             const uint8_t *is_sample, size_t row, exact_lane *lane,
                             double *delta, double *weight, dissim_knn *knn)
{
    geob_exact_workspace *ws = lane->ws;
    geob_status st = exact_run(mesh, samples[row], INFINITY, ws);
    if (st)
        return st;
    size_t n_targets = 0;
    for (size_t j = 0; j < n_samples; j++)
        lane->targets[n_targets++] = samples[j];
    if (knn) {
#pragma omp critical(geob_dissim_knn)
        for (size_t v = 0; v < mesh->n_verts; v++)
            if (!is_sample[v] && isfinite(ws->dist[v]) &&
                knn_wants(knn, v, (dissim_neighbor){ws->dist[v], 0.0f, (uint32_t)row}))
                lane->targets[n_targets++] = (geob_id)v;
    }
    if ((st = exact_vertex_counts(mesh, ws, lane->targets, n_targets)))
        return st;
    for (size_t j = 0; j < n_samples; j++) {
        geob_id v = samples[j];
        delta[j] = ws->dist[v];
        weight[j] = isfinite(ws->dist[v]) && j != row
                        ? geob_path_weight(ws->known_m[v], ws->known_m_h[v]) : 0.0;
    }
    if (knn) {
#pragma omp critical(geob_dissim_knn)
        for (size_t i = n_samples; i < n_targets; i++) {
            geob_id v = lane->targets[i];
            float w = (float)geob_path_weight(ws->known_m[v], ws->known_m_h[v]);
            knn_add(knn, v, (dissim_neighbor){ws->dist[v], w, (uint32_t)row});
        }
    }
    return GEOB_OK;
}

/* What the exact rows share. */
typedef struct exact_store {
    const geob_mesh *mesh;
    const geob_id *samples;
    size_t n_samples;
    const uint8_t *is_sample;
    exact_lane *lane;  /* one per thread */
    size_t *failed_row; /* per thread: the row that failed there */
    double *delta, *weight;
    dissim_knn *knn;
} exact_store;

static geob_status exact_store_row(void *user, int thread, size_t r)
{
    exact_store *x = user;
    geob_status st = exact_row(x->mesh, x->samples, x->n_samples, x->is_sample, r,
                               &x->lane[thread], x->delta + r * x->n_samples,
                               x->weight + r * x->n_samples, x->knn);
    if (st)
        x->failed_row[thread] = r;
    return st;
}

/* Every row of the store from exact geodesics, on threads as fmm_many: one exact
 * workspace per thread (geob_parallel_rows), a failed row reported with its sample. */
static geob_status exact_rows(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                              const uint8_t *is_sample, const geob_fmm_options *o,
                              double *delta, double *weight, dissim_knn *knn)
{
    geob_status st = GEOB_OK;
    int n_threads = geob_threads_resolve(o->n_threads);
    if ((size_t)n_threads > n_samples)
        n_threads = (int)n_samples;
    exact_lane *lane = geob_calloc((size_t)n_threads, sizeof *lane);
    size_t *failed_row = geob_calloc((size_t)n_threads, sizeof *failed_row);
    if (!lane || !failed_row) {
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory for %d exact workspaces", n_threads);
        goto done;
    }
    for (int t = 0; t < n_threads; t++) {
        if ((st = geob_exact_workspace_create(mesh, &lane[t].ws)))
            goto done;
        if (!(lane[t].targets = geob_alloc_array(mesh->n_verts + 1, sizeof *lane[t].targets))) {
            st = geob_fail(GEOB_ENOMEM, "dissim: no memory for the path targets of %zu "
                           "vertices", mesh->n_verts);
            goto done;
        }
    }

    exact_store store = {.mesh = mesh, .samples = samples, .n_samples = n_samples,
                         .is_sample = is_sample, .lane = lane, .failed_row = failed_row,
                         .delta = delta, .weight = weight, .knn = knn};
    size_t n_done = 0;
    int t = -1;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o->progress, o->progress_user);
    st = geob_parallel_rows(n_samples, n_threads, exact_store_row, &store, &pacer,
                            GEOB_STAGE_DISSIM, 0, 1, &n_done, &t);
    if (st == GEOB_ECANCELED) {
        st = geob_fail(GEOB_ECANCELED, "dissim: canceled after %zu of %zu exact rows", n_done,
                       n_samples);
    } else if (st) {
        size_t r = failed_row[t];
        st = st == GEOB_ENOMEM
                 ? geob_fail(GEOB_ENOMEM, "dissim: no memory for the exact geodesics from "
                             "sample %zu (vertex %u; %zu windows held)", r, samples[r],
                             lane[t].ws->cap_win)
                 : geob_fail(st, "dissim: the exact geodesics from sample %zu (vertex %u) "
                             "failed: %s", r, samples[r], geob_strerror(st));
    }
done:
    for (int i = 0; lane && i < n_threads; i++) {
        geob_exact_workspace_free(lane[i].ws);
        geob_free(lane[i].targets);
    }
    geob_free(lane);
    geob_free(failed_row);
    return st;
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
                                const geob_fmm_options *options, geob_geodesics geodesics,
                                size_t memory_limit, int knn_k, geob_dissim **out,
                                dissim_knn *knn)
{
    geob_status st = GEOB_OK;
    geob_dissim *d = NULL;
    uint8_t *is_sample = NULL;
    geob_fmm_options o;
    knn_fill fill = {0};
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
    /* per vertex: its k heap entries and count, its reach, a candidate slot per thread,
     * and at most two components' reaches */
    size_t knn_per_vertex = (size_t)knn_k * (sizeof(dissim_neighbor) + 1) + 3 * sizeof(double) +
                            (size_t)geob_threads_resolve(o.n_threads) * sizeof(geob_id);
    if (knn && (!geob_mul_ok(mesh->n_verts, knn_per_vertex, &knn_bytes) ||
                !geob_add_ok(bytes, knn_bytes, &bytes)))
        bytes = SIZE_MAX;
    if (bytes == SIZE_MAX || (limit && bytes > limit)) {
        char need[32], have[32];
        geob_format_bytes(need, sizeof need, bytes);
        geob_format_bytes(have, sizeof have, limit);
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
        geob_format_bytes(need, sizeof need, bytes);
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory for %zu samples (%s)", n_samples, need);
        goto done;
    }
    d->n = n_samples;
    if (knn) {
        memset(knn, 0, sizeof *knn);
        knn->n_verts = mesh->n_verts;
        knn->k = knn_k;
        fill.knn = knn;
        fill.mesh = mesh;
        fill.n_lanes = geob_threads_resolve(o.n_threads);
        if (!(knn->nb = geob_alloc_array(mesh->n_verts + 1, (size_t)knn_k * sizeof *knn->nb)) ||
            !(knn->count = geob_calloc(mesh->n_verts + 1, 1)) ||
            !(fill.reach = geob_alloc_array(mesh->n_verts + 1, sizeof *fill.reach)) ||
            !(fill.comp_reach = geob_alloc_array(2 * mesh->n_components + 1,
                                                 sizeof *fill.comp_reach)) ||
            !(fill.candidate = geob_calloc((size_t)fill.n_lanes, sizeof *fill.candidate))) {
            st = geob_fail(GEOB_ENOMEM, "dissim: no memory for the nearest samples of %zu "
                           "vertices", mesh->n_verts);
            goto done;
        }
        for (int t = 0; t < fill.n_lanes; t++)
            if (!(fill.candidate[t] = geob_alloc_array(mesh->n_verts + 1, sizeof(geob_id)))) {
                st = geob_fail(GEOB_ENOMEM, "dissim: no memory for the nearest samples of %zu "
                               "vertices", mesh->n_verts);
                goto done;
            }
        for (size_t v = 0; v < mesh->n_verts; v++)
            fill.reach[v] = mesh->nbr_start[v + 1] > mesh->nbr_start[v] ? INFINITY : 0.0;
        refresh_comp_reach(&fill);
    }

    stage_relay relay = {o.progress, o.progress_user};
    if (o.progress) {
        o.progress = relay_progress;
        o.progress_user = &relay;
    }
    o.stop_at_targets = knn == NULL; /* the neighbours need whole marches */
    if (geodesics == GEOB_GEODESICS_EXACT)
        st = exact_rows(mesh, samples, n_samples, is_sample, &o, d->delta, d->weight, knn);
    else
        st = fmm_many(mesh, samples, n_samples, samples, n_samples, &o, d->delta, n_samples,
                      d->weight, n_samples, knn ? collect_neighbors : NULL, &fill);
    if (st)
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
    for (int t = 0; fill.candidate && t < fill.n_lanes; t++)
        geob_free(fill.candidate[t]);
    geob_free(fill.candidate);
    geob_free(fill.reach);
    geob_free(fill.comp_reach);
    geob_free(is_sample);
    geob_dissim_free(d);
    return st;
}

geob_status geob_dissim_create(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                               const geob_fmm_options *options, size_t memory_limit,
                               geob_dissim **out)
{
    return create_store(mesh, samples, n_samples, options, GEOB_GEODESICS_FMM, memory_limit, 0,
                        out, NULL);
}

geob_status dissim_create_with_knn(const geob_mesh *mesh, const geob_id *samples,
                                   size_t n_samples, const geob_fmm_options *options,
                                   geob_geodesics geodesics, size_t memory_limit, int k,
                                   geob_dissim **out, dissim_knn *knn)
{
    if (k < 1 || k > 255)
        return geob_fail(GEOB_EINVAL, "dissim: %d nearest samples; 1..255", k);
    if (geodesics != GEOB_GEODESICS_FMM && geodesics != GEOB_GEODESICS_EXACT)
        return geob_fail(GEOB_EINVAL, "dissim: geodesics = %d, must be GEOB_GEODESICS_FMM or "
                         "GEOB_GEODESICS_EXACT", (int)geodesics);
    return create_store(mesh, samples, n_samples, options, geodesics, memory_limit, k, out, knn);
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
