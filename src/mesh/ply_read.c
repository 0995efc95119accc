/*
 * PLY reader: format 1.0, ascii, binary_little_endian and binary_big_endian.
 *
 * The header is read line by line into a list of elements, each with its properties
 * and their types. The vertex element's x, y, z and the face element's index list
 * (vertex_indices or vertex_index) are marked; every other property and element is
 * skipped, binary ones by their sizes (lists by their counts). The body is walked in
 * header order, so faces may come before vertices; indices are checked later, by
 * mesh_finish().
 * - ASCII bodies are line based: one record per line, every token a number, no extra
 *   tokens; blank lines are skipped. Numbers are taken at double precision whatever
 *   type the header gives; list counts and indices must be integers. Locations are
 *   1-based lines.
 * - Binary records are decoded byte by byte in the file's byte order, so the host's
 *   does not matter. Before an element is stored, its records are walked once reading
 *   only list counts: a count the file cannot hold is reported as truncation before
 *   anything is allocated for it, and the triangles are then reserved exactly.
 *   Locations are byte offsets of the records.
 * Nothing is read past len: the buffer need not be NUL terminated. Data after the last
 * element (other than blank space in ASCII) means the counts are wrong: an error.
 * Cost: O(len) time; memory is the mesh's plus the longest polygon's indices.
 */
#include "mesh/mesh.h"

#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum ply_type {
    PLY_INT8,
    PLY_UINT8,
    PLY_INT16,
    PLY_UINT16,
    PLY_INT32,
    PLY_UINT32,
    PLY_FLOAT32,
    PLY_FLOAT64,
    PLY_TYPE_COUNT
} ply_type;

static const size_t ply_type_size[PLY_TYPE_COUNT] = {1, 1, 2, 2, 4, 4, 4, 8};

static const struct {
    const char *name;
    ply_type type;
} ply_type_names[] = {
    {"char", PLY_INT8},       {"uchar", PLY_UINT8},    {"short", PLY_INT16},
    {"ushort", PLY_UINT16},   {"int", PLY_INT32},      {"uint", PLY_UINT32},
    {"float", PLY_FLOAT32},   {"double", PLY_FLOAT64}, {"int8", PLY_INT8},
    {"uint8", PLY_UINT8},     {"int16", PLY_INT16},    {"uint16", PLY_UINT16},
    {"int32", PLY_INT32},     {"uint32", PLY_UINT32},  {"float32", PLY_FLOAT32},
    {"float64", PLY_FLOAT64},
};

typedef enum ply_format { PLY_ASCII, PLY_BINARY_LE, PLY_BINARY_BE } ply_format;

typedef enum ply_role {
    PLY_ROLE_OTHER,
    PLY_ROLE_X,
    PLY_ROLE_Y,
    PLY_ROLE_Z,
    PLY_ROLE_INDICES
} ply_role;

typedef enum ply_kind { PLY_ELEMENT_OTHER, PLY_ELEMENT_VERTEX, PLY_ELEMENT_FACE } ply_kind;

typedef struct ply_property {
    mesh_token name;
    bool is_list;
    ply_type count_type; /* lists only */
    ply_type type;       /* the value's, or a list item's */
    ply_role role;
} ply_property;

typedef struct ply_element {
    mesh_token name;
    ply_kind kind;
    size_t count;
    size_t first_prop, n_props;
    size_t line;       /* of its header line */
    unsigned roles;    /* bit per ply_role found */
    size_t fixed_size; /* binary bytes of the scalars and list counts */
    bool has_list;
} ply_element;

typedef struct ply_reader {
    const char *buf;
    size_t len, pos; /* pos: the next byte to read */
    size_t line;     /* lines read so far (the current line's number) */
    mesh_data *md;
    ply_format format;
    ply_element *elems;
    size_t n_elems, cap_elems;
    ply_property *props;
    size_t n_props, cap_props;
} ply_reader;

/* The next line, without its "\n" or "\r\n"; false at the end of the buffer. */
static bool ply_next_line(ply_reader *r, const char **start, const char **end)
{
    if (r->pos >= r->len)
        return false;
    const char *s = r->buf + r->pos;
    const char *nl = memchr(s, '\n', r->len - r->pos);
    const char *e = nl ? nl : r->buf + r->len;
    r->pos = nl ? (size_t)(nl - r->buf) + 1 : r->len;
    if (e > s && e[-1] == '\r')
        e--;
    *start = s;
    *end = e;
    r->line++;
    return true;
}

