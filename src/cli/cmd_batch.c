/*
 * geobound batch MANIFEST -o DIR [OPTIONS]: a data set, scan after scan.
 *
 * MANIFEST is tab separated, its first line naming the columns: `mesh` (required),
 * `name`, `pairs` (a file of pairs) and `sources` (vertex ids for fields, separated by
 * commas); paths are relative to the manifest's folder. Each scan gets DIR/NAME/ with
 * what the single commands write: NAME.form (build), fill.tsv (a line a rim loop),
 * answers.tsv (pairs), field-V.ply (field) and log.txt (what the commands said), and
 * done.tsv last, which records the options, the inputs' sizes and times, the figures
 * and every output's size and checksum. DIR/summary.tsv has a row a scan, rewritten
 * whole after each.
 *
 * Each scan runs in a child process of its own (batch_fork), so that a scan that fails
 * in any way, a bad file, a refused mesh, memory exhausted or a crash, is recorded with
 * its reason and the batch goes on; the child's resource use gives the scan's peak
 * memory. Every file is written beside its target and renamed whole (cli_output). A
 * rerun of the same command skips each scan whose done.tsv matches the options and
 * inputs and whose outputs still have the recorded sizes and checksums, so a batch that
 * was killed resumes where it stopped.
 *
 * Exit status, as GNU parallel's: 0 when no scan failed; 1..100 that many failed; 101
 * more than 100; 255 the batch itself could not run (a bad manifest, DIR unwritable,
 * usage).
 */
#include "batch.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

enum { BATCH_FIELD = 4096 }; /* the longest manifest line */

/* The version of done.tsv: a record of another version is not trusted. */
#define BATCH_RECORD_VERSION "geobound batch record 1"

/* ---- the manifest ------------------------------------------------------------------ */

static char *copy_text(const char *s, size_t n)
{
    char *c = malloc(n + 1);
    if (c) {
        memcpy(c, s, n);
        c[n] = '\0';
    }
    return c;
}

/* path as written, or under the manifest's folder when relative; NULL without memory */
static char *resolve_path(const char *folder, const char *path)
{
    if (path[0] == '/' || !folder[0])
        return copy_text(path, strlen(path));
    size_t n = strlen(folder) + strlen(path) + 2;
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s/%s", folder, path);
    return p;
}

/* A scan's name: letters, digits, '.', '_', '-', not starting with '.', at most
 * BATCH_NAME bytes, and not the summary's. */
static bool name_ok(const char *name)
{
    if (!name[0] || name[0] == '.' || strlen(name) > BATCH_NAME || !strcmp(name, "summary.tsv"))
        return false;
    for (const char *c = name; *c; c++)
        if (!(isalnum((unsigned char)*c) || *c == '.' || *c == '_' || *c == '-'))
            return false;
    return true;
}

/* The mesh file's name without its folder and extension. */
static char *name_from_mesh(const char *mesh)
{
    const char *base = strrchr(mesh, '/');
    base = base ? base + 1 : mesh;
    const char *dot = strrchr(base, '.');
    return copy_text(base, dot && dot > base ? (size_t)(dot - base) : strlen(base));
}

void batch_free(batch_scan *scans, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        free(scans[k].name);
        free(scans[k].mesh);
        free(scans[k].pairs);
        free(scans[k].sources);
    }
    free(scans);
}

/* The columns of the header line: which field holds what (-1: absent). */
typedef struct manifest_columns {
    int mesh, name, pairs, sources, n;
} manifest_columns;

static bool read_header(char *line, const char *path, size_t line_no, manifest_columns *c)
{
    *c = (manifest_columns){-1, -1, -1, -1, 0};
    for (char *field = strtok(line, "\t"); field; field = strtok(NULL, "\t"), c->n++) {
        int *slot = !strcmp(field, "mesh")      ? &c->mesh
                    : !strcmp(field, "name")    ? &c->name
                    : !strcmp(field, "pairs")   ? &c->pairs
                    : !strcmp(field, "sources") ? &c->sources
                                                : NULL;
        if (!slot || *slot >= 0) {
            cli_error(CLI_FAILED,
                      "batch: %s: line %zu: column '%s' %s (columns: mesh, and "
                      "name, pairs, sources if wanted)",
                      path, line_no, field, slot ? "twice" : "unknown");
            return false;
        }
        *slot = c->n;
    }
    if (c->mesh < 0) {
        cli_error(CLI_FAILED,
                  "batch: %s: line %zu: no 'mesh' column in the header (tab "
                  "separated: mesh, and name, pairs, sources if wanted)",
                  path, line_no);
        return false;
    }
    return true;
}

