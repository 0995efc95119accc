/*
 * The canonical form: a developable surface embeds in the plane with near-zero stress;
 * a sphere's form has the stress of the best spherical configuration; save and load
 * round-trip bit for bit; truncated, damaged, foreign and newer files are refused with
 * what is wrong; the same seed gives the same form; options are checked; cancel and
 * allocation failures leave nothing behind.
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"
#include "form/form.h"
#include "stress/stress_api.h"

#include <stdlib.h>
#include <unistd.h>

static const char *tmp_dir(void)
{
    const char *d = getenv("GEOB_TEST_TMP");
    return d ? d : "/tmp";
}

/* A 40 x 10 sheet rolled a half turn into a half cylinder: developable, so its
 * geodesics are the distances in the flat sheet. */
static geob_mesh *rolled_sheet(void)
{
    geob_mesh *flat = shape_grid(41, 11, 3.0, 1.0, 0.0, 1, 1);
    size_t n = geob_mesh_n_verts(flat);
    const double *x = geob_mesh_coords(flat);
    double *xyz = malloc(3 * n * sizeof *xyz);
    double radius = 3.0 / SHAPE_PI; /* the 3-long side becomes a half circle */
    for (size_t v = 0; v < n; v++) {
        double a = x[3 * v] / radius;
        xyz[3 * v] = radius * cos(a);
        xyz[3 * v + 1] = radius * sin(a);
        xyz[3 * v + 2] = x[3 * v + 1];
    }
    geob_mesh *rolled = NULL;
    geob_mesh_create(n, xyz, geob_mesh_n_faces(flat), geob_mesh_faces(flat), NULL, &rolled);
    free(xyz);
    geob_mesh_free(flat);
    return rolled;
}

static geob_form *build(const geob_mesh *mesh, size_t n_samples, int dim, uint64_t seed)
{
    geob_form_options o;
    geob_form_options_init(&o);
    o.n_samples = n_samples;
    o.dim = dim;
    o.seed = seed;
    o.n_threads = 2;
    geob_form *form = NULL;
    geob_status st = geob_form_build(mesh, &o, &form);
    if (st)
        printf("FAIL build: %s\n", geob_errmsg());
    return form;
}

static void test_developable(void)
{
    printf("-- a developable surface in the plane\n");
    geob_mesh *sheet = rolled_sheet();
    geob_form *form = build(sheet, 80, 2, 3);
    if (!form)
        return;
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    /* the rolled mesh is developable and fast marching exact on it, so a flat
     * configuration of zero stress exists; classical MDS finds it */
    CHECK(r.normalized_stress < 1e-6,
          "rolled sheet in R^2: normalised stress %.3g (< 1e-6), "
          "%d iterations",
          r.normalized_stress, r.iterations);
    /* the embedded samples keep the sheet's distances */
    const double *x = geob_form_coords(form);
    const geob_id *s = geob_form_samples(form);
    geob_mesh *flat = shape_grid(41, 11, 3.0, 1.0, 0.0, 1, 1);
    const double *p = geob_mesh_coords(flat);
    double worst = 0;
    for (int a = 0; a < 80; a++)
        for (int b = a + 1; b < 80; b++) {
            double want = hypot(p[3 * s[a]] - p[3 * s[b]], p[3 * s[a] + 1] - p[3 * s[b] + 1]);
            double got = hypot(x[2 * a] - x[2 * b], x[2 * a + 1] - x[2 * b + 1]);
            worst = fmax(worst, fabs(got - want));
        }
    /* up to the rolling: the rolled triangles are flat, their edges the chords of the
     * sheet's, 0.1 % shorter (arc^2 / 24 r^2) */
    CHECK(worst < 3e-3, "pairwise distances of the samples equal the flat sheet's (worst %.2g)",
          worst);
    /* every vertex's place: the samples' rows are theirs, and the others, inserted,
     * keep the sheet's distances to the samples too */
    const double *all = geob_form_vertex_coords(form);
    size_t n = geob_mesh_n_verts(sheet), same = 0;
    double worst_v = 0;
    for (int a = 0; all && a < 80; a++)
        same += memcmp(all + 2 * (size_t)s[a], x + 2 * a, 2 * sizeof *x) == 0;
    for (size_t v = 0; all && v < n; v++)
        for (int a = 0; a < 80; a += 16) {
            double want = hypot(p[3 * v] - p[3 * s[a]], p[3 * v + 1] - p[3 * s[a] + 1]);
            double got = hypot(all[2 * v] - x[2 * a], all[2 * v + 1] - x[2 * a + 1]);
            worst_v = fmax(worst_v, fabs(got - want));
        }
    CHECK(all && same == 80 && worst_v < 1e-2,
          "geob_form_vertex_coords: the 80 samples' rows "
          "theirs (%zu), all %zu vertices at the sheet's distances from 5 samples (worst %.2g)",
          same, n, worst_v);
    geob_form *bare = build(sheet, 0, 2, 3);
    CHECK(bare && geob_form_vertex_coords(bare) == NULL, "no embedding: no vertex coordinates");
    geob_form_free(bare);
    geob_mesh_free(flat);
    geob_form_free(form);
    geob_mesh_free(sheet);
}

