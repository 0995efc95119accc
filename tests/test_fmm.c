/*
 * Fast marching against analytic geodesics: planes (regular, jittered, obtuse), the
 * sphere and the cylinder under refinement, a plane with a square hole (distances and
 * rim counts); invariants; the many-sources call; errors and allocation failures; and
 * the exact geodesics of the evaluation cases of ../shared/eval, with fast marching's
 * largest excess within the bounds' slack (skipped where they are missing, failed
 * under CI: tests/check.h).
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"
#include "fmm/fmm.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct field {
    size_t n;
    double *dist;
    uint32_t *m, *m_h;
} field;

static field march(const geob_mesh *mesh, geob_id source, geob_fmm_update update, int unfold)
{
    field f = {.n = geob_mesh_n_verts(mesh)};
    f.dist = malloc(f.n * sizeof *f.dist);
    f.m = malloc(f.n * sizeof *f.m);
    f.m_h = malloc(f.n * sizeof *f.m_h);
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.update = update;
    o.unfold_obtuse = unfold;
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(mesh, &ws);
    geob_status st = geob_fmm_distance(mesh, source, &o, ws, f.dist, f.m, f.m_h);
    if (st)
        printf("FAIL march: %s\n", geob_errmsg());
    geob_fmm_workspace_free(ws);
    return f;
}

static void field_free(field *f)
{
    free(f->dist);
    free(f->m);
    free(f->m_h);
}

static double euclid(const double *p, const double *q)
{
    return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                (p[2] - q[2]) * (p[2] - q[2]));
}

/* Largest and mean |fmm - exact| over vertices farther than `skip` from the source. */
typedef struct errors {
    double max, mean, max_rel;
    size_t n;
} errors;

static errors plane_errors(const geob_mesh *mesh, geob_id source, const field *f, double skip)
{
    const double *x = geob_mesh_coords(mesh);
    errors e = {0};
    for (size_t v = 0; v < f->n; v++) {
        double exact = euclid(x + 3 * v, x + 3 * source);
        if (exact <= skip)
            continue;
        double err = fabs(f->dist[v] - exact);
        e.max = fmax(e.max, err);
        e.max_rel = fmax(e.max_rel, err / exact);
        e.mean += err;
        e.n++;
    }
    e.mean /= (double)(e.n ? e.n : 1);
    return e;
}

static void test_plane(void)
{
    printf("-- plane\n");
    /* 41 x 41 regular grid on [0, 2]^2, cell 0.05, source in the middle */
    geob_mesh *grid = shape_grid(41, 41, 2.0, 2.0, 0.0, 1, 1);
    const double centre[3] = {1, 1, 0};
    geob_id s = shape_nearest_vertex(grid, centre[0], centre[1], centre[2]);
    field f = march(grid, s, GEOB_FMM_POINT_SOURCE, 1);
    errors e = plane_errors(grid, s, &f, 0);
    /* the point-source update reconstructs the source exactly from exact values, so on
     * a plane only rounding remains (values ~1, 1e-13 leaves room for 1e3 roundings) */
    CHECK(e.max < 1e-12,
          "regular grid, point source: max |fmm - euclid| = %.3g (< 1e-12: exact "
          "up to rounding)",
          e.max);
    field fp = march(grid, s, GEOB_FMM_PLANAR, 1);
    errors ep = plane_errors(grid, s, &fp, 0);
    /* first order: the planar front's error grows like h log(r / h); h = 0.05 */
    CHECK(ep.max < 0.5 * 0.05 && ep.max > 1e-4,
          "regular grid, planar (Kimmel-Sethian): max error %.4f, mean %.4f (first order: "
          "between 1e-4 and h/2 = 0.025)",
          ep.max, ep.mean);
    field_free(&f);
    field_free(&fp);
    geob_mesh_free(grid);

    /* jittered grid: irregular triangles, some obtuse */
    geob_mesh *jit = shape_grid(41, 41, 2.0, 2.0, 0.3, 0, 7);
    s = shape_nearest_vertex(jit, centre[0], centre[1], centre[2]);
    f = march(jit, s, GEOB_FMM_POINT_SOURCE, 1);
    e = plane_errors(jit, s, &f, 0);
    CHECK(e.max_rel < 1e-3,
          "jittered grid, point source: max error %.3g, max relative %.3g "
          "(< 1e-3; exact where some stencil sees the source, else an edge step)",
          e.max, e.max_rel);
    fp = march(jit, s, GEOB_FMM_PLANAR, 1);
    ep = plane_errors(jit, s, &fp, 0);
    CHECK(ep.max < 0.025, "jittered grid, planar: max error %.4f (< h/2 = 0.025)", ep.max);
    field_free(&f);
    field_free(&fp);
    geob_mesh_free(jit);
}

