/*
 * From what a reader saw to a checked mesh.
 *
 * mesh_data collects vertices and polygons with their locations in the input;
 * mesh_finish() checks indices, coordinates and repeated vertices, keeps the valid
 * triangles, builds the topology (topology.c; the fast-marching stencils, stencil.c,
 * wait for their first use), and decides, from the errors found and the options,
 * whether the mesh is returned. Every problem is counted; the first GEOB_PROBLEMS_RECORDED of each
 * kind keep a message naming the element and its line or byte in the input.
 * Cost: O(V + F) apart from the duplicate-vertex sort, O(V log V).
 */
#include "mesh/mesh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void mesh_data_init(mesh_data *md, const char *name, mesh_loc_kind loc_kind)
{
    memset(md, 0, sizeof *md);
    md->name = name;
    md->loc_kind = loc_kind;
}

void mesh_problems_release(mesh_problems *p)
{
    for (size_t k = 0; k < p->n_recorded; k++)
        geob_free(p->recorded[k].message);
    geob_free(p->recorded);
    memset(p, 0, sizeof *p);
}

void mesh_data_release(mesh_data *md)
{
    GEOB_FREE_ALL(md->xyz, md->faces, md->vert_loc, md->tris, md->tri_polygon, md->tri_loc,
                  md->polygon);
    mesh_problems_release(&md->problems);
    mesh_data_init(md, md->name, md->loc_kind);
}

void mesh_data_take_arrays(mesh_data *md, double *xyz, size_t n_verts, geob_id *faces,
                           size_t n_faces)
{
    md->xyz = xyz;
    md->n_verts = md->cap_verts = n_verts;
    md->faces = faces;
    md->n_tris = md->n_polygons = n_faces;
}

/* Input locations are kept only for inputs that have them (not arrays). */
static uint64_t vertex_loc(const mesh_data *md, size_t v)
{
    return md->vert_loc ? md->vert_loc[v] : 0;
}

static uint64_t triangle_loc(const mesh_data *md, size_t t)
{
    return md->tri_loc ? md->tri_loc[t] : 0;
}

/* A capacity for `want` elements grown from cap: doubled from `first` (or from cap)
 * until it holds them, so that adding one at a time costs amortised O(1); exactly want
 * where the count is known (a reserve). */
static size_t grown_capacity(size_t cap, size_t want, size_t first, bool exact)
{
    if (exact)
        return want;
    cap = cap ? cap : first;
    while (cap < want)
        cap = cap > SIZE_MAX / 2 ? want : 2 * cap;
    return cap;
}

