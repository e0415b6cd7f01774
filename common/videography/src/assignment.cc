#include "swarmtrack/videography/assignment.h"

#include <CbcModel.hpp>
#include <CoinPackedMatrix.hpp>
#include <OsiClpSolverInterface.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::videography {

namespace {
constexpr double kTimeEps = 1e-9;

struct Vertex {
  std::size_t shot, cand;
  double start, cost;
};

std::vector<Vertex> Vertices(const AssignmentProblem& p) {
  std::vector<Vertex> v;
  for (std::size_t j = 0; j < p.shots(); ++j) {
    for (std::size_t a = 0; a < p.candidates[j].size(); ++a)
      v.push_back({j, a, p.candidates[j][a].start_s, p.candidates[j][a].cost});
  }
  return v;
}

bool Follows(const AssignmentProblem& p, std::size_t j, double start_a, double start_b) {
  return start_b >= start_a + p.tau_s[j] - kTimeEps;
}

void SortAssignment(std::vector<AssignedShot>* a) {
  std::sort(a->begin(), a->end(), [](const AssignedShot& x, const AssignedShot& y) {
    return x.drone != y.drone ? x.drone < y.drone : x.start_s < y.start_s;
  });
}

// Fills end times and per-shot costs (H_shot and H_trans from the previous shot of the drone).
void FillCosts(const AssignmentProblem& p, std::vector<AssignedShot>* a) {
  for (AssignedShot& x : *a) x.start_s = p.candidates[x.shot][x.candidate].start_s;
  SortAssignment(a);
  for (std::size_t i = 0; i < a->size(); ++i) {
    AssignedShot& s = (*a)[i];
    s.start_s = p.candidates[s.shot][s.candidate].start_s;
    s.end_s = s.start_s + p.tau_s[s.shot];
    s.shot_cost = p.candidates[s.shot][s.candidate].cost;
    s.transition_cost = 0.0;
    if (i > 0 && (*a)[i - 1].drone == s.drone) {
      const AssignedShot& prev = (*a)[i - 1];
      s.transition_cost = p.transition(prev.shot, prev.candidate, s.shot, s.candidate);
    }
  }
}

std::string ShotList(const std::vector<std::size_t>& shots) {
  std::ostringstream s;
  for (std::size_t i = 0; i < shots.size(); ++i) {
    if (i > 0) s << (i + 1 == shots.size() ? " and " : ", ");
    s << shots[i] + 1;
  }
  return s.str();
}

void MaxClique(const std::vector<std::vector<bool>>& adj, std::vector<std::size_t>& r, std::vector<std::size_t> cand,
               std::vector<std::size_t>* best) {
  if (cand.empty()) {
    if (r.size() > best->size()) *best = r;
    return;
  }
  if (r.size() + cand.size() <= best->size()) return;
  while (!cand.empty()) {
    if (r.size() + cand.size() <= best->size()) return;
    const std::size_t v = cand.back();
    cand.pop_back();
    std::vector<std::size_t> next;
    for (std::size_t u : cand) {
      if (adj[v][u]) next.push_back(u);
    }
    r.push_back(v);
    MaxClique(adj, r, next, best);
    r.pop_back();
  }
}
}  // namespace

