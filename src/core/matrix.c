/*
 * Checks of dense matrices that more than one stage makes (classical MDS and the stress
 * of least squares both take a symmetric dissimilarity matrix).
 */
#include "core/core.h"

#include <math.h>

/* Tiles of the symmetry check: 64 x 64 doubles, two tiles = 64 KiB in cache. */
enum { SYMMETRY_TILE = 64 };

static bool entries_differ(double a, double b)
{
    if (a == b)
        return false; /* also equal infinities */
    if (isinf(a) || isinf(b))
        return true;
    double scale = fmax(fabs(a), fabs(b));
    return !(fabs(a - b) <= GEOB_SYMMETRY_TOL * scale); /* true for NaN */
}

bool geob_find_asymmetry(const double *a, size_t n, size_t ld, size_t *row, size_t *col)
{
    for (size_t i0 = 0; i0 < n; i0 += SYMMETRY_TILE) {
        size_t i1 = i0 + SYMMETRY_TILE < n ? i0 + SYMMETRY_TILE : n;
        for (size_t j0 = i0; j0 < n; j0 += SYMMETRY_TILE) {
            size_t j1 = j0 + SYMMETRY_TILE < n ? j0 + SYMMETRY_TILE : n;
            for (size_t i = i0; i < i1; i++)
                for (size_t j = j0 > i + 1 ? j0 : i + 1; j < j1; j++)
                    if (entries_differ(a[i * ld + j], a[j * ld + i])) {
                        *row = i;
                        *col = j;
                        return true;
                    }
        }
    }
    return false;
}
