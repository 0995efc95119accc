/*
 * Queries: insertion (a sample returns to its own place; a vertex of a flat holed plane
 * lands where the plane says); the bounds of pairs picked near a hole (on its rim and
 * a few edges off it) against the truth of the surface without it, on a plane with a
 * square hole, a plane with a bent hole and a sphere with a cap cut off, both bound
 * modes on both geodesics, fast marching held to what it promises, and the bounds not
 * looser than docs/bounds.md says; batches equal single queries, the field,
 * concurrent queries, bad ids and mismatched workspaces.
 */
#include "check.h"
#include "shapes.h"

#include "core/vec3.h"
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
    const query_plan plan = query_plan_for(form, &qo);
    bounds_workspace *scan = &ws->scan;
    bounds_march(&plan.scan, scan, s, 0, true);
    double x[FORM_MAX_DIM];
    for (size_t r = 0; r < form->n_samples; r++) {
        ws->delta_r[r] = scan->dist[form->samples[r]];
        uint32_t m = scan->n_edges[form->samples[r]], mh = scan->n_rim[form->samples[r]];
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
    bounds_march(&plan.scan, scan, v, 0, true);
    query_insert(ws, v, scan->dist, scan->n_edges, scan->n_rim, x);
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
            double ax = form->coords[2 * r] - ca[0],
                   ay = (mirror ? -1 : 1) * (form->coords[2 * r + 1] - ca[1]);
            double bx = p[3 * form->samples[r]] - cb[0], by = p[3 * form->samples[r] + 1] - cb[1];
            sdot += ax * bx + ay * by;
            scross += ax * by - ay * bx;
        }
        double t = atan2(scross, sdot), c = cos(t), sn = sin(t), err = 0;
        for (size_t r = 0; r < m; r++) {
            double ax = form->coords[2 * r] - ca[0],
                   ay = (mirror ? -1 : 1) * (form->coords[2 * r + 1] - ca[1]);
            double qx = c * ax - sn * ay + cb[0], qy = sn * ax + c * ay + cb[1];
            err +=
                hypot(qx - p[3 * form->samples[r]], qy - p[3 * form->samples[r] + 1]) / (double)m;
        }
        if (err < best_err) {
            best_err = err;
            double ax = x[0] - ca[0], ay = (mirror ? -1 : 1) * (x[1] - ca[1]);
            landed =
                hypot(c * ax - sn * ay + cb[0] - p[3 * v], sn * ax + c * ay + cb[1] - p[3 * v + 1]);
        }
    }
    /* the form bends the plane a little around the hole (pairs whose paths hug its rim
     * carry less weight but still pull): samples sit about best_err from their places */
    CHECK(landed < 0.05 && landed < 3 * best_err + 0.01,
          "vertex (-1.1, -1.3) lands %.3f from its place in the 4 x 4 plane (samples: %.3f on "
          "average after alignment)",
          landed, best_err);
    geob_query_workspace_free(ws);
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* ---- bounds around holes ------------------------------------------------------------ */

/* Vertices picked near a hole, each set spread by farthest point sampling: on its rim
 * (where the rim term is nearly attained across the hole, and fast marching runs
 * longest), 3 edge lengths off it, and farther (where the rim term has long distances
 * to scale down). Up to PICK_ALONE rim pairs are answered alone too. */
enum { PICK_RIM = 10, PICK_NEAR = 6, PICK_FAR = 6, PICKS = PICK_RIM + PICK_NEAR + PICK_FAR };
enum { PICK_PAIRS = PICKS * (PICKS - 1) / 2, PICK_ALONE = 12 };

typedef double (*truth_fn)(const double *p, const double *q);

/* A mesh with a hole, and the truth on the surface without it. */
typedef struct holed_shape {
    const char *name;
    const geob_mesh *holed;
    const geob_mesh *complete; /* the mesh without the hole, ids as holed's: its exact
                                  geodesics are the truth; NULL: `truth` is */
    truth_fn truth;            /* the truth from two points, where complete is NULL */
    double hole[3];            /* a point in the hole: its loop has the rim vertex nearest */
    double far;                /* edge lengths off the rim of the third set */
    double square;             /* a square hole's half width: the upper bound is the path
                                  around it (square_hole_distance); 0: another hole */
    bool flat;                 /* the truth is the chord, which the lower bound must reach */
    double max_gap, mean_gap;  /* curved: the largest and the mean (truth - lower) / truth
                                  allowed on the pairs a hole detours by > 1 % */
} holed_shape;

/* `want` of the `n_cand` candidates, spread: each the farthest from those taken. */
static size_t pick_spread(const double *x, const geob_id *cand, size_t n_cand, size_t want,
                          double *nearest, geob_id *out)
{
    size_t got = 0;
    for (size_t c = 0; c < n_cand; c++)
        nearest[c] = INFINITY;
    for (size_t next = 0; got < want && got < n_cand;) {
        out[got++] = cand[next];
        const double *p = x + 3 * cand[next];
        double best = -1;
        for (size_t c = 0; c < n_cand; c++) {
            const double *q = x + 3 * cand[c];
            nearest[c] = fmin(nearest[c], hypot(hypot(p[0] - q[0], p[1] - q[1]), p[2] - q[2]));
            if (nearest[c] > best) {
                best = nearest[c];
                next = c;
            }
        }
        if (best <= 0)
            break; /* every candidate taken */
    }
    return got;
}

/* PICKS vertices around the hole of `s`: PICK_RIM on its rim loop, PICK_NEAR and
 * PICK_FAR in the bands 2.5-3.5 and far +- 0.5 mean edge lengths from it (in space,
 * from the loop's nearest vertex); fewer where a band is too thin. */
static size_t pick_near_hole(const holed_shape *s, geob_id *picks)
{
    const geob_mesh *m = s->holed;
    size_t n = geob_mesh_n_verts(m), got = 0, best_loop = 0;
    const double *x = geob_mesh_coords(m);
    double best = INFINITY;
    geob_rim_loop loop;
    for (size_t l = 0; l < geob_mesh_n_rim_loops(m); l++) {
        geob_mesh_rim_loop(m, l, &loop);
        for (size_t k = 0; k < loop.n_verts; k++) {
            const double *p = x + 3 * loop.verts[k];
            double d = hypot(hypot(p[0] - s->hole[0], p[1] - s->hole[1]), p[2] - s->hole[2]);
            if (d < best) {
                best = d;
                best_loop = l;
            }
        }
    }
    if (!isfinite(best) || geob_mesh_rim_loop(m, best_loop, &loop))
        return 0;
    geob_id *cand = malloc(n * sizeof *cand);
    double *scratch = malloc(n * sizeof *scratch), *off = malloc(n * sizeof *off);
    uint8_t *used = calloc(n, 1);
    if (!cand || !scratch || !off || !used)
        goto done;
    for (size_t f = 0; f < 3 * geob_mesh_n_faces(m); f++)
        used[geob_mesh_faces(m)[f]] = 1;
    for (size_t v = 0; v < n; v++) {
        off[v] = INFINITY;
        for (size_t k = 0; k < loop.n_verts; k++) {
            const double *p = x + 3 * v, *q = x + 3 * loop.verts[k];
            off[v] = fmin(off[v], hypot(hypot(p[0] - q[0], p[1] - q[1]), p[2] - q[2]));
        }
    }
    got = pick_spread(x, loop.verts, loop.n_verts, PICK_RIM, scratch, picks);
    double edge = geob_mesh_mean_edge_length(m);
    const double band[2][2] = {{2.5, 3.5}, {s->far - 0.5, s->far + 0.5}};
    const size_t want[2] = {PICK_NEAR, PICK_FAR};
    for (int b = 0; b < 2; b++) {
        size_t n_cand = 0;
        for (size_t v = 0; v < n; v++)
            if (used[v] && off[v] >= band[b][0] * edge && off[v] <= band[b][1] * edge)
                cand[n_cand++] = (geob_id)v;
        got += pick_spread(x, cand, n_cand, want[b], scratch, picks + got);
    }
done:
    free(cand);
    free(scratch);
    free(off);
    free(used);
    return got;
}

