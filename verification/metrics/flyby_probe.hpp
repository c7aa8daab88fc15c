// Where a flyby leaves the gas, and the two stars' closest approach. Each gas particle is bound to
// the star of lower two-body specific energy e_k = |v - v_k|^2 / 2 + phi_k(|x - x_k|) (the star's
// own softened potential) when that energy is negative, else unbound: "captured" is bound to the
// perturber and more bound to it than to the primary: the bound-state test by which flyby studies
// count transferred and lost mass (e.g. Pfalzner et al. 2005, A&A; Jilkova et al. 2016, MNRAS),
// thermal energy left out.
// The disc's truncation radius is the radius about the primary enclosing a given fraction of the
// gas bound to it on near-circular orbits (two-body eccentricity below 0.3), each particle at its
// circularisation radius |h|^2 / M1 (h = (x - x1) x (v - v1)): right after the passage the
// primary's gas includes the bound tidal tail on wide eccentric orbits, which would otherwise set
// the figure (measured at the smoke scene's end: 90% of all the bound gas inside 1.61 at its
// circularisation radius, 3.18 at its distance, but 0.66 for the near-circular half of it).
// FlybyProbe (a StepModule) follows the separation at every step, refining the smallest with the
// parabola through it and its two neighbours, and writes flyby_mass.csv (time, separation, the
// gas's classes and each star's accreted mass over the disc mass) every `sample_dt`.
#pragma once
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "solver/driver/simulation.hpp"
#include "solver/physics/point_mass_gravity.hpp"

namespace aprsph::verification {

// A D-vector in three dimensions (zeros beyond D), for the angular momentum.
template <int D>
Eigen::Vector3d lift3(const Vec<D>& v) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int a = 0; a < D; ++a) w[a] = v[a];
  return w;
}

struct FlybyMass {
  double primary = 0.0, captured = 0.0, unbound = 0.0;  // gas masses by class
  // (circularisation radius about the primary, mass) of its bound gas, of that on orbits of
  // eccentricity < kDiscEccentricity, and (distance from the primary, mass) of it all.
  std::vector<std::pair<double, double>> primary_radii, disc_radii, primary_distances;
  static constexpr double kDiscEccentricity = 0.3;
};

// The gas's classes about point masses `primary` and `perturber`; `radii` also lists the primary's gas.
template <int D>
FlybyMass classify_flyby_gas(const ParticleSet<D>& p, const PointMassSet<D>& pm, Softening s, std::size_t primary,
                             std::size_t perturber, bool radii = false) {
  FlybyMass out;
  const auto energy = [&](std::size_t i, std::size_t k) {
    const Vec<D> d = p.pos[i] - pm.pos[k];
    return 0.5 * (p.vel[i] - pm.vel[k]).squaredNorm() + pm.mass[k] * softened_pull(s, d.norm(), pm.softening[k]).phi;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e1 = energy(i, primary), e2 = energy(i, perturber);
    if (e2 < 0.0 && e2 < e1) {
      out.captured += p.mass[i];
    } else if (e1 < 0.0) {
      out.primary += p.mass[i];
      if (!radii) continue;
      const Eigen::Vector3d d = lift3<D>(Vec<D>(p.pos[i] - pm.pos[primary]));
      const Eigen::Vector3d w = lift3<D>(Vec<D>(p.vel[i] - pm.vel[primary]));
      const double h2 = d.cross(w).squaredNorm(), m1 = pm.mass[primary];
      out.primary_radii.emplace_back(h2 / m1, p.mass[i]);
      if (1.0 + 2.0 * e1 * h2 / (m1 * m1) < FlybyMass::kDiscEccentricity * FlybyMass::kDiscEccentricity)
        out.disc_radii.emplace_back(h2 / m1, p.mass[i]);
      out.primary_distances.emplace_back(d.norm(), p.mass[i]);
    } else {
      out.unbound += p.mass[i];
    }
  }
  return out;
}

// The smallest radius enclosing `fraction` of the mass in `radii` (0 for none).
inline double enclosing_radius(std::vector<std::pair<double, double>> radii, double fraction) {
  std::sort(radii.begin(), radii.end());
  double total = 0.0;
  for (const auto& r : radii) total += r.second;
  double sum = 0.0;
  for (const auto& r : radii) {
    sum += r.second;
    if (sum >= fraction * total) return r.first;
  }
  return 0.0;
}

struct FlybyProbeSpec {
  std::size_t primary = 0, perturber = 1;
  double sample_dt = 0.0;       // rows of flyby_mass.csv at least this far apart in time
  double window_start = 0.0;    // the captured mass is also averaged over the samples from here on
  double disc_mass = 1.0;       // the csv's masses are over it
};

template <int D>
class FlybyProbe : public StepModule<D> {
 public:
  explicit FlybyProbe(FlybyProbeSpec s) : spec_(s) {}
  const char* name() const override { return "flyby_probe"; }
  bool observer() const override { return true; }

