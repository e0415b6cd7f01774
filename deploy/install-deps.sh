#!/usr/bin/env bash
# Installs every Debian 12 package swarmtrack needs to build, test, benchmark and run.
# Idempotent and non-interactive; run as root (or with sudo available).
#   install-deps.sh          everything (development machine, CI)
#   install-deps.sh --image  what the image (deploy/Dockerfile) needs to build and run swarmtrack
#                            without tests and benchmarks: no linters, Node, test frameworks, gnuplot
#                            or docker-compose, and no npm modules (no npm registry is needed)
set -euo pipefail

IMAGE=0
case "${1:-}" in
  --image) IMAGE=1 ;;
  "") ;;
  *) echo "install-deps: unknown argument '$1' (expected nothing or --image)" >&2; exit 2 ;;
esac

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git clang-format clang-tidy
  # math
  libeigen3-dev libceres-dev libnlopt-cxx-dev coinor-libcbc-dev
  # motion planning: OMPL's PRM* (videography reference paths between shots); OMPL's CMake config
  # names these Boost libraries, which libompl-dev does not pull in itself
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # middleware
  libfastrtps-dev libfastcdr-dev fastddsgen cyclonedds-dev cyclonedds-tools
  libprotobuf-dev protobuf-compiler
  # recordings: MCAP chunk compression (zstd, lz4); Node runs the MCAP reference reader in tests
  libzstd-dev liblz4-dev nodejs
  # live view (--foxglove): the Foxglove WebSocket protocol server is websocketpp (header-only) on
  # standalone asio
  libwebsocketpp-dev libasio-dev
  # configuration, command line, output
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  # testing and benchmarking
  libgtest-dev libgmock-dev libbenchmark-dev
  # plots
  gnuplot-nox
  # DDS Security material (swarmtrack security init) and its checks
  openssl libssl-dev
  # fault-injection tests (network namespaces, packet loss)
  iproute2 nftables procps
  # compose swarms: `docker-compose -f F config` validates the file `swarmtrack compose` prints
  # (no container engine is needed for that)
  docker-compose
)

# Only for development and CI: left out of the image (--image).
DEV_ONLY=(clang-format clang-tidy nodejs libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox docker-compose)
if [ "$IMAGE" -eq 1 ]; then
  kept=()
  for p in "${PACKAGES[@]}"; do
    [[ " ${DEV_ONLY[*]} " == *" $p "* ]] || kept+=("$p")
  done
  PACKAGES=("${kept[@]}")
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Debian's nodejs ships without npm (a separate package); a nodejs that brings its own npm is kept.
if [ "$IMAGE" -eq 0 ] && ! command -v npm >/dev/null; then missing+=(npm); fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
else
  echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The MCAP reference reader (@mcap/core), a zstd decoder, protobufjs, and the Foxglove WebSocket
# reference client (@foxglove/ws-protocol, with ws) from the npm registry, at the versions of
# tests/tools/mcap-check/package-lock.json (recording_reference_reader_test, live_view_test).
if [ "$IMAGE" -eq 1 ]; then exit 0; fi
bash "$(dirname "$0")/../tests/tools/mcap-check/install.sh"
