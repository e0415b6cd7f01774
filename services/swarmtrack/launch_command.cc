// swarmtrack launch SCENARIO [--dds fastdds|cyclonedds|mixed] [--realtime] [--set key=value]...
//                            [--runs N] [--seed S]
//                            [--json FILE] [--run-dir DIR] [--domain D] [--prefix P]
//                            [--discovery auto|unicast|multicast|server]
//                            [--restart never|on-failure|always] [--max-restarts N] [--backoff S]
//                            [--vehicle N] [--peers LIST]   (chameleon scenarios)
// Starts swarmtrack-world and sensing/estimator/control per vehicle on localhost under the same
// supervisor as `swarmtrack vehicle` / `swarmtrack world` (services/supervisor; the processes'
// command lines from host_plan.h): each with its stdout/stderr in DIR/<process>.log, the exact
// command lines in DIR/commands.sh, restart with bounded back-off under --restart; shows progress;
// forwards SIGINT/SIGTERM; reports processes that die; prints the same report as `swarmtrack
// simulate` plus per-link radio counters and the restarts.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.h"
#include "host_plan.h"
#include "live_view.h"
#include "swarmtrack/report/progress.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sim/metrics.h"
#include "swarmtrack/supervisor/cpu_usage.h"
#include "swarmtrack/transport/transport.h"
#include "swarmtrack/videography/flight_steps.h"
#include "swarmtrack/videography/scenario.h"
#include "videography_report.h"

namespace swarmtrack::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnLaunchSignal(int sig) { g_signal = sig; }

std::string LastLines(const std::string& path, std::size_t n) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += "    | " + l + "\n";
  return out;
}

/// How launch runs its children under the supervisor (the one of `swarmtrack vehicle`): logs and
/// commands.sh in the run directory; a child gets SIGTERM when the launcher dies (PDEATHSIG), so
/// even a launcher killed with -9 takes its swarm down, each process leaving DDS cleanly.
supervisor::SupervisorOptions LaunchSupervisorOptions(const std::string& run_dir, std::ostream* log) {
  supervisor::SupervisorOptions o;
  o.run_dir = run_dir;
  o.stop_timeout_s = 5.0;
  o.death_signal = SIGTERM;
  o.log = log;
  o.log_name = "swarmtrack launch";
  return o;
}

/// True when the child's last end was bad: a non-zero exit or a signal, except the SIGTERM of the
/// launcher's own stop. A child restarted after a crash and ending cleanly is not (it recovered).
bool EndedBadly(const supervisor::ChildState& c) {
  if (c.running || !c.has_exited) return false;
  if (WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0) return false;
  return !(c.ended_in_stop && WIFSIGNALED(c.last_status) && WTERMSIG(c.last_status) == SIGTERM);
}

/// Prints every crash of a supervised child once (pid, exit status, last log lines, the restart).
class CrashReporter {
 public:
  explicit CrashReporter(std::string run_dir) : run_dir_(std::move(run_dir)) {}
  void Report(const supervisor::Supervisor& s) {
    for (const auto& c : s.States()) {
      auto& [failures, starts] = seen_[c.name];
      if (c.failures > failures) {
        failures = c.failures;
        ++total_;
        const std::string log = run_dir_ + "/" + c.name + ".log";
        std::cerr << "\nswarmtrack launch: " << c.name << " (pid " << c.last_pid
                  << ") died: " << supervisor::DescribeStatus(c.last_status)
                  << (c.restart_at ? "; restarting it (restart " + std::to_string(c.consecutive_restarts) + ")"
                                   : std::string(c.gave_up ? "; given up" : ""))
                  << "; last lines of " << log << ":\n"
                  << LastLines(log, 8);
      }
      if (c.starts > starts) {
        if (starts > 0) std::cerr << "swarmtrack launch: " << c.name << " restarted (pid " << c.last_pid << ")\n";
        starts = c.starts;
      }
    }
  }
  /// Crashes reported so far.
  int total() const { return total_; }

 private:
  std::string run_dir_;
  std::map<std::string, std::pair<int, int>> seen_;  ///< per child: failures and starts reported
  int total_ = 0;
};

/// A flying-chameleons scenario (scenarios/chameleon/*.toml) has a [chameleon] table.
bool IsChameleonScenario(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line.compare(first, 11, "[chameleon]") == 0) return true;
  }
  return false;
}

/// The last line of a log that is a JSON object (each chameleon service prints one summary).
nlohmann::json LastJsonLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  nlohmann::json last;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded()) last = std::move(j);
  }
  return last;
}

/// Fast DDS-only swarms larger than this use a discovery server under --discovery auto. Measured
/// on 2 cores (QOS.md, "Discovery"): unicast discovery took 21-29 s at 25 vehicles and never
/// completed at 50; with the server 3.4 s at 25.
constexpr int kAutoServerAboveVehicles = 16;

/// What every launch needs before it starts processes: the binaries, a domain, a run directory,
/// a topic prefix and the signal handlers. Returns 0, or the exit status to return.
int PrepareRun(std::initializer_list<const char*> binaries, const std::string& bin_dir, int* domain,
               std::string* run_dir, std::string* prefix) {
  for (const char* b : binaries) {
    if (access((bin_dir + "/" + b).c_str(), X_OK) != 0) {
      std::cerr << "swarmtrack launch: " << bin_dir << "/" << b << " not found (use --bin-dir)\n";
      return 2;
    }
  }
  if (*domain < 0) *domain = static_cast<int>(100 + getpid() % 120);
  if (run_dir->empty()) {
    char tmpl[] = "/tmp/swarmtrack-launch-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) {
      std::cerr << "swarmtrack launch: cannot create a run directory\n";
      return 1;
    }
    *run_dir = tmpl;
  } else {
    std::error_code ec;
    std::filesystem::create_directories(*run_dir, ec);
    if (ec) {
      std::cerr << "swarmtrack launch: --run-dir " << *run_dir << ": " << ec.message() << "\n";
      return 2;
    }
  }
  if (prefix->empty()) *prefix = "run" + std::to_string(getpid()) + "/";
  std::cerr << "swarmtrack launch: run directory " << *run_dir << ", domain " << *domain << "\n";
  struct sigaction sa {};
  sa.sa_handler = OnLaunchSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return 0;
}

/// Who a launched chameleon is and whose target estimates it fuses.
struct ChameleonRole {
  int vehicle = 0;
  std::string peers;  ///< swarmtrack-chameleon-control --peers syntax; empty: none
  int estimate_readers = 0;  ///< readers of its estimates outside this launch (chameleons with it in --peers)
};

