/*
 * geobound build MESH -o FORM [--samples N] [--dim K] [--solver lbfgs|smacof]
 *                     [--threads T] [--seed S] [--max-iter I] [--no-fill]
 *                     [--geodesics fmm|exact]
 * Builds the canonical form of a mesh (with the fill of its holes, unless --no-fill;
 * --samples 0: the fill alone, no embedding) and saves it. On a terminal, a progress bar
 * shows the stage and how far it is; Ctrl-C or SIGTERM cancels cleanly (the old FORM
 * file, if any, stays; docs/cli.md). --memory-limit SIZE bounds the dissimilarity store.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct progress_bar {
    bool tty;
    geob_stage stage;
    double t0;
} progress_bar;

static const char *stage_name(geob_stage s)
{
    switch (s) {
    case GEOB_STAGE_FILL: return "filling";
    case GEOB_STAGE_FMM: return "marching";
    case GEOB_STAGE_SAMPLE: return "sampling";
    case GEOB_STAGE_DISSIM: return "geodesics";
    case GEOB_STAGE_CMDS: return "classical MDS";
    case GEOB_STAGE_LSMDS: return "least squares";
    case GEOB_STAGE_QUERY: return "queries";
    case GEOB_STAGE_VERTICES: return "vertices";
    }
    return "working";
}

static int show_progress(void *user, const geob_progress *p)
{
    progress_bar *bar = user;
    if (bar->tty) {
        int filled = (int)lrint(30 * fmin(fmax(p->fraction, 0.0), 1.0));
        char cells[31];
        memset(cells, '#', (size_t)filled);
        memset(cells + filled, '.', (size_t)(30 - filled));
        cells[30] = '\0';
        fprintf(stderr, "\r  %-14s [%s] %3.0f%%", stage_name(p->stage), cells, 100 * p->fraction);
        if (!isnan(p->stress))
            fprintf(stderr, "  stress %.6g", p->stress);
        fprintf(stderr, "   ");
        fflush(stderr);
    } else if (p->stage != bar->stage) {
        fprintf(stderr, "  %s (%.1f s)\n", stage_name(p->stage), cli_seconds() - bar->t0);
    }
    bar->stage = p->stage;
    return cli_stop_requested(NULL, p); /* SIGINT or SIGTERM: stop at the next safe point */
}

