#!/usr/bin/env bash
# swarmtrack simulate --foxglove: the live view watched by the Foxglove WebSocket protocol's
# reference client (@foxglove/ws-protocol, Node), which subscribes to some channels and decodes
# every frame with the advertised schemas; the advertised channels equal the recording's; a bad
# port, a bad address and a port in use are clear errors; a client that stops reading loses
# messages (counted, logged) and does not hold the run back.
# With a third argument `launch DOMAIN`: the distributed run instead (`launch --foxglove`, the live
# view served by the recorder), watched the same way.
# With `replay DOMAIN`: `swarmtrack replay FILE --foxglove` of a recorded run, without DDS
# (--no-dds) and while publishing on DDS (Fast DDS, domain DOMAIN); every frame the client gets must
# be the file's message, unaltered and in order.
# With `videography` / `videography-launch DOMAIN`: a videography flight (third paper) served live
# by simulate / by the recorder of launch, watched the same way.
# Usage: live_view_test.sh SWARMTRACK_BINARY SOURCE_DIR [launch|replay|videography|videography-launch DOMAIN]
set -euo pipefail
bin=$1
src=$2
mode=${3:-simulate}
domain=${4:-}
check=$src/tests/tools/mcap-check
if ! command -v node >/dev/null; then
  echo "SKIPPED: node is not installed (deploy/install-deps.sh installs Debian's nodejs)"
  exit 77
fi
for m in @foxglove/ws-protocol ws protobufjs @mcap/core fzstd; do
  if [ ! -d "$check/node_modules/$m" ]; then
    echo "SKIPPED: $check/node_modules lacks $m (run: bash $check/install.sh, as deploy/install-deps.sh does)"
    exit 77
  fi
done
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
scenario=$src/scenarios/paper/tracking-eight.toml
short=(--runs 1 --quiet --set duration_s=6 --set metrics.steady_after_s=3)

fail() {
  echo "FAILED: $*"
  exit 1
}

