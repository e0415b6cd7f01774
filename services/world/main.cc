// swarmtrack-world --scenario FILE: the simulated world and the lockstep clock.
#include <CLI/CLI.hpp>
//
// Owns the target and the vehicle plants (documented choice: the plant is physics, not vehicle
// software, so it lives with the rest of the simulated physics and ground truth; a control process
// that dies leaves its vehicle holding its last setpoint, as a real autopilot would). Per step k:
// publishes GroundTruthPacket(k) and ClockTick(k); waits until every live process acknowledged k
// (StepDone) and the setpoints and estimates of k arrived, dropping after the lease anything that
// does not answer; records the errors exactly like sim::Simulation; steps the plants with the
// setpoints and advances the target. At the end: a stop tick and the run's result file.

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <set>
#include <thread>

#include "swarmtrack/service/heartbeat.h"
#include "swarmtrack/service/service.h"
#include "swarmtrack/sim/metrics.h"
#include "swarmtrack/sim/process_steps.h"
#include "swarmtrack/sim/simulation.h"

using namespace swarmtrack;            // NOLINT
using namespace swarmtrack::service;   // NOLINT
using protocol::TargetEstimatePacket;
using transport::ClockTickPacket;
using transport::GroundTruthPacket;
using transport::ProcessKind;
using transport::SetpointPacket;
using transport::StepDonePacket;

namespace {

/// --radio-control SOCKET: the link to a range controller (swarmtrack netlab --radio-range network)
/// that turns the world's vehicle positions into the network's reachability. Per step, before
/// anything of the step is published, the world sends `step K N x0 y0 z0 ...` (one line, positions
/// in m, exact to the bit) and waits for `ok K`: the controller has applied step K's reachability,
/// so every message of step K crosses the network under step K's rules.
class RadioControl {
 public:
  ~RadioControl() {
    if (fd_ >= 0) close(fd_);
  }
  bool Connect(const std::string& path, std::string* why) {
    sockaddr_un a{};
    if (path.size() >= sizeof a.sun_path) return (*why = "--radio-control: path too long", false);
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0 || connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {  // NOLINT
      return (*why = "--radio-control " + path + ": " + std::strerror(errno), false);
    }
    return true;
  }
  bool active() const { return fd_ >= 0; }
  /// Sends the positions of step k and waits up to `timeout_s` for the controller's ack.
  bool Apply(std::uint64_t k, const std::vector<control::MultirotorState>& plants, double timeout_s, std::string* why) {
    std::string line = "step " + std::to_string(k) + " " + std::to_string(plants.size());
    char buf[64];
    for (const auto& p : plants) {
      for (int c = 0; c < 3; ++c) {
        std::snprintf(buf, sizeof buf, " %.17g", p.position[c]);
        line += buf;
      }
    }
    line += "\n";
    for (std::size_t off = 0; off < line.size();) {
      const ssize_t w = send(fd_, line.data() + off, line.size() - off, MSG_NOSIGNAL);
      if (w <= 0) return (*why = std::string("radio controller: ") + std::strerror(errno), false);
      off += static_cast<std::size_t>(w);
    }
    const std::string want = "ok " + std::to_string(k);
    const auto until = service::Now() + core::Seconds(timeout_s);
    for (;;) {
      const auto nl = in_.find('\n');
      if (nl != std::string::npos) {
        const std::string got = in_.substr(0, nl);
        in_.erase(0, nl + 1);
        if (got == want) return true;
        return (*why = "radio controller answered '" + got + "' to step " + std::to_string(k), false);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - service::Now()).count();
      if (left <= 0 || StopRequested()) return (*why = "radio controller did not answer step " + std::to_string(k), false);
      pollfd pf{fd_, POLLIN, 0};
      if (poll(&pf, 1, static_cast<int>(std::min<long>(left, 100))) <= 0) continue;
      char rb[256];
      const ssize_t r = recv(fd_, rb, sizeof rb, 0);
      if (r <= 0) return (*why = "radio controller closed the link", false);
      in_.append(rb, static_cast<std::size_t>(r));
    }
  }

