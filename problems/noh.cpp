// Noh implosion (Noh 1987, J. Comput. Phys. 72, 78): cold gas of density rho0 streams at v0 towards
// the origin (a plane in 1D, an axis in 2D, a point in 3D) and stops behind an outgoing shock of
// speed (gamma - 1) v0 / 2, where the density jumps to rho0 ((gamma + 1)/(gamma - 1))^j: 4, 16 and 64
// for gamma = 5/3 in planar (j = 1), cylindrical (2) and spherical (3) geometry. It is the stiffest of
// the classical shock tests: an infinitely strong shock (Mach -> inf), a pre-shock density that
// rises as (1 + v0 t / r)^(j - 1) in converging geometry, and a post-shock region at rest. Every
// shock-capturing scheme shows "wall heating" at the centre (Noh 1987, sec. 5): excess entropy made
// where the shock formed, so the density there stays below the plateau and the temperature above
// it; artificial conductivity spreads it and shrinks the dip (Price 2008, J. Comput. Phys. 227,
// 10040). SPH adds a lattice imprint in 2D/3D (jets along the lattice axes, Rosswog 2015, MNRAS 448,
// 3628, fig. 12). Setup: a cubic lattice cut to |x| < R in an open domain (the cold gas has no
// pressure, so its free surface stays put and only the region reached by gas from inside R, r <
// R - v0 t, is compared), exact solution from reference/analytic/noh.hpp.
#include <algorithm>
#include <cmath>

#include "reference/analytic/noh.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/problem.hpp"
#include "verification/setup/alpha_start.hpp"
#include "verification/setup/lattice.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  p.declare("nx", 400L, "lattice points across the diameter 2 R", ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("radius", 1.0, "radius R of the gas (half-length in 1D)", ParamSet::greater_than(0.0));
  p.declare("rho0", 1.0, "density of the inflowing gas", ParamSet::greater_than(0.0));
  p.declare("v0", 1.0, "inflow speed", ParamSet::greater_than(0.0));
  p.declare("p0", 1e-6, "pressure of the inflowing gas (near zero: the exact solution is for cold gas)",
            ParamSet::greater_than(0.0));
  declare_alpha_start(p);
  p.set_default("gamma", 5.0 / 3.0);
  p.set_default("t_end", 0.6);
  p.set_default("n_snapshots", 0L);
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const long nx = ps.integer("nx");
  const double R = ps.real("radius"), dx = 2.0 * R / nx, rho0 = ps.real("rho0"), v0 = ps.real("v0");
  // Open on every axis: the box only bounds the tree's first guess, particles may leave it.
  sim.box.lo = Vec<D>::Constant(-R);
  sim.box.hi = Vec<D>::Constant(R);
  if (!fresh) return;
  std::array<int, D> n;
  n.fill(static_cast<int>(nx));
  const double m = rho0 * std::pow(dx, D);
  const double u0 = ps.real("p0") / ((ps.real("gamma") - 1.0) * rho0);
  const double h = sim.hydro.h_fact * dx;
  const double alpha0 = alpha_start(ps, sim.hydro);
  // The lattice is symmetric about the origin (points at +-dx/2, ...), so no particle sits on it.
  lattice_points<D>(sim.box.lo, n, regular_spacing<D>(dx, false), false, [&](const Vec<D>& x) {
    const double r = x.norm();
    if (r >= R) return;
    sim.particles.append(x, Vec<D>(-v0 * x / r), m, h, u0);
    sim.particles.alpha.back() = alpha0;
  });
}

