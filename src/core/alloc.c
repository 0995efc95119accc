/*
 * Allocation. Everything the library allocates passes through here, so that a test
 * can make the k-th allocation fail and check that every caller cleans up.
 * The failure counter is per thread: workers never allocate, only the entering
 * thread does, so a test on one thread sees every allocation of its call.
 */
#include "core.h"

#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

static _Thread_local size_t fail_countdown; /* 0: never fail */
static _Thread_local size_t n_allocations;

size_t geob_alloc_fail_after(size_t k)
{
    size_t made = n_allocations;
    fail_countdown = k;
    n_allocations = 0;
    return made;
}

static bool injected_failure(void)
{
    n_allocations++;
    if (fail_countdown == 0)
        return false;
    return --fail_countdown == 0;
}

void *geob_malloc(size_t size)
{
    if (injected_failure())
        return NULL;
    return malloc(size ? size : 1);
}

void *geob_alloc_array(size_t n, size_t size)
{
    size_t bytes;
    if (!geob_mul_ok(n, size, &bytes))
        return NULL;
    return geob_malloc(bytes);
}

void *geob_calloc(size_t n, size_t size)
{
    size_t bytes;
    if (!geob_mul_ok(n, size, &bytes))
        return NULL;
    if (injected_failure())
        return NULL;
    return calloc(bytes ? bytes : 1, 1);
}

void *geob_realloc_array(void *p, size_t n, size_t size)
{
    size_t bytes;
    if (!geob_mul_ok(n, size, &bytes))
        return NULL;
    if (injected_failure())
        return NULL;
    return realloc(p, bytes ? bytes : 1);
}

bool geob_resize(void *array_ptr, size_t n, size_t size)
{
    void *old, *p;
    memcpy(&old, array_ptr, sizeof old); /* a T * read as a void *, whatever T is */
    if (!(p = geob_realloc_array(old, n, size)))
        return false;
    memcpy(array_ptr, &p, sizeof p);
    return true;
}

void geob_free(void *p)
{
    free(p);
}

void geob_free_each(void *const *pointers, size_t n)
{
    for (size_t k = 0; k < n; k++)
        geob_free(pointers[k]);
}

void geob_release_free_memory(void)
{
#ifdef __GLIBC__
    malloc_trim(0);
#endif
}

char *geob_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *copy = geob_malloc(n);
    if (copy)
        memcpy(copy, s, n);
    return copy;
}
