/*
 * Queries (Wuhrer et al., section 5, and DESIGN.md "the bounds"): for a pair of
 * vertices, the canonical form's estimate of their geodesic on the complete surface,
 * and an interval that contains it.
 *
 * For each vertex involved, one fast march over the mesh gives: its geodesics to the
 * samples (to insert it into the form, form_insert_point), its geodesic to the other
 * vertex with the path's counts m and m_h, and its rim lower bounds lb_e for every rim
 * edge e. The upper bound is the length of a path traced on the mesh down the march's
 * field (trace.c): certified whatever fast marching's error. The tight lower bound's
 * rim term R_ij = min_{e,f} lb_e(i) + segdist(e, f) + lb_f(j) is split as
 * reach_i(f) = min_e lb_e(i) + segdist(e, f), once per vertex (O(R^2), R rim edges,
 * pruned by sorting lb_e(i)), then min_f reach_i(f) + lb_f(j) per pair (O(R)).
 *
 * Batches march each distinct vertex once, on all threads; the field from one vertex
 * takes, besides its own march, one march seeded at the rim vertices for a relaxed
 * rim term (lb_f(j) >= min(delta(j,u), delta(j,v)) - |uv| / 2) and one tracing of
 * the whole field.
 */
#include "query/query.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static const geob_query_options query_defaults = {
    .struct_size = sizeof(geob_query_options),
    .bounds = GEOB_BOUNDS_TIGHT,
    .fmm_slack = 0.02,
    .n_threads = 0,
    .progress = NULL,
    .progress_user = NULL,
};

void geob_query_options_init_sized(geob_query_options *options, size_t struct_size)
{
    geob_options_fill(options, struct_size, &query_defaults, sizeof query_defaults);
}

geob_status query_take_options(const geob_query_options *user, geob_query_options *o)
{
    *o = query_defaults;
    geob_status st = geob_options_take(o, sizeof *o, user, "query options");
    if (st)
        return st;
    if (o->bounds != GEOB_BOUNDS_TIGHT && o->bounds != GEOB_BOUNDS_PAPER)
        return geob_fail(GEOB_EINVAL, "query options: bounds = %d, must be GEOB_BOUNDS_TIGHT or "
                         "GEOB_BOUNDS_PAPER", (int)o->bounds);
    if (!(o->fmm_slack >= 0 && o->fmm_slack < 1))
        return geob_fail(GEOB_EINVAL, "query options: fmm_slack = %g, must be in [0, 1)",
                         o->fmm_slack);
    if (o->n_threads < 0)
        return geob_fail(GEOB_EINVAL, "query options: n_threads = %d, must be >= 0 (0 = all)",
                         o->n_threads);
    return GEOB_OK;
}

/* ---- workspace ------------------------------------------------------------------ */

geob_status geob_query_workspace_create(const geob_form *form, geob_query_workspace **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_query_workspace_create: ws (the output) is NULL");
    *out = NULL;
    if (!form)
        return geob_fail(GEOB_EINVAL, "geob_query_workspace_create: form is NULL");
    const geob_mesh *mesh = form->mesh;
    size_t n = mesh->n_verts, r = form->rim.n + 1, s = form->n_samples;
    geob_status st = GEOB_OK;
    geob_query_workspace *ws = geob_calloc(1, sizeof *ws);
    if (!ws)
        return geob_fail(GEOB_ENOMEM, "query: no memory for a workspace");
    ws->form = form;
    if ((st = geob_fmm_workspace_create(mesh, &ws->fmm)) ||
        (st = trace_workspace_create(mesh, &ws->trace)))
        goto done;
    if (!(ws->dist = geob_alloc_array(2 * n + 1, sizeof *ws->dist)) ||
        !(ws->n_edges = geob_alloc_array(2 * n + 1, sizeof *ws->n_edges)) ||
        !(ws->n_rim = geob_alloc_array(2 * n + 1, sizeof *ws->n_rim)) ||
        !(ws->lb = geob_alloc_array(2 * r, sizeof *ws->lb)) ||
        !(ws->reach = geob_alloc_array(r, sizeof *ws->reach)) ||
        !(ws->order = geob_alloc_array(r, sizeof *ws->order)) ||
        !(ws->delta_r = geob_alloc_array(s, sizeof *ws->delta_r)) ||
        !(ws->weight_r = geob_alloc_array(s, sizeof *ws->weight_r))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for a workspace of %zu vertices", n);
        goto done;
    }
    form_gower_prepare(form->coords, form->n_samples, form->dim, &ws->gower);
done:
    if (st) {
        geob_query_workspace_free(ws);
        return st;
    }
    *out = ws;
    return GEOB_OK;
}

