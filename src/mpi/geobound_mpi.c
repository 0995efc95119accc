/*
 * geobound_mpi: geobound across the ranks of an MPI job (mpirun, srun).
 *
 *   mpirun -np R geobound_mpi batch MANIFEST -o DIR [the options of geobound batch]
 *   mpirun -np R geobound_mpi build MESH -o FORM [the options of geobound build]
 *
 * build: one form built by all ranks together (geob_form_build_mpi), saved by rank 0:
 * the file geobound build writes with the same options, byte for byte.
 *
 * Rank 0 deals the scans out one at a time, largest mesh file first (so that one big
 * scan does not finish last), to every rank that asks, itself included: its own scans
 * run in child processes (cmd_batch.c), so between them it answers the others. Each
 * rank runs a scan as geobound batch does, with its own --threads, and writes the
 * scan's folder of the shared DIR itself; rank 0 gathers the rows and writes
 * summary.tsv after each. So the outputs are those of the one-process batch with the
 * same options, byte for byte, and a rerun resumes as it does. A scan that fails is a
 * row; the batch goes on.
 *
 * Messages: a worker sends WORK_DONE {job, its row} (job -1 first, asking for work);
 * rank 0 answers WORK with the next job, or -1: no more.
 */
#include "batch.h"
#include "geobound_mpi.h"

#include <mpi.h>

#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

enum { TAG_WORK_DONE = 1, TAG_WORK = 2 };

/* A worker's report: the job it did (-1: none yet) and its row. */
typedef struct work_done {
    long job;
    batch_result row;
} work_done;

/* The scans in the order they are dealt: largest mesh file first, then the manifest's
 * order. */
typedef struct deal_key {
    long long size;
    size_t index;
} deal_key;

static int larger_first(const void *a, const void *b)
{
    const deal_key *x = a, *y = b;
    if (x->size != y->size)
        return x->size > y->size ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

static size_t *deal_order(const batch_scan *scans, size_t n)
{
    deal_key *keys = malloc((n + 1) * sizeof *keys);
    size_t *order = malloc((n + 1) * sizeof *order);
    if (!keys || !order) {
        free(keys);
        free(order);
        return NULL;
    }
    for (size_t k = 0; k < n; k++) {
        struct stat sb;
        keys[k] = (deal_key){stat(scans[k].mesh, &sb) == 0 ? (long long)sb.st_size : 0, k};
    }
    qsort(keys, n, sizeof *keys, larger_first);
    for (size_t k = 0; k < n; k++)
        order[k] = keys[k].index;
    free(keys);
    return order;
}

/* What rank 0 keeps of the batch as rows come in. */
typedef struct tally {
    const batch_args *a;
    const batch_scan *scans;
    batch_result *rows;
    size_t n_scans, n_done, n_failed, n_run;
    double run_seconds;
    int n_ranks;
    bool summary_failed;
} tally;

/* A final row in its place; the note and the summary. */
static void take_row(tally *t, size_t k, const batch_result *row)
{
    t->rows[k] = *row;
    t->n_done++;
    t->n_failed += row->status == SCAN_FAILED;
    if (row->status == SCAN_OK) {
        t->n_run++;
        t->run_seconds += row->seconds;
    }
    double left = (double)(t->n_scans - t->n_done) / (double)t->n_ranks;
    batch_note(t->n_done, t->n_scans, &t->scans[k], row,
               t->n_run ? t->run_seconds / (double)t->n_run * left : 0);
    if (!batch_write_summary(t->a->dir, t->scans, t->rows, t->n_scans))
        t->summary_failed = true;
}

/* Rank 0: deals the scans and runs its own share, until every rank has been told to
 * stop. */
static void deal(tally *t, const size_t *order, MPI_Comm comm)
{
    size_t next = 0, mine = 0;
    int n_working = t->n_ranks - 1;
    bool running = false;
    batch_run run;
    batch_result row;
    while (running || n_working > 0 || (next < t->n_scans && !t->summary_failed)) {
        bool busy = false;
        if (!running && next < t->n_scans && !t->summary_failed && !batch_signal_arrived()) {
            mine = order[next++];
            if (batch_start(t->a, &t->scans[mine], &run, &row))
                running = true;
            else
                take_row(t, mine, &row);
            busy = true;
        }
        if (running && batch_finish(t->a, &t->scans[mine], &run, &row, false)) {
            running = false;
            if (batch_signal_arrived())
                return; /* the scan ended by it: the caller raises it */
            take_row(t, mine, &row);
            busy = true;
        }
        int ready = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_WORK_DONE, comm, &ready, &status);
        if (ready) {
            work_done done;
            MPI_Recv(&done, (int)sizeof done, MPI_BYTE, status.MPI_SOURCE, TAG_WORK_DONE, comm,
                     MPI_STATUS_IGNORE);
            if (done.job >= 0)
                take_row(t, (size_t)done.job, &done.row);
            long job = next < t->n_scans && !t->summary_failed && !batch_signal_arrived()
                           ? (long)order[next++]
                           : -1;
            MPI_Send(&job, 1, MPI_LONG, status.MPI_SOURCE, TAG_WORK, comm);
            n_working -= job < 0;
            busy = true;
        }
        if (!busy) {
            struct timespec pause = {0, 2000000}; /* 2 ms: a scan takes seconds */
            nanosleep(&pause, NULL);
        }
    }
}

