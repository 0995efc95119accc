/*
 * Query internals shared by the pair, batch and field queries. Private to the library.
 */
#ifndef GEOB_QUERY_H
#define GEOB_QUERY_H

#include "exact/exact.h"
#include "form/form.h"
#include "query/trace.h"

/* The default fmm_slack: fast marching ran up to 3.64 % long on the evaluation cases
 * (bench_query --case, docs/bounds.md), and 5 % covers that with a margin. */
#define QUERY_FMM_SLACK 0.05

struct geob_query_workspace {
    const geob_form *form;
    geob_fmm_workspace *fmm;
    geob_exact_workspace *exact; /* its last run is the last exact query_march() */
    trace_workspace *trace;
    double *dist;           /* 2 slots of n_verts: the marches from i and from j */
    uint32_t *n_edges, *n_rim;
    double *lb;             /* 2 slots of n_rim: rim lower bounds of i and of j */
    double *reach;          /* n_rim: reach_i(f) */
    uint32_t *order, *order_j; /* n_rim each */
    double *delta_r, *weight_r; /* n_samples: one vertex's geodesics to the samples */
    geob_fmm_workspace *filled_fmm; /* marches on the filled mesh; NULL without a fill */
    uint8_t *is_target;     /* the filled mesh's n_verts, all 0 between marches */
    geob_id *targets;       /* the flagged targets (distinct) */
    size_t n_targets;
    double *near;           /* 2 slots of n_rim: d_e(v) of the bridge, for i and for j */
    double scratch[2 * FORM_MAX_DIM];
    form_gower gower;
};

/* What an answer is made of. */
typedef struct query_facts {
    geob_id i, j;
    double x_i[FORM_MAX_DIM], x_j[FORM_MAX_DIM]; /* positions in the form */
    double fmm;     /* fast marching's delta_ij */
    double traced;  /* the shorter of the paths traced j -> i and i -> j */
    double traced_back; /* batches: the path i -> j, traced in j's march */
    double rim;     /* the rim term R_ij; INFINITY when not computed or no rim */
    double filled;  /* the geodesic on the filled mesh; INFINITY when not computed */
    double bridge;  /* the bridge estimate; INFINITY when not computed */
    uint32_t n_edges, n_rim;
} query_facts;

/* Validated copy of the caller's options. */
geob_status query_take_options(const geob_query_options *user, geob_query_options *o);
/* GEOB_EINVAL unless i and j are vertices of the form's mesh; `where` starts the message. */
geob_status query_check_ids(const geob_form *form, geob_id i, geob_id j, const char *where);

/* The geodesics from v on the scan (fast marching or exact, as o says) into slot 0 or 1
 * of ws's dist, n_edges, n_rim; exact geodesics count the paths (n_edges, n_rim) only
 * with `counts` (that doubles the cost). GEOB_ENOMEM, GEOB_ELIMIT (exact windows). */
geob_status query_march(geob_query_workspace *ws, const geob_query_options *o, geob_id v,
                        size_t slot, bool counts);
/* The path on the scan from `other` to v, in v's geodesics (slot; exact: ws->exact's last
 * run must be v's): its length, and its edge and rim edge counts. */
void query_path(geob_query_workspace *ws, const geob_query_options *o, geob_id v, size_t slot,
                geob_id other, double *length, uint32_t *n_edges, uint32_t *n_rim);
/* The allowance s for the geodesics' error: fmm_slack, or GEOB_EXACT_ROUNDING. */
double query_slack(const geob_query_options *o);
/* v's position in the form from its march (samples keep theirs). */
void query_insert(geob_query_workspace *ws, geob_id v, const double *dist, const uint32_t *m,
                  const uint32_t *m_h, double *x);
/* GEOB_EINVAL if the options ask of the form what it does not have. */
geob_status query_check_form(const geob_form *form, const geob_query_options *o);
/* Whether the scan's geodesic is the answer (the facts' fmm, traced, rim, n_rim set). */
bool query_is_exact(const geob_query_options *o, const query_facts *f);
/* Whether a pair that is not exact needs the filled mesh's geodesic, or the bridge
 * (the pair's upper bound infinite). */
bool query_wants_filled(const geob_form *form, const geob_query_options *o);
bool query_wants_bridge(const geob_form *form, const geob_query_options *o);
/* Whether the estimate of a pair that is not exact comes from the form (so the pair's
 * vertices must be inserted): connected = its upper bound is finite. */
bool query_needs_form(const geob_form *form, const geob_query_options *o, bool connected);
/* Geodesics on the filled mesh: flag the targets (scan ids), then march from v until
 * every flagged target is settled (all vertices when none is) and read the values
 * (INFINITY where unreachable) until the next march. The flags are cleared by the march. */
void query_filled_flag(geob_query_workspace *ws, geob_id target);
void query_filled_march(geob_query_workspace *ws, geob_id v);
double query_filled_dist(const geob_query_workspace *ws, geob_id target);
/* d_e(v) = the smaller of dist at the ends of each rim edge e. */
void query_near_rim(const geob_form *form, const double *dist, double *near);
/* The answer from its facts under options o (taken already). */
void query_answer(const geob_form *form, const geob_query_options *o, const query_facts *f,
                  geob_answer *a);

#endif
