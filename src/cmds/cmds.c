/*
 * Classical multidimensional scaling (Torgerson-Gower; Borg & Groenen, "Modern
 * Multidimensional Scaling", 2nd ed., chapter 12, eqs. 12.7-12.9): with D2 the squared
 * dissimilarities and J = I - 1 1^T / n, the matrix B = -1/2 J D2 J is the Gram matrix
 * of centred points whenever the dissimilarities are Euclidean; its k largest
 * eigenpairs give X = V Lambda^1/2 (negative eigenvalues clamped to 0).
 *
 * B is formed once, in O(n^2) time, by double centring with the row means r and the
 * grand mean m of D2: b_ij = -1/2 (d2_ij - r_i - r_j + m); only the upper triangle of
 * the row-major B is written (the lower triangle of the column-major matrix LAPACK and
 * BLAS see: the two are the same matrix). geob_cmds() embeds the groups that infinite
 * dissimilarities (different components) separate one by one and lays them apart
 * (cmds_by_group); cmds_run() itself replaces infinite entries by twice the largest
 * finite one.
 *
 * The top k eigenpairs, two ways:
 * - DSYEVR: LAPACK's MRRR solver, range 'I' (il = n-k+1 .. n): tridiagonalisation,
 *   O(n^3) (4/3 n^3 flops), then O(n k) per vector and the back-transformation.
 * - SUBSPACE: block subspace iteration with Rayleigh-Ritz (Saad, "Numerical Methods
 *   for Large Eigenvalue Problems", 2nd ed., section 5.2, algorithm 5.3): Q n by p
 *   orthonormal, p = k + 8; per iteration Z = B Q (dsymm, 2 n^2 p flops), the p by p
 *   H = Q^T Z, its eigenpairs (dsyevr) H U = U Theta, and Q = qr(Z U) (Householder:
 *   dgeqrf + dorgqr, safe when B has rank below p, as exact Euclidean data do). It
 *   stops when each of the top k Ritz values moves by less than 1e-13 times the
 *   largest; the Ritz values then have about that accuracy and the vectors about its
 *   square root relative to the spectral gap (Saad, theorem 5.3: values converge
 *   twice as fast). The iteration converges like (|lambda_{p+1}| / lambda_k)^t, where
 *   lambda_{p+1} is the largest in magnitude of the rest, negative ones included.
 *   The start is seeded (splitmix64), so results repeat exactly.
 *   The cap on iterations is about what one DSYEVR costs: max(50, n / 80) (an
 *   iteration reads B once; DSYEVR costs 35-55 iterations at n = 300-4000 on the
 *   project's machine, bench_stress, and grows like n beyond). From the moves of
 *   the Ritz values over the last 4 iterations the rate is estimated after 8; a run
 *   that will not converge within the cap stops then, and one that reaches the cap
 *   stops there: DSYEVR finishes either, so
 *   SUBSPACE always returns converged eigenpairs, at worst for about twice DSYEVR's
 *   cost (1.2-1.6x measured on a noise-bulk spectrum).
 * Each eigenvector's sign is fixed (its largest-magnitude entry is positive, the
 * first of equal ones), so that both paths give the same X for simple eigenvalues.
 *
 * Memory: B (8 n^2 bytes) plus O(n k) (DSYEVR) or O(n p) (SUBSPACE); LAPACK's work
 * arrays are queried and allocated here, so that allocation failures are ours to
 * report. Invariants: x, eigenvalues are written only on success.
 */
#include "cmds/cmds.h"

#include <cblas.h>
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

/* The convergence rate of the subspace iteration is estimated over this many
 * iterations, once twice as many have run. */
enum { SUBSPACE_RATE_SPAN = 4 };

/* The seed of the subspace start: any fixed value; fixed so that runs repeat. */
#define SUBSPACE_SEED 0x5eed0c3d5ull

double cmds_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-52 - 1.0;
}