static double dist3(const double *p, const double *q)
{
    return hypot(hypot(p[0] - q[0], p[1] - q[1]), p[2] - q[2]);
}

static double point_segment(const double *p, const double *a, const double *b)
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, len2 = 0, t = 0;
    for (int c = 0; c < 3; c++) {
        len2 += ab[c] * ab[c];
        t += (p[c] - a[c]) * ab[c];
    }
    t = len2 > 0 ? fmax(0.0, fmin(1.0, t / len2)) : 0;
    double at[3] = {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
    return dist3(p, at);
}

/* Distance between segments a0-a1 and b0-b1, not as src/mesh/rim_table.c finds it:
 * at the lines' closest points where both lie inside the segments, else at an end of
 * one of them (the smallest of four point-segment distances). */
static double segment_gap(const double *a0, const double *a1, const double *b0, const double *b1)
{
    double best = fmin(fmin(point_segment(a0, b0, b1), point_segment(a1, b0, b1)),
                       fmin(point_segment(b0, a0, a1), point_segment(b1, a0, a1)));
    double u[3], v[3], w[3], uu = 0, uv = 0, vv = 0, uw = 0, vw = 0;
    for (int c = 0; c < 3; c++) {
        u[c] = a1[c] - a0[c];
        v[c] = b1[c] - b0[c];
        w[c] = a0[c] - b0[c];
        uu += u[c] * u[c], uv += u[c] * v[c], vv += v[c] * v[c];
        uw += u[c] * w[c], vw += v[c] * w[c];
    }
    double det = uu * vv - uv * uv;
    if (det > 1e-12 * uu * vv) {
        double s = (uv * vw - vv * uw) / det, t = (uu * vw - uv * uw) / det;
        if (s > 0 && s < 1 && t > 0 && t < 1) {
            double p[3] = {a0[0] + s * u[0], a0[1] + s * u[1], a0[2] + s * u[2]};
            double q[3] = {b0[0] + t * v[0], b0[1] + t * v[1], b0[2] + t * v[2]};
            best = fmin(best, dist3(p, q));
        }
    }
    return best;
}

/* What the test knows of a shape's picks: the truth between them, the holed mesh's
 * exact geodesics, fast marching's excess over them (to the other picks, and the
 * largest at any rim vertex), and every rim edge's lb_e from each pick for both
 * geodesics (docs/bounds.md; the allowance s of each), with the distances between rim
 * edges: enough to compute the tight lower bound here. */
typedef struct pick_facts {
    double truth[PICKS][PICKS], holed[PICKS][PICKS], fmm_long[PICKS][PICKS];
    double rim_long[PICKS];
    size_t n_rim;    /* rim edges, of every loop */
    double *lb[2];   /* exact, fmm: PICKS by n_rim */
    double *rim_gap; /* n_rim by n_rim segment distances */
} pick_facts;

static void pick_facts_free(pick_facts *pf)
{
    if (!pf)
        return;
    free(pf->lb[0]);
    free(pf->lb[1]);
    free(pf->rim_gap);
    free(pf);
}

/* lb_e(v) = max(0, ((d(v, u) + d(v, w)) / (1 + s) - |uw|) / 2) for each rim edge e = (u, w). */
static void rim_lower(const geob_mesh *m, const geob_id *ends, size_t n_rim, const double *dist,
                      double s, double *lb)
{
    const double *x = geob_mesh_coords(m);
    for (size_t e = 0; e < n_rim; e++) {
        geob_id u = ends[2 * e], w = ends[2 * e + 1];
        lb[e] = isfinite(dist[u]) && isfinite(dist[w])
                    ? fmax(0.0, ((dist[u] + dist[w]) / (1 + s) - dist3(x + 3 * u, x + 3 * w)) / 2)
                    : INFINITY;
    }
}

static pick_facts *measure_picks(const holed_shape *s, const geob_id *picks)
{
    const geob_mesh *m = s->holed;
    size_t n = geob_mesh_n_verts(m), n_rim = geob_mesh_n_rim_edges(m), got = 0;
    const double *x = geob_mesh_coords(m);
    pick_facts *pf = calloc(1, sizeof *pf);
    double *exact = malloc(PICKS * n * sizeof *exact),
           *complete = malloc(PICKS * n * sizeof *complete);
    double *fmm = malloc(n * sizeof *fmm);
    geob_id *ends = malloc(2 * n_rim * sizeof *ends);
    geob_fmm_workspace *fw = NULL;
    geob_exact_options eo;
    geob_exact_options_init(&eo);
    eo.n_threads = 2;
    geob_query_options qo;
    geob_query_options_init(&qo); /* the default fmm_slack */
    bool ok = pf && exact && complete && fmm && ends;
    if (ok) {
        pf->n_rim = n_rim;
        pf->lb[0] = malloc(PICKS * n_rim * sizeof(double));
        pf->lb[1] = malloc(PICKS * n_rim * sizeof(double));
        pf->rim_gap = malloc(n_rim * n_rim * sizeof(double));
        ok = pf->lb[0] && pf->lb[1] && pf->rim_gap && !geob_fmm_workspace_create(m, &fw) &&
             !geob_exact_distance_many(m, picks, PICKS, &eo, exact, n) &&
             (!s->complete ||
              !geob_exact_distance_many(s->complete, picks, PICKS, &eo, complete, n));
    }
    /* the rim edges, from the loops */
    geob_rim_loop loop;
    for (size_t l = 0; ok && l < geob_mesh_n_rim_loops(m); l++) {
        geob_mesh_rim_loop(m, l, &loop);
        for (size_t k = 0; k < loop.n_edges && got < n_rim; k++, got++) {
            ends[2 * got] = loop.verts[k];
            ends[2 * got + 1] = loop.verts[(k + 1) % loop.n_verts];
        }
    }
    ok = ok && got == n_rim;
    for (size_t e = 0; ok && e < n_rim; e++)
        for (size_t f = 0; f < n_rim; f++)
            pf->rim_gap[e * n_rim + f] =
                e == f ? 0
                       : segment_gap(x + 3 * ends[2 * e], x + 3 * ends[2 * e + 1],
                                     x + 3 * ends[2 * f], x + 3 * ends[2 * f + 1]);
    for (size_t a = 0; a < PICKS && ok; a++) {
        const double *dist = exact + a * n;
        ok = !geob_fmm_distance(m, picks[a], NULL, fw, fmm, NULL, NULL);
        rim_lower(m, ends, n_rim, dist, GEOB_EXACT_ROUNDING, pf->lb[0] + a * n_rim);
        rim_lower(m, ends, n_rim, fmm, qo.fmm_slack, pf->lb[1] + a * n_rim);
        pf->rim_long[a] = 0;
        for (size_t v = 0; v < n && ok; v++)
            if (m->is_rim_vertex[v] && dist[v] > 0 && isfinite(dist[v]))
                pf->rim_long[a] = fmax(pf->rim_long[a], fmm[v] / dist[v] - 1);
        for (size_t b = 0; b < PICKS && ok; b++) {
            double d = dist[picks[b]];
            pf->holed[a][b] = d;
            pf->fmm_long[a][b] = d > 0 ? fmm[picks[b]] / d - 1 : 0;
            pf->truth[a][b] = s->complete ? complete[a * n + picks[b]]
                                          : s->truth(x + 3 * picks[a], x + 3 * picks[b]);
        }
    }
    geob_fmm_workspace_free(fw);
    free(exact);
    free(complete);
    free(fmm);
    free(ends);
    if (!ok) {
        pick_facts_free(pf);
        return NULL;
    }
    return pf;
}

