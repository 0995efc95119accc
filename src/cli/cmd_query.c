/*
 * The query commands, on a form or on a mesh (filled once, then answered):
 *   geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]
 *                  [--estimate filled|form] [--mesh MESH] [--threads T] [--slack S]
 *   geobound query FORM|MESH I J [--bounds tight|paper] [--estimate filled|form] [--slack S]
 * PAIRS has the columns `i j` (0-based vertex ids), separated by tabs or spaces; a
 * header line (words such as `i j`: pairs_read.c), blank lines, `#` comments and
 * further columns are allowed. It is read and answered a block at a time, so memory
 * does not grow with the file (--memory-limit SIZE bounds the block). ANSWERS is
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

static void put_number(char *text, size_t size, double x)
{
    if (isinf(x))
        snprintf(text, size, "%s", x > 0 ? "inf" : "-inf");
    else
        snprintf(text, size, "%.10g", x);
}

/* Pairs per block: ids, answers and the lines for them are held for one block only, so
 * memory does not grow with the file. Per pair: 8 bytes of ids, sizeof(geob_answer) (72)
 * of answers, and what geob_query_pairs takes for its batch, PAIRS_LIBRARY_BYTES:
 * measured on a 64-vertex mesh (tight bounds), 10^6 pairs in one block peaked at 421 MB
 * RSS against 48 MB for 10^5, so 373 bytes a pair in all, about 290 of them the
 * library's. 2^18 pairs (about 100 MB) keep every thread busy; --memory-limit makes
 * blocks smaller, down to PAIRS_BLOCK_MIN. */
enum { PAIRS_BLOCK = 1 << 18, PAIRS_BLOCK_MIN = 1 << 10, PAIRS_LIBRARY_BYTES = 300 };

static void write_answer(cli_output *out, const geob_answer *a)
{
    char est[32], lo[32], hi[32], err[32], holed[32];
    put_number(est, sizeof est, a->estimate);
    put_number(lo, sizeof lo, a->lower);
    put_number(hi, sizeof hi, a->upper);
    put_number(err, sizeof err, a->error_bound);
    put_number(holed, sizeof holed, a->holed_geodesic);
    cli_output_printf(out, "%u\t%u\t%s\t%s\t%s\t%s\t%s\t%d\t%s\n", a->i, a->j, est, lo, hi, err,
                      holed, a->exact, geob_answer_source_name(a->source));
}

int cmd_pairs(int argc, char **argv)
{
    const char *form_path = NULL, *pairs_path = NULL, *out_path = NULL, *mesh_path = NULL;
    size_t memory_limit = 0;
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
        else if (strcmp(argv[a], "--memory-limit") == 0 && a + 1 < argc) {
            if (!cli_parse_size(argv[++a], "pairs: --memory-limit", &memory_limit))
                return CLI_USAGE;
        } else if (argv[a][0] == '-' && argv[a][1])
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
                         "[--mesh MESH] [--threads T] [--slack S] [--memory-limit SIZE]");

    int code = CLI_FAILED;
    geob_id *pairs = NULL;
    geob_answer *answers = NULL;
    geob_form *form = NULL;
    cli_output out = {0};
    FILE *f = NULL;
    /* the block, from the limit: ids and answers; refused if not even the smallest fits */
    size_t per_pair = 2 * sizeof *pairs + sizeof *answers + PAIRS_LIBRARY_BYTES;
    size_t block = PAIRS_BLOCK;
    if (!cli_memory_ok(memory_limit, PAIRS_BLOCK_MIN, per_pair, "the smallest block of pairs",
                       "pairs"))
        goto done;
    if (memory_limit && memory_limit / per_pair < block)
        block = memory_limit / per_pair;
    /* before any work: the output can be written, the pairs can be read */
    if (!cli_check_output(out_path, "pairs"))
        goto done;
    if (!(f = fopen(pairs_path, "r"))) {
        cli_error(CLI_FAILED, "pairs: %s: cannot open: %s", pairs_path, strerror(errno));
        goto done;
    }
    if (!(form = cli_load_model(form_path, mesh_path, "pairs")))
        goto done;
    if (!(pairs = malloc(block * 2 * sizeof *pairs)) ||
        !(answers = malloc(block * sizeof *answers))) {
        cli_error(CLI_FAILED, "pairs: no memory for a block of %zu pairs (%zu bytes)", block,
                  block * per_pair);
        goto done;
    }
    cli_pairs_reader r;
    cli_pairs_reader_init(&r, f, pairs_path, geob_mesh_n_verts(geob_form_mesh(form)));
    if (!cli_output_open(&out, out_path))
        goto done;
    cli_output_printf(&out,
                      "i\tj\testimate\tlower\tupper\terror_bound\tholed_geodesic\texact\tsource\n");
    qo.progress = cli_stop_requested; /* SIGINT, SIGTERM: stop within the block */
    size_t n;
    while (cli_pairs_read(&r, pairs, block, &n) && n) {
        cli_defer_signals(false);
        geob_status st = geob_query_pairs(form, pairs, n, &qo, answers);
        cli_undefer_signals(false); /* interrupted: ends here, the temporary removed */
        if (st) {
            code = cli_fail_status(st, "pairs");
            goto done;
        }
        for (size_t p = 0; p < n; p++)
            write_answer(&out, &answers[p]);
    }
    if (r.failed) {
        cli_error(CLI_FAILED, "pairs: %s", r.msg);
        goto done;
    }
    bool ok = cli_output_commit(&out);
    if (!ok)
        goto done;
    fprintf(stderr, "%s: %zu pairs answered (%s bounds)\n", out_path, r.n_pairs,
            qo.bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper");
    code = CLI_OK;
done:
    if (out.w)
        cli_output_abandon(&out);
    if (f)
        fclose(f);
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
        /* "-1" is a bad vertex id, not an option: cli_parse_id says so below */
        if (argv[a][0] == '-' && argv[a][1] && !isdigit((unsigned char)argv[a][1]))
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
