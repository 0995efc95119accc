/*
 * Mesh topology and checks: edges, rims, rim loops, components, and every problem kind
 * (provoked on purpose, with the message checked for the element it names); what
 * keep_invalid and allow_nonmanifold change; allocation failures; the scan that ships
 * in examples/data; and the topology of the real meshes of ../shared when present.
 */
#include "check.h"
#include "shapes.h"

#include "core/core.h"
#include "mesh/mesh.h"

#include <stdlib.h>

static geob_mesh *make(size_t nv, const double *xyz, size_t nf, const geob_id *faces, int keep,
                       int allow_nm, geob_status *st_out)
{
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.keep_invalid = keep;
    o.allow_nonmanifold = allow_nm;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_create(nv, xyz, nf, faces, &o, &mesh);
    if (st_out)
        *st_out = st;
    return mesh;
}

/* Whether some recorded problem of `kind` has a message containing `needle`. */
static int has_problem(const geob_mesh *mesh, geob_problem_kind kind, const char *needle)
{
    for (size_t i = 0; i < geob_mesh_n_problems(mesh); i++) {
        geob_problem p;
        geob_mesh_problem(mesh, i, &p);
        if (p.kind == kind && strstr(p.message, needle))
            return 1;
    }
    return 0;
}

static void test_grid_topology(void)
{
    printf("-- a 5 x 4 grid: counts, rim, components\n");
    geob_mesh *grid = shape_grid(5, 4, 2.0, 1.5, 0.0, 1, 1);
    /* V = 20, F = 2 * 4 * 3 = 24, E = V + F - 1 (disc: chi = 1) = 43, rim = 2 (4 + 3) = 14 */
    CHECK(geob_mesh_n_verts(grid) == 20 && geob_mesh_n_faces(grid) == 24 &&
              geob_mesh_n_edges(grid) == 43,
          "V %zu F %zu E %zu (want 20 24 43)", geob_mesh_n_verts(grid), geob_mesh_n_faces(grid),
          geob_mesh_n_edges(grid));
    CHECK(geob_mesh_n_rim_edges(grid) == 14 && geob_mesh_n_rim_loops(grid) == 1,
          "rim edges %zu (want 14) in %zu loop(s) (want 1)", geob_mesh_n_rim_edges(grid),
          geob_mesh_n_rim_loops(grid));
    geob_rim_loop loop;
    CHECK_STATUS(geob_mesh_rim_loop(grid, 0, &loop), GEOB_OK, NULL);
    CHECK(loop.closed && loop.n_verts == 14 && loop.n_edges == 14,
          "the loop is closed with 14 vertices and 14 edges");
    CHECK_NEAR(loop.length, 2 * (2.0 + 1.5), 1e-12, "rim loop length = perimeter 7");
    CHECK_STATUS(geob_mesh_rim_loop(grid, 1, &loop), GEOB_EINVAL, "rim loop 1 of 1");
    CHECK(geob_mesh_n_components(grid) == 1 && geob_mesh_component(grid, 19) == 0 &&
              geob_mesh_component(grid, 20) == GEOB_NONE,
          "one component; vertex 20 has none");
    /* 16 horizontal and 15 vertical edges of length 0.5, 12 diagonals of sqrt(0.5) */
    double want = (31 * 0.5 + 12 * sqrt(0.5)) / 43;
    CHECK_NEAR(geob_mesh_mean_edge_length(grid), want, 1e-12, "mean edge length");
    CHECK(geob_mesh_n_problems(grid) == 0 && geob_mesh_n_errors(grid) == 0, "no problems");
    geob_mesh_free(grid);

    printf("-- closed and holed surfaces\n");
    geob_mesh *sphere = shape_icosphere(2, 1.0);
    size_t v = geob_mesh_n_verts(sphere), e = geob_mesh_n_edges(sphere),
           f = geob_mesh_n_faces(sphere);
    CHECK(v - e + f == 2 && geob_mesh_n_rim_edges(sphere) == 0 &&
              geob_mesh_n_rim_loops(sphere) == 0,
          "icosphere: V - E + F = %zu - %zu + %zu = 2, no rim", v, e, f);
    geob_mesh_free(sphere);
    geob_mesh *cyl = shape_cylinder(12, 5, 1.0, 2.0);
    CHECK(geob_mesh_n_rim_loops(cyl) == 2 && geob_mesh_n_rim_edges(cyl) == 24,
          "open cylinder: 2 rim loops of 12 edges (%zu loops, %zu rim edges)",
          geob_mesh_n_rim_loops(cyl), geob_mesh_n_rim_edges(cyl));
    geob_mesh_free(cyl);
    geob_mesh *holed = shape_holed_plane(8, 2.0, 0.5);
    /* 8 x 8 cells of 0.5, the hole is the 2 x 2 cells in the middle: outer rim 32 edges,
     * inner rim 8; the vertex in the hole's middle is unreferenced */
    CHECK(geob_mesh_n_rim_loops(holed) == 2 && geob_mesh_n_rim_edges(holed) == 40,
          "holed plane: 2 rim loops, 40 rim edges (%zu, %zu)", geob_mesh_n_rim_loops(holed),
          geob_mesh_n_rim_edges(holed));
    CHECK(geob_mesh_problem_count(holed, GEOB_PROBLEM_UNREFERENCED_VERTEX) == 1 &&
              has_problem(holed, GEOB_PROBLEM_UNREFERENCED_VERTEX, "vertex 40 is used by no face"),
          "the vertex in the hole is reported unreferenced (a warning)");
    CHECK(geob_mesh_n_components(holed) == 2, "components: the plane and the lone vertex (%zu)",
          geob_mesh_n_components(holed));
    geob_mesh_free(holed);
}

