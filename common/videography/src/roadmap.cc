#include "swarmtrack/videography/roadmap.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>

namespace swarmtrack::videography {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Vec3 ToVec(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return {v[0], v[1], v[2]};
}

// The uniform sampler with its own seed: OMPL's default RNG draws its seed from a process-wide
// sequence (see roadmap.h), which would make the roadmap depend on what was sampled before.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(std::max<std::uint32_t>(1, seed));
  }
};

// OMPL's motions are checked by our SegmentClear (every <= check_step_m, both ends), so the
// clearance argument of roadmap.h holds for every roadmap edge.
class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, const Roadmap* map) : ob::MotionValidator(si), map_(map) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = map_->SegmentClear(ToVec(s1), ToVec(s2));
    if (!ok)
      ++invalid_;
    else
      ++valid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    // Only PRM's lazy variants ask where a motion fails; report the start as the last valid state.
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last.first != nullptr) si_->copyState(last.first, s1);
      last.second = 0.0;
    }
    return ok;
  }

 private:
  const Roadmap* map_;
};

// PRM* with a brute-force nearest-neighbour structure (exact and independent of any RNG: OMPL's
// default GNAT draws its pivots from an RNG seeded from the process-wide sequence).
// PRM::setNearestNeighbors would leave the structure without its distance function, hence this.
class LinearPrmStar : public og::PRMstar {
 public:
  using og::PRMstar::PRMstar;
  void setup() override {
    if (!nn_) {
      nn_ = std::make_shared<ompl::NearestNeighborsLinear<Vertex>>();
      nn_->setDistanceFunction([this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
    }
    og::PRMstar::setup();
  }
};

std::string Str(const Vec3& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

core::Error NoWay(std::string text) { return MakeError(ErrorCode::kNoPath, std::move(text)); }

}  // namespace

struct Roadmap::Impl {
  std::vector<Vec3> vertex;
  std::vector<std::vector<std::pair<std::size_t, double>>> adj;  // neighbour, length
  std::size_t edges = 0;
};

bool RoadmapParams::IsValid(std::string* why) const {
  if (!lower.allFinite() || !upper.allFinite()) return Fail(why, "lower, upper: must be finite");
  for (int i = 0; i < 3; ++i) {
    if (!(upper[i] > lower[i])) {
      std::ostringstream s;
      s << "upper: must exceed lower on every axis (axis " << i << ": " << lower[i] << " .. " << upper[i] << ")";
      return Fail(why, s.str());
    }
  }
  if (!(clearance_m >= 0.0 && clearance_m <= 100.0)) return Fail(why, "clearance_m: must be in [0, 100] m");
  if (!(check_step_m > 0.0 && check_step_m <= 1.0)) return Fail(why, "check_step_m: must be in (0, 1] m");
  if (milestones < 2 || milestones > 100000)
    return Fail(why, "milestones: must be in [2, 100000] (got " + std::to_string(milestones) + ")");
  return true;
}

Roadmap::Roadmap(const std::vector<Ellipsoid>& obstacles, const RoadmapParams& params)
    : params_(params), obstacles_(obstacles), impl_(std::make_unique<Impl>()) {}
Roadmap::~Roadmap() = default;

core::Result<std::unique_ptr<Roadmap>> Roadmap::Build(const std::vector<Ellipsoid>& obstacles,
                                                      const RoadmapParams& params) {
  std::string why;
  if (!params.IsValid(&why)) return MakeError(ErrorCode::kInvalidInput, why);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    std::string w;
    if (!obstacles[i].IsValid(&w))
      return MakeError(ErrorCode::kInvalidInput, "obstacles[" + std::to_string(i) + "]." + w);
  }
  std::unique_ptr<Roadmap> map(new Roadmap(obstacles, params));
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // PRM's progress messages are not ours to print

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(static_cast<unsigned>(i), params.lower[i]);
    bounds.setHigh(static_cast<unsigned>(i), params.upper[i]);
  }
  space->setBounds(bounds);
  const std::uint32_t seed = params.seed;
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const Roadmap* self = map.get();
  si->setStateValidityChecker([self](const ob::State* s) { return self->IsClear(ToVec(s)); });
  si->setMotionValidator(std::make_shared<SegmentValidator>(si, self));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  LinearPrmStar prm(si);
  prm.setProblemDefinition(pdef);
  prm.setup();
  const auto target = static_cast<unsigned long>(params.milestones);
  // Single-threaded, by count: PRM::solve() grows the roadmap in one thread while another looks
  // for a solution, and constructRoadmap() alternates timed phases; neither is repeatable.
  prm.growRoadmap(ob::PlannerTerminationCondition([&] { return prm.milestoneCount() >= target; }));

