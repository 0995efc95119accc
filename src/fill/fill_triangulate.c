/*
 * The first patch of a rim loop: a minimum-weight triangulation of the loop as a 3D
 * polygon (Barequet & Sharir 1995, "Filling gaps in the boundary of a polyhedron";
 * Liepa 2003, "Filling holes in meshes", section 3.1). The weight of a triangulation
 * is the pair (largest dihedral angle between neighbouring triangles, the rim's scan
 * faces included; total area), compared lexicographically: first no folds, then the
 * least area. Dynamic programming over the sub-polygons i..k, each closed by the edge
 * i-k: W(i, k) = min over i < m < k of W(i, m) + W(m, k) + the triangle (i, m, k), its
 * dihedral angles taken against the triangles the sub-solutions chose beside it.
 * O(n^3) time, O(n^2) memory for a polygon of n vertices. Largest angles that tie within
 * FILL_ANGLE_TIE (rounding on a planar loop, or a fold the rim forces) go to the
 * triangulation with the better worst triangle, then to the smaller area.
 *
 * A diagonal that is already an edge of the scan is never used: the patch would give
 * that edge a third face; nor one that another patch has already (only possible
 * between two vertices that several loops or rim walks pass, fill_rim_pair_taken()).
 * The polygon's vertices are all distinct (the caller cuts loops at a vertex they
 * pass twice), so the patch, a disk glued along the loop, adds no non-manifold vertex.
 *
 * Long loops: the O(n^3) programme takes 0.46 s at n = 300 and 1.3 s at n = 500
 * (FILL_MAX_DP_VERTS in fill.c, measured in docs/fill.md), and loops of 1,000-3,000
 * edges exist (outer borders of range scans, large scanner holes). Polygons of more
 * than FILL_MAX_DP_VERTS vertices are first split in two by the chord i-j that is
 * shortest against the shorter of the two rim arcs it cuts off (a neck of the hole),
 * among chords leaving at least a quarter of the vertices on each side, so that
 * splitting goes O(log n) levels deep: O(n^2) per level, then the programme on pieces
 * of at most FILL_MAX_DP_VERTS vertices. Each piece is optimal inside; the chords are
 * where the optimum is given up.
 */
#include "fill/fill.h"
#include "core/vec3.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One dynamic-programming cell: the best triangulation of the sub-polygon i..k. */
typedef struct dp_cell {
    double angle; /* largest dihedral angle inside it and against its known neighbours */
    double shape; /* its worst triangle's aspect ratio R / (2 r): 1 equilateral */
    double area;
    uint32_t apex; /* the m of its triangle (i, m, k); FILL_NONE for an edge or none */
} dp_cell;

/* Largest dihedral angles closer than this (radians) tie: rounding apart, on a planar
 * loop, or folded flat (pi) where the rim forces a fold. Ties go to the better worst
 * triangle, then to the smaller area: area alone takes zero-area triangles on the
 * collinear vertices of a range grid's rim (aspect ratios of 1e8 on
 * stanford_bun000_rangescan). */
#define FILL_ANGLE_TIE 1e-9
/* Worst aspect ratios within this factor of each other tie (then: area). */
#define FILL_SHAPE_TIE 1e-6

/* A polygon to triangulate: local vertex ids, and for each edge t (poly[t] to
 * poly[t + 1], the last one back to poly[0]) the third vertex of the face outside it,
 * or NULL where there is none (a chord that split the loop). */
typedef struct fill_polygon {
    size_t n;
    uint32_t *poly;
    const double **outside;
} fill_polygon;

/* Whether (angle, shape, area) beats the cell's best: by angle, ties by shape, then area. */
static bool dp_better(double angle, double shape, double area, const dp_cell *best)
{
    if (angle < best->angle - FILL_ANGLE_TIE)
        return true;
    if (!(angle <= best->angle + FILL_ANGLE_TIE))
        return false;
    if (shape < best->shape * (1 - FILL_SHAPE_TIE))
        return true;
    if (!(shape <= best->shape * (1 + FILL_SHAPE_TIE)))
        return false;
    return area < best->area;
}

