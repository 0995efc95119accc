# Example programs: each uses geobound.h alone, as a program of yours would.
file(GLOB GEOB_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.c")
foreach(src ${GEOB_EXAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE geobound_static geob_warnings m)
endforeach()
