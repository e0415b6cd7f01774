#include "swarmtrack/report/plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace swarmtrack::report {
namespace fs = std::filesystem;

bool GnuplotAvailable() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (!dir.empty() && fs::exists(fs::path(dir) / "gnuplot")) return true;
  }
  return false;
}

core::Status RunGnuplot(const std::string& script) {
  const fs::path p = fs::absolute(script);
  std::string arg = p.string();
  char* argv[] = {const_cast<char*>("gnuplot"), arg.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  // The scripts name their data files relative to their own folder.
  const std::string folder = p.parent_path().string();
  posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return MakeError(ErrorCode::kNoGnuplot, "cannot start gnuplot (apt-get install gnuplot-nox)");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return MakeError(ErrorCode::kGnuplotFailed, "gnuplot failed on " + arg);
  return core::Status::Ok();
}

namespace {

std::string Num(double v) {
  if (!std::isfinite(v)) return "NaN";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

const char* kTerminal = "set terminal pngcairo size 1000,700 enhanced font 'sans,11'\n";

}  // namespace

core::Status WriteRunPlots(const std::string& dir, const scenario::Scenario& s, const sim::Trace& trace,
                           const sim::ErrorSeries& errors, std::vector<std::string>* pngs) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return MakeError(ErrorCode::kCannotWrite, "cannot create " + dir + ": " + ec.message());
  const fs::path d(dir);
  const std::size_t n_vehicles = trace.vehicle_position.empty() ? 0 : trace.vehicle_position.front().size();
  {
    std::ofstream f(d / "trajectories.dat");
    // One block per vehicle (gnuplot 'index'), then the target.
    for (std::size_t v = 0; v < n_vehicles; ++v) {
      f << "# vehicle " << v << "\n";
      for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
        f << Num(trace.vehicle_position[k][v].x()) << " " << Num(trace.vehicle_position[k][v].y()) << "\n";
      }
      f << "\n\n";
    }
    f << "# target\n";
    for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
      f << Num(trace.target[k].x()) << " " << Num(trace.target[k].y()) << "\n";
    }
  }
  {
    std::ofstream f(d / "estimate.dat");
    f << "# t target_x target_y est0_x est0_y team_error max_circle_distance\n";
    for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
      const Vec2 e = n_vehicles > 0 ? trace.estimate[k][0] : Vec2::Constant(kNaN);
      f << Num(trace.time_s[k]) << " " << Num(trace.target[k].x()) << " " << Num(trace.target[k].y()) << " "
        << Num(e.x()) << " " << Num(e.y()) << " " << Num(errors.team_error_m[k]) << " "
        << Num(errors.max_circle_distance_m[k]) << "\n";
    }
  }
  {
    std::ofstream f(d / "circle_distance.dat");
    for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
      f << Num(trace.time_s[k]);
      for (std::size_t v = 0; v < n_vehicles; ++v) {
        f << " " << Num(std::abs((trace.vehicle_position[k][v] - trace.target[k]).norm() - s.orbit.radius_m));
      }
      f << "\n";
    }
  }
  {
    std::ofstream g(d / "trajectories.gp");
    g << kTerminal << "set output 'trajectories.png'\nset size ratio -1\nset grid\n"
      << "set title '" << s.name << ": trajectories (vehicles, target in black)'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
      << "plot for [i=0:" << (n_vehicles == 0 ? 0 : n_vehicles - 1) << "] 'trajectories.dat' index i with lines title sprintf('UAV %d', i+1), \\\n"
      << "     'trajectories.dat' index " << n_vehicles << " with linespoints lw 3 pt 7 ps 1.5 pi 200 lc rgb 'black' title 'target'\n";
  }
  {
    std::ofstream g(d / "estimate.gp");
    g << kTerminal << "set output 'estimate.png'\nset multiplot layout 2,1 title '" << s.name
      << ": target and UAV 1 estimate'\nset grid\nset ylabel 'x [m]'\n"
      << "plot 'estimate.dat' using 1:2 with lines lw 2 title 'target x', '' using 1:4 with lines title 'estimate x'\n"
      << "set ylabel 'y [m]'\nset xlabel 't [s]'\n"
      << "plot 'estimate.dat' using 1:3 with lines lw 2 title 'target y', '' using 1:5 with lines title 'estimate y'\n"
      << "unset multiplot\n";
  }
  {
    std::ofstream g(d / "error.gp");
    g << kTerminal << "set output 'error.png'\nset grid\nset logscale y\nset xlabel 't [s]'\nset ylabel 'error [m]'\n"
      << "set title '" << s.name << ": team tracking error (RMS over UAVs of |p_hat_i - p|)'\n"
      << "plot 'estimate.dat' using 1:6 with lines lw 2 title 'team error'\n";
  }
  {
    std::ofstream g(d / "circle_distance.gp");
    g << kTerminal << "set output 'circle_distance.png'\nset grid\nset xlabel 't [s]'\nset ylabel 'distance [m]'\n"
      << "set title '" << s.name << ": distance of each UAV from the circle centred on the target'\n"
      << "plot for [i=2:" << (n_vehicles + 1) << "] 'circle_distance.dat' using 1:i with lines title sprintf('UAV %d', i-1)\n";
  }
  for (const char* name : {"trajectories", "estimate", "error", "circle_distance"}) {
    if (core::Status drawn = RunGnuplot((d / (std::string(name) + ".gp")).string()); !drawn.ok()) return drawn;
    if (pngs != nullptr) pngs->push_back((d / (std::string(name) + ".png")).string());
  }
  return core::Status::Ok();
}

}  // namespace swarmtrack::report
