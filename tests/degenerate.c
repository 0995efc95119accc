/*
 * Degenerate sheets and the properties of exact geodesics on them (degenerate.h).
 */
#include "degenerate.h"
#include "shapes.h"
#include "bounds/trace.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static size_t draw(uint64_t *state, size_t n)
{
    return (size_t)(shape_random(state) * (double)n) % n;
}

/* Twice the signed area of (p, q, r) in the plane, and the longest squared side. */
static double signed_area2(const double *p, const double *q, const double *r, double *longest2)
{
    double a[2] = {q[0] - p[0], q[1] - p[1]}, b[2] = {r[0] - p[0], r[1] - p[1]};
    double c[2] = {r[0] - q[0], r[1] - q[1]};
    *longest2 =
        fmax(a[0] * a[0] + a[1] * a[1], fmax(b[0] * b[0] + b[1] * b[1], c[0] * c[0] + c[1] * c[1]));
    return a[0] * b[1] - a[1] * b[0];
}

/* Whether moving vertex v to `to` (x, y) turns none of its faces over (a face may go
 * flat: rounding may leave it a hair below zero). */
static int keeps_orientation(const double *xyz, const geob_id *faces, size_t nf, geob_id v,
                             const double *to)
{
    for (size_t f = 0; f < nf; f++) {
        const geob_id *t = faces + 3 * f;
        if (t[0] != v && t[1] != v && t[2] != v)
            continue;
        const double *p[3];
        for (int k = 0; k < 3; k++)
            p[k] = t[k] == v ? to : xyz + 3 * (size_t)t[k];
        double longest2;
        if (signed_area2(p[0], p[1], p[2], &longest2) < -1e-15 * longest2)
            return 0;
    }
    return 1;
}

/* The corners of a face of v other than v, in the face's order after v. */
static void far_edge(const geob_id *t, geob_id v, geob_id *a, geob_id *b)
{
    int c = mesh_slot_of(t, v);
    *a = t[(c + 1) % 3];
    *b = t[(c + 2) % 3];
}

/* Where defect `kind` puts vertex v (3 coordinates; heights move along for bumpy
 * sheets), using the face `t` of v, and the edge it goes onto (a needle's or a twin's
 * neighbour twice); 0 if the kind needs what the face lacks. */
static int defect_target(sheet_defect kind, const double *xyz, const geob_id *t, geob_id v,
                         uint64_t *state, double *to, geob_id *onto)
{
    geob_id a, b;
    far_edge(t, v, &a, &b);
    onto[0] = a;
    onto[1] = b;
    const double *pa = xyz + 3 * (size_t)a, *pb = xyz + 3 * (size_t)b, *pv = xyz + 3 * (size_t)v;
    double s = kind == SHEET_CAP ? 0.5 : 0.02 + 0.96 * shape_random(state);
    double ab = 0;
    for (int k = 0; k < 3; k++) {
        to[k] = pa[k] + s * (pb[k] - pa[k]);
        ab += (pb[k] - pa[k]) * (pb[k] - pa[k]);
    }
    ab = sqrt(ab);
    if (kind == SHEET_SLIVER) {
        /* back towards v by 1e-9 .. 1e-13 of the edge */
        double eps = pow(10.0, -9.0 - (double)draw(state, 5)) * ab, dv = 0;
        for (int k = 0; k < 3; k++)
            dv += (pv[k] - to[k]) * (pv[k] - to[k]);
        dv = sqrt(dv);
        if (!(dv > 0))
            return 0;
        for (int k = 0; k < 3; k++)
            to[k] += eps * (pv[k] - to[k]) / dv;
    } else if (kind == SHEET_NEEDLE || kind == SHEET_TWIN) {
        /* next to, or onto, one end of the far edge (a neighbour of v) */
        int first = shape_random(state) < 0.5;
        const double *pu = first ? pa : pb;
        onto[0] = onto[1] = first ? a : b;
        double eps = kind == SHEET_TWIN ? 0 : pow(10.0, -6.0 - (double)draw(state, 8));
        for (int k = 0; k < 3; k++)
            to[k] = pu[k] + eps * (pv[k] - pu[k]);
    }
    return 1;
}

