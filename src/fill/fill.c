/*
 * Filling the holes of a scan (Liepa 2003, "Filling holes in meshes"): each closed rim
 * loop gets a patch, made in three steps, each in its own file:
 *   1. fill_triangulate.c: a minimum-weight triangulation of the loop (largest
 *      dihedral angle, then area), long loops split first;
 *   2. fill_refine.c: refinement to the density of the scan around the loop, with
 *      edge relaxation;
 *   3. fill_fair.c: bi-Laplacian fairing of the new vertices (CHOLMOD).
 * fill_check.c then looks for a patch that crosses the scan or itself; such a patch is
 * tried again unfaired (the refined triangulation), and the loop is left open if that
 * crosses too.
 *
 * Open chains (a non-manifold edge cuts the rim, so the mesh module's rim walk cannot
 * close the loop) are closed across their non-manifold edges (trace_walks()): the
 * rim walk goes on along an edge of three or more faces, within the faces of the edge
 * it came on, until it returns to its first rim edge. Each such closed walk is
 * patched like a loop. Most of those of stanford_bunny_zipper_res3 (Stanford's
 * decimation) bound a fin, one face hanging on non-manifold edges, and their patch is
 * the fin's reversed twin.
 *
 * A loop is left open, with the reason, when
 *   - it is an open chain whose rim walk does not close (it meets a closed loop's rim,
 *     or a rim edge twice, or turns back with no rim edge left);
 *   - it has more than max_loop_edges edges;
 *   - every triangulation would reuse an edge of the scan;
 *   - its patch crosses the scan or itself, or is too uneven to check (fill_check.c);
 *   - its patch's refinement runs away or does not settle (fill_refine.c: past twice
 *     its density cap, or past its work budget), or the patch is too degenerate to
 *     fair (fill_fair.c: a system far denser than well-shaped triangles give, which
 *     would take minutes to factorise).
 * Nothing else needs refusing, bow-ties and non-manifold edges near a loop included
 * (a loop through a vertex twice is cut there into simple loops, make_loop_patches()):
 * a patch is a disk glued along distinct loop vertices; each rim edge gets one face (2
 * in all; no two walks share a rim edge), each non-manifold edge on a walk one more
 * (it stays as non-manifold as it was), every other patch edge is new (diagonals that
 * the scan or an earlier patch has are never used: fill_rim_pair_taken()), and at
 * each loop vertex the patch's faces form one fan joined to the scan's faces through
 * the two walk edges, so no vertex gets a new separate fan. A bow-tie whose two fans
 * lie on two loops stays as non-manifold as it was (each patch closes its own fan);
 * one that a loop passes twice becomes manifold (its two parts' patches join the
 * fans). The filled mesh therefore has no non-manifold edge or vertex that the scan
 * lacks (checked at the end).
 *
 * The filled mesh keeps the scan's vertices (ids, coordinates bit for bit) and faces
 * (order), then appends each filled loop's new vertices and faces, loop by loop, then
 * each closed walk's.
 * Cost: O(n^3) for a loop of n <= FILL_MAX_DP_VERTS edges, O(F) per refinement round
 * and one sparse factorisation per patch; docs/fill.md has the timings.
 */
