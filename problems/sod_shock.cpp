// Sod shock tube (Sod 1978, J. Comp. Phys. 27, 1): a shock, a contact and a rarefaction from one
// discontinuity, judged against the exact Riemann solution (Toro 2009, ch. 4). SPH is known to
// smear the contact, to show a pressure blip there without artificial conductivity (Price 2008),
// and to ring behind the shock when viscosity is too weak. Setup as Phantom's shock tube: equal
// particle masses, close-packed lattices with spacings in the ratio (rho_l/rho_r)^(1/d), fixed
// wall particles at both x ends, periodic in y and z (Price et al. 2018, PASA 35, e031, sec. 5.1).
// The APR comparison puts a fixed refinement zone (one level, centre x = 0.1, radius 0.15) where
// the shock starts, the rarefaction tail settles and the contact ends up, and runs it beside
// uniform tubes at the coarse and at the fine spacing (2x finer, 2^d more particles): the errors
// over the tube and inside the zone against the cost tell whether APR buys the fine accuracy
// where it is wanted for less (the target: in-zone error within 10% of the fine run).
// In 3D the zone is wider than the periodic tube, so it is a slab across it (see runs()).
// With boundary = periodic the tube has no walls and is periodic in x too: the left state fills
// [-0.5, 0), the right [0, 0.5), so a second, mirrored Sod problem starts at x = +-0.5; the exact
// solution is the nearer interface's until the two shocks meet at t = 0.25 / v_shock (0.143 for
// Sod's states). Used by galilean_invariance, where every particle crosses the x edges.
#include <cmath>

#include "reference/analytic/riemann.hpp"
#include "verification/metrics/norms.hpp"
#include "verification/problem.hpp"
#include "verification/setup/alpha_start.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/lattice.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

struct SodParams {
  double rho_l, p_l, rho_r, p_r, x0;
  long nx;
  bool close_packed;
  static SodParams from(const ParamSet& p) {
    return {p.real("rho_l"), p.real("p_l"), p.real("rho_r"), p.real("p_r"), 0.0, p.integer("nx"),
            p.text("layout") == "closepacked"};
  }
};

