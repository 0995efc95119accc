/*
 * The geobound command: shared helpers of its subcommands. The command uses the
 * public API only (geobound.h), like any program built on the library.
 */
#ifndef GEOB_CLI_H
#define GEOB_CLI_H

#include "geobound.h"

#include <getopt.h>
#include <stdbool.h>
#include <stdio.h>

/* Exit statuses: 0 success, 1 failure of the work, 2 bad command line. */
enum { CLI_OK = 0, CLI_FAILED = 1, CLI_USAGE = 2 };

/* ---- the command line: getopt_long over each subcommand's arguments ----------
 * Options are `--opt value` or `--opt=value` (and unique prefixes, as getopt_long
 * allows); short ones keep their letter as id, long ones have ids above 255. */
enum cli_option_id {
    OPT_OUTPUT = 'o',
    OPT_QUIET = 'q',
    OPT_HELP = 'h',
    OPT_BOUNDS = 256,
    OPT_ESTIMATE,
    OPT_GEODESICS,
    OPT_SLACK,
    OPT_THREADS,
    OPT_MEMORY_LIMIT,
    OPT_ALLOW_NONMANIFOLD,
    OPT_SOURCE,
    OPT_TSV,
    OPT_PNG,
    OPT_UPDATE,
    OPT_NO_UNFOLD,
    OPT_SAMPLES,
    OPT_DIM,
    OPT_SOLVER,
    OPT_SEED,
    OPT_MAX_ITER,
    OPT_REL_TOL,
    OPT_NO_FILL,
    OPT_PAIRS,
    OPT_MESH,
    OPT_JSON,
    OPT_FORCE,
    OPT_REFUSE_CROSSING,
    OPT_EMBEDDED_MESH,
    OPT_FILLED,
    OPT_NO_FORM,
    OPT_VIEWS,
    OPT_SIZE,
};
/* What cli_next_option returns besides an option id. */
enum { CLI_OPT_END = -1, CLI_OPT_BAD = -2, CLI_OPT_HELP = -3 };

/* The options several commands share, in one table (main.c): each command's args name
 * those it takes, and cli_next_option reads and checks them one way into its cli_args.
 * --help, --quiet and --force are every command's. */
enum cli_shared_option {
    CLI_TAKES_OUTPUT = 1 << 0,       /* -o, --output FILE */
    CLI_TAKES_PNG = 1 << 1,          /* --png FILE */
    CLI_TAKES_PICTURE = 1 << 2,      /* --views N, --size PX */
    CLI_TAKES_SOURCE = 1 << 3,       /* --source V */
    CLI_TAKES_NONMANIFOLD = 1 << 4,  /* --allow-nonmanifold */
    CLI_TAKES_MEMORY_LIMIT = 1 << 5, /* --memory-limit SIZE */
    CLI_TAKES_QUERY = 1 << 6,        /* --bounds, --estimate, --geodesics, --slack,
                                      * --threads into *qo, and --allow-nonmanifold */
};
typedef struct cli_picture_size {
    int views, size; /* 0: the default (views, pixels a side) */
} cli_picture_size;
typedef struct cli_args {
    unsigned takes;                              /* the cli_shared_option flags */
    geob_query_options *qo;                      /* where CLI_TAKES_QUERY's go */
    const char *out_arg, *png_arg, *source_text; /* NULL: not given */
    bool allow_nonmanifold;
    size_t memory_limit; /* 0: not given (the default) */
    cli_picture_size picture;
} cli_args;

/* The next of a subcommand's own options (argv[0] is its name; `own` ends with a zero
 * entry, NULL: none), the shared ones it takes being read into *a: the option's id with
 * *value set, CLI_OPT_END (positional arguments are left in argv[optind..argc)),
 * CLI_OPT_HELP after printing the command's help on stdout, or CLI_OPT_BAD after saying
 * what is wrong (an unknown option, a missing or bad value). */
