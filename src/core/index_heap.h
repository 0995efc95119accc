/*
 * A 4-ary indexed min-heap of (key, vertex) entries: the one heap of the marches
 * (fast marching, the query's path search, the bench's Dijkstra).
 *
 * Keys live in the entries, so sifting compares without touching per-vertex state;
 * pos[v] is v's index while v is in the heap. The heap writes pos[v] only for
 * vertices it holds, so a caller may keep its own marks there for the others. Four
 * children per node halve the depth of a binary heap.
 */
#ifndef GEOB_INDEX_HEAP_H
#define GEOB_INDEX_HEAP_H

#include "core/core.h"

typedef struct index_heap_entry {
    double key;
    geob_id v;
} index_heap_entry;

typedef struct index_heap {
    index_heap_entry *entry; /* room for n_verts entries */
    uint32_t *pos;           /* n_verts */
    size_t size;
} index_heap;

/* Room for n vertices; false when out of memory (then index_heap_release() it). */
static inline bool index_heap_init(index_heap *h, size_t n)
{
    h->size = 0;
    h->entry = geob_alloc_array(n + 1, sizeof *h->entry);
    h->pos = geob_alloc_array(n + 1, sizeof *h->pos);
    return h->entry && h->pos;
}

static inline void index_heap_release(index_heap *h)
{
    geob_free(h->entry);
    geob_free(h->pos);
    h->entry = NULL;
    h->pos = NULL;
    h->size = 0;
}

static inline void index_heap_place(index_heap *h, size_t i, index_heap_entry e)
{
    h->entry[i] = e;
    h->pos[e.v] = (uint32_t)i;
}

/* Put e at index i, a slot whose key was not below e.key, and restore the order. */
static inline void index_heap_sift_up(index_heap *h, size_t i, index_heap_entry e)
{
    while (i > 0) {
        size_t parent = (i - 1) / 4;
        if (h->entry[parent].key <= e.key)
            break;
        index_heap_place(h, i, h->entry[parent]);
        i = parent;
    }
    index_heap_place(h, i, e);
}

/* Add v, not in the heap, with this key. */
static inline void index_heap_push(index_heap *h, double key, geob_id v)
{
    index_heap_sift_up(h, h->size++, (index_heap_entry){key, v});
}

/* Lower the key of v, in the heap, to `key` (not above its current key). */
static inline void index_heap_lower(index_heap *h, geob_id v, double key)
{
    index_heap_sift_up(h, h->pos[v], (index_heap_entry){key, v});
}

/* Remove and return the entry of least key; the heap must not be empty. */
static inline index_heap_entry index_heap_pop(index_heap *h)
{
    index_heap_entry top = h->entry[0];
    index_heap_entry last = h->entry[--h->size];
    size_t n = h->size, i = 0;
    if (n == 0)
        return top;
    for (;;) {
        size_t child = 4 * i + 1;
        if (child >= n)
            break;
        size_t best = child;
        size_t end = child + 4 < n ? child + 4 : n;
        for (size_t c = child + 1; c < end; c++)
            if (h->entry[c].key < h->entry[best].key)
                best = c;
        if (h->entry[best].key >= last.key)
            break;
        index_heap_place(h, i, h->entry[best]);
        i = best;
    }
    index_heap_place(h, i, last);
    return top;
}

#endif
