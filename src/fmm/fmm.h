/*
 * Fast marching internals shared with the stages after it (sample, dissim, query) and
 * with the benchmarks: the workspace, one march with all its controls, and the
 * edge-graph Dijkstra that fast marching is measured against. Private to the library.
 */
#ifndef GEOB_FMM_H
#define GEOB_FMM_H

#include "mesh/mesh.h"

/* Per-vertex state of a march, packed so that one vertex is one cache access.
 * Entries are this run's only if stamp == the workspace's run; otherwise the vertex
 * is far (distance +inf). */
typedef struct fmm_node {
    double dist;
    double sigma;      /* distance at the pseudo-source */
    uint32_t stamp;
    uint32_t pos;      /* index in the heap, or FMM_SETTLED */
    uint32_t n_edges;  /* m: edges of the path that produced dist */
    uint32_t n_rim;    /* m_h: of those, rim edges */
    geob_id pseudo;    /* pseudo-source: the vertex where the path last bent */
    uint32_t flags;    /* FMM_BY_EDGE, FMM_LISTED */
} fmm_node;

#define FMM_SETTLED 0xffffffffu
#define FMM_BY_EDGE 1u /* dist came from an edge update */
#define FMM_LISTED 2u  /* the vertex is in ws->settled */

typedef struct fmm_heap_entry {
    double key;
    geob_id v;
} fmm_heap_entry;

struct geob_fmm_workspace {
    const geob_mesh *mesh; /* the mesh it was made for, and the only one it marches on */
    size_t n_verts;
    uint32_t run;
    fmm_node *node;
    fmm_heap_entry *heap;  /* 4-ary min-heap, keys inline */
    size_t heap_size;
    geob_id *settled;      /* vertices in the order they were settled */
    size_t n_settled;
    mesh_stencils acute_only; /* built on the first run that asks for them */
};

/* How one march runs and when it stops. */
typedef struct fmm_march {
    const mesh_stencils *stencils; /* NULL: edges only (Dijkstra) */
    geob_fmm_update update;
    double stop_radius;            /* stop before settling a vertex farther than this */
    const uint8_t *is_target;      /* n_verts flags, or NULL */
    size_t n_targets;              /* stop once this many flagged vertices are settled */
    const double *bound;           /* n_verts: never settle v at bound[v] or beyond; or NULL */
} fmm_march;

/* One march from `source`. Afterwards ws->settled lists the settled vertices, and
 * fmm_settled_dist() etc. read their values. No allocation. */
void fmm_run(const geob_mesh *mesh, geob_id source, const fmm_march *how, geob_fmm_workspace *ws);

/* One march from many seeds, seed k starting at values[k] (>= 0) as its own
 * pseudo-source: the distance field min_k values[k] + d(seeds[k], .). No allocation. */
void fmm_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                    size_t n_seeds, const fmm_march *how, geob_fmm_workspace *ws);

static inline bool fmm_is_settled(const geob_fmm_workspace *ws, geob_id v)
{
    const fmm_node *n = &ws->node[v];
    return n->stamp == ws->run && n->pos == FMM_SETTLED;
}

/* Whether v was settled in this run (it may have been reopened since, with a
 * shorter value that stands). */
static inline bool fmm_reached(const geob_fmm_workspace *ws, geob_id v)
{
    const fmm_node *n = &ws->node[v];
    return n->stamp == ws->run && (n->flags & FMM_LISTED);
}

/* The march description for options `o` (taken already) on `mesh`; builds the
 * acute-only stencils into ws on first use. */
geob_status fmm_march_for(const geob_mesh *mesh, const geob_fmm_options *o,
                          geob_fmm_workspace *ws, fmm_march *how);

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
