/*
 * The bounds of a query (DESIGN.md, "the bounds"; docs/bounds.md says what each mode
 * guarantees): the allowance for the geodesics' error, the rim term of the tight lower
 * bound and its relaxed form for fields, and the interval of a pair from its facts.
 *
 * The rim term of a pair (i, j): lb_e(i) = max(0, (d(i,u) + d(i,v) - |uv|) / 2) bounds
 * from below the geodesic from i to any point of rim edge e = (u, v) (the triangle
 * inequality along the edge), with d scaled down by 1 / (1 + s) for the march's error;
 * reach_i(f) = min_e lb_e(i) + segdist(e, f), once per vertex in O(R^2) (pruned by
 * sorting lb), then min_f reach_i(f) + lb_f(j) per pair in O(R). segdist comes from the
 * mesh's rim table (mesh/rim_table.c), rounded down so that the term stays a bound.
 */
#include "bounds/bounds.h"
#include "core/vec3.h"

#include <math.h>

static double longest_edge(const mesh_rim_table *rim)
{
    double longest = 0;
    for (size_t e = 0; e < rim->n; e++)
        longest = fmax(longest, rim->len[e]);
    return longest;
}

void bounds_plan_init(bounds_plan *plan, const geob_mesh *mesh, const mesh_rim_table *rim,
                      const geob_query_options *o)
{
    double slack = o->geodesics == GEOB_GEODESICS_EXACT ? GEOB_EXACT_ROUNDING : o->fmm_slack;
    *plan = (bounds_plan){.mesh = mesh,
                          .rim = rim,
                          .mode = o->bounds,
                          .geodesics = o->geodesics,
                          .slack = slack,
                          .scale = 1 / (1 + slack)};
    plan->rim_longest = longest_edge(rim);
}

geob_status bounds_plan_create(bounds_plan *plan, const geob_mesh *mesh,
                               const geob_query_options *o)
{
    bounds_plan_init(plan, mesh, &plan->own_rim, o);
    geob_status st = mesh_rim_table_build(mesh, &plan->own_rim);
    if (st)
        bounds_plan_release(plan);
    else
        plan->rim_longest = longest_edge(plan->rim);
    return st;
}

void bounds_plan_release(bounds_plan *plan)
{
    mesh_rim_table_release(&plan->own_rim);
    plan->rim = NULL;
}

/* ---- a pair's facts ------------------------------------------------------------------ */

geob_status bounds_workspace_init(bounds_workspace *w, const bounds_plan *plan)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = mesh->n_verts, r = plan->rim->n + 1;
    geob_status st;
    *w = (bounds_workspace){0};
    if ((st = geob_fmm_workspace_create(mesh, &w->fmm)) ||
        (st = geob_exact_workspace_create(mesh, &w->exact)) ||
        (st = trace_workspace_create(mesh, &w->trace)))
        goto failed;
    if (!(w->dist = geob_alloc_array(2 * n + 1, sizeof *w->dist)) ||
        !(w->n_edges = geob_alloc_array(2 * n + 1, sizeof *w->n_edges)) ||
        !(w->n_rim = geob_alloc_array(2 * n + 1, sizeof *w->n_rim)) ||
        !(w->lb = geob_alloc_array(2 * r, sizeof *w->lb)) ||
        !(w->reach = geob_alloc_array(r, sizeof *w->reach)) ||
        !(w->order = geob_alloc_array(r, sizeof *w->order)) ||
        !(w->order_j = geob_alloc_array(r, sizeof *w->order_j))) {
        st = geob_fail(GEOB_ENOMEM, "bounds: no memory for the marches of %zu vertices", n);
        goto failed;
    }
    return GEOB_OK;
failed:
    bounds_workspace_release(w);
    return st;
}

void bounds_workspace_release(bounds_workspace *w)
{
    geob_fmm_workspace_free(w->fmm);
    geob_exact_workspace_free(w->exact);
    trace_workspace_free(w->trace);
    GEOB_FREE_ALL(w->dist, w->n_edges, w->n_rim, w->lb, w->reach, w->order, w->order_j);
    *w = (bounds_workspace){0};
}

