/*
 * geobound info MESH|FORM [--json]: the topology report of a mesh, with every problem
 * found (the mesh is read with keep_invalid, so that errors are listed, not just the
 * first); or, for a form file (recognised by its magic), what the form holds. --json:
 * one object, null for what is not finite, each problem with its ids and its line or
 * byte beside the message. Exits 1 when the mesh has errors or the form file is
 * damaged, so that scripts can use it as a check.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void print_text(const char *path, const geob_mesh *mesh)
{
    printf("%s\n", path);
    printf("  vertices              %zu\n", geob_mesh_n_verts(mesh));
    printf("  faces                 %zu\n", geob_mesh_n_faces(mesh));
    printf("  edges                 %zu\n", geob_mesh_n_edges(mesh));
    printf("  rim edges             %zu\n", geob_mesh_n_rim_edges(mesh));
    printf("  rim loops             %zu\n", geob_mesh_n_rim_loops(mesh));
    for (size_t l = 0; l < geob_mesh_n_rim_loops(mesh); l++) {
        if (l == 20) {
            printf("    ... and %zu more loops\n", geob_mesh_n_rim_loops(mesh) - l);
            break;
        }
        geob_rim_loop loop;
        geob_mesh_rim_loop(mesh, l, &loop);
        printf("    loop %-4zu %6zu edges, length %.6g, from vertex %u%s\n", l, loop.n_edges,
               loop.length, loop.verts[0], loop.closed ? "" : " (open chain)");
    }
    printf("  components            %zu\n", geob_mesh_n_components(mesh));
    printf("  mean edge length      %.6g\n", geob_mesh_mean_edge_length(mesh));
    printf("  non-manifold edges    %zu\n", geob_mesh_n_nonmanifold_edges(mesh));
    printf("  non-manifold vertices %zu\n", geob_mesh_n_nonmanifold_vertices(mesh));

    size_t n_problems = 0;
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++)
        n_problems += geob_mesh_problem_count(mesh, (geob_problem_kind)k);
    if (n_problems == 0) {
        printf("  problems              none\n");
        return;
    }
    size_t n_errors = geob_mesh_n_errors(mesh);
    printf("  problems              %zu (%zu error%s)\n", n_problems, n_errors,
           n_errors == 1 ? "" : "s");
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++) {
        size_t count = geob_mesh_problem_count(mesh, (geob_problem_kind)k);
        if (count)
            printf("    %-26s %zu\n", geob_problem_kind_name((geob_problem_kind)k), count);
    }
    size_t shown[GEOB_PROBLEM_KIND_COUNT] = {0};
    for (size_t i = 0; i < geob_mesh_n_problems(mesh); i++) {
        geob_problem p;
        geob_mesh_problem(mesh, i, &p);
        printf("  %-7s %s\n", p.is_error ? "error" : "warning", p.message);
        shown[p.kind]++;
    }
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++) {
        size_t count = geob_mesh_problem_count(mesh, (geob_problem_kind)k);
        if (count > shown[k])
            printf("  ... and %zu more %s\n", count - shown[k],
                   geob_problem_kind_name((geob_problem_kind)k));
    }
}

/* A JSON number, or null where it is not finite (JSON has no inf or nan). */
static void json_number(double x)
{
    if (isfinite(x))
        printf("%.9g", x);
    else
        printf("null");
}

/* An id, or null for GEOB_NONE. */
static void json_id(geob_id id)
{
    if (id == GEOB_NONE)
        printf("null");
    else
        printf("%u", id);
}

/* Where in the file a problem is: the reader's messages start "PATH: line N: " or
 * "PATH: byte N: " (mesh_loc_format); false for a problem of the whole mesh. */
static bool problem_place(const char *path, const char *message, const char **unit,
                          unsigned long long *at)
{
    size_t n = strlen(path);
    if (strncmp(message, path, n) != 0)
        return false;
    const char *p = message + n;
    if (strncmp(p, ": line ", 7) == 0)
        *unit = "line";
    else if (strncmp(p, ": byte ", 7) == 0)
        *unit = "byte";
    else
        return false;
    char *end;
    *at = strtoull(p + 7, &end, 10);
    return end != p + 7 && *end == ':';
}

