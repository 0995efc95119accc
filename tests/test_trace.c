/*
 * Traced paths down fast-marching fields (src/bounds/trace.c) against analytic geodesics
 * and independent lower bounds: planes (regular and jittered grids), a plane with a
 * square hole, the sphere; robustness on corrupted fields (noise, an edge-graph
 * Dijkstra, garbage) and awkward meshes (a non-manifold fin, a degenerate face, a
 * zero-length edge, rims); unreachable vertices; trace_field against the per-vertex
 * traces, with and without reuse, on one and on two threads; errors and allocation
 * failures. Prints, without asserting, the mean excess of the traced lengths and the
 * time of trace_field on a 100K-vertex grid.
 */
#include "check.h"
#include "shapes.h"

#include "core/core.h"
#include "fmm/fmm.h"
#include "bounds/trace.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double euclid(const double *p, const double *q)
{
    return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                (p[2] - q[2]) * (p[2] - q[2]));
}

/* The fast-marching field from `source` (default options); caller frees. */
static double *march(const geob_mesh *mesh, geob_id source)
{
    size_t n = geob_mesh_n_verts(mesh);
    double *dist = malloc(n * sizeof *dist);
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(mesh, &ws);
    if (geob_fmm_distance(mesh, source, NULL, ws, dist, NULL, NULL))
        printf("FAIL march: %s\n", geob_errmsg());
    geob_fmm_workspace_free(ws);
    return dist;
}

/* The edge-graph Dijkstra field (fast marching without triangle updates): 5-8 % long. */
static double *march_edges(const geob_mesh *mesh, geob_id source)
{
    size_t n = geob_mesh_n_verts(mesh);
    double *dist = malloc(n * sizeof *dist);
    geob_fmm_workspace *ws = NULL;
    geob_fmm_workspace_create(mesh, &ws);
    fmm_march how = {.stencils = NULL, .stop_radius = INFINITY};
    fmm_run(mesh, source, &how, ws);
    for (size_t v = 0; v < n; v++)
        dist[v] = fmm_reached_dist(ws, (geob_id)v);
    geob_fmm_workspace_free(ws);
    return dist;
}

/* Traced lengths from every vertex, one trace_path_length each; *max_steps the most
 * segments of any. */
static double *trace_all(const geob_mesh *mesh, const double *dist, geob_id source,
                         size_t *max_steps)
{
    size_t n = geob_mesh_n_verts(mesh), worst = 0;
    double *len = malloc(n * sizeof *len);
    trace_workspace *ws = NULL;
    if (trace_workspace_create(mesh, &ws))
        printf("FAIL trace_workspace_create: %s\n", geob_errmsg());
    for (size_t v = 0; v < n; v++) {
        size_t steps = 0;
        trace_path_length(mesh, dist, source, (geob_id)v, ws, &len[v], &steps);
        if (steps > worst)
            worst = steps;
    }
    trace_workspace_free(ws);
    if (max_steps)
        *max_steps = worst;
    return len;
}

/* Traced lengths against a reference that they must not undercut (a lower bound, or
 * the exact value): how many undercut it by more than rounding, the largest and mean
 * relative excess, over vertices where the reference is > `skip`. */
typedef struct excess {
    size_t n, n_short, n_inf;
    double max, mean, worst_short;
} excess;

static excess compare_to(const double *traced, const double *ref, size_t n, double skip)
{
    excess e = {0};
    for (size_t v = 0; v < n; v++) {
        if (!(ref[v] > skip) || !isfinite(ref[v]))
            continue;
        if (!isfinite(traced[v])) {
            e.n_inf++;
            continue;
        }
        double rel = (traced[v] - ref[v]) / ref[v];
        if (rel < -1e-12) {
            e.n_short++;
            e.worst_short = fmin(e.worst_short, rel);
        }
        e.max = fmax(e.max, rel);
        e.mean += rel;
        e.n++;
    }
    e.mean /= (double)(e.n ? e.n : 1);
    return e;
}

/* Euclidean distance from the source to every vertex. */
static double *straight_from(const geob_mesh *mesh, geob_id source)
{
    size_t n = geob_mesh_n_verts(mesh);
    const double *x = geob_mesh_coords(mesh);
    double *d = malloc(n * sizeof *d);
    for (size_t v = 0; v < n; v++)
        d[v] = euclid(x + 3 * v, x + 3 * (size_t)source);
    return d;
}

