/*
 * Exact polyhedral geodesics from one source vertex to every vertex, by window
 * propagation: the continuous Dijkstra of Mitchell, Mount & Papadimitriou ("The discrete
 * geodesic problem", SIAM J. Comput. 1987) as made practical by Surazhsky, Surazhsky,
 * Kirsanov, Gortler & Hoppe ("Fast exact and approximate geodesics on meshes", SIGGRAPH
 * 2005, sections 3.1-3.4).
 *
 * A window (exact.h) is an interval of an edge whose points are seen straight from one
 * pseudo-source across the faces behind them, unfolded into a plane. Each edge keeps the
 * lower envelope of the windows that reached it, as a list of intervals sorted along the
 * edge. A heap orders the work by the least distance a window carries:
 *   - a popped window crosses each other face of its edge: the rays from its image
 *     through [b0, b1] meet the face's other two edges in one or two child windows,
 *     split where the ray through the face's third vertex C passes (section 3.2);
 *   - a child entering an edge is first clipped where a straight run along the edge
 *     from one of the edge's vertices is shorter (a real path, so that part can carry
 *     no shortest path), then compared with the windows it overlaps: on each overlap the
 *     points where the two distances are equal solve a quadratic (at most two roots,
 *     section 3.3); whichever is shorter keeps each piece, so old windows are trimmed,
 *     split or removed and the newcomer keeps only where it wins;
 *   - neighbours on an edge from one image (two children of a window split at a flat
 *     vertex meet again beyond it) are joined while both wait (same_image);
 *   - vertices take the least distance of the windows that end on them. A vertex where
 *     shortest paths may bend (the source, rims, saddles with angle sum > 2 pi,
 *     non-manifold vertices, vertices of degenerate faces) is opened as a pseudo-source
 *     when the heap reaches its distance: it sends one window across the far edge of
 *     each of its faces. Shortest paths run straight through every other vertex.
 * Keys are lower bounds of everything a window can still produce (children are farther
 * than their parents, pseudo-sources open at their own distance), so when a vertex is
 * opened no later window can shorten it: each opens once, as in Dijkstra's algorithm.
 *
 * Guarantee: every value is the length of a path on the surface (windows only ever
 * carry unfolded straight lines), and the shortest path to every vertex is carried
 * (nothing is discarded but where something else is shorter), so the distances are the
 * exact polyhedral geodesics up to floating point: against an independent window
 * propagation (CGAL) on ../shared/eval, 1.9e-15 relative at worst over 6,915 pairs
 * (test_exact). Tolerances: a newcomer must win by EXACT_TIE (relative) to take a
 * piece, so equal windows from the same image do not split each other; pieces narrower
 * than EXACT_SLIVER of their edge are left to their neighbour (whose value there is
 * within rounding) rather than kept.
 *
 * Cost (bench_exact, one thread): windows grow like n^1.5 where half the vertices are
 * saddles (scans: 20-45 windows a vertex, 87% of them from saddles and rims on the
 * bunny), 3-15 a vertex on smooth or subdivided meshes; 56 bytes each, the pool grown
 * by half. 0.24 s and 53 MB for one source on a 53,514-vertex closed mesh, 11 times
 * fast marching; 0.7 s and 106 MB on the 34,834-vertex bunny scan.
 */
#include "exact/exact.h"
#include "core/vec3.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A newcomer takes a piece of an edge only where it is shorter by this relative
 * margin: windows equal within rounding (the same image reached along two strips of a
 * flat region) would otherwise split each other forever. */
#define EXACT_TIE 1e-13
/* Pieces of windows narrower than this share of their edge are not kept: the windows
 * beside them carry their points to within rounding. */
#define EXACT_SLIVER 1e-11
/* A window ending this close (share of its edge) to a vertex gives the vertex a value. */
#define EXACT_REACH 1e-9
/* A vertex whose angles sum to more than 2 pi (1 + this) is a saddle: paths bend there.
 * Tighter than the mesh's own flag (1e-9), so that no shadow of a nearly flat saddle
 * is left without windows; flat vertices of planar grids sum to 2 pi within 1e-15. */
#define EXACT_SADDLE 1e-12
/* Path counts for fewer than 1/this of the vertices skip compacting the windows: one
 * pass over the pool, which halves the cost of tracing every vertex (compact_windows)
 * but not of a few traces. A guess, not measured on subsets. */
#define EXACT_COMPACT_SHARE 8
/* An edge this much shorter than the longest of a face makes its ends sources
 * (build_charts). */
#define EXACT_NEEDLE 1e-6

static const geob_exact_options exact_defaults = {
    .struct_size = sizeof(geob_exact_options),
    .stop_radius = INFINITY,
    .n_threads = 0,
    .progress = NULL,
    .progress_user = NULL,
    .progress_interval = GEOB_PROGRESS_INTERVAL,
};

GEOB_DEFINE_OPTIONS_INIT(geob_exact_options_init_sized, geob_exact_options, exact_defaults)

static geob_status take_options(const geob_exact_options *user, geob_exact_options *o)
{
    geob_status st = geob_options_take(o, sizeof *o, &exact_defaults, user, "exact options");
    if (st)
        return st;
    if (!(o->stop_radius > 0))
        return geob_fail(GEOB_EINVAL,
                         "exact options: stop_radius = %g, must be > 0 (INFINITY "
                         "for none)",
                         o->stop_radius);
    if ((st = geob_check_threads(o->n_threads, "exact options")))
        return st;
    return geob_check_progress_interval(o->progress_interval, "exact options");
}

/* ---- workspace ------------------------------------------------------------------- */

/* Charts of every face over each of its edges, from 3D dot and cross products (the
 * height from a cross product keeps its relative precision on thin faces, where the
 * law of cosines would lose it). Marks the vertices of degenerate faces as sources:
 * unfolding across them is ill-conditioned, and opening them costs little. So are the
 * ends of a needle's short edge (EXACT_NEEDLE): two vertices that close act as one,
 * whose angles may make a saddle that neither is alone, and the rays that would pass
 * between them are too thin to keep. */
static void build_charts(const geob_mesh *mesh, geob_exact_workspace *ws)
{
    for (size_t e = 0; e < mesh->n_edges; e++) {
        const double *p = mesh->xyz + 3 * mesh->edge_verts[2 * e];
        const double *q = mesh->xyz + 3 * mesh->edge_verts[2 * e + 1];
        double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
        ws->edge_len[e] = vec3_norm(d);
    }
    for (size_t f = 0; f < mesh->n_faces; f++)
        for (int k = 0; k < 3; k++) {
            geob_id e = mesh->face_edges[3 * f + (size_t)k];
            const double *p = mesh->xyz + 3 * mesh->edge_verts[2 * e];
            const double *q = mesh->xyz + 3 * mesh->edge_verts[2 * e + 1];
            geob_id c = mesh->faces[3 * f + (size_t)(k + 2) % 3];
            const double *r = mesh->xyz + 3 * c;
            double a[3], b[3], cr[3];
            vec3_sub(q, p, a);
            vec3_sub(r, p, b);
            vec3_cross(a, b, cr);
            double len = ws->edge_len[e];
            exact_chart *ch = &ws->chart[3 * f + (size_t)k];
            if (len > 0) {
                ch->cx = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / len;
                ch->h = vec3_norm(cr) / len;
            } else {
                ch->cx = 0;
                ch->h = vec3_norm(b);
            }
            if (!(ch->h > EXACT_FLAT * len) || !(len > 0))
                for (int j = 0; j < 3; j++)
                    ws->is_source[mesh->faces[3 * f + (size_t)j]] = 1;
        }
    for (size_t f = 0; f < mesh->n_faces; f++) {
        const geob_id *fe = mesh->face_edges + 3 * f;
        double longest = fmax(ws->edge_len[fe[0]], fmax(ws->edge_len[fe[1]], ws->edge_len[fe[2]]));
        for (int k = 0; k < 3; k++)
            if (!(ws->edge_len[fe[k]] > EXACT_NEEDLE * longest)) {
                ws->is_source[mesh->edge_verts[2 * fe[k]]] = 1;
                ws->is_source[mesh->edge_verts[2 * fe[k] + 1]] = 1;
            }
    }
}

