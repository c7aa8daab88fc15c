// Extreme Riemann problems, the stiff end of the shock tube, against the exact solution (Toro 2009,
// "Riemann Solvers and Numerical Methods for Fluid Dynamics", 3rd ed., ch. 4):
// - `leblanc`: LeBlanc's tube (Loubere & Shashkov 2005, J. Comput. Phys. 204, 155, sec. 6.2),
//   gamma = 5/3, density ratio 10^3 and pressure ratio 10^9 across the diaphragm: a very strong
//   shock into almost cold gas behind a contact across which the density drops ~8x. Schemes
//   overshoot the internal energy at the contact and put the shock ahead of its place when the
//   entropy made there is wrong.
// - `toro3`: Toro's test 3 (Toro 2009, table 4.1), p 1000 | 0.01 at equal density: a strong shock
//   (Mach ~ 200 in the right state) followed closely by the contact.
// - `double_rarefaction`: Toro's test 2, the "123 problem" (Einfeldt et al. 1991, J. Comput. Phys.
//   92, 273): two rarefactions pull apart and leave a near-vacuum (rho* = 0.022, p* = 0.0019) at the
//   centre. Positivity of density and energy is the gate (the run loop stops on either); SPH is
//   known to overheat the centre, where the little mass left has to carry the viscous heating.
// SPH setup as sod_shock in 1D: two lattices of spacings in the ratio set by `mass_ratio` (the
// particle masses' ratio, left over right; 1 = equal masses, the density ratio = equal spacing),
// fixed wall particles (one kernel radius) at both ends where the gas beside them is at rest, open
// ends for the 123 problem, whose gas leaves the tube at +-2 (the free ends' rarefactions move
// outwards in the lab frame at |v| - c = 1.25, so they never reach the tube's interior).
// In 2D and 3D the tube is a cubic lattice `ny` spacings across, periodic across (sod_shock's 3D
// question: what the transverse lattice does to a planar shock); only equal spacings on both sides
// tile one cross-section, so Toro's test 3 and the 123 problem (equal densities, equal masses) run
// there and LeBlanc (spacing ratio 10^(1/dim) at its mass ratio 100) stays 1D.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "reference/analytic/riemann.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/problem.hpp"
#include "verification/setup/alpha_start.hpp"
#include "verification/setup/lattice.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

struct Case {
  reference::RiemannState left, right;
  double gamma, x_lo, x_hi, x0, t_end, mass_ratio;
  bool walls;
};

