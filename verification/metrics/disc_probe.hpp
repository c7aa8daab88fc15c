// A disc's health over a whole run, sampled before every step (a StepModule, so the worst moment is
// seen, not only the last snapshot): Sigma(R) in annuli against the initial profile (the worst
// interior annulus, and the L1 over every annulus of the disc), the mass-weighted rms of v_R / v_K,
// the total angular momentum, and the survival time (the first time an interior annulus departs
// from its initial Sigma by more than a stated level). It also keeps the angular momentum of the
// gas that started inside given radii, whose loss measures the viscous torque there.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "solver/core/error.hpp"
#include "solver/driver/conserved.hpp"
#include "solver/driver/simulation.hpp"
#include "solver/physics/accretion.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/metrics/disc_profile.hpp"  // tent_profile

namespace aprsph::verification {

struct DiscProbeSpec {
  std::vector<double> nodes;            // profile nodes over the whole disc (ascending; tent_profile)
  double interior_lo = 0.0, interior_hi = 0.0;  // nodes whose tents lie inside form the interior
  double survival_level = 0.05;         // |Sigma / Sigma_0 - 1| in an interior annulus
  std::vector<double> torque_radii;     // radii of the Lagrangian sets for the viscous torque
  // 3D: the expected scale height at R; the probe then keeps the worst interior node's |H_rms / H - 1|.
  std::function<double(double)> scale_height;
  // The expected circular speed at (R, z); the probe then keeps the worst interior node's mass-
  // weighted mean (v_phi - v_ref) / v_K.
  std::function<double(double, double)> circular_speed;
  // The expected Sigma(R) (0 outside the disc): the nodes are compared with its tent means
  // instead of the initial profile.
  std::function<double(double)> surface_density;
};

// z angular momentum of one gas particle about c.
template <int D>
double particle_lz(const ParticleSet<D>& p, std::size_t i, const Vec<D>& c) {
  const Vec<D> d = p.pos[i] - c;
  return p.mass[i] * (d[0] * p.vel[i][1] - d[1] * p.vel[i][0]);
}

template <int D>
class DiscProbe : public StepModule<D> {
 public:
  explicit DiscProbe(DiscProbeSpec s) : spec_(std::move(s)) {
    if (spec_.nodes.size() < 3) throw InputError("disc probe: need at least three profile nodes");
    const std::size_t nb = spec_.nodes.size();
    sigma0_.assign(nb, 0.0);
    cut_.assign(spec_.torque_radii.size(), 0.0);
    lset0_.assign(spec_.torque_radii.size(), 0.0);
    count0_.assign(spec_.torque_radii.size(), 0.0);
    lacc_.assign(spec_.torque_radii.size(), 0.0);
    nacc_.assign(spec_.torque_radii.size(), 0.0);
  }
  const char* name() const override { return "disc_probe"; }
  bool observer() const override { return true; }
  void before_step(Simulation<D>& sim) override { sample(sim); }

  // The point masses' centre of mass (the origin without point masses): the disc's centre.
  static Vec<D> centre(const Simulation<D>& sim) {
    return sim.point_masses.empty() ? Vec<D>::Zero() : sim.point_masses.centre_of_mass();
  }

  void sample(const Simulation<D>& sim) {
    const auto& p = sim.particles;
    const Vec<D> c = centre(sim);
    const double gm = sim.point_masses.empty() ? 0.0 : sim.point_masses.total_mass();
    const auto& vref = spec_.circular_speed;
    // (v_phi - v_ref(R, z)) / v_K per particle, averaged on the nodes.
    const TentProfile prof = tent_profile(p, spec_.nodes, c, [&](std::size_t i, double R, double z) {
      if (!vref || gm <= 0.0) return 0.0;
      const Vec<D> d = p.pos[i] - c;
      return ((d[0] * p.vel[i][1] - d[1] * p.vel[i][0]) / R - vref(R, z)) / std::sqrt(gm / R);
    });
    // (z / H(R))^2 per particle: its root mean on a node is H_rms / H whatever the tent's weights.
    const auto& href = spec_.scale_height;
    const TentProfile zeta = href ? tent_profile(p, spec_.nodes, c, [&](std::size_t, double R, double z) {
      const double h = href(R);
      return z * z / (h * h);
    }) : TentProfile{};
    const double lz = total_lz(sim);
    if (samples == 0) initialise(sim, prof, lz);
    else count_accreted(sim, c);
    double worst = 0.0, l1 = 0.0, total = 0.0, h_worst = 0.0, v_worst = 0.0;
    for (std::size_t b = 0; b < prof.sigma.size(); ++b) {
      const double area = tent_area(spec_.nodes, b);
      l1 += std::abs(prof.sigma[b] - sigma0_[b]) * area;
      total += sigma0_[b] * area;
      if (!interior(b) || !(sigma0_[b] > 0.0)) continue;
      worst = std::max(worst, std::abs(prof.sigma[b] / sigma0_[b] - 1.0));
      if (spec_.scale_height && zeta.weight[b] > 0.0) h_worst = std::max(h_worst, std::abs(std::sqrt(zeta.mean[b]) - 1.0));
      v_worst = std::max(v_worst, std::abs(prof.mean[b]));
    }
    h_dev = h_worst;
    h_dev_max = std::max(h_dev_max, h_worst);
    vphi_dev = v_worst;
    vphi_dev_max = std::max(vphi_dev_max, v_worst);
    sigma_dev = worst;
    sigma_dev_max = std::max(sigma_dev_max, worst);
    sigma_l1_max = std::max(sigma_l1_max, total > 0.0 ? l1 / total : 0.0);
    if (worst > spec_.survival_level && survival_time < 0.0) survival_time = sim.time;
    vr_rms_max = std::max(vr_rms_max, vr_rms(sim));
    if (lz0 != 0.0) lz_drift_max = std::max(lz_drift_max, std::abs(lz - lz0) / std::abs(lz0));
    ++samples;
  }

