#include "swarmtrack/service/heartbeat.h"

#include <iostream>

namespace swarmtrack::service {

Heartbeat::Heartbeat(transport::Transport& t, ProcessId id, core::Duration period)
    : id_(id), period_(period), started_(core::SteadyClock::Instance().Now()) {
  auto w = t.CreateWriter<transport::HeartbeatPacket>();
  if (!w) {
    error_ = "heartbeat writer: " + w.error().ToString();
    return;
  }
  writer_ = std::move(w).value();
  Count(*writer_);
}

Heartbeat::Counts Heartbeat::Sum() const {
  Counts c;
  for (const auto& w : writers_) c.sent += w();
  for (const auto& r : readers_) {
    const transport::LinkCounters l = r();
    c.received += l.accepted;
    c.rejected += l.rejected;
    c.dropped += l.dropped_range + l.dropped_loss;
  }
  return c;
}

transport::HeartbeatPacket Heartbeat::Make() const {
  transport::HeartbeatPacket p;
  p.header.sender = id_.vehicle;
  p.header.sequence = sequence_ + 1;
  // Wall clock of the beat (a heartbeat belongs to no simulation step), ns since the Unix epoch.
  p.header.stamp_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  p.vehicle = id_.vehicle;
  p.process = id_.kind;
  p.state = state_.load(std::memory_order_relaxed);
  p.uptime_ns = static_cast<std::uint64_t>((core::SteadyClock::Instance().Now() - started_).count());
  p.last_step = last_step_.load(std::memory_order_relaxed);
  const Counts c = Sum();
  p.messages_sent = c.sent;
  p.messages_received = c.received;
  p.messages_rejected = c.rejected;
  p.messages_dropped = c.dropped;
  return p;
}

void Heartbeat::Beat() {
  const transport::HeartbeatPacket p = Make();
  if (writer_->Write(p).ok()) ++sequence_;
}

void Heartbeat::Start() {
  if (!ok() || thread_.joinable()) return;
  Beat();
  thread_ = std::thread([this] {
    std::unique_lock lock(mu_);
    for (core::TimePoint next = core::SteadyClock::Instance().Now() + period_;; next += period_) {
      // Wall clock on purpose: a beat says the process is alive, whatever the run's pace.
      if (cv_.wait_until(lock, next, [this] { return stop_; })) return;
      lock.unlock();
      Beat();
      lock.lock();
    }
  });
}

void Heartbeat::Stop() {
  if (!ok()) return;
  {
    std::lock_guard lock(mu_);
    if (stop_) return;
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  SetState(transport::ProcessState::kStopping);
  Beat();
}

}  // namespace swarmtrack::service
