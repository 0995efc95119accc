/*
 * Refinement of a patch to the density of the scan around it (Liepa 2003, section
 * 3.2). Each vertex v has a scale sigma(v): for a rim vertex the mean length of its
 * scan edges, for a new vertex the mean of the scales of the triangle it split. A
 * triangle (i, j, k) with centroid c and sigma(c) the mean of its corners' scales is
 * split at c, one into three, when for every corner m
 *     alpha |c - v_m| > sigma(c)  and  alpha |c - v_m| > sigma(m)
 * (fill_wants_split(), alpha the density factor): it is too large for the scale
 * around it. After each round of splits every interior edge is relaxed: swapped when
 * the two angles facing it sum to more than pi (it is not locally Delaunay), until
 * none is. Rounds stop when no triangle splits. A patch that would get more than
 * FILL_MAX_PATCH_VERTS vertices is refined to a proportionally coarser scale. Where
 * the scales and the patch disagree wildly (a fuzzed form's coordinates 200 orders of
 * magnitude apart: its 6-face patch kept splitting, each round tripling it, to 116
 * million faces in a minute), the rounds would not end: a patch that passes
 * fill_limits.refined_verts is refused. So is one whose relaxation does not settle
 * within fill_limits.refine_steps (another fuzzed form: swaps cycling through all 50
 * sweeps of every round, around vertices of thousands of faces, 7 s for one patch).
 *
 * A swap is refused where it would make an edge that exists already (in the patch,
 * or in the scan between two rim vertices: either would get a third face), or fold
 * the quad over (a new face turned against the old ones). Rim edges never swap.
 * fill_unsliver() uses the same swaps on the finished patch (after its fairing, which
 * can put a vertex a hair from an edge): a sliver's edge is swapped where that makes
 * the worse of the two faces better.
 * Cost: O(F) per round, O(log(F)) rounds for a patch of F final faces.
 */
#include "fill/fill.h"
#include "core/vec3.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Caps, not tuning: relaxation in 3D (non-planar quads) can in principle cycle, and
 * each split round at most triples the faces; rounds end by themselves once triangles
 * reach the scan's edge length, long before these caps. */
#define FILL_MAX_SWEEPS 50
#define FILL_MAX_ROUNDS 60
/* Patches refined to more vertices than this are made coarser (cap_density()): a
 * round hole of 1,000 rim edges at the rim's density has 70,000 vertices, and its
 * fairing alone took 3.2 s a round (factorisation 2.1 s, 10^7 non-zeros in L); with
 * the cap the whole fill of such a loop takes about 1 s (docs/fill.md). Scans' holes
 * stay far below it (the largest patch of the evaluation cases: 548 vertices). */
#define FILL_MAX_PATCH_VERTS 30000

/* Liepa's density rule for one triangle (section 3.2). */
static bool fill_wants_split(const double *c, double sigma_c, const double *const corner[3],
                             const double sigma[3], double alpha)
{
    for (int m = 0; m < 3; m++) {
        double d = alpha * vec3_dist(c, corner[m]);
        if (!(d > sigma_c && d > sigma[m]))
            return false;
    }
    return true;
}

/* Replace, in face f, the neighbour `from` by `to`. */
static void repoint(fill_patch *p, uint32_t f, uint32_t from, uint32_t to)
{
    if (f == FILL_NONE)
        return;
    for (int k = 0; k < 3; k++)
        if (p->adj[3 * (size_t)f + k] == from) {
            p->adj[3 * (size_t)f + k] = to;
            return;
        }
}

/* Whether vertices v and w are joined by an edge of the patch: a walk around v. */
static bool patch_has_edge(fill_patch *p, uint32_t v, uint32_t w)
{
    uint32_t f0 = p->vert_face[v];
    if (f0 == FILL_NONE)
        return false;
    for (int dir = 0; dir < 2; dir++) {
        uint32_t f = f0;
        for (size_t step = 0; step <= p->n_faces; step++) {
            const uint32_t *t = p->faces + 3 * (size_t)f;
            int k = mesh_slot_of(t, v);
            p->refine_steps++;
            if (t[(k + 1) % 3] == w || t[(k + 2) % 3] == w)
                return true;
            /* forward across the edge v -> next, backward across prev -> v */
            uint32_t g = p->adj[3 * (size_t)f + (dir == 0 ? k : (k + 2) % 3)];
            if (g == FILL_NONE)
                break;
            if (g == f0)
                return false; /* around an interior vertex: all seen */
            f = g;
        }
    }
    return false;
}

