/*
 * Options structs grow by appending fields. The caller's struct_size says how much of
 * the struct its header knew; fields beyond it keep the library's defaults.
 */
#include "core.h"

#include <string.h>

void geob_options_fill(void *options, size_t struct_size, const void *defaults, size_t size)
{
    if (!options || struct_size < sizeof(size_t))
        return;
    size_t n = struct_size < size ? struct_size : size;
    memcpy(options, defaults, n);
    memcpy(options, &struct_size, sizeof struct_size);
}

geob_status geob_options_take(void *out, size_t size, const void *defaults, const void *user,
                              const char *what)
{
    memcpy(out, defaults, size);
    if (!user)
        return GEOB_OK;
    size_t user_size;
    memcpy(&user_size, user, sizeof user_size);
    if (user_size < sizeof(size_t) || user_size > (size_t)1 << 20)
        return geob_fail(GEOB_EINVAL,
                         "%s: struct_size = %zu; initialise the struct with its "
                         "_init() macro first",
                         what, user_size);
    if (user_size > size)
        return geob_fail(GEOB_EINVAL,
                         "%s: struct_size = %zu is larger than this library's %zu "
                         "(header newer than the library)",
                         what, user_size, size);
    memcpy(out, user, user_size);
    memcpy(out, &size, sizeof size);
    return GEOB_OK;
}