/* How far two triangles on edge a-b, with apexes c and d, fold away from flat: pi
 * minus the angle between the half-planes, 0 when flat, pi when folded onto each
 * other. Independent of the faces' orientations (scans are not always consistent). */
static double fold_angle(const double *a, const double *b, const double *c, const double *d)
{
    double e[3], u[3], w[3];
    vec3_sub(b, a, e);
    vec3_sub(c, a, u);
    vec3_sub(d, a, w);
    double ee = vec3_dot(e, e);
    if (!(ee > 0))
        return GEOB_PI;
    double su = vec3_dot(u, e) / ee, sw = vec3_dot(w, e) / ee;
    for (int k = 0; k < 3; k++) {
        u[k] -= su * e[k];
        w[k] -= sw * e[k];
    }
    double cr[3];
    vec3_cross(u, w, cr);
    return GEOB_PI - atan2(vec3_norm(cr), vec3_dot(u, w));
}

/* The third vertex of the scan face beside the patch's rim edge q (rim[q] - rim[q + 1]):
 * the one the rim walk held (p->rim_face), else the edge's first face. */
static const double *outside_apex(const fill_patch *p, size_t q)
{
    const geob_mesh *scan = p->scan;
    geob_id u = p->rim[q], v = p->rim[(q + 1) % p->n_rim], face = GEOB_NONE;
    if (p->rim_face)
        face = p->rim_face[q];
    else {
        geob_id e = fill_scan_edge(scan, u, v);
        if (e != GEOB_NONE)
            face = scan->edge_faces[2 * e];
    }
    if (face == GEOB_NONE)
        return NULL;
    const geob_id *t = scan->faces + 3 * (size_t)face;
    geob_id w = t[0] != u && t[0] != v ? t[0] : t[1] != u && t[1] != v ? t[1] : t[2];
    return scan->xyz + 3 * (size_t)w;
}

/* Whether a-b may not be a diagonal (fill_rim_pair_taken()). */
static bool is_forbidden(const fill_patch *p, uint32_t a, uint32_t b)
{
    return fill_rim_pair_taken(p, a, b);
}

/* Append triangle (a, b, c) to the patch (room reserved by the caller). */
static void add_face(fill_patch *p, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t *t = p->faces + 3 * p->n_faces++;
    t[0] = a;
    t[1] = b;
    t[2] = c;
}

/* The apex beyond edge a-b (a < b) of the sub-polygon a..b whose best triangulation
 * is `part`: its triangle on a-b, or the scan face outside where a-b is a rim edge, or
 * NULL (a chord with nothing yet beyond it). */
static const double *apex_across(const fill_polygon *pg, const double *x, const dp_cell *part,
                                 size_t a, size_t b)
{
    if (part->apex != FILL_NONE)
        return x + 3 * (size_t)pg->poly[part->apex];
    return b == a + 1 ? pg->outside[a] : NULL;
}

/* *angle raised to the fold on edge a-b between apexes c and d (none when d is NULL);
 * whether it stays within `limit`. */
static bool fold_within(double *angle, const double *a, const double *b, const double *c,
                        const double *d, double limit)
{
    if (d)
        *angle = fmax(*angle, fold_angle(a, b, c, d));
    return *angle <= limit;
}

/* Minimum-weight triangulation of one polygon of at most FILL_MAX_DP_VERTS vertices.
 * *ok = false (nothing added) when every triangulation uses a forbidden diagonal; then
 * `bad` is one forbidden diagonal met. */
