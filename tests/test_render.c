/*
 * The PNG renderer. Every picture is read back by the minimal PNG decoder below
 * (signature, chunk by chunk with every CRC-32 computed here and by zlib, IHDR, the
 * IDAT stream inflated by zlib with its Adler-32, the five row filters undone) and
 * checked pixel by pixel against what the scene must show: an icosphere of radius 1
 * coloured by height (z) with geob_colormap(), one side of it grey (unreachable), seen
 * with z up: the layout of the views and bands, the background at the corners, the
 * colour of height 0 at the centre of a view, lit more there than towards the rim,
 * higher parts lighter (the map rises), the grey staying grey, views turned by
 * 360 / n_views, the title and the colour bar; the file deflated to a fraction of its
 * rows.
 * Also the automatic up axis (a tall cylinder stands up), faces with non-finite
 * coordinates, every error (messages naming the option), a failing write (nothing left
 * behind, an old file intact) and allocation failures. Pictures go to GEOB_TEST_TMP
 * (else /tmp); render_sphere.png stays there to be looked at.
 */
#include "check.h"
#include "shapes.h"
#include "util.h"

#include "core/core.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <zlib.h>

/* ---- a minimal PNG decoder -------------------------------------------------------- */

typedef struct png_image {
    uint32_t width, height;
    uint8_t *rgb; /* height by width by 3 */
    size_t n_chunks, n_idat;
    size_t n_filter[5]; /* rows by filter type: none, sub, up, average, Paeth */
} png_image;

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* CRC-32 bit by bit from its definition, not from zlib's table. */
static uint32_t crc32_of(const uint8_t *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int b = 0; b < 8; b++)
            c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Decode an RGB 8-bit PNG; 0 with the reason in `why` if the file is not one or is
 * damaged. The zlib stream is inflated by zlib, which checks its Adler-32. */
