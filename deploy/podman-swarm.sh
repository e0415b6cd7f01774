#!/usr/bin/env bash
# A compose swarm under rootful Podman on a machine without an image registry, end to end:
#   1. debian:12 from the Debian mirror (mmdebstrap, podman import), unless it is there;
#   2. swarmtrack:latest from deploy/Dockerfile (podman build; a ccache shared with this checkout);
#   3. `swarmtrack compose` -> podman-compose, the swarm run once, its result read from the volume;
#   4. containers, network and volume removed (the images stay: --clean-images removes them too).
# Usage (root, from the repository root, after `cmake --build build --target swarmtrack`):
#   deploy/podman-swarm.sh [--vehicles N] [--dds cyclonedds|fastdds|mixed] [--scenario F]
#                          [--netns NAME] [--out DIR] [--rebuild] [--clean-images]
# --netns NAME (default: a namespace of its own, podswarm<pid>, removed at the end) is the network
# namespace the swarm's bridge and containers live in, so the compose network 10.77.0.0/24 exists
# only there and no DDS packet can leave it; the image build uses the host's network (apt mirror).
# The Podman settings of this host (cgroup v1 without systemd, no CAP_SYS_RESOURCE, hybrid cgroups)
# are in deploy/podman/*.conf, used through CONTAINERS_CONF / CONTAINERS_STORAGE_CONF: /etc/containers
# is left alone. README, "docker-compose", has what was measured with it.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$PWD
VEHICLES=3
DDS=cyclonedds
SCENARIO=scenarios/paper/tracking-eight.toml
NETNS=""
OUT=""
REBUILD=0
CLEAN_IMAGES=0
DOMAIN=200
while [ $# -gt 0 ]; do
  case "$1" in
    --vehicles) VEHICLES=$2; shift 2 ;;
    --dds) DDS=$2; shift 2 ;;
    --scenario) SCENARIO=$2; shift 2 ;;
    --netns) NETNS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --domain) DOMAIN=$2; shift 2 ;;
    --rebuild) REBUILD=1; shift ;;
    --clean-images) CLEAN_IMAGES=1; shift ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "podman-swarm: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "podman-swarm: needs root (rootless Podman does not run on cgroup v1)" >&2; exit 2; }
[ -x build/bin/swarmtrack ] || { echo "podman-swarm: build/bin/swarmtrack missing: cmake --build build --target swarmtrack" >&2; exit 2; }
[ -f "$SCENARIO" ] || { echo "podman-swarm: scenario '$SCENARIO' not found" >&2; exit 2; }

# podman, podman-compose, mmdebstrap; runc because crun 1.8 refuses hybrid cgroups (containers.conf).
need=()
for p in podman podman-compose mmdebstrap runc; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "podman-swarm: installing ${need[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

export CONTAINERS_CONF=$ROOT/deploy/podman/containers.conf
export CONTAINERS_STORAGE_CONF=$ROOT/deploy/podman/storage.conf
OUT=${OUT:-$(mktemp -d /tmp/podman-swarm.XXXXXX)}
mkdir -p "$OUT"
PROJECT=swarmtrack$$
CREATED_NS=0
if [ -z "$NETNS" ]; then NETNS=podswarm$$; fi
if [ ! -e "/run/netns/$NETNS" ]; then
  ip netns add "$NETNS"
  CREATED_NS=1
fi
ip netns exec "$NETNS" ip link set lo up
# Only the network namespace: `ip netns exec` would also remount /sys and hide the cgroup hierarchies.
in_ns() { nsenter --net="/run/netns/$NETNS" "$@"; }
compose() { in_ns podman-compose -p "$PROJECT" -f "$OUT/swarm.podman.yml" "$@"; }

cleanup() {
  set +e
  if [ -f "$OUT/swarm.podman.yml" ]; then
    # -t 15: the compose file's stop_grace_period, which podman-compose 1.0.3 ignores (it stops with -t 1).
    compose down -v -t 15 >>"$OUT/podman-compose.log" 2>&1
  fi
  in_ns podman network rm -f "${PROJECT}_swarm" >/dev/null 2>&1
  podman volume rm -f "${PROJECT}_run" >/dev/null 2>&1
  if [ "$CLEAN_IMAGES" -eq 1 ]; then podman rmi -f swarmtrack:latest debian:12 >/dev/null 2>&1; fi
  if [ "$CREATED_NS" -eq 1 ]; then ip netns del "$NETNS"; fi
}
trap cleanup EXIT

