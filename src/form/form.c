/*
 * The canonical form (Wuhrer et al., section 4): farthest point samples of the mesh,
 * the dissimilarity store between them, classical MDS for a start, then weighted
 * least-squares MDS; with a copy of the mesh, so that a form is all a query needs.
 *
 * File format (docs/formats.md), little-endian whatever the host:
 *   header, 64 bytes:  "GEOBFORM", u32 version, u32 header size (64), u64 payload size,
 *                      u64 checksum, u64 n_verts, u64 n_faces, u64 n_samples, u32 dim,
 *                      u32 reserved (0)
 *   payload:           xyz (n_verts x 3 f64), faces (n_faces x 3 u32), samples
 *                      (n_samples u32), sample coordinates (n_samples x dim f64),
 *                      vertex coordinates (n_verts x dim f64; NaN for unused
 *                      vertices; none when n_samples is 0), the options used, the
 *                      stress report, then (version 2 on) the fill: a record of what
 *                      was done with each rim loop, the patches' vertices and faces
 * A load restores the fill from the file as the build made it, so that a form answers
 * the same whichever geobound loads it; a version 1 file, which has no fill, is filled
 * again.
 * The checksum is 64-bit FNV-1a over header bytes 32..63 and the payload, so a count
 * that was damaged is caught as surely as a coordinate. A load checks the magic, the
 * version, the sizes against the counts and the file, the checksum, then every value
 * (ids in range, finite coordinates, options in range) before anything is built.
 */
#include "form/form.h"
#include "fill/fill.h"
#include "sample/sample.h"

#include <assert.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#define FORM_MAGIC "GEOBFORM"
enum { FORM_VERSION = 2, FORM_HEADER_SIZE = 64 };
/* the first version that stores the fill */
enum { FORM_VERSION_FILL = 2 };
/* the checksum covers the header from here (the counts) */
enum { FORM_CHECKED_FROM = 32 };
/* bytes of the options and report blocks of version 1 */
enum { FORM_OPTIONS_SIZE = 64, FORM_REPORT_SIZE = 48 };
/* the fill block's counts (n_loops, n_new_verts, n_new_faces, 0: u64 each), then a
 * record a loop: n_verts_added, n_faces_added, crossings, partner (u64 each; all ones:
 * none), filled (u32), 0 (u32), the reason and the first crossing (NUL-padded) */
enum { FORM_FILL_HEAD_SIZE = 32, FORM_LOOP_SIZE = 40 + FILL_REASON_SIZE + FILL_CROSSING_SIZE };
_Static_assert(FORM_LOOP_SIZE == 248, "a loop record's size is part of the file format: "
                                      "a new size needs a new version");

static const geob_form_options form_defaults = {
    .struct_size = sizeof(geob_form_options),
    .n_samples = 500,
    .dim = 3,
    .solver = GEOB_SOLVER_LBFGS,
    .rel_tol = 1e-6,
    .grad_tol = 1e-7,
    .max_iter = 1000,
    .seed = 1,
    .n_threads = 0,
    .memory_limit = 0,
    .progress = NULL,
    .progress_user = NULL,
    .fill = 1,
    .geodesics = GEOB_GEODESICS_FMM,
    .progress_interval = GEOB_PROGRESS_INTERVAL,
};

GEOB_DEFINE_OPTIONS_INIT(geob_form_options_init_sized, geob_form_options, form_defaults)

static geob_status check_form_options(const geob_form_options *o)
{
    geob_status st;
    if (o->n_samples == 1)
        return geob_fail(GEOB_EINVAL, "form options: n_samples = 1, must be >= 2 (or 0: no "
                                      "canonical embedding)");
    if (o->dim < 1 || o->dim > FORM_MAX_DIM)
        return geob_fail(GEOB_EINVAL, "form options: dim = %d, must be 1..%d", o->dim,
                         FORM_MAX_DIM);
    if (o->n_samples && (size_t)o->dim >= o->n_samples)
        return geob_fail(GEOB_EINVAL, "form options: dim = %d needs more than %d samples, not %zu",
                         o->dim, o->dim, o->n_samples);
    if ((st = GEOB_CHECK_EITHER("form options", o, solver, GEOB_SOLVER_LBFGS, GEOB_SOLVER_SMACOF)))
        return st;
    if (!(o->rel_tol >= 0) || !(o->grad_tol >= 0))
        return geob_fail(GEOB_EINVAL, "form options: %s = %g, must be >= 0",
                         o->rel_tol >= 0 ? "grad_tol" : "rel_tol",
                         o->rel_tol >= 0 ? o->grad_tol : o->rel_tol);
    if (o->max_iter < 0)
        return geob_fail(GEOB_EINVAL, "form options: max_iter = %d, must be >= 0 (0 = no cap)",
                         o->max_iter);
    if ((st = geob_check_threads(o->n_threads, "form options")) ||
        (st = GEOB_CHECK_EITHER("form options", o, fill, 0, 1)) ||
        (st = GEOB_CHECK_EITHER("form options", o, geodesics, GEOB_GEODESICS_FMM,
                                GEOB_GEODESICS_EXACT)))
        return st;
    if (o->n_samples == 0 && !o->fill)
        return geob_fail(GEOB_EINVAL, "form options: n_samples = 0 and fill = 0: the form would "
                                      "hold nothing to estimate from");
    return geob_check_progress_interval(o->progress_interval, "form options");
}

void geob_form_free(geob_form *form)
{
    if (!form)
        return;
    geob_fill_free(form->fill);
    geob_mesh_free(form->mesh);
    GEOB_FREE_ALL(form->samples, form->coords, form->vertex_coords);
    mesh_rim_table_release(&form->rim);
    geob_free(form);
}

