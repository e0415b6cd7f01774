// swarmtrack netlab SCENARIO [--dds ...] [--loss P] [--burst LEN:P] [--fault STEP:ACTION]... [--late I:S]
// A swarm on one machine with every host in its own network namespace: the world and each vehicle
// (`swarmtrack world` / `swarmtrack vehicle`, the command lines of host_plan.h, the same that
// `swarmtrack compose` gives its services) joined by veth pairs to a bridge in a namespace of its
// own. DDS runs on real UDP between them (Fast DDS without SHM; the namespaces have only lo and
// eth0), and faults are applied by the kernel: nftables rules on each vehicle's input hook (lo
// exempt) drop packets from the other vehicles at random (`numgen random`) or in bursts (`numgen
// inc`), and a drop set (cut, partition, one-way links); processes are killed, stopped and restarted
// through the vehicles' supervisors. Every fault is proven applied by its rule's counter.
//
// Addresses exist only inside the namespaces it creates (10.99.0.0/24, no default route, no link
// to the host), so nothing it runs can send outside them; the namespaces are removed at the end,
// on failure and on SIGINT/SIGTERM. Needs root (CAP_NET_ADMIN): without it, exit status 77.
//
// The links between the world and the vehicles carry the simulation itself (ground truth, clock,
// setpoints: the simulator's wiring, not radio) and get no faults; vehicle <-> vehicle links are the
// radio.

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "commands.h"
#include "host_plan.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::cli {
namespace {

using nlohmann::json;

constexpr int kSkipExit = 77;  // ctest SKIP_RETURN_CODE: not root / no CAP_NET_ADMIN

std::string ShellQuote(const std::vector<std::string>& a) { return supervisor::ShellQuote(a); }

/// Runs argv (no shell), feeding `input` on stdin; returns the exit status (-1 if it did not run).
int Exec(const std::vector<std::string>& argv, const std::string& input = "", std::string* out = nullptr) {
  int in_pipe[2], out_pipe[2];
  if (pipe2(in_pipe, O_CLOEXEC) != 0) return -1;
  if (pipe2(out_pipe, O_CLOEXEC) != 0) {
    close(in_pipe[0]);
    close(in_pipe[1]);
    return -1;
  }
  std::vector<std::string> store = argv;
  std::vector<char*> a;
  for (auto& s : store) a.push_back(s.data());
  a.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    dup2(in_pipe[0], STDIN_FILENO);
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(out_pipe[1], STDERR_FILENO);
    execvp(a[0], a.data());
    _exit(127);
  }
  close(in_pipe[0]);
  close(out_pipe[1]);
  if (!input.empty()) {
    const ssize_t n = write(in_pipe[1], input.data(), input.size());
    (void)n;
  }
  close(in_pipe[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(out_pipe[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(out_pipe[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (out != nullptr) *out = text;
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc != 0 && out == nullptr) std::cerr << "swarmtrack netlab: " << ShellQuote(argv) << ": " << text;
  return rc;
}

/// The namespaces of one lab; removes them when destroyed (also after a failure part-way).
class Lab {
 public:
  explicit Lab(std::string prefix) : prefix_(std::move(prefix)) {}
  ~Lab() { Remove(); }
  Lab(const Lab&) = delete;
  Lab& operator=(const Lab&) = delete;
  std::string Name(const std::string& host) const { return prefix_ + "-" + host; }
  bool Add(const std::string& host) {
    const std::string ns = Name(host);
    Exec({"ip", "netns", "del", ns}, "", &scratch_);  // a leftover of a killed run with this prefix
    if (Exec({"ip", "netns", "add", ns}) != 0) return false;
    made_.push_back(ns);
    return Exec({"ip", "-n", ns, "link", "set", "lo", "up"}) == 0;
  }
  void Remove() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) Exec({"ip", "netns", "del", *it});
    made_.clear();
  }

 private:
  std::string prefix_;
  std::vector<std::string> made_;
  std::string scratch_;
};

std::string HostAddress(int index) {  // index -1: the world
  return "10.99.0." + std::to_string(11 + index);
}

/// The nftables table of a vehicle host: `radio` = the other vehicles' addresses, `blocked` = the
/// addresses this host does not hear now. Rules carry comments, so counters are found by name.
std::string NftTable(const std::vector<std::string>& radio, double loss, const std::map<std::string, double>& link_loss,
                     int burst_len, double burst_p) {
  std::ostringstream t;
  t << "table inet netlab {\n  set radio { type ipv4_addr; ";
  if (!radio.empty()) {
    t << "elements = { ";
    for (std::size_t i = 0; i < radio.size(); ++i) t << (i ? ", " : "") << radio[i];
    t << " }; ";
  }
  t << "}\n  set blocked { type ipv4_addr; }\n"
    // Senders beyond C_r of this host at the current step (--radio-range network: the range controller).
    << "  set range_out { type ipv4_addr; }\n"
    << "  chain input {\n    type filter hook input priority 0; policy accept;\n"
    // lo exempt: the processes of one host talk over it (Cyclone's shutdown blocks if it drops).
    << "    iif \"lo\" accept\n"
    << "    ip saddr @radio counter comment \"radio_in\"\n"
    << "    ip saddr @blocked counter drop comment \"blocked\"\n"
    << "    ip saddr @range_out counter drop comment \"range\"\n";
  for (const auto& [from, p] : link_loss) {
    t << "    ip saddr " << from << " numgen random mod 1000 < " << std::lround(p * 1000)
      << " counter drop comment \"loss_link_" << from << "\"\n";
  }
  if (loss > 0.0) {
    t << "    ip saddr @radio numgen random mod 1000 < " << std::lround(loss * 1000)
      << " counter drop comment \"loss\"\n";
  }
  if (burst_len > 0 && burst_p > 0.0) {
    // Counter-based: of every round(len / p) radio packets, the first len are dropped: bursts of
    // exactly len consecutive packets, fraction p overall.
    const long period = std::max<long>(burst_len + 1, std::lround(burst_len / burst_p));
    t << "    ip saddr @radio numgen inc mod " << period << " < " << burst_len << " counter drop comment \"burst\"\n";
  }
  t << "  }\n}\n";
  return t.str();
}

/// Counters {comment: packets} of the netlab table in namespace `ns`.
std::map<std::string, std::uint64_t> NftCounters(const std::string& ns) {
  std::string out;
  std::map<std::string, std::uint64_t> c;
  if (Exec({"ip", "netns", "exec", ns, "nft", "-j", "list", "table", "inet", "netlab"}, "", &out) != 0) return c;
  const json j = json::parse(out, nullptr, false);
  if (!j.is_object() || !j.contains("nftables")) return c;
  for (const auto& item : j["nftables"]) {
    if (!item.contains("rule")) continue;
    const auto& r = item["rule"];
    if (!r.contains("comment")) continue;
    for (const auto& e : r["expr"]) {
      if (e.contains("counter")) c[r["comment"].get<std::string>()] = e["counter"].value("packets", std::uint64_t{0});
    }
  }
  return c;
}

/// --radio-range network: the radio range in the network. The world (--radio-control) sends each
/// step's vehicle positions over a Unix socket before it publishes anything of the step; this
/// controller puts, in every vehicle host, the senders beyond C_r of it (transport::RadioRange::
/// Within on those positions, the test the readers use in app mode) into the host's `range_out` set
/// (one nft transaction per host whose set changed), and only then acknowledges the step. So every
/// packet of step k crosses the kernel under step k's reachability; the `range` rule's counters
/// prove the drops.
class RangeController {
 public:
  RangeController(int n, double range_m, std::function<std::string(int)> ns_of, bool dry_run)
      : n_(n), range_m_(range_m), ns_of_(std::move(ns_of)), dry_run_(dry_run), out_(static_cast<std::size_t>(n)) {}
  ~RangeController() { Stop(); }
  RangeController(const RangeController&) = delete;
  RangeController& operator=(const RangeController&) = delete;

  bool Listen(const std::string& path, std::string* why) {
    sockaddr_un a{};
    if (path.size() >= sizeof a.sun_path) return (*why = "radio control socket path too long: " + path, false);
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    unlink(path.c_str());
    listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0 || bind(listen_fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 ||  // NOLINT
        listen(listen_fd_, 1) != 0) {
      return (*why = "radio control socket " + path + ": " + std::strerror(errno), false);
    }
    path_ = path;
    thread_ = std::thread([this] { Loop(); });
    return true;
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (listen_fd_ >= 0) close(listen_fd_);
    listen_fd_ = -1;
    if (!path_.empty()) unlink(path_.c_str());
    path_.clear();
  }
  json Report() const {
    std::lock_guard lock(mu_);
    return {{"steps_applied", steps_},
            {"rule_updates", updates_},
            {"update_errors", errors_},
            {"protocol_errors", protocol_errors_},
            {"out_of_range_link_steps", link_steps_out_},
            {"in_range_link_steps", link_steps_in_},
            {"max_apply_ms", max_apply_ms_},
            {"dry_run", dry_run_},
            {"transitions", transitions_}};
  }

 private:
  void Loop() {
    int fd = -1;
    while (!stop_ && fd < 0) {
      pollfd pf{listen_fd_, POLLIN, 0};
      if (poll(&pf, 1, 100) > 0) fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    }
    std::string in;
    char buf[8192];
    while (!stop_ && fd >= 0) {
      pollfd pf{fd, POLLIN, 0};
      if (poll(&pf, 1, 100) <= 0) continue;
      const ssize_t r = recv(fd, buf, sizeof buf, 0);
      if (r <= 0) break;  // the world ended
      in.append(buf, static_cast<std::size_t>(r));
      for (auto nl = in.find('\n'); nl != std::string::npos; nl = in.find('\n')) {
        const std::string line = in.substr(0, nl);
        in.erase(0, nl + 1);
        std::string reply = Handle(line) + "\n";
        (void)send(fd, reply.data(), reply.size(), MSG_NOSIGNAL);
      }
    }
    if (fd >= 0) close(fd);
  }
  /// One step: "step K N x y z ..." -> "ok K" once the rules are in place, else "error: ...".
  std::string Handle(const std::string& line) {
    std::istringstream ss(line);
    std::string word;
    std::uint64_t k = 0;
    int count = 0;
    if (!(ss >> word >> k >> count) || word != "step" || count != n_) {
      std::lock_guard lock(mu_);
      ++protocol_errors_;
      return "error: expected 'step K " + std::to_string(n_) + " x y z ...'";
    }
    std::vector<Vec3> p(static_cast<std::size_t>(n_));
    for (auto& v : p) {
      if (!(ss >> v.x() >> v.y() >> v.z())) {
        std::lock_guard lock(mu_);
        ++protocol_errors_;
        return "error: step " + std::to_string(k) + ": expected " + std::to_string(n_) + " positions";
      }
    }
    const auto t0 = CliClock().Now();
    int errors = 0, updates = 0;
    std::uint64_t in_steps = 0, out_steps = 0;
    json changes = json::array();
    for (int i = 0; i < n_; ++i) {
      std::set<int> out;
      for (int j = 0; j < n_; ++j) {
        if (j == i) continue;
        if (transport::RadioRange::Within(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(j)], range_m_)) {
          ++in_steps;
        } else {
          out.insert(j);
          ++out_steps;
        }
      }
      auto& cur = out_[static_cast<std::size_t>(i)];
      if (out == cur && steps_ > 0) continue;
      for (int j = 0; j < n_; ++j) {
        if (out.count(j) != cur.count(j)) changes.push_back({k, i, j, out.count(j) ? "out" : "in"});
      }
      std::string batch = "flush set inet netlab range_out\n";
      if (!out.empty()) {
        batch += "add element inet netlab range_out { ";
        bool first = true;
        for (int j : out) batch += (first ? "" : ", ") + HostAddress(j), first = false;
        batch += " }\n";
      }
      // One transaction per host: the set never passes through a state between the two steps'.
      if (!dry_run_ && Exec({"ip", "netns", "exec", ns_of_(i), "nft", "-f", "-"}, batch) != 0) ++errors;
      cur = std::move(out);
      ++updates;
    }
    const double ms = std::chrono::duration<double, std::milli>(CliClock().Now() - t0).count();
    std::lock_guard lock(mu_);
    ++steps_;
    updates_ += static_cast<std::uint64_t>(updates);
    errors_ += static_cast<std::uint64_t>(errors);
    link_steps_in_ += in_steps;
    link_steps_out_ += out_steps;
    max_apply_ms_ = std::max(max_apply_ms_, ms);
    for (auto& c : changes) {
      if (transitions_.size() < 2000) transitions_.push_back(std::move(c));
    }
    if (errors > 0) return "error: step " + std::to_string(k) + ": nft failed on " + std::to_string(errors) + " hosts";
    return "ok " + std::to_string(k);
  }

  int n_;
  double range_m_;
  std::function<std::string(int)> ns_of_;
  bool dry_run_;
  std::vector<std::set<int>> out_;  ///< per host: the senders now in its range_out set
  int listen_fd_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mu_;
  std::uint64_t steps_ = 0, updates_ = 0, errors_ = 0, protocol_errors_ = 0;
  std::uint64_t link_steps_in_ = 0, link_steps_out_ = 0;
  double max_apply_ms_ = 0.0;
  json transitions_ = json::array();  ///< [step, hearer, sender, "out"|"in"], the first 2000
};

struct Fault {
  std::uint64_t step = 0;
  std::string text;  ///< as given
  std::string action;
  int a = -1, b = -1;
  std::string kind;
  double seconds = 0.0;
  bool done = false;
};

bool ParseFault(const std::string& s, int n, Fault* f, std::string* why) {
  std::vector<std::string> p;
  for (std::stringstream ss(s); std::getline(ss, f->text, ':');) p.push_back(f->text);
  f->text = s;
  auto vehicle = [&](const std::string& v, int* out) {
    char* end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || x < 0 || x >= n)
      return (*why = "'" + v + "' is not a vehicle (0.." + std::to_string(n - 1) + ")", false);
    *out = static_cast<int>(x);
    return true;
  };
  if (p.size() < 2) return (*why = "expected STEP:ACTION", false);
  char* end = nullptr;
  f->step = std::strtoull(p[0].c_str(), &end, 10);
  if (p[0].empty() || *end != '\0') return (*why = "step '" + p[0] + "' is not a number", false);
  f->action = p[1];
  const auto pair = [&](const std::string& v) {
    const auto dash = v.find('-');
    if (dash == std::string::npos) return (*why = "expected I-J, got '" + v + "'", false);
    if (!vehicle(v.substr(0, dash), &f->a) || !vehicle(v.substr(dash + 1), &f->b)) return false;
    if (f->a == f->b) return (*why = "a link needs two vehicles", false);
    return true;
  };
  const auto kind = [&](const std::string& k) {
    if (k != "sensing" && k != "estimator" && k != "control")
      return (*why = "process '" + k + "': expected sensing, estimator or control", false);
    f->kind = k;
    return true;
  };
  if (f->action == "cut" || f->action == "heal" || f->action == "oneway")
    return p.size() == 3 ? pair(p[2]) : (*why = f->action + ":I-J", false);
  if (f->action == "partition" || f->action == "heal-all")
    return p.size() == 2 || (*why = f->action + " takes no argument", false);
  if (f->action == "restart") return p.size() == 3 ? vehicle(p[2], &f->a) : (*why = "restart:I", false);
  if (f->action == "kill") return p.size() == 4 ? vehicle(p[2], &f->a) && kind(p[3]) : (*why = "kill:I:PROCESS", false);
  if (f->action == "stop") {
    if (p.size() != 5 || !vehicle(p[2], &f->a) || !kind(p[3]))
      return why->empty() ? (*why = "stop:I:PROCESS:SECONDS", false) : false;
    f->seconds = std::strtod(p[4].c_str(), &end);
    if (*end != '\0' || !(f->seconds > 0.0 && f->seconds <= 600.0))
      return (*why = "stop seconds: expected (0, 600]", false);
    return true;
  }
  return (*why = "unknown action '" + f->action + "' (cut, heal, oneway, partition, heal-all, kill, stop, restart)",
          false);
}

/// pid of process `name` in a vehicle host's supervisor.json, or -1.
pid_t SupervisedPid(const std::string& run_dir, const std::string& name) {
  std::ifstream in(run_dir + "/supervisor.json");
  const json j = json::parse(in, nullptr, false);
  if (!j.is_object()) return -1;
  for (const auto& c : j["children"]) {
    if (c.value("name", "") == name && c.value("running", false)) return c.value("pid", -1);
  }
  return -1;
}
/// Resident memory of every process in the lab's namespaces, sampled from /proc at the world's
/// progress steps: the memory of each process over the run (a leak shows as growth after warm-up).
class MemorySampler {
 public:
  /// `hosts`: (host name, namespace name); `baseline_step`: the step after which growth is counted.
  MemorySampler(const std::vector<std::pair<std::string, std::string>>& hosts, std::uint64_t baseline_step)
      : baseline_step_(baseline_step) {
    for (const auto& [host, ns] : hosts) {
      struct stat st {};
      if (stat(("/run/netns/" + ns).c_str(), &st) == 0) host_of_inode_[st.st_ino] = host;
    }
  }
  /// One sample of every process whose network namespace is one of the lab's (step: the world's).
  void Sample(std::uint64_t step) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
      const std::string pid = e.path().filename().string();
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      struct stat st {};
      if (stat((e.path() / "ns/net").c_str(), &st) != 0) continue;
      const auto host = host_of_inode_.find(st.st_ino);
      if (host == host_of_inode_.end()) continue;
      std::ifstream status(e.path() / "status");
      std::string line, name;
      std::uint64_t rss_kb = 0, hwm_kb = 0;
      while (std::getline(status, line)) {
        if (line.rfind("Name:", 0) == 0) name = Trim(line.substr(5));
        if (line.rfind("VmRSS:", 0) == 0) rss_kb = std::strtoull(line.c_str() + 6, nullptr, 10);
        if (line.rfind("VmHWM:", 0) == 0) hwm_kb = std::strtoull(line.c_str() + 6, nullptr, 10);
      }
      if (rss_kb == 0) continue;  // a kernel thread or a process that just ended
      auto& p = procs_[std::stoi(pid)];
      if (p.samples == 0) {
        p.host = host->second;
        p.name = name;
        p.first_step = step;
        p.first_kb = rss_kb;
      }
      ++p.samples;
      p.last_step = step;
      p.last_kb = rss_kb;
      p.hwm_kb = std::max(p.hwm_kb, hwm_kb);
      // One sample per baseline interval (a simulated minute): the shape of any growth.
      if (baseline_step_ > 0 && step >= baseline_step_ * p.series_kb.size()) p.series_kb.push_back(rss_kb);
      if (step >= baseline_step_) {
        if (!p.baseline_kb) p.baseline_kb = rss_kb;
        p.max_after_kb = std::max(p.max_after_kb, rss_kb);
      }
    }
  }
  /// Per process: first/baseline/last/peak RSS (kB), one per baseline interval (series_kb); growth
  /// = peak after the baseline - baseline.
  /// `growth_max_kb` over the processes that lived from before the baseline to `end_step`.
  json Report(std::uint64_t end_step) const {
    json procs = json::array();
    std::int64_t growth_max = 0;
    std::string worst;
    for (const auto& [pid, p] : procs_) {
      json j{{"pid", pid},
             {"host", p.host},
             {"name", p.name},
             {"samples", p.samples},
             {"first_step", p.first_step},
             {"last_step", p.last_step},
             {"first_kb", p.first_kb},
             {"last_kb", p.last_kb},
             {"hwm_kb", p.hwm_kb},
             {"series_kb", p.series_kb}};
      const bool whole = p.baseline_kb && p.first_step < baseline_step_ && p.last_step + 20 >= end_step;
      if (p.baseline_kb) {
        const auto growth = static_cast<std::int64_t>(p.max_after_kb) - static_cast<std::int64_t>(*p.baseline_kb);
        j["baseline_kb"] = *p.baseline_kb;
        j["growth_kb"] = growth;
        if (whole && growth >= growth_max) {
          growth_max = growth;
          worst = p.host + "/" + p.name + " (pid " + std::to_string(pid) + ")";
        }
      }
      j["whole_run"] = whole;
      procs.push_back(j);
    }
    return {{"baseline_step", baseline_step_},
            {"end_step", end_step},
            {"processes", procs},
            {"growth_max_kb", growth_max},
            {"growth_max_process", worst}};
  }

 private:
  static std::string Trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    return b == std::string::npos ? "" : s.substr(b, s.find_last_not_of(" \t") - b + 1);
  }
  struct Proc {
    std::string host, name;
    std::uint64_t first_step = 0, last_step = 0, samples = 0;
    std::uint64_t first_kb = 0, last_kb = 0, hwm_kb = 0, max_after_kb = 0;
    std::optional<std::uint64_t> baseline_kb;
    std::vector<std::uint64_t> series_kb;  ///< RSS at steps 0, baseline, 2 x baseline, ...
  };
  std::uint64_t baseline_step_;
  std::map<ino_t, std::string> host_of_inode_;
  std::map<int, Proc> procs_;
};