/* The quad about edge k of face f: f = (a, b, c) and its neighbour g = (b, a, d)
 * across a-b, in q[] = {a, b, c, d}. False on a rim edge. */
static bool quad_of(fill_patch *p, uint32_t f, int k, uint32_t *g, int *kg, uint32_t q[4])
{
    *g = p->adj[3 * (size_t)f + k];
    p->refine_steps++;
    if (*g == FILL_NONE)
        return false;
    const uint32_t *tf = p->faces + 3 * (size_t)f, *tg = p->faces + 3 * (size_t)*g;
    q[0] = tf[k], q[1] = tf[(k + 1) % 3], q[2] = tf[(k + 2) % 3];
    *kg = mesh_slot_of(tg, q[1]);
    if (tg[(*kg + 1) % 3] != q[0])
        return false; /* inconsistent orientation: cannot happen in a patch */
    q[3] = tg[(*kg + 2) % 3];
    return true;
}

/* Whether edge a-b of the quad may become c-d: not an edge that exists already (in
 * the patch, or in the scan between two rim vertices), and not folding the quad over
 * (a new face turned against the old ones). */
static bool swap_allowed(fill_patch *p, const uint32_t q[4])
{
    uint32_t c = q[2], d = q[3];
    if (c == d || patch_has_edge(p, c, d) || fill_rim_pair_taken(p, c, d))
        return false;
    const double *pa = p->xyz + 3 * (size_t)q[0], *pb = p->xyz + 3 * (size_t)q[1],
                 *pc = p->xyz + 3 * (size_t)c, *pd = p->xyz + 3 * (size_t)d;
    double n_old[3], n_g[3], n1[3], n2[3];
    vec3_normal(pa, pb, pc, n_old);
    vec3_normal(pb, pa, pd, n_g);
    for (int i = 0; i < 3; i++)
        n_old[i] += n_g[i];
    vec3_normal(pc, pa, pd, n1);
    vec3_normal(pd, pb, pc, n2);
    return vec3_dot(n1, n_old) > 0 && vec3_dot(n2, n_old) > 0;
}

/* f = (a, b, c), g = (b, a, d)  ->  f = (c, a, d), g = (d, b, c) */
static void swap_edge(fill_patch *p, uint32_t f, int k, uint32_t g, int kg, const uint32_t q[4])
{
    uint32_t a = q[0], b = q[1], c = q[2], d = q[3];
    uint32_t *tf = p->faces + 3 * (size_t)f, *tg = p->faces + 3 * (size_t)g;
    uint32_t n_bc = p->adj[3 * (size_t)f + (k + 1) % 3], n_ca = p->adj[3 * (size_t)f + (k + 2) % 3];
    uint32_t n_ad = p->adj[3 * (size_t)g + (kg + 1) % 3],
             n_db = p->adj[3 * (size_t)g + (kg + 2) % 3];
    tf[0] = c, tf[1] = a, tf[2] = d;
    tg[0] = d, tg[1] = b, tg[2] = c;
    uint32_t *af = p->adj + 3 * (size_t)f, *ag = p->adj + 3 * (size_t)g;
    af[0] = n_ca, af[1] = n_ad, af[2] = g;
    ag[0] = n_db, ag[1] = n_bc, ag[2] = f;
    repoint(p, n_ad, g, f);
    repoint(p, n_bc, f, g);
    p->vert_face[a] = f;
    p->vert_face[b] = g;
    p->vert_face[c] = f;
    p->vert_face[d] = f;
}

/* Swap edge k of face f if it is not locally Delaunay and the swap is allowed. */
static bool relax_edge(fill_patch *p, uint32_t f, int k)
{
    uint32_t g, q[4];
    int kg;
    if (!quad_of(p, f, k, &g, &kg, q))
        return false;
    const double *pa = p->xyz + 3 * (size_t)q[0], *pb = p->xyz + 3 * (size_t)q[1];
    if (vec3_angle(p->xyz + 3 * (size_t)q[2], pa, pb) +
            vec3_angle(p->xyz + 3 * (size_t)q[3], pa, pb) <=
        GEOB_PI + 1e-9)
        return false;
    if (!swap_allowed(p, q))
        return false;
    swap_edge(p, f, k, g, kg, q);
    return true;
}

