// A hostile participant for security_test, in a process of its own (Cyclone DDS keeps one security
// context per domain and process, so an attacker must not share the test's process):
//
//   security_attacker --vendor V --domain D --prefix P [--dir DIR --role ROLE --partition P [--no-check] [--no-crl]]
//                     [--sender S] [--count-sender C] [--peers A,B,...] [--marker]
//
// Without --dir it has no credentials. It reads the consensus topic and writes consensus packets
// claiming sender S (default 0: forged) every 20 ms until SIGTERM. Prints "READY" once every endpoint
// it asked for exists, else "REFUSED <why>" (DDS Security refused the participant or both endpoints),
// "REFUSED writer (reads only): <why>" or "REFUSED reader (writes only): <why>", "RECEIVED 20" once it has read 20
// packets of sender C (default 1), and on SIGTERM "FINAL stolen=N" with N the packets of sender C it read. --peers:
// unicast discovery peers (default loopback). --marker: every mass entry it writes is kWireMarker (wire_capture_test
// looks for those bytes on the wire). --no-write: a reader only. --no-crl: it ignores the directory's revocation list
// (a revoked identity does not honour its own revocation). It never counts its own samples.

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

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
  bool marker = false;
  bool no_write = false;
  bool no_crl = false;
  unsigned sender = 0, count_sender = 1;
  std::vector<std::string> peers;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help") {
      std::printf(
          "usage: security_attacker --vendor V --domain D --prefix P [--dir DIR --role R --partition P "
          "[--no-check] [--no-crl]] [--sender S] [--count-sender C] [--peers A,B,...] [--marker] [--no-write]\n");
      return 0;
    }
    if (k == "--no-check") {
      check = false;
      continue;
    }
    if (k == "--marker") {
      marker = true;
      continue;
    }
    if (k == "--no-write") {
      no_write = true;
      continue;
    }
    if (k == "--no-crl") {
      no_crl = true;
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
    else if (k == "--sender")
      sender = static_cast<unsigned>(std::stoul(v));
    else if (k == "--count-sender")
      count_sender = static_cast<unsigned>(std::stoul(v));
    else if (k == "--peers") {
      for (std::size_t from = 0; from <= v.size();) {
        const std::size_t to = std::min(v.find(',', from), v.size());
        if (to > from) peers.push_back(v.substr(from, to - from));
        from = to + 1;
      }
    } else {
      std::fprintf(stderr, "security_attacker: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const std::optional<Vendor> parsed_vendor = ParseVendor(vendor_name);
  if (!parsed_vendor) {
    std::fprintf(stderr, "security_attacker: --vendor: unknown '%s'\n", vendor_name.c_str());
    return 2;
  }
  const Vendor vendor = *parsed_vendor;
  std::signal(SIGTERM, OnTerm);
  TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  o.name = "attacker";
  if (!peers.empty()) o.peers = peers;
  if (!dir.empty()) {
    o.security = SecurityOptions{.files = SecurityFilesIn(dir, role, vendor),
                                 .writer_partition = partition,
                                 .bind_senders = true,
                                 .check_files = check};
    if (no_crl) o.security->files.identity_crl.clear();
  }
  std::size_t stolen = 0;
  auto t = MakeTransport(vendor, o);
  std::unique_ptr<Writer<ConsensusPacket>> w;
  std::unique_ptr<Reader<ConsensusPacket>> r;
  if (!t.ok()) {
    std::printf("REFUSED %s\n", t.error().ToString().c_str());
  } else {
    Result<std::unique_ptr<Writer<ConsensusPacket>>> w1 = MakeError(vendor, "--no-write", -1, "a reader only");
    if (!no_write) w1 = (*t)->CreateWriter<ConsensusPacket>();
    EndpointOptions others;
    others.ignore_own_participant = true;  // what it counts came over the network
    auto r1 = (*t)->CreateReader<ConsensusPacket>(others);
    if (w1.ok()) w = std::move(w1).value();
    if (r1.ok()) r = std::move(r1).value();
    // READY only when it has every endpoint it asked for: a refused writer (or reader) is said, so
    // that a test expecting an attacker that writes sees that it cannot.
    if (!w && !r)
      std::printf("REFUSED endpoints: %s\n", w1.ok() ? r1.error().ToString().c_str() : w1.error().ToString().c_str());
    else if (!w && !no_write)
      std::printf("REFUSED writer (reads only): %s\n", w1.error().ToString().c_str());
    else if (!r)
      std::printf("REFUSED reader (writes only): %s\n", r1.error().ToString().c_str());
    else
      std::printf("READY\n");
  }
  std::fflush(stdout);
  for (std::uint64_t k = 1; g_stop == 0; ++k) {
    if (w) {
      ConsensusPacket p = swarmtrack::transport::testing::MakeConsensus(static_cast<swarmtrack::VehicleId>(sender), k);
      if (marker) std::fill(p.mass.begin(), p.mass.begin() + p.mass_size, swarmtrack::transport::testing::kWireMarker);
      (void)w->Write(p);
    }
    if (r) {
      auto got = r->WaitTake(std::chrono::milliseconds(20));
      if (got.ok()) {
        const std::size_t before = stolen;
        for (const auto& p : got.value()) stolen += p.header.sender == count_sender ? 1 : 0;
        if (before < 20 && stolen >= 20) {
          std::printf("RECEIVED 20\n");
          std::fflush(stdout);
        }
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // pacing of the forged writes, not a sync
    }
  }
  std::printf("FINAL stolen=%zu\n", stolen);
  std::fflush(stdout);
  return 0;
}