int SupervisedStarts(const std::string& run_dir, const std::string& name) {
  std::ifstream in(run_dir + "/supervisor.json");
  const json j = json::parse(in, nullptr, false);
  if (!j.is_object()) return 0;
  for (const auto& c : j["children"]) {
    if (c.value("name", "") == name) return c.value("starts", 0);
  }
  return 0;
}

/// Per step of estimates.csv: the largest distance of a valid estimate from the mean of the valid
/// ones (disagreement, m); NaN where fewer than two are valid.
std::vector<double> Spread(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);
  std::map<std::uint64_t, std::vector<std::pair<double, double>>> by_step;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c[5];
    for (auto& x : c) std::getline(ss, x, ',');
    if (c[2] != "1") continue;
    by_step[std::stoull(c[0])].push_back({std::strtod(c[3].c_str(), nullptr), std::strtod(c[4].c_str(), nullptr)});
  }
  std::vector<double> out;
  for (const auto& [k, v] : by_step) {
    if (out.size() < k) out.resize(k, std::nan(""));
    if (v.size() < 2) {
      out.push_back(std::nan(""));
      continue;
    }
    double mx = 0, my = 0;
    for (const auto& [x, y] : v) mx += x, my += y;
    mx /= static_cast<double>(v.size());
    my /= static_cast<double>(v.size());
    double d = 0;
    for (const auto& [x, y] : v) d = std::max(d, std::hypot(x - mx, y - my));
    out.push_back(d);
  }
  return out;
}

}  // namespace

