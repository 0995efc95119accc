/*
 * The C API's results on one mesh, as raw little-endian arrays, for test_python.py to
 * compare with the Python package's bit for bit:
 *   geob_python_reference MESH DIR
 * reads DIR/sources.u32 (source vertex ids) and DIR/pairs.u32 (n by 2 vertex ids) and
 * writes into DIR:
 *   fmm_<k>.f64, fmm_<k>_m.u32, fmm_<k>_mh.u32    geob_fmm_distance() from source k
 *   exact_<k>.f64, exact_<k>_m.u32, exact_<k>_mh.u32  geob_exact_distance() likewise
 *   many_fmm.f64, many_fmm_w.f64, many_exact.f64    the many-sources calls (all sources)
 *   fill_xyz.f64, fill_faces.u32                    geob_fill_create(), default options
 *   pairs_<field>.f64, pairs_exact.u32, pairs_source.u32  geob_query_pairs() on the
 *                                                   form of n_samples 0 (tight, exact
 *                                                   geodesics), the first 2 pairs only
 *   pairs_fmm_estimate.f64 ... (all pairs, with fast marching)
 *   field_estimate.f64, field_lower.f64, field_upper.f64  geob_query_field() from
 *                                                   sources[0]
 *   embedding.f64, samples.u32                       geob_form_build(), 60 samples in R^3
 * Exit 0 on success; 1 with geob_errmsg() on failure.
 */
#include <geobound.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *dir;

static int put(const char *name, const void *data, size_t size, size_t count)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, size, count, f) != count || fclose(f) != 0) {
        fprintf(stderr, "reference: cannot write %s\n", path);
        return -1;
    }
    return 0;
}

static void *get(const char *name, size_t size, size_t *count)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long bytes = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *data = malloc((size_t)bytes + size);
    *count = (size_t)bytes / size;
    if (!data || fread(data, size, *count, f) != *count) {
        free(data);
        data = NULL;
    }
    fclose(f);
    return data;
}