/// Flies the chameleon vehicle of a §5 experiment: its sensing and control processes on one
/// domain; they pace each other by messages (no world process: the sensing process simulates the
/// targets and cameras, see services/chameleon_sensing). With peers, it joins the vehicles on the
/// same domain and prefix (another launch: a bearing-only swarm, other chameleons).
int LaunchChameleon(const std::string& scenario_path, const std::string& dds, int domain, std::string prefix,
                    std::string run_dir, double lease_s, const std::string& bin_dir, const std::string& json_path,
                    const ChameleonRole& role) {
  if (const int rc = PrepareRun({"swarmtrack-chameleon-sensing", "swarmtrack-chameleon-control"}, bin_dir, &domain,
                                &run_dir, &prefix);
      rc != 0) {
    return rc;
  }
  std::ofstream sup_log(run_dir + "/supervisor.log");
  supervisor::Supervisor s(LaunchSupervisorOptions(run_dir, &sup_log));
  const std::string v = std::to_string(role.vehicle);
  std::string why;
  for (const std::string kind : {"control", "sensing"}) {
    supervisor::ChildSpec c;
    c.name = "chameleon-" + kind + "-" + v;
    c.argv = {bin_dir + "/swarmtrack-chameleon-" + kind,
              "--vehicle",
              v,
              "--scenario",
              scenario_path,
              "--dds",
              dds,
              "--domain",
              std::to_string(domain),
              "--prefix",
              prefix,
              "--run-dir",
              run_dir,
              "--lease",
              std::to_string(lease_s)};
    if (kind == "sensing" && role.estimate_readers > 0) {
      c.argv.push_back("--consumers");  // its own control process plus the others
      c.argv.push_back(std::to_string(1 + role.estimate_readers));
    }
    if (kind == "control" && !role.peers.empty()) {
      for (const auto& x : {std::string("--peers"), role.peers, std::string("--peer-lease"), std::to_string(lease_s)}) {
        c.argv.push_back(x);
      }
    }
    c.restart.when = supervisor::Restart::kNever;  // the pair paces each other: a lone restart would wait in vain
    std::filesystem::remove(run_dir + "/" + c.name + ".log");
    if (const core::Status added = s.Add(std::move(c)); !added.ok()) {
      std::cerr << "swarmtrack launch: " << added.error().message << "\n";
      return 1;
    }
  }
  if (const core::Status started = s.Start(); !started.ok()) {
    std::cerr << "swarmtrack launch: " << started.error().message << "\n";
    return 1;
  }
  CrashReporter crashes(run_dir);
  while (s.Step(std::chrono::milliseconds(200))) {
    crashes.Report(s);
    // Ctrl-C, or one of the pair ended badly: its partner would wait for it in vain.
    if ((g_signal != 0 || crashes.total() > 0) && !s.stopping()) s.BeginStop();
  }
  crashes.Report(s);
  int failures = 0;
  for (const auto& c : s.States()) failures += EndedBadly(c) || c.failures > 0 ? 1 : 0;
  nlohmann::json j;
  j["scenario"] = scenario_path;
  j["mode"] = "launch";
  j["dds"] = dds;
  j["run_dir"] = run_dir;
  j["processes"] = nlohmann::json::array();
  for (const auto& c : s.States()) {
    nlohmann::json summary = LastJsonLine(run_dir + "/" + c.name + ".log");
    std::cout << c.name << ": " << (summary.is_null() ? std::string("(no summary)") : summary.dump()) << "\n";
    j["processes"].push_back(
        {{"name", c.name}, {"status", supervisor::DescribeStatus(c.last_status)}, {"summary", summary}});
  }
  // Time averages of the §5 index over the run, from the sensing process's per-step record.
  {
    std::ifstream csv(run_dir + "/chameleon_sensing_v" + v + ".csv");
    std::string line;
    std::getline(csv, line);
    std::vector<std::string> header;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) header.push_back(line);
    const auto col = [&](const char* name) {
      const auto it = std::find(header.begin(), header.end(), name);
      return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    };
    const int mean_col = col("mean_j_true");
    const int max_col = col("max_j_true");
    double mean_sum = 0.0;
    double max_sum = 0.0;
    int rows = 0;
    while (mean_col >= 0 && max_col >= 0 && std::getline(csv, line)) {
      std::vector<std::string> cells;
      for (std::stringstream ss(line); std::getline(ss, line, ',');) cells.push_back(line);
      if (static_cast<int>(cells.size()) <= std::max(mean_col, max_col)) continue;
      mean_sum += std::strtod(cells[static_cast<std::size_t>(mean_col)].c_str(), nullptr);
      max_sum += std::strtod(cells[static_cast<std::size_t>(max_col)].c_str(), nullptr);
      ++rows;
    }
    if (rows > 0) {
      j["steps"] = rows;
      j["mean_j"] = mean_sum / rows;
      j["max_j"] = max_sum / rows;
      std::cout << "time-averaged J_i over " << rows << " steps: mean " << mean_sum / rows << ", max " << max_sum / rows
                << "\n";
    }
  }
  j["ok"] = failures == 0 && g_signal == 0;
  if (!json_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack launch: " << written.error().message << "\n";
      return 1;
    }
  }
  if (g_signal != 0) return 130;
  return failures == 0 ? 0 : 1;
}

