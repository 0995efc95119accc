/*
 * geobound info MESH [--json]: the topology report of a mesh, with every problem found
 * (the mesh is read with keep_invalid, so that errors are listed, not just the first).
 * Exits 1 when the mesh has errors, so that scripts can use it as a check.
 */
#include "cli.h"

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
    printf("  problems              %zu (%zu errors)\n", n_problems, geob_mesh_n_errors(mesh));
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
        printf("%s%.9g", l ? ", " : "", loop.length);
    }
    printf("], \"components\": %zu, \"non_manifold_edges\": %zu, \"non_manifold_vertices\": %zu, "
           "\"mean_edge_length\": %.9g, \"errors\": %zu, \"problem_counts\": {",
           geob_mesh_n_components(mesh), geob_mesh_n_nonmanifold_edges(mesh),
           geob_mesh_n_nonmanifold_vertices(mesh), geob_mesh_mean_edge_length(mesh),
           geob_mesh_n_errors(mesh));
    for (int k = 0; k < GEOB_PROBLEM_KIND_COUNT; k++)
        printf("%s\"%s\": %zu", k ? ", " : "", geob_problem_kind_name((geob_problem_kind)k),
               geob_mesh_problem_count(mesh, (geob_problem_kind)k));
    printf("}, \"problems\": [");
    for (size_t i = 0; i < geob_mesh_n_problems(mesh); i++) {
        geob_problem p;
        geob_mesh_problem(mesh, i, &p);
        printf("%s{\"kind\": \"%s\", \"severity\": \"%s\", \"message\": ", i ? ", " : "",
               geob_problem_kind_name(p.kind), p.is_error ? "error" : "warning");
        cli_json_string(stdout, p.message);
        printf("}");
    }
    printf("]}\n");
}

int cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    bool json = false;
    for (int a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--json") == 0)
            json = true;
        else if (argv[a][0] == '-' && argv[a][1])
            return cli_error(CLI_USAGE, "info: unknown option '%s'", argv[a]);
        else if (!path)
            path = argv[a];
        else
            return cli_error(CLI_USAGE, "info: one file at a time ('%s' and '%s')", path, argv[a]);
    }
    if (!path)
        return cli_error(CLI_USAGE, "usage: geobound info MESH [--json]");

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
