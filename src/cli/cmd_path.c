/*
 * geobound path MESH|FORM I J [-o PATH.tsv|PATH.obj|PATH.ply] [--png PATH.png]
 * [--filled]: the exact
 * shortest path from vertex I to vertex J on the scan (or, with --filled, on the scan with
 * its holes filled), as a polyline on the surface: I first, then each place where the
 * path crosses an edge or passes a vertex, then J (geob_exact_path). stdout gets its
 * length, its segments m and the segments along a rim m_h; -o writes the points:
 *   .tsv  a header `x y z`, a line a point, 17 significant digits (they read back as
 *         the same doubles);
 *   .obj  a `v` line a point and one `l` line through them all;
 *   .ply  the points as vertices and the segments as an edge element (ASCII).
 * The length is that of the polyline, summed as it is printed: a path on the surface,
 * so an upper bound of the geodesic. --png draws it on the mesh (grey, patches orange
 * with --filled), I ringed; the points file and the picture are committed as a set.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef enum { PATH_TSV, PATH_OBJ, PATH_PLY } path_format;

#define PATH_TURN 6.283185307179586 /* a full turn, 2 pi, between the picture's views */

/* The format named by the output's extension; false after saying why. */
static bool path_format_of(const char *arg, path_format *format)
{
    const char *dot = arg ? strrchr(arg, '.') : NULL;
    if (!arg || !strcmp(arg, "-") || (dot && !strcmp(dot, ".tsv")))
        *format = PATH_TSV;
    else if (dot && !strcmp(dot, ".obj"))
        *format = PATH_OBJ;
    else if (dot && !strcmp(dot, ".ply"))
        *format = PATH_PLY;
    else {
        cli_usage("path",
                  "-o %s: the points go to a .tsv, .obj or .ply file ('-': TSV on "
                  "standard output)",
                  arg);
        return false;
    }
    return true;
}

static void write_points(cli_output *out, path_format format, const double *xyz, size_t n,
                         geob_id i, geob_id j, double length)
{
    char x[CLI_NUMBER_SIZE], y[CLI_NUMBER_SIZE], z[CLI_NUMBER_SIZE];
    enum { P = CLI_ROUND_TRIP_DIGITS };
    if (format == PATH_TSV)
        cli_output_printf(out, "x\ty\tz\n");
    else if (format == PATH_OBJ)
        cli_output_printf(out, "# geobound path from vertex %u to vertex %u, length %s\n", i, j,
                          cli_number(x, length, P, CLI_NEAREST));
    else
        cli_output_printf(out,
                          "ply\nformat ascii 1.0\ncomment geobound path from vertex %u "
                          "to vertex %u\nelement vertex %zu\nproperty double x\nproperty "
                          "double y\nproperty double z\nelement edge %zu\nproperty int "
                          "vertex1\nproperty int vertex2\nend_header\n",
                          i, j, n, n ? n - 1 : 0);
    for (size_t k = 0; k < n; k++)
        cli_output_printf(out,
                          format == PATH_TSV   ? "%s\t%s\t%s\n"
                          : format == PATH_OBJ ? "v %s %s %s\n"
                                               : "%s %s %s\n",
                          cli_number(x, xyz[3 * k], P, CLI_NEAREST),
                          cli_number(y, xyz[3 * k + 1], P, CLI_NEAREST),
                          cli_number(z, xyz[3 * k + 2], P, CLI_NEAREST));
    if (format == PATH_OBJ && n > 1) {
        cli_output_printf(out, "l");
        for (size_t k = 0; k < n; k++)
            cli_output_printf(out, " %zu", k + 1);
        cli_output_printf(out, "\n");
    }
    for (size_t k = 0; format == PATH_PLY && k + 1 < n; k++)
        cli_output_printf(out, "%zu %zu\n", k, k + 1);
}

/* The picture's views: the first from the path's side (its points' mean, away from the
 * mesh's centre), the others turned from it about the mesh's longest axis. */
