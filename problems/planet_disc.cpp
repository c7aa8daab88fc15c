// A planet in a disc: a point mass of q = 1e-3 stellar masses on a circular orbit at a = 1 in the
// locally isothermal disc of apr_disc_zone (Sigma ~ 1/R, c_s ~ R^-1/4, H/R = 0.05 at R = 1, the
// disc viscosity alpha_AV = 0.1, beta = 0), both the star and the planet live point masses started
// about their centre of mass with zero total momentum. The planet is a sink (Bate et al. 1995)
// whose accretion radius is planet.r_acc_hill Hill radii, r_H = a (q/3)^(1/3); an APR zone of a
// few Hill radii follows it (RegionKind::track_point_mass). At q / h^3 = 8 thermal masses the
// planet opens a gap over hundreds of orbits (Crida et al. 2006, Icarus 181, 587); these runs are
// a few to tens of orbits, so the gap and the torque are their early transients, reported as such.
// Measured: the mass the planet accreted and its rate over the run's second half, the gap's depth
// (Sigma at the planet's radius over its start) and half-depth width, the gas's torque on the
// planet now (direct sum of its pull) in units of Gamma_0 = (q/h)^2 Sigma(a) a^4 Omega^2 and the
// planet's angular momentum change, the mass/momentum/L of gas plus sinks across every accretion
// event, L_z of everything over the run, the zone against the planet, APR's invariants.
#include <cmath>
#include <memory>

#include "solver/physics/accretion.hpp"
#include "verification/metrics/accretion_probe.hpp"
#include "verification/metrics/disc_profile.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/star_disc.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

const double kPi = std::acos(-1.0);
constexpr std::size_t kStar = 0, kPlanet = 1;  // the point masses in the order setup adds them

double hill_radius(const ParamSet& ps) { return ps.real("planet.a") * std::cbrt(ps.real("planet.q") / 3.0); }

void declare(ParamSet& p) {
  using P = ParamSet;
  DiscSpec d;
  d.n = 10000;
  d.r_in = 0.4;
  d.r_out = 2.0;
  d.p = 1.0;
  d.h_over_r = 0.05;
  d.disc_mass = 1e-3;  // the type I torque changes the planet's L by ~1e-3 over 20 orbits
  declare_star_disc(p, d);
  p.set_default("star.fixed", false);
  p.declare("planet.q", 1e-3, "planet mass over the star's", P::in_range(1e-6, 0.1));
  p.declare("planet.a", 1.0, "radius of the planet's circular orbit", P::greater_than(0.0));
  p.declare("planet.r_acc_hill", 0.25, "the planet's accretion radius in Hill radii a (q/3)^(1/3)",
            P::in_range(0.0, 1.0));
  p.declare("planet.softening_hill", 0.125, "the planet's softening length in Hill radii (cubic spline: "
            "Newtonian beyond twice it)", P::in_range(0.0, 1.0));
  p.declare("planet.window_fraction", 0.5, "the mean accretion rate is over [fraction t_end, t_end]",
            P::Constraint{Range{0.0, 1.0, false, true}, {}, {}});
  // The zone: 3 Hill radii (0.208 at the defaults), one level.
  declare_apr_params(p, 1, 3.0 * std::cbrt(1e-3 / 3.0), 0.0, 0.05);
  p.set_default("apr.shell_width", 0.05);
  p.set_default("dim", 2L);
  p.set_default("disc.rings", true);  // as in apr_disc_zone: the golden-angle spiral clumps in the shear
  p.set_default("beta", 0.0);
  p.set_default("eos.q", 0.25);
  p.set_default("disc_viscosity", true);
  p.set_default("alpha_max", 0.1);
  p.set_default("n_snapshots", 3L);
  p.set_default("t_end", 3.0 * 2.0 * kPi);
}

double orbit(const ParamSet& ps) { return orbit_period(ps, ps.real("planet.a")); }