// The cases' states, tube and time, and the particle-mass ratio each runs with by default.
Case case_named(const std::string& name) {
  if (name == "leblanc") {
    // e_L = 0.1, e_R = 1e-7 (Loubere & Shashkov 2005): p = (gamma - 1) rho e.
    const double g = 5.0 / 3.0;
    return {{1.0, 0.0, (g - 1.0) * 0.1}, {1e-3, 0.0, (g - 1.0) * 1e-3 * 1e-7}, g, 0.0, 9.0, 3.0, 6.0, 100.0, true};
  }
  if (name == "toro3") return {{1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 1.4, 0.0, 1.0, 0.5, 0.012, 1.0, true};
  if (name == "double_rarefaction")
    return {{1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, 1.4, 0.0, 1.0, 0.5, 0.15, 1.0, false};
  throw std::invalid_argument("unknown case '" + name + "'");
}

void declare(ParamSet& p) {
  p.declare("case", std::string("leblanc"), "which extreme Riemann problem",
            ParamSet::one_of({"leblanc", "toro3", "double_rarefaction"}));
  p.declare("nx", 1000L, "particles in the left state", ParamSet::in_range(8, 1 << 24));
  p.declare("mass_ratio", 1.0, "particle mass left over right (default: the case's own)", ParamSet::greater_than(0.0));
  p.declare("ny", 10L, "2D and 3D: lattice spacings across the tube (periodic across)", ParamSet::in_range(1, 4096));
  declare_alpha_start(p);
  p.set_default("n_snapshots", 0L);
}

// The case's gamma, end time and mass ratio unless the user set them; in 2D and 3D Toro's test 3 by
// default, in a shorter tube (400 and 80 spacings on the left: 8000 and 16000 particles, 10 across).
void case_defaults(ParamSet& ps, int dim) {
  if (dim > 1) ps.set_default_unless_set("case", std::string("toro3"));  // LeBlanc is 1D only
  const Case c = case_named(ps.text("case"));
  if (dim > 1) ps.set_default_unless_set("nx", dim == 2 ? 400L : 80L);
  ps.set_default_unless_set("gamma", c.gamma);
  ps.set_default_unless_set("t_end", c.t_end);
  ps.set_default_unless_set("mass_ratio", c.mass_ratio);
}

struct Layout {
  long n_l, n_r;
  double dx_l, dx_r, m_l, m_r;
};

// The lattices along x; in 2D and 3D each particle's mass is its 1D mass times the cross-section
// cell dx_l^(dim-1) (the spacings must agree, checked in setup).
Layout layout(const ParamSet& ps, const Case& c) {
  Layout l;
  l.n_l = ps.integer("nx");
  l.dx_l = (c.x0 - c.x_lo) / l.n_l;
  l.m_l = c.left.rho * l.dx_l;
  const double dx_r = l.m_l / ps.real("mass_ratio") / c.right.rho;
  l.n_r = std::max(1L, std::lround((c.x_hi - c.x0) / dx_r));
  l.dx_r = (c.x_hi - c.x0) / l.n_r;
  l.m_r = c.right.rho * l.dx_r;
  return l;
}

// Lattice rows across the tube: 1 in 1D, ny^(dim-1) otherwise.
double rows_across(const ParamSet& ps, int dim) { return std::pow(static_cast<double>(ps.integer("ny")), dim - 1); }

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const Case c = case_named(ps.text("case"));
  const Layout l = layout(ps, c);
  const long ny = ps.integer("ny");
  sim.box.lo[0] = c.x_lo;
  sim.box.hi[0] = c.x_hi;
  for (int k = 1; k < D; ++k) {
    sim.box.lo[k] = 0.0;
    sim.box.hi[k] = static_cast<double>(ny) * l.dx_l;
    sim.box.periodic[k] = true;
  }
  if constexpr (D > 1)
    if (std::abs(l.dx_r / l.dx_l - 1.0) > 1e-9)
      throw InputError("case '" + ps.text("case") + "' in " + std::to_string(D) +
                       "D needs equal lattice spacings on both sides (mass_ratio = rho_left / rho_right), not " +
                       ParamSet::value_text(ps.real("mass_ratio")));
  const double gamma = ps.real("gamma"), support = kernels::support_radius(sim.hydro.kernel);
  if constexpr (D > 1) {
    // The thinnest gas of the solution sets the largest h, (rho_side / rho_min)^(1/dim) spacings;
    // its kernel must fit in half the periodic cross-section (else h is capped and rho is wrong).
    const reference::RiemannSolution exact(c.left, c.right, gamma, c.x0);
    const double rho_min = std::min({c.left.rho, c.right.rho, exact.rho_star_left(), exact.rho_star_right()});
    const double h_big = sim.hydro.h_fact * std::pow(std::max(c.left.rho, c.right.rho) / rho_min, 1.0 / D);
    const long ny_min = static_cast<long>(std::ceil(2.0 * support * h_big));
    if (ny < ny_min)
      throw InputError("parameter 'ny' = " + std::to_string(ny) + " is too narrow for case '" + ps.text("case") +
                       "': h reaches " + ParamSet::value_text(h_big) + " spacings where rho falls to " +
                       ParamSet::value_text(rho_min) + ", so the tube must be at least " + std::to_string(ny_min) +
                       " across");
  }
  if (!fresh) return;
  const double alpha0 = alpha_start(ps, sim.hydro);
  const double cell = std::pow(l.dx_l, D - 1);  // the cross-section each particle stands for
  auto add_side = [&](double lo, long count, double dx, double m, const reference::RiemannState& s) {
    const double h = sim.hydro.h_fact * dx, u = s.p / ((gamma - 1.0) * s.rho), wall = support * h;
    std::array<int, D> n;
    n.fill(static_cast<int>(ny));
    n[0] = static_cast<int>(count);
    Vec<D> corner = sim.box.lo;
    corner[0] = lo;
    lattice_points<D>(corner, n, Vec<D>::Constant(dx), false, [&](const Vec<D>& x) {
      const bool fixed = c.walls && (x[0] < c.x_lo + wall || x[0] > c.x_hi - wall);
      Vec<D> v = Vec<D>::Zero();
      v[0] = s.v;
      sim.particles.append(x, v, m * cell, h, u, fixed);
      sim.particles.alpha.back() = alpha0;
    });
  };
  add_side(c.x_lo, l.n_l, l.dx_l, l.m_l, c.left);
  add_side(c.x0, l.n_r, l.dx_r, l.m_r, c.right);
}

// 2D and 3D: the x-sorted profile averaged over slabs one lattice spacing thick, so the crossings
// below see the tube's mean, not one row's noise.
std::vector<std::pair<double, double>> column_means(const std::vector<std::pair<double, double>>& profile, double dx) {
  std::vector<std::pair<double, double>> out;
  std::size_t k = 0;
  while (k < profile.size()) {
    const double x_end = profile[k].first + dx;
    double sx = 0.0, sr = 0.0;
    std::size_t j = k;
    for (; j < profile.size() && profile[j].first < x_end; ++j) sx += profile[j].first, sr += profile[j].second;
    out.push_back({sx / static_cast<double>(j - k), sr / static_cast<double>(j - k)});
    k = j;
  }
  return out;
}

// Position where the particles' density, in x order, first crosses `level` between a and b.
double crossing(const std::vector<std::pair<double, double>>& profile, double a, double b, double level) {
  for (std::size_t k = 1; k < profile.size(); ++k) {
    const auto& [x0, r0] = profile[k - 1];
    const auto& [x1, r1] = profile[k];
    if (x0 < a || x1 > b) continue;
    if ((r0 - level) * (r1 - level) <= 0.0 && r0 != r1) return x0 + (level - r0) / (r1 - r0) * (x1 - x0);
  }
  return NAN;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const Case c = case_named(ps.text("case"));
  const double gamma = ps.real("gamma"), t = sim.time;
  const reference::RiemannSolution exact(c.left, c.right, gamma, c.x0);
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  std::vector<double> rho(n), rho_ref(n), v(n), v_ref(n), pr(n), pr_ref(n), u(n), u_ref(n);
  std::vector<double> log_rho(n), log_rho_ref(n);
  std::vector<char> mask(n);
  std::vector<std::pair<double, double>> profile;
  double rho_min = INFINITY, u_min = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = p.pos[i][0];
    const auto ex = exact.sample(x, t);
    rho[i] = p.rho[i], rho_ref[i] = ex.rho;
    v[i] = p.vel[i][0], v_ref[i] = ex.v;  // the transverse velocities are noise, reported as v_perp
    pr[i] = sim.hydro.eos.pressure(p.rho[i], p.u[i]), pr_ref[i] = ex.p;
    u[i] = p.u[i], u_ref[i] = ex.u;
    log_rho[i] = std::log10(p.rho[i]), log_rho_ref[i] = std::log10(ex.rho);
    mask[i] = !p.fixed[i] && x >= c.x_lo && x <= c.x_hi;
    if (mask[i]) profile.push_back({x, p.rho[i]}), rho_min = std::min(rho_min, p.rho[i]), u_min = std::min(u_min, p.u[i]);
  }
  std::sort(profile.begin(), profile.end());
  if constexpr (D > 1) profile = column_means(profile, layout(ps, c).dx_l);
  Measurement m;
  m.metrics["rho_l1"] = error_norms(rho, rho_ref, mask).l1;
  m.metrics["log_rho_l1"] = error_norms(log_rho, log_rho_ref, mask).l1;
  m.metrics["v_l1"] = error_norms(v, v_ref, mask).l1;
  m.metrics["p_l1"] = error_norms(pr, pr_ref, mask).l1;
  m.metrics["u_l1"] = error_norms(u, u_ref, mask).l1;
  m.metrics["rho_min"] = rho_min;
  m.metrics["u_min"] = u_min;
  if constexpr (D > 1) {
    double s2 = 0.0;
    long k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask[i]) s2 += p.vel[i].squaredNorm() - p.vel[i][0] * p.vel[i][0], ++k;
    m.metrics["v_perp_rms"] = k > 0 ? std::sqrt(s2 / k) : 0.0;
  }
  const double support = kernels::support_radius(sim.hydro.kernel);
  const std::vector<double> s = exact.wave_speeds();
  if (exact.right_wave() == reference::WaveKind::kShock) {
    // The right shock: where the density crosses halfway between the star and the pre-shock state.
    const double x_s = c.x0 + s.back() * t;
    const double level = 0.5 * (exact.rho_star_right() + c.right.rho);
    double x_num = NAN;
    for (std::size_t k = profile.size(); k-- > 1;)
      if ((profile[k].second - level) * (profile[k - 1].second - level) <= 0.0) {
        const auto& [x0, r0] = profile[k - 1];
        const auto& [x1, r1] = profile[k];
        x_num = x0 + (level - r0) / (r1 - r0) * (x1 - x0);
        break;
      }
    m.metrics["shock_position"] = x_num;
    m.metrics["shock_position_exact"] = x_s;
    m.metrics["shock_offset"] = std::abs(x_num - x_s) / (x_s - c.x0);  // of the distance it travelled
    // The contact, between the left fan's tail and the shock, where the density crosses the
    // geometric mean of the two star densities; and the internal-energy overshoot and density
    // undershoot over the star region (its two sides' u* and rho* bound the exact solution there).
    const double x_c = c.x0 + exact.v_star() * t, x_tail = c.x0 + s[1] * t;
    const double h_star =
        sim.hydro.h_fact * std::pow(layout(ps, c).m_r * std::pow(layout(ps, c).dx_l, D - 1) / exact.rho_star_right(), 1.0 / D);
    const double xc_num =
        crossing(profile, x_tail, x_s - support * h_star, std::sqrt(exact.rho_star_left() * exact.rho_star_right()));
    m.metrics["contact_position"] = xc_num;
    m.metrics["contact_offset"] = std::abs(xc_num - x_c) / (x_c - c.x0);
    const auto star_l = exact.sample(0.5 * (x_tail + x_c), t), star_r = exact.sample(0.5 * (x_c + x_s), t);
    double u_over = 0.0, rho_under = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = p.pos[i][0];
      if (!mask[i] || x < x_tail || x > x_s - support * p.h[i]) continue;
      u_over = std::max(u_over, p.u[i] / std::max(star_l.u, star_r.u) - 1.0);
      rho_under = std::max(rho_under, 1.0 - p.rho[i] / std::min(star_l.rho, star_r.rho));
    }
    m.metrics["contact_u_overshoot"] = u_over;
    m.metrics["contact_rho_undershoot"] = rho_under;
  }
  if (exact.left_wave() == reference::WaveKind::kRarefaction && exact.right_wave() == reference::WaveKind::kRarefaction) {
    // The near-vacuum centre: density and temperature of the particles within 0.05 of it.
    const auto star = exact.sample(c.x0, t);
    double rho_c = 0.0, u_c = 0.0;
    long k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask[i] && std::abs(p.pos[i][0] - c.x0) < 0.05) rho_c += p.rho[i], u_c += p.u[i], ++k;
    m.metrics["centre_rho_error"] = k > 0 ? std::abs(rho_c / k / star.rho - 1.0) : NAN;
    m.metrics["centre_u_error"] = k > 0 ? std::abs(u_c / k / star.u - 1.0) : NAN;
    m.metrics["centre_particles"] = static_cast<double>(k);
  }
  m.datasets["ReferenceDensity"] = rho_ref;
  return m;
}

