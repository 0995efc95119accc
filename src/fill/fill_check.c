/*
 * Whether a patch crosses the scan, itself or the patches made before it (their faces
 * are kept in fill_shared.made and tested like scan faces). Two triangles that share no
 * vertex cross when an edge of one passes through the other (Moller 1997's cases reduce
 * to this for triangles in general position); coplanar overlapping triangles (the patch
 * of a planar outer border lies on the scan itself) cross when an edge of one crosses
 * an edge of the other in their plane, or a corner of one lies inside the other.
 * Triangles sharing a vertex are not tested: next to the rim they touch by
 * construction. Scan faces with a corner on the loop are not tested either: they are
 * the rim's own faces, and where a range scan folds over its own hole (grazing angles
 * next to an occlusion) they cross every surface that spans the loop; no patch could
 * avoid them without moving scan vertices, and fast marching, which follows the mesh's
 * connectivity, is not misled by them. Measured on stanford_bun000_rangescan
 * (docs/fill.md): with every scan face tested, 10 of its 133 loops crossed; the first
 * crossing of 7 of the 9 examined was with a face of their own rim, of 2 with the patch
 * itself; without the rim's faces, 6 of the 10 close.
 *
 * Candidates come from a uniform grid over the patch's bounding box, cells about the
 * patch's mean edge length, holding the patch's faces and the scan's and the earlier
 * patches' faces that reach into the box (the scan's read from fill_scan_index, the
 * patches' by a pass over them all); each patch face is tested against the faces in the
 * cells its box covers, each pair once (in the lowest cell both cover). Cost: the scan
 * faces in the index cells the box covers and one pass over the patch faces made so
 * far to select candidates, O(F_patch) cells, about 20 tests per patch face on the
 * scans of docs/fill.md. Triangles of wildly different sizes (fuzzed coordinates 200 orders of
 * magnitude apart) would cover millions of cells each: the grid is coarsened until the
 * cells held stay within FILL_GRID_ITEMS per triangle, and a check that would visit
 * more than fill_limits.check_visits candidates refuses the patch instead.
 */
#include "fill/fill.h"
#include "core/vec3.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Coordinates closer than this, relative to the patch's size, count as touching, not
 * crossing: rim vertices are shared, and a patch may meet the scan along the rim. */
#define FILL_TOUCH_TOL 1e-9
/* Cap on grid cells per axis. */
#define FILL_GRID_MAX 128
/* Cells a triangle is held in, on average, beyond which the grid is coarsened. */
#define FILL_GRID_ITEMS 16
/* Candidates a check visits past its first crossing before it stops counting (about
 * 0.1 s): a patch crossing itself everywhere, a fuzzed folded one, would otherwise go
 * on to check_visits (30 million, 3 s here, 10 s under the sanitizers), where a check
 * that only looked for a crossing stopped at the first. */
#define FILL_COUNT_VISITS 1000000
/* Cap on the scan index's cells per axis (fill_scan_index: 2 million cells at most). */
#define FILL_INDEX_MAX 128

typedef struct tri3 {
    const double *p[3];
    geob_id v[3]; /* scan ids of the corners (GEOB_NONE for new patch vertices) */
    uint32_t id;  /* the patch's face id, the scan's, or the made patches' */
    bool is_scan; /* the scan's, or another patch's: not the patch checked */
    bool is_made; /* another patch's */
} tri3;

/* Whether segment p-q passes through the interior of triangle t (not merely touching
 * it within tol), for a segment not in the triangle's plane. */
static bool segment_crosses(const double *p, const double *q, const tri3 *t, double tol)
{
    double n[3], dp[3], dq[3];
    vec3_normal(t->p[0], t->p[1], t->p[2], n);
    double nn = vec3_norm(n);
    if (!(nn > 0))
        return false;
    vec3_sub(p, t->p[0], dp);
    vec3_sub(q, t->p[0], dq);
    double sp = vec3_dot(dp, n) / nn, sq = vec3_dot(dq, n) / nn;
    if ((sp > -tol && sq > -tol) || (sp < tol && sq < tol))
        return false; /* both on one side, or touching the plane only */
    double s = sp / (sp - sq), x[3];
    for (int k = 0; k < 3; k++)
        x[k] = p[k] + s * (q[k] - p[k]);
    /* inside, with a margin, by barycentric signs */
    for (int k = 0; k < 3; k++) {
        double a[3], b[3], c[3];
        vec3_sub(t->p[(k + 1) % 3], t->p[k], a);
        vec3_sub(x, t->p[k], b);
        vec3_cross(a, b, c);
        if (vec3_dot(c, n) / nn < tol * vec3_norm(a))
            return false;
    }
    return true;
}

