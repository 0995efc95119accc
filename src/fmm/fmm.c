/*
 * Fast marching on triangulated surfaces (Kimmel & Sethian, "Computing geodesic paths
 * on manifolds", PNAS 1998), with the path counts of Wuhrer, Ben Azouz & Shu.
 *
 * Vertices are settled in order of distance, Dijkstra-like, from a 4-ary indexed heap
 * whose entries carry their keys. Settling a vertex v
 *   - relaxes each edge v-w: d(w) <= d(v) + |vw|, one step, a rim step on a rim edge;
 *   - evaluates each stencil (triangle update, see stencil.c) that uses v and whose
 *     other vertex is settled too: each stencil is evaluated exactly once per march.
 * Triangle updates come in two kinds:
 *   - point source (default): each vertex carries a pseudo-source p, the vertex where
 *     its path last bent (the source, a rim vertex the path wraps around, a saddle),
 *     with the distance sigma there. From a and b with the same p, the unfolded
 *     position S of p is where |S - a| = d(a) - sigma and |S - b| = d(b) - sigma, on
 *     the far side of a-b, and d(C) = sigma + |S - C| when the segment S-C crosses
 *     a-b. Exact wherever the unfolded strip between C and p is planar. Where a and b
 *     disagree on p (next to the shadow of a bend), the pseudo-source with the
 *     smaller sigma is used: its flatter front errs long, not short. An edge update
 *     makes its start the pseudo-source where paths can bend there (rims, saddles,
 *     bow-ties: mesh->can_bend), and keeps the old one elsewhere. A virtual vertex
 *     of a split obtuse corner also offers the straight path to it across the
 *     unfolded strip, the counterpart of an edge update;
 *   - planar (Kimmel-Sethian): the plane wave through (a, d(a)) and (b, d(b)) with unit
 *     slope, valid when its characteristic through C crosses a-b. First order.
 * The crossing point also carries the counts: a path crossing a-b inherits m and m_h
 * from the nearer of a and b and adds one step through the face's interior; when it
 * crosses at a or b itself, the step runs along that edge (a rim step on a rim edge).
 * Where a triangle update only equals an edge update (a path along the edge), the
 * triangle's pseudo-source is kept, so that straight paths keep their source.
 *
 * A point-source front is curved, so a stencil's last vertex can settle after the
 * vertex it serves; such a vertex is reopened when the stencil improves it clearly
 * (FMM_REOPEN_GAIN). This keeps planar meshes exact and costs a few pops.
 *
 * State lives in a workspace stamped per run, so a run touches only what it reaches:
 * no O(n) clearing, no allocation. Cost: O(n log n) per source, ~12 stencil
 * evaluations and ~6 edge relaxations per settled vertex.
 */
#include "fmm/fmm.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* A triangle update must beat the current value by this relative margin: where it
 * only equals the edge update (a path along the edge), the edge update and its count
 * stand. */
#define FMM_TIE_MARGIN 1e-12
/* A crossing this close to an end of a-b is a step along that edge. */
#define FMM_EDGE_CROSSING 1e-6
/* A settled vertex is reopened when a stencil completed after it improves it by this
 * relative gain: a curved front can reach the far vertex of a stencil after the vertex
 * the stencil serves. That takes a corner near a right angle or wider (STENCIL_WIDE);
 * other stencils are not evaluated for settled vertices. */
#define FMM_REOPEN_GAIN 1e-9

static const geob_fmm_options fmm_defaults = {
    .struct_size = sizeof(geob_fmm_options),
    .update = GEOB_FMM_POINT_SOURCE,
    .unfold_obtuse = 1,
    .stop_radius = INFINITY,
    .stop_at_targets = 1,
    .n_threads = 0,
    .progress = NULL,
    .progress_user = NULL,
};

void geob_fmm_options_init_sized(geob_fmm_options *options, size_t struct_size)
{
    geob_options_fill(options, struct_size, &fmm_defaults, sizeof fmm_defaults);
}

