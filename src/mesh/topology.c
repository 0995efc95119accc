/*
 * Topology of a triangle mesh: edges, the faces of each vertex and of each edge,
 * one-rings, rim (boundary) edges and rim loops, connected components, and the
 * topology problems (non-manifold edges and vertices, unreferenced vertices, faces of
 * opposite orientation).
 *
 * Edges are found per vertex from its incident faces (no global sort), so they come
 * out ordered by (lower id, higher id). A vertex is non-manifold when its faces,
 * joined through the edges they share at that vertex, fall into more than one fan.
 * Cost: O(V + F) time and memory, with small per-vertex sorts.
 */
#include "mesh/mesh.h"
#include "core/vec3.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One face at a vertex u, seen from the edge (u, other) it contributes. */
typedef struct edge_use {
    geob_id other; /* the edge's other vertex */
    geob_id face;
    uint8_t edge_in_face; /* 0..2: edge k joins corners k and k+1 */
    uint8_t forward;      /* 1: the face runs u -> other */
} edge_use;

/* Union-find over small local index sets, with path halving. */
static uint32_t find_root(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static void join_sets(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b)
        parent[a < b ? b : a] = a < b ? a : b;
}

static int compare_edge_uses(const void *pa, const void *pb)
{
    const edge_use *a = pa, *b = pb;
    if (a->other != b->other)
        return a->other < b->other ? -1 : 1;
    return a->face < b->face ? -1 : a->face > b->face;
}

/* (edge id, face slot) pairs at one vertex, sorted so that slots sharing an edge meet. */
typedef struct slot_edge {
    geob_id edge;
    uint32_t slot;
} slot_edge;

static int compare_slot_edges(const void *pa, const void *pb)
{
    const slot_edge *a = pa, *b = pb;
    if (a->edge != b->edge)
        return a->edge < b->edge ? -1 : 1;
    return a->slot < b->slot ? -1 : a->slot > b->slot;
}

static void where_vertex(char *buf, size_t size, const mesh_locations *w, geob_id v)
{
    mesh_loc_format(buf, size, w->name, w->kind, w->vert_loc ? w->vert_loc[v] : 0);
}

static void where_face(char *buf, size_t size, const mesh_locations *w, geob_id f)
{
    mesh_loc_format(buf, size, w->name, w->kind, w->face_loc ? w->face_loc[f] : 0);
}

/* The faces of each slot (a vertex) that items (faces' corners) name, in increasing
 * face order: counted, summed, then filled. */
static void fill_incidence(const geob_id *item, size_t n_items, size_t n_slots, mesh_offset *start,
                           geob_id *face)
{
    for (size_t k = 0; k < 3 * n_items; k++)
        start[item[k] + 1]++;
    for (size_t s = 0; s < n_slots; s++)
        start[s + 1] += start[s];
    for (size_t k = 0; k < 3 * n_items; k++)
        face[start[item[k]]++] = (geob_id)(k / 3);
    for (size_t s = n_slots; s > 0; s--)
        start[s] = start[s - 1];
    start[0] = 0;
}