/* One scan from a data line (fields split at tabs in place); false after saying why. */
static bool read_scan(char *line, const char *path, size_t line_no, const manifest_columns *c,
                      const char *folder, batch_scan *s)
{
    const char *field[BATCH_FIELD / 64] = {0};
    int n = 0;
    *s = (batch_scan){.line = line_no};
    for (char *start = line;; n++) {
        char *tab = strchr(start, '\t');
        if (n < (int)(sizeof field / sizeof *field))
            field[n] = start;
        if (!tab) {
            n++;
            break;
        }
        *tab = '\0';
        start = tab + 1;
    }
    if (n > c->n) {
        cli_error(CLI_FAILED, "batch: %s: line %zu: %d fields, the header names %d", path, line_no,
                  n, c->n);
        return false;
    }
    const char *mesh = field[c->mesh];
    if (!mesh || !mesh[0]) {
        cli_error(CLI_FAILED, "batch: %s: line %zu: no mesh", path, line_no);
        return false;
    }
    const char *name = c->name >= 0 ? field[c->name] : NULL;
    const char *pairs = c->pairs >= 0 ? field[c->pairs] : NULL;
    const char *sources = c->sources >= 0 ? field[c->sources] : NULL;
    s->mesh = resolve_path(folder, mesh);
    s->name = name && name[0] ? copy_text(name, strlen(name)) : name_from_mesh(mesh);
    s->pairs = pairs && pairs[0] ? resolve_path(folder, pairs) : NULL;
    s->sources = sources && sources[0] ? copy_text(sources, strlen(sources)) : NULL;
    if (!s->mesh || !s->name || (pairs && pairs[0] && !s->pairs) ||
        (sources && sources[0] && !s->sources)) {
        cli_error(CLI_FAILED, "batch: no memory for the manifest");
        return false;
    }
    if (!name_ok(s->name)) {
        cli_error(CLI_FAILED,
                  "batch: %s: line %zu: '%s' cannot name a scan's folder (letters, "
                  "digits, '.', '_' and '-', not starting with '.', at most %d bytes, not "
                  "summary.tsv; a 'name' column gives one)",
                  path, line_no, s->name, BATCH_NAME);
        return false;
    }
    return true;
}

/* The scans of the manifest, in its order; NULL after saying why. */
static batch_scan *read_manifest(const char *path, size_t *n_scans)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cli_error(CLI_FAILED, "batch: %s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    char *folder = copy_text(path, strrchr(path, '/') ? (size_t)(strrchr(path, '/') - path) : 0);
    batch_scan *scans = NULL;
    size_t n = 0, cap = 0, line_no = 0;
    manifest_columns columns;
    bool header = false, ok = folder != NULL;
    char line[BATCH_FIELD];
    while (ok && fgets(line, sizeof line, f)) {
        line_no++;
        size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n') {
            cli_error(CLI_FAILED, "batch: %s: line %zu: longer than %d bytes", path, line_no,
                      BATCH_FIELD - 2);
            ok = false;
            break;
        }
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'))
            line[--len] = '\0';
        if (!len || line[0] == '#')
            continue;
        if (!header) {
            ok = header = read_header(line, path, line_no, &columns);
            continue;
        }
        if (n == cap) {
            batch_scan *more = realloc(scans, (cap = cap ? 2 * cap : 16) * sizeof *scans);
            if (!more) {
                cli_error(CLI_FAILED, "batch: no memory for the manifest");
                ok = false;
                break;
            }
            scans = more;
        }
        ok = read_scan(line, path, line_no, &columns, folder, &scans[n]);
        n++; /* freed with the others, whole or not */
        for (size_t k = 0; ok && k + 1 < n; k++)
            if (!strcmp(scans[k].name, scans[n - 1].name)) {
                cli_error(CLI_FAILED,
                          "batch: %s: lines %zu and %zu both name the scan '%s' (a "
                          "'name' column tells them apart)",
                          path, scans[k].line, line_no, scans[n - 1].name);
                ok = false;
            }
    }
    if (ok && (ferror(f) || !header)) {
        cli_error(CLI_FAILED, "batch: %s: %s", path,
                  ferror(f) ? "read error"
                            : "no header line "
                              "(tab separated: mesh, and name, pairs, sources if wanted)");
        ok = false;
    }
    fclose(f);
    free(folder);
    if (!ok) {
        batch_free(scans, n);
        return NULL;
    }
    *n_scans = n;
    return scans;
}