// Points of the lattice of setup() inside |x| < R (exactly as the set-up keeps them), counted per row:
// a row at transverse offset q (in spacings, squared q2) keeps |i + 1/2 - n/2| < sqrt(n^2/4 - q2).
long lattice_count(long nx, int dim) {
  const double half = 0.5 * static_cast<double>(nx);
  auto row = [&](double q2) {
    long c = 0;
    for (long i = 0; i < nx; ++i) {
      const double x = i + 0.5 - half;
      if (x * x + q2 < half * half) ++c;
    }
    return c;
  };
  if (dim == 1) return row(0.0);
  long total = 0;
  for (long j = 0; j < nx; ++j) {
    const double y = j + 0.5 - half;
    if (dim == 2) {
      total += row(y * y);
      continue;
    }
    for (long k = 0; k < nx; ++k) {
      const double z = k + 0.5 - half;
      if (y * y + z * z < half * half) total += row(y * y + z * z);
    }
  }
  return total;
}

// Radial profile quantities of one snapshot against the exact solution.
template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const double gamma = ps.real("gamma"), rho0 = ps.real("rho0"), v0 = ps.real("v0"), R = ps.real("radius");
  const reference::NohSolution exact(D, gamma, rho0, v0);
  const double t = sim.time, r_s = exact.shock_radius(t);
  const double rho_post = exact.post_shock_density(), u_post = 0.5 * v0 * v0;
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  const double dx = 2.0 * R / ps.integer("nx");
  const double support = kernels::support_radius(sim.hydro.kernel);
  // Gas that started at r < R - support h0 (full kernels) and has streamed inwards by v0 t.
  const double r_valid = R - v0 * t - support * sim.hydro.h_fact * dx;
  std::vector<double> rho(n), rho_ref(n), vr(n), vr_ref(n), u(n), u_ref(n);
  std::vector<char> valid(n);
  double plateau_sum = 0.0, plateau_h = 0.0, plateau_dev = 0.0;
  long plateau_n = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.pos[i].norm();
    const auto ex = exact.sample(r, t);
    rho[i] = p.rho[i], rho_ref[i] = ex.rho;
    vr[i] = r > 0.0 ? p.vel[i].dot(p.pos[i]) / r : 0.0, vr_ref[i] = ex.v;
    u[i] = p.u[i], u_ref[i] = ex.u;
    valid[i] = r < r_valid;
  }
  // The plateau: between half the shock radius (outside the wall-heated centre) and one kernel
  // radius short of the shock (its smeared front), h_post the plateau's own smoothing length.
  const double h_post = sim.hydro.h_fact * dx * std::pow(rho0 / rho_post, 1.0 / D);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.pos[i].norm();
    if (r < 0.5 * r_s || r > r_s - support * h_post) continue;
    plateau_sum += p.rho[i], plateau_h += p.h[i], ++plateau_n;
    plateau_dev = std::max(plateau_dev, std::abs(p.rho[i] / rho_post - 1.0));
  }
  const double plateau = plateau_n > 0 ? plateau_sum / plateau_n : 0.0;
  const double h_mean = plateau_n > 0 ? plateau_h / plateau_n : h_post;
  // Shock position: the outermost valid particle denser than halfway between the pre-shock density
  // just outside the shock and the plateau (the pre-shock density rises towards the shock in 2D/3D).
  const double rho_half = 0.5 * (rho_post + rho0 * std::pow(1.0 + v0 * t / r_s, D - 1));
  double r_shock = 0.0;
  // Wall heating: the outermost particle inside r_s / 2 whose density is > 10% under the plateau,
  // in plateau smoothing lengths; and the largest temperature excess there.
  double r_heated = 0.0, u_excess = 0.0, rho_deficit = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    const double r = p.pos[i].norm();
    if (p.rho[i] > rho_half) r_shock = std::max(r_shock, r);
    if (r < 0.5 * r_s) {
      if (p.rho[i] < 0.9 * rho_post) r_heated = std::max(r_heated, r);
      u_excess = std::max(u_excess, p.u[i] / u_post - 1.0);
      rho_deficit = std::max(rho_deficit, 1.0 - p.rho[i] / rho_post);
    }
  }
  Measurement m;
  m.metrics["rho_post"] = plateau;
  m.metrics["rho_post_exact"] = rho_post;
  m.metrics["rho_post_error"] = std::abs(plateau / rho_post - 1.0);
  m.metrics["rho_post_spread"] = plateau_dev;
  m.metrics["shock_radius"] = r_shock;
  m.metrics["shock_radius_exact"] = r_s;
  m.metrics["shock_radius_error"] = std::abs(r_shock / r_s - 1.0);
  m.metrics["wall_heating_extent_h"] = r_heated / h_mean;
  m.metrics["wall_heating_u_excess"] = u_excess;
  m.metrics["wall_heating_rho_deficit"] = rho_deficit;
  // L1 errors over the valid region, relative to the plateau density and to v0.
  m.metrics["rho_l1"] = error_norms(rho, rho_ref, valid).l1 / rho_post;
  m.metrics["v_l1"] = error_norms(vr, vr_ref, valid).l1 / v0;
  m.metrics["u_l1"] = error_norms(u, u_ref, valid).l1 / u_post;
  m.datasets["ReferenceDensity"] = rho_ref;
  return m;
}

