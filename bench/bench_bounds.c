/*
 * Whether the bounds hold on holes nobody chose: holes punched at random into complete
 * meshes, every answer's interval against the true geodesic of the complete mesh.
 *
 *   bench_bounds [--shared DIR] [--trials T] [--seed S] [--keep DIR] [--fmm-slack S]
 *                [--only NAME]
 *
 * Meshes: a jittered plane, a sphere and an open cylinder (the test shapes), and the
 * complete meshes of DIR/data/meshes that are present (default ../shared) up to 14K
 * vertices: spot, smpl_woman, makehuman_body, max_planck_decimated, fertility (genus 4)
 * and bunny_npm (--only: those whose name holds NAME). Each of T trials (default 10) a mesh
 * punches 1 to 3 holes, each the union of 1 to 4 geodesic discs along a random walk
 * (round, elongated and concave holes; discs that meet make bow-tie rims, read with
 * allow_nonmanifold), and asks for 8 x 8 pairs among the vertices near the holes, so
 * that most shortest paths would cross one. The truth is the exact geodesic on the
 * complete mesh (the holed mesh keeps every vertex, so ids agree).
 *
 * Per mesh and mode it prints the pairs, those whose geodesic on the holed mesh runs
 * more than 1 % long ("detoured"), the pairs whose interval misses the truth, the
 * median interval width and the median estimate error on detoured pairs; and for one
 * source a trial, the field's bounds (geob_query_field) at every vertex. Each miss is
 * printed with its trial's seed; --keep writes that trial's holed mesh as
 * DIR/MESH-SEED.ply, to replay it with `geobound pairs`.
 *
 * Modes: tight bounds on exact geodesics (the default, guaranteed up to rounding),
 * tight on fast marching (guaranteed while fast marching runs at most fmm_slack long,
 * the library's default or S; a miss prints that excess, and each mesh the largest),
 * and the paper's bounds, whose "exact" rule is a heuristic: its wrong guesses are
 * counted apart from its misses.
 */
#include "mesh/mesh.h"
#include "shapes.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N_SIDE = 8, N_PAIRS = N_SIDE * N_SIDE, MAX_HOLES = 3, MAX_DISCS = 4 };

/* Truth and bounds are both rounded: GEOB_EXACT_ROUNDING-sized slack on each side. */
static const double TOLERANCE = 2e-9;

typedef struct tally {
    size_t pairs, detoured, missed, wrong_exact;
    double worst_miss; /* relative: how far outside its interval the worst truth lay */
    double *width, *error; /* on detoured pairs */
    size_t n_width;
} tally;

typedef struct mesh_tally {
    size_t trials, nonmanifold, skipped;
    tally mode[3];
    size_t field_verts, field_missed;
    double fmm_excess, delta_excess; /* largest: fast marching's, and min(it, traced path)'s */
    size_t past_slack;               /* pairs whose fast marching ran longer than fmm_slack */
    double rim_excess;               /* largest at rim vertices, from the pairs' vertices */
    size_t rims_past_slack;          /* trials where that passed fmm_slack */
    uint64_t rim_seed;               /* where it was largest: from rim_where[0] to [1] */
    geob_id rim_where[2];
    uint64_t excess_seed;            /* where fast marching ran the longest */
    geob_id excess_pair[2];
} mesh_tally;

static const char *const MODE_NAME[3] = {"tight, exact", "tight, fmm", "paper"};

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

