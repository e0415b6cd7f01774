// Round-trip latency of a ConsensusPacket between two processes, per vendor (this process pings,
// swarmtrack_transport_probe echoes), beside Cyclone's raw `ddsperf ping`/`pong` as the floor, and
// `ddsperf ping` with 4 and 11 pongs: the raw floor of hearing n - 1 peers (consensus rounds).
// Loopback, shared memory off. Prints a table and writes JSON (--json FILE).
//
//   swarmtrack_dds_latency [--samples N] [--json FILE] [--probe PATH] [--domain D]

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "../../tests/integration/transport/child.h"
#include "swarmtrack/transport/transport.h"

namespace st = swarmtrack::transport;
using namespace std::chrono_literals;

namespace {

struct Stats {
  std::string name;
  bool ok = false;
  std::size_t samples = 0;
  double median_us = 0;
  double p99_us = 0;
  std::string note;
};

Stats Summarise(std::string name, std::vector<double> us) {
  Stats s;
  s.name = std::move(name);
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.ok = true;
  s.samples = us.size();
  s.median_us = us[us.size() / 2];
  s.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  return s;
}

Stats PingPong(st::Vendor vendor, const std::string& probe, std::uint32_t domain, int samples) {
  const std::string name = std::string("swarmtrack ") + st::ToString(vendor);
  const std::string prefix = "bench" + std::to_string(getpid()) + "/";
  st::testing::Child echo({probe, "echo", "--vendor", st::ToString(vendor), "--domain",
                           std::to_string(domain), "--prefix", prefix, "--timeout-s", "300"});
  Stats fail;
  fail.name = name;
  if (!echo.started() || echo.ReadLine(30s) != "READY") {
    fail.note = "probe did not start";
    return fail;
  }
  st::TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  auto t = st::MakeTransport(vendor, o);
  if (!t.ok()) {
    fail.note = t.error().ToString();
    return fail;
  }
  st::EndpointOptions req;
  req.topic = "req/" + std::string(st::MessageTraits<st::ConsensusPacket>::kTopic);
  st::EndpointOptions rep;
  rep.topic = "rep/" + std::string(st::MessageTraits<st::ConsensusPacket>::kTopic);
  auto w = (*t)->CreateWriter<st::ConsensusPacket>(req);
  auto r = (*t)->CreateReader<st::ConsensusPacket>(rep);
  if (!w.ok() || !r.ok() || !(*w)->WaitForReaders(1, 20s).value() ||
      !(*r)->WaitForWriters(1, 20s).value()) {
    fail.note = "no match";
    return fail;
  }
  st::ConsensusPacket p;
  p.header.sender = 1;
  p.mass_size = 29;
  p.sender_position = swarmtrack::Vec3(1, 2, 3);
  std::vector<double> us;
  int lost = 0;
  for (int i = -100; i < samples; ++i) {  // 100 warm-up round trips
    p.header.sequence = static_cast<std::uint64_t>(i + 101);
    const auto t0 = std::chrono::steady_clock::now();
    if (!(*w)->Write(p).ok()) break;
    bool got = false;
    while (!got) {
      auto batch = (*r)->WaitTake(1s);
      if (!batch.ok() || batch->empty()) break;
      for (const auto& m : *batch) got = got || m.header.sequence == p.header.sequence;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (!got) {
      ++lost;
      continue;
    }
    if (i >= 0) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  echo.Terminate();
  Stats s = Summarise(name, us);
  if (lost > 0) s.note = std::to_string(lost) + " lost";
  return s;
}

/// Cyclone's own `ddsperf ping` against `pongs` pong processes: every ping goes to all of them and
/// each answers, so the slowest pong's round trip is the raw floor of one "write, hear everyone"
/// exchange among pongs + 1 processes (a consensus round of n vehicles: pongs = n - 1). Reported:
/// the largest per-pong median and p99 of the last one-second report.
Stats DdsPerf(std::uint32_t domain, int seconds, int pongs) {
  Stats s;
  s.name = pongs == 1 ? "ddsperf ping/pong (raw Cyclone)"
                      : "ddsperf ping, " + std::to_string(pongs) + " pongs (raw Cyclone)";
  if (access("/usr/bin/ddsperf", X_OK) != 0) {
    s.note = "ddsperf not found";
    return s;
  }
  st::TransportOptions o;
  setenv("CYCLONEDDS_URI", st::CycloneConfigXml(o).c_str(), 1);
  const std::string dom = std::to_string(domain);
  const std::string dur = std::to_string(seconds);
  std::vector<std::unique_ptr<st::testing::Child>> pong;
  for (int i = 0; i < pongs; ++i) {
    pong.push_back(std::make_unique<st::testing::Child>(
        std::vector<std::string>{"/usr/bin/ddsperf", "-i", dom, "-D", std::to_string(seconds + 5), "pong"}));
  }
  st::testing::Child ping({"/usr/bin/ddsperf", "-i", dom, "-D", dur, "ping", "size", "320"});
  // "[pid] 3.001  vm:... size 320 mean ..us min ..us 50% ..us 90% ..us 99% ..us max ..us cnt N"
  const std::regex re(R"(\] ([0-9.]+) .* 50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us .* cnt ([0-9]+))");
  std::string line, report_time;
  std::smatch m;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds + 10);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string l = ping.ReadLine(std::chrono::seconds(seconds + 5));
    if (l.empty()) break;
    if (!std::regex_search(l, m, re)) continue;
    if (m[1] != report_time) {  // a new one-second report: keep only the last (warm-up is first)
      report_time = m[1];
      s.median_us = s.p99_us = 0.0;
      s.samples = 0;
    }
    s.ok = true;
    s.median_us = std::max(s.median_us, std::stod(m[2]));
    s.p99_us = std::max(s.p99_us, std::stod(m[3]));
    s.samples += std::stoul(m[4]);
  }
  ping.Terminate();
  for (auto& c : pong) c->Terminate();
  if (!s.ok) s.note = "no ddsperf report";
  else if (pongs > 1) s.note = "slowest pong; samples summed over pongs";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000;
  std::string json;
  std::string probe = SWARMTRACK_PROBE_PATH;
  std::uint32_t domain = 81;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--samples") samples = std::stoi(argv[i + 1]);
    else if (k == "--json") json = argv[i + 1];
    else if (k == "--probe") probe = argv[i + 1];
    else if (k == "--domain") domain = static_cast<std::uint32_t>(std::stoul(argv[i + 1]));
  }
  std::vector<Stats> all;
  all.push_back(PingPong(st::Vendor::kFastDds, probe, domain, samples));
  all.push_back(PingPong(st::Vendor::kCycloneDds, probe, domain + 1, samples));
  all.push_back(DdsPerf(domain + 2, 3, 1));
  // The raw floor of a consensus round among 5 and 12 vehicles (one process hears n - 1 answers).
  all.push_back(DdsPerf(domain + 3, 3, 4));
  all.push_back(DdsPerf(domain + 4, 3, 11));

  std::printf("%-40s %8s %12s %12s  %s\n", "round trip (ConsensusPacket)", "samples", "median_us",
              "p99_us", "note");
  for (const auto& s : all) {
    std::printf("%-40s %8zu %12.1f %12.1f  %s\n", s.name.c_str(), s.samples, s.median_us, s.p99_us,
                s.ok ? s.note.c_str() : ("FAILED " + s.note).c_str());
  }
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\"benchmark\":\"dds_round_trip\",\"payload\":\"ConsensusPacket\",\"results\":[";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const auto& s = all[i];
      f << (i ? "," : "") << "{\"name\":\"" << s.name << "\",\"ok\":" << (s.ok ? "true" : "false")
        << ",\"samples\":" << s.samples << ",\"median_us\":" << s.median_us
        << ",\"p99_us\":" << s.p99_us << ",\"note\":\"" << s.note << "\"}";
    }
    f << "]}\n";
  }
  return std::all_of(all.begin(), all.begin() + 2, [](const Stats& s) { return s.ok; }) ? 0 : 1;
}