void declare(ParamSet& p) {
  p.declare("rho_l", 1.0, "left density", ParamSet::greater_than(0.0));
  p.declare("p_l", 1.0, "left pressure", ParamSet::greater_than(0.0));
  p.declare("rho_r", 0.125, "right density", ParamSet::greater_than(0.0));
  p.declare("p_r", 0.1, "right pressure", ParamSet::greater_than(0.0));
  p.declare("nx", 128L, "particles across the left half in x", ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("layout", std::string("closepacked"), "lattice in 2D/3D", ParamSet::one_of({"closepacked", "cubic"}));
  declare_alpha_start(p);
  p.declare("boundary", std::string("walls"), "x ends: fixed walls, or periodic (a second interface at x = +-0.5)",
            ParamSet::one_of({"walls", "periodic"}));
  p.set_default("gamma", 1.4);
  p.set_default("t_end", 0.2);
  p.set_default("n_snapshots", 0L);
  // Off by default; the zone geometry also defines the in-zone errors of the uniform runs.
  declare_apr_params(p, 0, 0.15, 0.1);
}

// Rows across y and z on the left: Phantom's 128 x 24 x 24 aspect, a multiple of 4 (so the
// alternating rows stay periodic on both sides), and wide enough that the periodic width exceeds
// 2.5 kernel radii of the coarse right-hand particles.
long transverse_count(long nx, double support, double h_fact, double ratio, double row_factor) {
  const long aspect = 4 * std::lround(nx * 3.0 / 64.0);
  const long min_rows = static_cast<long>(std::ceil(2.5 * support * h_fact * ratio / row_factor / 4.0)) * 4;
  return std::max({4L, aspect, min_rows});
}

long even_round(double x) { return std::max(2L, 2 * std::lround(0.5 * x)); }

// The two lattices of the tube: counts and spacings per axis, the periodic widths and the mass.
template <int D>
struct SodLattice {
  std::array<int, D> n_l, n_r;
  Vec<D> sp_l, sp_r, width;
  double m;
};

template <int D>
SodLattice<D> sod_lattice(const SodParams& s, double support, double h_fact) {
  SodLattice<D> t;
  const double dx_l = 0.5 / s.nx;
  const double ratio = std::pow(s.rho_l / s.rho_r, 1.0 / D);  // spacing ratio for equal masses
  t.sp_l = regular_spacing<D>(dx_l, s.close_packed);
  const long nt = transverse_count(s.nx, support, h_fact, ratio, D > 1 ? t.sp_l[D > 1 ? 1 : 0] / dx_l : 1.0);
  t.width = Vec<D>::Ones();
  for (int k = 1; k < D; ++k) t.width[k] = nt * t.sp_l[k];
  // Left: regular lattice. Right: as many rows as fit the periodic width at about `ratio` times
  // the spacing (even, for the alternating rows), then the x spacing that gives rho_r exactly
  // with the same particle mass.
  t.n_l.fill(static_cast<int>(nt));
  t.n_l[0] = static_cast<int>(s.nx);
  t.sp_r = t.sp_l;
  double cross_r = 1.0;
  for (int k = 1; k < D; ++k) {
    t.n_r[k] = static_cast<int>(even_round(nt / ratio));
    t.sp_r[k] = t.width[k] / t.n_r[k];
    cross_r *= t.sp_r[k];
  }
  double vol_cell_l = 1.0;
  for (int k = 0; k < D; ++k) vol_cell_l *= t.sp_l[k];
  t.m = s.rho_l * vol_cell_l;
  t.n_r[0] = static_cast<int>(std::max(1L, std::lround(0.5 * s.rho_r * cross_r / t.m)));
  t.sp_r[0] = 0.5 / t.n_r[0];
  return t;
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const SodParams s = SodParams::from(ps);
  const double gamma = ps.real("gamma");
  const double support = kernels::support_radius(sim.hydro.kernel);
  const SodLattice<D> t = sod_lattice<D>(s, support, sim.hydro.h_fact);
  sim.box.lo = Vec<D>::Zero();
  sim.box.lo[0] = -0.5;
  sim.box.hi[0] = 0.5;
  const bool periodic = ps.text("boundary") == "periodic";
  sim.box.periodic[0] = periodic;
  for (int k = 1; k < D; ++k) {
    sim.box.hi[k] = t.width[k];
    sim.box.periodic[k] = true;
  }
  add_apr_module(ps, sim);
  if (!fresh) return;
  const double m = t.m;
  const double alpha0 = alpha_start(ps, sim.hydro);
  auto add_side = [&](double lo_x, const std::array<int, D>& n, const Vec<D>& sp, double rho, double p) {
    Vec<D> lo = sim.box.lo;
    lo[0] = lo_x;
    const double h = sim.hydro.h_fact * std::pow(m / rho, 1.0 / D);
    const double u = p / ((gamma - 1.0) * rho);
    const double wall = support * h;  // one kernel radius of fixed particles at each end
    lattice_points<D>(lo, n, sp, s.close_packed, [&](const Vec<D>& x) {
      const bool fixed = !periodic && (x[0] < sim.box.lo[0] + wall || x[0] > sim.box.hi[0] - wall);
      sim.particles.append(x, Vec<D>::Zero(), m, h, u, fixed);
      sim.particles.alpha.back() = alpha0;
    });
  };
  add_side(-0.5, t.n_l, t.sp_l, s.rho_l, s.p_l);
  add_side(0.0, t.n_r, t.sp_r, s.rho_r, s.p_r);
}

// Both lattices, and with APR the zone refined to its finest level (apr_count_bound).
template <int D>
double particle_estimate(const ParamSet& ps) {
  const SodParams s = SodParams::from(ps);
  const double support = kernels::support_radius(kernels::parse_kernel(ps.text("kernel")));
  const SodLattice<D> t = sod_lattice<D>(s, support, ps.real("h_fact"));
  double n_l = 1.0, n_r = 1.0, cross = 1.0;
  for (int k = 0; k < D; ++k) n_l *= t.n_l[k], n_r *= t.n_r[k];
  for (int k = 1; k < D; ++k) cross *= t.width[k];
  std::vector<double> lengths{1.0};
  for (int k = 1; k < D; ++k) lengths.push_back(t.width[k]);
  return apr_count_bound(ps, n_l + n_r, n_l / (0.5 * cross), lengths);
}

// The exact solution at x: the tube's, or in the periodic tube the nearer interface's (the one at
// x = +-0.5 is the tube mirrored, right state inside; valid until the waves of the two meet).
reference::RiemannSample sample_exact(const reference::RiemannSolution& exact, bool periodic, double x, double t) {
  if (!periodic || std::abs(x) < 0.25) return exact.sample(x, t);
  reference::RiemannSample m = exact.sample(x > 0.0 ? 0.5 - x : -0.5 - x, t);
  m.v = -m.v;
  return m;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const SodParams s = SodParams::from(ps);
  const reference::RiemannSolution exact({s.rho_l, 0.0, s.p_l}, {s.rho_r, 0.0, s.p_r}, ps.real("gamma"), s.x0);
  const bool periodic = ps.text("boundary") == "periodic";
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  std::vector<double> rho(n), rho_ref(n), vx(n), vx_ref(n), pr(n), pr_ref(n), u(n), u_ref(n), mass(n);
  std::vector<char> mask(n), zone(n);
  const Vec<D> centre = apr_centre_at<D>(ps, sim.box, sim.time);
  const double radius = ps.real("apr.radius");
  // Pressure blip at the contact: largest |p / p* - 1| within 2 h of it (Price 2008: without
  // conductivity SPH keeps a pressure spike where the density jumps).
  const double x_contact = s.x0 + exact.v_star() * sim.time;
  double p_blip = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ex = sample_exact(exact, periodic, p.pos[i][0], sim.time);
    rho[i] = p.rho[i];
    rho_ref[i] = ex.rho;
    vx[i] = p.vel[i][0];
    vx_ref[i] = ex.v;
    pr[i] = sim.hydro.eos.pressure(p.rho[i], p.u[i]);
    pr_ref[i] = ex.p;
    u[i] = p.u[i];
    u_ref[i] = ex.u;
    mass[i] = p.mass[i];
    mask[i] = !p.fixed[i];
    zone[i] = mask[i] && sim.box.separation(p.pos[i], centre).norm() < radius;
    if (mask[i] && std::abs(p.pos[i][0] - x_contact) <= 2.0 * p.h[i])
      p_blip = std::max(p_blip, std::abs(pr[i] / exact.p_star() - 1.0));
  }
  Measurement m;
  m.metrics["rho_l1"] = error_norms(rho, rho_ref, mask).l1;
  m.metrics["rho_l1_mass"] = error_norms(rho, rho_ref, mask, mass).l1;
  m.metrics["rho_linf"] = error_norms(rho, rho_ref, mask).linf;
  m.metrics["v_l1"] = error_norms(vx, vx_ref, mask).l1;
  m.metrics["p_l1"] = error_norms(pr, pr_ref, mask).l1;
  m.metrics["u_l1"] = error_norms(u, u_ref, mask).l1;
  m.metrics["rho_l1_zone"] = error_norms(rho, rho_ref, zone).l1;
  m.metrics["v_l1_zone"] = error_norms(vx, vx_ref, zone).l1;
  m.metrics["p_l1_zone"] = error_norms(pr, pr_ref, zone).l1;
  m.metrics["u_l1_zone"] = error_norms(u, u_ref, zone).l1;
  // Outside the zone: where APR must not do worse than the coarse tube it is built on.
  for (std::size_t i = 0; i < n; ++i) zone[i] = mask[i] && !zone[i];
  m.metrics["rho_l1_outside"] = error_norms(rho, rho_ref, zone).l1;
  m.metrics["v_l1_outside"] = error_norms(vx, vx_ref, zone).l1;
  m.metrics["p_blip_contact"] = p_blip;
  // The two figures Phantom's APR tube is quoted by (issue 6): velocity noise in gas that should
  // be at rest (v_rms ~ 1.2e-2 there), and single particles near the zone boundary (up to ~25% off
  // the exact density). "At rest" and "smooth" need the exact solution to be flat within 3 h on
  // both sides (v = 0, resp. rho within 1%), so the fronts' own smearing is not counted.
  // v_rms_rest_zone counts only the gas at rest inside the zone: none in the Sod runs at t = 0.2
  // (the rarefaction head and the shock have left the zone), all of the zone in the tube at rest
  // (d3_rest_*), where the split's own noise shows.
  double v2_rest = 0.0, v2_rest_zone = 0.0, rho_dev_boundary = 0.0;
  long n_rest = 0, n_rest_zone = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask[i]) continue;
    const double x = p.pos[i][0], reach = 3.0 * p.h[i];
    const auto lo = sample_exact(exact, periodic, x - reach, sim.time);
    const auto hi = sample_exact(exact, periodic, x + reach, sim.time);
    const double r = sim.box.separation(p.pos[i], centre).norm();
    if (vx_ref[i] == 0.0 && lo.v == 0.0 && hi.v == 0.0) {
      v2_rest += p.vel[i].squaredNorm(), ++n_rest;
      if (r < radius) v2_rest_zone += p.vel[i].squaredNorm(), ++n_rest_zone;
    }
    const bool smooth = std::abs(lo.rho / rho_ref[i] - 1.0) < 0.01 && std::abs(hi.rho / rho_ref[i] - 1.0) < 0.01;
    if (smooth && std::abs(r - radius) <= 2.0 * p.h[i])
      rho_dev_boundary = std::max(rho_dev_boundary, std::abs(rho[i] / rho_ref[i] - 1.0));
  }
  m.metrics["v_rms_rest"] = n_rest > 0 ? std::sqrt(v2_rest / static_cast<double>(n_rest)) : 0.0;
  m.metrics["v_rms_rest_zone"] = n_rest_zone > 0 ? std::sqrt(v2_rest_zone / static_cast<double>(n_rest_zone)) : 0.0;
  m.metrics["rho_dev_max_boundary"] = rho_dev_boundary;
  m.datasets["ReferenceDensity"] = rho_ref;
  m.datasets["ReferenceVelocityX"] = vx_ref;
  m.rechecks.push_back({"rho_l1", "mean_abs_diff", "Density", "ReferenceDensity", 1.0, true});
  return m;
}