/* ---- planes ------------------------------------------------------------------------ */

static void test_plane(const char *name, geob_mesh *plane, double h, double margin)
{
    const double centre[3] = {1.0, 1.0, 0};
    size_t n = geob_mesh_n_verts(plane), max_steps;
    geob_id s = shape_nearest_vertex(plane, centre[0], centre[1], centre[2]);
    double *dist = march(plane, s), *exact = straight_from(plane, s);
    double *len = trace_all(plane, dist, s, &max_steps);
    excess e = compare_to(len, exact, n, 0);
    /* a path on a plane is never shorter than the straight segment */
    CHECK(e.n == n - 1 && e.n_short == 0,
          "%s: traced >= euclidean from all %zu vertices (%zu shorter, worst %.3g)", name, e.n,
          e.n_short, e.worst_short);
    /* fast marching is exact on a plane (up to rounding), and the descent models the
     * field along an edge as the distance to a point, which that is: each step goes
     * straight for the source, and the trace is the straight segment up to rounding */
    CHECK(e.max <= margin,
          "%s: largest relative excess over euclidean %.3g (<= %.3g: "
          "rounding), mean %.3g",
          name, e.max, margin, e.mean);
    CHECK(max_steps < 4 * (size_t)(2.0 * sqrt(2.0) / h),
          "%s: at most %zu segments per trace (< 4 per edge length of the longest distance)", name,
          max_steps);
    printf("     measure: %s, mean relative excess over exact %.3g\n", name, e.mean);
    free(dist);
    free(exact);
    free(len);
}

static void test_planes(void)
{
    printf("-- planes: traced length against the straight segment\n");
    /* 41 x 41 on [0, 2]^2: h = 0.05 */
    geob_mesh *grid = shape_grid(41, 41, 2.0, 2.0, 0.0, 1, 1);
    test_plane("regular grid", grid, 0.05, 1e-9);
    geob_mesh_free(grid);
    geob_mesh *jit = shape_grid(41, 41, 2.0, 2.0, 0.3, 0, 7);
    test_plane("jittered grid", jit, 0.05, 1e-9);
    geob_mesh_free(jit);
}

/* ---- the square hole ------------------------------------------------------------------ */