static geob_status triangulate_polygon(fill_patch *p, const fill_polygon *pg, bool *ok,
                                       uint32_t bad[2])
{
    geob_status st = GEOB_OK;
    size_t n = pg->n, cells;
    dp_cell *dp = NULL;
    uint8_t *forbidden = NULL;
    size_t *stack = NULL;
    *ok = false;
    if (!geob_mul_ok(n, n, &cells) || !(dp = geob_alloc_array(cells, sizeof *dp)) ||
        !(forbidden = geob_calloc(cells, 1)) || !(stack = geob_alloc_array(2 * n, sizeof *stack))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to triangulate a loop of %zu vertices", n);
        goto done;
    }
    if ((st = fill_patch_reserve(p, 0, n - 2)))
        goto done;
    const double *x = p->xyz;
    const uint32_t *v = pg->poly;
    bad[0] = bad[1] = FILL_NONE;
    for (size_t i = 0; i < n; i++)
        for (size_t k = i + 2; k < n; k++)
            if (!(i == 0 && k == n - 1) && is_forbidden(p, v[i], v[k])) {
                forbidden[i * n + k] = 1;
                if (bad[0] == FILL_NONE) {
                    bad[0] = v[i];
                    bad[1] = v[k];
                }
            }
    for (size_t i = 0; i + 1 < n; i++)
        dp[i * n + i + 1] = (dp_cell){0.0, 1.0, 0.0, FILL_NONE};
    for (size_t len = 2; len < n; len++)
        for (size_t i = 0; i + len < n; i++) {
            size_t k = i + len;
            dp_cell best = {INFINITY, INFINITY, INFINITY, FILL_NONE};
            if (!forbidden[i * n + k]) {
                const double *pi = x + 3 * (size_t)v[i], *pk = x + 3 * (size_t)v[k];
                for (size_t m = i + 1; m < k; m++) {
                    const dp_cell *left = &dp[i * n + m], *right = &dp[m * n + k];
                    double angle = fmax(left->angle, right->angle);
                    if (!(angle <= best.angle + FILL_ANGLE_TIE))
                        continue; /* cannot win: its angle is already worse */
                    const double *pm = x + 3 * (size_t)v[m];
                    /* each fold only raises the angle: once past the best's, dp_better
                     * would refuse it, and the rest (an atan2 each) is not computed */
                    double limit = best.angle + FILL_ANGLE_TIE;
                    if (!fold_within(&angle, pi, pm, pk, apex_across(pg, x, left, i, m), limit) ||
                        !fold_within(&angle, pm, pk, pi, apex_across(pg, x, right, m, k), limit))
                        continue;
                    if (i == 0 && k == n - 1 && pg->outside[n - 1])
                        angle = fmax(angle, fold_angle(pk, pi, pm, pg->outside[n - 1]));
                    double area = left->area + right->area + vec3_triangle_area(pi, pm, pk);
                    double shape =
                        fmax(fmax(left->shape, right->shape), vec3_triangle_shape(pi, pm, pk));
                    if (dp_better(angle, shape, area, &best))
                        best = (dp_cell){angle, shape, area, (uint32_t)m};
                }
            }
            dp[i * n + k] = best;
        }
    if (dp[n - 1].apex == FILL_NONE)
        goto done;
    /* the triangles, from the whole polygon down */
    size_t top = 0;
    stack[top++] = 0;
    stack[top++] = n - 1;
    while (top) {
        size_t k = stack[--top], i = stack[--top];
        uint32_t m = dp[i * n + k].apex;
        if (m == FILL_NONE)
            continue;
        add_face(p, v[i], v[m], v[k]);
        stack[top++] = i;
        stack[top++] = m;
        stack[top++] = m;
        stack[top++] = k;
    }
    *ok = true;
done:
    GEOB_FREE_ALL(stack, forbidden, dp);
    return st;
}

/* The chord a-b (a < b, indices into the polygon) that splits it best, or false if
 * every admissible chord is a scan edge. */
static bool choose_chord(const fill_patch *p, const fill_polygon *pg, const double *arc,
                         size_t *out_a, size_t *out_b)
{
    size_t n = pg->n, min_side = n / 4 > 2 ? n / 4 : 2;
    double total = arc[n], best = INFINITY;
    bool found = false;
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + min_side; b < n && n - (b - a) >= min_side; b++) {
            double along = arc[b] - arc[a];
            double shorter = fmin(along, total - along);
            double score =
                vec3_dist(p->xyz + 3 * (size_t)pg->poly[a], p->xyz + 3 * (size_t)pg->poly[b]) /
                fmax(shorter, 1e-300);
            if (score < best && !is_forbidden(p, pg->poly[a], pg->poly[b])) {
                best = score;
                *out_a = a;
                *out_b = b;
                found = true;
            }
        }
    return found;
}

