/*
 * Whether the bounds hold: on holes punched at random into complete meshes, and on the
 * evaluation cases against an independent truth.
 *
 *   bench_bounds [--shared DIR] [--trials T] [--seed S] [--keep DIR] [--fmm-slack S]
 *                [--only NAME] [--eval | --no-eval]
 *
 * Random holes. Meshes: a jittered plane, a sphere and an open cylinder (the test
 * shapes), and the complete meshes of DIR/data/meshes that are present (default
 * ../shared) up to 14K vertices: spot, smpl_woman, makehuman_body, max_planck_decimated,
 * fertility (genus 4) and bunny_npm (--only: the meshes and cases whose name holds
 * NAME). Each of T trials (default 10) a mesh punches 1 to 3 holes, each the union of 1
 * to 4 geodesic discs along a random walk (round, elongated and concave holes; discs
 * that meet make bow-tie rims, read with allow_nonmanifold), and asks for 8 x 8 pairs
 * among the vertices near the holes, so that most shortest paths would cross one. The
 * truth is geobound's own exact geodesic (geob_exact_distance) on the complete mesh
 * (the holed mesh keeps every vertex, so ids agree); the evaluation part checks that
 * solver against an independent one in the same run. Per mesh and mode it prints the
 * pairs, those whose geodesic on the holed mesh runs more than 1 % long ("detoured"),
 * the misses, the median interval width and the median estimate error on detoured
 * pairs; and for one source a trial, the field's bounds (geob_query_field) at every
 * vertex. Each miss is printed with its trial's seed; --keep writes that trial's holed
 * mesh as DIR/MESH-SEED.ply, to replay it with `geobound pairs`.
 *
 * Evaluation cases (--eval; by default when DIR/eval/cases is present, --no-eval: not):
 * every pair of pairs.tsv and pairs_all.tsv of each case, answered on its
 * incomplete.ply in the four modes against true_dist, the exact geodesic on the
 * complete mesh computed by an independent solver (case.json: CGAL's
 * Surface_mesh_shortest_path); and geob_exact_distance on the case's complete.ply (ids
 * through vertex_map.txt) against true_dist, for every pair whose i is one of the first
 * EVAL_SOURCES distinct ones: more than SOLVER_AGREEMENT relative apart fails the run.
 *
 * Modes: tight bounds on exact geodesics (the default, guaranteed up to rounding: a
 * miss fails the run); tight on fast marching (guaranteed while fast marching runs at
 * most fmm_slack long, the library's default or S, to the pair's other end and at every
 * rim vertex from both ends: a miss there fails the run, one past that is reported);
 * and the paper's bounds on each, whose "exact" rule is a heuristic: its misses and
 * wrong guesses (of the pairs it flags) are reported, never failed. The field (tight,
 * exact) fails as the pairs do.
 *
 * A miss is a truth more than GEOB_EXACT_ROUNDING (1e-9) relative outside its interval:
 * the bounds on exact geodesics hold to that allowance (docs/bounds.md), and the
 * truths' own rounding is far inside it (both solvers agree to SOLVER_AGREEMENT).
 *
 * Exit status: 0; 1 if a guaranteed bound missed, the solvers disagreed or a call
 * failed (the last line says which); 2 for bad arguments.
 */
#include "core/core.h"
#include "mesh/mesh.h"
#include "shapes.h"

#include <dirent.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N_SIDE = 8, N_PAIRS = N_SIDE * N_SIDE, MAX_HOLES = 3, MAX_DISCS = 4 };
enum { EVAL_SOURCES = 8, MAX_CASES = 64 };

/* The bounds on exact geodesics hold to GEOB_EXACT_ROUNDING (geobound.h: the
 * distances' rounding, 1e-12 relative in the tests, given a thousand times that). The
 * truth is rounded too, but both solvers agree to SOLVER_AGREEMENT, a thousandth of
 * it: one allowance covers both (it was 2e-9, one for each side). */
static const double TOLERANCE = GEOB_EXACT_ROUNDING;
/* geob_exact_distance against the independent solver on complete meshes (measured: 2e-15
 * at worst); past this the random trials' truth is in doubt, and the run fails. */
static const double SOLVER_AGREEMENT = 1e-12;

/* The modes compared: tight bounds on exact geodesics and on fast marching, the paper's on
 * each (modes 2 and 3, whose pairs flagged exact are counted apart). */
enum { N_MODES = 4 };
static const char *const MODE_NAME[N_MODES] = {"tight, exact", "tight, fmm", "paper, exact",
                                               "paper, fmm"};

/* What the whole run found: what fails it, and what is only reported. */
static struct {
    size_t failed[N_MODES]; /* misses where a mode's bound is guaranteed (paper: never) */
    size_t field_failed, errors;
    size_t unpromised_missed, paper_missed, wrong_exact, flagged; /* reported */
    size_t checked[N_MODES]; /* answers checked (the paper's "exact" ones apart) */
    size_t field_checked;
    size_t eval_cases, solver_pairs, solver_failed;
    double solver_worst;
} run;