RunSpec run(const std::string& label, long dim, long nx) {
  const std::string variant = "uniform_" + std::to_string(dim) + "d";
  return {label, variant, static_cast<double>(nx), {"dim=" + std::to_string(dim), "nx=" + std::to_string(nx)}};
}

// Phantom's own 3D shock-tube setup (gamma = 5/3, 128 x 24 x 24 left, 64 x 12 x 12 right, 82,944
// particles) with its two usual kernels, for the side-by-side comparison in the full tier.
std::vector<std::string> phantom_settings(const std::string& kernel, double h_fact) {
  return {"gamma=1.6666666666666667", "kernel=" + kernel, "h_fact=" + std::to_string(h_fact)};
}

RunSpec phantom(const std::string& kernel, double h_fact) {
  RunSpec r = run("d3_phantom_" + kernel, 3, 128);
  r.variant = "phantom_setup_3d_" + kernel;
  for (const auto& o : phantom_settings(kernel, h_fact)) r.overrides.push_back(o);
  return r;
}

// Phantom's setup with Wendland C2 (as phantom("wendland2", 1.3)) at nx, with `levels` APR levels
// and further overrides.
RunSpec phantom_c2(const std::string& label, const std::string& variant, long nx, long levels,
                   const std::vector<std::string>& more = {}) {
  RunSpec r = run(label, 3, nx);
  r.variant = variant;
  for (const auto& o : phantom_settings("wendland2", 1.3)) r.overrides.push_back(o);
  if (levels > 0) r.overrides.push_back("apr.levels=" + std::to_string(levels));
  r.overrides.insert(r.overrides.end(), more.begin(), more.end());
  return r;
}