// The star and the planet: about their centre of mass at the origin with zero momentum (a live
// star), or the star fixed at the origin and the planet at the Keplerian speed about it.
template <int D>
void add_star_and_planet(Simulation<D>& sim, const ParamSet& ps) {
  const double ms = ps.real("star.mass"), q = ps.real("planet.q"), a = ps.real("planet.a"), rh = hill_radius(ps);
  PointMassSpec<D> star, planet;
  star.mass = ms;
  star.fixed = ps.boolean("star.fixed");
  star.r_acc = ps.real("star.r_acc");
  star.r_acc_inner = ps.real("star.r_acc_inner");
  star.softening = ps.real("star.softening");
  planet.mass = q * ms;
  planet.r_acc = planet.r_acc_inner = ps.real("planet.r_acc_hill") * rh;
  planet.softening = ps.real("planet.softening_hill") * rh;
  if (star.fixed) {
    planet.pos[0] = a;
    planet.vel[1] = std::sqrt(ms / a);
  } else {
    const TwoBodyState b = binary_orbit(ms * (1.0 + q), q, a, 0.0, 0.0);
    star.pos = b.template x<D>(1);
    star.vel = b.template v<D>(1);
    planet.pos = b.template x<D>(2);
    planet.vel = b.template v<D>(2);
  }
  sim.add_point_mass(star);
  sim.add_point_mass(planet);
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  if (ps.integer("apr.levels") > 3) throw InputError("planet_disc: apr.levels is at most 3");
  if (ps.real("apr.velocity_x") != 0.0 || ps.real("apr.centre_x") != 0.0)
    throw InputError("planet_disc: the zone follows the planet; apr.centre_x and apr.velocity_x must stay 0");
  const DiscSpec d = star_disc_spec(ps);
  if (!(ps.real("planet.a") > d.r_in && ps.real("planet.a") < d.r_out))
    throw InputError("planet_disc: planet.a must lie inside the disc (disc.r_in, disc.r_out)");
  d.configure(sim.hydro.eos);
  if (fresh) {
    add_star_and_planet(sim, ps);
    add_disc<D>(sim.particles, d, sim.hydro.eos);
  }
  if (sim.point_masses.size() != 2) throw InputError("planet_disc: the run needs the star and the planet");
  add_apr_zone_on_point_mass<D>(ps, sim, kPlanet);
  auto marks = std::make_shared<LedgerMarks>();
  marks->zone_point_mass = static_cast<int>(kPlanet);
  AccretionProbeSpec probe;
  probe.window_start = ps.real("planet.window_fraction") * ps.real("t_end");
  probe.zone_radius = apr_on(ps) ? apr_radii(ps).front() : 0.0;
  // Children merge only apr.buffer beyond the zone and only in pairs; 2 Hill radii more is 2-4
  // smoothing lengths of the smoke disc, so a stray is a child that has gone well past it.
  probe.zone_margin = ps.real("apr.buffer") + 2.0 * hill_radius(ps);
  sim.add_module(std::make_unique<LedgerMark<D>>(marks));
  sim.add_module(std::make_unique<Accretion<D>>());
  sim.add_module(std::make_unique<AccretionProbe<D>>(probe, marks));
  // After the accretion module, so the disc probe counts each step's accreted gas in that step.
  sim.add_module(std::make_unique<DiscProbe<D>>(star_disc_probe_spec<D>(ps)));
}

// Sigma about the origin on linear nodes 1/20 a apart across [a/2, 3a/2], for the gap.
std::vector<double> gap_nodes(double a) {
  std::vector<double> n;
  for (int k = 0; k <= 20; ++k) n.push_back(a * (0.5 + 0.05 * k));
  return n;
}

template <int D>
std::vector<double> gap_profile(const ParticleSet<D>& p, const std::vector<double>& nodes) {
  return tent_profile<D>(p, nodes, Vec<D>(Vec<D>::Zero()), [](std::size_t, double, double) { return 0.0; }).sigma;
}