RunSpec run(const std::string& label, long dim, long nx, std::vector<std::string> more = {}) {
  RunSpec r{label, "uniform_" + std::to_string(dim) + "d", static_cast<double>(nx),
            {"dim=" + std::to_string(dim), "nx=" + std::to_string(nx)}};
  r.overrides.insert(r.overrides.end(), more.begin(), more.end());
  return r;
}

// What each ingredient buys, in 1D at the smoke resolution, as runs kept to fail: no artificial
// viscosity at all (the streams interpenetrate and the run stops), and no artificial conductivity
// (the wall-heating checks of d1_n400 fail on it).
std::vector<RunSpec> ingredient_runs() {
  RunSpec no_av = run("d1_n400_noav", 1, 400, {"alpha_max=0", "alpha_min=0", "beta=0"});
  no_av.variant = "no_viscosity_1d";
  RunSpec no_cond = run("d1_n400_nocond", 1, 400, {"alpha_u=0"});
  no_cond.variant = "no_conductivity_1d";
  no_av.expect_failure = no_cond.expect_failure = true;
  return {no_av, no_cond};
}

std::vector<RunSpec> runs(Tier t) {
  std::vector<RunSpec> v;
  switch (t) {
    case Tier::smoke: v = {run("d1_n400", 1, 400), run("d1_n800", 1, 800), run("d2_n64", 2, 64), run("d3_n24", 3, 24)}; break;
    case Tier::standard:
      v = {run("d1_n400", 1, 400), run("d1_n800", 1, 800), run("d1_n1600", 1, 1600), run("d2_n64", 2, 64),
           run("d2_n128", 2, 128), run("d3_n24", 3, 24), run("d3_n40", 3, 40)};
      break;
    case Tier::full:
      v = {run("d1_n400", 1, 400), run("d1_n800", 1, 800),  run("d1_n1600", 1, 1600), run("d1_n3200", 1, 3200),
           run("d2_n64", 2, 64),   run("d2_n128", 2, 128), run("d2_n256", 2, 256),    run("d3_n24", 3, 24),
           run("d3_n40", 3, 40),   run("d3_n64", 3, 64)};
      break;
  }
  for (const RunSpec& r : ingredient_runs()) v.push_back(r);
  return v;
}

}  // namespace

