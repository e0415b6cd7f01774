#include "swarmtrack/recording/videography_recorder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "foxglove/FrameTransforms.pb.h"
#include "foxglove/Log.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "swarmtrack/msg/Videography.pb.h"
#include "foxglove_fields.h"
#include "swarmtrack/recording/protobuf_schema.h"
#include "swarmtrack/recording/videography_proto.h"
#include "swarmtrack/videography/wire.h"
#include "swarmtrack/viz/Videography.pb.h"

namespace swarmtrack::recording {
namespace vg = videography;

namespace {

constexpr const char* kWorldFrame = "world";
// Camera frustum drawn in the 3D panel: the Bebop 2's electronic gimbal crops a fisheye image;
// a 16:9 crop of ~80° horizontal field of view (our choice, only for the drawing), 1.5 m deep.
constexpr double kFrustumHalfWidth = 0.84;   // tan(40°)
constexpr double kFrustumHalfHeight = 0.47;  // 9/16 of it
constexpr double kFrustumDepthM = 1.5;

// Distinct colours per drone (the plan-shots figures' order).
void DroneColor(std::size_t d, double alpha, foxglove::Color* c) {
  static const double k[6][3] = {{0.82, 0.13, 0.13}, {0.13, 0.38, 0.88}, {0.13, 0.63, 0.25},
                                 {0.63, 0.13, 0.75}, {0.88, 0.5, 0.0},   {0.0, 0.5, 0.5}};
  SetColor(k[d % 6][0], k[d % 6][1], k[d % 6][2], alpha, c);
}
void SetPoint(const Vec3& p, foxglove::Point3* out) {
  out->set_x(p.x());
  out->set_y(p.y());
  out->set_z(p.z());
}
void SetPose(const Vec3& p, const Eigen::Quaterniond& q, foxglove::Pose* out) {
  out->mutable_position()->set_x(p.x());
  out->mutable_position()->set_y(p.y());
  out->mutable_position()->set_z(p.z());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
  out->mutable_orientation()->set_w(q.w());
}
Eigen::Quaterniond Yaw(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

// The camera's optical frame (drone_model.h): z along d, x right, y down in the image.
Eigen::Matrix3d CameraAxes(double yaw, double tilt, double pan) {
  const double az = yaw + pan, ca = std::cos(az), sa = std::sin(az), cg = std::cos(tilt), sg = std::sin(tilt);
  const Vec3 z(cg * ca, cg * sa, -sg);
  const Vec3 x(sa, -ca, 0.0);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = z.cross(x);
  m.col(2) = z;
  return m;
}

foxglove::SceneEntity* Entity(foxglove::SceneUpdate* scene, const std::string& id, std::uint64_t t) {
  foxglove::SceneEntity* e = scene->add_entities();
  SetTime(t, e->mutable_timestamp());
  e->set_frame_id(kWorldFrame);
  e->set_id(id);
  return e;
}

void Text(foxglove::SceneEntity* e, const Vec3& at, const std::string& text) {
  auto* label = e->add_texts();
  SetPose(at, Eigen::Quaterniond::Identity(), label->mutable_pose());
  label->set_billboard(true);
  label->set_font_size(14.0);
  label->set_scale_invariant(true);
  SetColor(1, 1, 1, 1, label->mutable_color());
  label->set_text(text);
}

}  // namespace

core::Status VideographyRecorder::Open(MessageSink* sink, const vg::VideographyScenario& scenario,
                                       const VideographyRunInfo& info) {
  sink_ = sink;
  sc_ = scenario;
  command_ = "swarmtrack " + info.command;
  sequence_drone_.assign(static_cast<std::size_t>(std::max(0, scenario.drones)), 0);
  last_shot_.assign(static_cast<std::size_t>(std::max(0, scenario.drones)), -1);
  auto run_info = sink_->AddChannel("/run_info", "json", 0, {});
  if (!run_info) return run_info.error();
  run_info_ = *run_info;
  // Wire channels first (in a fixed order, whatever sample comes first), then the derived ones.
  const auto meta = [&](const std::string& topic) {
    auto it = wire_metadata_.find(topic);
    return it == wire_metadata_.end() ? Metadata{} : it->second;
  };
  WireChannel(kVideographyAssignmentTopic, wire::ShotAssignment::descriptor(), meta(kVideographyAssignmentTopic));
  WireChannel(kVideographyTargetTopic, wire::FilmedTarget::descriptor(), meta(kVideographyTargetTopic));
  WireChannel(kVideographyTrajectoryTopic, wire::PredictedTrajectory::descriptor(), meta(kVideographyTrajectoryTopic));
  WireChannel(kVideographyPredictionTopic, wire::TargetPrediction::descriptor(), meta(kVideographyPredictionTopic));
  scene_ = WireChannel("/scene", foxglove::SceneUpdate::descriptor(), {});
  tf_ = WireChannel("/tf", foxglove::FrameTransforms::descriptor(), {});
  metrics_ = WireChannel("/metrics", viz::VideographyMetrics::descriptor(), {});
  log_ = WireChannel("/log", foxglove::Log::descriptor(), {});
  if (error_) return *error_;
  nlohmann::json j;
  j["kind"] = "start";
  j["paper"] = "videography";
  j["command"] = info.command;
  j["scenario_path"] = info.scenario_path;
  j["scenario_toml"] = info.scenario_toml;
  j["sets"] = info.sets;
  j["seed"] = scenario.seed;
  j["trial"] = info.trial;
  j["duration_s"] = info.duration_s;
  j["scenario"] = scenario.name;
  j["drones"] = scenario.drones;
  j["dt_s"] = scenario.mpc.dt_s;
  Write(run_info_, 0, 0, j.dump());
  Log(foxglove::INFO, "videography flight of '" + scenario.name + "' (" + std::to_string(scenario.drones) +
                          " drones, " + std::to_string(scenario.shots.size()) + " shots, seed " +
                          std::to_string(scenario.seed) + ", trial " + std::to_string(info.trial) + ")");
  if (error_) return *error_;
  return core::Status::Ok();
}

// Channels are keyed by topic and added once (Open() adds them all, with SetWireMetadata's).
std::uint16_t VideographyRecorder::WireChannel(const std::string& topic, const google::protobuf::Descriptor* d,
                                               const Metadata& metadata) {
  auto it = channels_.find(topic);
  if (it != channels_.end()) return it->second;
  if (error_) return kInvalidChannel;
  auto s = schema_ids_.find(d->full_name());
  if (s == schema_ids_.end()) {
    auto id = sink_->AddSchema(d->full_name(), "protobuf", FileDescriptorSetOf(d));
    if (!id) {
      error_ = id.error();
      return kInvalidChannel;
    }
    s = schema_ids_.emplace(d->full_name(), *id).first;
  }
  auto c = sink_->AddChannel(topic, "protobuf", s->second, metadata);
  if (!c) {
    error_ = c.error();
    return kInvalidChannel;
  }
  channels_[topic] = *c;
  return *c;
}

void VideographyRecorder::Write(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                                const std::string& bytes) {
  if (error_ || sink_ == nullptr || channel == kInvalidChannel) return;
  if (core::Status written =
          sink_->Write(channel, log_time_ns, publish_time_ns == 0 ? log_time_ns : publish_time_ns, bytes);
      !written.ok())
    error_ = written.error();
}

std::uint64_t VideographyRecorder::StepTimeNs(std::uint64_t k) const {
  return static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * sc_.mpc.dt_s * 1e9));
}

