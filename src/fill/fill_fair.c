/*
 * Fairing of a patch: its new vertices move to where the discrete bi-Laplacian
 * vanishes, Delta^2 x = 0, with the loop's vertices and the scan held fixed (Liepa
 * 2003, section 3.3; the symmetric form of Botsch & Kobbelt 2004 / Botsch et al.,
 * "Polygon Mesh Processing", 2010, section 4.3).
 *
 * With the Laplacian Delta = M^-1 C (C the cotangent matrix, C_vw = (cot a + cot b)/2
 * over the angles facing edge v-w, M the barycentric areas; or uniform: C_vw = 1, M
 * the valences), x minimises the membrane-bending energy sum_v M_v |(Delta x)_v|^2
 * over the rows v whose Laplacian involves a free vertex: the patch's vertices, rim
 * included. Its normal equations are
 *     (C_RU^T M^-1 C_RU) x_U = -C_RU^T M^-1 C_RF x_F,
 * U the free vertices, F the fixed ones: a sparse symmetric positive definite system
 * (C_RU has full column rank: every free vertex is joined to the rim), solved by
 * CHOLMOD's sparse Cholesky, one factorisation for the three coordinates.
 *
 * fixed_rings says what the rim vertices' Laplacians see: 2 (default), their whole
 * one-ring, scan faces included, so the patch meets the scan with the scan's slope
 * (the rim and the ring of scan vertices next to it are held); 1, the patch faces only,
 * so the patch depends on the rim alone (positions only: a crease at the rim).
 *
 * Cotangents are clamped to [FILL_COT_MIN, FILL_COT_MAX]: a near-degenerate triangle
 * of the first triangulation would otherwise give a weight of either sign without
 * bound and the system could lose definiteness.
 * Cost: one sparse factorisation (about 50 non-zeros per row) and three solves per
 * call; measured 0.1 s for 10,000 free vertices and 0.23 s for 25,000 (docs/fill.md).
 * A patch of degenerate triangles can make the system dense (a vertex in thousands of
 * slivers couples all their vertices): such a system is refused before it is factorised
 * (fill_limits.fair_entries and .fair_flops), so that no patch can take minutes.
 */
#include "fill/fill.h"
#include "core/vec3.h"

#include <cholmod.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FILL_COT_MIN 1e-3
#define FILL_COT_MAX 1e3

/* One term of a Laplacian row: column `key` (a patch vertex id < n_verts, or n_verts
 * plus a scan vertex id) with weight w. */
typedef struct lap_term {
    size_t row, key;
    double w;
} lap_term;

static int compare_terms(const void *pa, const void *pb)
{
    const lap_term *a = pa, *b = pb;
    if (a->row != b->row)
        return a->row < b->row ? -1 : 1;
    return a->key < b->key ? -1 : a->key > b->key;
}

/* cot of the angle at b in triangle a, b, c, clamped; and the triangle's area. */
static double clamped_cot(const double *a, const double *b, const double *c)
{
    double u[3], w[3], cr[3];
    vec3_sub(a, b, u);
    vec3_sub(c, b, w);
    vec3_cross(u, w, cr);
    double s = vec3_norm(cr), d = vec3_dot(u, w);
    double cot = s > 0 ? d / s : FILL_COT_MAX;
    return fmin(fmax(cot, FILL_COT_MIN), FILL_COT_MAX);
}

/* A scan vertex -> its patch id if it is on the loop: search of the sorted rim. */
typedef struct rim_entry {
    geob_id scan;
    uint32_t local;
} rim_entry;

static int compare_rim(const void *pa, const void *pb)
{
    const rim_entry *a = pa, *b = pb;
    return a->scan < b->scan ? -1 : a->scan > b->scan;
}

static size_t key_of(const fill_patch *p, const rim_entry *sorted, geob_id v)
{
    size_t a = 0, b = p->n_rim;
    while (a < b) {
        size_t mid = a + (b - a) / 2;
        if (sorted[mid].scan < v)
            a = mid + 1;
        else
            b = mid;
    }
    if (a < p->n_rim && sorted[a].scan == v)
        return sorted[a].local;
    return p->n_verts + v;
}

static const double *key_coords(const fill_patch *p, size_t key)
{
    return key < p->n_verts ? p->xyz + 3 * key : p->scan->xyz + 3 * (key - p->n_verts);
}

/* The Laplacian's terms, unsorted: each face corner weighs the edge facing it, in both
 * rows; with fixed_rings >= 2 the rim vertices' rows take their scan faces too (keys of
 * scan vertices from key_of, by the rim sorted in `sorted`). Fills mass with each
 * vertex's third of its faces' areas; returns how many terms. */
