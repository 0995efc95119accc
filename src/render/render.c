/*
 * geob_render_png(): a picture of a coloured mesh from a few viewpoints, drawn here and
 * encoded with zlib, so that a distance field can be looked at without a mesh viewer.
 *
 * Drawing. The up axis and the first view's axis come from the bounding box of the
 * vertices that drawable faces use (faces with a non-finite coordinate are left out).
 * View k turns the camera about the up axis by 2 pi k / n_views; its frame (right, up,
 * toward the camera) stays right-handed, so no view is mirrored. Vertices are projected
 * orthographically, at one scale for all views, each view centred on its own extent.
 * Triangles are rasterised into a supersampled buffer by edge functions evaluated at
 * sample centres, with the depth (linear in screen space for an orthographic camera)
 * kept in a float depth buffer; a sample takes the barycentric blend of the corner
 * colours, times the Lambert factor AMBIENT + (1 - AMBIENT) |n . toward| of the face's
 * unit normal n, which lights both sides alike. Corners of the unreachable grey are
 * never blended with colours (the sample is grey where they weigh more than half,
 * otherwise the coloured corners are renormalised). Each pixel is the mean of its
 * samples, background where a sample saw no face, which smooths the silhouettes.
 *
 * Text. A built-in 5 x 7 bitmap font (lower case with 2 rows of descenders) drawn at an
 * integer scale: the title in a band above the views, and below them a colour bar of
 * geob_colormap() with its end values and caption.
 *
 * Encoding (PNG, ISO/IEC 15948): signature, IHDR (colour type 2, 8 bits), IDAT chunks
 * of at most 64 KiB, IEND. Each row goes after the filter (none, sub, up, average,
 * Paeth) that leaves the smallest sum of its bytes taken as signed, libpng's rule, and
 * zlib deflates the rows at level 6. On the field picture of the shipped scan (1440 x
 * 592) the file is 0.29 MB, against 2.56 MB stored, 0.40 MB deflated without filters
 * and 0.288 MB at level 9 (measured). zlib allocates through the library's allocator.
 * The CRC-32 table of the chunks is built on the stack for each call: no global state.
 *
 * Cost: O(n_views (V + F + S)) time for V vertices, F faces and S samples a view (each
 * face scans the samples of its bounding box); memory: 3 bytes a pixel of the picture,
 * 7 bytes a sample of the view being drawn, 25 bytes a vertex, and about 300 KiB for
 * zlib's compressor and six rows of filters.
 */
#include "mesh/mesh.h"
#include "core/vec3.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#define RENDER_MARGIN 0.05 /* of each side of a view left empty */
#define RENDER_AMBIENT 0.3 /* light on a face seen edge on */
#define RENDER_MIN_SIZE 16
#define RENDER_MAX_SIZE 4096
#define RENDER_MAX_VIEWS 6
#define TITLE_BAND 16 /* rows of the title band, in text scale units */
#define BAR_BAND 40   /* rows of the bar band, in text scale units */
#define GLYPH_W 5
#define GLYPH_H 9 /* 7 rows down to the baseline, 2 of descenders */
#define GLYPH_ADVANCE 6
#define PNG_IDAT_BYTES 65536u /* compressed bytes an IDAT chunk */
#define PNG_DEFLATE_LEVEL 6   /* zlib's default; 9 saves 2 % (see above) */

static const geob_render_options render_defaults = {
    .struct_size = sizeof(geob_render_options),
    .width = 480,
    .height = 480,
    .n_views = 3,
    .up_axis = -1,
    .background = NULL,
    .title = NULL,
    .bar_lo = 0.0,
    .bar_hi = 1.0,
    .bar_label = NULL,
    .view_dirs = NULL,
    .scalars = NULL,
    .isoline_step = 0.0,
    .marker = GEOB_NONE,
    .rgb_below = NULL,
    .bar_below_lo = 0.0,
    .bar_below_hi = 1.0,
    .bar_below_label = NULL,
    .polyline = NULL,
    .n_polyline = 0,
};

GEOB_DEFINE_OPTIONS_INIT(geob_render_options_init_sized, geob_render_options, render_defaults)

static geob_status render_take_options(const geob_render_options *user, geob_render_options *o)
{
    geob_status st = geob_options_take(o, sizeof *o, &render_defaults, user, "render options");
    if (st)
        return st;
    if (o->width < RENDER_MIN_SIZE || o->width > RENDER_MAX_SIZE)
        return geob_fail(GEOB_EINVAL, "render options: width = %d, must be %d..%d", o->width,
                         RENDER_MIN_SIZE, RENDER_MAX_SIZE);
    if (o->height < RENDER_MIN_SIZE || o->height > RENDER_MAX_SIZE)
        return geob_fail(GEOB_EINVAL, "render options: height = %d, must be %d..%d", o->height,
                         RENDER_MIN_SIZE, RENDER_MAX_SIZE);
    if (o->n_views < 1 || o->n_views > RENDER_MAX_VIEWS)
        return geob_fail(GEOB_EINVAL, "render options: n_views = %d, must be 1..%d", o->n_views,
                         RENDER_MAX_VIEWS);
    if (o->up_axis < -1 || o->up_axis > 2)
        return geob_fail(GEOB_EINVAL,
                         "render options: up_axis = %d, must be 0, 1, 2 (x, y, z) "
                         "or -1 (automatic)",
                         o->up_axis);
    const struct {
        const char *label, *name;
        double lo, hi;
    } bars[2] = {{o->bar_label, "bar", o->bar_lo, o->bar_hi},
                 {o->bar_below_label, "bar_below", o->bar_below_lo, o->bar_below_hi}};
    for (int b = 0; b < 2; b++) {
        if (!bars[b].label)
            continue;
        if (!isfinite(bars[b].lo) || !isfinite(bars[b].hi))
            return geob_fail(GEOB_EINVAL,
                             "render options: %s_lo = %g, %s_hi = %g, must be "
                             "finite",
                             bars[b].name, bars[b].lo, bars[b].name, bars[b].hi);
        if (bars[b].lo > bars[b].hi)
            return geob_fail(GEOB_EINVAL, "render options: %s_lo = %g is above %s_hi = %g",
                             bars[b].name, bars[b].lo, bars[b].name, bars[b].hi);
    }
    if (!(o->isoline_step >= 0) || !isfinite(o->isoline_step))
        return geob_fail(GEOB_EINVAL,
                         "render options: isoline_step = %g, must be finite and "
                         ">= 0",
                         o->isoline_step);
    if (o->isoline_step > 0 && !o->scalars)
        return geob_fail(GEOB_EINVAL, "render options: isoline_step = %g without scalars",
                         o->isoline_step);
    if (o->n_polyline && !o->polyline)
        return geob_fail(GEOB_EINVAL, "render options: n_polyline = %zu, polyline is NULL",
                         o->n_polyline);
    for (int k = 0; o->view_dirs && k < o->n_views; k++) {
        const double *d = o->view_dirs + 3 * k;
        if (!(isfinite(d[0]) && isfinite(d[1]) && isfinite(d[2])) || !(vec3_norm(d) > 0))
            return geob_fail(GEOB_EINVAL,
                             "render options: view_dirs[%d] = (%g, %g, %g), must "
                             "be finite and not 0",
                             k, d[0], d[1], d[2]);
    }
    return GEOB_OK;
}

