/* Thread counts, OpenBLAS's bound, a monotonic clock, the machine's memory and how to
 * say it, paced progress reports. */
#include "core.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* OpenBLAS's own calls (cblas.h declares them); weak, so that another BLAS links too. */
void openblas_set_num_threads(int num_threads) __attribute__((weak));
int openblas_get_num_threads(void) __attribute__((weak));

int geob_threads_resolve(int n_threads)
{
    int available = 1;
#ifdef _OPENMP
    available = omp_get_max_threads();
#endif
    if (n_threads <= 0)
        return available > 0 ? available : 1;
    return n_threads;
}

int geob_threads_for_rows(int n_threads, size_t n_rows)
{
    int resolved = geob_threads_resolve(n_threads);
    return (size_t)resolved > n_rows ? (int)n_rows : resolved;
}

/* The bounds held now, and OpenBLAS's count from before the first of them. */
static pthread_mutex_t blas_lock = PTHREAD_MUTEX_INITIALIZER;
static geob_blas_bound *blas_bounds;
static int blas_saved, blas_set;

/* Set OpenBLAS to the smallest bound held, or back to the saved count. Under the lock. */
static void blas_apply(void)
{
    int want = blas_bounds ? blas_bounds->n_threads : blas_saved;
    for (const geob_blas_bound *b = blas_bounds; b; b = b->next)
        if (b->n_threads < want)
            want = b->n_threads;
    if (want != blas_set) {
        openblas_set_num_threads(want);
        blas_set = want;
    }
}

void geob_blas_enter(geob_blas_bound *b, int n_threads)
{
    b->n_threads = geob_threads_resolve(n_threads);
    b->next = NULL;
    if (!openblas_set_num_threads || !openblas_get_num_threads)
        return;
    pthread_mutex_lock(&blas_lock);
    if (!blas_bounds)
        blas_saved = blas_set = openblas_get_num_threads();
    b->next = blas_bounds;
    blas_bounds = b;
    blas_apply();
    pthread_mutex_unlock(&blas_lock);
}

void geob_blas_leave(geob_blas_bound *b)
{
    if (!openblas_set_num_threads || !openblas_get_num_threads)
        return;
    pthread_mutex_lock(&blas_lock);
    for (geob_blas_bound **p = &blas_bounds; *p; p = &(*p)->next)
        if (*p == b) {
            *p = b->next;
            break;
        }
    blas_apply();
    pthread_mutex_unlock(&blas_lock);
}

double geob_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

size_t geob_physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0)
        return 0;
    return (size_t)pages * (size_t)page;
}

void geob_format_bytes(char *buf, size_t size, size_t bytes)
{
    if (bytes >= (size_t)1 << 30)
        geob_snprintf_c(buf, size, "%.2f GiB", (double)bytes / (double)((size_t)1 << 30));
    else
        geob_snprintf_c(buf, size, "%.1f MiB", (double)bytes / (double)((size_t)1 << 20));
}

void geob_pacer_start(geob_pacer *p, geob_progress_fn fn, void *user, double interval)
{
    p->fn = fn;
    p->user = user;
    p->interval = interval;
    p->last = geob_seconds();
}

geob_status geob_check_threads(int n_threads, const char *what)
{
    if (n_threads >= 0)
        return GEOB_OK;
    return geob_fail(GEOB_EINVAL, "%s: n_threads = %d, must be >= 0 (0 = all)", what, n_threads);
}

geob_status geob_check_progress_interval(double interval, const char *what)
{
    if (interval >= 0 && isfinite(interval))
        return GEOB_OK;
    return geob_fail(GEOB_EINVAL,
                     "%s: progress_interval = %g, must be >= 0 seconds (0: a "
                     "report after every step)",
                     what, interval);
}

bool geob_pacer_offer(geob_pacer *p, geob_stage stage, double fraction)
{
    if (!p->fn)
        return false;
    double now = geob_seconds();
    if (now - p->last < p->interval)
        return false;
    p->last = now;
    geob_progress report = {.stage = stage, .fraction = fraction, .stress = NAN};
    return p->fn(p->user, &report) != 0;
}

geob_status geob_parallel_rows(size_t n_rows, int n_threads, geob_row_fn fn, void *user,
                               geob_pacer *pacer, geob_stage stage, double from, double to,
                               size_t *n_done, int *failed_thread)
{
    int halt = 0; /* 1: canceled, 2: a row failed */
    geob_status failed = GEOB_OK;
    int failed_on = -1;
    size_t done = 0;
#pragma omp parallel num_threads(n_threads)
    {
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
#pragma omp for schedule(dynamic, 1)
        for (size_t r = 0; r < n_rows; r++) {
            int stop;
#pragma omp atomic read
            stop = halt;
            if (stop)
                continue;
            geob_status st = fn(user, me, r);
            if (st) {
#pragma omp critical(geob_rows_failed)
                if (!failed) {
                    failed = st;
                    failed_on = me;
                }
#pragma omp atomic write
                halt = 2;
                continue;
            }
            size_t done_now;
#pragma omp atomic capture
            done_now = ++done;
            /* only the thread that entered the library calls back */
            if (me == 0 &&
                geob_pacer_offer(pacer, stage,
                                 from + (to - from) * (double)done_now / (double)n_rows)) {
#pragma omp atomic write
                halt = 1;
            }
        }
    }
    if (n_done)
        *n_done = done;
    if (failed_thread)
        *failed_thread = failed_on;
    if (failed)
        return failed;
    return halt ? GEOB_ECANCELED : GEOB_OK;
}
