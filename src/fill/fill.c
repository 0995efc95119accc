/*
 * Filling the holes of a scan (Liepa 2003, "Filling holes in meshes"): each closed rim
 * loop gets a patch, made in three steps, each in its own file:
 *   1. fill_triangulate.c: a minimum-weight triangulation of the loop (largest
 *      dihedral angle, then area), long loops split first;
 *   2. fill_refine.c: refinement to the density of the scan around the loop, with
 *      edge relaxation;
 *   3. fill_fair.c: bi-Laplacian fairing of the new vertices (CHOLMOD).
 * fill_check.c then looks for a patch that crosses the scan or itself; such a patch is
 * tried again unfaired (the refined triangulation), and the loop is left open if that
 * crosses too.
 *
 * A loop is left open, with the reason, when
 *   - it is an open chain (a non-manifold edge cuts the rim there);
 *   - it has more than max_loop_edges edges;
 *   - every triangulation would reuse an edge of the scan;
 *   - its patch crosses the scan or itself.
 * Nothing else needs refusing, bow-ties and non-manifold edges near a loop included
 * (a loop through a bow-tie twice is cut there into simple loops, make_loop_patches()):
 * a patch is a disk glued along distinct loop vertices; each rim edge gets one face (2
 * in all), every other patch edge is new (diagonals that the scan or an earlier patch
 * has are never used: fill_rim_pair_taken()), and at each loop vertex the patch's
 * faces form one fan joined to the scan's faces through the two rim edges, so no
 * vertex gets a new separate fan. A bow-tie whose two fans lie on two loops stays as
 * non-manifold as it was (each patch closes its own fan); one that a loop passes twice
 * becomes manifold (its two parts' patches join the fans). The filled mesh therefore
 * has no non-manifold edge or vertex that the scan lacks (checked at the end).
 *
 * The filled mesh keeps the scan's vertices (ids, coordinates bit for bit) and faces
 * (order), then appends each filled loop's new vertices and faces, loop by loop.
 * Cost: O(n^3) for a loop of n <= FILL_MAX_DP_VERTS edges, O(F) per refinement round
 * and one sparse factorisation per patch; docs/fill.md has the timings.
 */
#include "fill/fill.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Longest polygon the O(n^3) programme takes before a split. Measured on circular
 * loops, one core (docs/fill.md): unsplit, 0.009 s at 100 vertices, 0.16 s at 200,
 * 0.46 s at 300, 1.3 s at 500; split at 200, loops of 1,000 / 2,000 / 3,000 edges take
 * 0.17 / 0.37 / 0.45 s (at 100: 0.05 s for 1,000, at 400: 1.0 s). */
#define FILL_MAX_DP_VERTS 200
/* Fairing solves, each with cotangent weights from the shape the previous one gave
 * (the first round's are those of the flat triangulation across the hole). Measured
 * on a sphere without a cap of 46 degrees (docs/fill.md): a geodesic across the patch
 * 2.16 % short after 1 round, 1.63 % after 2, 1.53 % after 3, 1.47 % after 5; on
 * stanford_bun000_rangescan rounds 1 -> 3 cost 0.75 -> 1.15 s. */
#define FILL_FAIR_ROUNDS 3
/* Patches of more new vertices than this are faired once: a round costs 0.2 s at
 * 10,000 vertices and about 1 s at 30,000, and the rounds change the evaluation cases'
 * detour medians by under 0.02 points (0.449 / 0.274 / 0.254 % with one round, 0.445 /
 * 0.257 / 0.276 % with three). */
#define FILL_REFAIR_MAX_VERTS 10000
/* Room for one loop's reason. */
#define FILL_REASON_SIZE 160

struct geob_fill {
    geob_mesh *mesh;
    size_t n_scan_verts, n_scan_faces;
    size_t n_loops, n_filled;
    geob_fill_loop *loops;
    char *reasons; /* n_loops by FILL_REASON_SIZE */
};

static const geob_fill_options fill_defaults = {
    .struct_size = sizeof(geob_fill_options),
    .fair = 1,
    .cotangent = 1,
    .fixed_rings = 2,
    .density = 1.4142135623730951, /* sqrt(2), Liepa's choice */
    .max_loop_edges = GEOB_FILL_MAX_LOOP_EDGES,
    .progress = NULL,
    .progress_user = NULL,
};