typedef struct tally {
    size_t pairs, detoured, missed, failed, wrong_exact, flagged, unpromised;
    double worst_miss;     /* relative: how far outside its interval the worst truth lay */
    double *width, *error; /* on detoured pairs */
    size_t n_width;
} tally;

typedef struct mesh_tally {
    size_t trials, nonmanifold, skipped;
    tally mode[N_MODES];
    size_t field_verts, field_missed;
    double fmm_excess, delta_excess; /* largest: fast marching's, and min(it, traced path)'s */
    size_t past_slack;               /* pairs whose fast marching ran longer than fmm_slack */
    double rim_excess;               /* largest at rim vertices, from the pairs' vertices */
    size_t rims_past_slack;          /* trials where that passed fmm_slack */
    uint64_t rim_seed;               /* where it was largest: from rim_where[0] to [1] */
    geob_id rim_where[2];
    uint64_t excess_seed; /* where fast marching ran the longest */
    geob_id excess_pair[2];
} mesh_tally;

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *x, size_t n)
{
    if (n == 0)
        return NAN;
    qsort(x, n, sizeof *x, compare_doubles);
    return x[n / 2];
}

/* How far `truth` lies outside [lower, upper], relative (0 inside, up to TOLERANCE). */
static double miss(double truth, double lower, double upper)
{
    double slack = TOLERANCE * truth + 1e-300;
    if (lower > truth + slack)
        return (lower - truth) / truth;
    if (truth > upper + slack)
        return (truth - upper) / truth;
    return 0;
}

/* An answer of `mode` against `truth`, into *t and the run's totals; `promised`: fast
 * marching stayed within fmm_slack for it (mode 1), `excess` the most it ran long;
 * `where` names the trial or case in the line a miss prints. */
static void record(tally *t, int mode, double truth, const geob_answer *a, bool promised,
                   double excess, const char *where)
{
    t->pairs++;
    bool detoured = a->holed_geodesic > truth * 1.01;
    t->detoured += detoured;
    if (detoured && isfinite(a->upper) && t->width) {
        t->width[t->n_width] = (a->upper - a->lower) / truth;
        t->error[t->n_width++] = fabs(a->estimate - truth) / truth;
    }
    double off = miss(truth, a->lower, a->upper);
    if (mode >= 2 && a->exact) {
        t->wrong_exact += off > 0; /* the paper's heuristic, counted apart */
        run.wrong_exact += off > 0;
        t->flagged++;
        run.flagged++;
        return;
    }
    bool guaranteed = mode == 0 || (mode == 1 && promised);
    run.checked[mode]++;
    t->unpromised += mode == 1 && !promised;
    if (off == 0)
        return;
    t->missed++;
    t->worst_miss = fmax(t->worst_miss, off);
    if (guaranteed) {
        t->failed++;
        run.failed[mode]++;
    } else if (mode == 1) {
        run.unpromised_missed++;
    } else {
        run.paper_missed++;
    }
    printf("  %s %s, %s: pair %u %u, truth %.9g outside [%.9g, %.9g]",
           guaranteed ? "MISS" : "miss (not guaranteed)", where, MODE_NAME[mode], a->i, a->j, truth,
           a->lower, a->upper);
    if (mode == 1)
        printf(", fast marching %.2f %% long", 100 * excess);
    printf("\n");
}

static size_t random_index(uint64_t *rng, size_t n)
{
    return (size_t)(shape_random(rng) * (double)n) % n;
}

/* Flag the vertices inside 1 to 3 random holes (`inside`) and those within 3 radii of
 * a disc centre (`near`); false if a march failed. */
static bool punch_holes(const geob_mesh *mesh, geob_fmm_workspace *fmm, uint64_t *rng,
                        double radius_scale, double *dist, uint8_t *inside, uint8_t *near)
{
    size_t n = geob_mesh_n_verts(mesh);
    memset(inside, 0, n);
    memset(near, 0, n);
    size_t n_holes = 1 + random_index(rng, MAX_HOLES);
    for (size_t h = 0; h < n_holes; h++) {
        geob_id centre = (geob_id)random_index(rng, n);
        size_t n_discs = 1 + random_index(rng, MAX_DISCS);
        for (size_t d = 0; d < n_discs; d++) {
            double r = radius_scale * (0.5 + shape_random(rng));
            if (geob_fmm_distance(mesh, centre, NULL, fmm, dist, NULL, NULL))
                return false;
            for (size_t v = 0; v < n; v++) {
                inside[v] |= dist[v] < r;
                near[v] |= dist[v] < 3 * r;
            }
            /* the next disc overlaps this one: its centre 0.6 to 1 radius away */
            size_t start = random_index(rng, n);
            for (size_t k = 0; k < n; k++) {
                size_t v = (start + k) % n;
                if (dist[v] >= 0.6 * r && dist[v] <= r) {
                    centre = (geob_id)v;
                    break;
                }
            }
        }
    }
    return true;
}