/* Coplanar overlap: projected on the dominant axis plane of t's normal, an edge of
 * one crosses an edge of the other properly, or a corner of one is inside the other. */
static double orient2(const double *a, const double *b, const double *c, int i, int j)
{
    return (b[i] - a[i]) * (c[j] - a[j]) - (b[j] - a[j]) * (c[i] - a[i]);
}

static bool inside2(const double *x, const tri3 *t, int i, int j, double tol)
{
    double s0 = orient2(t->p[0], t->p[1], x, i, j), s1 = orient2(t->p[1], t->p[2], x, i, j),
           s2 = orient2(t->p[2], t->p[0], x, i, j);
    return (s0 > tol && s1 > tol && s2 > tol) || (s0 < -tol && s1 < -tol && s2 < -tol);
}

static bool coplanar_overlap(const tri3 *a, const tri3 *b, const double *n, double tol)
{
    int axis = fabs(n[0]) > fabs(n[1]) ? (fabs(n[0]) > fabs(n[2]) ? 0 : 2)
                                       : (fabs(n[1]) > fabs(n[2]) ? 1 : 2);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    double tol2 = tol * tol;
    for (int k = 0; k < 3; k++)
        for (int l = 0; l < 3; l++) {
            const double *p = a->p[k], *q = a->p[(k + 1) % 3], *r = b->p[l], *s = b->p[(l + 1) % 3];
            double d1 = orient2(p, q, r, i, j), d2 = orient2(p, q, s, i, j);
            double d3 = orient2(r, s, p, i, j), d4 = orient2(r, s, q, i, j);
            if (((d1 > tol2 && d2 < -tol2) || (d1 < -tol2 && d2 > tol2)) &&
                ((d3 > tol2 && d4 < -tol2) || (d3 < -tol2 && d4 > tol2)))
                return true;
        }
    for (int k = 0; k < 3; k++)
        if (inside2(a->p[k], b, i, j, tol2) || inside2(b->p[k], a, i, j, tol2))
            return true;
    return false;
}

/* How two triangles meet. */
typedef enum meeting { APART, CROSSING, OVERLAPPING /* coplanar, overlapping */ } meeting;

static meeting triangles_meet(const tri3 *a, const tri3 *b, double tol)
{
    for (int k = 0; k < 3; k++)
        for (int l = 0; l < 3; l++)
            if (a->p[k] == b->p[l] || (a->v[k] != GEOB_NONE && a->v[k] == b->v[l]))
                return APART; /* sharing a vertex: touching by construction */
    for (int k = 0; k < 3; k++)
        if (segment_crosses(a->p[k], a->p[(k + 1) % 3], b, tol) ||
            segment_crosses(b->p[k], b->p[(k + 1) % 3], a, tol))
            return CROSSING;
    /* coplanar: every corner of b in a's plane */
    double n[3];
    vec3_normal(a->p[0], a->p[1], a->p[2], n);
    double nn = vec3_norm(n);
    if (!(nn > 0))
        return APART;
    for (int l = 0; l < 3; l++) {
        double d[3];
        vec3_sub(b->p[l], a->p[0], d);
        if (fabs(vec3_dot(d, n)) / nn > tol)
            return APART;
    }
    return coplanar_overlap(a, b, n, tol) ? OVERLAPPING : APART;
}

static int compare_loop_ids(const void *pa, const void *pb)
{
    geob_id a = *(const geob_id *)pa, b = *(const geob_id *)pb;
    return a < b ? -1 : a > b;
}

/* Whether scan face t has a corner on the loop (sorted: n ids). */
static bool touches_loop(const geob_id *t, const geob_id *sorted, size_t n)
{
    for (int k = 0; k < 3; k++)
        if (bsearch(&t[k], sorted, n, sizeof *sorted, compare_loop_ids))
            return true;
    return false;
}