const char* ToString(AssignmentStatus s) {
  switch (s) {
    case AssignmentStatus::kOptimal:
      return "optimal";
    case AssignmentStatus::kInfeasible:
      return "infeasible";
    case AssignmentStatus::kTimeLimit:
      return "time_limit";
    case AssignmentStatus::kTimeLimitNoSolution:
      return "time_limit_no_solution";
    case AssignmentStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool AssignmentProblem::IsValid(std::string* why) const {
  std::ostringstream s;
  if (drones < 1 || drones > 1000) {
    s << "drones: must be in [1, 1000] (got " << drones << ")";
  } else if (candidates.size() != tau_s.size()) {
    s << "candidates: one list per shot expected (" << tau_s.size() << " shots, " << candidates.size() << " lists)";
  } else if (!transition) {
    s << "transition: not set";
  } else {
    for (std::size_t j = 0; j < tau_s.size() && s.tellp() == 0; ++j) {
      if (!(tau_s[j] > 0.0 && std::isfinite(tau_s[j]))) s << "tau_s[" << j << "]: must be finite and > 0";
      for (const Candidate& c : candidates[j]) {
        if (!std::isfinite(c.start_s) || !std::isfinite(c.cost) || c.cost < 0.0) {
          s << "candidates[" << j << "]: start and cost must be finite, cost >= 0";
          break;
        }
      }
    }
  }
  if (s.tellp() == 0) return true;
  if (why != nullptr) *why = s.str();
  return false;
}

std::string DiagnoseInfeasible(const AssignmentProblem& p) {
  for (std::size_t j = 0; j < p.shots(); ++j) {
    if (p.candidates[j].empty()) return "(6c): shot " + std::to_string(j + 1) + " has no sampled start time (3d)";
  }
  // Shots that can never share a drone: no sampled starts let either follow the other (3e).
  const std::size_t n = p.shots();
  std::vector<std::vector<bool>> clash(n, std::vector<bool>(n, false));
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = j + 1; k < n; ++k) {
      bool compatible = false;
      for (const Candidate& a : p.candidates[j]) {
        for (const Candidate& b : p.candidates[k]) {
          if (Follows(p, j, a.start_s, b.start_s) || Follows(p, k, b.start_s, a.start_s)) compatible = true;
        }
      }
      clash[j][k] = clash[k][j] = !compatible;
    }
  }
  std::vector<std::size_t> all(n), r, best;
  for (std::size_t j = 0; j < n; ++j) all[j] = j;
  MaxClique(clash, r, all, &best);
  std::sort(best.begin(), best.end());
  std::ostringstream s;
  const std::string drones = std::to_string(p.drones) + (p.drones == 1 ? " drone is" : " drones are");
  if (best.size() > static_cast<std::size_t>(p.drones)) {
    s << "(6c) with (6e): shots " << ShotList(best) << (best.size() == 2 ? " overlap" : " pairwise overlap")
      << " (no sampled starts let one follow the other) and only " << drones << " free";
  } else {
    s << "(6c) with (6e): every pair of shots fits on one drone, but no " << p.drones
      << " time-ordered sequences of the sampled starts cover all " << n << " shots (more drones or more samples)";
  }
  return s.str();
}

bool CheckAssignment(const AssignmentProblem& p, const std::vector<AssignedShot>& a, std::string* why) {
  std::ostringstream s;
  std::vector<int> seen(p.shots(), 0);
  for (const AssignedShot& x : a) {
    if (x.shot >= p.shots()) {
      s << "shot index " << x.shot << " out of range";
    } else if (x.candidate >= p.candidates[x.shot].size()) {
      s << "shot " << x.shot + 1 << ": candidate " << x.candidate << " out of range (3d)";
    } else if (x.drone < 0 || x.drone >= p.drones) {
      s << "shot " << x.shot + 1 << ": drone " << x.drone << " out of range";
    } else if (++seen[x.shot] > 1) {
      s << "shot " << x.shot + 1 << " assigned twice (3c)";
    }
    if (s.tellp() != 0) break;
  }
  for (std::size_t j = 0; j < p.shots() && s.tellp() == 0; ++j) {
    if (seen[j] == 0) s << "shot " << j + 1 << " not assigned (3b)";
  }
  if (s.tellp() == 0) {
    std::vector<AssignedShot> sorted = a;
    for (AssignedShot& x : sorted) x.start_s = p.candidates[x.shot][x.candidate].start_s;  // not the stored one
    SortAssignment(&sorted);
    for (std::size_t i = 1; i < sorted.size(); ++i) {
      const AssignedShot &u = sorted[i - 1], &v = sorted[i];
      if (u.drone == v.drone &&
          !Follows(p, u.shot, p.candidates[u.shot][u.candidate].start_s, p.candidates[v.shot][v.candidate].start_s)) {
        s << "drone " << u.drone + 1 << ": shot " << v.shot + 1 << " starts before shot " << u.shot + 1 << " ends (3e)";
        break;
      }
    }
  }
  if (s.tellp() == 0) return true;
  if (why != nullptr) *why = s.str();
  return false;
}

