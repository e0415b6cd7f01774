// Recorder cost (issue 10: "file size per vehicle-minute and the recorder's CPU share at 12
// vehicles"): one lockstep `swarmtrack launch --record` of tracking-eight, then from the run
// directory the recorder's figures (record-stats.json: messages, samples missed per DDS writer,
// file size) and every process's CPU (supervisor.json: cpu_s, ran_s per child). Prints a table and
// JSON; --strict asserts the README's targets:
//   - 0 samples missed (every writer's sequence numbers from 1 to its last, none in between);
//   - file size <= --max-mb-per-vehicle-minute (default 1.5 MB; measured ~1.0 at 12 vehicles: the
//     bound leaves room for a shorter run's larger share of fixed bytes, the schemas and the
//     scenario text, and for zstd's ratio on other samples);
//   - the recorder's share of the run's CPU (its cpu_s over the sum of every child's)
//     <= --max-cpu-share (default 0.15; measured ~0.065): the recorder's work is per sample, like
//     the swarm's, so the share hardly depends on how fast or loaded the host is, and the bound is
//     twice the measured share and more.
// Its share of one core (cpu_s / ran_s) is printed, not asserted: it scales with the pace the
// loaded host gives the lockstep run.
//
//   swarmtrack_recorder_bench [--vehicles N] [--duration-s S] [--dds cyclonedds|fastdds|mixed]
//                             [--domain D] [--json FILE] [--strict] [--keep DIR] [--bin-dir DIR] [--source-dir DIR]
//
// Default 12 vehicles, 20 s of flight (400 steps at dt 0.05 s), Cyclone DDS, domain 206.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "swarmtrack/report/report.h"

using nlohmann::json;