/* Saddles by their angle sums (see EXACT_SADDLE), and the mesh's own bend vertices. */
static geob_status find_sources(const geob_mesh *mesh, geob_exact_workspace *ws)
{
    size_t n = mesh->n_verts;
    double *angle = geob_calloc(n ? n : 1, sizeof *angle);
    if (!angle)
        return geob_fail(GEOB_ENOMEM, "exact: no memory for the angles of %zu vertices", n);
    for (size_t f = 0; f < mesh->n_faces; f++)
        for (int k = 0; k < 3; k++) {
            const geob_id *t = mesh->faces + 3 * f;
            const double *c = mesh->xyz + 3 * t[k], *a = mesh->xyz + 3 * t[(k + 1) % 3],
                         *b = mesh->xyz + 3 * t[(k + 2) % 3];
            angle[t[k]] += vec3_angle(c, a, b);
        }
    for (size_t v = 0; v < n; v++)
        ws->is_source[v] = mesh->can_bend[v] || angle[v] > 2 * GEOB_PI * (1 + EXACT_SADDLE);
    geob_free(angle);
    return GEOB_OK;
}

geob_status geob_exact_workspace_create(const geob_mesh *mesh, geob_exact_workspace **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_exact_workspace_create: ws (the output) is NULL");
    *out = NULL;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_exact_workspace_create: mesh is NULL");
    geob_status st = GEOB_OK;
    size_t nv = mesh->n_verts, ne = mesh->n_edges, nf = mesh->n_faces;
    size_t n_chart;
    geob_exact_workspace *ws = geob_calloc(1, sizeof *ws);
    if (!ws || !geob_mul_ok(nf, 3, &n_chart)) {
        st = geob_fail(GEOB_ENOMEM, "exact: no memory for a workspace of %zu vertices", nv);
        goto done;
    }
    ws->mesh = mesh;
    ws->source = GEOB_NONE;
    ws->edge_len = geob_alloc_array(ne + 1, sizeof *ws->edge_len);
    ws->chart = geob_alloc_array(n_chart + 1, sizeof *ws->chart);
    ws->is_source = geob_calloc(nv + 1, 1);
    ws->dist = geob_alloc_array(nv + 1, sizeof *ws->dist);
    ws->opened = geob_alloc_array(nv + 1, sizeof *ws->opened);
    ws->head = geob_alloc_array(ne + 1, sizeof *ws->head);
    if (!ws->edge_len || !ws->chart || !ws->is_source || !ws->dist || !ws->opened || !ws->head) {
        st = geob_fail(GEOB_ENOMEM, "exact: no memory for a workspace of %zu vertices", nv);
        goto done;
    }
    if ((st = find_sources(mesh, ws)))
        goto done;
    build_charts(mesh, ws);
    ws->free_win = EXACT_NIL;
done:
    if (st) {
        geob_exact_workspace_free(ws);
        return st;
    }
    *out = ws;
    return GEOB_OK;
}

void geob_exact_workspace_free(geob_exact_workspace *ws)
{
    if (!ws)
        return;
    GEOB_FREE_ALL(ws->edge_len, ws->chart, ws->is_source, ws->dist, ws->opened, ws->head, ws->win,
                  ws->heap, ws->over, ws->piece, ws->piece_of, ws->by_dist, ws->known, ws->known_m,
                  ws->known_m_h, ws->target, ws);
}

size_t exact_workspace_bytes(const geob_exact_workspace *ws)
{
    const geob_mesh *m = ws->mesh;
    return m->n_edges * (sizeof *ws->edge_len + sizeof *ws->head) +
           3 * m->n_faces * sizeof *ws->chart +
           m->n_verts * (1 + sizeof *ws->dist + sizeof *ws->opened) +
           ws->cap_win * sizeof *ws->win + ws->cap_heap * sizeof *ws->heap +
           ws->cap_over * sizeof *ws->over +
           ws->cap_piece * (2 * sizeof *ws->piece + sizeof *ws->piece_of);
}

/* ---- pool and heap ----------------------------------------------------------------- */

/* Room for `more` windows beyond those in use, so that taking them moves nothing. */
static geob_status reserve_windows(geob_exact_workspace *ws, size_t more)
{
    if (ws->n_win + more <= ws->cap_win)
        return GEOB_OK;
    /* grown by half: the pool is most of the memory, doubling would waste a third */
    size_t cap = ws->cap_win ? ws->cap_win + ws->cap_win / 2 : 4096;
    while (cap < ws->n_win + more)
        cap += cap / 2;
    if (cap > (size_t)EXACT_NIL)
        cap = EXACT_NIL;
    if (ws->n_win + more > cap)
        return GEOB_ELIMIT;
    if (!geob_resize(&ws->win, cap, sizeof *ws->win))
        return GEOB_ENOMEM;
    ws->cap_win = cap;
    return GEOB_OK;
}

/* A window slot; reserve_windows() made room. */
static uint32_t take_window(geob_exact_workspace *ws)
{
    uint32_t i;
    if (ws->free_win != EXACT_NIL) {
        i = ws->free_win;
        ws->free_win = ws->win[i].next;
    } else {
        assert(ws->n_win < ws->cap_win);
        i = (uint32_t)ws->n_win++;
    }
    if (++ws->n_live > ws->peak_live)
        ws->peak_live = ws->n_live;
    return i;
}

static void give_window(geob_exact_workspace *ws, uint32_t i)
{
    ws->win[i].state = EXACT_FREE;
    ws->win[i].next = ws->free_win;
    ws->free_win = i;
    ws->n_live--;
}

static geob_status heap_push(geob_exact_workspace *ws, double key, uint32_t id, uint32_t is_vertex)
{
    if (ws->heap_size == ws->cap_heap) {
        size_t cap = ws->cap_heap ? 2 * ws->cap_heap : 4096;
        if (!geob_resize(&ws->heap, cap, sizeof *ws->heap))
            return GEOB_ENOMEM;
        ws->cap_heap = cap;
    }
    exact_heap_entry e = {key, id, is_vertex};
    size_t i = ws->heap_size++;
    while (i > 0) {
        size_t parent = (i - 1) / 2;
        if (ws->heap[parent].key <= key)
            break;
        ws->heap[i] = ws->heap[parent];
        i = parent;
    }
    ws->heap[i] = e;
    if (ws->heap_size > ws->peak_heap)
        ws->peak_heap = ws->heap_size;
    return GEOB_OK;
}

static exact_heap_entry heap_pop(geob_exact_workspace *ws)
{
    exact_heap_entry top = ws->heap[0];
    exact_heap_entry last = ws->heap[--ws->heap_size];
    size_t n = ws->heap_size, i = 0;
    if (n == 0)
        return top;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && ws->heap[c + 1].key < ws->heap[c].key)
            c++;
        if (ws->heap[c].key >= last.key)
            break;
        ws->heap[i] = ws->heap[c];
        i = c;
    }
    ws->heap[i] = last;
    return top;
}

/* Scratch for an insertion that overlaps n_over windows. */
static geob_status reserve_scratch(geob_exact_workspace *ws, size_t n_over, size_t n_piece)
{
    if (n_over > ws->cap_over) {
        size_t cap = 2 * n_over + 16;
        if (!geob_resize(&ws->over, cap, sizeof *ws->over))
            return GEOB_ENOMEM;
        ws->cap_over = cap;
    }
    if (n_piece > ws->cap_piece) {
        size_t cap = 2 * n_piece + 32;
        if (!geob_resize(&ws->piece, cap, 2 * sizeof *ws->piece) ||
            !geob_resize(&ws->piece_of, cap, sizeof *ws->piece_of))
            return GEOB_ENOMEM;
        ws->cap_piece = cap;
    }
    return GEOB_OK;
}

/* ---- vertices ------------------------------------------------------------------------ */

/* A window reaching vertex v with distance d: lower its value, and queue it to open if
 * paths may bend there. */
static geob_status reach_vertex(geob_exact_workspace *ws, geob_id v, double d)
{
    if (!(d < ws->dist[v]))
        return GEOB_OK;
    ws->dist[v] = d;
    geob_status st;
    if (ws->is_source[v] && d < ws->opened[v] * (1 - EXACT_TIE) && (st = heap_push(ws, d, v, 1)))
        return st;
    /* its twins (duplicates, a zero-length edge away) are where it is: when every face
     * round a twin is degenerate, no window would reach it */
    const geob_mesh *mesh = ws->mesh;
    for (size_t i = mesh->nbr_start[v]; i < mesh->nbr_start[v + 1]; i++)
        if (mesh_nbr_length(mesh, v, i) == 0 && (st = reach_vertex(ws, mesh->nbr[i], d)))
            return st;
    return GEOB_OK;
}

/* ---- insertion: the lower envelope of an edge ---------------------------------------- */

/* Least distance w carries on [b0, b1]: the heap key. */
static double window_key(const exact_window *w)
{
    double x = w->sx < w->b0 ? w->b0 : w->sx > w->b1 ? w->b1 : w->sx;
    return exact_window_dist(w, x);
}

