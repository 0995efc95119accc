/*
 * libFuzzer target for the form-file reader. Each input is loaded twice: as it is, and
 * with its checksum repaired, so that mutations get past the checksum into the
 * decoding and checking of every field (a damaged file must be refused, never read
 * out of bounds). Under CTest the same target replays tests/fuzz/corpus/form/.
 */
#include "geobound.h"

#include "form/form.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void load_and_touch(const uint8_t *data, size_t size)
{
    geob_form *form = NULL;
    if (geob_form_load_buffer(data, size, "fuzz.form", &form) == GEOB_OK) {
        geob_answer a;
        const geob_mesh *mesh = geob_form_mesh(form);
        if (geob_mesh_n_verts(mesh) > 1)
            geob_query_pair(form, 0, (geob_id)(geob_mesh_n_verts(mesh) - 1), NULL, NULL, &a);
    }
    geob_form_free(form);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    load_and_touch(data, size);
    if (size >= 64) {
        uint8_t *fixed = malloc(size);
        if (!fixed)
            return 0;
        memcpy(fixed, data, size);
        uint64_t sum = form_file_checksum(fixed, size);
        for (int k = 0; k < 8; k++)
            fixed[24 + k] = (uint8_t)(sum >> (8 * k));
        load_and_touch(fixed, size);
        free(fixed);
    }
    return 0;
}
