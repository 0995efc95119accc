/*
 * Classical MDS internals shared with the stages after it (lsmds, smacof, query) and
 * with the tests and benchmarks: the checks of a dissimilarity matrix, the seeded
 * random numbers of the subspace start, and the run with its diagnostics (which path
 * ran, how many subspace iterations). Private to the library.
 */
#ifndef GEOB_CMDS_H
#define GEOB_CMDS_H

#include "core/core.h"

/* AUTO uses DSYEVR below this many samples and SUBSPACE from it on: measured by
 * bench/bench_stress (see the comment above cmds_run in cmds.c). */
#define CMDS_AUTO_CROSSOVER 300

/* Subspace iteration: block size k + CMDS_SUBSPACE_EXTRA (at most n), stop when each
 * of the top k Ritz values moves by less than CMDS_SUBSPACE_TOL times the largest. */
#define CMDS_SUBSPACE_EXTRA 8
#define CMDS_SUBSPACE_TOL 1e-13

/* What a run of classical MDS did. */
typedef struct cmds_info {
    geob_cmds_method method; /* the path that produced the result: DSYEVR or SUBSPACE */
    int iterations;          /* subspace iterations (products with B); 0 for DSYEVR */
    int iteration_cap;       /* the cap the subspace iteration ran under */
    int fell_back;           /* 1: the subspace iteration hit its cap, DSYEVR finished */
    int block;               /* subspace block size p */
} cmds_info;

/* geob_cmds() with its diagnostics in `info` (or NULL). */
geob_status cmds_run(const double *delta, size_t n, size_t ld, int k, geob_cmds_method method,
                     double *x, double *eigenvalues, cmds_info *info);

/* A reproducible pseudo-random number in [-1, 1) (splitmix64 on *state). */
double cmds_random(uint64_t *state);

#endif