void VideographyRecorder::Log(int level, const std::string& text) {
  foxglove::Log l;
  SetTime(log_time_ns_, l.mutable_timestamp());
  l.set_level(static_cast<foxglove::LogLevel>(level));
  l.set_message(text);
  l.set_name(command_);
  Write(log_, log_time_ns_, log_time_ns_, l.SerializeAsString());
}

void VideographyRecorder::PutAssignment(const protocol::ShotAssignmentPacket& p, std::uint64_t publish_time_ns,
                                        const Metadata& metadata) {
  wire::ShotAssignment m;
  ToProto(p, &m);
  Write(WireChannel(kVideographyAssignmentTopic, wire::ShotAssignment::descriptor(), metadata), 0, publish_time_ns,
        m.SerializeAsString());
  if (!schedules_.empty()) return;  // the planner repeats nothing, but a second copy changes nothing
  auto decoded = vg::DecodeAssignment(p, sc_.drones, sc_.shots.size());
  if (!decoded) {
    schedules_.clear();
    Log(foxglove::ERROR, "assignment does not fit the scenario: " + decoded.error().message);
    return;
  }
  schedules_ = std::move(decoded).value();
  std::string text = "assignment (objective " + std::to_string(p.objective) + "):";
  for (const vg::DroneSchedule& s : schedules_) {
    text += " drone " + std::to_string(s.drone + 1) + ":";
    for (const vg::ScheduledShot& l : s.shots) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " shot %zu [%.1f, %.1f] s", l.shot + 1, l.start_s, l.end_s);
      text += buf;
    }
  }
  Log(foxglove::INFO, text);
  Advance(false);
}

