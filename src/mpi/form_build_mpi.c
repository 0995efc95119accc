/*
 * geob_form_build_mpi (geobound_mpi.h): a canonical form built by the ranks of an MPI
 * job together, the same form as geob_form_build() makes, bit for bit.
 *
 * The geodesic stage is the build (98 % of it at 3,707 samples, docs/performance.md),
 * and its rows are independent once planned: each row is fixed by its sample and the
 * rows' order, whatever computes it (dissim.c). So every rank runs what plans the rows
 * (sampling, the probes, the foci marched whole, the centres: dissim_create_share) and a
 * share of the rest, dealt by place in the order; rank 0 receives the others' rows and
 * nearest samples (dissim_knn_merge keeps the k nearest of all, by the heaps' total
 * order), puts the store together, and runs classical MDS and the least squares. The
 * vertices are then placed by every rank, a range each (form_embed_vertex_range), and
 * sent back.
 *
 * After every stage the ranks agree on a status (agree), so that a failure on one rank
 * ends the call on all of them at the same point, with no rank left waiting.
 * Communication: the rows, 16 n_samples^2 bytes in all (0.22 GB at 3,707 samples), the
 * nearest samples, 16 k bytes a vertex from each rank to rank 0 and back to all, and the
 * vertices' coordinates, 8 k_dim bytes a vertex.
 */
#include "geobound_mpi.h"

#include "form/form.h"

#include <limits.h>
#include <stdint.h>
#include <string.h>

/* A message's elements at most: MPI counts are ints. */
enum { MPI_CHUNK = 1 << 26 };

/* Every rank's status known to all: the first failing rank's status; its message stays
 * there, the others say which rank failed. */
static geob_status agree(geob_status st, MPI_Comm comm, int rank)
{
    int mine = st ? rank : INT_MAX, first;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
    if (first == INT_MAX)
        return GEOB_OK;
    int code = (int)st;
    MPI_Bcast(&code, 1, MPI_INT, first, comm);
    if (rank != first)
        return geob_fail((geob_status)code, "form (MPI): rank %d failed: %s", first,
                         geob_strerror((geob_status)code));
    return st;
}

/* n bytes to rank `to`, or from rank `from`, in chunks MPI can count. */
static void send_bytes(const void *data, size_t n, int to, MPI_Comm comm)
{
    const char *p = data;
    for (size_t done = 0; done < n; done += MPI_CHUNK)
        MPI_Send(p + done, (int)(n - done < MPI_CHUNK ? n - done : MPI_CHUNK), MPI_BYTE, to, 0,
                 comm);
}

static void recv_bytes(void *data, size_t n, int from, MPI_Comm comm)
{
    char *p = data;
    for (size_t done = 0; done < n; done += MPI_CHUNK)
        MPI_Recv(p + done, (int)(n - done < MPI_CHUNK ? n - done : MPI_CHUNK), MPI_BYTE, from, 0,
                 comm, MPI_STATUS_IGNORE);
}

static void bcast_bytes(void *data, size_t n, MPI_Comm comm)
{
    char *p = data;
    for (size_t done = 0; done < n; done += MPI_CHUNK)
        MPI_Bcast(p + done, (int)(n - done < MPI_CHUNK ? n - done : MPI_CHUNK), MPI_BYTE, 0, comm);
}

/* GEOB_EMISMATCH unless every rank has the same mesh and the same options. */
static geob_status check_same(const geob_mesh *mesh, const geob_form_options *o, MPI_Comm comm)
{
    uint64_t h = FORM_FNV_OFFSET;
    size_t nv = geob_mesh_n_verts(mesh), nf = geob_mesh_n_faces(mesh);
    h = form_fnv1a(h, &nv, sizeof nv);
    h = form_fnv1a(h, &nf, sizeof nf);
    h = form_fnv1a(h, geob_mesh_coords(mesh), 3 * nv * sizeof(double));
    h = form_fnv1a(h, geob_mesh_faces(mesh), 3 * nf * sizeof(geob_id));
    /* the options that make the form (not progress, not the memory limit) */
    const struct {
        const void *at;
        size_t size;
    } fields[] = {{&o->n_samples, sizeof o->n_samples}, {&o->dim, sizeof o->dim},
                  {&o->solver, sizeof o->solver},       {&o->rel_tol, sizeof o->rel_tol},
                  {&o->grad_tol, sizeof o->grad_tol},   {&o->max_iter, sizeof o->max_iter},
                  {&o->seed, sizeof o->seed},           {&o->fill, sizeof o->fill},
                  {&o->geodesics, sizeof o->geodesics}};
    for (size_t f = 0; f < sizeof fields / sizeof *fields; f++)
        h = form_fnv1a(h, fields[f].at, fields[f].size);
    unsigned long long mine = h, low, high;
    MPI_Allreduce(&mine, &low, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm);
    MPI_Allreduce(&mine, &high, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, comm);
    if (low != high)
        return geob_fail(GEOB_EMISMATCH, "form (MPI): the ranks were given different meshes or "
                                         "options (every rank must build the same form)");
    return GEOB_OK;
}

/* The rows the other ranks computed, and their nearest samples, into rank 0's rows;
 * rank 0 only receives, the others only send. */