/* Clip w to where it is not longer than a straight run along its edge from either end
 * vertex (both real paths): D(x) - x never increases and D(x) + x never decreases, so
 * each clip cuts one end. False if nothing is left. The roots take k^2 - sx^2 as
 * (k - sx) (k + sx): for an image a hair from the edge's line beyond an end (a needle's
 * far end) k and sx agree to a hair, and the squares' rounding would move the cut by
 * 1e-6 of the edge, taking the rays that fan past the near end. */
static bool clip_by_ends(const geob_exact_workspace *ws, exact_window *w, double len)
{
    const geob_mesh *mesh = ws->mesh;
    double d0 = ws->dist[mesh->edge_verts[2 * w->edge]];
    double d1 = ws->dist[mesh->edge_verts[2 * w->edge + 1]];
    if (d0 < INFINITY) {
        double limit = d0 * (1 + EXACT_TIE); /* keep where D(x) - x <= limit */
        if (exact_window_dist(w, w->b1) - w->b1 > limit)
            return false;
        if (exact_window_dist(w, w->b0) - w->b0 > limit) {
            /* sqrt((x - sx)^2 + sy^2) = x + k */
            double k = limit - w->sigma;
            double x = ((w->sx - k) * (w->sx + k) + w->sy * w->sy) / (2 * (w->sx + k));
            if (x >= w->b0 && x <= w->b1) /* else rounding: keeping more stays exact */
                w->b0 = x;
        }
    }
    if (d1 < INFINITY) {
        double limit = (d1 + len) * (1 + EXACT_TIE); /* keep where D(x) + x <= limit */
        if (exact_window_dist(w, w->b0) + w->b0 > limit)
            return false;
        if (exact_window_dist(w, w->b1) + w->b1 > limit) {
            /* sqrt((x - sx)^2 + sy^2) = k - x */
            double k = limit - w->sigma;
            double x = ((k - w->sx) * (k + w->sx) - w->sy * w->sy) / (2 * (k - w->sx));
            if (x >= w->b0 && x <= w->b1)
                w->b1 = x;
        }
    }
    return w->b1 - w->b0 > EXACT_SLIVER * len;
}

/* Points of (a, b) where p and q carry equal distances: the roots of the quadratic
 * obtained by squaring sigma_p + r_p(x) = sigma_q + r_q(x) twice (Surazhsky et al.,
 * section 3.3). Spurious roots of the squaring only add a split point. Returns how
 * many, sorted, in root[0..1]. */
static int crossings(const exact_window *p, const exact_window *q, double a, double b, double *root)
{
    /* origin at p's image: the coefficients come from the differences of the images,
     * which keep their precision where the images are a hair apart (the ends of a
     * needle) and coordinates from an origin farther off would cancel */
    double qx = q->sx - p->sx, ds = q->sigma - p->sigma;
    double lin = 2 * qx;
    double con = (p->sy - q->sy) * (p->sy + q->sy) - qx * qx - ds * ds;
    double t[2];
    int n = 0;
    if (ds == 0) {
        if (lin != 0)
            t[n++] = -con / lin;
    } else {
        double ds2 = ds * ds;
        double qa = lin * lin - 4 * ds2;
        double qb = 2 * lin * con + 8 * ds2 * qx;
        double qc = con * con - 4 * ds2 * (qx * qx + q->sy * q->sy);
        if (fabs(qa) <= 1e-14 * (lin * lin + 4 * ds2)) {
            if (qb != 0)
                t[n++] = -qc / qb;
        } else {
            double disc = qb * qb - 4 * qa * qc;
            if (disc >= 0) {
                double r = -0.5 * (qb + copysign(sqrt(disc), qb));
                t[n++] = r / qa;
                if (r != 0)
                    t[n++] = qc / r;
            } else {
                /* no real root, or a double one that rounding pushed below zero: two
                 * images a hair apart with sigmas a hair apart (the ends of a needle)
                 * cross there, where disc cancels to nothing. An extra split point
                 * costs nothing; a missed crossing gives the loser the whole overlap. */
                t[n++] = -qb / (2 * qa);
            }
        }
    }
    int m = 0;
    for (int i = 0; i < n; i++)
        if (p->sx + t[i] > a && p->sx + t[i] < b)
            root[m++] = p->sx + t[i];
    if (m == 2 && root[0] > root[1]) {
        double s = root[0];
        root[0] = root[1];
        root[1] = s;
    }
    return m;
}

/* Append [a, b] to the pieces of the newcomer, joining it to the last one when they
 * meet or the gap between them is a sliver (the newcomer is valid across it: it covered
 * the whole overlap). */
static void add_piece(geob_exact_workspace *ws, size_t *n, double a, double b, double sliver)
{
    if (!(b > a))
        return;
    if (*n > 0 && a - ws->piece[2 * (*n - 1) + 1] <= sliver) {
        ws->piece[2 * (*n - 1) + 1] = b;
        return;
    }
    ws->piece[2 * *n] = a;
    ws->piece[2 * *n + 1] = b;
    (*n)++;
}

/* Where the newcomer w beats the window o on [a, b], appended to the pieces. */
static void pieces_won(geob_exact_workspace *ws, const exact_window *w, const exact_window *o,
                       double a, double b, size_t *n, double sliver)
{
    double cut[4];
    int n_cut = 0;
    cut[n_cut++] = a;
    double root[2];
    int n_root = crossings(w, o, a, b, root);
    for (int i = 0; i < n_root; i++)
        cut[n_cut++] = root[i];
    cut[n_cut++] = b;
    for (int i = 0; i + 1 < n_cut; i++) {
        /* between crossings one window is shorter all along: the newcomer takes the
         * piece where it is shorter by the margin in the middle; or, the middle being
         * where the two come closest, where it is no longer there nor at either end and
         * shorter by the margin at one of them */
        double mid = 0.5 * (cut[i] + cut[i + 1]);
        double dw = exact_window_dist(w, mid), dout = exact_window_dist(o, mid);
        bool wins = dw < dout * (1 - EXACT_TIE);
        if (!wins && dw <= dout) {
            double w0 = exact_window_dist(w, cut[i]), o0 = exact_window_dist(o, cut[i]);
            double w1 = exact_window_dist(w, cut[i + 1]), o1 = exact_window_dist(o, cut[i + 1]);
            wins = w0 <= o0 * (1 + EXACT_TIE) && w1 <= o1 * (1 + EXACT_TIE) &&
                   (w0 < o0 * (1 - EXACT_TIE) || w1 < o1 * (1 - EXACT_TIE));
        }
        if (wins)
            add_piece(ws, n, cut[i], cut[i + 1], sliver);
    }
}

/* Whether two neighbours on an edge carry one field and may be one window: both
 * waiting, at least one of them new, touching, from one face with one image and
 * sigma. Splitting a window at a vertex (section 3.2) gives two children that meet
 * again beyond a flat vertex, and without joining them planar regions would split
 * every window at every vertex it passes (151 windows a vertex on a 50K grid). Beyond
 * a vertex with any curvature the two images differ by far more than the tolerance. */
static bool same_image(const exact_window *a, const exact_window *b, double sliver)
{
    if (a->state == EXACT_DONE || b->state == EXACT_DONE ||
        (a->state != EXACT_FRESH && b->state != EXACT_FRESH))
        return false;
    double tol = 1e-13 * (fabs(a->sx) + a->sy + a->sigma) + 1e-3 * sliver;
    return a->face == b->face && a->sigma == b->sigma && b->b0 - a->b1 <= sliver &&
           fabs(a->sx - b->sx) <= tol && fabs(a->sy - b->sy) <= tol;
}

/* The newcomer w's pieces among the n_over windows it overlaps (ws->over): the gaps
 * between them, and where it wins; pieces no wider than a sliver are dropped. Returns
 * how many, in ws->piece. */
static size_t newcomer_pieces(geob_exact_workspace *ws, const exact_window *w, size_t n_over,
                              double sliver)
{
    size_t n_won = 0;
    double pos = w->b0;
    for (size_t i = 0; i < n_over; i++) {
        const exact_window *o = &ws->win[ws->over[i]];
        double a = fmax(o->b0, w->b0), b = fmin(o->b1, w->b1);
        if (a > pos)
            add_piece(ws, &n_won, pos, a, sliver);
        if (b > a)
            pieces_won(ws, w, o, a, b, &n_won, sliver);
        pos = fmax(pos, b);
    }
    if (pos < w->b1)
        add_piece(ws, &n_won, pos, w->b1, sliver);
    size_t n_keep = 0;
    for (size_t i = 0; i < n_won; i++)
        if (ws->piece[2 * i + 1] - ws->piece[2 * i] > sliver) {
            ws->piece[2 * n_keep] = ws->piece[2 * i];
            ws->piece[2 * n_keep + 1] = ws->piece[2 * i + 1];
            n_keep++;
        }
    return n_keep;
}

