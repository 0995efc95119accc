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

/* The model a query command answers on: a form file, or a mesh file whose holes are
 * filled here (a form without embedding). With mesh_path, a form is checked against
 * that mesh. NULL after printing why. */
geob_form *cli_load_model(const char *path, const char *mesh_path, const char *cmd);
/* "PATH: N of M rim loops filled (S s)", and each loop left open with its reason, on
 * stderr; seconds < 0: not said. */
void cli_report_fill(const char *path, const geob_fill *fill, double seconds);
/* Monotonic seconds. */
double cli_seconds(void);

/* Output files are written beside their target and renamed into place when complete,
 * so an interrupted run never leaves a half-written file where a good one was. */
typedef struct cli_output {
    FILE *file;
    char *path;
    char *tmp_path;
} cli_output;

bool cli_output_open(cli_output *out, const char *path);
/* Close and rename into place; false (and the temporary removed) on any error. */
bool cli_output_commit(cli_output *out);
void cli_output_abandon(cli_output *out);

/* Print a JSON string literal. */
void cli_json_string(FILE *f, const char *s);

#endif
