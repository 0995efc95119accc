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

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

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
            "                   [--update point|planar] [--no-unfold]\n"
            "      the fast-marching distance field from vertex V (0-based), with each\n"
            "      path's edge and rim-edge counts\n"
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
            "FORM built with samples only). Exit status: 0 success, 1 failure, 2 usage.\n",
            geob_version_string());
}

int main(int argc, char **argv)
{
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

geob_form *cli_load_model(const char *path, const char *mesh_path, const char *cmd)
{
    char magic[8] = {0};
    FILE *f = fopen(path, "rb");
    if (!f) {
        cli_error(CLI_FAILED, "%s: %s: cannot open: %s", cmd, path, strerror(errno));
        return NULL;
    }
    bool is_form = fread(magic, 1, sizeof magic, f) == sizeof magic &&
                   memcmp(magic, "GEOBFORM", sizeof magic) == 0;
    fclose(f);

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

bool cli_output_open(cli_output *out, const char *path)
{
    memset(out, 0, sizeof *out);
    size_t n = strlen(path) + 16;
    out->path = strdup(path);
    out->tmp_path = malloc(n);
    if (!out->path || !out->tmp_path) {
        cli_output_abandon(out);
        cli_error(CLI_FAILED, "%s: out of memory", path);
        return false;
    }
    snprintf(out->tmp_path, n, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(out->tmp_path);
    if (fd < 0 || !(out->file = fdopen(fd, "w"))) {
        cli_error(CLI_FAILED, "%s: cannot write: %s", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(out->tmp_path);
        }
        free(out->tmp_path);
        out->tmp_path = NULL;
        cli_output_abandon(out);
        return false;
    }
    return true;
}

bool cli_output_commit(cli_output *out)
{
    bool ok = !ferror(out->file);
    ok = (fclose(out->file) == 0) && ok;
    out->file = NULL;
    if (ok && rename(out->tmp_path, out->path) != 0)
        ok = false;
    if (!ok)
        cli_error(CLI_FAILED, "%s: write failed: %s", out->path, strerror(errno));
    cli_output_abandon(out);
    return ok;
}

void cli_output_abandon(cli_output *out)
{
    if (out->file)
        fclose(out->file);
    if (out->tmp_path)
        unlink(out->tmp_path); /* after a successful rename there is nothing to remove */
    free(out->tmp_path);
    free(out->path);
    memset(out, 0, sizeof *out);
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
