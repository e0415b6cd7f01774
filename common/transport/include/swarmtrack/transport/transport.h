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
/// endpoint. Readers apply, identically for every vendor and after conversion: an emulated,
/// seeded delay per link, validation, a radio-range filter, seeded random (optionally distance
/// dependent) loss per link, and per-sender counters.
///
/// The reader pipeline, per sample, in this order:
///   1. arrival: the reader drains the sample from the vendor; counted as received. With a delay set,
///      a thread of the reader drains the vendor as soon as data arrives (so the arrival time does not
///      depend on when the application reads); without one, Take() and Wait() drain it.
///   2. delay (SetDelay): held until arrival + base + per_m * distance + jitter, first in first out per
///      link (a sample never overtakes an earlier one of the same sender). The whole radio delivers
///      late, so what the application sees (its validator, filter and Take) happens at the due time.
///      With a RunClock (SetRunClock, a lockstep run) the line holds a sample from its send stamp
///      (or its hop's send time, SetHopSchedule) until the run clock reads >= that + delay, and
///      SetLateHook hears of each sample due after the hop that needs it (QOS.md, "Radio
///      emulation"). The decisions are swarmtrack::radio's.
///   3. validation (SetValidator), range (SetRadioRange) and filter (SetFilter), loss (SetLoss).
///   4. Take() hands it to the application; counted as accepted.
/// Wait() wakes when a held sample becomes due (a timed wait on a condition variable, no polling).
/// The application's validator and filter always run in the thread that calls Take().

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"
#include "swarmtrack/radio/hop_schedule.h"
#include "swarmtrack/radio/radio.h"
#include "swarmtrack/transport/backend.h"
#include "swarmtrack/transport/messages.h"
#include "swarmtrack/transport/result.h"
#include "swarmtrack/transport/security.h"
#include "swarmtrack/transport/topics.h"

namespace swarmtrack::transport {

/// The run time of a lockstep run: the current step's simulated time (ClockTick sim_time_ns), set by
/// the process's lockstep loop (service::Participant) and moved on within the step to each radio
/// hop's read by the process that reads the hop (radio::HopSchedule: the estimator per round), and
/// read by its radio readers when RadioEmulation::run_time is set. Before the first Set nothing
/// held is due. Thread-safe.
class RunClock {
 public:
  /// The run time is now `sim_time_ns` (ns since the run's start).
  void Set(std::int64_t sim_time_ns) { ns_.store(sim_time_ns, std::memory_order_release); }
  core::TimePoint Now() const { return core::TimePoint{std::chrono::nanoseconds(ns_.load(std::memory_order_acquire))}; }

