/*
 * The dissimilarity store: delta and w for every pair of samples, from one fast
 * march per sample (all threads). delta(i, j) needs only one of the marches from i and
 * j, so each march stops once it has settled the samples after its own in an order
 * that peels the surface from the outside in (plan_rows), and settles only the
 * vertices that can lie on a short path to them (a corridor, march_row): about a third
 * of what full marches settle on a body. For a form, the marches also keep, for every vertex, its k
 * nearest samples, and so go on to the radius within which every vertex finds them
 * (knn_radius): a max-heap of k entries per vertex, filled under a lock as each march
 * ends with only the vertices the march comes nearer to than their k-th so far (read
 * from its settled list, nearest first, without the lock), sorted at the end. The
 * neighbours are those of whole marches.
 *
 * Fast marching is not exactly symmetric, so where both marches reached the other
 * sample the store is symmetrised: delta(i, j) is the mean of the two, w(i, j) the
 * smaller of their weights (the path that hugged a rim more decides the confidence);
 * elsewhere it is the one march's. The memory is checked against the caller's limit
 * before anything is allocated.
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
    if (!geob_mul_ok(n_samples, n_samples, &cells) ||
        !geob_mul_ok(cells, 2 * sizeof(double), &bytes))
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
 * first, so a row stops reading it beyond its component's largest reach, or its
 * nearest-sample radius if less, which every vertex's k-th lies within (with a margin
 * for the vertices a later corner lowered after they were listed: such a gain is
 * second order, far below the margin). */
typedef struct knn_fill {
    dissim_knn *knn;
    const geob_mesh *mesh;
    double *reach;        /* n_verts; 0 for vertices no face uses (never settled) */
    double *comp_reach;   /* n_components: the largest reach in each; as many aside */
    const double *radius; /* n_components: no vertex's k-th nearest sample is farther */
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
        limit = fmin(limit, fill->radius[c]) * KNN_READ_MARGIN;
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

/* ---- the rows' order ---------------------------------------------------------------- */

/* delta(i, j) needs only one of the rows of i and j. So the samples are put in an order
 * and each row goes only as far as the samples after it in its component (and, for a
 * form, the nearest-sample radius, below). The order peels the surface from the
 * outside in: first the first DISSIM_PROBES samples (farthest point sampling's first:
 * the extremities), then each component's centre (the sample whose farthest probe is
 * nearest), then the others, farthest from their centre first. A sample late in the
 * order lies near its centre, as do the samples after it, so its row covers a small
 * ball: on makehuman_body (1,000 samples) the marches settle 55 % of what whole
 * marches would, on armadillo (500) 78 %, on igea (300) 82 %.
 *   - A march stops once it has settled every sample after its own (fmm_march's
 *     targets).
 *   - An exact run cannot tell when a vertex is final before its radius, so it runs to
 *     d(c, s) + max d(c, t) over the samples t after s, c its centre: no farther than
 *     that by the triangle inequality, which exact geodesics obey. 56 % on
 *     makehuman_body.
 * Each row is fixed by its sample and the order, whatever the threads do, so the store
 * is reproducible. A component without a probe keeps the samples' order. */
enum { DISSIM_PROBES = 8 };

/* The radius within which every vertex of a component is sure to find its k nearest
 * samples: at most min over samples s of rho_s + d(s, v), with rho_s the edge-graph
 * distance from s to its k-th nearest sample (s itself the first), because edge-graph
 * distances obey the triangle inequality and neither fast marching nor exact geodesics
 * exceed them. One short Dijkstra per sample and one seeded from all: a few passes'
 * worth. INFINITY for a component with fewer than k samples. ws: any fast-marching
 * workspace of the mesh. */
static geob_status knn_radius(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                              const uint8_t *is_sample, int k, geob_fmm_workspace *ws,
                              double *radius)
{
    geob_id *seeds = geob_alloc_array(n_samples + 1, sizeof *seeds);
    double *rho = geob_alloc_array(n_samples + 1, sizeof *rho);
    if (!seeds || !rho) {
        geob_free(seeds);
        geob_free(rho);
        return geob_fail(GEOB_ENOMEM, "dissim: no memory for the nearest-sample radius");
    }
    for (size_t c = 0; c < mesh->n_components; c++)
        radius[c] = 0.0;
    fmm_march edges = {.stencils = NULL,
                       .stop_radius = INFINITY,
                       .is_target = is_sample,
                       .n_targets = (size_t)k};
    size_t n_seeds = 0;
    for (size_t i = 0; i < n_samples; i++) {
        fmm_run(mesh, samples[i], &edges, ws);
        size_t found = 0;
        for (size_t s = 0; s < ws->n_settled; s++)
            found += is_sample[fmm_settled_vertex(ws, s)];
        if (found < (size_t)k) {
            radius[mesh->component[samples[i]]] = INFINITY;
            continue;
        }
        seeds[n_seeds] = samples[i];
        rho[n_seeds++] = fmm_settled_value(ws, ws->n_settled - 1).dist;
    }
    edges.is_target = NULL;
    fmm_run_seeded(mesh, seeds, rho, n_seeds, &edges, ws);
    for (size_t s = 0; s < ws->n_settled; s++) {
        geob_id v = fmm_settled_vertex(ws, s);
        double *r = &radius[mesh->component[v]];
        *r = fmax(*r, fmm_settled_value(ws, s).dist);
    }
    /* fast marching may exceed the edge graph by its tie margins (1e-12 a step) */
    for (size_t c = 0; c < mesh->n_components; c++)
        radius[c] *= 1 + 1e-6;
    geob_free(seeds);
    geob_free(rho);
    return GEOB_OK;
}

/* The rows' order and how far each must go. One pass of rows runs positions first ..
 * first + n - 1 through `row`. */
typedef struct row_plan {
    const geob_mesh *mesh;
    const geob_id *samples;
    size_t n_samples;
    size_t *order;            /* position -> sample */
    double *reach;            /* per position: within it of its sample lie all samples after
                                 it (INFINITY for probes, centres and unordered rows) */
    const double *knn_radius; /* per component; 0 without nearest samples */
    double *delta, *weight;   /* rows by sample */
    size_t *centre;           /* per component: its centre (SIZE_MAX: none) */
    double *scratch;          /* per component, for choose_centres and order_rest */
    geob_ranked *keys;        /* n_samples, for order_rest */
    size_t n_whole;           /* the first rows, marched whole: the probes, and for fast
                                 marching the foci of the corridors (march_rows_all) */
    size_t first;
    const dissim_share *share; /* the rows this process computes, or NULL: all */
    size_t n_shared;           /* positions below it plan the others: every share computes
                                 them (the whole rows and the centres) */
    geob_row_fn row;           /* (user, thread, position) */
    void *row_user;
    void (*whole_done)(void *row_user); /* after the whole rows, or NULL */
    dissim_margin margin;               /* of fast marching's corridors */
} row_plan;

static geob_status plan_row(void *user, int thread, size_t r)
{
    const row_plan *plan = user;
    size_t p = plan->first + r;
    if (plan->share && p >= plan->n_shared &&
        p % (size_t)plan->share->n_parts != (size_t)plan->share->part)
        return GEOB_OK; /* another process's row */
    return plan->row(plan->row_user, thread, p);
}

/* After the whole rows: each component's centre among the other samples, the one whose
 * farthest probe of the component is nearest (SIZE_MAX for a component without a
 * probe); best: scratch, one per component. */
static void choose_centres(const row_plan *plan, size_t n_probes, size_t *centre, double *best)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = plan->n_samples;
    for (size_t c = 0; c < mesh->n_components; c++)
        centre[c] = SIZE_MAX;
    for (size_t s = plan->n_whole; s < n; s++) {
        geob_id comp = mesh->component[plan->samples[s]];
        double farthest = -1.0; /* stays -1 without a probe in the component */
        for (size_t t = 0; t < n_probes; t++)
            if (mesh->component[plan->samples[t]] == comp)
                farthest = fmax(farthest, plan->delta[t * n + s]);
        if (farthest < 0)
            continue;
        if (centre[comp] == SIZE_MAX || farthest < best[comp]) {
            centre[comp] = s;
            best[comp] = farthest;
        }
    }
}