/* Up to `want` distinct vertices used by a face of `holed`, drawn from the flagged
 * ones first. */
static size_t pick_vertices(const geob_mesh *holed, const uint8_t *near, uint64_t *rng,
                            uint8_t *used, size_t want, geob_id *out)
{
    size_t n = geob_mesh_n_verts(holed), nf = geob_mesh_n_faces(holed), got = 0;
    memset(used, 0, n);
    for (size_t f = 0; f < 3 * nf; f++)
        used[geob_mesh_faces(holed)[f]] = 1;
    for (int pass = 0; pass < 2 && got < want; pass++)
        for (size_t tries = 0; tries < 50 * want && got < want; tries++) {
            size_t v = random_index(rng, n);
            if (used[v] == 1 && (pass == 1 || near[v])) {
                used[v] = 2; /* taken */
                out[got++] = (geob_id)v;
            }
        }
    return got;
}

/* The largest excess of fast marching over exact geodesics on `holed` from each of the
 * vertices `from` to every rim vertex, into longest[k] (the rim term of the tight bound
 * on fast marching assumes it to be at most fmm_slack); returns the largest of all, and
 * where it was. `fmm_dist`: n_verts; `exact_rows`: n_from by n_verts. -1 if a run
 * failed. */
static double rim_excess(const geob_mesh *holed, const geob_id *from, size_t n_from,
                         double *fmm_dist, double *exact_rows, double *longest, geob_id where[2])
{
    geob_fmm_workspace *fw = NULL;
    double worst = -1;
    if (geob_fmm_workspace_create(holed, &fw) ||
        geob_exact_distance_many(holed, from, n_from, NULL, exact_rows, holed->n_verts))
        goto done;
    worst = 0;
    for (size_t k = 0; k < n_from; k++) {
        const double *exact_dist = exact_rows + k * holed->n_verts;
        if (geob_fmm_distance(holed, from[k], NULL, fw, fmm_dist, NULL, NULL)) {
            worst = -1;
            break;
        }
        longest[k] = 0;
        for (size_t u = 0; u < holed->n_verts; u++)
            if (holed->is_rim_vertex[u] && exact_dist[u] > 0 && isfinite(exact_dist[u])) {
                double excess = fmm_dist[u] / exact_dist[u] - 1;
                longest[k] = fmax(longest[k], excess);
                if (excess > worst) {
                    worst = excess;
                    where[0] = from[k];
                    where[1] = (geob_id)u;
                }
            }
    }
done:
    geob_fmm_workspace_free(fw);
    return worst;
}

/* One trial on `mesh`: punch, answer, compare. `buf`: (N_SIDE + 3) by n_verts, `rows`
 * 2 N_SIDE by n_verts, `flags` 3 by n_verts. */