/* ---- the record of a scan done ------------------------------------------------------ */

/* 64-bit FNV-1a of a file's bytes and its size; false if it cannot be read. */
static bool file_digest(const char *path, uint64_t *digest, uint64_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    uint64_t h = 0xcbf29ce484222325ull, n = 0;
    unsigned char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        for (size_t k = 0; k < got; k++)
            h = (h ^ buf[k]) * 0x100000001b3ull;
        n += got;
    }
    bool ok = !ferror(f);
    fclose(f);
    *digest = h;
    *size = n;
    return ok;
}

/* What makes a scan's outputs what they are: the options and the inputs (path, size,
 * modification time), one line each, as done.tsv keeps them. */
static void scan_inputs(const batch_args *a, const batch_scan *s, char *text, size_t size)
{
    const geob_form_options *fo = &a->fo;
    const geob_query_options *qo = &a->qo;
    int n = snprintf(text, size,
                     "%s\noptions\tsamples=%zu dim=%d solver=%d seed=%llu max_iter=%d "
                     "rel_tol=%.17g fill=%d form_geodesics=%d bounds=%d estimate=%d "
                     "geodesics=%d slack=%.17g allow_nonmanifold=%d\nsources\t%s\n",
                     BATCH_RECORD_VERSION, fo->n_samples, fo->dim, (int)fo->solver,
                     (unsigned long long)fo->seed, fo->max_iter, fo->rel_tol, fo->fill,
                     (int)fo->geodesics, (int)qo->bounds, (int)qo->estimate, (int)qo->geodesics,
                     qo->fmm_slack, a->allow_nonmanifold, s->sources ? s->sources : "");
    const char *inputs[2] = {s->mesh, s->pairs};
    for (int k = 0; k < 2 && n > 0 && (size_t)n < size; k++) {
        struct stat sb;
        if (!inputs[k])
            continue;
        bool seen = stat(inputs[k], &sb) == 0;
        n += snprintf(text + n, size - (size_t)n, "%s\t%s\t%lld\t%lld.%09ld\n",
                      k ? "pairs" : "mesh", inputs[k], seen ? (long long)sb.st_size : -1LL,
                      seen ? (long long)sb.st_mtim.tv_sec : 0LL, seen ? sb.st_mtim.tv_nsec : 0L);
    }
}

/* DIR/NAME/FILE into buf. */
static const char *scan_file(char *buf, size_t size, const char *dir, const char *name,
                             const char *file)
{
    snprintf(buf, size, "%s/%s/%s", dir, name, file);
    return buf;
}

/* The whole of a small file, NUL terminated; NULL if it cannot be read. */
static char *read_small_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0, got;
    char *buf = malloc(cap + 1);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0)
        if ((n += got) == cap) {
            char *more = cap < (1u << 24) ? realloc(buf, 2 * cap + 1) : NULL;
            if (!more)
                free(buf);
            buf = more;
            cap *= 2;
        }
    fclose(f);
    if (buf)
        buf[n] = '\0';
    return buf;
}

/* The outputs of scan s (the sources as the manifest writes them, checked to be numbers):
 * false with the reason in `reason` if a source is not a number or there are too many */
static bool list_outputs(const batch_scan *s, scan_outputs *out, char *reason, size_t size)
{
    out->n = 0;
    snprintf(out->file[out->n++], sizeof out->file[0], "%s.form", s->name);
    snprintf(out->file[out->n++], sizeof out->file[0], "fill.tsv");
    if (s->pairs)
        snprintf(out->file[out->n++], sizeof out->file[0], "answers.tsv");
    for (const char *t = s->sources; t && *t;) {
        size_t len = strcspn(t, ", ");
        bool digits = len > 0 && len < 11;
        for (size_t k = 0; k < len; k++)
            digits = digits && isdigit((unsigned char)t[k]);
        if (!digits || out->n == sizeof out->file / sizeof *out->file) {
            snprintf(reason, size, "sources: '%.*s' %s", (int)len, t,
                     digits ? "is one too many (at most 61 a scan)" : "is not a vertex id");
            return false;
        }
        snprintf(out->file[out->n++], sizeof out->file[0], "field-%.*s.ply", (int)len, t);
        t += len;
        t += strspn(t, ", ");
    }
    return true;
}

