/*
 * geobound: the command-line face of the library.
 *
 *   geobound info MESH|FORM [--json]
 *   geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv]
 *   geobound build MESH -o FORM [--samples N] [--dim K] [--solver lbfgs|smacof] ...
 *
 * Each subcommand lives in its own cmd_<name>.c; this file dispatches and holds the
 * helpers they share.
 */
#include "cli.h"

#include <assert.h>
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static void install_signals(void);

static void usage(FILE *f)
{
    fprintf(f,
            "geobound %s: geodesic distances on meshes with holes, with bounded error\n"
            "\n"
            "usage:\n"
            "  geobound info MESH|FORM [--json]\n"
            "      a mesh's topology report (counts, rim loops, components, problems), or\n"
            "      what a form file holds (a damaged file is refused)\n"
            "  geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv]\n"
            "                   [--geodesics exact|fmm] [--update point|planar] [--no-unfold]\n"
            "      the geodesic distance field from vertex V (0-based; exact by default, or\n"
            "      by fast marching), with each path's edge and rim-edge counts\n"
            "  geobound build MESH -o FORM [--samples N] [--dim K] [--solver lbfgs|smacof]\n"
            "                 [--threads T] [--seed S] [--max-iter I] [--no-fill]\n"
            "      the canonical form: the scan with its holes filled, and farthest point\n"
            "      samples embedded in R^K by weighted least-squares MDS (defaults: 500\n"
            "      samples, K = 3, L-BFGS; --samples 0: the fill alone)\n"
            "  geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]\n"
            "                 [--estimate filled|form] [--mesh MESH] [--threads T] [--slack S]\n"
            "      estimates with bounds for the pairs `i j` of PAIRS (tab separated)\n"
            "  geobound query FORM|MESH I J [--bounds tight|paper] [--estimate filled|form]\n"
            "      one pair, for a person to read\n"
            "  geobound field FORM|MESH --source V -o FIELD.ply [--png FIELD.png] [--bounds ...]\n"
            "      estimate and bounds from V to every vertex, as PLY scalars and colours\n"
            "  geobound fill MESH -o FILLED.ply [--png PICTURE.png] [--allow-nonmanifold]\n"
            "      the mesh with its holes filled (scan vertices first, same ids; a per-vertex\n"
            "      `patch` property); one line per rim loop: filled, or why not\n"
            "\n"
            "MESH is a PLY, OFF or OBJ file. Given a MESH, pairs, query and field fill its\n"
            "holes first (as build does) and answer on it; estimates come from the filled\n"
            "scan (--estimate filled, the default) or the canonical form (--estimate form, a\n"
            "FORM built with samples only). Their bounds use exact geodesics on the scan\n"
            "(--geodesics exact, the default) or fast marching (--geodesics fmm, faster,\n"
            "allowing --slack S for its error). build, pairs, field and distance take\n"
            "--memory-limit SIZE (500M, 2G; default half the memory). Outputs are written\n"
            "whole or not at all; SIGINT and SIGTERM stop cleanly (docs/cli.md). Exit\n"
            "status: 0 success, 1 failure, 2 usage; stopped by a signal: by that signal.\n",
            geob_version_string());
}

int main(int argc, char **argv)
{
    install_signals();
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "help") == 0) {
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("geobound %s\n", geob_version_string());
        return CLI_OK;
    }
    if (strcmp(cmd, "info") == 0)
        return cmd_info(argc - 1, argv + 1);
    if (strcmp(cmd, "distance") == 0)
        return cmd_distance(argc - 1, argv + 1);
    if (strcmp(cmd, "build") == 0)
        return cmd_build(argc - 1, argv + 1);
    if (strcmp(cmd, "pairs") == 0)
        return cmd_pairs(argc - 1, argv + 1);
    if (strcmp(cmd, "query") == 0)
        return cmd_query(argc - 1, argv + 1);
    if (strcmp(cmd, "field") == 0)
        return cmd_field(argc - 1, argv + 1);
    if (strcmp(cmd, "fill") == 0)
        return cmd_fill(argc - 1, argv + 1);
    fprintf(stderr, "geobound: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return CLI_USAGE;
}

