/**
 * @file geobound.h
 * @brief geobound — geodesic distances on triangle meshes with holes, with bounded error.
 *
 * The whole public API, in pipeline order: core (versions, statuses, ids), output files,
 * mesh (input, topology, checks, output, pictures), fmm (fast marching with rim-edge
 * counts), exact (window-propagation geodesics and their paths), fill (holes patched),
 * sample (farthest point sampling), dissim (the dissimilarity store), cmds (classical
 * MDS), lsmds and smacof (weighted least-squares MDS), form (the canonical form), query
 * (estimates with bounds).
 *
 * Conventions
 * - Every fallible function returns a geob_status; GEOB_OK is 0. On failure,
 *   geob_errmsg() tells the calling thread what went wrong and where.
 * - Constructors return the object through an out-pointer, set to NULL on failure.
 *   Every _create / _read has its _free; _free(NULL) does nothing.
 * - Counts and lengths are size_t; element ids are geob_id; GEOB_NONE means "none".
 * - Dense matrices are row-major: a pointer and a leading dimension `ld` in elements.
 * - Options structs are filled by their _init macro, then changed field by field;
 *   passing NULL means all defaults. Fields are only ever appended.
 * - The library never prints, exits or aborts on bad input.
 * - Units: every length (coordinates, distances, bounds, estimates, radii such as
 *   stop_radius, edge and rim loop lengths) is in the units of the mesh's coordinates,
 *   whatever they are; nothing is rescaled, so scaling a mesh scales every length it
 *   gives by the same factor. Weights, fractions, fmm_slack and error_bound have none.
 * - Threads: no mutable global state. Unless a call says otherwise, any number of
 *   threads may make it at once, on the same objects too: meshes, fills,
 *   dissimilarity stores and forms are immutable once made and taken const. What a
 *   call writes (a workspace, a writer, an output struct or array) belongs to one
 *   thread at a time, and an object is freed only once no thread uses it. Calls with
 *   n_threads run their OpenMP threads inside the call.
 * - Versions: the ABI policy, and how output structs will grow, are in docs/api.md
 *   ("Versions and ABI"). Calls for tests and benchmarks are not in this header.
 */
#ifndef GEOBOUND_H
#define GEOBOUND_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) && defined(GEOB_SHARED_BUILD)
#define GEOB_API __declspec(dllexport)
#elif defined(_WIN32) && defined(GEOB_SHARED)
#define GEOB_API __declspec(dllimport)
#elif defined(__GNUC__) && defined(GEOB_SHARED_BUILD)
#define GEOB_API __attribute__((visibility("default")))
#else
#define GEOB_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ================================================================ core */

/** Major version of this header (0: every minor release may change the ABI). */
#define GEOB_VERSION_MAJOR 0
/** Minor version of this header. */
#define GEOB_VERSION_MINOR 1
/** Patch version of this header; a patch release never changes the ABI. */
#define GEOB_VERSION_PATCH 0
/** MAJOR * 10000 + MINOR * 100 + PATCH of this header. */
#define GEOB_VERSION_NUMBER \
    (GEOB_VERSION_MAJOR * 10000 + GEOB_VERSION_MINOR * 100 + GEOB_VERSION_PATCH)

/** GEOB_VERSION_NUMBER of the library actually linked; compare to detect a mismatch. */
GEOB_API int geob_version_number(void);
/** "MAJOR.MINOR.PATCH" of the library actually linked; static storage. */
GEOB_API const char *geob_version_string(void);

/** Status codes. Never renumbered; new codes are appended. */
typedef enum geob_status {
    GEOB_OK = 0,
    GEOB_EINVAL = 1,    /**< an argument or option is out of its range */
    GEOB_ENOMEM = 2,    /**< an allocation failed */
    GEOB_EIO = 3,       /**< a file could not be opened, read, written or renamed */
    GEOB_EPARSE = 4,    /**< a file is malformed, truncated or inconsistent */
    GEOB_EMESH = 5,     /**< the mesh has a problem this stage cannot work with */
    GEOB_ECANCELED = 6, /**< the progress callback asked to stop */
    GEOB_ELIMIT = 7,    /**< the work would need more memory than the set limit */
    GEOB_ECORRUPT = 8,  /**< a saved file is damaged, foreign or of a newer version */
    GEOB_EMISMATCH = 9  /**< two inputs that must match do not (a form and its mesh) */
} geob_status;

/** Short name of a status ("GEOB_EPARSE: malformed input"); static storage. */
GEOB_API const char *geob_strerror(geob_status status);

/**
 * The calling thread's last error message: what is wrong and where, for example
 * "scan.ply: line 4127: face 3308 uses vertex 9120 of 9000".
 * Valid until the next failing call on this thread; "" when there has been none. A call
 * that succeeds leaves it as it was, so it is the message of the last failure, not of the
 * last call: read it right after a call returned a status other than GEOB_OK.
 * Thread safety: each thread has its own message (thread-local storage).
 */
GEOB_API const char *geob_errmsg(void);

/** Element id (vertex, face, edge). */
typedef uint32_t geob_id;
/** "No element". */
#define GEOB_NONE ((geob_id)0xffffffffu)
/** The most faces a mesh may have (715,827,882): its tables of face corners and of
 *  one-ring edges, six per face at most, are indexed by 32 bits. */
#define GEOB_MAX_FACES ((size_t)0xffffffffu / 6)

/** Pipeline stages, as reported to progress callbacks. */
typedef enum geob_stage {
    GEOB_STAGE_FMM = 1,
    GEOB_STAGE_SAMPLE = 2,
    GEOB_STAGE_DISSIM = 3,
    GEOB_STAGE_CMDS = 4,
    GEOB_STAGE_LSMDS = 5,
    GEOB_STAGE_QUERY = 6,
    GEOB_STAGE_VERTICES = 7, /* embedding every vertex in the form */
    GEOB_STAGE_FILL = 8      /* filling the holes of a mesh */
} geob_stage;

/** What a progress callback is told. */
typedef struct geob_progress {
    geob_stage stage; /**< the stage running */
    double fraction;  /**< of the current stage, 0..1, never decreasing within it */
    double stress;    /**< current stress while minimising, else NAN */
} geob_progress;

/**
 * Progress callback: called on the thread that entered the library, at most every
 * progress_interval seconds of the options (50 ms by default) or once per outer
 * iteration, never from worker threads. Return non-zero to stop:
 * the call then frees what it made and returns GEOB_ECANCELED.
 * It must not touch the object being built.
 */
typedef int (*geob_progress_fn)(void *user, const geob_progress *progress);

/* ================================================================ output files */

/**
 * Every file the library writes (forms, PLY, PNG), and any a program writes through
 * geob_output, goes first to a temporary beside its target, named
 * `DIR/.NAME.geobound-tmp.XXXXXX` (hidden, and recognisable: a process killed with
 * SIGKILL or a power loss can leave one; `find DIR -name '.*.geobound-tmp.*'` lists
 * them), and is flushed, synced and renamed over the target when complete: a failed
 * or interrupted write leaves an old file at the target as it was. The temporary
 * takes the old file's permission bits, or 0666 less the umask for a new file.
 * Symbolic links are followed: the file a link points to is replaced, the link stays;
 * but not a link in a sticky world-writable directory owned by neither the caller nor
 * the directory's owner (the kernel's protected_symlinks rule): GEOB_EIO says so.
 * A target that is not a regular file (a device such as /dev/null, a fifo) or that
 * names an open descriptor ("/dev/stdout", "/dev/stderr", "/dev/fd/N") is written in
 * place, without a temporary: an interrupted write there leaves what was written.
 */
typedef struct geob_output geob_output;

/**
 * Start writing `path`: create its temporary.
 * @param[in]  path  Target file; its directory must exist and be writable.
 * @param[out] out   The writer, NULL on failure; geob_output_commit() or
 *                   geob_output_free() ends it.
 * @return GEOB_OK; GEOB_EIO naming path and why (no such directory, no permission);
 *         GEOB_ENOMEM.
 * Thread safety: any number of threads, each with its own writer.
 */
GEOB_API geob_status geob_output_open(const char *path, geob_output **out);

/** Replace a target that is read-only to the caller, or that has other hard links
 *  (which keep the old content: a rename splits them), both refused by default. */
#define GEOB_OUTPUT_REPLACE_ANY 1u

/**
 * geob_output_open() with flags: GEOB_OUTPUT_REPLACE_ANY, or 0 (the same as it). By
 * default an existing file the caller may not write (as a shell's `>` would refuse
 * it), or one with other hard links, is refused with GEOB_EIO saying which.
 * Thread safety: as geob_output_open().
 */
GEOB_API geob_status geob_output_open_flags(const char *path, unsigned flags, geob_output **out);

/**
 * Append n bytes. Buffered; the first failure is remembered and reported by
 * geob_output_commit(), so a loop of writes needs no checks.
 * Thread safety: one thread at a time per writer (any number of writers at once).
 */
GEOB_API void geob_output_write(geob_output *out, const void *data, size_t n);

/**
 * The temporary's path, for a program that must remove it from a signal handler
 * (unlink(2) is async-signal-safe); valid until the writer ends. NULL for NULL and
 * for a target written in place.
 */
GEOB_API const char *geob_output_temp_path(const geob_output *out);

/**
 * Flush, sync and close the temporary, and keep it, without touching the target: for
 * a program with several outputs, which finishes each and renames (commits) them only
 * when all are complete, so that a failure leaves every old file as it was. After it,
 * geob_output_commit() only renames; geob_output_free() still removes the temporary.
 * @return GEOB_OK; GEOB_EIO naming the step that failed (a full disk shows here). The
 *         writer is to be committed or freed either way.
 * Thread safety: one thread at a time per writer.
 */
GEOB_API geob_status geob_output_finish(geob_output *out);

/**
 * Flush, sync, close and rename over the target (after geob_output_finish(), only
 * rename), then free the writer (always).
 * @return GEOB_OK; GEOB_EIO naming the step that failed (the temporary then removed,
 *         an old target untouched).
 * Thread safety: one thread at a time per writer.
 */
GEOB_API geob_status geob_output_commit(geob_output *out);

/** Abandon: remove the temporary and free the writer. NULL is a no-op. */
GEOB_API void geob_output_free(geob_output *out);

/**
 * Whether `path` can be written, checked without touching it: it is not a directory,
 * and a temporary can be made (and is removed) beside it. For programs that check
 * their outputs before long work.
 * @return GEOB_OK; GEOB_EIO naming path and why.
 * Thread safety: any number of calls at once.
 */
GEOB_API geob_status geob_output_check(const char *path);

/** geob_output_check() with the flags of geob_output_open_flags(). */
GEOB_API geob_status geob_output_check_flags(const char *path, unsigned flags);

/* ================================================================ mesh */

