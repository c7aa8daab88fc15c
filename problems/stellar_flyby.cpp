// A stellar flyby: the locally isothermal disc of planet_disc (Sigma ~ 1/R from 0.4 to 2, H/R 0.05
// at R = 1, c_s ~ R^-1/4, alpha_AV = 0.1 as a disc viscosity, beta = 0) about a star of mass 1, and a
// perturber of flyby.q stellar masses on a parabolic orbit (e = 1) with its periastron at the
// disc's outer radius, prograde and coplanar by default (an inclination in 3D), started
// flyby.start_peri periastron distances away as Phantom's set_flyby does (Cuello et al. 2019, MNRAS
// 483, 4114). Both stars are live sinks (Bate et al. 1995) about their centre of mass with zero
// total momentum; the disc orbits the primary. The sound speed follows both stars (Farris et al.
// 2014, eos.centre = point_masses), normalised so that it is the disc's own law about the primary
// while the perturber is far. An APR zone follows the perturber (RegionKind::track_point_mass) to
// resolve the gas it captures: the seed's case of a ~6x speed-up over uniform high resolution
// (Nealon & Price 2025, PASA, arXiv:2409.11470: speed-ups 1.07-6.62x, accreted-mass errors below 9%).
// Measured: the gas captured by the perturber (bound to it and more bound to it than to the
// primary, plus what it accreted), bound to the primary, unbound, accreted by each star (all over
// the disc mass; their series in flyby_mass.csv), the disc's truncation radius afterwards beside
// the fit of Breslau et al. (2014, A&A 565, A130) for test-particle discs, 0.28 r_peri q^-0.32, the
// closest approach against the requested periastron, the sinks' event ledger, L_z over the run, the
// zone against the perturber and APR's invariants.
#include <cmath>
#include <memory>

#include "solver/physics/accretion.hpp"
#include "solver/physics/orbits.hpp"
#include "verification/metrics/accretion_probe.hpp"
#include "verification/metrics/flyby_probe.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/star_disc.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

const double kPi = std::acos(-1.0);
constexpr std::size_t kPrimary = 0, kPerturber = 1;  // the point masses in the order setup adds them

double r_start(const ParamSet& ps) { return ps.real("flyby.start_peri") * ps.real("flyby.r_peri"); }

// Barker's equation from the start to the periastron (orbits.hpp).
double t_periastron(const ParamSet& ps) {
  const double m = ps.real("star.mass") * (1.0 + ps.real("flyby.q"));
  return flyby_time_to_periastron(m, ps.real("flyby.r_peri"), 1.0, r_start(ps));
}

void declare(ParamSet& p) {
  using P = ParamSet;
  DiscSpec d;
  d.n = 6000;
  d.r_in = 0.4;
  d.r_out = 2.0;
  d.p = 1.0;
  d.h_over_r = 0.05;
  d.disc_mass = 1e-3;  // the stars' orbit stays two-body: 5e-4 of their mass
  d.rings = true;      // the golden-angle spiral clumps in the shear of a 2D disc (apr_disc_zone)
  declare_disc_params(p, d);
  // The primary accretes inside 0.8 r_in, as the catalogue's other discs (star_disc.hpp).
  declare_star_params(p, false, 0.8 * d.r_in);
  p.declare("flyby.q", 1.0, "perturber mass over the primary's", P::in_range(1e-3, 10.0));
  p.declare("flyby.r_peri", 2.0, "periastron distance of the parabolic orbit", P::greater_than(0.0));
  // At 8 r_peri the perturber's tidal pull on the disc's edge, 2 q (r_out / r)^3 of the primary's,
  // is 3.9e-3; Barker's equation puts the periastron 24.9 into the run.
  p.declare("flyby.start_peri", 8.0, "start separation in periastron distances (Phantom's set_flyby)",
            P::in_range(1.0, 1000.0));
  p.declare("flyby.incl", 0.0, "inclination of the orbit to the disc in degrees (0 prograde, 180 retrograde; "
            "coplanar only in 2D)", P::in_range(0.0, 180.0));
  p.declare("flyby.r_acc", 0.8 * d.r_in, "the perturber's accretion radius (0: none)", P::at_least(0.0));
  p.declare("flyby.softening", 0.0, "the perturber's softening length", P::at_least(0.0));
  p.declare("flyby.window_fraction", 0.5,
            "the captured mass is also averaged over [t_peri + fraction (t_end - t_peri), t_end]",
            P::Constraint{Range{0.0, 1.0, false, true}, {}, {}});
  p.declare("flyby.enclosed_fraction", 0.9, "the truncation radius encloses this fraction of the primary's gas",
            P::Constraint{Range{0.0, 1.0, true, true}, {}, {}});
  // The zone: 0.4 r_peri about the perturber, one level.
  declare_apr_params(p, 1, 0.8, 0.0, 0.05);
  p.set_default("apr.shell_width", 0.2);
  p.set_default("dim", 2L);
  p.set_default("eos", std::string("locally_isothermal"));
  p.set_default("eos.centre", std::string("point_masses"));
  p.set_default("eos.q", 0.25);
  p.set_default("eos.r0", 1.0);
  p.set_default("beta", 0.0);
  p.set_default("disc_viscosity", true);
  p.set_default("alpha_max", 0.1);
  p.set_default("n_snapshots", 3L);
  // The periastron at 24.9, then 10 more (the perturber 8 r_peri away again).
  p.set_default("t_end", 35.0);
}