  ob::PlannerData pd(si);
  prm.getPlannerData(pd);
  Impl& m = *map->impl_;
  m.vertex.reserve(pd.numVertices());
  for (unsigned i = 0; i < pd.numVertices(); ++i) m.vertex.push_back(ToVec(pd.getVertex(i).getState()));
  m.adj.assign(m.vertex.size(), {});
  for (unsigned i = 0; i < pd.numVertices(); ++i) {
    std::vector<unsigned> out;
    pd.getEdges(i, out);
    std::sort(out.begin(), out.end());
    for (unsigned j : out) {
      if (j == i) continue;
      const double len = (m.vertex[i] - m.vertex[j]).norm();
      const auto add = [&](std::size_t a, std::size_t b) {
        auto& v = m.adj[a];
        if (std::none_of(v.begin(), v.end(), [b](const auto& e) { return e.first == b; })) v.emplace_back(b, len);
      };
      add(i, j);
      add(j, i);
    }
  }
  for (auto& v : m.adj) {
    std::sort(v.begin(), v.end());
    m.edges += v.size();
  }
  m.edges /= 2;
  return map;
}

std::size_t Roadmap::milestones() const { return impl_->vertex.size(); }
std::size_t Roadmap::edges() const { return impl_->edges; }
std::vector<Vec3> Roadmap::MilestonePositions() const { return impl_->vertex; }

bool Roadmap::IsClear(const Vec3& p) const {
  const double r = params_.clearance_m + 0.5 * params_.check_step_m;
  for (const Ellipsoid& o : obstacles_) {
    if (o.Level(p) <= 1.0) return false;
    // Outside the ellipsoid scaled by 1 + r / (smallest semi-axis), which contains the ellipsoid
    // grown by r: clear without the exact (iterative) distance.
    const double s = 1.0 + r / o.semi_axes.minCoeff();
    if (o.Level(p) > s * s) continue;
    if (o.DistanceOutside(p) < r) return false;
  }
  return true;
}

bool Roadmap::SegmentClear(const Vec3& a, const Vec3& b) const {
  const double r = params_.clearance_m + 0.5 * params_.check_step_m;
  bool near = false;
  for (const Ellipsoid& o : obstacles_) {
    Ellipsoid grown = o;
    grown.semi_axes *= 1.0 + r / o.semi_axes.minCoeff();
    near = near || grown.SegmentIntersects(a, b);
  }
  if (!near) return true;  // the segment misses every shell that holds a point closer than r
  const double len = (b - a).norm();
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(len / params_.check_step_m)));
  for (std::size_t i = 0; i <= n; ++i) {
    if (!IsClear(a + (b - a) * (static_cast<double>(i) / static_cast<double>(n)))) return false;
  }
  return true;
}

namespace {
// Why `p` is not clear: the obstacle nearest to it with its distance.
std::string Blocked(const std::vector<Ellipsoid>& obstacles, const Vec3& p, double clearance, const char* what) {
  std::size_t best = 0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const double di = obstacles[i].DistanceOutside(p);
    if (di < d) {
      d = di;
      best = i;
    }
  }
  std::ostringstream s;
  if (d <= 0.0) {
    s << "the " << what << " " << Str(p) << " is inside obstacles[" << best << "]";
  } else {
    s << "the " << what << " " << Str(p) << " is " << d << " m from obstacles[" << best << "], within the clearance "
      << clearance << " m";
  }
  return s.str();
}
}  // namespace