int RunNetlab(int argc, char** argv) {
  CLI::App app{
      "Run a swarm with the world and every vehicle in its own network namespace (DDS on real UDP over a "
      "bridge) and inject network and process faults with the kernel (nftables) and the supervisors. "
      "Needs root; prints a report, --json writes it.",
      "swarmtrack netlab"};
  HostOptions o;
  AddHostOptions(&app, &o);
  std::string ns_prefix = "stlab" + std::to_string(getpid() % 100000);
  std::string json_path;
  double loss = 0.0;
  std::vector<std::string> host_loss, link_loss, faults_text, late_text;
  std::string burst;
  app.add_option("--ns-prefix", ns_prefix,
                 "prefix of the namespaces it creates (default stlab<pid>); at most 12 chars");
  app.add_option("--json", json_path, "write the report as JSON to FILE");
  app.add_option("--loss", loss, "random loss on every vehicle <- vehicle link, probability [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--loss-host", host_loss, "I:P random loss of everything vehicle I hears from the other vehicles");
  app.add_option("--loss-link", link_loss, "I:J:P random loss of what vehicle I hears from vehicle J");
  app.add_option("--burst", burst,
                 "LEN:P burst loss on every vehicle <- vehicle link: bursts of LEN packets, fraction P");
  app.add_option("--fault", faults_text,
                 "STEP:ACTION at lockstep step STEP (resolution 20 steps): cut:I-J, heal:I-J, oneway:I-J (I hears J, "
                 "J no longer hears I), partition (vehicles in halves), heal-all, kill:I:PROCESS (SIGKILL; "
                 "sensing|estimator|control), stop:I:PROCESS:S (SIGSTOP for S s, then SIGCONT), restart:I (the whole "
                 "vehicle host: SIGTERM, then started again)");
  app.add_option("--late", late_text, "I:S start vehicle I's host S seconds after the others");
  bool range_dry_run = false;
  app.add_flag("--range-dry-run", range_dry_run,
               "with --radio-range network: the range controller acknowledges every step but installs no rule (a "
               "negative control: out-of-range packets then get through and the receivers count them)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool mixed = o.dds == "mixed";
  if (mixed) o.dds = "fastdds";
  if (ns_prefix.empty() || ns_prefix.size() > 12 ||
      ns_prefix.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
          std::string::npos) {
    std::cerr << "swarmtrack netlab: --ns-prefix: 1-12 of [A-Za-z0-9_]\n";
    return 2;
  }
  if (!o.peers.empty() || !o.discovery_server.empty()) {
    std::cerr << "swarmtrack netlab: --peers and --discovery-server are set by netlab itself\n";
    return 2;
  }
  scenario::Scenario sc;
  auto loaded = scenario::LoadScenarioWithSets(o.scenario_path, o.sets);
  if (!loaded) {
    for (const auto& e : loaded.error().Lines()) std::cerr << "error: " << e << "\n";
    return 2;
  }
  sc = std::move(loaded).value();
  const int n = sc.vehicles;
  if (n < 1 || n > 200) {
    std::cerr << "swarmtrack netlab: 1..200 vehicles\n";
    return 2;
  }
  std::string why;
  std::vector<Fault> faults;
  for (const auto& t : faults_text) {
    Fault f;
    if (!ParseFault(t, n, &f, &why)) {
      std::cerr << "swarmtrack netlab: --fault " << t << ": " << why << "\n";
      return 2;
    }
    faults.push_back(f);
  }
  std::sort(faults.begin(), faults.end(), [](const Fault& x, const Fault& y) { return x.step < y.step; });
  std::map<int, double> host_p;
  std::map<int, std::map<std::string, double>> link_p;
  auto prob = [&](const std::string& v, double* p) {
    char* end = nullptr;
    *p = std::strtod(v.c_str(), &end);
    return !v.empty() && *end == '\0' && *p >= 0.0 && *p <= 1.0;
  };
  auto index = [&](const std::string& v, int* i) {
    char* end = nullptr;
    *i = static_cast<int>(std::strtol(v.c_str(), &end, 10));
    return !v.empty() && *end == '\0' && *i >= 0 && *i < n;
  };
  for (const auto& t : host_loss) {
    const auto c = t.find(':');
    int i = 0;
    double p = 0;
    if (c == std::string::npos || !index(t.substr(0, c), &i) || !prob(t.substr(c + 1), &p)) {
      std::cerr << "swarmtrack netlab: --loss-host " << t << ": expected I:P (vehicle, probability)\n";
      return 2;
    }
    host_p[i] = p;
  }
  for (const auto& t : link_loss) {
    std::vector<std::string> p3;
    std::string x;
    for (std::stringstream ss(t); std::getline(ss, x, ':');) p3.push_back(x);
    int i = 0, j = 0;
    double p = 0;
    if (p3.size() != 3 || !index(p3[0], &i) || !index(p3[1], &j) || i == j || !prob(p3[2], &p)) {
      std::cerr << "swarmtrack netlab: --loss-link " << t << ": expected I:J:P (receiver, sender, probability)\n";
      return 2;
    }
    link_p[i][HostAddress(j)] = p;
  }
  int burst_len = 0;
  double burst_p = 0.0;
  if (!burst.empty()) {
    const auto c = burst.find(':');
    char* end = nullptr;
    burst_len = c == std::string::npos ? 0 : static_cast<int>(std::strtol(burst.substr(0, c).c_str(), &end, 10));
    if (burst_len < 1 || burst_len > 10000 || *end != '\0' || !prob(burst.substr(c + 1), &burst_p) || burst_p >= 1.0) {
      std::cerr << "swarmtrack netlab: --burst " << burst << ": expected LEN:P (packets 1..10000, fraction [0, 1))\n";
      return 2;
    }
  }
  std::map<int, double> late;
  for (const auto& t : late_text) {
    const auto c = t.find(':');
    int i = 0;
    char* end = nullptr;
    const double s = c == std::string::npos ? -1.0 : std::strtod(t.substr(c + 1).c_str(), &end);
    if (c == std::string::npos || !index(t.substr(0, c), &i) || *end != '\0' || !(s >= 0.0 && s <= 3600.0)) {
      std::cerr << "swarmtrack netlab: --late " << t << ": expected I:S (vehicle, seconds)\n";
      return 2;
    }
    late[i] = s;
  }
  if (o.bin_dir.empty()) o.bin_dir = SelfDir();
  if (o.run_dir.empty()) {
    char tmpl[] = "/tmp/swarmtrack-netlab-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) {
      std::cerr << "swarmtrack netlab: cannot create a run directory\n";
      return 1;
    }
    o.run_dir = tmpl;
  }
  // The run's layout: the same command lines as `swarmtrack compose` (host_plan.h).
  SwarmLayout layout;
  layout.swarmtrack = o.bin_dir + "/swarmtrack";
  layout.world_address = HostAddress(-1);
  layout.run_root = o.run_dir;
  for (int i = 0; i < n; ++i) {
    layout.vehicle_addresses.push_back(HostAddress(i));
    if (mixed) layout.vendors.push_back(i % 2 == 0 ? "fastdds" : "cyclonedds");
  }
  if (o.radio_range == "network") layout.radio_control = o.run_dir + "/radio-control.sock";
  if (range_dry_run && o.radio_range != "network") {
    std::cerr << "swarmtrack netlab: --range-dry-run needs --radio-range network\n";
    return 2;
  }
  if (o.discovery == "server") {
    layout.serve_discovery = layout.world_address + ":11811";
    o.discovery_server = layout.serve_discovery;
  }
  if (!o.IsValid(&why)) {
    std::cerr << "swarmtrack netlab: " << why << "\n";
    return 2;
  }
  if (geteuid() != 0) {
    std::cerr << "swarmtrack netlab: needs root (CAP_NET_ADMIN) to create network namespaces: skipped\n";
    return kSkipExit;
  }

  supervisor::Supervisor::InstallStopSignals();
  Lab lab(ns_prefix);
  const std::string br = lab.Name("br");
  if (!lab.Add("br")) {
    std::cerr << "swarmtrack netlab: cannot create network namespaces (no CAP_NET_ADMIN?): skipped\n";
    return kSkipExit;
  }
  bool ok = Exec({"ip", "-n", br, "link", "add", "br0", "type", "bridge"}) == 0 &&
            Exec({"ip", "-n", br, "link", "set", "br0", "up"}) == 0;
  auto add_host = [&](const std::string& host, const std::string& port, const std::string& addr) {
    const std::string ns = lab.Name(host);
    return lab.Add(host) &&
           Exec({"ip", "-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", port, "netns", br}) == 0 &&
           Exec({"ip", "-n", br, "link", "set", port, "master", "br0"}) == 0 &&
           Exec({"ip", "-n", br, "link", "set", port, "up"}) == 0 &&
           Exec({"ip", "-n", ns, "addr", "add", addr + "/24", "dev", "eth0"}) == 0 &&
           Exec({"ip", "-n", ns, "link", "set", "eth0", "up"}) == 0 &&
           // Multicast (SPDP with --discovery multicast) goes out on eth0; there is no default route.
           Exec({"ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0"}) == 0;
  };
  ok = ok && add_host("w", "w", layout.world_address);
  for (int i = 0; ok && i < n; ++i) {
    const std::string h = "v" + std::to_string(i);
    std::vector<std::string> radio;
    for (int j = 0; j < n; ++j) {
      if (j != i) radio.push_back(HostAddress(j));
    }
    const double p = host_p.count(i) ? host_p[i] : loss;
    ok = add_host(h, h, HostAddress(i)) && Exec({"ip", "netns", "exec", lab.Name(h), "nft", "-f", "-"},
                                                NftTable(radio, p, link_p[i], burst_len, burst_p)) == 0;
  }
  if (!ok) {
    std::cerr << "swarmtrack netlab: setting up the namespaces failed\n";
    return 1;
  }
  std::cerr << "swarmtrack netlab: " << n + 1 << " hosts in namespaces " << ns_prefix << "-*, run directory "
            << o.run_dir << "\n";

  RangeController range_ctl(
      n, sc.radio.range_m, [&lab](int i) { return lab.Name("v" + std::to_string(i)); }, range_dry_run);
  std::error_code mkdir_ec;
  std::filesystem::create_directories(o.run_dir, mkdir_ec);
  if (!layout.radio_control.empty() && !range_ctl.Listen(layout.radio_control, &why)) {
    std::cerr << "swarmtrack netlab: " << why << "\n";
    return 1;
  }
  supervisor::Supervisor sup(
      {.run_dir = o.run_dir, .stop_timeout_s = 10.0, .log = &std::cerr, .log_name = "swarmtrack netlab"});
  auto host_spec = [&](const std::string& name, const std::string& ns, std::vector<std::string> cmd) {
    supervisor::ChildSpec c;
    c.name = name;
    c.argv = {"ip", "netns", "exec", ns};
    for (auto& x : cmd) c.argv.push_back(std::move(x));
    c.restart.when = supervisor::Restart::kNever;  // each host supervises its own processes
    return c;
  };
  core::Status added = sup.Add(host_spec("world", lab.Name("w"), WorldHostCommand(o, layout)));
  std::map<int, core::TimePoint> late_at;
  const auto t0 = CliClock().Now();
  for (int i = 0; added.ok() && i < n; ++i) {
    if (late.count(i)) {
      late_at[i] = t0 + std::chrono::milliseconds(static_cast<long>(late[i] * 1e3));
      continue;
    }
    added = sup.Add(
        host_spec("vehicle-" + std::to_string(i), lab.Name("v" + std::to_string(i)), VehicleHostCommand(o, layout, i)));
  }
  if (added.ok()) added = sup.Start();
  if (!added.ok()) {
    std::cerr << "swarmtrack netlab: " << added.error().message << "\n";
    return 1;
  }
  const std::string world_dir = o.run_dir + "/world";
  // Memory growth counts from the end of the first minute (simulated; half the run if shorter):
  // start-up, discovery and the first history buffers filling are not growth.
  const auto memory_baseline = static_cast<std::uint64_t>(std::llround(std::min(60.0, 0.5 * sc.duration_s) / sc.dt_s));
  std::vector<std::pair<std::string, std::string>> mem_hosts{{"w", lab.Name("w")}};
  for (int i = 0; i < n; ++i) mem_hosts.emplace_back("v" + std::to_string(i), lab.Name("v" + std::to_string(i)));
  MemorySampler memory(mem_hosts, memory_baseline);
  auto vdir = [&](int i) { return o.run_dir + "/vehicle-" + std::to_string(i); };
  auto vns = [&](int i) { return lab.Name("v" + std::to_string(i)); };
  auto block = [&](int hearer, int sender, bool on) {
    return Exec({"ip", "netns", "exec", vns(hearer), "nft", on ? "add" : "delete", "element", "inet", "netlab",
                 "blocked", "{ " + HostAddress(sender) + " }"}) == 0;
  };
  std::set<std::pair<int, int>> blocked;  // (hearer, sender)
  auto set_block = [&](int hearer, int sender, bool on) {
    if (on == static_cast<bool>(blocked.count({hearer, sender}))) return true;
    if (!block(hearer, sender, on)) return false;
    if (on) {
      blocked.insert({hearer, sender});
    } else {
      blocked.erase({hearer, sender});
    }
    return true;
  };
  auto blocked_by_host = [&] {
    std::vector<std::uint64_t> c;
    for (int i = 0; i < n; ++i) c.push_back(NftCounters(vns(i))["blocked"]);
    return c;
  };
  json fault_log = json::array();
  std::map<int, core::TimePoint> cont_at;
  std::map<int, pid_t> stopped_pid;
  std::set<int> restarting;
  std::uint64_t progress = 0;
  std::vector<std::uint64_t> blocked_at_apply;
  bool in_block_fault = false;
  int fault_errors = 0;
  json timeline = json::array();  // [wall s, step] of each progress change
  for (;;) {
    const bool more = sup.Step(std::chrono::milliseconds(50));
    if (supervisor::Supervisor::StopRequested() || !more) break;
    // Progress of the world (written every 20 steps).
    {
      std::ifstream p(world_dir + "/progress");
      std::uint64_t done = 0;
      if (p >> done && done != progress) {
        progress = done;
        timeline.push_back({std::chrono::duration<double>(CliClock().Now() - t0).count(), progress});
        memory.Sample(progress);
      }
    }
    const auto now = CliClock().Now();
    for (auto it = late_at.begin(); it != late_at.end();) {
      if (now < it->second) {
        ++it;
        continue;
      }
      const int i = it->first;
      std::cerr << "swarmtrack netlab: vehicle " << i << " joins late\n";
      if (const core::Status joined =
              sup.Add(host_spec("vehicle-" + std::to_string(i), vns(i), VehicleHostCommand(o, layout, i)));
          !joined.ok()) {
        std::cerr << "swarmtrack netlab: " << joined.error().message << "\n";
        ++fault_errors;
      }
      fault_log.push_back({{"fault", "late:" + std::to_string(i)},
                           {"wall_s", std::chrono::duration<double>(now - t0).count()},
                           {"step", progress}});
      it = late_at.erase(it);
    }
    for (auto it = cont_at.begin(); it != cont_at.end();) {
      if (now < it->second) {
        ++it;
        continue;
      }
      kill(stopped_pid[it->first], SIGCONT);
      it = cont_at.erase(it);
    }
    for (int i : std::set<int>(restarting)) {
      const std::string name = "vehicle-" + std::to_string(i);
      if (!sup.PidOf(name)) {
        if (const core::Status started = sup.StartAgain(name); !started.ok()) {
          std::cerr << "swarmtrack netlab: " << started.error().message << "\n";
          ++fault_errors;
        }
        restarting.erase(i);
      }
    }
    for (auto& f : faults) {
      if (f.done || progress < f.step || progress == 0) continue;
      f.done = true;
      json rec{{"fault", f.text}, {"step", progress}, {"wall_s", std::chrono::duration<double>(now - t0).count()}};
      bool applied = true;
      const bool is_block = f.action == "cut" || f.action == "oneway" || f.action == "partition";
      const bool is_heal = f.action == "heal" || f.action == "heal-all";
      if (is_block || is_heal) {
        const auto c = blocked_by_host();
        if (is_heal && in_block_fault) {
          // The proof: the kernel dropped packets while the fault was on (per host and in total).
          std::uint64_t total = 0;
          json per = json::object();
          for (int i = 0; i < n; ++i) {
            const auto d = c[static_cast<std::size_t>(i)] - blocked_at_apply[static_cast<std::size_t>(i)];
            per[std::to_string(i)] = d;
            total += d;
          }
          rec["blocked_drops_during_fault"] = total;
          rec["blocked_by_host"] = per;
          in_block_fault = false;
        }
        if (is_block) {
          blocked_at_apply = c;
          in_block_fault = true;
        }
      }
      if (f.action == "cut") {
        applied = set_block(f.a, f.b, true) && set_block(f.b, f.a, true);
      } else if (f.action == "oneway") {
        applied = set_block(f.b, f.a, true);
      } else if (f.action == "heal") {
        applied = set_block(f.a, f.b, false) && set_block(f.b, f.a, false);
      } else if (f.action == "partition") {
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) {
            if ((i < n / 2) != (j < n / 2)) applied = set_block(i, j, true) && applied;
          }
        }
      } else if (f.action == "heal-all") {
        for (const auto& [h, s] : std::set<std::pair<int, int>>(blocked)) applied = set_block(h, s, false) && applied;
      } else if (f.action == "kill" || f.action == "stop") {
        const std::string name = f.kind + "-" + std::to_string(f.a);
        const pid_t pid = SupervisedPid(vdir(f.a), name);
        rec["pid"] = pid;
        rec["starts_before"] = SupervisedStarts(vdir(f.a), name);
        applied = pid > 0 && kill(pid, f.action == "kill" ? SIGKILL : SIGSTOP) == 0;
        if (applied && f.action == "stop") {
          stopped_pid[f.a] = pid;
          cont_at[f.a] = now + std::chrono::milliseconds(static_cast<long>(f.seconds * 1e3));
        }
      } else if (f.action == "restart") {
        applied = sup.Signal("vehicle-" + std::to_string(f.a), SIGTERM);
        if (applied) restarting.insert(f.a);
      }
      rec["applied"] = applied;
      if (!applied) {
        ++fault_errors;
        std::cerr << "swarmtrack netlab: fault " << f.text << " could not be applied\n";
      } else {
        std::cerr << "swarmtrack netlab: step " << progress << ": " << f.text << "\n";
      }
      fault_log.push_back(rec);
    }
    // The run is over when the world host ended; the vehicles end on the world's stop tick.
    const auto st = sup.States();
    const auto w = std::find_if(st.begin(), st.end(), [](const auto& c) { return c.name == "world"; });
    if (w != st.end() && w->has_exited && !w->running) {
      // After a complete run the vehicles end on the stop tick by themselves (give them 15 s).
      const bool world_ok = WIFEXITED(w->last_status) && WEXITSTATUS(w->last_status) == 0;
      const auto until = CliClock().Now() + std::chrono::seconds(world_ok ? 15 : 0);
      while (CliClock().Now() < until && sup.Step(std::chrono::milliseconds(100))) {
      }
      break;
    }
  }
  for (const auto& [i, pid] : stopped_pid) kill(pid, SIGCONT);  // never leave a stopped process
  // Counters of every vehicle host before the namespaces go.
  json nft = json::object();
  std::uint64_t radio_in = 0, loss_drops = 0, burst_drops = 0, blocked_drops = 0, range_drops = 0;
  for (int i = 0; i < n; ++i) {
    const auto c = NftCounters(vns(i));
    nft[std::to_string(i)] = c;
    for (const auto& [k, v] : c) {
      if (k == "radio_in") radio_in += v;
      if (k == "loss" || k.rfind("loss_link_", 0) == 0) loss_drops += v;
      if (k == "burst") burst_drops += v;
      if (k == "blocked") blocked_drops += v;
      if (k == "range") range_drops += v;
    }
  }
  sup.Stop();
  range_ctl.Stop();
  const bool interrupted = supervisor::Supervisor::StopRequested();
  std::vector<supervisor::ChildState> hosts = sup.States();
  lab.Remove();

  // The report.
  json r;
  r["scenario"] = o.scenario_path;
  r["vehicles"] = n;
  r["dds"] = mixed ? "mixed" : o.dds;
  r["discovery"] = o.discovery;
  r["run_dir"] = o.run_dir;
  r["faults"] = fault_log;
  r["fault_errors"] = fault_errors;
  r["timeline"] = timeline;
  r["nft"] = nft;
  r["radio_packets_in"] = radio_in;
  r["loss_drops"] = loss_drops;
  r["burst_drops"] = burst_drops;
  r["blocked_drops"] = blocked_drops;
  r["radio_range"] = o.radio_range;
  r["range_drops"] = range_drops;  // kernel drops of packets from beyond C_r (--radio-range network)
  if (o.radio_range == "network") r["range_controller"] = range_ctl.Report();
  r["measured_loss"] =
      radio_in > 0 ? static_cast<double>(loss_drops + burst_drops + blocked_drops) / static_cast<double>(radio_in)
                   : 0.0;
  const json res = report::ReadJsonFile(world_dir + "/result.json");
  r["result"] = res;
  r["rmse_m"] = res.is_object() && res["rmse_m"].is_number() ? res["rmse_m"] : json(nullptr);
  std::uint64_t nan = res.is_object() ? res.value("nan_estimates", std::uint64_t{0}) : 0;
  std::uint64_t beyond = 0, state_lost = 0, state_received = 0;
  std::uint64_t beyond_consensus = 0, beyond_states_estimator = 0, beyond_states_control = 0;
  const std::uint64_t steps = res.is_object() ? res.value("steps", std::uint64_t{0}) : 0;
  json per_vehicle = json::array();
  std::vector<json> counters;
  std::uint64_t per_link = 0;  // vehicle_state samples one link carried: the best-served link's count
  for (int i = 0; i < n; ++i) {
    counters.push_back(report::ReadJsonFile(vdir(i) + "/counters-v" + std::to_string(i) + ".json"));
    if (!counters.back().is_object()) continue;
    for (const auto& [sender, k] : counters.back()["vehicle_state"].items()) {
      per_link = std::max(per_link, k.value("received", std::uint64_t{0}));
    }
  }
  for (int i = 0; i < n; ++i) {
    const json& c = counters[static_cast<std::size_t>(i)];
    json v{{"vehicle", i}};
    for (const auto& name : {"sensing", "estimator", "control"}) {
      v[std::string(name) + "_starts"] = SupervisedStarts(vdir(i), std::string(name) + "-" + std::to_string(i));
    }
    if (c.is_object()) {
      nan += c.value("nan_estimates", std::uint64_t{0});
      beyond_consensus += c.value("accepted_beyond_range", std::uint64_t{0});
      beyond_states_estimator += c.value("states_used_beyond_range", std::uint64_t{0});
      v["round_timeouts"] = c.value("round_timeouts", 0);
      // vehicle_state is reliable, one sample per sender and step, the same on every link: what a
      // link got fewer of than the best-served link was lost.
      for (const auto& [sender, k] : c["vehicle_state"].items()) {
        const auto got = k.value("received", std::uint64_t{0});
        state_received += got;
        state_lost += per_link - std::min(per_link, got);
      }
    }
    const json cc = report::ReadJsonFile(vdir(i) + "/counters-control-v" + std::to_string(i) + ".json");
    if (cc.is_object()) beyond_states_control += cc.value("accepted_beyond_range", std::uint64_t{0});
    per_vehicle.push_back(v);
  }
  // Messages used from beyond C_r, counted by the receivers: consensus packets the estimators used,
  // vehicle states the estimators and controls used (app: by the reported positions; network: by the
  // truth of the step, the positions the range controller applied).
  beyond = beyond_consensus + beyond_states_estimator + beyond_states_control;
  r["beyond_range_used"] = {{"consensus", beyond_consensus},
                            {"states_estimator", beyond_states_estimator},
                            {"states_control", beyond_states_control}};
  r["per_vehicle"] = per_vehicle;
  r["nan_estimates"] = nan;
  r["accepted_beyond_range"] = beyond;
  r["reliable_vehicle_state_received"] = state_received;
  // With the range in the network a link carries only the steps it was in range (plus repairs of
  // older ones): the best-served-link count is no reference there, so no figure.
  r["reliable_vehicle_state_lost"] = o.radio_range == "network" ? json(nullptr) : json(state_lost);
  // Agreement: the spread of the vehicles' estimates per step (world's estimates.csv).
  const auto spread = Spread(world_dir + "/estimates.csv");
  json sp = json::array();
  for (double d : spread) sp.push_back(std::isfinite(d) ? json(d) : json(nullptr));
  r["spread_m"] = sp;
  r["dt_s"] = sc.dt_s;
  r["memory"] = memory.Report(steps);
  r["interrupted"] = interrupted;
  int host_failures = 0;
  for (const auto& h : hosts) {
    if (h.has_exited && !(WIFEXITED(h.last_status) && WEXITSTATUS(h.last_status) == 0)) ++host_failures;
  }
  r["host_failures"] = host_failures;
  const bool world_ok = res.is_object() && res.value("steps", 0) == res.value("total_steps", -1);
  r["ok"] = world_ok && fault_errors == 0 && !interrupted;

  std::cout << "netlab " << sc.name << ": " << n << " vehicles, " << r["dds"].get<std::string>() << ", " << o.discovery
            << " discovery, each host in its own network namespace\n"
            << "steps               " << steps << " of " << (res.is_object() ? res.value("total_steps", 0) : 0) << "\n"
            << "rmse                " << (r["rmse_m"].is_number() ? std::to_string(r["rmse_m"].get<double>()) : "n/a")
            << " m\n"
            << "radio packets in    " << radio_in << " (kernel drops: loss " << loss_drops << ", burst " << burst_drops
            << ", blocked " << blocked_drops << ", range " << range_drops << ")\n"
            << "nan estimates       " << nan << "\n"
            << "beyond range used   " << beyond << "\n"
            << "reliable lost       " << state_lost << " of " << state_received + state_lost << " vehicle states\n"
            << "memory growth       " << r["memory"]["growth_max_kb"].get<std::int64_t>() << " kB at most after step "
            << memory_baseline << " (" << r["memory"]["growth_max_process"].get<std::string>() << ")\n"
            << "faults              " << fault_log.size() << " applied, " << fault_errors << " failed\n"
            << "run directory       " << o.run_dir << "\n";
  if (!json_path.empty()) {
    if (const core::Status written = report::WriteJsonFile(json_path, r); !written.ok()) {
      std::cerr << "swarmtrack netlab: " << written.error().message << "\n";
      return 1;
    }
  }
  if (interrupted) return 130;
  return r["ok"].get<bool>() ? 0 : 1;
}

}  // namespace swarmtrack::cli