geob_status fmm_take_options(const geob_fmm_options *user, geob_fmm_options *o)
{
    *o = fmm_defaults;
    geob_status st = geob_options_take(o, sizeof *o, user, "fmm options");
    if (st)
        return st;
    if (o->update != GEOB_FMM_POINT_SOURCE && o->update != GEOB_FMM_PLANAR)
        return geob_fail(GEOB_EINVAL, "fmm options: update = %d, must be GEOB_FMM_POINT_SOURCE "
                         "or GEOB_FMM_PLANAR", (int)o->update);
    if (o->unfold_obtuse != 0 && o->unfold_obtuse != 1)
        return geob_fail(GEOB_EINVAL, "fmm options: unfold_obtuse = %d, must be 0 or 1",
                         o->unfold_obtuse);
    if (!(o->stop_radius > 0))
        return geob_fail(GEOB_EINVAL, "fmm options: stop_radius = %g, must be > 0 (INFINITY "
                         "for none)", o->stop_radius);
    if (o->n_threads < 0)
        return geob_fail(GEOB_EINVAL, "fmm options: n_threads = %d, must be >= 0 (0 = all)",
                         o->n_threads);
    return GEOB_OK;
}

/* ---- workspace ------------------------------------------------------------ */

geob_status geob_fmm_workspace_create(const geob_mesh *mesh, geob_fmm_workspace **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_fmm_workspace_create: ws (the output) is NULL");
    *out = NULL;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_fmm_workspace_create: mesh is NULL");
    size_t n = mesh->n_verts;
    geob_fmm_workspace *ws = geob_calloc(1, sizeof *ws);
    if (ws) {
        ws->mesh = mesh;
        ws->n_verts = n;
        ws->node = geob_calloc(n + 1, sizeof *ws->node);
        ws->heap = geob_alloc_array(n + 1, sizeof *ws->heap);
        ws->settled = geob_alloc_array(n + 1, sizeof *ws->settled);
    }
    if (!ws || !ws->node || !ws->heap || !ws->settled) {
        geob_fmm_workspace_free(ws);
        return geob_fail(GEOB_ENOMEM, "fmm: no memory for a workspace of %zu vertices", n);
    }
    *out = ws;
    return GEOB_OK;
}

void geob_fmm_workspace_free(geob_fmm_workspace *ws)
{
    if (!ws)
        return;
    geob_free(ws->node);
    geob_free(ws->heap);
    geob_free(ws->settled);
    mesh_stencils_release(&ws->acute_only);
    geob_free(ws);
}

/* A new run: bump the stamp (all vertices far again); clear stamps on wrap-around. */
static void begin_run(geob_fmm_workspace *ws)
{
    if (++ws->run == 0) {
        for (size_t v = 0; v < ws->n_verts; v++)
            ws->node[v].stamp = 0;
        ws->run = 1;
    }
    ws->heap_size = 0;
    ws->n_settled = 0;
}

/* ---- 4-ary indexed heap ------------------------------------------------------ */

static void heap_place(geob_fmm_workspace *ws, size_t i, fmm_heap_entry e)
{
    ws->heap[i] = e;
    ws->node[e.v].pos = (uint32_t)i;
}

static void heap_sift_up(geob_fmm_workspace *ws, size_t i, fmm_heap_entry e)
{
    while (i > 0) {
        size_t parent = (i - 1) / 4;
        if (ws->heap[parent].key <= e.key)
            break;
        heap_place(ws, i, ws->heap[parent]);
        i = parent;
    }
    heap_place(ws, i, e);
}

static fmm_heap_entry heap_pop(geob_fmm_workspace *ws)
{
    fmm_heap_entry top = ws->heap[0];
    fmm_heap_entry last = ws->heap[--ws->heap_size];
    size_t n = ws->heap_size, i = 0;
    if (n == 0)
        return top;
    for (;;) {
        size_t child = 4 * i + 1;
        if (child >= n)
            break;
        size_t best = child;
        size_t end = child + 4 < n ? child + 4 : n;
        for (size_t c = child + 1; c < end; c++)
            if (ws->heap[c].key < ws->heap[best].key)
                best = c;
        if (ws->heap[best].key >= last.key)
            break;
        heap_place(ws, i, ws->heap[best]);
        i = best;
    }
    heap_place(ws, i, last);
    return top;
}

