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

/* The default fmm_slack: fast marching ran up to 3.64 % long on the evaluation cases'
 * pairs (bench_query --case), and 5 % covers that with a margin; rim vertices just
 * behind a bend can run longer (bench_bounds, docs/bounds.md). */
#define BOUNDS_FMM_SLACK 0.05

/* The query options' defaults (geob_query_options_init), and a validated copy of the
 * caller's options, every field checked (GEOB_EINVAL naming it): queries on a form and
 * on a scan alone take the same options. */
extern const geob_query_options bounds_defaults;
geob_status bounds_take_options(const geob_query_options *user, geob_query_options *o);

/* The scan's side of every query, settled once from the scan and the options, as FFTW
 * settles a plan: the mesh, its rim table, which bounds on which geodesics, and the
 * allowance for their error. Immutable once made: threads share one. */
typedef struct bounds_plan {
    const geob_mesh *mesh;
    const mesh_rim_table *rim; /* the scan's rim table: own_rim, or a form's */
    mesh_rim_table own_rim;    /* made by bounds_plan_create; empty otherwise */
    geob_bounds mode;          /* GEOB_BOUNDS_TIGHT or GEOB_BOUNDS_PAPER */
    geob_geodesics geodesics;  /* the marches: exact or fast marching */
    double slack;              /* s: fmm_slack, or GEOB_EXACT_ROUNDING on exact geodesics */
    double scale;              /* 1 / (1 + s), which scales distances down to lower bounds */
    double rim_longest;        /* the longest rim edge (0 without a rim): how far beyond a
                                * pair's path an exact run must reach for its rim term */
} bounds_plan;

/* The plan of options o (validated already) on mesh and its rim table, kept by the
 * caller (a form's): nothing to release. */
void bounds_plan_init(bounds_plan *plan, const geob_mesh *mesh, const mesh_rim_table *rim,
                      const geob_query_options *o);
/* A plan with a rim table of its own, built from the mesh: GEOB_ENOMEM, GEOB_ELIMIT;
 * release it with bounds_plan_release. */
geob_status bounds_plan_create(bounds_plan *plan, const geob_mesh *mesh,
                               const geob_query_options *o);
void bounds_plan_release(bounds_plan *plan);

/* What a pair's bounds are made of, all from the scan. */
typedef struct bounds_facts {
    double fmm;              /* the marching value of the geodesic (fast marching or exact) */
    double traced;           /* the path traced from j down i's geodesics; then the shorter of
                         * that and traced_back where j is marched too */
    double traced_back;      /* the path from i down j's geodesics (batches) */
    double rim;              /* the rim term R_ij; INFINITY when not computed or no rim */
    uint32_t n_edges, n_rim; /* the path's counts m, m_h */
} bounds_facts;

/* One thread's scratch for the scan's marches: two slots of per-vertex geodesics and
 * counts (a pair's ends, i in 0 and j in 1), two of rim lower bounds, and the orders
 * and reach of the rim term. */
typedef struct bounds_workspace {
    geob_fmm_workspace *fmm;
    geob_exact_workspace *exact; /* its last run is the last exact bounds_march() */
    trace_workspace *trace;
    double *dist;              /* 2 slots of n_verts */
    uint32_t *n_edges, *n_rim; /* 2 slots of n_verts: the paths' counts m, m_h */
    double *lb;                /* 2 slots of the rim's n: rim lower bounds */
    double *reach;             /* the rim's n: reach_i(f) */
    uint32_t *order, *order_j; /* the rim's n each */
} bounds_workspace;

/* GEOB_ENOMEM (w then released); w zeroed before, or released. */
geob_status bounds_workspace_init(bounds_workspace *w, const bounds_plan *plan);
void bounds_workspace_release(bounds_workspace *w);

/* The geodesics from v on the scan into slot 0 or 1 of w's dist, n_edges, n_rim; exact
 * geodesics count the paths (n_edges, n_rim) only with `counts` (that doubles the
 * cost). GEOB_ENOMEM, GEOB_ELIMIT (exact windows), GEOB_ECANCELED never (no progress). */
geob_status bounds_march(const bounds_plan *plan, bounds_workspace *w, geob_id v, size_t slot,
                         bool counts);
/* The path on the scan from `other` to v, in v's geodesics (slot; exact: w->exact's last
 * run must be v's): its length, and its edge and rim edge counts. */
void bounds_path(const bounds_plan *plan, bounds_workspace *w, geob_id v, size_t slot,
                 geob_id other, double *length, uint32_t *n_edges, uint32_t *n_rim);
/* Whether a pair is marched from j too, given the facts of i's march (rim INFINITY):
 * always on a scan with holes (the rim term needs lb_f(j)); else where its estimate
 * wants j (`for_estimate`) and the pair is not exact. Then the path traced in j's march
 * is taken too, alone and in batches, so that a pair's bounds do not depend on the
 * batch it comes in. */
bool bounds_marches_j(const bounds_plan *plan, const bounds_facts *after_i, bool for_estimate);
/* Whether the shorter of the two paths is taken where j is marched (fast marching's
 * paths differ), or i's alone (exact geodesics: both the same length up to rounding). */
bool bounds_takes_back_path(const bounds_plan *plan);
/* A pair's facts, i's geodesics left in slot 0 and j's in slot 1 where j is marched
 * (bounds_marches_j with for_estimate): the marching value, the
 * shorter of the two traced paths, the rim term on tight bounds. `counts`: every
 * vertex's path counts too, on exact geodesics (for the form). Status of bounds_march. */
geob_status bounds_pair(const bounds_plan *plan, bounds_workspace *w, geob_id i, geob_id j,
                        bool counts, bool for_estimate, bounds_facts *f);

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
double bounds_rim_pair_term(const geob_mesh *mesh, const mesh_rim_table *table, const double *lb_i,
                            const double *lb_j, uint32_t *order_i, uint32_t *order_j);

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
                               geob_exact_workspace *exact, geob_fmm_workspace *fmm, double *rim);

/* Whether intervals on `mesh` under options o (validated) are guaranteed, for an
 * answer flagged `exact` or not (geob_answer_certified says which). */
bool bounds_certified(const geob_mesh *mesh, const geob_query_options *o, bool exact);

/* Whether the scan's geodesic is the answer (the facts' fmm, traced, rim, n_rim set). */
bool bounds_is_exact(const bounds_plan *plan, const bounds_facts *f);
/* The pair's interval [lower, upper] from its facts and the chord |p_i - p_j|; returns
 * bounds_is_exact(). */
bool bounds_interval(const bounds_plan *plan, const bounds_facts *f, double euclid, double *lower,
                     double *upper);
/* The answer of the scan alone for the pair (i, j) from its facts: the interval, and the
 * scan's geodesic clamped into it as the estimate (source GEOB_SOURCE_SCAN); a pair
 * flagged exact keeps it whatever estimates the other pairs. */
void bounds_answer(const bounds_plan *plan, geob_id i, geob_id j, const bounds_facts *f,
                   geob_answer *a);
/* e = max(|d - lower|, |upper - d|) / d; INFINITY where upper is or d is not > 0. */
double bounds_error_bound(double estimate, double lower, double upper);

#endif
