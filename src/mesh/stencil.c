/*
 * Fast-marching stencils: for every corner C of every face, the triangle update of C
 * from the face's other two vertices, in C's local 2D chart.
 *
 * An obtuse corner cannot be updated causally from its own face: the front may reach
 * C before it reaches both other vertices. Following Kimmel & Sethian (1998, section
 * 4), the corner is split by unfolding the faces beyond its opposite edge into C's
 * plane until a vertex D falls inside the cone of directions that make at most 90
 * degrees with both of C's edges; the corner then gives two acute stencils (a, D) and
 * (D, b), D being a "virtual" neighbour reached across the unfolded strip. When the
 * strip leaves the mesh (a rim, a non-manifold edge) within MAX_UNFOLD faces, the
 * corner keeps its obtuse stencil.
 *
 * Each stencil is filed, as a trigger, under a and under b: when fast marching
 * settles a, the stencils that use a are the ones that may change.
 *
 * Everything is filed in the march's own numbering of the vertices, by Morton code
 * (the bounding box cut in 2^21 slices per axis, bits interleaved): vertices near in
 * space get near numbers, so that a march, which settles its front in space order,
 * touches nearby memory. On igea (134K vertices, in scan order) this made a pass 1.6
 * times as fast; on a row-major grid it changes little. The one-rings and bend flags
 * are copied into that numbering too, and order/rank convert at the API.
 *
 * Cost: O(F * MAX_UNFOLD + n log n) time; about 6 stencils per vertex, each filed
 * twice (41 bytes a filing), and a copy of the one-rings (16 bytes an edge end).
 */
#include "mesh/mesh.h"
#include "core/vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_UNFOLD = 64 };

typedef struct vec2 {
    double x, y;
} vec2;

/* accessors, one a line */
/* clang-format off */
static double dot2(vec2 a, vec2 b) { return a.x * b.x + a.y * b.y; }
static double cross2(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }
static double norm2(vec2 a) { return sqrt(dot2(a, a)); }
/* clang-format on */

/* Stencil of C (at the origin of its chart) from (first, second) at chart positions
 * p and q: express C in the chart of the edge p-q. */
static mesh_stencil make_stencil(geob_id first, vec2 p, geob_id second, vec2 q, uint32_t flags)
{
    vec2 e = {q.x - p.x, q.y - p.y};
    double len = norm2(e);
    vec2 u = {e.x / len, e.y / len};
    vec2 c = {-p.x, -p.y}; /* C - first */
    /* fronts curved enough to reach a or b after C need a corner near a right angle
     * or wider; 78 degrees leaves margin for fronts one edge from their source */
    if (dot2(p, q) < 0.2 * norm2(p) * norm2(q))
        flags |= STENCIL_WIDE;
    return (mesh_stencil){.a = first,
                          .b = second,
                          .flags = flags,
                          .cx = dot2(c, u),
                          .cy = -fabs(cross2(u, c)),
                          .len = len,
                          .half_inv_len = 0.5 / len};
}

/* The edge of face f joining vertices u and v, or GEOB_NONE. */
static geob_id face_edge_between(const geob_mesh *mesh, geob_id f, geob_id u, geob_id v)
{
    for (int k = 0; k < 3; k++) {
        geob_id e = mesh->face_edges[3 * f + k];
        geob_id a = mesh->edge_verts[2 * e], b = mesh->edge_verts[2 * e + 1];
        if ((a == u && b == v) || (a == v && b == u))
            return e;
    }
    return GEOB_NONE;
}

/*
 * Unfold from corner C of face f (opposite edge P-Q at chart positions p, q) until a
 * vertex lies in the acute cone of the corner. Returns the vertex and its position,
 * or GEOB_NONE.
 */
