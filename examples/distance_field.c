/*
 * The estimated geodesic distance from one vertex to every vertex of a scan, with its
 * bounds, written as a coloured PLY and pictured as a PNG.
 *
 *   distance_field FORM SOURCE OUT.ply OUT.png
 *
 * FORM is a canonical form made by `geobound build` (or geob_form_save). The PLY holds
 * per vertex the estimate, the lower and upper bounds and the colour of the estimate;
 * the PNG shows the scan from three sides with a colour bar.
 */
#include <geobound.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: %s FORM SOURCE OUT.ply OUT.png\n", argv[0]);
        return 2;
    }
    geob_form *form = NULL;
    double *est = NULL, *lo = NULL, *hi = NULL;
    uint8_t *rgb = NULL;
    int code = 1;
    if (geob_form_load(argv[1], &form) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    const geob_mesh *mesh = geob_form_mesh(form);
    size_t n = geob_mesh_n_verts(mesh);
    long source = atol(argv[2]);
    if (source < 0 || (size_t)source >= n) {
        fprintf(stderr, "source %ld: the form's mesh has vertices 0..%zu\n", source, n - 1);
        goto done;
    }
    est = malloc(n * sizeof *est);
    lo = malloc(n * sizeof *lo);
    hi = malloc(n * sizeof *hi);
    rgb = malloc(3 * n);
    if (!est || !lo || !hi || !rgb) {
        fprintf(stderr, "out of memory\n");
        goto done;
    }
    if (geob_query_field(form, (geob_id)source, NULL, NULL, est, lo, hi) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    double far = 0;
    for (size_t v = 0; v < n; v++)
        if (isfinite(hi[v]))
            far = fmax(far, est[v]);
    geob_colormap(est, n, 0.0, far, rgb);

    const char *names[] = {"estimate", "lower", "upper"};
    const double *values[] = {est, lo, hi};
    geob_ply_options po;
    geob_ply_options_init(&po);
    po.n_scalars = 3;
    po.scalar_names = names;
    po.scalars = values;
    po.rgb = rgb;
    geob_render_options ro;
    geob_render_options_init(&ro);
    ro.title = "estimated geodesic distance";
    ro.bar_lo = 0;
    ro.bar_hi = far;
    ro.bar_label = "estimate";
    if (geob_mesh_write_ply(mesh, argv[3], &po) != GEOB_OK ||
        geob_render_png(mesh, rgb, argv[4], &ro) != GEOB_OK) {
        fprintf(stderr, "%s\n", geob_errmsg());
        goto done;
    }
    printf("field from vertex %ld: farthest estimate %.4f; wrote %s and %s\n", source, far, argv[3],
           argv[4]);
    code = 0;
done:
    free(est);
    free(lo);
    free(hi);
    free(rgb);
    geob_form_free(form);
    return code;
}