int cli_next_option(int argc, char **argv, const char *cmd, const struct option *own, cli_args *a,
                    const char **value);
/* The options of a command whose own option is one flag (`own`: its entry, then the
 * zero one): -1 once all are read, *given saying whether the flag was; else the exit
 * code of cli_options_stop (--help, a bad option). */
int cli_flag_options(int argc, char **argv, const char *cmd, const struct option *own, cli_args *a,
                     bool *given);
/* A command's exit code for an option its loop does not take: CLI_OK after --help,
 * CLI_USAGE after a bad one (already said) or one it does not handle (said). */
int cli_options_stop(int c, const char *cmd);
/* The command's one positional argument, or NULL after saying "WHAT is needed" or "one
 * NOUN at a time". */
const char *cli_one_input(int argc, char **argv, const char *cmd, const char *what,
                          const char *noun);
/* "geobound: CMD: <message>", the command's synopsis and where its help is, on
 * stderr; returns CLI_USAGE. */
int cli_usage(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A command's help (synopsis and options), or the global one for NULL; false if there
 * is no such command. */
bool cli_help(FILE *f, const char *cmd);

/* A summary line on stderr, unless --quiet (errors and warnings are printed even
 * then): data goes to files or stdout, never mixed with what the command says. */
void cli_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* An output argument as the writers take it: "-" is standard output (/dev/stdout,
 * which the library writes in place). */
const char *cli_output_path(const char *arg);
/* How an output is named in messages: its path, or "standard output". */
const char *cli_output_name(const char *arg);
/* Outputs of one command: at most one of them "-"; a binary one ("-" for PLY, PNG or
 * a form) not on a terminal. False after saying why. */
bool cli_outputs_ok(const char *cmd, const char *const *args, const bool *binary, size_t n);

/* The shared progress display of long library calls: on a terminal a bar redrawn in
 * place; elsewhere (a log, a pipe) one line per report, at most one per
 * CLI_PROGRESS_INTERVAL seconds per stage: each stage's start, and its end if it took
 * longer than that. Its
 * callback also stops the call once SIGINT or SIGTERM has arrived. */
typedef struct cli_progress {
    bool tty;
    bool drawn;           /* a bar is on the terminal's line */
    int stage;            /* the last stage reported, -1 before any */
    double t0;            /* when the command started */
    double last_line;     /* when the last line was printed (off a terminal) */
    double last_fraction; /* of the stage, at that line */
    int lines_in_stage;   /* lines printed for the current stage */
} cli_progress;
void cli_progress_init(cli_progress *p);
int cli_progress_report(void *user, const geob_progress *p); /* a geob_progress_fn */
/* Ends the bar's line (on a terminal); call after the library call returns. */
void cli_progress_end(cli_progress *p);
/* A stage's name for a person ("filling", "geodesics", ...). */
const char *cli_stage_name(geob_stage s);

/* What `build` was asked (cmd_build.c). */
typedef struct build_args {
    const char *path, *out_arg, *embedded_arg;
    bool allow_nonmanifold;
    geob_form_options fo;
} build_args;
/* build's arguments (argv[0] the command's name) into *a: -1 when they are whole, else
 * the exit code (help, a usage message said). */
int cli_parse_build(int argc, char **argv, build_args *a);
/* The form, and its embedded mesh where mesh_path is not NULL, written and committed as
 * a set; false after saying why. */
bool cli_save_form(const geob_form *form, const char *out_path, const char *mesh_path);

/* A file of pairs, open for reading: a fifo or a pipe is fine (pairs may stream in), a
 * directory is not. NULL after saying why (cmd starts the message). */
FILE *cli_open_pairs(const char *path, const char *cmd);
/* The pairs read from f (named pairs_name in messages) answered on the form into
 * out_path, written whole or not at all, a block at a time within memory_limit
 * (ANSWERS, as `geobound pairs` writes it); *n_answered pairs. CLI_OK, or CLI_FAILED
 * after saying why (cmd starts the message). */
int cli_pairs_answer(const geob_form *form, const geob_query_options *options, FILE *f,
                     const char *pairs_name, const char *out_path, size_t memory_limit,
                     const char *cmd, size_t *n_answered);
/* The colours of pictures and PLY files: the scan light grey, patches orange, so that
 * patches stand out in grey too. */
extern const uint8_t cli_scan_rgb[3], cli_patch_rgb[3];

/* The field from `source` on the form (named model_name in the summary) into ply_path
 * and png_path (either NULL), committed as a set, as `geobound field` writes them: the
 * PNG the estimate with the source ringed and isolines, and below it the relative error
 * bound. CLI_OK, or CLI_FAILED after saying why. */
int cli_field_write(const geob_form *form, const char *model_name, geob_id source,
                    const geob_query_options *options, const char *ply_path, const char *png_path,
                    const cli_picture_size *picture, size_t memory_limit, const char *cmd);

/* The geobound command: argv[1] names the subcommand. */
int cli_main(int argc, char **argv);
/* SIGINT and SIGTERM handled as the commands need (see below); once, first thing. */
void cli_install_signals(void);

int cmd_info(int argc, char **argv);
int cmd_distance(int argc, char **argv);
int cmd_build(int argc, char **argv);
int cmd_pairs(int argc, char **argv);
int cmd_query(int argc, char **argv);
int cmd_field(int argc, char **argv);
int cmd_fill(int argc, char **argv);
int cmd_batch(int argc, char **argv);
int cmd_path(int argc, char **argv);

/* "geobound: <what>: <library message>" on stderr; returns CLI_FAILED. */
int cli_fail_status(geob_status st, const char *what);
/* "geobound: <message>" on stderr; returns `code`. */
int cli_error(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parse a vertex id "123" (0-based) below `limit`; false with a message if bad. */
bool cli_parse_id(const char *text, size_t limit, const char *what, geob_id *out);
bool cli_parse_int(const char *text, long lo, long hi, const char *what, long *out);

/* "exact" or "fmm"; false with a message if neither. */
bool cli_parse_geodesics(const char *text, geob_geodesics *out);

/* Whether the file starts with a form file's magic (false if it cannot be read). */
bool cli_is_form_file(const char *path);
/* The model a query command answers on: a form file, or a mesh file whose holes are
 * filled here (a form without embedding; a non-manifold mesh only with
 * allow_nonmanifold). With mesh_path, a form is checked against that mesh. NULL after
 * printing why. */
geob_form *cli_load_model(const char *path, const char *mesh_path, bool allow_nonmanifold,
                          const char *cmd);
/* Read a mesh for a command, saying what is wrong if it cannot (with a hint for a
 * non-manifold mesh); NULL then. */
geob_mesh *cli_read_mesh(const char *path, bool allow_nonmanifold, const char *cmd);
/* "PATH: N of M rim loops filled (S s)" (unless --quiet), and each loop left open with
 * its reason, on stderr; seconds < 0: not said. */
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
/* Whether an output can be written, before the work: false after printing why; NULL
 * path: true. */
bool cli_check_output(const char *path, const char *cmd);

/* A size "500M", "2G" (powers of 1024; plain bytes without a unit); false with a
 * message if bad. */
bool cli_parse_size(const char *text, const char *what, size_t *out);
/* Whether n items of bytes_each, for `what`, fit the limit (0: half the physical memory,
 * as the library's default); false after printing the figure [GEOB_ELIMIT]. */
bool cli_memory_ok(size_t limit, size_t n, size_t bytes_each, const char *what, const char *cmd);

/* A mesh read holds about this many bytes a vertex (peak RSS of `geobound info` on igea,
 * 134,345 vertices: 39.7 MB, 246 bytes a vertex less the program's own 6.9 MB). */
enum { CLI_MESH_BYTES_PER_VERTEX = 250 };

/* The command's own output files, through the library's writer (geob_output):
 * written beside the target as `.NAME.geobound-tmp.XXXXXX`, synced and renamed into
 * place when complete, so an interrupted run never leaves a half-written file where a
 * good one was; the temporary is removed on failure and on SIGINT and SIGTERM. A
 * command with several outputs (up to 4) commits them as a set: every one complete
 * on disk before any is renamed, so a failure leaves every old file as it was. */
typedef struct cli_output {
    geob_output *w;
    int slot; /* its temporary's place in the signal handler's list; -1: none */
} cli_output;

bool cli_output_open(cli_output *out, const char *path); /* false after printing why */
void cli_output_printf(cli_output *out, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void cli_output_bytes(cli_output *out, const void *data, size_t n);
/* A PLY or PNG file of the library's into an open output; false after printing why. The
 * PLY has a header comment (NULL: none), colours (NULL: none) and n_scalars per-vertex
 * scalars, names[k] holding values[k]. */
bool cli_output_ply(cli_output *out, const geob_mesh *mesh, const char *comment, const uint8_t *rgb,
                    size_t n_scalars, const char *const *names, const double *const *values);
bool cli_output_png(cli_output *out, const geob_mesh *mesh, const uint8_t *rgb,
                    const geob_render_options *ro);
/* Sync, close and rename into place; false after printing why (temporary removed). */
bool cli_output_commit(cli_output *out);
/* The n outputs as a set: all synced and closed, then all renamed; on a failure none
 * is renamed and every temporary is removed (false after printing why). Every output
 * is ended either way. */
bool cli_outputs_commit(cli_output *outs, size_t n);
/* The n outputs ended, their temporaries removed. Outputs already committed or
 * abandoned are left alone, so one exit path may abandon every output it opened. */
void cli_outputs_abandon(cli_output *outs, size_t n);

/* The pairs file of `geobound pairs`, read a block at a time (pairs_read.c). */
typedef struct cli_pairs_reader {
    FILE *f;
    const char *path; /* for messages */
    size_t n_verts;   /* ids must be below it */
    size_t line_no;   /* lines read so far */
    size_t n_pairs;   /* pairs read so far */
    bool seen_line;   /* a line other than blank or comment has been read */
    bool failed;
    char msg[512]; /* after a false return: "PATH: line L: what is wrong" */
} cli_pairs_reader;

void cli_pairs_reader_init(cli_pairs_reader *r, FILE *f, const char *path, size_t n_verts);
/* Up to max pairs into pairs (max by 2 ids); *n_out = 0 at the end of the file. False
 * with r->msg on a bad line or a read error. */
bool cli_pairs_read(cli_pairs_reader *r, geob_id *pairs, size_t max, size_t *n_out);

/* ---- numbers in text output (numbers.c) -----------------------------------------
 * How a double is printed: to the nearest decimal, or on a chosen side of it, so that a
 * printed bound is still a bound. */
typedef enum cli_rounding {
    CLI_NEAREST, /* the nearest decimal; with 17 digits it reads back bit for bit */
    CLI_DOWN,    /* a decimal <= x, for a lower bound */
    CLI_UP       /* a decimal >= x, for an upper bound */
} cli_rounding;
/* Significant digits that read back as the same double; the buffer of cli_number. */
enum { CLI_ROUND_TRIP_DIGITS = 17, CLI_NUMBER_SIZE = 32 };
/* x with at most `digits` significant digits (1..17) as printf's %.*g writes them ("2.5",
 * "1e-05"), rounded as asked, into text (CLI_NUMBER_SIZE bytes); "inf", "-inf" or "nan"
 * where not finite. A decimal that holds x exactly, zeros and infinities are printed as
 * they are in every rounding. Returns text. */
const char *cli_number(char *text, double x, int digits, cli_rounding rounding);

/* Print a JSON string literal. */
void cli_json_string(FILE *f, const char *s);

#endif
