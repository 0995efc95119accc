/*
 * Orders that every stage sorts by, one comparator each.
 */
#include "core.h"

#include <stdlib.h>
#include <string.h>

/* Past this many items (or this many bytes an item) insertion gives way to qsort. */
#define FEW_ITEMS 32
#define FEW_ITEM_BYTES 32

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

void geob_sort_few(void *items, size_t n, size_t size, int (*compare)(const void *, const void *))
{
    if (n > FEW_ITEMS || size > FEW_ITEM_BYTES) {
        qsort(items, n, size, compare);
        return;
    }
    unsigned char *a = items, held[FEW_ITEM_BYTES];
    for (size_t i = 1; i < n; i++) {
        size_t j = i;
        while (j > 0 && compare(a + i * size, a + (j - 1) * size) < 0)
            j--;
        if (j == i)
            continue;
        memcpy(held, a + i * size, size);
        memmove(a + (j + 1) * size, a + j * size, (i - j) * size);
        memcpy(a + j * size, held, size);
    }
}
