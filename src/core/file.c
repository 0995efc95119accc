/*
 * Reading a whole file into memory (a regular file only: a fifo or a device is refused
 * at once, never waited on), and output files that are never left half written:
 * bytes go to a temporary beside the target, `DIR/.NAME.geobound-tmp.XXXXXX` (random,
 * created with O_EXCL; hidden, and named so that leftovers of a SIGKILL can be found
 * and told from anything else), through a buffer that remembers its first error;
 * commit flushes, syncs and closes with every step checked, then renames over the
 * target and syncs its directory. On any failure the temporary is removed and an old
 * file at PATH is left as it was. Symbolic links are followed, so the rename replaces
 * the file a link points to and the link stays, by the kernel's rule for links in
 * sticky world-writable directories (may_follow). A new file gets 0666 less the umask,
 * an old one keeps its permission bits. A target that is not a regular file (a device,
 * a fifo) or names an open descriptor ("/dev/stdout", "/dev/fd/N") is written in
 * place: renaming over /dev/null would replace the device node. Binary values are
 * encoded little-endian byte by byte, whatever the host. geob_output is the same
 * writer behind the public API, for programs (the geobound command) that write their
 * own files.
 */
#define _XOPEN_SOURCE 700 /* S_ISVTX, the sticky bit */
#include "core.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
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

enum {
    SYMLINK_HOPS = 40,   /* as the kernel's own limit before ELOOP */
    TEMP_ATTEMPTS = 100, /* names tried before giving up (each is 36 random bits) */
};

/* The descriptor a path names, for "/dev/stdout", "/dev/stderr", "/dev/fd/N" and
 * "/proc/self/fd/N"; else -1. Such a target is written through the descriptor itself:
 * reopening it would truncate a file the shell opened for appending, and a rename
 * would replace whatever the link resolves to. */
static int path_fd(const char *path)
{
    if (strcmp(path, "/dev/stdout") == 0)
        return STDOUT_FILENO;
    if (strcmp(path, "/dev/stderr") == 0)
        return STDERR_FILENO;
    const char *digits = strncmp(path, "/dev/fd/", 8) == 0          ? path + 8
                         : strncmp(path, "/proc/self/fd/", 14) == 0 ? path + 14
                                                                    : NULL;
    if (!digits || !*digits)
        return -1;
    int fd = 0;
    for (const char *p = digits; *p; p++) {
        if (*p < '0' || *p > '9' || fd > 100000)
            return -1;
        fd = 10 * fd + (*p - '0');
    }
    return fd;
}

/* Whether the symbolic link at cur (lstat in *link) may be followed, by the rule the
 * kernel applies to opens (fs.protected_symlinks): not when it lies in a sticky
 * world-writable directory (/tmp) and belongs neither to the caller nor to the
 * directory's owner, since anyone may plant a link there. Following it here, then
 * renaming over its target, would bypass that rule. */
static bool may_follow(const char *cur, const struct stat *link)
{
    const char *slash = strrchr(cur, '/');
    char dir[4096] = ".";
    if (slash) {
        size_t n = slash == cur ? 1 : (size_t)(slash - cur);
        if (n >= sizeof dir)
            return false;
        memcpy(dir, cur, n);
        dir[n] = '\0';
    }
    struct stat d;
    if (stat(dir, &d) != 0)
        return false;
    bool sticky_public = (d.st_mode & S_ISVTX) && (d.st_mode & S_IWOTH);
    return !sticky_public || link->st_uid == geteuid() || link->st_uid == d.st_uid;
}

/* The file `path` leads to, its symbolic links followed, so that a rename replaces the
 * target and keeps the link (a dangling last link: the new file is made where it
 * points). *target is owned by the caller; *fd a descriptor it names (path_fd) or -1;
 * *exists whether the target exists, with its status in *sb. */
