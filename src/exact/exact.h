/*
 * Exact polyhedral geodesics internals: the window, the workspace and one run, for the
 * public calls in exact.c, the path tracer in exact_path.c and the benchmark. Private to
 * the library.
 */
#ifndef GEOB_EXACT_H
#define GEOB_EXACT_H

#include "mesh/mesh.h"

#include <math.h>

#define EXACT_NIL 0xffffffffu

/* A face whose height over an edge is below this share of the edge is degenerate
 * (exact.c; exact_path.c finds the caps' vertices by it). */
#define EXACT_FLAT 1e-12
/* A pseudo-source this close to the far edge of one of its faces (share of the edge)
 * sends its window across that edge at once, and a point source this close to an edge
 * crosses it at once (exact.c); the trace follows it back the same way (exact_path.c). */
#define EXACT_NEAR_EDGE 1e-6

/* What a window is doing. */
enum {
    EXACT_QUEUED = 0, /* on its edge, waiting in the heap to cross its next face */
    EXACT_DONE = 1,   /* on its edge, propagated */
    EXACT_DEAD = 2,   /* trimmed away while queued: freed when the heap gives it back */
    EXACT_FREE = 3,   /* on the free list */
    EXACT_FRESH = 4   /* on its edge, just made, not yet in the heap */
};

/*
 * A window (Mitchell, Mount & Papadimitriou 1987; Surazhsky et al. 2005, section 3.1):
 * an interval [b0, b1] of edge `edge` whose points are reached straight from one
 * pseudo-source across the faces behind them, unfolded into one plane. In the edge's
 * chart (x from edge_verts[2 edge], along the edge; y > 0 on the side of `face`, the
 * face the rays arrive through) the pseudo-source's image is (sx, sy) with sy >= 0, so
 * the distance at x is sigma + sqrt((x - sx)^2 + sy^2). The windows of an edge form a
 * list sorted by b0 without overlaps: the lower envelope of everything that reached it.
 */
typedef struct exact_window {
    double b0, b1;
    double sx, sy;
    double sigma; /* distance of the pseudo-source from the source */
    geob_id edge;
    geob_id face;
    uint32_t next; /* the edge's list (the free list uses next); EXACT_NIL ends it */
    uint32_t state;
} exact_window;

/* The third vertex of a face in the chart of one of its edges: (cx, h), h >= 0. */
typedef struct exact_chart {
    double cx, h;
} exact_chart;

/* Heap entries: a window to propagate (key: the least distance it carries), or a
 * pseudo-source vertex to open (key: its distance). */
typedef struct exact_heap_entry {
    double key;
    uint32_t id;
    uint32_t is_vertex;
} exact_heap_entry;

struct geob_exact_workspace {
    const geob_mesh *mesh; /* the mesh it was made for; not owned */
    double *edge_len;      /* n_edges */
    exact_chart *chart;    /* n_faces by 3: corner k + 2 of face f in the chart of edge k */
    uint8_t *is_source;    /* n_verts: 1 where shortest paths may bend (see exact.c) */

    /* the last run */
    geob_id source; /* GEOB_NONE before the first run, and after a failed one */
    double stop_radius;
    double *dist;          /* n_verts: best distance found */
    double *opened;        /* n_verts: distance at which v was opened as a pseudo-source */
    uint32_t *head;        /* n_edges: first window of the edge's list */
    exact_window *win;     /* the window pool */
    size_t n_win, cap_win; /* slots used (live or free), allocated */
    uint32_t free_win;     /* free list */
    size_t n_live, peak_live;
    exact_heap_entry *heap;
    size_t heap_size, cap_heap, peak_heap;
    size_t n_created, n_propagated; /* windows kept on an edge, windows propagated */

    /* scratch of one insertion, grown as needed */
    uint32_t *over;     /* windows the new one overlaps */
    double *piece;      /* intervals, 2 doubles each */
    uint32_t *piece_of; /* window each interval belongs to (EXACT_NIL: the new one) */
    size_t cap_over, cap_piece;
    unsigned fan_depth; /* children crossing at once inside each other (fan_at_once) */

    /* per-vertex counts, made on first use: vertices by distance, and the counts */
    geob_ranked *by_dist;
    uint8_t *known;
    uint32_t *known_m, *known_m_h;
    uint32_t *target; /* cap_target: where each window goes when compacted */
    size_t cap_target;
};

/* One run from `source`: every vertex's distance into ws->dist, the windows left on the
 * edges for path tracing. Stops before opening anything farther than stop_radius.
 * GEOB_ENOMEM (with a message) if the pool cannot grow; GEOB_ELIMIT past 2^32 windows. */
geob_status exact_run(const geob_mesh *mesh, geob_id source, double stop_radius,
                      geob_exact_workspace *ws);

/* Vertices a run may stop at once they are settled. */
typedef struct exact_targets {
    const geob_id *id;
    size_t n;
} exact_targets;