static void test_obtuse(void)
{
    printf("-- obtuse triangles: unfolding against the acute-only update\n");
    /* rows 0.02 apart, vertices 0.1 apart: every triangle has a 136-degree angle */
    geob_mesh *strip = shape_obtuse_strip(41, 101, 0.1, 0.02);
    const double corner[3] = {0.3, 0.3, 0};
    geob_id s = shape_nearest_vertex(strip, corner[0], corner[1], corner[2]);
    for (int update = 0; update < 2; update++) {
        const char *name = update ? "planar" : "point source";
        field unf = march(strip, s, (geob_fmm_update)update, 1);
        field acute = march(strip, s, (geob_fmm_update)update, 0);
        errors eu = plane_errors(strip, s, &unf, 0.2);
        errors ea = plane_errors(strip, s, &acute, 0.2);
        CHECK(eu.mean < 0.5 * ea.mean,
              "%s: mean error with unfolding %.5f, acute-only %.5f (unfolding at least 2x better)",
              name, eu.mean, ea.mean);
        field_free(&unf);
        field_free(&acute);
    }
    geob_mesh_free(strip);
}

/* Geodesic error on the unit sphere at increasing refinement; the observed order is
 * log2 of the ratio of successive mean errors (h halves each level). */
static void test_sphere(void)
{
    printf("-- sphere: great-circle distances under refinement\n");
    for (int update = 0; update < 2; update++) {
        const char *name = update ? "planar" : "point source";
        double mean[3], max[3], h = 0;
        for (int level = 3; level <= 5; level++) {
            geob_mesh *sphere = shape_icosphere(level, 1.0);
            field f = march(sphere, 0, (geob_fmm_update)update, 1);
            const double *x = geob_mesh_coords(sphere);
            double sum = 0, worst = 0;
            for (size_t v = 0; v < f.n; v++) {
                double c = x[3 * v] * x[0] + x[3 * v + 1] * x[1] + x[3 * v + 2] * x[2];
                double exact = acos(fmax(-1.0, fmin(1.0, c)));
                double err = fabs(f.dist[v] - exact);
                sum += err;
                worst = fmax(worst, err);
            }
            mean[level - 3] = sum / (double)f.n;
            max[level - 3] = worst;
            h = geob_mesh_mean_edge_length(sphere);
            printf("     %s, level %d (%zu vertices, h %.4f): mean error %.5f, max %.5f\n", name,
                   level, f.n, h, mean[level - 3], worst);
            field_free(&f);
            geob_mesh_free(sphere);
        }
        /* the point-source update is first order here: every vertex is a cone point
         * whose unfolding overlaps itself; the planar update is first order with a
         * logarithmic factor from the point source, so it shows less */
        double order = log2(mean[1] / mean[2]), want = update ? 0.5 : 0.9;
        CHECK(mean[2] < mean[1] && mean[1] < mean[0] && order > want,
              "%s: mean error %.5f -> %.5f -> %.5f, observed order %.2f (> %.1f)", name, mean[0],
              mean[1], mean[2], order, want);
        CHECK(max[2] < h, "%s: max error at level 5 %.5f (< one edge, %.4f)", name, max[2], h);
    }
}

static void test_cylinder(void)
{
    printf("-- cylinder: unrolled distances under refinement\n");
    double mean[3];
    for (int r = 0; r < 3; r++) {
        size_t around = 32u << r, along = 25u << r;
        geob_mesh *cyl = shape_cylinder(around, along, 1.0, 3.0);
        geob_id s = (geob_id)((along / 2) * around); /* theta 0, half height */
        field f = march(cyl, s, GEOB_FMM_POINT_SOURCE, 1);
        const double *x = geob_mesh_coords(cyl);
        double sum = 0;
        for (size_t v = 0; v < f.n; v++) {
            double dtheta = fabs(atan2(x[3 * v + 1], x[3 * v]));
            double dz = x[3 * v + 2] - x[3 * s + 2];
            double exact = hypot(dtheta, dz); /* radius 1 */
            sum += fabs(f.dist[v] - exact);
        }
        mean[r] = sum / (double)f.n;
        field_free(&f);
        geob_mesh_free(cyl);
    }
    double order = log2(mean[1] / mean[2]);
    CHECK(mean[2] < mean[1] && mean[1] < mean[0] && order > 0.8,
          "cylinder, point source: mean error %.5f -> %.5f -> %.5f, observed order %.2f (> 0.8)",
          mean[0], mean[1], mean[2], order);
}

