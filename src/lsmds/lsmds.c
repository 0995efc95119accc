/*
 * Least-squares MDS: minimise the weighted stress E(X) = sum_{i<j} w_ij (delta_ij -
 * |x_i - x_j|)^2 over X (n by k) from a given start, by L-BFGS (Nocedal, "Updating
 * quasi-Newton matrices with limited storage", Math. Comp. 35, 1980; Liu & Nocedal
 * 1989), as implemented by libLBFGS (Okazaki) with its More-Thuente line search, on
 * the stress kernels of stress.c; or by weighted SMACOF (smacof.c).
 *
 * The stopping rules of geob_stress_options are applied here, for both solvers, by
 * one monitor (lsmds_monitor_*): libLBFGS's own tests are switched off (epsilon 0,
 * past 0, max_iterations 0), and its progress callback, called once per accepted
 * iterate, applies the rules, forwards to the user's progress and stops libLBFGS by
 * returning non-zero. The start's stress and gradient are computed before libLBFGS
 * runs (so that an already-converged start stops at 0 iterations) and handed to it as
 * its first evaluation. The last accepted iterate is kept aside: whatever libLBFGS
 * leaves in x after a failed line search, x ends at that iterate, with its stress.
 * libLBFGS's line-search failures (rounding, minimum step, too many trials, interval
 * too small, an ascent direction) all mean that no further decrease is possible in
 * floating point: GEOB_STOP_STALLED, a result, not an error.
 *
 * Invariants: x always holds an iterate whose stress the report gives; the report is
 * written (up to its struct_size) on GEOB_OK and GEOB_ECANCELED only.
 * Cost: per iteration about 1.1 stress evaluations (see stress.c) plus O(m n k) for
 * the L-BFGS update (m = 6 pairs of vectors).
 */
#include "lsmds/lsmds.h"

#include <lbfgs.h>
#include <math.h>
#include <string.h>

static const geob_stress_options stress_defaults = {
    .struct_size = sizeof(geob_stress_options),
    .solver = GEOB_SOLVER_LBFGS,
    .kernel = GEOB_KERNEL_AUTO,
    .rel_tol = 1e-6,
    .grad_tol = 1e-7,
    .max_iter = 1000,
    .n_threads = 0,
    .progress = NULL,
    .progress_user = NULL,
};

static const geob_stress_report report_defaults = {
    .struct_size = sizeof(geob_stress_report),
    .iterations = 0,
    .evaluations = 0,
    .initial_stress = NAN,
    .stress = NAN,
    .normalized_stress = NAN,
    .reason = GEOB_STOP_REL_DECREASE,
    .seconds = 0,
};

void geob_stress_options_init_sized(geob_stress_options *options, size_t struct_size)
{
    geob_options_fill(options, struct_size, &stress_defaults, sizeof stress_defaults);
}

void geob_stress_report_init_sized(geob_stress_report *report, size_t struct_size)
{
    geob_options_fill(report, struct_size, &report_defaults, sizeof report_defaults);
}

static geob_status take_options(const geob_stress_options *user, geob_stress_options *o)
{
    *o = stress_defaults;
    geob_status st = geob_options_take(o, sizeof *o, user, "stress options");
    if (st)
        return st;
    if (o->solver != GEOB_SOLVER_LBFGS && o->solver != GEOB_SOLVER_SMACOF)
        return geob_fail(GEOB_EINVAL, "stress options: solver = %d, must be GEOB_SOLVER_LBFGS or "
                         "GEOB_SOLVER_SMACOF", (int)o->solver);
    if (o->kernel != GEOB_KERNEL_AUTO && o->kernel != GEOB_KERNEL_FUSED &&
        o->kernel != GEOB_KERNEL_BLAS)
        return geob_fail(GEOB_EINVAL, "stress options: kernel = %d, must be GEOB_KERNEL_AUTO, "
                         "GEOB_KERNEL_FUSED or GEOB_KERNEL_BLAS", (int)o->kernel);
    if (!(o->rel_tol >= 0 && o->rel_tol < INFINITY))
        return geob_fail(GEOB_EINVAL, "stress options: rel_tol = %g, must be >= 0 and finite",
                         o->rel_tol);
    if (!(o->grad_tol >= 0 && o->grad_tol < INFINITY))
        return geob_fail(GEOB_EINVAL, "stress options: grad_tol = %g, must be >= 0 and finite",
                         o->grad_tol);
    if (o->max_iter < 0)
        return geob_fail(GEOB_EINVAL, "stress options: max_iter = %d, must be >= 0 (0 = no cap)",
                         o->max_iter);
    if (o->n_threads < 0)
        return geob_fail(GEOB_EINVAL, "stress options: n_threads = %d, must be >= 0 (0 = all)",
                         o->n_threads);
    return GEOB_OK;
}