/* Triangulate a polygon, splitting it while it is too long for the programme. */
static geob_status triangulate_split(fill_patch *p, const fill_polygon *pg, size_t max_dp, bool *ok,
                                     uint32_t bad[2])
{
    if (pg->n <= max_dp)
        return triangulate_polygon(p, pg, ok, bad);
    geob_status st = GEOB_OK;
    size_t n = pg->n, a = 0, b = 0;
    double *arc = geob_alloc_array(n + 1, sizeof *arc);
    fill_polygon part[2] = {{0, NULL, NULL}, {0, NULL, NULL}};
    *ok = false;
    for (int s = 0; s < 2; s++) {
        part[s].poly = geob_alloc_array(n, sizeof *part[s].poly);
        part[s].outside = geob_alloc_array(n, sizeof *part[s].outside);
    }
    if (!arc || !part[0].poly || !part[0].outside || !part[1].poly || !part[1].outside) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to split a loop of %zu vertices", n);
        goto done;
    }
    arc[0] = 0;
    for (size_t t = 0; t < n; t++)
        arc[t + 1] = arc[t] + vec3_dist(p->xyz + 3 * (size_t)pg->poly[t],
                                        p->xyz + 3 * (size_t)pg->poly[(t + 1) % n]);
    if (!choose_chord(p, pg, arc, &a, &b)) {
        bad[0] = pg->poly[0];
        bad[1] = pg->poly[n / 2];
        goto done;
    }
    /* part 0: a..b, closed by the chord b-a; part 1: b..n-1, 0..a, closed by a-b */
    for (size_t t = a; t <= b; t++) {
        part[0].poly[part[0].n] = pg->poly[t];
        part[0].outside[part[0].n++] = t < b ? pg->outside[t] : NULL;
    }
    for (size_t t = b; t != a; t = (t + 1) % n) {
        part[1].poly[part[1].n] = pg->poly[t];
        part[1].outside[part[1].n++] = pg->outside[t];
    }
    part[1].poly[part[1].n] = pg->poly[a];
    part[1].outside[part[1].n++] = NULL;
    size_t faces_before = p->n_faces;
    for (int s = 0; s < 2 && !st; s++) {
        st = triangulate_split(p, &part[s], max_dp, ok, bad);
        if (!*ok)
            break;
    }
    if (!*ok)
        p->n_faces = faces_before;
done:
    for (int s = 0; s < 2; s++) {
        geob_free(part[s].poly);
        geob_free(part[s].outside);
    }
    geob_free(arc);
    return st;
}

/* One half-edge, for pairing the faces on either side of each edge. */
typedef struct half_edge {
    uint32_t lo, hi, face, k;
} half_edge;

static int compare_half_edges(const void *pa, const void *pb)
{
    const half_edge *a = pa, *b = pb;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    return a->face < b->face ? -1 : a->face > b->face;
}

/* Face adjacency and a face at every vertex, from the faces alone. */
static geob_status link_faces(fill_patch *p)
{
    size_t nh = 3 * p->n_faces;
    half_edge *h = geob_alloc_array(nh ? nh : 1, sizeof *h);
    if (!h)
        return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu faces", p->n_faces);
    for (size_t f = 0; f < p->n_faces; f++)
        for (uint32_t k = 0; k < 3; k++) {
            uint32_t a = p->faces[3 * f + k], b = p->faces[3 * f + (k + 1) % 3];
            h[3 * f + k] = (half_edge){a < b ? a : b, a < b ? b : a, (uint32_t)f, k};
            p->adj[3 * f + k] = FILL_NONE;
            p->vert_face[a] = (uint32_t)f;
        }
    qsort(h, nh, sizeof *h, compare_half_edges);
    for (size_t i = 0; i + 1 < nh; i++)
        if (h[i].lo == h[i + 1].lo && h[i].hi == h[i + 1].hi) {
            p->adj[3 * (size_t)h[i].face + h[i].k] = h[i + 1].face;
            p->adj[3 * (size_t)h[i + 1].face + h[i + 1].k] = h[i].face;
            i++;
        }
    geob_free(h);
    return GEOB_OK;
}