/* The best configuration of a unit sphere's geodesic metric among spheres of radius
 * rho: E(rho) = int (theta - 2 rho sin(theta / 2))^2 dmu over pairs at angle theta,
 * dmu = sin(theta) / 2 for uniform points; its normalised value at the best rho. */
static double spherical_stress(void)
{
    double num = 0, den = 0, d2 = 0;
    int steps = 20000;
    for (int s = 0; s < steps; s++) {
        double t = (s + 0.5) * SHAPE_PI / steps, w = 0.5 * sin(t) * SHAPE_PI / steps;
        double c = 2 * sin(0.5 * t);
        num += w * t * c;
        den += w * c * c;
        d2 += w * t * t;
    }
    double rho = num / den, e = 0;
    for (int s = 0; s < steps; s++) {
        double t = (s + 0.5) * SHAPE_PI / steps, w = 0.5 * sin(t) * SHAPE_PI / steps;
        double r = t - 2 * rho * sin(0.5 * t);
        e += w * r * r;
    }
    return e / d2;
}

static void test_sphere(void)
{
    printf("-- a sphere's form\n");
    geob_mesh *sphere = shape_icosphere(3, 1.0);
    geob_form *form = build(sphere, 200, 3, 1);
    if (!form)
        return;
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    double want = spherical_stress();
    /* a sphere cannot be flattened: the stress is that of the best round sphere (the
     * optimum, by symmetry), give or take the sampling's unevenness */
    CHECK(r.normalized_stress > 0.7 * want && r.normalized_stress < 1.1 * want,
          "unit sphere in R^3: normalised stress %.5f; the best sphere of chords gives %.5f",
          r.normalized_stress, want);
    geob_form_free(form);
    geob_mesh_free(sphere);
}

static bool same_form(const geob_form *a, const geob_form *b)
{
    size_t n = geob_form_n_samples(a), k = (size_t)geob_form_dim(a);
    if (n != geob_form_n_samples(b) || (int)k != geob_form_dim(b))
        return false;
    return memcmp(geob_form_samples(a), geob_form_samples(b), n * sizeof(geob_id)) == 0 &&
           memcmp(geob_form_coords(a), geob_form_coords(b), n * k * sizeof(double)) == 0;
}

/* The file's bytes (test_slurp), their count in *n, -1 if it cannot be read. */
static unsigned char *slurp(const char *path, long *n)
{
    size_t size;
    char *bytes = test_slurp(path, &size);
    *n = bytes ? (long)size : -1;
    return (unsigned char *)bytes;
}

static uint64_t read_le(const unsigned char *p, int n)
{
    uint64_t v = 0;
    for (int k = n - 1; k >= 0; k--)
        v = v << 8 | p[k];
    return v;
}

