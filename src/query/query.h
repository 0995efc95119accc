/*
 * Query internals shared by the pair, batch and field queries. Private to the library.
 */
#ifndef GEOB_QUERY_H
#define GEOB_QUERY_H

#include "bounds/bounds.h"
#include "form/form.h"

/* A pair's march on the filled mesh keeps to its ellipse widened by this many mean edge
 * lengths, so that the updates beside the shortest path run as in the whole ball
 * (bench_query --scan, the pairs that are not exact: on armadillo_scanner 192 of 192
 * estimates the ball's bit for bit, on makehuman_scanner 189 of 192, the others within
 * 1.3e-6; on the bunny zipper 53 of 56, within 3e-14). */
#define QUERY_FILLED_MARGIN 4.0

/* An exact run on the filled mesh for targets whose scan paths are at most `upper`
 * long stops at upper (1 + this): the filled geodesic is at most the scan's, and the
 * scan's at most the traced path, up to rounding. */
#define QUERY_FILLED_EXACT_SLACK 1e-9

/* The field traces its upper bounds reusing the paths already traced after this many
 * segments (trace_field): mean excess over the exact geodesics on a 100K-vertex plane
 * 1e-4, against 6e-4 for 8, at about twice the segments per vertex. */
#define QUERY_FIELD_TRACE_REUSE 16

struct geob_query_workspace {
    const geob_form *form;
    bounds_workspace scan;              /* the scan's marches from i (slot 0) and from j (slot 1) */
    double *delta_r, *weight_r;         /* n_samples: one vertex's geodesics to the samples */
    geob_fmm_workspace *filled_fmm;     /* marches on the filled mesh; NULL without a fill */
    geob_exact_workspace *filled_exact; /* exact runs on it; NULL without a fill */
    bool filled_exact_run;              /* the last run on it was exact (else fast marching) */
    double filled_reach;                /* the longest scan path of the targets flagged */
    uint8_t *is_target;                 /* the filled mesh's n_verts, all 0 between marches */
    geob_id *targets;                   /* the flagged targets (distinct) */
    size_t n_targets;
    double *cap;         /* the filled mesh's n_verts: a pair's march stops short of these */
    double *near;        /* 2 slots of n_rim: d_e(v) of the bridge, for i and for j */
    geob_id *seeds;      /* 2 n_rim: the rim vertices a field's relaxed rim term starts from */
    double *seed_values; /* 2 n_rim: their start values */
    double *field;       /* fields only, made by the first: 2 n_verts, rim term and bridge */
    double *rim_start;   /* fields only: n_verts, all INFINITY between calls */
    double scratch[2 * FORM_MAX_DIM];
    form_gower gower;
};

/* What an answer is made of: the bounds' facts (from the scan), and the estimate's. */
typedef struct query_facts {
    geob_id i, j;
    bounds_facts b; /* traced is the shorter path where j is marched (bounds_marches_j) */
    double x_i[FORM_MAX_DIM], x_j[FORM_MAX_DIM]; /* positions in the form */
    double filled; /* the geodesic on the filled mesh; INFINITY when not computed */
    double bridge; /* the bridge estimate; INFINITY when not computed */
} query_facts;

/* The caller's workspace *ws, checked to be form's; or, when *ws is NULL, a new one in
 * both *ws and *own (free *own afterwards). GEOB_EMISMATCH, GEOB_ENOMEM. */
geob_status query_workspace_for(const geob_form *form, geob_query_workspace **ws,
                                geob_query_workspace **own);
/* Puts the smaller id of a pair first; true if it swapped them. Every pair is answered
 * in that order, so that (i, j) and (j, i) give one answer bit for bit (the marches from
 * either end round differently: up to 1.9 % apart on exact geodesics' estimates, 4.6 % on
 * fast marching's) and matrices of pairwise answers are symmetric. */
static inline bool query_order(geob_id *i, geob_id *j)
{
    if (*i <= *j)
        return false;
    geob_id t = *i;
    *i = *j;
    *j = t;
    return true;
}
/* GEOB_EINVAL unless i and j are vertices of the form's mesh; `where` starts the message. */
geob_status query_check_ids(const geob_form *form, geob_id i, geob_id j, const char *where);

