/*
 * The canonical form's insides, and out-of-sample insertion, for the query stage
 * after it. Private to the library.
 */
#ifndef GEOB_FORM_H
#define GEOB_FORM_H

#include "dissim/dissim.h"

enum { FORM_MAX_DIM = 16 };

/* Every vertex is embedded at build time against this many of its nearest samples. */
#define FORM_VERTEX_ANCHORS 24

struct geob_form {
    geob_mesh *mesh; /* the form's own copy */
    size_t n_samples;
    int dim;
    geob_id *samples;          /* n_samples */
    double *coords;            /* n_samples by dim */
    double *vertex_coords;     /* n_verts by dim: every vertex inserted; NAN where unused;
                                  NULL without an embedding (n_samples = 0) */
    geob_form_options options; /* as used; progress cleared */
    geob_stress_report report;
    mesh_rim_table rim; /* derived from the mesh, for the rim lower bound */
    geob_fill *fill;    /* the mesh with its holes filled, or NULL (options.fill = 0) */
};

/* What Gower's add-a-point formula needs of the samples' coordinates. */
typedef struct form_gower {
    int k;
    bool usable; /* false: samples span fewer than k dims */
    double mean[FORM_MAX_DIM];
    double mean_norm2;                            /* mean squared norm of centred coordinates */
    double gram_inv[FORM_MAX_DIM * FORM_MAX_DIM]; /* inverse of the centred Gram matrix */
} form_gower;

geob_status form_gower_prepare(const double *coords, size_t n, int k, form_gower *g);

/* Insert one point with geodesics delta and weights weight (n_samples each; w = 0 or
 * delta infinite: not an anchor) to the samples: x (dim) from the better of Gower's
 * start (if gower is not NULL) and the nearest sample; returns its stress (NAN with x
 * NAN when no sample is reachable). scratch: 2 dim doubles. No allocation. */
double form_insert_point(const geob_form *form, const form_gower *gower, const double *delta,
                         const double *weight, double *scratch, double *x);

/* 64-bit FNV-1a of n bytes, continued from `h` (FORM_FNV_OFFSET starts it): the form
 * file's checksum, and the shared build's check that its ranks agree. */
#define FORM_FNV_OFFSET 0xcbf29ce484222325ull
uint64_t form_fnv1a(uint64_t h, const void *data, size_t n);
/* The checksum a form file of `size` bytes should carry at bytes 24..31 (0 if it is
 * shorter than a header): for the fuzz target, which repairs it to reach the decoder. */
uint64_t form_file_checksum(const void *data, size_t size);

/* form->vertex_coords from every vertex's nearest samples. */
geob_status form_embed_vertices(geob_form *form, const dissim_knn *knn, int n_threads);
/* The same for vertices first .. end - 1 only, into form->vertex_coords (made by the
 * first call, the samples' rows written; the other vertices' rows left as they are):
 * the vertices are independent, so the parts of a shared build put together give
 * form_embed_vertices()'s coordinates bit for bit. */
geob_status form_embed_vertex_range(geob_form *form, const dissim_knn *knn, size_t first,
                                    size_t end, int n_threads);

/* geob_form_build() in stages, for a build shared among processes (geob_form_build_mpi):
 * the options taken and checked (the sample count against the mesh too); the form
 * begun from them: the mesh copied, its rim table, the fill (with_fill), the samples
 * (*form: free it on failure too); the samples embedded from the store (classical MDS,
 * least squares); the options recorded. Each reports its stages' progress. */
geob_status form_take_options(const geob_mesh *mesh, const geob_form_options *options,
                              geob_form_options *o);
geob_status form_build_begin(const geob_mesh *mesh, const geob_form_options *o, bool with_fill,
                             geob_form **form);
geob_status form_build_embed(geob_form *form, const geob_form_options *o,
                             const geob_dissim *dissim);
void form_build_end(geob_form *form, const geob_form_options *o);
/* What a build holds, let go at its end, done or failed: the nearest samples, the store,
 * the form (NULL once the caller has it), OpenBLAS's bound; a failure's message says it
 * was the build's. Returns st. */
geob_status form_build_close(geob_status st, dissim_knn *knn, geob_dissim *dissim, geob_form *form,
                             geob_blas_bound *blas);
/* The bytes a build plans to hold besides the caller's mesh (SIZE_MAX past size_t). */
size_t form_planned_bytes(const geob_mesh *mesh, const geob_form_options *o);
/* The fast-marching options of a build's sampling and store. */
geob_fmm_options form_fmm_options(const geob_form_options *o);

#endif
