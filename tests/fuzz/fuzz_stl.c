/*
 * libFuzzer target for the STL reader (ASCII and binary): parses the input as STL with
 * every check on, keeping invalid meshes and allowing non-manifold ones, and checks
 * what the reader promises: a refusal leaves no mesh and a message; the welding leaves
 * no two vertices at equal finite positions (so never a duplicate-vertex warning). The
 * same input also goes through format detection. Under CTest
 * the target replays tests/fuzz/corpus/stl/ (replay.c).
 */
#include "fuzz_read.h"
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh *mesh = NULL;
    geob_status st = fuzz_read_everything(data, size, GEOB_FORMAT_STL, &mesh);
    if (st != GEOB_OK && (mesh || !geob_errmsg()[0]))
        abort();
    if (st == GEOB_OK) {
        if (!mesh)
            abort();
        if (geob_mesh_problem_count(mesh, GEOB_PROBLEM_DUPLICATE_VERTEX) != 0)
            abort(); /* equal finite positions were not welded */
        fuzz_touch_problems(mesh);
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
