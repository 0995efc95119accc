/*
 * Out-of-sample insertion (Wuhrer et al., section 4.2): a vertex that is not a sample
 * is placed in the canonical form's R^k by minimising its own stress against the
 * embedded samples, sum_r w_r (delta_r - |x - x_r|)^2, with libLBFGS (lsmds_lbfgs on
 * stress_point), the samples staying where they are.
 *
 * Starts: Gower's add-a-point formula, the least-squares solution of the linearised
 * problem x . x_r = (|x_r|^2 - delta_r^2 - mean_s |x_s|^2 + mean_s delta_s^2) / 2 on
 * centred coordinates (Gower 1968), and the nearest sample; each is minimised and the
 * lower stress kept.
 *
 * For a form, every vertex is inserted once at build time against its nearest samples
 * (the marches of the dissimilarity store give them), so that an estimate from one
 * vertex to all others needs no march per vertex.
 * Cost: per point, a few dozen evaluations of O(m k).
 */
#include "form/form.h"

#include "lsmds/lsmds.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* Insertion stops when an iteration lowers the point's stress by less than
 * INSERT_REL_TOL of it, or its gradient falls below INSERT_GRAD_TOL sqrt(sum_r w_r
 * delta_r^2). Measured on the forms of the two shipped meshes (500 samples in R^3,
 * every vertex inserted; positions against a run to 1e-15, in units of the median
 * distance between samples): 1e-10 is off by at most 2.6e-7 (demosthenes) and 1.1e-5
 * (makehuman); 1e-8 and 1e-6 stop a few makehuman vertices early on a plateau, 0.18
 * and 0.19 away, and save under 0.1 s of a 13 s build. */
#define INSERT_REL_TOL 1e-10
#define INSERT_GRAD_TOL 1e-10
/* A guard that does not bind: on those forms no vertex took more than 13
 * (demosthenes) or 42 (makehuman) iterations, even to 1e-15. */
#define INSERT_MAX_ITER 200
/* Gower's start needs the samples' centred Gram matrix inverted; a pivot that is not
 * above this (0, underflow, NaN) means the samples lie on a flat of fewer than k
 * dimensions, and the nearest-sample start is used alone. */
#define GOWER_MIN_PIVOT 1e-300

typedef struct point_problem {
    const double *anchors; /* m by k, leading dimension ldy */
    size_t ldy;
    const double *delta, *weight;
    size_t m;
    int k;
} point_problem;

static double point_stress(void *ctx, const double *x, double *grad)
{
    const point_problem *p = ctx;
    return stress_point(p->anchors, p->ldy, p->delta, p->weight, p->m, p->k, x, grad);
}

/* Minimise the point's stress from x in place; the final stress. scratch: 2k. */
static double minimise_point(const point_problem *p, double *scratch, double *x)
{
    double scale = 0;
    for (size_t r = 0; r < p->m; r++)
        if (p->weight[r] > 0)
            scale += p->weight[r] * p->delta[r] * p->delta[r];
    stress_rules rules = {.rel_tol = INSERT_REL_TOL,
                          .grad_stop = INSERT_GRAD_TOL * sqrt(scale),
                          .max_iter = INSERT_MAX_ITER,
                          .stage = GEOB_STAGE_QUERY,
                          .who = "insertion"};
    stress_outcome out;
    if (lsmds_lbfgs(point_stress, (void *)p, (size_t)p->k, &rules, scratch, x, &out) != GEOB_OK)
        return point_stress((void *)p, x, scratch);
    return out.stress;
}

geob_status form_gower_prepare(const double *coords, size_t n, int k, form_gower *g)
{
    memset(g, 0, sizeof *g);
    g->k = k;
    double gram[FORM_MAX_DIM * FORM_MAX_DIM] = {0};
    for (size_t r = 0; r < n; r++)
        for (int a = 0; a < k; a++)
            g->mean[a] += coords[r * (size_t)k + a] / (double)n;
    for (size_t r = 0; r < n; r++) {
        double c[FORM_MAX_DIM], norm2 = 0;
        for (int a = 0; a < k; a++) {
            c[a] = coords[r * (size_t)k + a] - g->mean[a];
            norm2 += c[a] * c[a];
        }
        g->mean_norm2 += norm2 / (double)n;
        for (int a = 0; a < k; a++)
            for (int b = 0; b < k; b++)
                gram[a * k + b] += c[a] * c[b];
    }
    /* invert the k by k Gram matrix by Gauss-Jordan with partial pivoting */
    double aug[FORM_MAX_DIM * 2 * FORM_MAX_DIM];
    for (int a = 0; a < k; a++)
        for (int b = 0; b < 2 * k; b++)
            aug[a * 2 * k + b] = b < k ? gram[a * k + b] : (b - k == a);
    for (int c = 0; c < k; c++) {
        int piv = c;
        for (int r = c + 1; r < k; r++)
            if (fabs(aug[r * 2 * k + c]) > fabs(aug[piv * 2 * k + c]))
                piv = r;
        if (!(fabs(aug[piv * 2 * k + c]) > GOWER_MIN_PIVOT)) {
            g->usable = false;
            return GEOB_OK;
        }
        for (int b = 0; b < 2 * k; b++) {
            double t = aug[c * 2 * k + b];
            aug[c * 2 * k + b] = aug[piv * 2 * k + b];
            aug[piv * 2 * k + b] = t;
        }
        double d = aug[c * 2 * k + c];
        for (int b = 0; b < 2 * k; b++)
            aug[c * 2 * k + b] /= d;
        for (int r = 0; r < k; r++)
            if (r != c) {
                double f = aug[r * 2 * k + c];
                for (int b = 0; b < 2 * k; b++)
                    aug[r * 2 * k + b] -= f * aug[c * 2 * k + b];
            }
    }
    for (int a = 0; a < k; a++)
        for (int b = 0; b < k; b++)
            g->gram_inv[a * k + b] = aug[a * 2 * k + k + b];
    g->usable = true;
    return GEOB_OK;
}

