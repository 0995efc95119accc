# The Python package geobound (python/geobound/, the extension python/src/_geobound.c):
# built into ${CMAKE_CURRENT_BINARY_DIR}/geobound, so that PYTHONPATH=<build>/python finds
# it, and installed by `cmake --install` into lib/pythonX.Y/site-packages of the prefix
# (GEOB_PYTHON_INSTALL_DIR; component python). On by default when Python 3 with its headers (Debian:
# python3-dev) and numpy (python3-numpy) is found; the tests (python/tests, pytest:
# python3-pytest) run under CTest as test_python.

# The interpreter: the first of python3 on PATH and Debian's /usr/bin/python3 that has
# numpy (a pyenv or virtualenv python3 first on PATH often has none), unless
# Python3_EXECUTABLE is given.
if(NOT Python3_EXECUTABLE)
  find_program(GEOB_PYTHON3_ON_PATH NAMES python3)
  foreach(py ${GEOB_PYTHON3_ON_PATH} /usr/bin/python3)
    if(EXISTS "${py}")
      execute_process(COMMAND "${py}" -c "import numpy" RESULT_VARIABLE geob_rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(geob_rc EQUAL 0)
        set(Python3_EXECUTABLE "${py}")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module NumPy)
set(geob_python_found OFF)
if(Python3_FOUND AND Python3_Development.Module_FOUND AND Python3_NumPy_FOUND)
  set(geob_python_found ON)
endif()
option(GEOB_BUILD_PYTHON "Build the Python package (needs python3-dev, python3-numpy)"
       ${geob_python_found})
if(NOT GEOB_BUILD_PYTHON)
  message(STATUS "geobound: Python package off (Python 3 headers and numpy: "
                 "${geob_python_found})")
  return()
endif()
if(NOT geob_python_found)
  message(FATAL_ERROR "GEOB_BUILD_PYTHON needs Python 3 with its headers and numpy: install "
                      "the Debian packages python3-dev python3-numpy")
endif()