APRSPH_PROBLEM(noh) {
  Problem p;
  p.name = "noh";
  p.summary = "Noh implosion, planar/cylindrical/spherical: post-shock density 4/16/64, shock radius, wall heating";
  p.declare = declare;
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 2) ps.set_default_unless_set("nx", 128L);
    if (dim == 3) ps.set_default_unless_set("nx", 40L);
  };
  p.particle_estimate = [](const ParamSet& ps, int dim) { return static_cast<double>(lattice_count(ps.integer("nx"), dim)); };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  p.convergence = {{"order_rho_l1_1d", "rho_l1", "uniform_1d"}};
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::string sym = "break_symmetry", self = "density_no_self", norm = "kernel_norm";
  // Bounds are measured values (deterministic runs: the same bits with any thread count) plus the
  // stated headroom; a defect is claimed where it crosses the bound by 1.5x or more.
  p.checks = {
      {"rho_post_1d", "rho_post_error", "d1_n400", CheckKind::below, 0.01, 0.0, all,
       "planar plateau density against the exact 4 (mean over r_s/2 to one kernel radius short of the shock): "
       "measured 4.2e-4, bound 1%; a 5% kernel-gradient error gives 3.6e-2, an asymmetric force 9.0e-2, no "
       "self term 0.36",
       {norm, sym, self}},
      {"shock_radius_1d", "shock_radius_error", "d1_n400", CheckKind::below, 0.01, 0.0, all,
       "planar shock radius against (gamma - 1) v0 t / 2 = 0.2: measured 3.1e-3 (1.55e-3 at 800, first order), "
       "bound 1%; a 5% kernel-gradient error gives 4.7e-2, no self term 3.4e-2, an asymmetric force 0.13",
       {norm, self, sym}},
      {"wall_heating_1d", "wall_heating_u_excess", "d1_n400", CheckKind::below, 0.25, 0.0, all,
       "largest u within r_s/2 over the exact v0^2/2 (wall heating): measured 15.5% with conductivity (12.5% at "
       "800), bound 25%; without conductivity (d1_n400_nocond, kept to fail, and the conductivity_off defect) "
       "111%",
       {"conductivity_off"}},
      {"wall_heating_1d_nocond", "wall_heating_u_excess", "d1_n400_nocond", CheckKind::below, 0.25, 0.0, all,
       "the same bound without artificial conductivity (Noh 1987's wall heating, spread by conductivity as "
       "Price 2008 shows): it must fail, as it does at 111%",
       {}},
      {"order_1d", "order_rho_l1_1d", "", CheckKind::order_at_least, 0.8, 0.0, all,
       "L1 errors of flows with discontinuities converge at first order at best (LeVeque 2002, sec. 8.7): "
       "measured 1.01 from 400 to 800; no self term gives 0.013, a 5% kernel-gradient error 0.021",
       {self, norm}},
      {"energy_1d", "energy_drift_max", "d1_n400", CheckKind::conservation_bound, 2e-4, 0.0, all,
       "total energy (kinetic into heat, no walls), largest over the run: measured 5.7e-5 (2.8e-5 at 800: "
       "leapfrog error), bound 3.5x; an asymmetric force gives 0.16",
       {sym}},
      {"rho_post_2d", "rho_post_error", "d2_n64", CheckKind::below, 0.13, 0.0, all,
       "cylindrical plateau against the exact 16: measured 10.5% low at 64 across the diameter (the lattice's "
       "jets, Rosswog 2015), bound +24%; an asymmetric force gives 22%, no self term 33%",
       {sym, self}},
      {"shock_radius_2d", "shock_radius_error", "d2_n64", CheckKind::below, 0.09, 0.0, all,
       "cylindrical shock radius: measured 7.4% ahead (the low plateau holds the swept mass in a wider "
       "region), bound +22%; an asymmetric force gives 16%",
       {sym}},
      {"energy_2d", "energy_drift_max", "d2_n64", CheckKind::conservation_bound, 1e-4, 0.0, all,
       "total energy, largest over the run: measured 2.0e-5, bound 5x; an asymmetric force gives 0.11", {sym}},
      {"energy_3d", "energy_drift_max", "d3_n24", CheckKind::conservation_bound, 3e-4, 0.0, all,
       "spherical implosion, total energy, largest over the run: measured 9.7e-5, bound 3x", {sym}},
  };
  return p;
}
