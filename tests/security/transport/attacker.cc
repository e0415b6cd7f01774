// A hostile participant for security_test, in a process of its own (Cyclone DDS keeps one security
// context per domain and process, so an attacker must not share the test's process):
//
//   security_attacker --vendor V --domain D --prefix P [--dir DIR --role ROLE --partition P [--no-check]]
//
// Without --dir it has no credentials. It reads the consensus topic and writes forged consensus
// packets (sender 0) every 20 ms until SIGTERM. Prints "READY" once its endpoints exist (or "REFUSED
// <why>" if DDS Security refused them: it then has nothing to read or write with), and on SIGTERM
// "FINAL stolen=N" with N the genuine packets (sender 1) it read.

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "../../unit/transport/samples.h"
#include "swarmtrack/transport/transport.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnTerm(int /*sig*/) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using namespace swarmtrack::transport;
  std::string vendor_name, dir, role, partition, prefix;
  std::uint32_t domain = 0;
  bool check = true;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help") {
      std::printf(
          "usage: security_attacker --vendor V --domain D --prefix P [--dir DIR --role R --partition P "
          "[--no-check]]\n");
      return 0;
    }
    if (k == "--no-check") {
      check = false;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "security_attacker: %s needs a value\n", k.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (k == "--vendor")
      vendor_name = v;
    else if (k == "--domain")
      domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "--prefix")
      prefix = v;
    else if (k == "--dir")
      dir = v;
    else if (k == "--role")
      role = v;
    else if (k == "--partition")
      partition = v;
    else {
      std::fprintf(stderr, "security_attacker: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  Vendor vendor{};
  if (!ParseVendor(vendor_name, &vendor)) {
    std::fprintf(stderr, "security_attacker: --vendor: unknown '%s'\n", vendor_name.c_str());
    return 2;
  }
  std::signal(SIGTERM, OnTerm);
  TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  o.name = "attacker";
  if (!dir.empty()) {
    o.security = SecurityOptions{.files = SecurityFilesIn(dir, role, vendor),
                                 .writer_partition = partition,
                                 .bind_senders = true,
                                 .check_files = check};
  }
  std::size_t stolen = 0;
  auto t = MakeTransport(vendor, o);
  std::unique_ptr<Writer<ConsensusPacket>> w;
  std::unique_ptr<Reader<ConsensusPacket>> r;
  if (!t.ok()) {
    std::printf("REFUSED %s\n", t.error().ToString().c_str());
  } else {
    auto w1 = (*t)->CreateWriter<ConsensusPacket>();
    auto r1 = (*t)->CreateReader<ConsensusPacket>();
    if (w1.ok()) w = std::move(w1).value();
    if (r1.ok()) r = std::move(r1).value();
    if (!w && !r)
      std::printf("REFUSED endpoints: %s\n", w1.ok() ? r1.error().ToString().c_str() : w1.error().ToString().c_str());
    else
      std::printf("READY\n");
  }
  std::fflush(stdout);
  for (std::uint64_t k = 1; g_stop == 0; ++k) {
    if (w) (void)w->Write(swarmtrack::transport::testing::MakeConsensus(0, k));
    if (r) {
      auto got = r->WaitTake(std::chrono::milliseconds(20));
      if (got.ok()) {
        for (const auto& p : got.value()) stolen += p.header.sender == 1 ? 1 : 0;
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // pacing of the forged writes, not a sync
    }
  }
  std::printf("FINAL stolen=%zu\n", stolen);
  std::fflush(stdout);
  return 0;
}