 private:
  int fd_ = -1;
  std::string in_;
};

class WorldService {
 public:
  WorldService(const ServiceArgs& args, const scenario::Scenario& sc, transport::Transport& t, std::string result,
               RadioControl* radio, bool recorder = false)
      : args_(args),
        radio_(radio),
        sc_(sc),
        n_(static_cast<std::size_t>(sc.vehicles)),
        result_path_(std::move(result)),
        run_seed_(sim::RunSeed(sc.seed, 0)),
        world_(sc, run_seed_),
        heartbeat_(t, {protocol::kWorldSender, ProcessKind::kWorld}) {
    Endpoints endpoints(t);
    truth_ = endpoints.Writer<GroundTruthPacket>();
    clock_ = endpoints.Writer<ClockTickPacket>();
    sp_ =
        endpoints.Reader<SetpointPacket>({.topic = std::nullopt, .qos = DeepReaderQos(transport::QosClass::kCommand)});
    for (auto k : {ProcessKind::kSensing, ProcessKind::kEstimator, ProcessKind::kControl}) {
      auto dr = endpoints.Reader<StepDonePacket>(
          {.topic = StepDoneTopic(k), .qos = DeepReaderQos(transport::QosClass::kClock)});
      if (!dr) {
        error_ = endpoints.error();
        return;
      }
      done_readers_.push_back(std::move(dr));
      done_pins_.emplace_back(kRebindAfterSteps);
    }
    for (std::size_t i = 0; i < n_; ++i) {
      const auto v = static_cast<VehicleId>(i);
      auto er = endpoints.Reader<TargetEstimatePacket>(
          {.topic = VehicleTopic(transport::MessageTraits<TargetEstimatePacket>::kTopic, v), .qos = std::nullopt});
      if (!er) {
        error_ = endpoints.error();
        return;
      }
      er->SetValidator([this, v](const TargetEstimatePacket& p, std::string* why) {
        if (!protocol::IsValid(p, why)) return false;
        if (p.header.sender != v) return (*why = "wrong sender for this vehicle's topic", false);
        if (p.step != current_step_) return (*why = "estimate for another step", false);
        return true;
      });
      er->SetWriterCheck([this](const TargetEstimatePacket& p, std::uint64_t writer, std::string* why) {
        if (est_pin_.Check(p.header.sender, writer, current_step_) == protocol::WriterPin::Verdict::kForeign)
          return (*why = "not from the writer that speaks for this vehicle", false);
        return true;
      });
      est_.push_back(std::move(er));
    }
    if (!endpoints.ok()) {
      error_ = endpoints.error();
      return;
    }
    sp_->SetValidator([this](const SetpointPacket& p, std::string* why) {
      control::Setpoint s;
      if (p.vehicle >= n_ || p.header.sender != p.vehicle) return (*why = "wrong vehicle or sender", false);
      if (!DecodeSetpoint(p, &s)) return (*why = "non-finite or out-of-range setpoint", false);
      if (p.step != current_step_) return (*why = "setpoint for another step", false);
      return true;
    });
    sp_->SetWriterCheck([this](const SetpointPacket& p, std::uint64_t writer, std::string* why) {
      if (sp_pin_.Check(p.vehicle, writer, current_step_) == protocol::WriterPin::Verdict::kForeign)
        return (*why = "not from the writer that speaks for this vehicle", false);
      return true;
    });
    for (auto& done : done_readers_) done->SetValidator([this](const StepDonePacket& p, std::string* why) {
      if (p.vehicle >= n_ || p.header.sender != p.vehicle) return (*why = "wrong vehicle or sender", false);
      if (p.process != ProcessKind::kSensing && p.process != ProcessKind::kEstimator &&
          p.process != ProcessKind::kControl)
        return (*why = "not a vehicle process", false);
      return true;
    });
    for (std::size_t i = 0; i < done_readers_.size(); ++i) {
      done_readers_[i]->SetWriterCheck([this, i](const StepDonePacket& p, std::uint64_t writer, std::string* why) {
        if (done_pins_[i].Check(p.vehicle, writer, current_step_) == protocol::WriterPin::Verdict::kForeign)
          return (*why = "not from the writer that speaks for this process", false);
        return true;
      });
    }
    for (std::size_t i = 0; i < n_; ++i) {
      for (auto k : {ProcessKind::kSensing, ProcessKind::kEstimator, ProcessKind::kControl}) {
        all_.insert({static_cast<VehicleId>(i), k});
      }
    }
    if (recorder) {
      // `swarmtrack record` as one more lockstep participant ("tool"): waited for at start-up and
      // acknowledging every step, so it never falls behind the writers' keep-last histories.
      auto dr = endpoints.Reader<StepDonePacket>(
          {.topic = StepDoneTopic(ProcessKind::kTool), .qos = DeepReaderQos(transport::QosClass::kClock)});
      if (!dr) {
        error_ = endpoints.error();
        return;
      }
      dr->SetValidator([](const StepDonePacket& p, std::string* why) {
        if (p.vehicle != protocol::kWorldSender || p.header.sender != protocol::kWorldSender ||
            p.process != ProcessKind::kTool)
          return (*why = "not the recorder", false);
        return true;
      });
      done_readers_.push_back(std::move(dr));
      all_.insert({protocol::kWorldSender, ProcessKind::kTool});
    }
    heartbeat_.Count(*truth_);
    heartbeat_.Count(*clock_);
    heartbeat_.Count(*sp_);
    for (const auto& r : done_readers_) heartbeat_.Count(*r);
    for (const auto& r : est_) heartbeat_.Count(*r);
    if (!heartbeat_.ok()) std::cerr << "swarmtrack-world: no heartbeats: " << heartbeat_.error() << "\n";
    heartbeat_.Start();
  }
  const std::string& error() const { return error_; }