double fill_patch_area(const fill_patch *p)
{
    double area = 0;
    for (size_t f = 0; f < p->n_faces; f++) {
        const uint32_t *t = p->faces + 3 * f;
        area += vec3_triangle_area(p->xyz + 3 * (size_t)t[0], p->xyz + 3 * (size_t)t[1],
                                   p->xyz + 3 * (size_t)t[2]);
    }
    return area;
}

geob_status fill_triangulate(fill_patch *p, size_t max_dp, char *reason, size_t reason_size)
{
    geob_status st = GEOB_OK;
    size_t n = p->n_rim;
    fill_polygon pg = {n, NULL, NULL};
    bool ok = false;
    uint32_t bad[2] = {FILL_NONE, FILL_NONE};
    p->n_faces = 0;
    if (!(pg.poly = geob_alloc_array(n, sizeof *pg.poly)) ||
        !(pg.outside = geob_alloc_array(n, sizeof *pg.outside))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for a loop of %zu vertices", n);
        goto done;
    }
    for (size_t t = 0; t < n; t++) {
        pg.poly[t] = (uint32_t)t;
        pg.outside[t] = outside_apex(p, t);
    }
    if ((st = triangulate_split(p, &pg, max_dp < 4 ? 4 : max_dp, &ok, bad)))
        goto done;
    if (!ok) {
        p->n_faces = 0;
        if (bad[0] != FILL_NONE)
            snprintf(reason, reason_size,
                     "every triangulation would use an edge that the scan "
                     "or another patch has, such as %u-%u",
                     p->rim[bad[0]], p->rim[bad[1]]);
        else
            snprintf(reason, reason_size, "no triangulation found");
        goto done;
    }
    st = link_faces(p);
done:
    geob_free(pg.poly);
    geob_free(pg.outside);
    return st;
}

/* The strip between the patch's two loops (local ids 0..n_first-1 and n_first..n_rim-1,
 * each in patch order), from the cross edge a0-b0 round to it again. The patch is
 * oriented like each loop's patch would be, so it runs the second loop the other way
 * round: a step along the first loop makes face (a, a + 1, b), a step along the second
 * face (a, b + 1, b), b + 1 the next vertex in the second loop's patch order. Least
 * total area over the monotone paths of the (n + 1) by (m + 1) grid (Fuchs, Kedem and
 * Uselton 1977), cross edges the scan or another patch has never used. */
typedef struct strip_grid {
    size_t n, m, a0, b0;
    double *area;  /* (n + 1)(m + 1): the least area to reach (i, j); INFINITY: none */
    uint8_t *from; /* 1: came along the first loop, 2: along the second */
} strip_grid;

static uint32_t strip_a(const strip_grid *g, size_t i)
{
    return (uint32_t)((g->a0 + i) % g->n);
}
static uint32_t strip_b(const strip_grid *g, size_t j)
{
    return (uint32_t)(g->n + (g->b0 + g->m - j % g->m) % g->m);
}

static void strip_programme(const fill_patch *p, strip_grid *g)
{
    size_t n = g->n, m = g->m, w = m + 1;
    for (size_t i = 0; i <= n; i++)
        for (size_t j = 0; j <= m; j++) {
            double *best = &g->area[i * w + j];
            uint32_t a = strip_a(g, i), b = strip_b(g, j);
            *best = INFINITY;
            g->from[i * w + j] = 0;
            if (i == 0 && j == 0) {
                *best = 0;
                continue;
            }
            if (fill_rim_pair_taken(p, a, b))
                continue;
            if (i > 0) {
                uint32_t a1 = strip_a(g, i - 1);
                double t = g->area[(i - 1) * w + j] +
                           vec3_triangle_area(p->xyz + 3 * a1, p->xyz + 3 * a, p->xyz + 3 * b);
                if (t < *best) {
                    *best = t;
                    g->from[i * w + j] = 1;
                }
            }
            if (j > 0) {
                uint32_t b1 = strip_b(g, j - 1);
                double t = g->area[i * w + j - 1] +
                           vec3_triangle_area(p->xyz + 3 * a, p->xyz + 3 * b1, p->xyz + 3 * b);
                if (t < *best) {
                    *best = t;
                    g->from[i * w + j] = 2;
                }
            }
        }
}

