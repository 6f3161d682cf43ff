# Kernels built once per instruction set and chosen at run time (src/sinterdem/simd/README.md).
#
# sinterdem_isa_variants(<target>): each source of <target> named <name>_base.cpp,
# <name>_avx2.cpp or <name>_avx512.cpp is compiled for baseline x86-64, x86-64-v3 (AVX2) or
# x86-64-v4 (AVX-512), whatever instruction set (SINTERDEM_CPU) the rest of the build targets: its
# -march comes after the build's and wins. Every variant is built in every x86-64 build; the code
# calling it takes the widest the processor runs (simd/dispatch.hpp). Elsewhere only the base
# variants are built, with the build's own flags, and SDEM_SIMD_X86 is 0.
#
# No variant may round differently from another: -ffp-contract=off (as everywhere) and, with GCC,
# no FMA instructions at all (-mno-fma; clang ties AVX-512 to FMA); Build.NoFusedMultiplyAdd
# checks the binaries. -fno-math-errno and -fno-trapping-math change no result (no errno from
# sqrt, no assumption that floating-point exceptions trap) and let the branches of a lane-wise law
# become selects.
set(SINTERDEM_ISA_FLAGS_base -march=x86-64)
set(SINTERDEM_ISA_FLAGS_avx2 -march=x86-64-v3 $<$<CXX_COMPILER_ID:GNU>:-mno-fma>)
set(SINTERDEM_ISA_FLAGS_avx512 -march=x86-64-v4 $<$<CXX_COMPILER_ID:GNU>:-mno-fma>)
set(SINTERDEM_ISA_FLAGS_common -ffp-contract=off -fno-math-errno -fno-trapping-math)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(SINTERDEM_ISA_X86 ON)
else()
  set(SINTERDEM_ISA_X86 OFF)
endif()

function(sinterdem_isa_variants target)
  get_target_property(sources ${target} SOURCES)
  foreach(source IN LISTS sources)
    if(NOT source MATCHES "_(base|avx2|avx512)\\.cpp$")
      continue()
    endif()
    set(isa ${CMAKE_MATCH_1})
    if(SINTERDEM_ISA_X86)
      set(flags ${SINTERDEM_ISA_FLAGS_${isa}} ${SINTERDEM_ISA_FLAGS_common})
    elseif(isa STREQUAL "base")
      set(flags ${SINTERDEM_ISA_FLAGS_common})
    else()
      set_source_files_properties(${source} PROPERTIES HEADER_FILE_ONLY ON)  # not compiled
      continue()
    endif()
    set_source_files_properties(${source} PROPERTIES COMPILE_OPTIONS "${flags}")
  endforeach()
  target_compile_definitions(${target} PRIVATE SDEM_SIMD_X86=$<BOOL:${SINTERDEM_ISA_X86}>)
endfunction()
