/*
 * Tests of hole filling: a planar square hole refilled flat (geodesics across it are
 * straight lines), a spherical cap cut off and refilled (geodesics across it follow the
 * great circle), bow-ties and non-manifold edges, the filled mesh's invariants (scan
 * ids, coordinates and faces kept bit for bit; no new non-manifold element), bad
 * input, cancel, allocation failures, and the real scans of ../shared when present.
 */
#include "check.h"
#include "core/core.h"
#include "fill/fill.h"
#include "shapes.h"
#include "util.h"
#include "core/vec3.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Fast-marching distance between two vertices of a mesh. */
static double fmm_between(const geob_mesh *mesh, geob_id a, geob_id b)
{
    geob_fmm_workspace *ws = NULL;
    double *dist = malloc(geob_mesh_n_verts(mesh) * sizeof *dist);
    double d = NAN;
    if (dist && geob_fmm_workspace_create(mesh, &ws) == GEOB_OK &&
        geob_fmm_distance(mesh, a, NULL, ws, dist, NULL, NULL) == GEOB_OK)
        d = dist[b];
    geob_fmm_workspace_free(ws);
    free(dist);
    return d;
}

/* The filled mesh keeps the scan: same vertex ids and coordinates bit for bit, the
 * scan's faces first in order, and no non-manifold element the scan lacks. */
static void check_keeps_scan(const geob_mesh *scan, const geob_fill *fill, const char *what)
{
    const geob_mesh *m = geob_fill_mesh(fill);
    size_t nv = geob_mesh_n_verts(scan), nf = geob_mesh_n_faces(scan);
    CHECK(geob_fill_n_scan_verts(fill) == nv && geob_fill_n_scan_faces(fill) == nf &&
              geob_mesh_n_verts(m) >= nv && geob_mesh_n_faces(m) >= nf,
          "%s: %zu scan vertices and %zu faces first, of %zu and %zu", what, nv, nf,
          geob_mesh_n_verts(m), geob_mesh_n_faces(m));
    CHECK(memcmp(geob_mesh_coords(m), geob_mesh_coords(scan), 3 * nv * sizeof(double)) == 0,
          "%s: every scan vertex keeps its id and coordinates bit for bit", what);
    CHECK(memcmp(geob_mesh_faces(m), geob_mesh_faces(scan), 3 * nf * sizeof(geob_id)) == 0,
          "%s: the scan's faces come first, in order", what);
    CHECK(geob_mesh_n_nonmanifold_edges(m) <= geob_mesh_n_nonmanifold_edges(scan) &&
              geob_mesh_n_nonmanifold_vertices(m) <= geob_mesh_n_nonmanifold_vertices(scan),
          "%s: non-manifold edges %zu (scan %zu), vertices %zu (scan %zu)", what,
          geob_mesh_n_nonmanifold_edges(m), geob_mesh_n_nonmanifold_edges(scan),
          geob_mesh_n_nonmanifold_vertices(m), geob_mesh_n_nonmanifold_vertices(scan));
    size_t open = geob_fill_n_loops(fill) - geob_fill_n_filled(fill);
    CHECK(geob_mesh_n_rim_loops(m) <= open + 0,
          "%s: %zu rim loops left in the filled mesh, %zu loops reported open", what,
          geob_mesh_n_rim_loops(m), open);
    CHECK(geob_mesh_problem_count(m, GEOB_PROBLEM_REPEATED_VERTEX) == 0 &&
              geob_mesh_n_errors(m) == geob_mesh_n_errors(scan),
          "%s: no face repeats a vertex; errors %zu as in the scan", what, geob_mesh_n_errors(m));
}

static void test_planar_hole(void)
{
    printf("-- a square hole in a plane\n");
    geob_mesh *scan = shape_holed_plane(20, 1.0, 0.4);
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
    if (!fill) {
        geob_mesh_free(scan);
        return;
    }
    /* two loops: the hole's, and the outer border's, whose only patch would lie on
     * the scan itself (a plane): that one stays open */
    CHECK(geob_fill_n_loops(fill) == 2 && geob_fill_n_filled(fill) == 1,
          "two loops, one filled (%zu of %zu)", geob_fill_n_filled(fill), geob_fill_n_loops(fill));
    for (size_t k = 0; k < geob_fill_n_loops(fill); k++) {
        geob_fill_loop r;
        CHECK_STATUS(geob_fill_loop_report(fill, k, &r), GEOB_OK, NULL);
        if (r.n_rim_edges == 32)
            CHECK(r.filled && r.n_verts_added > 10 && r.reason[0] == '\0',
                  "the hole (loop %zu, %zu rim edges): filled, %zu vertices and %zu faces added",
                  r.loop, r.n_rim_edges, r.n_verts_added, r.n_faces_added);
        else
            CHECK(!r.filled && r.n_rim_edges == 80 && strstr(r.reason, "would lie on scan face") &&
                      strstr(r.reason, "the scan's outer border, not a hole"),
                  "the outer border (loop %zu, %zu rim edges): open, \"%s\"", r.loop, r.n_rim_edges,
                  r.reason);
    }
    check_keeps_scan(scan, fill, "square hole");
    const geob_mesh *m = geob_fill_mesh(fill);
    const double *x = geob_mesh_coords(m);
    double worst_z = 0;
    for (size_t v = geob_fill_n_scan_verts(fill); v < geob_mesh_n_verts(m); v++)
        worst_z = fmax(worst_z, fabs(x[3 * v + 2]));
    CHECK(worst_z < 1e-12, "the patch lies in the plane: largest |z| %.3g", worst_z);
    /* patch edges as long as the scan's (0.1): the density rule */
    double longest = 0;
    const geob_id *t = geob_mesh_faces(m);
    for (size_t f = geob_fill_n_scan_faces(fill); f < geob_mesh_n_faces(m); f++)
        for (int k = 0; k < 3; k++) {
            const double *p = x + 3 * (size_t)t[3 * f + k],
                         *q = x + 3 * (size_t)t[3 * f + (k + 1) % 3];
            longest = fmax(longest, hypot(p[0] - q[0], p[1] - q[1]));
        }
    CHECK(longest < 0.25,
          "patch edges refined to the scan's scale: longest %.4g (scan 0.1, "
          "diagonals 0.141)",
          longest);

    const double ends[][4] = {{-0.8, 0.0, 0.8, 0.0}, {-0.8, -0.3, 0.7, 0.5}, {0.0, -0.9, 0.1, 0.9}};
    for (size_t i = 0; i < sizeof ends / sizeof *ends; i++) {
        size_t n = geob_fill_n_scan_verts(fill);
        geob_id a = shape_nearest_vertex_of(m, n, ends[i][0], ends[i][1], 0);
        geob_id b = shape_nearest_vertex_of(m, n, ends[i][2], ends[i][3], 0);
        const double *pa = x + 3 * (size_t)a, *pb = x + 3 * (size_t)b;
        double straight = hypot(pa[0] - pb[0], pa[1] - pb[1]);
        double on_scan = fmm_between(scan, a, b), on_fill = fmm_between(m, a, b);
        CHECK(fabs(on_fill - straight) <= 0.005 * straight,
              "across the hole (%g,%g)-(%g,%g): filled %.6f, straight %.6f (%.3f %%), on the scan "
              "%.6f",
              pa[0], pa[1], pb[0], pb[1], on_fill, straight, 100 * (on_fill / straight - 1),
              on_scan);
    }
    geob_fill_free(fill);

    /* fixed_rings 1 and uniform weights: flat too; no fairing: flat */
    geob_fill_options o;
    geob_fill_options_init(&o);
    o.fixed_rings = 1;
    o.cotangent = 0;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_OK, NULL);
    CHECK(fill && geob_fill_n_filled(fill) == 1,
          "uniform weights, rim alone held: the hole filled");
    geob_fill_free(fill);
    o.fair = 0;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_OK, NULL);
    CHECK(fill && geob_fill_n_filled(fill) == 1, "without fairing: the hole filled");
    geob_fill_free(fill);
    geob_mesh_free(scan);
}