// Sigma over its start on each node, divided by its mean on the shoulders (nodes at least 0.35 a from
// the planet), so that the disc's drain onto the star and the planet does not pass for a gap. Depth:
// that ratio on the node at a; width: the span of the nodes about a below half the depth,
// 1 - (1 - depth) / 2, in Hill radii (0: no gap). The shoulders lie outside the gap such a planet opens:
// its full width at half depth is 0.41 a q^(1/2) h^(-3/4) alpha^(-1/4) (Kanagawa et al. 2016, PASJ 68,
// 43), 0.37 a at q = 1e-3, h/R = 0.05 and this disc's alpha_SS ~ 0.0125, so 0.18 a on each side.
template <int D>
void measure_gap(const ParamSet& ps, const Simulation<D>& sim, Metrics& out) {
  const double a = ps.real("planet.a");
  const std::vector<double> nodes = gap_nodes(a);
  ParticleSet<D> p0;
  Eos eos = sim.hydro.eos;
  add_disc<D>(p0, star_disc_spec(ps), eos);
  const std::vector<double> s0 = gap_profile(p0, nodes), s1 = gap_profile(sim.particles, nodes);
  const std::size_t mid = 10;
  double shoulder = 0.0;
  int n_shoulder = 0;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    if (std::abs(nodes[k] - a) >= 0.35 * a - 1e-12 * a && s0[k] > 0.0) {
      shoulder += s1[k] / s0[k];
      ++n_shoulder;
    }
  shoulder = n_shoulder > 0 ? shoulder / n_shoulder : 0.0;
  const auto ratio = [&](std::size_t k) { return s0[k] > 0.0 && shoulder > 0.0 ? s1[k] / s0[k] / shoulder : 1.0; };
  const double depth = ratio(mid), level = 1.0 - 0.5 * (1.0 - depth);
  std::size_t lo = mid, hi = mid;
  while (depth < 1.0 && lo > 0 && ratio(lo - 1) < level) --lo;
  while (depth < 1.0 && hi + 1 < nodes.size() && ratio(hi + 1) < level) ++hi;
  out["gap_depth"] = depth;
  out["gap_width_hill"] = depth < 1.0 ? (nodes[hi] - nodes[lo] + 0.05 * a) / hill_radius(ps) : 0.0;
  out["gap_shoulder"] = shoulder;  // Sigma over its start on the shoulders: the disc's drain there
}

// The gas's pull on the planet now (the mirror of the planet's on the gas) as a torque about the
// origin, over Gamma_0 = (q/h)^2 Sigma(a) a^4 Omega^2 (Tanaka et al. 2002, ApJ 565, 1257), and
// the planet's L_z (orbit and spin) against its start.
template <int D>
void measure_torque(const ParamSet& ps, const Simulation<D>& sim, Metrics& out) {
  const auto& pm = sim.point_masses;
  const auto& p = sim.particles;
  Vec<D> f = Vec<D>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    f -= p.mass[i] * point_mass_pull(pm, kPlanet, p.pos[i], sim.gravity.softening);
  const Vec<D>& x = pm.pos[kPlanet];
  const double torque = x[0] * f[1] - x[1] * f[0];
  const double a = ps.real("planet.a"), q = ps.real("planet.q"), ms = ps.real("star.mass");
  const DiscSpec d = star_disc_spec(ps);
  const double h = d.h_over_r * std::pow(a / d.r_ref, 0.5 - d.q);
  const double gamma0 = (q / h) * (q / h) * kepler_reference(d).sigma(a) * std::pow(a, 4) * ms / (a * a * a);
  out["torque_gas_norm"] = torque / gamma0;
  const Vec<D>& v = pm.vel[kPlanet];
  const double lz = pm.mass[kPlanet] * (x[0] * v[1] - x[1] * v[0]) + pm.spin[kPlanet][2];
  const double v0 = ps.boolean("star.fixed") ? std::sqrt(ms / a) : std::sqrt(ms * (1.0 + q) / a) / (1.0 + q);
  const double lz0 = q * ms * a / (ps.boolean("star.fixed") ? 1.0 : 1.0 + q) * v0;
  out["planet_dlz"] = lz / lz0 - 1.0;
  out["planet_separation"] = (pm.pos[kPlanet] - pm.pos[kStar]).norm() / a;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const auto* probe = find_module<AccretionProbe>(sim);
  if (!probe) throw InputError("the accretion probe is missing from the run");
  Measurement m = measure_star_disc(ps, sim, orbit(ps));
  auto& out = m.metrics;
  const auto& pm = sim.point_masses;
  const double md = ps.real("disc.mass");
  out["accreted_planet"] = pm.accreted_mass[kPlanet] / md;
  out["n_accreted_planet"] = static_cast<double>(pm.n_accreted[kPlanet]);
  out["accreted_star"] = pm.accreted_mass[kStar] / md;
  out["lz_total_drift_max"] = probe->lz_drift_max;
  out["dt_min_ratio"] = probe->dt_min_ratio;
  // The events' ledger measures something only when the planet accreted; a fixed star keeps no
  // momentum, so the momentum ledger is the live star's only.
  if (pm.n_accreted[kPlanet] > 0) {
    out["ledger_mass"] = probe->ledger_mass;
    out["ledger_angular"] = probe->ledger_angular;
    if (!pm.fixed[kStar]) out["ledger_momentum"] = probe->ledger_momentum;
  }
  // The planet's mean accretion rate over the window, in disc masses per orbit.
  if (!probe->window_acc.empty() && sim.time > probe->window_t0) {
    const double span = sim.time - probe->window_t0;
    out["mdot_planet"] = (pm.accreted_mass[kPlanet] - probe->window_acc[kPlanet]) / md * orbit(ps) / span;
    out["window_orbits"] = span / orbit(ps);
  }
  measure_gap(ps, sim, out);
  measure_torque(ps, sim, out);
  if (apr_on(ps)) add_zone_metrics(sim, *probe, out);
  return m;
}