// The APR comparison at coarse spacing nx: uniform coarse (nx), uniform fine (2 nx) and APR
// (nx, one level in the zone), variants named so that the report's error-against-run-time plots
// show them side by side, plus APR with individual timesteps (1D at 256: 22% fewer updates than
// the global APR run but no wall-time gain at this size, and the contact blip doubles to 2.3%, so
// global steps stay the tube's default).
std::vector<RunSpec> apr_comparison(long dim, long nx) {
  const std::string d = "d" + std::to_string(dim) + "_";
  RunSpec coarse = run(d + "coarse_n" + std::to_string(nx), dim, nx);
  RunSpec fine = run(d + "fine_n" + std::to_string(2 * nx), dim, 2 * nx);
  RunSpec apr = run(d + "apr_n" + std::to_string(nx), dim, nx);
  coarse.variant = "uniform_coarse", fine.variant = "uniform_fine", apr.variant = "apr";
  apr.overrides.push_back("apr.levels=1");
  RunSpec apr_its = apr;
  apr_its.label += "_its";
  apr_its.variant = "apr_individual";
  apr_its.overrides.push_back("individual_timesteps=true");
  return {coarse, fine, apr, apr_its};
}

// 3D APR comparisons, all in Phantom's setup with Wendland C2. The zone is wider than the
// periodic tube (16 rows of the left lattice across up to nx = 64, 24 at 128), so with its periodic
// images it is a slab across the tube whose caps bulge by R - sqrt(R^2 - w^2), w the half-diagonal
// of the cross-section (AprConfig::validate); "covered" below is where the slab spans the whole
// cross-section. Zone errors of the uniform runs use the same geometry. Up to nx = 64 the tube keeps
// its 16 rows, so the fine run of nx = 32 is a tube half as wide with only twice the particles.
// - Wide zone, centre 0.05 and radius 0.25, for the nx = 32 tube (0.22 x 0.20, w = 0.149), where
//   1D's radius 0.15 would cover the cross-section only within 0.019 of the centre: covered for x
//   in [-0.15, 0.25] ([-0.19, 0.29] in the fine tube), [-0.20, 0.30] on the axis; the shock leaves
//   at t = 0.14-0.16, the contact and the rarefaction tail stay in, the rarefaction head leaves by
//   t = 0.16. Uniform 32 and APR 32 (4 and 11 s on 2 cores) from the smoke tier on, uniform 64 (the
//   fine run, 17 s) from standard.
// - 1D's zone (centre 0.1, radius 0.15, the defaults) in the full tier: covered for x in
//   [-0.03, 0.23] at nx = 64 (w = 0.074) and [-0.04, 0.24] at 128 (w = 0.056). Uniform 64, APR 64,
//   Phantom's own tube (d3_phantom_wendland2, the fine run of APR 64), APR 128 (the issue's
//   configuration), and APR 128 with the previous defaults (number-density h). The fine run of APR 128 (nx = 256,
//   663,552 particles) is left out: 16x the updates of uniform 128, 31 min on one core. Measured
//   once (`aprsph --threads 1 run sod_shock --set dim=3 --set nx=256 --set gamma=1.6666666666666667
//   --set kernel=wendland2 --set h_fact=1.3`): zone L1(rho) 6.82e-3, L1(v) 4.24e-3, outside
//   6.08e-3 and 5.88e-3, 522 steps, 3.46e8 particle updates (APR 128: 3.02e7).
// In-zone velocity (APR 128: L1 1.45e-2 against the coarse tube's 6.70e-3, as Phantom's, which
// doubles): the split children's arrangement relaxes into velocity noise that the viscosity switch
// does not damp. The tube at rest (d3_rest_*, nx 64) shows it alone: v_rms 1.64e-2 over the tube,
// 2.39e-2 in the zone with Wendland C2 at h_fact 1.3 (nx 128: 1.53e-2 over the tube, so it does not
// fall with resolution), 8.5e-3 and 1.24e-2 with the quintic at h_fact 1.0, against 3.5e-4 without
// APR. Measured without effect on it (nx 32, mostly with the whole tube split): 50 relaxation
// iterations without the gradient limit (density scatter after the split 2.3 -> 0.44%, velocity
// noise 0.032 -> 0.026), separations 0.35-0.5 r_nn, the h ramp off, alpha = alpha_max throughout,
// damping the children's velocities for 0.1 (the noise comes back within 0.03 once it stops), and
// choosing each split's direction towards the gaps of its neighbourhood (worse: 0.045). Only every
// parent split along the lattice's stacking axis z stays quiet (v 0.002; along y the crystal melts
// to 0.024), but in the Phantom-setup Sod the zone's gas is split as it flows in, and there z is
// worse (L1(v) in the zone 1.75e-2 against 1.61e-2 at nx 64).
std::vector<RunSpec> apr_comparison_3d(Tier t) {
  const std::vector<std::string> wide{"apr.centre_x=0.05", "apr.radius=0.25"};
  // The previous defaults (number-density h, no ramp, no child relaxation), for comparison.
  const std::vector<std::string> numberh{"apr.h_ramp=0", "number_density_h=true", "apr.relax_iterations=0"};
  std::vector<RunSpec> v{phantom_c2("d3_wide_coarse_n32", "uniform_3d_wide", 32, 0, wide),
                         phantom_c2("d3_wide_apr_n32", "apr_3d_wide", 32, 1, wide)};
  if (t == Tier::smoke) return v;
  v.push_back(phantom_c2("d3_wide_fine_n64", "uniform_3d_wide", 64, 0, wide));
  if (t == Tier::standard) return v;
  v.push_back(phantom_c2("d3_phantom_wendland2_n64", "phantom_setup_3d_wendland2", 64, 0));
  v.push_back(phantom_c2("d3_phantom_wendland2_apr_n64", "apr_3d_phantom", 64, 1));
  v.push_back(phantom_c2("d3_phantom_wendland2_apr", "apr_3d_phantom", 128, 1));
  v.push_back(phantom_c2("d3_phantom_wendland2_apr_numberh", "apr_3d_phantom_numberh", 128, 1, numberh));
  // The same tube with both states equal (all gas at rest) and the same zone: what the split alone
  // stirs up, measured where the Sod runs cannot (their gas at rest at t = 0.2 lies outside the
  // zone). Uniform, APR with Wendland C2 at h_fact 1.3, and APR with the quintic at h_fact 1.0.
  const std::vector<std::string> rest{"rho_r=1", "p_r=1"};
  v.push_back(phantom_c2("d3_rest_n64", "rest_3d_uniform", 64, 0, rest));
  v.push_back(phantom_c2("d3_rest_apr_n64", "rest_3d_apr", 64, 1, rest));
  RunSpec q = phantom_c2("d3_rest_apr_n64_quintic", "rest_3d_apr_quintic", 64, 1, rest);
  for (const auto& o : phantom_settings("quintic", 1.0)) q.overrides.push_back(o);  // later settings win
  v.push_back(q);
  return v;
}

