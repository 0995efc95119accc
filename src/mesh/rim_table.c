/*
 * The rim edges of a mesh and the Euclidean distances between every two of them: the
 * segdist(e, f) of the rim lower bound (DESIGN.md, "tight" mode), which a path that
 * leaves the mesh through rim edge e and comes back through f must cover at least.
 *
 * Distances are stored as floats rounded down, so that what is read is never more
 * than the true distance: the bound built from them stays a bound. The table takes
 * 4 R^2 bytes for R rim edges; past RIM_TABLE_MAX_BYTES it is not stored and
 * mesh_rim_gap() computes each distance when asked.
 * Cost: O(R^2) segment-segment distances, about 30 ns each.
 * The rim term built from them is in bounds/bounds.c.
 */
#include "mesh/mesh.h"
#include "core/vec3.h"

#include <math.h>
#include <string.h>

#define RIM_TABLE_MAX_BYTES ((size_t)256 << 20)

static double clamp01(double x)
{
    return x < 0 ? 0 : x > 1 ? 1 : x;
}

/* Distance between segments p0-p1 and q0-q1: minimise |p(s) - q(t)| over the unit
 * square, first unconstrained, then clamped edge by edge (the minimum of a convex
 * quadratic over a square lies where one of the clamps is tight). */
static double segment_distance(const double *p0, const double *p1, const double *q0,
                               const double *q1)
{
    double d1[3], d2[3], r[3];
    for (int k = 0; k < 3; k++) {
        d1[k] = p1[k] - p0[k];
        d2[k] = q1[k] - q0[k];
        r[k] = p0[k] - q0[k];
    }
    double a = vec3_dot(d1, d1), e = vec3_dot(d2, d2), f = vec3_dot(d2, r);
    double s, t;
    if (a <= 0 && e <= 0) {
        s = t = 0;
    } else if (a <= 0) {
        s = 0;
        t = clamp01(f / e);
    } else {
        double c = vec3_dot(d1, r);
        if (e <= 0) {
            t = 0;
            s = clamp01(-c / a);
        } else {
            double b = vec3_dot(d1, d2), denom = a * e - b * b;
            s = denom > 0 ? clamp01((b * f - c * e) / denom) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = clamp01(-c / a);
            } else if (t > 1) {
                t = 1;
                s = clamp01((b - c) / a);
            }
        }
    }
    double gap[3];
    for (int k = 0; k < 3; k++)
        gap[k] = r[k] + s * d1[k] - t * d2[k];
    return vec3_norm(gap);
}

static double rim_edge_distance(const geob_mesh *mesh, const mesh_rim_table *t, size_t e, size_t f)
{
    const double *x = mesh->xyz;
    return segment_distance(x + 3 * t->ends[2 * e], x + 3 * t->ends[2 * e + 1],
                            x + 3 * t->ends[2 * f], x + 3 * t->ends[2 * f + 1]);
}

/* The largest float not above d. */
static float float_below(double d)
{
    float g = (float)d;
    return (double)g > d ? nextafterf(g, 0.0f) : g;
}

geob_status mesh_rim_table_build(const geob_mesh *mesh, mesh_rim_table *out)
{
    mesh_rim_table t = {0};
    size_t n = mesh->n_rim_edges, cells;
    t.ends = geob_alloc_array(n + 1, 2 * sizeof *t.ends);
    t.len = geob_alloc_array(n + 1, sizeof *t.len);
    if (!t.ends || !t.len) {
        mesh_rim_table_release(&t);
        return geob_fail(GEOB_ENOMEM, "%s: no memory for %zu rim edges", mesh->name, n);
    }
    for (size_t e = 0; e < mesh->n_edges; e++)
        if (mesh->edge_n_faces[e] == 1) {
            geob_id u = mesh->edge_verts[2 * e], v = mesh->edge_verts[2 * e + 1];
            t.ends[2 * t.n] = u;
            t.ends[2 * t.n + 1] = v;
            t.len[t.n++] = vec3_dist(mesh->xyz + 3 * u, mesh->xyz + 3 * v);
        }
    if (geob_mul_ok(n, n, &cells) && cells <= RIM_TABLE_MAX_BYTES / sizeof(float)) {
        if (!(t.gap = geob_alloc_array(cells ? cells : 1, sizeof *t.gap))) {
            mesh_rim_table_release(&t);
            return geob_fail(GEOB_ENOMEM, "%s: no memory for the distances of %zu rim edges",
                             mesh->name, n);
        }
        for (size_t e = 0; e < n; e++) {
            t.gap[e * n + e] = 0;
            for (size_t f = e + 1; f < n; f++)
                t.gap[e * n + f] = t.gap[f * n + e] =
                    float_below(rim_edge_distance(mesh, &t, e, f));
        }
    }
    *out = t;
    return GEOB_OK;
}

double mesh_rim_gap(const geob_mesh *mesh, const mesh_rim_table *t, size_t e, size_t f)
{
    return t->gap ? (double)t->gap[e * t->n + f] : rim_edge_distance(mesh, t, e, f);
}

void mesh_rim_table_release(mesh_rim_table *t)
{
    GEOB_FREE_ALL(t->ends, t->len, t->gap);
    memset(t, 0, sizeof *t);
}
