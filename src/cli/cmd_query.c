/*
 * The query commands, on a form or on a mesh (filled once, then answered):
 *   geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]
 *                  [--estimate filled|form] [--mesh MESH] [--threads T] [--slack S]
 *   geobound query FORM|MESH I J [--bounds tight|paper] [--estimate filled|form] [--slack S]
 * PAIRS has the columns `i j` (0-based vertex ids), separated by tabs or spaces; a
 * header line, blank lines, `#` comments and further columns are allowed. ANSWERS is
 * tab separated with the header `i j estimate lower upper error_bound holed_geodesic
 * exact source` ("inf" where infinite; source: filled, form, scan or bridge).
 */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void put_number(FILE *f, double x)
{
    if (isinf(x))
        fputs(x > 0 ? "inf" : "-inf", f);
    else
        fprintf(f, "%.10g", x);
}

/* One token of a line: [start, end), or false at the end of the line. */
static bool next_token(const char **s, const char **start, const char **end)
{
    const char *p = *s;
    while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r')
        p++;
    if (!*p || *p == '\n')
        return false;
    *start = p;
    while (*p && *p != ' ' && *p != '\t' && *p != ',' && *p != '\r' && *p != '\n')
        p++;
    *end = p;
    *s = p;
    return true;
}

static bool token_id(const char *start, const char *end, unsigned long long *out)
{
    if (start == end || !isdigit((unsigned char)*start))
        return false;
    unsigned long long v = 0;
    for (const char *p = start; p < end; p++) {
        if (!isdigit((unsigned char)*p) || v > (ULLONG_MAX - 9) / 10)
            return false;
        v = 10 * v + (unsigned long long)(*p - '0');
    }
    *out = v;
    return true;
}

/* Read the pairs file: n by 2 ids, checked against n_verts. */
static bool read_pairs(const char *path, size_t n_verts, geob_id **pairs_out, size_t *n_out)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cli_error(CLI_FAILED, "%s: cannot open: %s", path, strerror(errno));
        return false;
    }
    size_t cap = 1024, n = 0, line_no = 0;
    geob_id *pairs = malloc(2 * cap * sizeof *pairs);
    char line[4096];
    bool ok = pairs != NULL, seen_data = false;
    while (ok && fgets(line, sizeof line, f)) {
        line_no++;
        if (!strchr(line, '\n') && !feof(f)) {
            cli_error(CLI_FAILED, "%s: line %zu: longer than %zu characters", path, line_no,
                      sizeof line - 1);
            ok = false;
            break;
        }
        const char *s = line, *a0, *a1, *b0, *b1;
        if (!next_token(&s, &a0, &a1) || *a0 == '#')
            continue;
        unsigned long long i, j;
        bool have_b = next_token(&s, &b0, &b1);
        if (!have_b || !token_id(a0, a1, &i) || !token_id(b0, b1, &j)) {
            if (!seen_data && line_no == 1)
                continue; /* a header */
            const char *bad = have_b && token_id(a0, a1, &i) ? b0 : a0;
            const char *bad_end = have_b && token_id(a0, a1, &i) ? b1 : a1;
            cli_error(CLI_FAILED, "%s: line %zu: %s '%.*s' is not a vertex id (0-based)", path,
                      line_no, have_b ? "" : "one column only:", (int)(bad_end - bad), bad);
            ok = false;
            break;
        }
        seen_data = true;
        if (i >= n_verts || j >= n_verts) {
            cli_error(CLI_FAILED, "%s: line %zu: vertex %llu does not exist; the form's mesh has "
                      "%zu (ids 0..%zu)", path, line_no, i >= n_verts ? i : j, n_verts,
                      n_verts ? n_verts - 1 : 0);
            ok = false;
            break;
        }
        if (n == cap) {
            geob_id *bigger = realloc(pairs, 4 * cap * sizeof *pairs);
            if (!bigger) {
                cli_error(CLI_FAILED, "%s: out of memory after %zu pairs", path, n);
                ok = false;
                break;
            }
            pairs = bigger;
            cap *= 2;
        }
        pairs[2 * n] = (geob_id)i;
        pairs[2 * n + 1] = (geob_id)j;
        n++;
    }
    if (ok && ferror(f)) {
        cli_error(CLI_FAILED, "%s: read error", path);
        ok = false;
    }
    fclose(f);
    if (!ok) {
        free(pairs);
        return false;
    }
    *pairs_out = pairs;
    *n_out = n;
    return true;
}

