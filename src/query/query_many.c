/*
 * Batches of pairs and the field from one vertex (see query.c for the bounds).
 *
 * Pairs: the distinct vertices are marched once each, on all threads (one query
 * workspace per thread); a vertex's march serves the pairs it starts (their geodesic,
 * counts and traced path) and those it ends (the path traced the other way), and
 * leaves behind its position in the form and its rim lower bounds, so that a second
 * pass can assemble every answer in O(R) each.
 * Field: see geob_query_field() in geobound.h.
 */
#include "query/query.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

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
static void group_pairs(const geob_id *verts, size_t n_slots, const geob_id *pairs,
                        size_t n_pairs, int col, size_t *first, size_t *by)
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

geob_status geob_query_pairs(const geob_form *form, const geob_id *pairs, size_t n_pairs,
                             const geob_query_options *options, geob_answer *answers)
{
    geob_status st = GEOB_OK;
    geob_query_options o;
    geob_id *verts = NULL;
    size_t *first = NULL, *by_owner = NULL, *first_back = NULL, *by_partner = NULL;
    double *lb = NULL, *reach = NULL, *x = NULL;
    query_facts *facts = NULL;
    geob_query_workspace **ws = NULL;
    int n_threads = 0;
    if (!form || (n_pairs && (!pairs || !answers)))
        return geob_fail(GEOB_EINVAL, "geob_query_pairs: %s is NULL",
                         !form ? "form" : !pairs ? "pairs" : "answers");
    if ((st = query_take_options(options, &o)))
        return st;
    for (size_t p = 0; p < n_pairs; p++) {
        char where[64];
        snprintf(where, sizeof where, "query: pair %zu: ", p);
        if ((st = query_check_ids(form, pairs[2 * p], pairs[2 * p + 1], where)))
            return st;
    }
    if (n_pairs == 0)
        return GEOB_OK;

    /* the distinct vertices, and the pairs each starts */
    size_t n_ids = 2 * n_pairs, n_slots = 0, R = form->rim.n, k = (size_t)form->dim;
    if (!(verts = geob_alloc_array(n_ids, sizeof *verts))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for %zu pairs", n_pairs);
        goto done;
    }
    memcpy(verts, pairs, n_ids * sizeof *verts);
    qsort(verts, n_ids, sizeof *verts, compare_ids);
    for (size_t t = 0; t < n_ids; t++)
        if (t == 0 || verts[t] != verts[n_slots - 1])
            verts[n_slots++] = verts[t];
    if (!(first = geob_calloc(n_slots + 1, sizeof *first)) ||
        !(by_owner = geob_alloc_array(n_pairs, sizeof *by_owner)) ||
        !(first_back = geob_calloc(n_slots + 1, sizeof *first_back)) ||
        !(by_partner = geob_alloc_array(n_pairs, sizeof *by_partner)) ||
        !(lb = geob_alloc_array(n_slots * (R + 1), sizeof *lb)) ||
        !(reach = geob_alloc_array(n_slots * (R + 1), sizeof *reach)) ||
        !(x = geob_alloc_array(n_slots, k * sizeof *x)) ||
        !(facts = geob_alloc_array(n_pairs, sizeof *facts))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for %zu vertices of %zu pairs", n_slots,
                       n_pairs);
        goto done;
    }
    group_pairs(verts, n_slots, pairs, n_pairs, 0, first, by_owner);
    group_pairs(verts, n_slots, pairs, n_pairs, 1, first_back, by_partner);

    n_threads = geob_threads_resolve(o.n_threads);
    if ((size_t)n_threads > n_slots)
        n_threads = (int)n_slots;
    if (!(ws = geob_calloc((size_t)n_threads, sizeof *ws))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for %d workspaces", n_threads);
        goto done;
    }
    for (int t = 0; t < n_threads; t++)
        if ((st = geob_query_workspace_create(form, &ws[t])))
            goto done;

    const geob_mesh *mesh = form->mesh;
    const bool tight = o.bounds == GEOB_BOUNDS_TIGHT && R > 0;
    int canceled = 0;
    size_t n_done = 0;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user);
