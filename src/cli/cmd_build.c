/*
 * geobound build MESH -o FORM [--samples N] [--dim K] [--solver lbfgs|smacof]
 *                     [--threads T] [--seed S] [--max-iter I] [--no-fill]
 *                     [--geodesics fmm|exact] [--embedded-mesh OUT.ply]
 * Builds the canonical form of a mesh (with the fill of its holes, unless --no-fill;
 * --samples 0: the fill alone, no embedding) and saves it. Progress goes to stderr (a
 * bar on a terminal, lines elsewhere: cli_progress_report); Ctrl-C or SIGTERM cancels
 * cleanly (the old FORM file, if any, stays; docs/cli.md). --memory-limit SIZE bounds
 * the dissimilarity store. --embedded-mesh writes the form as a mesh too (every vertex
 * at its place in R^K, the scan's faces), the picture canonical forms are shown by; FORM
 * and it are committed as a set.
 */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

int cli_parse_build(int argc, char **argv, build_args *a)
{
    static const struct option opts[] = {{"samples", required_argument, NULL, OPT_SAMPLES},
                                         {"dim", required_argument, NULL, OPT_DIM},
                                         {"solver", required_argument, NULL, OPT_SOLVER},
                                         {"geodesics", required_argument, NULL, OPT_GEODESICS},
                                         {"threads", required_argument, NULL, OPT_THREADS},
                                         {"seed", required_argument, NULL, OPT_SEED},
                                         {"max-iter", required_argument, NULL, OPT_MAX_ITER},
                                         {"rel-tol", required_argument, NULL, OPT_REL_TOL},
                                         {"no-fill", no_argument, NULL, OPT_NO_FILL},
                                         {"embedded-mesh", required_argument, NULL,
                                          OPT_EMBEDDED_MESH},
                                         {NULL, 0, NULL, 0}};
    const char *value;
    *a = (build_args){.path = NULL};
    geob_form_options *fo = &a->fo;
    geob_form_options_init(fo);
    cli_args shared = {.takes = CLI_TAKES_OUTPUT | CLI_TAKES_MEMORY_LIMIT | CLI_TAKES_NONMANIFOLD};
    for (int c; (c = cli_next_option(argc, argv, argv[0], opts, &shared, &value)) != CLI_OPT_END;) {
        long v;
        switch (c) {
        case OPT_EMBEDDED_MESH: a->embedded_arg = value; break;
        case OPT_SAMPLES:
            if (!cli_parse_int(value, 0, 1000000000L, "build: --samples", &v))
                return CLI_USAGE;
            fo->n_samples = (size_t)v;
            break;
        case OPT_NO_FILL: fo->fill = 0; break;
        case OPT_GEODESICS:
            if (!cli_parse_geodesics(value, &fo->geodesics))
                return CLI_USAGE;
            break;
        case OPT_DIM:
            if (!cli_parse_int(value, 1, 16, "build: --dim", &v))
                return CLI_USAGE;
            fo->dim = (int)v;
            break;
        case OPT_THREADS:
            if (!cli_parse_int(value, 0, 4096, "build: --threads", &v))
                return CLI_USAGE;
            fo->n_threads = (int)v;
            break;
        case OPT_SEED:
            if (!cli_parse_int(value, 0, 2147483647L, "build: --seed", &v))
                return CLI_USAGE;
            fo->seed = (uint64_t)v;
            break;
        case OPT_MAX_ITER:
            if (!cli_parse_int(value, 0, 100000000L, "build: --max-iter", &v))
                return CLI_USAGE;
            fo->max_iter = (int)v;
            break;
        case OPT_REL_TOL: {
            char *end;
            fo->rel_tol = strtod(value, &end);
            if (end == value || *end || !(fo->rel_tol >= 0))
                return cli_usage("build", "--rel-tol %s: a number >= 0", value);
            break;
        }
        case OPT_SOLVER:
            if (strcmp(value, "lbfgs") == 0)
                fo->solver = GEOB_SOLVER_LBFGS;
            else if (strcmp(value, "smacof") == 0)
                fo->solver = GEOB_SOLVER_SMACOF;
            else
                return cli_usage("build", "--solver %s: use lbfgs or smacof", value);
            break;
        default: return cli_options_stop(c, "build");
        }
    }
    a->out_arg = shared.out_arg;
    a->allow_nonmanifold = shared.allow_nonmanifold;
    fo->memory_limit = shared.memory_limit;
    if (!(a->path = cli_one_input(argc, argv, "build", "a MESH", "mesh")))
        return CLI_USAGE;
    if (!a->out_arg)
        return cli_usage("build", "-o FORM is needed: where to save the form");
    if (a->embedded_arg && fo->n_samples == 0)
        return cli_usage("build", "--embedded-mesh needs an embedding: --samples 0 makes none");
    if (fo->n_samples == 1 || (fo->n_samples && fo->n_samples <= (size_t)fo->dim))
        return cli_usage("build",
                         "--samples %zu: an embedding in R^%d needs at least %d samples "
                         "(--samples 0: the fill alone)",
                         fo->n_samples, fo->dim, fo->dim + 1);
    const char *outs[] = {a->out_arg, a->embedded_arg};
    const bool binary[] = {true, true};
    if (!cli_outputs_ok("build", outs, binary, a->embedded_arg ? 2 : 1))
        return CLI_USAGE;
    return -1;
}

