#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in their own folder and runs each for a bounded time:
#   bash tools/fuzz.sh [SECONDS_PER_TARGET]     (default 60; SINTERDEM_FUZZ_TARGETS picks targets)
# Seeds: fuzz/seeds/<target>, the examples, and the corpus earlier runs left in <dir>/corpus.
# A crash, sanitizer report, leak, timeout (10 s for one input) or out-of-memory fails the
# script; the input that caused it is kept in <dir>/findings/<target>/ and can be replayed with
#   <dir>/fuzz/fuzz_<target> <dir>/findings/<target>/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/deps.sh
sinterdem_install_missing "${SINTERDEM_FUZZ_PACKAGES[@]}"
dir=${SINTERDEM_FUZZ_DIR:-build-fuzz}
seconds=${1:-${SINTERDEM_FUZZ_SECONDS:-60}}
targets=${SINTERDEM_FUZZ_TARGETS:-case particles}

CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DSINTERDEM_FUZZ=ON -DSINTERDEM_TESTS=OFF \
  -DSINTERDEM_BENCH=OFF >/dev/null
for t in $targets; do cmake --build "$dir" --target "fuzz_$t"; done

# The particle files the case seeds name (fuzz/files, and the examples' own).
export SINTERDEM_FUZZ_FILES=$PWD/$dir/files
mkdir -p "$SINTERDEM_FUZZ_FILES" "$dir/seeds/case" "$dir/seeds/particles"
cp fuzz/files/*.csv examples/*.csv "$SINTERDEM_FUZZ_FILES/"
cp examples/*.toml "$dir/seeds/case/"
cp examples/*.csv "$dir/seeds/particles/"

for t in $targets; do
  mkdir -p "$dir/corpus/$t" "$dir/findings/$t"
  echo "fuzzing $t for $seconds s" >&2
  # -max_len: a case or particle file of 64 kB already has every structure the readers know.
  "$dir/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$dir/findings/$t/" \
    "$dir/corpus/$t" "fuzz/seeds/$t" "$dir/seeds/$t" 2>"$dir/findings/$t/log.txt" || {
    tail -n 60 "$dir/findings/$t/log.txt" >&2
    echo "fuzz_$t found a problem; the input is in $dir/findings/$t/" >&2
    exit 1
  }
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ +DONE)" "$dir/findings/$t/log.txt" >&2 || true
done
