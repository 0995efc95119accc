/*
 * Weighted SMACOF (de Leeuw, "Applications of convex analysis to multidimensional
 * scaling", 1977; Borg & Groenen, "Modern Multidimensional Scaling", 2nd ed., section
 * 8.6, eqs. 8.28-8.29): the stress is majorised at X by a quadratic whose minimiser
 * is the Guttman transform X+ = V+ B(X) X, with V = sum_{i<j} w_ij (e_i - e_j)(e_i -
 * e_j)^T and b_ij = -w_ij delta_ij / d_ij (0 where d_ij = 0), b_ii = -sum_j b_ij. Each
 * transform lowers the stress or leaves it (majorisation; Borg & Groenen, theorem 8.1).
 *
 * The transform is computed through the stress gradient g = 2 (V - B(X)) X of the
 * fused kernel (stress.c), which also gives E(X) in the same pass: V+ V = J on a
 * connected weight graph, so X+ = V+ (V X - g / 2) = J X - V+ g / 2 (a gradient step
 * preconditioned by V+ with step 1/2). With M = (V + 1 1^T / n)^-1 = V+ + 1 1^T / n
 * (Cholesky: dpotrf, dpotri, once) and g summing to 0, V+ g = J M g: one symmetric
 * product per iteration, and the stress and gradient of every iterate cost one kernel
 * pass. The product is an OpenMP loop over M's upper triangle in row parts of equal
 * pair counts, each with its own accumulator, like the fused kernel, not dsymm:
 * OpenBLAS's threads and OpenMP's contend for the cores when they alternate every
 * iteration (measured on 2 cores: 3-12 ms per iteration at n = 1000 with dsymm,
 * against 0.3 ms for the product alone).
 *
 * The weight graph (pairs with w > 0) may be disconnected: samples on different
 * components of a mesh have w = 0. V is then block diagonal over the connected blocks
 * and singular once per block; the transform is done per block, X+_c = X_c -
 * J_c M_c g_c / 2, which keeps each block's centroid where it was (the stress does
 * not see the blocks' relative placement; L-BFGS keeps it too, its gradient has no
 * component there). A block of one sample never moves.
 * A block whose weights are all equal (w0 > 0; always so with weight NULL) has
 * V_c+ = J_c / (w0 n_c): no inverse, O(n_c k) per transform.
 *
 * Stopping rules (stress/rules.c), evaluation count and report as for L-BFGS: one evaluation
 * per iteration, at the new iterate. Cost: blocks O(n^2); the inverse 1/3 + 2/3 n_c^3
 * flops per general block, once; per iteration one kernel pass plus 2 n_c^2 k flops
 * (reading 4 n_c^2 bytes) per general block. Memory: 8 sum n_c^2 bytes (general
 * blocks) plus O(T n k).
 */
#include "smacof/smacof.h"

#include <lapacke.h>
#include <string.h>

/* One connected block of the weight graph. */
typedef struct block {
    size_t first, size;   /* its samples are order[first .. first + size) */
    double uniform_scale; /* > 0: V+ = J * this (all weights equal); 0: general */
    double *m;            /* size by size, (V_c + 1 1^T / n_c)^-1 upper triangle, or NULL */
    int n_parts;          /* row parts of the product with m, one per thread */
    size_t *rows;         /* n_parts + 1 row boundaries of equal pair counts */
} block;

typedef struct guttman {
    size_t n_blocks;
    block *blocks;
    size_t *order;   /* samples grouped by block (breadth-first order within each) */
    int n_threads;   /* of the products */
    double *gather;  /* k by n: a block's gradient, transposed */
    double *product; /* k by n: V_c+ times it, before centring */
    double *acc;     /* n_threads by k by n: each part's column sums of the product */
} guttman;

static void guttman_release(guttman *t)
{
    for (size_t b = 0; t->blocks && b < t->n_blocks; b++) {
        geob_free(t->blocks[b].m);
        geob_free(t->blocks[b].rows);
    }
    GEOB_FREE_ALL(t->blocks, t->order, t->gather, t->product, t->acc);
}

static double weight_of(const stress_problem *p, size_t i, size_t j)
{
    if (!p->weight)
        return i == j ? 0.0 : 1.0;
    return i < j ? p->weight[i * p->ld + j] : p->weight[j * p->ld + i];
}

/* Connected blocks of the pairs with w > 0 (breadth first, O(n^2)): t->order and
 * the blocks' first and size. label is scratch of n entries. */