/* Split a line into at most max tokens; returns how many there are in all. */
static size_t ply_split(const char *s, const char *e, mesh_token *tok, size_t max)
{
    size_t n = 0;
    mesh_token t;
    while (mesh_next_token(&s, e, &t)) {
        if (n < max)
            tok[n] = t;
        n++;
    }
    return n;
}

/* An element count: decimal digits only, no sign, fitting size_t. */
static bool ply_parse_count(mesh_token t, size_t *out)
{
    size_t v = 0;
    if (t.n == 0)
        return false;
    for (size_t k = 0; k < t.n; k++) {
        if (t.s[k] < '0' || t.s[k] > '9')
            return false;
        if (!geob_mul_ok(v, 10, &v) || !geob_add_ok(v, (size_t)(t.s[k] - '0'), &v))
            return false;
    }
    *out = v;
    return true;
}

static bool ply_lookup_type(mesh_token t, ply_type *out)
{
    for (size_t k = 0; k < sizeof ply_type_names / sizeof *ply_type_names; k++) {
        if (mesh_token_is(t, ply_type_names[k].name)) {
            *out = ply_type_names[k].type;
            return true;
        }
    }
    return false;
}

static bool ply_type_is_integer(ply_type t)
{
    return t != PLY_FLOAT32 && t != PLY_FLOAT64;
}

/* "vertices", "faces", or "'edge' records", for messages about counts. */
static void ply_name_records(const ply_element *e, char *buf, size_t size)
{
    if (e->kind == PLY_ELEMENT_VERTEX)
        snprintf(buf, size, "vertices");
    else if (e->kind == PLY_ELEMENT_FACE)
        snprintf(buf, size, "faces");
    else
        snprintf(buf, size, "'%.*s' records", mesh_token_width(e->name), e->name.s);
}

/* ---- header ------------------------------------------------------------- */

static geob_status ply_add_element(ply_reader *r, mesh_token name, size_t count)
{
    if (r->n_elems == r->cap_elems) {
        size_t cap = r->cap_elems ? 2 * r->cap_elems : 4;
        ply_element *e = geob_realloc_array(r->elems, cap, sizeof *e);
        if (!e)
            return geob_fail(GEOB_ENOMEM, "%s: no memory for the PLY header", r->md->name);
        r->elems = e;
        r->cap_elems = cap;
    }
    ply_kind kind = mesh_token_is(name, "vertex") ? PLY_ELEMENT_VERTEX
                    : mesh_token_is(name, "face") ? PLY_ELEMENT_FACE
                                                  : PLY_ELEMENT_OTHER;
    for (size_t k = 0; k < r->n_elems && kind != PLY_ELEMENT_OTHER; k++)
        if (r->elems[k].kind == kind)
            return mesh_parse_fail(r->md->name, r->line,
                                   "a second '%.*s' element (the first is on line %zu)",
                                   mesh_token_width(name), name.s, r->elems[k].line);
    r->elems[r->n_elems++] = (ply_element){.name = name,
                                           .kind = kind,
                                           .count = count,
                                           .first_prop = r->n_props,
                                           .line = r->line};
    return GEOB_OK;
}

/* Give a property its role in its element, refusing the combinations that make the
 * file ambiguous: a repeated x, y or z, a list for a coordinate, indices that are not
 * a list of integers. */