/**
 * A triangle mesh with its topology: edges and their faces, rim (boundary) edges,
 * rim loops, connected components, the problems found in it, and the per-vertex
 * one-rings that fast marching walks. Immutable once made; any number of threads
 * may read one mesh at once.
 *
 * What is checked, and what happens:
 * - Refused (no mesh; GEOB_EPARSE naming the file and line or byte offset):
 *   unreadable syntax, truncated files, counts that disagree with the data.
 * - Errors (the read fails with GEOB_EPARSE or GEOB_EMESH naming the first one,
 *   unless keep_invalid is set; a mesh kept with errors can be inspected and written,
 *   but fmm and every later stage refuse it with GEOB_EMESH):
 *   faces with an index out of range or fewer than three vertices (left out of
 *   the mesh), non-finite (NaN, inf) coordinates, faces that repeat a vertex (left
 *   out), non-manifold edges (more than two faces) and non-manifold vertices
 *   (faces around the vertex form more than one fan). The last two become warnings
 *   with allow_nonmanifold.
 * - Warnings (reported, nothing changed; every stage works): degenerate
 *   (zero-area) faces, which fast marching crosses by their edges only; duplicate
 *   vertices (same coordinates; they stay distinct vertices); unreferenced vertices
 *   (each is a component of its own, unreachable from the rest); neighbouring faces
 *   of opposite orientation (geodesics do not depend on orientation).
 * Nothing is repaired silently. Vertex ids are the file's (0-based; OBJ's 1-based
 * indices minus one; STL, which has no vertex list, welds corners at exactly equal
 * positions into one vertex, numbered in order of first appearance). Polygons are
 * fan-triangulated from their first vertex, so the mesh's faces are the file's
 * triangles, in order, less any left out; messages name faces by their number in the
 * file and vertices as the file numbers them, adding the mesh's face id where it
 * differs.
 */
typedef struct geob_mesh geob_mesh;

/** Mesh file formats. */
typedef enum geob_mesh_format {
    GEOB_FORMAT_AUTO = 0, /**< by file extension (.ply .off .obj .stl), else by content */
    GEOB_FORMAT_PLY = 1,  /**< ASCII or binary (either endianness) PLY */
    GEOB_FORMAT_OFF = 2,  /**< ASCII OFF (also COFF, NOFF, CNOFF, STOFF headers) */
    GEOB_FORMAT_OBJ = 3,  /**< Wavefront OBJ: v and f lines; the rest is skipped */
    GEOB_FORMAT_STL = 4   /**< ASCII or binary STL; corners at equal positions welded */
} geob_mesh_format;

/** Options of mesh reading and creation. */
typedef struct geob_mesh_options {
    size_t struct_size;      /**< set by geob_mesh_options_init(); leave alone */
    geob_mesh_format format; /**< GEOB_FORMAT_AUTO (default) */
    int keep_invalid;        /**< 1: return a mesh that has errors, for inspection; default 0 */
    int allow_nonmanifold;   /**< 1: non-manifold edges and vertices are warnings; default 0 */
    /* new fields are appended here, never inserted */
} geob_mesh_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_mesh_options_init(). */
GEOB_API void geob_mesh_options_init_sized(geob_mesh_options *options, size_t struct_size);
/** geob_mesh_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_mesh_options_init(o) geob_mesh_options_init_sized((o), sizeof *(o))

/**
 * Read a triangle mesh from a PLY, OFF, OBJ or STL file. Numbers are read with '.' as
 * the decimal point whatever the program's locale (setlocale()).
 *
 * @param[in]  path     File to read.
 * @param[in]  options  NULL for defaults.
 * @param[out] mesh     The mesh, or NULL on failure; free with geob_mesh_free().
 * @return GEOB_OK; GEOB_EIO if the file cannot be read; GEOB_EPARSE if it is malformed or
 *         has errors (see geob_mesh); GEOB_EMESH for non-manifold input; GEOB_ENOMEM.
 *         With keep_invalid, errors of content do not fail the read.
 * Thread safety: any number of threads, each with its own output.
 */
GEOB_API geob_status geob_mesh_read(const char *path, const geob_mesh_options *options,
                                    geob_mesh **mesh);

/**
 * Read a mesh from memory; as geob_mesh_read(), with `name` used in messages.
 * GEOB_FORMAT_AUTO picks the format by content (the first bytes).
 * Thread safety: as geob_mesh_read().
 */
GEOB_API geob_status geob_mesh_read_buffer(const void *data, size_t size, const char *name,
                                           const geob_mesh_options *options, geob_mesh **mesh);

/**
 * Make a mesh from arrays; they are copied. Checked as files are: messages name the
 * vertex or face.
 *
 * @param[in]  n_verts  Number of vertices.
 * @param[in]  xyz      n_verts by 3 coordinates.
 * @param[in]  n_faces  Number of triangles.
 * @param[in]  faces    n_faces by 3 vertex ids.
 * @param[in]  options  NULL for defaults; format is ignored.
 * @param[out] mesh     The mesh, or NULL on failure.
 * @return GEOB_OK; GEOB_EINVAL for NULL arrays with non-zero counts, GEOB_NONE or
 *         more vertices, or more than GEOB_MAX_FACES faces; otherwise as
 *         geob_mesh_read().
 * Thread safety: any number of calls at once, each with its own output.
 */
GEOB_API geob_status geob_mesh_create(size_t n_verts, const double *xyz, size_t n_faces,
                                      const geob_id *faces, const geob_mesh_options *options,
                                      geob_mesh **mesh);

/** Free the mesh; NULL does nothing. No other thread may be using it. */
GEOB_API void geob_mesh_free(geob_mesh *mesh);

/** Vertices, those no face uses included. */
GEOB_API size_t geob_mesh_n_verts(const geob_mesh *mesh);
/** Triangles after fan triangulation, without the faces left out as errors. */
GEOB_API size_t geob_mesh_n_faces(const geob_mesh *mesh);
/** Edges: distinct vertex pairs of faces. */
GEOB_API size_t geob_mesh_n_edges(const geob_mesh *mesh);
/** Edges with exactly one face: the rims of holes and outer borders. */
GEOB_API size_t geob_mesh_n_rim_edges(const geob_mesh *mesh);
/** Closed walks along rim edges; each rim edge is on exactly one. */
GEOB_API size_t geob_mesh_n_rim_loops(const geob_mesh *mesh);
/** Connected components through shared vertices (an unreferenced vertex is one). */
GEOB_API size_t geob_mesh_n_components(const geob_mesh *mesh);
/** Edges with more than two faces. */
GEOB_API size_t geob_mesh_n_nonmanifold_edges(const geob_mesh *mesh);
/** Vertices whose faces form more than one fan. */
GEOB_API size_t geob_mesh_n_nonmanifold_vertices(const geob_mesh *mesh);
/** Mean length of the edges, in coordinate units; 0 for a mesh without edges. */
GEOB_API double geob_mesh_mean_edge_length(const geob_mesh *mesh);

/** n_verts by 3 coordinates; valid as long as the mesh. */
GEOB_API const double *geob_mesh_coords(const geob_mesh *mesh);
/** n_faces by 3 vertex ids; valid as long as the mesh. */
GEOB_API const geob_id *geob_mesh_faces(const geob_mesh *mesh);
/** Component of a vertex, 0..n_components-1; GEOB_NONE if v is out of range. */
GEOB_API geob_id geob_mesh_component(const geob_mesh *mesh, geob_id v);

/** One rim loop: a closed walk along rim edges (or, only where non-manifold edges cut
 *  a rim, an open chain). */
typedef struct geob_rim_loop {
    const geob_id *verts; /**< n_verts vertices in walking order; valid as long as the mesh */
    size_t n_verts;       /**< vertices of the walk */
    size_t n_edges; /**< n_verts when closed (the first vertex is not repeated), else n_verts - 1 */
    double length;  /**< sum of the edge lengths (coordinate units) */
    int closed;     /**< 1: the walk returned to its first vertex */
} geob_rim_loop;

/**
 * Rim loop `loop`, 0..n_rim_loops-1. Loops that meet at a non-manifold (bow-tie)
 * vertex are kept apart: a walk turns within the fan of the edge it arrived on.
 * @return GEOB_OK; GEOB_EINVAL if loop is out of range (output untouched).
 * Thread safety: any number of calls at once on one mesh, each with its own out.
 */
GEOB_API geob_status geob_mesh_rim_loop(const geob_mesh *mesh, size_t loop, geob_rim_loop *out);

/** The largest coordinate magnitude a mesh may have: geometry squares cross products of
 *  edges, fourth powers of lengths, which overflow past about 2.5e76. */
#define GEOB_COORD_LIMIT 1e75

/** Kinds of mesh problems. */
typedef enum geob_problem_kind {
    GEOB_PROBLEM_INDEX_RANGE = 0,         /**< a face uses a vertex id >= n_verts (error) */
    GEOB_PROBLEM_SHORT_FACE = 1,          /**< a face with fewer than 3 vertices (error) */
    GEOB_PROBLEM_NONFINITE = 2,           /**< a coordinate is NaN, infinite or larger in
                                            magnitude than GEOB_COORD_LIMIT (error) */
    GEOB_PROBLEM_REPEATED_VERTEX = 3,     /**< a face uses one vertex twice (error) */
    GEOB_PROBLEM_NONMANIFOLD_EDGE = 4,    /**< an edge with more than two faces */
    GEOB_PROBLEM_NONMANIFOLD_VERTEX = 5,  /**< a vertex whose faces form several fans */
    GEOB_PROBLEM_DEGENERATE_FACE = 6,     /**< a face of zero area (warning) */
    GEOB_PROBLEM_DUPLICATE_VERTEX = 7,    /**< two vertices with equal coordinates (warning) */
    GEOB_PROBLEM_UNREFERENCED_VERTEX = 8, /**< a vertex that no face uses (warning) */
    GEOB_PROBLEM_ORIENTATION = 9, /**< two faces traverse their edge the same way (warning) */
    GEOB_PROBLEM_KIND_COUNT = 10
} geob_problem_kind;

/** One problem found in a mesh. */
typedef struct geob_problem {
    geob_problem_kind kind; /**< what is wrong */
    int is_error;           /**< 1: stages refuse the mesh; 0: a warning */
    geob_id element;        /**< the vertex, mesh face (for a face left out: its number in
                              the file) or, for an edge, its first vertex */
    geob_id other;          /**< the second vertex or face involved, or GEOB_NONE */
    const char *message;    /**< "scan.ply: line 4127: face 3308 ..."; valid as long as the mesh */
} geob_problem;

/** Stable lower-case name of a problem kind ("nonmanifold_edge"); static storage. */
GEOB_API const char *geob_problem_kind_name(geob_problem_kind kind);

/** How many problems of a kind were found (all of them, even past the recorded ones). */
GEOB_API size_t geob_mesh_problem_count(const geob_mesh *mesh, geob_problem_kind kind);
/** How many problems are errors (those that make stages refuse the mesh). */
GEOB_API size_t geob_mesh_n_errors(const geob_mesh *mesh);
/**
 * Number of problems recorded in detail: all of them, up to GEOB_PROBLEMS_RECORDED
 * per kind; geob_mesh_problem_count() gives the full counts.
 */
GEOB_API size_t geob_mesh_n_problems(const geob_mesh *mesh);
/** Problems of each kind recorded in detail (geob_mesh_problem()); more are counted. */
#define GEOB_PROBLEMS_RECORDED 100

/**
 * One recorded problem, errors first, then in the order of the kinds and of the file.
 * @return GEOB_OK; GEOB_EINVAL if index >= geob_mesh_n_problems() (output untouched).
 * Thread safety: any number of calls at once on one mesh, each with its own output.
 */
GEOB_API geob_status geob_mesh_problem(const geob_mesh *mesh, size_t index, geob_problem *problem);

