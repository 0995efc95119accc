/*
 * Certified upper bounds of geodesic distances: paths traced down a fast-marching field
 * on the mesh surface, and the length of each traced polyline.
 *
 * Why: fast-marching values are not path lengths (they can be slightly short), so they
 * cannot bound the true geodesic from above. The length of any path on the surface can:
 * a path on the incomplete scan is also a path on the complete surface.
 *
 * Algorithm (trace_path_length): a greedy descent of the field, the discrete counterpart
 * of the gradient descent that extracts fast-marching geodesics (Kimmel & Sethian,
 * "Computing geodesic paths on manifolds", PNAS 1998, section 5), done face by face as
 * a Fermat/Snell step. The state P is a vertex, or a point (edge, t) of an edge; its
 * potential d(P) is dist there, modelled along the edge as the distance to a point:
 *     d(s)^2 = (1 - s) d_a^2 + s d_b^2 - s (1 - s) |ab|^2,
 * exact for a point source seen straight (a plane, an unfolded strip; linear
 * interpolation would err long by up to |ab|^2 / 8d and pull the trace to vertices),
 * linear where d_a, d_b, |ab| make no triangle. Each face incident to P (all faces of a
 * vertex; all faces of an edge, more than two on a non-manifold edge) offers straight
 * moves within the face to each of its edges not containing P, to the point Q(s) of
 *     least c(s) = |P - Q(s)| + d(Q(s)),   s in [0, 1],
 * and to both ends. c is convex. With the point model the minimum is where the straight
 * line from P to the model's point, unfolded across the edge's line, crosses it; with the
 * linear one (slope g = (d_b - d_a) / |ab|, P at height h over the line, its foot at
 * `along`), at along - g h / sqrt(1 - g^2) when |g| < 1, else at an end. The move of
 * least c is taken; the trace ends at the source, or goes straight to it from any point
 * of a face that contains it. Each segment lies in one face (or along an edge), so the
 * sum of the 3D lengths |PQ| is the length of a path on the surface, whatever dist says.
 * Termination and progress:
 *   - the greedy move is taken when it lowers the potential (by more than TRACE_DESCENT
 *     of the mesh size); a move that raises it, by less than TRACE_RISE edge lengths, is
 *     taken at most once in TRACE_RISE_GAP steps and up to TRACE_RISE_BUDGET edge
 *     lengths in all: across a face folded over its neighbour the field rises along the
 *     surface, and across a degenerate face a move has length 0. Rising again sooner
 *     means circling a vertex (a saddle, where the models of its edges disagree): the
 *     trace goes on through that vertex when it is within TRACE_NEAR_END of an edge.
 *     Otherwise the best move that descends, else a step along an edge: from a vertex to
 *     the neighbour of least dist when that is lower, from an edge point to the end of
 *     lower dist;
 *   - a vertex is entered only below the dist of the last vertex passed, so no vertex is
 *     passed twice, and the face the trace came through is not offered again;
 *   - after TRACE_STEPS_PER_VERTEX * n_verts + TRACE_STEPS_MIN steps, or at a vertex with
 *     no lower neighbour, an edge walk takes over: to a neighbour that is the source, else
 *     to the neighbour of least dist while that is lower (strictly decreasing, so at most
 *     n_verts steps); stuck at a local minimum of a corrupted field, it ends with an A*
 *     search for the source along edges (Euclidean heuristic), a real path again;
 *   - vertices of another component than the source's, or with dist not finite, give
 *     INFINITY (no path exists, or the field says none).
 * Zero-length edges give no interior moves, only their ends; rims (edges of one face)
 * simply offer one face.
 *
 * Algorithm (trace_field): vertices in order of increasing dist. A trace from v, after
 * reuse_after segments and while its potential is at least TRACE_REUSE_NEAR * reuse_after
 * mean edge lengths (nearer the source it just goes on), collects the ways on through
 * the traces of vertices u with dist[u] < dist[v] - TRACE_REUSE_BAND * reuse_after mean
 * edge lengths (the band is less than a trace descends in reuse_after segments, about
 * half an edge each, so such traces are mostly finished by then):
 *   - at such a vertex u: upper[u];
 *   - for each face F of the trace's point Q and each such corner u of F but Q:
 *     |Q - u| + upper[u] (across F, or along its edge, to u, then u's path), and
 *     |Q - y| + rest where u's trace begins by crossing F to y (across F to y, then on as
 *     u's path, without the bend at u);
 * and ends at the first such vertex, or after TRACE_REUSE_WINDOW * reuse_after segments
 * once it has one, with the shortest whole path seen (the prefix traced plus the way on).
 * Every candidate is a real path, so is the result. reuse_after = 0: no reuse, every
 * vertex traced to the source (the same numbers as trace_path_length).
 *
 * Threads (OpenMP): vertices are handed out one at a time in that order (an atomic
 * counter), all threads sharing one workspace (only its A* state changes, under a lock;
 * the search is rare). A trace reads upper[u] and u's first segment only for the vertices
 * u of lower dist named above, and waits (yielding) until u's trace is published (an
 * atomic flag, set after the values): those were handed out earlier, and the earliest
 * trace not finished never waits, so there is no deadlock. Which traces a trace may reuse
 * depends on dist alone, so the result does not depend on the number of threads or their
 * timing; and there is no barrier, so no thread idles but to wait for a trace it needs.
 *
 * Invariants: every length reported is the 3D length of a polyline from `from` to
 * `source` whose consecutive points share a face (or an edge); the vertices a trace
 * passes have strictly decreasing dist.
 *
 * Cost: trace_path_length takes about 2 L / h steps on a field close to exact (L the
 * distance, h the edge length), each O(vertex degree); no allocation. trace_field sorts
 * once (O(n log n)) and takes about 2 reuse_after steps per vertex (2 L / h per vertex for
 * reuse_after = 0). A workspace holds the A* search's state (O(n_verts)); the
 * vertex-face and edge-face incidences are the mesh's. trace_field adds 57 bytes per
 * vertex (sort key, first segment, flag).
 */