static void tri_box(const tri3 *t, double *lo, double *hi)
{
    for (int k = 0; k < 3; k++) {
        lo[k] = fmin(t->p[0][k], fmin(t->p[1][k], t->p[2][k]));
        hi[k] = fmax(t->p[0][k], fmax(t->p[1][k], t->p[2][k]));
    }
}

/* The grid of cells of side `cell` from lo to hi: dims per axis; the number of cells. */
static size_t grid_dims(const double *lo, const double *hi, double cell, int *dims)
{
    size_t n_cells = 1;
    for (int c = 0; c < 3; c++) {
        dims[c] = (int)fmin(FILL_GRID_MAX, floor((hi[c] - lo[c]) / cell) + 1);
        n_cells *= (size_t)dims[c];
    }
    return n_cells;
}

/* Each triangle's lowest and highest cell on each axis; the cells held in all. */
static size_t grid_ranges(const tri3 *tris, size_t n_tris, const double *lo, double cell,
                          const int *dims, double tol, int (*range)[2][3])
{
    size_t n_items = 0;
    for (size_t i = 0; i < n_tris; i++) {
        double blo[3], bhi[3];
        tri_box(&tris[i], blo, bhi);
        size_t count = 1;
        for (int c = 0; c < 3; c++) {
            range[i][0][c] = (int)fmax(0, fmin(dims[c] - 1, floor((blo[c] - tol - lo[c]) / cell)));
            range[i][1][c] = (int)fmax(0, fmin(dims[c] - 1, floor((bhi[c] + tol - lo[c]) / cell)));
            count *= (size_t)(range[i][1][c] - range[i][0][c] + 1);
        }
        n_items += count;
    }
    return n_items;
}

/* The box of the patch widened by the touch tolerance, that tolerance, and the grid's
 * first cell size (the mean edge, at least FILL_GRID_MAX cells a side); false if the
 * patch has no extent. */
static bool patch_box(const fill_patch *p, double *lo, double *hi, double *tol, double *cell)
{
    double edge_sum = 0;
    for (int c = 0; c < 3; c++) {
        lo[c] = INFINITY;
        hi[c] = -INFINITY;
    }
    for (size_t f = 0; f < p->n_faces; f++)
        for (int k = 0; k < 3; k++) {
            const double *x = p->xyz + 3 * (size_t)p->faces[3 * f + k],
                         *y = p->xyz + 3 * (size_t)p->faces[3 * f + (k + 1) % 3];
            double d[3];
            vec3_sub(x, y, d);
            edge_sum += vec3_norm(d);
            for (int c = 0; c < 3; c++) {
                lo[c] = fmin(lo[c], x[c]);
                hi[c] = fmax(hi[c], x[c]);
            }
        }
    double size = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
    *tol = FILL_TOUCH_TOL * fmax(size, 1e-300);
    *cell = fmax(edge_sum / (double)(3 * p->n_faces), size / FILL_GRID_MAX);
    if (!(*cell > 0))
        return false;
    for (int c = 0; c < 3; c++) {
        lo[c] -= *tol;
        hi[c] += *tol;
    }
    return true;
}

/* Whether the made patches' face f reaches into the box [lo, hi]. */
static bool made_reaches(const fill_made *made, size_t f, const double *lo, const double *hi)
{
    const double *x = made->xyz + 9 * f;
    for (int c = 0; c < 3; c++)
        if (fmax(x[c], fmax(x[3 + c], x[6 + c])) < lo[c] ||
            fmin(x[c], fmin(x[3 + c], x[6 + c])) > hi[c])
            return false;
    return true;
}

/* Whether scan face f reaches into the box [lo, hi]. */
static bool reaches_box(const geob_mesh *scan, size_t f, const double *lo, const double *hi)
{
    const geob_id *t = scan->faces + 3 * f;
    for (int c = 0; c < 3; c++) {
        double a = scan->xyz[3 * (size_t)t[0] + c], b = scan->xyz[3 * (size_t)t[1] + c],
               d = scan->xyz[3 * (size_t)t[2] + c];
        if (fmax(a, fmax(b, d)) < lo[c] || fmin(a, fmin(b, d)) > hi[c])
            return false;
    }
    return true;
}

