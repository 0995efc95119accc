/*
 * geobound: the command-line face of the library.
 *
 *   geobound info MESH|FORM [--json]          what a mesh or a form holds
 *   geobound distance MESH --source V ...     geodesics on the scan
 *   geobound fill MESH -o FILLED.ply ...      the scan with its holes patched
 *   geobound build MESH -o FORM ...           the canonical form
 *   geobound pairs FORM|MESH --pairs P ...    estimates with bounds, many pairs
 *   geobound query FORM|MESH I J ...          one pair
 *   geobound field FORM|MESH --source V ...   one source to every vertex
 *   geobound path MESH|FORM I J ...           the exact shortest path, as points
 *   geobound batch MANIFEST -o DIR ...        a data set, scan after scan
 *   geobound help [COMMAND], geobound COMMAND --help, geobound --version
 * (the table `commands` below holds each one's usage and help).
 *
 * Each subcommand lives in its own cmd_<name>.c and parses its arguments with
 * getopt_long (cli_next_option); this file dispatches (cli_main, which geobound_main.c's
 * main calls), holds each command's help and the helpers they share.
 */
#include "cli.h"

#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const uint8_t cli_scan_rgb[3] = {200, 200, 200}, cli_patch_rgb[3] = {230, 120, 30};

/* Lines every command's help ends with. */
#define COMMON_HELP                                                                        \
    "  -q, --quiet              no summaries or progress on stderr (errors and warnings\n" \
    "                           still)\n"                                                  \
    "  --force                  replace an output that is read-only or has other hard\n"   \
    "                           links (refused by default)\n"                              \
    "  -h, --help               this help\n"
#define QUERY_HELP                                                                            \
    "  --bounds tight|paper     tight (default): certified on exact geodesics; paper:\n"      \
    "                           Wuhrer et al.'s segment and scan geodesic (docs/bounds.md)\n" \
    "  --estimate filled|form   from the filled scan (default) or the canonical form (a\n"    \
    "                           FORM built with samples)\n"                                   \
    "  --geodesics exact|fmm    geodesics on the scan (the bounds) and on the filled scan\n"  \
    "                           (its estimate): exact (default) or fast marching (faster)\n"  \
    "  --slack S                fast marching's allowed excess, in [0, 1) (default 0.05)\n"   \
    "  --threads T              threads (default 0: all)\n"                                   \
    "  --allow-nonmanifold      accept a MESH with non-manifold edges or vertices\n"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *synopsis; /* after "usage: " */
    const char *help;     /* what it does, then its options */
} command;

