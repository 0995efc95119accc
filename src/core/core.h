/*
 * Core services every module uses: failing with a message, allocation that tests can
 * make fail, checked size arithmetic, options structs, thread counts, timing, paced
 * progress reports.
 * Private to the library.
 */
#ifndef GEOB_CORE_H
#define GEOB_CORE_H

#include "geobound.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#if defined(__GNUC__)
#define GEOB_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define GEOB_PRINTF(f, a)
#endif

#define GEOB_PI 3.14159265358979323846

/* ---- errors ------------------------------------------------------------ */

/* Record the calling thread's message and return `status`, so that a failure is one
 * line: `return geob_fail(GEOB_EPARSE, "%s: line %zu: ...", name, line);` */
geob_status geob_fail(geob_status status, const char *fmt, ...) GEOB_PRINTF(2, 3);

/* Prefix the current message ("building the form: " + message), keeping the status. */
geob_status geob_fail_prefix(geob_status status, const char *fmt, ...) GEOB_PRINTF(2, 3);

/* ---- allocation -------------------------------------------------------- */

/* All library memory comes from here. NULL on failure (or on an injected failure). */
void *geob_malloc(size_t size);
void *geob_calloc(size_t n, size_t size);      /* zeroed; checks n * size */
void *geob_alloc_array(size_t n, size_t size); /* checks n * size */
void *geob_realloc_array(void *p, size_t n, size_t size);
/* The array *array_ptr (of any pointer type) grown or shrunk to n elements of size bytes,
 * as geob_realloc_array; false without memory, *array_ptr then as it was. */
bool geob_resize(void *array_ptr, size_t n, size_t size);
void geob_free(void *p);
/* geob_free on each pointer given, in order: the arrays a struct owns, in one statement
 * (GEOB_FREE_ALL(ws->dist, ws->heap, ws);). */
void geob_free_each(void *const *pointers, size_t n);
#define GEOB_FREE_ALL(...)                       \
    geob_free_each((void *const[]){__VA_ARGS__}, \
                   sizeof((void *const[]){__VA_ARGS__}) / sizeof(void *))
char *geob_strdup(const char *s);

/* Hand the pages of freed blocks back to the system, where the C library keeps them
 * (glibc keeps freed memory between live blocks mapped): for a stage that freed a
 * large working set before allocating its result. */
void geob_release_free_memory(void);

/* Test hook: the k-th allocation from now on this thread fails (k >= 1); 0 = never.
 * Returns how many allocations this thread made since the last call. */
size_t geob_alloc_fail_after(size_t k);

/* ---- checked sizes ----------------------------------------------------- */

static inline bool geob_mul_ok(size_t a, size_t b, size_t *out)
{
    return !__builtin_mul_overflow(a, b, out);
}

static inline bool geob_add_ok(size_t a, size_t b, size_t *out)
{
    return !__builtin_add_overflow(a, b, out);
}

/* The one place sizes become BLAS and LAPACK integers (32-bit here): false if n does
 * not fit. Callers fail with GEOB_ELIMIT. */
/* The confidence weight of a path of m edges, m_h of them along rims: w = 1 - m_h / m
 * (Wuhrer et al., section 4.1); 1 for the empty path (the source itself). */
static inline double geob_path_weight(uint32_t m, uint32_t m_h)
{
    return m ? 1.0 - (double)m_h / (double)m : 1.0;
}

static inline bool geob_blas_int(size_t n, int *out)
{
    if (n > (size_t)0x7fffffff)
        return false;
    *out = (int)n;
    return true;
}

/* ---- sorting ------------------------------------------------------------ */

/* An id and the number it is ordered by. */
typedef struct geob_ranked {
    double value;
    geob_id id;
} geob_ranked;

/* Items by value, smallest first (largest first with largest_first), ties by id,
 * smallest first: an order that does not depend on qsort's. No value may be NaN. */
void geob_sort_ranked(geob_ranked *items, size_t n, bool largest_first);

/* qsort's order for arrays of distinct keys, by insertion where they are short (a
 * vertex's faces or edges, where qsort's own overhead is most of the cost). */
void geob_sort_few(void *items, size_t n, size_t size, int (*compare)(const void *, const void *));

/* ---- options structs --------------------------------------------------- */

