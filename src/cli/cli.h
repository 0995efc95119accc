/*
 * The geobound command: shared helpers of its subcommands. The command uses the
 * public API only (geobound.h), like any program built on the library.
 */
#ifndef GEOB_CLI_H
#define GEOB_CLI_H

#include "geobound.h"

#include <stdbool.h>
#include <stdio.h>

/* Exit statuses: 0 success, 1 failure of the work, 2 bad command line. */
enum { CLI_OK = 0, CLI_FAILED = 1, CLI_USAGE = 2 };

int cmd_info(int argc, char **argv);
int cmd_distance(int argc, char **argv);
int cmd_build(int argc, char **argv);
int cmd_pairs(int argc, char **argv);
int cmd_query(int argc, char **argv);
int cmd_field(int argc, char **argv);
int cmd_fill(int argc, char **argv);

/* "geobound: <what>: <library message>" on stderr; returns CLI_FAILED. */
int cli_fail_status(geob_status st, const char *what);
/* "geobound: <message>" on stderr; returns `code`. */
int cli_error(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parse a vertex id "123" (0-based) below `limit`; false with a message if bad. */
bool cli_parse_id(const char *text, size_t limit, const char *what, geob_id *out);
bool cli_parse_int(const char *text, long lo, long hi, const char *what, long *out);

/* "exact" or "fmm"; false with a message if neither. */
bool cli_parse_geodesics(const char *text, geob_geodesics *out);
/* The options every query command takes (--bounds, --estimate, --geodesics, --slack,
 * --threads) at argv[a]:
 * how many arguments it took (0: none of them, -1: a bad value, reported). */
int cli_parse_query_option(int argc, char **argv, int a, geob_query_options *qo);

/* Whether the file starts with a form file's magic (false if it cannot be read). */
bool cli_is_form_file(const char *path);
/* The model a query command answers on: a form file, or a mesh file whose holes are
 * filled here (a form without embedding). With mesh_path, a form is checked against
 * that mesh. NULL after printing why. */
geob_form *cli_load_model(const char *path, const char *mesh_path, const char *cmd);
/* "PATH: N of M rim loops filled (S s)", and each loop left open with its reason, on
 * stderr; seconds < 0: not said. */
void cli_report_fill(const char *path, const geob_fill *fill, double seconds);
/* Monotonic seconds. */
double cli_seconds(void);

/* Signals: SIGINT and SIGTERM kill the command at once, after removing its own
 * temporary, except inside a library call bracketed by cli_defer_signals() and
 * cli_undefer_signals(), where the signal waits for the call to return (a save: always;
 * other calls, whose progress callback is cli_stop_requested: until a second signal).
 * Nothing is left behind either way (see main.c). */
void cli_defer_signals(bool save);
void cli_undefer_signals(bool save);
/* A progress callback: non-zero once SIGINT or SIGTERM has arrived. */
int cli_stop_requested(void *user, const geob_progress *p);
/* The library's writers, with signals deferred while they run. */
geob_status cli_form_save(const geob_form *form, const char *path);
geob_status cli_write_ply(const geob_mesh *mesh, const char *path, const geob_ply_options *po);
geob_status cli_render_png(const geob_mesh *mesh, const uint8_t *rgb, const char *path,
                           const geob_render_options *ro);
/* Whether an output can be written, before the work: false after printing why; NULL
 * path: true. */
bool cli_check_output(const char *path, const char *cmd);

/* A size "500M", "2G" (powers of 1024; plain bytes without a unit); false with a
 * message if bad. */
bool cli_parse_size(const char *text, const char *what, size_t *out);
/* Whether n items of bytes_each, for `what`, fit the limit (0: half the physical memory,
 * as the library's default); false after printing the figure [GEOB_ELIMIT]. */
bool cli_memory_ok(size_t limit, size_t n, size_t bytes_each, const char *what, const char *cmd);

/* The command's own output files, through the library's writer (geob_output):
 * written beside the target as `.NAME.geobound-tmp.XXXXXX`, synced and renamed into
 * place when complete, so an interrupted run never leaves a half-written file where a
 * good one was; the temporary is removed on failure and on SIGINT and SIGTERM. */
typedef struct cli_output {
    geob_output *w;
} cli_output;

bool cli_output_open(cli_output *out, const char *path); /* false after printing why */
void cli_output_printf(cli_output *out, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
void cli_output_bytes(cli_output *out, const void *data, size_t n);
/* Sync, close and rename into place; false after printing why (temporary removed). */
bool cli_output_commit(cli_output *out);
void cli_output_abandon(cli_output *out);

/* The pairs file of `geobound pairs`, read a block at a time (pairs_read.c). */
typedef struct cli_pairs_reader {
    FILE *f;
    const char *path;  /* for messages */
    size_t n_verts;    /* ids must be below it */
    size_t line_no;    /* lines read so far */
    size_t n_pairs;    /* pairs read so far */
    bool seen_line;    /* a line other than blank or comment has been read */
    bool failed;
    char msg[512];     /* after a false return: "PATH: line L: what is wrong" */
} cli_pairs_reader;

void cli_pairs_reader_init(cli_pairs_reader *r, FILE *f, const char *path, size_t n_verts);
/* Up to max pairs into pairs (max by 2 ids); *n_out = 0 at the end of the file. False
 * with r->msg on a bad line or a read error. */
bool cli_pairs_read(cli_pairs_reader *r, geob_id *pairs, size_t max, size_t *n_out);

/* Print a JSON string literal. */
void cli_json_string(FILE *f, const char *s);

#endif
