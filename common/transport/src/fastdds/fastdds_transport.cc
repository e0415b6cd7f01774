// Fast DDS 2.9 backend (C++ API). Vendor errors become TransportError here; conversion to and from
// the fastddsgen types is in convert.cc.

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <atomic>
#include <map>
#include <set>
#include <mutex>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>

#include <filesystem>

#include "../backends.h"
#include "convert.h"

namespace swarmtrack::transport::detail {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

TransportError FdsError(std::string op, std::int32_t code, std::string msg) {
  return MakeError(Vendor::kFastDds, std::move(op), code, std::move(msg));
}
std::int32_t Code(const ReturnCode_t& rc) { return static_cast<std::int32_t>(rc()); }

/// A writer's identity for ReaderBackend::TakeWithMeta: FNV-1a of its 16-byte GUID (never 0).
std::uint64_t WriterIdOf(const eprosima::fastrtps::rtps::GUID_t& g) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const eprosima::fastrtps::rtps::octet* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ULL;
    }
  };
  mix(g.guidPrefix.value, sizeof g.guidPrefix.value);
  mix(g.entityId.value, sizeof g.entityId.value);
  return h == 0 ? 1 : h;
}

/// Instances (keys) every reader and writer can hold: vehicles x processes with margin.
constexpr std::int32_t kMaxInstances = 512;
/// Socket buffer sizes asked for (Linux caps them at net.core.rmem_max / wmem_max).
constexpr std::uint32_t kSocketBufferBytes = 4U << 20U;
/// Above this many participants per host (the default limit; services ask 3n+17, so 29+ vehicles)
/// discovery is paced for scale.
constexpr std::uint32_t kLargeSwarmParticipants = 100;

/// UDPv4 with large socket buffers: the default (the OS's, 208 KiB on Debian) overflowed with 150
/// participants on one host during discovery (kernel UDP RcvbufErrors ~100k/s). 4 MiB asked for;
/// Linux caps it at net.core.rmem_max / wmem_max.
std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> MakeUdpTransport() {
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->receiveBufferSize = kSocketBufferBytes;
  udp->sendBufferSize = kSocketBufferBytes;
  return udp;
}

/// The GUID prefix of the discovery server on `port`: Fast DDS's default server prefix
/// (44.53.<id>.5f.45.50.52.4f.53.49.4d.41) with the port in bytes 2-3, so that the servers of two
/// runs on one host never share a GUID. Server and clients derive it the same way.
eprosima::fastrtps::rtps::GuidPrefix_t ServerGuidPrefix(std::uint16_t port) {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  std::istringstream(eprosima::fastdds::rtps::DEFAULT_ROS2_SERVER_GUIDPREFIX) >> prefix;
  prefix.value[2] = static_cast<eprosima::fastrtps::rtps::octet>(port >> 8U);
  prefix.value[3] = static_cast<eprosima::fastrtps::rtps::octet>(port & 0xFFU);
  return prefix;
}

/// The discovery server's locator; false (and *why) for a bad address.
bool ServerLocator(const std::string& address, eprosima::fastrtps::rtps::Locator_t* loc, std::uint16_t* port,
                   std::string* why) {
  const auto parsed = ParseUdpAddress(address);
  if (!parsed) return (*why = parsed.error().message, false);
  const std::string& host = parsed->host;
  *port = parsed->port;
  if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(*loc, host)) {
    *why = "bad IPv4 address " + host;
    return false;
  }
  loc->port = *port;
  return true;
}