static void run_trial(const char *name, const geob_mesh *mesh, geob_fmm_workspace *fmm,
                      double hole_radius, uint64_t seed, const char *keep, double fmm_slack,
                      mesh_tally *mt, double *buf, double *rows, uint8_t *flags)
{
    size_t n = geob_mesh_n_verts(mesh);
    double *dist = buf, *truth = buf + n, *lower = buf + (N_SIDE + 1) * n, *upper = lower + n;
    uint8_t *inside = flags, *near = flags + n, *used = flags + 2 * n;
    uint64_t rng = seed;
    int bow_tie = 0;
    geob_mesh *holed = punch_holes(mesh, fmm, &rng, hole_radius, dist, inside, near)
                           ? shape_punch(mesh, inside, &bow_tie)
                           : NULL;
    mt->nonmanifold += bow_tie;
    geob_id side[2 * N_SIDE];
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    geob_form *form = NULL;
    if (!holed || pick_vertices(holed, near, &rng, used, 2 * N_SIDE, side) < 2 * N_SIDE ||
        geob_form_build(holed, &fo, &form)) {
        mt->skipped++;
        geob_mesh_free(holed);
        return;
    }
    mt->trials++;
    char where_trial[256];
    snprintf(where_trial, sizeof where_trial, "%s seed %llu", name, (unsigned long long)seed);
    if (keep) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s-%llu.ply", keep, name, (unsigned long long)seed);
        if (geob_mesh_write_ply(holed, path, NULL))
            printf("  %s seed %llu: not kept: %s\n", name, (unsigned long long)seed, geob_errmsg());
    }

    geob_id pairs[2 * N_PAIRS];
    if (geob_exact_distance_many(mesh, side, N_SIDE, NULL, truth, n)) {
        printf("  ERROR %s seed %llu: %s\n", name, (unsigned long long)seed, geob_errmsg());
        run.errors++;
        goto done;
    }
    for (size_t a = 0; a < N_SIDE; a++) {
        for (size_t b = 0; b < N_SIDE; b++) {
            pairs[2 * (a * N_SIDE + b)] = side[a];
            pairs[2 * (a * N_SIDE + b) + 1] = side[N_SIDE + b];
        }
    }
    geob_query_options defaults;
    geob_query_options_init(&defaults);
    double slack_in_force = fmm_slack >= 0 ? fmm_slack : defaults.fmm_slack;
    geob_answer answers[N_MODES][N_PAIRS];
    for (int mode = 0; mode < N_MODES; mode++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.geodesics = mode % 2 ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        qo.bounds = mode >= 2 ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        if (mode == 1 && fmm_slack >= 0)
            qo.fmm_slack = fmm_slack;
        if (geob_query_pairs(form, pairs, N_PAIRS, &qo, answers[mode])) {
            printf("  ERROR %s seed %llu: %s\n", name, (unsigned long long)seed, geob_errmsg());
            run.errors++;
            goto done;
        }
    }
    /* fast marching's excess at the rim vertices, from each end: the condition of the
     * fmm mode's guarantee, with the pair's own */
    double rim_long[2 * N_SIDE];
    geob_id where[2];
    double at_rims = rim_excess(holed, side, 2 * N_SIDE, lower, rows, rim_long, where);
    if (at_rims < 0) {
        printf("  ERROR %s seed %llu: rim excess not measured: %s\n", name,
               (unsigned long long)seed, geob_errmsg());
        run.errors++;
        for (size_t k = 0; k < 2 * N_SIDE; k++)
            rim_long[k] = INFINITY; /* unknown: no fmm answer is taken as promised */
    }
    if (at_rims > mt->rim_excess) {
        mt->rim_excess = at_rims;
        mt->rim_seed = seed;
        memcpy(mt->rim_where, where, sizeof where);
    }
    mt->rims_past_slack += at_rims > slack_in_force;
    for (size_t p = 0; p < N_PAIRS; p++) {
        double t = truth[(p / N_SIDE) * n + answers[0][p].j];
        /* fast marching's excess over the holed mesh's exact geodesic, and that of the
         * distance the tight bound uses, the shorter of it and the traced path */
        double exact_holed = answers[0][p].fmm_distance;
        double excess = answers[1][p].fmm_distance / exact_holed - 1;
        double delta = fmin(answers[1][p].fmm_distance, answers[1][p].holed_geodesic);
        if (isfinite(exact_holed)) {
            mt->past_slack += excess > slack_in_force;
            if (excess > mt->fmm_excess) {
                mt->fmm_excess = excess;
                mt->excess_seed = seed;
                mt->excess_pair[0] = answers[0][p].i;
                mt->excess_pair[1] = answers[0][p].j;
            }
            mt->delta_excess = fmax(mt->delta_excess, delta / exact_holed - 1);
        }
        double longest = fmax(fmax(isfinite(exact_holed) ? excess : 0, rim_long[p / N_SIDE]),
                              rim_long[N_SIDE + p % N_SIDE]);
        for (int mode = 0; mode < N_MODES; mode++)
            record(&mt->mode[mode], mode, t, &answers[mode][p], longest <= slack_in_force, longest,
                   where_trial);
    }
    /* the field from the first vertex: its bounds at every vertex a face uses */
    if (geob_query_field(form, side[0], NULL, NULL, NULL, lower, upper) != GEOB_OK) {
        printf("  ERROR %s seed %llu, field: %s\n", name, (unsigned long long)seed, geob_errmsg());
        run.errors++;
        goto done;
    }
    for (size_t v = 0; v < n; v++) {
        if (used[v] == 0)
            continue;
        mt->field_verts++;
        run.field_checked++;
        double off = miss(truth[v], lower[v], upper[v]);
        if (off > 0) {
            mt->field_missed++;
            run.field_failed++;
            printf("  MISS %s seed %llu, field from %u: vertex %zu, truth %.9g outside "
                   "[%.9g, %.9g]\n",
                   name, (unsigned long long)seed, side[0], v, truth[v], lower[v], upper[v]);
        }
    }
done:
    geob_form_free(form);
    geob_mesh_free(holed);
}

/* A mode's line; fast marching's condition is measured for every pair (trials) or
 * for the pairs that missed (evaluation cases). */
static void print_mode(const tally *t, int mode, bool every_pair)
{
    printf("  %-13s %6zu pairs %6zu detoured %4zu missed (worst %.1e)", MODE_NAME[mode], t->pairs,
           t->detoured, t->missed, t->worst_miss);
    if (mode == 1 && every_pair)
        printf(", %zu where fast marching stayed within fmm_slack (%zu pairs past it)", t->failed,
               t->unpromised);
    else if (mode == 1)
        printf(", %zu where fast marching stayed within fmm_slack", t->failed);
    if (mode >= 2)
        printf(" %4zu wrong 'exact' of %zu flagged (%.1f %%)", t->wrong_exact, t->flagged,
               t->flagged ? 100.0 * (double)t->wrong_exact / (double)t->flagged : 0.0);
}

