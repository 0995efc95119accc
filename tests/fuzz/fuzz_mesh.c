/*
 * libFuzzer target for the mesh readers, built once per format (fuzz_ply, fuzz_off,
 * fuzz_obj; GEOB_FUZZ_FORMAT names it): parses the input in that format with every
 * check on, keeping invalid meshes and allowing non-manifold ones, so that the
 * topology and problem recording run on whatever parses. Under CTest the same target
 * replays tests/fuzz/corpus/<format>/ (replay.c).
 */
#include "fuzz_read.h"
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>

#ifndef GEOB_FUZZ_FORMAT
#error "build with -DGEOB_FUZZ_FORMAT=GEOB_FORMAT_PLY (or _OFF, _OBJ)"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh *mesh = NULL;
    if (fuzz_read_everything(data, size, GEOB_FUZZ_FORMAT, &mesh) == GEOB_OK)
        fuzz_touch_problems(mesh);
    geob_mesh_free(mesh);
    return 0;
}