/* What each overlapped window keeps outside the n_won pieces of the newcomer, sorted as
 * the old windows are: intervals after the pieces in ws->piece, with their windows in
 * ws->piece_of after the pieces'. Returns how many. */
static size_t old_remainders(geob_exact_workspace *ws, size_t n_over, size_t n_won, double sliver)
{
    double *rem = ws->piece + 2 * n_won;
    uint32_t *rem_of = ws->piece_of + n_won;
    size_t n_rem = 0, k0 = 0;
    for (size_t i = 0; i < n_over; i++) {
        const exact_window *o = &ws->win[ws->over[i]];
        double a = o->b0;
        while (k0 < n_won && ws->piece[2 * k0 + 1] <= o->b0)
            k0++;
        for (size_t k = k0; k < n_won && ws->piece[2 * k] < o->b1; k++) {
            if (ws->piece[2 * k] - a > sliver) {
                rem[2 * n_rem] = a;
                rem[2 * n_rem + 1] = ws->piece[2 * k];
                rem_of[n_rem++] = ws->over[i];
            }
            a = fmax(a, ws->piece[2 * k + 1]);
        }
        if (o->b1 - a > sliver) {
            rem[2 * n_rem] = a;
            rem[2 * n_rem + 1] = o->b1;
            rem_of[n_rem++] = ws->over[i];
        }
    }
    return n_rem;
}

/* Edge e's list from pred to succ rebuilt: the old windows that keep nothing go (a
 * queued one when the heap gives it back), then the newcomer's pieces and the
 * remainders in order; new windows are FRESH until pushed. Slots reserved. */
static void relink(geob_exact_workspace *ws, geob_id e, const exact_window *w, uint32_t pred,
                   uint32_t succ, size_t n_over, size_t n_won, size_t n_rem)
{
    const double *rem = ws->piece + 2 * n_won;
    const uint32_t *rem_of = ws->piece_of + n_won;
    for (size_t i = 0, r = 0; i < n_over; i++) {
        uint32_t o = ws->over[i];
        bool kept = false;
        for (; r < n_rem && rem_of[r] == o; r++)
            kept = true; /* remainders come grouped, in the order of the old windows */
        if (kept)
            continue;
        if (ws->win[o].state == EXACT_QUEUED)
            ws->win[o].state = EXACT_DEAD;
        else
            give_window(ws, o);
    }
    uint32_t last = pred, prev_of = EXACT_NIL;
    size_t iw = 0, ir = 0;
    while (iw < n_won || ir < n_rem) {
        bool take_new = ir == n_rem || (iw < n_won && ws->piece[2 * iw] < rem[2 * ir]);
        uint32_t slot;
        if (take_new) {
            slot = take_window(ws);
            ws->win[slot] = *w;
            ws->win[slot].state = EXACT_FRESH;
            ws->win[slot].b0 = ws->piece[2 * iw];
            ws->win[slot].b1 = ws->piece[2 * iw + 1];
            iw++;
        } else {
            uint32_t o = rem_of[ir];
            if (o != prev_of) {
                slot = o; /* its first piece keeps its slot (and its heap entry) */
            } else {
                slot = take_window(ws);
                ws->win[slot] = ws->win[o];
                if (ws->win[slot].state == EXACT_QUEUED)
                    ws->win[slot].state = EXACT_FRESH; /* a queued clone needs its entry */
            }
            prev_of = o;
            ws->win[slot].b0 = rem[2 * ir];
            ws->win[slot].b1 = rem[2 * ir + 1];
            ir++;
        }
        if (last == EXACT_NIL)
            ws->head[e] = slot;
        else
            ws->win[last].next = slot;
        last = slot;
    }
    if (last == EXACT_NIL)
        ws->head[e] = succ;
    else
        ws->win[last].next = succ;
}

/* From pred (or the head) to past `end`, where the fresh windows of an insertion lie:
 * neighbours from one image joined (see same_image), then what is fresh queued. */
static geob_status join_and_queue(geob_exact_workspace *ws, geob_id e, uint32_t pred, double end,
                                  double sliver)
{
    geob_status st;
    uint32_t before = pred, a = pred != EXACT_NIL ? pred : ws->head[e];
    while (a != EXACT_NIL) {
        if (a != pred && ws->win[a].state != EXACT_FRESH && ws->win[a].b0 >= end)
            break; /* past the pieces: nothing fresh beyond */
        uint32_t b = ws->win[a].next;
        if (b != EXACT_NIL && same_image(&ws->win[a], &ws->win[b], sliver)) {
            uint32_t keep = ws->win[a].state == EXACT_FRESH ? a : b, gone = keep == a ? b : a;
            if (keep == a)
                ws->win[a].b1 = ws->win[b].b1;
            else
                ws->win[b].b0 = ws->win[a].b0;
            uint32_t after = ws->win[b].next;
            if (keep == a) {
                ws->win[a].next = after;
            } else {
                if (a == pred) { /* pred's own predecessor: walk to it (rare) */
                    before = EXACT_NIL;
                    for (uint32_t c = ws->head[e]; c != a; c = ws->win[c].next)
                        before = c;
                    pred = b;
                }
                if (before == EXACT_NIL)
                    ws->head[e] = b;
                else
                    ws->win[before].next = b;
            }
            if (ws->win[gone].state == EXACT_FRESH)
                give_window(ws, gone);
            else
                ws->win[gone].state = EXACT_DEAD; /* queued: the heap gives it back */
            if (keep == b)
                a = b;
            continue; /* a may join its new neighbour too */
        }
        if (ws->win[a].state == EXACT_FRESH) {
            ws->win[a].state = EXACT_QUEUED;
            if ((st = heap_push(ws, window_key(&ws->win[a]), a, 0)))
                return st;
        }
        before = a;
        a = b;
    }
    return GEOB_OK;
}

/* Insert a window into its edge's envelope (the newcomer keeps where it is shorter, the
 * windows it overlaps lose those parts), queue what it keeps, and give its end vertices
 * their values. */
static geob_status insert_window(geob_exact_workspace *ws, exact_window w)
{
    const geob_mesh *mesh = ws->mesh;
    geob_status st;
    geob_id e = w.edge;
    double len = ws->edge_len[e];
    double sliver = EXACT_SLIVER * len;
    if (!clip_by_ends(ws, &w, len))
        return GEOB_OK;

    /* the windows it overlaps: consecutive in the sorted list */
    uint32_t pred = EXACT_NIL, cur = ws->head[e];
    while (cur != EXACT_NIL && ws->win[cur].b1 <= w.b0) {
        pred = cur;
        cur = ws->win[cur].next;
    }
    size_t n_over = 0;
    for (uint32_t c = cur; c != EXACT_NIL && ws->win[c].b0 < w.b1; c = ws->win[c].next)
        n_over++;
    size_t max_won = 3 * n_over + 2;
    if ((st = reserve_scratch(ws, n_over, max_won + n_over + max_won)))
        return st;
    n_over = 0;
    while (cur != EXACT_NIL && ws->win[cur].b0 < w.b1) {
        ws->over[n_over++] = cur;
        cur = ws->win[cur].next;
    }
    uint32_t succ = cur;

    /* the end vertices, from where the newcomer holds rays whether or not it wins there:
     * a piece it wins next to a vertex may be a sliver, dropped, while the window beside
     * it ends a hair short of the vertex (the rays past a flat rim vertex); and to the
     * vertex from the window's end along the edge, a path, where its own distance there
     * would extrapolate past the rays it holds */
    if (w.b0 <= EXACT_REACH * len &&
        (st = reach_vertex(ws, mesh->edge_verts[2 * e], exact_window_dist(&w, w.b0) + w.b0)))
        return st;
    if (w.b1 >= (1 - EXACT_REACH) * len &&
        (st = reach_vertex(ws, mesh->edge_verts[2 * e + 1],
                           exact_window_dist(&w, w.b1) + (len - w.b1))))
        return st;

    size_t n_won = newcomer_pieces(ws, &w, n_over, sliver);
    if (n_won == 0)
        return GEOB_OK;
    size_t n_rem = old_remainders(ws, n_over, n_won, sliver);
    if ((st = reserve_windows(ws, n_won + n_rem)))
        return st;
    relink(ws, e, &w, pred, succ, n_over, n_won, n_rem);
    if ((st = join_and_queue(ws, e, pred, w.b1, sliver)))
        return st;
    ws->n_created += n_won;
    return GEOB_OK;
}

/* ---- propagation ----------------------------------------------------------------------- */

