/*
 * The shortest path of the last exact run to a vertex, traced back through the windows
 * left on the edges (Surazhsky et al. 2005, section 3.5): from a point p of an edge,
 * the window that gives p its distance says the path arrives straight from its image,
 * through the face behind it; the segment towards the image leaves that face through
 * another edge (or a vertex), where the window of that point is looked up in turn,
 * until the source. Each step takes the window with the least distance at the point,
 * so the distance left plus the length traced stays the target's distance (within
 * rounding) whatever ties are broken; the polyline lies on the surface (its points are
 * vertices or points of edges), so its length is a certified upper bound.
 *
 * Counts (defined in geobound.h): m = the polyline's segments; m_h = the segments that
 * run along a rim edge. A shortest path meets each face in one segment at most (a
 * second visit could be cut short inside the convex face), which bounds the steps.
 */
#include "exact/exact.h"
#include "core/vec3.h"

#include <math.h>
#include <string.h>

/* The trace's tolerance, a share of the length it is compared with (an edge, a
 * distance): points this close to a vertex are at it, distances this close agree.
 * Windows end on their vertices to rounding (EXACT_REACH in exact.c), far inside it. */
#define TRACE_TOL 1e-9
/* Orientations this small against their scale are collinear; windows through the face
 * to avoid lose ties by this share. */
#define TRACE_TIE 1e-12
/* Steps this many times as short as TRACE_TOL of their edge in a row are no progress. */
#define TRACE_STALLED 4

/* The edge of two vertices of one face, or GEOB_NONE. */
static geob_id edge_between(const geob_mesh *mesh, geob_id a, geob_id b)
{
    for (size_t i = mesh->vert_face_start[a]; i < mesh->vert_face_start[a + 1]; i++) {
        geob_id f = mesh->vert_face[i];
        for (int k = 0; k < 3; k++) {
            geob_id e = mesh->face_edges[3 * (size_t)f + (size_t)k];
            geob_id p = mesh->edge_verts[2 * e], q = mesh->edge_verts[2 * e + 1];
            if ((p == a && q == b) || (p == b && q == a))
                return e;
        }
    }
    return GEOB_NONE;
}

static void spot_xyz(const geob_mesh *mesh, const geob_exact_workspace *ws, exact_spot s,
                     double *out)
{
    if (s.v != GEOB_NONE) {
        for (int k = 0; k < 3; k++)
            out[k] = mesh->xyz[3 * (size_t)s.v + (size_t)k];
        return;
    }
    const double *p = mesh->xyz + 3 * mesh->edge_verts[2 * s.e];
    const double *q = mesh->xyz + 3 * mesh->edge_verts[2 * s.e + 1];
    double len = ws->edge_len[s.e];
    double t = len > 0 ? s.x / len : 0;
    for (int k = 0; k < 3; k++)
        out[k] = p[k] + t * (q[k] - p[k]);
}

/* The edge a segment between two consecutive points runs along, or GEOB_NONE when it
 * crosses a face's interior. Consecutive points share a face, so two vertices are the
 * ends of one of its edges. */
static geob_id segment_edge(const geob_mesh *mesh, exact_spot a, exact_spot b)
{
    if (a.v != GEOB_NONE && b.v != GEOB_NONE)
        return edge_between(mesh, a.v, b.v);
    if (a.v == GEOB_NONE && b.v == GEOB_NONE)
        return a.e == b.e ? a.e : GEOB_NONE;
    exact_spot on_edge = a.v == GEOB_NONE ? a : b;
    geob_id v = a.v == GEOB_NONE ? b.v : a.v;
    const geob_id *ends = mesh->edge_verts + 2 * (size_t)on_edge.e;
    return ends[0] == v || ends[1] == v ? on_edge.e : GEOB_NONE;
}

