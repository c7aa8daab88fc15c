// Progress reporting: a bar with ETA on a terminal, plain periodic lines otherwise.
#pragma once
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace aprsph::verification {

class Progress {
 public:
  // With max_steps > 0 the run also ends after that many steps counted from steps0: the fraction
  // done is the larger of time's and steps'.
  Progress(bool enabled, std::string label, double t0, double t1, long steps0 = 0, long max_steps = 0)
      : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0), label_(std::move(label)), t0_(t0), t1_(t1),
        steps0_(steps0), max_steps_(max_steps), start_(std::chrono::steady_clock::now()), last_(start_) {}

  void update(double t, long steps) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (tty_ ? 0.2 : 30.0)) return;
    last_ = now;
    print(t, steps, false);
  }
  void finish(double t, long steps) {
    if (enabled_ && tty_) print(t, steps, true);
  }

 private:
  bool enabled_, tty_;
  std::string label_;
  double t0_, t1_;
  long steps0_, max_steps_;
  std::chrono::steady_clock::time_point start_, last_;

  void print(double t, long steps, bool final) {
    double frac = t1_ > t0_ ? std::min(1.0, (t - t0_) / (t1_ - t0_)) : 1.0;
    if (max_steps_ > 0) frac = std::max(frac, std::min(1.0, static_cast<double>(steps - steps0_) / max_steps_));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0.0;
    if (tty_) {
      const int width = 30, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r%-28s [%s%s] %5.1f%% t=%.4g steps=%ld ETA %.0fs%s", label_.c_str(),
                   std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), 100 * frac, t,
                   steps, eta, final ? "\n" : "");
    } else {
      std::fprintf(stderr, "%s: %.1f%% t=%.6g steps=%ld elapsed %.0fs ETA %.0fs\n", label_.c_str(), 100 * frac, t,
                   steps, elapsed, eta);
    }
    std::fflush(stderr);
  }
};

}  // namespace aprsph::verification
