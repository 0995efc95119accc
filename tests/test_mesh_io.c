/*
 * Mesh input and output: the PLY, OFF, OBJ and STL readers and the PLY writer.
 *
 * Round trips (PLY written as ASCII and as binary, read back bit for bit), small OFF
 * and OBJ texts against the arrays they describe, a cube in ASCII and binary STL welded
 * into the vertices a plain search finds, binary PLY of both byte orders and
 * of float, double and integer coordinates, polygons fan-triangulated, every parse
 * error and every content error provoked with its message checked for the place (line
 * or byte, vertex or face), keep_invalid listing the problems, the writer's options
 * and its failures (the old file stays), allocation failure at every allocation, and
 * the real meshes of ../shared when present.
 */
#include "check.h"
#include "core/core.h"
#include "shapes.h"
#include "util.h"

#include "geobound.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- helpers ------------------------------------------------------------ */

static const char *tmp_dir(void)
{
    const char *d = getenv("GEOB_TEST_TMP");
    return d && *d ? d : "/tmp";
}

static void tmp_path(char *buf, size_t size, const char *name)
{
    snprintf(buf, size, "%s/mesh_io_%ld_%s", tmp_dir(), (long)getpid(), name);
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    size_t n = strlen(text);
    int ok = fwrite(text, 1, n, f) == n;
    return fclose(f) == 0 && ok;
}

/* Files in the temporary directory whose names start with prefix. */
static size_t count_files_with_prefix(const char *prefix)
{
    DIR *dir = opendir(tmp_dir());
    size_t n = 0, len = strlen(prefix);
    struct dirent *e;
    while (dir && (e = readdir(dir)))
        if (strncmp(e->d_name, prefix, len) == 0)
            n++;
    if (dir)
        closedir(dir);
    return n;
}

static geob_mesh_options read_options(geob_mesh_format format, int keep_invalid)
{
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.format = format;
    o.keep_invalid = keep_invalid;
    return o;
}

/* Read a text buffer in a format; the mesh (or NULL) in *mesh. */
static geob_status read_text(const char *text, const char *name, geob_mesh_format format,
                             int keep_invalid, geob_mesh **mesh)
{
    geob_mesh_options o = read_options(format, keep_invalid);
    return geob_mesh_read_buffer(text, strlen(text), name, &o, mesh);
}

/* The mesh has exactly these vertices and faces (compared bit for bit). */
static void check_mesh_equals(const geob_mesh *m, size_t nv, const double *xyz, size_t nf,
                              const geob_id *faces, const char *what)
{
    CHECK(m != NULL, "%s: a mesh was made", what);
    if (!m)
        return;
    CHECK(geob_mesh_n_verts(m) == nv && geob_mesh_n_faces(m) == nf,
          "%s: %zu vertices and %zu faces (want %zu and %zu)", what, geob_mesh_n_verts(m),
          geob_mesh_n_faces(m), nv, nf);
    if (geob_mesh_n_verts(m) != nv || geob_mesh_n_faces(m) != nf)
        return;
    size_t bad_v = SIZE_MAX, bad_f = SIZE_MAX;
    const double *got = geob_mesh_coords(m);
    for (size_t k = 0; k < 3 * nv && bad_v == SIZE_MAX; k++)
        if (memcmp(&got[k], &xyz[k], sizeof(double)) != 0)
            bad_v = k / 3;
    const geob_id *gf = geob_mesh_faces(m);
    for (size_t k = 0; k < 3 * nf && bad_f == SIZE_MAX; k++)
        if (gf[k] != faces[k])
            bad_f = k / 3;
    if (bad_v == SIZE_MAX)
        CHECK(1, "%s: %zu vertices' coordinates equal bit for bit", what, nv);
    else
        CHECK(0,
              "%s: coordinates differ first at vertex %zu: %.17g %.17g %.17g, want %.17g "
              "%.17g %.17g",
              what, bad_v, got[3 * bad_v], got[3 * bad_v + 1], got[3 * bad_v + 2], xyz[3 * bad_v],
              xyz[3 * bad_v + 1], xyz[3 * bad_v + 2]);
    if (bad_f == SIZE_MAX)
        CHECK(1, "%s: %zu faces equal", what, nf);
    else
        CHECK(0, "%s: faces differ first at face %zu: %u %u %u, want %u %u %u", what, bad_f,
              gf[3 * bad_f], gf[3 * bad_f + 1], gf[3 * bad_f + 2], faces[3 * bad_f],
              faces[3 * bad_f + 1], faces[3 * bad_f + 2]);
}

static void check_same_mesh(const geob_mesh *m, const geob_mesh *want, const char *what)
{
    if (!want) {
        CHECK(0, "%s: no reference mesh", what);
        return;
    }
    check_mesh_equals(m, geob_mesh_n_verts(want), geob_mesh_coords(want), geob_mesh_n_faces(want),
                      geob_mesh_faces(want), what);
}

/* The first recorded problem of a kind, or -1. */
static long find_problem(const geob_mesh *m, geob_problem_kind kind, geob_problem *out)
{
    for (size_t k = 0; k < geob_mesh_n_problems(m); k++) {
        geob_mesh_problem(m, k, out);
        if (out->kind == kind)
            return (long)k;
    }
    return -1;
}

/* A binary file under construction. */
typedef struct bytes {
    unsigned char data[8192];
    size_t n;
} bytes;

static void put_text(bytes *b, const char *s)
{
    size_t n = strlen(s);
    memcpy(b->data + b->n, s, n);
    b->n += n;
}

static void put_uint(bytes *b, uint64_t v, size_t n, int big)
{
    for (size_t k = 0; k < n; k++)
        b->data[b->n + (big ? n - 1 - k : k)] = (unsigned char)(v >> (8 * k));
    b->n += n;
}

static void put_f32(bytes *b, float f, int big)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    put_uint(b, u, 4, big);
}

static void put_f64(bytes *b, double d, int big)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    put_uint(b, u, 8, big);
}

static geob_status read_bytes(const bytes *b, const char *name, int keep_invalid, geob_mesh **mesh)
{
    geob_mesh_options o = read_options(GEOB_FORMAT_PLY, keep_invalid);
    return geob_mesh_read_buffer(b->data, b->n, name, &o, mesh);
}