/// `swarmtrack launch` of a videography scenario (a file with `shots`): the planner, the world and
/// one process per drone (services/videography), paced by their messages; its own options (the
/// bearing-only ones do not apply). The world's report is the launch's, with the same keys as
/// `swarmtrack simulate --runs 1` of the scenario.
int LaunchVideography(int argc, char** argv) {
  CLI::App app{
      "Fly a videography scenario distributed (Ray et al. 2021): the shot planner, the world (the car and the "
      "report) and two processes per drone (its sensing of the car; its viewpoint MPC and its plant), over DDS.",
      "swarmtrack launch"};
  std::string scenario_path, dds = "fastdds", json_path, run_dir, prefix, bin_dir = SelfDir(), trace_path;
  std::vector<std::string> sets;
  int domain = -1;
  double lease_s = 10.0, duration_s = 0.0, discovery_timeout_s = 60.0, loss = 0.0;
  std::int64_t seed = -1;
  bool realtime = false;
  int runs = 1;
  app.add_option("scenario", scenario_path, "videography scenario file (TOML, scenarios/videography/)")->required();
  app.add_option("--runs", runs,
                 "trials one after the other, trial k driving lap k (simulate --runs K's run k+1; the paper flies "
                 "10); one report over them, with simulate --runs K's keys")
      ->check(CLI::Range(1, 1000));
  app.add_option("--loss", loss,
                 "emulated radio loss of the drones' predictions of each other, probability per packet and link "
                 "(counted: lost_peer_predictions, late_peer_predictions)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--dds", dds, "fastdds | cyclonedds | mixed (the planner, world and odd drones Fast DDS, even drones "
                               "Cyclone DDS)");
  app.add_option("--set", sets, "override a scenario field, e.g. --set mpc.max_iterations=10");
  app.add_option("--seed", seed, "the scenario's seed, as simulate --seed")->check(CLI::Range(0, 2147483647));
  app.add_option("--duration", duration_s, "fly only the lap's first S seconds (default: the whole lap)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--realtime", realtime,
               "wall clock at the MPC's dt instead of lockstep (set a wall-clock budget with --set mpc.max_wall_s=S)");
  app.add_option("--json", json_path, "write the world's report (as simulate --json) to FILE");
  app.add_option("--trace", trace_path,
                 "write every step's drone positions and viewpoints (CSV, as simulate --trace; trial 1's with --runs)");
  app.add_option("--run-dir", run_dir, "directory for logs (default: a fresh one in /tmp)");
  app.add_option("--domain", domain, "DDS domain id (default: derived from the process id)")->check(CLI::Range(0, 232));
  app.add_option("--prefix", prefix, "topic prefix of this run (default: run<pid>/)");
  app.add_option("--lease", lease_s, "seconds a lockstep step may wait for a drone (default 10)")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--discovery-timeout", discovery_timeout_s, "seconds every process waits for its peers at start")
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--bin-dir", bin_dir, "where the swarmtrack-* service binaries are");
  std::string record_path;
  app.add_option("--record", record_path,
                 "record the flight as an MCAP file (the videography topics plus the channels of `simulate --record`): "
                 "`swarmtrack record`, started by launch, in lockstep with the world");
  LiveViewOptions live_view;
  AddLiveViewOptions(app, &live_view, /*with_wait=*/true);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (live_view.enabled()) {
    if (const core::Status probed = ProbeLiveViewPort(&live_view); !probed.ok()) {
      std::cerr << "swarmtrack launch: --foxglove: " << probed.error().message << "\n";
      return 2;
    }
  }
  if (dds != "fastdds" && dds != "cyclonedds" && dds != "mixed") {
    std::cerr << "swarmtrack launch: --dds: expected fastdds, cyclonedds or mixed, got '" << dds << "'\n";
    return 2;
  }
  if (!std::isfinite(lease_s) || !std::isfinite(duration_s) || !std::isfinite(discovery_timeout_s)) {
    std::cerr << "swarmtrack launch: --lease, --duration and --discovery-timeout take finite seconds\n";
    return 2;
  }
  if (runs > 1 && (!record_path.empty() || live_view.enabled())) {
    std::cerr << "swarmtrack launch: --record and --foxglove take one trial (no --runs)\n";
    return 2;
  }
  if (seed >= 0) sets.push_back("seed=" + std::to_string(seed));
  videography::VideographyScenario sc;
  auto loaded = videography::LoadVideographyScenario(scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  if (const int rc = PrepareRun({"swarmtrack-videography-planner", "swarmtrack-videography-world",
                                 "swarmtrack-videography-sensing", "swarmtrack-videography-drone"},
                                bin_dir, &domain, &run_dir, &prefix);
      rc != 0) {
    return rc;
  }
  // One distributed trial: the car drives trial lap `trial` (simulate's run trial+1) in `rdir`
  // with the topic prefix `pfx`; its world's report in *j, its result (TrialSummaryText) in
  // rdir/videography_result.txt. Returns false only when the processes could not be started.
  std::string why;
  const auto fly = [&](int trial, const std::string& rdir, const std::string& pfx, const std::string& trace_out,
                       nlohmann::json* out) -> bool {
    const std::string world_json = rdir + "/videography_world.json";
    const std::string world_result = rdir + "/videography_result.txt";
    const std::string world_trace = trace_out.empty() ? rdir + "/videography_trace.csv" : trace_out;
    std::filesystem::remove(world_json);
    std::filesystem::remove(world_result);
    std::ofstream sup_log(rdir + "/supervisor.log");
    supervisor::Supervisor s(LaunchSupervisorOptions(rdir, &sup_log));
    core::Status status;  // the first failure of Add / Start
    const auto add = [&](const std::string& name, const std::string& role, int drone, const std::string& vendor) {
      supervisor::ChildSpec c;
      c.name = name;
      c.argv = {bin_dir + "/swarmtrack-videography-" + role,
                "--scenario",
                scenario_path,
                "--dds",
                vendor,
                "--domain",
                std::to_string(domain),
                "--prefix",
                pfx,
                "--run-dir",
                rdir,
                "--lease",
                std::to_string(lease_s),
                "--discovery-timeout",
                std::to_string(discovery_timeout_s)};
      if (drone >= 0) {
        c.argv.push_back("--vehicle");
        c.argv.push_back(std::to_string(drone));
        if (loss > 0.0 && role == "drone") {  // the loss is on the peers' predictions
          c.argv.push_back("--loss");
          c.argv.push_back(std::to_string(loss));
        }
      }
      for (const auto& x : sets) {
        c.argv.push_back("--set");
        c.argv.push_back(x);
      }
      if (realtime) c.argv.push_back("--realtime");
      if (role == "world") {
        for (const auto& x : {std::string("--duration"), std::to_string(duration_s), std::string("--json"), world_json,
                              std::string("--trace"), world_trace, std::string("--trial"), std::to_string(trial),
                              std::string("--result"), world_result}) {
          c.argv.push_back(x);
        }
        if (!record_path.empty() || live_view.enabled()) c.argv.push_back("--recorder");
      }
      c.restart.when = supervisor::Restart::kNever;  // lockstep: a restarted drone would have lost its MPC's state
      std::filesystem::remove(rdir + "/" + c.name + ".log");
      status = s.Add(std::move(c));
      return status.ok();
    };
    const auto vendor_of = [&](int drone) {
      if (dds != "mixed") return dds;
      return drone >= 0 && drone % 2 == 1 ? std::string("cyclonedds") : std::string("fastdds");
    };
    const bool recorder = !record_path.empty() || live_view.enabled();
    bool ok = true;
    if (recorder) {
      // The recorder first: the world (--recorder) waits for it and for its acknowledgement of every
      // step. With --foxglove it also serves every channel live, with or without a file.
      supervisor::ChildSpec r;
      r.name = "record";
      r.argv = {bin_dir + "/swarmtrack", "record"};
      if (!record_path.empty()) r.argv.push_back(record_path);
      for (const std::string& x : {std::string("--command"), std::string("launch"), std::string("--stats"),
                                   rdir + "/record-stats.json", std::string("--scenario"), scenario_path,
                                   std::string("--dds"), std::string(dds == "cyclonedds" ? "cyclonedds" : "fastdds"),
                                   std::string("--domain"), std::to_string(domain), std::string("--prefix"), pfx,
                                   std::string("--duration"), std::to_string(duration_s)}) {
        r.argv.push_back(x);
      }
      if (live_view.enabled()) {
        for (const std::string& x :
             {std::string("--foxglove"), std::to_string(live_view.port), std::string("--foxglove-address"),
              live_view.address, std::string("--foxglove-queue"), std::to_string(live_view.queue)}) {
          r.argv.push_back(x);
        }
        if (live_view.wait_s > 0.0) {
          r.argv.push_back("--foxglove-wait");
          r.argv.push_back(std::to_string(live_view.wait_s));
        }
      }
      for (const auto& x : sets) {
        r.argv.push_back("--set");
        r.argv.push_back(x);
      }
      r.restart.when = supervisor::Restart::kNever;  // a restarted recorder would miss what was written meanwhile
      std::filesystem::remove(rdir + "/record.log");
      status = s.Add(std::move(r));
      ok = status.ok();
    }
    ok = ok && add("videography-planner", "planner", -1, vendor_of(-1)) &&
         add("videography-world", "world", -1, dds == "mixed" ? std::string("cyclonedds") : dds);
    // Each drone is two processes (§IV): its sensing of the target and its control (the MPC).
    for (int d = 0; ok && d < sc.drones; ++d) {
      ok = add("videography-sensing-" + std::to_string(d + 1), "sensing", d, vendor_of(d)) &&
           add("videography-drone-" + std::to_string(d + 1), "drone", d, vendor_of(d));
    }
    if (ok) status = s.Start();
    if (!status.ok()) {
      std::cerr << "swarmtrack launch: " << status.error().message << "\n";
      return false;
    }
    if (live_view.enabled()) {
      std::cerr << "swarmtrack launch: live view on ws://" << live_view.address << ":" << live_view.port
                << " (served by the recorder, log " << rdir << "/record.log; Foxglove: Open connection > Foxglove "
                << "WebSocket)" << std::endl;
    }
    CrashReporter crashes(rdir);
    while (s.Step(std::chrono::milliseconds(200))) {
      crashes.Report(s);
      // The world and the drones end the flight by themselves; the planner serves its assignment
      // until they have.
      bool flying = false;
      for (const auto& c : s.States()) flying = flying || (c.name != "videography-planner" && c.running);
      if ((!flying || g_signal != 0 || crashes.total() > 0) && !s.stopping()) s.BeginStop();
    }
    crashes.Report(s);
    int failures = 0;
    nlohmann::json& j = *out;
    j = nlohmann::json();
    std::ifstream in(world_json);
    if (in) j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) j = nlohmann::json::object();
    j["source"] = scenario_path;
    j["dds"] = dds;
    j["run_dir"] = rdir;
    j["processes"] = nlohmann::json::array();
    std::uint64_t late_predictions = 0, lost_predictions = 0;
    for (const auto& c : s.States()) {
      // The planner is stopped by launch (SIGTERM) once the world is done: that is its normal end.
      const bool bad = c.name == "videography-planner" ? c.failures > 0 : EndedBadly(c) || c.failures > 0;
      failures += bad ? 1 : 0;
      nlohmann::json summary = LastJsonLine(rdir + "/" + c.name + ".log");
      std::cout << c.name << ": " << (summary.is_null() ? std::string("(no summary)") : summary.dump()) << "\n";
      if (summary.is_object()) {
        late_predictions += summary.value("late_peer_predictions", std::uint64_t{0});
        lost_predictions += summary.value("peer_predictions_lost", std::uint64_t{0});
      }
      j["processes"].push_back(
          {{"name", c.name}, {"status", supervisor::DescribeStatus(c.last_status)}, {"summary", summary}});
    }
    // Over every drone: control steps that used an older peer prediction than the previous step's
    // (late or lost), and predictions the emulated loss dropped.
    j["late_peer_predictions"] = late_predictions;
    j["lost_peer_predictions"] = lost_predictions;
    j["loss"] = loss;
    if (!record_path.empty()) {
      j["recording"] = record_path;
      j["record_stats"] = report::ReadJsonFile(rdir + "/record-stats.json");
    }
    j["ok"] = failures == 0 && g_signal == 0 && j.contains("shots");
    return true;
  };

  if (runs == 1) {
    nlohmann::json j;
    if (!fly(0, run_dir, prefix, trace_path, &j)) return 1;

    if (j.contains("shots")) {
      std::cout << "shots (drone: shot, start, psi / theta / rho error, occluded):\n";
      for (const auto& o : j["shots"]) {
        std::cout << "  " << o["drone"] << ": " << o["shot"] << ", " << o["start_s"] << " s, " << o["psi_error_deg"]
                  << " deg / " << o["theta_error_deg"] << " deg / " << o["rho_error_m"] << " m, "
                  << o["occluded_fraction"] << "\n";
      }
      std::cout << "min separation " << j["min_separation_m"] << " m, min clearance " << j["min_obstacle_clearance_m"]
                << " m, MPC budget cuts " << j["mpc_budget_cuts"] << " of " << j["mpc_solves"] << "\n"
                << "peer predictions late " << j["late_peer_predictions"] << ", lost " << j["lost_peer_predictions"]
                << "\n";
    }
    if (!json_path.empty()) {
      if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
        std::cerr << "swarmtrack launch: " << written.error().message << "\n";
        return 1;
      }
    }
    if (g_signal != 0) return 130;
    return j["ok"].get<bool>() ? 0 : 1;
  }

  // --runs K: trial k (lap k, simulate's run k+1) in run_dir/trial-k, one after the other, each
  // with its own topic prefix; the report over them is simulate --runs K's (VideographyReport, the
  // same function over the worlds' results), plus what only a distributed run has.
  std::vector<videography::TrialResult> results;
  nlohmann::json trials = nlohmann::json::array();
  bool all_ok = true;
  std::uint64_t late_predictions = 0, lost_predictions = 0, late_states = 0;
  for (int k = 0; k < runs && g_signal == 0; ++k) {
    const std::string rdir = run_dir + "/trial-" + std::to_string(k);
    std::error_code ec;
    std::filesystem::create_directories(rdir, ec);
    std::cerr << "swarmtrack launch: trial " << k + 1 << " of " << runs << " (lap " << k << ") in " << rdir << "\n";
    nlohmann::json tj;
    if (!fly(k, rdir, prefix + "trial" + std::to_string(k) + "/", k == 0 ? trace_path : std::string(), &tj)) return 1;
    const bool ok = tj.value("ok", false);
    std::ifstream rin(rdir + "/videography_result.txt");
    std::stringstream text;
    text << rin.rdbuf();
    if (ok) {
      auto r = videography::ParseTrialSummary(text.str());
      if (!r) {
        std::cerr << "swarmtrack launch: trial " << k + 1 << ": " << rdir
                  << "/videography_result.txt: " << r.error().message << "\n";
        all_ok = false;
      } else {
        results.push_back(std::move(r).value());
      }
    }
    all_ok = all_ok && ok;
    late_predictions += tj.value("late_peer_predictions", std::uint64_t{0});
    lost_predictions += tj.value("lost_peer_predictions", std::uint64_t{0});
    late_states += tj.value("late_states", std::uint64_t{0});
    trials.push_back(
        {{"trial", k}, {"ok", ok}, {"run_dir", rdir}, {"processes", tj.value("processes", nlohmann::json())}});
    std::cerr << "swarmtrack launch: trial " << k + 1 << (ok ? " done" : " FAILED") << "\n";
    if (!ok) break;
  }
  nlohmann::json j;
  if (all_ok && static_cast<int>(results.size()) == runs) {
    const double flown_s = duration_s > 0.0 ? std::min(duration_s, sc.target.lap_s) : sc.target.lap_s;
    j = VideographyReport(sc, scenario_path, "from swarmtrack-videography-planner (its log in each trial's directory)",
                          results, flown_s, std::cout);
  } else {
    j = nlohmann::json::object();
  }
  j["mode"] = realtime ? "launch-realtime" : "launch";
  if (realtime && j.contains("mpc_budget")) {
    j["mpc_budget"] = sc.mpc.max_wall_s > 0.0 ? std::to_string(sc.mpc.max_wall_s) + " s wall"
                                              : std::to_string(sc.mpc.max_iterations) + " iterations";
  }
  j["source"] = scenario_path;
  j["dds"] = dds;
  j["run_dir"] = run_dir;
  j["trials"] = trials;
  j["late_peer_predictions"] = late_predictions;
  j["lost_peer_predictions"] = lost_predictions;
  j["late_states"] = late_states;
  j["loss"] = loss;
  j["ok"] = all_ok && g_signal == 0 && static_cast<int>(results.size()) == runs;
  std::cout << "trials              " << results.size() << " of " << runs << " flown distributed (" << run_dir
            << "/trial-K); peer predictions late " << late_predictions << ", lost " << lost_predictions << "\n";
  if (!json_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack launch: " << written.error().message << "\n";
      return 1;
    }
  }
  if (g_signal != 0) return 130;
  return j["ok"].get<bool>() ? 0 : 1;
}