/* The tight lower bound of docs/bounds.md from the test's own rim term:
 * max(|p_i - p_j|, min(delta_ij / (1 + s), R_ij)), at most the upper bound. */
static double tight_lower(const pick_facts *pf, int geodesics, size_t a, size_t b,
                          const geob_answer *ans, double chord, double s)
{
    size_t n_rim = pf->n_rim;
    const double *lb_i = pf->lb[geodesics] + a * n_rim, *lb_j = pf->lb[geodesics] + b * n_rim;
    double rim = INFINITY;
    for (size_t e = 0; e < n_rim; e++)
        for (size_t f = 0; f < n_rim; f++)
            rim = fmin(rim, lb_i[e] + pf->rim_gap[e * n_rim + f] + lb_j[f]);
    double held = fmin(fmin(ans->fmm_distance, ans->holed_geodesic) / (1 + s), rim);
    return fmin(fmax(chord, isfinite(held) ? held : chord), ans->upper);
}

/* Whether `truth` lies in [lower, upper] up to `tol` relative. */
static bool holds(double truth, double lower, double upper, double tol)
{
    return lower <= truth * (1 + tol) && truth <= upper * (1 + tol);
}

/* What one mode's answers showed. */
typedef struct cover_tally {
    size_t pairs, missed, above, differ;  /* pairs checked; answers outside [lower, upper],
                                            below the truth; pairs alone unlike the batch */
    size_t guessed, wrong_guess;          /* paper: pairs its rule took for exact */
    size_t unpromised, unpromised_missed; /* fmm: pairs past fmm_slack, not promised */
    size_t rim_pairs, rim_missed, rim_unpromised;
    double rim_long;    /* fmm: the largest excess from a rim pair's ends */
    double formula_off; /* tight: the largest relative difference from
                                            the lower bound computed here */
    size_t detoured, below_chord, off_square;
    double worst_square, worst_gap, sum_gap;
} cover_tally;

/* `ans` for the pair of picks a, b: tallied into *c (the gaps to the truth from the
 * batch's answers only, each pair once). */
static void tally_answer(const holed_shape *s, const pick_facts *pf, const geob_query_options *o,
                         size_t a, size_t b, const geob_answer *ans, bool in_batch, cover_tally *c)
{
    const double tol = GEOB_EXACT_ROUNDING, t = pf->truth[a][b];
    bool paper = o->bounds == GEOB_BOUNDS_PAPER, use_fmm = o->geodesics == GEOB_GEODESICS_FMM;
    bool rim_pair = a < PICK_RIM && b < PICK_RIM;
    /* the condition of fast marching's promise: at most fmm_slack long from both ends
     * at every rim vertex, and to the other end */
    double too_long = fmax(fmax(pf->rim_long[a], pf->rim_long[b]), pf->fmm_long[a][b]);
    bool promised = !use_fmm || paper || too_long <= o->fmm_slack;
    c->above += t > ans->upper * (1 + tol); /* every mode, whatever the geodesics */
    /* the paper's estimate is not clamped into its interval; tight's is */
    bool held = holds(t, ans->lower, ans->upper, tol) &&
                (paper || (ans->lower <= ans->estimate && ans->estimate <= ans->upper));
    if (paper && ans->exact) {
        c->guessed++; /* the paper's rule, a heuristic */
        c->wrong_guess += !held;
    } else if (!promised) {
        c->unpromised++;
        c->unpromised_missed += !held;
        c->rim_unpromised += rim_pair;
    } else {
        c->pairs++;
        c->missed += !held;
        c->rim_pairs += rim_pair;
        c->rim_missed += !held && rim_pair;
    }
    if (use_fmm && rim_pair)
        c->rim_long = fmax(c->rim_long, too_long);
    if (paper)
        return;
    const double *x = geob_mesh_coords(s->holed);
    const double *p = x + 3 * ans->i, *q = x + 3 * ans->j;
    double want = tight_lower(pf, use_fmm, a, b, ans, dist3(p, q),
                              use_fmm ? o->fmm_slack : GEOB_EXACT_ROUNDING);
    c->formula_off = fmax(c->formula_off, fabs(ans->lower - want) / want);
    if (use_fmm)
        return;
    /* not loose, on exact geodesics */
    if (s->flat)
        c->below_chord += ans->lower < t * (1 - tol);
    if (s->square > 0) {
        double around = square_hole_distance(p, q, s->square);
        /* the upper bound is the path's length rounded up by GEOB_EXACT_ROUNDING */
        double off = fabs(ans->upper - around) / around;
        c->worst_square = fmax(c->worst_square, off);
        c->off_square += off > 2 * tol;
    }
    if (in_batch && pf->holed[a][b] > t * 1.01) {
        c->detoured++;
        c->worst_gap = fmax(c->worst_gap, (t - ans->lower) / t);
        c->sum_gap += (t - ans->lower) / t;
    }
}

/*
 * Every pair of the vertices picked near the hole of `s`, in both bound modes on both
 * geodesics, against the truth on the complete surface, in one batch
 * (geob_query_pairs); and alone (geob_query_pair) in tight mode for the PICK_ALONE rim
 * pairs a hole lengthens most, whose path across the hole is nearly straight (the two
 * calls compute the rim term in two ways). Checked:
 * - the truth in [lower, upper] (tight: the estimate too), up to GEOB_EXACT_ROUNDING;
 *   the pairs the paper's rule takes for exact are counted apart (a heuristic);
 * - with fast marching, what docs/bounds.md promises: the upper bound always; the lower
 *   bound where fast marching ran at most fmm_slack long from both ends, to the other
 *   end and at every rim vertex (against exact geodesics on the holed mesh); the pairs
 *   past that are counted and shown, not failed;
 * - rim vertex pairs on their own, where fast marching runs longest (docs/bounds.md);
 * - tight: the lower bound is the formula of docs/bounds.md, computed here from the
 *   holed mesh's geodesics (to the float rounding of segdist), so neither looser nor
 *   tighter; and on exact geodesics, against the truth: flat, at the chord (the
 *   truth); curved, within the gap measured on the pairs a hole detours; a square
 *   hole's upper bound at the path around it.
 */
