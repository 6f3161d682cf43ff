cmake_minimum_required(VERSION 3.25)
project(sinterdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SINTERDEM_WERROR "Treat warnings as errors" ON)
option(SINTERDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SINTERDEM_TESTS "Build the tests" ON)
option(SINTERDEM_BENCH "Build the micro-benchmarks" ON)
option(SINTERDEM_FUZZ "Build the libFuzzer targets (clang only; tools/fuzz.sh)" OFF)

# Instruction set of the code outside the kernels that have a build per instruction set
# (cmake/SinterdemIsa.cmake: those are chosen at run time, in every build). The results depend on
# neither: no fused multiply-adds anywhere (-ffp-contract=off; they round differently) and no
# reassociation (no -ffast-math), so every build computes the same IEEE operations in the same
# order, and a run gives the same numbers to the bit on any x86-64 processor (tools/isa_check.sh
# compares a portable build and every kernel path with this one). What the level changes is speed:
# x86-64-v4 (AVX-512) gives the force pass 32 vector registers (docs/performance.md). "auto" takes
# the highest level the building machine runs; set SINTERDEM_CPU=x86-64 for a binary that runs on
# any x86-64 processor (it still takes the AVX2 and AVX-512 kernels where the processor has them).
set(SINTERDEM_CPU "auto" CACHE STRING "Instruction set: auto, x86-64, x86-64-v2, x86-64-v3 or x86-64-v4")
set(sinterdem_march "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(SINTERDEM_CPU STREQUAL "auto")
    try_run(sinterdem_cpu_ran sinterdem_cpu_built ${CMAKE_BINARY_DIR}/cpu_level
      SOURCES ${PROJECT_SOURCE_DIR}/cmake/cpu_level.cpp
      CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${PROJECT_SOURCE_DIR}/src"
      RUN_OUTPUT_VARIABLE sinterdem_cpu_level)
    if(sinterdem_cpu_built AND sinterdem_cpu_ran EQUAL 0 AND sinterdem_cpu_level GREATER 1)
      set(sinterdem_march "x86-64-v${sinterdem_cpu_level}")
    else()
      set(sinterdem_march "x86-64")
    endif()
  else()
    set(sinterdem_march "${SINTERDEM_CPU}")
  endif()
  message(STATUS "sinterdem: instruction set ${sinterdem_march}")
  add_compile_options(-march=${sinterdem_march})
endif()
# GCC 12's straight-line (SLP) vectoriser fuses a product and a sum into vfmaddsub even with
# -ffp-contract=off (seen in a Jacobi rotation); it gains nothing measurable here, so it is off.
# The test Build.NoFusedMultiplyAdd fails if a fused multiply-add reaches the binary anyway.
add_compile_options(-ffp-contract=off $<$<CXX_COMPILER_ID:GNU>:-fno-tree-slp-vectorize>
  $<$<CXX_COMPILER_ID:Clang>:-fno-slp-vectorize>)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(NLopt REQUIRED)  # libnlopt-dev (tools/deps.sh): the calibration's optimizer

add_library(sinterdem_warnings INTERFACE)
target_compile_options(sinterdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${SINTERDEM_WERROR}>:-Werror>)
if(SINTERDEM_SANITIZE)
  target_compile_options(sinterdem_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(sinterdem_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Release builds: no -ffast-math (IEEE semantics keep results reproducible), but let the compiler
# vectorise and inline freely.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

file(GLOB_RECURSE SINTERDEM_SOURCES CONFIGURE_DEPENDS src/sinterdem/*.cpp)
# The batched bond and neck laws, at the build's instruction set: no errno from sqrt and no
# trapping floating-point exceptions, so their branches become selects; neither changes a result.
set_source_files_properties(src/sinterdem/contact/bond_batch.cpp src/sinterdem/contact/neck_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
add_library(sinterdem_lib STATIC ${SINTERDEM_SOURCES})
# Files named *_base.cpp, *_avx2.cpp and *_avx512.cpp: kernels for one instruction set each, all
# built, chosen at run time.
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(SinterdemIsa)
sinterdem_isa_variants(sinterdem_lib)
target_include_directories(sinterdem_lib PUBLIC src)
target_link_libraries(sinterdem_lib PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus PRIVATE NLopt::nlopt sinterdem_warnings)
target_compile_definitions(sinterdem_lib PUBLIC SINTERDEM_VERSION="${PROJECT_VERSION}"
  SINTERDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sinterdem app/main.cpp)
target_link_libraries(sinterdem PRIVATE sinterdem_lib CLI11::CLI11 sinterdem_warnings)

include(GNUInstallDirs)
add_subdirectory(python)
# The report finds its package (sinterdem.report) beside the binary: in build/python, or installed
# under <prefix>/SINTERDEM_PYTHON_INSTALL_DIR (study/report_tool.cpp).
set_source_files_properties(src/sinterdem/study/report_tool.cpp PROPERTIES
  COMPILE_DEFINITIONS "SINTERDEM_PYTHON_INSTALL_DIR=\"${SINTERDEM_PYTHON_INSTALL_DIR}\"")

if(SINTERDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SINTERDEM_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SINTERDEM_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# `cmake --install`: the binary, and the Python package (python/CMakeLists.txt) with the report
# the binary runs.
install(TARGETS sinterdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