double AssignmentCost(const AssignmentProblem& p, const std::vector<AssignedShot>& a) {
  std::vector<AssignedShot> sorted = a;
  FillCosts(p, &sorted);
  double sum = 0.0;
  for (const AssignedShot& x : sorted) sum += x.shot_cost + x.transition_cost;
  return sum;
}

AssignmentResult SolveIlp(const AssignmentProblem& p, const IlpOptions& options) {
  const core::Stopwatch t0;
  AssignmentResult r;
  if (!p.IsValid(&r.diagnosis)) return r;
  for (std::size_t j = 0; j < p.shots(); ++j) {
    if (p.candidates[j].empty()) {
      r.status = AssignmentStatus::kInfeasible;
      r.diagnosis = DiagnoseInfeasible(p);
      return r;
    }
  }
  const std::vector<Vertex> v = Vertices(p);
  const int nv = static_cast<int>(v.size()), ns = static_cast<int>(p.shots()), nd = p.drones;
  struct Edge {
    int from;  // vertex index, or -1 - drone
    int to;
    double cost;
  };
  std::vector<Edge> edges;
  for (int d = 0; d < nd; ++d) {
    for (int i = 0; i < nv; ++i) edges.push_back({-1 - d, i, v[static_cast<std::size_t>(i)].cost});
  }
  for (int i = 0; i < nv; ++i) {
    const Vertex& a = v[static_cast<std::size_t>(i)];
    for (int k = 0; k < nv; ++k) {
      const Vertex& b = v[static_cast<std::size_t>(k)];
      if (a.shot == b.shot || !Follows(p, a.shot, a.start, b.start)) continue;
      edges.push_back({i, k, b.cost + p.transition(a.shot, a.cand, b.shot, b.cand)});
    }
  }
  // Rows: (6c) per shot, (6d) per vertex, (6e) per drone, symmetry rows.
  const int row_6c = 0, row_6d = ns, row_6e = ns + nv, row_sym = ns + nv + nd;
  const int sym = options.symmetry_rows ? nd - 1 : 0;
  const int rows = row_sym + sym;
  std::vector<CoinBigIndex> starts;
  std::vector<int> lengths, indices;
  std::vector<double> values, obj, collb, colub;
  for (const Edge& e : edges) {
    starts.push_back(static_cast<CoinBigIndex>(indices.size()));
    auto put = [&](int row, double val) {
      indices.push_back(row);
      values.push_back(val);
    };
    put(row_6c + static_cast<int>(v[static_cast<std::size_t>(e.to)].shot), 1.0);
    put(row_6d + e.to, -1.0);
    if (e.from >= 0) {
      put(row_6d + e.from, 1.0);
    } else {
      const int d = -1 - e.from;
      put(row_6e + d, 1.0);
      if (sym > 0 && d >= 1) put(row_sym + d - 1, 1.0);  // used(d) - used(d-1) <= 0
      if (sym > 0 && d + 1 < nd) put(row_sym + d, -1.0);
    }
    lengths.push_back(static_cast<int>(indices.size()) - static_cast<int>(starts.back()));
    obj.push_back(e.cost);
    collb.push_back(0.0);
    colub.push_back(1.0);
  }
  // CoinPackedMatrix wants its indices sorted within a column.
  for (std::size_t c = 0; c < starts.size(); ++c) {
    const auto b = static_cast<std::size_t>(starts[c]), len = static_cast<std::size_t>(lengths[c]);
    std::vector<std::pair<int, double>> col;
    for (std::size_t q = b; q < b + len; ++q) col.emplace_back(indices[q], values[q]);
    std::sort(col.begin(), col.end());
    for (std::size_t q = 0; q < len; ++q) std::tie(indices[b + q], values[b + q]) = col[q];
  }
  std::vector<double> rowlb(static_cast<std::size_t>(rows)), rowub(static_cast<std::size_t>(rows));
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < rows; ++i) {
    const bool eq = i < row_6d;
    const bool e6 = i >= row_6e && i < row_sym;
    rowlb[static_cast<std::size_t>(i)] = eq ? 1.0 : -inf;
    rowub[static_cast<std::size_t>(i)] = eq ? 1.0 : (e6 ? 1.0 : 0.0);
  }
  const CoinPackedMatrix matrix(true, rows, static_cast<int>(edges.size()), static_cast<CoinBigIndex>(indices.size()),
                                values.data(), indices.data(), starts.data(), lengths.data());
  OsiClpSolverInterface solver;
  solver.messageHandler()->setLogLevel(0);
  solver.loadProblem(matrix, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
  for (int c = 0; c < static_cast<int>(edges.size()); ++c) solver.setInteger(c);
  r.variables = static_cast<int>(edges.size());
  r.constraints = rows;
  if (!options.lp_path.empty()) {
    solver.setIntParam(OsiNameDiscipline, 2);
    auto vname = [&](int i) {
      const Vertex& x = v[static_cast<std::size_t>(i)];
      return "s" + std::to_string(x.shot + 1) + "t" + std::to_string(x.cand);
    };
    for (int c = 0; c < static_cast<int>(edges.size()); ++c) {
      const Edge& e = edges[static_cast<std::size_t>(c)];
      solver.setColName(c, "x_" + (e.from < 0 ? "d" + std::to_string(-e.from) : vname(e.from)) + "_" + vname(e.to));
    }
    for (int j = 0; j < ns; ++j) solver.setRowName(row_6c + j, "c6c_shot" + std::to_string(j + 1));
    for (int i = 0; i < nv; ++i) solver.setRowName(row_6d + i, "c6d_" + vname(i));
    for (int d = 0; d < nd; ++d) solver.setRowName(row_6e + d, "c6e_d" + std::to_string(d + 1));
    for (int d = 0; d < sym; ++d) solver.setRowName(row_sym + d, "sym_d" + std::to_string(d + 2));
    solver.writeLp(options.lp_path.c_str(), "", 1e-12, 10, 12);
  }
  solver.initialSolve();
  if (solver.isProvenPrimalInfeasible()) {
    r.status = AssignmentStatus::kInfeasible;
    r.diagnosis = DiagnoseInfeasible(p);
    r.solve_time_s = t0.ElapsedSeconds();
    return r;
  }
  CbcModel model(solver);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  model.solver()->messageHandler()->setLogLevel(0);
  model.setMaximumSeconds(std::max(0.01, options.time_limit_s - t0.ElapsedSeconds()));
  model.branchAndBound();
  r.solve_time_s = t0.ElapsedSeconds();
  const double* x = model.bestSolution();
  if (model.isProvenInfeasible()) {
    r.status = AssignmentStatus::kInfeasible;
    r.diagnosis = DiagnoseInfeasible(p);
    return r;
  }
  r.best_bound = model.getBestPossibleObjValue();
  if (x == nullptr) {
    r.status = AssignmentStatus::kTimeLimitNoSolution;
    return r;
  }
  r.status = model.isProvenOptimal() ? AssignmentStatus::kOptimal : AssignmentStatus::kTimeLimit;
  // Walk each drone's path along the chosen edges.
  std::map<int, int> next;                  // vertex -> chosen successor
  std::vector<std::pair<int, int>> firsts;  // (drone, first vertex)
  for (std::size_t c = 0; c < edges.size(); ++c) {
    if (x[c] < 0.5) continue;
    if (edges[c].from < 0) {
      firsts.emplace_back(-1 - edges[c].from, edges[c].to);
    } else {
      next[edges[c].from] = edges[c].to;
    }
  }
  for (const auto& [d, first] : firsts) {
    for (int i = first, guard = 0; i >= 0 && guard <= nv; ++guard) {
      const Vertex& vx = v[static_cast<std::size_t>(i)];
      AssignedShot s;
      s.drone = d;
      s.shot = vx.shot;
      s.candidate = vx.cand;
      r.assignment.push_back(s);
      const auto it = next.find(i);
      i = it == next.end() ? -1 : it->second;
    }
  }
  FillCosts(p, &r.assignment);
  r.objective = AssignmentCost(p, r.assignment);
  if (r.status == AssignmentStatus::kOptimal) r.best_bound = std::min(r.best_bound, r.objective);
  return r;
}