static geob_id unfold_corner(const geob_mesh *mesh, geob_id f, geob_id c, geob_id a, vec2 pa,
                             geob_id b, vec2 pb, vec2 *pos)
{
    const vec2 ua = {pa.x / norm2(pa), pa.y / norm2(pa)};
    const vec2 ub = {pb.x / norm2(pb), pb.y / norm2(pb)};
    const vec2 centre = {ua.x + ub.x, ua.y + ub.y}; /* the bisector: inside the cone */
    geob_id face = f, p = a, q = b;
    vec2 pp = pa, pq = pb, pthird = {0, 0}; /* third vertex of the current face: C */
    for (int step = 0; step < MAX_UNFOLD; step++) {
        geob_id e = face_edge_between(mesh, face, p, q);
        if (e == GEOB_NONE || mesh->edge_n_faces[e] != 2)
            return GEOB_NONE;
        geob_id g =
            mesh->edge_faces[2 * e] == face ? mesh->edge_faces[2 * e + 1] : mesh->edge_faces[2 * e];
        const geob_id *t = mesh->faces + 3 * g;
        geob_id r = t[0] != p && t[0] != q ? t[0] : t[1] != p && t[1] != q ? t[1] : t[2];
        if (r == c)
            return GEOB_NONE;
        /* place r across p-q, on the side away from the current face */
        const double *xp = mesh->xyz + 3 * p, *xq = mesh->xyz + 3 * q, *xr = mesh->xyz + 3 * r;
        double lpq = norm2((vec2){pq.x - pp.x, pq.y - pp.y});
        double lpr = vec3_dist(xp, xr), lqr = vec3_dist(xq, xr);
        if (!(lpq > 0))
            return GEOB_NONE;
        vec2 u = {(pq.x - pp.x) / lpq, (pq.y - pp.y) / lpq};
        vec2 n = {-u.y, u.x};
        if (dot2(n, (vec2){pthird.x - pp.x, pthird.y - pp.y}) > 0)
            n = (vec2){u.y, -u.x};
        double s = (lpr * lpr - lqr * lqr + lpq * lpq) / (2 * lpq);
        double h = sqrt(fmax(0.0, lpr * lpr - s * s));
        vec2 pr = {pp.x + s * u.x + h * n.x, pp.y + s * u.y + h * n.y};

        bool inside = cross2(pa, pr) > 0 && cross2(pr, pb) > 0;
        if (inside && dot2(pr, pa) >= 0 && dot2(pr, pb) >= 0) {
            *pos = pr;
            return r;
        }
        /* continue through the edge of g that the cone's bisector crosses */
        if (cross2(centre, pr) < 0) { /* r lies on a's side of the bisector */
            pthird = pp;
            p = r;
            pp = pr;
        } else {
            pthird = pq;
            q = r;
            pq = pr;
        }
        face = g;
    }
    return GEOB_NONE;
}