/* What an update proposes for a vertex. */
typedef struct candidate {
    double dist;
    uint32_t n_edges, n_rim;
    geob_id pseudo;
    double sigma;
    uint32_t by_edge;
} candidate;

/* Whether `c` should replace the current value of w: it must be shorter by the tie
 * margin, except that a triangle update may replace an equal edge update; a settled
 * vertex is reopened only for a clear gain. */
static bool improves(const geob_fmm_workspace *ws, geob_id w, const candidate *c)
{
    const fmm_node *n = &ws->node[w];
    if (n->stamp != ws->run)
        return true;
    if (n->pos == FMM_SETTLED)
        return c->dist < n->dist * (1 - FMM_REOPEN_GAIN);
    double margin = FMM_TIE_MARGIN * n->dist;
    if (c->dist < n->dist - margin)
        return true;
    return !c->by_edge && (n->flags & FMM_BY_EDGE) && c->dist <= n->dist + margin;
}

/* The value a candidate for w must beat: above it by the tie margin where an edge
 * update set it (a triangle update may replace an equal one), INFINITY if none. */
static double current_value(const geob_fmm_workspace *ws, geob_id w)
{
    const fmm_node *n = &ws->node[w];
    if (n->stamp != ws->run)
        return INFINITY;
    return n->flags & FMM_BY_EDGE ? n->dist * (1 + 2 * FMM_TIE_MARGIN) : n->dist;
}

/* Give w (not settled) the candidate's value. */
static void lower_to(geob_fmm_workspace *ws, geob_id w, const candidate *c)
{
    fmm_node *n = &ws->node[w];
    size_t i;
    if (n->stamp != ws->run) {
        n->stamp = ws->run;
        n->flags = 0;
        i = ws->heap_size++;
    } else if (n->pos == FMM_SETTLED) {
        i = ws->heap_size++; /* reopened */
    } else {
        i = n->pos;
    }
    n->dist = c->dist;
    n->sigma = c->sigma;
    n->n_edges = c->n_edges;
    n->n_rim = c->n_rim;
    n->pseudo = c->pseudo;
    n->flags = (n->flags & ~FMM_BY_EDGE) | (c->by_edge ? FMM_BY_EDGE : 0);
    heap_sift_up(ws, i, (fmm_heap_entry){c->dist, w});
}

/* ---- triangle updates ---------------------------------------------------------- */

/* Distance from C to a point source S at distance ra from a and rb from b, on the far
 * side of a-b, with the crossing parameter tau along a-b (0 at a, 1 at b); dist is
 * NAN when S does not exist, the segment S-C misses a-b, or |S - C| >= beat (the
 * value to improve on, minus sigma: INFINITY if none). In the edge's chart S is
 * (along, h) and the segment S-C crosses y = 0 at x = (cx h - along cy) / (h - cy). */
typedef struct update {
    double dist;
    double tau;
} update;

static update point_source_update(const mesh_trigger *s, double ra, double rb, double beat)
{
    update none = {NAN, 0};
    double along = ((ra - rb) * (ra + rb) + s->len * s->len) * s->half_inv_len;
    double h2 = (ra - along) * (ra + along);
    if (!(h2 >= -1e-12 * (ra * ra + s->len * s->len)))
        return none;
    double h = h2 > 0 ? sqrt(h2) : 0.0; /* h = 0: S on the line, at a or b */
    double height = h - s->cy;           /* > 0 */
    double cross = s->cx * h - along * s->cy; /* crossing x times height */
    double slack = 1e-12 * s->len * height;
    if (!(cross >= -slack && cross <= s->len * height + slack))
        return none;
    double dx = along - s->cx;
    double dist2 = dx * dx + height * height;
    if (!(dist2 < beat * beat))
        return none; /* cannot improve: spare the square root */
    double tau = cross / (s->len * height);
    return (update){sqrt(dist2), fmin(fmax(tau, 0.0), 1.0)};
}

