// The header from C++, linked with each library: the version the library reports must
// be the header's.
#include <geobound.h>

#include <cstdio>

int main()
{
    int lib = geob_version_number();
    std::printf("C++: header %d, library %d (%s)\n", GEOB_VERSION_NUMBER, lib,
                geob_version_string());
    return lib == GEOB_VERSION_NUMBER ? 0 : 1;
}
