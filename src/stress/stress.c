/*
 * The weighted stress of metric least-squares MDS and its gradient (Borg & Groenen,
 * "Modern Multidimensional Scaling", 2nd ed., section 8.1, eqs. 8.1-8.4 and 8.19):
 *     E(X) = sum_{i<j} w_ij (delta_ij - d_ij)^2,   d_ij = |x_i - x_j|,
 *     dE/dx_i = 2 sum_{j != i} c_ij (x_i - x_j),   c_ij = w_ij (1 - delta_ij / d_ij),
 * with delta_ij / d_ij taken as 0 where d_ij = 0 (a subgradient). A pair with w = 0
 * adds nothing, even with an infinite delta (the masks are selects, not products).
 *
 * Two kernels, one pass over the upper triangle each:
 * - FUSED: rows are split into blocks of equal pair counts (row i has n-1-i pairs, so
 *   equal row counts would leave the first thread most of the work), one block per
 *   thread. Along a row the j loop is `omp simd`: X is transposed to k arrays of n
 *   so that x_j, delta_ij, w_ij and the accumulator of g_j are all unit-stride. g_i
 *   is a SIMD reduction; g_j goes to the block's own accumulator, so the inner loop
 *   has no atomics; the accumulators are summed, in block order, at the end. For
 *   k = 1..4 the loop is compiled for that k (one pass); other k use a three-pass
 *   row (squared distances, coefficients, gradient) over row buffers.
 * - BLAS: the same pass writes C_ij = c_ij into the upper triangle of an n by n
 *   matrix, then one dsymm gives C [X 1] = [C X, C 1] and
 *   grad = 2 (diag(C 1) X - C X). It reads and writes 8 n^2 bytes more per
 *   evaluation; kept as the reference the fused kernel is measured against.
 * Both give the same E and gradient to rounding (tests: 1e-12 relative). Results are
 * the same bit for bit for the same blocks, i.e. the same thread count (blocks depend
 * on n and the threads only; the reduction order is fixed).
 *
 * Cost per evaluation: n (n - 1) / 2 pairs, each a square root and a division,
 * reading 16 bytes (8 unweighted); O(n k) for the transposition and reduction per
 * block. Memory: O(T n k) (FUSED), 8 n^2 bytes (BLAS).
 */
#include "stress/stress.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

/* The pair loops mask with selects (w > 0, d > 0). Under GCC's default
 * -ftrapping-math a select of a comparison that could raise an FP exception is not
 * if-converted, so SSE2 and AVX2 code stays scalar: the library is built with
 * -fno-trapping-math, which changes no value (it never enables FP traps or reads
 * exception flags). The two hot loops are also compiled for AVX-512 and AVX2 and
 * picked at run time (ifunc).
 * Measured when this was written (n = 1000, k = 3, weighted, one thread, data in
 * cache): 4.4 ns per pair scalar, 2.6 SSE2, 1.3 AVX2, 0.66 AVX-512 (masked selects). */
/* Not under ThreadSanitizer (GEOB_NO_KERNEL_CLONES, or GCC's own __SANITIZE_THREAD__):
 * the ifunc resolver runs during relocation, before TSan's runtime is set up, and a GCC
 * TSan build crashed there at start. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(GEOB_NO_KERNEL_CLONES) && !defined(__SANITIZE_THREAD__)
#define KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define KERNEL_CLONES
#endif

#if defined(__GNUC__)
#define ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE static inline
#endif

struct stress_workspace {
    stress_problem p;
    geob_stress_kernel kernel; /* FUSED or BLAS */
    int fixed;                 /* FUSED with a loop compiled for k */
    int n_blocks;              /* one per thread */
    size_t *start;             /* n_blocks + 1 row boundaries */
    double *xs;                /* k by n: X transposed */
    double *acc;               /* n_blocks by k by n: gradient sums (FUSED) */
    double *rows;              /* n_blocks by 2 n: row buffers (any-k FUSED, BLAS) */
    double *partial;           /* n_blocks stress sums */
    double *c;                 /* n by n, upper triangle (BLAS) */
    double *xa, *cxa;          /* n by (k + 1): [X 1] and C [X 1] (BLAS) */
};