/* The plane wave through (a, da) and (b, db) with unit slope, moving towards C:
 * gradient n with n_x = (db - da) / len and n_y = -sqrt(1 - n_x^2); valid when its
 * characteristic through C, followed back, crosses a-b. */
static update planar_update(const mesh_trigger *s, double da, double db)
{
    update none = {NAN, 0};
    double nx = (db - da) / s->len;
    if (!(nx > -1 && nx < 1))
        return none;
    double ny = -sqrt(1 - nx * nx);
    double cross = s->cx + s->cy * nx / -ny; /* where the back-ray from C meets y = 0 */
    if (!(cross >= 0 && cross <= s->len))
        return none;
    return (update){da + nx * s->cx + ny * s->cy, cross / s->len};
}

/* Counts of a path that crosses a-b at tau and ends at C. */
static void count_steps(const mesh_trigger *s, const fmm_node *na, const fmm_node *nb,
                        double tau, candidate *c)
{
    if (tau < FMM_EDGE_CROSSING && (s->flags & STENCIL_EDGE_A)) {
        c->n_edges = na->n_edges + 1;
        c->n_rim = na->n_rim + ((s->flags & STENCIL_RIM_A) != 0);
    } else if (tau > 1 - FMM_EDGE_CROSSING && (s->flags & STENCIL_EDGE_B)) {
        c->n_edges = nb->n_edges + 1;
        c->n_rim = nb->n_rim + ((s->flags & STENCIL_RIM_B) != 0);
    } else {
        const fmm_node *parent = tau <= 0.5 ? na : nb;
        c->n_edges = parent->n_edges + 1;
        c->n_rim = parent->n_rim;
    }
}

/* The point-source candidate through pseudo-source (p, sigma); false if not valid. */
static bool through_pseudo(const mesh_trigger *s, const fmm_node *na, const fmm_node *nb,
                           geob_id p, double sigma, double beat, candidate *c)
{
    update u = point_source_update(s, na->dist - sigma, nb->dist - sigma, beat - sigma);
    if (!(u.dist >= 0))
        return false;
    *c = (candidate){.dist = sigma + u.dist, .pseudo = p, .sigma = sigma};
    count_steps(s, na, nb, u.tau, c);
    return true;
}

/* Evaluate stencil s, filed under `self`, for its vertex w; both its vertices (self
 * and s->other) are settled. */
static void apply_stencil(const geob_mesh *mesh, geob_fmm_workspace *ws, geob_id self,
                          const mesh_trigger *s, geob_fmm_update kind, const double *bound)
{
    geob_id a = s->flags & STENCIL_SELF_B ? s->other : self;
    geob_id b = s->flags & STENCIL_SELF_B ? self : s->other;
    geob_id w = s->w;
    const fmm_node *na = &ws->node[a], *nb = &ws->node[b];
    candidate best = {.dist = INFINITY};
    bool found = false;
    if (kind == GEOB_FMM_PLANAR) {
        update u = planar_update(s, na->dist, nb->dist);
        found = u.dist >= 0;
        if (found) {
            best = (candidate){.dist = u.dist, .pseudo = GEOB_NONE};
            count_steps(s, na, nb, u.tau, &best);
        }
    } else {
        /* a and b reached along different bends: the flatter front, from the pseudo-
         * source with the smaller sigma, errs long rather than short */
        const fmm_node *q = na->sigma <= nb->sigma ? na : nb;
        found = through_pseudo(s, na, nb, q->pseudo, q->sigma, current_value(ws, w), &best);
    }
    /* a virtual vertex also offers the straight path to it across the unfolded strip,
     * the counterpart of an edge update (taken when the front runs through it) */
    if (!(s->flags & STENCIL_EDGE_A) || !(s->flags & STENCIL_EDGE_B)) {
        bool virtual_a = !(s->flags & STENCIL_EDGE_A);
        const fmm_node *nv = virtual_a ? na : nb;
        geob_id v = virtual_a ? a : b;
        double bx = virtual_a ? s->cx : s->len - s->cx;
        double reach = sqrt(bx * bx + s->cy * s->cy); /* |C - v| */
        bool bend = mesh->can_bend[v];
        candidate c = {.dist = nv->dist + reach, .n_edges = nv->n_edges + 1, .n_rim = nv->n_rim,
                       .pseudo = bend ? v : nv->pseudo, .sigma = bend ? nv->dist : nv->sigma,
                       .by_edge = 1};
        if (!found || c.dist < best.dist) {
            best = c;
            found = true;
        }
    }
    if (found && improves(ws, w, &best) && (!bound || best.dist < bound[w]))
        lower_to(ws, w, &best);
}