/* Whether the scan's done.tsv starts with `inputs`, ends whole, and every output it
 * lists is there with its size and checksum; then its figures into *r. */
static bool done_before(const char *dir, const batch_scan *s, const char *inputs, batch_result *r)
{
    char path[4096];
    char *record = read_small_file(scan_file(path, sizeof path, dir, s->name, "done.tsv"));
    bool ok = record && !strncmp(record, inputs, strlen(inputs));
    char *line = ok ? record + strlen(inputs) : NULL;
    ok =
        ok && sscanf(line, "figures\t%zu\t%zu\t%zu\t%zu\t%lf\t%lf\t%lf\n", &r->n_verts, &r->n_loops,
                     &r->n_filled, &r->n_samples, &r->stress, &r->seconds, &r->peak_mib) == 7;
    while (ok && (line = strchr(line, '\n')) && *++line && strcmp(line, "end\n") != 0) {
        char file[256];
        unsigned long long size, digest, got_size, got_digest;
        ok = sscanf(line, "output\t%255[^\t]\t%llu\t%llx\n", file, &size, &digest) == 3 &&
             !strchr(file, '/') &&
             file_digest(scan_file(path, sizeof path, dir, s->name, file), (uint64_t *)&got_digest,
                         (uint64_t *)&got_size) &&
             got_size == size && got_digest == digest;
    }
    ok = ok && line && !strcmp(line, "end\n");
    free(record);
    return ok;
}

/* done.tsv, written once the scan's outputs are complete: its inputs, its figures and
 * each output's size and checksum, "end" last. */
static bool write_record(const char *dir, const batch_scan *s, const char *inputs,
                         const scan_outputs *outs, const batch_result *r)
{
    char path[4096];
    cli_output out = {0};
    if (!cli_output_open(&out, scan_file(path, sizeof path, dir, s->name, "done.tsv")))
        return false;
    cli_output_printf(&out, "%sfigures\t%zu\t%zu\t%zu\t%zu\t%.17g\t%.17g\t%.17g\n", inputs,
                      r->n_verts, r->n_loops, r->n_filled, r->n_samples, r->stress, r->seconds,
                      r->peak_mib);
    for (size_t k = 0; k < outs->n; k++) {
        uint64_t digest, size;
        if (!file_digest(scan_file(path, sizeof path, dir, s->name, outs->file[k]), &digest,
                         &size)) {
            cli_error(CLI_FAILED, "batch: %s: cannot be read back", path);
            cli_outputs_abandon(&out, 1);
            return false;
        }
        cli_output_printf(&out, "output\t%s\t%llu\t%016llx\n", outs->file[k],
                          (unsigned long long)size, (unsigned long long)digest);
    }
    cli_output_printf(&out, "end\n");
    return cli_output_commit(&out);
}

/* ---- one scan ------------------------------------------------------------------------ */

/* fill.tsv: a line a rim loop, as `geobound fill` reports them. */
static bool write_fill_report(const char *path, const geob_mesh *mesh, const geob_fill *fill)
{
    cli_output out = {0};
    if (!cli_output_open(&out, path))
        return false;
    cli_output_printf(&out, "loop\trim_edges\tvertices_added\tfilled\tcrossing_pairs\t"
                            "joined_to\treason\n");
    size_t n_loops = fill ? geob_fill_n_loops(fill) : 0;
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop l;
        size_t n_pairs = 0, joined = geob_fill_loop_joined(fill, k);
        const char *first = NULL;
        geob_fill_loop_report(fill, k, &l);
        geob_fill_loop_crossings(fill, k, &n_pairs, &first);
        char partner[32] = "";
        if (joined != GEOB_FILL_NO_LOOP)
            snprintf(partner, sizeof partner, "%zu", joined);
        cli_output_printf(&out, "%zu\t%zu\t%zu\t%d\t%zu\t%s\t%s\n", l.loop, l.n_rim_edges,
                          l.n_verts_added, l.filled, n_pairs, partner, l.reason);
    }
    if (!fill && geob_mesh_n_rim_loops(mesh))
        cli_output_printf(&out, "# not filled (--no-fill)\n");
    return cli_output_commit(&out);
}

/* The form built and saved, the fill reported, the pairs answered, the fields written:
 * what build, fill, pairs and field write, into DIR/NAME/. CLI_OK, or CLI_FAILED after
 * saying why on stderr (the scan's log). */