/* the help as a person reads it: clang-format would join the lines */
/* clang-format off */
static const command commands[] = {
    {"info", cmd_info, "geobound info MESH|FORM [--json]",
     "A mesh's topology report: counts, rim loops, components, and every problem found\n"
     "with the line or byte where it is; or what a form file holds (a damaged file is\n"
     "refused). Exits 1 when the mesh has errors.\n"
     "\n"
     "  --json                   one JSON object; null where a number is not finite; each\n"
     "                           problem with kind, severity, ids, line or byte, message\n"
     COMMON_HELP},
    {"distance", cmd_distance,
     "geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv] [OPTIONS]",
     "The geodesic distance field on the scan from vertex V (0-based), with each path's\n"
     "edge and rim-edge counts (m and m_h). A summary goes to stderr.\n"
     "\n"
     "  --source V               the source vertex (required)\n"
     "  -o, --output FIELD.ply   the mesh with the scalars distance, edges, rim_edges and\n"
     "                           colours ('-': standard output)\n"
     "  --tsv FIELD.tsv          one row per vertex: vertex distance edges rim_edges\n"
     "                           ('-': standard output)\n"
     "  --geodesics exact|fmm    exact (window propagation; default) or fast marching\n"
     "  --update point|planar    fast marching's update (default point)\n"
     "  --no-unfold              fast marching: no unfolding of obtuse triangles\n"
     "  --allow-nonmanifold      accept a mesh with non-manifold edges or vertices\n"
     "  --memory-limit SIZE      refuse arrays larger than SIZE (500M, 2G; default half\n"
     "                           the memory)\n"
     COMMON_HELP},
    {"fill", cmd_fill, "geobound fill MESH -o FILLED.ply [--png PICTURE.png] [OPTIONS]",
     "The mesh with its holes filled: scan vertices first with their ids, then the\n"
     "patches' (a per-vertex `patch` property, and colours). One line per rim loop on\n"
     "stderr: filled, or why not.\n"
     "\n"
     "  -o, --output FILLED.ply  the filled mesh (required; '-': standard output)\n"
     "  --png PICTURE.png        a picture of it, patches in orange, each view from one\n"
     "                           patch's side ('-': standard output)\n"
     "  --views N, --size PX     at most N views (1..6, default 3), PX pixels each\n"
     "  --allow-nonmanifold      accept a mesh with non-manifold edges or vertices\n"
     "  --refuse-crossing        leave open a loop whose patch crosses the scan or itself\n"
     "                           (default: kept and reported; geodesics follow the mesh's\n"
     "                           connectivity, not its embedding)\n"
     COMMON_HELP},
    {"build", cmd_build, "geobound build MESH -o FORM [OPTIONS]",
     "The canonical form: the scan with its holes filled, and farthest point samples\n"
     "embedded in R^K by weighted least-squares MDS, saved to FORM. Progress on stderr:\n"
     "a bar on a terminal, otherwise a line per stage and every few seconds.\n"
     "\n"
     "  -o, --output FORM        the form file (required; '-': standard output)\n"
     "  --samples N              samples (default 500; 0: the fill alone, no embedding)\n"
     "  --dim K                  embedding dimension, 1..16 (default 3)\n"
     "  --solver lbfgs|smacof    the stress minimiser (default lbfgs)\n"
     "  --geodesics exact|fmm    the samples' geodesics (default fmm: exact costs 19-59\n"
     "                           times the time, for a stress within 1 %)\n"
     "  --seed S                 farthest point sampling's first sample\n"
     "  --max-iter I             iteration cap (0: none)\n"
     "  --rel-tol R              stop when stress falls by less than R\n"
     "  --no-fill                keep the holes (estimates then come from the scan)\n"
     "  --threads T              threads (default 0: all)\n"
     "  --allow-nonmanifold      accept a mesh with non-manifold edges or vertices\n"
     "  --memory-limit SIZE      the whole run within SIZE (the mesh, its fill, stencils,\n"
     "                           marches, the store): refused up front past it\n"
     "  --embedded-mesh OUT.ply  the canonical form as a mesh: every vertex at its place\n"
     "                           in R^K (the first 3 coordinates; 0 past K), the scan's\n"
     "                           faces; written with FORM, as a set\n"
     COMMON_HELP},
    {"pairs", cmd_pairs, "geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [OPTIONS]",
     "Estimates with bounds for many pairs. PAIRS has two vertex ids per line (tabs,\n"
     "spaces or commas; a header such as `i j`, blank lines and # comments allowed);\n"
     "ANSWERS the columns i j estimate lower upper error_bound holed_geodesic exact\n"
     "source certified (1: the interval is guaranteed) fmm_distance n_edges n_rim (the\n"
     "marching value, the path's m and m_h). Given a MESH, its holes are filled first.\n"
     "\n"
     "  --pairs PAIRS.tsv        the pairs (required; '-': standard input)\n"
     "  -o, --output ANSWERS.tsv the answers (required; '-': standard output)\n"
     "  --mesh MESH              check that FORM was built from MESH\n"
     QUERY_HELP
     "  --memory-limit SIZE      smaller blocks of pairs, to fit SIZE\n"
     COMMON_HELP},
    {"query", cmd_query, "geobound query FORM|MESH I J [OPTIONS]",
     "One pair, for a person to read: the estimate and where it comes from, the bounds,\n"
     "the scan's own geodesic, whether the pair is exact.\n"
     "\n"
     QUERY_HELP
     COMMON_HELP},
    {"path", cmd_path, "geobound path MESH|FORM I J [-o PATH.tsv|.obj|.ply] [OPTIONS]",
     "The exact shortest path from vertex I to vertex J on the scan, as a polyline on the\n"
     "surface: I, each place the path crosses an edge or passes a vertex, J. Its length,\n"
     "segments and segments along a rim go to stdout (unless -o is '-').\n"
     "\n"
     "  -o, --output PATH        the points: .tsv (x y z a line), .obj (v lines and one l\n"
     "                           line), .ply (vertices and an edge element); '-': TSV on\n"
     "                           standard output\n"
     "  --png PATH.png           a picture of the path on the mesh, I ringed\n"
     "  --views N, --size PX     its views (1..6, default 3) and their size (default 480)\n"
     "  --filled                 on the scan with its holes filled (a MESH is filled\n"
     "                           first; a FORM's fill is used)\n"
     "  --allow-nonmanifold      accept a mesh with non-manifold edges or vertices\n"
     COMMON_HELP},
    {"batch", cmd_batch, "geobound batch MANIFEST -o DIR [OPTIONS]",
     "A data set, scan after scan. MANIFEST is tab separated; its first line names the\n"
     "columns: mesh (required), name, pairs (a file of pairs), sources (vertex ids for\n"
     "fields, separated by commas); paths are relative to the manifest's folder. Each\n"
     "scan gets DIR/NAME/: NAME.form, fill.tsv (a line a rim loop), answers.tsv (with\n"
     "pairs), field-V.ply (a source each), log.txt, and done.tsv once complete;\n"
     "DIR/summary.tsv has a row a scan: status ok, failed (with the reason) or skipped,\n"
     "vertices, rim loops, loops patched, samples, normalised stress, seconds, peak\n"
     "memory. A scan that fails does not stop the batch. Run again, the same command\n"
     "skips every scan done with the same options and inputs whose outputs are whole.\n"
     "Exit status: 0 no scan failed, 1..100 that many failed, 101 more, 255 the batch\n"
     "could not run (usage, manifest, DIR).\n"
     "\n"
     "  -o, --output DIR         the folder of the outputs (required; made if missing)\n"
     "  --samples N              samples of each form (default 500; 0: the fill alone)\n"
     "  --no-form                no embedding: each form the scan and its fill only\n"
     "                           (as --samples 0), which the estimates need\n"
     "  --dim K                  embedding dimension, 1..16 (default 3)\n"
     "  --seed S                 farthest point sampling's first sample\n"
     "  --no-fill                keep the holes\n"
     QUERY_HELP
     "  --memory-limit SIZE      for each scan's store, blocks of pairs and fields\n"
     COMMON_HELP},
    {"field", cmd_field,
     "geobound field FORM|MESH --source V -o FIELD.ply [--png FIELD.png] [OPTIONS]",
     "The estimate and bounds from vertex V to every vertex: PLY scalars estimate, lower,\n"
     "upper, error_bound (relative) and the estimate as colour; a PNG picture of it.\n"
     "\n"
     "  --source V               the source vertex (required)\n"
     "  -o, --output FIELD.ply   the PLY ('-': standard output)\n"
     "  --png FIELD.png          the picture ('-': standard output): the estimate with V\n"
     "                           ringed and isolines, below it the relative error bound;\n"
     "                           -o, --png or both\n"
     "  --views N, --size PX     its views (1..6, default 3), PX pixels each (default 480)\n"
     QUERY_HELP
     "  --memory-limit SIZE      refuse per-vertex arrays larger than SIZE\n"
     COMMON_HELP},
};
/* clang-format on */
enum { N_COMMANDS = sizeof commands / sizeof *commands };

static const command *find_command(const char *name)
{
    for (size_t k = 0; k < N_COMMANDS; k++)
        if (strcmp(commands[k].name, name) == 0)
            return &commands[k];
    return NULL;
}

/* Edits (insert, delete, replace, swap of two neighbours) that turn a into b; names
 * longer than a command's are far from every one. */
static size_t edits(const char *a, const char *b)
{
    enum { LONGEST = 32 };
    size_t na = strlen(a), nb = strlen(b);
    if (na >= LONGEST || nb >= LONGEST)
        return LONGEST;
    size_t d[LONGEST + 1][LONGEST + 1];
    for (size_t i = 0; i <= na; i++)
        for (size_t j = 0; j <= nb; j++) {
            if (i == 0 || j == 0) {
                d[i][j] = i + j;
                continue;
            }
            size_t best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < best)
                best = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < best)
                best = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < best)
                best = d[i - 2][j - 2] + 1;
            d[i][j] = best;
        }
    return d[na][nb];
}