/* The samples neither whole rows nor centres, from order[first] on: with the centres'
 * rows done, each component's farthest from its centre first, with its reach (in sample
 * order without a centre); before them (`by_centre` false), in sample order. far:
 * scratch, one per component. */
static void order_rest(row_plan *plan, const size_t *centre, bool by_centre, geob_ranked *keys,
                       double *far, size_t first)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = plan->n_samples, n_rest = 0;
    for (size_t s = plan->n_whole; s < n; s++) {
        size_t c = centre[mesh->component[plan->samples[s]]];
        if (c == s)
            continue;
        double key = c == SIZE_MAX || !by_centre ? INFINITY : plan->delta[c * n + s];
        keys[n_rest++] = (geob_ranked){key, (geob_id)s}; /* s < n_samples <= n_verts */
    }
    geob_sort_ranked(keys, n_rest, true); /* farthest from its centre first */
    for (size_t c = 0; c < mesh->n_components; c++)
        far[c] = -1.0; /* no sample after it yet */
    for (size_t i = n_rest; i-- > 0;) {
        double *f = &far[mesh->component[plan->samples[keys[i].id]]];
        geob_ranked k = keys[i];
        plan->order[first + i] = k.id;
        plan->reach[first + i] = *f < 0 ? 0.0 : k.value + *f; /* d(c, s) + the farthest after */
        *f = fmax(*f, k.value);
    }
}

/* Every row, in the order above: the whole rows (the probes first), the centres, the
 * rest, each a pass of geob_parallel_rows on n_threads. Returns its status (a row's
 * failure, without a message, or GEOB_ECANCELED) and *n_done, the rows done, and
 * *failed_thread as it says. */
static geob_status plan_rows(row_plan *plan, int n_threads, geob_pacer *pacer, size_t *n_done,
                             int *failed_thread)
{
    size_t n = plan->n_samples, n_comp = plan->mesh->n_components;
    size_t *centre = plan->centre;
    /* a row's targets are the samples after it: a set, whatever its order */
    for (size_t i = 0; i < n; i++) {
        plan->order[i] = i;
        plan->reach[i] = INFINITY;
    }
    size_t n_probes = n < DISSIM_PROBES ? n : DISSIM_PROBES, n_centres = 0;
    size_t n_whole = plan->n_whole;
    size_t pass[4] = {0, n_whole, n_whole, n};
    geob_status st = GEOB_OK;
    *n_done = 0;
    plan->n_shared = n; /* until the centres are known: every row is everyone's */
    for (int p = 0; p < 3 && !st; p++) {
        if (p == 1) {
            if (plan->whole_done)
                plan->whole_done(plan->row_user);
            choose_centres(plan, n_probes, centre, plan->scratch);
            for (size_t c = 0; c < n_comp; c++)
                if (centre[c] != SIZE_MAX)
                    plan->order[n_whole + n_centres++] = centre[c];
            pass[2] = plan->n_shared = n_whole + n_centres;
            order_rest(plan, centre, false, plan->keys, plan->scratch, pass[2]);
        } else if (p == 2) {
            order_rest(plan, centre, true, plan->keys, plan->scratch, pass[2]);
        }
        size_t done = 0;
        plan->first = pass[p];
        st = geob_parallel_rows(pass[p + 1] - pass[p], n_threads, plan_row, plan, pacer,
                                GEOB_STAGE_DISSIM, (double)pass[p] / (double)n,
                                (double)pass[p + 1] / (double)n, &done, failed_thread);
        *n_done += done;
    }
    return st;
}