# Under the install prefix, as a venv lays it out (cmake --install build --prefix
# "$VIRTUAL_ENV" puts it in the venv); an absolute path puts it anywhere.
set(geob_python_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
set(GEOB_PYTHON_INSTALL_DIR "${geob_python_site}" CACHE STRING
    "Where cmake --install puts the geobound package: relative to the prefix, or absolute")
# a build tree configured before kept the old default, the interpreter's own folder
# outside the prefix: it gives way to the new one (a folder chosen by hand stays)
execute_process(COMMAND "${Python3_EXECUTABLE}" -c
                        "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE geob_old_default OUTPUT_STRIP_TRAILING_WHITESPACE)
if(GEOB_PYTHON_INSTALL_DIR STREQUAL geob_old_default)
  set(GEOB_PYTHON_INSTALL_DIR "${geob_python_site}" CACHE STRING
      "Where cmake --install puts the geobound package: relative to the prefix, or absolute"
      FORCE)
endif()
message(STATUS "geobound: Python package for ${Python3_EXECUTABLE} "
               "(${Python3_VERSION}, numpy ${Python3_NumPy_VERSION}), installed into "
               "<prefix>/${GEOB_PYTHON_INSTALL_DIR}")

set(GEOB_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/geobound")
# the interpreter, for the tests that run it against an install (test_package)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/interpreter.txt" "${Python3_EXECUTABLE}\n")

# The extension: stable ABI (Py_LIMITED_API in the source), so one .abi3.so serves every
# CPython 3 from 3.9 on that has the numpy it was built with. The library is linked in
# statically and its symbols are not exported (--exclude-libs).
add_library(geobound_python MODULE src/_geobound.c)
target_link_libraries(geobound_python PRIVATE geobound_static Python3::Module Python3::NumPy
                      geob_warnings)
target_link_options(geobound_python PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(geobound_python PROPERTIES
  OUTPUT_NAME _geobound PREFIX "" SUFFIX ".abi3.so"
  LIBRARY_OUTPUT_DIRECTORY "${GEOB_PYTHON_PACKAGE_DIR}"
  C_VISIBILITY_PRESET hidden)

# The pure-Python part, copied beside the extension at build time
# (with the type stubs and py.typed, PEP 561)
file(GLOB geob_python_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/geobound/*.py"
     "${CMAKE_CURRENT_SOURCE_DIR}/geobound/*.pyi" "${CMAKE_CURRENT_SOURCE_DIR}/geobound/py.typed")
set(geob_python_copies "")
foreach(src ${geob_python_sources})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT "${GEOB_PYTHON_PACKAGE_DIR}/${name}"
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different "${src}"
                             "${GEOB_PYTHON_PACKAGE_DIR}/${name}"
                     DEPENDS "${src}" VERBATIM)
  list(APPEND geob_python_copies "${GEOB_PYTHON_PACKAGE_DIR}/${name}")
endforeach()
add_custom_target(geobound_python_files ALL DEPENDS ${geob_python_copies})
add_dependencies(geobound_python geobound_python_files)

install(TARGETS geobound_python LIBRARY DESTINATION "${GEOB_PYTHON_INSTALL_DIR}/geobound"
        COMPONENT python)
install(FILES ${geob_python_sources} DESTINATION "${GEOB_PYTHON_INSTALL_DIR}/geobound"
        COMPONENT python)

if(GEOB_BUILD_TESTS)
  # A C program that writes the C API's results as raw doubles, for the bit-for-bit test.
  add_executable(geob_python_reference tests/reference.c)
  target_compile_definitions(geob_python_reference PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(geob_python_reference PRIVATE geobound_static geob_warnings m)

  set(geob_python_env
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "GEOB_EXAMPLE_DATA=${PROJECT_SOURCE_DIR}/examples/data"
    "GEOB_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/test_tmp"
    "GEOB_CLI=$<TARGET_FILE:geobound_cli>"
    "GEOB_REFERENCE=$<TARGET_FILE:geob_python_reference>")
  string(TOLOWER "${GEOB_SANITIZE}" geob_python_sanitize)
  if(geob_python_sanitize STREQUAL "thread")
    set(geob_python_skip "the interpreter cannot load a ThreadSanitizer extension")
  elseif(GEOB_SANITIZE)
    # The interpreter is not instrumented: AddressSanitizer's runtime must come first
    # (LD_PRELOAD). Python keeps its objects to the end, so leaks are not reported.
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE geob_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND geob_python_env "LD_PRELOAD=${geob_libasan}"
         "ASAN_OPTIONS=detect_leaks=0:abort_on_error=0" "GEOB_SANITIZED=1")
  endif()
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE geob_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT geob_rc EQUAL 0)
    message(WARNING "geobound: pytest is missing for ${Python3_EXECUTABLE}: test_python will "
                    "fail; install the Debian package python3-pytest (cmake/install-deps.sh)")
  endif()
  if(geob_python_skip)
    add_test(NAME test_python COMMAND ${CMAKE_COMMAND} -E echo
             "test_python skipped: ${geob_python_skip}")
  else()
    add_test(NAME test_python
             COMMAND "${Python3_EXECUTABLE}" -m pytest -q -rs -p no:cacheprovider
                     "${CMAKE_CURRENT_SOURCE_DIR}/tests"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    set_tests_properties(test_python PROPERTIES ENVIRONMENT "${geob_python_env}")
  endif()
  # pip's route (python/pyproject.toml), into a venv: a build of its own, in Release, so
  # the sanitizer builds leave it to the plain one
  if(NOT GEOB_SANITIZE)
    add_test(NAME test_pip COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_pip.sh"
             "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/pip")
    set_tests_properties(test_pip PROPERTIES TIMEOUT 600)
  endif()
endif()
