/*
 * Vectors of three doubles, the one spelling of them every stage uses.
 */
#ifndef GEOB_VEC3_H
#define GEOB_VEC3_H

#include <math.h>

static inline void vec3_sub(const double *a, const double *b, double *out)
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

static inline double vec3_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void vec3_cross(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double vec3_norm(const double *a)
{
    return sqrt(vec3_dot(a, a));
}

/* (b - a) x (c - a): the normal of triangle a, b, c, as long as twice its area. */
static inline void vec3_normal(const double *a, const double *b, const double *c, double *out)
{
    double u[3], w[3];
    vec3_sub(b, a, u);
    vec3_sub(c, a, w);
    vec3_cross(u, w, out);
}

static inline double vec3_triangle_area(const double *a, const double *b, const double *c)
{
    double n[3];
    vec3_normal(a, b, c, n);
    return 0.5 * vec3_norm(n);
}

/* The angle at the corner `at` between the directions to a and to b, in [0, pi]: from
 * the cross and the dot product (atan2), accurate for thin corners too. */
static inline double vec3_angle(const double *at, const double *a, const double *b)
{
    double u[3], w[3], cr[3];
    vec3_sub(a, at, u);
    vec3_sub(b, at, w);
    vec3_cross(u, w, cr);
    return atan2(vec3_norm(cr), vec3_dot(u, w));
}

/* |p - q|. */
static inline double vec3_dist(const double *p, const double *q)
{
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* The aspect ratio R / (2 r) of triangle (a, b, c) (circumradius over twice the
 * inradius): 1 for an equilateral one, INFINITY for a flat one. */
static inline double vec3_triangle_shape(const double *a, const double *b, const double *c)
{
    double ab = vec3_dist(a, b), bc = vec3_dist(b, c), ca = vec3_dist(c, a);
    double s = 0.5 * (ab + bc + ca), area = vec3_triangle_area(a, b, c);
    double q = ab * bc * ca * s / (8 * area * area);
    return q >= 1 ? q : area > 0 ? 1 : INFINITY; /* 1: rounding below the equilateral */
}

#endif
