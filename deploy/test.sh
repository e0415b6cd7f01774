#!/usr/bin/env bash
# Builds and runs every test: a warnings-as-errors build (all labels: unit, integration, fault)
# and an AddressSanitizer + UndefinedBehaviorSanitizer build (unit tests), then a short smoke run
# of the benchmarks. Assumes deploy/install-deps.sh has run. Usage: deploy/test.sh [BUILD_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
root="${1:-build-ci}"
jobs="$(nproc)"

echo "== configure + build (-Werror)"
cmake -S . -B "$root/werror" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWARMTRACK_WERROR=ON >/dev/null
cmake --build "$root/werror" -j "$jobs"

echo "== tests (-Werror build; the network loss sweeps, minutes each, run with: ctest -L loss_sweep)"
ctest --test-dir "$root/werror" -j "$jobs" --output-on-failure --timeout 600 -LE loss_sweep

echo "== configure + build (ASan + UBSan, unit tests)"
cmake -S . -B "$root/asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSWARMTRACK_WERROR=ON -DSWARMTRACK_SANITIZE=ON \
  -DSWARMTRACK_WITH_DDS=OFF -DSWARMTRACK_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$root/asan" -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/asan" -j "$jobs" -L unit --output-on-failure --timeout 900

echo "== benchmark smoke run (3 runs per cell; the full benchmark is benchmarks/README.md)"
"$root/werror/bin/tracking_benchmarks" --runs 3 --no-plots --out "$root/benchmark-smoke" >/dev/null
"$root/werror/bin/videography_bench" --quick --repeats 1 >/dev/null
echo "all tests passed"