/* The command a mistyped name most likely meant (two edits at most), or NULL. */
static const char *nearest_command(const char *name)
{
    const char *best = NULL;
    size_t best_edits = 3;
    for (size_t k = 0; k < N_COMMANDS; k++) {
        size_t e = edits(name, commands[k].name);
        if (e < best_edits) {
            best_edits = e;
            best = commands[k].name;
        }
    }
    return best;
}

static void usage(FILE *f)
{
    fprintf(f,
            "geobound %s: geodesic distances on meshes with holes, with bounded error\n"
            "\n"
            "usage:\n"
            "  geobound info MESH|FORM [--json]\n"
            "      a mesh's topology report (counts, rim loops, components, problems), or\n"
            "      what a form file holds\n"
            "  geobound distance MESH --source V [-o FIELD.ply] [--tsv FIELD.tsv]\n"
            "      the geodesic distance field on the scan from vertex V, with rim counts\n"
            "  geobound fill MESH -o FILLED.ply [--png PICTURE.png]\n"
            "      the mesh with its holes filled, and what was done to each\n"
            "  geobound build MESH -o FORM [--samples N] [--dim K] [--solver lbfgs|smacof]\n"
            "      the canonical form and the fill (default 500 samples in R^3; --samples 0:\n"
            "      the fill alone)\n"
            "  geobound pairs FORM|MESH --pairs PAIRS.tsv -o ANSWERS.tsv [--bounds tight|paper]\n"
            "      estimates with bounds for many pairs\n"
            "  geobound query FORM|MESH I J\n"
            "      one pair, for a person to read\n"
            "  geobound field FORM|MESH --source V -o FIELD.ply [--png FIELD.png]\n"
            "      estimate and bounds from V to every vertex\n"
            "  geobound path MESH|FORM I J [-o PATH.tsv|.obj|.ply] [--filled]\n"
            "      the exact shortest path from I to J, as points on the surface\n"
            "  geobound batch MANIFEST -o DIR\n"
            "      a data set: every scan's form, fill report, answers and fields, a summary,\n"
            "      resumed where it stopped\n"
            "  geobound help COMMAND     (or geobound COMMAND --help): a command's options\n"
            "  geobound --version\n"
            "\n"
            "MESH is a PLY, OFF, OBJ or STL file; vertex ids are 0-based. Options take\n"
            "`--opt value` or `--opt=value`; an output '-' is standard output, --pairs -\n"
            "standard input. Data goes to files or standard output, summaries and progress to\n"
            "stderr (-q, --quiet: none). Outputs are written whole or not at all; SIGINT and\n"
            "SIGTERM stop cleanly (docs/cli.md). Exit status: 0 success, 1 failure, 2 usage;\n"
            "stopped by a signal: by that signal.\n",
            geob_version_string());
}

bool cli_help(FILE *f, const char *name)
{
    if (!name) {
        usage(f);
        return true;
    }
    const command *c = find_command(name);
    if (!c)
        return false;
    fprintf(f, "usage: %s\n\n%s", c->synopsis, c->help);
    return true;
}

int cli_main(int argc, char **argv)
{
    cli_install_signals();
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "help") == 0) {
        if (argc > 2 && strcmp(cmd, "help") == 0) {
            if (cli_help(stdout, argv[2]))
                return CLI_OK;
            cli_error(CLI_USAGE, "help: unknown command '%s'", argv[2]);
            usage(stderr);
            return CLI_USAGE;
        }
        usage(stdout);
        return CLI_OK;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0) {
        printf("geobound %s\n", geob_version_string());
        return CLI_OK;
    }
    const command *c = find_command(cmd);
    if (c)
        return c->run(argc - 1, argv + 1);
    const char *meant = nearest_command(cmd);
    if (meant)
        fprintf(stderr, "geobound: unknown command '%s'; did you mean '%s'?\n", cmd, meant);
    else
        fprintf(stderr, "geobound: unknown command '%s'\n", cmd);
    fprintf(stderr, "(geobound help: every command)\n");
    return CLI_USAGE;
}

/* ---- options ---------------------------------------------------------------- */

static bool quiet; /* --quiet, set while the options are parsed */
static bool force; /* --force: outputs replaced whatever their mode and links */

void cli_note(const char *fmt, ...)
{
    if (quiet)
        return;
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
}

/* How an option is written, for messages: "-o" or "--source". */
static void option_label(char *buf, size_t size, const struct option *opts, int id)
{
    for (const struct option *o = opts; o->name; o++)
        if (o->val == id && id >= 256) {
            snprintf(buf, size, "--%s", o->name);
            return;
        }
    snprintf(buf, size, id > 0 && id < 256 ? "-%c" : "an option", id);
}

/* The next option of a subcommand (argv[0] is its name; positional arguments are left
 * in argv[optind..argc)): its id with *value set, CLI_OPT_END, CLI_OPT_HELP after
 * printing the command's help on stdout, or CLI_OPT_BAD after saying what is wrong (an
 * unknown option, a missing value). --quiet and --force are handled here. opts ends
 * with a zero entry. */
