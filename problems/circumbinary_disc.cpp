// The circumbinary disc of the Santa Barbara binary-disc code comparison (Duffell et al. 2024, ApJ
// 970, 156; eleven codes, Phantom among them): an equal-mass circular binary (a = M = G = 1) with
// sinks on both stars (binary.r_acc = 0.05 a, Bate et al. 1995 accretion), a locally isothermal disc
// at Mach 10 about both stars (c_s^2 = (M1/r1 + M2/r2) / Mach^2, Farris et al. 2014; eos.centre =
// point_masses), constant kinematic viscosity nu = 1e-3 a^2 Omega_B (the physical shear viscosity)
// and the comparison's Sigma with its cleared cavity (setup/binary_disc.hpp, which cites the form).
// An APR zone on the binary's centre of mass refines the cavity and the streams that cross it.
// Measured: accretion onto each star and in total over time (accretion_rate.csv), the mean rate over
// the run's second half normalised by the steady-disc rate 3 pi nu Sigma0, the ratio between the
// stars, the mass, momentum and angular momentum (spins included) of gas plus sinks across every
// accretion event, L_z over the run, the zone against the centre of mass, the smallest timestep;
// the torque on the binary as the accretion eigenvalue l0 (gravity and accretion parts), the
// accretion rate's periodogram, and the cavity's size and eccentricity at the end.
// The comparison needs ~200 binary orbits and cells of ~1% of a near the stars for converged rates;
// these runs are far shorter and coarser, so their rates are transients, reported as such.
#include <cmath>
#include <memory>

#include "solver/physics/accretion.hpp"
#include "verification/metrics/accretion_probe.hpp"
#include "verification/metrics/binary_orbit.hpp"
#include "verification/metrics/periodogram.hpp"
#include "verification/problem.hpp"
#include "verification/setup/apr_params.hpp"
#include "verification/setup/binary_disc.hpp"
#include "verification/setup/find_module.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

const double kOrbit = 2.0 * std::acos(-1.0);  // one binary orbit (a = M = 1)
// Accretion-rate bins per binary orbit for the periodogram: Nyquist at 10 f_B, above the streams'
// 2 f_B of an equal-mass binary.
constexpr int kBinsPerOrbit = 20;
// The accretion variability of a circular equal-mass binary: the binary's frequency f_B and the
// "lump" orbiting at the cavity wall, ~0.2 f_B (Shi et al. 2012, ApJ 749, 118; Munoz & Lai 2016,
// ApJ 827, 43; the comparison's periodograms).
constexpr double kLumpFrequency = 0.2;
// The cavity's eccentricity is averaged over the gas in [1, 5] a (the wall and the inner disc).
constexpr double kCavityInner = 1.0, kCavityOuter = 5.0;

void declare(ParamSet& p) {
  using P = ParamSet;
  BinaryDiscSpec s;
  s.disc.n = 8000;
  // Gas inside r_in: none at the comparison's floor (1e-5 Sigma0 inside r < 2 holds < 1e-3 of a particle).
  s.disc.r_in = 1.0;
  s.disc.r_out = 6.0;
  s.disc.h_over_r = 0.1;  // Mach 10 at every radius (c_s ~ R^-1/2: eos.q = 0.5)
  s.disc.q = 0.5;
  s.disc.disc_mass = 1e-3;
  declare_binary_disc_params(p, s);
  declare_binary_params(p, 1.0, 1.0, 0.0, 0.05);
  p.set_default("binary.softening", 0.05);
  p.declare("cbd.window_fraction", 0.5, "the mean accretion rate is over [fraction t_end, t_end]",
            P::Constraint{Range{0.0, 1.0, false, true}, {}, {}});
  declare_apr_params(p, 1, 2.0, 0.0, 0.1);
  p.set_default("apr.shell_width", 0.5);
  p.set_default("dim", 2L);
  p.set_default("eos", std::string("locally_isothermal"));
  p.set_default("eos.centre", std::string("point_masses"));
  p.set_default("eos.q", 0.5);
  p.set_default("eos.r0", 1.0);
  p.set_default("shear_viscosity", std::string("constant"));
  p.set_default("nu", 1e-3);
  // Shocks in the streams need some artificial viscosity; the switch keeps it off the smooth disc
  // and beta = 0 as in the catalogue's other discs (beta = 2 is a viscosity of its own at h ~ H).
  p.set_default("alpha_max", 0.1);
  p.set_default("beta", 0.0);
  // Global steps: with individual steps, APR children beside the binary's deep bins broke the
  // limiter's promise (a bin difference of 3 where 2 is allowed, 1-7 times in 3 orbits at 3000
  // particles, with or without accretion; none without APR), and the ledger gates want them.
  p.set_default("n_snapshots", 3L);
  p.set_default("t_end", 3.0 * kOrbit);
}