 private:
  std::atomic<std::int64_t> ns_{std::numeric_limits<std::int64_t>::min()};
};

/// Radio emulation a Transport applies by default to every reader of the inter-vehicle (radio)
/// topics it creates (ConsensusPacket, VehicleStatePacket): the delay, the loss per metre (added to the
/// loss the application sets with SetLoss; without a LossModel there is no loss) and the own position
/// for the link distance, learnt from the validated samples of the own vehicle (`receiver`) that carry
/// a position, unless the reader has a RadioRange (then its own position is used).
struct RadioEmulation {
  VehicleId receiver = kInvalidVehicle;
  std::uint64_t seed = 0;
  double delay_s = 0.0;
  double delay_per_m_s = 0.0;
  double delay_jitter_s = 0.0;
  double loss_per_m = 0.0;
  /// Lockstep: the delay is measured on the Transport's RunClock (Reader::SetRunClock), from the
  /// samples' send stamps, instead of the steady clock.
  bool run_time = false;
};

/// How the participants of a domain find each other (QOS.md, "Discovery").
enum class Discovery {
  /// SPDP by unicast to the well-known ports of `peers` (both vendors; needs no multicast and no
  /// root; the default). Discovery traffic grows faster than participants^2: up to ~100
  /// participants per host here (Cyclone 151 comes up in 80-131 s, Fast DDS 151 does not).
  kUnicast,
  /// SPDP by multicast (both vendors, interoperable); endpoint discovery and data stay unicast.
  /// Needs a multicast-capable interface: on one host `lo` with the MULTICAST flag (root:
  /// `ip link set lo multicast on`, or inside a network namespace), see LoopbackHasMulticast().
  kMulticast,
  /// Fast DDS discovery server at `discovery_server` (MakeDiscoveryServer): every participant is a
  /// client and hears only of the endpoints it matches, so discovery grows with participants
  /// instead of their square. Fast DDS only (Cyclone has no client: MakeTransport fails).
  kServer,
};
const char* ToString(Discovery discovery);
/// "unicast" | "multicast" | "server"; false (and *discovery untouched) for anything else.
bool ParseDiscovery(const std::string& text, Discovery* discovery);
/// True if the loopback interface can carry multicast (IFF_MULTICAST on `lo`), i.e.
/// Discovery::kMulticast works between processes of this host (this network namespace).
bool LoopbackHasMulticast();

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
  /// How participants find each other. kServer needs `discovery_server`.
  Discovery discovery = Discovery::kUnicast;
  /// Unicast discovery peers (Discovery::kUnicast, both vendors). Loopback has no multicast here,
  /// so the default makes every participant on this host find every other one.
  std::vector<std::string> peers{"127.0.0.1"};
  /// Discovery::kServer: the discovery server's UDPv4 address, "A.B.C.D:PORT".
  std::string discovery_server;
  /// Participants per host that unicast discovery must reach (Cyclone MaxAutoParticipantIndex,
  /// Fast DDS maxInitialPeersRange). Vendor defaults are 10 and 4.
  std::uint32_t max_participants_per_host = 100;
  /// Participant name (diagnostics only).
  std::string name = "swarmtrack";
  /// Radio emulation on the readers of the inter-vehicle topics this participant creates (see
  /// RadioEmulation); std::nullopt = none (each reader may still be configured by hand).
  std::optional<RadioEmulation> radio;
  /// DDS Security (security.h); std::nullopt = none. Fast DDS and Cyclone DDS only, not with
  /// `partition` (the security partitions replace it) nor Discovery::kServer. MakeTransport checks
  /// the files first (CheckSecurityFiles) and fails naming the bad one.
  std::optional<SecurityOptions> security;
};

/// Counters of one link (sender -> this reader): radio::LinkCounters (received, accepted,
/// dropped_range, dropped_loss, rejected, delayed, late, delay_sum_s, delay_max_s).
using LinkCounters = radio::LinkCounters;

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
  Vec3 OwnPosition() const {
    std::lock_guard lock(mu_);
    return own_;
  }
  /// 3D distance from the own position to `sender`; NaN when either is not finite.
  double Distance(const Vec3& sender) const {
    std::lock_guard lock(mu_);
    return radio::Distance(sender, own_);
  }
  /// True if `sender` is within C_r of the own position (3D distance). False when either position
  /// is not finite: a message whose origin cannot be placed is never used.
  bool InRange(const Vec3& sender) const {
    std::lock_guard lock(mu_);
    return radio::Within(own_, sender, range_m_);
  }
  /// The range test itself: |a - b| <= range_m (3D), false when either is not finite. One function
  /// for the readers' filter and for the network's range controller (swarmtrack netlab), so both
  /// decide alike on the same positions.
  static bool Within(const Vec3& a, const Vec3& b, double range_m) { return radio::Within(a, b, range_m); }

 private:
  mutable std::mutex mu_;
  double range_m_;
  Vec3 own_;
};

/// Seeded random loss per link (Reader::SetLoss): radio::LossModel. A sample from `sender` to
/// `receiver` is dropped with probability `probability` (or `probability_of(sample)` if set), plus
/// the reader's loss per metre (Reader::SetLossPerMetre) times the link distance, clamped to [0, 1];
/// drawn from Rng::Stream(seed, kRadioLoss, {sender, receiver}) in arrival order, or with
/// `packet_id` set KeyedUniform(seed, {kRadioLoss, channel, sender, receiver, packet_id(sample)}): a
/// function of the seed, the link and the packet, never of the order or time in which samples
/// arrive (sim::Radio draws the same, so a lossy lockstep run loses exactly the packets
/// `swarmtrack simulate` loses).
template <typename T>
using LossModel = radio::LossModel<T>;