#pragma omp parallel num_threads(n_threads)
    {
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
        geob_query_workspace *w = ws[me];
#pragma omp for schedule(dynamic, 1)
        for (size_t s = 0; s < n_slots; s++) {
            int stop;
#pragma omp atomic read
            stop = canceled;
            if (stop)
                continue;
            geob_id v = verts[s];
            query_march(w, v, 0);
            query_insert(w, v, w->dist, w->n_edges, w->n_rim, x + s * k);
            if (tight) {
                mesh_rim_lower(&form->rim, w->dist, lb + s * (R + 1));
                if (first[s + 1] > first[s])
                    mesh_rim_reach(form->mesh, &form->rim, lb + s * (R + 1), w->order, reach + s * (R + 1));
            }
            for (size_t t = first[s]; t < first[s + 1]; t++) {
                size_t p = by_owner[t];
                geob_id j = pairs[2 * p + 1];
                query_facts *f = &facts[p];
                f->i = v;
                f->j = j;
                f->fmm = w->dist[j];
                f->n_edges = w->n_edges[j];
                f->n_rim = w->n_rim[j];
                trace_path_length(mesh, w->dist, v, j, w->trace, &f->traced, NULL);
            }
            /* the pairs v ends: their path traced the other way, in v's march (a
             * field of facts apart from the one the owner's thread writes) */
            for (size_t t = first_back[s]; t < first_back[s + 1]; t++) {
                size_t p = by_partner[t];
                trace_path_length(mesh, w->dist, v, pairs[2 * p], w->trace,
                                  &facts[p].traced_back, NULL);
            }
            size_t done_now;
#pragma omp atomic capture
            done_now = ++n_done;
            if (me == 0 &&
                geob_pacer_offer(&pacer, GEOB_STAGE_QUERY, (double)done_now / (double)n_slots)) {
#pragma omp atomic write
                canceled = 1;
            }
        }
    }
    if (canceled) {
        st = geob_fail(GEOB_ECANCELED, "query: canceled after %zu of %zu vertices", n_done,
                       n_slots);
        goto done;
    }
#pragma omp parallel for num_threads(n_threads) schedule(static)
    for (size_t p = 0; p < n_pairs; p++) {
        query_facts *f = &facts[p];
        size_t si = slot_of(verts, n_slots, f->i), sj = slot_of(verts, n_slots, f->j);
        memcpy(f->x_i, x + si * k, k * sizeof *x);
        memcpy(f->x_j, x + sj * k, k * sizeof *x);
        f->rim = tight ? mesh_rim_term(&form->rim, reach + si * (R + 1), lb + sj * (R + 1)) : INFINITY;
        f->traced = fmin(f->traced, f->traced_back);
        query_answer(form, &o, f, &answers[p]);
    }
done:
    for (int t = 0; ws && t < n_threads; t++)
        geob_query_workspace_free(ws[t]);
    geob_free(ws);
    geob_free(verts);
    geob_free(first);
    geob_free(by_owner);
    geob_free(first_back);
    geob_free(by_partner);
    geob_free(lb);
    geob_free(reach);
    geob_free(x);
    geob_free(facts);
    return st;
}

/* The relaxed rim term from the source's reach: one march from the rim vertices,
 * vertex u starting at K(u) = min over rim edges f at u of reach(f) - |f| / 2. */
