/*
 * STL reader, ASCII and binary, as 3D scanners and CAD programs write it.
 *
 * Which one: a file whose size is exactly 84 + 50 n, n the little-endian u32 at byte
 * 80, is binary, even if its 80-byte header starts with "solid" (many exporters put
 * that there); otherwise a file that starts with "solid" and has no NUL byte in its
 * first STL_TEXT_PROBE bytes is ASCII, and anything else is taken for binary, so that
 * a truncated or padded binary file is refused for its size, not for its syntax.
 *
 * ASCII: "solid [name]", then facets "facet normal nx ny nz / outer loop / vertex x y
 * z ... / endloop / endfacet", then "endsolid [name]"; keywords in any case, tokens
 * separated by any blank space or line ends; several solids in a row are read as one
 * mesh. Normals are checked to be numbers and otherwise ignored (the winding gives the
 * orientation). A loop of other than 3 vertices is taken as a polygon (fan-triangulated,
 * fewer than 3 left out as a short face), as the other readers do. Locations are lines:
 * a face is named by its "facet" line, a vertex by the line of its first "vertex".
 * Binary: an 80-byte header (ignored), the triangle count, then 50 bytes a triangle:
 * normal (ignored), 3 corners of 3 little-endian f32, a 2-byte attribute (ignored).
 * Locations are byte offsets: of the triangle's record for a face, of the first corner
 * that put a vertex there for a vertex.
 *
 * Welding. STL stores each triangle's corners by value. Corners at exactly equal
 * positions (compared as doubles, so 0 and -0 are one position) become one vertex,
 * numbered in order of first appearance; nothing closer than equal is merged. A
 * corner with a NaN or infinite coordinate is never welded, so that the error
 * mesh_finish() reports names its own line or byte. A triangle with two equal
 * corners thus repeats a vertex: an error, left out (docs/mesh.md).
 * The welding table is open addressing on the coordinates' bits, kept at most half
 * full. Nothing is read past len.
 * Cost: O(len) time (expected); memory is the mesh's plus 16 bytes a vertex.
 */
#include "mesh/mesh.h"

#include <math.h>
#include <string.h>

enum {
    STL_HEADER = 80,       /* binary: the header before the count */
    STL_RECORD = 50,       /* binary: bytes of one triangle */
    STL_TEXT_PROBE = 1024, /* ASCII has no NUL byte among its first this many bytes */
    STL_WELD_MIN = 4096    /* first size of the welding table */
};

#define STL_EMPTY SIZE_MAX

typedef struct stl_weld {
    size_t *slot; /* cap entries: a vertex id, or STL_EMPTY */
    size_t cap;   /* a power of two, more than twice n */
    size_t n;     /* vertices filed */
} stl_weld;

/* The bits of a coordinate as welding compares it: -0 as 0. */
static uint64_t weld_bits(double c)
{
    if (c == 0.0)
        c = 0.0;
    uint64_t b;
    memcpy(&b, &c, sizeof b);
    return b;
}

static size_t weld_hash(const double *p)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    for (int k = 0; k < 3; k++) {
        h = (h ^ weld_bits(p[k])) * 0xff51afd7ed558ccdu;
        h ^= h >> 32;
    }
    return (size_t)h;
}

static geob_status weld_grow(stl_weld *w, const mesh_data *md)
{
    size_t cap = w->cap ? 2 * w->cap : STL_WELD_MIN;
    size_t *slot = cap > w->cap ? geob_alloc_array(cap, sizeof *slot) : NULL;
    if (!slot)
        return geob_fail(GEOB_ENOMEM, "%s: no memory to weld %zu vertices", md->name, w->n + 1);
    for (size_t i = 0; i < cap; i++)
        slot[i] = STL_EMPTY;
    for (size_t i = 0; i < w->cap; i++) {
        size_t v = w->slot[i];
        if (v == STL_EMPTY)
            continue;
        size_t j = weld_hash(md->xyz + 3 * v) & (cap - 1);
        while (slot[j] != STL_EMPTY)
            j = (j + 1) & (cap - 1);
        slot[j] = v;
    }
    geob_free(w->slot);
    w->slot = slot;
    w->cap = cap;
    return GEOB_OK;
}