static int png_decode(const char *path, png_image *img, char *why, size_t why_size)
{
    memset(img, 0, sizeof *img);
    int ok = 0;
    uint8_t *file = NULL, *z = NULL, *raw = NULL;
    size_t size = 0, z_len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(why, why_size, "cannot open %s", path);
        goto done;
    }
    fseek(f, 0, SEEK_END);
    size = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    file = malloc(size ? size : 1);
    z = malloc(size ? size : 1);
    if (!file || !z || fread(file, 1, size, f) != size) {
        snprintf(why, why_size, "cannot read %s", path);
        goto done;
    }
    static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size < 8 || memcmp(file, signature, 8) != 0) {
        snprintf(why, why_size, "no PNG signature");
        goto done;
    }
    size_t pos = 8;
    int seen_end = 0;
    while (!seen_end) {
        if (size - pos < 12) {
            snprintf(why, why_size, "truncated chunk at byte %zu", pos);
            goto done;
        }
        uint32_t len = be32(file + pos);
        if (len > size - pos - 12) {
            snprintf(why, why_size, "chunk at byte %zu runs past the end", pos);
            goto done;
        }
        const uint8_t *type = file + pos + 4, *data = file + pos + 8;
        uint32_t crc = crc32_of(type, 4 + (size_t)len);
        if (crc != be32(data + len) || crc != (uint32_t)crc32(0L, type, 4 + len)) {
            snprintf(why, why_size, "bad CRC of chunk %.4s at byte %zu", (const char *)type, pos);
            goto done;
        }
        img->n_chunks++;
        if (memcmp(type, "IHDR", 4) == 0) {
            if (img->n_chunks != 1 || len != 13 || data[8] != 8 || data[9] != 2 || data[10] ||
                data[11] || data[12]) {
                snprintf(why, why_size,
                         "IHDR: not first, or not 8-bit RGB, deflate, filter "
                         "set 0, no interlace");
                goto done;
            }
            img->width = be32(data);
            img->height = be32(data + 4);
        } else if (memcmp(type, "IDAT", 4) == 0) {
            memcpy(z + z_len, data, len);
            z_len += len;
            img->n_idat++;
        } else if (memcmp(type, "IEND", 4) == 0) {
            seen_end = 1;
        } else if (!(type[0] & 0x20)) {
            snprintf(why, why_size, "unknown critical chunk %.4s", (const char *)type);
            goto done;
        }
        pos += 12 + (size_t)len;
    }
    if (pos != size || !img->width || !img->height) {
        snprintf(why, why_size, "bytes after IEND, or no IHDR");
        goto done;
    }
    size_t row_bytes = 3 * (size_t)img->width + 1, raw_len = row_bytes * img->height;
    raw = malloc(raw_len + 1);
    if (!raw) {
        snprintf(why, why_size, "no memory");
        goto done;
    }
    /* one byte more than the rows: a stream that holds more is caught */
    z_stream zs = {0};
    if (inflateInit(&zs) != Z_OK) {
        snprintf(why, why_size, "inflateInit fails");
        goto done;
    }
    zs.next_in = z;
    zs.avail_in = (uInt)z_len;
    zs.next_out = raw;
    zs.avail_out = (uInt)(raw_len + 1);
    int rc = inflate(&zs, Z_FINISH);
    size_t got = raw_len + 1 - zs.avail_out, left = zs.avail_in;
    inflateEnd(&zs);
    if (rc != Z_STREAM_END || got != raw_len || left != 0) {
        snprintf(why, why_size,
                 "zlib stream: %s (inflate %d), %zu of %zu bytes of rows, %zu "
                 "bytes after its end",
                 zs.msg ? zs.msg : "ends early or runs long", rc, got, raw_len, left);
        goto done;
    }
    if (!(img->rgb = malloc(raw_len))) {
        snprintf(why, why_size, "no memory");
        goto done;
    }
    size_t n = row_bytes - 1;
    for (size_t y = 0; y < img->height; y++) {
        const uint8_t *in = raw + y * row_bytes + 1;
        uint8_t *row = img->rgb + y * n;
        const uint8_t *above = y ? row - n : NULL;
        int type = raw[y * row_bytes];
        if (type > 4) {
            snprintf(why, why_size, "row %zu has filter type %d, not 0..4", y, type);
            goto done;
        }
        img->n_filter[type]++;
        for (size_t i = 0; i < n; i++) {
            int a = i >= 3 ? row[i - 3] : 0, b = above ? above[i] : 0;
            int c = above && i >= 3 ? above[i - 3] : 0;
            int pred = type == 1   ? a
                       : type == 2 ? b
                       : type == 3 ? (a + b) / 2
                       : type == 4 ? paeth(a, b, c)
                                   : 0;
            row[i] = (uint8_t)(in[i] + pred);
        }
    }
    ok = 1;
done:
    if (f)
        fclose(f);
    free(file);
    free(z);
    free(raw);
    if (!ok) {
        free(img->rgb);
        img->rgb = NULL;
    }
    return ok;
}

/* Decode, with one check that says what was verified. */
static int load(const char *path, png_image *img)
{
    char why[300] = "";
    int ok = png_decode(path, img, why, sizeof why);
    CHECK(ok,
          "%s decodes: signature, %zu chunks with good CRCs, IHDR %u x %u 8-bit RGB, "
          "%zu IDAT inflated by zlib (Adler-32 checked), rows by filter type none %zu, sub %zu, "
          "up %zu, average %zu, Paeth %zu%s%s",
          path, img->n_chunks, img->width, img->height, img->n_idat, img->n_filter[0],
          img->n_filter[1], img->n_filter[2], img->n_filter[3], img->n_filter[4], ok ? "" : ": ",
          why);
    return ok;
}

static const uint8_t *pixel(const png_image *img, size_t x, size_t y)
{
    return img->rgb + 3 * (y * img->width + x);
}

static double luma(const uint8_t *c)
{
    return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
}

static int near_rgb(const uint8_t *got, const uint8_t *want, int tol)
{
    for (int k = 0; k < 3; k++)
        if (abs((int)got[k] - (int)want[k]) > tol)
            return 0;
    return 1;
}

/* ---- scenes -------------------------------------------------------------------------- */

static char tmp_dir[1024];

static void out_path(char *buf, size_t size, const char *name)
{
    snprintf(buf, size, "%s/%s", tmp_dir, name);
}