static geob_status ply_assign_role(ply_reader *r, ply_element *e, ply_property *p)
{
    const char *name = r->md->name;
    p->role = PLY_ROLE_OTHER;
    if (e->kind == PLY_ELEMENT_VERTEX) {
        static const char *const axes[3] = {"x", "y", "z"};
        for (int k = 0; k < 3; k++) {
            if (!mesh_token_is(p->name, axes[k]))
                continue;
            ply_role role = (ply_role)(PLY_ROLE_X + k);
            if (p->is_list)
                return mesh_parse_fail(name, r->line,
                                       "vertex property %s is a list; x, y and z must be single "
                                       "numbers",
                                       axes[k]);
            if (e->roles & (1u << role))
                return mesh_parse_fail(name, r->line, "vertex property %s appears twice", axes[k]);
            p->role = role;
        }
    } else if (e->kind == PLY_ELEMENT_FACE && (mesh_token_is(p->name, "vertex_indices") ||
                                               mesh_token_is(p->name, "vertex_index"))) {
        if (!p->is_list)
            return mesh_parse_fail(name, r->line, "face property %.*s is not a list",
                                   mesh_token_width(p->name), p->name.s);
        if (!ply_type_is_integer(p->type))
            return mesh_parse_fail(name, r->line,
                                   "face property %.*s is a list of floating-point numbers; "
                                   "vertex indices must be integers",
                                   mesh_token_width(p->name), p->name.s);
        if (!(e->roles & (1u << PLY_ROLE_INDICES)))
            p->role = PLY_ROLE_INDICES; /* a second index list is skipped */
    }
    e->roles |= 1u << p->role;
    return GEOB_OK;
}

static geob_status ply_add_property(ply_reader *r, const mesh_token *tok, size_t n_tok)
{
    const char *name = r->md->name;
    if (r->n_elems == 0)
        return mesh_parse_fail(name, r->line, "a property before any element");
    ply_property p = {0};
    bool list = n_tok >= 2 && mesh_token_is(tok[1], "list");
    if (list ? n_tok != 5 : n_tok != 3)
        return mesh_parse_fail(name, r->line,
                               "malformed property line; expected 'property TYPE NAME' or "
                               "'property list COUNTTYPE ITEMTYPE NAME'");
    const mesh_token *type_tok = list ? &tok[3] : &tok[1];
    if (list && !ply_lookup_type(tok[2], &p.count_type))
        return mesh_parse_fail(name, r->line, "unknown PLY type '%.*s'", mesh_token_width(tok[2]),
                               tok[2].s);
    if (list && !ply_type_is_integer(p.count_type))
        return mesh_parse_fail(name, r->line, "list count type '%.*s' is not an integer type",
                               mesh_token_width(tok[2]), tok[2].s);
    if (!ply_lookup_type(*type_tok, &p.type))
        return mesh_parse_fail(name, r->line, "unknown PLY type '%.*s'",
                               mesh_token_width(*type_tok), type_tok->s);
    p.is_list = list;
    p.name = tok[n_tok - 1];

    ply_element *e = &r->elems[r->n_elems - 1];
    geob_status st = ply_assign_role(r, e, &p);
    if (st)
        return st;
    if (r->n_props == r->cap_props) {
        size_t cap = r->cap_props ? 2 * r->cap_props : 8;
        ply_property *props = geob_realloc_array(r->props, cap, sizeof *props);
        if (!props)
            return geob_fail(GEOB_ENOMEM, "%s: no memory for the PLY header", name);
        r->props = props;
        r->cap_props = cap;
    }
    r->props[r->n_props++] = p;
    e->n_props++;
    size_t size = list ? ply_type_size[p.count_type] : ply_type_size[p.type];
    if (!geob_add_ok(e->fixed_size, size, &e->fixed_size))
        return mesh_parse_fail(name, r->line, "too many properties");
    e->has_list |= list;
    return GEOB_OK;
}

static geob_status ply_set_format(ply_reader *r, const mesh_token *tok, size_t n_tok,
                                  bool *has_format)
{
    const char *name = r->md->name;
    if (*has_format)
        return mesh_parse_fail(name, r->line, "a second format line");
    if (n_tok != 3)
        return mesh_parse_fail(name, r->line,
                               "malformed format line; expected 'format ascii 1.0' (or "
                               "binary_little_endian, binary_big_endian)");
    if (mesh_token_is(tok[1], "ascii"))
        r->format = PLY_ASCII;
    else if (mesh_token_is(tok[1], "binary_little_endian"))
        r->format = PLY_BINARY_LE;
    else if (mesh_token_is(tok[1], "binary_big_endian"))
        r->format = PLY_BINARY_BE;
    else
        return mesh_parse_fail(name, r->line,
                               "unknown PLY format '%.*s' (ascii, binary_little_endian or "
                               "binary_big_endian)",
                               mesh_token_width(tok[1]), tok[1].s);
    if (!mesh_token_is(tok[2], "1.0") && !mesh_token_is(tok[2], "1"))
        return mesh_parse_fail(name, r->line, "PLY version '%.*s'; only 1.0 is known",
                               mesh_token_width(tok[2]), tok[2].s);
    *has_format = true;
    return GEOB_OK;
}