/* How far `truth` lies outside [lower, upper], relative (0 inside, up to the slack). */
static double miss(double truth, double lower, double upper)
{
    double slack = TOLERANCE * truth + 1e-300;
    if (lower > truth + slack)
        return (lower - truth) / truth;
    if (truth > upper + slack)
        return (truth - upper) / truth;
    return 0;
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

static void record(tally *t, double truth, const geob_answer *a, bool paper, double *excess,
                   const char *mesh_name, uint64_t seed, int mode)
{
    t->pairs++;
    bool detoured = a->holed_geodesic > truth * 1.01;
    t->detoured += detoured;
    if (detoured && isfinite(a->upper)) {
        t->width[t->n_width] = (a->upper - a->lower) / truth;
        t->error[t->n_width++] = fabs(a->estimate - truth) / truth;
    }
    double off = miss(truth, a->lower, a->upper);
    if (paper && a->exact) {
        t->wrong_exact += off > 0; /* the paper's heuristic, counted apart */
        return;
    }
    if (off > 0) {
        t->missed++;
        t->worst_miss = fmax(t->worst_miss, off);
        printf("  MISS %s seed %llu, %s: pair %u %u, truth %.9g outside [%.9g, %.9g]", mesh_name,
               (unsigned long long)seed, MODE_NAME[mode], a->i, a->j, truth, a->lower, a->upper);
        if (excess)
            printf(", fast marching %.2f %% long", 100 * *excess);
        printf("\n");
    }
}

/* The largest excess of fast marching over exact geodesics on `holed`, from each of
 * the vertices `from` to every rim vertex: the rim term of the tight bound on fast
 * marching assumes it to be at most fmm_slack. -1 if a run failed. */
static double rim_excess(const geob_mesh *holed, const geob_id *from, size_t n_from,
                         double *fmm_dist, double *exact_dist, geob_id where[2])
{
    geob_fmm_workspace *fw = NULL;
    geob_exact_workspace *xw = NULL;
    double worst = -1;
    if (geob_fmm_workspace_create(holed, &fw) || geob_exact_workspace_create(holed, &xw))
        goto done;
    worst = 0;
    for (size_t k = 0; k < n_from; k++) {
        if (geob_fmm_distance(holed, from[k], NULL, fw, fmm_dist, NULL, NULL) ||
            geob_exact_distance(holed, from[k], NULL, xw, exact_dist, NULL, NULL)) {
            worst = -1;
            break;
        }
        for (size_t u = 0; u < holed->n_verts; u++)
            if (holed->is_rim_vertex[u] && exact_dist[u] > 0 && isfinite(exact_dist[u]) &&
                fmm_dist[u] / exact_dist[u] - 1 > worst) {
                worst = fmm_dist[u] / exact_dist[u] - 1;
                where[0] = from[k];
                where[1] = (geob_id)u;
            }
    }
done:
    geob_exact_workspace_free(xw);
    geob_fmm_workspace_free(fw);
    return worst;
}

/* One trial on `mesh`: punch, answer, compare. */
static void run_trial(const char *name, const geob_mesh *mesh, geob_fmm_workspace *fmm,
                      geob_exact_workspace *exact, double hole_radius, uint64_t seed,
                      const char *keep, double fmm_slack, mesh_tally *mt, double *buf,
                      uint8_t *flags)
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
    if (keep) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s-%llu.ply", keep, name, (unsigned long long)seed);
        if (geob_mesh_write_ply(holed, path, NULL))
            printf("  %s seed %llu: not kept: %s\n", name, (unsigned long long)seed,
                   geob_errmsg());
    }

    geob_id pairs[2 * N_PAIRS];
    for (size_t a = 0; a < N_SIDE; a++) {
        if (geob_exact_distance(mesh, side[a], NULL, exact, truth + a * n, NULL, NULL)) {
            printf("  %s seed %llu: %s\n", name, (unsigned long long)seed, geob_errmsg());
            goto done;
        }
        for (size_t b = 0; b < N_SIDE; b++) {
            pairs[2 * (a * N_SIDE + b)] = side[a];
            pairs[2 * (a * N_SIDE + b) + 1] = side[N_SIDE + b];
        }
    }
    geob_query_options defaults;
    geob_query_options_init(&defaults);
    double slack_in_force = fmm_slack >= 0 ? fmm_slack : defaults.fmm_slack;
    geob_answer answers[3][N_PAIRS];
    for (int mode = 0; mode < 3; mode++) {
        geob_query_options qo;
        geob_query_options_init(&qo);
        qo.geodesics = mode == 1 ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
        qo.bounds = mode == 2 ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
        if (mode == 1 && fmm_slack >= 0)
            qo.fmm_slack = fmm_slack;
        if (geob_query_pairs(form, pairs, N_PAIRS, &qo, answers[mode])) {
            printf("  %s seed %llu: %s\n", name, (unsigned long long)seed, geob_errmsg());
            goto done;
        }
    }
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
        for (int mode = 0; mode < 3; mode++)
            record(&mt->mode[mode], t, &answers[mode][p], mode == 2, mode == 1 ? &excess : NULL,
                   name, seed, mode);
    }
    geob_id where[2];
    double at_rims = rim_excess(holed, side, 2 * N_SIDE, lower, upper, where);
    if (at_rims < 0)
        printf("  %s seed %llu: rim excess not measured: %s\n", name,
               (unsigned long long)seed, geob_errmsg());
    if (at_rims > mt->rim_excess) {
        mt->rim_excess = at_rims;
        mt->rim_seed = seed;
        memcpy(mt->rim_where, where, sizeof where);
    }
    mt->rims_past_slack += at_rims > slack_in_force;
    /* the field from the first vertex: its bounds at every vertex a face uses */
    if (geob_query_field(form, side[0], NULL, NULL, NULL, lower, upper) == GEOB_OK)
        for (size_t v = 0; v < n; v++) {
            if (used[v] == 0)
                continue;
            mt->field_verts++;
            double off = miss(truth[v], lower[v], upper[v]);
            if (off > 0) {
                mt->field_missed++;
                printf("  MISS %s seed %llu, field from %u: vertex %zu, truth %.9g outside "
                       "[%.9g, %.9g]\n", name, (unsigned long long)seed, side[0], v, truth[v],
                       lower[v], upper[v]);
            }
        }