/* How many entries of tmp_dir start with `prefix`. */
static int count_files(const char *prefix)
{
    int n = 0;
    DIR *d = opendir(tmp_dir);
    if (!d)
        return -1;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

/* The icosphere coloured by height, grey where y > 0.5. */
static uint8_t *sphere_colors(const geob_mesh *mesh)
{
    size_t n = geob_mesh_n_verts(mesh);
    const double *x = geob_mesh_coords(mesh);
    uint8_t *rgb = malloc(3 * n);
    for (size_t v = 0; v < n; v++) {
        double value = x[3 * v + 1] > 0.5 ? INFINITY : x[3 * v + 2];
        geob_colormap(&value, 1, -1.0, 1.0, rgb + 3 * v);
    }
    return rgb;
}

/* What most tests draw: an icosphere of radius 1 coloured by sphere_colors(), and where
 * its picture goes. */
typedef struct sphere_scene {
    geob_mesh *sphere;
    uint8_t *rgb;
    char path[1200];
} sphere_scene;

static sphere_scene sphere_scene_make(int levels, const char *name)
{
    sphere_scene s = {.sphere = shape_icosphere(levels, 1.0)};
    s.rgb = sphere_colors(s.sphere);
    out_path(s.path, sizeof s.path, name);
    return s;
}

static void sphere_scene_free(sphere_scene *s)
{
    free(s->rgb);
    geob_mesh_free(s->sphere);
}

static void test_sphere(void)
{
    printf("-- an icosphere coloured by height, 3 views of 200 x 160, title and bar\n");
    sphere_scene s = sphere_scene_make(4, "render_sphere.png");
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = 200;
    o.height = 160;
    o.up_axis = 2;
    o.title = "icosphere: height z (grey where y > 0.5)";
    o.bar_lo = -1.0;
    o.bar_hi = 1.0;
    o.bar_label = "height";
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_OK, NULL);
    png_image img;
    if (!load(s.path, &img))
        goto done;
    /* text scale 1 (height 160 < 480): title band 16 rows, bar band 40 */
    const size_t top = 16, w = 200, h = 160;
    CHECK(img.width == 3 * w && img.height == top + h + 40,
          "size %u x %u (want 3 views of 200 = 600 wide, 16 + 160 + 40 = 216 tall)", img.width,
          img.height);
    if (img.width != 3 * w || img.height != top + h + 40)
        goto done_img;
    static const uint8_t white[3] = {255, 255, 255};
    const size_t corners[][2] = {{0, 0},  {599, 0},   {0, 215},  {599, 215},
                                 {0, 16}, {199, 175}, {200, 16}, {399, 175}};
    int corners_ok = 1;
    for (size_t i = 0; i < sizeof corners / sizeof *corners; i++)
        corners_ok &= near_rgb(pixel(&img, corners[i][0], corners[i][1]), white, 0);
    CHECK(corners_ok, "picture and view corners are the white background");

    /* view 0 looks along +x (z up; x before y on the tie), screen right is +y; the
     * sphere's radius is 0.9 * 160 / 2 = 72 pixels */
    const double r = 72.0;
    const size_t cy = top + h / 2;
    uint8_t mid[3];
    double zero = 0.0;
    geob_colormap(&zero, 1, -1.0, 1.0, mid);
    const uint8_t *c = pixel(&img, w / 2, cy);
    CHECK(near_rgb(c, mid, 8),
          "view 0 centre (%u %u %u) is the colour of height 0 (%u %u %u), "
          "fully lit, +-8",
          c[0], c[1], c[2], mid[0], mid[1], mid[2]);
    const uint8_t *left = pixel(&img, (size_t)(w / 2 - 0.8 * r), cy);
    double ratio = luma(left) / luma(c);
    /* at y = -0.8 the normal is 53 degrees off the headlight: 0.3 + 0.7 * 0.6 = 0.72 */
    CHECK(ratio > 0.6 && ratio < 0.85,
          "lit by a headlight: at 0.8 radius left of the centre "
          "luminance is %.3f of the centre's (want about 0.72)",
          ratio);
    const uint8_t *up = pixel(&img, w / 2, (size_t)(cy - 0.6 * r));
    const uint8_t *down = pixel(&img, w / 2, (size_t)(cy + 0.6 * r));
    CHECK(luma(up) > luma(down) + 40,
          "z is up: 0.6 above the centre (luminance %.0f) is "
          "lighter than 0.6 below (%.0f), as the map rises",
          luma(up), luma(down));
    const uint8_t *g = pixel(&img, (size_t)(w / 2 + 0.75 * r), cy);
    CHECK(g[0] == g[1] && g[1] == g[2] && g[0] > 80 && g[0] < 118,
          "unreachable stays grey: at y = 0.75 (%u %u %u), 128 shaded to about 97", g[0], g[1],
          g[2]);
    const uint8_t *edge = pixel(&img, (size_t)(w / 2 + 0.45 * r), cy);
    CHECK(!(edge[0] == edge[1] && edge[1] == edge[2]),
          "at y = 0.45, just short of the grey, "
          "still coloured (%u %u %u)",
          edge[0], edge[1], edge[2]);
    /* view 1 turns 120 degrees: its centre is the sphere point (-1/2, sqrt(3)/2, 0),
     * grey; view 2 sees (-1/2, -sqrt(3)/2, 0), coloured as view 0's centre */
    const uint8_t *c1 = pixel(&img, w + w / 2, cy), *c2 = pixel(&img, 2 * w + w / 2, cy);
    CHECK(c1[0] == c1[1] && c1[1] == c1[2] && c1[0] > 120 && c1[0] <= 128,
          "view 1 (120 degrees) faces the grey side: centre %u %u %u", c1[0], c1[1], c1[2]);
    CHECK(near_rgb(c2, mid, 8), "view 2 (240 degrees) centre %u %u %u is height 0 again", c2[0],
          c2[1], c2[2]);

    size_t ink = 0;
    for (size_t y = 0; y < top; y++)
        for (size_t x = 0; x < img.width; x++)
            ink += luma(pixel(&img, x, y)) < 100;
    CHECK(ink > 100, "the title is drawn: %zu dark pixels in the top band", ink);
    /* the bar: rows 14..23 of the band; its middle shows the middle of the map */
    const size_t bar_y = top + h + 19;
    const uint8_t *b = pixel(&img, img.width / 2, bar_y);
    CHECK(near_rgb(b, mid, 3), "bar middle %u %u %u = colour of 0, the middle of -1..1", b[0], b[1],
          b[2]);
    size_t x0 = img.width / 2; /* to the bar's outline, the last column before white */
    while (x0 > 0 && !near_rgb(pixel(&img, x0 - 1, bar_y), white, 0))
        x0--;
    uint8_t lo[3], hi[3];
    double m1 = -1.0, p1 = 1.0;
    geob_colormap(&m1, 1, -1.0, 1.0, lo);
    geob_colormap(&p1, 1, -1.0, 1.0, hi);
    size_t x1 = img.width - 1 - x0; /* centred */
    const uint8_t *bl = pixel(&img, x0 + 1, bar_y), *bh = pixel(&img, x1 - 1, bar_y);
    CHECK(near_rgb(bl, lo, 6) && near_rgb(bh, hi, 6) && x1 - x0 >= 120,
          "bar from column %zu to %zu: ends %u %u %u and %u %u %u are the map's ends", x0, x1,
          bl[0], bl[1], bl[2], bh[0], bh[1], bh[2]);
    ink = 0;
    for (size_t y = top + h + 27; y < top + h + 34; y++)
        for (size_t x = 0; x < x0 + 20; x++)
            ink += luma(pixel(&img, x, y)) < 100;
    CHECK(ink > 10, "the low end's label is printed below the bar (%zu dark pixels)", ink);
done_img:
    free(img.rgb);
done:
    sphere_scene_free(&s);
}