/* ---- rows by fast marching -------------------------------------------------------------- */

/* A row's march need only settle the vertices that can lie on a short path to its
 * targets (fmm_corridor). The first rows, marched whole, give the corridors' foci:
 * farthest point sampling's first, spread over the surface. Each target belongs to its
 * nearest focus g, within r_g of it, and the row's corridor is the union of one ellipse
 * per focus, widened for fast marching's error (by 1 % and 1.5 mean edge lengths: on
 * the meshes below the store is then that of whole marches). On makehuman_body at 1,000 samples
 * (62 foci) the marches then settle 41 % of whole marches' vertices instead of 55 %; on
 * it subdivided to 214,050 vertices, at 3,707 samples (64 foci), 36 % instead of 56 %;
 * on compact shapes the share stays higher (armadillo, igea at 1,000: 73 %, 77 %). A
 * row whose march missed a target all the same is marched again without a corridor
 * (none did on these).
 * The values of other vertices can come out long near the corridor's edge, so such a
 * row gives only its targets' entries; within the nearest-sample radius, which the
 * corridor always admits, every vertex gets the value of a whole march. */
const dissim_margin dissim_default_margin = {.slack = 0.01, .edges = 1.5};

/* What one thread of the marches needs. */
typedef struct march_lane {
    geob_fmm_workspace *ws;
    uint8_t *is_target; /* n_verts: the samples after this row's in the order */
    float *sum;         /* FMM_FOCI: the corridor's ellipses */
} march_lane;

typedef struct march_rows {
    const row_plan *plan;
    const fmm_march *how; /* stencils, update, stop radius */
    march_lane *lane;     /* one per thread */
    fmm_row_fn row_done;
    void *row_user;
    size_t n_foci;      /* at most FMM_FOCI */
    float *focus_dist;  /* n_verts x FMM_FOCI, by march number (INFINITY past n_foci) */
    uint32_t *focus_of; /* per sample: its nearest focus (UINT32_MAX: none) */
} march_rows;

/* Focus f's whole march, kept by march number and rounded down. */
static void keep_focus(const march_rows *x, size_t f, const geob_fmm_workspace *ws)
{
    for (size_t u = 0; u < ws->n_verts; u++) {
        double d = fmm_reached_dist(ws, ws->order[u]);
        float down = (float)d;
        if ((double)down > d)
            down = nextafterf(down, 0.0f);
        x->focus_dist[u * FMM_FOCI + f] = down;
    }
}

/* Each sample's nearest focus, from the foci's rows. */
static void find_foci(void *user)
{
    march_rows *x = user;
    const row_plan *plan = x->plan;
    size_t n = plan->n_samples;
    for (size_t s = 0; s < n; s++) {
        double best = INFINITY;
        x->focus_of[s] = UINT32_MAX;
        for (size_t f = 0; f < x->n_foci; f++)
            if (plan->delta[f * n + s] < best) {
                best = plan->delta[f * n + s];
                x->focus_of[s] = (uint32_t)f;
            }
    }
}

/* Flags the targets of the row at position p, the samples after it in its component,
 * and gathers in lane->sum each focus's r_f (-1 without targets; the foci must be
 * known). Returns their number; *focused: whether each has a focus. */
static size_t mark_targets(const march_rows *x, size_t p, march_lane *lane, bool *focused)
{
    const row_plan *plan = x->plan;
    size_t n = plan->n_samples, n_targets = 0;
    geob_id comp = plan->mesh->component[plan->samples[plan->order[p]]];
    for (size_t f = 0; f < FMM_FOCI; f++)
        lane->sum[f] = -1.0f;
    *focused = true;
    for (size_t q = p + 1; q < n; q++) {
        size_t t = plan->order[q];
        geob_id v = plan->samples[t];
        if (plan->mesh->component[v] != comp)
            continue;
        lane->is_target[v] = 1;
        n_targets++;
        uint32_t f = x->focus_of[t];
        if (f == UINT32_MAX)
            *focused = false;
        else
            lane->sum[f] = fmaxf(lane->sum[f], (float)plan->delta[f * n + t]);
    }
    return n_targets;
}

/* The corridor of the row at position p from the r_f that mark_targets() left in sum:
 * each focus's ellipse (-INFINITY without targets), widened by the margins. */