/* Room for `want` vertices (grown_capacity). */
static geob_status grow_verts(mesh_data *md, size_t want, bool exact)
{
    if (want <= md->cap_verts)
        return GEOB_OK;
    size_t cap = grown_capacity(md->cap_verts, want, 1024, exact);
    if (!geob_resize(&md->xyz, cap, 3 * sizeof *md->xyz) ||
        (md->loc_kind != MESH_LOC_NONE && !geob_resize(&md->vert_loc, cap, sizeof *md->vert_loc)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for %zu vertices", md->name, want);
    md->cap_verts = cap;
    return GEOB_OK;
}

/* Room for `want` triangles, as grow_verts(). */
static geob_status grow_tris(mesh_data *md, size_t want, bool exact)
{
    if (want <= md->cap_tris)
        return GEOB_OK;
    size_t cap = grown_capacity(md->cap_tris, want, 2048, exact);
    if (!geob_resize(&md->tris, cap, 3 * sizeof *md->tris) ||
        !geob_resize(&md->tri_polygon, cap, sizeof *md->tri_polygon) ||
        (md->loc_kind != MESH_LOC_NONE && !geob_resize(&md->tri_loc, cap, sizeof *md->tri_loc)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for %zu triangles", md->name, want);
    md->cap_tris = cap;
    return GEOB_OK;
}

geob_status mesh_data_reserve(mesh_data *md, size_t more_verts, size_t more_tris)
{
    size_t nv, nt;
    if (!geob_add_ok(md->n_verts, more_verts, &nv) || !geob_add_ok(md->n_tris, more_tris, &nt))
        return geob_fail(GEOB_ENOMEM, "%s: element counts overflow", md->name);
    geob_status st = grow_verts(md, nv, true);
    return st ? st : grow_tris(md, nt, true);
}

geob_status mesh_data_polygon_room(mesh_data *md, size_t n)
{
    if (n <= md->cap_polygon)
        return GEOB_OK;
    size_t cap = grown_capacity(md->cap_polygon, n, 16, false);
    if (!geob_resize(&md->polygon, cap, sizeof *md->polygon))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for a polygon of %zu vertices", md->name, n);
    md->cap_polygon = cap;
    return GEOB_OK;
}

geob_status mesh_data_add_vertex(mesh_data *md, double x, double y, double z, uint64_t loc)
{
    if (md->n_verts == md->cap_verts) {
        geob_status st = grow_verts(md, md->n_verts + 1, false);
        if (st)
            return st;
    }
    double *p = md->xyz + 3 * md->n_verts;
    p[0] = x;
    p[1] = y;
    p[2] = z;
    if (md->vert_loc)
        md->vert_loc[md->n_verts] = loc;
    md->n_verts++;
    return GEOB_OK;
}

void mesh_loc_format(char *buf, size_t size, const char *name, mesh_loc_kind kind, uint64_t loc)
{
    switch (kind) {
    case MESH_LOC_LINE:
        snprintf(buf, size, "%s: line %llu: ", name, (unsigned long long)loc);
        break;
    case MESH_LOC_BYTE:
        snprintf(buf, size, "%s: byte %llu: ", name, (unsigned long long)loc);
        break;
    default: snprintf(buf, size, "%s: ", name); break;
    }
}

void mesh_problems_add(mesh_problems *p, geob_problem_kind kind, int is_error, geob_id element,
                       geob_id other, const char *fmt, ...)
{
    p->count[kind]++;
    if (is_error)
        p->n_errors++;
    if (p->count[kind] > GEOB_PROBLEMS_RECORDED)
        return;
    if (p->n_recorded == p->cap_recorded) {
        size_t cap = p->cap_recorded ? 2 * p->cap_recorded : 16;
        mesh_problem *r = geob_realloc_array(p->recorded, cap, sizeof *r);
        if (!r) {
            p->out_of_memory = true;
            return;
        }
        p->recorded = r;
        p->cap_recorded = cap;
    }
    char text[512];
    va_list ap;
    va_start(ap, fmt);
    geob_vsnprintf_c(text, sizeof text, fmt, ap);
    va_end(ap);
    char *message = geob_strdup(text);
    if (!message) {
        p->out_of_memory = true;
        return;
    }
    p->recorded[p->n_recorded++] = (mesh_problem){.kind = kind,
                                                  .is_error = is_error,
                                                  .element = element,
                                                  .other = other,
                                                  .message = message};
}

geob_status mesh_data_add_polygon(mesh_data *md, size_t n, const int64_t *idx, uint64_t loc)
{
    size_t polygon = md->n_polygons++;
    if (n < 3) {
        char where[256];
        mesh_loc_format(where, sizeof where, md->name, md->loc_kind, loc);
        mesh_problems_add(&md->problems, GEOB_PROBLEM_SHORT_FACE, 1, GEOB_NONE, GEOB_NONE,
                          "%sface %zu has %zu vertices; a face needs at least 3 (left out)", where,
                          polygon, n);
        return GEOB_OK;
    }
    geob_status st = grow_tris(md, md->n_tris + (n - 2), false);
    if (st)
        return st;
    for (size_t k = 1; k + 1 < n; k++) {
        int64_t *t = md->tris + 3 * md->n_tris;
        t[0] = idx[0];
        t[1] = idx[k];
        t[2] = idx[k + 1];
        md->tri_polygon[md->n_tris] = polygon;
        if (md->tri_loc)
            md->tri_loc[md->n_tris] = loc;
        md->n_tris++;
    }
    return GEOB_OK;
}

void mesh_face_label(char *buf, size_t size, const mesh_locations *where, size_t face)
{
    size_t input = where->face_input ? where->face_input[face] : face;
    if (input == face)
        snprintf(buf, size, "face %zu", face);
    else
        snprintf(buf, size, "face %zu (mesh face %zu)", input, face);
}

/* The input face each kept triangle came from, where one differs from the triangle's
 * own number: made at the first that does, the triangles before it being their own. */
static bool note_input_face(size_t **table, size_t n_tris, size_t kept, size_t face)
{
    if (!*table && face != kept) {
        if (!(*table = geob_alloc_array(n_tris, sizeof **table)))
            return false;
        for (size_t t = 0; t < kept; t++)
            (*table)[t] = t;
    }
    if (*table)
        (*table)[kept] = face;
    return true;
}

/* Move the valid triangles into the mesh, recording the invalid ones, and release md's.
 * Keeps, per kept triangle, its location (where the input has them) and its input
 * face's number (where that is not the triangle's own) for later messages. Faces taken
 * as ids (mesh_data_take_arrays) are kept in place. */
static geob_status take_triangles(mesh_data *md, geob_mesh *mesh, uint64_t **tri_loc_out,
                                  size_t **tri_polygon_out)
{
    size_t n_kept = 0, n = md->n_tris;
    bool ok_memory = true;
    if (md->faces) {
        mesh->faces = md->faces;
        md->faces = NULL;
    } else {
        mesh->faces = geob_alloc_array(n, 3 * sizeof *mesh->faces);
    }
    uint64_t *tri_loc = md->tri_loc ? geob_alloc_array(n, sizeof *tri_loc) : NULL;
    size_t *tri_polygon = NULL;
    if (!mesh->faces || (md->tri_loc && !tri_loc)) {
        geob_free(tri_loc);
        return geob_fail(GEOB_ENOMEM, "%s: no memory for %zu faces", md->name, n);
    }
    const long long base = md->index_base;
    for (size_t t = 0; t < n && ok_memory; t++) {
        int64_t v[3];
        for (int k = 0; k < 3; k++)
            v[k] = md->tris ? md->tris[3 * t + k] : (int64_t)mesh->faces[3 * t + k];
        size_t face = md->tri_polygon ? md->tri_polygon[t] : t;
        char where[256];
        bool ok = true;
        for (int k = 0; k < 3 && ok; k++) {
            if (v[k] < 0 || (uint64_t)v[k] >= md->n_verts) {
                mesh_loc_format(where, sizeof where, md->name, md->loc_kind, triangle_loc(md, t));
                mesh_problems_add(&md->problems, GEOB_PROBLEM_INDEX_RANGE, 1, (geob_id)face,
                                  GEOB_NONE, "%sface %zu uses vertex %lld of %zu%s (left out)",
                                  where, face, (long long)v[k] + base, md->n_verts,
                                  base ? " (numbered from 1)" : "");
                ok = false;
            }
        }
        if (ok && (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])) {
            int64_t rep = v[0] == v[1] || v[0] == v[2] ? v[0] : v[1];
            mesh_loc_format(where, sizeof where, md->name, md->loc_kind, triangle_loc(md, t));
            mesh_problems_add(&md->problems, GEOB_PROBLEM_REPEATED_VERTEX, 1, (geob_id)face,
                              (geob_id)rep,
                              "%sface %zu uses vertex %lld twice (%lld %lld %lld; "
                              "left out)",
                              where, face, (long long)rep + base, (long long)v[0] + base,
                              (long long)v[1] + base, (long long)v[2] + base);
            ok = false;
        }
        if (!ok)
            continue;
        for (int k = 0; k < 3; k++) /* n_kept <= t: in place is safe */
            mesh->faces[3 * n_kept + k] = (geob_id)v[k];
        if (tri_loc)
            tri_loc[n_kept] = md->tri_loc[t];
        ok_memory = note_input_face(&tri_polygon, n, n_kept, face);
        n_kept++;
    }
    mesh->n_faces = n_kept;
    /* the mesh's copy is all that is read from here on */
    GEOB_FREE_ALL(md->tris, md->tri_polygon, md->tri_loc);
    md->tris = NULL;
    md->tri_polygon = NULL;
    md->tri_loc = NULL;
    md->cap_tris = 0;
    if (!ok_memory) {
        geob_free(tri_loc);
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the input numbers of %zu faces", md->name,
                         n);
    }
    *tri_loc_out = tri_loc;
    *tri_polygon_out = tri_polygon;
    return GEOB_OK;
}

static void check_coordinates(mesh_data *md)
{
    for (size_t v = 0; v < md->n_verts; v++) {
        const double *p = md->xyz + 3 * v;
        bool finite = isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
        if (finite && fabs(p[0]) <= GEOB_COORD_LIMIT && fabs(p[1]) <= GEOB_COORD_LIMIT &&
            fabs(p[2]) <= GEOB_COORD_LIMIT)
            continue;
        char where[256];
        mesh_loc_format(where, sizeof where, md->name, md->loc_kind, vertex_loc(md, v));
        if (finite) /* past the limit: lengths' fourth powers would overflow */
            mesh_problems_add(&md->problems, GEOB_PROBLEM_NONFINITE, 1, (geob_id)v, GEOB_NONE,
                              "%svertex %lld has a coordinate beyond %g (%g %g %g): too large "
                              "for its geometry to be computed; scale the mesh down",
                              where, (long long)v + md->index_base, GEOB_COORD_LIMIT, p[0], p[1],
                              p[2]);
        else
            mesh_problems_add(&md->problems, GEOB_PROBLEM_NONFINITE, 1, (geob_id)v, GEOB_NONE,
                              "%svertex %lld has a non-finite coordinate (%g %g %g)", where,
                              (long long)v + md->index_base, p[0], p[1], p[2]);
    }
}

/* A vertex's position and id, sorted so that equal positions meet. */
typedef struct vertex_key {
    double x, y, z;
    geob_id v;
} vertex_key;

static int compare_positions(const void *pa, const void *pb)
{
    const vertex_key *a = pa, *b = pb;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    if (a->y != b->y)
        return a->y < b->y ? -1 : 1;
    if (a->z != b->z)
        return a->z < b->z ? -1 : 1;
    return a->v < b->v ? -1 : a->v > b->v;
}

/* Pairs of vertices with equal coordinates: each later one is reported against the
 * first of its position. Non-finite vertices, reported already, are left out (NaN has
 * no order). */
static geob_status check_duplicates(mesh_data *md)
{
    size_t n = md->n_verts, m = 0;
    vertex_key *keys = geob_alloc_array(n ? n : 1, sizeof *keys);
    if (!keys)
        return geob_fail(GEOB_ENOMEM, "%s: no memory to look for duplicate vertices", md->name);
    for (size_t v = 0; v < n; v++) {
        const double *p = md->xyz + 3 * v;
        if (isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))
            keys[m++] = (vertex_key){p[0], p[1], p[2], (geob_id)v};
    }
    qsort(keys, m, sizeof *keys, compare_positions);
    size_t first = 0;
    for (size_t k = 1; k < m; k++) {
        const vertex_key *a = &keys[first], *b = &keys[k];
        if (a->x == b->x && a->y == b->y && a->z == b->z) {
            char where[256];
            mesh_loc_format(where, sizeof where, md->name, md->loc_kind, vertex_loc(md, b->v));
            mesh_problems_add(&md->problems, GEOB_PROBLEM_DUPLICATE_VERTEX, 0, b->v, a->v,
                              "%svertex %lld has the coordinates of vertex %lld (%g %g %g)", where,
                              (long long)b->v + md->index_base, (long long)a->v + md->index_base,
                              b->x, b->y, b->z);
        } else {
            first = k;
        }
    }
    geob_free(keys);
    return GEOB_OK;
}

/* Faces whose area is zero next to their size (height below 1e-12 of the longest
 * edge): fast marching crosses them along their edges only. */
static void check_degenerate(mesh_data *md, const geob_mesh *mesh, const mesh_locations *where_at)
{
    for (size_t f = 0; f < mesh->n_faces; f++) {
        const geob_id *v = mesh->faces + 3 * f;
        const double *p = mesh->xyz + 3 * v[0], *q = mesh->xyz + 3 * v[1],
                     *r = mesh->xyz + 3 * v[2];
        bool finite = true;
        for (int k = 0; k < 3; k++)
            finite = finite && isfinite(p[k]) && isfinite(q[k]) && isfinite(r[k]);
        if (!finite)
            continue; /* its vertex is reported already */
        double e1[3], e2[3], e3[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = q[k] - p[k];
            e2[k] = r[k] - p[k];
            e3[k] = r[k] - q[k];
        }
        double cx = e1[1] * e2[2] - e1[2] * e2[1];
        double cy = e1[2] * e2[0] - e1[0] * e2[2];
        double cz = e1[0] * e2[1] - e1[1] * e2[0];
        double twice_area = sqrt(cx * cx + cy * cy + cz * cz);
        double l1 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
        double l2 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
        double l3 = e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2];
        double longest2 = fmax(l1, fmax(l2, l3));
        if (!(twice_area > 1e-12 * longest2)) {
            char where[256], face[64], shape[160];
            mesh_loc_format(where, sizeof where, md->name, md->loc_kind,
                            where_at->face_loc ? where_at->face_loc[f] : 0);
            mesh_face_label(face, sizeof face, where_at, f);
            long long base = md->index_base;
            /* a needle: two corners (nearly) at one place; else a cap: one corner on the
             * side across from it (edges p-q, p-r, q-r hold l1, l2, l3) */
            double shortest2 = fmin(l1, fmin(l2, l3));
            if (!(shortest2 > 1e-12 * longest2)) {
                geob_id a = shortest2 == l1 ? v[0] : shortest2 == l2 ? v[0] : v[1];
                geob_id b = shortest2 == l1 ? v[1] : v[2];
                if (shortest2 == 0)
                    snprintf(shape, sizeof shape, "a needle: vertices %lld and %lld coincide",
                             a + base, b + base);
                else
                    geob_snprintf_c(shape, sizeof shape,
                                    "a needle: vertices %lld and %lld are "
                                    "%.3g apart",
                                    a + base, b + base, sqrt(shortest2));
            } else {
                int far = longest2 == l3 ? 0 : longest2 == l2 ? 1 : 2; /* across the longest */
                snprintf(shape, sizeof shape, "a cap: vertex %lld lies on the edge %lld-%lld",
                         v[far] + base, v[(far + 1) % 3] + base, v[(far + 2) % 3] + base);
            }
            mesh_problems_add(&md->problems, GEOB_PROBLEM_DEGENERATE_FACE, 0, (geob_id)f, GEOB_NONE,
                              "%s%s (%lld %lld %lld) has zero area: %s", where, face, v[0] + base,
                              v[1] + base, v[2] + base, shape);
        }
    }
}

