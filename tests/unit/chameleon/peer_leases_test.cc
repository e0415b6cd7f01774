// chameleon::PeerLeases on a fake clock: a peer that reaches the step's time within the lease is
// waited for and used, one that does not is dropped when the lease runs out and rejoins once it
// has caught up. Reports arrive at scripted times; core::WaitUntil plays the service's wait.
#include "swarmtrack/chameleon/peer_leases.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::chameleon {
namespace {

using namespace std::chrono_literals;

constexpr core::Duration kLease = 2s;
constexpr std::int64_t kDtNs = 500'000'000;  // steps 0.5 s apart in simulation time

TargetReport Report(VehicleId source, std::uint32_t target, std::uint64_t step) {
  TargetReport r;
  r.source = source;
  r.target = target;
  r.step = step;
  r.stamp_ns = static_cast<std::int64_t>(step) * kDtNs;
  r.position = Vec2(1.0, 2.0);
  r.variance_m2 = 1.0;
  r.position_covariance = Mat2::Identity();
  return r;
}

/// Peers 1 (targets 0 and 1) and 2 (target 0); reports arriving at scripted times.
class Harness {
 public:
  Harness() : leases_({{1, {0, 1}}, {2, {0}}}, kLease), clock_(core::TimePoint{} + 10s) {}

