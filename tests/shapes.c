/*
 * Meshes of known shape and their analytic geodesics (see shapes.h). Each builder
 * fills arrays and hands them to geob_mesh_create(); NULL if that fails (the test
 * then fails on the NULL).
 */
#include "shapes.h"
#include "mesh/mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double shape_random(uint64_t *state)
{
    /* 64-bit linear congruential step, top 53 bits */
    *state = *state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*state >> 11) * (1.0 / 9007199254740992.0);
}

geob_id shape_nearest_vertex_of(const geob_mesh *mesh, size_t n, double x, double y, double z)
{
    const double *p = geob_mesh_coords(mesh);
    geob_id best = 0;
    double best_d = INFINITY;
    for (size_t v = 0; v < n; v++) {
        double dx = p[3 * v] - x, dy = p[3 * v + 1] - y, dz = p[3 * v + 2] - z;
        double d = dx * dx + dy * dy + dz * dz;
        if (d < best_d) {
            best_d = d;
            best = (geob_id)v;
        }
    }
    return best;
}

geob_id shape_nearest_vertex(const geob_mesh *mesh, double x, double y, double z)
{
    return shape_nearest_vertex_of(mesh, geob_mesh_n_verts(mesh), x, y, z);
}

static geob_mesh *make_mesh(size_t nv, const double *xyz, size_t nf, const geob_id *faces)
{
    geob_mesh *mesh = NULL;
    geob_mesh_create(nv, xyz, nf, faces, NULL, &mesh);
    return mesh;
}

/* What a builder fills: xyz for nv vertices and faces for nf triangles. */
typedef struct shape_arrays {
    size_t nv, nf;
    double *xyz;
    geob_id *faces;
} shape_arrays;

/* Both arrays, or neither and false (out of memory). */
static bool arrays_alloc(shape_arrays *arrays, size_t nv, size_t nf)
{
    arrays->nv = nv;
    arrays->nf = nf;
    arrays->xyz = malloc(3 * nv * sizeof *arrays->xyz);
    arrays->faces = malloc(3 * nf * sizeof *arrays->faces);
    if (arrays->xyz && arrays->faces)
        return true;
    free(arrays->xyz);
    free(arrays->faces);
    return false;
}

/* The mesh of the arrays, read with `options` (NULL: defaults), and the arrays freed;
 * NULL if it is refused. */
static geob_mesh *arrays_to_mesh(shape_arrays *arrays, const geob_mesh_options *options)
{
    geob_mesh *mesh = NULL;
    geob_mesh_create(arrays->nv, arrays->xyz, arrays->nf, arrays->faces, options, &mesh);
    free(arrays->xyz);
    free(arrays->faces);
    return mesh;
}

/* Two triangles of the quad (a b c d counter-clockwise), split by a-c or b-d. */
static geob_id *add_quad(geob_id *f, geob_id a, geob_id b, geob_id c, geob_id d, int other_diag)
{
    if (other_diag) {
        f[0] = a, f[1] = b, f[2] = d;
        f[3] = b, f[4] = c, f[5] = d;
    } else {
        f[0] = a, f[1] = b, f[2] = c;
        f[3] = a, f[4] = c, f[5] = d;
    }
    return f + 6;
}

geob_mesh *shape_grid(size_t nx, size_t ny, double width, double height, double jitter,
                      int alternate, uint64_t seed)
{
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, nx * ny, 2 * (nx - 1) * (ny - 1)))
        return NULL;
    double hx = width / (double)(nx - 1), hy = height / (double)(ny - 1);
    uint64_t state = seed;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            double *p = arrays.xyz + 3 * (j * nx + i);
            p[0] = (double)i * hx;
            p[1] = (double)j * hy;
            p[2] = 0;
            if (jitter > 0 && i > 0 && j > 0 && i + 1 < nx && j + 1 < ny) {
                p[0] += jitter * hx * (2 * shape_random(&state) - 1);
                p[1] += jitter * hy * (2 * shape_random(&state) - 1);
            }
        }
    geob_id *f = arrays.faces;
    for (size_t j = 0; j + 1 < ny; j++)
        for (size_t i = 0; i + 1 < nx; i++) {
            geob_id a = (geob_id)(j * nx + i);
            f = add_quad(f, a, a + 1, a + 1 + (geob_id)nx, a + (geob_id)nx,
                         alternate ? (int)((i + j) & 1) : 0);
        }
    return arrays_to_mesh(&arrays, NULL);
}

