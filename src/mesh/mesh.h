/*
 * The mesh object and what builds it. Private to the library.
 *
 * A mesh is built in two steps: a reader (ply_read.c, off_read.c, obj_read.c,
 * stl_read.c) or geob_mesh_create() fills a mesh_data with vertices and polygons as the
 * input says, each with where it came from (line or byte offset); mesh_finish() then
 * checks it, builds the topology and the fast-marching stencils, and records every
 * problem.
 */
#ifndef GEOB_MESH_H
#define GEOB_MESH_H

#include "core/core.h"
#include "core/vec3.h"

#include <pthread.h>
#include <stdatomic.h>

/* ---- what a reader produces --------------------------------------------- */

typedef enum mesh_loc_kind {
    MESH_LOC_NONE = 0, /* arrays: messages name the element only */
    MESH_LOC_LINE = 1, /* text formats: 1-based line numbers */
    MESH_LOC_BYTE = 2  /* binary formats: byte offsets from the start of the file */
} mesh_loc_kind;

typedef struct mesh_problem {
    geob_problem_kind kind;
    int is_error;
    geob_id element, other;
    char *message;
} mesh_problem;

/* Problems found while reading and checking: every one counted, the first
 * GEOB_PROBLEMS_RECORDED of each kind kept with a message. */
typedef struct mesh_problems {
    size_t count[GEOB_PROBLEM_KIND_COUNT];
    size_t n_recorded, cap_recorded;
    mesh_problem *recorded;
    size_t n_errors;
    bool out_of_memory; /* a message could not be stored; reported by mesh_finish */
} mesh_problems;

typedef struct mesh_data {
    const char *name; /* file name for messages; not owned */
    mesh_loc_kind loc_kind;
    int index_base; /* how the input numbers vertices in messages: 0, or 1 (OBJ) */
    size_t n_verts, cap_verts;
    double *xyz;        /* n_verts by 3 */
    uint64_t *vert_loc; /* n_verts locations */
    size_t n_polygons;  /* polygons seen, including those left out */
    size_t n_tris, cap_tris;
    int64_t *tris;       /* n_tris by 3 vertex indices as read (0-based, unchecked) */
    geob_id *faces;      /* or n_tris by 3 as ids, taken over (mesh_data_take_arrays) */
    size_t *tri_polygon; /* polygon each triangle came from */
    uint64_t *tri_loc;   /* location of that polygon */
    int64_t *polygon;    /* the polygon a reader is reading (mesh_data_polygon_room) */
    size_t cap_polygon;
    mesh_problems problems;
} mesh_data;

void mesh_data_init(mesh_data *md, const char *name, mesh_loc_kind loc_kind);
void mesh_data_release(mesh_data *md);

/* Room for this many more vertices / triangles (readers that know counts call these
 * once, so the adds below never reallocate). GEOB_ENOMEM with a message. */
geob_status mesh_data_reserve(mesh_data *md, size_t more_verts, size_t more_tris);

/* Room for a polygon of n indices in md->polygon (kept between polygons).
 * GEOB_ENOMEM with a message. */
geob_status mesh_data_polygon_room(mesh_data *md, size_t n);

geob_status mesh_data_add_vertex(mesh_data *md, double x, double y, double z, uint64_t loc);

/* Add one polygon of n 0-based indices, fan-triangulated from its first vertex.
 * Indices are checked later, by mesh_finish(); a polygon of fewer than 3 vertices is
 * recorded as GEOB_PROBLEM_SHORT_FACE and left out. GEOB_ENOMEM with a message. */
geob_status mesh_data_add_polygon(mesh_data *md, size_t n, const int64_t *idx, uint64_t loc);

/* md (initialised, empty) takes over xyz (n_verts by 3) and faces (n_faces by 3 vertex
 * ids, unchecked): arrays' way to mesh_finish(), which makes them the mesh's own. */
void mesh_data_take_arrays(mesh_data *md, double *xyz, size_t n_verts, geob_id *faces,
                           size_t n_faces);

