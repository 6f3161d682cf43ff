#!/bin/sh
# usage: no_fused_multiply_add.sh OBJDUMP BINARY...
# Fails, listing them, if a binary holds a fused multiply-add instruction (vfmadd..., vfmsub...,
# vfnmadd..., vfnmsub..., vfmaddsub..., vfmsubadd...): they round differently from a product and
# a sum, so a build with them would give other numbers than the portable x86-64 build
# (CMakeLists.txt, instruction set).
objdump=$1
shift
status=0
for binary in "$@"; do
  found=$("$objdump" -d --no-show-raw-insn -C "$binary" | awk '/^[0-9a-f]+ <.*>:$/ { fn = $0 } /\tvfn?m(add|sub)/ { print fn ": " $0 }')
  if [ -n "$found" ]; then
    echo "$binary holds fused multiply-adds:" >&2
    echo "$found" | head -20 >&2
    status=1
  fi
done
exit $status