# Starts `swarmtrack COMMAND ARGS...` in the background (stdout to NAME.out, stderr to NAME.err)
# and returns once it printed its "listening" line (read from its stderr through a FIFO: no
# polling); sets SIM_PID and URL.
start_cmd() {
  local name=$1
  shift
  mkfifo "$work/$name.fifo"
  "$bin" "$@" >"$work/$name.out" 2>"$work/$name.fifo" &
  SIM_PID=$!
  pids+=("$SIM_PID")
  exec {fd}<"$work/$name.fifo"
  URL=""
  local line
  while IFS= read -r -t 120 line <&"$fd"; do
    echo "$line" >>"$work/$name.err"
    if [[ $line =~ (listening|live\ view)\ on\ (ws://[0-9.]+:[0-9]+) ]]; then
      URL=${BASH_REMATCH[2]}
      break
    fi
  done
  [ -n "$URL" ] || { cat "$work/$name.err"; fail "$name: no 'listening on ws://...' line"; }
  cat <&"$fd" >>"$work/$name.err" &  # keep draining stderr until the process ends
  DRAIN_PID=$!
  exec {fd}<&-
}
start_sim() {
  local name=$1
  shift
  start_cmd "$name" simulate "$@"
}

# Waits for the simulate started last by start_sim with pid $1 and its stderr drain; fails unless
# it exited 0.
wait_sim() {
  local rc=0
  wait "$1" || rc=$?
  wait "$2" || true
  [ "$rc" -eq 0 ] || { cat "$work/$3.err"; fail "$3: simulate exited $rc"; }
}

if [ "$mode" = videography ] || [ "$mode" = videography-launch ]; then
  # A videography flight (third paper; 6 s, 2 drones): simulate --foxglove at 4x real time, or a
  # distributed one (launch --foxglove, Fast DDS, domain DOMAIN: the recorder serves it). The
  # client subscribes to the videography wire channels, the scene and the log, decodes every frame
  # with the advertised schema, and compares the advertised channels with the file's.
  vscenario=$src/scenarios/videography/overlap-team.toml
  vshort=(--set mpc.max_iterations=4 --duration 6 --record "$work/run.mcap" --foxglove 0 --foxglove-wait 120)
  if [ "$mode" = videography ]; then
    start_cmd live simulate "$vscenario" "${vshort[@]}" --quiet --pace 4
  else
    start_cmd live launch "$vscenario" "${vshort[@]}" --dds fastdds --domain "$domain" --run-dir "$work/run" \
      --foxglove-queue 100000
  fi
  live_pid=$SIM_PID
  live_drain=$DRAIN_PID
  node "$check/live-check.js" --url "$URL" --vehicles 2 --mcap "$work/run.mcap" --deadline-s 300 \
    --subscribe /swarmtrack/videography/target --subscribe /swarmtrack/videography/trajectory \
    --subscribe /scene --subscribe /log >"$work/live.json" || {
    cat "$work/live.json"
    cat "$work/run/record.log" 2>/dev/null || true
    fail "live-check ($mode)"
  }
  wait_sim "$live_pid" "$live_drain" live
  node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
console.log(`reference client (${process.argv[2]}): ${r.messages} messages on ${Object.keys(r.topics).length} subscribed of ${r.channels_advertised} advertised channels, channels equal to the file: ${r.same_channels_as_file}`);
for (const [t, n] of Object.entries(r.topics)) console.log(`  ${t}: ${n}`);
if (r.same_channels_as_file !== r.channels_advertised) process.exit(1);
// 2 drones x 61 steps, but the few ms before the last subscription (the run starts at the first).
if (!(r.topics["/swarmtrack/videography/trajectory"] >= 100)) { console.error("fewer than 100 trajectory frames (2 drones x 61 steps)"); process.exit(1); }
' "$work/live.json" "$mode" || fail "live-check ($mode): channels or counts"
  echo "live_view_test ($mode): OK"
  exit 0
fi

if [ "$mode" = replay ]; then
  # The recording: an in-process run (its wire channels and the derived ones).
  "$bin" simulate "$scenario" "${short[@]}" --record "$work/run.mcap" >"$work/sim.out" 2>&1 || {
    cat "$work/sim.out"
    fail "simulate --record"
  }
  file_messages=$(sed -n 's/^recording .*(run [0-9]*, \([0-9]*\) messages.*/\1/p' "$work/sim.out")
  [ "${file_messages:-0}" -gt 0 ] || { cat "$work/sim.out"; fail "no message count in simulate's output"; }
  # Bad combinations are clear errors.
  rc=0
  "$bin" replay "$work/run.mcap" --no-dds >"$work/no-viewer.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "without --foxglove" "$work/no-viewer.log" || { cat "$work/no-viewer.log"; fail "--no-dds without --foxglove: exit $rc"; }
  rc=0
  "$bin" replay "$work/run.mcap" --no-dds --foxglove 0 --lockstep estimator >"$work/no-dds-lockstep.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "lockstep" "$work/no-dds-lockstep.log" || { cat "$work/no-dds-lockstep.log"; fail "--no-dds --lockstep: exit $rc"; }
  rc=0
  "$bin" replay "$work/run.mcap" --no-dds --foxglove 70000 >"$work/bad-port.log" 2>&1 || rc=$?
  [ "$rc" -ne 0 ] && grep -q "foxglove.*65535" "$work/bad-port.log" || { cat "$work/bad-port.log"; fail "replay --foxglove 70000: exit $rc"; }
  echo "errors: $(cat "$work/no-viewer.log"); $(cat "$work/no-dds-lockstep.log")"
  # Each variant: replayed at 4x the recorded pace, watched from the first subscription on; a queue
  # that holds the whole file (losing messages to a slow viewer is tested in the simulate mode).
  for variant in no-dds dds; do
    if [ "$variant" = no-dds ]; then dds_args=(--no-dds); else dds_args=(--dds fastdds --domain "$domain" --discovery-timeout 0); fi
    start_cmd "replay-$variant" replay "$work/run.mcap" "${dds_args[@]}" --rate 4 --foxglove 0 --foxglove-wait 120 \
      --foxglove-queue 100000 --quiet --stats "$work/replay-$variant.json"
    replay_pid=$SIM_PID
    replay_drain=$DRAIN_PID
    node "$check/live-check.js" --url "$URL" --vehicles 5 --mcap "$work/run.mcap" --compare-messages --deadline-s 300 \
      >"$work/live-$variant.json" || {
      cat "$work/live-$variant.json"
      cat "$work/replay-$variant.err"
      fail "live-check (replay, $variant)"
    }
    wait_sim "$replay_pid" "$replay_drain" "replay-$variant"
    grep "live view:" "$work/replay-$variant.err"
    grep -q "(0 dropped to slow clients) of $file_messages served of $file_messages in the file" "$work/replay-$variant.err" ||
      fail "replay ($variant) did not serve every one of the file's $file_messages messages"
    node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
const st = JSON.parse(require("fs").readFileSync(process.argv[2], "utf8"));
const variant = process.argv[3];
const dds = st.samples;
if (variant === "no-dds" ? dds !== 0 || st.dds !== false : !(dds > 0) || st.dds !== true) {
  console.log(`FAILED: replay (${variant}) published ${dds} samples on DDS (dds: ${st.dds})`);
  process.exit(1);
}
let frames = 0, before = 0;
for (const c of Object.values(r.compared_with_file)) { frames += c.equal; before += c.before_subscription; }
console.log(`reference client (replay, ${variant}): ${r.messages} frames on ${Object.keys(r.topics).length} subscribed of ${r.channels_advertised} advertised channels, ${frames} equal to the messages in the file (${before} before the subscription), channels equal to the file: ${r.same_channels_as_file}; ${dds} samples published on DDS`);
for (const [t, c] of Object.entries(r.compared_with_file)) console.log(`  ${t}: ${c.equal} of ${c.file} (${c.before_subscription} before the subscription)`);
' "$work/live-$variant.json" "$work/replay-$variant.json" "$variant" || fail "replay ($variant) stats"
  done
  echo "live_view_test (replay): OK"
  exit 0
fi

if [ "$mode" = launch ]; then
  # A distributed run (3 vehicles, 3 processes each, plus the world and the recorder that serves the
  # live view), started once the viewer subscribed (--foxglove-wait), recorded to compare channels.
  # `launch` prints the URL before the recorder listens: the client retries until it accepts.
  # A queue that holds the whole run: the lockstep swarm never waits for the viewer, and a client
  # starved of CPU by parallel tests must not lose messages here (losing them is tested in the
  # simulate mode of this script, with a viewer that stops reading).
  start_cmd launch launch "$scenario" --quiet --set vehicles=3 --set duration_s=6 --set metrics.steady_after_s=3 \
    --domain "$domain" --run-dir "$work/run" --foxglove 0 --foxglove-wait 120 --foxglove-queue 100000 \
    --record "$work/run.mcap"
  launch_pid=$SIM_PID
  launch_drain=$DRAIN_PID
  node "$check/live-check.js" --url "$URL" --vehicles 3 --mcap "$work/run.mcap" --deadline-s 400 >"$work/live.json" || {
    cat "$work/live.json"
    cat "$work/run/record.log" || true
    fail "live-check (launch)"
  }
  wait_sim "$launch_pid" "$launch_drain" launch
  grep "live view" "$work/run/record.log"
  grep -q "0 dropped to slow clients" "$work/run/record.log" || fail "the recorder's live view dropped messages"
  node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
console.log(`reference client (launch): ${r.messages} messages on ${Object.keys(r.topics).length} subscribed of ${r.channels_advertised} advertised channels, ${r.steps_seen} steps, estimates from vehicles ${r.estimate_senders}, channels equal to the file: ${r.same_channels_as_file}`);
' "$work/live.json"
  echo "live_view_test (launch): OK"
  exit 0
fi

# 1. Bad input is a clear error.
if "$bin" simulate "$scenario" "${short[@]}" --foxglove 70000 >"$work/bad-port.log" 2>&1; then fail "--foxglove 70000 accepted"; fi
grep -q "foxglove.*65535" "$work/bad-port.log" || { cat "$work/bad-port.log"; fail "no range in the bad-port message"; }
echo "bad port: $(grep -m1 foxglove "$work/bad-port.log")"
if "$bin" simulate "$scenario" "${short[@]}" --foxglove 0 --foxglove-address not-an-ip >"$work/bad-addr.log" 2>&1; then
  fail "--foxglove-address not-an-ip accepted"
fi
grep -q "not an IPv4 or IPv6 address" "$work/bad-addr.log" || { cat "$work/bad-addr.log"; fail "unclear bad-address message"; }
echo "bad address: $(cat "$work/bad-addr.log")"

# 2. A run that waits for its viewer (port 0: any free port, from the listening line).
start_sim live "$scenario" "${short[@]}" --foxglove 0 --foxglove-wait 120 --pace 4 --record "$work/run.mcap"
live_pid=$SIM_PID
live_drain=$DRAIN_PID
echo "live view at $URL"
# While it waits, its port is taken: a second server on it is a clear error.
port=${URL##*:}
if "$bin" simulate "$scenario" "${short[@]}" --foxglove "$port" >"$work/in-use.log" 2>&1; then fail "a second server bound port $port"; fi
grep -q "in use" "$work/in-use.log" || { cat "$work/in-use.log"; fail "unclear port-in-use message"; }
echo "port in use: $(grep -m1 foxglove "$work/in-use.log")"

node "$check/live-check.js" --url "$URL" --vehicles 5 --mcap "$work/run.mcap" --deadline-s 240 >"$work/live.json" || {
  cat "$work/live.json"
  fail "live-check"
}
wait_sim "$live_pid" "$live_drain" live
cat "$work/live.err"
node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
console.log(`reference client: ${r.messages} messages (${r.bytes} bytes) on ${Object.keys(r.topics).length} subscribed of ${r.channels_advertised} advertised channels, ${r.messages_per_s} messages/s, ${r.steps_seen} steps, estimates from vehicles ${r.estimate_senders}, channels equal to the file: ${r.same_channels_as_file}`);
for (const [t, n] of Object.entries(r.topics)) console.log(`  ${t}: ${n}`);
' "$work/live.json"
grep -q "^live view .* messages to 1 clients (0 dropped" "$work/live.out" || { cat "$work/live.out"; fail "no live view summary"; }

# 3. A viewer that stops reading: the run goes on at full speed and the excess is dropped, counted
# and logged.
start_sim slow "$scenario" --runs 1 --quiet --set duration_s=40 --foxglove 0 --foxglove-wait 120 --pace 0 \
  --foxglove-queue 16
slow_pid=$SIM_PID
slow_drain=$DRAIN_PID
node "$check/live-check.js" --url "$URL" --stall --deadline-s 300 >"$work/stall.json" &
stall_pid=$!
pids+=("$stall_pid")
wait_sim "$slow_pid" "$slow_drain" slow
kill "$stall_pid" 2>/dev/null || true
cat "$work/slow.err"
grep -q "reads too slowly: dropping messages" "$work/slow.err" || fail "no log line for the slow viewer"
dropped=$(sed -n 's/^live view .*(\([0-9]*\) dropped.*/\1/p' "$work/slow.out")
[ "${dropped:-0}" -gt 0 ] || { cat "$work/slow.out"; fail "a stalled viewer lost nothing"; }
echo "stalled viewer: $(grep '^live view' "$work/slow.out"); run: $(grep '^speed' "$work/slow.out")"
echo "live_view_test: OK"