static geob_status relaxed_rim_terms(const geob_form *form, const double *reach,
                                     geob_fmm_workspace *fws, double *rim)
{
    const geob_mesh *mesh = form->mesh;
    const mesh_rim_table *t = &form->rim;
    size_t n = mesh->n_verts;
    geob_status st = GEOB_OK;
    double *start = geob_alloc_array(n + 1, sizeof *start);
    geob_id *seeds = geob_alloc_array(2 * t->n + 1, sizeof *seeds);
    double *values = geob_alloc_array(2 * t->n + 1, sizeof *values);
    if (!start || !seeds || !values) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for the rim seeds");
        goto done;
    }
    double floor = INFINITY; /* min_f reach(f): the rim term is never below it */
    for (size_t v = 0; v < n; v++)
        start[v] = INFINITY;
    for (size_t f = 0; f < t->n; f++) {
        floor = fmin(floor, reach[f]);
        for (int end = 0; end < 2; end++) {
            geob_id u = t->ends[2 * f + end];
            start[u] = fmin(start[u], reach[f] - 0.5 * t->len[f]);
        }
    }
    size_t n_seeds = 0;
    double low = INFINITY;
    for (size_t f = 0; f < t->n; f++)
        for (int end = 0; end < 2; end++) {
            geob_id u = t->ends[2 * f + end];
            if (isfinite(start[u])) {
                seeds[n_seeds] = u;
                values[n_seeds++] = start[u];
                low = fmin(low, start[u]);
                start[u] = INFINITY; /* each vertex seeded once */
            }
        }
    for (size_t s = 0; s < n_seeds; s++)
        values[s] -= low; /* march from values >= 0; shifted back below */
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fmm_march how;
    if ((st = fmm_march_for(mesh, &fo, fws, &how)))
        goto done;
    fmm_run_seeded(mesh, seeds, values, n_seeds, &how, fws);
    for (size_t v = 0; v < n; v++) {
        double e = fmm_reached(fws, (geob_id)v) ? fws->node[v].dist + low : INFINITY;
        rim[v] = fmax(e, floor);
    }
done:
    geob_free(start);
    geob_free(seeds);
    geob_free(values);
    return st;
}

geob_status geob_query_field(const geob_form *form, geob_id source,
                             const geob_query_options *options, double *estimate, double *lower,
                             double *upper)
{
    geob_status st;
    geob_query_options o;
    geob_query_workspace *ws = NULL;
    double *traced = NULL, *rim = NULL;
    if (!form)
        return geob_fail(GEOB_EINVAL, "geob_query_field: form is NULL");
    if ((st = query_take_options(options, &o)) ||
        (st = query_check_ids(form, source, source, "query: source: ")))
        return st;
    const geob_mesh *mesh = form->mesh;
    size_t n = mesh->n_verts, R = form->rim.n, k = (size_t)form->dim;
    bool tight = o.bounds == GEOB_BOUNDS_TIGHT && R > 0;
    if ((st = geob_query_workspace_create(form, &ws)))
        return st;
    if (!(traced = geob_alloc_array(n + 1, sizeof *traced)) ||
        !(rim = geob_alloc_array(n + 1, sizeof *rim))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for a field of %zu vertices", n);
        goto done;
    }
    query_march(ws, source, 0);
    double x_s[FORM_MAX_DIM];
    query_insert(ws, source, ws->dist, ws->n_edges, ws->n_rim, x_s);
    for (size_t v = 0; v < n; v++)
        rim[v] = INFINITY;
    if (tight) {
        mesh_rim_lower(&form->rim, ws->dist, ws->lb);
        mesh_rim_reach(form->mesh, &form->rim, ws->lb, ws->order, ws->reach);
        if ((st = relaxed_rim_terms(form, ws->reach, ws->fmm, rim)))
            goto done;
    }
    /* the field's own march is still in ws->dist: the seeded one used ws->fmm's nodes */
    int n_threads = geob_threads_resolve(o.n_threads);
    if ((st = trace_field(mesh, ws->dist, source, 16, n_threads, traced)))
        goto done;
#pragma omp parallel for num_threads(n_threads) schedule(static)
    for (size_t v = 0; v < n; v++) {
        query_facts f = {.i = source, .j = (geob_id)v, .fmm = ws->dist[v], .traced = traced[v],
                         .rim = rim[v], .n_edges = ws->n_edges[v], .n_rim = ws->n_rim[v]};
        memcpy(f.x_i, x_s, k * sizeof *x_s);
        if (v == source)
            memcpy(f.x_j, x_s, k * sizeof *x_s);
        else
            memcpy(f.x_j, form->vertex_coords + v * k, k * sizeof *x_s);
        geob_answer a;
        query_answer(form, &o, &f, &a);
        if (estimate)
            estimate[v] = a.estimate;
        if (lower)
            lower[v] = a.lower;
        if (upper)
            upper[v] = a.upper;
    }
done:
    geob_free(traced);
    geob_free(rim);
    geob_query_workspace_free(ws);
    return st;
}
