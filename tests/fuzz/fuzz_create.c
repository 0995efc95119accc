/*
 * libFuzzer target for geob_mesh_create with arrays from the input: byte 0 gives the
 * vertex count (0..63), byte 1 the face count (0..63), then coordinates (each a byte:
 * a small integer, or for bytes >= 250 NaN, +-inf, a huge or a tiny value, so that
 * non-finite and degenerate geometry come up) and face corners (each a byte modulo
 * n_verts + 2: ids out of range by one or two, and GEOB_NONE for 255). Runs with
 * keep_invalid on and off, allow_nonmanifold on and off, and reads what a caller reads.
 * Under CTest the same target replays tests/fuzz/corpus/create/.
 */
#include "fuzz_read.h"
#include "geobound.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static double coordinate(uint8_t b)
{
    switch (b) {
    case 250: return NAN;
    case 251: return INFINITY;
    case 252: return -INFINITY;
    case 253: return 1e300;
    case 254: return 1e-300;
    default: return (double)b / 16.0 - 4.0;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 3)
        return 0;
    size_t n_verts = data[0] % 64, n_faces = data[1] % 64, pos = 3;
    uint8_t flags = data[2];
    double xyz[3 * 64];
    geob_id faces[3 * 64];
    for (size_t k = 0; k < 3 * n_verts; k++)
        xyz[k] = pos < size ? coordinate(data[pos++]) : 0.0;
    for (size_t k = 0; k < 3 * n_faces; k++) {
        uint8_t b = pos < size ? data[pos++] : 0;
        faces[k] = b == 255 ? GEOB_NONE : (geob_id)(b % (n_verts + 2));
    }
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    o.keep_invalid = flags & 1;
    o.allow_nonmanifold = (flags >> 1) & 1;
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_create(n_verts, xyz, n_faces, faces, &o, &mesh);
    if ((st == GEOB_OK) != (mesh != NULL))
        abort();
    if (mesh) {
        if (geob_mesh_n_verts(mesh) != n_verts || geob_mesh_n_faces(mesh) > n_faces)
            abort();
        fuzz_touch_problems(mesh);
    }
    geob_mesh_free(mesh);
    return 0;
}