/** What to write along with a mesh. */
typedef struct geob_ply_options {
    size_t struct_size;              /**< set by geob_ply_options_init(); leave alone */
    int ascii;                       /**< 1: ASCII PLY; default 0 (binary little-endian) */
    size_t n_scalars;                /**< per-vertex scalar properties; default 0 */
    const char *const *scalar_names; /**< n_scalars property names ([A-Za-z0-9_]+) */
    const double *const *scalars;    /**< n_scalars arrays of n_verts values (written as double) */
    const uint8_t *rgb;              /**< n_verts by 3 colours, or NULL for none */
    const char *comment;             /**< one header comment line, or NULL */
    /* new fields are appended here, never inserted */
} geob_ply_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_ply_options_init(). */
GEOB_API void geob_ply_options_init_sized(geob_ply_options *options, size_t struct_size);
/** geob_ply_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_ply_options_init(o) geob_ply_options_init_sized((o), sizeof *(o))

/**
 * Write the mesh as PLY, with optional per-vertex scalars and colours. The file is
 * written beside `path` and renamed into place: on failure an old file there is intact.
 * ASCII numbers are written with '.' as the decimal point whatever the locale.
 * @return GEOB_OK; GEOB_EINVAL for bad names or NULL arrays; GEOB_EIO; GEOB_ENOMEM.
 * Thread safety: any number of calls at once, to different paths.
 */
GEOB_API geob_status geob_mesh_write_ply(const geob_mesh *mesh, const char *path,
                                         const geob_ply_options *options);

/**
 * geob_mesh_write_ply() into an open writer, which the caller finishes and commits
 * (with the other outputs of a set) or frees.
 * @return as geob_mesh_write_ply(), but write errors show at geob_output_finish().
 * Thread safety: one thread at a time per writer.
 */
GEOB_API geob_status geob_mesh_write_ply_to(const geob_mesh *mesh, geob_output *out,
                                            const geob_ply_options *options);

/**
 * Map values to colours with geobound's perceptual colour map (lightness rises
 * steadily from dark blue through teal and green to pale yellow; readable in grey).
 *
 * @param[in]  values  n values; non-finite ones get grey.
 * @param[in]  n       Number of values.
 * @param[in]  lo, hi  The range mapped onto the map; values outside are clamped.
 * @param[out] rgb     n by 3 bytes.
 * Thread safety: any number of calls at once, each with its own rgb.
 */
GEOB_API void geob_colormap(const double *values, size_t n, double lo, double hi, uint8_t *rgb);

/** Options of geob_render_png(). */
typedef struct geob_render_options {
    size_t struct_size;          /**< set by geob_render_options_init(); leave alone */
    int width;                   /**< of each view in pixels, 16..4096; default 480 */
    int height;                  /**< of each view in pixels, 16..4096; default 480 */
    int n_views;                 /**< views side by side, 1..6; default 3 */
    int up_axis;                 /**< 0, 1, 2 = x, y, z; -1 (default): automatic (see below) */
    const uint8_t *background;   /**< 3 bytes (red, green, blue), or NULL for white (default) */
    const char *title;           /**< one line centred at the top; NULL or "" (default): none */
    double bar_lo;               /**< value at the low end of the colour bar; default 0 */
    double bar_hi;               /**< value at the high end of the colour bar; default 1 */
    const char *bar_label;       /**< the bar's caption; NULL (default): no bar */
    const double *view_dirs;     /**< n_views by 3: each view's direction from the mesh toward
                                    the camera (any length > 0); NULL (default): views
                                    turned about the up axis (see below) */
    const double *scalars;       /**< n_verts values for isolines (NaN or inf: none there), or
                                    NULL (default) */
    double isoline_step;         /**< isolines where scalars cross a multiple of this; 0
                                    (default): none */
    geob_id marker;              /**< a vertex ringed in every view that sees it (a source);
                                    GEOB_NONE (default): none */
    const uint8_t *rgb_below;    /**< n_verts by 3 colours of a second panel of the same views
                                    below the first, with its own bar; NULL (default): none */
    double bar_below_lo;         /**< the second panel's bar, as bar_lo; default 0 */
    double bar_below_hi;         /**< as bar_hi; default 1 */
    const char *bar_below_label; /**< as bar_label, for the second panel; NULL: no bar */
    const double *polyline;      /**< n_polyline by 3 points drawn as a line over the mesh (a
                                    path), where no face hides it; NULL (default): none */
    size_t n_polyline;           /**< points of polyline */
    /* new fields are appended here, never inserted */
} geob_render_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_render_options_init(). */
GEOB_API void geob_render_options_init_sized(geob_render_options *options, size_t struct_size);
/** geob_render_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_render_options_init(o) geob_render_options_init_sized((o), sizeof *(o))

/**
 * Render a mesh with per-vertex colours as a PNG picture of n_views views side by
 * side, so that a field can be looked at without a mesh viewer.
 *
 * Each view is an orthographic projection, centred on the mesh as that view sees it,
 * at one scale for all views (the largest at which every view fits, with a 5% margin);
 * from one view to the next the camera turns about the up axis by 360 / n_views
 * degrees. Faces are drawn with a depth buffer, supersampled 3 x 3 (2 x 2 for views
 * of more pixels than 640 x 640, none beyond 2048 x 2048), their corner colours interpolated
 * and shaded by a light at the camera on both sides of each face (Lambert, face
 * normals: scans are not consistently oriented). Grey corners (128, 128, 128, what
 * geob_colormap() gives unreachable vertices) are never blended with colours: a face
 * with both is grey where its grey corners weigh more than half. Faces with a
 * non-finite coordinate are left out. Automatic up axis: the bounding box's longest
 * axis (ties: y, z, x), so that a bust or a body stands up. The first view looks along
 * the shorter of the two other axes (a tie: the one after up in the order x, y, z, x),
 * from its positive side, so that a flat scan is seen face on.
 *
 * Layout: the picture is n_views * width pixels wide and height tall, plus a band of
 * 16 s rows on top with a title and one of 40 s rows at the bottom with a bar, where
 * s = max(1, height / 240) is the text scale (2 by default). The bar shows
 * geob_colormap() from bar_lo to bar_hi, both printed at its ends ("%.4g"), the
 * caption above it. Text is drawn in a built-in 5 x 7 font, dark on a light
 * background and light on a dark one; characters outside printable ASCII show as '?';
 * text too wide for the picture is drawn smaller, then cut. With rgb_below, a second
 * row of the same views in those colours comes below the first (and its bar below it).
 *
 * Overlays, in ink (the text's colour): isolines one sample wide where the scalars,
 * interpolated across each face, cross a multiple of isoline_step; the marker vertex
 * ringed where no face lies in front of it; the polyline, each segment drawn where no
 * face lies in front of it by more than half a percent of the mesh's size. With
 * view_dirs, view k looks from view_dirs[k] toward the mesh, its up the up axis made
 * square to it (another axis where the two are parallel).
 *
 * The file is written beside `path` and renamed into place: on failure an old file
 * there is intact. Memory: 3 bytes a pixel for the picture, and 7 bytes a sample for
 * the view being drawn.
 *
 * @param[in] mesh     Any mesh, one kept with errors too; not modified.
 * @param[in] rgb      n_verts by 3 colours (geob_colormap()'s, typically).
 * @param[in] path     The PNG file to write (RGB, 8 bits a channel, not compressed).
 * @param[in] options  NULL for defaults.
 * @return GEOB_OK; GEOB_EINVAL for NULL arguments and bad options (named); GEOB_EMESH
 *         for a mesh without a face to draw; GEOB_EIO; GEOB_ENOMEM.
 * Thread safety: any number of calls at once, on one mesh too.
 */
GEOB_API geob_status geob_render_png(const geob_mesh *mesh, const uint8_t *rgb, const char *path,
                                     const geob_render_options *options);

/**
 * geob_render_png() into an open writer, which the caller finishes and commits (with
 * the other outputs of a set) or frees.
 * @return as geob_render_png(), but write errors show at geob_output_finish().
 * Thread safety: one thread at a time per writer.
 */
GEOB_API geob_status geob_render_png_to(const geob_mesh *mesh, const uint8_t *rgb, geob_output *out,
                                        const geob_render_options *options);

/* ================================================================ fmm */

/** How fast marching updates a vertex from a triangle whose other two are known. */
typedef enum geob_fmm_update {
    /** Point-source update: the front is a circle around a virtual source unfolded
     *  into the triangle's plane; exact on planar regions. Default. */
    GEOB_FMM_POINT_SOURCE = 0,
    /** Kimmel–Sethian planar-front update: first order. */
    GEOB_FMM_PLANAR = 1
} geob_fmm_update;

/** Options of fast marching. */
typedef struct geob_fmm_options {
    size_t struct_size;        /**< set by geob_fmm_options_init(); leave alone */
    geob_fmm_update update;    /**< GEOB_FMM_POINT_SOURCE (default) */
    int unfold_obtuse;         /**< 1 (default): split obtuse corners by unfolding; 0: acute-only */
    double stop_radius;        /**< stop once the front passes this distance (coordinate
                                    units); default INFINITY */
    int stop_at_targets;       /**< 1: stop once every target (column) is settled; default 1 */
    int n_threads;             /**< many-sources call: 0 = all (default) */
    geob_progress_fn progress; /**< many-sources call: NULL = no reports */
    void *progress_user;       /**< passed back to progress */
    double progress_interval;  /**< seconds between progress reports at least; default
                                    0.05; 0: a report after every step (each source of a
                                    many-sources call, each sample drawn, each row of a store) */
    /* new fields are appended here, never inserted */
} geob_fmm_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_fmm_options_init(). */
GEOB_API void geob_fmm_options_init_sized(geob_fmm_options *options, size_t struct_size);
/** geob_fmm_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_fmm_options_init(o) geob_fmm_options_init_sized((o), sizeof *(o))

/** Scratch memory for one fast marching run at a time; one per thread. */
typedef struct geob_fmm_workspace geob_fmm_workspace;

/**
 * Make a workspace for marching on `mesh`, and on no other mesh: it is bound to it
 * (marches on another mesh are refused with GEOB_EMISMATCH). Free it before the mesh.
 * @return GEOB_OK; GEOB_ENOMEM.
 * Thread safety: any number of calls at once on one mesh; a workspace is then used by
 *   one thread at a time.
 */
GEOB_API geob_status geob_fmm_workspace_create(const geob_mesh *mesh, geob_fmm_workspace **ws);
/** Free the workspace (before its mesh); NULL does nothing. No other thread may be using it. */
GEOB_API void geob_fmm_workspace_free(geob_fmm_workspace *ws);

