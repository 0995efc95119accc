/*
 * The bounds of a query, from the scan alone (DESIGN.md, "the bounds"; docs/bounds.md
 * says what each mode guarantees): the allowance for the geodesics' error, the rim
 * term of the tight lower bound and its relaxed form for fields, the interval of a pair
 * from its facts, and the paths traced down fast marching's fields that give the upper
 * bounds (bounds/trace.h). Private to the library.
 *
 * Nothing here reads a form, a fill or an estimate: the module includes neither
 * form.h nor fill.h (CTest test_modules checks it), so that the interval of a pair
 * cannot depend on how its estimate is made. query/ adds the estimate and the clamp.
 */
#ifndef GEOB_BOUNDS_H
#define GEOB_BOUNDS_H

#include "bounds/trace.h"
#include "exact/exact.h"
#include "fmm/fmm.h"
#include "mesh/mesh.h"

/* What a pair's bounds are made of, all from the scan. */
typedef struct bounds_facts {
    double fmm;         /* the marching value of the geodesic (fast marching or exact) */
    double traced;      /* the path traced from j down i's geodesics; then the shorter of
                         * that and traced_back where j is marched too */
    double traced_back; /* the path from i down j's geodesics (batches) */
    double rim;         /* the rim term R_ij; INFINITY when not computed or no rim */
    uint32_t n_edges, n_rim; /* the path's counts m, m_h */
} bounds_facts;

/* The allowance s for the geodesics' error: fmm_slack, or GEOB_EXACT_ROUNDING; and
 * 1 / (1 + s), which scales distances down to lower bounds. */
double bounds_slack(const geob_query_options *o);
double bounds_scale(const geob_query_options *o);

/* lb_e = max(0, (scale (dist(u) + dist(v)) - |uv|) / 2) for every rim edge e = (u, v)
 * from one march's distances (INFINITY if unreachable); scale = 1 / (1 + s) allows
 * for distances up to s too long. */
void bounds_rim_lower(const mesh_rim_table *table, const double *dist, double scale, double *lb);
/* reach(f) = min_e lb(e) + segdist(e, f); order: table->n scratch. */
void bounds_rim_reach(const geob_mesh *mesh, const mesh_rim_table *table, const double *lb,
                      uint32_t *order, double *reach);
/* The rim term min_f reach_i(f) + lb_j(f). */
double bounds_rim_term(const mesh_rim_table *table, const double *reach_i, const double *lb_j);
/* The same term for one pair, without reach_i: min over e, f of lb_i(e) + segdist(e, f) +
 * lb_j(f), bit for bit as reach and term give it, pruned by sorting both; order_i and
 * order_j: table->n scratch each. */
double bounds_rim_pair_term(const geob_mesh *mesh, const mesh_rim_table *table,
                            const double *lb_i, const double *lb_j, uint32_t *order_i,
                            uint32_t *order_j);

/* Scratch of the relaxed rim term: start, one value a vertex (all INFINITY between
 * calls); seeds and values, 2 table->n each. */
typedef struct bounds_seeds {
    double *start;
    geob_id *seeds;
    double *values;
} bounds_seeds;
/* The relaxed rim term of a field from its source's reach, at every vertex (see
 * bounds.c): on exact geodesics with `exact` (its workspace's last run is then this
 * march), else by fast marching in `fmm`. */
geob_status bounds_relaxed_rim(const geob_mesh *mesh, const mesh_rim_table *table,
                               const double *reach, double c, const bounds_seeds *scratch,
                               geob_exact_workspace *exact, geob_fmm_workspace *fmm,
                               double *rim);

/* Whether the scan's geodesic is the answer (the facts' fmm, traced, rim, n_rim set). */
bool bounds_is_exact(const geob_query_options *o, const bounds_facts *f);
/* The pair's interval [lower, upper] from its facts and the chord |p_i - p_j|; returns
 * bounds_is_exact(). */
bool bounds_interval(const geob_query_options *o, const bounds_facts *f, double euclid,
                     double *lower, double *upper);

#endif