/* Checks the entries and finds the largest finite one (0 if none is positive). */
static geob_status check_delta(const double *delta, size_t n, size_t ld, double *largest)
{
    double big = 0;
    for (size_t i = 0; i < n; i++) {
        const double *row = delta + i * ld;
        for (size_t j = 0; j < n; j++) {
            double v = row[j];
            if (isnan(v))
                return geob_fail(GEOB_EINVAL, "cmds: delta(%zu, %zu) is NaN", i, j);
            if (v < 0)
                return geob_fail(GEOB_EINVAL, "cmds: delta(%zu, %zu) = %g is negative", i, j, v);
            if (v != INFINITY && v > big)
                big = v;
        }
        if (row[i] != 0)
            return geob_fail(GEOB_EINVAL, "cmds: delta(%zu, %zu) = %g on the diagonal, must be 0",
                             i, i, row[i]);
    }
    size_t r, c;
    if (geob_find_asymmetry(delta, n, ld, &r, &c))
        return geob_fail(GEOB_EINVAL,
                         "cmds: delta is not symmetric: delta(%zu, %zu) = %.17g but "
                         "delta(%zu, %zu) = %.17g",
                         r, c, delta[r * ld + c], c, r, delta[c * ld + r]);
    /* the squares of 2 * big, summed over a row, must stay finite */
    if (!(4.0 * big * big * (double)n < DBL_MAX))
        return geob_fail(GEOB_EINVAL,
                         "cmds: the largest dissimilarity, %g, is too large to "
                         "square",
                         big);
    *largest = big;
    return GEOB_OK;
}

/* B = -1/2 J D2 J into the upper triangle of the row-major n by n b (from the upper
 * triangle of delta), infinite entries replaced by `far`. O(n^2), one pass to square
 * and sum rows, one to centre. */
static void double_centre(const double *delta, size_t n, size_t ld, double far, double *b,
                          double *mean)
{
    memset(mean, 0, n * sizeof *mean);
    for (size_t i = 0; i < n; i++) {
        const double *src = delta + i * ld;
        double *dst = b + i * n;
        double row_sum = 0;
        dst[i] = 0;
        for (size_t j = i + 1; j < n; j++) {
            double v = src[j] == INFINITY ? far : src[j];
            double v2 = v * v;
            dst[j] = v2;
            row_sum += v2;
            mean[j] += v2; /* the lower triangle's share of row j */
        }
        mean[i] += row_sum;
    }
    double grand = 0;
    for (size_t i = 0; i < n; i++) {
        mean[i] /= (double)n;
        grand += mean[i];
    }
    grand /= (double)n;
    for (size_t i = 0; i < n; i++) {
        double *dst = b + i * n;
        double ri = mean[i] - grand;
        for (size_t j = i; j < n; j++)
            dst[j] = -0.5 * (dst[j] - ri - mean[j]);
    }
}

/* x (n by k, row-major) and the eigenvalues from k eigenpairs, descending: vectors
 * column-major, column c at vec + c * ldv. Fixes each vector's sign. */
static void write_result(const double *vec, size_t ldv, const double *theta, size_t n, int k,
                         double *x, double *eigenvalues)
{
    for (int c = 0; c < k; c++) {
        const double *v = vec + (size_t)c * ldv;
        size_t top = 0;
        for (size_t i = 1; i < n; i++)
            if (fabs(v[i]) > fabs(v[top]))
                top = i;
        double scale = sqrt(fmax(theta[c], 0.0)) * (v[top] < 0 ? -1.0 : 1.0);
        for (size_t i = 0; i < n; i++)
            x[i * (size_t)k + (size_t)c] = scale * v[i];
        if (eigenvalues)
            eigenvalues[c] = theta[c];
    }
}

static geob_status lapack_failed(const char *routine, lapack_int info)
{
    return geob_fail(GEOB_EINVAL, "cmds: LAPACK %s failed (info = %d)", routine, (int)info);
}

/* The top k eigenpairs of the symmetric b (n by n; its column-major lower triangle is
 * read and destroyed) by DSYEVR: theta descending (k), vec column-major n by k. */