/* A tetrahedron whose coordinates float holds exactly. */
static const double tetra_xyz[12] = {0.5, -1.25, 0, 2.75, 0.125, 0, -0.625, 3.5, 0, 0.25, 0.375, 4};
static const geob_id tetra_faces[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

/* The text, read in `format`, is the tetrahedron (a check saying `what`). */
static void check_reads_tetra(const char *text, const char *name, geob_mesh_format format,
                              const char *what)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(read_text(text, name, format, 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, 4, tetra_xyz, 4, tetra_faces, what);
    geob_mesh_free(m);
}

typedef enum coord_kind { COORD_FLOAT, COORD_DOUBLE } coord_kind;

/* The tetrahedron as binary PLY; `faces_first` puts the face element first, `extras`
 * adds skipped properties and an element of lists. Returns the header's length. */
static size_t tetra_binary(bytes *b, int big, coord_kind coords, int faces_first, int extras)
{
    const char *type = coords == COORD_FLOAT ? "float" : "double";
    char vertex_header[512], face_header[256];
    b->n = 0;
    snprintf(vertex_header, sizeof vertex_header,
             "element vertex 4\nproperty %s x\n%sproperty %s y\nproperty %s z\n%s", type,
             extras ? "property list uchar short junk\n" : "", type, type,
             extras ? "property uint16 quality\nproperty uchar red\n" : "");
    snprintf(face_header, sizeof face_header,
             "element face 4\n%sproperty list uchar int vertex_indices\n%s",
             extras ? "property int8 flags\n" : "", extras ? "property list uint float uv\n" : "");
    put_text(b, "ply\n");
    put_text(b, big ? "format binary_big_endian 1.0\n" : "format binary_little_endian 1.0\n");
    put_text(b, "comment made by test_mesh_io\n");
    put_text(b, faces_first ? face_header : vertex_header);
    if (extras)
        put_text(b, "element edge 2\nproperty list uchar int vertex_pair\nproperty float w\n");
    put_text(b, faces_first ? vertex_header : face_header);
    put_text(b, "end_header\n");
    size_t header = b->n;
    for (int pass = 0; pass < 3; pass++) {
        int what = faces_first ? 2 - pass : pass; /* 0 vertices, 1 edges, 2 faces */
        if (what == 0) {
            for (int v = 0; v < 4; v++) {
                for (int k = 0; k < 3; k++) {
                    if (coords == COORD_FLOAT)
                        put_f32(b, (float)tetra_xyz[3 * v + k], big);
                    else
                        put_f64(b, tetra_xyz[3 * v + k], big);
                    if (k == 0 && extras) {
                        put_uint(b, 2, 1, big);
                        put_uint(b, 0xfffe, 2, big);
                        put_uint(b, 7, 2, big);
                    }
                }
                if (extras) {
                    put_uint(b, 1000, 2, big);
                    put_uint(b, 200, 1, big);
                }
            }
        } else if (what == 1 && extras) {
            for (int e = 0; e < 2; e++) {
                put_uint(b, 2, 1, big);
                put_uint(b, 0, 4, big);
                put_uint(b, 1, 4, big);
                put_f32(b, 0.5f, big);
            }
        } else if (what == 2) {
            for (int f = 0; f < 4; f++) {
                if (extras)
                    put_uint(b, 0xff, 1, big);
                put_uint(b, 3, 1, big);
                for (int k = 0; k < 3; k++)
                    put_uint(b, tetra_faces[3 * f + k], 4, big);
                if (extras) {
                    put_uint(b, 1, 4, big);
                    put_f32(b, 0.25f, big);
                }
            }
        }
    }
    return header;
}

/* ---- PLY writer and round trips --------------------------------------- */

static void test_ply_round_trip(void)
{
    geob_mesh *grid = shape_grid(6, 5, 2.0, 1.5, 0.3, 1, 42);
    geob_mesh *holed = shape_holed_plane(8, 1.0, 0.25);
    CHECK(grid && holed, "round trip: shape_grid and shape_holed_plane made meshes");
    const geob_mesh *meshes[2] = {grid, holed};
    const char *names[2] = {"jittered grid", "holed plane"};
    for (int m = 0; m < 2; m++) {
        if (!meshes[m])
            continue;
        for (int ascii = 0; ascii <= 1; ascii++) {
            char path[512], what[128];
            tmp_path(path, sizeof path, ascii ? "round_ascii.ply" : "round_binary.ply");
            snprintf(what, sizeof what, "%s, %s PLY round trip", names[m],
                     ascii ? "ASCII" : "binary");
            geob_ply_options po;
            geob_ply_options_init(&po);
            po.ascii = ascii;
            CHECK_STATUS(geob_mesh_write_ply(meshes[m], path, &po), GEOB_OK, NULL);
            geob_mesh *back = NULL;
            CHECK_STATUS(geob_mesh_read(path, NULL, &back), GEOB_OK, NULL);
            check_same_mesh(back, meshes[m], what);
            geob_mesh_free(back);

            char *text = test_slurp(path, NULL);
            const char *format = ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
            CHECK(text && strncmp(text, "ply\n", 4) == 0 && strstr(text, format),
                  "%s: the header says '%.*s'", what, (int)strlen(format) - 1, format);
            CHECK(text &&
                      strstr(text, "property double x\nproperty double y\nproperty double z\n"
                                   "element face ") &&
                      strstr(text, "property list uchar int vertex_indices\nend_header\n"),
                  "%s: double x y z and list uchar int vertex_indices", what);
            free(text);
            remove(path);
        }
    }
    /* The defaults: binary, as geob_ply_options_init() says, and NULL options likewise. */
    geob_ply_options po;
    memset(&po, 0xab, sizeof po);
    geob_ply_options_init(&po);
    CHECK(po.struct_size == sizeof po && po.ascii == 0 && po.n_scalars == 0 &&
              po.scalar_names == NULL && po.scalars == NULL && po.rgb == NULL && po.comment == NULL,
          "geob_ply_options_init: binary, no scalars, no colours, no comment");
    if (grid) {
        char path[512];
        tmp_path(path, sizeof path, "null_options.ply");
        CHECK_STATUS(geob_mesh_write_ply(grid, path, NULL), GEOB_OK, NULL);
        char *text = test_slurp(path, NULL);
        CHECK(text && strstr(text, "format binary_little_endian 1.0\n"),
              "NULL ply options write binary little-endian");
        free(text);
        geob_mesh *back = NULL;
        CHECK_STATUS(geob_mesh_read(path, NULL, &back), GEOB_OK, NULL);
        check_same_mesh(back, grid, "NULL ply options round trip");
        geob_mesh_free(back);
        remove(path);
    }

    /* Special values survive too: the writer prints what strtod gives back. */
    const double odd_xyz[9] = {-0.0,
                               1e-310,
                               1.0 / 3.0,
                               6.02214076e23,
                               -2.5e-300,
                               0.1,
                               0.30000000000000004,
                               4.9406564584124654e-324,
                               -1.2345678901234567e150};
    const geob_id odd_face[3] = {0, 1, 2};
    geob_mesh *odd = NULL;
    geob_mesh_options keep = read_options(GEOB_FORMAT_AUTO, 1);
    CHECK_STATUS(geob_mesh_create(3, odd_xyz, 1, odd_face, &keep, &odd), GEOB_OK, NULL);
    for (int ascii = 0; ascii <= 1 && odd; ascii++) {
        char path[512];
        tmp_path(path, sizeof path, "odd.ply");
        geob_ply_options o;
        geob_ply_options_init(&o);
        o.ascii = ascii;
        CHECK_STATUS(geob_mesh_write_ply(odd, path, &o), GEOB_OK, NULL);
        geob_mesh *back = NULL;
        geob_mesh_options ro = read_options(GEOB_FORMAT_AUTO, 1);
        CHECK_STATUS(geob_mesh_read(path, &ro, &back), GEOB_OK, NULL);
        check_mesh_equals(back, 3, odd_xyz, 1, odd_face,
                          ascii ? "-0, subnormals, 1/3, extremes through ASCII PLY"
                                : "-0, subnormals, 1/3, extremes through binary PLY");
        geob_mesh_free(back);
        remove(path);
    }
    geob_mesh_free(odd);
    geob_mesh_free(grid);
    geob_mesh_free(holed);
}

static void test_ply_scalars_and_colours(void)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(geob_mesh_create(4, tetra_xyz, 4, tetra_faces, NULL, &m), GEOB_OK, NULL);
    if (!m)
        return;
    const double dist[4] = {0, 1.0 / 3.0, 2.385, -7.25e-5};
    const double bound[4] = {0.5, 0.25, INFINITY, 1e300};
    const double *scalars[2] = {dist, bound};
    const char *names[2] = {"distance", "rel_bound_2"};
    const uint8_t rgb[12] = {0, 1, 2, 253, 254, 255, 10, 20, 30, 128, 64, 32};
    for (int ascii = 0; ascii <= 1; ascii++) {
        char path[512];
        tmp_path(path, sizeof path, ascii ? "fields_ascii.ply" : "fields_binary.ply");
        geob_ply_options o;
        geob_ply_options_init(&o);
        o.ascii = ascii;
        o.n_scalars = 2;
        o.scalar_names = names;
        o.scalars = scalars;
        o.rgb = rgb;
        o.comment = "distances from vertex 0, by test_mesh_io";
        CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_OK, NULL);
        size_t size = 0;
        char *text = test_slurp(path, &size);
        const char *want_header =
            "comment distances from vertex 0, by test_mesh_io\n"
            "element vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
            "property double distance\nproperty double rel_bound_2\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
        char *header_at = text ? strstr(text, want_header) : NULL;
        CHECK(header_at != NULL,
              "%s PLY: header has the comment, x y z, distance, rel_bound_2, "
              "red green blue in order",
              ascii ? "ASCII" : "binary");
        if (header_at && ascii) {
            /* Parse the first two vertex lines back. */
            char *line = header_at + strlen(want_header);
            for (int v = 0; v < 2; v++) {
                double got[5];
                unsigned c[3];
                char *p = line;
                for (int k = 0; k < 5; k++)
                    got[k] = strtod(p, &p);
                for (int k = 0; k < 3; k++)
                    c[k] = (unsigned)strtoul(p, &p, 10);
                CHECK(got[0] == tetra_xyz[3 * v] && got[3] == dist[v] && got[4] == bound[v] &&
                          c[0] == rgb[3 * v] && c[1] == rgb[3 * v + 1] && c[2] == rgb[3 * v + 2] &&
                          *p == '\n',
                      "ASCII PLY vertex %d: x %.17g distance %.17g bound %.17g colour %u %u %u", v,
                      got[0], got[3], got[4], c[0], c[1], c[2]);
                line = p + 1;
            }
        } else if (header_at) {
            /* Records: x y z and two scalars as doubles and 3 colour bytes, 43 bytes per
             * vertex; a face is a count byte and 3 ints, 13 bytes. */
            const unsigned char *body = (const unsigned char *)header_at + strlen(want_header);
            size_t body_size = size - (size_t)((const char *)body - text);
            CHECK(body_size == 4 * 43 + 4 * 13, "binary PLY body: %zu bytes (want 4 x 43 + 4 x 13)",
                  body_size);
            if (body_size == 4 * 43 + 4 * 13) {
                uint64_t bits = 0;
                for (int k = 7; k >= 0; k--)
                    bits = bits << 8 | body[43 + 24 + k];
                double d;
                memcpy(&d, &bits, sizeof d);
                const unsigned char *c = body + 43 + 40;
                CHECK(d == dist[1] && c[0] == 253 && c[1] == 254 && c[2] == 255,
                      "binary PLY vertex 1: distance %.17g (want 1/3), colour %u %u %u, "
                      "little-endian",
                      d, c[0], c[1], c[2]);
                const unsigned char *f3 = body + 4 * 43 + 3 * 13;
                CHECK(f3[0] == 3 && f3[1] == 1 && f3[5] == 2 && f3[9] == 3 && f3[2] == 0,
                      "binary PLY face 3: count 3, indices 1 2 3 as little-endian int");
            }
        }
        free(text);
        /* The reader skips the extra properties and reads the same mesh. */
        geob_mesh *back = NULL;
        CHECK_STATUS(geob_mesh_read(path, NULL, &back), GEOB_OK, NULL);
        check_same_mesh(back, m,
                        ascii ? "ASCII PLY with scalars and colours read back"
                              : "binary PLY with scalars and colours read back");
        geob_mesh_free(back);
        remove(path);
    }
    geob_mesh_free(m);
}

static void test_ply_options_refused(void)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(geob_mesh_create(4, tetra_xyz, 4, tetra_faces, NULL, &m), GEOB_OK, NULL);
    if (!m)
        return;
    char path[512];
    tmp_path(path, sizeof path, "refused.ply");
    const double values[4] = {1, 2, 3, 4};
    const double *scalars[2] = {values, values};
    struct {
        const char *a, *b;
        size_t n;
        const char *needle;
    } cases[] = {
        {"", NULL, 1, "scalar_names[0] is empty"},
        {"x", NULL, 1, "scalar_names[0] = \"x\" is taken"},
        {"dist", "green", 2, "scalar_names[1] = \"green\" is taken"},
        {"a-b", NULL, 1, "scalar_names[0] = \"a-b\" has a character outside [A-Za-z0-9_]"},
        {"with space", NULL, 1, "outside [A-Za-z0-9_]"},
        {"d", "d", 2, "scalar_names[1] = \"d\" repeats scalar_names[0]"},
        {"d", NULL, 2, "scalar_names[1] is NULL"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        const char *names[2] = {cases[k].a, cases[k].b};
        geob_ply_options o;
        geob_ply_options_init(&o);
        o.n_scalars = cases[k].n;
        o.scalar_names = names;
        o.scalars = scalars;
        CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL, cases[k].needle);
    }
    geob_ply_options o;
    geob_ply_options_init(&o);
    o.n_scalars = 1;
    CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL, "scalar_names is NULL");
    const char *one[1] = {"dist"};
    o.scalar_names = one;
    CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL,
                 "n_scalars = 1 but scalars is NULL");
    const double *null_values[1] = {NULL};
    o.scalars = null_values;
    CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL, "scalars[0] (\"dist\") is NULL");
    geob_ply_options_init(&o);
    o.comment = "two\nlines";
    CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL, "comment has a line break");
    o.struct_size = 0;
    CHECK_STATUS(geob_mesh_write_ply(m, path, &o), GEOB_EINVAL, "ply options: struct_size = 0");
    CHECK_STATUS(geob_mesh_write_ply(NULL, path, NULL), GEOB_EINVAL, "mesh is NULL");
    CHECK_STATUS(geob_mesh_write_ply(m, NULL, NULL), GEOB_EINVAL, "path is NULL");
    struct stat sb;
    CHECK(stat(path, &sb) != 0, "refused writes left no file at %s", path);
    geob_mesh_free(m);
}