template <typename QosT>
void ApplyQos(QosT& q, const Qos& qos, bool shared_memory) {
  q.reliability().kind = qos.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                   : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = qos.durability == Durability::kTransientLocal
                            ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                            : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = qos.history == History::kKeepAll ? dds::KEEP_ALL_HISTORY_QOS
                                                      : dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = qos.depth > 0 ? qos.depth : 1;
  // Resource limits: the Fast DDS default is max_instances = 10, so a keyed topic with more than 10
  // instances (vehicles) silently loses samples. kMaxInstances instances, each with its history
  // depth (keep-last) or 400 samples (keep-all); max_samples must cover instances x per instance.
  const std::int32_t per_instance = qos.history == History::kKeepAll ? 400 : q.history().depth;
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = per_instance;
  q.resource_limits().max_samples = kMaxInstances * per_instance;
  q.resource_limits().allocated_samples = std::min(100, kMaxInstances * per_instance);
  if (shared_memory) {
    q.data_sharing().automatic();
  } else {
    q.data_sharing().off();  // data sharing would bypass the network path like SHM does
  }
}

/// Matched count and data-available state, updated by the Fast DDS listener threads. Under `mu`
/// nobody calls into Fast DDS (the listener runs with the reader's own lock held), so no lock
/// inversion.
struct Signals {
  std::mutex mu;
  std::condition_variable cv;
  std::size_t matched = 0;
  bool data = false;
  /// Unread samples the reader had at the last arrival (the listener's count; Take() resets it).
  std::uint64_t available = 0;
  /// Samples a waiting WaitFor() needs before it is woken: one wake-up per round of samples, not
  /// per sample (a context switch each, on 2 cores the largest part of a consensus round's CPU).
  std::uint64_t want = 1;

  void SetMatched(std::int32_t count) {
    {
      std::lock_guard lock(mu);
      matched = count > 0 ? static_cast<std::size_t>(count) : 0U;
    }
    cv.notify_all();
  }
  void SetData(std::uint64_t unread) {
    bool wake = false;
    {
      std::lock_guard lock(mu);
      data = true;
      available = std::max(available, unread);
      wake = available >= want;
    }
    if (wake) cv.notify_all();
  }
  bool WaitMatched(std::size_t count, std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mu);
    return cv.wait_for(lock, ClampTimeout(timeout), [&] { return matched >= count; });
  }
};

class WriterListener final : public dds::DataWriterListener {
 public:
  explicit WriterListener(Signals* s) : s_(s) {}
  void on_publication_matched(dds::DataWriter* /*w*/,
                              const dds::PublicationMatchedStatus& info) override {
    s_->SetMatched(info.current_count);
  }

 private:
  Signals* s_;
};

class ReaderListener final : public dds::DataReaderListener {
 public:
  explicit ReaderListener(Signals* s) : s_(s) {}
  void on_subscription_matched(dds::DataReader* /*r*/,
                               const dds::SubscriptionMatchedStatus& info) override {
    s_->SetMatched(info.current_count);
  }
  void on_data_available(dds::DataReader* r) override { s_->SetData(r->get_unread_count()); }

 private:
  Signals* s_;
};

/// The partition of every remote writer, learnt from discovery (Fast DDS 2.9 answers
/// DataReader::get_matched_publication_data with RETCODE_UNSUPPORTED), for SecurityOptions::bind_senders.
class WriterPartitions final : public dds::DomainParticipantListener {
 public:
  /// The writer's only partition; nullopt if unknown, "" if it has none, "\n" if several.
  std::optional<std::string> Of(const eprosima::fastrtps::rtps::GUID_t& writer) const {
    std::lock_guard lock(mu_);
    auto it = by_writer_.find(writer);
    if (it == by_writer_.end()) return std::nullopt;
    return it->second;
  }

 private:
  void on_publisher_discovery(dds::DomainParticipant* /*participant*/,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    std::lock_guard lock(mu_);
    if (info.status == Status::REMOVED_WRITER) {
      by_writer_.erase(info.info.guid());
      return;
    }
    const std::vector<std::string> names = info.info.m_qos.m_partition.names();
    by_writer_[info.info.guid()] = names.empty() ? std::string() : names.size() == 1 ? names[0] : "\n";
  }

  mutable std::mutex mu_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::string> by_writer_;
};

