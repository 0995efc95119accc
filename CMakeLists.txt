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
list(FILTER GEOB_SOURCES EXCLUDE REGEX "/src/cli/")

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
  # coverage instrumentation for libFuzzer in the code the fuzz targets exercise
  target_compile_options(geobound_objects PRIVATE -fsanitize=fuzzer-no-link)
endif()

add_library(geobound_static STATIC $<TARGET_OBJECTS:geobound_objects>)
add_library(geobound SHARED $<TARGET_OBJECTS:geobound_objects>)
foreach(t geobound geobound_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
target_link_libraries(geobound PRIVATE geob::deps)
# the static library's users link its dependencies (installed: see GeobInstall.cmake)
target_link_libraries(geobound_static PUBLIC $<BUILD_INTERFACE:geob::deps>)
set_target_properties(geobound_static PROPERTIES OUTPUT_NAME geobound)
set_target_properties(geobound PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} C_VISIBILITY_PRESET hidden)
add_library(geobound::geobound ALIAS geobound)
add_library(geobound::geobound_static ALIAS geobound_static)

# ---- the command-line tool ------------------------------------------------------
file(GLOB GEOB_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.c")
add_executable(geobound_cli ${GEOB_CLI_SOURCES})
set_target_properties(geobound_cli PROPERTIES OUTPUT_NAME geobound)
target_compile_definitions(geobound_cli PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(geobound_cli PRIVATE geobound_static geob_warnings m)

# Meshes of known shape (planes, spheres, cylinders, holed planes) for tests and benches.
if(GEOB_BUILD_TESTS OR GEOB_BUILD_BENCH)
  add_library(geob_shapes STATIC tests/shapes.c)
  target_include_directories(geob_shapes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(geob_shapes PRIVATE geobound_static geob_warnings m)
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