static void path_view_dirs(const geob_mesh *mesh, const double *xyz, size_t n_points, int n_views,
                           double *dirs)
{
    size_t nv = geob_mesh_n_verts(mesh);
    const double *x = geob_mesh_coords(mesh);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < nv; v++)
        for (int i = 0; i < 3; i++) {
            lo[i] = fmin(lo[i], x[3 * v + i]);
            hi[i] = fmax(hi[i], x[3 * v + i]);
        }
    double d[3] = {0, 0, 0};
    for (size_t k = 0; k < n_points; k++)
        for (int i = 0; i < 3; i++)
            d[i] += xyz[3 * k + i] / (double)n_points - 0.5 * (lo[i] + hi[i]) / (double)n_points;
    int axis = 0;
    for (int i = 1; i < 3; i++)
        if (hi[i] - lo[i] > hi[axis] - lo[axis])
            axis = i;
    if (!(fabs(d[0]) + fabs(d[1]) + fabs(d[2]) > 0))
        d[(axis + 1) % 3] = 1.0; /* the path about the centre: a side view */
    int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int k = 0; k < n_views; k++) {
        double t = PATH_TURN * k / n_views, c = cos(t), s = sin(t);
        dirs[3 * k + axis] = d[axis];
        dirs[3 * k + a] = c * d[a] - s * d[b];
        dirs[3 * k + b] = s * d[a] + c * d[b];
    }
}

/* The exact path from i to j on mesh: its points into *xyz (malloc'd, the caller frees)
 * and *info. False after saying why. */
static bool find_path(const geob_mesh *mesh, geob_id i, geob_id j, bool filled, double **xyz,
                      geob_exact_path_info *info)
{
    bool found = false;
    geob_exact_workspace *ws = NULL;
    size_t nv = geob_mesh_n_verts(mesh);
    double *dist = malloc((nv + 1) * sizeof *dist);
    geob_status st;
    *xyz = NULL;
    if (!dist) {
        cli_error(CLI_FAILED, "path: no memory for %zu vertices", nv);
        goto done;
    }
    if ((st = geob_exact_workspace_create(mesh, &ws)) ||
        (st = geob_exact_distance(mesh, i, NULL, ws, dist, NULL, NULL)) ||
        (st = geob_exact_path(mesh, ws, j, NULL, 0, info))) {
        cli_fail_status(st, "path");
        goto done;
    }
    if (info->n_points == 0) {
        cli_error(CLI_FAILED,
                  "path: vertex %u cannot be reached from vertex %u: another "
                  "component%s",
                  j, i, filled ? "" : " (--filled follows the patches)");
        goto done;
    }
    if (!(*xyz = malloc(3 * info->n_points * sizeof **xyz))) {
        cli_error(CLI_FAILED, "path: no memory for %zu points", info->n_points);
        goto done;
    }
    if ((st = geob_exact_path(mesh, ws, j, *xyz, info->n_points, info))) {
        cli_fail_status(st, "path");
        goto done;
    }
    found = true;
done:
    if (!found) {
        free(*xyz);
        *xyz = NULL;
    }
    free(dist);
    geob_exact_workspace_free(ws);
    return found;
}

/* The picture of the path into an open output: the scan grey, patches (vertices from
 * n_scan on) orange, the path drawn, i ringed, each view facing a part of the path. False
 * after saying why. */
static bool write_picture(cli_output *file, const geob_mesh *mesh, size_t n_scan, const double *xyz,
                          size_t n_points, geob_id i, geob_id j, const cli_picture_size *picture)
{
    size_t nv = geob_mesh_n_verts(mesh);
    uint8_t *rgb = malloc(3 * (nv + 1));
    if (!rgb) {
        cli_error(CLI_FAILED, "path: no memory for %zu vertices", nv);
        return false;
    }
    for (size_t v = 0; v < nv; v++)
        memcpy(rgb + 3 * v, v < n_scan ? cli_scan_rgb : cli_patch_rgb, 3);
    char title[160];
    snprintf(title, sizeof title, "the shortest path from vertex %u (ringed) to %u", i, j);
    geob_render_options ro;
    geob_render_options_init(&ro);
    ro.title = title;
    ro.polyline = xyz;
    ro.n_polyline = n_points;
    ro.marker = i;
    if (picture->views)
        ro.n_views = picture->views;
    double dirs[3 * 6];
    path_view_dirs(mesh, xyz, n_points, ro.n_views, dirs);
    ro.view_dirs = dirs;
    if (picture->size)
        ro.width = ro.height = picture->size;
    bool ok = cli_output_png(file, mesh, rgb, &ro);
    free(rgb);
    return ok;
}