/* The form as a mesh: every vertex at its place in R^K (the first three coordinates, 0
 * past K), the scan's faces; kept with whatever errors the embedding gives it (folded
 * or flat faces), as it is a picture. NULL after printing why. */
static geob_mesh *embedded_mesh(const geob_form *form)
{
    const geob_mesh *scan = geob_form_mesh(form);
    size_t n = geob_mesh_n_verts(scan), k = (size_t)geob_form_dim(form);
    const double *x = geob_form_vertex_coords(form);
    double *xyz = malloc((3 * n + 1) * sizeof *xyz);
    geob_mesh *mesh = NULL;
    if (!xyz) {
        cli_error(CLI_FAILED, "build: out of memory for %zu vertices", n);
        return NULL;
    }
    for (size_t v = 0; v < n; v++)
        for (size_t c = 0; c < 3; c++)
            xyz[3 * v + c] = c < k ? x[v * k + c] : 0.0;
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.keep_invalid = 1;
    mo.allow_nonmanifold = 1;
    geob_status st =
        geob_mesh_create(n, xyz, geob_mesh_n_faces(scan), geob_mesh_faces(scan), &mo, &mesh);
    free(xyz);
    if (st)
        cli_error(CLI_FAILED, "build: the embedded mesh: %s", geob_errmsg());
    return st ? NULL : mesh;
}

bool cli_save_form(const geob_form *form, const char *out_path, const char *mesh_path)
{
    cli_output files[2];
    size_t n_files = 0;
    bool ok = false;
    geob_mesh *embedded = NULL;
    if (mesh_path && !(embedded = embedded_mesh(form)))
        return false;
    if (!cli_output_open(&files[n_files], out_path))
        goto done;
    geob_status st = geob_form_save_to(form, files[n_files++].w);
    if (st) {
        cli_error(CLI_FAILED, "%s", geob_errmsg());
        goto done;
    }
    if (embedded) {
        if (!cli_output_open(&files[n_files], mesh_path) ||
            !cli_output_ply(&files[n_files++], embedded,
                            "geobound build: the canonical form, each vertex at its place in R^K",
                            NULL, 0, NULL, NULL))
            goto done;
    }
    ok = cli_outputs_commit(files, n_files);
done:
    cli_outputs_abandon(files, n_files);
    geob_mesh_free(embedded);
    return ok;
}

