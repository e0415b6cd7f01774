#pragma once
/// One host of a swarm: what `swarmtrack vehicle` and `swarmtrack world` start, and the command
/// lines that start those two on each host. One source for every way a swarm is brought up host by
/// host: the commands themselves, `swarmtrack netlab` (network namespaces) and `swarmtrack compose`
/// (docker-compose services) all build their command lines here.

#include <initializer_list>
#include <string>
#include <vector>

#include "swarmtrack/service/service.h"
#include "swarmtrack/supervisor/supervisor.h"

namespace CLI {
class App;
}

namespace swarmtrack::cli {

/// Options shared by every host of one swarm (they must agree across hosts: scenario, overrides,
/// domain, prefix, discovery) plus this host's own (peers, run directory, restart policy).
struct HostOptions {
  std::string scenario_path;
  std::vector<std::string> sets;      ///< --set key=value, identical on every host
  std::string dds = "fastdds";        ///< this host's vendor: fastdds | cyclonedds
  int domain = 0;                     ///< DDS domain id, 0..232
  std::string prefix = "swarm/";      ///< topic prefix of the swarm
  std::string discovery = "unicast";  ///< unicast | multicast | server
  std::string discovery_server;       ///< --discovery server: A.B.C.D:PORT
  std::vector<std::string> peers;     ///< unicast: IPv4 addresses of the other hosts
  std::string run_dir;                ///< logs, commands.sh, counters, result (default: a fresh /tmp dir)
  double lease_s = 2.0;               ///< s: the world drops a process silent this long
  double discovery_timeout_s = 60.0;  ///< s: each process waits this long for its peers
  bool realtime = false;
  std::string bin_dir;                 ///< where swarmtrack-* are (default: beside this executable)
  std::string restart = "on-failure";  ///< never | on-failure | always
  int max_restarts = 10;               ///< consecutive restarts before giving up (-1: never)
  double backoff_s = 0.5;              ///< first restart delay, s (doubles up to max_backoff_s)
  double max_backoff_s = 10.0;         ///< s
  /// DDS Security: a directory made by `swarmtrack security init` ("" = none). Every process of
  /// this host takes its own identity from it; not with --discovery server.
  std::string security_dir;
  std::string radio_range = "app";     ///< app | network: who applies C_r (the same on every host)
  std::string radio_control;           ///< world host: Unix socket of the range controller (network)
  /// Readers of the swarm's target estimates outside it (chameleons fusing them, `--peers`) that
  /// every estimator waits for before the first step (swarmtrack-estimator --estimate-readers).
  int estimate_readers = 0;
  /// Checks values and cross-field rules (server discovery is Fast DDS only, peers are unicast
  /// only, addresses parse). False with *why naming the option.
  bool IsValid(std::string* why) const;
};

/// The help of --estimate-readers (launch and vehicle; one text).
inline constexpr const char* kEstimateReadersHelp =
    "readers of this run's target estimates outside it (a chameleon fusing them, launch CHAMELEON --peers V, "
    "started first, counts 1) that each estimate writer (estimator, chameleon sensing) waits for before the first "
    "step, within the discovery timeout: an estimate written before a reader matched never reaches it (default 0)";

/// Registers the shared options on `app` (the scenario positional included).
void AddHostOptions(CLI::App* app, HostOptions* o);

/// Validates `o` and fills in the host defaults (bin dir: SelfDir(); run dir: a fresh one in /tmp);
/// checks that `binaries` exist in the bin dir. False with a message on stderr naming `who`.
bool PrepareHost(const char* who, HostOptions* o, std::initializer_list<const char*> binaries);

/// Checks, before anything starts, the DDS Security identity of every process of `vehicles`
/// vehicles on `dds` (fastdds | cyclonedds | mixed: even indices Fast DDS) and, with `world`, the
/// world's (on `dds`, Fast DDS for mixed) in `dir` (transport::CheckSecurityFiles). "" if all are
/// good, else which identity and file is wrong.
std::string CheckSwarmSecurity(const std::string& dir, const std::string& dds, int vehicles, bool world = true);
/// The same for the processes of one host: vehicle `id`, or the world with id < 0.
std::string CheckHostSecurity(const HostOptions& o, int id);

/// The directory of this executable (the default --bin-dir).
std::string SelfDir();

/// The three processes of vehicle `id` on this host (sensing, estimator, control), each with its
/// exact command line and the restart policy of `o`. Names: sensing-N, estimator-N, control-N.
std::vector<supervisor::ChildSpec> VehicleProcesses(const HostOptions& o, int id);
/// The world process (swarmtrack-world, result in run_dir/result.json), named "world".
supervisor::ChildSpec WorldProcess(const HostOptions& o);
/// A Fast DDS discovery server listening on `listen` (A.B.C.D:PORT), named "discovery".
supervisor::ChildSpec DiscoveryProcess(const HostOptions& o, const std::string& listen);
/// The restart policy of `o`.
supervisor::RestartPolicy PolicyOf(const HostOptions& o);

/// A swarm as hosts: the world at `world_address`, vehicle i at `vehicle_addresses[i]`. Every host
/// gets the others as unicast peers (with --discovery unicast).
struct SwarmLayout {
  std::string swarmtrack = "swarmtrack";  ///< the swarmtrack executable on the hosts
  std::string world_address;
  std::vector<std::string> vehicle_addresses;
  std::string serve_discovery;       ///< --discovery server: the world host serves it at this A.B.C.D:PORT
  std::vector<std::string> vendors;  ///< per vehicle (empty: HostOptions::dds for all)
  std::string run_root;              ///< each host's run dir is run_root/<host name>
  std::string radio_control;         ///< the world host's --radio-control (Unix socket), if any
};
/// `swarmtrack world ...` for the world host of `layout` (run dir run_root/world).
std::vector<std::string> WorldHostCommand(const HostOptions& shared, const SwarmLayout& layout);
/// `swarmtrack vehicle ... --id i` for vehicle i's host (run dir run_root/vehicle-i).
std::vector<std::string> VehicleHostCommand(const HostOptions& shared, const SwarmLayout& layout, int i);

}  // namespace swarmtrack::cli