/* Where a form file's options block starts, from its header's counts (docs/formats.md);
 * the 48-byte report follows it, then the fill block. 0 for a file too short. */
static size_t options_at(const unsigned char *bytes, long size)
{
    if (size < 64)
        return 0;
    uint64_t nv = read_le(bytes + 32, 8), nf = read_le(bytes + 40, 8);
    uint64_t ns = read_le(bytes + 48, 8), dim = read_le(bytes + 56, 4);
    return (size_t)(64 + 24 * nv + 12 * nf + 4 * ns + 8 * ns * dim + (ns ? 8 * nv * dim : 0));
}

/* The checksum at bytes 24..31 repaired, so that a change reaches the decoder. */
static void repair_checksum(unsigned char *bytes, size_t size)
{
    uint64_t sum = form_file_checksum(bytes, size);
    for (int k = 0; k < 8; k++)
        bytes[24 + k] = (unsigned char)(sum >> (8 * k));
}

/* Two fills alike: the same filled mesh bit for bit, the same report of every loop. */
static bool same_fill(const geob_fill *a, const geob_fill *b)
{
    const geob_mesh *ma = geob_fill_mesh(a), *mb = geob_fill_mesh(b);
    size_t nv = geob_mesh_n_verts(ma), nf = geob_mesh_n_faces(ma);
    if (nv != geob_mesh_n_verts(mb) || nf != geob_mesh_n_faces(mb) ||
        geob_fill_n_loops(a) != geob_fill_n_loops(b) ||
        geob_fill_n_filled(a) != geob_fill_n_filled(b))
        return false;
    if (memcmp(geob_mesh_coords(ma), geob_mesh_coords(mb), 3 * nv * sizeof(double)) != 0 ||
        memcmp(geob_mesh_faces(ma), geob_mesh_faces(mb), 3 * nf * sizeof(geob_id)) != 0)
        return false;
    for (size_t k = 0; k < geob_fill_n_loops(a); k++) {
        geob_fill_loop la, lb;
        size_t ca, cb;
        const char *fa, *fb;
        geob_fill_loop_report(a, k, &la);
        geob_fill_loop_report(b, k, &lb);
        geob_fill_loop_crossings(a, k, &ca, &fa);
        geob_fill_loop_crossings(b, k, &cb, &fb);
        if (la.n_rim_edges != lb.n_rim_edges || la.n_verts_added != lb.n_verts_added ||
            la.n_faces_added != lb.n_faces_added || la.filled != lb.filled ||
            strcmp(la.reason, lb.reason) != 0 || ca != cb || strcmp(fa, fb) != 0 ||
            geob_fill_loop_joined(a, k) != geob_fill_loop_joined(b, k))
            return false;
    }
    return true;
}

/* A form file carries its fill: a load restores it as the build made it (a change to a
 * stored patch vertex shows in the loaded fill, so it is read, not made again), a
 * damaged record is refused, and a version 1 file (no fill) is filled again. */
