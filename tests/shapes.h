/*
 * Meshes of known shape for tests and benchmarks, with their analytic geodesics:
 * planar grids (regular, jittered, obtuse), an icosphere, an open cylinder, and a
 * plane with a square hole.
 */
#ifndef GEOB_TEST_SHAPES_H
#define GEOB_TEST_SHAPES_H

#include "geobound.h"

#define SHAPE_PI 3.14159265358979323846

/* A reproducible pseudo-random number in [0, 1). */
double shape_random(uint64_t *state);

/* The vertex nearest to (x, y, z) among the first n of the mesh (all of them with
 * shape_nearest_vertex), the first of equally near ones; 0 for an empty mesh. */
geob_id shape_nearest_vertex(const geob_mesh *mesh, double x, double y, double z);
geob_id shape_nearest_vertex_of(const geob_mesh *mesh, size_t n, double x, double y, double z);

/* nx by ny vertices on [0, width] x [0, height] in the plane z = 0; each cell split
 * by a diagonal (alternating when `alternate`); interior vertices moved by up to
 * `jitter` cell sizes at random (seeded). */
geob_mesh *shape_grid(size_t nx, size_t ny, double width, double height, double jitter,
                      int alternate, uint64_t seed);

/* Rows of vertices offset by half a spacing every other row, rows `dy` apart and
 * vertices `dx` apart: with dy < dx / 2 every triangle has an obtuse angle. */
geob_mesh *shape_obtuse_strip(size_t nx, size_t ny, double dx, double dy);

/* Icosahedron subdivided `levels` times, projected onto the sphere of `radius`. */
geob_mesh *shape_icosphere(int levels, double radius);

/* Open cylinder of `radius` and `height` around the z axis: n_around vertices per
 * ring, n_along rings. */
geob_mesh *shape_cylinder(size_t n_around, size_t n_along, double radius, double height);

/* Grid of n by n cells on [-half, half]^2 without the cells inside the square
 * [-hole, hole]^2 (hole a multiple of the cell size). Cells split by alternating
 * diagonals. */
geob_mesh *shape_holed_plane(size_t n, double half, double hole);

/* Shortest path length in the plane between p and q around the square obstacle
 * [-hole, hole]^2 (segments may touch the square's boundary). */
double square_hole_distance(const double *p, const double *q, double hole);

/* Whether that shortest path runs along a side of the square (not only touching a
 * corner), for a length of at least `min_run`. */
int square_hole_path_hugs(const double *p, const double *q, double hole, double min_run);

/* `mesh` without the faces whose three vertices are all flagged in `inside`: every
 * vertex stays (those inside, unreferenced), so ids agree with `mesh`. Holes that
 * meet at a vertex make it non-manifold: then the mesh is read with
 * allow_nonmanifold, and *nonmanifold (if not NULL) is set. NULL when out of memory
 * or refused. */
geob_mesh *shape_punch(const geob_mesh *mesh, const uint8_t *inside, int *nonmanifold);

/* Every triangle split into four at its edge midpoints: a closed mesh stays closed,
 * the new vertices are flat (angle sum 2 pi), the surface is unchanged. Read with
 * `options` (NULL: defaults); NULL when out of memory or refused. */
geob_mesh *shape_subdivide(const geob_mesh *mesh, const geob_mesh_options *options);

/* `mesh` and a triangle of its own on three new vertices (`corners`, 3 x 3, after the
 * mesh's): its face comes last. NULL when out of memory or refused. */
geob_mesh *shape_with_triangle(const geob_mesh *mesh, const double corners[9]);

/* One triangle whose vertex 2 has a NaN coordinate, kept with that error
 * (keep_invalid): what every stage must refuse with GEOB_EMESH. */
geob_mesh *shape_nonfinite_triangle(void);

#endif
