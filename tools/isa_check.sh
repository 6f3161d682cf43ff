#!/usr/bin/env bash
# Same numbers on any x86-64 processor and on every kernel path: builds sinterdem for baseline
# x86-64 (SSE2, no AVX) in its own folder and runs a short hot-pressing study (300 particles:
# generation, frictional contacts, necks, bonds, walls, servo, thermal expansion) with the build of
# tools/test.sh (the machine's own instruction set, CMakeLists.txt) on two threads, and compares it
# with the same study run by
#   - the portable build on one thread, with the widest kernels this processor runs and with the
#     base ones (SINTERDEM_ISA=base: no AVX anywhere);
#   - the native build with each lower kernel path the processor runs (SINTERDEM_ISA, the sets that
#     `sinterdem --version` lists; src/sinterdem/simd/README.md).
# Every output file must be the same to the byte, except the wall-clock figures of summary.json,
# the run's own paths, and the checkpoints (checkpoint/*.bin: each holds the wall time, and a
# checksum over it).
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/deps.sh
sinterdem_install_missing
native=${1:-build}
portable=${SINTERDEM_PORTABLE_DIR:-build-portable}
[ -x "$native/sinterdem" ] || sinterdem_build "$native"
cmake -S . -B "$portable" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSINTERDEM_CPU=x86-64 -DSINTERDEM_TESTS=OFF \
  -DSINTERDEM_BENCH=OFF >/dev/null
cmake --build "$portable" --target sinterdem
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(examples/niAl_al2o3_hot_pressing.toml --set particles.generate.count=300 --set wall.die.radius=2.5e-5
  --force --quiet)
# The kernel paths this processor runs: "instruction sets: base avx2 avx512 (in use: avx512)".
read -r -a isas < <(env -u SINTERDEM_ISA "$native/sinterdem" --version | sed -n 's/^instruction sets: \([a-z0-9 ]*\) (.*/\1/p')
[ ${#isas[@]} -gt 0 ] || { echo "isa_check: $native/sinterdem --version names no instruction sets" >&2; exit 1; }
widest=${isas[${#isas[@]}-1]}
env -u SINTERDEM_ISA "$native/sinterdem" run "${args[@]}" --out "$work/native" --threads 2 2>/dev/null
runs=()
SINTERDEM_ISA=$widest "$portable/sinterdem" run "${args[@]}" --out "$work/portable-$widest" --threads 1 2>/dev/null
runs+=("portable-$widest")
if [ "$widest" != base ]; then
  SINTERDEM_ISA=base "$portable/sinterdem" run "${args[@]}" --out "$work/portable-base" --threads 1 2>/dev/null
  runs+=(portable-base)
fi
for isa in "${isas[@]}"; do
  [ "$isa" = "$widest" ] && continue
  SINTERDEM_ISA=$isa "$native/sinterdem" run "${args[@]}" --out "$work/native-$isa" --threads 2 2>/dev/null
  runs+=("native-$isa")
done
status=0
cd "$work/native"
# summary.json without its wall-clock times and thread counts; case.toml without the folder it names.
strip() { grep -v -E 'seconds"|"threads"' "$1"; }
for run in "${runs[@]}"; do
  for f in $(find . -type f ! -name summary.json ! -name case.toml ! -path './checkpoint/*' | sort); do
    cmp -s "$f" "../$run/$f" || { echo "isa_check: $f differs between native and $run" >&2; status=1; }
  done
  diff <(strip summary.json) <(strip "../$run/summary.json") >&2 ||
    { echo "isa_check: summary.json differs between native and $run" >&2; status=1; }
  diff <(sed "s|$work/native||" case.toml) <(sed "s|$work/$run||" "../$run/case.toml") >&2 ||
    { echo "isa_check: case.toml differs between native and $run" >&2; status=1; }
done
[ $status -eq 0 ] && echo "isa_check: the $(find . -type f | wc -l) output files agree between native (${widest}) and ${runs[*]}" >&2
exit $status