static void test_holed_plane(void)
{
    printf("-- plane with a square hole\n");
    /* [-2, 2]^2, 80 cells (h = 0.05), hole [-0.5, 0.5]^2; source below the hole */
    const double hole = 0.5, h = 0.05;
    geob_mesh *plane = shape_holed_plane(80, 2.0, hole);
    const double below[3] = {0.0, -1.5, 0};
    geob_id s = shape_nearest_vertex(plane, below[0], below[1], below[2]);
    field f = march(plane, s, GEOB_FMM_POINT_SOURCE, 1);
    const double *x = geob_mesh_coords(plane);
    double max_rel = 0, max_short = 0, max_front_rel = 0, max_shadow_rel = 0;
    size_t n_hug = 0, n_free = 0, wrong_hug = 0, wrong_free = 0, n_band = 0;
    for (size_t v = 0; v < f.n; v++) {
        if (!isfinite(f.dist[v]))
            continue; /* vertices inside the hole, unreferenced */
        double exact = square_hole_distance(x + 3 * s, x + 3 * v, hole);
        if (exact < 1e-12)
            continue;
        double rel = fabs(f.dist[v] - exact) / exact;
        max_rel = fmax(max_rel, rel);
        max_short = fmax(max_short, (exact - f.dist[v]) / exact);
        if (x[3 * v + 1] < -hole)
            max_front_rel = fmax(max_front_rel, rel);
        if (x[3 * v + 1] > hole && fabs(x[3 * v]) < hole)
            max_shadow_rel = fmax(max_shadow_rel, rel);
        /* counts: a path runs along a rim iff its analytic path has a side of the
         * square on it; vertices within two cells of the line where that changes are
         * left out (there both answers are within rounding of each other) */
        int hugs = square_hole_path_hugs(x + 3 * s, x + 3 * v, hole, 0.5 * h);
        int near_change = 0;
        for (int dx = -2; dx <= 2 && !near_change; dx++)
            for (int dy = -2; dy <= 2 && !near_change; dy++) {
                double q[3] = {x[3 * v] + dx * h, x[3 * v + 1] + dy * h, 0};
                if (fabs(q[0]) < hole - 1e-9 && fabs(q[1]) < hole - 1e-9)
                    continue;
                near_change = square_hole_path_hugs(x + 3 * s, q, hole, 0.5 * h) != hugs;
            }
        if (near_change) {
            n_band++;
            continue;
        }
        if (hugs) {
            n_hug++;
            wrong_hug += f.m_h[v] == 0;
        } else {
            n_free++;
            wrong_free += f.m_h[v] != 0;
        }
    }
    CHECK(max_short < 1e-9 && max_rel < 0.005,
          "holed plane: against the around-the-corner length, never shorter (worst %.2g) and at "
          "most 0.5%% longer (worst %.3f%%)",
          max_short, 100 * max_rel);
    CHECK(max_front_rel < 1e-9 && max_shadow_rel < 1e-9,
          "exact in front of the hole (%.2g) and in its shadow behind (%.2g); the excess sits in "
          "the wedges beside the shadow, where fronts from the source and from a corner meet",
          max_front_rel, max_shadow_rel);
    CHECK(n_hug > 100 && wrong_hug == 0,
          "m_h > 0 on every vertex whose path runs along a side: "
          "%zu of %zu wrong",
          wrong_hug, n_hug);
    CHECK(n_free > 1000 && wrong_free == 0,
          "m_h = 0 on every other vertex: %zu of %zu wrong "
          "(%zu within two cells of the change left out)",
          wrong_free, n_free, n_band);

    /* a point straight behind the hole: around one side, 2 * sqrt(0.5^2 + 1^2) + 1 */
    const double behind[3] = {0.0, 1.5, 0};
    geob_id t = shape_nearest_vertex(plane, behind[0], behind[1], behind[2]);
    double want = 2 * sqrt(0.25 + 1.0) + 1.0;
    CHECK_NEAR(f.dist[t], want, 1e-9, "distance from (0, -1.5) to (0, 1.5) around the hole");
    CHECK(f.m_h[t] == 20 && f.m[t] > f.m_h[t],
          "that path: %u edges, %u of them along the rim (the side of 20 edges)", f.m[t], f.m_h[t]);
    field_free(&f);
    geob_mesh_free(plane);
}