/// Owns the DomainParticipant; shared by the participant backend and every endpoint, so an
/// endpoint that outlives its Transport stays valid.
struct Core {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;  ///< GUID prefix of the participant (own writers)
  bool bind_senders = false;                       ///< SecurityOptions::bind_senders
  WriterPartitions partitions;                     ///< the participant's listener (outlives it)
  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;
  ~Core() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }
};

template <typename T>
class FdsWriter final : public WriterBackend<T> {
 public:
  FdsWriter(std::shared_ptr<Core> core, std::string topic)
      : core_(std::move(core)), topic_(std::move(topic)) {}
  ~FdsWriter() override {
    if (writer_ != nullptr) core_->publisher->delete_datawriter(writer_);
  }
  FdsWriter(const FdsWriter&) = delete;
  FdsWriter& operator=(const FdsWriter&) = delete;

  Status Init(dds::Topic* topic, const Qos& qos, bool shared_memory) {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    ApplyQos(q, qos, shared_memory);
    q.reliable_writer_qos().times.heartbeatPeriod.seconds = 0;
    q.reliable_writer_qos().times.heartbeatPeriod.nanosec = 100'000'000;  // 0.1 s (default 3 s)
    // No heartbeat piggybacked on data: each one makes every matched reader answer with an ACKNACK,
    // doubling the datagrams of a lockstep step; the periodic heartbeat above still repairs losses.
    q.reliable_writer_qos().disable_heartbeat_piggyback = true;
    // A NACK within one heartbeat period of a sample's send is not answered (the sample is likely
    // still in flight; the next heartbeat's NACK repairs it). With the default 0 the suppression
    // timer is restarted, and fires, once per write per matched reader, and each restart of the idle
    // timer wakes the participant's event thread: ~60 % of its wake-ups in a lockstep step (uprobes on
    // TimedEvent::restart_timer, README "Consensus rounds and lockstep speed"). A running timer's
    // restart is free, so this wakes it at most once per period per matched reader.
    q.reliable_writer_qos().times.nackSupressionDuration = q.reliable_writer_qos().times.heartbeatPeriod;
    writer_ = core_->publisher->create_datawriter(topic, q, &listener_, dds::StatusMask::publication_matched());
    if (writer_ == nullptr) return FdsError("create_datawriter " + topic_, -1, "returned null");
    return {};
  }

  Status Write(const T& sample) override {
    typename fastdds::Wire<T>::Type wire;
    std::string why;
    if (!fastdds::ToWire(sample, wire, &why)) return FdsError("write " + topic_, -1, why);
    if (!writer_->write(&wire)) return FdsError("write " + topic_, -1, "DataWriter::write failed");
    return {};
  }
  Result<std::size_t> Matched() override {
    std::lock_guard lock(signals_.mu);
    return signals_.matched;
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    return signals_.WaitMatched(count, timeout);
  }
  Result<bool> WaitForAcknowledgments(std::chrono::nanoseconds timeout) override {
    const ReturnCode_t rc = writer_->wait_for_acknowledgments(
        eprosima::fastrtps::Duration_t(std::chrono::duration<long double>(ClampTimeout(timeout)).count()));
    if (rc == ReturnCode_t::RETCODE_OK) return true;
    // Fast DDS 2.9.1 answers a timeout with RETCODE_ERROR (DataWriterImpl::wait_for_acknowledgments),
    // not RETCODE_TIMEOUT; it has no other error there for an enabled writer.
    if (rc == ReturnCode_t::RETCODE_TIMEOUT || rc == ReturnCode_t::RETCODE_ERROR) return false;
    return FdsError("wait_for_acknowledgments " + topic_, Code(rc), "DataWriter::wait_for_acknowledgments");
  }

 private:
  std::shared_ptr<Core> core_;
  std::string topic_;
  Signals signals_;
  WriterListener listener_{&signals_};
  dds::DataWriter* writer_ = nullptr;
};