#include "bounds/trace.h"
#include "core/vec3.h"

#include "core/index_heap.h"

#include <assert.h>
#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>

/* An interior point this close to an end of its edge (as a fraction of the edge) is not
 * offered: the end itself is. */
#define TRACE_SNAP 1e-7
/* A move descends if it lowers the potential by more than this fraction of the
 * bounding-box diagonal. */
#define TRACE_DESCENT 1e-13
/* A greedy move may raise the potential by less than TRACE_RISE mean edge lengths, once
 * in TRACE_RISE_GAP steps, TRACE_RISE_BUDGET mean edge lengths in all; circling a vertex
 * within TRACE_NEAR_END of an edge's end goes on through it. */
#define TRACE_RISE 0.1
#define TRACE_RISE_GAP 3
#define TRACE_RISE_BUDGET 2.0
#define TRACE_NEAR_END 0.1
/* Steps of the face descent before the edge walk takes over. */
#define TRACE_STEPS_PER_VERTEX 2
#define TRACE_STEPS_MIN 64
/* trace_field: reuse while the potential is at least TRACE_REUSE_NEAR * reuse_after mean
 * edge lengths, the traces of vertices TRACE_REUSE_BAND * reuse_after mean edge lengths
 * lower; end after TRACE_REUSE_WINDOW * reuse_after segments once a way on is known; at
 * least TRACE_VERTS_PER_THREAD vertices per thread. */
#define TRACE_REUSE_NEAR 1.0
#define TRACE_REUSE_WINDOW 2
#define TRACE_REUSE_BAND 0.25
#define TRACE_VERTS_PER_THREAD 256

/* Per-vertex state of the A* search. */
typedef struct trace_node {
    double g;        /* length of the best path found from the start */
    uint32_t stamp;  /* the entry is this search's only if stamp == run */
    uint32_t closed; /* settled at its final g */
    uint32_t hops;   /* edges of that path */
    uint32_t unused;
} trace_node;

struct trace_workspace {
    size_t n_verts;
    /* the A* search */
    uint32_t run;
    trace_node *node;
    index_heap heap; /* keys g + |x - x_source| */
};

/* Where a trace is: vertex v, or (v = GEOB_NONE) the point (1 - t) x_a + t x_b of edge
 * e = (a, b), a < b as in edge_verts, 0 < t < 1. */
typedef struct trace_point {
    geob_id v;
    geob_id e;
    double t;
} trace_point;

/* A candidate move: to `to`, |PQ| = step, d(Q) = d. */
typedef struct trace_move {
    double cost; /* step + d */
    double step;
    double d;
    trace_point to;
    geob_id face; /* the face the move crosses; GEOB_NONE along an edge */
} trace_move;

/* How a finished trace of trace_field begins: its first segment crosses `face` (GEOB_NONE
 * if it runs along an edge) and ends at x; the path goes on from x for `rest`. */