int cli_fail_status(geob_status st, const char *what)
{
    fprintf(stderr, "geobound: %s: %s\n", what, geob_errmsg()[0] ? geob_errmsg() : geob_strerror(st));
    return CLI_FAILED;
}

int cli_error(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("geobound: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

bool cli_parse_int(const char *text, long lo, long hi, const char *what, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi) {
        cli_error(CLI_USAGE, "%s: '%s' is not an integer in %ld..%ld", what, text, lo, hi);
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_id(const char *text, size_t limit, const char *what, geob_id *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(text, &end, 10);
    if (errno || end == text || *end || text[0] == '-') {
        cli_error(CLI_USAGE, "%s: '%s' is not a vertex id (0-based)", what, text);
        return false;
    }
    if (v >= limit) {
        cli_error(CLI_USAGE, "%s: vertex %llu does not exist; the mesh has %zu (ids 0..%zu)",
                  what, v, limit, limit ? limit - 1 : 0);
        return false;
    }
    *out = (geob_id)v;
    return true;
}

bool cli_parse_geodesics(const char *text, geob_geodesics *out)
{
    if (strcmp(text, "exact") == 0)
        *out = GEOB_GEODESICS_EXACT;
    else if (strcmp(text, "fmm") == 0)
        *out = GEOB_GEODESICS_FMM;
    else {
        cli_error(CLI_USAGE, "--geodesics %s: use exact or fmm", text);
        return false;
    }
    return true;
}

int cli_parse_query_option(int argc, char **argv, int a, geob_query_options *qo)
{
    const char *arg = argv[a];
    if (a + 1 >= argc)
        return 0;
    if (strcmp(arg, "--bounds") == 0) {
        const char *v = argv[a + 1];
        if (strcmp(v, "tight") == 0)
            qo->bounds = GEOB_BOUNDS_TIGHT;
        else if (strcmp(v, "paper") == 0)
            qo->bounds = GEOB_BOUNDS_PAPER;
        else {
            cli_error(CLI_USAGE, "--bounds %s: use tight or paper", v);
            return -1;
        }
        return 2;
    }
    if (strcmp(arg, "--slack") == 0) {
        char *end;
        errno = 0;
        double s = strtod(argv[a + 1], &end);
        if (errno || *end || !(s >= 0 && s < 1)) {
            cli_error(CLI_USAGE, "--slack %s: a number in [0, 1) (fast marching's allowed excess)",
                      argv[a + 1]);
            return -1;
        }
        qo->fmm_slack = s;
        return 2;
    }
    if (strcmp(arg, "--estimate") == 0) {
        const char *v = argv[a + 1];
        if (strcmp(v, "filled") == 0)
            qo->estimate = GEOB_ESTIMATE_FILLED;
        else if (strcmp(v, "form") == 0)
            qo->estimate = GEOB_ESTIMATE_FORM;
        else {
            cli_error(CLI_USAGE, "--estimate %s: use filled or form", v);
            return -1;
        }
        return 2;
    }
    if (strcmp(arg, "--geodesics") == 0)
        return cli_parse_geodesics(argv[a + 1], &qo->geodesics) ? 2 : -1;
    if (strcmp(arg, "--threads") == 0) {
        long t;
        if (!cli_parse_int(argv[a + 1], 0, 4096, "--threads", &t))
            return -1;
        qo->n_threads = (int)t;
        return 2;
    }
    return 0;
}

bool cli_is_form_file(const char *path)
{
    char magic[8] = {0};
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    size_t got = fread(magic, 1, sizeof magic, f);
    fclose(f);
    return got == sizeof magic && memcmp(magic, "GEOBFORM", sizeof magic) == 0;
}

geob_form *cli_load_model(const char *path, const char *mesh_path, const char *cmd)
{
    /* not a form (or not readable): the mesh reader says what is wrong with it */
    bool is_form = cli_is_form_file(path);
    geob_form *form = NULL;
    geob_mesh *mesh = NULL;
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* as a form's mesh is accepted when loaded */
    geob_status st;
    if (!is_form) {
        if (mesh_path) {
            cli_error(CLI_USAGE, "%s: --mesh checks a form against its mesh; %s is a mesh", cmd,
                      path);
            return NULL;
        }
        geob_form_options fo;
        geob_form_options_init(&fo);
        fo.n_samples = 0; /* the scan and its fill: all the default estimates need */
        double t0 = cli_seconds();
        if ((st = geob_mesh_read(path, &mo, &mesh)) || (st = geob_form_build(mesh, &fo, &form)))
            cli_fail_status(st, cmd);
        else
            cli_report_fill(path, geob_form_fill(form), cli_seconds() - t0);
        geob_mesh_free(mesh);
        return form;
    }
    if ((st = geob_form_load(path, &form))) {
        cli_fail_status(st, cmd);
        return NULL;
    }
    if (mesh_path) {
        if ((st = geob_mesh_read(mesh_path, &mo, &mesh)) ||
            (st = geob_form_check_mesh(form, mesh))) {
            cli_error(CLI_FAILED, "%s: %s: %s", cmd, st == GEOB_EMISMATCH ? mesh_path : "mesh",
                      geob_errmsg());
            geob_form_free(form);
            form = NULL;
        }
        geob_mesh_free(mesh);
    }
    return form;
}

void cli_report_fill(const char *path, const geob_fill *fill, double seconds)
{
    size_t n_loops = geob_fill_n_loops(fill);
    fprintf(stderr, "%s: %zu of %zu rim loops filled", path, geob_fill_n_filled(fill), n_loops);
    if (seconds >= 0)
        fprintf(stderr, " (%.2f s)", seconds);
    fputc('\n', stderr);
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop r;
        if (geob_fill_loop_report(fill, k, &r) == GEOB_OK && !r.filled)
            fprintf(stderr, "  loop %zu (%zu rim edges) left open: %s; estimates near it come from "
                    "the scan\n", r.loop, r.n_rim_edges, r.reason);
    }
}

double cli_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- signals ---------------------------------------------------------------
 * SIGINT and SIGTERM end any command cleanly: no temporary is left and an old output
 * stays as it was. Outside the library the handler removes the command's own
 * temporary (unlink is async-signal-safe) and lets the signal kill the process, so
 * that the caller sees death by that signal (the shell's 130 or 143). Inside a
 * library call that makes files or polls a progress callback, killing would leave the
 * library's temporary, so the signal is only noted there (sigaction with SA_RESTART,
 * so the writes it interrupts resume) and acted on when the call returns; progress
 * callbacks return it, so a long build or batch stops at its next safe point. Blocking
 * the signals instead would not do: OpenMP's worker threads, started earlier with
 * open masks, would take them. A second signal during a long call acts at once. */
static volatile sig_atomic_t caught_signal; /* SIGINT or SIGTERM, 0 before either */
static volatile sig_atomic_t deferring;     /* > 0: inside a library call */
static volatile sig_atomic_t deferring_save; /* > 0: a save, never cut short */
static volatile sig_atomic_t have_temp;
static char temp_path[4096];                /* the command's temporary, if have_temp */

static void die_by_signal(int sig)
{
    if (have_temp)
        unlink(temp_path);
    signal(sig, SIG_DFL);
    raise(sig); /* from the handler, delivered on its return */
}

static void on_signal(int sig)
{
    bool again = caught_signal != 0;
    caught_signal = sig;
    if (deferring_save || (deferring && !again))
        return;
    die_by_signal(sig);
}

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    /* a signal ignored when the command started (nohup, a background job of a script)
     * stays ignored, as the shell meant */
    int sigs[] = {SIGINT, SIGTERM};
    for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
        struct sigaction old;
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
            sigaction(sigs[k], &sa, NULL);
    }
}