// The primary and the perturber from the parabolic orbit about their centre of mass at the origin.
template <int D>
TwoBodyState add_stars(Simulation<D>& sim, const ParamSet& ps) {
  const double m1 = ps.real("star.mass"), m2 = ps.real("flyby.q") * m1;
  const TwoBodyState b =
      flyby_orbit(m1, m2, ps.real("flyby.r_peri"), 1.0, r_start(ps), ps.real("flyby.incl") * kPi / 180.0);
  PointMassSpec<D> star, perturber;
  star.mass = m1;
  star.pos = b.template x<D>(1);
  star.vel = b.template v<D>(1);
  star.r_acc = ps.real("star.r_acc");
  star.r_acc_inner = ps.real("star.r_acc_inner");
  star.softening = ps.real("star.softening");
  perturber.mass = m2;
  perturber.pos = b.template x<D>(2);
  perturber.vel = b.template v<D>(2);
  perturber.r_acc = perturber.r_acc_inner = ps.real("flyby.r_acc");
  perturber.softening = ps.real("flyby.softening");
  sim.add_point_mass(star);
  sim.add_point_mass(perturber);
  return b;
}

void validate(const ParamSet& ps) {
  if (ps.integer("apr.levels") > 3) throw InputError("stellar_flyby: apr.levels is at most 3");
  if (ps.real("apr.velocity_x") != 0.0 || ps.real("apr.centre_x") != 0.0)
    throw InputError("stellar_flyby: the zone follows the perturber; apr.centre_x and apr.velocity_x must stay 0");
  if (ps.boolean("star.fixed")) throw InputError("stellar_flyby: both stars are live; star.fixed must stay false");
  if (ps.text("eos.centre") != "point_masses")
    throw InputError("stellar_flyby: the disc's star moves; eos.centre must stay point_masses");
  if (ps.real("t_end") <= t_periastron(ps))
    throw InputError("stellar_flyby: t_end = " + std::to_string(ps.real("t_end")) +
                     " ends before the periastron at t = " + std::to_string(t_periastron(ps)) +
                     "; raise t_end or lower flyby.start_peri");
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  validate(ps);
  const DiscSpec d = star_disc_spec(ps);
  d.configure(sim.hydro.eos);
  // Farris et al.'s c_s = c_s0 ((M1/R1 + M2/R2) r0 / M)^q is the disc's law about the primary as
  // R2 -> infinity once c_s0 carries (M / M1)^q (LocalIsothermalCentre::point_masses).
  sim.hydro.eos.cs_iso *= std::pow(1.0 + ps.real("flyby.q"), d.q);
  if (fresh) {
    TwoBodyState b;
    try {
      b = add_stars(sim, ps);
    } catch (const InputError& e) {  // orbits.hpp refuses an inclined orbit in 2D
      throw InputError("stellar_flyby: " + std::string(e.what()) + " (flyby.incl = " +
                       std::to_string(ps.real("flyby.incl")) + "; 2D takes 0 or 180)");
    }
    add_disc<D>(sim.particles, d, sim.hydro.eos, b.template x<D>(1), b.template v<D>(1));
  }
  if (sim.point_masses.size() != 2) throw InputError("stellar_flyby: the run needs the primary and the perturber");
  add_apr_zone_on_point_mass<D>(ps, sim, kPerturber);
  auto marks = std::make_shared<LedgerMarks>();
  marks->zone_point_mass = static_cast<int>(kPerturber);
  const double t_peri = t_periastron(ps), t_end = ps.real("t_end");
  const double window = t_peri + ps.real("flyby.window_fraction") * (t_end - t_peri);
  AccretionProbeSpec probe;
  probe.window_start = window;
  probe.zone_radius = apr_on(ps) ? apr_radii(ps).front() : 0.0;
  // Children merge only apr.buffer beyond the zone and only in pairs; 0.1 r_peri more is 2-4
  // smoothing lengths of the smoke disc's outer part, so a stray is a child well past it.
  probe.zone_margin = ps.real("apr.buffer") + 0.1 * ps.real("flyby.r_peri");
  sim.add_module(std::make_unique<LedgerMark<D>>(marks));
  sim.add_module(std::make_unique<Accretion<D>>());
  sim.add_module(std::make_unique<AccretionProbe<D>>(probe, marks));
  FlybyProbeSpec fs;
  fs.sample_dt = t_end / 400.0;
  fs.window_start = window;
  fs.disc_mass = d.disc_mass;
  // After the accretion module, so each step's accreted gas is counted in that step.
  sim.add_module(std::make_unique<FlybyProbe<D>>(fs));
}