static geob_status gather_rows(dissim_rows *rows, const dissim_share *share, MPI_Comm comm)
{
    size_t n = rows->d->n, k = (size_t)rows->knn.k, nv = rows->knn.n_verts;
    uint8_t *count = NULL;
    dissim_neighbor *nb = NULL;
    geob_status st = GEOB_OK;
    if (share->part == 0 && share->n_parts > 1 &&
        (!(count = geob_alloc_array(nv + 1, 1)) ||
         !(nb = geob_alloc_array(nv * k + 1, sizeof *nb))))
        st = geob_fail(GEOB_ENOMEM, "form (MPI): no memory for the other ranks' nearest samples");
    /* known to all before any row is sent, so that no rank waits on a message */
    if ((st = agree(st, comm, share->part)))
        goto done;
    for (int r = 1; r < share->n_parts; r++) {
        if (share->part != 0 && share->part != r)
            continue;
        for (size_t p = rows->n_shared; p < n; p++) {
            if (dissim_row_part(rows, share, p) != r)
                continue;
            size_t s = rows->order[p];
            double *delta = rows->d->delta + s * n, *weight = rows->d->weight + s * n;
            if (share->part == 0) {
                recv_bytes(delta, n * sizeof *delta, r, comm);
                recv_bytes(weight, n * sizeof *weight, r, comm);
            } else {
                send_bytes(delta, n * sizeof *delta, 0, comm);
                send_bytes(weight, n * sizeof *weight, 0, comm);
            }
        }
        if (share->part != 0) {
            send_bytes(rows->knn.count, nv, 0, comm);
            send_bytes(rows->knn.nb, nv * k * sizeof *rows->knn.nb, 0, comm);
            continue;
        }
        recv_bytes(count, nv, r, comm);
        recv_bytes(nb, nv * k * sizeof *nb, r, comm);
        if (!st)
            st = dissim_knn_merge(rows, count, nb);
    }
done:
    geob_free(count);
    geob_free(nb);
    return st;
}

/* The vertices [first, end) of rank r's share of nv. */
static void vertex_range(size_t nv, int r, int n_ranks, size_t *first, size_t *end)
{
    *first = nv * (size_t)r / (size_t)n_ranks;
    *end = nv * (size_t)(r + 1) / (size_t)n_ranks;
}

/* Rank 0's samples' coordinates and merged nearest samples to every rank; every rank's
 * vertices placed, and sent to rank 0. */
static geob_status place_vertices(geob_form *form, dissim_knn *knn, const geob_form_options *o,
                                  int rank, int n_ranks, MPI_Comm comm)
{
    size_t nv = form->mesh->n_verts, k = (size_t)form->dim;
    bcast_bytes(form->coords, form->n_samples * k * sizeof *form->coords, comm);
    bcast_bytes(knn->count, nv, comm);
    bcast_bytes(knn->nb, nv * (size_t)knn->k * sizeof *knn->nb, comm);
    size_t first, end;
    vertex_range(nv, rank, n_ranks, &first, &end);
    geob_status st =
        agree(form_embed_vertex_range(form, knn, first, end, o->n_threads), comm, rank);
    if (st)
        return st;
    for (int r = 1; r < n_ranks; r++) {
        vertex_range(nv, r, n_ranks, &first, &end);
        double *x = form->vertex_coords + first * k;
        if (rank == 0)
            recv_bytes(x, (end - first) * k * sizeof *x, r, comm);
        else if (rank == r)
            send_bytes(x, (end - first) * k * sizeof *x, 0, comm);
    }
    return GEOB_OK;
}

geob_status geob_form_build_mpi(const geob_mesh *mesh, const geob_form_options *options,
                                MPI_Comm comm, geob_form **out)
{
    int rank, n_ranks;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &n_ranks);
    geob_form_options o;
    geob_form *form = NULL;
    dissim_rows rows = {0};
    geob_dissim *dissim = NULL;
    dissim_knn knn = {0};
    if (out)
        *out = NULL;
    geob_status st = out ? form_take_options(mesh, options, &o)
                         : geob_fail(GEOB_EINVAL, "geob_form_build_mpi: form (the output) is "
                                                  "NULL");
    if ((st = agree(st, comm, rank)) || (st = check_same(mesh, &o, comm)))
        return st;
    geob_blas_bound blas; /* n_threads bounds OpenBLAS too, on every rank */
    geob_blas_enter(&blas, o.n_threads);
    /* the fill is rank 0's alone: the samples and the store are of the scan */
    if ((st = agree(form_build_begin(mesh, &o, rank == 0, &form), comm, rank)))
        goto done;
    if (form->n_samples) {
        geob_fmm_options fo = form_fmm_options(&o);
        dissim_share share = {rank, n_ranks};
        if ((st = agree(dissim_create_share(mesh, form->samples, form->n_samples, &fo, o.geodesics,
                                            o.memory_limit, FORM_VERTEX_ANCHORS, &share, &rows),
                        comm, rank)) ||
            (st = agree(gather_rows(&rows, &share, comm), comm, rank)))
            goto done;
        if (rank == 0) {
            dissim_rows_finish(&rows, &dissim, &knn);
            st = form_build_embed(form, &o, dissim);
        } else {
            /* the others' nearest samples come from rank 0: the heaps' shape only */
            knn = rows.knn;
            rows.knn = (dissim_knn){0};
        }
        if ((st = agree(st, comm, rank)) ||
            (st = place_vertices(form, &knn, &o, rank, n_ranks, comm)))
            goto done;
    }
    if (rank == 0) {
        form_build_end(form, &o);
        *out = form;
        form = NULL;
    }
done:
    dissim_rows_release(&rows);
    return form_build_close(st, &knn, dissim, form, &blas);
}