static void test_holed_plane(void)
{
    printf("-- plane with a square hole: traced length against the way around the hole\n");
    const double hole = 0.5;
    geob_mesh *plane = shape_holed_plane(80, 2.0, hole);
    size_t n = geob_mesh_n_verts(plane);
    const double *x = geob_mesh_coords(plane);
    const double below[3] = {0.0, -1.5, 0};
    geob_id s = shape_nearest_vertex(plane, below[0], below[1], below[2]);
    double *dist = march(plane, s);
    double *len = trace_all(plane, dist, s, NULL);
    double *exact = malloc(n * sizeof *exact);
    size_t n_inside = 0, inside_inf = 0;
    for (size_t v = 0; v < n; v++) {
        exact[v] = square_hole_distance(x + 3 * (size_t)s, x + 3 * v, hole);
        if (fabs(x[3 * v]) < hole - 1e-9 && fabs(x[3 * v + 1]) < hole - 1e-9) {
            n_inside++; /* unreferenced: no path */
            inside_inf += isinf(len[v]) != 0;
            exact[v] = NAN;
        }
    }
    CHECK(n_inside > 0 && inside_inf == n_inside,
          "the %zu unreferenced vertices inside the hole: %zu traced INFINITY", n_inside,
          inside_inf);
    excess e = compare_to(len, exact, n, 0);
    CHECK(e.n == n - 1 - n_inside && e.n_short == 0 && e.n_inf == 0,
          "traced >= the analytic way around the hole from %zu vertices (%zu shorter, worst "
          "%.3g; %zu infinite)",
          e.n, e.n_short, e.worst_short, e.n_inf);
    /* in front of the hole as on the plane; behind it the field is the distance to a
     * corner plus the way to that corner, which the point model along edges does not
     * see (it puts the point as far as the source), so near a corner it errs as linear
     * interpolation would and the trace wobbles: up to 1 % there, far less on average */
    CHECK(e.max <= 0.01, "largest relative excess %.3g (<= 0.01), mean %.3g (<= 1e-3)", e.max,
          e.mean);
    CHECK(e.mean <= 1e-3, "mean relative excess %.3g (<= 1e-3)", e.mean);
    /* behind the hole the path bends at its corners: the trace must find them */
    excess shadow = {0};
    double *shadow_exact = malloc(n * sizeof *shadow_exact);
    for (size_t v = 0; v < n; v++)
        shadow_exact[v] = x[3 * v + 1] > hole && fabs(x[3 * v]) < hole ? exact[v] : NAN;
    shadow = compare_to(len, shadow_exact, n, 0);
    CHECK(shadow.n > 100 && shadow.max <= 0.01,
          "in the shadow of the hole (%zu vertices): largest relative excess %.3g (<= 0.01), "
          "mean %.3g",
          shadow.n, shadow.max, shadow.mean);
    const double behind[3] = {0.0, 1.5, 0};
    geob_id t = shape_nearest_vertex(plane, behind[0], behind[1], behind[2]);
    double want = 2 * sqrt(0.25 + 1.0) + 1.0;
    CHECK(len[t] >= want * (1 - 1e-12) && len[t] <= want * (1 + 1e-3),
          "(0, -1.5) to (0, 1.5): traced %.9f, around the hole %.9f (above it, within 1e-3)",
          len[t], want);
    printf("     measure: holed plane, mean relative excess over exact %.3g (shadow %.3g)\n",
           e.mean, shadow.mean);
    free(shadow_exact);
    free(dist);
    free(len);
    free(exact);
    geob_mesh_free(plane);
}

/* ---- the sphere ------------------------------------------------------------------------- */

static void test_sphere(void)
{
    printf("-- sphere: traced length between the chord and the great circle\n");
    geob_mesh *sphere = shape_icosphere(4, 1.0);
    size_t n = geob_mesh_n_verts(sphere), max_steps;
    const double *x = geob_mesh_coords(sphere);
    double *dist = march(sphere, 0), *chord = straight_from(sphere, 0);
    double *len = trace_all(sphere, dist, 0, &max_steps);
    double *arc = malloc(n * sizeof *arc);
    for (size_t v = 0; v < n; v++) {
        double c = x[3 * v] * x[0] + x[3 * v + 1] * x[1] + x[3 * v + 2] * x[2];
        arc[v] = acos(fmax(-1.0, fmin(1.0, c)));
    }
    excess ec = compare_to(len, chord, n, 0);
    CHECK(ec.n == n - 1 && ec.n_short == 0,
          "traced >= chord from all %zu vertices (an independent lower bound: %zu shorter)", ec.n,
          ec.n_short);
    /* the polyhedral geodesic is shorter than the great circle (the mesh is inscribed,
     * by about 0.1 % at this level); the traced path adds the descent's bends, where fast
     * marching errs (every vertex is a cone point) */
    excess ea = compare_to(len, arc, n, 0);
    CHECK(ea.max <= 0.01 && ea.mean <= 0.002,
          "traced against the great circle: largest excess %.3g (<= 0.01), mean %.3g (<= 0.002); "
          "%zu shorter (allowed: the mesh is inscribed), worst %.3g",
          ea.max, ea.mean, ea.n_short, ea.worst_short);
    /* fast marching may err either way; traced is not required to be >= it */
    excess ef = compare_to(len, dist, n, 0);
    size_t n_over = 0;
    for (size_t v = 0; v < n; v++)
        n_over += v != 0 && len[v] > 1.05 * dist[v];
    CHECK(n_over <= n / 100,
          "traced <= 1.05 * fmm for all but %zu of %zu vertices (<= 1 %%); "
          "largest excess over fmm %.3g, %zu below fmm (allowed)",
          n_over, n, ef.max, ef.n_short);
    CHECK(max_steps < 4 * (size_t)(GEOB_PI / geob_mesh_mean_edge_length(sphere)),
          "at most %zu segments per trace (< 4 per edge length of half a great circle)", max_steps);
    printf("     measure: sphere, mean relative excess over fmm %.3g, over the great circle %.3g\n",
           ef.mean, ea.mean);
    free(arc);
    free(dist);
    free(chord);
    free(len);
    geob_mesh_free(sphere);
}