void VideographyRecorder::PutTarget(const protocol::FilmedTargetPacket& p, std::uint64_t publish_time_ns,
                                    const Metadata& metadata) {
  wire::FilmedTarget m;
  ToProto(p, &m);
  Write(WireChannel(kVideographyTargetTopic, wire::FilmedTarget::descriptor(), metadata), StepTimeNs(p.step),
        publish_time_ns, m.SerializeAsString());
  if (p.step >= next_step_) pending_[p.step].target = p;
  Advance(false);
}

void VideographyRecorder::PutTrajectory(const protocol::PredictedTrajectoryPacket& p, std::uint64_t publish_time_ns,
                                        const Metadata& metadata) {
  wire::PredictedTrajectory m;
  ToProto(p, &m);
  Write(WireChannel(kVideographyTrajectoryTopic, wire::PredictedTrajectory::descriptor(), metadata), StepTimeNs(p.step),
        publish_time_ns, m.SerializeAsString());
  if (p.step >= next_step_ && p.header.sender < static_cast<std::uint32_t>(sc_.drones))
    pending_[p.step].drones[p.header.sender] = p;
  Advance(false);
}

void VideographyRecorder::PutPrediction(const protocol::TargetPredictionPacket& p, std::uint64_t publish_time_ns,
                                        const Metadata& metadata) {
  wire::TargetPrediction m;
  ToProto(p, &m);
  Write(WireChannel(kVideographyPredictionTopic, wire::TargetPrediction::descriptor(), metadata), StepTimeNs(p.step),
        publish_time_ns, m.SerializeAsString());
  if (p.step >= next_step_ && p.header.sender < static_cast<std::uint32_t>(sc_.drones))
    pending_[p.step].predictions.insert(p.header.sender);
  Advance(false);
}

void VideographyRecorder::PutFlightStep(const vg::FlightStepView& v) {
  const bool last = v.step == v.steps;
  PutTarget(vg::EncodeTarget(*v.target, v.step, last, ++sequence_target_), 0, {});
  if (sequence_sensing_.size() < v.outputs->size()) sequence_sensing_.resize(v.outputs->size(), 0);
  const vg::TargetSensing sensing(sc_.mpc);
  for (std::size_t d = 0; d < v.outputs->size(); ++d) {
    // What drone d's sensing process publishes (swarmtrack-videography-sensing: the same class).
    const vg::TargetPrediction tp =
        last ? vg::TargetPrediction{v.step, *v.target, {}, {}} : sensing.Step(v.step, *v.target);
    const auto p = vg::EncodePrediction(static_cast<int>(d), tp, last, ++sequence_sensing_[d]);
    if (p) {
      PutPrediction(*p, 0, {});
    } else if (!error_) {
      error_ = MakeError(ErrorCode::kUndecodable,
                         "the target prediction of step " + std::to_string(v.step) + ": " + p.error().message);
    }
  }
  for (std::size_t d = 0; d < v.outputs->size(); ++d) {
    const std::uint64_t seq = d < sequence_drone_.size() ? ++sequence_drone_[d] : 0;
    PutTrajectory(vg::EncodeStep(static_cast<int>(d), (*v.outputs)[d], !last, sc_.mpc.dt_s, seq), 0, {});
  }
}

void VideographyRecorder::Advance(bool flush) {
  // The scene needs the schedules: wait for the assignment (unless this is the end).
  if (schedules_.empty() && !flush) return;
  while (!pending_.empty()) {
    auto it = pending_.begin();
    // Every drone's trajectory and its sensing's prediction: a step acknowledged to the world
    // (launch --record) has all of its samples recorded.
    const bool complete = it->second.target.has_value() &&
                          it->second.drones.size() == static_cast<std::size_t>(sc_.drones) &&
                          it->second.predictions.size() == static_cast<std::size_t>(sc_.drones);
    if (!complete && !flush) return;
    if (it->second.target.has_value()) WriteStep(it->first, it->second);
    next_step_ = it->first + 1;
    pending_.erase(it);
  }
}