typedef struct trace_first {
    double x[3];
    double rest;
    geob_id face;
} trace_first;

/* What trace_field lets a trace reuse: the traces of vertices whose dist is below
 * `limit`; each is finished once done[u] is set (a thread waits for one that is not). */
typedef struct trace_reuse {
    size_t after; /* >= 1: segments before a trace may end on others */
    double near;  /* no reuse where the potential is below this */
    double limit; /* reuse vertices of dist below this */
    const double *dist;
    const double *upper;      /* traced lengths */
    const trace_first *first; /* how the traces begin */
    uint8_t *done;            /* 1 once a vertex's upper and first are written */
} trace_reuse;

/* ---- workspace ------------------------------------------------------------------ */

/* Vertex-face and edge-face incidences of the mesh, as CSR tables. */
geob_status trace_workspace_create(const geob_mesh *mesh, trace_workspace **ws)
{
    if (!ws)
        return geob_fail(GEOB_EINVAL, "trace_workspace_create: ws (the output) is NULL");
    *ws = NULL;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "trace_workspace_create: mesh is NULL");
    geob_status st = GEOB_OK;
    size_t n = mesh->n_verts;
    trace_workspace *w = geob_calloc(1, sizeof *w);
    if (!w)
        return geob_fail(GEOB_ENOMEM, "trace: no memory for a workspace");
    w->n_verts = n;
    w->node = geob_calloc(n + 1, sizeof *w->node);
    bool heap_ok = index_heap_init(&w->heap, n);
    if (!w->node || !heap_ok)
        st = geob_fail(GEOB_ENOMEM, "trace: no memory for a workspace of %zu vertices", n);
    if (st)
        trace_workspace_free(w);
    else
        *ws = w;
    return st;
}

void trace_workspace_free(trace_workspace *ws)
{
    if (!ws)
        return;
    geob_free(ws->node);
    index_heap_release(&ws->heap);
    geob_free(ws);
}

/* ---- geometry ------------------------------------------------------------------- */

/* Coordinates of an edge point: the one formula every use of (e, t) goes through, so
 * that a segment ends exactly where the next begins. */
static void edge_point(const geob_mesh *mesh, geob_id e, double t, double *x)
{
    const double *xa = mesh->xyz + 3 * (size_t)mesh->edge_verts[2 * (size_t)e];
    const double *xb = mesh->xyz + 3 * (size_t)mesh->edge_verts[2 * (size_t)e + 1];
    for (int k = 0; k < 3; k++)
        x[k] = xa[k] + t * (xb[k] - xa[k]);
}

static void locate_point(const geob_mesh *mesh, trace_point pt, double *x)
{
    if (pt.v != GEOB_NONE)
        memcpy(x, mesh->xyz + 3 * (size_t)pt.v, 3 * sizeof *x);
    else
        edge_point(mesh, pt.e, pt.t, x);
}

/* The field at s of an edge of length len with values da, db at its ends, modelled as
 * the distance to a point: d^2 = (1 - s) da^2 + s db^2 - s (1 - s) len^2, exact for a
 * point source seen straight (a plane, an unfolded strip), where linear interpolation
 * errs long by up to len^2 / (8 d) and pulls the descent towards vertices. Where the
 * three lengths make no triangle (no such point: a field steeper than 1, or a corrupted
 * one) the model is linear. Symmetric: (da, db, s) and (db, da, 1 - s) agree. */
static bool is_pointlike(double da, double db, double len)
{
    return len > 0 && fabs(da - db) <= len && da + db >= len;
}

static double interpolate(double da, double db, double len, double s)
{
    if (!is_pointlike(da, db, len))
        return (1 - s) * da + s * db;
    double d2 = (1 - s) * da * da + s * db * db - s * (1 - s) * len * len;
    return d2 > 0 ? sqrt(d2) : 0.0;
}

static double edge_potential(const geob_mesh *mesh, const double *dist, geob_id e, double t)
{
    geob_id a = mesh->edge_verts[2 * (size_t)e], b = mesh->edge_verts[2 * (size_t)e + 1];
    double len = vec3_dist(mesh->xyz + 3 * (size_t)a, mesh->xyz + 3 * (size_t)b);
    return interpolate(dist[a], dist[b], len, t);
}

static double point_potential(const geob_mesh *mesh, const double *dist, trace_point pt)
{
    return pt.v != GEOB_NONE ? dist[pt.v] : edge_potential(mesh, dist, pt.e, pt.t);
}

