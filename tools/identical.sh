#!/usr/bin/env bash
# Proves that a change moves no number: builds COMMIT_A and COMMIT_B (Release, Ninja, ccache when
# installed), each in its own temporary git worktree, runs with both binaries
#   - the main job (examples/niAl_al2o3_hot_pressing.toml, as tools/main-job.sh runs it) and
#   - the peer benchmark on sinterdem's own copy of its packing (bench/peer/: `generate`, then
#     200 + 2000 steps with a checkpoint at each stage end),
# and compares every output file byte for byte (tools/identical_compare.py): history.csv,
# track.csv, the specimen, every snapshot (particles and necks), the checkpoints; summary.json,
# case.toml and the checkpoints with their wall-clock fields, run paths and checksums masked.
# Prints a verdict per file; exit 0 when all are identical, 1 when any differs, 2 when a build
# or a run fails or the arguments are wrong.
#
#     bash tools/identical.sh COMMIT_A COMMIT_B [--count N] [--peer-count N] [--threads N]
#                             [--work DIR] [--keep]
#
#   --count N       main job on N particles instead of the case's count, the die radius scaled
#                   by (N / count)^(1/3) as tools/convergence/mass_scaling.sh does
#   --peer-count N  particles of the peer packing (default 20000, bench/peer/packing.toml)
#   --threads N     threads of every run (default: the case's, all cores); results do not
#                   depend on it, so this only sets the cost
#   --work DIR      folder for the worktrees, builds and outputs (default: a new one in /tmp)
#   --keep          keep the builds and outputs (always kept with --work)
#
# Both binaries run the inputs of the checkout this script belongs to (its case file and
# bench/peer/), so that only the code differs between the two runs.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd)
usage() { sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 2 ] || usage
A=$1 B=$2; shift 2
COUNT="" PEER_COUNT=20000 THREADS="" WORK="" KEEP=0
while [ $# -gt 0 ]; do
  case "$1" in
    --count) COUNT=${2:?--count needs a number}; shift 2 ;;
    --peer-count) PEER_COUNT=${2:?--peer-count needs a number}; shift 2 ;;
    --threads) THREADS=${2:?--threads needs a number}; shift 2 ;;
    --work) WORK=${2:?--work needs a folder}; KEEP=1; shift 2 ;;
    --keep) KEEP=1; shift ;;
    *) echo "identical: unknown option $1" >&2; usage ;;
  esac
done
for n in $COUNT $PEER_COUNT $THREADS; do
  [[ $n =~ ^[1-9][0-9]*$ ]] || { echo "identical: '$n' is not a positive integer" >&2; exit 2; }
done
SHA_A=$(git rev-parse --verify "$A^{commit}") || { echo "identical: no commit $A" >&2; exit 2; }
SHA_B=$(git rev-parse --verify "$B^{commit}") || { echo "identical: no commit $B" >&2; exit 2; }
source tools/deps.sh
sinterdem_install_missing

CASE=examples/niAl_al2o3_hot_pressing.toml
[ -n "$WORK" ] || WORK=$(mktemp -d /tmp/sinterdem-identical.XXXXXX)
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
cleanup() {
  for s in a b; do
    [ -d "$WORK/$s/src" ] && git -C "$REPO" worktree remove --force "$WORK/$s/src" 2>/dev/null
  done
  git -C "$REPO" worktree prune
  [ "$KEEP" -eq 1 ] || rm -rf "$WORK"
}
trap cleanup EXIT

# Each side builds in WORK/{a,b}/build from WORK/{a,b}/src: with ccache's base folder at WORK the
# two builds see the same relative paths, so the second one is served from the cache.
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR=$WORK CCACHE_NOHASHDIR=true
fi
build() {  # side commit
  local dir=$WORK/$1
  rm -rf "$dir"; mkdir -p "$dir"
  git -C "$REPO" worktree add --detach "$dir/src" "$2" >/dev/null 2>"$dir/worktree.err" ||
    { cat "$dir/worktree.err" >&2; exit 2; }
  echo "identical: building $1 = $(git log -1 --format='%h %s' "$2")" >&2
  (cd "$dir/src" && cmake -S . -B "$dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSINTERDEM_TESTS=OFF \
      -DSINTERDEM_BENCH=OFF "${launcher[@]}" >"$dir/build.log" 2>&1 &&
    cmake --build "$dir/build" --target sinterdem >>"$dir/build.log" 2>&1) ||
    { tail -30 "$dir/build.log" >&2; echo "identical: the build of $2 failed ($dir/build.log)" >&2; exit 2; }
}
build a "$SHA_A"
build b "$SHA_B"

# The reduced main job: the case's count and die radius, the radius scaled with the count.
main_args=()
if [ -n "$COUNT" ]; then
  read -r DIE RADIUS < <(/usr/bin/python3 - "$CASE" "$COUNT" <<'PY'
import sys, tomllib
c = tomllib.load(open(sys.argv[1], "rb"))
die = next(w for w in c["wall"] if w.get("type") == "cylinder")
print(die["name"], repr(die["radius"] * (int(sys.argv[2]) / c["particles"]["generate"]["count"]) ** (1 / 3)))
PY
)
  main_args=(--set "particles.generate.count=$COUNT" --set "wall.$DIE.radius=$RADIUS")
  echo "identical: main job on $COUNT particles, die radius $RADIUS m" >&2
fi
thread_args=()
[ -z "$THREADS" ] || thread_args=(--threads "$THREADS")
# As tools/main-job.sh: spin briefly at barriers unless the caller chose a wait policy.
if [ -z "${OMP_WAIT_POLICY:-}" ]; then export GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-20000}; fi

run() {  # side what command...
  local side=$1 what=$2; shift 2
  local log=$WORK/$side/$what.log
  local start=$(date +%s)
  local rc=0
  "$@" >"$log" 2>&1 || rc=$?
  if [ $rc -ne 0 ]; then
    tail -20 "$log" >&2
    echo "identical: the $what run of $side failed (exit $rc, $log); nothing compared" >&2
    exit 2
  fi
  echo "identical: $side $what: $(( $(date +%s) - start )) s" >&2
}
for side in a b; do
  bin=$WORK/$side/build/sinterdem out=$WORK/$side/out
  mkdir -p "$out"
  run $side main "$bin" run "$CASE" --out "$out/main" --quiet "${thread_args[@]}" "${main_args[@]}"
  run $side peer-generate "$bin" generate bench/peer/packing.toml --out "$out/peer-packing" --quiet \
    "${thread_args[@]}" --set "particles.generate.count=$PEER_COUNT"
  run $side peer-case /usr/bin/python3 bench/peer/make_case.py "$out/peer-packing" "$out/peer"
  run $side peer "$bin" run "$out/peer/peer.toml" --out "$out/peer/run" --quiet "${thread_args[@]}"
done

echo "identical: A = $(git log -1 --format='%h %s' "$SHA_A")"
echo "identical: B = $(git log -1 --format='%h %s' "$SHA_B")"
/usr/bin/python3 tools/identical_compare.py "$WORK/a/out" "$WORK/b/out"
