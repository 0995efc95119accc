/*
 * The dissimilarity store's insides, and the nearest samples of every vertex that the
 * same marches give, for embedding all vertices of a form. Private to the library.
 */
#ifndef GEOB_DISSIM_H
#define GEOB_DISSIM_H

#include "fmm/fmm.h"

struct geob_dissim {
    size_t n;
    double *delta; /* n by n */
    double *weight;
};

/* One of a vertex's nearest samples: the geodesic to it and the path's weight. */
typedef struct dissim_neighbor {
    double delta;
    float weight;
    uint32_t sample; /* index into the samples */
} dissim_neighbor;

/* For every vertex, its k nearest samples (fewer where its component has fewer),
 * nearest first. */
typedef struct dissim_knn {
    size_t n_verts;
    int k;
    dissim_neighbor *nb; /* n_verts by k */
    uint8_t *count;      /* n_verts: how many of the k are filled */
} dissim_knn;

/* The margins of fast marching's corridors (dissim.c): relative, and in mean edge
 * lengths. */
typedef struct dissim_margin {
    double slack, edges;
} dissim_margin;
extern const dissim_margin dissim_default_margin; /* 0.01 and 1.5 */

/* geob_dissim_create() (no memory limit) with other margins: for the test that makes
 * them too small, so that marches miss targets and march again without a corridor. */
geob_status dissim_create_with_margin(const geob_mesh *mesh, const geob_id *samples,
                                      size_t n_samples, const geob_fmm_options *options,
                                      const dissim_margin *margin, geob_dissim **dissim);

/* geob_dissim_create(), with each march run on far enough that it also gives every
 * vertex its k (1..255) nearest samples. The memory limit covers both.
 * geodesics: GEOB_GEODESICS_FMM (fast marching, options as given) or
 * GEOB_GEODESICS_EXACT (exact runs, exact.h: n_threads and progress of options used;
 * delta and w from the exact paths, w = 1 - m_h / m; every vertex's counts traced,
 * 2-4 times a run); else GEOB_EINVAL, named. */
geob_status dissim_create_with_knn(const geob_mesh *mesh, const geob_id *samples,
                                   size_t n_samples, const geob_fmm_options *options,
                                   geob_geodesics geodesics, size_t memory_limit, int k,
                                   geob_dissim **dissim, dissim_knn *knn);
void dissim_knn_release(dissim_knn *knn);

#endif
