/*
 * libFuzzer target for the OBJ reader: parses the input as an OBJ buffer with every
 * check on, keeping invalid meshes and allowing non-manifold ones, so that the
 * topology and problem recording run on whatever parses. Under CTest the same target
 * replays tests/fuzz/corpus/obj/ (replay.c).
 */
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh_options options;
    geob_mesh_options_init(&options);
    options.format = GEOB_FORMAT_OBJ;
    options.keep_invalid = 1;
    options.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    if (geob_mesh_read_buffer(data, size, "fuzz.obj", &options, &mesh) == GEOB_OK) {
        /* Touch what a caller would read, so that sanitizers see it. */
        size_t n = geob_mesh_n_problems(mesh);
        for (size_t k = 0; k < n; k++) {
            geob_problem p;
            geob_mesh_problem(mesh, k, &p);
        }
    }
    geob_mesh_free(mesh);
    return 0;
}