static void test_ply_write_failures(void)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(geob_mesh_create(4, tetra_xyz, 4, tetra_faces, NULL, &m), GEOB_OK, NULL);
    if (!m)
        return;
    char prefix[256], path[512], dir_path[512];
    snprintf(prefix, sizeof prefix, "mesh_io_%ld_", (long)getpid());

    /* No such directory: nothing is made. */
    snprintf(path, sizeof path, "%s/no_such_dir_%ld/out.ply", tmp_dir(), (long)getpid());
    CHECK_STATUS(geob_mesh_write_ply(m, path, NULL), GEOB_EIO, "no_such_dir");
    CHECK(strstr(geob_errmsg(), "No such file or directory") != NULL,
          "the message gives the system's reason: \"%s\"", geob_errmsg());

    /* The target is a directory: the temporary is made and written, the rename fails,
     * the temporary goes and the directory stays. */
    tmp_path(dir_path, sizeof dir_path, "target_dir.ply");
    CHECK(mkdir(dir_path, 0755) == 0 || errno == EEXIST, "made the directory %s", dir_path);
    size_t before = count_files_with_prefix(prefix);
    CHECK_STATUS(geob_mesh_write_ply(m, dir_path, NULL), GEOB_EIO, "target_dir.ply");
    struct stat sb;
    CHECK(stat(dir_path, &sb) == 0 && S_ISDIR(sb.st_mode), "the directory is still there");
    CHECK(count_files_with_prefix(prefix) == before,
          "no temporary left beside it (%zu files "
          "named %s*, %zu before)",
          count_files_with_prefix(prefix), prefix, before);
    rmdir(dir_path);

    /* An old file survives a failed write, with each allocation of the writer failing
     * in turn. (The writer allocates before it makes its temporary, so the failure after
     * the temporary exists is the rename above.) */
    tmp_path(path, sizeof path, "keep_old.ply");
    const char *old = "old contents\n";
    CHECK(write_file(path, old), "wrote the old file %s", path);
    chmod(path, 0640);
    size_t n_failed = 0;
    geob_status st = GEOB_ENOMEM;
    for (size_t k = 1; k < 100 && st == GEOB_ENOMEM; k++) {
        before = count_files_with_prefix(prefix);
        geob_alloc_fail_after(k);
        st = geob_mesh_write_ply(m, path, NULL);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        n_failed++;
        char *text = test_slurp(path, NULL);
        CHECK(st == GEOB_ENOMEM && text && strcmp(text, old) == 0 &&
                  count_files_with_prefix(prefix) == before,
              "writer with allocation %zu failing: %s (\"%s\"), old file intact, no temporary left",
              k, geob_strerror(st), geob_errmsg());
        free(text);
    }
    CHECK(st == GEOB_OK && n_failed >= 1,
          "the writer succeeds once allocations work "
          "(%zu allocations failed in turn before)",
          n_failed);
    CHECK(stat(path, &sb) == 0 && (sb.st_mode & 0777) == 0640,
          "the new file keeps the old one's permissions (0%o)", (unsigned)(sb.st_mode & 0777));
    geob_mesh *back = NULL;
    CHECK_STATUS(geob_mesh_read(path, NULL, &back), GEOB_OK, NULL);
    check_same_mesh(back, m, "the file written after the failures");
    geob_mesh_free(back);
    remove(path);
    geob_mesh_free(m);
}

/* ---- PLY reader ------------------------------------------------------- */

static void test_ply_binary_variants(void)
{
    bytes b;
    geob_mesh *m = NULL;
    const char *order_name[2] = {"little-endian", "big-endian"};
    const char *coord_name[2] = {"float", "double"};
    for (int big = 0; big <= 1; big++) {
        for (int coords = COORD_FLOAT; coords <= COORD_DOUBLE; coords++) {
            for (int variant = 0; variant < 4; variant++) {
                char what[160];
                snprintf(what, sizeof what, "binary %s PLY, %s coordinates%s", order_name[big],
                         coord_name[coords],
                         variant == 0   ? ""
                         : variant == 1 ? ", faces first"
                         : variant == 2 ? ", extra properties and elements"
                                        : ", faces first, extra properties and elements");
                tetra_binary(&b, big, (coord_kind)coords, variant & 1, variant >= 2);
                CHECK_STATUS(read_bytes(&b, "tetra.ply", 0, &m), GEOB_OK, NULL);
                check_mesh_equals(m, 4, tetra_xyz, 4, tetra_faces, what);
                geob_mesh_free(m);
                m = NULL;
            }
        }
    }

    /* Integer coordinates, every integer type, either byte order. */
    static const char *const int_types[] = {"char",  "uchar",  "short",   "ushort", "int",
                                            "uint",  "int8",   "uint8",   "int16",  "uint16",
                                            "int32", "uint32", "float32", "float64"};
    static const size_t int_sizes[] = {1, 1, 2, 2, 4, 4, 1, 1, 2, 2, 4, 4, 4, 8};
    static const int is_signed[] = {1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 2, 2};
    const double xyz[9] = {0, 0, 0, 100, 0, 0, 0, 120, 1};
    const double signed_xyz[9] = {0, -3, 0, 100, 0, 0, 0, 120, -1};
    const geob_id face[3] = {0, 1, 2};
    for (size_t t = 0; t < sizeof int_types / sizeof *int_types; t++) {
        for (int big = 0; big <= 1; big++) {
            const double *want = is_signed[t] ? signed_xyz : xyz;
            char header[512];
            snprintf(header, sizeof header,
                     "ply\nformat %s 1.0\nelement vertex 3\nproperty %s x\nproperty %s y\n"
                     "property %s z\nelement face 1\nproperty list %s %s vertex_indices\n"
                     "end_header\n",
                     big ? "binary_big_endian" : "binary_little_endian", int_types[t], int_types[t],
                     int_types[t], is_signed[t] == 2 ? "uchar" : int_types[t],
                     is_signed[t] == 2 ? "int" : int_types[t]);
            b.n = 0;
            put_text(&b, header);
            for (int k = 0; k < 9; k++) {
                if (is_signed[t] == 2 && int_sizes[t] == 4)
                    put_f32(&b, (float)want[k], big);
                else if (is_signed[t] == 2)
                    put_f64(&b, want[k], big);
                else
                    put_uint(&b, (uint64_t)(int64_t)want[k], int_sizes[t], big);
            }
            size_t count_size = is_signed[t] == 2 ? 1 : int_sizes[t];
            size_t index_size = is_signed[t] == 2 ? 4 : int_sizes[t];
            put_uint(&b, 3, count_size, big);
            for (int k = 0; k < 3; k++)
                put_uint(&b, face[k], index_size, big);
            char what[128];
            snprintf(what, sizeof what, "binary %s PLY with %s coordinates and counts",
                     order_name[big], int_types[t]);
            CHECK_STATUS(read_bytes(&b, "types.ply", 0, &m), GEOB_OK, NULL);
            check_mesh_equals(m, 3, want, 1, face, what);
            geob_mesh_free(m);
            m = NULL;
        }
    }
}

static void test_ply_ascii_variants(void)
{
    geob_mesh *m = NULL;
    const char *tetra_ascii =
        "ply\nformat ascii 1.0\ncomment a tetrahedron\nobj_info by hand\n"
        "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
        "0.5 -1.25 0\n2.75 0.125 0\n-0.625 3.5 0\n0.25 0.375 4\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    check_reads_tetra(tetra_ascii, "tetra.ply", GEOB_FORMAT_PLY, "ASCII PLY tetrahedron");

    /* The same through GEOB_FORMAT_AUTO, by content. */
    check_reads_tetra(tetra_ascii, "tetra", GEOB_FORMAT_AUTO, "ASCII PLY found by its magic");

    /* CRLF everywhere, double x y z, blank lines in the body. */
    const char *crlf =
        "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty double x\r\nproperty double y\r\n"
        "property double z\r\nelement face 4\r\nproperty list uchar int vertex_indices\r\n"
        "end_header\r\n0.5 -1.25 0\r\n2.75 0.125 0\r\n\r\n-0.625 3.5 0\r\n0.25 0.375 4\r\n"
        "3 0 2 1\r\n3 0 1 3\r\n3 0 3 2\r\n3 1 2 3\r\n\r\n";
    check_reads_tetra(crlf, "crlf.ply", GEOB_FORMAT_PLY,
                      "ASCII PLY with CRLF, double, blank lines "
                      "(float and double coordinates read equal)");

    /* Faces first, extra properties (scalar and list) in both elements, another element,
     * vertex_index as the list's name, no final newline. */
    const char *extras =
        "ply\nformat ascii 1.0\nelement material 1\nproperty list uchar float kd\n"
        "element face 4\nproperty uchar red\nproperty list uchar uint vertex_index\n"
        "property list uint8 float uv\nelement vertex 4\nproperty float nx\nproperty float x\n"
        "property float y\nproperty list uchar int extra\nproperty float z\nproperty uchar alpha\n"
        "end_header\n3 0.1 0.2 0.3\n"
        "9 3 0 2 1 0\n9 3 0 1 3 2 0.5 0.5\n9 3 0 3 2 1 1\n9 3 1 2 3 0\n"
        "1 0.5 -1.25 0 0 255\n1 2.75 0.125 2 7 7 0 255\n1 -0.625 3.5 1 5 0 255\n"
        "1 0.25 0.375 0 4 255";
    check_reads_tetra(extras, "extras.ply", GEOB_FORMAT_PLY,
                      "ASCII PLY, faces first, skipped properties and elements, vertex_index");

    /* Quads and a pentagon, fan-triangulated from their first vertex. */
    const char *quads =
        "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\n"
        "property float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n3 0.5 0\n"
        "4 0 1 4 3\n4 1 2 5 4\n5 2 6 5 4 1\n";
    const double quad_xyz[21] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 3, 0.5, 0};
    const geob_id quad_faces[21] = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 2, 6, 5, 2, 5, 4, 2, 4, 1};
    geob_mesh_options o = read_options(GEOB_FORMAT_PLY, 0);
    o.allow_nonmanifold = 1; /* the pentagon overlaps the second quad */
    CHECK_STATUS(geob_mesh_read_buffer(quads, strlen(quads), "quads.ply", &o, &m), GEOB_OK, NULL);
    check_mesh_equals(m, 7, quad_xyz, 7, quad_faces,
                      "two quads and a pentagon give 2 + 2 + 3 fan triangles");
    geob_mesh_free(m);

    /* An empty mesh, and a vertex-only one. */
    const char *empty = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n";
    CHECK_STATUS(read_text(empty, "empty.ply", GEOB_FORMAT_PLY, 0, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_verts(m) == 0 && geob_mesh_n_faces(m) == 0,
          "a PLY with 0 vertices and no face element reads as an empty mesh");
    geob_mesh_free(m);
}

typedef struct parse_case {
    const char *text;
    geob_status want;
    const char *needle;
} parse_case;

static void run_text_cases(const parse_case *cases, size_t n, const char *name,
                           geob_mesh_format format)
{
    for (size_t k = 0; k < n; k++) {
        geob_mesh *m = (geob_mesh *)&m; /* must come back NULL */
        CHECK_STATUS(read_text(cases[k].text, name, format, 0, &m), cases[k].want, cases[k].needle);
        CHECK(m == NULL, "%s case %zu: no mesh on failure", name, k);
        geob_mesh_free(m == (geob_mesh *)&m ? NULL : m);
    }
}

#define PLY_HEAD "ply\nformat ascii 1.0\n"
#define PLY_XYZ "property float x\nproperty float y\nproperty float z\n"
#define PLY_FACE "element face 2\nproperty list uchar int vertex_indices\n"
#define PLY_FOUR "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"