AssignmentResult SolveExhaustive(const AssignmentProblem& p) {
  const core::Stopwatch t0;
  AssignmentResult r;
  if (!p.IsValid(&r.diagnosis)) return r;
  const std::size_t n = p.shots();
  std::vector<std::size_t> cand(n, 0);
  std::vector<int> drone(n, 0);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    if (p.candidates[j].empty()) {
      r.status = AssignmentStatus::kInfeasible;
      r.diagnosis = DiagnoseInfeasible(p);
      return r;
    }
  }
  std::vector<AssignedShot> a(n);
  while (true) {
    for (std::size_t j = 0; j < n; ++j) a[j] = AssignedShot{drone[j], j, cand[j], 0, 0, 0, 0};
    if (CheckAssignment(p, a, nullptr)) {
      const double c = AssignmentCost(p, a);
      if (c < best) {
        best = c;
        r.assignment = a;
      }
    }
    // Odometer over (candidate, drone) per shot.
    std::size_t j = 0;
    for (; j < n; ++j) {
      if (++drone[j] < p.drones) break;
      drone[j] = 0;
      if (++cand[j] < p.candidates[j].size()) break;
      cand[j] = 0;
    }
    if (j == n) break;
  }
  r.solve_time_s = t0.ElapsedSeconds();
  if (!std::isfinite(best)) {
    r.status = AssignmentStatus::kInfeasible;
    r.diagnosis = DiagnoseInfeasible(p);
    r.assignment.clear();
    return r;
  }
  FillCosts(p, &r.assignment);
  r.status = AssignmentStatus::kOptimal;
  r.objective = r.best_bound = best;
  return r;
}