#include "fill/fill.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Fairing solves, each with cotangent weights from the shape the previous one gave
 * (the first round's are those of the flat triangulation across the hole). Measured
 * on a sphere without a cap of 46 degrees (docs/fill.md): a geodesic across the patch
 * 2.16 % short after 1 round, 1.63 % after 2, 1.53 % after 3, 1.47 % after 5; on
 * stanford_bun000_rangescan rounds 1 -> 3 cost 0.75 -> 1.15 s. */
#define FILL_FAIR_ROUNDS 3
/* Patches of more new vertices than this are faired once: a round costs 0.2 s at
 * 10,000 vertices and about 1 s at 30,000, and the rounds change the evaluation cases'
 * detour medians by under 0.02 points (0.449 / 0.274 / 0.254 % with one round, 0.445 /
 * 0.257 / 0.276 % with three). */
#define FILL_REFAIR_MAX_VERTS 10000
#ifndef GEOB_FUZZ_LIMITS
#define FILL_DEFAULT_LIMITS                                                     \
    {                                                                           \
        .refined_verts = 60000, .refine_steps = 20000000, .fair_entries = 1000, \
        .fair_flops = 2000, .check_visits = 30000000, .join_cells = 50000000    \
    }
#else
/* The fuzz build (GEOB_FUZZ) bounds a fill's work tighter, so that a fuzzer runs its
 * inputs by the thousand: the same checks, with a fill past these limits left open as
 * any is past the defaults. Its crossing check took 50 s on one 3.4 KB form under the
 * sanitizers (tests/fuzz/corpus/form/fill_slow_crossing_check), 1 s in a release build. */
#define FILL_DEFAULT_LIMITS                                                                       \
    {                                                                                             \
        .refined_verts = 6000, .refine_steps = 2000000, .fair_entries = 1000, .fair_flops = 2000, \
        .check_visits = 1000000, .join_cells = 5000000                                            \
    }
#endif
const fill_limits fill_default_limits = FILL_DEFAULT_LIMITS;

struct geob_fill {
    geob_mesh *mesh;
    size_t n_scan_verts, n_scan_faces;
    size_t n_loops, n_filled, n_fins, n_crossing;
    geob_fill_loop *loops;
    char *reasons;     /* n_loops by FILL_REASON_SIZE */
    size_t *crossings; /* n_loops: face pairs where the loop's patches cross */
    size_t *partner;   /* n_loops: the loop joined to it by one patch, or GEOB_FILL_NO_LOOP */
    char *crossing;    /* n_loops by FILL_CROSSING_SIZE: the first of them, or "" */
};

static const geob_fill_options fill_defaults = {
    .struct_size = sizeof(geob_fill_options),
    .fair = 1,
    .cotangent = 1,
    .fixed_rings = 2,
    .density = 1.4142135623730951, /* sqrt(2), Liepa's choice */
    .max_loop_edges = GEOB_FILL_MAX_LOOP_EDGES,
    .progress = NULL,
    .progress_user = NULL,
    .keep_crossing = 1,
};

GEOB_DEFINE_OPTIONS_INIT(geob_fill_options_init_sized, geob_fill_options, fill_defaults)

static geob_status take_fill_options(const geob_fill_options *user, geob_fill_options *o)
{
    geob_status st;
    if ((st = geob_options_take(o, sizeof *o, &fill_defaults, user, "fill options")) ||
        (st = GEOB_CHECK_EITHER("fill options", o, fair, 0, 1)) ||
        (st = GEOB_CHECK_EITHER("fill options", o, cotangent, 0, 1)) ||
        (st = GEOB_CHECK_EITHER("fill options", o, fixed_rings, 1, 2)) ||
        (st = GEOB_CHECK_EITHER("fill options", o, keep_crossing, 0, 1)))
        return st;
    if (!(o->density > 0) || !isfinite(o->density))
        return geob_fail(GEOB_EINVAL, "fill options: density = %g, must be a positive number",
                         o->density);
    return GEOB_OK;
}

/* Why closed loop k cannot be filled as it is, into `reason`; "" if it can. */
static void check_loop(const geob_mesh *scan, size_t k, size_t max_edges, char *reason, size_t size)
{
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    reason[0] = '\0';
    if (max_edges && n > max_edges)
        snprintf(reason, size, "%zu rim edges, more than max_loop_edges = %zu", n, max_edges);
}

/* The vertices of rim loop k, *n of them, when it is an open chain (its rim edges join
 * each vertex to the next); none (*n = 0) for a closed loop, which no walk starts from. */
static const geob_id *open_chain_verts(const geob_mesh *scan, size_t k, size_t *n)
{
    *n = scan->loop_closed[k] ? 0 : scan->loop_start[k + 1] - scan->loop_start[k];
    return scan->loop_verts + scan->loop_start[k];
}

/* The closed rim walks through the open chains (trace_walks()): walk w has the
 * vertices verts[start[w] .. start[w + 1]) and, beside each of its edges
 * verts[q] - verts[q + 1], the scan face faces[q]; owner[w] is the chain whose rim
 * edge starts it. */
typedef struct rim_walks {
    size_t n;
    size_t *start; /* n + 1 */
    size_t *owner; /* n */
    geob_id *verts, *faces;
    geob_id *edge_chain; /* n_edges: the open chain of each rim edge, else GEOB_NONE */
} rim_walks;

static void rim_walks_release(rim_walks *w)
{
    GEOB_FREE_ALL(w->edge_chain, w->start, w->owner, w->verts, w->faces);
    memset(w, 0, sizeof *w);
}

static geob_id other_end(const geob_mesh *scan, geob_id e, geob_id v)
{
    return scan->edge_verts[2 * e] == v ? scan->edge_verts[2 * e + 1] : scan->edge_verts[2 * e];
}

/* Arrived at v along edge `in` of face *face: turn around v, from face to face across
 * edges with two faces, to the first edge with one face or with three or more: that
 * edge into *out, the face last turned through into *face. false where the turn does
 * not end within v's faces (it always does on a mesh mesh_finish() accepted). */
static bool turn_at(const geob_mesh *scan, geob_id v, geob_id in, geob_id *face, geob_id *out)
{
    geob_id f = *face, came = in;
    size_t deg = scan->vert_face_start[v + 1] - scan->vert_face_start[v];
    for (size_t step = 0; step <= deg; step++) {
        const geob_id *t = scan->faces + 3 * (size_t)f;
        int k = mesh_slot_of(t, v);
        geob_id e1 = scan->face_edges[3 * (size_t)f + k],
                e2 = scan->face_edges[3 * (size_t)f + (k + 2) % 3];
        geob_id e = e1 == came ? e2 : e1;
        if (scan->edge_n_faces[e] != 2) {
            *out = e;
            *face = f;
            return true;
        }
        f = scan->edge_faces[2 * e] == f ? scan->edge_faces[2 * e + 1] : scan->edge_faces[2 * e];
        came = e;
    }
    return false;
}

/* A rim edge of an open chain at v that no walk has taken: s if v is u (the walk's
 * start), else the first in v's one-ring; GEOB_NONE if none. */
static geob_id rim_edge_left(const geob_mesh *scan, geob_id v, const geob_id *edge_chain,
                             const uint8_t *walked, geob_id s, geob_id u)
{
    if (v == u)
        return s;
    for (size_t i = scan->nbr_start[v]; i < scan->nbr_start[v + 1]; i++) {
        if (!mesh_nbr_is_rim(scan, i))
            continue;
        geob_id e = fill_scan_edge(scan, v, scan->nbr[i]);
        if (e != GEOB_NONE && edge_chain[e] != GEOB_NONE && !walked[e])
            return e;
    }
    return GEOB_NONE;
}

/* The rim walk from rim edge s, run u -> v: at each vertex, turn within the faces of
 * the edge arrived on (turn_at()); an edge with three or more faces met so is walked
 * along, holding the face turned through, an edge with one face (a rim edge of an open
 * chain) is walked and marked in `walked`. The walk is closed when it turns into s at
 * u. The step (vertex, edge, face) -> next is invertible (turning back retraces it),
 * so a walk from s either returns to s or stops at a rim edge it may not take. Where
 * the faces of a non-manifold edge pair up differently at its two ends, the turn can
 * lead back onto the edge itself; the walk then takes a rim edge left at that vertex
 * (rim_edge_left(); on stanford_bunny_zipper_res3 this closes its one real hole cut
 * by a non-manifold edge, 24 rim edges in two chains). At most `room` steps (each
 * rim edge once, each non-manifold edge's face and direction about once). Into
 * verts, faces and *len; false and `reason` (its rim edges unmarked) where it stops.
 * walked: 0 free, 1 on a walk, 2 the first edge of a walk that did not close. */
static bool trace_walk(const geob_mesh *scan, geob_id s, geob_id u, geob_id v,
                       const geob_id *edge_chain, uint8_t *walked, size_t room, size_t max_edges,
                       geob_id *verts, geob_id *faces, size_t *len, char *reason, size_t size)
{
    geob_id f = scan->edge_faces[2 * s], e = s, cur = v, next = GEOB_NONE;
    size_t n = 0;
    if (room == 0) {
        snprintf(reason, size, "open chain: no room for its rim walk");
        return false;
    }
    verts[n] = u;
    faces[n++] = f;
    walked[s] = 1;
    for (;;) {
        if (!turn_at(scan, cur, e, &f, &next)) {
            snprintf(reason, size, "open chain: its rim walk finds no way on at vertex %u", cur);
            break;
        }
        if (next == e) {
            /* the faces of the edge arrived on close around cur (its faces pair up
             * differently at its two ends): go on along a rim edge left at cur */
            geob_id alt = rim_edge_left(scan, cur, edge_chain, walked, s, u);
            if (alt == GEOB_NONE) {
                snprintf(reason, size,
                         "open chain: its rim walk turns back along non-manifold "
                         "edge %u-%u",
                         scan->edge_verts[2 * e], scan->edge_verts[2 * e + 1]);
                break;
            }
            next = alt;
            f = scan->edge_faces[2 * alt];
        }
        if (next == s && cur == u) {
            *len = n;
            return true;
        }
        geob_id a = scan->edge_verts[2 * next], b = scan->edge_verts[2 * next + 1];
        if (n == room || (max_edges && n == max_edges)) {
            snprintf(reason, size,
                     "open chain: its rim walk across non-manifold edges has more "
                     "than %zu edges",
                     n);
            break;
        }
        if (scan->edge_n_faces[next] == 1 && edge_chain[next] == GEOB_NONE) {
            snprintf(reason, size,
                     "open chain: its rim walk across non-manifold edges meets "
                     "closed loop edge %u-%u",
                     a, b);
            break;
        }
        if (scan->edge_n_faces[next] == 1 && walked[next]) {
            snprintf(reason, size,
                     "open chain: its rim walk across non-manifold edges meets "
                     "rim edge %u-%u %s",
                     a, b,
                     walked[next] == 1 ? "twice" : "of a chain whose own walk does not close");
            break;
        }
        if (scan->edge_n_faces[next] == 1)
            walked[next] = 1;
        verts[n] = cur;
        faces[n++] = f;
        e = next;
        cur = other_end(scan, e, cur);
    }
    for (size_t q = 0; q < n; q++) {
        geob_id g = fill_scan_edge(scan, verts[q], q + 1 < n ? verts[q + 1] : cur);
        if (g != GEOB_NONE && scan->edge_n_faces[g] == 1 && g != s && walked[g] == 1)
            walked[g] = 0;
    }
    return false;
}

/* The closed walks that join the open chains' rim edges across non-manifold edges:
 * where an edge with three or more faces cuts a rim (Stanford's decimation leaves
 * fins, single faces hanging on such edges), the hole is bounded by rim edges and
 * non-manifold edges together. Each rim edge of an open chain is on one walk or none;
 * a non-manifold edge may be on several (each gives it one more face, and an edge of
 * three faces is already non-manifold). Walks start at the chains' rim edges in
 * order, each tried both ways round; one that closes neither way writes its reason
 * to the chain of its first edge (reasons: n_loops by size). O(walk length) each. */
static geob_status trace_walks(const geob_mesh *scan, size_t max_edges, rim_walks *w, char *reasons,
                               size_t size)
{
    geob_status st = GEOB_OK;
    size_t n_loops = scan->n_rim_loops, room = 0;
    memset(w, 0, sizeof *w);
    geob_id *edge_chain = w->edge_chain = geob_alloc_array(scan->n_edges + 1, sizeof *edge_chain);
    uint8_t *walked = geob_calloc(scan->n_edges + 1, 1);
    if (!edge_chain || !walked)
        goto nomem;
    for (size_t e = 0; e < scan->n_edges; e++) {
        edge_chain[e] = GEOB_NONE;
        size_t n_faces;
        if (scan->edge_n_faces[e] == MESH_FIN) {
            mesh_edge_all_faces(scan, (geob_id)e, &n_faces);
            room += 2 * n_faces;
        }
    }
    size_t n_chain_edges = 0;
    for (size_t k = 0; k < n_loops; k++) {
        size_t n;
        const geob_id *v = open_chain_verts(scan, k, &n);
        for (size_t q = 0; q + 1 < n; q++) {
            geob_id e = fill_scan_edge(scan, v[q], v[q + 1]);
            assert(e != GEOB_NONE && scan->edge_n_faces[e] == 1);
            edge_chain[e] = (geob_id)k;
            n_chain_edges++;
        }
    }
    if (n_chain_edges == 0)
        goto done;
    room += n_chain_edges;
    if (!(w->start = geob_alloc_array(n_chain_edges + 1, sizeof *w->start)) ||
        !(w->owner = geob_alloc_array(n_chain_edges, sizeof *w->owner)) ||
        !(w->verts = geob_alloc_array(room, sizeof *w->verts)) ||
        !(w->faces = geob_alloc_array(room, sizeof *w->faces)))
        goto nomem;
    w->start[0] = 0;
    for (size_t k = 0; k < n_loops; k++) {
        size_t n;
        const geob_id *v = open_chain_verts(scan, k, &n);
        for (size_t q = 0; q + 1 < n; q++) {
            geob_id e = fill_scan_edge(scan, v[q], v[q + 1]);
            size_t at = w->start[w->n], len = 0;
            char *reason = reasons + k * size;
            assert(size <= FILL_REASON_SIZE);
            if (walked[e])
                continue;
            /* the walk, else the walk the other way (the two differ where a turn led
             * back onto a non-manifold edge); the first way's reason if neither closes */
            bool closed = false;
            char why[2][FILL_REASON_SIZE] = {"", ""};
            for (int way = 0; way < 2 && !closed; way++)
                closed = trace_walk(scan, e, v[q + (size_t)way], v[q + 1 - (size_t)way], edge_chain,
                                    walked, room - at, max_edges, w->verts + at, w->faces + at,
                                    &len, why[way], sizeof why[way]);
            if (closed) {
                w->owner[w->n] = k;
                w->start[++w->n] = at + len;
            } else {
                if (!reason[0])
                    snprintf(reason, size, "%s", why[0]);
                walked[e] = 2; /* the chain stays open; tried both ways */
            }
        }
    }
    goto done;
nomem:
    st = geob_fail(GEOB_ENOMEM, "fill: no memory for the rim walks of %zu edges", scan->n_edges);
    rim_walks_release(w);
done:
    geob_free(walked);
    return st;
}

/* The patches of one loop. */
typedef struct loop_parts {
    size_t n;
    fill_patch *part;
} loop_parts;

static void loop_parts_release(loop_parts *lp)
{
    for (size_t i = 0; i < lp->n; i++)
        fill_patch_release(&lp->part[i]);
    geob_free(lp->part);
    lp->n = 0;
    lp->part = NULL;
}

/* Whether the patch should run the loop backwards: the scan face on each rim edge
 * u -> v runs u -> v itself, so the patch, oriented alike, must run v -> u. By
 * majority, as scans are not always consistently oriented. */
bool fill_loop_runs_with_scan(const geob_mesh *scan, const geob_id *v, const geob_id *faces,
                              size_t n)
{
    size_t with = 0;
    for (size_t q = 0; q < n; q++) {
        geob_id a = v[q], b = v[(q + 1) % n], face = faces ? faces[q] : GEOB_NONE;
        if (!faces) {
            geob_id e = fill_scan_edge(scan, a, b);
            if (e == GEOB_NONE)
                continue;
            face = scan->edge_faces[2 * e];
        }
        const geob_id *t = scan->faces + 3 * (size_t)face;
        int c = mesh_slot_of(t, a);
        with += t[(c + 1) % 3] == b;
    }
    return 2 * with > n;
}

/* The finished patch's crossings into p->n_crossings and p->crossing; *refused where
 * the check cannot be made, and `reason` says why. */
static geob_status count_crossings(fill_patch *p, bool *refused, char *reason, size_t size)
{
    fill_crossings found;
    geob_status st = fill_count_crossings(p, &found, p->crossing, sizeof p->crossing);
    if (!st && found.too_uneven) {
        snprintf(reason, size, "%s", p->crossing);
        p->crossing[0] = '\0';
        *refused = true;
    }
    p->n_crossings = found.n_pairs;
    p->n_on_scan = found.n_on_scan;
    p->on_scan_face = found.on_scan_face;
    return st;
}

/* The crossing counts of an earlier state of the patch, put back with it: not refused. */
static void take_crossings(fill_patch *p, const fill_patch *from, bool *refused, char *reason)
{
    p->n_crossings = from->n_crossings;
    p->n_on_scan = from->n_on_scan;
    p->on_scan_face = from->on_scan_face;
    memcpy(p->crossing, from->crossing, sizeof p->crossing);
    *refused = false;
    reason[0] = '\0';
}

/* Fair the refined patch, FILL_FAIR_ROUNDS times; *refused if it is too degenerate to
 * fair. A faired patch that crosses the scan or itself gives way to the refined one
 * as triangulated where that does not cross; where both cross, the faired one stays:
 * it lies nearer the true surface, and the marches follow the mesh's connectivity, not
 * its embedding, so they are not misled by the overlap. */
static geob_status fair_patch(fill_patch *p, const geob_fill_options *o, bool *refused,
                              char *reason, size_t size)
{
    size_t n = 3 * p->n_verts;
    double *unfaired = geob_alloc_array(n, sizeof *unfaired);
    if (!unfaired)
        return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu vertices", p->n_verts);
    memcpy(unfaired, p->xyz, n * sizeof *unfaired);
    geob_status st = GEOB_OK;
    fill_fairing fairing = FILL_NOT_DEFINITE;
    /* weights from the faired shape again: the first round's come from the flat
     * triangulation across the hole (FILL_FAIR_ROUNDS) */
    int rounds = p->n_verts - p->n_rim <= FILL_REFAIR_MAX_VERTS ? FILL_FAIR_ROUNDS : 1;
    for (int round = 0; round < rounds && !st && fairing != FILL_DEGENERATE; round++) {
        st = fill_fair(p, o->cotangent, o->fixed_rings, &fairing, reason, size);
        if (!st && fairing == FILL_NOT_DEFINITE && o->cotangent) /* uniform: definite */
            st = fill_fair(p, false, o->fixed_rings, &fairing, reason, size);
    }
    *refused = !st && fairing == FILL_DEGENERATE;
    if (!st && !*refused)
        st = count_crossings(p, refused, reason, size);
    if (!st && !*refused && p->n_crossings) {
        fill_patch faired = *p; /* its counts; the coordinates go into unfaired */
        for (size_t i = 0; i < n; i++) {
            double x = p->xyz[i];
            p->xyz[i] = unfaired[i];
            unfaired[i] = x;
        }
        st = count_crossings(p, refused, reason, size);
        if (!st && (*refused || p->n_crossings)) { /* the faired one, then */
            memcpy(p->xyz, unfaired, n * sizeof *unfaired);
            take_crossings(p, &faired, refused, reason);
        }
    }
    geob_free(unfaired);
    return st;
}

/* Swap the slivers of a finished patch away (fill_unsliver) and count its crossings
 * again; where the swaps make it cross more, or lie on the scan more, it is put back as
 * it was. */
static geob_status unsliver_patch(fill_patch *p, bool *refused, char *reason, size_t size)
{
    size_t n_corners = 3 * p->n_faces;
    uint32_t *saved = geob_alloc_array(2 * n_corners + p->n_verts, sizeof *saved);
    if (!saved)
        return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu faces", p->n_faces);
    memcpy(saved, p->faces, n_corners * sizeof *saved);
    memcpy(saved + n_corners, p->adj, n_corners * sizeof *saved);
    memcpy(saved + 2 * n_corners, p->vert_face, p->n_verts * sizeof *saved);
    fill_patch before = *p; /* its counts */
    geob_status st = GEOB_OK;
    if (fill_unsliver(p) && !(st = count_crossings(p, refused, reason, size)) &&
        (*refused || p->n_crossings > before.n_crossings || p->n_on_scan > before.n_on_scan)) {
        memcpy(p->faces, saved, n_corners * sizeof *saved);
        memcpy(p->adj, saved + n_corners, n_corners * sizeof *saved);
        memcpy(p->vert_face, saved + 2 * n_corners, p->n_verts * sizeof *saved);
        take_crossings(p, &before, refused, reason);
    }
    geob_free(saved);
    return st;
}

/* Refine, fair, and check the patch of the triangulation in p. *refused when its
 * refinement runs away, or it is too degenerate to fair or to check, or it lies on
 * the scan (a patch that covers surface the scan has closes no hole: the outer border
 * of a flat sheet), or it crosses the scan or itself and o->keep_crossing is 0;
 * `reason` says which. */
geob_status fill_finish_patch(fill_patch *p, const geob_fill_options *o, bool *refused,
                              char *reason, size_t size)
{
    geob_status st = fill_refine(p, o->density, refused, reason, size);
    if (st || *refused)
        return st;
    st = o->fair ? fair_patch(p, o, refused, reason, size)
                 : count_crossings(p, refused, reason, size);
    if (!st && !*refused)
        st = unsliver_patch(p, refused, reason, size);
    if (!st && !*refused && p->n_on_scan) {
        snprintf(reason, size,
                 "its patch would lie on scan face %u (and %zu more): the "
                 "scan's outer border, not a hole",
                 p->on_scan_face, p->n_on_scan - 1);
        *refused = true;
    } else if (!st && !*refused && p->n_crossings && !o->keep_crossing) {
        snprintf(reason, size,
                 "its patch would cross the scan or itself in %zu face pairs "
                 "(%s; keep_crossing = 0)",
                 p->n_crossings, p->crossing);
        *refused = true;
    }
    return st;
}

/* Make the patch of one simple polygon of scan vertices; on one it cannot fill,
 * p->n_faces = 0 and `reason`. A patch that crosses the scan or itself is not tried
 * again with other triangulations: banning the diagonals of the crossing triangle and
 * triangulating again (up to 4 and 16 tries) closed none of the 4 loops of
 * stanford_bun000_rangescan that cross, in 1.3 and 2.6 times the time (docs/fill.md). */
/* Whether the triangulated patch (every corner a rim vertex) repeats a face the scan
 * has: a coincident duplicate face closes nothing. A loop of three whose triangle is a
 * scan face is a fin's rim, not a hole (the loop of a triangle hanging by an edge or a
 * vertex); then the reason says so. */
static bool repeats_scan_face(const fill_patch *p, char *reason, size_t size)
{
    for (size_t f = 0; f < p->n_faces; f++) {
        const uint32_t *t = p->faces + 3 * f;
        if (t[0] >= p->n_rim || t[1] >= p->n_rim || t[2] >= p->n_rim)
            continue;
        geob_id twin = fill_scan_face(p->scan, p->rim[t[0]], p->rim[t[1]], p->rim[t[2]]);
        if (twin == GEOB_NONE)
            continue;
        if (p->n_rim == 3)
            snprintf(reason, size,
                     FILL_FIN_REASON ": scan face %u already closes its three "
                                     "vertices",
                     twin);
        else
            snprintf(reason, size, "its patch would repeat scan face %u", twin);
        return true;
    }
    return false;
}

static geob_status make_patch(const geob_mesh *scan, const geob_id *v, const geob_id *faces,
                              size_t n, const geob_fill_options *o, fill_shared *shared,
                              fill_patch *p, char *reason, size_t size)
{
    bool refused = false;
    geob_status st =
        fill_patch_init(p, scan, v, faces, n, fill_loop_runs_with_scan(scan, v, faces, n));
    p->shared = shared;
    if (!st)
        st = fill_triangulate(p, FILL_MAX_DP_VERTS, reason, size);
    if (!st && p->n_faces && repeats_scan_face(p, reason, size)) {
        p->n_faces = 0;
        return GEOB_OK;
    }
    if (!st && p->n_faces)
        st = fill_finish_patch(p, o, &refused, reason, size);
    if (!st && refused)
        p->n_faces = 0;
    if (!st && p->n_faces)
        st = fill_shared_add_patch(shared, p);
    return st;
}

/* The patches of the closed walk v (n vertices; faces: the scan face beside each edge
 * v[q] - v[q + 1], or NULL: each edge's first), loop or rim walk k. A walk that passes
 * through a vertex twice (a bow-tie, or the end of a non-manifold edge) is cut there
 * into simple loops, each patched on its own: the two patches at the vertex each join
 * one of its scan fans to the other, so it ends with one fan (manifold), where a
 * single patch would have had to use the vertex twice. Cutting: walk the loop with a
 * stack of the vertices since the last cut; a vertex already on the stack closes the
 * simple loop above it. `pos`: n_verts entries, all 0, left so. On a loop it cannot
 * fill, no parts and `reason`. */
static geob_status make_loop_patches(const geob_mesh *scan, const geob_id *v, const geob_id *faces,
                                     size_t n, size_t k, const geob_fill_options *o,
                                     fill_shared *shared, uint32_t *pos, loop_parts *lp,
                                     char *reason, size_t size)
{
    geob_status st = GEOB_OK;
    size_t top = 0, cap_parts = 1;
    geob_id *stack = geob_alloc_array(n, sizeof *stack);
    geob_id *stack_face = faces ? geob_alloc_array(n, sizeof *stack_face) : NULL;
    lp->n = 0;
    lp->part = geob_calloc(1, sizeof *lp->part);
    if (!stack || !lp->part || (faces && !stack_face)) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for a loop of %zu vertices", n);
        goto done;
    }
    for (size_t q = 0; q <= n && !reason[0]; q++) {
        size_t from;
        if (q < n && !pos[v[q]]) {
            if (faces)
                stack_face[top] = faces[q]; /* the face beside the edge leaving v[q] */
            stack[top++] = v[q];
            pos[v[q]] = (uint32_t)top;
            continue;
        }
        /* a simple loop: from the earlier visit of v[q] to the top, or all at the end */
        from = q < n ? pos[v[q]] - 1 : 0;
        if (top - from < 3) {
            snprintf(reason, size,
                     "passes twice through vertex %u with fewer than 3 vertices "
                     "between",
                     v[q < n ? q : 0]);
            break;
        }
        if (lp->n == cap_parts) {
            fill_patch *grown = geob_realloc_array(lp->part, 2 * cap_parts, sizeof *grown);
            if (!grown) {
                st = geob_fail(GEOB_ENOMEM, "fill: no memory for the patches of loop %zu", k);
                goto done;
            }
            lp->part = grown;
            cap_parts *= 2;
        }
        fill_patch *p = &lp->part[lp->n++];
        memset(p, 0, sizeof *p);
        if ((st = make_patch(scan, stack + from, faces ? stack_face + from : NULL, top - from, o,
                             shared, p, reason, size)))
            goto done;
        if (!p->n_faces && !reason[0])
            snprintf(reason, size, "no patch found");
        for (size_t i = from + 1; i < top; i++)
            pos[stack[i]] = 0;
        top = from + 1;
        if (faces && q < n)
            stack_face[from] = faces[q]; /* the walk goes on from v[q] */
    }
done:
    for (size_t i = 0; stack && i < top; i++)
        pos[stack[i]] = 0;
    geob_free(stack);
    geob_free(stack_face);
    if (st || reason[0])
        loop_parts_release(lp);
    return st;
}

