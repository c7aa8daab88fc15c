// The trend of APR's noise over a long run: the rms speed (per c_s) and the rms blip in the band
// about the zone boundaries, averaged over each quarter of the run (by time, or by steps when
// max_steps ends it first), sampled before every step. Gas at rest with a fixed zone should settle:
// a last quarter above the second is noise that grows (an instability the peaks over a short run
// cannot show).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>

#include "verification/metrics/apr_blip.hpp"
#include "verification/problem.hpp"

namespace aprsph::verification {

template <int D>
class NoiseTrend : public StepModule<D> {
 public:
  NoiseTrend(std::function<Vec<D>(double)> centre, std::vector<double> radii, double rho0, double c, double t_end,
             long max_steps)
      : centre_(std::move(centre)), radii_(std::move(radii)), rho0_(rho0), c_(c), t_end_(t_end), max_steps_(max_steps) {}
  const char* name() const override { return "noise_trend"; }
  bool observer() const override { return true; }
  void before_step(Simulation<D>& sim) override {
    if (sim.step_count == 0) return;
    double progress = t_end_ > 0 ? sim.time / t_end_ : 0.0;
    if (max_steps_ > 0) progress = std::max(progress, static_cast<double>(sim.step_count) / max_steps_);
    const int q = std::clamp(static_cast<int>(4.0 * progress), 0, 3);
    const double rho0 = rho0_;
    const BlipStats b = boundary_blip<D>(sim.particles, sim.box, centre_(sim.time), radii_,
                                         [rho0](const Vec<D>&, double) { return rho0; }, sim.time);
    v_sum_[q] += rms_speed(sim.particles) / c_;
    blip_sum_[q] += b.blip_rms;
    count_[q] += 1.0;
  }
  void save_state(std::map<std::string, double>& out) const override {
    for (int q = 0; q < 4; ++q) {
      const std::string k = "noise_trend.q" + std::to_string(q);
      out[k + "_v"] = v_sum_[q];
      out[k + "_blip"] = blip_sum_[q];
      out[k + "_n"] = count_[q];
    }
  }
  void load_state(const std::map<std::string, double>& in) override {
    if (!in.count("noise_trend.q0_n")) return;
    for (int q = 0; q < 4; ++q) {
      const std::string k = "noise_trend.q" + std::to_string(q);
      for (const auto& [suffix, field] :
           {std::pair{"_v", &v_sum_[q]}, std::pair{"_blip", &blip_sum_[q]}, std::pair{"_n", &count_[q]}}) {
        const auto it = in.find(k + suffix);
        if (it == in.end()) throw InputError("the noise trend's state in the snapshot lacks '" + k + suffix + "'");
        *field = it->second;
      }
    }
  }
  // Quarter means, the growth from the second quarter (the split's first ringing is over) to the
  // last, as metrics.
  void add_metrics(Metrics& r) const {
    std::array<double, 4> v{}, b{};
    for (int q = 0; q < 4; ++q) {
      v[q] = count_[q] > 0 ? v_sum_[q] / count_[q] : std::nan("");
      b[q] = count_[q] > 0 ? blip_sum_[q] / count_[q] : std::nan("");
      r["v_noise_q" + std::to_string(q + 1)] = v[q];
      r["blip_rms_q" + std::to_string(q + 1)] = b[q];
    }
    r["v_noise_growth"] = v[3] / v[1];
    r["blip_rms_growth"] = b[3] / b[1];
  }

 private:
  std::function<Vec<D>(double)> centre_;
  std::vector<double> radii_;
  double rho0_, c_, t_end_;
  long max_steps_;
  std::array<double, 4> v_sum_{}, blip_sum_{}, count_{};
};

}  // namespace aprsph::verification