static geob_status top_dsyevr(double *b, int n, int k, double *theta, double *vec)
{
    geob_status st = GEOB_OK;
    double *w = NULL, *z = NULL, *work = NULL;
    lapack_int *iwork = NULL, *isuppz = NULL;
    lapack_int m = 0, info, iwork_size = 0;
    double work_size = 0;

    info = LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'I', 'L', n, b, n, 0.0, 0.0, n - k + 1, n,
                               0.0, &m, NULL, NULL, n, NULL, &work_size, -1, &iwork_size, -1);
    if (info)
        return lapack_failed("dsyevr (workspace query)", info);
    size_t lwork = (size_t)work_size, liwork = (size_t)iwork_size;
    int lwork_int;
    if (!geob_blas_int(lwork, &lwork_int))
        return geob_fail(GEOB_ELIMIT, "cmds: LAPACK wants %zu doubles of workspace", lwork);
    if (!(w = geob_alloc_array((size_t)n, sizeof *w)) ||
        !(z = geob_alloc_array((size_t)n * (size_t)k, sizeof *z)) ||
        !(work = geob_alloc_array(lwork, sizeof *work)) ||
        !(iwork = geob_alloc_array(liwork, sizeof *iwork)) ||
        !(isuppz = geob_alloc_array(2 * (size_t)k, sizeof *isuppz))) {
        st = geob_fail(GEOB_ENOMEM, "cmds: no memory for the eigensolver's workspace (n = %d)", n);
        goto done;
    }
    info =
        LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'I', 'L', n, b, n, 0.0, 0.0, n - k + 1, n, 0.0,
                            &m, w, z, n, isuppz, work, lwork_int, iwork, (lapack_int)liwork);
    if (info || m != k) {
        st = lapack_failed("dsyevr", info ? info : -1);
        goto done;
    }
    for (int c = 0; c < k; c++) { /* ascending to descending */
        theta[c] = w[k - 1 - c];
        memcpy(vec + (size_t)c * (size_t)n, z + (size_t)(k - 1 - c) * (size_t)n,
               (size_t)n * sizeof *vec);
    }
done:
    GEOB_FREE_ALL(isuppz, iwork, work, z, w);
    return st;
}

/* Scratch of the subspace iteration: column-major n by p blocks, p by p matrices. */
typedef struct subspace {
    int n, p;
    double *q, *z, *h, *u, *ritz, *tau, *work;
    lapack_int *iwork, *isuppz;
    int lwork, liwork;
} subspace;

static void subspace_release(subspace *s)
{
    GEOB_FREE_ALL(s->q, s->z, s->h, s->u, s->ritz, s->tau, s->work, s->iwork, s->isuppz);
}

/* Allocates the scratch, with LAPACK's workspace for the QR of n by p and the
 * eigenpairs of p by p. */
static geob_status subspace_prepare(subspace *s, int n, int p)
{
    *s = (subspace){.n = n, .p = p};
    double q_geqrf = 0, q_orgqr = 0, q_syevr = 0;
    lapack_int q_iwork = 0, m = 0, info;
    size_t np = (size_t)n * (size_t)p, pp = (size_t)p * (size_t)p;
    double dummy = 0;
    if ((info = LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, n, p, &dummy, n, &dummy, &q_geqrf, -1)) ||
        (info = LAPACKE_dorgqr_work(LAPACK_COL_MAJOR, n, p, p, &dummy, n, &dummy, &q_orgqr, -1)) ||
        (info = LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'A', 'U', p, &dummy, p, 0.0, 0.0, 0, 0,
                                    0.0, &m, NULL, NULL, p, NULL, &q_syevr, -1, &q_iwork, -1)))
        return lapack_failed("workspace query", info);
    double most = fmax(q_geqrf, fmax(q_orgqr, q_syevr));
    s->lwork = (int)most;
    s->liwork = (int)q_iwork;
    if (!(s->q = geob_alloc_array(np, sizeof(double))) ||
        !(s->z = geob_alloc_array(np, sizeof(double))) ||
        !(s->h = geob_alloc_array(pp, sizeof(double))) ||
        !(s->u = geob_alloc_array(pp, sizeof(double))) ||
        !(s->ritz = geob_alloc_array((size_t)p, sizeof(double))) ||
        !(s->tau = geob_alloc_array((size_t)p, sizeof(double))) ||
        !(s->work = geob_alloc_array((size_t)s->lwork, sizeof(double))) ||
        !(s->iwork = geob_alloc_array((size_t)s->liwork, sizeof(lapack_int))) ||
        !(s->isuppz = geob_alloc_array(2 * (size_t)p, sizeof(lapack_int)))) {
        subspace_release(s);
        return geob_fail(GEOB_ENOMEM,
                         "cmds: no memory for the subspace iteration (n = %d, "
                         "block %d)",
                         n, p);
    }
    return GEOB_OK;
}

/* Replaces the n by p block `a` (column-major) by an orthonormal basis of its span. */
static geob_status orthonormalise(subspace *s, double *a)
{
    lapack_int info =
        LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, s->n, s->p, a, s->n, s->tau, s->work, s->lwork);
    if (!info)
        info = LAPACKE_dorgqr_work(LAPACK_COL_MAJOR, s->n, s->p, s->p, a, s->n, s->tau, s->work,
                                   s->lwork);
    return info ? lapack_failed("dgeqrf/dorgqr", info) : GEOB_OK;
}