/* ---- the march ------------------------------------------------------------------- */

static void march_from_seeds(const geob_mesh *mesh, const fmm_march *how, geob_fmm_workspace *ws);

void fmm_run(const geob_mesh *mesh, geob_id source, const fmm_march *how, geob_fmm_workspace *ws)
{
    begin_run(ws);
    lower_to(ws, source, &(candidate){.dist = 0.0, .pseudo = source, .sigma = 0.0});
    march_from_seeds(mesh, how, ws);
}

void fmm_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                    size_t n_seeds, const fmm_march *how, geob_fmm_workspace *ws)
{
    begin_run(ws);
    for (size_t i = 0; i < n_seeds; i++) {
        candidate c = {.dist = values[i], .pseudo = seeds[i], .sigma = values[i]};
        if (improves(ws, seeds[i], &c))
            lower_to(ws, seeds[i], &c);
    }
    march_from_seeds(mesh, how, ws);
}

/* The march proper, from whatever the heap holds. */
static void march_from_seeds(const geob_mesh *mesh, const fmm_march *how, geob_fmm_workspace *ws)
{
    size_t targets_left = how->n_targets;
    const mesh_stencils *st = how->stencils;
    const double *bound = how->bound;

    while (ws->heap_size > 0) {
        if (ws->heap[0].key > how->stop_radius)
            break;
        fmm_heap_entry top = heap_pop(ws);
        geob_id v = top.v;
        if (ws->heap_size > 0) {
            /* the likely next vertex: start loading its lists while this one runs */
            geob_id next = ws->heap[0].v;
            __builtin_prefetch(&mesh->nbr[mesh->nbr_start[next]]);
            if (st)
                __builtin_prefetch(&st->trigger[st->trigger_start[next]]);
        }
        fmm_node *nv = &ws->node[v];
        nv->pos = FMM_SETTLED;
        if (!(nv->flags & FMM_LISTED)) {
            nv->flags |= FMM_LISTED;
            ws->settled[ws->n_settled++] = v;
            if (how->is_target && how->is_target[v] && --targets_left == 0)
                break;
        }

        const double dv = nv->dist;
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
            const mesh_nbr *e = &mesh->nbr[i];
            double d = dv + e->length;
            const fmm_node *nw = &ws->node[e->v];
            if (nw->stamp == ws->run && d >= nw->dist * (1 - FMM_TIE_MARGIN))
                continue; /* the common case: no gain */
            /* a path bends only where it may: elsewhere it keeps its pseudo-source */
            bool bend = mesh->can_bend[v];
            candidate c = {.dist = d, .n_edges = nv->n_edges + 1,
                           .n_rim = nv->n_rim + e->rim, .pseudo = bend ? v : nv->pseudo,
                           .sigma = bend ? dv : nv->sigma, .by_edge = 1};
            if (improves(ws, e->v, &c) && (!bound || c.dist < bound[e->v]))
                lower_to(ws, e->v, &c);
        }
        if (!st)
            continue;
        for (size_t i = st->trigger_start[v]; i < st->trigger_start[v + 1]; i++) {
            const mesh_trigger *t = &st->trigger[i];
            /* a settled w can only gain from a wide corner (see FMM_REOPEN_GAIN) */
            if (fmm_is_settled(ws, t->other) &&
                ((t->flags & STENCIL_WIDE) || !fmm_is_settled(ws, t->w)))
                apply_stencil(mesh, ws, v, t, how->update, bound);
        }
    }
}

