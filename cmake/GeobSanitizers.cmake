# GEOB_SANITIZE selects a sanitizer build of everything:
#   ON (or address)  AddressSanitizer + UndefinedBehaviorSanitizer, undefined behaviour made
#                    fatal so that a test fails instead of printing;
#   thread           ThreadSanitizer. With it the stress kernels are built once, without
#                    target_clones (GEOB_NO_KERNEL_CLONES): the clones' ifunc resolver runs
#                    while the program is relocated, before TSan's runtime is up, and a
#                    GCC build crashed there at start (exit 139). Use clang with libomp
#                    (tests/run does): libgomp is not instrumented, so TSan cannot see its
#                    barriers and reports every OpenMP loop; with libomp, the archer tool
#                    (OMP_TOOL_LIBRARIES=libarcher.so) tells TSan about them.
# GEOB_FUZZ implies ON, and keeps the library's asserts (no NDEBUG): a fuzzer run on an
# uninstrumented library sees crashes only, not the reads past an array or the broken
# invariants that ASan, UBSan and the asserts would stop at.
string(TOLOWER "${GEOB_SANITIZE}" geob_sanitize)
if(GEOB_FUZZ)
  if(geob_sanitize STREQUAL "thread")
    message(FATAL_ERROR "geobound: GEOB_FUZZ builds with AddressSanitizer, not ThreadSanitizer")
  endif()
  set(geob_sanitize address)
  add_compile_options(-UNDEBUG)
endif()
if(geob_sanitize STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(GEOB_NO_KERNEL_CLONES)
elseif(geob_sanitize STREQUAL "address" OR GEOB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(geob_sanitize AND NOT geob_sanitize STREQUAL "off" AND CMAKE_C_COMPILER_ID MATCHES "Clang")
  # instrumented loads keep clang from vectorising the `omp simd` loops, and it says so
  # at each: noise in a build that is not measured for speed
  add_compile_options(-Wno-pass-failed)
endif()