/* ---- the font ------------------------------------------------------------------- */

/* Printable ASCII, 32..126, eight glyphs to a sheet, each 5 columns and a space wide;
 * '#' is ink. Rows 0-6 run from the cap line to the baseline, rows 7-8 are descenders. */
static const char font_sheets[12][GLYPH_H][8 * GLYPH_ADVANCE + 1] = {
    {/*  space   !       "       #       $       %       &       '     */
     "..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#.. ",
     "..... ..#.. .#.#. .#.#. .#### ##..# #..#. ..#.. ",
     "..... ..#.. ..... ##### #.#.. ...#. #.#.. ..... ",
     "..... ..#.. ..... .#.#. .###. ..#.. .#... ..... ",
     "..... ..#.. ..... ##### ..#.# .#... #.#.# ..... ",
     "..... ..... ..... .#.#. ####. #..## #..#. ..... ",
     "..... ..#.. ..... .#.#. ..#.. ...## .##.# ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  (       )       *       +       ,       -       .       /     */
     "...#. .#... ..... ..... ..... ..... ..... ..... ",
     "..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....# ",
     ".#... ...#. #.#.# ..#.. ..... ..... ..... ...#. ",
     ".#... ...#. .###. ##### ..... ##### ..... ..#.. ",
     ".#... ...#. #.#.# ..#.. ..... ..... ..... .#... ",
     "..#.. ..#.. ..#.. ..#.. .##.. ..... .##.. #.... ",
     "...#. .#... ..... ..... .##.. ..... .##.. ..... ",
     "..... ..... ..... ..... ..#.. ..... ..... ..... ",
     "..... ..... ..... ..... .#... ..... ..... ..... "},
    {/*  0       1       2       3       4       5       6       7     */
     ".###. ..#.. .###. ##### ...#. ##### ..##. ##### ",
     "#...# .##.. #...# ...#. ..##. #.... .#... ....# ",
     "#..## ..#.. ....# ..#.. .#.#. ####. #.... ...#. ",
     "#.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#.. ",
     "##..# ..#.. ..#.. ....# ##### ....# #...# .#... ",
     "#...# ..#.. .#... #...# ...#. #...# #...# .#... ",
     ".###. .###. ##### .###. ...#. .###. .###. .#... ",
     "..... ..... ..... ..... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  8       9       :       ;       <       =       >       ?     */
     ".###. .###. ..... ..... ...#. ..... .#... .###. ",
     "#...# #...# .##.. .##.. ..#.. ..... ..#.. #...# ",
     "#...# #...# .##.. .##.. .#... ##### ...#. ....# ",
     ".###. .#### ..... ..... #.... ..... ....# ...#. ",
     "#...# ....# .##.. .##.. .#... ##### ...#. ..#.. ",
     "#...# ...#. .##.. .##.. ..#.. ..... ..#.. ..... ",
     ".###. .##.. ..... ..#.. ...#. ..... .#... ..#.. ",
     "..... ..... ..... .#... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  @       A       B       C       D       E       F       G     */
     ".###. .###. ####. .###. ####. ##### ##### .###. ",
     "#...# #...# #...# #...# #...# #.... #.... #...# ",
     "#.### #...# #...# #.... #...# #.... #.... #.... ",
     "#.#.# ##### ####. #.... #...# ####. ####. #.### ",
     "#.### #...# #...# #.... #...# #.... #.... #...# ",
     "#.... #...# #...# #...# #...# #.... #.... #...# ",
     ".###. #...# ####. .###. ####. ##### #.... .#### ",
     "..... ..... ..... ..... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  H       I       J       K       L       M       N       O     */
     "#...# .###. ..### #...# #.... #...# #...# .###. ",
     "#...# ..#.. ...#. #..#. #.... ##.## #...# #...# ",
     "#...# ..#.. ...#. #.#.. #.... #.#.# ##..# #...# ",
     "##### ..#.. ...#. ##... #.... #.#.# #.#.# #...# ",
     "#...# ..#.. ...#. #.#.. #.... #...# #..## #...# ",
     "#...# ..#.. #..#. #..#. #.... #...# #...# #...# ",
     "#...# .###. .##.. #...# ##### #...# #...# .###. ",
     "..... ..... ..... ..... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  P       Q       R       S       T       U       V       W     */
     "####. .###. ####. .#### ##### #...# #...# #...# ",
     "#...# #...# #...# #.... ..#.. #...# #...# #...# ",
     "#...# #...# #...# #.... ..#.. #...# #...# #...# ",
     "####. #...# ####. .###. ..#.. #...# #...# #.#.# ",
     "#.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.# ",
     "#.... #..#. #..#. ....# ..#.. #...# .#.#. #.#.# ",
     "#.... .##.# #...# ####. ..#.. .###. ..#.. .#.#. ",
     "..... ..... ..... ..... ..... ..... ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  X       Y       Z       [       \       ]       ^       _     */
     "#...# #...# ##### .###. ..... .###. ..#.. ..... ",
     "#...# #...# ....# .#... #.... ...#. .#.#. ..... ",
     ".#.#. .#.#. ...#. .#... .#... ...#. #...# ..... ",
     "..#.. ..#.. ..#.. .#... ..#.. ...#. ..... ..... ",
     ".#.#. ..#.. .#... .#... ...#. ...#. ..... ..... ",
     "#...# ..#.. #.... .#... ....# ...#. ..... ..... ",
     "#...# ..#.. ##### .###. ..... .###. ..... ..... ",
     "..... ..... ..... ..... ..... ..... ..... ##### ",
     "..... ..... ..... ..... ..... ..... ..... ..... "},
    {/*  `       a       b       c       d       e       f       g     */
     ".#... ..... #.... ..... ....# ..... ..##. ..... ",
     "..#.. ..... #.... ..... ....# ..... .#..# ..... ",
     "..... .###. #.##. .###. .##.# .###. .#... .#### ",
     "..... ....# ##..# #.... #..## #...# ###.. #...# ",
     "..... .#### #...# #.... #...# ##### .#... #...# ",
     "..... #...# #...# #...# #...# #.... .#... #...# ",
     "..... .#### ####. .###. .#### .###. .#... .#### ",
     "..... ..... ..... ..... ..... ..... ..... ....# ",
     "..... ..... ..... ..... ..... ..... ..... .###. "},
    {/*  h       i       j       k       l       m       n       o     */
     "#.... ..#.. ...#. #.... .##.. ..... ..... ..... ",
     "#.... ..... ..... #.... ..#.. ..... ..... ..... ",
     "#.##. .##.. ..##. #..#. ..#.. ##.#. #.##. .###. ",
     "##..# ..#.. ...#. #.#.. ..#.. #.#.# ##..# #...# ",
     "#...# ..#.. ...#. ##... ..#.. #.#.# #...# #...# ",
     "#...# ..#.. ...#. #.#.. ..#.. #...# #...# #...# ",
     "#...# .###. ...#. #..#. .###. #...# #...# .###. ",
     "..... ..... #..#. ..... ..... ..... ..... ..... ",
     "..... ..... .##.. ..... ..... ..... ..... ..... "},
    {/*  p       q       r       s       t       u       v       w     */
     "..... ..... ..... ..... .#... ..... ..... ..... ",
     "..... ..... ..... ..... .#... ..... ..... ..... ",
     "####. .#### #.##. .#### ###.. #...# #...# #...# ",
     "#...# #...# ##..# #.... .#... #...# #...# #...# ",
     "#...# #...# #.... .###. .#... #...# #...# #.#.# ",
     "#...# #...# #.... ....# .#..# #..## .#.#. #.#.# ",
     "####. .#### #.... ####. ..##. .##.# ..#.. .#.#. ",
     "#.... ....# ..... ..... ..... ..... ..... ..... ",
     "#.... ....# ..... ..... ..... ..... ..... ..... "},
    {/*  x       y       z       {       |       }       ~     (none) */
     "..... ..... ..... ...#. ..#.. .#... ..... ..... ",
     "..... ..... ..... ..#.. ..#.. ..#.. ..... ..... ",
     "#...# #...# ##### ..#.. ..#.. ..#.. .#... ..... ",
     ".#.#. #...# ...#. .#... ..#.. ...#. #.#.# ..... ",
     "..#.. #...# ..#.. ..#.. ..#.. ..#.. ...#. ..... ",
     ".#.#. #...# .#... ..#.. ..#.. ..#.. ..... ..... ",
     "#...# .#### ##### ...#. ..#.. .#... ..... ..... ",
     "..... ....# ..... ..... ..... ..... ..... ..... ",
     "..... .###. ..... ..... ..... ..... ..... ..... "},
};