done:
    geob_form_free(form);
    geob_mesh_free(holed);
}

static void bench_mesh(const char *name, geob_mesh *mesh, size_t n_trials, uint64_t seed,
                       const char *keep, double fmm_slack)
{
    size_t n = geob_mesh_n_verts(mesh);
    size_t width_cap = n_trials * N_PAIRS;
    mesh_tally mt = {0};
    double *buf = malloc((N_SIDE + 3) * n * sizeof *buf);
    uint8_t *flags = malloc(3 * n);
    bool ok = buf && flags;
    for (int m = 0; m < 3; m++) {
        mt.mode[m].width = malloc((width_cap + 1) * sizeof(double));
        mt.mode[m].error = malloc((width_cap + 1) * sizeof(double));
        ok = ok && mt.mode[m].width && mt.mode[m].error;
    }
    geob_fmm_workspace *fmm = NULL;
    geob_exact_workspace *exact = NULL;
    if (!ok || geob_fmm_workspace_create(mesh, &fmm) || geob_exact_workspace_create(mesh, &exact)) {
        printf("%-22s skipped: out of memory\n", name);
        goto done;
    }
    double hole_radius = 0.06 * mesh->bbox_diagonal; /* discs of 0.03 to 0.09 diagonals */
    for (size_t t = 0; t < n_trials; t++)
        run_trial(name, mesh, fmm, exact, hole_radius, seed + t, keep, fmm_slack, &mt, buf,
                  flags);
    printf("%-22s %6zu verts, %zu trials (%zu with bow-tie rims, %zu skipped); field: %zu "
           "vertices, %zu missed\n", name, n, mt.trials, mt.nonmanifold, mt.skipped,
           mt.field_verts, mt.field_missed);
    printf("  fast marching on the holed mesh: at most %.2f %% long (seed %llu, pair %u %u), "
           "%zu pairs past fmm_slack; min(it, traced path): %.2f %%\n", 100 * mt.fmm_excess,
           (unsigned long long)mt.excess_seed, mt.excess_pair[0], mt.excess_pair[1],
           mt.past_slack, 100 * mt.delta_excess);
    printf("  fast marching at rim vertices, from the pairs' vertices: at most %.2f %% long "
           "(seed %llu, from %u to %u), past fmm_slack in %zu trials\n", 100 * mt.rim_excess,
           (unsigned long long)mt.rim_seed, mt.rim_where[0], mt.rim_where[1],
           mt.rims_past_slack);
    for (int m = 0; m < 3; m++) {
        tally *t = &mt.mode[m];
        printf("  %-13s %6zu pairs %6zu detoured %4zu missed (worst %.1e)", MODE_NAME[m],
               t->pairs, t->detoured, t->missed, t->worst_miss);
        if (m == 2)
            printf(" %4zu wrong 'exact'", t->wrong_exact);
        size_t k = t->n_width;
        double w = median(t->width, k), e = median(t->error, k);
        printf("  detoured: median width %.1f %%, estimate error %.2f %%\n", 100 * w, 100 * e);
    }
done:
    for (int m = 0; m < 3; m++) {
        free(mt.mode[m].width);
        free(mt.mode[m].error);
    }
    geob_exact_workspace_free(exact);
    geob_fmm_workspace_free(fmm);
    free(buf);
    free(flags);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared", *keep = NULL;
    const char *only = NULL;
    double slack = -1;
    size_t n_trials = 10;
    uint64_t seed = 1;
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
        else {
            fprintf(stderr, "usage: bench_bounds [--shared DIR] [--trials T] [--seed S] "
                            "[--keep DIR] [--fmm-slack S] [--only NAME]\n");
            return 2;
        }
    }
    setvbuf(stdout, NULL, _IOLBF, 0); /* a line at a time, also into a file */
    printf("random holes, %zu trials a mesh from seed %llu; %d x %d pairs a trial; truth: "
           "exact geodesics on the complete mesh\n", n_trials, (unsigned long long)seed,
           N_SIDE, N_SIDE);
    geob_mesh *shapes[3] = {shape_grid(60, 60, 1.0, 1.0, 0.25, 0, 3), shape_icosphere(4, 1.0),
                            shape_cylinder(48, 30, 0.5, 2.0)};
    const char *shape_names[3] = {"jittered plane", "sphere", "open cylinder"};
    for (int s = 0; s < 3; s++) {
        if (shapes[s] && (!only || strstr(shape_names[s], only)))
            bench_mesh(shape_names[s], shapes[s], n_trials, seed, keep, slack);
        geob_mesh_free(shapes[s]);
    }
    const char *files[] = {"spot.ply", "smpl_woman.ply", "makehuman_body.ply",
                           "max_planck_decimated.ply", "fertility.ply", "bunny_npm.ply"};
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
    return 0;
}
