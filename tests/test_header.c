/* geobound.h compiles alone as C, and the linked library matches it. */
#include "geobound.h"

#include <stdio.h>
#include <string.h>

int main(void)
{
    int failed = 0;
    if (geob_version_number() != GEOB_VERSION_NUMBER) {
        printf("FAIL header version %d, library %d\n", GEOB_VERSION_NUMBER, geob_version_number());
        failed = 1;
    }
    if (strcmp(geob_strerror(GEOB_OK), "GEOB_OK: success") != 0) {
        printf("FAIL geob_strerror(GEOB_OK) = %s\n", geob_strerror(GEOB_OK));
        failed = 1;
    }
    geob_mesh_options o;
    geob_mesh_options_init(&o);
    if (o.struct_size != sizeof o) {
        printf("FAIL options struct_size %zu, want %zu\n", o.struct_size, sizeof o);
        failed = 1;
    }
    printf("%s geobound %s, header %d\n", failed ? "FAIL" : "ok  ", geob_version_string(),
           GEOB_VERSION_NUMBER);
    return failed;
}
