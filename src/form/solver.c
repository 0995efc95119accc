/*
 * The choice of the stress minimiser: geob_lsmds() runs L-BFGS (lsmds) or SMACOF
 * (smacof) as options->solver says, in the frame both share (stress/rules.c: the
 * checks, the workspace, the rules, the report). The solvers never call each other;
 * the form's build reaches either through here.
 */
#include "lsmds/lsmds.h"
#include "smacof/smacof.h"

geob_status geob_lsmds(const double *delta, const double *weight, size_t n, size_t ld, int k,
                       const geob_stress_options *options, double *x, geob_stress_report *report)
{
    stress_run run;
    geob_status st = stress_run_start(&run, delta, weight, n, ld, k, options, x, report);
    if (st)
        return st;
    geob_blas_bound blas; /* n_threads bounds OpenBLAS's threads too */
    geob_blas_enter(&blas, run.options.n_threads);
    if (run.options.solver == GEOB_SOLVER_SMACOF)
        st = smacof_minimize(&run.problem, run.ws, &run.rules, 1, x, &run.outcome);
    else
        st = lsmds_minimize(&run.problem, run.ws, &run.rules, x, &run.outcome);
    geob_blas_leave(&blas);
    return stress_run_finish(&run, st, report);
}
