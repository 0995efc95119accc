/*
 * geobound fill MESH -o FILLED.ply [--png PICTURE.png] [--allow-nonmanifold]
 * [--refuse-crossing]: the mesh
 * with its holes filled (geob_fill_create()). The PLY has the scan's vertices first,
 * with their ids, then the patches'; a per-vertex scalar `patch` (0 scan, 1 patch) and
 * colours (scan light grey, patches orange) mark them. stderr gets one line per loop:
 * its rim edges, the vertices added, filled or why not. A mesh without holes is
 * written unchanged, saying "nothing to fill".
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A patch seen from its side: its faces' area-weighted normal, turned away from the
 * mesh's centre, and the area. */
typedef struct patch_view {
    double dir[3], area;
} patch_view;

static int larger_area_first(const void *a, const void *b)
{
    double x = ((const patch_view *)a)->area, y = ((const patch_view *)b)->area;
    return x > y ? -1 : x < y;
}

/* Directions the picture's views look from, one a patch, the largest patches first,
 * at most max_views; the count, 0 without patches (or without memory: the default
 * views then). The patches are the connected groups of added faces. */
static int patch_view_dirs(const geob_mesh *filled, size_t n_scan_faces, int max_views,
                           double *dirs)
{
    size_t nv = geob_mesh_n_verts(filled), nf = geob_mesh_n_faces(filled);
    const double *x = geob_mesh_coords(filled);
    const geob_id *faces = geob_mesh_faces(filled);
    if (nf <= n_scan_faces)
        return 0;
    /* the groups: union-find over the vertices of added faces */
    geob_id *parent = malloc((nv + 1) * sizeof *parent);
    patch_view *views = calloc(nv + 1, sizeof *views);
    if (!parent || !views) {
        free(parent);
        free(views);
        return 0;
    }
    for (size_t v = 0; v < nv; v++)
        parent[v] = (geob_id)v;
    for (size_t f = n_scan_faces; f < nf; f++)
        for (int c = 1; c < 3; c++) {
            geob_id a = faces[3 * f], b = faces[3 * f + c];
            while (parent[a] != a)
                a = parent[a] = parent[parent[a]];
            while (parent[b] != b)
                b = parent[b] = parent[parent[b]];
            parent[a < b ? b : a] = a < b ? a : b;
        }
    double centre[3] = {0, 0, 0}, centroid[3];
    for (size_t v = 0; v < nv; v++)
        for (int i = 0; i < 3; i++)
            centre[i] += x[3 * v + i] / (double)nv;
    for (size_t f = n_scan_faces; f < nf; f++) {
        const double *p = x + 3 * (size_t)faces[3 * f], *q = x + 3 * (size_t)faces[3 * f + 1],
                     *r = x + 3 * (size_t)faces[3 * f + 2];
        double u[3], w[3], n[3];
        for (int i = 0; i < 3; i++) {
            u[i] = q[i] - p[i];
            w[i] = r[i] - p[i];
            centroid[i] = (p[i] + q[i] + r[i]) / 3 - centre[i];
        }
        n[0] = u[1] * w[2] - u[2] * w[1];
        n[1] = u[2] * w[0] - u[0] * w[2];
        n[2] = u[0] * w[1] - u[1] * w[0];
        /* faces of one patch may face either way (scans are not oriented): each turned
         * away from the centre before it is summed */
        double side = n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2] < 0 ? -1 : 1;
        geob_id g = faces[3 * f];
        while (parent[g] != g)
            g = parent[g];
        for (int i = 0; i < 3; i++)
            views[g].dir[i] += side * n[i];
        views[g].area += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    qsort(views, nv, sizeof *views, larger_area_first);
    int n = 0;
    for (size_t g = 0; g < nv && n < max_views && views[g].area > 0; g++) {
        double len = sqrt(views[g].dir[0] * views[g].dir[0] + views[g].dir[1] * views[g].dir[1] +
                          views[g].dir[2] * views[g].dir[2]);
        if (!(len > 0))
            continue;
        memcpy(dirs + 3 * n++, views[g].dir, sizeof views[g].dir);
    }
    free(parent);
    free(views);
    return n;
}

