#!/usr/bin/env bash
# Checks that every tracked C++ source (src/, app/, python/, tests/, bench/, fuzz/) matches .clang-format;
# run by ctest (Build.SourcesMatchClangFormat). Prints the files that differ and exits 1 then.
# Fix them with: clang-format -i FILE...
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"
mapfile -t files < <(git ls-files 'src/*' 'app/*' 'python/*' 'tests/*' 'bench/*' 'fuzz/*' | grep -E '\.(cpp|hpp)$')
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -ne 0 ]; then
  echo "not formatted as .clang-format says (clang-format -i):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "${#files[@]} files match .clang-format"