static void check_holed_shape(const holed_shape *s)
{
    printf("-- bounds around holes: %s\n", s->name);
    const geob_mesh *m = s->holed;
    geob_id picks[PICKS];
    size_t n_picks = m ? pick_near_hole(s, picks) : 0;
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0; /* the bounds never depend on the embedding (test_filled_estimates) */
    fo.n_threads = 2;
    geob_form *form = NULL;
    if (m && geob_form_build(m, &fo, &form))
        printf("     form: %s\n", geob_errmsg());
    CHECK(m && form && n_picks == PICKS,
          "%s: mesh and form built, %zu of %d vertices picked "
          "near the hole (on its rim, 3 and %g edge lengths off it)",
          s->name, n_picks, PICKS, s->far);
    pick_facts *pf = form && n_picks == PICKS ? measure_picks(s, picks) : NULL;
    geob_id pairs[2 * PICK_PAIRS];
    size_t at[PICK_PAIRS][2], alone_of[PICK_ALONE], n_alone = 0;
    geob_answer batch[PICK_PAIRS], alone[PICK_ALONE];
    geob_query_workspace *qw = NULL;
    bool ready = pf && !geob_query_workspace_create(form, &qw);
    size_t k = 0, n_detoured = 0;
    for (size_t a = 0; a < PICKS && pf; a++)
        for (size_t b = a + 1; b < PICKS; b++, k++) {
            pairs[2 * k] = picks[a];
            pairs[2 * k + 1] = picks[b];
            at[k][0] = a;
            at[k][1] = b;
            n_detoured += pf->holed[a][b] > pf->truth[a][b] * 1.01;
        }
    CHECK(ready,
          "%s: the truth, and the holed mesh's exact and fast-marching geodesics from "
          "every pick (the hole detours %zu of the %d pairs by > 1 %%)",
          s->name, n_detoured, PICK_PAIRS);
    if (!ready)
        goto done;
    /* alone: the rim pairs a hole lengthens most */
    for (; n_alone < PICK_ALONE; n_alone++) {
        double most = 1.01;
        size_t best = PICK_PAIRS;
        for (k = 0; k < PICK_PAIRS; k++) {
            size_t a = at[k][0], b = at[k][1];
            double ratio = pf->holed[a][b] / pf->truth[a][b];
            bool taken = false;
            for (size_t q = 0; q < n_alone; q++)
                taken |= alone_of[q] == k;
            if (b < PICK_RIM && ratio > most && !taken) {
                most = ratio;
                best = k;
            }
        }
        if (best == PICK_PAIRS)
            break;
        alone_of[n_alone] = best;
    }

    for (int run = 0; run < 4; run++) {
        bool paper = run & 1, use_fmm = run >= 2;
        geob_query_options o;
        geob_query_options_init(&o);
        o.bounds = paper ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        o.geodesics = use_fmm ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        const char *mode = paper ? (use_fmm ? "paper, fmm" : "paper, exact")
                                 : (use_fmm ? "tight, fmm" : "tight, exact");
        size_t by_itself = paper ? 0 : n_alone;
        bool answered = geob_query_pairs(form, pairs, PICK_PAIRS, &o, batch) == GEOB_OK;
        for (size_t q = 0; q < by_itself && answered; q++)
            answered = geob_query_pair(form, pairs[2 * alone_of[q]], pairs[2 * alone_of[q] + 1], &o,
                                       qw, &alone[q]) == GEOB_OK;
        CHECK(answered, "%s, %s: %d pairs answered in a batch, %zu of them alone too", s->name,
              mode, PICK_PAIRS, by_itself);
        if (!answered)
            continue;
        cover_tally c = {0};
        for (k = 0; k < PICK_PAIRS; k++)
            tally_answer(s, pf, &o, at[k][0], at[k][1], &batch[k], true, &c);
        size_t differ = 0;
        for (size_t q = 0; q < by_itself; q++) {
            const geob_answer *one = &alone[q], *many = &batch[alone_of[q]];
            tally_answer(s, pf, &o, at[alone_of[q]][0], at[alone_of[q]][1], one, false, &c);
            differ +=
                one->lower != many->lower || one->upper != many->upper || one->exact != many->exact;
        }
        CHECK(c.missed == 0 && c.above == 0 && differ == 0,
              "%s, %s: %zu answers%s, truth in [lower, upper]%s for all (%zu missed; upper "
              "below the truth in %zu of all answers; %zu pairs alone unlike the batch)",
              s->name, mode, c.pairs, use_fmm && !paper ? " within fmm's promise" : "",
              paper ? "" : " with the estimate", c.missed, c.above, differ);
        if (paper) {
            printf("     the paper's rule (a heuristic) took %zu pairs for exact, %zu of them "
                   "wrongly\n",
                   c.guessed, c.wrong_guess);
            continue;
        }
        CHECK(c.rim_missed == 0,
              "%s, %s: the %zu answers for rim vertex pairs%s hold the "
              "truth (%zu missed)",
              s->name, mode, c.rim_pairs, use_fmm ? " within fmm's promise" : ", unconditionally,",
              c.rim_missed);
        if (use_fmm)
            printf("     fast marching ran up to %.2f %% long from the rim pairs' ends (fmm_slack "
                   "%.0f %%); %zu answers past the slack (%zu for rim pairs) are not promised, "
                   "%zu of them missed\n",
                   100 * c.rim_long, 100 * o.fmm_slack, c.unpromised, c.rim_unpromised,
                   c.unpromised_missed);
        /* segdist is rounded down to float in the library (6e-8 relative) */
        CHECK(c.formula_off <= 1e-6,
              "%s, %s: every lower bound is docs/bounds.md's, as "
              "computed here from the rim's %zu edges (%.1e relative at most, want <= 1e-6)",
              s->name, mode, pf->n_rim, c.formula_off);
        if (use_fmm)
            continue;
        if (s->flat)
            CHECK(c.below_chord == 0,
                  "%s, tight, exact: the lower bound at the truth (the "
                  "chord) for every pair, up to rounding (%zu below)",
                  s->name, c.below_chord);
        if (s->square > 0)
            CHECK(c.off_square == 0,
                  "%s, tight, exact: the upper bound is the path around the "
                  "square for every pair (worst %.1e relative; %zu past %.0e)",
                  s->name, c.worst_square, c.off_square, 2 * GEOB_EXACT_ROUNDING);
        if (!s->flat) {
            double mean = c.detoured ? c.sum_gap / (double)c.detoured : NAN;
            CHECK(c.detoured >= 20 && c.worst_gap <= s->max_gap && mean <= s->mean_gap,
                  "%s, tight, exact: on the %zu answers a hole detours by > 1 %%, the lower "
                  "bound %.2f %% below the truth at worst (at most %.2f %%), %.2f %% on average "
                  "(at most %.2f %%)",
                  s->name, c.detoured, 100 * c.worst_gap, 100 * s->max_gap, 100 * mean,
                  100 * s->mean_gap);
        }
    }
done:
    geob_query_workspace_free(qw);
    pick_facts_free(pf);
    geob_form_free(form);
}

static double plane_truth(const double *p, const double *q)
{
    return hypot(p[0] - q[0], p[1] - q[1]); /* the plane without the hole */
}

/* An icosphere without the faces within `cap` radians of the north pole (every vertex
 * kept, so ids agree with the complete sphere). */
