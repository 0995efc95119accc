/*
 * Form building at the paper's largest setting: the seconds and share of each stage,
 * the peak memory, and the build time as a ratio to n_P fast-marching passes on the
 * same threads, measured in the same run.
 *
 *   bench_build [MESH] [--shared DIR] [--subdivide S] [--samples N] [--threads T]
 *               [--passes M] [--sweep] [--write-mesh OUT.ply]
 *
 * --write-mesh writes the mesh it would build (the subdivided one) as PLY and stops:
 * the input of a build elsewhere, on MPI ranks (docs/distributed.md).
 * Default mesh: DIR/data/meshes/makehuman_body.ply (default ../shared) subdivided
 * twice at edge midpoints (214,050 vertices), 3,707 samples, 2 threads. The passes
 * baseline marches from M of the form's samples (default min(n_P, 400); 0 = all n_P)
 * over the whole mesh, as the geodesic stage did before its rows stopped past the
 * samples they serve (docs/performance.md), and scales the time to n_P.
 * --sweep builds at three mesh sizes (makehuman_body subdivided 0, 1, 2 times, or MESH
 * as given and subdivided once and twice) and three sample counts, and fits how the
 * build time grows with each (the exponent of a least-squares line in log-log).
 *
 * Stage times come from the progress reports: a stage runs from its first report to
 * the next stage's first, so each boundary is off by at most one pacer interval or one
 * march. Peak memory is the process's maximum resident set after the build. CPU
 * seconds (all threads) are printed beside the wall clock: on a shared machine the
 * steadier figure, and the one the growth fit of --sweep reports in brackets.
 */
#include "fmm/fmm.h"
#include "shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

enum { N_STAGES = 9 };

/* CPU seconds of the process, all threads: on a loaded machine a steadier measure
 * than the wall clock. */
static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

/* The wall and CPU time of each stage's first report. */
typedef struct stage_clock {
    double t0, c0, first[N_STAGES], cpu[N_STAGES];
} stage_clock;

static int note_stage(void *user, const geob_progress *p)
{
    stage_clock *c = user;
    if ((int)p->stage > 0 && (int)p->stage < N_STAGES && !(c->first[p->stage] > 0)) {
        c->first[p->stage] = geob_seconds() - c->t0;
        c->cpu[p->stage] = cpu_seconds() - c->c0;
    }
    return 0;
}

static const char *stage_label(int s)
{
    switch (s) {
    case GEOB_STAGE_FILL: return "fill";
    case GEOB_STAGE_SAMPLE: return "sampling";
    case GEOB_STAGE_DISSIM: return "geodesics";
    case GEOB_STAGE_CMDS: return "classical MDS";
    case GEOB_STAGE_LSMDS: return "least squares";
    case GEOB_STAGE_VERTICES: return "vertices";
    }
    return "other";
}

static double peak_rss_gib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss * 1024.0 / (double)(1u << 30); /* ru_maxrss in KiB */
}

/* Seconds for n_P full passes on `threads` threads, from m of them. */
static double time_passes(const geob_mesh *mesh, const geob_id *samples, size_t n_samples, size_t m,
                          int threads)
{
    if (m == 0 || m > n_samples)
        m = n_samples;
    double *dist = malloc(m * n_samples * sizeof *dist);
    double *weight = malloc(m * n_samples * sizeof *weight);
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    o.n_threads = threads;
    o.stop_at_targets = 0;
    double t = NAN;
    if (dist && weight) {
        /* every (n_samples / m)-th sample, so the sources spread as the samples do */
        geob_id *src = malloc(m * sizeof *src);
        for (size_t i = 0; src && i < m; i++)
            src[i] = samples[i * n_samples / m];
        double t0 = geob_seconds();
        if (src && fmm_many(mesh, src, m, samples, n_samples, &o, dist, n_samples, weight,
                            n_samples, NULL, NULL) == GEOB_OK)
            t = (geob_seconds() - t0) * (double)n_samples / (double)m;
        free(src);
    }
    free(dist);
    free(weight);
    return t;
}