void geob_fill_options_init_sized(geob_fill_options *options, size_t struct_size)
{
    geob_options_fill(options, struct_size, &fill_defaults, sizeof fill_defaults);
}

static geob_status take_fill_options(const geob_fill_options *user, geob_fill_options *o)
{
    *o = fill_defaults;
    geob_status st = geob_options_take(o, sizeof *o, user, "fill options");
    if (st)
        return st;
    if (o->fair != 0 && o->fair != 1)
        return geob_fail(GEOB_EINVAL, "fill options: fair = %d, must be 0 or 1", o->fair);
    if (o->cotangent != 0 && o->cotangent != 1)
        return geob_fail(GEOB_EINVAL, "fill options: cotangent = %d, must be 0 or 1",
                         o->cotangent);
    if (o->fixed_rings != 1 && o->fixed_rings != 2)
        return geob_fail(GEOB_EINVAL, "fill options: fixed_rings = %d, must be 1 or 2",
                         o->fixed_rings);
    if (!(o->density > 0) || !isfinite(o->density))
        return geob_fail(GEOB_EINVAL, "fill options: density = %g, must be a positive number",
                         o->density);
    return GEOB_OK;
}

/* Why loop k cannot be filled as it is, into `reason`; "" if it can. */
static void check_loop(const geob_mesh *scan, size_t k, size_t max_edges, char *reason,
                       size_t size)
{
    const geob_id *v = scan->loop_verts + scan->loop_start[k];
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k];
    reason[0] = '\0';
    if (!scan->loop_closed[k])
        snprintf(reason, size, "open chain from vertex %u to %u (a non-manifold edge cuts the "
                 "rim there)", v[0], v[n - 1]);
    else if (max_edges && n > max_edges)
        snprintf(reason, size, "%zu rim edges, more than max_loop_edges = %zu", n, max_edges);
}

/* The patches of one loop. */
typedef struct loop_parts {
    size_t n;
    fill_patch *part;
} loop_parts;

static void loop_parts_release(loop_parts *lp)
{
    for (size_t i = 0; i < lp->n; i++)
        fill_patch_release(&lp->part[i]);
    geob_free(lp->part);
    lp->n = 0;
    lp->part = NULL;
}

/* Whether the patch should run the loop backwards: the scan face on each rim edge
 * u -> v runs u -> v itself, so the patch, oriented alike, must run v -> u. By
 * majority, as scans are not always consistently oriented. */
static bool loop_runs_with_scan(const geob_mesh *scan, const geob_id *v, size_t n)
{
    size_t with = 0;
    for (size_t q = 0; q < n; q++) {
        geob_id a = v[q], b = v[(q + 1) % n];
        geob_id e = fill_scan_edge(scan, a, b);
        if (e == GEOB_NONE)
            continue;
        const geob_id *t = scan->faces + 3 * (size_t)scan->edge_faces[2 * e];
        int c = t[0] == a ? 0 : t[1] == a ? 1 : 2;
        with += t[(c + 1) % 3] == b;
    }
    return 2 * with > n;
}

/* Refine, fair, and check the patch of the triangulation in p. *crosses when it
 * crosses the scan or itself, faired and unfaired (the refined triangulation). */
static geob_status finish_patch(fill_patch *p, const geob_fill_options *o, bool *crosses,
                                char *reason, size_t size)
{
    geob_status st = fill_refine(p, o->density);
    uint32_t face;
    *crosses = false;
    if (st)
        return st;
    if (o->fair) {
        double *unfaired = geob_alloc_array(3 * p->n_verts, sizeof *unfaired);
        if (!unfaired)
            return geob_fail(GEOB_ENOMEM, "fill: no memory for a patch of %zu vertices",
                             p->n_verts);
        memcpy(unfaired, p->xyz, 3 * p->n_verts * sizeof *unfaired);
        bool faired = false;
        /* weights from the faired shape again: the first round's come from the flat
         * triangulation across the hole (FILL_FAIR_ROUNDS) */
        int rounds = p->n_verts - p->n_rim <= FILL_REFAIR_MAX_VERTS ? FILL_FAIR_ROUNDS : 1;
        for (int round = 0; round < rounds && !st; round++) {
            st = fill_fair(p, o->cotangent, o->fixed_rings, &faired);
            if (!st && !faired && o->cotangent) /* uniform weights: always definite */
                st = fill_fair(p, false, o->fixed_rings, &faired);
        }
        if (!st)
            st = fill_find_crossing(p, crosses, &face, reason, size);
        if (!st && *crosses) /* the faired patch crosses: the refined one may not */
            memcpy(p->xyz, unfaired, 3 * p->n_verts * sizeof *unfaired);
        geob_free(unfaired);
        if (st || !*crosses)
            return st;
    }
    return fill_find_crossing(p, crosses, &face, reason, size);
}