/* ---- building ------------------------------------------------------------------ */

static int report_stage(const geob_form_options *o, geob_stage stage, double fraction)
{
    if (!o->progress)
        return 0;
    geob_progress p = {.stage = stage, .fraction = fraction, .stress = NAN};
    return o->progress(o->progress_user, &p);
}

/* The fill of the form's mesh, as the options ask (the same on build and on load). */
static geob_status form_fill(geob_form *form, const geob_form_options *o)
{
    if (!o->fill)
        return GEOB_OK;
    geob_fill_options fo;
    geob_fill_options_init(&fo);
    fo.progress = o->progress;
    fo.progress_user = o->progress_user;
    return geob_fill_create(form->mesh, &fo, &form->fill);
}

/* What a build holds besides the caller's mesh, per vertex, from peak RSS measured on
 * igea (134,345 vertices, 2 threads, /usr/bin/time): its copy of the mesh, the rim table
 * and the fill, 300 bytes (build --samples 0: 79.8 MB); with samples, the fast-marching
 * stencils of the caller's mesh, every vertex's nearest samples and their places, 1,300
 * bytes, and the marches' states, 48 bytes a thread (--samples 100: 266.5 MB); the store
 * is 16 n_samples^2 on top (geob_dissim_bytes). */
#define FORM_PLAN_COPY 300
#define FORM_PLAN_MARCHES 1300
#define FORM_PLAN_THREAD 48

size_t form_planned_bytes(const geob_mesh *mesh, const geob_form_options *o)
{
    size_t n = mesh->n_verts, per = FORM_PLAN_COPY, total, store = 0;
    if (o->n_samples) {
        per += FORM_PLAN_MARCHES + FORM_PLAN_THREAD * (size_t)geob_threads_resolve(o->n_threads);
        store = geob_dissim_bytes(o->n_samples);
    }
    if (!geob_mul_ok(n, per, &total) || store == SIZE_MAX || total > SIZE_MAX - store)
        return SIZE_MAX;
    return total + store;
}

geob_status form_take_options(const geob_mesh *mesh, const geob_form_options *options,
                              geob_form_options *o)
{
    geob_status st;
    if (!mesh)
        return geob_fail(GEOB_EINVAL, "geob_form_build: mesh is NULL");
    if ((st = geob_options_take(o, sizeof *o, &form_defaults, options, "form options")) ||
        (st = check_form_options(o)) || (st = mesh_require_valid(mesh, "form")) ||
        (o->n_samples && (st = sample_check_count(mesh, o->n_samples))))
        return st; /* the sample count too: before the fill, not after */
    /* a limit given bounds the whole build, refused before anything is made */
    size_t planned = form_planned_bytes(mesh, o);
    if (o->memory_limit && planned > o->memory_limit) {
        char need[32], limit[32];
        geob_format_bytes(need, sizeof need, planned);
        geob_format_bytes(limit, sizeof limit, o->memory_limit);
        return geob_fail(GEOB_ELIMIT,
                         "form: a build of %zu vertices and %zu samples plans "
                         "about %s (the mesh's copy and fill, stencils, marches, nearest "
                         "samples, the store), over the limit of %s (memory_limit)",
                         mesh->n_verts, o->n_samples, need, limit);
    }
    return GEOB_OK;
}

