#!/usr/bin/env bash
# Installs every Debian 12 package swarmtrack needs to build, test, benchmark and run.
# Idempotent and non-interactive; run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git clang-format clang-tidy
  # math
  libeigen3-dev libceres-dev libnlopt-cxx-dev coinor-libcbc-dev
  # middleware
  libfastrtps-dev libfastcdr-dev fastddsgen cyclonedds-dev cyclonedds-tools
  libprotobuf-dev protobuf-compiler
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
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