/* Every other rank: asks for a job, runs it, sends its row back, until told to stop. */
static void work(const batch_args *a, const batch_scan *scans, int rank, MPI_Comm comm)
{
    work_done done = {.job = -1};
    for (;;) {
        MPI_Send(&done, (int)sizeof done, MPI_BYTE, 0, TAG_WORK_DONE, comm);
        long job;
        MPI_Recv(&job, 1, MPI_LONG, 0, TAG_WORK, comm, MPI_STATUS_IGNORE);
        if (job < 0)
            return;
        batch_run run;
        done.job = job;
        if (batch_start(a, &scans[job], &run, &done.row))
            batch_finish(a, &scans[job], &run, &done.row, true);
        done.row.rank = rank;
        if (batch_signal_arrived())
            return;
    }
}

static int mpi_batch(int argc, char **argv, MPI_Comm comm)
{
    int rank, n_ranks;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &n_ranks);
    batch_args a;
    batch_scan *scans = NULL;
    size_t n_scans = 0;
    /* rank 0 reads and says what is wrong; the others follow once it is right */
    int ready = rank == 0 ? batch_setup(argc, argv, &a, &scans, &n_scans) : 0;
    MPI_Bcast(&ready, 1, MPI_INT, 0, comm);
    if (rank != 0 && ready < 0)
        ready = batch_setup(argc, argv, &a, &scans, &n_scans);
    int ok = ready < 0, all_ok;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, comm);
    if (!all_ok) {
        batch_free(scans, n_scans);
        return ready >= 0 ? ready : BATCH_ERROR;
    }
    int code = CLI_OK;
    if (rank == 0) {
        size_t *order = deal_order(scans, n_scans);
        batch_result *rows = calloc(n_scans + 1, sizeof *rows);
        if (!order || !rows) {
            cli_error(CLI_FAILED, "batch: no memory for %zu scans", n_scans);
            MPI_Abort(comm, BATCH_ERROR);
        }
        tally t = {.a = &a, .scans = scans, .rows = rows, .n_scans = n_scans, .n_ranks = n_ranks};
        double t0 = MPI_Wtime();
        deal(&t, order, comm);
        if (batch_signal_arrived())
            raise(batch_signal_arrived());
        if (t.summary_failed) {
            code = BATCH_ERROR;
        } else {
            cli_note("%s: %zu scans on %d ranks, %zu failed, %.1f s; %s/summary.tsv\n", a.manifest,
                     n_scans, n_ranks, t.n_failed, MPI_Wtime() - t0, a.dir);
            code = batch_exit_status(t.n_failed);
        }
        free(order);
        free(rows);
    } else {
        work(&a, scans, rank, comm);
        if (batch_signal_arrived())
            raise(batch_signal_arrived());
    }
    batch_free(scans, n_scans);
    MPI_Bcast(&code, 1, MPI_INT, 0, comm);
    return code;
}

