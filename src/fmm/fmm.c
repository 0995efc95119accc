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
 * no O(n) clearing, no allocation. Cost: O(n log n) per source; per settled vertex
 * ~6 edge relaxations, ~12 stencil filings checked and ~3 of them evaluated.
 *
 * A pass is bound by memory latency, not arithmetic (docs/fmm.md has the figures), so
 * the layout is chosen for it: the march runs in the stencils' own numbering of the
 * vertices (Morton order, stencil.c), mapped back at every call that takes or gives
 * a vertex; per-vertex state is split into what every neighbour check reads
 * (distance, stamp, flags: 16 bytes) and what only updates read (pseudo-source and
 * counts); while one vertex is settled, the lists of the next one (one-ring, path,
 * filings with their flags, charts) are prefetched, and a vertex first reached gets
 * where its lists start prefetched, which that prefetch reads. Without the chart
 * prefetch a pass on a 20K grid takes 1.4 times as long.
 */
#include "fmm/fmm.h"

#include <math.h>
#include <string.h>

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
    .progress_interval = GEOB_PROGRESS_INTERVAL,
};

GEOB_DEFINE_OPTIONS_INIT(geob_fmm_options_init_sized, geob_fmm_options, fmm_defaults)

geob_status fmm_take_options(const geob_fmm_options *user, geob_fmm_options *o)
{
    geob_status st;
    if ((st = geob_options_take(o, sizeof *o, &fmm_defaults, user, "fmm options")) ||
        (st =
             GEOB_CHECK_EITHER("fmm options", o, update, GEOB_FMM_POINT_SOURCE, GEOB_FMM_PLANAR)) ||
        (st = GEOB_CHECK_EITHER("fmm options", o, unfold_obtuse, 0, 1)))
        return st;
    if (!(o->stop_radius > 0))
        return geob_fail(GEOB_EINVAL,
                         "fmm options: stop_radius = %g, must be > 0 (INFINITY "
                         "for none)",
                         o->stop_radius);
    if ((st = geob_check_threads(o->n_threads, "fmm options")))
        return st;
    return geob_check_progress_interval(o->progress_interval, "fmm options");
}

/* ---- workspace ------------------------------------------------------------ */