geob_status fmm_march_for(const geob_mesh *mesh, const geob_fmm_options *o,
                          geob_fmm_workspace *ws, fmm_march *how)
{
    *how = (fmm_march){.stencils = &mesh->stencils, .update = o->update,
                       .stop_radius = o->stop_radius};
    if (o->unfold_obtuse)
        return GEOB_OK;
    if (!ws->acute_only.trigger_start) {
        geob_status st = mesh_stencils_build(mesh, false, &ws->acute_only);
        if (st)
            return st;
    }
    how->stencils = &ws->acute_only;
    return GEOB_OK;
}

/* ---- public calls ------------------------------------------------------------------ */

static geob_status check_ws(const geob_mesh *mesh, const geob_fmm_workspace *ws)
{
    if (!ws)
        return geob_fail(GEOB_EINVAL, "fmm: ws is NULL; make one with geob_fmm_workspace_create()");
    /* its caches (the acute-only stencils) belong to one mesh */
    if (ws->mesh != mesh)
        return geob_fail(GEOB_EMISMATCH, "fmm: the workspace was made for another mesh (of %zu "
                         "vertices; this one has %zu): make one per mesh with "
                         "geob_fmm_workspace_create()", ws->n_verts, mesh->n_verts);
    return GEOB_OK;
}

geob_status geob_fmm_distance(const geob_mesh *mesh, geob_id source,
                              const geob_fmm_options *options, geob_fmm_workspace *ws,
                              double *dist, uint32_t *n_edges, uint32_t *n_rim)
{
    geob_fmm_options o;
    geob_status st;
    if (!mesh || !dist)
        return geob_fail(GEOB_EINVAL, "geob_fmm_distance: %s is NULL", mesh ? "dist" : "mesh");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "fmm")) ||
        (st = check_ws(mesh, ws)))
        return st;
    if (source >= mesh->n_verts)
        return geob_fail(GEOB_EINVAL, "fmm: source vertex %u of %zu", source, mesh->n_verts);
    fmm_march how;
    if ((st = fmm_march_for(mesh, &o, ws, &how)))
        return st;

    fmm_run(mesh, source, &how, ws);
    for (size_t v = 0; v < mesh->n_verts; v++) {
        const fmm_node *n = &ws->node[v];
        bool settled = fmm_reached(ws, (geob_id)v);
        dist[v] = settled ? n->dist : INFINITY;
        if (n_edges)
            n_edges[v] = settled ? n->n_edges : 0;
        if (n_rim)
            n_rim[v] = settled ? n->n_rim : 0;
    }
    return GEOB_OK;
}

/* One row of the many-sources call. */
static void fill_row(const geob_fmm_workspace *ws, const geob_id *targets, size_t n_targets,
                     double *dist, double *weight)
{
    for (size_t c = 0; c < n_targets; c++) {
        geob_id v = targets ? targets[c] : (geob_id)c;
        const fmm_node *n = &ws->node[v];
        bool settled = fmm_reached(ws, v);
        dist[c] = settled ? n->dist : INFINITY;
        if (weight)
            weight[c] = settled ? geob_path_weight(n->n_edges, n->n_rim) : 0.0;
    }
}

geob_status geob_fmm_distance_many(const geob_mesh *mesh, const geob_id *sources,
                                   size_t n_sources, const geob_id *targets, size_t n_targets,
                                   const geob_fmm_options *options, double *dist, size_t ld_dist,
                                   double *weight, size_t ld_weight)
{
    return fmm_many(mesh, sources, n_sources, targets, n_targets, options, dist, ld_dist, weight,
                    ld_weight, NULL, NULL);
}

