#!/usr/bin/env bash
# Flies one chameleon vehicle of a §5 experiment as two processes on one DDS domain (lockstep by
# messages; shared memory off, the transport default) and prints both processes' summaries.
#
#   run_chameleon.sh BIN_DIR SCENARIO.toml [DDS=fastdds] [DOMAIN=160] [STRATEGY=scenario's] [OUT_DIR=/tmp/chameleon-run]
#
# Per-step CSVs land in OUT_DIR/{sensing,control}.csv. Exit status: 0 if both processes exit 0.
set -u
bin=${1:?BIN_DIR}; scenario=${2:?SCENARIO}; dds=${3:-fastdds}; domain=${4:-160}; strategy=${5:-}; out=${6:-/tmp/chameleon-run}
mkdir -p "$out"
common=(--vehicle 0 --scenario "$scenario" --dds "$dds" --domain "$domain")
extra=()
[ -n "$strategy" ] && extra=(--strategy "$strategy")
"$bin/swarmtrack-chameleon-control" "${common[@]}" "${extra[@]}" --out "$out/control.csv" >"$out/control.log" 2>&1 &
control=$!
"$bin/swarmtrack-chameleon-sensing" "${common[@]}" --out "$out/sensing.csv" >"$out/sensing.log" 2>&1
rs=$?
wait "$control"
rc=$?
grep -h '^{' "$out/sensing.log" "$out/control.log"
[ "$rs" -eq 0 ] && [ "$rc" -eq 0 ] || { echo "failed: sensing $rs control $rc (logs in $out)" >&2; exit 1; }