/* ---- the face descent -------------------------------------------------------------- */

/* The moves on offer from a point P: the best of all (least |PQ| + d(Q)) among those
 * that raise the potential by less than `rise`, and the best of those that lower it.
 * A vertex is offered (offer_vertex) only below `floor`, the dist of the last vertex the
 * trace passed: the vertices of a trace have strictly decreasing dist, so it never comes
 * round again. */
typedef struct trace_choice {
    double here;  /* d(P) */
    double floor; /* dist of the last vertex passed */
    double tiny;  /* a descent must lower d(P) by more than this */
    double rise;  /* a greedy move may raise it by less than this */
    geob_id skip; /* the face the last move crossed: moves back through it are not offered */
    geob_id face; /* the face being offered */
    trace_move best, down;
} trace_choice;

static void consider_move(trace_choice *c, double step, double d, trace_point to)
{
    double cost = step + d;
    if (d < c->here + c->rise && cost < c->best.cost)
        c->best = (trace_move){cost, step, d, to, c->face};
    if (d < c->here - c->tiny && cost < c->down.cost)
        c->down = (trace_move){cost, step, d, to, c->face};
}

static void offer_vertex(const geob_mesh *mesh, const double *dist, const double *x, geob_id a,
                         trace_choice *c)
{
    double d = dist[a];
    /* the move costs at least d: spare the square root where that cannot win */
    if (d < c->floor && d < c->here + c->rise && (d < c->best.cost || d < c->down.cost))
        consider_move(c, vec3_dist(x, mesh->xyz + 3 * (size_t)a), d,
                      (trace_point){a, GEOB_NONE, 0});
}

/* Offer the moves from x, in a face, to that face's edge e with ends a and b (in either
 * order): to a, to b, and to the point Q between them of least |x - Q| + d(Q). Ends of
 * infinite (or NaN) dist are not offered, nor is the interior next to them. */