void VideographyRecorder::WriteStep(std::uint64_t k, const Pending& pending) {
  log_time_ns_ = StepTimeNs(k);
  const std::uint64_t t_ns = log_time_ns_;
  const double t = static_cast<double>(k) * sc_.mpc.dt_s;
  const protocol::FilmedTargetPacket& target = *pending.target;
  const Vec3 tp = target.position;
  foxglove::SceneUpdate scene;
  foxglove::FrameTransforms tf;
  viz::VideographyMetrics metrics;
  metrics.set_step(k);
  metrics.set_sim_time_s(t);

  // Obstacles (every step: a viewer that seeks needs them in the scene it lands on).
  for (std::size_t i = 0; i < sc_.obstacles.size(); ++i) {
    const vg::Ellipsoid& o = sc_.obstacles[i];
    auto* e = Entity(&scene, "obstacle/" + std::to_string(i + 1), t_ns);
    auto* s = e->add_spheres();
    SetPose(o.centre, Eigen::Quaterniond(o.rotation), s->mutable_pose());
    s->mutable_size()->set_x(2.0 * o.semi_axes.x());
    s->mutable_size()->set_y(2.0 * o.semi_axes.y());
    s->mutable_size()->set_z(2.0 * o.semi_axes.z());
    SetColor(0.55, 0.55, 0.6, 0.45, s->mutable_color());
  }
  {
    auto* e = Entity(&scene, "car", t_ns);
    auto* c = e->add_cubes();
    SetPose(tp + Vec3(0, 0, 0.08), Yaw(target.heading_rad), c->mutable_pose());
    c->mutable_size()->set_x(0.45);
    c->mutable_size()->set_y(0.22);
    c->mutable_size()->set_z(0.16);
    SetColor(0.9, 0.1, 0.1, 1.0, c->mutable_color());
    auto* a = e->add_arrows();
    SetPose(tp + Vec3(0, 0, 0.2), Yaw(target.heading_rad), a->mutable_pose());
    a->set_shaft_length(0.4);
    a->set_shaft_diameter(0.04);
    a->set_head_length(0.15);
    a->set_head_diameter(0.1);
    SetColor(1.0, 0.6, 0.6, 1.0, a->mutable_color());
    char buf[64];
    std::snprintf(buf, sizeof buf, "car %.2f m/s", target.speed_mps);
    Text(e, tp + Vec3(0, 0, 0.6), buf);
    auto* tr = tf.add_transforms();
    SetTime(t_ns, tr->mutable_timestamp());
    tr->set_parent_frame_id(kWorldFrame);
    tr->set_child_frame_id("car");
    tr->mutable_translation()->set_x(tp.x());
    tr->mutable_translation()->set_y(tp.y());
    tr->mutable_translation()->set_z(tp.z());
    const Eigen::Quaterniond q = Yaw(target.heading_rad);
    tr->mutable_rotation()->set_x(q.x());
    tr->mutable_rotation()->set_y(q.y());
    tr->mutable_rotation()->set_z(q.z());
    tr->mutable_rotation()->set_w(q.w());
  }
  const auto nan = std::numeric_limits<double>::quiet_NaN();
  double min_sep = nan;
  std::vector<Vec3> positions;
  for (const auto& [d, p] : pending.drones) positions.emplace_back(p.state[0], p.state[1], p.state[2]);
  for (std::size_t a = 0; a < positions.size(); ++a) {
    for (std::size_t b = a + 1; b < positions.size(); ++b) {
      const double s = (positions[a] - positions[b]).norm();
      min_sep = std::isnan(min_sep) ? s : std::min(min_sep, s);
    }
  }
  for (const auto& [d, p] : pending.drones) {
    const std::size_t di = d;
    const Vec3 pos(p.state[0], p.state[1], p.state[2]);
    const double yaw = p.state[5], tilt = p.input[4], pan = p.input[5];
    const bool solved = p.mpc_status != protocol::kNoSolve;
    if (solved) {
      ++solves_;
      cuts_ += p.mpc_status == static_cast<std::uint8_t>(vg::MpcStatus::kBudgetCut) ? 1 : 0;
      const bool failed = p.mpc_status == static_cast<std::uint8_t>(vg::MpcStatus::kFailed) ||
                          p.mpc_status == static_cast<std::uint8_t>(vg::MpcStatus::kInvalidInput);
      failures_ += failed ? 1 : 0;
      if (failed)
        Log(foxglove::WARNING, "drone " + std::to_string(d + 1) + ": MPC failed at step " + std::to_string(k));
    }
    // What the drone does now (its schedule, as FlightMetrics sees it).
    vg::ScheduleMode mode;
    const vg::DroneSchedule* schedule = di < schedules_.size() ? &schedules_[di] : nullptr;
    const bool has_mode = schedule != nullptr && !schedule->shots.empty();
    if (has_mode) mode = vg::ModeAt(*schedule, t);
    double psi = 0, theta = 0, rho = 0;
    vg::AchievedViewpoint(pos, tp, target.heading_rad, &psi, &theta, &rho);
    auto* m = metrics.add_drones();
    m->set_drone(d + 1);
    m->set_psi_deg(psi);
    m->set_theta_deg(theta);
    m->set_rho_m(rho);
    const bool in_shot = has_mode && mode.in_shot;
    m->set_shot(in_shot ? static_cast<std::uint32_t>(mode.shot + 1) : 0);
    if (in_shot) {
      const vg::Shot& shot = sc_.shots[mode.shot];
      m->set_ref_psi_deg(RadToDeg(shot.psi_rad));
      m->set_ref_theta_deg(RadToDeg(shot.theta_rad));
      m->set_ref_rho_m(shot.rho_m);
      m->set_psi_error_deg(std::abs(RadToDeg(WrapPi(DegToRad(psi) - shot.psi_rad))));
      m->set_theta_error_deg(std::abs(theta - RadToDeg(shot.theta_rad)));
      m->set_rho_error_m(std::abs(rho - shot.rho_m));
    } else {
      for (auto set : {&viz::DroneViewpoint::set_ref_psi_deg, &viz::DroneViewpoint::set_ref_theta_deg,
                       &viz::DroneViewpoint::set_ref_rho_m, &viz::DroneViewpoint::set_psi_error_deg,
                       &viz::DroneViewpoint::set_theta_error_deg, &viz::DroneViewpoint::set_rho_error_m}) {
        (m->*set)(nan);
      }
    }
    bool occluded = false;
    double clearance = std::numeric_limits<double>::infinity();
    for (const vg::Ellipsoid& o : sc_.obstacles) {
      occluded = occluded || o.SegmentIntersects(pos, tp);
      clearance = std::min(clearance, o.DistanceOutside(pos));
    }
    m->set_occluded(occluded);
    m->set_obstacle_clearance_m(std::isfinite(clearance) ? clearance : nan);
    m->set_mpc_status(p.mpc_status);
    m->set_mpc_iterations(p.mpc_iterations);
    m->set_solve_ms(solved ? p.solve_ms : nan);
    m->set_solve_cpu_ms(solved ? p.solve_cpu_ms : nan);
    // Shot starts and ends on /log.
    const int shot_now = in_shot ? static_cast<int>(mode.shot) : -1;
    if (di < last_shot_.size() && shot_now != last_shot_[di]) {
      char buf[128];
      if (last_shot_[di] >= 0) {
        std::snprintf(buf, sizeof buf, "drone %u ends shot %d at t = %.1f s", d + 1, last_shot_[di] + 1, t);
        Log(foxglove::INFO, buf);
      }
      if (shot_now >= 0) {
        std::snprintf(buf, sizeof buf, "drone %u starts shot %d at t = %.1f s", d + 1, shot_now + 1, t);
        Log(foxglove::INFO, buf);
      }
      last_shot_[di] = shot_now;
    }

    // The scene: the drone, its camera frustum, its prediction, its reference.
    auto* e = Entity(&scene, "drone/" + std::to_string(d + 1), t_ns);
    auto* kv = e->add_metadata();
    kv->set_key("shot");
    kv->set_value(in_shot ? std::to_string(mode.shot + 1) : "-");
    auto* body = e->add_spheres();
    SetPose(pos, Yaw(yaw), body->mutable_pose());
    body->mutable_size()->set_x(0.35);
    body->mutable_size()->set_y(0.35);
    body->mutable_size()->set_z(0.12);
    DroneColor(di, 1.0, body->mutable_color());
    const Eigen::Matrix3d cam = CameraAxes(yaw, tilt, pan);
    auto* fr = e->add_lines();
    fr->set_type(foxglove::LinePrimitive::LINE_LIST);
    SetPose(Vec3::Zero(), Eigen::Quaterniond::Identity(), fr->mutable_pose());
    fr->set_thickness(0.02);
    fr->set_scale_invariant(false);
    if (in_shot)
      SetColor(0.1, 0.85, 0.1, 1.0, fr->mutable_color());
    else
      SetColor(0.7, 0.7, 0.7, 1.0, fr->mutable_color());
    Vec3 corner[4];
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int c = 0; c < 4; ++c) {
      corner[c] = pos + kFrustumDepthM * (cam.col(2) + sx[c] * kFrustumHalfWidth * cam.col(0) +
                                          sy[c] * kFrustumHalfHeight * cam.col(1));
    }
    for (int c = 0; c < 4; ++c) {
      SetPoint(pos, fr->add_points());  // apex to corner
      SetPoint(corner[c], fr->add_points());
      SetPoint(corner[c], fr->add_points());  // the far rectangle
      SetPoint(corner[(c + 1) % 4], fr->add_points());
    }
    if (p.point_count > 0) {
      auto* pred = e->add_lines();
      pred->set_type(foxglove::LinePrimitive::LINE_STRIP);
      SetPose(Vec3::Zero(), Eigen::Quaterniond::Identity(), pred->mutable_pose());
      pred->set_thickness(0.03);
      DroneColor(di, 0.9, pred->mutable_color());
      SetPoint(pos, pred->add_points());
      for (std::size_t i = 0; i < p.point_count && i < p.points.size(); ++i) SetPoint(p.points[i], pred->add_points());
    }
    if (has_mode) {
      auto* ref = e->add_spheres();  // where the MPC is told to be now
      SetPose(mode.reference, Eigen::Quaterniond::Identity(), ref->mutable_pose());
      ref->mutable_size()->set_x(0.12);
      ref->mutable_size()->set_y(0.12);
      ref->mutable_size()->set_z(0.12);
      DroneColor(di, 0.5, ref->mutable_color());
      // x̃ of the shot it films (or flies to next), on the lap grid.
      const vg::ScheduledShot& leg = schedule->shots[std::min(mode.leg, schedule->shots.size() - 1)];
      if (!leg.reference.empty()) {
        auto* xt = e->add_lines();
        xt->set_type(foxglove::LinePrimitive::LINE_STRIP);
        SetPose(Vec3::Zero(), Eigen::Quaterniond::Identity(), xt->mutable_pose());
        xt->set_thickness(0.05);
        DroneColor(di, in_shot ? 0.6 : 0.3, xt->mutable_color());
        for (const Vec3& q : leg.reference) SetPoint(q, xt->add_points());
      }
    }
    char label[96];
    if (in_shot)
      std::snprintf(label, sizeof label, "d%u shot %zu  ψ %.0f° θ %.0f° ρ %.1f m", d + 1, mode.shot + 1, psi, theta,
                    rho);
    else if (has_mode)
      std::snprintf(label, sizeof label, "d%u -> shot %zu", d + 1, mode.shot + 1);
    else
      std::snprintf(label, sizeof label, "d%u", d + 1);
    Text(e, pos + Vec3(0, 0, 0.4), label);
    for (int f = 0; f < 2; ++f) {
      auto* tr = tf.add_transforms();
      SetTime(t_ns, tr->mutable_timestamp());
      tr->set_parent_frame_id(kWorldFrame);
      tr->set_child_frame_id((f == 0 ? "drone_" : "camera_") + std::to_string(d + 1));
      tr->mutable_translation()->set_x(pos.x());
      tr->mutable_translation()->set_y(pos.y());
      tr->mutable_translation()->set_z(pos.z());
      const Eigen::Quaterniond q = f == 0 ? Yaw(yaw) : Eigen::Quaterniond(cam);
      tr->mutable_rotation()->set_x(q.x());
      tr->mutable_rotation()->set_y(q.y());
      tr->mutable_rotation()->set_z(q.z());
      tr->mutable_rotation()->set_w(q.w());
    }
  }
  metrics.set_min_separation_m(min_sep);
  metrics.set_budget_cuts(cuts_);
  metrics.set_solves(solves_);
  metrics.set_failures(failures_);
  Write(scene_, t_ns, t_ns, scene.SerializeAsString());
  Write(tf_, t_ns, t_ns, tf.SerializeAsString());
  Write(metrics_, t_ns, t_ns, metrics.SerializeAsString());
  ++steps_written_;
}

