/*
 * Batches of pairs and the field from one vertex (see query.c for the bounds).
 *
 * Pairs: the distinct vertices are marched once each, on all threads (one query
 * workspace per thread); a vertex's march serves the pairs it starts (their geodesic,
 * counts and traced path) and those it ends (the path traced the other way), and
 * leaves behind its position in the form and its rim lower bounds, so that a second
 * pass can assemble every answer in O(R) each. A vertex that only ends pairs is marched
 * only where a pair alone would march it (query_plan_j), so that a pair's bounds do
 * not depend on the batch it comes in; its estimate differs from a pair alone's by fast
 * marching's rounding at most (query_filled_pair).
 * Field: see geob_query_field() in geobound.h.
 */
#include "query/query.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int compare_ids(const void *a, const void *b)
{
    geob_id x = *(const geob_id *)a, y = *(const geob_id *)b;
    return x < y ? -1 : x > y;
}

static size_t slot_of(const geob_id *verts, size_t n, geob_id v)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (verts[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* CSR of the pairs by their vertex in column `col`: the pairs of slot s are
 * by[first[s] .. first[s + 1]). first has n_slots + 1 zeros on entry. */
static void group_pairs(const geob_id *verts, size_t n_slots, const geob_id *pairs, size_t n_pairs,
                        int col, size_t *first, size_t *by)
{
    for (size_t p = 0; p < n_pairs; p++)
        first[slot_of(verts, n_slots, pairs[2 * p + col]) + 1]++;
    for (size_t s = 0; s < n_slots; s++)
        first[s + 1] += first[s];
    for (size_t p = 0; p < n_pairs; p++)
        by[first[slot_of(verts, n_slots, pairs[2 * p + col])]++] = p;
    for (size_t s = n_slots; s > 0; s--)
        first[s] = first[s - 1];
    first[0] = 0;
}

/* What the rows of a batch share: per distinct vertex (slot) its march's results. */
typedef struct batch {
    const geob_form *form;
    const geob_query_options *o;
    const query_plan *plan;
    const geob_id *pairs, *verts;
    size_t n_slots;
    const size_t *first, *by_owner, *first_back, *by_partner;
    geob_query_workspace **ws; /* one per thread */
    bool form_needed, tight, bridge;
    double *lb, *reach, *x, *near; /* n_slots by R + 1 (x: by the form's dim) */
    query_facts *facts;
    geob_id *failed_at; /* per thread: the vertex whose march failed there */
} batch;

/* Slot s's march on the scan: its position, rim bounds and bridge distances, and the
 * facts of the pairs it starts and the path of those it ends. */
static geob_status batch_march(void *user, int thread, size_t s)
{
    batch *b = user;
    const geob_form *form = b->form;
    const bounds_plan *plan = &b->plan->scan;
    bounds_workspace *w = &b->ws[thread]->scan;
    size_t R = form->rim.n, k = (size_t)form->dim;
    geob_id v = b->verts[s];
    /* a vertex that only ends pairs serves them with its rim bounds, its position or its
     * bridge distances: without any of those, no pair needs its march */
    if (b->first[s + 1] == b->first[s] && R == 0 && !b->form_needed && !b->bridge)
        return GEOB_OK;
    geob_status st = bounds_march(plan, w, v, 0, b->form_needed);
    if (st) {
        b->failed_at[thread] = v;
        return st;
    }
    if (b->form_needed)
        query_insert(b->ws[thread], v, w->dist, w->n_edges, w->n_rim, b->x + s * k);
    if (b->tight) {
        bounds_rim_lower(&form->rim, w->dist, plan->scale, b->lb + s * (R + 1));
        if (b->first[s + 1] > b->first[s])
            bounds_rim_reach(form->mesh, &form->rim, b->lb + s * (R + 1), w->order,
                             b->reach + s * (R + 1));
    }
    if (b->bridge)
        query_near_rim(form, w->dist, b->near + s * (R + 1));
    for (size_t t = b->first[s]; t < b->first[s + 1]; t++) {
        size_t p = b->by_owner[t];
        geob_id j = b->pairs[2 * p + 1];
        query_facts *f = &b->facts[p];
        f->i = v;
        f->j = j;
        f->b.fmm = w->dist[j];
        bounds_path(plan, w, v, 0, j, &f->b.traced, &f->b.n_edges, &f->b.n_rim);
    }
    /* the pairs v ends: their path the other way, in v's march (a field of facts apart
     * from the one the owner's thread writes) */
    if (!bounds_takes_back_path(plan))
        return GEOB_OK;
    for (size_t t = b->first_back[s]; t < b->first_back[s + 1]; t++) {
        size_t p = b->by_partner[t];
        uint32_t m, m_h;
        bounds_path(plan, w, v, 0, b->pairs[2 * p], &b->facts[p].b.traced_back, &m, &m_h);
    }
    return GEOB_OK;
}

/* The estimates of the pairs slot s starts that are not exact: one march on the filled
 * mesh until their other ends are settled, or the bridge across the gap. */
static geob_status batch_estimate(void *user, int thread, size_t s)
{
    batch *b = user;
    const geob_form *form = b->form;
    const geob_query_options *o = b->o;
    geob_query_workspace *w = b->ws[thread];
    size_t R = form->rim.n;
    bool reached = false, crossing = false;
    for (size_t t = b->first[s]; t < b->first[s + 1]; t++) {
        const query_facts *f = &b->facts[b->by_owner[t]];
        if (bounds_is_exact(&b->plan->scan, &f->b))
            continue;
        if (query_fill_joins(form, f->i, f->j)) {
            query_filled_flag(w, f->j, f->b.traced);
            reached = true;
        } else {
            crossing = true;
        }
    }
    if (reached) {
        geob_status st = query_filled_march(w, o, b->verts[s]);
        if (st)
            return st;
        for (size_t t = b->first[s]; t < b->first[s + 1]; t++) {
            query_facts *f = &b->facts[b->by_owner[t]];
            if (!bounds_is_exact(&b->plan->scan, &f->b) && query_fill_joins(form, f->i, f->j))
                f->filled = query_filled_dist(w, f->j);
        }
    }
    if (crossing && b->bridge) {
        bounds_rim_reach(form->mesh, &form->rim, b->near + s * (R + 1), w->scan.order,
                         w->scan.reach);
        for (size_t t = b->first[s]; t < b->first[s + 1]; t++) {
            query_facts *f = &b->facts[b->by_owner[t]];
            size_t sj = slot_of(b->verts, b->n_slots, f->j);
            if (!bounds_is_exact(&b->plan->scan, &f->b) && !isfinite(f->b.traced))
                f->bridge = bounds_rim_term(&form->rim, w->scan.reach, b->near + sj * (R + 1));
        }
    }
    return GEOB_OK;
}

/* A copy of the pairs, each with its smaller id first (query_order); NULL without
 * memory. */
static geob_id *ordered_pairs(const geob_id *pairs, size_t n_pairs)
{
    geob_id *ordered = geob_alloc_array(2 * n_pairs, sizeof *ordered);
    if (!ordered)
        return NULL;
    memcpy(ordered, pairs, 2 * n_pairs * sizeof *ordered);
    for (size_t p = 0; p < n_pairs; p++)
        query_order(&ordered[2 * p], &ordered[2 * p + 1]);
    return ordered;
}

/* The distinct ids among n_ids, sorted, their count in *n; NULL without memory. */
static geob_id *distinct_vertices(const geob_id *ids, size_t n_ids, size_t *n)
{
    geob_id *verts = geob_alloc_array(n_ids, sizeof *verts);
    if (!verts)
        return NULL;
    memcpy(verts, ids, n_ids * sizeof *verts);
    qsort(verts, n_ids, sizeof *verts, compare_ids);
    *n = 0;
    for (size_t t = 0; t < n_ids; t++)
        if (t == 0 || verts[t] != verts[*n - 1])
            verts[(*n)++] = verts[t];
    return verts;
}

/* One query workspace per thread (*ws, n_threads of them, NULL where not made: free
 * them all on failure too) and the per-thread failed vertex. */
static geob_status batch_workspaces(const geob_form *form, int n_threads,
                                    geob_query_workspace ***ws, geob_id **failed_at)
{
    if (!(*ws = geob_calloc((size_t)n_threads, sizeof **ws)) ||
        !(*failed_at = geob_alloc_array((size_t)n_threads, sizeof **failed_at)))
        return geob_fail(GEOB_ENOMEM, "query: no memory for %d workspaces", n_threads);
    geob_status st;
    for (int t = 0; t < n_threads; t++)
        if ((st = geob_query_workspace_create(form, &(*ws)[t])))
            return st;
    return GEOB_OK;
}

/* The batch's failure said on the calling thread (a worker's message stays on its
 * own): canceled after n_done of n_slots vertices, or the march from vertex v. */
static geob_status batch_failed(geob_status st, size_t n_done, size_t n_slots, geob_id v)
{
    if (st == GEOB_ECANCELED)
        return geob_fail(GEOB_ECANCELED, "query: canceled after %zu of %zu vertices", n_done,
                         n_slots);
    return geob_fail(st, "query: the geodesics from vertex %u failed: %s", v, geob_strerror(st));
}

/* Refuses, with the figure, per-vertex rim tables (distinct vertices times rim edges)
 * that would not fit in half of the memory, before any is allocated. */
static geob_status check_rim_tables(size_t n_slots, size_t R, size_t k, bool bridge)
{
    size_t per_slot = (R + 1) * (bridge ? 3 : 2) * sizeof(double) + k * sizeof(double), need;
    size_t limit = geob_physical_memory() / 2;
    if (geob_mul_ok(n_slots, per_slot, &need) && !(limit && need > limit))
        return GEOB_OK;
    char need_text[32], have_text[32];
    geob_format_bytes(need_text, sizeof need_text,
                      geob_mul_ok(n_slots, per_slot, &need) ? need : SIZE_MAX);
    geob_format_bytes(have_text, sizeof have_text, limit);
    return geob_fail(GEOB_ELIMIT,
                     "query: %zu distinct vertices and %zu rim edges need %s of "
                     "rim tables, over half the memory (%s): answer the pairs in smaller "
                     "batches",
                     n_slots, R, need_text, have_text);
}

/* Each pair's facts completed from its two slots: positions in the form, the shorter
 * path where j is marched (as a pair alone), the rim term. */
static void batch_assemble(const batch *b, size_t n_pairs, int n_threads)
{
    const query_plan *plan = b->plan;
    const geob_form *form = b->form;
    size_t R = form->rim.n, k = (size_t)form->dim;
#pragma omp parallel for num_threads(n_threads) schedule(static)
    for (size_t p = 0; p < n_pairs; p++) {
        query_facts *f = &b->facts[p];
        size_t si = slot_of(b->verts, b->n_slots, f->i), sj = slot_of(b->verts, b->n_slots, f->j);
        memcpy(f->x_i, b->x + si * k, k * sizeof *b->x);
        memcpy(f->x_j, b->x + sj * k, k * sizeof *b->x);
        f->b.rim = INFINITY;
        bool connected = form->mesh->component[f->i] == form->mesh->component[f->j];
        /* as a pair alone: j's path too */
        if (bounds_marches_j(&plan->scan, &f->b, query_plan_estimate_j(plan, connected)) &&
            bounds_takes_back_path(&plan->scan))
            f->b.traced = fmin(f->b.traced, f->b.traced_back);
        if (b->tight)
            f->b.rim = bounds_rim_term(&form->rim, b->reach + si * (R + 1), b->lb + sj * (R + 1));
        f->filled = f->bridge = INFINITY;
    }
}

/* Each pair's answer from its facts, in the caller's order of i and j. */
static void answer_pairs(const geob_form *form, const query_plan *plan, const query_facts *facts,
                         const geob_id *callers, size_t n_pairs, int n_threads,
                         geob_answer *answers)
{
#pragma omp parallel for num_threads(n_threads) schedule(static)
    for (size_t p = 0; p < n_pairs; p++) {
        query_answer(form, plan, &facts[p], &answers[p]);
        if (callers[2 * p] > callers[2 * p + 1])
            query_order(&answers[p].j, &answers[p].i); /* the caller's order back */
    }
}

/* geob_query_pairs' arguments: the options into *o, every pair's ids checked. */
static geob_status check_pairs(const geob_form *form, const geob_id *pairs, size_t n_pairs,
                               const geob_query_options *options, const geob_answer *answers,
                               geob_query_options *o)
{
    geob_status st;
    if (!form || (n_pairs && (!pairs || !answers)))
        return geob_fail(GEOB_EINVAL, "geob_query_pairs: %s is NULL",
                         !form    ? "form"
                         : !pairs ? "pairs"
                                  : "answers");
    if ((st = bounds_take_options(options, o)) || (st = query_check_form(form, o)))
        return st;
    for (size_t p = 0; p < n_pairs; p++) {
        char where[64];
        snprintf(where, sizeof where, "query: pair %zu: ", p);
        if ((st = query_check_ids(form, pairs[2 * p], pairs[2 * p + 1], where)))
            return st;
    }
    return GEOB_OK;
}

geob_status geob_query_pairs(const geob_form *form, const geob_id *pairs, size_t n_pairs,
                             const geob_query_options *options, geob_answer *answers)
{
    geob_status st = GEOB_OK;
    geob_query_options o;
    geob_id *verts = NULL, *ordered = NULL;
    size_t *first = NULL, *by_owner = NULL, *first_back = NULL, *by_partner = NULL;
    double *lb = NULL, *reach = NULL, *x = NULL, *near = NULL;
    query_facts *facts = NULL;
    geob_query_workspace **ws = NULL;
    geob_id *failed_at = NULL;
    int n_threads = 0;
    if ((st = check_pairs(form, pairs, n_pairs, options, answers, &o)) || n_pairs == 0)
        return st;

    /* the distinct vertices, and the pairs each starts */
    size_t n_ids = 2 * n_pairs, n_slots = 0, R = form->rim.n, k = (size_t)form->dim;
    /* every pair with its smaller id first, as a pair alone (query_order) */
    if (!(ordered = ordered_pairs(pairs, n_pairs)) ||
        !(verts = distinct_vertices(ordered, n_ids, &n_slots))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for %zu pairs", n_pairs);
        goto done;
    }
    const geob_id *callers = pairs;
    pairs = ordered;
    const query_plan plan = query_plan_for(form, &o);
    const bool filled = plan.filled, bridge = plan.bridge;
    /* the form's estimates: wanted, or for pairs between components */
    const bool form_needed = query_plan_form(&plan, form->mesh->n_components == 1);
    /* with the filled mesh's marches, the scan's are the first half of the work */
    const double share = filled ? 0.5 : 1.0;
    if ((st = check_rim_tables(n_slots, R, k, bridge)))
        goto done;
    if (!(first = geob_calloc(n_slots + 1, sizeof *first)) ||
        !(by_owner = geob_alloc_array(n_pairs, sizeof *by_owner)) ||
        !(first_back = geob_calloc(n_slots + 1, sizeof *first_back)) ||
        !(by_partner = geob_alloc_array(n_pairs, sizeof *by_partner)) ||
        !(lb = geob_alloc_array(n_slots * (R + 1), sizeof *lb)) ||
        !(reach = geob_alloc_array(n_slots * (R + 1), sizeof *reach)) ||
        !(x = geob_alloc_array(n_slots, k * sizeof *x)) ||
        (bridge && !(near = geob_alloc_array(n_slots * (R + 1), sizeof *near))) ||
        !(facts = geob_alloc_array(n_pairs, sizeof *facts))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for %zu vertices of %zu pairs", n_slots,
                       n_pairs);
        goto done;
    }
    for (size_t p = 0; p < n_pairs; p++)
        facts[p].b.traced_back = INFINITY; /* stays so where j is not marched */
    group_pairs(verts, n_slots, pairs, n_pairs, 0, first, by_owner);
    group_pairs(verts, n_slots, pairs, n_pairs, 1, first_back, by_partner);

    n_threads = geob_threads_for_rows(o.n_threads, n_slots);
    if ((st = batch_workspaces(form, n_threads, &ws, &failed_at)))
        goto done;

    const bool tight = o.bounds == GEOB_BOUNDS_TIGHT && R > 0;
    batch run = {.form = form,
                 .o = &o,
                 .plan = &plan,
                 .pairs = pairs,
                 .verts = verts,
                 .n_slots = n_slots,
                 .first = first,
                 .by_owner = by_owner,
                 .first_back = first_back,
                 .by_partner = by_partner,
                 .ws = ws,
                 .form_needed = form_needed,
                 .tight = tight,
                 .bridge = bridge,
                 .lb = lb,
                 .reach = reach,
                 .x = x,
                 .near = near,
                 .facts = facts,
                 .failed_at = failed_at};
    size_t n_done = 0;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user, o.progress_interval);
    int failed_on = -1;
    st = geob_parallel_rows(n_slots, n_threads, batch_march, &run, &pacer, GEOB_STAGE_QUERY, 0,
                            share, &n_done, &failed_on);
    if (st) {
        st = batch_failed(st, n_done, n_slots,
                          st == GEOB_ECANCELED ? GEOB_NONE : failed_at[failed_on]);
        goto done;
    }
    batch_assemble(&run, n_pairs, n_threads);
    /* the estimates of the pairs that are not exact (batch_estimate); it cannot fail */
    if (filled && geob_parallel_rows(n_slots, n_threads, batch_estimate, &run, &pacer,
                                     GEOB_STAGE_QUERY, 0.5, 1, &n_done, NULL)) {
        st = geob_fail(GEOB_ECANCELED,
                       "query: canceled after %zu of %zu vertices on the "
                       "filled mesh",
                       n_done, n_slots);
        goto done;
    }
    answer_pairs(form, &plan, facts, callers, n_pairs, n_threads, answers);
done:
    geob_free(ordered);
    for (int t = 0; ws && t < n_threads; t++)
        geob_query_workspace_free(ws[t]);
    GEOB_FREE_ALL(ws, failed_at, verts, first, by_owner, first_back, by_partner, lb, reach, x, near,
                  facts);
    return st;
}

