/*
 * Least-squares MDS by L-BFGS, for the solver choice (form/solver.c), for the stages
 * after it (out-of-sample insertion minimises one point's stress) and for the tests:
 * - the libLBFGS driver for any objective, under the stopping rules of stress.h, e.g.
 *   one point x in R^k:
 *       double f(void *ctx, const double *x, double *grad)
 *       { const anchors *a = ctx;
 *         return stress_point(a->y, a->k, a->delta, a->w, a->m, a->k, x, grad); }
 *       stress_rules r = {.rel_tol = 1e-9, .grad_stop = 1e-12, .max_iter = 100,
 *                         .stage = GEOB_STAGE_QUERY, .who = "query"};
 *       st = lsmds_lbfgs(f, &a, (size_t)k, &r, scratch, x, &outcome);
 * - the weighted stress of a problem minimised by it (lsmds_minimize).
 * Private to the library.
 */
#ifndef GEOB_LSMDS_H
#define GEOB_LSMDS_H

#include "stress/stress.h"

/* An objective: its value at x and its gradient into grad (never NULL here). */
typedef double (*lsmds_objective)(void *ctx, const double *x, double *grad);

/* Minimise f over n_vars variables by libLBFGS, from x (in place) to the last iterate
 * it accepted, under the rules (libLBFGS's own tests are off). scratch: 2 n_vars
 * doubles, or NULL to allocate them. A line search that can make no progress ends it
 * as GEOB_STOP_STALLED. GEOB_OK (see out->reason); GEOB_ECANCELED (x holds the last
 * iterate, *out filled); GEOB_ENOMEM; GEOB_ELIMIT if n_vars exceeds libLBFGS's int. */
geob_status lsmds_lbfgs(lsmds_objective f, void *ctx, size_t n_vars, const stress_rules *rules,
                        double *scratch, double *x, stress_outcome *out);

/* The stress of p minimised by lsmds_lbfgs, evaluating with ws (made for p), from x
 * (n by k, in place). Statuses as lsmds_lbfgs. */
geob_status lsmds_minimize(const stress_problem *p, stress_workspace *ws, const stress_rules *rules,
                           double *x, stress_outcome *out);

#endif
