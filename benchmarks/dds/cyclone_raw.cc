// swarmtrack_cyclone_raw: Cyclone DDS's own round trip of our ConsensusPacket, without the swarmtrack
// transport, as a floor of the DDS benchmark beside `ddsperf` (whose KS topic is a sequence of octets).
//
//   swarmtrack_cyclone_raw pong --domain D [--seconds S] [--mode waitset|listener]
//   swarmtrack_cyclone_raw ping --domain D [--samples N] [--mode waitset|listener]
//       ping prints "RTT <median_us> <p99_us> <count>"
//
// What differs from ddsperf is only the payload: the idlc-generated Consensus type (keyed by vehicle,
// 32 doubles), the consensus topic's QoS (reliable, transient-local, keep-last 32, QOS.md) and the
// XML configuration the transport uses (CYCLONEDDS_URI is set by the caller to CycloneConfigXml).
// Wake-up modes as ddsperf's: `waitset` wakes an application thread per sample on a read condition
// (as our readers do), `listener` answers from Cyclone's receive thread. Exit 0 on success.

#include <dds/dds.h>
#include <swarmtrack/msg/Estimation.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Endpoints {
  dds_entity_t participant = 0;
  dds_entity_t writer = 0;
  dds_entity_t reader = 0;
};

dds_qos_t* ConsensusQos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 32);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 32, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED);
  return q;
}

bool Make(int domain, const char* out_topic, const char* in_topic, const dds_listener_t* listener, Endpoints* e) {
  e->participant = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  if (e->participant < 0) return false;
  const dds_entity_t out =
      dds_create_topic(e->participant, &swarmtrack_msg_Consensus_desc, out_topic, nullptr, nullptr);
  const dds_entity_t in = dds_create_topic(e->participant, &swarmtrack_msg_Consensus_desc, in_topic, nullptr, nullptr);
  if (out < 0 || in < 0) return false;
  dds_qos_t* q = ConsensusQos();
  e->writer = dds_create_writer(e->participant, out, q, nullptr);
  e->reader = dds_create_reader(e->participant, in, q, listener);
  dds_delete_qos(q);
  return e->writer > 0 && e->reader > 0;
}

bool WaitMatched(const Endpoints& e, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    dds_publication_matched_status_t pm{};
    dds_subscription_matched_status_t sm{};
    dds_get_publication_matched_status(e.writer, &pm);
    dds_get_subscription_matched_status(e.reader, &sm);
    if (pm.current_count > 0 && sm.current_count > 0) return true;
    dds_sleepfor(DDS_MSECS(20));  // discovery only, not the measured path
  }
  return false;
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// The state the listener callbacks share (Cyclone's receive thread).
struct Shared {
  dds_entity_t writer = 0;
  bool ping = false;
  std::atomic<std::uint64_t> expect{0};
  std::int64_t t0 = 0;
  std::vector<double> us;
  std::atomic<bool> done{false};
};

/// Takes what arrived; the pong answers each sample, the ping reports whether `expect` came.
bool TakeAll(dds_entity_t reader, Shared* s) {
  void* buf[16] = {};
  dds_sample_info_t info[16];
  bool got = false;
  for (;;) {
    const dds_return_t n = dds_take(reader, buf, info, 16, 16);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* m = static_cast<const swarmtrack_msg_Consensus*>(buf[i]);
      if (s->ping)
        got = got || m->header.sequence == s->expect.load();
      else
        dds_write(s->writer, m);
    }
    dds_return_loan(reader, buf, n);
    if (n < 16) break;
  }
  return got;
}

int total_samples = 2000;

void SendNext(Shared* s) {
  swarmtrack_msg_Consensus msg{};
  msg.vehicle = 1;
  msg.header.sender = 1;
  msg.mass_size = 29;
  msg.header.sequence = s->expect.load() + 1;
  s->expect.store(msg.header.sequence);
  s->t0 = NowNs();
  dds_write(s->writer, &msg);
}

