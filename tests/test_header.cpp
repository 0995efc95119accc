// geobound.h compiles alone as C++ and links without name mangling.
#include "geobound.h"

#include <cstdio>

int main()
{
    geob_fmm_options o;
    geob_fmm_options_init(&o);
    bool ok = geob_version_number() == GEOB_VERSION_NUMBER && o.struct_size == sizeof o &&
              o.unfold_obtuse == 1;
    std::printf("%s C++: geobound %s\n", ok ? "ok  " : "FAIL", geob_version_string());
    return ok ? 0 : 1;
}
