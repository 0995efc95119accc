/*
 * geobound field FORM|MESH --source V -o FIELD.ply [--png FIELD.png] [--bounds tight|paper]
 *                [--estimate filled|form] [--slack S] [--threads T]
 * The estimate and bounds from one vertex to every vertex (the paper's Figure 8). The
 * PLY carries the scalars estimate, lower, upper and error_bound (relative) per vertex,
 * and the estimate as colour; the PNG, rendered by geobound, shows the estimate from a
 * few viewpoints with a colour bar.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* What the command was asked: shared.out_arg is the PLY. */
typedef struct field_args {
    const char *form_path;
    geob_query_options qo;
    cli_args shared;
} field_args;

/* The arguments into *a: -1 when they are whole, else the exit code (help, a usage
 * message said). */
static int parse_field(int argc, char **argv, field_args *a)
{
    const char *value;
    *a = (field_args){.shared = {.takes = CLI_TAKES_SOURCE | CLI_TAKES_OUTPUT | CLI_TAKES_PNG |
                                          CLI_TAKES_PICTURE | CLI_TAKES_MEMORY_LIMIT |
                                          CLI_TAKES_QUERY}};
    geob_query_options_init(&a->qo);
    a->shared.qo = &a->qo;
    int c = cli_next_option(argc, argv, "field", NULL, &a->shared, &value);
    if (c != CLI_OPT_END)
        return cli_options_stop(c, "field");
    if (!(a->form_path = cli_one_input(argc, argv, "field", "a FORM or MESH", "form")))
        return CLI_USAGE;
    if (!a->shared.source_text)
        return cli_usage("field", "--source V is needed: the vertex to measure from");
    if (!a->shared.out_arg && !a->shared.png_arg)
        return cli_usage("field", "-o FIELD.ply, --png FIELD.png or both are needed");
    const char *outs[] = {a->shared.out_arg, a->shared.png_arg};
    const bool binary[] = {true, true};
    if (!cli_outputs_ok("field", outs, binary, 2))
        return CLI_USAGE;
    return -1;
}

/* A round step for about ten isolines up to `top`: 1, 2 or 5 times a power of ten. */
static double isoline_step(double top)
{
    if (!(top > 0) || !isfinite(top))
        return 0.0;
    double raw = top / 10, unit = pow(10.0, floor(log10(raw)));
    double f = raw / unit;
    return unit * (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10);
}