int cmd_build(int argc, char **argv)
{
    build_args a;
    int parsed = cli_parse_build(argc, argv, &a);
    if (parsed >= 0)
        return parsed;
    const char *path = a.path, *out_arg = a.out_arg, *out_path = cli_output_path(out_arg);
    const char *mesh_path = cli_output_path(a.embedded_arg);
    bool allow_nonmanifold = a.allow_nonmanifold;
    geob_form_options fo = a.fo;
    geob_mesh *mesh = NULL;
    geob_form *form = NULL;
    int code = CLI_FAILED;
    geob_status st = GEOB_OK;
    size_t mesh_held = 0; /* what --memory-limit gave the mesh read */
    /* before any work: a missing directory must not cost the whole build */
    if (!cli_check_output(out_path, "build") || !cli_check_output(mesh_path, "build"))
        goto done;
    if (!(mesh = cli_read_mesh(path, allow_nonmanifold, "build")))
        goto done;
    /* --memory-limit bounds the whole run: what the mesh read holds, then the build's
     * plan within the rest (geob_form_options.memory_limit) */
    if (fo.memory_limit) {
        size_t held = geob_mesh_n_verts(mesh) * CLI_MESH_BYTES_PER_VERTEX;
        if (held >= fo.memory_limit) {
            char need[32], limit[32];
            snprintf(need, sizeof need, "%.4g MiB", (double)held / 1048576.0);
            snprintf(limit, sizeof limit, "%.4g MiB", (double)fo.memory_limit / 1048576.0);
            cli_error(CLI_FAILED,
                      "build: %s: the mesh read holds about %s, over the memory "
                      "limit of %s (--memory-limit) [GEOB_ELIMIT]",
                      path, need, limit);
            goto done;
        }
        fo.memory_limit -= held;
        mesh_held = held;
    }
    /* what the sampling would refuse, said before the build's first line */
    if (fo.n_samples && geob_mesh_n_faces(mesh) == 0) {
        cli_error(CLI_FAILED, "build: %s: no faces: no surface to sample (--samples %zu)", path,
                  fo.n_samples);
        goto done;
    }
    if (fo.n_samples > geob_mesh_n_verts(mesh)) {
        cli_error(CLI_FAILED, "build: --samples %zu: more than the %zu vertices of %s",
                  fo.n_samples, geob_mesh_n_verts(mesh), path);
        goto done;
    }
    cli_progress bar;
    cli_progress_init(&bar);
    fo.progress = cli_progress_report;
    fo.progress_user = &bar;
    if (fo.n_samples)
        cli_note("%s: %zu vertices; building a form of %zu samples in R^%d%s\n", path,
                 geob_mesh_n_verts(mesh), fo.n_samples, fo.dim, fo.fill ? ", holes filled" : "");
    else
        cli_note("%s: %zu vertices; filling its holes (no embedding: --samples 0)\n", path,
                 geob_mesh_n_verts(mesh));
    cli_defer_signals(false);
    st = geob_form_build(mesh, &fo, &form);
    cli_progress_end(&bar);
    cli_undefer_signals(false); /* interrupted: the process ends here, nothing written */
    if (st) {
        code = cli_fail_status(st, "build");
        if (st == GEOB_ELIMIT && mesh_held)
            fprintf(stderr,
                    "  (--memory-limit less the mesh read's %.4g MiB: the build's "
                    "limit above)\n",
                    (double)mesh_held / 1048576.0);
        goto done;
    }
    if (!cli_save_form(form, out_path, mesh_path))
        goto done;
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    const geob_fill *fill = geob_form_fill(form);
    if (fill)
        cli_report_fill(path, fill, -1);
    const char *name = cli_output_name(out_arg);
    if (geob_form_n_samples(form))
        cli_note("%s: %zu samples in R^%d, normalised stress %.6g after %d iterations (%s), "
                 "%.2f s\n",
                 name, geob_form_n_samples(form), geob_form_dim(form), r.normalized_stress,
                 r.iterations, fo.solver == GEOB_SOLVER_SMACOF ? "SMACOF" : "L-BFGS",
                 cli_seconds() - bar.t0);
    else
        cli_note("%s: the scan and its fill, no embedding, %.2f s\n", name, cli_seconds() - bar.t0);
    code = CLI_OK;
done:
    geob_form_free(form);
    geob_mesh_free(mesh);
    return code;
}