// The disc's particles plus, for every one that can be in the zone at once (within w = the zone's
// radius, its buffer and 0.1 a of the planet), the finest level's children: at most the largest
// Sigma within w of the orbit (Sigma ~ 1/R: at a - w) times pi w^2, with 5% for the edges' noise.
double particle_estimate(const ParamSet& ps, int dim) {
  const DiscSpec d = star_disc_spec(ps);
  const double n = static_cast<double>(disc_particle_count(d));
  if (!apr_on(ps)) return n;
  const double a = ps.real("planet.a"), w = apr_radii(ps).front() + ps.real("apr.buffer") + 0.1 * a;
  const double sigma = kepler_reference(d).sigma(std::max(d.r_in, a - w));
  const double frac = std::min(1.0, 1.05 * sigma * kPi * w * w / d.disc_mass);
  return n + n * frac * (std::ldexp(1.0, dim * static_cast<int>(ps.integer("apr.levels"))) - 1.0);
}

template <int D>
std::vector<ZoneInfo> zone_info(const ParamSet& ps, const Simulation<D>& sim) {
  if (sim.point_masses.size() <= kPlanet) return {};
  return apr_zone_info_at<D>(ps, sim.point_masses.pos[kPlanet]);
}

// Smoke: the mechanisms at 3000 particles in 2D over three orbits with one level (the accretion
// radius at 0.5 r_H so the coarse gas, spacing ~ r_H, reaches the sink within them). Standard:
// 20 orbits, three seeds each of the uniform base (4000), APR with one level (4000; global and
// individual timesteps) and uniform_fine (2^L = 2x the base's particles: every particle at the mass
// of the zone's children, a split making two). Full adds base, APR and fine in 3D at 20000 / 20000 /
// 40000, three seeds each.
std::vector<RunSpec> runs(Tier t) {
  const std::vector<std::string> smoke_scene{"planet.r_acc_hill=0.5"};
  std::vector<RunSpec> v{disc_apr_run("d2_l1", "apr", 2, 3000, 1, smoke_scene)};
  if (t == Tier::smoke) return v;
  const std::string twenty = "t_end=" + std::to_string(20.0 * 2.0 * kPi);
  const std::string individual = "individual_timesteps=true";
  const int seeds = 3;
  v.clear();
  add_seed_ensemble(v, "d2_base", "uniform_base", 2, 4000, 0, {twenty}, seeds);
  add_seed_ensemble(v, "d2_apr", "apr", 2, 4000, 1, {twenty}, seeds);
  add_seed_ensemble(v, "d2_apr_its", "apr_individual", 2, 4000, 1, {twenty, individual}, seeds);
  add_seed_ensemble(v, "d2_fine", "uniform_fine", 2, 8000, 0, {twenty}, seeds);
  if (t == Tier::standard) return v;
  add_seed_ensemble(v, "d3_base", "uniform_base", 3, 20000, 0, {twenty}, seeds);
  add_seed_ensemble(v, "d3_apr", "apr", 3, 20000, 1, {twenty}, seeds);
  add_seed_ensemble(v, "d3_fine", "uniform_fine", 3, 40000, 0, {twenty}, seeds);
  return v;
}

}  // namespace