/* A square hole in a plane with a triangle standing through it (a piece of scan of its
 * own, in x = 0, whose loop is a fin's): every patch across the hole crosses it. The
 * patch is kept and its crossings reported, since geodesics follow the mesh's
 * connectivity; keep_crossing = 0 leaves the hole open. */
static void test_crossing_patch(void)
{
    printf("-- a patch that crosses the scan is kept, with its crossings\n");
    geob_mesh *plane = shape_holed_plane(20, 1.0, 0.4);
    size_t nv = geob_mesh_n_verts(plane), nf = geob_mesh_n_faces(plane);
    const double standing[9] = {0, -0.1, -0.5, 0, 0.1, -0.5, 0, 0.0, 0.5};
    geob_mesh *scan = shape_with_triangle(plane, standing);
    CHECK(scan != NULL, "the holed plane with a triangle standing through its hole");
    geob_mesh_free(plane);
    if (!scan)
        return;
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
    if (!fill) {
        geob_mesh_free(scan);
        return;
    }
    size_t hole = GEOB_NONE;
    for (size_t k = 0; k < geob_fill_n_loops(fill); k++) {
        geob_fill_loop r;
        size_t n_pairs = 99;
        const char *first = NULL;
        geob_fill_loop_report(fill, k, &r);
        CHECK_STATUS(geob_fill_loop_crossings(fill, k, &n_pairs, &first), GEOB_OK, NULL);
        if (r.n_rim_edges == 32) {
            hole = k;
            char want[64];
            snprintf(want, sizeof want, "it crosses scan face %zu", nf);
            CHECK(r.filled && n_pairs > 0 && first && strcmp(first, want) == 0,
                  "the hole (loop %zu): filled, crossing the standing triangle in %zu face "
                  "pairs (\"%s\")",
                  k, n_pairs, first ? first : "(null)");
        } else
            CHECK(!r.filled && n_pairs == 0 && first && !first[0],
                  "loop %zu (%zu rim edges, the border or the fin's): open, no crossings "
                  "reported (\"%s\")",
                  k, r.n_rim_edges, r.reason);
    }
    CHECK(geob_fill_n_filled(fill) == 1 && geob_fill_n_crossing(fill) == 1,
          "1 loop filled, 1 with crossings (%zu, %zu)", geob_fill_n_filled(fill),
          geob_fill_n_crossing(fill));
    CHECK_STATUS(geob_fill_loop_crossings(fill, geob_fill_n_loops(fill), NULL, NULL), GEOB_EINVAL,
                 "fill loop");
    check_keeps_scan(scan, fill, "crossed hole");
    /* geodesics across the hole pass the strip by, as if it were not there */
    const geob_mesh *m = geob_fill_mesh(fill);
    const double *x = geob_mesh_coords(m);
    const double ends[][4] = {{-0.8, 0.0, 0.8, 0.0}, {0.0, -0.9, 0.1, 0.9}};
    for (size_t i = 0; i < sizeof ends / sizeof *ends; i++) {
        geob_id a = shape_nearest_vertex_of(m, nv, ends[i][0], ends[i][1], 0);
        geob_id b = shape_nearest_vertex_of(m, nv, ends[i][2], ends[i][3], 0);
        const double *pa = x + 3 * (size_t)a, *pb = x + 3 * (size_t)b;
        double straight = hypot(pa[0] - pb[0], pa[1] - pb[1]), on_fill = fmm_between(m, a, b);
        CHECK(fabs(on_fill - straight) <= 0.005 * straight,
              "across the crossed patch, vertices %u-%u: filled %.6f, straight %.6f (%.3f %%)", a,
              b, on_fill, straight, 100 * (on_fill / straight - 1));
    }
    geob_fill_free(fill);

    geob_fill_options o;
    geob_fill_options_init(&o);
    o.keep_crossing = 0;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_OK, NULL);
    geob_fill_loop r = {.reason = ""};
    if (fill && hole != GEOB_NONE)
        geob_fill_loop_report(fill, hole, &r);
    CHECK(fill && !r.filled && geob_fill_n_filled(fill) == 0 && geob_fill_n_crossing(fill) == 0 &&
              strstr(r.reason, "would cross the scan or itself in") &&
              strstr(r.reason, "keep_crossing = 0"),
          "keep_crossing = 0: the hole left open, \"%s\"", r.reason);
    geob_fill_free(fill);
    o.keep_crossing = 2;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_EINVAL, "keep_crossing = 2");
    geob_mesh_free(scan);
}

/* Which faces a test cuts out of a mesh: by their three corners, and the cut's
 * parameters. */
typedef bool (*face_cut)(const double *const corner[3], const double *param);

/* `mesh` without the faces `cut` takes (freed), vertices renumbered so that none is
 * left unreferenced. */
static geob_mesh *mesh_without(geob_mesh *mesh, face_cut cut, const double *param)
{
    size_t nv = geob_mesh_n_verts(mesh), nf = geob_mesh_n_faces(mesh), kept = 0, n_new = 0;
    const double *x = geob_mesh_coords(mesh);
    const geob_id *t = geob_mesh_faces(mesh);
    geob_id *faces = malloc(3 * nf * sizeof *faces), *map = malloc(nv * sizeof *map);
    double *xyz = malloc(3 * nv * sizeof *xyz);
    for (size_t v = 0; v < nv; v++)
        map[v] = GEOB_NONE;
    for (size_t f = 0; f < nf; f++) {
        const geob_id *c = t + 3 * f;
        const double *corner[3] = {x + 3 * (size_t)c[0], x + 3 * (size_t)c[1],
                                   x + 3 * (size_t)c[2]};
        if (cut(corner, param))
            continue;
        for (int k = 0; k < 3; k++) {
            if (map[c[k]] == GEOB_NONE) {
                map[c[k]] = (geob_id)n_new;
                memcpy(xyz + 3 * n_new++, x + 3 * (size_t)c[k], 3 * sizeof *xyz);
            }
            faces[3 * kept + k] = map[c[k]];
        }
        kept++;
    }
    geob_mesh *out = NULL;
    geob_mesh_create(n_new, xyz, kept, faces, NULL, &out);
    free(xyz);
    free(map);
    free(faces);
    geob_mesh_free(mesh);
    return out;
}

/* Every corner above z = param[0]. */
static bool above(const double *const corner[3], const double *param)
{
    return corner[0][2] > param[0] && corner[1][2] > param[0] && corner[2][2] > param[0];
}

