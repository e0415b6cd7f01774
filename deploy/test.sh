#!/usr/bin/env bash
# Builds and runs every test, each stage timed (the README's "CI stages" has the figures):
#   format   every tracked C++ file against .clang-format (report only, see below)
#   werror   warnings-as-errors build, every test (unit, integration, fault; not the scale label)
#   tidy     clang-tidy (.clang-tidy) over common/ and services/ with the werror build's flags
#   asan     AddressSanitizer + UndefinedBehaviorSanitizer build with DDS: the unit tests, then the
#            DDS tests labelled sanitize_dds (transport on both vendors, swarms under hostile input, the
#            live view, the chameleon and heartbeat services, the secured wire, DDS Security)
#   tsan     ThreadSanitizer build of the transport and the services: the tests labelled
#            sanitize_thread (transport on every vendor) and short launches of the bearing-only,
#            chameleon and videography services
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
# the whole tree clang-tidy takes longer than the build on 2 cores; CI checks the 10 files changed
# most recently in the last 30 commits (~10 s each; TIDY=all: every file).
begin tidy
if [[ "${TIDY:-recent}" == all ]]; then
  bash deploy/check-tidy.sh "$root/werror" --report-only
else
  bash deploy/check-tidy.sh "$root/werror" --report-only --recent 30 --max-files 10
fi
end tidy