geob_status bounds_march(const bounds_plan *plan, bounds_workspace *w, geob_id v, size_t slot,
                         bool counts)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = mesh->n_verts;
    double *dist = w->dist + slot * n;
    uint32_t *m = w->n_edges + slot * n, *m_h = w->n_rim + slot * n;
    if (plan->geodesics == GEOB_GEODESICS_EXACT)
        return geob_exact_distance(mesh, v, NULL, w->exact, dist, counts ? m : NULL,
                                   counts ? m_h : NULL);
    /* defaults: point-source update with obtuse corners unfolded */
    return geob_fmm_distance(mesh, v, NULL, w->fmm, dist, m, m_h);
}

void bounds_path(const bounds_plan *plan, bounds_workspace *w, geob_id v, size_t slot,
                 geob_id other, double *length, uint32_t *n_edges, uint32_t *n_rim)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = mesh->n_verts;
    if (plan->geodesics == GEOB_GEODESICS_EXACT) {
        geob_exact_path_info info;
        if (geob_exact_path(mesh, w->exact, other, NULL, 0, &info) != GEOB_OK)
            info = (geob_exact_path_info){.length = INFINITY}; /* cannot fail on a run of v */
        *length = info.length;
        *n_edges = info.n_edges;
        *n_rim = info.n_rim;
        return;
    }
    trace_path_length(mesh, w->dist + slot * n, v, other, w->trace, length, NULL);
    *n_edges = w->n_edges[slot * n + other];
    *n_rim = w->n_rim[slot * n + other];
}

bool bounds_takes_back_path(const bounds_plan *plan)
{
    /* exact paths both ways have the same length up to rounding: i's alone, so that a
     * pair alone need not run j's geodesics as far as i */
    return plan->geodesics != GEOB_GEODESICS_EXACT;
}

bool bounds_marches_j(const bounds_plan *plan, const bounds_facts *after_i, bool for_estimate)
{
    /* on a scan with holes: tight bounds need lb_f(j); the paper's exact pairs take the
     * shorter of the two traced paths, as its method does */
    if (plan->rim->n > 0)
        return true;
    return for_estimate && !bounds_is_exact(plan, after_i);
}

/* An exact run from v into slot `slot`, stopped at `radius`: INFINITY beyond it. */
static geob_status exact_within(const bounds_plan *plan, bounds_workspace *w, geob_id v,
                                size_t slot, double radius)
{
    geob_exact_options o;
    geob_exact_options_init(&o);
    o.stop_radius = radius;
    return geob_exact_distance(plan->mesh, v, &o, w->exact, w->dist + slot * plan->mesh->n_verts,
                               NULL, NULL);
}

/*
 * A pair alone on exact geodesics, its runs stopped as soon as nothing beyond can change
 * its answer. The answer reads the rim term only through min(rim, traced), so terms at
 * or above a bar V >= traced may be anything at or above V. V is the length of a path
 * traced down a fast march (a path: d(i, j) <= V), with the rounding allowance.
 *  - i's run stops at (V + L) / scale, L the longest rim edge: it reaches j, so the
 *    distance and the path are the whole run's; and a rim edge e it leaves unreached at
 *    an end has d(i, v) >= that radius there and d(i, u) >= the radius - |e| at the other
 *    end (the edge is a path), so lb_i(e) >= V: its terms are past the bar.
 *  - j's run needs only to reach where lb_j(f) could bring a term under V: with m the
 *    least lb_i, every term through an f it leaves unreached is >= m + that radius scaled
 *    - |f|, so it stops at (V + L - m) / scale, or is not made when that is <= 0.
 * Unreached ends leave INFINITY in lb, which is past the bar too. So the interval and
 * the exact flag are the whole runs' bit for bit. Path from i's run only: j's would be
 * the same length up to rounding, as in batches.
 */
static geob_status whole_pair(const bounds_plan *plan, bounds_workspace *w, geob_id i, geob_id j,
                              bool counts, bool for_estimate, bounds_facts *f);

