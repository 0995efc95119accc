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
geob_status dissim_create_with_knn(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                   const geob_fmm_options *options, geob_geodesics geodesics,
                                   size_t memory_limit, int k, geob_dissim **dissim,
                                   dissim_knn *knn);
void dissim_knn_release(dissim_knn *knn);

/* The store's rows shared among processes (geob_form_build_mpi): every part computes
 * the rows that plan the others (the probes, the foci marched whole, the centres) and,
 * of the rest, the positions p of the rows' order with p % n_parts == part. Each row
 * is fixed by its sample and the order, so the rows put together are those of one
 * process, bit for bit. */
typedef struct dissim_share {
    int part, n_parts;
} dissim_share;
/* One part's rows, before they are put together. */
typedef struct dissim_rows {
    geob_dissim *d;  /* n by n: the rows this part computed (row s: sample s's march),
                        the others unwritten; unsymmetrised */
    dissim_knn knn;  /* the nearest samples from this part's rows, unsorted heaps */
    size_t *order;   /* n: position -> sample */
    size_t n_shared; /* positions below it: every part's */
} dissim_rows;
/* dissim_create_with_knn()'s rows of one part, in *rows (release it). */
geob_status dissim_create_share(const geob_mesh *mesh, const geob_id *samples, size_t n_samples,
                                const geob_fmm_options *options, geob_geodesics geodesics,
                                size_t memory_limit, int k, const dissim_share *share,
                                dissim_rows *rows);
/* The part that computed the row at position p, -1 for the shared ones. */
int dissim_row_part(const dissim_rows *rows, const dissim_share *share, size_t p);
/* Another part's nearest samples (count: n_verts; nb: n_verts by k) into rows' heaps,
 * but for the shared rows' entries, which rows has already. GEOB_ENOMEM. */
geob_status dissim_knn_merge(dissim_rows *rows, const uint8_t *count, const dissim_neighbor *nb);
/* With every part's rows in rows->d and merged: the store and the nearest samples, as
 * dissim_create_with_knn() gives them; rows keeps only its order. */
void dissim_rows_finish(dissim_rows *rows, geob_dissim **d, dissim_knn *knn);
void dissim_rows_release(dissim_rows *rows);

#endif