static void test_ply_parse_errors(void)
{
    static const parse_case cases[] = {
        {"plx\nformat ascii 1.0\n", GEOB_EPARSE, "bad.ply: line 1: not a PLY file"},
        {"", GEOB_EPARSE, "bad.ply: line 1: not a PLY file"},
        {"ply\nformat ascii 2.0\nend_header\n", GEOB_EPARSE, "line 2: PLY version '2.0'"},
        {"ply\nformat binary_middle_endian 1.0\n", GEOB_EPARSE,
         "line 2: unknown PLY format 'binary_middle_endian'"},
        {"ply\nformat ascii 1.0\nformat ascii 1.0\n", GEOB_EPARSE, "line 3: a second format line"},
        {"ply\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
         "0 0 0\n",
         GEOB_EPARSE, "line 6: no format line"},
        {PLY_HEAD "element vertex 3\nproperty flot x\n", GEOB_EPARSE,
         "line 4: unknown PLY type 'flot'"},
        {PLY_HEAD "element vertex 3\nproperty float\n", GEOB_EPARSE,
         "line 4: malformed property line"},
        {PLY_HEAD "property float x\n", GEOB_EPARSE, "line 3: a property before any element"},
        {PLY_HEAD "element vertex -3\n", GEOB_EPARSE,
         "line 3: element count '-3' is not a non-negative integer"},
        {PLY_HEAD "element vertex 3x\n", GEOB_EPARSE, "element count '3x'"},
        {PLY_HEAD "element vertex 99999999999999999999999\n", GEOB_EPARSE, "element count"},
        {PLY_HEAD "element vertex\n", GEOB_EPARSE, "line 3: malformed element line"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ, GEOB_EPARSE,
         "line 6: the file ends before end_header"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "end_header junk\n", GEOB_EPARSE,
         "line 7: extra text after end_header"},
        {PLY_HEAD "elephant 4\n", GEOB_EPARSE, "line 3: unknown header line 'elephant'"},
        {PLY_HEAD "element face 2\nproperty list uchar int vertex_indices\nend_header\n",
         GEOB_EPARSE, "line 5: the header has no vertex element"},
        {PLY_HEAD "element vertex 4\nproperty float x\nproperty float y\nend_header\n", GEOB_EPARSE,
         "line 3: the vertex element has no z property"},
        {PLY_HEAD "element vertex 4\nproperty float x\nproperty float x\n", GEOB_EPARSE,
         "line 5: vertex property x appears twice"},
        {PLY_HEAD "element vertex 4\nproperty list uchar float x\n", GEOB_EPARSE,
         "line 4: vertex property x is a list"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "element vertex 4\n", GEOB_EPARSE,
         "line 7: a second 'vertex' element (the first is on line 3)"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "element face 2\nproperty uchar red\nend_header\n",
         GEOB_EPARSE, "line 7: the face element has no vertex_indices (or vertex_index) list"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "element face 2\nproperty int vertex_indices\n",
         GEOB_EPARSE, "line 8: face property vertex_indices is not a list"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "element face 2\n"
                  "property list float int vertex_indices\n",
         GEOB_EPARSE, "line 8: list count type 'float' is not an integer type"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ "element face 2\n"
                  "property list uchar float vertex_indices\n",
         GEOB_EPARSE, "vertex indices must be integers"},
        /* ASCII bodies */
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\n1 0 0\n", GEOB_EPARSE,
         "bad.ply: line 11: expected 4 vertices, the file ends after 2"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n",
         GEOB_EPARSE, "bad.ply: line 14: expected 2 faces, the file ends after 1"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\n1 0\n", GEOB_EPARSE,
         "line 11: vertex 1: the line ends before property z"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\n1 0 0 7\n", GEOB_EPARSE,
         "line 11: vertex 1: extra text '7' after its last property"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\n1 0 0\n0 1.0.0 0\n",
         GEOB_EPARSE, "line 12: vertex 2: '1.0.0' is not a number (property y)"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "-3 0 1 2\n",
         GEOB_EPARSE,
         "line 15: face 1: list count '-3' of vertex_indices is not a non-negative integer"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3.0 0 1 2\n",
         GEOB_EPARSE, "line 14: face 0: list count '3.0'"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "4 0 1 2\n",
         GEOB_EPARSE,
         "line 14: face 0: list vertex_indices says 4 items but the line ends after 3"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "3 0 1 2 5\n",
         GEOB_EPARSE, "line 15: face 1: extra text '5' after its last property"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 x\n",
         GEOB_EPARSE, "line 14: face 0: vertex index 'x' is not an integer"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2.5\n",
         GEOB_EPARSE, "vertex index '2.5' is not an integer"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n3 0 2 3\n"
                  "3 1 2 3\n",
         GEOB_EPARSE, "line 16: data after the last element"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "3 0 1 99999999999999999999\n",
         GEOB_EPARSE, "vertex index '99999999999999999999'"},
        /* content errors, found after parsing (GEOB_EPARSE, located by line) */
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "3 0 7 3\n",
         GEOB_EPARSE, "bad.ply: line 15: face 1 uses vertex 7 of 4"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "3 0 -1 3\n",
         GEOB_EPARSE, "bad.ply: line 15: face 1 uses vertex -1 of 4"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\nnan 0 0\n0 1 0\n0 0 1\n"
                  "3 0 1 2\n3 0 2 3\n",
         GEOB_EPARSE, "bad.ply: line 11: vertex 1 has a non-finite coordinate"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n0 0 0\n1 0 0\n0 -inf 0\n"
                  "0 0 1\n3 0 1 2\n3 0 2 3\n",
         GEOB_EPARSE, "bad.ply: line 12: vertex 2 has a non-finite coordinate"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "3 0 1 2\n"
                  "3 3 2 3\n",
         GEOB_EPARSE, "bad.ply: line 15: face 1 uses vertex 3 twice"},
        {PLY_HEAD "element vertex 4\n" PLY_XYZ PLY_FACE "end_header\n" PLY_FOUR "2 0 1\n3 0 2 3\n",
         GEOB_EPARSE, "bad.ply: line 14: face 0 has 2 vertices"},
    };
    run_text_cases(cases, sizeof cases / sizeof *cases, "bad.ply", GEOB_FORMAT_PLY);
}

static void test_ply_binary_errors(void)
{
    bytes b;
    geob_mesh *m = NULL;
    char needle[256];

    /* Cut inside the vertices: vertex records are 12 bytes. */
    size_t header = tetra_binary(&b, 0, COORD_FLOAT, 0, 0);
    b.n = header + 2 * 12 + 5;
    snprintf(needle, sizeof needle, "cut.ply: byte %zu: expected 4 vertices, the file ends after 2",
             header + 2 * 12);
    CHECK_STATUS(read_bytes(&b, "cut.ply", 0, &m), GEOB_EPARSE, needle);

    /* Cut inside a face: face records are 13 bytes. */
    header = tetra_binary(&b, 1, COORD_FLOAT, 0, 0);
    b.n = header + 4 * 12 + 2 * 13 + 3;
    snprintf(needle, sizeof needle,
             "cut.ply: byte %zu: expected 4 faces, the file ends inside "
             "face 2",
             header + 4 * 12 + 2 * 13);
    CHECK_STATUS(read_bytes(&b, "cut.ply", 0, &m), GEOB_EPARSE, needle);

    /* Cut right after a face's count. */
    header = tetra_binary(&b, 0, COORD_FLOAT, 0, 0);
    b.n = header + 4 * 12 + 3 * 13;
    snprintf(needle, sizeof needle, "byte %zu: expected 4 faces, the file ends after 3",
             header + 4 * 12 + 3 * 13);
    CHECK_STATUS(read_bytes(&b, "cut.ply", 0, &m), GEOB_EPARSE, needle);

    /* A list count larger than the data. */
    header = tetra_binary(&b, 0, COORD_FLOAT, 0, 0);
    b.data[header + 4 * 12 + 13] = 200;
    snprintf(needle, sizeof needle,
             "byte %zu: expected 4 faces, the file ends inside face 1 (its "
             "list vertex_indices says 200 items",
             header + 4 * 12 + 13);
    CHECK_STATUS(read_bytes(&b, "count.ply", 0, &m), GEOB_EPARSE, needle);

    /* A negative list count (signed count type). */
    b.n = 0;
    put_text(&b, "ply\nformat binary_big_endian 1.0\nelement vertex 3\n" PLY_XYZ
                 "element face 1\nproperty list int int vertex_indices\nend_header\n");
    header = b.n;
    for (int k = 0; k < 9; k++)
        put_f32(&b, (float)k, 1);
    put_uint(&b, (uint64_t)(int64_t)-3, 4, 1);
    snprintf(needle, sizeof needle,
             "neg.ply: byte %zu: face 0: list vertex_indices has a negative "
             "count (-3)",
             header + 36);
    CHECK_STATUS(read_bytes(&b, "neg.ply", 0, &m), GEOB_EPARSE, needle);

    /* Bytes after the last element. */
    header = tetra_binary(&b, 0, COORD_DOUBLE, 0, 0);
    put_text(&b, "\n\n");
    snprintf(needle, sizeof needle, "byte %zu: 2 bytes after the last element",
             header + 4 * 24 + 4 * 13);
    CHECK_STATUS(read_bytes(&b, "tail.ply", 0, &m), GEOB_EPARSE, needle);

    /* Absurd counts: refused from the header and the file size, before any storage. */
    b.n = 0;
    put_text(&b, "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" PLY_XYZ
                 "end_header\n");
    header = b.n;
    for (int k = 0; k < 7; k++)
        put_f32(&b, 1.0f, 0);
    geob_alloc_fail_after(0);
    CHECK_STATUS(read_bytes(&b, "huge.ply", 0, &m), GEOB_EPARSE,
                 "expected 4000000000 vertices, the file ends after 2");
    size_t made = geob_alloc_fail_after(0);
    CHECK(made <= 4, "the absurd vertex count was refused after %zu allocations (header only)",
          made);
    b.n = 0;
    put_text(&b, "ply\nformat binary_little_endian 1.0\nelement vertex 0\n" PLY_XYZ
                 "element face 3000000000\nproperty list uint int vertex_indices\nend_header\n");
    for (int k = 0; k < 3; k++) {
        put_uint(&b, 3, 4, 0);
        for (int i = 0; i < 3; i++)
            put_uint(&b, (uint64_t)i, 4, 0);
    }
    CHECK_STATUS(read_bytes(&b, "huge.ply", 0, &m), GEOB_EPARSE,
                 "expected 3000000000 faces, the file ends after 3");
    made = geob_alloc_fail_after(0);
    CHECK(made <= 4, "the absurd face count was refused after %zu allocations (header only)", made);
    b.n = 0;
    put_text(&b, "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" PLY_XYZ
                 "element junk 18446744073709551615\nproperty uchar a\nend_header\n");
    for (int k = 0; k < 3; k++)
        put_f32(&b, 1.0f, 0);
    put_text(&b, "xyz");
    CHECK_STATUS(read_bytes(&b, "huge.ply", 0, &m), GEOB_EPARSE,
                 "expected 18446744073709551615 'junk' records, the file ends after 3");
    /* ASCII: the count is believed only as far as the bytes left allow. */
    const char *ascii_huge =
        PLY_HEAD "element vertex 1000000000000\n" PLY_XYZ "end_header\n" PLY_FOUR;
    CHECK_STATUS(read_text(ascii_huge, "huge.ply", GEOB_FORMAT_PLY, 0, &m), GEOB_EPARSE,
                 "line 11: expected 1000000000000 vertices, the file ends after 4");

    /* Content errors in a binary body are located by byte. */
    header = tetra_binary(&b, 0, COORD_FLOAT, 0, 0);
    b.data[header + 4 * 12 + 2 * 13 + 5] = 9; /* face 2's second index */
    snprintf(needle, sizeof needle, "idx.ply: byte %zu: face 2 uses vertex 9 of 4",
             header + 4 * 12 + 2 * 13);
    CHECK_STATUS(read_bytes(&b, "idx.ply", 0, &m), GEOB_EPARSE, needle);
    header = tetra_binary(&b, 1, COORD_DOUBLE, 0, 0);
    memset(b.data + header + 24 + 8, 0xff, 8); /* vertex 1's y: a NaN */
    snprintf(needle, sizeof needle, "nan.ply: byte %zu: vertex 1 has a non-finite coordinate",
             header + 24);
    CHECK_STATUS(read_bytes(&b, "nan.ply", 0, &m), GEOB_EPARSE, needle);
    CHECK(m == NULL, "no mesh after the content error");
}

