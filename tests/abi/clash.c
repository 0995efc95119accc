/*
 * A program that defines functions named like geobound's internal ones (mesh_copy,
 * fmm_run, stress_eval, query_answer), with other signatures, and uses the library:
 * it links against the static library only if those stay local to it, and each side
 * must then call its own. Built against the installed form of the static library
 * (tests/CMakeLists.txt) and against the installed package (tests/abi/package/).
 */
#include <geobound.h>

#include <math.h>
#include <stdio.h>

int mesh_copy(int x);
int mesh_copy(int x)
{
    return 3 * x;
}
double fmm_run(double x);
double fmm_run(double x)
{
    return x + 0.5;
}
int stress_eval(void);
int stress_eval(void)
{
    return 7;
}
int query_answer(void);
int query_answer(void)
{
    return 11;
}

#define SIDE 6 /* SIDE x SIDE vertices, unit spacing, in the z = 0 plane */

int main(void)
{
    double xyz[SIDE * SIDE * 3];
    geob_id faces[(SIDE - 1) * (SIDE - 1) * 6];
    size_t nf = 0;
    for (int r = 0; r < SIDE; r++)
        for (int c = 0; c < SIDE; c++) {
            double *p = xyz + 3 * (r * SIDE + c);
            p[0] = c, p[1] = r, p[2] = 0;
        }
    for (int r = 0; r + 1 < SIDE; r++)
        for (int c = 0; c + 1 < SIDE; c++) {
            geob_id a = (geob_id)(r * SIDE + c), b = a + 1, d = a + SIDE, e = d + 1;
            geob_id t[6] = {a, b, e, a, e, d};
            for (int k = 0; k < 6; k++)
                faces[nf++] = t[k];
        }
    int bad = 0;
    geob_mesh *mesh = NULL;
    geob_form *form = NULL;
    geob_fmm_workspace *ws = NULL;
    double dist[SIDE * SIDE];
    if (geob_mesh_create(SIDE * SIDE, xyz, nf / 3, faces, NULL, &mesh) ||
        geob_fmm_workspace_create(mesh, &ws) ||
        geob_fmm_distance(mesh, 0, NULL, ws, dist, NULL, NULL)) {
        printf("FAIL: %s\n", geob_errmsg());
        return 1;
    }
    /* along the first row of a plane: the distance is the length of the row */
    printf("fast marching, vertex 0 to %d: %.12g (expected %d)\n", SIDE - 1, dist[SIDE - 1],
           SIDE - 1);
    bad |= fabs(dist[SIDE - 1] - (SIDE - 1)) > 1e-9;

    geob_form_options fo;
    geob_form_options_init(&fo);
    fo.n_samples = 0; /* the mesh is copied into the form (the library's mesh_copy) */
    geob_answer a;
    if (geob_form_build(mesh, &fo, &form) || geob_query_pair(form, 0, SIDE - 1, NULL, NULL, &a)) {
        printf("FAIL: %s\n", geob_errmsg());
        return 1;
    }
    printf("query 0 - %d: estimate %.12g in [%.12g, %.12g]\n", SIDE - 1, a.estimate, a.lower,
           a.upper);
    bad |= fabs(a.estimate - (SIDE - 1)) > 1e-6 || a.lower > a.estimate || a.upper < a.estimate;

    /* and the program's own functions are its own */
    printf("own mesh_copy(2) = %d, fmm_run(1) = %g, stress_eval() = %d, query_answer() = %d\n",
           mesh_copy(2), fmm_run(1), stress_eval(), query_answer());
    bad |= mesh_copy(2) != 6 || fmm_run(1) != 1.5 || stress_eval() != 7 || query_answer() != 11;

    geob_form_free(form);
    geob_fmm_workspace_free(ws);
    geob_mesh_free(mesh);
    printf("%s\n", bad ? "FAIL" : "ok");
    return bad;
}
