#pragma once
/// Vendor-neutral publish/subscribe of swarmtrack messages.
///
///   auto t = MakeTransport(Vendor::kCycloneDds, {.domain_id = 7});
///   if (!t) { log(t.error().ToString()); return; }
///   auto w = (*t)->CreateWriter<ConsensusPacket>();
///   auto r = (*t)->CreateReader<ConsensusPacket>();
///   w->Write(packet);
///   if (r->Wait(std::chrono::milliseconds(100)).value()) for (auto& p : r->Take().value()) ...
///
/// No vendor header leaks through this header; nothing throws across it. The vendor is chosen at run
/// time. Topic QoS comes from the message's class (topics.h, QOS.md) and may be overridden per
/// endpoint. Readers apply, identically for every vendor and after conversion: validation,
/// a radio-range filter, seeded random loss per link, and per-sender counters.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/transport/backend.h"
#include "swarmtrack/transport/messages.h"
#include "swarmtrack/transport/result.h"
#include "swarmtrack/transport/topics.h"

namespace swarmtrack::transport {

/// Per-participant options.
struct TransportOptions {
  /// DDS domain id, 0..232 (Fast DDS / Cyclone port mapping). Tests: one domain per test.
  std::uint32_t domain_id = 0;
  /// Prepended to every topic name ("" or e.g. "test42/"); isolates runs that share a domain.
  std::string topic_prefix;
  /// DDS partition of every publisher/subscriber ("" = default partition).
  std::string partition;
  /// Fast DDS: false = builtin transports off (no SHM, no data sharing), UDPv4 only, so data
  /// takes the network path. Cyclone: its iceoryx SHM is always off (it blocks without iox-roudi).
  bool shared_memory = false;
  /// Unicast discovery peers (both vendors). Loopback has no multicast here, so the default
  /// makes every participant on this host find every other one.
  std::vector<std::string> peers{"127.0.0.1"};
  /// Participants per host that unicast discovery must reach (Cyclone MaxAutoParticipantIndex,
  /// Fast DDS maxInitialPeersRange). Vendor defaults are 10 and 4.
  std::uint32_t max_participants_per_host = 100;
  /// Participant name (diagnostics only).
  std::string name = "swarmtrack";
};

/// Counters of one link (sender -> this reader).
struct LinkCounters {
  std::uint64_t received = 0;       ///< every sample that arrived from the sender
  std::uint64_t accepted = 0;       ///< handed to the application by Take()
  std::uint64_t dropped_range = 0;  ///< dropped by the range filter / filter predicate
  std::uint64_t dropped_loss = 0;   ///< dropped by emulated random loss
  std::uint64_t rejected = 0;       ///< failed conversion or validation
};

/// Radio range of the reader's vehicle: own position (updated by the owner) and C_r. Thread-safe.
class RadioRange {
 public:
  explicit RadioRange(double range_m, Vec3 own_position = Vec3::Constant(kNaN))
      : range_m_(range_m), own_(std::move(own_position)) {}
  void SetOwnPosition(const Vec3& p) {
    std::lock_guard lock(mu_);
    own_ = p;
  }
  void SetRange(double range_m) {
    std::lock_guard lock(mu_);
    range_m_ = range_m;
  }
  /// True if `sender` is within C_r of the own position (3D distance). False when either position
  /// is not finite: a message whose origin cannot be placed is never used.
  bool InRange(const Vec3& sender) const {
    std::lock_guard lock(mu_);
    if (!sender.allFinite() || !own_.allFinite()) return false;
    return (sender - own_).norm() <= range_m_;
  }

 private:
  mutable std::mutex mu_;
  double range_m_;
  Vec3 own_;
};

/// Seeded random loss per link: a sample from `sender` to `receiver` is dropped with probability
/// `probability` (or `probability_of(sample)` if set, e.g. distance dependent), drawn from
/// Rng::Stream(seed, kRadioLoss, {sender, receiver}) in arrival order.
template <typename T>
struct LossModel {
  std::uint64_t seed = 0;
  VehicleId receiver = kInvalidVehicle;
  double probability = 0.0;
  std::function<double(const T&)> probability_of;
};

template <typename T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<detail::WriterBackend<T>> backend) : backend_(std::move(backend)) {}
  /// Publishes one sample (non-blocking for best-effort / keep-last).
  Status Write(const T& sample) { return backend_->Write(sample); }
  /// Matched readers (remote and local).
  Result<std::size_t> MatchedReaders() { return backend_->Matched(); }
  /// Waits until at least `count` readers matched (e.g. before the first reliable volatile write).
  Result<bool> WaitForReaders(std::size_t count, std::chrono::nanoseconds timeout) {
    return backend_->WaitForMatched(count, timeout);
  }

 private:
  std::unique_ptr<detail::WriterBackend<T>> backend_;
};