static geob_status build_vertex_faces(geob_mesh *mesh)
{
    size_t n = mesh->n_verts, nf = mesh->n_faces;
    if (!(mesh->vert_face_start = geob_calloc(n + 1, sizeof *mesh->vert_face_start)) ||
        !(mesh->vert_face = geob_alloc_array(3 * nf + 1, sizeof *mesh->vert_face)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the vertex-face incidences", mesh->name);
    fill_incidence(mesh->faces, nf, n, mesh->vert_face_start, mesh->vert_face);
    return GEOB_OK;
}

static size_t most_vertex_faces(const geob_mesh *mesh)
{
    size_t most = 0;
    for (size_t v = 0; v < mesh->n_verts; v++) {
        size_t deg = mesh->vert_face_start[v + 1] - mesh->vert_face_start[v];
        most = deg > most ? deg : most;
    }
    return most;
}

/* The fin edges (more than two faces) and all their faces, counted from face_edges;
 * any other edge's faces are its edge_faces already. */
static geob_status build_fin_faces(geob_mesh *mesh)
{
    size_t ne = mesh->n_edges, nf = mesh->n_faces, n_fins = 0;
    for (size_t e = 0; e < ne; e++)
        n_fins += mesh->edge_n_faces[e] == MESH_FIN;
    mesh->n_fin_edges = n_fins;
    if (!(mesh->fin_edge = geob_alloc_array(n_fins + 1, sizeof *mesh->fin_edge)) ||
        !(mesh->fin_face_start = geob_calloc(n_fins + 2, sizeof *mesh->fin_face_start)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the faces of %zu non-manifold edges",
                         mesh->name, n_fins);
    for (size_t e = 0, k = 0; e < ne; e++)
        if (mesh->edge_n_faces[e] == MESH_FIN)
            mesh->fin_edge[k++] = (geob_id)e;
    size_t *start = mesh->fin_face_start;
    for (size_t f = 0; f < nf && n_fins; f++)
        for (int c = 0; c < 3; c++) {
            geob_id e = mesh->face_edges[3 * f + c];
            if (mesh->edge_n_faces[e] == MESH_FIN)
                start[mesh_fin_index(mesh, e) + 2]++;
        }
    for (size_t k = 0; k < n_fins; k++)
        start[k + 2] += start[k + 1];
    /* start[k + 1] is where fin k's faces go while they are placed, then its end */
    if (!(mesh->fin_face = geob_alloc_array(start[n_fins + 1] + 1, sizeof *mesh->fin_face)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the faces of %zu non-manifold edges",
                         mesh->name, n_fins);
    for (size_t f = 0; f < nf && n_fins; f++) /* in face order: each edge's faces increasing */
        for (int c = 0; c < 3; c++) {
            geob_id e = mesh->face_edges[3 * f + c];
            if (mesh->edge_n_faces[e] == MESH_FIN)
                mesh->fin_face[start[mesh_fin_index(mesh, e) + 1]++] = (geob_id)f;
        }
    return GEOB_OK;
}

/* Room for cap edges in the per-edge arrays; false when one could not be had (those
 * resized are kept, so a failed shrink leaves larger blocks, which is harmless). */
static bool resize_edges(geob_mesh *mesh, size_t cap)
{
    cap = cap ? cap : 1;
    return geob_resize(&mesh->edge_verts, cap, 2 * sizeof *mesh->edge_verts) &&
           geob_resize(&mesh->edge_faces, cap, 2 * sizeof *mesh->edge_faces) &&
           geob_resize(&mesh->edge_n_faces, cap, sizeof *mesh->edge_n_faces);
}

/* Edges from the incidences, with their faces; face_edges; edge problems. */
static geob_status build_edges(geob_mesh *mesh, const mesh_locations *where, bool allow_nonmanifold)
{
    geob_status st = GEOB_OK;
    size_t n = mesh->n_verts, nf = mesh->n_faces, ne = 0;
    /* a surface has 3F/2 edges, and half a rim edge more per rim edge: room for a rim
     * of 3F/16 edges to start with, grown by half when a mesh has more */
    size_t cap = 3 * nf / 2 + 3 * nf / 32 + 64;
    const mesh_offset *vf_start = mesh->vert_face_start;
    const geob_id *vf_face = mesh->vert_face;
    size_t max_degree = most_vertex_faces(mesh);
    edge_use *uses = NULL;

    mesh->face_edges = geob_alloc_array(nf, 3 * sizeof *mesh->face_edges);
    uses = geob_alloc_array(2 * max_degree, sizeof *uses);
    if (!resize_edges(mesh, cap) || !mesh->face_edges || !uses) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the edges of %zu faces", mesh->name, nf);
        goto done;
    }

    for (size_t u = 0; u < n; u++) {
        size_t n_uses = 0;
        for (size_t i = vf_start[u]; i < vf_start[u + 1]; i++) {
            geob_id f = vf_face[i];
            const geob_id *t = mesh->faces + 3 * f;
            int k = mesh_slot_of(t, (geob_id)u);
            geob_id next = t[(k + 1) % 3], prev = t[(k + 2) % 3];
            if (next > u)
                uses[n_uses++] = (edge_use){next, f, (uint8_t)k, 1};
            if (prev > u)
                uses[n_uses++] = (edge_use){prev, f, (uint8_t)((k + 2) % 3), 0};
        }
        geob_sort_few(uses, n_uses, sizeof *uses, compare_edge_uses);
        for (size_t a = 0; a < n_uses;) {
            size_t b = a;
            while (b < n_uses && uses[b].other == uses[a].other)
                b++;
            if (ne == cap) {
                cap += cap / 2;
                if (!resize_edges(mesh, cap)) {
                    st = geob_fail(GEOB_ENOMEM, "%s: no memory for %zu edges", mesh->name, cap);
                    goto done;
                }
            }
            size_t e = ne++;
            mesh->edge_verts[2 * e] = (geob_id)u;
            mesh->edge_verts[2 * e + 1] = uses[a].other;
            mesh->edge_faces[2 * e] = uses[a].face;
            mesh->edge_faces[2 * e + 1] = b - a > 1 ? uses[a + 1].face : GEOB_NONE;
            mesh->edge_n_faces[e] = (uint8_t)(b - a > 2 ? MESH_FIN : b - a);
            for (size_t k = a; k < b; k++)
                mesh->face_edges[3 * uses[k].face + uses[k].edge_in_face] = (geob_id)e;

            char at[256], f1[64], f2[64], f3[64];
            long long base = where->index_base, eu = (long long)u + base,
                      ev = (long long)uses[a].other + base;
            if (b - a > 2) {
                mesh->n_nonmanifold_edges++;
                where_face(at, sizeof at, where, uses[a + 2].face);
                mesh_face_label(f1, sizeof f1, where, uses[a].face);
                mesh_face_label(f2, sizeof f2, where, uses[a + 1].face);
                mesh_face_label(f3, sizeof f3, where, uses[a + 2].face);
                mesh_problems_add(&mesh->problems, GEOB_PROBLEM_NONMANIFOLD_EDGE,
                                  !allow_nonmanifold, (geob_id)u, uses[a].other,
                                  "%sedge %lld-%lld has %zu faces (%s, %s, %s%s); an edge may "
                                  "have at most 2",
                                  at, eu, ev, b - a, f1, f2, f3, b - a > 3 ? ", ..." : "");
            } else if (b - a == 2 && uses[a].forward == uses[a + 1].forward) {
                where_face(at, sizeof at, where, uses[a + 1].face);
                mesh_face_label(f1, sizeof f1, where, uses[a].face);
                mesh_face_label(f2, sizeof f2, where, uses[a + 1].face);
                mesh_problems_add(&mesh->problems, GEOB_PROBLEM_ORIENTATION, 0, uses[a].face,
                                  uses[a + 1].face,
                                  "%s%s and %s run along their shared edge %lld-%lld in the "
                                  "same direction (opposite orientation)",
                                  at, f1, f2, eu, ev);
            }
            a = b;
        }
    }
    mesh->n_edges = ne;
    resize_edges(mesh, ne); /* to fit */
done:
    geob_free(uses);
    return st;
}

/* One-rings (neighbours and rim flags), rim counts, mean edge length. */
static geob_status build_one_rings(geob_mesh *mesh)
{
    size_t n = mesh->n_verts, ne = mesh->n_edges;
    mesh->nbr_start = geob_calloc(n + 1, sizeof *mesh->nbr_start);
    mesh->nbr = geob_alloc_array(2 * ne, sizeof *mesh->nbr);
    mesh->nbr_rim = geob_calloc(2 * ne / 8 + 1, 1);
    mesh->is_rim_vertex = geob_calloc(n ? n : 1, 1);
    if (!mesh->nbr_start || !mesh->nbr || !mesh->nbr_rim || !mesh->is_rim_vertex)
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the one-rings", mesh->name);
    for (size_t e = 0; e < ne; e++) {
        mesh->nbr_start[mesh->edge_verts[2 * e] + 1]++;
        mesh->nbr_start[mesh->edge_verts[2 * e + 1] + 1]++;
    }
    for (size_t v = 0; v < n; v++)
        mesh->nbr_start[v + 1] += mesh->nbr_start[v];
    /* placed at nbr_start[v], counted up to v's end meanwhile, then moved back down */
    mesh_offset *at = mesh->nbr_start;
    double total = 0;
    for (size_t e = 0; e < ne; e++) {
        geob_id u = mesh->edge_verts[2 * e], v = mesh->edge_verts[2 * e + 1];
        double len = vec3_dist(mesh->xyz + 3 * u, mesh->xyz + 3 * v);
        size_t at_u = at[u]++, at_v = at[v]++;
        total += len;
        mesh->nbr[at_u] = v;
        mesh->nbr[at_v] = u;
        if (mesh->edge_n_faces[e] == 1) {
            mesh->nbr_rim[at_u >> 3] |= (uint8_t)(1u << (at_u & 7));
            mesh->nbr_rim[at_v >> 3] |= (uint8_t)(1u << (at_v & 7));
            mesh->n_rim_edges++;
            mesh->is_rim_vertex[u] = mesh->is_rim_vertex[v] = 1;
        }
    }
    for (size_t v = n; v > 0; v--)
        at[v] = at[v - 1];
    at[0] = 0;
    mesh->mean_edge_length = ne ? total / (double)ne : 0.0;
    return GEOB_OK;
}

/* Fans around each vertex; non-manifold and unreferenced vertices. */
static geob_status check_vertex_fans(geob_mesh *mesh, const mesh_locations *where,
                                     bool allow_nonmanifold)
{
    const mesh_offset *vf_start = mesh->vert_face_start;
    const geob_id *vf_face = mesh->vert_face;
    size_t max_degree = most_vertex_faces(mesh);
    uint32_t *parent = geob_alloc_array(max_degree ? max_degree : 1, sizeof *parent);
    slot_edge *edge_of = geob_alloc_array(max_degree ? 2 * max_degree : 1, sizeof *edge_of);
    if (!parent || !edge_of) {
        geob_free(parent);
        geob_free(edge_of);
        return geob_fail(GEOB_ENOMEM, "%s: no memory to check the vertices", mesh->name);
    }
    for (size_t v = 0; v < mesh->n_verts; v++) {
        size_t first = vf_start[v], deg = vf_start[v + 1] - first;
        char at[256];
        if (deg == 0) {
            where_vertex(at, sizeof at, where, (geob_id)v);
            mesh_problems_add(&mesh->problems, GEOB_PROBLEM_UNREFERENCED_VERTEX, 0, (geob_id)v,
                              GEOB_NONE, "%svertex %lld is used by no face", at,
                              (long long)v + where->index_base);
            continue;
        }
        /* each face at v touches two edges at v; faces sharing one are in one fan */
        for (size_t i = 0; i < deg; i++) {
            geob_id f = vf_face[first + i];
            int k = mesh_slot_of(mesh->faces + 3 * f, (geob_id)v);
            parent[i] = (uint32_t)i;
            edge_of[2 * i] = (slot_edge){mesh->face_edges[3 * f + k], (uint32_t)i};
            edge_of[2 * i + 1] = (slot_edge){mesh->face_edges[3 * f + (k + 2) % 3], (uint32_t)i};
        }
        geob_sort_few(edge_of, 2 * deg, sizeof *edge_of, compare_slot_edges);
        for (size_t i = 1; i < 2 * deg; i++)
            if (edge_of[i].edge == edge_of[i - 1].edge)
                join_sets(parent, edge_of[i].slot, edge_of[i - 1].slot);
        size_t fans = 0;
        for (size_t i = 0; i < deg; i++)
            fans += find_root(parent, (uint32_t)i) == i;
        if (fans > 1) {
            mesh->n_nonmanifold_vertices++;
            mesh->can_bend[v] = 1;
            where_vertex(at, sizeof at, where, (geob_id)v);
            mesh_problems_add(&mesh->problems, GEOB_PROBLEM_NONMANIFOLD_VERTEX, !allow_nonmanifold,
                              (geob_id)v, GEOB_NONE,
                              "%svertex %lld is non-manifold: its %zu faces form %zu separate fans",
                              at, (long long)v + where->index_base, deg, fans);
        }
    }
    geob_free(parent);
    geob_free(edge_of);
    return GEOB_OK;
}

/* Components through shared vertices, numbered in order of their lowest vertex. */
static geob_status build_components(geob_mesh *mesh)
{
    size_t n = mesh->n_verts;
    uint32_t *parent = geob_alloc_array(n ? n : 1, sizeof *parent);
    mesh->component = geob_alloc_array(n ? n : 1, sizeof *mesh->component);
    if (!parent || !mesh->component) {
        geob_free(parent);
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the components", mesh->name);
    }
    for (size_t v = 0; v < n; v++)
        parent[v] = (uint32_t)v;
    for (size_t e = 0; e < mesh->n_edges; e++)
        join_sets(parent, mesh->edge_verts[2 * e], mesh->edge_verts[2 * e + 1]);
    size_t count = 0;
    for (size_t v = 0; v < n; v++) {
        uint32_t root = find_root(parent, (uint32_t)v);
        mesh->component[v] = root == v ? (geob_id)count++ : mesh->component[root];
    }
    mesh->n_components = count;
    geob_free(parent);
    return GEOB_OK;
}

/* The rim edge that continues a rim walk arriving at `v` along rim edge `in`: turn
 * around v through the faces of in's fan until the fan's other rim edge. GEOB_NONE
 * where the turn meets a non-manifold edge. */
static geob_id continue_rim(const geob_mesh *mesh, geob_id v, geob_id in)
{
    geob_id f = mesh->edge_faces[2 * in], came = in;
    for (size_t step = 0; step <= mesh->n_faces; step++) {
        const geob_id *t = mesh->faces + 3 * f;
        int k = mesh_slot_of(t, v);
        geob_id e1 = mesh->face_edges[3 * f + k], e2 = mesh->face_edges[3 * f + (k + 2) % 3];
        geob_id e = e1 == came ? e2 : e1;
        if (mesh->edge_n_faces[e] == 1)
            return e;
        if (mesh->edge_n_faces[e] != 2)
            return GEOB_NONE;
        f = mesh->edge_faces[2 * e] == f ? mesh->edge_faces[2 * e + 1] : mesh->edge_faces[2 * e];
        came = e;
    }
    return GEOB_NONE;
}

/* The unused rim edge at v with the lowest id; GEOB_NONE if none. Each rim edge at v
 * is an edge at v of one face at v. */
static geob_id first_unused_rim_edge(const geob_mesh *mesh, geob_id v, const uint8_t *used)
{
    geob_id best = GEOB_NONE;
    for (size_t i = mesh->vert_face_start[v]; i < mesh->vert_face_start[v + 1]; i++) {
        geob_id f = mesh->vert_face[i];
        int k = mesh_slot_of(mesh->faces + 3 * f, v);
        geob_id at_v[2] = {mesh->face_edges[3 * f + k], mesh->face_edges[3 * f + (k + 2) % 3]};
        for (int j = 0; j < 2; j++)
            if (mesh->edge_n_faces[at_v[j]] == 1 && !used[at_v[j]] && at_v[j] < best)
                best = at_v[j];
    }
    return best;
}

/* Rim loops: walk rim edges from vertex to vertex until back at the start, turning at
 * each vertex within the fan of the edge walked in on (so that loops meeting at a
 * bow-tie vertex stay apart); where that fails, the first unused rim edge there. */
static geob_status build_rim_loops(geob_mesh *mesh)
{
    geob_status st = GEOB_OK;
    size_t n_rim = mesh->n_rim_edges;
    uint8_t *used = geob_calloc(mesh->n_edges + 1, 1);
    mesh->loop_verts = geob_alloc_array(2 * n_rim + 1, sizeof *mesh->loop_verts);
    mesh->loop_start = geob_alloc_array(n_rim + 2, sizeof *mesh->loop_start);
    mesh->loop_length = geob_alloc_array(n_rim + 1, sizeof *mesh->loop_length);
    mesh->loop_closed = geob_alloc_array(n_rim + 1, sizeof *mesh->loop_closed);
    if (!used || !mesh->loop_verts || !mesh->loop_start || !mesh->loop_length ||
        !mesh->loop_closed) {
        st = geob_fail(GEOB_ENOMEM, "%s: no memory for the rim loops", mesh->name);
        goto done;
    }
    size_t n_loops = 0, n_loop_verts = 0;
    mesh->loop_start[0] = 0;
    for (size_t e0 = 0; e0 < mesh->n_edges; e0++) {
        if (mesh->edge_n_faces[e0] != 1 || used[e0])
            continue;
        geob_id start = mesh->edge_verts[2 * e0], cur = mesh->edge_verts[2 * e0 + 1];
        double length = vec3_dist(mesh->xyz + 3 * start, mesh->xyz + 3 * cur);
        geob_id in_edge = (geob_id)e0;
        used[e0] = 1;
        mesh->loop_verts[n_loop_verts++] = start;
        while (cur != start) {
            geob_id next_edge = continue_rim(mesh, cur, in_edge);
            if (next_edge == GEOB_NONE || used[next_edge])
                next_edge = first_unused_rim_edge(mesh, cur, used);
            if (next_edge == GEOB_NONE)
                break; /* an open chain: only where non-manifold edges cut a rim */
            mesh->loop_verts[n_loop_verts++] = cur;
            used[next_edge] = 1;
            in_edge = next_edge;
            geob_id a = mesh->edge_verts[2 * next_edge], b = mesh->edge_verts[2 * next_edge + 1];
            geob_id next = a == cur ? b : a;
            length += vec3_dist(mesh->xyz + 3 * cur, mesh->xyz + 3 * next);
            cur = next;
        }
        bool closed = cur == start;
        if (!closed)
            mesh->loop_verts[n_loop_verts++] = cur;
        mesh->loop_length[n_loops] = length;
        mesh->loop_closed[n_loops] = closed;
        mesh->loop_start[++n_loops] = n_loop_verts;
    }
    mesh->n_rim_loops = n_loops;
done:
    geob_free(used);
    return st;
}

/* Where shortest paths may bend: rims, bow-ties, and saddles. Each vertex's angles are
 * summed over its faces in increasing order. */
static geob_status find_bend_vertices(geob_mesh *mesh)
{
    size_t n = mesh->n_verts;
    if (!(mesh->can_bend = geob_calloc(n ? n : 1, 1)))
        return geob_fail(GEOB_ENOMEM, "%s: no memory for the vertex angles", mesh->name);
    for (size_t v = 0; v < n; v++) {
        double angle_sum = 0;
        for (size_t i = mesh->vert_face_start[v]; i < mesh->vert_face_start[v + 1]; i++) {
            const geob_id *t = mesh->faces + 3 * mesh->vert_face[i];
            int k = mesh_slot_of(t, (geob_id)v);
            angle_sum += vec3_angle(mesh->xyz + 3 * v, mesh->xyz + 3 * t[(k + 1) % 3],
                                    mesh->xyz + 3 * t[(k + 2) % 3]);
        }
        mesh->can_bend[v] = mesh->is_rim_vertex[v] || angle_sum > 2 * GEOB_PI * (1 + 1e-9);
    }
    return GEOB_OK;
}

static double bbox_diagonal(const geob_mesh *mesh)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t v = 0; v < mesh->n_verts; v++)
        for (int k = 0; k < 3; k++) {
            double x = mesh->xyz[3 * v + k];
            if (isfinite(x)) {
                lo[k] = fmin(lo[k], x);
                hi[k] = fmax(hi[k], x);
            }
        }
    if (!(hi[0] >= lo[0]))
        return 0.0;
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

geob_status mesh_topology_build(geob_mesh *mesh, const mesh_locations *where,
                                bool allow_nonmanifold)
{
    geob_status st = build_vertex_faces(mesh);
    if (!st)
        st = build_edges(mesh, where, allow_nonmanifold);
    if (!st)
        st = build_fin_faces(mesh);
    if (!st)
        st = build_one_rings(mesh);
    if (!st)
        st = find_bend_vertices(mesh);
    if (!st)
        st = check_vertex_fans(mesh, where, allow_nonmanifold);
    if (!st)
        st = build_components(mesh);
    if (!st)
        st = build_rim_loops(mesh);
    mesh->bbox_diagonal = bbox_diagonal(mesh);
    return st;
}