AssignmentResult SolveGreedy(const AssignmentProblem& p) {
  const core::Stopwatch t0;
  AssignmentResult r;
  if (!p.IsValid(&r.diagnosis)) return r;
  std::vector<std::size_t> order(p.shots());
  std::vector<double> key(p.shots(), std::numeric_limits<double>::infinity());
  for (std::size_t j = 0; j < p.shots(); ++j) {
    order[j] = j;
    double best = std::numeric_limits<double>::infinity();
    for (const Candidate& c : p.candidates[j]) {
      if (c.cost < best) {
        best = c.cost;
        key[j] = c.start_s;
      }
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  std::vector<int> last(static_cast<std::size_t>(p.drones), -1);  // index into r.assignment
  for (std::size_t j : order) {
    double best = std::numeric_limits<double>::infinity();
    int best_d = -1;
    std::size_t best_c = 0;
    for (int d = 0; d < p.drones; ++d) {
      const int li = last[static_cast<std::size_t>(d)];
      for (std::size_t c = 0; c < p.candidates[j].size(); ++c) {
        double cost = p.candidates[j][c].cost;
        if (li >= 0) {
          const AssignedShot& prev = r.assignment[static_cast<std::size_t>(li)];
          if (!Follows(p, prev.shot, p.candidates[prev.shot][prev.candidate].start_s, p.candidates[j][c].start_s))
            continue;
          cost += p.transition(prev.shot, prev.candidate, j, c);
        }
        if (cost < best) {
          best = cost;
          best_d = d;
          best_c = c;
        }
      }
    }
    if (best_d < 0) {
      r.status = AssignmentStatus::kInfeasible;
      r.diagnosis = "greedy: no drone is free for shot " + std::to_string(j + 1) + " after its earlier choices";
      r.assignment.clear();
      r.solve_time_s = t0.ElapsedSeconds();
      return r;
    }
    r.assignment.push_back(AssignedShot{best_d, j, best_c, 0, 0, 0, 0});
    last[static_cast<std::size_t>(best_d)] = static_cast<int>(r.assignment.size()) - 1;
  }
  FillCosts(p, &r.assignment);
  r.status = AssignmentStatus::kOptimal;  // of the greedy rule, not of (3)
  r.objective = r.best_bound = AssignmentCost(p, r.assignment);
  r.solve_time_s = t0.ElapsedSeconds();
  return r;
}

}  // namespace swarmtrack::videography