/* The defaults (`size` bytes) in `out`, and over them a caller's options struct: only
 * as many bytes as the caller's struct_size covers, so older binaries keep working.
 * NULL keeps the defaults. Fails for a struct never initialised or from a newer
 * geobound. `what` names the struct in messages ("fmm options"). */
geob_status geob_options_take(void *out, size_t size, const void *defaults, const void *user,
                              const char *what);

/* Fill `options` (of the caller's `struct_size`) with the defaults in `defaults`. */
void geob_options_fill(void *options, size_t struct_size, const void *defaults, size_t size);

/* GEOB_OK if options->field is a or b, else GEOB_EINVAL, "WHAT: FIELD = V, must be A or
 * B" with a and b as written: an enum's two values, or 0 and 1 for a flag. */
#define GEOB_CHECK_EITHER(what, options, field, a, b)                              \
    ((options)->field == (a) || (options)->field == (b)                            \
         ? GEOB_OK                                                                 \
         : geob_fail(GEOB_EINVAL, what ": " #field " = %d, must be " #a " or " #b, \
                     (int)(options)->field))

/* Defines the public `void name(type *options, size_t struct_size)` behind an options
 * struct's _init() macro: the defaults, as far as the caller's struct_size reaches. */
#define GEOB_DEFINE_OPTIONS_INIT(name, type, defaults)                          \
    void name(type *options, size_t struct_size)                                \
    {                                                                           \
        geob_options_fill(options, struct_size, &(defaults), sizeof(defaults)); \
    }

/* ---- numbers in text, whatever the caller's locale (locale.c) ----------------- */

/* strtod, vsnprintf and snprintf as in the "C" locale: '.' is the decimal point even
 * after the program's setlocale(LC_ALL, "de_DE.UTF-8"). Thread-safe. */
double geob_strtod_c(const char *s, char **end);
int geob_vsnprintf_c(char *buf, size_t size, const char *fmt, va_list ap) GEOB_PRINTF(3, 0);
int geob_snprintf_c(char *buf, size_t size, const char *fmt, ...) GEOB_PRINTF(3, 4);

/* ---- files ------------------------------------------------------------------ */

/* The whole file in memory, NUL-terminated after its size bytes; free with geob_free. */
geob_status geob_read_file(const char *path, void **data, size_t *size);
/* The first bytes of a regular file, up to cap (*got may be less: a short file), so that
 * a reader can refuse a file by its start before reading it whole. */
geob_status geob_read_head(const char *path, void *buf, size_t cap, size_t *got);

/* ---- dense matrices (matrix.c) ------------------------------------------------ */

/* Two entries a(i, j) and a(j, i) count as equal when they differ by at most this
 * much relative to the larger: rounding, not a different value. */
#define GEOB_SYMMETRY_TOL 1e-12

/* Whether a(i, j) and a(j, i) differ beyond rounding (GEOB_SYMMETRY_TOL) for some
 * i < j; if so, the first such pair in tile order goes to *row < *col. Reads the n by n
 * matrix (leading dimension ld) in tiles, so the transposed reads stay in cache. Equal
 * infinities agree; a NaN agrees with nothing. */
bool geob_find_asymmetry(const double *a, size_t n, size_t ld, size_t *row, size_t *col);

/* ---- output files -------------------------------------------------------- */

/* A file written beside its target and renamed into place by geob_out_commit(), so
 * that a failed write never leaves a half-written file where a good one was; a device,
 * a fifo or an open descriptor ("/dev/stdout", "/dev/fd/N") is written in place.
 * Writes are buffered; the first error is remembered and reported by the commit. */
typedef struct geob_out {
    const char *path; /* as given, for messages; not owned */
    char *target;     /* the file written: path with its symbolic links followed */
    char *tmp;        /* the temporary beside it; NULL when written in place */
    bool direct;      /* written in place: a device, a fifo, an open descriptor */
    FILE *f;
    unsigned char *buf;
    size_t n;
    bool failed;
    bool finished; /* flushed, synced and closed (geob_out_finish) */
    int err;       /* errno of the first failure, 0 if none was given */
} geob_out;