static void offer_edge(const geob_mesh *mesh, const double *dist, const double *x, geob_id e,
                       geob_id a, geob_id b, trace_choice *c)
{
    double da = dist[a], db = dist[b];
    bool finite_a = da < INFINITY, finite_b = db < INFINITY;
    if (finite_a)
        offer_vertex(mesh, dist, x, a, c);
    if (finite_b)
        offer_vertex(mesh, dist, x, b, c);
    if (!finite_a || !finite_b)
        return;
    const double *xa = mesh->xyz + 3 * (size_t)a, *xb = mesh->xyz + 3 * (size_t)b;
    double ab[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
    double ap[3] = {x[0] - xa[0], x[1] - xa[1], x[2] - xa[2]};
    double len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    if (!(len2 > 0))
        return; /* a zero-length edge: its ends are its only points */
    double len = sqrt(len2);
    double along = (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len;
    double h2 = ap[0] * ap[0] + ap[1] * ap[1] + ap[2] * ap[2] - along * along;
    double h = h2 > 0 ? sqrt(h2) : 0.0;
    double x_best;
    if (is_pointlike(da, db, len)) {
        /* the model's point, unfolded to the far side of the edge's line: the straight
         * line from x to it crosses the line where |x - Q| + d(Q) is least */
        double xs = (da * da - db * db + len * len) / (2 * len);
        double ys2 = da * da - xs * xs, ys = ys2 > 0 ? sqrt(ys2) : 0.0;
        x_best = h + ys > 0 ? along + (xs - along) * h / (h + ys) : along;
    } else {
        /* linear d: c' = (x - along) / |x - Q| + slope, zero where the sine is -slope */
        double slope = (db - da) / len;
        if (!(slope > -1 && slope < 1))
            return; /* c(s) is monotone: an end is best */
        x_best = along - slope * h / sqrt(1 - slope * slope);
    }
    double s = x_best / len;
    if (!(s > TRACE_SNAP && s < 1 - TRACE_SNAP))
        return; /* at (or beyond) an end: offered already */
    bool a_first = a == mesh->edge_verts[2 * (size_t)e];
    double t = a_first ? s : 1 - s, q[3];
    edge_point(mesh, e, t, q);
    /* as edge_potential(), which takes the edge's ends in its order */
    double d = a_first ? interpolate(da, db, len, t) : interpolate(db, da, len, t);
    consider_move(c, vec3_dist(x, q), d, (trace_point){GEOB_NONE, e, t});
}

/* The faces incident to pt: faces[0 .. *count). */
static const geob_id *incident_faces(const geob_mesh *mesh, trace_point pt, size_t *count)
{
    if (pt.v != GEOB_NONE) {
        *count = mesh->vert_face_start[pt.v + 1] - mesh->vert_face_start[pt.v];
        return mesh->vert_face + mesh->vert_face_start[pt.v];
    }
    return mesh_edge_all_faces(mesh, pt.e, count);
}

/* A face incident to pt that has the source as a corner (the first such), or GEOB_NONE. */
static geob_id face_with_source(const geob_mesh *mesh, trace_point pt, geob_id source)
{
    size_t count;
    const geob_id *faces = incident_faces(mesh, pt, &count);
    return mesh_first_face_with_corner(mesh, faces, count, source);
}

/* The face moves from pt (at x) into c (here, tiny, rise and skip set by the caller):
 * through every face of pt but the one the trace came through, which would lead back
 * (a forward move may tie with it where a face is folded over its neighbour). */
static void find_moves(const geob_mesh *mesh, const double *dist, trace_point pt, const double *x,
                       trace_choice *c)
{
    size_t count;
    const geob_id *faces = incident_faces(mesh, pt, &count);
    c->best = c->down = (trace_move){.cost = INFINITY, .d = INFINITY};
    for (size_t i = 0; i < count; i++) {
        geob_id f = faces[i];
        if (f == c->skip)
            continue;
        const geob_id *corner = mesh->faces + 3 * (size_t)f;
        const geob_id *fe = mesh->face_edges + 3 * (size_t)f;
        c->face = f;
        if (pt.v != GEOB_NONE) {
            /* the edge opposite corner k is slot k + 1 */
            int k = mesh_slot_of(corner, pt.v);
            offer_edge(mesh, dist, x, fe[(k + 1) % 3], corner[(k + 1) % 3], corner[(k + 2) % 3], c);
        } else {
            /* pt's edge is slot j: the other two meet at the apex */
            int j = mesh_edge_slot(mesh, f, pt.e);
            geob_id apex = corner[(j + 2) % 3];
            offer_edge(mesh, dist, x, fe[(j + 1) % 3], corner[(j + 1) % 3], apex, c);
            offer_edge(mesh, dist, x, fe[(j + 2) % 3], apex, corner[j], c);
        }
    }
}

/* The neighbour of v of least dist (GEOB_NONE if none is finite); the source itself
 * when it is a neighbour. */
static geob_id lowest_neighbour(const geob_mesh *mesh, const double *dist, geob_id v,
                                geob_id source)
{
    geob_id best = GEOB_NONE;
    double best_d = INFINITY;
    for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
        geob_id w = mesh->nbr[i];
        if (w == source)
            return w;
        if (dist[w] < best_d) {
            best_d = dist[w];
            best = w;
        }
    }
    return best;
}

/* The end of pt's edge of lower dist (the first end on a tie). */
static geob_id lower_end(const geob_mesh *mesh, const double *dist, geob_id e)
{
    geob_id a = mesh->edge_verts[2 * (size_t)e], b = mesh->edge_verts[2 * (size_t)e + 1];
    return dist[b] < dist[a] ? b : a;
}

/* The end of pt's edge that pt lies within TRACE_NEAR_END of (in the edge's length),
 * or GEOB_NONE. */
static geob_id near_end(const geob_mesh *mesh, trace_point pt)
{
    if (pt.t < TRACE_NEAR_END)
        return mesh->edge_verts[2 * (size_t)pt.e];
    if (pt.t > 1 - TRACE_NEAR_END)
        return mesh->edge_verts[2 * (size_t)pt.e + 1];
    return GEOB_NONE;
}

/* ---- the A* search: the last resort on a corrupted field ---------------------------- */

/* Length of a shortest edge path from `start` to `source` (INFINITY if none), by A*
 * with the Euclidean distance to the source as heuristic (consistent: each vertex is
 * closed once, at its final value); *hops its edges. */
static double search_source(const geob_mesh *mesh, geob_id start, geob_id source,
                            trace_workspace *ws, size_t *hops)
{
    const double *xs = mesh->xyz + 3 * (size_t)source;
    if (++ws->run == 0) {
        for (size_t v = 0; v < ws->n_verts; v++)
            ws->node[v].stamp = 0;
        ws->run = 1;
    }
    ws->heap.size = 0;
    ws->node[start] = (trace_node){.g = 0, .stamp = ws->run};
    index_heap_push(&ws->heap, vec3_dist(mesh->xyz + 3 * (size_t)start, xs), start);
    while (ws->heap.size > 0) {
        geob_id v = index_heap_pop(&ws->heap).v;
        trace_node *nv = &ws->node[v];
        nv->closed = 1;
        if (v == source) {
            *hops = nv->hops;
            return nv->g;
        }
        for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
            geob_id w = mesh->nbr[i];
            trace_node *nw = &ws->node[w];
            double g = nv->g + mesh_nbr_length(mesh, (geob_id)v, i);
            bool fresh = nw->stamp != ws->run;
            if (fresh) {
                nw->stamp = ws->run;
                nw->closed = 0;
            } else if (nw->closed || !(g < nw->g)) {
                continue;
            }
            nw->g = g;
            nw->hops = nv->hops + 1;
            double key = g + vec3_dist(mesh->xyz + 3 * (size_t)w, xs);
            if (fresh)
                index_heap_push(&ws->heap, key, w);
            else
                index_heap_lower(&ws->heap, w, key);
        }
    }
    *hops = 0;
    return INFINITY;
}

