/*
 * Hole filling: the patch of one rim loop while it is made (triangulated, refined,
 * faired), and the steps that make it. Private to the library.
 *
 * A patch has its own local vertex ids: the loop's vertices first (0..n_rim-1, in the
 * patch's order, which runs each rim edge against the scan face beside it, so that
 * patch and scan are oriented alike), then the vertices the refinement adds. Faces
 * keep their neighbours across each edge (FILL_NONE across a rim edge), so that
 * splits and swaps are local.
 */
#ifndef GEOB_FILL_H
#define GEOB_FILL_H

#include "mesh/mesh.h"

#define FILL_NONE 0xffffffffu
/* Longest polygon the O(n^3) programme takes before a split. Measured on circular
 * loops, one core (docs/fill.md): unsplit, 0.009 s at 100 vertices, 0.16 s at 200,
 * 0.46 s at 300, 1.3 s at 500; split at 200, loops of 1,000 / 2,000 / 3,000 edges take
 * 0.17 / 0.37 / 0.45 s (at 100: 0.05 s for 1,000, at 400: 1.0 s). */
#define FILL_MAX_DP_VERTS 200
/* Room for the words on a patch's first crossing. */
#define FILL_CROSSING_SIZE 48

/* The bounds on a fill's work, so that no input keeps it busy for long (docs/fill.md):
 * a patch that passes one is refused and its loop left open with the reason. Each was
 * set after a fuzzed form file whose load ran 7 to 60 s and more, with its headroom
 * measured on bench_fill (cylinder disks of up to 29,269 vertices, the real scans'
 * loops, the evaluation cases' holes). */
typedef struct fill_limits {
    /* fill_refine.c: vertices, past which a refinement has run away from its density
     * cap (30,000; bench_fill's largest patch ends at 29,269) */
    size_t refined_verts;
    /* fill_refine.c: edges tried plus steps around vertices (bench_fill's 394 patches:
     * at most 2.7 million, 91 a vertex; this is about 0.3 s where it binds) */
    size_t refine_steps;
    /* fill_fair.c: entries of the normal equations per unknown, before merging, and
     * CHOLMOD's flop count over n^1.5 for n unknowns (nested dissection's growth;
     * bench_fill's 263 fairings: at most 49 and 206; at 30,000 unknowns the flop
     * limit is about 1e10, some 2 s) */
    size_t fair_entries;
    double fair_flops;
    /* fill_check.c: candidates one crossing check visits (bench_fill's 400 checks: at
     * most 2.3 million, 53 a patch face) */
    size_t check_visits;
    /* fill_join.c: cells of all the strip programmes of one fill, the search for loops
     * to join (50 million, about 0.5 s; 0: no loop is joined) */
    size_t join_cells;
} fill_limits;

/* The bounds geob_fill_create() obeys. */
extern const fill_limits fill_default_limits;

/* geob_fill_create() under other bounds: for the tests that lower one to reach its
 * refusal. */
geob_status fill_create_limited(const geob_mesh *scan, const geob_fill_options *options,
                                const fill_limits *limits, geob_fill **fill);

/* Edges between two rim vertices of the scan that patches already have, as keys
 * lo << 32 | hi of scan ids: an open-addressing set (0 = empty slot). */
typedef struct fill_pairs {
    size_t n, cap; /* cap a power of two, or 0 */
    uint64_t *key;
} fill_pairs;

/* The scan's faces by the cells of a uniform grid their boxes cover, built once per
 * fill so that each patch's crossing check visits the faces near it only (fill_check.c).
 * Cells of two mean edge lengths, at most FILL_INDEX_MAX a side, coarsened until a face
 * is held in 16 cells on average. Its stamps make it one thread's at a time. */
typedef struct fill_scan_index {
    double lo[3], cell;
    int dims[3];
    size_t n_cells;
    size_t *cell_start; /* n_cells + 1, CSR into cell_face; NULL: no index */
    uint32_t *cell_face;
    uint32_t *stamp; /* n_faces: the round that listed the face last */
    uint32_t round;
} fill_scan_index;

geob_status fill_scan_index_build(const geob_mesh *scan, fill_scan_index *ix);
void fill_scan_index_release(fill_scan_index *ix);

/* The faces of the patches made so far, which later patches are checked against: 9
 * coordinates a face, and the scan ids of its corners (GEOB_NONE for a new vertex). */
typedef struct fill_made {
    size_t n, cap;
    double *xyz;
    geob_id *v;
} fill_made;

/* What the patches of one fill share: the bounds on their work, the edges between rim
 * vertices that patches already have, the scan's faces by cell, the patches made. */
typedef struct fill_shared {
    const fill_limits *limits;
    fill_pairs taken;
    fill_scan_index index;
    fill_made made;
} fill_shared;