/* ---- the stopping rules --------------------------------------------------------------- */

bool lsmds_monitor_start(lsmds_monitor *m, const lsmds_rules *rules, double e0, double gnorm0)
{
    *m = (lsmds_monitor){.rules = rules, .stress = e0, .gnorm0 = gnorm0};
    if (gnorm0 < rules->grad_stop || gnorm0 == 0) {
        m->reason = GEOB_STOP_GRADIENT;
        return true;
    }
    return false;
}

/* A fraction of the work done, from how far the rules are: the share of max_iter, or
 * the progress of the gradient towards grad_stop and of the decrease towards rel_tol
 * on a log scale, whichever is furthest; below 1 until the end, never decreasing. */
static double estimate_fraction(const lsmds_monitor *m, double decrease, double gnorm)
{
    const lsmds_rules *r = m->rules;
    double f = r->max_iter > 0 ? (double)m->iter / r->max_iter : 0;
    if (r->grad_stop > 0 && gnorm > 0 && m->gnorm0 > r->grad_stop)
        f = fmax(f, log(m->gnorm0 / gnorm) / log(m->gnorm0 / r->grad_stop));
    if (r->rel_tol > 0 && r->rel_tol < 1 && decrease > 0)
        f = fmax(f, log(decrease) / log(r->rel_tol));
    return fmin(fmax(f, m->fraction), 0.99);
}

bool lsmds_monitor_step(lsmds_monitor *m, double e, double gnorm)
{
    const lsmds_rules *r = m->rules;
    double before = m->stress;
    m->iter++;
    m->stress = e;
    bool stop = true;
    if (gnorm < r->grad_stop || gnorm == 0)
        m->reason = GEOB_STOP_GRADIENT;
    else if (r->rel_tol > 0 && before - e < r->rel_tol * before)
        m->reason = GEOB_STOP_REL_DECREASE;
    else if (e >= before)
        m->reason = GEOB_STOP_STALLED;
    else if (r->max_iter > 0 && m->iter >= r->max_iter)
        m->reason = GEOB_STOP_MAX_ITER;
    else
        stop = false;
    m->fraction = stop ? 1.0 : estimate_fraction(m, before > 0 ? (before - e) / before : 0, gnorm);
    if (r->progress) {
        geob_progress p = {.stage = r->stage, .fraction = m->fraction, .stress = e};
        if (r->progress(r->progress_user, &p) && !stop) {
            m->canceled = 1;
            return true;
        }
    }
    return stop;
}

/* ---- the libLBFGS driver ------------------------------------------------------------------ */

typedef struct lbfgs_run {
    lsmds_objective f;
    void *ctx;
    size_t n_vars;
    lsmds_monitor monitor;
    double *start_grad;  /* the start's gradient, handed over as the first evaluation */
    double *last;        /* the last accepted iterate */
    int evaluations;
    int stopped;         /* 1: the monitor stopped libLBFGS */
} lbfgs_run;

static lbfgsfloatval_t lbfgs_evaluate(void *instance, const lbfgsfloatval_t *x,
                                      lbfgsfloatval_t *g, const int n, const lbfgsfloatval_t step)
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
    run->stopped = lsmds_monitor_step(&run->monitor, fx, gnorm);
    return run->stopped;
}