/* An icosphere without the faces whose corners all lie above z = cut. */
static geob_mesh *sphere_without_cap(int levels, double radius, double cut)
{
    return mesh_without(shape_icosphere(levels, radius), above, &cut);
}

/* The centroid of a face's corners. */
static void centroid_of(const double *const corner[3], double *c)
{
    for (int k = 0; k < 3; k++)
        c[k] = (corner[0][k] + corner[1][k] + corner[2][k]) / 3;
}

/* Centroid in the square annulus param[2] < max(|x - param[0]|, |y - param[1]|) <
 * param[3]. */
static bool in_square_annulus(const double *const corner[3], const double *param)
{
    double c[3];
    centroid_of(corner, c);
    double r = fmax(fabs(c[0] - param[0]), fabs(c[1] - param[1]));
    return r > param[2] && r < param[3];
}

/* Centroid with |z| < param[0]: a band about the equator. */
static bool in_band(const double *const corner[3], const double *param)
{
    double c[3];
    centroid_of(corner, c);
    return fabs(c[2]) < param[0];
}

/* Centroid off the cap about the pole of half-angle param[1], or within param[0] of
 * the pole (both angles, on a sphere about the origin). */
static bool off_dome(const double *const corner[3], const double *param)
{
    double c[3];
    centroid_of(corner, c);
    double angle = acos(c[2] / vec3_norm(c));
    return angle < param[0] || angle > param[1];
}

/* Two holed planes crossing at right angles (z = 0 and x = 1/30), their holes about the
 * line where they meet: each hole's flat patch crosses the other's, and only there.
 * The patch made second is checked against the first and reports the crossing. (The
 * two loops would be joined by a strip, interlocked as they are: the search for loops
 * to join is turned off, join_cells = 0.) */
static void test_patches_cross(void)
{
    printf("-- a patch is checked against the patches made before it\n");
    geob_mesh *plane = shape_holed_plane(20, 1.0, 0.4);
    size_t nv = geob_mesh_n_verts(plane), nf = geob_mesh_n_faces(plane);
    double *xyz = malloc(6 * nv * sizeof *xyz);
    geob_id *faces = malloc(6 * nf * sizeof *faces);
    const double *x = geob_mesh_coords(plane);
    for (size_t v = 0; v < nv; v++) {
        memcpy(xyz + 3 * v, x + 3 * v, 3 * sizeof *xyz);
        /* the copy turned upright: (x, y, 0) -> (c, y + c, x), c a third of a cell,
         * so that no edge of one lies on a grid line of the other */
        xyz[3 * (nv + v)] = 0.1 / 3;
        xyz[3 * (nv + v) + 1] = x[3 * v + 1] + 0.1 / 3;
        xyz[3 * (nv + v) + 2] = x[3 * v];
    }
    memcpy(faces, geob_mesh_faces(plane), 3 * nf * sizeof *faces);
    for (size_t i = 0; i < 3 * nf; i++)
        faces[3 * nf + i] = faces[i] + (geob_id)nv;
    geob_mesh *scan = NULL;
    CHECK_STATUS(geob_mesh_create(2 * nv, xyz, 2 * nf, faces, NULL, &scan), GEOB_OK, NULL);
    free(xyz);
    free(faces);
    geob_mesh_free(plane);
    geob_fill *fill = NULL;
    fill_limits no_join = fill_default_limits;
    no_join.join_cells = 0;
    if (scan)
        CHECK_STATUS(fill_create_limited(scan, NULL, &no_join, &fill), GEOB_OK, NULL);
    size_t holes = 0, crossing = 0, other = 0;
    for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++) {
        geob_fill_loop r;
        size_t n_pairs;
        const char *first;
        geob_fill_loop_report(fill, k, &r);
        geob_fill_loop_crossings(fill, k, &n_pairs, &first);
        if (r.n_rim_edges != 32)
            continue;
        holes += r.filled;
        crossing += n_pairs > 0;
        other += strcmp(first, "it crosses another patch") == 0;
    }
    CHECK(holes == 2 && crossing == 1 && other == 1 &&
              geob_fill_loop_joined(fill, 0) == GEOB_FILL_NO_LOOP,
          "two holes filled (%zu), the second patch crossing the first (%zu with crossings, "
          "%zu naming another patch)",
          holes, crossing, other);
    geob_fill_free(fill);
    geob_mesh_free(scan);
}

/* Loops that bound one missing region get one patch joining them: an island in a hole
 * of a plane (the tube is the flat annulus: geodesics across it straight), and the
 * two halves of a sphere without its equatorial band (two components, joined). Loops
 * that do not are capped each: two holes side by side, and a shallow dome's border
 * and the hole in its middle, whose strip would run under the dome (it folds back
 * against both rims). */