static size_t laplacian_terms(const fill_patch *p, int fixed_rings, rim_entry *sorted,
                              lap_term *terms, double *mass)
{
    const geob_mesh *scan = p->scan;
    size_t n_terms = 0;
    for (size_t q = 0; q < p->n_rim; q++)
        sorted[q] = (rim_entry){p->rim[q], (uint32_t)q};
    qsort(sorted, p->n_rim, sizeof *sorted, compare_rim);
    for (size_t f = 0; f < p->n_faces; f++) {
        const uint32_t *t = p->faces + 3 * f;
        const double *x[3] = {p->xyz + 3 * (size_t)t[0], p->xyz + 3 * (size_t)t[1],
                              p->xyz + 3 * (size_t)t[2]};
        double third = vec3_triangle_area(x[0], x[1], x[2]) / 3.0;
        for (int k = 0; k < 3; k++) {
            size_t a = t[(k + 1) % 3], b = t[(k + 2) % 3];
            double w = 0.5 * clamped_cot(x[(k + 1) % 3], x[k], x[(k + 2) % 3]);
            terms[n_terms++] = (lap_term){a, b, w};
            terms[n_terms++] = (lap_term){b, a, w};
            mass[t[k]] += third;
        }
    }
    if (fixed_rings >= 2)
        for (size_t q = 0; q < p->n_rim; q++) {
            geob_id r = p->rim[q];
            for (size_t i = scan->vert_face_start[r]; i < scan->vert_face_start[r + 1]; i++) {
                const geob_id *t = scan->faces + 3 * (size_t)scan->vert_face[i];
                int k = mesh_slot_of(t, r);
                geob_id s = t[(k + 1) % 3], u = t[(k + 2) % 3];
                const double *pr = scan->xyz + 3 * (size_t)r, *ps = scan->xyz + 3 * (size_t)s,
                             *pu = scan->xyz + 3 * (size_t)u;
                terms[n_terms++] =
                    (lap_term){q, key_of(p, sorted, s), 0.5 * clamped_cot(pr, pu, ps)};
                terms[n_terms++] =
                    (lap_term){q, key_of(p, sorted, u), 0.5 * clamped_cot(pr, ps, pu)};
                mass[q] += vec3_triangle_area(pr, ps, pu) / 3.0;
            }
        }
    return n_terms;
}

/* The terms sorted into rows (row_start, n_verts + 1), those of one edge merged; with
 * uniform weights (not cotangent) 1 per neighbour and mass = valence. Returns the mean
 * mass. */
static double laplacian_rows(const fill_patch *p, bool cotangent, lap_term *terms, size_t *n_terms,
                             size_t *row_start, double *mass)
{
    size_t n = p->n_verts;
    qsort(terms, *n_terms, sizeof *terms, compare_terms);
    size_t m = 0;
    for (size_t i = 0; i < *n_terms; i++) {
        if (m && terms[m - 1].row == terms[i].row && terms[m - 1].key == terms[i].key)
            terms[m - 1].w += terms[i].w;
        else
            terms[m++] = terms[i];
    }
    *n_terms = m;
    memset(row_start, 0, (n + 1) * sizeof *row_start);
    for (size_t i = 0; i < m; i++)
        row_start[terms[i].row + 1]++;
    for (size_t v = 0; v < n; v++)
        row_start[v + 1] += row_start[v];
    double mean_mass = 0;
    for (size_t v = 0; v < n; v++) {
        if (!cotangent) {
            for (size_t i = row_start[v]; i < row_start[v + 1]; i++)
                terms[i].w = 1.0;
            mass[v] = (double)(row_start[v + 1] - row_start[v]);
        }
        mean_mass += mass[v] / (double)n;
    }
    return mean_mass;
}

/* The triplets the normal equations take (each row's free entries squared), and the
 * longest row in *longest. */
static size_t system_entries(const fill_patch *p, const lap_term *terms, const size_t *row_start,
                             size_t *longest)
{
    size_t n = p->n_verts, n_entries = 0;
    *longest = 0;
    for (size_t v = 0; v < n; v++) {
        size_t row = row_start[v + 1] - row_start[v], u = v >= p->n_rim;
        *longest = row > *longest ? row : *longest;
        for (size_t i = row_start[v]; i < row_start[v + 1]; i++)
            u += terms[i].key >= p->n_rim && terms[i].key < n;
        n_entries += u * u;
    }
    return n_entries;
}

/* The normal equations of the rows, mass-weighted: the upper triangle of the free
 * unknowns' matrix as triplets into T (duplicates are summed later) and the known
 * vertices' share into the right-hand sides B (zero on entry); row_u and row_w hold one
 * row's free entries. Returns how many triplets. */