/* Whether glyph `c` has ink at column x, row y; characters outside 32..126 are '?'. */
static bool glyph_ink(unsigned char c, int x, int y)
{
    if (c < 32 || c > 126)
        c = '?';
    int g = c - 32;
    return font_sheets[g / 8][y][(g % 8) * GLYPH_ADVANCE + x] == '#';
}

/* ---- the picture ---------------------------------------------------------------- */

typedef struct picture {
    size_t width, height; /* pixels */
    uint8_t *rgb;         /* height by width by 3, rows top down */
} picture;

static void fill_rect(picture *pic, long x0, long y0, long w, long h, const uint8_t *color)
{
    long x1 = x0 + w, y1 = y0 + h;
    x0 = x0 < 0 ? 0 : x0;
    y0 = y0 < 0 ? 0 : y0;
    x1 = x1 > (long)pic->width ? (long)pic->width : x1;
    y1 = y1 > (long)pic->height ? (long)pic->height : y1;
    for (long y = y0; y < y1; y++)
        for (long x = x0; x < x1; x++)
            memcpy(pic->rgb + 3 * ((size_t)y * pic->width + (size_t)x), color, 3);
}

/* Pixels of `text` across at `scale`. */
static long text_width(const char *text, int scale)
{
    size_t n = strlen(text);
    return n ? ((long)n * GLYPH_ADVANCE - 1) * scale : 0;
}

/* The largest scale <= `scale` at which text fits in `room` pixels, at least 1. */
static int text_fit(const char *text, int scale, long room)
{
    while (scale > 1 && text_width(text, scale) > room)
        scale--;
    return scale;
}

/* Draw text with its cap line at row y, from column x; what falls outside is cut. */
static void draw_text(picture *pic, long x, long y, const char *text, int scale,
                      const uint8_t *color)
{
    for (const char *c = text; *c; c++, x += GLYPH_ADVANCE * scale) {
        if (x >= (long)pic->width)
            break;
        for (int gy = 0; gy < GLYPH_H; gy++)
            for (int gx = 0; gx < GLYPH_W; gx++)
                if (glyph_ink((unsigned char)*c, gx, gy))
                    fill_rect(pic, x + gx * scale, y + gy * scale, scale, scale, color);
    }
}

/* ---- views ---------------------------------------------------------------------- */

/* One camera: unit vectors to the right, up and toward the camera (right-handed). */
typedef struct view_frame {
    double right[3], up[3], toward[3];
} view_frame;

/* A view being drawn: samples (supersampled pixels), their colours and depths. */
typedef struct view_buffer {
    size_t width, height; /* samples */
    uint8_t *rgb;         /* height by width by 3 */
    float *depth;         /* height by width; -INFINITY: no face seen */
    float *value;         /* height by width: the scalars interpolated (NaN: none), or NULL */
} view_buffer;

/* Whether face f has three finite corners. */
static bool face_drawable(const geob_mesh *mesh, size_t f)
{
    for (int c = 0; c < 3; c++) {
        const double *p = mesh->xyz + 3 * (size_t)mesh->faces[3 * f + c];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            return false;
    }
    return true;
}

/* The up axis and the first view's axis (see geob_render_png() in geobound.h) from the
 * extents of the box around the vertices in use. */