template <typename T>
class FdsReader final : public ReaderBackend<T> {
 public:
  FdsReader(std::shared_ptr<Core> core, std::string topic, bool ignore_own)
      : core_(std::move(core)), topic_(std::move(topic)), ignore_own_(ignore_own) {}
  ~FdsReader() override {
    if (reader_ != nullptr) core_->subscriber->delete_datareader(reader_);
  }
  FdsReader(const FdsReader&) = delete;
  FdsReader& operator=(const FdsReader&) = delete;

  Status Init(dds::Topic* topic, const Qos& qos, bool shared_memory) {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    ApplyQos(q, qos, shared_memory);
    reader_ = core_->subscriber->create_datareader(
        topic, q, &listener_,
        dds::StatusMask::subscription_matched() << dds::StatusMask::data_available());
    if (reader_ == nullptr) return FdsError("create_datareader " + topic_, -1, "returned null");
    return {};
  }

  Status Take(std::vector<T>& out, std::vector<Rejection>& rejected) override {
    std::vector<SampleMeta> meta;
    return TakeWithMeta(out, meta, rejected);
  }
  Status TakeWithMeta(std::vector<T>& out, std::vector<SampleMeta>& meta, std::vector<Rejection>& rejected) override {
    meta.resize(out.size());
    {
      std::lock_guard lock(signals_.mu);
      signals_.data = false;
      signals_.available = 0;  // what arrives from now on is counted again by the listener
    }
    typename fastdds::Wire<T>::Type wire;
    dds::SampleInfo info;
    for (;;) {
      const ReturnCode_t rc = reader_->take_next_sample(&wire, &info);
      if (rc == ReturnCode_t::RETCODE_NO_DATA) break;
      if (rc != ReturnCode_t::RETCODE_OK) return FdsError("take " + topic_, Code(rc), "take_next_sample");
      if (!info.valid_data) continue;  // instance state change (dispose / no writers)
      if (ignore_own_ && info.sample_identity.writer_guid().guidPrefix == core_->prefix) continue;
      T neutral;
      std::string why;
      if (fastdds::FromWire(wire, neutral, &why) && SenderAuthenticated(info, neutral, &why)) {
        out.push_back(std::move(neutral));
        meta.push_back({WriterIdOf(info.sample_identity.writer_guid()), info.source_timestamp.to_ns()});
      } else {
        rejected.push_back({wire.header().sender(), why});
      }
    }
    return {};
  }
  Result<bool> Wait(std::chrono::nanoseconds timeout) override { return WaitFor(1, timeout); }
  Result<bool> WaitFor(std::size_t count, std::chrono::nanoseconds timeout) override {
    const std::uint64_t want = std::max<std::uint64_t>(count, 1);
    const std::uint64_t unread = reader_->get_unread_count();  // not under signals_.mu (lock order)
    if (unread >= want) return true;
    std::unique_lock lock(signals_.mu);
    signals_.available = std::max(signals_.available, unread);
    signals_.want = want;
    const bool reached = signals_.cv.wait_for(lock, ClampTimeout(timeout), [&] { return signals_.available >= want; });
    signals_.want = 1;
    return reached || signals_.data || unread > 0;
  }
  Result<std::size_t> Matched() override {
    std::lock_guard lock(signals_.mu);
    return signals_.matched;
  }
  Result<bool> WaitForMatched(std::size_t count, std::chrono::nanoseconds timeout) override {
    return signals_.WaitMatched(count, timeout);
  }

 private:
  /// With SecurityOptions::bind_senders: the sample's header.sender is the one its (authenticated)
  /// writer's partition is bound to.
  bool SenderAuthenticated(const dds::SampleInfo& info, const T& sample, std::string* why) const {
    if (!core_->bind_senders) return true;
    if (info.sample_identity.writer_guid().guidPrefix == core_->prefix) return true;  // our own writer
    const auto partition = core_->partitions.Of(info.sample_identity.writer_guid());
    if (!partition) {
      *why = "writer not discovered: its partition (the authenticated sender) is unknown";
      return false;
    }
    return SenderMatchesPartition(sample.header.sender, *partition, why);
  }