typedef struct point2 {
    double x, y;
} point2;

static double cross2(point2 a, point2 b)
{
    return a.x * b.y - a.y * b.x;
}

/* Children crossing at once inside each other (fan_at_once): a chain of needles and
 * slivers past one point. */
#define EXACT_FAN_DEPTH 8

static geob_status fan_at_once(geob_exact_workspace *ws, exact_window w);

/* The child of window w (on edge e, image I) in face f across e, on f's edge ec: the
 * rays through [lo, hi] of e, where C is where the ray through the third vertex passes
 * (lo or hi equal to xc then maps to C itself); or, for an image on e itself (`whole`),
 * all of ec, which that point sees across f whatever f's shape (no ray to intersect:
 * where f is flat too, the intersections would be 0 / 0). pos[] are the 2D positions of
 * f's corners in e's chart. */
static geob_status make_child(geob_exact_workspace *ws, const exact_window *w, geob_id f,
                              geob_id ec, const point2 *pos, const geob_id *corner, double lo,
                              double hi, int lo_at_c, int hi_at_c, bool whole)
{
    const geob_mesh *mesh = ws->mesh;
    double len = ws->edge_len[ec];
    if (!(len > 0))
        return GEOB_OK;
    geob_id p = mesh->edge_verts[2 * ec], q = mesh->edge_verts[2 * ec + 1];
    int ip = mesh_slot_of(corner, p);
    int iq = mesh_slot_of(corner, q);
    int it = 3 - ip - iq; /* f's corner off ec */
    point2 P = pos[ip], Q = pos[iq];
    double ux = Q.x - P.x, uy = Q.y - P.y;
    double l2 = sqrt(ux * ux + uy * uy);
    if (!(l2 > 0))
        return GEOB_OK;
    point2 u = {ux / l2, uy / l2};
    point2 I = {w->sx, w->sy};
    /* y of ec's chart towards f's third corner; the image's side where f is degenerate */
    double side = cross2(u, (point2){pos[it].x - P.x, pos[it].y - P.y});
    if (!(fabs(side) > EXACT_FLAT * l2))
        side = cross2(u, (point2){I.x - P.x, I.y - P.y});
    double sgn = side < 0 ? -1.0 : 1.0;
    point2 rel = {I.x - P.x, I.y - P.y};
    double ix = u.x * rel.x + u.y * rel.y;
    double iy = fabs(cross2(u, rel)); /* >= 0 but where a grazing ray rounds across */
    double hit[2];
    double ends[2] = {lo, hi};
    int at_c[2] = {lo_at_c, hi_at_c};
    double xc = corner[2] == p ? 0.0 : len; /* C's position on ec, if C is an end of it */
    for (int k = 0; k < 2; k++) {
        if (whole) {
            hit[k] = k ? len : 0.0;
            continue;
        }
        if (at_c[k]) {
            hit[k] = xc;
            continue;
        }
        point2 xb = {ends[k] - P.x, -P.y}; /* the point of e, relative to P */
        double bx = u.x * xb.x + u.y * xb.y;
        double by = sgn * cross2(u, xb);
        double drop = iy - by;
        hit[k] = drop > 0 ? ix + (bx - ix) * iy / drop : bx;
    }
    double b0 = fmin(hit[0], hit[1]), b1 = fmax(hit[0], hit[1]);
    b0 = fmax(b0, 0.0);
    b1 = fmin(b1, len);
    if (!(b1 - b0 > EXACT_SLIVER * len))
        return GEOB_OK;
    exact_window c = {.b0 = b0,
                      .b1 = b1,
                      .sx = ix,
                      .sy = iy,
                      .sigma = w->sigma,
                      .edge = ec,
                      .face = f,
                      .state = EXACT_QUEUED};
    geob_status st = insert_window(ws, c);
    /* over a point of the child, or a hair beyond its end (a needle's end a hair past
     * the edge's end vertex, seed 9909): an image that close to the edge's line is not
     * propagated when the heap gives it back, so without the fan its rays were lost */
    double near = EXACT_NEAR_EDGE * len, hair = EXACT_FLAT * len;
    if (st || whole || !(iy <= near) || ix < b0 - hair || ix > b1 + hair)
        return st; /* a whole child comes from a point that spread_on spreads itself */
    return fan_at_once(ws, c);
}

/* Face f across edge e, in e's chart: its corners v0 (0, 0), v1 (len, 0) and the third
 * at (cx, -h), and its edges from v0 and from v1 to the third corner. */
typedef struct face_across {
    geob_id corner[3];
    point2 pos[3];
    geob_id e_v0, e_v1;
    exact_chart ch;
} face_across;

static face_across across(const geob_exact_workspace *ws, geob_id e, geob_id f)
{
    const geob_mesh *mesh = ws->mesh;
    int k = mesh_edge_slot(mesh, f, e);
    const geob_id *fv = mesh->faces + 3 * (size_t)f;
    const geob_id *fe = mesh->face_edges + 3 * (size_t)f;
    geob_id v0 = mesh->edge_verts[2 * e];
    bool v0_first = fv[k] == v0;
    face_across a = {.corner = {v0, mesh->edge_verts[2 * e + 1], fv[(k + 2) % 3]},
                     .ch = ws->chart[3 * (size_t)f + (size_t)k],
                     .e_v0 = fe[v0_first ? (k + 2) % 3 : (k + 1) % 3],
                     .e_v1 = fe[v0_first ? (k + 1) % 3 : (k + 2) % 3]};
    a.pos[0] = (point2){0, 0};
    a.pos[1] = (point2){ws->edge_len[e], 0};
    a.pos[2] = (point2){a.ch.cx, -a.ch.h};
    return a;
}

/* Edges a point source crosses at once, each holding the point (a chain of zero-area
 * caps and slivers): a bound on its work, never met in the property bench
 * (bench_exact_props). */
#define EXACT_SPREAD_EDGES 64

/* The edges a spread from one point has crossed. */
typedef struct spread_trail {
    geob_id edge[EXACT_SPREAD_EDGES];
    size_t n;
} spread_trail;

/* Where the point (x, y) of e's chart lies in the chart of the edge ec of face f across
 * e: its place along ec and its distance from ec's line. */
static void point_on_edge(const geob_exact_workspace *ws, const face_across *a, geob_id ec,
                          double x, double y, double *along, double *off)
{
    const geob_mesh *mesh = ws->mesh;
    geob_id p = mesh->edge_verts[2 * ec], q = mesh->edge_verts[2 * ec + 1];
    point2 P = a->pos[mesh_slot_of(a->corner, p)];
    point2 Q = a->pos[mesh_slot_of(a->corner, q)];
    double lx = Q.x - P.x, ly = Q.y - P.y, l = sqrt(lx * lx + ly * ly);
    point2 u = {lx / l, ly / l}, rel = {x - P.x, y - P.y};
    *along = u.x * rel.x + u.y * rel.y;
    *off = fabs(cross2(u, rel));
}

static geob_status propagate(geob_exact_workspace *ws, exact_window w);

/* The window over all of edge e, queued, from a pseudo-source at (x, y) of its chart. */
static exact_window whole_edge_window(const geob_exact_workspace *ws, geob_id e, geob_id f,
                                      double x, double y, double sigma)
{
    return (exact_window){.b0 = 0,
                          .b1 = ws->edge_len[e],
                          .sx = x,
                          .sy = y,
                          .sigma = sigma,
                          .edge = e,
                          .face = f,
                          .state = EXACT_QUEUED};
}

/* The window over all of edge e from a pseudo-source at (x, y) of its chart a hair's
 * breadth from it, inside face f (a vertex of f within EXACT_NEAR_EDGE of e, as
 * open_vertex finds them), crossing e at once: it sees e's far side only through e,
 * and a spread from it as from a point on e would reach points of the edges beyond
 * that no straight line through e does (seed 9776: a needle's end 1.2e-8 off e, twin of
 * the source, gave its other end's neighbour a value 1e-12 short). */
static geob_status cross_at_once(geob_exact_workspace *ws, geob_id e, geob_id f, double x, double y,
                                 double sigma)
{
    exact_window w = whole_edge_window(ws, e, f, x, y, sigma);
    geob_status st = insert_window(ws, w);
    return st ? st : propagate(ws, w);
}

/* A pseudo-source at (x, y) of edge e's chart, on the edge or within EXACT_NEAR_EDGE of
 * it (a vertex that a zero-area face or a sliver puts on e, at distance sigma), sends
 * rays into every face across e but `from`, at every angle: one window across each of
 * the face's other two edges, as from a vertex of it. It must not wait on e's windows:
 * near the point they tie, within rounding, with the windows that pass straight over
 * it, which carry no bend there. Where the point lies on (or that close to) one of
 * those other edges too, as in a flat face or a sliver behind a cap, the rays cross
 * that edge at once in turn, and run along it. */