static void test_invariants(void)
{
    printf("-- invariants: symmetry, scaling, triangle inequality\n");
    geob_mesh *sphere = shape_icosphere(4, 1.0);
    size_t n = geob_mesh_n_verts(sphere);
    field a = march(sphere, 5, GEOB_FMM_POINT_SOURCE, 1);
    field b = march(sphere, 1000, GEOB_FMM_POINT_SOURCE, 1);
    CHECK(fabs(a.dist[1000] - b.dist[5]) < 1e-3 * a.dist[1000],
          "symmetry: d(5, 1000) = %.6f, d(1000, 5) = %.6f", a.dist[1000], b.dist[5]);
    double worst = 0;
    for (size_t v = 0; v < n; v++)
        worst = fmax(worst, a.dist[v] - (a.dist[1000] + b.dist[v]));
    CHECK(worst < 1e-3, "triangle inequality d(5, v) <= d(5, 1000) + d(1000, v): worst excess %.2g",
          worst);

    /* scaling the mesh by 2.385 scales every distance by 2.385 */
    const double *x = geob_mesh_coords(sphere);
    size_t nf = geob_mesh_n_faces(sphere);
    double *scaled = malloc(3 * n * sizeof *scaled);
    for (size_t k = 0; k < 3 * n; k++)
        scaled[k] = 2.385 * x[k];
    geob_mesh *big = NULL;
    geob_mesh_create(n, scaled, nf, geob_mesh_faces(sphere), NULL, &big);
    field c = march(big, 5, GEOB_FMM_POINT_SOURCE, 1);
    double ratio_err = 0;
    for (size_t v = 0; v < n; v++)
        if (a.dist[v] > 0)
            ratio_err = fmax(ratio_err, fabs(c.dist[v] / a.dist[v] - 2.385));
    CHECK(ratio_err < 1e-9, "scaling by 2.385: worst |ratio - 2.385| = %.2g", ratio_err);

    /* the march numbers vertices its own way inside: numbering the mesh backwards
     * must give the same field, vertex for vertex */
    double *reversed = malloc(3 * n * sizeof *reversed);
    geob_id *faces = malloc(3 * nf * sizeof *faces);
    for (size_t v = 0; v < n; v++)
        memcpy(reversed + 3 * (n - 1 - v), x + 3 * v, 3 * sizeof *x);
    for (size_t k = 0; k < 3 * nf; k++)
        faces[k] = (geob_id)(n - 1) - geob_mesh_faces(sphere)[k];
    geob_mesh *backwards = NULL;
    geob_mesh_create(n, reversed, nf, faces, NULL, &backwards);
    field r = march(backwards, (geob_id)(n - 1 - 5), GEOB_FMM_POINT_SOURCE, 1);
    double worst_rel = 0;
    size_t count_diff = 0;
    for (size_t v = 0; v < n; v++) {
        size_t w = n - 1 - v;
        if (a.dist[v] > 0)
            worst_rel = fmax(worst_rel, fabs(r.dist[w] - a.dist[v]) / a.dist[v]);
        count_diff += r.m[w] != a.m[v] || r.m_h[w] != a.m_h[v];
    }
    CHECK(worst_rel < 1e-12 && count_diff == 0,
          "vertices numbered backwards: worst relative difference %.2g, %zu counts differ",
          worst_rel, count_diff);
    field_free(&r);
    geob_mesh_free(backwards);
    free(reversed);
    free(faces);
    free(scaled);
    field_free(&a);
    field_free(&b);
    field_free(&c);
    geob_mesh_free(big);
    geob_mesh_free(sphere);
}

static int cancel_at_once(void *user, const geob_progress *p)
{
    (void)p;
    (*(int *)user)++;
    return 1;
}

static void test_many(void)
{
    printf("-- many sources\n");
    geob_mesh *sphere = shape_icosphere(4, 1.0);
    size_t n = geob_mesh_n_verts(sphere);
    const geob_id sources[] = {0, 17, 400, 1999, 2561};
    const geob_id targets[] = {3, 17, 900, 2561, 3};
    double dist[5 * 8], weight[5 * 8];
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.n_threads = 2;
    geob_status st = geob_fmm_distance_many(sphere, sources, 5, targets, 5, &o, dist, 8, weight, 8);
    CHECK(st == GEOB_OK, "distance_many on 2 threads: %s", geob_strerror(st));
    double worst = 0;
    for (int r = 0; r < 5; r++) {
        field f = march(sphere, sources[r], GEOB_FMM_POINT_SOURCE, 1);
        for (int c = 0; c < 5; c++) {
            worst = fmax(worst, fabs(dist[8 * r + c] - f.dist[targets[c]]));
            double w = f.m[targets[c]] ? 1.0 - (double)f.m_h[targets[c]] / f.m[targets[c]] : 1.0;
            worst = fmax(worst, fabs(weight[8 * r + c] - w));
        }
        field_free(&f);
    }
    CHECK(worst == 0, "rows equal single-source runs (stopping at the targets): worst diff %.3g",
          worst);
    CHECK(dist[8 * 1 + 1] == 0 && weight[8 * 1 + 1] == 1, "source to itself: 0, weight 1");

    /* 1 thread gives bit-identical rows */
    double dist1[5 * 8];
    o.n_threads = 1;
    geob_fmm_distance_many(sphere, sources, 5, targets, 5, &o, dist1, 8, NULL, 0);
    int same = 1;
    for (int r = 0; r < 5; r++)
        for (int c = 0; c < 5; c++)
            same &= dist1[8 * r + c] == dist[8 * r + c];
    CHECK(same, "1 and 2 threads give identical rows");

    /* all vertices as columns */
    double *all = malloc(2 * n * sizeof *all);
    st = geob_fmm_distance_many(sphere, sources, 2, NULL, n, NULL, all, n, NULL, 0);
    CHECK(st == GEOB_OK && all[0] == 0 && all[n + 17] == 0 && isfinite(all[n - 1]),
          "targets NULL: whole rows");
    free(all);

    /* errors */
    CHECK_STATUS(geob_fmm_distance_many(sphere, sources, 5, targets, 5, NULL, dist, 4, NULL, 0),
                 GEOB_EINVAL, "leading dimension 4");
    const geob_id bad[] = {1, 99999};
    CHECK_STATUS(geob_fmm_distance_many(sphere, bad, 2, targets, 5, NULL, dist, 8, NULL, 0),
                 GEOB_EINVAL, "source 1 is vertex 99999");
    CHECK_STATUS(geob_fmm_distance_many(sphere, sources, 5, bad, 2, NULL, dist, 8, NULL, 0),
                 GEOB_EINVAL, "target 1 is vertex 99999");
    CHECK_STATUS(geob_fmm_distance_many(sphere, sources, 5, NULL, 5, NULL, dist, 8, NULL, 0),
                 GEOB_EINVAL, "targets is NULL");

    /* cancel from the progress callback, reported after every source */
    size_t n_src = 400;
    geob_id *many = malloc(n_src * sizeof *many);
    double *rows = malloc(n_src * 5 * sizeof *rows);
    for (size_t r = 0; r < n_src; r++)
        many[r] = (geob_id)(r * 6 % n);
    int calls = 0;
    geob_fmm_options_init(&o);
    o.progress = cancel_at_once;
    o.progress_user = &calls;
    o.progress_interval = 0;
    o.stop_at_targets = 0;
    o.n_threads = 1;
    st = geob_fmm_distance_many(sphere, many, n_src, targets, 5, &o, rows, 5, NULL, 0);
    CHECK(st == GEOB_ECANCELED && calls == 1 && strstr(geob_errmsg(), "canceled after"),
          "cancel at the first report: %s after %d callback calls (%s)", geob_strerror(st), calls,
          geob_errmsg());
    free(many);
    free(rows);
    geob_mesh_free(sphere);
}