/* Ritz pairs of the span of s->q, with s->z = B s->q: s->ritz descending, s->u the
 * p by p (column-major) eigenvectors of H = Q^T Z in the same order. */
static geob_status rayleigh_ritz(subspace *s)
{
    int p = s->p;
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, p, p, s->n, 1.0, s->q, s->n, s->z, s->n,
                0.0, s->h, p);
    lapack_int m = 0;
    lapack_int info =
        LAPACKE_dsyevr_work(LAPACK_COL_MAJOR, 'V', 'A', 'U', p, s->h, p, 0.0, 0.0, 0, 0, 0.0, &m,
                            s->tau, s->u, p, s->isuppz, s->work, s->lwork, s->iwork, s->liwork);
    if (info || m != p)
        return lapack_failed("dsyevr (Rayleigh-Ritz)", info ? info : -1);
    /* ascending to descending: values into ritz, vectors reversed in place */
    for (int c = 0; c < p; c++)
        s->ritz[c] = s->tau[p - 1 - c];
    for (int c = 0; c < p / 2; c++) {
        double *a = s->u + (size_t)c * (size_t)p, *b = s->u + (size_t)(p - 1 - c) * (size_t)p;
        for (int i = 0; i < p; i++) {
            double t = a[i];
            a[i] = b[i];
            b[i] = t;
        }
    }
    return GEOB_OK;
}

/* The top k eigenpairs of b (lower triangle of the column-major n by n) by subspace
 * iteration; *converged = 0 if the cap came first (outputs then unset). */
static geob_status top_subspace(const double *b, int n, int k, double *theta, double *vec,
                                cmds_info *info, int *converged)
{
    subspace s;
    int p = info->block;
    geob_status st = subspace_prepare(&s, n, p);
    if (st)
        return st;
    double *prev = NULL;
    if (!(prev = geob_alloc_array((size_t)k, sizeof *prev))) {
        st = geob_fail(GEOB_ENOMEM, "cmds: no memory for the Ritz values");
        goto done;
    }
    uint64_t seed = SUBSPACE_SEED;
    size_t np = (size_t)n * (size_t)p;
    for (size_t i = 0; i < np; i++)
        s.q[i] = cmds_random(&seed);
    if ((st = orthonormalise(&s, s.q)))
        goto done;

    *converged = 0;
    double change[SUBSPACE_RATE_SPAN + 1] = {0}; /* the last moves, newest first */
    for (int it = 1; it <= info->iteration_cap; it++) {
        cblas_dsymm(CblasColMajor, CblasLeft, CblasLower, n, p, 1.0, b, n, s.q, n, 0.0, s.z, n);
        info->iterations = it;
        if ((st = rayleigh_ritz(&s)))
            goto done;
        /* the largest move of the top k Ritz values, relative to the largest */
        double scale = fabs(s.ritz[0]), moved = it == 1 ? INFINITY : 0;
        for (int c = 0; c < k && it > 1; c++)
            moved = fmax(moved, fabs(s.ritz[c] - prev[c]) / scale);
        memcpy(prev, s.ritz, (size_t)k * sizeof *prev);
        memmove(change + 1, change, SUBSPACE_RATE_SPAN * sizeof *change);
        change[0] = moved;
        if (!(moved < CMDS_SUBSPACE_TOL) && it > 2 * SUBSPACE_RATE_SPAN) {
            /* the moves shrink geometrically: if they will not reach the tolerance
             * within the cap, DSYEVR now is cheaper than the rest of the cap first */
            double rate = pow(moved / change[SUBSPACE_RATE_SPAN], 1.0 / SUBSPACE_RATE_SPAN);
            double needed = it + log(CMDS_SUBSPACE_TOL / moved) / log(rate);
            if (!(rate < 1) || needed > info->iteration_cap)
                break;
        }
        if (moved < CMDS_SUBSPACE_TOL) {
            /* the Ritz vectors Q U, the first k of them */
            cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, k, p, 1.0, s.q, n, s.u, p,
                        0.0, vec, n);
            memcpy(theta, s.ritz, (size_t)k * sizeof *theta);
            *converged = 1;
            break;
        }
        /* Q = qr(B Q U): B times the Ritz vectors, in their order */
        cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, p, p, 1.0, s.z, n, s.u, p, 0.0,
                    s.q, n);
        if ((st = orthonormalise(&s, s.q)))
            goto done;
    }
done:
    geob_free(prev);
    subspace_release(&s);
    return st;
}

/* The iteration cap: about one DSYEVR's worth of products with B (see the file
 * comment). */