// --runs N (N > 1): N launches one after the other, run k exactly `launch --runs 1 --seed S+k` (in
// DIR/run-k, DIR the --run-dir or a fresh one in /tmp), and one report over the runs. Each run is a
// separate swarm with the scenario seed S + k: the services take no run index, so run k is
// `simulate --seed S+k --runs 1`, not `simulate --seed S`'s run k.
int LaunchRuns(int argc, char** argv, int runs, std::uint64_t seed, std::string run_dir, const std::string& json_path) {
  if (run_dir.empty()) {
    std::string pattern = "/tmp/swarmtrack-launch-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::cerr << "swarmtrack launch: cannot create a run directory in /tmp\n";
      return 1;
    }
    run_dir = pattern;
  }
  // The same command line without what differs per run.
  std::vector<std::string> base;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    bool with_value = false;
    bool joined = false;
    for (const char* o : {"--runs", "--seed", "--run-dir", "--json"}) {
      with_value = with_value || a == o;
      joined = joined || a.rfind(std::string(o) + "=", 0) == 0;
    }
    if (with_value) ++i;
    if (with_value || joined) continue;
    base.push_back(a);
  }
  sim::BatchReport total;
  total.runs = runs;
  total.seed = seed;
  std::vector<double> convergence;
  std::vector<double> steady;
  double simulated_s = 0.0;
  int worst = 0;
  for (int k = 0; k < runs && g_signal == 0; ++k) {
    const std::string dir = run_dir + "/run-" + std::to_string(k);
    std::vector<std::string> args = base;
    for (const std::string& a : {std::string("--runs"), std::string("1"), std::string("--seed"),
                                 std::to_string(seed + static_cast<std::uint64_t>(k)), std::string("--run-dir"), dir,
                                 std::string("--json"), dir + ".json"}) {
      args.push_back(a);
    }
    std::vector<char*> av;
    for (auto& a : args) av.push_back(a.data());
    std::cerr << "swarmtrack launch: run " << k + 1 << " of " << runs << " (seed "
              << seed + static_cast<std::uint64_t>(k) << ")\n";
    const int rc = RunLaunch(static_cast<int>(av.size()), av.data());
    worst = std::max(worst, rc);
    const nlohmann::json j = report::ReadJsonFile(dir + ".json");
    if (rc != 0 || !j.is_object()) {
      if (rc == 2) return 2;  // bad arguments: the same for every run
      continue;
    }
    total.scenario = j.value("scenario", "");
    total.vehicles = j.value("vehicles", 0);
    total.estimator = j.value("estimator", "");
    auto num = [](const nlohmann::json& o, const char* key) {
      return o.contains(key) && o[key].is_number() ? o[key].get<double>() : kNaN;
    };
    sim::RunMetrics m;
    m.rmse_m = num(j, "rmse_m");
    m.converged = j.value("converged_fraction", 0.0) > 0.5;
    m.convergence_time_s = num(j, "convergence_time_s");
    m.steady_state_time_s = num(j, "steady_state_time_s");
    m.simulated_s = num(j, "speed_x_realtime") * num(j, "wall_s");
    total.per_run.push_back(m);
    if (std::isfinite(num(j, "wall_s"))) total.wall_s += num(j, "wall_s");
    if (std::isfinite(m.simulated_s)) simulated_s += m.simulated_s;
    const nlohmann::json radio = j.value("radio", nlohmann::json::object());
    total.radio.delivered += radio.value("delivered", std::uint64_t{0});
    total.radio.dropped_range += radio.value("dropped_range", std::uint64_t{0});
    total.radio.dropped_loss += radio.value("dropped_loss", std::uint64_t{0});
    if (radio.contains("late")) {
      total.radio_delay = true;
      total.radio.late += radio.value("late", std::uint64_t{0});
      total.radio.late_states += radio.value("late_states", std::uint64_t{0});
    }
  }
  if (total.per_run.empty()) return worst != 0 ? worst : 1;
  double sum = 0.0;
  double sq = 0.0;
  int converged = 0;
  for (const auto& m : total.per_run) {
    sum += m.rmse_m;
    sq += m.rmse_m * m.rmse_m;
    converged += m.converged ? 1 : 0;
    if (m.converged) convergence.push_back(m.convergence_time_s);
    steady.push_back(m.steady_state_time_s);
  }
  const double n = static_cast<double>(total.per_run.size());
  total.runs = static_cast<int>(total.per_run.size());
  total.rmse_m = sum / n;
  total.rmse_std_m = std::sqrt(std::max(0.0, sq / n - total.rmse_m * total.rmse_m));
  total.converged_fraction = converged / n;
  total.convergence_time_s = sim::Median(convergence);
  total.steady_state_time_s = sim::Median(steady);
  total.speed_x_realtime = total.wall_s > 0 ? simulated_s / total.wall_s : 0.0;
  std::cout << "\n"
            << total.runs << " launches (seeds " << seed << ".." << seed + static_cast<std::uint64_t>(runs - 1)
            << "), runs in " << run_dir << "\n";
  report::PrintTable(std::cout, total);
  if (!json_path.empty()) {
    nlohmann::json j = report::ToJson(total);
    j["mode"] = "launch";
    j["run_dir"] = run_dir;
    std::string why;
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack launch: " << written.error().message << "\n";
      return 1;
    }
  }
  if (g_signal != 0) return 130;
  return worst;
}

}  // namespace