int cmd_build(int argc, char **argv)
{
    const char *path = NULL, *out_path = NULL;
    geob_form_options fo;
    geob_form_options_init(&fo);
    for (int a = 1; a < argc; a++) {
        const char *arg = argv[a];
        bool has_value = a + 1 < argc;
        long v;
        if (strcmp(arg, "-o") == 0 && has_value)
            out_path = argv[++a];
        else if (strcmp(arg, "--samples") == 0 && has_value) {
            if (!cli_parse_int(argv[++a], 0, 1000000000L, "build: --samples", &v))
                return CLI_USAGE;
            fo.n_samples = (size_t)v;
        } else if (strcmp(arg, "--memory-limit") == 0 && has_value) {
            if (!cli_parse_size(argv[++a], "build: --memory-limit", &fo.memory_limit))
                return CLI_USAGE;
        } else if (strcmp(arg, "--no-fill") == 0) {
            fo.fill = 0;
        } else if (strcmp(arg, "--geodesics") == 0 && has_value) {
            if (!cli_parse_geodesics(argv[++a], &fo.geodesics))
                return CLI_USAGE;
        } else if (strcmp(arg, "--dim") == 0 && has_value) {
            if (!cli_parse_int(argv[++a], 1, 16, "build: --dim", &v))
                return CLI_USAGE;
            fo.dim = (int)v;
        } else if (strcmp(arg, "--threads") == 0 && has_value) {
            if (!cli_parse_int(argv[++a], 0, 4096, "build: --threads", &v))
                return CLI_USAGE;
            fo.n_threads = (int)v;
        } else if (strcmp(arg, "--seed") == 0 && has_value) {
            if (!cli_parse_int(argv[++a], 0, 2147483647L, "build: --seed", &v))
                return CLI_USAGE;
            fo.seed = (uint64_t)v;
        } else if (strcmp(arg, "--max-iter") == 0 && has_value) {
            if (!cli_parse_int(argv[++a], 0, 100000000L, "build: --max-iter", &v))
                return CLI_USAGE;
            fo.max_iter = (int)v;
        } else if (strcmp(arg, "--rel-tol") == 0 && has_value) {
            char *end;
            fo.rel_tol = strtod(argv[++a], &end);
            if (*end || !(fo.rel_tol >= 0))
                return cli_error(CLI_USAGE, "build: --rel-tol %s: a number >= 0", argv[a]);
        } else if (strcmp(arg, "--solver") == 0 && has_value) {
            const char *s = argv[++a];
            if (strcmp(s, "lbfgs") == 0)
                fo.solver = GEOB_SOLVER_LBFGS;
            else if (strcmp(s, "smacof") == 0)
                fo.solver = GEOB_SOLVER_SMACOF;
            else
                return cli_error(CLI_USAGE, "build: --solver %s: use lbfgs or smacof", s);
        } else if (arg[0] == '-' && arg[1])
            return cli_error(CLI_USAGE, "build: unknown option '%s'%s", arg,
                             has_value ? "" : " (or its value is missing)");
        else if (!path)
            path = arg;
        else
            return cli_error(CLI_USAGE, "build: one mesh at a time ('%s' and '%s')", path, arg);
    }
    if (!path || !out_path)
        return cli_error(CLI_USAGE, "usage: geobound build MESH -o FORM [--samples N] [--dim K] "
                         "[--solver lbfgs|smacof] [--threads T] [--seed S] [--max-iter I] "
                         "[--no-fill] [--geodesics fmm|exact] [--memory-limit SIZE]");

    geob_mesh *mesh = NULL;
    geob_form *form = NULL;
    int code = CLI_FAILED;
    geob_status st = GEOB_OK;
    /* before any work: a missing directory must not cost the whole build */
    if (!cli_check_output(out_path, "build"))
        goto done;
    if ((st = geob_mesh_read(path, NULL, &mesh))) {
        code = cli_fail_status(st, "build");
        goto done;
    }
    progress_bar bar = {.tty = isatty(STDERR_FILENO) != 0, .stage = 0, .t0 = cli_seconds()};
    fo.progress = show_progress;
    fo.progress_user = &bar;
    if (fo.n_samples)
        fprintf(stderr, "%s: %zu vertices; building a form of %zu samples in R^%d%s\n", path,
                geob_mesh_n_verts(mesh), fo.n_samples, fo.dim, fo.fill ? ", holes filled" : "");
    else
        fprintf(stderr, "%s: %zu vertices; filling its holes (no embedding: --samples 0)\n",
                path, geob_mesh_n_verts(mesh));
    cli_defer_signals(false);
    st = geob_form_build(mesh, &fo, &form);
    if (bar.tty)
        fprintf(stderr, "\n");
    cli_undefer_signals(false); /* interrupted: the process ends here, nothing written */
    if (st) {
        code = cli_fail_status(st, "build");
        goto done;
    }
    if ((st = cli_form_save(form, out_path))) {
        code = cli_fail_status(st, "build");
        goto done;
    }
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    const geob_fill *fill = geob_form_fill(form);
    if (fill)
        cli_report_fill(path, fill, -1);
    if (geob_form_n_samples(form))
        printf("%s: %zu samples in R^%d, normalised stress %.6g after %d iterations (%s), "
               "%.2f s\n", out_path, geob_form_n_samples(form), geob_form_dim(form),
               r.normalized_stress, r.iterations,
               fo.solver == GEOB_SOLVER_SMACOF ? "SMACOF" : "L-BFGS", cli_seconds() - bar.t0);
    else
        printf("%s: the scan and its fill, no embedding, %.2f s\n", out_path, cli_seconds() - bar.t0);
    code = CLI_OK;
done:
    geob_form_free(form);
    geob_mesh_free(mesh);
    return code;
}