/* Read the header up to and including end_header; r->pos is then the body's start. */
static geob_status ply_read_header(ply_reader *r)
{
    const char *name = r->md->name;
    const char *s, *e;
    mesh_token tok[6];
    if (!ply_next_line(r, &s, &e) || ply_split(s, e, tok, 6) != 1 || !mesh_token_is(tok[0], "ply"))
        return geob_fail(GEOB_EPARSE,
                         "%s: line 1: not a PLY file (the first line must be "
                         "'ply')",
                         name);
    bool has_format = false;
    for (;;) {
        if (!ply_next_line(r, &s, &e))
            return mesh_parse_fail(name, r->line, "the file ends before end_header");
        size_t n_tok = ply_split(s, e, tok, 6);
        if (n_tok == 0)
            continue;
        geob_status st = GEOB_OK;
        if (mesh_token_is(tok[0], "comment") || mesh_token_is(tok[0], "obj_info")) {
            continue;
        } else if (mesh_token_is(tok[0], "format")) {
            st = ply_set_format(r, tok, n_tok, &has_format);
        } else if (mesh_token_is(tok[0], "element")) {
            size_t count;
            if (n_tok != 3)
                return mesh_parse_fail(name, r->line,
                                       "malformed element line; expected 'element NAME COUNT'");
            if (!ply_parse_count(tok[2], &count))
                return mesh_parse_fail(name, r->line,
                                       "element count '%.*s' is not a non-negative integer",
                                       mesh_token_width(tok[2]), tok[2].s);
            st = ply_add_element(r, tok[1], count);
        } else if (mesh_token_is(tok[0], "property")) {
            st = ply_add_property(r, tok, n_tok); /* reads tok[] only if n_tok is 3 or 5 */
        } else if (mesh_token_is(tok[0], "end_header")) {
            if (n_tok != 1)
                return mesh_parse_fail(name, r->line, "extra text after end_header");
            break;
        } else {
            return mesh_parse_fail(name, r->line, "unknown header line '%.*s'",
                                   mesh_token_width(tok[0]), tok[0].s);
        }
        if (st)
            return st;
    }
    if (!has_format)
        return mesh_parse_fail(name, r->line, "no format line in the header");
    const ply_element *vertex = NULL;
    for (size_t k = 0; k < r->n_elems; k++) {
        const ply_element *el = &r->elems[k];
        if (el->kind == PLY_ELEMENT_VERTEX)
            vertex = el;
        if (el->kind == PLY_ELEMENT_FACE && !(el->roles & (1u << PLY_ROLE_INDICES)))
            return mesh_parse_fail(name, el->line,
                                   "the face element has no vertex_indices (or vertex_index) list");
    }
    if (!vertex)
        return mesh_parse_fail(name, r->line, "the header has no vertex element");
    static const char *const axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++)
        if (!(vertex->roles & (1u << (PLY_ROLE_X + k))))
            return mesh_parse_fail(name, vertex->line, "the vertex element has no %s property",
                                   axes[k]);
    return GEOB_OK;
}

/* ---- ASCII body --------------------------------------------------------- */

/* Token t of record rec as a number into *v, or the failure that it is not one, naming
 * the property (`in` "property") or list (`in` "list") it was read for. */
static geob_status ply_ascii_number(const ply_reader *r, mesh_token word, size_t rec, mesh_token t,
                                    const char *in, mesh_token prop, double *v)
{
    if (!mesh_token_double(t, v))
        return mesh_parse_fail(r->md->name, r->line, "%.*s %zu: '%.*s' is not a number (%s %.*s)",
                               mesh_token_width(word), word.s, rec, mesh_token_width(t), t.s, in,
                               mesh_token_width(prop), prop.s);
    return GEOB_OK;
}

