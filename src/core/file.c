/*
 * Reading a whole file into memory, and output files that are never left half written:
 * bytes go to a temporary beside the target, `DIR/.NAME.geobound-tmp.XXXXXX` (mkstemp;
 * hidden, and named so that leftovers of a SIGKILL can be found and told from anything
 * else), through a buffer that remembers its first error; commit flushes, syncs and
 * closes with every step checked, then renames over the target. On any failure the
 * temporary is removed and an old file at PATH is left as it was. The temporary gets
 * the old file's permission bits, or 0644 for a new file. Binary values are encoded
 * little-endian byte by byte, whatever the host. geob_output is the same writer behind
 * the public API, for programs (the geobound command) that write their own files.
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

/* "DIR/.NAME.geobound-tmp.XXXXXX" for "DIR/NAME" (or ".NAME..." for "NAME"), ready for
 * mkstemp; NULL without memory. */
static char *temp_name(const char *path)
{
    static const char suffix[] = ".geobound-tmp.XXXXXX";
    const char *slash = strrchr(path, '/');
    size_t dir_len = slash ? (size_t)(slash - path) + 1 : 0, n = strlen(path), size;
    char *tmp;
    if (!geob_add_ok(n, 1 + sizeof suffix, &size) || !(tmp = geob_malloc(size)))
        return NULL;
    memcpy(tmp, path, dir_len);
    tmp[dir_len] = '.';
    memcpy(tmp + dir_len + 1, path + dir_len, n - dir_len);
    memcpy(tmp + n + 1, suffix, sizeof suffix);
    return tmp;
}

geob_status geob_out_open(geob_out *o, const char *path)
{
    memset(o, 0, sizeof *o);
    o->path = path;
    if (!(o->tmp = temp_name(path)) || !(o->buf = geob_malloc(OUT_BUFFER))) {
        geob_out_abandon(o);
        return geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
    }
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

geob_status geob_read_head(const char *path, void *buf, size_t cap, size_t *got)
{
    *got = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return geob_fail(GEOB_EIO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    geob_status st = GEOB_OK;
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode))
        st = geob_fail(GEOB_EIO, "%s: not a regular file", path);
    else if ((*got = fread(buf, 1, cap, f)) < cap && ferror(f))
        st = geob_fail(GEOB_EIO, "%s: read error: %s", path, strerror(errno));
    fclose(f);
    return st;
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

/* ---- the public writer ------------------------------------------------------ */

struct geob_output {
    geob_out out;
    char *path; /* owned copy: geob_out keeps only a pointer */
};

geob_status geob_output_open(const char *path, geob_output **out)
{
    geob_status st = GEOB_OK;
    geob_output *o = NULL;
    *out = NULL;
    if (!path)
        return geob_fail(GEOB_EINVAL, "output: path is NULL");
    size_t n = strlen(path);
    if (!(o = geob_calloc(1, sizeof *o)) || !(o->path = geob_malloc(n + 1))) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
        goto done;
    }
    memcpy(o->path, path, n + 1);
    if ((st = geob_out_open(&o->out, o->path)))
        goto done;
    *out = o;
    o = NULL;
done:
    if (o)
        geob_free(o->path);
    geob_free(o);
    return st;
}

void geob_output_write(geob_output *out, const void *data, size_t n)
{
    geob_out_bytes(&out->out, data, n);
}

const char *geob_output_temp_path(const geob_output *out)
{
    return out ? out->out.tmp : NULL;
}

geob_status geob_output_commit(geob_output *out)
{
    geob_status st = geob_out_commit(&out->out);
    geob_free(out->path);
    geob_free(out);
    return st;
}

void geob_output_free(geob_output *out)
{
    if (!out)
        return;
    geob_out_abandon(&out->out);
    geob_free(out->path);
    geob_free(out);
}

geob_status geob_output_check(const char *path)
{
    struct stat sb;
    if (!path)
        return geob_fail(GEOB_EINVAL, "output: path is NULL");
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode))
        return geob_fail(GEOB_EIO, "%s: is a directory", path);
    /* the same temporary a write would make, made and removed: this is the test that
     * matters (directory exists, is writable, has room for an inode) */
    geob_out o;
    geob_status st = geob_out_open(&o, path);
    if (st == GEOB_OK)
        geob_out_abandon(&o);
    return st;
}