/* v's position in the form from its march (samples keep theirs). */
void query_insert(geob_query_workspace *ws, geob_id v, const double *dist, const uint32_t *m,
                  const uint32_t *m_h, double *x);
/* GEOB_EINVAL if the options ask of the form what it does not have. */
geob_status query_check_form(const geob_form *form, const geob_query_options *o);
/* What a query needs, decided once from the form and the options (query_plan_for): the
 * scan's plan for the bounds, and for the estimate of its pairs
 *                               filled   form_all   form_across   bridge
 *   filled estimate, a fill     yes      -          samples       no samples, > 1 component
 *   form estimate (or no fill)  -        samples    -             -                        */
typedef struct query_plan {
    bounds_plan scan; /* the bounds, from the scan alone (the form's rim table) */
    bool filled;      /* the estimate is the filled mesh's geodesic where it has one */
    bool form_all;    /* every pair that is not exact is inserted into the form */
    bool form_across; /* pairs between components are: the filled mesh joins none */
    bool bridge;      /* pairs between components get the bridge: no form to ask */
} query_plan;
/* o: validated (bounds_take_options). */
query_plan query_plan_for(const geob_form *form, const geob_query_options *o);
/* Whether the filled mesh joins i and j: always where the scan does, and where a patch
 * joins the rims of two components (fill/fill_join.c). */
static inline bool query_fill_joins(const geob_form *form, geob_id i, geob_id j)
{
    const geob_mesh *filled = form->fill ? geob_fill_mesh(form->fill) : NULL;
    return filled && filled->component[i] == filled->component[j];
}
/* Whether a pair's vertices are inserted into the form (connected: one component). */
static inline bool query_plan_form(const query_plan *p, bool connected)
{
    return p->form_all || (!connected && p->form_across);
}
/* Whether a pair's estimate wants j's geodesics besides i's, unless the pair is exact
 * (bounds_marches_j's for_estimate): j's place in the form, or its bridge distances. */
static inline bool query_plan_estimate_j(const query_plan *p, bool connected)
{
    return query_plan_form(p, connected) || (!connected && p->bridge);
}
/* Geodesics on the filled mesh, exact or by fast marching as o->geodesics says: flag
 * the targets (scan ids) with the length of their path on the scan (upper, INFINITY
 * across components), then march from v until every flagged target is settled (all
 * vertices when none is; an exact run stops there too, exact_run_to(), and at the
 * latest at the longest upper, since the filled mesh holds the scan) and read the
 * values (INFINITY where unreachable) until the next march. The flags are cleared by
 * the march. Batches march so from each vertex to all its partners at once.
 * GEOB_ENOMEM, GEOB_ELIMIT (exact windows). */
void query_filled_flag(geob_query_workspace *ws, geob_id target, double upper);
geob_status query_filled_march(geob_query_workspace *ws, const geob_query_options *o, geob_id v);
double query_filled_dist(const geob_query_workspace *ws, geob_id target);
/* The geodesic from i to j on the filled mesh for a pair alone, whose path on the scan
 * is `upper` long, into *d: exact, a run stopped once j is settled (at the latest at
 * the ball of radius upper about i);
 * fast marching, a march from i kept to the ellipse about i and j that holds its
 * shortest paths (the whole ball when fast marching falls outside it). Against a
 * batch's march to many targets fast marching may differ by its rounding (values
 * reopened after j is settled): 1.3e-6 relative at most, in 3 of 192 pairs, on the
 * evaluation cases; exact runs agree bit for bit. GEOB_ENOMEM, GEOB_ELIMIT. */
geob_status query_filled_pair(geob_query_workspace *ws, const geob_query_options *o, geob_id i,
                              geob_id j, double upper, double *d);
/* d_e(v) = the smaller of dist at the ends of each rim edge e. */
void query_near_rim(const geob_form *form, const double *dist, double *near);
/* The answer from its facts under the query's plan. */
void query_answer(const geob_form *form, const query_plan *plan, const query_facts *f,
                  geob_answer *a);

#endif