typedef struct fill_patch {
    const geob_mesh *scan;
    fill_shared *shared; /* the fill's, for every patch of it */
    size_t n_rim;        /* loop vertices: local ids 0..n_rim-1 */
    geob_id *rim;        /* n_rim scan ids of the loop vertices, in patch order */
    geob_id *rim_face;   /* n_rim: the scan face beside edge rim[q] - rim[q + 1] (the
                               one the rim walk held on an edge of 3+ faces), or NULL:
                               each edge's first face */
    size_t n_verts, cap_verts;
    double *xyz;         /* n_verts by 3 */
    double *sigma;       /* n_verts: the edge length wanted around each vertex */
    uint32_t *vert_face; /* n_verts: a face at the vertex */
    size_t n_faces, cap_faces;
    uint32_t *faces;                   /* n_faces by 3 local ids; edge k joins corners k and k+1 */
    uint32_t *adj;                     /* n_faces by 3: the face across edge k, or FILL_NONE */
    size_t refine_steps;               /* the refinement's work so far (edges tried, steps around
                               vertices), which fill_refine() bounds */
    size_t n_crossings;                /* face pairs where the finished patch crosses the scan or
                               itself (kept: geob_fill_options.keep_crossing) */
    size_t n_on_scan;                  /* of those, patch faces lying on scan faces, and the */
    geob_id on_scan_face;              /* first such scan face */
    char crossing[FILL_CROSSING_SIZE]; /* the first of them, or "" */
} fill_patch;

/* A patch kept: its rim edges into shared->taken, its faces into shared->made (so that
 * the patches after it are checked against it). GEOB_ENOMEM. */
geob_status fill_shared_add_patch(fill_shared *shared, const fill_patch *p);
void fill_shared_release(fill_shared *shared);

/* An empty patch for the scan loop `loop_verts` (n closed-loop vertices; loop_faces:
 * n scan faces, the one beside each edge loop_verts[q] - loop_verts[q + 1], or NULL):
 * rim ids in patch order, their coordinates and sigma. GEOB_ENOMEM with a message. */
geob_status fill_patch_init(fill_patch *p, const geob_mesh *scan, const geob_id *loop_verts,
                            const geob_id *loop_faces, size_t n, bool reverse);
void fill_patch_release(fill_patch *p);

/* Room for `more` vertices / faces. */
geob_status fill_patch_reserve(fill_patch *p, size_t more_verts, size_t more_faces);

/* The scan's edge u-v, or GEOB_NONE. */
geob_id fill_scan_edge(const geob_mesh *scan, geob_id u, geob_id v);
/* The scan face on vertices a, b and c, in any order, or GEOB_NONE. */
geob_id fill_scan_face(const geob_mesh *scan, geob_id a, geob_id b, geob_id c);

/* Whether the patch may not have an edge between its rim vertices a and b: the scan
 * has that edge (it would get a third face), or another patch has it (only possible
 * between two vertices that several loops, or parts of one, pass: bow-ties, and the
 * ends of non-manifold edges that rim walks cross). */
bool fill_rim_pair_taken(const fill_patch *p, uint32_t a, uint32_t b);

/* Record the patch's edges between two rim vertices in `taken`. GEOB_ENOMEM. */
geob_status fill_pairs_add_patch(fill_pairs *taken, const fill_patch *p);
void fill_pairs_release(fill_pairs *taken);

/* Triangulate the patch's polygon (faces and adjacency). On a loop that cannot be
 * triangulated without reusing a scan edge, returns GEOB_OK with p->n_faces = 0 and
 * `reason` written. fill_triangulate.c. */
geob_status fill_triangulate(fill_patch *p, size_t max_dp, char *reason, size_t reason_size);

/* The total area of the patch's faces. fill_triangulate.c. */
double fill_patch_area(const fill_patch *p);

/* A strip's area, and its mean fold angle (0 flat, pi folded back) against the scan
 * faces beside each loop's rim edges. */
typedef struct fill_strip {
    double area, fold[2];
} fill_strip;

/* Triangulate the strip between the patch's two loops: local ids 0..n_first-1 the
 * first loop's, n_first..n_rim-1 the second's, each in its patch order (a tube joining
 * two loops that bound one missing region). The least total area, from the closest
 * pair of vertices; area = INFINITY and p->n_faces = 0 where every strip would use an
 * edge the scan or another patch has. fill_triangulate.c. */
geob_status fill_triangulate_strip(fill_patch *p, size_t n_first, fill_strip *strip);

/* Liepa's refinement with edge relaxation. A refinement that runs away (past twice
 * the density cap) or does not settle (past its work budget) is stopped with *refused
 * and `reason`. fill_refine.c. */
geob_status fill_refine(fill_patch *p, double density, bool *refused, char *reason,
                        size_t reason_size);

/* A patch face whose aspect ratio R / (2 r) passes this is a sliver, which
 * fill_unsliver() swaps away where it can. The evaluation cases' worst patch faces
 * after fairing are 1.8-74 (docs/fill.md), so it leaves them as they are; the range
 * scans' reach 1e4-1e8, where a faired vertex lands almost on a rim edge. */