static void plan_corridor(const march_rows *x, size_t p, float *sum, fmm_corridor *corridor)
{
    const row_plan *plan = x->plan;
    size_t n = plan->n_samples, row = plan->order[p];
    double edges = plan->margin.edges * plan->mesh->mean_edge_length;
    for (size_t f = 0; f < FMM_FOCI; f++) {
        double to_source = sum[f] < 0 ? INFINITY : plan->delta[f * n + row];
        sum[f] = !isfinite(to_source)
                     ? -INFINITY
                     : (float)((to_source + 2 * sum[f]) * (1 + plan->margin.slack) + edges);
    }
    while (corridor->first_active < FMM_FOCI - 1 && sum[corridor->first_active] < 0)
        corridor->first_active++;
}

/* Whether the row at position p, filled, misses one of its targets. */
static bool missed_target(const row_plan *plan, size_t p, const double *delta)
{
    geob_id comp = plan->mesh->component[plan->samples[plan->order[p]]];
    for (size_t q = p + 1; q < plan->n_samples; q++) {
        size_t t = plan->order[q];
        if (!isfinite(delta[t]) && plan->mesh->component[plan->samples[t]] == comp)
            return true;
    }
    return false;
}

static geob_status march_row(void *user, int thread, size_t p)
{
    const march_rows *x = user;
    const row_plan *plan = x->plan;
    march_lane *lane = &x->lane[thread];
    size_t n = plan->n_samples, row = plan->order[p];
    geob_id source = plan->samples[row];
    geob_id comp = plan->mesh->component[source];
    bool whole = p < plan->n_whole, focused = false;
    size_t n_targets = whole ? 0 : mark_targets(x, p, lane, &focused);
    fmm_march how = *x->how;
    if (n_targets) {
        how.is_target = lane->is_target;
        how.n_targets = n_targets;
        how.radius_after_targets = plan->knn_radius[comp];
    } else if (!whole) {
        how.stop_radius = fmin(how.stop_radius, plan->knn_radius[comp]);
    }
    fmm_corridor corridor = {.focus_dist = x->focus_dist,
                             .sum = lane->sum,
                             .radius = plan->knn_radius[comp]};
    /* with a stop radius some targets are out of reach anyway: no corridor to rule out */
    bool narrow = n_targets && focused && isinf(x->how->stop_radius);
    if (narrow) {
        plan_corridor(x, p, lane->sum, &corridor);
        how.corridor = &corridor;
    }
    double *delta = plan->delta + row * n, *weight = plan->weight + row * n;
    fmm_run(plan->mesh, source, &how, lane->ws);
    fmm_fill_row(lane->ws, plan->samples, n, delta, weight);
    if (narrow && missed_target(plan, p, delta)) {
        narrow = false;
        how.corridor = NULL;
        fmm_run(plan->mesh, source, &how, lane->ws);
        fmm_fill_row(lane->ws, plan->samples, n, delta, weight);
    }
    for (size_t q = p + 1; q < n; q++)
        lane->is_target[plan->samples[plan->order[q]]] = 0;
    for (size_t q = 0; narrow && q < p; q++) {
        delta[plan->order[q]] = INFINITY;
        weight[plan->order[q]] = 0.0;
    }
    if (whole)
        keep_focus(x, row, lane->ws); /* the whole rows keep the samples' order */
    if (x->row_done)
        x->row_done(x->row_user, row, lane->ws);
    return GEOB_OK;
}

/* Every row of the store by fast marching, in the plan's order, on threads as fmm_many
 * (one workspace per thread), each row handed to row_done (or NULL) on its thread. */
static geob_status march_rows_all(row_plan *plan, const geob_fmm_options *o, fmm_row_fn row_done,
                                  void *row_user)
{
    geob_status st = GEOB_OK;
    const geob_mesh *mesh = plan->mesh;
    size_t n = plan->n_samples;
    int n_threads = geob_threads_for_rows(o->n_threads, n);
    /* foci pay for themselves from about 16 samples each */
    size_t n_foci = n / 16 < FMM_FOCI ? n / 16 : FMM_FOCI;
    if (n_foci < DISSIM_PROBES)
        n_foci = n < DISSIM_PROBES ? n : DISSIM_PROBES;
    march_rows x = {.plan = plan, .row_done = row_done, .row_user = row_user, .n_foci = n_foci};
    march_lane *lane = geob_calloc((size_t)n_threads, sizeof *lane);
    if (!lane)
        return geob_fail(GEOB_ENOMEM, "dissim: no memory for %d workspaces", n_threads);
    for (int t = 0; t < n_threads; t++) {
        if ((st = geob_fmm_workspace_create(mesh, &lane[t].ws)))
            goto done;
        if (!(lane[t].is_target = geob_calloc(mesh->n_verts + 1, 1)) ||
            !(lane[t].sum = geob_alloc_array(FMM_FOCI, sizeof *lane[t].sum))) {
            st = geob_fail(GEOB_ENOMEM, "dissim: no memory for the targets of %zu vertices",
                           mesh->n_verts);
            goto done;
        }
    }
    size_t cells;
    if (!geob_mul_ok(mesh->n_verts + 1, FMM_FOCI, &cells) ||
        !(x.focus_dist = geob_alloc_array(cells, sizeof *x.focus_dist)) ||
        !(x.focus_of = geob_alloc_array(n + 1, sizeof *x.focus_of))) {
        st = geob_fail(GEOB_ENOMEM,
                       "dissim: no memory for the distances of %zu foci to %zu "
                       "vertices",
                       n_foci, mesh->n_verts);
        goto done;
    }
    for (size_t c = 0; c < cells; c++)
        x.focus_dist[c] = INFINITY;
    fmm_march how;
    if ((st = fmm_march_for(mesh, o, lane[0].ws, &how)))
        goto done;
    x.how = &how;
    x.lane = lane;
    plan->n_whole = n_foci;
    plan->row = march_row;
    plan->row_user = &x;
    plan->whole_done = find_foci;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o->progress, o->progress_user, o->progress_interval);
    size_t n_done = 0;
    if (plan_rows(plan, n_threads, &pacer, &n_done, NULL)) /* only a cancel stops them */
        st = geob_fail(GEOB_ECANCELED, "dissim: canceled after %zu of %zu marches", n_done, n);