APRSPH_PROBLEM(planet_disc) {
  Problem p;
  p.name = "planet_disc";
  p.summary = "planet (q = 1e-3 sink) in a disc: accretion, gap, torque, the sinks' ledger, APR zone on the planet";
  p.dims = {2, 3};
  p.declare = declare;
  // 3D: 8000 particles (a dry-run cost of 1.6e9 pair interactions); the 1e4 of 2D took 48 s on two
  // idle cores in 3D and is `--set disc.n=10000` away.
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("disc.n", 8000L);
  };
  p.particle_estimate = particle_estimate;
  p.d2 = {setup<2>, measure<2>, zone_info<2>};
  p.d3 = {setup<3>, measure<3>, zone_info<3>};
  p.runs = runs;
  const std::vector<Tier> smoke{Tier::smoke};
  const std::string r = "d2_l1";
  p.checks = {
      {"ledger_mass_" + r, "ledger_mass", r, CheckKind::below, 3e-11, 0.0, smoke,
       "gas plus sinks' mass across every accretion event, summed over the run, over the gas's mass: round-off "
       "(measured 2.67e-12 over 265 particles the planet and 59 the star took: a few roundings of the total "
       "1.002 per event step, 1e-13 of the gas's 1e-3), bound 11x; a sink keeping 0.999 of what it takes gives "
       "6.1e-5; reported only when the planet accreted, so a run without its accretion fails it",
       {"accretion_mass_leak"}},
      {"ledger_momentum_" + r, "ledger_momentum", r, CheckKind::below, 2e-13, 0.0, smoke,
       "the same for the momentum over the gas's sum m |v|: round-off (measured 1.43e-14), bound 14x; a sink "
       "keeping 0.999 of the accreted momentum gives 7.5e-5", {"accretion_mass_leak"}},
      {"ledger_angular_" + r, "ledger_angular", r, CheckKind::below, 2e-13, 0.0, smoke,
       "the same for the angular momentum (orbits plus the sinks' spins) over the gas's |L_z|: round-off "
       "(measured 1.30e-14), bound 15x; a sink dropping what its orbit does not carry gives 1.1e-2, one keeping "
       "0.999 of the mass 5.0e-5", {"accretion_no_spin", "accretion_mass_leak"}},
      {"lz_total_drift_" + r, "lz_total_drift_max", r, CheckKind::below, 2e-5, 0.0, smoke,
       "largest |L_z(t) - L_z(0)| of gas, star and planet (spins in) over the gas's |L_z| at any full step: the "
       "leapfrog's error with the planet's close encounters, not round-off; measured 1.15e-5, over disc.seed "
       "0-3 7.6e-6 to 1.42e-5 (6.2e-6 to 1.06e-5 without the children's curvature shift), bound 1.4x the "
       "largest; an asymmetric pressure force gives 8.7e-4, a sink dropping its spin 1.1e-2",
       {"break_symmetry", "accretion_no_spin"}},
      {"zone_offset_" + r, "zone_offset_max", r, CheckKind::below, 1e-12, 0.0, smoke,
       "the APR zone's centre against the planet before each step's accretion, largest over the run: the same "
       "number, so 0 (measured 0); a zone left where it started is 2.0 off (the orbit's diameter)",
       {"apr_zone_frozen"}},
      {"stray_fine_" + r, "stray_fine_max", r, CheckKind::below, 70.0, 0.0, smoke,
       "refined particles farther than the zone radius + buffer + 2 r_H from the planet, most at any step: "
       "children the shear pulled from their siblings wait for a partner outside (measured 48 of at most 123 "
       "refined; 59 with an asymmetric pressure force), bound 1.46x; a zone left where it started leaves 112",
       {"apr_zone_frozen"}},
  };
  p.checks.push_back(
      {"momentum_" + r, "momentum_drift_max", r, CheckKind::below, 2e-14, 0.0, smoke,
       "total momentum of gas, star and planet against the start, largest over the run, over sum m (|v| + c_s): round-off "
       "with splits, merges and accretion on global steps (measured 1.28e-15 over 234 merges), bound 16x; a merged "
       "particle keeping one sibling's pull of the point masses instead of the pair's mean gives 9.9e-7, an "
       "asymmetric pressure force 1.0e-4, a sink keeping 0.999 of what it takes 1.6e-6",
       {"apr_merge_own_pull", "break_symmetry", "accretion_mass_leak"}});
  for (Check c : sink_apr_invariant_checks(r, smoke)) p.checks.push_back(std::move(c));
  return p;
}
