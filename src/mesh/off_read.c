/*
 * OFF reader (ASCII): OFF, COFF, NOFF, CNOFF, STOFF and their combinations
 * ([ST][C][N]OFF), with the counts on the keyword's line or on the next lines.
 *
 * The file is read line by line; '#' starts a comment anywhere, to the end of the line,
 * and blank lines are skipped. The header is lenient: the keyword may be missing (a
 * file that starts with its counts), and the counts "nv nf [ne]" may follow the keyword
 * on its line or come on later lines (ne, which is ignored, only on nf's line). The body
 * is line based: one vertex per line, "x y z" and then anything (colours, normals,
 * texture coordinates: ignored); one face per line, "n i1 .. in" and then anything
 * (colours: ignored). Indices are 0-based and checked later, by mesh_finish().
 * Binary OFF, 4OFF and nOFF are refused with a message that says so.
 * Locations are 1-based lines. Nothing is read past len.
 * Cost: O(len) time; memory is the mesh's plus the longest polygon's indices.
 */
#include "mesh/mesh.h"

#include <stdlib.h>
#include <string.h>

typedef struct off_reader {
    const char *buf;
    size_t len, pos; /* pos: the next byte to read */
    size_t line;     /* the current line's number */
    mesh_data *md;
} off_reader;

/* The next line that has a token outside comments, without its comment and line end;
 * false at the end of the buffer. */
static bool off_next_data_line(off_reader *r, const char **start, const char **end)
{
    while (r->pos < r->len) {
        const char *s = r->buf + r->pos;
        const char *nl = memchr(s, '\n', r->len - r->pos);
        const char *e = nl ? nl : r->buf + r->len;
        r->pos = nl ? (size_t)(nl - r->buf) + 1 : r->len;
        r->line++;
        const char *hash = memchr(s, '#', (size_t)(e - s));
        if (hash)
            e = hash;
        for (const char *p = s; p < e; p++) {
            if (!mesh_is_blank(*p)) {
                *start = s;
                *end = e;
                return true;
            }
        }
    }
    return false;
}

static bool off_parse_count(mesh_token t, size_t *out)
{
    int64_t v;
    if (!mesh_token_integer(t, &v) || v < 0 || (uint64_t)v > SIZE_MAX)
        return false;
    *out = (size_t)v;
    return true;
}

/* Is t a keyword of the OFF family ("...OFF")? Then *supported says whether it is one
 * of [ST][C][N]OFF (4OFF, nOFF and the like are not). */
static bool off_is_keyword(mesh_token t, bool *supported)
{
    if (t.n < 3 || memcmp(t.s + t.n - 3, "OFF", 3) != 0)
        return false;
    size_t k = 0, n = t.n - 3;
    if (n - k >= 2 && memcmp(t.s + k, "ST", 2) == 0)
        k += 2;
    if (k < n && t.s[k] == 'C')
        k++;
    if (k < n && t.s[k] == 'N')
        k++;
    *supported = k == n;
    return true;
}

/* Keyword and counts. Leaves r at the first vertex line. */
static geob_status off_read_header(off_reader *r, size_t *nv, size_t *nf)
{
    const char *name = r->md->name;
    const char *s, *e;
    mesh_token t = {NULL, 0};
    if (!off_next_data_line(r, &s, &e))
        return geob_fail(GEOB_EPARSE, "%s: the file is empty (no OFF header)", name);
    const char *p = s;
    mesh_next_token(&p, e, &t);
    bool supported;
    if (off_is_keyword(t, &supported)) {
        if (!supported)
            return mesh_parse_fail(name, r->line,
                                   "OFF variant '%.*s' is not supported (OFF, COFF, NOFF, CNOFF, "
                                   "STOFF are)",
                                   mesh_token_width(t), t.s);
        const char *q = p;
        mesh_token next;
        if (mesh_next_token(&q, e, &next) && next.n == 6 && memcmp(next.s, "BINARY", 6) == 0)
            return mesh_parse_fail(name, r->line,
                                   "binary OFF is not supported; convert the file to ASCII OFF or "
                                   "to PLY");
    } else {
        int64_t v;
        if (!mesh_token_integer(t, &v))
            return mesh_parse_fail(name, r->line,
                                   "not an OFF file (it starts with '%.*s', not OFF)",
                                   mesh_token_width(t), t.s);
        p = s; /* no keyword: this line holds the counts */
    }

    static const char *const what[3] = {"vertex count", "face count", "edge count"};
    size_t counts[3] = {0, 0, 0}, n_counts = 0;
    for (;;) {
        size_t on_this_line = 0;
        while (mesh_next_token(&p, e, &t)) {
            bool edges_here = n_counts == 2 && on_this_line > 0;
            if (n_counts >= 2 && !edges_here)
                return mesh_parse_fail(name, r->line,
                                       "extra text '%.*s' after the counts 'nv nf ne'",
                                       mesh_token_width(t), t.s);
            if (!off_parse_count(t, &counts[n_counts]))
                return mesh_parse_fail(name, r->line, "%s '%.*s' is not a non-negative integer",
                                       what[n_counts], mesh_token_width(t), t.s);
            n_counts++;
            on_this_line++;
        }
        if (n_counts >= 2)
            break;
        if (!off_next_data_line(r, &s, &e))
            return mesh_parse_fail(name, r->line, "the file ends before the counts 'nv nf ne'");
        p = s;
    }
    *nv = counts[0];
    *nf = counts[1];
    return GEOB_OK;
}