  std::shared_ptr<Core> core_;
  std::string topic_;
  bool ignore_own_;
  Signals signals_;
  ReaderListener listener_{&signals_};
  dds::DataReader* reader_ = nullptr;
};

/// The builtin plugins with `files` (platform note, "DDS Security"). The plugin names are fixed
/// here: a wrong name would silently give an insecure participant on Fast DDS 2.9.
void AddSecurityProperties(const SecurityFiles& files, dds::DomainParticipantQos* pq) {
  // Fast DDS 2.9 takes only "file://" + path (PKIDH.cpp: "Unsupported URI format" for "file:/...").
  auto uri = [](const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); };
  auto& p = pq->properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.identity_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  if (!files.identity_crl.empty()) p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(files.identity_crl));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FdsParticipant final : public ParticipantBackend {
 public:
  explicit FdsParticipant(TransportOptions options)
      : options_(std::move(options)), core_(std::make_shared<Core>()) {}

  Vendor vendor() const override { return Vendor::kFastDds; }

  Status Init() {
    dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
    pq.name(options_.name);
    const auto range = options_.max_participants_per_host;
    if (!options_.shared_memory) {
      // Builtin transports (UDPv4 + SHM) off; UDPv4 only, so data takes the network path.
      pq.transport().use_builtin_transports = false;
    } else {
      pq.transport().use_builtin_transports = false;
      pq.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    }
    auto udp = MakeUdpTransport();
    // An initial peer with port 0 expands to the well-known ports of participant ids
    // 0..maxInitialPeersRange-1 (default 4: only 4 peers found on loopback without multicast).
    udp->maxInitialPeersRange = range;
    pq.transport().user_transports.push_back(udp);
    // Every process's first participant asks for participant id 0; the ones that find its ports
    // taken try the next ports, `mutation_tries` times (default 100). So on one host the 101st
    // participant of a domain gets no unicast locators and is never discovered: with 151
    // participants (50 vehicles) a third of the swarm never matched, whatever the discovery.
    pq.wire_protocol().builtin.mutation_tries = std::max(100U, 4 * range);
    auto& disc = pq.wire_protocol().builtin.discovery_config;
    if (options_.discovery == Discovery::kServer) {
      // A client of the server: it announces itself to the server only, and the server tells it of
      // the endpoints it matches (and their participants). No initial peers.
      eprosima::fastrtps::rtps::Locator_t loc;
      std::uint16_t port = 0;
      std::string why;
      if (!ServerLocator(options_.discovery_server, &loc, &port, &why)) return FdsError("create_participant", -1, why);
      eprosima::fastdds::rtps::RemoteServerAttributes server;
      server.guidPrefix = ServerGuidPrefix(port);
      server.metatrafficUnicastLocatorList.push_back(loc);
      disc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
      disc.m_DiscoveryServers.push_back(server);
    } else {
      // Simple discovery. Participants of a swarm start within a second or two of each other on a
      // busy host; one that was not up yet for another's initial burst (default 5 x 0.1 s) would
      // only hear of it at the next periodic announcement (default every 3 s). A longer burst and a
      // 1 s period. Measured, 12 vehicles (37 participants): all matched after 3.8 s with the
      // defaults, 1.0-1.35 s with 20 x 0.1 s.
      //
      // Unicast: every announcement goes to each of the `range` well-known ports (plus the locators
      // of every participant already discovered), so one round costs participants x ports datagrams:
      // 1 s rounds with 150 participants (50 vehicles) kept every metatraffic socket full. Large
      // swarms get the default burst (5), a period that grows with the port range (3.3 s for 167
      // ports) and a lease of 10 periods, so that a participant starved of CPU during discovery is
      // not expired (which would start its discovery again). Still not enough for 50 vehicles on 2
      // cores with Fast DDS 2.9.1 (QOS.md, "Scale"): those use kServer. Multicast: one datagram per
      // announcement whatever the swarm, but a large swarm still gets a 3 s period and a 30 s lease.
      const bool unicast = options_.discovery == Discovery::kUnicast;
      const bool large = range > kLargeSwarmParticipants;
      disc.initial_announcements.count = large ? 5 : 20;
      disc.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 100'000'000);
      const double period_s = !large ? 1.0 : unicast ? static_cast<double>(range) / 50.0 : 3.0;
      disc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(static_cast<long double>(period_s));
      disc.leaseDuration = eprosima::fastrtps::Duration_t(static_cast<long double>(std::max(20.0, 10.0 * period_s)));
      for (const auto& peer : unicast ? options_.peers : std::vector<std::string>{}) {
        eprosima::fastrtps::rtps::Locator_t loc;
        if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, peer)) {
          return FdsError("create_participant", -1, "bad peer address " + peer);
        }
        loc.port = 0;
        pq.wire_protocol().builtin.initialPeersList.push_back(loc);
      }
    }
    if (options_.security) AddSecurityProperties(options_.security->files, &pq);
    try {
      // The listener only hears discovery (StatusMask::none: no status callbacks).
      core_->participant = dds::DomainParticipantFactory::get_instance()->create_participant(
          static_cast<dds::DomainId_t>(options_.domain_id), pq, options_.security ? &core_->partitions : nullptr,
          dds::StatusMask::none());
    } catch (const std::exception& e) {
      return FdsError("create_participant", -1, e.what());
    }
    dds::DomainParticipant* participant = core_->participant;
    if (participant == nullptr) {
      return FdsError("create_participant", -1,
                      "returned null (domain " + std::to_string(options_.domain_id) + ")");
    }
    core_->prefix = participant->guid().guidPrefix;
    dds::PublisherQos pubq = dds::PUBLISHER_QOS_DEFAULT;
    dds::SubscriberQos subq = dds::SUBSCRIBER_QOS_DEFAULT;
    if (options_.security) {
      // Writers in the identity's own partition (the only one its permissions allow), readers in all.
      pubq.partition().push_back(options_.security->writer_partition.c_str());
      subq.partition().push_back("*");
      core_->bind_senders = options_.security->bind_senders;
    } else if (!options_.partition.empty()) {
      pubq.partition().push_back(options_.partition.c_str());
      subq.partition().push_back(options_.partition.c_str());
    }
    core_->publisher = participant->create_publisher(pubq);
    if (core_->publisher == nullptr) return FdsError("create_publisher", -1, "returned null");
    core_->subscriber = participant->create_subscriber(subq);
    if (core_->subscriber == nullptr) return FdsError("create_subscriber", -1, "returned null");
    return {};
  }

  Result<std::unique_ptr<EndpointBackend>> CreateWriter(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      std::lock_guard lock(mu_);
      auto topic = GetTopic<T>(spec.topic);
      if (!topic.ok()) return topic.error();
      auto w = std::make_unique<FdsWriter<T>>(core_, spec.topic);
      Status st = w->Init(topic.value(), spec.qos, options_.shared_memory);
      if (!st.ok()) return st.error();
      return std::unique_ptr<EndpointBackend>(std::move(w));
    });
  }
  Result<std::unique_ptr<EndpointBackend>> CreateReader(MessageKind kind,
                                                        const EndpointSpec& spec) override {
    return VisitKind(kind, [&](auto tag) -> Result<std::unique_ptr<EndpointBackend>> {
      using T = typename decltype(tag)::type;
      std::lock_guard lock(mu_);
      auto topic = GetTopic<T>(spec.topic);
      if (!topic.ok()) return topic.error();
      auto r = std::make_unique<FdsReader<T>>(core_, spec.topic, spec.ignore_own_participant);
      Status st = r->Init(topic.value(), spec.qos, options_.shared_memory);
      if (!st.ok()) return st.error();
      return std::unique_ptr<EndpointBackend>(std::move(r));
    });
  }

 private:
  template <typename T>
  Result<dds::Topic*> GetTopic(const std::string& name) {
    dds::TypeSupport type(new typename fastdds::Wire<T>::PubSub());
    const std::string type_name = type.get_type_name();
    if (registered_.insert(type_name).second) {
      const ReturnCode_t rc = type.register_type(core_->participant);
      if (rc != ReturnCode_t::RETCODE_OK) return FdsError("register_type " + type_name, Code(rc), "");
    }
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type_name) {
        return FdsError("create_topic " + name, -1, "topic exists with type " +
                                                        it->second->get_type_name());
      }
      return it->second;
    }
    dds::Topic* t = core_->participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) return FdsError("create_topic " + name, -1, "returned null");
    topics_.emplace(name, t);
    return t;
  }

  TransportOptions options_;
  std::mutex mu_;
  std::shared_ptr<Core> core_;
  std::set<std::string> registered_;
  std::map<std::string, dds::Topic*> topics_;
};

