# Installation: the header, both libraries, the geobound command, a CMake package
# (find_package(geobound) gives geobound::geobound and geobound::geobound_static) and a
# pkg-config file (geobound.pc).
include(CMakePackageConfigHelpers)

# Consumers of the static library link its dependencies themselves.
# CHOLMOD comes with the SuiteSparse parts a static CHOLMOD needs (a shared one needs
# only -lcholmod, and the extra names are harmless).
set(GEOB_STATIC_DEPS lapacke openblas lbfgs cholmod amd colamd camd ccolamd suitesparseconfig
    gomp m)
target_link_libraries(geobound_static INTERFACE $<INSTALL_INTERFACE:${GEOB_STATIC_DEPS}>)

install(FILES include/geobound.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS geobound geobound_static EXPORT geoboundTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS geobound_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT geoboundTargets NAMESPACE geobound::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound)

configure_package_config_file(cmake/geoboundConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geoboundConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/geoboundConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geobound)

string(JOIN " -l" GEOB_PC_PRIVATE_LIBS "" ${GEOB_STATIC_DEPS})
# from the .pc file's folder back up to the prefix: lib/pkgconfig -> ../..
string(REGEX REPLACE "[^/]+" ".." GEOB_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/geobound.pc.in ${CMAKE_CURRENT_BINARY_DIR}/geobound.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geobound.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
