/*
 * libFuzzer target for format detection: geob_mesh_read_buffer with default options
 * (GEOB_FORMAT_AUTO), so the content alone picks PLY, OFF, OBJ, STL or a refusal, and
 * then that parser and the topology run with the default checks. A refusal must leave a
 * message. Under CTest the same target replays tests/fuzz/corpus/detect/.
 */
#include "geobound.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geob_mesh *mesh = NULL;
    geob_status st = geob_mesh_read_buffer(data, size, "fuzz input", NULL, &mesh);
    if (st != GEOB_OK && (mesh || !geob_errmsg()[0]))
        abort(); /* a failure gives no mesh, and says why */
    if (st == GEOB_OK && !mesh)
        abort();
    geob_mesh_free(mesh);
    return 0;
}