/* The filled mesh: the scan, then the new vertices and faces (ids into the whole);
 * the scan as it is when nothing was added. fill_restore() makes it the same way. */
static geob_status filled_mesh(const geob_mesh *scan, const double *new_xyz, size_t n_new_verts,
                               const geob_id *new_faces, size_t n_new_faces, geob_mesh **out)
{
    if (!n_new_verts && !n_new_faces)
        return mesh_copy(scan, out);
    size_t nv = scan->n_verts + n_new_verts, nf = scan->n_faces + n_new_faces;
    double *xyz = geob_alloc_array(nv, 3 * sizeof *xyz);
    geob_id *faces = geob_alloc_array(nf, 3 * sizeof *faces);
    if (!xyz || !faces) {
        geob_free(xyz);
        geob_free(faces);
        return geob_fail(GEOB_ENOMEM,
                         "fill: no memory for the filled mesh (%zu vertices, "
                         "%zu faces)",
                         nv, nf);
    }
    memcpy(xyz, scan->xyz, 3 * scan->n_verts * sizeof *xyz);
    memcpy(xyz + 3 * scan->n_verts, new_xyz, 3 * n_new_verts * sizeof *xyz);
    memcpy(faces, scan->faces, 3 * scan->n_faces * sizeof *faces);
    memcpy(faces + 3 * scan->n_faces, new_faces, 3 * n_new_faces * sizeof *faces);
    mesh_data md;
    mesh_data_init(&md, scan->name, MESH_LOC_NONE);
    mesh_data_take_arrays(&md, xyz, nv, faces, nf);
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* the scan was accepted as it is */
    return mesh_finish(&md, &mo, out);
}

