/*
 * Exact geodesics against analytic answers: planes (regular and jittered grids), the
 * taut string around a square hole, a pyramid cone, a prism cylinder, a saddle vertex
 * of eight equilateral triangles, sources on rims, a non-manifold edge, a degenerate
 * face; paths (length, on the surface,
 * counts); several components; stop radius; the many-sources call; errors and their
 * messages; allocation failures; and, when ../shared/eval is present, the exact
 * geodesics of the evaluation cases (an independent window propagation, CGAL).
 */
#include "check.h"
#include "degenerate.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"
#include "exact/exact.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Exact distances from one source, and the workspace holding the run (for paths). */
typedef struct run {
    size_t n;
    double *dist;
    uint32_t *m, *m_h;
    geob_exact_workspace *ws;
} run;

static run exact_from(const geob_mesh *mesh, geob_id source, int counts)
{
    run r = {.n = geob_mesh_n_verts(mesh)};
    r.dist = malloc(r.n * sizeof *r.dist);
    if (counts) {
        r.m = malloc(r.n * sizeof *r.m);
        r.m_h = malloc(r.n * sizeof *r.m_h);
    }
    geob_exact_workspace_create(mesh, &r.ws);
    geob_status st = geob_exact_distance(mesh, source, NULL, r.ws, r.dist, r.m, r.m_h);
    if (st)
        printf("FAIL exact run: %s\n", geob_errmsg());
    return r;
}

static void run_free(run *r)
{
    free(r->dist);
    free(r->m);
    free(r->m_h);
    geob_exact_workspace_free(r->ws);
}

static double dist3(const double *p, const double *q)
{
    return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                (p[2] - q[2]) * (p[2] - q[2]));
}

/* Largest |got - want| / want over vertices with want > 0 (and want finite). */
static double max_rel_error(const run *r, const double *want)
{
    double worst = 0;
    for (size_t v = 0; v < r->n; v++)
        if (want[v] > 0 && isfinite(want[v]))
            worst = fmax(worst, fabs(r->dist[v] - want[v]) / want[v]);
    return worst;
}

/* Whether every face of a planar mesh turns the same way (jitter folds none). */
static int all_faces_ccw(const geob_mesh *mesh)
{
    const double *x = geob_mesh_coords(mesh);
    const geob_id *f = geob_mesh_faces(mesh);
    for (size_t k = 0; k < geob_mesh_n_faces(mesh); k++) {
        const double *a = x + 3 * f[3 * k], *b = x + 3 * f[3 * k + 1], *c = x + 3 * f[3 * k + 2];
        if ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 0)
            return 0;
    }
    return 1;
}

/* A path's checks: its length equals the distance, it has m + 1 points, it starts at
 * the source and ends at the target, and each point satisfies `on` (the surface). */
typedef int (*on_surface_fn)(const double *p, const void *user);

static int check_path(const geob_mesh *mesh, const run *r, geob_id source, geob_id target,
                      on_surface_fn on, const void *user, geob_exact_path_info *out,
                      double *worst_len)
{
    geob_exact_path_info info;
    if (geob_exact_path(mesh, r->ws, target, NULL, 0, &info) != GEOB_OK)
        return 0;
    double *xyz = malloc(3 * info.n_points * sizeof *xyz);
    int ok = geob_exact_path(mesh, r->ws, target, xyz, info.n_points, &info) == GEOB_OK;
    const double *x = geob_mesh_coords(mesh);
    double len = 0;
    for (size_t k = 0; ok && k < info.n_points; k++) {
        ok &= !on || on(xyz + 3 * k, user);
        if (k > 0)
            len += dist3(xyz + 3 * k, xyz + 3 * (k - 1));
    }
    ok = ok && info.n_points >= 1 && info.n_edges + 1 == info.n_points &&
         dist3(xyz, x + 3 * source) == 0 &&
         dist3(xyz + 3 * (info.n_points - 1), x + 3 * target) == 0;
    double d = r->dist[target];
    double rel = d > 0 ? fabs(info.length - d) / d : info.length;
    *worst_len = fmax(*worst_len, rel);
    ok = ok && rel <= 1e-12 && fabs(len - info.length) <= 1e-12 * (1 + len) && info.distance == d;
    if (out)
        *out = info;
    free(xyz);
    return ok;
}

static int on_plane(const double *p, const void *user)
{
    (void)user;
    return p[2] == 0;
}

/* ---- planes ------------------------------------------------------------------------ */

static void test_plane(void)
{
    printf("-- planes\n");
    const double centre[3] = {1, 1, 0};
    for (int jittered = 0; jittered < 2; jittered++) {
        geob_mesh *grid = shape_grid(41, 41, 2.0, 2.0, jittered ? 0.2 : 0.0, !jittered, 7);
        geob_id s = shape_nearest_vertex(grid, centre[0], centre[1], centre[2]);
        run r = exact_from(grid, s, 1);
        const double *x = geob_mesh_coords(grid);
        double *want = malloc(r.n * sizeof *want);
        for (size_t v = 0; v < r.n; v++)
            want[v] = dist3(x + 3 * s, x + 3 * v);
        double err = max_rel_error(&r, want);
        /* straight segments: every point of a path lies on the line source-target */
        double worst_len = 0, off_line = 0;
        size_t bad = 0, bad_counts = 0;
        for (size_t v = 0; v < r.n; v += 7) {
            geob_exact_path_info info;
            bad += !check_path(grid, &r, s, (geob_id)v, on_plane, NULL, &info, &worst_len);
            bad_counts += info.n_edges != r.m[v] || info.n_rim != r.m_h[v];
            double *xyz = malloc(3 * info.n_points * sizeof *xyz);
            geob_exact_path(grid, r.ws, (geob_id)v, xyz, info.n_points, &info);
            const double *a = x + 3 * s, *b = x + 3 * v;
            double l = dist3(a, b);
            for (size_t k = 0; l > 0 && k < info.n_points; k++) {
                const double *p = xyz + 3 * k;
                double cr = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                off_line = fmax(off_line, fabs(cr) / l);
            }
            free(xyz);
        }
        CHECK(jittered ? all_faces_ccw(grid) : 1, "jittered grid folds no face (jitter 0.2)");
        CHECK(err <= 1e-12,
              "%s grid 41 x 41, source in the middle: max relative |exact - "
              "euclid| = %.2g (<= 1e-12)",
              jittered ? "jittered" : "regular", err);
        CHECK(bad == 0 && worst_len <= 1e-12 && off_line <= 1e-12,
              "%s grid: paths to every 7th vertex: length = distance (worst %.2g), points on "
              "the plane and on the straight line (worst %.2g), %zu failed",
              jittered ? "jittered" : "regular", worst_len, off_line, bad);
        CHECK(bad_counts == 0,
              "per-vertex counts m, m_h equal those of the traced paths "
              "(%zu differ)",
              bad_counts);
        /* a source on the outer rim (a corner): still the straight line */
        run c = exact_from(grid, 0, 0);
        for (size_t v = 0; v < r.n; v++)
            want[v] = dist3(x, x + 3 * v);
        double err_c = max_rel_error(&c, want);
        CHECK(err_c <= 1e-12, "%s grid, source on the rim (corner): max relative error %.2g",
              jittered ? "jittered" : "regular", err_c);
        run_free(&c);
        free(want);
        run_free(&r);
        geob_mesh_free(grid);
    }
}

/* ---- the square hole ------------------------------------------------------------------- */

typedef struct hole_info {
    double hole;
} hole_info;

static int off_hole(const double *p, const void *user)
{
    const hole_info *h = user;
    double eps = 1e-12;
    return p[2] == 0 && !(fabs(p[0]) < h->hole - eps && fabs(p[1]) < h->hole - eps);
}

