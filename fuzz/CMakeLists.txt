# libFuzzer targets (clang only; configure with CXX=clang++ -DSINTERDEM_FUZZ=ON, see tools/fuzz.sh):
# the case reader and the particle CSV reader. The sources they need are compiled again with
# coverage instrumentation and ASan/UBSan; toml++ is used header-only so that its parser is
# instrumented too (the Debian package otherwise links its prebuilt shared library).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SINTERDEM_FUZZ needs clang: configure with CXX=clang++")
endif()

set(SINTERDEM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g -O1 -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_config.hpp)
add_library(sinterdem_fuzz_io STATIC
  ${PROJECT_SOURCE_DIR}/src/sinterdem/core/error.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/case_checks.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/case_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/case_schema.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/overrides.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/particle_file.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/particle_placement.cpp
  ${PROJECT_SOURCE_DIR}/src/sinterdem/io/toml_guard.cpp)
target_include_directories(sinterdem_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(sinterdem_fuzz_io PUBLIC ${SINTERDEM_FUZZ_FLAGS})
target_link_options(sinterdem_fuzz_io PUBLIC -fsanitize=address,undefined)
target_link_libraries(sinterdem_fuzz_io PUBLIC fmt::fmt)

foreach(target case particles)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE sinterdem_fuzz_io)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${target} PRIVATE SINTERDEM_FUZZ_FILES="${CMAKE_CURRENT_SOURCE_DIR}/files")
endforeach()
