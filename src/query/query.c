/*
 * Queries (Wuhrer et al., section 5, and DESIGN.md "the bounds"): for a pair of
 * vertices, the canonical form's estimate of their geodesic on the complete surface,
 * and an interval that contains it.
 *
 * For each vertex involved, one march over the scan gives: its geodesics to the
 * samples (to insert it into the form, form_insert_point), its geodesic to the other
 * vertex with the path's counts m and m_h, and its rim lower bounds lb_e for every rim
 * edge e. The upper bound is the length of a path traced on the mesh from j down i's
 * field (bounds/trace.c): certified whatever fast marching's error. j is marched too on a scan
 * with holes (the rim term), and on one without only for an estimate from the form
 * (query_plan_j). The tight lower bound's rim term and the interval are assembled in
 * bounds/bounds.c, from these facts of the scan alone (bounds_facts).
 *
 * The estimate comes, by default, from the scan with its holes filled (geob_fill): one
 * more march, on the filled mesh, from i until j is settled (a pair alone: kept to the
 * ellipse about i and j that holds the shortest paths, query_filled_pair; a batch: one
 * march per vertex to all its partners); it is clamped into the
 * interval, which the fill never changes. Pairs in different components take the
 * filled mesh's geodesic where a patch joins the two (fill_join.c), else the
 * canonical form's distance, or without one the bridge
 * min_{e,f} d_e(i) + segdist(e, f) + d_f(j), d_e(v) the scan geodesic from v to the
 * nearer end of rim edge e: the rim term's sum with distances in place of their lower
 * bounds, by the same split into reach and term. Certified-exact pairs keep the scan's
 * geodesic.
 *
 * Batches march each distinct vertex once, on all threads; the field from one vertex
 * takes, besides its own march, one march seeded at the rim vertices for a relaxed
 * rim term (lb_f(j) >= min(delta(j,u), delta(j,v)) - |uv| / 2) and one tracing of
 * the whole field.
 */
#include "query/query.h"
#include "core/vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *geob_answer_source_name(geob_answer_source source)
{
    switch (source) {
    case GEOB_SOURCE_FILLED: return "filled";
    case GEOB_SOURCE_FORM: return "form";
    case GEOB_SOURCE_SCAN: return "scan";
    case GEOB_SOURCE_BRIDGE: return "bridge";
    }
    return "unknown";
}

double geob_answer_weight(const geob_answer *answer)
{
    return answer ? geob_path_weight(answer->n_edges, answer->n_rim) : NAN;
}

int geob_answer_certified(const geob_form *form, const geob_query_options *options,
                          const geob_answer *answer)
{
    geob_query_options o;
    if (!form || !answer || bounds_take_options(options, &o) != GEOB_OK)
        return 0;
    return bounds_certified(geob_form_mesh(form), &o, answer->exact);
}

geob_status query_check_form(const geob_form *form, const geob_query_options *o)
{
    if (o->estimate == GEOB_ESTIMATE_FORM && form->n_samples == 0)
        return geob_fail(GEOB_EINVAL, "query: estimates from the form need a canonical embedding, "
                                      "and this form has none (built with n_samples = 0)");
    return GEOB_OK;
}