template <int D>
AprConfig<D> zone_config(const ParamSet& ps, const Box<D>& box) {
  AprConfig<D> cfg = apr_config_from<D>(ps, box);
  auto& region = cfg.regions.front();
  region.kind = RegionKind::point_mass_com;
  region.centre = Vec<D>::Zero();  // the binary's centre of mass at t = 0
  return cfg;
}

// The outermost zone's radius (the zone's extent about the centre of mass).
double zone_radius(const ParamSet& ps) { return apr_on(ps) ? apr_radii(ps).front() : 0.0; }

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  if (ps.integer("apr.levels") > 3) throw InputError("circumbinary_disc: apr.levels is at most 3");
  if (ps.real("apr.velocity_x") != 0.0 || ps.real("apr.centre_x") != 0.0)
    throw InputError(
        "circumbinary_disc: the zone follows the binary's centre of mass; apr.centre_x and apr.velocity_x must stay 0");
  const BinaryDiscSpec s = binary_disc_spec_from(ps);
  s.disc_spec().configure(sim.hydro.eos);
  if (apr_on(ps)) sim.add_module(std::make_unique<Apr<D>>(zone_config<D>(ps, sim.box)));
  auto marks = std::make_shared<LedgerMarks>();
  AccretionProbeSpec probe;
  probe.window_start = ps.real("cbd.window_fraction") * ps.real("t_end");
  probe.zone_radius = zone_radius(ps);
  // Children merge only apr.buffer beyond the zone and only in pairs; 0.5 a more is 2-3 smoothing
  // lengths of the smoke disc (spacing ~0.2 a), so a stray is a child that has gone well past it.
  probe.zone_margin = ps.real("apr.buffer") + 0.5;
  probe.rate_bin = kOrbit / kBinsPerOrbit;
  sim.add_module(std::make_unique<LedgerMark<D>>(marks));
  if (ps.real("binary.r_acc") > 0.0) sim.add_module(std::make_unique<Accretion<D>>());
  sim.add_module(std::make_unique<AccretionProbe<D>>(probe, marks));
  if (fresh) add_binary_disc_scene(sim, ps);
}

// The torque on the binary over the window: the change of its angular momentum about its centre
// of mass (orbital plus spins) per accreted mass in units of a^2 Omega_B, the accretion eigenvalue
// l0 = Jdot / (Mdot a^2 Omega_B) of the comparison, split into the gravitational part and the
// accretion's orbital and spin parts (the jumps across events), and Jdot over Mdot0 a^2 Omega_B.
template <int D>
void torque_metrics(const ParamSet& ps, const Simulation<D>& sim, const AccretionProbe<D>& probe, double d_mass,
                    double span, double mdot0, Metrics& out) {
  const double a = ps.real("binary.a");
  const double unit = a * a * std::sqrt(1.0 / (a * a * a));  // a^2 Omega_B, the binary's mass 1 (add_binary)
  const double dj = binary_angular_momentum(sim.point_masses).total() - probe.window_j;
  const double dj_orb = probe.j_acc_orbital - probe.window_j_acc_orbital;
  const double dj_spin = probe.j_acc_spin - probe.window_j_acc_spin;
  out["jdot_norm"] = dj / span / (mdot0 * unit);
  if (!(d_mass > 0.0)) return;
  out["ell0"] = dj / (d_mass * unit);
  out["ell0_gravity"] = (dj - dj_orb - dj_spin) / (d_mass * unit);
  out["ell0_accretion_orbital"] = dj_orb / (d_mass * unit);
  out["ell0_accretion_spin"] = dj_spin / (d_mass * unit);
}