/* keep_invalid: the mesh comes back with its problems listed. */
static void test_keep_invalid(void)
{
    const char *text = PLY_HEAD "element vertex 6\n" PLY_XYZ "element face 6\n"
                                "property list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n1 0 0\n0 1 0\n0 0 1\ninf 0 0\n1 0 0\n"
                                "3 0 1 2\n3 0 1 9\n3 2 2 3\n2 0 3\n3 0 2 3\n4 1 2 3 0\n";
    geob_mesh *m = NULL;
    CHECK_STATUS(read_text(text, "keep.ply", GEOB_FORMAT_PLY, 0, &m), GEOB_EPARSE,
                 "keep.ply: line 17: face 1 uses vertex 9 of 6");
    CHECK(strstr(geob_errmsg(), "(and 3 more errors)") != NULL,
          "the message counts the other errors: \"%s\"", geob_errmsg());
    CHECK(m == NULL, "without keep_invalid there is no mesh");
    CHECK_STATUS(read_text(text, "keep.ply", GEOB_FORMAT_PLY, 1, &m), GEOB_OK, NULL);
    CHECK(m != NULL, "with keep_invalid the mesh is returned");
    if (!m)
        return;
    CHECK(geob_mesh_n_verts(m) == 6 && geob_mesh_n_faces(m) == 4,
          "kept mesh: %zu vertices, %zu faces (6 and 4: the bad faces are left out)",
          geob_mesh_n_verts(m), geob_mesh_n_faces(m));
    CHECK(geob_mesh_n_errors(m) == 4, "4 errors (got %zu)", geob_mesh_n_errors(m));
    CHECK(geob_mesh_problem_count(m, GEOB_PROBLEM_INDEX_RANGE) == 1 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_REPEATED_VERTEX) == 1 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_SHORT_FACE) == 1 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_NONFINITE) == 1 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_DUPLICATE_VERTEX) == 1,
          "one each of index range, repeated vertex, short face, non-finite, duplicate vertex");
    struct {
        geob_problem_kind kind;
        int is_error;
        const char *needle;
    } want[] = {
        {GEOB_PROBLEM_INDEX_RANGE, 1, "keep.ply: line 17: face 1 uses vertex 9 of 6"},
        {GEOB_PROBLEM_REPEATED_VERTEX, 1, "keep.ply: line 18: face 2 uses vertex 2 twice"},
        {GEOB_PROBLEM_SHORT_FACE, 1, "keep.ply: line 19: face 3 has 2 vertices"},
        {GEOB_PROBLEM_NONFINITE, 1, "keep.ply: line 14: vertex 4 has a non-finite coordinate"},
        {GEOB_PROBLEM_DUPLICATE_VERTEX, 0,
         "keep.ply: line 15: vertex 5 has the coordinates of vertex 1"},
    };
    for (size_t k = 0; k < sizeof want / sizeof *want; k++) {
        geob_problem p;
        long at = find_problem(m, want[k].kind, &p);
        CHECK(at >= 0 && p.is_error == want[k].is_error && strstr(p.message, want[k].needle),
              "problem %s: %s \"%s\" (want \"%s\")", geob_problem_kind_name(want[k].kind),
              at >= 0 ? (p.is_error ? "error" : "warning") : "missing", at >= 0 ? p.message : "",
              want[k].needle);
    }
    geob_problem first;
    CHECK(geob_mesh_problem(m, 0, &first) == GEOB_OK && first.is_error,
          "problems are listed errors first");
    CHECK_STATUS(geob_mesh_problem(m, geob_mesh_n_problems(m), &first), GEOB_EINVAL, "recorded");
    geob_mesh_free(m);
}

/* keep_invalid returns the mesh; the problem of `kind` is listed with this message. */
static void check_kept_problem(const char *text, const char *name, geob_mesh_format format,
                               size_t n_faces, geob_problem_kind kind, const char *needle)
{
    geob_mesh *m = NULL;
    CHECK_STATUS(read_text(text, name, format, 1, &m), GEOB_OK, NULL);
    geob_problem p;
    long at = m ? find_problem(m, kind, &p) : -1;
    CHECK(m && geob_mesh_n_faces(m) == n_faces && geob_mesh_problem_count(m, kind) == 1 &&
              at >= 0 && p.is_error && strstr(p.message, needle),
          "%s kept with %zu faces (want %zu) and its %s error listed: \"%s\" (want \"%s\")", name,
          m ? geob_mesh_n_faces(m) : 0, n_faces, geob_problem_kind_name(kind),
          at >= 0 ? p.message : "", needle);
    geob_mesh_free(m);
}

/* ---- OFF ---------------------------------------------------------------- */

