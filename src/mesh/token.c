/*
 * Tokens of the text mesh formats (PLY headers and ASCII bodies, OFF, OBJ): a stretch
 * of the input buffer, which is not NUL-terminated, read as a number through a
 * bounded, terminated copy so that nothing past the token is ever looked at. Numbers
 * are read as in the "C" locale (geob_strtod_c), whatever locale the program set.
 */
#include "mesh/mesh.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

enum { TOKEN_NUMBER_MAX = 255 };

bool mesh_is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

bool mesh_next_token(const char **p, const char *end, mesh_token *t)
{
    const char *s = *p;
    while (s < end && mesh_is_blank(*s))
        s++;
    if (s == end) {
        *p = s;
        return false;
    }
    const char *e = s;
    while (e < end && !mesh_is_blank(*e))
        e++;
    t->s = s;
    t->n = (size_t)(e - s);
    *p = e;
    return true;
}

bool mesh_token_is(mesh_token t, const char *word)
{
    size_t n = strlen(word);
    return t.n == n && memcmp(t.s, word, n) == 0;
}

int mesh_token_width(mesh_token t)
{
    return t.n < 40 ? (int)t.n : 40;
}

/* The token as a C string in text (TOKEN_NUMBER_MAX + 1 bytes), for the C library's
 * number parsers; false if it is empty or too long to be a number. */
static bool number_text(mesh_token t, char *text)
{
    if (t.n == 0 || t.n > TOKEN_NUMBER_MAX)
        return false;
    memcpy(text, t.s, t.n);
    text[t.n] = '\0';
    return true;
}

bool mesh_token_double(mesh_token t, double *out)
{
    char text[TOKEN_NUMBER_MAX + 1], *end;
    if (!number_text(t, text))
        return false;
    *out = geob_strtod_c(text, &end); /* "1.5" whatever the program's locale */
    return end == text + t.n;
}

bool mesh_token_integer(mesh_token t, int64_t *out)
{
    char text[TOKEN_NUMBER_MAX + 1], *end;
    if (!number_text(t, text))
        return false;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (end != text + t.n || errno == ERANGE)
        return false;
    *out = v;
    return true;
}

geob_status mesh_parse_fail(const char *name, size_t line, const char *fmt, ...)
{
    char message[1024];
    va_list ap;
    va_start(ap, fmt);
    geob_vsnprintf_c(message, sizeof message, fmt, ap);
    va_end(ap);
    return geob_fail(GEOB_EPARSE, "%s: line %zu: %s", name, line, message);
}