static geob_status find_blocks(const stress_problem *p, guttman *t, size_t *label)
{
    const size_t n = p->n, none = (size_t)-1;
    for (size_t i = 0; i < n; i++)
        label[i] = none;
    size_t n_blocks = 0, filled = 0;
    for (size_t seed = 0; seed < n; seed++) {
        if (label[seed] != none)
            continue;
        size_t head = filled;
        label[seed] = n_blocks;
        t->order[filled++] = seed;
        while (head < filled) {
            size_t u = t->order[head++];
            for (size_t v = 0; v < n; v++)
                if (label[v] == none && weight_of(p, u, v) > 0) {
                    label[v] = n_blocks;
                    t->order[filled++] = v;
                }
        }
        n_blocks++;
    }
    if (!(t->blocks = geob_calloc(n_blocks, sizeof *t->blocks)))
        return geob_fail(GEOB_ENOMEM, "smacof: no memory for %zu blocks", n_blocks);
    t->n_blocks = n_blocks;
    /* a block's members sit together in order (breadth first from its seed) */
    for (size_t b = 0, at = 0; b < n_blocks; b++) {
        size_t end = at;
        while (end < n && label[t->order[end]] == b)
            end++;
        t->blocks[b].first = at;
        t->blocks[b].size = end - at;
        at = end;
    }
    return GEOB_OK;
}

/* The Guttman data of block c: uniform scale, or M_c by Cholesky and the row parts
 * of its product. */
static geob_status prepare_block(const stress_problem *p, const guttman *t, block *c,
                                 int allow_uniform)
{
    const size_t m = c->size, *idx = t->order + c->first;
    if (m < 2)
        return GEOB_OK; /* a lone sample never moves */
    double w0 = weight_of(p, idx[0], idx[1]);
    bool uniform = allow_uniform != 0;
    for (size_t a = 0; a < m && uniform; a++)
        for (size_t b = a + 1; b < m && uniform; b++)
            uniform = weight_of(p, idx[a], idx[b]) == w0;
    if (uniform) {
        c->uniform_scale = 1.0 / (w0 * (double)m);
        return GEOB_OK;
    }
    int m_int;
    if (!geob_blas_int(m, &m_int))
        return geob_fail(GEOB_ELIMIT, "smacof: a block of %zu samples is too large for LAPACK", m);
    c->n_parts = stress_blocks_for(m, t->n_threads);
    if (!(c->m = geob_alloc_array(m * m, sizeof *c->m)) ||
        !(c->rows = geob_alloc_array((size_t)c->n_parts + 1, sizeof *c->rows)))
        return geob_fail(GEOB_ENOMEM, "smacof: no memory for the %zu x %zu inverse of V", m, m);
    stress_split_rows(m, c->n_parts, c->rows);
    /* V_c + 1 1^T / m, upper triangle of the row-major matrix (LAPACK's lower) */
    const double shift = 1.0 / (double)m;
    for (size_t a = 0; a < m; a++)
        c->m[a * m + a] = shift;
    for (size_t a = 0; a < m; a++)
        for (size_t b = a + 1; b < m; b++) {
            double w = weight_of(p, idx[a], idx[b]);
            c->m[a * m + b] = shift - w;
            c->m[a * m + a] += w;
            c->m[b * m + b] += w;
        }
    lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', m_int, c->m, m_int);
    if (info > 0)
        return geob_fail(GEOB_EINVAL,
                         "smacof: V + 1 1^T / n is not positive definite in "
                         "numbers for the block of sample %zu (%zu samples): its weights are "
                         "too small",
                         idx[0], m);
    if (!info)
        info = LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'L', m_int, c->m, m_int);
    if (info)
        return geob_fail(GEOB_EINVAL, "smacof: LAPACK dpotrf/dpotri failed (info = %d)", (int)info);
    return GEOB_OK;
}

/* Part q of y = M g for a general block (M symmetric, its upper triangle read once;
 * g and y k by m, transposed): row sums of rows [rows[q], rows[q + 1]) into y, the
 * transposed terms into the part's accumulator. As the fused kernel, no atomics. */
