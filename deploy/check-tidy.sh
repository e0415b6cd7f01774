#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) over the C++ sources of common/ and services/, with the
# flags of a configured build's compile_commands.json (the generated DDS headers must exist: build
# first). Prints every warning; exit 1 when there is one, 0 with --report-only.
# Usage: deploy/check-tidy.sh BUILD_DIR [--report-only] [--recent N]
#   --recent N: only the files the last N commits changed (falls back to all without git history).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:?usage: deploy/check-tidy.sh BUILD_DIR [--report-only]}"
report_only=0
recent=""
shift
while (($#)); do
  case "$1" in
    --report-only) report_only=1 ;;
    --recent) recent="${2:?--recent needs a number}"; shift ;;
    *) echo "check-tidy: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
[[ -f "$build/compile_commands.json" ]] || { echo "check-tidy: no $build/compile_commands.json" >&2; exit 2; }
command -v run-clang-tidy >/dev/null || { echo "check-tidy: run-clang-tidy not installed" >&2; exit 2; }
log="$build/clang-tidy.log"
# Only our translation units (not generated code, not tests): the regex is matched against the
# compile database's absolute paths.
files="$PWD/(common|services)/.*\.cc$"
if [[ -n "$recent" ]] && git rev-parse -q --verify "HEAD~$recent" >/dev/null 2>&1; then
  changed="$(git diff --name-only "HEAD~$recent" HEAD -- 'common/*.cc' 'services/*.cc' | while read -r f; do
    [[ -f "$f" ]] && printf '%s|' "$PWD/$f"; done)"
  if [[ -z "$changed" ]]; then
    echo "check-tidy: no C++ file of common/ or services/ changed in the last $recent commits"
    exit 0
  fi
  files="(${changed%|})"
  echo "check-tidy: the $(tr -cd '|' <<<"$changed" | wc -c) files the last $recent commits changed"
fi
run-clang-tidy -p "$build" -j "$(nproc)" -quiet "$files" >"$log" 2>&1 || true
# One line per finding: "path:line:col: warning|error: message [check]".
findings="$(grep -E '^/.*:[0-9]+:[0-9]+: (warning|error):' "$log" | sort -u || true)"
count=0
[[ -n "$findings" ]] && count="$(printf '%s\n' "$findings" | wc -l)"
echo "check-tidy: $count findings in common/ and services/ (full output: $log)"
[[ -n "$findings" ]] && printf '%s\n' "$findings" | sed "s|^$PWD/|  |"
if ((count > 0 && report_only == 0)); then exit 1; fi
exit 0