static int run_scan(const batch_args *a, const batch_scan *s, const scan_outputs *outs,
                    batch_result *r)
{
    char path[4096];
    int code = CLI_FAILED;
    geob_form *form = NULL;
    FILE *pairs = NULL;
    cli_output out = {0};
    geob_mesh *mesh = cli_read_mesh(s->mesh, a->allow_nonmanifold, "batch");
    if (!mesh)
        return CLI_FAILED;
    size_t n = geob_mesh_n_verts(mesh), first_field = s->pairs ? 3 : 2;
    geob_id sources[64];
    for (size_t k = first_field; k < outs->n; k++) {
        const char *id = outs->file[k] + strlen("field-");
        char text[16];
        snprintf(text, sizeof text, "%.*s", (int)strcspn(id, "."), id);
        if (!cli_parse_id(text, n, "batch: sources", &sources[k - first_field]))
            goto done;
    }
    if (s->pairs && !(pairs = cli_open_pairs(s->pairs, "batch")))
        goto done;
    cli_progress bar;
    cli_progress_init(&bar);
    geob_form_options fo = a->fo;
    fo.progress = cli_progress_report;
    fo.progress_user = &bar;
    geob_status st = geob_form_build(mesh, &fo, &form);
    cli_progress_end(&bar);
    if (st) {
        cli_fail_status(st, "batch: build");
        goto done;
    }
    if (!cli_output_open(&out, scan_file(path, sizeof path, a->dir, s->name, outs->file[0])))
        goto done;
    if ((st = geob_form_save_to(form, out.w))) {
        cli_error(CLI_FAILED, "batch: %s", geob_errmsg());
        cli_outputs_abandon(&out, 1);
        goto done;
    }
    if (!cli_output_commit(&out) ||
        !write_fill_report(scan_file(path, sizeof path, a->dir, s->name, "fill.tsv"), mesh,
                           geob_form_fill(form)))
        goto done;
    size_t n_answered;
    if (pairs && cli_pairs_answer(form, &a->qo, pairs, s->pairs,
                                  scan_file(path, sizeof path, a->dir, s->name, "answers.tsv"),
                                  a->memory_limit, "batch: pairs", &n_answered) != CLI_OK)
        goto done;
    for (size_t k = first_field; k < outs->n; k++)
        if (cli_field_write(form, s->name, sources[k - first_field], &a->qo,
                            scan_file(path, sizeof path, a->dir, s->name, outs->file[k]), NULL,
                            NULL, a->memory_limit, "batch: field") != CLI_OK)
            goto done;
    const geob_fill *fill = geob_form_fill(form);
    geob_stress_report report;
    geob_stress_report_init(&report);
    geob_form_report(form, &report);
    r->n_verts = n;
    r->n_loops = geob_mesh_n_rim_loops(mesh);
    r->n_filled = fill ? geob_fill_n_filled(fill) : 0;
    r->n_samples = geob_form_n_samples(form);
    r->stress = r->n_samples ? report.normalized_stress : NAN;
    code = CLI_OK;
done:
    if (pairs)
        fclose(pairs);
    geob_form_free(form);
    geob_mesh_free(mesh);
    return code;
}

/* ---- a scan in a child process --------------------------------------------------------- */

static volatile sig_atomic_t batch_signal;             /* SIGINT or SIGTERM that arrived, or 0 */
static volatile pid_t batch_child;                     /* the scan running, or 0 */
static struct sigaction batch_old_int, batch_old_term; /* the command's own handling */

/* While a scan runs: the signal goes on to it (it removes its temporaries and dies), and
 * the batch follows once it has. */
static void forward_signal(int sig)
{
    batch_signal = sig;
    if (batch_child > 0)
        kill(batch_child, sig);
}

int batch_signal_arrived(void)
{
    return batch_signal;
}

/* The last "geobound: ..." line the scan wrote to its log: why it failed. */
static void reason_from_log(const char *log, char *reason, size_t size)
{
    char *text = read_small_file(log);
    const char *last = NULL;
    for (const char *line = text; line && *line;) {
        if (!strncmp(line, "geobound: ", 10))
            last = line + 10;
        const char *end = strchr(line, '\n');
        line = end ? end + 1 : "";
    }
    if (last)
        snprintf(reason, size, "%.*s", (int)strcspn(last, "\n"), last);
    free(text);
}

/* A reason as one TSV field: tabs and line breaks become spaces. */
static void one_field(char *text)
{
    for (char *c = text; *c; c++)
        if (*c == '\t' || *c == '\n' || *c == '\r')
            *c = ' ';
}