/* Check md, build the mesh, and take md's contents (md is released either way).
 * Fails with the first error unless options->keep_invalid. */
geob_status mesh_finish(mesh_data *md, const geob_mesh_options *options, geob_mesh **out);

/* "name: line 12: " / "name: byte 4096: " / "name: " into buf. */
void mesh_loc_format(char *buf, size_t size, const char *name, mesh_loc_kind kind, uint64_t loc);

/* Record a problem (the message formatted after the location prefix). */
void mesh_problems_add(mesh_problems *p, geob_problem_kind kind, int is_error, geob_id element,
                       geob_id other, const char *fmt, ...) GEOB_PRINTF(6, 7);
void mesh_problems_release(mesh_problems *p);

/* A stretch of a text input: a token or a name (token.c). */
typedef struct mesh_token {
    const char *s;
    size_t n;
} mesh_token;

/* Blank space inside a line of PLY and OFF: space, tab, CR, VT, FF. */
bool mesh_is_blank(char c);
/* The next blank-separated token of [*p, end), *p moved past it; false when none is left. */
bool mesh_next_token(const char **p, const char *end, mesh_token *t);

bool mesh_token_is(mesh_token t, const char *word);
/* Width for "%.*s": messages show at most 40 characters of a token. */
int mesh_token_width(mesh_token t);
/* The whole token as a double / as a base-10 integer fitting int64_t. */
bool mesh_token_double(mesh_token t, double *out);
bool mesh_token_integer(mesh_token t, int64_t *out);

/* GEOB_EPARSE with the message after "NAME: line LINE: ": how a text reader says
 * where its input is wrong. */
geob_status mesh_parse_fail(const char *name, size_t line, const char *fmt, ...) GEOB_PRINTF(3, 4);

/* The file parsers: fill md from buf, or fail (GEOB_EPARSE: "name: line L: ..."). */
geob_status mesh_parse_ply(const char *buf, size_t len, mesh_data *md);
geob_status mesh_parse_off(const char *buf, size_t len, mesh_data *md);
geob_status mesh_parse_obj(const char *buf, size_t len, mesh_data *md);
/* STL, ASCII or binary (stl_read.c), corners at equal positions welded into one vertex. */
geob_status mesh_parse_stl(const char *buf, size_t len, mesh_data *md);
/* The first len bytes of a file of file_size bytes: binary STL by its size (84 + 50 x
 * the count at byte 80); ASCII STL by its "solid" and no NUL byte. */
bool mesh_stl_is_binary_size(const void *buf, size_t len, uint64_t file_size);
bool mesh_stl_starts_ascii(const char *buf, size_t len);
/* GEOB_EPARSE, naming the bytes, if a file whose first bytes are head (n_head of them)
 * is not ASCII STL and its file_size is not the binary size its count says; so that a
 * large file can be refused before it is read whole. */
geob_status mesh_stl_check_size(const void *head, size_t n_head, uint64_t file_size,
                                const char *name);

/* ---- the mesh ------------------------------------------------------------ */

/* An edge of a one-ring with its length, as fast marching's graph keeps it, where
 * every march reads it many times (mesh_stencils). */
typedef struct mesh_arc {
    geob_id v;
    uint32_t rim;
    double length;
} mesh_arc;

/* The slot (0, 1 or 2) of x among the three ids t[0..2] (a face's corners, or its
 * edges); 2 when x is neither of the first two. */
static inline int mesh_slot_of(const geob_id *t, geob_id x)
{
    return t[0] == x ? 0 : t[1] == x ? 1 : 2;
}

/* Stencil flags: which sides of a stencil are real mesh edges, and which are rims. */
enum {
    STENCIL_EDGE_A = 1u, /* C-a is an edge of the mesh */
    STENCIL_EDGE_B = 2u, /* C-b is an edge of the mesh (not a virtual vertex) */
    STENCIL_RIM_A = 4u,  /* C-a is a rim edge */
    STENCIL_RIM_B = 8u,  /* C-b is a rim edge */
    STENCIL_WIDE = 32u   /* the corner at C exceeds 78 degrees (cosine below 0.2) */
};