static geob_mesh *capped_sphere(const geob_mesh *s, double cap)
{
    size_t nv = geob_mesh_n_verts(s), nf = geob_mesh_n_faces(s), kept = 0;
    const double *x = geob_mesh_coords(s);
    geob_id *faces = malloc(3 * nf * sizeof *faces);
    geob_mesh *holed = NULL;
    if (!faces)
        return NULL;
    for (size_t f = 0; f < nf; f++) {
        const geob_id *t = geob_mesh_faces(s) + 3 * f;
        double cz = (x[3 * t[0] + 2] + x[3 * t[1] + 2] + x[3 * t[2] + 2]) / 3;
        if (cz > cos(cap))
            continue;
        memcpy(faces + 3 * kept++, t, 3 * sizeof *t);
    }
    geob_mesh_create(nv, x, kept, faces, NULL, &holed);
    free(faces);
    return holed;
}

static void test_cover(void)
{
    /* a square hole in a plane: the truth is the straight line, the upper bound the
     * path around the square (both analytic) */
    geob_mesh *plane = shape_holed_plane(40, 2.0, 0.5);
    check_holed_shape(&(holed_shape){.name = "plane with a square hole",
                                     .holed = plane,
                                     .truth = plane_truth,
                                     .hole = {0, 0, 0},
                                     .far = 8,
                                     .square = 0.5,
                                     .flat = true});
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
    CHECK(bent && geob_mesh_n_rim_loops(bent) == 2,
          "the bent hole is one rim loop beside the "
          "grid's border (%zu loops)",
          bent ? geob_mesh_n_rim_loops(bent) : 0);
    check_holed_shape(&(holed_shape){.name = "plane with a bent hole of three discs",
                                     .holed = bent,
                                     .truth = plane_truth,
                                     .hole = {2.0, 2.1, 0},
                                     .far = 6,
                                     .flat = true});
    geob_mesh_free(bent);
    geob_mesh_free(grid);
    free(inside);

    /* a cap cut off a sphere: the truth is the exact geodesic of the complete icosphere
     * (exact geodesics agree with an independent solver to 1.5e-14 on complete meshes;
     * the great circles differ from them by up to 0.3 %, which would hide a bound 0.3 %
     * off). The rim term falls short of the truth by the chord across the cap and by
     * up to half an edge at each end: measured 10.06 % at worst, 5.80 % on average;
     * the limits are a little wider (a rim term from distances 2 % shorter gave 10.71 %
     * and 6.03 %) */
    geob_mesh *sphere = shape_icosphere(4, 1.0);
    geob_mesh *capped = sphere ? capped_sphere(sphere, 0.6) : NULL;
    check_holed_shape(&(holed_shape){.name = "sphere without a 0.6 rad polar cap",
                                     .holed = capped,
                                     .complete = sphere,
                                     .hole = {0, 0, 1},
                                     .far = 8,
                                     .max_gap = 0.103,
                                     .mean_gap = 0.059});
    geob_mesh_free(capped);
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
                one.lower == batch[p].lower && one.upper == batch[p].upper &&
                one.exact == batch[p].exact;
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
            agree = geob_query_pair(form, pairs[2 * p], pairs[2 * p + 1], &m, ws, &one) == GEOB_OK;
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
    double *est = malloc(n * sizeof *est), *lo = malloc(n * sizeof *lo),
           *hi = malloc(n * sizeof *hi);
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

/* Estimates from the filled scan: inside the bounds the form has without them, and
 * near the truth across a filled hole; across two components the filled mesh where a
 * patch joins them, else the bridge; exact pairs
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

    geob_id a = shape_nearest_vertex(plane, -1.5, 0.1, 0),
            b = shape_nearest_vertex(plane, 1.5, -0.1, 0);
    /* c and d: far from the hole and from the outer border, close to each other */
    geob_id c = shape_nearest_vertex(plane, -1.3, 1.0, 0),
            d = shape_nearest_vertex(plane, -1.0, 1.3, 0);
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
    CHECK(x.lower <= across && across <= x.upper, "the interval [%.6f, %.6f] holds %.6f", x.lower,
          x.upper, across);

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
              many[0].upper == x.upper && many[0].source == x.source &&
              many[1].estimate == z.estimate,
          "pairs: the same answers as one pair at a time (%.6f, %.6f)", many[0].estimate,
          many[1].estimate);
    CHECK(fabs(many[2].estimate - x.estimate) <= 1e-6 * x.estimate, "b to a: %.9f, a to b: %.9f",
          many[2].estimate, x.estimate);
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
        CHECK(bad == 0,
              "field from a, %s geodesics: the straight line inside [lower, upper] at "
              "all %zu vertices (%zu missed; %zu lower bounds at the line)",
              g ? "fmm" : "exact", n_in, bad, above_chord);
    }
    qo.geodesics = GEOB_GEODESICS_EXACT;
    free(hi);
    free(est);
    free(lo);

    /* fill = 0 with no embedding would hold nothing to estimate from */
    fo.fill = 0;
    geob_form *none = NULL;
    CHECK_STATUS(geob_form_build(plane, &fo, &none), GEOB_EINVAL, "nothing to estimate from");

    /* a cylinder cut in two: a narrow cut (0.3 of the radius) is one missing band, which
     * the fill closes with a tube joining the halves, so estimates across it come from
     * the filled mesh; across a wide one (1.5) each rim is capped and the bridge
     * crosses the gap */
    const double gaps[2] = {0.3, 1.5};
    for (int g = 0; g < 2; g++) {
        geob_mesh *cut = cut_cylinder(gaps[g]);
        geob_form *halves = NULL;
        fo.fill = 1;
        CHECK_STATUS(geob_form_build(cut, &fo, &halves), GEOB_OK, NULL);
        if (!halves) {
            geob_mesh_free(cut);
            continue;
        }
        geob_answer_source want = g ? GEOB_SOURCE_BRIDGE : GEOB_SOURCE_FILLED;
        geob_id lo_v = shape_nearest_vertex(cut, 1, 0, 1.0);
        geob_id hi_v = shape_nearest_vertex(cut, 1, 0, 3.0 + gaps[g]);
        const double *q = geob_mesh_coords(cut);
        /* on the complete cylinder, the two lie on one line along its axis */
        double up = q[3 * hi_v + 2] - q[3 * lo_v + 2];
        CHECK_STATUS(geob_query_pair(halves, lo_v, hi_v, &qo, NULL, &x), GEOB_OK, NULL);
        CHECK(x.source == want && isinf(x.upper) && x.estimate >= x.lower &&
                  fabs(x.estimate - up) < (g ? 1e-9 : 5e-3) * up,
              "across a cut of %.1f: estimate %.6f from the %s (straight up: %.6f), interval "
              "[%.6f, %g]",
              gaps[g], x.estimate, geob_answer_source_name(x.source), up, x.lower, x.upper);
        CHECK_STATUS(geob_query_pairs(halves, (geob_id[]){lo_v, hi_v}, 1, &qo, &y), GEOB_OK, NULL);
        CHECK(y.estimate == x.estimate && y.source == want, "pairs: the same %s (%.6f)",
              geob_answer_source_name(want), y.estimate);
        size_t m = geob_mesh_n_verts(cut);
        double *field = malloc(m * sizeof *field);
        CHECK_STATUS(geob_query_field(halves, lo_v, &qo, NULL, field, NULL, NULL), GEOB_OK, NULL);
        CHECK(isfinite(field[hi_v]) && fabs(field[hi_v] - up) < 0.02 * up,
              "field across the cut: %.6f (the pair's: %.6f)", field[hi_v], x.estimate);
        free(field);
        geob_form_free(halves);
        geob_mesh_free(cut);
    }