/* ---- checks ------------------------------------------------------------------------ */

geob_status stress_check(const stress_problem *p, const char *who, double *scale)
{
    if (!p->delta)
        return geob_fail(GEOB_EINVAL, "%s: delta is NULL", who);
    if (p->n < 2)
        return geob_fail(GEOB_EINVAL, "%s: n = %zu, must be at least 2", who, p->n);
    if (p->ld < p->n)
        return geob_fail(GEOB_EINVAL, "%s: ld = %zu is less than n = %zu", who, p->ld, p->n);
    if (p->k < 1 || p->k > 16)
        return geob_fail(GEOB_EINVAL, "%s: k = %d, must be 1..16", who, p->k);
    size_t span, vars;
    int n_int;
    if (!geob_mul_ok(p->n, p->ld, &span) || !geob_mul_ok(p->n, (size_t)p->k, &vars) ||
        !geob_blas_int(vars, &n_int))
        return geob_fail(GEOB_ELIMIT,
                         "%s: n = %zu by k = %d is too large for BLAS's and "
                         "libLBFGS's integers",
                         who, p->n, p->k);

    const size_t n = p->n, ld = p->ld;
    double sum = 0;
    for (size_t i = 0; i < n; i++) {
        const double *drow = p->delta + i * ld, *wrow = p->weight ? p->weight + i * ld : NULL;
        for (size_t j = i + 1; j < n; j++) {
            double d = drow[j], w = wrow ? wrow[j] : 1.0;
            if (isnan(d))
                return geob_fail(GEOB_EINVAL, "%s: delta(%zu, %zu) is NaN", who, i, j);
            if (!(w >= 0 && w <= 1))
                return geob_fail(GEOB_EINVAL, "%s: weight(%zu, %zu) = %g, must be in [0, 1]", who,
                                 i, j, w);
            if (w == 0)
                continue;
            if (isinf(d))
                return geob_fail(GEOB_EINVAL,
                                 "%s: delta(%zu, %zu) is infinite but weight(%zu, "
                                 "%zu) = %g; infinite dissimilarities need weight 0",
                                 who, i, j, i, j, w);
            if (d < 0)
                return geob_fail(GEOB_EINVAL, "%s: delta(%zu, %zu) = %g is negative", who, i, j, d);
            sum += w * d * d;
        }
    }
    size_t r, c;
    for (int m = 0; m < 2; m++) {
        const double *a = m ? p->weight : p->delta;
        const char *name = m ? "weight" : "delta";
        if (a && geob_find_asymmetry(a, n, ld, &r, &c))
            return geob_fail(GEOB_EINVAL,
                             "%s: %s is not symmetric: %s(%zu, %zu) = %.17g but "
                             "%s(%zu, %zu) = %.17g",
                             who, name, name, r, c, a[r * ld + c], name, c, r, a[c * ld + r]);
    }
    if (!isfinite(sum))
        return geob_fail(GEOB_EINVAL, "%s: the sum of w delta^2 overflows", who);
    *scale = sum;
    return GEOB_OK;
}

/* ---- the workspace ---------------------------------------------------------------- */

int stress_blocks_for(size_t n, int n_threads)
{
    size_t pairs = n / 2 * (n - 1) + (n % 2) * ((n - 1) / 2);
    size_t most = pairs / STRESS_MIN_BLOCK_PAIRS;
    return most < 1 ? 1 : most < (size_t)n_threads ? (int)most : n_threads;
}

void stress_split_rows(size_t n, int n_blocks, size_t *start)
{
    double total = 0.5 * (double)n * (double)(n - 1), before = 0;
    size_t r = 0;
    start[0] = 0;
    for (int b = 1; b < n_blocks; b++) {
        double target = total * b / n_blocks;
        while (r < n && before + (double)(n - 1 - r) <= target)
            before += (double)(n - 1 - r++);
        start[b] = r;
    }
    start[n_blocks] = n;
}

