/*
 * SMACOF against L-BFGS on the weighted stress, from the same classical MDS start, and
 * both against scikit-learn's SMACOF on the unweighted problem.
 *
 *   bench_solvers [--shared DIR] [--meshes a.ply,b.ply] [--sizes 500,1000,2000,4000]
 *                 [--k 3] [--max-seconds S] [--max-build S] [--cache DIR] [--csv FILE]
 *                 [--png FILE] [--python EXE] [--scripts DIR] [--sklearn-max-n N]
 *                 [--repeat N] [--no-synthetic] [--no-sklearn]
 *
 * Problems: for each mesh of DIR/data/meshes (default igea.ply, the largest,
 * demosthenes_photoscan_lowres.ply, a scan with a hole, and
 * stanford_bun000_rangescan.ply, 32 components: a disconnected weight graph) and each
 * size, farthest-point samples and their dissimilarity store (geob_sample_farthest,
 * geob_dissim_create; cached as raw float64 in --cache, default /tmp/geob-bench-cache,
 * with its build time); a size whose store would take longer than --max-build seconds
 * (default 240, extrapolated from the smaller sizes as n x vertices) is skipped, and
 * the run says so.
 * And synthetic point sets: samples of a bent sheet in R^3 with 1 % jitter, their
 * distances stretched at random by up to 3 % (no exact embedding), weights in
 * [0.5, 1].
 *
 * Each solver runs geob_lsmds from the same geob_cmds start with rel_tol 1e-9, the
 * default grad_tol and at most --max-seconds (default 60; the progress callback then
 * cancels); the fastest of --repeat runs (default 3; one once a run takes 10 s) counts,
 * each started 0.25 s after the last (OpenBLAS's threads spin for a while after a call
 * and slow an OpenMP team on 2 cores). Printed per solver: iterations, stress
 * evaluations, seconds, final normalised stress, and the seconds to reach within 1e-3
 * (relative) of the best stress either found (SMACOF's include forming V+); the curve
 * of stress against time of every run goes to --csv (problem, solver, iteration,
 * seconds, stress) and, where matplotlib is importable, plot_solvers.py draws it into
 * --png.
 *
 * scikit-learn: where `--python` (default python3, else /usr/bin/python3) imports
 * sklearn, sklearn_smacof.py runs sklearn.manifold.smacof on the unweighted problem
 * (finite dissimilarities only, n <= --sklearn-max-n, default 2000) from the same
 * start; geobound's time (L-BFGS and SMACOF, unweighted, in this run) to reach
 * sklearn's final stress is printed as a ratio to sklearn's time. Both sides measure
 * E = sum_{i<j} (delta_ij - d_ij)^2: the script recomputes it from sklearn's returned
 * X (see sklearn_smacof.py for sklearn's own definition).
 * Data pass through raw little-endian float64 files with a one-line text header.
 */
#include "cmds/cmds.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

enum { MAX_LIST = 16, MAX_CURVE = 200000 };

typedef struct settings {
    const char *shared, *cache, *csv, *png, *python, *scripts;
    const char *meshes[MAX_LIST];
    int n_meshes;
    size_t sizes[MAX_LIST];
    int n_sizes, k, synthetic, sklearn, repeat;
    double max_seconds, max_build;
    size_t sklearn_max_n;
} settings;

/* A problem: n by n dissimilarities and weights (weight NULL: none given). */
typedef struct problem {
    char name[128];
    size_t n;
    double *delta, *weight;
    int finite; /* no infinite delta: the unweighted problem exists */
} problem;

/* ---- float64 files: "f64 ROWS COLS\n" then ROWS x COLS little-endian doubles ------ */

static int write_f64(const char *path, const double *a, size_t rows, size_t cols)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    fprintf(f, "f64 %zu %zu\n", rows, cols);
    unsigned char b[8];
    for (size_t i = 0; i < rows * cols; i++) {
        uint64_t u;
        memcpy(&u, &a[i], 8);
        for (int j = 0; j < 8; j++)
            b[j] = (unsigned char)(u >> (8 * j));
        fwrite(b, 1, 8, f);
    }
    return fclose(f) == 0 ? 0 : -1;
}