static void test_holed_plane(void)
{
    printf("-- the taut string around a square hole\n");
    /* [-2, 2]^2, 80 cells (h = 0.05), hole [-0.5, 0.5]^2 */
    const double hole = 0.5, h = 0.05;
    geob_mesh *plane = shape_holed_plane(80, 2.0, hole);
    const double *x = geob_mesh_coords(plane);
    hole_info hi = {hole};
    const double from[2][3] = {{0.15, -1.5, 0}, {0.5, 0.5, 0}}; /* below; a hole corner */
    for (int k = 0; k < 2; k++) {
        geob_id s = shape_nearest_vertex(plane, from[k][0], from[k][1], from[k][2]);
        run r = exact_from(plane, s, 1);
        double *want = malloc(r.n * sizeof *want);
        size_t unreached = 0, n_inside = 0;
        for (size_t v = 0; v < r.n; v++) {
            int inside = fabs(x[3 * v]) < hole - 1e-9 && fabs(x[3 * v + 1]) < hole - 1e-9;
            want[v] = inside ? INFINITY : square_hole_distance(x + 3 * s, x + 3 * v, hole);
            unreached += inside && isinf(r.dist[v]);
            n_inside += inside;
        }
        double err = max_rel_error(&r, want);
        CHECK(err <= 1e-12,
              "source (%.2f, %.2f)%s: max relative error against the taut string "
              "%.2g (<= 1e-12)",
              x[3 * s], x[3 * s + 1], k ? ", a corner of the hole (rim)" : "", err);
        CHECK(unreached == n_inside && n_inside == 19 * 19,
              "the %zu unreferenced vertices inside "
              "the hole get INFINITY (%zu do)",
              n_inside, unreached);
        /* m_h: > 0 where the string runs along a side, 0 where it only touches or is free */
        size_t n_hug = 0, wrong_hug = 0, n_free = 0, wrong_free = 0, bad = 0;
        double worst_len = 0;
        for (size_t v = 0; v < r.n; v++) {
            if (!isfinite(want[v]) || v == s)
                continue;
            int hugs = square_hole_path_hugs(x + 3 * s, x + 3 * v, hole, 0.5 * h);
            int straight = fabs(want[v] - dist3(x + 3 * s, x + 3 * v)) <= 1e-12 * want[v];
            /* a straight string from a rim vertex may run along the rim itself */
            if (hugs) {
                n_hug++;
                wrong_hug += r.m_h[v] == 0;
            } else if (straight && k == 0) {
                n_free++;
                wrong_free += r.m_h[v] != 0;
            }
            if (v % 5 == 0)
                bad += !check_path(plane, &r, s, (geob_id)v, off_hole, &hi, NULL, &worst_len);
        }
        CHECK(n_hug > 50 && wrong_hug == 0,
              "m_h > 0 on every string that runs along a side: "
              "%zu of %zu wrong",
              wrong_hug, n_hug);
        if (k == 0)
            CHECK(n_free > 1000 && wrong_free == 0,
                  "m_h = 0 on every straight string: %zu of "
                  "%zu wrong",
                  wrong_free, n_free);
        CHECK(bad == 0 && worst_len <= 1e-12,
              "paths: length = distance (worst %.2g), never "
              "inside the hole, end at source and target; %zu failed",
              worst_len, bad);
        free(want);
        run_free(&r);
    }
    /* straight behind the hole: around one side, 2 sqrt(0.5^2 + 1^2) + 1, along 20 rim edges */
    const double below[3] = {0, -1.5, 0}, behind[3] = {0, 1.5, 0};
    geob_id s = shape_nearest_vertex(plane, below[0], below[1], below[2]),
            t = shape_nearest_vertex(plane, behind[0], behind[1], behind[2]);
    run r = exact_from(plane, s, 0);
    geob_exact_path_info info;
    geob_exact_path(plane, r.ws, t, NULL, 0, &info);
    CHECK_NEAR(r.dist[t], 2 * sqrt(1.25) + 1, 1e-13, "(0, -1.5) to (0, 1.5) around the hole");
    CHECK(info.n_rim == 20 && info.n_edges == info.n_points - 1 && info.n_edges > 20,
          "its path: %u segments, %u along rim edges (the side: 20 edges)", info.n_edges,
          info.n_rim);
    run_free(&r);
    geob_mesh_free(plane);
}

/* ---- developable surfaces: a pyramid cone and a prism cylinder ------------------------ */

/* A cone of n_around straight generators from the apex (0, 0, 1), n_rings rings along
 * them (the last at slant length 1): the lateral surface of a pyramid, planar between
 * two generators, open at its base. */
static geob_mesh *make_cone(size_t n_around, size_t n_rings, double half_angle, double *theta)
{
    size_t nv = 1 + n_around * n_rings, nf = n_around * (2 * n_rings - 1);
    double *xyz = malloc(3 * nv * sizeof *xyz);
    geob_id *faces = malloc(3 * nf * sizeof *faces), *f = faces;
    xyz[0] = 0, xyz[1] = 0, xyz[2] = 1;
    for (size_t j = 0; j < n_rings; j++)
        for (size_t i = 0; i < n_around; i++) {
            double rho = (double)(j + 1) / (double)n_rings,
                   phi = 2 * SHAPE_PI * (double)i / (double)n_around;
            double *p = xyz + 3 * (1 + j * n_around + i);
            p[0] = rho * sin(half_angle) * cos(phi);
            p[1] = rho * sin(half_angle) * sin(phi);
            p[2] = 1 - rho * cos(half_angle);
        }
    for (size_t i = 0; i < n_around; i++) {
        geob_id a = (geob_id)(1 + i), b = (geob_id)(1 + (i + 1) % n_around);
        f[0] = 0, f[1] = a, f[2] = b, f += 3;
        for (size_t j = 0; j + 1 < n_rings; j++) {
            geob_id a1 = a + (geob_id)n_around, b1 = b + (geob_id)n_around;
            f[0] = a, f[1] = a1, f[2] = b1, f += 3;
            f[0] = a, f[1] = b1, f[2] = b, f += 3;
            a = a1, b = b1;
        }
    }
    geob_mesh *mesh = NULL;
    geob_mesh_create(nv, xyz, nf, faces, NULL, &mesh);
    /* the angle between neighbouring generators, in the unfolding */
    double g0[3] = {xyz[3] - xyz[0], xyz[4] - xyz[1], xyz[5] - xyz[2]};
    double g1[3] = {xyz[6] - xyz[0], xyz[7] - xyz[1], xyz[8] - xyz[2]};
    *theta = acos((g0[0] * g1[0] + g0[1] * g1[1] + g0[2] * g1[2]) /
                  (dist3(xyz, xyz + 3) * dist3(xyz, xyz + 6)));
    free(xyz);
    free(faces);
    return mesh;
}

/* Distance in the unfolding of a fan of total angle `total` between polar points: the
 * chord if their angle is below pi, else through the apex. */
static double fan_distance(double r1, double phi1, double r2, double phi2, double total)
{
    double d = fabs(phi1 - phi2);
    d = fmin(d, total - d);
    if (d >= SHAPE_PI)
        return r1 + r2;
    return sqrt(fmax(0.0, r1 * r1 + r2 * r2 - 2 * r1 * r2 * cos(d)));
}

static void test_cone_cylinder(void)
{
    printf("-- a cone and a cylinder, unfolded\n");
    const size_t n_around = 24, n_rings = 8;
    double theta;
    geob_mesh *cone = make_cone(n_around, n_rings, 0.35, &theta);
    double total = theta * (double)n_around;
    const geob_id sources[2] = {1 + (n_rings - 1) * (geob_id)n_around,
                                1 + 3 * (geob_id)n_around + 5};
    for (int k = 0; k < 2; k++) {
        run r = exact_from(cone, sources[k], 0);
        double *want = malloc(r.n * sizeof *want);
        size_t js = (sources[k] - 1) / n_around, is = (sources[k] - 1) % n_around;
        size_t across_seam = 0;
        for (size_t v = 0; v < r.n; v++) {
            double rs = (double)(js + 1) / (double)n_rings, ps = theta * (double)is;
            if (v == 0) {
                want[v] = rs;
                continue;
            }
            size_t j = (v - 1) / n_around, i = (v - 1) % n_around;
            double rv = (double)(j + 1) / (double)n_rings, pv = theta * (double)i;
            want[v] = fan_distance(rs, ps, rv, pv, total);
            across_seam += fabs(ps - pv) > 0.5 * total;
        }
        double err = max_rel_error(&r, want);
        CHECK(err <= 1e-12 && across_seam > 10,
              "cone (%zu generators, total angle %.4f rad), source on %s: max relative error "
              "against the unfolding %.2g (%zu paths cross the unfolding's seam)",
              n_around, total, k ? "ring 4" : "the rim", err, across_seam);
        free(want);
        run_free(&r);
    }
    geob_mesh_free(cone);

    /* prism of 32 sides, radius 1, height 3: unfolds into a strip of width 32 chords */
    const size_t na = 32, nz = 13;
    geob_mesh *cyl = shape_cylinder(na, nz, 1.0, 3.0);
    double chord = 2 * sin(SHAPE_PI / (double)na);
    const double *x = geob_mesh_coords(cyl);
    geob_id s = (geob_id)(6 * na + 3);
    run r = exact_from(cyl, s, 1);
    double *want = malloc(r.n * sizeof *want);
    for (size_t v = 0; v < r.n; v++) {
        size_t di = (v % na + na - s % na) % na;
        double around = (double)(di < na - di ? di : na - di) * chord;
        double dz = x[3 * v + 2] - x[3 * s + 2];
        want[v] = sqrt(around * around + dz * dz);
    }
    double err = max_rel_error(&r, want);
    CHECK(err <= 1e-12,
          "cylinder (prism of %zu sides): max relative error against the strip "
          "%.2g",
          na, err);
    /* the path to the far side stays on the prism: each point on a face's plane */
    geob_id far = (geob_id)(12 * na + 3 + na / 2 - 1);
    geob_exact_path_info info;
    double worst_len = 0;
    int ok = check_path(cyl, &r, s, far, NULL, NULL, &info, &worst_len);
    double *xyz = malloc(3 * info.n_points * sizeof *xyz);
    geob_exact_path(cyl, r.ws, far, xyz, info.n_points, &info);
    double off = 0;
    for (size_t k = 0; k < info.n_points; k++) {
        /* on the prism: the distance to the axis between the apothem and the radius, and
         * on the side of its angle */
        double phi = atan2(xyz[3 * k + 1], xyz[3 * k]), step = 2 * SHAPE_PI / (double)na;
        double side = floor(phi / step + 1e-12);
        double mid = (side + 0.5) * step;
        double apothem = cos(0.5 * step);
        off = fmax(off, fabs(xyz[3 * k] * cos(mid) + xyz[3 * k + 1] * sin(mid) - apothem));
    }
    CHECK(ok && off <= 1e-12 && info.n_rim == 0,
          "path half way round: %zu points, length = "
          "distance (%.2g), on the prism's faces (%.2g off), no rim segment",
          info.n_points, worst_len, off);
    free(xyz);
    free(want);
    run_free(&r);
    geob_mesh_free(cyl);
}

