#!/usr/bin/env bash
# swarmtrack simulate --record, then the MCAP reference reader (@mcap/core) and protobufjs read the
# file: every record, CRC and index, every Protobuf message decoded with the schema in the file.
# Usage: reference_reader_test.sh SWARMTRACK_BINARY SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
check=$src/tests/tools/mcap-check
if ! command -v node >/dev/null; then
  echo "SKIPPED: node is not installed (deploy/install-deps.sh installs Debian's nodejs)"
  exit 77
fi
if [ ! -d "$check/node_modules/@mcap/core" ] || [ ! -d "$check/node_modules/protobufjs" ]; then
  echo "SKIPPED: $check/node_modules lacks @mcap/core or protobufjs (run: npm ci --prefix $check, as deploy/install-deps.sh does)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" simulate "$src/scenarios/paper/tracking-eight.toml" --runs 1 --quiet --set duration_s=6 --set metrics.steady_after_s=3 \
  --record "$work/run.mcap" --json "$work/live.json" >"$work/simulate.log"
cat "$work/simulate.log"
expect=()
for t in /swarmtrack/vehicle_state /swarmtrack/observation /swarmtrack/consensus /swarmtrack/target_estimate \
         /swarmtrack/setpoint /swarmtrack/ground_truth /scene /tf /target/estimates /metrics /log /run_info; do
  expect+=(--expect-topic "$t")
done
for s in foxglove.SceneUpdate foxglove.FrameTransforms foxglove.PosesInFrame foxglove.Log swarmtrack.wire.Consensus \
         swarmtrack.viz.StepMetrics; do
  expect+=(--expect-schema "$s")
done
node "$check/check.js" "$work/run.mcap" "${expect[@]}" >"$work/check.json"
node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
if (!r.ok) { console.error(r.error); process.exit(1); }
console.log(`reference reader: ${r.messages} messages in ${r.chunks} chunks, ${r.decoded} decoded, library ${r.library}`);
for (const [t, n] of Object.entries(r.topics)) console.log(`  ${t}: ${n}`);
const scene = r.samples["/scene"];
const v0 = scene.entities.find((e) => e.id === "vehicle/0");
if (!v0 || v0.spheres.length < 1 || v0.frame_id !== "world") { console.error("scene: no vehicle/0 sphere in frame world"); process.exit(1); }
const log = r.samples["/log"];
if (!log.message.includes("run of")) { console.error("log: unexpected first line " + log.message); process.exit(1); }
const cons = r.samples["/swarmtrack/consensus"];
if (!(cons.mass.length > 0)) { console.error("consensus: empty mass"); process.exit(1); }
console.log("decoded samples: scene vehicle/0 at", JSON.stringify(v0.spheres[0].pose.position), "; log:", log.message);
' "$work/check.json"
# Corruption is caught by the reference reader too: flip a byte in the middle of the file.
cp "$work/run.mcap" "$work/bad.mcap"
size=$(stat -c %s "$work/bad.mcap")
printf '\xff\xff\xff\xff' | dd of="$work/bad.mcap" bs=1 seek=$((size / 2)) conv=notrunc status=none
if node "$check/check.js" "$work/bad.mcap" >"$work/bad.json" 2>&1; then
  echo "FAILED: the reference reader accepted a corrupted file"
  exit 1
fi
echo "corrupted copy rejected: $(head -c 300 "$work/bad.json")"
# swarmtrack report: the same report from the file alone (but wall time and the file's name).
"$bin" report "$work/run.mcap" --json "$work/recorded.json" >/dev/null
node -e '
const fs = require("fs");
const [a, b] = process.argv.slice(1).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
for (const j of [a, b]) for (const k of ["wall_s", "speed_x_realtime", "recording"]) delete j[k];
const sa = JSON.stringify(a, null, 1), sb = JSON.stringify(b, null, 1);
if (sa !== sb) { console.error("report from the recording differs from the live report:\n" + sa + "\n---\n" + sb); process.exit(1); }
console.log("swarmtrack report: equal to the live report (" + Object.keys(a).length + " keys)");
' "$work/live.json" "$work/recorded.json"
# A file cut by a crash still reports (from its complete chunks), with a warning.
head -c $((size * 2 / 3)) "$work/run.mcap" >"$work/cut.mcap"
"$bin" report "$work/cut.mcap" >"$work/cut.log" 2>&1 || { cat "$work/cut.log"; exit 1; }
grep -q "warning: .*cut while writing\|warning: .*without DataEnd" "$work/cut.log" || { cat "$work/cut.log"; echo "FAILED: no warning for a cut file"; exit 1; }
echo "cut file: $(grep warning "$work/cut.log")"
echo "recording_reference_reader_test: OK"
