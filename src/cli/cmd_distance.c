/*
 * geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv] [--geodesics exact|fmm]:
 * the geodesic distance field from one vertex on the scan (exact by default, or by fast
 * marching), with the path counts m (edges; exact: segments) and m_h (along rim edges).
 * The PLY carries the distance as a scalar and as colour (unreachable vertices grey),
 * the TSV one row per vertex: vertex, distance ("inf" where unreachable; 17 significant
 * digits, which read back as the same double), edges, rim_edges. Either may be '-',
 * standard output; the summary goes to stderr.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The distance table into an open output (committed with the command's others). */
static void write_tsv(cli_output *out, size_t n, const double *dist, const uint32_t *m,
                      const uint32_t *m_h)
{
    cli_output_printf(out, "vertex\tdistance\tedges\trim_edges\n");
    /* the distance to the nearest, in digits enough to read back as the same double */
    char text[CLI_NUMBER_SIZE];
    for (size_t v = 0; v < n; v++)
        cli_output_printf(out, "%zu\t%s\t%u\t%u\n", v,
                          cli_number(text, dist[v], CLI_ROUND_TRIP_DIGITS, CLI_NEAREST), m[v],
                          m_h[v]);
}

/* What the command was asked: shared.out_arg is the PLY. */
typedef struct distance_args {
    const char *path, *tsv_arg;
    geob_fmm_options fo;
    geob_geodesics geodesics;
    cli_args shared;
} distance_args;

/* The arguments into *a: -1 when they are whole, else the exit code (help, a usage
 * message said). */
static int parse_distance(int argc, char **argv, distance_args *a)
{
    static const struct option opts[] = {{"tsv", required_argument, NULL, OPT_TSV},
                                         {"geodesics", required_argument, NULL, OPT_GEODESICS},
                                         {"update", required_argument, NULL, OPT_UPDATE},
                                         {"no-unfold", no_argument, NULL, OPT_NO_UNFOLD},
                                         {NULL, 0, NULL, 0}};
    const char *value;
    *a = (distance_args){.geodesics = GEOB_GEODESICS_EXACT,
                         .shared = {.takes = CLI_TAKES_SOURCE | CLI_TAKES_OUTPUT |
                                             CLI_TAKES_MEMORY_LIMIT | CLI_TAKES_NONMANIFOLD}};
    geob_fmm_options_init(&a->fo);
    for (int c;
         (c = cli_next_option(argc, argv, "distance", opts, &a->shared, &value)) != CLI_OPT_END;) {
        switch (c) {
        case OPT_TSV: a->tsv_arg = value; break;
        case OPT_UPDATE:
            if (strcmp(value, "point") == 0)
                a->fo.update = GEOB_FMM_POINT_SOURCE;
            else if (strcmp(value, "planar") == 0)
                a->fo.update = GEOB_FMM_PLANAR;
            else
                return cli_usage("distance", "--update %s: use point or planar", value);
            break;
        case OPT_NO_UNFOLD: a->fo.unfold_obtuse = 0; break;
        case OPT_GEODESICS:
            if (!cli_parse_geodesics(value, &a->geodesics))
                return CLI_USAGE;
            break;
        default: return cli_options_stop(c, "distance");
        }
    }
    if (!(a->path = cli_one_input(argc, argv, "distance", "a MESH", "mesh")))
        return CLI_USAGE;
    if (!a->shared.source_text)
        return cli_usage("distance", "--source V is needed: the vertex to measure from");
    const char *outs[] = {a->shared.out_arg, a->tsv_arg};
    const bool binary[] = {true, false};
    if (!cli_outputs_ok("distance", outs, binary, 2))
        return CLI_USAGE;
    return -1;
}

/* The field as a PLY into an open output: the distance as a scalar and as colour, the
 * counts as scalars. False after saying why. */
static bool field_ply(cli_output *out, const geob_mesh *mesh, const double *dist, const uint32_t *m,
                      const uint32_t *m_h, double max_dist, bool exact)
{
    size_t n = geob_mesh_n_verts(mesh);
    uint8_t *rgb = malloc(3 * (n + 1));
    double *m_real = malloc((n + 1) * sizeof *m_real);
    double *m_h_real = malloc((n + 1) * sizeof *m_h_real);
    bool ok = false;
    if (!rgb || !m_real || !m_h_real) {
        cli_error(CLI_FAILED, "distance: out of memory for the colours");
        goto done;
    }
    for (size_t v = 0; v < n; v++) {
        m_real[v] = m[v];
        m_h_real[v] = m_h[v];
    }
    geob_colormap(dist, n, 0.0, max_dist, rgb);
    const char *names[] = {"distance", "edges", "rim_edges"};
    const double *values[] = {dist, m_real, m_h_real};
    const char *comment = exact ? "geobound exact distance field: distance (inf where "
                                  "unreachable), edges, rim_edges"
                                : "geobound fast-marching distance field: distance (inf where "
                                  "unreachable), edges, rim_edges";
    ok = cli_output_ply(out, mesh, comment, rgb, 3, names, values);
done:
    free(rgb);
    free(m_real);
    free(m_h_real);
    return ok;
}