geob_status form_build_begin(const geob_mesh *mesh, const geob_form_options *op, bool with_fill,
                             geob_form **out)
{
    geob_status st;
    const geob_form_options o = *op;
    geob_form *form = NULL;
    *out = NULL;
    size_t n = o.n_samples;
    int k = o.dim;
    if (!(form = geob_calloc(1, sizeof *form)) ||
        !(form->samples = geob_alloc_array(n + 1, sizeof *form->samples)) ||
        !(form->coords = geob_alloc_array(n + 1, (size_t)k * sizeof *form->coords))) {
        geob_form_free(form);
        return geob_fail(GEOB_ENOMEM, "form: no memory for %zu samples", n);
    }
    *out = form;
    form->n_samples = n;
    form->dim = k;
    geob_stress_report_init(&form->report);
    if ((st = mesh_copy(mesh, &form->mesh)) ||
        (st = mesh_rim_table_build(form->mesh, &form->rim)) ||
        (with_fill && (st = form_fill(form, &o))))
        return st;
    if (n == 0)
        return GEOB_OK;
    geob_fmm_options fo = form_fmm_options(&o);
    /* each stage says when it starts, so that its time counts from there */
    if (report_stage(&o, GEOB_STAGE_SAMPLE, 0.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled before sampling");
    if ((st = geob_sample_farthest(mesh, n, o.seed, &fo, form->samples, NULL)))
        return st;
    if (report_stage(&o, GEOB_STAGE_DISSIM, 0.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled before the geodesics");
    return GEOB_OK;
}

geob_fmm_options form_fmm_options(const geob_form_options *o)
{
    geob_fmm_options fo;
    geob_fmm_options_init(&fo);
    fo.n_threads = o->n_threads;
    fo.progress = o->progress;
    fo.progress_user = o->progress_user;
    fo.progress_interval = o->progress_interval;
    return fo;
}

geob_status form_build_embed(geob_form *form, const geob_form_options *o, const geob_dissim *dissim)
{
    size_t n = form->n_samples;
    int k = form->dim;
    geob_status st;
    if (report_stage(o, GEOB_STAGE_CMDS, 0.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled before classical MDS");
    const double *delta = geob_dissim_delta(dissim), *weight = geob_dissim_weight(dissim);
    if ((st = geob_cmds(delta, n, n, k, GEOB_CMDS_AUTO, form->coords, NULL)))
        return st;
    if (report_stage(o, GEOB_STAGE_CMDS, 1.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled after classical MDS");

    geob_stress_options so;
    geob_stress_options_init(&so);
    so.solver = o->solver;
    so.rel_tol = o->rel_tol;
    so.grad_tol = o->grad_tol;
    so.max_iter = o->max_iter;
    so.n_threads = o->n_threads;
    so.progress = o->progress;
    so.progress_user = o->progress_user;
    if (report_stage(o, GEOB_STAGE_LSMDS, 0.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled before least squares");
    if ((st = geob_lsmds(delta, weight, n, n, k, &so, form->coords, &form->report)))
        return st;
    if (report_stage(o, GEOB_STAGE_VERTICES, 0.0))
        return geob_fail(GEOB_ECANCELED, "form: canceled before embedding the vertices");
    return GEOB_OK;
}

void form_build_end(geob_form *form, const geob_form_options *o)
{
    form->options = *o;
    form->options.progress = NULL;
    form->options.progress_user = NULL;
    /* the count used, which the file records: the coordinates depend on it (per-thread
     * partial sums), so it is what reproduces them */
    form->options.n_threads = geob_threads_resolve(o->n_threads);
}

geob_status form_build_close(geob_status st, dissim_knn *knn, geob_dissim *dissim, geob_form *form,
                             geob_blas_bound *blas)
{
    if (st)
        geob_fail_prefix(st, "building the form: ");
    dissim_knn_release(knn);
    geob_dissim_free(dissim);
    geob_form_free(form);
    geob_blas_leave(blas);
    return st;
}

geob_status geob_form_build(const geob_mesh *mesh, const geob_form_options *options,
                            geob_form **out)
{
    geob_status st;
    geob_form_options o;
    geob_form *form = NULL;
    geob_dissim *dissim = NULL;
    dissim_knn knn = {0};
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_form_build: form (the output) is NULL");
    *out = NULL;
    if ((st = form_take_options(mesh, options, &o)))
        return st;
    geob_blas_bound blas; /* n_threads bounds OpenBLAS too, for the whole build */
    geob_blas_enter(&blas, o.n_threads);
    if ((st = form_build_begin(mesh, &o, true, &form)))
        goto done;
    if (form->n_samples) {
        geob_fmm_options fo = form_fmm_options(&o);
        if ((st = dissim_create_with_knn(mesh, form->samples, form->n_samples, &fo, o.geodesics,
                                         o.memory_limit, FORM_VERTEX_ANCHORS, &dissim, &knn)) ||
            (st = form_build_embed(form, &o, dissim)) ||
            (st = form_embed_vertices(form, &knn, o.n_threads)))
            goto done;
    }
    form_build_end(form, &o);
    *out = form;
    form = NULL;
done:
    return form_build_close(st, &knn, dissim, form, &blas);
}

/* ---- getters --------------------------------------------------------------------- */

/* accessors, one a line */
/* clang-format off */
const geob_mesh *geob_form_mesh(const geob_form *form) { return form->mesh; }
const geob_fill *geob_form_fill(const geob_form *form) { return form->fill; }
size_t geob_form_n_samples(const geob_form *form) { return form->n_samples; }
int geob_form_dim(const geob_form *form) { return form->dim; }
const geob_id *geob_form_samples(const geob_form *form) { return form->samples; }
const double *geob_form_coords(const geob_form *form) { return form->coords; }
/* clang-format on */
const double *geob_form_vertex_coords(const geob_form *form)
{
    return form->n_samples ? form->vertex_coords : NULL;
}

void geob_form_options_used(const geob_form *form, geob_form_options *options)
{
    geob_options_fill(options, options->struct_size, &form->options, sizeof form->options);
}

void geob_form_report(const geob_form *form, geob_stress_report *report)
{
    size_t size = report->struct_size;
    size_t n = size < sizeof form->report ? size : sizeof form->report;
    memcpy(report, &form->report, n);
    report->struct_size = size;
}

geob_status geob_form_check_mesh(const geob_form *form, const geob_mesh *mesh)
{
    const geob_mesh *own = form->mesh;
    if (own->n_verts != mesh->n_verts || own->n_faces != mesh->n_faces)
        return geob_fail(GEOB_EMISMATCH,
                         "the form was built from a mesh of %zu vertices and %zu "
                         "faces, not %zu and %zu",
                         own->n_verts, own->n_faces, mesh->n_verts, mesh->n_faces);
    for (size_t i = 0; i < 3 * own->n_verts; i++)
        if (memcmp(&own->xyz[i], &mesh->xyz[i], sizeof(double)) != 0)
            return geob_fail(GEOB_EMISMATCH,
                             "the form's mesh differs at vertex %zu (%g %g %g "
                             "there, %g %g %g here)",
                             i / 3, own->xyz[i - i % 3], own->xyz[i - i % 3 + 1],
                             own->xyz[i - i % 3 + 2], mesh->xyz[i - i % 3],
                             mesh->xyz[i - i % 3 + 1], mesh->xyz[i - i % 3 + 2]);
    for (size_t i = 0; i < 3 * own->n_faces; i++)
        if (own->faces[i] != mesh->faces[i])
            return geob_fail(GEOB_EMISMATCH, "the form's mesh differs at face %zu", i / 3);
    return GEOB_OK;
}

/* ---- the file -------------------------------------------------------------------- */

uint64_t form_file_checksum(const void *data, size_t size)
{
    const unsigned char *p = data;
    if (size < FORM_HEADER_SIZE)
        return 0;
    return form_fnv1a(form_fnv1a(FORM_FNV_OFFSET, p + FORM_CHECKED_FROM,
                                 FORM_HEADER_SIZE - FORM_CHECKED_FROM),
                      p + FORM_HEADER_SIZE, size - FORM_HEADER_SIZE);
}

uint64_t form_fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

static void put_le(unsigned char *p, uint64_t v, size_t n)
{
    for (size_t k = 0; k < n; k++)
        p[k] = (unsigned char)(v >> (8 * k));
}

static uint64_t get_le(const unsigned char *p, size_t n)
{
    uint64_t v = 0;
    for (size_t k = 0; k < n; k++)
        v |= (uint64_t)p[k] << (8 * k);
    return v;
}

static void put_double(unsigned char *p, double d)
{
    uint64_t bits;
    memcpy(&bits, &d, sizeof bits);
    put_le(p, bits, 8);
}

static double get_double(const unsigned char *p)
{
    uint64_t bits = get_le(p, 8);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

/* Payload size for the counts; false on overflow. */
static bool payload_size(uint64_t nv, uint64_t nf, uint64_t ns, uint64_t dim, uint64_t *out)
{
    uint64_t total = 0, part;
    if (__builtin_mul_overflow(nv, 24u, &part) || __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(nf, 12u, &part) || __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(ns, 4u, &part) || __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(ns, dim * 8u, &part) ||
        __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(ns ? nv : 0, dim * 8u, &part) ||
        __builtin_add_overflow(total, part, &total) ||
        __builtin_add_overflow(total, (uint64_t)(FORM_OPTIONS_SIZE + FORM_REPORT_SIZE), &total))
        return false;
    *out = total;
    return true;
}

/* Size of the fill block for its counts; false on overflow. */
static bool fill_block_size(uint64_t n_loops, uint64_t n_new_verts, uint64_t n_new_faces,
                            uint64_t *out)
{
    uint64_t total = FORM_FILL_HEAD_SIZE, part;
    if (__builtin_mul_overflow(n_loops, (uint64_t)FORM_LOOP_SIZE, &part) ||
        __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(n_new_verts, 24u, &part) ||
        __builtin_add_overflow(total, part, &total) ||
        __builtin_mul_overflow(n_new_faces, 12u, &part) ||
        __builtin_add_overflow(total, part, &total))
        return false;
    *out = total;
    return true;
}

/* The header's numbers, the counts a load checks before it reads on. */
typedef struct form_header {
    uint64_t version, header_size, payload_size, checksum;
    uint64_t n_verts, n_faces, n_samples, dim, reserved;
} form_header;

/* One value of the file: `bytes` little-endian bytes at `at`, from or into the struct
 * member at `member` (`member_size` 4 or 8 bytes: an int, enum, size_t, uint64_t, or a
 * double as its IEEE 754 bits). Save and load both read the tables below, so the
 * layout is written once. */
typedef struct file_field {
    unsigned char at, bytes, member_size;
    size_t member;
} file_field;

#define FILE_FIELD(type, name, at, bytes)                              \
    {                                                                  \
        (at), (bytes), sizeof(((type *)0)->name), offsetof(type, name) \
    }

/* Bytes 0..7 hold FORM_MAGIC. */
static const file_field header_layout[] = {
    FILE_FIELD(form_header, version, 8, 4),
    FILE_FIELD(form_header, header_size, 12, 4),
    FILE_FIELD(form_header, payload_size, 16, 8),
    FILE_FIELD(form_header, checksum, 24, 8),
    FILE_FIELD(form_header, n_verts, FORM_CHECKED_FROM, 8),
    FILE_FIELD(form_header, n_faces, 40, 8),
    FILE_FIELD(form_header, n_samples, 48, 8),
    FILE_FIELD(form_header, dim, 56, 4),
    FILE_FIELD(form_header, reserved, 60, 4),
};

/* The options used. `fill` is stored inverted ("no fill"), so that files written
 * before the field existed read as filled; geodesics 0 is fast marching, likewise. */
static const file_field options_layout[] = {
    FILE_FIELD(geob_form_options, n_samples, 0, 8),
    FILE_FIELD(geob_form_options, dim, 8, 4),
    FILE_FIELD(geob_form_options, solver, 12, 4),
    FILE_FIELD(geob_form_options, rel_tol, 16, 8),
    FILE_FIELD(geob_form_options, grad_tol, 24, 8),
    FILE_FIELD(geob_form_options, max_iter, 32, 4),
    FILE_FIELD(geob_form_options, n_threads, 36, 4),
    FILE_FIELD(geob_form_options, seed, 40, 8),
    FILE_FIELD(geob_form_options, memory_limit, 48, 8),
    FILE_FIELD(geob_form_options, fill, 56, 4),
    FILE_FIELD(geob_form_options, geodesics, 60, 4),
};

/* Bytes 36..47 are 0. Version 1 files once held the build's wall-clock seconds at
 * 40..47, which made two builds of the same inputs differ; loading ignores them. */
static const file_field report_layout[] = {
    FILE_FIELD(geob_stress_report, iterations, 0, 4),
    FILE_FIELD(geob_stress_report, evaluations, 4, 4),
    FILE_FIELD(geob_stress_report, initial_stress, 8, 8),
    FILE_FIELD(geob_stress_report, stress, 16, 8),
    FILE_FIELD(geob_stress_report, normalized_stress, 24, 8),
    FILE_FIELD(geob_stress_report, reason, 32, 4),
};

#define LAYOUT_SIZE(layout) (sizeof(layout) / sizeof(layout)[0])
_Static_assert(sizeof(geob_solver) == 4 && sizeof(geob_geodesics) == 4 &&
                   sizeof(geob_stop_reason) == 4 && sizeof(int) == 4,
               "the form file's 4-byte fields are read into 4-byte members");

/* The block of `size` bytes at p from the struct at s: 0 where no field lies. */
static void encode_fields(unsigned char *p, size_t size, const void *s, const file_field *f,
                          size_t n_fields)
{
    memset(p, 0, size);
    for (size_t i = 0; i < n_fields; i++) {
        const unsigned char *m = (const unsigned char *)s + f[i].member;
        uint64_t v;
        if (f[i].member_size == 4) {
            uint32_t v32;
            memcpy(&v32, m, 4);
            v = v32;
        } else {
            assert(f[i].member_size == 8);
            memcpy(&v, m, 8);
        }
        put_le(p + f[i].at, v, f[i].bytes);
    }
}

/* The struct at s from the block at p; members no field names are left as they are. */
static void decode_fields(const unsigned char *p, void *s, const file_field *f, size_t n_fields)
{
    for (size_t i = 0; i < n_fields; i++) {
        unsigned char *m = (unsigned char *)s + f[i].member;
        uint64_t v = get_le(p + f[i].at, f[i].bytes);
        if (f[i].member_size == 4) {
            uint32_t v32 = (uint32_t)v;
            memcpy(m, &v32, 4);
        } else {
            assert(f[i].member_size == 8);
            memcpy(m, &v, 8);
        }
    }
}

static void encode_header(unsigned char *p, const form_header *hd)
{
    encode_fields(p, FORM_HEADER_SIZE, hd, header_layout, LAYOUT_SIZE(header_layout));
    memcpy(p, FORM_MAGIC, 8);
}

static void encode_options(unsigned char *p, const geob_form_options *o)
{
    geob_form_options stored = *o;
    stored.fill = !o->fill;
    encode_fields(p, FORM_OPTIONS_SIZE, &stored, options_layout, LAYOUT_SIZE(options_layout));
}

/* The fill block of the form (all counts 0 without a fill), made in memory. */
static geob_status encode_fill(const geob_form *form, unsigned char **bytes, uint64_t *size)
{
    const geob_fill *fill = form->fill;
    const geob_mesh *filled = fill ? geob_fill_mesh(fill) : NULL;
    size_t n_loops = fill ? geob_fill_n_loops(fill) : 0;
    size_t first_vert = fill ? geob_fill_n_scan_verts(fill) : 0;
    size_t first_face = fill ? geob_fill_n_scan_faces(fill) : 0;
    size_t n_new_verts = fill ? filled->n_verts - first_vert : 0;
    size_t n_new_faces = fill ? filled->n_faces - first_face : 0;
    *bytes = NULL;
    if (!fill_block_size(n_loops, n_new_verts, n_new_faces, size) || *size > SIZE_MAX ||
        !(*bytes = geob_malloc((size_t)*size)))
        return geob_fail(GEOB_ENOMEM,
                         "form: no memory to save the fill (%zu loops, %zu new "
                         "vertices)",
                         n_loops, n_new_verts);
    unsigned char *q = *bytes;
    put_le(q, n_loops, 8);
    put_le(q + 8, n_new_verts, 8);
    put_le(q + 16, n_new_faces, 8);
    put_le(q + 24, 0, 8);
    q += FORM_FILL_HEAD_SIZE;
    for (size_t k = 0; k < n_loops; k++, q += FORM_LOOP_SIZE) {
        fill_loop_record r;
        fill_loop_record_get(fill, k, &r);
        put_le(q, r.n_verts_added, 8);
        put_le(q + 8, r.n_faces_added, 8);
        put_le(q + 16, r.crossings, 8);
        put_le(q + 24, r.partner == GEOB_FILL_NO_LOOP ? UINT64_MAX : r.partner, 8);
        put_le(q + 32, (uint64_t)r.filled, 4);
        put_le(q + 36, 0, 4);
        memcpy(q + 40, r.reason, FILL_REASON_SIZE);
        memcpy(q + 40 + FILL_REASON_SIZE, r.crossing, FILL_CROSSING_SIZE);
    }
    for (size_t i = 0; i < 3 * n_new_verts; i++, q += 8)
        put_double(q, filled->xyz[3 * first_vert + i]);
    for (size_t i = 0; i < 3 * n_new_faces; i++, q += 4)
        put_le(q, filled->faces[3 * first_face + i], 4);
    assert(q == *bytes + *size);
    return GEOB_OK;
}

/* The form file into the writer `out` (opened on path when out is NULL, then
 * committed; else left to the caller). */
static geob_status save_form(const geob_form *form, const char *path, geob_out *into)
{
    const geob_mesh *mesh = form->mesh;
    uint64_t size, fill_size = 0;
    unsigned char *fill_bytes;
    geob_status st = encode_fill(form, &fill_bytes, &fill_size);
    if (st)
        return st;
    if (!payload_size(mesh->n_verts, mesh->n_faces, form->n_samples, (uint64_t)form->dim, &size) ||
        __builtin_add_overflow(size, fill_size, &size)) {
        geob_free(fill_bytes);
        return geob_fail(GEOB_EINVAL, "%s: the form is too large to save",
                         path ? path : into->path);
    }

    unsigned char header[FORM_HEADER_SIZE];
    unsigned char options[FORM_OPTIONS_SIZE], report[FORM_REPORT_SIZE];
    form_header hd = {.version = FORM_VERSION,
                      .header_size = FORM_HEADER_SIZE,
                      .payload_size = size,
                      .n_verts = mesh->n_verts,
                      .n_faces = mesh->n_faces,
                      .n_samples = form->n_samples,
                      .dim = (uint32_t)form->dim};
    encode_header(header, &hd);
    encode_options(options, &form->options);
    encode_fields(report, sizeof report, &form->report, report_layout, LAYOUT_SIZE(report_layout));

    /* the checksum first, by the same encoding as the file */
    uint64_t h = form_fnv1a(FORM_FNV_OFFSET, header + FORM_CHECKED_FROM,
                            FORM_HEADER_SIZE - FORM_CHECKED_FROM);
    unsigned char b[8];
    for (size_t i = 0; i < 3 * mesh->n_verts; i++) {
        put_double(b, mesh->xyz[i]);
        h = form_fnv1a(h, b, 8);
    }
    for (size_t i = 0; i < 3 * mesh->n_faces; i++) {
        put_le(b, mesh->faces[i], 4);
        h = form_fnv1a(h, b, 4);
    }
    for (size_t i = 0; i < form->n_samples; i++) {
        put_le(b, form->samples[i], 4);
        h = form_fnv1a(h, b, 4);
    }
    for (size_t i = 0; i < form->n_samples * (size_t)form->dim; i++) {
        put_double(b, form->coords[i]);
        h = form_fnv1a(h, b, 8);
    }
    size_t n_vertex_coords = form->n_samples ? mesh->n_verts * (size_t)form->dim : 0;
    for (size_t i = 0; i < n_vertex_coords; i++) {
        put_double(b, form->vertex_coords[i]);
        h = form_fnv1a(h, b, 8);
    }
    h = form_fnv1a(h, options, sizeof options);
    h = form_fnv1a(h, report, sizeof report);
    h = form_fnv1a(h, fill_bytes, (size_t)fill_size);
    hd.checksum = h;
    encode_header(header, &hd);

    geob_out own, *out = into ? into : &own;
    if (!into && (st = geob_out_open(&own, path))) {
        geob_free(fill_bytes);
        return st;
    }
    geob_out_bytes(out, header, sizeof header);
    for (size_t i = 0; i < 3 * mesh->n_verts; i++)
        geob_out_double(out, mesh->xyz[i]);
    for (size_t i = 0; i < 3 * mesh->n_faces; i++)
        geob_out_le(out, mesh->faces[i], 4);
    for (size_t i = 0; i < form->n_samples; i++)
        geob_out_le(out, form->samples[i], 4);
    for (size_t i = 0; i < form->n_samples * (size_t)form->dim; i++)
        geob_out_double(out, form->coords[i]);
    for (size_t i = 0; i < n_vertex_coords; i++)
        geob_out_double(out, form->vertex_coords[i]);
    geob_out_bytes(out, options, sizeof options);
    geob_out_bytes(out, report, sizeof report);
    geob_out_bytes(out, fill_bytes, (size_t)fill_size);
    geob_free(fill_bytes);
    return into ? GEOB_OK : geob_out_commit(&own); /* errors show at the finish */
}

geob_status geob_form_save(const geob_form *form, const char *path)
{
    if (!form || !path)
        return geob_fail(GEOB_EINVAL, "geob_form_save: %s is NULL", form ? "path" : "form");
    return save_form(form, path, NULL);
}

geob_status geob_form_save_to(const geob_form *form, geob_output *out)
{
    if (!form || !out)
        return geob_fail(GEOB_EINVAL, "geob_form_save_to: %s is NULL", form ? "out" : "form");
    return save_form(form, NULL, geob_output_stream(out));
}

static geob_status decode_options(const unsigned char *p, const char *name, geob_form_options *o)
{
    *o = form_defaults;
    decode_fields(p, o, options_layout, LAYOUT_SIZE(options_layout));
    int no_fill = o->fill;
    o->fill = no_fill == 0 ? 1 : no_fill == 1 ? 0 : -1; /* -1: out of range, refused below */
    if (check_form_options(o)) /* prefixes the check's own message, naming the option */
        return geob_fail_prefix(GEOB_ECORRUPT,
                                "%s: damaged form file: its options are out of "
                                "range: ",
                                name);
    return GEOB_OK;
}

/* The fill from its block at q, whose size was checked against its counts, restored on
 * form->mesh (version 2 on). */
static geob_status decode_fill(const unsigned char *q, const char *name, geob_form *form)
{
    uint64_t n_loops = get_le(q, 8), n_new_verts = get_le(q + 8, 8),
             n_new_faces = get_le(q + 16, 8);
    if (!form->options.fill) {
        if (n_loops || n_new_verts || n_new_faces || get_le(q + 24, 8))
            return geob_fail(GEOB_ECORRUPT,
                             "%s: damaged form file: a fill stored for a form "
                             "built without one",
                             name);
        return GEOB_OK;
    }
    if (get_le(q + 24, 8))
        return geob_fail(GEOB_ECORRUPT, "%s: damaged form file: its fill's counts", name);
    q += FORM_FILL_HEAD_SIZE;
    geob_status st = GEOB_OK;
    fill_loop_record *loops = geob_alloc_array((size_t)n_loops + 1, sizeof *loops);
    double *xyz = geob_alloc_array(3 * (size_t)n_new_verts + 1, sizeof *xyz);
    geob_id *faces = geob_alloc_array(3 * (size_t)n_new_faces + 1, sizeof *faces);
    if (!loops || !xyz || !faces) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the form's fill", name);
        goto done;
    }
    for (uint64_t k = 0; k < n_loops; k++, q += FORM_LOOP_SIZE) {
        /* the values as stored: fill_restore() checks them against each other */
        fill_loop_record *r = &loops[k];
        uint64_t partner = get_le(q + 24, 8), filled = get_le(q + 32, 4);
        r->n_verts_added = (size_t)get_le(q, 8);
        r->n_faces_added = (size_t)get_le(q + 8, 8);
        r->crossings = (size_t)get_le(q + 16, 8);
        r->partner = partner == UINT64_MAX ? GEOB_FILL_NO_LOOP
                     : partner < SIZE_MAX  ? (size_t)partner
                                           : (size_t)n_loops; /* out of range either way */
        r->filled = filled <= INT_MAX ? (int)filled : -1;    /* refused either way */
        memcpy(r->reason, q + 40, FILL_REASON_SIZE);
        memcpy(r->crossing, q + 40 + FILL_REASON_SIZE, FILL_CROSSING_SIZE);
        if (get_le(q + 36, 4)) {
            st = geob_fail(GEOB_ECORRUPT,
                           "%s: damaged form file: its fill's record of loop "
                           "%llu: padding not 0",
                           name, (unsigned long long)k);
            goto done;
        }
    }
    for (uint64_t i = 0; i < 3 * n_new_verts; i++, q += 8)
        xyz[i] = get_double(q);
    for (uint64_t i = 0; i < 3 * n_new_faces; i++, q += 4)
        faces[i] = (geob_id)get_le(q, 4);
    st = fill_restore(form->mesh, loops, (size_t)n_loops, xyz, (size_t)n_new_verts, faces,
                      (size_t)n_new_faces, &form->fill);
    if (st && st != GEOB_ENOMEM)
        st = geob_fail_prefix(GEOB_ECORRUPT, "%s: damaged form file: its ", name);
done:
    GEOB_FREE_ALL(loops, xyz, faces);
    return st;
}

/* A form file's header and the size of what follows it checked against each other and
 * against the checksum, before anything is decoded: *hd the header, *fill_at where the
 * fill block starts in the payload (version 2 on). */
static geob_status check_header(const unsigned char *p, size_t len, const char *name,
                                form_header *hd, uint64_t *fill_at)
{
    if (len < 8 || memcmp(p, FORM_MAGIC, 8) != 0)
        return geob_fail(GEOB_ECORRUPT, "%s: not a geobound form file (no GEOBFORM magic)", name);
    if (len < FORM_HEADER_SIZE)
        return geob_fail(GEOB_ECORRUPT,
                         "%s: truncated form file: %zu bytes, the header alone "
                         "has %d",
                         name, len, FORM_HEADER_SIZE);
    decode_fields(p, hd, header_layout, LAYOUT_SIZE(header_layout));
    /* a newer geobound keeps the header's size; a damaged header seldom does */
    if (hd->version > FORM_VERSION && hd->header_size == FORM_HEADER_SIZE)
        return geob_fail(GEOB_ECORRUPT,
                         "%s: form format version %u is newer than this "
                         "geobound's (%d); update geobound",
                         name, (uint32_t)hd->version, FORM_VERSION);
    if (hd->version == 0 || hd->header_size != FORM_HEADER_SIZE || hd->reserved != 0)
        return geob_fail(GEOB_ECORRUPT, "%s: damaged form file: bad header", name);
    uint64_t size = hd->payload_size;
    uint64_t nv = hd->n_verts, nf = hd->n_faces, ns = hd->n_samples, dim = hd->dim, want = 0;
    bool counts_ok = nv < GEOB_NONE && nf <= GEOB_MAX_FACES && ns <= nv && ns != 1 && dim >= 1 &&
                     dim <= FORM_MAX_DIM && payload_size(nv, nf, ns, dim, &want);
    *fill_at = want; /* version 2 on: the fill block, sized by its own counts */
    if (counts_ok && hd->version >= FORM_VERSION_FILL) {
        if (len - FORM_HEADER_SIZE < want + FORM_FILL_HEAD_SIZE)
            return geob_fail(GEOB_ECORRUPT,
                             "%s: truncated form file: %zu bytes, ends before "
                             "its fill at byte %llu",
                             name, len, (unsigned long long)(FORM_HEADER_SIZE + want));
        const unsigned char *fb = p + FORM_HEADER_SIZE + *fill_at;
        uint64_t fill_size = 0;
        counts_ok =
            fill_block_size(get_le(fb, 8), get_le(fb + 8, 8), get_le(fb + 16, 8), &fill_size) &&
            !__builtin_add_overflow(want, fill_size, &want);
    }
    if (!counts_ok || want != size)
        return geob_fail(GEOB_ECORRUPT,
                         "%s: damaged form file: counts (%llu vertices, %llu "
                         "faces, %llu samples, dimension %llu) disagree with the payload size",
                         name, (unsigned long long)nv, (unsigned long long)nf,
                         (unsigned long long)ns, (unsigned long long)dim);
    if (len - FORM_HEADER_SIZE < size)
        return geob_fail(GEOB_ECORRUPT, "%s: truncated form file: %zu bytes, want %llu", name, len,
                         (unsigned long long)(size + FORM_HEADER_SIZE));
    if (len - FORM_HEADER_SIZE > size)
        return geob_fail(GEOB_ECORRUPT, "%s: damaged form file: %llu bytes after its end", name,
                         (unsigned long long)(len - FORM_HEADER_SIZE - size));
    if (form_file_checksum(p, FORM_HEADER_SIZE + (size_t)size) != hd->checksum)
        return geob_fail(GEOB_ECORRUPT, "%s: damaged form file: checksum mismatch", name);
    return GEOB_OK;
}

/* The samples, their coordinates and the vertices' places (with samples) from q into the
 * form's arrays, each value checked; *q moves past them. */
static geob_status decode_embedding(const unsigned char **q, const char *name, uint64_t nv,
                                    geob_form *form)
{
    uint64_t ns = form->n_samples, dim = (uint64_t)form->dim;
    for (uint64_t i = 0; i < ns; i++, *q += 4) {
        form->samples[i] = (geob_id)get_le(*q, 4);
        if (form->samples[i] >= nv)
            return geob_fail(GEOB_ECORRUPT,
                             "%s: damaged form file: sample %llu is vertex %u of "
                             "%llu",
                             name, (unsigned long long)i, form->samples[i], (unsigned long long)nv);
    }
    for (uint64_t i = 0; i < ns * dim; i++, *q += 8) {
        form->coords[i] = get_double(*q);
        if (!isfinite(form->coords[i]))
            return geob_fail(GEOB_ECORRUPT,
                             "%s: damaged form file: coordinate %llu of sample "
                             "%llu is not finite",
                             name, (unsigned long long)(i % dim), (unsigned long long)(i / dim));
    }
    for (uint64_t i = 0; i < (ns ? nv : 0) * dim; i++, *q += 8) {
        form->vertex_coords[i] = get_double(*q);
        if (isinf(form->vertex_coords[i]))
            return geob_fail(GEOB_ECORRUPT,
                             "%s: damaged form file: coordinate %llu of vertex "
                             "%llu is infinite",
                             name, (unsigned long long)(i % dim), (unsigned long long)(i / dim));
    }
    return GEOB_OK;
}

geob_status geob_form_load_buffer(const void *data, size_t len, const char *name, geob_form **out)
{
    geob_status st = GEOB_OK;
    geob_form *form = NULL;
    mesh_data md;
    const unsigned char *p = data;
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_form_load: form (the output) is NULL");
    *out = NULL;
    if (!data && len)
        return geob_fail(GEOB_EINVAL, "geob_form_load_buffer: data is NULL");
    name = name ? name : "(buffer)";
    form_header hd;
    uint64_t fill_at = 0;
    if ((st = check_header(p, len, name, &hd, &fill_at)))
        return st;
    mesh_data_init(&md, name, MESH_LOC_NONE);

    /* the checksum holds: decode and check every value */
    uint64_t nv = hd.n_verts, nf = hd.n_faces, ns = hd.n_samples, dim = hd.dim;
    const unsigned char *body = p + FORM_HEADER_SIZE, *q = body;
    if ((st = mesh_data_reserve(&md, (size_t)nv, (size_t)nf)))
        goto done;
    for (uint64_t v = 0; v < nv; v++, q += 24)
        mesh_data_add_vertex(&md, get_double(q), get_double(q + 8), get_double(q + 16), v);
    for (uint64_t f = 0; f < nf; f++, q += 12) {
        int64_t idx[3] = {(int64_t)get_le(q, 4), (int64_t)get_le(q + 4, 4),
                          (int64_t)get_le(q + 8, 4)};
        mesh_data_add_polygon(&md, 3, idx, f);
    }
    if (!(form = geob_calloc(1, sizeof *form)) ||
        !(form->samples = geob_alloc_array((size_t)ns + 1, sizeof *form->samples)) ||
        !(form->coords = geob_alloc_array((size_t)ns + 1, (size_t)dim * sizeof *form->coords)) ||
        (ns &&
         !(form->vertex_coords = geob_alloc_array((size_t)nv + 1, (size_t)dim * sizeof(double))))) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the form", name);
        goto done;
    }
    form->n_samples = (size_t)ns;
    form->dim = (int)dim;
    if ((st = decode_embedding(&q, name, nv, form)) ||
        (st = decode_options(q, name, &form->options)))
        goto done;
    if (form->options.n_samples != ns || form->options.dim != (int)dim) {
        st = geob_fail(GEOB_ECORRUPT,
                       "%s: damaged form file: its options disagree with its "
                       "counts",
                       name);
        goto done;
    }
    q += FORM_OPTIONS_SIZE;
    geob_stress_report_init(&form->report);
    decode_fields(q, &form->report, report_layout, LAYOUT_SIZE(report_layout));
    /* the file keeps no timings (two builds of the same inputs are the same bytes) */
    form->report.seconds = NAN;

    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* as the form's mesh was accepted when built */
    if ((st = mesh_finish(&md, &mo, &form->mesh))) {
        if (st != GEOB_ENOMEM)
            st = geob_fail_prefix(GEOB_ECORRUPT, "%s: damaged form file: its mesh: ", name);
        goto done;
    }
    if ((st = mesh_rim_table_build(form->mesh, &form->rim)) ||
        (st = hd.version >= FORM_VERSION_FILL ? decode_fill(body + fill_at, name, form)
                                              : form_fill(form, &form->options)))
        goto done;
    *out = form;
    form = NULL;
done:
    mesh_data_release(&md);
    geob_form_free(form);
    return st;
}

geob_status geob_form_load(const char *path, geob_form **out)
{
    if (!out)
        return geob_fail(GEOB_EINVAL, "geob_form_load: form (the output) is NULL");
    *out = NULL;
    if (!path)
        return geob_fail(GEOB_EINVAL, "geob_form_load: path is NULL");
    void *buf = NULL;
    size_t len = 0;
    geob_status st = geob_read_file(path, &buf, &len);
    if (!st)
        st = geob_form_load_buffer(buf, len, path, out);
    geob_free(buf);
    return st;
}