done:
    for (int t = 0; t < n_threads; t++) {
        geob_fmm_workspace_free(lane[t].ws);
        geob_free(lane[t].is_target);
        geob_free(lane[t].sum);
    }
    GEOB_FREE_ALL(lane, x.focus_dist, x.focus_of);
    return st;
}

/* ---- rows by exact geodesics ------------------------------------------------------------ */

/* What one thread of the exact rows needs. */
typedef struct exact_lane {
    geob_exact_workspace *ws;
    geob_id *targets; /* n_verts: the paths whose counts a row needs */
} exact_lane;

/* One row of the store from exact geodesics: one run from sample `row` to `radius`
 * (values beyond it are not final: they count as not reached), its distances to every
 * sample, and (knn) its offer to every vertex not a sample. The weights need each
 * path's counts, traced (exact_vertex_counts) for the samples and for only the
 * vertices whose nearest samples this one would join now: the vertices of the first
 * rows, then fewer and nearer (a quarter less CPU than tracing all, docs/exact.md).
 * A vertex left out could not have kept it (its k kept only get nearer), so the
 * result is that of offering all.
 * Returns a status without a message (a worker). */
static geob_status exact_row(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                             const uint8_t *is_sample, size_t row, double radius, exact_lane *lane,
                             double *delta, double *weight, dissim_knn *knn)
{
    geob_exact_workspace *ws = lane->ws;
    if (!(radius > 0)) { /* no sample after it and no neighbours to find */
        for (size_t j = 0; j < n_samples; j++) {
            delta[j] = j == row ? 0.0 : INFINITY;
            weight[j] = 0.0;
        }
        return GEOB_OK;
    }
    geob_status st = exact_run(mesh, samples[row], radius, ws);
    if (st)
        return st;
    size_t n_targets = 0;
    for (size_t j = 0; j < n_samples; j++)
        lane->targets[n_targets++] = samples[j];
    if (knn) {
#pragma omp critical(geob_dissim_knn)
        for (size_t v = 0; v < mesh->n_verts; v++)
            if (!is_sample[v] && exact_reached(ws, v) &&
                knn_wants(knn, v, (dissim_neighbor){ws->dist[v], 0.0f, (uint32_t)row}))
                lane->targets[n_targets++] = (geob_id)v;
    }
    if ((st = exact_vertex_counts(mesh, ws, lane->targets, n_targets)))
        return st;
    for (size_t j = 0; j < n_samples; j++) {
        geob_id v = samples[j];
        bool reached = exact_reached(ws, v);
        delta[j] = reached ? ws->dist[v] : INFINITY;
        weight[j] = reached && j != row ? geob_path_weight(ws->known_m[v], ws->known_m_h[v]) : 0.0;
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
    const row_plan *plan;
    const uint8_t *is_sample;
    exact_lane *lane;   /* one per thread */
    size_t *failed_row; /* per thread: the row that failed there */
    dissim_knn *knn;
} exact_store;

static geob_status exact_store_row(void *user, int thread, size_t p)
{
    exact_store *x = user;
    const row_plan *plan = x->plan;
    size_t n = plan->n_samples, r = plan->order[p];
    geob_id comp = plan->mesh->component[plan->samples[r]];
    /* exact geodesics keep the triangle inequality to rounding */
    double radius = fmax(plan->reach[p] * (1 + 1e-9), plan->knn_radius[comp]);
    geob_status st = exact_row(plan->mesh, plan->samples, n, x->is_sample, r, radius,
                               &x->lane[thread], plan->delta + r * n, plan->weight + r * n, x->knn);
    if (st)
        x->failed_row[thread] = r;
    return st;
}

/* Every row of the store from exact geodesics, in the plan's order, on threads as
 * fmm_many: one exact workspace per thread, a failed row reported with its sample. */
static geob_status exact_rows(row_plan *plan, const uint8_t *is_sample, const geob_fmm_options *o,
                              dissim_knn *knn)
{
    geob_status st = GEOB_OK;
    const geob_mesh *mesh = plan->mesh;
    size_t n_samples = plan->n_samples;
    int n_threads = geob_threads_for_rows(o->n_threads, n_samples);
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
            st = geob_fail(GEOB_ENOMEM,
                           "dissim: no memory for the path targets of %zu "
                           "vertices",
                           mesh->n_verts);
            goto done;
        }
    }

    exact_store store = {.plan = plan,
                         .is_sample = is_sample,
                         .lane = lane,
                         .failed_row = failed_row,
                         .knn = knn};
    plan->n_whole = plan->n_samples < DISSIM_PROBES ? plan->n_samples : DISSIM_PROBES;
    plan->row = exact_store_row;
    plan->row_user = &store;
    size_t n_done = 0;
    int t = -1;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o->progress, o->progress_user, o->progress_interval);
    st = plan_rows(plan, n_threads, &pacer, &n_done, &t);
    if (st == GEOB_ECANCELED) {
        st = geob_fail(GEOB_ECANCELED, "dissim: canceled after %zu of %zu exact rows", n_done,
                       n_samples);
    } else if (st) {
        size_t r = failed_row[t];
        const geob_id *samples = plan->samples;
        st = st == GEOB_ENOMEM
                 ? geob_fail(GEOB_ENOMEM,
                             "dissim: no memory for the exact geodesics from "
                             "sample %zu (vertex %u; %zu windows held)",
                             r, samples[r], lane[t].ws->cap_win)
                 : geob_fail(st,
                             "dissim: the exact geodesics from sample %zu (vertex %u) "
                             "failed: %s",
                             r, samples[r], geob_strerror(st));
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

/* The bytes a store of n_samples takes with what its marches hold (with_knn: knn_k
 * nearest samples a vertex, on n_lanes threads; fast marching's corridors), in *bytes;
 * GEOB_ELIMIT, with the figures, past memory_limit (0: half the memory). */
static geob_status store_bytes(const geob_mesh *mesh, size_t n_samples, geob_geodesics geodesics,
                               size_t memory_limit, bool with_knn, int knn_k, int n_lanes,
                               size_t *bytes)
{
    size_t limit = memory_limit ? memory_limit : geob_physical_memory() / 2;
    size_t knn_bytes = 0;
    *bytes = geob_dissim_bytes(n_samples);
    /* per vertex: its k heap entries and count, its reach, a candidate slot per thread,
     * and at most two components' reaches */
    size_t knn_per_vertex = (size_t)knn_k * (sizeof(dissim_neighbor) + 1) + 3 * sizeof(double) +
                            (size_t)n_lanes * sizeof(geob_id);
    if (with_knn && (!geob_mul_ok(mesh->n_verts, knn_per_vertex, &knn_bytes) ||
                     !geob_add_ok(*bytes, knn_bytes, bytes)))
        *bytes = SIZE_MAX;
    /* fast marching's corridors: every vertex's distance to each focus, as a float */
    size_t foci_bytes = 0;
    if (geodesics == GEOB_GEODESICS_FMM &&
        (!geob_mul_ok(mesh->n_verts + 1, FMM_FOCI * sizeof(float), &foci_bytes) ||
         !geob_add_ok(*bytes, foci_bytes, bytes)))
        *bytes = SIZE_MAX;
    if (*bytes != SIZE_MAX && !(limit && *bytes > limit))
        return GEOB_OK;
    char need[32], have[32];
    geob_format_bytes(need, sizeof need, *bytes);
    geob_format_bytes(have, sizeof have, limit);
    return geob_fail(GEOB_ELIMIT,
                     "dissim: %zu samples need %s (two %zu x %zu matrices of "
                     "doubles%s%s), over the limit of %s",
                     n_samples, need, n_samples, n_samples,
                     foci_bytes ? ", a float for every vertex and focus" : "",
                     with_knn ? ", and the nearest samples of every vertex" : "", have);
}

/* Every sample a vertex of the mesh, none twice: marked in is_sample (zero on entry). */
static geob_status mark_samples(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                uint8_t *is_sample)
{
    for (size_t i = 0; i < n_samples; i++) {
        if (samples[i] >= mesh->n_verts)
            return geob_fail(GEOB_EINVAL, "dissim: sample %zu is vertex %u of %zu", i, samples[i],
                             mesh->n_verts);
        if (is_sample[samples[i]])
            return geob_fail(GEOB_EINVAL, "dissim: sample %zu repeats vertex %u", i, samples[i]);
        is_sample[samples[i]] = 1;
    }
    return GEOB_OK;
}

/* The nearest-samples lists (knn, zeroed first) and the marches' share of them (fill)
 * allocated and started: every vertex with edges unreached. The caller frees both,
 * on failure too. */
static geob_status knn_start(const geob_mesh *mesh, int knn_k, int n_lanes, dissim_knn *knn,
                             knn_fill *fill)
{
    memset(knn, 0, sizeof *knn);
    knn->n_verts = mesh->n_verts;
    knn->k = knn_k;
    fill->knn = knn;
    fill->mesh = mesh;
    fill->n_lanes = n_lanes;
    if (!(knn->nb = geob_alloc_array(mesh->n_verts + 1, (size_t)knn_k * sizeof *knn->nb)) ||
        !(knn->count = geob_calloc(mesh->n_verts + 1, 1)) ||
        !(fill->reach = geob_alloc_array(mesh->n_verts + 1, sizeof *fill->reach)) ||
        !(fill->comp_reach =
              geob_alloc_array(2 * mesh->n_components + 1, sizeof *fill->comp_reach)) ||
        !(fill->candidate = geob_calloc((size_t)fill->n_lanes, sizeof *fill->candidate)))
        return geob_fail(GEOB_ENOMEM,
                         "dissim: no memory for the nearest samples of %zu "
                         "vertices",
                         mesh->n_verts);
    for (int t = 0; t < fill->n_lanes; t++)
        if (!(fill->candidate[t] = geob_alloc_array(mesh->n_verts + 1, sizeof(geob_id))))
            return geob_fail(GEOB_ENOMEM,
                             "dissim: no memory for the nearest samples of %zu "
                             "vertices",
                             mesh->n_verts);
    for (size_t v = 0; v < mesh->n_verts; v++)
        fill->reach[v] = mesh->nbr_start[v + 1] > mesh->nbr_start[v] ? INFINITY : 0.0;
    refresh_comp_reach(fill);
    return GEOB_OK;
}

/* delta and w made symmetric: the mean of the two marches' values where both reached,
 * the one that did where one stopped short, weight 0 where neither (apart); zero
 * diagonal. */
static void symmetrise(geob_dissim *d)
{
    size_t n = d->n;
    for (size_t i = 0; i < n; i++) {
        d->delta[i * n + i] = 0.0;
        d->weight[i * n + i] = 0.0;
        for (size_t j = i + 1; j < n; j++) {
            double *dij = &d->delta[i * n + j], *dji = &d->delta[j * n + i];
            double *wij = &d->weight[i * n + j], *wji = &d->weight[j * n + i];
            double mean, w;
            if (isfinite(*dij) && isfinite(*dji)) {
                mean = 0.5 * (*dij + *dji);
                w = fmin(*wij, *wji);
            } else { /* one march stopped before the other sample, or both (apart) */
                mean = isfinite(*dij) ? *dij : *dji;
                w = isfinite(*dij) ? *wij : isfinite(*dji) ? *wji : 0.0;
            }
            *dij = *dji = mean;
            *wij = *wji = w;
        }
    }
}

/* The store (and knn's nearest samples where knn is not NULL); with a share, only its
 * rows, unsymmetrised, the nearest samples unsorted, and the plan's order in *rows (out
 * and knn are rows->d and &rows->knn then). */
static geob_status create_store(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                const geob_fmm_options *options, geob_geodesics geodesics,
                                size_t memory_limit, int knn_k, const dissim_margin *margin,
                                geob_dissim **out, dissim_knn *knn, const dissim_share *share,
                                dissim_rows *rows)
{
    geob_status st = GEOB_OK;
    geob_dissim *d = NULL;
    uint8_t *is_sample = NULL;
    geob_fmm_options o;
    knn_fill fill = {0};
    row_plan plan = {0};
    double *knn_reach = NULL;
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_dissim_create: dissim (the output) is NULL");
    *out = NULL;
    if (!mesh || (n_samples && !samples))
        return geob_fail(GEOB_EINVAL, "geob_dissim_create: %s is NULL", mesh ? "samples" : "mesh");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "dissim")))
        return st;
    if (n_samples < 2)
        return geob_fail(GEOB_EINVAL, "dissim: n_samples = %zu; at least 2", n_samples);

    size_t bytes;
    if ((st = store_bytes(mesh, n_samples, geodesics, memory_limit, knn != NULL, knn_k,
                          geob_threads_resolve(o.n_threads), &bytes)))
        return st;
    if (!(is_sample = geob_calloc(mesh->n_verts + 1, 1))) {
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory to check the samples");
        goto done;
    }
    if ((st = mark_samples(mesh, samples, n_samples, is_sample)))
        goto done;
    size_t matrix = geob_dissim_bytes(n_samples) / 2;
    if (!(d = geob_calloc(1, sizeof *d)) || !(d->delta = geob_malloc(matrix)) ||
        !(d->weight = geob_malloc(matrix))) {
        char need[32];
        geob_format_bytes(need, sizeof need, bytes);
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory for %zu samples (%s)", n_samples, need);
        goto done;
    }
    d->n = n_samples;
    if (knn && (st = knn_start(mesh, knn_k, geob_threads_resolve(o.n_threads), knn, &fill)))
        goto done;

    stage_relay relay = {o.progress, o.progress_user};
    if (o.progress) {
        o.progress = relay_progress;
        o.progress_user = &relay;
    }
    plan = (row_plan){.mesh = mesh,
                      .samples = samples,
                      .n_samples = n_samples,
                      .delta = d->delta,
                      .weight = d->weight,
                      .margin = *margin,
                      .share = share};
    if (!(plan.order = geob_alloc_array(n_samples + 1, sizeof *plan.order)) ||
        !(plan.reach = geob_alloc_array(n_samples + 1, sizeof *plan.reach)) ||
        !(plan.keys = geob_alloc_array(n_samples + 1, sizeof *plan.keys)) ||
        !(plan.centre = geob_alloc_array(mesh->n_components + 1, sizeof *plan.centre)) ||
        !(plan.scratch = geob_alloc_array(mesh->n_components + 1, sizeof *plan.scratch)) ||
        !(knn_reach = geob_calloc(mesh->n_components + 1, sizeof *knn_reach))) {
        st = geob_fail(GEOB_ENOMEM, "dissim: no memory to order %zu samples", n_samples);
        goto done;
    }
    plan.knn_radius = fill.radius = knn_reach;
    if (knn) {
        geob_fmm_workspace *ws = NULL;
        if ((st = geob_fmm_workspace_create(mesh, &ws)))
            goto done;
        st = knn_radius(mesh, samples, n_samples, is_sample, knn_k, ws, knn_reach);
        geob_fmm_workspace_free(ws);
        if (st)
            goto done;
    }
    if (geodesics == GEOB_GEODESICS_EXACT)
        st = exact_rows(&plan, is_sample, &o, knn);
    else
        st = march_rows_all(&plan, &o, knn ? collect_neighbors : NULL, &fill);
    if (st)
        goto done;

    if (share) {
        /* put together by dissim_rows_finish, once every share's rows are in */
        rows->order = plan.order;
        rows->n_shared = plan.n_shared;
        plan.order = NULL;
    } else {
        symmetrise(d);
        for (size_t v = 0; knn && v < knn->n_verts; v++)
            qsort(knn->nb + v * (size_t)knn->k, knn->count[v], sizeof *knn->nb, compare_neighbors);
    }
    *out = d;
    d = NULL;