/* Gower's point from the distances to all n samples (those with w = 0 count as well
 * where finite); false if it is not defined. */
static bool gower_point(const form_gower *g, const double *coords, size_t n, const double *delta,
                        double *x)
{
    int k = g->k;
    double mean_d2 = 0, rhs[FORM_MAX_DIM] = {0};
    for (size_t r = 0; r < n; r++) {
        if (!isfinite(delta[r]))
            return false;
        mean_d2 += delta[r] * delta[r] / (double)n;
    }
    for (size_t r = 0; r < n; r++) {
        double c[FORM_MAX_DIM], norm2 = 0;
        for (int a = 0; a < k; a++) {
            c[a] = coords[r * (size_t)k + a] - g->mean[a];
            norm2 += c[a] * c[a];
        }
        double b = 0.5 * (norm2 - delta[r] * delta[r] - g->mean_norm2 + mean_d2);
        for (int a = 0; a < k; a++)
            rhs[a] += c[a] * b;
    }
    for (int a = 0; a < k; a++) {
        x[a] = g->mean[a];
        for (int b = 0; b < k; b++)
            x[a] += g->gram_inv[a * k + b] * rhs[b];
    }
    return true;
}

double form_insert_point(const geob_form *form, const form_gower *gower, const double *delta,
                         const double *weight, double *scratch, double *x)
{
    int k = form->dim;
    size_t n = form->n_samples;
    point_problem p = {.anchors = form->coords,
                       .ldy = (size_t)k,
                       .delta = delta,
                       .weight = weight,
                       .m = n,
                       .k = k};
    size_t nearest = n;
    for (size_t r = 0; r < n; r++)
        if (isfinite(delta[r]) && (nearest == n || delta[r] < delta[nearest]))
            nearest = r;
    if (nearest == n) {
        for (int a = 0; a < k; a++)
            x[a] = NAN; /* no sample reachable */
        return NAN;
    }
    double from_nearest[FORM_MAX_DIM], from_gower[FORM_MAX_DIM];
    memcpy(from_nearest, form->coords + nearest * (size_t)k, (size_t)k * sizeof *x);
    double e_nearest = minimise_point(&p, scratch, from_nearest);
    if (gower && gower->usable && gower_point(gower, form->coords, n, delta, from_gower)) {
        double e_gower = minimise_point(&p, scratch, from_gower);
        if (e_gower < e_nearest) {
            memcpy(x, from_gower, (size_t)k * sizeof *x);
            return e_gower;
        }
    }
    memcpy(x, from_nearest, (size_t)k * sizeof *x);
    return e_nearest;
}

geob_status form_embed_vertices(geob_form *form, const dissim_knn *knn, int n_threads)
{
    return form_embed_vertex_range(form, knn, 0, form->mesh->n_verts, n_threads);
}

geob_status form_embed_vertex_range(geob_form *form, const dissim_knn *knn, size_t first,
                                    size_t end, int n_threads)
{
    size_t nv = form->mesh->n_verts;
    int k = form->dim, kk = knn->k;
    int threads = geob_threads_resolve(n_threads);
    /* per thread: anchors (kk by k), delta, weight (kk), lbfgs scratch (2k) */
    size_t per = (size_t)kk * (size_t)(k + 2) + 2 * (size_t)k;
    double *scratch = geob_alloc_array((size_t)threads, per * sizeof *scratch);
    uint8_t *is_sample = geob_calloc(nv + 1, 1);
    geob_status st = GEOB_OK;
    if (!scratch || !is_sample ||
        (!form->vertex_coords &&
         !(form->vertex_coords = geob_alloc_array(nv + 1, (size_t)k * sizeof(double))))) {
        st = geob_fail(GEOB_ENOMEM, "form: no memory to embed %zu vertices", nv);
        goto done;
    }
    for (size_t r = 0; r < form->n_samples; r++) {
        is_sample[form->samples[r]] = 1;
        memcpy(form->vertex_coords + form->samples[r] * (size_t)k, form->coords + r * (size_t)k,
               (size_t)k * sizeof(double));
    }
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
    for (size_t v = first; v < end; v++) {
        if (is_sample[v])
            continue;
        int me = 0;
#ifdef _OPENMP
        me = omp_get_thread_num();
#endif
        double *anchors = scratch + (size_t)me * per, *delta = anchors + (size_t)kk * (size_t)k;
        double *weight = delta + kk, *work = weight + kk;
        double *x = form->vertex_coords + v * (size_t)k;
        int m = knn->count[v];
        if (m == 0) {
            for (int a = 0; a < k; a++)
                x[a] = NAN; /* a vertex no face uses: no sample reaches it */
            continue;
        }
        const dissim_neighbor *nb = knn->nb + v * (size_t)kk;
        for (int r = 0; r < m; r++) {
            memcpy(anchors + (size_t)r * (size_t)k, form->coords + nb[r].sample * (size_t)k,
                   (size_t)k * sizeof(double));
            delta[r] = nb[r].delta;
            weight[r] = nb[r].weight;
        }
        point_problem p = {.anchors = anchors,
                           .ldy = (size_t)k,
                           .delta = delta,
                           .weight = weight,
                           .m = (size_t)m,
                           .k = k};
        memcpy(x, anchors, (size_t)k * sizeof(double)); /* from the nearest sample */
        minimise_point(&p, work, x);
    }
done:
    geob_free(scratch);
    geob_free(is_sample);
    return st;
}
