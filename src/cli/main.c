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
            "                 [--threads T] [--seed S] [--max-iter I]\n"
            "      the canonical form: farthest point samples embedded in R^K by weighted\n"
            "      least-squares MDS (defaults: 500 samples, K = 3, L-BFGS)\n"

            "  geobound pairs FORM --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]\n"
            "                 [--mesh MESH] [--threads T] [--slack S]\n"
            "      estimates with bounds for the pairs `i j` of PAIRS (tab separated)\n"
            "  geobound query FORM I J [--bounds tight|paper] [--slack S]\n"
            "      one pair, for a person to read\n"
            "  geobound field FORM --source V -o FIELD.ply [--png FIELD.png] [--bounds ...]\n"
            "      estimate and bounds from V to every vertex, as PLY scalars and colours\n"
            "\n"
            "MESH is a PLY, OFF or OBJ file. Exit status: 0 success, 1 failure, 2 usage.\n",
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
    if (strcmp(arg, "--threads") == 0) {
        long t;
        if (!cli_parse_int(argv[a + 1], 0, 4096, "--threads", &t))
            return -1;
        qo->n_threads = (int)t;
        return 2;
    }
    return 0;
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