geob_status geob_fmm_workspace_create(const geob_mesh *mesh, geob_fmm_workspace **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_fmm_workspace_create: ws (the output) is NULL");
    *out = NULL;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_fmm_workspace_create: mesh is NULL");
    geob_status st = mesh_stencils_ready(mesh); /* the march's numbering is theirs */
    if (st)
        return st;
    size_t n = mesh->n_verts;
    geob_fmm_workspace *ws = geob_calloc(1, sizeof *ws);
    bool heap_ok = false;
    if (ws) {
        ws->mesh = mesh;
        ws->n_verts = n;
        ws->order = mesh->stencils.order;
        ws->rank = mesh->stencils.rank;
        ws->state = geob_calloc(n + 1, sizeof *ws->state);
        ws->path = geob_calloc(n + 1, sizeof *ws->path);
        ws->settled = geob_alloc_array(n + 1, sizeof *ws->settled);
        heap_ok = index_heap_init(&ws->heap, n);
    }
    if (!ws || !ws->state || !ws->path || !ws->settled || !heap_ok) {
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
    GEOB_FREE_ALL(ws->state, ws->path, ws->settled);
    index_heap_release(&ws->heap);
    mesh_stencils_release(&ws->acute_only);
    geob_free(ws);
}

/* A new run: new stamps (all vertices far again); clear them on wrap-around. */
static void begin_run(geob_fmm_workspace *ws)
{
    ws->open += 2;
    if (ws->open == 0) {
        for (size_t u = 0; u < ws->n_verts; u++)
            ws->state[u].stamp = 0;
        ws->open = 2;
    }
    ws->heap.size = 0;
    ws->n_settled = 0;
}

/* In this section vertices are march numbers. */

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
static inline bool improves(const geob_fmm_workspace *ws, geob_id w, const candidate *c)
{
    const fmm_state *n = &ws->state[w];
    if (!fmm_state_current(ws, w))
        return true;
    if (n->stamp == ws->open + 1)
        return c->dist < n->dist * (1 - FMM_REOPEN_GAIN);
    double margin = FMM_TIE_MARGIN * n->dist;
    if (c->dist < n->dist - margin)
        return true;
    return !c->by_edge && (n->flags & FMM_BY_EDGE) && c->dist <= n->dist + margin;
}

/* The value a candidate for w must beat: above it by the tie margin where an edge
 * update set it (a triangle update may replace an equal one), INFINITY if none. */
static inline double current_value(const geob_fmm_workspace *ws, geob_id w)
{
    const fmm_state *n = &ws->state[w];
    if (!fmm_state_current(ws, w))
        return INFINITY;
    return n->flags & FMM_BY_EDGE ? n->dist * (1 + 2 * FMM_TIE_MARGIN) : n->dist;
}

/* Give w the candidate's value: w enters the heap, or is reopened, or moves up in it. */
static inline void lower_to(geob_fmm_workspace *ws, geob_id w, const candidate *c)
{
    fmm_state *n = &ws->state[w];
    bool in_heap = n->stamp == ws->open;
    if (!fmm_state_current(ws, w))
        n->flags = 0;
    n->stamp = ws->open;
    n->dist = c->dist;
    n->flags = (n->flags & ~FMM_BY_EDGE) | (c->by_edge ? FMM_BY_EDGE : 0);
    ws->path[w] = (fmm_path){.sigma = c->sigma,
                             .n_edges = c->n_edges,
                             .n_rim = c->n_rim,
                             .pseudo = c->pseudo};
    if (in_heap)
        index_heap_lower(&ws->heap, w, c->dist);
    else
        index_heap_push(&ws->heap, c->dist, w);
}

/* Whether the corridor admits march number u at distance d: first by the ellipse that
 * admitted the last vertex (*hint; neighbours mostly share it), then by any. */
static inline bool corridor_admits(const fmm_corridor *c, geob_id u, double d, size_t *hint)
{
    if (d < c->radius)
        return true;
    const float *to_focus = c->focus_dist + (size_t)u * FMM_FOCI;
    float x = (float)d;
    if (c->sum[*hint] - to_focus[*hint] > x)
        return true;
    for (size_t g = c->first_active; g < FMM_FOCI; g++)
        if (c->sum[g] - to_focus[g] > x) {
            *hint = g;
            return true;
        }
    return false;
}

/* Whether the march's bound (how->bound, not NULL) lets w take the value d. */
static inline bool admits(const geob_fmm_workspace *ws, const fmm_march *how, geob_id w, double d)
{
    return d < how->bound[ws->order[w]];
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

static inline update point_source_update(const mesh_chart *s, double ra, double rb, double beat)
{
    update none = {NAN, 0};
    double along = ((ra - rb) * (ra + rb) + s->len * s->len) * s->half_inv_len;
    double h2 = (ra - along) * (ra + along);
    if (!(h2 >= -1e-12 * (ra * ra + s->len * s->len)))
        return none;
    double h = h2 > 0 ? sqrt(h2) : 0.0;       /* h = 0: S on the line, at a or b */
    double height = h - s->cy;                /* > 0 */
    double cross = s->cx * h - along * s->cy; /* crossing x times height */
    double slack = 1e-12 * s->len * height;
    if (!(cross >= -slack && cross <= s->len * height + slack))
        return none;
    double dx = along - s->cx;
    double dist2 = dx * dx + height * height;
    if (!(dist2 < beat * beat))
        return none; /* cannot improve: spare the square root */
    /* tau is only compared (count_steps), so it needs no clamping to [0, 1] */
    return (update){sqrt(dist2), cross / (s->len * height)};
}

/* The plane wave through (a, da) and (b, db) with unit slope, moving towards C:
 * gradient n with n_x = (db - da) / len and n_y = -sqrt(1 - n_x^2); valid when its
 * characteristic through C, followed back, crosses a-b. */
static inline update planar_update(const mesh_chart *s, double da, double db)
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
static inline void count_steps(uint32_t flags, const fmm_path *pa, const fmm_path *pb, double tau,
                               candidate *c)
{
    if (tau < FMM_EDGE_CROSSING && (flags & STENCIL_EDGE_A)) {
        c->n_edges = pa->n_edges + 1;
        c->n_rim = pa->n_rim + ((flags & STENCIL_RIM_A) != 0);
    } else if (tau > 1 - FMM_EDGE_CROSSING && (flags & STENCIL_EDGE_B)) {
        c->n_edges = pb->n_edges + 1;
        c->n_rim = pb->n_rim + ((flags & STENCIL_RIM_B) != 0);
    } else {
        const fmm_path *parent = tau <= 0.5 ? pa : pb;
        c->n_edges = parent->n_edges + 1;
        c->n_rim = parent->n_rim;
    }
}

/* Evaluate filing k of stencils st, filed under `self`, for its vertex w; both its
 * vertices (self and the other) are settled. */
static inline __attribute__((always_inline)) void apply_stencil(const mesh_stencils *st,
                                                                geob_fmm_workspace *ws,
                                                                geob_id self, size_t k,
                                                                bool point_source,
                                                                const fmm_march *how, bool bounded)
{
    const mesh_trigger *t = &st->trigger[k];
    const mesh_chart *s = &st->chart[k];
    uint32_t flags = st->trigger_flags[k];
    geob_id a = flags & STENCIL_SELF_B ? t->other : self;
    geob_id b = flags & STENCIL_SELF_B ? self : t->other;
    geob_id w = t->w;
    double da = ws->state[a].dist, db = ws->state[b].dist;
    const fmm_path *pa = &ws->path[a], *pb = &ws->path[b];
    candidate best = {.dist = INFINITY};
    bool found = false;
    if (!point_source) {
        update u = planar_update(s, da, db);
        found = u.dist >= 0;
        if (found) {
            best = (candidate){.dist = u.dist, .pseudo = GEOB_NONE};
            count_steps(flags, pa, pb, u.tau, &best);
        }
    } else {
        /* a and b reached along different bends: the flatter front, from the pseudo-
         * source with the smaller sigma, errs long rather than short */
        const fmm_path *q = pa->sigma <= pb->sigma ? pa : pb;
        double sigma = q->sigma;
        update u = point_source_update(s, da - sigma, db - sigma, current_value(ws, w) - sigma);
        found = u.dist >= 0;
        if (found) {
            best = (candidate){.dist = sigma + u.dist, .pseudo = q->pseudo, .sigma = sigma};
            count_steps(flags, pa, pb, u.tau, &best);
        }
    }
    /* a virtual vertex also offers the straight path to it across the unfolded strip,
     * the counterpart of an edge update (taken when the front runs through it) */
    if (!(flags & STENCIL_EDGE_A) || !(flags & STENCIL_EDGE_B)) {
        bool virtual_a = !(flags & STENCIL_EDGE_A);
        geob_id v = virtual_a ? a : b;
        const fmm_path *pv = virtual_a ? pa : pb;
        double dv = virtual_a ? da : db;
        double bx = virtual_a ? s->cx : s->len - s->cx;
        double reach = sqrt(bx * bx + s->cy * s->cy); /* |C - v| */
        bool bend = st->can_bend[v];
        candidate c = {.dist = dv + reach,
                       .n_edges = pv->n_edges + 1,
                       .n_rim = pv->n_rim,
                       .pseudo = bend ? v : pv->pseudo,
                       .sigma = bend ? dv : pv->sigma,
                       .by_edge = 1};
        if (!found || c.dist < best.dist) {
            best = c;
            found = true;
        }
    }
    if (found && improves(ws, w, &best) && (!bounded || admits(ws, how, w, best.dist)))
        lower_to(ws, w, &best);
}

/* ---- the march ------------------------------------------------------------------- */

static void march_from_seeds(const geob_mesh *mesh, const fmm_march *how, geob_fmm_workspace *ws);

void fmm_run(const geob_mesh *mesh, geob_id source, const fmm_march *how, geob_fmm_workspace *ws)
{
    begin_run(ws);
    geob_id u = ws->rank[source];
    lower_to(ws, u, &(candidate){.dist = 0.0, .pseudo = u, .sigma = 0.0});
    march_from_seeds(mesh, how, ws);
}

void fmm_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                    size_t n_seeds, const fmm_march *how, geob_fmm_workspace *ws)
{
    begin_run(ws);
    for (size_t i = 0; i < n_seeds; i++) {
        geob_id u = ws->rank[seeds[i]];
        candidate c = {.dist = values[i], .pseudo = u, .sigma = values[i]};
        if (improves(ws, u, &c))
            lower_to(ws, u, &c);
    }
    march_from_seeds(mesh, how, ws);
}

/* The march proper, from whatever the heap holds, on graph g (the stencils' numbering,
 * their triangles only with `triangles`). Inlined into one copy per combination of the
 * constant flags that march_from_seeds() passes, so that the common march (point
 * source, no bound, no corridor) tests none of them per update.
 * A corridor is checked when a vertex comes to the top of the heap (its distance to
 * the last admitting focus prefetched meanwhile): one outside is left unsettled with
 * the value -INFINITY, which every later update and stencil passes over, and is never
 * listed. */
static inline __attribute__((always_inline)) void march_on(const mesh_stencils *g,
                                                           const fmm_march *how,
                                                           geob_fmm_workspace *ws, bool triangles,
                                                           bool point_source, bool bounded,
                                                           bool narrow)
{
    size_t targets_left = how->n_targets;
    double stop_radius = how->stop_radius;
    const geob_id *order = ws->order;
    index_heap *heap = &ws->heap;
    const uint32_t settled_stamp = ws->open + 1;
    size_t hint = 0; /* the corridor's ellipse that admitted the last vertex */

    while (heap->size > 0) {
        if (heap->entry[0].key > stop_radius)
            break;
        geob_id v = index_heap_pop(heap).v;
        if (heap->size > 0) {
            /* the likely next vertex: start loading its lists and path while this
             * one runs (the charts are most of its bytes) */
            geob_id next = heap->entry[0].v;
            __builtin_prefetch(&g->nbr[g->nbr_start[next]]);
            __builtin_prefetch(&ws->path[next]);
            if (triangles) {
                size_t first = g->trigger_start[next], end = g->trigger_start[next + 1];
                __builtin_prefetch(&g->trigger[first]);
                __builtin_prefetch(&g->trigger[end > first ? end - 1 : first]);
                __builtin_prefetch(&g->trigger_flags[first]);
                const char *chart = (const char *)&g->chart[first];
                const char *chart_end = (const char *)&g->chart[end];
                for (; chart < chart_end; chart += 64)
                    __builtin_prefetch(chart);
            }
            if (narrow) {
                const float *to_focus = how->corridor->focus_dist + (size_t)next * FMM_FOCI;
                __builtin_prefetch(to_focus + hint);
                __builtin_prefetch(to_focus + how->corridor->first_active);
            }
        }
        fmm_state *sv = &ws->state[v];
        sv->stamp = settled_stamp;
        if (narrow && !corridor_admits(how->corridor, v, sv->dist, &hint)) {
            sv->dist = -INFINITY;
            continue;
        }
        if (!(sv->flags & FMM_LISTED)) {
            sv->flags |= FMM_LISTED;
            ws->settled[ws->n_settled++] = v;
            if (targets_left && how->is_target && how->is_target[order[v]] && --targets_left == 0) {
                stop_radius = fmin(stop_radius, how->radius_after_targets);
                if (!(sv->dist < stop_radius))
                    break;
            }
        }

        /* the lists' ends kept in locals: the heap's size_t stores could alias them */
        const double dv = sv->dist;
        const fmm_path pv = ws->path[v];
        const bool bend = g->can_bend[v];
        const fmm_state *state = ws->state;
        for (size_t i = g->nbr_start[v], end = g->nbr_start[v + 1]; i < end; i++) {
            const mesh_arc *e = &g->nbr[i];
            double d = dv + e->length;
            const fmm_state *sw = &state[e->v];
            if ((sw->stamp | 1u) == settled_stamp && d >= sw->dist * (1 - FMM_TIE_MARGIN))
                continue; /* the common case: no gain */
            /* a path bends only where it may: elsewhere it keeps its pseudo-source */
            candidate c = {.dist = d,
                           .n_edges = pv.n_edges + 1,
                           .n_rim = pv.n_rim + e->rim,
                           .pseudo = bend ? v : pv.pseudo,
                           .sigma = bend ? dv : pv.sigma,
                           .by_edge = 1};
            if (improves(ws, e->v, &c) && (!bounded || admits(ws, how, e->v, c.dist))) {
                if (!fmm_state_current(ws, e->v)) {
                    /* first reached: where its lists start, read by the prefetch
                     * above when it comes to the top of the heap, is a miss otherwise */
                    __builtin_prefetch(&g->nbr_start[e->v]);
                    if (triangles)
                        __builtin_prefetch(&g->trigger_start[e->v]);
                }
                lower_to(ws, e->v, &c);
            }
        }
        if (!triangles)
            continue;
        const mesh_trigger *trigger = g->trigger;
        const uint8_t *trigger_flags = g->trigger_flags;
        for (size_t k = g->trigger_start[v], end = g->trigger_start[v + 1]; k < end; k++) {
            const mesh_trigger t = trigger[k];
            /* a settled w can only gain from a wide corner (see FMM_REOPEN_GAIN) */
            if (state[t.other].stamp == settled_stamp && (!narrow || state[t.other].dist >= 0) &&
                (state[t.w].stamp != settled_stamp || (trigger_flags[k] & STENCIL_WIDE)))
                apply_stencil(g, ws, v, k, point_source, how, bounded);
        }
    }
}

static void march_from_seeds(const geob_mesh *mesh, const fmm_march *how, geob_fmm_workspace *ws)
{
    const mesh_stencils *st = how->stencils;
    bool bounded = how->bound, narrow = how->corridor,
         point_source = how->update == GEOB_FMM_POINT_SOURCE;
    if (!st)
        march_on(&mesh->stencils, how, ws, false, true, bounded, narrow);
    else if (point_source && !bounded && !narrow)
        march_on(st, how, ws, true, true, false, false);
    else if (point_source && !bounded)
        march_on(st, how, ws, true, true, false, true);
    else
        march_on(st, how, ws, true, point_source, bounded, narrow);
}

geob_status fmm_march_for(const geob_mesh *mesh, const geob_fmm_options *o, geob_fmm_workspace *ws,
                          fmm_march *how)
{
    *how = (fmm_march){.stencils = &mesh->stencils,
                       .update = o->update,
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
        return geob_fail(GEOB_EMISMATCH,
                         "fmm: the workspace was made for another mesh (of %zu "
                         "vertices; this one has %zu): make one per mesh with "
                         "geob_fmm_workspace_create()",
                         ws->n_verts, mesh->n_verts);
    return GEOB_OK;
}

/* The run's values into the caller's arrays (INFINITY and 0 where not reached). */
static void fill_values(const geob_mesh *mesh, const geob_fmm_workspace *ws, double *dist,
                        uint32_t *n_edges, uint32_t *n_rim)
{
    for (size_t v = 0; v < mesh->n_verts; v++) {
        fmm_value n = {INFINITY, 0, 0};
        if (fmm_reached(ws, (geob_id)v))
            n = fmm_reached_value(ws, (geob_id)v);
        dist[v] = n.dist;
        if (n_edges)
            n_edges[v] = n.n_edges;
        if (n_rim)
            n_rim[v] = n.n_rim;
    }
}

geob_status geob_fmm_distance(const geob_mesh *mesh, geob_id source,
                              const geob_fmm_options *options, geob_fmm_workspace *ws, double *dist,
                              uint32_t *n_edges, uint32_t *n_rim)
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
    fill_values(mesh, ws, dist, n_edges, n_rim);
    return GEOB_OK;
}

geob_status geob_fmm_distance_from(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                                   const geob_fmm_options *options, geob_fmm_workspace *ws,
                                   double *dist, uint32_t *n_edges, uint32_t *n_rim)
{
    geob_fmm_options o;
    geob_status st;
    if (!mesh || !dist || (n_sources && !sources))
        return geob_fail(GEOB_EINVAL, "geob_fmm_distance_from: %s is NULL",
                         !mesh   ? "mesh"
                         : !dist ? "dist"
                                 : "sources");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "fmm")) ||
        (st = check_ws(mesh, ws)))
        return st;
    if (n_sources == 0)
        return geob_fail(GEOB_EINVAL, "fmm: no sources");
    if ((st = mesh_check_vertices(mesh, sources, n_sources, "fmm", "source")))
        return st;
    double *zeros = geob_calloc(n_sources, sizeof *zeros);
    if (!zeros)
        return geob_fail(GEOB_ENOMEM, "fmm: no memory for %zu sources", n_sources);
    fmm_march how;
    if (!(st = fmm_march_for(mesh, &o, ws, &how))) {
        fmm_run_seeded(mesh, sources, zeros, n_sources, &how, ws);
        fill_values(mesh, ws, dist, n_edges, n_rim);
    }
    geob_free(zeros);
    return st;
}