static int cli_getopt(int argc, char **argv, const char *cmd, const struct option *opts,
                      const char **value)
{
    /* the short options: the table's entries with a character id; ':' first, so that a
     * missing value is told from an unknown option */
    char shorts[64] = ":";
    size_t n = 1;
    for (const struct option *o = opts; o->name; o++)
        if (o->val > 0 && o->val < 256 && n + 3 < sizeof shorts) {
            shorts[n++] = (char)o->val;
            if (o->has_arg == required_argument)
                shorts[n++] = ':';
        }
    shorts[n] = '\0';
    for (;;) {
        opterr = 0;
        int c = getopt_long(argc, argv, shorts, opts, NULL);
        *value = optarg;
        if (c == OPT_QUIET || c == OPT_FORCE) {
            *(c == OPT_QUIET ? &quiet : &force) = true;
            continue;
        }
        if (c == -1)
            return CLI_OPT_END;
        if (c == OPT_HELP) {
            cli_help(stdout, cmd);
            return CLI_OPT_HELP;
        }
        /* a long option that failed: getopt_long has stepped past it */
        const char *text = optind > 0 && optind <= argc ? argv[optind - 1] : "";
        char label[64];
        option_label(label, sizeof label, opts, optopt);
        if (c == ':') {
            cli_usage(cmd, "%s needs a value", strncmp(text, "--", 2) == 0 ? text : label);
            return CLI_OPT_BAD;
        }
        if (c == '?') {
            if (optopt >= 256 || (optopt && strncmp(text, "--", 2) == 0 && strchr(text, '=')))
                cli_usage(cmd, "%.*s takes no value ('%s')", (int)strcspn(text, "="), text, text);
            else if (optopt >= '0' && optopt <= '9') {
                /* "-1" where an id goes: a bad vertex id, not an option; the whole
                 * argument, which getopt_long steps past once it is used up */
                const char *id =
                    optind < argc && argv[optind][0] == '-' && argv[optind][1] == optopt
                        ? argv[optind]
                        : text;
                cli_usage(cmd, "'%s' is not a vertex id (0-based)", id);
            } else if (optopt)
                cli_usage(cmd, "unknown option '-%c'", optopt);
            else if (strchr(text, '=') && strncmp(text, "--", 2) == 0)
                cli_usage(cmd, "'%s': unknown option, or one that takes no value", text);
            else
                cli_usage(cmd, "unknown or ambiguous option '%s'", text);
            return CLI_OPT_BAD;
        }
        return c;
    }
}

int cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "geobound: %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    const command *c = find_command(cmd);
    if (c)
        fprintf(stderr, "usage: %s\n(geobound help %s: every option)\n", c->synopsis, cmd);
    return CLI_USAGE;
}

const char *cli_output_path(const char *arg)
{
    return arg && strcmp(arg, "-") == 0 ? "/dev/stdout" : arg;
}

const char *cli_output_name(const char *arg)
{
    return arg && strcmp(arg, "-") == 0 ? "standard output" : arg;
}

/* Whether two output paths name one file, whatever their spelling: the same file, or
 * the same name in the same directory (compared by device and inode). The set's second
 * rename would replace the first output. */
static bool same_output(const char *a, const char *b)
{
    if (strcmp(a, b) == 0)
        return true;
    struct stat sa, sb;
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    const char *na = strrchr(a, '/'), *nb = strrchr(b, '/');
    if (strcmp(na ? na + 1 : a, nb ? nb + 1 : b) != 0)
        return false;
    char *da = na ? strndup(a, (size_t)(na - a) + (na == a)) : strdup(".");
    char *db = nb ? strndup(b, (size_t)(nb - b) + (nb == b)) : strdup(".");
    bool same = da && db && stat(da, &sa) == 0 && stat(db, &sb) == 0 && sa.st_dev == sb.st_dev &&
                sa.st_ino == sb.st_ino;
    free(da);
    free(db);
    return same;
}

bool cli_outputs_ok(const char *cmd, const char *const *args, const bool *binary, size_t n)
{
    size_t n_stdout = 0;
    for (size_t k = 0; k < n; k++)
        for (size_t l = k + 1; args[k] && strcmp(args[k], "-") != 0 && l < n; l++)
            if (args[l] && strcmp(args[l], "-") != 0 && same_output(args[k], args[l])) {
                cli_usage(cmd, "'%s' and '%s' name the same file: each output needs its own",
                          args[k], args[l]);
                return false;
            }
    for (size_t k = 0; k < n; k++) {
        if (!args[k] || strcmp(args[k], "-") != 0)
            continue;
        if (++n_stdout > 1) {
            cli_usage(cmd, "one output at a time can go to standard output ('-')");
            return false;
        }
        if (binary[k] && isatty(STDOUT_FILENO)) {
            cli_error(CLI_USAGE,
                      "%s: standard output is a terminal: not writing a binary "
                      "file to it (redirect it, or name a file)",
                      cmd);
            return false;
        }
    }
    return true;
}

/* ---- progress ------------------------------------------------------------------ */

/* Off a terminal, at most one line a stage this often: a log shows a long stage moving
 * without filling up (the library reports every few seconds at least, often more). */
#define CLI_PROGRESS_INTERVAL 2.0

const char *cli_stage_name(geob_stage s)
{
    switch (s) {
    case GEOB_STAGE_FILL: return "filling";
    case GEOB_STAGE_FMM: return "marching";
    case GEOB_STAGE_SAMPLE: return "sampling";
    case GEOB_STAGE_DISSIM: return "geodesics";
    case GEOB_STAGE_CMDS: return "classical MDS";
    case GEOB_STAGE_LSMDS: return "least squares";
    case GEOB_STAGE_QUERY: return "queries";
    case GEOB_STAGE_VERTICES: return "vertices";
    }
    return "working";
}

void cli_progress_init(cli_progress *p)
{
    memset(p, 0, sizeof *p);
    p->tty = isatty(STDERR_FILENO) != 0;
    p->stage = -1;
    p->t0 = cli_seconds();
}

int cli_progress_report(void *user, const geob_progress *p)
{
    cli_progress *bar = user;
    double fraction = fmin(fmax(p->fraction, 0.0), 1.0), now = cli_seconds();
    bool new_stage = (int)p->stage != bar->stage;
    if (quiet) {
        /* nothing shown */
    } else if (bar->tty) {
        int filled = (int)lrint(30 * fraction);
        char cells[31];
        memset(cells, '#', (size_t)filled);
        memset(cells + filled, '.', (size_t)(30 - filled));
        cells[30] = '\0';
        fprintf(stderr, "\r  %-14s [%s] %3.0f%%", cli_stage_name(p->stage), cells, 100 * fraction);
        if (!isnan(p->stress))
            fprintf(stderr, "  stress %.6g", p->stress);
        fprintf(stderr, "   ");
        fflush(stderr);
        bar->drawn = true;
    } else if (new_stage || now - bar->last_line >= CLI_PROGRESS_INTERVAL ||
               (fraction >= 1.0 && bar->last_fraction < 1.0 && bar->lines_in_stage > 1)) {
        /* a line per report: a log or a pipe cannot take \r updates; a stage's first
         * says it starts, not "0%", which reads as nothing done */
        if (new_stage && fraction == 0.0)
            fprintf(stderr, "  %-14s start", cli_stage_name(p->stage));
        else
            fprintf(stderr, "  %-14s %3.0f%%", cli_stage_name(p->stage), 100 * fraction);
        if (!isnan(p->stress))
            fprintf(stderr, "  stress %.6g", p->stress);
        fprintf(stderr, "  (%.1f s)\n", now - bar->t0);
        fflush(stderr);
        bar->last_line = now;
        bar->last_fraction = fraction;
        bar->lines_in_stage = new_stage ? 1 : bar->lines_in_stage + 1;
    }
    bar->stage = (int)p->stage;
    return cli_stop_requested(NULL, p); /* SIGINT or SIGTERM: stop at the next safe point */
}

