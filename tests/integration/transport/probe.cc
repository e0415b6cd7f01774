// swarmtrack_transport_probe: helper process for the transport integration tests and benchmarks.
//
//   probe echo     --vendor V --domain D [--prefix P] [--timeout-s S]
//       reads every message type on "<P>req/<topic>" and writes each sample back on "<P>rep/<topic>"
//       until SIGTERM/SIGINT or the timeout. Prints "READY" once its endpoints exist.
//   probe discover --vendor V --domain D [--prefix P] --expect N [--timeout-s S]
//       creates a VehicleState writer and reader and waits until each matched N endpoints (itself
//       included); prints "DISCOVERED <ms>" (or "TIMEOUT <readers> <writers>") and then stays
//       alive until SIGTERM/SIGINT, so that the others can finish discovering it.
//   probe round    --vendor V --domain D [--prefix P] --id I --expect N --rounds R --out FILE
//       one of N processes doing R consensus rounds on the real consensus topic (the estimator's
//       QoS, validation and radio-range path): write own packet of round r, wait for the N - 1
//       packets of round r, go on. Writes one line per round to FILE (see Round()); prints
//       "READY" once matched and "DONE <rounds> <cpu_us> <switches>" (CPU time and context
//       switches of this process during the rounds) or "FAILED <why>" at the end. Round 0 starts
//       only after the start barrier (StartBarrier): every process has seen every writer matched.
//       Diagnosis: SWARMTRACK_PROBE_WAKE_EACH=1 wakes on every sample, SWARMTRACK_PROBE_SETTLE_MS
//       holds round 0 back after the match, SWARMTRACK_PROBE_SHM=1 turns Fast DDS SHM on.
// Exit status: 0 success, 1 failure, 2 usage.

#include <sys/resource.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "swarmtrack/transport/transport.h"

namespace st = swarmtrack::transport;
using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int /*sig*/) { g_stop.store(true); }

struct Args {
  std::string mode;
  st::Vendor vendor = st::Vendor::kCycloneDds;
  std::uint32_t domain = 0;
  std::string prefix;
  std::size_t expect = 0;
  double timeout_s = 60.0;
  std::uint32_t id = 0;
  std::uint64_t rounds = 0;
  std::string out;
};

bool Parse(int argc, char** argv, Args* a) {
  if (argc < 2 || argc % 2 != 0) return false;  // the mode, then option-value pairs
  a->mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const std::string v = argv[i + 1];
    if (k == "--vendor") {
      const std::optional<st::Vendor> parsed = st::ParseVendor(v);
      if (!parsed) return false;
      a->vendor = *parsed;
    } else if (k == "--domain") {
      a->domain = static_cast<std::uint32_t>(std::stoul(v));
    } else if (k == "--prefix") {
      a->prefix = v;
    } else if (k == "--expect") {
      a->expect = std::stoul(v);
    } else if (k == "--timeout-s") {
      a->timeout_s = std::stod(v);
    } else if (k == "--id") {
      a->id = static_cast<std::uint32_t>(std::stoul(v));
    } else if (k == "--rounds") {
      a->rounds = std::stoull(v);
    } else if (k == "--out") {
      a->out = v;
    } else {
      return false;
    }
  }
  return true;
}

template <typename T>
bool SetupEcho(st::Transport& t, std::vector<std::thread>& threads, std::atomic<int>& failures,
               std::chrono::steady_clock::time_point deadline) {
  st::EndpointOptions in;
  in.topic = "req/" + std::string(st::MessageTraits<T>::kTopic);
  st::EndpointOptions out;
  out.topic = "rep/" + std::string(st::MessageTraits<T>::kTopic);
  auto r = t.CreateReader<T>(in);
  auto w = t.CreateWriter<T>(out);
  if (!r.ok() || !w.ok()) {
    std::fprintf(stderr, "probe: %s\n", (!r.ok() ? r.error() : w.error()).ToString().c_str());
    return false;
  }
  threads.emplace_back([reader = std::move(r).value(), writer = std::move(w).value(), &failures,
                        deadline]() mutable {
    while (!g_stop.load() && std::chrono::steady_clock::now() < deadline) {
      auto got = reader->WaitTake(100ms);
      if (!got.ok()) {
        std::fprintf(stderr, "probe: %s\n", got.error().ToString().c_str());
        ++failures;
        return;
      }
      for (const auto& s : got.value()) {
        if (st::Status ws = writer->Write(s); !ws.ok()) {
          std::fprintf(stderr, "probe: %s\n", ws.error().ToString().c_str());
          ++failures;
        }
      }
    }
  });
  return true;
}