  // The angular momentum now of the gas that started inside torque_radii[k] (ids below the cut;
  // the disc set-up places particles in order of R, checked when the cut is taken).
  double set_lz(const Simulation<D>& sim, std::size_t k) const {
    const auto& p = sim.particles;
    const Vec<D> c = centre(sim);
    double s = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (static_cast<double>(p.id[i]) < cut_[k]) s += particle_lz(p, i, c);
    return s;
  }
  double set_lz0(std::size_t k) const { return lset0_[k]; }
  // The members of set k a point mass accreted since the start, and the angular momentum they
  // took with them (about the centre, as they were when accreted).
  double set_accreted_lz(std::size_t k) const { return lacc_[k]; }
  long set_accreted_count(std::size_t k) const { return static_cast<long>(nacc_[k]); }
  // How many of the gas that started inside torque_radii[k] are there now, and were at the start.
  long set_count(const Simulation<D>& sim, std::size_t k) const {
    long n = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (static_cast<double>(sim.particles.id[i]) < cut_[k]) ++n;
    return n;
  }
  long set_count0(std::size_t k) const { return static_cast<long>(count0_[k]); }
  bool sets_ordered() const { return ordered_; }

  static double total_lz(const Simulation<D>& sim) {
    const Conserved t = conserved_totals(sim.particles, sim.point_masses, sim.gravity);
    return t.angular_momentum[2];
  }
  // Mass-weighted rms of v_R / v_K about the centre, v_K of the point masses' total mass.
  static double vr_rms(const Simulation<D>& sim) {
    const auto& p = sim.particles;
    const Vec<D> c = centre(sim);
    const double gm = sim.point_masses.empty() ? 0.0 : sim.point_masses.total_mass();
    double s = 0.0, m = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec<D> d = p.pos[i] - c;
      const double R = std::hypot(d[0], d[1]);
      if (!(R > 0.0) || gm <= 0.0) continue;
      const double vr = (d[0] * p.vel[i][0] + d[1] * p.vel[i][1]) / R;
      s += p.mass[i] * vr * vr * R / gm;  // (v_R / v_K)^2, v_K^2 = G M / R
      m += p.mass[i];
    }
    return m > 0.0 ? std::sqrt(s / m) : 0.0;
  }

  void save_state(std::map<std::string, double>& out) const override {
    out["disc_probe.samples"] = static_cast<double>(samples);
    out["disc_probe.lz0"] = lz0;
    out["disc_probe.sigma_dev"] = sigma_dev;
    out["disc_probe.sigma_dev_max"] = sigma_dev_max;
    out["disc_probe.sigma_l1_max"] = sigma_l1_max;
    out["disc_probe.survival_time"] = survival_time;
    out["disc_probe.vr_rms_max"] = vr_rms_max;
    out["disc_probe.lz_drift_max"] = lz_drift_max;
    out["disc_probe.h_dev"] = h_dev;
    out["disc_probe.h_dev_max"] = h_dev_max;
    out["disc_probe.vphi_dev"] = vphi_dev;
    out["disc_probe.vphi_dev_max"] = vphi_dev_max;
    out["disc_probe.ordered"] = ordered_ ? 1.0 : 0.0;
    for (std::size_t b = 0; b < sigma0_.size(); ++b) out["disc_probe.sigma0." + std::to_string(b)] = sigma0_[b];
    for (std::size_t k = 0; k < cut_.size(); ++k) {
      out["disc_probe.cut." + std::to_string(k)] = cut_[k];
      out["disc_probe.lset0." + std::to_string(k)] = lset0_[k];
      out["disc_probe.count0." + std::to_string(k)] = count0_[k];
      out["disc_probe.lacc." + std::to_string(k)] = lacc_[k];
      out["disc_probe.nacc." + std::to_string(k)] = nacc_[k];
    }
  }
  void load_state(const std::map<std::string, double>& in) override {
    if (!in.count("disc_probe.samples")) return;  // none saved: a fresh probe
    const auto get = [&](const std::string& k) {
      const auto it = in.find("disc_probe." + k);
      if (it == in.end()) throw InputError("the disc probe's state in the snapshot lacks 'disc_probe." + k + "'");
      return it->second;
    };
    samples = static_cast<long>(get("samples"));
    lz0 = get("lz0");
    sigma_dev = get("sigma_dev");
    sigma_dev_max = get("sigma_dev_max");
    sigma_l1_max = get("sigma_l1_max");
    survival_time = get("survival_time");
    vr_rms_max = get("vr_rms_max");
    lz_drift_max = get("lz_drift_max");
    h_dev = get("h_dev");
    h_dev_max = get("h_dev_max");
    vphi_dev = get("vphi_dev");
    vphi_dev_max = get("vphi_dev_max");
    ordered_ = get("ordered") != 0.0;
    for (std::size_t b = 0; b < sigma0_.size(); ++b) sigma0_[b] = get("sigma0." + std::to_string(b));
    for (std::size_t k = 0; k < cut_.size(); ++k) {
      cut_[k] = get("cut." + std::to_string(k));
      lset0_[k] = get("lset0." + std::to_string(k));
      count0_[k] = get("count0." + std::to_string(k));
      lacc_[k] = get("lacc." + std::to_string(k));
      nacc_[k] = get("nacc." + std::to_string(k));
    }
  }