static void test_stored_fill(void)
{
    printf("-- the fill kept in the file\n");
    geob_mesh *plane = shape_holed_plane(20, 2.0, 0.5);
    geob_form *form = build(plane, 40, 3, 9);
    char path[1024];
    snprintf(path, sizeof path, "%s/test_form_fill.form", tmp_dir());
    long n = -1;
    unsigned char *bytes = NULL;
    if (form && geob_form_save(form, path) == GEOB_OK)
        bytes = slurp(path, &n);
    const geob_fill *built = form ? geob_form_fill(form) : NULL;
    /* two loops: the plane's outer border, left open, and the hole, filled */
    size_t n_loops = built ? geob_fill_n_loops(built) : 0, filled = n_loops;
    for (size_t k = 0; k < n_loops; k++) {
        geob_fill_loop l;
        geob_fill_loop_report(built, k, &l);
        if (l.filled)
            filled = k;
    }
    CHECK(built && bytes && n_loops == 2 && geob_fill_n_filled(built) == 1 && filled < 2,
          "a form of the holed plane, its hole (loop %zu of %zu) filled, saved (%ld bytes)", filled,
          n_loops, n);
    if (!built || !bytes || filled >= n_loops) {
        geob_form_free(form);
        geob_mesh_free(plane);
        free(bytes);
        return;
    }
    geob_form *back = NULL;
    CHECK_STATUS(geob_form_load_buffer(bytes, (size_t)n, "fill.form", &back), GEOB_OK, NULL);
    CHECK(back && same_fill(built, geob_form_fill(back)),
          "loaded: the same filled mesh bit for bit and the same report of its loop");
    geob_form_free(back);
    back = NULL;

    /* the block: after the options (64) and the report (48); counts, a record a loop
     * (248 bytes), the new vertices, then the new faces */
    size_t fill_at = options_at(bytes, n) + 64 + 48;
    size_t n_new = (size_t)read_le(bytes + fill_at + 8, 8);
    const geob_mesh *fm = geob_fill_mesh(built);
    CHECK(fill_at + 32 <= (size_t)n && read_le(bytes + fill_at, 8) == n_loops &&
              n_new == geob_mesh_n_verts(fm) - geob_mesh_n_verts(plane) && n_new > 0,
          "the file's fill block: %zu loops, the %zu new vertices", n_loops, n_new);
    unsigned char *changed = malloc((size_t)n);
    size_t first_xyz = fill_at + 32 + 248 * n_loops, rec = fill_at + 32 + 248 * filled;
    if (changed && n_new > 0 && first_xyz + 24 <= (size_t)n) {
        memcpy(changed, bytes, (size_t)n);
        double z = 0.125, p[3] = {NAN, NAN, NAN};
        memcpy(changed + first_xyz + 16, &z, 8); /* little-endian hosts (the tests' own) */
        repair_checksum(changed, (size_t)n);
        CHECK_STATUS(geob_form_load_buffer(changed, (size_t)n, "moved.form", &back), GEOB_OK, NULL);
        if (back)
            memcpy(p,
                   geob_mesh_coords(geob_fill_mesh(geob_form_fill(back))) +
                       3 * geob_mesh_n_verts(plane),
                   sizeof p);
        CHECK(back && p[2] == 0.125,
              "a stored patch vertex moved to z = 0.125: the loaded fill "
              "has it there (%g): read, not made again",
              back ? p[2] : NAN);
        geob_form_free(back);
        back = NULL;

        struct {
            size_t at;
            unsigned char value;
            const char *why;
        } damage[] = {
            {rec + 32, 5, "filled = 5"},       /* filled */
            {rec + 24, 7, "joined to loop 7"}, /* partner */
            {rec, 0xff, "do not add up"},      /* n_verts_added */
        };
        for (size_t d = 0; d < sizeof damage / sizeof *damage; d++) {
            memcpy(changed, bytes, (size_t)n);
            if (damage[d].at + 8 > (size_t)n)
                continue;
            memset(changed + damage[d].at, 0, damage[d].at == rec + 32 ? 4 : 8);
            changed[damage[d].at] = damage[d].value;
            repair_checksum(changed, (size_t)n);
            CHECK_STATUS(geob_form_load_buffer(changed, (size_t)n, "damaged_fill.form", &back),
                         GEOB_ECORRUPT, damage[d].why);
            geob_form_free(back);
            back = NULL;
        }
        /* a record for a loop the scan lacks: the block one record longer */
        unsigned char *longer = malloc((size_t)n + 248);
        if (longer) {
            memcpy(longer, bytes, rec + 248);
            memcpy(longer + rec + 248, bytes + rec, (size_t)n - rec); /* the record twice */
            longer[fill_at] = (unsigned char)(n_loops + 1);
            uint64_t payload = read_le(bytes + 16, 8) + 248;
            for (int k = 0; k < 8; k++)
                longer[16 + k] = (unsigned char)(payload >> (8 * k));
            repair_checksum(longer, (size_t)n + 248);
            CHECK_STATUS(geob_form_load_buffer(longer, (size_t)n + 248, "two_loops.form", &back),
                         GEOB_ECORRUPT, "3 loops recorded, the scan has 2");
            geob_form_free(back);
            back = NULL;
            free(longer);
        }

        /* version 1: the same file without its fill block, filled again on load */
        memcpy(changed, bytes, fill_at);
        changed[8] = 1;
        uint64_t payload = fill_at - 64;
        for (int k = 0; k < 8; k++)
            changed[16 + k] = (unsigned char)(payload >> (8 * k));
        repair_checksum(changed, fill_at);
        CHECK_STATUS(geob_form_load_buffer(changed, fill_at, "version1.form", &back), GEOB_OK,
                     NULL);
        CHECK(back && same_fill(built, geob_form_fill(back)) && same_form(form, back),
              "a version 1 file: filled again on load, the same fill as the build's");
        geob_form_free(back);
    }
    free(changed);
    free(bytes);
    remove(path);
    geob_form_free(form);
    geob_mesh_free(plane);
}

