/*
 * The query options, checked once for queries on a form and on a scan alone, and the
 * public plan of a scan's bounds (geob_scan_bounds): certified intervals from the mesh
 * alone, with no form, no fill and no estimate but the scan's own geodesic.
 *
 * A geob_scan_bounds owns its plan (the mesh's rim table built once, like an FFTW plan)
 * and one thread's workspace, so that each pair costs its marches only.
 */
#include "bounds/bounds.h"

#include <math.h>

const geob_query_options bounds_defaults = {
    .struct_size = sizeof(geob_query_options),
    .bounds = GEOB_BOUNDS_TIGHT,
    .fmm_slack = BOUNDS_FMM_SLACK,
    .n_threads = 0,
    .progress = NULL,
    .progress_user = NULL,
    .estimate = GEOB_ESTIMATE_FILLED,
    .geodesics = GEOB_GEODESICS_EXACT,
    .progress_interval = GEOB_PROGRESS_INTERVAL,
};

GEOB_DEFINE_OPTIONS_INIT(geob_query_options_init_sized, geob_query_options, bounds_defaults)

geob_status bounds_take_options(const geob_query_options *user, geob_query_options *o)
{
    geob_status st;
    if ((st = geob_options_take(o, sizeof *o, &bounds_defaults, user, "query options")) ||
        (st = GEOB_CHECK_EITHER("query options", o, bounds, GEOB_BOUNDS_TIGHT, GEOB_BOUNDS_PAPER)))
        return st;
    if (!(o->fmm_slack >= 0 && o->fmm_slack < 1))
        return geob_fail(GEOB_EINVAL, "query options: fmm_slack = %g, must be in [0, 1)",
                         o->fmm_slack);
    if ((st = geob_check_threads(o->n_threads, "query options")) ||
        (st = GEOB_CHECK_EITHER("query options", o, geodesics, GEOB_GEODESICS_FMM,
                                GEOB_GEODESICS_EXACT)) ||
        (st = GEOB_CHECK_EITHER("query options", o, estimate, GEOB_ESTIMATE_FILLED,
                                GEOB_ESTIMATE_FORM)))
        return st;
    return geob_check_progress_interval(o->progress_interval, "query options");
}

bool bounds_certified(const geob_mesh *mesh, const geob_query_options *o, bool exact)
{
    /* the argument of the bounds assumes a manifold surface with pieces missing */
    if (geob_mesh_n_nonmanifold_edges(mesh) > 0 || geob_mesh_n_nonmanifold_vertices(mesh) > 0)
        return false;
    if (o->bounds == GEOB_BOUNDS_PAPER)
        return !exact; /* the paper's point interval of a flagged pair is a guess */
    return o->geodesics == GEOB_GEODESICS_EXACT;
}

/* ---- the public plan ------------------------------------------------------------------ */

struct geob_scan_bounds {
    geob_query_options options;
    bounds_plan plan;
    bounds_workspace scan;
};

geob_status geob_scan_bounds_create(const geob_mesh *mesh, const geob_query_options *options,
                                    geob_scan_bounds **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_scan_bounds_create: out is NULL");
    *out = NULL;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_scan_bounds_create: mesh is NULL");
    geob_status st = mesh_require_valid(mesh, "scan bounds");
    if (st)
        return st;
    geob_scan_bounds *b = geob_calloc(1, sizeof *b);
    if (!b)
        return geob_fail(GEOB_ENOMEM, "scan bounds: no memory");
    if ((st = bounds_take_options(options, &b->options)) ||
        (st = bounds_plan_create(&b->plan, mesh, &b->options))) {
        geob_free(b);
        return st;
    }
    if ((st = bounds_workspace_init(&b->scan, &b->plan))) {
        geob_scan_bounds_free(b);
        return st;
    }
    *out = b;
    return GEOB_OK;
}

void geob_scan_bounds_free(geob_scan_bounds *b)
{
    if (!b)
        return;
    bounds_workspace_release(&b->scan);
    bounds_plan_release(&b->plan);
    geob_free(b);
}

geob_status geob_scan_bounds_pair(geob_scan_bounds *b, geob_id i, geob_id j, geob_answer *answer)
{
    if (!b || !answer)
        return geob_fail(GEOB_EINVAL, "geob_scan_bounds_pair: %s is NULL", b ? "answer" : "bounds");
    size_t n = b->plan.mesh->n_verts;
    if (n == 0)
        return geob_fail(GEOB_EINVAL,
                         "scan bounds: vertex %u does not exist; the mesh has no "
                         "vertices",
                         i);
    if (i >= n || j >= n)
        return geob_fail(GEOB_EINVAL,
                         "scan bounds: vertex %u does not exist; the mesh has %zu "
                         "(ids 0..%zu)",
                         i >= n ? i : j, n, n - 1);
    /* the smaller id first, as every query answers a pair */
    geob_id lo = i < j ? i : j, hi = i < j ? j : i;
    bounds_facts f;
    geob_status st = bounds_pair(&b->plan, &b->scan, lo, hi, false, false, &f);
    if (st)
        return st;
    bounds_answer(&b->plan, lo, hi, &f, answer);
    answer->i = i;
    answer->j = j;
    return GEOB_OK;
}

int geob_scan_bounds_certified(const geob_scan_bounds *b, const geob_answer *answer)
{
    return b && answer && bounds_certified(b->plan.mesh, &b->options, answer->exact);
}