  int Run() {
    const auto started = service::Now();
    const auto start_deadline = service::Now() + core::Seconds(args_.discovery_timeout_s);
    // Every process announces itself once all its endpoints matched and it heard this standby tick.
    ClockTickPacket standby;
    standby.header.sender = protocol::kWorldSender;
    standby.header.sequence = ++tick_sequence_;
    standby.step = kStandbyStep;
    standby.step_period_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::duration<double>(sc_.dt_s)).count();
    standby.realtime = args_.realtime;
    (void)clock_->Write(standby);
    std::set<ProcessId> ready;
    // A process's "ready" proves its readers matched our writers, not that our writers matched its
    // readers (discovery runs both ways independently), and truth is volatile: a step-0 truth
    // written before the writer saw a sensing reader never reaches it, and that vehicle's sensing
    // would wait out its lease. So the truth writer must see every reader too: one per sensing
    // process, the estimators' and controls' with the range in the network, the recorder's.
    const std::size_t truth_readers =
        args_.ExpectedReaders(n_ * (radio_ != nullptr && radio_->active() ? 3 : 1));
    auto truth_matched = [&] {
      auto m = truth_->MatchedReaders();
      return m.ok() && m.value() >= truth_readers;
    };
    // Progress of a long start-up (large swarms take minutes on a small host), every 10 s.
    auto next_report = started + std::chrono::seconds(10);
    WaitUntil(
        start_deadline,
        [&](std::chrono::nanoseconds t) {
          TakeDone(std::chrono::nanoseconds(0), &ready, nullptr, 0);
          if (service::Now() >= next_report) {
            std::cerr << "swarmtrack-world: " << ready.size() << " of " << all_.size() << " processes ready after "
                      << std::chrono::duration<double>(service::Now() - started).count() << " s\n";
            next_report += std::chrono::seconds(10);
          }
          if (t.count() > 0) {
            if (ready.size() < all_.size()) {
              WaitMissing(all_, ready, t);
            } else {
              (void)truth_->WaitForReaders(truth_readers, t);
            }
          }
        },
        [&] { return ready.size() >= all_.size() && truth_matched(); });
    if (StopRequested()) return 0;
    if (ready.size() < all_.size()) {
      for (const auto& p : all_) {
        if (!ready.count(p)) std::cerr << "swarmtrack-world: " << ToString(p) << " never became ready\n";
      }
      if (ready.empty()) return 1;
    } else if (!truth_matched()) {
      auto m = truth_->MatchedReaders();
      std::cerr << "swarmtrack-world: the ground-truth writer sees " << (m.ok() ? m.value() : 0) << " of "
                << truth_readers << " readers; starting without the others\n";
    }
    live_ = ready;
    discovery_s_ = std::chrono::duration<double>(service::Now() - started).count();
    std::cerr << "swarmtrack-world: " << ready.size() << " processes ready, starting\n";
    heartbeat_.SetState(transport::ProcessState::kRunning);
    std::ofstream dump;
    if (!args_.run_dir.empty()) {
      dump.open(args_.run_dir + "/estimates.csv");
      dump << "step,vehicle,valid,x,y\n";
      dump.precision(17);
    }
    const auto wall0 = service::Now();
    const std::uint64_t total = sc_.steps();
    const auto period = core::Seconds(sc_.dt_s);
    std::vector<std::optional<TargetEstimatePacket>> estimates(n_);
    for (std::uint64_t k = 0; k < total && !StopRequested(); ++k) {
      const auto tick_time = wall0 + period * static_cast<long>(k);
      current_step_ = k;
      if (radio_ != nullptr && radio_->active()) {
        std::string why;
        if (!radio_->Apply(k, world_.plants(), 30.0, &why)) {
          std::cerr << "swarmtrack-world: step " << k << ": " << why << ": stopping\n";
          radio_failed_ = true;
          break;
        }
      }
      PublishTruth(k);
      ClockTickPacket tick;
      tick.header.sender = protocol::kWorldSender;
      tick.header.sequence = ++tick_sequence_;
      tick.header.stamp_ns = SimNs(k);
      tick.step = k;
      tick.sim_time_ns = SimNs(k);
      tick.step_period_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(period).count();
      tick.realtime = args_.realtime;
      (void)clock_->Write(tick);
      Trace("world", "tick", k);

      for (auto& e : estimates) e.reset();
      std::set<ProcessId> done;
      std::vector<bool> sp_now(n_, false);
      const auto deadline = args_.realtime ? tick_time + period : service::Now() + core::Seconds(args_.lease_s);
      // Process p answered step k: its ack, plus its setpoint (control) or estimate (estimator).
      auto answered = [&](const ProcessId& p) {
        return done.count(p) && (p.kind != ProcessKind::kControl || sp_now[p.vehicle]) &&
               (p.kind != ProcessKind::kEstimator || estimates[p.vehicle]);
      };
      auto complete = [&] { return std::all_of(live_.begin(), live_.end(), answered); };
      WaitUntil(
          deadline,
          [&](std::chrono::nanoseconds t) {
            TakeDone(std::chrono::nanoseconds(0), &done, &live_, k);
            if (auto s = sp_->Take(); s.ok()) {
              for (auto& p : s.value()) {
                if (p.step != k) continue;
                control::Setpoint sp;
                if (DecodeSetpoint(p, &sp)) {
                  world_.Command(p.vehicle, sp);
                  sp_now[p.vehicle] = true;
                }
              }
            }
            for (auto& reader : est_) {
              if (auto e = reader->Take(); e.ok()) {
                for (auto& p : e.value()) {
                  if (p.step == k) estimates[p.header.sender] = p;
                }
              }
            }
            if (t.count() == 0 || complete()) return;
            // Block (event-driven, up to the lease) on the reader of the first missing item: every
            // missing item is needed before the step completes, so waiting for any one of them
            // never delays the step; whatever else arrives meanwhile is taken on the next pass.
            for (const auto& p : live_) {
              if (!done.count(p)) {
                (void)DoneReader(p.kind).Wait(t);
                return;
              }
              if (p.kind == ProcessKind::kControl && !sp_now[p.vehicle]) {
                (void)sp_->Wait(t);
                return;
              }
              if (p.kind == ProcessKind::kEstimator && !estimates[p.vehicle]) {
                (void)est_[p.vehicle]->Wait(t);
                return;
              }
            }
          },
          complete);
      Trace("world", "complete", k);
      if (!args_.realtime) {
        for (auto it = live_.begin(); it != live_.end();) {
          if (!answered(*it)) {
            std::cerr << "swarmtrack-world: step " << k << ": " << ToString(*it) << " did not answer within the lease: dropped\n";
            dropped_.push_back({k, ToString(*it)});
            it = live_.erase(it);
          } else {
            ++it;
          }
        }
      } else {
        // Real time: nobody is dropped (the next tick comes at its wall-clock time anyway), but a
        // process that did not finish the step before it is counted.
        for (const auto& p : live_) {
          if (!answered(p)) ++late_[ToString(p)];
        }
      }
      Record(k, estimates, dump);
      world_.Advance();
      steps_done_ = k + 1;
      heartbeat_.SetLastStep(k);
      if (!args_.run_dir.empty() && (k % 20 == 0 || k + 1 == total)) {
        WriteRunFile(args_, "progress.tmp", std::to_string(k + 1) + " " + std::to_string(total) + "\n");
        std::rename((args_.run_dir + "/progress.tmp").c_str(), (args_.run_dir + "/progress").c_str());
      }
      if (args_.realtime) {
        const auto left = Remaining(tick_time + period);
        // Pacing to the wall clock (real-time mode), not synchronisation: sleep until the next tick.
        if (left.count() > 0) service::SleepFor(left);
      }
    }
    const double wall_s = std::chrono::duration<double>(service::Now() - wall0).count();
    ClockTickPacket stop;
    stop.header.sender = protocol::kWorldSender;
    stop.header.sequence = ++tick_sequence_;
    stop.step = steps_done_;
    stop.step_period_ns = 1;
    stop.stop = true;
    (void)clock_->Write(stop);
    heartbeat_.SetState(transport::ProcessState::kStopping);
    WriteResult(wall_s);
    if (radio_failed_) return 1;
    // Every live process acknowledges the stop tick (then writes its files and exits).
    std::set<ProcessId> acked;
    WaitUntil(
        service::Now() + core::Seconds(args_.lease_s),
        [&](std::chrono::nanoseconds t) {
          auto got = TakeAllDone();
          if (got.ok()) {
            for (auto& d : got.value()) {
              if (d.step == kStopAckStep) acked.insert({d.vehicle, d.process});
            }
          }
          if (t.count() > 0) WaitMissing(live_, acked, t);
        },
        [&] {
          for (const auto& p : live_) {
            if (!acked.count(p)) return false;
          }
          return true;
        });
    heartbeat_.Stop();
    return 0;
  }