/* The vertex at p: the one an earlier corner put at exactly this position, or a new
 * one located at loc. */
static geob_status weld_vertex(stl_weld *w, mesh_data *md, const double *p, uint64_t loc,
                               int64_t *id)
{
    geob_status st;
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
        *id = (int64_t)md->n_verts;
        return mesh_data_add_vertex(md, p[0], p[1], p[2], loc);
    }
    if (2 * (w->n + 1) >= w->cap && (st = weld_grow(w, md)))
        return st;
    size_t mask = w->cap - 1, i = weld_hash(p) & mask;
    for (; w->slot[i] != STL_EMPTY; i = (i + 1) & mask) {
        const double *q = md->xyz + 3 * w->slot[i];
        if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
            *id = (int64_t)w->slot[i];
            return GEOB_OK;
        }
    }
    if ((st = mesh_data_add_vertex(md, p[0], p[1], p[2], loc)))
        return st;
    w->slot[i] = md->n_verts - 1;
    w->n++;
    *id = (int64_t)(md->n_verts - 1);
    return GEOB_OK;
}

/* ---- ASCII ------------------------------------------------------------------- */

typedef struct stl_text {
    const char *p, *end;
    size_t line; /* of p */
    mesh_data *md;
    stl_weld *weld;
} stl_text;

/* The next token across lines; false at the end of the buffer. */
static bool text_token(stl_text *r, mesh_token *t)
{
    while (r->p < r->end && (*r->p == '\n' || mesh_is_blank(*r->p)))
        r->line += *r->p++ == '\n';
    if (r->p == r->end)
        return false;
    const char *s = r->p;
    while (r->p < r->end && *r->p != '\n' && !mesh_is_blank(*r->p))
        r->p++;
    t->s = s;
    t->n = (size_t)(r->p - s);
    return true;
}

/* The rest of the line (a solid's name); the line end is left for text_token to count. */
static void text_skip_line(stl_text *r)
{
    const char *nl = memchr(r->p, '\n', (size_t)(r->end - r->p));
    r->p = nl ? nl : r->end;
}

/* t is the keyword `word` (lower case) in any case; no locale's case rules. */
static bool text_word(mesh_token t, const char *word)
{
    size_t n = strlen(word);
    if (t.n != n)
        return false;
    for (size_t i = 0; i < n; i++) {
        char c = t.s[i] >= 'A' && t.s[i] <= 'Z' ? (char)(t.s[i] - 'A' + 'a') : t.s[i];
        if (c != word[i])
            return false;
    }
    return true;
}

/* The next token, which must be `word`, inside facet `facet` begun at facet_line. */
static geob_status text_expect(stl_text *r, const char *word, size_t facet, size_t facet_line)
{
    mesh_token t;
    if (!text_token(r, &t))
        return mesh_parse_fail(r->md->name, r->line,
                               "the file ends inside facet %zu (begun at line %zu), before '%s'",
                               facet, facet_line, word);
    if (!text_word(t, word))
        return mesh_parse_fail(r->md->name, r->line, "facet %zu: expected '%s', found '%.*s'",
                               facet, word, mesh_token_width(t), t.s);
    return GEOB_OK;
}

/* Three numbers after "normal" or "vertex". */
static geob_status text_numbers(stl_text *r, const char *what, size_t facet, size_t facet_line,
                                double *out)
{
    static const char *const axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++) {
        mesh_token t;
        if (!text_token(r, &t))
            return mesh_parse_fail(r->md->name, r->line,
                                   "the file ends inside facet %zu (begun at line %zu), in a %s",
                                   facet, facet_line, what);
        if (!mesh_token_double(t, &out[k]))
            return mesh_parse_fail(r->md->name, r->line, "facet %zu: %s %s '%.*s' is not a number",
                                   facet, what, axes[k], mesh_token_width(t), t.s);
    }
    return GEOB_OK;
}

