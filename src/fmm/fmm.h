/*
 * Fast marching internals shared with the stages after it (sample, dissim, query) and
 * with the benchmarks: the workspace, one march with all its controls, and the
 * edge-graph Dijkstra that fast marching is measured against. Private to the library.
 */
#ifndef GEOB_FMM_H
#define GEOB_FMM_H

#include "core/index_heap.h"
#include "mesh/mesh.h"

#include <math.h>

/* Per-vertex state of a march, split by how often the march reads it, both indexed
 * by march number (mesh_stencils.rank). A state is this run's only if its stamp is
 * the workspace's `open` (in the heap) or open + 1 (settled); otherwise the vertex is
 * far (distance +inf) and the rest of its state is stale. */
typedef struct fmm_state {
    double dist;
    uint32_t stamp;
    uint32_t flags; /* FMM_BY_EDGE, FMM_LISTED */
} fmm_state;

/* How the value was reached: written with it, read by the updates from the vertex. */
typedef struct fmm_path {
    double sigma;     /* distance at the pseudo-source */
    uint32_t n_edges; /* m: edges of the path that produced dist */
    uint32_t n_rim;   /* m_h: of those, rim edges */
    geob_id pseudo;   /* pseudo-source (march number): the vertex where the path last bent */
} fmm_path;

#define FMM_BY_EDGE 1u /* dist came from an edge update */
#define FMM_LISTED 2u  /* the vertex is in ws->settled */

struct geob_fmm_workspace {
    const geob_mesh *mesh; /* the mesh it was made for, and the only one it marches on */
    size_t n_verts;
    uint32_t open;        /* stamp of this run's vertices in the heap (even); open + 1: settled */
    const geob_id *order; /* mesh->stencils.order and .rank */
    const geob_id *rank;
    fmm_state *state;
    fmm_path *path;
    index_heap heap;  /* keys are distances, ids march numbers */
    geob_id *settled; /* march numbers, in the order they were settled */
    size_t n_settled;
    mesh_stencils acute_only; /* built on the first run that asks for them */
};

/* Where a march to targets may go: the vertices that can lie on a short path to one of
 * them. Around each of FMM_FOCI foci g, an ellipse with foci source and g: u is
 * admitted when d(u) + d(g, u) < sum[g] for some g (sum[g] = -INFINITY: none), or
 * d(u) < radius. If every target t lies within r_g of its focus, sum[g] = d(g, source) +
 * 2 r_g admits every shortest path to t: on it, d(u) + d(g, u) <= d(u) + d(u, t) + r_g =
 * d(source, t) + r_g <= d(g, source) + 2 r_g. focus_dist by march number, FMM_FOCI a
 * vertex, rounded down (INFINITY: apart, or no such focus). */
enum { FMM_FOCI = 64 };
typedef struct fmm_corridor {
    const float *focus_dist;
    const float *sum;
    size_t first_active; /* sum[g] = -INFINITY below it */
    double radius;
} fmm_corridor;

/* How one march runs and when it stops. */
typedef struct fmm_march {
    const mesh_stencils *stencils; /* NULL: edges only (Dijkstra) */
    geob_fmm_update update;
    double stop_radius;           /* stop before settling a vertex farther than this */
    const uint8_t *is_target;     /* n_verts flags (by mesh vertex, as bound), or NULL */
    size_t n_targets;             /* stop once this many flagged vertices are settled... */
    double radius_after_targets;  /* ...and every vertex up to this distance (0: at once) */
    const double *bound;          /* n_verts: never settle v at bound[v] or beyond; or NULL */
    const fmm_corridor *corridor; /* settle only vertices it admits; or NULL */
} fmm_march;

/* One march from `source`. Afterwards fmm_settled_vertex() and fmm_settled_value()
 * list the settled vertices in order, and fmm_reached() etc. read any vertex. No
 * allocation. */
void fmm_run(const geob_mesh *mesh, geob_id source, const fmm_march *how, geob_fmm_workspace *ws);

/* One march from many seeds, seed k starting at values[k] (>= 0) as its own
 * pseudo-source: the distance field min_k values[k] + d(seeds[k], .). No allocation. */
void fmm_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                    size_t n_seeds, const fmm_march *how, geob_fmm_workspace *ws);

/* Whether the state of march number u is this run's. */
static inline bool fmm_state_current(const geob_fmm_workspace *ws, geob_id u)
{
    return (ws->state[u].stamp | 1u) == ws->open + 1;
}

/* Whether v (a mesh vertex, as in all calls below) was settled in this run (it may
 * have been reopened since, with a shorter value that stands). */
static inline bool fmm_reached(const geob_fmm_workspace *ws, geob_id v)
{
    geob_id u = ws->rank[v];
    return fmm_state_current(ws, u) && (ws->state[u].flags & FMM_LISTED);
}

/* Reading a finished march by mesh vertex id. */
typedef struct fmm_value {
    double dist;
    uint32_t n_edges; /* m */
    uint32_t n_rim;   /* m_h */
} fmm_value;

/* v's distance if this run reached it, else INFINITY. */
static inline double fmm_reached_dist(const geob_fmm_workspace *ws, geob_id v)
{
    return fmm_reached(ws, v) ? ws->state[ws->rank[v]].dist : INFINITY;
}

static inline fmm_value fmm_value_at(const geob_fmm_workspace *ws, geob_id u)
{
    return (fmm_value){ws->state[u].dist, ws->path[u].n_edges, ws->path[u].n_rim};
}

/* The value of v, which this run reached. */
static inline fmm_value fmm_reached_value(const geob_fmm_workspace *ws, geob_id v)
{
    return fmm_value_at(ws, ws->rank[v]);
}

/* The i-th vertex settled (i < ws->n_settled), and its value. */
static inline geob_id fmm_settled_vertex(const geob_fmm_workspace *ws, size_t i)
{
    return ws->order[ws->settled[i]];
}

static inline fmm_value fmm_settled_value(const geob_fmm_workspace *ws, size_t i)
{
    return fmm_value_at(ws, ws->settled[i]);
}

/* The march description for options `o` (taken already) on `mesh`; builds the
 * acute-only stencils into ws on first use. */
geob_status fmm_march_for(const geob_mesh *mesh, const geob_fmm_options *o, geob_fmm_workspace *ws,
                          fmm_march *how);

/* One row of geob_fmm_distance_many() from the march in ws: each target's distance
 * (INFINITY if not reached) and, if weight is not NULL, its path weight (0 if not). */
void fmm_fill_row(const geob_fmm_workspace *ws, const geob_id *targets, size_t n_targets,
                  double *dist, double *weight);

/* Called on the worker thread that marched from sources[row], while its workspace
 * still holds the march: the caller synchronises what it shares. */
typedef void (*fmm_row_fn)(void *user, size_t row, const geob_fmm_workspace *ws);

/* geob_fmm_distance_many() with a hook after each row (or NULL). */
geob_status fmm_many(const geob_mesh *mesh, const geob_id *sources, size_t n_sources,
                     const geob_id *targets, size_t n_targets, const geob_fmm_options *options,
                     double *dist, size_t ld_dist, double *weight, size_t ld_weight,
                     fmm_row_fn row_done, void *row_user);

/* Validated copy of the caller's options. */
geob_status fmm_take_options(const geob_fmm_options *user, geob_fmm_options *o);

#endif