/**
 * Geodesic distance from one source vertex to every vertex, by fast marching.
 *
 * Also counts, for each vertex, the edges of the path that produced its value (m) and
 * how many of those run along a rim edge (m_h); the confidence weight of the pair is
 * w = 1 - m_h / m (1 at the source). Vertices of other components, and vertices left
 * when the march stops early (stop_radius), get INFINITY and counts 0.
 *
 * @param[in]     mesh     Mesh to march on; not modified.
 * @param[in]     source   Vertex id, < geob_mesh_n_verts(mesh).
 * @param[in]     options  NULL for defaults; stop_at_targets, n_threads, progress unused.
 * @param[in,out] ws       From geob_fmm_workspace_create(mesh); one per thread.
 * @param[out]    dist     n_verts distances; caller-allocated.
 * @param[out]    n_edges  n_verts path edge counts m, or NULL.
 * @param[out]    n_rim    n_verts path rim edge counts m_h, or NULL.
 * @return GEOB_OK; GEOB_EINVAL if source is out of range (outputs untouched);
 *         GEOB_EMISMATCH if ws was made for another mesh; GEOB_EMESH if the mesh has errors.
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
GEOB_API geob_status geob_fmm_distance(const geob_mesh *mesh, geob_id source,
                                       const geob_fmm_options *options, geob_fmm_workspace *ws,
                                       double *dist, uint32_t *n_edges, uint32_t *n_rim);

/**
 * Geodesic distance by fast marching from the nearest of several sources to every vertex
 * (gdist's several source indices): one march from all of them at once, each with its
 * path's counts (m, m_h) from the source it came from. Away from where the fronts of two
 * sources meet, each vertex gets its nearest source's own march, bit for bit; where
 * they meet, the stencils mix the two fronts (on a plane whose single marches are exact:
 * up to 2.3 % off there, test_fmm). geob_exact_distance_from() is exact everywhere.
 *
 * @param[in]     mesh       Mesh without errors; not modified.
 * @param[in]     sources    n_sources vertex ids (repeats allowed).
 * @param[in]     n_sources  At least 1.
 * @param[in]     options    NULL for defaults; n_threads and progress unused.
 * @param[in,out] ws         From geob_fmm_workspace_create(mesh); one per thread.
 * @param[out]    dist       n_verts distances to the nearest source (INFINITY where none
 *                           is reachable or beyond stop_radius).
 * @param[out]    n_edges    n_verts path edge counts, or NULL.
 * @param[out]    n_rim      n_verts path rim edge counts, or NULL.
 * @return GEOB_OK; GEOB_EINVAL (NULL arguments, no sources, an id out of range: named);
 *         GEOB_EMISMATCH; GEOB_EMESH; GEOB_ENOMEM.
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
GEOB_API geob_status geob_fmm_distance_from(const geob_mesh *mesh, const geob_id *sources,
                                            size_t n_sources, const geob_fmm_options *options,
                                            geob_fmm_workspace *ws, double *dist, uint32_t *n_edges,
                                            uint32_t *n_rim);

/**
 * Distances and weights from many sources to a set of target vertices, on many threads:
 * row r holds, for source sources[r], the distance to targets[c] in column c and the
 * weight w = 1 - m_h / m (0 where unreachable). This fills the dissimilarity store.
 *
 * @param[in]  mesh       Mesh without errors; not modified.
 * @param[in]  sources    n_sources vertex ids.
 * @param[in]  n_sources  Number of sources (the rows).
 * @param[in]  targets    n_targets vertex ids (the columns), or NULL for all vertices
 *                        (then n_targets must be n_verts).
 * @param[in]  n_targets  Number of targets (the columns).
 * @param[in]  options    NULL for defaults. With stop_at_targets, each march ends once
 *                        its targets are settled.
 * @param[out] dist       n_sources by n_targets distances (coordinate units).
 * @param[in]  ld_dist    Leading dimension of dist, >= n_targets.
 * @param[out] weight     n_sources by n_targets weights, or NULL.
 * @param[in]  ld_weight  Leading dimension of weight, >= n_targets (unused for NULL).
 * @return GEOB_OK; GEOB_EINVAL for an id out of range or a bad ld (outputs untouched);
 *         GEOB_EMESH; GEOB_ENOMEM; GEOB_ECANCELED (outputs partly written).
 * Thread safety: any number of calls at once on one mesh.
 */
GEOB_API geob_status geob_fmm_distance_many(const geob_mesh *mesh, const geob_id *sources,
                                            size_t n_sources, const geob_id *targets,
                                            size_t n_targets, const geob_fmm_options *options,
                                            double *dist, size_t ld_dist, double *weight,
                                            size_t ld_weight);

/* ================================================================ exact */

/**
 * Exact polyhedral geodesics: the length of the shortest path on the surface of the
 * mesh (a polyline through faces, bending only at rim, saddle and non-manifold
 * vertices), computed by window propagation (Mitchell, Mount & Papadimitriou 1987, as
 * made practical by Surazhsky et al. 2005; docs/exact.md). Exact up to floating point,
 * where fast marching errs by a few tenths of a percent; slower than it (bench_exact).
 */

/** Options of exact geodesics. */
typedef struct geob_exact_options {
    size_t struct_size;        /**< set by geob_exact_options_init(); leave alone */
    double stop_radius;        /**< vertices farther than this get INFINITY (and the run
                                    stops there); > 0; default INFINITY */
    int n_threads;             /**< many-sources call: 0 = all (default) */
    geob_progress_fn progress; /**< many-sources call, reported as GEOB_STAGE_FMM (the
                                    geodesics stage); NULL = no reports */
    void *progress_user;       /**< passed back to progress */
    double progress_interval;  /**< seconds between progress reports at least; default
                                    0.05; 0: a report after every step (each source of a
                                    many-sources call) */
    /* new fields are appended here, never inserted */
} geob_exact_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_exact_options_init(). */
GEOB_API void geob_exact_options_init_sized(geob_exact_options *options, size_t struct_size);
/** geob_exact_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_exact_options_init(o) geob_exact_options_init_sized((o), sizeof *(o))

/** Scratch memory of exact runs on one mesh, and the windows of the last run (which
 *  geob_exact_path() reads); one per thread. */
typedef struct geob_exact_workspace geob_exact_workspace;

/**
 * Make a workspace for exact runs on `mesh`, which must outlive it. Memory: about
 * 75 bytes per face now, then the windows of the largest run so far (56 bytes each;
 * bench_exact measured 3-15 per vertex on smooth meshes, 20-45 on scans), kept for the
 * next run.
 * @return GEOB_OK; GEOB_EINVAL for NULL arguments; GEOB_ENOMEM.
 * Thread safety: any number of calls at once on one mesh; a workspace is then used by
 *   one thread at a time.
 */
GEOB_API geob_status geob_exact_workspace_create(const geob_mesh *mesh, geob_exact_workspace **ws);
/** Free the workspace (before its mesh); NULL does nothing. No other thread may be using it. */
GEOB_API void geob_exact_workspace_free(geob_exact_workspace *ws);

/**
 * Exact geodesic distance from one source vertex to every vertex.
 *
 * Optionally also the counts of each vertex's shortest path, as geob_exact_path()
 * defines them (m, m_h), by tracing every path: that costs 2-4 times the run on scans
 * (geob_exact_path() for a few targets costs little).
 * Vertices of other components, and those beyond stop_radius, get INFINITY and
 * counts 0. The source gets 0 and counts 0.
 *
 * @param[in]     mesh     Mesh without errors; not modified.
 * @param[in]     source   Vertex id, < geob_mesh_n_verts(mesh).
 * @param[in]     options  NULL for defaults; n_threads and progress unused.
 * @param[in,out] ws       From geob_exact_workspace_create(mesh); afterwards it holds
 *                         this run for geob_exact_path().
 * @param[out]    dist     n_verts distances; caller-allocated.
 * @param[out]    n_edges  n_verts path segment counts m, or NULL.
 * @param[out]    n_rim    n_verts path rim segment counts m_h, or NULL.
 * @return GEOB_OK; GEOB_EINVAL (NULL arguments, source out of range, bad options:
 *         named; outputs untouched); GEOB_EMISMATCH if ws was made for another mesh;
 *         GEOB_EMESH if the mesh has errors; GEOB_ENOMEM; GEOB_ELIMIT past 2^32
 *         windows (outputs untouched, ws holds no run).
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
GEOB_API geob_status geob_exact_distance(const geob_mesh *mesh, geob_id source,
                                         const geob_exact_options *options,
                                         geob_exact_workspace *ws, double *dist, uint32_t *n_edges,
                                         uint32_t *n_rim);

/** A traced exact path. */
typedef struct geob_exact_path_info {
    double length;    /**< sum of the segment lengths: a path on the surface, so a certified
                          upper bound; equals distance up to rounding (3e-15 relative at
                          worst in the tests); INFINITY if the target was not reached */
    double distance;  /**< the run's distance to the target */
    size_t n_points;  /**< polyline points, source and target included; 0 if not reached */
    uint32_t n_edges; /**< m: segments of the polyline (n_points - 1). Points are the
                           source, each place where the path crosses an edge or passes a
                           vertex, and the target, so each segment lies in one face */
    uint32_t n_rim;   /**< m_h: of those, the segments that run along a rim edge (an edge
                           with one face), from a vertex or a point of the edge to another */
} geob_exact_path_info;

/**
 * The exact shortest path from the source of ws's last geob_exact_distance() run to
 * `target`, as a polyline on the surface, source first.
 *
 * @param[in]  mesh    The mesh of that run.
 * @param[in]  ws      The workspace of that run; not modified (several threads may
 *                     trace paths of one run at once).
 * @param[in]  target  Vertex id, < n_verts.
 * @param[out] xyz     cap by 3 coordinates: the n_points points, source first; or NULL
 *                     to learn n_points only.
 * @param[in]  cap     Points xyz has room for.
 * @param[out] info    Length, counts and n_points (also when xyz is NULL).
 * @return GEOB_OK (also for a target the run did not reach: info says so, xyz
 *         untouched); GEOB_EINVAL (NULL mesh, ws or info, target out of range, ws
 *         without a run); GEOB_EMISMATCH (ws of another mesh); GEOB_ELIMIT if xyz is
 *         given and cap < n_points (xyz untouched; info not written).
 * Thread safety: any number of threads on one ws after its run.
 */
GEOB_API geob_status geob_exact_path(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                     geob_id target, double *xyz, size_t cap,
                                     geob_exact_path_info *info);

/**
 * geob_exact_path() with where each point lies: ends (cap by 2 vertex ids, or NULL) gets,
 * for point k, the two ends of the mesh edge it lies on, or its vertex twice where the
 * path passes a vertex. Consecutive points share a face, so the faces and edges the path
 * crosses follow from them. xyz may be NULL with ends given, and the other way round.
 * @return as geob_exact_path(); GEOB_ELIMIT names the array too small.
 * Thread safety: as geob_exact_path().
 */
GEOB_API geob_status geob_exact_path_places(const geob_mesh *mesh, const geob_exact_workspace *ws,
                                            geob_id target, double *xyz, geob_id *ends, size_t cap,
                                            geob_exact_path_info *info);

/**
 * Exact geodesic distance from the nearest of several sources to every vertex (gdist's
 * several source indices): one run from all of them at once, with its stop_radius.
 * Paths are traced from one source only, so this run gives no counts and
 * geob_exact_path() refuses it (GEOB_EINVAL).
 *
 * @param[in]     mesh       Mesh without errors; not modified.
 * @param[in]     sources    n_sources vertex ids (repeats allowed).
 * @param[in]     n_sources  At least 1.
 * @param[in]     options    NULL for defaults; n_threads and progress unused.
 * @param[in,out] ws         From geob_exact_workspace_create(mesh).
 * @param[out]    dist       n_verts distances: to the nearest source, INFINITY where none
 *                           is reachable or beyond stop_radius.
 * @return GEOB_OK; GEOB_EINVAL (NULL arguments, no sources, an id out of range: named);
 *         GEOB_EMISMATCH; GEOB_EMESH; GEOB_ENOMEM; GEOB_ELIMIT.
 * Thread safety: any number of threads on one mesh, each with its own ws.
 */
GEOB_API geob_status geob_exact_distance_from(const geob_mesh *mesh, const geob_id *sources,
                                              size_t n_sources, const geob_exact_options *options,
                                              geob_exact_workspace *ws, double *dist);