/* A folder that exists, or is made; false after saying why. */
static bool make_folder(const char *path)
{
    struct stat sb;
    if (mkdir(path, 0755) == 0 || (errno == EEXIST && stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)))
        return true;
    cli_error(CLI_FAILED, "batch: %s: cannot make the folder: %s", path,
              errno == EEXIST ? "a file has that name" : strerror(errno));
    return false;
}

/* The child, its signals handled as the command's (batch_start): its stderr into the
 * log; its figures and its peak memory (the maximum resident set) back through the
 * channel. */
static void child_scan(const batch_args *a, const batch_scan *s, const batch_run *run, int channel,
                       batch_result r)
{
    char log_tmp[4096];
    int fd = open(scan_file(log_tmp, sizeof log_tmp, a->dir, s->name, ".log.txt.tmp"),
                  O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        close(fd);
    }
    int code = run_scan(a, s, &run->outs, &r);
    struct rusage use;
    if (getrusage(RUSAGE_SELF, &use) == 0)
        r.peak_mib = (double)use.ru_maxrss / 1024.0; /* kilobytes on Linux */
    ssize_t sent = write(channel, &r, sizeof r);
    _exit(code == CLI_OK && sent == (ssize_t)sizeof r ? 0 : 1);
}

bool batch_start(const batch_args *a, const batch_scan *s, batch_run *run, batch_result *r)
{
    char folder[4096];
    *run = (batch_run){.pid = 0, .t0 = cli_seconds()};
    *r = (batch_result){.status = SCAN_FAILED, .stress = NAN};
    scan_inputs(a, s, run->inputs, sizeof run->inputs);
    snprintf(folder, sizeof folder, "%s/%s", a->dir, s->name);
    int channel[2];
    if (!list_outputs(s, &run->outs, r->reason, sizeof r->reason)) {
        /* the manifest's fault, said in the summary */
    } else if (done_before(a->dir, s, run->inputs, r)) {
        r->status = SCAN_SKIPPED;
        snprintf(r->reason, sizeof r->reason, "done before");
    } else if (!make_folder(folder)) {
        snprintf(r->reason, sizeof r->reason, "cannot make its folder");
    } else if (pipe(channel) != 0) {
        snprintf(r->reason, sizeof r->reason, "no pipe to a scan: %s", strerror(errno));
    } else {
        struct sigaction forward = {.sa_handler = forward_signal};
        sigemptyset(&forward.sa_mask);
        sigaction(SIGINT, &forward, &batch_old_int);
        sigaction(SIGTERM, &forward, &batch_old_term);
        fflush(NULL);
        pid_t parent = getpid(), pid = fork();
        if (pid == 0) {
            /* The command's own handling of signals, which removes the scan's
             * temporaries; one that came before it was back is acted on now. */
            sigaction(SIGINT, &batch_old_int, NULL);
            sigaction(SIGTERM, &batch_old_term, NULL);
            if (batch_signal)
                raise(batch_signal);
            /* The scan gets a process group of its own, so that a signal to the batch's
             * group (mpiexec ending a job kills each rank's whole group) cannot cut its
             * clean-up short: the batch forwards signals to it itself, and where the
             * batch dies first the scan is told by SIGTERM. */
            setpgid(0, 0);
#ifdef __linux__
            prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (getppid() != parent)
                raise(SIGTERM); /* the batch died before that was set */
#endif
            close(channel[0]);
            child_scan(a, s, run, channel[1], *r);
        }
        close(channel[1]);
        if (pid > 0) {
            setpgid(pid, pid); /* as the child does: whichever runs first */
            batch_child = run->pid = pid;
            run->channel = channel[0];
            if (batch_signal) /* arrived before the scan could be told */
                kill(pid, batch_signal);
            return true;
        }
        snprintf(r->reason, sizeof r->reason, "cannot start a process for it: %s", strerror(errno));
        close(channel[0]);
        sigaction(SIGINT, &batch_old_int, NULL);
        sigaction(SIGTERM, &batch_old_term, NULL);
    }
    r->seconds = cli_seconds() - run->t0;
    one_field(r->reason);
    r->done = 1;
    return false;
}