done:
    if (st && knn)
        dissim_knn_release(knn);
    for (int t = 0; fill.candidate && t < fill.n_lanes; t++)
        geob_free(fill.candidate[t]);
    GEOB_FREE_ALL(fill.candidate, fill.reach, fill.comp_reach, plan.order, plan.reach, plan.keys,
                  plan.centre, plan.scratch, knn_reach, is_sample);
    geob_dissim_free(d);
    return st;
}

geob_status geob_dissim_create(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                               const geob_fmm_options *options, size_t memory_limit,
                               geob_dissim **out)
{
    return create_store(mesh, samples, n_samples, options, GEOB_GEODESICS_FMM, memory_limit, 0,
                        &dissim_default_margin, out, NULL, NULL, NULL);
}

geob_status dissim_create_with_margin(const geob_mesh *mesh, const geob_id *samples,
                                      size_t n_samples, const geob_fmm_options *options,
                                      const dissim_margin *margin, geob_dissim **out)
{
    return create_store(mesh, samples, n_samples, options, GEOB_GEODESICS_FMM, 0, 0, margin, out,
                        NULL, NULL, NULL);
}

/* GEOB_EINVAL, named, unless 1 <= k <= 255 and the geodesics are one of the two. */
static geob_status check_knn_request(int k, geob_geodesics geodesics)
{
    if (k < 1 || k > 255)
        return geob_fail(GEOB_EINVAL, "dissim: %d nearest samples; 1..255", k);
    if (geodesics != GEOB_GEODESICS_FMM && geodesics != GEOB_GEODESICS_EXACT)
        return geob_fail(GEOB_EINVAL,
                         "dissim: geodesics = %d, must be GEOB_GEODESICS_FMM or "
                         "GEOB_GEODESICS_EXACT",
                         (int)geodesics);
    return GEOB_OK;
}