#define FILL_SLIVER_SHAPE 100

/* Swaps the interior edges of slivers of a finished patch (refined, faired or not)
 * where the swap makes the worse of the two faces better, until none does (each swap
 * lowers the pair's worst, so the sweeps end; capped all the same). Rim edges never
 * swap, nor does an edge that would exist twice or fold its quad. Returns how many
 * swaps were made. fill_refine.c. */
size_t fill_unsliver(fill_patch *p);

/* How a fairing ended. */
typedef enum fill_fairing {
    FILL_FAIRED,       /* the patch's new vertices moved */
    FILL_NOT_DEFINITE, /* the system could not be solved: the patch is left as it was */
    FILL_DEGENERATE    /* the system is far denser than a patch of well-shaped triangles
                        * gives (a fan of thousands of slivers): not factorised, the patch
                        * left as it was, and `reason` says so */
} fill_fairing;

/* Bi-Laplacian fairing of the vertices the refinement added. fill_fair.c. */
geob_status fill_fair(fill_patch *p, bool cotangent, int fixed_rings, fill_fairing *outcome,
                      char *reason, size_t reason_size);

/* What a crossing check found: the face pairs where the patch crosses the scan or
 * itself; of those, the pairs where a patch face lies on a scan face (coplanar and
 * overlapping: the patch of a flat scan's outer border covers the scan), the first
 * such scan face; unless the check would have passed fill_limits.check_visits
 * (too_uneven: not made, the patch refused). */
typedef struct fill_crossings {
    size_t n_pairs, n_on_scan;
    geob_id on_scan_face;
    bool too_uneven;
    bool partial; /* the count stopped early (fill_check.c): n_pairs is a lower bound */
} fill_crossings;

/* Count the pairs where the patch crosses the scan or itself; the first into `what`
 * ("it crosses scan face 2518", "it crosses itself"), or why the check was not made;
 * "" when neither. fill_check.c. */
geob_status fill_count_crossings(const fill_patch *p, fill_crossings *found, char *what,
                                 size_t what_size);

/* Whether the patch should run the loop v (n vertices; faces: the scan face beside
 * each edge, or NULL) backwards to be oriented like the scan. fill.c. */
bool fill_loop_runs_with_scan(const geob_mesh *scan, const geob_id *v, const geob_id *faces,
                              size_t n);

/* Refine, fair and check the triangulated patch (fill.c); *refused, with `reason`,
 * where it cannot be finished or is not kept (geob_fill_options.keep_crossing). */
geob_status fill_finish_patch(fill_patch *p, const geob_fill_options *o, bool *refused,
                              char *reason, size_t size);

/* Join the loops that together bound one missing region (fill_join.c): for each pair
 * joined, partner[a] = b and partner[b] = a (SIZE_MAX for the others; n_rim_loops
 * entries), and their finished patch, which the caller then owns, into joined[a] (a
 * the lower id); its rim edges are added to shared->taken. */
geob_status fill_join_loops(const geob_mesh *scan, const geob_fill_options *o, fill_shared *shared,
                            size_t *partner, fill_patch *joined);

/* Room for one loop's reason. */
#define FILL_REASON_SIZE 160

/* What the fill did with one loop, as a file keeps it (the form file, docs/formats.md):
 * with the patches' vertices and faces, all a load needs to restore the fill without
 * filling again. The strings end in NUL and are padded with NULs. */
typedef struct fill_loop_record {
    size_t n_verts_added, n_faces_added;
    size_t crossings; /* face pairs where the loop's patches cross */
    size_t partner;   /* the loop joined to it by one patch, or GEOB_FILL_NO_LOOP */
    int filled;
    char reason[FILL_REASON_SIZE];
    char crossing[FILL_CROSSING_SIZE];
} fill_loop_record;

/* Loop k's record; k < geob_fill_n_loops(fill). */
void fill_loop_record_get(const geob_fill *fill, size_t k, fill_loop_record *out);

/* The fill of `scan` from its records: one a rim loop of the scan, then the vertices the
 * patches added (n_new_verts by 3) and their faces (n_new_faces by 3, ids into the
 * filled mesh, whose vertices are the scan's then the new ones). Records that disagree
 * with the scan or with each other give GEOB_ECORRUPT, saying where. */
geob_status fill_restore(const geob_mesh *scan, const fill_loop_record *loops, size_t n_loops,
                         const double *new_xyz, size_t n_new_verts, const geob_id *new_faces,
                         size_t n_new_faces, geob_fill **out);

/* How a loop's reason starts (after "open chain, ... but " for a chain) where the loop
 * is a fin's rim, not a hole (fill.c, repeats_scan_face): geob_fill_n_fins counts them. */
#define FILL_FIN_REASON "a fin, not a hole"

#endif