/* The grid's cell of (x, y, z). */
static size_t grid_cell(const int *dims, int x, int y, int z)
{
    return ((size_t)z * (size_t)dims[1] + (size_t)y) * (size_t)dims[0] + (size_t)x;
}

/* ---- the scan's faces by cell, built once per fill ---------------------------- */

/* The scan face f's box, widened by tol. */
static void scan_face_box(const geob_mesh *scan, size_t f, double tol, double *lo, double *hi)
{
    const geob_id *t = scan->faces + 3 * f;
    for (int c = 0; c < 3; c++) {
        double a = scan->xyz[3 * (size_t)t[0] + c], b = scan->xyz[3 * (size_t)t[1] + c],
               d = scan->xyz[3 * (size_t)t[2] + c];
        lo[c] = fmin(a, fmin(b, d)) - tol;
        hi[c] = fmax(a, fmax(b, d)) + tol;
    }
}

/* The cells [first, last] a box covers, clamped to the grid. */
static void index_cells(const fill_scan_index *ix, const double *lo, const double *hi, int *first,
                        int *last)
{
    for (int c = 0; c < 3; c++) {
        first[c] = (int)fmax(0, fmin(ix->dims[c] - 1, floor((lo[c] - ix->lo[c]) / ix->cell)));
        last[c] = (int)fmax(0, fmin(ix->dims[c] - 1, floor((hi[c] - ix->lo[c]) / ix->cell)));
    }
}

/* The cells every face covers, counted (count: NULL) or listed into ix (CSR). */
static size_t index_items(const geob_mesh *scan, fill_scan_index *ix, size_t *count)
{
    size_t n_items = 0;
    for (size_t f = 0; f < scan->n_faces; f++) {
        double lo[3], hi[3];
        int first[3], last[3];
        scan_face_box(scan, f, 0, lo, hi);
        index_cells(ix, lo, hi, first, last);
        for (int z = first[2]; z <= last[2]; z++)
            for (int y = first[1]; y <= last[1]; y++)
                for (int x = first[0]; x <= last[0]; x++) {
                    size_t c = grid_cell(ix->dims, x, y, z);
                    if (count)
                        count[c + 1]++;
                    else
                        ix->cell_face[ix->cell_start[c + 1]++] = (uint32_t)f;
                    n_items++;
                }
    }
    return n_items;
}

geob_status fill_scan_index_build(const geob_mesh *scan, fill_scan_index *ix)
{
    memset(ix, 0, sizeof *ix);
    if (scan->n_faces == 0)
        return GEOB_OK;
    double hi[3];
    for (int c = 0; c < 3; c++) {
        ix->lo[c] = INFINITY;
        hi[c] = -INFINITY;
    }
    for (size_t v = 0; v < scan->n_verts; v++)
        for (int c = 0; c < 3; c++) {
            ix->lo[c] = fmin(ix->lo[c], scan->xyz[3 * v + c]);
            hi[c] = fmax(hi[c], scan->xyz[3 * v + c]);
        }
    double size = fmax(hi[0] - ix->lo[0], fmax(hi[1] - ix->lo[1], hi[2] - ix->lo[2]));
    /* cells of two mean edges, at most FILL_INDEX_MAX a side, coarsened until a face
     * is held in FILL_GRID_ITEMS cells on average */
    ix->cell = fmax(2 * scan->mean_edge_length, size / FILL_INDEX_MAX);
    if (!(ix->cell > 0) || !isfinite(ix->cell))
        ix->cell = fmax(size, 1.0);
    size_t n_cells = 0, n_items = 0;
    for (;;) {
        n_cells = 1;
        for (int c = 0; c < 3; c++) {
            ix->dims[c] = (int)fmin(FILL_INDEX_MAX, floor((hi[c] - ix->lo[c]) / ix->cell) + 1);
            n_cells *= (size_t)ix->dims[c];
        }
        if (!(ix->cell_start = geob_calloc(n_cells + 1, sizeof *ix->cell_start)))
            return geob_fail(GEOB_ENOMEM, "fill: no memory for an index of %zu cells", n_cells);
        n_items = index_items(scan, ix, ix->cell_start);
        if (n_items <= FILL_GRID_ITEMS * scan->n_faces || n_cells == 1)
            break;
        geob_free(ix->cell_start);
        ix->cell *= 2;
    }
    for (size_t c = 0; c < n_cells; c++)
        ix->cell_start[c + 1] += ix->cell_start[c];
    ix->n_cells = n_cells;
    if (!(ix->cell_face = geob_alloc_array(n_items, sizeof *ix->cell_face)) ||
        !(ix->stamp = geob_calloc(scan->n_faces, sizeof *ix->stamp))) {
        fill_scan_index_release(ix);
        return geob_fail(GEOB_ENOMEM, "fill: no memory for an index of %zu faces", scan->n_faces);
    }
    /* filled from each cell's start, shifted one cell down: start[c + 1] runs over cell
     * c's slots, then the starts are put back */
    for (size_t c = n_cells; c > 0; c--)
        ix->cell_start[c] = ix->cell_start[c - 1];
    ix->cell_start[0] = 0;
    index_items(scan, ix, NULL);
    return GEOB_OK;
}

