#include "swarmtrack/radio/radio.h"

namespace swarmtrack::radio {

void LinkCounters::Add(const LinkCounters& o) {
  received += o.received;
  accepted += o.accepted;
  dropped_range += o.dropped_range;
  dropped_loss += o.dropped_loss;
  rejected += o.rejected;
  delayed += o.delayed;
  late += o.late;
  delay_sum_s += o.delay_sum_s;
  delay_max_s = std::max(delay_max_s, o.delay_max_s);
}

LinkCounters Sum(const std::map<VehicleId, LinkCounters>& links) {
  LinkCounters t;
  for (const auto& [sender, c] : links) t.Add(c);
  return t;
}

double Distance(const Vec3& a, const Vec3& b) {
  if (!a.allFinite() || !b.allFinite()) return kNaN;
  return (a - b).norm();
}

bool Within(const Vec3& a, const Vec3& b, double range_m) {
  if (!a.allFinite() || !b.allFinite()) return false;
  return (a - b).norm() <= range_m;
}

double LossProbability(double probability, double per_m, double distance_m) {
  double p = probability;
  if (per_m > 0.0 && std::isfinite(distance_m)) p += per_m * distance_m;
  return std::isfinite(p) ? std::clamp(p, 0.0, 1.0) : 1.0;
}

bool KeyedLoss(std::uint64_t seed, std::uint64_t channel, VehicleId sender, VehicleId receiver, std::uint64_t packet_id,
               double p) {
  if (!(p > 0.0)) return false;
  return KeyedUniform(
             seed, {static_cast<std::uint64_t>(StreamPurpose::kRadioLoss), channel, sender, receiver, packet_id}) < p;
}

bool LinkLossStreams::Draw(VehicleId sender, double p) {
  auto it = streams_.find(sender);
  if (it == streams_.end()) {
    it = streams_.emplace(sender, Rng::Stream(seed_, StreamPurpose::kRadioLoss, {sender, receiver_})).first;
  }
  return it->second.Uniform() < p;  // one draw per packet, whatever p is: reproducible
}

double LinkDelays::Draw(VehicleId sender, double distance_m) {
  if (sender == model_.receiver) return 0.0;
  auto it = streams_.find(sender);
  if (it == streams_.end()) {
    it =
        streams_.emplace(sender, Rng::Stream(model_.seed, StreamPurpose::kRadioDelay, {sender, model_.receiver, kind_}))
            .first;
  }
  const double jitter = it->second.Uniform() * model_.jitter_s;  // one draw per packet: reproducible
  return model_.base_s + jitter + (std::isfinite(distance_m) ? model_.per_m_s * distance_m : 0.0);
}

}  // namespace swarmtrack::radio
