/*
 * The weighted stress and what every minimiser of it shares, below the solvers (lsmds:
 * L-BFGS; smacof: the Guttman transform), which never call each other, and below the
 * stage that chooses between them (form/solver.c) and the stages after it (query):
 * - the problem and its kernels (stress.c): a workspace made once per minimisation,
 *   then E and its gradient in one pass per evaluation; the one-point stress that
 *   out-of-sample insertion minimises;
 * - the stopping rules of geob_stress_options and their monitor (rules.c), one
 *   implementation for every solver;
 * - one minimisation's frame (rules.c): the options and inputs checked, the workspace,
 *   the rules, then the report, whichever solver runs in between.
 * Private to the library.
 */
#ifndef GEOB_STRESS_H
#define GEOB_STRESS_H

#include "core/core.h"
#include "stress/stress_api.h"

/* ---- the problem and its kernels (stress.c) ---------------------------------- */

/* E(X) = sum_{i<j} w_ij (delta_ij - |x_i - x_j|)^2 over the upper triangle. */
typedef struct stress_problem {
    const double *delta;  /* n by n, leading dimension ld; the upper triangle is read */
    const double *weight; /* n by n, leading dimension ld, or NULL for all 1 */
    size_t n, ld;
    int k; /* 1..16 */
} stress_problem;

/* Each thread's block of rows holds at least this many pairs: below, a thread costs
 * more than it saves. */
#define STRESS_MIN_BLOCK_PAIRS 16384

/* Blocks (threads) for a pass over the upper triangle of n by n on n_threads. */
int stress_blocks_for(size_t n, int n_threads);

/* Row boundaries start[0..n_blocks] of n_blocks blocks of the upper triangle of n by n
 * with about equal pair counts (row i has n - 1 - i). */
void stress_split_rows(size_t n, int n_blocks, size_t *start);

/* The fastest kernel on this project's machine (bench_stress, n = 500..4000, k = 3):
 * FUSED, 2.3-3x faster than BLAS on 1 thread and 4-7x on 2. */
#define STRESS_KERNEL_DEFAULT GEOB_KERNEL_FUSED

/* Scratch of one problem: the row blocks, X transposed, the per-block gradient
 * accumulators (FUSED), or C and the products (BLAS). One evaluation at a time. */
typedef struct stress_workspace stress_workspace;

/* Checks p's entries: delta not NaN; weight in [0, 1]; where w > 0, delta finite and
 * >= 0; both symmetric up to rounding (GEOB_SYMMETRY_TOL). Messages start with `who`
 * and name the entry. Sets *scale = sum_{i<j} w_ij delta_ij^2 (over w > 0). */
geob_status stress_check(const stress_problem *p, const char *who, double *scale);

/* A workspace for p (not copied: p's arrays must outlive it). kernel AUTO, FUSED or
 * BLAS; n_threads >= 1 (BLAS: for forming C; the product runs on OpenBLAS's threads).
 * generic = 1 makes FUSED use its any-k loop even where a fixed-k one exists (for
 * benchmarks). GEOB_ENOMEM; GEOB_EINVAL for a bad kernel or k. */
geob_status stress_workspace_create(const stress_problem *p, geob_stress_kernel kernel,
                                    int n_threads, int generic, stress_workspace **ws);
void stress_workspace_free(stress_workspace *ws);

/* Threads the workspace's blocks run on (at most n_threads: fewer for small n). */
int stress_workspace_threads(const stress_workspace *ws);

/* E at x (n by k, leading dimension k) and, if grad is not NULL, its gradient (n by k).
 * Where d_ij = 0 the subgradient takes delta_ij / d_ij as 0. No allocation; the same
 * result bit for bit for the same workspace settings. */
double stress_eval(stress_workspace *ws, const double *x, double *grad);

/* The stress of one point x in R^k against m anchors: sum_r w_r (delta_r - |x - y_r|)^2
 * with y_r at y + r * ldy, w_r = weight[r] (NULL: all 1; w_r = 0 skips r, so delta_r
 * may then be infinite); its gradient (k values) into grad if not NULL. Sequential,
 * no allocation: one call per thread at a time, any number of threads. */