core::Result<std::vector<Vec3>> Roadmap::Path(const Vec3& a, const Vec3& b) const {
  if (!a.allFinite() || !b.allFinite()) return NoWay("the start and the goal must be finite");
  if (!IsClear(a)) return NoWay(Blocked(obstacles_, a, params_.clearance_m, "start"));
  if (!IsClear(b)) return NoWay(Blocked(obstacles_, b, params_.clearance_m, "goal"));
  if (SegmentClear(a, b)) return std::vector<Vec3>{a, b};
  const Impl& m = *impl_;
  const std::size_t n = m.vertex.size();
  // The ends join the nearest milestones they see (at most kConnect each), nearest first.
  constexpr std::size_t kConnect = 15;
  const auto connect = [&](const Vec3& p) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = (m.vertex[i] - p).squaredNorm();
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return d[x] < d[y]; });
    std::vector<std::pair<std::size_t, double>> out;
    for (std::size_t i : order) {
      if (out.size() >= kConnect) break;
      if (SegmentClear(p, m.vertex[i])) out.emplace_back(i, std::sqrt(d[i]));
    }
    return out;
  };
  const auto from_a = connect(a), from_b = connect(b);
  if (from_a.empty()) return NoWay("the start " + Str(a) + " sees no milestone of the roadmap");
  if (from_b.empty()) return NoWay("the goal " + Str(b) + " sees no milestone of the roadmap");
  // Dijkstra over the milestones (node n = the goal), seeded with the start's connections.
  const std::size_t goal = n;
  std::vector<double> dist(n + 1, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> prev(n + 1, std::numeric_limits<std::size_t>::max());
  std::vector<double> to_goal(n, std::numeric_limits<double>::infinity());
  for (const auto& [i, len] : from_b) to_goal[i] = len;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (const auto& [i, len] : from_a) {
    if (len < dist[i]) {
      dist[i] = len;
      q.emplace(len, i);
    }
  }
  while (!q.empty()) {
    const double du = q.top().first;  // not a structured binding: lambdas below capture it
    const std::size_t u = q.top().second;
    q.pop();
    if (du > dist[u]) continue;
    if (u == goal) break;
    const auto relax = [&](std::size_t v, double len) {
      if (du + len < dist[v]) {
        dist[v] = du + len;
        prev[v] = u;
        q.emplace(dist[v], v);
      }
    };
    for (const auto& [v, len] : m.adj[u]) relax(v, len);
    if (std::isfinite(to_goal[u])) relax(goal, to_goal[u]);
  }
  if (!std::isfinite(dist[goal])) {
    return NoWay("no path on the roadmap from the start " + Str(a) + " to the goal " + Str(b) +
                 " (they lie in parts of it that are not connected; more milestones may join them)");
  }
  std::vector<Vec3> raw = {b};
  for (std::size_t v = prev[goal]; v != std::numeric_limits<std::size_t>::max(); v = prev[v])
    raw.push_back(m.vertex[v]);
  raw.push_back(a);
  std::reverse(raw.begin(), raw.end());
  // Greedy shortcut: from each kept point jump to the farthest later point it sees.
  std::vector<Vec3> out = {raw.front()};
  std::size_t i = 0;
  while (i + 1 < raw.size()) {
    std::size_t j = raw.size() - 1;
    while (j > i + 1 && !SegmentClear(raw[i], raw[j])) --j;
    out.push_back(raw[j]);
    i = j;
  }
  return out;
}

core::Result<Vec3> Roadmap::Exit(const Vec3& p) const {
  if (!p.allFinite()) return NoWay("the point must be finite");
  const double r = params_.clearance_m + 0.5 * params_.check_step_m;
  Vec3 q = p;
  for (std::size_t round = 0; round <= obstacles_.size(); ++round) {
    std::size_t hit = obstacles_.size();
    for (std::size_t i = 0; i < obstacles_.size() && hit == obstacles_.size(); ++i) {
      if (obstacles_[i].DistanceOutside(q) < r) hit = i;
    }
    if (hit == obstacles_.size()) break;
    if (round > 0) {
      return NoWay("the way out of the clearance of one obstacle from " + Str(p) + " meets obstacles[" +
                   std::to_string(hit) + "]");
    }
    const Ellipsoid& o = obstacles_[hit];
    // Inside is allowed: x̃ is cast up to an obstacle's surface, and interpolated between two grid
    // points it lies on a chord, inside the convex obstacle, deep inside where one point is cast
    // short by the obstacle and the next is not. Only the centre has no way out.
    if (o.Level(q) < 1e-12)
      return NoWay("the point " + Str(p) + " is at the centre of obstacles[" + std::to_string(hit) + "]");
    // Along c + t (q - c), t >= 1, the distance to the convex obstacle grows: bisect for the
    // first t with distance >= r (plus a hair so that IsClear agrees).
    const Vec3 u = q - o.centre;
    double lo = 1.0, hi = 2.0;
    while (o.DistanceOutside(o.centre + hi * u) < r * (1.0 + 1e-9) + 1e-9) hi *= 2.0;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (o.DistanceOutside(o.centre + mid * u) < r * (1.0 + 1e-9) + 1e-9 ? lo : hi) = mid;
    }
    const Vec3 next = o.centre + hi * u;
    // The way out must keep clear of the others.
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      if (i == hit) continue;
      const double len = (next - q).norm();
      const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(len / params_.check_step_m)));
      for (std::size_t k = 0; k <= n; ++k) {
        if (obstacles_[i].DistanceOutside(q + (next - q) * (static_cast<double>(k) / static_cast<double>(n))) < r) {
          return NoWay("the way out of the clearance of obstacles[" + std::to_string(hit) + "] from " + Str(p) +
                       " meets obstacles[" + std::to_string(i) + "]");
        }
      }
    }
    q = next;
  }
  return q;
}

double PathLength(const std::vector<Vec3>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

Vec3 PointAlong(const std::vector<Vec3>& path, double f) {
  if (path.empty()) return Vec3::Constant(kNaN);
  if (path.size() == 1) return path.front();
  const double total = PathLength(path);
  if (!(total > 0.0)) return path.front();
  double want = std::clamp(f, 0.0, 1.0) * total;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    if (want <= seg || i + 1 == path.size()) {
      const double g = seg > 0.0 ? std::min(1.0, want / seg) : 1.0;
      return path[i - 1] + g * (path[i] - path[i - 1]);
    }
    want -= seg;
  }
  return path.back();
}

}  // namespace swarmtrack::videography