static void test_layout(void)
{
    printf("-- defaults, view counts, background\n");
    sphere_scene s = sphere_scene_make(2, "render_layout.png");
    png_image img;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, NULL), GEOB_OK, NULL);
    if (load(s.path, &img)) {
        CHECK(img.width == 1440 && img.height == 480,
              "defaults: 3 views of 480 x 480, no "
              "bands: %u x %u",
              img.width, img.height);
        size_t size, raw = (3 * 1440 + 1) * 480;
        free(test_slurp(s.path, &size));
        CHECK(size < raw / 8, "deflated: a file of %zu bytes for %zu bytes of rows (%.1f %%)", size,
              raw, 100.0 * (double)size / (double)raw);
        CHECK(img.n_filter[0] + img.n_filter[1] + img.n_filter[2] + img.n_filter[3] +
                          img.n_filter[4] ==
                      480 &&
                  img.n_filter[0] < 480,
              "every row filtered, not all "
              "by none (the filters a row's bytes chose)");
        free(img.rgb);
    }
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = 64;
    o.height = 48;
    const int views[] = {1, 4, 6};
    for (int i = 0; i < 3; i++) {
        o.n_views = views[i];
        CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_OK, NULL);
        if (load(s.path, &img)) {
            CHECK(img.width == (uint32_t)(64 * views[i]) && img.height == 48,
                  "%d view(s) of 64 x 48: %u x %u", views[i], img.width, img.height);
            free(img.rgb);
        }
    }
    static const uint8_t navy[3] = {20, 30, 60};
    o.n_views = 2;
    o.height = 480; /* text scale 2: bands of 32 and 80 rows */
    o.background = navy;
    o.title = "dark";
    o.bar_label = "";
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_OK, NULL);
    if (load(s.path, &img)) {
        CHECK(img.width == 128 && img.height == 32 + 480 + 80,
              "height 480: bands of 32 and 80 "
              "rows: %u x %u (want 128 x 592)",
              img.width, img.height);
        const uint8_t *c = pixel(&img, 0, 0), *d = pixel(&img, 127, img.height - 1);
        CHECK(near_rgb(c, navy, 0) && near_rgb(d, navy, 0),
              "background 20 30 60 at the corners "
              "(%u %u %u, %u %u %u)",
              c[0], c[1], c[2], d[0], d[1], d[2]);
        size_t light = 0;
        for (size_t y = 0; y < 32; y++)
            for (size_t x = 0; x < img.width; x++)
                light += luma(pixel(&img, x, y)) > 200;
        CHECK(light > 50, "on a dark background the title is light (%zu light pixels)", light);
        free(img.rgb);
    }
    sphere_scene_free(&s);
}