/* Swap edge k of face f (of aspect ratio shape_f) where one of its two faces is a
 * sliver and the swap makes the worse of the two better (and is allowed). */
static bool unsliver_edge(fill_patch *p, uint32_t f, int k, double shape_f)
{
    uint32_t g, q[4];
    int kg;
    if (!quad_of(p, f, k, &g, &kg, q))
        return false;
    const double *pa = p->xyz + 3 * (size_t)q[0], *pb = p->xyz + 3 * (size_t)q[1],
                 *pc = p->xyz + 3 * (size_t)q[2], *pd = p->xyz + 3 * (size_t)q[3];
    double before = fmax(shape_f, vec3_triangle_shape(pb, pa, pd));
    if (!(before > FILL_SLIVER_SHAPE))
        return false;
    double after = fmax(vec3_triangle_shape(pc, pa, pd), vec3_triangle_shape(pd, pb, pc));
    if (!(after < before) || !swap_allowed(p, q))
        return false;
    swap_edge(p, f, k, g, kg, q);
    return true;
}

static double face_shape(const fill_patch *p, size_t f)
{
    const uint32_t *t = p->faces + 3 * f;
    return vec3_triangle_shape(p->xyz + 3 * (size_t)t[0], p->xyz + 3 * (size_t)t[1],
                               p->xyz + 3 * (size_t)t[2]);
}

size_t fill_unsliver(fill_patch *p)
{
    size_t total = 0;
    for (int sweep = 0; sweep < FILL_MAX_SWEEPS; sweep++) {
        size_t swaps = 0;
        for (size_t f = 0; f < p->n_faces; f++) {
            double shape_f = face_shape(p, f);
            for (int k = 0; k < 3; k++)
                if (unsliver_edge(p, (uint32_t)f, k, shape_f)) {
                    swaps++;
                    shape_f = face_shape(p, f); /* the swap rewrote f */
                }
        }
        total += swaps;
        if (!swaps)
            break;
    }
    return total;
}

/* Sweeps over every edge until none swaps. */
static void relax_all(fill_patch *p)
{
    for (int sweep = 0; sweep < FILL_MAX_SWEEPS; sweep++) {
        size_t swaps = 0;
        for (size_t f = 0; f < p->n_faces; f++)
            for (int k = 0; k < 3; k++)
                if (p->adj[3 * f + k] != FILL_NONE && p->adj[3 * f + k] > f)
                    swaps += relax_edge(p, (uint32_t)f, k);
        if (!swaps || p->refine_steps > p->shared->limits->refine_steps)
            break;
    }
}

/* Split face f at its centroid (room for one vertex and two faces reserved). */
static void split_face(fill_patch *p, uint32_t f, const double *c, double sigma_c)
{
    uint32_t *t = p->faces + 3 * (size_t)f;
    uint32_t i = t[0], j = t[1], k = t[2];
    uint32_t n_ij = p->adj[3 * (size_t)f], n_jk = p->adj[3 * (size_t)f + 1],
             n_ki = p->adj[3 * (size_t)f + 2];
    uint32_t v = (uint32_t)p->n_verts++;
    memcpy(p->xyz + 3 * (size_t)v, c, 3 * sizeof *c);
    p->sigma[v] = sigma_c;
    uint32_t f1 = (uint32_t)p->n_faces++, f2 = (uint32_t)p->n_faces++;
    /* f = (i, j, v), f1 = (j, k, v), f2 = (k, i, v) */
    t[2] = v;
    uint32_t *t1 = p->faces + 3 * (size_t)f1, *t2 = p->faces + 3 * (size_t)f2;
    t1[0] = j, t1[1] = k, t1[2] = v;
    t2[0] = k, t2[1] = i, t2[2] = v;
    uint32_t *a = p->adj + 3 * (size_t)f, *a1 = p->adj + 3 * (size_t)f1,
             *a2 = p->adj + 3 * (size_t)f2;
    a[0] = n_ij, a[1] = f1, a[2] = f2;
    a1[0] = n_jk, a1[1] = f2, a1[2] = f;
    a2[0] = n_ki, a2[1] = f, a2[2] = f1;
    repoint(p, n_jk, f, f1);
    repoint(p, n_ki, f, f2);
    p->vert_face[i] = f;
    p->vert_face[j] = f;
    p->vert_face[k] = f1;
    p->vert_face[v] = f;
}