geob_mesh *shape_obtuse_strip(size_t nx, size_t ny, double dx, double dy)
{
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, nx * ny, 2 * (nx - 1) * (ny - 1)))
        return NULL;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            double *p = arrays.xyz + 3 * (j * nx + i);
            p[0] = ((double)i + (j & 1 ? 0.5 : 0.0)) * dx;
            p[1] = (double)j * dy;
            p[2] = 0;
        }
    geob_id *f = arrays.faces;
    for (size_t j = 0; j + 1 < ny; j++)
        for (size_t i = 0; i + 1 < nx; i++) {
            geob_id a = (geob_id)(j * nx + i), b = a + 1;
            geob_id c = (geob_id)((j + 1) * nx + i), d = c + 1;
            /* even rows: the row above is shifted right, so (a b c) and (b d c) */
            if ((j & 1) == 0) {
                f[0] = a, f[1] = b, f[2] = c;
                f[3] = b, f[4] = d, f[5] = c;
            } else {
                f[0] = a, f[1] = d, f[2] = c;
                f[3] = a, f[4] = b, f[5] = d;
            }
            f += 6;
        }
    return arrays_to_mesh(&arrays, NULL);
}

/* ---- icosphere ------------------------------------------------------------------- */

typedef struct sphere_build {
    double *xyz;
    size_t nv, cap_v;
    geob_id *faces;
    size_t nf;
    /* midpoint cache: for edge (a, b), a < b, in a hash table of (key, vertex) */
    uint64_t *keys;
    geob_id *mids;
    size_t cap_h;
} sphere_build;

static geob_id sphere_midpoint(sphere_build *s, geob_id a, geob_id b)
{
    if (a > b) {
        geob_id t = a;
        a = b;
        b = t;
    }
    uint64_t key = ((uint64_t)a << 32) | b;
    size_t h = (size_t)((key * 11400714819323198485ull) >> 20) % s->cap_h;
    while (s->keys[h] != UINT64_MAX) {
        if (s->keys[h] == key)
            return s->mids[h];
        h = (h + 1) % s->cap_h;
    }
    const double *p = s->xyz + 3 * a, *q = s->xyz + 3 * b;
    double m[3] = {p[0] + q[0], p[1] + q[1], p[2] + q[2]};
    double len = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    geob_id v = (geob_id)s->nv++;
    for (int k = 0; k < 3; k++)
        s->xyz[3 * v + k] = m[k] / len;
    s->keys[h] = key;
    s->mids[h] = v;
    return v;
}

