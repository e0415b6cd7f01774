#pragma once
/// A progress bar on stderr for long runs: redrawn in place on a terminal, one line per 10% when
/// stderr is a file or pipe (CI logs).

#include <chrono>
#include <string>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::report {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total, bool enabled = true);
  void Update(int done);
  void Finish();

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool tty_;
  int last_decile_ = -1;
  core::Stopwatch stopwatch_;  ///< for the elapsed time and the estimate of what is left
};

}  // namespace swarmtrack::report
