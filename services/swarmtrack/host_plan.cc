#include "host_plan.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "swarmtrack/transport/transport.h"

namespace swarmtrack::cli {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// The options every service of the swarm takes, in the services' syntax.
std::vector<std::string> ServiceCommon(const HostOptions& o) {
  std::vector<std::string> a{"--scenario",
                             o.scenario_path,
                             "--dds",
                             o.dds,
                             "--domain",
                             std::to_string(o.domain),
                             "--prefix",
                             o.prefix,
                             "--run-dir",
                             o.run_dir,
                             "--lease",
                             Num(o.lease_s),
                             "--discovery-timeout",
                             Num(o.discovery_timeout_s),
                             "--discovery",
                             o.discovery};
  if (!o.discovery_server.empty()) {
    a.push_back("--discovery-server");
    a.push_back(o.discovery_server);
  }
  if (!o.peers.empty()) {
    std::string joined;
    for (const auto& p : o.peers) joined += (joined.empty() ? "" : ",") + p;
    a.push_back("--dds-peers");
    a.push_back(joined);
  }
  for (const auto& s : o.sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  if (o.realtime) a.push_back("--realtime");
  if (!o.security_dir.empty()) {
    a.push_back("--security");
    a.push_back(o.security_dir);
  }
  if (o.radio_range != "app") {
    a.push_back("--radio-range");
    a.push_back(o.radio_range);
  }
  return a;
}

/// The options of `swarmtrack vehicle|world` shared by every host, in that command's syntax.
std::vector<std::string> HostCommon(const HostOptions& o, const std::string& dds, const std::vector<std::string>& peers,
                                    const std::string& run_dir) {
  std::vector<std::string> a{o.scenario_path,
                             "--dds",
                             dds,
                             "--domain",
                             std::to_string(o.domain),
                             "--prefix",
                             o.prefix,
                             "--discovery",
                             o.discovery,
                             "--run-dir",
                             run_dir,
                             "--lease",
                             Num(o.lease_s),
                             "--discovery-timeout",
                             Num(o.discovery_timeout_s),
                             "--restart",
                             o.restart,
                             "--max-restarts",
                             std::to_string(o.max_restarts),
                             "--backoff",
                             Num(o.backoff_s),
                             "--max-backoff",
                             Num(o.max_backoff_s)};
  if (!o.discovery_server.empty()) {
    a.push_back("--discovery-server");
    a.push_back(o.discovery_server);
  }
  if (!peers.empty()) {
    std::string joined;
    for (const auto& p : peers) joined += (joined.empty() ? "" : ",") + p;
    a.push_back("--peers");
    a.push_back(joined);
  }
  for (const auto& s : o.sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  if (o.realtime) a.push_back("--realtime");
  if (o.radio_range != "app") {
    a.push_back("--radio-range");
    a.push_back(o.radio_range);
  }
  if (!o.bin_dir.empty()) {
    a.push_back("--bin-dir");
    a.push_back(o.bin_dir);
  }
  if (!o.security_dir.empty()) {
    a.push_back("--security");
    a.push_back(o.security_dir);
  }
  if (o.estimate_readers > 0) {
    a.push_back("--estimate-readers");
    a.push_back(std::to_string(o.estimate_readers));
  }
  return a;
}

std::vector<std::string> OthersThan(const SwarmLayout& l, const std::string& self) {
  std::vector<std::string> out;
  auto add = [&](const std::string& a) {
    if (!a.empty() && a != self && std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
  };
  add(l.world_address);
  for (const auto& v : l.vehicle_addresses) add(v);
  return out;
}

}  // namespace

bool HostOptions::IsValid(std::string* why) const {
  if (scenario_path.empty()) return (*why = "a scenario file is required", false);
  if (dds != "fastdds" && dds != "cyclonedds")
    return (*why = "--dds: expected fastdds or cyclonedds, got '" + dds + "'", false);
  if (domain < 0 || domain > 232) return (*why = "--domain: expected 0..232", false);
  transport::Discovery d;
  if (!transport::ParseDiscovery(discovery, &d)) {
    return (*why = "--discovery: expected unicast, multicast or server, got '" + discovery + "'", false);
  }
  if (d == transport::Discovery::kServer) {
    if (dds != "fastdds") return (*why = "--discovery server needs --dds fastdds (Cyclone DDS has no client)", false);
    if (const auto address = transport::ParseUdpAddress(discovery_server); !address)
      return (*why = "--discovery-server: " + address.error().message, false);
  } else if (!discovery_server.empty()) {
    return (*why = "--discovery-server needs --discovery server", false);
  }
  if (!peers.empty() && d != transport::Discovery::kUnicast)
    return (*why = "--peers is for --discovery unicast", false);
  for (const auto& p : peers) {
    if (const auto address = transport::ParseUdpAddress(p + ":7400"); !address)
      return (*why = "--peers: '" + p + "': " + address.error().message, false);
  }
  if (!(lease_s > 0.0 && lease_s < 600.0)) return (*why = "--lease: expected (0, 600) s", false);
  if (!(discovery_timeout_s > 0.0 && discovery_timeout_s < 3600.0)) {
    return (*why = "--discovery-timeout: expected (0, 3600) s", false);
  }
  if (radio_range != "app" && radio_range != "network")
    return (*why = "--radio-range: expected app or network, got '" + radio_range + "'", false);
  if (estimate_readers < 0 || estimate_readers > service::kMaxEstimateReaders)
    return (*why = "--estimate-readers: expected 0.." + std::to_string(service::kMaxEstimateReaders), false);
  if (!radio_control.empty() && radio_range != "network")
    return (*why = "--radio-control needs --radio-range network", false);
  supervisor::Restart r;
  if (!supervisor::ParseRestart(restart, &r)) {
    return (*why = "--restart: expected never, on-failure or always, got '" + restart + "'", false);
  }
  if (std::string w; !PolicyOf(*this).IsValid(&w)) return (*why = w, false);
  if (!security_dir.empty() && d == transport::Discovery::kServer) {
    return (*why = "--security with --discovery server is not supported (use unicast or multicast)", false);
  }
  return true;
}

void AddHostOptions(CLI::App* app, HostOptions* o) {
  app->add_option("scenario", o->scenario_path, "scenario file (TOML); the same on every host")->required();
  app->add_option("--set", o->sets, "override a scenario field, e.g. --set vehicles=5 (the same on every host)");
  app->add_option("--dds", o->dds, "fastdds | cyclonedds (this host's vendor; hosts may differ)");
  app->add_option("--domain", o->domain, "DDS domain id (default 0; the same on every host)");
  app->add_option("--prefix", o->prefix, "topic prefix of the swarm (default swarm/; the same on every host)");
  app->add_option("--discovery", o->discovery,
                  "unicast (initial peers: --peers) | multicast (SPDP multicast on the network) | server (Fast DDS "
                  "discovery server at --discovery-server)");
  app->add_option("--discovery-server", o->discovery_server, "--discovery server: its address, A.B.C.D:PORT");
  app->add_option("--peers", o->peers, "unicast discovery: IPv4 addresses of the other hosts, comma-separated")
      ->delimiter(',');
  app->add_option("--run-dir", o->run_dir,
                  "directory for logs, commands.sh and results (default: a fresh one in /tmp)");
  app->add_option("--lease", o->lease_s, "seconds after which the world drops a silent process (default 2)");
  app->add_option("--discovery-timeout", o->discovery_timeout_s,
                  "seconds each process waits for its peers at start (default 60); a process that gives up is "
                  "restarted per --restart, so hosts may come up in any order");
  app->add_flag("--realtime", o->realtime, "wall clock at dt instead of lockstep");
  app->add_option("--bin-dir", o->bin_dir, "where the swarmtrack-* service binaries are (default: beside swarmtrack)");
  app->add_option("--restart", o->restart,
                  "never | on-failure (default) | always: when a process that ended is started again");
  app->add_option("--max-restarts", o->max_restarts,
                  "consecutive restarts before giving up on a process (default 10; -1 never)");
  app->add_option("--backoff", o->backoff_s, "first restart delay in s (default 0.5; doubles per consecutive restart)");
  app->add_option("--max-backoff", o->max_backoff_s, "bound of the restart delay in s (default 10)");
  app->add_option("--security", o->security_dir,
                  "DDS Security: a directory made by 'swarmtrack security init' (the same material on every "
                  "host; each process uses its own identity); checked before anything starts");
  app->add_option("--radio-range", o->radio_range,
                  "app (default: each vehicle's readers drop what comes from beyond C_r) | network (the network "
                  "does, e.g. swarmtrack netlab's range controller; the same on every host)");
  app->add_option("--estimate-readers", o->estimate_readers, kEstimateReadersHelp);
}

/// Fills in the defaults that depend on the host (run dir, bin dir); false with a message.
bool PrepareHost(const char* who, HostOptions* o, std::initializer_list<const char*> binaries) {
  std::string why;
  if (!o->IsValid(&why)) {
    std::cerr << "swarmtrack " << who << ": " << why << "\n";
    return false;
  }
  if (o->bin_dir.empty()) o->bin_dir = SelfDir();
  for (const char* b : binaries) {
    if (access((o->bin_dir + "/" + b).c_str(), X_OK) != 0) {
      std::cerr << "swarmtrack " << who << ": " << o->bin_dir << "/" << b << " not found (use --bin-dir)\n";
      return false;
    }
  }
  if (o->run_dir.empty()) {
    char tmpl[] = "/tmp/swarmtrack-host-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) {
      std::cerr << "swarmtrack " << who << ": cannot create a run directory\n";
      return false;
    }
    o->run_dir = tmpl;
  }
  return true;
}

std::string CheckSwarmSecurity(const std::string& dir, const std::string& dds, int vehicles, bool world) {
  auto vendor_of = [&](int i) {
    if (dds == "mixed") return i % 2 == 0 ? transport::Vendor::kFastDds : transport::Vendor::kCycloneDds;
    return dds == "cyclonedds" ? transport::Vendor::kCycloneDds : transport::Vendor::kFastDds;
  };
  std::vector<std::pair<std::string, transport::Vendor>> ids;
  if (world) ids.emplace_back("world", dds == "cyclonedds" ? transport::Vendor::kCycloneDds : transport::Vendor::kFastDds);
  for (int i = 0; i < vehicles; ++i) {
    for (const char* kind : {"sensing", "estimator", "control"}) {
      ids.emplace_back(transport::SecurityIdentity(kind, i), vendor_of(i));
    }
  }
  for (const auto& [role, vendor] : ids) {
    const transport::Status st = transport::CheckSecurityFiles(transport::SecurityFilesIn(dir, role, vendor));
    if (!st.ok()) return "identity " + role + " (" + transport::ToString(vendor) + "): " + st.error().message;
  }
  return {};
}

std::string CheckHostSecurity(const HostOptions& o, int id) {
  if (o.security_dir.empty()) return {};
  const transport::Vendor v = o.dds == "cyclonedds" ? transport::Vendor::kCycloneDds : transport::Vendor::kFastDds;
  std::vector<std::string> roles;
  if (id < 0) {
    roles.push_back("world");
  } else {
    for (const char* kind : {"sensing", "estimator", "control"}) roles.push_back(transport::SecurityIdentity(kind, id));
  }
  for (const auto& role : roles) {
    const transport::Status st = transport::CheckSecurityFiles(transport::SecurityFilesIn(o.security_dir, role, v));
    if (!st.ok()) return "identity " + role + " (" + transport::ToString(v) + "): " + st.error().message;
  }
  return {};
}

std::string SelfDir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

supervisor::RestartPolicy PolicyOf(const HostOptions& o) {
  supervisor::RestartPolicy p;
  (void)supervisor::ParseRestart(o.restart, &p.when);
  p.initial_backoff_s = o.backoff_s;
  p.max_backoff_s = o.max_backoff_s;
  p.max_restarts = o.max_restarts;
  // A process that lived through its discovery timeout was healthy; its next crash starts over.
  p.stable_after_s = std::max(10.0, o.discovery_timeout_s);
  return p;
}

std::vector<supervisor::ChildSpec> VehicleProcesses(const HostOptions& o, int id) {
  std::vector<supervisor::ChildSpec> out;
  for (const char* kind : {"sensing", "estimator", "control"}) {
    supervisor::ChildSpec c;
    c.name = std::string(kind) + "-" + std::to_string(id);
    c.argv = {o.bin_dir + "/swarmtrack-" + kind, "--vehicle", std::to_string(id)};
    for (auto& a : ServiceCommon(o)) c.argv.push_back(a);
    if (std::string_view(kind) == "estimator" && o.estimate_readers > 0) {
      c.argv.push_back("--estimate-readers");
      c.argv.push_back(std::to_string(o.estimate_readers));
    }
    c.restart = PolicyOf(o);
    out.push_back(std::move(c));
  }
  return out;
}

supervisor::ChildSpec WorldProcess(const HostOptions& o) {
  supervisor::ChildSpec c;
  c.name = "world";
  c.argv = {o.bin_dir + "/swarmtrack-world"};
  for (auto& a : ServiceCommon(o)) c.argv.push_back(a);
  c.argv.push_back("--result");
  c.argv.push_back(o.run_dir + "/result.json");
  if (!o.radio_control.empty()) {
    c.argv.push_back("--radio-control");
    c.argv.push_back(o.radio_control);
  }
  c.restart = PolicyOf(o);
  return c;
}

supervisor::ChildSpec DiscoveryProcess(const HostOptions& o, const std::string& listen) {
  supervisor::ChildSpec c;
  c.name = "discovery";
  c.argv = {o.bin_dir + "/swarmtrack-discovery", "--listen", listen, "--domain", std::to_string(o.domain)};
  c.restart = PolicyOf(o);
  c.restart.when = supervisor::Restart::kAlways;  // a discovery server is a daemon: never done
  c.restart.max_restarts = -1;
  return c;
}

std::vector<std::string> WorldHostCommand(const HostOptions& swarm, const SwarmLayout& l) {
  HostOptions shared = swarm;
  shared.restart = "never";  // a restarted world would start the run over from step 0
  std::vector<std::string> a{l.swarmtrack, "world"};
  const bool unicast = shared.discovery == "unicast";
  const std::string dds = l.vendors.empty() || shared.dds == "cyclonedds" ? shared.dds : "fastdds";
  for (auto& x : HostCommon(shared, dds, unicast ? OthersThan(l, l.world_address) : std::vector<std::string>{},
                            l.run_root + "/world")) {
    a.push_back(x);
  }
  if (!l.radio_control.empty()) {
    a.push_back("--radio-control");
    a.push_back(l.radio_control);
  }
  if (!l.serve_discovery.empty()) {
    a.push_back("--serve-discovery");
    a.push_back(l.serve_discovery);
  }
  return a;
}

std::vector<std::string> VehicleHostCommand(const HostOptions& shared, const SwarmLayout& l, int i) {
  const auto idx = static_cast<std::size_t>(i);
  const std::string self = idx < l.vehicle_addresses.size() ? l.vehicle_addresses[idx] : "";
  const std::string dds = idx < l.vendors.size() ? l.vendors[idx] : shared.dds;
  std::vector<std::string> a{l.swarmtrack, "vehicle"};
  const bool unicast = shared.discovery == "unicast";
  for (auto& x : HostCommon(shared, dds, unicast ? OthersThan(l, self) : std::vector<std::string>{},
                            l.run_root + "/vehicle-" + std::to_string(i))) {
    a.push_back(x);
  }
  a.push_back("--id");
  a.push_back(std::to_string(i));
  return a;
}

}  // namespace swarmtrack::cli
