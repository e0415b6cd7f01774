// swarmtrack_transport_probe: helper process for the transport integration tests and benchmarks.
//
//   probe echo     --vendor V --domain D [--prefix P] [--timeout-s S]
//       reads every message type on "<P>req/<topic>" and writes each sample back on "<P>rep/<topic>"
//       until SIGTERM/SIGINT or the timeout. Prints "READY" once its endpoints exist.
//   probe discover --vendor V --domain D [--prefix P] --expect N [--timeout-s S]
//       creates a VehicleState writer and reader and waits until each matched N endpoints (itself
//       included); prints "DISCOVERED <ms>" (or "TIMEOUT <readers> <writers>") and then stays
//       alive until SIGTERM/SIGINT, so that the others can finish discovering it.
// Exit status: 0 success, 1 failure, 2 usage.

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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
};

bool Parse(int argc, char** argv, Args* a) {
  if (argc < 2) return false;
  a->mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const std::string v = argv[i + 1];
    if (k == "--vendor") {
      if (!st::ParseVendor(v, &a->vendor)) return false;
    } else if (k == "--domain") {
      a->domain = static_cast<std::uint32_t>(std::stoul(v));
    } else if (k == "--prefix") {
      a->prefix = v;
    } else if (k == "--expect") {
      a->expect = std::stoul(v);
    } else if (k == "--timeout-s") {
      a->timeout_s = std::stod(v);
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

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, &a) || (a.mode != "echo" && a.mode != "discover")) {
    std::fprintf(stderr,
                 "usage: %s echo|discover --vendor fastdds|cyclonedds --domain D [--prefix P] "
                 "[--expect N] [--timeout-s S]\n",
                 argv[0]);
    return 2;
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  st::TransportOptions o;
  o.domain_id = a.domain;
  o.topic_prefix = a.prefix;
  o.name = "probe-" + a.mode;
  auto t = st::MakeTransport(a.vendor, o);
  if (!t.ok()) {
    std::fprintf(stderr, "probe: %s\n", t.error().ToString().c_str());
    return 1;
  }
  return a.mode == "echo" ? Echo(**t, a) : Discover(**t, a);
}