static int subspace_cap(size_t n)
{
    size_t cap = n / 80;
    return cap < 50 ? 50 : cap > 100000 ? 100000 : (int)cap;
}

/*
 * The crossover of GEOB_CMDS_AUTO, CMDS_AUTO_CROSSOVER = 300 (cmds.h), measured by
 * bench_stress on this project's 2-core machine (best of 3, B formed each time):
 * - geodesics of farthest-point samples on spot.ply (a fast-decaying spectrum, as
 *   meshes give): SUBSPACE converges in 8-17 iterations and is faster from n = 100
 *   (k = 3) and n = 200 (k = 5): 1.5-2.6x at n = 300, 2-4x at n = 1000, 4.5-6x at
 *   n = 4000 (0.38-0.47 s against 2.1-2.3 s), eigenvalues equal to 1e-14;
 * - a worst case, eigenvalues 4.. in a noise bulk (k = 5): SUBSPACE gives up after 9
 *   iterations and costs 1.2-1.6x DSYEVR below n = 2000 (a few ms at n = 300).
 * From n = 300 the typical gain outweighs the worst case's loss; below it both take
 * under 4 ms.
 */
/* Everything about the call but the entries; nothing is read. */
static geob_status check_arguments(const double *delta, size_t n, size_t ld, int k,
                                   geob_cmds_method method, const double *x)
{
    if (!delta || !x)
        return geob_fail(GEOB_EINVAL, "cmds: %s is NULL", delta ? "x" : "delta");
    if (n < 2)
        return geob_fail(GEOB_EINVAL, "cmds: n = %zu, must be at least 2", n);
    if (ld < n)
        return geob_fail(GEOB_EINVAL, "cmds: ld = %zu is less than n = %zu", ld, n);
    if (k < 1 || k > 16 || (size_t)k >= n)
        return geob_fail(GEOB_EINVAL, "cmds: k = %d, must be 1..16 and less than n = %zu", k, n);
    if (method != GEOB_CMDS_AUTO && method != GEOB_CMDS_DSYEVR && method != GEOB_CMDS_SUBSPACE)
        return geob_fail(GEOB_EINVAL,
                         "cmds: method = %d, must be GEOB_CMDS_AUTO, "
                         "GEOB_CMDS_DSYEVR or GEOB_CMDS_SUBSPACE",
                         (int)method);
    size_t cells, span;
    int n_int;
    if (!geob_blas_int(n, &n_int) || !geob_mul_ok(n, n, &cells) || !geob_mul_ok(n, ld, &span))
        return geob_fail(GEOB_ELIMIT, "cmds: n = %zu is too large for LAPACK's integers", n);
    return GEOB_OK;
}

geob_status cmds_run(const double *delta, size_t n, size_t ld, int k, geob_cmds_method method,
                     double *x, double *eigenvalues, cmds_info *info)
{
    geob_status st = GEOB_OK;
    double *b = NULL, *mean = NULL, *theta = NULL, *vec = NULL;
    cmds_info local = {0};
    int n_int;

    if ((st = check_arguments(delta, n, ld, k, method, x)))
        return st;
    size_t cells = n * n; /* checked by check_arguments */
    n_int = (int)n;

    double big = 0;
    if ((st = check_delta(delta, n, ld, &big)))
        return st;
    if (!(b = geob_alloc_array(cells, sizeof *b)) || !(mean = geob_alloc_array(n, sizeof *mean)) ||
        !(theta = geob_alloc_array((size_t)k, sizeof *theta)) ||
        !(vec = geob_alloc_array(n * (size_t)k, sizeof *vec))) {
        st = geob_fail(GEOB_ENOMEM, "cmds: no memory for the %zu x %zu matrix B", n, n);
        goto done;
    }
    /* 2 x the largest finite dissimilarity places components apart; with none, any
     * positive length does */
    double_centre(delta, n, ld, big > 0 ? 2 * big : 1.0, b, mean);

    local.block = n_int < k + CMDS_SUBSPACE_EXTRA ? n_int : k + CMDS_SUBSPACE_EXTRA;
    local.iteration_cap = subspace_cap(n);
    if (method == GEOB_CMDS_AUTO)
        method = n < CMDS_AUTO_CROSSOVER ? GEOB_CMDS_DSYEVR : GEOB_CMDS_SUBSPACE;
    if (method == GEOB_CMDS_SUBSPACE && local.block < n_int) {
        int converged = 0;
        local.method = GEOB_CMDS_SUBSPACE;
        if ((st = top_subspace(b, n_int, k, theta, vec, &local, &converged)))
            goto done;
        if (converged)
            goto write;
        local.fell_back = 1;
    }
    /* a block as large as B: the full solver is the cheaper one */
    local.method = GEOB_CMDS_DSYEVR;
    if ((st = top_dsyevr(b, n_int, k, theta, vec)))
        goto done;
write:
    write_result(vec, n, theta, n, k, x, eigenvalues);
    if (info)
        *info = local;
done:
    GEOB_FREE_ALL(vec, theta, mean, b);
    return st;
}