void fill_scan_index_release(fill_scan_index *ix)
{
    GEOB_FREE_ALL(ix->cell_start, ix->cell_face, ix->stamp);
    memset(ix, 0, sizeof *ix);
}

/* The scan faces that may reach into [lo, hi] into *faces (n_faces of them, each once;
 * grown as needed): from the index, or every face without one. */
static geob_status scan_candidates(const fill_patch *p, const double *lo, const double *hi,
                                   uint32_t **faces, size_t *n_faces)
{
    const geob_mesh *scan = p->scan;
    fill_scan_index *ix = &p->shared->index;
    size_t n = 0, cap = 0;
    uint32_t *list = NULL;
    if (!ix->cell_start) {
        if (!(list = geob_alloc_array(scan->n_faces + 1, sizeof *list)))
            return geob_fail(GEOB_ENOMEM, "fill: no memory to check a patch of %zu faces",
                             p->n_faces);
        for (size_t f = 0; f < scan->n_faces; f++)
            list[n++] = (uint32_t)f;
        *faces = list;
        *n_faces = n;
        return GEOB_OK;
    }
    if (++ix->round == 0) { /* the stamps wrapped: start them again */
        memset(ix->stamp, 0, scan->n_faces * sizeof *ix->stamp);
        ix->round = 1;
    }
    int first[3], last[3];
    index_cells(ix, lo, hi, first, last);
    for (int z = first[2]; z <= last[2]; z++)
        for (int y = first[1]; y <= last[1]; y++)
            for (int x = first[0]; x <= last[0]; x++) {
                size_t c = grid_cell(ix->dims, x, y, z);
                for (size_t s = ix->cell_start[c]; s < ix->cell_start[c + 1]; s++) {
                    uint32_t f = ix->cell_face[s];
                    if (ix->stamp[f] == ix->round)
                        continue;
                    ix->stamp[f] = ix->round;
                    if (n == cap) {
                        size_t grown_cap = cap ? 2 * cap : 256;
                        uint32_t *grown = geob_realloc_array(list, grown_cap, sizeof *grown);
                        if (!grown) {
                            geob_free(list);
                            return geob_fail(GEOB_ENOMEM,
                                             "fill: no memory to check a patch "
                                             "of %zu faces",
                                             p->n_faces);
                        }
                        list = grown;
                        cap = grown_cap;
                    }
                    list[n++] = f;
                }
            }
    *faces = list;
    *n_faces = n;
    return GEOB_OK;
}

/* The triangles to check: the patch's faces first, then the scan's that reach into the
 * box and touch no loop vertex (loop: sorted), into tris (room for all). Returns how
 * many. */