int main(int argc, char** argv) {
  CLI::App app{"Cost of recording a distributed run (swarmtrack launch --record): file size and CPU share",
               "swarmtrack_recorder_bench"};
  int vehicles = 12;
  double duration_s = 20.0;
  std::string dds = "cyclonedds";
  int domain = 206;
  std::string json_path;
  bool strict = false;
  std::string keep;
  double max_mb = 1.5;
  double max_share = 0.15;
  std::string bin_dir = SWARMTRACK_BENCH_BIN_DIR;
  std::string source_dir = SWARMTRACK_BENCH_SOURCE_DIR;
  app.add_option("--vehicles", vehicles, "vehicles (default 12)")->check(CLI::Range(1, 60));
  app.add_option("--duration-s", duration_s, "simulated flight, s (default 20)")->check(CLI::Range(1.0, 3600.0));
  app.add_option("--dds", dds, "cyclonedds | fastdds | mixed (default cyclonedds)")
      ->check(CLI::IsMember({"cyclonedds", "fastdds", "mixed"}));
  app.add_option("--domain", domain, "DDS domain id (default 206)")->check(CLI::Range(0, 232));
  app.add_option("--json", json_path, "also write the JSON to FILE");
  app.add_flag("--strict", strict, "exit 1 if a target is not met (0 missed, size and CPU share bounds)");
  app.add_option("--keep", keep, "run directory to keep (default: a temporary one, removed)");
  app.add_option("--max-mb-per-vehicle-minute", max_mb, "--strict bound on the file size (default 1.5 MB)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-cpu-share", max_share, "--strict bound on the recorder's share of the run's CPU (default 0.15)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--bin-dir", bin_dir, "directory of swarmtrack and the services");
  app.add_option("--source-dir", source_dir, "source tree (scenarios/)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is not an error; every bad argument exits 2
  }

  const std::string dir = keep.empty() ? "/tmp/swarmtrack-recorder-bench-" + std::to_string(getpid())
                                       : std::filesystem::absolute(keep).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string mcap = dir + "/run.mcap";
  char steady[32];
  std::snprintf(steady, sizeof steady, "%g", duration_s / 2);
  char dur[32];
  std::snprintf(dur, sizeof dur, "%g", duration_s);
  const std::string cmd = bin_dir + "/swarmtrack launch " + source_dir + "/scenarios/paper/tracking-eight.toml" +
                          " --quiet --dds " + dds + " --domain " + std::to_string(domain) + " --run-dir " + dir +
                          "/run --json " + dir + "/report.json --set vehicles=" + std::to_string(vehicles) +
                          " --set duration_s=" + dur + " --set metrics.steady_after_s=" + steady + " --record " + mcap +
                          " > " + dir + "/launch.out 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) {
    std::fprintf(stderr, "swarmtrack_recorder_bench: launch failed (exit %d): see %s/launch.out and %s/run/*.log\n", rc,
                 dir.c_str(), dir.c_str());
    return 1;
  }
  const json stats = swarmtrack::report::ReadJsonFile(dir + "/run/record-stats.json");
  const json sup = swarmtrack::report::ReadJsonFile(dir + "/run/supervisor.json");
  if (!stats.is_object() || !sup.is_object()) {
    std::fprintf(stderr, "swarmtrack_recorder_bench: no record-stats.json or supervisor.json in %s/run\n", dir.c_str());
    return 1;
  }
  double cpu_total = 0.0, rec_cpu = 0.0, rec_ran = 0.0, world_ran = 0.0;
  int children = 0;
  for (const auto& c : sup.value("children", json::array())) {
    const double cpu = c.value("cpu_s", 0.0);
    cpu_total += cpu;
    ++children;
    if (c.value("name", "") == "record") {
      rec_cpu = cpu;
      rec_ran = c.value("ran_s", 0.0);
    }
    if (c.value("name", "") == "world") world_ran = c.value("ran_s", 0.0);
  }
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(mcap, ec);
  const double vehicle_minutes = vehicles * duration_s / 60.0;
  const double mb_per_vm = ec ? 0.0 : static_cast<double>(file_bytes) / 1e6 / vehicle_minutes;
  const std::uint64_t messages = stats.value("messages", std::uint64_t{0});
  const std::uint64_t missed = stats.value("missed", std::uint64_t{0});
  const std::uint64_t steps = stats.value("steps", std::uint64_t{0});
  const double share = cpu_total > 0.0 ? rec_cpu / cpu_total : 0.0;
  const double of_core = rec_ran > 0.0 ? rec_cpu / rec_ran : 0.0;

  json out{{"vehicles", vehicles},
           {"duration_s", duration_s},
           {"dds", dds},
           {"launch_wall_s", wall_s},
           {"world_ran_s", world_ran},
           {"processes", children},
           {"recorder",
            {{"messages", messages},
             {"missed", missed},
             {"missed_before_first", stats.value("missed_before_first", std::uint64_t{0})},
             {"steps", steps},
             {"cpu_s", rec_cpu},
             {"ran_s", rec_ran},
             {"share_of_one_core", of_core}}},
           {"run_cpu_s", cpu_total},
           {"recorder_share_of_run_cpu", share},
           {"file_bytes", ec ? 0 : file_bytes},
           {"mb_per_vehicle_minute", mb_per_vm},
           {"targets", {{"missed", 0}, {"max_mb_per_vehicle_minute", max_mb}, {"max_recorder_share", max_share}}}};
  bool ok = true;
  std::string failures;
  if (missed != 0) {
    ok = false;
    failures += " missed " + std::to_string(missed) + " > 0;";
  }
  if (ec || !(mb_per_vm > 0.0 && mb_per_vm <= max_mb)) {
    ok = false;
    failures += " " + std::to_string(mb_per_vm) + " MB per vehicle-minute not in (0, " + std::to_string(max_mb) + "];";
  }
  if (!(share > 0.0 && share <= max_share)) {
    ok = false;
    failures += " recorder's CPU share " + std::to_string(share) + " not in (0, " + std::to_string(max_share) + "];";
  }
  out["targets_met"] = ok;

  std::printf("recorder cost: launch --record, tracking-eight, %d vehicles, %g s, %s (%d processes, %.1f s wall)\n",
              vehicles, duration_s, dds.c_str(), children, wall_s);
  std::printf("| figure | ours | target |\n|---|---|---|\n");
  std::printf("| messages recorded | %llu (%llu steps) | - |\n", static_cast<unsigned long long>(messages),
              static_cast<unsigned long long>(steps));
  std::printf("| samples missed | %llu | 0 |\n", static_cast<unsigned long long>(missed));
  std::printf("| file size | %.2f MB (%.2f MB per vehicle-minute) | <= %.2f MB per vehicle-minute |\n",
              static_cast<double>(ec ? 0 : file_bytes) / 1e6, mb_per_vm, max_mb);
  std::printf("| recorder CPU | %.2f s of %.2f s run CPU (%.1f %%) | <= %.0f %% |\n", rec_cpu, cpu_total, 100.0 * share,
              100.0 * max_share);
  std::printf("| recorder, share of one core | %.1f %% (%.2f s CPU in %.1f s) | - |\n", 100.0 * of_core, rec_cpu,
              rec_ran);
  std::printf("%s\n", out.dump().c_str());
  if (!json_path.empty()) {
    if (const swarmtrack::core::Status written = swarmtrack::report::WriteJsonFile(json_path, out); !written.ok()) {
      std::fprintf(stderr, "swarmtrack_recorder_bench: %s\n", written.error().message.c_str());
      return 1;
    }
  }
  if (keep.empty()) std::filesystem::remove_all(dir);
  if (!ok) std::fprintf(stderr, "swarmtrack_recorder_bench: targets not met:%s\n", failures.c_str());
  return strict && !ok ? 1 : 0;
}