/* What the fill did, on stderr: the summary (unless quiet), and a line a loop (an open
 * loop's even when quiet, with its reason). */
static void report_fill(const char *path, const geob_fill *fill, double seconds)
{
    const geob_mesh *filled = geob_fill_mesh(fill);
    size_t n_loops = geob_fill_n_loops(fill), n_scan = geob_fill_n_scan_verts(fill);
    size_t n = geob_mesh_n_verts(filled);
    if (n_loops == 0)
        cli_note("%s: no rim loops: nothing to fill\n", path);
    else
        cli_note("%s: %zu of %zu rim loops filled in %.3f s: %zu vertices and %zu faces "
                 "added\n",
                 path, geob_fill_n_filled(fill), n_loops, seconds, n - n_scan,
                 geob_mesh_n_faces(filled) - geob_fill_n_scan_faces(fill));
    if (geob_fill_n_fins(fill))
        cli_note("  %zu of the loops left open are fins, not holes: left alone\n",
                 geob_fill_n_fins(fill));
    if (geob_fill_n_crossing(fill))
        cli_note("  %zu of the loops filled have a patch that crosses the scan or itself: "
                 "kept (--refuse-crossing leaves them open)\n",
                 geob_fill_n_crossing(fill));
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop r;
        geob_fill_loop_report(fill, k, &r);
        size_t n_pairs;
        const char *first;
        geob_fill_loop_crossings(fill, k, &n_pairs, &first);
        size_t joined = geob_fill_loop_joined(fill, k);
        if (joined != GEOB_FILL_NO_LOOP)
            cli_note("  loop %-4zu %6zu rim edges  %6zu vertices added  filled, joined to loop "
                     "%zu by one patch (the two bound one missing region)%s\n",
                     r.loop, r.n_rim_edges, r.n_verts_added, joined,
                     n_pairs ? "; it crosses the scan or itself" : "");
        else if (r.filled && n_pairs)
            cli_note("  loop %-4zu %6zu rim edges  %6zu vertices added  filled; its patch "
                     "crosses in %zu face pairs (%s)\n",
                     r.loop, r.n_rim_edges, r.n_verts_added, n_pairs, first);
        else if (r.filled)
            cli_note("  loop %-4zu %6zu rim edges  %6zu vertices added  filled\n", r.loop,
                     r.n_rim_edges, r.n_verts_added);
        else
            fprintf(stderr, "  loop %-4zu %6zu rim edges  %6zu vertices added  open: %s\n", r.loop,
                    r.n_rim_edges, r.n_verts_added, r.reason);
    }
}

/* The filled mesh into out_path (scan vertices light grey, patches orange, a `patch`
 * scalar) and its picture into png_path (NULL: none), committed as a set; false after
 * saying why. */