static size_t gather_triangles(const fill_patch *p, const geob_id *loop, const double *lo,
                               const double *hi, const uint32_t *candidates, size_t n_candidates,
                               tri3 *tris)
{
    const geob_mesh *scan = p->scan;
    size_t n_tris = 0;
    for (size_t f = 0; f < p->n_faces; f++) {
        tri3 *t = &tris[n_tris++];
        for (int k = 0; k < 3; k++) {
            uint32_t l = p->faces[3 * f + k];
            t->p[k] = p->xyz + 3 * (size_t)l;
            t->v[k] = l < p->n_rim ? p->rim[l] : GEOB_NONE;
        }
        t->id = (uint32_t)f;
        t->is_scan = t->is_made = false;
    }
    for (size_t i = 0; i < n_candidates; i++) {
        size_t f = candidates[i];
        const geob_id *v = scan->faces + 3 * f;
        if (!reaches_box(scan, f, lo, hi) || touches_loop(v, loop, p->n_rim))
            continue;
        tri3 *t = &tris[n_tris++];
        for (int k = 0; k < 3; k++) {
            t->p[k] = scan->xyz + 3 * (size_t)v[k];
            t->v[k] = v[k];
        }
        t->id = (uint32_t)f;
        t->is_scan = true;
        t->is_made = false;
    }
    const fill_made *made = &p->shared->made;
    for (size_t f = 0; f < made->n; f++) {
        if (!made_reaches(made, f, lo, hi) || touches_loop(made->v + 3 * f, loop, p->n_rim))
            continue;
        tri3 *t = &tris[n_tris++];
        for (int k = 0; k < 3; k++) {
            t->p[k] = made->xyz + 9 * f + 3 * k;
            t->v[k] = made->v[3 * f + k];
        }
        t->id = (uint32_t)f;
        t->is_scan = t->is_made = true;
    }
    return n_tris;
}

/* The cells' lists of triangles (CSR): counted, summed, filled; cell_start zeroed, of
 * n_cells + 1, cell_item of all the ranges' cells. */
static void grid_fill(size_t n_tris, int (*range)[2][3], const int *dims, size_t n_cells,
                      size_t *cell_start, size_t *cell_item)
{
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < n_tris; i++)
            for (int z = range[i][0][2]; z <= range[i][1][2]; z++)
                for (int y = range[i][0][1]; y <= range[i][1][1]; y++)
                    for (int x = range[i][0][0]; x <= range[i][1][0]; x++) {
                        size_t c = grid_cell(dims, x, y, z);
                        if (pass == 0)
                            cell_start[c + 1]++;
                        else
                            cell_item[cell_start[c]++] = i;
                    }
        if (pass == 0)
            for (size_t c = 0; c < n_cells; c++)
                cell_start[c + 1] += cell_start[c];
        else {
            for (size_t c = n_cells; c > 0; c--)
                cell_start[c] = cell_start[c - 1];
            cell_start[0] = 0;
        }
    }
}

/* The grid of a check: the triangles, their cell ranges and the cells' lists. */
typedef struct crossing_grid {
    const tri3 *tris;
    int (*range)[2][3];
    int dims[3];
    const size_t *cell_start, *cell_item;
} crossing_grid;

/* Each patch face against the faces sharing a cell with it, each pair in the lowest
 * cell both cover (patch pairs once): every crossing pair counted (but no more than
 * FILL_COUNT_VISITS candidates past the first crossing are visited: then partial), the
 * first one's partner described in `what`, until the visits pass the limit. */
static bool check_stopped(const fill_crossings *found)
{
    return found->too_uneven || found->partial;
}