static void emit(const geob_mesh *mesh, const geob_exact_workspace *ws, exact_sink *sink,
                 exact_spot s)
{
    double xyz[3];
    spot_xyz(mesh, ws, s, xyz);
    if (sink->n_points > 0) {
        double d[3] = {xyz[0] - sink->last_xyz[0], xyz[1] - sink->last_xyz[1],
                       xyz[2] - sink->last_xyz[2]};
        sink->length += sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        sink->n_edges++;
        geob_id e = segment_edge(mesh, sink->last, s);
        if (e != GEOB_NONE && mesh->edge_n_faces[e] == 1)
            sink->n_rim++;
    }
    if ((sink->xyz || sink->ends) && sink->n_points < sink->n_total) {
        size_t at = sink->n_total - 1 - sink->n_points;
        for (int k = 0; sink->xyz && at < sink->cap && k < 3; k++)
            sink->xyz[3 * at + (size_t)k] = xyz[k];
        if (sink->ends && at < sink->cap) {
            sink->ends[2 * at] = s.v != GEOB_NONE ? s.v : mesh->edge_verts[2 * (size_t)s.e];
            sink->ends[2 * at + 1] = s.v != GEOB_NONE ? s.v : mesh->edge_verts[2 * (size_t)s.e + 1];
        }
    }
    sink->n_points++;
    sink->last = s;
    for (int k = 0; k < 3; k++)
        sink->last_xyz[k] = xyz[k];
}

/* The window with the least distance at the point x of edge e (its ends within the
 * reach tolerance); windows through `avoid` lose ties. EXACT_NIL if none covers x. */
static uint32_t window_at(const geob_exact_workspace *ws, geob_id e, double x, geob_id avoid,
                          double *best_dist)
{
    double len = ws->edge_len[e], tol = TRACE_TOL * len;
    uint32_t best = EXACT_NIL;
    double best_key = INFINITY;
    for (uint32_t i = ws->head[e]; i != EXACT_NIL; i = ws->win[i].next) {
        const exact_window *w = &ws->win[i];
        if (w->b0 - tol > x)
            break;
        if (w->b1 + tol < x)
            continue;
        double d = exact_window_dist(w, x);
        double key = w->face == avoid ? d * (1 + TRACE_TIE) : d;
        if (key < best_key) {
            best_key = key;
            best = i;
            *best_dist = d;
        }
    }
    return best;
}

/* Whether the segment from vertex x of w's edge (an end) towards w's image starts
 * into w's face. A window's end may meet the vertex with a ray that arrived there
 * through another face (a child ends where its parent's ray passed a vertex); tracing
 * back from the vertex then takes a window whose ray comes through its own face, as
 * the children of the window that split at the vertex do. */
static bool ray_in_face(const geob_mesh *mesh, const geob_exact_workspace *ws,
                        const exact_window *w, double x)
{
    const geob_id *fe = mesh->face_edges + 3 * (size_t)w->face;
    int k = mesh_slot_of(fe, w->edge);
    exact_chart ch = ws->chart[3 * (size_t)w->face + (size_t)k];
    double dx = w->sx - x, dy = w->sy, px = ch.cx - x, py = ch.h;
    double tol_len = TRACE_TOL * ws->edge_len[w->edge];
    if (!(hypot(px, py) > tol_len) || !(hypot(dx, dy) > tol_len))
        return false; /* the apex or the image is the vertex's twin: no step back */
    double orient = px * dy - py * dx;
    double tol = TRACE_TOL * hypot(px, py) * hypot(dx, dy);
    return x == 0 ? orient <= tol : orient >= -tol;
}

/* The window with the least distance at vertex v among those ending on it (over v's
 * edges); *x is v's place on that window's edge. Windows whose ray reaches v through
 * their own face win over those whose ray arrived through another. EXACT_NIL if none
 * ends on v. */
static uint32_t window_at_vertex(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id v,
                                 double *x, double *best_dist, bool *in_face)
{
    *in_face = false;
    uint32_t best = EXACT_NIL;
    double best_key = INFINITY;
    *best_dist = INFINITY;
    for (size_t i = mesh->vert_face_start[v]; i < mesh->vert_face_start[v + 1]; i++) {
        geob_id f = mesh->vert_face[i];
        const geob_id *fv = mesh->faces + 3 * (size_t)f;
        int c = mesh_slot_of(fv, v);
        geob_id both[2] = {mesh->face_edges[3 * (size_t)f + (size_t)c],
                           mesh->face_edges[3 * (size_t)f + (size_t)(c + 2) % 3]};
        for (int k = 0; k < 2; k++) {
            geob_id e = both[k];
            double len = ws->edge_len[e];
            double at = mesh->edge_verts[2 * e] == v ? 0.0 : len;
            double tol = TRACE_TOL * len;
            for (uint32_t j = ws->head[e]; j != EXACT_NIL; j = ws->win[j].next) {
                const exact_window *w = &ws->win[j];
                if (at == 0 ? w->b0 > tol : w->b1 < len - tol)
                    continue;
                double d = exact_window_dist(w, at);
                /* a ray from outside the face counts only when nothing else reaches v */
                bool inside = ray_in_face(mesh, ws, w, at);
                double key = inside ? d : d * 2 + 1;
                if (key < best_key) {
                    best_key = key;
                    best = j;
                    *best_dist = d;
                    *x = at;
                    *in_face = inside;
                }
            }
        }
    }
    return best;
}