static void product_part(const block *c, int k, int q, const double *g, double *y, double *acc)
{
    const size_t m = c->size;
    memset(acc, 0, (size_t)k * m * sizeof *acc);
    for (size_t i = c->rows[q]; i < c->rows[q + 1]; i++) {
        const double *restrict row = c->m + i * m;
        for (int j = 0; j < k; j++) {
            const double *restrict gj = g + (size_t)j * m;
            double *restrict aj = acc + (size_t)j * m;
            const double gi = gj[i];
            double sum = row[i] * gi;
#pragma omp simd reduction(+ : sum)
            for (size_t l = i + 1; l < m; l++) {
                sum += row[l] * gj[l];
                aj[l] += row[l] * gi;
            }
            y[(size_t)j * m + i] = sum;
        }
    }
}

/* y = M_c g (k by m, transposed) on the block's parts, summed in part order. */
static void block_product(const guttman *t, const block *c, int k, const double *g, double *y)
{
    const size_t m = c->size, span = (size_t)k * m;
    const int parts = c->n_parts;
#pragma omp parallel num_threads(parts) if (parts > 1)
    {
#pragma omp for schedule(static, 1)
        for (int q = 0; q < parts; q++)
            product_part(c, k, q, g, y, t->acc + (size_t)q * span);
#pragma omp for schedule(static)
        for (size_t e = 0; e < span; e++)
            for (int q = 0; q < parts; q++)
                y[e] += t->acc[(size_t)q * span + e];
    }
}

/* X -= J_c V_c+ g_c / 2 for every block: the Guttman transform from the gradient. */
static void guttman_transform(const guttman *t, int k, const double *g, double *x)
{
    const size_t kk = (size_t)k;
    for (size_t b = 0; b < t->n_blocks; b++) {
        const block *c = &t->blocks[b];
        const size_t m = c->size, *idx = t->order + c->first;
        if (m < 2)
            continue;
        double *y = t->product;
        for (size_t j = 0; j < kk; j++) {
            double *dst = c->m ? t->gather + j * m : y + j * m;
            double scale = c->m ? 1.0 : c->uniform_scale;
            for (size_t a = 0; a < m; a++)
                dst[a] = scale * g[idx[a] * kk + j];
        }
        if (c->m)
            block_product(t, c, k, t->gather, y);
        for (size_t j = 0; j < kk; j++) { /* J_c: the update leaves the centroid */
            const double *yj = y + j * m;
            double mean = 0;
            for (size_t a = 0; a < m; a++)
                mean += yj[a];
            mean /= (double)m;
            for (size_t a = 0; a < m; a++)
                x[idx[a] * kk + j] -= 0.5 * (yj[a] - mean);
        }
    }
}

geob_status smacof_minimize(const stress_problem *p, stress_workspace *ws,
                            const stress_rules *rules, int allow_uniform, double *x,
                            stress_outcome *out)
{
    geob_status st = GEOB_OK;
    const size_t n = p->n, nk = n * (size_t)p->k;
    guttman t = {0};
    size_t *label = NULL;
    double *g = NULL;

    t.n_threads = stress_workspace_threads(ws);
    if (!(t.order = geob_alloc_array(n, sizeof *t.order)) ||
        !(label = geob_alloc_array(n, sizeof *label)) ||
        !(t.gather = geob_alloc_array(nk, sizeof *t.gather)) ||
        !(t.product = geob_alloc_array(nk, sizeof *t.product)) ||
        !(t.acc = geob_alloc_array((size_t)t.n_threads, nk * sizeof *t.acc)) ||
        !(g = geob_alloc_array(nk, sizeof *g))) {
        st = geob_fail(GEOB_ENOMEM, "smacof: no memory for %zu samples", n);
        goto done;
    }
    if ((st = find_blocks(p, &t, label)))
        goto done;
    for (size_t b = 0; b < t.n_blocks; b++)
        if ((st = prepare_block(p, &t, &t.blocks[b], allow_uniform)))
            goto done;

    double e = stress_eval(ws, x, g);
    *out = (stress_outcome){.evaluations = 1, .initial_stress = e, .stress = e};
    stress_monitor m;
    if (stress_monitor_start(&m, rules, e, stress_norm(g, nk))) {
        out->reason = m.reason;
        goto done;
    }
    do {
        guttman_transform(&t, p->k, g, x);
        e = stress_eval(ws, x, g);
        out->evaluations++;
    } while (!stress_monitor_step(&m, e, stress_norm(g, nk)));
    out->iterations = m.iter;
    out->stress = m.stress;
    out->reason = m.reason;
    if (m.canceled)
        st = geob_fail(GEOB_ECANCELED,
                       "%s: canceled by the progress callback after %d "
                       "iterations",
                       rules->who, m.iter);
done:
    geob_free(g);
    geob_free(label);
    guttman_release(&t);
    return st;
}
