/*
 * Numbers under a locale whose decimal point is a comma, as a Qt or GTK program sets
 * with setlocale(LC_ALL, ""): the readers (PLY, OFF, OBJ, STL) take "1.5" as 1.5, the
 * ASCII PLY writer writes the same bytes as in the "C" locale and they read back bit
 * for bit, messages and the PNG's colour bar print '.', and the caller's locale (the
 * process's, or a thread's own from uselocale) is as it was after every call.
 *
 * The locale: the first of a few comma locales that setlocale accepts; if none is
 * installed, de_DE.UTF-8 is compiled from the system's locale sources (Debian's
 * `locales`, which cmake/install-deps.sh installs) with localedef into GEOB_TEST_TMP
 * and found through LOCPATH, no root needed. Without either the test says so and
 * exits 77, which CTest reports as skipped.
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"
#include "geobound.h"

#include <locale.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmp_dir[1024];

static int comma_locale_active(void)
{
    const struct lconv *lc = localeconv();
    return lc && strcmp(lc->decimal_point, ",") == 0;
}

/* Switch the process to a comma locale; its name, or NULL if none can be had. */
static const char *set_comma_locale(void)
{
    static const char *const names[] = {"de_DE.UTF-8", "de_DE.utf8",  "fr_FR.UTF-8",
                                        "fr_FR.utf8",  "nl_NL.UTF-8", "es_ES.UTF-8",
                                        "it_IT.UTF-8", "ru_RU.UTF-8", "de_DE"};
    for (size_t k = 0; k < sizeof names / sizeof *names; k++)
        if (setlocale(LC_ALL, names[k]) && comma_locale_active())
            return names[k];
    /* none installed: compile one where the tests write, once */
    char dir[1200], target[1300], cmd[3000];
    snprintf(dir, sizeof dir, "%s/locale", tmp_dir);
    snprintf(target, sizeof target, "%s/de_DE.UTF-8", dir);
    struct stat sb;
    if (stat(target, &sb) != 0) {
        mkdir(dir, 0755);
        snprintf(cmd, sizeof cmd, "localedef -i de_DE -f UTF-8 '%s' >/dev/null 2>&1", target);
        printf("     no comma locale installed; compiling one: %s\n", cmd);
        if (system(cmd) != 0)
            printf("     localedef failed (are Debian's locales installed?)\n");
    }
    setenv("LOCPATH", dir, 1);
    if (setlocale(LC_ALL, "de_DE.UTF-8") && comma_locale_active())
        return "de_DE.UTF-8 (compiled into GEOB_TEST_TMP/locale)";
    setlocale(LC_ALL, "C");
    return NULL;
}

static geob_status read_text(const char *text, const char *name, geob_mesh **m)
{
    return geob_mesh_read_buffer(text, strlen(text), name, NULL, m);
}

/* A triangle whose coordinates have fractions: x of vertex 1 is 1.5. */
static const double tri_xyz[9] = {0.0, -0.25, 0.125, 1.5, 2.0e-3, -3.75, 0.5, 1.25e2, 6.0};

static void check_triangle(const char *text, const char *name)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(read_text(text, name, &m), GEOB_OK, NULL);
    if (!m)
        return;
    int same = geob_mesh_n_verts(m) == 3 && geob_mesh_n_faces(m) == 1 &&
               memcmp(geob_mesh_coords(m), tri_xyz, sizeof tri_xyz) == 0;
    CHECK(same,
          "%s: 3 vertices, 1 face, coordinates 1.5, -0.25, 2e-3 ... read exactly "
          "(vertex 1 x = %.17g)",
          name, geob_mesh_n_verts(m) > 1 ? geob_mesh_coords(m)[3] : 0.0);
    geob_mesh_free(m);
}

static void test_readers(void)
{
    printf("-- the readers\n");
    check_triangle("ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
                   "property double y\nproperty double z\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n"
                   "0.0 -0.25 0.125\n1.5 2.0e-3 -3.75\n0.5 1.25e2 6\n3 0 1 2\n",
                   "comma.ply");
    check_triangle("OFF\n3 1 0\n0.0 -0.25 0.125\n1.5 2.0e-3 -3.75\n0.5 1.25e2 6\n3 0 1 2\n",
                   "comma.off");
    check_triangle("v 0.0 -0.25 0.125\nv 1.5 2.0e-3 -3.75\nv 0.5 1.25e2 6\nf 1 2 3\n", "comma.obj");
    check_triangle("solid t\nfacet normal 0.0 0.5 -0.5\nouter loop\nvertex 0.0 -0.25 0.125\n"
                   "vertex 1.5 2.0e-3 -3.75\nvertex 0.5 1.25e2 6\nendloop\nendfacet\n"
                   "endsolid t\n",
                   "comma.stl");
    /* what the comma locale would take: "1,5" is not a number to the library */
    geob_mesh *m = NULL;
    CHECK_STATUS(read_text("OFF\n3 1 0\n0 0 0\n1,5 0 0\n0 1 0\n3 0 1 2\n", "decimal.off", &m),
                 GEOB_EPARSE, "decimal.off: line 4: vertex 1: '1,5' is not a number");
    geob_mesh_free(m);
}