/* A random rotation (a unit quaternion's matrix). */
static void random_rotation(uint64_t *state, double *r)
{
    double q[4], n = 0;
    for (int k = 0; k < 4; k++) {
        q[k] = 2 * shape_random(state) - 1;
        n += q[k] * q[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 4; k++)
        q[k] /= n;
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    memcpy(r, m, sizeof m);
}

degenerate_sheet shape_degenerate_sheet(uint64_t seed, int flat, sheet_defect only)
{
    degenerate_sheet s = {.flat = flat};
    uint64_t state = seed * 0x9e3779b97f4a7c15ull + 12345;
    size_t n = 4 + draw(&state, 9); /* 4 .. 12 vertices a side */
    double jitter = 0.3 * shape_random(&state);
    int alternate = shape_random(&state) < 0.5;
    size_t nv = n * n, nf = 2 * (n - 1) * (n - 1);
    double *xyz = malloc(3 * nv * sizeof *xyz);
    geob_id *faces = malloc(3 * nf * sizeof *faces);
    s.plane_xy = flat ? malloc(2 * nv * sizeof *s.plane_xy) : NULL;
    if (!xyz || !faces || (flat && !s.plane_xy))
        goto done;
    double h = 1.0 / (double)(n - 1);
    double *jittered = malloc(3 * nv * sizeof *jittered);
    if (!jittered)
        goto done;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double *p = xyz + 3 * (j * n + i), *q = jittered + 3 * (j * n + i);
            int inside = i > 0 && j > 0 && i + 1 < n && j + 1 < n;
            q[0] = (double)i * h + (inside ? jitter * h * (2 * shape_random(&state) - 1) : 0);
            q[1] = (double)j * h + (inside ? jitter * h * (2 * shape_random(&state) - 1) : 0);
            q[2] = flat || !inside ? 0 : 0.4 * h * (2 * shape_random(&state) - 1);
            p[0] = (double)i * h;
            p[1] = (double)j * h;
            p[2] = q[2];
        }
    geob_id *f = faces;
    for (size_t j = 0; j + 1 < n; j++)
        for (size_t i = 0; i + 1 < n; i++) {
            geob_id a = (geob_id)(j * n + i), b = a + 1, c = b + (geob_id)n, d = a + (geob_id)n;
            int other = alternate && (i + j) % 2;
            geob_id quad[6] = {a, b, other ? d : c, other ? b : a, c, d};
            memcpy(f, quad, sizeof quad);
            f += 6;
        }
    /* the jitter, vertex by vertex, where it turns no face over: a flat sheet with a face
     * turned over overlaps itself, and its geodesics are no longer straight segments
     * (bumpy sheets keep their folds, a surface like any other) */
    for (size_t v = 0; v < nv; v++)
        if (!flat || keeps_orientation(xyz, faces, nf, (geob_id)v, jittered + 3 * v))
            memcpy(xyz + 3 * v, jittered + 3 * v, 3 * sizeof *xyz);
    free(jittered);
    /* the defects, each on an interior vertex not moved before */
    size_t want = 1 + draw(&state, n < SHEET_MAX_MOVED ? n : SHEET_MAX_MOVED);
    for (size_t tries = 0; tries < 20 * want && s.n_moved < want; tries++) {
        geob_id v = (geob_id)((1 + draw(&state, n - 2)) * n + 1 + draw(&state, n - 2));
        int seen = 0;
        for (size_t k = 0; k < s.n_moved; k++)
            seen |= s.moved[k] == v;
        if (seen)
            continue;
        geob_id around[8];
        size_t n_around = 0;
        for (size_t g = 0; g < nf && n_around < 8; g++)
            if (faces[3 * g] == v || faces[3 * g + 1] == v || faces[3 * g + 2] == v)
                around[n_around++] = (geob_id)g;
        sheet_defect kind = (sheet_defect)draw(&state, SHEET_DEFECT_COUNT);
        if (only != SHEET_DEFECT_COUNT)
            kind = only;
        double to[3];
        const geob_id *t = faces + 3 * (size_t)around[draw(&state, n_around)];
        geob_id onto[2];
        if (!defect_target(kind, xyz, t, v, &state, to, onto) ||
            !keeps_orientation(xyz, faces, nf, v, to))
            continue;
        memcpy(xyz + 3 * (size_t)v, to, sizeof to);
        s.moved_kind[s.n_moved] = kind;
        memcpy(s.moved_onto[s.n_moved], onto, sizeof onto);
        s.moved[s.n_moved++] = v;
        s.n_defects[kind]++;
    }
    /* placed at random in space, at a random scale */
    s.scale = pow(10.0, -3.0 + 6.0 * shape_random(&state));
    double r[9], shift[3];
    random_rotation(&state, r);
    for (int k = 0; k < 3; k++)
        shift[k] = s.scale * (2 * shape_random(&state) - 1);
    for (size_t v = 0; v < nv; v++) {
        double *p = xyz + 3 * v, q[3];
        if (flat) {
            s.plane_xy[2 * v] = p[0];
            s.plane_xy[2 * v + 1] = p[1];
        }
        for (int k = 0; k < 3; k++)
            q[k] =
                s.scale * (r[3 * k] * p[0] + r[3 * k + 1] * p[1] + r[3 * k + 2] * p[2]) + shift[k];
        memcpy(p, q, sizeof q);
    }
    geob_mesh_create(nv, xyz, nf, faces, NULL, &s.mesh);
done:
    free(xyz);
    free(faces);
    return s;
}

