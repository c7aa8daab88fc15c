// A contact discontinuity at rest with smoothing lengths that jump: a dense slab (density 64) in
// a light periodic gas (density 1) at one pressure, equal particle masses, so the lattice spacing
// and h jump by 64^(1/d) at both contacts (8 in 2D, 4 in 3D). Nothing should move. SPH is known to
// push at such a contact: the density is smoothed over it and the internal energy is not, so the
// pressure blips there until the artificial conductivity (Price 2008) has evened u out, and the
// blip drives velocity noise (Agertz et al. 2007; Price 2008, sec. 4). Pairs are found with the
// larger of the two kernels, r < R max(h_a, h_b): here, unlike in every other problem, half of a
// light particle's pairs lie outside the dense particles' own kernels, so a neighbour search that
// misses them breaks the pair forces' antisymmetry at once, which momentum conservation and the
// run-time neighbour check (brute force on a sample) both see. Global timesteps: momentum is then
// conserved to round-off. Gated: velocity noise, momentum and energy.
#include <cmath>
#include <memory>

#include "solver/core/error.hpp"

#include "verification/metrics/apr_blip.hpp"
#include "verification/problem.hpp"
#include "verification/setup/find_module.hpp"
#include "verification/setup/lattice.hpp"

namespace {

using namespace aprsph;
using namespace aprsph::verification;

void declare(ParamSet& p) {
  p.declare("nx", 64L, "dense lattice particles per unit length (the box is 1 long in x)",
            ParamSet::in_range(8, kMaxLatticeCount));
  p.declare("density_ratio", 64.0, "dense over light density (its d-th root must be a whole number)",
            ParamSet::greater_than(1.0));
  p.declare("slab_width", 0.125, "width in x of the dense slab, centred in the box", ParamSet::in_range(0.0, 0.9));
  p.declare("n_transverse", 6L, "light lattice rows across y and z", ParamSet::in_range(2, kMaxLatticeCount));
  p.declare("p0", 1.0, "pressure of both sides", ParamSet::greater_than(0.0));
  p.set_default("dim", 3L);
  p.set_default("kernel", std::string("wendland2"));
  p.set_default("h_fact", 1.2);
  p.set_default("t_end", 0.5);
  p.set_default("n_snapshots", 0L);
}

struct Layout {
  int ratio;         // spacing ratio light / dense
  double dx, light;  // the two spacings
  int n_slab, n_light, n_dense_t, n_light_t;
};

template <int D>
Layout layout(const ParamSet& ps) {
  const double q = std::pow(ps.real("density_ratio"), 1.0 / D);
  Layout l;
  l.ratio = static_cast<int>(std::lround(q));
  if (std::abs(q - l.ratio) > 1e-9)
    throw InputError("parameter 'density_ratio' must be a whole number to the power dim (spacing ratio " +
                     std::to_string(q) + ")");
  l.dx = 1.0 / ps.integer("nx");
  l.light = l.ratio * l.dx;
  l.n_slab = static_cast<int>(std::lround(ps.real("slab_width") / l.dx));
  l.n_light = static_cast<int>(std::lround((1.0 - l.n_slab * l.dx) / l.light));
  if (std::abs(l.n_slab * l.dx + l.n_light * l.light - 1.0) > 1e-9)
    throw InputError("the slab and the light gas must fill the box with whole lattice rows (nx a multiple of the "
                     "spacing ratio " + std::to_string(l.ratio) + ")");
  l.n_light_t = static_cast<int>(ps.integer("n_transverse"));
  l.n_dense_t = l.n_light_t * l.ratio;
  return l;
}

// The dense slab and the light gas around it (the set-up's exact count).
template <int D>
double particle_estimate(const ParamSet& ps) {
  const Layout l = layout<D>(ps);
  return l.n_slab * std::pow(l.n_dense_t, D - 1) + l.n_light * std::pow(l.n_light_t, D - 1);
}

template <int D>
void setup(const ParamSet& ps, Simulation<D>& sim, bool fresh) {
  const Layout l = layout<D>(ps);
  sim.box.lo = Vec<D>::Zero();
  sim.box.hi = Vec<D>::Constant(l.n_light_t * l.light);
  sim.box.hi[0] = 1.0;
  sim.box.periodic.fill(true);
  // The probe keeps the peak rms speed over every step (its density statistics are not used here).
  sim.add_module(std::make_unique<BlipProbe<D>>([](double) { return Vec<D>::Zero(); }, std::vector<double>{},
                                                [](const Vec<D>&, double) { return 1.0; }));
  if (!fresh) return;
  const double rho_light = 1.0, rho_dense = ps.real("density_ratio"), gamma = ps.real("gamma");
  const double m = rho_light * std::pow(l.light, D);
  auto fill = [&](double x0, int nx_, int nt, double spacing, double rho) {
    std::array<int, D> n;
    n.fill(nt);
    n[0] = nx_;
    Vec<D> lo = Vec<D>::Zero();
    lo[0] = x0;
    const double u = ps.real("p0") / ((gamma - 1.0) * rho);
    lattice_points<D>(lo, n, Vec<D>::Constant(spacing), false, [&](const Vec<D>& x) {
      Vec<D> y = x;
      sim.box.wrap(y);
      sim.particles.append(y, Vec<D>::Zero(), m, sim.hydro.h_fact * spacing, u);
      sim.particles.alpha.back() = sim.hydro.alpha_min;
    });
  };
  const double slab_lo = 0.5 - 0.5 * l.n_slab * l.dx;
  fill(slab_lo, l.n_slab, l.n_dense_t, l.dx, rho_dense);
  fill(slab_lo + l.n_slab * l.dx, l.n_light, l.n_light_t, l.light, rho_light);
}

template <int D>
Measurement measure(const ParamSet& ps, const Simulation<D>& sim, int) {
  const auto& p = sim.particles;
  const double c_light = std::sqrt(ps.real("gamma") * ps.real("p0"));  // rho_light = 1
  const BlipProbe<D>* probe = find_module<BlipProbe>(sim);
  double v_max = 0.0, p_blip = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    v_max = std::max(v_max, p.vel[i].norm());
    p_blip = std::max(p_blip, std::abs(sim.hydro.eos.pressure(p.rho[i], p.u[i]) / ps.real("p0") - 1.0));
  }
  Measurement m;
  m.metrics["v_noise"] = std::max(rms_speed(p), probe->v_rms_peak) / c_light;
  m.metrics["v_max_end"] = v_max / c_light;
  m.metrics["p_blip_end"] = p_blip;
  double h_lo = INFINITY, h_hi = 0.0;
  for (double h : p.h) h_lo = std::min(h_lo, h), h_hi = std::max(h_hi, h);
  m.metrics["h_ratio"] = h_hi / h_lo;
  return m;
}