/* ---- corrupted fields ------------------------------------------------------------------ */

/* Every vertex gets a finite path, not shorter than the straight segment, on the field. */
static void check_robust(const char *name, const geob_mesh *mesh, const double *dist,
                         geob_id source)
{
    size_t n = geob_mesh_n_verts(mesh), max_steps;
    double *len = trace_all(mesh, dist, source, &max_steps);
    double *chord = straight_from(mesh, source);
    excess e = compare_to(len, chord, n, 0);
    CHECK(e.n == n - 1 && e.n_short == 0 && e.n_inf == 0,
          "%s: a path from all %zu vertices, none shorter than euclidean (%zu shorter, %zu "
          "infinite; most segments %zu); mean excess %.3g",
          name, e.n, e.n_short, e.n_inf, max_steps, e.mean);
    double *field = malloc(n * sizeof *field);
    CHECK(trace_field(mesh, dist, source, 8, 0, field) == GEOB_OK,
          "%s: trace_field with reuse_after 8 runs", name);
    excess ef = compare_to(field, chord, n, 0);
    CHECK(ef.n == n - 1 && ef.n_short == 0, "%s: trace_field, none shorter than euclidean (%zu)",
          name, ef.n_short);
    free(field);
    free(len);
    free(chord);
}

static void test_corrupted(void)
{
    printf("-- corrupted fields: the trace still ends, and is still a path\n");
    geob_mesh *jit = shape_grid(41, 41, 2.0, 2.0, 0.3, 0, 7);
    size_t n = geob_mesh_n_verts(jit);
    const double centre[3] = {1.0, 1.0, 0};
    geob_id s = shape_nearest_vertex(jit, centre[0], centre[1], centre[2]);
    double *dist = march(jit, s);
    uint64_t seed = 2385;
    double *noisy = malloc(n * sizeof *noisy);
    /* noise of two edge lengths: local minima everywhere */
    for (size_t v = 0; v < n; v++)
        noisy[v] = v == s ? 0.0 : fmax(0.0, dist[v] + 0.1 * (2 * shape_random(&seed) - 1));
    check_robust("jittered grid, fmm + noise of 2 edges", jit, noisy, s);
    double *dijkstra = march_edges(jit, s);
    check_robust("jittered grid, edge Dijkstra field", jit, dijkstra, s);
    for (size_t v = 0; v < n; v++)
        noisy[v] = v == s ? 0.0 : shape_random(&seed);
    check_robust("jittered grid, random field", jit, noisy, s);
    for (size_t v = 0; v < n; v++)
        noisy[v] = 1.0;
    check_robust("jittered grid, constant field (1 at the source too)", jit, noisy, s);
    const double off[3] = {0.3, 1.7, 0};
    double *elsewhere = march(jit, shape_nearest_vertex(jit, off[0], off[1], off[2]));
    check_robust("jittered grid, the field of another source", jit, elsewhere, s);
    free(elsewhere);
    for (size_t v = 0; v < n; v++)
        noisy[v] = v % 7 == 3 && v != s ? NAN : v % 11 == 5 && v != s ? INFINITY : dist[v];
    size_t n_bad = 0;
    {
        double *len = trace_all(jit, noisy, s, NULL);
        double *chord = straight_from(jit, s);
        int ok = 1;
        for (size_t v = 0; v < n; v++) {
            if (!(noisy[v] < INFINITY)) {
                n_bad++;
                ok &= isinf(len[v]);
            } else {
                ok &= v == s || (isfinite(len[v]) && len[v] >= chord[v] * (1 - 1e-12));
            }
        }
        CHECK(ok && n_bad > 100,
              "fmm with NaN and INFINITY holes: those %zu vertices INFINITY, "
              "the others paths not shorter than euclidean",
              n_bad);
        free(len);
        free(chord);
    }
    free(noisy);
    free(dijkstra);
    free(dist);
    geob_mesh_free(jit);

    geob_mesh *sphere = shape_icosphere(3, 1.0);
    double *sd = march_edges(sphere, 5);
    check_robust("sphere, edge Dijkstra field", sphere, sd, 5);
    free(sd);
    geob_mesh_free(sphere);
}