/* The point at share u (< 1) of edge `side` from its vertex `base`: base itself when u
 * rounds to 0. */
static exact_spot spot_on_side(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id base,
                               geob_id side, double u)
{
    if (u <= TRACE_TOL)
        return (exact_spot){base, GEOB_NONE, 0};
    double slen = ws->edge_len[side];
    double xs = mesh->edge_verts[2 * side] == base ? u * slen : (1 - u) * slen;
    return (exact_spot){GEOB_NONE, side, xs};
}

typedef struct point2 {
    double x, y;
} point2;

/* The spot of edge e at x: its end vertex when x rounds to one. */
static exact_spot spot_on_edge(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id e,
                               double x)
{
    double len = ws->edge_len[e];
    if (x <= TRACE_TOL * len)
        return (exact_spot){mesh->edge_verts[2 * e], GEOB_NONE, 0};
    if (x >= (1 - TRACE_TOL) * len)
        return (exact_spot){mesh->edge_verts[2 * e + 1], GEOB_NONE, 0};
    return (exact_spot){GEOB_NONE, e, x};
}

/* The vertex at the point x of edge e where a pseudo-source at distance sigma lies
 * within `off` of the edge (a vertex that flat faces put on e's line, maybe beyond e's
 * faces): the nearest vertex of the two rings round e's ends that is that close and
 * carries that distance. GEOB_NONE if none does. */
static geob_id vertex_at_point(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id e,
                               double x, double off, double sigma)
{
    geob_id p = mesh->edge_verts[2 * e], q = mesh->edge_verts[2 * e + 1];
    double len = ws->edge_len[e], at[3];
    spot_xyz(mesh, ws, (exact_spot){GEOB_NONE, e, x}, at);
    double reach = off + TRACE_TOL * len, slack = TRACE_TOL * fmax(sigma, len);
    geob_id best = GEOB_NONE;
    double best_gap = INFINITY;
    geob_id ends[2] = {p, q};
    for (int end = 0; end < 2; end++)
        for (size_t i = mesh->nbr_start[ends[end]]; i < mesh->nbr_start[ends[end] + 1]; i++) {
            geob_id u = mesh->nbr[i];
            for (size_t j = mesh->nbr_start[u]; j <= mesh->nbr_start[u + 1]; j++) {
                /* u's neighbours, then u itself */
                geob_id c = j < mesh->nbr_start[u + 1] ? mesh->nbr[j] : u;
                double gap = vec3_dist(mesh->xyz + 3 * (size_t)c, at);
                if (gap <= reach && fabs(ws->dist[c] - sigma) <= slack && gap < best_gap) {
                    best_gap = gap;
                    best = c;
                }
            }
        }
    return best;
}

/* Whether v is a corner of a face of edge e. */
static bool corner_of_edge(const geob_mesh *mesh, geob_id e, geob_id v)
{
    size_t n_faces;
    const geob_id *faces = mesh_edge_all_faces(mesh, e, &n_faces);
    return mesh_first_face_with_corner(mesh, faces, n_faces, v) != GEOB_NONE;
}

/* The way back to w's image from the spot of an edge where that image lies, `off` from
 * the edge's line: the pseudo-source vertex there, when flat faces put one there (past
 * that point no window of the edge shows the way on), reached through the spot, which
 * goes in *via; else the spot itself. A vertex in none of the edge's faces but joined to
 * one of its ends (a needle's far end, a hair beyond them) is reached through that end
 * too, which goes in via->v: a straight step from the spot would leave the faces and be
 * shorter than any path on the surface. */
static exact_spot vertex_at_image(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                  const exact_window *w, exact_spot spot, double off,
                                  exact_spot *via)
{
    if (spot.v != GEOB_NONE)
        return spot;
    geob_id there = vertex_at_point(mesh, ws, spot.e, spot.x, off, w->sigma);
    if (there == GEOB_NONE)
        return spot;
    *via = spot;
    if (!corner_of_edge(mesh, spot.e, there)) {
        const double *at = mesh->xyz + 3 * (size_t)there;
        double best = INFINITY;
        for (int k = 0; k < 2; k++) {
            geob_id end = mesh->edge_verts[2 * spot.e + (size_t)k];
            double gap = vec3_dist(mesh->xyz + 3 * (size_t)end, at);
            if (edge_between(mesh, end, there) != GEOB_NONE && gap < best) {
                best = gap;
                via->v = end;
            }
        }
    }
    return (exact_spot){there, GEOB_NONE, 0};
}