/* Union-find root with path halving. */
static size_t group_root(size_t *parent, size_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

/*
 * Samples joined by finite dissimilarities form groups (the mesh's components): each
 * group is embedded on its own, so that its geometry is kept, and the groups are laid
 * side by side along the first axis, a largest finite dissimilarity apart (where they
 * sit relative to each other is arbitrary: least-squares MDS gives the pairs between
 * them weight 0). A group of one sample sits at its slot's origin. eigenvalues: those
 * of the largest group (0 beyond its size).
 */
static geob_status cmds_by_group(const double *delta, size_t n, size_t ld, int k,
                                 geob_cmds_method method, double big, double *x,
                                 double *eigenvalues)
{
    geob_status st = GEOB_OK;
    size_t *parent = geob_alloc_array(n, sizeof *parent);
    size_t *members = geob_alloc_array(n, sizeof *members);
    double *sub = geob_alloc_array(n, n * sizeof *sub);
    double *y = geob_alloc_array(n, (size_t)k * sizeof *y);
    if (!parent || !members || !sub || !y) {
        st = geob_fail(GEOB_ENOMEM, "cmds: no memory to embed the components apart");
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        parent[i] = i;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++)
            if (delta[i * ld + j] != INFINITY) {
                size_t a = group_root(parent, i), b = group_root(parent, j);
                if (a != b)
                    parent[a < b ? b : a] = a < b ? a : b;
            }
    size_t largest = 0;
    for (size_t r = 0; r < n; r++) { /* find the largest group, for the eigenvalues */
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
            m += group_root(parent, i) == r;
        largest = m > largest ? m : largest;
    }
    if (eigenvalues)
        for (int c = 0; c < k; c++)
            eigenvalues[c] = 0;
    double gap = big > 0 ? big : 1.0, next = 0; /* where the next group starts on axis 0 */
    bool eigen_done = false;
    for (size_t r = 0; r < n; r++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
            if (group_root(parent, i) == r)
                members[m++] = i;
        if (m == 0)
            continue;
        int kk = (size_t)k < m ? k : (int)m - 1;
        double ev[16] = {0};
        if (kk >= 1) {
            for (size_t a = 0; a < m; a++)
                for (size_t b = 0; b < m; b++)
                    sub[a * m + b] = delta[members[a] * ld + members[b]];
            if ((st = cmds_run(sub, m, m, kk, method, y, ev, NULL)))
                goto done;
        }
        double lo = INFINITY, hi = -INFINITY;
        for (size_t a = 0; a < m; a++) {
            double v = kk >= 1 ? y[a * (size_t)kk] : 0.0;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        for (size_t a = 0; a < m; a++) {
            double *row = x + members[a] * (size_t)k;
            for (int c = 0; c < k; c++)
                row[c] = c < kk ? y[a * (size_t)kk + (size_t)c] : 0.0;
            row[0] += next - lo;
        }
        next += (hi - lo) + gap;
        if (eigenvalues && m == largest && !eigen_done) {
            for (int c = 0; c < kk; c++)
                eigenvalues[c] = ev[c];
            eigen_done = true;
        }
    }
done:
    GEOB_FREE_ALL(parent, members, sub, y);
    return st;
}

geob_status geob_cmds(const double *delta, size_t n, size_t ld, int k, geob_cmds_method method,
                      double *x, double *eigenvalues)
{
    geob_status st;
    double big = 0;
    if ((st = check_arguments(delta, n, ld, k, method, x)) ||
        (st = check_delta(delta, n, ld, &big)))
        return st;
    bool split = false;
    for (size_t i = 0; i < n && !split; i++)
        for (size_t j = i + 1; j < n && !split; j++)
            split = delta[i * ld + j] == INFINITY;
    if (!split)
        return cmds_run(delta, n, ld, k, method, x, eigenvalues, NULL);
    return cmds_by_group(delta, n, ld, k, method, big, x, eigenvalues);
}