/* ---- awkward meshes ------------------------------------------------------------------ */

static geob_mesh *make_mesh(size_t nv, const double *xyz, size_t nf, const geob_id *faces)
{
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_create(nv, xyz, nf, faces, &o, &mesh);
    if (st)
        printf("FAIL mesh: %s\n", geob_errmsg());
    return mesh;
}

static double trace_one(const geob_mesh *mesh, const double *dist, geob_id source, geob_id from,
                        size_t *steps)
{
    trace_workspace *ws = NULL;
    double len = NAN;
    trace_workspace_create(mesh, &ws);
    trace_path_length(mesh, dist, source, from, ws, &len, steps);
    trace_workspace_free(ws);
    return len;
}

static void test_awkward(void)
{
    printf("-- awkward meshes: a non-manifold fin, a degenerate face, a zero-length edge\n");
    /* edge 0-1 with three faces: one each side in the plane z = 0, and a fin above */
    const double fin_xyz[] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
    const geob_id fin_faces[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    geob_mesh *fin = make_mesh(5, fin_xyz, 3, fin_faces);
    CHECK(fin && geob_mesh_n_nonmanifold_edges(fin) == 1, "the fin mesh has 1 non-manifold edge");
    double *d = march(fin, 4);
    size_t steps;
    double len = trace_one(fin, d, 4, 2, &steps);
    /* unfolded across edge 0-1 the fin's tip is 1 + 1 from vertex 2, through (0.5, 0) */
    CHECK(fabs(len - 2.0) < 1e-9,
          "fin tip to the far side, across the non-manifold edge: %.12f "
          "(want 2, in %zu segments)",
          len, steps);
    len = trace_one(fin, d, 4, 3, &steps);
    CHECK(fabs(len - 2.0) < 1e-9, "fin tip to the near side: %.12f (want 2)", len);
    free(d);
    d = march(fin, 3);
    len = trace_one(fin, d, 3, 2, &steps);
    CHECK(fabs(len - 2.0) < 1e-9, "across the plane, past the fin: %.12f (want 2)", len);
    free(d);
    geob_mesh_free(fin);

    /* a zero-area face 0-2-1 (2 on the segment 0-1) between a triangle above and two
     * below: from (1, -1) to (1, 1) straight through vertex 2, then a move of length 0
     * across the degenerate face to the middle of edge 0-1. Fast marching crosses a
     * degenerate face by its edges only (2.83 there), so the trace follows the exact
     * field, here the straight distance (the diamond is convex) */
    const double deg_xyz[] = {0, 0, 0, 2, 0, 0, 1, 0, 0, 1, 1, 0, 1, -1, 0};
    const geob_id deg_faces[] = {0, 1, 3, 0, 2, 1, 0, 4, 2, 2, 4, 1};
    geob_mesh *deg = make_mesh(5, deg_xyz, 4, deg_faces);
    CHECK(deg && geob_mesh_problem_count(deg, GEOB_PROBLEM_DEGENERATE_FACE) == 1,
          "the mesh has 1 degenerate face");
    d = straight_from(deg, 3);
    len = trace_one(deg, d, 3, 4, &steps);
    CHECK(len >= 2.0 * (1 - 1e-12) && len <= 2.0 * (1 + 1e-9),
          "through the degenerate face on the exact field: %.12f in %zu segments (want 2)", len,
          steps);
    double worst = 0;
    for (geob_id v = 0; v < 5; v++) {
        double l = trace_one(deg, d, 3, v, NULL);
        worst = fmax(worst, fabs(l - d[v]));
    }
    CHECK(worst < 1e-9,
          "every vertex to vertex 3 on the exact field: worst |traced - euclid| "
          "%.3g",
          worst);
    free(d);
    d = march(deg, 3);
    len = trace_one(deg, d, 3, 4, &steps);
    CHECK(len >= 2.0 * (1 - 1e-12) && isfinite(len),
          "on the fast-marching field (%.4f at vertex 4): a path of %.6f (>= 2)", d[4], len);
    free(d);
    geob_mesh_free(deg);

    /* two coincident vertices (a zero-length edge 1-2, so a degenerate face 1-2-6) in a
     * strip [0, 2] x [0, 1]: the straight way from (0, 0) to (2, 1) crosses it */
    const double dup_xyz[] = {0, 0, 0, 1, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0, 1, 1, 0};
    const geob_id dup_faces[] = {0, 1, 6, 0, 6, 4, 1, 2, 6, 2, 3, 6, 3, 5, 6};
    geob_mesh *dup = make_mesh(7, dup_xyz, 5, dup_faces);
    CHECK(dup != NULL, "the strip with a zero-length edge is a mesh");
    d = straight_from(dup, 5);
    double want = d[0];
    len = trace_one(dup, d, 5, 0, &steps);
    CHECK(len >= want * (1 - 1e-12) && len <= want * (1 + 1e-9),
          "across the zero-length edge on the exact field: %.12f in %zu segments (euclid %.12f)",
          len, steps, want);
    free(d);
    d = march(dup, 5);
    len = trace_one(dup, d, 5, 0, &steps);
    CHECK(len >= want * (1 - 1e-12) && isfinite(len),
          "on the fast-marching field: a path of %.6f (>= %.6f)", len, want);
    free(d);
    geob_mesh_free(dup);
}

/* ---- components --------------------------------------------------------------------- */

static void test_unreachable(void)
{
    printf("-- unreachable vertices\n");
    const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0};
    const geob_id faces[] = {0, 1, 2, 3, 4, 5};
    geob_mesh *two = make_mesh(6, xyz, 2, faces);
    double *d = march(two, 0);
    size_t steps = 99;
    double len = trace_one(two, d, 0, 4, &steps);
    CHECK(isinf(len) && steps == 0, "other component: %g in %zu segments", len, steps);
    len = trace_one(two, d, 0, 2, &steps);
    CHECK(len == 1.0 && steps == 1, "same component: %g in %zu segment", len, steps);
    len = trace_one(two, d, 0, 0, &steps);
    CHECK(len == 0 && steps == 0, "the source itself: %g in %zu segments", len, steps);
    double upper[6];
    CHECK(trace_field(two, d, 0, 8, 0, upper) == GEOB_OK && isinf(upper[3]) && isinf(upper[4]) &&
              isinf(upper[5]) && upper[0] == 0 && upper[1] == 1.0,
          "trace_field: INFINITY on the other component, 0 at the source, 1 next to it");
    /* a field that lies: finite on the other component */
    for (int v = 3; v < 6; v++)
        d[v] = 7.0;
    len = trace_one(two, d, 0, 4, &steps);
    CHECK(isinf(len), "other component with a finite (false) dist: %g", len);
    CHECK(trace_field(two, d, 0, 0, 0, upper) == GEOB_OK && isinf(upper[4]),
          "trace_field on it: %g", upper[4]);
    free(d);
    geob_mesh_free(two);
}