/* rows x cols from path into a new array, or NULL. */
static double *read_f64(const char *path, size_t rows, size_t cols)
{
    FILE *f = fopen(path, "rb");
    size_t r = 0, c = 0;
    if (!f)
        return NULL;
    double *a = NULL;
    if (fscanf(f, "f64 %zu %zu", &r, &c) == 2 && fgetc(f) == '\n' && r == rows && c == cols) {
        a = malloc(rows * cols * sizeof *a);
        unsigned char b[8];
        for (size_t i = 0; a && i < rows * cols; i++) {
            if (fread(b, 1, 8, f) != 8) {
                free(a);
                a = NULL;
                break;
            }
            uint64_t u = 0;
            for (int j = 0; j < 8; j++)
                u |= (uint64_t)b[j] << (8 * j);
            memcpy(&a[i], &u, 8);
        }
    }
    fclose(f);
    return a;
}

/* ---- problems ------------------------------------------------------------------------ */

static void check_finite(problem *p)
{
    p->finite = 1;
    for (size_t i = 0; i < p->n * p->n && p->finite; i++)
        p->finite = isfinite(p->delta[i]);
}

/* The store of the first n farthest-point samples of a mesh, from the cache or built
 * (and cached); 0 on success. *seconds: the build time (0 from the cache). */
static int mesh_problem(const settings *s, const geob_mesh *mesh, const char *mesh_name, size_t n,
                        problem *p, double *seconds)
{
    char dpath[4096], wpath[4096], tpath[4096];
    snprintf(p->name, sizeof p->name, "%s n=%zu", mesh_name, n);
    snprintf(dpath, sizeof dpath, "%s/%s-%zu-delta.f64", s->cache, mesh_name, n);
    snprintf(wpath, sizeof wpath, "%s/%s-%zu-weight.f64", s->cache, mesh_name, n);
    snprintf(tpath, sizeof tpath, "%s/%s-%zu-seconds.txt", s->cache, mesh_name, n);
    p->n = n;
    *seconds = 0;
    p->delta = read_f64(dpath, n, n);
    p->weight = read_f64(wpath, n, n);
    if (p->delta && p->weight) {
        FILE *t = fopen(tpath, "r"); /* how long the cached store took to build */
        if (t && fscanf(t, "%lf", seconds) != 1)
            *seconds = 0;
        if (t)
            fclose(t);
        check_finite(p);
        return 0;
    }
    free(p->delta);
    free(p->weight);
    p->delta = p->weight = NULL;
    geob_id *samples = malloc(n * sizeof *samples);
    geob_dissim *dissim = NULL;
    double t0 = geob_seconds();
    if (geob_sample_farthest(mesh, n, 1, NULL, samples, NULL) ||
        geob_dissim_create(mesh, samples, n, NULL, 0, &dissim)) {
        printf("%s: %s\n", p->name, geob_errmsg());
        free(samples);
        return -1;
    }
    *seconds = geob_seconds() - t0;
    p->delta = malloc(n * n * sizeof *p->delta);
    p->weight = malloc(n * n * sizeof *p->weight);
    memcpy(p->delta, geob_dissim_delta(dissim), n * n * sizeof *p->delta);
    memcpy(p->weight, geob_dissim_weight(dissim), n * n * sizeof *p->weight);
    geob_dissim_free(dissim);
    free(samples);
    mkdir(s->cache, 0755);
    FILE *t = fopen(tpath, "w");
    if (write_f64(dpath, p->delta, n, n) || write_f64(wpath, p->weight, n, n) || !t ||
        fprintf(t, "%.3f\n", *seconds) < 0)
        printf("(could not cache %s)\n", dpath);
    if (t)
        fclose(t);
    check_finite(p);
    return 0;
}

/* n samples of the sheet z = 0.4 sin(1.3 u) cos(v) with 1 % jitter; distances
 * stretched by up to 3 %; weights in [0.5, 1]. */