void cli_progress_end(cli_progress *p)
{
    if (p->drawn)
        fputc('\n', stderr);
    p->drawn = false;
}

int cli_fail_status(geob_status st, const char *what)
{
    fprintf(stderr, "geobound: %s: %s\n", what,
            geob_errmsg()[0] ? geob_errmsg() : geob_strerror(st));
    return CLI_FAILED;
}

int cli_error(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("geobound: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

bool cli_parse_int(const char *text, long lo, long hi, const char *what, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi) {
        cli_error(CLI_USAGE, "%s: '%s' is not an integer in %ld..%ld", what, text, lo, hi);
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_id(const char *text, size_t limit, const char *what, geob_id *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(text, &end, 10);
    if (errno || end == text || *end || text[0] == '-') {
        cli_error(CLI_USAGE, "%s: '%s' is not a vertex id (0-based)", what, text);
        return false;
    }
    if (v >= limit) {
        if (limit == 0)
            cli_error(CLI_USAGE, "%s: vertex %llu does not exist; the mesh has no vertices", what,
                      v);
        else
            cli_error(CLI_USAGE, "%s: vertex %llu does not exist; the mesh has %zu (ids 0..%zu)",
                      what, v, limit, limit - 1);
        return false;
    }
    *out = (geob_id)v;
    return true;
}

bool cli_parse_geodesics(const char *text, geob_geodesics *out)
{
    if (strcmp(text, "exact") == 0)
        *out = GEOB_GEODESICS_EXACT;
    else if (strcmp(text, "fmm") == 0)
        *out = GEOB_GEODESICS_FMM;
    else {
        cli_error(CLI_USAGE, "--geodesics %s: use exact or fmm", text);
        return false;
    }
    return true;
}

/* One of the query options (CLI_QUERY_OPTIONS but --allow-nonmanifold) into *qo: 1 taken,
 * 0 not one of them, -1 a bad value (reported). */
static int query_option(int id, const char *value, const char *cmd, geob_query_options *qo)
{
    switch (id) {
    case OPT_BOUNDS:
        if (strcmp(value, "tight") == 0)
            qo->bounds = GEOB_BOUNDS_TIGHT;
        else if (strcmp(value, "paper") == 0)
            qo->bounds = GEOB_BOUNDS_PAPER;
        else
            return cli_usage(cmd, "--bounds %s: use tight or paper", value), -1;
        return 1;
    case OPT_SLACK: {
        char *end;
        errno = 0;
        double s = strtod(value, &end);
        if (errno || end == value || *end || !(s >= 0 && s < 1))
            return cli_usage(cmd,
                             "--slack %s: a number in [0, 1) (fast marching's allowed "
                             "excess)",
                             value),
                   -1;
        qo->fmm_slack = s;
        return 1;
    }
    case OPT_ESTIMATE:
        if (strcmp(value, "filled") == 0)
            qo->estimate = GEOB_ESTIMATE_FILLED;
        else if (strcmp(value, "form") == 0)
            qo->estimate = GEOB_ESTIMATE_FORM;
        else
            return cli_usage(cmd, "--estimate %s: use filled or form", value), -1;
        return 1;
    case OPT_GEODESICS: return cli_parse_geodesics(value, &qo->geodesics) ? 1 : -1;
    case OPT_THREADS: {
        long t;
        if (!cli_parse_int(value, 0, 4096, "--threads", &t))
            return -1;
        qo->n_threads = (int)t;
        return 1;
    }
    default: return 0;
    }
}

bool cli_is_form_file(const char *path)
{
    /* without blocking: a fifo is no form, and the mesh reader then says what it is */
    char magic[8] = {0};
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return false;
    struct stat sb;
    ssize_t got = fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode) ? read(fd, magic, sizeof magic) : 0;
    close(fd);
    return got == (ssize_t)sizeof magic && memcmp(magic, "GEOBFORM", sizeof magic) == 0;
}

geob_mesh *cli_read_mesh(const char *path, bool allow_nonmanifold, const char *cmd)
{
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = allow_nonmanifold;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_read(path, &mo, &mesh);
    if (st) {
        cli_fail_status(st, cmd);
        /* refused for its non-manifold edges or vertices alone: say how to run on it */
        mo.keep_invalid = 1;
        if (!allow_nonmanifold && geob_mesh_read(path, &mo, &mesh) == GEOB_OK) {
            size_t topology = geob_mesh_problem_count(mesh, GEOB_PROBLEM_NONMANIFOLD_EDGE) +
                              geob_mesh_problem_count(mesh, GEOB_PROBLEM_NONMANIFOLD_VERTEX);
            if (topology && topology == geob_mesh_n_errors(mesh))
                fprintf(stderr, "  (a non-manifold mesh: --allow-nonmanifold runs on it)\n");
        }
        geob_mesh_free(mesh);
        mesh = NULL;
    }
    return mesh;
}

/* A form on a non-manifold mesh answers, but the bounds' argument assumes a manifold
 * surface (geob_answer_certified): say so once, whatever -q says. */
static geob_form *warn_if_uncertified(geob_form *form, const char *path, const char *cmd)
{
    const geob_mesh *mesh = form ? geob_form_mesh(form) : NULL;
    size_t edges = mesh ? geob_mesh_n_nonmanifold_edges(mesh) : 0;
    size_t verts = mesh ? geob_mesh_n_nonmanifold_vertices(mesh) : 0;
    if (edges || verts)
        fprintf(stderr,
                "geobound: %s: %s: %zu non-manifold edges and %zu non-manifold "
                "vertices: the bounds assume a manifold surface, so none is certified "
                "(certified 0)\n",
                cmd, path, edges, verts);
    return form;
}

geob_form *cli_load_model(const char *path, const char *mesh_path, bool allow_nonmanifold,
                          const char *cmd)
{
    /* not a form (or not readable): the mesh reader says what is wrong with it */
    bool is_form = cli_is_form_file(path);
    geob_form *form = NULL;
    geob_mesh *mesh = NULL;
    geob_status st;
    if (!is_form) {
        if (mesh_path) {
            cli_usage(cmd, "--mesh checks a form against its mesh; %s is a mesh", path);
            return NULL;
        }
        geob_form_options fo;
        geob_form_options_init(&fo);
        fo.n_samples = 0; /* the scan and its fill: all the default estimates need */
        cli_progress bar;
        cli_progress_init(&bar);
        fo.progress = cli_progress_report;
        fo.progress_user = &bar;
        if (!(mesh = cli_read_mesh(path, allow_nonmanifold, cmd)))
            return NULL;
        /* signals not deferred: nothing is written, so a signal ends it at once */
        st = geob_form_build(mesh, &fo, &form);
        cli_progress_end(&bar);
        if (st)
            cli_fail_status(st, cmd);
        else
            cli_report_fill(path, geob_form_fill(form), cli_seconds() - bar.t0);
        geob_mesh_free(mesh);
        return warn_if_uncertified(form, path, cmd);
    }
    if ((st = geob_form_load(path, &form))) {
        cli_fail_status(st, cmd);
        return NULL;
    }
    if (mesh_path) {
        geob_mesh_options mo;
        geob_mesh_options_init(&mo);
        mo.allow_nonmanifold = 1; /* as the form's own mesh is accepted when loaded */
        if ((st = geob_mesh_read(mesh_path, &mo, &mesh)) ||
            (st = geob_form_check_mesh(form, mesh))) {
            cli_error(CLI_FAILED, "%s: %s: %s", cmd, st == GEOB_EMISMATCH ? mesh_path : "mesh",
                      geob_errmsg());
            geob_form_free(form);
            form = NULL;
        }
        geob_mesh_free(mesh);
    }
    return warn_if_uncertified(form, path, cmd);
}

void cli_report_fill(const char *path, const geob_fill *fill, double seconds)
{
    size_t n_loops = geob_fill_n_loops(fill);
    if (!quiet) {
        fprintf(stderr, "%s: %zu of %zu rim loops filled", path, geob_fill_n_filled(fill), n_loops);
        if (seconds >= 0)
            fprintf(stderr, " (%.2f s)", seconds);
        fputc('\n', stderr);
    }
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop r;
        if (geob_fill_loop_report(fill, k, &r) == GEOB_OK && !r.filled)
            fprintf(stderr,
                    "  %s: loop %zu (%zu rim edges) left open: %s; estimates near it "
                    "come from the scan\n",
                    path, r.loop, r.n_rim_edges, r.reason);
    }
}

double cli_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- signals ---------------------------------------------------------------
 * SIGINT and SIGTERM end any command cleanly: no temporary is left and an old output
 * stays as it was. Outside the library the handler removes the command's own
 * temporary (unlink is async-signal-safe) and lets the signal kill the process, so
 * that the caller sees death by that signal (the shell's 130 or 143). Inside a
 * library call that makes files or polls a progress callback, killing would leave the
 * library's temporary, so the signal is only noted there (sigaction with SA_RESTART,
 * so the writes it interrupts resume) and acted on when the call returns; progress
 * callbacks return it, so a long build or batch stops at its next safe point. Blocking
 * the signals instead would not do: OpenMP's worker threads, started earlier with
 * open masks, would take them. A second signal during a long call acts at once. */
static volatile sig_atomic_t caught_signal;  /* SIGINT or SIGTERM, 0 before either */
static volatile sig_atomic_t deferring;      /* > 0: inside a library call */
static volatile sig_atomic_t deferring_save; /* > 0: a save, never cut short */
/* The command's own temporaries: a command writes up to CLI_OUTPUTS outputs as a set */
enum { CLI_OUTPUTS = 4 };
static volatile sig_atomic_t have_temp[CLI_OUTPUTS];
static char temp_path[CLI_OUTPUTS][4096]; /* temporary k, if have_temp[k] */

static void die_by_signal(int sig)
{
    for (int k = 0; k < CLI_OUTPUTS; k++)
        if (have_temp[k])
            unlink(temp_path[k]);
    signal(sig, SIG_DFL);
    raise(sig); /* from the handler, delivered on its return */
}

static void on_signal(int sig)
{
    bool again = caught_signal != 0;
    caught_signal = sig;
    if (deferring_save || (deferring && !again))
        return;
    die_by_signal(sig);
}

void cli_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    /* a signal ignored when the command started (nohup, a background job of a script)
     * stays ignored, as the shell meant */
    int sigs[] = {SIGINT, SIGTERM};
    for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
        struct sigaction old;
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
            sigaction(sigs[k], &sa, NULL);
    }
}

