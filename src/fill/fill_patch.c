/*
 * The patch of one rim loop: its local vertices and faces, growth, and the face
 * adjacency that refinement keeps up to date (built once here from the triangulation).
 * Cost: O(F log F) for the adjacency, O(1) amortised per vertex or face added.
 */
#include "fill/fill.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

geob_id fill_scan_edge(const geob_mesh *scan, geob_id u, geob_id v)
{
    geob_id lo = u < v ? u : v, hi = u < v ? v : u;
    size_t a = 0, b = scan->n_edges;
    while (a < b) {
        size_t mid = a + (b - a) / 2;
        const geob_id *e = scan->edge_verts + 2 * mid;
        if (e[0] < lo || (e[0] == lo && e[1] < hi))
            a = mid + 1;
        else
            b = mid;
    }
    if (a < scan->n_edges && scan->edge_verts[2 * a] == lo && scan->edge_verts[2 * a + 1] == hi)
        return (geob_id)a;
    return GEOB_NONE;
}

geob_id fill_scan_face(const geob_mesh *scan, geob_id a, geob_id b, geob_id c)
{
    for (size_t i = scan->vert_face_start[a]; i < scan->vert_face_start[a + 1]; i++) {
        geob_id f = scan->vert_face[i];
        const geob_id *t = scan->faces + 3 * (size_t)f;
        bool has_b = t[0] == b || t[1] == b || t[2] == b;
        bool has_c = t[0] == c || t[1] == c || t[2] == c;
        if (has_b && has_c)
            return f;
    }
    return GEOB_NONE;
}

static uint64_t pair_key(geob_id u, geob_id v)
{
    geob_id lo = u < v ? u : v, hi = u < v ? v : u;
    return (uint64_t)lo << 32 | hi; /* never 0: lo < hi */
}

/* The slot of key in the set: where it is, or the empty slot where it would go. */
static size_t pair_slot(const fill_pairs *set, uint64_t key)
{
    size_t mask = set->cap - 1, i = (size_t)((key * 0x9e3779b97f4a7c15ull) >> 32) & mask;
    while (set->key[i] && set->key[i] != key)
        i = (i + 1) & mask;
    return i;
}

static bool pairs_contain(const fill_pairs *set, uint64_t key)
{
    return set && set->cap && set->key[pair_slot(set, key)] == key;
}

static geob_status pairs_insert(fill_pairs *set, uint64_t key)
{
    if (2 * (set->n + 1) > set->cap) {
        size_t cap = set->cap ? 2 * set->cap : 64;
        fill_pairs grown = {0, cap, geob_calloc(cap, sizeof *grown.key)};
        if (!grown.key)
            return geob_fail(GEOB_ENOMEM, "fill: no memory for the edges between rim vertices");
        for (size_t i = 0; i < set->cap; i++)
            if (set->key[i]) {
                grown.key[pair_slot(&grown, set->key[i])] = set->key[i];
                grown.n++;
            }
        geob_free(set->key);
        *set = grown;
    }
    size_t i = pair_slot(set, key);
    if (!set->key[i]) {
        set->key[i] = key;
        set->n++;
    }
    return GEOB_OK;
}

bool fill_rim_pair_taken(const fill_patch *p, uint32_t a, uint32_t b)
{
    if (a >= p->n_rim || b >= p->n_rim)
        return false;
    geob_id u = p->rim[a], v = p->rim[b];
    return fill_scan_edge(p->scan, u, v) != GEOB_NONE ||
           pairs_contain(&p->shared->taken, pair_key(u, v));
}

geob_status fill_pairs_add_patch(fill_pairs *taken, const fill_patch *p)
{
    for (size_t f = 0; f < p->n_faces; f++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = p->faces[3 * f + k], b = p->faces[3 * f + (k + 1) % 3];
            /* every rim pair, not only bow-ties': a vertex at a non-manifold edge may
             * be on several rim walks without being a bow-tie */
            if (a >= p->n_rim || b >= p->n_rim)
                continue;
            geob_status st = pairs_insert(taken, pair_key(p->rim[a], p->rim[b]));
            if (st)
                return st;
        }
    return GEOB_OK;
}

void fill_pairs_release(fill_pairs *taken)
{
    geob_free(taken->key);
    memset(taken, 0, sizeof *taken);
}

