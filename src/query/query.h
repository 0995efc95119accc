/*
 * Query internals shared by the pair, batch and field queries. Private to the library.
 */
#ifndef GEOB_QUERY_H
#define GEOB_QUERY_H

#include "form/form.h"
#include "query/trace.h"

struct geob_query_workspace {
    const geob_form *form;
    geob_fmm_workspace *fmm;
    trace_workspace *trace;
    double *dist;           /* 2 slots of n_verts: the marches from i and from j */
    uint32_t *n_edges, *n_rim;
    double *lb;             /* 2 slots of n_rim: rim lower bounds of i and of j */
    double *reach;          /* n_rim: reach_i(f) */
    uint32_t *order;        /* n_rim */
    double *delta_r, *weight_r; /* n_samples: one vertex's geodesics to the samples */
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
    uint32_t n_edges, n_rim;
} query_facts;

/* Validated copy of the caller's options. */
geob_status query_take_options(const geob_query_options *user, geob_query_options *o);
/* GEOB_EINVAL unless i and j are vertices of the form's mesh; `where` starts the message. */
geob_status query_check_ids(const geob_form *form, geob_id i, geob_id j, const char *where);

/* Fast march from v into slot 0 or 1 of ws's dist, n_edges, n_rim. */
void query_march(geob_query_workspace *ws, geob_id v, size_t slot);
/* v's position in the form from its march (samples keep theirs). */
void query_insert(geob_query_workspace *ws, geob_id v, const double *dist, const uint32_t *m,
                  const uint32_t *m_h, double *x);
/* The answer from its facts under options o (taken already). */
void query_answer(const geob_form *form, const geob_query_options *o, const query_facts *f,
                  geob_answer *a);

#endif