static void test_off(void)
{
    geob_mesh *m = NULL;
    const char *plain = "OFF\n4 4 6\n0.5 -1.25 0\n2.75 0.125 0\n-0.625 3.5 0\n0.25 0.375 4\n"
                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    check_reads_tetra(plain, "t.off", GEOB_FORMAT_OFF, "OFF tetrahedron");
    check_reads_tetra(plain, "t.off", GEOB_FORMAT_AUTO, "OFF found by its keyword");

    const char *variants[] = {
        "OFF 4 4 0\n0.5 -1.25 0\n2.75 0.125 0\n-0.625 3.5 0\n0.25 0.375 4\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3",
        "# a tetrahedron\n\nCOFF # coloured\n# the counts\n4 4 0\n"
        "0.5 -1.25 0 255 0 0 255\n2.75 0.125 0 0 255 0 255 # vertex 1\n"
        "-0.625 3.5 0 0 0 255 255\n0.25 0.375 4 9 9 9 255\n\n"
        "3 0 2 1 0.5 0.5 0.5 1\n3 0 1 3 255 0 0\n# between faces\n3 0 3 2\n"
        "3 1 2 3 1 1 1\n\n# end\n",
        "NOFF\r\n4 4 0\r\n0.5 -1.25 0 0 0 1\r\n2.75 0.125 0 0 0 1\r\n-0.625 3.5 0 0 0 1\r\n"
        "0.25 0.375 4 0 0 1\r\n3 0 2 1\r\n3 0 1 3\r\n3 0 3 2\r\n3 1 2 3\r\n",
        "CNOFF\n4 4 0\n0.5 -1.25 0 0 0 1 1 1 1 1\n2.75 0.125 0 0 0 1 1 1 1 1\n"
        "-0.625 3.5 0 0 0 1 1 1 1 1\n0.25 0.375 4 0 0 1 1 1 1 1\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
        "STOFF\n4 4 0\n0.5 -1.25 0 0 0\n2.75 0.125 0 1 0\n-0.625 3.5 0 0 1\n0.25 0.375 4 1 1\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
        "4 4 0\n0.5 -1.25 0\n2.75 0.125 0\n-0.625 3.5 0\n0.25 0.375 4\n"
        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
        "OFF\n4\n4 0\n0.5 -1.25 0\n2.75 0.125 0\n-0.625 3.5 0\n0.25 0.375 4\n"
        "3\t0\t2\t1\n  3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    };
    const char *variant_names[] = {
        "OFF with counts on the keyword line, no final newline",
        "COFF with comments, blank lines, colours on vertices and faces",
        "NOFF with normals and CRLF",
        "CNOFF with normals and colours",
        "STOFF with texture coordinates",
        "OFF without its keyword",
        "OFF with counts over two lines, tabs, indentation",
    };
    for (size_t k = 0; k < sizeof variants / sizeof *variants; k++) {
        check_reads_tetra(variants[k], "v.off", GEOB_FORMAT_OFF, variant_names[k]);
    }

    const char *cube = "OFF\n8 6 12\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                       "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";
    const double cube_xyz[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    const geob_id cube_faces[36] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                    1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    CHECK_STATUS(read_text(cube, "cube.off", GEOB_FORMAT_OFF, 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, 8, cube_xyz, 12, cube_faces, "OFF cube of 6 quads gives 12 triangles");
    CHECK(m && geob_mesh_n_rim_edges(m) == 0 && geob_mesh_n_edges(m) == 18,
          "the cube is closed: %zu edges, %zu on a rim", m ? geob_mesh_n_edges(m) : 0,
          m ? geob_mesh_n_rim_edges(m) : 0);
    geob_mesh_free(m);

    static const parse_case cases[] = {
        {"OFF BINARY\n4 4 0\n", GEOB_EPARSE, "bad.off: line 1: binary OFF is not supported"},
        {"4OFF\n4 4 0\n", GEOB_EPARSE, "bad.off: line 1: OFF variant '4OFF' is not supported"},
        {"nOFF\n3\n4 4 0\n", GEOB_EPARSE, "OFF variant 'nOFF' is not supported"},
        {"PLY\n4 4 0\n", GEOB_EPARSE, "bad.off: line 1: not an OFF file"},
        {"", GEOB_EPARSE, "bad.off: the file is empty"},
        {"# only a comment\n", GEOB_EPARSE, "the file is empty"},
        {"OFF\n# no counts\n", GEOB_EPARSE, "bad.off: line 2: the file ends before the counts"},
        {"OFF\n-4 4 0\n", GEOB_EPARSE, "line 2: vertex count '-4' is not a non-negative integer"},
        {"OFF\n4 four 0\n", GEOB_EPARSE, "line 2: face count 'four' is not a non-negative integer"},
        {"OFF\n4 4 0.5\n", GEOB_EPARSE, "line 2: edge count '0.5'"},
        {"OFF\n4 4 0 1\n", GEOB_EPARSE, "line 2: extra text '1' after the counts"},
        {"OFF\n4 1 0\n0 0 0\n1 0 0\n", GEOB_EPARSE,
         "bad.off: line 4: expected 4 vertices, the file ends after 2"},
        {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", GEOB_EPARSE,
         "bad.off: line 6: expected 2 faces, the file ends after 1"},
        {"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", GEOB_EPARSE,
         "line 4: vertex 1 has 2 coordinates"},
        {"OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", GEOB_EPARSE,
         "line 4: vertex 1: 'x' is not a number"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", GEOB_EPARSE,
         "line 6: face 0 says 4 vertices but the line has 3"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", GEOB_EPARSE,
         "line 6: face 0: vertex index '2.5' is not an integer"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", GEOB_EPARSE,
         "line 6: face 0: vertex count '-3' is not a non-negative integer"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n", GEOB_EPARSE,
         "bad.off: line 7: data after the last face; the header says 3 vertices and 1 faces"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", GEOB_EPARSE,
         "bad.off: line 6: face 0 uses vertex 3 of 3"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n", GEOB_EPARSE,
         "bad.off: line 5: vertex 2 has a non-finite coordinate"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n", GEOB_EPARSE,
         "bad.off: line 6: face 0 uses vertex 1 twice"},
        {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", GEOB_EPARSE,
         "bad.off: line 6: face 0 has 2 vertices"},
    };
    run_text_cases(cases, sizeof cases / sizeof *cases, "bad.off", GEOB_FORMAT_OFF);

    const char *bad = "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 nan\n3 0 1 2\n3 0 1 4\n2 0 1\n";
    check_kept_problem(bad, "keep.off", GEOB_FORMAT_OFF, 1, GEOB_PROBLEM_INDEX_RANGE,
                       "keep.off: line 8: face 1 uses vertex 4 of 4");
    check_kept_problem(bad, "keep.off", GEOB_FORMAT_OFF, 1, GEOB_PROBLEM_NONFINITE,
                       "keep.off: line 6: vertex 3 has a non-finite coordinate");
    check_kept_problem(bad, "keep.off", GEOB_FORMAT_OFF, 1, GEOB_PROBLEM_SHORT_FACE,
                       "keep.off: line 9: face 2 has 2 vertices");
}

/* ---- OBJ ---------------------------------------------------------------- */

static void test_obj(void)
{
    geob_mesh *m = NULL;
    const char *forms =
        "# every corner form\nmtllib tetra.mtl\no tetra\n"
        "v 0.5 -1.25 0\nv 2.75 0.125 0 1.0\nv -0.625 3.5 0 0.5 0.25 1\nv 0.25 0.375 4\n"
        "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvp 0.5\ng faces\nusemtl red\ns 1\n"
        "f 1 3 2\nf 1/1 2/2 4/3\nf 1//1 4//1 3//1\nf 2/1/1 3/2/1 4/3/1\n"
        "l 1 2\np 3\ncstype bezier\n";
    check_reads_tetra(forms, "t.obj", GEOB_FORMAT_OBJ,
                      "OBJ with a, a/b, a//c, a/b/c corners, v with w and colours, skipped lines");
    check_reads_tetra(forms, "t", GEOB_FORMAT_AUTO, "OBJ found by its v lines");

    /* Negative indices count back from the vertices read so far. */
    const char *negative =
        "v 0.5 -1.25 0\nv 2.75 0.125 0\nv -0.625 3.5 0\nf -3 -1 -2\n"
        "v 0.25 0.375 4\nf -4/-1 -3/-2 -1/-1\nf 1//-1 -1//-1 -2//-1\nf 2 -2/1/1 4\n";
    check_reads_tetra(negative, "neg.obj", GEOB_FORMAT_OBJ,
                      "OBJ negative indices, mixed with positive");

    /* Continuation lines, CRLF, comments after data, a quad. */
    const char *continued = "v 0 0 0\r\nv 1 \\\r\n  0 0\r\nv 1 1 0 # corner\nv 0 1 0\n"
                            "f 1 2 \\\n 3 \\\n 4\n# f 4 3 2 1\n";
    const double square_xyz[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const geob_id square_faces[6] = {0, 1, 2, 0, 2, 3};
    CHECK_STATUS(read_text(continued, "cont.obj", GEOB_FORMAT_OBJ, 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, 4, square_xyz, 2, square_faces,
                      "OBJ with '\\' continuations, CRLF, comments: a quad gives 2 faces");
    geob_mesh_free(m);

    /* Locations of a continued line are its first line. */
    const char *continued_bad = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 \\\n 7\nf 1 2 3\n";
    CHECK_STATUS(read_text(continued_bad, "cont.obj", GEOB_FORMAT_OBJ, 0, &m), GEOB_EPARSE,
                 "cont.obj: line 4: face 0 uses vertex 7 of 3 (numbered from 1)");

    static const parse_case cases[] = {
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", GEOB_EPARSE,
         "bad.obj: line 4: face 0: vertex index 0 (OBJ indices start at 1"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 x 3\n", GEOB_EPARSE,
         "bad.obj: line 5: face 1: vertex index 'x' is not an integer"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2.0 3\n", GEOB_EPARSE,
         "line 4: face 0: vertex index '2.0'"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 /2 3\n", GEOB_EPARSE, "line 4: face 0: vertex index '/2'"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/1/1/1 3\n", GEOB_EPARSE,
         "line 4: face 0: corner '2/1/1/1' has more than three parts"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/a 3\n", GEOB_EPARSE,
         "line 4: face 0: corner '2/a' has a texture or normal index that is not an integer"},
        {"v 0 0 0\nv 1 0\n", GEOB_EPARSE, "bad.obj: line 2: vertex 2 has 2 coordinates"},
        {"v 0 0 0\nv 1 0 zero\n", GEOB_EPARSE, "bad.obj: line 2: vertex 2: 'zero' is not a number"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", GEOB_EPARSE,
         "bad.obj: line 4: face 0 uses vertex 9 of 3 (numbered from 1)"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -5\n", GEOB_EPARSE,
         "bad.obj: line 4: face 0 uses vertex -1 of 3 (numbered from 1)"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 -1 3\n", GEOB_EPARSE,
         "bad.obj: line 4: face 0 uses vertex 3 twice"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", GEOB_EPARSE,
         "bad.obj: line 4: face 0 has 2 vertices"},
        {"v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n", GEOB_EPARSE,
         "bad.obj: line 3: vertex 3 has a non-finite coordinate"},
    };
    run_text_cases(cases, sizeof cases / sizeof *cases, "bad.obj", GEOB_FORMAT_OBJ);

    const char *bad = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n# comment\nf 3 3 1\n";
    check_kept_problem(bad, "keep.obj", GEOB_FORMAT_OBJ, 1, GEOB_PROBLEM_INDEX_RANGE,
                       "keep.obj: line 5: face 1 uses vertex 7 of 3 (numbered from 1)");
    check_kept_problem(bad, "keep.obj", GEOB_FORMAT_OBJ, 1, GEOB_PROBLEM_REPEATED_VERTEX,
                       "keep.obj: line 7: face 2 uses vertex 3 twice");
}

/* ---- allocation failure ------------------------------------------------- */

static void check_alloc_failures(const void *data, size_t size, const char *name,
                                 geob_mesh_format format)
{
    geob_mesh_options o = read_options(format, 0);
    geob_status st = GEOB_ENOMEM;
    size_t k, n_bad = 0;
    for (k = 1; k < 10000 && st != GEOB_OK; k++) {
        geob_mesh *m = (geob_mesh *)&m;
        geob_alloc_fail_after(k);
        st = geob_mesh_read_buffer(data, size, name, &o, &m);
        geob_alloc_fail_after(0);
        if (st != GEOB_OK && (st != GEOB_ENOMEM || m != NULL)) {
            n_bad++;
            printf("     allocation %zu failing: %s, \"%s\", mesh %s\n", k, geob_strerror(st),
                   geob_errmsg(), m ? "not NULL" : "NULL");
        }
        if (st == GEOB_OK)
            geob_mesh_free(m);
    }
    CHECK(st == GEOB_OK && n_bad == 0,
          "%s: with allocation k failing, k = 1..%zu, each read "
          "returned GEOB_ENOMEM and no mesh; then it succeeded",
          name, k - 2);
}

/* ---- STL ---------------------------------------------------------------- */

/* A unit cube (coordinates float holds exactly) as 12 outward triangles by corner. */
static const double cube_corner[8][3] = {{0, 0, 0},       {1.5, 0, 0},  {1.5, 1.5, 0},
                                         {0, 1.5, 0},     {0, 0, 1.5},  {1.5, 0, 1.5},
                                         {1.5, 1.5, 1.5}, {0, 1.5, 1.5}};
static const int cube_tri[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                    {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                    {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

/* What welding must give, found here by a plain search: vertices in order of first
 * appearance, faces on them. */
static size_t cube_welded(double *xyz, geob_id *faces)
{
    int id_of[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
    size_t n = 0;
    for (int f = 0; f < 12; f++)
        for (int c = 0; c < 3; c++) {
            int k = cube_tri[f][c];
            if (id_of[k] < 0) {
                id_of[k] = (int)n;
                memcpy(xyz + 3 * n++, cube_corner[k], 3 * sizeof(double));
            }
            faces[3 * f + c] = (geob_id)id_of[k];
        }
    return n;
}

static void cube_ascii(char *buf, size_t size, const char *eol)
{
    size_t n = (size_t)snprintf(buf, size, "solid cube%s", eol);
    for (int f = 0; f < 12; f++) {
        n +=
            (size_t)snprintf(buf + n, size - n, "  facet normal 0 0 0%s    outer loop%s", eol, eol);
        for (int c = 0; c < 3; c++) {
            const double *p = cube_corner[cube_tri[f][c]];
            n += (size_t)snprintf(buf + n, size - n, "      vertex %g %g %g%s", p[0], p[1], p[2],
                                  eol);
        }
        n += (size_t)snprintf(buf + n, size - n, "    endloop%s  endfacet%s", eol, eol);
    }
    snprintf(buf + n, size - n, "endsolid cube%s", eol);
}

/* Binary STL of the cube; count_delta changes the count written at byte 80. */
static void cube_binary(bytes *b, const char *header, long count_delta)
{
    memset(b->data, 0, 80);
    memcpy(b->data, header, strlen(header));
    b->n = 80;
    put_uint(b, (uint64_t)(12 + count_delta), 4, 0);
    for (int f = 0; f < 12; f++) {
        for (int k = 0; k < 3; k++)
            put_f32(b, 0.0f, 0);
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 3; k++)
                put_f32(b, (float)cube_corner[cube_tri[f][c]][k], 0);
        put_uint(b, 0, 2, 0);
    }
}

static geob_status read_stl(const void *data, size_t size, const char *name, int keep_invalid,
                            geob_mesh **m)
{
    geob_mesh_options o = read_options(GEOB_FORMAT_STL, keep_invalid);
    return geob_mesh_read_buffer(data, size, name, &o, m);
}

static void test_stl(void)
{
    printf("-- STL, ASCII and binary, welded\n");
    double want_xyz[24];
    geob_id want_faces[36];
    size_t nv = cube_welded(want_xyz, want_faces);
    char text[4096];
    geob_mesh *m = NULL;

    cube_ascii(text, sizeof text, "\n");
    CHECK_STATUS(read_stl(text, strlen(text), "cube.stl", 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, nv, want_xyz, 12, want_faces,
                      "ASCII cube: 36 corners welded into 8 "
                      "vertices in order of first appearance");
    CHECK(m && geob_mesh_n_rim_edges(m) == 0 && geob_mesh_n_errors(m) == 0 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_DUPLICATE_VERTEX) == 0,
          "welded, the cube is closed (no rim edges), without errors or duplicate vertices");
    geob_mesh_free(m);
    cube_ascii(text, sizeof text, "\r\n");
    for (char *p = text; *p; p++) /* keywords in upper case, as some exporters write them */
        if (*p >= 'a' && *p <= 'z')
            *p = (char)(*p - 'a' + 'A');
    CHECK_STATUS(read_text(text, "CUBE.STL", GEOB_FORMAT_AUTO, 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, nv, want_xyz, 12, want_faces,
                      "ASCII cube with CRLF and upper-case "
                      "keywords, found by its 'solid'");
    geob_mesh_free(m);

    bytes b;
    cube_binary(&b, "binary cube", 0);
    CHECK_STATUS(read_stl(b.data, b.n, "cube.stl", 0, &m), GEOB_OK, NULL);
    check_mesh_equals(m, nv, want_xyz, 12, want_faces, "binary cube (684 bytes) welded the same");
    geob_mesh_free(m);
    cube_binary(&b, "solid cube, written by a CAD program", 0);
    CHECK_STATUS(geob_mesh_read_buffer(b.data, b.n, "cube", NULL, &m), GEOB_OK, NULL);
    check_mesh_equals(m, nv, want_xyz, 12, want_faces,
                      "a binary cube whose header starts with "
                      "'solid' is found as binary by its size");
    geob_mesh_free(m);

    /* from files: by extension, and by content alone */
    char path[512];
    tmp_path(path, sizeof path, "cube.stl");
    FILE *f = fopen(path, "wb");
    CHECK(f && fwrite(b.data, 1, b.n, f) == b.n && fclose(f) == 0, "wrote %s", path);
    CHECK_STATUS(geob_mesh_read(path, NULL, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_verts(m) == 8 && geob_mesh_n_faces(m) == 12, "a .stl file is read");
    geob_mesh_free(m);
    remove(path);
    tmp_path(path, sizeof path, "cube.mesh");
    cube_binary(&b, "no magic", 0);
    f = fopen(path, "wb");
    CHECK(f && fwrite(b.data, 1, b.n, f) == b.n && fclose(f) == 0, "wrote %s", path);
    CHECK_STATUS(geob_mesh_read(path, NULL, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_verts(m) == 8 && geob_mesh_n_faces(m) == 12,
          "binary STL without "
          "'solid' under an unknown extension is found by its size");
    geob_mesh_free(m);
    remove(path);

    /* welding: exactly equal positions only; -0 is 0 */
    const char *near = "solid w\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                       "vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\n"
                       "vertex -0 -0 0\nvertex 1.0000000000000002 0 0\nvertex 0 1 0\nendloop\n"
                       "endfacet\nendsolid w\n";
    geob_mesh_options o = read_options(GEOB_FORMAT_STL, 0);
    o.allow_nonmanifold = 1;
    CHECK_STATUS(geob_mesh_read_buffer(near, strlen(near), "weld.stl", &o, &m), GEOB_OK, NULL);
    const geob_id weld_faces[6] = {0, 1, 2, 0, 3, 2};
    const double weld_xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1.0000000000000002, 0, 0};
    check_mesh_equals(m, 4, weld_xyz, 2, weld_faces,
                      "-0 -0 0 welds with 0 0 0; 1 + 2^-52 stays "
                      "apart from 1");
    geob_mesh_free(m);

    /* errors, each naming the place */
    static const parse_case cases[] = {
        {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0,5 0\n", GEOB_EPARSE,
         "bad.stl: line 5: facet 0: vertex y '0,5' is not a number"},
        {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n", GEOB_EPARSE,
         "bad.stl: line 6: the file ends inside facet 0 (begun at line 2), before 'endloop'"},
        {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n", GEOB_EPARSE,
         "bad.stl: line 7: the file ends inside the solid begun at line 1: no 'endsolid'"},
        {"solid x\nfacet normal 0 0 1\nloop\n", GEOB_EPARSE,
         "bad.stl: line 3: facet 0: expected 'outer', found 'loop'"},
        {"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendloop\n", GEOB_EPARSE,
         "bad.stl: line 6: facet 0: expected 'endfacet', found 'endloop'"},
        {"solid x\nvertex 0 0 0\n", GEOB_EPARSE,
         "bad.stl: line 2: expected 'facet' or 'endsolid', found 'vertex'"},
        {"solid x\nendsolid x\nfacet\n", GEOB_EPARSE,
         "bad.stl: line 3: 'facet' after 'endsolid'; only another 'solid' may follow"},
        {"solid", GEOB_EPARSE, "bad.stl: line 1: the file ends inside the solid begun at line 1"},
        {"sol", GEOB_EPARSE, "bad.stl: 3 bytes: too short for binary STL"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        m = (geob_mesh *)&m;
        CHECK_STATUS(read_stl(cases[k].text, strlen(cases[k].text), "bad.stl", 0, &m),
                     cases[k].want, cases[k].needle);
        CHECK(m == NULL, "bad.stl case %zu: no mesh", k);
    }
    cube_binary(&b, "cut", 0);
    CHECK_STATUS(read_stl(b.data, b.n - 7, "cut.stl", 0, &m), GEOB_EPARSE,
                 "cut.stl: byte 677: the file ends inside triangle 11: the count at byte 80 says "
                 "12 triangles, 684 bytes, and the file has 677");
    cube_binary(&b, "long", -2);
    CHECK_STATUS(read_stl(b.data, b.n, "long.stl", 0, &m), GEOB_EPARSE,
                 "long.stl: byte 584: 100 bytes after the last of the 10 triangles that the count "
                 "at byte 80 says");
    cube_binary(&b, "many", 1000);
    CHECK_STATUS(read_stl(b.data, b.n, "many.stl", 0, &m), GEOB_EPARSE,
                 "many.stl: byte 684: the file ends inside triangle 12: the count at byte 80 says "
                 "1012 triangles");
    CHECK(m == NULL, "no mesh from a truncated or padded binary STL");
    tmp_path(path, sizeof path, "cut.stl");
    f = fopen(path, "wb");
    CHECK(f && fwrite(b.data, 1, b.n - 50, f) == b.n - 50 && fclose(f) == 0, "wrote %s", path);
    CHECK_STATUS(geob_mesh_read(path, NULL, &m), GEOB_EPARSE,
                 "cut.stl: byte 634: the file ends "
                 "inside triangle 11");
    remove(path);

    /* non-finite coordinates: errors at their own line or byte */
    const char *nan_text = "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n"
                           "vertex 0 1 0\nendloop\nendfacet\nendsolid n\n";
    CHECK_STATUS(read_stl(nan_text, strlen(nan_text), "nan.stl", 0, &m), GEOB_EPARSE,
                 "nan.stl: line 5: vertex 1 has a non-finite coordinate");
    check_kept_problem(nan_text, "nan.stl", GEOB_FORMAT_STL, 1, GEOB_PROBLEM_NONFINITE,
                       "nan.stl: line 5: vertex 1 has a non-finite coordinate (nan 0 0)");
    b.n = 0;
    cube_binary(&b, "nan", 0);
    float not_a_number = NAN;
    memcpy(b.data + 84 + 50 * 3 + 12 + 12 * 1, &not_a_number, 4); /* triangle 3, corner 1, x */
    CHECK_STATUS(read_stl(b.data, b.n, "nan.stl", 0, &m), GEOB_EPARSE,
                 "nan.stl: byte 258: vertex 7 has a non-finite coordinate (nan 1.5 1.5)");
    /* a triangle with two equal corners repeats its vertex once welded: left out */
    const char *flat = "solid d\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 0 0\n"
                       "vertex 0 1 0\nendloop\nendfacet\nendsolid d\n";
    check_kept_problem(flat, "flat.stl", GEOB_FORMAT_STL, 0, GEOB_PROBLEM_REPEATED_VERTEX,
                       "flat.stl: line 2: face 0 uses vertex 0 twice");

    check_alloc_failures(text, strlen(text), "ASCII STL", GEOB_FORMAT_STL);
    cube_binary(&b, "alloc", 0);
    check_alloc_failures(b.data, b.n, "binary STL", GEOB_FORMAT_STL);
}

static void test_alloc_failure(void)
{
    const char *ply = PLY_HEAD
        "comment quads\nelement vertex 6\n" PLY_XYZ "property uchar red\n"
        "element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float uv\n"
        "end_header\n0 0 0 1\n1 0 0 1\n2 0 0 1\n0 1 0 1\n1 1 0 1\n2 1 0 1\n"
        "4 0 1 4 3 2 0 0\n4 1 2 5 4 0\n";
    check_alloc_failures(ply, strlen(ply), "ASCII PLY", GEOB_FORMAT_PLY);
    bytes b;
    tetra_binary(&b, 1, COORD_FLOAT, 1, 1);
    check_alloc_failures(b.data, b.n, "binary PLY with extras", GEOB_FORMAT_PLY);
    const char *off =
        "OFF\n6 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n4 0 1 4 3\n4 1 2 5 4\n";
    check_alloc_failures(off, strlen(off), "OFF", GEOB_FORMAT_OFF);
    const char *obj = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n"
                      "f 1/1 2/1 5/1 4/1\nf -5//1 -4//1 -1//1 -2//1\n";
    check_alloc_failures(obj, strlen(obj), "OBJ", GEOB_FORMAT_OBJ);
}

/* ---- real meshes -------------------------------------------------------- */

static void test_real_meshes(void)
{
    /* From ../shared/data/meshes/MANIFEST.md. */
    static const struct {
        const char *file;
        size_t n_verts, n_faces;
    } manifest[] = {
        {"bunny_npm.ply", 1839, 3674},
        {"stanford_bunny_zipper_res3.ply", 1887, 3768},
        {"stanford_bunny_zipper.ply", 34834, 69451},
        {"stanford_bun000_rangescan.ply", 39977, 77204},
        {"demosthenes_photoscan_lowres.ply", 8394, 16719},
        {"makehuman_body.ply", 13380, 26756},
        {"smpl_woman.ply", 6890, 13776},
        {"spot.ply", 11533, 23062},
        {"fertility.ply", 4494, 9000},
        {"armadillo_remeshed.ply", 14587, 29170},
        {"max_planck_decimated.ply", 5272, 10540},
        {"igea.ply", 134345, 268686},
    };
    const char *shared = getenv("GEOB_SHARED_DIR");
    char dir[512];
    snprintf(dir, sizeof dir, "%s/data/meshes", shared ? shared : "");
    struct stat sb;
    if (!shared || !*shared || stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        printf("skipped: real meshes: %s not present\n",
               shared && *shared ? dir : "GEOB_SHARED_DIR");
        return;
    }
    for (size_t k = 0; k < sizeof manifest / sizeof *manifest; k++) {
        char path[1024];
        if (!check_shared_mesh(manifest[k].file, path, sizeof path))
            continue;
        geob_mesh_options o = read_options(GEOB_FORMAT_AUTO, 0);
        o.allow_nonmanifold = 1; /* two of the scans have non-manifold edges or vertices */
        geob_mesh *m = NULL;
        CHECK_STATUS(geob_mesh_read(path, &o, &m), GEOB_OK, NULL);
        CHECK(m && geob_mesh_n_verts(m) == manifest[k].n_verts &&
                  geob_mesh_n_faces(m) == manifest[k].n_faces && geob_mesh_n_errors(m) == 0,
              "%s: %zu vertices, %zu faces, %zu errors (MANIFEST: %zu, %zu, 0)", manifest[k].file,
              m ? geob_mesh_n_verts(m) : 0, m ? geob_mesh_n_faces(m) : 0,
              m ? geob_mesh_n_errors(m) : 0, manifest[k].n_verts, manifest[k].n_faces);
        geob_mesh_free(m);
    }
}

/* ---- files and arguments ------------------------------------------------ */

static void test_files_and_arguments(void)
{
    char path[512];
    geob_mesh *m = NULL;
    tmp_path(path, sizeof path, "missing.ply");
    CHECK_STATUS(geob_mesh_read(path, NULL, &m), GEOB_EIO, "missing.ply: cannot open");
    CHECK(m == NULL, "no mesh for a missing file");

    /* The extension picks the format over the content's look. */
    tmp_path(path, sizeof path, "by_extension.obj");
    CHECK(write_file(path, "# starts like nothing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
          "wrote %s", path);
    CHECK_STATUS(geob_mesh_read(path, NULL, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_faces(m) == 1, "a .obj file is read as OBJ");
    geob_mesh_free(m);
    m = NULL;
    remove(path);

    CHECK_STATUS(geob_mesh_read_buffer("hello", 5, "what", NULL, &m), GEOB_EPARSE,
                 "what: not a PLY, OFF, OBJ or STL file");
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.format = (geob_mesh_format)7;
    CHECK_STATUS(geob_mesh_read_buffer("OFF\n0 0 0\n", 10, "x", &o, &m), GEOB_EINVAL,
                 "mesh options: format = 7");
    /* Not NUL terminated: the parsers stop at size ("...1 2 3" of "...1 2 37"). */
    const char text[] = {'O', 'F',  'F', '\n', '1', ' ', '0', ' ',
                         '0', '\n', '1', ' ',  '2', ' ', '3', '7'};
    CHECK_STATUS(geob_mesh_read_buffer(text, sizeof text - 1, "cut.off", NULL, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_verts(m) == 1 && geob_mesh_coords(m)[1] == 2 &&
              geob_mesh_coords(m)[2] == 3,
          "a buffer without a terminator is read to its size and no further (vertex 1 2 3, "
          "not 1 2 37)");
    geob_mesh_free(m);
    CHECK_STATUS(geob_mesh_read_buffer(text, sizeof text - 3, "cut.off", NULL, &m), GEOB_EPARSE,
                 "cut.off: line 3: vertex 0 has 2 coordinates");
}

/* The public writer (geob_output) and the garbage the readers refuse by their start. */
static void test_output_and_heads(void)
{
    printf("-- geob_output: temporaries named .NAME.geobound-tmp.*, check, commit, free\n");
    char path[512], missing[600], tmp[700];
    tmp_path(path, sizeof path, "out.txt");
    snprintf(missing, sizeof missing, "%s.dir/none/out.txt", path);
    geob_output *o = NULL;
    CHECK_STATUS(geob_output_check(missing), GEOB_EIO, "none/out.txt: cannot create a temporary");
    CHECK_STATUS(geob_output_open(missing, &o), GEOB_EIO, "No such file or directory");
    CHECK(o == NULL, "a failed open gives no writer");
    CHECK_STATUS(geob_output_check(tmp_dir()), GEOB_EIO, "is a directory");
    CHECK_STATUS(geob_output_check(path), GEOB_OK, NULL);
    CHECK(access(path, F_OK) != 0, "the check leaves nothing at the target");
    CHECK_STATUS(geob_output_open(path, &o), GEOB_OK, NULL);
    const char *t = o ? geob_output_temp_path(o) : "";
    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    snprintf(tmp, sizeof tmp, "/.%s.geobound-tmp.", base);
    CHECK(strstr(t, tmp) != NULL && access(t, F_OK) == 0,
          "the temporary %s exists, beside the target, named .NAME.geobound-tmp.XXXXXX", t);
    char kept[700];
    snprintf(kept, sizeof kept, "%s", t);
    geob_output_write(o, "2.385\n", 6);
    geob_output_free(o);
    CHECK(access(kept, F_OK) != 0 && access(path, F_OK) != 0,
          "geob_output_free removes the temporary and writes nothing");
    CHECK_STATUS(geob_output_open(path, &o), GEOB_OK, NULL);
    geob_output_write(o, "2.385\n", 6);
    CHECK_STATUS(geob_output_commit(o), GEOB_OK, NULL);
    size_t n = 0;
    char *back = test_slurp(path, &n);
    CHECK(back && n == 6 && memcmp(back, "2.385\n", 6) == 0, "committed: %zu bytes in place", n);
    free(back);
    /* finished: complete on disk beside the target, which is untouched until the
     * commit (the rename); freed after a finish, the temporary goes */
    CHECK_STATUS(geob_output_open(path, &o), GEOB_OK, NULL);
    geob_output_write(o, "7.5\n", 4);
    snprintf(kept, sizeof kept, "%s", geob_output_temp_path(o));
    CHECK_STATUS(geob_output_finish(o), GEOB_OK, NULL);
    back = test_slurp(path, &n);
    char *staged = test_slurp(kept, &(size_t){0});
    CHECK(back && n == 6 && memcmp(back, "2.385\n", 6) == 0 && staged &&
              memcmp(staged, "7.5\n", 4) == 0,
          "finished: the new bytes in the temporary, the old file in place");
    free(back);
    free(staged);
    geob_output_free(o);
    back = test_slurp(path, &n);
    CHECK(access(kept, F_OK) != 0 && back && n == 6, "freed after the finish: temporary gone, "
                                                     "old file intact");
    free(back);
    CHECK_STATUS(geob_output_open(path, &o), GEOB_OK, NULL);
    geob_output_write(o, "7.5\n", 4);
    CHECK_STATUS(geob_output_finish(o), GEOB_OK, NULL);
    CHECK_STATUS(geob_output_finish(o), GEOB_OK, NULL); /* twice: nothing more to do */
    CHECK_STATUS(geob_output_commit(o), GEOB_OK, NULL);
    back = test_slurp(path, &n);
    CHECK(back && n == 4 && memcmp(back, "7.5\n", 4) == 0, "committed after the finish: "
                                                           "the new file in place");
    free(back);
    CHECK_STATUS(geob_output_finish(NULL), GEOB_EINVAL, "writer is NULL");
    /* read-only to the caller (root may write anything, as with a shell's >) */
    chmod(path, 0444);
    if (geteuid() != 0) {
        CHECK_STATUS(geob_output_check(path), GEOB_EIO, "is read-only: not replaced");
        CHECK_STATUS(geob_output_open(path, &o), GEOB_EIO, "is read-only: not replaced");
    } else {
        printf("skipped: a read-only target is writable to root\n");
    }
    CHECK_STATUS(geob_output_open_flags(path, GEOB_OUTPUT_REPLACE_ANY, &o), GEOB_OK, NULL);
    geob_output_write(o, "1\n", 2);
    CHECK_STATUS(geob_output_commit(o), GEOB_OK, NULL);
    chmod(path, 0644);
    /* another hard link: a rename would split them */
    char twin[600];
    snprintf(twin, sizeof twin, "%s.link", path);
    remove(twin);
    CHECK(link(path, twin) == 0, "a second hard link to %s", path);
    CHECK_STATUS(geob_output_check(path), GEOB_EIO, "has 1 other hard links");
    CHECK_STATUS(geob_output_open(path, &o), GEOB_EIO, "has 1 other hard links");
    CHECK_STATUS(geob_output_open_flags(path, GEOB_OUTPUT_REPLACE_ANY, &o), GEOB_OK, NULL);
    geob_output_free(o);
    remove(twin);
    geob_output_free(NULL);
    remove(path);

    printf("-- files refused by their first bytes, before being read whole\n");
    char obj[512], ply[512];
    tmp_path(obj, sizeof obj, "random.obj");
    tmp_path(ply, sizeof ply, "zeros.ply");
    FILE *f = fopen(obj, "wb");
    for (int k = 0; f && k < 100000; k++)
        fputc((k * 7919 + 13) % 251, f); /* bytes of every value, 0 among them */
    if (f)
        fclose(f);
    geob_mesh *m = NULL;
    CHECK_STATUS(geob_mesh_read(obj, NULL, &m), GEOB_EPARSE, "random.obj: byte ");
    f = fopen(obj, "wb");
    if (f)
        fclose(f);
    CHECK_STATUS(geob_mesh_read(obj, NULL, &m), GEOB_EPARSE, "random.obj: no vertex");
    CHECK_STATUS(geob_mesh_read_buffer("# nothing\n", 10, "c.obj", NULL, &m), GEOB_EPARSE, NULL);
    f = fopen(ply, "wb");
    if (f) {
        fseek(f, 64L << 20, SEEK_SET); /* 64 MB of zeros, sparse */
        fputc(0, f);
        fclose(f);
    }
    CHECK_STATUS(geob_mesh_read(ply, NULL, &m), GEOB_EPARSE,
                 "zeros.ply: not a PLY file (it does not start with the line 'ply')");
    CHECK(m == NULL, "no mesh from either");
    remove(obj);
    remove(ply);
}

int main(void)
{
    test_ply_round_trip();
    test_ply_scalars_and_colours();
    test_ply_options_refused();
    test_ply_write_failures();
    test_ply_binary_variants();
    test_ply_ascii_variants();
    test_ply_parse_errors();
    test_ply_binary_errors();
    test_keep_invalid();
    test_off();
    test_obj();
    test_stl();
    test_alloc_failure();
    test_files_and_arguments();
    test_output_and_heads();
    test_real_meshes();
    return check_report("test_mesh_io");
}
