/*
 * libFuzzer target for the STL reader (ASCII and binary): parses the input as STL with
 * every check on, keeping invalid meshes and allowing non-manifold ones, and checks
 * what the reader promises: a refusal leaves no mesh and a message; the welding leaves
 * no two vertices at equal finite positions (so never a duplicate-vertex warning). The
 * same input also goes through format detection. Under CTest
 * the target replays tests/fuzz/corpus/stl/ (replay.c).
 */
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh_options options;
    geob_mesh_options_init(&options);
    options.format = GEOB_FORMAT_STL;
    options.keep_invalid = 1;
    options.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_read_buffer(data, size, "fuzz input", &options, &mesh);
    if (st != GEOB_OK && (mesh || !geob_errmsg()[0]))
        abort();
    if (st == GEOB_OK) {
        if (!mesh)
            abort();
        if (geob_mesh_problem_count(mesh, GEOB_PROBLEM_DUPLICATE_VERTEX) != 0)
            abort(); /* equal finite positions were not welded */
        size_t n = geob_mesh_n_problems(mesh);
        for (size_t k = 0; k < n; k++) {
            geob_problem p;
            geob_mesh_problem(mesh, k, &p);
        }
    }
    geob_mesh_free(mesh);
    mesh = NULL;
    /* detection: STL is found by its "solid" or its size, or refused with a message */
    st = geob_mesh_read_buffer(data, size, "fuzz input", NULL, &mesh);
    if (st != GEOB_OK && (mesh || !geob_errmsg()[0]))
        abort();
    geob_mesh_free(mesh);
    return 0;
}