/* One build; its total seconds (NAN on failure), and optionally the passes ratio. */
static double bench_one(const char *name, const geob_mesh *mesh, size_t n_samples, int threads,
                        size_t passes, bool with_passes, double *cpu_out)
{
    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = n_samples;
    fo.n_threads = threads;
    stage_clock clock = {0};
    fo.progress = note_stage;
    fo.progress_user = &clock;
    geob_form *form = NULL;
    clock.t0 = geob_seconds();
    clock.c0 = cpu_seconds();
    geob_status st = geob_form_build(mesh, &fo, &form);
    double total = geob_seconds() - clock.t0, total_cpu = cpu_seconds() - clock.c0;
    if (st) {
        printf("%s: build failed: %s\n", name, geob_errmsg());
        return NAN;
    }
    geob_stress_report rep;
    geob_stress_report_init(&rep);
    geob_form_report(form, &rep);
    if (cpu_out)
        *cpu_out = total_cpu;
    printf("\n%s: %zu vertices, %zu samples, %d threads: %.2f s (%.2f CPU s), peak %.2f GiB, "
           "normalised stress %.6g\n",
           name, geob_mesh_n_verts(mesh), n_samples, threads, total, total_cpu, peak_rss_gib(),
           rep.normalized_stress);
    /* stages in pipeline order; each ends where the next one that reported begins */
    static const int order[] = {GEOB_STAGE_FILL, GEOB_STAGE_SAMPLE, GEOB_STAGE_DISSIM,
                                GEOB_STAGE_CMDS, GEOB_STAGE_LSMDS,  GEOB_STAGE_VERTICES};
    enum { N_ORDER = sizeof order / sizeof order[0] };
    double start[N_ORDER], cstart[N_ORDER];
    for (int i = 0; i < N_ORDER; i++) {
        start[i] = clock.first[order[i]] > 0 ? clock.first[order[i]] : -1;
        cstart[i] = clock.cpu[order[i]];
    }
    start[0] = cstart[0] = 0.0; /* the fill runs first, from the call on */
    printf("  %-14s %8s %7s %10s %7s\n", "stage", "wall s", "share", "CPU s", "share");
    for (int i = 0; i < N_ORDER; i++) {
        if (!(start[i] >= 0))
            continue;
        double end = total, cend = total_cpu;
        for (int j = i + 1; j < N_ORDER; j++)
            if (start[j] >= 0) {
                end = start[j];
                cend = cstart[j];
                break;
            }
        printf("  %-14s %8.2f %6.1f%% %10.2f %6.1f%%\n", stage_label(order[i]), end - start[i],
               100 * (end - start[i]) / total, cend - cstart[i],
               100 * (cend - cstart[i]) / total_cpu);
    }
    if (with_passes) {
        double c0 = cpu_seconds();
        double t =
            time_passes(geob_form_mesh(form), geob_form_samples(form), n_samples, passes, threads);
        size_t m = passes && passes < n_samples ? passes : n_samples;
        double c = (cpu_seconds() - c0) * (double)n_samples / (double)m;
        printf("  n_P passes     %8.2f s (%.2f CPU s; %zu full marches on %d threads%s)\n"
               "  build / passes = %.2f wall, %.2f CPU\n",
               t, c, n_samples, threads, m < n_samples ? ", scaled from a subset" : "", total / t,
               total_cpu / c);
    }
    geob_form_free(form);
    return total;
}

