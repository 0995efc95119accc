/*
 * The pairs file of `geobound pairs`, read in blocks so that memory does not grow with
 * the file: columns `i j` (0-based vertex ids) separated by tabs, spaces or commas;
 * blank lines, `#` comments and further columns are allowed. The first line that is
 * not blank or a comment may be a header, but only if its first two fields are words
 * a header uses (i, j, source, target, ...: pairs_header_word): any other line that
 * does not start with two ids is an error naming the file, line and field, so that a
 * damaged first line is never dropped as a header. Lines are at most 4095 characters.
 * No printing: the message goes into the reader, for the command or a fuzz target.
 * Cost: O(bytes) time, one line buffer of memory.
 */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <string.h>
#include <strings.h>

static void reader_fail(cli_pairs_reader *r, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static void reader_fail(cli_pairs_reader *r, const char *fmt, ...)
{
    int n = snprintf(r->msg, sizeof r->msg, "%s: line %zu: ", r->path, r->line_no);
    va_list ap;
    va_start(ap, fmt);
    if (n >= 0 && (size_t)n < sizeof r->msg)
        vsnprintf(r->msg + n, sizeof r->msg - (size_t)n, fmt, ap);
    va_end(ap);
    r->failed = true;
}

/* One field of a line: [start, end), or false at the end of the line. */
static bool next_token(const char **s, const char **start, const char **end)
{
    const char *p = *s;
    while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')
        p++;
    if (!*p || *p == '\n')
        return false;
    *start = p;
    while (*p && *p != ' ' && *p != '\t' && *p != ',' && *p != '\r' && *p != '\n')
        p++;
    *end = p;
    *s = p;
    return true;
}

static bool token_id(const char *start, const char *end, unsigned long long *out)
{
    if (start == end)
        return false;
    unsigned long long v = 0;
    for (const char *p = start; p < end; p++) {
        if (!isdigit((unsigned char)*p) || v > (ULLONG_MAX - 9) / 10)
            return false;
        v = 10 * v + (unsigned long long)(*p - '0');
    }
    *out = v;
    return true;
}

/* The words a header of pairs uses for its first two columns, in any case, quoted or
 * not: what people and our own tools (bench/evaluate.py, the answers file) write. */
static bool pairs_header_word(const char *start, const char *end)
{
    static const char *const words[] = {"i",        "j",     "source", "target", "src",
                                        "dst",      "from",  "to",     "u",      "v",
                                        "a",        "b",     "s",      "t",      "vertex_i",
                                        "vertex_j", "v1",    "v2",     "id1",    "id2",
                                        "vertex",   "first", "second", "start",  "end"};
    if (end - start >= 2 && (*start == '"' || *start == '\'') && end[-1] == *start) {
        start++;
        end--;
    }
    size_t n = (size_t)(end - start);
    for (size_t k = 0; k < sizeof words / sizeof *words; k++)
        if (strlen(words[k]) == n && strncasecmp(words[k], start, n) == 0)
            return true;
    return false;
}

void cli_pairs_reader_init(cli_pairs_reader *r, FILE *f, const char *path, size_t n_verts)
{
    memset(r, 0, sizeof *r);
    r->f = f;
    r->path = path;
    r->n_verts = n_verts;
}

bool cli_pairs_read(cli_pairs_reader *r, geob_id *pairs, size_t max, size_t *n_out)
{
    char line[4096];
    size_t n = 0;
    *n_out = 0;
    if (r->failed)
        return false;
    while (n < max && fgets(line, sizeof line, r->f)) {
        r->line_no++;
        if (!strchr(line, '\n') && !feof(r->f)) {
            /* strchr stops at a NUL byte too: either way this is not a pairs file */
            reader_fail(r, "longer than %zu characters, or a NUL byte: not a text of pairs",
                        sizeof line - 1);
            return false;
        }
        const char *s = line, *a0, *a1, *b0 = NULL, *b1 = NULL;
        if (!next_token(&s, &a0, &a1) || *a0 == '#')
            continue;
        bool first = !r->seen_line;
        r->seen_line = true;
        unsigned long long i = 0, j = 0; /* set by token_id where a_ok, b_ok */
        bool have_b = next_token(&s, &b0, &b1);
        bool a_ok = token_id(a0, a1, &i), b_ok = have_b && token_id(b0, b1, &j);
        if (!a_ok || !b_ok) {
            if (first && have_b && pairs_header_word(a0, a1) && pairs_header_word(b0, b1))
                continue; /* a header */
            if (!have_b)
                reader_fail(r, "one column only: a pair needs two vertex ids%s",
                            first && !a_ok ? " (a header names two columns, such as 'i j')" : "");
            else
                reader_fail(r, "'%.*s' is not a vertex id (0-based)%s",
                            (int)(a_ok ? b1 - b0 : a1 - a0), a_ok ? b0 : a0,
                            first ? "; a header names its columns, such as 'i j'" : "");
            return false;
        }
        if (i >= r->n_verts || j >= r->n_verts) {
            if (r->n_verts == 0)
                reader_fail(r, "vertex %llu does not exist; the mesh has no vertices",
                            i >= r->n_verts ? i : j);
            else
                reader_fail(r, "vertex %llu does not exist; the mesh has %zu (ids 0..%zu)",
                            i >= r->n_verts ? i : j, r->n_verts, r->n_verts - 1);
            return false;
        }
        pairs[2 * n] = (geob_id)i;
        pairs[2 * n + 1] = (geob_id)j;
        n++;
    }
    if (ferror(r->f)) {
        reader_fail(r, "read error: %s", strerror(errno));
        return false;
    }
    r->n_pairs += n;
    *n_out = n;
    return true;
}