/* A problem's ids under the names of what they are (geob_problem: element, other). */
static void json_problem_ids(const geob_problem *p)
{
    switch (p->kind) {
    case GEOB_PROBLEM_INDEX_RANGE:
    case GEOB_PROBLEM_DEGENERATE_FACE:
        printf(", \"face\": ");
        json_id(p->element);
        break;
    case GEOB_PROBLEM_REPEATED_VERTEX:
        printf(", \"face\": ");
        json_id(p->element);
        printf(", \"vertex\": ");
        json_id(p->other);
        break;
    case GEOB_PROBLEM_NONFINITE:
    case GEOB_PROBLEM_NONMANIFOLD_VERTEX:
    case GEOB_PROBLEM_UNREFERENCED_VERTEX:
        printf(", \"vertex\": ");
        json_id(p->element);
        break;
    case GEOB_PROBLEM_DUPLICATE_VERTEX:
        printf(", \"vertex\": ");
        json_id(p->element);
        printf(", \"same_as\": ");
        json_id(p->other);
        break;
    case GEOB_PROBLEM_NONMANIFOLD_EDGE:
        printf(", \"edge\": [");
        json_id(p->element);
        printf(", ");
        json_id(p->other);
        printf("]");
        break;
    case GEOB_PROBLEM_ORIENTATION:
        printf(", \"faces\": [");
        json_id(p->element);
        printf(", ");
        json_id(p->other);
        printf("]");
        break;
    case GEOB_PROBLEM_SHORT_FACE:
    case GEOB_PROBLEM_KIND_COUNT: break;
    }
}

static void print_json(const char *path, const geob_mesh *mesh)
{
    size_t n_loops = geob_mesh_n_rim_loops(mesh);
    printf("{\"file\": ");
    cli_json_string(stdout, path);
    printf(", \"vertices\": %zu, \"faces\": %zu, \"edges\": %zu, \"rim_edges\": %zu, "
           "\"rim_loops\": %zu",
           geob_mesh_n_verts(mesh), geob_mesh_n_faces(mesh), geob_mesh_n_edges(mesh),
           geob_mesh_n_rim_edges(mesh), n_loops);
    printf(", \"rim_loop_edges\": [");
    for (size_t l = 0; l < n_loops; l++) {
        geob_rim_loop loop;
        geob_mesh_rim_loop(mesh, l, &loop);
        printf("%s%zu", l ? ", " : "", loop.n_edges);
    }
    printf("], \"rim_loop_lengths\": [");
    for (size_t l = 0; l < n_loops; l++) {
        geob_rim_loop loop;
        geob_mesh_rim_loop(mesh, l, &loop);
        printf("%s", l ? ", " : "");
        json_number(loop.length);
    }
    printf("], \"components\": %zu, \"non_manifold_edges\": %zu, \"non_manifold_vertices\": %zu, "
           "\"mean_edge_length\": ",
           geob_mesh_n_components(mesh), geob_mesh_n_nonmanifold_edges(mesh),
           geob_mesh_n_nonmanifold_vertices(mesh));
    json_number(geob_mesh_mean_edge_length(mesh));
    printf(", \"errors\": %zu, \"problem_counts\": {", geob_mesh_n_errors(mesh));
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++)
        printf("%s\"%s\": %zu", k ? ", " : "", geob_problem_kind_name((geob_problem_kind)k),
               geob_mesh_problem_count(mesh, (geob_problem_kind)k));
    printf("}, \"problems\": [");
    for (size_t i = 0; i < geob_mesh_n_problems(mesh); i++) {
        geob_problem p;
        geob_mesh_problem(mesh, i, &p);
        printf("%s{\"kind\": \"%s\", \"severity\": \"%s\"", i ? ", " : "",
               geob_problem_kind_name(p.kind), p.is_error ? "error" : "warning");
        json_problem_ids(&p);
        const char *unit;
        unsigned long long at;
        if (problem_place(path, p.message, &unit, &at))
            printf(", \"%s\": %llu", unit, at);
        printf(", \"message\": ");
        cli_json_string(stdout, p.message);
        printf("}");
    }
    printf("]}\n");
}

static const char *solver_name(geob_solver s)
{
    return s == GEOB_SOLVER_SMACOF ? "smacof" : "lbfgs";
}

static const char *stop_name(geob_stop_reason r)
{
    switch (r) {
    case GEOB_STOP_REL_DECREASE: return "relative decrease below rel_tol";
    case GEOB_STOP_GRADIENT: return "gradient below grad_tol";
    case GEOB_STOP_MAX_ITER: return "iteration cap";
    case GEOB_STOP_STALLED: return "no further decrease";
    }
    return "unknown";
}