static problem synthetic_problem(size_t n, uint64_t seed)
{
    problem p = {.n = n, .finite = 1};
    snprintf(p.name, sizeof p.name, "sheet+noise n=%zu", n);
    double *pts = malloc(n * 3 * sizeof *pts);
    p.delta = malloc(n * n * sizeof *p.delta);
    p.weight = malloc(n * n * sizeof *p.weight);
    for (size_t i = 0; i < n; i++) {
        double u = 2.0 * cmds_random(&seed), v = 1.2 * cmds_random(&seed);
        double at[3] = {u, v, 0.4 * sin(1.3 * u) * cos(v)};
        for (int c = 0; c < 3; c++)
            pts[i * 3 + c] = at[c] + 0.01 * cmds_random(&seed);
    }
    for (size_t i = 0; i < n; i++) {
        p.delta[i * n + i] = p.weight[i * n + i] = 0;
        for (size_t j = i + 1; j < n; j++) {
            double d2 = 0;
            for (int c = 0; c < 3; c++)
                d2 += (pts[i * 3 + c] - pts[j * 3 + c]) * (pts[i * 3 + c] - pts[j * 3 + c]);
            p.delta[i * n + j] = p.delta[j * n + i] = sqrt(d2) * (1 + 0.03 * cmds_random(&seed));
            p.weight[i * n + j] = p.weight[j * n + i] = 0.75 + 0.25 * cmds_random(&seed);
        }
    }
    free(pts);
    return p;
}

/* ---- runs ---------------------------------------------------------------------------- */

/* The stress against time of one run, from the progress callback. */
typedef struct curve {
    double t0, limit;
    int n;
    double *seconds, *stress;
} curve;

static int on_progress(void *user, const geob_progress *pr)
{
    curve *c = user;
    double t = geob_seconds() - c->t0;
    if (c->n < MAX_CURVE) {
        c->seconds[c->n] = t;
        c->stress[c->n] = pr->stress;
        c->n++;
    }
    return t > c->limit;
}

typedef struct run {
    const char *solver;
    geob_stress_report report;
    curve curve;
    int canceled;
} run;

/* OpenBLAS's threads spin for about 0.1 s after a call (classical MDS, SMACOF's V+)
 * and slow an OpenMP team down meanwhile on 2 cores: let them sleep before a run. */
static void settle(void)
{
    struct timespec pause = {.tv_sec = 0, .tv_nsec = 250000000};
    nanosleep(&pause, NULL);
}

static void run_solver(const problem *p, const double *weight, geob_solver solver,
                       const double *start, int k, double limit, run *r)
{
    settle();
    r->solver = solver == GEOB_SOLVER_SMACOF ? "SMACOF" : "L-BFGS";
    r->curve = (curve){.limit = limit,
                       .seconds = malloc(MAX_CURVE * sizeof(double)),
                       .stress = malloc(MAX_CURVE * sizeof(double))};
    double *x = malloc(p->n * (size_t)k * sizeof *x);
    memcpy(x, start, p->n * (size_t)k * sizeof *x);
    geob_stress_options o;
    geob_stress_options_init(&o);
    o.solver = solver;
    o.rel_tol = 1e-9;
    o.max_iter = 0;
    o.progress = on_progress;
    o.progress_user = &r->curve;
    geob_stress_report_init(&r->report);
    r->curve.t0 = geob_seconds();
    geob_status st = geob_lsmds(p->delta, weight, p->n, p->n, k, &o, x, &r->report);
    r->canceled = st == GEOB_ECANCELED;
    if (st && !r->canceled)
        printf("%s %s: %s\n", p->name, r->solver, geob_errmsg());
    free(x);
}

static void run_free(run *r)
{
    free(r->curve.seconds);
    free(r->curve.stress);
}

/* The fastest of `repeat` runs (fewer once a run takes over 10 s): the machine is
 * shared, and a run's time is only as good as the cores it got. */
static void best_run(const problem *p, const double *weight, geob_solver solver,
                     const double *start, int k, const settings *s, run *best)
{
    run_solver(p, weight, solver, start, k, s->max_seconds, best);
    for (int r = 1; r < s->repeat && best->report.seconds < 10; r++) {
        run again = {0};
        run_solver(p, weight, solver, start, k, s->max_seconds, &again);
        if (again.report.seconds < best->report.seconds) {
            run_free(best);
            *best = again;
        } else {
            run_free(&again);
        }
    }
}

/* Seconds until the run's stress is at most `target`, or INFINITY. */
static double time_to(const run *r, double target)
{
    for (int i = 0; i < r->curve.n; i++)
        if (r->curve.stress[i] <= target)
            return r->curve.seconds[i];
    return INFINITY;
}

