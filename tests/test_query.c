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

    /* a sample inserted as if it were not one returns (nearly) to its own place */
    geob_id s = form->samples[17];
    query_march(ws, s, 0);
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
    query_march(ws, v, 0);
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
    for (int mode = 0; mode < 2; mode++) {
        geob_query_options o;
        geob_query_options_init(&o);
        o.bounds = mode ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        geob_status st = geob_query_pairs(form, pairs, n_pairs, &o, ans);
        size_t missed = 0, tighter = 0, holes = 0;
        for (size_t q = 0; q < n_pairs && st == GEOB_OK; q++) {
            double t = truth(p + 3 * ans[q].i, p + 3 * ans[q].j);
            /* the paper's estimate is not clamped into its interval; tight's is */
            bool inside = mode || (ans[q].lower <= ans[q].estimate && ans[q].estimate <= ans[q].upper);
            missed += !(ans[q].lower <= t * (1 + tol) && t * (1 - tol) <= ans[q].upper && inside);
            double eu = sqrt(pow(p[3 * ans[q].i] - p[3 * ans[q].j], 2) +
                             pow(p[3 * ans[q].i + 1] - p[3 * ans[q].j + 1], 2) +
                             pow(p[3 * ans[q].i + 2] - p[3 * ans[q].j + 2], 2));
            tighter += ans[q].lower > eu * (1 + 1e-9);
            holes += ans[q].upper > t * (1 + 0.01);
        }
        CHECK(st == GEOB_OK && missed == 0,
              "%s, %s bounds: %zu pairs, truth inside [lower, upper] (tight: the estimate too) "
              "for all (%zu missed); %zu pairs detour by > 1%%, %zu lower bounds above the chord",
              name, mode ? "paper" : "tight", n_pairs, missed, holes, tighter);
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
        same &= one.estimate == batch[p].estimate && one.lower == batch[p].lower &&
                one.upper == batch[p].upper && one.exact == batch[p].exact;
    }
    CHECK(same, "batch answers equal single answers");
    CHECK(batch[3].estimate == 0 && batch[3].upper == 0 && batch[3].exact,
          "a vertex with itself: 0, exact");
    CHECK(fabs(batch[0].upper - batch[1].upper) < 1e-6 * batch[0].upper,
          "i-j and j-i: upper %.9g and %.9g", batch[0].upper, batch[1].upper);

    /* the field: bounds looser than the pairs' or equal, and the same upper ends */
    size_t n = geob_mesh_n_verts(plane);
    double *est = malloc(n * sizeof *est), *lo = malloc(n * sizeof *lo), *hi = malloc(n * sizeof *hi);
    CHECK_STATUS(geob_query_field(form, 45, &o, est, lo, hi), GEOB_OK, NULL);
    geob_query_pair(form, 45, 700, &o, ws, &one);
    CHECK(lo[700] <= one.lower * (1 + 1e-12) && hi[700] >= one.upper * (1 - 1e-12) &&
              lo[700] <= est[700] && est[700] <= hi[700],
          "field at 700: [%.6f, %.6f] holds the pair's [%.6f, %.6f]", lo[700], hi[700], one.lower,
          one.upper);
    CHECK(est[45] == 0 && hi[45] == 0, "field at its source: 0");

    /* concurrent queries on one form, one workspace per thread */
    geob_answer par[64], seq[64];
    for (int q = 0; q < 64; q++)
        geob_query_pair(form, (geob_id)(q * 13 % n), (geob_id)(q * 29 % n), &o, ws, &seq[q]);
    int ok = 1;
#pragma omp parallel num_threads(2)
    {
        geob_query_workspace *mine = NULL;
        geob_query_workspace_create(form, &mine);
#pragma omp for
        for (int q = 0; q < 64; q++)
            geob_query_pair(form, (geob_id)(q * 13 % n), (geob_id)(q * 29 % n), &o, mine, &par[q]);
        geob_query_workspace_free(mine);
    }
    for (int q = 0; q < 64; q++)
        ok &= par[q].estimate == seq[q].estimate && par[q].lower == seq[q].lower &&
              par[q].upper == seq[q].upper;
    CHECK(ok, "64 queries on 2 threads equal the sequential ones");

    /* errors */
    CHECK_STATUS(geob_query_pair(form, 3, (geob_id)n, &o, ws, &one), GEOB_EINVAL,
                 "vertex 961 does not exist");
    const geob_id bad[] = {1, 2, 5, 5000};
    CHECK_STATUS(geob_query_pairs(form, bad, 2, &o, batch), GEOB_EINVAL, "pair 1: vertex 5000");
    o.fmm_slack = -1;
    CHECK_STATUS(geob_query_pair(form, 3, 4, &o, ws, &one), GEOB_EINVAL, "fmm_slack = -1");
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

int main(void)
{
    test_insertion();
    test_cover();
    test_consistency();
    return check_report("test_query");
}