void geob_query_workspace_free(geob_query_workspace *ws)
{
    if (!ws)
        return;
    geob_fmm_workspace_free(ws->fmm);
    trace_workspace_free(ws->trace);
    geob_free(ws->dist);
    geob_free(ws->n_edges);
    geob_free(ws->n_rim);
    geob_free(ws->lb);
    geob_free(ws->reach);
    geob_free(ws->order);
    geob_free(ws->delta_r);
    geob_free(ws->weight_r);
    geob_free(ws);
}

/* ---- per vertex --------------------------------------------------------------------- */

/* The sample index of vertex v, or the form's n_samples if v is none. */
static size_t sample_index(const geob_form *form, geob_id v)
{
    for (size_t r = 0; r < form->n_samples; r++)
        if (form->samples[r] == v)
            return r;
    return form->n_samples;
}

void query_march(geob_query_workspace *ws, geob_id v, size_t slot)
{
    const geob_mesh *mesh = ws->form->mesh;
    size_t n = mesh->n_verts;
    /* defaults: point-source update with obtuse corners unfolded */
    geob_fmm_distance(mesh, v, NULL, ws->fmm, ws->dist + slot * n, ws->n_edges + slot * n,
                      ws->n_rim + slot * n);
}

void query_insert(geob_query_workspace *ws, geob_id v, const double *dist, const uint32_t *m,
                  const uint32_t *m_h, double *x)
{
    const geob_form *form = ws->form;
    int k = form->dim;
    size_t r = sample_index(form, v);
    if (r < form->n_samples) {
        memcpy(x, form->coords + r * (size_t)k, (size_t)k * sizeof *x);
        return;
    }
    for (size_t s = 0; s < form->n_samples; s++) {
        geob_id u = form->samples[s];
        ws->delta_r[s] = dist[u];
        ws->weight_r[s] = !isfinite(dist[u]) ? 0.0
                          : m[u] ? 1.0 - (double)m_h[u] / (double)m[u]
                                 : 1.0;
    }
    form_insert_point(form, &ws->gower, ws->delta_r, ws->weight_r, ws->scratch, x);
}