static double vector_norm(const double *v, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

geob_status lsmds_lbfgs(lsmds_objective f, void *ctx, size_t n_vars, const lsmds_rules *rules,
                        double *scratch, double *x, lsmds_outcome *out)
{
    int n_int;
    if (!geob_blas_int(n_vars, &n_int))
        return geob_fail(GEOB_ELIMIT, "%s: %zu variables are too many for libLBFGS", rules->who,
                         n_vars);
    double *own = NULL;
    if (!scratch && !(scratch = own = geob_alloc_array(2 * n_vars, sizeof *scratch)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for 2 x %zu variables", rules->who, n_vars);

    geob_status st = GEOB_OK;
    lbfgs_run run = {.f = f, .ctx = ctx, .n_vars = n_vars, .start_grad = scratch,
                     .last = scratch + n_vars, .evaluations = 1};
    double e0 = f(ctx, x, run.start_grad);
    *out = (lsmds_outcome){.evaluations = 1, .initial_stress = e0, .stress = e0};
    if (lsmds_monitor_start(&run.monitor, rules, e0, vector_norm(run.start_grad, n_vars))) {
        out->reason = run.monitor.reason;
        goto done;
    }
    memcpy(run.last, x, n_vars * sizeof *x);

    lbfgs_parameter_t param;
    lbfgs_parameter_init(&param);
    param.epsilon = 0;       /* the gradient rule is the monitor's */
    param.past = 0;          /* so is the decrease rule */
    param.max_iterations = 0;
    int ret = lbfgs(n_int, x, NULL, lbfgs_evaluate, lbfgs_progress, &run, &param);
    memcpy(x, run.last, n_vars * sizeof *x);

    out->iterations = run.monitor.iter;
    out->evaluations = run.evaluations;
    out->stress = run.monitor.stress;
    if (run.monitor.canceled) {
        st = geob_fail(GEOB_ECANCELED, "%s: canceled by the progress callback after %d "
                       "iterations", rules->who, run.monitor.iter);
    } else if (run.stopped) {
        out->reason = run.monitor.reason;
    } else {
        switch (ret) {
        case LBFGS_SUCCESS:           /* libLBFGS's test with epsilon 0: gradient 0 */
        case LBFGS_ALREADY_MINIMIZED:
            out->reason = GEOB_STOP_GRADIENT;
            break;
        case LBFGS_STOP:
            out->reason = GEOB_STOP_REL_DECREASE;
            break;
        case LBFGSERR_MAXIMUMITERATION:
            out->reason = GEOB_STOP_MAX_ITER;
            break;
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

/* ---- the public call ------------------------------------------------------------------------ */

static double stress_objective(void *ctx, const double *x, double *grad)
{
    return stress_eval(ctx, x, grad);
}

geob_status geob_lsmds(const double *delta, const double *weight, size_t n, size_t ld, int k,
                       const geob_stress_options *options, double *x, geob_stress_report *report)
{
    double t0 = geob_seconds();
    geob_stress_options o;
    geob_status st;
    if ((st = take_options(options, &o)))
        return st;
    if (!x)
        return geob_fail(GEOB_EINVAL, "lsmds: x is NULL");
    if (report && (report->struct_size < sizeof(size_t) || report->struct_size > (size_t)1 << 20))
        return geob_fail(GEOB_EINVAL, "stress report: struct_size = %zu; initialise it with "
                         "geob_stress_report_init() first", report->struct_size);
    stress_problem p = {.delta = delta, .weight = weight, .n = n, .ld = ld, .k = k};
    double scale;
    if ((st = stress_check(&p, "lsmds", &scale)))
        return st;
    for (size_t i = 0; i < n * (size_t)k; i++)
        if (!isfinite(x[i]))
            return geob_fail(GEOB_EINVAL, "lsmds: x(%zu, %zu) = %g, the start must be finite",
                             i / (size_t)k, i % (size_t)k, x[i]);

    stress_workspace *ws = NULL;
    if ((st = stress_workspace_create(&p, o.kernel, geob_threads_resolve(o.n_threads), 0, &ws)))
        return st;
    lsmds_rules rules = {.rel_tol = o.rel_tol, .grad_stop = o.grad_tol * sqrt(scale),
                         .max_iter = o.max_iter, .progress = o.progress,
                         .progress_user = o.progress_user, .stage = GEOB_STAGE_LSMDS,
                         .who = o.solver == GEOB_SOLVER_SMACOF ? "smacof" : "lsmds"};
    lsmds_outcome out = {0};
    if (o.solver == GEOB_SOLVER_SMACOF)
        st = smacof_minimize(&p, ws, &rules, 1, x, &out);
    else
        st = lsmds_lbfgs(stress_objective, ws, n * (size_t)k, &rules, NULL, x, &out);
    stress_workspace_free(ws);

    if (report && (st == GEOB_OK || st == GEOB_ECANCELED)) {
        geob_stress_report r = report_defaults;
        r.iterations = out.iterations;
        r.evaluations = out.evaluations;
        r.initial_stress = out.initial_stress;
        r.stress = out.stress;
        r.normalized_stress = scale > 0 ? out.stress / scale : out.stress > 0 ? INFINITY : 0;
        r.reason = out.reason;
        r.seconds = geob_seconds() - t0;
        geob_options_fill(report, report->struct_size, &r, sizeof r);
    }
    return st;
}