static void choose_axes(const double *extent, int up_axis, int *up, int *depth)
{
    if (up_axis < 0) {
        static const int order[3] = {1, 2, 0}; /* ties go to y, then z, then x */
        up_axis = order[0];
        for (int k = 1; k < 3; k++)
            if (extent[order[k]] > extent[up_axis])
                up_axis = order[k];
    }
    int a = (up_axis + 1) % 3, b = (up_axis + 2) % 3; /* a comes first on a tie */
    *up = up_axis;
    *depth = extent[b] < extent[a] ? b : a;
}

/* The frame of a view from direction dir (toward the camera), its up the up axis made
 * square to it, or the next axis where the two are parallel. */
static view_frame frame_of_dir(const double *dir, int up)
{
    view_frame fr;
    double len = vec3_norm(dir);
    for (int i = 0; i < 3; i++)
        fr.toward[i] = dir[i] / len;
    for (int attempt = 0; attempt < 3; attempt++) {
        double u[3] = {0, 0, 0};
        u[(up + attempt) % 3] = 1.0;
        double along = vec3_dot(u, fr.toward);
        for (int i = 0; i < 3; i++)
            fr.up[i] = u[i] - along * fr.toward[i];
        double n = vec3_norm(fr.up);
        if (n > 1e-6) {
            for (int i = 0; i < 3; i++)
                fr.up[i] /= n;
            break;
        }
    }
    vec3_cross(fr.up, fr.toward, fr.right);
    return fr;
}

/* The frame of view k of n, turned about up from the first by 2 pi k / n. */
static view_frame frame_of_view(int up, int depth, int k, int n)
{
    view_frame fr;
    double u[3] = {0, 0, 0}, d[3] = {0, 0, 0}, r[3];
    u[up] = 1.0;
    d[depth] = 1.0;
    vec3_cross(u, d, r);
    double a = 2.0 * GEOB_PI * k / n, ca = cos(a), sa = sin(a);
    for (int i = 0; i < 3; i++) {
        fr.toward[i] = ca * d[i] + sa * r[i];
        fr.right[i] = ca * r[i] - sa * d[i];
        fr.up[i] = u[i];
    }
    return fr;
}

/* Colour of a sample with barycentric weights w of corners of colours c (3 by 3),
 * grey[i] set where corner i is the unreachable grey; shaded by `light`. */
static void sample_color(const double *w, const uint8_t *const *c, const bool *grey, int n_grey,
                         double light, uint8_t *out)
{
    double wg = 0.0, mix[3] = {0, 0, 0};
    if (n_grey > 0 && n_grey < 3)
        for (int i = 0; i < 3; i++)
            wg += grey[i] ? w[i] : 0.0;
    if (wg > 0.5) {
        mix[0] = mix[1] = mix[2] = 128.0;
    } else {
        double norm = 1.0 / (1.0 - wg);
        for (int i = 0; i < 3; i++) {
            if (n_grey > 0 && n_grey < 3 && grey[i])
                continue;
            for (int ch = 0; ch < 3; ch++)
                mix[ch] += w[i] * norm * c[i][ch];
        }
    }
    for (int ch = 0; ch < 3; ch++) {
        double v = mix[ch] * light + 0.5;
        out[ch] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
    }
}

/* Rasterise face f; screen holds each vertex's column, row (in samples) and depth;
 * scalars (or NULL) go into vb->value. */
static void draw_face(view_buffer *vb, const geob_mesh *mesh, const uint8_t *rgb,
                      const double *scalars, size_t f, const double *screen, const view_frame *fr)
{
    const geob_id *corner = mesh->faces + 3 * f;
    double X[3], Y[3], Z[3];
    for (int i = 0; i < 3; i++) {
        X[i] = screen[3 * (size_t)corner[i]];
        Y[i] = screen[3 * (size_t)corner[i] + 1];
        Z[i] = screen[3 * (size_t)corner[i] + 2];
    }
    double area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (!(fabs(area) > 1e-12) || !isfinite(area))
        return; /* seen edge on */
    double xmin = fmin(X[0], fmin(X[1], X[2])), xmax = fmax(X[0], fmax(X[1], X[2]));
    double ymin = fmin(Y[0], fmin(Y[1], Y[2])), ymax = fmax(Y[0], fmax(Y[1], Y[2]));
    long x0 = (long)fmax(0.0, floor(xmin)), x1 = (long)fmin((double)vb->width - 1, ceil(xmax));
    long y0 = (long)fmax(0.0, floor(ymin)), y1 = (long)fmin((double)vb->height - 1, ceil(ymax));

    const double *p0 = mesh->xyz + 3 * (size_t)corner[0], *p1 = mesh->xyz + 3 * (size_t)corner[1],
                 *p2 = mesh->xyz + 3 * (size_t)corner[2];
    double n[3];
    vec3_normal(p0, p1, p2, n);
    double len = vec3_norm(n);
    double lambert = len > 0 ? fabs(vec3_dot(n, fr->toward)) / len : 0.0;
    double light = RENDER_AMBIENT + (1.0 - RENDER_AMBIENT) * lambert;

    const uint8_t *c[3];
    bool grey[3];
    int n_grey = 0;
    for (int i = 0; i < 3; i++) {
        c[i] = rgb + 3 * (size_t)corner[i];
        grey[i] = c[i][0] == 128 && c[i][1] == 128 && c[i][2] == 128;
        n_grey += grey[i];
    }
    double value[3] = {NAN, NAN, NAN};
    bool has_value = scalars != NULL;
    for (int i = 0; has_value && i < 3; i++) {
        value[i] = scalars[corner[i]];
        has_value = isfinite(value[i]);
    }
    /* a sample on an edge belongs to both faces: no cracks between them */
    const double inv_area = 1.0 / area, eps = -1e-9;
    for (long py = y0; py <= y1; py++) {
        double yc = (double)py + 0.5;
        for (long px = x0; px <= x1; px++) {
            double xc = (double)px + 0.5;
            double w[3];
            w[0] = ((X[2] - X[1]) * (yc - Y[1]) - (Y[2] - Y[1]) * (xc - X[1])) * inv_area;
            w[1] = ((X[0] - X[2]) * (yc - Y[2]) - (Y[0] - Y[2]) * (xc - X[2])) * inv_area;
            w[2] = 1.0 - w[0] - w[1];
            if (w[0] < eps || w[1] < eps || w[2] < eps)
                continue;
            size_t s = (size_t)py * vb->width + (size_t)px;
            float z = (float)(w[0] * Z[0] + w[1] * Z[1] + w[2] * Z[2]);
            if (!(z > vb->depth[s]))
                continue;
            vb->depth[s] = z;
            sample_color(w, c, grey, n_grey, light, vb->rgb + 3 * s);
            if (vb->value)
                vb->value[s] =
                    has_value ? (float)(w[0] * value[0] + w[1] * value[1] + w[2] * value[2]) : NAN;
        }
    }
}

