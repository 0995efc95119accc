/*
 * The stopping rules of geob_stress_options, applied by one monitor (stress_monitor_*)
 * for both solvers, and the frame of one geob_lsmds() minimisation: the options and
 * inputs checked, the workspace and the rules made before the solver runs, the report
 * written after it (stress_run_*).
 *
 * The monitor sees each iterate once, after the solver has its stress and gradient:
 * L-BFGS from libLBFGS's progress callback (lsmds.c), SMACOF after each Guttman
 * transform (smacof.c). It applies the rules in their documented order, reports
 * progress and relays a cancel; a solver only stops when it says so.
 *
 * Invariant: the report is written (up to its struct_size) on GEOB_OK and
 * GEOB_ECANCELED only. Cost: O(1) per iterate, apart from the caller's progress.
 */
#include "stress/stress.h"

#include <math.h>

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

GEOB_DEFINE_OPTIONS_INIT(geob_stress_options_init_sized, geob_stress_options, stress_defaults)

GEOB_DEFINE_OPTIONS_INIT(geob_stress_report_init_sized, geob_stress_report, report_defaults)

static geob_status take_stress_options(const geob_stress_options *user, geob_stress_options *o)
{
    geob_status st = geob_options_take(o, sizeof *o, &stress_defaults, user, "stress options");
    if (st)
        return st;
    if ((st =
             GEOB_CHECK_EITHER("stress options", o, solver, GEOB_SOLVER_LBFGS, GEOB_SOLVER_SMACOF)))
        return st;
    if (o->kernel != GEOB_KERNEL_AUTO && o->kernel != GEOB_KERNEL_FUSED &&
        o->kernel != GEOB_KERNEL_BLAS)
        return geob_fail(GEOB_EINVAL,
                         "stress options: kernel = %d, must be GEOB_KERNEL_AUTO, "
                         "GEOB_KERNEL_FUSED or GEOB_KERNEL_BLAS",
                         (int)o->kernel);
    if (!(o->rel_tol >= 0 && o->rel_tol < INFINITY))
        return geob_fail(GEOB_EINVAL, "stress options: rel_tol = %g, must be >= 0 and finite",
                         o->rel_tol);
    if (!(o->grad_tol >= 0 && o->grad_tol < INFINITY))
        return geob_fail(GEOB_EINVAL, "stress options: grad_tol = %g, must be >= 0 and finite",
                         o->grad_tol);
    if (o->max_iter < 0)
        return geob_fail(GEOB_EINVAL, "stress options: max_iter = %d, must be >= 0 (0 = no cap)",
                         o->max_iter);
    if ((st = geob_check_threads(o->n_threads, "stress options")))
        return st;
    return GEOB_OK;
}

/* ---- the stopping rules --------------------------------------------------------------- */

double stress_norm(const double *v, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

bool stress_monitor_start(stress_monitor *m, const stress_rules *rules, double e0, double gnorm0)
{
    *m = (stress_monitor){.rules = rules, .stress = e0, .gnorm0 = gnorm0};
    if (gnorm0 < rules->grad_stop || gnorm0 == 0) {
        m->reason = GEOB_STOP_GRADIENT;
        return true;
    }
    return false;
}

/* A fraction of the work done, from how far the rules are: the share of max_iter, or
 * the progress of the gradient towards grad_stop and of the decrease towards rel_tol
 * on a log scale, whichever is furthest; below 1 until the end, never decreasing. */
static double estimate_fraction(const stress_monitor *m, double decrease, double gnorm)
{
    const stress_rules *r = m->rules;
    double f = r->max_iter > 0 ? (double)m->iter / r->max_iter : 0;
    if (r->grad_stop > 0 && gnorm > 0 && m->gnorm0 > r->grad_stop)
        f = fmax(f, log(m->gnorm0 / gnorm) / log(m->gnorm0 / r->grad_stop));
    if (r->rel_tol > 0 && r->rel_tol < 1 && decrease > 0)
        f = fmax(f, log(decrease) / log(r->rel_tol));
    return fmin(fmax(f, m->fraction), 0.99);
}

bool stress_monitor_step(stress_monitor *m, double e, double gnorm)
{
    const stress_rules *r = m->rules;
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

/* ---- one minimisation ------------------------------------------------------------------ */

geob_status stress_run_start(stress_run *run, const double *delta, const double *weight, size_t n,
                             size_t ld, int k, const geob_stress_options *options, const double *x,
                             const geob_stress_report *report)
{
    *run = (stress_run){.t0 = geob_seconds()};
    geob_stress_options *o = &run->options;
    geob_status st;
    if ((st = take_stress_options(options, o)))
        return st;
    if (!x)
        return geob_fail(GEOB_EINVAL, "lsmds: x is NULL");
    if (report && (report->struct_size < sizeof(size_t) || report->struct_size > (size_t)1 << 20))
        return geob_fail(GEOB_EINVAL,
                         "stress report: struct_size = %zu; initialise it with "
                         "geob_stress_report_init() first",
                         report->struct_size);
    run->problem = (stress_problem){.delta = delta, .weight = weight, .n = n, .ld = ld, .k = k};
    if ((st = stress_check(&run->problem, "lsmds", &run->scale)))
        return st;
    for (size_t i = 0; i < n * (size_t)k; i++)
        if (!isfinite(x[i]))
            return geob_fail(GEOB_EINVAL, "lsmds: x(%zu, %zu) = %g, the start must be finite",
                             i / (size_t)k, i % (size_t)k, x[i]);
    if ((st = stress_workspace_create(&run->problem, o->kernel, geob_threads_resolve(o->n_threads),
                                      0, &run->ws)))
        return st;
    run->rules = (stress_rules){.rel_tol = o->rel_tol,
                                .grad_stop = o->grad_tol * sqrt(run->scale),
                                .max_iter = o->max_iter,
                                .progress = o->progress,
                                .progress_user = o->progress_user,
                                .stage = GEOB_STAGE_LSMDS,
                                .who = o->solver == GEOB_SOLVER_SMACOF ? "smacof" : "lsmds"};
    return GEOB_OK;
}

geob_status stress_run_finish(stress_run *run, geob_status st, geob_stress_report *report)
{
    stress_workspace_free(run->ws);
    run->ws = NULL;
    const stress_outcome *out = &run->outcome;
    if (report && (st == GEOB_OK || st == GEOB_ECANCELED)) {
        geob_stress_report r = report_defaults;
        r.iterations = out->iterations;
        r.evaluations = out->evaluations;
        r.initial_stress = out->initial_stress;
        r.stress = out->stress;
        r.normalized_stress = run->scale > 0    ? out->stress / run->scale
                              : out->stress > 0 ? INFINITY
                                                : 0;
        r.reason = out->reason;
        r.seconds = geob_seconds() - run->t0;
        geob_options_fill(report, report->struct_size, &r, sizeof r);
    }
    return st;
}