static void count_in_grid(const fill_patch *p, const crossing_grid *g, double tol,
                          fill_crossings *found, char *what, size_t what_size)
{
    const tri3 *tris = g->tris;
    int(*range)[2][3] = g->range;
    size_t visits = 0, visit_limit = p->shared->limits->check_visits, first_visits = 0;
    for (size_t i = 0; i < p->n_faces && !check_stopped(found); i++)
        for (int z = range[i][0][2]; z <= range[i][1][2] && !check_stopped(found); z++)
            for (int y = range[i][0][1]; y <= range[i][1][1] && !check_stopped(found); y++)
                for (int x = range[i][0][0]; x <= range[i][1][0]; x++) {
                    size_t c = grid_cell(g->dims, x, y, z);
                    visits += g->cell_start[c + 1] - g->cell_start[c];
                    if (found->n_pairs && visits > first_visits + FILL_COUNT_VISITS) {
                        found->partial = true; /* crossing everywhere: counted so far */
                        break;
                    }
                    if (visits > visit_limit) {
                        found->too_uneven = true;
                        snprintf(what, what_size,
                                 "its patch's triangles are too uneven to "
                                 "check for crossings (more than %zu candidate pairs)",
                                 visit_limit);
                        break;
                    }
                    for (size_t s = g->cell_start[c]; s < g->cell_start[c + 1]; s++) {
                        size_t j = g->cell_item[s];
                        if (j == i || (!tris[j].is_scan && j < i))
                            continue;
                        const int *lo_j = range[j][0], *lo_i = range[i][0];
                        if (x != (lo_i[0] > lo_j[0] ? lo_i[0] : lo_j[0]) ||
                            y != (lo_i[1] > lo_j[1] ? lo_i[1] : lo_j[1]) ||
                            z != (lo_i[2] > lo_j[2] ? lo_i[2] : lo_j[2]))
                            continue; /* tested in a lower cell they share */
                        meeting how = triangles_meet(&tris[i], &tris[j], tol);
                        if (how == APART)
                            continue;
                        if (how == OVERLAPPING && tris[j].is_scan && !tris[j].is_made &&
                            found->n_on_scan++ == 0)
                            found->on_scan_face = tris[j].id;
                        if (found->n_pairs++ == 0) {
                            first_visits = visits;
                            if (tris[j].is_made)
                                snprintf(what, what_size, "it crosses another patch");
                            else if (tris[j].is_scan)
                                snprintf(what, what_size, "it crosses scan face %u", tris[j].id);
                            else
                                snprintf(what, what_size, "it crosses itself");
                        }
                    }
                }
}

geob_status fill_count_crossings(const fill_patch *p, fill_crossings *found, char *what,
                                 size_t what_size)
{
    geob_status st = GEOB_OK;
    tri3 *tris = NULL;
    geob_id *loop = NULL;
    int(*range)[2][3] = NULL; /* per triangle: the lowest and highest cell on each axis */
    size_t *cell_start = NULL, *cell_item = NULL;
    uint32_t *candidates = NULL;
    *found = (fill_crossings){0, 0, 0, false, false};
    what[0] = '\0';
    double lo[3], hi[3], tol, cell;
    if (p->n_faces == 0 || !patch_box(p, lo, hi, &tol, &cell))
        return GEOB_OK;

    /* the patch's faces, then the scan's that reach into the box, off the loop */
    if (!(loop = geob_alloc_array(p->n_rim, sizeof *loop))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to check a patch of %zu faces", p->n_faces);
        goto done;
    }
    memcpy(loop, p->rim, p->n_rim * sizeof *loop);
    qsort(loop, p->n_rim, sizeof *loop, compare_loop_ids);
    size_t n_candidates = 0;
    if ((st = scan_candidates(p, lo, hi, &candidates, &n_candidates)))
        goto done;
    if (!(tris = geob_alloc_array(p->n_faces + n_candidates + p->shared->made.n, sizeof *tris))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to check a patch of %zu faces", p->n_faces);
        goto done;
    }
    size_t n_tris = gather_triangles(p, loop, lo, hi, candidates, n_candidates, tris);

    /* the grid: coarsened until its cells hold few copies of each triangle, then
     * counted, summed, filled (CSR) */
    crossing_grid g = {.tris = tris};
    size_t n_cells = grid_dims(lo, hi, cell, g.dims);
    if (!(range = geob_alloc_array(n_tris, sizeof *range))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to check a patch of %zu faces", p->n_faces);
        goto done;
    }
    size_t n_items = grid_ranges(tris, n_tris, lo, cell, g.dims, tol, range);
    while (n_items > FILL_GRID_ITEMS * n_tris && n_cells > 1) {
        cell *= 2;
        n_cells = grid_dims(lo, hi, cell, g.dims);
        n_items = grid_ranges(tris, n_tris, lo, cell, g.dims, tol, range);
    }
    if (!(cell_start = geob_calloc(n_cells + 1, sizeof *cell_start)) ||
        !(cell_item = geob_alloc_array(n_items ? n_items : 1, sizeof *cell_item))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to check a patch of %zu faces", p->n_faces);
        goto done;
    }
    grid_fill(n_tris, range, g.dims, n_cells, cell_start, cell_item);
    g.range = range;
    g.cell_start = cell_start;
    g.cell_item = cell_item;
    count_in_grid(p, &g, tol, found, what, what_size);
done:
    GEOB_FREE_ALL(range, cell_item, cell_start, tris, loop, candidates);
    return st;
}