geob_status dissim_create_with_knn(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                   const geob_fmm_options *options, geob_geodesics geodesics,
                                   size_t memory_limit, int k, geob_dissim **out, dissim_knn *knn)
{
    geob_status st = check_knn_request(k, geodesics);
    return st ? st
              : create_store(mesh, samples, n_samples, options, geodesics, memory_limit, k,
                             &dissim_default_margin, out, knn, NULL, NULL);
}

/* ---- the rows shared among processes ------------------------------------------------ */

geob_status dissim_create_share(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                const geob_fmm_options *options, geob_geodesics geodesics,
                                size_t memory_limit, int k, const dissim_share *share,
                                dissim_rows *rows)
{
    *rows = (dissim_rows){.d = NULL};
    if (!share || share->n_parts < 1 || share->part < 0 || share->part >= share->n_parts)
        return geob_fail(GEOB_EINVAL, "dissim: part %d of %d parts", share ? share->part : -1,
                         share ? share->n_parts : 0);
    geob_status st = check_knn_request(k, geodesics);
    if (!st)
        st = create_store(mesh, samples, n_samples, options, geodesics, memory_limit, k,
                          &dissim_default_margin, &rows->d, &rows->knn, share, rows);
    if (st)
        dissim_rows_release(rows);
    return st;
}