/* The way back along a window whose image lies on its own edge: a point source there
 * (exact.c, spread_from_point). From x the path runs along the edge to the point; at
 * the point, it arrived across w's face from another of its edges that holds the point
 * (a flat face, or a sliver behind a cap): the same place on that edge. `apex` is the
 * face's third corner, at apex_at in the edge's chart; the way back goes there when no
 * other edge holds the point. */
static exact_spot to_point_source(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                  const exact_window *w, double x, point2 apex_at, geob_id apex,
                                  exact_spot *via)
{
    geob_id e = w->edge;
    double len = ws->edge_len[e];
    if (fabs(x - w->sx) > TRACE_TOL * len)
        return vertex_at_image(mesh, ws, w, spot_on_edge(mesh, ws, e, fmin(fmax(w->sx, 0.0), len)),
                               w->sy, via);
    geob_id there = vertex_at_point(mesh, ws, e, w->sx, w->sy, w->sigma);
    if (there != GEOB_NONE)
        return (exact_spot){there, GEOB_NONE, 0}; /* at the point: the vertex there */
    const geob_id *fe = mesh->face_edges + 3 * (size_t)w->face;
    for (int k = 0; k < 3; k++) {
        geob_id ec = fe[k];
        if (ec == e)
            continue;
        /* ec runs from one end of e (at 0 or len) to the apex */
        bool from_v0 = mesh->edge_verts[2 * ec] == mesh->edge_verts[2 * e] ||
                       mesh->edge_verts[2 * ec + 1] == mesh->edge_verts[2 * e];
        double ox = from_v0 ? 0.0 : len;
        double lx = apex_at.x - ox, ly = apex_at.y, l = hypot(lx, ly);
        if (!(l > 0))
            continue;
        double rx = w->sx - ox, ry = w->sy;
        double along = (lx * rx + ly * ry) / l, off = fabs(lx * ry - ly * rx) / l;
        if (!(off <= EXACT_NEAR_EDGE * l) || along < -TRACE_TOL * l || along > (1 + TRACE_TOL) * l)
            continue;
        geob_id base = from_v0 ? mesh->edge_verts[2 * e] : mesh->edge_verts[2 * e + 1];
        double xs = mesh->edge_verts[2 * ec] == base ? along : l - along;
        return spot_on_edge(mesh, ws, ec, fmin(fmax(xs, 0.0), ws->edge_len[ec]));
    }
    return (exact_spot){apex, GEOB_NONE, 0};
}

/* Where the segment from the point x of w's edge towards w's image leaves w's face; no
 * spot (both GEOB_NONE) where the image lies straight behind the vertex x. A spot the
 * path passes on its way to a vertex there goes in *via (see vertex_at_image). */