/* One record on the line [s, e): every property's tokens, nothing more. */
static geob_status ply_read_ascii_record(ply_reader *r, const ply_element *el, size_t rec,
                                         const char *s, const char *e)
{
    const char *name = r->md->name;
    const mesh_token word = el->name; /* "vertex 12", "face 7" */
    double xyz[3] = {0, 0, 0};
    size_t n_idx = 0;
    mesh_token t;
    for (size_t k = 0; k < el->n_props; k++) {
        const ply_property *p = &r->props[el->first_prop + k];
        if (!mesh_next_token(&s, e, &t))
            return mesh_parse_fail(name, r->line, "%.*s %zu: the line ends before property %.*s",
                                   mesh_token_width(word), word.s, rec, mesh_token_width(p->name),
                                   p->name.s);
        if (!p->is_list) {
            double v;
            geob_status st = ply_ascii_number(r, word, rec, t, "property", p->name, &v);
            if (st)
                return st;
            if (p->role >= PLY_ROLE_X && p->role <= PLY_ROLE_Z)
                xyz[p->role - PLY_ROLE_X] = v;
            continue;
        }
        int64_t count;
        if (!mesh_token_integer(t, &count) || count < 0)
            return mesh_parse_fail(name, r->line,
                                   "%.*s %zu: list count '%.*s' of %.*s is not a non-negative "
                                   "integer",
                                   mesh_token_width(word), word.s, rec, mesh_token_width(t), t.s,
                                   mesh_token_width(p->name), p->name.s);
        for (int64_t i = 0; i < count; i++) {
            if (!mesh_next_token(&s, e, &t))
                return mesh_parse_fail(name, r->line,
                                       "%.*s %zu: list %.*s says %lld items but the line ends "
                                       "after %lld",
                                       mesh_token_width(word), word.s, rec,
                                       mesh_token_width(p->name), p->name.s, (long long)count,
                                       (long long)i);
            if (p->role == PLY_ROLE_INDICES) {
                int64_t v;
                if (!mesh_token_integer(t, &v))
                    return mesh_parse_fail(name, r->line,
                                           "%.*s %zu: vertex index '%.*s' is not an integer",
                                           mesh_token_width(word), word.s, rec, mesh_token_width(t),
                                           t.s);
                geob_status st = mesh_data_polygon_room(r->md, n_idx + 1);
                if (st)
                    return st;
                r->md->polygon[n_idx++] = v;
            } else {
                double v;
                geob_status st = ply_ascii_number(r, word, rec, t, "list", p->name, &v);
                if (st)
                    return st;
            }
        }
    }
    if (mesh_next_token(&s, e, &t))
        return mesh_parse_fail(name, r->line, "%.*s %zu: extra text '%.*s' after its last property",
                               mesh_token_width(word), word.s, rec, mesh_token_width(t), t.s);
    if (el->kind == PLY_ELEMENT_VERTEX)
        return mesh_data_add_vertex(r->md, xyz[0], xyz[1], xyz[2], r->line);
    if (el->kind == PLY_ELEMENT_FACE)
        return mesh_data_add_polygon(r->md, n_idx, r->md->polygon, r->line);
    return GEOB_OK;
}

/* The next line with a token on it; false at the end of the buffer. */
static bool ply_next_data_line(ply_reader *r, const char **s, const char **e)
{
    while (ply_next_line(r, s, e)) {
        const char *p = *s;
        mesh_token t;
        if (mesh_next_token(&p, *e, &t))
            return true;
    }
    return false;
}

static geob_status ply_read_ascii(ply_reader *r)
{
    const char *name = r->md->name;
    const char *s, *e;
    for (size_t k = 0; k < r->n_elems; k++) {
        const ply_element *el = &r->elems[k];
        if (el->n_props == 0)
            continue; /* records without properties take no room */
        /* Each token takes at least two bytes with its separator: bound the
         * reservation by what the rest of the file can hold. */
        size_t left = r->len - r->pos;
        if (el->kind == PLY_ELEMENT_VERTEX) {
            size_t most = left / (2 * el->n_props) + 1;
            geob_status st = mesh_data_reserve(r->md, el->count < most ? el->count : most, 0);
            if (st)
                return st;
        } else if (el->kind == PLY_ELEMENT_FACE) {
            size_t most = left / (2 * (el->n_props + 3)) + 1;
            geob_status st = mesh_data_reserve(r->md, 0, el->count < most ? el->count : most);
            if (st)
                return st;
        }
        for (size_t rec = 0; rec < el->count; rec++) {
            if (!ply_next_data_line(r, &s, &e)) {
                char what[64];
                ply_name_records(el, what, sizeof what);
                return mesh_parse_fail(name, r->line, "expected %zu %s, the file ends after %zu",
                                       el->count, what, rec);
            }
            geob_status st = ply_read_ascii_record(r, el, rec, s, e);
            if (st)
                return st;
        }
    }
    if (ply_next_data_line(r, &s, &e))
        return mesh_parse_fail(name, r->line,
                               "data after the last element; the header's counts do not match the "
                               "data");
    return GEOB_OK;
}

