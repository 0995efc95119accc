/*
 * The public face of the mesh module: reading files and buffers, making meshes from
 * arrays, and the getters. Files are read whole into memory and parsed from there,
 * so that every parser reports byte offsets and lines the same way and can be fuzzed
 * on buffers.
 */
#include "mesh/mesh.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static const geob_mesh_options mesh_defaults = {
    .struct_size = sizeof(geob_mesh_options),
    .format = GEOB_FORMAT_AUTO,
    .keep_invalid = 0,
    .allow_nonmanifold = 0,
};

GEOB_DEFINE_OPTIONS_INIT(geob_mesh_options_init_sized, geob_mesh_options, mesh_defaults)

static geob_status take_mesh_options(const geob_mesh_options *user, geob_mesh_options *o)
{
    geob_status st = geob_options_take(o, sizeof *o, &mesh_defaults, user, "mesh options");
    if (st)
        return st;
    if (o->format < GEOB_FORMAT_AUTO || o->format > GEOB_FORMAT_STL)
        return geob_fail(GEOB_EINVAL,
                         "mesh options: format = %d, must be one of "
                         "GEOB_FORMAT_AUTO, _PLY, _OFF, _OBJ, _STL",
                         (int)o->format);
    return GEOB_OK;
}

/* The format a file's first len bytes announce, or AUTO if they announce none; binary
 * STL has no magic, only its size (file_size bytes) against the count it holds. */
static geob_mesh_format sniff_format(const char *buf, size_t len, uint64_t file_size)
{
    if (len >= 3 && memcmp(buf, "ply", 3) == 0)
        return GEOB_FORMAT_PLY;
    if (mesh_stl_is_binary_size(buf, len, file_size) || mesh_stl_starts_ascii(buf, len))
        return GEOB_FORMAT_STL;
    size_t i = 0;
    while (i < len && (buf[i] == ' ' || buf[i] == '\t' || buf[i] == '\r' || buf[i] == '\n'))
        i++;
    static const char *const off_heads[] = {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "STCOFF"};
    for (size_t k = 0; k < sizeof off_heads / sizeof *off_heads; k++) {
        size_t n = strlen(off_heads[k]);
        if (len - i >= n && memcmp(buf + i, off_heads[k], n) == 0)
            return GEOB_FORMAT_OFF;
    }
    /* OBJ has no magic: take a file with a "v " line near its start for one. */
    for (size_t k = i; k + 1 < len && k < 65536; k++)
        if ((k == 0 || buf[k - 1] == '\n') && buf[k] == 'v' &&
            (buf[k + 1] == ' ' || buf[k + 1] == '\t'))
            return GEOB_FORMAT_OBJ;
    return GEOB_FORMAT_AUTO;
}

static geob_mesh_format format_from_extension(const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot || strchr(dot, '/'))
        return GEOB_FORMAT_AUTO;
    if (strcasecmp(dot, ".ply") == 0)
        return GEOB_FORMAT_PLY;
    if (strcasecmp(dot, ".off") == 0)
        return GEOB_FORMAT_OFF;
    if (strcasecmp(dot, ".obj") == 0)
        return GEOB_FORMAT_OBJ;
    if (strcasecmp(dot, ".stl") == 0)
        return GEOB_FORMAT_STL;
    return GEOB_FORMAT_AUTO;
}

/* Bytes of a file's start that geob_mesh_read() checks before reading it whole. */
enum { HEAD_BYTES = 4096 };

/* Whether a file's first bytes can start `format`: PLY starts with its magic line;
 * ASCII OFF and OBJ are text, so a NUL byte in their first bytes means binary data
 * (the parsers say the same of the whole file, later and slower). */
static geob_status check_head(const char *head, size_t n, const char *path, geob_mesh_format format)
{
    const char *nul = memchr(head, '\0', n);
    switch (format) {
    case GEOB_FORMAT_PLY:
        if (n < 4 || memcmp(head, "ply", 3) != 0 || (head[3] != '\n' && head[3] != '\r'))
            return geob_fail(GEOB_EPARSE,
                             "%s: not a PLY file (it does not start with the line "
                             "'ply')",
                             path);
        return GEOB_OK;
    case GEOB_FORMAT_OFF:
    case GEOB_FORMAT_OBJ:
        if (nul)
            return geob_fail(GEOB_EPARSE, "%s: byte %zu: a NUL byte: binary data, not an %s file",
                             path, (size_t)(nul - head), format == GEOB_FORMAT_OFF ? "OFF" : "OBJ");
        return GEOB_OK;
    default: return GEOB_OK;
    }
}