// Where the gas went, over the disc mass; the truncation radius against its start and Breslau's fit.
template <int D>
void measure_mass(const ParamSet& ps, const Simulation<D>& sim, const FlybyProbe<D>& fp, Metrics& out) {
  const auto& pm = sim.point_masses;
  const DiscSpec d = star_disc_spec(ps);
  const double md = d.disc_mass, f = ps.real("flyby.enclosed_fraction"), q = ps.real("flyby.q");
  const FlybyMass m = classify_flyby_gas(sim.particles, pm, sim.gravity.softening, kPrimary, kPerturber, true);
  out["captured_bound"] = m.captured / md;
  out["accreted_perturber"] = pm.accreted_mass[kPerturber] / md;
  out["n_accreted_perturber"] = static_cast<double>(pm.n_accreted[kPerturber]);
  out["captured_total"] = (m.captured + pm.accreted_mass[kPerturber]) / md;
  out["bound_primary"] = m.primary / md;
  out["accreted_primary"] = pm.accreted_mass[kPrimary] / md;
  out["n_accreted_primary"] = static_cast<double>(pm.n_accreted[kPrimary]);
  out["unbound"] = m.unbound / md;
  const double accreted = pm.accreted_mass[kPrimary] + pm.accreted_mass[kPerturber];
  out["mass_budget_error"] = std::abs(m.captured + m.primary + m.unbound + accreted - md) / md;
  out["captured_max"] = fp.captured_max;
  if (fp.window_n > 0.0) out["captured_window_mean"] = fp.window_sum / fp.window_n;
  double disc = 0.0;
  for (const auto& r : m.disc_radii) disc += r.second;
  out["bound_primary_circular"] = disc / md;
  out["r_trunc"] = enclosing_radius(m.disc_radii, f);
  out["r_trunc_all"] = enclosing_radius(m.primary_radii, f);
  out["r_extent"] = enclosing_radius(m.primary_distances, f);
  out["r_trunc_initial"] = disc_detail::RadialTable(d).radius_at(f);
  out["r_trunc_breslau"] = 0.28 * ps.real("flyby.r_peri") * std::pow(q, -0.32);
  out["r_trunc_over_breslau"] = out["r_trunc"] / out["r_trunc_breslau"];
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const auto* probe = find_module<AccretionProbe>(sim);
  const auto* fp = find_module<FlybyProbe>(sim);
  if (!probe || !fp) throw InputError("the accretion or flyby probe is missing from the run");
  Measurement m;
  auto& out = m.metrics;
  const auto& pm = sim.point_masses;
  const double rp = ps.real("flyby.r_peri"), r_out = ps.real("disc.r_out");
  out["t_periastron"] = t_periastron(ps);
  out["tidal_start"] = 2.0 * ps.real("flyby.q") * std::pow(r_out / r_start(ps), 3.0);
  out["separation_min_over_peri"] = fp->sep_min / rp;
  out["periastron_error"] = fp->passed > 0.0 ? std::abs(fp->sep_min / rp - 1.0) : 1.0;
  out["t_separation_min"] = fp->t_min;
  out["separation_end"] = (pm.pos[kPerturber] - pm.pos[kPrimary]).norm();
  measure_mass(ps, sim, *fp, out);
  out["lz_total_drift_max"] = probe->lz_drift_max;
  out["dt_min_ratio"] = probe->dt_min_ratio;
  // The events' ledger measures something only when the perturber accreted.
  if (pm.n_accreted[kPerturber] > 0) {
    out["ledger_mass"] = probe->ledger_mass;
    out["ledger_momentum"] = probe->ledger_momentum;
    out["ledger_angular"] = probe->ledger_angular;
  }
  if (apr_on(ps)) add_zone_metrics(sim, *probe, out);
  return m;
}