static void test_components_and_stops(void)
{
    printf("-- components, stop radius, bad calls\n");
    /* two triangles that share nothing */
    const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0};
    const geob_id faces[] = {0, 1, 2, 3, 4, 5};
    geob_mesh *two = NULL;
    CHECK_STATUS(geob_mesh_create(6, xyz, 2, faces, NULL, &two), GEOB_OK, NULL);
    field f = march(two, 0, GEOB_FMM_POINT_SOURCE, 1);
    CHECK(isinf(f.dist[4]) && f.m[4] == 0 && f.dist[1] == 1.0,
          "other component: inf with counts 0 (d(0,1) = %g, d(0,4) = %g)", f.dist[1], f.dist[4]);
    double d[2], w[2];
    const geob_id src[] = {0}, tgt[] = {2, 5};
    geob_fmm_distance_many(two, src, 1, tgt, 2, NULL, d, 2, w, 2);
    CHECK(d[0] == 1.0 && isinf(d[1]) && w[1] == 0 && w[0] == 0,
          "many: unreachable column inf with weight 0; d(0, 2) = %g along a rim edge, weight "
          "1 - 1/1 = %g",
          d[0], w[0]);
    field_free(&f);

    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(two, &ws);
    double dist[6];
    CHECK_STATUS(geob_fmm_distance(two, 6, NULL, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "source vertex 6 of 6");
    CHECK_STATUS(geob_fmm_distance(two, 0, NULL, NULL, dist, NULL, NULL), GEOB_EINVAL,
                 "ws is NULL");
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.stop_radius = -1;
    CHECK_STATUS(geob_fmm_distance(two, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL, "stop_radius");
    geob_fmm_options_init(&o);
    o.progress_interval = -0.5;
    CHECK_STATUS(geob_fmm_distance(two, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "fmm options: progress_interval = -0.5, must be >= 0 seconds");
    o.progress_interval = NAN;
    CHECK_STATUS(geob_fmm_distance(two, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "progress_interval = nan");
    o.struct_size = 0;
    CHECK_STATUS(geob_fmm_distance(two, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "initialise the struct");
    geob_fmm_workspace_free(ws);
    geob_mesh_free(two);

    /* stop radius: settled inside, inf outside */
    geob_mesh *grid = shape_grid(21, 21, 1.0, 1.0, 0.0, 1, 1);
    geob_fmm_workspace_create(grid, &ws);
    double *full = malloc(441 * sizeof *full), *part = malloc(441 * sizeof *part);
    geob_fmm_options_init(&o);
    geob_fmm_distance(grid, 0, &o, ws, full, NULL, NULL);
    o.stop_radius = 0.5;
    geob_fmm_distance(grid, 0, &o, ws, part, NULL, NULL);
    int ok = 1;
    for (int v = 0; v < 441; v++)
        ok &= full[v] <= 0.5 ? part[v] == full[v] : isinf(part[v]);
    CHECK(ok, "stop radius 0.5: equal inside, inf beyond");
    /* a workspace is bound to its mesh: a smaller one, or one of as many vertices, is
     * refused (with acute-only stencils it would march on the first mesh's) */
    geob_fmm_workspace *small = NULL;
    geob_mesh *tiny = shape_grid(3, 3, 1.0, 1.0, 0.0, 0, 1);
    geob_fmm_workspace_create(tiny, &small);
    CHECK_STATUS(geob_fmm_distance(grid, 0, NULL, small, full, NULL, NULL), GEOB_EMISMATCH,
                 "made for another mesh (of 9 vertices; this one has 441)");
    geob_fmm_workspace_free(small);
    geob_mesh_free(tiny);
    geob_mesh *twin = shape_grid(21, 21, 2.0, 1.0, 0.0, 1, 1);
    o.unfold_obtuse = 0;
    CHECK_STATUS(geob_fmm_distance(grid, 0, &o, ws, full, NULL, NULL), GEOB_OK, NULL);
    CHECK_STATUS(geob_fmm_distance(twin, 0, &o, ws, full, NULL, NULL), GEOB_EMISMATCH,
                 "made for another mesh");
    geob_mesh_free(twin);
    free(full);
    free(part);
    geob_fmm_workspace_free(ws);
    geob_mesh_free(grid);

    /* a mesh kept with errors is refused, naming the error */
    geob_mesh *broken = shape_nonfinite_triangle();
    geob_fmm_workspace_create(broken, &ws);
    CHECK_STATUS(geob_fmm_distance(broken, 0, NULL, ws, dist, NULL, NULL), GEOB_EMESH,
                 "vertex 2 has a non-finite coordinate");
    geob_fmm_workspace_free(ws);
    geob_mesh_free(broken);
}

/* A corridor (fmm_corridor): on a plane, a march from the left to targets around two
 * foci on the right settles only the vertices of the ellipses and the radius, gives
 * the targets the values of a whole march and every vertex within the radius the same
 * bits, and leaves out a target its corridor does not admit. */
static void test_corridor(void)
{
    printf("-- corridor\n");
    geob_mesh *grid = shape_grid(121, 121, 6.0, 6.0, 0.2, 0, 5);
    size_t n = geob_mesh_n_verts(grid);
    const double at_source[3] = {0.3, 3.0, 0}, at_foci[2][3] = {{5.5, 1.5, 0}, {5.5, 4.5, 0}};
    geob_id source = shape_nearest_vertex(grid, at_source[0], at_source[1], at_source[2]);
    geob_id focus[2] = {shape_nearest_vertex(grid, at_foci[0][0], at_foci[0][1], at_foci[0][2]),
                        shape_nearest_vertex(grid, at_foci[1][0], at_foci[1][1], at_foci[1][2])};
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(grid, &ws);
    fmm_march whole = {.stencils = &grid->stencils,
                       .update = GEOB_FMM_POINT_SOURCE,
                       .stop_radius = INFINITY};
    float *to_focus = malloc(n * FMM_FOCI * sizeof *to_focus);
    for (size_t i = 0; i < n * FMM_FOCI; i++)
        to_focus[i] = INFINITY;
    double *from_focus[2], *from_source = malloc(n * sizeof *from_source);
    for (int g = 0; g < 2; g++) {
        from_focus[g] = malloc(n * sizeof *from_focus[g]);
        fmm_run(grid, focus[g], &whole, ws);
        for (size_t v = 0; v < n; v++) {
            from_focus[g][v] = fmm_reached_dist(ws, (geob_id)v);
            to_focus[(size_t)ws->rank[v] * FMM_FOCI + (size_t)g] = (float)from_focus[g][v] * 0.999f;
        }
    }
    fmm_run(grid, source, &whole, ws);
    for (size_t v = 0; v < n; v++)
        from_source[v] = fmm_reached_dist(ws, (geob_id)v);
    /* targets: the vertices within 0.15 of either focus */
    uint8_t *is_target = calloc(n, 1);
    size_t n_targets = 0;
    for (size_t v = 0; v < n; v++)
        if (from_focus[0][v] < 0.15 || from_focus[1][v] < 0.15) {
            is_target[v] = 1;
            n_targets++;
        }
    float sum[FMM_FOCI];
    for (int g = 0; g < FMM_FOCI; g++)
        sum[g] = g < 2 ? (float)(from_source[focus[g]] + 2 * 0.15 + 0.05) : -INFINITY;
    fmm_corridor corridor = {.focus_dist = to_focus, .sum = sum, .radius = 0.4};
    for (int update = 0; update < 2; update++) {
        fmm_march how = whole;
        how.update = update ? GEOB_FMM_PLANAR : GEOB_FMM_POINT_SOURCE;
        fmm_run(grid, source, &how, ws);
        double *plain = malloc(n * sizeof *plain);
        for (size_t v = 0; v < n; v++)
            plain[v] = fmm_reached_dist(ws, (geob_id)v);
        how.is_target = is_target;
        how.n_targets = n_targets;
        how.radius_after_targets = corridor.radius;
        how.corridor = &corridor;
        fmm_run(grid, source, &how, ws);
        size_t targets_off = 0, near_off = 0, outside = 0;
        double worst = 0;
        for (size_t v = 0; v < n; v++) {
            double d = fmm_reached_dist(ws, (geob_id)v);
            if (is_target[v]) {
                worst = fmax(worst, fabs(d - plain[v]) / plain[v]);
                targets_off += d != plain[v];
            }
            if (plain[v] < corridor.radius)
                near_off += d != plain[v];
            const float *f = to_focus + (size_t)ws->rank[v] * FMM_FOCI;
            bool in = plain[v] < corridor.radius || sum[0] - f[0] > (float)plain[v] ||
                      sum[1] - f[1] > (float)plain[v];
            outside += isfinite(d) && !in;
        }
        /* a margin of one cell leaves the targets' values to rounding: the updates that
         * reach them come in another order */
        CHECK(worst < 1e-9 && near_off == 0 && outside == 0 && ws->n_settled < n / 2,
              "%s: %zu targets as a whole march to %.2g (%zu not bit for bit), every vertex "
              "within the radius bit for bit (%zu differ); %zu of %zu vertices settled, none "
              "outside the ellipses (%zu)",
              update ? "planar" : "point source", n_targets, worst, targets_off, near_off,
              ws->n_settled, n, outside);
        free(plain);
    }
    /* an ellipse too short for its targets: they are not reached, which tells the caller
     * to march again without the corridor */
    sum[1] = (float)from_source[focus[1]] * 0.5f;
    fmm_march how = whole;
    how.is_target = is_target;
    how.n_targets = n_targets;
    how.corridor = &corridor;
    fmm_run(grid, source, &how, ws);
    CHECK(!fmm_reached(ws, focus[1]) && fmm_reached(ws, focus[0]),
          "a focus outside its shortened ellipse is not reached; the other is");
    geob_fmm_workspace_free(ws);
    for (int g = 0; g < 2; g++)
        free(from_focus[g]);
    free(from_source);
    free(to_focus);
    free(is_target);
    geob_mesh_free(grid);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    geob_mesh *grid = shape_grid(11, 11, 1.0, 1.0, 0.2, 0, 3);
    geob_fmm_workspace *ws = NULL;
    CHECK_ALLOC_FAILURES("workspace", 100, 1, ws = NULL, geob_fmm_workspace_create(grid, &ws),
                         ws == NULL, geob_fmm_workspace_free(ws));

    const geob_id src[] = {0, 5, 9}, tgt[] = {1, 2};
    double d[6];
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.unfold_obtuse = 0; /* also the acute-only stencils */
    CHECK_ALLOC_FAILURES("distance_many", 100, 3, (void)0,
                         geob_fmm_distance_many(grid, src, 3, tgt, 2, &o, d, 2, NULL, 0), 1,
                         (void)0);

    const double *x = geob_mesh_coords(grid);
    geob_mesh *copy = NULL;
    CHECK_ALLOC_FAILURES("mesh_create", 200, 10, copy = NULL,
                         geob_mesh_create(geob_mesh_n_verts(grid), x, geob_mesh_n_faces(grid),
                                          geob_mesh_faces(grid), NULL, &copy),
                         copy == NULL, geob_mesh_free(copy));
    geob_mesh_free(grid);
}

/* ---- evaluation cases: fmm against exact geodesics on the incomplete meshes ---------- */

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void test_eval_case(const char *dir, const char *name)
{
    test_eval c;
    char why[2400];
    if (!test_eval_read(dir, name, &c, why, sizeof why)) {
        CHECK(0, "%s", why);
        return;
    }
    /* the pairs with a finite geodesic on the scan */
    const geob_mesh *mesh = c.mesh;
    test_eval_pair *pair = c.pairs;
    size_t n = 0;
    for (size_t r = 0; r < c.n_pairs; r++)
        if (isfinite(c.pairs[r].holed) && c.pairs[r].holed > 0)
            pair[n++] = c.pairs[r];
    if (n == 0) {
        CHECK(0, "%s: no pairs with a finite holed_dist read", name);
        test_eval_free(&c);
        return;
    }
    /* group by source i: one march per distinct source */
    size_t nv = geob_mesh_n_verts(mesh);
    double *dist = malloc(nv * sizeof *dist);
    double *rel = malloc(n * sizeof *rel), *signed_rel = malloc(n * sizeof *signed_rel);
    uint8_t *done = calloc(n, 1);
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(mesh, &ws);
    size_t too_long = 0, too_short = 0;
    for (size_t a = 0; a < n; a++) {
        if (done[a])
            continue;
        geob_fmm_distance(mesh, pair[a].i, NULL, ws, dist, NULL, NULL);
        for (size_t b = a; b < n; b++)
            if (!done[b] && pair[b].i == pair[a].i) {
                double r = (dist[pair[b].j] - pair[b].holed) / pair[b].holed;
                signed_rel[b] = r;
                rel[b] = fabs(r);
                too_long += r > 1e-9;
                too_short += r < -1e-9;
                done[b] = 1;
            }
    }
    qsort(rel, n, sizeof *rel, compare_doubles);
    qsort(signed_rel, n, sizeof *signed_rel, compare_doubles);
    double median = rel[n / 2], p95 = rel[(size_t)(0.95 * (double)n)], worst = rel[n - 1];
    CHECK(n > 1000 && median <= 0.01 && p95 <= 0.03,
          "%s: %zu pairs: relative error median %.4f%%, p95 %.4f%%, max %.3f%% (want <= 1%%, 3%%)",
          name, n, 100 * median, 100 * p95, 100 * worst);
    printf("     %s: signed error p1 %+.4f%%, median %+.4f%%, p99 %+.4f%%; too long %zu, too "
           "short %zu\n",
           name, 100 * signed_rel[n / 100], 100 * signed_rel[n / 2],
           100 * signed_rel[n - 1 - n / 100], too_long, too_short);
    /* the tight bounds on fast marching assume it runs at most fmm_slack long */
    geob_query_options qo;
    geob_query_options_init(&qo);
    CHECK(signed_rel[n - 1] <= qo.fmm_slack,
          "%s: the largest excess over the exact geodesic, %+.3f%%, within the default "
          "fmm_slack of the bounds (%.0f%%)",
          name, 100 * signed_rel[n - 1], 100 * qo.fmm_slack);
    free(dist);
    free(rel);
    free(signed_rel);
    free(done);
    geob_fmm_workspace_free(ws);
    test_eval_free(&c);
}

static void test_eval_cases(void)
{
    printf("-- evaluation cases: fmm against exact geodesics on the incomplete meshes\n");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/eval/cases", check_shared_dir());
    const char *cases[] = {"armadillo_scanner", "makehuman_scanner", "spot_balls"};
    for (int c = 0; c < 3; c++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/%s/pairs_all.tsv", dir, cases[c]);
        FILE *probe = fopen(path, "r");
        if (!probe) {
            check_shared_missing(path); /* a failure under CI */
            continue;
        }
        fclose(probe);
        test_eval_case(dir, cases[c]);
    }
}

/* Several sources at once: on a plane the distance to the nearest of them is as close
 * to the nearest Euclidean one as the smallest of the single-source marches is (where
 * two fronts meet, their stencils mix the two: neither is exact there); a source is at
 * 0 with no edges. */
static void test_several_sources(void)
{
    printf("-- several sources\n");
    geob_mesh *grid = shape_grid(31, 31, 2.385, 2.385, 0.0, 1, 5);
    size_t n = geob_mesh_n_verts(grid);
    const double *x = geob_mesh_coords(grid);
    const geob_id sources[] = {0, 480, 959};
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(grid, &ws);
    double *d = malloc(n * sizeof *d), *one = malloc(n * sizeof *one);
    double *low = malloc(n * sizeof *low);
    uint32_t *m = malloc(n * sizeof *m);
    CHECK_STATUS(geob_fmm_distance_from(grid, sources, 3, NULL, ws, d, m, NULL), GEOB_OK, NULL);
    for (size_t v = 0; v < n; v++)
        low[v] = INFINITY;
    for (size_t k = 0; k < 3; k++) {
        geob_fmm_distance(grid, sources[k], NULL, ws, one, NULL, NULL);
        for (size_t v = 0; v < n; v++)
            low[v] = fmin(low[v], one[v]);
    }
    /* away from where two fronts meet (the second nearest source 3 edges farther) the
     * march is the nearest source's own; where they meet, the stencils mix the two */
    double worst = 0, worst_single = 0, worst_apart = 0, edge = 2.385 / 30;
    for (size_t v = 0; v < n; v++) {
        double want = INFINITY, second = INFINITY;
        for (size_t k = 0; k < 3; k++) {
            double e = hypot(x[3 * sources[k]] - x[3 * v], x[3 * sources[k] + 1] - x[3 * v + 1]);
            second = e < want ? want : fmin(second, e);
            want = fmin(want, e);
        }
        if (want > 0) {
            worst = fmax(worst, fabs(d[v] - want) / want);
            worst_single = fmax(worst_single, fabs(low[v] - want) / want);
            if (second > want + 3 * edge)
                worst_apart = fmax(worst_apart, fabs(d[v] - low[v]) / want);
        }
    }
    CHECK(worst_apart < 1e-12 && worst < 0.03 && d[sources[1]] == 0 && m[sources[1]] == 0,
          "the nearest of 3 sources: as the nearest's own march away from where fronts meet "
          "(%.2g), %.3g off the nearest segment at worst where they meet (single marches: "
          "%.2g); a source at 0, no edges",
          worst_apart, worst, worst_single);
    const geob_id bad[] = {0, (geob_id)n};
    CHECK_STATUS(geob_fmm_distance_from(grid, bad, 2, NULL, ws, d, NULL, NULL), GEOB_EINVAL,
                 "source 1 is vertex");
    CHECK_STATUS(geob_fmm_distance_from(grid, sources, 0, NULL, ws, d, NULL, NULL), GEOB_EINVAL,
                 "no sources");
    free(low);
    free(d);
    free(one);
    free(m);
    geob_fmm_workspace_free(ws);
    geob_mesh_free(grid);
}

int main(void)
{
    test_plane();
    test_obtuse();
    test_sphere();
    test_cylinder();
    test_holed_plane();
    test_invariants();
    test_many();
    test_components_and_stops();
    test_corridor();
    test_alloc_failures();
    test_eval_cases();
    test_several_sources();
    return check_report("test_fmm");
}
