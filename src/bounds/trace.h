/*
 * Paths traced down a fast-marching distance field, whose lengths are certified upper
 * bounds of the geodesic on the mesh (each segment of the polyline lies in a face or
 * along an edge, so the polyline is a path on the surface). Private to the library.
 */
#ifndef GEOB_TRACE_H
#define GEOB_TRACE_H

#include "mesh/mesh.h"

/* Scratch for tracing on one mesh (the faces of every vertex and edge, and the state of
 * the last-resort edge search): O(n_faces + n_verts). One per thread. */
typedef struct trace_workspace trace_workspace;

/* GEOB_OK; GEOB_EINVAL for a NULL argument; GEOB_ENOMEM (*ws then NULL). */
geob_status trace_workspace_create(const geob_mesh *mesh, trace_workspace **ws);
void trace_workspace_free(trace_workspace *ws); /* NULL: nothing */

/*
 * Trace a path on the mesh from vertex `from` to vertex `source`, descending `dist`
 * (n_verts values of a march from `source`: finite on source's component, 0 at the
 * source). *length receives the length of the traced polyline: a path on the
 * surface, so it is >= the exact geodesic distance whatever the errors of `dist`
 * (a corrupted field gives a longer path, never a wrong bound). *n_steps, if not NULL,
 * the number of segments. INFINITY (and 0 segments) when `from` is not reachable:
 * dist[from] not finite (or NaN), or `from` in another component than `source`.
 * 0 when from == source. No allocation. `source` and `from` < n_verts (asserted);
 * ws from trace_workspace_create(mesh).
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
void trace_path_length(const geob_mesh *mesh, const double *dist, geob_id source, geob_id from,
                       trace_workspace *ws, double *length, size_t *n_steps);

/*
 * The traced length from every vertex at once: upper[v] for all v (n_verts values,
 * caller-allocated), each a certified upper bound as above. Vertices are traced in
 * order of increasing dist. With reuse_after > 0, a trace may end, after at least
 * `reuse_after` segments and while dist there is at least reuse_after mean edge lengths,
 * on the traces of vertices of lower dist (by a quarter of reuse_after mean edge
 * lengths; see trace.c): at such a vertex, adding its length; from a point of an edge,
 * straight within one of the edge's faces to such a corner (adding its length) or to
 * where that corner's path leaves it across the same face (adding the rest). Of the ways
 * met before 2 reuse_after segments (or the first after that), the shortest whole path
 * is kept, so every value is a path's length; it may be longer or shorter than
 * trace_path_length's (mean excess over exact geodesics on a 100K-vertex plane: 6e-4 for
 * reuse_after 8, 1e-4 for 16). Cost: about 2 reuse_after steps per vertex.
 * reuse_after = 0 traces every vertex to the source and gives exactly
 * trace_path_length's values. Unreachable vertices get INFINITY, the source 0.
 * @return GEOB_OK; GEOB_EINVAL for a NULL argument or source >= n_verts; GEOB_EMESH for a
 *         mesh with errors; GEOB_ENOMEM. On failure upper is untouched.
 * Threads: n_threads OpenMP threads (0 = all); the result does not depend on their
 * number. Any number of calls at once on one mesh.
 */
geob_status trace_field(const geob_mesh *mesh, const double *dist, geob_id source,
                        size_t reuse_after, int n_threads, double *upper);

#endif
