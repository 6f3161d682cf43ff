# The Python package sinterdem (docs/python.md), assembled in build/python/sinterdem: its Python
# files copied from python/sinterdem, and the extension module _core built there when pybind11
# (Debian: pybind11-dev) is found. Without pybind11 the pure-Python part (read_results, the report)
# is still assembled, so that `sinterdem report` works.
set(SINTERDEM_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python/sinterdem)

file(GLOB_RECURSE sinterdem_python_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/sinterdem
     ${CMAKE_CURRENT_SOURCE_DIR}/sinterdem/*.py ${CMAKE_CURRENT_SOURCE_DIR}/sinterdem/*.toml)
set(sinterdem_python_copies "")
foreach(f IN LISTS sinterdem_python_sources)
  add_custom_command(OUTPUT ${SINTERDEM_PYTHON_BUILD_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sinterdem/${f}
            ${SINTERDEM_PYTHON_BUILD_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sinterdem/${f} VERBATIM)
  list(APPEND sinterdem_python_copies ${SINTERDEM_PYTHON_BUILD_DIR}/${f})
endforeach()
add_custom_target(sinterdem_python_files ALL DEPENDS ${sinterdem_python_copies})
# __version__, also where the compiled module is missing.
file(CONFIGURE OUTPUT ${SINTERDEM_PYTHON_BUILD_DIR}/_version.py
     CONTENT "version = \"${PROJECT_VERSION}\"  # written by python/CMakeLists.txt\n")

# Debian's interpreter, the one the report and the tests run (/usr/bin/python3).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(SINTERDEM_SANITIZE)
  # An instrumented module needs the sanitizer runtime loaded before the interpreter.
  message(STATUS "sinterdem: sanitizer build: the Python module _core is not built")
elseif(pybind11_FOUND)
  pybind11_add_module(sinterdem_python MODULE NO_EXTRAS src/module.cpp)
  set_target_properties(sinterdem_python PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${SINTERDEM_PYTHON_BUILD_DIR})
  target_link_libraries(sinterdem_python PRIVATE sinterdem_lib sinterdem_warnings)
  # The module is a shared object, so the library it links is position-independent; without
  # semantic interposition its calls bind locally, as in the executable.
  set_target_properties(sinterdem_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(sinterdem_lib PRIVATE -fno-semantic-interposition)
  add_dependencies(sinterdem_python sinterdem_python_files)
  message(STATUS "sinterdem: Python module in ${SINTERDEM_PYTHON_BUILD_DIR}")
else()
  message(STATUS "sinterdem: pybind11 not found (Debian: pybind11-dev): the Python module _core is not built")
endif()

# `cmake --install`: the package where Debian's python3 finds it (dist-packages of the prefix:
# lib/python3/dist-packages under /usr, lib/python3.X/dist-packages under /usr/local).
if(NOT SINTERDEM_PYTHON_INSTALL_DIR)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR NOT Python3_FOUND)
    set(SINTERDEM_PYTHON_INSTALL_DIR lib/python3/dist-packages)
  else()
    set(SINTERDEM_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  endif()
endif()
set(SINTERDEM_PYTHON_INSTALL_DIR ${SINTERDEM_PYTHON_INSTALL_DIR} PARENT_SCOPE)
install(DIRECTORY sinterdem DESTINATION ${SINTERDEM_PYTHON_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "*.toml" PATTERN "__pycache__" EXCLUDE)
install(FILES ${SINTERDEM_PYTHON_BUILD_DIR}/_version.py DESTINATION ${SINTERDEM_PYTHON_INSTALL_DIR}/sinterdem)
if(TARGET sinterdem_python)
  install(TARGETS sinterdem_python LIBRARY DESTINATION ${SINTERDEM_PYTHON_INSTALL_DIR}/sinterdem)
endif()