/**
 * Exact distances from many sources to every vertex, on many threads: row r holds the
 * distances from sources[r] (INFINITY where unreachable or beyond stop_radius).
 *
 * @param[in]  mesh       Mesh without errors; not modified.
 * @param[in]  sources    n_sources vertex ids.
 * @param[in]  n_sources  Number of sources (the rows).
 * @param[in]  options    NULL for defaults.
 * @param[out] dist       n_sources by n_verts distances (coordinate units).
 * @param[in]  ld_dist    Leading dimension of dist, >= n_verts.
 * @return GEOB_OK; GEOB_EINVAL for an id out of range or a bad ld (outputs untouched);
 *         GEOB_EMESH; GEOB_ENOMEM; GEOB_ELIMIT; GEOB_ECANCELED (outputs partly written).
 * Thread safety: any number of calls at once on one mesh.
 */
GEOB_API geob_status geob_exact_distance_many(const geob_mesh *mesh, const geob_id *sources,
                                              size_t n_sources, const geob_exact_options *options,
                                              double *dist, size_t ld_dist);

/** Which geodesics on the scan a query (or a form build) computes. */
typedef enum geob_geodesics {
    /** Fast marching: a few tenths of a percent long in the median, up to a few percent
     *  at worst; the tight bounds allow for it with fmm_slack. */
    GEOB_GEODESICS_FMM = 0,
    /** Exact polyhedral geodesics (window propagation, geob_exact_distance()): the
     *  bounds need no slack, only GEOB_EXACT_ROUNDING. Slower per march (bench_exact). */
    GEOB_GEODESICS_EXACT = 1
} geob_geodesics;

/* ================================================================ fill */

/**
 * A scan with its holes filled: every closed rim loop that can be closed without a new
 * non-manifold edge or vertex gets a patch (Liepa 2003, "Filling holes in meshes"): a
 * minimum-weight triangulation of the loop (largest dihedral angle, then area), refined
 * until its edges match the rim's local edge length, and faired (bi-Laplacian, the rim
 * and the scan around it held fixed). A loop that passes twice through a bow-tie
 * vertex is cut there and each part patched. Two loops that together bound one
 * missing region (an island in a hole, the rims of two components a hole cut apart)
 * get one strip joining them instead of two caps (geob_fill_loop_joined()). An open
 * chain of rim edges (a rim cut by a non-manifold edge) is closed by walking on along
 * the non-manifold edges until the walk returns to its first rim edge, and that walk is
 * patched (a face hanging on such edges, a "fin", gets its reversed twin). Loops that
 * cannot be closed stay open, and the report says which and why: chains whose walk
 * does not close, loops over max_loop_edges, patches whose refinement or fairing runs
 * past the fill's work limits.
 * A faired patch that crosses the scan, itself or a patch made before it (faces with a
 * corner on the loop excepted: a scan folded over its own rim crosses every patch)
 * gives way to the unfaired one where that does not cross; where both cross, the
 * faired patch is kept (keep_crossing) and its crossings reported
 * (geob_fill_loop_crossings()): fast marching and window propagation follow the
 * mesh's connectivity, not its embedding, so the geodesics across it are as good as
 * across any patch, and far better than the scan's way around the hole. The fill adds
 * no non-manifold edge or vertex; the filled mesh keeps every scan vertex (same id,
 * same coordinates bit for bit) and every scan face (same order), the patches'
 * vertices and faces after them. docs/fill.md gives the
 * algorithm, its measurements and limits.
 * Immutable once made; any number of threads may read one fill at once.
 */
typedef struct geob_fill geob_fill;

/** Options of geob_fill_create(). */
typedef struct geob_fill_options {
    size_t struct_size; /**< set by geob_fill_options_init(); leave alone */
    int fair;        /**< 1 (default): bi-Laplacian fairing; 0: the refined patch as triangulated */
    int cotangent;   /**< 1 (default): cotangent weights; 0: uniform */
    int fixed_rings; /**< rings of scan vertices around each rim held fixed, the rim
                                    included: 1 (the rim alone) or 2 (default: the rim and
                                    the scan's ring next to it, so the patch meets the scan
                                    with a matching slope) */
    double density;  /**< Liepa's density factor alpha, > 0; default sqrt(2) */
    size_t max_loop_edges;     /**< loops with more rim edges are left open (reported);
                                    0 = no limit; default GEOB_FILL_MAX_LOOP_EDGES */
    geob_progress_fn progress; /**< GEOB_STAGE_FILL, once per loop; NULL = none */
    void *progress_user;       /**< passed back to progress */
    int keep_crossing;         /**< 1 (default): a patch that crosses the scan or itself,
                                    faired and unfaired, is kept and reported
                                    (geob_fill_loop_crossings()); 0: its loop is left
                                    open (a mesh without self-intersections, for
                                    rendering or printing) */
    /* new fields are appended here, never inserted */
} geob_fill_options;

/** Default of geob_fill_options.max_loop_edges: a loop of 10,000 edges takes 2.7 s to
 *  fill on one core, one of 20,000 7 s (docs/fill.md); scans' loops reach 3,000. */
#define GEOB_FILL_MAX_LOOP_EDGES 10000

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_fill_options_init(). */
GEOB_API void geob_fill_options_init_sized(geob_fill_options *options, size_t struct_size);
/** geob_fill_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_fill_options_init(o) geob_fill_options_init_sized((o), sizeof *(o))

/** What the fill did with one rim loop of the scan. */
typedef struct geob_fill_loop {
    size_t loop;          /**< the scan's rim loop id (geob_mesh_rim_loop()) */
    size_t n_rim_edges;   /**< of that loop */
    size_t n_verts_added; /**< patch vertices (0 when left open) */
    size_t n_faces_added; /**< patch faces (0 when left open) */
    int filled;           /**< 1: closed by a patch; 0: left open */
    const char *reason;   /**< "" when filled; else why not, naming the vertex or edge
                               ("passes through non-manifold vertex 812"); valid as long
                               as the fill */
} geob_fill_loop;

/**
 * Fill the holes of a scan.
 *
 * @param[in]  scan     A mesh without errors (one read with allow_nonmanifold is fine:
 *                      its non-manifold edges gain faces, never new ones); not modified.
 *                      A mesh without rim loops gives a fill with 0 loops whose mesh
 *                      equals the scan.
 * @param[in]  options  NULL for defaults.
 * @param[out] fill     The fill, or NULL on failure; free with geob_fill_free().
 * @return GEOB_OK, also when loops are left open (see geob_fill_loop_report());
 *         GEOB_EINVAL (options, named); GEOB_EMESH for a mesh with errors, naming the
 *         first; GEOB_ENOMEM; GEOB_ECANCELED (everything freed).
 * Thread safety: any number of calls at once, on one scan too.
 */
GEOB_API geob_status geob_fill_create(const geob_mesh *scan, const geob_fill_options *options,
                                      geob_fill **fill);
/** Free the fill and its mesh; NULL does nothing. No other thread may be using it. */
GEOB_API void geob_fill_free(geob_fill *fill);

/**
 * The filled mesh: the scan's vertices first with the same ids and coordinates, then
 * the patch vertices; the scan's faces first in the same order, then the patch faces.
 * Valid as long as the fill.
 */
GEOB_API const geob_mesh *geob_fill_mesh(const geob_fill *fill);
/** Vertices of the scan: vertex v of the filled mesh is a patch vertex iff v >= this. */
GEOB_API size_t geob_fill_n_scan_verts(const geob_fill *fill);
/** Faces of the scan: face f of the filled mesh is a patch face iff f >= this. */
GEOB_API size_t geob_fill_n_scan_faces(const geob_fill *fill);
/** Rim loops of the scan (filled or not). */
GEOB_API size_t geob_fill_n_loops(const geob_fill *fill);
/** Of those, how many were closed by a patch. */
GEOB_API size_t geob_fill_n_filled(const geob_fill *fill);
/** Of the loops left open, how many are a fin's rim, not a hole: a loop of three whose
 *  only closure is a face the scan already has (a triangle hanging by an edge or a
 *  vertex). Left alone: a coincident duplicate face closes nothing. Their reason starts
 *  "a fin, not a hole". */
GEOB_API size_t geob_fill_n_fins(const geob_fill *fill);
/** Of the loops filled, how many have a patch that crosses the scan or itself (kept
 *  under geob_fill_options.keep_crossing; see geob_fill_loop_crossings()). */
GEOB_API size_t geob_fill_n_crossing(const geob_fill *fill);

/**
 * What happened to loop k, 0..geob_fill_n_loops()-1 (k is the scan's loop id).
 * @return GEOB_OK; GEOB_EINVAL if k is out of range (output untouched).
 * Thread safety: any number of calls at once on one fill.
 */
GEOB_API geob_status geob_fill_loop_report(const geob_fill *fill, size_t k, geob_fill_loop *out);

/** What geob_fill_loop_joined() returns for a loop joined to none. */
#define GEOB_FILL_NO_LOOP ((size_t)-1)

/**
 * The loop that loop k is joined to by one patch, or GEOB_FILL_NO_LOOP (also for k out
 * of range). Two loops that together bound one missing region (an island in a hole,
 * the rims of two components a hole cut apart) are closed by one tube between them,
 * not two caps, so the filled surface is connected where the true one is
 * (docs/fill.md says when). Both loops are reported filled; the tube's vertices,
 * faces and crossings are counted for the lower loop id, 0 for the other.
 * Thread safety: any number of calls at once on one fill.
 */
GEOB_API size_t geob_fill_loop_joined(const geob_fill *fill, size_t k);

/**
 * Where loop k's patch crosses the scan or itself: the face pairs that cross into
 * *n_pairs (0 when none, or the loop is open; counting stops a million candidate pairs
 * after the first crossing, so on a patch folded through itself everywhere it is a
 * lower bound), the first of them in words into *first
 * ("it crosses scan face 2518", "it crosses itself", "it crosses another patch": one of
 * the loops' patches made before it; "" when none; valid as long as the fill). Either
 * may be NULL.
 * @return GEOB_OK; GEOB_EINVAL if k is out of range (outputs untouched).
 * Thread safety: any number of calls at once on one fill.
 */
GEOB_API geob_status geob_fill_loop_crossings(const geob_fill *fill, size_t k, size_t *n_pairs,
                                              const char **first);

/* ================================================================ sample */

/**
 * Farthest point sampling driven by fast marching: the first sample is a vertex drawn
 * with `seed`, each next one the vertex geodesically farthest from all chosen so far.
 * A component not reached yet is infinitely far, so every connected component with
 * faces receives a sample before any receives a second. Each new sample re-marches
 * only the region where it is nearer than the samples before it.
 *
 * @param[in]  mesh       Mesh to sample; unreferenced vertices are never chosen.
 * @param[in]  n_samples  At least the number of components with faces, at most the
 *                        number of vertices that faces use.
 * @param[in]  seed       Draws the first sample: the same seed gives the same samples.
 * @param[in]  options    Fast-marching options (NULL for defaults); its progress
 *                        callback, if any, hears GEOB_STAGE_SAMPLE.
 * @param[out] samples    n_samples vertex ids, in the order chosen.
 * @param[out] radius     n_samples distances, each sample's to those chosen before it
 *                        (INFINITY for the first sample of each component), or NULL.
 * @return GEOB_OK; GEOB_EINVAL for a bad n_samples (outputs untouched); GEOB_EMESH;
 *         GEOB_ENOMEM; GEOB_ECANCELED.
 * Thread safety: any number of calls at once on one mesh.
 */
