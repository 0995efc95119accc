# The dependencies of geobound (OpenBLAS, LAPACKE, libLBFGS, CHOLMOD, zlib) and OpenMP, gathered
# in the target geob::deps.
# Each missing one stops the configuration with the Debian package that provides it.
function(geob_missing what package)
  message(FATAL_ERROR "geobound needs ${what}, which was not found: install the Debian "
                      "package ${package} (apt-get install ${package}), or run "
                      "cmake/install-deps.sh")
endfunction()

find_package(PkgConfig QUIET)

# OpenBLAS (CBLAS interface): pkg-config first, then FindBLAS.
set(GEOB_BLAS_TARGET "")
if(PkgConfig_FOUND)
  pkg_check_modules(OPENBLAS QUIET IMPORTED_TARGET openblas)
  if(OPENBLAS_FOUND)
    set(GEOB_BLAS_TARGET PkgConfig::OPENBLAS)
  endif()
endif()
if(NOT GEOB_BLAS_TARGET)
  set(BLA_VENDOR OpenBLAS)
  find_package(BLAS QUIET)
  if(NOT BLAS_FOUND)
    geob_missing("OpenBLAS" "libopenblas-dev")
  endif()
  find_path(GEOB_CBLAS_INCLUDE_DIR cblas.h PATH_SUFFIXES openblas x86_64-linux-gnu)
  add_library(geob_blas INTERFACE)
  target_link_libraries(geob_blas INTERFACE BLAS::BLAS)
  if(GEOB_CBLAS_INCLUDE_DIR)
    target_include_directories(geob_blas INTERFACE ${GEOB_CBLAS_INCLUDE_DIR})
  endif()
  set(GEOB_BLAS_TARGET geob_blas)
endif()

# LAPACKE: pkg-config, then a plain search.
set(GEOB_LAPACKE_TARGET "")
if(PkgConfig_FOUND)
  pkg_check_modules(LAPACKE QUIET IMPORTED_TARGET lapacke)
  if(LAPACKE_FOUND)
    set(GEOB_LAPACKE_TARGET PkgConfig::LAPACKE)
  endif()
endif()
if(NOT GEOB_LAPACKE_TARGET)
  find_path(GEOB_LAPACKE_INCLUDE_DIR lapacke.h)
  find_library(GEOB_LAPACKE_LIBRARY lapacke)
  if(NOT GEOB_LAPACKE_INCLUDE_DIR OR NOT GEOB_LAPACKE_LIBRARY)
    geob_missing("LAPACKE" "liblapacke-dev")
  endif()
  add_library(geob_lapacke INTERFACE)
  target_include_directories(geob_lapacke INTERFACE ${GEOB_LAPACKE_INCLUDE_DIR})
  target_link_libraries(geob_lapacke INTERFACE ${GEOB_LAPACKE_LIBRARY})
  set(GEOB_LAPACKE_TARGET geob_lapacke)
endif()

find_package(LBFGS QUIET)
if(NOT LBFGS_FOUND)
  geob_missing("libLBFGS" "liblbfgs-dev")
endif()

# CHOLMOD (SuiteSparse): the sparse Cholesky of the fill's fairing (src/fill/fill_fair.c).
find_package(CHOLMOD QUIET)
if(NOT CHOLMOD_FOUND)
  geob_missing("CHOLMOD (SuiteSparse)" "libsuitesparse-dev")
endif()

# zlib: deflate for the PNG pictures (src/render/render.c).
find_package(ZLIB QUIET)
if(NOT ZLIB_FOUND)
  geob_missing("zlib" "zlib1g-dev")
endif()

find_package(OpenMP QUIET COMPONENTS C)
if(NOT OpenMP_C_FOUND)
  geob_missing("OpenMP for C" "libgomp1 (part of gcc)")
endif()

add_library(geob_deps INTERFACE)
target_link_libraries(geob_deps INTERFACE ${GEOB_LAPACKE_TARGET} ${GEOB_BLAS_TARGET}
                      LBFGS::LBFGS CHOLMOD::CHOLMOD ZLIB::ZLIB OpenMP::OpenMP_C m)
add_library(geob::deps ALIAS geob_deps)
message(STATUS "geobound: BLAS ${GEOB_BLAS_TARGET}, LAPACKE ${GEOB_LAPACKE_TARGET}, "
               "libLBFGS ${LBFGS_LIBRARY}, CHOLMOD ${CHOLMOD_LIBRARY}, zlib ${ZLIB_VERSION_STRING}, "
               "OpenMP ${OpenMP_C_VERSION}")