// The periodogram of the total accretion rate over the window, frequencies in units of the binary's
// f_B = Omega_B / 2 pi: the peak's frequency, and the shares of the variance within one frequency
// bin of f_B and of the lump's 0.2 f_B, each only when the window resolves it.
template <int D>
void spectrum_metrics(const Simulation<D>& sim, const AccretionProbe<D>& probe, Metrics& out) {
  const std::vector<double> rate = probe.binned_rate(probe.window_t0, sim.time);
  if (rate.size() < 4) return;
  const Periodogram pg = periodogram(rate, probe.rate_bin() / kOrbit);
  if (!(pg.total() > 0.0)) return;
  out["mdot_peak_frequency"] = pg.peak_frequency();
  out["mdot_frequency_resolution"] = pg.df;
  if (pg.resolves(1.0)) out["mdot_power_binary"] = pg.fraction_near(1.0, pg.df);
  if (pg.resolves(kLumpFrequency)) out["mdot_power_lump"] = pg.fraction_near(kLumpFrequency, pg.df);
}

// The cavity now: about the binary's centre of mass, Sigma's half-maximum radius and the gas's mean
// eccentricity vector in [1, 5] a, with Sigma in annuli of 0.1 a out to 10 a.
template <int D>
void cavity_metrics(const Simulation<D>& sim, Metrics& out) {
  const auto& pm = sim.point_masses;
  if (pm.empty()) return;
  Vec<D> v = Vec<D>::Zero();
  for (std::size_t k = 0; k < pm.size(); ++k) v += pm.mass[k] * pm.vel[k];
  v /= pm.total_mass();
  const CavityShape c =
      cavity_shape<D>(sim.particles, pm.centre_of_mass(), v, pm.total_mass(), kCavityInner, kCavityOuter, 10.0, 100);
  out["cavity_radius"] = c.radius;
  out["cavity_eccentricity"] = c.eccentricity;
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const auto* probe = find_module<AccretionProbe>(sim);
  if (!probe) throw InputError("the accretion probe is missing from the run");
  const BinaryDiscSpec s = binary_disc_spec_from(ps);
  Measurement m;
  auto& out = m.metrics;
  const auto& pm = sim.point_masses;
  out["orbits"] = sim.time / kOrbit;
  out["lz_drift_max"] = probe->lz_drift_max;
  out["dt_min_ratio"] = probe->dt_min_ratio;
  double acc = 0.0;
  long n_min = -1;
  for (std::size_t k = 0; k < pm.size(); ++k) {
    const std::string star = std::to_string(k + 1);
    out["accreted_" + star] = pm.accreted_mass[k] / s.disc.disc_mass;
    out["n_accreted_" + star] = static_cast<double>(pm.n_accreted[k]);
    acc += pm.accreted_mass[k];
    n_min = n_min < 0 ? static_cast<long>(pm.n_accreted[k]) : std::min(n_min, static_cast<long>(pm.n_accreted[k]));
  }
  out["accreted_total"] = acc / s.disc.disc_mass;
  // The events' ledger measures something only when both stars accreted.
  if (n_min > 0) {
    out["ledger_mass"] = probe->ledger_mass;
    out["ledger_momentum"] = probe->ledger_momentum;
    out["ledger_angular"] = probe->ledger_angular;
  }
  // Mean rates over the window, in units of the steady-disc rate 3 pi nu Sigma0 (the comparison's).
  const double mdot0 = 3.0 * std::acos(-1.0) * ps.real("nu") * s.sigma0();
  if (!probe->window_acc.empty() && sim.time > probe->window_t0) {
    const double span = sim.time - probe->window_t0;
    double d_total = 0.0;
    std::vector<double> d(pm.size());
    for (std::size_t k = 0; k < pm.size(); ++k) {
      d[k] = pm.accreted_mass[k] - probe->window_acc[k];
      d_total += d[k];
      out["mdot_" + std::to_string(k + 1) + "_norm"] = d[k] / span / mdot0;
    }
    out["mdot_norm"] = d_total / span / mdot0;
    out["window_orbits"] = span / kOrbit;
    if (pm.size() == 2 && d[1] > 0.0) out["mdot_ratio"] = d[0] / d[1];
    torque_metrics(ps, sim, *probe, d_total, span, mdot0, out);
    spectrum_metrics(sim, *probe, out);
  }
  cavity_metrics(sim, out);
  if (apr_on(ps)) add_zone_metrics(sim, *probe, out);
  return m;
}

