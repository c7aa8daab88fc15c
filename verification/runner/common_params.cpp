// Common parameters with their defaults and validity checks.
#include "verification/runner/common_params.hpp"

namespace aprsph::verification {

void declare_common_params(ParamSet& p) {
  using P = ParamSet;
  p.declare("dim", 1L, "spatial dimension (1, 2 or 3)", P::in_range(1, 3));
  p.declare("kernel", std::string("quintic"), "SPH kernel",
            P::one_of({"cubic", "quintic", "wendland2", "wendland4", "wendland6"}));
  p.declare("h_fact", 1.0, "h = h_fact (m/rho)^(1/dim)", P::greater_than(0.0));
  p.declare("number_density_h", false,
            "h from the particle number density (smooth h across APR mass jumps; Hopkins 2013)");
  p.declare("peak_gradient", false,
            "Thomas & Couchman (1992) force gradient: |dW/dr| held at its peak closer in (no pairing)");
  p.declare("h_tolerance", 1e-6, "relative convergence of the h-rho iteration", P::in_range(1e-15, 1e-2));
  p.declare("eos", std::string("adiabatic"), "equation of state", P::one_of({"adiabatic", "isothermal"}));
  p.declare("gamma", 5.0 / 3.0, "adiabatic index", P::greater_than(1.0));
  p.declare("cs_iso", 1.0, "isothermal sound speed", P::greater_than(0.0));
  p.declare("alpha_max", 1.0, "maximum artificial viscosity alpha", P::in_range(0.0, 10.0));
  p.declare("alpha_min", 0.0, "minimum artificial viscosity alpha", P::in_range(0.0, 10.0));
  p.declare("beta", 2.0, "quadratic artificial viscosity beta", P::in_range(0.0, 20.0));
  p.declare("alpha_u", 1.0, "artificial conductivity alpha_u", P::in_range(0.0, 10.0));
  p.declare("viscosity_switch", true, "Cullen & Dehnen (2010) switch (off: alpha = alpha_max)");
  p.declare("c_courant", 0.3, "Courant factor", P::in_range(1e-4, 1.0));
  p.declare("c_force", 0.25, "force timestep factor", P::in_range(1e-4, 1.0));
  p.declare("t_end", 0.2, "end time", P::at_least(0.0));
  p.declare("dt_max", 1e30, "upper bound on the timestep", P::greater_than(0.0));
  p.declare("individual_timesteps", false,
            "individual power-of-two timestep bins (off: one global step, exact round-off conservation)");
  p.declare("timestep_limiter", true, "with individual timesteps: Saitoh & Makino (2009) limiter with wake-up");
  p.declare("limiter_factor", 4.0, "the limiter's largest step ratio between neighbours (a power of two)",
            P::in_range(2.0, 16.0));
  p.declare("max_steps", 0L, "stop after this many steps (0: no limit)", P::at_least(0));
  p.declare("n_snapshots", 1L, "snapshots written between start and end (the final one always)", P::in_range(0, 100000));
  p.declare("conservation_every", 1L, "steps between rows of conservation.csv", P::at_least(1));
  p.declare("dt_collapse_fraction", 1e-6, "fail if dt falls below this fraction of the first dt",
            P::in_range(0.0, 1.0));
  p.declare("max_particle_growth", 64.0, "fail if the particle count grows beyond this factor",
            P::greater_than(1.0));
  p.declare("invariants_every", 10L, "steps between checks of the run-time invariants (0: off)", P::at_least(0));
  p.declare("invariants_sample", 256L,
            "particles per invariant check compared with brute force (and per limiter audit)", P::at_least(0));
}

HydroConfig hydro_config_from(const ParamSet& p) {
  HydroConfig h;
  h.kernel = kernels::parse_kernel(p.text("kernel"));
  h.h_fact = p.real("h_fact");
  h.h_tolerance = p.real("h_tolerance");
  h.peak_gradient = p.boolean("peak_gradient");
  h.number_density_h = p.boolean("number_density_h");
  h.eos.kind = p.text("eos") == "isothermal" ? Eos::Kind::isothermal : Eos::Kind::adiabatic;
  h.eos.gamma = p.real("gamma");
  h.eos.cs_iso = p.real("cs_iso");
  h.alpha_max = p.real("alpha_max");
  h.alpha_min = p.real("alpha_min");
  h.beta = p.real("beta");
  h.alpha_u = p.real("alpha_u");
  h.viscosity_switch = p.boolean("viscosity_switch");
  h.c_courant = p.real("c_courant");
  h.c_force = p.real("c_force");
  return h;
}

IntegratorConfig integrator_config_from(const ParamSet& p) {
  IntegratorConfig c;
  c.individual_timesteps = p.boolean("individual_timesteps");
  c.limiter = p.boolean("timestep_limiter");
  c.limiter_factor = p.real("limiter_factor");
  return c;
}

}  // namespace aprsph::verification