static int pairs_out(const char *prefix, const geob_answer *a, size_t n)
{
    double *v = malloc((n + 1) * sizeof *v);
    uint32_t *u = malloc((n + 1) * sizeof *u);
    int rc = v && u ? 0 : -1;
    static const char *const fields[] = {"estimate",    "lower",          "upper",
                                         "error_bound", "holed_geodesic", "fmm_distance"};
    char name[128];
    for (int k = 0; rc == 0 && k < 6; k++) {
        for (size_t p = 0; p < n; p++) {
            const double x[] = {a[p].estimate,    a[p].lower,          a[p].upper,
                                a[p].error_bound, a[p].holed_geodesic, a[p].fmm_distance};
            v[p] = x[k];
        }
        snprintf(name, sizeof name, "%s_%s.f64", prefix, fields[k]);
        rc = put(name, v, sizeof *v, n);
    }
    for (int k = 0; rc == 0 && k < 2; k++) {
        for (size_t p = 0; p < n; p++)
            u[p] = k == 0 ? (uint32_t)a[p].exact : (uint32_t)a[p].source;
        snprintf(name, sizeof name, "%s_%s.u32", prefix, k == 0 ? "exact" : "source");
        rc = put(name, u, sizeof *u, n);
    }
    free(v);
    free(u);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s MESH DIR\n", argv[0]);
        return 2;
    }
    dir = argv[2];
    int code = 1;
    geob_mesh *mesh = NULL;
    geob_fmm_workspace *fws = NULL;
    geob_exact_workspace *ews = NULL;
    geob_fill *fill = NULL;
    geob_form *model = NULL, *form = NULL;
    geob_answer *answers = NULL;
    double *dist = NULL, *many = NULL, *weight = NULL, *field[3] = {NULL, NULL, NULL};
    uint32_t *m = NULL, *mh = NULL;
    size_t n_sources = 0, n_pair_ids = 0;
    geob_id *sources = get("sources.u32", sizeof *sources, &n_sources);
    geob_id *pairs = get("pairs.u32", sizeof *pairs, &n_pair_ids);
    size_t n_pairs = n_pair_ids / 2;
    if (!sources || !pairs || !n_sources) {
        fprintf(stderr, "reference: cannot read %s/sources.u32 and pairs.u32\n", dir);
        goto done;
    }
    if (geob_mesh_read(argv[1], NULL, &mesh) || geob_fmm_workspace_create(mesh, &fws) ||
        geob_exact_workspace_create(mesh, &ews))
        goto fail;
    size_t n = geob_mesh_n_verts(mesh);
    dist = malloc(n * sizeof *dist);
    m = malloc(n * sizeof *m);
    mh = malloc(n * sizeof *mh);
    many = malloc(n_sources * n * sizeof *many);
    weight = malloc(n_sources * n * sizeof *weight);
    answers = malloc((n_pairs + 1) * sizeof *answers);
    for (int k = 0; k < 3; k++)
        field[k] = malloc(n * sizeof *field[k]);
    if (!dist || !m || !mh || !many || !weight || !answers || !field[0] || !field[1] || !field[2])
        goto done;
    char name[128];
    for (size_t k = 0; k < n_sources; k++) {
        for (int exact = 0; exact < 2; exact++) {
            if (exact ? geob_exact_distance(mesh, sources[k], NULL, ews, dist, m, mh)
                      : geob_fmm_distance(mesh, sources[k], NULL, fws, dist, m, mh))
                goto fail;
            const char *kind = exact ? "exact" : "fmm";
            snprintf(name, sizeof name, "%s_%zu.f64", kind, k);
            if (put(name, dist, sizeof *dist, n))
                goto done;
            snprintf(name, sizeof name, "%s_%zu_m.u32", kind, k);
            if (put(name, m, sizeof *m, n))
                goto done;
            snprintf(name, sizeof name, "%s_%zu_mh.u32", kind, k);
            if (put(name, mh, sizeof *mh, n))
                goto done;
        }
    }
    if (geob_fmm_distance_many(mesh, sources, n_sources, NULL, n, NULL, many, n, weight, n))
        goto fail;
    if (put("many_fmm.f64", many, sizeof *many, n_sources * n) ||
        put("many_fmm_w.f64", weight, sizeof *weight, n_sources * n))
        goto done;
    if (geob_exact_distance_many(mesh, sources, n_sources, NULL, many, n))
        goto fail;
    if (put("many_exact.f64", many, sizeof *many, n_sources * n))
        goto done;

    if (geob_fill_create(mesh, NULL, &fill))
        goto fail;
    const geob_mesh *fm = geob_fill_mesh(fill);
    if (put("fill_xyz.f64", geob_mesh_coords(fm), sizeof(double), 3 * geob_mesh_n_verts(fm)) ||
        put("fill_faces.u32", geob_mesh_faces(fm), sizeof(geob_id), 3 * geob_mesh_n_faces(fm)))
        goto done;

    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0;
    if (geob_form_build(mesh, &fo, &model))
        goto fail;
    geob_query_options qo;
    geob_query_options_init(&qo);
    size_t n_exact = n_pairs < 2 ? n_pairs : 2; /* exact geodesics: 0.2 s a vertex */
    if (geob_query_pairs(model, pairs, n_exact, &qo, answers) ||
        pairs_out("pairs", answers, n_exact))
        goto fail;
    qo.geodesics = GEOB_GEODESICS_FMM;
    if (geob_query_pairs(model, pairs, n_pairs, &qo, answers) ||
        pairs_out("pairs_fmm", answers, n_pairs))
        goto fail;
    qo.geodesics = GEOB_GEODESICS_EXACT;
    if (geob_query_field(model, sources[0], &qo, NULL, field[0], field[1], field[2]))
        goto fail;
    if (put("field_estimate.f64", field[0], sizeof(double), n) ||
        put("field_lower.f64", field[1], sizeof(double), n) ||
        put("field_upper.f64", field[2], sizeof(double), n))
        goto done;

    geob_form_options_init(&fo);
    fo.n_samples = 60;
    if (geob_form_build(mesh, &fo, &form))
        goto fail;
    if (put("embedding.f64", geob_form_coords(form), sizeof(double),
            geob_form_n_samples(form) * (size_t)geob_form_dim(form)) ||
        put("samples.u32", geob_form_samples(form), sizeof(geob_id), geob_form_n_samples(form)))
        goto done;
    code = 0;
    goto done;
fail:
    fprintf(stderr, "reference: %s\n", geob_errmsg());
done:
    for (int k = 0; k < 3; k++)
        free(field[k]);
    free(answers);
    free(weight);
    free(many);
    free(mh);
    free(m);
    free(dist);
    free(pairs);
    free(sources);
    geob_form_free(form);
    geob_form_free(model);
    geob_fill_free(fill);
    geob_exact_workspace_free(ews);
    geob_fmm_workspace_free(fws);
    geob_mesh_free(mesh);
    return code;
}