void cli_defer_signals(bool save)
{
    deferring++;
    if (save)
        deferring_save++;
}

void cli_undefer_signals(bool save)
{
    if (save)
        deferring_save--;
    if (--deferring == 0 && caught_signal)
        die_by_signal(caught_signal);
}

int cli_stop_requested(void *user, const geob_progress *p)
{
    (void)user;
    (void)p;
    return caught_signal != 0;
}

geob_status cli_form_save(const geob_form *form, const char *path)
{
    cli_defer_signals(true);
    geob_status st = geob_form_save(form, path);
    cli_undefer_signals(true);
    return st;
}

geob_status cli_write_ply(const geob_mesh *mesh, const char *path, const geob_ply_options *po)
{
    cli_defer_signals(true);
    geob_status st = geob_mesh_write_ply(mesh, path, po);
    cli_undefer_signals(true);
    return st;
}

geob_status cli_render_png(const geob_mesh *mesh, const uint8_t *rgb, const char *path,
                           const geob_render_options *ro)
{
    cli_defer_signals(true);
    geob_status st = geob_render_png(mesh, rgb, path, ro);
    cli_undefer_signals(true);
    return st;
}

bool cli_check_output(const char *path, const char *cmd)
{
    if (!path)
        return true;
    cli_defer_signals(true); /* the check makes and removes a temporary */
    geob_status st = geob_output_check(path);
    cli_undefer_signals(true);
    if (st)
        cli_error(CLI_FAILED, "%s: %s", cmd, geob_errmsg());
    return st == GEOB_OK;
}