static int info_form(const char *path, bool json)
{
    geob_form *form = NULL;
    geob_status st = geob_form_load(path, &form);
    if (st)
        return cli_fail_status(st, "info");
    const geob_mesh *mesh = geob_form_mesh(form);
    geob_form_options o;
    geob_form_options_init(&o);
    geob_form_options_used(form, &o);
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    const geob_fill *fill = geob_form_fill(form);
    size_t n_loops = fill ? geob_fill_n_loops(fill) : 0,
           n_filled = fill ? geob_fill_n_filled(fill) : 0;
    if (json) {
        char stress[32] = "null", normalized[32] = "null"; /* null: not finite */
        if (isfinite(r.stress))
            snprintf(stress, sizeof stress, "%.9g", r.stress);
        if (isfinite(r.normalized_stress))
            snprintf(normalized, sizeof normalized, "%.9g", r.normalized_stress);
        printf("{\"file\": ");
        cli_json_string(stdout, path);
        printf(", \"kind\": \"form\", \"vertices\": %zu, \"faces\": %zu, \"rim_edges\": %zu, "
               "\"rim_loops\": %zu, \"components\": %zu, \"samples\": %zu, \"dim\": %d, "
               "\"solver\": \"%s\", \"seed\": %llu, \"iterations\": %d, \"evaluations\": %d, "
               "\"stress\": %s, \"normalized_stress\": %s, \"filled\": %s, "
               "\"loops_filled\": %zu, \"geodesics\": \"%s\"}\n",
               geob_mesh_n_verts(mesh), geob_mesh_n_faces(mesh), geob_mesh_n_rim_edges(mesh),
               geob_mesh_n_rim_loops(mesh), geob_mesh_n_components(mesh), geob_form_n_samples(form),
               geob_form_dim(form), solver_name(o.solver), (unsigned long long)o.seed, r.iterations,
               r.evaluations, stress, normalized, fill ? "true" : "false", n_filled,
               o.geodesics == GEOB_GEODESICS_EXACT ? "exact" : "fmm");
    } else {
        printf("%s (canonical form)\n", path);
        printf("  mesh                  %zu vertices, %zu faces, %zu rim edges in %zu loops, "
               "%zu components\n",
               geob_mesh_n_verts(mesh), geob_mesh_n_faces(mesh), geob_mesh_n_rim_edges(mesh),
               geob_mesh_n_rim_loops(mesh), geob_mesh_n_components(mesh));
        if (fill)
            printf("  fill                  %zu of %zu rim loops filled (%zu vertices added)\n",
                   n_filled, n_loops,
                   geob_mesh_n_verts(geob_fill_mesh(fill)) - geob_fill_n_scan_verts(fill));
        else
            printf("  fill                  none (built with --no-fill)\n");
        if (geob_form_n_samples(form) == 0) {
            printf("  samples               0: no canonical embedding (built with --samples 0)\n");
        } else {
            printf("  samples               %zu (farthest point sampling, seed %llu)\n",
                   geob_form_n_samples(form), (unsigned long long)o.seed);
            printf("  embedding             R^%d\n", geob_form_dim(form));
            printf("  geodesics             %s\n", o.geodesics == GEOB_GEODESICS_EXACT
                                                       ? "exact (window propagation)"
                                                       : "fast marching");
            printf("  solver                %s: %d iterations, %d evaluations, stopped by %s\n",
                   solver_name(o.solver), r.iterations, r.evaluations, stop_name(r.reason));
            printf("  stress                %.6g (from %.6g), normalised %.6g\n", r.stress,
                   r.initial_stress, r.normalized_stress);
            printf("  tolerances            rel_tol %g, grad_tol %g, max_iter %d\n", o.rel_tol,
                   o.grad_tol, o.max_iter);
        }
    }
    geob_form_free(form);
    return CLI_OK;
}

int cmd_info(int argc, char **argv)
{
    static const struct option opts[] = {{"json", no_argument, NULL, OPT_JSON}, {NULL, 0, NULL, 0}};
    cli_args asked = {0};
    bool json;
    int stop = cli_flag_options(argc, argv, "info", opts, &asked, &json);
    if (stop >= 0)
        return stop;
    const char *path = cli_one_input(argc, argv, "info", "a MESH or FORM", "file");
    if (!path)
        return CLI_USAGE;
    if (cli_is_form_file(path))
        return info_form(path, json);

    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.keep_invalid = 1;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_read(path, &o, &mesh);
    if (st)
        return cli_fail_status(st, "info");
    if (json)
        print_json(path, mesh);
    else
        print_text(path, mesh);
    int code = geob_mesh_n_errors(mesh) ? CLI_FAILED : CLI_OK;
    geob_mesh_free(mesh);
    return code;
}