static exact_spot step_back(const geob_mesh *mesh, const geob_exact_workspace *ws,
                            const exact_window *w, double x, exact_spot *via)
{
    geob_id e = w->edge, f = w->face;
    double len = ws->edge_len[e];
    const geob_id *fe = mesh->face_edges + 3 * (size_t)f;
    const geob_id *fv = mesh->faces + 3 * (size_t)f;
    int k = mesh_slot_of(fe, e);
    exact_chart ch = ws->chart[3 * (size_t)f + (size_t)k];
    geob_id v0 = mesh->edge_verts[2 * e], v1 = mesh->edge_verts[2 * e + 1];
    geob_id apex = fv[(k + 2) % 3];
    bool v0_first = fv[k] == v0;
    geob_id side0 = fe[v0_first ? (k + 2) % 3 : (k + 1) % 3]; /* v0 to the apex */
    geob_id side1 = fe[v0_first ? (k + 1) % 3 : (k + 2) % 3]; /* v1 to the apex */
    exact_spot at_apex = {apex, GEOB_NONE, 0};

    double ax = ch.cx, ay = ch.h;
    if (!(w->sy > EXACT_FLAT * len))
        return to_point_source(mesh, ws, w, x, (point2){ax, ay}, apex, via);
    double dx = w->sx - x, dy = w->sy; /* towards the image */
    double px = ax - x, py = ay;       /* towards the apex */
    double gap = hypot(w->sx - ax, w->sy - ay);
    if (gap <= TRACE_TOL * len)
        return at_apex; /* the image is the apex: the window came from there */
    double orient = px * dy - py * dx;
    double scale = hypot(px, py) * hypot(dx, dy);
    bool to_v0 = orient > 0;
    bool at_v0 = x <= TRACE_TOL * len, at_v1 = x >= (1 - TRACE_TOL) * len;
    if (!(fabs(orient) > TRACE_TIE * scale) || (to_v0 && at_v0) || (!to_v0 && at_v1)) {
        /* towards the apex, or from an end of e along the face's side there (rounded
         * off it): an image on that side itself (a point source on an edge, exact.c
         * propagate) is reached before the apex */
        double reach = hypot(dx, dy) / hypot(px, py);
        if ((at_v0 || at_v1) && dx * px + dy * py < 0)
            return (exact_spot){GEOB_NONE, GEOB_NONE, 0}; /* behind the vertex: the way
                                         back leaves through the vertex, not the face */
        if (!(at_v0 || at_v1) || !(reach < 1 - TRACE_TOL))
            return at_apex;
        return vertex_at_image(mesh, ws, w,
                               spot_on_side(mesh, ws, at_v0 ? v0 : v1, at_v0 ? side0 : side1,
                                            reach),
                               fabs(orient) / hypot(px, py), via);
    }
    /* origin at the side's vertex: P = (x - ox, 0), A = (ax - ox, ay), solve P + sD = uA */
    double ox = to_v0 ? 0.0 : len;
    double qx = x - ox, bx = ax - ox;
    double den = bx * dy - ay * dx; /* cross(A, D) */
    double u = (qx * dy) / den;     /* cross(P, D) / cross(A, D) */
    double s = (qx * ay) / den;     /* cross(P, A) / cross(A, D) */
    if (!isfinite(u) || u >= 1 - TRACE_TOL || s > 1 + TRACE_TOL)
        return at_apex;
    if (s >= 1 - TRACE_TOL) /* the image itself lies on that side */
        return vertex_at_image(mesh, ws, w,
                               spot_on_side(mesh, ws, to_v0 ? v0 : v1, to_v0 ? side0 : side1, u),
                               (1 - s) * hypot(dx, dy), via);
    return spot_on_side(mesh, ws, to_v0 ? v0 : v1, to_v0 ? side0 : side1, u);
}

/* Whether a window's distance d at vertex v is v's own distance (within the reach
 * tolerance, relative to the distance and to v's shortest edge): the window shows
 * the way the path arrives. */
static bool shows_distance(const geob_mesh *mesh, double d, double dist, geob_id v)
{
    double shortest = INFINITY;
    for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
        double len = mesh_nbr_length(mesh, v, i);
        if (len > 0)
            shortest = fmin(shortest, len);
    }
    return d <= dist * (1 + TRACE_TOL) + TRACE_TOL * (isfinite(shortest) ? shortest : 0);
}

/* The longest edge of face f. */
static double longest_side(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id f)
{
    const geob_id *fe = mesh->face_edges + 3 * (size_t)f;
    return fmax(ws->edge_len[fe[0]], fmax(ws->edge_len[fe[1]], ws->edge_len[fe[2]]));
}

/* The vertices a trace passed last: a step back to one of them would go round in a
 * circle (twins, duplicate vertices joined by zero-length edges, each show the other as
 * the way back). */
enum { TRACE_RECENT = 8 };
typedef struct trace_recent {
    geob_id v[TRACE_RECENT];
    size_t n;
} trace_recent;

static bool was_recent(const trace_recent *r, geob_id v)
{
    size_t n = r->n < TRACE_RECENT ? r->n : TRACE_RECENT;
    for (size_t i = 0; i < n; i++)
        if (r->v[i] == v)
            return true;
    return false;
}

static void remember(trace_recent *r, geob_id v)
{
    if (v != GEOB_NONE)
        r->v[r->n++ % TRACE_RECENT] = v;
}

/* When no window covers a point (rounding at a window's end), or a vertex's window
 * shows no way back (its image is the vertex's twin, or a vertex just passed), step to
 * the end vertex, or to the neighbour, through which the source is nearest: still a
 * path on the surface. A twin (a neighbour at the same place) qualifies at an equal
 * distance; the vertices just passed do not. Where no neighbour is nearer, in a cluster
 * of vertices a hair apart (needles beside twins) whose distances tie to rounding, a
 * neighbour within TRACE_TOL of v's longest edge whose edge explains v's distance to
 * that tolerance does. */