/* Rows and columns of non-background pixels through the centre of view 0. */
static void extents(const png_image *img, size_t w, size_t h, size_t *rows, size_t *cols)
{
    *rows = *cols = 0;
    for (size_t y = 0; y < h; y++)
        *rows += pixel(img, w / 2, y)[0] != 255 || pixel(img, w / 2, y)[1] != 255;
    for (size_t x = 0; x < w; x++)
        *cols += pixel(img, x, h / 2)[0] != 255 || pixel(img, x, h / 2)[1] != 255;
}

static void test_up_axis(void)
{
    printf("-- the automatic up axis: a cylinder of radius 1 and height 4 along z\n");
    geob_mesh *cyl = shape_cylinder(48, 17, 1.0, 4.0);
    size_t n = geob_mesh_n_verts(cyl);
    uint8_t *rgb = malloc(3 * n);
    const double *x = geob_mesh_coords(cyl);
    for (size_t v = 0; v < n; v++)
        geob_colormap(&x[3 * v + 2], 1, 0.0, 4.0, rgb + 3 * v);
    char path[1200];
    out_path(path, sizeof path, "render_cylinder.png");
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = o.height = 100;
    o.n_views = 1;
    png_image img;
    size_t rows, cols;
    CHECK_STATUS(geob_render_png(cyl, rgb, path, &o), GEOB_OK, NULL);
    if (load(path, &img)) {
        extents(&img, 100, 100, &rows, &cols);
        /* fitted to 90 rows; 45 columns wide */
        CHECK(rows >= 88 && rows <= 92 && cols >= 43 && cols <= 47,
              "up_axis -1: standing, "
              "%zu rows tall (want 90) and %zu columns wide (want 45)",
              rows, cols);
        const uint8_t *t = pixel(&img, 50, 10), *b = pixel(&img, 50, 89);
        CHECK(luma(t) > luma(b) + 40,
              "its top (z = 4, luminance %.0f) is up, lighter than its "
              "bottom (%.0f)",
              luma(t), luma(b));
        free(img.rgb);
    }
    o.up_axis = 0;
    CHECK_STATUS(geob_render_png(cyl, rgb, path, &o), GEOB_OK, NULL);
    if (load(path, &img)) {
        extents(&img, 100, 100, &rows, &cols);
        CHECK(cols >= 88 && cols <= 92 && rows >= 43 && rows <= 47,
              "up_axis 0 (x): lying, "
              "%zu columns wide (want 90), %zu rows tall (want 45)",
              cols, rows);
        free(img.rgb);
    }
    free(rgb);
    geob_mesh_free(cyl);
}

