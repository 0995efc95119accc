/*
 * geobound_mpi.h: geobound across the ranks of an MPI job (libgeobound_mpi).
 *
 * libgeobound_mpi is libgeobound with these calls added: a program that uses MPI links
 * it instead of libgeobound (libgeobound_mpi.a, with the static library's dependencies
 * and MPI's: mpicc prog.c -lgeobound_mpi ...; in geobound's own build tree the CMake
 * target geobound::geobound_mpi), and includes this header besides geobound.h.
 * libgeobound itself never links MPI.
 * docs/distributed.md says how the work is split and what it costs.
 */
#ifndef GEOBOUND_MPI_H
#define GEOBOUND_MPI_H

#include <mpi.h>

#include "geobound.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * geob_form_build() shared among the ranks of `comm`: every rank calls it with the
 * same mesh and options. Every rank samples the mesh (farthest point sampling is
 * deterministic) and marches the rows of the dissimilarity store that plan the others
 * (the probes, the foci, the centres); the other rows are dealt out by their place in
 * the rows' order, one rank in turn, and sent with their nearest samples to rank 0.
 * Rank 0 puts the store together, runs classical MDS and least squares, and sends the
 * samples' coordinates to the others; every rank places a share of the vertices, sent
 * back to rank 0. Rank 0's form is the one geob_form_build() makes with the same
 * options, byte for byte once saved (options->n_threads included: it fixes the least
 * squares' partial sums); the other ranks get *form NULL.
 *
 * @param[in]  mesh     The same mesh on every rank; copied into rank 0's form.
 * @param[in]  options  The same on every rank; NULL for defaults. Progress is
 *                      reported on rank 0.
 * @param[in]  comm     The ranks that build it, all of them calling.
 * @param[out] form     Rank 0: the form, NULL on failure; other ranks: NULL.
 * @return on every rank the same status: GEOB_OK, or the first failure of any rank (its
 *         message on the rank that failed; "rank R failed" on the others); the
 *         statuses of geob_form_build(); GEOB_EMISMATCH if the ranks' meshes or
 *         options differ.
 * Thread safety: as MPI allows (MPI_THREAD_FUNNELED is enough: only the calling
 * thread calls MPI). Each rank runs options->n_threads threads.
 */
GEOB_API geob_status geob_form_build_mpi(const geob_mesh *mesh, const geob_form_options *options,
                                         MPI_Comm comm, geob_form **form);

#ifdef __cplusplus
}
#endif

#endif /* GEOBOUND_MPI_H */