/* Box-filter the view's samples into the picture at column x0, row y0. */
static void resolve_view(const view_buffer *vb, int ss, picture *pic, size_t x0, size_t y0,
                         size_t width, size_t height, const uint8_t *background)
{
    for (size_t y = 0; y < height; y++)
        for (size_t x = 0; x < width; x++) {
            unsigned sum[3] = {0, 0, 0};
            for (int sy = 0; sy < ss; sy++)
                for (int sx = 0; sx < ss; sx++) {
                    size_t s =
                        (y * (size_t)ss + (size_t)sy) * vb->width + x * (size_t)ss + (size_t)sx;
                    const uint8_t *c = vb->depth[s] > -INFINITY ? vb->rgb + 3 * s : background;
                    for (int ch = 0; ch < 3; ch++)
                        sum[ch] += c[ch];
                }
            unsigned n = (unsigned)(ss * ss);
            uint8_t *out = pic->rgb + 3 * ((y0 + y) * pic->width + x0 + x);
            for (int ch = 0; ch < 3; ch++)
                out[ch] = (uint8_t)((sum[ch] + n / 2) / n);
        }
}

/* The scale (samples per unit) at which every view fits, and each view's centre
 * (right, up) in mesh units. */
static double fit_views(const geob_mesh *mesh, const uint8_t *used, const double *centre,
                        const view_frame *frames, int n_views, const view_buffer *vb,
                        double (*mid)[2])
{
    double scale = INFINITY;
    for (int k = 0; k < n_views; k++) {
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (size_t v = 0; v < mesh->n_verts; v++) {
            if (!used[v])
                continue;
            const double *p = mesh->xyz + 3 * v;
            double q[3] = {p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
            double s[2] = {vec3_dot(q, frames[k].right), vec3_dot(q, frames[k].up)};
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], s[i]);
                hi[i] = fmax(hi[i], s[i]);
            }
        }
        mid[k][0] = 0.5 * (lo[0] + hi[0]);
        mid[k][1] = 0.5 * (lo[1] + hi[1]);
        double room = 1.0 - 2.0 * RENDER_MARGIN;
        if (hi[0] - lo[0] > 0)
            scale = fmin(scale, room * (double)vb->width / (hi[0] - lo[0]));
        if (hi[1] - lo[1] > 0)
            scale = fmin(scale, room * (double)vb->height / (hi[1] - lo[1]));
    }
    return isfinite(scale) ? scale : 1.0; /* all vertices at one point */
}

/* Ink on the ss by ss samples from (x, y): about a pixel once resolved. */
static void ink_block(view_buffer *vb, long x, long y, int ss, const uint8_t *ink)
{
    for (long dy = 0; dy < ss; dy++)
        for (long dx = 0; dx < ss; dx++) {
            long px = x + dx, py = y + dy;
            if (px >= 0 && py >= 0 && px < (long)vb->width && py < (long)vb->height) {
                size_t s = (size_t)py * vb->width + (size_t)px;
                if (vb->depth[s] > -INFINITY)
                    memcpy(vb->rgb + 3 * s, ink, 3);
            }
        }
}

/* Isolines: ink where the interpolated scalars cross a multiple of step between a
 * sample and its neighbour to the right or below. */
static void draw_isolines(view_buffer *vb, double step, int ss, const uint8_t *ink)
{
    for (size_t y = 0; y + 1 < vb->height; y++)
        for (size_t x = 0; x + 1 < vb->width; x++) {
            size_t s = y * vb->width + x;
            double v = vb->value[s], right = vb->value[s + 1], below = vb->value[s + vb->width];
            if (!isfinite(v))
                continue;
            double band = floor(v / step);
            if ((isfinite(right) && floor(right / step) != band) ||
                (isfinite(below) && floor(below / step) != band))
                ink_block(vb, (long)x, (long)y, 2 * ss - 1, ink); /* a whole pixel at least */
        }
}

/* Whether a point at sample (x, y) and depth z lies in front of, or within slack of, the
 * face drawn there (or where none is). */
static bool seen(const view_buffer *vb, long x, long y, double z, double slack)
{
    if (x < 0 || y < 0 || x >= (long)vb->width || y >= (long)vb->height)
        return false;
    float d = vb->depth[(size_t)y * vb->width + (size_t)x];
    return !(d > -INFINITY) || z >= d - slack;
}

/* A ring about the marker vertex, ink outside and white within, where it is seen. */
static void draw_marker(view_buffer *vb, const double *at, int ss, double slack, const uint8_t *ink)
{
    long cx = lrint(at[0]), cy = lrint(at[1]);
    if (!seen(vb, cx, cy, at[2], slack))
        return;
    static const uint8_t white[3] = {255, 255, 255};
    double r_out = fmax(6.0 * ss, 0.02 * (double)vb->height), r_mid = r_out - 2.0 * ss,
           r_in = r_mid - 1.5 * ss;
    long r = (long)ceil(r_out);
    for (long dy = -r; dy <= r; dy++)
        for (long dx = -r; dx <= r; dx++) {
            double d = hypot((double)dx, (double)dy);
            long px = cx + dx, py = cy + dy;
            if (d > r_out || d < r_in || px < 0 || py < 0 || px >= (long)vb->width ||
                py >= (long)vb->height)
                continue;
            memcpy(vb->rgb + 3 * ((size_t)py * vb->width + (size_t)px), d >= r_mid ? ink : white,
                   3);
            vb->depth[(size_t)py * vb->width + (size_t)px] = INFINITY; /* drawn over all */
        }
}

