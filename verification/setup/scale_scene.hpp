// A scene built in unit scale put into other units, for scale_invariance: its settings (box, dt_max,
// APR zones) and its particles' state. The run is then compared with its unit-scale twin by
// FrameTwin (frame_twin.hpp) with no boost.
#pragma once
#include "solver/apr/apr.hpp"
#include "solver/core/error.hpp"
#include "verification/setup/frame_twin.hpp"

namespace aprsph::verification {

// Puts a scene's settings into units u: the box, dt_max and the APR zones. Scenes with point masses
// or a non-adiabatic equation of state carry further dimensional constants and are refused.
template <int D>
void scale_settings(Simulation<D>& sim, const Units& u) {
  if (!sim.point_masses.empty() || !sim.hydro.eos.evolves_u())
    throw InputError("scale_invariance: the scene must be adiabatic gas without point masses");
  sim.box.lo *= u.length, sim.box.hi *= u.length;
  sim.dt_max *= u.time;
  for (const auto& m : sim.modules())
    if (auto* apr = dynamic_cast<Apr<D>*>(m.get())) {
      auto& cfg = apr->config();
      cfg.buffer *= u.length;
      for (auto& r : cfg.regions) {
        if (r.point) throw InputError("scale_invariance: a zone following a point cannot be rescaled");
        r.centre *= u.length, r.velocity *= u.velocity(), r.inner_radius *= u.length, r.shell_width *= u.length;
      }
    }
}

// The particles' state, built in unit scale, into units u.
template <int D>
void scale_state(ParticleSet<D>& p, const Units& u) {
  const double v = u.velocity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.pos[i] *= u.length, p.vel[i] *= v, p.h[i] *= u.length, p.mass[i] *= u.mass, p.u[i] *= v * v;
  }
}

}  // namespace aprsph::verification
