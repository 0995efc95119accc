/*
 * The query commands, on a form or on a mesh (filled once, then answered):
 *   geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]
 *                  [--estimate filled|form] [--mesh MESH] [--threads T] [--slack S]
 *   geobound query FORM|MESH I J [--bounds tight|paper] [--estimate filled|form] [--slack S]
 * PAIRS ('-': standard input) has the columns `i j` (0-based vertex ids), separated
 * by tabs, spaces or commas; a
 * header line (words such as `i j`: pairs_read.c), blank lines, `#` comments and
 * further columns are allowed. It is read and answered a block at a time, so memory
 * does not grow with the file (--memory-limit SIZE bounds the block). ANSWERS is
 * tab separated with the header `i j estimate lower upper error_bound holed_geodesic
 * exact source certified fmm_distance n_edges n_rim` ("inf" where infinite; source:
 * filled, form, scan or bridge; certified: geob_answer_certified; the last three the
 * marching value and the path's counts m, m_h); '-' is standard output. Its numbers have 17
 * significant digits: lower rounded down, upper and error_bound up, the others to the
 * nearest (numbers.c).
 */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Pairs per block: ids, answers and the lines for them are held for one block only, so
 * memory does not grow with the file. Per pair: 8 bytes of ids, sizeof(geob_answer) (72)
 * of answers, and what geob_query_pairs takes for its batch, PAIRS_LIBRARY_BYTES:
 * measured on a 64-vertex mesh (tight bounds), 10^6 pairs in one block peaked at 421 MB
 * RSS against 48 MB for 10^5, so 373 bytes a pair in all, about 290 of them the
 * library's. 2^18 pairs (about 100 MB) keep every thread busy; --memory-limit makes
 * blocks smaller, down to PAIRS_BLOCK_MIN. */
enum { PAIRS_BLOCK = 1 << 18, PAIRS_BLOCK_MIN = 1 << 10, PAIRS_LIBRARY_BYTES = 300 };

/* One line of ANSWERS: the bounds rounded outward, so that the printed interval holds
 * the computed one, and error_bound up (a bound too); the other numbers to the nearest,
 * reading back as the same doubles. */
static void write_answer(cli_output *out, const geob_answer *a, int certified)
{
    enum { P = CLI_ROUND_TRIP_DIGITS };
    char est[CLI_NUMBER_SIZE], lo[CLI_NUMBER_SIZE], hi[CLI_NUMBER_SIZE], err[CLI_NUMBER_SIZE],
        holed[CLI_NUMBER_SIZE], fmm[CLI_NUMBER_SIZE];
    cli_output_printf(out, "%u\t%u\t%s\t%s\t%s\t%s\t%s\t%d\t%s\t%d\t%s\t%u\t%u\n", a->i, a->j,
                      cli_number(est, a->estimate, P, CLI_NEAREST),
                      cli_number(lo, a->lower, P, CLI_DOWN), cli_number(hi, a->upper, P, CLI_UP),
                      cli_number(err, a->error_bound, P, CLI_UP),
                      cli_number(holed, a->holed_geodesic, P, CLI_NEAREST), a->exact,
                      geob_answer_source_name(a->source), certified,
                      cli_number(fmm, a->fmm_distance, P, CLI_NEAREST), a->n_edges, a->n_rim);
}

FILE *cli_open_pairs(const char *path, const char *cmd)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cli_error(CLI_FAILED, "%s: %s: cannot open: %s", cmd, path, strerror(errno));
        return NULL;
    }
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        cli_error(CLI_FAILED, "%s: %s: a directory, not a file of pairs", cmd, path);
        fclose(f);
        return NULL;
    }
    return f;
}

/* The smallest block of pairs must fit the limit; *block: the pairs a block holds. */
static bool pairs_block(size_t memory_limit, const char *cmd, size_t *block)
{
    /* the block, from the limit: ids and answers; refused if not even the smallest fits */
    size_t per_pair = 2 * sizeof(geob_id) + sizeof(geob_answer) + PAIRS_LIBRARY_BYTES;
    if (!cli_memory_ok(memory_limit, PAIRS_BLOCK_MIN, per_pair, "the smallest block of pairs", cmd))
        return false;
    *block = PAIRS_BLOCK;
    if (memory_limit && memory_limit / per_pair < *block)
        *block = memory_limit / per_pair;
    return true;
}