// A run states its case's gamma, end time and mass ratio itself, so no default moves it.
RunSpec run(const std::string& cs, long nx, std::vector<std::string> more = {}, const std::string& suffix = "") {
  const Case c = case_named(cs);
  RunSpec r{cs + "_n" + std::to_string(nx) + suffix, cs, static_cast<double>(nx),
            {"case=" + cs, "nx=" + std::to_string(nx), "gamma=" + ParamSet::value_text(c.gamma), "t_end=" + ParamSet::value_text(c.t_end),
             "mass_ratio=" + ParamSet::value_text(c.mass_ratio)}};
  r.overrides.insert(r.overrides.end(), more.begin(), more.end());
  return r;
}

// Beside each case's default run, what an ingredient buys, as runs kept to fail (their checks must
// fail): LeBlanc without artificial conductivity (the contact's energy spike), and Toro's test 3 with
// individual timesteps without the limiter (Saitoh & Makino 2009: the shock runs into particles
// asleep on the cold gas's long steps), beside the same with the limiter.
std::vector<RunSpec> runs(Tier t) {
  RunSpec no_cond = run("leblanc", 500, {"alpha_u=0"}, "_nocond");
  RunSpec its = run("toro3", 400, {"individual_timesteps=true"}, "_its");
  RunSpec its_nolim = run("toro3", 400, {"individual_timesteps=true", "timestep_limiter=false"}, "_its_nolimiter");
  no_cond.variant = "leblanc_no_conductivity", its.variant = "toro3_individual",
  its_nolim.variant = "toro3_individual_no_limiter";
  no_cond.expect_failure = its_nolim.expect_failure = true;
  // Toro's test 3 in 2D and 3D: a tube 10 spacings across (8000 particles at 400 in 2D).
  auto tube = [](int dim, long nx) {
    RunSpec r = run("toro3", nx, {"dim=" + std::to_string(dim)}, "_d" + std::to_string(dim));
    r.variant = "toro3_" + std::to_string(dim) + "d";
    return r;
  };
  std::vector<RunSpec> v{run("leblanc", 500),           no_cond, run("toro3", 400), its, its_nolim,
                         run("double_rarefaction", 400), run("double_rarefaction", 800), tube(2, 200), tube(3, 40)};
  if (t != Tier::smoke) {
    v.push_back(run("leblanc", 1000));
    v.push_back(run("toro3", 800));
    v.push_back(run("double_rarefaction", 1600));
    v.push_back(tube(2, 400));
    v.push_back(tube(3, 80));
  }
  if (t == Tier::full) {
    v.push_back(run("leblanc", 2000));
    v.push_back(run("leblanc", 4000));
    v.push_back(run("toro3", 1600));
    v.push_back(run("double_rarefaction", 3200));
    v.push_back(tube(2, 800));
    v.push_back(tube(3, 160));
    // The 123 problem's near-vacuum centre needs h of 6.8 spacings in 2D: a tube 41 across.
    RunSpec wide = run("double_rarefaction", 200, {"dim=2", "ny=41"}, "_d2");
    wide.variant = "double_rarefaction_2d";
    v.push_back(wide);
  }
  return v;
}

}  // namespace