static void bench_mesh(const char *name, geob_mesh *mesh, size_t n_trials, uint64_t seed,
                       const char *keep, double fmm_slack)
{
    size_t n = geob_mesh_n_verts(mesh);
    size_t width_cap = n_trials * N_PAIRS;
    mesh_tally mt = {0};
    double *buf = malloc((N_SIDE + 3) * n * sizeof *buf);
    double *rows = malloc(2 * N_SIDE * n * sizeof *rows);
    uint8_t *flags = malloc(3 * n);
    bool ok = buf && rows && flags;
    for (int m = 0; m < N_MODES; m++) {
        mt.mode[m].width = malloc((width_cap + 1) * sizeof(double));
        mt.mode[m].error = malloc((width_cap + 1) * sizeof(double));
        ok = ok && mt.mode[m].width && mt.mode[m].error;
    }
    geob_fmm_workspace *fmm = NULL;
    if (!ok || geob_fmm_workspace_create(mesh, &fmm)) {
        printf("%-22s ERROR: out of memory\n", name);
        run.errors++;
        goto done;
    }
    double hole_radius = 0.06 * mesh->bbox_diagonal; /* discs of 0.03 to 0.09 diagonals */
    for (size_t t = 0; t < n_trials; t++)
        run_trial(name, mesh, fmm, hole_radius, seed + t, keep, fmm_slack, &mt, buf, rows, flags);
    printf("%-22s %6zu verts, %zu trials (%zu with bow-tie rims, %zu skipped); field: %zu "
           "vertices, %zu missed\n",
           name, n, mt.trials, mt.nonmanifold, mt.skipped, mt.field_verts, mt.field_missed);
    printf("  fast marching on the holed mesh: at most %.2f %% long (seed %llu, pair %u %u), "
           "%zu pairs past fmm_slack; min(it, traced path): %.2f %%\n",
           100 * mt.fmm_excess, (unsigned long long)mt.excess_seed, mt.excess_pair[0],
           mt.excess_pair[1], mt.past_slack, 100 * mt.delta_excess);
    printf("  fast marching at rim vertices, from the pairs' vertices: at most %.2f %% long "
           "(seed %llu, from %u to %u), past fmm_slack in %zu trials\n",
           100 * mt.rim_excess, (unsigned long long)mt.rim_seed, mt.rim_where[0], mt.rim_where[1],
           mt.rims_past_slack);
    for (int m = 0; m < N_MODES; m++) {
        tally *t = &mt.mode[m];
        print_mode(t, m, true);
        size_t k = t->n_width;
        double w = median(t->width, k), e = median(t->error, k);
        printf("  detoured: median width %.1f %%, estimate error %.2f %%\n", 100 * w, 100 * e);
    }
done:
    for (int m = 0; m < N_MODES; m++) {
        free(mt.mode[m].width);
        free(mt.mode[m].error);
    }
    geob_fmm_workspace_free(fmm);
    free(buf);
    free(rows);
    free(flags);
}

/* ---- the evaluation cases ------------------------------------------------------------ */

typedef struct eval_pairs {
    size_t n, cap;
    geob_id *ij;   /* n pairs */
    double *truth; /* true_dist */
} eval_pairs;

/* The pairs of a case's TSV file (header line, then i j true_dist ...), appended. */
static bool read_pairs(const char *path, eval_pairs *ep)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    char line[512];
    bool ok = fgets(line, sizeof line, f) != NULL;
    while (ok && fgets(line, sizeof line, f)) {
        unsigned long i, j;
        double t;
        if (sscanf(line, "%lu %lu %lf", &i, &j, &t) != 3)
            continue;
        if (ep->n == ep->cap) {
            size_t cap = ep->cap ? 2 * ep->cap : 4096;
            geob_id *ij = realloc(ep->ij, 2 * cap * sizeof *ij);
            double *truth = ij ? realloc(ep->truth, cap * sizeof *truth) : NULL;
            if (ij)
                ep->ij = ij;
            if (truth)
                ep->truth = truth;
            if (!ij || !truth) {
                ok = false;
                break;
            }
            ep->cap = cap;
        }
        ep->ij[2 * ep->n] = (geob_id)i;
        ep->ij[2 * ep->n + 1] = (geob_id)j;
        ep->truth[ep->n++] = t;
    }
    fclose(f);
    return ok;
}

static const eval_pairs *sorting_pairs;

static int compare_pair_ids(const void *a, const void *b)
{
    const geob_id *p = sorting_pairs->ij + 2 * *(const size_t *)a,
                  *q = sorting_pairs->ij + 2 * *(const size_t *)b;
    return p[0] != q[0] ? (p[0] > q[0]) - (p[0] < q[0]) : (p[1] > q[1]) - (p[1] < q[1]);
}