/* ---- output files: the library's writer, its temporary known to the handler ---- */

bool cli_output_open(cli_output *out, const char *path)
{
    memset(out, 0, sizeof *out);
    cli_defer_signals(true);
    geob_status st = geob_output_open(path, &out->w);
    const char *tmp = geob_output_temp_path(out->w);
    assert(!have_temp); /* one output of the command's own at a time */
    if (st == GEOB_OK && strlen(tmp) < sizeof temp_path) {
        memcpy(temp_path, tmp, strlen(tmp) + 1);
        have_temp = 1;
    }
    cli_undefer_signals(true);
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    return st == GEOB_OK;
}

void cli_output_printf(cli_output *out, const char *fmt, ...)
{
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    /* lines are short by design; a longer one is a bug of the command */
    assert(n >= 0 && (size_t)n < sizeof line);
    if (n > 0)
        geob_output_write(out->w, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
}

void cli_output_bytes(cli_output *out, const void *data, size_t n)
{
    geob_output_write(out->w, data, n);
}

bool cli_output_commit(cli_output *out)
{
    cli_defer_signals(true);
    geob_status st = geob_output_commit(out->w);
    out->w = NULL;
    have_temp = 0; /* renamed, or removed by the commit */
    cli_undefer_signals(true);
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    return st == GEOB_OK;
}

void cli_output_abandon(cli_output *out)
{
    cli_defer_signals(true);
    geob_output_free(out->w);
    out->w = NULL;
    have_temp = 0;
    cli_undefer_signals(true);
}

/* ---- sizes ---------------------------------------------------------------- */

bool cli_memory_ok(size_t limit, size_t n, size_t bytes_each, const char *what, const char *cmd)
{
    if (!limit) {
        /* the library's default for its own store: half the physical memory */
        long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
        limit = pages > 0 && page > 0 ? (size_t)pages / 2 * (size_t)page : SIZE_MAX;
    }
    if (bytes_each && n > limit / bytes_each) {
        cli_error(CLI_FAILED, "%s: %s: %zu x %zu bytes = %.4g MiB, more than the memory limit "
                  "of %.4g MiB (--memory-limit) [GEOB_ELIMIT]", cmd, what, n, bytes_each,
                  (double)n * (double)bytes_each / 1048576.0, (double)limit / 1048576.0);
        return false;
    }
    return true;
}

bool cli_parse_size(const char *text, const char *what, size_t *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    double unit = 1;
    switch (*end) {
    case 'k': case 'K': unit = 1024.0; end++; break;
    case 'm': case 'M': unit = 1024.0 * 1024; end++; break;
    case 'g': case 'G': unit = 1024.0 * 1024 * 1024; end++; break;
    case 't': case 'T': unit = 1024.0 * 1024 * 1024 * 1024; end++; break;
    default: break;
    }
    if (*end == 'B' || *end == 'b')
        end++;
    if (errno || end == text || *end || !(v > 0) || v * unit >= 0x1p63) {
        cli_error(CLI_USAGE, "%s %s: a size such as 500M or 2G (bytes; K, M, G, T: powers "
                  "of 1024)", what, text);
        return false;
    }
    *out = (size_t)(v * unit);
    return true;
}

void cli_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}
