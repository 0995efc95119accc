/*
 * Small helpers the tests share.
 */
#ifndef GEOB_TEST_UTIL_H
#define GEOB_TEST_UTIL_H

#include "geobound.h"

#include <stdbool.h>
#include <stddef.h>

/* The whole file, NUL terminated, its size in *size (if not NULL); NULL if it cannot
 * be read. Free it. */
char *test_slurp(const char *path, size_t *size);

/* An evaluation case of ../shared/eval (DIR/NAME): the incomplete scan, and the rows of
 * pairs_all.tsv: the pair (i, j), the geodesic on the incomplete scan (holed_dist, inf
 * where there is none) and the rim edges its reference path runs along
 * (exact_path_boundary_edges, -1 where the file has no such column). */
typedef struct test_eval_pair {
    geob_id i, j;
    double holed;
    int rim_run;
} test_eval_pair;
typedef struct test_eval {
    geob_mesh *mesh;
    size_t n_pairs;
    test_eval_pair *pairs;
} test_eval;

/* The case DIR/NAME into *c (test_eval_free frees it); false, with why in
 * why[why_size], if a file cannot be read or holds no pair. */
bool test_eval_read(const char *dir, const char *name, test_eval *c, char *why, size_t why_size);
void test_eval_free(test_eval *c);

/* The distances from source into dist, with the edge counts of their paths (m) and
 * their rim edge counts (mh), either NULL when not wanted: by the exact solver on ews,
 * or by fast marching on fws with fo (NULL: defaults). */
geob_status test_distance(const geob_mesh *mesh, geob_id source, bool exact,
                          const geob_fmm_options *fo, geob_fmm_workspace *fws,
                          geob_exact_workspace *ews, double *dist, uint32_t *m, uint32_t *mh);

/* A progress callback that stops the run at its first report from the stage
 * *(const geob_stage *)user. */
int test_stop_at_stage(void *user, const geob_progress *p);

/* OpenBLAS's thread count (its calls are linked weakly): 0 where the BLAS is not
 * OpenBLAS, so that a test can say it was skipped. */
int test_openblas_threads(void);

/* Sets OpenBLAS's thread count, where it is OpenBLAS; returns the count before. */
int test_openblas_set_threads(int n);

/* A progress callback that keeps the most OpenBLAS threads seen at any report in
 * *(int *)user; it never stops the run. */
int test_openblas_seen(void *user, const geob_progress *p);

#endif