static geob_status resolve_target(const char *path, char **target, int *fd, bool *exists,
                                  struct stat *sb)
{
    char *cur = NULL, *link = NULL;
    size_t n = strlen(path);
    *target = NULL;
    *fd = -1;
    *exists = false;
    if (!(cur = geob_malloc(n + 1)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
    memcpy(cur, path, n + 1);
    for (int hop = 0;; hop++) {
        if ((*fd = path_fd(cur)) >= 0)
            break;
        /* a path that cannot be looked at is treated as new: creating its temporary
         * then says what is wrong (no such directory, no permission) */
        if (lstat(cur, sb) != 0)
            break;
        if (!S_ISLNK(sb->st_mode)) {
            *exists = true;
            break;
        }
        if (hop == SYMLINK_HOPS) {
            geob_free(cur);
            return geob_fail(GEOB_EIO, "%s: more than %d symbolic links in a row", path,
                             SYMLINK_HOPS);
        }
        if (!may_follow(cur, sb)) {
            geob_status st = geob_fail(GEOB_EIO,
                                       "%s: the symbolic link %s is in a sticky "
                                       "world-writable directory and owned by another user: "
                                       "not followed (as the kernel's protected_symlinks)",
                                       path, cur);
            geob_free(cur);
            return st;
        }
        size_t cap = sb->st_size > 0 ? (size_t)sb->st_size + 1 : 4096;
        ssize_t got = -1;
        if ((link = geob_malloc(cap)))
            got = readlink(cur, link, cap);
        if (got < 0 || (size_t)got >= cap) {
            geob_status st = link ? geob_fail(GEOB_EIO, "%s: cannot read the symbolic link %s: %s",
                                              path, cur, got < 0 ? strerror(errno) : "changed")
                                  : geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
            geob_free(link);
            geob_free(cur);
            return st;
        }
        link[got] = '\0';
        /* a relative link is relative to the directory that holds it */
        const char *slash = strrchr(cur, '/');
        size_t dir_len = link[0] != '/' && slash ? (size_t)(slash - cur) + 1 : 0, size;
        char *next = NULL;
        if (geob_add_ok(dir_len, (size_t)got + 1, &size) && (next = geob_malloc(size))) {
            memcpy(next, cur, dir_len);
            memcpy(next + dir_len, link, (size_t)got + 1);
        }
        geob_free(link);
        link = NULL;
        geob_free(cur);
        if (!(cur = next))
            return geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
    }
    *target = cur;
    return GEOB_OK;
}

/* Create the temporary: the Xs of tmp replaced until a name is new (O_EXCL). Not
 * mkstemp: it makes 0600 files, and the file must get `mode` less the umask, as any
 * new file does. */
static int create_temp(char *tmp, mode_t mode)
{
    static const char chars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    char *x = tmp + strlen(tmp) - 6;
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    uint64_t state = (uint64_t)t.tv_nsec ^ ((uint64_t)t.tv_sec << 30) ^ ((uint64_t)getpid() << 42) ^
                     (uint64_t)(uintptr_t)tmp;
    for (int attempt = 0; attempt < TEMP_ATTEMPTS; attempt++) {
        /* splitmix64: distinct names from nearby seeds */
        uint64_t z = (state += 0x9e3779b97f4a7c15u);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
        z ^= z >> 31;
        for (int k = 0; k < 6; k++)
            x[k] = chars[(z >> (6 * k)) % (sizeof chars - 1)];
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
        if (fd >= 0 || errno != EEXIST)
            return fd;
    }
    errno = EEXIST;
    return -1;
}

geob_status geob_out_open(geob_out *o, const char *path)
{
    return geob_out_open_flags(o, path, 0);
}

/* Whether the existing regular file target may be replaced by a rename: not when the
 * caller may not write it (a shell's > would be refused), nor when other hard links
 * share it (they would keep the old content), unless the caller says so. */
static geob_status may_replace(const char *path, const char *target, const struct stat *sb,
                               unsigned flags)
{
    if (flags & GEOB_OUTPUT_REPLACE_ANY)
        return GEOB_OK;
    if (access(target, W_OK) != 0)
        return geob_fail(GEOB_EIO, "%s: is read-only: not replaced (force to replace it)", path);
    if (sb->st_nlink > 1)
        return geob_fail(GEOB_EIO,
                         "%s: has %ju other hard links, which would keep the old "
                         "content: not replaced (force to replace it)",
                         path, (uintmax_t)(sb->st_nlink - 1));
    return GEOB_OK;
}

geob_status geob_out_open_flags(geob_out *o, const char *path, unsigned flags)
{
    geob_status st = GEOB_OK;
    struct stat sb;
    bool exists;
    int alias, fd = -1;
    memset(o, 0, sizeof *o);
    o->path = path;
    if (!(o->buf = geob_malloc(OUT_BUFFER))) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
        goto done;
    }
    if ((st = resolve_target(path, &o->target, &alias, &exists, &sb)))
        goto done;
    if (alias >= 0) {
        o->direct = true;
        if ((fd = fcntl(alias, F_DUPFD_CLOEXEC, 0)) < 0) {
            st = geob_fail(GEOB_EIO, "%s: cannot write to descriptor %d: %s", path, alias,
                           strerror(errno));
            goto done;
        }
    } else if (exists && S_ISDIR(sb.st_mode)) {
        st = geob_fail(GEOB_EIO, "%s: is a directory", path);
        goto done;
    } else if (exists && !S_ISREG(sb.st_mode)) {
        /* a device or a fifo: written in place; a rename would replace the node */
        o->direct = true;
        if ((fd = open(o->target, O_WRONLY | O_CLOEXEC | O_NOCTTY)) < 0) {
            st = geob_fail(GEOB_EIO, "%s: cannot open for writing: %s", path, strerror(errno));
            goto done;
        }
    } else {
        if (exists && (st = may_replace(path, o->target, &sb, flags)))
            goto done;
        if (!(o->tmp = temp_name(o->target))) {
            st = geob_fail(GEOB_ENOMEM, "%s: no memory to start writing", path);
            goto done;
        }
        /* a new file: 0666 less the umask, as any program's; an old one keeps its bits */
        mode_t mode = exists ? (sb.st_mode & 0777) : 0666;
        if ((fd = create_temp(o->tmp, mode)) < 0) {
            st = geob_fail(GEOB_EIO, "%s: cannot create a temporary file beside it: %s", path,
                           strerror(errno));
            geob_free(o->tmp);
            o->tmp = NULL;
            goto done;
        }
        /* failing to give back the old bits exactly is no reason to fail the write */
        if (exists)
            (void)fchmod(fd, mode);
    }
    if (!(o->f = fdopen(fd, "wb"))) {
        st = geob_fail(GEOB_EIO, "%s: cannot write %s: %s", path, o->tmp ? o->tmp : "it",
                       strerror(errno));
        close(fd);
    }
done:
    if (st)
        geob_out_abandon(o);
    return st;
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
    int n = geob_vsnprintf_c(text, sizeof text, fmt, ap); /* "1.5" in any locale */
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof text) {
        o->failed = true; /* pieces are short by design: a long one is a caller's bug */
        o->err = EOVERFLOW;
        return;
    }
    geob_out_bytes(o, text, (size_t)n);
}