geob_status fill_shared_add_patch(fill_shared *shared, const fill_patch *p)
{
    geob_status st = fill_pairs_add_patch(&shared->taken, p);
    fill_made *m = &shared->made;
    if (st)
        return st;
    if (m->n + p->n_faces > m->cap) {
        size_t cap = m->n + p->n_faces > 2 * m->cap ? m->n + p->n_faces : 2 * m->cap;
        if (!geob_resize(&m->xyz, cap, 9 * sizeof *m->xyz) ||
            !geob_resize(&m->v, cap, 3 * sizeof *m->v))
            return geob_fail(GEOB_ENOMEM, "fill: no memory for %zu patch faces", cap);
        m->cap = cap;
    }
    for (size_t f = 0; f < p->n_faces; f++, m->n++)
        for (int k = 0; k < 3; k++) {
            uint32_t l = p->faces[3 * f + k];
            memcpy(m->xyz + 9 * m->n + 3 * k, p->xyz + 3 * (size_t)l, 3 * sizeof *m->xyz);
            m->v[3 * m->n + k] = l < p->n_rim ? p->rim[l] : GEOB_NONE;
        }
    return GEOB_OK;
}

void fill_shared_release(fill_shared *shared)
{
    fill_pairs_release(&shared->taken);
    fill_scan_index_release(&shared->index);
    geob_free(shared->made.xyz);
    geob_free(shared->made.v);
    memset(&shared->made, 0, sizeof shared->made);
}

geob_status fill_patch_reserve(fill_patch *p, size_t more_verts, size_t more_faces)
{
    size_t need_v, need_f;
    if (!geob_add_ok(p->n_verts, more_verts, &need_v) ||
        !geob_add_ok(p->n_faces, more_faces, &need_f) || need_v >= FILL_NONE || need_f >= FILL_NONE)
        return geob_fail(GEOB_ELIMIT, "fill: a patch of more than %u vertices or faces", FILL_NONE);
    if (need_v > p->cap_verts) {
        size_t cap = need_v < 2 * p->cap_verts ? 2 * p->cap_verts : need_v;
        if (!geob_resize(&p->xyz, cap, 3 * sizeof *p->xyz) ||
            !geob_resize(&p->sigma, cap, sizeof *p->sigma) ||
            !geob_resize(&p->vert_face, cap, sizeof *p->vert_face))
            return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu vertices", cap);
        p->cap_verts = cap;
    }
    if (need_f > p->cap_faces) {
        size_t cap = need_f < 2 * p->cap_faces ? 2 * p->cap_faces : need_f;
        if (!geob_resize(&p->faces, cap, 3 * sizeof *p->faces) ||
            !geob_resize(&p->adj, cap, 3 * sizeof *p->adj))
            return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu faces", cap);
        p->cap_faces = cap;
    }
    return GEOB_OK;
}

/* Mean length of the scan's edges at v: the edge length the patch should have there. */
static double scan_edge_scale(const geob_mesh *scan, geob_id v)
{
    size_t a = scan->nbr_start[v], b = scan->nbr_start[v + 1];
    double sum = 0;
    for (size_t i = a; i < b; i++)
        sum += mesh_nbr_length(scan, v, i);
    return b > a ? sum / (double)(b - a) : 0.0;
}

geob_status fill_patch_init(fill_patch *p, const geob_mesh *scan, const geob_id *loop_verts,
                            const geob_id *loop_faces, size_t n, bool reverse)
{
    memset(p, 0, sizeof *p);
    p->scan = scan;
    geob_status st = fill_patch_reserve(p, n, n > 2 ? 2 * n : 1);
    if (st)
        return st;
    if (!(p->rim = geob_alloc_array(n, sizeof *p->rim)))
        return geob_fail(GEOB_ENOMEM, "fill: no memory for a loop of %zu vertices", n);
    if (loop_faces && !(p->rim_face = geob_alloc_array(n, sizeof *p->rim_face)))
        return geob_fail(GEOB_ENOMEM, "fill: no memory for a loop of %zu vertices", n);
    p->n_rim = n;
    p->n_verts = n;
    for (size_t q = 0; q < n; q++) {
        geob_id v = loop_verts[reverse ? (n - q) % n : q];
        p->rim[q] = v;
        memcpy(p->xyz + 3 * q, scan->xyz + 3 * (size_t)v, 3 * sizeof *p->xyz);
        p->sigma[q] = scan_edge_scale(scan, v);
        p->vert_face[q] = FILL_NONE;
        /* reversed, patch edge q runs loop edge n - 1 - q backwards */
        if (loop_faces)
            p->rim_face[q] = loop_faces[reverse ? n - 1 - q : q];
    }
    return GEOB_OK;
}

void fill_patch_release(fill_patch *p)
{
    GEOB_FREE_ALL(p->rim, p->rim_face, p->xyz, p->sigma, p->vert_face, p->faces, p->adj);
    memset(p, 0, sizeof *p);
}