GEOB_API geob_status geob_sample_farthest(const geob_mesh *mesh, size_t n_samples, uint64_t seed,
                                          const geob_fmm_options *options, geob_id *samples,
                                          double *radius);

/* ================================================================ dissim */

/**
 * The dissimilarity store: for n samples, the dense symmetric n by n matrices of
 * dissimilarities delta (fast-marching geodesics on the mesh) and confidence weights
 * w = 1 - m_h / m, row-major and contiguous (leading dimension n), ready for BLAS.
 * delta(i, j) is the mean of the marches from i and from j, w(i, j) the smaller of
 * their weights, where both reached the other sample; else the one march's. The first
 * samples (8 to 64 of them, one for every 16) are marched whole; each other march
 * stops once past the samples after its own in an order from the surface's outside in,
 * and settles only the vertices that can lie on a short path to them (ellipses about
 * the whole-marched samples). Farthest point sampling puts the extremities first and
 * spreads them; any samples work, in any order, at most at the cost of longer marches.
 * The entries are those of whole marches, to rounding. The store is the same
 * whatever the threads. The diagonal is 0 with weight 0; pairs in
 * different components have delta = INFINITY and w = 0.
 * Immutable once made.
 */
typedef struct geob_dissim geob_dissim;

/** Bytes the store of n samples allocates (both matrices); SIZE_MAX if that overflows. */
GEOB_API size_t geob_dissim_bytes(size_t n_samples);

/**
 * Fill the store by fast marching from every sample, on all threads.
 *
 * @param[in]  mesh          Mesh without errors; not modified.
 * @param[in]  samples       n_samples distinct vertex ids.
 * @param[in]  n_samples     Number of samples n, >= 2.
 * @param[in]  options       Fast-marching options (threads, progress with
 *                           GEOB_STAGE_DISSIM), or NULL.
 * @param[in]  memory_limit  Refuse, before allocating, if geob_dissim_bytes() and 256
 *                           bytes a vertex (the whole marches' distances) exceed
 *                           this; 0 means half of the physical memory.
 * @param[out] dissim        The store, or NULL on failure.
 * @return GEOB_OK; GEOB_EINVAL (bad or repeated sample ids); GEOB_ELIMIT (the message
 *         says how much it would need); GEOB_EMESH; GEOB_ENOMEM; GEOB_ECANCELED.
 * Thread safety: any number of calls at once on one mesh; each runs options->n_threads.
 */
GEOB_API geob_status geob_dissim_create(const geob_mesh *mesh, const geob_id *samples,
                                        size_t n_samples, const geob_fmm_options *options,
                                        size_t memory_limit, geob_dissim **dissim);
/** Free the store; NULL does nothing. No other thread may be using it. */
GEOB_API void geob_dissim_free(geob_dissim *dissim);
/** Number of samples n: the matrices are n by n. */
GEOB_API size_t geob_dissim_n(const geob_dissim *dissim);
/** n by n dissimilarities, leading dimension n; valid as long as the store. */
GEOB_API const double *geob_dissim_delta(const geob_dissim *dissim);
/** n by n weights in [0, 1], leading dimension n; valid as long as the store. */
GEOB_API const double *geob_dissim_weight(const geob_dissim *dissim);

/* ================================================================ cmds */

/** How classical MDS finds its top eigenpairs. */
typedef enum geob_cmds_method {
    GEOB_CMDS_AUTO = 0,    /**< DSYEVR below n = 300, SUBSPACE from there (measured) */
    GEOB_CMDS_DSYEVR = 1,  /**< LAPACKE_dsyevr, range 'I': O(n^3) */
    GEOB_CMDS_SUBSPACE = 2 /**< block subspace iteration with Rayleigh-Ritz: O(n^2 k) per step;
                                 where it would not converge within about one DSYEVR's cost
                                 (eigenvalue k close to the next ones), DSYEVR finishes */
} geob_cmds_method;

/**
 * Classical MDS: B = -1/2 J D2 J (D2 the squared dissimilarities, J the centring
 * matrix), its k largest eigenpairs, X = V Lambda^1/2 with negative eigenvalues
 * clamped to 0. Infinite dissimilarities (samples in different components) split the
 * samples into groups joined by finite ones: each group is embedded on its own (in
 * min(k, size - 1) dimensions), so that its geometry is kept, and the groups are laid
 * side by side along the first axis, a largest finite dissimilarity apart (their
 * relative place is arbitrary; least squares MDS gives the pairs between them weight
 * 0). The eigenvalues are then those of the largest group.
 * Both methods give the same eigenvalues to about 1e-13 of the largest; eigenvector
 * signs are fixed (the largest-magnitude entry positive), so X is reproducible.
 *
 * @param[in]  delta        n by n dissimilarities, leading dimension ld: >= 0, inf
 *                          allowed, a zero diagonal, symmetric up to 1e-12 relative
 *                          (the upper triangle is used).
 * @param[in]  n            Number of points, >= 2.
 * @param[in]  ld           Leading dimension of delta, >= n.
 * @param[in]  k            Dimension, 1..16 and < n.
 * @param[in]  method       GEOB_CMDS_AUTO, or the method to use.
 * @param[out] x            n by k coordinates, leading dimension k; written on success only.
 * @param[out] eigenvalues  k eigenvalues of B, descending, before clamping; or NULL.
 * @return GEOB_OK; GEOB_EINVAL (bad sizes or method, NaN, negative, asymmetric or
 *         non-zero diagonal entries, naming the entry); GEOB_ENOMEM; GEOB_ELIMIT if n
 *         is too large for LAPACK's integers.
 * Thread safety: any number of calls at once; each uses OpenBLAS's threads.
 */
GEOB_API geob_status geob_cmds(const double *delta, size_t n, size_t ld, int k,
                               geob_cmds_method method, double *x, double *eigenvalues);

/* ================================================================ lsmds, smacof */

/** Minimiser of the weighted stress. */
typedef enum geob_solver {
    GEOB_SOLVER_LBFGS = 0, /**< libLBFGS on the stress and its gradient (default) */
    GEOB_SOLVER_SMACOF = 1 /**< weighted SMACOF (Guttman transform), the reference */
} geob_solver;

/** Why a minimisation stopped. */
typedef enum geob_stop_reason {
    GEOB_STOP_REL_DECREASE = 0, /**< the stress fell by less than rel_tol (rel_tol > 0) */
    GEOB_STOP_GRADIENT = 1,     /**< the gradient norm fell below grad_tol, or is exactly 0 */
    GEOB_STOP_MAX_ITER = 2,     /**< max_iter iterations */
    GEOB_STOP_STALLED = 3       /**< no further decrease possible in floating point: the
                                     L-BFGS line search found none, or (rel_tol = 0) an
                                     iteration did not lower the stress */
} geob_stop_reason;

/**
 * Options of least-squares MDS. The rules are checked after every iteration t (the
 * gradient rule also at the start), in this order: gradient, decrease, stalled,
 * max_iter; the same rules and order for both solvers.
 */
typedef struct geob_stress_options {
    size_t struct_size;        /**< set by geob_stress_options_init(); leave alone */
    geob_solver solver;        /**< GEOB_SOLVER_LBFGS (default) */
    int kernel;                /**< 0 (default): the library's choice of stress kernel;
                                     other values are for tests and benchmarks */
    double rel_tol;            /**< stop when (E_prev - E) / E_prev < rel_tol, E_prev the
                                     stress one iteration before; >= 0; default 1e-6 */
    double grad_tol;           /**< stop when |grad E| < grad_tol sqrt(sum w delta^2)
                                     (Frobenius norm, pairs i < j); >= 0; default 1e-7 */
    int max_iter;              /**< iteration cap, 0 = none; default 1000 */
    int n_threads;             /**< 0 = all (default); fewer are used for small n */
    geob_progress_fn progress; /**< once per iteration, GEOB_STAGE_LSMDS; NULL = none */
    void *progress_user;       /**< passed back to progress */
    /* new fields are appended here, never inserted */
} geob_stress_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_stress_options_init(). */
GEOB_API void geob_stress_options_init_sized(geob_stress_options *options, size_t struct_size);
/** geob_stress_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_stress_options_init(o) geob_stress_options_init_sized((o), sizeof *(o))

/** What a minimisation did. */
typedef struct geob_stress_report {
    size_t struct_size;    /**< set by geob_stress_report_init(); the library writes no further */
    int iterations;        /**< accepted L-BFGS steps, or Guttman transforms */
    int evaluations;       /**< of the stress with its gradient, the start's included */
    double initial_stress; /**< E at the start */
    double stress;         /**< E = sum_{i<j} w_ij (delta_ij - |x_i - x_j|)^2 at the end */
    double normalized_stress; /**< E / sum_{i<j} w_ij delta_ij^2 (0 if both are 0) */
    geob_stop_reason reason;  /**< which rule stopped it */
    double seconds;           /**< wall-clock time of the minimisation */
    /* new fields are appended here, never inserted */
} geob_stress_report;

/** Set every field of *report to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_stress_report_init(). */
GEOB_API void geob_stress_report_init_sized(geob_stress_report *report, size_t struct_size);
/** geob_stress_report_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_stress_report_init(r) geob_stress_report_init_sized((r), sizeof *(r))

/**
 * Least-squares MDS: minimise E = sum_{i<j} w_ij (delta_ij - |x_i - x_j|)^2 over the
 * n by k coordinates x, from the coordinates given (classical MDS's, typically).
 * Pairs with w = 0 (and infinite delta, which must have w = 0) do not count. Where
 * x_i = x_j the gradient takes delta_ij / d_ij as 0 (a subgradient).
 * SMACOF on a disconnected weight graph (pairs with w > 0; mesh components) runs per
 * connected block and keeps each block's centroid where the start put it; L-BFGS
 * keeps it too (the stress does not see the blocks' relative placement).
 *
 * @param[in]     delta   n by n, leading dimension ld; >= 0 and finite where w > 0;
 *                        symmetric up to 1e-12 relative (the upper triangle is used).
 * @param[in]     weight  n by n in [0, 1], leading dimension ld, symmetric as delta;
 *                        NULL = all 1.
 * @param[in]     n       Number of points, >= 2.
 * @param[in]     ld      Leading dimension of delta and weight, >= n.
 * @param[in]     k       1..16.
 * @param[in]     options NULL for defaults.
 * @param[in,out] x       n by k (leading dimension k): the start (finite), then the result,
 *                        in the units of delta.
 * @param[out]    report  Or NULL; written on GEOB_OK and GEOB_ECANCELED.
 * @return GEOB_OK, also when max_iter ends it (see report->reason); GEOB_EINVAL (bad
 *         sizes or options, NaN, negative or asymmetric entries, infinite delta with
 *         non-zero weight: named; SMACOF: weights too small to invert V); GEOB_ENOMEM
 *         (x untouched); GEOB_ELIMIT if n k exceeds BLAS's and libLBFGS's int;
 *         GEOB_ECANCELED (x holds the last iterate, the report says which).
 * Thread safety: any number of calls at once, each on its own n_threads.
 */
GEOB_API geob_status geob_lsmds(const double *delta, const double *weight, size_t n, size_t ld,
                                int k, const geob_stress_options *options, double *x,
                                geob_stress_report *report);

/* ================================================================ form */