done:
    geob_form_free(filled);
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* The march on the filled mesh kept to a pair's ellipse gives what the whole ball gives;
 * so does the exact run kept to the ball of the pair's upper bound. */
static void test_filled_ellipse(void)
{
    printf("-- a pair's march on the filled mesh, kept to its ellipse\n");
    geob_query_options fmm, exact;
    geob_query_options_init(&fmm);
    geob_query_options_init(&exact);
    fmm.geodesics = GEOB_GEODESICS_FMM;
    exact.geodesics = GEOB_GEODESICS_EXACT;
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
    size_t n_pairs = 0, n_same = 0, pruned_settled = 0, ball_settled = 0, exact_same = 0;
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
            continue;                      /* a vertex inside the hole */
        double upper = dist[ij[1]] * 1.01; /* a path's length: a little over the march */
        double pruned, in_ball;
        query_filled_pair(ws, &fmm, ij[0], ij[1], upper, &pruned);
        pruned_settled += ws->filled_fmm->n_settled;
        query_filled_march(ws, &fmm, ij[0]);
        double ball = query_filled_dist(ws, ij[1]);
        ball_settled += ws->filled_fmm->n_settled < n_full ? ws->filled_fmm->n_settled : n_full;
        n_pairs++;
        n_same += pruned == ball;
        worst = fmax(worst, fabs(pruned - ball) / ball);
        /* exact: the run to the ball of radius upper, and the whole mesh's */
        query_filled_pair(ws, &exact, ij[0], ij[1], upper, &in_ball);
        query_filled_march(ws, &exact, ij[0]);
        exact_same += in_ball == query_filled_dist(ws, ij[1]);
    }
    CHECK(exact_same == n_pairs,
          "exact: %zu of %zu pairs' runs kept to the ball of their upper "
          "bound give the whole run's geodesic bit for bit",
          exact_same, n_pairs);
    CHECK(n_pairs >= 30 && worst <= 1e-9,
          "%zu pairs: the ellipse's geodesic equals the ball's "
          "(%zu bit for bit, worst relative difference %.2g)",
          n_pairs, n_same, worst);
    CHECK(pruned_settled * 3 < ball_settled, "the ellipses settle %zu vertices, the balls %zu",
          pruned_settled, ball_settled);
    /* an upper bound below the filled geodesic (not one) still gives the geodesic */
    geob_id a = shape_nearest_vertex(plane, -1.5, 0.1, 0),
            b = shape_nearest_vertex(plane, 1.5, -0.1, 0);
    for (int g = 0; g < 2; g++) {
        const geob_query_options *o = g ? &exact : &fmm;
        query_filled_march(ws, o, a);
        double ball = query_filled_dist(ws, b), short_cap;
        query_filled_pair(ws, o, a, b, 0.5 * ball, &short_cap);
        CHECK(fabs(short_cap - ball) <= 1e-9 * ball,
              "%s: too short an upper bound: the ball's "
              "%.9f (%.9f)",
              g ? "exact" : "fmm", short_cap, ball);
    }
    free(dist);
    geob_fmm_workspace_free(fws);
done:
    geob_query_workspace_free(ws);
    geob_form_free(filled);
    geob_mesh_free(plane);
}

/* geob_answer_certified: which intervals are guaranteed. A plane (a manifold) with
 * samples=0: tight bounds with exact geodesics yes, with fast marching no; paper bounds
 * yes off the exact flag, no on it. The same sheet with a fin on one edge (read with
 * allow_nonmanifold): never. */
static void test_certified(void)
{
    printf("-- which answers are certified\n");
    geob_mesh *plane = shape_grid(6, 6, 1.0, 1.0, 0.0, 0, 1);
    geob_form *form = plane ? build(plane, 0, 3) : NULL;
    CHECK(form != NULL, "a form on a 6 x 6 plane");
    if (form) {
        geob_query_options o;
        geob_query_options_init(&o);
        geob_answer a;
        CHECK_STATUS(geob_query_pair(form, 0, 35, &o, NULL, &a), GEOB_OK, NULL);
        CHECK(geob_answer_certified(form, &o, &a) == 1 &&
                  geob_answer_certified(form, NULL, &a) == 1,
              "tight bounds, exact geodesics: certified");
        o.geodesics = GEOB_GEODESICS_FMM;
        CHECK_STATUS(geob_query_pair(form, 0, 35, &o, NULL, &a), GEOB_OK, NULL);
        CHECK(geob_answer_certified(form, &o, &a) == 0,
              "tight bounds, fast marching: not certified");
        o.geodesics = GEOB_GEODESICS_EXACT;
        o.bounds = GEOB_BOUNDS_PAPER;
        a.exact = 0;
        CHECK(geob_answer_certified(form, &o, &a) == 1,
              "paper bounds off the exact flag: certified");
        a.exact = 1;
        CHECK(geob_answer_certified(form, &o, &a) == 0,
              "paper bounds on the exact flag: not certified");
        CHECK(geob_answer_certified(NULL, &o, &a) == 0 &&
                  geob_answer_certified(form, &o, NULL) == 0,
              "NULL arguments: 0");
        o.bounds = 7;
        CHECK(geob_answer_certified(form, &o, &a) == 0, "invalid options: 0");
    }
    geob_form_free(form);
    /* a fin: a third face on an inner edge of the plane */
    size_t nv = geob_mesh_n_verts(plane), nf = geob_mesh_n_faces(plane);
    double *xyz = malloc(3 * (nv + 1) * sizeof *xyz);
    geob_id *faces = malloc(3 * (nf + 1) * sizeof *faces);
    geob_mesh *finned = NULL;
    if (plane && xyz && faces) {
        memcpy(xyz, geob_mesh_coords(plane), 3 * nv * sizeof *xyz);
        memcpy(faces, geob_mesh_faces(plane), 3 * nf * sizeof *faces);
        geob_id a = 0, b = 0; /* an inner edge: on two faces */
        for (size_t f = 0; f < nf && a == b; f++)
            for (int k = 0; k < 3 && a == b; k++) {
                geob_id u = faces[3 * f + (size_t)k], w = faces[3 * f + (size_t)(k + 1) % 3];
                size_t on = 0;
                for (size_t g = 0; g < nf; g++) {
                    const geob_id *t = faces + 3 * g;
                    on += (t[0] == u || t[1] == u || t[2] == u) &&
                          (t[0] == w || t[1] == w || t[2] == w);
                }
                if (on == 2) {
                    a = u;
                    b = w;
                }
            }
        for (int k = 0; k < 3; k++)
            xyz[3 * nv + (size_t)k] = 0.5 * (xyz[3 * a + (size_t)k] + xyz[3 * b + (size_t)k]);
        xyz[3 * nv + 2] = 0.3;
        geob_id fin[3] = {a, b, (geob_id)nv};
        memcpy(faces + 3 * nf, fin, sizeof fin);
        geob_mesh_options mo;
        geob_mesh_options_init(&mo);
        mo.allow_nonmanifold = 1;
        CHECK_STATUS(geob_mesh_create(nv + 1, xyz, nf + 1, faces, &mo, &finned), GEOB_OK, NULL);
    }
    form = finned ? build(finned, 0, 3) : NULL;
    CHECK(form != NULL && geob_mesh_n_nonmanifold_edges(finned) == 1,
          "a form on the plane with a fin");
    if (form) {
        geob_answer a;
        CHECK_STATUS(geob_query_pair(form, 0, 35, NULL, NULL, &a), GEOB_OK, NULL);
        CHECK(geob_answer_certified(form, NULL, &a) == 0,
              "a non-manifold mesh: not certified (lower %g, upper %g)", a.lower, a.upper);
    }
    geob_form_free(form);
    geob_mesh_free(finned);
    geob_mesh_free(plane);
    free(xyz);
    free(faces);
}