static void test_joined_loops(void)
{
    printf("-- loops that bound one missing region get one patch\n");
    const double annulus[4] = {1.0, 1.0, 0.3, 0.7};
    geob_mesh *island =
        mesh_without(shape_grid(41, 41, 2.0, 2.0, 0, 1, 1), in_square_annulus, annulus);
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(island, NULL, &fill), GEOB_OK, NULL);
    size_t outer = GEOB_FILL_NO_LOOP, inner = GEOB_FILL_NO_LOOP;
    for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++) {
        geob_fill_loop r;
        geob_fill_loop_report(fill, k, &r);
        if (r.n_rim_edges == 4 * 28)
            outer = k;
        else if (r.n_rim_edges == 4 * 12)
            inner = k;
    }
    size_t n_pairs = 1;
    if (fill && outer != GEOB_FILL_NO_LOOP)
        geob_fill_loop_crossings(fill, outer < inner ? outer : inner, &n_pairs, NULL);
    CHECK(fill && outer != GEOB_FILL_NO_LOOP && inner != GEOB_FILL_NO_LOOP &&
              geob_fill_loop_joined(fill, outer) == inner &&
              geob_fill_loop_joined(fill, inner) == outer && n_pairs == 0,
          "an island: the hole's loop (%zu) and the island's (%zu) joined, %zu crossings", outer,
          inner, n_pairs);
    if (fill) {
        const geob_mesh *m = geob_fill_mesh(fill);
        size_t nv = geob_mesh_n_verts(island);
        CHECK(geob_mesh_n_components(island) == 2 && geob_mesh_n_components(m) == 1 &&
                  geob_mesh_n_rim_loops(m) == 1,
              "the island: %zu components, filled %zu; %zu rim loop left (the border)",
              geob_mesh_n_components(island), geob_mesh_n_components(m), geob_mesh_n_rim_loops(m));
        check_keeps_scan(island, fill, "island");
        const double ends[][4] = {{0.1, 1.0, 1.0, 1.0},
                                  {0.15, 0.15, 1.1, 0.9},
                                  {1.9, 1.5, 1.05, 1.0}};
        for (size_t i = 0; i < sizeof ends / sizeof *ends; i++) {
            geob_id a = shape_nearest_vertex_of(m, nv, ends[i][0], ends[i][1], 0);
            geob_id b = shape_nearest_vertex_of(m, nv, ends[i][2], ends[i][3], 0);
            const double *x = geob_mesh_coords(m), *pa = x + 3 * (size_t)a, *pb = x + 3 * (size_t)b;
            double straight = hypot(pa[0] - pb[0], pa[1] - pb[1]), on_fill = fmm_between(m, a, b);
            CHECK(fabs(on_fill - straight) <= 0.005 * straight,
                  "onto the island, vertices %u-%u: filled %.6f, straight %.6f (%.3f %%), on the "
                  "scan %g",
                  a, b, on_fill, straight, 100 * (on_fill / straight - 1),
                  fmm_between(island, a, b));
        }
    }
    geob_fill_free(fill);
    geob_mesh_free(island);

    const double radius = 2.0, band = 0.25 * radius;
    geob_mesh *halves = mesh_without(shape_icosphere(4, radius), in_band, &band);
    CHECK_STATUS(geob_fill_create(halves, NULL, &fill), GEOB_OK, NULL);
    if (fill) {
        const geob_mesh *m = geob_fill_mesh(fill);
        CHECK(geob_fill_n_loops(fill) == 2 && geob_fill_loop_joined(fill, 0) == 1 &&
                  geob_mesh_n_components(halves) == 2 && geob_mesh_n_components(m) == 1,
              "a sphere without its equatorial band: its 2 loops joined (%zu), %zu components, "
              "filled %zu",
              geob_fill_loop_joined(fill, 0), geob_mesh_n_components(halves),
              geob_mesh_n_components(m));
        check_keeps_scan(halves, fill, "halves");
        /* pole to pole along a meridian: half the great circle */
        size_t nv = geob_mesh_n_verts(halves);
        geob_id n = shape_nearest_vertex_of(m, nv, 0, 0, radius);
        geob_id s = shape_nearest_vertex_of(m, nv, 0, 0, -radius);
        double on_fill = fmm_between(m, n, s), truth = GEOB_PI * radius;
        CHECK(fabs(on_fill - truth) <= 0.02 * truth,
              "pole to pole across the tube: filled %.5f, half a great circle %.5f (%.2f %%)",
              on_fill, truth, 100 * (on_fill / truth - 1));
    }
    geob_fill_free(fill);
    geob_mesh_free(halves);

    /* two square holes side by side */
    const double left[4] = {0.6, 1.0, -1, 0.2}, right[4] = {1.4, 1.0, -1, 0.2};
    geob_mesh *two =
        mesh_without(mesh_without(shape_grid(41, 41, 2.0, 2.0, 0, 1, 1), in_square_annulus, left),
                     in_square_annulus, right);
    CHECK_STATUS(geob_fill_create(two, NULL, &fill), GEOB_OK, NULL);
    size_t joined = 0, filled = fill ? geob_fill_n_filled(fill) : 0;
    for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++)
        joined += geob_fill_loop_joined(fill, k) != GEOB_FILL_NO_LOOP;
    CHECK(fill && filled == 2 && joined == 0,
          "two holes side by side: capped each (%zu filled, "
          "%zu joined)",
          filled, joined);
    geob_fill_free(fill);
    geob_mesh_free(two);

    /* a shallow dome (40 degrees of a sphere) with a hole of 12 degrees at its top */
    const double dome[2] = {12 * GEOB_PI / 180, 40 * GEOB_PI / 180};
    geob_mesh *holed_dome = mesh_without(shape_icosphere(4, 3.0), off_dome, dome);
    CHECK_STATUS(geob_fill_create(holed_dome, NULL, &fill), GEOB_OK, NULL);
    joined = 0;
    filled = fill ? geob_fill_n_filled(fill) : 0;
    for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++)
        joined += geob_fill_loop_joined(fill, k) != GEOB_FILL_NO_LOOP;
    CHECK(fill && geob_fill_n_loops(fill) == 2 && filled == 2 && joined == 0,
          "a dome's border and the hole in it: capped each (%zu of %zu filled, %zu joined)", filled,
          fill ? geob_fill_n_loops(fill) : 0, joined);
    geob_fill_free(fill);
    geob_mesh_free(holed_dome);
}

static void test_sphere_cap(void)
{
    printf("-- a sphere with its cap cut off\n");
    const double radius = 2.385;
    /* the cap of 37 degrees about the pole; the bi-Laplacian patch is flatter than the
     * sphere, more so on larger caps (docs/fill.md: 1.5 % short at 46 degrees) */
    geob_mesh *scan = sphere_without_cap(4, radius, 0.8 * radius);
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
    if (!fill) {
        geob_mesh_free(scan);
        return;
    }
    CHECK(geob_fill_n_loops(fill) == 1 && geob_fill_n_filled(fill) == 1,
          "one loop, filled (%zu of %zu)", geob_fill_n_filled(fill), geob_fill_n_loops(fill));
    check_keeps_scan(scan, fill, "sphere cap");
    const geob_mesh *m = geob_fill_mesh(fill);
    const double *x = geob_mesh_coords(m);
    double worst = 0;
    for (size_t v = geob_fill_n_scan_verts(fill); v < geob_mesh_n_verts(m); v++) {
        const double *p = x + 3 * v;
        worst = fmax(worst, fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / radius - 1));
    }
    CHECK(worst < 0.02, "patch vertices near the sphere: largest radial error %.3f %%",
          100 * worst);
    /* pairs at 45 degrees from the pole on opposite sides: the great circle crosses the cap */
    const double az[][2] = {{0.0, SHAPE_PI}, {0.5, 0.5 + SHAPE_PI}, {1.3, 1.3 + 0.8 * SHAPE_PI}};
    size_t n = geob_fill_n_scan_verts(fill);
    for (size_t i = 0; i < sizeof az / sizeof *az; i++) {
        double th = 45.0 * SHAPE_PI / 180.0;
        geob_id a = shape_nearest_vertex_of(m, n, radius * sin(th) * cos(az[i][0]),
                                            radius * sin(th) * sin(az[i][0]), radius * cos(th));
        geob_id b = shape_nearest_vertex_of(m, n, radius * sin(th) * cos(az[i][1]),
                                            radius * sin(th) * sin(az[i][1]), radius * cos(th));
        const double *pa = x + 3 * (size_t)a, *pb = x + 3 * (size_t)b;
        double cosang = (pa[0] * pb[0] + pa[1] * pb[1] + pa[2] * pb[2]) / (radius * radius);
        double great = radius * acos(fmax(-1.0, fmin(1.0, cosang)));
        double on_scan = fmm_between(scan, a, b), on_fill = fmm_between(m, a, b);
        CHECK(fabs(on_fill - great) <= 0.01 * great,
              "across the cap, vertices %u-%u: filled %.5f, great circle %.5f (%.3f %%), on the "
              "scan %.5f (%.2f %%)",
              a, b, on_fill, great, 100 * (on_fill / great - 1), on_scan,
              100 * (on_scan / great - 1));
    }
    geob_fill_free(fill);
    geob_mesh_free(scan);
}

