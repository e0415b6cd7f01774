#include "swarmtrack/videography/flight.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <thread>

#include "swarmtrack/core/clock.h"
#include "swarmtrack/videography/flight_steps.h"

namespace swarmtrack::videography {

bool FlightParams::IsValid(std::string* why) const {
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    if (why != nullptr) *why = "duration_s: must be >= 0 (got " + std::to_string(duration_s) + ")";
    return false;
  }
  return mpc.IsValid(why);
}

core::Result<TrialResult> FlyTrial(const VideographyScenario& s, const Plan& plan, const FlightParams& params,
                                   int trial, bool keep_trace) {
  std::string why;
  if (!params.IsValid(&why)) return MakeError(ErrorCode::kInvalidInput, why);
  if (plan.result.assignment.empty()) {
    return MakeError(ErrorCode::kInvalidInput,
                     "the plan has no assignment (status " + std::string(ToString(plan.result.status)) + ")");
  }
  const core::Stopwatch wall;
  const TargetTruth truth(DriveLap(s.target, s.seed, params.trial_lap_offset + static_cast<std::uint64_t>(trial)));
  const MpcParams& mp = params.mpc;
  const auto drones = static_cast<std::size_t>(s.drones);

  // The same step classes as the distributed services (flight_steps.h), in one process: every
  // drone's control step uses what the others published at the previous step.
  std::vector<DroneSchedule> schedules;
  std::vector<DroneControl> control;
  // The reference paths between shots (PRM*, roadmap.h): the roadmap is a function of the
  // scenario alone, so each drone process builds the same one and plans the same paths.
  auto built = Roadmap::Build(s.obstacles, RoadmapParamsOf(s));
  if (!built) return built.error();
  const std::unique_ptr<Roadmap> map = std::move(built).value();
  for (std::size_t d = 0; d < drones; ++d) {
    schedules.push_back(ScheduleOf(plan, static_cast<int>(d)));
    if (!schedules.back().IsValid(s.shots.size(), &why)) return MakeError(ErrorCode::kInvalidInput, why);
    if (const core::Status paths = PlanTransitions(*map, &schedules.back()); !paths.ok()) return paths.error();
  }
  control.reserve(drones);
  for (std::size_t d = 0; d < drones; ++d) control.emplace_back(s, mp, schedules[d], truth.Position(0.0));
  const std::vector<TargetSensing> sensing(drones, TargetSensing(mp));
  FlightMetrics metrics(s, schedules, keep_trace);

  const double duration = params.duration_s > 0.0 ? std::min(params.duration_s, s.target.lap_s) : s.target.lap_s;
  const auto steps = static_cast<std::uint64_t>(std::floor(duration / mp.dt_s + 1e-9));
  std::vector<PeerPredictions> peers;
  for (std::size_t d = 0; d < drones; ++d) peers.emplace_back(static_cast<int>(d), s.drones);
  std::vector<PeerPrediction> next(drones);
  std::vector<DroneStepOutput> outs(drones);
  std::vector<std::exception_ptr> errors(drones);
  std::vector<DroneState> x(drones);
  std::vector<DroneStepOutput> outputs(params.on_step ? drones : 0);
  for (std::uint64_t step = 0; step <= steps; ++step) {
    const double t = static_cast<double>(step) * mp.dt_s;
    for (std::size_t d = 0; d < drones; ++d) x[d] = control[d].state();
    metrics.Observe(t, truth.Position(t), truth.Heading(t), x);
    if (step == steps) {
      if (params.on_step) {
        const TargetState target = truth.At(t);
        for (std::size_t d = 0; d < drones; ++d) outputs[d] = control[d].Final(step);
        params.on_step({step, steps, t, &target, &outputs});
      }
      break;
    }
    const TargetState target = truth.At(t);
    // Each drone's sensing (as swarmtrack-videography-sensing does per drone), then its control.
    const auto step_drone = [&](std::size_t d) {
      try {
        outs[d] = control[d].Step(step, sensing[d].Step(step, target), peers[d].For(step, nullptr));
      } catch (...) {
        errors[d] = std::current_exception();
      }
    };
    if (params.parallel_drones && drones > 1) {
      std::vector<std::thread> others;
      for (std::size_t d = 1; d < drones; ++d) others.emplace_back(step_drone, d);
      step_drone(0);
      for (std::thread& th : others) th.join();
    } else {
      for (std::size_t d = 0; d < drones; ++d) step_drone(d);
    }
    for (std::size_t d = 0; d < drones; ++d) {
      if (errors[d]) std::rethrow_exception(errors[d]);
      metrics.AddSolve(outs[d]);  // in drone order, as in turn
      next[d] = {static_cast<int>(d), step, outs[d].prediction};
      if (params.on_step) outputs[d] = outs[d];
    }
    if (params.on_step) params.on_step({step, steps, t, &target, &outputs});
    // Published now, heard by the others at the next step (as the drones' processes do).
    for (std::size_t d = 0; d < drones; ++d) {
      for (std::size_t e = 0; e < drones; ++e) peers[e].Add(next[d]);
    }
  }
  auto out = TrialResult();
  metrics.Finish(&out);
  out.target = truth.lap();
  out.wall_s = wall.ElapsedSeconds();
  return out;
}

}  // namespace swarmtrack::videography