void degenerate_sheet_free(degenerate_sheet *sheet)
{
    geob_mesh_free(sheet->mesh);
    free(sheet->plane_xy);
    sheet->mesh = NULL;
    sheet->plane_xy = NULL;
}

/* Record a violation: count it, keep the worst relative excess, name the first. */
static void note(exact_properties *r, size_t *count, double *worst, double excess, const char *what)
{
    if (isnan(excess))
        return; /* a failed run, counted as such */
    if (excess > *worst)
        *worst = excess;
    if (excess <= EXACT_PROPERTY_TOL)
        return;
    if (!r->first[0])
        snprintf(r->first, sizeof r->first, "%s", what);
    (*count)++;
}

/* |got - want| (or got - want, one-sided) relative to max(want, floor). */
static double excess(double got, double want, double floor, int one_sided)
{
    double d = one_sided ? got - want : fabs(got - want);
    return d / fmax(fabs(want), floor);
}

void check_exact_properties(const degenerate_sheet *sheet, size_t n_sources, uint64_t seed,
                            exact_properties *r)
{
    const geob_mesh *mesh = sheet->mesh;
    if (!mesh) {
        if (!r->first[0])
            snprintf(r->first, sizeof r->first, "the sheet could not be made: %s", geob_errmsg());
        r->failed++;
        return;
    }
    size_t n = geob_mesh_n_verts(mesh);
    double floor = geob_mesh_mean_edge_length(mesh);
    if (n_sources > n)
        n_sources = n;
    geob_id *src = malloc(n_sources * sizeof *src);
    double *d = malloc(n_sources * n * sizeof *d), *fmm = malloc(n * sizeof *fmm);
    double *upper = malloc(n * sizeof *upper);
    uint32_t *m = malloc(n * sizeof *m), *mh = malloc(n * sizeof *mh);
    geob_exact_workspace *ws = NULL;
    geob_fmm_workspace *fws = NULL;
    if (!src || !d || !fmm || !upper || !m || !mh ||
        geob_exact_workspace_create(mesh, &ws) != GEOB_OK ||
        geob_fmm_workspace_create(mesh, &fws) != GEOB_OK) {
        r->failed++;
        goto done;
    }
    /* the moved vertices first, then others drawn */
    size_t k = 0;
    uint64_t state = seed ^ 0x5eedull;
    for (; k < sheet->n_moved && k < n_sources; k++)
        src[k] = sheet->moved[k];
    for (size_t tries = 0; k < n_sources && tries < 50 * n_sources; tries++) {
        geob_id v = (geob_id)draw(&state, n);
        int seen = 0;
        for (size_t j = 0; j < k; j++)
            seen |= src[j] == v;
        if (!seen)
            src[k++] = v;
    }
    n_sources = k;
    char what[320];
    for (size_t a = 0; a < n_sources; a++) {
        double *row = d + a * n;
        geob_status st = geob_exact_distance(mesh, src[a], NULL, ws, row, m, mh);
        r->n_sources++;
        if (st) {
            if (!r->first[0])
                snprintf(r->first, sizeof r->first, "exact from vertex %u: %s", src[a],
                         geob_errmsg());
            r->failed++;
            for (size_t v = 0; v < n; v++)
                row[v] = NAN;
            continue;
        }
        for (geob_id v = 0; v < n; v++) {
            geob_exact_path_info info;
            if (geob_exact_path(mesh, ws, v, NULL, 0, &info) != GEOB_OK) {
                if (!r->first[0])
                    snprintf(r->first, sizeof r->first, "path from %u to %u: %s", src[a], v,
                             geob_errmsg());
                r->failed++;
                continue;
            }
            snprintf(what, sizeof what, "vertex %u to %u: exact %.17g, its traced path %.17g",
                     src[a], v, row[v], info.length);
            note(r, &r->path, &r->worst_path, excess(row[v], info.length, floor, 1), what);
            double over = excess(info.length, row[v], floor, 1);
            if (over > r->worst_trace)
                r->worst_trace = over;
            r->n_compared++;
        }
        /* fast marching's traced paths are paths too: never shorter than exact */
        if (geob_fmm_distance(mesh, src[a], NULL, fws, fmm, NULL, NULL) == GEOB_OK &&
            trace_field(mesh, fmm, src[a], 0, 1, upper) == GEOB_OK)
            for (size_t v = 0; v < n; v++) {
                snprintf(what, sizeof what,
                         "vertex %u to %zu: exact %.17g, fast marching's "
                         "traced path %.17g",
                         src[a], v, row[v], upper[v]);
                note(r, &r->path, &r->worst_path, excess(row[v], upper[v], floor, 1), what);
            }
        if (sheet->flat) {
            const double *p = sheet->plane_xy + 2 * (size_t)src[a];
            for (size_t v = 0; v < n; v++) {
                const double *q = sheet->plane_xy + 2 * v;
                double truth = sheet->scale * hypot(q[0] - p[0], q[1] - p[1]);
                snprintf(what, sizeof what,
                         "flat sheet, vertex %u to %zu: exact %.17g, the "
                         "straight segment %.17g",
                         src[a], v, row[v], truth);
                note(r, &r->flat, &r->worst_flat, excess(row[v], truth, floor, 0), what);
                r->n_compared++;
            }
        }
    }
    for (size_t a = 0; a < n_sources; a++)
        for (size_t b = 0; b < n_sources; b++) {
            if (a == b)
                continue;
            double ab = d[a * n + src[b]], ba = d[b * n + src[a]];
            if (a < b) {
                snprintf(what, sizeof what, "d(%u, %u) = %.17g but d(%u, %u) = %.17g", src[a],
                         src[b], ab, src[b], src[a], ba);
                note(r, &r->symmetry, &r->worst_symmetry, excess(ab, ba, floor, 0), what);
                r->n_compared++;
            }
            for (size_t v = 0; v < n; v++) {
                double av = d[a * n + v], bv = d[b * n + v];
                r->n_compared++;
                snprintf(what, sizeof what,
                         "d(%u, %zu) = %.17g > d(%u, %u) + d(%u, %zu) = "
                         "%.17g",
                         src[a], v, av, src[a], src[b], src[b], v, ab + bv);
                note(r, &r->triangle, &r->worst_triangle, excess(av, ab + bv, floor, 1), what);
            }
        }
done:
    geob_exact_workspace_free(ws);
    geob_fmm_workspace_free(fws);
    free(src);
    free(d);
    free(fmm);
    free(upper);
    free(m);
    free(mh);
}

size_t exact_properties_violations(const exact_properties *r)
{
    return r->flat + r->symmetry + r->triangle + r->path + r->failed;
}