static void write_curves(FILE *csv, const char *problem_name, const run *runs, int n_runs)
{
    for (int r = 0; csv && r < n_runs; r++)
        for (int i = 0; i < runs[r].curve.n; i++)
            fprintf(csv, "%s,%s,%d,%.6f,%.17g\n", problem_name, runs[r].solver, i + 1,
                    runs[r].curve.seconds[i], runs[r].curve.stress[i]);
}

static void print_runs(const problem *p, const run *runs, int n_runs, const char *label)
{
    double best = INFINITY;
    for (int r = 0; r < n_runs; r++)
        best = fmin(best, runs[r].report.stress);
    double t_lbfgs = time_to(&runs[0], best * (1 + 1e-3));
    for (int r = 0; r < n_runs; r++) {
        const geob_stress_report *rep = &runs[r].report;
        double t = time_to(&runs[r], best * (1 + 1e-3));
        printf("%-34s %-8s %-8s %6d %6d %9.3f %12.6g %10.3f %8.2fx%s\n", p->name, label,
               runs[r].solver, rep->iterations, rep->evaluations, rep->seconds,
               rep->normalized_stress, t, t / t_lbfgs, runs[r].canceled ? " (time cap)" : "");
    }
}

/* sklearn on the unweighted problem; prints the comparison. */
static void run_sklearn(const settings *s, const problem *p, const double *start, int k,
                        const run *unweighted)
{
    char dpath[4096], xpath[4096], opath[4096], cmd[16384], line[1024];
    snprintf(dpath, sizeof dpath, "%s/sk-delta.f64", s->cache);
    snprintf(xpath, sizeof xpath, "%s/sk-init.f64", s->cache);
    snprintf(opath, sizeof opath, "%s/sk-out.f64", s->cache);
    mkdir(s->cache, 0755);
    if (write_f64(dpath, p->delta, p->n, p->n) || write_f64(xpath, start, p->n, (size_t)k)) {
        printf("(sklearn: cannot write to %s)\n", s->cache);
        return;
    }
    snprintf(cmd, sizeof cmd, "'%s' '%s/sklearn_smacof.py' '%s' '%s' '%s'", s->python, s->scripts,
             dpath, xpath, opath);
    FILE *pipe = popen(cmd, "r");
    double stress = NAN, seconds = NAN, own = NAN;
    int iterations = 0;
    char version[64] = "?";
    while (pipe && fgets(line, sizeof line, pipe)) {
        if (sscanf(line,
                   "result stress %lf seconds %lf iterations %d sklearn_stress %lf "
                   "version %63s",
                   &stress, &seconds, &iterations, &own, version) == 5)
            continue;
        printf("    sklearn_smacof.py: %s", line);
    }
    if (!pipe || pclose(pipe) != 0 || isnan(stress)) {
        printf("(sklearn run failed: %s)\n", cmd);
        return;
    }
    printf("%-34s %-8s %-8s %6d %6s %9.3f %12.6g  (sklearn %s; its own reported stress "
           "%.10g, at the iterate before its last)\n",
           p->name, "unweigh.", "sklearn", iterations, "-", seconds, stress, version, own);
    for (int r = 0; r < 2; r++) {
        double t = time_to(&unweighted[r], stress);
        if (isfinite(t))
            printf("    geobound %-7s reaches sklearn's final stress %.10g in %.3f s: %.3fx "
                   "sklearn's %.3f s\n",
                   unweighted[r].solver, stress, t, t / seconds, seconds);
        else
            printf("    geobound %-7s does not reach sklearn's final stress %.10g (its own "
                   "final: %.10g)\n",
                   unweighted[r].solver, stress, unweighted[r].report.stress);
    }
}