/* The polyline's segments, projected as the vertices are, where they are seen. */
static void draw_polyline(view_buffer *vb, const double *points, size_t n, const double *centre,
                          const view_frame *fr, double scale, const double *mid, int ss,
                          double slack, const uint8_t *ink)
{
    double prev[3] = {0, 0, 0};
    for (size_t k = 0; k < n; k++) {
        const double *p = points + 3 * k;
        double q[3] = {p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
        double at[3] = {0.5 * (double)vb->width + scale * (vec3_dot(q, fr->right) - mid[0]),
                        0.5 * (double)vb->height - scale * (vec3_dot(q, fr->up) - mid[1]),
                        vec3_dot(q, fr->toward)};
        if (k > 0 && isfinite(at[0]) && isfinite(at[1]) && isfinite(prev[0])) {
            double steps = ceil(fmax(fabs(at[0] - prev[0]), fabs(at[1] - prev[1]))) + 1;
            for (double t = 0; t <= steps; t++) {
                double a = t / steps;
                double x = prev[0] + a * (at[0] - prev[0]), y = prev[1] + a * (at[1] - prev[1]);
                double z = prev[2] + a * (at[2] - prev[2]);
                if (seen(vb, lrint(x), lrint(y), z, slack))
                    ink_block(vb, lrint(x) - ss, lrint(y) - ss, 2 * ss, ink);
            }
        }
        memcpy(prev, at, sizeof prev);
    }
}

/* Draw every view into the picture, below `top` rows. */
static void draw_views(const geob_mesh *mesh, const uint8_t *rgb, const uint8_t *used,
                       const geob_render_options *o, const uint8_t *background, int ss,
                       view_buffer *vb, double *screen, picture *pic, size_t top,
                       const uint8_t *ink)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < mesh->n_verts; v++)
        if (used[v])
            for (int i = 0; i < 3; i++) {
                lo[i] = fmin(lo[i], mesh->xyz[3 * v + i]);
                hi[i] = fmax(hi[i], mesh->xyz[3 * v + i]);
            }
    double extent[3], centre[3];
    for (int i = 0; i < 3; i++) {
        extent[i] = hi[i] - lo[i];
        centre[i] = 0.5 * (lo[i] + hi[i]);
    }
    int up, depth;
    choose_axes(extent, o->up_axis, &up, &depth);
    view_frame frames[RENDER_MAX_VIEWS];
    double mid[RENDER_MAX_VIEWS][2];
    for (int k = 0; k < o->n_views; k++)
        frames[k] = o->view_dirs ? frame_of_dir(o->view_dirs + 3 * k, up)
                                 : frame_of_view(up, depth, k, o->n_views);
    double scale = fit_views(mesh, used, centre, frames, o->n_views, vb, mid);
    /* what counts as in front for the overlays: half a percent of the mesh's size */
    double slack = 0.005 * fmax(extent[0], fmax(extent[1], extent[2]));

    for (int k = 0; k < o->n_views; k++) {
        const view_frame *fr = &frames[k];
        for (size_t v = 0; v < mesh->n_verts; v++) {
            if (!used[v])
                continue;
            const double *p = mesh->xyz + 3 * v;
            double q[3] = {p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
            screen[3 * v] = 0.5 * (double)vb->width + scale * (vec3_dot(q, fr->right) - mid[k][0]);
            screen[3 * v + 1] =
                0.5 * (double)vb->height - scale * (vec3_dot(q, fr->up) - mid[k][1]);
            screen[3 * v + 2] = vec3_dot(q, fr->toward);
        }
        size_t n_samples = vb->width * vb->height;
        for (size_t s = 0; s < n_samples; s++)
            vb->depth[s] = -INFINITY;
        for (size_t s = 0; vb->value && s < n_samples; s++)
            vb->value[s] = NAN; /* where no face lies: no value, no isoline */
        for (size_t f = 0; f < mesh->n_faces; f++)
            if (face_drawable(mesh, f))
                draw_face(vb, mesh, rgb, o->scalars, f, screen, fr);
        if (vb->value && o->isoline_step > 0)
            draw_isolines(vb, o->isoline_step, ss, ink);
        if (o->n_polyline)
            draw_polyline(vb, o->polyline, o->n_polyline, centre, fr, scale, mid[k], ss, slack,
                          ink);
        if (o->marker != GEOB_NONE && used[o->marker]) /* checked: a vertex of the mesh */
            draw_marker(vb, screen + 3 * (size_t)o->marker, ss, slack, ink);
        resolve_view(vb, ss, pic, (size_t)k * (size_t)o->width, top, (size_t)o->width,
                     (size_t)o->height, background);
    }
}

/* The title, centred in its band. */
static void draw_title(picture *pic, const char *title, int scale, const uint8_t *ink)
{
    long room = (long)pic->width - 2 * 4 * scale;
    int s = text_fit(title, scale, room);
    long x = ((long)pic->width - text_width(title, s)) / 2;
    long y = (TITLE_BAND * scale - 7 * s) / 2;
    draw_text(pic, x < 0 ? 0 : x, y, title, s, ink);
}

/* The colour bar in its band from row y0: caption, bar, end values. */
static void draw_bar(picture *pic, const geob_render_options *o, int scale, size_t y0,
                     const uint8_t *ink)
{
    long w = (long)pic->width;
    long bar_w = w / 2;
    if (bar_w < 120L * scale)
        bar_w = 120L * scale;
    if (bar_w > w - 16L * scale)
        bar_w = w - 16L * scale;
    if (bar_w < 1)
        bar_w = 1;
    long bx = (w - bar_w) / 2, by = (long)y0 + 14L * scale, bar_h = 10L * scale;
    for (long x = 0; x < bar_w; x++) {
        double t = ((double)x + 0.5) / (double)bar_w;
        double value = o->bar_lo + t * (o->bar_hi - o->bar_lo);
        uint8_t c[3];
        geob_colormap(&value, 1, o->bar_lo, o->bar_hi, c);
        fill_rect(pic, bx + x, by, 1, bar_h, c);
    }
    long line = scale > 1 ? scale / 2 : 1;
    fill_rect(pic, bx - line, by - line, bar_w + 2 * line, line, ink);
    fill_rect(pic, bx - line, by + bar_h, bar_w + 2 * line, line, ink);
    fill_rect(pic, bx - line, by, line, bar_h, ink);
    fill_rect(pic, bx + bar_w, by, line, bar_h, ink);

    int s = text_fit(o->bar_label, scale, w - 8L * scale);
    long lx = (w - text_width(o->bar_label, s)) / 2;
    draw_text(pic, lx < 0 ? 0 : lx, (long)y0 + 3L * scale + (7L * (scale - s)), o->bar_label, s,
              ink);

    char lo[32], hi[32];
    geob_snprintf_c(lo, sizeof lo, "%.4g", o->bar_lo + 0.0); /* + 0.0: no "-0" */
    geob_snprintf_c(hi, sizeof hi, "%.4g", o->bar_hi + 0.0);
    long ny = (long)y0 + 27L * scale;
    int sl = text_fit(lo, scale, bar_w / 2), sh = text_fit(hi, scale, bar_w / 2);
    draw_text(pic, bx, ny, lo, sl, ink);
    long hx = bx + bar_w - text_width(hi, sh);
    draw_text(pic, hx < 0 ? 0 : hx, ny, hi, sh, ink);
}