/**
 * The canonical form: what queries read. A copy of the mesh (the scan); the scan with
 * its holes filled (geob_fill), from which estimates come by default; and, unless it
 * was built with n_samples = 0, the canonical embedding: the sample vertices, their
 * coordinates in R^k from weighted least-squares MDS, every vertex's coordinates, and
 * the solver's report. A form file holds all a query needs (the fill is made again,
 * deterministically, when a form is loaded). Immutable once made; queries read it from
 * any number of threads.
 */
typedef struct geob_form geob_form;

/** Options of geob_form_build(). */
typedef struct geob_form_options {
    size_t struct_size;        /**< set by geob_form_options_init(); leave alone */
    size_t n_samples;          /**< samples to draw; default 500; 0: no canonical embedding
                                    (the form holds the scan and its fill only: enough for
                                    GEOB_ESTIMATE_FILLED queries, and fast to make) */
    int dim;                   /**< embedding dimension k, 1..16; default 3 */
    geob_solver solver;        /**< GEOB_SOLVER_LBFGS (default) or GEOB_SOLVER_SMACOF */
    double rel_tol;            /**< as in geob_stress_options; default 1e-6 */
    double grad_tol;           /**< as in geob_stress_options; default 1e-7 */
    int max_iter;              /**< as in geob_stress_options; default 1000 */
    uint64_t seed;             /**< draws the first sample; default 1 */
    int n_threads;             /**< 0 = all (default); OpenBLAS's threads too, during the
                                    build (docs/api.md, "OpenBLAS threads") */
    size_t memory_limit;       /**< bytes the build may plan to hold besides the caller's mesh
                                    (its copy and fill, stencils, marches, every vertex's
                                    nearest samples, the store): refused before anything is
                                    made, GEOB_ELIMIT with the figure; 0 = no bound but the
                                    store's, half of physical memory */
    geob_progress_fn progress; /**< stage and fraction; NULL = no reports */
    void *progress_user;       /**< passed back to progress */
    int fill;                  /**< 1 (default): fill the scan's holes (geob_fill_create(),
                                    default options) for the estimates; 0: no fill */
    geob_geodesics geodesics;  /**< of the dissimilarity store and every vertex's nearest
                                    samples: GEOB_GEODESICS_FMM (default: on the evaluation
                                    scans, 500 samples, exact geodesics cost 19-59 times
                                    the CPU time, 80-180 s against 3-4 s, for a normalised
                                    stress within 1 %; docs/exact.md) or
                                    GEOB_GEODESICS_EXACT (one exact run per sample) */
    double progress_interval;  /**< seconds between progress reports at least; default
                                    0.05; 0: a report after every step (each sample and
                                    each row of the store; the other stages report once
                                    per step already) */
    /* new fields are appended here, never inserted */
} geob_form_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_form_options_init(). */
GEOB_API void geob_form_options_init_sized(geob_form_options *options, size_t struct_size);
/** geob_form_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_form_options_init(o) geob_form_options_init_sized((o), sizeof *(o))

/**
 * Build the canonical form of a mesh: the fill of its holes (unless options->fill is
 * 0), then (unless options->n_samples is 0) farthest point sampling, the dissimilarity
 * store, classical MDS, least-squares MDS by the chosen solver, and every vertex's
 * coordinates.
 *
 * @param[in]  mesh     Mesh without errors; copied into the form.
 * @param[in]  options  NULL for defaults.
 * @param[out] form     The form, or NULL on failure; free with geob_form_free().
 * @return GEOB_OK; GEOB_EINVAL (options, named); GEOB_EMESH; GEOB_ELIMIT; GEOB_ENOMEM;
 *         GEOB_ECANCELED (everything freed).
 * Thread safety: any number of calls at once on one mesh; each runs options->n_threads.
 */
GEOB_API geob_status geob_form_build(const geob_mesh *mesh, const geob_form_options *options,
                                     geob_form **form);
/** Free the form, its mesh and its fill; NULL does nothing. No other thread may be using it. */
GEOB_API void geob_form_free(geob_form *form);

/**
 * Save in geobound's form format (docs/formats.md): versioned, with a checksum, the
 * fill included (its patches and what was done with each rim loop). The
 * file is written beside `path` and renamed into place: a failed save leaves an
 * existing file intact.
 * @return GEOB_OK; GEOB_EIO; GEOB_ENOMEM.
 * Thread safety: any number of calls at once on one form, to different paths.
 */
GEOB_API geob_status geob_form_save(const geob_form *form, const char *path);

/**
 * geob_form_save() into an open writer, which the caller finishes and commits or frees.
 * @return as geob_form_save(), but write errors show at geob_output_finish().
 * Thread safety: one thread at a time per writer.
 */
GEOB_API geob_status geob_form_save_to(const geob_form *form, geob_output *out);

/**
 * Load a form file. The fill is restored as the build made it, not made again (a
 * version 1 file, which has none, is filled again with default options).
 * @return GEOB_OK; GEOB_EIO; GEOB_ECORRUPT for a truncated, damaged or foreign file or
 *         a newer format version (the message says which); GEOB_ENOMEM.
 * Thread safety: any number of calls at once, each with its own output.
 */
GEOB_API geob_status geob_form_load(const char *path, geob_form **form);
/** Load from memory; `name` is used in messages. */
GEOB_API geob_status geob_form_load_buffer(const void *data, size_t size, const char *name,
                                           geob_form **form);

/** The form's mesh; valid as long as the form. */
GEOB_API const geob_mesh *geob_form_mesh(const geob_form *form);
/** The scan with its holes filled, or NULL if the form was built with fill = 0; valid as
 *  long as the form. */
GEOB_API const geob_fill *geob_form_fill(const geob_form *form);
/** 0 when the form has no canonical embedding (built with n_samples = 0). */
GEOB_API size_t geob_form_n_samples(const geob_form *form);
/** Embedding dimension k: the columns of geob_form_coords(). */
GEOB_API int geob_form_dim(const geob_form *form);
/** n_samples sample vertex ids; valid as long as the form. */
GEOB_API const geob_id *geob_form_samples(const geob_form *form);
/** n_samples by dim coordinates, leading dimension dim; valid as long as the form. */
GEOB_API const double *geob_form_coords(const geob_form *form);
/** Every vertex's place in the canonical form: n_verts by dim, leading dimension dim
 *  (samples keep theirs, the others inserted by the same optimiser, as the form file
 *  holds them); NULL without an embedding (n_samples = 0). Valid as long as the form.
 *  Where the embedding keeps some stress, a sample sits apart from the vertices
 *  inserted around it: a picture of the embedded mesh shows each as a spike or dent. */
GEOB_API const double *geob_form_vertex_coords(const geob_form *form);
/** The options the form was built with (struct_size set to the caller's). */
GEOB_API void geob_form_options_used(const geob_form *form, geob_form_options *options);
/** The least-squares MDS report of the build. A loaded form's seconds are NaN: the file
 *  keeps no timings, so that two builds of the same inputs are the same bytes. */
GEOB_API void geob_form_report(const geob_form *form, geob_stress_report *report);

/**
 * Whether `mesh` is the mesh the form was built from: the same vertices, bit for bit,
 * and the same faces.
 * @return GEOB_OK; GEOB_EMISMATCH saying the first difference.
 * Thread safety: any number of calls at once.
 */
GEOB_API geob_status geob_form_check_mesh(const geob_form *form, const geob_mesh *mesh);

/* ================================================================ query */

/* geob_geodesics (fast marching or exact) is declared with the exact geodesics above. */

/** Relative rounding allowance of bounds computed from exact geodesics: the distances
 *  and path lengths are sums of floating-point segment lengths (1e-12 relative in the
 *  tests); the bounds give them a thousand times that, the lower bound below and the
 *  upper bound (a path's length, in either mode) above. */
#define GEOB_EXACT_ROUNDING 1e-9

/**
 * How a query bounds the true geodesic (on the complete surface the scan came from).
 * Both modes share the upper bound: the length of a path on the scan (exact geodesics:
 * the exact shortest path; fast marching: the shorter of the paths traced down i's
 * field and down j's), and so on the complete surface, rounded up by
 * GEOB_EXACT_ROUNDING; infinite across components.
 * Below, s is the allowance for the geodesics' error: fmm_slack with fast marching,
 * GEOB_EXACT_ROUNDING with exact geodesics, and delta(i, .) the geodesics on the scan.
 */
typedef enum geob_bounds {
    /**
     * Lower bound L* = max(|p_i - p_j|, min(delta_ij / (1 + s), R_ij)), where delta_ij
     * is the smaller of the marching value and the path's length, and R_ij the rim term:
     * min over rim edges e, f of lb_e(i) + segdist(e, f) + lb_f(j), with lb_e(i) =
     * max(0, ((delta(i,u) + delta(i,v)) / (1 + s) - |uv|) / 2) for e = (u, v). A path
     * of the complete surface that leaves the scan does so through some rim edges e
     * and f, so it is at least R_ij long; one that does not is at least delta_ij. The
     * estimate is clamped into the interval. "Exact" is certified when the path's
     * length is at most R_ij: no hole can shorten it; with exact geodesics the interval
     * is then a point (up to s). Guaranteed with exact geodesics; with fast marching,
     * when its distances exceed the exact ones by at most fmm_slack (docs/bounds.md).
     */
    GEOB_BOUNDS_TIGHT = 0,
    /**
     * The paper's (Wuhrer et al., section 4.3): lower = |p_i - p_j|, the estimate is
     * the model's (GEOB_ESTIMATE_FORM for the paper's method), and a pair whose path
     * runs along no rim edge (m_h = 0) is taken as exact, with error bound 0: its
     * interval is the point [upper, upper]. That rule is the paper's heuristic, not a
     * guarantee: a path can pass near a hole without touching its rim, and then the
     * true geodesic lies below the point (docs/evaluation.md counts how often).
     */
    GEOB_BOUNDS_PAPER = 1
} geob_bounds;

/** Where a query's estimate comes from (the bounds never depend on it). */
typedef enum geob_estimate {
    /** The geodesic on the filled scan (geob_form_fill()'s mesh), exact or by fast
     *  marching as geob_query_options.geodesics says: the most accurate. Default. */
    GEOB_ESTIMATE_FILLED = 0,
    /** The canonical form's distance (Wuhrer et al.); needs an embedding. */
    GEOB_ESTIMATE_FORM = 1
} geob_estimate;

/** What produced an answer's estimate. */
typedef enum geob_answer_source {
    GEOB_SOURCE_FILLED = 0, /**< the geodesic on the filled scan, clamped into the bounds */
    GEOB_SOURCE_FORM = 1,   /**< the canonical form's distance, clamped into the bounds */
    GEOB_SOURCE_SCAN = 2,   /**< exact: the scan's own geodesic (see geob_bounds) */
    GEOB_SOURCE_BRIDGE = 3  /**< i and j lie in different components of the filled scan and
                                 the form has no embedding: the shortest bridge across the
                                 gap, min over rim edges e of i's component and f of j's of
                                 d_e(i) + segdist(e, f) + d_f(j), d_e(i) the scan geodesic
                                 from i to the nearer end of e */
} geob_answer_source;

/** Stable lower-case name of a source ("filled", "form", "scan", "bridge"); static storage. */
GEOB_API const char *geob_answer_source_name(geob_answer_source source);