/* Exponent b of t = a x^b, least squares in log-log. */
static double fit_exponent(const double *x, const double *t, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double lx = log(x[i]), ly = log(t[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

int main(int argc, char **argv)
{
    const char *shared = "../shared", *path = NULL, *write_mesh = NULL;
    int subdiv = -1, threads = 2;
    size_t n_samples = 3707, passes = 400;
    bool sweep = false;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--shared") == 0 && a + 1 < argc)
            shared = argv[++a];
        else if (strcmp(argv[a], "--subdivide") == 0 && a + 1 < argc)
            subdiv = atoi(argv[++a]);
        else if (strcmp(argv[a], "--samples") == 0 && a + 1 < argc)
            n_samples = (size_t)strtoull(argv[++a], NULL, 10);
        else if (strcmp(argv[a], "--threads") == 0 && a + 1 < argc)
            threads = atoi(argv[++a]);
        else if (strcmp(argv[a], "--passes") == 0 && a + 1 < argc)
            passes = (size_t)strtoull(argv[++a], NULL, 10);
        else if (strcmp(argv[a], "--sweep") == 0)
            sweep = true;
        else if (strcmp(argv[a], "--write-mesh") == 0 && a + 1 < argc)
            write_mesh = argv[++a];
        else if (argv[a][0] != '-' && !path)
            path = argv[a];
        else {
            fprintf(stderr,
                    "usage: bench_build [MESH] [--shared DIR] [--subdivide S] "
                    "[--samples N] [--threads T] [--passes M] [--sweep] [--write-mesh OUT.ply]\n");
            return 2;
        }
    }
    char def[4096];
    if (!path) {
        snprintf(def, sizeof def, "%s/data/meshes/makehuman_body.ply", shared);
        path = def;
        if (subdiv < 0)
            subdiv = sweep ? 0 : 2;
    }
    if (subdiv < 0)
        subdiv = 0;
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    if (geob_mesh_read(path, &mo, &mesh) != GEOB_OK) {
        printf("%s: %s\n", path, geob_errmsg());
        return 1;
    }
    for (int s = 0; s < subdiv; s++) {
        geob_mesh *fine = shape_subdivide(mesh, &mo);
        geob_mesh_free(mesh);
        if (!(mesh = fine)) {
            printf("subdividing failed: %s\n", geob_errmsg());
            return 1;
        }
    }
    printf("bench_build: %s subdivided %d times; peak before building %.2f GiB\n", path, subdiv,
           peak_rss_gib());
    if (write_mesh) {
        /* the mesh benched, for a build elsewhere (geobound_mpi build: docs/distributed.md) */
        geob_status st = geob_mesh_write_ply(mesh, write_mesh, NULL);
        printf("%s: %s\n", write_mesh, st ? geob_errmsg() : "written");
        geob_mesh_free(mesh);
        return st ? 1 : 0;
    }
    if (!sweep) {
        bench_one("build", mesh, n_samples, threads, passes, true, NULL);
        geob_mesh_free(mesh);
        return 0;
    }

    /* vertices: this mesh and two subdivisions, at n_samples */
    double nv[3], tv[3], cv[3], ns[3], ts[3], cs[3];
    geob_mesh *level = mesh;
    for (int i = 0; i < 3; i++) {
        if (i > 0) {
            geob_mesh *fine = shape_subdivide(level, &mo);
            if (level != mesh)
                geob_mesh_free(level);
            if (!(level = fine)) {
                printf("subdividing failed: %s\n", geob_errmsg());
                return 1;
            }
        }
        char name[64];
        snprintf(name, sizeof name, "vertices %d", i);
        nv[i] = (double)geob_mesh_n_verts(level);
        tv[i] = bench_one(name, level, n_samples, threads, passes, i == 2, &cv[i]);
    }
    /* samples: n_samples / 4, / 2, and n_samples on the finest mesh */
    for (int i = 0; i < 3; i++) {
        char name[64];
        size_t m = n_samples >> (2 - i);
        snprintf(name, sizeof name, "samples %d", i);
        ns[i] = (double)m;
        ts[i] = i == 2 ? tv[2] : bench_one(name, level, m, threads, passes, false, &cs[i]);
        if (i == 2)
            cs[i] = cv[2];
    }
    printf("\ngrowth, wall (CPU): time ~ n_verts^%.2f (%.2f) at %zu samples (%.0f..%.0f "
           "vertices), ~ n_samples^%.2f (%.2f) at %.0f vertices (%.0f..%.0f samples)\n",
           fit_exponent(nv, tv, 3), fit_exponent(nv, cv, 3), n_samples, nv[0], nv[2],
           fit_exponent(ns, ts, 3), fit_exponent(ns, cs, 3), nv[2], ns[0], ns[2]);
    if (level != mesh)
        geob_mesh_free(level);
    geob_mesh_free(mesh);
    return 0;
}