static void test_nonfinite(void)
{
    printf("-- faces with non-finite coordinates, meshes with nothing to draw\n");
    const double xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, NAN, 0.5, 0};
    const geob_id faces[] = {0, 1, 2, 0, 2, 3, 1, 4, 2};
    const uint8_t rgb[15] = {200, 40, 40, 200, 40, 40, 200, 40, 40, 200, 40, 40, 0, 0, 0};
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.keep_invalid = 1;
    geob_mesh *mesh = NULL;
    CHECK_STATUS(geob_mesh_create(5, xyz, 3, faces, &mo, &mesh), GEOB_OK, NULL);
    char path[1200];
    out_path(path, sizeof path, "render_nan.png");
    geob_render_options o;
    geob_render_options_init(&o);
    o.n_views = 1;
    o.width = o.height = 50;
    CHECK_STATUS(geob_render_png(mesh, rgb, path, &o), GEOB_OK, NULL);
    png_image img;
    if (load(path, &img)) {
        /* the unit square seen face on fills 45 x 45 pixels in the middle, lit fully */
        const uint8_t *c = pixel(&img, 25, 25), *k = pixel(&img, 1, 25);
        CHECK(c[0] >= 195 && c[1] <= 45 && k[0] == 255 && k[1] == 255,
              "the face with a NaN corner is left out; the square is drawn red (%u %u %u), "
              "outside it white (%u %u %u)",
              c[0], c[1], c[2], k[0], k[1], k[2]);
        free(img.rgb);
    }
    geob_mesh_free(mesh);

    const geob_id only_nan[] = {1, 4, 2};
    CHECK_STATUS(geob_mesh_create(5, xyz, 1, only_nan, &mo, &mesh), GEOB_OK, NULL);
    CHECK_STATUS(geob_render_png(mesh, rgb, path, &o), GEOB_EMESH, "non-finite coordinate");
    geob_mesh_free(mesh);
    CHECK_STATUS(geob_mesh_create(3, xyz, 0, NULL, &mo, &mesh), GEOB_OK, NULL);
    CHECK_STATUS(geob_render_png(mesh, rgb, path, &o), GEOB_EMESH, "has no faces");
    geob_mesh_free(mesh);
}

