/*
 * Wavefront OBJ reader: the geometry of `v` and `f` lines; everything else is skipped.
 *
 * The file is read in logical lines: a physical line that ends with '\' continues on
 * the next one; '#' starts a comment to the end of the logical line; CRLF is accepted.
 * - `v x y z [w]` (or `v x y z r g b`): the first three numbers; the rest is ignored.
 * - `f` with corners `a`, `a/b`, `a//c` or `a/b/c`: only the vertex index a is used;
 *   the others must be integers when present. Indices are 1-based; negative ones count
 *   back from the last vertex read so far (-1 is that vertex). They become 0-based
 *   int64 here; an index of 0 or one that does not parse is an error, one out of range
 *   is left to mesh_finish() to report.
 * - vn vt vp l p g o s usemtl mtllib and unknown keywords: skipped.
 * A file with a NUL byte (binary data) or without a vertex (empty, or text that is not
 * OBJ) is refused, though every line in it is skippable.
 * Polygons are fan-triangulated by mesh_data_add_polygon(). Locations are 1-based lines
 * (a continued line is named by its first). Nothing is read past len.
 * Cost: O(len) time; memory is the mesh's plus the longest polygon's indices.
 */
#include "mesh/mesh.h"

#include <stdlib.h>
#include <string.h>

typedef struct obj_reader {
    const char *buf;
    size_t len, pos; /* pos: the next byte to read */
    size_t line;     /* physical lines read so far */
    mesh_data *md;
} obj_reader;

/* The next logical line [*start, *end), comment cut off, continuation lines joined;
 * *first is the number of its first physical line. False at the end of the buffer. */
static bool obj_next_line(obj_reader *r, const char **start, const char **end, size_t *first)
{
    if (r->pos >= r->len)
        return false;
    const char *s = r->buf + r->pos;
    const char *e;
    *first = r->line + 1;
    for (;;) {
        const char *p = r->buf + r->pos;
        const char *nl = memchr(p, '\n', r->len - r->pos);
        e = nl ? nl : r->buf + r->len;
        r->pos = nl ? (size_t)(nl - r->buf) + 1 : r->len;
        r->line++;
        const char *last = e;
        if (last > p && last[-1] == '\r')
            last--;
        if (!(last > p && last[-1] == '\\' && nl && r->pos < r->len))
            break;
    }
    const char *hash = memchr(s, '#', (size_t)(e - s));
    *start = s;
    *end = hash ? hash : e;
    return true;
}

/* Blanks, line ends inside a joined line, and a '\' that continues a line. */
static bool obj_is_space(const char *p, const char *end)
{
    char c = *p;
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f')
        return true;
    if (c != '\\')
        return false;
    if (p + 1 == end || p[1] == '\n')
        return true;
    return p[1] == '\r' && (p + 2 == end || p[2] == '\n');
}

static bool obj_next_token(const char **p, const char *end, mesh_token *t)
{
    const char *s = *p;
    while (s < end && obj_is_space(s, end))
        s++;
    if (s == end) {
        *p = s;
        return false;
    }
    const char *e = s;
    while (e < end && !obj_is_space(e, end))
        e++;
    t->s = s;
    t->n = (size_t)(e - s);
    *p = e;
    return true;
}

static geob_status obj_read_vertex(obj_reader *r, const char *s, const char *e, size_t line)
{
    const char *name = r->md->name;
    double xyz[3];
    mesh_token t;
    for (int k = 0; k < 3; k++) {
        if (!obj_next_token(&s, e, &t))
            return mesh_parse_fail(name, line, "vertex %zu has %d coordinates; x y z needed",
                                   r->md->n_verts + 1, k);
        if (!mesh_token_double(t, &xyz[k]))
            return mesh_parse_fail(name, line, "vertex %zu: '%.*s' is not a number",
                                   r->md->n_verts + 1, mesh_token_width(t), t.s);
    }
    return mesh_data_add_vertex(r->md, xyz[0], xyz[1], xyz[2], line);
}

/* One corner "a", "a/b", "a//c" or "a/b/c" into a 0-based vertex index. */
static geob_status obj_parse_corner(obj_reader *r, mesh_token t, size_t line, int64_t *out)
{
    const char *name = r->md->name;
    size_t face = r->md->n_polygons;
    mesh_token part[3];
    size_t n_parts = 0;
    const char *s = t.s, *end = t.s + t.n;
    for (;;) {
        const char *slash = memchr(s, '/', (size_t)(end - s));
        const char *e = slash ? slash : end;
        if (n_parts == 3)
            return mesh_parse_fail(name, line,
                                   "face %zu: corner '%.*s' has more than three parts (v/vt/vn)",
                                   face, mesh_token_width(t), t.s);
        part[n_parts++] = (mesh_token){s, (size_t)(e - s)};
        if (!slash)
            break;
        s = slash + 1;
    }
    int64_t v, other;
    if (!mesh_token_integer(part[0], &v))
        return mesh_parse_fail(name, line, "face %zu: vertex index '%.*s' is not an integer", face,
                               mesh_token_width(t), t.s);
    if (v == 0)
        return mesh_parse_fail(name, line,
                               "face %zu: vertex index 0 (OBJ indices start at 1; negative ones "
                               "count back from the last vertex)",
                               face);
    for (size_t k = 1; k < n_parts; k++)
        if (part[k].n > 0 && !mesh_token_integer(part[k], &other))
            return mesh_parse_fail(name, line,
                                   "face %zu: corner '%.*s' has a texture or normal index that is "
                                   "not an integer",
                                   face, mesh_token_width(t), t.s);
    /* Both stay in int64: v > INT64_MIN here and n_verts is far below INT64_MAX. */
    *out = v > 0 ? v - 1 : (int64_t)r->md->n_verts + v;
    return GEOB_OK;
}

static geob_status obj_read_face(obj_reader *r, const char *s, const char *e, size_t line)
{
    size_t n = 0;
    mesh_token t;
    while (obj_next_token(&s, e, &t)) {
        int64_t v = 0;
        geob_status st = obj_parse_corner(r, t, line, &v);
        if (!st)
            st = mesh_data_polygon_room(r->md, n + 1);
        if (st)
            return st;
        r->md->polygon[n++] = v;
    }
    return mesh_data_add_polygon(r->md, n, r->md->polygon, line);
}

geob_status mesh_parse_obj(const char *buf, size_t len, mesh_data *md)
{
    obj_reader r = {.buf = buf, .len = len, .md = md};
    geob_status st = GEOB_OK;
    md->loc_kind = MESH_LOC_LINE;
    md->index_base = 1; /* messages name vertices as the file does */
    /* OBJ has no magic number, and the reader skips what it does not know: without
     * these two checks random bytes or an empty file would read as a mesh of nothing */
    const char *nul = memchr(buf, '\0', len);
    if (nul)
        return geob_fail(GEOB_EPARSE, "%s: byte %zu: a NUL byte: binary data, not an OBJ file",
                         md->name, (size_t)(nul - buf));
    const char *s, *e;
    size_t line;
    while (!st && obj_next_line(&r, &s, &e, &line)) {
        mesh_token t;
        if (!obj_next_token(&s, e, &t))
            continue;
        if (mesh_token_is(t, "v"))
            st = obj_read_vertex(&r, s, e, line);
        else if (mesh_token_is(t, "f"))
            st = obj_read_face(&r, s, e, line);
    }
    if (!st && md->n_verts == 0)
        st = geob_fail(GEOB_EPARSE, "%s: no vertex (no 'v' line in %zu lines): %s", md->name,
                       r.line, len ? "not an OBJ file" : "the file is empty");
    return st;
}