/* A grid of n by n unit cells in the plane without the cells listed (i, j). */
static geob_mesh *grid_without(size_t n, const size_t (*cells)[2], size_t n_cells,
                               const geob_mesh_options *mo)
{
    size_t nv = (n + 1) * (n + 1);
    double *xyz = malloc(3 * nv * sizeof *xyz);
    geob_id *faces = malloc(6 * n * n * sizeof *faces);
    for (size_t j = 0; j <= n; j++)
        for (size_t i = 0; i <= n; i++) {
            double *p = xyz + 3 * (j * (n + 1) + i);
            p[0] = (double)i, p[1] = (double)j, p[2] = 0;
        }
    size_t nf = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            bool removed = false;
            for (size_t c = 0; c < n_cells; c++)
                removed |= cells[c][0] == i && cells[c][1] == j;
            if (removed)
                continue;
            geob_id a = (geob_id)(j * (n + 1) + i), b = a + 1, c = a + (geob_id)n + 2,
                    d = a + (geob_id)n + 1;
            geob_id tri[6] = {a, b, c, a, c, d};
            memcpy(faces + 3 * nf, tri, sizeof tri);
            nf += 2;
        }
    geob_mesh *mesh = NULL;
    geob_mesh_create(nv, xyz, nf, faces, mo, &mesh);
    free(xyz);
    free(faces);
    return mesh;
}

static void test_bowtie_and_nonmanifold(void)
{
    printf("-- bow-ties and non-manifold edges\n");
    /* two holes touching at the corner (3, 3): the rim walk passes that vertex twice */
    const size_t cells[][2] = {{2, 2}, {3, 3}};
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_mesh *scan = grid_without(6, cells, 2, &mo);
    geob_id bowtie = 3 * 7 + 3;
    CHECK(scan && geob_mesh_n_nonmanifold_vertices(scan) == 1 && geob_mesh_n_rim_loops(scan) >= 1,
          "the scan: %zu non-manifold vertex (the bow-tie %u), %zu rim loops",
          scan ? geob_mesh_n_nonmanifold_vertices(scan) : 0, bowtie,
          scan ? geob_mesh_n_rim_loops(scan) : 0);
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
    if (fill) {
        /* the outer border (24 edges) lies in the plane of the scan: open */
        for (size_t k = 0; k < geob_fill_n_loops(fill); k++) {
            geob_fill_loop r;
            geob_fill_loop_report(fill, k, &r);
            if (r.n_rim_edges == 24)
                CHECK(!r.filled, "the outer border (loop %zu): open, \"%s\"", r.loop, r.reason);
            else
                CHECK(r.filled && r.n_rim_edges == 8 && r.n_faces_added >= 4,
                      "the loop through the bow-tie twice (loop %zu, %zu rim edges) is cut there "
                      "and both parts filled: %zu faces added",
                      r.loop, r.n_rim_edges, r.n_faces_added);
        }
        check_keeps_scan(scan, fill, "bow-tie");
        CHECK(geob_mesh_n_nonmanifold_vertices(geob_fill_mesh(fill)) == 0,
              "the bow-tie is manifold once both sides are filled");
        geob_fill_free(fill);
    }
    geob_mesh_free(scan);

    /* a hole with two fins on its lower edge u-w: that edge has three faces (the grid's
     * below it and the fins) and cuts the hole's rim. The mesh module's rim walk makes
     * one closed loop of the hole and the first fin (it takes the first rim edge left
     * at u and w) and an open chain u - tip - w of the second fin, ending at u-w. The
     * rim walk of the fill crosses u-w and closes that chain, but its only patch would
     * be the fin's reversed twin (the only triangle on its three vertices): a fin, not
     * a hole, left open with no face added */
    const size_t hole[][2] = {{2, 2}};
    geob_mesh *grid = grid_without(5, hole, 1, NULL);
    size_t nv = geob_mesh_n_verts(grid), nf = geob_mesh_n_faces(grid);
    double *xyz = malloc(3 * (nv + 2) * sizeof *xyz);
    geob_id *faces = malloc(3 * (nf + 3) * sizeof *faces);
    memcpy(xyz, geob_mesh_coords(grid), 3 * nv * sizeof *xyz);
    memcpy(faces, geob_mesh_faces(grid), 3 * nf * sizeof *faces);
    const double fin_tip[2][3] = {{2.5, 2.3, 1.0}, {2.5, 2.3, -1.0}};
    geob_id u = 2 * 6 + 2, w = u + 1; /* the hole's lower edge */
    for (int k = 0; k < 2; k++) {
        memcpy(xyz + 3 * (nv + (size_t)k), fin_tip[k], sizeof fin_tip[k]);
        geob_id tri[3] = {u, w, (geob_id)(nv + (size_t)k)};
        memcpy(faces + 3 * (nf + (size_t)k), tri, sizeof tri);
    }
    geob_mesh *finned = NULL;
    CHECK_STATUS(geob_mesh_create(nv + 2, xyz, nf + 2, faces, &mo, &finned), GEOB_OK, NULL);
    if (finned) {
        size_t chains = 0;
        for (size_t k = 0; k < geob_mesh_n_rim_loops(finned); k++) {
            geob_rim_loop rl;
            geob_mesh_rim_loop(finned, k, &rl);
            chains += !rl.closed;
        }
        CHECK(geob_mesh_n_nonmanifold_edges(finned) == 1 && chains == 1,
              "fins: the scan has 1 non-manifold edge (%zu) and %zu open chain, of %zu rim loops",
              geob_mesh_n_nonmanifold_edges(finned), chains, geob_mesh_n_rim_loops(finned));
        CHECK_STATUS(geob_fill_create(finned, NULL, &fill), GEOB_OK, NULL);
        for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++) {
            geob_fill_loop r;
            geob_rim_loop rl;
            geob_fill_loop_report(fill, k, &r);
            geob_mesh_rim_loop(finned, k, &rl);
            if (r.n_rim_edges == 20)
                CHECK(!r.filled, "fins: the outer border (loop %zu): open, \"%s\"", r.loop,
                      r.reason);
            else if (rl.closed)
                CHECK(r.filled && r.reason[0] == '\0',
                      "fins: loop %zu (%zu rim edges, "
                      "closed) filled, %zu faces added",
                      r.loop, r.n_rim_edges, r.n_faces_added);
            else
                CHECK(!r.filled && strstr(r.reason, "a fin, not a hole") && r.n_faces_added == 0,
                      "fins: loop %zu (%zu rim edges, an open "
                      "chain) left open, %zu faces added: \"%s\"",
                      r.loop, r.n_rim_edges, r.n_faces_added, r.reason);
        }
        if (fill) {
            const geob_mesh *m = geob_fill_mesh(fill);
            const geob_id *t = geob_mesh_faces(m);
            size_t on_uw = 0, twins = 0;
            for (size_t f = 0; f < geob_mesh_n_faces(m); f++) {
                const geob_id *c = t + 3 * f;
                on_uw +=
                    (c[0] == u || c[1] == u || c[2] == u) && (c[0] == w || c[1] == w || c[2] == w);
                /* a fin runs u -> w -> tip; its twin must run w -> u -> tip */
                for (int r = 0; f >= nf + 2 && r < 3; r++)
                    twins += c[r] == w && c[(r + 1) % 3] == u && c[(r + 2) % 3] >= nv;
            }
            CHECK(twins == 0 && on_uw == 3,
                  "fins: no reversed twin of a fin (%zu), edge "
                  "%u-%u with its %zu scan faces only",
                  twins, u, w, on_uw);
            check_keeps_scan(finned, fill, "fins");
        }
        geob_fill_free(fill);
        /* the rim walks' allocations fail like the others' */
        CHECK_ALLOC_FAILURES("fins", 2000, 20, fill = (geob_fill *)1,
                             geob_fill_create(finned, NULL, &fill), fill == NULL,
                             geob_fill_free(fill));
        geob_mesh_free(finned);
    }

    /* a fin as Stanford's decimation leaves them (stanford_bunny_zipper_res3 has 54):
     * face a-b-c lying over the grid, on its edges a-c and b-c (three faces each), its
     * edge a-b free: an open chain of one rim edge whose ends meet a-c and b-c. The rim
     * walk a -> b -> c -> a would close it with the fin's reversed twin: a fin, left open,
     * no face added */
    geob_id a = 3 * 6 + 2, b = 2 * 6 + 3, c = 3 * 6 + 3; /* (2, 3), (3, 2), (3, 3) */
    geob_id tri[3] = {a, b, c};
    const size_t no_hole[][2] = {{9, 9}};
    geob_mesh *full = grid_without(5, no_hole, 1, NULL), *fin = NULL;
    nf = full ? geob_mesh_n_faces(full) : 0;
    if (full && nf + 1 <= geob_mesh_n_faces(grid) + 3) { /* room in `faces` */
        memcpy(faces, geob_mesh_faces(full), 3 * nf * sizeof *faces);
        memcpy(faces + 3 * nf, tri, sizeof tri);
        CHECK_STATUS(geob_mesh_create(nv, geob_mesh_coords(full), nf + 1, faces, &mo, &fin),
                     GEOB_OK, NULL);
    }
    if (fin) {
        CHECK(geob_mesh_n_nonmanifold_edges(fin) == 2 && geob_mesh_n_rim_loops(fin) == 2,
              "fin: the scan has 2 non-manifold edges (%zu) and 2 rim loops (%zu)",
              geob_mesh_n_nonmanifold_edges(fin), geob_mesh_n_rim_loops(fin));
        CHECK_STATUS(geob_fill_create(fin, NULL, &fill), GEOB_OK, NULL);
        if (fill) {
            const geob_mesh *m = geob_fill_mesh(fill);
            const geob_id *t = geob_mesh_faces(m);
            size_t twins = 0;
            for (size_t f = nf + 1; f < geob_mesh_n_faces(m); f++)
                for (int r = 0; r < 3; r++)
                    twins += t[3 * f + r] == b && t[3 * f + (r + 1) % 3] == a &&
                             t[3 * f + (r + 2) % 3] == c;
            geob_fill_loop r;
            for (size_t k = 0; k < geob_fill_n_loops(fill); k++) {
                geob_fill_loop_report(fill, k, &r);
                if (r.n_rim_edges == 1)
                    break;
            }
            CHECK(r.n_rim_edges == 1 && !r.filled && strstr(r.reason, "a fin, not a hole") &&
                      twins == 0 && geob_mesh_n_faces(m) == nf + 1,
                  "fin: its rim edge %u-%u (loop %zu) left open, \"%s\"; no reversed twin "
                  "(%zu), %zu faces in all",
                  a, b, r.loop, r.reason, twins, geob_mesh_n_faces(m));
            check_keeps_scan(fin, fill, "fin");
        }
        geob_fill_free(fill);
        geob_mesh_free(fin);
    }
    geob_mesh_free(full);
    geob_mesh_free(grid);
    free(xyz);
    free(faces);
}