static void test_files(void)
{
    printf("-- save, load, damage\n");
    geob_mesh *plane = shape_holed_plane(20, 2.0, 0.5);
    geob_form *form = build(plane, 40, 3, 9);
    if (!form)
        return;
    char path[1024], again[1024];
    snprintf(path, sizeof path, "%s/test_form.form", tmp_dir());
    snprintf(again, sizeof again, "%s/test_form_again.form", tmp_dir());
    CHECK_STATUS(geob_form_save(form, path), GEOB_OK, NULL);
    geob_form *back = NULL;
    CHECK_STATUS(geob_form_load(path, &back), GEOB_OK, NULL);
    CHECK(back && same_form(form, back), "loaded form equals the saved one bit for bit");
    if (back) {
        geob_stress_report r1, r2;
        geob_stress_report_init(&r1);
        geob_stress_report_init(&r2);
        geob_form_report(form, &r1);
        geob_form_report(back, &r2);
        CHECK(r1.stress == r2.stress && r1.iterations == r2.iterations &&
                  geob_mesh_n_verts(geob_form_mesh(back)) == geob_mesh_n_verts(plane) &&
                  geob_form_check_mesh(back, plane) == GEOB_OK,
              "its report and its mesh too");
        CHECK_STATUS(geob_form_save(back, again), GEOB_OK, NULL);
        long n1, n2;
        unsigned char *b1 = slurp(path, &n1), *b2 = slurp(again, &n2);
        CHECK(n1 > 64 && n1 == n2 && memcmp(b1, b2, (size_t)n1) == 0,
              "saving the loaded form gives the same %ld bytes", n1);
        free(b1);
        free(b2);
    }
    geob_form_free(back);

    long n;
    unsigned char *bytes = slurp(path, &n);
    const long cuts[] = {0, 5, 40, 64, 100, n / 2, n - 1};
    for (size_t c = 0; c < sizeof cuts / sizeof *cuts; c++) {
        geob_form *f = NULL;
        geob_status st = geob_form_load_buffer(bytes, (size_t)cuts[c], "cut.form", &f);
        const char *msg = geob_errmsg();
        CHECK(st == GEOB_ECORRUPT && !f && strstr(msg, "cut.form") &&
                  (strstr(msg, "truncated") || strstr(msg, "not a geobound form")),
              "cut after %ld of %ld bytes: %s", cuts[c], n, msg);
    }
    unsigned char *damaged = malloc((size_t)n);
    memcpy(damaged, bytes, (size_t)n);
    damaged[n / 2] ^= 0x10;
    geob_form *f = NULL;
    CHECK_STATUS(geob_form_load_buffer(damaged, (size_t)n, "flip.form", &f), GEOB_ECORRUPT,
                 "checksum mismatch");
    memcpy(damaged, bytes, (size_t)n);
    damaged[40] ^= 0x01; /* the face count */
    CHECK_STATUS(geob_form_load_buffer(damaged, (size_t)n, "count.form", &f), GEOB_ECORRUPT,
                 "disagree with the payload size");
    memcpy(damaged, bytes, (size_t)n);
    damaged[8] = 3; /* version 3 */
    CHECK_STATUS(geob_form_load_buffer(damaged, (size_t)n, "new.form", &f), GEOB_ECORRUPT,
                 "version 3 is newer");
    memcpy(damaged, "GEOBMESH", 8);
    CHECK_STATUS(geob_form_load_buffer(damaged, (size_t)n, "foreign.bin", &f), GEOB_ECORRUPT,
                 "not a geobound form file");
    CHECK_STATUS(geob_form_load_buffer(bytes, (size_t)n + 0, "ok.form", &f), GEOB_OK, NULL);
    geob_form_free(f);
    CHECK_STATUS(geob_form_load("/nonexistent/dir/x.form", &f), GEOB_EIO, "cannot open");

    /* a failed save leaves the old file as it was */
    char dir_path[1024];
    snprintf(dir_path, sizeof dir_path, "%s/no_such_dir/x.form", tmp_dir());
    CHECK_STATUS(geob_form_save(form, dir_path), GEOB_EIO, "no_such_dir");
    size_t k, failures = 0;
    for (k = 1; k < 20; k++) {
        geob_alloc_fail_after(k);
        geob_status st = geob_form_save(form, path);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        failures += st == GEOB_ENOMEM;
    }
    long n_after;
    unsigned char *after = slurp(path, &n_after);
    CHECK(failures == k - 1 && n_after == n && memcmp(after, bytes, (size_t)n) == 0,
          "save with allocations 1..%zu failing: GEOB_ENOMEM each, the file unchanged", k - 1);
    free(after);

    geob_form *g = NULL;
    CHECK_ALLOC_FAILURES("load", 400, 10, g = NULL,
                         geob_form_load_buffer(bytes, (size_t)n, "alloc.form", &g), !g,
                         geob_form_free(g));
    free(bytes);
    free(damaged);
    remove(again);
    remove(path);
    geob_form_free(form);

    geob_mesh *other = shape_holed_plane(20, 2.5, 0.5);
    geob_form *pf = build(plane, 40, 3, 9);
    CHECK_STATUS(geob_form_check_mesh(pf, other), GEOB_EMISMATCH, "differs at vertex 0");
    geob_form_free(pf);
    geob_mesh_free(other);
    geob_mesh_free(plane);
}