static geob_status exact_pair(const bounds_plan *plan, bounds_workspace *w, geob_id i, geob_id j,
                              bounds_facts *f)
{
    const geob_mesh *mesh = plan->mesh;
    size_t n = mesh->n_verts, R = plan->rim->n;
    double path;
    *f = (bounds_facts){.rim = INFINITY, .traced_back = INFINITY};
    geob_status st = geob_fmm_distance(mesh, i, NULL, w->fmm, w->dist, NULL, NULL);
    if (st)
        return st;
    trace_path_length(mesh, w->dist, i, j, w->trace, &path, NULL);
    double bar = path * (1 + GEOB_EXACT_ROUNDING), pad = 1 + GEOB_EXACT_ROUNDING;
    double radius = (bar + plan->rim_longest) / plan->scale * pad;
    if ((st = exact_within(plan, w, i, 0, radius))) /* INFINITY: j in another component */
        return st;
    bounds_path(plan, w, i, 0, j, &f->traced, &f->n_edges, &f->n_rim);
    f->fmm = w->dist[j];
    if (f->traced > bar) /* the exact path longer than the march's: no bar to stop at */
        return whole_pair(plan, w, i, j, false, false, f);
    if (!(plan->mode == GEOB_BOUNDS_TIGHT && R > 0))
        return GEOB_OK;
    bounds_rim_lower(plan->rim, w->dist, plan->scale, w->lb);
    double least = INFINITY;
    for (size_t e = 0; e < R; e++)
        least = fmin(least, w->lb[e]);
    /* j in another component: its whole run, as for a batch */
    double radius_j =
        isfinite(radius) ? (bar + plan->rim_longest - least) / plan->scale * pad : INFINITY;
    if (radius_j > 0) {
        if ((st = exact_within(plan, w, j, 1, radius_j)))
            return st;
        bounds_rim_lower(plan->rim, w->dist + n, plan->scale, w->lb + R);
    } else {
        for (size_t e = 0; e < R; e++)
            w->lb[R + e] = INFINITY;
    }
    f->rim = bounds_rim_pair_term(mesh, plan->rim, w->lb, w->lb + R, w->order, w->order_j);
    return GEOB_OK;
}

/* Both runs whole (a form's estimate reads them), the rim term in full. */
static geob_status whole_pair(const bounds_plan *plan, bounds_workspace *w, geob_id i, geob_id j,
                              bool counts, bool for_estimate, bounds_facts *f)
{
    size_t n = plan->mesh->n_verts, R = plan->rim->n;
    geob_status st;
    *f = (bounds_facts){.rim = INFINITY, .traced_back = INFINITY};
    if ((st = bounds_march(plan, w, i, 0, counts)))
        return st;
    bounds_path(plan, w, i, 0, j, &f->traced, &f->n_edges, &f->n_rim);
    f->fmm = w->dist[j];
    if (bounds_marches_j(plan, f, for_estimate)) {
        /* each march gives a path; either is a bound, the shorter the better one; its
         * path is read before the next run */
        uint32_t m_back, m_h_back;
        if ((st = bounds_march(plan, w, j, 1, counts)))
            return st;
        if (bounds_takes_back_path(plan)) {
            bounds_path(plan, w, j, 1, i, &f->traced_back, &m_back, &m_h_back);
            f->traced = fmin(f->traced, f->traced_back);
        }
    }
    if (plan->mode == GEOB_BOUNDS_TIGHT && R > 0) {
        bounds_rim_lower(plan->rim, w->dist, plan->scale, w->lb);
        bounds_rim_lower(plan->rim, w->dist + n, plan->scale, w->lb + R);
        f->rim =
            bounds_rim_pair_term(plan->mesh, plan->rim, w->lb, w->lb + R, w->order, w->order_j);
    }
    return GEOB_OK;
}

geob_status bounds_pair(const bounds_plan *plan, bounds_workspace *w, geob_id i, geob_id j,
                        bool counts, bool for_estimate, bounds_facts *f)
{
    if (plan->geodesics == GEOB_GEODESICS_EXACT && !counts && !for_estimate && i != j)
        return exact_pair(plan, w, i, j, f);
    return whole_pair(plan, w, i, j, counts, for_estimate, f);
}