/* ---- reuse of finished traces -------------------------------------------------------- */

/* Whether the trace of u may be reused, waiting for it to be finished: u's dist is below
 * the limit, so it comes earlier in the order, and every trace it may wait for comes
 * earlier still, so the earliest unfinished trace never waits. */
static bool is_finished(const trace_reuse *r, geob_id u)
{
    if (!(r->dist[u] < r->limit))
        return false;
    for (;;) {
        uint8_t done;
#pragma omp atomic read seq_cst
        done = r->done[u];
        if (done)
            return true;
        sched_yield();
    }
}

/* The least length on from pt (at x) through finished traces, INFINITY if none:
 *   - upper[v] if pt is a finished vertex v (then *at_finished);
 *   - for each face F of pt and each finished corner u of F but pt: |x - u| + upper[u]
 *     (across F, or along its edge, to u, then u's path), and |x - y| + rest where u's
 *     trace begins by crossing F to y (across F to y, then on as u's path, without the
 *     bend at u). */
static double reuse_length(const geob_mesh *mesh, const trace_reuse *r, trace_point pt,
                           const double *x, bool *at_finished)
{
    *at_finished = pt.v != GEOB_NONE && is_finished(r, pt.v) && r->upper[pt.v] < INFINITY;
    if (*at_finished)
        return r->upper[pt.v];
    double on = INFINITY;
    size_t count;
    const geob_id *faces = incident_faces(mesh, pt, &count);
    for (size_t i = 0; i < count; i++) {
        geob_id f = faces[i];
        for (int k = 0; k < 3; k++) {
            geob_id u = mesh->faces[3 * (size_t)f + (size_t)k];
            if (u == pt.v || !is_finished(r, u))
                continue;
            on = fmin(on, vec3_dist(x, mesh->xyz + 3 * (size_t)u) + r->upper[u]);
            if (r->first[u].face == f)
                on = fmin(on, vec3_dist(x, r->first[u].x) + r->first[u].rest);
        }
    }
    return on;
}

/* ---- one trace -------------------------------------------------------------------------- */

/* The end of a trace where the face descent stopped at pt: to the end of lower dist,
 * then down the edges (strictly, so at most n_verts steps), and where that is stuck
 * the A* search (under a lock with `shared`); its length and steps added. */
static void edge_walk(const geob_mesh *mesh, const double *dist, geob_id source, trace_point pt,
                      trace_workspace *ws, bool shared, double *len, size_t *steps)
{
    if (pt.v == GEOB_NONE) {
        double x[3];
        geob_id w = lower_end(mesh, dist, pt.e);
        locate_point(mesh, pt, x);
        *len += vec3_dist(x, mesh->xyz + 3 * (size_t)w);
        (*steps)++;
        pt = (trace_point){w, GEOB_NONE, 0};
    }
    geob_id v = pt.v;
    while (v != source) {
        geob_id w = lowest_neighbour(mesh, dist, v, source);
        if (w == GEOB_NONE || (w != source && !(dist[w] < dist[v]))) {
            size_t hops;
            double rest;
            if (shared) {
#pragma omp critical(trace_search)
                rest = search_source(mesh, v, source, ws, &hops);
            } else {
                rest = search_source(mesh, v, source, ws, &hops);
            }
            *len += rest;
            *steps += hops;
            break;
        }
        *len += vec3_dist(mesh->xyz + 3 * (size_t)v, mesh->xyz + 3 * (size_t)w);
        (*steps)++;
        v = w;
    }
}