int cmd_distance(int argc, char **argv)
{
    distance_args a;
    int parsed = parse_distance(argc, argv, &a);
    if (parsed >= 0)
        return parsed;
    const char *path = a.path, *ply_arg = a.shared.out_arg, *tsv_arg = a.tsv_arg;
    const char *ply_path = cli_output_path(ply_arg), *tsv_path = cli_output_path(tsv_arg);
    int code = CLI_FAILED;
    geob_mesh *mesh = NULL;
    geob_fmm_workspace *ws = NULL;
    geob_exact_workspace *exact_ws = NULL;
    double *dist = NULL;
    uint32_t *m = NULL, *m_h = NULL;
    cli_output files[2]; /* the TSV and the PLY, committed together */
    size_t n_files = 0;
    geob_status st = GEOB_OK;
    /* before any work: the outputs can be written */
    if (!cli_check_output(ply_path, "distance") || !cli_check_output(tsv_path, "distance"))
        goto done;
    if (!(mesh = cli_read_mesh(path, a.shared.allow_nonmanifold, "distance")))
        goto done;
    size_t n = geob_mesh_n_verts(mesh);
    geob_id source;
    if (!cli_parse_id(a.shared.source_text, n, "distance: --source", &source)) {
        code = CLI_USAGE;
        goto done;
    }
    /* distances, counts, and for the PLY colours and the counts as doubles */
    if (!cli_memory_ok(a.shared.memory_limit, n + 1,
                       sizeof *dist + 4 * sizeof *m + 3 + 2 * sizeof(double),
                       "the distance field's arrays", "distance"))
        goto done;
    dist = malloc((n + 1) * sizeof *dist);
    m = malloc((n + 1) * sizeof *m);
    m_h = malloc((n + 1) * sizeof *m_h);
    if (!dist || !m || !m_h) {
        cli_error(CLI_FAILED, "distance: out of memory for %zu vertices", n);
        goto done;
    }
    bool exact = a.geodesics == GEOB_GEODESICS_EXACT;
    if ((st = exact ? geob_exact_workspace_create(mesh, &exact_ws)
                    : geob_fmm_workspace_create(mesh, &ws))) {
        code = cli_fail_status(st, "distance");
        goto done;
    }
    double t0 = cli_seconds();
    if ((st = exact ? geob_exact_distance(mesh, source, NULL, exact_ws, dist, m, m_h)
                    : geob_fmm_distance(mesh, source, &a.fo, ws, dist, m, m_h))) {
        code = cli_fail_status(st, "distance");
        goto done;
    }
    double seconds = cli_seconds() - t0;

    double max_dist = 0;
    size_t unreachable = 0, hugging = 0;
    for (size_t v = 0; v < n; v++) {
        if (!isfinite(dist[v]))
            unreachable++;
        else if (dist[v] > max_dist)
            max_dist = dist[v];
        hugging += m_h[v] > 0;
    }
    cli_note("%s: %s distance from vertex %u to %zu vertices in %.3f ms\n", path,
             exact ? "exact" : "fast-marching", source, n, 1e3 * seconds);
    cli_note("  farthest %.6g, unreachable %zu, paths along a rim (m_h > 0) %zu\n", max_dist,
             unreachable, hugging);

    /* the outputs as a set: both written in full before either replaces a file */
    if (tsv_path) {
        if (!cli_output_open(&files[n_files], tsv_path))
            goto done;
        write_tsv(&files[n_files++], n, dist, m, m_h);
    }
    if (ply_path && (!cli_output_open(&files[n_files], ply_path) ||
                     !field_ply(&files[n_files++], mesh, dist, m, m_h, max_dist, exact)))
        goto done;
    if (!cli_outputs_commit(files, n_files))
        goto done;
    if (tsv_path)
        cli_note("  wrote %s\n", cli_output_name(tsv_arg));
    if (ply_path)
        cli_note("  wrote %s\n", cli_output_name(ply_arg));
    code = CLI_OK;
done:
    cli_outputs_abandon(files, n_files);
    free(dist);
    free(m);
    free(m_h);
    geob_fmm_workspace_free(ws);
    geob_exact_workspace_free(exact_ws);
    geob_mesh_free(mesh);
    return code;
}
