#!/bin/sh
# usage: isa_kernels_share_no_code.sh NM ARCHIVE
# Fails, listing them, if an object of a kernel built for one instruction set (*_base.cpp.o,
# *_avx2.cpp.o, *_avx512.cpp.o: cmake/SinterdemIsa.cmake) defines a weak or unique symbol: an
# inline function or template from a header (or its static data). The linker keeps one copy of
# such a symbol for the whole program and may keep this one, built for another instruction set
# than its callers' (src/sinterdem/simd/README.md).
nm=$1
archive=$2
members=$("$nm" -A --defined-only "$archive" 2>/dev/null | awk -F: '$2 ~ /_(base|avx2|avx512)\.cpp\.o$/ { print $2 }' | sort -u)
if [ -z "$members" ]; then
  echo "$archive holds no kernel objects (*_base.cpp.o, *_avx2.cpp.o, *_avx512.cpp.o)" >&2
  exit 1
fi
found=$("$nm" -A -C --defined-only "$archive" | awk -F: '$2 ~ /_(base|avx2|avx512)\.cpp\.o$/' |
  awk '$2 ~ /^[WVu]$/ && $3 != "DW.ref.__gxx_personality_v0"')  # (the exception tables' pointer)
if [ -n "$found" ]; then
  echo "kernel objects define symbols the linker may share with other files:" >&2
  echo "$found" | head -20 >&2
  exit 1
fi
exit 0