/* ---- trace_field --------------------------------------------------------------------- */

/* trace_field against trace_path_length from every vertex. `lower` is a lower bound of the
 * geodesic (exact on the planes, the chord on the sphere). Where the full traces are
 * exact (`full_exact`), a trace that reuses others, a path too, cannot be shorter than
 * them; elsewhere it can (a finished trace may be better than the rest of this one
 * would have been), and only the lower bound is checked. The excess is measured over
 * `ref` (NULL: the fast-marching values), printed as `ref_name`. */
static void check_field(const char *name, const geob_mesh *mesh, geob_id source,
                        const double *lower, int full_exact, const double *ref,
                        const char *ref_name, double margin)
{
    size_t n = geob_mesh_n_verts(mesh);
    double *dist = march(mesh, source);
    if (!ref)
        ref = dist;
    double *single = trace_all(mesh, dist, source, NULL);
    double *field = malloc(n * sizeof *field), *again = malloc(n * sizeof *again);
    CHECK(trace_field(mesh, dist, source, 0, 0, field) == GEOB_OK, "%s: trace_field, no reuse",
          name);
    size_t differ = 0;
    for (size_t v = 0; v < n; v++)
        differ += !(field[v] == single[v] || (isinf(field[v]) && isinf(single[v])));
    CHECK(differ == 0, "%s: reuse_after 0 equals trace_path_length exactly (%zu differ)", name,
          differ);
    for (size_t r = 8; r <= 16; r += 8) {
        CHECK(trace_field(mesh, dist, source, r, 0, field) == GEOB_OK,
              "%s: trace_field, reuse_after %zu", name, r);
        size_t shorter = 0, inf_differ = 0, n_fin = 0;
        double max_rel = 0, mean_rel = 0, worst_short = 0;
        for (size_t v = 0; v < n; v++) {
            if (isinf(single[v]) || isinf(field[v])) {
                inf_differ += isinf(single[v]) != isinf(field[v]);
                continue;
            }
            if (single[v] == 0)
                continue;
            double rel = (field[v] - single[v]) / single[v];
            if (field[v] < single[v] - 1e-12) {
                shorter++;
                worst_short = fmin(worst_short, rel);
            }
            max_rel = fmax(max_rel, rel);
            mean_rel += rel;
            n_fin++;
        }
        mean_rel /= (double)(n_fin ? n_fin : 1);
        CHECK(inf_differ == 0,
              "%s, reuse_after %zu: infinite exactly where the full traces are "
              "(%zu differ)",
              name, r, inf_differ);
        if (full_exact)
            CHECK(shorter == 0,
                  "%s, reuse_after %zu: >= the full traces - 1e-12 everywhere (%zu "
                  "shorter, worst %.3g)",
                  name, r, shorter, worst_short);
        else
            printf("     %s, reuse_after %zu: %zu of %zu shorter than the full traces (worst "
                   "%.3g: the full traces are not exact here)\n",
                   name, r, shorter, n_fin, worst_short);
        excess e = compare_to(field, lower, n, 0);
        CHECK(e.n_short == 0, "%s, reuse_after %zu: >= the lower bound everywhere (%zu shorter)",
              name, r, e.n_short);
        CHECK(max_rel <= margin,
              "%s, reuse_after %zu: largest relative excess over the full "
              "traces %.3g (<= %.3g), mean %.3g",
              name, r, max_rel, margin, mean_rel);
        excess m = compare_to(field, ref, n, 0);
        printf("     measure: %s, reuse_after %zu: mean relative excess over %s %.3g, "
               "largest %.3g\n",
               name, r, ref_name, m.mean, m.max);
        /* which traces a trace may reuse depends on dist alone, not on the threads */
        trace_field(mesh, dist, source, r, 1, again);
        trace_field(mesh, dist, source, r, 2, field);
        CHECK(memcmp(again, field, n * sizeof *field) == 0,
              "%s, reuse_after %zu: 1 and 2 threads give identical results", name, r);
    }
    free(again);
    free(field);
    free(single);
    free(dist);
}