int cli_pairs_answer(const geob_form *form, const geob_query_options *options, FILE *f,
                     const char *pairs_name, const char *out_path, size_t memory_limit,
                     const char *cmd, size_t *n_answered)
{
    int code = CLI_FAILED;
    geob_id *pairs = NULL;
    geob_answer *answers = NULL;
    cli_output out = {0};
    size_t block;
    geob_query_options qo = *options;
    *n_answered = 0;
    if (!pairs_block(memory_limit, cmd, &block))
        return CLI_FAILED;
    if (!(pairs = malloc(block * 2 * sizeof *pairs)) ||
        !(answers = malloc(block * sizeof *answers))) {
        cli_error(CLI_FAILED, "%s: no memory for a block of %zu pairs", cmd, block);
        goto done;
    }
    cli_pairs_reader r;
    cli_pairs_reader_init(&r, f, pairs_name, geob_mesh_n_verts(geob_form_mesh(form)));
    if (!cli_output_open(&out, out_path))
        goto done;
    cli_output_printf(&out,
                      "i\tj\testimate\tlower\tupper\terror_bound\tholed_geodesic\texact\tsource"
                      "\tcertified\tfmm_distance\tn_edges\tn_rim\n");
    /* progress, and SIGINT, SIGTERM: stop within the block */
    cli_progress bar;
    cli_progress_init(&bar);
    qo.progress = cli_progress_report;
    qo.progress_user = &bar;
    size_t n;
    while (cli_pairs_read(&r, pairs, block, &n) && n) {
        cli_defer_signals(false);
        geob_status st = geob_query_pairs(form, pairs, n, &qo, answers);
        cli_progress_end(&bar);
        cli_undefer_signals(false); /* interrupted: ends here, the temporary removed */
        if (st) {
            code = cli_fail_status(st, cmd);
            goto done;
        }
        for (size_t p = 0; p < n; p++)
            write_answer(&out, &answers[p], geob_answer_certified(form, &qo, &answers[p]));
    }
    if (r.failed) {
        cli_error(CLI_FAILED, "%s: %s", cmd, r.msg);
        goto done;
    }
    if (!cli_output_commit(&out))
        goto done;
    *n_answered = r.n_pairs;
    code = CLI_OK;
done:
    if (out.w)
        cli_outputs_abandon(&out, 1);
    free(pairs);
    free(answers);
    return code;
}

int cmd_pairs(int argc, char **argv)
{
    static const struct option opts[] = {{"pairs", required_argument, NULL, OPT_PAIRS},
                                         {"mesh", required_argument, NULL, OPT_MESH},
                                         {NULL, 0, NULL, 0}};
    const char *pairs_path = NULL, *mesh_path = NULL, *value;
    geob_query_options qo;
    geob_query_options_init(&qo);
    cli_args asked = {.takes = CLI_TAKES_OUTPUT | CLI_TAKES_MEMORY_LIMIT | CLI_TAKES_QUERY,
                      .qo = &qo};
    for (int c; (c = cli_next_option(argc, argv, "pairs", opts, &asked, &value)) != CLI_OPT_END;) {
        switch (c) {
        case OPT_PAIRS: pairs_path = value; break;
        case OPT_MESH: mesh_path = value; break;
        default: return cli_options_stop(c, "pairs");
        }
    }
    const char *form_path = cli_one_input(argc, argv, "pairs", "a FORM or MESH", "form");
    if (!form_path)
        return CLI_USAGE;
    if (!pairs_path)
        return cli_usage("pairs", "--pairs PAIRS.tsv is needed ('-': standard input)");
    if (!asked.out_arg)
        return cli_usage("pairs", "-o ANSWERS.tsv is needed ('-': standard output)");
    const char *out_path = cli_output_path(asked.out_arg);
    bool from_stdin = strcmp(pairs_path, "-") == 0;

    int code = CLI_FAILED;
    geob_form *form = NULL;
    FILE *f = NULL;
    size_t block, n_answered;
    /* before any work: the limit holds a block, the output can be written, the pairs
     * can be read */
    if (!pairs_block(asked.memory_limit, "pairs", &block) || !cli_check_output(out_path, "pairs"))
        goto done;
    if (!(f = from_stdin ? stdin : cli_open_pairs(pairs_path, "pairs")))
        goto done;
    if (!(form = cli_load_model(form_path, mesh_path, asked.allow_nonmanifold, "pairs")))
        goto done;
    code = cli_pairs_answer(form, &qo, f, from_stdin ? "standard input" : pairs_path, out_path,
                            asked.memory_limit, "pairs", &n_answered);
    if (code == CLI_OK)
        cli_note("%s: %zu pairs answered (%s bounds)\n", cli_output_name(asked.out_arg), n_answered,
                 qo.bounds == GEOB_BOUNDS_TIGHT ? "tight" : "paper");
done:
    if (f && f != stdin)
        fclose(f);
    geob_form_free(form);
    return code;
}