int dissim_row_part(const dissim_rows *rows, const dissim_share *share, size_t p)
{
    return p < rows->n_shared ? -1 : (int)(p % (size_t)share->n_parts);
}

geob_status dissim_knn_merge(dissim_rows *rows, const uint8_t *count, const dissim_neighbor *nb)
{
    dissim_knn *knn = &rows->knn;
    size_t n = rows->d->n, k = (size_t)knn->k;
    /* the shared rows' entries are in every part's heaps: taken from this one only */
    uint8_t *shared = geob_calloc(n + 1, 1);
    if (!shared)
        return geob_fail(GEOB_ENOMEM, "dissim: no memory to merge the nearest samples");
    for (size_t p = 0; p < rows->n_shared; p++)
        shared[rows->order[p]] = 1;
    for (size_t v = 0; v < knn->n_verts; v++)
        for (int e = 0; e < count[v]; e++) {
            dissim_neighbor x = nb[v * k + (size_t)e];
            if (!shared[x.sample])
                knn_add(knn, v, x);
        }
    geob_free(shared);
    return GEOB_OK;
}

void dissim_rows_finish(dissim_rows *rows, geob_dissim **d, dissim_knn *knn)
{
    symmetrise(rows->d);
    for (size_t v = 0; v < rows->knn.n_verts; v++)
        qsort(rows->knn.nb + v * (size_t)rows->knn.k, rows->knn.count[v], sizeof *rows->knn.nb,
              compare_neighbors);
    *d = rows->d;
    *knn = rows->knn;
    rows->d = NULL;
    rows->knn = (dissim_knn){0};
}

void dissim_rows_release(dissim_rows *rows)
{
    geob_dissim_free(rows->d);
    dissim_knn_release(&rows->knn);
    geob_free(rows->order);
    *rows = (dissim_rows){.d = NULL};
}

void geob_dissim_free(geob_dissim *d)
{
    if (!d)
        return;
    GEOB_FREE_ALL(d->delta, d->weight, d);
}

/* accessors, one a line */
/* clang-format off */
size_t geob_dissim_n(const geob_dissim *d) { return d->n; }
const double *geob_dissim_delta(const geob_dissim *d) { return d->delta; }
const double *geob_dissim_weight(const geob_dissim *d) { return d->weight; }
/* clang-format on */