/* One triangle update of a vertex C from two others a and b, in the chart of the edge
 * a-b: a at the origin, b at (len, 0), C at (cx, cy) with cy < 0, so that fronts
 * arrive from y > 0. From a real face, or half of an obtuse corner split by
 * unfolding (then a or b is a "virtual" vertex further away, reached across the
 * unfolded faces). half_inv_len = 1 / (2 len) spares the update a division. */
typedef struct mesh_stencil {
    geob_id a, b;
    uint32_t flags;
    uint32_t unused;
    double cx, cy, len, half_inv_len;
} mesh_stencil;

/* A stencil as filed under one of its two vertices (the list's vertex): when that
 * vertex and `other` are settled, the stencil may give `w` a new value. Each stencil
 * is filed under both its vertices, so that settling a vertex streams through memory
 * in order instead of chasing indices. A filing is split over three parallel arrays
 * by when the march reads it: the two vertices for every filing, the flags when w is
 * settled or the stencil is evaluated, the chart only when it is evaluated (about
 * half the filings). STENCIL_SELF_B: the list's vertex is the stencil's b (else a). */
enum { STENCIL_SELF_B = 16u };

typedef struct mesh_trigger {
    geob_id other;
    geob_id w;
} mesh_trigger;

typedef struct mesh_chart {
    double cx, cy, len, half_inv_len; /* as in mesh_stencil */
} mesh_chart;

/* The graph fast marching runs on: all stencils filed under their vertices (CSR),
 * the one-rings and the bend flags, all in the march's own numbering of the vertices,
 * in which vertices near in space are near in memory (see stencil.c). Every id here,
 * and every index of an n_verts array, is a march number; order and rank convert. */
typedef struct mesh_stencils {
    size_t n_verts;
    size_t n_stencils;
    geob_id *order;    /* n_verts: the mesh vertex of each march number */
    geob_id *rank;     /* n_verts: the march number of each mesh vertex */
    size_t *nbr_start; /* n_verts + 1: one-rings, as mesh->nbr, with lengths */
    mesh_arc *nbr;
    uint8_t *can_bend; /* n_verts: as mesh->can_bend */
    size_t
        *trigger_start; /* n_verts + 1: the list of v is [trigger_start[v], trigger_start[v+1]) */
    mesh_trigger *trigger;  /* these three: one entry per filing */
    uint8_t *trigger_flags; /* STENCIL_* of the stencil, and STENCIL_SELF_B */
    mesh_chart *chart;
    size_t n_obtuse; /* obtuse corners met */
    size_t n_split;  /* of those, split by unfolding */
} mesh_stencils;

/* Build stencils: with `unfold`, obtuse corners are split by unfolding neighbouring
 * faces until a vertex inside the corner's acute cone is met (Kimmel & Sethian 1998,
 * section 4); without, every face corner is one stencil as it is. */
geob_status mesh_stencils_build(const geob_mesh *mesh, bool unfold, mesh_stencils *out);
void mesh_stencils_release(mesh_stencils *s);

/* An index into a table with an entry per face corner or per one-ring edge: fewer than
 * 2^32 of those, as a mesh has at most GEOB_MAX_FACES faces. */
typedef uint32_t mesh_offset;

/* edge_n_faces of an edge with more than two faces (a fin): how many, the fin tables
 * say (mesh_edge_all_faces), as a byte could not */
#define MESH_FIN 3

struct geob_mesh { /* every pointer is an array of its own: mesh_copy() copies each */
    char *name;
    size_t n_verts, n_faces;
    double *xyz;    /* n_verts by 3 */
    geob_id *faces; /* n_faces by 3 */