/* The filled mesh of the patches made: their new vertices and faces in loop order.
 * The patches are released once copied, before the mesh is built. */
static geob_status assemble(const geob_mesh *scan, loop_parts *parts, size_t n_parts,
                            geob_mesh **out)
{
    size_t n_new_verts = 0, n_new_faces = 0;
    for (size_t k = 0; k < n_parts; k++)
        for (size_t i = 0; i < parts[k].n; i++) {
            n_new_verts += parts[k].part[i].n_verts - parts[k].part[i].n_rim;
            n_new_faces += parts[k].part[i].n_faces;
        }
    double *xyz = geob_alloc_array(3 * n_new_verts + 1, sizeof *xyz);
    geob_id *faces = geob_alloc_array(3 * n_new_faces + 1, sizeof *faces);
    geob_status st = GEOB_OK;
    if (!xyz || !faces) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for %zu new vertices and %zu faces",
                       n_new_verts, n_new_faces);
        goto done;
    }
    size_t first_new = scan->n_verts, nv = 0, nf = 0;
    for (size_t k = 0; k < n_parts; k++)
        for (size_t i = 0; i < parts[k].n; i++) {
            const fill_patch *p = &parts[k].part[i];
            memcpy(xyz + 3 * nv, p->xyz + 3 * p->n_rim, 3 * (p->n_verts - p->n_rim) * sizeof *xyz);
            nv += p->n_verts - p->n_rim;
            for (size_t c = 0; c < 3 * p->n_faces; c++) {
                uint32_t l = p->faces[c];
                faces[3 * nf + c] = l < p->n_rim ? p->rim[l] : (geob_id)(first_new + l - p->n_rim);
            }
            nf += p->n_faces;
            first_new += p->n_verts - p->n_rim;
        }
    for (size_t k = 0; k < n_parts; k++)
        loop_parts_release(&parts[k]);
    geob_release_free_memory(); /* the patches' and the walks' pages, scattered */
    st = filled_mesh(scan, xyz, n_new_verts, faces, n_new_faces, out);
