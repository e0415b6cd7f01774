#!/usr/bin/env bash
# Checks every tracked C++ file (git ls-files) against .clang-format without changing any; lists
# the files that differ. Exit 1 when one differs, 0 with --report-only (prints the same list).
# Fix them all: git ls-files '*.cc' '*.h' '*.hpp' '*.cpp' '*.inc' | xargs clang-format -i
# Usage: deploy/check-format.sh [--report-only]
set -euo pipefail
cd "$(dirname "$0")/.."
report_only=0
[[ "${1:-}" == "--report-only" ]] && report_only=1
command -v clang-format >/dev/null || { echo "check-format: clang-format not installed" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cc' '*.h' '*.hpp' '*.cpp' '*.inc')
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
echo "check-format: ${#bad[@]} of ${#files[@]} C++ files differ from .clang-format ($(clang-format --version | head -1))"
for f in "${bad[@]}"; do echo "  $f"; done
if ((${#bad[@]} > 0 && report_only == 0)); then
  echo "fix: git ls-files '*.cc' '*.h' '*.hpp' '*.cpp' '*.inc' | xargs clang-format -i" >&2
  exit 1
fi
exit 0