static void test_errors(void)
{
    printf("-- errors: refused, or kept for inspection\n");
    const double xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1};
    geob_status st;

    const geob_id out_of_range[] = {0, 1, 2, 0, 2, 7};
    geob_mesh *m = make(5, xyz, 2, out_of_range, 0, 0, &st);
    CHECK(m == NULL && st == GEOB_EPARSE && strstr(geob_errmsg(), "face 1 uses vertex 7 of 5"),
          "index out of range: %s", geob_errmsg());
    m = make(5, xyz, 2, out_of_range, 1, 0, &st);
    CHECK(m && geob_mesh_n_faces(m) == 1 && geob_mesh_n_errors(m) == 1 &&
              has_problem(m, GEOB_PROBLEM_INDEX_RANGE, "face 1 uses vertex 7"),
          "kept: the bad face left out, the error listed");
    geob_mesh_free(m);

    const geob_id repeated[] = {0, 1, 2, 3, 3, 0};
    m = make(5, xyz, 2, repeated, 0, 0, &st);
    CHECK(!m && st == GEOB_EPARSE && strstr(geob_errmsg(), "face 1 uses vertex 3 twice"),
          "repeated vertex: %s", geob_errmsg());

    double bad_xyz[15];
    memcpy(bad_xyz, xyz, sizeof bad_xyz);
    bad_xyz[7] = INFINITY;
    const geob_id two[] = {0, 1, 2, 0, 2, 3};
    m = make(5, bad_xyz, 2, two, 0, 0, &st);
    CHECK(!m && st == GEOB_EPARSE && strstr(geob_errmsg(), "vertex 2 has a non-finite coordinate"),
          "non-finite coordinate: %s", geob_errmsg());
    /* finite but too large: squared cross products would overflow (an inf lower bound
     * for a finite geodesic); at the limit itself still fine */
    bad_xyz[7] = -2 * GEOB_COORD_LIMIT;
    m = make(5, bad_xyz, 2, two, 0, 0, &st);
    CHECK(!m && st == GEOB_EPARSE &&
              strstr(geob_errmsg(), "vertex 2 has a coordinate beyond 1e+75"),
          "coordinate past GEOB_COORD_LIMIT: %s", geob_errmsg());
    for (int k = 0; k < 15; k++)
        bad_xyz[k] = xyz[k] * GEOB_COORD_LIMIT / 4;
    m = make(5, bad_xyz, 2, two, 0, 0, &st);
    CHECK(m && isfinite(geob_mesh_mean_edge_length(m)) && geob_mesh_mean_edge_length(m) > 0 &&
              geob_mesh_problem_count(m, GEOB_PROBLEM_DEGENERATE_FACE) == 0,
          "coordinates up to a quarter of the limit: accepted, lengths finite, no face "
          "degenerate (mean edge %g)",
          geob_mesh_mean_edge_length(m));
    geob_mesh_free(m);

    /* three faces on the edge 0-2: non-manifold */
    const geob_id fin[] = {0, 1, 2, 0, 2, 3, 0, 2, 4};
    m = make(5, xyz, 3, fin, 0, 0, &st);
    CHECK(!m && st == GEOB_EMESH &&
              strstr(geob_errmsg(), "edge 0-2 has 3 faces (face 0, face 1, face 2)"),
          "non-manifold edge: %s", geob_errmsg());
    m = make(5, xyz, 3, fin, 0, 1, &st);
    CHECK(m && geob_mesh_n_errors(m) == 0 && geob_mesh_n_nonmanifold_edges(m) == 1 &&
              has_problem(m, GEOB_PROBLEM_NONMANIFOLD_EDGE, "edge 0-2 has 3 faces"),
          "allow_nonmanifold: a warning, and fast marching runs");
    if (m) {
        /* every face of each edge, increasing: the fin edge's three, the others' one */
        bool all_found = true;
        for (size_t e = 0; e < m->n_edges; e++) {
            size_t count, seen = 0;
            const geob_id *faces = mesh_edge_all_faces(m, (geob_id)e, &count);
            for (size_t f = 0; f < m->n_faces; f++)
                for (int c = 0; c < 3; c++)
                    seen += m->face_edges[3 * f + c] == e;
            for (size_t i = 0; i + 1 < count; i++)
                all_found = all_found && faces[i] < faces[i + 1];
            for (size_t i = 0; i < count; i++)
                all_found =
                    all_found &&
                    mesh_slot_of(m->face_edges + 3 * (size_t)faces[i], (geob_id)e) < 3 &&
                    m->face_edges[3 * (size_t)faces[i] +
                                  mesh_slot_of(m->face_edges + 3 * (size_t)faces[i], (geob_id)e)] ==
                        e;
            all_found = all_found && count == seen;
        }
        size_t count;
        const geob_id *fin_faces = mesh_edge_all_faces(m, m->fin_edge[0], &count);
        CHECK(all_found && m->n_fin_edges == 1 && count == 3 && fin_faces[0] == 0 &&
                  fin_faces[1] == 1 && fin_faces[2] == 2,
              "every edge's faces, all of them and increasing: the fin edge's 0, 1, 2");
    }
    geob_fmm_workspace *ws = NULL;
    double dist[5];
    geob_fmm_workspace_create(m, &ws);
    CHECK_STATUS(geob_fmm_distance(m, 1, NULL, ws, dist, NULL, NULL), GEOB_OK, NULL);
    /* face 0-2-4 unfolded about edge 0-2 into the plane of 0-1-2: 1 and 4 project onto
     * the same point of the edge, at 1/sqrt(2) and 1 from it */
    CHECK_NEAR(dist[4], 1.0 + sqrt(0.5), 1e-12, "across the non-manifold edge, d(1, 4)");
    geob_fmm_workspace_free(ws);
    geob_mesh_free(m);

    /* a bow-tie: two triangles sharing only vertex 0 */
    const double bow_xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0};
    const geob_id bow[] = {0, 1, 2, 0, 3, 4};
    m = make(5, bow_xyz, 2, bow, 0, 0, &st);
    CHECK(!m && st == GEOB_EMESH &&
              strstr(geob_errmsg(), "vertex 0 is non-manifold: its 2 faces form 2 separate fans"),
          "non-manifold vertex: %s", geob_errmsg());
    m = make(5, bow_xyz, 2, bow, 1, 0, &st);
    CHECK(m && geob_mesh_n_rim_loops(m) == 2,
          "kept: the two loops through the bow-tie stay "
          "apart (%zu loops)",
          m ? geob_mesh_n_rim_loops(m) : 0);
    geob_fmm_workspace_create(m, &ws);
    CHECK_STATUS(geob_fmm_distance(m, 1, NULL, ws, dist, NULL, NULL), GEOB_EMESH,
                 "vertex 0 is non-manifold");
    geob_fmm_workspace_free(ws);
    geob_mesh_free(m);

    printf("-- warnings: reported, nothing refused\n");
    /* vertex 4 duplicates vertex 1; face 1 has zero area (1, 2, 5 on a line: a cap),
     * and so has face 3 (1 and 4 at one place: a needle); face 2 runs the other way;
     * vertex 7 is used by no face */
    const double w_xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 0, 1, 2, 0, 3, 3, 0, 9, 9, 9};
    const geob_id w_faces[] = {0, 1, 2, 1, 2, 5, 0, 3, 2, 1, 0, 4};
    m = make(8, w_xyz, 4, w_faces, 0, 0, &st);
    CHECK(m && geob_mesh_n_errors(m) == 0, "a mesh with warnings only is accepted (%s)",
          m ? "" : geob_errmsg());
    if (m) {
        CHECK(has_problem(m, GEOB_PROBLEM_DUPLICATE_VERTEX,
                          "vertex 4 has the coordinates of vertex 1"),
              "duplicate vertex reported");
        CHECK(has_problem(m, GEOB_PROBLEM_DEGENERATE_FACE,
                          "face 1 (1 2 5) has zero area: a cap: "
                          "vertex 2 lies on the edge 5-1"),
              "degenerate face reported, a cap named with the vertex on the edge");
        CHECK(has_problem(m, GEOB_PROBLEM_DEGENERATE_FACE,
                          "face 3 (1 0 4) has zero area: a "
                          "needle: vertices 1 and 4 coincide"),
              "a needle named with its two vertices");
        CHECK(has_problem(m, GEOB_PROBLEM_UNREFERENCED_VERTEX, "vertex 7 is used by no face"),
              "unreferenced vertex reported");
        CHECK(has_problem(m, GEOB_PROBLEM_ORIENTATION,
                          "face 0 and face 2 run along their shared edge 0-2"),
              "inconsistent orientation reported");
        geob_problem p;
        CHECK_STATUS(geob_mesh_problem(m, 99, &p), GEOB_EINVAL, "problem 99");
    }
    geob_mesh_free(m);

    printf("-- bad arguments\n");
    geob_mesh *none = NULL;
    CHECK_STATUS(geob_mesh_create(3, NULL, 1, two, NULL, &none), GEOB_EINVAL, "xyz is NULL");
    CHECK_STATUS(geob_mesh_create(3, xyz, 1, NULL, NULL, &none), GEOB_EINVAL, "faces is NULL");
    /* the counts are refused before the arrays are read: these point at one face */
    CHECK_STATUS(geob_mesh_create(3, xyz, GEOB_MAX_FACES + 1, two, NULL, &none), GEOB_EINVAL,
                 "at most 715827882 faces");
    CHECK_STATUS(geob_mesh_create(GEOB_NONE, xyz, 1, two, NULL, &none), GEOB_EINVAL,
                 "fewer than 4294967295 vertices");
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.format = (geob_mesh_format)9;
    CHECK_STATUS(geob_mesh_create(3, xyz, 1, two, &o, &none), GEOB_EINVAL, "format = 9");
    o.struct_size = sizeof o + 8;
    CHECK_STATUS(geob_mesh_create(3, xyz, 1, two, &o, &none), GEOB_EINVAL,
                 "newer than the library");
    CHECK(none == NULL, "the output stays NULL on failure");
    geob_mesh_free(NULL);
}