static void test_bad_input(void)
{
    printf("-- bad input\n");
    geob_mesh *closed = shape_icosphere(2, 1.0);
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(closed, NULL, &fill), GEOB_OK, NULL);
    if (fill) {
        const geob_mesh *m = geob_fill_mesh(fill);
        CHECK(geob_fill_n_loops(fill) == 0 && geob_fill_n_filled(fill) == 0,
              "a closed mesh: nothing to fill (0 loops)");
        CHECK(geob_mesh_n_verts(m) == geob_mesh_n_verts(closed) &&
                  geob_mesh_n_faces(m) == geob_mesh_n_faces(closed) &&
                  memcmp(geob_mesh_coords(m), geob_mesh_coords(closed),
                         3 * geob_mesh_n_verts(m) * sizeof(double)) == 0 &&
                  memcmp(geob_mesh_faces(m), geob_mesh_faces(closed),
                         3 * geob_mesh_n_faces(m) * sizeof(geob_id)) == 0,
              "its fill's mesh equals it: %zu vertices, %zu faces", geob_mesh_n_verts(m),
              geob_mesh_n_faces(m));
        geob_fill_loop r;
        CHECK_STATUS(geob_fill_loop_report(fill, 0, &r), GEOB_EINVAL, "loop 0 of 0");
        geob_fill_free(fill);
    }
    geob_fill_free(NULL);

    geob_mesh *broken = shape_nonfinite_triangle();
    fill = (geob_fill *)1;
    CHECK_STATUS(geob_fill_create(broken, NULL, &fill), GEOB_EMESH,
                 "vertex 2 has a non-finite coordinate");
    CHECK(fill == NULL, "refused: the output is NULL");
    geob_mesh_free(broken);

    geob_fill_options o;
    geob_fill_options_init(&o);
    o.fixed_rings = 3;
    CHECK_STATUS(geob_fill_create(closed, &o, &fill), GEOB_EINVAL, "fixed_rings = 3");
    geob_fill_options_init(&o);
    o.density = 0;
    CHECK_STATUS(geob_fill_create(closed, &o, &fill), GEOB_EINVAL, "density = 0");
    geob_fill_options_init(&o);
    o.fair = 2;
    CHECK_STATUS(geob_fill_create(closed, &o, &fill), GEOB_EINVAL, "fair = 2");
    CHECK_STATUS(geob_fill_create(closed, NULL, NULL), GEOB_EINVAL, "NULL");
    geob_mesh_free(closed);

    /* a loop longer than max_loop_edges stays open, saying so */
    geob_mesh *scan = shape_holed_plane(20, 1.0, 0.4);
    geob_fill_options_init(&o);
    o.max_loop_edges = 31;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_OK, NULL);
    if (fill) {
        geob_fill_loop r;
        geob_fill_loop_report(fill, 0, &r);
        CHECK(!r.filled && strstr(r.reason, "more than max_loop_edges = 31") &&
                  geob_mesh_n_verts(geob_fill_mesh(fill)) == geob_mesh_n_verts(scan),
              "a loop of 32 edges with max_loop_edges 31: open, \"%s\"", r.reason);
        geob_fill_free(fill);
    }
    geob_mesh_free(scan);
}

/* Progress reports: how many, and whether the fraction never fell and ended at 1. */
typedef struct progress_log {
    int calls, ordered;
    double last;
} progress_log;

static int log_progress(void *user, const geob_progress *p)
{
    progress_log *log = user;
    log->ordered &= p->stage == GEOB_STAGE_FILL && p->fraction >= log->last;
    log->last = p->fraction;
    log->calls++;
    return 0;
}

