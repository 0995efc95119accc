/*
 * geobound fill MESH -o FILLED.ply [--png PICTURE.png] [--allow-nonmanifold]: the mesh
 * with its holes filled (geob_fill_create()). The PLY has the scan's vertices first,
 * with their ids, then the patches'; a per-vertex scalar `patch` (0 scan, 1 patch) and
 * colours (scan light grey, patches orange) mark them. stderr gets one line per loop:
 * its rim edges, the vertices added, filled or why not. A mesh without holes is
 * written unchanged, saying "nothing to fill".
 */
#include "cli.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Colours: the scan light grey, patches orange, so that patches stand out in grey too. */
static const uint8_t scan_rgb[3] = {200, 200, 200};
static const uint8_t patch_rgb[3] = {230, 120, 30};

static double seconds_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int cmd_fill(int argc, char **argv)
{
    const char *path = NULL, *out_path = NULL, *png_path = NULL;
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    for (int a = 1; a < argc; a++) {
        const char *arg = argv[a];
        bool has_value = a + 1 < argc;
        if (strcmp(arg, "-o") == 0 && has_value)
            out_path = argv[++a];
        else if (strcmp(arg, "--png") == 0 && has_value)
            png_path = argv[++a];
        else if (strcmp(arg, "--allow-nonmanifold") == 0)
            mo.allow_nonmanifold = 1;
        else if (arg[0] == '-' && arg[1])
            return cli_error(CLI_USAGE, "fill: unknown option '%s'%s", arg,
                             has_value ? "" : " (or its value is missing)");
        else if (!path)
            path = arg;
        else
            return cli_error(CLI_USAGE, "fill: one mesh at a time ('%s' and '%s')", path, arg);
    }
    if (!path || !out_path)
        return cli_error(CLI_USAGE, "usage: geobound fill MESH -o FILLED.ply [--png PICTURE.png] "
                         "[--allow-nonmanifold]");

    int code = CLI_FAILED;
    geob_mesh *scan = NULL;
    geob_fill *fill = NULL;
    double *patch = NULL;
    uint8_t *rgb = NULL;
    geob_status st = GEOB_OK;
    /* before any work: both outputs can be written */
    if (!cli_check_output(out_path, "fill") || !cli_check_output(png_path, "fill"))
        goto done;
    if ((st = geob_mesh_read(path, &mo, &scan))) {
        code = cli_fail_status(st, "fill");
        goto done;
    }
    double t0 = seconds_now();
    if ((st = geob_fill_create(scan, NULL, &fill))) {
        code = cli_fail_status(st, "fill");
        goto done;
    }
    double seconds = seconds_now() - t0;
    const geob_mesh *filled = geob_fill_mesh(fill);
    size_t n_loops = geob_fill_n_loops(fill), n_scan = geob_fill_n_scan_verts(fill);
    size_t n = geob_mesh_n_verts(filled);
    if (n_loops == 0)
        fprintf(stderr, "%s: no rim loops: nothing to fill\n", path);
    else
        fprintf(stderr, "%s: %zu of %zu rim loops filled in %.3f s: %zu vertices and %zu faces "
                "added\n", path, geob_fill_n_filled(fill), n_loops, seconds, n - n_scan,
                geob_mesh_n_faces(filled) - geob_fill_n_scan_faces(fill));
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop r;
        geob_fill_loop_report(fill, k, &r);
        if (r.filled)
            fprintf(stderr, "  loop %-4zu %6zu rim edges  %6zu vertices added  filled\n", r.loop,
                    r.n_rim_edges, r.n_verts_added);
        else
            fprintf(stderr, "  loop %-4zu %6zu rim edges  %6zu vertices added  open: %s\n",
                    r.loop, r.n_rim_edges, r.n_verts_added, r.reason);
    }

    patch = malloc((n + 1) * sizeof *patch);
    rgb = malloc(3 * (n + 1));
    if (!patch || !rgb) {
        cli_error(CLI_FAILED, "fill: out of memory for %zu vertices", n);
        goto done;
    }
    for (size_t v = 0; v < n; v++) {
        patch[v] = v >= n_scan;
        memcpy(rgb + 3 * v, v >= n_scan ? patch_rgb : scan_rgb, 3);
    }
    const char *names[] = {"patch"};
    const double *scalars[] = {patch};
    geob_ply_options po;
    geob_ply_options_init(&po);
    po.n_scalars = 1;
    po.scalar_names = names;
    po.scalars = scalars;
    po.rgb = rgb;
    po.comment = "geobound fill: scan vertices first (same ids), then patch vertices (patch = 1)";
    if ((st = cli_write_ply(filled, out_path, &po))) {
        code = cli_fail_status(st, "fill");
        goto done;
    }
    if (png_path) {
        geob_render_options ro;
        geob_render_options_init(&ro);
        ro.title = "holes filled: patches in orange";
        if ((st = cli_render_png(filled, rgb, png_path, &ro))) {
            code = cli_fail_status(st, "fill");
            goto done;
        }
    }
    code = CLI_OK;
done:
    free(rgb);
    free(patch);
    geob_fill_free(fill);
    geob_mesh_free(scan);
    return code;
}