    /* edges, sorted by (lower id, higher id) */
    size_t n_edges;
    geob_id *edge_verts;   /* n_edges by 2, lower id first */
    geob_id *edge_faces;   /* n_edges by 2, the first two faces; GEOB_NONE if fewer */
    uint8_t *edge_n_faces; /* n_edges: 1 or 2 faces, or MESH_FIN for more */
    geob_id *face_edges;   /* n_faces by 3: edge k joins corners k and k+1 */
    /* faces of vertex v: vert_face[vert_face_start[v] .. vert_face_start[v + 1]),
     * increasing */
    mesh_offset *vert_face_start;
    geob_id *vert_face;
    /* the edges of more than two faces (non-manifold), increasing, and all their faces:
     * those of fin_edge[k] are fin_face[fin_face_start[k] .. [k + 1]), increasing;
     * every other edge's are its edge_faces (mesh_edge_all_faces) */
    size_t n_fin_edges;
    geob_id *fin_edge;
    size_t *fin_face_start;
    geob_id *fin_face;

    /* one-rings: neighbours of v are nbr[nbr_start[v] .. nbr_start[v+1]); whether
     * nbr[i] is across a rim edge is bit i of nbr_rim (mesh_nbr_is_rim). Lengths are
     * computed where needed (mesh_nbr_length): stored, they would triple the one-rings'
     * memory, held by every mesh whether it marches or not. */
    mesh_offset *nbr_start;
    geob_id *nbr;
    uint8_t *nbr_rim;

    size_t n_rim_edges;
    uint8_t *is_rim_vertex; /* n_verts */
    /* n_verts: 1 where a shortest path may bend: rim vertices, non-manifold vertices
     * and saddles (angles around the vertex sum to more than 2 pi). Elsewhere shortest
     * paths run straight through vertices (Mitchell, Mount & Papadimitriou 1987). */
    uint8_t *can_bend;
    size_t n_rim_loops;
    size_t *loop_start; /* n_rim_loops + 1 offsets into loop_verts */
    geob_id *loop_verts;
    double *loop_length;  /* n_rim_loops */
    uint8_t *loop_closed; /* n_rim_loops */

    size_t n_components;
    geob_id *component; /* n_verts */

    size_t n_nonmanifold_edges, n_nonmanifold_vertices;
    double mean_edge_length;
    double bbox_diagonal;

    mesh_problems problems;
    /* with obtuse corners unfolded; built on first use (mesh_stencils_ready), since
     * most of a mesh's memory (1.5 KB a vertex) and many runs never march */
    mesh_stencils stencils;
    atomic_bool stencils_built;    /* set, with release, once stencils is complete */
    pthread_mutex_t stencils_lock; /* held while they are built */
    bool lock_made;                /* stencils_lock initialised */
};