static void test_field(void)
{
    printf("-- trace_field: all vertices at once, with reuse of finished traces\n");
    /* a reuse bends the path at a vertex of an edge it crosses, or joins a finished trace
     * in the face that trace begins in; bends add up along chains of reuse, within 2 %
     * here for reuse_after 8 and 16 (measured: under 1 %) */
    geob_mesh *jit = shape_grid(61, 61, 3.0, 3.0, 0.3, 0, 11);
    const double corner[3] = {0.4, 0.7, 0};
    geob_id s = shape_nearest_vertex(jit, corner[0], corner[1], corner[2]);
    double *exact = straight_from(jit, s);
    check_field("jittered grid", jit, s, exact, 1, exact, "exact", 0.02);
    free(exact);
    geob_mesh_free(jit);

    const double hole = 0.5;
    geob_mesh *plane = shape_holed_plane(80, 2.0, hole);
    size_t n = geob_mesh_n_verts(plane);
    const double *x = geob_mesh_coords(plane);
    const double below[3] = {0.3, -1.5, 0};
    s = shape_nearest_vertex(plane, below[0], below[1], below[2]);
    exact = malloc(n * sizeof *exact);
    for (size_t v = 0; v < n; v++)
        exact[v] = square_hole_distance(x + 3 * (size_t)s, x + 3 * v, hole);
    check_field("holed plane", plane, s, exact, 0, exact, "exact", 0.02);
    free(exact);
    geob_mesh_free(plane);

    geob_mesh *sphere = shape_icosphere(4, 1.0);
    double *chord = straight_from(sphere, 17);
    check_field("sphere", sphere, 17, chord, 0, NULL, "fmm", 0.02);
    free(chord);
    geob_mesh_free(sphere);
}