void bounds_rim_lower(const mesh_rim_table *t, const double *dist, double scale, double *lb)
{
    for (size_t e = 0; e < t->n; e++) {
        double du = dist[t->ends[2 * e]], dv = dist[t->ends[2 * e + 1]];
        lb[e] = isfinite(du) && isfinite(dv) ? fmax(0.0, 0.5 * (scale * (du + dv) - t->len[e]))
                                             : INFINITY;
    }
}

/* Indices 0..n-1 ordered by key, ascending: a shell sort, with no comparator context
 * and no allocation. */
static void order_by(const double *key, size_t n, uint32_t *order)
{
    for (size_t i = 0; i < n; i++)
        order[i] = (uint32_t)i;
    static const size_t gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
    for (size_t g = 0; g < sizeof gaps / sizeof *gaps; g++)
        for (size_t i = gaps[g]; i < n; i++) {
            uint32_t x = order[i];
            size_t j = i;
            while (j >= gaps[g] && key[order[j - gaps[g]]] > key[x]) {
                order[j] = order[j - gaps[g]];
                j -= gaps[g];
            }
            order[j] = x;
        }
}

void bounds_rim_reach(const geob_mesh *mesh, const mesh_rim_table *t, const double *lb,
                      uint32_t *order, double *reach)
{
    size_t n = t->n;
    order_by(lb, n, order);
    for (size_t f = 0; f < n; f++) {
        double best = lb[f]; /* e = f: out and back in through one edge */
        for (size_t k = 0; k < n; k++) {
            size_t e = order[k];
            if (!(lb[e] < best))
                break; /* sorted: no later e can beat it */
            double c = lb[e] + mesh_rim_gap(mesh, t, e, f);
            if (c < best)
                best = c;
        }
        reach[f] = best;
    }
}

double bounds_rim_pair_term(const geob_mesh *mesh, const mesh_rim_table *t, const double *lb_i,
                            const double *lb_j, uint32_t *order_i, uint32_t *order_j)
{
    size_t n = t->n;
    if (n == 0)
        return INFINITY;
    double best = INFINITY;
    for (size_t f = 0; f < n; f++)
        best = fmin(best, lb_i[f] + lb_j[f]); /* e = f */
    order_by(lb_i, n, order_i);
    order_by(lb_j, n, order_j);
    /* rounding is monotone and gaps are >= 0, so (lb_i(e) + gap) + lb_j(f) is never below
     * lb_i(e) + lb_j(f): once that reaches best, nothing later in the order can beat it */
    for (size_t a = 0; a < n; a++) {
        size_t e = order_i[a];
        if (!(lb_i[e] + lb_j[order_j[0]] < best))
            break;
        for (size_t b = 0; b < n; b++) {
            size_t f = order_j[b];
            if (!(lb_i[e] + lb_j[f] < best))
                break;
            double c = (lb_i[e] + mesh_rim_gap(mesh, t, e, f)) + lb_j[f];
            if (c < best)
                best = c;
        }
    }
    return best;
}

double bounds_rim_term(const mesh_rim_table *t, const double *reach_i, const double *lb_j)
{
    double best = INFINITY;
    for (size_t f = 0; f < t->n; f++)
        best = fmin(best, reach_i[f] + lb_j[f]);
    return best;
}

/* The relaxed rim term from the source's reach: min over rim vertices u of K(u) +
 * c d(u, v), K(u) = min over rim edges f at u of reach(f) - |f| / 2, by one march from
 * the rim vertices (exact geodesics with `exact`; else fast marching), u starting at
 * K(u) / c. c = 1 / (1 + s) allows for the march's distances running up to s long
 * (c = 1: an estimate, not a bound). */