RunSpec run(long dim, long nx) {
  return {"d" + std::to_string(dim) + "_n" + std::to_string(nx), "contact_" + std::to_string(dim) + "d",
          static_cast<double>(nx), {"dim=" + std::to_string(dim), "nx=" + std::to_string(nx)}};
}

// 3D at nx 32: a slab of four dense rows (every dense kernel reaches both contacts); 64 (8 rows)
// from the standard tier on.
std::vector<RunSpec> runs(Tier t) {
  if (t == Tier::smoke) return {run(2, 64), run(3, 32)};
  return {run(2, 64), run(2, 128), run(3, 32), run(3, 64)};
}

}  // namespace

APRSPH_PROBLEM(mixed_h_contact) {
  Problem p;
  p.name = "mixed_h_contact";
  p.summary = "contact at rest with density ratio 64 (h jumps 8x in 2D, 4x in 3D): noise, momentum, energy";
  p.dims = {2, 3};
  p.declare = declare;
  p.particle_estimate = [](const ParamSet& ps, int dim) {
    return dim == 2 ? particle_estimate<2>(ps) : particle_estimate<3>(ps);
  };
  p.bind([](const ParamSet& ps, auto& sim, bool fresh) { setup(ps, sim, fresh); },
         [](const ParamSet& ps, const auto& sim, int k) { return measure(ps, sim, k); });
  p.runs = runs;
  const std::vector<Tier> st{Tier::smoke, Tier::standard, Tier::full};
  const std::string open = "neighbour_opening", sym = "break_symmetry";
  p.checks = {
      {"momentum_d2", "momentum_drift_max", "d2_n64", CheckKind::conservation_bound, 1e-14, 0.0, st,
       "global steps and antisymmetric pair forces conserve momentum to round-off however h jumps: largest over "
       "the run 1.7e-17 of sum m(|v| + c) (1.9e-18 at the end); bound 1e-14 as the other problems'; pairs missed at the edge of the larger "
       "kernel give 4.6e-3, an asymmetric force 2.4e-14",
       {open, sym}},
      {"momentum_d3", "momentum_drift_max", "d3_n32", CheckKind::conservation_bound, 1e-14, 0.0, st,
       "3D, h jumping by 4: largest over the run 2.5e-17; bound 1e-14; missed pairs give 3.9e-4 (an asymmetric force gives "
       "2.0e-17: the slab's mirror symmetry cancels it; energy and noise catch it)",
       {open}},
      {"energy_d2", "energy_drift_max", "d2_n64", CheckKind::conservation_bound, 2.5e-4, 0.0, st,
       "kinetic + thermal: the leapfrog error of the contact's velocity noise, largest over the run 1.21e-4; bound 2.1x; "
       "missed pairs give 3.8e-3, an asymmetric force 0.60",
       {open, sym}},
      {"energy_d3", "energy_drift_max", "d3_n32", CheckKind::conservation_bound, 9e-4, 0.0, st,
       "3D: largest over the run 5.0e-4 (4.36e-4 at the end); bound 1.8x; missed pairs give 4.9e-3, an asymmetric force 0.51", {open, sym}},
      {"v_noise_d2", "v_noise", "d2_n64", CheckKind::below, 0.125, 0.0, st,
       "peak rms speed over the light sound speed, every step: measured 0.103, the pressure blip of the "
       "smoothed density (60% at the end) pushing the contact (Price 2008); standard SPH's known failing at "
       "a density ratio of 64, a regression gate at 1.21x; an asymmetric force gives 0.219",
       {sym}},
      {"v_noise_d3", "v_noise", "d3_n32", CheckKind::below, 0.13, 0.0, st,
       "3D: measured 0.106 (blip 68%); bound 1.23x; an asymmetric force gives 0.225", {sym}},
      invariant_check("neighbours", "d2_n64", st,
                      "every pair within the larger kernel, r < R max(h_i, h_j), found by the tree's walk, its cell "
                      "cache and its gather, on 256 particles every 10 steps against brute force: 0 violations; "
                      "opening nodes by the query's own h misses pairs at the contact from the first step",
                      {open}),
      invariant_check("neighbours", "d3_n32", st, "as in 2D; missed pairs from the first step", {open}),
      invariant_check("h_rho", "d3_n32", st,
                      "h and rho obey rho h^d = m h_fact^d and the kernel sum at h reproduces rho within the h-rho "
                      "iteration's stopping bound (8 d h_tolerance), on 256 particles every 10 steps: 0 violations; "
                      "a density sum without the particle's own W(0) is 24% off from the first step",
                      {"density_no_self"}),
  };
  return p;
}