void stress_workspace_free(stress_workspace *ws)
{
    if (!ws)
        return;
    GEOB_FREE_ALL(ws->start, ws->xs, ws->acc, ws->rows, ws->partial, ws->c, ws->xa, ws->cxa, ws);
}

geob_status stress_workspace_create(const stress_problem *p, geob_stress_kernel kernel,
                                    int n_threads, int generic, stress_workspace **out)
{
    *out = NULL;
    if (kernel == GEOB_KERNEL_AUTO)
        kernel = STRESS_KERNEL_DEFAULT;
    if (kernel != GEOB_KERNEL_FUSED && kernel != GEOB_KERNEL_BLAS)
        return geob_fail(GEOB_EINVAL,
                         "stress: kernel = %d, must be GEOB_KERNEL_AUTO, "
                         "GEOB_KERNEL_FUSED or GEOB_KERNEL_BLAS",
                         (int)kernel);
    if (p->k < 1 || p->k > 16 || p->n < 2 || n_threads < 1)
        return geob_fail(GEOB_EINVAL, "stress: n = %zu, k = %d, %d threads", p->n, p->k, n_threads);
    const size_t n = p->n, k = (size_t)p->k;
    int n_blocks = stress_blocks_for(n, n_threads);
    size_t cells = 0;
    if (kernel == GEOB_KERNEL_BLAS && !geob_mul_ok(n, n, &cells))
        return geob_fail(GEOB_ELIMIT, "stress: n = %zu is too large for an n x n matrix", n);

    stress_workspace *ws = geob_calloc(1, sizeof *ws);
    bool ok = ws != NULL;
    if (ok) {
        ws->p = *p;
        ws->kernel = kernel;
        ws->fixed = kernel == GEOB_KERNEL_FUSED && !generic && p->k <= 4;
        ws->n_blocks = n_blocks;
        ok = (ws->start = geob_alloc_array((size_t)n_blocks + 1, sizeof *ws->start)) &&
             (ws->xs = geob_alloc_array(n, k * sizeof *ws->xs)) &&
             (ws->partial = geob_alloc_array((size_t)n_blocks, sizeof *ws->partial));
    }
    if (ok && kernel == GEOB_KERNEL_FUSED)
        ok = (ws->acc = geob_alloc_array((size_t)n_blocks * k, n * sizeof *ws->acc)) &&
             (ws->fixed || (ws->rows = geob_alloc_array((size_t)n_blocks * 2, n * sizeof(double))));
    if (ok && kernel == GEOB_KERNEL_BLAS)
        ok = (ws->rows = geob_alloc_array((size_t)n_blocks * 2, n * sizeof(double))) &&
             (ws->c = geob_alloc_array(cells, sizeof *ws->c)) &&
             (ws->xa = geob_alloc_array(n, (k + 1) * sizeof *ws->xa)) &&
             (ws->cxa = geob_alloc_array(n, (k + 1) * sizeof *ws->cxa));
    if (!ok) {
        stress_workspace_free(ws);
        return geob_fail(GEOB_ENOMEM,
                         "stress: no memory for the %s kernel's workspace (n = %zu, "
                         "k = %zu, %d threads)",
                         kernel == GEOB_KERNEL_BLAS ? "BLAS" : "fused", n, k, n_blocks);
    }
    stress_split_rows(n, n_blocks, ws->start);
    *out = ws;
    return GEOB_OK;
}

int stress_workspace_threads(const stress_workspace *ws)
{
    return ws->n_blocks;
}

/* ---- one row of pairs ------------------------------------------------------------------ */

/* Row i's pairs (i, j > i) for k = K and weighted W, in one pass: returns their
 * stress; adds sum_j c_ij (x_i - x_j) to acc[.][i] and its opposite to acc[.][j]
 * (acc: K rows of n). */