  void before_step(Simulation<D>& sim) override {
    const auto& pm = sim.point_masses;
    if (pm.size() <= std::max(spec_.primary, spec_.perturber)) return;
    separation(sim.time, (pm.pos[spec_.perturber] - pm.pos[spec_.primary]).norm());
    if (sim.synchronised_particles().size() != sim.particles.size()) return;
    if (rows > 0 && sim.time < last_row_t + spec_.sample_dt) return;
    const FlybyMass m = classify_flyby_gas(sim.particles, pm, sim.gravity.softening, spec_.primary, spec_.perturber);
    const double captured = (m.captured + pm.accreted_mass[spec_.perturber]) / spec_.disc_mass;
    if (sim.time >= spec_.window_start) {
      window_sum += captured;
      window_n += 1.0;
    }
    captured_max = std::max(captured_max, captured);
    std::ostringstream os;
    const Vec<D> sep = pm.pos[spec_.perturber] - pm.pos[spec_.primary];
    os << std::setprecision(10) << sim.time << ',' << sep.norm();
    for (double v : {m.captured, pm.accreted_mass[spec_.perturber], m.primary, pm.accreted_mass[spec_.primary],
                     m.unbound})
      os << ',' << v / spec_.disc_mass;
    pending_.push_back(os.str());
    last_row_t = sim.time;
    rows += 1.0;
  }

  std::vector<SeriesFile> series_files() const override {
    return {{"flyby_mass.csv",
             "time,separation,captured_bound,accreted_perturber,bound_primary,accreted_primary,unbound"}};
  }
  void take_series_rows(std::map<std::string, std::vector<std::string>>& out) override {
    auto& r = out["flyby_mass.csv"];
    r.insert(r.end(), pending_.begin(), pending_.end());
    pending_.clear();
  }

  void save_state(std::map<std::string, double>& out) const override {
    for (const auto& [key, member] : fields()) out["flyby_probe." + key] = this->*member;
  }
  void load_state(const std::map<std::string, double>& in) override {
    if (!in.count("flyby_probe.rows")) return;
    for (const auto& [key, member] : fields()) {
      const auto it = in.find("flyby_probe." + key);
      if (it == in.end()) throw InputError("the flyby probe's state in the snapshot lacks 'flyby_probe." + key + "'");
      this->*member = it->second;
    }
  }

  // The smallest separation seen (refined by the parabola through the closest sample and its
  // neighbours once both exist) and when; passed = 1 once a sample had larger ones on both sides.
  double sep_min = INFINITY, t_min = 0.0, passed = 0.0;
  double captured_max = 0.0, window_sum = 0.0, window_n = 0.0;
  double rows = 0.0, last_row_t = 0.0;

 private:
  FlybyProbeSpec spec_;
  std::vector<std::string> pending_;
  // The last three samples (time, separation), oldest first, and how many of them are set.
  double t0_ = 0.0, t1_ = 0.0, t2_ = 0.0, s0_ = 0.0, s1_ = 0.0, s2_ = 0.0, n_ = 0.0;

  void separation(double t, double s) {
    if (n_ > 0.0 && t <= t2_) return;  // the same synchronised state seen again
    t0_ = t1_, s0_ = s1_, t1_ = t2_, s1_ = s2_, t2_ = t, s2_ = s;
    n_ = std::min(n_ + 1.0, 3.0);
    if (s < sep_min) sep_min = s, t_min = t;
    if (n_ < 3.0 || !(s1_ <= s0_ && s1_ <= s2_)) return;
    // The vertex of the parabola s = s1 + slope x + curv x^2 through the three, x = t - t1.
    const double a = t0_ - t1_, b = t2_ - t1_, da = s0_ - s1_, db = s2_ - s1_;
    const double curv = (da * b - db * a) / (a * b * (a - b));
    const double slope = (da - curv * a * a) / a;
    if (curv > 0.0) {
      const double x = -slope / (2.0 * curv);
      const double v = s1_ + slope * x + curv * x * x;
      if (v <= sep_min && x > a && x < b) sep_min = v, t_min = t1_ + x;
    }
    passed = 1.0;
  }

  using Field = double FlybyProbe::*;
  static const std::vector<std::pair<std::string, Field>>& fields() {
    static const std::vector<std::pair<std::string, Field>> f{
        {"sep_min", &FlybyProbe::sep_min},
        {"t_min", &FlybyProbe::t_min},
        {"passed", &FlybyProbe::passed},
        {"captured_max", &FlybyProbe::captured_max},
        {"window_sum", &FlybyProbe::window_sum},
        {"window_n", &FlybyProbe::window_n},
        {"rows", &FlybyProbe::rows},
        {"last_row_t", &FlybyProbe::last_row_t},
        {"t0", &FlybyProbe::t0_}, {"t1", &FlybyProbe::t1_}, {"t2", &FlybyProbe::t2_},
        {"s0", &FlybyProbe::s0_}, {"s1", &FlybyProbe::s1_}, {"s2", &FlybyProbe::s2_},
        {"n", &FlybyProbe::n_}};
    return f;
  }
};

}  // namespace aprsph::verification