/* ---- PNG -------------------------------------------------------------------------- */

typedef struct png_writer {
    geob_out *out;
    uint32_t crc_table[256]; /* of the polynomial 0xedb88320 (reflected) */
    uint32_t crc;            /* of the chunk being written, not yet inverted */
    z_stream z;
    uint8_t *idat; /* PNG_IDAT_BYTES of compressed data for the next IDAT chunk */
} png_writer;

static void crc_table_build(uint32_t *table)
{
    for (uint32_t n = 0; n < 256; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++)
            c = c & 1u ? 0xedb88320u ^ (c >> 1) : c >> 1;
        table[n] = c;
    }
}

/* Bytes of the current chunk: written, and counted into its CRC. */
static void png_put(png_writer *w, const void *data, size_t n)
{
    const uint8_t *p = data;
    uint32_t c = w->crc;
    for (size_t i = 0; i < n; i++)
        c = w->crc_table[(c ^ p[i]) & 0xffu] ^ (c >> 8);
    w->crc = c;
    geob_out_bytes(w->out, data, n);
}

static void put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

static void png_chunk(png_writer *w, const char *type, const uint8_t *data, uint32_t length)
{
    uint8_t word[4];
    put_be32(word, length);
    geob_out_bytes(w->out, word, 4);
    w->crc = 0xffffffffu;
    png_put(w, type, 4);
    png_put(w, data, length);
    put_be32(word, w->crc ^ 0xffffffffu);
    geob_out_bytes(w->out, word, 4);
}

/* zlib's memory from the library's allocator, so that tests can make it fail. */
static voidpf png_zalloc(voidpf opaque, uInt items, uInt size)
{
    (void)opaque;
    return geob_alloc_array(items, size);
}

static void png_zfree(voidpf opaque, voidpf p)
{
    (void)opaque;
    geob_free(p);
}

/* n bytes of filtered rows into the zlib stream (flush Z_FINISH: and end it), each
 * PNG_IDAT_BYTES of output an IDAT chunk, the rest in one more at the end. */
