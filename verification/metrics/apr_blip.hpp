// Refinement-boundary metrics: the density blip in a band of +-2h around each zone boundary
// against the background away from them, velocity noise, and a peak-over-time probe (a
// StepModule that samples the state before every step, so the transient blip at a split is seen).
#pragma once
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <vector>

#include "solver/core/error.hpp"
#include "solver/driver/simulation.hpp"
#include "verification/metrics/blip.hpp"

namespace aprsph::verification {

// Signed distance r - R of x to the nearest of the spherical boundaries `radii` about c (periodic
// separation): negative inside that boundary, infinite without boundaries.
template <int D>
double signed_boundary_distance(const Box<D>& box, const Vec<D>& x, const Vec<D>& c,
                                const std::vector<double>& radii) {
  const double r = box.separation(x, c).norm();
  double s = std::numeric_limits<double>::infinity();
  for (double R : radii)
    if (std::abs(r - R) < std::abs(s)) s = r - R;
  return s;
}

template <int D>
double boundary_distance(const Box<D>& box, const Vec<D>& x, const Vec<D>& c, const std::vector<double>& radii) {
  return std::abs(signed_boundary_distance(box, x, c, radii));
}

// Expected density at a position (the reference the blip is measured against).
template <int D>
using DensityRef = std::function<double(const Vec<D>&, double t)>;

// Blip statistics of delta_i = rho_i / rho_ref(x_i) - 1, the band being |distance| <= band_h h_i.
template <int D>
BlipStats boundary_blip(const ParticleSet<D>& p, const Box<D>& box, const Vec<D>& c, const std::vector<double>& radii,
                        const DensityRef<D>& ref, double t, double band_h = 2.0) {
  const std::size_t n = p.size();
  std::vector<double> delta(n), dist(n), band(n);
  std::vector<char> skip(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ref(p.pos[i], t);
    delta[i] = p.rho[i] / r - 1.0;
    dist[i] = radii.empty() ? std::numeric_limits<double>::infinity() : boundary_distance(box, p.pos[i], c, radii);
    band[i] = band_h * p.h[i];
    skip[i] = p.fixed[i] || !(r > 0.0 && std::isfinite(r));  // a reference may decline a point (NaN)
  }
  return blip_stats(delta, dist, band, skip);
}

// Mean drho/rho just inside and just outside the boundaries (signed distance within band_h h_i of
// the nearest boundary radius): the shell-averaged density dipole, the figure Phantom's APR is
// quoted by (about -2.5% inside and +2 to +3% outside; Nealon & Price 2025), which per-particle
// peaks hide.
struct Dipole {
  double inside = 0.0, outside = 0.0;
};
template <int D>
Dipole boundary_dipole(const ParticleSet<D>& p, const Box<D>& box, const Vec<D>& c, const std::vector<double>& radii,
                       const DensityRef<D>& ref, double t, double band_h = 2.0) {
  double sum_in = 0.0, sum_out = 0.0;
  long n_in = 0, n_out = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i] || radii.empty()) continue;
    const double s = signed_boundary_distance(box, p.pos[i], c, radii);
    if (std::abs(s) > band_h * p.h[i]) continue;
    const double r = ref(p.pos[i], t);
    if (!(r > 0.0 && std::isfinite(r))) continue;
    const double delta = p.rho[i] / r - 1.0;
    if (s < 0.0) sum_in += delta, ++n_in;
    else sum_out += delta, ++n_out;
  }
  return {n_in ? sum_in / n_in : 0.0, n_out ? sum_out / n_out : 0.0};
}

// RMS speed of the non-fixed particles (per particle) over the sound speed.
template <int D>
double rms_speed(const ParticleSet<D>& p) {
  double s = 0.0;
  long k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    s += p.vel[i].squaredNorm();
    ++k;
  }
  return k ? std::sqrt(s / k) : 0.0;
}

// Mean drho/rho in shells of width w about c (shell k holds distances [k w, (k+1) w), periodic
// separation), the largest |mean| over every shell holding a particle, and that shell's inner
// radius. Per-particle peaks hide a systematic offset (a dipole at a boundary, a zone's interior
// off rho0) within particle noise; a shell mean shows it.
struct ShellMean {
  double peak = 0.0, radius = 0.0;
};
template <int D>
ShellMean shell_mean_peak(const ParticleSet<D>& p, const Box<D>& box, const Vec<D>& c, double w,
                          const DensityRef<D>& ref, double t) {
  std::vector<double> index, delta;  // shell index and drho/rho of each counted particle
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const double r = ref(p.pos[i], t);
    if (!(r > 0.0 && std::isfinite(r))) continue;
    index.push_back(std::floor(box.separation(p.pos[i], c).norm() / w));
    delta.push_back(p.rho[i] / r - 1.0);
    top = std::max(top, index.back());
  }
  ShellMean s;
  auto consider = [&](double k, double sum, long count) {
    const double mean = std::abs(sum / static_cast<double>(count));
    if (mean > s.peak) s.peak = mean, s.radius = k * w;
  };
  if (top <= 4.0 * static_cast<double>(index.size()) + 64.0) {  // dense shells: an array
    std::vector<double> sum(static_cast<std::size_t>(top) + 1, 0.0);
    std::vector<long> count(sum.size(), 0);
    for (std::size_t a = 0; a < index.size(); ++a) {
      const auto k = static_cast<std::size_t>(index[a]);
      sum[k] += delta[a];
      ++count[k];
    }
    for (std::size_t k = 0; k < sum.size(); ++k)
      if (count[k] > 0) consider(static_cast<double>(k), sum[k], count[k]);
  } else {  // a width far below the distances (a scene put into other units): sparse, a map
    std::map<double, std::pair<double, long>> shells;
    for (std::size_t a = 0; a < index.size(); ++a) shells[index[a]].first += delta[a], ++shells[index[a]].second;
    for (const auto& [k, shell] : shells) consider(k, shell.first, shell.second);
  }
  return s;
}