/** Options of queries. */
typedef struct geob_query_options {
    size_t struct_size;        /**< set by geob_query_options_init(); leave alone */
    geob_bounds bounds;        /**< GEOB_BOUNDS_TIGHT (default) or GEOB_BOUNDS_PAPER */
    double fmm_slack;          /**< tight mode with fast marching: the allowance for its
                                    excess over the exact geodesics; default 0.05 (3.64 %
                                    the largest on the evaluation cases' pairs; rim
                                    vertices just behind a bend can run longer:
                                    docs/bounds.md) */
    int n_threads;             /**< pairs and field calls: 0 = all (default) */
    geob_progress_fn progress; /**< pairs calls, GEOB_STAGE_QUERY; NULL = none */
    void *progress_user;       /**< passed back to progress */
    geob_estimate estimate;    /**< GEOB_ESTIMATE_FILLED (default): from the filled scan, or
                                    from the form where the form has no fill */
    geob_geodesics geodesics;  /**< GEOB_GEODESICS_EXACT (default) or GEOB_GEODESICS_FMM:
                                    on the scan, for the bounds, and on the filled scan,
                                    for its estimate */
    double progress_interval;  /**< seconds between progress reports at least; default
                                    0.05; 0: a report after every step (each block of pairs) */
    /* new fields are appended here, never inserted */
} geob_query_options;

/** Set every field of *options to its default, for a struct of struct_size bytes
 *  (the caller's sizeof); call it through geob_query_options_init(). */
GEOB_API void geob_query_options_init_sized(geob_query_options *options, size_t struct_size);
/** geob_query_options_init(&x): the defaults, for the struct as the caller compiled it. */
#define geob_query_options_init(o) geob_query_options_init_sized((o), sizeof *(o))

/** The answer for a pair of vertices. */
typedef struct geob_answer {
    geob_id i;                 /**< the first vertex of the pair */
    geob_id j;                 /**< the second vertex of the pair */
    double estimate;           /**< d: from the filled scan, the form, the scan or a bridge (see
                                source), clamped into the bounds; paper bounds with the
                                form's estimate give it unclamped, as the paper does */
    double lower;              /**< lower bound of the true geodesic (coordinate units) */
    double upper;              /**< upper bound; INFINITY across components */
    double error_bound;        /**< e = max(|d - lower|, |upper - d|) / d; INFINITY with upper */
    double holed_geodesic;     /**< geodesic on the mesh: the length of its path (exact
                                geodesics), or the path traced down i's march (fast
                                marching; the shorter of it and the one down j's where j
                                is marched too): the upper bound */
    double fmm_distance;       /**< the marching value of the same geodesic (exact or fast
                                marching, as options->geodesics says) */
    uint32_t n_edges;          /**< m: edges (exact: segments) of the path */
    uint32_t n_rim;            /**< m_h: of those, along rim edges */
    int exact;                 /**< 1: the mesh's geodesic is the answer (see geob_bounds) */
    geob_answer_source source; /**< what produced the estimate */
} geob_answer;

/**
 * The paper's confidence weight of the answer's path on the scan, w = 1 - m_h / m
 * (Wuhrer et al., section 4.1): 1 for a path along no rim edge, 0 for one along rims
 * only, 1 for the empty path (m = 0).
 * Thread safety: any number of calls at once.
 */
GEOB_API double geob_answer_weight(const geob_answer *answer);

/**
 * Whether the answer's interval is guaranteed: 1 for tight bounds with exact geodesics,
 * and for paper bounds on a pair not flagged exact (up to GEOB_EXACT_ROUNDING either
 * way), on a form whose mesh is a manifold. 0 otherwise: fast marching's proviso (its
 * distances within fmm_slack of the exact ones), the paper's point interval of a
 * flagged pair (a guess, docs/bounds.md), and every answer on a mesh with non-manifold
 * edges or vertices (read with allow_nonmanifold): the argument of the bounds assumes
 * the scan is a manifold surface with pieces missing, and geodesics through a fin or a
 * pinched vertex are no geodesics of such a surface.
 * @param[in] form     The form the answer came from.
 * @param[in] options  The options it was answered with; NULL for the defaults.
 * @param[in] answer   The answer.
 * @return 1 or 0; 0 for NULL arguments or invalid options.
 * Thread safety: any number of calls at once.
 */
GEOB_API int geob_answer_certified(const geob_form *form, const geob_query_options *options,
                                   const geob_answer *answer);

/** Scratch of queries on one form; one per thread. */
typedef struct geob_query_workspace geob_query_workspace;

/**
 * Make a workspace for queries on `form`, and on no other form (queries with it on
 * another are refused with GEOB_EMISMATCH). Free it before the form.
 * @param[in]  form  A built or loaded form.
 * @param[out] ws    The workspace, NULL on failure.
 * @return GEOB_OK; GEOB_EINVAL for NULL arguments; GEOB_ENOMEM.
 * Thread safety: any number of calls at once; each thread then uses its own.
 */
GEOB_API geob_status geob_query_workspace_create(const geob_form *form, geob_query_workspace **ws);
/** Free the workspace (before its form); NULL does nothing. No other thread may be using it. */
GEOB_API void geob_query_workspace_free(geob_query_workspace *ws);

/**
 * Estimate and bounds for one pair: the geodesics from i (and from j on a scan with
 * holes, or for the form's estimate), the traced upper bound, in tight mode the rim term, and
 * the estimate: the filled scan's geodesic (exact: a run from i stopped once j is
 * settled; fast marching: a march from i kept to the ellipse about i and j), or the
 * form's distance after inserting both into it (samples keep their coordinates). The
 * same bounds as in geob_query_pairs(); on fast marching the filled estimate may
 * differ from a batch's by its rounding. (i, j) and (j, i) give one answer
 * bit for bit, i and j aside: every pair is answered with its smaller id first.
 *
 * @param[in]     form     A built or loaded form; not modified.
 * @param[in]     i, j     Vertex ids of the form's mesh.
 * @param[in]     options  NULL for defaults; n_threads and progress unused.
 * @param[in,out] ws       From geob_query_workspace_create(form); NULL makes one for
 *                         this call (slower: it allocates).
 * @param[out]    answer   The answer (untouched on failure).
 * @return GEOB_OK; GEOB_EINVAL (an id out of range, bad options); GEOB_EMISMATCH (ws
 *         made for another form); GEOB_ENOMEM.
 * Thread safety: any number of threads on one form, each with its own ws.
 */
GEOB_API geob_status geob_query_pair(const geob_form *form, geob_id i, geob_id j,
                                     const geob_query_options *options, geob_query_workspace *ws,
                                     geob_answer *answer);

/**
 * Many pairs at once, on all threads: each distinct vertex is marched and inserted
 * once, whatever the number of pairs it is in.
 *
 * @param[in]  form     A built or loaded form; not modified.
 * @param[in]  pairs    n_pairs by 2 vertex ids.
 * @param[in]  n_pairs  Number of pairs.
 * @param[in]  options  NULL for defaults; n_threads and progress are used.
 * @param[out] answers  n_pairs answers, in the order of the pairs; a pair and its
 *                      mirror get one answer bit for bit, so matrices are symmetric.
 * @return as geob_query_pair(), naming the pair at fault; GEOB_ECANCELED.
 * Thread safety: any number of calls at once on one form, each on its own n_threads.
 */
GEOB_API geob_status geob_query_pairs(const geob_form *form, const geob_id *pairs, size_t n_pairs,
                                      const geob_query_options *options, geob_answer *answers);

/**
 * Estimate and bounds from one vertex to every vertex (the distance field of the
 * paper's Figure 8). Targets use the coordinates every vertex got when the form was
 * built (against its nearest samples); the rim term of the tight bound uses a relaxed
 * form, min over rim vertices u of K(u) + delta(u, j), from one more march, and the
 * upper bound reuses traced paths (both still bounds).
 *
 * @param[in]  form     A built or loaded form; not modified.
 * @param[in]  source   Vertex id of the form's mesh.
 * @param[in]  options  NULL for defaults; n_threads is used, progress is not.
 * @param[in,out] ws    From geob_query_workspace_create(form); NULL makes one for this
 *                      call (slower: it allocates). Its first field allocates 3 n_verts
 *                      values more, kept for the next.
 * @param[out] estimate, lower, upper  n_verts values each, in coordinate units (any
 *                      may be NULL).
 * @return as geob_query_pair().
 * Thread safety: any number of calls at once on one form, each on its own n_threads.
 */
GEOB_API geob_status geob_query_field(const geob_form *form, geob_id source,
                                      const geob_query_options *options, geob_query_workspace *ws,
                                      double *estimate, double *lower, double *upper);

/**
 * The bounds of a scan alone: certified intervals without a form, a fill or an
 * embedding, for a caller who wants to know how far the scan's own geodesic can be
 * trusted. The same bounds as geob_query_pair() (geob_bounds), from the same marches;
 * the estimate is the scan's geodesic clamped into them (source GEOB_SOURCE_SCAN), so
 * for a pair not flagged exact it is an upper bound, not a guess at the complete
 * surface. Made once per mesh (its rim table, like an FFTW plan); each pair then costs
 * its marches. It holds one thread's workspace: one per thread.
 */
typedef struct geob_scan_bounds geob_scan_bounds;

/**
 * Make the bounds of `mesh` under `options` (checked here, once).
 * @param[in]  mesh     A mesh without errors; it must outlive the bounds.
 * @param[in]  options  NULL for defaults (tight bounds on exact geodesics); estimate,
 *                      n_threads and progress unused.
 * @param[out] out      The bounds; NULL on failure.
 * @return GEOB_OK; GEOB_EINVAL (NULL arguments, bad options); GEOB_EMESH (a mesh with
 *         errors); GEOB_ENOMEM.
 * Thread safety: any number of calls at once, on one mesh too.
 */
GEOB_API geob_status geob_scan_bounds_create(const geob_mesh *mesh,
                                             const geob_query_options *options,
                                             geob_scan_bounds **out);
/** Free the bounds; NULL does nothing. */
GEOB_API void geob_scan_bounds_free(geob_scan_bounds *bounds);

/**
 * The interval of one pair on the scan alone: lower, upper, exact, holed_geodesic,
 * fmm_distance, n_edges and n_rim as geob_query_pair() gives them, bit for bit, for
 * the same options on a form of this mesh; the estimate is the scan's geodesic clamped
 * into the interval. (i, j) and (j, i) give one answer, i and j aside.
 * @param[in,out] bounds  From geob_scan_bounds_create().
 * @param[in]     i, j    Vertex ids of its mesh.
 * @param[out]    answer  The answer (untouched on failure).
 * @return GEOB_OK; GEOB_EINVAL (NULL arguments, an id out of range); GEOB_ENOMEM;
 *         GEOB_ELIMIT (exact geodesics' window limit).
 * Thread safety: one call at a time on one geob_scan_bounds.
 */
GEOB_API geob_status geob_scan_bounds_pair(geob_scan_bounds *bounds, geob_id i, geob_id j,
                                           geob_answer *answer);

/**
 * Whether the answer's interval is guaranteed, by the rule of geob_answer_certified():
 * tight bounds on exact geodesics, or paper bounds on a pair not flagged exact, on a
 * manifold mesh.
 * @return 1 or 0; 0 for NULL arguments.
 */
GEOB_API int geob_scan_bounds_certified(const geob_scan_bounds *bounds, const geob_answer *answer);

#ifdef __cplusplus
}
#endif

#endif /* GEOBOUND_H */
