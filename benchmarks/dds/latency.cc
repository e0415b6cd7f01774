// DDS latency on loopback, shared memory off (the network path the services use); issue 3,
// benchmark a. Prints two tables and writes JSON (--json FILE):
//
//  1. Round trips of a ConsensusPacket between two processes: over the swarmtrack transport per
//     vendor (this process pings, swarmtrack_transport_probe echoes), and the vendors' own floors:
//     Cyclone's `ddsperf ping`/`pong` (also with 4 and 11 pongs: the raw floor of hearing n - 1
//     peers), swarmtrack_cyclone_raw (our Consensus type and QoS on Cyclone without our transport)
//     and swarmtrack_fastdds_raw (the same on Fast DDS). Every figure is a full round trip: ddsperf
//     prints half of it (ddsperf.c, process_pong: `(tnow - source_timestamp) / 2`, the pong writing
//     with the ping's timestamp), so its figures are doubled here.
//     Wake-up modes: our readers wake an application thread per sample (or per round), as a
//     waitset does; ddsperf's default "listener" mode answers from Cyclone's receive thread instead.
//     The comparison of our transport with its vendor is in the same mode: Fast DDS against
//     swarmtrack_fastdds_raw (a WaitSet), Cyclone against ddsperf's waitset mode.
//  2. Consensus rounds among n processes (`probe round`): each writes its packet of round r over
//     the transport (the estimator's consensus QoS, validation and radio-range path), waits for
//     the n - 1 packets of round r and goes on. Per round and process: own write -> last peer
//     packet (what the estimator records), and from the send stamps the part after the last of
//     the n writes (no skew) and the slowest one-way delivery. Median and p99 over every process
//     and round after the warm-up, beside the vendor's raw round trip (ratio = round / raw RTT;
//     mixed: against the slower vendor's floor).
//
//   swarmtrack_dds_latency [--samples N] [--rounds R] [--sizes 5,12]
//                          [--vendors fastdds,cyclonedds,mixed] [--json FILE] [--probe PATH]
//                          [--raw PATH] [--domain D] [--strict]
//   --samples 0 skips the round trips, --rounds 0 the rounds; --vendors selects the round trips too.
//   --strict: exit 1 unless, in this one run, our transport's round trip (median) is at most 1.5x
//   the vendor's raw one in the same wake-up mode, per vendor measured (kMaxRawRatio), and every
//   consensus-round case completed without a retry.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"
#include "swarmtrack/report/report.h"
#include "swarmtrack/transport/transport.h"

namespace st = swarmtrack::transport;
using namespace std::chrono_literals;

namespace {

/// --strict: our transport's round trip over the vendor's raw one in the same wake-up mode (issue 11).
constexpr double kMaxRawRatio = 1.5;

using swarmtrack::report::Percentile;
using swarmtrack::report::SplitList;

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
  s.ok = true;
  s.samples = us.size();
  s.median_us = Percentile(us, 50);
  s.p99_us = Percentile(us, 99);
  return s;
}