static bool write_filled(const geob_fill *fill, const char *out_path, const char *png_path,
                         const cli_picture_size *picture)
{
    const geob_mesh *filled = geob_fill_mesh(fill);
    size_t n_scan = geob_fill_n_scan_verts(fill), n = geob_mesh_n_verts(filled);
    bool ok = false;
    cli_output files[2]; /* the PLY and the PNG, committed together */
    size_t n_files = 0;
    double *patch = malloc((n + 1) * sizeof *patch);
    uint8_t *rgb = malloc(3 * (n + 1));
    if (!patch || !rgb) {
        cli_error(CLI_FAILED, "fill: out of memory for %zu vertices", n);
        goto done;
    }
    for (size_t v = 0; v < n; v++) {
        patch[v] = v >= n_scan;
        memcpy(rgb + 3 * v, v >= n_scan ? cli_patch_rgb : cli_scan_rgb, 3);
    }
    const char *names[] = {"patch"};
    const double *scalars[] = {patch};
    /* the outputs as a set: both written in full before either replaces a file */
    if (!cli_output_open(&files[n_files], out_path) ||
        !cli_output_ply(&files[n_files++], filled,
                        "geobound fill: scan vertices first (same ids), then patch vertices "
                        "(patch = 1)",
                        rgb, 1, names, scalars))
        goto done;
    if (png_path) {
        /* each view from one patch's side, the largest first: the patches are what the
         * picture is for (a hole under a bust is not seen from the side) */
        geob_render_options ro;
        geob_render_options_init(&ro);
        double dirs[3 * 6];
        int max_views = picture->views ? picture->views : ro.n_views;
        int n_dirs = patch_view_dirs(filled, geob_fill_n_scan_faces(fill), max_views, dirs);
        if (n_dirs) {
            ro.view_dirs = dirs;
            ro.n_views = n_dirs;
        } else if (picture->views) {
            ro.n_views = picture->views;
        }
        if (picture->size)
            ro.width = ro.height = picture->size;
        ro.title = n_dirs ? "patches in orange, each seen from its side"
                          : "holes filled: patches in orange";
        if (!cli_output_open(&files[n_files], png_path) ||
            !cli_output_png(&files[n_files++], filled, rgb, &ro))
            goto done;
    }
    ok = cli_outputs_commit(files, n_files);
done:
    cli_outputs_abandon(files, n_files);
    free(rgb);
    free(patch);
    return ok;
}

int cmd_fill(int argc, char **argv)
{
    static const struct option opts[] = {{"refuse-crossing", no_argument, NULL,
                                          OPT_REFUSE_CROSSING},
                                         {NULL, 0, NULL, 0}};
    cli_args asked = {.takes = CLI_TAKES_OUTPUT | CLI_TAKES_PNG | CLI_TAKES_PICTURE |
                               CLI_TAKES_NONMANIFOLD};
    bool refuse_crossing;
    int stop = cli_flag_options(argc, argv, "fill", opts, &asked, &refuse_crossing);
    if (stop >= 0)
        return stop;
    const char *path = cli_one_input(argc, argv, "fill", "a MESH", "mesh");
    if (!path)
        return CLI_USAGE;
    if (!asked.out_arg)
        return cli_usage("fill", "-o FILLED.ply is needed: where to write the filled mesh");
    const char *out_path = cli_output_path(asked.out_arg);
    const char *png_path = cli_output_path(asked.png_arg);
    const char *outs[] = {asked.out_arg, asked.png_arg};
    const bool binary[] = {true, true};
    if (!cli_outputs_ok("fill", outs, binary, 2))
        return CLI_USAGE;

    int code = CLI_FAILED;
    geob_mesh *scan = NULL;
    geob_fill *fill = NULL;
    /* before any work: both outputs can be written */
    if (!cli_check_output(out_path, "fill") || !cli_check_output(png_path, "fill"))
        goto done;
    if (!(scan = cli_read_mesh(path, asked.allow_nonmanifold, "fill")))
        goto done;
    cli_progress bar;
    cli_progress_init(&bar);
    geob_fill_options fo;
    geob_fill_options_init(&fo);
    fo.progress = cli_progress_report;
    fo.progress_user = &bar;
    fo.keep_crossing = !refuse_crossing;
    double t0 = cli_seconds();
    geob_status st = geob_fill_create(scan, &fo, &fill);
    cli_progress_end(&bar);
    if (st) {
        code = cli_fail_status(st, "fill");
        goto done;
    }
    report_fill(path, fill, cli_seconds() - t0);
    geob_mesh_free(scan); /* the fill holds all the outputs need */
    scan = NULL;
    if (write_filled(fill, out_path, png_path, &asked.picture))
        code = CLI_OK;
done:
    geob_fill_free(fill);
    geob_mesh_free(scan);
    return code;
}
