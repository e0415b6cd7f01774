#pragma once
/// The in-process simulator: N vehicles, each with its own estimator and controller objects,
/// exchanging packets through a simulated radio, and a simulated world (target, multirotor
/// plants, sensors). One Step() is one time step of the paper's loop; it is deterministic for a
/// seed.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "swarmtrack/control/multirotor.h"
#include "swarmtrack/control/vehicle_controller.h"
#include "swarmtrack/estimation/vehicle_estimator.h"
#include "swarmtrack/protocol/neighbour_table.h"
#include "swarmtrack/scenario/scenario.h"
#include "swarmtrack/sensing/bearing_camera.h"
#include "swarmtrack/sim/process_steps.h"
#include "swarmtrack/sim/radio.h"
#include "swarmtrack/sim/step_observer.h"
#include "swarmtrack/target/target_motion.h"

namespace swarmtrack::sim {

/// Time series of one run, for plots and equivalence checks.
struct Trace {
  std::vector<double> time_s;
  std::vector<Vec2> target;
  /// [step][vehicle]
  std::vector<std::vector<Vec2>> vehicle_position;
  std::vector<std::vector<Vec2>> estimate;  ///< NaN when the vehicle has no estimate
  std::vector<std::vector<std::uint8_t>> mode;
};

/// Error series of one run (always recorded: they are small).
struct ErrorSeries {
  std::vector<double> time_s;
  std::vector<double> team_error_m;       ///< RMS over vehicles with an estimate of |p_hat_i - p|; NaN if none
  std::vector<double> max_circle_distance_m;  ///< max over vehicles of | |xi_i - p| - r |
  std::vector<double> squared_error_sum;  ///< sum over vehicles of |p_hat_i - p|^2
  std::vector<int> estimating;            ///< vehicles with an estimate
};

/// One vehicle's contribution to one step of an ErrorSeries.
struct VehicleSample {
  bool has_estimate = false;
  Vec2 estimate = Vec2::Zero();       ///< W, m
  Vec2 true_position = Vec2::Zero();  ///< W, m
};

/// Appends the step at time `t_s` to `series`: the team error over the vehicles that have an
/// estimate and the largest distance from the target's circle of radius `orbit_radius_m`. Shared
/// by the simulator and the world service so that both report the same figures.
void AppendStep(double t_s, const Vec2& target, double orbit_radius_m, std::span<const VehicleSample> vehicles,
                ErrorSeries* series);

struct InitialVehicle {
  Vec3 position = Vec3::Zero();
  double camera_yaw_rad = 0.0;
  bool has_centre = false;
  Vec2 centre = Vec2::Zero();
};

/// Initial vehicle placement of the scenario for a run seed (shared with the launcher).
std::vector<InitialVehicle> InitialPlacement(const scenario::Scenario& s, std::uint64_t run_seed);

/// Run seed of Monte-Carlo run `index`.
std::uint64_t RunSeed(std::uint64_t scenario_seed, int index);

class Simulation {
 public:
  Simulation(const scenario::Scenario& scenario, std::uint64_t run_seed, bool record_trace);

  /// Advances one time step. Returns false when the scenario's duration is reached.
  bool Step();
  void RunToEnd();

  std::uint64_t step() const { return step_; }
  const Trace& trace() const { return trace_; }
  const ErrorSeries& errors() const { return errors_; }
  const Radio& radio() const { return radio_; }
  const scenario::Scenario& scenario() const { return scenario_; }
  const estimation::VehicleEstimator& estimator(std::size_t i) const { return vehicles_[i].estimator; }
  const target::TargetState& target() const { return world_.target(); }
  /// Reports every step's messages to `observer` (nullptr: none); not owned, must outlive the run.
  void set_observer(StepObserver* observer) { observer_ = observer; }
  /// Consensus packets that the estimators did not use (other epoch, stale, malformed), summed.
  std::uint64_t unused_packets() const;

 private:
  /// One vehicle's processes, as its services hold them; the plant is the world's.
  struct Vehicle {
    VehicleId id;
    SensingProcess sensing;
    estimation::VehicleEstimator estimator;
    ControlProcess control;
    sensing::SensorReading reading;
    Vec3 true_position = Vec3::Zero();  ///< at the current step, before the plant moves
  };
  void Record();

  scenario::Scenario scenario_;
  std::uint64_t run_seed_;
  bool record_trace_;
  StepObserver* observer_ = nullptr;
  std::vector<VehicleTruthView> truth_scratch_;
  std::uint64_t step_ = 0;
  std::uint64_t total_steps_;
  std::uint64_t timeout_steps_;
  WorldProcess world_;
  Radio radio_;
  radio::HopSchedule hops_;  ///< with a radio delay: when each hop of a step happens on the run clock
  std::vector<Vehicle> vehicles_;
  Trace trace_;
  ErrorSeries errors_;
  // Scratch reused every step (the step loop allocates nothing in steady state).
  std::vector<protocol::VehicleStatePacket> states_;
  std::vector<protocol::ConsensusPacket> outbox_;
  std::vector<protocol::ConsensusPacket> next_;
  std::vector<const protocol::ConsensusPacket*> inbox_;
  std::vector<control::Neighbour> neighbour_scratch_;
  std::vector<VehicleSample> samples_;
};

}  // namespace swarmtrack::sim
