# A program of someone else's, built against an installed geobound: find_package, then
# the same source linked once with the shared and once with the static library. The
# source defines functions named like geobound's internal ones (../clash.c).
cmake_minimum_required(VERSION 3.18)
project(geobound_consumer LANGUAGES C)

# 0.x: a minor release may break the ABI, so 0.1 must not satisfy a request for 0.2
# (the version file says SameMinorVersion; docs/api.md, "Versions and ABI")
find_package(geobound 0.99 QUIET)
if(geobound_FOUND)
  message(FATAL_ERROR "geobound ${geobound_VERSION} accepted for a request of 0.99")
endif()
find_package(geobound 0.1 REQUIRED)
message(STATUS "found geobound ${geobound_VERSION} in ${geobound_DIR}")

foreach(kind shared static)
  add_executable(consumer_${kind} ${CMAKE_CURRENT_SOURCE_DIR}/../clash.c)
  target_link_libraries(consumer_${kind} PRIVATE m)
endforeach()
target_link_libraries(consumer_shared PRIVATE geobound::geobound)
target_link_libraries(consumer_static PRIVATE geobound::geobound_static)