/* ---- a saddle ------------------------------------------------------------------------ */

/* Eight equilateral triangles of side 1 around a vertex (angle sum 8 pi / 3), their
 * outer vertices alternately up and down; each split into m^2 by a barycentric grid.
 * polar[2 v], polar[2 v + 1]: each vertex's radius and angle in the unfolding. */
static geob_mesh *make_saddle(size_t m, double **polar_out, size_t *n_out)
{
    const int n_tri = 8;
    double rho = sqrt(3.0) / (2 * cos(SHAPE_PI / n_tri)), lift = sqrt(1 - rho * rho);
    size_t per = (m + 1) * (m + 2) / 2, nv = (size_t)n_tri * per, nf = (size_t)n_tri * m * m;
    double *xyz = malloc(3 * nv * sizeof *xyz), *polar = malloc(2 * nv * sizeof *polar);
    geob_id *faces = malloc(3 * nf * sizeof *faces), *f = faces;
    geob_id *id = malloc(nv * sizeof *id); /* merged vertex of each (triangle, a, b) */
    size_t n = 0;
    for (int t = 0; t < n_tri; t++) {
        double b0[3] = {rho * cos(2 * SHAPE_PI * t / n_tri), rho * sin(2 * SHAPE_PI * t / n_tri),
                        t % 2 ? -lift : lift};
        double b1[3] = {rho * cos(2 * SHAPE_PI * (t + 1) / n_tri),
                        rho * sin(2 * SHAPE_PI * (t + 1) / n_tri), (t + 1) % 2 ? -lift : lift};
        double u0[2] = {cos(t * SHAPE_PI / 3), sin(t * SHAPE_PI / 3)};
        double u1[2] = {cos((t + 1) * SHAPE_PI / 3), sin((t + 1) * SHAPE_PI / 3)};
        for (size_t a = 0; a <= m; a++)
            for (size_t b = 0; a + b <= m; b++) {
                /* point a/m of the way to b0, b/m to b1; shared with the neighbour on the
                 * edge to b0 (b = 0) as its edge to b1 */
                size_t local = (size_t)t * per + a * (m + 1) - a * (a - 1) / 2 + b;
                geob_id merged = GEOB_NONE;
                if (a == 0 && b == 0 && t > 0)
                    merged = id[0];
                else if (b == 0 && t > 0)
                    merged = id[(size_t)(t - 1) * per + 0 * (m + 1) + a];
                else if (a == 0 && t == n_tri - 1)
                    merged = id[b * (m + 1) - b * (b - 1) / 2];
                if (merged != GEOB_NONE) {
                    id[local] = merged;
                    continue;
                }
                double sa = (double)a / (double)m, sb = (double)b / (double)m;
                for (int k = 0; k < 3; k++)
                    xyz[3 * n + (size_t)k] = sa * b0[k] + sb * b1[k];
                double px = sa * u0[0] + sb * u1[0], py = sa * u0[1] + sb * u1[1];
                /* the angle within the face from its first side, plus the face's start:
                 * the unfolding runs past 2 pi */
                double within = atan2(u0[0] * py - u0[1] * px, u0[0] * px + u0[1] * py);
                polar[2 * n] = hypot(px, py);
                polar[2 * n + 1] = t * SHAPE_PI / 3 + fmax(within, 0.0);
                id[local] = (geob_id)n++;
            }
        for (size_t a = 0; a < m; a++)
            for (size_t b = 0; a + b < m; b++) {
                size_t p = (size_t)t * per + a * (m + 1) - a * (a - 1) / 2 + b;
                size_t pa = (size_t)t * per + (a + 1) * (m + 1) - (a + 1) * a / 2 + b;
                f[0] = id[p], f[1] = id[pa], f[2] = id[p + 1], f += 3;
                if (a + b + 1 < m)
                    f[0] = id[pa], f[1] = id[pa + 1], f[2] = id[p + 1], f += 3;
            }
    }
    geob_mesh *mesh = NULL;
    geob_mesh_create(n, xyz, (size_t)(f - faces) / 3, faces, NULL, &mesh);
    free(xyz);
    free(faces);
    free(id);
    *polar_out = polar;
    *n_out = n;
    return mesh;
}

static void test_saddle(void)
{
    printf("-- a saddle vertex: paths bend there\n");
    double *polar;
    size_t n;
    geob_mesh *saddle = make_saddle(6, &polar, &n);
    const double total = 8 * SHAPE_PI / 3;
    CHECK(saddle && geob_mesh_n_verts(saddle) == n && geob_mesh_n_components(saddle) == 1 &&
              geob_mesh_n_rim_loops(saddle) == 1,
          "eight equilateral triangles round one vertex, split 36 ways each: %zu vertices, "
          "one component, one rim",
          n);
    /* sources: a rim vertex, an inner point */
    for (int k = 0; k < 2; k++) {
        geob_id s = GEOB_NONE;
        for (size_t v = 0; v < n && s == GEOB_NONE; v++)
            if (k == 0 ? fabs(polar[2 * v] - 1) < 1e-12 && fabs(polar[2 * v + 1]) < 1e-12
                       : fabs(polar[2 * v] - 0.5) < 1e-9 &&
                             fabs(polar[2 * v + 1] - SHAPE_PI / 3) < 1e-9)
                s = (geob_id)v;
        run r = exact_from(saddle, s, 0);
        double *want = malloc(n * sizeof *want);
        size_t bent = 0;
        for (size_t v = 0; v < n; v++) {
            want[v] =
                fan_distance(polar[2 * s], polar[2 * s + 1], polar[2 * v], polar[2 * v + 1], total);
            bent += want[v] > 0 && want[v] == polar[2 * s] + polar[2 * v] && polar[2 * v] > 0;
        }
        double err = max_rel_error(&r, want);
        CHECK(s != GEOB_NONE && err <= 1e-12 && bent > 20,
              "source %s: max relative error against the unfolding %.2g; %zu paths bend at the "
              "saddle",
              k ? "inside a face" : "on the rim", err, bent);
        free(want);
        run_free(&r);
    }
    free(polar);
    geob_mesh_free(saddle);
}

/* ---- a non-manifold edge and a degenerate face ------------------------------------------ */