static void png_deflate(png_writer *w, const uint8_t *p, size_t n, int flush)
{
    w->z.next_in = (Bytef *)(uintptr_t)p; /* zlib's pointer is not const; it only reads */
    w->z.avail_in = (uInt)n;
    int rc;
    do {
        rc = deflate(&w->z, flush);
        assert(rc != Z_STREAM_ERROR); /* the stream is set up and never misused */
        if (w->z.avail_out == 0 || (rc == Z_STREAM_END && w->z.avail_out < PNG_IDAT_BYTES)) {
            png_chunk(w, "IDAT", w->idat, (uint32_t)(PNG_IDAT_BYTES - w->z.avail_out));
            w->z.next_out = w->idat;
            w->z.avail_out = PNG_IDAT_BYTES;
        }
    } while (w->z.avail_in > 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
}

/* Filter type k of the PNG specification (0 none, 1 sub, 2 up, 3 average, 4 Paeth) of
 * one row of n bytes after the row above (zeros for the first), 3 bytes a pixel. */
static void png_filter_row(int k, const uint8_t *row, const uint8_t *above, size_t n, uint8_t *out)
{
    for (size_t i = 0; i < n; i++) {
        int a = i >= 3 ? row[i - 3] : 0, b = above[i], c = i >= 3 ? above[i - 3] : 0;
        int pred = 0;
        if (k == 1)
            pred = a;
        else if (k == 2)
            pred = b;
        else if (k == 3)
            pred = (a + b) / 2;
        else if (k == 4) {
            int pa = abs(b - c), pb = abs(a - c), pc = abs(a + b - 2 * c);
            pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
        }
        out[i] = (uint8_t)(row[i] - pred);
    }
}

/* The picture as PNG into out: each row after the filter that leaves the least sum of
 * |bytes| as signed (libpng's choice, PNG specification 12.8), deflated. */
static geob_status png_write(geob_out *out, const picture *pic)
{
    static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    geob_status st = GEOB_OK;
    png_writer w = {.out = out};
    size_t row_bytes = 3 * pic->width;
    uint8_t *scratch = NULL; /* the zero row, and a filtered row for each filter type */
    bool z_open = false;
    w.z.zalloc = png_zalloc;
    w.z.zfree = png_zfree;
    w.z.opaque = Z_NULL;
    if (!(w.idat = geob_malloc(PNG_IDAT_BYTES)) || !(scratch = geob_calloc(6, row_bytes + 1))) {
        st = geob_fail(GEOB_ENOMEM, "render: no memory to encode the PNG");
        goto done;
    }
    int rc = deflateInit2(&w.z, PNG_DEFLATE_LEVEL, Z_DEFLATED, 15, 8, Z_DEFAULT_STRATEGY);
    if (rc != Z_OK) {
        st = rc == Z_MEM_ERROR ? geob_fail(GEOB_ENOMEM, "render: no memory for zlib's compressor")
                               : geob_fail(GEOB_EINVAL,
                                           "render: zlib refuses to start (%s; "
                                           "zlib %s)",
                                           w.z.msg ? w.z.msg : "no reason given", zlibVersion());
        goto done;
    }
    z_open = true;
    w.z.next_out = w.idat;
    w.z.avail_out = PNG_IDAT_BYTES;
    crc_table_build(w.crc_table);
    geob_out_bytes(out, signature, sizeof signature);

    uint8_t ihdr[13] = {0};
    put_be32(ihdr, (uint32_t)pic->width);
    put_be32(ihdr + 4, (uint32_t)pic->height);
    ihdr[8] = 8; /* bits a channel; then colour type 2 (RGB), deflate, filter set 0, no interlace */
    ihdr[9] = 2;
    png_chunk(&w, "IHDR", ihdr, sizeof ihdr);

    const uint8_t *zero = scratch;
    for (size_t y = 0; y < pic->height; y++) {
        const uint8_t *row = pic->rgb + y * row_bytes;
        const uint8_t *above = y ? row - row_bytes : zero;
        uint8_t *best = NULL;
        uint64_t best_sum = UINT64_MAX;
        for (int k = 0; k < 5; k++) {
            uint8_t *f = scratch + (size_t)(k + 1) * (row_bytes + 1);
            f[0] = (uint8_t)k;
            png_filter_row(k, row, above, row_bytes, f + 1);
            uint64_t sum = 0;
            for (size_t i = 1; i <= row_bytes; i++)
                sum += f[i] < 128 ? f[i] : 256 - f[i];
            if (sum < best_sum) {
                best_sum = sum;
                best = f;
            }
        }
        png_deflate(&w, best, row_bytes + 1, Z_NO_FLUSH);
    }
    png_deflate(&w, NULL, 0, Z_FINISH);
    png_chunk(&w, "IEND", NULL, 0);
done:
    if (z_open)
        deflateEnd(&w.z);
    geob_free(scratch);
    geob_free(w.idat);
    return st;
}

/* ---- the call --------------------------------------------------------------------- */

/* The picture, into the file at path (a writer of its own, committed), or into the
 * caller's writer `into` (left to the caller to finish and commit). */
static geob_status render_png(const geob_mesh *mesh, const uint8_t *rgb, const char *path,
                              geob_out *into, const geob_render_options *options)
{
    geob_render_options o;
    geob_status st = render_take_options(options, &o);
    if (st)
        return st;
    if (mesh->n_faces == 0)
        return geob_fail(GEOB_EMESH, "render: %s: the mesh has no faces to draw", mesh->name);
    if (o.marker != GEOB_NONE && o.marker >= mesh->n_verts)
        return geob_fail(GEOB_EINVAL,
                         "render options: marker = %u, the mesh has %zu vertices "
                         "(GEOB_NONE: none)",
                         o.marker, mesh->n_verts);

    uint8_t *used = NULL;
    double *screen = NULL;
    picture pic = {0};
    view_buffer vb = {0};
    geob_out out;
    bool out_open = false;

    if (!(used = geob_calloc(mesh->n_verts, 1))) {
        st = geob_fail(GEOB_ENOMEM, "render: no memory for %zu vertex marks", mesh->n_verts);
        goto done;
    }
    size_t n_drawable = 0;
    for (size_t f = 0; f < mesh->n_faces; f++)
        if (face_drawable(mesh, f)) {
            n_drawable++;
            for (int c = 0; c < 3; c++)
                used[mesh->faces[3 * f + c]] = 1;
        }
    if (n_drawable == 0) {
        st = geob_fail(GEOB_EMESH,
                       "render: %s: every face of the mesh has a non-finite "
                       "coordinate",
                       mesh->name);
        goto done;
    }

    const bool has_title = o.title && *o.title, has_bar = o.bar_label != NULL;
    const bool below = o.rgb_below != NULL, has_bar_below = below && o.bar_below_label;
    const int scale = o.height / 240 > 1 ? o.height / 240 : 1;
    const size_t top = has_title ? (size_t)(TITLE_BAND * scale) : 0;
    const size_t bar_rows = has_bar ? (size_t)(BAR_BAND * scale) : 0;
    const size_t top_below = top + (size_t)o.height + bar_rows;
    pic.width = (size_t)o.n_views * (size_t)o.width;
    pic.height = top_below + (below ? (size_t)o.height : 0) +
                 (has_bar_below ? (size_t)(BAR_BAND * scale) : 0);
    const int ss = o.width * o.height <= 640 * 640 ? 3 : o.width * o.height <= 2048 * 2048 ? 2 : 1;
    vb.width = (size_t)o.width * (size_t)ss;
    vb.height = (size_t)o.height * (size_t)ss;
    size_t n_pixels = pic.width * pic.height, n_samples = vb.width * vb.height;
    if (!(screen = geob_alloc_array(mesh->n_verts, 3 * sizeof *screen)) ||
        !(pic.rgb = geob_alloc_array(n_pixels, 3)) || !(vb.rgb = geob_alloc_array(n_samples, 3)) ||
        !(vb.depth = geob_alloc_array(n_samples, sizeof *vb.depth)) ||
        (o.scalars && !(vb.value = geob_alloc_array(n_samples, sizeof *vb.value)))) {
        st = geob_fail(GEOB_ENOMEM,
                       "render: no memory for a %zu x %zu picture (%zu x %zu "
                       "samples a view)",
                       pic.width, pic.height, vb.width, vb.height);
        goto done;
    }

    static const uint8_t white[3] = {255, 255, 255};
    const uint8_t *background = o.background ? o.background : white;
    double luma = 0.299 * background[0] + 0.587 * background[1] + 0.114 * background[2];
    static const uint8_t dark_ink[3] = {34, 34, 38}, light_ink[3] = {236, 236, 236};
    const uint8_t *ink = luma >= 128.0 ? dark_ink : light_ink;
    fill_rect(&pic, 0, 0, (long)pic.width, (long)pic.height, background);
    draw_views(mesh, rgb, used, &o, background, ss, &vb, screen, &pic, top, ink);
    if (below)
        draw_views(mesh, o.rgb_below, used, &o, background, ss, &vb, screen, &pic, top_below, ink);
    if (has_title)
        draw_title(&pic, o.title, scale, ink);
    if (has_bar)
        draw_bar(&pic, &o, scale, top + (size_t)o.height, ink);
    if (has_bar_below) {
        geob_render_options bar = o;
        bar.bar_lo = o.bar_below_lo;
        bar.bar_hi = o.bar_below_hi;
        bar.bar_label = o.bar_below_label;
        draw_bar(&pic, &bar, scale, top_below + (size_t)o.height, ink);
    }

    if (into) {
        st = png_write(into, &pic);
        goto done;
    }
    if ((st = geob_out_open(&out, path)))
        goto done;
    out_open = true;
    if ((st = png_write(&out, &pic)))
        goto done;
    out_open = false;
    st = geob_out_commit(&out);
done:
    if (out_open)
        geob_out_abandon(&out);
    GEOB_FREE_ALL(vb.value, vb.depth, vb.rgb, pic.rgb, screen, used);
    return st;
}

geob_status geob_render_png(const geob_mesh *mesh, const uint8_t *rgb, const char *path,
                            const geob_render_options *options)
{
    if (!mesh || !rgb || !path)
        return geob_fail(GEOB_EINVAL, "geob_render_png: %s is NULL",
                         !mesh  ? "mesh"
                         : !rgb ? "rgb"
                                : "path");
    return render_png(mesh, rgb, path, NULL, options);
}

geob_status geob_render_png_to(const geob_mesh *mesh, const uint8_t *rgb, geob_output *out,
                               const geob_render_options *options)
{
    if (!mesh || !rgb || !out)
        return geob_fail(GEOB_EINVAL, "geob_render_png_to: %s is NULL",
                         !mesh  ? "mesh"
                         : !rgb ? "rgb"
                                : "out");
    return render_png(mesh, rgb, NULL, geob_output_stream(out), options);
}