static geob_status spread_on(geob_exact_workspace *ws, spread_trail *trail, geob_id e, geob_id from,
                             double x, double y, double sigma)
{
    const geob_mesh *mesh = ws->mesh;
    geob_status st;
    double len = ws->edge_len[e];
    for (size_t k = 0; k < trail->n; k++)
        if (trail->edge[k] == e)
            return GEOB_OK; /* crossed already (flat faces can ring a point) */
    if (trail->n == EXACT_SPREAD_EDGES)
        return GEOB_OK;
    int depth = trail->n > 0;
    trail->edge[trail->n++] = e;
    exact_window w = {.b0 = x, .b1 = x, .sx = x, .sy = y, .sigma = sigma, .edge = e, .face = from};
    if (depth > 0) {
        /* an edge reached this way: along it too, to its ends */
        if ((st = insert_window(ws, whole_edge_window(ws, e, from, x, y, sigma))))
            return st;
    }
    size_t n_faces;
    const geob_id *faces = mesh_edge_all_faces(mesh, e, &n_faces);
    for (size_t i = 0; i < n_faces; i++) {
        geob_id f = faces[i];
        if (f == from)
            continue;
        face_across a = across(ws, e, f);
        bool flat = !(a.ch.h > EXACT_FLAT * len);
        for (int side = 0; side < 2; side++) {
            geob_id ec = side ? a.e_v1 : a.e_v0;
            double lec = ws->edge_len[ec], at = 0, off = INFINITY;
            if (lec > 0)
                point_on_edge(ws, &a, ec, x, y, &at, &off);
            double tol = EXACT_SLIVER * lec;
            if (off <= EXACT_NEAR_EDGE * lec && at >= -tol && at <= lec + tol) {
                if ((st = off > EXACT_FLAT * lec ? cross_at_once(ws, ec, f, at, off, sigma)
                                                 : spread_on(ws, trail, ec, f, at, off, sigma)))
                    return st;
            } else if (!flat &&
                       (st = make_child(ws, &w, f, ec, a.pos, a.corner, 0, 0, 0, 0, true))) {
                return st;
            }
        }
    }
    return GEOB_OK;
}

static geob_status spread_from_point(geob_exact_workspace *ws, geob_id e, geob_id from, double x,
                                     double y, double sigma)
{
    spread_trail trail = {.n = 0};
    return spread_on(ws, &trail, e, from, x, y, sigma);
}

static geob_status cross_faces(geob_exact_workspace *ws, exact_window w);

/* Propagate window w across every face of its edge but the one it came through. */
static geob_status propagate(geob_exact_workspace *ws, exact_window w)
{
    if (!(w.sy > EXACT_FLAT * ws->edge_len[w.edge]))
        return GEOB_OK; /* rays along e's line enter no face; an image on e itself is a
                           point that was spread from when it was reached (open_vertex,
                           spread_from_point) */
    return cross_faces(ws, w);
}

/* The children of w in every face of its edge but the one it came through, whatever
 * the height of its image. */
static geob_status cross_faces(geob_exact_workspace *ws, exact_window w)
{
    const geob_mesh *mesh = ws->mesh;
    geob_status st;
    geob_id e = w.edge;
    size_t n_faces;
    const geob_id *faces = mesh_edge_all_faces(mesh, e, &n_faces);
    for (size_t i = 0; i < n_faces; i++) {
        geob_id f = faces[i];
        if (f == w.face)
            continue;
        face_across a = across(ws, e, f);
        double xc = w.sx + (a.ch.cx - w.sx) * w.sy / (w.sy + a.ch.h);
        if (w.b0 < xc && (st = make_child(ws, &w, f, a.e_v0, a.pos, a.corner, w.b0, fmin(w.b1, xc),
                                          0, w.b1 > xc, false)))
            return st;
        if (w.b1 > xc && (st = make_child(ws, &w, f, a.e_v1, a.pos, a.corner, fmax(w.b0, xc), w.b1,
                                          w.b0 < xc, 0, false)))
            return st;
    }
    return GEOB_OK;
}

/* A child whose image lies on its edge or a hair's breadth from it (EXACT_NEAR_EDGE),
 * over a point of the child: its rays cross the edge through that point at every angle,
 * so its fan beyond covers a wedge although on the edge itself it may win only a sliver
 * around the point, or nothing (it ties there, within rounding, with windows passing
 * straight over the point). A needle or a sliver past a pseudo-source near an edge
 * makes such children. Like a vertex opened on an edge, it crosses at once, whole
 * (every value it gives is still a path); EXACT_SPREAD_EDGES bounds a chain of them. */
static geob_status fan_at_once(geob_exact_workspace *ws, exact_window w)
{
    if (ws->fan_depth == EXACT_FAN_DEPTH)
        return GEOB_OK;
    ws->fan_depth++;
    /* an image on the edge's line a hair beyond the child's end holds no point of it to
     * spread from: its rays still enter the faces beyond, at a grazing angle */
    bool beyond = w.sx < w.b0 || w.sx > w.b1;
    geob_status st = w.sy > EXACT_FLAT * ws->edge_len[w.edge] ? propagate(ws, w)
                     : !beyond  ? spread_from_point(ws, w.edge, w.face, w.sx, w.sy, w.sigma)
                     : w.sy > 0 ? cross_faces(ws, w)
                                : GEOB_OK;
    ws->fan_depth--;
    return st;
}

/* Open vertex v as a pseudo-source: one window across the far edge of each face. Only
 * the shadow of a saddle (directions at least pi from the arriving path on both sides)
 * can carry shortest paths, but limiting the windows to it was measured to save under
 * 2% of the windows on scans: the others lose at once to the windows already there. */
static geob_status open_vertex(geob_exact_workspace *ws, geob_id v)
{
    const geob_mesh *mesh = ws->mesh;
    geob_status st;
    double d = ws->dist[v];
    ws->opened[v] = d;
    for (size_t i = mesh->vert_face_start[v]; i < mesh->vert_face_start[v + 1]; i++) {
        geob_id f = mesh->vert_face[i];
        const geob_id *fv = mesh->faces + 3 * (size_t)f;
        int c = mesh_slot_of(fv, v);
        int k = (c + 1) % 3; /* the far edge: corners c + 1, c + 2; v is its corner k + 2 */
        geob_id e = mesh->face_edges[3 * (size_t)f + (size_t)k];
        double len = ws->edge_len[e];
        if (!(len > 0))
            continue;
        exact_chart ch = ws->chart[3 * (size_t)f + (size_t)k];
        exact_window w = {.b0 = 0,
                          .b1 = len,
                          .sx = ch.cx,
                          .sy = ch.h,
                          .sigma = d,
                          .edge = e,
                          .face = f,
                          .state = EXACT_QUEUED};
        if ((st = insert_window(ws, w)))
            return st;
        /* v on that edge or a hair's breadth from it (a zero-area cap, a sliver): its
         * rays cross at once, not only where its window wins on the edge. There it
         * ties, within rounding, with the windows that pass straight over v; past the
         * edge its fan covers a shadow that those cannot reach. */
        double near = EXACT_NEAR_EDGE * len;
        bool over = ch.cx >= 0 && ch.cx <= len;
        if (!(ch.h > near) && ch.cx >= -near && ch.cx <= len + near &&
            (st = ch.h > EXACT_FLAT * len ? propagate(ws, w)
                  : over                  ? spread_from_point(ws, e, f, ch.cx, ch.h, d)
                                          : GEOB_OK))
            return st;
    }
    return GEOB_OK;
}

/* Pops between two looks at the targets of a run that stops once they are settled. */
#define EXACT_TARGET_LOOK 64

/* The farthest of the targets, INFINITY while one is unreached. */
static double farthest_target(const geob_exact_workspace *ws, const exact_targets *t)
{
    double far = 0;
    for (size_t k = 0; k < t->n && far < INFINITY; k++)
        far = fmax(far, ws->dist[t->id[k]]);
    return far;
}

/* The continuous Dijkstra from seeds[k] opened at values[k] (>= 0, checked by the
 * callers): the single run is one seed at 0. With targets (not NULL), it stops once
 * they are all settled: nothing left to open lies nearer than the farthest of them,
 * which becomes the run's stop radius. Leaves ws->source at GEOB_NONE. */
