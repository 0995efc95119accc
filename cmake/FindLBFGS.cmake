# Find libLBFGS (Naoaki Okazaki's L-BFGS library).
#   LBFGS_FOUND, LBFGS_INCLUDE_DIR, LBFGS_LIBRARY and the imported target LBFGS::LBFGS.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_LBFGS QUIET liblbfgs)
endif()
find_path(LBFGS_INCLUDE_DIR lbfgs.h HINTS ${PC_LBFGS_INCLUDE_DIRS})
find_library(LBFGS_LIBRARY NAMES lbfgs HINTS ${PC_LBFGS_LIBRARY_DIRS})
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LBFGS
  REQUIRED_VARS LBFGS_LIBRARY LBFGS_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "install the Debian package liblbfgs-dev")
if(LBFGS_FOUND AND NOT TARGET LBFGS::LBFGS)
  add_library(LBFGS::LBFGS UNKNOWN IMPORTED)
  set_target_properties(LBFGS::LBFGS PROPERTIES
    IMPORTED_LOCATION "${LBFGS_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${LBFGS_INCLUDE_DIR}")
endif()
mark_as_advanced(LBFGS_INCLUDE_DIR LBFGS_LIBRARY)