 private:
  std::int64_t SimNs(std::uint64_t k) const {
    return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * sc_.dt_s * 1e9));
  }

  transport::Reader<StepDonePacket>& DoneReader(ProcessKind kind) {
    if (kind == ProcessKind::kTool && done_readers_.size() > 3) return *done_readers_[3];
    return *done_readers_[kind == ProcessKind::kSensing ? 0U : kind == ProcessKind::kEstimator ? 1U : 2U];
  }
  /// Blocks up to `t` on the StepDone reader of the first process of `want` not in `have`.
  void WaitMissing(const std::set<ProcessId>& want, const std::set<ProcessId>& have, std::chrono::nanoseconds t) {
    for (const auto& p : want) {
      if (!have.count(p)) {
        (void)DoneReader(p.kind).Wait(t);
        return;
      }
    }
  }

  void TakeDone(std::chrono::nanoseconds /*t*/, std::set<ProcessId>* done, std::set<ProcessId>* live, std::uint64_t k) {
    auto got = TakeAllDone();
    if (!got.ok()) return;
    for (auto& d : got.value()) {
      const ProcessId id{d.vehicle, d.process};
      if (live == nullptr) {  // start-up
        if (d.step == kReadyStep) done->insert(id);
        continue;
      }
      if (d.step == k) done->insert(id);
      if (!live->count(id) && all_.count(id)) {
        std::cerr << "swarmtrack-world: step " << k << ": " << ToString(id) << " is back\n";
        rejoined_.push_back({k, ToString(id)});
        live->insert(id);
      }
    }
  }

  void PublishTruth(std::uint64_t k) {
    GroundTruthPacket g;
    g.header.sender = protocol::kWorldSender;
    g.header.sequence = ++truth_sequence_;
    g.header.stamp_ns = SimNs(k);
    g.step = k;
    g.sim_time_s = static_cast<double>(k) * sc_.dt_s;
    g.target_count = 1;
    g.targets[0].id = 0;
    g.targets[0].position = world_.target().position;
    g.targets[0].velocity = world_.target().velocity;
    g.vehicle_count = static_cast<std::uint8_t>(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      g.vehicles[i].vehicle = static_cast<VehicleId>(i);
      g.vehicles[i].position = world_.plants()[i].position;
      g.vehicles[i].velocity = world_.plants()[i].velocity;
      g.vehicles[i].yaw_rad = world_.plants()[i].camera_yaw_rad;
    }
    (void)truth_->Write(g);
  }

  void Record(std::uint64_t k, const std::vector<std::optional<TargetEstimatePacket>>& estimates, std::ofstream& dump) {
    const double t = static_cast<double>(k) * sc_.dt_s;
    std::vector<sim::VehicleSample> samples;
    samples.reserve(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const auto& e = estimates[i];
      const bool valid = e && e->valid;
      if (valid && !e->position.allFinite()) ++nan_estimates_;
      samples.push_back({valid, valid ? e->position : Vec2::Zero(), world_.plants()[i].position.head<2>()});
      if (valid && e->position.allFinite()) {
        vehicle_sq_[i].push_back((e->position - world_.target().position).squaredNorm());
      } else {
        vehicle_sq_[i].push_back(kNaN);
      }
      if (dump.is_open()) {
        dump << k << "," << i << "," << (valid ? 1 : 0) << "," << (valid ? e->position.x() : kNaN) << ","
             << (valid ? e->position.y() : kNaN) << "\n";
      }
    }
    // The same figures as the in-process simulator (sim::AppendStep).
    sim::AppendStep(t, world_.target().position, sc_.orbit.radius_m, samples, &errors_);
  }

  /// Per vehicle: RMS estimate error over the last quarter of the run (null if it had no estimate).
  nlohmann::json VehicleErrorsEnd() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& sq : vehicle_sq_) {
      const std::size_t from = sq.size() - sq.size() / 4;
      double sum = 0.0;
      std::size_t count = 0;
      for (std::size_t k = from; k < sq.size(); ++k) {
        if (std::isfinite(sq[k])) {
          sum += sq[k];
          ++count;
        }
      }
      out.push_back(count > 0 ? nlohmann::json(std::sqrt(sum / static_cast<double>(count))) : nlohmann::json(nullptr));
    }
    return out;
  }

  void WriteResult(double wall_s) {
    const sim::RunMetrics m = sim::ComputeRunMetrics(sc_, errors_);
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json j;
    j["scenario"] = sc_.name;
    j["seed"] = sc_.seed;
    j["vehicles"] = sc_.vehicles;
    j["estimator"] = estimation::ToString(sc_.estimator.kind);
    j["steps"] = steps_done_;
    j["total_steps"] = sc_.steps();
    j["rmse_m"] = num(m.rmse_m);
    j["converged"] = m.converged;
    j["convergence_time_s"] = num(m.convergence_time_s);
    j["steady_state_time_s"] = num(m.steady_state_time_s);
    j["simulated_s"] = static_cast<double>(steps_done_) * sc_.dt_s;
    j["wall_s"] = wall_s;
    j["realtime"] = args_.realtime;
    nlohmann::json late = nlohmann::json::object();  // real time: steps each process did not finish in time
    for (const auto& [who, n] : late_) late[who] = n;
    j["late_steps"] = late;
    j["nan_estimates"] = nan_estimates_;
    j["discovery_s"] = discovery_s_;
    j["vehicle_error_end_m"] = VehicleErrorsEnd();
    j["max_circle_distance_end_m"] =
        errors_.max_circle_distance_m.empty() ? nlohmann::json(nullptr) : num(errors_.max_circle_distance_m.back());
    std::uint64_t est_rejected = 0;
    for (const auto& r : est_) est_rejected += r->Total().rejected;
    j["estimates_rejected"] = est_rejected;
    j["setpoints_rejected"] = sp_->Total().rejected;
    j["step_done_rejected"] = done_readers_[0]->Total().rejected + done_readers_[1]->Total().rejected + done_readers_[2]->Total().rejected;
    auto pin_json = [](const protocol::WriterPin& pin) {
      return nlohmann::json{{"foreign_writer", pin.foreign()}, {"rebound", pin.rebound()}};
    };
    std::uint64_t done_foreign = 0;
    std::uint64_t done_rebound = 0;
    for (const auto& pin : done_pins_) {
      done_foreign += pin.foreign();
      done_rebound += pin.rebound();
    }
    j["admission"] = {{"estimate", pin_json(est_pin_)},
                      {"setpoint", pin_json(sp_pin_)},
                      {"step_done", {{"foreign_writer", done_foreign}, {"rebound", done_rebound}}}};
    nlohmann::json drops = nlohmann::json::array();
    for (const auto& [k, who] : dropped_) drops.push_back({{"step", k}, {"process", who}});
    j["dropped"] = drops;
    nlohmann::json back = nlohmann::json::array();
    for (const auto& [k, who] : rejoined_) back.push_back({{"step", k}, {"process", who}});
    j["rejoined"] = back;
    nlohmann::json err = nlohmann::json::array();
    for (double e : errors_.team_error_m) err.push_back(num(e));
    j["team_error_m"] = err;
    const std::string text = j.dump(2);
    if (!result_path_.empty()) {
      std::ofstream out(result_path_);
      out << text;
    }
  }

  ServiceArgs args_;
  RadioControl* radio_ = nullptr;
  bool radio_failed_ = false;
  scenario::Scenario sc_;
  std::size_t n_;
  std::string result_path_;
  std::uint64_t run_seed_;
  sim::WorldProcess world_;  ///< the target and the plants
  std::unique_ptr<transport::Writer<GroundTruthPacket>> truth_;
  std::unique_ptr<transport::Writer<ClockTickPacket>> clock_;
  std::vector<std::unique_ptr<transport::Reader<StepDonePacket>>> done_readers_;
  /// Takes every StepDone reader (non-blocking).
  transport::Result<std::vector<StepDonePacket>> TakeAllDone() {
    std::vector<StepDonePacket> out;
    for (std::size_t i = 0; i < done_readers_.size(); ++i) {
      auto got = done_readers_[i]->Take();
      if (!got.ok()) continue;
      for (auto& d : got.value()) out.push_back(d);
    }
    return out;
  }
  /// Admission (protocol::WriterPin, like every other reader): each vehicle's estimates, setpoints
  /// and each of its processes' step-done bound to the DDS writer that first spoke for it (at
  /// start-up: the ready announcement; step 0: the first estimate and setpoint); a sample for it
  /// from any other writer is ignored and counted. The binding moves after the bound writer was
  /// silent this many of the world's steps: a restarted process (a new writer) comes back, a second
  /// writer beside a live one never.
  static constexpr std::uint64_t kRebindAfterSteps = 2;
  protocol::WriterPin est_pin_{kRebindAfterSteps};
  protocol::WriterPin sp_pin_{kRebindAfterSteps};
  std::vector<protocol::WriterPin> done_pins_;  ///< per step-done reader (sensing, estimator, control)
  std::unique_ptr<transport::Reader<SetpointPacket>> sp_;
  std::vector<std::unique_ptr<transport::Reader<TargetEstimatePacket>>> est_;  ///< one per vehicle topic
  std::set<ProcessId> all_;
  std::set<ProcessId> live_;
  std::vector<std::pair<std::uint64_t, std::string>> dropped_;
  std::map<std::string, std::uint64_t> late_;  ///< real time: per process, steps not finished before the next tick
  std::vector<std::pair<std::uint64_t, std::string>> rejoined_;
  sim::ErrorSeries errors_;
  std::uint64_t steps_done_ = 0;
  std::uint64_t nan_estimates_ = 0;
  double discovery_s_ = 0.0;
  std::uint64_t current_step_ = 0;
  std::vector<std::vector<double>> vehicle_sq_ = std::vector<std::vector<double>>(n_);  ///< per vehicle, per step: squared error (NaN: none)
  std::uint64_t tick_sequence_ = 0;
  std::uint64_t truth_sequence_ = 0;
  std::string error_;
  Heartbeat heartbeat_;  ///< last: its thread reads the endpoints above
};

}  // namespace