int cli_field_write(const geob_form *form, const char *model_name, geob_id source,
                    const geob_query_options *options, const char *ply_path, const char *png_path,
                    const cli_picture_size *picture, size_t memory_limit, const char *cmd)
{
    const geob_query_options qo = *options;
    int code = CLI_FAILED;
    double *est = NULL, *lo = NULL, *hi = NULL, *err = NULL;
    uint8_t *rgb = NULL, *err_rgb = NULL;
    cli_output files[2]; /* the PLY and the PNG, committed together */
    size_t n_files = 0;
    geob_status st;
    const geob_mesh *mesh = geob_form_mesh(form);
    size_t n = geob_mesh_n_verts(mesh);
    /* estimate, lower, upper, error bound and colour per vertex */
    if (!cli_memory_ok(memory_limit, n + 1, 4 * sizeof *est + 3, "the field's arrays", cmd))
        goto done;
    est = malloc((n + 1) * sizeof *est);
    lo = malloc((n + 1) * sizeof *lo);
    hi = malloc((n + 1) * sizeof *hi);
    err = malloc((n + 1) * sizeof *err);
    rgb = malloc(3 * (n + 1));
    err_rgb = png_path ? malloc(3 * (n + 1)) : NULL;
    if (!est || !lo || !hi || !err || !rgb || (png_path && !err_rgb)) {
        cli_error(CLI_FAILED, "%s: out of memory for %zu vertices", cmd, n);
        goto done;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if ((st = geob_query_field(form, source, &qo, NULL, est, lo, hi))) {
        code = cli_fail_status(st, cmd);
        goto done;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double far = 0, worst = 0;
    for (size_t v = 0; v < n; v++) {
        err[v] = est[v] > 0 && isfinite(hi[v]) ? fmax(est[v] - lo[v], hi[v] - est[v]) / est[v]
                 : v == source                 ? 0.0
                                               : INFINITY;
        if (isfinite(est[v]) && isfinite(hi[v]))
            far = fmax(far, est[v]);
        if (isfinite(err[v]))
            worst = fmax(worst, err[v]);
    }
    cli_note("%s: field from vertex %u to %zu vertices in %.3f s (%s bounds); farthest estimate "
             "%.6g, largest relative error bound %.3g\n",
             model_name, source, n,
             (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec),
             qo.bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper", far, worst);
    for (size_t v = 0; v < n; v++) {
        double shown = isfinite(hi[v]) ? est[v] : INFINITY; /* grey: other components */
        geob_colormap(&shown, 1, 0.0, far, rgb + 3 * v);
    }
    if (ply_path) {
        const char *names[] = {"estimate", "lower", "upper", "error_bound"};
        const double *values[] = {est, lo, hi, err};
        /* the outputs as a set: both written in full before either replaces a file */
        if (!cli_output_open(&files[n_files], ply_path) ||
            !cli_output_ply(&files[n_files++], mesh,
                            "geobound field: estimate, lower, upper (inf across components), "
                            "error_bound (relative)",
                            rgb, 4, names, values))
            goto done;
    }
    if (png_path) {
        /* the estimate with the source ringed and isolines; below, the relative error
         * bound of each vertex (grey where it is infinite: other components) */
        char title[160];
        snprintf(title, sizeof title,
                 "geodesic estimate from vertex %u (ringed); below, its "
                 "relative error bound",
                 source);
        double err_top = worst > 0 ? worst : 1.0;
        geob_colormap(err, n, 0.0, err_top, err_rgb);
        geob_render_options ro;
        geob_render_options_init(&ro);
        ro.title = title;
        ro.bar_lo = 0.0;
        ro.bar_hi = far;
        ro.bar_label = "estimate";
        ro.scalars = est;
        ro.isoline_step = isoline_step(far);
        ro.marker = source;
        ro.rgb_below = err_rgb;
        ro.bar_below_lo = 0.0;
        ro.bar_below_hi = err_top;
        ro.bar_below_label = "relative error bound";
        if (picture && picture->views)
            ro.n_views = picture->views;
        if (picture && picture->size)
            ro.width = ro.height = picture->size;
        if (!cli_output_open(&files[n_files], png_path) ||
            !cli_output_png(&files[n_files++], mesh, rgb, &ro))
            goto done;
    }
    if (cli_outputs_commit(files, n_files))
        code = CLI_OK;
done:
    cli_outputs_abandon(files, n_files);
    free(est);
    free(lo);
    free(hi);
    free(err);
    free(rgb);
    free(err_rgb);
    return code;
}

int cmd_field(int argc, char **argv)
{
    field_args a;
    int parsed = parse_field(argc, argv, &a);
    if (parsed >= 0)
        return parsed;
    const cli_args *asked = &a.shared;
    const char *ply_path = cli_output_path(asked->out_arg);
    const char *png_path = cli_output_path(asked->png_arg);
    int code = CLI_FAILED;
    geob_form *form = NULL;
    /* before any work: both outputs can be written */
    if (!cli_check_output(ply_path, "field") || !cli_check_output(png_path, "field"))
        goto done;
    if (!(form = cli_load_model(a.form_path, NULL, asked->allow_nonmanifold, "field")))
        goto done;
    geob_id source;
    if (!cli_parse_id(asked->source_text, geob_mesh_n_verts(geob_form_mesh(form)),
                      "field: --source", &source)) {
        code = CLI_USAGE;
        goto done;
    }
    code = cli_field_write(form, a.form_path, source, &a.qo, ply_path, png_path, &asked->picture,
                           asked->memory_limit, "field");
    if (code == CLI_OK && ply_path)
        cli_note("  wrote %s\n", cli_output_name(asked->out_arg));
    if (code == CLI_OK && png_path)
        cli_note("  wrote %s\n", cli_output_name(asked->png_arg));
done:
    geob_form_free(form);
    return code;
}
