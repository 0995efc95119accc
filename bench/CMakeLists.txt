# Benchmarks: each prints its figures with a baseline measured in the same run.
# Run them from the build tree, e.g. ./bench/bench_fmm --shared ../shared
# (bench_build: form building at the paper's 200K vertices and 3,707 samples, minutes.)
file(GLOB GEOB_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c")
foreach(src ${GEOB_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(${name} PRIVATE geob_shapes geobound_internal geob_warnings m)
endforeach()
# bench_exact reads the shipped closed mesh (and subdivides it to the 50K-vertex case).
target_compile_definitions(bench_exact PRIVATE
  GEOB_EXAMPLE_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/data")

# The exact-geodesics peer: CGAL's Surface_mesh_shortest_path, timed beside geobound's
# by bench_exact where CGAL is installed (Debian: libcgal-dev libgmp-dev libmpfr-dev).
# Never part of the library, and left out of the sanitizer builds (they test geobound).
include(CheckLanguage)
check_language(CXX)
if(CMAKE_CXX_COMPILER AND NOT GEOB_SANITIZE)
  find_package(CGAL QUIET)
endif()
if(CGAL_FOUND)
  enable_language(CXX)
  add_executable(cgal_exact peers/cgal_exact.cpp)
  target_link_libraries(cgal_exact PRIVATE CGAL::CGAL)
  target_compile_definitions(bench_exact PRIVATE GEOB_CGAL_EXACT="$<TARGET_FILE:cgal_exact>")
  add_dependencies(bench_exact cgal_exact)
endif()