done:
    geob_free(xyz);
    geob_free(faces);
    return st;
}

/* Once per loop (loops are the outer iterations) and once at the end; true: stop. */
static bool report_progress(const geob_fill_options *o, double fraction)
{
    if (!o->progress)
        return false;
    geob_progress report = {.stage = GEOB_STAGE_FILL, .fraction = fraction, .stress = NAN};
    return o->progress(o->progress_user, &report) != 0;
}

/* `status`, saying `why`, where the filled mesh has more non-manifold edges or vertices
 * than the scan: patches only ever close rims. */
static geob_status check_manifold_kept(const geob_mesh *scan, const geob_mesh *filled,
                                       geob_status status, const char *why)
{
    if (filled->n_nonmanifold_edges <= scan->n_nonmanifold_edges &&
        filled->n_nonmanifold_vertices <= scan->n_nonmanifold_vertices)
        return GEOB_OK;
    return geob_fail(status,
                     "fill: the filled mesh has %zu non-manifold edges and %zu "
                     "vertices, the scan %zu and %zu %s",
                     filled->n_nonmanifold_edges, filled->n_nonmanifold_vertices,
                     scan->n_nonmanifold_edges, scan->n_nonmanifold_vertices, why);
}

geob_status geob_fill_create(const geob_mesh *scan, const geob_fill_options *options,
                             geob_fill **fill)
{
    return fill_create_limited(scan, options, &fill_default_limits, fill);
}