/* Trace from `from` to `source`; with `reuse`, ending on finished traces (see trace_field).
 * *length is always the length of one real path: the traced polyline, or a prefix of it
 * followed by a finished trace. With `shared`, threads share ws: only its A* state
 * changes, under a lock (the search is rare: a local minimum of a corrupted field).
 * *first, if not NULL, receives how the path begins. */
static void trace_run(const geob_mesh *mesh, const double *dist, geob_id source, geob_id from,
                      trace_workspace *ws, bool shared, const trace_reuse *reuse, double *length,
                      size_t *n_steps, trace_first *first)
{
    double len = 0, x[3];
    double via = INFINITY; /* the shortest whole path through finished traces seen so far */
    double risen = 0;      /* total rise of the potential so far */
    size_t steps = 0, last_rise = SIZE_MAX; /* SIZE_MAX: none yet */
    const double *xs = mesh->xyz + 3 * (size_t)source;
    const size_t cap = TRACE_STEPS_PER_VERTEX * mesh->n_verts + TRACE_STEPS_MIN;
    const double budget = TRACE_RISE_BUDGET * mesh->mean_edge_length;
    trace_choice c = {.floor = dist[from],
                      .tiny = TRACE_DESCENT * mesh->bbox_diagonal,
                      .rise = TRACE_RISE * mesh->mean_edge_length,
                      .skip = GEOB_NONE};
    trace_point pt = {from, GEOB_NONE, 0};
    trace_first start = {.face = GEOB_NONE}; /* the first segment, x relative to from */

    if (from == source)
        goto done;
    if (!(dist[from] < INFINITY) || mesh->component[from] != mesh->component[source]) {
        len = INFINITY;
        goto done;
    }
    /* the face descent */
    for (;;) {
        if (pt.v == source)
            goto done;
        locate_point(mesh, pt, x);
        geob_id last = face_with_source(mesh, pt, source);
        if (last != GEOB_NONE) {
            if (steps == 0)
                start = (trace_first){{xs[0], xs[1], xs[2]}, -vec3_dist(x, xs), last};
            len += vec3_dist(x, xs);
            steps++;
            goto done;
        }
        c.here = point_potential(mesh, dist, pt);
        if (reuse && steps >= reuse->after && c.here >= reuse->near) {
            bool at_finished;
            double on = reuse_length(mesh, reuse, pt, x, &at_finished);
            if (len + on < via)
                via = len + on;
            /* at a finished vertex the trace would go on as that vertex's did */
            if (at_finished || (via < INFINITY && steps >= TRACE_REUSE_WINDOW * reuse->after)) {
                len = via;
                goto done;
            }
        }
        if (steps >= cap)
            break;
        if (pt.v != GEOB_NONE)
            c.floor = dist[pt.v];
        find_moves(mesh, dist, pt, x, &c);
        trace_move move = c.best;
        double up = fmax(0.0, move.d - c.here);
        bool may_rise =
            (last_rise == SIZE_MAX || steps >= last_rise + TRACE_RISE_GAP) && risen + up <= budget;
        geob_id end;
        if (move.cost < INFINITY && move.d < c.here - c.tiny) {
            /* the greedy move descends */
        } else if (move.cost < INFINITY && may_rise) {
            /* a rise: across a face folded over its neighbour, or a degenerate face */
            risen += up;
            last_rise = steps;
        } else if (pt.v == GEOB_NONE && (end = near_end(mesh, pt)) != GEOB_NONE &&
                   dist[end] < c.floor && risen + fmax(0.0, dist[end] - c.here) <= budget) {
            /* rising again so soon: circling a vertex (a saddle, where the models of
             * its edges disagree); on through the vertex */
            risen += fmax(0.0, dist[end] - c.here);
            last_rise = steps;
            move = (trace_move){.step = vec3_dist(x, mesh->xyz + 3 * (size_t)end),
                                .to = {end, GEOB_NONE, 0},
                                .face = GEOB_NONE};
        } else if (c.down.cost < INFINITY) {
            move = c.down;
        } else {
            /* no face move descends: along an edge to a lower vertex, or the edge walk */
            geob_id w = pt.v != GEOB_NONE ? lowest_neighbour(mesh, dist, pt.v, source)
                                          : lower_end(mesh, dist, pt.e);
            if (w == GEOB_NONE || (w != source && !(dist[w] < c.floor)))
                break;
            move = (trace_move){.step = vec3_dist(x, mesh->xyz + 3 * (size_t)w),
                                .to = {w, GEOB_NONE, 0},
                                .face = GEOB_NONE};
        }
        if (steps == 0) {
            start.face = move.face;
            locate_point(mesh, move.to, start.x);
            start.rest = -move.step; /* the length is added at the end */
        }
        len += move.step;
        steps++;
        pt = move.to;
        c.skip = move.face;
    }
    edge_walk(mesh, dist, source, pt, ws, shared, &len, &steps);
done:
    len = fmin(len, via);
    *length = len;
    if (n_steps)
        *n_steps = len < INFINITY ? steps : 0;
    if (first) {
        if (start.face == GEOB_NONE || !(len < INFINITY))
            start = (trace_first){.face = GEOB_NONE};
        else
            start.rest += len; /* the first segment's length was subtracted */
        *first = start;
    }
}