static void test_determinism_and_options(void)
{
    printf("-- determinism, options, cancel\n");
    geob_mesh *plane = shape_holed_plane(24, 2.0, 0.5);
    geob_form *a = build(plane, 50, 3, 4), *b = build(plane, 50, 3, 4), *c = build(plane, 50, 3, 5);
    CHECK(a && b && same_form(a, b), "same seed and threads: the same form bit for bit");
    CHECK(a && c && !same_form(a, c), "another seed: another form");
    /* and the same file, byte for byte, which records the thread count used */
    char path_a[512], path_b[512];
    snprintf(path_a, sizeof path_a, "%s/repro_a.form", tmp_dir());
    snprintf(path_b, sizeof path_b, "%s/repro_b.form", tmp_dir());
    if (a && b) {
        CHECK_STATUS(geob_form_save(a, path_a), GEOB_OK, NULL);
        CHECK_STATUS(geob_form_save(b, path_b), GEOB_OK, NULL);
        void *bytes_a = NULL, *bytes_b = NULL;
        size_t len_a = 0, len_b = 0;
        geob_read_file(path_a, &bytes_a, &len_a);
        geob_read_file(path_b, &bytes_b, &len_b);
        CHECK(bytes_a && bytes_b && len_a == len_b && memcmp(bytes_a, bytes_b, len_a) == 0,
              "two builds of the same inputs, seed and threads save the same %zu bytes", len_a);
        geob_free(bytes_a);
        geob_free(bytes_b);
        geob_form_options used;
        geob_form_options_init(&used);
        geob_form_options_used(a, &used);
        CHECK(used.n_threads == 2, "the form records the threads it used: %d", used.n_threads);
        geob_form_options dflt;
        geob_form_options_init(&dflt);
        dflt.n_samples = 50;
        geob_form *d = NULL;
        if (geob_form_build(plane, &dflt, &d) == GEOB_OK) {
            geob_form_options_used(d, &used);
            CHECK(used.n_threads >= 1, "a default build (n_threads = 0) records the %d it used",
                  used.n_threads);
        }
        geob_form_free(d);
        unlink(path_a);
        unlink(path_b);
    }
    geob_form_free(a);
    geob_form_free(b);
    geob_form_free(c);

    geob_form_options o;
    geob_form *f = NULL;
    geob_form_options_init(&o);
    o.dim = 0;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_EINVAL, "dim = 0, must be 1..16");
    geob_form_options_init(&o);
    o.n_samples = 1;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_EINVAL, "n_samples = 1");
    geob_form_options_init(&o);
    o.solver = (geob_solver)7;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_EINVAL, "solver = 7");
    geob_form_options_init(&o);
    o.progress_interval = -1;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_EINVAL,
                 "form options: progress_interval = -1");
    geob_form_options_init(&o);
    o.memory_limit = 1000;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_ELIMIT, "over the limit");
    geob_form_options_init(&o);
    o.n_samples = 60;
    o.progress = test_stop_at_stage;
    o.progress_user = &(geob_stage){GEOB_STAGE_LSMDS};
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_ECANCELED, "building the form");
    CHECK(f == NULL, "nothing made when canceled");
    geob_mesh_free(plane);
}

