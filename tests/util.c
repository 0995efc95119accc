/*
 * Small helpers the tests share (util.h).
 */
#include "util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

char *test_slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (size)
        *size = 0;
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0, got;
    char *buf = malloc(cap + 1);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *bigger = realloc(buf, 2 * cap + 1);
            if (!bigger) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf)
        buf[n] = '\0';
    if (size)
        *size = n;
    return buf;
}

bool test_eval_read(const char *dir, const char *name, test_eval *c, char *why, size_t why_size)
{
    *c = (test_eval){.mesh = NULL};
    char path[2048];
    snprintf(path, sizeof path, "%s/%s/incomplete.ply", dir, name);
    if (geob_mesh_read(path, NULL, &c->mesh) != GEOB_OK) {
        snprintf(why, why_size, "%s: %s", path, geob_errmsg());
        return false;
    }
    snprintf(path, sizeof path, "%s/%s/pairs_all.tsv", dir, name);
    FILE *f = fopen(path, "r");
    char line[512];
    size_t cap = 0;
    bool header = f && fgets(line, sizeof line, f), memory = true;
    while (header && memory && fgets(line, sizeof line, f)) {
        long i, j;
        double t, euclid;
        char holed[64];
        int on_path, rim_run;
        int k = sscanf(line, "%ld %ld %lf %63s %lf %d %d", &i, &j, &t, holed, &euclid, &on_path,
                       &rim_run);
        if (k < 4)
            continue;
        if (c->n_pairs == cap) {
            cap = cap ? 2 * cap : 4096;
            test_eval_pair *more = realloc(c->pairs, cap * sizeof *more);
            if (!(memory = more != NULL))
                continue;
            c->pairs = more;
        }
        c->pairs[c->n_pairs++] =
            (test_eval_pair){.i = (geob_id)i,
                             .j = (geob_id)j,
                             .holed = strcmp(holed, "inf") == 0 ? INFINITY : atof(holed),
                             .rim_run = k == 7 ? rim_run : -1};
    }
    if (f)
        fclose(f);
    if (!memory || c->n_pairs == 0) {
        snprintf(why, why_size, "%s: %s", path,
                 !f        ? "cannot be read"
                 : !memory ? "out of memory"
                           : "no pairs");
        test_eval_free(c);
        return false;
    }
    return true;
}

void test_eval_free(test_eval *c)
{
    geob_mesh_free(c->mesh);
    free(c->pairs);
    *c = (test_eval){.mesh = NULL};
}

int test_stop_at_stage(void *user, const geob_progress *p)
{
    const geob_stage *stage = user;
    return p->stage == *stage;
}

/* OpenBLAS's calls (cblas.h); weak, so that a test with another BLAS still links. */
void openblas_set_num_threads(int num_threads) __attribute__((weak));
int openblas_get_num_threads(void) __attribute__((weak));

int test_openblas_threads(void)
{
    return openblas_set_num_threads && openblas_get_num_threads ? openblas_get_num_threads() : 0;
}

int test_openblas_set_threads(int n)
{
    int before = test_openblas_threads();
    if (before)
        openblas_set_num_threads(n);
    return before;
}

int test_openblas_seen(void *user, const geob_progress *p)
{
    (void)p;
    int *most = user, now = test_openblas_threads();
    if (now > *most)
        *most = now;
    return 0;
}

geob_status test_distance(const geob_mesh *mesh, geob_id source, bool exact,
                          const geob_fmm_options *fo, geob_fmm_workspace *fws,
                          geob_exact_workspace *ews, double *dist, uint32_t *m, uint32_t *mh)
{
    return exact ? geob_exact_distance(mesh, source, NULL, ews, dist, m, mh)
                 : geob_fmm_distance(mesh, source, fo, fws, dist, m, mh);
}
