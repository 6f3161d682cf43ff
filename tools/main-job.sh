#!/usr/bin/env bash
# The main job: install what is missing, build, run the NiAl/Al2O3 hot-pressing study and write
# its results, plots and report. Results go to a new folder results/<case>-<date> each time
# (nothing is overwritten). `bash tools/main-job.sh CASE.toml` runs another case the same way.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/deps.sh
sinterdem_install_missing
sinterdem_build build
CASE=${1:-examples/niAl_al2o3_hot_pressing.toml}
OUT=results/$(basename "$CASE" .toml)-$(date +%Y%m%d-%H%M%S)
# At a barrier a thread spins for a bounded time (GOMP_SPINCOUNT: some tens of microseconds), then
# sleeps. The study's steps (about a millisecond each) pass several barriers: sleeping at every one
# (OMP_WAIT_POLICY=PASSIVE) cost a sixth of the run in system calls, while a partner descheduled
# on a shared machine is not spun on for long. Either variable set by the caller wins.
if [ -z "${OMP_WAIT_POLICY:-}" ]; then export GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-20000}; fi
start=$(date +%s)
./build/sinterdem run "$CASE" --out "$OUT"
./build/sinterdem report "$OUT"
echo "results: $OUT (report: $OUT/report.md; $(( $(date +%s) - start )) s)"