/* One facet, after its "facet" keyword. */
static geob_status text_facet(stl_text *r, size_t facet)
{
    mesh_data *md = r->md;
    size_t facet_line = r->line;
    double xyz[3];
    geob_status st;
    if ((st = text_expect(r, "normal", facet, facet_line)) ||
        (st = text_numbers(r, "normal", facet, facet_line, xyz)) ||
        (st = text_expect(r, "outer", facet, facet_line)) ||
        (st = text_expect(r, "loop", facet, facet_line)))
        return st;
    size_t n = 0;
    for (;;) {
        mesh_token t;
        if (!text_token(r, &t))
            return mesh_parse_fail(md->name, r->line,
                                   "the file ends inside facet %zu (begun at line %zu), before "
                                   "'endloop'",
                                   facet, facet_line);
        if (text_word(t, "endloop"))
            break;
        if (!text_word(t, "vertex"))
            return mesh_parse_fail(md->name, r->line,
                                   "facet %zu: expected 'vertex' or 'endloop', found '%.*s'", facet,
                                   mesh_token_width(t), t.s);
        size_t vertex_line = r->line;
        int64_t id;
        if ((st = text_numbers(r, "vertex", facet, facet_line, xyz)) ||
            (st = mesh_data_polygon_room(md, n + 1)) ||
            (st = weld_vertex(r->weld, md, xyz, vertex_line, &id)))
            return st;
        md->polygon[n++] = id;
    }
    if ((st = text_expect(r, "endfacet", facet, facet_line)))
        return st;
    return mesh_data_add_polygon(md, n, md->polygon, facet_line);
}

static geob_status stl_parse_text(const char *buf, size_t len, mesh_data *md, stl_weld *weld)
{
    stl_text r = {.p = buf, .end = buf + len, .line = 1, .md = md, .weld = weld};
    mesh_token t;
    geob_status st;
    if (!text_token(&r, &t) || !text_word(t, "solid"))
        return mesh_parse_fail(md->name, r.line,
                               "not an ASCII STL file (it does not start with 'solid')");
    size_t solid_line = r.line, facet = 0;
    text_skip_line(&r);
    for (;;) {
        if (!text_token(&r, &t))
            return mesh_parse_fail(md->name, r.line,
                                   "the file ends inside the solid begun at line %zu: no "
                                   "'endsolid' (truncated?)",
                                   solid_line);
        if (text_word(t, "facet")) {
            if ((st = text_facet(&r, facet)))
                return st;
            facet++;
            continue;
        }
        if (!text_word(t, "endsolid"))
            return mesh_parse_fail(md->name, r.line, "expected 'facet' or 'endsolid', found '%.*s'",
                                   mesh_token_width(t), t.s);
        text_skip_line(&r);
        if (!text_token(&r, &t))
            return GEOB_OK;
        if (!text_word(t, "solid"))
            return mesh_parse_fail(md->name, r.line,
                                   "'%.*s' after 'endsolid'; only another 'solid' may follow",
                                   mesh_token_width(t), t.s);
        solid_line = r.line;
        text_skip_line(&r);
    }
}

/* ---- binary ------------------------------------------------------------------ */

static uint32_t load_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static double load_f32(const unsigned char *p)
{
    uint32_t bits = load_le32(p);
    float f;
    memcpy(&f, &bits, sizeof f);
    return (double)f;
}