/// Seeded emulated delay per link (receiver side, the same for every vendor): radio::DelayModel. A
/// sample from `sender` != `receiver` is held for base_s + per_m_s * distance + U[0, jitter_s), the
/// jitter drawn from Rng::Stream(seed, kRadioDelay, {sender, receiver, MessageKind}) in arrival order
/// (one draw per sample). The distance is the link's at arrival (SenderPosition of the sample to the
/// own position, see Reader::SetOwnPositionSource); unknown = 0. Samples of the receiver's own
/// vehicle and of types without a sender position never cross the radio and are not delayed (types
/// without a position: the distance term is 0, but they are delayed if a model is set on them
/// explicitly). Arrival is when the reader's pump thread drains the sample from the vendor (woken by
/// the vendor's data signal), independent of when the application reads.
using DelayModel = radio::DelayModel;

template <typename T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<detail::WriterBackend<T>> backend) : backend_(std::move(backend)) {}
  /// Publishes one sample (non-blocking for best-effort / keep-last).
  Status Write(const T& sample) {
    Status st = backend_->Write(sample);
    if (st.ok()) written_.fetch_add(1, std::memory_order_relaxed);
    return st;
  }
  /// Samples written successfully since creation (readable from any thread: heartbeats).
  std::uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  /// Matched readers (remote and local).
  Result<std::size_t> MatchedReaders() { return backend_->Matched(); }
  /// Waits until at least `count` readers matched (e.g. before the first reliable volatile write).
  Result<bool> WaitForReaders(std::size_t count, std::chrono::nanoseconds timeout) {
    return backend_->WaitForMatched(count, timeout);
  }
  /// Waits until every matched reliable reader acknowledged everything written (true), or the
  /// timeout (false). A process calls it before it exits: samples still in repair (lost on the
  /// wire, not yet resent) die with the writer, and the readers would never get them.
  Result<bool> WaitForAcknowledgments(std::chrono::nanoseconds timeout) {
    return backend_->WaitForAcknowledgments(timeout);
  }

 private:
  std::unique_ptr<detail::WriterBackend<T>> backend_;
  std::atomic<std::uint64_t> written_{0};
};

template <typename T>
class Reader {
 public:
  /// Keep-predicate on the converted sample; false = "dropped by range".
  using Filter = std::function<bool(const T&)>;
  /// Told of a sample the run-clock delay makes due after the hop that needs it (SetLateHook).
  using LateHook = std::function<void(const T&)>;
  /// When a sample crosses the radio on the run clock (SetHopSchedule).
  using HopOf = std::function<radio::Hop(const T&)>;
  /// Validation on the converted sample (e.g. protocol::IsValid); false = "rejected".
  using Validator = std::function<bool(const T&, std::string* why)>;
  /// Writer check on a validated sample (see SetWriterCheck).
  using WriterCheck = std::function<bool(const T&, std::uint64_t writer, std::string* why)>;

