# Installation: the header, both libraries, the geobound command, a CMake package
# (find_package(geobound) gives geobound::geobound and geobound::geobound_static) and a
# pkg-config file (geobound.pc), the licence; the Python package (python/CMakeLists.txt).
# Everything under the prefix, in components (cmake --install build --component C):
#   lib     the shared library and the commands (geobound, geobound_mpi)
#   dev     the headers, the static libraries, the CMake package, geobound.pc
#   python  the Python package, in lib/pythonX.Y/site-packages of the prefix
#   docs    the licence tests/abi/package/ installs to a temporary
# prefix and builds a program against both libraries of the package.
include(CMakePackageConfigHelpers)

# Consumers of the static library link its dependencies themselves. The installed
# package finds each one again (geoboundConfig.cmake: find_dependency, with the find
# modules installed beside it) and the static target names the targets found there, so
# that libraries outside the system's paths are linked by their full paths. A new
# dependency is added in three places: this list, the config's find_dependency calls,
# and GEOB_STATIC_DEPS (the pkg-config names).
set(GEOB_STATIC_DEP_TARGETS geobound::lapacke BLAS::BLAS LBFGS::LBFGS CHOLMOD::CHOLMOD
    ZLIB::ZLIB OpenMP::OpenMP_C m)
target_link_libraries(geobound_static INTERFACE
  "$<INSTALL_INTERFACE:${GEOB_STATIC_DEP_TARGETS}>")

install(FILES include/geobound.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(TARGETS geobound geobound_static EXPORT geoboundTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT lib
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lib
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS geobound_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lib)
# geobound_mpi and libgeobound_mpi.a (geobound_mpi.h), where MPI was found: the archive
# holds the whole library, so a program links it instead of libgeobound, with the static
# library's dependencies and MPI's (mpicc adds those)
if(TARGET geobound_mpi)
  install(TARGETS geobound_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT lib)
  install(TARGETS geobound_mpi_lib ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(FILES include/geobound_mpi.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
endif()
install(EXPORT geoboundTargets NAMESPACE geobound::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound COMPONENT dev)
# share/doc/geobound/LICENSE
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT docs)

configure_package_config_file(cmake/geoboundConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound)
# Before 1.0 a minor release may break the ABI (the soname is MAJOR.MINOR), so a request
# for 0.1 accepts 0.1.x only; from 1.0 on, any 1.y (docs/api.md, "Versions and ABI").
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(GEOB_VERSION_COMPATIBILITY SameMinorVersion)
else()
  set(GEOB_VERSION_COMPATIBILITY SameMajorVersion)
endif()
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geoboundConfigVersion.cmake
  COMPATIBILITY ${GEOB_VERSION_COMPATIBILITY})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfigVersion.cmake
              cmake/FindLBFGS.cmake cmake/FindCHOLMOD.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound COMPONENT dev)

# pkg-config: the static library's dependencies by name (the OpenMP runtime the library
# was built with: gomp for GCC, omp for clang). CHOLMOD comes with the SuiteSparse parts
# a static CHOLMOD needs (a shared one needs only -lcholmod; the extra names are harmless).
set(GEOB_STATIC_DEPS lapacke openblas lbfgs cholmod amd colamd camd ccolamd suitesparseconfig
    z ${OpenMP_C_LIB_NAMES} m)
list(REMOVE_DUPLICATES GEOB_STATIC_DEPS)
string(JOIN " -l" GEOB_PC_PRIVATE_LIBS "" ${GEOB_STATIC_DEPS})
# an OpenMP runtime outside the linker's own folders (clang's libomp in its llvm tree):
# its folder for the link, and for the loader
set(GEOB_PC_LIB_DIRS)
foreach(name ${OpenMP_C_LIB_NAMES})
  if(OpenMP_${name}_LIBRARY)
    get_filename_component(dir "${OpenMP_${name}_LIBRARY}" DIRECTORY)
    if(NOT dir IN_LIST CMAKE_C_IMPLICIT_LINK_DIRECTORIES)
      list(APPEND GEOB_PC_LIB_DIRS "-L${dir} -Wl,-rpath,${dir}")
    endif()
  endif()
endforeach()
list(REMOVE_DUPLICATES GEOB_PC_LIB_DIRS)
if(GEOB_PC_LIB_DIRS)
  string(JOIN " " GEOB_PC_LIB_DIRS ${GEOB_PC_LIB_DIRS})
  set(GEOB_PC_PRIVATE_LIBS " ${GEOB_PC_LIB_DIRS}${GEOB_PC_PRIVATE_LIBS}")
endif()
# from the .pc file's folder back up to the prefix: lib/pkgconfig -> ../..
string(REGEX REPLACE "[^/]+" ".." GEOB_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/geobound.pc.in ${CMAKE_CURRENT_BINARY_DIR}/geobound.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geobound.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