ALWAYS_INLINE double row_fixed(const int K, const int W, size_t i, size_t n,
                               const double *restrict drow, const double *restrict wrow,
                               const double *restrict xs, double *restrict acc)
{
    const double *restrict y0 = xs, *restrict y1 = xs + (K > 1 ? n : 0);
    const double *restrict y2 = xs + (K > 2 ? 2 * n : 0), *restrict y3 = xs + (K > 3 ? 3 * n : 0);
    double *restrict a0 = acc, *restrict a1 = acc + (K > 1 ? n : 0);
    double *restrict a2 = acc + (K > 2 ? 2 * n : 0), *restrict a3 = acc + (K > 3 ? 3 * n : 0);
    const double x0 = y0[i], x1 = y1[i], x2 = y2[i], x3 = y3[i];
    double e = 0, g0 = 0, g1 = 0, g2 = 0, g3 = 0;
#pragma omp simd reduction(+ : e, g0, g1, g2, g3)
    for (size_t j = i + 1; j < n; j++) {
        double t0 = x0 - y0[j], t1 = 0, t2 = 0, t3 = 0;
        double s = t0 * t0;
        if (K > 1) {
            t1 = x1 - y1[j];
            s += t1 * t1;
        }
        if (K > 2) {
            t2 = x2 - y2[j];
            s += t2 * t2;
        }
        if (K > 3) {
            t3 = x3 - y3[j];
            s += t3 * t3;
        }
        double d = sqrt(s), del = drow[j];
        double q = del / (d > 0 ? d : 1.0);
        q = d > 0 ? q : 0.0;
        double r = del - d, term, c;
        if (W) {
            double w = wrow[j];
            term = w > 0 ? w * r * r : 0.0;
            c = w > 0 ? w - w * q : 0.0;
        } else {
            term = r * r;
            c = 1.0 - q;
        }
        e += term;
        g0 += c * t0;
        a0[j] -= c * t0;
        if (K > 1) {
            g1 += c * t1;
            a1[j] -= c * t1;
        }
        if (K > 2) {
            g2 += c * t2;
            a2[j] -= c * t2;
        }
        if (K > 3) {
            g3 += c * t3;
            a3[j] -= c * t3;
        }
    }
    a0[i] += g0;
    if (K > 1)
        a1[i] += g1;
    if (K > 2)
        a2[i] += g2;
    if (K > 3)
        a3[i] += g3;
    return e;
}

/* Rows [r0, r1) by row_fixed. */
ALWAYS_INLINE double rows_fixed(const int K, const int W, const stress_problem *p, size_t r0,
                                size_t r1, const double *xs, double *acc)
{
    double e = 0;
    for (size_t i = r0; i < r1; i++)
        e += row_fixed(K, W, i, p->n, p->delta + i * p->ld, W ? p->weight + i * p->ld : NULL, xs,
                       acc);
    return e;
}

/* Row i for any k, in three passes over row buffers: squared distances into dist[j],
 * coefficients c_ij into coef[j] (j > i), then, if acc is not NULL, the gradient
 * terms as row_fixed. Returns the row's stress. */
ALWAYS_INLINE double row_any(const stress_problem *p, size_t i, const double *xs,
                             double *restrict dist, double *restrict coef, double *acc)
{
    const size_t n = p->n;
    const double *restrict drow = p->delta + i * p->ld;
    const double *restrict wrow = p->weight ? p->weight + i * p->ld : NULL;
    memset(dist + i + 1, 0, (n - i - 1) * sizeof *dist);
    for (int c = 0; c < p->k; c++) {
        const double *restrict y = xs + (size_t)c * n;
        const double xi = y[i];
#pragma omp simd
        for (size_t j = i + 1; j < n; j++) {
            double t = xi - y[j];
            dist[j] += t * t;
        }
    }
    double e = 0;
    if (wrow) {
#pragma omp simd reduction(+ : e)
        for (size_t j = i + 1; j < n; j++) {
            double d = sqrt(dist[j]), del = drow[j], w = wrow[j];
            double q = del / (d > 0 ? d : 1.0);
            q = d > 0 ? q : 0.0;
            double r = del - d;
            e += w > 0 ? w * r * r : 0.0;
            coef[j] = w > 0 ? w - w * q : 0.0;
        }
    } else {
#pragma omp simd reduction(+ : e)
        for (size_t j = i + 1; j < n; j++) {
            double d = sqrt(dist[j]), del = drow[j];
            double q = del / (d > 0 ? d : 1.0);
            q = d > 0 ? q : 0.0;
            double r = del - d;
            e += r * r;
            coef[j] = 1.0 - q;
        }
    }
    for (int c = 0; acc && c < p->k; c++) {
        const double *restrict y = xs + (size_t)c * n;
        double *restrict a = acc + (size_t)c * n;
        const double xi = y[i];
        double g = 0;
#pragma omp simd reduction(+ : g)
        for (size_t j = i + 1; j < n; j++) {
            double t = xi - y[j];
            g += coef[j] * t;
            a[j] -= coef[j] * t;
        }
        a[i] += g;
    }
    return e;
}