/* Each pair once (pairs.tsv repeats pairs of pairs_all.tsv), in the order of ids. */
static bool dedupe_pairs(eval_pairs *ep)
{
    size_t *order = malloc(ep->n * sizeof *order + 1);
    geob_id *ij = malloc(2 * ep->n * sizeof *ij + 1);
    double *truth = malloc(ep->n * sizeof *truth + 1);
    if (!order || !ij || !truth) {
        free(order);
        free(ij);
        free(truth);
        return false;
    }
    for (size_t k = 0; k < ep->n; k++)
        order[k] = k;
    sorting_pairs = ep;
    qsort(order, ep->n, sizeof *order, compare_pair_ids);
    size_t kept = 0;
    for (size_t k = 0; k < ep->n; k++) {
        const geob_id *p = ep->ij + 2 * order[k];
        if (kept && ij[2 * kept - 2] == p[0] && ij[2 * kept - 1] == p[1])
            continue;
        ij[2 * kept] = p[0];
        ij[2 * kept + 1] = p[1];
        truth[kept++] = ep->truth[order[k]];
    }
    free(order);
    free(ep->ij);
    free(ep->truth);
    ep->ij = ij;
    ep->truth = truth;
    ep->n = ep->cap = kept;
    return true;
}

/* Fast marching's largest excess over exact geodesics from v to every rim vertex of
 * `mesh`, computed once per vertex into cache[v] (NAN: not yet); INFINITY if a run
 * failed. */
static double rim_excess_from(const geob_mesh *mesh, geob_id v, double *cache)
{
    if (!isnan(cache[v]))
        return cache[v];
    size_t n = geob_mesh_n_verts(mesh);
    double *fmm = malloc(2 * n * sizeof *fmm), longest = INFINITY;
    geob_id where[2];
    if (fmm && rim_excess(mesh, &v, 1, fmm, fmm + n, &longest, where) < 0)
        longest = INFINITY;
    free(fmm);
    return cache[v] = longest;
}

/* geob_exact_distance on the complete mesh against true_dist, for the pairs of the
 * first EVAL_SOURCES distinct sources; false if it could not be run. */
static bool check_solver(const char *dir, const eval_pairs *ep, size_t n_incomplete)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/complete.ply", dir);
    geob_mesh *complete = NULL;
    geob_exact_workspace *xw = NULL;
    geob_id *to_complete = malloc(n_incomplete * sizeof *to_complete + 1);
    double *dist = NULL;
    bool ok = false;
    if (geob_mesh_read(path, NULL, &complete) || !to_complete) {
        printf("  ERROR %s: %s\n", path, to_complete ? geob_errmsg() : "out of memory");
        goto done;
    }
    size_t n = geob_mesh_n_verts(complete), k = 0;
    snprintf(path, sizeof path, "%s/vertex_map.txt", dir);
    FILE *f = fopen(path, "r");
    unsigned long id;
    while (f && k < n_incomplete && fscanf(f, "%lu", &id) == 1 && id < n)
        to_complete[k++] = (geob_id)id;
    if (f)
        fclose(f);
    if (k != n_incomplete) {
        printf("  ERROR %s: %zu complete-mesh ids of %zu vertices\n", path, k, n_incomplete);
        goto done;
    }
    if (!(dist = malloc(n * sizeof *dist)) || geob_exact_workspace_create(complete, &xw)) {
        printf("  ERROR %s: out of memory\n", dir);
        goto done;
    }
    geob_id sources[EVAL_SOURCES];
    size_t n_sources = 0, compared = 0, over = 0;
    double worst = 0;
    for (size_t p = 0; p < ep->n && n_sources < EVAL_SOURCES; p++) {
        bool seen = false;
        for (size_t s = 0; s < n_sources; s++)
            seen |= sources[s] == ep->ij[2 * p];
        if (!seen)
            sources[n_sources++] = ep->ij[2 * p];
    }
    for (size_t s = 0; s < n_sources; s++) {
        if (geob_exact_distance(complete, to_complete[sources[s]], NULL, xw, dist, NULL, NULL)) {
            printf("  ERROR %s: exact geodesics from %u: %s\n", dir, to_complete[sources[s]],
                   geob_errmsg());
            goto done;
        }
        for (size_t p = 0; p < ep->n; p++)
            if (ep->ij[2 * p] == sources[s]) {
                double got = dist[to_complete[ep->ij[2 * p + 1]]], want = ep->truth[p];
                double rel = fabs(got - want) / want;
                worst = fmax(worst, isnan(rel) ? INFINITY : rel);
                over += !(rel <= SOLVER_AGREEMENT);
                compared++;
            }
    }
    printf("  exact geodesics on complete.ply against true_dist: %zu pairs from %zu sources, "
           "worst relative difference %.1e (at most %.0e)%s\n",
           compared, n_sources, worst, SOLVER_AGREEMENT, over ? ": FAIL" : "");
    run.solver_pairs += compared;
    run.solver_failed += over;
    run.solver_worst = fmax(run.solver_worst, worst);
    ok = true;
