/*
 * Degenerate triangulations whose geodesics are known without a second solver, and the
 * properties every exact geodesic must have on them (test_exact runs a few hundred,
 * bench/bench_exact_props thousands).
 *
 * A sheet is a jittered grid on the unit square whose interior vertices are moved into
 * the defects scans are full of: onto the far edge of one of their faces (a zero-area
 * cap, at the edge's midpoint or anywhere along it), a hair's breadth inside that edge
 * (a sliver), next to a neighbour (a needle) or onto it (twins: duplicate vertices
 * joined by a zero-length edge). No face is turned over, so a flat sheet stays a
 * convex piece of a plane and its geodesics are straight segments. A bumpy sheet has
 * random heights (saddles everywhere) and the same defects in space; there only the
 * properties that hold on every surface are checked.
 */
#ifndef GEOB_TEST_DEGENERATE_H
#define GEOB_TEST_DEGENERATE_H

#include "geobound.h"

typedef enum sheet_defect {
    SHEET_CAP,     /* a vertex on the midpoint of the far edge of one of its faces */
    SHEET_ON_EDGE, /* a vertex anywhere on that edge */
    SHEET_SLIVER,  /* a vertex 1e-9 .. 1e-13 (of the edge) inside that edge */
    SHEET_NEEDLE,  /* a vertex 1e-6 .. 1e-13 (of the edge) from a neighbour */
    SHEET_TWIN,    /* a vertex on a neighbour: a zero-length edge */
    SHEET_DEFECT_COUNT
} sheet_defect;

enum { SHEET_MAX_MOVED = 16 };

typedef struct degenerate_sheet {
    geob_mesh *mesh;  /* NULL when it could not be made */
    int flat;         /* 1: a piece of a plane, placed in space at random */
    double scale;     /* of the unit square */
    double *plane_xy; /* flat sheets: 2 n_verts coordinates in the plane (unscaled) */
    size_t n_defects[SHEET_DEFECT_COUNT];
    geob_id moved[SHEET_MAX_MOVED]; /* the vertices given a defect */
    sheet_defect moved_kind[SHEET_MAX_MOVED];
    geob_id moved_onto[SHEET_MAX_MOVED][2]; /* the edge (or the neighbour, twice) moved to */
    size_t n_moved;
} degenerate_sheet;

/* The sheet of `seed` (reproducible), flat or bumpy, with defects of every kind or, for
 * `only` < SHEET_DEFECT_COUNT, of that kind alone. */
degenerate_sheet shape_degenerate_sheet(uint64_t seed, int flat, sheet_defect only);
void degenerate_sheet_free(degenerate_sheet *sheet);

/* The tolerance of every check, relative to the larger of the distance compared and
 * the sheet's mean edge length (distances between twins are 0). */
#define EXACT_PROPERTY_TOL 1e-12

typedef struct exact_properties {
    size_t n_sources;  /* exact runs, each with every vertex's path traced (counts) */
    size_t n_compared; /* distances compared with a truth or another distance */
    size_t flat;       /* flat sheets: distances off the straight segment */
    size_t symmetry;   /* d(a, b) != d(b, a) */
    size_t triangle;   /* d(a, v) > d(a, b) + d(b, v) */
    size_t path;       /* a traced path (exact_path, or fast marching's trace)
                              shorter than the exact distance */
    size_t failed;     /* calls that failed ("did not arrive", ...) */
    double worst_flat, worst_symmetry, worst_triangle, worst_path; /* relative excess */
    double worst_trace; /* exact_path's length over its distance, less 1 (not a
                              violation: a longer path is still a path) */
    char first[320];    /* the first violation or failure, for a person to read */
} exact_properties;

/* Runs exact geodesics from up to n_sources vertices of the sheet (its moved vertices
 * first, then vertices drawn with `seed`) and adds what it finds to *r. */
void check_exact_properties(const degenerate_sheet *sheet, size_t n_sources, uint64_t seed,
                            exact_properties *r);

/* Violations and failures in r. */
size_t exact_properties_violations(const exact_properties *r);

#endif