// The disc's particles plus, for every one that can be in the zone at once (within w = the zone's
// radius, its buffer and 0.1 r_peri of the perturber at periastron), the finest level's children:
// at most the largest Sigma within w of the periastron (Sigma ~ 1/R: at r_peri - w) times pi w^2,
// with 5% for the edges' noise, as planet_disc.
double particle_estimate(const ParamSet& ps, int dim) {
  const DiscSpec d = star_disc_spec(ps);
  const double n = static_cast<double>(disc_particle_count(d));
  if (!apr_on(ps)) return n;
  const double rp = ps.real("flyby.r_peri"), w = apr_radii(ps).front() + ps.real("apr.buffer") + 0.1 * rp;
  const double sigma = kepler_reference(d).sigma(std::max(d.r_in, rp - w));
  const double frac = std::min(1.0, 1.05 * sigma * kPi * w * w / d.disc_mass);
  return n + n * frac * (std::ldexp(1.0, dim * static_cast<int>(ps.integer("apr.levels"))) - 1.0);
}

template <int D>
std::vector<ZoneInfo> zone_info(const ParamSet& ps, const Simulation<D>& sim) {
  if (sim.point_masses.size() <= kPerturber) return {};
  return apr_zone_info_at<D>(ps, sim.point_masses.pos[kPerturber]);
}

std::string t_end_at(double t) { return "t_end=" + std::to_string(t); }

// Smoke: the mechanisms at 2000 particles in 2D, the perturber started 4 r_peri away (periastron at
// t = 9.8) and followed to t = 15, one level. Standard: the default scene (periastron at 24.9, to
// 35): uniform base (4000), APR with one level (4000) and uniform_fine (2^L = 2x the base's
// particles: every particle at the mass of the zone's children). Full: those three at 8000 and
// seeds 1 and 2 of the rings' azimuths, three levels against 2^3 = 8x the particles, and 3D at
// 20000 / 20000 / 40000 with one level.
std::vector<RunSpec> runs(Tier t) {
  const std::vector<std::string> smoke_scene{"flyby.start_peri=4", t_end_at(15.0)};
  std::vector<RunSpec> v{disc_apr_run("d2_l1", "apr", 2, 2000, 1, smoke_scene)};
  if (t == Tier::smoke) return v;
  v = {disc_apr_run("d2_base", "uniform_base", 2, 4000, 0), disc_apr_run("d2_apr", "apr", 2, 4000, 1),
       disc_apr_run("d2_fine", "uniform_fine", 2, 8000, 0)};
  if (t == Tier::standard) return v;
  v.clear();
  for (long seed : {0L, 1L, 2L}) {
    const std::string s = seed == 0 ? "" : "_s" + std::to_string(seed);
    const std::vector<std::string> o{"disc.seed=" + std::to_string(seed)};
    v.push_back(disc_apr_run("d2_base" + s, "uniform_base", 2, 8000, 0, o));
    v.push_back(disc_apr_run("d2_apr" + s, "apr", 2, 8000, 1, o));
    v.push_back(disc_apr_run("d2_fine" + s, "uniform_fine", 2, 16000, 0, o));
  }
  v.push_back(disc_apr_run("d2_apr3", "apr_l3", 2, 8000, 3, {"apr.radius=0.5"}));
  v.push_back(disc_apr_run("d2_fine3", "uniform_fine_l3", 2, 64000, 0));
  for (auto r : {disc_apr_run("d3_base", "uniform_base", 3, 20000, 0), disc_apr_run("d3_apr", "apr", 3, 20000, 1),
                 disc_apr_run("d3_fine", "uniform_fine", 3, 40000, 0)})
    v.push_back(r);
  return v;
}

}  // namespace