static size_t normal_equations(const fill_patch *p, const lap_term *terms, const size_t *row_start,
                               const double *mass, double mean_mass, int *row_u, double *row_w,
                               cholmod_triplet *T, cholmod_dense *B)
{
    size_t n = p->n_verts, n_free = n - p->n_rim;
    int *Ti = T->i, *Tj = T->j;
    double *Tx = T->x, *b = B->x;
    size_t nz = 0;
    for (size_t v = 0; v < n; v++) {
        double inv_mass = 1.0 / fmax(mass[v], 1e-12 * mean_mass + 1e-300);
        /* the row: neighbours, then v itself with minus their sum */
        double diag = 0, known[3] = {0, 0, 0};
        for (size_t i = row_start[v]; i < row_start[v + 1]; i++) {
            diag -= terms[i].w;
            size_t key = terms[i].key;
            if (key < p->n_rim || key >= n) {
                const double *x = key_coords(p, key);
                for (int c = 0; c < 3; c++)
                    known[c] += terms[i].w * x[c];
            }
        }
        if (v < p->n_rim)
            for (int c = 0; c < 3; c++)
                known[c] += diag * p->xyz[3 * v + c];
        /* the free entries of the row: v itself when free, then its free neighbours */
        size_t n_row = 0;
        if (v >= p->n_rim) {
            row_u[n_row] = (int)(v - p->n_rim);
            row_w[n_row++] = diag;
        }
        for (size_t i = row_start[v]; i < row_start[v + 1]; i++)
            if (terms[i].key >= p->n_rim && terms[i].key < n) {
                row_u[n_row] = (int)(terms[i].key - p->n_rim);
                row_w[n_row++] = terms[i].w;
            }
        for (size_t i = 0; i < n_row; i++) {
            for (int c = 0; c < 3; c++)
                b[(size_t)row_u[i] + (size_t)c * n_free] -= inv_mass * row_w[i] * known[c];
            for (size_t j = 0; j < n_row; j++)
                if (row_u[i] <= row_u[j]) {
                    Ti[nz] = row_u[i];
                    Tj[nz] = row_u[j];
                    Tx[nz++] = inv_mass * row_w[i] * row_w[j];
                }
        }
    }
    T->nnz = nz;
    return nz;
}

/* The normal equations as CHOLMOD's *A (upper triangle) and *B (three right-hand
 * sides), both NULL after a failure. */
static geob_status fairing_system(const fill_patch *p, const lap_term *terms,
                                  const size_t *row_start, const double *mass, double mean_mass,
                                  int *row_u, double *row_w, size_t n_entries, cholmod_common *cc,
                                  cholmod_sparse **A, cholmod_dense **B)
{
    size_t n_free = p->n_verts - p->n_rim;
    cholmod_triplet *T = cholmod_allocate_triplet(n_free, n_free, n_entries, 1, CHOLMOD_REAL, cc);
    *B = cholmod_zeros(n_free, 3, CHOLMOD_REAL, cc);
    *A = T && *B ? cholmod_triplet_to_sparse(T,
                                             normal_equations(p, terms, row_start, mass, mean_mass,
                                                              row_u, row_w, T, *B),
                                             cc)
                 : NULL;
    cholmod_free_triplet(&T, cc);
    if (*A)
        return GEOB_OK;
    cholmod_free_dense(B, cc);
    return geob_fail(GEOB_ENOMEM, "fill: CHOLMOD has no memory for a system of %zu unknowns",
                     n_free);
}

/* The normal equations A x = B solved by CHOLMOD: the free vertices moved to the
 * solution (*outcome FILL_FAIRED) where it is positive definite and finite, else left
 * where they are (FILL_NOT_DEFINITE; FILL_DEGENERATE, with *reason, where factorising
 * would take more than the fill's limit of flops). */
