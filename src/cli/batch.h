/*
 * The batch of scans (cmd_batch.c): its manifest, its options, and a scan run in a
 * child process, started and finished apart so that a driver can deal scans out while
 * its own runs (geobound batch one after another; geobound_mpi across ranks).
 */
#ifndef GEOB_CLI_BATCH_H
#define GEOB_CLI_BATCH_H

#include "cli.h"

#include <sys/types.h>

/* Exit statuses of a batch: the number of failed scans up to 100, then these. */
enum { BATCH_ERROR = 255, BATCH_MANY_FAILED = 101 };
/* A scan's name is at most BATCH_NAME bytes, so that NAME.form fits BATCH_FILE_NAME. */
enum { BATCH_NAME = 200, BATCH_FILE_NAME = BATCH_NAME + 16 };

/* One line of the manifest. */
typedef struct batch_scan {
    size_t line;
    char *name, *mesh, *pairs, *sources; /* sources: "0,15,200" as written, or NULL */
} batch_scan;

/* What the batch was asked, once for all scans. */
typedef struct batch_args {
    const char *manifest, *dir;
    geob_form_options fo;
    geob_query_options qo;
    bool allow_nonmanifold;
    size_t memory_limit;
} batch_args;

typedef enum { SCAN_OK, SCAN_FAILED, SCAN_SKIPPED } scan_status;

/* A scan's row of the summary; plain data, sent between ranks as bytes. */
typedef struct batch_result {
    scan_status status;
    int done; /* the row is final */
    int rank; /* where it ran */
    char reason[512];
    size_t n_verts, n_loops, n_filled, n_samples;
    double stress, seconds, peak_mib;
} batch_result;

/* The outputs of a scan: NAME.form, fill.tsv, answers.tsv with pairs, field-V.ply a
 * source. */
typedef struct scan_outputs {
    size_t n;
    char file[64][BATCH_FILE_NAME];
} scan_outputs;

/* A scan started: its child, and what its record will hold. */
typedef struct batch_run {
    pid_t pid;   /* 0: nothing running */
    int channel; /* the child's result comes through it */
    double t0;
    scan_outputs outs;
    char inputs[8192];
} batch_run;

/* The options and the manifest of `cmd` (argv[0]), DIR made: -1 when ready, else the
 * exit status (help, or BATCH_ERROR after saying why). */
int batch_setup(int argc, char **argv, batch_args *a, batch_scan **scans, size_t *n_scans);
void batch_free(batch_scan *scans, size_t n);
/* Starts scan s: false when its row is final already (skipped, done before; or failed:
 * a bad source, its folder), true with its child running in *run. */
bool batch_start(const batch_args *a, const batch_scan *s, batch_run *run, batch_result *r);
/* Whether the child of *run has ended (wait: until it has); then *r is final, its
 * record written. */
bool batch_finish(const batch_args *a, const batch_scan *s, batch_run *run, batch_result *r,
                  bool wait);
/* SIGINT or SIGTERM arrived while a scan ran (the scan has ended by it): 0 if none. The
 * caller writes what it must, then raise()s it. */
int batch_signal_arrived(void);
/* DIR/summary.tsv: the final rows, in the manifest's order, written whole. */
bool batch_write_summary(const char *dir, const batch_scan *scans, const batch_result *results,
                         size_t n_scans);
/* "[k/N] NAME: status: reason (S s); about E s" on stderr. */
void batch_note(size_t n_done, size_t n_scans, const batch_scan *s, const batch_result *r,
                double eta);
/* 0, the number of failed scans up to 100, or BATCH_MANY_FAILED. */
int batch_exit_status(size_t n_failed);

#endif