void fmm_fill_row(const geob_fmm_workspace *ws, const geob_id *targets, size_t n_targets,
                  double *dist, double *weight)
{
    for (size_t c = 0; c < n_targets; c++) {
        geob_id v = targets ? targets[c] : (geob_id)c;
        if (!fmm_reached(ws, v)) {
            dist[c] = INFINITY;
            if (weight)
                weight[c] = 0.0;
            continue;
        }
        fmm_value n = fmm_reached_value(ws, v);
        dist[c] = n.dist;
        if (weight)
            weight[c] = geob_path_weight(n.n_edges, n.n_rim);
    }
}

geob_status geob_fmm_distance_many(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                                   const geob_id *targets, size_t n_targets,
                                   const geob_fmm_options *options, double *dist, size_t ld_dist,
                                   double *weight, size_t ld_weight)
{
    return fmm_many(mesh, sources, n_sources, targets, n_targets, options, dist, ld_dist, weight,
                    ld_weight, NULL, NULL);
}

/* What the rows of fmm_many share. */
typedef struct fmm_rows {
    const geob_mesh *mesh;
    const geob_id *sources;
    const fmm_march *how;
    geob_fmm_workspace **ws; /* one per thread */
    const geob_id *targets;
    size_t n_targets;
    double *dist, *weight;
    size_t ld_dist, ld_weight;
    fmm_row_fn row_done;
    void *row_user;
} fmm_rows;