template <typename T>
class Reader {
 public:
  /// Keep-predicate on the converted sample; false = "dropped by range".
  using Filter = std::function<bool(const T&)>;
  /// Validation on the converted sample (e.g. protocol::IsValid); false = "rejected".
  using Validator = std::function<bool(const T&, std::string* why)>;

  explicit Reader(std::unique_ptr<detail::ReaderBackend<T>> backend) : backend_(std::move(backend)) {}

  /// Non-blocking: every new sample that passed validation, filter and loss, in arrival order.
  Result<std::vector<T>> Take() {
    std::vector<T> raw;
    std::vector<detail::Rejection> rejected;
    Status st = backend_->Take(raw, rejected);
    if (!st.ok()) return st.error();
    std::lock_guard lock(mu_);
    for (const auto& r : rejected) {
      LinkCounters& c = counters_[r.sender];
      ++c.received;
      ++c.rejected;
      last_rejection_ = r.reason;
    }
    std::vector<T> out;
    out.reserve(raw.size());
    for (auto& s : raw) {
      const VehicleId sender = s.header.sender;
      LinkCounters& c = counters_[sender];
      ++c.received;
      std::string why;
      if (validator_ && !validator_(s, &why)) {
        ++c.rejected;
        last_rejection_ = why;
        continue;
      }
      if (!PassesRange(s)) {
        ++c.dropped_range;
        continue;
      }
      if (loss_ && Lost(sender, s)) {
        ++c.dropped_loss;
        continue;
      }
      ++c.accepted;
      out.push_back(std::move(s));
    }
    return out;
  }

  /// Blocks (no polling) until data is available or the timeout; true if available. Samples may
  /// still all be dropped by Take()'s filters.
  Result<bool> Wait(std::chrono::nanoseconds timeout) { return backend_->Wait(timeout); }

  /// Wait(timeout) then Take().
  Result<std::vector<T>> WaitTake(std::chrono::nanoseconds timeout) {
    auto w = Wait(timeout);
    if (!w.ok()) return w.error();
    return Take();
  }

  Result<std::size_t> MatchedWriters() { return backend_->Matched(); }
  Result<bool> WaitForWriters(std::size_t count, std::chrono::nanoseconds timeout) {
    return backend_->WaitForMatched(count, timeout);
  }

  /// Generic filter predicate (keep = true); applied after conversion and validation.
  void SetFilter(Filter keep) {
    std::lock_guard lock(mu_);
    filter_ = std::move(keep);
  }
  /// Radio-range emulation: drop samples whose SenderPosition() is beyond `range` (types without
  /// a sender position pass). Combined with SetFilter (both must keep).
  void SetRadioRange(std::shared_ptr<const RadioRange> range) {
    std::lock_guard lock(mu_);
    range_ = std::move(range);
  }
  void SetValidator(Validator validator) {
    std::lock_guard lock(mu_);
    validator_ = std::move(validator);
  }
  /// Seeded random loss per link; std::nullopt disables.
  void SetLoss(std::optional<LossModel<T>> loss) {
    std::lock_guard lock(mu_);
    loss_ = std::move(loss);
    link_rng_.clear();
  }

  /// Counters per sender, since creation.
  std::map<VehicleId, LinkCounters> Counters() const {
    std::lock_guard lock(mu_);
    return counters_;
  }
  LinkCounters Total() const {
    std::lock_guard lock(mu_);
    LinkCounters t;
    for (const auto& [sender, c] : counters_) {
      t.received += c.received;
      t.accepted += c.accepted;
      t.dropped_range += c.dropped_range;
      t.dropped_loss += c.dropped_loss;
      t.rejected += c.rejected;
    }
    return t;
  }
  std::string LastRejection() const {
    std::lock_guard lock(mu_);
    return last_rejection_;
  }