geob_status bounds_relaxed_rim(const geob_mesh *mesh, const mesh_rim_table *t, const double *reach,
                               double c, const bounds_seeds *scratch, geob_exact_workspace *exact,
                               geob_fmm_workspace *fmm, double *rim)
{
    size_t n = mesh->n_verts;
    geob_status st;
    /* per vertex, all INFINITY between calls */
    double *start = scratch->start;
    geob_id *seeds = scratch->seeds;
    double *values = scratch->values;
    double floor = INFINITY; /* min_f reach(f): the rim term is never below it */
    for (size_t f = 0; f < t->n; f++) {
        floor = fmin(floor, reach[f]);
        for (int end = 0; end < 2; end++) {
            geob_id u = t->ends[2 * f + end];
            start[u] = fmin(start[u], (reach[f] - 0.5 * t->len[f]) / c);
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
    if (exact) {
        if (n_seeds && (st = exact_run_seeded(mesh, seeds, values, n_seeds, INFINITY, exact)))
            return st;
        for (size_t v = 0; v < n; v++)
            rim[v] = fmax(n_seeds ? c * (exact->dist[v] + low) : INFINITY, floor);
        return GEOB_OK;
    }
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fmm_march how;
    if ((st = fmm_march_for(mesh, &fo, fmm, &how)))
        return st;
    fmm_run_seeded(mesh, seeds, values, n_seeds, &how, fmm);
    for (size_t v = 0; v < n; v++) {
        double e =
            fmm_reached(fmm, (geob_id)v) ? c * (fmm_reached_dist(fmm, (geob_id)v) + low) : INFINITY;
        rim[v] = fmax(e, floor);
    }
    return GEOB_OK;
}

bool bounds_is_exact(const bounds_plan *plan, const bounds_facts *f)
{
    if (plan->mode == GEOB_BOUNDS_PAPER)
        return isfinite(f->traced) && f->n_rim == 0; /* the paper's rule, a heuristic */
    /* a path on the scan no longer than every path that might cross a hole: the rim
     * term is built from distances scaled down for their error, the path's length is
     * certified */
    return isfinite(f->traced) && f->traced <= f->rim;
}

bool bounds_interval(const bounds_plan *plan, const bounds_facts *f, double euclid, double *lower,
                     double *upper)
{
    bool exact = bounds_is_exact(plan, f);
    /* the path's length, summed in floating point, may round below the real length by
     * about 1e-15 of it: rounded up by the same allowance the lower bound gets (INFINITY
     * across components) */
    *upper = f->traced * (1 + GEOB_EXACT_ROUNDING);
    if (plan->mode == GEOB_BOUNDS_PAPER) {
        /* the paper's rule for exact pairs: the interval a point (up to rounding); else
         * a straight path, equal to the chord up to rounding */
        *lower = exact ? f->traced : fmin(euclid, *upper);
        return exact;
    }
    /* the scan's geodesic is at most the path and about the marching value: the smaller
     * of the two, less the allowance for the geodesics' error, stays below it */
    double held = fmin(fmin(f->fmm, f->traced) / (1 + plan->slack), f->rim);
    *lower = fmin(fmax(euclid, isfinite(held) ? held : euclid), *upper);
    return exact;
}

void bounds_answer(const bounds_plan *plan, geob_id i, geob_id j, const bounds_facts *f,
                   geob_answer *a)
{
    const double *xyz = plan->mesh->xyz;
    double euclid = vec3_dist(xyz + 3 * (size_t)i, xyz + 3 * (size_t)j);
    *a = (geob_answer){.i = i,
                       .j = j,
                       .holed_geodesic = f->traced,
                       .fmm_distance = f->fmm,
                       .n_edges = f->n_edges,
                       .n_rim = f->n_rim,
                       .source = GEOB_SOURCE_SCAN};
    if (i == j) {
        a->estimate = a->lower = a->upper = a->error_bound = 0.0;
        a->exact = 1;
        return;
    }
    a->exact = bounds_interval(plan, f, euclid, &a->lower, &a->upper);
    if (plan->mode == GEOB_BOUNDS_PAPER && a->exact) {
        /* the paper's rule: error bound 0, the interval a point */
        a->estimate = a->upper;
        a->error_bound = 0.0;
        return;
    }
    double raw = fmin(f->fmm, f->traced);
    if (!isfinite(raw))
        raw = a->lower; /* a closed component apart from i's: nothing better is known */
    a->estimate = fmin(fmax(raw, a->lower), a->upper);
    a->error_bound = bounds_error_bound(a->estimate, a->lower, a->upper);
}

double bounds_error_bound(double estimate, double lower, double upper)
{
    if (!isfinite(upper) || !(estimate > 0))
        return INFINITY;
    return fmax(fabs(estimate - lower), fabs(upper - estimate)) / estimate;
}