static void test_odd_meshes(void)
{
    printf("-- a non-manifold edge, a degenerate face\n");
    /* three isosceles pages on the edge (0,0,0)-(1,0,0), apexes at distance 0.8 from its
     * middle: page to page the path crosses the edge's middle, 1.6 long, at any angle */
    const double book[] = {0,
                           0,
                           0,
                           1,
                           0,
                           0,
                           0.5,
                           0.8,
                           0,
                           0.5,
                           0.8 * cos(2.2),
                           0.8 * sin(2.2),
                           0.5,
                           0.8 * cos(4.1),
                           0.8 * sin(4.1)};
    const geob_id pages[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    CHECK_STATUS(geob_mesh_create(5, book, 3, pages, &mo, &mesh), GEOB_OK, NULL);
    run r = exact_from(mesh, 2, 1);
    CHECK(fabs(r.dist[3] - 1.6) <= 1e-14 && fabs(r.dist[4] - 1.6) <= 1e-14 &&
              geob_mesh_n_nonmanifold_edges(mesh) == 1,
          "three pages on one edge: from one apex to the others %.15g and %.15g (want 1.6)",
          r.dist[3], r.dist[4]);
    geob_exact_path_info info;
    geob_exact_path(mesh, r.ws, 4, NULL, 0, &info);
    CHECK(info.n_points == 3 && info.n_edges == 2 && info.n_rim == 0 &&
              fabs(info.length - 1.6) <= 1e-14,
          "its path: %zu points (apex, the edge's middle, apex), m = %u, m_h = %u", info.n_points,
          info.n_edges, info.n_rim);
    run_free(&r);
    geob_mesh_free(mesh);

    /* a zero-area face (A, M, B on one line) between the faces below and the one above:
     * the straight line from C to T crosses it */
    const double flat[] = {0, 0, 0, 2, 0, 0, 1, 0, 0, 1.2, 1, 0, 0.7, -1, 0};
    const geob_id tris[] = {0, 2, 1, 0, 1, 3, 0, 4, 2, 2, 4, 1};
    CHECK_STATUS(geob_mesh_create(5, flat, 4, tris, NULL, &mesh), GEOB_OK, NULL);
    r = exact_from(mesh, 4, 0);
    CHECK(geob_mesh_problem_count(mesh, GEOB_PROBLEM_DEGENERATE_FACE) == 1 &&
              fabs(r.dist[3] - sqrt(0.25 + 4)) <= 1e-14 && isfinite(r.dist[0]) &&
              isfinite(r.dist[1]),
          "across a degenerate face: %.15g (want sqrt(4.25) = %.15g), no NaN", r.dist[3],
          sqrt(4.25));
    geob_exact_path(mesh, r.ws, 3, NULL, 0, &info);
    CHECK(fabs(info.length - sqrt(4.25)) <= 1e-14, "its path: %zu points, length %.15g",
          info.n_points, info.length);
    run_free(&r);
    geob_mesh_free(mesh);
}

/* ---- components, stop radius, invariants, many sources --------------------------------- */

static void test_components_and_stops(void)
{
    printf("-- components, stop radius, invariants\n");
    /* two triangles that share nothing, and an unreferenced vertex */
    const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0, 9, 9, 9};
    const geob_id faces[] = {0, 1, 2, 3, 4, 5};
    geob_mesh *two = NULL;
    CHECK_STATUS(geob_mesh_create(7, xyz, 2, faces, NULL, &two), GEOB_OK, NULL);
    run r = exact_from(two, 0, 1);
    CHECK(r.dist[0] == 0 && fabs(r.dist[1] - 1) <= 1e-15 && fabs(r.dist[2] - 1) <= 1e-15 &&
              isinf(r.dist[3]) && isinf(r.dist[4]) && isinf(r.dist[6]) && r.m[4] == 0 &&
              r.m[1] == 1 && r.m_h[1] == 1,
          "other component and unreferenced vertex: INFINITY, counts 0; d(0, 1) = %g along one "
          "rim edge (m = %u, m_h = %u)",
          r.dist[1], r.m[1], r.m_h[1]);
    geob_exact_path_info info;
    CHECK_STATUS(geob_exact_path(two, r.ws, 4, NULL, 0, &info), GEOB_OK, NULL);
    CHECK(info.n_points == 0 && isinf(info.length), "path to the other component: no points, "
                                                    "length INFINITY");
    CHECK_STATUS(geob_exact_path(two, r.ws, 0, NULL, 0, &info), GEOB_OK, NULL);
    CHECK(info.n_points == 1 && info.length == 0 && info.n_edges == 0,
          "path to the source itself: one point, length 0");
    run_free(&r);

    /* stop radius: equal inside, INFINITY beyond */
    geob_mesh *grid = shape_grid(21, 21, 1.0, 1.0, 0.15, 0, 3);
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(grid, &ws);
    double *full = malloc(441 * sizeof *full), *part = malloc(441 * sizeof *part);
    geob_exact_options o;
    geob_exact_options_init(&o);
    geob_exact_distance(grid, 0, &o, ws, full, NULL, NULL);
    o.stop_radius = 0.5;
    geob_exact_distance(grid, 0, &o, ws, part, NULL, NULL);
    int ok = 1;
    for (int v = 0; v < 441; v++)
        ok &= full[v] <= 0.5 ? part[v] == full[v] : isinf(part[v]);
    CHECK(ok, "stop radius 0.5: equal inside, INFINITY beyond");
    /* invariants: symmetry, scaling by 2.385 */
    geob_id a = 37, b = 402;
    geob_exact_distance(grid, a, NULL, ws, full, NULL, NULL);
    double ab = full[b];
    geob_exact_distance(grid, b, NULL, ws, full, NULL, NULL);
    CHECK(fabs(full[a] - ab) <= 1e-14 * ab, "symmetry: d(37, 402) = %.15g, d(402, 37) = %.15g", ab,
          full[a]);
    size_t nv = geob_mesh_n_verts(grid);
    double *big = malloc(3 * nv * sizeof *big);
    for (size_t k = 0; k < 3 * nv; k++)
        big[k] = 2.385 * geob_mesh_coords(grid)[k];
    geob_mesh *scaled = NULL;
    geob_mesh_create(nv, big, geob_mesh_n_faces(grid), geob_mesh_faces(grid), NULL, &scaled);
    run rs = exact_from(scaled, b, 0);
    double worst = 0;
    for (size_t v = 0; v < nv; v++)
        worst = fmax(worst, fabs(rs.dist[v] - 2.385 * full[v]) / fmax(full[v], 1e-300));
    CHECK(worst <= 1e-13, "scaling the mesh by 2.385 scales distances (worst relative %.2g)",
          worst);
    run_free(&rs);
    free(big);
    geob_mesh_free(scaled);
    free(full);
    free(part);
    geob_exact_workspace_free(ws);
    geob_mesh_free(grid);
    geob_mesh_free(two);
}

static int cancel_at_once(void *user, const geob_progress *p)
{
    (*(int *)user)++;
    return p->fraction > 0;
}