/* Where a test writes its file under each locale: locale_c_PID.EXT, locale_comma_PID.EXT. */
static void locale_paths(const char *ext, char *in_c, char *in_comma, size_t size)
{
    snprintf(in_c, size, "%s/locale_c_%ld.%s", tmp_dir, (long)getpid(), ext);
    snprintf(in_comma, size, "%s/locale_comma_%ld.%s", tmp_dir, (long)getpid(), ext);
}

/* A check that the two files hold the same bytes, saying `what` and their sizes; the
 * comma one's text (free it), or NULL. */
static char *check_same_bytes(const char *in_c, const char *in_comma, const char *what)
{
    size_t na, nb;
    char *a = test_slurp(in_c, &na), *b = test_slurp(in_comma, &nb);
    CHECK(a && b && na == nb && memcmp(a, b, na) == 0, "%s (%zu and %zu bytes)", what, na, nb);
    free(a);
    return b;
}

static geob_status write_ascii(const geob_mesh *mesh, const char *path, const double *scalar)
{
    geob_ply_options o;
    geob_ply_options_init(&o);
    o.ascii = 1;
    const char *names[1] = {"value"};
    const double *scalars[1] = {scalar};
    o.n_scalars = 1;
    o.scalar_names = names;
    o.scalars = scalars;
    return geob_mesh_write_ply(mesh, path, &o);
}

static void test_writer(const char *comma)
{
    printf("-- the ASCII PLY writer\n");
    /* coordinates no short decimal holds: every digit of %.17g matters */
    geob_mesh *grid = shape_grid(4, 3, 1.0 / 3.0, 0.7, 0.1, 1, 7);
    size_t n = geob_mesh_n_verts(grid);
    double *value = malloc(n * sizeof *value);
    for (size_t v = 0; v < n; v++)
        value[v] = 0.1 * (double)v - 1e-300;
    char in_c[1300], in_comma[1300];
    locale_paths("ply", in_c, in_comma, sizeof in_c);
    setlocale(LC_ALL, "C");
    CHECK_STATUS(write_ascii(grid, in_c, value), GEOB_OK, NULL);
    setlocale(LC_ALL, comma);
    CHECK_STATUS(write_ascii(grid, in_comma, value), GEOB_OK, NULL);
    char *b = check_same_bytes(in_c, in_comma,
                               "the file written under the comma locale is byte for byte the "
                               "one written under \"C\"");
    CHECK(b && !strchr(b, ','), "no comma in it");
    char want[64];
    geob_snprintf_c(want, sizeof want, "\n%.17g ", geob_mesh_coords(grid)[3]);
    CHECK(b && strstr(b, want), "vertex 1 is written as '%s'", want + 1);
    free(b);
    geob_mesh *back = NULL;
    CHECK_STATUS(geob_mesh_read(in_comma, NULL, &back), GEOB_OK, NULL);
    if (back) {
        int same =
            geob_mesh_n_verts(back) == n &&
            memcmp(geob_mesh_coords(back), geob_mesh_coords(grid), 3 * n * sizeof(double)) == 0 &&
            geob_mesh_n_faces(back) == geob_mesh_n_faces(grid) &&
            memcmp(geob_mesh_faces(back), geob_mesh_faces(grid),
                   3 * geob_mesh_n_faces(grid) * sizeof(geob_id)) == 0;
        CHECK(same,
              "read back under the comma locale: %zu vertices and %zu faces equal bit for "
              "bit",
              n, geob_mesh_n_faces(grid));
    }
    CHECK(comma_locale_active(), "the program's locale still has the comma after the calls");
    geob_mesh_free(back);
    remove(in_c);
    remove(in_comma);
    free(value);
    geob_mesh_free(grid);
}