static void test_errors(void)
{
    printf("-- errors\n");
    sphere_scene s = sphere_scene_make(1, "render_error.png");
    CHECK_STATUS(geob_render_png(NULL, s.rgb, s.path, NULL), GEOB_EINVAL, "mesh is NULL");
    CHECK_STATUS(geob_render_png(s.sphere, NULL, s.path, NULL), GEOB_EINVAL, "rgb is NULL");
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, NULL, NULL), GEOB_EINVAL, "path is NULL");

    geob_render_options o;
    geob_render_options_init(&o);
    o.width = 15;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL,
                 "width = 15, must be 16..4096");
    geob_render_options_init(&o);
    o.height = 4097;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL, "height = 4097");
    geob_render_options_init(&o);
    o.n_views = 0;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL,
                 "n_views = 0, must be 1..6");
    o.n_views = 7;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL, "n_views = 7");
    geob_render_options_init(&o);
    o.up_axis = 3;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL, "up_axis = 3");
    geob_render_options_init(&o);
    o.bar_label = "d";
    o.bar_lo = NAN;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL, "bar_lo = nan");
    o.bar_lo = 2.0;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL,
                 "bar_lo = 2 is above bar_hi = 1");
    o.bar_label = NULL;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_OK, NULL); /* no bar: unused */
    o.struct_size = 0;
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_EINVAL, "struct_size = 0");

    printf("-- failing writes\n");
    char bad[1300];
    snprintf(bad, sizeof bad, "%s/no-such-directory/x.png", tmp_dir);
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, bad, NULL), GEOB_EIO, "no-such-directory/x.png");
    /* a directory as the target: refused before anything is written */
    char dir[1200];
    out_path(dir, sizeof dir, "render_target_dir");
    mkdir(dir, 0755);
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, dir, NULL), GEOB_EIO,
                 "render_target_dir: is a directory");
    CHECK(count_files("render_target_dir.tmp") == 0, "no temporary left beside the directory");
    sphere_scene_free(&s);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    sphere_scene s = sphere_scene_make(2, "render_alloc.png");
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = o.height = 32;
    o.title = "old";
    CHECK_STATUS(geob_render_png(s.sphere, s.rgb, s.path, &o), GEOB_OK, NULL);
    size_t old_size, now_size;
    char *old = test_slurp(s.path, &old_size);
    o.title = "new";
    o.bar_label = "bar";
    size_t k, failures = 0, intact = 0;
    for (k = 1; k < 100; k++) {
        geob_alloc_fail_after(k);
        geob_status st = geob_render_png(s.sphere, s.rgb, s.path, &o);
        geob_alloc_fail_after(0);
        if (st == GEOB_OK)
            break;
        failures += st == GEOB_ENOMEM && strstr(geob_errmsg(), "memory") != NULL;
        char *now = test_slurp(s.path, &now_size);
        intact += old && now && now_size == old_size && memcmp(now, old, old_size) == 0;
        free(now);
    }
    CHECK(failures == k - 1 && k > 3,
          "allocations 1..%zu failing each give GEOB_ENOMEM with a "
          "message; with allocation %zu failing the call succeeds",
          k - 1, k);
    CHECK(intact == k - 1, "after each failure the old picture is intact (%zu of %zu)", intact,
          k - 1);
    CHECK(count_files("render_alloc.png.tmp") == 0, "no temporary files left");
    png_image img;
    if (load(s.path, &img)) {
        CHECK(img.height == 16 + 32 + 40,
              "the last call wrote the new picture, with its bar "
              "(%u rows, want 88)",
              img.height);
        free(img.rgb);
    }
    free(old);
    sphere_scene_free(&s);
}

/* The overlays: a second panel, views from given directions, isolines, the marker and a
 * polyline, each where it should be on a flat square seen face on; their option
 * errors. */