static geob_status parse_buffer(const char *buf, size_t len, const char *name,
                                geob_mesh_format format, const geob_mesh_options *o,
                                geob_mesh **out)
{
    if (format == GEOB_FORMAT_AUTO)
        format = sniff_format(buf, len, len);
    mesh_data md;
    geob_status st;
    switch (format) {
    case GEOB_FORMAT_PLY:
        mesh_data_init(&md, name, MESH_LOC_LINE);
        st = mesh_parse_ply(buf, len, &md);
        break;
    case GEOB_FORMAT_OFF:
        mesh_data_init(&md, name, MESH_LOC_LINE);
        st = mesh_parse_off(buf, len, &md);
        break;
    case GEOB_FORMAT_OBJ:
        mesh_data_init(&md, name, MESH_LOC_LINE);
        st = mesh_parse_obj(buf, len, &md);
        break;
    case GEOB_FORMAT_STL:
        mesh_data_init(&md, name, MESH_LOC_LINE); /* binary STL switches to bytes */
        st = mesh_parse_stl(buf, len, &md);
        break;
    default:
        return geob_fail(GEOB_EPARSE,
                         "%s: not a PLY, OFF, OBJ or STL file (unknown extension, "
                         "and the content starts with none of their headers)",
                         name);
    }
    if (st) {
        mesh_data_release(&md);
        return st;
    }
    return mesh_finish(&md, o, out);
}

geob_status geob_mesh_read_buffer(const void *data, size_t size, const char *name,
                                  const geob_mesh_options *options, geob_mesh **mesh)
{
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_mesh_read_buffer: mesh (the output) is NULL");
    *mesh = NULL;
    if (!data && size)
        return geob_fail(GEOB_EINVAL, "geob_mesh_read_buffer: data is NULL");
    geob_mesh_options o;
    geob_status st = take_mesh_options(options, &o);
    if (st)
        return st;
    return parse_buffer(data ? data : "", size, name ? name : "(buffer)", o.format, &o, mesh);
}

geob_status geob_mesh_read(const char *path, const geob_mesh_options *options, geob_mesh **mesh)
{
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_mesh_read: mesh (the output) is NULL");
    *mesh = NULL;
    if (!path)
        return geob_fail(GEOB_EINVAL, "geob_mesh_read: path is NULL");
    geob_mesh_options o;
    geob_status st = take_mesh_options(options, &o);
    if (st)
        return st;

    /* the start first: a file that cannot be the format (a 2 GB file of zeros named
     * .ply took 6.9 s and 2.1 GB to be refused when read whole) fails at once */
    char head[HEAD_BYTES];
    size_t n_head;
    if ((st = geob_read_head(path, head, sizeof head, &n_head)))
        return st;
    struct stat sb; /* binary STL is known by its size; geob_read_head saw a regular file */
    uint64_t file_size = stat(path, &sb) == 0 ? (uint64_t)sb.st_size : 0;
    geob_mesh_format format = o.format;
    if (format == GEOB_FORMAT_AUTO)
        format = format_from_extension(path);
    if (format == GEOB_FORMAT_AUTO &&
        (format = sniff_format(head, n_head, file_size)) == GEOB_FORMAT_AUTO)
        return geob_fail(GEOB_EPARSE,
                         "%s: not a PLY, OFF, OBJ or STL file (unknown extension, "
                         "and the content starts with none of their headers)",
                         path);
    if ((st = check_head(head, n_head, path, format)) ||
        (format == GEOB_FORMAT_STL && (st = mesh_stl_check_size(head, n_head, file_size, path))))
        return st;
    void *buf = NULL;
    size_t size = 0;
    if ((st = geob_read_file(path, &buf, &size)))
        return st;
    st = parse_buffer(buf, size, path, format, &o, mesh);
    geob_free(buf);
    return st;
}

