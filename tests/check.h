/*
 * A small test harness: every check prints what it compared, and a failed check makes
 * the test program exit non-zero at the end (the remaining checks still run); and the
 * rule for data of ../shared that is missing.
 */
#ifndef GEOB_TEST_CHECK_H
#define GEOB_TEST_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_failures;
static int check_count;

#define CHECK(cond, ...)                                              \
    do {                                                              \
        check_count++;                                                \
        int ok_ = (cond) ? 1 : 0;                                     \
        printf("%s ", ok_ ? "ok  " : "FAIL");                         \
        printf(__VA_ARGS__);                                          \
        printf("\n");                                                 \
        if (!ok_) {                                                   \
            check_failures++;                                         \
            printf("     at %s:%d: %s\n", __FILE__, __LINE__, #cond); \
        }                                                             \
    } while (0)

/* |got - want| <= tol, printing both. */
#define CHECK_NEAR(got, want, tol, what)                                                         \
    do {                                                                                         \
        double g_ = (got), w_ = (want), t_ = (tol);                                              \
        CHECK(fabs(g_ - w_) <= t_, "%s: got %.10g, want %.10g (tolerance %.3g)", (what), g_, w_, \
              t_);                                                                               \
    } while (0)

/* Allocation failures (geob_alloc_fail_after, core.h): `call` (a geob_status
 * expression) is run with its k-th allocation failing, k = 1, 2, ..., after `reset` (a
 * statement) each time, until it succeeds, where `release` frees what it made. Every
 * failed run must give GEOB_ENOMEM with `failed_ok` true (what a failure leaves: an
 * output set to NULL, ...), the call must succeed before allocation `limit`, and it must
 * have failed at least `least` times (so the loop met the allocations it is about). */
#define CHECK_ALLOC_FAILURES(what, limit, least, reset, call, failed_ok, release)      \
    do {                                                                               \
        size_t k_, failed_ = 0;                                                        \
        int succeeded_ = 0;                                                            \
        for (k_ = 1; k_ < (size_t)(limit); k_++) {                                     \
            reset;                                                                     \
            geob_alloc_fail_after(k_);                                                 \
            geob_status st_ = (call);                                                  \
            geob_alloc_fail_after(0);                                                  \
            if (st_ == GEOB_OK) {                                                      \
                succeeded_ = 1;                                                        \
                release;                                                               \
                break;                                                                 \
            }                                                                          \
            failed_ += st_ == GEOB_ENOMEM && (failed_ok);                              \
        }                                                                              \
        CHECK(succeeded_ &&failed_ == k_ - 1 && k_ - 1 >= (size_t)(least),             \
              "%s: allocations 1..%zu failing each give GEOB_ENOMEM", (what), k_ - 1); \
    } while (0)

/* A call returns the expected status, and its message contains `needle` (or NULL). */
#define CHECK_STATUS(call, want, needle)                                                          \
    do {                                                                                          \
        geob_status st_ = (call);                                                                 \
        const char *msg_ = geob_errmsg();                                                         \
        const char *n_ = (needle);                                                                \
        CHECK(st_ == (want) && (!n_ || strstr(msg_, n_)),                                         \
              "%s -> %s, message \"%s\" (want %s%s%s)", #call, geob_strerror(st_),                \
              st_ == GEOB_OK ? "" : msg_, geob_strerror(want), n_ ? " with " : "", n_ ? n_ : ""); \
    } while (0)

/* The folder of ../shared (GEOB_SHARED_DIR, set by CTest; else ../shared). */
static inline const char *check_shared_dir(void)
{
    const char *dir = getenv("GEOB_SHARED_DIR");
    return dir && *dir ? dir : "../shared";
}

/* A file of ../shared that a check needs is missing: under CI (CI set, and not "false"
 * or "0") a failed check, for CI must run every check; elsewhere a line that says it
 * was skipped. */
static inline void check_shared_missing(const char *path)
{
    const char *ci = getenv("CI");
    if (ci && *ci && strcmp(ci, "false") && strcmp(ci, "0"))
        CHECK(0, "%s not present, and CI=%s: the shared data must be there", path, ci);
    else
        printf("skipped: %s not present\n", path);
}

/* The path of ../shared's mesh data/meshes/NAME in path[size]; 0 where the file is not
 * there (check_shared_missing: a failure under CI, else skipped). */
static inline int check_shared_mesh(const char *name, char *path, size_t size)
{
    snprintf(path, size, "%s/data/meshes/%s", check_shared_dir(), name);
    FILE *probe = fopen(path, "rb");
    if (!probe) {
        check_shared_missing(path);
        return 0;
    }
    fclose(probe);
    return 1;
}

static inline int check_report(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

#endif
