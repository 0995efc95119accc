/*
 * Small helpers the tests share (util.h).
 */
#include "util.h"

#include <stdio.h>
#include <stdlib.h>

char *test_slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (size)
        *size = 0;
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0, got;
    char *buf = malloc(cap + 1);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *bigger = realloc(buf, 2 * cap + 1);
            if (!bigger) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf)
        buf[n] = '\0';
    if (size)
        *size = n;
    return buf;
}