int cmd_path(int argc, char **argv)
{
    static const struct option opts[] = {{"filled", no_argument, NULL, OPT_FILLED},
                                         {NULL, 0, NULL, 0}};
    cli_args asked = {.takes = CLI_TAKES_OUTPUT | CLI_TAKES_PNG | CLI_TAKES_PICTURE |
                               CLI_TAKES_NONMANIFOLD};
    bool filled;
    int stop = cli_flag_options(argc, argv, "path", opts, &asked, &filled);
    if (stop >= 0)
        return stop;
    if (argc - optind != 3)
        return cli_usage("path", "a MESH or FORM and two vertex ids I J are needed");
    path_format format;
    if (!path_format_of(asked.out_arg, &format))
        return CLI_USAGE;
    const char *outs[] = {asked.out_arg, asked.png_arg};
    const bool binary[] = {false, true};
    if (!cli_outputs_ok("path", outs, binary, 2))
        return CLI_USAGE;
    const char *model_path = argv[optind], *out_path = cli_output_path(asked.out_arg);
    const char *png_path = cli_output_path(asked.png_arg);
    int code = CLI_FAILED;
    geob_form *form = NULL;
    geob_mesh *scan = NULL;
    double *xyz = NULL;
    cli_output files[2]; /* the points and the picture, committed together */
    size_t n_files = 0;
    if (!cli_check_output(out_path, "path") || !cli_check_output(png_path, "path"))
        goto done;
    /* a mesh is filled only when asked: the path on the scan needs no fill */
    if (cli_is_form_file(model_path) || filled) {
        if (!(form = cli_load_model(model_path, NULL, asked.allow_nonmanifold, "path")))
            goto done;
    } else if (!(scan = cli_read_mesh(model_path, asked.allow_nonmanifold, "path"))) {
        goto done;
    }
    const geob_fill *fill = form ? geob_form_fill(form) : NULL;
    if (filled && !fill) {
        cli_error(CLI_FAILED, "path: %s: --filled, but the form was built without a fill",
                  model_path);
        goto done;
    }
    const geob_mesh *on_scan = form ? geob_form_mesh(form) : scan;
    const geob_mesh *mesh = filled ? geob_fill_mesh(fill) : on_scan;
    size_t n_scan = geob_mesh_n_verts(on_scan);
    geob_id i, j;
    if (!cli_parse_id(argv[optind + 1], n_scan, "path: I", &i) ||
        !cli_parse_id(argv[optind + 2], n_scan, "path: J", &j)) {
        code = CLI_USAGE;
        goto done;
    }
    geob_exact_path_info info;
    if (!find_path(mesh, i, j, filled, &xyz, &info))
        goto done;
    if (out_path) {
        if (!cli_output_open(&files[n_files], out_path))
            goto done;
        write_points(&files[n_files++], format, xyz, info.n_points, i, j, info.length);
    }
    if (png_path &&
        (!cli_output_open(&files[n_files], png_path) ||
         !write_picture(&files[n_files++], mesh, n_scan, xyz, info.n_points, i, j, &asked.picture)))
        goto done;
    if (!cli_outputs_commit(files, n_files))
        goto done;
    char length[CLI_NUMBER_SIZE];
    /* the summary on stdout, unless an output goes there */
    bool stdout_taken = (asked.out_arg && !strcmp(asked.out_arg, "-")) ||
                        (asked.png_arg && !strcmp(asked.png_arg, "-"));
    if (!stdout_taken)
        printf("path %u -> %u on the %s: length %s, %u segments, %u along a rim, %zu points\n", i,
               j, filled ? "filled scan" : "scan",
               cli_number(length, info.length, CLI_ROUND_TRIP_DIGITS, CLI_NEAREST), info.n_edges,
               info.n_rim, info.n_points);
    if (out_path)
        cli_note("  wrote %s\n", cli_output_name(asked.out_arg));
    if (png_path)
        cli_note("  wrote %s\n", cli_output_name(asked.png_arg));
    code = CLI_OK;
done:
    cli_outputs_abandon(files, n_files);
    free(xyz);
    geob_form_free(form);
    geob_mesh_free(scan);
    return code;
}
