# Find CHOLMOD (SuiteSparse's sparse Cholesky), for the fairing of hole patches.
#   CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARY, CHOLMOD_LIBRARIES (CHOLMOD and
#   what a static CHOLMOD needs: AMD, COLAMD, CAMD, CCOLAMD, SuiteSparse_config) and the
#   imported target CHOLMOD::CHOLMOD.
# SuiteSparse 7 installs a CMake package (SuiteSparse::CHOLMOD), used when present;
# Debian's SuiteSparse 5 (libsuitesparse-dev) has none, and its headers live in
# include/suitesparse.
find_package(CHOLMOD CONFIG QUIET)
if(TARGET SuiteSparse::CHOLMOD)
  set(CHOLMOD_FOUND TRUE)
  if(NOT TARGET CHOLMOD::CHOLMOD)
    add_library(CHOLMOD::CHOLMOD INTERFACE IMPORTED)
    set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
      INTERFACE_LINK_LIBRARIES SuiteSparse::CHOLMOD)
  endif()
  set(CHOLMOD_LIBRARIES SuiteSparse::CHOLMOD)
  set(CHOLMOD_LIBRARY SuiteSparse::CHOLMOD)
  return()
endif()
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY NAMES cholmod)
set(CHOLMOD_LIBRARIES ${CHOLMOD_LIBRARY})
foreach(part amd colamd camd ccolamd suitesparseconfig)
  find_library(CHOLMOD_${part}_LIBRARY NAMES ${part})
  mark_as_advanced(CHOLMOD_${part}_LIBRARY)
  if(CHOLMOD_${part}_LIBRARY)
    list(APPEND CHOLMOD_LIBRARIES ${CHOLMOD_${part}_LIBRARY})
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "install the Debian package libsuitesparse-dev")
if(CHOLMOD_FOUND AND NOT TARGET CHOLMOD::CHOLMOD)
  add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY)
