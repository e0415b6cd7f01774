// Soak benchmark (issue 13, bounded memory): one long lockstep `swarmtrack launch` while the
// resident memory (VmRSS, /proc/PID/status) of every process of the run is sampled against the
// world's step; after the warm-up, a least-squares slope per process in bytes per step and its
// growth per hour of flight at the scenario's dt, and the RSS at the end of the warm-up and at the
// end of the run. Prints a table and JSON; --strict asserts that every process stays within its
// bound after the warm-up: every vehicle process (sensing, estimator, control) and a discovery
// server flat, slope <= --max-bytes-per-step; the world, which keeps by design the per-step error
// series its report is made of (4 doubles and an int for the team, a double per vehicle: 36 + 8n B),
// <= twice that (vector capacity doubling) plus --max-bytes-per-step.
//
//   swarmtrack_soak_bench [--steps N | --hour] [--dds fastdds|cyclonedds|mixed] [--vehicles N]
//                         [--warmup-fraction F] [--max-bytes-per-step B] [--domain D] [--json FILE]
//                         [--strict] [--bin-dir DIR] [--source-dir DIR]
//
// Default 3000 steps (150 s of flight at dt 0.05 s, the CI smoke); --hour is 72000 steps, the
// lockstep equivalent of an hour at 20 Hz.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using nlohmann::json;

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The process name ("estimator-2", "world") of a swarmtrack service command line, "" otherwise.
std::string ServiceName(const std::string& cmdline_nul, const std::string& prefix) {
  std::vector<std::string> argv;
  std::string cur;
  for (char c : cmdline_nul) {
    if (c == '\0') {
      argv.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (argv.empty()) return "";
  bool ours = false;
  std::string vehicle;
  for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
    if (argv[i] == "--prefix" && argv[i + 1] == prefix) ours = true;
    if (argv[i] == "--vehicle") vehicle = argv[i + 1];
  }
  const std::string exe = std::filesystem::path(argv[0]).filename().string();
  if (!ours || exe.rfind("swarmtrack-", 0) != 0) return "";
  const std::string kind = exe.substr(11);
  return vehicle.empty() ? kind : kind + "-" + vehicle;
}

/// VmRSS in bytes (0 if gone).
double RssBytes(int pid) {
  std::istringstream in(ReadFile("/proc/" + std::to_string(pid) + "/status"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return 1024.0 * std::strtod(line.c_str() + 6, nullptr);
  }
  return 0.0;
}

struct Series {
  std::vector<double> step;
  std::vector<double> rss;
};

/// Least-squares slope of rss over step (bytes per step).
double Slope(const Series& s, double from_step) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < s.step.size(); ++i) {
    if (s.step[i] < from_step) continue;
    n += 1;
    sx += s.step[i];
    sy += s.rss[i];
    sxx += s.step[i] * s.step[i];
    sxy += s.step[i] * s.rss[i];
  }
  const double d = n * sxx - sx * sx;
  return n >= 3 && d > 0 ? (n * sxy - sx * sy) / d : std::nan("");
}

}  // namespace

