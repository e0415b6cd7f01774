#pragma once
/// The emulated radio, one model for every path a radio packet takes: the in-process simulator
/// (sim::Radio, `swarmtrack simulate`) and every transport reader of the DDS services
/// (transport::Reader, `swarmtrack launch`). Pure: Eigen and core only, no DDS, no threads, no
/// clock of its own (the time comes in as an argument, so the same delay line runs on the host's
/// steady clock or on a lockstep run's simulated time).
///
/// The decisions, per packet from `sender` to `receiver`:
///   range  Within(sender position, receiver position, C_r): a packet whose origin cannot be placed
///          (a position not finite) is never heard.
///   delay  base_s + per_m_s * distance + U[0, jitter_s), the jitter drawn from
///          Rng::Stream(seed, kRadioDelay, {sender, receiver, kind}), one draw per packet in the
///          link's order; held first in first out per sender (a packet never overtakes an earlier
///          one of the same sender) in a DelayLine.
///   loss   p = probability + per_m * distance, clamped to [0, 1] (NaN: 1). Drawn either keyed,
///          KeyedUniform(seed, {kRadioLoss, channel, sender, receiver, packet id}) < p (a function of
///          the packet, never of the order or time of arrival: a lossy lockstep run loses exactly the
///          packets `simulate` loses), or from the link's stream Rng::Stream(seed, kRadioLoss,
///          {sender, receiver}), one draw per packet whatever p is.
/// and the counters of each link (LinkCounters) they update.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <utility>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/core/random.h"
#include "swarmtrack/core/types.h"

namespace swarmtrack::radio {

/// Counters of one directed link (sender -> receiver).
struct LinkCounters {
  std::uint64_t received = 0;       ///< every packet that arrived from the sender (was offered to the link)
  std::uint64_t accepted = 0;       ///< handed on (to the application / the receiving process)
  std::uint64_t dropped_range = 0;  ///< dropped by the range test (or a reader's filter predicate)
  std::uint64_t dropped_loss = 0;   ///< dropped by emulated random loss (or the delay line overflowing)
  std::uint64_t rejected = 0;       ///< failed conversion or validation (transport readers)
  std::uint64_t delayed = 0;        ///< held by the emulated delay (applied delay > 0) when it arrived
  std::uint64_t late = 0;           ///< due after the read of the hop it was sent for (radio::HopSchedule): a
                                    ///< consensus packet unused, a vehicle state heard at a later step
  double delay_sum_s = 0.0;         ///< sum of the delays applied to the delayed packets, s
  double delay_max_s = 0.0;         ///< largest delay applied, s
  /// Mean delay applied to the delayed packets (0 when none), s.
  double mean_delay_s() const { return delayed > 0 ? delay_sum_s / static_cast<double>(delayed) : 0.0; }
  /// Adds `o` (counts and sums; the maximum of the maxima).
  void Add(const LinkCounters& o);
};

/// The sum of the counters of every link.
LinkCounters Sum(const std::map<VehicleId, LinkCounters>& links);

// ---------------------------------------------------------------------------------------------
// Range

/// 3D distance |a - b|, m; NaN when either is not finite.
double Distance(const Vec3& a, const Vec3& b);
/// The range test: |a - b| <= range_m (3D), false when either is not finite. One function for the
/// simulator, the readers' filter and the network's range controller (swarmtrack netlab).
bool Within(const Vec3& a, const Vec3& b, double range_m);

// ---------------------------------------------------------------------------------------------
// Loss

/// Loss probability of one packet over a link of `distance_m` (NaN: unknown, the per-metre term is
/// 0): probability + per_m * distance, clamped to [0, 1]; NaN (a NaN probability) counts as 1.
double LossProbability(double probability, double per_m, double distance_m);

/// The keyed loss draw: true (lost) when KeyedUniform(seed, {kRadioLoss, channel, sender, receiver,
/// packet_id}) < p. Never lost when p <= 0 (no hash is computed).
bool KeyedLoss(std::uint64_t seed, std::uint64_t channel, VehicleId sender, VehicleId receiver, std::uint64_t packet_id,
               double p);

/// How a receiver loses packets of type T (a transport reader's SetLoss). A packet from `sender` to
/// `receiver` is dropped with probability `probability` (or `probability_of(packet)` if set), plus
/// LinkLoss's loss per metre times the link distance, clamped to [0, 1]. With `packet_id` set the
/// draw is keyed (KeyedLoss with `channel`), else from the link's stream in arrival order.
template <typename T>
struct LossModel {
  std::uint64_t seed = 0;
  VehicleId receiver = kInvalidVehicle;
  double probability = 0.0;
  std::function<double(const T&)> probability_of;
  std::function<std::uint64_t(const T&)> packet_id;
  std::uint64_t channel = 0;
};

/// The stream draws of one receiver: one Rng::Stream(seed, kRadioLoss, {sender, receiver}) per
/// sender, one draw per packet whatever p is (so a change of p changes no later draw).
class LinkLossStreams {
 public:
  LinkLossStreams() = default;
  LinkLossStreams(std::uint64_t seed, VehicleId receiver) : seed_(seed), receiver_(receiver) {}
  /// True (lost) when the sender's next uniform is < p.
  bool Draw(VehicleId sender, double p);

