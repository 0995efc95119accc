/*
 * Farthest point sampling on the mesh's geodesic metric (as in Wuhrer et al., section
 * 4.1): the first sample is drawn with the seed among the vertices that faces use;
 * each next one is the vertex whose distance to the nearest sample so far is largest.
 *
 * Vertices of components not reached yet are infinitely far, so each component gets
 * its first sample before any component gets a second. The distance to the nearest
 * sample is kept per vertex; a new sample marches with that field as a bound
 * (fmm_march.bound), so it settles only the vertices it comes nearer to: its Voronoi
 * cell. The farthest vertex comes from a max-heap of (distance, vertex) entries that
 * is refreshed lazily: an entry whose distance has since dropped is discarded when it
 * reaches the top.
 * Cost: one march over each new cell, O(total cell sizes log n), about
 * O(n log n log n_samples) for well-spread samples.
 */
#include "sample/sample.h"
#include "fmm/fmm.h"

#include <math.h>
#include <string.h>

typedef struct far_entry {
    double dist;
    geob_id v;
} far_entry;

/* A max-heap of far_entry, growing as needed. */
typedef struct far_heap {
    far_entry *e;
    size_t n, cap;
} far_heap;

static bool far_push(far_heap *h, double dist, geob_id v)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 1024;
        if (!geob_resize(&h->e, cap, sizeof *h->e))
            return false;
        h->cap = cap;
    }
    size_t i = h->n++;
    while (i > 0 && h->e[(i - 1) / 2].dist < dist) {
        h->e[i] = h->e[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    h->e[i] = (far_entry){dist, v};
    return true;
}

static void far_pop(far_heap *h)
{
    far_entry last = h->e[--h->n];
    size_t i = 0;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= h->n)
            break;
        if (c + 1 < h->n && h->e[c + 1].dist > h->e[c].dist)
            c++;
        if (h->e[c].dist <= last.dist)
            break;
        h->e[i] = h->e[c];
        i = c;
    }
    if (h->n)
        h->e[i] = last;
}

/* splitmix64: a well-mixed integer from the seed. */
static uint64_t mix_seed(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

static bool is_usable(const geob_mesh *mesh, size_t v)
{
    return mesh->nbr_start[v + 1] > mesh->nbr_start[v]; /* some face uses it */
}

/* Vertices that faces use, and how many components they span. */
static geob_status count_usable(const geob_mesh *mesh, size_t *n_usable, size_t *n_components)
{
    uint8_t *seen = geob_calloc(mesh->n_components + 1, 1);
    if (!seen)
        return geob_fail(GEOB_ENOMEM, "sample: no memory to count components");
    size_t usable = 0, comps = 0;
    for (size_t v = 0; v < mesh->n_verts; v++) {
        if (!is_usable(mesh, v))
            continue;
        usable++;
        comps += !seen[mesh->component[v]];
        seen[mesh->component[v]] = 1;
    }
    geob_free(seen);
    *n_usable = usable;
    *n_components = comps;
    return GEOB_OK;
}

/* sample_check_count(), giving the usable vertices' count in *n_usable. */
static geob_status check_count(const geob_mesh *mesh, size_t n_samples, size_t *n_usable_out)
{
    size_t n_components = 0, n_usable = 0;
    geob_status st = count_usable(mesh, &n_usable, &n_components);
    *n_usable_out = n_usable;
    if (st)
        return st;
    if (n_usable == 0)
        return geob_fail(GEOB_EINVAL,
                         "sample: %s: no face uses any of its %zu vertices: "
                         "nothing to sample",
                         mesh->name, mesh->n_verts);
    if (n_samples == 0 || n_samples < n_components)
        return geob_fail(GEOB_EINVAL,
                         "sample: n_samples = %zu, fewer than the mesh's %zu "
                         "components (one sample each)",
                         n_samples, n_components);
    if (n_samples > n_usable)
        return geob_fail(GEOB_EINVAL,
                         "sample: n_samples = %zu, more than the %zu vertices "
                         "that faces use",
                         n_samples, n_usable);
    return GEOB_OK;
}

geob_status sample_check_count(const geob_mesh *mesh, size_t n_samples)
{
    size_t n_usable;
    return check_count(mesh, n_samples, &n_usable);
}

geob_status geob_sample_farthest(const geob_mesh *mesh, size_t n_samples, uint64_t seed,
                                 const geob_fmm_options *options, geob_id *samples, double *radius)
{
    geob_status st = GEOB_OK;
    geob_fmm_options o;
    geob_fmm_workspace *ws = NULL;
    double *nearest = NULL;
    far_heap far = {0};

    if (!mesh || (n_samples && !samples))
        return geob_fail(GEOB_EINVAL, "geob_sample_farthest: %s is NULL",
                         mesh ? "samples" : "mesh");
    if ((st = fmm_take_options(options, &o)) || (st = mesh_require_valid(mesh, "sample")))
        return st;
    size_t n_usable;
    if ((st = check_count(mesh, n_samples, &n_usable)))
        return st;

    size_t n = mesh->n_verts;
    if ((st = geob_fmm_workspace_create(mesh, &ws)))
        goto done;
    if (!(nearest = geob_alloc_array(n, sizeof *nearest))) {
        st = geob_fail(GEOB_ENOMEM, "sample: no memory for %zu distances", n);
        goto done;
    }
    for (size_t v = 0; v < n; v++)
        nearest[v] = INFINITY;
    fmm_march how;
    if ((st = fmm_march_for(mesh, &o, ws, &how)))
        goto done;
    how.stop_radius = INFINITY;
    how.bound = nearest;

    /* the first sample: the seed picks one of the usable vertices */
    size_t pick = (size_t)(mix_seed(seed) % n_usable), first = 0;
    for (size_t v = 0; v < n; v++)
        if (is_usable(mesh, v) && pick-- == 0) {
            first = v;
            break;
        }
    size_t next_unreached = 0; /* vertices below it are reached or unusable */
    geob_pacer pacer;
    geob_pacer_start(&pacer, o.progress, o.progress_user, o.progress_interval);
    geob_id chosen = (geob_id)first;
    for (size_t k = 0; k < n_samples; k++) {
        samples[k] = chosen;
        if (radius)
            radius[k] = nearest[chosen];
        fmm_run(mesh, chosen, &how, ws);
        for (size_t i = 0; i < ws->n_settled; i++) {
            geob_id v = fmm_settled_vertex(ws, i);
            nearest[v] = fmm_settled_value(ws, i).dist;
            if (!far_push(&far, nearest[v], v)) {
                st = geob_fail(GEOB_ENOMEM, "sample: no memory for the farthest-vertex heap");
                goto done;
            }
        }
        if (k + 1 == n_samples)
            break;
        /* next: a usable vertex of an unreached component, else the farthest one */
        while (next_unreached < n &&
               (isfinite(nearest[next_unreached]) || !is_usable(mesh, next_unreached)))
            next_unreached++;
        if (next_unreached < n) {
            chosen = (geob_id)next_unreached;
        } else {
            while (far.n && far.e[0].dist != nearest[far.e[0].v])
                far_pop(&far); /* stale: that vertex came nearer to a later sample */
            chosen = far.e[0].v;
            far_pop(&far);
        }
        if (geob_pacer_offer(&pacer, GEOB_STAGE_SAMPLE, (double)(k + 1) / (double)n_samples)) {
            st = geob_fail(GEOB_ECANCELED, "sample: canceled after %zu of %zu samples", k + 1,
                           n_samples);
            goto done;
        }
    }
done:
    geob_free(far.e);
    geob_free(nearest);
    geob_fmm_workspace_free(ws);
    return st;
}
