/*
 * Reading a whole file into memory, and output files that are never left half written: bytes go to "PATH.tmp.XXXXXX"
 * (mkstemp) beside the target through a buffer that remembers its first error; commit
 * flushes, syncs and closes with every step checked, then renames over the target. On
 * any failure the temporary is removed and an old file at PATH is left as it was. The
 * temporary gets the old file's permission bits, or 0644 for a new file. Binary values
 * are encoded little-endian byte by byte, whatever the host.
 */
#include "core.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { OUT_BUFFER = 1 << 16 };

geob_status geob_out_open(geob_out *o, const char *path)
{
    memset(o, 0, sizeof *o);
    o->path = path;
    size_t n = strlen(path), size;
    static const char suffix[] = ".tmp.XXXXXX";
    if (!geob_add_ok(n, sizeof suffix, &size) || !(o->tmp = geob_malloc(size)) ||
        !(o->buf = geob_malloc(OUT_BUFFER))) {
        geob_out_abandon(o);
        return geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
    }
    memcpy(o->tmp, path, n);
    memcpy(o->tmp + n, suffix, sizeof suffix);
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        geob_status st = geob_fail(GEOB_EIO, "%s: cannot create a temporary file beside it: %s",
                                   path, strerror(errno));
        geob_free(o->tmp);
        o->tmp = NULL;
        geob_out_abandon(o);
        return st;
    }
    /* mkstemp makes the file 0600; keep what an old file had, else the usual 0644.
     * Failing to set it is no reason to fail the write. */
    struct stat old;
    mode_t mode = stat(path, &old) == 0 ? (old.st_mode & 0777) : 0644;
    (void)fchmod(fd, mode);
    if (!(o->f = fdopen(fd, "wb"))) {
        geob_status st = geob_fail(GEOB_EIO, "%s: cannot write %s: %s", path, o->tmp,
                                   strerror(errno));
        close(fd);
        geob_out_abandon(o);
        return st;
    }
    return GEOB_OK;
}

static void out_flush(geob_out *o)
{
    if (o->n && fwrite(o->buf, 1, o->n, o->f) != o->n && !o->failed) {
        o->failed = true;
        o->err = errno;
    }
    o->n = 0;
}

void geob_out_bytes(geob_out *o, const void *data, size_t n)
{
    const unsigned char *p = data;
    while (n) {
        if (o->n == OUT_BUFFER)
            out_flush(o);
        size_t room = OUT_BUFFER - o->n, take = n < room ? n : room;
        memcpy(o->buf + o->n, p, take);
        o->n += take;
        p += take;
        n -= take;
    }
}

void geob_out_le(geob_out *o, uint64_t bits, size_t n_bytes)
{
    if (OUT_BUFFER - o->n < n_bytes)
        out_flush(o);
    for (size_t k = 0; k < n_bytes; k++)
        o->buf[o->n++] = (unsigned char)(bits >> (8 * k));
}

void geob_out_double(geob_out *o, double d)
{
    uint64_t bits;
    memcpy(&bits, &d, sizeof bits);
    geob_out_le(o, bits, 8);
}

void geob_out_printf(geob_out *o, const char *fmt, ...)
{
    char text[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof text) {
        o->failed = true; /* pieces are short by design: a long one is a caller's bug */
        o->err = EOVERFLOW;
        return;
    }
    geob_out_bytes(o, text, (size_t)n);
}

geob_status geob_out_commit(geob_out *o)
{
    geob_status st = GEOB_OK;
    out_flush(o);
    errno = 0;
    if (!o->failed && (fflush(o->f) != 0 || ferror(o->f))) {
        o->failed = true;
        o->err = errno;
    }
    if (o->failed) {
        st = geob_fail(GEOB_EIO, "%s: cannot write %s: %s", o->path, o->tmp,
                       o->err ? strerror(o->err) : "write error");
        goto done;
    }
    /* EINVAL: the file does not support syncing (a pipe, some special file systems) */
    if (fsync(fileno(o->f)) != 0 && errno != EINVAL) {
        st = geob_fail(GEOB_EIO, "%s: cannot sync %s: %s", o->path, o->tmp, strerror(errno));
        goto done;
    }
    FILE *f = o->f;
    o->f = NULL;
    if (fclose(f) != 0) {
        st = geob_fail(GEOB_EIO, "%s: cannot close %s: %s", o->path, o->tmp, strerror(errno));
        goto done;
    }
    if (rename(o->tmp, o->path) != 0) {
        st = geob_fail(GEOB_EIO, "%s: cannot rename %s over it: %s", o->path, o->tmp,
                       strerror(errno));
        goto done;
    }
    geob_free(o->tmp);
    o->tmp = NULL; /* in place: nothing to remove */
done:
    geob_out_abandon(o);
    return st;
}

void geob_out_abandon(geob_out *o)
{
    if (o->f)
        fclose(o->f);
    if (o->tmp)
        remove(o->tmp);
    geob_free(o->tmp);
    geob_free(o->buf);
    memset(o, 0, sizeof *o);
}

geob_status geob_read_file(const char *path, void **data, size_t *size)
{
    geob_status st = GEOB_OK;
    char *buf = NULL;
    *data = NULL;
    *size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return geob_fail(GEOB_EIO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        fclose(f);
        return geob_fail(GEOB_EIO, "%s: not a regular file", path);
    }
    long len = -1;
    if (fseek(f, 0, SEEK_END) == 0)
        len = ftell(f);
    if (len < 0 || fseek(f, 0, SEEK_SET) != 0) {
        st = geob_fail(GEOB_EIO, "%s: cannot read (not a regular file?)", path);
        goto done;
    }
    if (!(buf = geob_malloc((size_t)len + 1))) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory to read %ld bytes", path, len);
        goto done;
    }
    if (fread(buf, 1, (size_t)len, f) != (size_t)len) {
        st = geob_fail(GEOB_EIO, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    buf[len] = '\0'; /* a terminator after the data, for text parsers */
    *data = buf;
    *size = (size_t)len;
    buf = NULL;
done:
    geob_free(buf);
    fclose(f);
    return st;
}