static exact_spot fall_back(const geob_mesh *mesh, const geob_exact_workspace *ws, exact_spot s,
                            const trace_recent *recent)
{
    if (s.v == GEOB_NONE) {
        geob_id p = mesh->edge_verts[2 * s.e], q = mesh->edge_verts[2 * s.e + 1];
        double len = ws->edge_len[s.e];
        geob_id v = ws->dist[p] + s.x <= ws->dist[q] + (len - s.x) ? p : q;
        return (exact_spot){v, GEOB_NONE, 0};
    }
    double here = ws->dist[s.v], longest = 0;
    for (size_t i = mesh->nbr_start[s.v]; i < mesh->nbr_start[s.v + 1]; i++)
        longest = fmax(longest, mesh_nbr_length(mesh, s.v, i));
    double hair = TRACE_TOL * longest, limit = here * (1 + TRACE_TOL) + hair;
    geob_id best = GEOB_NONE;
    for (int in_cluster = 0; in_cluster < 2 && best == GEOB_NONE; in_cluster++) {
        double best_d = INFINITY;
        for (size_t i = mesh->nbr_start[s.v]; i < mesh->nbr_start[s.v + 1]; i++) {
            geob_id u = mesh->nbr[i];
            double step = mesh_nbr_length(mesh, s.v, i);
            bool nearer = in_cluster ? step <= hair && ws->dist[u] + step <= limit
                                     : ws->dist[u] < here || (step == 0 && ws->dist[u] <= here);
            /* a twin ties with the source beside it: the nearer one goes first */
            bool better =
                ws->dist[u] + step < best_d ||
                (best != GEOB_NONE && ws->dist[u] + step == best_d && ws->dist[u] < ws->dist[best]);
            if (nearer && !was_recent(recent, u) && better) {
                best_d = ws->dist[u] + step;
                best = u;
            }
        }
    }
    return (exact_spot){best, GEOB_NONE, 0};
}

/* The neighbour u of v, not one just passed, nearer the source, from which the edge to v
 * gives v its distance, to TRACE_TOL of v's longest edge (not of its shortest, as for
 * windows: that may be the needle itself); the least such sum, GEOB_NONE if none.
 * Twins, a zero-length edge away, are twin_to_follow's: their distances tie with v's
 * to rounding, either way. */
static geob_id edge_to_follow(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id v,
                              const trace_recent *recent)
{
    double longest = 0;
    for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++)
        longest = fmax(longest, mesh_nbr_length(mesh, v, i));
    geob_id best = GEOB_NONE;
    double best_d = INFINITY, limit = ws->dist[v] * (1 + TRACE_TOL) + TRACE_TOL * longest;
    for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++) {
        geob_id u = mesh->nbr[i];
        double len = mesh_nbr_length(mesh, v, i), d = ws->dist[u] + len;
        if (len > 0 && ws->dist[u] < ws->dist[v] && !was_recent(recent, u) && d <= limit &&
            d < best_d) {
            best_d = d;
            best = u;
        }
    }
    return best;
}

/* Where a path that reaches vertex v through a twin goes on: among the vertices at v's
 * place joined to it by zero-length edges (duplicate vertices), the source if it is one
 * of them, else the first whose own window shows the way back through its own face at
 * its distance; GEOB_NONE if none does. */
enum { TWINS_MAX = 32 };
static geob_id twin_to_follow(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id v)
{
    geob_id twins[TWINS_MAX] = {v};
    size_t n = 1;
    for (size_t k = 0; k < n; k++)
        for (size_t i = mesh->nbr_start[twins[k]]; i < mesh->nbr_start[twins[k] + 1]; i++) {
            geob_id u = mesh->nbr[i];
            bool seen = false;
            for (size_t j = 0; j < n && !seen; j++)
                seen = twins[j] == u;
            if (mesh_nbr_length(mesh, twins[k], i) == 0 && !seen && n < TWINS_MAX)
                twins[n++] = u;
        }
    for (size_t k = 1; k < n; k++)
        if (twins[k] == ws->source)
            return twins[k];
    for (size_t k = 1; k < n; k++) {
        double x, d;
        bool in_face;
        if (window_at_vertex(mesh, ws, twins[k], &x, &d, &in_face) != EXACT_NIL && in_face &&
            shows_distance(mesh, d, ws->dist[v], twins[k]))
            return twins[k];
    }
    return GEOB_NONE;
}

