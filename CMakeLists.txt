cmake_minimum_required(VERSION 3.18)
project(geobound VERSION 0.1.0 DESCRIPTION "Geodesics on meshes with holes, with bounded error"
        LANGUAGES C)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(GEOB_BUILD_TESTS "Build the tests" ON)
option(GEOB_BUILD_EXAMPLES "Build the example programs" ON)
option(GEOB_BUILD_BENCH "Build the benchmarks" ON)
set(GEOB_SANITIZE OFF CACHE STRING
    "OFF; ON or address: AddressSanitizer + UndefinedBehaviorSanitizer; thread: ThreadSanitizer")
option(GEOB_WERROR "Treat warnings as errors" OFF)
option(GEOB_FUZZ "Build libFuzzer targets (needs clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(GeobWarnings)
include(GeobSanitizers)
include(GeobDependencies)

# ---- the library: one object library, built as static and shared ----------------
file(GLOB GEOB_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.c")
# the commands and the MPI driver are programs of their own, on the public API
list(FILTER GEOB_SOURCES EXCLUDE REGEX "/src/(cli|mpi)/")

add_library(geobound_objects OBJECT ${GEOB_SOURCES})
target_include_directories(geobound_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(geobound_objects PRIVATE GEOB_SHARED_BUILD _POSIX_C_SOURCE=200809L)
set_target_properties(geobound_objects PROPERTIES C_VISIBILITY_PRESET hidden)
# Vectorised loops over pairs: errno-free maths lets sqrt inline, and without trapping
# maths the masked selects of the stress kernel vectorise. Neither changes a value
# (the library never reads errno from maths, enables traps or reads FP flags). Never
# -ffast-math.
target_compile_options(geobound_objects PRIVATE -fno-math-errno -fno-trapping-math)
target_link_libraries(geobound_objects PRIVATE geob_warnings geob::deps)
if(GEOB_FUZZ)
  # coverage instrumentation for libFuzzer in the code the fuzz targets exercise, and
  # the fill's tighter work limits (src/fill/fill.c)
  target_compile_options(geobound_objects PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_definitions(geobound_objects PRIVATE GEOB_FUZZ_LIMITS)
endif()

add_library(geobound SHARED $<TARGET_OBJECTS:geobound_objects>)
# The static library that is installed (and that the command and examples link, like any
# program): one relocatable object of all the objects, in which only the public geob_
# API stays global. Internal functions (mesh_copy, fmm_run, hidden geob_ helpers) become
# local, so a program that defines a function of the same name still links
# (tests/abi/). Hidden symbols are localised, then anything else not named geob_ (the
# locks of named OpenMP critical sections, made with default visibility).
find_program(GEOB_OBJCOPY NAMES ${CMAKE_OBJCOPY} objcopy llvm-objcopy)
set(GEOB_STATIC_OBJECT "${CMAKE_CURRENT_BINARY_DIR}/geobound_static.o")
if(GEOB_OBJCOPY AND NOT APPLE AND NOT WIN32)
  # -d gives common symbols (those OpenMP locks) storage, so they can be made local
  add_custom_command(OUTPUT "${GEOB_STATIC_OBJECT}"
    COMMAND ${CMAKE_C_COMPILER} -r -nostdlib -Wl,-d -o "${GEOB_STATIC_OBJECT}.all"
            $<TARGET_OBJECTS:geobound_objects>
    COMMAND ${GEOB_OBJCOPY} --localize-hidden --wildcard --keep-global-symbol=geob_*
            "${GEOB_STATIC_OBJECT}.all" "${GEOB_STATIC_OBJECT}"
    COMMAND ${CMAKE_COMMAND} -E rm -f "${GEOB_STATIC_OBJECT}.all"
    DEPENDS geobound_objects $<TARGET_OBJECTS:geobound_objects>
    COMMAND_EXPAND_LISTS VERBATIM
    COMMENT "Localising the internal symbols of the static library")
  add_library(geobound_static STATIC "${GEOB_STATIC_OBJECT}")
  set_target_properties(geobound_static PROPERTIES LINKER_LANGUAGE C)
else()
  message(WARNING "geobound: no objcopy: the static library exports its internal symbols")
  add_library(geobound_static STATIC $<TARGET_OBJECTS:geobound_objects>)
endif()
# Tests, benchmarks and fuzz targets call internal functions: they link this archive,
# which keeps every symbol global. It is never installed.
add_library(geobound_internal STATIC $<TARGET_OBJECTS:geobound_objects>)
foreach(t geobound geobound_static geobound_internal)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(geobound PRIVATE geob::deps)
# the static library's users link its dependencies (installed: see GeobInstall.cmake)
target_link_libraries(geobound_static PUBLIC $<BUILD_INTERFACE:geob::deps>)
target_link_libraries(geobound_internal PUBLIC geob::deps)
set_target_properties(geobound_static PROPERTIES OUTPUT_NAME geobound)
# ABI policy (docs/api.md, "Versions and ABI"): before 1.0 every minor release may break
# the ABI, so the soname carries MAJOR.MINOR (libgeobound.so.0.1); from 1.0 on, MAJOR.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(GEOB_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(GEOB_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
set_target_properties(geobound PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${GEOB_SOVERSION} C_VISIBILITY_PRESET hidden)
if(NOT APPLE AND NOT WIN32)
  target_link_options(geobound PRIVATE
    "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/geobound.map")
  set_target_properties(geobound PROPERTIES
    LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmake/geobound.map")
endif()
add_library(geobound::geobound ALIAS geobound)
add_library(geobound::geobound_static ALIAS geobound_static)

# ---- the command-line tool ------------------------------------------------------
# The commands (src/cli/), compiled once for geobound and geobound_mpi; each has its
# own main.
file(GLOB GEOB_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.c")
list(REMOVE_ITEM GEOB_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/geobound_main.c")
add_library(geob_cli_commands OBJECT ${GEOB_CLI_SOURCES})
target_compile_definitions(geob_cli_commands PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(geob_cli_commands PRIVATE geobound_static geob_warnings)
add_executable(geobound_cli src/cli/geobound_main.c $<TARGET_OBJECTS:geob_cli_commands>)
set_target_properties(geobound_cli PROPERTIES OUTPUT_NAME geobound)
target_compile_definitions(geobound_cli PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(geobound_cli PRIVATE geobound_static geob_warnings m)

# geobound_mpi, for clusters (docs/distributed.md): optional, built where CMake finds
# MPI for C (Debian: libopenmpi-dev, openmpi-bin); the library itself never links MPI.
set(GEOB_MPI AUTO CACHE STRING "Build geobound_mpi: AUTO (where MPI is found), ON, OFF")
if(NOT GEOB_MPI STREQUAL "OFF")
  if(GEOB_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
  else()
    find_package(MPI QUIET COMPONENTS C)
  endif()
endif()
if(MPI_C_FOUND)
  # libgeobound_mpi: the library and geob_form_build_mpi (geobound_mpi.h), which reaches
  # the build's stages inside it; its internal symbols made local as the static
  # library's are, so a program links it instead of libgeobound.
  add_library(geobound_mpi_objects OBJECT src/mpi/form_build_mpi.c)
  target_include_directories(geobound_mpi_objects
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(geobound_mpi_objects PRIVATE GEOB_SHARED_BUILD _POSIX_C_SOURCE=200809L)
  set_target_properties(geobound_mpi_objects PROPERTIES C_VISIBILITY_PRESET hidden)
  target_link_libraries(geobound_mpi_objects PRIVATE MPI::MPI_C geob::deps geob_warnings)
  set(GEOB_MPI_OBJECT "${CMAKE_CURRENT_BINARY_DIR}/geobound_mpi.o")
  if(GEOB_OBJCOPY AND NOT APPLE AND NOT WIN32)
    add_custom_command(OUTPUT "${GEOB_MPI_OBJECT}"
      COMMAND ${CMAKE_C_COMPILER} -r -nostdlib -Wl,-d -o "${GEOB_MPI_OBJECT}.all"
              $<TARGET_OBJECTS:geobound_objects> $<TARGET_OBJECTS:geobound_mpi_objects>
      COMMAND ${GEOB_OBJCOPY} --localize-hidden --wildcard --keep-global-symbol=geob_*
              "${GEOB_MPI_OBJECT}.all" "${GEOB_MPI_OBJECT}"
      COMMAND ${CMAKE_COMMAND} -E rm -f "${GEOB_MPI_OBJECT}.all"
      DEPENDS geobound_objects geobound_mpi_objects $<TARGET_OBJECTS:geobound_objects>
              $<TARGET_OBJECTS:geobound_mpi_objects>
      COMMAND_EXPAND_LISTS VERBATIM
      COMMENT "Localising the internal symbols of libgeobound_mpi")
    add_library(geobound_mpi_lib STATIC "${GEOB_MPI_OBJECT}")
    set_target_properties(geobound_mpi_lib PROPERTIES LINKER_LANGUAGE C)
  else()
    add_library(geobound_mpi_lib STATIC $<TARGET_OBJECTS:geobound_objects>
                $<TARGET_OBJECTS:geobound_mpi_objects>)
  endif()
  set_target_properties(geobound_mpi_lib PROPERTIES OUTPUT_NAME geobound_mpi)
  target_include_directories(geobound_mpi_lib PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(geobound_mpi_lib PUBLIC MPI::MPI_C $<BUILD_INTERFACE:geob::deps>)
  add_library(geobound::geobound_mpi ALIAS geobound_mpi_lib)

  add_executable(geobound_mpi src/mpi/geobound_mpi.c $<TARGET_OBJECTS:geob_cli_commands>)
  target_include_directories(geobound_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
  target_compile_definitions(geobound_mpi PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(geobound_mpi PRIVATE geobound_mpi_lib MPI::MPI_C geob_warnings m)
endif()

# Meshes of known shape (planes, spheres, cylinders, holed planes, degenerate sheets) and
# the small helpers (tests/util.c) for tests and benches.
if(GEOB_BUILD_TESTS OR GEOB_BUILD_BENCH)
  add_library(geob_shapes STATIC tests/shapes.c tests/degenerate.c tests/util.c)
  target_include_directories(geob_shapes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(geob_shapes PRIVATE geobound_internal geob_warnings m)
endif()

if(GEOB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GEOB_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The Python package (GEOB_BUILD_PYTHON: on when Python 3's headers and numpy are found).
add_subdirectory(python)

include(GeobInstall)

# The API reference (docs/api.md): Doxygen on geobound.h alone, into docs/api/html/ of
# the build tree; an undocumented member fails it (and test_docs). Without doxygen
# (Debian: doxygen, cmake/install-deps.sh) there is no target docs.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(GEOB_DOXYGEN_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/docs/api")
  configure_file(docs/Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/docs/Doxyfile" @ONLY)
  add_custom_target(docs
    COMMAND "${DOXYGEN_EXECUTABLE}" "${CMAKE_CURRENT_BINARY_DIR}/docs/Doxyfile"
    COMMAND ${CMAKE_COMMAND} -E echo "API reference: ${GEOB_DOXYGEN_OUTPUT}/html/index.html"
    DEPENDS include/geobound.h docs/Doxyfile.in docs/api.md
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" VERBATIM)
  # installed (component docs) where the target docs was built before the install
  install(DIRECTORY "${GEOB_DOXYGEN_OUTPUT}/html/" DESTINATION "${CMAKE_INSTALL_DOCDIR}/api"
          COMPONENT docs OPTIONAL)
endif()
