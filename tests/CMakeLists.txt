# One test program per module, tests/test_<module>.c, each one CTest test; the
# replay of every fuzz corpus; the header compiled alone as C and as C++.
set(GEOB_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Shared meshes and evaluation cases (read when present; tests skip them when absent)")

file(GLOB GEOB_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.c")
foreach(src ${GEOB_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(${name} PRIVATE geob_shapes geobound_internal geob_warnings OpenMP::OpenMP_C m)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "GEOB_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data;GEOB_EXAMPLE_DATA=${PROJECT_SOURCE_DIR}/examples/data;GEOB_SHARED_DIR=${GEOB_SHARED_DIR};GEOB_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}")
endforeach()

# test_locale exits 77 where no comma locale can be had (docs in the test).
set_tests_properties(test_locale PROPERTIES SKIP_RETURN_CODE 77)

# The command end to end, on the shipped scan.
add_test(NAME test_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh
         $<TARGET_FILE:geobound_cli> ${PROJECT_SOURCE_DIR}/examples/data ${CMAKE_CURRENT_BINARY_DIR})

# Bad input to every command: one line, no output, no temporary, old files intact.
add_test(NAME test_bad_inputs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_inputs.sh
         $<TARGET_FILE:geobound_cli> ${PROJECT_SOURCE_DIR}/examples/data ${CMAKE_CURRENT_BINARY_DIR})

# geobound batch: a data set, resumed after a kill.
add_test(NAME test_batch COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_batch.sh
         $<TARGET_FILE:geobound_cli> ${PROJECT_SOURCE_DIR}/examples/data ${CMAKE_CURRENT_BINARY_DIR})

# geobound_mpi's batch on 3 ranks against the one-process batch (where MPI is found).
if(TARGET geobound_mpi)
  add_test(NAME test_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mpi.sh
           $<TARGET_FILE:geobound_cli> $<TARGET_FILE:geobound_mpi> ${MPIEXEC_EXECUTABLE}
           ${PROJECT_SOURCE_DIR}/examples/data ${CMAKE_CURRENT_BINARY_DIR})
endif()

# Under ThreadSanitizer, CHOLMOD's OpenMP runs on libomp, which archer makes visible.
string(TOLOWER "${GEOB_SANITIZE}" geob_tests_sanitize)
if(geob_tests_sanitize STREQUAL "thread")
  add_test(NAME tsan_cholmod_openmp
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_openmp_runtime.sh $<TARGET_FILE:test_header>)
endif()

# The public header alone, in C++ too, when a C++ compiler is at hand.
include(CheckLanguage)
check_language(CXX)
if(CMAKE_CXX_COMPILER)
  enable_language(CXX)
  add_executable(test_header_cpp test_header.cpp)
  target_link_libraries(test_header_cpp PRIVATE geobound_static geob_warnings)
  add_test(NAME test_header_cpp COMMAND test_header_cpp)
endif()

# What others' programs see (tests/abi/): the libraries export exactly the GEOB_API
# functions of geobound.h; a program defining its own mesh_copy, fmm_run, ... links
# against the static library; the installed package works with find_package (shared and
# static targets) and pkg-config.
# the modules' include graph follows src/README.md's order (no cycle; bounds/ reads no
# form or fill)
add_test(NAME test_modules COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_modules.sh
                                      ${PROJECT_SOURCE_DIR})
# the layout of .clang-format, where the clang-format it was made with is installed (other
# versions lay some lines out otherwise)
find_program(GEOB_CLANG_FORMAT NAMES clang-format-14)
if(GEOB_CLANG_FORMAT)
  add_test(NAME test_format
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${GEOB_CLANG_FORMAT}
                   ${PROJECT_SOURCE_DIR})
endif()
# no function of src/ over 120 lines; the fixture's 124-line function must fail it
add_test(NAME test_function_lengths
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_function_lengths.sh ${PROJECT_SOURCE_DIR})
add_test(NAME test_function_lengths_catches
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_function_lengths.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/long_function)
set_tests_properties(test_function_lengths_catches PROPERTIES
                     PASS_REGULAR_EXPRESSION "too_long.c:2: static int too_long is 124 lines")
add_test(NAME test_abi_symbols
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/check_symbols.sh ${CMAKE_NM}
                 ${PROJECT_SOURCE_DIR}/include/geobound.h $<TARGET_FILE:geobound_static>
                 $<TARGET_FILE:geobound>)
add_executable(abi_clash abi/clash.c)
target_link_libraries(abi_clash PRIVATE geobound_static geob_warnings m)
add_test(NAME test_abi_clash COMMAND abi_clash)
string(TOLOWER "${GEOB_SANITIZE}" geob_abi_sanitize)
set(geob_abi_flags "")
if(geob_abi_sanitize STREQUAL "thread")
  set(geob_abi_flags -fsanitize=thread)
elseif(geob_abi_sanitize STREQUAL "address" OR GEOB_SANITIZE)
  set(geob_abi_flags -fsanitize=address,undefined)
endif()
add_test(NAME test_package
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/abi/package/test_package.sh ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package ${CMAKE_C_COMPILER}
                 ${CMAKE_INSTALL_LIBDIR} "${geob_abi_flags}" "${CMAKE_CXX_COMPILER}")
set_tests_properties(test_package PROPERTIES TIMEOUT 300)

# The API reference builds without a warning: every member of geobound.h documented
# (docs/Doxyfile.in: WARN_IF_UNDOCUMENTED, WARN_AS_ERROR). Its own output folder, so that
# it never races the target docs.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(GEOB_DOXYGEN_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/doxygen")
  configure_file(${PROJECT_SOURCE_DIR}/docs/Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
                 @ONLY)
  add_test(NAME test_docs
           COMMAND sh -c "\"$0\" \"$1\" && echo 'doxygen: geobound.h documented, no warnings'"
                   "${DOXYGEN_EXECUTABLE}" "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile")
endif()

# Fuzz targets, one per parser: fuzz_ply, fuzz_off and fuzz_obj from fuzz/fuzz_mesh.c,
# fuzz_form from fuzz/fuzz_form.c, fuzz_stl from fuzz/fuzz_stl.c; and the four below.
# Each replays tests/fuzz/corpus/<format>/ under CTest with the plain compiler; with
# GEOB_FUZZ (clang) it is also built for libFuzzer.
function(geob_fuzz_target format src)
  set(name fuzz_${format})
  add_executable(${name}_replay ${src} fuzz/replay.c)
  target_include_directories(${name}_replay PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name}_replay PRIVATE _POSIX_C_SOURCE=200809L ${ARGN})
  target_link_libraries(${name}_replay PRIVATE geobound_internal geob_warnings)
  add_test(NAME ${name}_replay
           COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${format})
  if(GEOB_FUZZ)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_definitions(${name} PRIVATE ${ARGN})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE geobound_internal)
  endif()
endfunction()
foreach(format ply off obj)
  string(TOUPPER ${format} FORMAT)
  geob_fuzz_target(${format} fuzz/fuzz_mesh.c GEOB_FUZZ_FORMAT=GEOB_FORMAT_${FORMAT})
endforeach()
geob_fuzz_target(form fuzz/fuzz_form.c)
geob_fuzz_target(stl fuzz/fuzz_stl.c)
# Past the parsers: the pairs reader of the command (its source compiled in), format
# detection with default options, geob_mesh_create with fuzzed arrays, and the pipeline
# on small fuzzed meshes (fast marching, exact geodesics, fill, forms, queries).
geob_fuzz_target(pairs fuzz/fuzz_pairs.c)
foreach(t fuzz_pairs_replay fuzz_pairs)
  if(TARGET ${t})
    target_sources(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src/cli/pairs_read.c)
  endif()
endforeach()
geob_fuzz_target(detect fuzz/fuzz_detect.c)
geob_fuzz_target(create fuzz/fuzz_create.c)
geob_fuzz_target(pipeline fuzz/fuzz_pipeline.c)
if(GEOB_FUZZ)
  # the fuzzers fuzz an instrumented library, asserts on (cmake/GeobSanitizers.cmake)
  add_test(NAME fuzz_build_instrumented
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/check_instrumented.sh
                   $<TARGET_OBJECTS:geobound_objects>
           COMMAND_EXPAND_LISTS)
endif()
