// swarmtrack_hostile_writer: joins a running swarm (same domain and topic prefix) and, on every clock
// tick it sees, publishes bogus samples on every topic: NaN, out-of-range, wrong-sender, replayed
// (real packets from two ticks ago) and duplicate (the newest real packet again). Used by the hostile
// writer fault test; prints "SENT <count>" at the end.
//
// Targeted attacks (--attack, comma-separated; each one packet, or one per tick, that an ordinary DDS
// participant on the swarm's domain and prefix can send; see issue 13):
//   flood            the above (default)
//   state-future     five VehicleStates of the victim with step 2^62 (once, at the first tick)
//   consensus-ahead  per tick and vehicle, a consensus packet keyed one step ahead (step k+1, exchange
//                    2, round 255)
//   restamp          per tick, the victim's consensus packets of the previous step re-stamped for this
//                    step, sent on the tick (so before the genuine ones)
//   stop             one ClockTick with stop = true and the world's sender id (at --stop-at-step)
//   impersonate      per tick from --from-step on, what the world takes from the victim, well-formed
//                    and for the current step, sent on the tick (so before the genuine samples): its
//                    estimate (20 m off), its setpoint (hold at the origin) and the step-done of its
//                    three processes
//   blind            while it hears no clock (an outsider of a secured swarm), every 200 ms a forged
//                    stop tick and one consensus packet per vehicle, written blind
//
//   swarmtrack_hostile_writer --dds fastdds|cyclonedds --domain D --prefix P --vehicles N [--timeout-s S]
//                             [--attack LIST] [--victim V] [--stop-at-step K] [--from-step K]
//                             [--security DIR --identity ROLE]
//
// --security makes it an insider: a participant with identity ROLE (e.g. v3-estimator) of a swarm's
// DDS Security directory, writing in that identity's partition. Writers its permissions refuse are
// skipped (and counted as REFUSED); what it sends under another vehicle's id must be rejected by the
// receivers' sender binding. At the end it prints "HEARD <n>" (genuine clock ticks, consensus
// packets and vehicle states it read: 0 for an outsider of a secured swarm) and "SENT <count>".

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "swarmtrack/protocol/topic_names.h"
#include "swarmtrack/transport/transport.h"

namespace st = swarmtrack::transport;
using swarmtrack::kNaN;
using swarmtrack::Vec2;
using swarmtrack::Vec3;
using swarmtrack::VehicleId;

namespace {

volatile std::sig_atomic_t g_term = 0;
extern "C" void OnTerm(int /*sig*/) { g_term = 1; }

/// Writers refused by DDS Security permissions (an insider may write only what its role may).
int g_refused = 0;
bool g_secured = false;

template <typename T>
std::unique_ptr<st::Writer<T>> W(st::Transport& t, const std::string& topic = "",
                                 std::optional<st::Qos> qos = std::nullopt) {
  st::EndpointOptions o;
  if (!topic.empty()) o.topic = topic;
  o.qos = qos;
  auto w = t.CreateWriter<T>(o);
  if (!w.ok()) {
    std::fprintf(stderr, "hostile: %s\n", w.error().ToString().c_str());
    if (!g_secured) std::exit(1);
    ++g_refused;
    return nullptr;
  }
  return std::move(w).value();
}

std::string VehicleTopic(std::string_view base, VehicleId v) {
  return swarmtrack::protocol::topic::PerVehicle(base, v);
}

// SIGTERM ends the attack with its count printed as at the stop tick (a test that ends the hostile
// writer after the run, before it saw the stop tick, still learns how much it sent).

}  // namespace