static geob_status fmm_row(void *user, int thread, size_t r)
{
    const fmm_rows *rows = user;
    geob_fmm_workspace *mine = rows->ws[thread];
    fmm_run(rows->mesh, rows->sources[r], rows->how, mine);
    fmm_fill_row(mine, rows->targets, rows->n_targets, rows->dist + r * rows->ld_dist,
                 rows->weight ? rows->weight + r * rows->ld_weight : NULL);
    if (rows->row_done)
        rows->row_done(rows->row_user, r, mine);
    return GEOB_OK;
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
                         !mesh      ? "mesh"
                         : !sources ? "sources"
                                    : "dist");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "fmm")))
        return st;
    if (!targets && n_targets != mesh->n_verts)
        return geob_fail(GEOB_EINVAL,
                         "fmm: targets is NULL (all vertices) but n_targets = %zu, "
                         "not n_verts = %zu",
                         n_targets, mesh->n_verts);
    if (ld_dist < n_targets || (weight && ld_weight < n_targets))
        return geob_fail(GEOB_EINVAL, "fmm: leading dimension %zu is less than n_targets = %zu",
                         ld_dist < n_targets ? ld_dist : ld_weight, n_targets);
    if ((st = mesh_check_vertices(mesh, sources, n_sources, "fmm", "source")))
        return st;
    if (targets && (st = mesh_check_vertices(mesh, targets, n_targets, "fmm", "target")))
        return st;
    if (n_sources == 0)
        return GEOB_OK;

    n_threads = geob_threads_for_rows(o.n_threads, n_sources);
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

    fmm_rows rows = {.mesh = mesh,
                     .sources = sources,
                     .how = &how,
                     .ws = ws,
                     .targets = targets,
                     .n_targets = n_targets,
                     .dist = dist,
                     .ld_dist = ld_dist,
                     .weight = weight,
                     .ld_weight = ld_weight,
                     .row_done = row_done,
                     .row_user = row_user};
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user, o.progress_interval);
    size_t n_done = 0;
    if (geob_parallel_rows(n_sources, n_threads, fmm_row, &rows, &pacer, GEOB_STAGE_FMM, 0, 1,
                           &n_done, NULL))
        st = geob_fail(GEOB_ECANCELED, "fmm: canceled after %zu of %zu sources", n_done,
                       n_sources); /* rows cannot fail: only a cancel stops them */
done:
    for (int t = 0; ws && t < n_threads; t++)
        geob_fmm_workspace_free(ws[t]);
    geob_free(ws);
    geob_free(is_target);
    return st;
}
