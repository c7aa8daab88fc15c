// A run's twin for the invariance problems: the same scene unboosted and in unit scale, stepped on
// its own timesteps and compared with the run in the co-moving frame (x - V t, v - V) and in the
// twin's units, particle by particle, at the same dimensionless time: at the start of every step
// (every block with individual timesteps) and at each measurement. galilean_invariance boosts the
// run by V, scale_invariance puts it in other units.
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "verification/setup/rest_twin.hpp"

namespace aprsph::verification {

// Units of a run against its twin's: length L, time T, mass M (velocity L/T, energy per mass
// (L/T)^2, density M/L^d). All 1 for galilean_invariance.
struct Units {
  double length = 1.0, time = 1.0, mass = 1.0;
  double velocity() const { return length / time; }
};

// Largest differences seen, each dimensionless: positions in the twin particle's h, velocities in
// the reference sound speed, density and internal energy relative, alpha absolute.
struct FrameDiff {
  double dx = 0.0, dv = 0.0, drho = 0.0, du = 0.0, dalpha = 0.0;
  long unmatched = 0;  // particles without a twin within h/2 (or of another level), plus the count difference
  long comparisons = 0;
  double max() const { return std::max({dx, dv, drho, du, dalpha}); }
  void keep_max(const FrameDiff& o) {
    dx = std::max(dx, o.dx), dv = std::max(dv, o.dv), drho = std::max(drho, o.drho);
    du = std::max(du, o.du), dalpha = std::max(dalpha, o.dalpha);
    unmatched = std::max(unmatched, o.unmatched);
    comparisons += o.comparisons;
  }
};

// The metrics of a twin comparison, prefix_dx_max ... prefix_diff_max, prefix_unmatched and
// prefix_comparisons (galilean_invariance: "frame", scale_invariance: "scale").
inline void add_diff_metrics(std::map<std::string, double>& m, const std::string& prefix, const FrameDiff& d) {
  m[prefix + "_dx_max"] = d.dx;
  m[prefix + "_dv_max"] = d.dv;
  m[prefix + "_drho_max"] = d.drho;
  m[prefix + "_du_max"] = d.du;
  m[prefix + "_dalpha_max"] = d.dalpha;
  m[prefix + "_diff_max"] = d.max();
  m[prefix + "_unmatched"] = static_cast<double>(d.unmatched);
  m[prefix + "_comparisons"] = static_cast<double>(d.comparisons);
}

template <int D>
class FrameTwin : public StepModule<D> {
 public:
  FrameTwin(std::unique_ptr<Simulation<D>> rest, const Vec<D>& velocity, double c_ref, const Units& units = {})
      : rest_(std::move(rest), false), velocity_(velocity), c_ref_(c_ref), units_(units) {}
  const char* name() const override { return "frame_twin"; }
  // The twin is a whole simulation, not in the snapshot: a resumed run could not continue it.
  bool restartable() const override { return false; }

  // Added before the scene's own modules, so both runs are compared before APR acts at this time.
  void before_step(Simulation<D>& sim) override {
    if (sim.integrator.individual_timesteps && sim.synchronised_particles().size() != sim.particles.size()) return;
    compare(sim);
  }

  // The twin advanced to the run's time and the differences now (also kept in peak()). Const for
  // the measurement; the twin and the peak are the run's companion state.
  FrameDiff compare(const Simulation<D>& sim) const {
    const Simulation<D>& rest = rest_.at(sim.time / units_.time);
    // The comparison's own wrap is the correct one, whatever defect the runs carry.
    Box<D> box = rest.box;
    box.defect_wrap_x_length = false;
    std::vector<Vec<D>> xr = rest.particles.pos;
    for (auto& x : xr) box.wrap(x);
    NeighbourTree<D> tree;
    tree.build(xr, rest.particles.h, box);
    const auto& p = sim.particles;
    const auto& r = rest.particles;
    FrameDiff now;
    now.comparisons = 1;
    now.unmatched = std::labs(static_cast<long>(p.size()) - static_cast<long>(r.size()));
    std::vector<Neighbour<D>> nb;
    const double L = units_.length, v_unit = units_.velocity(), rho_unit = units_.mass / std::pow(L, D);
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec<D> x = (p.pos[i] - velocity_ * sim.time) / L;
      box.wrap(x);
      tree.gather(x, 0.5 * p.h[i] / L, nb);
      int j = -1;
      double best = INFINITY;
      for (const auto& n : nb) {
        const int k = n.j;  // an index into the twin's particles (the tree is over xr, not reordered)
        const bool same_level = !p.apr_enabled() || !r.apr_enabled() || p.level[i] == r.level[k];
        if (same_level && n.r2 < best) best = n.r2, j = k;
      }
      if (j < 0) {
        ++now.unmatched;
        continue;
      }
      now.dx = std::max(now.dx, std::sqrt(best) / r.h[j]);
      now.dv = std::max(now.dv, ((p.vel[i] - velocity_) / v_unit - r.vel[j]).norm() / c_ref_);
      now.drho = std::max(now.drho, std::abs(p.rho[i] / rho_unit / r.rho[j] - 1.0));
      if (r.u[j] > 0.0) now.du = std::max(now.du, std::abs(p.u[i] / (v_unit * v_unit) / r.u[j] - 1.0));
      now.dalpha = std::max(now.dalpha, std::abs(p.alpha[i] - r.alpha[j]));
    }
    peak_.keep_max(now);
    return now;
  }

  const FrameDiff& peak() const { return peak_; }
  const Vec<D>& velocity() const { return velocity_; }
  const Units& units() const { return units_; }
  // The rest-frame twin advanced to time t.
  const Simulation<D>& rest_at(double t) const { return rest_.at(t); }

 private:
  RestTwin<D> rest_;
  Vec<D> velocity_;
  double c_ref_;
  Units units_;
  mutable FrameDiff peak_;
};

}  // namespace aprsph::verification