static void test_alloc_failures(void)
{
    printf("-- allocation failures\n");
    geob_mesh *grid = shape_holed_plane(8, 2.0, 0.5);
    const double *x = geob_mesh_coords(grid);
    geob_mesh *copy = NULL;
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    CHECK_ALLOC_FAILURES("mesh_create with a problem to record", 400, 10, copy = NULL,
                         geob_mesh_create(geob_mesh_n_verts(grid), x, geob_mesh_n_faces(grid),
                                          geob_mesh_faces(grid), &o, &copy),
                         copy == NULL, geob_mesh_free(copy));
    geob_mesh_free(grid);
}

/* Whether n elements of two arrays (either may be NULL only with the other) agree. */
#define SAME(a, b, n) \
    (((a) == NULL && (b) == NULL) || ((a) && (b) && memcmp((a), (b), (n) * sizeof *(a)) == 0))

/* mesh_copy() gives every array the rebuild of the same vertices and faces gives (the
 * problems aside: a copy keeps the original's, with their places in the file), and
 * fails cleanly. */
static void test_copy(void)
{
    printf("-- copy\n");
    /* a holed plane beside a lone triangle: rim loops, components (the hole's unused
     * vertices are each one) */
    geob_mesh *plane = shape_holed_plane(10, 2.0, 0.8);
    const double lone[9] = {5, 0, 0, 7, 0, 0, 6, 0.2, 0};
    geob_mesh *m = shape_with_triangle(plane, lone), *copy = NULL;
    geob_mesh *rebuilt = shape_with_triangle(plane, lone);
    CHECK_STATUS(m ? mesh_copy(m, &copy) : GEOB_ENOMEM, GEOB_OK, NULL);
    if (!m || !copy || !rebuilt)
        return;
    /* the stencils wait for the first march; the copy builds its own */
    CHECK(!atomic_load(&m->stencils_built) && !atomic_load(&copy->stencils_built) &&
              m->stencils.trigger_start == NULL,
          "a mesh read or copied has no stencils until a march needs them");
    CHECK_STATUS(mesh_stencils_ready(copy), GEOB_OK, NULL);
    CHECK_STATUS(mesh_stencils_ready(rebuilt), GEOB_OK, NULL);
    CHECK(atomic_load(&copy->stencils_built) && copy->stencils.trigger_start != NULL,
          "built on first use");
    const geob_mesh *a = copy, *b = rebuilt;
    size_t n = a->n_verts, e = a->n_edges, f = a->n_faces, l = a->n_rim_loops;
    const mesh_stencils *sa = &a->stencils, *sb = &b->stencils;
    size_t filings = sb->trigger_start[n];
    bool same =
        n == b->n_verts && e == b->n_edges && f == b->n_faces && l == b->n_rim_loops &&
        a->n_components == b->n_components && a->n_components >= 2 && l >= 2 &&
        SAME(a->xyz, b->xyz, 3 * n) && SAME(a->faces, b->faces, 3 * f) &&
        SAME(a->edge_verts, b->edge_verts, 2 * e) && SAME(a->edge_faces, b->edge_faces, 2 * e) &&
        SAME(a->edge_n_faces, b->edge_n_faces, e) && SAME(a->face_edges, b->face_edges, 3 * f) &&
        SAME(a->vert_face_start, b->vert_face_start, n + 1) &&
        SAME(a->vert_face, b->vert_face, b->vert_face_start[n]) &&
        a->n_fin_edges == b->n_fin_edges && SAME(a->fin_edge, b->fin_edge, b->n_fin_edges) &&
        SAME(a->fin_face_start, b->fin_face_start, b->n_fin_edges + 1) &&
        SAME(a->fin_face, b->fin_face, b->fin_face_start[b->n_fin_edges]) &&
        SAME(a->nbr_start, b->nbr_start, n + 1) && SAME(a->nbr, b->nbr, b->nbr_start[n]) &&
        SAME(a->is_rim_vertex, b->is_rim_vertex, n) && SAME(a->can_bend, b->can_bend, n) &&
        SAME(a->loop_start, b->loop_start, l + 1) &&
        SAME(a->loop_verts, b->loop_verts, b->loop_start[l]) &&
        SAME(a->loop_length, b->loop_length, l) && SAME(a->loop_closed, b->loop_closed, l) &&
        SAME(a->component, b->component, n) && a->n_rim_edges == b->n_rim_edges &&
        a->mean_edge_length == b->mean_edge_length && a->bbox_diagonal == b->bbox_diagonal &&
        sa->n_stencils == sb->n_stencils && SAME(sa->order, sb->order, n) &&
        SAME(sa->rank, sb->rank, n) && SAME(sa->nbr_start, sb->nbr_start, n + 1) &&
        SAME(sa->nbr, sb->nbr, sb->nbr_start[n]) && SAME(sa->can_bend, sb->can_bend, n) &&
        SAME(sa->trigger_start, sb->trigger_start, n + 1) &&
        SAME(sa->trigger, sb->trigger, filings) &&
        SAME(sa->trigger_flags, sb->trigger_flags, filings) &&
        SAME(sa->chart, sb->chart, filings) && strcmp(a->name, b->name) == 0;
    CHECK(same,
          "every array as the rebuild gives it (%zu vertices, %zu edges, %zu rim loops, "
          "%zu components, %zu filings)",
          n, e, l, a->n_components, filings);
    geob_mesh_free(copy);

    copy = NULL;
    /* a mesh with a problem recorded (vertex 3 unused) keeps it */
    const char *ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n";
    geob_mesh *warned = NULL;
    geob_mesh_read_buffer(ply, strlen(ply), "warned.ply", NULL, &warned);
    size_t n_problems = warned ? geob_mesh_n_problems(warned) : 0;
    geob_problem first = {0}, kept = {0};
    if (warned)
        geob_mesh_problem(warned, 0, &first);
    CHECK_STATUS(warned ? mesh_copy(warned, &copy) : GEOB_ENOMEM, GEOB_OK, NULL);
    if (copy)
        geob_mesh_problem(copy, 0, &kept);
    CHECK(n_problems > 0 && copy && geob_mesh_n_problems(copy) == n_problems && first.message &&
              kept.message && strcmp(first.message, kept.message) == 0,
          "the problems kept: %zu, the first \"%s\"", n_problems,
          first.message ? first.message : "");
    geob_mesh_free(copy);

    CHECK_ALLOC_FAILURES("mesh_copy, nothing leaked", 100, 20, copy = NULL,
                         mesh_copy(warned ? warned : m, &copy), copy == NULL, geob_mesh_free(copy));
    geob_mesh_free(warned);
    geob_mesh_free(m);
    geob_mesh_free(rebuilt);
    geob_mesh_free(plane);
}