# 1. The base image, from the mirror apt uses here (its first deb.debian.org-style URI).
if ! podman image exists debian:12; then
  mirror=$(grep -h -o -E 'https?://[^ ]+/debian/?( |$)' /etc/apt/sources.list /etc/apt/sources.list.d/* 2>/dev/null \
             | head -1 | tr -d ' ')
  mirror=${mirror:-http://deb.debian.org/debian}
  echo "podman-swarm: debian:12 from $mirror (mmdebstrap --variant=minbase)"
  mmdebstrap --variant=minbase --components=main bookworm "$OUT/debian12.tar" \
    "deb ${mirror%/} bookworm main" "deb ${mirror%/} bookworm-updates main" \
    "deb ${mirror%/}-security bookworm-security main" >"$OUT/mmdebstrap.log" 2>&1
  podman import --change 'CMD ["/bin/bash"]' "$OUT/debian12.tar" debian:12 >/dev/null
  rm -f "$OUT/debian12.tar"
fi

# 2. The image. nice: the compile shares the machine. The ccache of this checkout is mounted so that
# objects already built here are not built again (deploy/Dockerfile explains the paths).
if [ "$REBUILD" -eq 1 ] || ! podman image exists swarmtrack:latest; then
  ccache_dir=$(ccache -k cache_dir 2>/dev/null || echo "$HOME/.cache/ccache")
  ccache_conf=${XDG_CONFIG_HOME:-$HOME/.config}/ccache
  vols=(-v "$ccache_dir:/root/.cache/ccache")
  [ -d "$ccache_conf" ] && vols+=(-v "$ccache_conf:/root/.config/ccache:ro")
  echo "podman-swarm: building swarmtrack:latest (log: $OUT/build.log)"
  old_image=$(podman image inspect --format '{{.Id}}' swarmtrack:latest 2>/dev/null || true)
  start=$(date +%s)
  nice -n 10 podman build --runtime runc --network host "${vols[@]}" \
    -f deploy/Dockerfile -t swarmtrack:latest . >"$OUT/build.log" 2>&1
  echo "podman-swarm: image built in $(( $(date +%s) - start )) s"
  # The image it replaces, now untagged (its layers shared with the new one stay).
  if [ -n "$old_image" ] && [ "$old_image" != "$(podman image inspect --format '{{.Id}}' swarmtrack:latest)" ]; then
    podman rmi "$old_image" >/dev/null 2>&1 || true
  fi
fi
podman image inspect swarmtrack:latest --format 'podman-swarm: swarmtrack:latest {{.Size}} bytes'

# 3. The swarm. podman-compose 1.0.3 cannot take the file as docker-compose does:
#  - a service's `networks:` as a mapping (`swarm: {ipv4_address: ...}`) is read as the network name
#    "swarm={'ipv4_address': ...}" ("RuntimeError: missing networks: swarm"), so no service can have
#    a fixed address through it;
#  - the network is made without its ipam subnet (podman's next free /24, 10.89.0.0/24 here);
#  - stop_grace_period is ignored (`down` stops with -t 1).
# The hosts find each other at their fixed addresses (unicast peers), so: the file podman-compose gets
# lists the network by name only (swarm.podman.yml), the network is made here with the file's subnet
# before podman-compose looks for it, the containers are created (up --no-start), each is reconnected
# at its address from swarm.yml, and only then started.
build/bin/swarmtrack compose --vehicles "$VEHICLES" "$SCENARIO" --dds "$DDS" --domain "$DOMAIN" >"$OUT/swarm.yml"
python3 - "$OUT/swarm.yml" "$OUT/swarm.podman.yml" "$OUT/addresses" <<'PY'
import sys, yaml
src, dst, addrs = sys.argv[1:]
d = yaml.safe_load(open(src))
with open(addrs, "w") as a:
    for name, s in d["services"].items():
        nets = s["networks"]
        a.write(f"{name} {nets['swarm']['ipv4_address']}\n")
        s["networks"] = list(nets)
print(d["networks"]["swarm"]["ipam"]["config"][0]["subnet"], file=open(addrs + ".subnet", "w"))
yaml.safe_dump(d, open(dst, "w"), sort_keys=False, width=1000)
PY
in_ns podman network create --subnet "$(cat "$OUT/addresses.subnet")" \
  --label "io.podman.compose.project=$PROJECT" "${PROJECT}_swarm" >/dev/null
compose up --no-start >"$OUT/podman-compose.log" 2>&1
while read -r s addr; do
  in_ns podman network disconnect "${PROJECT}_swarm" "${PROJECT}_${s}_1"
  in_ns podman network connect --ip "$addr" "${PROJECT}_swarm" "${PROJECT}_${s}_1"
done <"$OUT/addresses"
start=$(date +%s)
compose start >>"$OUT/podman-compose.log" 2>&1
world_rc=$(in_ns podman wait "${PROJECT}_world_1")
echo "podman-swarm: world exited $world_rc after $(( $(date +%s) - start )) s"
# The vehicles end with the run; a vehicle still up after 30 s is stopped by the clean-up.
while read -r s _; do
  [ "$s" = world ] || timeout 30 nsenter --net="/run/netns/$NETNS" podman wait "${PROJECT}_${s}_1" >/dev/null || true
done <"$OUT/addresses"
while read -r s _; do in_ns podman logs "${PROJECT}_${s}_1" >"$OUT/$s.container.log" 2>&1 || true; done <"$OUT/addresses"

# The run's result, from the volume.
vol=$(podman volume inspect "${PROJECT}_run" --format '{{.Mountpoint}}')
cp -r "$vol" "$OUT/run"
echo "podman-swarm: results in $OUT/run (world/result.json)"
if [ -f "$OUT/run/world/result.json" ]; then
  python3 - "$OUT/run/world/result.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"podman-swarm: rmse {r['rmse_m']:.6f} m, steps {r['steps']} of {r['total_steps']}, late steps "
      f"{sum(len(v) if isinstance(v, list) else v for v in r['late_steps'].values())}, dropped {len(r['dropped'])}, "
      f"nan estimates {r['nan_estimates']}, discovery {r['discovery_s']:.2f} s, world wall {r['wall_s']:.2f} s")
PY
fi
[ "$world_rc" = 0 ]