static geob_status solve_fairing(fill_patch *p, cholmod_sparse *A, cholmod_dense *B,
                                 cholmod_common *cc, fill_fairing *outcome, char *reason,
                                 size_t reason_size)
{
    geob_status st = GEOB_OK;
    size_t n = p->n_verts, n_free = n - p->n_rim;
    const fill_limits *limit = p->shared->limits;
    cholmod_factor *L = NULL;
    cholmod_dense *X = NULL;
    if (!(L = cholmod_analyze(A, cc))) {
        st = geob_fail(GEOB_ENOMEM, "fill: CHOLMOD has no memory for a system of %zu unknowns",
                       n_free);
        goto done;
    }
    double flop_limit = limit->fair_flops * pow((double)n_free, 1.5);
    if (cc->fl > flop_limit) {
        *outcome = FILL_DEGENERATE;
        snprintf(reason, reason_size,
                 "its patch of %zu vertices is too degenerate to fair: "
                 "factorising its system would take %.2g flops (limit %.2g)",
                 n, cc->fl, flop_limit);
        goto done;
    }
    cholmod_factorize(A, L, cc);
    if (cc->status == CHOLMOD_OUT_OF_MEMORY) {
        st = geob_fail(GEOB_ENOMEM,
                       "fill: CHOLMOD has no memory to factorise a system of %zu "
                       "unknowns",
                       n_free);
        goto done;
    }
    if (cc->status != CHOLMOD_OK || L->minor < L->n)
        goto done; /* not positive definite: left unfaired, the caller decides */
    if (!(X = cholmod_solve(CHOLMOD_A, L, B, cc))) {
        st = geob_fail(GEOB_ENOMEM,
                       "fill: CHOLMOD has no memory to solve a system of %zu "
                       "unknowns",
                       n_free);
        goto done;
    }
    const double *x = X->x;
    for (size_t u = 0; u < n_free; u++)
        for (int c = 0; c < 3; c++)
            if (!isfinite(x[u + (size_t)c * n_free]))
                goto done;
    for (size_t u = 0; u < n_free; u++)
        for (int c = 0; c < 3; c++)
            p->xyz[3 * (p->n_rim + u) + c] = x[u + (size_t)c * n_free];
    *outcome = FILL_FAIRED;
done:
    cholmod_free_dense(&X, cc);
    cholmod_free_factor(&L, cc);
    return st;
}

geob_status fill_fair(fill_patch *p, bool cotangent, int fixed_rings, fill_fairing *outcome,
                      char *reason, size_t reason_size)
{
    geob_status st = GEOB_OK;
    const geob_mesh *scan = p->scan;
    size_t n = p->n_verts, n_free = n - p->n_rim, n_terms = 0, cap_terms;
    lap_term *terms = NULL;
    rim_entry *sorted = NULL;
    double *mass = NULL;
    size_t *row_start = NULL;
    int *row_u = NULL;
    double *row_w = NULL;
    int n_int;
    *outcome = FILL_NOT_DEFINITE;
    if (n_free == 0) {
        *outcome = FILL_FAIRED;
        return GEOB_OK;
    }
    if (!geob_blas_int(n_free, &n_int))
        return geob_fail(GEOB_ELIMIT,
                         "fill: a patch of %zu free vertices is too large for "
                         "CHOLMOD's int indices",
                         n_free);

    cholmod_common cc;
    cholmod_sparse *A = NULL;
    cholmod_dense *B = NULL;
    cholmod_start(&cc);
    cc.print = 0; /* the library never prints */
    size_t scan_corners = 0;
    if (fixed_rings >= 2)
        for (size_t q = 0; q < p->n_rim; q++)
            scan_corners += scan->vert_face_start[p->rim[q] + 1] - scan->vert_face_start[p->rim[q]];
    cap_terms = 6 * (p->n_faces + scan_corners);
    if (!(terms = geob_alloc_array(cap_terms ? cap_terms : 1, sizeof *terms)) ||
        !(sorted = geob_alloc_array(p->n_rim, sizeof *sorted)) ||
        !(mass = geob_calloc(n, sizeof *mass)) ||
        !(row_start = geob_alloc_array(n + 1, sizeof *row_start))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to fair a patch of %zu vertices", n);
        goto done;
    }
    n_terms = laplacian_terms(p, fixed_rings, sorted, terms, mass);
    double mean_mass = laplacian_rows(p, cotangent, terms, &n_terms, row_start, mass);

    /* the normal equations, upper triangle, as triplets (duplicates are summed) */
    size_t longest, n_entries = system_entries(p, terms, row_start, &longest);
    if (!(row_u = geob_alloc_array(longest + 1, sizeof *row_u)) ||
        !(row_w = geob_alloc_array(longest + 1, sizeof *row_w))) {
        st = geob_fail(GEOB_ENOMEM, "fill: no memory to fair a patch of %zu vertices", n);
        goto done;
    }
    const fill_limits *limit = p->shared->limits;
    if (n_entries > limit->fair_entries * n_free) {
        *outcome = FILL_DEGENERATE;
        snprintf(reason, reason_size,
                 "its patch of %zu vertices is too degenerate to fair: "
                 "%zu system entries per unknown (limit %zu)",
                 n, n_entries / n_free, limit->fair_entries);
        goto done;
    }
    st = fairing_system(p, terms, row_start, mass, mean_mass, row_u, row_w, n_entries, &cc, &A, &B);
done:
    /* the terms are let go before the factor is made: the largest patch's peak */
    GEOB_FREE_ALL(row_w, row_u, row_start, mass, sorted, terms);
    if (A)
        st = solve_fairing(p, A, B, &cc, outcome, reason, reason_size);
    cholmod_free_dense(&B, &cc);
    cholmod_free_sparse(&A, &cc);
    cholmod_finish(&cc);
    return st;
}
