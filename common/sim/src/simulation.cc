#include "swarmtrack/sim/simulation.h"

#include <cmath>

namespace swarmtrack::sim {

std::uint64_t RunSeed(std::uint64_t scenario_seed, int index) {
  return DeriveSeed(scenario_seed, {static_cast<std::uint64_t>(StreamPurpose::kRunSeed), static_cast<std::uint64_t>(index)});
}

std::vector<InitialVehicle> InitialPlacement(const scenario::Scenario& s, std::uint64_t run_seed) {
  Rng rng = Rng::Stream(run_seed, StreamPurpose::kPlacement);
  std::vector<InitialVehicle> out(static_cast<std::size_t>(s.vehicles));
  const Vec2 target0 = target::Initial(s.target).position;
  if (s.start.mode == scenario::StartMode::kCircle) {
    const double direction = rng.Uniform(-kPi, kPi);
    const Vec2 centre = target0 + s.start.centre_offset_m * Vec2(std::cos(direction), std::sin(direction));
    const double radius = s.start.radius_m > 0.0 ? s.start.radius_m : s.orbit.radius_m;
    for (auto& v : out) {
      const double phase = rng.Uniform(-kPi, kPi);
      const Vec2 p = centre + radius * Vec2(std::cos(phase), std::sin(phase));
      v.position << p, s.orbit.altitude_m;
      v.camera_yaw_rad = std::atan2(centre.y() - p.y(), centre.x() - p.x());
      v.has_centre = true;
      v.centre = centre;
    }
  } else {
    for (auto& v : out) {
      v.position << rng.Uniform(s.patrol.area_min.x(), s.patrol.area_max.x()),
          rng.Uniform(s.patrol.area_min.y(), s.patrol.area_max.y()), s.orbit.altitude_m;
      v.camera_yaw_rad = rng.Uniform(-kPi, kPi);
    }
  }
  return out;
}

Simulation::Simulation(const scenario::Scenario& scenario, std::uint64_t run_seed, bool record_trace)
    : scenario_(scenario),
      run_seed_(run_seed),
      record_trace_(record_trace),
      total_steps_(scenario.steps()),
      timeout_steps_(static_cast<std::uint64_t>(std::llround(scenario.radio.neighbour_timeout_s / scenario.dt_s))),
      world_(scenario, run_seed),
      radio_(RadioParams{scenario.radio.range_m, scenario.radio.loss, scenario.radio.loss_per_m, scenario.radio.delay_s,
                         scenario.radio.delay_per_m_s, scenario.radio.delay_jitter_s},
             run_seed, static_cast<std::size_t>(scenario.vehicles)),
      hops_(HopScheduleOf(scenario)) {
  const auto placement = InitialPlacement(scenario_, run_seed);
  vehicles_.reserve(placement.size());
  for (std::size_t i = 0; i < placement.size(); ++i) {
    const auto id = static_cast<VehicleId>(i);
    Vehicle v{id,
              SensingProcess(scenario_, run_seed, id),
              estimation::VehicleEstimator(id, scenario_.estimator),
              ControlProcess(scenario_, run_seed, id, scenario_.radio.range_m, timeout_steps_),
              {},
              placement[i].position};
    if (placement[i].has_centre) v.estimator.SetInitialCentre(placement[i].centre);
    vehicles_.push_back(std::move(v));
  }
}

bool Simulation::Step() {
  if (step_ >= total_steps_) return false;
  const double dt = scenario_.dt_s;
  const std::size_t n = vehicles_.size();

  const auto& plants = world_.plants();
  const Vec2 target = world_.target().position;
  const auto stamp_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(step_) * dt * 1e9));
  if (observer_ != nullptr) {
    truth_scratch_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      truth_scratch_.push_back({vehicles_[i].id, plants[i].position, plants[i].velocity, plants[i].camera_yaw_rad});
    }
    observer_->OnStepBegin(step_, static_cast<double>(step_) * dt, world_.target(), truth_scratch_);
  }

  // 1. Sensing from the true world, and 2. state broadcasts -> neighbour tables. The broadcast
  // carries the estimate of the previous step: estimation has not run yet.
  std::vector<protocol::VehicleStatePacket>& states = states_;
  states.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& v = vehicles_[i];
    v.true_position = plants[i].position;
    auto out = v.sensing.Step(step_, stamp_ns, plants[i], target, v.estimator.estimate());
    v.reading = out.reading;
    states[i] = out.state;
    if (observer_ != nullptr) observer_->OnObservation(v.id, v.reading);
  }
  if (observer_ != nullptr) {
    for (const auto& s : states) observer_->OnVehicleState(s);
  }
  // With a radio delay each hop of the step has its run time (radio::HopSchedule): the states are
  // sent at the step's start and read one hop later, where what is due by then is heard, this
  // step's states or earlier ones that a longer delay held.
  const core::TimePoint step_start{std::chrono::nanoseconds(stamp_ns)};
  const radio::Hop state_hop = hops_.State(step_start);
  const bool delayed = radio_.has_delay();
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      if (i == r) continue;
      if (delayed) {
        radio_.SendState(states[i], vehicles_[r].id, vehicles_[r].reading.gps_position, StateHop(hops_, states[i]));
      } else if (radio_.Deliver(Channel::kState, states[i].header.sender, states[i].position, vehicles_[r].id,
                                vehicles_[r].reading.gps_position, states[i].header.sequence)) {
        vehicles_[r].control.Hear(states[i], step_);
        if (observer_ != nullptr) observer_->OnDelivered(Channel::kState, states[i].header.sender, vehicles_[r].id);
      }
    }
    if (!delayed) continue;
    while (const std::optional<protocol::VehicleStatePacket> s =
               radio_.PopState(vehicles_[r].id, vehicles_[r].reading.gps_position, state_hop.needed)) {
      vehicles_[r].control.Hear(*s, step_);
      if (observer_ != nullptr) observer_->OnDelivered(Channel::kState, s->header.sender, vehicles_[r].id);
    }
  }

  // 3. Estimation: rounds of consensus through the radio.
  std::vector<protocol::ConsensusPacket>& outbox = outbox_;
  outbox.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& v = vehicles_[i];
    outbox[i] = v.estimator.BeginStep(step_, v.reading, v.control.neighbours().Degree(v.reading.gps_position, step_));
    if (observer_ != nullptr) observer_->OnConsensus(outbox[i]);
  }
  const int rounds = vehicles_.front().estimator.rounds_per_step();
  std::vector<const protocol::ConsensusPacket*>& inbox = inbox_;
  std::vector<protocol::ConsensusPacket>& next = next_;
  next.resize(n);
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t r = 0; r < n; ++r) {
      inbox.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (i == r) continue;
        const bool heard =
            delayed ? radio_.SendConsensus(outbox[i], vehicles_[r].id, vehicles_[r].reading.gps_position,
                                           ConsensusHop(hops_, scenario_.estimator, outbox[i]))
                    : radio_.Deliver(Channel::kConsensus, outbox[i].header.sender, outbox[i].sender_position,
                                     vehicles_[r].id, vehicles_[r].reading.gps_position, outbox[i].header.sequence);
        if (heard) {
          inbox.push_back(&outbox[i]);
          if (observer_ != nullptr) observer_->OnDelivered(Channel::kConsensus, outbox[i].header.sender, vehicles_[r].id);
        }
      }
      auto packet = vehicles_[r].estimator.Advance(std::span<const protocol::ConsensusPacket* const>(inbox));
      if (packet) {
        next[r] = *packet;
        if (observer_ != nullptr && round + 1 < rounds) observer_->OnConsensus(*packet);
      }
    }
    outbox.swap(next);
  }
  if (observer_ != nullptr) {
    for (const auto& v : vehicles_) observer_->OnEstimate(v.id, v.estimator.estimate());
  }

  // 4. Guidance, then 5. the plants and the target move.
  for (std::size_t i = 0; i < n; ++i) {
    auto& v = vehicles_[i];
    const control::Setpoint sp = v.control.Compute(step_, v.reading.gps_position, v.estimator.estimate(), dt);
    if (observer_ != nullptr) observer_->OnSetpoint(v.id, sp);
    world_.Command(i, sp);
  }

  Record();
  if (observer_ != nullptr) observer_->OnStepEnd(step_);
  world_.Advance();
  ++step_;
  return step_ < total_steps_;
}