/* ---- the kernels ---------------------------------------------------------------------- */

/* Block b of the fused pass: its stress into partial[b], its gradient sums into its
 * accumulator. */
KERNEL_CLONES static void fused_block(stress_workspace *ws, int b)
{
    const stress_problem *p = &ws->p;
    const size_t n = p->n, r0 = ws->start[b], r1 = ws->start[b + 1];
    double *acc = ws->acc + (size_t)b * (size_t)p->k * n;
    memset(acc, 0, (size_t)p->k * n * sizeof *acc);
    double e = 0;
    if (ws->fixed) {
        const int w = p->weight != NULL;
        switch (p->k * 2 + w) {
        case 2: e = rows_fixed(1, 0, p, r0, r1, ws->xs, acc); break;
        case 3: e = rows_fixed(1, 1, p, r0, r1, ws->xs, acc); break;
        case 4: e = rows_fixed(2, 0, p, r0, r1, ws->xs, acc); break;
        case 5: e = rows_fixed(2, 1, p, r0, r1, ws->xs, acc); break;
        case 6: e = rows_fixed(3, 0, p, r0, r1, ws->xs, acc); break;
        case 7: e = rows_fixed(3, 1, p, r0, r1, ws->xs, acc); break;
        case 8: e = rows_fixed(4, 0, p, r0, r1, ws->xs, acc); break;
        default: e = rows_fixed(4, 1, p, r0, r1, ws->xs, acc); break;
        }
    } else {
        double *dist = ws->rows + (size_t)b * 2 * n, *coef = dist + n;
        for (size_t i = r0; i < r1; i++)
            e += row_any(p, i, ws->xs, dist, coef, acc);
    }
    ws->partial[b] = e;
}

/* grad(j, .) = 2 sum_b acc_b(., j) for j in [j0, j1), in block order. */
static void reduce_gradient(const stress_workspace *ws, double *grad, size_t j0, size_t j1)
{
    const size_t n = ws->p.n, k = (size_t)ws->p.k, block = k * n;
    for (size_t j = j0; j < j1; j++)
        for (size_t c = 0; c < k; c++) {
            const double *a = ws->acc + c * n + j;
            double g = a[0];
            for (int b = 1; b < ws->n_blocks; b++)
                g += a[(size_t)b * block];
            grad[j * k + c] = 2 * g;
        }
}

static double fused_eval(stress_workspace *ws, double *grad)
{
    const int n_blocks = ws->n_blocks;
    const size_t n = ws->p.n;
    if (n_blocks == 1) {
        fused_block(ws, 0);
        if (grad)
            reduce_gradient(ws, grad, 0, n);
    } else {
#pragma omp parallel num_threads(n_blocks)
        {
#pragma omp for schedule(static, 1)
            for (int b = 0; b < n_blocks; b++)
                fused_block(ws, b);
            if (grad) {
#pragma omp for schedule(static)
                for (size_t j = 0; j < n; j += 64)
                    reduce_gradient(ws, grad, j, j + 64 < n ? j + 64 : n);
            }
        }
    }
    double e = 0;
    for (int b = 0; b < n_blocks; b++)
        e += ws->partial[b];
    return e;
}