/* Where vertex v lies on the far edge of one of its faces (a zero-area cap): that spot
 * of the edge, the same place as v, from which windows across the edge go on. The
 * face in *cap. A spot with GEOB_NONE for its edge if v is no cap's vertex. */
static exact_spot cap_spot(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id v,
                           geob_id *cap)
{
    for (size_t i = mesh->vert_face_start[v]; i < mesh->vert_face_start[v + 1]; i++) {
        geob_id f = mesh->vert_face[i];
        const geob_id *fv = mesh->faces + 3 * (size_t)f;
        int c = mesh_slot_of(fv, v);
        int k = (c + 1) % 3; /* the far edge: corners c + 1, c + 2 */
        geob_id e = mesh->face_edges[3 * (size_t)f + (size_t)k];
        double len = ws->edge_len[e];
        exact_chart ch = ws->chart[3 * (size_t)f + (size_t)k];
        if (len > 0 && !(ch.h > EXACT_FLAT * len) && ch.cx > 0 && ch.cx < len) {
            *cap = f;
            return (exact_spot){GEOB_NONE, e, ch.cx};
        }
    }
    return (exact_spot){GEOB_NONE, GEOB_NONE, 0};
}

geob_status exact_trace(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id target,
                        exact_sink *sink)
{
    if (ws->source == GEOB_NONE || !(ws->dist[target] < INFINITY))
        return GEOB_EINVAL;
    exact_spot cur = {target, GEOB_NONE, 0};
    geob_id came = GEOB_NONE;
    trace_recent recent = {.n = 0};
    emit(mesh, ws, sink, cur);
    size_t max_steps = 2 * mesh->n_faces + mesh->n_verts + 16;
    double at[3];
    spot_xyz(mesh, ws, cur, at);
    size_t stalled = 0;
    for (size_t step = 0; !(cur.v != GEOB_NONE && cur.v == ws->source); step++) {
        if (step > max_steps)
            return GEOB_EMESH;
        /* steps of a hair's breadth between the edges of a needle, each the other's way
         * back to rounding: after TRACE_STALLED of them in a row, go to the edge's nearer
         * end along the edge (a path still) and on from that vertex */
        double here[3];
        spot_xyz(mesh, ws, cur, here);
        bool tiny = cur.v == GEOB_NONE && vec3_dist(here, at) <= TRACE_TOL * ws->edge_len[cur.e];
        stalled = tiny ? stalled + 1 : 0;
        memcpy(at, here, sizeof at);
        if (stalled == TRACE_STALLED) {
            double len = ws->edge_len[cur.e];
            exact_spot end = {mesh->edge_verts[2 * cur.e + (cur.x > 0.5 * len)], GEOB_NONE, 0};
            emit(mesh, ws, sink, end);
            cur = end;
            came = GEOB_NONE;
            stalled = 0;
            spot_xyz(mesh, ws, cur, at);
        }
        if (sink->known && cur.v != GEOB_NONE && cur.v != target && sink->known[cur.v]) {
            /* from a vertex the trace goes on as that vertex's own did */
            sink->n_edges += sink->known_m[cur.v];
            sink->n_rim += sink->known_m_h[cur.v];
            return GEOB_OK;
        }
        double x, d;
        uint32_t wi;
        bool in_face = true;
        remember(&recent, cur.v);
        if (cur.v != GEOB_NONE) {
            wi = window_at_vertex(mesh, ws, cur.v, &x, &d, &in_face);
            geob_id onward = GEOB_NONE;
            if (!in_face || !shows_distance(mesh, d, ws->dist[cur.v], cur.v)) {
                /* no window of v's own shows the way: an edge whose other end explains
                 * v's distance does (the other end of a needle), or the path arrives
                 * through a twin */
                onward = edge_to_follow(mesh, ws, cur.v, &recent);
                if (onward == GEOB_NONE)
                    onward = twin_to_follow(mesh, ws, cur.v);
            }
            if (onward != GEOB_NONE) {
                exact_spot to = {onward, GEOB_NONE, 0};
                emit(mesh, ws, sink, to);
                cur = to;
                came = GEOB_NONE;
                continue;
            }
            geob_id cap;
            exact_spot on_edge =
                in_face ? (exact_spot){GEOB_NONE, GEOB_NONE, 0} : cap_spot(mesh, ws, cur.v, &cap);
            if (on_edge.e != GEOB_NONE) {
                /* or through the edge that a cap puts v on: go on from that spot */
                double dx;
                if (window_at(ws, on_edge.e, on_edge.x, cap, &dx) != EXACT_NIL &&
                    shows_distance(mesh, dx, ws->dist[cur.v], cur.v)) {
                    emit(mesh, ws, sink, on_edge);
                    cur = on_edge;
                    came = cap;
                    continue;
                }
            }
        } else {
            x = cur.x;
            wi = window_at(ws, cur.e, x, came, &d);
        }
        exact_spot next = {GEOB_NONE, GEOB_NONE, 0};
        if (wi != EXACT_NIL && cur.v != GEOB_NONE &&
            d - ws->win[wi].sigma <= TRACE_TOL * longest_side(mesh, ws, ws->win[wi].face)) {
            /* the image is, to rounding, the vertex itself: the pseudo-source is a
             * neighbour that close (the other end of a needle), whose direction the
             * window cannot resolve */
            next = fall_back(mesh, ws, cur, &recent);
            if (next.v != GEOB_NONE) {
                emit(mesh, ws, sink, next);
                cur = next;
                came = GEOB_NONE;
                continue;
            }
        }
        exact_spot via = {GEOB_NONE, GEOB_NONE, 0};
        if (wi != EXACT_NIL) {
            next = step_back(mesh, ws, &ws->win[wi], x, &via);
            came = ws->win[wi].face;
        }
        bool nowhere = next.v == GEOB_NONE && next.e == GEOB_NONE;
        if (wi == EXACT_NIL || nowhere || (next.v != GEOB_NONE && was_recent(&recent, next.v))) {
            next = fall_back(mesh, ws, cur, &recent);
            if (next.v == GEOB_NONE)
                return GEOB_EMESH;
            came = GEOB_NONE;
            via.e = GEOB_NONE;
        }
        if (via.e != GEOB_NONE) {
            emit(mesh, ws, sink, (exact_spot){GEOB_NONE, via.e, via.x});
            if (via.v != GEOB_NONE)
                emit(mesh, ws, sink, (exact_spot){via.v, GEOB_NONE, 0});
        }
        emit(mesh, ws, sink, next);
        cur = next;
    }
    return GEOB_OK;
}