/* Make the patch of one simple polygon of scan vertices; on one it cannot fill,
 * p->n_faces = 0 and `reason`. A patch that crosses the scan or itself is not tried
 * again with other triangulations: banning the diagonals of the crossing triangle and
 * triangulating again (up to 4 and 16 tries) closed none of the 4 loops of
 * stanford_bun000_rangescan that cross, in 1.3 and 2.6 times the time (docs/fill.md). */
static geob_status make_patch(const geob_mesh *scan, const geob_id *v, size_t n,
                              const geob_fill_options *o, fill_pairs *taken, fill_patch *p,
                              char *reason, size_t size)
{
    bool crosses = false;
    geob_status st = fill_patch_init(p, scan, v, n, loop_runs_with_scan(scan, v, n));
    p->taken = taken;
    if (!st)
        st = fill_triangulate(p, FILL_MAX_DP_VERTS, reason, size);
    if (!st && p->n_faces)
        st = finish_patch(p, o, &crosses, reason, size);
    if (!st && crosses)
        p->n_faces = 0;
    else if (!st && p->n_faces)
        reason[0] = '\0'; /* the faired patch may have crossed, the unfaired one not */
    if (!st && p->n_faces)
        st = fill_pairs_add_patch(taken, p);
    return st;
}

/* The patches of loop k. A loop that passes through a bow-tie vertex twice is cut
 * there into simple loops, each patched on its own: the two patches at the vertex
 * each join one of its scan fans to the other, so it ends with one fan (manifold),
 * where a single patch would have had to use the vertex twice. Cutting: walk the
 * loop with a stack of the vertices since the last cut; a vertex already on the stack
 * closes the simple loop above it. `pos`: n_verts entries, all 0, left so. On a loop
 * it cannot fill, no parts and `reason`. */
static geob_status make_loop_patches(const geob_mesh *scan, size_t k, const geob_fill_options *o,
                                     uint32_t *pos, fill_pairs *taken, loop_parts *lp,
                                     char *reason, size_t size)
{
    geob_status st = GEOB_OK;
    const geob_id *v = scan->loop_verts + scan->loop_start[k];
    size_t n = scan->loop_start[k + 1] - scan->loop_start[k], top = 0, cap_parts = 1;
    geob_id *stack = geob_alloc_array(n, sizeof *stack);
    lp->n = 0;
    lp->part = geob_calloc(1, sizeof *lp->part);
    if (!stack || !lp->part) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for a loop of %zu vertices", n);
        goto done;
    }
    for (size_t q = 0; q <= n && !reason[0]; q++) {
        size_t from;
        if (q < n && !pos[v[q]]) {
            stack[top++] = v[q];
            pos[v[q]] = (uint32_t)top;
            continue;
        }
        /* a simple loop: from the earlier visit of v[q] to the top, or all at the end */
        from = q < n ? pos[v[q]] - 1 : 0;
        if (top - from < 3) {
            snprintf(reason, size, "passes twice through vertex %u with fewer than 3 vertices "
                     "between", v[q < n ? q : 0]);
            break;
        }
        if (lp->n == cap_parts) {
            fill_patch *grown = geob_realloc_array(lp->part, 2 * cap_parts, sizeof *grown);
            if (!grown) {
                st = geob_fail(GEOB_ENOMEM, "fill: no memory for the patches of loop %zu", k);
                goto done;
            }
            lp->part = grown;
            cap_parts *= 2;
        }
        fill_patch *p = &lp->part[lp->n++];
        memset(p, 0, sizeof *p);
        if ((st = make_patch(scan, stack + from, top - from, o, taken, p, reason, size)))
            goto done;
        if (!p->n_faces && !reason[0])
            snprintf(reason, size, "no patch found");
        for (size_t i = from + 1; i < top; i++)
            pos[stack[i]] = 0;
        top = from + 1;
    }
