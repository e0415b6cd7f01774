#!/usr/bin/env bash
# Builds and runs every test, each stage timed (the README's "CI stages" has the figures):
#   format   every tracked C++ file against .clang-format (report only, see below)
#   werror   warnings-as-errors build, every test (unit, integration, fault; not the scale label)
#   tidy     clang-tidy (.clang-tidy) over common/ and services/ with the werror build's flags
#   asan     AddressSanitizer + UndefinedBehaviorSanitizer build without DDS: the unit tests
#   tsan     ThreadSanitizer build without DDS: the in-process transport tests (the readers' threads)
#   bench    a short smoke run of the benchmarks
# A test that skipped (GTEST_SKIP) shows as skipped in CTest; every stage says how many did, and why.
# Assumes deploy/install-deps.sh has run. Usage: deploy/test.sh [BUILD_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
root="${1:-build-ci}"
jobs="$(nproc)"
mkdir -p "$root"
timings=()
stage_start=0
begin() {
  echo "== $1"
  stage_start=$SECONDS
}
end() { timings+=("$(printf '%-8s %5d s' "$1" $((SECONDS - stage_start)))"); }

# Runs ctest with the given arguments; fails on a failed test, then prints the skipped ones with the
# reasons their tests printed.
run_ctest() {
  local dir="$1"
  shift
  local log="$dir/ctest.log"
  local rc=0
  ctest --test-dir "$dir" -j "$jobs" --output-on-failure "$@" 2>&1 | tee "$log" || rc=$?
  ((rc == 0)) || return "$rc"
  local skipped
  skipped="$(grep -c '(Skipped)' "$log" || true)"
  echo "-- $skipped test binaries skipped in $dir"
  if ((skipped > 0)); then
    grep '(Skipped)' "$log" | sed 's/^/   /'
    # GoogleTest prints "FILE:LINE: Skipped" and the reason's first line before "[  SKIPPED ]".
    grep -h -A1 ': Skipped$' "$dir/Testing/Temporary/LastTest.log" 2>/dev/null | grep -v '^--$' |
      sed 's/^/   /' | head -40 || true
  fi
  skips_total=$((skips_total + skipped))
}
skips_total=0

# Report only until the tree has been formatted once (clang-format -i over every tracked file):
# then drop --report-only and a badly formatted file fails CI.
begin format
# (Into a file, then its head: `| head` closing the pipe early would kill it with SIGPIPE, and
# pipefail would end CI here.)
mkdir -p "$root"
bash deploy/check-format.sh --report-only >"$root/format.log" 2>&1
head -3 "$root/format.log"
end format

begin werror
# -O2 without -g: the same code as RelWithDebInfo, a third less build time on 2 cores.
cmake -S . -B "$root/werror" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -DNDEBUG" \
  -DSWARMTRACK_WERROR=ON >/dev/null
cmake --build "$root/werror" -j "$jobs"
# Not here: the scale label, and the network loss sweeps (minutes each): ctest -L 'scale|loss_sweep'.
run_ctest "$root/werror" --timeout 600 -LE 'scale|loss_sweep'
end werror

# Report only for now: the findings are listed in the README ("CI stages") for their owners. Over
# the whole tree clang-tidy takes longer than the build on 2 cores; CI checks the 20 files changed
# most recently in the last 30 commits (~8 s each; TIDY=all: every file).
begin tidy
if [[ "${TIDY:-recent}" == all ]]; then
  bash deploy/check-tidy.sh "$root/werror" --report-only
else
  bash deploy/check-tidy.sh "$root/werror" --report-only --recent 30 --max-files 20
fi
end tidy

# The sanitizer stages cover what has been seen clean under them: the unit tests (ASan+UBSan) and
# the in-process transport's threads (TSan), both without DDS. Over the DDS integration tests
# ASan stops in Fast DDS 2.9.1 itself (new-delete-type-mismatch deleting a StatisticsReaderImpl as
# an RTPSReader, at every reader's deletion): README, "Tests and CI".
begin asan
# -O0 (Debug): at -O1, GCC 12 reports a false maybe-uninitialized inside std::regex under ASan, and
# -Werror makes it fatal. -g1: line tables for the reports' stacks, less build time than -g.
cmake -S . -B "$root/asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g1" \
  -DCMAKE_C_FLAGS_DEBUG="-O0 -g1" -DSWARMTRACK_WERROR=ON -DSWARMTRACK_SANITIZE=address \
  -DSWARMTRACK_WITH_DDS=OFF -DSWARMTRACK_BUILD_BENCHMARKS=OFF >/dev/null
# Only what the stage runs: bin/ and the selected tests' binaries (deploy/ci-targets.py).
mapfile -t asan_targets < <(python3 deploy/ci-targets.py "$root/asan" -L unit -LE heavy)
cmake --build "$root/asan" -j "$jobs" --target "${asan_targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Not the `heavy` label (the MPC and the in-process videography flight: Ceres solves by the
# thousand, minutes each under ASan on 2 cores): ctest --test-dir build-ci/asan -L heavy by hand.
run_ctest "$root/asan" -L unit -LE heavy --timeout 900
unset ASAN_OPTIONS UBSAN_OPTIONS
end asan

begin tsan
cmake -S . -B "$root/tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWARMTRACK_WERROR=ON \
  -DSWARMTRACK_SANITIZE=thread -DSWARMTRACK_WITH_DDS=OFF -DSWARMTRACK_BUILD_BENCHMARKS=OFF >/dev/null
tsan_tests='^transport_(inprocess|reader_delay)_test$'
cmake --build "$root/tsan" -j "$jobs" --target transport_inprocess_test transport_reader_delay_test
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/deploy/tsan.supp"
run_ctest "$root/tsan" -R "$tsan_tests" --timeout 900
unset TSAN_OPTIONS
end tsan

begin bench
"$root/werror/bin/tracking_benchmarks" --runs 3 --no-plots --out "$root/benchmark-smoke" >/dev/null
"$root/werror/bin/videography_bench" --quick --repeats 1 >/dev/null
"$root/werror/bin/chameleon_experiments" "$root/chameleon-smoke" --strict >/dev/null
# Recorder cost at 12 vehicles (issue 10): 0 missed, MB per vehicle-minute, CPU share (~25 s).
"$root/werror/bin/swarmtrack_recorder_bench" --strict --json "$root/recorder-bench.json" >/dev/null
end bench

echo "== stage times (this host, $jobs cores)"
printf '   %s\n' "${timings[@]}"
echo "all tests passed ($skips_total test binaries skipped, listed above)"