query_plan query_plan_for(const geob_form *form, const geob_query_options *o)
{
    bool filled = form->fill && o->estimate == GEOB_ESTIMATE_FILLED;
    bool samples = form->n_samples > 0;
    query_plan plan = {.filled = filled,
                       .form_all = samples && !filled,
                       .form_across = samples && filled,
                       .bridge = !samples && filled && form->mesh->n_components > 1};
    bounds_plan_init(&plan.scan, form->mesh, &form->rim, o);
    return plan;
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
    /* the scan's marches depend on the mesh and its rim alone, not on the options */
    const query_plan plan = query_plan_for(form, &bounds_defaults);
    if ((st = bounds_workspace_init(&ws->scan, &plan.scan)))
        goto done;
    if (!(ws->delta_r = geob_alloc_array(s, sizeof *ws->delta_r)) ||
        !(ws->weight_r = geob_alloc_array(s, sizeof *ws->weight_r))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for a workspace of %zu vertices", n);
        goto done;
    }
    if (form->fill) {
        const geob_mesh *filled = geob_fill_mesh(form->fill);
        if ((st = geob_fmm_workspace_create(filled, &ws->filled_fmm)) ||
            (st = geob_exact_workspace_create(filled, &ws->filled_exact)))
            goto done;
        if (!(ws->is_target = geob_calloc(filled->n_verts + 1, sizeof *ws->is_target)) ||
            !(ws->targets = geob_alloc_array(filled->n_verts + 1, sizeof *ws->targets)) ||
            !(ws->cap = geob_alloc_array(filled->n_verts + 1, sizeof *ws->cap))) {
            st = geob_fail(GEOB_ENOMEM, "query: no memory for a workspace of %zu vertices",
                           filled->n_verts);
            goto done;
        }
    }
    if (!(ws->near = geob_alloc_array(2 * r, sizeof *ws->near)) ||
        !(ws->seeds = geob_alloc_array(2 * r, sizeof *ws->seeds)) ||
        !(ws->seed_values = geob_alloc_array(2 * r, sizeof *ws->seed_values))) {
        st = geob_fail(GEOB_ENOMEM, "query: no memory for a workspace of %zu rim edges", r);
        goto done;
    }
    if (form->n_samples)
        form_gower_prepare(form->coords, form->n_samples, form->dim, &ws->gower);
done:
    if (st) {
        geob_query_workspace_free(ws);
        return st;
    }
    *out = ws;
    return GEOB_OK;
}

geob_status query_workspace_for(const geob_form *form, geob_query_workspace **ws,
                                geob_query_workspace **own)
{
    *own = NULL;
    if (*ws)
        return (*ws)->form == form ? GEOB_OK
                                   : geob_fail(GEOB_EMISMATCH, "query: the workspace was made "
                                                               "for another form");
    geob_status st = geob_query_workspace_create(form, own);
    *ws = *own;
    return st;
}

