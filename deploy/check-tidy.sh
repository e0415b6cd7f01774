#!/usr/bin/env bash
# Runs clang-tidy (checks in .clang-tidy) over the C++ sources of common/ and services/, with the
# flags of a configured build's compile_commands.json (the generated DDS headers must exist: build
# first). Prints every warning; exit 1 when there is one, 0 with --report-only.
# Usage: deploy/check-tidy.sh BUILD_DIR [--report-only] [--recent N [--max-files M]]
#   --recent N: only the files the last N commits changed (falls back to all without git history).
#   --max-files M: of those, the M changed most recently (clang-tidy takes ~8 s per file on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:?usage: deploy/check-tidy.sh BUILD_DIR [--report-only]}"
report_only=0
recent=""
max_files=""
shift
while (($#)); do
  case "$1" in
    --report-only) report_only=1 ;;
    --recent) recent="${2:?--recent needs a number}"; shift ;;
    --max-files) max_files="${2:?--max-files needs a number}"; shift ;;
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
  # Newest first: git log lists each commit's files, the first mention of a file is its latest change.
  # (awk takes the first M of the files that still exist: no `head`, whose early exit would be a
  # SIGPIPE failure under pipefail.)
  changed="$(git log --format= --name-only -n "$recent" -- 'common/*.cc' 'services/*.cc' |
    awk -v max="${max_files:-0}" -v pwd="$PWD" 'NF && !seen[$0]++ && (system("test -f \"" $0 "\"") == 0) {
      if (max > 0 && n >= max) next; n++; printf "%s/%s|", pwd, $0 }')"
  if [[ -z "$changed" ]]; then
    echo "check-tidy: no C++ file of common/ or services/ changed in the last $recent commits"
    exit 0
  fi
  files="(${changed%|})"
  echo "check-tidy: the $(tr -cd '|' <<<"$changed" | wc -c) files the last $recent commits changed${max_files:+ (at most $max_files, newest first)}"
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
