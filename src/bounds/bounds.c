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

#include <math.h>

double bounds_slack(const geob_query_options *o)
{
    return o->geodesics == GEOB_GEODESICS_EXACT ? GEOB_EXACT_ROUNDING : o->fmm_slack;
}

double bounds_scale(const geob_query_options *o)
{
    return 1 / (1 + bounds_slack(o));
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
geob_status bounds_relaxed_rim(const geob_mesh *mesh, const mesh_rim_table *t,
                               const double *reach, double c, const bounds_seeds *scratch,
                               geob_exact_workspace *exact, geob_fmm_workspace *fmm,
                               double *rim)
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
        double e = fmm_reached(fmm, (geob_id)v) ? c * (fmm_reached_dist(fmm, (geob_id)v) + low)
                                                : INFINITY;
        rim[v] = fmax(e, floor);
    }
    return GEOB_OK;
}

bool bounds_is_exact(const geob_query_options *o, const bounds_facts *f)
{
    if (o->bounds == GEOB_BOUNDS_PAPER)
        return isfinite(f->traced) && f->n_rim == 0; /* the paper's rule, a heuristic */
    /* a path on the scan no longer than every path that might cross a hole: the rim
     * term is built from distances scaled down for their error, the path's length is
     * certified */
    return isfinite(f->traced) && f->traced <= f->rim;
}

bool bounds_interval(const geob_query_options *o, const bounds_facts *f, double euclid,
                     double *lower, double *upper)
{
    bool exact = bounds_is_exact(o, f);
    /* the path's length, summed in floating point, may round below the real length by
     * about 1e-15 of it: rounded up by the same allowance the lower bound gets (INFINITY
     * across components) */
    *upper = f->traced * (1 + GEOB_EXACT_ROUNDING);
    if (o->bounds == GEOB_BOUNDS_PAPER) {
        /* the paper's rule for exact pairs: the interval a point (up to rounding); else
         * a straight path, equal to the chord up to rounding */
        *lower = exact ? f->traced : fmin(euclid, *upper);
        return exact;
    }
    /* the scan's geodesic is at most the path and about the marching value: the smaller
     * of the two, less the allowance for the geodesics' error, stays below it */
    double held = fmin(fmin(f->fmm, f->traced) / (1 + bounds_slack(o)), f->rim);
    *lower = fmin(fmax(euclid, isfinite(held) ? held : euclid), *upper);
    return exact;
}
