#!/usr/bin/env bash
# The one C style of the tree (.clang-format; docs/style.md): every tracked C/C++ source must be as
# clang-format-14 writes it. Fails listing the files that are not; `bash .ci/format_check.sh --fix`
# rewrites them in place.
set -euo pipefail
cd "$(dirname "$0")/.."
CF=$(command -v clang-format-14 || command -v clang-format || true)
[ -n "$CF" ] || { echo "format_check: clang-format-14 not installed (bash .ci/setup.sh installs it)"; exit 1; }
mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp')
if [ "${1:-}" = "--fix" ]; then
  # clang-format 14 splits runs of semicolon-less macro calls (X-macro lists) one line per pass
  for _ in $(seq 1 20); do
    "$CF" -i "${files[@]}"
    "$CF" --dry-run --Werror "${files[@]}" >/dev/null 2>&1 && exit 0
  done
  echo "format_check: clang-format did not settle after 20 passes"; exit 1
fi
bad=()
for f in "${files[@]}"; do
  "$CF" --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "format_check: ${#bad[@]} file(s) differ from .clang-format (run: bash .ci/format_check.sh --fix):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "format_check: ${#files[@]} files follow .clang-format"