static void test_many(void)
{
    printf("-- many sources on threads\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    size_t nv = geob_mesh_n_verts(plane);
    const geob_id src[] = {0, 17, 300, 1680, 999, 1200};
    double *rows = malloc(6 * (nv + 3) * sizeof *rows), *one = malloc(nv * sizeof *one);
    geob_exact_options o;
    geob_exact_options_init(&o);
    o.n_threads = 2;
    CHECK_STATUS(geob_exact_distance_many(plane, src, 6, &o, rows, nv + 3), GEOB_OK, NULL);
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(plane, &ws);
    int same = 1;
    for (int r = 0; r < 6; r++) {
        geob_exact_distance(plane, src[r], NULL, ws, one, NULL, NULL);
        same &= memcmp(one, rows + (size_t)r * (nv + 3), nv * sizeof *one) == 0;
    }
    CHECK(same, "6 sources on 2 threads, ld = n_verts + 3: each row equal bit for bit to its "
                "single-source call");
    /* cancel from the progress callback, reported after every source */
    geob_id many[400];
    for (int k = 0; k < 400; k++)
        many[k] = (geob_id)(k * 4);
    double *all = malloc(400 * nv * sizeof *all);
    int calls = 0;
    o.progress = cancel_at_once;
    o.progress_user = &calls;
    o.progress_interval = 0;
    o.n_threads = 1;
    geob_status st = geob_exact_distance_many(plane, many, 400, &o, all, nv);
    CHECK(st == GEOB_ECANCELED && calls == 1 && strstr(geob_errmsg(), "canceled after"),
          "cancel at the first report: %s after %d callback calls (%s)", geob_strerror(st), calls,
          geob_errmsg());
    free(all);
    geob_exact_workspace_free(ws);
    free(rows);
    free(one);
    geob_mesh_free(plane);
}

/* ---- errors and allocation failures ------------------------------------------------------ */

static void test_errors(void)
{
    printf("-- bad calls\n");
    geob_mesh *grid = shape_grid(5, 5, 1.0, 1.0, 0.0, 0, 1);
    geob_mesh *other = shape_grid(5, 5, 1.0, 1.0, 0.0, 0, 1);
    geob_exact_workspace *ws = NULL, *ws_other = NULL;
    geob_exact_workspace_create(grid, &ws);
    geob_exact_workspace_create(other, &ws_other);
    double dist[25], xyz[3 * 25];
    geob_exact_path_info info;
    CHECK_STATUS(geob_exact_path(grid, ws, 3, NULL, 0, &info), GEOB_EINVAL, "holds no distances");
    CHECK_STATUS(geob_exact_distance(grid, 25, NULL, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "source vertex 25 of 25");
    CHECK_STATUS(geob_exact_distance(grid, 0, NULL, NULL, dist, NULL, NULL), GEOB_EINVAL,
                 "ws is NULL");
    CHECK_STATUS(geob_exact_distance(grid, 0, NULL, ws_other, dist, NULL, NULL), GEOB_EMISMATCH,
                 "made for another mesh");
    CHECK_STATUS(geob_exact_distance(NULL, 0, NULL, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "mesh is NULL");
    geob_exact_options o;
    geob_exact_options_init(&o);
    o.stop_radius = 0;
    CHECK_STATUS(geob_exact_distance(grid, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "stop_radius = 0");
    geob_exact_options_init(&o);
    o.progress_interval = INFINITY;
    CHECK_STATUS(geob_exact_distance(grid, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "exact options: progress_interval = inf");
    geob_exact_options_init(&o);
    o.n_threads = -2;
    CHECK_STATUS(geob_exact_distance_many(grid, (const geob_id[]){0}, 1, &o, dist, 25), GEOB_EINVAL,
                 "n_threads = -2");
    o.struct_size = 0;
    CHECK_STATUS(geob_exact_distance(grid, 0, &o, ws, dist, NULL, NULL), GEOB_EINVAL,
                 "initialise the struct");
    CHECK_STATUS(geob_exact_distance_many(grid, (const geob_id[]){0, 30}, 2, NULL, dist, 25),
                 GEOB_EINVAL, "source 1 is vertex 30 of 25");
    CHECK_STATUS(geob_exact_distance_many(grid, (const geob_id[]){0}, 1, NULL, dist, 24),
                 GEOB_EINVAL, "ld_dist = 24 is less than n_verts = 25");
    CHECK_STATUS(geob_exact_distance(grid, 0, NULL, ws, dist, NULL, NULL), GEOB_OK, NULL);
    CHECK_STATUS(geob_exact_path(grid, ws, 99, NULL, 0, &info), GEOB_EINVAL,
                 "target vertex 99 of 25");
    CHECK_STATUS(geob_exact_path(other, ws, 3, NULL, 0, &info), GEOB_EMISMATCH, "another mesh");
    CHECK_STATUS(geob_exact_path(grid, ws, 24, xyz, 1, &info), GEOB_ELIMIT, "room for 1");
    CHECK_STATUS(geob_exact_workspace_create(grid, NULL), GEOB_EINVAL, "ws (the output) is NULL");

    /* a mesh kept with errors is refused, naming the error */
    geob_mesh *broken = shape_nonfinite_triangle();
    geob_exact_workspace *wb = NULL;
    geob_exact_workspace_create(broken, &wb);
    CHECK_STATUS(geob_exact_distance(broken, 0, NULL, wb, dist, NULL, NULL), GEOB_EMESH,
                 "vertex 2 has a non-finite coordinate");
    CHECK_STATUS(geob_exact_distance_many(broken, (const geob_id[]){0}, 1, NULL, dist, 3),
                 GEOB_EMESH, "exact: the mesh has an error");
    geob_exact_workspace_free(wb);
    geob_mesh_free(broken);
    geob_exact_workspace_free(ws);
    geob_exact_workspace_free(ws_other);
    geob_exact_workspace_free(NULL);
    geob_mesh_free(grid);
    geob_mesh_free(other);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    geob_mesh *grid = shape_holed_plane(20, 1.0, 0.2);
    size_t nv = geob_mesh_n_verts(grid), k, failures = 0;
    geob_exact_workspace *ws = NULL;
    CHECK_ALLOC_FAILURES("workspace", 100, 5, ws = NULL, geob_exact_workspace_create(grid, &ws),
                         ws == NULL, geob_exact_workspace_free(ws));
    /* runs that cannot grow their pool fail cleanly, and the workspace works after */
    double *dist = malloc(nv * sizeof *dist), *want = malloc(nv * sizeof *want);
    geob_exact_workspace_create(grid, &ws);
    geob_exact_distance(grid, 5, NULL, ws, want, NULL, NULL);
    geob_exact_workspace_free(ws);
    failures = 0;
    int recovered = 1;
    for (k = 1; k < 100; k++) {
        geob_exact_workspace_create(grid, &ws);
        geob_alloc_fail_after(k);
        geob_status st = geob_exact_distance(grid, 5, NULL, ws, dist, NULL, NULL);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK) {
            geob_exact_workspace_free(ws);
            break;
        }
        failures += st == GEOB_ENOMEM && strstr(geob_errmsg(), "no memory") != NULL;
        geob_exact_path_info info;
        recovered &= geob_exact_path(grid, ws, 3, NULL, 0, &info) == GEOB_EINVAL;
        recovered &= geob_exact_distance(grid, 5, NULL, ws, dist, NULL, NULL) == GEOB_OK &&
                     memcmp(dist, want, nv * sizeof *dist) == 0;
        geob_exact_workspace_free(ws);
    }
    CHECK(failures == k - 1 && k > 2 && recovered,
          "distance: allocations 1..%zu failing each give GEOB_ENOMEM; the workspace then "
          "holds no run, and the next run is right",
          k - 1);
    /* with the counts too: each failure is GEOB_ENOMEM, or skips only the compaction of
     * the windows (an optimisation), with the same answer */
    uint32_t *m = malloc(nv * sizeof *m), *m_want = malloc(nv * sizeof *m_want);
    geob_exact_workspace_create(grid, &ws);
    geob_exact_distance(grid, 5, NULL, ws, want, m_want, NULL);
    geob_exact_workspace_free(ws);
    size_t n_enomem = 0, n_right = 0;
    for (k = 1; k < 100; k++) {
        geob_exact_workspace_create(grid, &ws);
        geob_alloc_fail_after(k);
        geob_status st = geob_exact_distance(grid, 5, NULL, ws, dist, m, NULL);
        size_t left = geob_alloc_fail_after(0);
        geob_exact_workspace_free(ws);
        n_enomem += st == GEOB_ENOMEM;
        n_right += st == GEOB_OK && memcmp(m, m_want, nv * sizeof *m) == 0 &&
                   memcmp(dist, want, nv * sizeof *dist) == 0;
        if (st == GEOB_OK && left < k)
            break; /* no allocation failed: all were tried */
    }
    CHECK(n_enomem + n_right == k && n_enomem > 2,
          "distance with counts: allocations 1..%zu "
          "failing: %zu give GEOB_ENOMEM, %zu the same answer (compaction skipped)",
          k - 1, n_enomem, n_right - 1);
    free(m);
    free(m_want);
    const geob_id src[] = {0, 5, 9};
    double *rows = malloc(3 * nv * sizeof *rows);
    CHECK_ALLOC_FAILURES("distance_many", 200, 3, (void)0,
                         geob_exact_distance_many(grid, src, 3, NULL, rows, nv), 1, (void)0);
    free(rows);
    free(dist);
    free(want);
    geob_mesh_free(grid);
}

/* ---- seeded runs ------------------------------------------------------------------------- */

/* A seeded run from seeds at values against min over k of values[k] + a single run from
 * seeds[k]: the largest relative difference (INFINITY where one is infinite and the
 * other not), and how many vertices were compared (finite on both). */
static double seeded_error(const geob_mesh *mesh, const geob_id *seeds, const double *values,
                           size_t n_seeds, double stop_radius, size_t *n_finite)
{
    size_t nv = geob_mesh_n_verts(mesh);
    double *want = malloc(nv * sizeof *want), *one = malloc(nv * sizeof *one);
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(mesh, &ws);
    for (size_t v = 0; v < nv; v++)
        want[v] = INFINITY;
    for (size_t k = 0; k < n_seeds; k++) {
        geob_exact_distance(mesh, seeds[k], NULL, ws, one, NULL, NULL);
        for (size_t v = 0; v < nv; v++)
            want[v] = fmin(want[v], values[k] + one[v]);
    }
    double worst = INFINITY;
    *n_finite = 0;
    if (exact_run_seeded(mesh, seeds, values, n_seeds, stop_radius, ws) == GEOB_OK) {
        worst = 0;
        for (size_t v = 0; v < nv; v++) {
            double w = want[v] <= stop_radius ? want[v] : INFINITY, got = ws->dist[v];
            if (isinf(w) || isinf(got)) {
                if (isinf(w) != isinf(got))
                    worst = INFINITY;
                continue;
            }
            (*n_finite)++;
            worst = fmax(worst, w > 0 ? fabs(got - w) / w : fabs(got));
        }
    } else {
        printf("FAIL seeded run: %s\n", geob_errmsg());
    }
    free(want);
    free(one);
    geob_exact_workspace_free(ws);
    return worst;
}

static void test_seeded(void)
{
    printf("-- seeded runs: min over seeds of value + exact distance\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    const double *x = geob_mesh_coords(plane);
    const double at[5][3] = {{0.5, 0.5, 0},
                             {-0.5, -0.5, 0},
                             {1.9, -1.3, 0},
                             {-1.5, 1.5, 0},
                             {0.0, -0.5, 0}};
    geob_id seeds[7];
    double values[7] = {0.0, 0.35, 1.125, 0.5, 0.8, 0.2, 2.5};
    for (int k = 0; k < 5; k++)
        seeds[k] = shape_nearest_vertex(plane, at[k][0], at[k][1], at[k][2]);
    seeds[5] = seeds[2]; /* repeated, at a lower value: that one counts */
    seeds[6] = seeds[0]; /* repeated, higher: ignored */
    size_t n_finite;
    double err = seeded_error(plane, seeds, values, 7, INFINITY, &n_finite);
    CHECK(err <= 1e-12 && n_finite == geob_mesh_n_verts(plane) - 9 * 9,
          "holed plane, 7 seeds (hole corners, the open side, the far corner, repeats) at "
          "values 0..2.5: max relative difference to the min over single runs %.2g (<= 1e-12) "
          "over %zu vertices",
          err, n_finite);
    err = seeded_error(plane, seeds + 2, values + 2, 1, INFINITY, &n_finite);
    CHECK(err <= 1e-12,
          "one seed at value 1.125 (%.2f, %.2f): the single run plus 1.125, "
          "max relative difference %.2g",
          x[3 * seeds[2]], x[3 * seeds[2] + 1], err);
    err = seeded_error(plane, seeds, values, 5, 1.7, &n_finite);
    CHECK(err <= 1e-12 && n_finite > 100,
          "stop_radius 1.7 (a value): the same within it, "
          "INFINITY beyond; max relative difference %.2g over %zu vertices",
          err, n_finite);

    /* no path tracing from a seeded run */
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(plane, &ws);
    exact_run_seeded(plane, seeds, values, 5, INFINITY, ws);
    geob_exact_path_info info;
    CHECK_STATUS(geob_exact_path(plane, ws, 3, NULL, 0, &info), GEOB_EINVAL, "holds no distances");

    /* bad input, named */
    geob_mesh *other = shape_grid(5, 5, 1.0, 1.0, 0.0, 0, 1);
    geob_exact_workspace *ws_other = NULL;
    geob_exact_workspace_create(other, &ws_other);
    geob_id bad_seed[2] = {seeds[0], 100000};
    double bad_value[2] = {0.5, -0.25}, inf_value[1] = {INFINITY}, nan_value[1] = {NAN};
    CHECK_STATUS(exact_run_seeded(NULL, seeds, values, 1, INFINITY, ws), GEOB_EINVAL,
                 "mesh is NULL");
    CHECK_STATUS(exact_run_seeded(plane, seeds, values, 1, INFINITY, NULL), GEOB_EINVAL,
                 "ws is NULL");
    CHECK_STATUS(exact_run_seeded(plane, NULL, values, 1, INFINITY, ws), GEOB_EINVAL,
                 "seeds is NULL");
    CHECK_STATUS(exact_run_seeded(plane, seeds, NULL, 1, INFINITY, ws), GEOB_EINVAL,
                 "values is NULL");
    CHECK_STATUS(exact_run_seeded(plane, seeds, values, 0, INFINITY, ws), GEOB_EINVAL, "no seeds");
    CHECK_STATUS(exact_run_seeded(plane, bad_seed, values, 2, INFINITY, ws), GEOB_EINVAL,
                 "seed 1 is vertex 100000 of");
    CHECK_STATUS(exact_run_seeded(plane, seeds, bad_value, 2, INFINITY, ws), GEOB_EINVAL,
                 "seed 1 (vertex");
    CHECK_STATUS(exact_run_seeded(plane, seeds, bad_value, 2, INFINITY, ws), GEOB_EINVAL,
                 "value -0.25, must be finite and >= 0");
    CHECK_STATUS(exact_run_seeded(plane, seeds, inf_value, 1, INFINITY, ws), GEOB_EINVAL,
                 "value inf");
    CHECK_STATUS(exact_run_seeded(plane, seeds, nan_value, 1, INFINITY, ws), GEOB_EINVAL,
                 "value nan");
    CHECK_STATUS(exact_run_seeded(plane, seeds, values, 1, 0.0, ws), GEOB_EINVAL,
                 "stop_radius = 0");
    CHECK_STATUS(exact_run_seeded(plane, seeds, values, 1, NAN, ws), GEOB_EINVAL,
                 "stop_radius = nan");
    CHECK_STATUS(exact_run_seeded(plane, seeds, values, 1, INFINITY, ws_other), GEOB_EMISMATCH,
                 "made for another mesh");

    /* allocation failures: GEOB_ENOMEM with a message, and the workspace works after */
    size_t k, failures = 0;
    int recovered = 1;
    for (k = 1; k < 100; k++) {
        geob_exact_workspace_free(ws);
        ws = NULL;
        geob_exact_workspace_create(plane, &ws); /* fresh: its pool and heap must grow */
        geob_alloc_fail_after(k);
        geob_status st = exact_run_seeded(plane, seeds, values, 5, INFINITY, ws);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        failures += st == GEOB_ENOMEM && strstr(geob_errmsg(), "no memory") != NULL;
        recovered &= exact_run_seeded(plane, seeds, values, 5, INFINITY, ws) == GEOB_OK;
    }
    CHECK(failures == k - 1 && k > 2 && recovered,
          "seeded run: allocations 1..%zu failing "
          "each give GEOB_ENOMEM with a message; the next run works",
          k - 1);
    geob_exact_workspace_free(ws);
    geob_exact_workspace_free(ws_other);
    geob_mesh_free(other);
    geob_mesh_free(plane);
}

/* A seeded run on an evaluation scan: 6 seeds spread by vertex id, values up to a
 * fifth of the scan's size. */
static void test_seeded_eval(const char *dir, const char *name)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s/incomplete.ply", dir, name);
    geob_mesh *mesh = NULL;
    if (geob_mesh_read(path, NULL, &mesh) != GEOB_OK) {
        CHECK(0, "%s: %s", path, geob_errmsg());
        return;
    }
    size_t nv = geob_mesh_n_verts(mesh);
    const double *x = geob_mesh_coords(mesh);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < nv; v++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], x[3 * v + (size_t)a]);
            hi[a] = fmax(hi[a], x[3 * v + (size_t)a]);
        }
    double size = dist3(lo, hi);
    geob_id seeds[6];
    double values[6];
    uint64_t rng = 7;
    for (int k = 0; k < 6; k++) {
        seeds[k] = (geob_id)((size_t)(k * 2 + 1) * nv / 12);
        values[k] = 0.2 * size * shape_random(&rng);
    }
    values[0] = 0;
    size_t n_finite;
    double err = seeded_error(mesh, seeds, values, 6, INFINITY, &n_finite);
    CHECK(err <= 1e-12 && n_finite > nv / 2,
          "%s: 6 seeds at values 0..%.3g: max relative "
          "difference to the min over single runs %.2g (<= 1e-12) over %zu vertices",
          name, 0.2 * size, err, n_finite);
    geob_mesh_free(mesh);
}

/* ---- evaluation cases -------------------------------------------------------------------- */

/* holed_dist of pairs_all.tsv against exact runs from the first `max_sources` distinct
 * sources of the file. */
static void test_eval_case(const char *dir, const char *name, size_t max_sources)
{
    test_eval c;
    char why[2400];
    if (!test_eval_read(dir, name, &c, why, sizeof why)) {
        CHECK(0, "%s", why);
        return;
    }
    const geob_mesh *mesh = c.mesh;
    const test_eval_pair *pair = c.pairs;
    size_t n = c.n_pairs;
    size_t nv = geob_mesh_n_verts(mesh);
    double *dist = malloc(nv * sizeof *dist);
    uint8_t *done = calloc(n, 1);
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(mesh, &ws);
    size_t n_sources = 0, compared = 0, over = 0, n_rim_known = 0, rim_differ = 0;
    double worst = 0, t0 = geob_seconds();
    for (size_t a = 0; a < n && n_sources < max_sources; a++) {
        if (done[a])
            continue;
        if (geob_exact_distance(mesh, pair[a].i, NULL, ws, dist, NULL, NULL) != GEOB_OK)
            break;
        n_sources++;
        for (size_t b = a; b < n; b++)
            if (!done[b] && pair[b].i == pair[a].i) {
                double got = dist[pair[b].j], want = pair[b].holed;
                double rel = isinf(want) ? (isinf(got) ? 0 : INFINITY)
                                         : fabs(got - want) / fmax(want, 1e-300);
                worst = fmax(worst, rel);
                over += rel > 1e-9;
                compared++;
                geob_exact_path_info info;
                if (pair[b].rim_run >= 0 &&
                    geob_exact_path(mesh, ws, pair[b].j, NULL, 0, &info) == GEOB_OK) {
                    n_rim_known++;
                    rim_differ += info.n_rim != (uint32_t)pair[b].rim_run ||
                                  (isfinite(want) && fabs(info.length - got) > 1e-12 * got);
                }
                done[b] = 1;
            }
    }
    double seconds = geob_seconds() - t0;
    CHECK(n_sources == max_sources && compared > 100 && over == 0,
          "%s: %zu pairs from %zu sources against holed_dist (CGAL): max relative difference "
          "%.3g (<= 1e-9), %zu over; %.3f s a source with the paths",
          name, compared, n_sources, worst, over, seconds / (double)n_sources);
    CHECK(rim_differ == 0,
          "%s: paths as long as their distance, and m_h equal to the rim "
          "edges the reference path runs along (exact_path_boundary_edges), for %zu of %zu "
          "pairs",
          name, n_rim_known - rim_differ, n_rim_known);
    free(dist);
    free(done);
    geob_exact_workspace_free(ws);
    test_eval_free(&c);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void test_eval_cases(void)
{
    printf("-- evaluation cases: exact against the independent exact geodesics\n");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/eval/cases", check_shared_dir());
    DIR *d = opendir(dir);
    if (!d) {
        check_shared_missing(dir);
        return;
    }
    char *names[64];
    size_t n = 0;
    struct dirent *ent;
    while ((ent = readdir(d)) && n < 64) {
        if (ent->d_name[0] == '.')
            continue;
        char probe[2048];
        snprintf(probe, sizeof probe, "%s/%s/pairs_all.tsv", dir, ent->d_name);
        FILE *f = fopen(probe, "r");
        if (!f)
            continue;
        fclose(f);
        names[n++] = strdup(ent->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof *names, compare_names);
    for (size_t c = 0; c < n; c++) {
        test_eval_case(dir, names[c], 8);
        if (c == 0)
            test_seeded_eval(dir, names[c]);
        free(names[c]);
    }
    if (n == 0)
        check_shared_missing(dir);
}

/* Generated degenerate sheets (tests/degenerate.h): exact geodesics on flat ones are the
 * straight segments, and on bumpy ones symmetric, triangular and never longer than a
 * traced path, within 1e-12; every path traced arrives. Seeds 1..50 of each kind (all
 * of them pass on bench/bench_exact_props's 2,000 of each) and of sheets with every kind
 * mixed (docs/testing.md). */
static void test_degenerate_sheets(void)
{
    printf("-- degenerate sheets: caps, vertices on edges, slivers, needles, twins, every kind "
           "mixed\n");
    static const sheet_defect kinds[] = {SHEET_CAP,    SHEET_ON_EDGE, SHEET_SLIVER,
                                         SHEET_NEEDLE, SHEET_TWIN,    SHEET_DEFECT_COUNT};
    static const char *const names[] = {"caps",  "vertices on edges", "slivers", "needles",
                                        "twins", "every kind"};
    for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++) {
        exact_properties r;
        memset(&r, 0, sizeof r);
        size_t sheets = 0, moved = 0;
        for (uint64_t seed = 1; seed <= 50; seed++) {
            /* as bench_exact_props draws them: odd seeds flat, 8 sources */
            degenerate_sheet sheet = shape_degenerate_sheet(seed, seed % 2 == 1, kinds[k]);
            check_exact_properties(&sheet, 8, seed, &r);
            sheets += sheet.mesh != NULL;
            moved += sheet.n_moved;
            degenerate_sheet_free(&sheet);
        }
        CHECK(sheets == 50 && moved >= 50 && exact_properties_violations(&r) == 0,
              "%s: %zu sheets, %zu vertices moved, %zu runs, %zu comparisons: %zu off the "
              "straight segment (worst %.2g), %zu asymmetric (%.2g), %zu past the triangle "
              "inequality (%.2g), %zu longer than a traced path (%.2g), %zu failed calls%s%s",
              names[k], sheets, moved, r.n_sources, r.n_compared, r.flat, r.worst_flat, r.symmetry,
              r.worst_symmetry, r.triangle, r.worst_triangle, r.path, r.worst_path, r.failed,
              r.first[0] ? "; first: " : "", r.first);
    }
}

/* Sheets of bench_exact_props that once failed, each for its own reason: two images a
 * hair apart whose crossing rounding lost (a needle's ends, seed 376), traces stuck at
 * a needle's far end (91), behind a vertex on a straight line (33), between twins and a
 * needle (587, 997, 439, 464, 480), a vertex whose every face is degenerate, left
 * unreached beside its twin (13700), and windows from a needle's two ends that tied in
 * the middle of a piece, the nearer end's losing what it won at the piece's end (needle
 * sheets 99, 170 and 270), a clip by an edge's end that cancelled to 1e-6 of the edge
 * past a needle (1906), a spread from a needle's end a hair off an edge (7985, 9776)
 * and the rays of a needle's end a hair past an edge's end vertex (9909). Some hold only
 * while one rule holds (bench/mutate.sh): a crossing of two windows a hair apart kept
 * (2764, 2970, 9710), a piece taken where the newcomer wins at its end (3147), a trace
 * stepping to and fro between a needle's edges sent along the edge (needle sheets 3751,
 * 6311). */
static void test_sheets_that_broke(void)
{
    printf("-- degenerate sheets that once broke exact geodesics\n");
    static const struct {
        uint64_t seed;
        sheet_defect kind;
    } cases[] = {
        {376, SHEET_NEEDLE},        {91, SHEET_NEEDLE},         {33, SHEET_NEEDLE},
        {587, SHEET_DEFECT_COUNT},  {997, SHEET_DEFECT_COUNT},  {439, SHEET_DEFECT_COUNT},
        {464, SHEET_DEFECT_COUNT},  {480, SHEET_DEFECT_COUNT},  {13700, SHEET_DEFECT_COUNT},
        {808, SHEET_DEFECT_COUNT},  {4474, SHEET_DEFECT_COUNT}, {5309, SHEET_DEFECT_COUNT},
        {4666, SHEET_DEFECT_COUNT}, {6784, SHEET_DEFECT_COUNT}, {99, SHEET_NEEDLE},
        {170, SHEET_NEEDLE},        {270, SHEET_NEEDLE},        {1906, SHEET_DEFECT_COUNT},
        {7985, SHEET_DEFECT_COUNT}, {9776, SHEET_DEFECT_COUNT}, {9909, SHEET_DEFECT_COUNT},
        {2764, SHEET_DEFECT_COUNT}, {2970, SHEET_DEFECT_COUNT}, {9710, SHEET_DEFECT_COUNT},
        {3147, SHEET_DEFECT_COUNT}, {3751, SHEET_NEEDLE},       {6311, SHEET_NEEDLE}};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        exact_properties r;
        memset(&r, 0, sizeof r);
        degenerate_sheet sheet =
            shape_degenerate_sheet(cases[k].seed, cases[k].seed % 2 == 1, cases[k].kind);
        check_exact_properties(&sheet, 8, cases[k].seed, &r);
        CHECK(sheet.mesh != NULL && r.n_sources == 8 && exact_properties_violations(&r) == 0,
              "sheet %llu: %zu runs, %zu comparisons, %zu violations%s%s",
              (unsigned long long)cases[k].seed, r.n_sources, r.n_compared,
              exact_properties_violations(&r), r.first[0] ? "; first: " : "", r.first);
        degenerate_sheet_free(&sheet);
    }
}

/* ../shared/repro/exact_caps: a vertex on the midpoint of its own face's far edge (a
 * flat sheet, and the same glued into a closed pillow), and a holed sheet with 169
 * vertices on or next to edges: every distance within 1e-12 of the straight segment
 * (the sheets are flat), CGAL's truth for the four pairs, and every path traced. */
static void test_repro_caps(void)
{
    printf("-- ../shared/repro/exact_caps: zero-area caps\n");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/repro/exact_caps", check_shared_dir());
    static const char *const sheets[] = {"single_cap.off", "pillow_cap.off"};
    for (int k = 0; k < 2; k++) {
        char path[2048];
        snprintf(path, sizeof path, "%s/%s", dir, sheets[k]);
        geob_mesh *mesh = NULL;
        if (access(path, R_OK) != 0) {
            check_shared_missing(path);
            continue;
        }
        CHECK_STATUS(geob_mesh_read(path, NULL, &mesh), GEOB_OK, NULL);
        if (!mesh)
            continue;
        size_t n = geob_mesh_n_verts(mesh), top = 41 * 41; /* the flat sheet's vertices */
        const double *xyz = geob_mesh_coords(mesh);
        double *dist = malloc(n * sizeof *dist), worst = 0, h = geob_mesh_mean_edge_length(mesh);
        uint32_t *m = malloc(n * sizeof *m), *mh = malloc(n * sizeof *mh);
        geob_exact_workspace *ws = NULL;
        geob_exact_workspace_create(mesh, &ws);
        const geob_id from[] = {828, 948, 0, 840};
        size_t over = 0, failed = 0;
        for (int s = 0; s < 4; s++) {
            if (geob_exact_distance(mesh, from[s], NULL, ws, dist, m, mh) != GEOB_OK) {
                failed++;
                continue;
            }
            const double *p = xyz + 3 * (size_t)from[s];
            for (size_t v = 0; v < top && v < n; v++) {
                const double *q = xyz + 3 * v;
                double truth = sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                                    (q[2] - p[2]) * (q[2] - p[2]));
                double rel = fabs(dist[v] - truth) / fmax(truth, h);
                worst = fmax(worst, rel);
                over += rel > 1e-12;
            }
        }
        CHECK(failed == 0 && over == 0,
              "%s: distances from 4 vertices (the cap's among them), "
              "paths traced to every vertex, each within 1e-12 of the straight segment "
              "(worst %.2g, %zu over, %zu runs failed)",
              sheets[k], worst, over, failed);
        free(dist);
        free(m);
        free(mh);
        geob_exact_workspace_free(ws);
        geob_mesh_free(mesh);
    }
    /* the holed sheet: CGAL's truth, and every source traced */
    char path[2048], truth_path[2048];
    snprintf(path, sizeof path, "%s/incomplete.ply", dir);
    snprintf(truth_path, sizeof truth_path, "%s/truth.tsv", dir);
    FILE *tf = fopen(truth_path, "r");
    geob_mesh *mesh = NULL;
    if (!tf || access(path, R_OK) != 0) {
        check_shared_missing(tf ? path : truth_path);
        if (tf)
            fclose(tf);
        return;
    }
    CHECK_STATUS(geob_mesh_read(path, NULL, &mesh), GEOB_OK, NULL);
    char line[512];
    size_t pairs = 0, off = 0;
    double worst = 0;
    geob_exact_workspace *ws = NULL;
    size_t n = mesh ? geob_mesh_n_verts(mesh) : 0;
    double *dist = malloc((n ? n : 1) * sizeof *dist);
    uint32_t *m = malloc((n ? n : 1) * sizeof *m), *mh = malloc((n ? n : 1) * sizeof *mh);
    if (mesh)
        geob_exact_workspace_create(mesh, &ws);
    while (mesh && fgets(line, sizeof line, tf)) {
        unsigned i, j;
        double truth, holed;
        if (sscanf(line, "%u %u %lf %lf", &i, &j, &truth, &holed) != 4)
            continue; /* the header */
        if (geob_exact_distance(mesh, i, NULL, ws, dist, NULL, NULL) != GEOB_OK)
            continue;
        double rel = fabs(dist[j] - holed) / holed;
        worst = fmax(worst, rel);
        off += rel > 1e-12;
        pairs++;
    }
    fclose(tf);
    CHECK(pairs == 4 && off == 0,
          "incomplete.ply: %zu pairs against CGAL's holed geodesic, "
          "worst %.2g (%zu past 1e-12)",
          pairs, worst, off);
    size_t failed = 0, runs = 0;
    for (size_t s = 0; mesh && s < n; s += 7, runs++)
        failed += geob_exact_distance(mesh, (geob_id)s, NULL, ws, dist, m, mh) != GEOB_OK;
    CHECK(mesh && failed == 0,
          "incomplete.ply: %zu sources (every 7th vertex, 840 and 882 "
          "among them), every vertex's path traced: %zu failed (%s)",
          runs, failed, failed ? geob_errmsg() : "none");
    free(dist);
    free(m);
    free(mh);
    geob_exact_workspace_free(ws);
    geob_mesh_free(mesh);
}