done:
    free(to_complete);
    free(dist);
    geob_exact_workspace_free(xw);
    geob_mesh_free(complete);
    return ok;
}

/* One evaluation case: every pair of pairs.tsv and pairs_all.tsv in the three modes
 * against true_dist, and the exact solver on the complete mesh. */
static void eval_case(const char *cases, const char *name, double fmm_slack)
{
    char dir[4096], path[8192];
    snprintf(dir, sizeof dir, "%s/%s", cases, name);
    double t0 = geob_seconds();
    eval_pairs ep = {0};
    geob_mesh *mesh = NULL;
    geob_form *form = NULL;
    geob_answer *answers[N_MODES] = {NULL};
    double *rim_cache = NULL;
    const char *files[2] = {"pairs.tsv", "pairs_all.tsv"};
    size_t listed = 0;
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        if (!read_pairs(path, &ep)) {
            printf("  ERROR %s: cannot be read\n", path);
            run.errors++;
            goto done;
        }
        listed = ep.n;
    }
    snprintf(path, sizeof path, "%s/incomplete.ply", dir);
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    if (!dedupe_pairs(&ep) || geob_mesh_read(path, NULL, &mesh) ||
        geob_form_build(mesh, &fo, &form)) {
        printf("  ERROR %s: %s\n", name, geob_errmsg());
        run.errors++;
        goto done;
    }
    size_t n = geob_mesh_n_verts(mesh);
    for (size_t p = 0; p < ep.n; p++)
        if (ep.ij[2 * p] >= n || ep.ij[2 * p + 1] >= n) {
            printf("  ERROR %s: pair %u %u: no such vertex (%zu)\n", name, ep.ij[2 * p],
                   ep.ij[2 * p + 1], n);
            run.errors++;
            goto done;
        }
    printf("%s: %zu vertices, %zu pairs (%zu listed in pairs.tsv and pairs_all.tsv); truth: "
           "true_dist, an independent solver's exact geodesics on the complete mesh\n",
           name, n, ep.n, listed);
    run.eval_cases++;
    geob_query_options defaults;
    geob_query_options_init(&defaults);
    double slack_in_force = fmm_slack >= 0 ? fmm_slack : defaults.fmm_slack;
    for (int mode = 0; mode < N_MODES; mode++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.geodesics = mode % 2 ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        qo.bounds = mode >= 2 ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        qo.fmm_slack = slack_in_force;
        if (!(answers[mode] = malloc(ep.n * sizeof *answers[mode])) ||
            geob_query_pairs(form, ep.ij, ep.n, &qo, answers[mode])) {
            printf("  ERROR %s, %s: %s\n", name, MODE_NAME[mode],
                   answers[mode] ? geob_errmsg() : "out of memory");
            run.errors++;
            goto done;
        }
    }
    if (!(rim_cache = malloc(n * sizeof *rim_cache))) {
        run.errors++;
        goto done;
    }
    for (size_t v = 0; v < n; v++)
        rim_cache[v] = NAN;
    tally t[N_MODES] = {{0}};
    for (size_t p = 0; p < ep.n; p++)
        for (int mode = 0; mode < N_MODES; mode++) {
            const geob_answer *a = &answers[mode][p];
            double longest = 0;
            /* the condition of the fmm mode's guarantee, measured only where it matters:
             * for the pairs that missed */
            if (mode == 1 && miss(ep.truth[p], a->lower, a->upper) > 0)
                longest = fmax(fmax(a->fmm_distance / answers[0][p].fmm_distance - 1,
                                    rim_excess_from(mesh, a->i, rim_cache)),
                               rim_excess_from(mesh, a->j, rim_cache));
            record(&t[mode], mode, ep.truth[p], a, longest <= slack_in_force, longest, name);
        }
    for (int mode = 0; mode < N_MODES; mode++) {
        print_mode(&t[mode], mode, false);
        printf("\n");
    }
    if (!check_solver(dir, &ep, n))
        run.errors++;
    printf("  %.0f s\n", geob_seconds() - t0);
done:
    for (int mode = 0; mode < N_MODES; mode++)
        free(answers[mode]);
    free(rim_cache);
    free(ep.ij);
    free(ep.truth);
    geob_form_free(form);
    geob_mesh_free(mesh);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every case of `shared`/eval/cases (those whose name holds `only`, if not NULL), in
 * the order of names; false if there is none. */
static bool eval_cases(const char *shared, const char *only, double fmm_slack)
{
    char cases[2048];
    snprintf(cases, sizeof cases, "%s/eval/cases", shared);
    DIR *d = opendir(cases);
    if (!d)
        return false;
    char *names[MAX_CASES];
    size_t n = 0;
    struct dirent *ent;
    while ((ent = readdir(d)) && n < MAX_CASES)
        if (ent->d_name[0] != '.' && (!only || strstr(ent->d_name, only)) &&
            (names[n] = strdup(ent->d_name)))
            n++;
    closedir(d);
    qsort(names, n, sizeof *names, compare_names);
    printf("evaluation cases of %s: every pair of pairs.tsv and pairs_all.tsv, answered on "
           "incomplete.ply\n",
           cases);
    for (size_t c = 0; c < n; c++) {
        eval_case(cases, names[c], fmm_slack);
        free(names[c]);
    }
    return n > 0;
}

