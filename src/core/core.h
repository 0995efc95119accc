/*
 * Core services every module uses: failing with a message, allocation that tests can
 * make fail, checked size arithmetic, options structs, thread counts, timing.
 * Private to the library.
 */
#ifndef GEOB_CORE_H
#define GEOB_CORE_H

#include "geobound.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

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
void *geob_calloc(size_t n, size_t size);          /* zeroed; checks n * size */
void *geob_alloc_array(size_t n, size_t size);      /* checks n * size */
void *geob_realloc_array(void *p, size_t n, size_t size);
void geob_free(void *p);
char *geob_strdup(const char *s);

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

/* ---- options structs --------------------------------------------------- */

/* Copy a caller's options struct over the defaults in `out` (of `size` bytes): only
 * as many bytes as the caller's struct_size covers, so older binaries keep working.
 * NULL keeps the defaults. Fails for a struct never initialised or from a newer
 * geobound. `what` names the struct in messages ("fmm options"). */
geob_status geob_options_take(void *out, size_t size, const void *user, const char *what);

/* Fill `options` (of the caller's `struct_size`) with the defaults in `defaults`. */
void geob_options_fill(void *options, size_t struct_size, const void *defaults, size_t size);

/* ---- threads and time -------------------------------------------------- */

/* Threads to use for a request of `n_threads` (0 = all available), at least 1. */
int geob_threads_resolve(int n_threads);

/* Monotonic seconds. */
double geob_seconds(void);

#endif