/* The stress of the form's coordinates against dissimilarities from exact (or fast
 * marching) runs, each pair the mean of both ends with the smaller weight. */
static double stress_against(const geob_mesh *mesh, const geob_form *form, int exact)
{
    size_t n = geob_form_n_samples(form), nv = geob_mesh_n_verts(mesh);
    const geob_id *s = geob_form_samples(form);
    double *row = malloc(nv * sizeof *row), *delta = malloc(n * n * sizeof *delta);
    double *w = malloc(n * n * sizeof *w);
    uint32_t *m = malloc(nv * sizeof *m), *mh = malloc(nv * sizeof *mh);
    geob_exact_workspace *ews = NULL;
    geob_fmm_workspace *fws = NULL;
    geob_exact_workspace_create(mesh, &ews);
    geob_fmm_workspace_create(mesh, &fws);
    for (size_t i = 0; i < n; i++) {
        test_distance(mesh, s[i], exact, NULL, fws, ews, row, m, mh);
        for (size_t j = 0; j < n; j++) {
            delta[i * n + j] = i == j ? 0 : row[s[j]];
            w[i * n + j] = i == j ? 0 : 1.0 - (double)mh[s[j]] / m[s[j]];
        }
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            delta[i * n + j] = delta[j * n + i] = 0.5 * (delta[i * n + j] + delta[j * n + i]);
            w[i * n + j] = w[j * n + i] = fmin(w[i * n + j], w[j * n + i]);
        }
    double e = NAN;
    geob_stress(delta, w, n, n, geob_form_dim(form), geob_form_coords(form), GEOB_KERNEL_AUTO, 1,
                &e, NULL);
    geob_exact_workspace_free(ews);
    geob_fmm_workspace_free(fws);
    free(row);
    free(delta);
    free(w);
    free(m);
    free(mh);
    return e;
}