Stats PingPong(st::Vendor vendor, const std::string& probe, std::uint32_t domain, int samples) {
  const std::string name = std::string("swarmtrack ") + st::ToString(vendor);
  const std::string prefix = "bench" + std::to_string(getpid()) + "/";
  swarmtrack::test::Child echo({probe, "echo", "--vendor", st::ToString(vendor), "--domain",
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
/// `mode` "listener" (ddsperf's default: the answer is written from the receive thread) or
/// "waitset" (an application thread is woken per sample, as our readers do).
Stats DdsPerf(std::uint32_t domain, int seconds, int pongs, const std::string& mode = "listener") {
  Stats s;
  s.name = (pongs == 1 ? std::string("ddsperf ping/pong ") : "ddsperf ping, " + std::to_string(pongs) + " pongs, ") +
           mode + " (raw Cyclone)";
  if (access("/usr/bin/ddsperf", X_OK) != 0) {
    s.note = "ddsperf not found";
    return s;
  }
  st::TransportOptions o;
  setenv("CYCLONEDDS_URI", st::CycloneConfigXml(o).c_str(), 1);
  const std::string dom = std::to_string(domain);
  const std::string dur = std::to_string(seconds);
  std::vector<std::unique_ptr<swarmtrack::test::Child>> pong;
  for (int i = 0; i < pongs; ++i) {
    pong.push_back(std::make_unique<swarmtrack::test::Child>(
        std::vector<std::string>{"/usr/bin/ddsperf", "-i", dom, "-D", std::to_string(seconds + 5), "pong", mode}));
  }
  swarmtrack::test::Child ping({"/usr/bin/ddsperf", "-i", dom, "-D", dur, "ping", "size", "320", mode});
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
    // ddsperf reports half the round trip (see the top of this file): doubled to a round trip.
    s.median_us = std::max(s.median_us, 2.0 * std::stod(m[2]));
    s.p99_us = std::max(s.p99_us, 2.0 * std::stod(m[3]));
    s.samples += std::stoul(m[4]);
  }
  ping.Terminate();
  for (auto& c : pong) c->Terminate();
  if (!s.ok) s.note = "no ddsperf report";
  else if (pongs > 1) s.note = "slowest pong; samples summed over pongs";
  return s;
}

/// A raw ping / pong pair without our transport (swarmtrack_fastdds_raw, swarmtrack_cyclone_raw:
/// "ping" prints "RTT median p99 count"); `extra` is passed to both (e.g. the wake-up mode).
Stats RawPingPong(const std::string& name, const std::string& raw, std::uint32_t domain, int samples,
                  const std::vector<std::string>& extra = {}) {
  Stats s;
  s.name = name;
  if (access(raw.c_str(), X_OK) != 0) {
    s.note = raw + " not found";
    return s;
  }
  const std::string dom = std::to_string(domain);
  std::vector<std::string> pong_argv{raw, "pong", "--domain", dom, "--seconds", "300"};
  std::vector<std::string> ping_argv{raw, "ping", "--domain", dom, "--samples", std::to_string(samples)};
  pong_argv.insert(pong_argv.end(), extra.begin(), extra.end());
  ping_argv.insert(ping_argv.end(), extra.begin(), extra.end());
  swarmtrack::test::Child pong(pong_argv);
  swarmtrack::test::Child ping(ping_argv);
  const std::string line = ping.ReadLine(std::chrono::seconds(120));
  ping.Terminate();
  pong.Terminate();
  std::istringstream in(line);
  std::string tag;
  if (!(in >> tag >> s.median_us >> s.p99_us >> s.samples) || tag != "RTT") {
    s.note = "no result";
    return s;
  }
  s.ok = true;
  return s;
}

/// Udp InDatagrams of /proc/net/snmp (host-wide; 0 when unreadable).
std::uint64_t UdpInDatagrams() {
  std::ifstream f("/proc/net/snmp");
  std::string header, values;
  while (std::getline(f, header) && std::getline(f, values)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    std::istringstream h(header), v(values);
    std::string name, value;
    while (h >> name && v >> value) {
      if (name == "InDatagrams") return std::stoull(value);
    }
  }
  return 0;
}

struct RoundStats {
  std::string vendor;  ///< fastdds, cyclonedds or mixed
  std::size_t n = 0;
  bool ok = false;
  std::size_t samples = 0;  ///< rounds x processes after the warm-up
  double median_us = 0, p99_us = 0;                  ///< own write -> last peer packet
  double last_median_us = 0, last_p99_us = 0;        ///< last write of the round -> last peer packet
  double one_way_median_us = 0, one_way_p99_us = 0;  ///< slowest peer: its write -> taken here
  double wall_s = 0;                                 ///< the whole run, rounds only
  double cpu_us_per_round = 0;     ///< CPU time of all n processes per round (both cores: wall x 2 at most)
  double switches_per_round = 0;   ///< context switches of all n processes per round
  double datagrams_per_round = 0;  ///< UDP datagrams received on this host per round (any process)
  std::string floor;                                 ///< name of the raw round trip compared with
  double floor_median_us = 0, floor_p99_us = 0;
  std::string note;
};

/// n `probe round` processes (vendors alternate for "mixed"), `rounds` rounds each; the first
/// `warmup` rounds (discovery just finished, caches cold) are not counted.
RoundStats Rounds(const std::string& vendor, std::size_t n, const std::string& probe, std::uint32_t domain,
                  std::uint64_t rounds, std::uint64_t warmup) {
  RoundStats r;
  r.vendor = vendor;
  r.n = n;
  const std::string prefix = "round" + std::to_string(getpid()) + "_" + vendor + std::to_string(n) + "/";
  const std::string dir = "/tmp/swarmtrack_rounds_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  std::vector<std::unique_ptr<swarmtrack::test::Child>> procs;
  std::vector<std::string> files;
  for (std::size_t i = 0; i < n; ++i) {
    const char* v = vendor == "mixed" ? (i % 2 == 0 ? "fastdds" : "cyclonedds") : vendor.c_str();
    files.push_back(dir + "/" + vendor + "-" + std::to_string(n) + "-" + std::to_string(i) + ".txt");
    procs.push_back(std::make_unique<swarmtrack::test::Child>(std::vector<std::string>{
        probe, "round", "--vendor", v, "--domain", std::to_string(domain), "--prefix", prefix, "--id",
        std::to_string(i), "--expect", std::to_string(n), "--rounds", std::to_string(rounds + warmup), "--out",
        files.back(), "--timeout-s", "60"}));
  }
  const auto fail = [&](const std::string& why) {
    r.note = why;
    for (auto& p : procs) p->Terminate();
    return r;
  };
  for (auto& p : procs) {
    if (p->ReadLine(std::chrono::seconds(90)) != "READY") return fail("a process did not match");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t udp0 = UdpInDatagrams();
  double cpu_us = 0, switches = 0;
  for (auto& p : procs) {
    const std::string l = p->ReadLine(std::chrono::seconds(300));
    if (l.rfind("DONE", 0) != 0) return fail("a process failed: " + l);
    std::istringstream in(l.substr(4));
    double done = 0, c = 0, sw = 0;
    in >> done >> c >> sw;
    cpu_us += c;
    switches += sw;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double total_rounds = static_cast<double>(rounds + warmup);
  r.cpu_us_per_round = cpu_us / total_rounds;
  r.switches_per_round = switches / total_rounds;
  r.datagrams_per_round = static_cast<double>(UdpInDatagrams() - udp0) / total_rounds;
  for (auto& p : procs) p->Terminate();
  std::vector<double> own, last, one_way;
  for (const auto& f : files) {
    std::ifstream in(f);
    std::uint64_t round = 0;
    double a = 0, b = 0, c = 0;
    while (in >> round >> a >> b >> c) {
      if (round < warmup) continue;
      own.push_back(a);
      last.push_back(b);
      one_way.push_back(c);
    }
  }
  std::filesystem::remove_all(dir);
  if (own.empty()) {
    r.note = "no samples";
    return r;
  }
  r.ok = true;
  r.samples = own.size();
  r.median_us = Percentile(own, 50);
  r.p99_us = Percentile(own, 99);
  r.last_median_us = Percentile(last, 50);
  r.last_p99_us = Percentile(last, 99);
  r.one_way_median_us = Percentile(one_way, 50);
  r.one_way_p99_us = Percentile(one_way, 99);
  return r;
}

std::string Json(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000;
  std::uint64_t rounds = 2000;
  std::string json;
  std::string probe = SWARMTRACK_PROBE_PATH;
  std::string raw = SWARMTRACK_FASTDDS_RAW_PATH;
  std::string cyclone_raw_path = SWARMTRACK_CYCLONE_RAW_PATH;
  bool strict = false;
  std::uint32_t domain = 81;
  std::vector<std::string> sizes{"5", "12"};
  std::vector<std::string> vendors{"fastdds", "cyclonedds", "mixed"};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("usage: %s [--samples N] [--rounds R] [--sizes 5,12] [--vendors fastdds,cyclonedds,mixed]\n"
                  "          [--json FILE] [--probe PATH] [--raw PATH] [--domain D] [--strict]\n"
                  "Round trips of our transport and of the raw vendors, and consensus rounds of n probes.\n"
                  "--strict: exit 1 unless ours / raw (median, same wake-up mode) <= %.1f per vendor and every\n"
                  "round case completed without a retry.\n",
                  argv[0], kMaxRawRatio);
      return 0;
    }
  }
  // --strict is the only flag without a value: take it out before the option-value pairs.
  std::vector<char*> args{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--strict") == 0) strict = true;
    else args.push_back(argv[i]);
  }
  argc = static_cast<int>(args.size());
  argv = args.data();
  if (argc % 2 == 0) {  // option-value pairs only
    std::fprintf(stderr, "%s: option %s needs a value\n", argv[0], argv[argc - 1]);
    return 2;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--samples") samples = std::stoi(argv[i + 1]);
    else if (k == "--rounds") rounds = std::stoull(argv[i + 1]);
    else if (k == "--sizes") sizes = SplitList(argv[i + 1]);
    else if (k == "--vendors") vendors = SplitList(argv[i + 1]);
    else if (k == "--json") json = argv[i + 1];
    else if (k == "--probe") probe = argv[i + 1];
    else if (k == "--raw") raw = argv[i + 1];
    else if (k == "--domain") domain = static_cast<std::uint32_t>(std::stoul(argv[i + 1]));
    else {
      std::fprintf(stderr, "%s: unknown option %s\n", argv[0], k.c_str());
      return 2;
    }
  }
  if (domain + 6 + 2 * sizes.size() * vendors.size() > 232) {  // each round case may need a retry
    std::fprintf(stderr, "%s: --domain too large (this run needs the domains after it too)\n", argv[0]);
    return 2;
  }
  std::vector<Stats> all;
  Stats fast_raw, cyclone_raw;  // the raw round trips in our readers' wake-up mode
  struct Versus {
    std::string vendor;
    Stats ours, raw;
  };
  std::vector<Versus> versus;  // ours beside its vendor's raw round trip, measured in this run
  const auto wanted = [&](const char* v) { return std::find(vendors.begin(), vendors.end(), v) != vendors.end(); };
  // Ours and the raw one alternate (kReps blocks each, samples / kReps round trips a block) and the
  // median of the block medians is reported: on a shared host the load drifts within seconds, and
  // a ratio of two figures taken a minute apart measured the drift more than the transport.
  constexpr int kReps = 3;
  const auto alternate = [&](const std::function<Stats()>& ours_fn, const std::function<Stats()>& raw_fn) {
    std::vector<Stats> a, b;
    for (int i = 0; i < kReps; ++i) {
      a.push_back(ours_fn());
      b.push_back(raw_fn());
    }
    const auto mid = [](std::vector<Stats> v) {
      Stats out = v.front();
      std::vector<double> med, p99;
      std::size_t n = 0;
      for (const auto& x : v) {
        if (!x.ok) return x;  // a failed block fails the figure
        med.push_back(x.median_us);
        p99.push_back(x.p99_us);
        n += x.samples;
      }
      out.median_us = Percentile(med, 50);
      out.p99_us = Percentile(p99, 50);
      out.samples = n;
      out.note = (out.note.empty() ? "" : out.note + "; ") + "median of " + std::to_string(v.size()) + " alternating blocks";
      return out;
    };
    return std::make_pair(mid(a), mid(b));
  };
  const int block = std::max(1, samples / kReps);
  if (samples > 0) {
    if (wanted("fastdds")) {
      auto [ours, raw_rt] = alternate([&] { return PingPong(st::Vendor::kFastDds, probe, domain, block); },
                                      [&] { return RawPingPong("fastdds raw ping/pong (no transport)", raw,
                                                               domain + 5, block); });
      fast_raw = raw_rt;
      all.push_back(ours);
      all.push_back(fast_raw);
      versus.push_back({"fastdds", ours, fast_raw});
    }
    if (wanted("cyclonedds")) {
      auto [ours, raw_rt] = alternate([&] { return PingPong(st::Vendor::kCycloneDds, probe, domain + 1, block); },
                                      [&] { return DdsPerf(domain + 2, 2, 1, "waitset"); });
      cyclone_raw = raw_rt;
      all.push_back(ours);
      all.push_back(cyclone_raw);
      all.push_back(DdsPerf(domain + 2, 3, 1));
      // Our payload and QoS without our transport, both modes (the XML ours uses, as for ddsperf).
      st::TransportOptions o;
      setenv("CYCLONEDDS_URI", st::CycloneConfigXml(o).c_str(), 1);
      all.push_back(RawPingPong("cyclone raw ping/pong waitset (Consensus)", cyclone_raw_path, domain + 2, samples,
                                {"--mode", "waitset"}));
      all.push_back(RawPingPong("cyclone raw ping/pong listener (Consensus)", cyclone_raw_path, domain + 2, samples,
                                {"--mode", "listener"}));
      versus.push_back({"cyclonedds", ours, cyclone_raw});
      // The raw floor of a consensus round among 5 and 12 vehicles (one process hears n - 1 answers).
      all.push_back(DdsPerf(domain + 3, 3, 4, "waitset"));
      all.push_back(DdsPerf(domain + 4, 3, 11, "waitset"));
    }
  }
  std::vector<RoundStats> round_stats;
  if (rounds > 0) {
    std::uint32_t d = domain + 6;
    for (const auto& v : vendors) {
      for (const auto& n : sizes) {
        const std::uint64_t warmup = std::min<std::uint64_t>(200, rounds / 5 + 1);
        RoundStats r = Rounds(v, std::stoul(n), probe, d++, rounds, warmup);
        if (!r.ok) {
          // Mixed vendors lose a packet for good now and then in the first rounds (seen before and
          // after WaitFor, never with one vendor): one more try, noted.
          const std::string first = r.note;
          r = Rounds(v, std::stoul(n), probe, d++, rounds, warmup);
          r.note = "retried after: " + first + (r.note.empty() ? "" : "; " + r.note);
        }
        const Stats& floor = v == "fastdds" ? fast_raw
                             : v == "cyclonedds" ? cyclone_raw
                             : (fast_raw.median_us >= cyclone_raw.median_us ? fast_raw : cyclone_raw);
        if (floor.ok) {
          r.floor = floor.name;
          r.floor_median_us = floor.median_us;
          r.floor_p99_us = floor.p99_us;
        }
        round_stats.push_back(r);
      }
    }
  }

  if (!all.empty()) {
    std::printf("%-46s %8s %12s %12s  %s\n", "round trip (ConsensusPacket)", "samples", "median_us", "p99_us",
                "note");
  }
  for (const auto& s : all) {
    std::printf("%-46s %8zu %12.1f %12.1f  %s\n", s.name.c_str(), s.samples, s.median_us, s.p99_us,
                s.ok ? s.note.c_str() : ("FAILED " + s.note).c_str());
  }
  for (const auto& v : versus) {
    std::printf("ours / raw, same wake-up mode (%s): %.2f median, %.2f p99 (%s)\n", v.vendor.c_str(),
                v.raw.median_us > 0 ? v.ours.median_us / v.raw.median_us : 0.0,
                v.raw.p99_us > 0 ? v.ours.p99_us / v.raw.p99_us : 0.0, v.raw.name.c_str());
  }
  if (!all.empty()) {
    std::printf("(round trips in full; ddsperf prints half of one, its figures are doubled here)\n");
  }
  if (!round_stats.empty()) {
    std::printf("\n%-17s %6s %8s %8s %8s %8s %8s %8s %6s %6s %7s %5s %5s  %s\n", "consensus round", "samples",
                "med_us", "p99_us", "last_med", "last_p99", "1way_med", "1way_p99", "x_med", "x_p99", "cpu_us", "csw",
                "udp", "note");
  }
  for (const auto& r : round_stats) {
    const std::string name = r.vendor + " n=" + std::to_string(r.n);
    const double xm = r.floor_median_us > 0 ? r.median_us / r.floor_median_us : 0.0;
    const double xp = r.floor_p99_us > 0 ? r.p99_us / r.floor_p99_us : 0.0;
    std::printf("%-17s %6zu %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %6.2f %6.2f %7.0f %5.0f %5.0f  %s\n", name.c_str(),
                r.samples, r.median_us, r.p99_us, r.last_median_us, r.last_p99_us, r.one_way_median_us,
                r.one_way_p99_us, xm, xp, r.cpu_us_per_round, r.switches_per_round, r.datagrams_per_round,
                r.ok ? r.note.c_str() : ("FAILED " + r.note).c_str());
  }
  if (!round_stats.empty()) {
    std::printf("(med/p99: own write -> last peer packet; last: after the last of the n writes; 1way: slowest\n"
                " peer write -> taken; x: med and p99 over the vendor's raw round trip, mixed: the slower one;\n"
                " per round, all n processes: cpu_us CPU time, csw context switches, udp datagrams received)\n");
  }
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\"benchmark\":\"dds_round_trip\",\"payload\":\"ConsensusPacket\",\"results\":[";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const auto& s = all[i];
      f << (i ? "," : "") << "{\"name\":" << Json(s.name) << ",\"ok\":" << (s.ok ? "true" : "false")
        << ",\"samples\":" << s.samples << ",\"median_us\":" << s.median_us << ",\"p99_us\":" << s.p99_us
        << ",\"note\":" << Json(s.note) << "}";
    }
    f << "],\"versus_raw\":[";
    for (std::size_t i = 0; i < versus.size(); ++i) {
      const auto& v = versus[i];
      f << (i ? "," : "") << "{\"vendor\":" << Json(v.vendor) << ",\"ours_median_us\":" << v.ours.median_us
        << ",\"raw\":" << Json(v.raw.name) << ",\"raw_median_us\":" << v.raw.median_us
        << ",\"ratio_median\":" << (v.raw.median_us > 0 ? v.ours.median_us / v.raw.median_us : 0.0)
        << ",\"ratio_p99\":" << (v.raw.p99_us > 0 ? v.ours.p99_us / v.raw.p99_us : 0.0)
        << ",\"max_ratio\":" << kMaxRawRatio << "}";
    }
    f << "],\"rounds\":[";
    for (std::size_t i = 0; i < round_stats.size(); ++i) {
      const auto& r = round_stats[i];
      f << (i ? "," : "") << "{\"vendor\":" << Json(r.vendor) << ",\"n\":" << r.n
        << ",\"ok\":" << (r.ok ? "true" : "false") << ",\"samples\":" << r.samples
        << ",\"median_us\":" << r.median_us << ",\"p99_us\":" << r.p99_us
        << ",\"after_last_write_median_us\":" << r.last_median_us
        << ",\"after_last_write_p99_us\":" << r.last_p99_us << ",\"one_way_median_us\":" << r.one_way_median_us
        << ",\"one_way_p99_us\":" << r.one_way_p99_us << ",\"wall_s\":" << r.wall_s
        << ",\"cpu_us_per_round\":" << r.cpu_us_per_round << ",\"switches_per_round\":" << r.switches_per_round
        << ",\"udp_datagrams_per_round\":" << r.datagrams_per_round
        << ",\"floor\":" << Json(r.floor) << ",\"floor_median_us\":" << r.floor_median_us
        << ",\"floor_p99_us\":" << r.floor_p99_us
        << ",\"ratio_median\":" << (r.floor_median_us > 0 ? r.median_us / r.floor_median_us : 0.0)
        << ",\"ratio_p99\":" << (r.floor_p99_us > 0 ? r.p99_us / r.floor_p99_us : 0.0)
        << ",\"note\":" << Json(r.note) << "}";
    }
    f << "]}\n";
  }
  const bool rtt_ok = std::all_of(versus.begin(), versus.end(), [](const Versus& v) { return v.ours.ok; });
  const bool rounds_ok = std::all_of(round_stats.begin(), round_stats.end(), [](const RoundStats& r) { return r.ok; });
  if (!strict) return rtt_ok && rounds_ok ? 0 : 1;
  bool pass = rtt_ok && rounds_ok;
  for (const auto& v : versus) {
    const double ratio = v.raw.ok && v.raw.median_us > 0 ? v.ours.median_us / v.raw.median_us : 0.0;
    const bool ok = v.ours.ok && v.raw.ok && ratio <= kMaxRawRatio;
    std::printf("strict: %s round trip %.1f us / raw %.1f us (%s) = %.2f (<= %.1f): %s\n", v.vendor.c_str(),
                v.ours.median_us, v.raw.median_us, v.raw.name.c_str(), ratio, kMaxRawRatio, ok ? "ok" : "FAILED");
    pass = pass && ok;
  }
  for (const auto& r : round_stats) {
    const bool ok = r.ok && r.note.rfind("retried", 0) != 0;
    std::printf("strict: rounds %s n=%zu complete at the first try: %s\n", r.vendor.c_str(), r.n, ok ? "ok" : "FAILED");
    pass = pass && ok;
  }
  return pass ? 0 : 1;
}
