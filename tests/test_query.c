/*
 * Queries: insertion (a sample returns to its own place; a vertex of a flat holed plane
 * lands where the plane says), bounds that contain the truth on a plane with a hole
 * and on a sphere with a cap cut off, both bound modes, batches equal single queries,
 * the field, concurrent queries, bad ids and mismatched workspaces.
 */
#include "check.h"
#include "shapes.h"

#include "query/query.h"

#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static geob_form *build(const geob_mesh *mesh, size_t n_samples, int dim)
{
    geob_form_options o;
    geob_form_options_init(&o);
    o.n_samples = n_samples;
    o.dim = dim;
    o.n_threads = 2;
    geob_form *form = NULL;
    if (geob_form_build(mesh, &o, &form))
        printf("FAIL build: %s\n", geob_errmsg());
    return form;
}

static void test_insertion(void)
{
    printf("-- insertion\n");
    /* the plane with a square hole, embedded in R^2 */
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    geob_form *form = build(plane, 120, 2);
    if (!form)
        return;
    geob_query_workspace *ws = NULL;
    geob_query_workspace_create(form, &ws);
    size_t n = geob_mesh_n_verts(plane);
    geob_query_options qo; /* the form's own geodesics: fast marching */
    geob_query_options_init(&qo);
    qo.geodesics = GEOB_GEODESICS_FMM;

    /* a sample inserted as if it were not one returns (nearly) to its own place */
    geob_id s = form->samples[17];
    query_march(ws, &qo, s, 0, true);
    double x[FORM_MAX_DIM];
    for (size_t r = 0; r < form->n_samples; r++) {
        ws->delta_r[r] = ws->dist[form->samples[r]];
        uint32_t m = ws->n_edges[form->samples[r]], mh = ws->n_rim[form->samples[r]];
        ws->weight_r[r] = m ? 1.0 - (double)mh / m : 1.0;
    }
    form_insert_point(form, &ws->gower, ws->delta_r, ws->weight_r, ws->scratch, x);
    double moved = hypot(x[0] - form->coords[34], x[1] - form->coords[35]);
    CHECK(moved < 0.01, "sample 17 inserted anew lands %.2g from its embedding", moved);

    /* a vertex in front of the hole lands where the plane says: align the form's
     * samples with their places in the plane (rotation, translation, maybe a mirror)
     * and compare the inserted point with the vertex */
    const double *p = geob_mesh_coords(plane);
    geob_id v = 0;
    for (size_t u = 0; u < n; u++)
        if (fabs(p[3 * u] + 1.1) < 1e-9 && fabs(p[3 * u + 1] + 1.3) < 1e-9)
            v = (geob_id)u;
    query_march(ws, &qo, v, 0, true);
    query_insert(ws, v, ws->dist, ws->n_edges, ws->n_rim, x);
    size_t m = form->n_samples;
    double ca[2] = {0, 0}, cb[2] = {0, 0};
    for (size_t r = 0; r < m; r++)
        for (int c = 0; c < 2; c++) {
            ca[c] += form->coords[2 * r + c] / (double)m;
            cb[c] += p[3 * form->samples[r] + c] / (double)m;
        }
    double best_err = INFINITY, landed = INFINITY;
    for (int mirror = 0; mirror < 2; mirror++) {
        double sdot = 0, scross = 0;
        for (size_t r = 0; r < m; r++) {
            double ax = form->coords[2 * r] - ca[0], ay = (mirror ? -1 : 1) * (form->coords[2 * r + 1] - ca[1]);
            double bx = p[3 * form->samples[r]] - cb[0], by = p[3 * form->samples[r] + 1] - cb[1];
            sdot += ax * bx + ay * by;
            scross += ax * by - ay * bx;
        }
        double t = atan2(scross, sdot), c = cos(t), sn = sin(t), err = 0;
        for (size_t r = 0; r < m; r++) {
            double ax = form->coords[2 * r] - ca[0], ay = (mirror ? -1 : 1) * (form->coords[2 * r + 1] - ca[1]);
            double qx = c * ax - sn * ay + cb[0], qy = sn * ax + c * ay + cb[1];
            err += hypot(qx - p[3 * form->samples[r]], qy - p[3 * form->samples[r] + 1]) / (double)m;
        }
        if (err < best_err) {
            best_err = err;
            double ax = x[0] - ca[0], ay = (mirror ? -1 : 1) * (x[1] - ca[1]);
            landed = hypot(c * ax - sn * ay + cb[0] - p[3 * v], sn * ax + c * ay + cb[1] - p[3 * v + 1]);
        }
    }
    /* the form bends the plane a little around the hole (pairs whose paths hug its rim
     * carry less weight but still pull): samples sit about best_err from their places */
    CHECK(landed < 0.05 && landed < 3 * best_err + 0.01,
          "vertex (-1.1, -1.3) lands %.3f from its place in the 4 x 4 plane (samples: %.3f on "
          "average after alignment)", landed, best_err);
    geob_query_workspace_free(ws);
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* Every pair of a set of vertices, answered in both modes, against the true distance
 * `truth` (at most `tol` relative off, for the discretisation of the truth). */
typedef double (*truth_fn)(const double *p, const double *q);

static void check_cover(const char *name, const geob_mesh *mesh, const geob_form *form,
                        truth_fn truth, double tol)
{
    size_t n = geob_mesh_n_verts(mesh);
    const double *p = geob_mesh_coords(mesh);
    geob_id picks[24];
    int n_picks = 0;
    for (size_t v = 0; v < n && n_picks < 24; v += n / 24 + 1)
        if (geob_mesh_component(mesh, (geob_id)v) == geob_mesh_component(mesh, form->samples[0]) &&
            geob_mesh_n_verts(mesh) > 0) {
            bool used = false;
            for (size_t f = 0; f < geob_mesh_n_faces(mesh) && !used; f++)
                for (int c = 0; c < 3; c++)
                    used |= geob_mesh_faces(mesh)[3 * f + c] == v;
            if (used)
                picks[n_picks++] = (geob_id)v;
        }
    size_t n_pairs = (size_t)n_picks * (n_picks - 1) / 2, k = 0;
    geob_id *pairs = malloc(2 * n_pairs * sizeof *pairs);
    for (int a = 0; a < n_picks; a++)
        for (int b = a + 1; b < n_picks; b++) {
            pairs[2 * k] = picks[a];
            pairs[2 * k + 1] = picks[b];
            k++;
        }
    geob_answer *ans = malloc(n_pairs * sizeof *ans);
    for (int run = 0; run < 4; run++) {
        int mode = run & 1;
        geob_query_options o;
        geob_query_options_init(&o);
        o.bounds = mode ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        o.geodesics = run < 2 ? GEOB_GEODESICS_EXACT : GEOB_GEODESICS_FMM;
        geob_status st = geob_query_pairs(form, pairs, n_pairs, &o, ans);
        size_t missed = 0, tighter = 0, holes = 0, guessed = 0, wrong_guess = 0;
        for (size_t q = 0; q < n_pairs && st == GEOB_OK; q++) {
            double t = truth(p + 3 * ans[q].i, p + 3 * ans[q].j);
            /* the paper's estimate is not clamped into its interval; tight's is */
            bool inside = mode || (ans[q].lower <= ans[q].estimate && ans[q].estimate <= ans[q].upper);
            bool held = ans[q].lower <= t * (1 + tol) && t * (1 - tol) <= ans[q].upper && inside;
            if (mode && ans[q].exact) {
                /* the paper's rule (no rim edge on the path: exact) is a guess; count it */
                guessed++;
                wrong_guess += !held;
                continue;
            }
            missed += !held;
            double eu = sqrt(pow(p[3 * ans[q].i] - p[3 * ans[q].j], 2) +
                             pow(p[3 * ans[q].i + 1] - p[3 * ans[q].j + 1], 2) +
                             pow(p[3 * ans[q].i + 2] - p[3 * ans[q].j + 2], 2));
            tighter += ans[q].lower > eu * (1 + 1e-9);
            holes += ans[q].upper > t * (1 + 0.01);
        }
        CHECK(st == GEOB_OK && missed == 0,
              "%s, %s bounds, %s geodesics: %zu pairs, truth inside [lower, upper] (tight: the "
              "estimate too) for all (%zu missed); %zu pairs detour by > 1%%, %zu lower bounds "
              "above the chord", name, mode ? "paper" : "tight", run < 2 ? "exact" : "fmm",
              n_pairs - guessed, missed, holes, tighter);
        if (mode)
            printf("     the paper's rule (a heuristic) took %zu pairs for exact, %zu of them "
                   "wrongly\n", guessed, wrong_guess);
    }
    free(pairs);
    free(ans);
}

static double plane_truth(const double *p, const double *q)
{
    return hypot(p[0] - q[0], p[1] - q[1]); /* the plane without the hole */
}

static double sphere_truth(const double *p, const double *q)
{
    double c = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) /
               sqrt((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
    return acos(fmax(-1.0, fmin(1.0, c)));
}

/* An icosphere without the faces within `cap` radians of the north pole. */
static geob_mesh *capped_sphere(int level, double cap)
{
    geob_mesh *s = shape_icosphere(level, 1.0);
    size_t nv = geob_mesh_n_verts(s), nf = geob_mesh_n_faces(s), kept = 0;
    const double *x = geob_mesh_coords(s);
    geob_id *faces = malloc(3 * nf * sizeof *faces);
    for (size_t f = 0; f < nf; f++) {
        const geob_id *t = geob_mesh_faces(s) + 3 * f;
        double cz = (x[3 * t[0] + 2] + x[3 * t[1] + 2] + x[3 * t[2] + 2]) / 3;
        if (cz > cos(cap))
            continue;
        memcpy(faces + 3 * kept++, t, 3 * sizeof *t);
    }
    geob_mesh *holed = NULL;
    geob_mesh_create(nv, x, kept, faces, NULL, &holed);
    free(faces);
    geob_mesh_free(s);
    return holed;
}

static void test_cover(void)
{
    printf("-- bounds around holes\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    geob_form *form = build(plane, 100, 2);
    if (form)
        check_cover("plane with a square hole (truth: the plane)", plane, form, plane_truth, 1e-9);
    geob_form_free(form);
    geob_mesh_free(plane);

    /* a concave hole: three overlapping discs along a bend, cut out of a jittered
     * grid on [0, 4]^2, so that shortest paths wrap into its inner side */
    geob_mesh *grid = shape_grid(41, 41, 4.0, 4.0, 0.25, 0, 5);
    uint8_t *inside = grid ? calloc(geob_mesh_n_verts(grid), 1) : NULL;
    geob_mesh *bent = NULL;
    if (inside) {
        const double centre[3][2] = {{1.3, 1.5}, {2.0, 2.1}, {2.7, 1.5}};
        const double *x = geob_mesh_coords(grid);
        for (size_t v = 0; v < geob_mesh_n_verts(grid); v++)
            for (int c = 0; c < 3; c++)
                inside[v] |= hypot(x[3 * v] - centre[c][0], x[3 * v + 1] - centre[c][1]) < 0.55;
        bent = shape_punch(grid, inside, NULL);
    }
    form = bent ? build(bent, 100, 2) : NULL;
    CHECK(bent && geob_mesh_n_rim_loops(bent) == 2, "the bent hole is one rim loop beside the "
          "grid's border (%zu loops)", bent ? geob_mesh_n_rim_loops(bent) : 0);
    if (form)
        check_cover("plane with a bent hole of three discs (truth: the plane)", bent, form,
                    plane_truth, 1e-9);
    geob_form_free(form);
    geob_mesh_free(bent);
    geob_mesh_free(grid);
    free(inside);

    /* truth: great circles; the inscribed level-4 icosphere is shorter by up to 0.3 %,
     * so bounds are checked within 0.5 % */
    geob_mesh *sphere = capped_sphere(4, 0.6);
    form = build(sphere, 150, 3);
    if (form)
        check_cover("sphere without a 0.6 rad polar cap (truth: great circles)", sphere, form,
                    sphere_truth, 5e-3);
    geob_form_free(form);
    geob_mesh_free(sphere);
}

static void test_consistency(void)
{
    printf("-- single, batch, field, threads\n");
    geob_mesh *plane = shape_holed_plane(30, 2.0, 0.5);
    geob_form *form = build(plane, 80, 3);
    if (!form)
        return;
    const geob_id pairs[] = {3, 900, 900, 3, 45, 700, 45, 45, 12, 950};
    geob_answer batch[5], one;
    geob_query_options o;
    geob_query_options_init(&o);
    CHECK_STATUS(geob_query_pairs(form, pairs, 5, &o, batch), GEOB_OK, NULL);
    int same = 1;
    geob_query_workspace *ws = NULL;
    geob_query_workspace_create(form, &ws);
    for (int p = 0; p < 5; p++) {
        geob_query_pair(form, pairs[2 * p], pairs[2 * p + 1], &o, ws, &one);
        same &= fabs(one.estimate - batch[p].estimate) <= 1e-6 * one.estimate &&
                one.lower == batch[p].lower &&
                one.upper == batch[p].upper && one.exact == batch[p].exact;
    }
    CHECK(same, "batch answers equal single answers");
    /* and in every mode: which marches a pair needs differs between them */
    for (int mode = 0; mode < 8; mode++) {
        geob_query_options m;
        geob_query_options_init(&m);
        m.bounds = mode & 1 ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        m.estimate = mode & 2 ? GEOB_ESTIMATE_FORM : GEOB_ESTIMATE_FILLED;
        m.geodesics = mode & 4 ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        geob_answer many[5];
        int agree = geob_query_pairs(form, pairs, 5, &m, many) == GEOB_OK;
        for (int p = 0; p < 5 && agree; p++) {
            agree = geob_query_pair(form, pairs[2 * p], pairs[2 * p + 1], &m, ws, &one) ==
                    GEOB_OK;
            /* the bounds bit for bit; the estimate to fast marching's rounding (a batch
             * marches the filled mesh to all of a vertex's partners at once) */
            agree = agree && fabs(one.estimate - many[p].estimate) <= 1e-6 * one.estimate &&
                    one.lower == many[p].lower && one.upper == many[p].upper &&
                    one.exact == many[p].exact && one.source == many[p].source;
        }
        CHECK(agree, "%s bounds, %s estimate, %s geodesics: batch answers equal single answers",
              mode & 1 ? "paper" : "tight", mode & 2 ? "form" : "filled",
              mode & 4 ? "fmm" : "exact");
    }
    CHECK(batch[3].estimate == 0 && batch[3].upper == 0 && batch[3].exact,
          "a vertex with itself: 0, exact");
    CHECK(fabs(batch[0].upper - batch[1].upper) < 1e-6 * batch[0].upper,
          "i-j and j-i: upper %.9g and %.9g", batch[0].upper, batch[1].upper);

    /* the field: bounds looser than the pairs' or equal, and the same upper ends */
    size_t n = geob_mesh_n_verts(plane);
    double *est = malloc(n * sizeof *est), *lo = malloc(n * sizeof *lo), *hi = malloc(n * sizeof *hi);
    CHECK_STATUS(geob_query_field(form, 45, &o, NULL, est, lo, hi), GEOB_OK, NULL);
    geob_query_pair(form, 45, 700, &o, ws, &one);
    CHECK(lo[700] <= one.lower * (1 + 1e-12) && hi[700] >= one.upper * (1 - 1e-12) &&
              lo[700] <= est[700] && est[700] <= hi[700],
          "field at 700: [%.6f, %.6f] holds the pair's [%.6f, %.6f]", lo[700], hi[700], one.lower,
          one.upper);
    CHECK(est[45] == 0 && hi[45] == 0, "field at its source: 0");
    /* a workspace reused by fields and pairs gives what a fresh one gives */
    double *est2 = malloc(n * sizeof *est2), *lo2 = malloc(n * sizeof *lo2),
           *hi2 = malloc(n * sizeof *hi2);
    CHECK_STATUS(geob_query_field(form, 7, &o, ws, est2, lo2, hi2), GEOB_OK, NULL);
    CHECK_STATUS(geob_query_field(form, 45, &o, ws, est2, lo2, hi2), GEOB_OK, NULL);
    CHECK(memcmp(est, est2, n * sizeof *est) == 0 && memcmp(lo, lo2, n * sizeof *lo) == 0 &&
              memcmp(hi, hi2, n * sizeof *hi) == 0,
          "the field from 45 in a workspace that made the field from 7: the same, bit for bit");
    free(est2);
    free(lo2);
    free(hi2);

    /* concurrent queries on one form from 4 threads, one workspace each, interleaved
     * (schedule 1) so that the threads read the form at the same time; the TSan build
     * (GEOB_SANITIZE=thread) runs this to show that queries share nothing writable */
    geob_answer par[64], seq[64];
    for (int q = 0; q < 64; q++)
        geob_query_pair(form, (geob_id)(q * 13 % n), (geob_id)(q * 29 % n), &o, ws, &seq[q]);
    int ok = 1, field_ok = 1;
#pragma omp parallel num_threads(4) reduction(&& : field_ok)
    {
        geob_query_workspace *mine = NULL;
        geob_query_workspace_create(form, &mine);
#pragma omp for schedule(dynamic, 1)
        for (int q = 0; q < 64; q++)
            geob_query_pair(form, (geob_id)(q * 13 % n), (geob_id)(q * 29 % n), &o, mine, &par[q]);
        geob_query_workspace_free(mine);
        /* the field too, one per thread into its own arrays */
        double *f_est = malloc(n * sizeof *f_est), *f_lo = malloc(n * sizeof *f_lo),
               *f_hi = malloc(n * sizeof *f_hi);
        field_ok = f_est && f_lo && f_hi &&
                   geob_query_field(form, (geob_id)(7 * omp_get_thread_num()), &o, NULL, f_est,
                                    f_lo, f_hi) == GEOB_OK &&
                   f_lo[700] <= f_hi[700];
        free(f_est);
        free(f_lo);
        free(f_hi);
    }
    for (int q = 0; q < 64; q++)
        ok &= par[q].estimate == seq[q].estimate && par[q].lower == seq[q].lower &&
              par[q].upper == seq[q].upper;
    CHECK(ok, "64 queries on 4 threads equal the sequential ones");
    CHECK(field_ok, "4 fields at once on 4 threads: computed, lower <= upper");

    /* errors */
    CHECK_STATUS(geob_query_pair(form, 3, (geob_id)n, &o, ws, &one), GEOB_EINVAL,
                 "vertex 961 does not exist");
    const geob_id bad[] = {1, 2, 5, 5000};
    CHECK_STATUS(geob_query_pairs(form, bad, 2, &o, batch), GEOB_EINVAL, "pair 1: vertex 5000");
    o.fmm_slack = -1;
    CHECK_STATUS(geob_query_pair(form, 3, 4, &o, ws, &one), GEOB_EINVAL, "fmm_slack = -1");
    geob_query_options_init(&o);
    o.progress_interval = -1;
    CHECK_STATUS(geob_query_pair(form, 3, 4, &o, ws, &one), GEOB_EINVAL,
                 "query options: progress_interval = -1");
    geob_form *other = build(plane, 60, 3);
    geob_query_options_init(&o);
    CHECK_STATUS(geob_query_pair(other, 3, 4, &o, ws, &one), GEOB_EMISMATCH, "another form");
    geob_form_free(other);
    free(est);
    free(lo);
    free(hi);
    geob_query_workspace_free(ws);
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* Two copies of a cylinder, one above the other with a gap: two components. */
static geob_mesh *cut_cylinder(double gap)
{
    geob_mesh *tube = shape_cylinder(32, 12, 1.0, 2.0);
    size_t nv = geob_mesh_n_verts(tube), nf = geob_mesh_n_faces(tube);
    double *xyz = malloc(6 * nv * sizeof *xyz);
    geob_id *faces = malloc(6 * nf * sizeof *faces);
    memcpy(xyz, geob_mesh_coords(tube), 3 * nv * sizeof *xyz);
    memcpy(faces, geob_mesh_faces(tube), 3 * nf * sizeof *faces);
    for (size_t i = 0; i < 3 * nv; i++)
        xyz[3 * nv + i] = xyz[i] + (i % 3 == 2 ? 2.0 + gap : 0.0);
    for (size_t i = 0; i < 3 * nf; i++)
        faces[3 * nf + i] = faces[i] + (geob_id)nv;
    geob_mesh *mesh = NULL;
    if (geob_mesh_create(2 * nv, xyz, 2 * nf, faces, NULL, &mesh))
        printf("FAIL cut cylinder: %s\n", geob_errmsg());
    free(xyz);
    free(faces);
    geob_mesh_free(tube);
    return mesh;
}

static geob_id nearest_vertex(const geob_mesh *mesh, double x, double y, double z)
{
    const double *p = geob_mesh_coords(mesh);
    geob_id best = 0;
    double best_d = INFINITY;
    for (size_t v = 0; v < geob_mesh_n_verts(mesh); v++) {
        double d = hypot(hypot(p[3 * v] - x, p[3 * v + 1] - y), p[3 * v + 2] - z);
        if (d < best_d) {
            best_d = d;
            best = (geob_id)v;
        }
    }
    return best;
}

/* Estimates from the filled scan: inside the bounds the form has without them, and
 * near the truth across a filled hole; the bridge across two components; exact pairs
 * keep the scan's answer; batches, single pairs and the field agree. */
static void test_filled_estimates(void)
{
    printf("-- estimates from the filled scan\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    geob_form *filled = NULL, *form = build(plane, 80, 2);
    CHECK_STATUS(geob_form_build(plane, &fo, &filled), GEOB_OK, NULL);
    if (!filled || !form)
        goto done;
    CHECK(geob_form_n_samples(filled) == 0 && geob_form_fill(filled) != NULL,
          "a form of n_samples = 0 holds the fill and no embedding");

    geob_id a = nearest_vertex(plane, -1.5, 0.1, 0), b = nearest_vertex(plane, 1.5, -0.1, 0);
    /* c and d: far from the hole and from the outer border, close to each other */
    geob_id c = nearest_vertex(plane, -1.3, 1.0, 0), d = nearest_vertex(plane, -1.0, 1.3, 0);
    const double *p = geob_mesh_coords(plane);
    double across = hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1]);
    geob_answer x, y, z;
    geob_query_options qo;
    geob_query_options_init(&qo);
    CHECK_STATUS(geob_query_pair(filled, a, b, &qo, NULL, &x), GEOB_OK, NULL);
    CHECK(x.source == GEOB_SOURCE_FILLED && !x.exact, "across the hole: estimate from the %s",
          geob_answer_source_name(x.source));
    CHECK(fabs(x.estimate - across) <= 0.005 * across,
          "across the filled hole: estimate %.6f, straight line %.6f (%.3f %%, at most 0.5 %%)",
          x.estimate, across, 100 * fabs(x.estimate - across) / across);
    CHECK(x.lower <= across && across <= x.upper, "the interval [%.6f, %.6f] holds %.6f",
          x.lower, x.upper, across);

    /* the fill never moves a bound: the form's interval is the same */
    CHECK_STATUS(geob_query_pair(form, a, b, &qo, NULL, &y), GEOB_OK, NULL);
    CHECK(y.lower == x.lower && y.upper == x.upper && y.estimate == x.estimate,
          "a form with an embedding gives the same bounds and filled estimate");
    qo.estimate = GEOB_ESTIMATE_FORM;
    CHECK_STATUS(geob_query_pair(form, a, b, &qo, NULL, &z), GEOB_OK, NULL);
    CHECK(z.source == GEOB_SOURCE_FORM && z.lower == x.lower && z.upper == x.upper,
          "--estimate form: from the %s (%.6f), same interval", geob_answer_source_name(z.source),
          z.estimate);
    CHECK_STATUS(geob_query_pair(filled, a, b, &qo, NULL, &z), GEOB_EINVAL, "has none");
    qo.estimate = GEOB_ESTIMATE_FILLED;

    /* a pair no hole touches keeps the scan's geodesic */
    CHECK_STATUS(geob_query_pair(filled, c, d, &qo, NULL, &z), GEOB_OK, NULL);
    CHECK(z.exact && z.source == GEOB_SOURCE_SCAN &&
          z.estimate == fmin(z.fmm_distance, z.holed_geodesic),
          "beside the hole: exact, estimate %.6f from the %s", z.estimate,
          geob_answer_source_name(z.source));
    CHECK(z.upper - z.lower <= 2 * GEOB_EXACT_ROUNDING * z.upper,
          "exact geodesics (the default): its interval is a point, [%.12f, %.12f]", z.lower,
          z.upper);
    qo.geodesics = GEOB_GEODESICS_FMM;
    CHECK_STATUS(geob_query_pair(filled, c, d, &qo, NULL, &y), GEOB_OK, NULL);
    CHECK(y.exact && y.lower <= z.lower && z.upper <= y.upper * (1 + 1e-12),
          "fast marching: [%.9f, %.9f] (the chord below: a plane) holds the exact interval",
          y.lower, y.upper);
    qo.geodesics = (geob_geodesics)7;
    CHECK_STATUS(geob_query_pair(filled, c, d, &qo, NULL, &y), GEOB_EINVAL, "geodesics = 7");
    qo.geodesics = GEOB_GEODESICS_EXACT;

    /* batches and single pairs: the same bounds, and the filled estimate to fast
     * marching's rounding (a pair alone keeps to its ellipse); the field to within its
     * march */
    geob_id pairs[6] = {a, b, c, d, b, a};
    geob_answer many[3];
    CHECK_STATUS(geob_query_pairs(filled, pairs, 3, &qo, many), GEOB_OK, NULL);
    CHECK(fabs(many[0].estimate - x.estimate) <= 1e-6 * x.estimate && many[0].lower == x.lower &&
          many[0].upper == x.upper && many[0].source == x.source && many[1].estimate == z.estimate,
          "pairs: the same answers as one pair at a time (%.6f, %.6f)", many[0].estimate,
          many[1].estimate);
    CHECK(fabs(many[2].estimate - x.estimate) <= 1e-6 * x.estimate,
          "b to a: %.9f, a to b: %.9f", many[2].estimate, x.estimate);
    size_t n = geob_mesh_n_verts(plane);
    double *est = malloc(n * sizeof *est), *lo = malloc(n * sizeof *lo);
    CHECK_STATUS(geob_query_field(filled, c, &qo, NULL, est, lo, NULL), GEOB_OK, NULL);
    CHECK(est[d] == z.estimate, "field from c: %.9f to d (pair %.9f)", est[d], z.estimate);
    CHECK_STATUS(geob_query_field(filled, a, &qo, NULL, est, lo, NULL), GEOB_OK, NULL);
    CHECK(fabs(est[b] - x.estimate) <= 1e-6 * x.estimate && lo[b] <= est[b],
          "field from a: %.9f to b (pair %.9f)", est[b], x.estimate);
    /* every vertex's field interval holds the plane's straight line, on both geodesics */
    double *hi = malloc(n * sizeof *hi);
    for (int g = 0; g < 2; g++) {
        qo.geodesics = g ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        CHECK_STATUS(geob_query_field(filled, a, &qo, NULL, est, lo, hi), GEOB_OK, NULL);
        size_t bad = 0, above_chord = 0, n_in = 0;
        for (size_t v = 0; v < n; v++) {
            if (!isfinite(hi[v]))
                continue; /* the unreferenced vertices inside the hole */
            double t = hypot(p[3 * a] - p[3 * v], p[3 * a + 1] - p[3 * v + 1]);
            bad += !(lo[v] <= t * (1 + 1e-9) && t <= hi[v] * (1 + 1e-9) && lo[v] <= est[v] &&
                     est[v] <= hi[v]);
            n_in++;
            above_chord += lo[v] > t * (1 - 1e-9) && t > 0;
        }
        CHECK(bad == 0, "field from a, %s geodesics: the straight line inside [lower, upper] at "
              "all %zu vertices (%zu missed; %zu lower bounds at the line)", g ? "fmm" : "exact",
              n_in, bad, above_chord);
    }
    qo.geodesics = GEOB_GEODESICS_EXACT;
    free(hi);
    free(est);
    free(lo);

    /* fill = 0 with no embedding would hold nothing to estimate from */
    fo.fill = 0;
    geob_form *none = NULL;
    CHECK_STATUS(geob_form_build(plane, &fo, &none), GEOB_EINVAL, "nothing to estimate from");

    /* a cylinder cut in two: no fill joins the halves, the bridge crosses the cut */
    geob_mesh *cut = cut_cylinder(0.3);
    geob_form *halves = NULL;
    fo.fill = 1;
    CHECK_STATUS(geob_form_build(cut, &fo, &halves), GEOB_OK, NULL);
    if (halves) {
        geob_id lo_v = nearest_vertex(cut, 1, 0, 1.0), hi_v = nearest_vertex(cut, 1, 0, 3.3);
        const double *q = geob_mesh_coords(cut);
        /* on the complete cylinder, the two lie on one line along its axis */
        double up = q[3 * hi_v + 2] - q[3 * lo_v + 2];
        CHECK_STATUS(geob_query_pair(halves, lo_v, hi_v, &qo, NULL, &x), GEOB_OK, NULL);
        CHECK(x.source == GEOB_SOURCE_BRIDGE && isinf(x.upper) && x.estimate >= x.lower &&
              fabs(x.estimate - up) < 1e-9 * up,
              "across the cut: estimate %.6f from the %s (straight up: %.6f), interval "
              "[%.6f, %g]", x.estimate, geob_answer_source_name(x.source), up, x.lower, x.upper);
        CHECK_STATUS(geob_query_pairs(halves, (geob_id[]){lo_v, hi_v}, 1, &qo, &y), GEOB_OK, NULL);
        CHECK(y.estimate == x.estimate && y.source == GEOB_SOURCE_BRIDGE,
              "pairs: the same bridge (%.6f)", y.estimate);
        size_t m = geob_mesh_n_verts(cut);
        double *field = malloc(m * sizeof *field);
        CHECK_STATUS(geob_query_field(halves, lo_v, &qo, NULL, field, NULL, NULL), GEOB_OK,
                     NULL);
        CHECK(isfinite(field[hi_v]) && fabs(field[hi_v] - up) < 0.02 * up,
              "field across the cut: %.6f (bridge of the pair: %.6f)", field[hi_v], x.estimate);
        free(field);
    }
    geob_form_free(halves);
    geob_mesh_free(cut);
done:
    geob_form_free(filled);
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* The march on the filled mesh kept to a pair's ellipse gives what the whole ball gives. */
static void test_filled_ellipse(void)
{
    printf("-- a pair's march on the filled mesh, kept to its ellipse\n");
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    geob_form *filled = NULL;
    geob_query_workspace *ws = NULL;
    CHECK_STATUS(geob_form_build(plane, &fo, &filled), GEOB_OK, NULL);
    if (!filled || geob_query_workspace_create(filled, &ws))
        goto done;
    const geob_mesh *full = geob_fill_mesh(geob_form_fill(filled));
    size_t n = geob_mesh_n_verts(plane), n_full = geob_mesh_n_verts(full);
    double *dist = malloc(n * sizeof *dist);
    geob_fmm_workspace *fws = NULL;
    geob_fmm_workspace_create(plane, &fws);
    size_t n_pairs = 0, n_same = 0, pruned_settled = 0, ball_settled = 0;
    double worst = 0;
    uint64_t state = 7;
    for (int p = 0; p < 40; p++) {
        geob_id ij[2];
        for (int k = 0; k < 2; k++) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            ij[k] = (geob_id)((state >> 33) % n);
        }
        geob_fmm_distance(plane, ij[0], NULL, fws, dist, NULL, NULL);
        if (!isfinite(dist[ij[1]]) || ij[0] == ij[1])
            continue; /* a vertex inside the hole */
        double upper = dist[ij[1]] * 1.01; /* a path's length: a little over the march */
        double pruned = query_filled_pair(ws, ij[0], ij[1], upper);
        pruned_settled += ws->filled_fmm->n_settled;
        query_filled_march(ws, ij[0]);
        double ball = query_filled_dist(ws, ij[1]);
        ball_settled += ws->filled_fmm->n_settled < n_full ? ws->filled_fmm->n_settled : n_full;
        n_pairs++;
        n_same += pruned == ball;
        worst = fmax(worst, fabs(pruned - ball) / ball);
    }
    CHECK(n_pairs >= 30 && worst <= 1e-9, "%zu pairs: the ellipse's geodesic equals the ball's "
          "(%zu bit for bit, worst relative difference %.2g)", n_pairs, n_same, worst);
    CHECK(pruned_settled * 3 < ball_settled, "the ellipses settle %zu vertices, the balls %zu",
          pruned_settled, ball_settled);
    /* an upper bound below the filled geodesic (not one) still gives the geodesic */
    geob_id a = nearest_vertex(plane, -1.5, 0.1, 0), b = nearest_vertex(plane, 1.5, -0.1, 0);
    query_filled_march(ws, a);
    double ball = query_filled_dist(ws, b);
    double short_cap = query_filled_pair(ws, a, b, 0.5 * ball);
    CHECK(fabs(short_cap - ball) <= 1e-9 * ball, "too short an upper bound: the ball's %.9f "
          "(%.9f)", short_cap, ball);
    free(dist);
    geob_fmm_workspace_free(fws);
done:
    geob_query_workspace_free(ws);
    geob_form_free(filled);
    geob_mesh_free(plane);
}

int main(void)
{
    test_insertion();
    test_cover();
    test_consistency();
    test_filled_estimates();
    test_filled_ellipse();
    return check_report("test_query");
}