/* The third vertex of the scan's first face on edge u-v, or NULL. */
static const double *apex_beside(const geob_mesh *scan, geob_id u, geob_id v)
{
    geob_id e = fill_scan_edge(scan, u, v);
    if (e == GEOB_NONE)
        return NULL;
    const geob_id *t = scan->faces + 3 * (size_t)scan->edge_faces[2 * e];
    geob_id w = t[0] != u && t[0] != v ? t[0] : t[1] != u && t[1] != v ? t[1] : t[2];
    return scan->xyz + 3 * (size_t)w;
}

/* The strip's mean fold against the scan faces beside each loop's rim edges. */
static void strip_folds(const fill_patch *p, size_t n_first, double *fold)
{
    double sum[2] = {0, 0};
    size_t count[2] = {0, 0};
    for (size_t f = 0; f < p->n_faces; f++) {
        const uint32_t *t = p->faces + 3 * f;
        for (int k = 0; k < 3; k++) {
            uint32_t a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
            if ((a < n_first) != (b < n_first))
                continue; /* a cross edge */
            const double *apex = apex_beside(p->scan, p->rim[a], p->rim[b]);
            if (!apex)
                continue;
            int loop = a >= n_first;
            sum[loop] += fold_angle(p->xyz + 3 * a, p->xyz + 3 * b, p->xyz + 3 * c, apex);
            count[loop]++;
        }
    }
    for (int loop = 0; loop < 2; loop++)
        fold[loop] = count[loop] ? sum[loop] / (double)count[loop] : GEOB_PI;
}

geob_status fill_triangulate_strip(fill_patch *p, size_t n_first, fill_strip *strip)
{
    double *area = &strip->area;
    strip->fold[0] = strip->fold[1] = GEOB_PI;
    strip_grid g = {n_first, p->n_rim - n_first, 0, 0, NULL, NULL};
    size_t cells = (g.n + 1) * (g.m + 1);
    *area = INFINITY;
    p->n_faces = 0;
    /* from the closest pair of vertices, one on each loop */
    double closest = INFINITY;
    for (size_t i = 0; i < g.n; i++)
        for (size_t j = 0; j < g.m; j++) {
            double d = vec3_dist(p->xyz + 3 * i, p->xyz + 3 * (g.n + j));
            if (d < closest && !fill_rim_pair_taken(p, (uint32_t)i, (uint32_t)(g.n + j))) {
                closest = d;
                g.a0 = i;
                g.b0 = j;
            }
        }
    if (!(closest < INFINITY))
        return GEOB_OK;
    geob_status st = fill_patch_reserve(p, 0, g.n + g.m);
    if (st)
        return st;
    g.area = geob_alloc_array(cells, sizeof *g.area);
    g.from = geob_alloc_array(cells, sizeof *g.from);
    if (!g.area || !g.from) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to join loops of %zu and %zu vertices", g.n,
                       g.m);
        goto done;
    }
    strip_programme(p, &g);
    if (!(g.area[cells - 1] < INFINITY))
        goto done;
    *area = g.area[cells - 1];
    for (size_t i = g.n, j = g.m; i > 0 || j > 0;) {
        uint32_t a = strip_a(&g, i), b = strip_b(&g, j);
        if (g.from[i * (g.m + 1) + j] == 1) {
            add_face(p, strip_a(&g, i - 1), a, b);
            i--;
        } else {
            add_face(p, a, b, strip_b(&g, j - 1));
            j--;
        }
    }
    strip_folds(p, n_first, strip->fold);
    st = link_faces(p);
done:
    geob_free(g.area);
    geob_free(g.from);
    return st;
}
