# Warnings every target of geobound is built with; errors with GEOB_WERROR (as in CI).
add_library(geob_warnings INTERFACE)
target_compile_options(geob_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:C,GNU,Clang>:-Wall -Wextra -Wshadow -Wstrict-prototypes
      -Wmissing-prototypes -Wpointer-arith -Wformat=2 -Wvla>
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra>)
if(GEOB_WERROR)
  target_compile_options(geob_warnings INTERFACE -Werror)
endif()