/// A participant that is only a discovery server (no endpoints of its own).
class FdsDiscoveryServer final : public DiscoveryServer, private dds::DomainParticipantListener {
 public:
  ~FdsDiscoveryServer() override {
    if (participant_ != nullptr) {
      participant_->set_listener(nullptr);
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  Status Init(const TransportOptions& options) {
    address_ = options.discovery_server;
    eprosima::fastrtps::rtps::Locator_t loc;
    std::uint16_t port = 0;
    std::string why;
    if (!ServerLocator(address_, &loc, &port, &why)) return FdsError("create discovery server", -1, why);
    dds::DomainParticipantQos pq = dds::PARTICIPANT_QOS_DEFAULT;
    pq.name(options.name);
    // UDP only, with the large buffers: the server hears every client (the `fastdds discovery`
    // tool's default 208 KiB overflowed at 40 vehicles and the clients never matched all peers).
    pq.transport().use_builtin_transports = false;
    pq.transport().user_transports.push_back(MakeUdpTransport());
    pq.wire_protocol().prefix = ServerGuidPrefix(port);
    pq.wire_protocol().builtin.discovery_config.discoveryProtocol =
        eprosima::fastrtps::rtps::DiscoveryProtocol_t::SERVER;
    pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loc);
    try {
      participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
          static_cast<dds::DomainId_t>(options.domain_id), pq, this, dds::StatusMask::none());
    } catch (const std::exception& e) {
      return FdsError("create discovery server", -1, e.what());
    }
    if (participant_ == nullptr) {
      return FdsError("create discovery server", -1, "returned null (is " + address_ + " taken?)");
    }
    return {};
  }

  std::string address() const override { return address_; }
  std::size_t participants() const override {
    const long n = participants_.load();
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }

 private:
  void on_participant_discovery(dds::DomainParticipant* /*participant*/,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Found = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == Found::DISCOVERED_PARTICIPANT) ++participants_;
    if (info.status == Found::REMOVED_PARTICIPANT || info.status == Found::DROPPED_PARTICIPANT) --participants_;
  }

  std::string address_;
  dds::DomainParticipant* participant_ = nullptr;
  std::atomic<long> participants_{0};
};

}  // namespace

Result<std::unique_ptr<DiscoveryServer>> MakeFastDdsDiscoveryServer(const TransportOptions& options) {
  auto s = std::make_unique<FdsDiscoveryServer>();
  Status st = s->Init(options);
  if (!st.ok()) return st.error();
  return std::unique_ptr<DiscoveryServer>(std::move(s));
}

Result<std::unique_ptr<ParticipantBackend>> MakeFastDdsBackend(const TransportOptions& options) {
  auto p = std::make_unique<FdsParticipant>(options);
  Status st = p->Init();
  if (!st.ok()) return st.error();
  return std::unique_ptr<ParticipantBackend>(std::move(p));
}

}  // namespace swarmtrack::transport::detail