  explicit Reader(std::unique_ptr<detail::ReaderBackend<T>> backend) : backend_(std::move(backend)) {}
  ~Reader() {
    stop_pump_.store(true);
    if (pump_.joinable()) pump_.join();
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// At most this many samples are held by the emulated delay; one more arriving is dropped (counted
  /// as dropped_loss: the radio's queue overflowed), so a flooding writer cannot exhaust memory.
  static constexpr std::size_t kMaxHeld = radio::DelayLine<int>::kMaxHeld;

  /// Non-blocking: every new sample that is due (emulated delay) and passed validation, filter and
  /// loss, in arrival order per link (across links: in due order).
  Result<std::vector<T>> Take() { return TakeDue(nullptr); }

  /// Take() plus, per sample, its DDS writer and source timestamp (detail::SampleMeta; `meta` is
  /// replaced and has one entry per returned sample): for tools that record what they read.
  Result<std::vector<T>> TakeWithMeta(std::vector<detail::SampleMeta>* meta) {
    meta->clear();
    return TakeDue(meta);
  }

  /// Blocks (no polling) until data is available or the timeout; true if available. With an
  /// emulated delay, "available" means a held sample is due: the wait is on the vendor's data signal
  /// bounded by the earliest due time, and what arrives meanwhile is drained and held. Samples may
  /// still all be dropped by Take()'s filters.
  Result<bool> Wait(std::chrono::nanoseconds timeout) {
    timeout = std::clamp<std::chrono::nanoseconds>(timeout, std::chrono::nanoseconds::zero(), std::chrono::hours(24));
    if (std::shared_ptr<const RunClock> run = RunClockOf()) {
      // Run time moves only between steps: a held sample becomes due when the clock is set, never
      // while this waits, so only new arrivals (drained by Take) are waited for.
      {
        std::lock_guard lock(mu_);
        if (held_.HasDue(run->Now())) return true;
      }
      return backend_->Wait(timeout);
    }
    if (!pumped_.load()) {
      {
        std::unique_lock lock(mu_);
        if (held_.empty()) {
          lock.unlock();
          return backend_->Wait(timeout);  // no delay line: the vendor's own wait (the common path)
        }
      }
      Status st = Pull();  // a delay was set and removed: what is still held comes out at its due time
      if (!st.ok()) return st.error();
    }
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    std::unique_lock lock(mu_);
    for (;;) {
      const auto now = Clock::now();
      if (held_.HasDue(now)) return true;
      if (!pump_status_.ok()) return true;  // Take() reports it
      if (now >= deadline) return false;
      const auto next_due = held_.NextDue();
      const auto until = next_due ? std::min(*next_due, deadline) : deadline;
      if (pumped_.load()) {
        held_cv_.wait_until(lock, until);  // woken by the pump on arrival, else at the due time
      } else {
        lock.unlock();
        auto w = backend_->Wait(std::chrono::duration_cast<std::chrono::nanoseconds>(until - now) +
                                std::chrono::nanoseconds(1));
        if (!w.ok()) return w.error();
        Status st = Pull();
        if (!st.ok()) return st.error();
        lock.lock();
      }
    }
  }

  /// Like Wait(), but returns early only once at least `count` samples arrived since the last
  /// Take() (or at the timeout): for an application that knows how many it waits for (the n - 1
  /// packets of a consensus round), one wake-up instead of one per sample. Every arrival counts,
  /// also one that Take() will then drop, so the wait never outlasts the samples it needs.
  /// True if any sample is available. With an emulated delay (samples held) it is Wait().
  Result<bool> WaitFor(std::size_t count, std::chrono::nanoseconds timeout) {
    if (std::shared_ptr<const RunClock> run = RunClockOf()) {
      {
        std::lock_guard lock(mu_);
        if (held_.HasDue(run->Now())) return true;
      }
      return backend_->WaitFor(count, timeout);  // every arrival counts, a late one too (SetLateHook)
    }
    if (count > 1 && !pumped_.load()) {
      std::unique_lock lock(mu_);
      if (held_.empty()) {
        lock.unlock();
        return backend_->WaitFor(count, timeout);  // every backend clamps the timeout itself
      }
    }
    return Wait(timeout);
  }

  /// Wait(timeout) then Take().
  Result<std::vector<T>> WaitTake(std::chrono::nanoseconds timeout) {
    auto w = Wait(timeout);
    if (!w.ok()) return w.error();
    return Take();
  }
  /// WaitFor(count, timeout) then Take().
  Result<std::vector<T>> WaitTake(std::size_t count, std::chrono::nanoseconds timeout) {
    auto w = WaitFor(count, timeout);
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
  /// a sender position pass). Combined with SetFilter (both must keep). Its own position is also the
  /// one the link distance (delay, loss per metre) is measured from.
  void SetRadioRange(std::shared_ptr<const RadioRange> range) {
    std::lock_guard lock(mu_);
    range_ = std::move(range);
  }
  void SetValidator(Validator validator) {
    std::lock_guard lock(mu_);
    validator_ = std::move(validator);
  }
  /// Check of a validated sample against the DDS writer it came from (`writer`: vendor-local
  /// identity, equal for the samples of one writer, 0 unknown, e.g. in-process); false =
  /// "rejected". Runs after the validator, before range, filter and loss.
  void SetWriterCheck(WriterCheck check) {
    std::lock_guard lock(mu_);
    writer_check_ = std::move(check);
  }
  /// Seeded random loss per link; std::nullopt disables.
  void SetLoss(std::optional<LossModel<T>> loss) {
    std::lock_guard lock(mu_);
    loss_.Set(std::move(loss));
  }
  /// Loss probability added per metre of link distance (>= 0) to the LossModel's; applies only while
  /// a LossModel is set (it gives the seed and the stream).
  void SetLossPerMetre(double per_m) {
    std::lock_guard lock(mu_);
    loss_.SetPerMetre(per_m);
  }
  /// Seeded emulated delay per link; std::nullopt (or an inactive model) disables it for samples that
  /// arrive from now on (the held ones are still delivered at their due time).
  /// The first active model starts the reader's pump thread (it drains the vendor on arrival).
  void SetDelay(std::optional<DelayModel> delay) {
    std::lock_guard lock(mu_);
    delay_.reset();
    if (delay && delay->active()) delay_.emplace(*delay, static_cast<std::uint64_t>(MessageTraits<T>::kKind));
    if (delay_ && !run_clock_ && !pump_.joinable()) {
      pumped_.store(true);
      pump_ = std::thread([this] { Pump(); });
    }
  }
  /// Measures the emulated delay on `clock` (a lockstep run's time) instead of the steady clock:
  /// a sample sent at run time t (its header.stamp_ns) with delay d is held until the clock reads
  /// >= t + d (first in first out per sender), so the delay costs no wall time. No pump thread:
  /// Take() drains the vendor. Set it before SetDelay.
  void SetRunClock(std::shared_ptr<const RunClock> clock) {
    std::lock_guard lock(mu_);
    run_clock_ = std::move(clock);
  }
  /// With a run clock: `hook` is told (in the thread that calls Take(), before validation) of every
  /// sample that arrives with a delay that makes it due after the hop that needs it (SetHopSchedule;
  /// without one, after its own send stamp), i.e. not usable at the read it was sent for: whoever
  /// waits for it can stop waiting (it comes out later). Counted `late` with or without a hook.
  void SetLateHook(LateHook hook) {
    std::lock_guard lock(mu_);
    late_hook_ = std::move(hook);
  }
  /// With a run clock: `hop` says when each sample leaves (its delay counts from hop.sent) and by
  /// when it is needed (hop.needed, the read of its hop; later is late), e.g. radio::HopSchedule's
  /// hops of a lockstep step. Unset: both are the sample's send stamp (header.stamp_ns), so any
  /// delay makes it late. Called before validation: it must accept any sample.
  void SetHopSchedule(HopOf hop) {
    std::lock_guard lock(mu_);
    hop_of_ = std::move(hop);
  }
  /// Own position for the link distance when no RadioRange is set. With `learn_from` a vehicle id,
  /// every validated sample of that sender with a finite SenderPosition() updates it.
  void SetOwnPositionSource(std::shared_ptr<RadioRange> own, VehicleId learn_from = kInvalidVehicle) {
    std::lock_guard lock(mu_);
    own_position_ = std::move(own);
    learn_from_ = learn_from;
  }
  /// Samples currently held by the emulated delay.
  std::size_t Held() const {
    std::lock_guard lock(mu_);
    return held_.size();
  }

  /// Counters per sender, since creation.
  std::map<VehicleId, LinkCounters> Counters() const {
    std::lock_guard lock(mu_);
    return counters_;
  }
  LinkCounters Total() const {
    std::lock_guard lock(mu_);
    return radio::Sum(counters_);
  }
  std::string LastRejection() const {
    std::lock_guard lock(mu_);
    return last_rejection_;
  }

 private:
  using Clock = std::chrono::steady_clock;

  /// The pump thread: blocks on the vendor's data signal and drains every arrival into the delay line
  /// at once. The slice bounds only the reaction to the reader's destruction.
  void Pump() {
    constexpr auto kSlice = std::chrono::milliseconds(50);
    while (!stop_pump_.load()) {
      auto w = backend_->Wait(kSlice);
      Status st = w.ok() ? (w.value() ? Pull() : Status::Ok()) : Status(w.error());
      if (!st.ok()) {
        std::lock_guard lock(mu_);
        pump_status_ = st;
      }
      if (!w.ok() || (w.value() && !st.ok())) {
        // A failing vendor: do not spin on it (the error is reported by the next Take()).
        std::unique_lock lock(mu_);
        held_cv_.wait_for(lock, kSlice, [&] { return stop_pump_.load(); });
      }
    }
  }

  /// Take() and TakeWithMeta(): pulls when no pump thread does, reports the pump's last error once,
  /// then releases what is due (with `meta`, where each sample came from).
  Result<std::vector<T>> TakeDue(std::vector<detail::SampleMeta>* meta) {
    if (!pumped_.load()) {
      Status st = Pull();
      if (!st.ok()) return st.error();
    }
    std::lock_guard lock(mu_);
    if (!pump_status_.ok()) {
      const TransportError e = pump_status_.error();
      pump_status_ = Status::Ok();
      return e;
    }
    return ReleaseDue(run_clock_ ? run_clock_->Now() : Clock::now(), meta);
  }

  /// Drains the vendor (non-blocking) into the delay line; arrival time = now. Called by the pump
  /// thread only while it runs (one drainer keeps the arrival order).
  Status Pull() {
    std::vector<T> raw;
    std::vector<detail::SampleMeta> meta;
    std::vector<detail::Rejection> rejected;
    Status st = backend_->TakeWithMeta(raw, meta, rejected);
    meta.resize(raw.size());
    if (!st.ok()) return st;
    if (raw.empty() && rejected.empty()) return {};
    const auto now = Clock::now();
    std::lock_guard lock(mu_);
    for (const auto& r : rejected) {
      LinkCounters& c = counters_[r.sender];
      ++c.received;
      ++c.rejected;
      last_rejection_ = r.reason;
    }
    for (std::size_t i = 0; i < raw.size(); ++i) Admit(std::move(raw[i]), meta[i], now);
    held_cv_.notify_all();
    return {};
  }

  /// Schedules one arrived sample (mu_ held).
  void Admit(T&& s, const detail::SampleMeta& writer, Clock::time_point now) {
    const VehicleId sender = s.header.sender;
    LinkCounters& c = counters_[sender];
    ++c.received;
    // The delay is drawn before the line may overflow: one draw per arrival, as ever.
    const double delay_s = delay_ ? delay_->Draw(sender, delay_->model().per_m_s > 0.0 ? LinkDistance(s) : kNaN) : 0.0;
    if (run_clock_) {
      // On the run clock the arrival is the send time: the line holds it until send + delay.
      const core::TimePoint stamp{std::chrono::nanoseconds(s.header.stamp_ns)};
      const radio::Hop hop = hop_of_ ? hop_of_(s) : radio::Hop{stamp, stamp};
      std::optional<T> late;
      if (late_hook_) late = s;
      core::TimePoint due{};
      if (held_.Admit(sender, HeldSample{std::move(s), writer}, hop.sent, delay_s, &c, &due) && due > hop.needed) {
        ++c.late;
        if (late) late_hook_(*late);
      }
      return;
    }
    held_.Admit(sender, HeldSample{std::move(s), writer}, now, delay_s, &c);
  }

  /// Runs every held sample due at `now` through validation, range, filter and loss (mu_ held).
  std::vector<T> ReleaseDue(Clock::time_point now, std::vector<detail::SampleMeta>* meta) {
    std::vector<T> out;
    while (std::optional<HeldSample> due = held_.PopDue(now)) {
      T s = std::move(due->sample);
      const detail::SampleMeta sample_meta = due->meta;
      const std::uint64_t writer = sample_meta.writer;
      const VehicleId sender = s.header.sender;
      LinkCounters& c = counters_[sender];
      std::string why;
      if (validator_ && !validator_(s, &why)) {
        ++c.rejected;
        last_rejection_ = why;
        continue;
      }
      if (writer_check_ && !writer_check_(s, writer, &why)) {
        ++c.rejected;
        last_rejection_ = why;
        continue;
      }
      if (own_position_ && sender == learn_from_) {
        if (const std::optional<Vec3> p = SenderPosition(s); p && p->allFinite()) own_position_->SetOwnPosition(*p);
      }
      if (!PassesRange(s)) {
        ++c.dropped_range;
        continue;
      }
      if (loss_.Lost(sender, s, [&] { return LinkDistance(s); })) {
        ++c.dropped_loss;
        continue;
      }
      ++c.accepted;
      out.push_back(std::move(s));
      if (meta != nullptr) meta->push_back(sample_meta);
    }
    return out;
  }

  std::shared_ptr<const RunClock> RunClockOf() const {
    std::lock_guard lock(mu_);
    return run_clock_;
  }

  /// Distance of the link the sample came over: its SenderPosition() to the own position (the
  /// RadioRange's, else the own-position source); NaN when unknown.
  double LinkDistance(const T& s) const {
    const std::optional<Vec3> p = SenderPosition(s);
    if (!p) return kNaN;
    if (range_) {
      const double d = range_->Distance(*p);
      if (std::isfinite(d)) return d;
    }
    return own_position_ ? own_position_->Distance(*p) : kNaN;
  }

  bool PassesRange(const T& s) const {
    if (range_) {
      const std::optional<Vec3> p = SenderPosition(s);
      if (p && !range_->InRange(*p)) return false;
    }
    return !filter_ || filter_(s);
  }

  std::unique_ptr<detail::ReaderBackend<T>> backend_;
  mutable std::mutex mu_;
  Filter filter_;
  Validator validator_;
  std::shared_ptr<const RadioRange> range_;
  radio::LinkLoss<T> loss_;                 ///< SetLoss, SetLossPerMetre
  std::optional<radio::LinkDelays> delay_;  ///< SetDelay (active models only)
  struct HeldSample {
    T sample;
    detail::SampleMeta meta;  ///< writer (ReaderBackend::TakeWithMeta identity, 0 unknown), source time
  };
  WriterCheck writer_check_;
  std::shared_ptr<const RunClock> run_clock_;  ///< SetRunClock: delay on the run time
  LateHook late_hook_;
  HopOf hop_of_;                       ///< SetHopSchedule: each sample's hop on the run clock
  radio::DelayLine<HeldSample> held_;  ///< the delay line (every sample passes it; due = arrival without delay)
  std::shared_ptr<RadioRange> own_position_;
  VehicleId learn_from_ = kInvalidVehicle;
  std::map<VehicleId, LinkCounters> counters_;
  std::string last_rejection_;
  std::condition_variable held_cv_;  ///< with mu_: the pump admitted samples
  Status pump_status_;               ///< the pump's last vendor error (reported by Take())
  std::atomic<bool> pumped_{false};  ///< the pump thread drains the vendor
  std::atomic<bool> stop_pump_{false};
  std::thread pump_;                 ///< last member: it uses all the others
};

// The delay streams are keyed by MessageKind; sim::Radio keys them by the radio component's kinds.
static_assert(static_cast<std::uint64_t>(MessageKind::kVehicleState) == radio::kVehicleStateKind &&
                  static_cast<std::uint64_t>(MessageKind::kConsensus) == radio::kConsensusKind,
              "the radio's delay stream kinds must be the transport's MessageKind values");

/// The inter-vehicle topics: what a vehicle receives over its radio (TransportOptions::radio).
template <typename T>
inline constexpr bool kIsRadioTopic = std::is_same_v<T, ConsensusPacket> || std::is_same_v<T, VehicleStatePacket>;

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
      : backend_(std::move(backend)), options_(std::move(options)),
        own_position_(std::make_shared<RadioRange>(std::numeric_limits<double>::infinity())) {}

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
    auto reader = std::make_unique<Reader<T>>(std::unique_ptr<detail::ReaderBackend<T>>(
        static_cast<detail::ReaderBackend<T>*>(std::move(e).value().release())));
    if constexpr (kIsRadioTopic<T>) {
      if (options_.radio) {
        const RadioEmulation& r = *options_.radio;
        const DelayModel delay{r.seed, r.receiver, r.delay_s, r.delay_per_m_s, r.delay_jitter_s};
        if (r.run_time && delay.active()) reader->SetRunClock(run_clock_);  // else nothing is held
        reader->SetDelay(delay);
        reader->SetLossPerMetre(r.loss_per_m);
        reader->SetOwnPositionSource(own_position_, r.receiver);
      }
    }
    return reader;
  }