int main(int argc, char** argv) {
  st::Vendor vendor = st::Vendor::kFastDds;
  std::uint32_t domain = 0;
  std::string prefix;
  VehicleId n = 5;
  double timeout_s = 120.0;
  std::string attacks = "flood";
  VehicleId fixed_victim = 2;
  std::uint64_t stop_at = 50;
  std::uint64_t from_step = 20;
  std::string security_dir, identity;
  static const char* const kUsage =
      "usage: swarmtrack_hostile_writer --dds fastdds|cyclonedds --domain D --prefix P --vehicles N\n"
      "         [--timeout-s S] [--attack flood,state-future,consensus-ahead,restamp,stop,impersonate,blind]\n"
      "         [--victim V] [--stop-at-step K] [--from-step K] [--security DIR --identity ROLE]\n"
      "Joins a running swarm (same domain and topic prefix) and attacks it on every clock tick; prints\n"
      "SENT <count> at the end. Test tool of tests/fault (see the comment at the top of hostile.cc).\n";
  auto number = [](const std::string& k, const std::string& v, double lo, double hi, double* out) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || end == nullptr || *end != '\0' || !(x >= lo && x <= hi)) {
      std::fprintf(stderr, "hostile: %s: expected a number in [%g, %g], got '%s'\n", k.c_str(), lo, hi, v.c_str());
      return false;
    }
    *out = x;
    return true;
  };
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "hostile: %s needs a value\n%s", k.c_str(), kUsage);
      return 2;
    }
    const std::string v = argv[i + 1];
    double x = 0.0;
    if (k == "--dds") {
      const std::optional<st::Vendor> parsed = st::ParseVendor(v);
      if (!parsed || *parsed == st::Vendor::kInProcess) {
        std::fprintf(stderr, "hostile: --dds: expected fastdds or cyclonedds, got '%s'\n", v.c_str());
        return 2;
      }
      vendor = *parsed;
    } else if (k == "--domain") {
      if (!number(k, v, 0, 232, &x)) return 2;
      domain = static_cast<std::uint32_t>(x);
    } else if (k == "--prefix") {
      prefix = v;
    } else if (k == "--vehicles") {
      if (!number(k, v, 1, 64, &x)) return 2;
      n = static_cast<VehicleId>(x);
    } else if (k == "--timeout-s") {
      if (!number(k, v, 0.1, 86400, &x)) return 2;
      timeout_s = x;
    } else if (k == "--attack") {
      attacks = v;
    } else if (k == "--victim") {
      if (!number(k, v, 0, 63, &x)) return 2;
      fixed_victim = static_cast<VehicleId>(x);
    } else if (k == "--security") {
      security_dir = v;
    } else if (k == "--identity") {
      identity = v;
    } else if (k == "--stop-at-step") {
      if (!number(k, v, 0, 1e15, &x)) return 2;
      stop_at = static_cast<std::uint64_t>(x);
    } else if (k == "--from-step") {
      if (!number(k, v, 0, 1e15, &x)) return 2;
      from_step = static_cast<std::uint64_t>(x);
    } else {
      std::fprintf(stderr, "hostile: unknown option %s\n%s", k.c_str(), kUsage);
      return 2;
    }
  }
  auto has = [&attacks](const char* a) {
    return ("," + attacks + ",").find("," + std::string(a) + ",") != std::string::npos;
  };
  for (std::size_t from = 0; from <= attacks.size();) {
    const std::size_t to = std::min(attacks.find(',', from), attacks.size());
    const std::string a = attacks.substr(from, to - from);
    if (a != "flood" && a != "state-future" && a != "consensus-ahead" && a != "restamp" && a != "stop" &&
        a != "impersonate" && a != "blind") {
      std::fprintf(stderr, "hostile: --attack: unknown attack '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
    from = to + 1;
  }
  if (prefix.empty()) {
    std::fprintf(stderr, "hostile: --prefix is required (the swarm's topic prefix)\n%s", kUsage);
    return 2;
  }
  if (fixed_victim >= n) {
    std::fprintf(stderr, "hostile: --victim must be below --vehicles\n");
    return 2;
  }
  if (security_dir.empty() != identity.empty()) {
    std::fprintf(stderr, "hostile: --security and --identity go together\n%s", kUsage);
    return 2;
  }
  st::TransportOptions o;
  o.domain_id = domain;
  o.topic_prefix = prefix;
  o.name = "hostile";
  if (!security_dir.empty()) {
    // A vehicle's identity vN-role writes in partition vN; the world in partition "world".
    const std::size_t dash = identity.find('-');
    const std::string partition = identity[0] == 'v' && dash != std::string::npos ? identity.substr(0, dash) : identity;
    o.security = st::SecurityOptions{.files = st::SecurityFilesIn(security_dir, identity, vendor),
                                     .writer_partition = partition,
                                     .bind_senders = true,
                                     .check_files = true};
    g_secured = true;
  }
  auto made = st::MakeTransport(vendor, o);
  if (!made.ok()) {
    std::fprintf(stderr, "hostile: %s\n", made.error().ToString().c_str());
    return 1;
  }
  st::Transport& t = **made;
  auto consensus = W<st::ConsensusPacket>(t);
  // The services read states with the lockstep data QoS (reliable): a best-effort writer would not match.
  auto states = W<st::VehicleStatePacket>(t, std::string(st::MessageTraits<st::VehicleStatePacket>::kTopic),
                                          st::QosFor(st::QosClass::kExchange));
  auto truth = W<st::GroundTruthPacket>(t);
  auto setpoints = W<st::SetpointPacket>(t);
  auto ticks = W<st::ClockTickPacket>(t);
  std::vector<std::unique_ptr<st::Writer<st::ObservationPacket>>> obs;
  std::vector<std::unique_ptr<st::Writer<st::TargetEstimatePacket>>> est;
  std::vector<std::unique_ptr<st::Writer<st::StepDonePacket>>> done;
  for (VehicleId v = 0; v < n; ++v) {
    obs.push_back(W<st::ObservationPacket>(t, VehicleTopic(st::MessageTraits<st::ObservationPacket>::kTopic, v)));
    est.push_back(
        W<st::TargetEstimatePacket>(t, VehicleTopic(st::MessageTraits<st::TargetEstimatePacket>::kTopic, v)));
  }
  for (int kind = 1; kind <= 3; ++kind) {
    done.push_back(W<st::StepDonePacket>(t, swarmtrack::protocol::topic::StepDone(kind)));
  }
  // Real traffic, for replays and duplicates; the clock paces the attack.
  // Only the swarm's own samples (not our bogus ones: re-publishing those would be a flood that
  // grows every tick, which tests history depth, not validation).
  st::EndpointOptions data;
  data.qos = st::QosFor(st::QosClass::kExchange);
  data.ignore_own_participant = true;
  st::EndpointOptions real;
  real.ignore_own_participant = true;
  auto real_consensus = t.CreateReader<st::ConsensusPacket>(real);
  auto real_states = t.CreateReader<st::VehicleStatePacket>(data);
  auto clock = t.CreateReader<st::ClockTickPacket>();
  if (!real_consensus.ok() || !real_states.ok() || !clock.ok()) {
    std::fprintf(stderr, "hostile: no readers: %s\n",
                 (!clock.ok() ? clock.error() : !real_states.ok() ? real_states.error() : real_consensus.error())
                     .ToString()
                     .c_str());
    return 1;
  }

  std::deque<std::vector<st::ConsensusPacket>> history;  // real consensus per tick seen
  std::vector<st::VehicleStatePacket> old_states;
  std::uint64_t sent = 0;
  auto send = [&](auto& writer, const auto& msg) {
    if (writer) sent += writer->Write(msg).ok() ? 1U : 0U;
  };
  std::uint64_t heard = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::uint64_t last_tick = ~std::uint64_t{0};
  std::uint64_t seq = 1U << 30;
  bool stop = false;
  bool stop_sent = false;
  std::map<std::pair<int, int>, st::ConsensusPacket> victim_last_step;  // (exchange, round) -> newest
  std::optional<st::VehicleStatePacket> victim_state;
  // SIGTERM ends the attack with its figures printed (an outsider of a secured swarm never sees the
  // stop tick that otherwise ends it).
  std::signal(SIGTERM, OnTerm);
  while (!stop && g_term == 0 && std::chrono::steady_clock::now() < deadline) {
    auto got = (*clock)->WaitTake(std::chrono::milliseconds(200));
    std::vector<st::ConsensusPacket> now;
    if (auto c = (*real_consensus)->Take(); c.ok()) now = c.value();
    std::vector<st::VehicleStatePacket> st_now;
    if (auto s = (*real_states)->Take(); s.ok()) st_now = s.value();
    heard += now.size() + st_now.size();
    if ((!got.ok() || got.value().empty()) && has("blind") && last_tick == ~std::uint64_t{0}) {
      st::ClockTickPacket tk;
      tk.header.sender = swarmtrack::protocol::kWorldSender;
      tk.header.sequence = ++seq;
      tk.step = 1;
      tk.step_period_ns = 50000000;
      tk.stop = true;
      send(ticks, tk);
      for (VehicleId v = 0; v < n; ++v) {
        st::ConsensusPacket c;
        c.header.sender = v;
        c.header.sequence = ++seq;
        c.step = 1;
        c.sender_position = Vec3(0, 0, 30);
        c.mass_size = 3;
        c.mass[0] = c.mass[1] = c.mass[2] = 1.0;
        send(consensus, c);
      }
    }
    if (!got.ok() || got.value().empty()) continue;
    std::uint64_t k = last_tick;
    for (const auto& tick : got.value()) {
      if (tick.header.sender != swarmtrack::protocol::kWorldSender) continue;
      if (tick.header.sequence >= (1U << 30)) continue;  // our own forged tick
      ++heard;
      if (tick.stop) stop = true;
      if (tick.step == ~std::uint64_t{0}) continue;  // standby: the run has not started
      k = tick.step;
    }
    if (stop || k == last_tick) continue;
    const bool first_tick = last_tick == ~std::uint64_t{0};
    last_tick = k;
    history.push_back(now);
    if (history.size() > 3) history.pop_front();
    for (const auto& p : now) {
      if (p.header.sender == fixed_victim) victim_last_step[{static_cast<int>(p.exchange), p.round}] = p;
    }
    for (const auto& p : st_now) {
      if (p.header.sender == fixed_victim) victim_state = p;
    }

    if (has("restamp")) {
      // The victim's packets of its last step, re-stamped for this step: they arrive before the
      // genuine packets of this step (those are written only after this tick reached the victim).
      for (const auto& [key, p] : victim_last_step) {
        st::ConsensusPacket c = p;
        if (c.step >= k) continue;
        c.step = k;
        c.header.sequence = ++seq;
        send(consensus, c);
      }
    }
    if (has("consensus-ahead")) {
      for (VehicleId v = 0; v < n; ++v) {
        st::ConsensusPacket c;
        c.header.sender = v;
        c.header.sequence = ++seq;
        c.step = k + 1;
        c.exchange = swarmtrack::protocol::Exchange::kEstimateWls;
        c.round = 255;
        c.sender_position = Vec3(0, 0, 30);
        for (const auto& p : now) {
          if (p.header.sender == v) c.sender_position = p.sender_position;  // in range of its neighbours
        }
        c.mass_size = 3;
        c.mass[0] = 1.0;
        c.mass[1] = 1.0;
        c.mass[2] = 1.0;
        send(consensus, c);
      }
    }
    if (has("state-future") && first_tick) {
      st::VehicleStatePacket s = victim_state.value_or(st::VehicleStatePacket{});
      s.header.sender = fixed_victim;
      if (!victim_state) {
        s.position = Vec3(0, 0, 30);
        s.velocity = Vec3::Zero();
        s.yaw_rad = 0.0;
      }
      s.step = std::uint64_t{1} << 62;
      for (int i = 0; i < 5; ++i) {
        s.header.sequence = ++seq;
        send(states, s);
      }
    }
    if (has("stop") && k >= stop_at && !stop_sent) {
      st::ClockTickPacket tk;
      tk.header.sender = swarmtrack::protocol::kWorldSender;
      tk.header.sequence = ++seq;
      tk.step = k;
      tk.step_period_ns = 50000000;
      tk.stop = true;
      send(ticks, tk);
      stop_sent = true;
    }
    if (has("impersonate") && k >= from_step) {
      // What the world waits for from the victim at step k, all of it well-formed: before the
      // world bound these to the victim's own writers, it completed the step on them and flew the
      // victim to the forged setpoint.
      st::TargetEstimatePacket e;
      e.header.sender = fixed_victim;
      e.header.sequence = ++seq;
      e.step = k;
      e.valid = true;
      e.position = Vec2(20.0, 20.0);
      e.velocity = Vec2::Zero();
      e.covariance.setIdentity();
      send(est[fixed_victim], e);
      st::SetpointPacket sp;
      sp.header.sender = fixed_victim;
      sp.header.sequence = ++seq;
      sp.vehicle = fixed_victim;
      sp.step = k;
      sp.position = Vec3(0, 0, 30);
      sp.velocity = Vec3::Zero();
      sp.look_at = Vec2::Zero();
      send(setpoints, sp);
      for (int kind = 1; kind <= 3; ++kind) {
        st::StepDonePacket d;
        d.header.sender = fixed_victim;
        d.header.sequence = ++seq;
        d.vehicle = fixed_victim;
        d.process = static_cast<st::ProcessKind>(kind);
        d.step = k;
        send(done[static_cast<std::size_t>(kind - 1)], d);
      }
    }
    if (!has("flood")) continue;
    const VehicleId victim = static_cast<VehicleId>(k % n);

    // Consensus: NaN mass, out-of-range position, wrong (unknown) sender, replays, duplicates.
    st::ConsensusPacket c;
    c.header.sender = victim;
    c.header.sequence = ++seq;
    c.step = k;
    c.round = 0;
    c.sender_position = Vec3(0, 0, 30);
    c.mass_size = 3;
    c.mass[0] = kNaN;
    send(consensus, c);
    c.mass[0] = 1.0;
    c.sender_position = Vec3(1e12, 0, 0);
    send(consensus, c);
    c.sender_position = Vec3(0, 0, 30);
    c.mass_size = 0;
    send(consensus, c);
    c.mass_size = 3;
    c.header.sender = 200;  // no such vehicle
    send(consensus, c);
    c.header.sender = victim;
    c.step = k + 1000000;  // forged far-future key: must not poison the replay check
    send(consensus, c);
    if (history.size() >= 3) {
      for (const auto& p : history.front()) send(consensus, p);  // replayed (two ticks old)
    }
    for (const auto& p : now) send(consensus, p);  // duplicates of fresh packets

    // Vehicle state: NaN, out of range, unknown sender, replays and duplicates.
    st::VehicleStatePacket s;
    s.header.sender = victim;
    s.step = k;
    s.position = Vec3(kNaN, 0, 30);
    s.velocity = Vec3::Zero();
    s.yaw_rad = 0.0;
    send(states, s);
    s.position = Vec3(0, 0, 30);
    s.yaw_rad = 99.0;
    send(states, s);
    s.yaw_rad = 0.0;
    s.header.sender = 201;
    send(states, s);
    for (const auto& p : old_states) send(states, p);
    for (const auto& p : st_now) send(states, p);
    old_states = st_now;

    // Observation / estimate on the victim's own topics: NaN, wrong sender, out of range.
    st::ObservationPacket ob;
    ob.header.sender = victim;
    ob.step = k;
    ob.gps_position = Vec3(kNaN, kNaN, kNaN);
    send(obs[victim], ob);
    ob.gps_position = Vec3(0, 0, 30);
    ob.header.sender = (victim + 1) % n;
    send(obs[victim], ob);
    st::TargetEstimatePacket e;
    e.header.sender = victim;
    e.step = k;
    e.valid = true;
    e.position = Vec2(kNaN, 0);
    e.velocity = Vec2::Zero();
    e.covariance.setIdentity();
    send(est[victim], e);
    e.position = Vec2(0, 0);
    e.covariance(0, 0) = -1.0;
    send(est[victim], e);
    e.covariance.setIdentity();
    e.header.sender = (victim + 1) % n;
    send(est[victim], e);

    // Setpoint: NaN, wrong sender, out of range.
    st::SetpointPacket sp;
    sp.header.sender = victim;
    sp.vehicle = victim;
    sp.step = k;
    sp.position = Vec3(kNaN, 0, 0);
    sp.velocity = Vec3::Zero();
    sp.look_at = Vec2::Zero();
    send(setpoints, sp);
    sp.position = Vec3(0, 0, 30);
    sp.header.sender = (victim + 1) % n;
    send(setpoints, sp);
    sp.header.sender = victim;
    sp.look_at = Vec2(1e12, 0);
    send(setpoints, sp);

    // Ground truth and clock from a sender that is not the world; truth with NaN.
    st::GroundTruthPacket g;
    g.header.sender = victim;
    g.step = k;
    g.target_count = 1;
    g.vehicle_count = static_cast<std::uint8_t>(n);
    send(truth, g);
    if (k >= 2) {  // a replay of an older step (never the current one: that would be impersonation)
      g.header.sender = swarmtrack::protocol::kWorldSender;
      g.step = k - 2;
      send(truth, g);
    }
    st::ClockTickPacket tk;
    tk.header.sender = victim;
    tk.step = k + 5;
    tk.step_period_ns = 1;
    send(ticks, tk);

    // StepDone with a key that disagrees with the sender, and an unknown process kind.
    st::StepDonePacket d;
    d.header.sender = victim;
    d.vehicle = (victim + 1) % n;
    d.process = st::ProcessKind::kEstimator;
    d.step = k;
    send(done[1], d);
    d.vehicle = victim;
    d.process = st::ProcessKind::kTool;
    send(done[0], d);
  }
  std::printf("REFUSED %d\nHEARD %llu\nSENT %llu\n", g_refused, static_cast<unsigned long long>(heard),
              static_cast<unsigned long long>(sent));
  return 0;
}