/* A walk left open (walk w, for `why`) leaves every chain it passes open: their
 * reasons, where they have none yet, say so. */
static void open_walk_chains(const geob_mesh *scan, const rim_walks *walks, size_t w,
                             const char *why, char *reasons)
{
    size_t a = walks->start[w], n = walks->start[w + 1] - a;
    for (size_t q = 0; q < n; q++) {
        geob_id e = fill_scan_edge(scan, walks->verts[a + q], walks->verts[a + (q + 1) % n]);
        if (e == GEOB_NONE || scan->edge_n_faces[e] != 1)
            continue;
        char *reason = reasons + (size_t)walks->edge_chain[e] * FILL_REASON_SIZE;
        if (!reason[0])
            snprintf(reason, FILL_REASON_SIZE,
                     "open chain, closed across non-manifold "
                     "edges, but %s",
                     why);
    }
}

/* Loop k's report gains the patches of `lp`: what they added, and their crossings. */
static void count_parts(geob_fill *f, size_t k, const loop_parts *lp)
{
    for (size_t i = 0; i < lp->n; i++) {
        const fill_patch *p = &lp->part[i];
        f->loops[k].n_verts_added += p->n_verts - p->n_rim;
        f->loops[k].n_faces_added += p->n_faces;
        char *first = f->crossing + k * FILL_CROSSING_SIZE;
        if (p->n_crossings && !first[0])
            memcpy(first, p->crossing, FILL_CROSSING_SIZE);
        f->crossings[k] += p->n_crossings;
    }
}

/* A fill of the scan with its report's arrays, every loop's zeroed; NULL without the
 * memory. */
static geob_fill *new_report(const geob_mesh *scan)
{
    size_t n = scan->n_rim_loops;
    geob_fill *f = geob_calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->n_scan_verts = scan->n_verts;
    f->n_scan_faces = scan->n_faces;
    f->n_loops = n;
    if (!(f->loops = geob_calloc(n + 1, sizeof *f->loops)) ||
        !(f->reasons = geob_calloc(n + 1, FILL_REASON_SIZE)) ||
        !(f->crossings = geob_calloc(n + 1, sizeof *f->crossings)) ||
        !(f->crossing = geob_calloc(n + 1, FILL_CROSSING_SIZE)) ||
        !(f->partner = geob_calloc(n + 1, sizeof *f->partner))) {
        geob_fill_free(f);
        return NULL;
    }
    return f;
}