/* Both solvers on one problem, weighted (and unweighted where it exists). */
static void bench_problem(const settings *s, problem *p, FILE *csv)
{
    const int k = s->k;
    double *start = malloc(p->n * (size_t)k * sizeof *start);
    if (geob_cmds(p->delta, p->n, p->n, k, GEOB_CMDS_AUTO, start, NULL)) {
        printf("%s: cmds: %s\n", p->name, geob_errmsg());
        free(start);
        return;
    }
    run runs[2] = {0};
    best_run(p, p->weight, GEOB_SOLVER_LBFGS, start, k, s, &runs[0]);
    best_run(p, p->weight, GEOB_SOLVER_SMACOF, start, k, s, &runs[1]);
    print_runs(p, runs, 2, "weighted");
    write_curves(csv, p->name, runs, 2);
    if (p->finite) {
        run plain[2] = {0};
        char name[160];
        snprintf(name, sizeof name, "%s unweighted", p->name);
        best_run(p, NULL, GEOB_SOLVER_LBFGS, start, k, s, &plain[0]);
        best_run(p, NULL, GEOB_SOLVER_SMACOF, start, k, s, &plain[1]);
        print_runs(p, plain, 2, "unweigh.");
        write_curves(csv, name, plain, 2);
        if (s->sklearn && p->n <= s->sklearn_max_n)
            run_sklearn(s, p, start, k, plain);
        run_free(&plain[0]);
        run_free(&plain[1]);
    }
    run_free(&runs[0]);
    run_free(&runs[1]);
    free(start);
}

static void print_header(void)
{
    printf("%-34s %-8s %-8s %6s %6s %9s %12s %10s %9s\n", "problem", "weights", "solver", "iters",
           "evals", "seconds", "norm.stress", "t(1e-3) s", "vs L-BFGS");
}

static void bench_mesh(const settings *s, const char *mesh_name, FILE *csv)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/data/meshes/%s", s->shared, mesh_name);
    geob_mesh *mesh = NULL;
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* scans have a few non-manifold vertices */
    if (geob_mesh_read(path, &mo, &mesh)) {
        printf("(%s: %s; skipped)\n", path, geob_errmsg());
        return;
    }
    size_t verts = geob_mesh_n_verts(mesh);
    double per_unit = 0; /* seconds per sample x vertex of a store built here */
    for (int i = 0; i < s->n_sizes; i++) {
        size_t n = s->sizes[i];
        double guess = per_unit * (double)n * (double)verts;
        char cached[4096];
        snprintf(cached, sizeof cached, "%s/%s-%zu-delta.f64", s->cache, mesh_name, n);
        struct stat info;
        if (stat(cached, &info) == 0)
            guess = 0; /* in the cache: no build */
        if (n > verts || guess > s->max_build) {
            printf("(%s n=%zu skipped: %s)\n", mesh_name, n,
                   n > verts ? "more samples than "
                               "vertices"
                             : "the store would take too long");
            if (n <= verts)
                printf("(estimated %.0f s from the smaller sizes, over --max-build %.0f s)\n",
                       guess, s->max_build);
            continue;
        }
        problem p = {0};
        double built;
        if (mesh_problem(s, mesh, mesh_name, n, &p, &built))
            continue;
        if (built > 0) {
            per_unit = built / ((double)n * (double)verts);
            printf("(%s: store built in %.1f s, %zu mesh component(s); cached in %s)\n", p.name,
                   built, geob_mesh_n_components(mesh), s->cache);
        }
        bench_problem(s, &p, csv);
        free(p.delta);
        free(p.weight);
    }
    geob_mesh_free(mesh);
}

/* Whether `python` imports `module`. */
static int python_has(const char *python, const char *module)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "'%s' -c 'import %s' > /dev/null 2>&1", python, module);
    return system(cmd) == 0;
}

static int parse_list(char *text, const char **items)
{
    int n = 0;
    for (char *t = strtok(text, ","); t && n < MAX_LIST; t = strtok(NULL, ","))
        items[n++] = t;
    return n;
}

static void script_dir(char *out, size_t size)
{
    const char *file = __FILE__, *slash = strrchr(file, '/');
    snprintf(out, size, "%.*s", slash ? (int)(slash - file) : 1, slash ? file : ".");
}