static void test_exact_geodesics(void)
{
    printf("-- a form built on exact geodesics\n");
    geob_mesh *plane = shape_holed_plane(20, 2.0, 0.5);
    geob_form_options o;
    geob_form_options_init(&o);
    CHECK(o.geodesics == GEOB_GEODESICS_FMM, "builds default to fast marching");
    o.n_samples = 40;
    o.seed = 9;
    o.n_threads = 2;
    o.geodesics = GEOB_GEODESICS_EXACT;
    geob_form *form = NULL, *back = NULL;
    CHECK_STATUS(geob_form_build(plane, &o, &form), GEOB_OK, NULL);
    if (!form) {
        geob_mesh_free(plane);
        return;
    }
    geob_stress_report r;
    geob_stress_report_init(&r);
    geob_form_report(form, &r);
    double e_exact = stress_against(plane, form, 1), e_fmm = stress_against(plane, form, 0);
    CHECK(fabs(e_exact - r.stress) <= 1e-9 * r.stress && fabs(e_fmm - r.stress) > 1e-6 * r.stress,
          "its dissimilarities are the exact distances: the stress of its coordinates against "
          "them %.10g equals the report's %.10g (against fast marching: %.10g)",
          e_exact, r.stress, e_fmm);
    char path[1024];
    snprintf(path, sizeof path, "%s/test_form_exact.form", tmp_dir());
    CHECK_STATUS(geob_form_save(form, path), GEOB_OK, NULL);
    CHECK_STATUS(geob_form_load(path, &back), GEOB_OK, NULL);
    geob_form_options used;
    geob_form_options_init(&used);
    if (back)
        geob_form_options_used(back, &used);
    CHECK(back && same_form(form, back) && used.geodesics == GEOB_GEODESICS_EXACT,
          "saved and loaded: the same form, its options say exact geodesics (%d)",
          (int)used.geodesics);
    /* byte 60 of the options block holds the kind; a file with 0 there (older) is fmm */
    long size;
    unsigned char *bytes = slurp(path, &size);
    long at = (long)options_at(bytes, size) + 60;
    CHECK(size > 0 && bytes[at] == 1, "the file stores the kind at options byte 60 (%d)",
          size > 0 ? bytes[at] : -1);
    geob_form_free(back);
    back = NULL;
    if (size > 0) {
        bytes[at] = 0;
        repair_checksum(bytes, (size_t)size);
        CHECK_STATUS(geob_form_load_buffer(bytes, (size_t)size, "old.form", &back), GEOB_OK, NULL);
        if (back)
            geob_form_options_used(back, &used);
        CHECK(back && used.geodesics == GEOB_GEODESICS_FMM, "0 there reads as fast marching (%d)",
              (int)used.geodesics);
        geob_form_free(back);
        back = NULL;
        bytes[at] = 9;
        repair_checksum(bytes, (size_t)size);
        CHECK_STATUS(geob_form_load_buffer(bytes, (size_t)size, "bad.form", &back), GEOB_ECORRUPT,
                     "geodesics = 9");
    }
    free(bytes);
    unlink(path);
    geob_form_free(form);
    geob_form *f = NULL;
    geob_form_options_init(&o);
    o.geodesics = (geob_geodesics)5;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_EINVAL,
                 "form options: geodesics = 5, must be GEOB_GEODESICS_FMM or GEOB_GEODESICS_EXACT");
    CHECK(f == NULL, "nothing made");
    geob_mesh_free(plane);
}

static void test_blas_threads(void)
{
    printf("-- n_threads bounds OpenBLAS\n");
    if (!test_openblas_threads()) {
        printf("  (not OpenBLAS: skipped)\n");
        return;
    }
    int before = test_openblas_set_threads(3);
    geob_mesh *plane = shape_holed_plane(16, 2.0, 0.5);
    geob_form_options o;
    geob_form_options_init(&o);
    o.n_samples = 40;
    o.n_threads = 1;
    o.progress = test_openblas_seen;
    int most = 0;
    o.progress_user = &most;
    geob_form *f = NULL;
    CHECK_STATUS(geob_form_build(plane, &o, &f), GEOB_OK, "");
    CHECK(most == 1, "n_threads = 1: OpenBLAS ran 1 thread during the build, not %d", most);
    CHECK(test_openblas_threads() == 3, "and the program's 3 are back after it: %d",
          test_openblas_threads());
    geob_form_free(f);
    geob_mesh_free(plane);
    test_openblas_set_threads(before);
}

int main(void)
{
    test_blas_threads();
    test_developable();
    test_sphere();
    test_files();
    test_stored_fill();
    test_determinism_and_options();
    test_exact_geodesics();
    return check_report("test_form");
}