/* Every rank reads the mesh and builds its share; rank 0 saves the form. */
static int mpi_build(int argc, char **argv, MPI_Comm comm)
{
    int rank, n_ranks;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &n_ranks);
    build_args a;
    int parsed = cli_parse_build(argc, argv, &a), code = CLI_FAILED;
    if (parsed >= 0)
        return parsed;
    const char *out_path = cli_output_path(a.out_arg), *mesh_path = cli_output_path(a.embedded_arg);
    geob_mesh *mesh = NULL;
    geob_form *form = NULL;
    int ok = rank != 0 ||
             (cli_check_output(out_path, "build") && cli_check_output(mesh_path, "build")),
        all_ok;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, comm);
    if (!all_ok)
        return CLI_FAILED;
    ok = (mesh = cli_read_mesh(a.path, a.allow_nonmanifold, "build")) != NULL;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, comm);
    if (!all_ok)
        goto done;
    cli_progress bar;
    cli_progress_init(&bar);
    if (rank == 0) {
        a.fo.progress = cli_progress_report;
        a.fo.progress_user = &bar;
        cli_note("%s: %zu vertices; building a form of %zu samples in R^%d on %d ranks\n", a.path,
                 geob_mesh_n_verts(mesh), a.fo.n_samples, a.fo.dim, n_ranks);
    } else {
        a.fo.progress = cli_stop_requested; /* a signal still stops the build here */
    }
    geob_status st = geob_form_build_mpi(mesh, &a.fo, comm, &form);
    if (rank == 0)
        cli_progress_end(&bar);
    if (st) {
        if (rank == 0 || !strstr(geob_errmsg(), "failed: "))
            cli_fail_status(st, "build");
        goto done;
    }
    if (rank == 0) {
        if (!cli_save_form(form, out_path, mesh_path))
            goto done;
        geob_stress_report r;
        geob_stress_report_init(&r);
        geob_form_report(form, &r);
        if (geob_form_fill(form))
            cli_report_fill(a.path, geob_form_fill(form), -1);
        cli_note("%s: %zu samples in R^%d, normalised stress %.6g, %.2f s on %d ranks\n",
                 cli_output_name(a.out_arg), geob_form_n_samples(form), geob_form_dim(form),
                 r.normalized_stress, cli_seconds() - bar.t0, n_ranks);
    }
    code = CLI_OK;
done:
    MPI_Bcast(&code, 1, MPI_INT, 0, comm);
    geob_form_free(form);
    geob_mesh_free(mesh);
    return code;
}

static void usage(FILE *f)
{
    fprintf(f,
            "geobound_mpi %s: geobound's batch across the ranks of an MPI job\n"
            "\n"
            "usage:\n"
            "  mpirun -np R geobound_mpi batch MANIFEST -o DIR [OPTIONS]\n"
            "      the scans of MANIFEST dealt out to the ranks, largest first; the\n"
            "      outputs, summary and exit status of `geobound batch` (its options:\n"
            "      geobound help batch)\n"
            "  mpirun -np R geobound_mpi build MESH -o FORM [OPTIONS]\n"
            "      one form built by all ranks together: the file `geobound build`\n"
            "      writes with the same options (geobound help build)\n"
            "docs/distributed.md\n",
            geob_version_string());
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    cli_install_signals();
    int code;
    if (argc >= 2 && !strcmp(argv[1], "batch")) {
        code = mpi_batch(argc - 1, argv + 1, MPI_COMM_WORLD);
    } else if (argc >= 2 && !strcmp(argv[1], "build")) {
        code = mpi_build(argc - 1, argv + 1, MPI_COMM_WORLD);
    } else {
        int rank;
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        bool help = argc >= 2 && (!strcmp(argv[1], "help") || !strcmp(argv[1], "--help") ||
                                  !strcmp(argv[1], "-h"));
        if (rank == 0)
            usage(help ? stdout : stderr);
        code = help ? CLI_OK : BATCH_ERROR;
    }
    MPI_Finalize();
    return code;
}