/* Whether two answers are one, bit for bit, but for which vertex is first. */
/* Whether two answers carry the same facts of the scan, bit for bit: the interval, the
 * path, the marching value, the counts and the exact flag. */
static bool same_scan_facts(const geob_answer *x, const geob_answer *y)
{
    return !memcmp(&x->lower, &y->lower, sizeof(double)) &&
           !memcmp(&x->upper, &y->upper, sizeof(double)) &&
           !memcmp(&x->holed_geodesic, &y->holed_geodesic, sizeof(double)) &&
           !memcmp(&x->fmm_distance, &y->fmm_distance, sizeof(double)) &&
           x->n_edges == y->n_edges && x->n_rim == y->n_rim && x->exact == y->exact;
}

/* Every ordered pair (v[a], v[b]), a != b, into pairs: how many, n (n - 1). */
static size_t ordered_pairs(const geob_id *v, size_t n, geob_id *pairs)
{
    size_t n_pairs = 0;
    for (size_t a = 0; a < n; a++)
        for (size_t b = 0; b < n; b++)
            if (a != b) {
                pairs[2 * n_pairs] = v[a];
                pairs[2 * n_pairs++ + 1] = v[b];
            }
    return n_pairs;
}

static bool same_answer(const geob_answer *x, const geob_answer *y)
{
    return x->i == y->j && x->j == y->i && !memcmp(&x->estimate, &y->estimate, sizeof(double)) &&
           same_scan_facts(x, y) && x->source == y->source;
}

/* (i, j) and (j, i) give one answer in every mode, alone and in batches, so that the
 * matrices of pairwise distances are symmetric: the estimate's marches start from one
 * vertex, and from the other they differ by rounding (fast marching: up to 4.6 %). */
static void test_symmetric(void)
{
    printf("-- (i, j) and (j, i): one answer\n");
    geob_mesh *plane = shape_holed_plane(30, 2.0, 0.5);
    geob_form *form = build(plane, 60, 2);
    if (!form)
        goto done;
    const double picks[][2] = {{-1.5, 0.1}, {1.5, -0.1}, {0.0, 1.2}, {-0.3, -1.4}, {1.1, 1.1}};
    enum { N = sizeof picks / sizeof *picks };
    geob_id v[N];
    for (size_t k = 0; k < N; k++)
        v[k] = shape_nearest_vertex(plane, picks[k][0], picks[k][1], 0);
    geob_id pairs[2 * N * (N - 1)];
    size_t n_pairs = ordered_pairs(v, N, pairs);
    static const struct {
        geob_bounds bounds;
        geob_estimate estimate;
        geob_geodesics geodesics;
    } modes[] = {{GEOB_BOUNDS_TIGHT, GEOB_ESTIMATE_FILLED, GEOB_GEODESICS_EXACT},
                 {GEOB_BOUNDS_TIGHT, GEOB_ESTIMATE_FILLED, GEOB_GEODESICS_FMM},
                 {GEOB_BOUNDS_TIGHT, GEOB_ESTIMATE_FORM, GEOB_GEODESICS_EXACT},
                 {GEOB_BOUNDS_TIGHT, GEOB_ESTIMATE_FORM, GEOB_GEODESICS_FMM},
                 {GEOB_BOUNDS_PAPER, GEOB_ESTIMATE_FORM, GEOB_GEODESICS_FMM},
                 {GEOB_BOUNDS_PAPER, GEOB_ESTIMATE_FILLED, GEOB_GEODESICS_EXACT}};
    for (size_t m = 0; m < sizeof modes / sizeof *modes; m++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.bounds = modes[m].bounds;
        qo.estimate = modes[m].estimate;
        qo.geodesics = modes[m].geodesics;
        geob_answer batch[2 * N * (N - 1)];
        CHECK_STATUS(geob_query_pairs(form, pairs, n_pairs, &qo, batch), GEOB_OK, NULL);
        size_t n_alone = 0, n_batch = 0, n_both = 0;
        for (size_t p = 0; p < n_pairs; p++) {
            size_t q = 0; /* the pair the other way */
            while (pairs[2 * q] != pairs[2 * p + 1] || pairs[2 * q + 1] != pairs[2 * p])
                q++;
            geob_answer x, y;
            if (geob_query_pair(form, pairs[2 * p], pairs[2 * p + 1], &qo, NULL, &x) ||
                geob_query_pair(form, pairs[2 * q], pairs[2 * q + 1], &qo, NULL, &y))
                continue;
            n_alone += same_answer(&x, &y);
            n_batch += same_answer(&batch[p], &batch[q]);
            n_both += same_answer(&x, &batch[q]);
        }
        CHECK(n_alone == n_pairs && n_batch == n_pairs,
              "mode %zu (%s bounds, %s estimate, %s geodesics): %zu of %zu pairs alone and "
              "%zu in a batch equal to the pair the other way, bit for bit",
              m, modes[m].bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper",
              modes[m].estimate == GEOB_ESTIMATE_FILLED ? "filled" : "form",
              modes[m].geodesics == GEOB_GEODESICS_EXACT ? "exact" : "fmm", n_alone, n_pairs,
              n_batch);
        /* exact pairs alone stop their runs early (bounds.c, exact_pair), a batch's run
         * whole: the same answers all the same */
        CHECK(n_both == n_pairs, "mode %zu: %zu of %zu pairs alone as in the batch, bit for bit", m,
              n_both, n_pairs);
    }
done:
    geob_form_free(form);
    geob_mesh_free(plane);
}

/* A pair alone on exact geodesics stops its runs once nothing beyond can change its
 * answer (bounds.c, exact_pair); a batch runs every vertex whole. On a coarse jittered
 * sheet with holes of long rim edges, where a run stopped an edge short changes the
 * rim term, both give every pair's interval bit for bit. */