/* Several sources at once: on a jittered plane the distance to the nearest of them is
 * the nearest Euclidean one; a source twice changes nothing; the run gives no paths. */
static void test_several_sources(void)
{
    printf("-- several sources\n");
    geob_mesh *grid = shape_grid(31, 31, 2.385, 2.385, 0.2, 0, 5);
    size_t n = geob_mesh_n_verts(grid);
    const double *x = geob_mesh_coords(grid);
    const geob_id sources[] = {0, 480, 959, 480};
    geob_exact_workspace *ws = NULL;
    geob_exact_workspace_create(grid, &ws);
    double *d = malloc(n * sizeof *d);
    CHECK_STATUS(geob_exact_distance_from(grid, sources, 4, NULL, ws, d), GEOB_OK, NULL);
    double worst = 0;
    for (size_t v = 0; v < n; v++) {
        double want = INFINITY;
        for (size_t k = 0; k < 4; k++)
            want = fmin(want, dist3(x + 3 * (size_t)sources[k], x + 3 * v));
        worst = fmax(worst, fabs(d[v] - want) / fmax(want, 1e-300));
    }
    CHECK(worst < 1e-12, "the nearest of 4 sources (one twice): the nearest segment to %.2g",
          worst);
    geob_exact_path_info info;
    CHECK_STATUS(geob_exact_path(grid, ws, 3, NULL, 0, &info), GEOB_EINVAL, NULL);
    geob_exact_options o;
    geob_exact_options_init(&o);
    o.stop_radius = 0.5;
    geob_exact_distance_from(grid, sources, 3, &o, ws, d);
    size_t beyond = 0, wrong = 0;
    for (size_t v = 0; v < n; v++) {
        double want = INFINITY;
        for (size_t k = 0; k < 3; k++)
            want = fmin(want, dist3(x + 3 * (size_t)sources[k], x + 3 * v));
        beyond += want > 0.5 + 1e-9 && d[v] < INFINITY;
        wrong += want < 0.5 - 1e-9 && !(fabs(d[v] - want) <= 1e-12 * want + 1e-15);
    }
    CHECK(beyond == 0 && wrong == 0,
          "stop_radius 0.5: inf beyond it (%zu not), the distance "
          "within (%zu not)",
          beyond, wrong);
    const geob_id bad[] = {0, (geob_id)n};
    CHECK_STATUS(geob_exact_distance_from(grid, bad, 2, NULL, ws, d), GEOB_EINVAL,
                 "source 1 is vertex");
    CHECK_STATUS(geob_exact_distance_from(grid, sources, 0, NULL, ws, d), GEOB_EINVAL,
                 "no sources");
    free(d);
    geob_exact_workspace_free(ws);
    geob_mesh_free(grid);
}