APRSPH_PROBLEM(riemann_extreme) {
  Problem p;
  p.name = "riemann_extreme";
  p.summary = "extreme Riemann problems: LeBlanc (rho 1e3, p 1e9 ratios), Toro's test 3 (also 2D, 3D), the 123 near-vacuum";
  p.dims = {1, 2, 3};
  p.declare = declare;
  p.dimension_defaults = case_defaults;
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    const Layout l = layout(ps, case_named(ps.text("case")));
    return static_cast<double>(l.n_l + l.n_r) * rows_across(ps, dim);
  };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  p.convergence = {{"order_rho_l1_toro3", "rho_l1", "toro3"}, {"order_rho_l1_double_rarefaction", "rho_l1", "double_rarefaction"}};
  const std::vector<Tier> all{Tier::smoke, Tier::standard, Tier::full};
  const std::string sym = "break_symmetry", self = "density_no_self", norm = "kernel_norm";
  // Bounds are measured values (deterministic runs: the same bits with any thread count) plus the
  // stated headroom; a defect is claimed where it crosses the bound by 1.5x or more.
  p.checks = {
      {"shock_leblanc", "shock_offset", "leblanc_n500", CheckKind::below, 0.012, 0.0, all,
       "LeBlanc's shock position against the exact 7.975 at t = 6, as a fraction of its travel: measured 7.2e-3 "
       "(0.036 ahead at 500 particles on the left, mass ratio 100), bound +66%; a 5% kernel-gradient error "
       "gives 2.6e-2, a density sum without the self term 2.5e-2, an asymmetric force loses the shock",
       {norm, self, sym}},
      {"log_rho_l1_leblanc", "log_rho_l1", "leblanc_n500", CheckKind::below, 0.019, 0.0, all,
       "L1 of log10(rho / rho_exact) over the tube, the fair norm across three decades of density: measured "
       "1.59e-2, bound +20%; an asymmetric force gives 0.20, no self term 0.19",
       {sym, self}},
      {"contact_u_leblanc", "contact_u_overshoot", "leblanc_n500", CheckKind::below, 0.08, 0.0, all,
       "largest u over the star region's exact u (the hotter side), the energy spike SPH makes at a contact: "
       "measured 5.3% with conductivity, bound +50%; without conductivity (leblanc_n500_nocond, kept to fail) "
       "30% (as with the conductivity_off defect), and mass ratios 10 and 1000 (equal spacing) give 72% and "
       "8.3%, which is why 100 is the default",
       {"conductivity_off"}},
      {"contact_u_leblanc_nocond", "contact_u_overshoot", "leblanc_n500_nocond", CheckKind::below, 0.08, 0.0, all,
       "the same bound on the run without artificial conductivity (Price 2008): it must fail, as it does at 30%",
       {}},
      {"energy_leblanc", "energy_drift_max", "leblanc_n500", CheckKind::conservation_bound, 1e-4, 0.0, all,
       "total energy, largest over the run: measured 2.6e-5 (leapfrog error; the walls do no work), bound "
       "about 4x; an asymmetric force gives 7.5e-2, no self term 9.2e-4",
       {sym, self}},
      {"shock_toro3", "shock_offset", "toro3_n400", CheckKind::below, 1e-3, 0.0, all,
       "Toro's test 3 shock position at t = 0.012 as a fraction of its travel (0.282): measured 1.7e-4 (3.1e-5 "
       "at 800), bound 1e-3; a 5% kernel-gradient error gives 2.8e-2, no self term 3.2e-3, an asymmetric force "
       "loses the shock",
       {norm, self, sym}},
      {"rho_l1_toro3", "rho_l1", "toro3_n400", CheckKind::below, 0.058, 0.0, all,
       "particle-mean L1(rho): measured 4.71e-2 (2.83e-2 at 800; the thin shell between contact and shock, "
       "rho 6, is 0.05 wide), bound +23%; a 5% kernel-gradient error gives 0.32, an asymmetric force 0.48, no "
       "self term 0.82",
       {norm, sym, self}},
      {"energy_toro3", "energy_drift_max", "toro3_n400", CheckKind::conservation_bound, 1e-4, 0.0, all,
       "total energy, largest over the run: measured 3.1e-5, bound about 3x; no self term gives 7.3e-4",
       {self}},
      {"shock_toro3_individual", "shock_offset", "toro3_n400_its", CheckKind::below, 1.5e-3, 0.0, all,
       "the shock with individual timesteps and the limiter: measured 7.5e-4 at 0.28x the global run's "
       "particle updates, bound 2x; a limiter that wakes no sleeping neighbour loses the shock as no limiter does",
       {"limiter_no_wake"}},
      {"shock_toro3_no_limiter", "shock_offset", "toro3_n400_its_nolimiter", CheckKind::below, 1.5e-3, 0.0, all,
       "the same bound without the timestep limiter (kept to fail): the shock runs into sleeping cold gas and "
       "lands 92% of its travel off",
       {}},
      invariant_check("bins", "toro3_n400_its", all,
                      "the limiter's promise (each neighbour within 2 bins), audited as in sedov_blast across a "
                      "hot gas whose steps are 300x shorter than the cold gas's: 0 violations",
                      {"limiter_slack", "limiter_no_wake"}),
      {"shock_toro3_d2", "shock_offset", "toro3_n200_d2", CheckKind::below, 4.4e-3, 0.0, all,
       "Toro's test 3 in a 2D tube 10 spacings across, 200 on the left: the shock (the tube's column-mean "
       "density) 2.9e-3 of its travel off, bound 1.5x; a 5% kernel-gradient error gives 3.0e-2, an asymmetric "
       "force loses the shock",
       {norm, sym}},
      {"rho_l1_toro3_d2", "rho_l1", "toro3_n200_d2", CheckKind::below, 0.22, 0.0, all,
       "2D particle-mean L1(rho): measured 0.181 (1D at 200 spacings: the shell between contact and shock is 10 "
       "wide), bound 1.22x; a 5% kernel-gradient error gives 0.394, no self term 0.585, an asymmetric force 0.480",
       {norm, self, sym}},
      {"energy_toro3_d2", "energy_drift_max", "toro3_n200_d2", CheckKind::conservation_bound, 1.5e-5, 0.0, all,
       "2D total energy, largest over the run: measured 4.4e-6, bound 3.4x; no self term gives 4.0e-5", {self}},
      {"shock_toro3_d3", "shock_offset", "toro3_n40_d3", CheckKind::below, 0.042, 0.0, all,
       "3D tube, 40 spacings on the left (16000 particles at 80: 0.027): measured 3.2e-2, bound 1.3x; a 5% "
       "kernel-gradient error gives 5.5e-2, an asymmetric force loses the shock",
       {norm, sym}},
      {"rho_l1_toro3_d3", "rho_l1", "toro3_n40_d3", CheckKind::near_baseline, 0.08, 0.6177, all,
       "3D L1(rho): measured 0.6177 (the shell is 2 spacings wide here); within 8%, both ways: a 5% "
       "kernel-gradient error gives +22%, no self term +19%, an asymmetric force -15%",
       {norm, self, sym}},
      {"energy_toro3_d3", "energy_drift_max", "toro3_n40_d3", CheckKind::conservation_bound, 3e-4, 0.0, all,
       "3D total energy: measured 2.14e-4, bound 1.4x; a 5% kernel-gradient error gives 4.8e-4", {norm}},
      {"rho_l1_123", "rho_l1", "double_rarefaction_n400", CheckKind::below, 0.005, 0.0, all,
       "the 123 problem's L1(rho): measured 4.06e-3 (2.33e-3 at 800), bound +23%; a 5% kernel-gradient error "
       "gives 8.7e-3, an asymmetric force 3.1e-2, no self term 0.26",
       {norm, sym, self}},
      {"order_123", "order_rho_l1_double_rarefaction", "", CheckKind::order_at_least, 0.6, 0.0, all,
       "the 123 problem has no shock, only the rarefactions' kinks, so L1(rho) converges at about first order: "
       "measured 0.80 from 400 to 800 (0.73 for Toro's test 3); no self term gives 0.0, a 5% kernel-gradient "
       "error 0.29",
       {self, norm}},
      {"centre_rho_123", "centre_rho_error", "double_rarefaction_n400", CheckKind::below, 0.16, 0.0, all,
       "mean density within 0.05 of the near-vacuum centre against rho* = 0.0219: measured +13.6% (3.3% at "
       "800; two particles are left there at 400), bound +18%; an asymmetric force gives 109%",
       {sym}},
      {"energy_123", "energy_drift_max", "double_rarefaction_n400", CheckKind::conservation_bound, 2e-5, 0.0, all,
       "total energy with open ends, largest over the run: measured 5.9e-6, bound about 3x; an asymmetric "
       "force gives 1.8e-2",
       {sym}},
  };
  return p;
}