  /// The own position the radio emulation measures link distances from (learnt from the own
  /// vehicle's samples; an application may also set it).
  std::shared_ptr<RadioRange> own_position() const { return own_position_; }
  /// The run clock of the readers with RadioEmulation::run_time (the lockstep loop sets it).
  std::shared_ptr<RunClock> run_clock() const { return run_clock_; }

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
  std::shared_ptr<RadioRange> own_position_;
  std::shared_ptr<RunClock> run_clock_ = std::make_shared<RunClock>();
};

/// Creates a participant of `vendor`. Errors (unknown vendor, vendor not built, participant
/// creation failed) come back as TransportError.
Result<std::unique_ptr<Transport>> MakeTransport(Vendor vendor, const TransportOptions& options);

/// A running Fast DDS discovery server (Discovery::kServer): a participant that only relays
/// discovery. Its clients keep the endpoints they already matched if it stops, but new ones are not
/// discovered until it is back (same address: clients reconnect by themselves).
class DiscoveryServer {
 public:
  virtual ~DiscoveryServer() = default;
  /// "A.B.C.D:PORT" it listens on.
  virtual std::string address() const = 0;
  /// Client participants it currently knows.
  virtual std::size_t participants() const = 0;
};

/// Starts a discovery server listening on `options.discovery_server` ("A.B.C.D:PORT"), for the
/// participants of `options.domain_id` created with Discovery::kServer and the same address. Its
/// GUID prefix is derived from the port (ServerGuidPrefix), so servers of runs on other ports never
/// mix. Fast DDS builds only; errors (bad address, port taken) come back as TransportError.
Result<std::unique_ptr<DiscoveryServer>> MakeDiscoveryServer(const TransportOptions& options);