geob_status geob_exact_path(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id target,
                            double *xyz, size_t cap, geob_exact_path_info *info)
{
    return geob_exact_path_places(mesh, ws, target, xyz, NULL, cap, info);
}

geob_status geob_exact_path_places(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                   geob_id target, double *xyz, geob_id *ends, size_t cap,
                                   geob_exact_path_info *info)
{
    if (!mesh || !info)
        return geob_fail(GEOB_EINVAL, "geob_exact_path: %s is NULL", mesh ? "info" : "mesh");
    geob_status st = exact_check_workspace(mesh, ws, "exact path",
                                           "pass the workspace of a geob_exact_distance() call");
    if (st)
        return st;
    if (ws->source == GEOB_NONE)
        return geob_fail(GEOB_EINVAL, "exact path: the workspace holds no distances; call "
                                      "geob_exact_distance() with it first");
    if (target >= mesh->n_verts)
        return geob_fail(GEOB_EINVAL, "exact path: target vertex %u of %zu", target, mesh->n_verts);
    double dist = ws->dist[target] <= ws->stop_radius ? ws->dist[target] : INFINITY;
    if (!(dist < INFINITY)) {
        *info = (geob_exact_path_info){.length = INFINITY, .distance = INFINITY};
        return GEOB_OK;
    }
    exact_sink count = {.xyz = NULL};
    st = exact_trace(mesh, ws, target, &count);
    if (st)
        return geob_fail(st,
                         "exact path: the trace from vertex %u back to source %u did not "
                         "arrive",
                         target, ws->source);
    if ((xyz || ends) && cap < count.n_points)
        return geob_fail(GEOB_ELIMIT,
                         "exact path: the path to vertex %u has %zu points, %s "
                         "has room for %zu",
                         target, count.n_points, xyz ? "xyz" : "ends", cap);
    if (xyz || ends) {
        exact_sink put = {.xyz = xyz, .ends = ends, .cap = cap, .n_total = count.n_points};
        exact_trace(mesh, ws, target, &put);
    }
    *info = (geob_exact_path_info){.length = count.length,
                                   .distance = dist,
                                   .n_points = count.n_points,
                                   .n_edges = count.n_edges,
                                   .n_rim = count.n_rim};
    return GEOB_OK;
}