geob_mesh *shape_icosphere(int levels, double radius)
{
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    static const double base[12][3] = {{-1, 1, 0}, {1, 1, 0}, {-1, -1, 0}, {1, -1, 0},
                                       {0, -1, 1}, {0, 1, 1}, {0, -1, -1}, {0, 1, -1},
                                       {1, 0, -1}, {1, 0, 1}, {-1, 0, -1}, {-1, 0, 1}};
    static const geob_id base_faces[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10},
                                              {0, 10, 11}, {1, 5, 9},  {5, 11, 4}, {11, 10, 2},
                                              {10, 7, 6},  {7, 1, 8},  {3, 9, 4},  {3, 4, 2},
                                              {3, 2, 6},   {3, 6, 8},  {3, 8, 9},  {4, 9, 5},
                                              {2, 4, 11},  {6, 2, 10}, {8, 6, 7},  {9, 8, 1}};
    size_t nf_final = 20, nv_final = 12;
    for (int l = 0; l < levels; l++) {
        nv_final += nf_final * 3 / 2;
        nf_final *= 4;
    }
    sphere_build s = {0};
    geob_mesh *mesh = NULL;
    geob_id *next = NULL;
    s.cap_v = nv_final;
    s.xyz = malloc(3 * nv_final * sizeof *s.xyz);
    s.faces = malloc(3 * nf_final * sizeof *s.faces);
    next = malloc(3 * nf_final * sizeof *next);
    s.cap_h = 2 * nf_final + 17;
    s.keys = malloc(s.cap_h * sizeof *s.keys);
    s.mids = malloc(s.cap_h * sizeof *s.mids);
    if (!s.xyz || !s.faces || !next || !s.keys || !s.mids)
        goto done;
    memset(s.keys, 0xff, s.cap_h * sizeof *s.keys);
    for (int v = 0; v < 12; v++) {
        /* the golden-rectangle vertices: one coordinate pair scaled by t */
        double p[3] = {base[v][0], base[v][1], base[v][2]};
        if (v < 4)
            p[1] *= t;
        else if (v < 8)
            p[2] *= t;
        else
            p[0] *= t;
        double len = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int k = 0; k < 3; k++)
            s.xyz[3 * v + k] = p[k] / len;
    }
    s.nv = 12;
    memcpy(s.faces, base_faces, sizeof base_faces);
    s.nf = 20;
    for (int l = 0; l < levels; l++) {
        size_t nf = 0;
        for (size_t f = 0; f < s.nf; f++) {
            geob_id a = s.faces[3 * f], b = s.faces[3 * f + 1], c = s.faces[3 * f + 2];
            geob_id ab = sphere_midpoint(&s, a, b), bc = sphere_midpoint(&s, b, c),
                    ca = sphere_midpoint(&s, c, a);
            geob_id quads[4][3] = {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}};
            memcpy(next + 3 * nf, quads, sizeof quads);
            nf += 4;
        }
        memcpy(s.faces, next, 3 * nf * sizeof *next);
        s.nf = nf;
    }
    for (size_t k = 0; k < 3 * s.nv; k++)
        s.xyz[k] *= radius;
    mesh = make_mesh(s.nv, s.xyz, s.nf, s.faces);
done:
    free(s.xyz);
    free(s.faces);
    free(s.keys);
    free(s.mids);
    free(next);
    return mesh;
}

geob_mesh *shape_cylinder(size_t n_around, size_t n_along, double radius, double height)
{
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, n_around * n_along, 2 * n_around * (n_along - 1)))
        return NULL;
    for (size_t j = 0; j < n_along; j++)
        for (size_t i = 0; i < n_around; i++) {
            double theta = 2 * SHAPE_PI * (double)i / (double)n_around;
            double *p = arrays.xyz + 3 * (j * n_around + i);
            p[0] = radius * cos(theta);
            p[1] = radius * sin(theta);
            p[2] = height * (double)j / (double)(n_along - 1);
        }
    geob_id *f = arrays.faces;
    for (size_t j = 0; j + 1 < n_along; j++)
        for (size_t i = 0; i < n_around; i++) {
            geob_id a = (geob_id)(j * n_around + i);
            geob_id b = (geob_id)(j * n_around + (i + 1) % n_around);
            f = add_quad(f, a, b, b + (geob_id)n_around, a + (geob_id)n_around, (int)((i + j) & 1));
        }
    return arrays_to_mesh(&arrays, NULL);
}

geob_mesh *shape_holed_plane(size_t n, double half, double hole)
{
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, (n + 1) * (n + 1), 2 * n * n))
        return NULL;
    double h = 2 * half / (double)n;
    for (size_t j = 0; j <= n; j++)
        for (size_t i = 0; i <= n; i++) {
            double *p = arrays.xyz + 3 * (j * (n + 1) + i);
            p[0] = -half + (double)i * h;
            p[1] = -half + (double)j * h;
            p[2] = 0;
        }
    geob_id *f = arrays.faces;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double cx = -half + ((double)i + 0.5) * h, cy = -half + ((double)j + 0.5) * h;
            if (fabs(cx) < hole && fabs(cy) < hole)
                continue;
            geob_id a = (geob_id)(j * (n + 1) + i);
            f = add_quad(f, a, a + 1, a + 2 + (geob_id)n, a + 1 + (geob_id)n, (int)((i + j) & 1));
        }
    /* vertices strictly inside the hole stay, unreferenced: ids remain a grid */
    arrays.nf = (size_t)(f - arrays.faces) / 3;
    return arrays_to_mesh(&arrays, NULL);
}