int main(int argc, char** argv) {
  std::string bin = SWARMTRACK_BENCH_BIN_DIR;
  std::string src = SWARMTRACK_BENCH_SOURCE_DIR;
  std::string dds = "cyclonedds";
  std::string json_path;
  long steps = 3000;
  int vehicles = 5;
  int domain = 53;
  double warmup = 0.25;
  double max_bytes_per_step = 20.0;
  bool strict = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "swarmtrack_soak_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](double lo, double hi) {
      const std::string v = next();
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
        std::cerr << "swarmtrack_soak_bench: " << a << ": expected a number in [" << lo << ", " << hi << "], got '" << v
                  << "'\n";
        std::exit(2);
      }
      return x;
    };
    if (a == "--help" || a == "-h") {
      std::cout << "usage: swarmtrack_soak_bench [--steps N | --hour] [--dds fastdds|cyclonedds|mixed] [--vehicles N]\n"
                   "         [--warmup-fraction F] [--max-bytes-per-step B] [--domain D] [--json FILE] [--strict]\n"
                   "         [--bin-dir DIR] [--source-dir DIR]\n"
                   "Long lockstep launch; resident memory of every process against the step after the warm-up.\n";
      return 0;
    } else if (a == "--steps") {
      steps = static_cast<long>(number(100, 1e7));
    } else if (a == "--hour") {
      steps = 72000;
    } else if (a == "--dds") {
      dds = next();
      if (dds != "fastdds" && dds != "cyclonedds" && dds != "mixed") {
        std::cerr << "swarmtrack_soak_bench: --dds: expected fastdds, cyclonedds or mixed\n";
        return 2;
      }
    } else if (a == "--vehicles") {
      vehicles = static_cast<int>(number(1, 64));
    } else if (a == "--warmup-fraction") {
      warmup = number(0, 0.9);
    } else if (a == "--max-bytes-per-step") {
      max_bytes_per_step = number(0, 1e9);
    } else if (a == "--domain") {
      domain = static_cast<int>(number(0, 232));
    } else if (a == "--json") {
      json_path = next();
    } else if (a == "--strict") {
      strict = true;
    } else if (a == "--bin-dir") {
      bin = next();
    } else if (a == "--source-dir") {
      src = next();
    } else {
      std::cerr << "swarmtrack_soak_bench: unknown option " << a << " (--help)\n";
      return 2;
    }
  }
  const double dt = 0.05;  // tracking-eight's
  const std::string prefix = "soak" + std::to_string(getpid()) + "/";
  const std::string dir = "/tmp/swarmtrack-soak-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ostringstream duration;
  duration.precision(17);
  duration << static_cast<double>(steps) * dt;
  std::vector<std::string> args{bin + "/swarmtrack",
                                "launch",
                                src + "/scenarios/paper/tracking-eight.toml",
                                "--quiet",
                                "--dds",
                                dds,
                                "--domain",
                                std::to_string(domain),
                                "--prefix",
                                prefix,
                                "--run-dir",
                                dir,
                                "--json",
                                dir + "/report.json",
                                "--set",
                                "vehicles=" + std::to_string(vehicles),
                                "--set",
                                "duration_s=" + duration.str(),
                                "--set",
                                "metrics.steady_after_s=10"};
  const pid_t launcher = fork();
  if (launcher == 0) {
    const std::string out = dir + ".out";
    if (std::freopen(out.c_str(), "w", stdout) == nullptr || std::freopen(out.c_str(), "a", stderr) == nullptr)
      _exit(127);
    std::vector<char*> a;
    for (auto& s : args) a.push_back(s.data());
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  std::map<std::string, Series> series;
  std::map<int, std::string> names;  // pid -> name
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    if (waitpid(launcher, &status, WNOHANG) == launcher) break;
    long step = -1;
    {
      std::ifstream p(dir + "/progress");
      p >> step;
    }
    if (step >= 0) {
      for (const auto& e : std::filesystem::directory_iterator("/proc")) {
        const std::string pid_s = e.path().filename().string();
        if (pid_s.find_first_not_of("0123456789") != std::string::npos) continue;
        const int pid = std::stoi(pid_s);
        auto it = names.find(pid);
        if (it == names.end())
          it = names.emplace(pid, ServiceName(ReadFile(e.path().string() + "/cmdline"), prefix)).first;
        if (it->second.empty()) continue;
        const double rss = RssBytes(pid);
        if (rss <= 0.0) continue;
        series[it->second].step.push_back(static_cast<double>(step));
        series[it->second].rss.push_back(rss);
      }
    }
    // Sampling cadence of a measurement, not synchronisation.
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json report = [&] {
    std::ifstream in(dir + "/report.json");
    return json::parse(in, nullptr, false);
  }();
  const double from = warmup * static_cast<double>(steps);
  const double steps_per_hour = 3600.0 / dt;
  json out;
  out["benchmark"] = "soak";
  out["dds"] = dds;
  out["vehicles"] = vehicles;
  out["steps"] = steps;
  out["warmup_steps"] = from;
  out["wall_s"] = wall_s;
  out["launch_exit"] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  out["steps_done"] = report.is_object() ? report.value("steps", json(nullptr)) : json(nullptr);
  out["max_bytes_per_step"] = max_bytes_per_step;
  // The world's per-step report series (sim::ErrorSeries: 4 doubles + 1 int; one double per vehicle).
  const double world_series_bytes = 36.0 + 8.0 * vehicles;
  const double world_bound = 2.0 * world_series_bytes + max_bytes_per_step;
  out["world_max_bytes_per_step"] = world_bound;
  out["processes"] = json::object();
  bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::printf("soak: %s, %d vehicles, %ld steps (%.0f s of flight) in %.1f s, warm-up %.0f steps, launch exit %d\n",
              dds.c_str(), vehicles, steps, static_cast<double>(steps) * dt, wall_s, from,
              out["launch_exit"].get<int>());
  std::printf("%-14s %10s %10s %10s %10s %10s %10s %s\n", "process", "rss@warm", "rss@end", "growth", "B/step",
              "MB/hour", "bound", "");
  for (const auto& [name, s] : series) {
    double at_warm = 0.0;
    for (std::size_t i = 0; i < s.step.size(); ++i) {
      if (s.step[i] >= from) {
        at_warm = s.rss[i];
        break;
      }
    }
    const double slope = Slope(s, from);
    const bool world = name == "world";
    const double bound = world ? world_bound : max_bytes_per_step;
    const bool within = std::isfinite(slope) && slope <= bound;
    if (!within) ok = false;
    const double end = s.rss.empty() ? 0.0 : s.rss.back();
    out["processes"][name] = {
        {"rss_at_warmup_kb", at_warm / 1024.0},
        {"rss_end_kb", end / 1024.0},
        {"growth_after_warmup_kb", (end - at_warm) / 1024.0},
        {"bytes_per_step", std::isfinite(slope) ? json(slope) : json(nullptr)},
        {"mb_per_hour", std::isfinite(slope) ? json(slope * steps_per_hour / 1e6) : json(nullptr)},
        {"max_bytes_per_step", bound},
        {"samples", s.step.size()},
        {"within_bound", within}};
    std::printf("%-14s %7.0f kB %7.0f kB %7.0f kB %10.2f %10.3f %10.0f %s\n", name.c_str(), at_warm / 1024.0,
                end / 1024.0, (end - at_warm) / 1024.0, slope, slope * steps_per_hour / 1e6, bound,
                !within ? "GROWS"
                : world ? "within (keeps the per-step report series)"
                        : "flat");
  }
  if (series.empty()) ok = false;
  out["ok"] = ok;
  std::printf(
      "target: every vehicle process <= %.1f B/step after the warm-up (issue 13: the estimator grew ~200 B/step); "
      "the world <= %.0f B/step (2 x its %.0f B/step report series + %.1f)\n",
      max_bytes_per_step, world_bound, world_series_bytes, max_bytes_per_step);
  std::cout << out.dump(2) << "\n";
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  if (strict && !ok) {
    std::cerr << "swarmtrack_soak_bench: --strict: a process grew beyond its bound, or the run failed (see " << dir
              << ")\n";
    return 1;
  }
  return 0;
}