double stress_point(const double *y, size_t ldy, const double *delta, const double *weight,
                    size_t m, int k, const double *x, double *grad);

/* ---- the stopping rules (rules.c) ---------------------------------------------- */

/* geob_stress_options' rules, as numbers: after iterate t >= 1 with stress E_t and
 * gradient norm |g_t| (at t = 0 only the gradient rule applies), in this order:
 *   |g_t| < grad_stop, or g_t = 0 exactly           GEOB_STOP_GRADIENT
 *   rel_tol > 0 and E_{t-1} - E_t < rel_tol E_{t-1} GEOB_STOP_REL_DECREASE
 *   E_t >= E_{t-1} (only reached with rel_tol 0)    GEOB_STOP_STALLED
 *   max_iter > 0 and t >= max_iter                  GEOB_STOP_MAX_ITER
 * then progress (if any) hears {stage, fraction, E_t}; non-zero cancels. */
typedef struct stress_rules {
    double rel_tol;            /* >= 0 */
    double grad_stop;          /* absolute, >= 0 */
    int max_iter;              /* 0 = none */
    geob_progress_fn progress; /* or NULL */
    void *progress_user;
    geob_stage stage; /* what progress is told */
    const char *who;  /* names the caller in messages ("lsmds") */
} stress_rules;

/* Where a minimisation stands, under its rules. */
typedef struct stress_monitor {
    const stress_rules *rules;
    int iter;                /* the last iterate seen */
    double stress;           /* its E */
    double gnorm0;           /* |g| at the start */
    double fraction;         /* reported so far, never decreasing */
    geob_stop_reason reason; /* once stopped */
    int canceled;            /* 1: progress asked to stop */
} stress_monitor;

/* Starts monitoring at iterate 0; true if the start already meets the gradient rule. */
bool stress_monitor_start(stress_monitor *m, const stress_rules *rules, double e0, double gnorm0);

/* Iterate t = m->iter + 1 has stress e and gradient norm gnorm: true to stop, with
 * m->reason set or m->canceled = 1. */
bool stress_monitor_step(stress_monitor *m, double e, double gnorm);

/* What a minimisation did. */
typedef struct stress_outcome {
    int iterations;
    int evaluations;
    double initial_stress;
    double stress; /* at the returned x */
    geob_stop_reason reason;
} stress_outcome;

/* |v|, the norm the gradient rule reads. */
double stress_norm(const double *v, size_t n);

/* ---- one minimisation of geob_lsmds() (rules.c) -------------------------------- */

/* A solver's inputs, checked, and what it did. Not to be copied once started (the
 * workspace points into problem). */
typedef struct stress_run {
    double t0;                   /* geob_seconds() at the start */
    geob_stress_options options; /* the caller's, checked, defaults filled in */
    stress_problem problem;
    double scale; /* sum_{i<j} w_ij delta_ij^2 */
    stress_workspace *ws;
    stress_rules rules;     /* from the options, who = "lsmds" or "smacof" */
    stress_outcome outcome; /* the solver fills it */
} stress_run;

/* Checks, in this order, the options, x, the report's struct_size, the problem (as
 * stress_check, who "lsmds") and the start x (finite), then makes the workspace.
 * GEOB_OK: the solver may run, and stress_run_finish() must follow; otherwise nothing
 * is held and the status is geob_lsmds()'s. */
geob_status stress_run_start(stress_run *run, const double *delta, const double *weight, size_t n,
                             size_t ld, int k, const geob_stress_options *options, const double *x,
                             const geob_stress_report *report);

/* Frees the workspace and, where the solver returned st = GEOB_OK or GEOB_ECANCELED,
 * writes the report (if not NULL) up to its struct_size. Returns st. */
geob_status stress_run_finish(stress_run *run, geob_status st, geob_stress_report *report);

#endif
