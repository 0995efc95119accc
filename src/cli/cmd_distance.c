/*
 * geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv] [--geodesics exact|fmm]:
 * the geodesic distance field from one vertex on the scan (exact by default, or by fast
 * marching), with the path counts m (edges; exact: segments) and m_h (along rim edges).
 * The PLY carries the distance as a scalar and as colour (unreachable vertices grey),
 * the TSV one row per vertex: vertex, distance ("inf" where unreachable), edges,
 * rim_edges.
 */
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static bool write_tsv(const char *path, size_t n, const double *dist, const uint32_t *m,
                      const uint32_t *m_h)
{
    cli_output out;
    if (!cli_output_open(&out, path))
        return false;
    cli_output_printf(&out, "vertex\tdistance\tedges\trim_edges\n");
    for (size_t v = 0; v < n; v++) {
        if (isfinite(dist[v]))
            cli_output_printf(&out, "%zu\t%.12g\t%u\t%u\n", v, dist[v], m[v], m_h[v]);
        else
            cli_output_printf(&out, "%zu\tinf\t%u\t%u\n", v, m[v], m_h[v]);
    }
    return cli_output_commit(&out);
}

int cmd_distance(int argc, char **argv)
{
    const char *path = NULL, *ply_path = NULL, *tsv_path = NULL, *source_text = NULL;
    size_t memory_limit = 0;
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    geob_geodesics geodesics = GEOB_GEODESICS_EXACT;
    for (int a = 1; a < argc; a++) {
        const char *arg = argv[a];
        bool has_value = a + 1 < argc;
        if (strcmp(arg, "--source") == 0 && has_value)
            source_text = argv[++a];
        else if (strcmp(arg, "-o") == 0 && has_value)
            ply_path = argv[++a];
        else if (strcmp(arg, "--tsv") == 0 && has_value)
            tsv_path = argv[++a];
        else if (strcmp(arg, "--update") == 0 && has_value) {
            const char *kind = argv[++a];
            if (strcmp(kind, "point") == 0)
                fo.update = GEOB_FMM_POINT_SOURCE;
            else if (strcmp(kind, "planar") == 0)
                fo.update = GEOB_FMM_PLANAR;
            else
                return cli_error(CLI_USAGE, "distance: --update %s: use point or planar", kind);
        } else if (strcmp(arg, "--memory-limit") == 0 && has_value) {
            if (!cli_parse_size(argv[++a], "distance: --memory-limit", &memory_limit))
                return CLI_USAGE;
        } else if (strcmp(arg, "--no-unfold") == 0)
            fo.unfold_obtuse = 0;
        else if (strcmp(arg, "--geodesics") == 0 && has_value) {
            if (!cli_parse_geodesics(argv[++a], &geodesics))
                return CLI_USAGE;
        }
        else if (arg[0] == '-' && arg[1])
            return cli_error(CLI_USAGE, "distance: unknown option '%s'%s", arg,
                             has_value ? "" : " (or its value is missing)");
        else if (!path)
            path = arg;
        else
            return cli_error(CLI_USAGE, "distance: one mesh at a time ('%s' and '%s')", path, arg);
    }
    if (!path || !source_text)
        return cli_error(CLI_USAGE, "usage: geobound distance MESH --source V [-o FIELD.ply] "
                         "[--tsv FIELD.tsv] [--geodesics exact|fmm] [--update point|planar] "
                         "[--no-unfold] [--memory-limit SIZE]");

    int code = CLI_FAILED;
    geob_mesh *mesh = NULL;
    geob_fmm_workspace *ws = NULL;
    geob_exact_workspace *exact_ws = NULL;
    double *dist = NULL;
    uint32_t *m = NULL, *m_h = NULL;
    uint8_t *rgb = NULL;
    double *m_real = NULL, *m_h_real = NULL;
    geob_status st = GEOB_OK;
    /* before any work: the outputs can be written */
    if (!cli_check_output(ply_path, "distance") || !cli_check_output(tsv_path, "distance"))
        goto done;
    if ((st = geob_mesh_read(path, NULL, &mesh))) {
        code = cli_fail_status(st, "distance");
        goto done;
    }
    size_t n = geob_mesh_n_verts(mesh);
    geob_id source;
    if (!cli_parse_id(source_text, n, "distance: --source", &source)) {
        code = CLI_USAGE;
        goto done;
    }
    /* distances, counts, and for the PLY colours and the counts as doubles */
    if (!cli_memory_ok(memory_limit, n + 1, sizeof *dist + 4 * sizeof *m + 3 + 2 * sizeof *m_real,
                       "the distance field's arrays", "distance"))
        goto done;
    dist = malloc((n + 1) * sizeof *dist);
    m = malloc((n + 1) * sizeof *m);
    m_h = malloc((n + 1) * sizeof *m_h);
    if (!dist || !m || !m_h) {
        cli_error(CLI_FAILED, "distance: out of memory for %zu vertices", n);
        goto done;
    }
    bool exact = geodesics == GEOB_GEODESICS_EXACT;
    if ((st = exact ? geob_exact_workspace_create(mesh, &exact_ws)
                    : geob_fmm_workspace_create(mesh, &ws))) {
        code = cli_fail_status(st, "distance");
        goto done;
    }
    double t0 = cli_seconds();
    if ((st = exact ? geob_exact_distance(mesh, source, NULL, exact_ws, dist, m, m_h)
                    : geob_fmm_distance(mesh, source, &fo, ws, dist, m, m_h))) {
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
    printf("%s: %s distance from vertex %u to %zu vertices in %.3f ms\n", path,
           exact ? "exact" : "fast-marching", source, n, 1e3 * seconds);
    printf("  farthest %.6g, unreachable %zu, paths along a rim (m_h > 0) %zu\n", max_dist,
           unreachable, hugging);

    if (tsv_path) {
        if (!write_tsv(tsv_path, n, dist, m, m_h))
            goto done;
        printf("  wrote %s\n", tsv_path);
    }
    if (ply_path) {
        rgb = malloc(3 * (n + 1));
        m_real = malloc((n + 1) * sizeof *m_real);
        m_h_real = malloc((n + 1) * sizeof *m_h_real);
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
        geob_ply_options po;
        geob_ply_options_init(&po);
        po.n_scalars = 3;
        po.scalar_names = names;
        po.scalars = values;
        po.rgb = rgb;
        po.comment = exact ? "geobound exact distance field: distance (inf where unreachable), "
                             "edges, rim_edges"
                           : "geobound fast-marching distance field: distance (inf where "
                             "unreachable), edges, rim_edges";
        if ((st = cli_write_ply(mesh, ply_path, &po))) {
            code = cli_fail_status(st, "distance");
            goto done;
        }
        printf("  wrote %s\n", ply_path);
    }
    code = CLI_OK;
done:
    free(dist);
    free(m);
    free(m_h);
    free(rgb);
    free(m_real);
    free(m_h_real);
    geob_fmm_workspace_free(ws);
    geob_exact_workspace_free(exact_ws);
    geob_mesh_free(mesh);
    return code;
}