void VideographyRecorder::EndRun(double wall_s, const std::string& extra) {
  Advance(true);
  nlohmann::json j;
  if (!extra.empty()) {
    j = nlohmann::json::parse(extra, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) j = nlohmann::json::object();
  }
  j["kind"] = "end";
  j["steps"] = steps_written_;
  j["wall_s"] = wall_s;
  j["mpc_solves"] = solves_;
  j["mpc_budget_cuts"] = cuts_;
  end_json_ = j.dump();
  Log(foxglove::INFO, "flight ended after " + std::to_string(steps_written_) + " steps");
}

core::Status VideographyRecorder::Close() {
  if (sink_ == nullptr) return error_ ? *error_ : MakeError(ErrorCode::kUsage, "recorder is not open");
  Advance(true);
  if (!end_json_.empty()) Write(run_info_, log_time_ns_, log_time_ns_, end_json_);
  MessageSink* sink = sink_;
  sink_ = nullptr;
  if (error_) {
    (void)sink->Close();  // the run's first error is the one to report
    return *error_;
  }
  return sink->Close();
}

// ---- the report from a recording ----------------------------------------------------------------

namespace {
bool RunInfoRecords(const McapReader& reader, nlohmann::json* start, nlohmann::json* end) {
  const auto ch = reader.ChannelId("/run_info");
  if (!ch) return false;
  for (const auto& m : reader.messages()) {
    if (m.channel_id != ch) continue;
    nlohmann::json j = nlohmann::json::parse(m.data, nullptr, false);
    if (!j.is_object()) continue;
    if (j.value("kind", "") == "start") *start = j;
    if (j.value("kind", "") == "end") *end = j;
  }
  return start->is_object();
}

std::optional<std::uint16_t> ChannelOf(const McapReader& r, const std::string& topic, const std::string& schema,
                                       std::string* why) {
  const auto c = r.ChannelId(topic);
  if (!c) {
    *why = std::string("recording has no ") + topic + " channel";
    return std::nullopt;
  }
  const auto& ch = r.channels().at(*c);
  auto s = r.schemas().find(ch.schema_id);
  if (ch.message_encoding != "protobuf" || s == r.schemas().end() || s->second.name != schema) {
    *why = std::string(topic) + ": expected protobuf " + schema;
    return std::nullopt;
  }
  return c;
}

// DecodeAssignment with its reason in `why` (the report's checks are chained).
bool DecodeSchedules(const protocol::ShotAssignmentPacket& p, const vg::VideographyScenario& sc,
                     std::vector<vg::DroneSchedule>* out, std::string* why) {
  auto r = vg::DecodeAssignment(p, sc.drones, sc.shots.size());
  if (!r) return (*why = r.error().message, false);
  *out = std::move(r).value();
  return true;
}

// FromProto with its reason in `why` (the report's checks are chained).
template <typename Message, typename Packet>
bool Decode(const Message& pb, Packet* p, std::string* why) {
  auto r = FromProto(pb);
  if (!r) return (*why = r.error().message, false);
  *p = std::move(r).value();
  return true;
}

}  // namespace