/* One vertex's line [s, e): its x y z. */
static geob_status off_read_vertex(off_reader *r, size_t v, const char *s, const char *e)
{
    const char *name = r->md->name;
    mesh_token t = {NULL, 0};
    double xyz[3];
    for (int k = 0; k < 3; k++) {
        if (!mesh_next_token(&s, e, &t))
            return mesh_parse_fail(name, r->line, "vertex %zu has %d coordinates; x y z needed", v,
                                   k);
        if (!mesh_token_double(t, &xyz[k]))
            return mesh_parse_fail(name, r->line, "vertex %zu: '%.*s' is not a number", v,
                                   mesh_token_width(t), t.s);
    }
    return mesh_data_add_vertex(r->md, xyz[0], xyz[1], xyz[2], r->line);
}

/* One face's line [s, e): its vertex count, then that many vertex ids. */
static geob_status off_read_face(off_reader *r, size_t f, const char *s, const char *e)
{
    const char *name = r->md->name;
    mesh_token t = {NULL, 0};
    int64_t n;
    mesh_next_token(&s, e, &t); /* a data line has one */
    if (!mesh_token_integer(t, &n) || n < 0)
        return mesh_parse_fail(name, r->line,
                               "face %zu: vertex count '%.*s' is not a non-negative integer", f,
                               mesh_token_width(t), t.s);
    size_t n_idx = 0;
    for (; (int64_t)n_idx < n; n_idx++) {
        if (!mesh_next_token(&s, e, &t))
            return mesh_parse_fail(name, r->line,
                                   "face %zu says %lld vertices but the line has %zu", f,
                                   (long long)n, n_idx);
        int64_t v;
        if (!mesh_token_integer(t, &v))
            return mesh_parse_fail(name, r->line, "face %zu: vertex index '%.*s' is not an integer",
                                   f, mesh_token_width(t), t.s);
        geob_status st = mesh_data_polygon_room(r->md, n_idx + 1);
        if (st)
            return st;
        r->md->polygon[n_idx] = v;
    }
    return mesh_data_add_polygon(r->md, n_idx, r->md->polygon, r->line);
}

/* The `count` elements the header promised (`what`: "vertices" or "faces"), a data line
 * each, read by read_one. */
static geob_status off_read_elements(off_reader *r, const char *what, size_t count,
                                     geob_status (*read_one)(off_reader *r, size_t index,
                                                             const char *s, const char *e))
{
    const char *s, *e;
    for (size_t i = 0; i < count; i++) {
        if (!off_next_data_line(r, &s, &e))
            return mesh_parse_fail(r->md->name, r->line, "expected %zu %s, the file ends after %zu",
                                   count, what, i);
        geob_status st = read_one(r, i, s, e);
        if (st)
            return st;
    }
    return GEOB_OK;
}

geob_status mesh_parse_off(const char *buf, size_t len, mesh_data *md)
{
    off_reader r = {.buf = buf, .len = len, .md = md};
    md->loc_kind = MESH_LOC_LINE;
    size_t nv = 0, nf = 0;
    geob_status st = off_read_header(&r, &nv, &nf);
    if (st)
        goto done;
    /* A vertex line takes at least 6 bytes ("0 0 0\n"), a triangle 8: reserve no more
     * than the rest of the file can hold, whatever the counts say. */
    size_t left = len - r.pos;
    size_t most_verts = left / 6 + 1, most_tris = left / 8 + 1;
    if ((st = mesh_data_reserve(md, nv < most_verts ? nv : most_verts,
                                nf < most_tris ? nf : most_tris)))
        goto done;
    if ((st = off_read_elements(&r, "vertices", nv, off_read_vertex)) ||
        (st = off_read_elements(&r, "faces", nf, off_read_face)))
        goto done;
    const char *s, *e;
    if (off_next_data_line(&r, &s, &e))
        st = mesh_parse_fail(md->name, r.line,
                             "data after the last face; the header says %zu vertices and %zu faces",
                             nv, nf);
done:
    return st;
}