/* Spread the low 21 bits of x to every third bit. */
static uint64_t spread_bits(uint64_t x)
{
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

typedef struct morton_key {
    uint64_t code;
    geob_id v;
} morton_key;

static int compare_morton(const void *p, const void *q)
{
    const morton_key *a = p, *b = q;
    if (a->code != b->code)
        return a->code < b->code ? -1 : 1;
    return a->v < b->v ? -1 : a->v > b->v;
}

/* The march numbering (by Morton code, ties by id) and the one-rings and bend flags in
 * it. */
static geob_status number_vertices(const geob_mesh *mesh, mesh_stencils *s)
{
    size_t n = mesh->n_verts;
    geob_status st = GEOB_OK;
    morton_key *key = geob_alloc_array(n + 1, sizeof *key);
    s->n_verts = n;
    s->order = geob_alloc_array(n + 1, sizeof *s->order);
    s->rank = geob_alloc_array(n + 1, sizeof *s->rank);
    s->nbr_start = geob_alloc_array(n + 1, sizeof *s->nbr_start);
    s->nbr = geob_alloc_array(mesh->nbr_start[n] + 1, sizeof *s->nbr);
    s->can_bend = geob_alloc_array(n + 1, sizeof *s->can_bend);
    if (!key || !s->order || !s->rank || !s->nbr_start || !s->nbr || !s->can_bend) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the fast-marching vertex order", mesh->name);
        goto done;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, extent = 0;
    for (size_t v = 0; v < n; v++)
        for (int k = 0; k < 3; k++)
            lo[k] = fmin(lo[k], mesh->xyz[3 * v + k]);
    for (size_t v = 0; v < n; v++)
        for (int k = 0; k < 3; k++)
            extent = fmax(extent, mesh->xyz[3 * v + k] - lo[k]);
    double scale = extent > 0 ? 2097151.0 / extent : 0; /* 2^21 - 1 */
    for (size_t v = 0; v < n; v++) {
        uint64_t code = 0;
        for (int k = 0; k < 3; k++) {
            double x = (mesh->xyz[3 * v + k] - lo[k]) * scale;
            uint64_t cell = x > 0 ? (x < 2097151.0 ? (uint64_t)x : 2097151u) : 0;
            code |= spread_bits(cell) << k;
        }
        key[v] = (morton_key){code, (geob_id)v};
    }
    qsort(key, n, sizeof *key, compare_morton);
    for (size_t i = 0; i < n; i++) {
        s->order[i] = key[i].v;
        s->rank[key[i].v] = (geob_id)i;
    }
    s->nbr_start[0] = 0;
    for (size_t i = 0; i < n; i++) {
        geob_id v = s->order[i];
        size_t at = s->nbr_start[i];
        for (size_t k = mesh->nbr_start[v]; k < mesh->nbr_start[v + 1]; k++)
            s->nbr[at++] = (mesh_arc){.v = s->rank[mesh->nbr[k]],
                                      .rim = mesh_nbr_is_rim(mesh, k),
                                      .length = mesh_nbr_length(mesh, v, k)};
        s->nbr_start[i + 1] = at;
        s->can_bend[i] = mesh->can_bend[v];
    }
done:
    geob_free(key);
    return st;
}

geob_status mesh_stencils_build(const geob_mesh *mesh, bool unfold, mesh_stencils *out)
{
    geob_status st = GEOB_OK;
    size_t n = mesh->n_verts, cap = 6 * mesh->n_faces + 1;
    mesh_stencils s = {0};
    mesh_stencil *tmp = geob_alloc_array(cap, sizeof *tmp);
    geob_id *owner = geob_alloc_array(cap, sizeof *owner);
    size_t *fill = geob_alloc_array(n + 1, sizeof *fill);
    s.trigger_start = geob_calloc(n + 1, sizeof *s.trigger_start);
    if (!tmp || !owner || !fill || !s.trigger_start) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the fast-marching stencils", mesh->name);
        goto done;
    }

    size_t count = 0;
    for (size_t f = 0; f < mesh->n_faces; f++) {
        for (int k = 0; k < 3; k++) {
            const geob_id *t = mesh->faces + 3 * f;
            geob_id c = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
            const double *xc = mesh->xyz + 3 * c, *xa = mesh->xyz + 3 * a, *xb = mesh->xyz + 3 * b;
            double ea[3], eb[3];
            for (int i = 0; i < 3; i++) {
                ea[i] = xa[i] - xc[i];
                eb[i] = xb[i] - xc[i];
            }
            double la = sqrt(ea[0] * ea[0] + ea[1] * ea[1] + ea[2] * ea[2]);
            double lb = sqrt(eb[0] * eb[0] + eb[1] * eb[1] + eb[2] * eb[2]);
            double cx = ea[1] * eb[2] - ea[2] * eb[1], cy = ea[2] * eb[0] - ea[0] * eb[2],
                   cz = ea[0] * eb[1] - ea[1] * eb[0];
            double twice_area = sqrt(cx * cx + cy * cy + cz * cz);
            if (!(twice_area > 1e-12 * fmax(la, lb) * fmax(la, lb)))
                continue; /* degenerate: crossed along its edges only */
            vec2 pa = {la, 0},
                 pb = {(ea[0] * eb[0] + ea[1] * eb[1] + ea[2] * eb[2]) / la, twice_area / la};
            uint32_t rim_a = mesh->edge_n_faces[mesh->face_edges[3 * f + k]] == 1;
            uint32_t rim_b = mesh->edge_n_faces[mesh->face_edges[3 * f + (k + 2) % 3]] == 1;
            uint32_t flags_a = STENCIL_EDGE_A | (rim_a ? STENCIL_RIM_A : 0);
            uint32_t flags_b = STENCIL_EDGE_B | (rim_b ? STENCIL_RIM_B : 0);
            bool obtuse = pb.x < 0;
            s.n_obtuse += obtuse;
            vec2 pd;
            geob_id d = obtuse && unfold ? unfold_corner(mesh, (geob_id)f, c, a, pa, b, pb, &pd)
                                         : GEOB_NONE;
            if (d != GEOB_NONE) {
                s.n_split++;
                owner[count] = c;
                tmp[count++] = make_stencil(a, pa, d, pd, flags_a);
                owner[count] = c;
                tmp[count++] = make_stencil(d, pd, b, pb, flags_b);
            } else {
                owner[count] = c;
                tmp[count++] = make_stencil(a, pa, b, pb, flags_a | flags_b);
            }
        }
    }

    if (count >= UINT32_MAX) {
        st = geob_fail(GEOB_ELIMIT, "%s: %zu fast-marching stencils; at most %u fit", mesh->name,
                       count, UINT32_MAX - 1);
        goto done;
    }
    s.n_stencils = count;
    if ((st = number_vertices(mesh, &s)))
        goto done;
    s.trigger = geob_alloc_array(2 * count + 1, sizeof *s.trigger);
    s.trigger_flags = geob_alloc_array(2 * count + 1, sizeof *s.trigger_flags);
    s.chart = geob_alloc_array(2 * count + 1, sizeof *s.chart);
    if (!s.trigger || !s.trigger_flags || !s.chart) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for %zu fast-marching stencils", mesh->name,
                       count);
        goto done;
    }
    for (size_t i = 0; i < count; i++) {
        s.trigger_start[s.rank[tmp[i].a] + 1]++;
        s.trigger_start[s.rank[tmp[i].b] + 1]++;
    }
    for (size_t v = 0; v < n; v++)
        s.trigger_start[v + 1] += s.trigger_start[v];
    memcpy(fill, s.trigger_start, n * sizeof *fill);
    for (size_t i = 0; i < count; i++) {
        const mesh_stencil *t = &tmp[i];
        geob_id a = s.rank[t->a], b = s.rank[t->b], w = s.rank[owner[i]];
        mesh_chart chart = {.cx = t->cx,
                            .cy = t->cy,
                            .len = t->len,
                            .half_inv_len = t->half_inv_len};
        size_t under_a = fill[a]++, under_b = fill[b]++;
        s.trigger[under_a] = (mesh_trigger){.other = b, .w = w};
        s.trigger_flags[under_a] = (uint8_t)t->flags;
        s.chart[under_a] = chart;
        s.trigger[under_b] = (mesh_trigger){.other = a, .w = w};
        s.trigger_flags[under_b] = (uint8_t)(t->flags | STENCIL_SELF_B);
        s.chart[under_b] = chart;
    }
    *out = s;
    memset(&s, 0, sizeof s);
done:
    mesh_stencils_release(&s);
    GEOB_FREE_ALL(tmp, owner, fill);
    return st;
}

void mesh_stencils_release(mesh_stencils *s)
{
    GEOB_FREE_ALL(s->order, s->rank, s->nbr_start, s->nbr, s->can_bend, s->trigger_start,
                  s->trigger, s->trigger_flags, s->chart);
    memset(s, 0, sizeof *s);
}