int RunLaunch(int argc, char** argv) {
  // A videography scenario (a `shots` array) has its own processes and options.
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-' && videography::IsVideographyScenarioFile(argv[i])) return LaunchVideography(argc, argv);
  }
  CLI::App app{
      "Run a scenario distributed: the world plus sensing, estimator and control processes per vehicle, "
      "talking over DDS on localhost.",
      "swarmtrack launch"};
  std::string scenario_path;
  std::string dds = "fastdds";
  bool realtime = false;
  std::vector<std::string> sets;
  std::string json_path;
  std::string run_dir;
  int domain = -1;
  double lease_s = 2.0;
  bool quiet = false;
  std::string bin_dir = SelfDir();
  int runs = 1;
  std::uint64_t seed = 0;
  app.add_option("scenario", scenario_path, "scenario file (TOML)")->required();
  app.add_option("--runs", runs, "runs, one launch each, run k with seed S + k (default 1)")
      ->check(CLI::Range(1, 100000));
  auto* seed_opt = app.add_option("--seed", seed, "scenario seed S (default: the scenario's); as `simulate --seed S`");
  app.add_option("--dds", dds, "fastdds | cyclonedds | mixed (odd vehicles Fast DDS, even Cyclone DDS)");
  app.add_flag("--realtime", realtime, "wall clock at dt instead of lockstep");
  app.add_option("--set", sets, "override a scenario field, e.g. --set vehicles=12");
  app.add_option("--json", json_path, "write the report as one JSON object to FILE");
  app.add_option("--run-dir", run_dir, "directory for logs and result files (default: a fresh one in /tmp)");
  app.add_option("--domain", domain, "DDS domain id (default: derived from the process id)")->check(CLI::Range(0, 232));
  auto* lease_opt =
      app.add_option("--lease", lease_s,
                     "seconds after which a silent process is dropped (default: 2, or 0.2 per vehicle if more)")
          ->check(CLI::Range(0.1, 60.0));
  double discovery_timeout_s = 0.0;
  app.add_option("--discovery-timeout", discovery_timeout_s,
                 "seconds every process waits for all its peers at start (default: 60, or 4 per vehicle if more)")
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--bin-dir", bin_dir, "where the swarmtrack-* service binaries are");
  app.add_flag("--quiet", quiet, "no progress bar");
  std::string prefix;
  app.add_option("--prefix", prefix, "topic prefix of this run (default: run<pid>/), e.g. for a tool joining the run");
  std::string discovery = "auto";
  app.add_option("--discovery", discovery,
                 "auto | unicast | multicast | server: how the processes find each other (auto: a Fast DDS "
                 "discovery server for Fast DDS swarms of more than 16 vehicles, else unicast)");
  std::string security_dir;
  app.add_option("--security", security_dir,
                 "DDS Security for every process: a directory made by 'swarmtrack security init' (authenticated, "
                 "access-controlled, encrypted)");
  std::string restart = "never";
  int max_restarts = 10;
  double backoff_s = 0.5;
  double max_backoff_s = 10.0;
  app.add_option("--restart", restart,
                 "never (default) | on-failure | always: restart a vehicle process that ended (the same "
                 "supervisor as `swarmtrack vehicle`; the world is never restarted)");
  app.add_option("--max-restarts", max_restarts,
                 "consecutive restarts of one process before giving up (default 10; -1 never)");
  app.add_option("--backoff", backoff_s, "first restart delay in s (default 0.5; doubles per consecutive restart)");
  app.add_option("--max-backoff", max_backoff_s, "bound of the restart delay in s (default 10)");
  ChameleonRole role;
  auto* vehicle_opt = app.add_option("--vehicle", role.vehicle, "chameleon scenarios: the vehicle id (default 0)")
                          ->check(CLI::Range(0, 0xFFFF));
  auto* peers_opt = app.add_option("--peers", role.peers,
                                   "chameleon scenarios: vehicles whose estimates to fuse (\"V\" or \"V:j+j\", "
                                   "comma-separated), on the same --domain and --prefix, e.g. \"0:0\" for a "
                                   "bearing-only swarm's target 0");
  int estimate_readers = 0;
  app.add_option("--estimate-readers", estimate_readers, kEstimateReadersHelp)
      ->check(CLI::Range(0, service::kMaxEstimateReaders));
  std::string record_path;
  app.add_option("--record", record_path,
                 "record the run as an MCAP file (every topic, plus the channels of `simulate --record`): "
                 "`swarmtrack record`, started by launch, in lockstep with the world");
  LiveViewOptions live_view;
  AddLiveViewOptions(app, &live_view, /*with_wait=*/true);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!record_path.empty() && (runs > 1 || IsChameleonScenario(scenario_path))) {
    std::cerr << "swarmtrack launch: --record takes one run of a bearing-only scenario\n";
    return 2;
  }
  // The live view is served by the recorder process (it taps every topic already): the same limits.
  if (live_view.enabled() && (runs > 1 || IsChameleonScenario(scenario_path))) {
    std::cerr << "swarmtrack launch: --foxglove takes one run of a bearing-only scenario\n";
    return 2;
  }
  if (live_view.enabled()) {
    if (const core::Status probed = ProbeLiveViewPort(&live_view); !probed.ok()) {
      std::cerr << "swarmtrack launch: " << probed.error().message << "\n";
      return 1;
    }
  }
  if ((runs > 1 || seed_opt->count() > 0) && IsChameleonScenario(scenario_path)) {
    std::cerr << "swarmtrack launch: a chameleon scenario takes no --runs or --seed (its seed is in the file)\n";
    return 2;
  }
  if (runs > 1) {
    if (seed_opt->count() == 0) {
      scenario::Scenario sc;
      auto loaded = scenario::LoadScenarioWithSets(scenario_path, sets);
      if (!loaded) {
        for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
        return 2;
      }
      sc = std::move(loaded).value();
      seed = sc.seed;
    }
    return LaunchRuns(argc, argv, runs, seed, run_dir, json_path);
  }
  // The seed reaches every process as a scenario field, as `simulate --seed S` uses it for run 0.
  if (seed_opt->count() > 0) sets.push_back("seed=" + std::to_string(seed));
  if (dds != "fastdds" && dds != "cyclonedds" && dds != "mixed") {
    std::cerr << "swarmtrack launch: --dds: expected fastdds, cyclonedds or mixed, got '" << dds << "'\n";
    return 2;
  }
  // CLI::Range lets NaN through (every comparison with it is false).
  if (!std::isfinite(lease_s)) {
    std::cerr << "swarmtrack launch: --lease: expected a number of seconds in [0.1, 60]\n";
    return 2;
  }
  if (!std::isfinite(discovery_timeout_s)) {
    std::cerr << "swarmtrack launch: --discovery-timeout: expected a number of seconds in [1, 3600]\n";
    return 2;
  }
  {
    HostOptions h;
    h.restart = restart;
    h.max_restarts = max_restarts;
    h.backoff_s = backoff_s;
    h.max_backoff_s = max_backoff_s;
    std::string why;
    supervisor::Restart when;
    if (!supervisor::ParseRestart(restart, &when)) {
      std::cerr << "swarmtrack launch: --restart: expected never, on-failure or always, got '" << restart << "'\n";
      return 2;
    }
    if (!PolicyOf(h).IsValid(&why)) {
      std::cerr << "swarmtrack launch: " << why << " (--max-restarts, --backoff, --max-backoff)\n";
      return 2;
    }
  }
  if (discovery != "auto" && discovery != "unicast" && discovery != "multicast" && discovery != "server") {
    std::cerr << "swarmtrack launch: --discovery: expected auto, unicast, multicast or server, got '" << discovery
              << "'\n";
    return 2;
  }
  if (discovery == "server" && dds != "fastdds") {
    std::cerr << "swarmtrack launch: --discovery server needs --dds fastdds (Cyclone DDS has no discovery-server "
                 "client): use unicast or multicast\n";
    return 2;
  }
  if (discovery == "multicast" && !transport::LoopbackHasMulticast()) {
    std::cerr << "swarmtrack launch: --discovery multicast: the loopback interface has no MULTICAST flag (as root: "
                 "`ip link set lo multicast on`, or run inside a network namespace whose lo has it)\n";
    return 2;
  }
  if (IsChameleonScenario(scenario_path)) {
    if (discovery != "auto" && discovery != "unicast") {
      std::cerr << "swarmtrack launch: a chameleon scenario (2 processes) uses unicast discovery\n";
      return 2;
    }
    if (!sets.empty() || realtime || dds == "mixed" || restart != "never") {
      std::cerr << "swarmtrack launch: a chameleon scenario takes no --set, --realtime, --dds mixed or --restart\n";
      return 2;
    }
    role.estimate_readers = estimate_readers;
    return LaunchChameleon(scenario_path, dds, domain, prefix, run_dir, lease_s, bin_dir, json_path, role);
  }
  if (vehicle_opt->count() > 0 || peers_opt->count() > 0) {
    std::cerr << "swarmtrack launch: --vehicle and --peers are for chameleon scenarios (this one is bearing-only: "
                 "use --set vehicles=N)\n";
    return 2;
  }
  scenario::Scenario sc;
  auto loaded = scenario::LoadScenarioWithSets(scenario_path, sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  // One source for the limit: the services' (GroundTruth carries transport::kMaxTruthVehicles), checked
  // here before any process starts.
  if (sc.vehicles > static_cast<int>(transport::kMaxTruthVehicles)) {
    std::cerr << "error: " << scenario_path << ": field 'vehicles': launch runs at most "
              << transport::kMaxTruthVehicles << " vehicles (the services' limit; swarmtrack simulate takes more) (got "
              << sc.vehicles << ")\n";
    return 2;
  }
  // Measured on 2 cores, 50 vehicles: mixed swarms took 128 s to discover (quiet host), Cyclone 81 s.
  if (discovery_timeout_s <= 0.0) discovery_timeout_s = std::max(60.0, 4.0 * sc.vehicles);
  // One lockstep step of a large swarm on a small host takes seconds (the first one most: 3n+1
  // processes, the first consensus rounds, reliable repairs at the large-swarm heartbeat of 1 s);
  // seen in CI: 30 vehicles, three estimators past a 2 s lease at step 0.
  if (lease_opt->count() == 0) lease_s = std::max(lease_s, 0.2 * sc.vehicles);
  if (const int rc =
          PrepareRun({"swarmtrack-world", "swarmtrack-sensing", "swarmtrack-estimator", "swarmtrack-control"}, bin_dir,
                     &domain, &run_dir, &prefix);
      rc != 0) {
    return rc;
  }

  if (!security_dir.empty()) {
    if (discovery == "server") {
      std::cerr << "swarmtrack launch: --security with --discovery server is not supported (use unicast or "
                   "multicast)\n";
      return 2;
    }
    if (const std::string why = CheckSwarmSecurity(security_dir, dds, sc.vehicles); !why.empty()) {
      std::cerr << "swarmtrack launch: --security: " << why << "\n";
      return 2;
    }
    if (!record_path.empty() || live_view.enabled()) {
      const transport::Vendor rv = dds == "cyclonedds" ? transport::Vendor::kCycloneDds : transport::Vendor::kFastDds;
      if (const transport::Status st =
              transport::CheckSecurityFiles(transport::SecurityFilesIn(security_dir, "recorder", rv));
          !st.ok()) {
        std::cerr << "swarmtrack launch: --security: identity recorder (" << transport::ToString(rv)
                  << "): " << st.error().message << "\n";
        return 2;
      }
    }
  }
  if (discovery == "auto") {
    discovery =
        dds == "fastdds" && sc.vehicles > kAutoServerAboveVehicles && security_dir.empty() ? "server" : "unicast";
  }
  std::string discovery_server;
  // Every process of the swarm as `swarmtrack vehicle` / `swarmtrack world` would start it on its
  // own host (host_plan.h), here all on localhost under one supervisor.
  HostOptions host;
  host.scenario_path = scenario_path;
  host.sets = sets;
  host.domain = domain;
  host.prefix = prefix;
  host.discovery = discovery;
  host.run_dir = run_dir;
  host.lease_s = lease_s;
  host.discovery_timeout_s = discovery_timeout_s;
  host.realtime = realtime;
  host.bin_dir = bin_dir;
  host.restart = restart;
  host.max_restarts = max_restarts;
  host.backoff_s = backoff_s;
  host.max_backoff_s = max_backoff_s;
  host.security_dir = security_dir;
  host.estimate_readers = estimate_readers;
  std::vector<supervisor::ChildSpec> specs;
  if (discovery == "server") {
    const std::uint16_t port = transport::FreeLoopbackUdpPort();
    if (port == 0) {
      std::cerr << "swarmtrack launch: no free UDP port on 127.0.0.1 for the discovery server\n";
      return 1;
    }
    discovery_server = "127.0.0.1:" + std::to_string(port);
    if (access((bin_dir + "/swarmtrack-discovery").c_str(), X_OK) != 0) {
      std::cerr << "swarmtrack launch: cannot start " << bin_dir << "/swarmtrack-discovery\n";
      return 1;
    }
    specs.push_back(DiscoveryProcess(host, discovery_server));
    host.discovery_server = discovery_server;
  }
  std::cerr << "swarmtrack launch: " << 3 * sc.vehicles + 1 << " processes, " << discovery << " discovery"
            << (discovery_server.empty() ? "" : " (server " + discovery_server + ")")
            << (restart == "never" ? "" : ", restart " + restart) << "\n";
  const std::string result_path = run_dir + "/result.json";
  std::filesystem::remove(result_path);
  std::filesystem::remove(run_dir + "/progress");
  const bool recorder = !record_path.empty() || live_view.enabled();
  if (recorder) {
    // The recorder first: the world waits for it (--recorder) like for any process of the swarm.
    // With --foxglove it also serves every channel live, with or without a file.
    supervisor::ChildSpec r;
    r.name = "record";
    r.argv = {bin_dir + "/swarmtrack", "record"};
    if (!record_path.empty()) r.argv.push_back(record_path);
    for (const char* a : {"--command", "launch", "--stats"}) r.argv.push_back(a);
    for (const std::string& a :
         {run_dir + "/record-stats.json", std::string("--scenario"), scenario_path, std::string("--dds"),
          std::string(dds == "cyclonedds" ? "cyclonedds" : "fastdds"), std::string("--domain"), std::to_string(domain),
          std::string("--prefix"), prefix, std::string("--discovery"), discovery}) {
      r.argv.push_back(a);
    }
    if (live_view.enabled()) {
      for (const std::string& a :
           {std::string("--foxglove"), std::to_string(live_view.port), std::string("--foxglove-address"),
            live_view.address, std::string("--foxglove-queue"), std::to_string(live_view.queue)}) {
        r.argv.push_back(a);
      }
      if (live_view.wait_s > 0.0) {
        r.argv.push_back("--foxglove-wait");
        r.argv.push_back(std::to_string(live_view.wait_s));
      }
    }
    if (!host.discovery_server.empty()) {
      r.argv.push_back("--discovery-server");
      r.argv.push_back(host.discovery_server);
    }
    if (!security_dir.empty()) {
      r.argv.push_back("--security");
      r.argv.push_back(security_dir);
    }
    for (const auto& s : sets) {
      r.argv.push_back("--set");
      r.argv.push_back(s);
    }
    r.restart.when = supervisor::Restart::kNever;  // a restarted recorder would miss what the swarm wrote meanwhile
    specs.push_back(std::move(r));
  }
  {
    HostOptions w = host;
    w.dds = dds == "cyclonedds" ? "cyclonedds" : "fastdds";
    specs.push_back(WorldProcess(w));
    specs.back().restart.when = supervisor::Restart::kNever;  // a new world would start the run over
    if (recorder) specs.back().argv.push_back("--recorder");
    if (recorder) specs.back().argv.push_back("--recorded");
  }
  for (int i = 0; i < sc.vehicles; ++i) {
    // Vehicles are numbered from 1 for "odd/even": vehicle index 0 is vehicle 1 (odd: Fast DDS).
    HostOptions v = host;
    v.dds = dds == "mixed" ? ((i % 2 == 0) ? "fastdds" : "cyclonedds") : dds;
    for (auto& c : VehicleProcesses(v, i)) {
      if (recorder) c.argv.push_back("--recorded");  // their writers wait for the recorder's readers too
      specs.push_back(std::move(c));
    }
  }
  std::ofstream sup_log(run_dir + "/supervisor.log");
  supervisor::Supervisor sup(LaunchSupervisorOptions(run_dir, &sup_log));
  std::string why;
  for (auto& c : specs) {
    std::filesystem::remove(run_dir + "/" + c.name + ".log");  // a reused run directory: this run's logs only
    if (const core::Status added = sup.Add(std::move(c)); !added.ok()) {
      std::cerr << "swarmtrack launch: " << added.error().message << "\n";
      return 1;
    }
  }
  if (const core::Status started = sup.Start(); !started.ok()) {
    std::cerr << "swarmtrack launch: " << started.error().message << "\n";
    return 1;
  }
  if (live_view.enabled()) {
    std::cerr << "swarmtrack launch: live view on ws://" << live_view.address << ":" << live_view.port
              << " (served by the recorder, log " << run_dir << "/record.log; Foxglove: Open connection > Foxglove "
              << "WebSocket)" << std::endl;
  }

  report::ProgressBar bar("launch " + sc.name, static_cast<int>(sc.steps()), !quiet);
  bool world_done = false;
  int world_status = 0;
  CrashReporter crashes(run_dir);
  // The processes' CPU per step over the run (start-up and shutdown left out), sampled about once
  // a second: a scan of /proc, too costly per poll.
  supervisor::RunCpuMeter cpu_meter(getpid());
  core::Stopwatch since_cpu_sample;
  int steps_at_cpu_sample = 0;
  // Wakes on every child event (the supervisor's SIGCHLD pipe) and on a signal; at most every
  // 100 ms for the progress display.
  while (sup.Step(std::chrono::milliseconds(100))) {
    crashes.Report(sup);
    for (const auto& c : sup.States()) {
      if (c.name == "world" && c.has_exited && !c.running && !c.restart_at) {
        world_done = true;
        world_status = c.last_status;
      }
    }
    // Ctrl-C / SIGTERM or the end of the run: every process gets SIGTERM (a clean stop), SIGKILL
    // after 5 s.
    if ((g_signal != 0 || world_done) && !sup.stopping()) sup.BeginStop();
    std::ifstream p(run_dir + "/progress");
    int done = 0;
    if (p >> done) bar.Update(done);
    // (A sample as the run ends, the other processes already gone, does not end the meter's window.)
    if (done > steps_at_cpu_sample && !world_done &&
        (steps_at_cpu_sample == 0 || since_cpu_sample.ElapsedSeconds() >= 1.0)) {
      cpu_meter.Sample(static_cast<std::uint64_t>(done));
      since_cpu_sample.Restart();
      steps_at_cpu_sample = done;
    }
  }
  crashes.Report(sup);
  bar.Finish();
  for (const auto& c : sup.States()) {
    if (c.name == "world" && c.has_exited) world_status = c.last_status;
  }
  // A crash that a restart recovered (the child ran on and ended cleanly) is a restart, not a
  // failure; a child whose last end was bad is a failure.
  int failures = 0;
  int restarts = 0;
  int crash_count = 0;
  nlohmann::json restarted = nlohmann::json::object();
  std::string restart_list;
  for (const auto& c : sup.States()) {
    failures += EndedBadly(c) ? 1 : 0;
    crash_count += c.failures;
    if (c.starts > 1) {
      restarts += c.starts - 1;
      restarted[c.name] = c.starts - 1;
      restart_list += (restart_list.empty() ? " (" : ", ") + c.name + " " + std::to_string(c.starts - 1);
    }
  }
  if (!restart_list.empty()) restart_list += ")";
  const bool interrupted = g_signal != 0;
  // 130 for Ctrl-C / SIGTERM (the shell's 128 + SIGINT), whether or not the world still wrote a result.
  const int interrupted_status = 130;
  std::ifstream in(result_path);
  nlohmann::json result;
  try {
    in >> result;
  } catch (const std::exception&) {
    std::cerr << "swarmtrack launch: " << (interrupted ? "interrupted; " : "") << "no result from the world ("
              << supervisor::DescribeStatus(world_status) << "); logs in " << run_dir << "\n"
              << LastLines(run_dir + "/world.log", 8);
    return interrupted ? interrupted_status : 1;
  }
  auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; };
  sim::BatchReport r;
  r.scenario = sc.name;
  r.runs = 1;
  r.seed = sc.seed;
  r.vehicles = sc.vehicles;
  r.estimator = estimation::ToString(sc.estimator.kind);
  r.radio_delay = sc.radio.has_delay();
  sim::RunMetrics m;
  m.rmse_m = num(result["rmse_m"]);
  m.converged = result.value("converged", false);
  m.convergence_time_s = num(result["convergence_time_s"]);
  m.steady_state_time_s = num(result["steady_state_time_s"]);
  m.simulated_s = num(result["simulated_s"]);
  r.per_run.push_back(m);
  r.rmse_m = m.rmse_m;
  r.rmse_std_m = 0.0;
  r.converged_fraction = m.converged ? 1.0 : 0.0;
  r.convergence_time_s = m.convergence_time_s;
  r.steady_state_time_s = m.steady_state_time_s;
  r.wall_s = num(result["wall_s"]);
  r.speed_x_realtime = r.wall_s > 0 ? m.simulated_s / r.wall_s : 0.0;
  nlohmann::json links = nlohmann::json::array();
  // Real time: the readers hold packets on the wall clock and nothing is "late for its round" by
  // schedule (the lockstep hop schedule's `late`); a round closes at its deadline instead, with
  // whatever arrived. Those rounds are the real-time figure of a delay.
  std::uint64_t round_timeouts = 0;
  std::uint64_t estimator_steps = 0;
  for (int i = 0; i < sc.vehicles; ++i) {
    std::ifstream cf(run_dir + "/counters-v" + std::to_string(i) + ".json");
    nlohmann::json c;
    try {
      cf >> c;
    } catch (const std::exception&) {
      continue;
    }
    round_timeouts += c.value("round_timeouts", std::uint64_t{0});
    estimator_steps += c.value("steps", std::uint64_t{0});
    for (auto& [sender, k] : c["consensus"].items()) {
      r.radio.delivered += k.value("accepted", std::uint64_t{0});
      r.radio.dropped_range += k.value("dropped_range", std::uint64_t{0});
      r.radio.dropped_loss += k.value("dropped_loss", std::uint64_t{0});
      r.radio.late += k.value("late", std::uint64_t{0});
      nlohmann::json l = k;
      l["sender"] = std::stoul(sender);
      l["receiver"] = i;
      l["topic"] = "consensus";
      links.push_back(l);
    }
    for (auto& [sender, k] : c["vehicle_state"].items()) {
      r.radio.late_states += k.value("late", std::uint64_t{0});
      nlohmann::json l = k;
      l["sender"] = std::stoul(sender);
      l["receiver"] = i;
      l["topic"] = "vehicle_state";
      links.push_back(l);
    }
  }
  const auto steps_done = result.value("steps", std::uint64_t{0});
  const auto total_steps = result.value("total_steps", std::uint64_t{0});
  const bool early_stop = steps_done < total_steps;
  std::uint64_t late_total = 0;
  std::string late_list;
  if (result["late_steps"].is_object()) {
    for (const auto& [who, n] : result["late_steps"].items()) {
      const auto count = n.is_number_unsigned() ? n.get<std::uint64_t>() : std::uint64_t{0};
      late_total += count;
      if (count > 0) late_list += (late_list.empty() ? " (" : ", ") + who + " " + std::to_string(count);
    }
    if (!late_list.empty()) late_list += ")";
  }
  // With --restart, a process the world dropped that came back later (restarted, it rejoined) is
  // recovered; without, every drop makes the run incomplete.
  std::size_t unrecovered_drops = 0;
  for (const auto& d : result["dropped"]) {
    bool back = false;
    for (const auto& b : result["rejoined"]) {
      back = back || (b.value("process", "") == d.value("process", "?") &&
                      b.value("step", std::uint64_t{0}) >= d.value("step", std::uint64_t{0}));
    }
    if (!(back && restart != "never")) ++unrecovered_drops;
  }
  // The lockstep schedule's late counts are 0 by construction in real time: not shown there.
  if (realtime) r.radio_delay = false;
  report::PrintTable(std::cout, r);
  if (realtime) {
    std::cout << "rounds timed out    " << round_timeouts
              << " (consensus rounds closed at their deadline without every "
              << "expected packet, over " << estimator_steps << " estimator steps)\n";
  }
  std::cout << "dds                 " << dds << (realtime ? " (real time)" : " (lockstep)") << ", " << discovery
            << " discovery\n"
            << "steps               " << steps_done << " of " << total_steps << (early_stop ? " (stopped early)" : "")
            << "\n"
            << "interrupted         " << (interrupted ? "yes" : "no") << "\n"
            << "process failures    " << failures << "\n"
            << "restarts            " << restarts << restart_list << (restart == "never" ? " (--restart never)" : "")
            << "\n"
            << "dropped processes   " << result["dropped"].size()
            << (result["rejoined"].empty() ? "" : ", rejoined " + std::to_string(result["rejoined"].size())) << "\n";
  if (realtime) std::cout << "late steps          " << late_total << late_list << "\n";
  const supervisor::RunCpuWindow cpu = cpu_meter.Window();
  if (cpu.valid()) {
    std::cout << "cpu                 " << std::fixed << std::setprecision(1) << cpu.cpu_ms_per_step()
              << " ms per step (all processes), host " << std::setprecision(0) << 100.0 * cpu.host_busy_fraction
              << " % busy on " << cpu.cores << " cores";
    // Lockstep: how fast this CPU per step lets the run go (real time is paced at 1x anyway).
    if (!realtime) {
      std::cout << ": at most " << std::setprecision(2) << cpu.cpu_bound_speed_max(sc.dt_s)
                << "x real time with this CPU per step";
    }
    std::cout << "\n" << std::defaultfloat << std::setprecision(6);
  }
  std::cout << "run directory       " << run_dir << " (exact command lines in commands.sh)\n";
  // Delay columns only when the run emulated a delay (every link then has `delayed` > 0).
  bool delayed = false;
  for (const auto& l : links) delayed = delayed || l.value("delayed", std::uint64_t{0}) > 0;
  std::cout << "radio links (consensus, receiver <- sender: accepted / range / loss / rejected"
            << (delayed ? " / delayed, mean and max delay [ms]" : "") << ")\n";
  for (const auto& l : links) {
    if (l["topic"] != "consensus") continue;
    std::cout << "  " << l["receiver"] << " <- " << l["sender"] << ": " << l["accepted"] << " / " << l["dropped_range"]
              << " / " << l["dropped_loss"] << " / " << l["rejected"];
    if (delayed) {
      std::cout << " / " << l.value("delayed", std::uint64_t{0}) << ", " << 1e3 * l.value("delay_mean_s", 0.0) << ", "
                << 1e3 * l.value("delay_max_s", 0.0);
    }
    std::cout << "\n";
  }
  if (!json_path.empty()) {
    nlohmann::json j = report::ToJson(r);
    j["source"] = scenario_path;
    j["mode"] = realtime ? "launch-realtime" : "launch";
    j["dds"] = dds;
    j["discovery"] = discovery;
    j["run_dir"] = run_dir;
    j["links"] = links;
    j["dropped"] = result["dropped"];
    j["rejoined"] = result["rejoined"];
    j["process_failures"] = failures;
    j["crashes"] = crash_count;
    j["restart"] = restart;
    j["restarts"] = restarts;
    j["restarted"] = restarted;
    j["steps"] = result["steps"];
    j["total_steps"] = result["total_steps"];
    j["interrupted"] = interrupted;
    j["late_steps"] = result["late_steps"];
    if (realtime) j["round_timeouts"] = round_timeouts;
    j["commands"] = run_dir + "/commands.sh";
    if (cpu.valid()) {
      j["cpu"] = {{"window_steps", cpu.steps},
                  {"window_wall_s", cpu.wall_s},
                  {"processes_cpu_s", cpu.processes_cpu_s},
                  {"cpu_ms_per_step", cpu.cpu_ms_per_step()},
                  {"host_busy_fraction", cpu.host_busy_fraction},
                  {"cores", cpu.cores},
                  {"cpu_bound_speed_max", cpu.cpu_bound_speed_max(sc.dt_s)}};
    }
    if (const core::Status written = report::WriteJsonFile(json_path, j); !written.ok()) {
      std::cerr << "swarmtrack launch: " << written.error().message << "\n";
      return 1;
    }
  }
  const bool world_ok = WIFEXITED(world_status) && WEXITSTATUS(world_status) == 0;
  if (interrupted) return interrupted_status;
  // Anything short of a whole run with every process to the end is a failure an operator (or a
  // script) must see in the exit status, not only in the table.
  const bool ok = world_ok && failures == 0 && unrecovered_drops == 0 && !early_stop;
  if (!ok) {
    std::cerr << "swarmtrack launch: run incomplete:"
              << (world_ok ? "" : " world " + supervisor::DescribeStatus(world_status) + ";")
              << (failures > 0 ? " " + std::to_string(failures) + " process(es) died;" : "")
              << (unrecovered_drops == 0 ? "" : " " + std::to_string(unrecovered_drops) + " dropped;")
              << (early_stop ? " stopped after " + std::to_string(steps_done) + " of " + std::to_string(total_steps) +
                                   " steps;"
                             : "")
              << " logs in " << run_dir << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace swarmtrack::cli