std::vector<RunSpec> uniform_runs(Tier t) {
  switch (t) {
    case Tier::smoke: return {run("d1_n256", 1, 256), run("d1_n512", 1, 512), run("d3_n32", 3, 32)};
    case Tier::standard:
      return {run("d1_n256", 1, 256), run("d1_n512", 1, 512), run("d1_n1024", 1, 1024), run("d3_n32", 3, 32),
              run("d3_n64", 3, 64)};
    case Tier::full:
      return {run("d1_n256", 1, 256), run("d1_n512", 1, 512), run("d1_n1024", 1, 1024), run("d1_n2048", 1, 2048),
              run("d3_n32", 3, 32), run("d3_n64", 3, 64), run("d3_n128", 3, 128), phantom("quintic", 1.0),
              phantom("wendland2", 1.3)};
  }
  return {};
}

std::vector<RunSpec> runs(Tier t) {
  std::vector<RunSpec> v = uniform_runs(t);
  auto add = [&v](const std::vector<RunSpec>& more) { v.insert(v.end(), more.begin(), more.end()); };
  add(apr_comparison(1, 256));
  // 3D: a zone wider than the periodic tube is a slab across it (its periodic images overlap).
  add(apr_comparison_3d(t));
  if (t == Tier::full) {
    add(apr_comparison(1, 512));
    // The 1D comparison at 256 with a viscosity floor alpha_min = 0.3 everywhere, which damps the
    // odd-even noise made where the rarefaction crosses the zone's edge (see v_l1_zone_apr_1d).
    for (RunSpec r : apr_comparison(1, 256)) {
      if (r.variant == "apr_individual") continue;
      r.label += "_amin03";
      r.variant += "_amin03";
      r.overrides.push_back("alpha_min=0.3");
      v.push_back(r);
    }
  }
  return v;
}

}  // namespace