static double euclid3(const double *p, const double *q)
{
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static double form_distance(const double *x, const double *y, int k)
{
    double s = 0;
    for (int a = 0; a < k; a++)
        s += (x[a] - y[a]) * (x[a] - y[a]);
    return sqrt(s);
}

void query_answer(const geob_form *form, const geob_query_options *o, const query_facts *f,
                  geob_answer *a)
{
    const double *xyz = form->mesh->xyz;
    double euclid = euclid3(xyz + 3 * f->i, xyz + 3 * f->j);
    double d = form_distance(f->x_i, f->x_j, form->dim);
    *a = (geob_answer){.i = f->i, .j = f->j, .holed_geodesic = f->traced,
                       .fmm_distance = f->fmm, .n_edges = f->n_edges, .n_rim = f->n_rim};
    if (f->i == f->j) {
        a->estimate = a->lower = a->upper = a->error_bound = 0.0;
        a->exact = 1;
        return;
    }
    a->upper = f->traced; /* INFINITY across components */
    if (o->bounds == GEOB_BOUNDS_PAPER) {
        a->lower = euclid;
        a->exact = isfinite(f->traced) && f->n_rim == 0;
        a->estimate = a->exact ? fmin(fmax(f->fmm, a->lower), a->upper) : d;
    } else {
        /* the mesh's geodesic is at most the traced path and about fast marching's value:
         * the smaller of the two, less the slack, stays below it */
        double on_mesh = fmin(f->fmm, f->traced);
        double held = fmin(on_mesh, f->rim);
        a->lower = fmax(euclid, isfinite(held) ? held / (1 + o->fmm_slack) : euclid);
        a->lower = fmin(a->lower, a->upper);
        a->exact = isfinite(on_mesh) && on_mesh <= f->rim;
        double raw = a->exact ? on_mesh : d;
        a->estimate = isfinite(a->upper) ? fmin(fmax(raw, a->lower), a->upper) : fmax(raw, a->lower);
    }
    if (!isfinite(a->upper) || !(a->estimate > 0))
        a->error_bound = INFINITY;
    else
        a->error_bound = fmax(fabs(a->estimate - a->lower), fabs(a->upper - a->estimate)) /
                         a->estimate;
}

/* ---- one pair ----------------------------------------------------------------------- */

geob_status query_check_ids(const geob_form *form, geob_id i, geob_id j, const char *where)
{
    size_t n = form->mesh->n_verts;
    if (i >= n || j >= n)
        return geob_fail(GEOB_EINVAL, "%svertex %u does not exist; the form's mesh has %zu "
                         "(ids 0..%zu)", where, i >= n ? i : j, n, n ? n - 1 : 0);
    return GEOB_OK;
}

geob_status geob_query_pair(const geob_form *form, geob_id i, geob_id j,
                            const geob_query_options *options, geob_query_workspace *ws,
                            geob_answer *answer)
{
    geob_query_options o;
    geob_status st;
    if (!form || !answer)
        return geob_fail(GEOB_EINVAL, "geob_query_pair: %s is NULL", form ? "answer" : "form");
    if ((st = query_take_options(options, &o)) || (st = query_check_ids(form, i, j, "query: ")))
        return st;
    geob_query_workspace *own = NULL;
    if (!ws) {
        if ((st = geob_query_workspace_create(form, &own)))
            return st;
        ws = own;
    } else if (ws->form != form) {
        return geob_fail(GEOB_EMISMATCH, "query: the workspace was made for another form");
    }

    const geob_mesh *mesh = form->mesh;
    size_t n = mesh->n_verts, R = form->rim.n;
    query_facts f = {.i = i, .j = j};
    query_march(ws, i, 0);
    query_march(ws, j, 1);
    const double *di = ws->dist, *dj = ws->dist + n;
    query_insert(ws, i, di, ws->n_edges, ws->n_rim, f.x_i);
    query_insert(ws, j, dj, ws->n_edges + n, ws->n_rim + n, f.x_j);
    f.fmm = di[j];
    f.n_edges = ws->n_edges[j];
    f.n_rim = ws->n_rim[j];
    /* each march gives a path; either is a bound, the shorter the better one */
    double back;
    trace_path_length(mesh, di, i, j, ws->trace, &f.traced, NULL);
    trace_path_length(mesh, dj, j, i, ws->trace, &back, NULL);
    f.traced = fmin(f.traced, back);
    f.rim = INFINITY;
    if (o.bounds == GEOB_BOUNDS_TIGHT && R > 0) {
        mesh_rim_lower(&form->rim, di, ws->lb);
        mesh_rim_lower(&form->rim, dj, ws->lb + R);
        mesh_rim_reach(form->mesh, &form->rim, ws->lb, ws->order, ws->reach);
        f.rim = mesh_rim_term(&form->rim, ws->reach, ws->lb + R);
    }
    query_answer(form, &o, &f, answer);
    geob_query_workspace_free(own);
    return GEOB_OK;
}