int cmd_pairs(int argc, char **argv)
{
    const char *form_path = NULL, *pairs_path = NULL, *out_path = NULL, *mesh_path = NULL;
    geob_query_options qo;
    geob_query_options_init(&qo);
    for (int a = 1; a < argc; a++) {
        int took = cli_parse_query_option(argc, argv, a, &qo);
        if (took < 0)
            return CLI_USAGE;
        if (took) {
            a += took - 1;
            continue;
        }
        if (strcmp(argv[a], "--pairs") == 0 && a + 1 < argc)
            pairs_path = argv[++a];
        else if (strcmp(argv[a], "-o") == 0 && a + 1 < argc)
            out_path = argv[++a];
        else if (strcmp(argv[a], "--mesh") == 0 && a + 1 < argc)
            mesh_path = argv[++a];
        else if (argv[a][0] == '-' && argv[a][1])
            return cli_error(CLI_USAGE, "pairs: unknown option '%s' (or its value is missing)",
                             argv[a]);
        else if (!form_path)
            form_path = argv[a];
        else
            return cli_error(CLI_USAGE, "pairs: one form at a time ('%s' and '%s')", form_path,
                             argv[a]);
    }
    if (!form_path || !pairs_path || !out_path)
        return cli_error(CLI_USAGE, "usage: geobound pairs FORM|MESH --pairs PAIRS.tsv -o "
                         "ANSWERS.tsv [--bounds tight|paper] [--estimate filled|form] "
                         "[--mesh MESH] [--threads T] [--slack S]");

    int code = CLI_FAILED;
    geob_id *pairs = NULL;
    geob_answer *answers = NULL;
    size_t n = 0;
    geob_form *form = cli_load_model(form_path, mesh_path, "pairs");
    if (!form)
        goto done;
    if (!read_pairs(pairs_path, geob_mesh_n_verts(geob_form_mesh(form)), &pairs, &n))
        goto done;
    if (!(answers = malloc((n + 1) * sizeof *answers))) {
        cli_error(CLI_FAILED, "pairs: out of memory for %zu answers", n);
        goto done;
    }
    geob_status st = geob_query_pairs(form, pairs, n, &qo, answers);
    if (st) {
        code = cli_fail_status(st, "pairs");
        goto done;
    }
    cli_output out;
    if (!cli_output_open(&out, out_path))
        goto done;
    fprintf(out.file,
            "i\tj\testimate\tlower\tupper\terror_bound\tholed_geodesic\texact\tsource\n");
    for (size_t p = 0; p < n; p++) {
        const geob_answer *a = &answers[p];
        fprintf(out.file, "%u\t%u\t", a->i, a->j);
        put_number(out.file, a->estimate);
        fputc('\t', out.file);
        put_number(out.file, a->lower);
        fputc('\t', out.file);
        put_number(out.file, a->upper);
        fputc('\t', out.file);
        put_number(out.file, a->error_bound);
        fputc('\t', out.file);
        put_number(out.file, a->holed_geodesic);
        fprintf(out.file, "\t%d\t%s\n", a->exact, geob_answer_source_name(a->source));
    }
    if (!cli_output_commit(&out))
        goto done;
    fprintf(stderr, "%s: %zu pairs answered (%s bounds)\n", out_path, n,
            qo.bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper");
    code = CLI_OK;
done:
    free(pairs);
    free(answers);
    geob_form_free(form);
    return code;
}

int cmd_query(int argc, char **argv)
{
    const char *form_path = NULL, *ids[2] = {NULL, NULL};
    int n_ids = 0;
    geob_query_options qo;
    geob_query_options_init(&qo);
    for (int a = 1; a < argc; a++) {
        int took = cli_parse_query_option(argc, argv, a, &qo);
        if (took < 0)
            return CLI_USAGE;
        if (took) {
            a += took - 1;
            continue;
        }
        if (argv[a][0] == '-' && argv[a][1])
            return cli_error(CLI_USAGE, "query: unknown option '%s'", argv[a]);
        if (!form_path)
            form_path = argv[a];
        else if (n_ids < 2)
            ids[n_ids++] = argv[a];
        else
            return cli_error(CLI_USAGE, "query: one pair at a time");
    }
    if (!form_path || n_ids != 2)
        return cli_error(CLI_USAGE, "usage: geobound query FORM|MESH I J [--bounds tight|paper] "
                         "[--estimate filled|form] [--slack S]");
    geob_form *form = cli_load_model(form_path, NULL, "query");
    if (!form)
        return CLI_FAILED;
    int code = CLI_FAILED;
    size_t nv = geob_mesh_n_verts(geob_form_mesh(form));
    geob_id i, j;
    geob_answer a;
    if (!cli_parse_id(ids[0], nv, "query: I", &i) || !cli_parse_id(ids[1], nv, "query: J", &j)) {
        code = CLI_USAGE;
        goto done;
    }
    geob_status st = geob_query_pair(form, i, j, &qo, NULL, &a);
    if (st) {
        code = cli_fail_status(st, "query");
        goto done;
    }
    printf("vertices %u and %u (%s bounds)\n", i, j,
           qo.bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper");
    static const char *const from[] = {
        [GEOB_SOURCE_FILLED] = "the geodesic on the scan with its holes filled",
        [GEOB_SOURCE_FORM] = "the canonical form",
        [GEOB_SOURCE_SCAN] = "the scan's geodesic",
        [GEOB_SOURCE_BRIDGE] = "the shortest bridge between the two components"};
    printf("  estimate        %.6g, from %s\n", a.estimate, from[a.source]);
    if (isfinite(a.upper))
        printf("  bounds          [%.6g, %.6g]: the true geodesic is at most %.1f %% from the "
               "estimate\n", a.lower, a.upper, 100 * a.error_bound);
    else
        printf("  bounds          [%.6g, inf]: different components of the scan\n", a.lower);
    if (isfinite(a.holed_geodesic)) {
        double w = a.n_edges ? 1.0 - (double)a.n_rim / a.n_edges : 1.0;
        printf("  on the scan     %.6g along a traced path (fast marching %.6g: %u edges, %u on a "
               "rim, weight %.2f)\n", a.holed_geodesic, a.fmm_distance, a.n_edges, a.n_rim, w);
    }
    printf("  exact           %s\n", a.exact ? (qo.bounds == GEOB_BOUNDS_TIGHT
                                                     ? "yes: no hole can shorten this path"
                                                     : "yes, by the paper's rule (no rim edge on the path)")
                                             : "no");
    code = CLI_OK;
done:
    geob_form_free(form);
    return code;
}