int cmd_query(int argc, char **argv)
{
    const char *value;
    geob_query_options qo;
    geob_query_options_init(&qo);
    cli_args asked = {.takes = CLI_TAKES_QUERY, .qo = &qo};
    int c = cli_next_option(argc, argv, "query", NULL, &asked, &value);
    if (c != CLI_OPT_END)
        return cli_options_stop(c, "query");
    if (argc - optind != 3)
        return cli_usage("query", "%s",
                         argc - optind < 3 ? "a FORM or MESH and two vertex ids "
                                             "I J are needed"
                                           : "one pair at a time");
    const char *form_path = argv[optind], *ids[2] = {argv[optind + 1], argv[optind + 2]};
    geob_form *form = cli_load_model(form_path, NULL, asked.allow_nonmanifold, "query");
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
    static const char *const from[] = {[GEOB_SOURCE_FILLED] =
                                           "the geodesic on the scan with its holes filled",
                                       [GEOB_SOURCE_FORM] = "the canonical form",
                                       [GEOB_SOURCE_SCAN] = "the scan's geodesic",
                                       [GEOB_SOURCE_BRIDGE] =
                                           "the shortest bridge between the two components"};
    printf("  estimate        %.6g, from %s\n", a.estimate, from[a.source]);
    /* 6 digits for a person, rounded outward: the printed interval holds the computed one */
    char lo[CLI_NUMBER_SIZE], hi[CLI_NUMBER_SIZE];
    cli_number(lo, a.lower, 6, CLI_DOWN);
    if (isfinite(a.upper))
        printf("  bounds          [%s, %s]: the true geodesic is at most %.1f %% from the "
               "estimate\n",
               lo, cli_number(hi, a.upper, 6, CLI_UP), 100 * a.error_bound);
    else
        printf("  bounds          [%s, inf]: different components of the scan\n", lo);
    if (isfinite(a.holed_geodesic)) {
        double w = geob_answer_weight(&a);
        printf("  on the scan     %.6g along a traced path (fast marching %.6g: %u edges, %u on a "
               "rim, weight %.2f)\n",
               a.holed_geodesic, a.fmm_distance, a.n_edges, a.n_rim, w);
    }
    /* what geob_answer_certified found wanting, in its order */
    const geob_mesh *mesh = geob_form_mesh(form);
    const char *why_not =
        geob_mesh_n_nonmanifold_edges(mesh) || geob_mesh_n_nonmanifold_vertices(mesh)
            ? "the mesh is not a manifold"
        : qo.bounds == GEOB_BOUNDS_PAPER
            ? "the paper's exact flag is a guess"
            : "fast marching's bounds assume its error is within --slack";
    if (geob_answer_certified(form, &qo, &a))
        printf("  certified       yes: the true geodesic lies in the bounds\n");
    else
        printf("  certified       no: %s\n", why_not);
    printf("  exact           %s\n",
           a.exact ? (qo.bounds == GEOB_BOUNDS_TIGHT
                          ? "yes: no hole can shorten this path"
                          : "yes, by the paper's rule (no rim edge on the path)")
                   : "no");
    code = CLI_OK;
done:
    geob_form_free(form);
    return code;
}