/* exact_run() that also stops once every target is settled (NULL or none: as
 * exact_run()): then its stop radius is the farthest target's distance, so every
 * vertex within it is final (exact_reached()) and the targets among them. Looked at
 * every EXACT_TARGET_LOOK pops, so it may run a little past that point, never short. */
geob_status exact_run_to(const geob_mesh *mesh, geob_id source, const exact_targets *targets,
                         double stop_radius, geob_exact_workspace *ws);

/*
 * A run from many seeds: seeds[k] is opened as a pseudo-source at distance values[k]
 * (finite, >= 0), so that afterwards ws->dist[v] = min_k values[k] + d(seeds[k], v)
 * exactly, for every vertex v (n_verts values; INFINITY where no seed reaches, and
 * beyond stop_radius: values there are cleared). A repeated seed counts at its least
 * value. Stops before opening anything farther than stop_radius (> 0; INFINITY for
 * none): a value, not a distance from one seed, since the seeds start at their values.
 * No path tracing: ws then holds no single-source run (geob_exact_path() and
 * exact_trace() refuse it as "without a run"); trace from single runs (exact_run).
 * Cost: one run, whatever the number of seeds (they share one heap).
 * Errors, with their message written on the calling thread (call it on the thread that
 * entered the library, not from workers): GEOB_EINVAL for NULL arguments, no seeds, a
 * seed out of range, a value negative or not finite, stop_radius not > 0 (named; ws
 * untouched); GEOB_EMISMATCH for a ws of another mesh; GEOB_EMESH for a mesh with
 * errors; GEOB_ENOMEM; GEOB_ELIMIT past 2^32 windows (ws holds no run).
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
geob_status exact_run_seeded(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                             size_t n_seeds, double stop_radius, geob_exact_workspace *ws);

/* The counts m, m_h of the paths from the last single-source run (exact_run) to
 * targets (n_targets ids, at most n_verts of them, repeats allowed; NULL: every
 * vertex) into ws->known_m[v], ws->known_m_h[v], with ws->known[v] = 1 where set (0 at
 * the source; not set where ws->dist[v] is INFINITY, nor for other vertices), by
 * tracing in order of distance, each trace ending at the first vertex already known:
 * every vertex costs 2-4 times the run on scans. May rearrange the windows (the run's
 * lists stay valid for tracing). GEOB_EINVAL without a single-source run or with too
 * many targets; GEOB_ENOMEM; GEOB_EMESH if a trace fails (a bug); the message is
 * written on the calling thread. */
geob_status exact_vertex_counts(const geob_mesh *mesh, geob_exact_workspace *ws,
                                const geob_id *targets, size_t n_targets);

/* Whether the last run reached v: its value is final only up to the run's stop radius. */
static inline bool exact_reached(const geob_exact_workspace *ws, geob_id v)
{
    return ws->dist[v] < INFINITY && ws->dist[v] <= ws->stop_radius;
}

/* The distance the window carries to the point x of its edge. */
static inline double exact_window_dist(const exact_window *w, double x)
{
    double dx = x - w->sx;
    return w->sigma + sqrt(dx * dx + w->sy * w->sy);
}

/* Bytes the workspace holds now. */
size_t exact_workspace_bytes(const geob_exact_workspace *ws);

/* Where a path point is: at vertex v, or (v = GEOB_NONE) on edge e at x from its
 * first vertex. */
typedef struct exact_spot {
    geob_id v;
    geob_id e;
    double x;
} exact_spot;

/* What a traced path adds up to, and where its points go. */
typedef struct exact_sink {
    double *xyz;   /* room for cap points, written from the end (index n_total - 1 - k
                          for the k-th point traced, target first), or NULL */
    geob_id *ends; /* room for cap points' places, as xyz: the ends of the edge each
                          lies on, a vertex twice; or NULL */
    size_t cap;
    size_t n_total;  /* points the path has; known before writing (a counting pass) */
    size_t n_points; /* points traced so far */
    double length;
    uint32_t n_edges, n_rim;
    exact_spot last;
    double last_xyz[3];
    /* counts only: vertices whose counts are known (known[v] = 1, then known_m[v] and
     * known_m_h[v]) end the trace when it reaches them; or NULL */
    const uint8_t *known;
    const uint32_t *known_m, *known_m_h;
} exact_sink;

/* Trace the shortest path from target back to the run's source into sink. GEOB_EINVAL
 * if the target was not reached; GEOB_EMESH if the trace fails to arrive (a bug). */
/* GEOB_EINVAL for a NULL ws (the message ends with `hint`), GEOB_EMISMATCH for a
 * workspace made for another mesh; `stage` begins the message ("exact path"). */
geob_status exact_check_workspace(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                  const char *stage, const char *hint);

geob_status exact_trace(const geob_mesh *mesh, const geob_exact_workspace *ws, geob_id target,
                        exact_sink *sink);

#endif