int main(int argc, char **argv)
{
    const char *shared = "../shared", *keep = NULL;
    const char *only = NULL;
    double slack = -1;
    size_t n_trials = 10;
    uint64_t seed = 1;
    int eval = -1; /* -1: when present */
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--shared") && i + 1 < argc)
            shared = argv[++i];
        else if (!strcmp(argv[i], "--trials") && i + 1 < argc)
            n_trials = (size_t)strtoul(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc)
            seed = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--keep") && i + 1 < argc)
            keep = argv[++i];
        else if (!strcmp(argv[i], "--fmm-slack") && i + 1 < argc)
            slack = strtod(argv[++i], NULL);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            only = argv[++i];
        else if (!strcmp(argv[i], "--eval"))
            eval = 1;
        else if (!strcmp(argv[i], "--no-eval"))
            eval = 0;
        else {
            fprintf(stderr, "usage: bench_bounds [--shared DIR] [--trials T] [--seed S] "
                            "[--keep DIR] [--fmm-slack S] [--only NAME] [--eval | --no-eval]\n");
            return 2;
        }
    }
    setvbuf(stdout, NULL, _IOLBF, 0); /* a line at a time, also into a file */
    double t0 = geob_seconds();
    if (n_trials > 0) {
        printf("random holes, %zu trials a mesh from seed %llu; %d x %d pairs a trial; truth: "
               "geobound's exact geodesics on the complete mesh (checked against an "
               "independent solver on the evaluation cases)\n",
               n_trials, (unsigned long long)seed, N_SIDE, N_SIDE);
        geob_mesh *shapes[3] = {shape_grid(60, 60, 1.0, 1.0, 0.25, 0, 3), shape_icosphere(4, 1.0),
                                shape_cylinder(48, 30, 0.5, 2.0)};
        const char *shape_names[3] = {"jittered plane", "sphere", "open cylinder"};
        for (int s = 0; s < 3; s++) {
            if (shapes[s] && (!only || strstr(shape_names[s], only)))
                bench_mesh(shape_names[s], shapes[s], n_trials, seed, keep, slack);
            geob_mesh_free(shapes[s]);
        }
        const char *files[] = {"spot.ply",           "smpl_woman.ply",
                               "makehuman_body.ply", "max_planck_decimated.ply",
                               "fertility.ply",      "bunny_npm.ply"};
        for (size_t k = 0; k < sizeof files / sizeof *files; k++) {
            if (only && !strstr(files[k], only))
                continue;
            char path[4096];
            snprintf(path, sizeof path, "%s/data/meshes/%s", shared, files[k]);
            geob_mesh *mesh = NULL;
            if (geob_mesh_read(path, NULL, &mesh)) {
                printf("%-22s skipped: %s\n", files[k], geob_errmsg());
                continue;
            }
            bench_mesh(files[k], mesh, n_trials, seed, keep, slack);
            geob_mesh_free(mesh);
        }
    }
    if (eval != 0 && !eval_cases(shared, only, slack)) {
        printf("evaluation cases: none in %s/eval/cases%s\n", shared,
               eval == 1 ? ": ERROR, --eval asked for them" : ", skipped");
        run.errors += eval == 1;
    }

    size_t failed = run.failed[0] + run.failed[1] + run.field_failed;
    bool fail = failed || run.solver_failed || run.errors;
    printf("%s: %zu misses where the bounds are guaranteed (tight on exact geodesics: %zu in "
           "%zu answers; tight on fast marching, where it stayed within fmm_slack: %zu in %zu "
           "answers; fields: %zu in %zu vertices); ",
           fail ? "FAIL" : "ok", failed, run.failed[0], run.checked[0], run.failed[1],
           run.checked[1], run.field_failed, run.field_checked);
    if (run.eval_cases)
        printf("the exact solver against the independent one: %zu of %zu pairs past %.0e "
               "(worst %.1e, %zu cases); ",
               run.solver_failed, run.solver_pairs, SOLVER_AGREEMENT, run.solver_worst,
               run.eval_cases);
    else
        printf("the exact solver not checked against the independent one (no evaluation "
               "case); ");
    printf("%zu errors. Reported, not failed: fast marching past fmm_slack %zu misses, paper "
           "%zu misses and %zu wrong 'exact' of %zu flagged. %.0f s\n",
           run.errors, run.unpromised_missed, run.paper_missed, run.wrong_exact, run.flagged,
           geob_seconds() - t0);
    return fail ? 1 : 0;
}
