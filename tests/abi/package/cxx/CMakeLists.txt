# A C++-only program against the installed package: the package must not need C enabled
# (its OpenMP dependency then comes through OpenMP::OpenMP_CXX).
cmake_minimum_required(VERSION 3.18)
project(geobound_consumer_cxx LANGUAGES CXX)
find_package(geobound 0.1 REQUIRED)
foreach(kind shared static)
  add_executable(consumer_cxx_${kind} ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
endforeach()
target_link_libraries(consumer_cxx_shared PRIVATE geobound::geobound)
target_link_libraries(consumer_cxx_static PRIVATE geobound::geobound_static)