/* ---- binary body -------------------------------------------------------- */

/* The n-byte unsigned value at p, in the file's byte order. */
static uint64_t ply_load_bits(const unsigned char *p, size_t n, bool big)
{
    uint64_t v = 0;
    for (size_t k = 0; k < n; k++)
        v |= (uint64_t)p[big ? n - 1 - k : k] << (8 * k);
    return v;
}

/* An integer-typed value (counts, indices). */
static int64_t ply_load_integer(const unsigned char *p, ply_type t, bool big)
{
    size_t n = ply_type_size[t];
    uint64_t bits = ply_load_bits(p, n, big);
    bool is_signed = t == PLY_INT8 || t == PLY_INT16 || t == PLY_INT32;
    if (is_signed && (bits >> (8 * n - 1)))
        return (int64_t)bits - ((int64_t)1 << (8 * n));
    return (int64_t)bits;
}

static double ply_load_double(const unsigned char *p, ply_type t, bool big)
{
    if (t == PLY_FLOAT32) {
        uint32_t bits = (uint32_t)ply_load_bits(p, 4, big);
        float f;
        memcpy(&f, &bits, sizeof f);
        return f;
    }
    if (t == PLY_FLOAT64) {
        uint64_t bits = ply_load_bits(p, 8, big);
        double d;
        memcpy(&d, &bits, sizeof d);
        return d;
    }
    return (double)ply_load_integer(p, t, big);
}

/* Walk the records of el from r->pos without storing them, checking that they all fit
 * (lists by their counts) and counting the triangles of its index list. r->pos is left
 * where the walk began. */
static geob_status ply_walk_binary(ply_reader *r, const ply_element *el, size_t *n_tris)
{
    const char *name = r->md->name;
    const unsigned char *buf = (const unsigned char *)r->buf;
    const bool big = r->format == PLY_BINARY_BE;
    char what[64];
    size_t pos = r->pos, left = r->len - r->pos;
    *n_tris = 0;
    if (el->fixed_size == 0)
        return GEOB_OK;
    if (!el->has_list) {
        if (el->count <= left / el->fixed_size)
            return GEOB_OK;
        ply_name_records(el, what, sizeof what);
        size_t n_fit = left / el->fixed_size;
        return geob_fail(GEOB_EPARSE, "%s: byte %zu: expected %zu %s, the file ends after %zu",
                         name, pos + n_fit * el->fixed_size, el->count, what, n_fit);
    }
    /* Every record takes at least one byte (a list count), so this loop is bounded by
     * the bytes left, whatever the count says. */
    for (size_t rec = 0; rec < el->count; rec++) {
        size_t start = pos;
        for (size_t k = 0; k < el->n_props; k++) {
            const ply_property *p = &r->props[el->first_prop + k];
            size_t size = ply_type_size[p->is_list ? p->count_type : p->type];
            if (r->len - pos < size) {
                ply_name_records(el, what, sizeof what);
                return geob_fail(GEOB_EPARSE,
                                 "%s: byte %zu: expected %zu %s, the file ends "
                                 "after %zu",
                                 name, start, el->count, what, rec);
            }
            if (!p->is_list) {
                pos += size;
                continue;
            }
            int64_t count = ply_load_integer(buf + pos, p->count_type, big);
            pos += size;
            if (count < 0)
                return geob_fail(GEOB_EPARSE,
                                 "%s: byte %zu: %.*s %zu: list %.*s has a "
                                 "negative count (%lld)",
                                 name, start, mesh_token_width(el->name), el->name.s, rec,
                                 mesh_token_width(p->name), p->name.s, (long long)count);
            size_t item = ply_type_size[p->type];
            if ((uint64_t)count > (r->len - pos) / item) {
                ply_name_records(el, what, sizeof what);
                return geob_fail(GEOB_EPARSE,
                                 "%s: byte %zu: expected %zu %s, the file ends "
                                 "inside %.*s %zu (its list %.*s says %lld items; %zu bytes "
                                 "are left)",
                                 name, start, el->count, what, mesh_token_width(el->name),
                                 el->name.s, rec, mesh_token_width(p->name), p->name.s,
                                 (long long)count, r->len - pos);
            }
            pos += (size_t)count * item;
            if (p->role == PLY_ROLE_INDICES && count > 2)
                *n_tris += (size_t)count - 2;
        }
    }
    return GEOB_OK;
}