/// A UDP port on 127.0.0.1 that is free now (the kernel's pick), or 0 if none could be had: for a
/// discovery server started a moment later (another process taking it in between makes that
/// server fail, with an error naming the address).
std::uint16_t FreeLoopbackUdpPort();

/// An IPv4 address and UDP port, e.g. a discovery server's.
struct UdpAddress {
  std::string host;        ///< "A.B.C.D"
  std::uint16_t port = 0;  ///< 1..65535
};
/// Parses "A.B.C.D:PORT" (port 1..65535); an error (source "transport", code -1) naming what is
/// wrong ("'x.y' is not an IPv4 address (A.B.C.D)").
Result<UdpAddress> ParseUdpAddress(const std::string& text);

/// True if this build has `vendor` (kInProcess always).
bool VendorAvailable(Vendor vendor);

/// What a vendor offers in this build (all false when it is not compiled in).
struct VendorCapabilities {
  bool available = false;         ///< compiled into this build
  bool discovery_server = false;  ///< Discovery::kServer clients and MakeDiscoveryServer
  bool security = false;          ///< TransportOptions::security (the DDS Security plugins)
};
VendorCapabilities CapabilitiesOf(Vendor vendor);

/// The error text for Discovery::kServer on a vendor without a discovery-server client (MakeTransport's,
/// and the services' when they check their options).
std::string NoDiscoveryServerText(Vendor vendor);

/// The Cyclone DDS XML configuration MakeTransport(kCycloneDds, options) uses (exposed for tests
/// and for tools that want to print it).
std::string CycloneConfigXml(const TransportOptions& options);

}  // namespace swarmtrack::transport