/* Errors first, then by kind, each kind in input order: the order users read them. */
static geob_status order_problems(mesh_problems *p, const char *name)
{
    size_t n = p->n_recorded, k = 0;
    mesh_problem *sorted = geob_alloc_array(n, sizeof *sorted);
    if (!sorted)
        return geob_fail(GEOB_ENOMEM, "%s: no memory to sort the mesh's problems", name);
    for (int is_error = 1; is_error >= 0; is_error--)
        for (int kind = 0; kind < GEOB_PROBLEM_KIND_COUNT; kind++)
            for (size_t i = 0; i < n; i++)
                if (p->recorded[i].is_error == is_error && (int)p->recorded[i].kind == kind)
                    sorted[k++] = p->recorded[i];
    geob_free(p->recorded);
    p->recorded = sorted;
    p->cap_recorded = n;
    return GEOB_OK;
}

geob_status mesh_require_valid(const geob_mesh *mesh, const char *stage)
{
    const mesh_problems *p = &mesh->problems;
    if (p->n_errors == 0)
        return GEOB_OK;
    const char *first = p->n_recorded && p->recorded[0].is_error ? p->recorded[0].message : "";
    if (p->n_errors == 1)
        return geob_fail(GEOB_EMESH, "%s: the mesh has an error: %s", stage, first);
    return geob_fail(GEOB_EMESH, "%s: the mesh has %zu errors; the first: %s", stage, p->n_errors,
                     first);
}

