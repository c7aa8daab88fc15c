// A uniform periodic gas at rest on a cubic lattice with one APR zone (fixed or moving): the
// set-up and the measurement shared by apr_static_box and apr_sweep. Anything the gas does is
// error: density deviations near the zone boundaries (the blip), far from them (background),
// velocity noise, and the conservation and bookkeeping of splits and merges.
#pragma once
#include <cmath>
#include <memory>

#include "verification/metrics/apr_blip.hpp"
#include "verification/metrics/apr_ledger.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/lattice.hpp"

namespace aprsph::verification {

inline void declare_gas_box(ParamSet& p) {
  p.declare("nx", 64L, "lattice particles per unit length (the box is [0, 1]^dim)",
            ParamSet::in_range(4, kMaxLatticeCount));
  p.declare("rho0", 1.0, "density", ParamSet::greater_than(0.0));
  p.declare("cs0", 1.0, "sound speed", ParamSet::greater_than(0.0));
  p.set_default("gamma", 5.0 / 3.0);
  p.set_default("h_tolerance", 1e-10);
  p.set_default("n_snapshots", 0L);
  p.set_default("alpha_min", 0.0);
  // The refined zone holds the shortest steps, so the rest of the box steps at its own pace (issue
  // 7). Runs whose checks compare against round-off conservation set it back to global steps.
  p.set_default("individual_timesteps", true);
}

template <int D>
std::array<int, D> gas_box_counts(const ParamSet& ps) {
  std::array<int, D> n;
  n.fill(static_cast<int>(ps.integer("nx")));
  return n;
}

template <int D>
void gas_box_lattice(const ParamSet& ps, const std::function<void(const Vec<D>&)>& emit) {
  const double dx = 1.0 / ps.integer("nx");
  lattice_points<D>(Vec<D>::Zero(), gas_box_counts<D>(ps), Vec<D>::Constant(dx), false, emit);
}

template <int D>
void setup_gas_box(const ParamSet& ps, Simulation<D>& sim, bool fresh,
                   const std::function<void(Simulation<D>&)>& more_probes = {}) {
  sim.box.lo = Vec<D>::Zero();
  sim.box.hi = Vec<D>::Ones();
  sim.box.periodic.fill(true);
  const double rho0 = ps.real("rho0"), c = ps.real("cs0"), gamma = ps.real("gamma");
  const double u0 = c * c / (gamma * (gamma - 1.0));
  if (fresh) {
    const double dx = 1.0 / ps.integer("nx");
    const double m = rho0 * std::pow(dx, D);
    gas_box_lattice<D>(ps, [&](const Vec<D>& x) {
      sim.particles.append(x, Vec<D>::Zero(), m, sim.hydro.h_fact * dx, u0);
      sim.particles.alpha.back() = sim.hydro.alpha_min;
    });
  }
  const Box<D> box = sim.box;
  // The probes go first, so they sample densities that belong to the positions (before a split).
  // Shell means about the zone centre in shells one lattice h wide.
  sim.add_module(std::make_unique<BlipProbe<D>>([ps, box](double t) { return apr_centre_at<D>(ps, box, t); },
                                                apr_radii(ps), [rho0](const Vec<D>&, double) { return rho0; },
                                                nullptr, sim.hydro.h_fact / ps.integer("nx")));
  if (more_probes) more_probes(sim);
  add_apr_module(ps, sim);
}

// Lattice particles expected at time t: each initial particle counts 2^(target - default level).
template <int D>
double expected_count(const ParamSet& ps, const Simulation<D>& sim) {
  if (!apr_on(ps)) return static_cast<double>(sim.particles.size());
  AprConfig<D> cfg = apr_config_from<D>(ps, sim.box);
  const AprZones<D> zones(cfg, sim.box, {apr_centre_at<D>(ps, sim.box, sim.time)});
  double n = 0.0;
  gas_box_lattice<D>(ps, [&](const Vec<D>& x) { n += std::ldexp(1.0, zones.target(x) - cfg.default_level()); });
  return n;
}

template <int D>
Measurement measure_gas_box(const ParamSet& ps, const Simulation<D>& sim) {
  const double rho0 = ps.real("rho0"), c = ps.real("cs0");
  const auto& p = sim.particles;
  const auto radii = apr_radii(ps);
  const Vec<D> centre = apr_centre_at<D>(ps, sim.box, sim.time);
  const BlipStats now = boundary_blip<D>(p, sim.box, centre, radii, [rho0](const Vec<D>&, double) { return rho0; },
                                         sim.time);
  Measurement m;
  auto& r = m.metrics;
  const BlipProbe<D>* probe = find_module<BlipProbe>(sim);
  r["blip_max"] = std::max(now.blip_max, probe ? probe->peak.blip_max : 0.0);
  r["blip_rms"] = std::max(now.blip_rms, probe ? probe->peak.blip_rms : 0.0);
  r["background_rms"] = std::max(now.background_rms, probe ? probe->peak.background_rms : 0.0);
  r["background_max"] = std::max(now.background_max, probe ? probe->peak.background_max : 0.0);
  // The whole box: the worst particle anywhere (band or not) at any sample time, and the largest
  // mean of drho/rho0 in a shell one lattice h wide about the zone centre, with where and when.
  r["rho_dev_max"] = std::max(r["blip_max"], r["background_max"]);
  const ShellMean shell_now = shell_mean_peak<D>(p, sim.box, centre, sim.hydro.h_fact / ps.integer("nx"),
                                                 [rho0](const Vec<D>&, double) { return rho0; }, sim.time);
  const bool probe_peak = probe && probe->shell.peak > shell_now.peak;
  r["shell_mean_max"] = probe_peak ? probe->shell.peak : shell_now.peak;
  r["shell_mean_radius"] = probe_peak ? probe->shell.radius : shell_now.radius;
  r["shell_mean_time"] = probe_peak ? probe->shell_time : sim.time;
  r["shell_mean_end"] = shell_now.peak;
  const Dipole dip = boundary_dipole<D>(p, sim.box, centre, radii, [rho0](const Vec<D>&, double) { return rho0; },
                                        sim.time);
  r["dipole_inside"] = dip.inside;
  r["dipole_outside"] = dip.outside;
  r["dipole_amplitude"] = std::max(std::abs(dip.inside), std::abs(dip.outside));
  r["blip_max_end"] = now.blip_max;
  r["blip_rms_end"] = now.blip_rms;
  r["background_rms_end"] = now.background_rms;
  r["v_noise"] = std::max(rms_speed(p), probe ? probe->v_rms_peak : 0.0) / c;
  r["v_noise_end"] = rms_speed(p) / c;
  // Centre of mass against the lattice's (the box centre): with zero momentum it must not move;
  // an asymmetric split moves it. In units of the lattice spacing.
  double mass = 0.0;
  Vec<D> mx = Vec<D>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) mass += p.mass[i], mx += p.mass[i] * p.pos[i];
  r["com_drift"] = (mx / mass - Vec<D>::Constant(0.5)).norm() * ps.integer("nx");
  // Particle count against the zone geometry, relative to the particles the zone changes.
  const double n_exp = expected_count(ps, sim);
  double n0 = 1.0;
  for (int k = 0; k < D; ++k) n0 *= ps.integer("nx");
  r["count_balance"] = std::abs(p.size() - n_exp) / std::max(1.0, std::abs(n_exp - n0));
  add_apr_ledger_metrics(sim, c, n0, r);
  return m;
}

// Binds the gas-box scene (set-up, measurement, zone info) to all dimensions of a problem: the
// static box and the sweep differ only in their parameters, runs and checks.
inline void bind_gas_box(Problem& p) {
  // nx^dim lattice particles in the unit box, with the zone refined (apr_count_bound).
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    const double n = std::pow(static_cast<double>(ps.integer("nx")), dim);
    return apr_count_bound(ps, n, n, std::vector<double>(dim, 1.0));
  };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup_gas_box(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int) { return measure_gas_box(ps, sim); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
}

}  // namespace aprsph::verification