geob_status geob_mesh_create(size_t n_verts, const double *xyz, size_t n_faces,
                             const geob_id *faces, const geob_mesh_options *options,
                             geob_mesh **mesh)
{
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_mesh_create: mesh (the output) is NULL");
    *mesh = NULL;
    if ((n_verts && !xyz) || (n_faces && !faces))
        return geob_fail(GEOB_EINVAL, "geob_mesh_create: %s is NULL with a count of %zu",
                         n_verts && !xyz ? "xyz" : "faces", n_verts && !xyz ? n_verts : n_faces);
    if (n_verts >= GEOB_NONE || n_faces > GEOB_MAX_FACES)
        return geob_fail(GEOB_EINVAL,
                         "geob_mesh_create: %zu vertices and %zu faces; geobound "
                         "takes fewer than %u vertices and at most %zu faces",
                         n_verts, n_faces, GEOB_NONE, GEOB_MAX_FACES);
    geob_mesh_options o;
    geob_status st = take_mesh_options(options, &o);
    if (st)
        return st;
    double *own_xyz = geob_alloc_array(n_verts + 1, 3 * sizeof *own_xyz);
    geob_id *own_faces = geob_alloc_array(n_faces + 1, 3 * sizeof *own_faces);
    if (!own_xyz || !own_faces) {
        geob_free(own_xyz);
        geob_free(own_faces);
        return geob_fail(GEOB_ENOMEM,
                         "geob_mesh_create: no memory for %zu vertices and %zu "
                         "faces",
                         n_verts, n_faces);
    }
    if (n_verts)
        memcpy(own_xyz, xyz, 3 * n_verts * sizeof *own_xyz);
    if (n_faces)
        memcpy(own_faces, faces, 3 * n_faces * sizeof *own_faces);
    mesh_data md;
    mesh_data_init(&md, "mesh arrays", MESH_LOC_NONE);
    mesh_data_take_arrays(&md, own_xyz, n_verts, own_faces, n_faces);
    return mesh_finish(&md, &o, mesh);
}

/* A copy of n bytes at src (NULL for NULL); *ok turns false when out of memory. */
static void *copy_bytes(const void *src, size_t count, size_t size, bool *ok)
{
    if (!src)
        return NULL;
    void *copy = geob_alloc_array(count + 1, size);
    if (!copy)
        *ok = false;
    else
        memcpy(copy, src, count * size);
    return copy;
}

#define COPY(field, count) (out->field = copy_bytes(src->field, (count), sizeof *src->field, &ok))

static bool copy_problems(const mesh_problems *src, mesh_problems *out)
{
    bool ok = true;
    *out = *src;
    out->cap_recorded = src->n_recorded;
    COPY(recorded, src->n_recorded);
    if (!out->recorded)
        out->n_recorded = out->cap_recorded = 0;
    for (size_t k = 0; out->recorded && k < src->n_recorded; k++)
        if (src->recorded[k].message &&
            !(out->recorded[k].message = geob_strdup(src->recorded[k].message))) {
            for (size_t j = k; j < src->n_recorded; j++)
                out->recorded[j].message = NULL; /* not this copy's to free */
            ok = false;
            break;
        }
    return ok;
}

/* Every array copied as it is: the mesh_finish() of the same vertices and faces would
 * give the same arrays, in a twentieth of the time at 200,000 vertices. The stencils
 * are not: the copy builds its own on first use, if it ever marches. */