/* Where a path's points lie (geob_exact_path_places): each on the edge whose ends it
 * names, the source and the target their own vertex twice; the arrays checked. */
static void test_path_places(void)
{
    printf("-- where a path's points lie\n");
    geob_mesh *plane = shape_holed_plane(20, 1.0, 0.3);
    geob_id s = shape_nearest_vertex(plane, -0.8, 0.0, 0),
            t = shape_nearest_vertex(plane, 0.8, 0.05, 0);
    run r = exact_from(plane, s, 0);
    geob_exact_path_info info;
    geob_exact_path(plane, r.ws, t, NULL, 0, &info);
    double *xyz = malloc(3 * info.n_points * sizeof *xyz);
    geob_id *ends = malloc(2 * info.n_points * sizeof *ends);
    CHECK_STATUS(geob_exact_path_places(plane, r.ws, t, xyz, ends, info.n_points, &info), GEOB_OK,
                 NULL);
    const double *x = geob_mesh_coords(plane);
    double worst = 0;
    for (size_t k = 0; k < info.n_points; k++) {
        const double *a = x + 3 * (size_t)ends[2 * k], *b = x + 3 * (size_t)ends[2 * k + 1];
        double ab[3], ap[3], l2 = 0, along = 0;
        for (int i = 0; i < 3; i++) {
            ab[i] = b[i] - a[i];
            ap[i] = xyz[3 * k + i] - a[i];
            l2 += ab[i] * ab[i];
            along += ab[i] * ap[i];
        }
        double u = l2 > 0 ? along / l2 : 0, off = 0;
        for (int i = 0; i < 3; i++)
            off = fmax(off, fabs(a[i] + u * ab[i] - xyz[3 * k + i]));
        worst = fmax(worst, u < -1e-12 || u > 1 + 1e-12 ? INFINITY : off);
    }
    size_t last = info.n_points - 1;
    CHECK(worst < 1e-12 && ends[0] == s && ends[1] == s && ends[2 * last] == t &&
              ends[2 * last + 1] == t,
          "%zu points around the hole, each on its edge (%.2g), the ends their vertices",
          info.n_points, worst);
    CHECK_STATUS(geob_exact_path_places(plane, r.ws, t, NULL, ends, 2, &info), GEOB_ELIMIT,
                 "ends has room for 2");
    free(xyz);
    free(ends);
    run_free(&r);
    geob_mesh_free(plane);
}

int main(void)
{
    test_plane();
    test_holed_plane();
    test_cone_cylinder();
    test_saddle();
    test_odd_meshes();
    test_components_and_stops();
    test_many();
    test_errors();
    test_alloc_failures();
    test_seeded();
    test_eval_cases();
    test_degenerate_sheets();
    test_sheets_that_broke();
    test_repro_caps();
    test_several_sources();
    test_path_places();
    return check_report("test_exact");
}