geob_mesh *shape_punch(const geob_mesh *mesh, const uint8_t *inside, int *nonmanifold)
{
    size_t nf = geob_mesh_n_faces(mesh), kept = 0;
    const geob_id *faces = geob_mesh_faces(mesh);
    geob_id *out = malloc((3 * nf + 1) * sizeof *out);
    if (!out)
        return NULL;
    for (size_t f = 0; f < nf; f++) {
        const geob_id *t = faces + 3 * f;
        if (!(inside[t[0]] && inside[t[1]] && inside[t[2]]))
            memcpy(out + 3 * kept++, t, 3 * sizeof *t);
    }
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    geob_mesh *punched = NULL;
    size_t nv = geob_mesh_n_verts(mesh);
    const double *xyz = geob_mesh_coords(mesh);
    int bow_tie = geob_mesh_create(nv, xyz, kept, out, &o, &punched) == GEOB_EMESH;
    if (bow_tie) {
        o.allow_nonmanifold = 1;
        geob_mesh_create(nv, xyz, kept, out, &o, &punched);
    }
    if (nonmanifold)
        *nonmanifold = bow_tie && punched;
    free(out);
    return punched;
}

/* ---- the square obstacle -------------------------------------------------------------- */

/* Whether segment p-q passes through the open square (-hole, hole)^2. */
static int crosses_square(const double *p, const double *q, double hole)
{
    double t0 = 0, t1 = 1, d[2] = {q[0] - p[0], q[1] - p[1]};
    for (int k = 0; k < 2; k++) {
        if (fabs(d[k]) < 1e-15) {
            if (p[k] <= -hole || p[k] >= hole)
                return 0;
            continue;
        }
        double a = (-hole - p[k]) / d[k], b = (hole - p[k]) / d[k];
        if (a > b) {
            double t = a;
            a = b;
            b = t;
        }
        t0 = fmax(t0, a);
        t1 = fmin(t1, b);
    }
    if (t1 - t0 < 1e-12)
        return 0;
    double tm = 0.5 * (t0 + t1);
    double m[2] = {p[0] + tm * d[0], p[1] + tm * d[1]};
    double eps = 1e-9 * hole;
    return fabs(m[0]) < hole - eps && fabs(m[1]) < hole - eps;
}

/* Shortest path p -> q through the visibility graph of {p, q, corners}: returns the
 * length and the node sequence (0 = p, 1 = q, 2..5 = corners). */
static double square_path(const double *p, const double *q, double hole, int *path, int *n_path)
{
    double node[6][2] = {{p[0], p[1]},  {q[0], q[1]}, {-hole, -hole},
                         {hole, -hole}, {hole, hole}, {-hole, hole}};
    double dist[6], w[6][6];
    int prev[6], done[6] = {0};
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++)
            w[a][b] = crosses_square(node[a], node[b], hole)
                          ? INFINITY
                          : hypot(node[a][0] - node[b][0], node[a][1] - node[b][1]);
    for (int a = 0; a < 6; a++) {
        dist[a] = INFINITY;
        prev[a] = -1;
    }
    dist[0] = 0;
    for (int it = 0; it < 6; it++) {
        int u = -1;
        for (int a = 0; a < 6; a++)
            if (!done[a] && (u < 0 || dist[a] < dist[u]))
                u = a;
        done[u] = 1;
        for (int a = 0; a < 6; a++)
            if (dist[u] + w[u][a] < dist[a]) {
                dist[a] = dist[u] + w[u][a];
                prev[a] = u;
            }
    }
    int rev[6], n = 0;
    for (int a = 1; a >= 0 && n < 6; a = prev[a])
        rev[n++] = a;
    for (int k = 0; k < n; k++)
        path[k] = rev[n - 1 - k];
    *n_path = n;
    return dist[1];
}

