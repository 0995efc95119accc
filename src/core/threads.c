/* Thread counts and a monotonic clock. */
#include "core.h"

#include <time.h>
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
