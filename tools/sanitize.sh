#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer and UndefinedBehaviorSanitizer (g++) in its own
# folder and runs it: every unit test and every physics test. Extra arguments go to ctest
# (e.g. -L unit, -R CaseReader). Any finding stops the test that made it, which then fails.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/deps.sh
sinterdem_install_missing
dir=${SINTERDEM_SANITIZE_DIR:-build-asan}
# -O1 keeps the instrumented physics tests fast enough; -g1 (line tables only) names the lines
# in reports and compiles in about 25 % less CPU time than -g (465 s against 613 s);
# _GLIBCXX_ASSERTIONS checks indices of std::vector and friends, which ASan cannot see within capacity.
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -D_GLIBCXX_ASSERTIONS" \
  -DSINTERDEM_SANITIZE=ON -DSINTERDEM_BENCH=OFF >/dev/null
cmake --build "$dir"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" --timeout 1200 "$@"