done:
    for (size_t i = 0; stack && i < top; i++)
        pos[stack[i]] = 0;
    geob_free(stack);
    if (st || reason[0])
        loop_parts_release(lp);
    return st;
}

/* The filled mesh: the scan, then every patch's new vertices and faces. */
static geob_status assemble(const geob_mesh *scan, const loop_parts *parts, geob_mesh **out)
{
    size_t n_verts = scan->n_verts, n_faces = scan->n_faces;
    for (size_t k = 0; k < scan->n_rim_loops; k++)
        for (size_t i = 0; i < parts[k].n; i++) {
            n_verts += parts[k].part[i].n_verts - parts[k].part[i].n_rim;
            n_faces += parts[k].part[i].n_faces;
        }
    mesh_data md;
    mesh_data_init(&md, scan->name, MESH_LOC_NONE);
    geob_status st = mesh_data_reserve(&md, n_verts, n_faces);
    if (st) {
        mesh_data_release(&md);
        return st;
    }
    /* adds cannot fail: room reserved */
    for (size_t v = 0; v < scan->n_verts; v++)
        mesh_data_add_vertex(&md, scan->xyz[3 * v], scan->xyz[3 * v + 1], scan->xyz[3 * v + 2], v);
    for (size_t k = 0; k < scan->n_rim_loops; k++)
        for (size_t i = 0; i < parts[k].n; i++) {
            const fill_patch *p = &parts[k].part[i];
            for (size_t v = p->n_rim; v < p->n_verts; v++)
                mesh_data_add_vertex(&md, p->xyz[3 * v], p->xyz[3 * v + 1], p->xyz[3 * v + 2],
                                     md.n_verts);
        }
    for (size_t f = 0; f < scan->n_faces; f++) {
        const int64_t idx[3] = {scan->faces[3 * f], scan->faces[3 * f + 1], scan->faces[3 * f + 2]};
        mesh_data_add_polygon(&md, 3, idx, f);
    }
    size_t first_new = scan->n_verts;
    for (size_t k = 0; k < scan->n_rim_loops; k++)
        for (size_t i = 0; i < parts[k].n; i++) {
            const fill_patch *p = &parts[k].part[i];
            for (size_t f = 0; f < p->n_faces; f++) {
                int64_t idx[3];
                for (int c = 0; c < 3; c++) {
                    uint32_t l = p->faces[3 * f + c];
                    idx[c] = l < p->n_rim ? (int64_t)p->rim[l] : (int64_t)(first_new + l - p->n_rim);
                }
                mesh_data_add_polygon(&md, 3, idx, md.n_tris);
            }
            first_new += p->n_verts - p->n_rim;
        }
    geob_mesh_options mo;
    geob_mesh_options_init(&mo);
    mo.allow_nonmanifold = 1; /* the scan was accepted as it is */
    return mesh_finish(&md, &mo, out);
}

/* Once per loop (loops are the outer iterations) and once at the end; true: stop. */
static bool report_progress(const geob_fill_options *o, double fraction)
{
    if (!o->progress)
        return false;
    geob_progress report = {.stage = GEOB_STAGE_FILL, .fraction = fraction, .stress = NAN};
    return o->progress(o->progress_user, &report) != 0;
}