/* Block b of the BLAS kernel's pass: the upper triangle of C over its rows. */
KERNEL_CLONES static void blas_block(stress_workspace *ws, int b)
{
    const stress_problem *p = &ws->p;
    const size_t n = p->n;
    double *dist = ws->rows + (size_t)b * 2 * n, e = 0;
    for (size_t i = ws->start[b]; i < ws->start[b + 1]; i++) {
        ws->c[i * n + i] = 0;
        e += row_any(p, i, ws->xs, dist, ws->c + i * n, NULL);
    }
    ws->partial[b] = e;
}

static double blas_eval(stress_workspace *ws, const double *x, double *grad)
{
    const int n_blocks = ws->n_blocks;
    const size_t n = ws->p.n, k = (size_t)ws->p.k;
    if (n_blocks == 1) {
        blas_block(ws, 0);
    } else {
#pragma omp parallel for num_threads(n_blocks) schedule(static, 1)
        for (int b = 0; b < n_blocks; b++)
            blas_block(ws, b);
    }
    double e = 0;
    for (int b = 0; b < n_blocks; b++)
        e += ws->partial[b];
    if (!grad)
        return e;
    for (size_t i = 0; i < n; i++) {
        memcpy(ws->xa + i * (k + 1), x + i * k, k * sizeof *x);
        ws->xa[i * (k + 1) + k] = 1.0;
    }
    /* sizes were checked against BLAS's int by stress_check */
    cblas_dsymm(CblasRowMajor, CblasLeft, CblasUpper, (int)n, (int)k + 1, 1.0, ws->c, (int)n,
                ws->xa, (int)k + 1, 0.0, ws->cxa, (int)k + 1);
    for (size_t i = 0; i < n; i++) {
        const double *row = ws->cxa + i * (k + 1);
        for (size_t c = 0; c < k; c++)
            grad[i * k + c] = 2 * (row[k] * x[i * k + c] - row[c]);
    }
    return e;
}

double stress_eval(stress_workspace *ws, const double *x, double *grad)
{
    const size_t n = ws->p.n, k = (size_t)ws->p.k;
    for (size_t i = 0; i < n; i++)
        for (size_t c = 0; c < k; c++)
            ws->xs[c * n + i] = x[i * k + c];
    return ws->kernel == GEOB_KERNEL_BLAS ? blas_eval(ws, x, grad) : fused_eval(ws, grad);
}

double stress_point(const double *y, size_t ldy, const double *delta, const double *weight,
                    size_t m, int k, const double *x, double *grad)
{
    double e = 0, t[16];
    for (int c = 0; grad && c < k; c++)
        grad[c] = 0;
    for (size_t r = 0; r < m; r++) {
        double w = weight ? weight[r] : 1.0;
        if (!(w > 0))
            continue;
        const double *yr = y + r * ldy;
        double s = 0;
        for (int c = 0; c < k; c++) {
            t[c] = x[c] - yr[c];
            s += t[c] * t[c];
        }
        double d = sqrt(s), res = delta[r] - d;
        e += w * res * res;
        if (!grad)
            continue;
        double coef = 2 * w * (1 - (d > 0 ? delta[r] / d : 0.0));
        for (int c = 0; c < k; c++)
            grad[c] += coef * t[c];
    }
    return e;
}

/* ---- the public call ------------------------------------------------------------------ */

geob_status geob_stress(const double *delta, const double *weight, size_t n, size_t ld, int k,
                        const double *x, geob_stress_kernel kernel, int n_threads, double *stress,
                        double *grad)
{
    if (!x || !stress)
        return geob_fail(GEOB_EINVAL, "stress: %s is NULL", x ? "stress" : "x");
    stress_problem p = {.delta = delta, .weight = weight, .n = n, .ld = ld, .k = k};
    double scale;
    stress_workspace *ws = NULL;
    geob_status st;
    if ((st = geob_check_threads(n_threads, "stress")) ||
        (st = stress_check(&p, "stress", &scale)) ||
        (st = stress_workspace_create(&p, kernel, geob_threads_resolve(n_threads), 0, &ws)))
        return st;
    *stress = stress_eval(ws, x, grad);
    stress_workspace_free(ws);
    return GEOB_OK;
}
