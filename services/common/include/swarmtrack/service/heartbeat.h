#pragma once
/// The liveness and health beat of a service process (IDL swarmtrack::msg::Heartbeat, topic
/// protocol::topic::kHeartbeat, QoS class kState: best-effort, volatile, keep-last 1 per (vehicle,
/// process)). About once per second of wall clock, whatever the run's pace (lockstep or real time),
/// a thread of its own publishes the process's state, uptime, last completed step and the sums of
/// the counters of the endpoints it was given. The beat is informative: nothing in the swarm waits
/// for it or acts on it (the lockstep's leases stay on the step acknowledgements).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::service {

class Heartbeat {
 public:
  /// Counter sums over the endpoints given to Count() (the IDL's messages_* fields).
  struct Counts {
    std::uint64_t sent = 0;      ///< samples written (Writer::written), this beat's writer included
    std::uint64_t received = 0;  ///< samples accepted by the readers (LinkCounters::accepted)
    std::uint64_t rejected = 0;  ///< failed conversion or validation (LinkCounters::rejected)
    std::uint64_t dropped = 0;   ///< by radio emulation: LinkCounters::dropped_range + dropped_loss
  };
  /// Creates the beat's writer; state kStarting, uptime counted from here. `period`: between beats
  /// (1 s; tests pass less). On failure (e.g. security permissions without the heartbeat grant)
  /// ok() is false, error() says why, and Start/Stop do nothing: the process runs without beats.
  Heartbeat(transport::Transport& t, ProcessId id, core::Duration period = std::chrono::seconds(1));
  ~Heartbeat() { Stop(); }
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

  bool ok() const { return writer_ != nullptr; }
  const std::string& error() const { return error_; }

  /// Adds an endpoint to the sums (before Start(); the endpoint must outlive this object or its Stop()).
  template <typename T>
  void Count(const transport::Reader<T>& r) {
    readers_.push_back([&r] { return r.Total(); });
  }
  template <typename T>
  void Count(const transport::Writer<T>& w) {
    writers_.push_back([&w] { return w.written(); });
  }

  void SetState(transport::ProcessState s) { state_.store(s, std::memory_order_relaxed); }
  /// Step `k` is complete (ignored: the ready and stop-acknowledgement markers).
  void SetLastStep(std::uint64_t k) {
    if (k < kStopAckStep) last_step_.store(k, std::memory_order_relaxed);
  }

  /// Publishes one beat at once, then one per period from a thread of its own.
  void Start();
  /// Sets state kStopping, publishes a last beat and joins the thread (idempotent).
  void Stop();

  /// The beat as it would be published now (for tests and for the thread).
  transport::HeartbeatPacket Make() const;
  Counts Sum() const;

 private:
  void Beat();

  ProcessId id_;
  core::Duration period_;
  core::TimePoint started_;
  std::unique_ptr<transport::Writer<transport::HeartbeatPacket>> writer_;
  std::string error_;
  std::vector<std::function<transport::LinkCounters()>> readers_;
  std::vector<std::function<std::uint64_t()>> writers_;
  std::atomic<transport::ProcessState> state_{transport::ProcessState::kStarting};
  std::atomic<std::uint64_t> last_step_{transport::HeartbeatPacket::kNoStep};
  std::uint64_t sequence_ = 0;  ///< only the beating thread (or Start/Stop before/after it) writes
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace swarmtrack::service