 private:
  std::uint64_t seed_ = 0;
  VehicleId receiver_ = kInvalidVehicle;
  std::map<VehicleId, Rng> streams_;
};

/// The loss decision of one receiver for packets of type T: a LossModel plus a loss per metre.
template <typename T>
class LinkLoss {
 public:
  /// std::nullopt: nothing is lost (the loss per metre needs a model too: it gives seed and stream).
  /// Restarts the link streams.
  void Set(std::optional<LossModel<T>> model) {
    model_ = std::move(model);
    streams_ = model_ ? LinkLossStreams(model_->seed, model_->receiver) : LinkLossStreams();
  }
  /// Probability added per metre of link distance, 1/m (not finite or <= 0: none).
  void SetPerMetre(double per_m) { per_m_ = std::isfinite(per_m) && per_m > 0.0 ? per_m : 0.0; }
  bool active() const { return model_.has_value(); }
  double per_metre() const { return per_m_; }

  /// Whether packet `s` from `sender` is lost. `distance` () -> m (NaN unknown) is called only when a
  /// loss per metre is set. Without a model: false.
  template <typename DistanceFn>
  bool Lost(VehicleId sender, const T& s, DistanceFn&& distance) {
    if (!model_) return false;
    const double base = model_->probability_of ? model_->probability_of(s) : model_->probability;
    const double p = LossProbability(base, per_m_, per_m_ > 0.0 ? distance() : kNaN);
    if (model_->packet_id)
      return KeyedLoss(model_->seed, model_->channel, sender, model_->receiver, model_->packet_id(s), p);
    return streams_.Draw(sender, p);
  }