geob_status mesh_copy(const geob_mesh *src, geob_mesh **out_mesh)
{
    *out_mesh = NULL;
    geob_mesh *out = geob_calloc(1, sizeof *out);
    if (!out)
        return geob_fail(GEOB_ENOMEM, "%s: no memory to copy the mesh", src->name);
    bool ok = true;
    size_t n = src->n_verts, e = src->n_edges, f = src->n_faces, l = src->n_rim_loops;
    *out = *src;
    out->problems = (mesh_problems){0};
    out->stencils = (mesh_stencils){0};
    if (mesh_lock_init(out)) { /* its own lock; its stencils built on first use, if ever */
        geob_free(out);
        return geob_fail(GEOB_ENOMEM, "%s: no memory to copy the mesh", src->name);
    }
    out->name = geob_strdup(src->name);
    ok = out->name != NULL;
    COPY(xyz, 3 * n);
    COPY(faces, 3 * f);
    COPY(edge_verts, 2 * e);
    COPY(edge_faces, 2 * e);
    COPY(edge_n_faces, e);
    COPY(face_edges, 3 * f);
    COPY(vert_face_start, n + 1);
    COPY(vert_face, src->vert_face_start ? src->vert_face_start[n] : 0);
    COPY(fin_edge, src->n_fin_edges);
    COPY(fin_face_start, src->n_fin_edges + 1);
    COPY(fin_face, src->fin_face_start ? src->fin_face_start[src->n_fin_edges] : 0);
    COPY(nbr_start, n + 1);
    COPY(nbr, src->nbr_start ? src->nbr_start[n] : 0);
    COPY(nbr_rim, src->nbr_start ? src->nbr_start[n] / 8 + 1 : 0);
    COPY(is_rim_vertex, n);
    COPY(can_bend, n);
    COPY(loop_start, l + 1);
    COPY(loop_verts, src->loop_start ? src->loop_start[l] : 0);
    COPY(loop_length, l);
    COPY(loop_closed, l);
    COPY(component, n);
    ok = copy_problems(&src->problems, &out->problems) && ok;
    if (!ok) {
        geob_mesh_free(out);
        return geob_fail(GEOB_ENOMEM, "%s: no memory to copy the mesh", src->name);
    }
    *out_mesh = out;
    return GEOB_OK;
}

#undef COPY

void geob_mesh_free(geob_mesh *mesh)
{
    if (!mesh)
        return;
    GEOB_FREE_ALL(mesh->name, mesh->xyz, mesh->faces, mesh->edge_verts, mesh->edge_faces,
                  mesh->edge_n_faces, mesh->face_edges, mesh->vert_face_start, mesh->vert_face,
                  mesh->fin_edge, mesh->fin_face_start, mesh->fin_face, mesh->nbr_start, mesh->nbr,
                  mesh->nbr_rim, mesh->is_rim_vertex, mesh->can_bend, mesh->loop_start,
                  mesh->loop_verts, mesh->loop_length, mesh->loop_closed, mesh->component);
    mesh_problems_release(&mesh->problems);
    mesh_stencils_release(&mesh->stencils);
    if (mesh->lock_made)
        pthread_mutex_destroy(&mesh->stencils_lock);
    geob_free(mesh);
}

geob_status mesh_lock_init(geob_mesh *mesh)
{
    atomic_init(&mesh->stencils_built, false);
    mesh->lock_made = pthread_mutex_init(&mesh->stencils_lock, NULL) == 0;
    return mesh->lock_made ? GEOB_OK : GEOB_ENOMEM;
}

geob_status mesh_stencils_ready(const geob_mesh *mesh)
{
    geob_mesh *m = (geob_mesh *)mesh; /* a cache: built once, read-only after */
    if (atomic_load_explicit(&m->stencils_built, memory_order_acquire))
        return GEOB_OK;
    if (mesh->problems.n_errors > 0)
        return GEOB_OK; /* nothing marches on such a mesh (mesh_require_valid) */
    pthread_mutex_lock(&m->stencils_lock);
    geob_status st = GEOB_OK;
    if (!atomic_load_explicit(&m->stencils_built, memory_order_relaxed) &&
        (st = mesh_stencils_build(mesh, true, &m->stencils)) == GEOB_OK)
        atomic_store_explicit(&m->stencils_built, true, memory_order_release);
    pthread_mutex_unlock(&m->stencils_lock);
    return st;
}