/* Sync the directory that holds path, so that a rename survives a power loss; a file
 * system that cannot is no reason to fail a write that is complete. */
static void sync_parent(const char *path)
{
    const char *slash = strrchr(path, '/');
    char dir[4096] = ".";
    if (slash) {
        size_t n = slash == path ? 1 : (size_t)(slash - path); /* "/x": the root */
        if (n >= sizeof dir)
            return;
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    int fd = open(dir, O_RDONLY | O_CLOEXEC | O_DIRECTORY);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

geob_status geob_out_finish(geob_out *o)
{
    if (o->finished)
        return GEOB_OK;
    const char *what = o->tmp ? o->tmp : "it";
    out_flush(o);
    errno = 0;
    if (!o->failed && (fflush(o->f) != 0 || ferror(o->f))) {
        o->failed = true;
        o->err = errno;
    }
    if (o->failed)
        return geob_fail(GEOB_EIO, "%s: cannot write %s: %s", o->path, what,
                         o->err ? strerror(o->err) : "write error");
    /* EINVAL: the file does not support syncing (a pipe, a terminal, some special file
     * systems); written in place, only a failed write-back (EIO) is an error */
    if (fsync(fileno(o->f)) != 0 && errno != EINVAL && (!o->direct || errno == EIO))
        return geob_fail(GEOB_EIO, "%s: cannot sync %s: %s", o->path, what, strerror(errno));
    FILE *f = o->f;
    o->f = NULL;
    if (fclose(f) != 0)
        return geob_fail(GEOB_EIO, "%s: cannot close %s: %s", o->path, what, strerror(errno));
    o->finished = true;
    return GEOB_OK;
}

geob_status geob_out_commit(geob_out *o)
{
    geob_status st = geob_out_finish(o);
    if (st || o->direct)
        goto done;
    if (rename(o->tmp, o->target) != 0) {
        st = geob_fail(GEOB_EIO, "%s: cannot rename %s over it: %s", o->path, o->tmp,
                       strerror(errno));
        goto done;
    }
    geob_free(o->tmp);
    o->tmp = NULL; /* in place: nothing to remove */
    sync_parent(o->target);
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
    GEOB_FREE_ALL(o->tmp, o->target, o->buf);
    memset(o, 0, sizeof *o);
}

/* Open path for reading if it is a regular file. Opened without blocking, so that a
 * fifo (whose open waits for a writer) or a device is refused at once, not waited on. */
static geob_status open_regular(const char *path, FILE **out)
{
    *out = NULL;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return geob_fail(GEOB_EIO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fd, &sb) != 0) {
        geob_status st = geob_fail(GEOB_EIO, "%s: cannot read: %s", path, strerror(errno));
        close(fd);
        return st;
    }
    if (!S_ISREG(sb.st_mode)) {
        close(fd);
        return geob_fail(GEOB_EIO, "%s: not a regular file (%s)", path,
                         S_ISDIR(sb.st_mode)    ? "a directory"
                         : S_ISFIFO(sb.st_mode) ? "a fifo"
                                                : "a device or a socket");
    }
    int flags = fcntl(fd, F_GETFL);
    FILE *f = flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0 ? NULL : fdopen(fd, "rb");
    if (!f) {
        geob_status st = geob_fail(GEOB_EIO, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
        return st;
    }
    *out = f;
    return GEOB_OK;
}

geob_status geob_read_head(const char *path, void *buf, size_t cap, size_t *got)
{
    *got = 0;
    FILE *f;
    geob_status st = open_regular(path, &f);
    if (st)
        return st;
    if ((*got = fread(buf, 1, cap, f)) < cap && ferror(f))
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
    FILE *f;
    if ((st = open_regular(path, &f)))
        return st;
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
    return geob_output_open_flags(path, 0, out);
}

geob_status geob_output_open_flags(const char *path, unsigned flags, geob_output **out)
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
    if ((st = geob_out_open_flags(&o->out, o->path, flags)))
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

geob_status geob_output_finish(geob_output *out)
{
    return out ? geob_out_finish(&out->out) : geob_fail(GEOB_EINVAL, "output: writer is NULL");
}

geob_out *geob_output_stream(geob_output *out)
{
    return &out->out;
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
    return geob_output_check_flags(path, 0);
}

geob_status geob_output_check_flags(const char *path, unsigned flags)
{
    struct stat sb;
    bool exists;
    int fd;
    char *target = NULL;
    if (!path)
        return geob_fail(GEOB_EINVAL, "output: path is NULL");
    geob_status st = resolve_target(path, &target, &fd, &exists, &sb);
    if (st)
        return st;
    if (fd >= 0) {
        int mode = fcntl(fd, F_GETFL);
        if (mode < 0 || (mode & O_ACCMODE) == O_RDONLY)
            st = geob_fail(GEOB_EIO, "%s: descriptor %d is not open for writing", path, fd);
    } else if (exists && S_ISDIR(sb.st_mode)) {
        st = geob_fail(GEOB_EIO, "%s: is a directory", path);
    } else if (exists && !S_ISREG(sb.st_mode)) {
        /* not opened here: opening a fifo waits for its reader */
        if (access(target, W_OK) != 0)
            st = geob_fail(GEOB_EIO, "%s: cannot open for writing: %s", path, strerror(errno));
    } else {
        /* the same temporary a write would make, made and removed: this is the test
         * that matters (directory exists, is writable, has room for an inode) */
        geob_out o;
        if ((st = geob_out_open_flags(&o, path, flags)) == GEOB_OK)
            geob_out_abandon(&o);
    }
    geob_free(target);
    return st;
}