bool batch_finish(const batch_args *a, const batch_scan *s, batch_run *run, batch_result *r,
                  bool wait)
{
    int wstatus = 0;
    pid_t ended;
    while ((ended = waitpid(run->pid, &wstatus, wait ? 0 : WNOHANG)) < 0 && errno == EINTR)
        ;
    if (ended == 0)
        return false; /* still running */
    batch_child = 0;
    sigaction(SIGINT, &batch_old_int, NULL);
    sigaction(SIGTERM, &batch_old_term, NULL);
    /* the child has ended: what it sent is all in the pipe */
    batch_result got;
    ssize_t n_read;
    while ((n_read = read(run->channel, &got, sizeof got)) < 0 && errno == EINTR)
        ;
    close(run->channel);
    run->pid = 0;
    char log_tmp[4096], log[4096];
    rename(scan_file(log_tmp, sizeof log_tmp, a->dir, s->name, ".log.txt.tmp"),
           scan_file(log, sizeof log, a->dir, s->name, "log.txt"));
    bool whole = n_read == (ssize_t)sizeof got;
    if (whole)
        r->peak_mib = got.peak_mib;
    if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && whole) {
        *r = got;
        r->status = SCAN_OK;
    } else if (WIFSIGNALED(wstatus)) {
        int sig = WTERMSIG(wstatus);
        snprintf(r->reason, sizeof r->reason, "killed by signal %d (%s)%s", sig, strsignal(sig),
                 sig == SIGKILL ? ", as the kernel kills a process out of memory" : "");
    } else {
        snprintf(r->reason, sizeof r->reason, "failed (log.txt has no reason)");
        reason_from_log(log, r->reason, sizeof r->reason);
    }
    r->seconds = cli_seconds() - run->t0;
    if (r->status == SCAN_OK && !batch_signal &&
        !write_record(a->dir, s, run->inputs, &run->outs, r)) {
        r->status = SCAN_FAILED;
        snprintf(r->reason, sizeof r->reason, "its record done.tsv could not be written");
    }
    one_field(r->reason);
    r->done = 1;
    return true;
}

/* ---- the summary ----------------------------------------------------------------------- */

static const char *status_name(scan_status st)
{
    return st == SCAN_OK ? "ok" : st == SCAN_SKIPPED ? "skipped" : "failed";
}

bool batch_write_summary(const char *dir, const batch_scan *scans, const batch_result *results,
                         size_t n_scans)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/summary.tsv", dir);
    cli_output out = {0};
    if (!cli_output_open(&out, path))
        return false;
    cli_output_printf(&out, "name\tstatus\treason\tvertices\trim_loops\tloops_patched\t"
                            "samples\tnormalized_stress\tseconds\tpeak_memory_mib\n");
    for (size_t k = 0; k < n_scans; k++) {
        const batch_result *r = &results[k];
        if (!r->done)
            continue;
        if (r->status == SCAN_FAILED)
            cli_output_printf(&out, "%s\tfailed\t%s\t\t\t\t\t\t%.3f\t%.1f\n", scans[k].name,
                              r->reason, r->seconds, r->peak_mib);
        else
            cli_output_printf(&out, "%s\t%s\t%s\t%zu\t%zu\t%zu\t%zu\t%.9g\t%.3f\t%.1f\n",
                              scans[k].name, status_name(r->status), r->reason, r->n_verts,
                              r->n_loops, r->n_filled, r->n_samples, r->stress, r->seconds,
                              r->peak_mib);
    }
    return cli_output_commit(&out);
}

void batch_note(size_t n_done, size_t n_scans, const batch_scan *s, const batch_result *r,
                double eta)
{
    cli_note("[%zu/%zu] %s: %s%s%s (%.1f s)", n_done, n_scans, s->name, status_name(r->status),
             r->reason[0] ? ": " : "", r->reason, r->seconds);
    if (n_done < n_scans)
        cli_note("; about %.0f s left\n", eta);
    else
        cli_note("\n");
}

int batch_exit_status(size_t n_failed)
{
    return n_failed > 100 ? BATCH_MANY_FAILED : (int)n_failed;
}

/* ---- the command ----------------------------------------------------------------------- */

