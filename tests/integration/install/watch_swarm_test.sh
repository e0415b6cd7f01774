#!/usr/bin/env bash
# install_watch_swarm: a program of another project subscribes to a running swarm.
#   1. `cmake --install` this build into a temporary prefix;
#   2. configure and build deploy/examples/watch-swarm against it (find_package(swarmtrack) gives the
#      installed IDL; fails if the package config or the IDL install is broken);
#   3. run it beside a 3-vehicle Cyclone DDS launch on one domain and prefix: it must pair 150 steps of
#      the world's truth with every vehicle's estimate, each error finite, the last 10 below 3 m.
# Usage: watch_swarm_test.sh BUILD_DIR SOURCE_DIR DOMAIN
set -euo pipefail
build="$1" src="$2" domain="$3"
tmp="$(mktemp -d /tmp/swarmtrack-watch-XXXXXX)"
launch_pid=""
cleanup() {
  if [[ -n "$launch_pid" ]]; then kill "$launch_pid" 2>/dev/null || true; wait "$launch_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "install_watch_swarm: $*" >&2
  for f in "$tmp"/*.out; do [[ -f "$f" ]] && { echo "--- $f" >&2; tail -20 "$f" >&2; }; done
  exit 1
}

cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.out" 2>&1 || fail "cmake --install failed"
[[ -f "$tmp/prefix/share/swarmtrack/idl/swarmtrack/msg/Header.idl" ]] || fail "the IDL files are not installed"
cmake -S "$src/deploy/examples/watch-swarm" -B "$tmp/watch" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  >"$tmp/configure.out" 2>&1 || fail "the example does not configure against the installed package"
cmake --build "$tmp/watch" >"$tmp/build.out" 2>&1 || fail "the example does not build"

# The watcher first (it waits up to 120 s for the swarm), then the swarm. Only the watcher gets the
# example's Cyclone DDS configuration: swarmtrack's own processes make theirs.
CYCLONEDDS_URI="file://$src/deploy/examples/watch-swarm/cyclonedds.xml" \
  "$tmp/watch/watch_swarm" --domain "$domain" --prefix watch/ --vehicles 3 --steps 150 --timeout 120 \
  >"$tmp/watch.out" 2>&1 &
watch_pid=$!
"$build/bin/swarmtrack" launch "$src/scenarios/paper/tracking-eight.toml" --dds cyclonedds --domain "$domain" \
  --prefix watch/ --set vehicles=3 --set duration_s=30 --run-dir "$tmp/run" >"$tmp/launch.out" 2>&1 &
launch_pid=$!
rc=0
wait "$watch_pid" || rc=$?
((rc == 0)) || fail "watch_swarm exited $rc (1: fewer than 150 complete steps before its timeout)"
complete="$(grep -c '^step ' "$tmp/watch.out" || true)"
((complete >= 150)) || fail "watch_swarm printed $complete complete steps, expected 150"
# Every error finite and below 5 m (the swarm tracks to ~0.2-0.3 m; a wrong field or a type that
# decoded as garbage gives nan or metres to kilometres).
# Every error a finite number; the last 10 paired steps below 3 m (the swarm tracks to ~0.2-0.3 m
# once converged; it starts ~18 m off). A wrong field or a type that decoded as garbage gives nan
# or errors that never come down.
bad="$(grep '^step ' "$tmp/watch.out" | awk '{for (i = 1; i <= NF; ++i) if ($i ~ /^v[0-9]+$/ && $(i + 1) !~ /^[0-9.]+$/) print}')"
[[ -z "$bad" ]] || fail "errors that are not finite numbers: $(echo "$bad" | head -3)"
far="$(grep '^step ' "$tmp/watch.out" | tail -10 | awk '{for (i = 1; i <= NF; ++i) if ($i ~ /^v[0-9]+$/ && $(i + 1) + 0 >= 3) print}')"
[[ -z "$far" ]] || fail "the last paired steps are not tracked (error >= 3 m): $(echo "$far" | head -3)"
tail -1 "$tmp/watch.out"
wait "$launch_pid" || fail "the launch failed"
launch_pid=""
echo "install_watch_swarm: passed ($complete steps paired)"