/* Store (or skip) the records of el, already walked; advances r->pos past them. */
static geob_status ply_read_binary_element(ply_reader *r, const ply_element *el)
{
    const unsigned char *buf = (const unsigned char *)r->buf;
    const bool big = r->format == PLY_BINARY_BE;
    if (el->fixed_size == 0)
        return GEOB_OK;
    if (el->kind == PLY_ELEMENT_OTHER && !el->has_list) {
        r->pos += el->count * el->fixed_size; /* checked by the walk */
        return GEOB_OK;
    }
    for (size_t rec = 0; rec < el->count; rec++) {
        size_t start = r->pos;
        double xyz[3] = {0, 0, 0};
        size_t n_idx = 0;
        for (size_t k = 0; k < el->n_props; k++) {
            const ply_property *p = &r->props[el->first_prop + k];
            if (!p->is_list) {
                assert(r->len - r->pos >= ply_type_size[p->type]);
                if (p->role >= PLY_ROLE_X && p->role <= PLY_ROLE_Z)
                    xyz[p->role - PLY_ROLE_X] = ply_load_double(buf + r->pos, p->type, big);
                r->pos += ply_type_size[p->type];
                continue;
            }
            assert(r->len - r->pos >= ply_type_size[p->count_type]);
            size_t count = (size_t)ply_load_integer(buf + r->pos, p->count_type, big);
            size_t item = ply_type_size[p->type];
            r->pos += ply_type_size[p->count_type];
            assert(count <= (r->len - r->pos) / item);
            if (p->role == PLY_ROLE_INDICES) {
                geob_status st = mesh_data_polygon_room(r->md, count);
                if (st)
                    return st;
                for (size_t i = 0; i < count; i++)
                    r->md->polygon[i] = ply_load_integer(buf + r->pos + i * item, p->type, big);
                n_idx = count;
            }
            r->pos += count * item;
        }
        geob_status st = GEOB_OK;
        if (el->kind == PLY_ELEMENT_VERTEX)
            st = mesh_data_add_vertex(r->md, xyz[0], xyz[1], xyz[2], start);
        else if (el->kind == PLY_ELEMENT_FACE)
            st = mesh_data_add_polygon(r->md, n_idx, r->md->polygon, start);
        if (st)
            return st;
    }
    return GEOB_OK;
}

static geob_status ply_read_binary(ply_reader *r)
{
    r->md->loc_kind = MESH_LOC_BYTE;
    for (size_t k = 0; k < r->n_elems; k++) {
        const ply_element *el = &r->elems[k];
        size_t n_tris;
        geob_status st = ply_walk_binary(r, el, &n_tris);
        if (!st && el->kind == PLY_ELEMENT_VERTEX)
            st = mesh_data_reserve(r->md, el->count, 0);
        else if (!st && el->kind == PLY_ELEMENT_FACE)
            st = mesh_data_reserve(r->md, 0, n_tris);
        if (!st)
            st = ply_read_binary_element(r, el);
        if (st)
            return st;
    }
    if (r->pos < r->len)
        return geob_fail(GEOB_EPARSE,
                         "%s: byte %zu: %zu bytes after the last element; the "
                         "header's counts do not match the data",
                         r->md->name, r->pos, r->len - r->pos);
    return GEOB_OK;
}

geob_status mesh_parse_ply(const char *buf, size_t len, mesh_data *md)
{
    ply_reader r = {.buf = buf, .len = len, .md = md};
    md->loc_kind = MESH_LOC_LINE;
    geob_status st = ply_read_header(&r);
    if (!st)
        st = r.format == PLY_ASCII ? ply_read_ascii(&r) : ply_read_binary(&r);
    geob_free(r.props);
    geob_free(r.elems);
    return st;
}