 private:
  std::optional<LossModel<T>> model_;
  double per_m_ = 0.0;
  LinkLossStreams streams_;
};

// ---------------------------------------------------------------------------------------------
// Delay

/// Seeded emulated delay of one receiver: a packet from `sender` != `receiver` is held for
/// base_s + per_m_s * distance + U[0, jitter_s) (LinkDelays). Packets of the receiver's own vehicle
/// never cross the radio and are not delayed.
struct DelayModel {
  std::uint64_t seed = 0;
  VehicleId receiver = kInvalidVehicle;
  double base_s = 0.0;    ///< s
  double per_m_s = 0.0;   ///< s per metre of link distance
  double jitter_s = 0.0;  ///< upper bound of the uniform jitter, s
  bool active() const { return base_s > 0.0 || per_m_s > 0.0 || jitter_s > 0.0; }
};

/// Packet kinds of the two radio topics in the delay streams' key: the transport's MessageKind
/// values (transport.h asserts they agree), so a receiver's jitter draws are the same in
/// `simulate` (sim::Radio) and in a transport reader.
inline constexpr std::uint64_t kVehicleStateKind = 0;
inline constexpr std::uint64_t kConsensusKind = 3;

/// The delay draws of one receiver and one packet kind: Rng::Stream(seed, kRadioDelay, {sender,
/// receiver, kind}) per sender, one draw per packet.
class LinkDelays {
 public:
  LinkDelays() = default;
  /// `kind`: the packet class (transport::MessageKind, sim::Channel), part of the stream key.
  LinkDelays(const DelayModel& model, std::uint64_t kind) : model_(model), kind_(kind) {}
  const DelayModel& model() const { return model_; }
  /// The delay of the next packet from `sender` over a link of `distance_m` (NaN: unknown, no
  /// per-metre term), s. 0 and no draw for the receiver's own packets.
  double Draw(VehicleId sender, double distance_m);

 private:
  DelayModel model_{};
  std::uint64_t kind_ = 0;
  std::map<VehicleId, Rng> streams_;
};

/// Packets held by the emulated delay until their due time, first in first out per sender. The
/// time is whatever the owner measures in (the host's steady clock for a real-time reader, a
/// lockstep run's simulated time for sim::Radio): the line itself never reads a clock.
template <typename Item>
class DelayLine {
 public:
  /// At most this many packets are held; one more is dropped (counted as dropped_loss: the radio's
  /// queue overflowed), so a flooding writer cannot exhaust memory.
  static constexpr std::size_t kMaxHeld = 65536;

  /// Holds `item` from `sender`, arrived at `now`, until now + delay_s, but never before the
  /// sender's previous held item. Counts on `c`: `delayed` and the delay sums when the applied delay
  /// (due - now) is > 0, `dropped_loss` when full. False when dropped; else `*due` (if given) is
  /// the time it comes out.
  bool Admit(VehicleId sender, Item item, core::TimePoint now, double delay_s, LinkCounters* c,
             core::TimePoint* due_out = nullptr) {
    if (held_.size() >= kMaxHeld) {
      ++c->dropped_loss;
      return false;
    }
    core::TimePoint due = now + core::Seconds(delay_s);
    auto last = last_due_.find(sender);
    if (last != last_due_.end()) due = std::max(due, last->second);
    last_due_[sender] = due;
    const double applied_s = std::chrono::duration<double>(due - now).count();
    if (applied_s > 0.0) {
      ++c->delayed;
      c->delay_sum_s += applied_s;
      c->delay_max_s = std::max(c->delay_max_s, applied_s);
    }
    held_.emplace(due, std::move(item));  // equal due times keep arrival order (multimap)
    if (due_out != nullptr) *due_out = due;
    return true;
  }
  /// The earliest held item, if it is due at `now`, removed; std::nullopt otherwise.
  std::optional<Item> PopDue(core::TimePoint now) {
    if (held_.empty() || held_.begin()->first > now) return std::nullopt;
    Item item = std::move(held_.begin()->second);
    held_.erase(held_.begin());
    if (held_.empty()) last_due_.clear();  // nothing to stay behind: FIFO starts afresh
    return item;
  }
  /// True if an item is due at `now`.
  bool HasDue(core::TimePoint now) const { return !held_.empty() && held_.begin()->first <= now; }
  /// Due time of the earliest held item.
  std::optional<core::TimePoint> NextDue() const {
    if (held_.empty()) return std::nullopt;
    return held_.begin()->first;
  }
  bool empty() const { return held_.empty(); }
  std::size_t size() const { return held_.size(); }

 private:
  std::multimap<core::TimePoint, Item> held_;      ///< by due time
  std::map<VehicleId, core::TimePoint> last_due_;  ///< per sender: due time of its newest held item
};

}  // namespace swarmtrack::radio