/* The fill's totals from its loops' reports. */
static void tally_loops(geob_fill *f)
{
    f->n_filled = f->n_fins = f->n_crossing = 0;
    for (size_t k = 0; k < f->n_loops; k++) {
        const geob_fill_loop *l = &f->loops[k];
        f->n_filled += l->filled != 0;
        f->n_fins += !l->filled && strstr(l->reason, FILL_FIN_REASON) != NULL;
        f->n_crossing += l->filled && f->crossings[k];
    }
}

/* The report of every loop from the parts made: what each added, whether it is filled
 * (an open chain when every rim walk through it is), a walk's patches counted for its
 * first chain. */
static void report_loops(const geob_mesh *scan, const loop_parts *parts, const rim_walks *walks,
                         geob_fill *f)
{
    size_t n_loops = scan->n_rim_loops;
    for (size_t k = 0; k < n_loops; k++) {
        const char *reason = f->reasons + k * FILL_REASON_SIZE;
        size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
        bool filled = scan->loop_closed[k] ? parts[k].n > 0 || f->partner[k] != GEOB_FILL_NO_LOOP
                                           : !reason[0];
        f->loops[k] = (geob_fill_loop){
            .loop = k,
            .n_rim_edges = scan->loop_closed[k] ? n : n - 1,
            .filled = filled,
            .reason = reason,
        };
        count_parts(f, k, &parts[k]);
    }
    for (size_t w = 0; w < walks->n; w++)
        count_parts(f, walks->owner[w], &parts[n_loops + w]);
    tally_loops(f);
}

/* The patch joining loop k to a higher one becomes loop k's one part. */
static geob_status take_joined(fill_patch *joined, size_t k, loop_parts *lp)
{
    if (!(lp->part = geob_alloc_array(1, sizeof *lp->part)))
        return geob_fail(GEOB_ENOMEM, "fill: no memory for the patch of loop %zu", k);
    lp->part[0] = *joined;
    lp->n = 1;
    memset(joined, 0, sizeof *joined);
    return GEOB_OK;
}

geob_status fill_create_limited(const geob_mesh *scan, const geob_fill_options *options,
                                const fill_limits *limits, geob_fill **fill)
{
    if (!fill)
        return geob_fail(GEOB_EINVAL, "geob_fill_create: fill (the output) is NULL");
    *fill = NULL;
    if (!scan)
        return geob_fail(GEOB_EINVAL, "geob_fill_create: scan is NULL");
    geob_fill_options o;
    geob_status st = take_fill_options(options, &o);
    if (st)
        return st;
    if ((st = mesh_require_valid(scan, "fill")))
        return st;

    size_t n_loops = scan->n_rim_loops, n_parts = 0;
    loop_parts *parts = NULL;
    uint32_t *pos = NULL;
    fill_shared shared = {.limits = limits};
    rim_walks walks = {0, NULL, NULL, NULL, NULL, NULL};
    char walk_reason[FILL_REASON_SIZE];
    fill_patch *joined = NULL; /* by the lower loop id: the patch joining two loops */
    geob_fill *f = new_report(scan);
    if (!f || !(pos = geob_calloc(scan->n_verts + 1, sizeof *pos)) ||
        !(joined = geob_calloc(n_loops + 1, sizeof *joined))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for the report of %zu loops", n_loops);
        goto done;
    }
    if ((st = trace_walks(scan, o.max_loop_edges, &walks, f->reasons, FILL_REASON_SIZE)))
        goto done;
    if ((st = fill_scan_index_build(scan, &shared.index)) ||
        (st = fill_join_loops(scan, &o, &shared, f->partner, joined)))
        goto done;
    /* parts: the closed loops' (by loop id), then the walks' */
    n_parts = n_loops + walks.n;
    if (!(parts = geob_calloc(n_parts + 1, sizeof *parts))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for the report of %zu loops", n_loops);
        goto done;
    }
    for (size_t k = 0; k < n_parts; k++) {
        if (report_progress(&o, (double)k / (double)n_parts)) {
            st = geob_fail(GEOB_ECANCELED, "fill: canceled by the progress callback");
            goto done;
        }
        if (k < n_loops) {
            char *reason = f->reasons + k * FILL_REASON_SIZE;
            if (!scan->loop_closed[k])
                continue;                             /* by its walks, below */
            if (f->partner[k] != GEOB_FILL_NO_LOOP) { /* joined: the patch is the lower's */
                if (k < f->partner[k] && (st = take_joined(&joined[k], k, &parts[k])))
                    goto done;
                continue;
            }
            check_loop(scan, k, o.max_loop_edges, reason, FILL_REASON_SIZE);
            if (!reason[0] &&
                (st = make_loop_patches(scan, scan->loop_verts + scan->loop_start[k], NULL,
                                        scan->loop_start[k + 1] - scan->loop_start[k], k, &o,
                                        &shared, pos, &parts[k], reason, FILL_REASON_SIZE)))
                goto done;
            continue;
        }
        size_t w = k - n_loops, a = walks.start[w], n = walks.start[w + 1] - a;
        walk_reason[0] = '\0';
        if ((st = make_loop_patches(scan, walks.verts + a, walks.faces + a, n, k, &o, &shared, pos,
                                    &parts[k], walk_reason, FILL_REASON_SIZE)))
            goto done;
        if (walk_reason[0])
            open_walk_chains(scan, &walks, w, walk_reason, f->reasons);
    }
    report_loops(scan, parts, &walks, f);
    /* what made the patches is done with: the filled mesh needs the room */
    fill_shared_release(&shared);
    rim_walks_release(&walks);
    geob_free(pos);
    pos = NULL;
    /* nothing to add (a closed surface, or no hole filled): the scan as it is */
    if ((st = assemble(scan, parts, n_parts, &f->mesh)))
        goto done;
    if (report_progress(&o, 1.0)) {
        st = geob_fail(GEOB_ECANCELED, "fill: canceled by the progress callback");
        goto done;
    }
    /* the construction adds no non-manifold element; a failure here is a bug */
    if ((st = check_manifold_kept(scan, f->mesh, GEOB_EMESH, "(a bug: please report it)")))
        goto done;
done:
    for (size_t k = 0; parts && k < n_parts; k++)
        loop_parts_release(&parts[k]);
    for (size_t k = 0; joined && k < n_loops; k++)
        fill_patch_release(&joined[k]);
    geob_free(joined);
    rim_walks_release(&walks);
    geob_free(parts);
    geob_free(pos);
    fill_shared_release(&shared);
    if (st) {
        geob_fill_free(f);
        return st;
    }
    *fill = f;
    return GEOB_OK;
}