/* accessors, one a line */
/* clang-format off */
size_t geob_mesh_n_verts(const geob_mesh *mesh) { return mesh->n_verts; }
size_t geob_mesh_n_faces(const geob_mesh *mesh) { return mesh->n_faces; }
size_t geob_mesh_n_edges(const geob_mesh *mesh) { return mesh->n_edges; }
size_t geob_mesh_n_rim_edges(const geob_mesh *mesh) { return mesh->n_rim_edges; }
size_t geob_mesh_n_rim_loops(const geob_mesh *mesh) { return mesh->n_rim_loops; }
size_t geob_mesh_n_components(const geob_mesh *mesh) { return mesh->n_components; }
size_t geob_mesh_n_nonmanifold_edges(const geob_mesh *mesh) { return mesh->n_nonmanifold_edges; }
size_t geob_mesh_n_nonmanifold_vertices(const geob_mesh *mesh)
{
    return mesh->n_nonmanifold_vertices;
}
double geob_mesh_mean_edge_length(const geob_mesh *mesh) { return mesh->mean_edge_length; }
const double *geob_mesh_coords(const geob_mesh *mesh) { return mesh->xyz; }
const geob_id *geob_mesh_faces(const geob_mesh *mesh) { return mesh->faces; }
/* clang-format on */

geob_id geob_mesh_component(const geob_mesh *mesh, geob_id v)
{
    return v < mesh->n_verts ? mesh->component[v] : GEOB_NONE;
}

geob_status geob_mesh_rim_loop(const geob_mesh *mesh, size_t loop, geob_rim_loop *out)
{
    if (loop >= mesh->n_rim_loops)
        return geob_fail(GEOB_EINVAL, "rim loop %zu of %zu", loop, mesh->n_rim_loops);
    size_t n = mesh->loop_start[loop + 1] - mesh->loop_start[loop];
    int closed = mesh->loop_closed[loop];
    *out = (geob_rim_loop){.verts = mesh->loop_verts + mesh->loop_start[loop],
                           .n_verts = n,
                           .n_edges = closed ? n : n - 1,
                           .length = mesh->loop_length[loop],
                           .closed = closed};
    return GEOB_OK;
}

const char *geob_problem_kind_name(geob_problem_kind kind)
{
    static const char *const names[GEOB_PROBLEM_KIND_COUNT] = {
        [GEOB_PROBLEM_INDEX_RANGE] = "index_out_of_range",
        [GEOB_PROBLEM_SHORT_FACE] = "short_face",
        [GEOB_PROBLEM_NONFINITE] = "nonfinite_coordinate",
        [GEOB_PROBLEM_REPEATED_VERTEX] = "repeated_vertex",
        [GEOB_PROBLEM_NONMANIFOLD_EDGE] = "nonmanifold_edge",
        [GEOB_PROBLEM_NONMANIFOLD_VERTEX] = "nonmanifold_vertex",
        [GEOB_PROBLEM_DEGENERATE_FACE] = "degenerate_face",
        [GEOB_PROBLEM_DUPLICATE_VERTEX] = "duplicate_vertex",
        [GEOB_PROBLEM_UNREFERENCED_VERTEX] = "unreferenced_vertex",
        [GEOB_PROBLEM_ORIENTATION] = "inconsistent_orientation",
    };
    if ((int)kind < 0 || kind >= GEOB_PROBLEM_KIND_COUNT)
        return "unknown";
    return names[kind];
}

size_t geob_mesh_problem_count(const geob_mesh *mesh, geob_problem_kind kind)
{
    if ((int)kind < 0 || kind >= GEOB_PROBLEM_KIND_COUNT)
        return 0;
    return mesh->problems.count[kind];
}

/* accessors, one a line */
/* clang-format off */
size_t geob_mesh_n_errors(const geob_mesh *mesh) { return mesh->problems.n_errors; }
size_t geob_mesh_n_problems(const geob_mesh *mesh) { return mesh->problems.n_recorded; }
/* clang-format on */

geob_status geob_mesh_problem(const geob_mesh *mesh, size_t index, geob_problem *problem)
{
    if (index >= mesh->problems.n_recorded)
        return geob_fail(GEOB_EINVAL, "problem %zu of %zu recorded", index,
                         mesh->problems.n_recorded);
    const mesh_problem *p = &mesh->problems.recorded[index];
    *problem = (geob_problem){.kind = p->kind,
                              .is_error = p->is_error,
                              .element = p->element,
                              .other = p->other,
                              .message = p->message};
    return GEOB_OK;
}