APRSPH_PROBLEM(sod_shock) {
  Problem p;
  p.name = "sod_shock";
  p.summary = "Sod shock tube against the exact Riemann solution (1D/2D/3D, fixed walls)";
  p.declare = declare;
  // 3D: nx 64 (2.9e4 particles, 62 CPU seconds, 76 s wall on two threads of a loaded 2-core
  // machine); the 128 of 1D/2D (8.3e4 particles, 263 CPU seconds, 400 s wall) is `--set nx=128` away.
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("nx", 64L);
  };
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    return dim == 1 ? particle_estimate<1>(ps) : dim == 2 ? particle_estimate<2>(ps) : particle_estimate<3>(ps);
  };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); },
         [](const ParamSet& ps, const auto& sim) { return apr_zone_info(ps, sim); });
  p.runs = runs;
  p.convergence = {{"order_rho_l1_1d", "rho_l1", "uniform_1d"}};
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  p.checks = {
      {"rho_l1_1d_n512", "rho_l1", "d1_n512", CheckKind::below, 3.5e-3, 0.0, st,
       "particle-mean L1 density error at t = 0.2 against the exact Riemann solution: measured 2.83e-3, bound "
       "+25%; a 5% kernel-gradient error gives 6.8e-3",
       {"kernel_norm", "break_symmetry"}},
      {"v_l1_1d_n512", "v_l1", "d1_n512", CheckKind::below, 6e-3, 0.0, st,
       "L1 velocity error: measured 4.7e-3, bound +28%; a 5% kernel-gradient error gives 1.8e-2",
       {"kernel_norm", "break_symmetry"}},
      {"order_1d", "order_rho_l1_1d", "", CheckKind::order_at_least, 0.7, 0.0, st,
       "L1 errors of flows with discontinuities converge at first order at best (LeVeque 2002, sec. 8.7); "
       "measured 0.88 from 256 to 512",
       {"kernel_norm", "break_symmetry"}},
      {"v_l1_3d_n32", "v_l1", "d3_n32", CheckKind::below, 0.023, 0.0, st,
       "3D close-packed tube, 32 across the left half: measured 2.02e-2, bound +14% (deterministic run, same "
       "bits on every machine with this build); an asymmetric force gives 0.24 (a 5% kernel-gradient error, "
       "2.63e-2, is caught by too thin a margin, 1.14, to claim here; the 1D tube catches it)",
       {"break_symmetry"}},
      {"energy_1d_n512", "energy_drift_max", "d1_n512", CheckKind::conservation_bound, 1e-4, 0.0, st,
       "total energy is conserved up to the leapfrog's time-stepping error (walls are fixed and do no work): "
       "largest over the run 2.5e-5 at 512 and 4.3e-5 at 256 (falls with dt); an asymmetric force gives 8.8e-2",
       {"break_symmetry"}},
      // APR against uniform coarse (256) and fine (512) tubes; zone x in [-0.05, 0.25].
      {"rho_l1_zone_apr_1d", "rho_l1_zone", "d1_apr_n256", CheckKind::below, 4.9e-3, 0.0, st,
       "in-zone L1(rho) of APR: measured 4.74e-3 with the defaults (4.99e-3 with separation-only relaxation "
       "at gradient limit 0.1, 5.20e-3 with the translation at limit 0.1, 5.80e-3 with the parent's alpha for "
       "children, 8.96e-3 with number-density h) against uniform fine 4.45e-3 and coarse 8.21e-3: 1.065x the "
       "fine run, at 0.46x its wall time and 0.36x its particle updates; bound: the issue's target, within "
       "10% of the fine run (4.45e-3 x 1.1); an asymmetric split gives 9.08e-3 (a 5% kernel-gradient error, "
       "6.75e-3, is 1.38x the bound, too thin a margin to claim)",
       {"apr_asymmetric_split", "break_symmetry"}},
      {"rho_l1_outside_apr_1d", "rho_l1_outside", "d1_apr_n256", CheckKind::below, 4.4e-3, 0.0, st,
       "L1(rho) outside the zone, where APR runs the coarse lattice: measured 3.43e-3 (3.71e-3 with "
       "number-density h) against the uniform coarse 4.40e-3; bound: the issue's 'must not degrade outside "
       "the zone', i.e. the coarse tube's value; a 5% kernel-gradient error gives 4.8e-2",
       {"kernel_norm", "break_symmetry"}},
      {"v_l1_outside_apr_1d", "v_l1_outside", "d1_apr_n256", CheckKind::below, 0.0100, 0.0, st,
       "L1(v) outside the zone: measured 8.91e-3 (9.02e-3 with separation-only relaxation, 9.09e-3 with "
       "number-density h, 1.53e-2 with mass-based h alone) against the uniform coarse 9.24e-3; bound: the "
       "coarse value +8% (noise radiated from the zone); a 5% kernel-gradient error gives 0.21. An "
       "asymmetric split gave 1.01e-2 here and now gives 9.91e-3 (the merge pairs siblings first and "
       "unwraps about the zone centre), so it is no longer claimed: the zone checks catch it",
       {"kernel_norm", "break_symmetry"}},
      {"v_l1_zone_apr_1d", "v_l1_zone", "d1_apr_n256", CheckKind::below, 0.0100, 0.0, st,
       "in-zone L1(v) of APR: measured 8.19e-3 (9.12e-3 with separation-only relaxation at gradient limit "
       "0.1, 1.45e-2 with the parent's alpha for children, 2.46e-2 with number-density h) against uniform "
       "coarse 7.13e-3 and fine 4.08e-3: APR is 15% WORSE than the coarse tube in the zone's velocity, so "
       "the issue's 'must improve inside' holds for rho, not for v. The excess is particle-to-particle "
       "(odd-even) noise, up to +-0.05 in v, made where the rarefaction carries gas through the h ramp at "
       "the zone's left edge (from t ~ 0.07) and carried into the zone; splitting at the parent's own "
       "spacing, children on the parent's velocity gradient, a viscosity floor in the ramp, Wendland C4 "
       "and other ramp widths do not remove it, a viscosity floor alpha_min 0.3 everywhere does (6.98e-3 "
       "against the coarse tube's 7.07e-3 at that floor); regression gate at measured +22%; an asymmetric "
       "split gives 2.36e-2, a 5% kernel-gradient error 1.69e-2",
       {"apr_asymmetric_split", "kernel_norm", "break_symmetry"}},
      {"p_blip_contact_apr_1d", "p_blip_contact", "d1_apr_n256", CheckKind::below, 0.019, 0.0, st,
       "largest |p/p* - 1| within 2h of the contact (inside the zone at t = 0.2): measured 1.55% with the "
       "defaults (1.94% with separation-only relaxation at gradient limit 0.1, 1.42% without the child "
       "relaxation, 1.03% with number-density h) against uniform coarse 1.77% and fine 1.08%; bound +23%; an "
       "asymmetric split gives 2.93%, an asymmetric force 34.4%",
       {"apr_asymmetric_split", "break_symmetry"}},
      {"energy_apr_1d", "energy_drift_max", "d1_apr_n256", CheckKind::conservation_bound, 7.5e-5, 0.0, st,
       "splits conserve energy exactly and merges put mu/2 |dv|^2 into heat; what is left is leapfrog error "
       "of the relaxing children: measured 5.74e-5 (6.1e-5 with separation-only relaxation, 1.97e-4 with "
       "number-density h; uniform coarse 4.3e-5); bound 1.31x (deterministic run); an asymmetric force gives "
       "8.2e-2 (an asymmetric split, 8.7e-5, is 1.16x the bound, too thin a margin to claim; the zone's "
       "density error catches it)",
       {"break_symmetry"}},
      // 3D APR in Phantom's setup at nx = 32, the wide zone (slab across the tube, covered for x in
      // [-0.15, 0.25]) against uniform coarse (32) and fine (64, standard tier) tubes. Deterministic:
      // the same bits with 1 and 2 threads.
      {"rho_l1_zone_apr_3d", "rho_l1_zone", "d3_wide_apr_n32", CheckKind::below, 0.0245, 0.0, st,
       "3D in-zone L1(rho) of APR: measured 2.14e-2 with the defaults (2.09e-2 with number-density h) "
       "against uniform coarse 2.45e-2 and fine 1.40e-2; the issue's target (within 10% of fine, 1.54e-2) is "
       "NOT met; bound: the coarse tube's value (APR must improve inside the zone); an asymmetric force "
       "gives 6.0e-2 (an asymmetric split and a 5% kernel-gradient error stay below it)",
       {"break_symmetry"}},
      {"rho_l1_outside_apr_3d", "rho_l1_outside", "d3_wide_apr_n32", CheckKind::below, 0.0094, 0.0, st,
       "3D L1(rho) outside the zone: measured 8.86e-3 with the defaults against the uniform coarse 9.37e-3 "
       "(1.08e-2 with number-density h: the h ramp made 'must not degrade outside' hold); bound: the coarse "
       "tube's value; an asymmetric force gives 4.4e-2 (an asymmetric split, 1.12e-2, and a 5% kernel-gradient "
       "error, 1.16e-2, cross it by 1.19x and 1.24x, too thin a margin to claim)",
       {"break_symmetry"}},
      {"v_l1_outside_apr_3d", "v_l1_outside", "d3_wide_apr_n32", CheckKind::below, 0.019, 0.0, st,
       "3D L1(v) outside the zone: measured 1.85e-2 with the defaults against the uniform coarse 1.90e-2 "
       "(2.00e-2 with number-density h); bound: the coarse tube's value; a 5% kernel-gradient error gives "
       "3.00e-2 (an asymmetric split, 2.20e-2, crosses it by 1.16x, too thin a margin to claim)",
       {"kernel_norm", "break_symmetry"}},
      {"energy_apr_3d", "energy_drift_max", "d3_wide_apr_n32", CheckKind::conservation_bound, 4e-4, 0.0, st,
       "3D APR total energy, largest over the run: measured 1.02e-4 with the defaults, the uniform coarse tube's "
       "leapfrog error reaching 2.0e-4 during the run; bound twice that; an asymmetric split gives 5.9e-4, "
       "an asymmetric force 0.12",
       {"apr_asymmetric_split", "break_symmetry"}},
  };
  return p;
}
