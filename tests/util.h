/*
 * Small helpers the tests share.
 */
#ifndef GEOB_TEST_UTIL_H
#define GEOB_TEST_UTIL_H

#include <stddef.h>

/* The whole file, NUL terminated, its size in *size (if not NULL); NULL if it cannot
 * be read. Free it. */
char *test_slurp(const char *path, size_t *size);

#endif
