#include "swarmtrack/report/progress.h"

#include <unistd.h>

#include <cstdio>

namespace swarmtrack::report {

ProgressBar::ProgressBar(std::string label, int total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled && total > 0),
      tty_(isatty(STDERR_FILENO) != 0),
      stopwatch_() {}

void ProgressBar::Update(int done) {
  if (!enabled_) return;
  const double frac = static_cast<double>(done) / total_;
  const double elapsed = stopwatch_.ElapsedSeconds();
  const double eta = done > 0 ? elapsed * (total_ - done) / done : 0.0;
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  %.1fs elapsed, ~%.1fs left ", label_.c_str(), filled,
                 "##############################", kWidth - filled, "", done, total_, elapsed, eta);
    std::fflush(stderr);
    return;
  }
  const int decile = static_cast<int>(frac * 10.0);
  if (decile != last_decile_) {
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d/%d (%.0f%%), %.1fs elapsed\n", label_.c_str(), done, total_, 100.0 * frac, elapsed);
  }
}

void ProgressBar::Finish() {
  if (enabled_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace swarmtrack::report
