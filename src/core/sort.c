/*
 * Orders that every stage sorts by, one comparator each.
 */
#include "core.h"

#include <stdlib.h>

static int smallest_first(const void *pa, const void *pb)
{
    const geob_ranked *a = pa, *b = pb;
    if (a->value != b->value)
        return a->value < b->value ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

static int largest_first(const void *pa, const void *pb)
{
    const geob_ranked *a = pa, *b = pb;
    if (a->value != b->value)
        return a->value > b->value ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

void geob_sort_ranked(geob_ranked *items, size_t n, bool largest_first_)
{
    qsort(items, n, sizeof *items, largest_first_ ? largest_first : smallest_first);
}