 private:
  bool PassesRange(const T& s) const {
    if (range_) {
      const std::optional<Vec3> p = SenderPosition(s);
      if (p && !range_->InRange(*p)) return false;
    }
    return !filter_ || filter_(s);
  }
  bool Lost(VehicleId sender, const T& s) {
    const double p = loss_->probability_of ? loss_->probability_of(s) : loss_->probability;
    auto it = link_rng_.find(sender);
    if (it == link_rng_.end()) {
      it = link_rng_.emplace(sender, Rng::Stream(loss_->seed, StreamPurpose::kRadioLoss,
                                                 {sender, loss_->receiver}))
               .first;
    }
    return it->second.Uniform() < p;  // one draw per sample, whatever p is: reproducible
  }

  std::unique_ptr<detail::ReaderBackend<T>> backend_;
  mutable std::mutex mu_;
  Filter filter_;
  Validator validator_;
  std::shared_ptr<const RadioRange> range_;
  std::optional<LossModel<T>> loss_;
  std::map<VehicleId, Rng> link_rng_;
  std::map<VehicleId, LinkCounters> counters_;
  std::string last_rejection_;
};

/// Per-endpoint options: topic name and QoS default to MessageTraits<T>.
struct EndpointOptions {
  std::optional<std::string> topic;  ///< without the participant's topic_prefix
  std::optional<Qos> qos;
  /// Reader only: never deliver samples that writers of the same participant (Transport) wrote; they
  /// are dropped in the backend, before validation and counting, on every vendor. The own writer
  /// still counts as matched (MatchedWriters / WaitForWriters are unchanged).
  bool ignore_own_participant = false;
};

/// One DDS participant (or in-process bus member).
class Transport {
 public:
  explicit Transport(std::unique_ptr<detail::ParticipantBackend> backend, TransportOptions options)
      : backend_(std::move(backend)), options_(std::move(options)) {}

  Vendor vendor() const { return backend_->vendor(); }
  const TransportOptions& options() const { return options_; }

  template <typename T>
  Result<std::unique_ptr<Writer<T>>> CreateWriter(const EndpointOptions& opts = {}) {
    auto e = backend_->CreateWriter(MessageTraits<T>::kKind, Spec<T>(opts));
    if (!e.ok()) return e.error();
    return std::make_unique<Writer<T>>(std::unique_ptr<detail::WriterBackend<T>>(
        static_cast<detail::WriterBackend<T>*>(std::move(e).value().release())));
  }

  template <typename T>
  Result<std::unique_ptr<Reader<T>>> CreateReader(const EndpointOptions& opts = {}) {
    auto e = backend_->CreateReader(MessageTraits<T>::kKind, Spec<T>(opts));
    if (!e.ok()) return e.error();
    return std::make_unique<Reader<T>>(std::unique_ptr<detail::ReaderBackend<T>>(
        static_cast<detail::ReaderBackend<T>*>(std::move(e).value().release())));
  }

 private:
  template <typename T>
  detail::EndpointSpec Spec(const EndpointOptions& opts) const {
    detail::EndpointSpec s;
    s.topic = options_.topic_prefix + (opts.topic ? *opts.topic : std::string(MessageTraits<T>::kTopic));
    s.qos = opts.qos ? *opts.qos : QosFor(MessageTraits<T>::kQosClass);
    s.ignore_own_participant = opts.ignore_own_participant;
    return s;
  }

  std::unique_ptr<detail::ParticipantBackend> backend_;
  TransportOptions options_;
};

/// Creates a participant of `vendor`. Errors (unknown vendor, vendor not built, participant
/// creation failed) come back as TransportError.
Result<std::unique_ptr<Transport>> MakeTransport(Vendor vendor, const TransportOptions& options);

/// True if this build has `vendor` (kInProcess always).
bool VendorAvailable(Vendor vendor);

/// The Cyclone DDS XML configuration MakeTransport(kCycloneDds, options) uses (exposed for tests
/// and for tools that want to print it).
std::string CycloneConfigXml(const TransportOptions& options);

}  // namespace swarmtrack::transport