geob_status fmm_many(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                     const geob_id *targets, size_t n_targets, const geob_fmm_options *options,
                     double *dist, size_t ld_dist, double *weight, size_t ld_weight,
                     fmm_row_fn row_done, void *row_user)
{
    geob_status st = GEOB_OK;
    geob_fmm_options o;
    geob_fmm_workspace **ws = NULL;
    uint8_t *is_target = NULL;
    int n_threads = 0;

    if (!mesh || (n_sources && (!sources || !dist)))
        return geob_fail(GEOB_EINVAL, "geob_fmm_distance_many: %s is NULL",
                         !mesh ? "mesh" : !sources ? "sources" : "dist");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "fmm")))
        return st;
    if (!targets && n_targets != mesh->n_verts)
        return geob_fail(GEOB_EINVAL, "fmm: targets is NULL (all vertices) but n_targets = %zu, "
                         "not n_verts = %zu", n_targets, mesh->n_verts);
    if (ld_dist < n_targets || (weight && ld_weight < n_targets))
        return geob_fail(GEOB_EINVAL, "fmm: leading dimension %zu is less than n_targets = %zu",
                         ld_dist < n_targets ? ld_dist : ld_weight, n_targets);
    for (size_t r = 0; r < n_sources; r++)
        if (sources[r] >= mesh->n_verts)
            return geob_fail(GEOB_EINVAL, "fmm: source %zu is vertex %u of %zu", r, sources[r],
                             mesh->n_verts);
    for (size_t c = 0; targets && c < n_targets; c++)
        if (targets[c] >= mesh->n_verts)
            return geob_fail(GEOB_EINVAL, "fmm: target %zu is vertex %u of %zu", c, targets[c],
                             mesh->n_verts);
    if (n_sources == 0)
        return GEOB_OK;

    n_threads = geob_threads_resolve(o.n_threads);
    if ((size_t)n_threads > n_sources)
        n_threads = (int)n_sources;
    if (!(ws = geob_calloc((size_t)n_threads, sizeof *ws))) {
        st = geob_fail(GEOB_ENOMEM, "fmm: no memory for %d workspaces", n_threads);
        goto done;
    }
    for (int t = 0; t < n_threads; t++)
        if ((st = geob_fmm_workspace_create(mesh, &ws[t])))
            goto done;
    fmm_march how;
    if ((st = fmm_march_for(mesh, &o, ws[0], &how)))
        goto done;
    size_t n_distinct_targets = 0;
    if (targets && o.stop_at_targets) {
        if (!(is_target = geob_calloc(mesh->n_verts + 1, 1))) {
            st = geob_fail(GEOB_ENOMEM, "fmm: no memory for the target flags");
            goto done;
        }
        for (size_t c = 0; c < n_targets; c++) {
            n_distinct_targets += !is_target[targets[c]];
            is_target[targets[c]] = 1;
        }
        how.is_target = is_target;
        how.n_targets = n_distinct_targets;
    }

    int canceled = 0;
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user);
    size_t n_done = 0;
#pragma omp parallel num_threads(n_threads)
    {
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
        geob_fmm_workspace *mine = ws[me];
#pragma omp for schedule(dynamic, 1)
        for (size_t r = 0; r < n_sources; r++) {
            int stop;
#pragma omp atomic read
            stop = canceled;
            if (stop)
                continue;
            fmm_run(mesh, sources[r], &how, mine);
            fill_row(mine, targets, n_targets, dist + r * ld_dist,
                     weight ? weight + r * ld_weight : NULL);
            if (row_done)
                row_done(row_user, r, mine);
            size_t done_now;
#pragma omp atomic capture
            done_now = ++n_done;
            /* only the thread that entered the library calls back */
            if (me == 0 &&
                geob_pacer_offer(&pacer, GEOB_STAGE_FMM, (double)done_now / (double)n_sources)) {
#pragma omp atomic write
                canceled = 1;
            }
        }
    }
    if (canceled)
        st = geob_fail(GEOB_ECANCELED, "fmm: canceled after %zu of %zu sources", n_done,
                       n_sources);
done:
    for (int t = 0; ws && t < n_threads; t++)
        geob_fmm_workspace_free(ws[t]);
    geob_free(ws);
    geob_free(is_target);
    return st;
}