static void test_messages_and_png(const char *comma)
{
    printf("-- messages and the PNG's colour bar\n");
    char text[64];
    snprintf(text, sizeof text, "%.2f", 1.5);
    CHECK(strcmp(text, "1,50") == 0, "the locale bites: printf writes 1.5 as '%s'", text);
    char *end;
    double v = strtod("1.5", &end);
    CHECK(v == 1.0 && *end == '.', "and strtod stops at the '.' of \"1.5\" (%g)", v);
    v = geob_strtod_c("1.5", &end);
    geob_snprintf_c(text, sizeof text, "%.2f", 1.5);
    CHECK(v == 1.5 && *end == '\0' && strcmp(text, "1.50") == 0,
          "geob_strtod_c reads 1.5, "
          "geob_snprintf_c writes '%s'",
          text);

    geob_mesh *sphere = shape_icosphere(2, 1.0);
    size_t n = geob_mesh_n_verts(sphere);
    uint8_t *rgb = calloc(3 * n, 1);
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = o.height = 64;
    o.bar_label = "distance";
    o.bar_lo = 0.5;
    o.bar_hi = 0.25;
    CHECK_STATUS(geob_render_png(sphere, rgb, "/nonexistent/x.png", &o), GEOB_EINVAL,
                 "bar_lo = 0.5 is above bar_hi = 0.25");
    o.bar_lo = 0.125;
    o.bar_hi = 2.75;
    char in_c[1300], in_comma[1300];
    locale_paths("png", in_c, in_comma, sizeof in_c);
    setlocale(LC_ALL, "C");
    CHECK_STATUS(geob_render_png(sphere, rgb, in_c, &o), GEOB_OK, NULL);
    setlocale(LC_ALL, comma);
    CHECK_STATUS(geob_render_png(sphere, rgb, in_comma, &o), GEOB_OK, NULL);
    free(check_same_bytes(in_c, in_comma,
                          "the picture with a bar from 0.125 to 2.75 is the same bytes under "
                          "both locales"));
    remove(in_c);
    remove(in_comma);
    free(rgb);
    geob_mesh_free(sphere);
}

/* A thread with its own comma locale (uselocale), not the process's. */
typedef struct thread_case {
    locale_t comma;
    int comma_seen, read_ok, restored;
} thread_case;

static void *thread_read(void *arg)
{
    thread_case *tc = arg;
    uselocale(tc->comma);
    tc->comma_seen = comma_locale_active();
    geob_mesh *m = NULL;
    const char *off = "OFF\n3 1 0\n0.0 -0.25 0.125\n1.5 2.0e-3 -3.75\n0.5 1.25e2 6\n3 0 1 2\n";
    tc->read_ok = geob_mesh_read_buffer(off, strlen(off), "thread.off", NULL, &m) == GEOB_OK &&
                  memcmp(geob_mesh_coords(m), tri_xyz, sizeof tri_xyz) == 0;
    tc->restored = uselocale((locale_t)0) == tc->comma;
    geob_mesh_free(m);
    return NULL;
}

static void test_thread_locale(const char *name)
{
    printf("-- a thread's own locale\n");
    /* a copy of the process's comma locale (newlocale under LOCPATH leaks in glibc), then
     * the process back to "C", so that only the thread has the comma */
    setlocale(LC_ALL, name);
    thread_case tc = {duplocale(LC_GLOBAL_LOCALE), 0, 0, 0};
    setlocale(LC_ALL, "C");
    if (!tc.comma) {
        CHECK(0, "duplocale of %s", name);
        return;
    }
    pthread_t t;
    pthread_create(&t, NULL, thread_read, &tc);
    pthread_join(t, NULL);
    CHECK(tc.comma_seen && tc.read_ok && tc.restored && !comma_locale_active(),
          "a thread under uselocale(its own comma locale: %d) reads 1.5 exactly (%d), and its "
          "locale is its own again after the call (%d); the process's stays \"C\"",
          tc.comma_seen, tc.read_ok, tc.restored);
    freelocale(tc.comma);
}

int main(void)
{
    const char *dir = getenv("GEOB_TEST_TMP");
    snprintf(tmp_dir, sizeof tmp_dir, "%s", dir && *dir ? dir : "/tmp");
    const char *comma = set_comma_locale();
    if (!comma) {
        printf("SKIPPED: no locale with a decimal comma is installed or can be compiled "
               "(install Debian's locales, or run cmake/install-deps.sh)\n");
        return 77;
    }
    printf("-- under %s (decimal point '%s')\n", comma, localeconv()->decimal_point);
    char name[64];
    snprintf(name, sizeof name, "%s", setlocale(LC_ALL, NULL));
    test_readers();
    test_writer(name);
    test_messages_and_png(name);
    test_thread_locale(name);
    return check_report("test_locale");
}