void geob_fill_free(geob_fill *fill)
{
    if (!fill)
        return;
    geob_mesh_free(fill->mesh);
    GEOB_FREE_ALL(fill->loops, fill->reasons, fill->crossings, fill->crossing, fill->partner, fill);
}

/* ---- a fill kept in a file ------------------------------------------------------ */

void fill_loop_record_get(const geob_fill *fill, size_t k, fill_loop_record *out)
{
    assert(k < fill->n_loops);
    memset(out, 0, sizeof *out);
    const geob_fill_loop *l = &fill->loops[k];
    out->n_verts_added = l->n_verts_added;
    out->n_faces_added = l->n_faces_added;
    out->crossings = fill->crossings[k];
    out->partner = fill->partner[k];
    out->filled = l->filled;
    snprintf(out->reason, sizeof out->reason, "%s", l->reason);
    snprintf(out->crossing, sizeof out->crossing, "%s", fill->crossing + k * FILL_CROSSING_SIZE);
}

/* Why loop k's record cannot be the scan's loop k's, into why; "" when it can. */
static void check_record(const fill_loop_record *r, size_t k, size_t n_loops, char *why,
                         size_t size)
{
    why[0] = '\0';
    if (r->filled != 0 && r->filled != 1)
        snprintf(why, size, "filled = %d", r->filled);
    else if (!memchr(r->reason, '\0', sizeof r->reason) ||
             !memchr(r->crossing, '\0', sizeof r->crossing))
        snprintf(why, size, "a reason without its end");
    else if (r->partner != GEOB_FILL_NO_LOOP && (r->partner >= n_loops || r->partner == k))
        snprintf(why, size, "joined to loop %zu of %zu", r->partner, n_loops);
    else if (!r->filled && (r->n_verts_added || r->n_faces_added || r->crossings))
        snprintf(why, size, "open, yet with a patch");
}

geob_status fill_restore(const geob_mesh *scan, const fill_loop_record *loops, size_t n_loops,
                         const double *new_xyz, size_t n_new_verts, const geob_id *new_faces,
                         size_t n_new_faces, geob_fill **out)
{
    *out = NULL;
    if (n_loops != scan->n_rim_loops)
        return geob_fail(GEOB_ECORRUPT, "fill: %zu loops recorded, the scan has %zu", n_loops,
                         scan->n_rim_loops);
    size_t sum_verts = 0, sum_faces = 0;
    char why[96];
    for (size_t k = 0; k < n_loops; k++) {
        const fill_loop_record *r = &loops[k];
        check_record(r, k, n_loops, why, sizeof why);
        if (!why[0] && r->partner != GEOB_FILL_NO_LOOP && loops[r->partner].partner != k)
            snprintf(why, sizeof why, "joined to loop %zu, which is not joined to it", r->partner);
        if (why[0])
            return geob_fail(GEOB_ECORRUPT, "fill: loop %zu's record: %s", k, why);
        sum_verts += r->n_verts_added; /* no overflow: each is checked against the total */
        sum_faces += r->n_faces_added;
        if (r->n_verts_added > n_new_verts || r->n_faces_added > n_new_faces ||
            sum_verts > n_new_verts || sum_faces > n_new_faces)
            break;
    }
    if (sum_verts != n_new_verts || sum_faces != n_new_faces)
        return geob_fail(GEOB_ECORRUPT,
                         "fill: the loops' records do not add up to the %zu "
                         "vertices and %zu faces stored",
                         n_new_verts, n_new_faces);
    geob_fill *f = new_report(scan);
    geob_status st = GEOB_OK;
    if (!f) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for the report of %zu loops", n_loops);
        goto done;
    }
    for (size_t k = 0; k < n_loops; k++) {
        const fill_loop_record *r = &loops[k];
        size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
        char *reason = f->reasons + k * FILL_REASON_SIZE;
        memcpy(reason, r->reason, FILL_REASON_SIZE);
        memcpy(f->crossing + k * FILL_CROSSING_SIZE, r->crossing, FILL_CROSSING_SIZE);
        f->crossings[k] = r->crossings;
        f->partner[k] = r->partner;
        f->loops[k] = (geob_fill_loop){
            .loop = k,
            .n_rim_edges = scan->loop_closed[k] ? n : n - 1,
            .n_verts_added = r->n_verts_added,
            .n_faces_added = r->n_faces_added,
            .filled = r->filled,
            .reason = reason,
        };
    }
    tally_loops(f);
    if ((st = filled_mesh(scan, new_xyz, n_new_verts, new_faces, n_new_faces, &f->mesh))) {
        if (st != GEOB_ENOMEM)
            st = geob_fail_prefix(GEOB_ECORRUPT, "fill: the stored patches: ");
        goto done;
    }
    st = check_manifold_kept(scan, f->mesh, GEOB_ECORRUPT, "(the stored patches)");
done:
    if (st) {
        geob_fill_free(f);
        return st;
    }
    *out = f;
    return GEOB_OK;
}

/* accessors, one a line */
/* clang-format off */
const geob_mesh *geob_fill_mesh(const geob_fill *fill) { return fill->mesh; }
size_t geob_fill_n_scan_verts(const geob_fill *fill) { return fill->n_scan_verts; }
size_t geob_fill_n_scan_faces(const geob_fill *fill) { return fill->n_scan_faces; }
size_t geob_fill_n_loops(const geob_fill *fill) { return fill->n_loops; }
size_t geob_fill_n_filled(const geob_fill *fill) { return fill->n_filled; }
size_t geob_fill_n_fins(const geob_fill *fill) { return fill->n_fins; }
size_t geob_fill_n_crossing(const geob_fill *fill) { return fill->n_crossing; }
/* clang-format on */

geob_status geob_fill_loop_report(const geob_fill *fill, size_t k, geob_fill_loop *out)
{
    if (k >= fill->n_loops)
        return geob_fail(GEOB_EINVAL, "fill loop %zu of %zu", k, fill->n_loops);
    *out = fill->loops[k];
    return GEOB_OK;
}

geob_status geob_fill_loop_crossings(const geob_fill *fill, size_t k, size_t *n_pairs,
                                     const char **first)
{
    if (k >= fill->n_loops)
        return geob_fail(GEOB_EINVAL, "fill loop %zu of %zu", k, fill->n_loops);
    if (n_pairs)
        *n_pairs = fill->crossings[k];
    if (first)
        *first = fill->crossing + k * FILL_CROSSING_SIZE;
    return GEOB_OK;
}

size_t geob_fill_loop_joined(const geob_fill *fill, size_t k)
{
    return k < fill->n_loops ? fill->partner[k] : GEOB_FILL_NO_LOOP;
}
