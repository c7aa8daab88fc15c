// The stability gates a run passes after every step: a finite state with positive density and
// non-negative energy, no timestep collapse, no runaway particle growth (StabilityError otherwise).
#pragma once
#include <cmath>
#include <string>

#include "solver/core/error.hpp"
#include "solver/core/params.hpp"
#include "solver/driver/simulation.hpp"
#include "verification/runner/run_state.hpp"

namespace aprsph::verification {

// Stability gates after each step: NaN/Inf (gas and point masses), non-positive density, negative
// energy.
template <int D>
void check_state(const Simulation<D>& sim) {
  const auto& p = sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.pos[i].allFinite() || !p.vel[i].allFinite() || !std::isfinite(p.u[i]) || !std::isfinite(p.rho[i]))
      throw StabilityError("non-finite state for particle id " + std::to_string(p.id[i]) + " at t = " +
                           std::to_string(sim.time));
    if (!(p.rho[i] > 0.0)) throw StabilityError("non-positive density at particle id " + std::to_string(p.id[i]));
    if (sim.hydro.eos.evolves_u() && p.u[i] < 0.0)
      throw StabilityError("negative internal energy at particle id " + std::to_string(p.id[i]) + " at t = " +
                           std::to_string(sim.time));
  }
  const auto& pm = sim.point_masses;
  for (std::size_t k = 0; k < pm.size(); ++k)
    if (!pm.pos[k].allFinite() || !pm.vel[k].allFinite() || !std::isfinite(pm.mass[k]))
      throw StabilityError("non-finite state for point mass id " + std::to_string(pm.id[k]) + " at t = " +
                           std::to_string(sim.time));
}

// The gates on the run as a whole: timestep collapse and particle growth (`n_gas`, the gas particles
// of every process; negative: this process's).
template <int D>
void check_run(const Simulation<D>& sim, const RunOrigin& origin, const ParamSet& params, double n_gas = -1.0) {
  if (n_gas < 0.0) n_gas = static_cast<double>(sim.particles.size());
  const double collapse = params.real("dt_collapse_fraction");
  if (sim.dt_next < collapse * origin.dt_first)
    throw StabilityError("timestep collapse: dt = " + std::to_string(sim.dt_next) + " < " + std::to_string(collapse) +
                         " x initial dt at t = " + std::to_string(sim.time));
  if (n_gas > params.real("max_particle_growth") * origin.n0)
    throw StabilityError("particle count grew from " + std::to_string(static_cast<long>(origin.n0)) + " to " +
                         std::to_string(static_cast<long>(n_gas)));
}

}  // namespace aprsph::verification