void geob_query_workspace_free(geob_query_workspace *ws)
{
    if (!ws)
        return;
    bounds_workspace_release(&ws->scan);
    geob_free(ws->delta_r);
    geob_free(ws->weight_r);
    geob_fmm_workspace_free(ws->filled_fmm);
    geob_exact_workspace_free(ws->filled_exact);
    GEOB_FREE_ALL(ws->is_target, ws->targets, ws->cap, ws->near, ws->seeds, ws->seed_values,
                  ws->field, ws->rim_start, ws);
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

void query_filled_flag(geob_query_workspace *ws, geob_id target, double upper)
{
    if (!ws->is_target[target]) {
        ws->is_target[target] = 1;
        ws->targets[ws->n_targets++] = target;
    }
    ws->filled_reach = fmax(ws->filled_reach, upper);
}

/* The stop radius of an exact run on the filled mesh that settles every vertex within
 * `upper` of its source: its rounding allowed for. */
static double filled_stop(double upper)
{
    return isfinite(upper) ? upper * (1 + QUERY_FILLED_EXACT_SLACK) : INFINITY;
}

geob_status query_filled_march(geob_query_workspace *ws, const geob_query_options *o, geob_id v)
{
    const geob_mesh *filled = geob_fill_mesh(ws->form->fill);
    geob_status st = GEOB_OK;
    ws->filled_exact_run = o->geodesics == GEOB_GEODESICS_EXACT;
    if (ws->filled_exact_run) {
        exact_targets targets = {ws->targets, ws->n_targets};
        st = exact_run_to(filled, v, &targets,
                          ws->n_targets ? filled_stop(ws->filled_reach) : INFINITY,
                          ws->filled_exact);
    } else {
        geob_fmm_options fo;
        geob_fmm_options_init(&fo);
        fmm_march how;
        /* default options need no stencils of the workspace's own: this cannot fail */
        fmm_march_for(filled, &fo, ws->filled_fmm, &how);
        if (ws->n_targets) {
            how.is_target = ws->is_target;
            how.n_targets = ws->n_targets;
        }
        fmm_run(filled, v, &how, ws->filled_fmm);
    }
    for (size_t t = 0; t < ws->n_targets; t++)
        ws->is_target[ws->targets[t]] = 0;
    ws->n_targets = 0;
    ws->filled_reach = 0;
    return st;
}

/* A pair's fast march on the filled mesh, kept to its ellipse. */
static void filled_pair_fmm(geob_query_workspace *ws, geob_id i, geob_id j, double upper)
{
    const geob_mesh *filled = geob_fill_mesh(ws->form->fill);
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fmm_march how;
    fmm_march_for(filled, &fo, ws->filled_fmm, &how);
    ws->is_target[j] = 1;
    how.is_target = ws->is_target;
    how.n_targets = 1;
    /* A vertex v of a shortest path on the filled mesh has d(i, v) + |v - j| <= d(i, j),
     * and d(i, j) <= upper: the scan is part of the filled mesh. So the march may stop
     * short of every v with d(i, v) >= reach - |v - j|: the ellipse with foci i and j,
     * widened by fast marching's error and a few edges for the updates beside the path. */
    double reach = (1 + BOUNDS_FMM_SLACK) * upper + QUERY_FILLED_MARGIN * filled->mean_edge_length;
    if (isfinite(reach)) {
        const double *q = filled->xyz + 3 * (size_t)j;
        for (size_t v = 0; v < filled->n_verts; v++)
            ws->cap[v] = reach - vec3_dist(filled->xyz + 3 * v, q);
        how.bound = ws->cap;
        fmm_run(filled, i, &how, ws->filled_fmm);
        how.bound = NULL;
    }
    /* fast marching longer than its allowance: the whole ball, as sure as it gets */
    if (!fmm_reached(ws->filled_fmm, j))
        fmm_run(filled, i, &how, ws->filled_fmm);
    ws->is_target[j] = 0;
}

geob_status query_filled_pair(geob_query_workspace *ws, const geob_query_options *o, geob_id i,
                              geob_id j, double upper, double *d)
{
    geob_status st = GEOB_OK;
    ws->filled_exact_run = o->geodesics == GEOB_GEODESICS_EXACT;
    if (ws->filled_exact_run) {
        /* stopped once j is settled, and at the latest at `upper`: the filled mesh's
         * geodesic is at most the scan's */
        const geob_mesh *filled = geob_fill_mesh(ws->form->fill);
        exact_targets target = {&j, 1};
        st = exact_run_to(filled, i, &target, filled_stop(upper), ws->filled_exact);
        if (!st && !exact_reached(ws->filled_exact, j) && isfinite(upper))
            st = exact_run_to(filled, i, &target, INFINITY, ws->filled_exact);
    } else {
        filled_pair_fmm(ws, i, j, upper);
    }
    *d = st ? INFINITY : query_filled_dist(ws, j);
    return st;
}

double query_filled_dist(const geob_query_workspace *ws, geob_id target)
{
    if (ws->filled_exact_run)
        return exact_reached(ws->filled_exact, target) ? ws->filled_exact->dist[target] : INFINITY;
    return fmm_reached_dist(ws->filled_fmm, target);
}

void query_near_rim(const geob_form *form, const double *dist, double *near)
{
    const mesh_rim_table *t = &form->rim;
    for (size_t e = 0; e < t->n; e++)
        near[e] = fmin(dist[t->ends[2 * e]], dist[t->ends[2 * e + 1]]);
}

void query_insert(geob_query_workspace *ws, geob_id v, const double *dist, const uint32_t *m,
                  const uint32_t *m_h, double *x)
{
    const geob_form *form = ws->form;
    int k = form->dim;
    if (form->n_samples == 0)
        return; /* no embedding: nothing to insert into */
    size_t r = sample_index(form, v);
    if (r < form->n_samples) {
        memcpy(x, form->coords + r * (size_t)k, (size_t)k * sizeof *x);
        return;
    }
    for (size_t s = 0; s < form->n_samples; s++) {
        geob_id u = form->samples[s];
        ws->delta_r[s] = dist[u];
        ws->weight_r[s] = isfinite(dist[u]) ? geob_path_weight(m[u], m_h[u]) : 0.0;
    }
    form_insert_point(form, &ws->gower, ws->delta_r, ws->weight_r, ws->scratch, x);
}

static double form_distance(const double *x, const double *y, int k)
{
    double s = 0;
    for (int a = 0; a < k; a++)
        s += (x[a] - y[a]) * (x[a] - y[a]);
    return sqrt(s);
}

/* The estimate of a pair that is not exact, before clamping, and what made it. */
static double model_estimate(const geob_form *form, const query_plan *plan, const query_facts *f,
                             geob_answer_source *source)
{
    if (plan->filled) {
        if (isfinite(f->filled)) {
            *source = GEOB_SOURCE_FILLED;
            return f->filled;
        }
        if (form->n_samples == 0) {
            *source = GEOB_SOURCE_BRIDGE;
            return f->bridge;
        }
    }
    *source = GEOB_SOURCE_FORM;
    return form_distance(f->x_i, f->x_j, form->dim);
}

void query_answer(const geob_form *form, const query_plan *plan, const query_facts *f,
                  geob_answer *a)
{
    bounds_answer(&plan->scan, f->i, f->j, &f->b, a);
    if (a->exact)
        return; /* the scan's geodesic is the answer */
    double raw = model_estimate(form, plan, f, &a->source);
    if (!isfinite(raw))
        raw = a->lower; /* a closed component apart from i's: nothing better is known */
    if (plan->scan.mode == GEOB_BOUNDS_PAPER && a->source == GEOB_SOURCE_FORM)
        a->estimate = raw; /* the paper's estimate, as it is */
    else
        a->estimate = fmin(fmax(raw, a->lower), a->upper);
    a->error_bound = bounds_error_bound(a->estimate, a->lower, a->upper);
}

/* ---- one pair ----------------------------------------------------------------------- */

geob_status query_check_ids(const geob_form *form, geob_id i, geob_id j, const char *where)
{
    size_t n = form->mesh->n_verts;
    if (n == 0)
        return geob_fail(GEOB_EINVAL,
                         "%svertex %u does not exist; the form's mesh has no "
                         "vertices",
                         where, i >= n ? i : j);
    if (i >= n || j >= n)
        return geob_fail(GEOB_EINVAL,
                         "%svertex %u does not exist; the form's mesh has %zu "
                         "(ids 0..%zu)",
                         where, i >= n ? i : j, n, n - 1);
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
    if ((st = bounds_take_options(options, &o)) || (st = query_check_form(form, &o)) ||
        (st = query_check_ids(form, i, j, "query: ")))
        return st;
    geob_query_workspace *own = NULL;
    if ((st = query_workspace_for(form, &ws, &own)))
        return st;
    /* the smaller id first: (j, i) is then (i, j) bit for bit (see query_order) */
    const bool swapped = query_order(&i, &j);

    const geob_mesh *mesh = form->mesh;
    size_t n = mesh->n_verts, R = form->rim.n;
    query_facts f = {.i = i, .j = j, .filled = INFINITY, .bridge = INFINITY};
    bool connected = mesh->component[i] == mesh->component[j];
    const query_plan plan = query_plan_for(form, &o);
    bool joined = plan.filled && query_fill_joins(form, i, j);
    /* the form's estimate needs every vertex's path counts, to weigh the samples */
    bool form_wanted = query_plan_form(&plan, connected || joined);
    bool bridge = !connected && !joined && plan.bridge;
    bounds_workspace *scan = &ws->scan;
    if ((st = bounds_pair(&plan.scan, scan, i, j, form_wanted,
                          query_plan_estimate_j(&plan, connected), &f.b)))
        goto done;
    if (!bounds_is_exact(&plan.scan, &f.b)) {
        const double *di = scan->dist, *dj = scan->dist + n;
        if (form_wanted) {
            query_insert(ws, i, di, scan->n_edges, scan->n_rim, f.x_i);
            query_insert(ws, j, dj, scan->n_edges + n, scan->n_rim + n, f.x_j);
        }
        if (joined) {
            if ((st = query_filled_pair(ws, &o, i, j, f.b.traced, &f.filled)))
                goto done;
        } else if (bridge) {
            query_near_rim(form, di, ws->near);
            query_near_rim(form, dj, ws->near + R);
            f.bridge = bounds_rim_pair_term(mesh, &form->rim, ws->near, ws->near + R, scan->order,
                                            scan->order_j);
        }
    }
    query_answer(form, &plan, &f, answer);
    if (swapped)
        query_order(&answer->j, &answer->i); /* the caller's order back */
done:
    geob_query_workspace_free(own);
    return st;
}