int Echo(st::Transport& t, const Args& a) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                             std::chrono::duration<double>(a.timeout_s));
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  const bool ok = SetupEcho<st::VehicleStatePacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::GroundTruthPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::ObservationPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::ConsensusPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::TargetEstimatePacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::SetpointPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::HeartbeatPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::ClockTickPacket>(t, threads, failures, deadline) &&
                  SetupEcho<st::StepDonePacket>(t, threads, failures, deadline);
  if (!ok) g_stop.store(true);
  std::printf("READY\n");
  std::fflush(stdout);
  for (auto& th : threads) th.join();
  return ok && failures.load() == 0 ? 0 : 1;
}

int Discover(st::Transport& t, const Args& a) {
  const auto t0 = std::chrono::steady_clock::now();
  auto w = t.CreateWriter<st::VehicleStatePacket>();
  auto r = t.CreateReader<st::VehicleStatePacket>();
  if (!w.ok() || !r.ok()) {
    std::fprintf(stderr, "probe: %s\n", (!w.ok() ? w.error() : r.error()).ToString().c_str());
    return 1;
  }
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(a.timeout_s));
  auto rw = (*w)->WaitForReaders(a.expect, timeout);
  auto wr = (*r)->WaitForWriters(a.expect, timeout - (std::chrono::steady_clock::now() - t0));
  const bool ok = rw.ok() && rw.value() && wr.ok() && wr.value();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (ok) {
    std::printf("DISCOVERED %.1f\n", ms);
  } else {
    std::printf("TIMEOUT %zu %zu\n", (*w)->MatchedReaders().ok() ? (*w)->MatchedReaders().value() : 0U,
                (*r)->MatchedWriters().ok() ? (*r)->MatchedWriters().value() : 0U);
  }
  std::fflush(stdout);
  // Stay visible until told to go, so the others can finish discovering us.
  while (!g_stop.load()) {
    if (!(*r)->Wait(200ms).ok()) break;
    (void)(*r)->Take();
  }
  return ok ? 0 : 1;
}

/// CLOCK_MONOTONIC in ns: the clock every process of this host shares (steady_clock on Linux), so a
/// stamp written by one process can be compared with another's arrival time.
std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// CPU time (user + system) in us and context switches (voluntary + involuntary) of this process.
std::pair<double, long> CpuAndSwitches() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto us = [](const timeval& t) { return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_usec); };
  return {us(u.ru_utime) + us(u.ru_stime), u.ru_nvcsw + u.ru_nivcsw};
}

/// The start of the rounds, as the world's handshake is for the services: a process's own matches
/// (its writer matched N readers, its reader N writers) say nothing about whether the *remote*
/// readers have matched its writer yet. Discovery matches each direction independently, and a
/// Fast DDS reader that matched a Cyclone writer only after that writer's first samples went out
/// lost one of them for good (mixed 12-process rounds failed with "9 of 11 peers" at round 1 on
/// a quiet host; never once every reader had matched: README, "Consensus rounds"). So each process
/// announces "my reader matched every writer" (a StepDone on "<prefix>start/...", reliable and
/// transient-local: a reader that matches later still gets it) and starts round 0 only when it has
/// heard that from all N - 1 others: then every reader matched every writer before anyone writes.
/// `w` and `r` are the barrier's endpoints, created here and kept by the caller for as long as a
/// peer may still be waiting for our announcement.
bool StartBarrier(st::Transport& t, const Args& a, std::chrono::nanoseconds timeout,
                  std::unique_ptr<st::Writer<st::StepDonePacket>>* w, std::unique_ptr<st::Reader<st::StepDonePacket>>* r,
                  std::string* why) {
  const std::string topic = "start/" + std::string(st::MessageTraits<st::StepDonePacket>::kTopic);
  auto cw = t.CreateWriter<st::StepDonePacket>({.topic = topic, .qos = std::nullopt, .ignore_own_participant = false});
  auto cr = t.CreateReader<st::StepDonePacket>({.topic = topic, .qos = std::nullopt, .ignore_own_participant = true});
  if (!cw.ok() || !cr.ok()) {
    *why = (!cw.ok() ? cw.error() : cr.error()).ToString();
    return false;
  }
  *w = std::move(cw).value();
  *r = std::move(cr).value();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // The announcement's own readers first, so it is not written before they exist (transient-local
  // covers a reader matched later; this only avoids relying on it).
  if (auto m = (*w)->WaitForReaders(a.expect, timeout); !m.ok() || !m.value()) {
    *why = "the start topic's readers did not match";
    return false;
  }
  st::StepDonePacket ready;
  ready.header.sender = a.id;
  ready.header.sequence = 1;
  ready.vehicle = a.id;
  ready.process = st::ProcessKind::kTool;
  ready.step = 0;
  if (st::Status ws = (*w)->Write(ready); !ws.ok()) {
    *why = ws.error().ToString();
    return false;
  }
  std::vector<bool> heard(a.expect, false);
  heard[a.id] = true;
  std::size_t missing = a.expect - 1;
  while (missing > 0) {
    if (std::chrono::steady_clock::now() > deadline || g_stop.load()) {
      *why = std::to_string(missing) + " of " + std::to_string(a.expect - 1) + " peers never announced their match";
      return false;
    }
    auto got = (*r)->WaitTake(std::chrono::milliseconds(100));
    if (!got.ok()) {
      *why = got.error().ToString();
      return false;
    }
    for (const auto& d : got.value()) {
      if (d.vehicle < a.expect && !heard[d.vehicle]) {
        heard[d.vehicle] = true;
        --missing;
      }
    }
  }
  return true;
}