void cli_defer_signals(bool save)
{
    deferring++;
    if (save)
        deferring_save++;
}

void cli_undefer_signals(bool save)
{
    if (save)
        deferring_save--;
    if (--deferring == 0 && caught_signal)
        die_by_signal(caught_signal);
}

int cli_stop_requested(void *user, const geob_progress *p)
{
    (void)user;
    (void)p;
    return caught_signal != 0;
}

bool cli_check_output(const char *path, const char *cmd)
{
    if (!path)
        return true;
    cli_defer_signals(true); /* the check makes and removes a temporary */
    geob_status st = geob_output_check_flags(path, force ? GEOB_OUTPUT_REPLACE_ANY : 0);
    cli_undefer_signals(true);
    if (st)
        cli_error(CLI_FAILED, "%s: %s", cmd, geob_errmsg());
    return st == GEOB_OK;
}

/* ---- output files: the library's writer, its temporary known to the handler ---- */

bool cli_output_open(cli_output *out, const char *path)
{
    memset(out, 0, sizeof *out);
    out->slot = -1;
    /* A fifo or a device is written in place, with no temporary to lose, and its open
     * waits for a reader: a signal there ends the command at once. Anything else gets a
     * temporary, which must be known to the handler before a signal may end us. */
    struct stat sb;
    bool in_place = stat(path, &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISDIR(sb.st_mode);
    if (!in_place)
        cli_defer_signals(true);
    geob_status st = geob_output_open_flags(path, force ? GEOB_OUTPUT_REPLACE_ANY : 0, &out->w);
    const char *tmp = geob_output_temp_path(out->w); /* NULL: written in place */
    for (int k = 0; st == GEOB_OK && tmp && k < CLI_OUTPUTS && out->slot < 0; k++)
        if (!have_temp[k] && strlen(tmp) < sizeof temp_path[k]) {
            memcpy(temp_path[k], tmp, strlen(tmp) + 1);
            have_temp[k] = 1;
            out->slot = k;
        }
    assert(!tmp || st || out->slot >= 0); /* at most CLI_OUTPUTS outputs at a time */
    if (!in_place)
        cli_undefer_signals(true);
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    return st == GEOB_OK;
}

/* The temporary is renamed or removed: the handler no longer needs it. */
static void forget_temp(cli_output *out)
{
    if (out->slot >= 0)
        have_temp[out->slot] = 0;
    out->slot = -1;
}

void cli_output_printf(cli_output *out, const char *fmt, ...)
{
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    /* lines are short by design; a longer one is a bug of the command */
    assert(n >= 0 && (size_t)n < sizeof line);
    if (n > 0)
        geob_output_write(out->w, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
}

void cli_output_bytes(cli_output *out, const void *data, size_t n)
{
    geob_output_write(out->w, data, n);
}

bool cli_output_ply(cli_output *out, const geob_mesh *mesh, const char *comment, const uint8_t *rgb,
                    size_t n_scalars, const char *const *names, const double *const *values)
{
    geob_ply_options po;
    geob_ply_options_init(&po);
    po.comment = comment;
    po.rgb = rgb;
    po.n_scalars = n_scalars;
    po.scalar_names = names;
    po.scalars = values;
    geob_status st = geob_mesh_write_ply_to(mesh, out->w, &po);
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    return st == GEOB_OK;
}

bool cli_output_png(cli_output *out, const geob_mesh *mesh, const uint8_t *rgb,
                    const geob_render_options *ro)
{
    geob_status st = geob_render_png_to(mesh, rgb, out->w, ro);
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    return st == GEOB_OK;
}

bool cli_output_commit(cli_output *out)
{
    return cli_outputs_commit(out, 1);
}

bool cli_outputs_commit(cli_output *outs, size_t n)
{
    geob_status st = GEOB_OK;
    /* Every output complete on disk first: a full disk shows here, before any rename.
     * A signal may still end the command (the handler removes the temporaries), so a
     * fifo whose reader stalls cannot hold it. The renames are never cut short. */
    for (size_t k = 0; k < n && st == GEOB_OK; k++)
        st = geob_output_finish(outs[k].w);
    cli_defer_signals(true);
    for (size_t k = 0; k < n; k++) {
        if (st == GEOB_OK)
            st = geob_output_commit(outs[k].w); /* a rename */
        else
            geob_output_free(outs[k].w);
        outs[k].w = NULL;
        forget_temp(&outs[k]);
    }
    if (st)
        cli_error(CLI_FAILED, "%s", geob_errmsg());
    cli_undefer_signals(true);
    return st == GEOB_OK;
}

void cli_outputs_abandon(cli_output *outs, size_t n)
{
    cli_defer_signals(true);
    for (size_t k = 0; k < n; k++) {
        geob_output_free(outs[k].w);
        outs[k].w = NULL;
        forget_temp(&outs[k]);
    }
    cli_undefer_signals(true);
}

/* --views N and --size PIXELS into *p: 1 taken, 0 not one of them, -1 a bad value
 * (reported). */
static int picture_option(int id, const char *value, const char *cmd, cli_picture_size *p)
{
    long v;
    char what[64];
    if (id != OPT_VIEWS && id != OPT_SIZE)
        return 0;
    snprintf(what, sizeof what, "%s: --%s", cmd, id == OPT_VIEWS ? "views" : "size");
    if (!cli_parse_int(value, id == OPT_VIEWS ? 1 : 16, id == OPT_VIEWS ? 6 : 4096, what, &v))
        return -1;
    *(id == OPT_VIEWS ? &p->views : &p->size) = (int)v;
    return 1;
}

/* The options several commands share (cli.h), and which commands take them. */
static const struct shared_option {
    struct option entry;
    unsigned takes; /* 0: every command */
} shared_options[] = {
    {{"output", required_argument, NULL, OPT_OUTPUT}, CLI_TAKES_OUTPUT},
    {{"png", required_argument, NULL, OPT_PNG}, CLI_TAKES_PNG},
    {{"views", required_argument, NULL, OPT_VIEWS}, CLI_TAKES_PICTURE},
    {{"size", required_argument, NULL, OPT_SIZE}, CLI_TAKES_PICTURE},
    {{"source", required_argument, NULL, OPT_SOURCE}, CLI_TAKES_SOURCE},
    {{"memory-limit", required_argument, NULL, OPT_MEMORY_LIMIT}, CLI_TAKES_MEMORY_LIMIT},
    {{"bounds", required_argument, NULL, OPT_BOUNDS}, CLI_TAKES_QUERY},
    {{"estimate", required_argument, NULL, OPT_ESTIMATE}, CLI_TAKES_QUERY},
    {{"geodesics", required_argument, NULL, OPT_GEODESICS}, CLI_TAKES_QUERY},
    {{"slack", required_argument, NULL, OPT_SLACK}, CLI_TAKES_QUERY},
    {{"threads", required_argument, NULL, OPT_THREADS}, CLI_TAKES_QUERY},
    {{"allow-nonmanifold", no_argument, NULL, OPT_ALLOW_NONMANIFOLD},
     CLI_TAKES_NONMANIFOLD | CLI_TAKES_QUERY},
    {{"help", no_argument, NULL, OPT_HELP}, 0},
    {{"quiet", no_argument, NULL, OPT_QUIET}, 0},
    {{"force", no_argument, NULL, OPT_FORCE}, 0},
};
/* getopt's table holds at most this many entries: a command's own and the shared. */
enum { CLI_MAX_OPTIONS = 48 };

int cli_flag_options(int argc, char **argv, const char *cmd, const struct option *own, cli_args *a,
                     bool *given)
{
    const char *value;
    *given = false;
    for (int c; (c = cli_next_option(argc, argv, cmd, own, a, &value)) != CLI_OPT_END;) {
        if (c != own[0].val)
            return cli_options_stop(c, cmd);
        *given = true;
    }
    return -1;
}

int cli_next_option(int argc, char **argv, const char *cmd, const struct option *own, cli_args *a,
                    const char **value)
{
    /* getopt_long's table: the command's own options, then the shared ones it takes */
    enum { N_SHARED = sizeof shared_options / sizeof *shared_options };
    struct option opts[CLI_MAX_OPTIONS];
    size_t n = 0, n_own = 0;
    while (own && own[n_own].name)
        n_own++;
    if (n_own + N_SHARED >= CLI_MAX_OPTIONS || ((a->takes & CLI_TAKES_QUERY) && !a->qo))
        abort(); /* the command's tables are wrong: no input can cause it */
    for (size_t k = 0; k < n_own; k++)
        opts[n++] = own[k];
    for (size_t k = 0; k < N_SHARED; k++)
        if (!shared_options[k].takes || (shared_options[k].takes & a->takes))
            opts[n++] = shared_options[k].entry;
    opts[n] = (struct option){NULL, 0, NULL, 0};
    for (;;) {
        int c = cli_getopt(argc, argv, cmd, opts, value);
        switch (c) {
        case OPT_OUTPUT: a->out_arg = *value; continue;
        case OPT_PNG: a->png_arg = *value; continue;
        case OPT_SOURCE: a->source_text = *value; continue;
        case OPT_ALLOW_NONMANIFOLD: a->allow_nonmanifold = true; continue;
        case OPT_MEMORY_LIMIT: {
            char what[64];
            snprintf(what, sizeof what, "%s: --memory-limit", cmd);
            if (!cli_parse_size(*value, what, &a->memory_limit))
                return CLI_OPT_BAD;
            continue;
        }
        default: break;
        }
        int took = a->takes & CLI_TAKES_PICTURE ? picture_option(c, *value, cmd, &a->picture) : 0;
        if (!took && (a->takes & CLI_TAKES_QUERY))
            took = query_option(c, *value, cmd, a->qo);
        if (took < 0)
            return CLI_OPT_BAD;
        if (!took)
            return c;
    }
}

int cli_options_stop(int c, const char *cmd)
{
    if (c == CLI_OPT_HELP)
        return CLI_OK;
    if (c == CLI_OPT_BAD)
        return CLI_USAGE;
    return cli_usage(cmd, "option %d not handled", c);
}

const char *cli_one_input(int argc, char **argv, const char *cmd, const char *what,
                          const char *noun)
{
    if (optind == argc)
        cli_usage(cmd, "%s is needed", what);
    else if (argc - optind > 1)
        cli_usage(cmd, "one %s at a time ('%s' and '%s')", noun, argv[optind], argv[optind + 1]);
    else
        return argv[optind];
    return NULL;
}

/* ---- sizes ---------------------------------------------------------------- */

bool cli_memory_ok(size_t limit, size_t n, size_t bytes_each, const char *what, const char *cmd)
{
    if (!limit) {
        /* the library's default for its own store: half the physical memory */
        long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
        limit = pages > 0 && page > 0 ? (size_t)pages / 2 * (size_t)page : SIZE_MAX;
    }
    if (bytes_each && n > limit / bytes_each) {
        cli_error(CLI_FAILED,
                  "%s: %s: %zu x %zu bytes = %.4g MiB, more than the memory limit "
                  "of %.4g MiB (--memory-limit) [GEOB_ELIMIT]",
                  cmd, what, n, bytes_each, (double)n * (double)bytes_each / 1048576.0,
                  (double)limit / 1048576.0);
        return false;
    }
    return true;
}

bool cli_parse_size(const char *text, const char *what, size_t *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    double unit = 1;
    switch (*end) {
    case 'k':
    case 'K':
        unit = 1024.0;
        end++;
        break;
    case 'm':
    case 'M':
        unit = 1024.0 * 1024;
        end++;
        break;
    case 'g':
    case 'G':
        unit = 1024.0 * 1024 * 1024;
        end++;
        break;
    case 't':
    case 'T':
        unit = 1024.0 * 1024 * 1024 * 1024;
        end++;
        break;
    default: break;
    }
    if (*end == 'B' || *end == 'b')
        end++;
    if (errno || end == text || *end || !(v > 0) || v * unit >= 0x1p63) {
        cli_error(CLI_USAGE,
                  "%s %s: a size such as 500M or 2G (bytes; K, M, G, T: powers "
                  "of 1024)",
                  what, text);
        return false;
    }
    if (v * unit < 1024) { /* 0.5 would round to 0, and no run fits in less than 1K */
        cli_error(CLI_USAGE,
                  "%s %s: under 1K; a size such as 500M or 2G (bytes; K, M, G, "
                  "T: powers of 1024)",
                  what, text);
        return false;
    }
    *out = (size_t)(v * unit);
    return true;
}

/* The length of the well-formed UTF-8 sequence at p (1 to 4), or 0 if it is none: a
 * stray continuation byte, a truncated or overlong sequence, a surrogate or a code
 * point past U+10FFFF. */
static int utf8_length(const unsigned char *p)
{
    int n = p[0] < 0x80                   ? 1
            : p[0] >= 0xc2 && p[0] < 0xe0 ? 2
            : p[0] >= 0xe0 && p[0] < 0xf0 ? 3
            : p[0] >= 0xf0 && p[0] < 0xf5 ? 4
                                          : 0;
    for (int k = 1; k < n; k++)
        if ((p[k] & 0xc0) != 0x80)
            return 0;
    if ((n == 3 && p[0] == 0xe0 && p[1] < 0xa0) || (n == 3 && p[0] == 0xed && p[1] >= 0xa0) ||
        (n == 4 && p[0] == 0xf0 && p[1] < 0x90) || (n == 4 && p[0] == 0xf4 && p[1] >= 0x90))
        return 0;
    return n;
}

void cli_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        int n = *p >= 0x80 ? utf8_length(p) : 1;
        if (n == 0) {
            fputs("\\ufffd", f); /* not UTF-8 (a file name's raw bytes): JSON cannot hold it */
            continue;
        }
        if (n > 1) {
            fwrite(p, 1, (size_t)n, f);
            p += n - 1;
            continue;
        }
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}