geob_status geob_out_open(geob_out *o, const char *path);
/* With GEOB_OUTPUT_* flags (geob_out_open: none). */
geob_status geob_out_open_flags(geob_out *o, const char *path, unsigned flags);
void geob_out_bytes(geob_out *o, const void *data, size_t n);
void geob_out_le(geob_out *o, uint64_t bits, size_t n_bytes); /* little-endian integer */
void geob_out_double(geob_out *o, double d);                  /* little-endian IEEE 754 */
void geob_out_printf(geob_out *o, const char *fmt, ...) GEOB_PRINTF(2, 3);
/* Flush, sync and close the temporary, and keep it: what a command with several
 * outputs does to each before it renames any (geob_out_commit then only renames).
 * GEOB_EIO naming the step; o is still to be committed or abandoned either way. */
geob_status geob_out_finish(geob_out *o);
/* Finish if not yet done, and rename into place; frees o. GEOB_EIO naming the step. */
geob_status geob_out_commit(geob_out *o);
/* Remove the temporary and free o. */
void geob_out_abandon(geob_out *o);
/* The stream of a public writer, for the library's own formats written into it. */
geob_out *geob_output_stream(geob_output *out);

/* ---- threads and time -------------------------------------------------- */

/* Threads to use for a request of `n_threads` (0 = all available), at least 1. */
int geob_threads_resolve(int n_threads);
/* Threads for n_rows independent rows: as geob_threads_resolve(), but no more than
 * one a row (0 for no rows). */
int geob_threads_for_rows(int n_threads, size_t n_rows);

/* A call's bound on OpenBLAS's threads, on the caller's stack from geob_blas_enter()
 * to geob_blas_leave(). While calls hold bounds, OpenBLAS runs the smallest of them;
 * when the last one leaves, the count from before the first is restored. Any threads
 * may enter and leave at once; a BLAS without openblas_set_num_threads is left as is. */
typedef struct geob_blas_bound {
    int n_threads;
    struct geob_blas_bound *next;
} geob_blas_bound;

void geob_blas_enter(geob_blas_bound *b, int n_threads);
void geob_blas_leave(geob_blas_bound *b);

/* Monotonic seconds. */
double geob_seconds(void);

/* Bytes of physical memory (0 if unknown). */
size_t geob_physical_memory(void);
/* "1.5 MiB" / "2.25 GiB", for messages about memory. */
void geob_format_bytes(char *buf, size_t size, size_t bytes);

/* A progress callback paced to one call every `interval` seconds at most (the options'
 * progress_interval, 50 ms by default, as geobound.h promises): a loop offers every
 * step, the pacer passes on those that come late enough; at 0, every one. */
typedef struct geob_pacer {
    geob_progress_fn fn; /* NULL: never reports */
    void *user;
    double interval;
    double last; /* when it last called fn */
} geob_pacer;

/* The default progress_interval of every options struct that has one. */
#define GEOB_PROGRESS_INTERVAL 0.05

void geob_pacer_start(geob_pacer *p, geob_progress_fn fn, void *user, double interval);
/* Report `fraction` of `stage` if the interval has passed; true when the callback asks
 * to stop. */
bool geob_pacer_offer(geob_pacer *p, geob_stage stage, double fraction);
/* GEOB_OK if `interval` is a valid progress_interval (finite, >= 0), else GEOB_EINVAL
 * naming `what` ("fmm options"). */
geob_status geob_check_progress_interval(double interval, const char *what);
/* GEOB_EINVAL for a negative thread count (0 is all of them), `what` naming the struct. */
geob_status geob_check_threads(int n_threads, const char *what);

/* One row of a parallel loop, on OpenMP thread `thread`: GEOB_OK, or a status that
 * stops the loop (the message stays on that thread: say it again on the caller's). */
typedef geob_status (*geob_row_fn)(void *user, int thread, size_t row);

/* Rows 0 .. n_rows - 1 on n_threads OpenMP threads, handed out one at a time. After
 * each row the calling thread (thread 0) offers `stage` at from + (to - from) * done /
 * n_rows to the pacer. No row starts after a failure or a cancel. Returns GEOB_OK, the
 * first failure's status (its thread in *failed_thread, if not NULL), or GEOB_ECANCELED
 * (no message set); *n_done, if not NULL: the rows finished. */
geob_status geob_parallel_rows(size_t n_rows, int n_threads, geob_row_fn fn, void *user,
                               geob_pacer *pacer, geob_stage stage, double from, double to,
                               size_t *n_done, int *failed_thread);

#endif
