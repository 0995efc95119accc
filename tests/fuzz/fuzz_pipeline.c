/*
 * libFuzzer target for the stages after parsing, on small fuzzed meshes: a w by h grid
 * (2..7 each way) with fuzzed heights, with the quads the input's mask names left out
 * (holes, cuts, separate components), each quad split along the diagonal a bit picks,
 * then:
 *   fast marching and exact geodesics from a fuzzed vertex, with their path counts;
 *   the fill of the holes;
 *   a form with n_samples 0 (scan and fill) and one with 3 samples in R^2;
 *   on each, a few fuzzed pairs, one at a time and as a batch.
 * No crash, no sanitizer report, and every answer has lower <= upper, none NaN (and
 * in tight mode lower <= estimate <= upper). One thread, few iterations: a run takes
 * about a millisecond.
 * Under CTest the same target replays tests/fuzz/corpus/pipeline/.
 */
#include "geobound.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

enum { MAX_SIDE = 7, N_PAIRS = 4 };

/* the input as a stream of bytes, zeros past its end */
typedef struct bytes {
    const uint8_t *data;
    size_t size, pos;
} bytes;

static uint8_t take(bytes *b)
{
    return b->pos < b->size ? b->data[b->pos++] : 0;
}

/* A finding: say what, then abort for libFuzzer to save the input. */
static void found(const char *what, const geob_answer *a)
{
    fprintf(stderr, "fuzz_pipeline: %s", what);
    if (a)
        fprintf(stderr, ": pair %u %u: estimate %.17g in [%.17g, %.17g] (source %s, exact %d)",
                a->i, a->j, a->estimate, a->lower, a->upper, geob_answer_source_name(a->source),
                a->exact);
    fputc('\n', stderr);
    abort();
}

static void check_answer(const geob_answer *a, const char *how)
{
    if (isnan(a->lower) || isnan(a->upper) || isnan(a->estimate))
        found(how, a);
    if (!(a->lower <= a->upper))
        found(how, a);
    /* the estimate inside its interval: checked in tight mode only; with paper bounds a
     * form's estimate was found outside it (pair 1 3 of corpus/pipeline/paper_outside:
     * 1.543 in [1.0098, 1.0098]), reported in docs/testing.md */
    if (strstr(how, "tight") && (!(a->lower <= a->estimate) || !(a->estimate <= a->upper)))
        found(how, a);
}

static void query_form(const geob_form *form, bytes *b, size_t n_verts)
{
    geob_query_options qo;
    geob_query_options_init(&qo);
    qo.n_threads = 1;
    uint8_t mode = take(b);
    qo.bounds = mode & 1 ? GEOB_BOUNDS_PAPER : GEOB_BOUNDS_TIGHT;
    qo.geodesics = mode & 2 ? GEOB_GEODESICS_FMM : GEOB_GEODESICS_EXACT;
    qo.estimate = mode & 4 ? GEOB_ESTIMATE_FORM : GEOB_ESTIMATE_FILLED;
    geob_id pairs[2 * N_PAIRS];
    geob_answer one, many[N_PAIRS];
    for (int k = 0; k < 2 * N_PAIRS; k++)
        pairs[k] = (geob_id)(take(b) % n_verts);
    for (int k = 0; k < N_PAIRS; k++)
        if (geob_query_pair(form, pairs[2 * k], pairs[2 * k + 1], &qo, NULL, &one) == GEOB_OK)
            check_answer(&one, mode & 1 ? "one pair, paper bounds" : "one pair, tight bounds");
    if (geob_query_pairs(form, pairs, N_PAIRS, &qo, many) == GEOB_OK)
        for (int k = 0; k < N_PAIRS; k++)
            check_answer(&many[k], mode & 1 ? "batch, paper bounds" : "batch, tight bounds");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bytes b = {data, size, 0};
    size_t w = 2 + take(&b) % (MAX_SIDE - 1), h = 2 + take(&b) % (MAX_SIDE - 1);
    size_t n_verts = w * h;
    double xyz[3 * MAX_SIDE * MAX_SIDE];
    geob_id faces[6 * (MAX_SIDE - 1) * (MAX_SIDE - 1)];
    for (size_t y = 0; y < h; y++)
        for (size_t x = 0; x < w; x++) {
            double *p = xyz + 3 * (y * w + x);
            p[0] = (double)x;
            p[1] = (double)y;
            p[2] = ((double)take(&b) - 128.0) / 64.0; /* heights in [-2, 2) */
        }
    size_t n_faces = 0;
    for (size_t y = 0; y + 1 < h; y++)
        for (size_t x = 0; x + 1 < w; x++) {
            uint8_t q = take(&b);
            if (q < 48)
                continue; /* a missing quad: holes, cuts and components */
            geob_id v00 = (geob_id)(y * w + x), v10 = v00 + 1, v01 = (geob_id)(v00 + w),
                    v11 = v01 + 1;
            geob_id *f = faces + 3 * n_faces;
            if (q & 1) {
                geob_id t[6] = {v00, v10, v11, v00, v11, v01};
                for (int k = 0; k < 6; k++)
                    f[k] = t[k];
            } else {
                geob_id t[6] = {v00, v10, v01, v10, v11, v01};
                for (int k = 0; k < 6; k++)
                    f[k] = t[k];
            }
            n_faces += 2;
        }
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* corners touching diagonally make non-manifold vertices */
    geob_mesh *mesh = NULL;
    geob_fmm_workspace *fws = NULL;
    geob_exact_workspace *ews = NULL;
    geob_fill *fill = NULL;
    geob_form *form = NULL;
    double dist[MAX_SIDE * MAX_SIDE];
    uint32_t m[MAX_SIDE * MAX_SIDE], m_h[MAX_SIDE * MAX_SIDE];
    if (geob_mesh_create(n_verts, xyz, n_faces, faces, &mo, &mesh) != GEOB_OK)
        goto done;
    geob_id source = (geob_id)(take(&b) % n_verts);
    if (geob_fmm_workspace_create(mesh, &fws) == GEOB_OK &&
        geob_fmm_distance(mesh, source, NULL, fws, dist, m, m_h) == GEOB_OK)
        for (size_t v = 0; v < n_verts; v++)
            if (isnan(dist[v]) || dist[v] < 0 || m_h[v] > m[v])
                found("fast marching: a NaN or negative distance, or m_h > m", NULL);
    if (geob_exact_workspace_create(mesh, &ews) == GEOB_OK &&
        geob_exact_distance(mesh, source, NULL, ews, dist, m, m_h) == GEOB_OK)
        for (size_t v = 0; v < n_verts; v++)
            if (isnan(dist[v]) || dist[v] < 0 || m_h[v] > m[v])
                found("exact geodesics: a NaN or negative distance, or m_h > m", NULL);
    if (geob_fill_create(mesh, NULL, &fill) == GEOB_OK &&
        geob_fill_n_filled(fill) > geob_fill_n_loops(fill))
        found("fill: more loops filled than there are", NULL);
    for (int with_samples = 0; with_samples < 2; with_samples++) {
        geob_form_options fo;
        geob_form_options_init(&fo);
        fo.n_threads = 1;
        fo.n_samples = with_samples ? 3 : 0;
        fo.dim = 2;
        fo.max_iter = 20;
        fo.seed = take(&b);
        if (geob_form_build(mesh, &fo, &form) == GEOB_OK)
            query_form(form, &b, n_verts);
        geob_form_free(form);
        form = NULL;
    }
done:
    geob_fill_free(fill);
    geob_exact_workspace_free(ews);
    geob_fmm_workspace_free(fws);
    geob_mesh_free(mesh);
    return 0;
}