static void test_cancel_and_alloc_failures(void)
{
    printf("-- progress, cancel and allocation failures\n");
    geob_mesh *scan = shape_holed_plane(12, 1.0, 0.5);
    geob_fill_options o;
    geob_fill_options_init(&o);
    progress_log log = {0, 1, 0.0};
    o.progress = log_progress;
    o.progress_user = &log;
    geob_fill *done = NULL;
    CHECK_STATUS(geob_fill_create(scan, &o, &done), GEOB_OK, NULL);
    CHECK(log.calls == 3 && log.ordered && log.last == 1.0,
          "progress: %d reports (one per loop and the end), GEOB_STAGE_FILL, fractions never "
          "falling, the last %g",
          log.calls, log.last);
    geob_fill_free(done);
    o.progress = test_stop_at_stage;
    o.progress_user = &(geob_stage){GEOB_STAGE_FILL};
    geob_fill *fill = (geob_fill *)1;
    CHECK_STATUS(geob_fill_create(scan, &o, &fill), GEOB_ECANCELED, "canceled");
    CHECK(fill == NULL, "canceled: the output is NULL");

    /* nothing leaks either: the sanitizer build checks */
    CHECK_ALLOC_FAILURES("holed plane", 2000, 20, fill = (geob_fill *)1,
                         geob_fill_create(scan, NULL, &fill), fill == NULL, geob_fill_free(fill));
    geob_mesh_free(scan);

    /* a loop cut at a bow-tie into two patches, and a loop left open */
    const size_t cells[][2] = {{2, 2}, {3, 3}};
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    scan = grid_without(6, cells, 2, &mo);
    CHECK_ALLOC_FAILURES("bow-tie grid", 2000, 20, fill = (geob_fill *)1,
                         geob_fill_create(scan, NULL, &fill), fill == NULL, geob_fill_free(fill));
    geob_mesh_free(scan);
}

/* Three fuzzed forms' meshes, grids whose coordinates were overwritten (from 1e-315 to
 * 1e103 and beyond), once filled with runaway work: fill_degenerate.off refined its
 * loop of 24 edges to 6,273 vertices in fans of slivers, whose system took 13 s to
 * factorise six times; fill_runaway.off split its 6-face patch to 116 million faces in
 * a minute; fill_unsettled.off relaxed 60 rounds without settling (7 s). The fill's
 * bounds on that work refused them (test_work_limits checks each bound); now the mesh
 * reader refuses them first, their coordinates past GEOB_COORD_LIMIT, naming the
 * vertex, and nothing is filled. */
static void check_refused_mesh(const char *file, const char *why)
{
    const char *dir = getenv("GEOB_TEST_DATA");
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir ? dir : "tests/data", file);
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_mesh *scan = NULL;
    CHECK_STATUS(geob_mesh_read(path, &mo, &scan), GEOB_EPARSE, why);
    CHECK(scan == NULL, "%s: no mesh", file);
    geob_mesh_free(scan);
}

static void test_degenerate_patches(void)
{
    printf("-- fuzzed meshes whose patches ran away: refused at reading\n");
    check_refused_mesh("fill_degenerate.off", "line 37: vertex 34 has a coordinate beyond 1e+75");
    check_refused_mesh("fill_runaway.off", "line 5: vertex 2 has a coordinate beyond 1e+75");
    check_refused_mesh("fill_unsettled.off", "line 10: vertex 7 has a coordinate beyond 1e+75");
}

/* R / (2 r) of a patch's face f: 1 equilateral, INFINITY flat. */
static double patch_face_shape(const fill_patch *p, size_t f)
{
    const uint32_t *t = p->faces + 3 * f;
    return vec3_triangle_shape(p->xyz + 3 * t[0], p->xyz + 3 * t[1], p->xyz + 3 * t[2]);
}

static double worst_face_shape(const fill_patch *p)
{
    double worst = 0;
    for (size_t f = 0; f < p->n_faces; f++)
        worst = fmax(worst, patch_face_shape(p, f));
    return worst;
}

/* The patch of the scan's rim loop k, triangulated (minimum weight, no refinement). */
static geob_status triangulated_loop(fill_patch *p, fill_shared *shared, const geob_mesh *scan,
                                     size_t k, char *reason, size_t reason_size)
{
    const geob_id *v = scan->loop_verts + scan->loop_start[k];
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    geob_status st = fill_patch_init(p, scan, v, NULL, n, false);
    p->shared = shared;
    return st ? st : fill_triangulate(p, FILL_MAX_DP_VERTS, reason, reason_size);
}

/* A rim of collinear runs (a square hole in a grid, and in a range scan's rows): the
 * triangulation takes no flat triangle where it need not. Planar, every triangulation
 * has the same area and no fold, so the choice is the tie rule's (the better worst
 * triangle); before it, rounding chose: worst aspects of 11 and 27 on the first two. */
static void test_collinear_rim(void)
{
    printf("-- a rim of collinear runs: no sliver it does not force\n");
    for (int cells = 2; cells <= 6; cells += 2) {
        double hole = 0.1 * cells;
        geob_mesh *scan = shape_holed_plane(20, 1.0, hole);
        size_t k = 0;
        for (size_t l = 0; l < scan->n_rim_loops; l++)
            if (scan->loop_start[l + 1] - scan->loop_start[l] == (size_t)(8 * cells))
                k = l;
        fill_shared shared = {.limits = &fill_default_limits};
        fill_patch p;
        char reason[160] = "";
        size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
        geob_status st = triangulated_loop(&p, &shared, scan, k, reason, sizeof reason);
        double worst = worst_face_shape(&p);
        CHECK(st == GEOB_OK && p.n_faces == n - 2 && worst < 10,
              "a square hole of %zu rim edges (%d collinear a side): %zu triangles, worst aspect "
              "R/(2r) %.3g (< 10)",
              n, 2 * cells + 1, p.n_faces, worst);
        fill_patch_release(&p);
        geob_mesh_free(scan);
    }
}

/* A faired vertex that lands a hair from an edge between two others makes a sliver
 * (the strip of max_planck_towers: 4,320). fill_unsliver() swaps that edge away: the
 * refined patch of a round hole, one of its vertices moved to 1e-4 of the middle of
 * an interior edge it faces, its worst face from above 1,000 to below
 * FILL_SLIVER_SHAPE, the faces as many, every rim edge still in one face. (A vertex on
 * a rim edge itself cannot be swapped away: the swap would fold its quad.) */