  void At(core::Duration after_now, const TargetReport& r) {
    script_.push_back({clock_.Now() + after_now, r});
    std::stable_sort(script_.begin(), script_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  void Poll(core::Duration timeout) {
    const core::TimePoint until = clock_.Now() + timeout;
    clock_.SleepUntil(next_ < script_.size() && script_[next_].first <= until ? script_[next_].first : until);
    while (next_ < script_.size() && script_[next_].first <= clock_.Now()) reports_.Add(script_[next_++].second);
  }
  /// One step's peer wait as the service runs it; returns {back, dropped}.
  std::pair<std::vector<VehicleId>, std::vector<VehicleId>> Step(std::uint64_t k) {
    const std::int64_t t_k = static_cast<std::int64_t>(k) * kDtNs;
    auto back = leases_.Rejoin(reports_, t_k);
    leases_.BeginLease(clock_.Now());
    complete_ = core::WaitUntil(
        clock_, leases_.lease_deadline(), [this](core::Duration t) { Poll(t); },
        [&] { return leases_.Complete(reports_, t_k); });
    return {back, leases_.Expire(reports_, t_k)};
  }

  PeerLeases leases_;
  core::FakeClock clock_;
  PeerReports reports_;
  bool complete_ = false;

 private:
  std::vector<std::pair<core::TimePoint, TargetReport>> script_;
  std::size_t next_ = 0;
};

TEST(PeerLeases, PeersThatReachTheStepWithinTheLeaseAreWaitedForAndKept) {
  Harness h;
  const core::TimePoint start = h.clock_.Now();
  h.At(300ms, Report(1, 0, 0));
  h.At(400ms, Report(2, 0, 0));
  h.At(700ms, Report(1, 1, 0));  // 1 has reached t_0 only once both of its targets did
  const auto [back, dropped] = h.Step(0);
  EXPECT_TRUE(h.complete_);
  EXPECT_EQ(h.clock_.Now(), start + 700ms) << "the wait ends with the last peer, not at the lease";
  EXPECT_TRUE(back.empty());
  EXPECT_TRUE(dropped.empty());
  EXPECT_EQ(h.leases_.drops(), 0U);
}

TEST(PeerLeases, ReachedNeedsEverySharedTargetAtOrAfterTheTime) {
  Harness h;
  h.reports_.Add(Report(1, 0, 3));
  EXPECT_FALSE(h.leases_.Reached(h.reports_, 1, 3 * kDtNs)) << "target 1 of peer 1 missing";
  h.reports_.Add(Report(1, 1, 2));
  EXPECT_FALSE(h.leases_.Reached(h.reports_, 1, 3 * kDtNs)) << "target 1 only at an earlier time";
  h.reports_.Add(Report(1, 1, 4));
  EXPECT_TRUE(h.leases_.Reached(h.reports_, 1, 3 * kDtNs)) << "a later report means the peer passed t";
  EXPECT_FALSE(h.leases_.Reached(h.reports_, 7, 0)) << "not a peer";
}

TEST(PeerLeases, LeaseExpiresOnASilentPeerThatIsThenNotWaitedForAndComesBack) {
  Harness h;
  core::TimePoint start = h.clock_.Now();
  h.At(100ms, Report(1, 0, 0));
  h.At(100ms, Report(1, 1, 0));
  h.At(kLease + 1ms, Report(2, 0, 0));  // 1 ms after the lease: too late for step 0
  auto [back, dropped] = h.Step(0);
  EXPECT_FALSE(h.complete_);
  EXPECT_EQ(h.clock_.Now(), start + kLease) << "the wait lasted exactly the lease";
  EXPECT_EQ(dropped, (std::vector<VehicleId>{2}));
  EXPECT_TRUE(h.leases_.Dropped(2));
  EXPECT_FALSE(h.leases_.Dropped(1));
  EXPECT_EQ(h.leases_.drops(), 1U);

  // Step 1: 2 is not waited for; its late report of t_0 has not caught up with t_1.
  start = h.clock_.Now();
  h.At(50ms, Report(1, 0, 1));
  h.At(50ms, Report(1, 1, 1));
  std::tie(back, dropped) = h.Step(1);
  EXPECT_TRUE(h.complete_);
  EXPECT_EQ(h.clock_.Now(), start + 50ms) << "a dropped peer does not stall the step";
  EXPECT_TRUE(back.empty()) << "2 reached t_0, not t_1";
  EXPECT_TRUE(dropped.empty()) << "a dropped peer is not dropped again";
  EXPECT_TRUE(h.leases_.Dropped(2));
  EXPECT_EQ(h.leases_.drops(), 1U);

  // 2 catches up (a report of t_3) before step 2: back at its start, and waited for again.
  h.reports_.Add(Report(2, 0, 3));
  h.At(10ms, Report(1, 0, 2));
  h.At(10ms, Report(1, 1, 2));
  std::tie(back, dropped) = h.Step(2);
  EXPECT_EQ(back, (std::vector<VehicleId>{2}));
  EXPECT_FALSE(h.leases_.Dropped(2));
  EXPECT_TRUE(dropped.empty());

  // Step 4: 2 stays behind t_4 (its newest is t_3): dropped again, counted again.
  h.At(10ms, Report(1, 0, 4));
  h.At(10ms, Report(1, 1, 4));
  start = h.clock_.Now();
  std::tie(back, dropped) = h.Step(4);
  EXPECT_EQ(h.clock_.Now(), start + kLease);
  EXPECT_EQ(dropped, (std::vector<VehicleId>{2}));
  EXPECT_EQ(h.leases_.drops(), 2U);
}

TEST(PeerLeases, EveryLatePeerIsDroppedInIdOrder) {
  Harness h;
  const auto [back, dropped] = h.Step(0);
  EXPECT_FALSE(h.complete_);
  EXPECT_EQ(dropped, (std::vector<VehicleId>{1, 2}));
  EXPECT_EQ(h.leases_.drops(), 2U);
  // Nobody left to wait for: the next step is complete at once.
  const core::TimePoint start = h.clock_.Now();
  h.Step(1);
  EXPECT_TRUE(h.complete_);
  EXPECT_EQ(h.clock_.Now(), start);
}

TEST(PeerLeases, NoPeersNeverWaits) {
  PeerLeases l({}, kLease);
  PeerReports r;
  EXPECT_TRUE(l.Complete(r, 0));
  EXPECT_TRUE(l.Expire(r, 0).empty());
  EXPECT_TRUE(l.Rejoin(r, 0).empty());
}

TEST(PeerLeases, LeaseDeadlineIsTheStartPlusTheLease) {
  PeerLeases l({{1, {0}}}, core::Seconds(0.25));
  l.BeginLease(core::TimePoint{} + 3s);
  EXPECT_EQ(l.lease_deadline(), core::TimePoint{} + 3250ms);
}

}  // namespace
}  // namespace swarmtrack::chameleon