// The disc's particles, plus for the gas that can be in the zone at once the children of the
// finest level: the initial profile's mass within the zone, its buffer and 1 a of the wall's
// spreading, and an allowance of 10% of the disc for the streams (the particle-growth gate stops a
// run beyond 64x).
double particle_estimate(const ParamSet& ps, int dim) {
  const BinaryDiscSpec s = binary_disc_spec_from(ps);
  const DiscSpec d = s.disc_spec();
  const double n = static_cast<double>(disc_particle_count(d));
  if (!apr_on(ps)) return n;
  const disc_detail::RadialTable table(d);
  const double frac = std::min(1.0, table.fraction_inside(zone_radius(ps) + ps.real("apr.buffer") + 1.0) + 0.1);
  return n + n * frac * (std::ldexp(1.0, dim * static_cast<int>(ps.integer("apr.levels"))) - 1.0);
}

template <int D>
std::vector<ZoneInfo> zone_info(const ParamSet& ps, const Simulation<D>& sim) {
  if (sim.point_masses.empty()) return {};
  return apr_zone_info_at<D>(ps, sim.point_masses.centre_of_mass());
}

// APR with individual timesteps breaks the limiter's promise beside the binary (bin differences up
// to 4 where 2 is allowed, 2 to 11 audited pairs in each standard seed): kept to show it, its
// figures reported beside the others, its invariant failure not failing the tier.
std::vector<RunSpec> individual_kept_failing(std::vector<RunSpec> v) {
  for (RunSpec& r : v)
    if (r.variant == "apr_individual") r.expect_failure = true;
  return v;
}

// Smoke: the mechanisms on a small, short scene. The cavity is cleared to 1.5 a only and the sinks
// are 0.15 a so gas reaches both stars within three orbits at 3000 particles, and the whole scene
// moves at 0.25 a Omega_B along x so the zone has a centre of mass to follow (4.7 a in 3 orbits).
// Standard: the comparison's set-up for 10 orbits (the first accretion arrives after ~5), three
// seeds each of the uniform base, APR with one level (global and individual timesteps), and the
// base with 2^L times the particles (uniform_fine: every particle at the mass of the zone's finest
// children, L the levels). Full: 20 orbits at twice the particles, three seeds, one and three
// levels, and 3D.
std::vector<RunSpec> runs(Tier t) {
  const std::vector<std::string> smoke_scene{"cbd.r_cav=1.5", "binary.r_acc=0.15", "cbd.bulk_vx=0.25",
                                             "t_end=" + std::to_string(3.0 * kOrbit)};
  std::vector<RunSpec> v{disc_apr_run("d2_l1_boost", "apr", 2, 3000, 1, smoke_scene)};
  if (t == Tier::smoke) return v;
  v.clear();
  const int seeds = 3;
  const std::string ten = "t_end=" + std::to_string(10.0 * kOrbit);
  const std::string individual = "individual_timesteps=true";
  if (t == Tier::standard) {
    add_seed_ensemble(v, "d2_base", "uniform_base", 2, 4000, 0, {ten}, seeds);
    add_seed_ensemble(v, "d2_apr", "apr", 2, 4000, 1, {ten}, seeds);
    add_seed_ensemble(v, "d2_apr_its", "apr_individual", 2, 4000, 1, {ten, individual}, seeds);
    add_seed_ensemble(v, "d2_fine", "uniform_fine", 2, 8000, 0, {ten}, seeds);
    return individual_kept_failing(v);
  }
  const std::string twenty = "t_end=" + std::to_string(20.0 * kOrbit);
  add_seed_ensemble(v, "d2_base", "uniform_base", 2, 8000, 0, {twenty}, seeds);
  add_seed_ensemble(v, "d2_apr", "apr", 2, 8000, 1, {twenty}, seeds);
  add_seed_ensemble(v, "d2_apr_its", "apr_individual", 2, 8000, 1, {twenty, individual}, seeds);
  add_seed_ensemble(v, "d2_fine", "uniform_fine", 2, 16000, 0, {twenty}, seeds);
  add_seed_ensemble(v, "d2_apr3", "apr_l3", 2, 8000, 3, {twenty, "apr.radius=1.0"}, 1);
  add_seed_ensemble(v, "d2_fine3", "uniform_fine_l3", 2, 64000, 0, {twenty}, 1);
  add_seed_ensemble(v, "d3_base", "uniform_base", 3, 20000, 0, {twenty}, 1);
  add_seed_ensemble(v, "d3_apr", "apr", 3, 20000, 1, {twenty}, 1);
  add_seed_ensemble(v, "d3_fine", "uniform_fine", 3, 40000, 0, {twenty}, 1);
  return individual_kept_failing(v);
}

}  // namespace