extern "C" void OnData(dds_entity_t reader, void* arg) {
  auto* s = static_cast<Shared*>(arg);
  if (!TakeAll(reader, s) || !s->ping) return;
  const double us = static_cast<double>(NowNs() - s->t0) / 1e3;
  if (s->expect.load() > 100) s->us.push_back(us);  // 100 warm-up round trips
  if (s->expect.load() >= static_cast<std::uint64_t>(total_samples + 100)) {
    s->done.store(true);
    return;
  }
  SendNext(s);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf(
          "usage: %s ping|pong --domain D [--samples N] [--seconds S] [--mode waitset|listener]\n"
          "Cyclone DDS ping-pong of the Consensus type without the swarmtrack transport (a floor of\n"
          "swarmtrack_dds_latency beside ddsperf).\n",
          argv[0]);
      return 0;
    }
  }
  if (argc < 2 || argc % 2 != 0) {  // the mode, then option-value pairs
    std::fprintf(stderr, "usage: %s ping|pong --domain D [--samples N] [--seconds S] [--mode waitset|listener]\n",
                 argv[0]);
    return 2;
  }
  const std::string role = argv[1];
  int domain = 0;
  int seconds = 60;
  std::string mode = "waitset";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--domain")
      domain = std::atoi(argv[i + 1]);
    else if (k == "--samples")
      total_samples = std::atoi(argv[i + 1]);
    else if (k == "--seconds")
      seconds = std::atoi(argv[i + 1]);
    else if (k == "--mode")
      mode = argv[i + 1];
    else {
      std::fprintf(stderr, "%s: unknown option %s\n", argv[0], k.c_str());
      return 2;
    }
  }
  if ((role != "ping" && role != "pong") || (mode != "waitset" && mode != "listener") || domain < 0 || domain > 232 ||
      total_samples <= 0) {
    std::fprintf(stderr, "%s: bad arguments\n", argv[0]);
    return 2;
  }
  Shared shared;
  shared.ping = role == "ping";
  dds_listener_t* listener = nullptr;
  if (mode == "listener") {
    listener = dds_create_listener(&shared);
    dds_lset_data_available(listener, OnData);
  }
  Endpoints e;
  const bool made =
      Make(domain, shared.ping ? "raw/ping" : "raw/pong", shared.ping ? "raw/pong" : "raw/ping", listener, &e);
  if (listener != nullptr) dds_delete_listener(listener);
  shared.writer = e.writer;
  if (!made || !WaitMatched(e, std::chrono::seconds(30))) {
    std::fprintf(stderr, "%s: %s\n", argv[0], made ? "no match" : "endpoint creation failed");
    if (e.participant > 0) dds_delete(e.participant);
    return 1;
  }
  int rc = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(shared.ping ? 120 : seconds);
  if (mode == "listener") {
    if (shared.ping) SendNext(&shared);
    while (!shared.done.load() && std::chrono::steady_clock::now() < end) dds_sleepfor(DDS_MSECS(10));
  } else {
    const dds_entity_t ws = dds_create_waitset(e.participant);
    const dds_entity_t rc_cond = dds_create_readcondition(e.reader, DDS_ANY_STATE);
    dds_waitset_attach(ws, rc_cond, 0);
    if (shared.ping) SendNext(&shared);
    while (!shared.done.load() && std::chrono::steady_clock::now() < end) {
      if (dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100)) <= 0) {
        if (shared.ping) SendNext(&shared);  // a lost round trip: go on with the next
        continue;
      }
      OnData(e.reader, &shared);
    }
  }
  if (shared.ping) {
    auto& us = shared.us;
    if (us.empty()) {
      rc = 1;
    } else {
      std::sort(us.begin(), us.end());
      std::printf("RTT %.1f %.1f %zu\n", us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)],
                  us.size());
      std::fflush(stdout);
    }
  }
  dds_delete(e.participant);
  return rc;
}