double square_hole_distance(const double *p, const double *q, double hole)
{
    int path[6], n;
    return square_path(p, q, hole, path, &n);
}

int square_hole_path_hugs(const double *p, const double *q, double hole, double min_run)
{
    int path[6], n;
    square_path(p, q, hole, path, &n);
    double node[6][2] = {{p[0], p[1]},  {q[0], q[1]}, {-hole, -hole},
                         {hole, -hole}, {hole, hole}, {-hole, hole}};
    double eps = 1e-9 * hole;
    for (int k = 0; k + 1 < n; k++) {
        const double *a = node[path[k]], *b = node[path[k + 1]];
        double run = hypot(a[0] - b[0], a[1] - b[1]);
        if (run < min_run)
            continue;
        /* on the boundary: both ends on one side's line, within the square */
        for (int axis = 0; axis < 2; axis++)
            for (int sign = -1; sign <= 1; sign += 2)
                if (fabs(a[axis] - sign * hole) < eps && fabs(b[axis] - sign * hole) < eps &&
                    fabs(a[1 - axis]) <= hole + eps && fabs(b[1 - axis]) <= hole + eps)
                    return 1;
    }
    return 0;
}

geob_mesh *shape_subdivide(const geob_mesh *mesh, const geob_mesh_options *options)
{
    size_t nv = mesh->n_verts, ne = mesh->n_edges, nf = mesh->n_faces;
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, nv + ne, 4 * nf))
        return NULL;
    double *xyz = arrays.xyz;
    memcpy(xyz, mesh->xyz, 3 * nv * sizeof *xyz);
    for (size_t e = 0; e < ne; e++) {
        const double *p = mesh->xyz + 3 * mesh->edge_verts[2 * e];
        const double *q = mesh->xyz + 3 * mesh->edge_verts[2 * e + 1];
        for (int k = 0; k < 3; k++)
            xyz[3 * (nv + e) + (size_t)k] = 0.5 * (p[k] + q[k]);
    }
    for (size_t f = 0; f < nf; f++) {
        const geob_id *t = mesh->faces + 3 * f;
        geob_id m[3]; /* midpoint of the edge from corner k to corner k + 1 */
        for (int k = 0; k < 3; k++)
            m[k] = (geob_id)(nv + mesh->face_edges[3 * f + (size_t)k]);
        geob_id quad[12] = {t[0], m[0], m[2], t[1], m[1], m[0], t[2], m[2], m[1], m[0], m[1], m[2]};
        memcpy(arrays.faces + 12 * f, quad, sizeof quad);
    }
    return arrays_to_mesh(&arrays, options);
}

geob_mesh *shape_with_triangle(const geob_mesh *mesh, const double corners[9])
{
    size_t nv = geob_mesh_n_verts(mesh), nf = geob_mesh_n_faces(mesh);
    shape_arrays arrays;
    if (!arrays_alloc(&arrays, nv + 3, nf + 1))
        return NULL;
    double *xyz = arrays.xyz;
    geob_id *faces = arrays.faces;
    memcpy(xyz, geob_mesh_coords(mesh), 3 * nv * sizeof *xyz);
    memcpy(xyz + 3 * nv, corners, 9 * sizeof *xyz);
    memcpy(faces, geob_mesh_faces(mesh), 3 * nf * sizeof *faces);
    for (size_t c = 0; c < 3; c++)
        faces[3 * nf + c] = (geob_id)(nv + c);
    return arrays_to_mesh(&arrays, NULL);
}

geob_mesh *shape_nonfinite_triangle(void)
{
    const double xyz[] = {0, 0, 0, 1, 0, 0, 0, NAN, 0};
    const geob_id tri[] = {0, 1, 2};
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.keep_invalid = 1;
    geob_mesh *mesh = NULL;
    geob_mesh_create(3, xyz, 1, tri, &o, &mesh);
    return mesh;
}