geob_status geob_fill_create(const geob_mesh *scan, const geob_fill_options *options,
                             geob_fill **fill)
{
    if (!fill)
        return geob_fail(GEOB_EINVAL, "geob_fill_create: fill (the output) is NULL");
    *fill = NULL;
    if (!scan)
        return geob_fail(GEOB_EINVAL, "geob_fill_create: scan is NULL");
    geob_fill_options o;
    geob_status st = take_fill_options(options, &o);
    if (st)
        return st;
    if ((st = mesh_require_valid(scan, "fill")))
        return st;

    size_t n_loops = scan->n_rim_loops;
    loop_parts *parts = NULL;
    uint32_t *pos = NULL;
    fill_pairs taken = {0, 0, NULL};
    geob_fill *f = geob_calloc(1, sizeof *f);
    if (!f || !(pos = geob_calloc(scan->n_verts + 1, sizeof *pos)) || !(f->loops = geob_calloc(n_loops + 1, sizeof *f->loops)) ||
        !(f->reasons = geob_calloc(n_loops + 1, FILL_REASON_SIZE)) ||
        !(parts = geob_calloc(n_loops + 1, sizeof *parts))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory for the report of %zu loops", n_loops);
        goto done;
    }
    f->n_scan_verts = scan->n_verts;
    f->n_scan_faces = scan->n_faces;
    f->n_loops = n_loops;
    for (size_t k = 0; k < n_loops; k++) {
        if (report_progress(&o, (double)k / (double)n_loops)) {
            st = geob_fail(GEOB_ECANCELED, "fill: canceled by the progress callback");
            goto done;
        }
        char *reason = f->reasons + k * FILL_REASON_SIZE;
        check_loop(scan, k, o.max_loop_edges, reason, FILL_REASON_SIZE);
        if (!reason[0] &&
            (st = make_loop_patches(scan, k, &o, pos, &taken, &parts[k], reason,
                                    FILL_REASON_SIZE)))
            goto done;
        size_t n = scan->loop_start[k + 1] - scan->loop_start[k], added_v = 0, added_f = 0;
        for (size_t i = 0; i < parts[k].n; i++) {
            added_v += parts[k].part[i].n_verts - parts[k].part[i].n_rim;
            added_f += parts[k].part[i].n_faces;
        }
        f->loops[k] = (geob_fill_loop){
            .loop = k,
            .n_rim_edges = scan->loop_closed[k] ? n : n - 1,
            .n_verts_added = added_v,
            .n_faces_added = added_f,
            .filled = parts[k].n > 0,
            .reason = reason,
        };
        f->n_filled += parts[k].n > 0;
    }
    if ((st = assemble(scan, parts, &f->mesh)))
        goto done;
    if (report_progress(&o, 1.0)) {
        st = geob_fail(GEOB_ECANCELED, "fill: canceled by the progress callback");
        goto done;
    }
    /* the construction adds no non-manifold element; a failure here is a bug */
    if (f->mesh->n_nonmanifold_edges > scan->n_nonmanifold_edges ||
        f->mesh->n_nonmanifold_vertices > scan->n_nonmanifold_vertices) {
        st = geob_fail(GEOB_EMESH, "fill: the filled mesh has %zu non-manifold edges and %zu "
                       "vertices, the scan %zu and %zu (a bug: please report it)",
                       f->mesh->n_nonmanifold_edges, f->mesh->n_nonmanifold_vertices,
                       scan->n_nonmanifold_edges, scan->n_nonmanifold_vertices);
        goto done;
    }
done:
    for (size_t k = 0; parts && k < n_loops; k++)
        loop_parts_release(&parts[k]);
    geob_free(parts);
    geob_free(pos);
    fill_pairs_release(&taken);
    if (st) {
        geob_fill_free(f);
        return st;
    }
    *fill = f;
    return GEOB_OK;
}

void geob_fill_free(geob_fill *fill)
{
    if (!fill)
        return;
    geob_mesh_free(fill->mesh);
    geob_free(fill->loops);
    geob_free(fill->reasons);
    geob_free(fill);
}

const geob_mesh *geob_fill_mesh(const geob_fill *fill) { return fill->mesh; }
size_t geob_fill_n_scan_verts(const geob_fill *fill) { return fill->n_scan_verts; }
size_t geob_fill_n_scan_faces(const geob_fill *fill) { return fill->n_scan_faces; }
size_t geob_fill_n_loops(const geob_fill *fill) { return fill->n_loops; }
size_t geob_fill_n_filled(const geob_fill *fill) { return fill->n_filled; }

geob_status geob_fill_loop_report(const geob_fill *fill, size_t k, geob_fill_loop *out)
{
    if (k >= fill->n_loops)
        return geob_fail(GEOB_EINVAL, "fill loop %zu of %zu", k, fill->n_loops);
    *out = fill->loops[k];
    return GEOB_OK;
}