static void test_exact_pair_stops_early(void)
{
    printf("-- exact pairs alone stop early, with the whole runs' answers\n");
    geob_scan_bounds *sb = NULL;
    geob_form *form = NULL;
    geob_mesh *sheet = NULL, *grid = shape_grid(14, 14, 3.0, 3.0, 0.3, 1, 17);
    if (!grid)
        goto done;
    size_t n = geob_mesh_n_verts(grid);
    const double *xyz = geob_mesh_coords(grid);
    const double holes[][3] = {{0.9, 0.9, 0.45}, {2.1, 1.6, 0.35}, {1.2, 2.3, 0.3}};
    uint8_t *inside = calloc(n, 1);
    for (size_t v = 0; inside && v < n; v++)
        for (size_t h = 0; h < sizeof holes / sizeof *holes; h++)
            inside[v] |=
                hypot(xyz[3 * v] - holes[h][0], xyz[3 * v + 1] - holes[h][1]) < holes[h][2];
    sheet = inside ? shape_punch(grid, inside, NULL) : NULL;
    geob_query_options qo;
    geob_query_options_init(&qo); /* tight bounds on exact geodesics */
    if (!sheet || !(form = build(sheet, 0, 2)) || geob_scan_bounds_create(sheet, &qo, &sb)) {
        printf("FAIL the holed sheet, its form or its bounds\n");
        free(inside);
        goto done;
    }
    enum { N = 24 };
    geob_id v[N], pairs[2 * N * (N - 1)];
    uint64_t state = 5;
    for (size_t k = 0; k < N; k++)
        do
            v[k] = (geob_id)(shape_random(&state) * (double)n) % (geob_id)n;
        while (inside[v[k]]);
    free(inside);
    size_t n_pairs = ordered_pairs(v, N, pairs);
    static geob_answer batch[N * (N - 1)];
    CHECK_STATUS(geob_query_pairs(form, pairs, n_pairs, &qo, batch), GEOB_OK, NULL);
    size_t n_same = 0, n_detour = 0;
    for (size_t p = 0; p < n_pairs; p++) {
        geob_answer x;
        if (geob_scan_bounds_pair(sb, pairs[2 * p], pairs[2 * p + 1], &x))
            continue;
        n_same += same_scan_facts(&x, &batch[p]);
        n_detour += !x.exact;
    }
    CHECK(n_same == n_pairs && n_detour >= n_pairs / 10,
          "%zu of %zu pairs alone with the batch's interval bit for bit; %zu not exact "
          "(the rim term below the path)",
          n_same, n_pairs, n_detour);
done:
    geob_scan_bounds_free(sb);
    geob_form_free(form);
    geob_mesh_free(sheet);
    geob_mesh_free(grid);
}

/* The bounds of the scan alone (geob_scan_bounds), without a form: the same interval as
 * a form's query, bit for bit, in every mode; the scan's geodesic as the estimate; the
 * truth (the plane's chord) inside; the ids and options checked. */
static void test_scan_bounds(void)
{
    printf("-- the bounds of the scan alone\n");
    geob_mesh *plane = shape_holed_plane(30, 2.0, 0.5);
    geob_form *form = build(plane, 60, 2);
    geob_scan_bounds *sb = NULL;
    if (!form)
        goto done;
    const double picks[][2] = {{-1.5, 0.1}, {1.5, -0.1}, {0.0, 1.2}, {-0.3, -1.4},
                               {1.1, 1.1},  {-0.6, 0.0}, {0.6, 0.05}};
    enum { N = sizeof picks / sizeof *picks };
    geob_id v[N];
    for (size_t k = 0; k < N; k++)
        v[k] = shape_nearest_vertex(plane, picks[k][0], picks[k][1], 0);
    const double *xyz = geob_mesh_coords(plane);
    static const struct {
        geob_bounds bounds;
        geob_geodesics geodesics;
    } modes[] = {{GEOB_BOUNDS_TIGHT, GEOB_GEODESICS_EXACT},
                 {GEOB_BOUNDS_TIGHT, GEOB_GEODESICS_FMM},
                 {GEOB_BOUNDS_PAPER, GEOB_GEODESICS_EXACT},
                 {GEOB_BOUNDS_PAPER, GEOB_GEODESICS_FMM}};
    for (size_t m = 0; m < sizeof modes / sizeof *modes; m++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.bounds = modes[m].bounds;
        qo.geodesics = modes[m].geodesics;
        CHECK_STATUS(geob_scan_bounds_create(plane, &qo, &sb), GEOB_OK, NULL);
        if (!sb)
            continue;
        size_t n_same = 0, n_pairs = 0, n_holding = 0, n_detour = 0, n_certified = 0;
        for (size_t a = 0; a < N; a++)
            for (size_t b = 0; b < N; b++) {
                geob_answer x, y, q;
                if (a == b || geob_scan_bounds_pair(sb, v[a], v[b], &x) ||
                    geob_scan_bounds_pair(sb, v[b], v[a], &y) ||
                    geob_query_pair(form, v[a], v[b], &qo, NULL, &q))
                    continue;
                n_pairs++;
                n_same += x.i == v[a] && x.j == v[b] && same_answer(&x, &y) &&
                          same_scan_facts(&x, &q) && x.source == GEOB_SOURCE_SCAN &&
                          x.estimate >= x.lower && x.estimate <= x.upper;
                double chord = vec3_dist(xyz + 3 * (size_t)v[a], xyz + 3 * (size_t)v[b]);
                n_holding += x.lower <= chord && chord <= x.upper;
                n_detour += !x.exact && x.upper > 1.01 * chord; /* the path around the hole */
                n_certified +=
                    geob_scan_bounds_certified(sb, &x) == geob_answer_certified(form, &qo, &q);
            }
        CHECK(n_pairs == N * (N - 1) && n_same == n_pairs && n_certified == n_pairs,
              "mode %zu (%s bounds, %s geodesics): %zu of %zu pairs as the form's query gives "
              "them, both ways; certified as geob_answer_certified says: %zu",
              m, modes[m].bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper",
              modes[m].geodesics == GEOB_GEODESICS_EXACT ? "exact" : "fmm", n_same, n_pairs,
              n_certified);
        if (modes[m].bounds == GEOB_BOUNDS_TIGHT)
            CHECK(n_holding == n_pairs && n_detour >= 2,
                  "tight mode %zu: %zu of %zu intervals "
                  "hold the plane's chord; %zu pairs go round the hole, not exact",
                  m, n_holding, n_pairs, n_detour);
        geob_scan_bounds_free(sb);
        sb = NULL;
    }
    /* what a caller can get wrong */
    geob_answer a;
    geob_query_options bad;
    geob_query_options_init(&bad);
    bad.fmm_slack = 1.5;
    CHECK_STATUS(geob_scan_bounds_create(plane, &bad, &sb), GEOB_EINVAL, "fmm_slack");
    CHECK(sb == NULL, "no bounds made from bad options");
    CHECK_STATUS(geob_scan_bounds_create(NULL, NULL, &sb), GEOB_EINVAL, "mesh is NULL");
    CHECK_STATUS(geob_scan_bounds_create(plane, NULL, &sb), GEOB_OK, NULL);
    size_t n = geob_mesh_n_verts(plane);
    CHECK_STATUS(geob_scan_bounds_pair(sb, 0, (geob_id)n, &a), GEOB_EINVAL, "does not exist");
    CHECK_STATUS(geob_scan_bounds_pair(sb, 0, 1, NULL), GEOB_EINVAL, "answer is NULL");
    CHECK(geob_scan_bounds_certified(NULL, &a) == 0, "no bounds, nothing certified");
done:
    geob_scan_bounds_free(sb);
    geob_form_free(form);
    geob_mesh_free(plane);
}

int main(void)
{
    test_insertion();
    test_cover();
    test_consistency();
    test_filled_estimates();
    test_filled_ellipse();
    test_certified();
    test_symmetric();
    test_scan_bounds();
    test_exact_pair_stops_early();
    return check_report("test_query");
}