int main(int argc, char **argv)
{
    static char scripts[4096];
    script_dir(scripts, sizeof scripts);
    setvbuf(stdout, NULL, _IOLBF, 0); /* progress shows when piped to a file */
    settings s = {.shared = "../shared",
                  .cache = "/tmp/geob-bench-cache",
                  .csv = "solvers.csv",
                  .png = "solvers.png",
                  .python = NULL,
                  .scripts = scripts,
                  .meshes = {"igea.ply", "demosthenes_photoscan_lowres.ply",
                             "stanford_bun000_rangescan.ply"},
                  .n_meshes = 3,
                  .sizes = {500, 1000, 2000, 4000},
                  .n_sizes = 4,
                  .k = 3,
                  .synthetic = 1,
                  .sklearn = 1,
                  .repeat = 3,
                  .max_seconds = 60,
                  .max_build = 240,
                  .sklearn_max_n = 2000};
    for (int a = 1; a < argc; a++) {
        const char *opt = argv[a], *val = a + 1 < argc ? argv[a + 1] : NULL;
        int used = 1;
        if (strcmp(opt, "--shared") == 0 && val)
            s.shared = val;
        else if (strcmp(opt, "--cache") == 0 && val)
            s.cache = val;
        else if (strcmp(opt, "--csv") == 0 && val)
            s.csv = val;
        else if (strcmp(opt, "--png") == 0 && val)
            s.png = val;
        else if (strcmp(opt, "--python") == 0 && val)
            s.python = val;
        else if (strcmp(opt, "--scripts") == 0 && val)
            s.scripts = val;
        else if (strcmp(opt, "--meshes") == 0 && val)
            s.n_meshes = parse_list(argv[a + 1], s.meshes);
        else if (strcmp(opt, "--sizes") == 0 && val) {
            const char *items[MAX_LIST];
            s.n_sizes = parse_list(argv[a + 1], items);
            for (int i = 0; i < s.n_sizes; i++)
                s.sizes[i] = strtoul(items[i], NULL, 10);
        } else if (strcmp(opt, "--k") == 0 && val)
            s.k = atoi(val);
        else if (strcmp(opt, "--repeat") == 0 && val)
            s.repeat = atoi(val);
        else if (strcmp(opt, "--max-seconds") == 0 && val)
            s.max_seconds = atof(val);
        else if (strcmp(opt, "--max-build") == 0 && val)
            s.max_build = atof(val);
        else if (strcmp(opt, "--sklearn-max-n") == 0 && val)
            s.sklearn_max_n = strtoul(val, NULL, 10);
        else if (strcmp(opt, "--no-synthetic") == 0)
            s.synthetic = 0, used = 0;
        else if (strcmp(opt, "--no-sklearn") == 0)
            s.sklearn = 0, used = 0;
        else {
            fprintf(stderr,
                    "usage: bench_solvers [--shared DIR] [--meshes a.ply,b.ply] [--sizes "
                    "N,N] [--k K] [--max-seconds S] [--max-build S] [--cache DIR] [--csv FILE] "
                    "[--png FILE] [--python EXE] [--scripts DIR] [--sklearn-max-n N] [--repeat N] "
                    "[--no-synthetic] [--no-sklearn]\n");
            return 2;
        }
        a += used;
    }
    if (!s.python)
        s.python = python_has("python3", "sklearn") ? "python3" : "/usr/bin/python3";
    if (s.sklearn && !python_has(s.python, "sklearn")) {
        printf("(sklearn not importable by %s: its comparison is skipped)\n", s.python);
        s.sklearn = 0;
    }

    FILE *csv = fopen(s.csv, "w");
    if (csv)
        fprintf(csv, "problem,solver,iteration,seconds,stress\n");
    printf("bench_solvers: k = %d, rel_tol 1e-9, grad_tol 1e-7, at most %.0f s a run; "
           "t(1e-3): seconds to within 1e-3 of the best stress of the two\n",
           s.k, s.max_seconds);
    print_header();
    for (int m = 0; m < s.n_meshes; m++)
        bench_mesh(&s, s.meshes[m], csv);
    for (int i = 0; s.synthetic && i < s.n_sizes; i++) {
        problem p = synthetic_problem(s.sizes[i], 5 + s.sizes[i]);
        bench_problem(&s, &p, csv);
        free(p.delta);
        free(p.weight);
    }
    if (csv && fclose(csv) == 0) {
        printf("curves: %s\n", s.csv);
        char cmd[16384];
        snprintf(cmd, sizeof cmd, "'%s' '%s/plot_solvers.py' '%s' '%s'", s.python, s.scripts, s.csv,
                 s.png);
        if (python_has(s.python, "matplotlib") && system(cmd) == 0)
            printf("plot: %s\n", s.png);
        else
            printf("(no plot: matplotlib not importable by %s, or the plot failed)\n", s.python);
    }
    return 0;
}
