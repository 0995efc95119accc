/*
 * Farthest point sampling (sample.c), the part other stages call before their work.
 */
#ifndef GEOB_SAMPLE_H
#define GEOB_SAMPLE_H

#include "mesh/mesh.h"

/* Whether n_samples can be drawn from the mesh: at least one per component (of the
 * vertices that faces use) and at most the vertices that faces use. GEOB_EINVAL
 * saying which bound it misses; for the form's build to refuse before its fill. */
geob_status sample_check_count(const geob_mesh *mesh, size_t n_samples);

#endif