geob_status mesh_stl_check_size(const void *head, size_t n_head, uint64_t file_size,
                                const char *name)
{
    if (mesh_stl_starts_ascii((const char *)head, n_head))
        return GEOB_OK;
    if (n_head < STL_HEADER + 4 || file_size < STL_HEADER + 4)
        return geob_fail(GEOB_EPARSE,
                         "%s: %llu bytes: too short for binary STL (an 80-byte "
                         "header and a triangle count) and not ASCII STL (no 'solid' at the "
                         "start)",
                         name, (unsigned long long)file_size);
    uint32_t count = load_le32((const unsigned char *)head + STL_HEADER);
    uint64_t want = STL_HEADER + 4 + (uint64_t)STL_RECORD * count;
    if (file_size < want)
        return geob_fail(GEOB_EPARSE,
                         "%s: byte %llu: the file ends inside triangle %llu: the "
                         "count at byte 80 says %u triangles, %llu bytes, and the file has %llu "
                         "(truncated, or not binary STL)",
                         name, (unsigned long long)file_size,
                         (unsigned long long)((file_size - STL_HEADER - 4) / STL_RECORD), count,
                         (unsigned long long)want, (unsigned long long)file_size);
    if (file_size > want)
        return geob_fail(GEOB_EPARSE,
                         "%s: byte %llu: %llu bytes after the last of the %u "
                         "triangles that the count at byte 80 says (84 + 50 x %u = %llu bytes; "
                         "the file has %llu): a wrong count, or not binary STL",
                         name, (unsigned long long)want, (unsigned long long)(file_size - want),
                         count, count, (unsigned long long)want, (unsigned long long)file_size);
    return GEOB_OK;
}

static geob_status stl_parse_binary(const unsigned char *buf, size_t len, mesh_data *md,
                                    stl_weld *weld)
{
    md->loc_kind = MESH_LOC_BYTE;
    geob_status st = mesh_stl_check_size(buf, len, len, md->name);
    if (st)
        return st;
    uint32_t count = load_le32(buf + STL_HEADER);
    if ((st = mesh_data_reserve(md, 0, count)))
        return st;
    for (size_t f = 0; f < count; f++) {
        size_t at = STL_HEADER + 4 + STL_RECORD * f;
        int64_t idx[3];
        for (int c = 0; c < 3; c++) {
            size_t corner = at + 12 + 12 * (size_t)c;
            double xyz[3] = {load_f32(buf + corner), load_f32(buf + corner + 4),
                             load_f32(buf + corner + 8)};
            if ((st = weld_vertex(weld, md, xyz, corner, &idx[c])))
                return st;
        }
        if ((st = mesh_data_add_polygon(md, 3, idx, at)))
            return st;
    }
    return GEOB_OK;
}

/* ---- which one --------------------------------------------------------------- */

bool mesh_stl_is_binary_size(const void *buf, size_t len, uint64_t file_size)
{
    if (len < STL_HEADER + 4)
        return false;
    uint32_t count = load_le32((const unsigned char *)buf + STL_HEADER);
    return file_size == STL_HEADER + 4 + (uint64_t)STL_RECORD * count;
}

bool mesh_stl_starts_ascii(const char *buf, size_t len)
{
    size_t i = 0;
    while (i < len && (buf[i] == '\n' || mesh_is_blank(buf[i])))
        i++;
    mesh_token t = {buf + i, 0};
    while (i + t.n < len && buf[i + t.n] != '\n' && !mesh_is_blank(buf[i + t.n]))
        t.n++;
    return text_word(t, "solid") && !memchr(buf, '\0', len < STL_TEXT_PROBE ? len : STL_TEXT_PROBE);
}

geob_status mesh_parse_stl(const char *buf, size_t len, mesh_data *md)
{
    stl_weld weld = {NULL, 0, 0};
    geob_status st;
    md->loc_kind = MESH_LOC_LINE;
    if (!mesh_stl_is_binary_size(buf, len, len) && mesh_stl_starts_ascii(buf, len))
        st = stl_parse_text(buf, len, md, &weld);
    else
        st = stl_parse_binary((const unsigned char *)buf, len, md, &weld);
    geob_free(weld.slot);
    return st;
}