void trace_path_length(const geob_mesh *mesh, const double *dist, geob_id source, geob_id from,
                       trace_workspace *ws, double *length, size_t *n_steps)
{
    assert(source < mesh->n_verts && from < mesh->n_verts && ws->n_verts == mesh->n_verts);
    trace_run(mesh, dist, source, from, ws, false, NULL, length, n_steps, NULL);
}

/* ---- the whole field -------------------------------------------------------------------- */

/* The vertices of finite dist in order of dist (then id) into order; their count. */
static size_t order_vertices(const geob_mesh *mesh, const double *dist, geob_ranked *order)
{
    size_t m = 0;
    for (size_t v = 0; v < mesh->n_verts; v++)
        if (dist[v] < INFINITY)
            order[m++] = (geob_ranked){dist[v], (geob_id)v};
    geob_sort_ranked(order, m, false);
    return m;
}

geob_status trace_field(const geob_mesh *mesh, const double *dist, geob_id source,
                        size_t reuse_after, int n_threads, double *upper)
{
    geob_status st = GEOB_OK;
    geob_ranked *order = NULL;
    uint8_t *finished = NULL;
    trace_first *first = NULL;
    trace_workspace *ws = NULL;

    if (!mesh || !dist || !upper)
        return geob_fail(GEOB_EINVAL, "trace_field: %s is NULL",
                         !mesh   ? "mesh"
                         : !dist ? "dist"
                                 : "upper");
    if ((st = mesh_require_valid(mesh, "trace")))
        return st;
    size_t n = mesh->n_verts;
    if (source >= n)
        return geob_fail(GEOB_EINVAL, "trace: source vertex %u of %zu", source, n);

    order = geob_alloc_array(n + 1, sizeof *order);
    finished = geob_calloc(n + 1, sizeof *finished);
    first = geob_alloc_array(n + 1, sizeof *first);
    if (!order || !finished || !first) {
        st = geob_fail(GEOB_ENOMEM, "trace: no memory to order %zu vertices", n);
        goto done;
    }
    if ((st = trace_workspace_create(mesh, &ws)))
        goto done;
    size_t n_order = order_vertices(mesh, dist, order);
    n_threads = geob_threads_resolve(n_threads);
    if ((size_t)n_threads * TRACE_VERTS_PER_THREAD > n_order)
        n_threads = (int)(n_order / TRACE_VERTS_PER_THREAD) + 1;
    const double near = TRACE_REUSE_NEAR * (double)reuse_after * mesh->mean_edge_length;
    const double band = TRACE_REUSE_BAND * (double)reuse_after * mesh->mean_edge_length;

    for (size_t v = 0; v < n; v++)
        upper[v] = INFINITY;
    upper[source] = 0;
    size_t next = 0;
    /* vertices are handed out one by one in order, so a trace waits only for earlier ones */
#pragma omp parallel num_threads(n_threads)
    for (;;) {
        size_t i;
#pragma omp atomic capture
        i = next++;
        if (i >= n_order)
            break;
        geob_id v = order[i].id;
        trace_reuse reuse = {.after = reuse_after,
                             .near = near,
                             .limit = dist[v] - band,
                             .dist = dist,
                             .upper = upper,
                             .first = first,
                             .done = finished};
        double len;
        trace_run(mesh, dist, source, v, ws, true, reuse_after ? &reuse : NULL, &len, NULL,
                  &first[v]);
        upper[v] = len;
#pragma omp atomic write seq_cst
        finished[v] = 1;
    }
done:
    trace_workspace_free(ws);
    GEOB_FREE_ALL(first, finished, order);
    return st;
}