int main(int argc, char** argv) {
  ServiceArgs args;
  std::string result, radio_control;
  bool recorder = false;
  if (const auto rc = ParseArgs(argc, argv, "swarmtrack-world", false, &args, [&](CLI::App& app) {
        app.add_option("--result", result, "write the run's result JSON here");
        app.add_option("--radio-control", radio_control,
                       "Unix socket of a range controller (swarmtrack netlab --radio-range network): "
                       "each step's positions are applied to the network before the step");
        app.add_flag("--recorder", recorder, "wait for `swarmtrack record` at start-up and at every step (lockstep)");
      })) {
    return *rc;
  }
  scenario::Scenario sc;
  if (!LoadScenario("swarmtrack-world", args, &sc)) return 2;
  InstallStopHandler();
  auto t = MakeTransport("swarmtrack-world", args, sc.vehicles);
  if (!t) return 1;
  RadioControl radio;
  if (!radio_control.empty()) {
    std::string why;
    if (!radio.Connect(radio_control, &why)) {
      std::cerr << "swarmtrack-world: " << why << "\n";
      return 1;
    }
  }
  WorldService w(args, sc, *t, result, &radio, recorder);
  if (!w.error().empty()) {
    std::cerr << "swarmtrack-world: " << w.error() << "\n";
    return 1;
  }
  return BoundTeardown("swarmtrack-world", w.Run());
}