// Samples the blip before every step (add it before the Apr module, so it sees densities that
// belong to the positions) and keeps the peaks. `centre(t)` and `radii` describe the zone; with
// `shell_width` > 0 it also keeps the largest shell mean (shell_mean_peak) over the run.
template <int D>
class BlipProbe : public StepModule<D> {
 public:
  BlipProbe(std::function<Vec<D>(double)> centre, std::vector<double> radii, DensityRef<D> ref,
            std::function<Vec<D>(const Vec<D>&, double)> v_ref = {}, double shell_width = 0.0)
      : centre_(std::move(centre)),
        radii_(std::move(radii)),
        ref_(std::move(ref)),
        v_ref_(std::move(v_ref)),
        shell_width_(shell_width) {}
  const char* name() const override { return "blip_probe"; }
  bool observer() const override { return true; }
  void before_step(Simulation<D>& sim) override {
    if (sim.step_count == 0) return;  // the initial densities predate any split
    sample(sim);
  }
  void sample(const Simulation<D>& sim) {
    const BlipStats b = boundary_blip(sim.particles, sim.box, centre_(sim.time), radii_, ref_, sim.time);
    peak.blip_max = std::max(peak.blip_max, b.blip_max);
    peak.blip_rms = std::max(peak.blip_rms, b.blip_rms);
    peak.background_max = std::max(peak.background_max, b.background_max);
    peak.background_rms = std::max(peak.background_rms, b.background_rms);
    double s = 0.0;
    long k = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i) {
      if (sim.particles.fixed[i]) continue;
      Vec<D> dv = sim.particles.vel[i];
      if (v_ref_) dv -= v_ref_(sim.particles.pos[i], sim.time);
      s += dv.squaredNorm();
      ++k;
    }
    v_rms_peak = std::max(v_rms_peak, k ? std::sqrt(s / k) : 0.0);
    if (shell_width_ > 0.0) {
      const ShellMean m = shell_mean_peak(sim.particles, sim.box, centre_(sim.time), shell_width_, ref_, sim.time);
      if (m.peak > shell.peak) shell = m, shell_time = sim.time;
    }
    ++samples;
  }
  // The peaks so far, so a restarted run reports the peaks over the whole run.
  void save_state(std::map<std::string, double>& out) const override {
    out["blip_probe.blip_max"] = peak.blip_max;
    out["blip_probe.blip_rms"] = peak.blip_rms;
    out["blip_probe.background_max"] = peak.background_max;
    out["blip_probe.background_rms"] = peak.background_rms;
    out["blip_probe.v_rms_peak"] = v_rms_peak;
    out["blip_probe.samples"] = static_cast<double>(samples);
    out["blip_probe.shell_mean_peak"] = shell.peak;
    out["blip_probe.shell_mean_radius"] = shell.radius;
    out["blip_probe.shell_mean_time"] = shell_time;
  }
  void load_state(const std::map<std::string, double>& in) override {
    if (!in.count("blip_probe.samples")) return;  // none saved: a fresh probe
    const auto get = [&](const std::string& k) {
      const auto it = in.find("blip_probe." + k);
      if (it == in.end()) throw InputError("the blip probe's state in the snapshot lacks 'blip_probe." + k + "'");
      return it->second;
    };
    peak.blip_max = get("blip_max");
    peak.blip_rms = get("blip_rms");
    peak.background_max = get("background_max");
    peak.background_rms = get("background_rms");
    v_rms_peak = get("v_rms_peak");
    samples = static_cast<long>(get("samples"));
    shell.peak = get("shell_mean_peak");
    shell.radius = get("shell_mean_radius");
    shell_time = get("shell_mean_time");
  }
  BlipStats peak;
  double v_rms_peak = 0.0;
  long samples = 0;
  ShellMean shell;  // the largest shell mean so far, and when it was seen
  double shell_time = 0.0;

 private:
  std::function<Vec<D>(double)> centre_;
  std::vector<double> radii_;
  DensityRef<D> ref_;
  std::function<Vec<D>(const Vec<D>&, double)> v_ref_;
  double shell_width_ = 0.0;
};

}  // namespace aprsph::verification