APRSPH_PROBLEM(stellar_flyby) {
  Problem p;
  p.name = "stellar_flyby";
  p.summary = "parabolic stellar flyby of a disc: mass the perturber captures, truncation, APR zone on the perturber";
  p.dims = {2, 3};
  p.declare = declare;
  // 3D: 2500 particles, a dry-run cost of ~1.6e9 pair interactions within the defaults' budget (6000
  // gave 5.0e9, 66 CPU seconds on one thread of a loaded machine); `--set disc.n=6000` restores it.
  p.dimension_defaults = [](ParamSet& ps, int dim) {
    if (dim == 3) ps.set_default_unless_set("disc.n", 2500L);
  };
  p.particle_estimate = particle_estimate;
  p.d2 = {setup<2>, measure<2>, zone_info<2>};
  p.d3 = {setup<3>, measure<3>, zone_info<3>};
  p.runs = runs;
  const std::vector<Tier> smoke{Tier::smoke};
  const std::string r = "d2_l1";
  p.checks = {
      {"ledger_mass_" + r, "ledger_mass", r, CheckKind::below, 5e-10, 0.0, smoke,
       "gas plus sinks' mass across every accretion event, summed over the run, over the gas's mass: round-off "
       "(measured 5.0e-11 over 926 particles the perturber and 252 the primary took: a few roundings of the total "
       "2.0 per event step, 1e-13 of the gas's 1e-3), bound 10x; a sink keeping 0.999 of what it takes gives "
       "3.6e-4; reported only when the perturber accreted, so a run without its accretion fails it",
       {"accretion_mass_leak"}},
      {"ledger_momentum_" + r, "ledger_momentum", r, CheckKind::below, 2e-10, 0.0, smoke,
       "the same for the momentum over the gas's sum m |v|: round-off (measured 1.7e-11), bound 12x; a sink "
       "keeping 0.999 of the accreted momentum gives 5.9e-4", {"accretion_mass_leak"}},
      {"ledger_angular_" + r, "ledger_angular", r, CheckKind::below, 1e-10, 0.0, smoke,
       "the same for the angular momentum (orbits plus the sinks' spins) over the gas's |L_z|: round-off "
       "(measured 1.0e-11), bound 10x; a sink dropping what its orbit does not carry gives 8.1e-2, one keeping "
       "0.999 of the mass 2.1e-4", {"accretion_no_spin", "accretion_mass_leak"}},
      {"lz_total_drift_" + r, "lz_total_drift_max", r, CheckKind::below, 1e-4, 0.0, smoke,
       "largest |L_z(t) - L_z(0)| of gas and both stars (spins in) over the gas's |L_z| at any full step: the "
       "spin APR's merges destroy (apr.angular = report, as Phantom), measured 4.1e-5 (1.1e-5 with the spin "
       "redistributed, 2.7e-12 without APR), bound 2.4x; an asymmetric pressure force gives 4.1e-3, split "
       "children off-centre 2.7e-3, the stars pulling the gas 2% too hard 1.3e-3, a sink dropping its spin 7.9e-2",
       {"break_symmetry", "apr_asymmetric_split", "point_mass_pull", "accretion_no_spin"}},
      {"periastron_" + r, "periastron_error", r, CheckKind::below, 1.5e-3, 0.0, smoke,
       "|closest approach / flyby.r_peri - 1|, the closest step refined by the parabola through it and its "
       "neighbours (1 if the stars never passed): a two-body check; measured 3.6e-4, the disc's mass (5e-4 of "
       "the stars') drawing the pair in (4.4e-4 were it a point mass on the primary), bound 4.2x; the stars "
       "pulling each other 1% too hard give 7.8e-3", {"point_mass_mutual"}},
      {"zone_offset_" + r, "zone_offset_max", r, CheckKind::below, 1e-12, 0.0, smoke,
       "the APR zone's centre against the perturber before each step's accretion, largest over the run: the "
       "same number, so 0 (measured 0); a zone left where it started is 6.1 off", {"apr_zone_frozen"}},
      {"stray_fine_" + r, "stray_fine_max", r, CheckKind::below, 20.0, 0.0, smoke,
       "refined particles farther than the zone radius + buffer + 0.1 r_peri from the perturber, most at any "
       "step: children the tidal stream pulled from their siblings wait for a partner outside (measured 9 of at "
       "most 172 refined; 4-7 under an asymmetric pressure force, off-centre splits or kd-tree-only merging), "
       "bound 2.2x; a zone left where it started refines the disc where the perturber began and leaves 304",
       {"apr_zone_frozen"}},
      {"momentum_" + r, "momentum_drift_max", r, CheckKind::below, 1e-13, 0.0, smoke,
       "total momentum of gas and both stars against the start, largest over the run, over sum m (|v| + c_s): round-off "
       "with splits, merges and accretion on global steps (measured 6.7e-15 over 80 merges), bound 15x; a merged "
       "particle keeping one sibling's pull of the stars instead of the pair's mean gives 1.0e-8",
       {"apr_merge_own_pull"}},
  };
  for (Check c : sink_apr_invariant_checks(r, smoke)) p.checks.push_back(std::move(c));
  return p;
}