static int parse_batch(int argc, char **argv, batch_args *a)
{
    static const struct option opts[] = {{"samples", required_argument, NULL, OPT_SAMPLES},
                                         {"dim", required_argument, NULL, OPT_DIM},
                                         {"seed", required_argument, NULL, OPT_SEED},
                                         {"no-fill", no_argument, NULL, OPT_NO_FILL},
                                         {"no-form", no_argument, NULL, OPT_NO_FORM},
                                         {NULL, 0, NULL, 0}};
    const char *value, *cmd = argv[0];
    long number;
    *a = (batch_args){.manifest = NULL};
    geob_form_options_init(&a->fo);
    geob_query_options_init(&a->qo);
    cli_args shared = {.takes = CLI_TAKES_OUTPUT | CLI_TAKES_MEMORY_LIMIT | CLI_TAKES_QUERY,
                       .qo = &a->qo};
    for (int c; (c = cli_next_option(argc, argv, cmd, opts, &shared, &value)) != CLI_OPT_END;) {
        switch (c) {
        case OPT_SAMPLES:
            if (!cli_parse_int(value, 0, 1000000000L, "batch: --samples", &number))
                return BATCH_ERROR;
            a->fo.n_samples = (size_t)number;
            break;
        case OPT_DIM:
            if (!cli_parse_int(value, 1, 16, "batch: --dim", &number))
                return BATCH_ERROR;
            a->fo.dim = (int)number;
            break;
        case OPT_SEED:
            if (!cli_parse_int(value, 0, 2147483647L, "batch: --seed", &number))
                return BATCH_ERROR;
            a->fo.seed = (uint64_t)number;
            break;
        case OPT_NO_FILL: a->fo.fill = 0; break;
        case OPT_NO_FORM: a->fo.n_samples = 0; break; /* the fill alone, as --samples 0 */
        default: return cli_options_stop(c, cmd) == CLI_OK ? CLI_OK : BATCH_ERROR;
        }
    }
    a->dir = shared.out_arg;
    a->allow_nonmanifold = shared.allow_nonmanifold;
    a->memory_limit = shared.memory_limit;
    if (!(a->manifest = cli_one_input(argc, argv, cmd, "a MANIFEST", "manifest")))
        return BATCH_ERROR;
    if (!a->dir) {
        cli_usage(cmd, "-o DIR is needed: the folder the scans' outputs go to");
        return BATCH_ERROR;
    }
    a->fo.n_threads = a->qo.n_threads;
    a->fo.memory_limit = a->memory_limit;
    return -1;
}

int batch_setup(int argc, char **argv, batch_args *a, batch_scan **scans, size_t *n_scans)
{
    int parsed = parse_batch(argc, argv, a);
    if (parsed >= 0)
        return parsed;
    if (!(*scans = read_manifest(a->manifest, n_scans)))
        return BATCH_ERROR;
    if (!make_folder(a->dir)) {
        batch_free(*scans, *n_scans);
        *scans = NULL;
        return BATCH_ERROR;
    }
    return -1;
}

int cmd_batch(int argc, char **argv)
{
    batch_args a;
    batch_scan *scans = NULL;
    size_t n_scans = 0, n_failed = 0, n_run = 0;
    int ready = batch_setup(argc, argv, &a, &scans, &n_scans);
    if (ready >= 0)
        return ready;
    batch_result *results = calloc(n_scans + 1, sizeof *results);
    if (!results) {
        cli_error(CLI_FAILED, "batch: no memory for %zu scans", n_scans);
        batch_free(scans, n_scans);
        return BATCH_ERROR;
    }
    double t0 = cli_seconds(), run_seconds = 0;
    int code = CLI_OK;
    for (size_t k = 0; k < n_scans; k++) {
        batch_run run;
        batch_result *r = &results[k];
        cli_note("[%zu/%zu] %s ...\n", k + 1, n_scans, scans[k].name);
        if (batch_start(&a, &scans[k], &run, r)) {
            batch_finish(&a, &scans[k], &run, r, true);
            if (batch_signal_arrived()) {
                r->done = 0; /* ended by the signal: no row */
                raise(batch_signal_arrived());
                break;
            }
            n_run++;
            run_seconds += r->seconds;
        }
        n_failed += r->status == SCAN_FAILED;
        batch_note(k + 1, n_scans, &scans[k], r,
                   n_run ? run_seconds / (double)n_run * (double)(n_scans - k - 1) : 0);
        if (!batch_write_summary(a.dir, scans, results, n_scans)) {
            code = BATCH_ERROR;
            break;
        }
    }
    if (code == CLI_OK) {
        cli_note("%s: %zu scans, %zu failed, %.1f s; %s/summary.tsv\n", a.manifest, n_scans,
                 n_failed, cli_seconds() - t0, a.dir);
        code = batch_exit_status(n_failed);
    }
    batch_free(scans, n_scans);
    free(results);
    return code;
}
