/*
 * Least-squares MDS by L-BFGS: minimise the weighted stress E(X) = sum_{i<j} w_ij
 * (delta_ij - |x_i - x_j|)^2 over X (n by k) from a given start (Nocedal, "Updating
 * quasi-Newton matrices with limited storage", Math. Comp. 35, 1980; Liu & Nocedal
 * 1989), as implemented by libLBFGS (Okazaki) with its More-Thuente line search, on
 * the stress kernels of stress/stress.c.
 *
 * The stopping rules of geob_stress_options are the monitor's (stress/rules.c):
 * libLBFGS's own tests are switched off (epsilon 0, past 0, max_iterations 0), and its
 * progress callback, called once per accepted iterate, hands each iterate to the
 * monitor and stops libLBFGS by returning non-zero. The start's stress and gradient are
 * computed before libLBFGS runs (so that an already-converged start stops at 0
 * iterations) and handed to it as its first evaluation. The last accepted iterate is
 * kept aside: whatever libLBFGS leaves in x after a failed line search, x ends at that
 * iterate, with its stress. libLBFGS's line-search failures (rounding, minimum step,
 * too many trials, interval too small, an ascent direction) all mean that no further
 * decrease is possible in floating point: GEOB_STOP_STALLED, a result, not an error.
 *
 * Invariant: x always holds an iterate whose stress the outcome gives.
 * Cost: per iteration about 1.1 stress evaluations (see stress.c) plus O(m n k) for
 * the L-BFGS update (m = 6 pairs of vectors).
 */
#include "lsmds/lsmds.h"

#include <lbfgs.h>
#include <string.h>

/* ---- the libLBFGS driver ------------------------------------------------------------------ */

typedef struct lbfgs_run {
    lsmds_objective f;
    void *ctx;
    size_t n_vars;
    stress_monitor monitor;
    double *start_grad; /* the start's gradient, handed over as the first evaluation */
    double *last;       /* the last accepted iterate */
    int evaluations;
    int stopped; /* 1: the monitor stopped libLBFGS */
} lbfgs_run;

static lbfgsfloatval_t lbfgs_evaluate(void *instance, const lbfgsfloatval_t *x, lbfgsfloatval_t *g,
                                      const int n, const lbfgsfloatval_t step)
{
    (void)n, (void)step;
    lbfgs_run *run = instance;
    if (run->start_grad) { /* libLBFGS's first call is at the start, evaluated already */
        memcpy(g, run->start_grad, run->n_vars * sizeof *g);
        run->start_grad = NULL;
        return run->monitor.stress;
    }
    run->evaluations++;
    return run->f(run->ctx, x, g);
}

static int lbfgs_progress(void *instance, const lbfgsfloatval_t *x, const lbfgsfloatval_t *g,
                          const lbfgsfloatval_t fx, const lbfgsfloatval_t xnorm,
                          const lbfgsfloatval_t gnorm, const lbfgsfloatval_t step, int n, int k,
                          int ls)
{
    (void)g, (void)xnorm, (void)step, (void)n, (void)k, (void)ls;
    lbfgs_run *run = instance;
    memcpy(run->last, x, run->n_vars * sizeof *x);
    run->stopped = stress_monitor_step(&run->monitor, fx, gnorm);
    return run->stopped;
}

geob_status lsmds_lbfgs(lsmds_objective f, void *ctx, size_t n_vars, const stress_rules *rules,
                        double *scratch, double *x, stress_outcome *out)
{
    int n_int;
    if (!geob_blas_int(n_vars, &n_int))
        return geob_fail(GEOB_ELIMIT, "%s: %zu variables are too many for libLBFGS", rules->who,
                         n_vars);
    double *own = NULL;
    if (!scratch && !(scratch = own = geob_alloc_array(2 * n_vars, sizeof *scratch)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for 2 x %zu variables", rules->who, n_vars);

    geob_status st = GEOB_OK;
    lbfgs_run run = {.f = f,
                     .ctx = ctx,
                     .n_vars = n_vars,
                     .start_grad = scratch,
                     .last = scratch + n_vars,
                     .evaluations = 1};
    double e0 = f(ctx, x, run.start_grad);
    *out = (stress_outcome){.evaluations = 1, .initial_stress = e0, .stress = e0};
    if (stress_monitor_start(&run.monitor, rules, e0, stress_norm(run.start_grad, n_vars))) {
        out->reason = run.monitor.reason;
        goto done;
    }
    memcpy(run.last, x, n_vars * sizeof *x);

    lbfgs_parameter_t param;
    lbfgs_parameter_init(&param);
    param.epsilon = 0; /* the gradient rule is the monitor's */
    param.past = 0;    /* so is the decrease rule */
    param.max_iterations = 0;
    int ret = lbfgs(n_int, x, NULL, lbfgs_evaluate, lbfgs_progress, &run, &param);
    memcpy(x, run.last, n_vars * sizeof *x);

    out->iterations = run.monitor.iter;
    out->evaluations = run.evaluations;
    out->stress = run.monitor.stress;
    if (run.monitor.canceled) {
        st = geob_fail(GEOB_ECANCELED,
                       "%s: canceled by the progress callback after %d "
                       "iterations",
                       rules->who, run.monitor.iter);
    } else if (run.stopped) {
        out->reason = run.monitor.reason;
    } else {
        switch (ret) {
        case LBFGS_SUCCESS: /* libLBFGS's test with epsilon 0: gradient 0 */
        case LBFGS_ALREADY_MINIMIZED: out->reason = GEOB_STOP_GRADIENT; break;
        case LBFGS_STOP: out->reason = GEOB_STOP_REL_DECREASE; break;
        case LBFGSERR_MAXIMUMITERATION: out->reason = GEOB_STOP_MAX_ITER; break;
        case LBFGSERR_ROUNDING_ERROR:
        case LBFGSERR_MINIMUMSTEP:
        case LBFGSERR_MAXIMUMSTEP:
        case LBFGSERR_MAXIMUMLINESEARCH:
        case LBFGSERR_WIDTHTOOSMALL:
        case LBFGSERR_INCORRECT_TMINMAX:
        case LBFGSERR_OUTOFINTERVAL:
        case LBFGSERR_INCREASEGRADIENT:
        case LBFGSERR_INVALIDPARAMETERS: /* a negative step: no descent left */
            out->reason = GEOB_STOP_STALLED;
            break;
        case LBFGSERR_OUTOFMEMORY:
            st = geob_fail(GEOB_ENOMEM, "%s: libLBFGS ran out of memory (%zu variables)",
                           rules->who, n_vars);
            break;
        default:
            st = geob_fail(GEOB_EINVAL, "%s: libLBFGS failed with code %d", rules->who, ret);
            break;
        }
    }
done:
    geob_free(own);
    return st;
}

/* ---- a stress problem ---------------------------------------------------------------------- */

static double stress_objective(void *ctx, const double *x, double *grad)
{
    return stress_eval(ctx, x, grad);
}

geob_status lsmds_minimize(const stress_problem *p, stress_workspace *ws, const stress_rules *rules,
                           double *x, stress_outcome *out)
{
    return lsmds_lbfgs(stress_objective, ws, p->n * (size_t)p->k, rules, NULL, x, out);
}