/* ---- errors and allocation failures ---------------------------------------------------- */

static void test_errors(void)
{
    printf("-- errors and allocation failures\n");
    geob_mesh *grid = shape_grid(11, 11, 1.0, 1.0, 0.2, 0, 3);
    size_t n = geob_mesh_n_verts(grid);
    double *dist = march(grid, 0), *upper = malloc(n * sizeof *upper);
    CHECK_STATUS(trace_field(grid, dist, 121, 8, 0, upper), GEOB_EINVAL,
                 "source vertex 121 of 121");
    CHECK_STATUS(trace_field(NULL, dist, 0, 8, 0, upper), GEOB_EINVAL, "mesh is NULL");
    CHECK_STATUS(trace_field(grid, NULL, 0, 8, 0, upper), GEOB_EINVAL, "dist is NULL");
    CHECK_STATUS(trace_field(grid, dist, 0, 8, 0, NULL), GEOB_EINVAL, "upper is NULL");
    trace_workspace *ws = NULL;
    CHECK_STATUS(trace_workspace_create(NULL, &ws), GEOB_EINVAL, "mesh is NULL");
    CHECK_STATUS(trace_workspace_create(grid, NULL), GEOB_EINVAL, "ws (the output) is NULL");
    trace_workspace_free(NULL);

    geob_mesh *broken = shape_nonfinite_triangle();
    double d3[3] = {0, 1, 1}, u3[3];
    CHECK_STATUS(trace_field(broken, d3, 0, 0, 0, u3), GEOB_EMESH,
                 "vertex 2 has a non-finite coordinate");
    geob_mesh_free(broken);

    /* three allocations: the workspace, its nodes, its heap (the incidences are the mesh's) */
    CHECK_ALLOC_FAILURES("trace_workspace_create", 100, 3, ws = NULL,
                         trace_workspace_create(grid, &ws), ws == NULL, trace_workspace_free(ws));
    CHECK_ALLOC_FAILURES("trace_field", 100, 4, (void)0, trace_field(grid, dist, 0, 8, 0, upper), 1,
                         (void)0);
    free(dist);
    free(upper);
    geob_mesh_free(grid);
}

/* ---- measured, not asserted: trace_field on a 100K-vertex grid -------------------------- */

static void measure_big(void)
{
    printf("-- measure: trace_field on a 100K-vertex jittered grid (printed, not checked)\n");
    size_t side = 317; /* 100489 vertices */
    geob_mesh *grid = shape_grid(side, side, 10.0, 10.0, 0.3, 0, 5);
    size_t n = geob_mesh_n_verts(grid);
    const double centre[3] = {3.0, 4.0, 0};
    geob_id s = shape_nearest_vertex(grid, centre[0], centre[1], centre[2]);
    double *dist = march(grid, s), *exact = straight_from(grid, s);
    double *upper = malloc(n * sizeof *upper);
    int threads = geob_threads_resolve(0);
    for (size_t r = 0; r <= 16; r += 8) {
        double t0 = geob_seconds();
        geob_status st = trace_field(grid, dist, s, r, 0, upper);
        double t = geob_seconds() - t0;
        excess e = compare_to(upper, exact, n, 0);
        printf("     measure: %zu vertices, reuse_after %2zu: %.3f s on %d threads (%s); mean "
               "relative excess over exact %.3g, largest %.3g, %zu shorter\n",
               n, r, t, threads, geob_strerror(st), e.mean, e.max, e.n_short);
    }
    free(upper);
    free(exact);
    free(dist);
    geob_mesh_free(grid);
}

int main(void)
{
    test_planes();
    test_holed_plane();
    test_sphere();
    test_corrupted();
    test_awkward();
    test_unreachable();
    test_field();
    test_errors();
    measure_big();
    return check_report("test_trace");
}