/* A soup of separate triangles has 3F edges, twice what a surface has: the edge arrays
 * grow past their first room (3F/2 and some), and each triangle is a rim loop. */
static void test_triangle_soup(void)
{
    printf("-- a soup of separate triangles\n");
    enum { N = 500 };
    double *xyz = malloc(9 * N * sizeof *xyz);
    geob_id *faces = malloc(3 * N * sizeof *faces);
    for (size_t f = 0; f < N; f++) {
        const double corner[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        for (int k = 0; k < 9; k++)
            xyz[9 * f + k] = corner[k] + (k % 3 == 2 ? (double)f : 0.0);
        for (int k = 0; k < 3; k++)
            faces[3 * f + k] = (geob_id)(3 * f + k);
    }
    geob_mesh *m = NULL;
    CHECK_STATUS(geob_mesh_create(3 * N, xyz, N, faces, NULL, &m), GEOB_OK, NULL);
    CHECK(m && geob_mesh_n_edges(m) == 3 * N && geob_mesh_n_rim_loops(m) == N &&
              geob_mesh_n_components(m) == N,
          "%d triangles: %zu edges (want %d), %zu rim loops, %zu components", N,
          m ? geob_mesh_n_edges(m) : 0, 3 * N, m ? geob_mesh_n_rim_loops(m) : 0,
          m ? geob_mesh_n_components(m) : 0);
    geob_mesh_free(m);
    free(xyz);
    free(faces);
}

/* The scan that ships with geobound. */
static void test_demosthenes(void)
{
    printf("-- the shipped scan\n");
    const char *dir = getenv("GEOB_EXAMPLE_DATA");
    char path[2048];
    snprintf(path, sizeof path, "%s/demosthenes_photoscan_lowres.ply", dir ? dir : "examples/data");
    geob_mesh *mesh = NULL;
    CHECK_STATUS(geob_mesh_read(path, NULL, &mesh), GEOB_OK, NULL);
    if (!mesh)
        return;
    CHECK(geob_mesh_n_verts(mesh) == 8394 && geob_mesh_n_faces(mesh) == 16719 &&
              geob_mesh_n_rim_edges(mesh) == 67 && geob_mesh_n_rim_loops(mesh) == 1 &&
              geob_mesh_n_components(mesh) == 1,
          "demosthenes: 8394 vertices, 16719 faces, one rim loop of 67 edges, one component");
    geob_rim_loop loop;
    geob_mesh_rim_loop(mesh, 0, &loop);
    CHECK(loop.closed && loop.n_edges == 67, "its loop is closed, 67 edges, length %.4f",
          loop.length);
    geob_mesh_free(mesh);
}

/* MANIFEST.md of the shared meshes: edges with one face, boundary loops, non-manifold
 * edges and vertices, components. */
static void test_shared_meshes(void)
{
    printf("-- shared real meshes\n");
    const struct {
        const char *file;
        size_t rim_edges, nm_edges, nm_verts, components;
    } want[] = {
        {"bunny_npm.ply", 0, 0, 0, 1},
        {"stanford_bunny_zipper_res3.ply", 125, 103, 4, 1},
        {"stanford_bunny_zipper.ply", 223, 0, 0, 1},
        {"stanford_bun000_rangescan.ply", 2898, 0, 51, 32},
        {"demosthenes_photoscan_lowres.ply", 67, 0, 0, 1},
        {"fertility.ply", 0, 0, 0, 1},
        {"igea.ply", 0, 0, 0, 1},
    };
    for (size_t k = 0; k < sizeof want / sizeof *want; k++) {
        char path[2048];
        if (!check_shared_mesh(want[k].file, path, sizeof path))
            continue;
        geob_mesh_options o;
        geob_mesh_options_init(&o);
        o.allow_nonmanifold = 1;
        geob_mesh *mesh = NULL;
        geob_status st = geob_mesh_read(path, &o, &mesh);
        CHECK(st == GEOB_OK && geob_mesh_n_rim_edges(mesh) == want[k].rim_edges &&
                  geob_mesh_n_nonmanifold_edges(mesh) == want[k].nm_edges &&
                  geob_mesh_n_nonmanifold_vertices(mesh) == want[k].nm_verts &&
                  geob_mesh_n_components(mesh) == want[k].components,
              "%s: rim edges %zu, non-manifold edges %zu and vertices %zu, components %zu "
              "(MANIFEST: %zu, %zu, %zu, %zu)",
              want[k].file, mesh ? geob_mesh_n_rim_edges(mesh) : 0,
              mesh ? geob_mesh_n_nonmanifold_edges(mesh) : 0,
              mesh ? geob_mesh_n_nonmanifold_vertices(mesh) : 0,
              mesh ? geob_mesh_n_components(mesh) : 0, want[k].rim_edges, want[k].nm_edges,
              want[k].nm_verts, want[k].components);
        geob_mesh_free(mesh);
    }
}

int main(void)
{
    test_grid_topology();
    test_errors();
    test_alloc_failures();
    test_copy();
    test_triangle_soup();
    test_demosthenes();
    test_shared_meshes();
    return check_report("test_mesh");
}