static geob_status run_seeds(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                             size_t n_seeds, double stop_radius, const exact_targets *targets,
                             geob_exact_workspace *ws)
{
    geob_status st = GEOB_OK;
    ws->source = GEOB_NONE;
    ws->stop_radius = stop_radius;
    for (size_t v = 0; v < mesh->n_verts; v++) {
        ws->dist[v] = INFINITY;
        ws->opened[v] = INFINITY;
    }
    for (size_t e = 0; e < mesh->n_edges; e++)
        ws->head[e] = EXACT_NIL;
    ws->n_win = 0;
    ws->free_win = EXACT_NIL;
    ws->n_live = ws->peak_live = 0;
    ws->heap_size = ws->peak_heap = 0;
    ws->n_created = ws->n_propagated = 0;

    for (size_t k = 0; k < n_seeds; k++) {
        geob_id v = seeds[k];
        if (!(values[k] < ws->dist[v]))
            continue; /* a repeated seed: the least value opens it */
        ws->dist[v] = values[k];
        if ((st = heap_push(ws, values[k], v, 1)))
            return st;
    }
    for (size_t pops = 0; ws->heap_size > 0; pops++) {
        if (targets && pops % EXACT_TARGET_LOOK == 0) {
            double far = farthest_target(ws, targets);
            if (far < stop_radius)
                ws->stop_radius = stop_radius = far;
        }
        if (ws->heap[0].key > stop_radius)
            break;
        exact_heap_entry top = heap_pop(ws);
        if (top.is_vertex) {
            if (top.key == ws->dist[top.id] && ws->dist[top.id] < ws->opened[top.id] &&
                (st = open_vertex(ws, top.id)))
                return st;
            continue;
        }
        exact_window *w = &ws->win[top.id];
        if (w->state == EXACT_DEAD) {
            give_window(ws, top.id);
            continue;
        }
        w->state = EXACT_DONE;
        /* vertices reached since it was queued may show part of it useless now */
        exact_window go = *w;
        if (!clip_by_ends(ws, &go, ws->edge_len[go.edge]))
            continue;
        ws->n_propagated++;
        if ((st = propagate(ws, go)))
            return st;
    }
    return GEOB_OK;
}

geob_status exact_run(const geob_mesh *mesh, geob_id source, double stop_radius,
                      geob_exact_workspace *ws)
{
    return exact_run_to(mesh, source, NULL, stop_radius, ws);
}

geob_status exact_run_to(const geob_mesh *mesh, geob_id source, const exact_targets *targets,
                         double stop_radius, geob_exact_workspace *ws)
{
    const double zero = 0.0;
    if (targets && targets->n == 0)
        targets = NULL;
    geob_status st = run_seeds(mesh, &source, &zero, 1, stop_radius, targets, ws);
    if (!st)
        ws->source = source;
    return st;
}

/* ---- public calls ------------------------------------------------------------------------ */

geob_status exact_check_workspace(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                  const char *stage, const char *hint)
{
    if (!ws)
        return geob_fail(GEOB_EINVAL, "%s: ws is NULL; %s", stage, hint);
    if (ws->mesh != mesh)
        return geob_fail(GEOB_EMISMATCH,
                         "%s: the workspace was made for another mesh "
                         "(%zu vertices; this one has %zu)",
                         stage, ws->mesh->n_verts, mesh->n_verts);
    return GEOB_OK;
}

static geob_status check_ws(const geob_mesh *mesh, const geob_exact_workspace *ws)
{
    return exact_check_workspace(mesh, ws, "exact", "make one with geob_exact_workspace_create()");
}

static geob_status vertex_counts(const geob_mesh *mesh, geob_exact_workspace *ws);

/* The message of a failed run, on the thread that entered the library. */
static geob_status run_failed(geob_status st, const geob_exact_workspace *ws, geob_id source)
{
    char from[48] = "";
    if (source != GEOB_NONE)
        snprintf(from, sizeof from, " from vertex %u", source);
    if (st == GEOB_ELIMIT)
        return geob_fail(st, "exact: the run%s needs more than %u windows", from, EXACT_NIL - 1);
    return geob_fail(st, "exact: no memory for the run%s (%zu windows of %zu bytes held)", from,
                     ws->cap_win, sizeof *ws->win);
}

geob_status exact_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                             size_t n_seeds, double stop_radius, geob_exact_workspace *ws)
{
    geob_status st;
    if (!mesh || !ws || (n_seeds && (!seeds || !values)))
        return geob_fail(GEOB_EINVAL, "exact seeded run: %s is NULL",
                         !mesh    ? "mesh"
                         : !ws    ? "ws"
                         : !seeds ? "seeds"
                                  : "values");
    if ((st = mesh_require_valid(mesh, "exact seeded run")) || (st = check_ws(mesh, ws)))
        return st;
    if (n_seeds == 0)
        return geob_fail(GEOB_EINVAL, "exact seeded run: no seeds");
    if (!(stop_radius > 0))
        return geob_fail(GEOB_EINVAL,
                         "exact seeded run: stop_radius = %g, must be > 0 "
                         "(INFINITY for none)",
                         stop_radius);
    for (size_t k = 0; k < n_seeds; k++) {
        if (seeds[k] >= mesh->n_verts)
            return geob_fail(GEOB_EINVAL, "exact seeded run: seed %zu is vertex %u of %zu", k,
                             seeds[k], mesh->n_verts);
        if (!(values[k] >= 0) || !isfinite(values[k]))
            return geob_fail(GEOB_EINVAL,
                             "exact seeded run: seed %zu (vertex %u) has value "
                             "%g, must be finite and >= 0",
                             k, seeds[k], values[k]);
    }
    ws->source = GEOB_NONE;
    if ((st = run_seeds(mesh, seeds, values, n_seeds, stop_radius, NULL, ws)))
        return run_failed(st, ws, GEOB_NONE);
    /* no path tracing from a seeded run (ws->source stays GEOB_NONE), so the values
     * beyond the radius, which are not final, can be cleared in place */
    for (size_t v = 0; v < mesh->n_verts; v++)
        if (!(ws->dist[v] <= stop_radius))
            ws->dist[v] = INFINITY;
    return GEOB_OK;
}

/* One row of output from the last run. */
static void fill_dist(const geob_exact_workspace *ws, size_t n, double *dist)
{
    for (size_t v = 0; v < n; v++)
        dist[v] = exact_reached(ws, (geob_id)v) ? ws->dist[v] : INFINITY;
}

geob_status geob_exact_distance(const geob_mesh *mesh, geob_id source,
                                const geob_exact_options *options, geob_exact_workspace *ws,
                                double *dist, uint32_t *n_edges, uint32_t *n_rim)
{
    geob_exact_options o;
    geob_status st;
    if (!mesh || !dist)
        return geob_fail(GEOB_EINVAL, "geob_exact_distance: %s is NULL", mesh ? "dist" : "mesh");
    if ((st = take_options(options, &o)) || (st = mesh_require_valid(mesh, "exact")) ||
        (st = check_ws(mesh, ws)))
        return st;
    if (source >= mesh->n_verts)
        return geob_fail(GEOB_EINVAL, "exact: source vertex %u of %zu", source, mesh->n_verts);
    if ((st = exact_run(mesh, source, o.stop_radius, ws)))
        return run_failed(st, ws, source);
    fill_dist(ws, mesh->n_verts, dist);
    if (!n_edges && !n_rim)
        return GEOB_OK;
    if ((st = vertex_counts(mesh, ws)))
        return st;
    for (size_t v = 0; v < mesh->n_verts; v++) {
        bool reached = dist[v] < INFINITY;
        if (n_edges)
            n_edges[v] = reached ? ws->known_m[v] : 0;
        if (n_rim)
            n_rim[v] = reached ? ws->known_m_h[v] : 0;
    }
    return GEOB_OK;
}

/* Move the windows of each edge next to each other, in edge order, so that tracing
 * (which scans an edge's windows at every step) reads memory in order instead of
 * chasing the list through the pool: per-vertex counts got about twice as fast (spot,
 * bunny). Drops free and dead slots and the spent heap; the run's lists stay valid.
 * Skipped (nothing changes) if the index cannot be allocated. */