static void test_unsliver(void)
{
    printf("-- a sliver across an interior edge is swapped away\n");
    /* a round hole in a jittered grid: no three rim vertices in a line */
    geob_mesh *grid = shape_grid(21, 21, 2.0, 2.0, 0.3, 1, 5);
    size_t nv = geob_mesh_n_verts(grid);
    uint8_t *inside = calloc(nv, 1);
    for (size_t u = 0; inside && u < nv; u++)
        inside[u] = hypot(grid->xyz[3 * u] - 1.0, grid->xyz[3 * u + 1] - 1.0) < 0.35;
    geob_mesh *scan = inside ? shape_punch(grid, inside, NULL) : NULL;
    free(inside);
    geob_mesh_free(grid);
    if (!scan) {
        printf("FAIL the punched grid\n");
        return;
    }
    fill_shared shared = {.limits = &fill_default_limits};
    fill_patch p;
    char reason[160] = "";
    bool refused = false;
    size_t k = 0; /* the hole: the shorter loop */
    for (size_t l = 0; l < scan->n_rim_loops; l++)
        if (scan->loop_start[l + 1] - scan->loop_start[l] <
            scan->loop_start[k + 1] - scan->loop_start[k])
            k = l;
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    geob_status st = triangulated_loop(&p, &shared, scan, k, reason, sizeof reason);
    if (!st)
        st = fill_refine(&p, 1.414, &refused, reason, sizeof reason);
    /* an interior edge a-b whose face (a, b, c) has a patch vertex c: c moved to 1e-4
     * of the edge's middle, on its own side */
    size_t moved = 0;
    for (size_t f = 0; !st && !moved && f < p.n_faces; f++)
        for (size_t e = 0; e < 3 && !moved; e++) {
            const uint32_t *t = p.faces + 3 * f;
            if (p.adj[3 * f + e] == FILL_NONE || t[(e + 2) % 3] < p.n_rim)
                continue;
            const double *xa = p.xyz + 3 * (size_t)t[e], *xb = p.xyz + 3 * (size_t)t[(e + 1) % 3];
            double *x = p.xyz + 3 * (size_t)t[(e + 2) % 3], mid[3], out[3];
            for (int i = 0; i < 3; i++)
                mid[i] = 0.5 * (xa[i] + xb[i]), out[i] = x[i] - mid[i];
            double len = vec3_norm(out);
            for (int i = 0; i < 3; i++)
                x[i] = mid[i] + 1e-4 * out[i] / len;
            moved = 1;
        }
    size_t n_faces = p.n_faces;
    double before = worst_face_shape(&p);
    size_t swaps = st ? 0 : fill_unsliver(&p);
    double after = worst_face_shape(&p);
    size_t rim_faces = 0; /* faces with a rim edge: one per rim edge */
    for (size_t f = 0; f < p.n_faces; f++)
        for (int c = 0; c < 3; c++)
            rim_faces += p.adj[3 * f + (size_t)c] == FILL_NONE;
    CHECK(!st && !refused && moved && before > 1000 && swaps > 0 && after < FILL_SLIVER_SHAPE &&
              p.n_faces == n_faces && rim_faces == n,
          "a patch of %zu faces with a sliver of aspect %.3g: %zu swaps, worst %.3g (< %d); "
          "%zu faces, %zu faces on the %zu rim edges",
          n_faces, before, swaps, after, FILL_SLIVER_SHAPE, p.n_faces, rim_faces, n);
    fill_patch_release(&p);
    geob_mesh_free(scan);
}

/* Each bound on a fill's work, lowered on the holed plane: the hole's loop is refused
 * with that bound's reason, left open, and the scan kept; put back, it fills again. */
static void test_work_limits(void)
{
    printf("-- each bound on a fill's work refuses the patch that passes it\n");
    geob_mesh *scan = shape_holed_plane(12, 1.0, 0.5);
    struct {
        const char *name;
        fill_limits limits;
        const char *why;
    } cases[] = {
        {"refined_verts", fill_default_limits, "its refinement runs away: "},
        {"refine_steps", fill_default_limits, "its refinement does not settle: "},
        {"fair_entries", fill_default_limits,
         "too degenerate to fair: 34 system entries per "
         "unknown (limit 1)"},
        {"fair_flops", fill_default_limits, "too degenerate to fair: factorising its system"},
        {"check_visits", fill_default_limits, "its patch's triangles are too uneven to check"},
    };
    cases[0].limits.refined_verts = 20;
    cases[1].limits.refine_steps = 20;
    cases[2].limits.fair_entries = 1;
    cases[3].limits.fair_flops = 1e-3;
    cases[4].limits.check_visits = 20;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        geob_fill *fill = NULL;
        CHECK_STATUS(fill_create_limited(scan, NULL, &cases[c].limits, &fill), GEOB_OK, NULL);
        /* the hole: the shorter of the two loops (the outer border stays open anyway) */
        geob_fill_loop hole = {.reason = ""}, r;
        for (size_t k = 0; fill && k < geob_fill_n_loops(fill); k++)
            if (geob_fill_loop_report(fill, k, &r) == GEOB_OK &&
                (hole.n_rim_edges == 0 || r.n_rim_edges < hole.n_rim_edges))
                hole = r;
        CHECK(hole.n_rim_edges > 0 && !hole.filled && strstr(hole.reason, cases[c].why),
              "%s lowered: the hole (%zu rim edges) is left open, \"...%s...\" (\"%s\")",
              cases[c].name, hole.n_rim_edges, cases[c].why, hole.reason);
        if (fill)
            check_keeps_scan(scan, fill, cases[c].name);
        geob_fill_free(fill);
    }
    geob_fill *fill = NULL;
    CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
    CHECK(fill && geob_fill_n_filled(fill) == 1,
          "the bounds put back: the hole fills again "
          "(%zu filled)",
          fill ? geob_fill_n_filled(fill) : 0);
    geob_fill_free(fill);
    geob_mesh_free(scan);
}

static void test_real_scans(void)
{
    printf("-- real scans\n");
    const char *names[] = {"stanford_bun000_rangescan.ply", "stanford_bunny_zipper.ply",
                           "stanford_bunny_zipper_res3.ply", "demosthenes_photoscan_lowres.ply"};
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        char path[4096];
        if (!check_shared_mesh(names[i], path, sizeof path))
            continue;
        geob_mesh_options mo;
        geob_mesh_options_init(&mo);
        mo.allow_nonmanifold = 1;
        geob_mesh *scan = NULL;
        geob_fill *fill = NULL;
        CHECK_STATUS(geob_mesh_read(path, &mo, &scan), GEOB_OK, NULL);
        if (!scan)
            continue;
        double t0 = geob_seconds();
        CHECK_STATUS(geob_fill_create(scan, NULL, &fill), GEOB_OK, NULL);
        double seconds = geob_seconds() - t0;
        if (fill) {
            size_t n_loops = geob_fill_n_loops(fill), filled = geob_fill_n_filled(fill);
            size_t closed = 0, closed_filled = 0;
            for (size_t k = 0; k < n_loops; k++) {
                geob_fill_loop r;
                geob_fill_loop_report(fill, k, &r);
                geob_rim_loop rl;
                geob_mesh_rim_loop(scan, k, &rl);
                closed += rl.closed;
                closed_filled += rl.closed && r.filled;
            }
            printf("     %s: %zu of %zu closed loops filled, %zu of %zu open chains (closed "
                   "across non-manifold edges), in %.2f s\n",
                   names[i], closed_filled, closed, filled - closed_filled, n_loops - closed,
                   seconds);
            /* fins (a loop of three the scan already closes) are not holes */
            size_t fins = geob_fill_n_fins(fill);
            CHECK(filled >= 0.95 * (double)(n_loops - fins),
                  "%s: %zu of %zu rim loops filled, %zu fins left alone (>= 95 %% of the "
                  "others)",
                  names[i], filled, n_loops, fins);
            check_keeps_scan(scan, fill, names[i]);
        }
        geob_fill_free(fill);
        geob_mesh_free(scan);
    }
}

int main(void)
{
    test_planar_hole();
    test_crossing_patch();
    test_patches_cross();
    test_joined_loops();
    test_sphere_cap();
    test_bowtie_and_nonmanifold();
    test_bad_input();
    test_cancel_and_alloc_failures();
    test_degenerate_patches();
    test_collinear_rim();
    test_unsliver();
    test_work_limits();
    test_real_scans();
    return check_report("test_fill");
}