/* The place k of fin edge e in fin_edge (which holds it): a binary search. */
static inline size_t mesh_fin_index(const geob_mesh *mesh, geob_id e)
{
    size_t lo = 0, hi = mesh->n_fin_edges;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (mesh->fin_edge[mid] <= e)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Every face of edge e, increasing: *count of them from the pointer returned. */
static inline const geob_id *mesh_edge_all_faces(const geob_mesh *mesh, geob_id e, size_t *count)
{
    *count = mesh->edge_n_faces[e];
    if (*count != MESH_FIN)
        return mesh->edge_faces + 2 * (size_t)e;
    size_t k = mesh_fin_index(mesh, e);
    *count = mesh->fin_face_start[k + 1] - mesh->fin_face_start[k];
    return mesh->fin_face + mesh->fin_face_start[k];
}

/* The first of faces[0 .. count) that has v as a corner, or GEOB_NONE. */
static inline geob_id mesh_first_face_with_corner(const geob_mesh *mesh, const geob_id *faces,
                                                  size_t count, geob_id v)
{
    for (size_t i = 0; i < count; i++) {
        const geob_id *c = mesh->faces + 3 * (size_t)faces[i];
        if (c[0] == v || c[1] == v || c[2] == v)
            return faces[i];
    }
    return GEOB_NONE;
}

/* The length of the edge from v to its one-ring neighbour i (nbr_start[v] <= i <
 * nbr_start[v + 1]): the same double, bit for bit, whichever end is v. */
static inline double mesh_nbr_length(const geob_mesh *mesh, geob_id v, size_t i)
{
    return vec3_dist(mesh->xyz + 3 * (size_t)v, mesh->xyz + 3 * (size_t)mesh->nbr[i]);
}

/* Whether the edge to one-ring neighbour i is a rim edge (one face). */
static inline bool mesh_nbr_is_rim(const geob_mesh *mesh, size_t i)
{
    return mesh->nbr_rim[i >> 3] >> (i & 7) & 1;
}

/* The slot (0..2) of edge e in face f: slot k joins corners k and k + 1. */
static inline int mesh_edge_slot(const geob_mesh *mesh, geob_id f, geob_id e)
{
    return mesh_slot_of(mesh->face_edges + 3 * (size_t)f, e);
}

/* A new mesh's lock (after its calloc): GEOB_ENOMEM if the system has none left. */
geob_status mesh_lock_init(geob_mesh *mesh);

/* The fast-marching stencils of a mesh without errors, built by the first caller
 * (any thread; the others wait for it) and then shared read-only. */
geob_status mesh_stencils_ready(const geob_mesh *mesh);

/* Where the elements of a mesh came from, for messages. Messages name faces by their
 * number in the input (a polygon split into triangles keeps its number) and add the
 * mesh's face id where the two differ. */
typedef struct mesh_locations {
    const char *name;
    mesh_loc_kind kind;
    const uint64_t *vert_loc; /* n_verts, or NULL */
    const uint64_t *face_loc; /* n_faces, or NULL */
    const size_t *face_input; /* n_faces: the face's number in the input, or NULL */
    int index_base;           /* vertices are named id + index_base */
} mesh_locations;

/* "face 12" when the input numbered it as the mesh does, else "face 12 (mesh face 10)". */
void mesh_face_label(char *buf, size_t size, const mesh_locations *where, size_t face);

/* Build edges, one-rings, rims, loops and components of mesh->faces, and record the
 * topology problems (non-manifold edges and vertices, unreferenced vertices,
 * inconsistent orientation) in mesh->problems. */
geob_status mesh_topology_build(geob_mesh *mesh, const mesh_locations *where,
                                bool allow_nonmanifold);

/* The rim edges and the Euclidean distances between every two of them, for the rim
 * lower bound of queries. */
typedef struct mesh_rim_table {
    size_t n;      /* rim edges */
    geob_id *ends; /* n by 2 vertices */
    double *len;   /* n lengths */
    float *gap;    /* n by n distances rounded down, or NULL when too large to store */
} mesh_rim_table;

geob_status mesh_rim_table_build(const geob_mesh *mesh, mesh_rim_table *table);
/* Distance between rim edges e and f (from the table, or computed): never above the
 * true distance. */
double mesh_rim_gap(const geob_mesh *mesh, const mesh_rim_table *table, size_t e, size_t f);
void mesh_rim_table_release(mesh_rim_table *table);

/* A copy of a mesh, every array as it is (a new array in geob_mesh must be copied
 * there). */
geob_status mesh_copy(const geob_mesh *src, geob_mesh **out);

/* GEOB_EMESH naming the mesh's first error, for stages that cannot work on it; the
 * stage names itself ("fmm"). GEOB_OK if the mesh has no errors. */
geob_status mesh_require_valid(const geob_mesh *mesh, const char *stage);

/* GEOB_EINVAL naming the first of ids[0..n) that is not a vertex of the mesh, as
 * "fmm: source 3 is vertex 900 of 800" (stage "fmm", what "source"). */
geob_status mesh_check_vertices(const geob_mesh *mesh, const geob_id *ids, size_t n,
                                const char *stage, const char *what);

#endif