geob_status mesh_check_vertices(const geob_mesh *mesh, const geob_id *ids, size_t n,
                                const char *stage, const char *what)
{
    for (size_t k = 0; k < n; k++)
        if (ids[k] >= mesh->n_verts)
            return geob_fail(GEOB_EINVAL, "%s: %s %zu is vertex %u of %zu", stage, what, k, ids[k],
                             mesh->n_verts);
    return GEOB_OK;
}

geob_status mesh_finish(mesh_data *md, const geob_mesh_options *options, geob_mesh **out)
{
    geob_status st = GEOB_OK;
    uint64_t *tri_loc = NULL;
    size_t *tri_polygon = NULL;
    geob_mesh *mesh = NULL;
    *out = NULL;

    if (md->n_verts >= GEOB_NONE || md->n_tris > GEOB_MAX_FACES) {
        st = geob_fail(GEOB_ELIMIT,
                       "%s: %zu vertices and %zu triangles; geobound takes fewer "
                       "than %u vertices and at most %zu triangles",
                       md->name, md->n_verts, md->n_tris, GEOB_NONE, GEOB_MAX_FACES);
        goto done;
    }
    if (!(mesh = geob_calloc(1, sizeof *mesh)) || !(mesh->name = geob_strdup(md->name)) ||
        mesh_lock_init(mesh)) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the mesh", md->name);
        goto done;
    }
    check_coordinates(md);
    if ((st = check_duplicates(md)))
        goto done;
    if ((st = take_triangles(md, mesh, &tri_loc, &tri_polygon)))
        goto done;
    mesh->n_verts = md->n_verts;
    if (md->cap_verts > md->n_verts && md->n_verts) {
        /* the reader's room grew by doubling: the mesh keeps only what it holds (keeping
         * the larger block is harmless if the shrink fails) */
        double *fit = geob_realloc_array(md->xyz, md->n_verts, 3 * sizeof *fit);
        if (fit)
            md->xyz = fit;
    }
    mesh->xyz = md->xyz; /* taken over */
    md->xyz = NULL;
    md->cap_verts = 0;
    if (!mesh->xyz && !(mesh->xyz = geob_malloc(1))) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the mesh", md->name);
        goto done;
    }
    const mesh_locations where = {.name = md->name,
                                  .kind = md->loc_kind,
                                  .vert_loc = md->vert_loc,
                                  .face_loc = tri_loc,
                                  .face_input = tri_polygon,
                                  .index_base = md->index_base};
    check_degenerate(md, mesh, &where);

    mesh->problems = md->problems; /* topology adds its own problems here */
    memset(&md->problems, 0, sizeof md->problems);
    if ((st = mesh_topology_build(mesh, &where, options->allow_nonmanifold)))
        goto done;
    if (mesh->problems.out_of_memory) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory to record the mesh's problems", md->name);
        goto done;
    }
    if ((st = order_problems(&mesh->problems, md->name)))
        goto done;

    size_t n_errors = mesh->problems.n_errors;
    if (n_errors && !options->keep_invalid) {
        const mesh_problem *first = &mesh->problems.recorded[0];
        bool topology = first->kind == GEOB_PROBLEM_NONMANIFOLD_EDGE ||
                        first->kind == GEOB_PROBLEM_NONMANIFOLD_VERTEX;
        st = topology ? GEOB_EMESH : GEOB_EPARSE;
        if (n_errors == 1)
            geob_fail(st, "%s", first->message);
        else
            geob_fail(st, "%s (and %zu more errors)", first->message, n_errors - 1);
        goto done;
    }
    *out = mesh;
    mesh = NULL;
done:
    geob_free(tri_loc);
    geob_free(tri_polygon);
    geob_mesh_free(mesh);
    mesh_data_release(md);
    return st;
}