/* Scale the rim's sigma up where the patch would get more than FILL_MAX_PATCH_VERTS
 * vertices: the rule makes triangles of about an equilateral's area at sigma, so the
 * patch would have about area / (sqrt(3)/4 sigma^2) / 2 vertices. */
static void cap_density(fill_patch *p)
{
    double area = 0, sigma = 0;
    for (size_t f = 0; f < p->n_faces; f++) {
        const uint32_t *t = p->faces + 3 * f;
        const double *a = p->xyz + 3 * (size_t)t[0], *b = p->xyz + 3 * (size_t)t[1],
                     *c = p->xyz + 3 * (size_t)t[2];
        area += vec3_triangle_area(a, b, c);
    }
    for (size_t v = 0; v < p->n_rim; v++)
        sigma += p->sigma[v] / (double)p->n_rim;
    double expected = area / (0.4330127 * sigma * sigma) / 2;
    if (!(sigma > 0) || !(expected > FILL_MAX_PATCH_VERTS))
        return;
    double scale = sqrt(expected / FILL_MAX_PATCH_VERTS);
    for (size_t v = 0; v < p->n_verts; v++)
        p->sigma[v] *= scale;
}

/* Whether the refinement has run away or failed to settle after `rounds` rounds; if so
 * `reason` says which. */
static bool refinement_refused(const fill_patch *p, int rounds, char *reason, size_t size)
{
    const fill_limits *limit = p->shared->limits;
    if (p->n_verts > limit->refined_verts)
        snprintf(reason, size,
                 "its refinement runs away: %zu vertices after %d rounds, more "
                 "than %zu",
                 p->n_verts, rounds, limit->refined_verts);
    else if (p->refine_steps > limit->refine_steps)
        snprintf(reason, size,
                 "its refinement does not settle: %zu steps after %d rounds, "
                 "more than %zu",
                 p->refine_steps, rounds, limit->refine_steps);
    else
        return false;
    return true;
}

geob_status fill_refine(fill_patch *p, double density, bool *refused, char *reason,
                        size_t reason_size)
{
    p->refine_steps = 0;
    cap_density(p);
    relax_all(p);
    int round = 0;
    for (; round < FILL_MAX_ROUNDS && !refinement_refused(p, round, reason, reason_size); round++) {
        size_t n_faces = p->n_faces, splits = 0;
        geob_status st = fill_patch_reserve(p, n_faces, 2 * n_faces);
        if (st)
            return st;
        for (size_t f = 0; f < n_faces; f++) {
            const uint32_t *t = p->faces + 3 * f;
            const double *corner[3] = {p->xyz + 3 * (size_t)t[0], p->xyz + 3 * (size_t)t[1],
                                       p->xyz + 3 * (size_t)t[2]};
            const double sigma[3] = {p->sigma[t[0]], p->sigma[t[1]], p->sigma[t[2]]};
            double c[3];
            for (int x = 0; x < 3; x++)
                c[x] = (corner[0][x] + corner[1][x] + corner[2][x]) / 3.0;
            double sigma_c = (sigma[0] + sigma[1] + sigma[2]) / 3.0;
            if (fill_wants_split(c, sigma_c, corner, sigma, density)) {
                split_face(p, (uint32_t)f, c, sigma_c);
                splits++;
                /* the split triangle's own edges first, as Liepa does */
                uint32_t f1 = (uint32_t)p->n_faces - 2, f2 = (uint32_t)p->n_faces - 1;
                relax_edge(p, (uint32_t)f, 0);
                relax_edge(p, f1, 0);
                relax_edge(p, f2, 0);
            }
        }
        if (!splits)
            break;
        relax_all(p);
    }
    *refused = refinement_refused(p, round, reason, reason_size);
    return GEOB_OK;
}