static void compact_windows(geob_exact_workspace *ws)
{
    const geob_mesh *mesh = ws->mesh;
    if (ws->cap_target < ws->cap_win) {
        uint32_t *t = geob_realloc_array(ws->target, ws->cap_win, sizeof *t);
        if (!t)
            return;
        ws->target = t;
        ws->cap_target = ws->cap_win;
    }
    uint32_t *target = ws->target;
    for (size_t i = 0; i < ws->n_win; i++)
        target[i] = EXACT_NIL;
    uint32_t k = 0;
    for (size_t e = 0; e < mesh->n_edges; e++) {
        uint32_t first = k;
        for (uint32_t w = ws->head[e]; w != EXACT_NIL; w = ws->win[w].next)
            target[w] = k++;
        ws->head[e] = k > first ? first : EXACT_NIL;
    }
    /* each swap puts one window in its place for good */
    for (size_t i = 0; i < ws->n_win; i++)
        while (target[i] != EXACT_NIL && target[i] != i) {
            uint32_t j = target[i];
            exact_window w = ws->win[i];
            ws->win[i] = ws->win[j];
            ws->win[j] = w;
            target[i] = target[j];
            target[j] = j;
        }
    for (uint32_t i = 0; i < k; i++)
        ws->win[i].next = i + 1 < k && ws->win[i + 1].edge == ws->win[i].edge ? i + 1 : EXACT_NIL;
    ws->n_win = k;
    ws->n_live = k;
    ws->free_win = EXACT_NIL;
    ws->heap_size = 0;
}

/* The counts of the paths to targets (NULL: every reached vertex) into ws->known_m,
 * known_m_h, with ws->known set where they are. Vertices go in order of distance, and
 * a trace stops at the first vertex it reaches whose counts are known (the rest of its
 * path is that vertex's): on scans, where paths bend at saddles every few faces, this
 * is several times cheaper than tracing each path. */
static geob_status counts_of(const geob_mesh *mesh, geob_exact_workspace *ws,
                             const geob_id *targets, size_t n_targets)
{
    size_t n = mesh->n_verts;
    if (!ws->by_dist) {
        ws->by_dist = geob_alloc_array(n + 1, sizeof *ws->by_dist);
        ws->known = geob_alloc_array(n + 1, 1);
        ws->known_m = geob_alloc_array(n + 1, sizeof *ws->known_m);
        ws->known_m_h = geob_alloc_array(n + 1, sizeof *ws->known_m_h);
        if (!ws->by_dist || !ws->known || !ws->known_m || !ws->known_m_h) {
            GEOB_FREE_ALL(ws->by_dist, ws->known, ws->known_m, ws->known_m_h);
            ws->by_dist = NULL;
            ws->known = NULL;
            ws->known_m = ws->known_m_h = NULL;
            return geob_fail(GEOB_ENOMEM, "exact: no memory for the path counts of %zu vertices",
                             n);
        }
    }
    /* compaction costs a pass over the windows: worth it for many traces only */
    if (!targets || n_targets >= n / EXACT_COMPACT_SHARE)
        compact_windows(ws);
    size_t n_reached = 0;
    memset(ws->known, 0, n);
    for (size_t i = 0; i < (targets ? n_targets : n); i++) {
        geob_id v = targets ? targets[i] : (geob_id)i;
        if (exact_reached(ws, v))
            ws->by_dist[n_reached++] = (geob_ranked){ws->dist[v], v};
    }
    geob_sort_ranked(ws->by_dist, n_reached, false);
    for (size_t i = 0; i < n_reached; i++) {
        geob_id v = ws->by_dist[i].id;
        if (ws->known[v])
            continue; /* a repeated target */
        exact_sink sink = {.known = ws->known, .known_m = ws->known_m, .known_m_h = ws->known_m_h};
        geob_status st = exact_trace(mesh, ws, v, &sink);
        if (st)
            return geob_fail(st,
                             "exact: the path from vertex %u back to source %u did not "
                             "arrive",
                             v, ws->source);
        ws->known_m[v] = sink.n_edges;
        ws->known_m_h[v] = sink.n_rim;
        ws->known[v] = 1;
    }
    return GEOB_OK;
}

static geob_status vertex_counts(const geob_mesh *mesh, geob_exact_workspace *ws)
{
    return counts_of(mesh, ws, NULL, 0);
}

geob_status exact_vertex_counts(const geob_mesh *mesh, geob_exact_workspace *ws,
                                const geob_id *targets, size_t n_targets)
{
    if (ws->source == GEOB_NONE)
        return geob_fail(GEOB_EINVAL, "exact: the workspace holds no single-source run");
    if (targets && n_targets > mesh->n_verts) /* room in ws->by_dist */
        return geob_fail(GEOB_EINVAL, "exact: %zu targets, more than the %zu vertices", n_targets,
                         mesh->n_verts);
    return counts_of(mesh, ws, targets, n_targets);
}

geob_status geob_exact_distance_from(const geob_mesh *mesh, const geob_id *sources,
                                     size_t n_sources, const geob_exact_options *options,
                                     geob_exact_workspace *ws, double *dist)
{
    geob_exact_options o;
    geob_status st;
    if (!mesh || !dist || (n_sources && !sources))
        return geob_fail(GEOB_EINVAL, "geob_exact_distance_from: %s is NULL",
                         !mesh   ? "mesh"
                         : !dist ? "dist"
                                 : "sources");
    if ((st = take_options(options, &o)) || (st = mesh_require_valid(mesh, "exact")) ||
        (st = check_ws(mesh, ws)))
        return st;
    if (n_sources == 0)
        return geob_fail(GEOB_EINVAL, "exact: no sources");
    if ((st = mesh_check_vertices(mesh, sources, n_sources, "exact", "source")))
        return st;
    double *zeros = geob_calloc(n_sources, sizeof *zeros);
    if (!zeros)
        return geob_fail(GEOB_ENOMEM, "exact: no memory for %zu sources", n_sources);
    st = exact_run_seeded(mesh, sources, zeros, n_sources, o.stop_radius, ws);
    geob_free(zeros);
    if (st)
        return st;
    fill_dist(ws, mesh->n_verts, dist);
    return GEOB_OK;
}

/* What the rows of geob_exact_distance_many share. */
typedef struct exact_rows {
    const geob_mesh *mesh;
    const geob_id *sources;
    double stop_radius;
    geob_exact_workspace **ws; /* one per thread */
    double *dist;
    size_t ld_dist;
} exact_rows;

static geob_status exact_row(void *user, int thread, size_t r)
{
    const exact_rows *rows = user;
    geob_exact_workspace *mine = rows->ws[thread];
    /* a failure's message is said again on the calling thread (run_failed) */
    geob_status st = exact_run(rows->mesh, rows->sources[r], rows->stop_radius, mine);
    if (!st)
        fill_dist(mine, rows->mesh->n_verts, rows->dist + r * rows->ld_dist);
    return st;
}

geob_status geob_exact_distance_many(const geob_mesh *mesh, const geob_id *sources,
                                     size_t n_sources, const geob_exact_options *options,
                                     double *dist, size_t ld_dist)
{
    geob_status st = GEOB_OK;
    geob_exact_options o;
    geob_exact_workspace **ws = NULL;
    int n_threads = 0;

    if (!mesh || (n_sources && (!sources || !dist)))
        return geob_fail(GEOB_EINVAL, "geob_exact_distance_many: %s is NULL",
                         !mesh      ? "mesh"
                         : !sources ? "sources"
                                    : "dist");
    if ((st = take_options(options, &o)) || (st = mesh_require_valid(mesh, "exact")))
        return st;
    if (ld_dist < mesh->n_verts)
        return geob_fail(GEOB_EINVAL, "exact: ld_dist = %zu is less than n_verts = %zu", ld_dist,
                         mesh->n_verts);
    if ((st = mesh_check_vertices(mesh, sources, n_sources, "exact", "source")))
        return st;
    if (n_sources == 0)
        return GEOB_OK;

    n_threads = geob_threads_for_rows(o.n_threads, n_sources);
    if (!(ws = geob_calloc((size_t)n_threads, sizeof *ws))) {
        st = geob_fail(GEOB_ENOMEM, "exact: no memory for %d workspaces", n_threads);
        goto done;
    }
    for (int t = 0; t < n_threads; t++)
        if ((st = geob_exact_workspace_create(mesh, &ws[t])))
            goto done;

    exact_rows rows = {.mesh = mesh,
                       .sources = sources,
                       .stop_radius = o.stop_radius,
                       .ws = ws,
                       .dist = dist,
                       .ld_dist = ld_dist};
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user, o.progress_interval);
    size_t n_done = 0;
    int failed_on = -1;
    st = geob_parallel_rows(n_sources, n_threads, exact_row, &rows, &pacer, GEOB_STAGE_FMM, 0, 1,
                            &n_done, &failed_on);
    if (st == GEOB_ECANCELED)
        st = geob_fail(GEOB_ECANCELED, "exact: canceled after %zu of %zu sources", n_done,
                       n_sources);
    else if (st)
        st = run_failed(st, ws[failed_on], GEOB_NONE);
done:
    for (int t = 0; ws && t < n_threads; t++)
        geob_exact_workspace_free(ws[t]);
    geob_free(ws);
    return st;
}
