/*
 * Calls of the stress module that tests and benchmarks use and programs do not: the
 * choice of stress kernel and the stress evaluated alone. Not in geobound.h, so not a
 * part of the stable API or ABI: the shared library does not export geob_stress and
 * the installed static library keeps it local; in-tree programs reach it through the
 * internal archive (geobound_internal). geob_stress_options.kernel (an int in
 * geobound.h) takes these values; 0, GEOB_KERNEL_AUTO, is the default.
 */
#ifndef GEOB_STRESS_API_H
#define GEOB_STRESS_API_H

#include "geobound.h"

/* How the stress and its gradient are computed. */
typedef enum geob_stress_kernel {
    GEOB_KERNEL_AUTO = 0,  /* the faster one on this machine's benchmark: FUSED */
    GEOB_KERNEL_FUSED = 1, /* one vectorised, threaded pass over the upper triangle */
    GEOB_KERNEL_BLAS = 2   /* C = w (1 - delta / d), gradient 2 (diag(C 1) X - C X) by BLAS;
                              8 n^2 bytes more; the product uses OpenBLAS's threads */
} geob_stress_kernel;

/*
 * The weighted stress E at x and, if grad is not NULL, its gradient (n by k), in one
 * pass over the pairs; geob_lsmds() calls the same kernel. Inputs are checked as by
 * geob_lsmds() (a pass over them, and a workspace, per call). n_threads: 0 = all. The
 * same inputs and n_threads give the same result bit for bit.
 * Returns GEOB_OK; GEOB_EINVAL (named); GEOB_ENOMEM; GEOB_ELIMIT.
 * Thread safety: any number of calls at once.
 */
geob_status geob_stress(const double *delta, const double *weight, size_t n, size_t ld, int k,
                        const double *x, geob_stress_kernel kernel, int n_threads, double *stress,
                        double *grad);

#endif /* GEOB_STRESS_API_H */