void AppendStep(double t_s, const Vec2& target, double orbit_radius_m, std::span<const VehicleSample> vehicles,
                ErrorSeries* series) {
  double sum = 0.0;
  int count = 0;
  double max_circle = 0.0;
  for (const VehicleSample& v : vehicles) {
    if (v.has_estimate) {
      sum += (v.estimate - target).squaredNorm();
      ++count;
    }
    max_circle = std::max(max_circle, std::abs((v.true_position - target).norm() - orbit_radius_m));
  }
  series->time_s.push_back(t_s);
  series->team_error_m.push_back(count > 0 ? std::sqrt(sum / count) : kNaN);
  series->squared_error_sum.push_back(sum);
  series->estimating.push_back(count);
  series->max_circle_distance_m.push_back(max_circle);
}

void Simulation::Record() {
  const double t = static_cast<double>(step_) * scenario_.dt_s;
  samples_.clear();
  for (const auto& v : vehicles_) {
    const auto& est = v.estimator.estimate();
    samples_.push_back({est.valid, est.valid ? est.position : Vec2::Zero(), v.true_position.head<2>()});
  }
  AppendStep(t, world_.target().position, scenario_.orbit.radius_m, samples_, &errors_);
  if (!record_trace_) return;
  trace_.time_s.push_back(t);
  trace_.target.push_back(world_.target().position);
  std::vector<Vec2> pos;
  std::vector<Vec2> est;
  std::vector<std::uint8_t> mode;
  for (const auto& v : vehicles_) {
    pos.push_back(v.true_position.head<2>());
    const auto& e = v.estimator.estimate();
    est.push_back(e.valid ? e.position : Vec2::Constant(kNaN));
    mode.push_back(static_cast<std::uint8_t>(e.valid ? e.stage : protocol::FlightMode::kPatrol));
  }
  trace_.vehicle_position.push_back(std::move(pos));
  trace_.estimate.push_back(std::move(est));
  trace_.mode.push_back(std::move(mode));
}

void Simulation::RunToEnd() {
  while (Step()) {
  }
}

std::uint64_t Simulation::unused_packets() const {
  std::uint64_t total = 0;
  for (const auto& v : vehicles_) {
    const auto& c = v.estimator.counters();
    total += c.other_epoch + c.stale_round + c.malformed;
  }
  return total;
}

}  // namespace swarmtrack::sim
