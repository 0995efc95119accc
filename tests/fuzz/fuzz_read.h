/*
 * What the mesh targets share: a read with every check on, and a look at every
 * problem recorded, as a caller would look, so that sanitizers see it.
 */
#ifndef GEOB_FUZZ_READ_H
#define GEOB_FUZZ_READ_H

#include "geobound.h"

#include <stddef.h>
#include <stdint.h>

/* The input read in `format`, invalid meshes kept and non-manifold ones allowed, so that
 * the topology and the problem recording run on whatever parses. */
static inline geob_status fuzz_read_everything(const uint8_t *data, size_t size,
                                               geob_mesh_format format, geob_mesh **mesh)
{
    geob_mesh_options options;
    geob_mesh_options_init(&options);
    options.format = format;
    options.keep_invalid = 1;
    options.allow_nonmanifold = 1;
    return geob_mesh_read_buffer(data, size, "fuzz input", &options, mesh);
}

static inline void fuzz_touch_problems(const geob_mesh *mesh)
{
    size_t n = geob_mesh_n_problems(mesh);
    for (size_t k = 0; k < n; k++) {
        geob_problem p;
        geob_mesh_problem(mesh, k, &p);
    }
}

#endif