static void test_overlays(void)
{
    printf("-- panels, view directions, isolines, marker, polyline\n");
    /* the unit square in z = 0, 21 x 21 vertices, white */
    geob_mesh *sq = shape_grid(21, 21, 1.0, 1.0, 0.0, 0, 1);
    size_t n = geob_mesh_n_verts(sq);
    const double *x = geob_mesh_coords(sq);
    uint8_t *white = malloc(3 * n), *red = malloc(3 * n);
    double *value = malloc(n * sizeof *value);
    for (size_t v = 0; v < n; v++) {
        memset(white + 3 * v, 255, 3);
        red[3 * v] = 220;
        red[3 * v + 1] = red[3 * v + 2] = 40;
        value[v] = x[3 * v]; /* isolines at x = 0.25, 0.5, 0.75 */
    }
    char path[1200];
    out_path(path, sizeof path, "render_overlays.png");
    static const uint8_t grey_bg[3] = {150, 150, 150};
    /* from below: x runs right to left (the default view would look from above) */
    const double from_z[3] = {0, 0, -2.385};
    geob_render_options o;
    geob_render_options_init(&o);
    o.width = o.height = 200;
    o.n_views = 1;
    o.view_dirs = from_z;
    o.background = grey_bg;
    o.rgb_below = red;
    png_image img;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_OK, NULL);
    if (load(path, &img)) {
        const uint8_t *top = pixel(&img, 100, 100), *below = pixel(&img, 100, 300);
        CHECK(img.height == 400 && luma(top) > 200 && below[0] > 150 && below[1] < 80,
              "a second panel below: 200 x %u, white above (%u), red below (%u %u)", img.height,
              top[0], below[0], below[1]);
        free(img.rgb);
    }
    o.rgb_below = NULL;
    o.scalars = value;
    o.isoline_step = 0.25;
    o.marker = shape_nearest_vertex(sq, 0.5, 0.5, 0);
    const double diagonal[6] = {0.1, 0.9, 0.001, 0.9, 0.1, 0.001};
    o.polyline = diagonal;
    o.n_polyline = 2;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_OK, NULL);
    if (load(path, &img)) {
        /* the square fills the middle 90 %, seen from below: x = 0.25 is column
         * 10 + 0.75 * 180 = 145 */
        size_t dark_at_iso = 0, dark_between = 0;
        for (size_t y = 150; y < 190; y++) { /* below the polyline's reach */
            dark_at_iso += luma(pixel(&img, 145, y)) < 100 || luma(pixel(&img, 144, y)) < 100;
            dark_between += luma(pixel(&img, 160, y)) < 100;
        }
        const uint8_t *centre = pixel(&img, 100, 100);
        size_t ring = 0;
        for (size_t dx = 1; dx < 12; dx++)
            ring += luma(pixel(&img, 100 + dx, 100)) < 100;
        /* the polyline from (0.1, 0.9) to (0.9, 0.1), through (0.3, 0.7): column 136,
         * row 64 (rows grow down) */
        double on_line = luma(pixel(&img, 136, 64)), off_line = luma(pixel(&img, 64, 64));
        /* none along the square's edge (x = 1, column 10): beyond it lies no value */
        size_t dark_edge = 0;
        for (size_t y = 150; y < 190; y++)
            dark_edge += luma(pixel(&img, 10, y)) < 100 || luma(pixel(&img, 11, y)) < 100;
        CHECK(dark_at_iso >= 35 && dark_between == 0 && dark_edge == 0,
              "isolines at x = 0.25: "
              "%zu of 40 rows dark there, %zu between, %zu along the square's edge",
              dark_at_iso, dark_between, dark_edge);
        CHECK(ring >= 2 && luma(centre) < 255,
              "the marker ringed at the centre (%zu dark "
              "pixels across its ring)",
              ring);
        CHECK(on_line < 100 && off_line > 200,
              "the polyline drawn on its diagonal (%.0f), not "
              "off it (%.0f)",
              on_line, off_line);
        free(img.rgb);
    }
    /* what a caller can get wrong */
    const double zero[3] = {0, 0, 0};
    o.view_dirs = zero;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "view_dirs[0]");
    o.view_dirs = from_z;
    o.scalars = NULL;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "without scalars");
    o.scalars = value;
    o.isoline_step = -1;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "isoline_step = -1");
    o.isoline_step = 0;
    o.polyline = NULL;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "polyline is NULL");
    o.polyline = diagonal;
    o.rgb_below = red;
    o.bar_below_label = "e";
    o.bar_below_lo = 2;
    o.bar_below_hi = 1;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "bar_below_lo = 2");
    o.bar_below_lo = 0;
    o.marker = (geob_id)n;
    CHECK_STATUS(geob_render_png(sq, white, path, &o), GEOB_EINVAL, "marker = 441");
    free(white);
    free(red);
    free(value);
    geob_mesh_free(sq);
}

int main(void)
{
    const char *dir = getenv("GEOB_TEST_TMP");
    snprintf(tmp_dir, sizeof tmp_dir, "%s", dir && *dir ? dir : "/tmp");
    test_sphere();
    test_layout();
    test_up_axis();
    test_nonfinite();
    test_errors();
    test_alloc_failures();
    test_overlays();
    return check_report("test_render");
}