/* The field arrays of ws, on its first field: GEOB_ENOMEM, ws unchanged, if they cannot be. */
static geob_status field_arrays(geob_query_workspace *ws)
{
    size_t n = ws->form->mesh->n_verts;
    if (ws->field)
        return GEOB_OK;
    double *field = geob_alloc_array(2 * n + 1, sizeof *field);
    double *start = geob_alloc_array(n + 1, sizeof *start);
    if (!field || !start) {
        geob_free(field);
        geob_free(start);
        return geob_fail(GEOB_ENOMEM, "query: no memory for a field of %zu vertices", n);
    }
    for (size_t v = 0; v < n; v++)
        start[v] = INFINITY;
    ws->field = field;
    ws->rim_start = start;
    return GEOB_OK;
}

geob_status geob_query_field(const geob_form *form, geob_id source,
                             const geob_query_options *options, geob_query_workspace *ws,
                             double *estimate, double *lower, double *upper)
{
    geob_status st;
    geob_query_options o;
    if (!form)
        return geob_fail(GEOB_EINVAL, "geob_query_field: form is NULL");
    if ((st = bounds_take_options(options, &o)) || (st = query_check_form(form, &o)) ||
        (st = query_check_ids(form, source, source, "query: source: ")))
        return st;
    geob_query_workspace *own = NULL;
    if ((st = query_workspace_for(form, &ws, &own)))
        return st;
    const geob_mesh *mesh = form->mesh;
    size_t n = mesh->n_verts, R = form->rim.n, k = (size_t)form->dim;
    bool tight = o.bounds == GEOB_BOUNDS_TIGHT && R > 0;
    const query_plan plan = query_plan_for(form, &o);
    bool filled = plan.filled;
    if ((st = field_arrays(ws)))
        goto done;
    /* the upper bounds in the march's second slot, unused by a field */
    bounds_workspace *scan = &ws->scan;
    double *traced = scan->dist + n, *rim = ws->field;
    double *bridge = plan.bridge ? ws->field + n : NULL;
    /* counts: for the paper's rule, and the source's insertion into the form */
    bool exact_geodesics = o.geodesics == GEOB_GEODESICS_EXACT;
    if ((st = bounds_march(&plan.scan, scan, source, 0,
                           o.bounds == GEOB_BOUNDS_PAPER || form->n_samples)))
        goto done;
    double x_s[FORM_MAX_DIM];
    query_insert(ws, source, scan->dist, scan->n_edges, scan->n_rim, x_s);
    const bounds_seeds seeds = {.start = ws->rim_start,
                                .seeds = ws->seeds,
                                .values = ws->seed_values};
    for (size_t v = 0; v < n; v++)
        rim[v] = INFINITY;
    /* exact geodesics are the lengths of the shortest paths: the upper bounds as they are */
    if (exact_geodesics)
        memcpy(traced, scan->dist, n * sizeof *traced);
    if (tight) {
        double scale = plan.scan.scale;
        bounds_rim_lower(&form->rim, scan->dist, scale, scan->lb);
        bounds_rim_reach(form->mesh, &form->rim, scan->lb, scan->order, scan->reach);
        if ((st = bounds_relaxed_rim(form->mesh, &form->rim, scan->reach, scale, &seeds,
                                     exact_geodesics ? scan->exact : NULL, scan->fmm, rim)))
            goto done;
    }
    if (bridge) {
        /* the same relaxation, from distances instead of their lower bounds: an estimate */
        query_near_rim(form, scan->dist, ws->near);
        bounds_rim_reach(form->mesh, &form->rim, ws->near, scan->order, scan->reach);
        if ((st = bounds_relaxed_rim(form->mesh, &form->rim, scan->reach, 1.0, &seeds, NULL,
                                     scan->fmm, bridge)))
            goto done;
    }
    if (filled && (st = query_filled_march(ws, &o, source))) /* no targets: all of it */
        goto done;
    /* the field's own march is still in scan->dist: the seeded ones used scan->fmm's
     * nodes and scan->exact's own distances */
    int n_threads = geob_threads_resolve(o.n_threads);
    if (!exact_geodesics &&
        (st = trace_field(mesh, scan->dist, source, QUERY_FIELD_TRACE_REUSE, n_threads, traced)))
        goto done;
#pragma omp parallel for num_threads(n_threads) schedule(static)
    for (size_t v = 0; v < n; v++) {
        query_facts f = {.i = source,
                         .j = (geob_id)v,
                         .b = {.fmm = scan->dist[v],
                               .traced = traced[v],
                               .rim = rim[v],
                               .n_edges = scan->n_edges[v],
                               .n_rim = scan->n_rim[v]},
                         .filled = filled ? query_filled_dist(ws, (geob_id)v) : INFINITY,
                         .bridge = bridge ? bridge[v] : INFINITY};
        if (form->n_samples) {
            memcpy(f.x_i, x_s, k * sizeof *x_s);
            if (v == source)
                memcpy(f.x_j, x_s, k * sizeof *x_s);
            else
                memcpy(f.x_j, form->vertex_coords + v * k, k * sizeof *x_s);
        }
        geob_answer a;
        query_answer(form, &plan, &f, &a);
        if (estimate)
            estimate[v] = a.estimate;
        if (lower)
            lower[v] = a.lower;
        if (upper)
            upper[v] = a.upper;
    }
done:
    geob_query_workspace_free(own);
    return st;
}