/// One process of the consensus-round benchmark. The reader is set up as the estimator's (default
/// consensus QoS, own participant ignored, protocol validation plus a per-sender "round only grows"
/// check, radio range with every peer in range), so the measured path is the services' one.
/// Per round r, one line "r own_us last_us one_way_us":
///   own_us     own write -> all N - 1 peer packets of round r taken (what the estimator records:
///              includes the skew of peers that started the round later),
///   last_us    the latest write of round r among all N (own included; from the send stamps) -> that
///              same moment: the part the transport had to deliver after everyone had written,
///   one_way_us the slowest peer packet's write -> its take (a one-way delivery incl. the wake-up).
int Round(st::Transport& t, const Args& a) {
  const std::size_t n = a.expect;
  if (n < 2 || a.id >= n || a.rounds == 0 || a.out.empty()) {
    std::printf("FAILED bad arguments\n");
    return 2;
  }
  auto w = t.CreateWriter<st::ConsensusPacket>();
  auto r = t.CreateReader<st::ConsensusPacket>({.topic = std::nullopt, .qos = std::nullopt, .ignore_own_participant = true});
  if (!w.ok() || !r.ok()) {
    std::printf("FAILED %s\n", (!w.ok() ? w.error() : r.error()).ToString().c_str());
    return 1;
  }
  auto& writer = **w;
  auto& reader = **r;
  const swarmtrack::Vec3 own(static_cast<double>(a.id), 0.0, 0.0);
  auto range = std::make_shared<st::RadioRange>(1.0e4, own);
  std::uint64_t current = 0;
  std::vector<std::uint64_t> last_round(n, 0);  // per sender: 1 + newest round accepted
  reader.SetValidator([&](const st::ConsensusPacket& p, std::string* why) {
    if (!swarmtrack::protocol::IsValid(p, why)) return false;
    if (p.header.sender >= n || p.header.sender == a.id) return (*why = "unknown or own sender", false);
    if (p.step + 1 < current || p.step > current + 1) return (*why = "round outside the window", false);
    if (p.step + 1 <= last_round[p.header.sender]) return (*why = "replayed round", false);
    last_round[p.header.sender] = p.step + 1;
    return true;
  });
  reader.SetRadioRange(range);
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(a.timeout_s));
  auto mr = writer.WaitForReaders(n, timeout);
  auto mw = reader.WaitForWriters(n, timeout);
  if (!mr.ok() || !mr.value() || !mw.ok() || !mw.value()) {
    std::printf("FAILED no match\n");
    return 1;
  }
  std::printf("READY\n");
  std::fflush(stdout);
  std::unique_ptr<st::Writer<st::StepDonePacket>> start_writer;
  std::unique_ptr<st::Reader<st::StepDonePacket>> start_reader;
  if (std::string why; !StartBarrier(t, a, timeout, &start_writer, &start_reader, &why)) {
    std::printf("FAILED start barrier: %s\n", why.c_str());
    return 1;
  }
  if (const char* settle = std::getenv("SWARMTRACK_PROBE_SETTLE_MS"); settle != nullptr) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(settle)));  // diagnosis only
  }

  struct Arrival {
    std::int64_t stamp_ns;
    std::int64_t taken_ns;
  };
  std::vector<std::vector<Arrival>> by_round(2, std::vector<Arrival>());  // current, next round
  // SWARMTRACK_PROBE_WAKE_EACH=1: wake on every sample (for a before/after comparison in one run).
  const char* each = std::getenv("SWARMTRACK_PROBE_WAKE_EACH");
  const bool wake_each = each != nullptr && each[0] == '1';
  std::ofstream out(a.out);
  const auto [cpu0, switches0] = CpuAndSwitches();
  st::ConsensusPacket p;
  p.header.sender = a.id;
  p.exchange = swarmtrack::protocol::Exchange::kMeasurementWls;
  p.sender_position = own;
  p.degree = static_cast<std::uint16_t>(n - 1);
  p.mass_size = 29;  // the largest payload the estimator sends (hybrid consensus on information)
  for (std::size_t i = 0; i < p.mass_size; ++i) p.mass[i] = 1.0 + static_cast<double>(i);
  for (std::uint64_t round = 0; round < a.rounds && !g_stop.load(); ++round) {
    current = round;
    p.step = round;
    p.round = static_cast<std::uint8_t>(round & 0xFFU);
    p.header.sequence = round + 1;
    const std::int64_t t0 = MonotonicNs();
    p.header.stamp_ns = t0;
    p.send_mono_ns = t0;
    if (st::Status ws = writer.Write(p); !ws.ok()) {
      std::printf("FAILED %s\n", ws.error().ToString().c_str());
      return 1;
    }
    auto& mine = by_round[0];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (mine.size() < n - 1) {
      // Wake when the missing packets can all be there (one wake-up per round, as the estimator).
      auto got = reader.WaitTake(wake_each ? 1 : n - 1 - mine.size(), std::chrono::milliseconds(100));
      if (!got.ok()) {
        std::printf("FAILED %s\n", got.error().ToString().c_str());
        return 1;
      }
      const std::int64_t now = MonotonicNs();
      for (const auto& s : got.value()) {
        if (s.step == round) mine.push_back({s.send_mono_ns, now});
        else if (s.step == round + 1) by_round[1].push_back({s.send_mono_ns, now});
      }
      if (g_stop.load() || std::chrono::steady_clock::now() > deadline) {
        const st::LinkCounters c = reader.Total();
        std::string missing;
        for (std::size_t j = 0; j < n; ++j) {
          if (j != a.id && last_round[j] < round + 1) missing += " " + std::to_string(j);
        }
        std::printf("FAILED id %u round %llu: %zu of %zu peers, missing%s (received %llu, rejected %llu: %s)\n", a.id,
                    static_cast<unsigned long long>(round), mine.size(), n - 1, missing.c_str(),
                    static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.rejected),
                    reader.LastRejection().c_str());
        return 1;
      }
    }
    // Complete when this process knows it (as the estimator measures): packets of this round that
    // came early, with the last of the previous one, were taken before t0.
    const std::int64_t done = MonotonicNs();
    std::int64_t last_write = t0, one_way = 0;
    for (const auto& x : mine) {
      last_write = std::max(last_write, x.stamp_ns);
      one_way = std::max(one_way, x.taken_ns - x.stamp_ns);
    }
    out << round << ' ' << static_cast<double>(done - t0) / 1e3 << ' ' << static_cast<double>(done - last_write) / 1e3
        << ' ' << static_cast<double>(one_way) / 1e3 << '\n';
    by_round[0].swap(by_round[1]);
    by_round[1].clear();
  }
  const auto [cpu1, switches1] = CpuAndSwitches();
  out.close();
  std::printf("DONE %llu %.0f %ld\n", static_cast<unsigned long long>(a.rounds), cpu1 - cpu0, switches1 - switches0);
  std::fflush(stdout);
  // Stay until told to go: the slowest peer may still need our last packet's repair.
  while (!g_stop.load()) {
    if (!reader.Wait(200ms).ok()) break;
    (void)reader.Take();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: %s echo|discover|round --vendor fastdds|cyclonedds --domain D [--prefix P] "
                "[--expect N] [--timeout-s S] [--id I --rounds R --out FILE]\n"
                "Test and benchmark helper: echoes, discovers or runs consensus rounds over the transport.\n",
                argv[0]);
    return 0;
  }
  Args a;
  if (!Parse(argc, argv, &a) || (a.mode != "echo" && a.mode != "discover" && a.mode != "round")) {
    std::fprintf(stderr,
                 "usage: %s echo|discover|round --vendor fastdds|cyclonedds --domain D [--prefix P] "
                 "[--expect N] [--timeout-s S] [--id I --rounds R --out FILE]\n",
                 argv[0]);
    return 2;
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  st::TransportOptions o;
  o.domain_id = a.domain;
  o.topic_prefix = a.prefix;
  o.name = "probe-" + a.mode;
  if (const char* shm = std::getenv("SWARMTRACK_PROBE_SHM"); shm != nullptr && shm[0] == '1') {
    o.shared_memory = true;  // Fast DDS SHM as a measured option (the services keep it off)
  }
  auto t = st::MakeTransport(a.vendor, o);
  if (!t.ok()) {
    std::fprintf(stderr, "probe: %s\n", t.error().ToString().c_str());
    return 1;
  }
  if (a.mode == "round") return Round(**t, a);
  return a.mode == "echo" ? Echo(**t, a) : Discover(**t, a);
}
