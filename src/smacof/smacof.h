/*
 * Weighted SMACOF, the reference minimiser of the stress, for the solver choice
 * (form/solver.c) and the tests. Private to the library.
 */
#ifndef GEOB_SMACOF_H
#define GEOB_SMACOF_H

#include "stress/stress.h"

/* The stress of p minimised by Guttman transforms, evaluating with ws (made for p),
 * from x (n by k, in place), under the rules. allow_uniform = 0 forces the general V+
 * even for blocks of uniform weight (tests). GEOB_OK (see out->reason); GEOB_ECANCELED
 * (x holds the last iterate, *out filled); GEOB_ENOMEM; GEOB_ELIMIT for a block too
 * large for LAPACK; GEOB_EINVAL if V + 1 1^T / n is not positive definite in numbers. */
geob_status smacof_minimize(const stress_problem *p, stress_workspace *ws,
                            const stress_rules *rules, int allow_uniform, double *x,
                            stress_outcome *out);

#endif