APRSPH_PROBLEM(circumbinary_disc) {
  Problem p;
  p.name = "circumbinary_disc";
  p.summary = "Santa Barbara circumbinary disc: accretion per star, the sinks' mass/L ledger, APR zone on the binary";
  p.dims = {2, 3};
  p.declare = declare;
  p.particle_estimate = particle_estimate;
  p.d2 = {setup<2>, measure<2>, zone_info<2>};
  p.d3 = {setup<3>, measure<3>, zone_info<3>};
  p.runs = runs;
  const std::vector<Tier> smoke{Tier::smoke};
  const std::string r = "d2_l1_boost";
  p.checks = {
      {"ledger_mass_" + r, "ledger_mass", r, CheckKind::below, 2e-11, 0.0, smoke,
       "gas plus sinks' mass across every accretion event, summed over the run over the gas's mass: "
       "round-off (measured 1.55e-12 over 63 accreted particles: each a few roundings of the total mass 1.001, 1e-13 "
       "of the gas's 1e-3), bound 13x; a sink keeping 0.999 of what it takes gives 1.05e-5; the ledger is "
       "reported only when both stars accreted, so a run without events fails it", {"accretion_mass_leak"}},
      {"ledger_momentum_" + r, "ledger_momentum", r, CheckKind::below, 2e-11, 0.0, smoke,
       "the same for the momentum over the gas's sum m |v|: round-off (measured 1.23e-12), bound "
       "16x; a sink keeping 0.999 of the accreted momentum gives 4.9e-5", {"accretion_mass_leak"}},
      {"ledger_angular_" + r, "ledger_angular", r, CheckKind::below, 1e-11, 0.0, smoke,
       "the same for the angular momentum (orbital plus the sinks' spins) over the gas's |L_z|: "
       "round-off (measured 5.5e-13), bound 18x; a sink that drops the angular momentum its orbit does not "
       "carry gives 1.2e-3, one keeping 0.999 of the mass 2.1e-5", {"accretion_no_spin", "accretion_mass_leak"}},
      {"lz_drift_" + r, "lz_drift_max", r, CheckKind::below, 1.3e-4, 0.0, smoke,
       "largest |L_z(t) - L_z(0)| of gas and sinks (spins in) over the gas's |L_z| at any step: "
       "not round-off, since the physical viscosity's pair force is not central; measured 8.5e-5, bound "
       "1.5x; an asymmetric pressure force gives 6.3e-3", {"break_symmetry"}},
      {"zone_offset_" + r, "zone_offset_max", r, CheckKind::below, 1e-12, 0.0, smoke,
       "the APR zone's centre against the binary's centre of mass before each step's accretion, "
       "largest over the run, with the whole scene moving at 0.25 a Omega_B: the same number, so 0 (measured "
       "0); a zone left where it started is 4.7 a off", {"apr_zone_frozen"}},
      {"stray_fine_" + r, "stray_fine_max", r, CheckKind::below, 120.0, 0.0, smoke,
       "refined particles farther than the zone radius + buffer + 0.5 a from the centre of "
       "mass, most at any step: children the shear pulled from their siblings wait for a partner outside "
       "(measured 84 of at most 378 refined; 99 with an asymmetric pressure force), bound 1.43x; a zone left "
       "where it started leaves 708", {"apr_zone_frozen"}},
  };
  p.checks.push_back(
      {"momentum_" + r, "momentum_drift_max", r, CheckKind::below, 2e-14, 0.0, smoke,
       "total momentum of gas and sinks against the start, largest over the run, over sum m (|v| + c_s): round-off with "
       "splits, merges and accretion on global steps (measured 2.4e-15 over 114 merges, 1.25e-15 at the end), bound 8.4x; a merged "
       "particle keeping one sibling's pull of the stars instead of the pair's mean gives 4.3e-9, an asymmetric pressure "
       "force 1.3e-7, a sink keeping 0.999 of what it takes 5.1e-9",
       {"apr_merge_own_pull", "break_symmetry", "accretion_mass_leak"}});
  for (Check c : sink_apr_invariant_checks(r, smoke)) p.checks.push_back(std::move(c));
  return p;
}