  long samples = 0;
  double lz0 = 0.0;
  double sigma_dev = 0.0, sigma_dev_max = 0.0, sigma_l1_max = 0.0;
  double survival_time = -1.0;  // negative: the interior never left the survival level
  double vr_rms_max = 0.0, lz_drift_max = 0.0;
  double h_dev = 0.0, h_dev_max = 0.0;        // with a scale-height reference only
  double vphi_dev = 0.0, vphi_dev_max = 0.0;  // with a circular-speed reference only

 private:
  bool interior(std::size_t b) const {
    const auto& n = spec_.nodes;
    return b > 0 && b + 1 < n.size() && n[b - 1] >= spec_.interior_lo && n[b + 1] <= spec_.interior_hi;
  }
  // The initial profile, total L, and per torque radius the id cut below which the gas started
  // inside it: ordered_ records whether the ids inside R are exactly those below the cut.
  void initialise(const Simulation<D>& sim, const TentProfile& prof, double lz) {
    sigma0_ = prof.sigma;
    if (spec_.surface_density)
      for (std::size_t b = 0; b < sigma0_.size(); ++b) sigma0_[b] = tent_mean(b);
    lz0 = lz;
    const auto& p = sim.particles;
    const Vec<D> c = centre(sim);
    ordered_ = true;
    for (std::size_t k = 0; k < cut_.size(); ++k) {
      double max_id = -1.0;
      long inside = 0, below = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec<D> d = p.pos[i] - c;
        if (std::hypot(d[0], d[1]) < spec_.torque_radii[k]) {
          max_id = std::max(max_id, static_cast<double>(p.id[i]));
          ++inside;
        }
      }
      cut_[k] = max_id + 1.0;
      double l = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (static_cast<double>(p.id[i]) < cut_[k]) l += particle_lz(p, i, c), ++below;
      lset0_[k] = l;
      count0_[k] = static_cast<double>(below);
      ordered_ = ordered_ && below == inside;
    }
  }

  // The tent-weighted mean of the expected Sigma at node b: int 2 pi R Sigma T_b dR / int 2 pi R
  // T_b dR (Simpson, 256 panels on each side).
  double tent_mean(std::size_t b) const {
    const auto& n = spec_.nodes;
    auto side = [&](double lo, double hi, bool rising) {
      const int k = 256;
      const double dr = (hi - lo) / k;
      double sum = 0.0;
      for (int j = 0; j <= k; ++j) {
        const double r = lo + j * dr, t = rising ? (r - lo) / (hi - lo) : (hi - r) / (hi - lo);
        sum += ((j == 0 || j == k) ? 1.0 : (j % 2 ? 4.0 : 2.0)) * r * t * spec_.surface_density(r);
      }
      return 2.0 * M_PI * sum * dr / 3.0;
    };
    double m = 0.0;
    if (b > 0) m += side(n[b - 1], n[b], true);
    if (b + 1 < n.size()) m += side(n[b], n[b + 1], false);
    return m / tent_area(n, b);
  }

  // The gas the accretion module took this step (it runs before the probe), by set.
  void count_accreted(const Simulation<D>& sim, const Vec<D>& c) {
    const auto* acc = find_module<Accretion>(sim);
    if (!acc) return;
    for (const AccretedGas& g : acc->accreted_this_step()) {
      const double l = g.mass * ((g.pos[0] - c[0]) * g.vel[1] - (g.pos[1] - c[1]) * g.vel[0]);
      for (std::size_t k = 0; k < cut_.size(); ++k)
        if (static_cast<double>(g.id) < cut_[k]) lacc_[k] += l, nacc_[k] += 1.0;
    }
  }

  DiscProbeSpec spec_;
  std::vector<double> sigma0_, cut_, lset0_, count0_, lacc_, nacc_;
  bool ordered_ = false;
};

}  // namespace aprsph::verification