# Sanitizer reports go to files (log_path=DIR/NAME.PID), one per process that had one: a service
# that a test spawns reports there too, even when the test only reads its output. Prints them and
# fails when there is one.
check_sanitizer_reports() {
  local dir="$1"
  local reports=()
  mapfile -t reports < <(find "$dir" -type f 2>/dev/null | sort)
  ((${#reports[@]} == 0)) && return 0
  echo "-- ${#reports[@]} processes reported under a sanitizer ($dir):"
  local f
  for f in "${reports[@]}"; do
    echo "   == $f"
    head -80 "$f" | sed 's/^/   /'
  done
  return 1
}

# ASan+UBSan: the unit tests, then the DDS integration tests labelled sanitize_dds (the transport on
# both vendors, the services under hostile input); one build, only the targets these need.
begin asan
# -O0 (Debug): at -O1, GCC 12 reports a false maybe-uninitialized inside std::regex under ASan, and
# -Werror makes it fatal. -g1: line tables for the reports' stacks, less build time than -g.
cmake -S . -B "$root/asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g1" \
  -DCMAKE_C_FLAGS_DEBUG="-O0 -g1" -DSWARMTRACK_WERROR=ON -DSWARMTRACK_SANITIZE=address \
  -DSWARMTRACK_BUILD_BENCHMARKS=OFF >/dev/null
# Only what the stage runs: the selected tests' binaries with what their CMake says they spawn
# (deploy/ci-targets.py), and the CLI, which the unit tests' scripts run.
mapfile -t asan_targets < <(python3 deploy/ci-targets.py "$root/asan" --tests-only -L 'unit|sanitize_dds' -LE heavy)
cmake --build "$root/asan" -j "$jobs" --target "${asan_targets[@]}" swarmtrack
asan_reports="$(cd "$root/asan" && pwd)/sanitizer-reports"
rm -rf "$asan_reports"
mkdir -p "$asan_reports"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$asan_reports/ubsan"
# Not the `heavy` label (the MPC and the in-process videography flight: Ceres solves by the
# thousand, minutes each under ASan on 2 cores): ctest --test-dir build-ci/asan -L heavy by hand.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$asan_reports/asan"
# deploy/lsan.supp: leaks inside Fast DDS only, each with its reason (a refused secured participant's
# identity handle); print_suppressions=0, else the list of used ones is a report file of its own.
export LSAN_OPTIONS="suppressions=$PWD/deploy/lsan.supp:print_suppressions=0"
san_rc=0
run_ctest "$root/asan" -L unit -LE heavy --timeout 900 || san_rc=$?
check_sanitizer_reports "$asan_reports" || san_rc=1
((san_rc == 0)) || exit "$san_rc"
# new_delete_type_mismatch=0 for the DDS tests only: Fast DDS 2.9.1 (Debian 12) deletes every
# reader's StatisticsReaderImpl (64 bytes) as an RTPSReader (56) in RTPSReader::~RTPSReader, called
# from DataReaderImpl::stop, a bug of the library that ASan reports at every reader's deletion and
# that stops the process. The unit tests above keep the check.
export ASAN_OPTIONS="$ASAN_OPTIONS:new_delete_type_mismatch=0"
run_ctest "$root/asan" -L sanitize_dds --timeout 900 || san_rc=$?
check_sanitizer_reports "$asan_reports" || san_rc=1
((san_rc == 0)) || exit "$san_rc"
unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
end asan

# TSan: the transport tests on every vendor (the readers' pump threads, the vendors' listener
# threads calling ours) and short launches: the bearing-only
# services (mixed vendors: lockstep, and real time with an emulated radio delay, where every reader
# runs a pump thread), the chameleon pair (each vendor, and beside a bearing-only swarm) and a
# videography flight (mixed, real time, radio loss). Only those targets are built; the launcher is
# the werror build's (it only supervises). Not the CLI (its own threads: the live view server):
# ~600 s of CPU more to build; by hand: build `swarmtrack` here, then ctest -L tsan_cli.
begin tsan
cmake -S . -B "$root/tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DSWARMTRACK_WERROR=ON -DSWARMTRACK_SANITIZE=thread -DSWARMTRACK_BUILD_BENCHMARKS=OFF >/dev/null
tsan_services=(swarmtrack-world swarmtrack-sensing swarmtrack-estimator swarmtrack-control
  swarmtrack-chameleon-sensing swarmtrack-chameleon-control swarmtrack-videography-planner
  swarmtrack-videography-world swarmtrack-videography-sensing swarmtrack-videography-drone)
mapfile -t tsan_targets < <(python3 deploy/ci-targets.py "$root/tsan" --tests-only -L sanitize_thread)
cmake --build "$root/tsan" -j "$jobs" --target "${tsan_targets[@]}" "${tsan_services[@]}"
tsan_reports="$(cd "$root/tsan" && pwd)/sanitizer-reports"
rm -rf "$tsan_reports"
mkdir -p "$tsan_reports"
# Fast DDS and Cyclone DDS are not built with TSan: ignore_noninstrumented_modules=1 keeps TSan
# from reporting on the libc calls they make, whose synchronisation it cannot see (deploy/tsan.supp
# says what it reported without the flag); suppressions there are of vendor frames only.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1 suppressions=$PWD/deploy/tsan.supp log_path=$tsan_reports/tsan"
san_rc=0
run_ctest "$root/tsan" -L sanitize_thread --timeout 900 || san_rc=$?
tsan_dir="$(cd "$root/tsan" && pwd)"
# tsan_launch NAME SCENARIO ARGS...: one `swarmtrack launch` of the TSan services (NAME, or
# TSAN_PREFIX, goes into the topic prefix: letters, digits and _ only, as Cyclone DDS wants).
tsan_launch() {
  local name="$1" scenario="$2" prefix="${TSAN_PREFIX:-$1}"
  shift 2
  echo "-- tsan launch $name: $scenario $*"
  local t0=$SECONDS
  "$root/werror/bin/swarmtrack" launch "$scenario" --bin-dir "$tsan_dir/bin" --run-dir "$tsan_dir/launch-$name" \
    --prefix "tsan$$$prefix/" "$@" >"$tsan_dir/launch-$name.out" 2>&1 ||
    { cat "$tsan_dir/launch-$name.out"; echo "tsan launch $name failed (logs: $tsan_dir/launch-$name)"; return 1; }
  echo "   $name: $((SECONDS - t0)) s"
}
eight=scenarios/paper/tracking-eight.toml
tsan_launch lockstep "$eight" --quiet --dds mixed --domain 230 --set vehicles=3 --set duration_s=5 \
  --set metrics.steady_after_s=2 || san_rc=1
tsan_launch realtime "$eight" --quiet --dds mixed --domain 231 --realtime --set vehicles=3 --set duration_s=5 \
  --set metrics.steady_after_s=2 --set dt_s=0.25 --set radio.delay_s=0.02 --set radio.delay_jitter_s=0.005 \
  --set radio.delay_per_m_s=1e-5 || san_rc=1
# The chameleon pair on each vendor (200 steps, paced by their messages: ~1 s each).
tsan_launch chameleon_fastdds scenarios/chameleon/experiment1.toml --quiet --dds fastdds --domain 220 || san_rc=1
tsan_launch chameleon_cyclonedds scenarios/chameleon/experiment1.toml --quiet --dds cyclonedds --domain 222 || san_rc=1
# A chameleon (Cyclone) taking a bearing-only swarm's estimate (Fast DDS) on one domain: its control's
# peer reader (--peers); the chameleon first, its lease is how long it waits for the swarm, and the
# swarm's estimators wait for its reader (--estimate-readers).
TSAN_PREFIX=shared tsan_launch shared_chameleon scenarios/chameleon/shared-eight.toml --quiet --dds cyclonedds \
  --domain 221 --vehicle 9 --peers 0:0 --lease 30 &
shared_pid=$!
TSAN_PREFIX=shared tsan_launch shared_swarm "$eight" --quiet --dds fastdds --domain 221 --set vehicles=3 \
  --set duration_s=30 --set metrics.steady_after_s=2 --estimate-readers 1 || san_rc=1
wait "$shared_pid" || san_rc=1
# A videography flight in real time, mixed vendors, 40 % radio loss (4 s of flight, ~20 s in all).
tsan_launch videography tests/integration/videography/converging-shots.toml --dds mixed --domain 223 --realtime \
  --loss 0.4 --duration 4 --set mpc.max_wall_s=0.04 || san_rc=1
check_sanitizer_reports "$tsan_reports" || san_rc=1
((san_rc == 0)) || exit "$san_rc"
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
