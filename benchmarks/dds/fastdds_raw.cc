// swarmtrack_fastdds_raw: Fast DDS's own round trip, without the swarmtrack transport, as the floor
// of the DDS benchmark (the Fast DDS counterpart of Cyclone's `ddsperf ping` / `pong`).
//
//   swarmtrack_fastdds_raw pong --domain D [--seconds S]
//   swarmtrack_fastdds_raw ping --domain D [--samples N]   prints "RTT <median_us> <p99_us> <count>"
//
// Like ddsperf: the generated Consensus type (the payload of a consensus round), reliable, volatile,
// keep-last, a WaitSet on the reader's data-available status (one application-thread wake-up per
// sample, as ddsperf's default waitset mode), UDPv4 only on loopback (no SHM, no data sharing: the
// network path the services use), discovery by the unicast peer 127.0.0.1. Exit 0 on success.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <swarmtrack/msg/EstimationPubSubTypes.h>

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

struct Endpoints {
  fdds::DomainParticipant* participant = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
};

bool Make(int domain, const std::string& out_topic, const std::string& in_topic, Endpoints* e) {
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.transport().use_builtin_transports = false;
  pq.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  peer.port = 0;
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  e->participant = fdds::DomainParticipantFactory::get_instance()->create_participant(static_cast<fdds::DomainId_t>(domain), pq);
  if (e->participant == nullptr) return false;
  fdds::TypeSupport type(new swarmtrack::msg::ConsensusPubSubType());
  if (type.register_type(e->participant) != ReturnCode_t::RETCODE_OK) return false;
  fdds::Topic* out = e->participant->create_topic(out_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* in = e->participant->create_topic(in_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (out == nullptr || in == nullptr) return false;
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 32;
  wq.data_sharing().off();
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 32;
  rq.data_sharing().off();
  e->writer = e->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(out, wq);
  e->reader = e->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(in, rq);
  if (e->writer == nullptr || e->reader == nullptr) return false;
  e->reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  return true;
}

bool WaitMatched(const Endpoints& e, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    fdds::PublicationMatchedStatus pm;
    fdds::SubscriptionMatchedStatus sm;
    e.writer->get_publication_matched_status(pm);
    e.reader->get_subscription_matched_status(sm);
    if (pm.current_count > 0 && sm.current_count > 0) return true;
    // Discovery only (not the measured path): a coarse poll keeps this helper simple.
    fdds::WaitSet ws;
    ws.attach_condition(e.reader->get_statuscondition());
    fdds::ConditionSeq active;
    ws.wait(active, eprosima::fastrtps::Duration_t(0, 20'000'000));
  }
  return false;
}

void Destroy(Endpoints& e) {
  if (e.participant == nullptr) return;
  e.participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(e.participant);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("usage: %s ping|pong --domain D [--samples N] [--seconds S]\n"
                  "Fast DDS ping-pong without the swarmtrack transport (the raw floor of swarmtrack_dds_latency).\n",
                  argv[0]);
      return 0;
    }
  }
  if (argc < 2 || argc % 2 != 0) {  // the mode, then option-value pairs
    std::fprintf(stderr, "usage: %s ping|pong --domain D [--samples N] [--seconds S]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  int domain = 0;
  int samples = 2000;
  int seconds = 60;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--domain") domain = std::atoi(argv[i + 1]);
    else if (k == "--samples") samples = std::atoi(argv[i + 1]);
    else if (k == "--seconds") seconds = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "%s: unknown option %s\n", argv[0], k.c_str());
      return 2;
    }
  }
  if ((mode != "ping" && mode != "pong") || domain < 0 || domain > 232 || samples <= 0) {
    std::fprintf(stderr, "%s: bad arguments\n", argv[0]);
    return 2;
  }
  const bool ping = mode == "ping";
  Endpoints e;
  if (!Make(domain, ping ? "raw/ping" : "raw/pong", ping ? "raw/pong" : "raw/ping", &e)) {
    std::fprintf(stderr, "%s: endpoint creation failed\n", argv[0]);
    Destroy(e);
    return 1;
  }
  if (!WaitMatched(e, std::chrono::seconds(30))) {
    std::fprintf(stderr, "%s: no match\n", argv[0]);
    Destroy(e);
    return 1;
  }
  fdds::WaitSet ws;
  ws.attach_condition(e.reader->get_statuscondition());
  fdds::ConditionSeq active;
  swarmtrack::msg::Consensus msg;
  msg.mass_size(29);
  fdds::SampleInfo info;
  int rc = 0;
  if (!ping) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < end) {
      ws.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
      while (e.reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) e.writer->write(&msg);
      }
    }
  } else {
    std::vector<double> us;
    for (int i = -100; i < samples; ++i) {  // 100 warm-up round trips
      msg.header().sender(1);
      msg.header().sequence(static_cast<std::uint64_t>(i + 101));
      const auto t0 = std::chrono::steady_clock::now();
      e.writer->write(&msg);
      bool got = false;
      while (!got) {
        if (ws.wait(active, eprosima::fastrtps::Duration_t(1, 0)) != ReturnCode_t::RETCODE_OK) break;
        while (e.reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
          got = got || (info.valid_data && msg.header().sequence() == static_cast<std::uint64_t>(i + 101));
        }
      }
      if (!got) continue;
      if (i >= 0) us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    if (us.empty()) {
      rc = 1;
    } else {
      std::sort(us.begin(), us.end());
      std::printf("RTT %.1f %.1f %zu\n", us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)], us.size());
      std::fflush(stdout);
    }
  }
  Destroy(e);
  return rc;
}