bool IsVideographyRecording(const McapReader& reader) {
  nlohmann::json start, end;
  return RunInfoRecords(reader, &start, &end) && start.value("paper", "") == "videography";
}

namespace {

// The report, its reason in `why` when the recording lacks what it needs.
bool Report(const McapReader& reader, VideographyRecordedRun* out, std::string* why) {
  nlohmann::json start, end;
  if (!RunInfoRecords(reader, &start, &end) || start.value("paper", "") != "videography") {
    *why = "/run_info: no videography start record";
    return false;
  }
  out->scenario_path = start.value("scenario_path", "");
  out->command = start.value("command", "");
  out->trial = start.value("trial", 0);
  out->duration_s = start.value("duration_s", 0.0);
  auto parsed = vg::ParseVideographyScenario(start.value("scenario_toml", ""), out->scenario_path + " (recorded)",
                                             start.value("sets", std::vector<std::string>{}));
  if (!parsed) {
    const std::vector<std::string> errors = parsed.error().Lines();
    *why = "recorded scenario: " + (errors.empty() ? std::string("invalid") : errors.front());
    return false;
  }
  out->scenario = std::move(parsed).value();
  const vg::VideographyScenario& sc = out->scenario;
  const auto a_ch = ChannelOf(reader, kVideographyAssignmentTopic, "swarmtrack.wire.ShotAssignment", why);
  const auto t_ch =
      a_ch ? ChannelOf(reader, kVideographyTargetTopic, "swarmtrack.wire.FilmedTarget", why) : std::nullopt;
  const auto p_ch =
      t_ch ? ChannelOf(reader, kVideographyTrajectoryTopic, "swarmtrack.wire.PredictedTrajectory", why) : std::nullopt;
  if (!p_ch) return false;
  std::vector<vg::DroneSchedule> schedules;
  std::map<std::uint64_t, protocol::FilmedTargetPacket> targets;
  std::map<std::uint64_t, std::map<std::uint32_t, protocol::PredictedTrajectoryPacket>> steps;
  std::size_t index = 0;
  for (const auto& m : reader.messages()) {
    ++index;
    const auto where = [&](const std::string& topic) {
      return std::string(topic) + " message " + std::to_string(index) + " (log time " +
             std::to_string(static_cast<double>(m.log_time_ns) * 1e-9) + " s): ";
    };
    std::string w;
    if (m.channel_id == a_ch && schedules.empty()) {
      wire::ShotAssignment pb;
      protocol::ShotAssignmentPacket p;
      if (!pb.ParseFromString(m.data) || !Decode(pb, &p, &w) || !protocol::IsValid(p, &w) ||
          !DecodeSchedules(p, sc, &schedules, &w)) {
        *why = where(kVideographyAssignmentTopic) + (w.empty() ? "undecodable" : w);
        return false;
      }
    } else if (m.channel_id == t_ch) {
      wire::FilmedTarget pb;
      protocol::FilmedTargetPacket p;
      if (!pb.ParseFromString(m.data) || !Decode(pb, &p, &w) || !protocol::IsValid(p, &w)) {
        *why = where(kVideographyTargetTopic) + (w.empty() ? "undecodable" : w);
        return false;
      }
      targets[p.step] = p;
    } else if (m.channel_id == p_ch) {
      wire::PredictedTrajectory pb;
      protocol::PredictedTrajectoryPacket p;
      if (!pb.ParseFromString(m.data) || !Decode(pb, &p, &w) || !protocol::IsValid(p, &w)) {
        *why = where(kVideographyTrajectoryTopic) + (w.empty() ? "undecodable" : w);
        return false;
      }
      if (p.header.sender >= static_cast<std::uint32_t>(sc.drones)) {
        *why = where(kVideographyTrajectoryTopic) + "drone " + std::to_string(p.header.sender) +
               " is not a drone of the scenario";
        return false;
      }
      steps[p.step][p.header.sender] = p;
    }
  }
  if (schedules.empty()) {
    *why = std::string(kVideographyAssignmentTopic) + ": no assignment recorded";
    return false;
  }
  if (targets.empty()) {
    *why = std::string(kVideographyTargetTopic) + ": no target recorded";
    return false;
  }
  // Every step from 0 to the last target's, each with the target and every drone (as the world
  // observes them), the last one carrying stop.
  const std::uint64_t last = targets.rbegin()->first;
  vg::FlightMetrics metrics(sc, schedules, /*keep_trace=*/true);  // the trace: report --plot
  const auto drones = static_cast<std::size_t>(sc.drones);
  std::vector<vg::DroneState> x(drones);
  for (std::uint64_t k = 0; k <= last; ++k) {
    auto t = targets.find(k);
    if (t == targets.end()) {
      *why = std::string(kVideographyTargetTopic) + ": no target of step " + std::to_string(k);
      return false;
    }
    auto s = steps.find(k);
    for (std::size_t d = 0; d < drones; ++d) {
      if (s == steps.end() || s->second.count(static_cast<std::uint32_t>(d)) == 0) {
        *why = std::string(kVideographyTrajectoryTopic) + ": no trajectory of drone " + std::to_string(d + 1) +
               " for step " + std::to_string(k);
        return false;
      }
      bool solved = false;
      const vg::DroneStepOutput o = vg::DecodeStep(s->second.at(static_cast<std::uint32_t>(d)), &solved);
      x[d] = o.state;
      if (solved && k < last) metrics.AddSolve(o);
    }
    metrics.Observe(static_cast<double>(k) * sc.mpc.dt_s, t->second.position, t->second.heading_rad, x);
  }
  if (!targets.rbegin()->second.stop) {
    *why = std::string(kVideographyTargetTopic) + ": the last recorded step " + std::to_string(last) +
           " does not end the flight (stop not set): a recording cut short?";
    return false;
  }
  metrics.Finish(&out->result);
  out->steps = last;
  out->flown_s = static_cast<double>(last) * sc.mpc.dt_s;
  out->wall_s = end.is_object() ? end.value("wall_s", 0.0) : 0.0;
  out->result.wall_s = out->wall_s;
  return true;
}

}  // namespace

core::Result<VideographyRecordedRun> VideographyReportFromRecording(const McapReader& reader) {
  VideographyRecordedRun run;
  std::string why;
  if (!Report(reader, &run, &why)) return MakeError(ErrorCode::kIncomplete, why);
  return run;
}

}  // namespace swarmtrack::recording
