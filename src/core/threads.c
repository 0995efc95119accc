/* Thread counts, a monotonic clock, the machine's memory and how to say it, paced progress
 * reports. */
#include "core.h"

#include <math.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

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
        snprintf(buf, size, "%.2f GiB", (double)bytes / (double)((size_t)1 << 30));
    else
        snprintf(buf, size, "%.1f MiB", (double)bytes / (double)((size_t)1 << 20));
}

void geob_pacer_start(geob_pacer *p, geob_progress_fn fn, void *user)
{
    p->fn = fn;
    p->user = user;
    p->last = geob_seconds();
}

bool geob_pacer_offer(geob_pacer *p, geob_stage stage, double fraction)
{
    if (!p->fn)
        return false;
    double now = geob_seconds();
    if (now - p->last < 0.05)
        return false;
    p->last = now;
    geob_progress report = {.stage = stage, .fraction = fraction, .stress = NAN};
    return p->fn(p->user, &report) != 0;
}
