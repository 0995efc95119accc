/*
 * libFuzzer target for the mesh readers, built once per format (fuzz_ply, fuzz_off,
 * fuzz_obj; GEOB_FUZZ_FORMAT names it): parses the input in that format with every
 * check on, keeping invalid meshes and allowing non-manifold ones, so that the
 * topology and problem recording run on whatever parses. Under CTest the same target
 * replays tests/fuzz/corpus/<format>/ (replay.c).
 */
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>

#ifndef GEOB_FUZZ_FORMAT
#error "build with -DGEOB_FUZZ_FORMAT=GEOB_FORMAT_PLY (or _OFF, _OBJ)"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh_options options;
    geob_mesh_options_init(&options);
    options.format = GEOB_FUZZ_FORMAT;
    options.keep_invalid = 1;
    options.allow_nonmanifold = 1;
    geob_mesh *mesh = NULL;
    if (geob_mesh_read_buffer(data, size, "fuzz input", &options, &mesh) == GEOB_OK) {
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
