// The shared block of `apr.*` parameters of the catalogue's APR problems: declared once, turned
// into an AprConfig<D> and an Apr module, and described as ZoneInfo for the report's profiles.
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "solver/apr/apr.hpp"
#include "solver/apr/apr_zones.hpp"
#include "verification/problem.hpp"

namespace aprsph::verification {

// Declares apr.* with the given defaults. Lengths are absolute (box units); the zone's centre is
// (apr.centre_x, box centre on the other axes) and moves with apr.velocity_x (kind "moving").
// Defaults are the catalogue's chosen remedies (see the remedy runs of apr_static_box):
// - children d = 0.5 r_nn apart (on the half-spacing lattice in 1D; the plain 0.2 h makes 1D
//   pairs that drive u negative) and a merge buffer (without it children hovering at the boundary
//   merge straight back and, in 2D, produced a particle at 22x the density);
// - the h ramp over 8 coarse h inside each boundary (AprConfig::h_ramp), with mass-based h: the
//   fine particles near the boundary sample the coarse lattice with the coarse h. Static-box blip
//   9.0 -> 1.7% in 1D, 14 -> 1.2% in 2D; number-density h, the previous default, gave 6.6 / 5.0%
//   and is worse combined with the ramp;
// - in 1D the Thomas & Couchman force gradient (peak_gradient, resolve_apr_defaults): with the
//   ramp a 1D fine particle has h = 2 fine spacings, where the quintic pairs;
// - new children start with alpha_max (apr.child_alpha_max): the switch decays it within ~30
//   steps and the split noise with it (1D Sod in the zone: L1(v) 1.45e-2 -> 9.1e-3);
// - 20 relaxation iterations of new children (factor 0.3), pairs translating as well as
//   separating (apr.relax_translate; apr_relax.hpp): static-box blip 1D 1.76 -> 1.16%, 2D
//   0.93 -> 0.57%, 3D 10^3 2.66 -> 0.81%, 16^3 1.13 -> 0.49%; children that see a resolved
//   gradient (|grad rho| h / rho > 0.05) are left alone. The limit was 0.1 before the
//   translation; at 0.05 it also stops the separation of children at the boundary whose own
//   kernel sees the coarse lattice (1D Sod in the zone: L1(rho) 5.20e-3 -> 4.74e-3, 1.06x the fine
//   tube; sound-wave reflection 5.6e-3 -> 3.7e-3), at the cost of the Mach-2 sweep's lone
//   leading-edge pairs, which now stay as split (velocity noise 0.54 -> 0.95%).
inline void declare_apr_params(ParamSet& p, long levels = 0, double radius = 0.25, double centre_x = 0.5,
                               double buffer = 0.02) {
  using P = ParamSet;
  p.declare("apr.levels", levels, "refinement levels in the zone (0: APR off)", P::in_range(0, 10));
  p.declare("apr.mode", std::string("refine"), "refine: the zone is finer; derefine: the zone is coarser",
            P::one_of({"refine", "derefine"}));
  p.declare("apr.radius", radius, "radius of the innermost zone", P::greater_than(0.0));
  p.declare("apr.shell_width", 0.1, "width of each further shell (levels > 1)", P::greater_than(0.0));
  p.declare("apr.centre_x", centre_x, "x of the zone centre at t = 0 (other axes: box centre)",
            P::any_finite());
  p.declare("apr.velocity_x", 0.0, "x velocity of the zone centre (0: fixed zone)", P::any_finite());
  p.declare("apr.buffer", buffer, "merge hysteresis: pairs merge only this far beyond the boundary", P::at_least(0.0));
  p.declare("apr.split_h_factor", 1.0, "child separation d = min(split_h_factor h, split_nn_factor r_nn)",
            P::greater_than(0.0));
  p.declare("apr.split_nn_factor", 0.5, "see apr.split_h_factor", P::in_range(1e-6, 0.5));
  p.declare("apr.split_curvature", true,
            "children also shift by (a^2/2) div(t t), cancelling the density change of splitting along the "
            "zone's turning tangent field (false: Nealon & Price's placement)");
  p.declare("apr.child_alpha_max", true, "new children start with the viscosity alpha_max (false: the parent's alpha)");
  p.declare("apr.energy_merge", true, "merge puts mu/2 |dv|^2 into heat (energy conserving)");
  p.declare("apr.angular", std::string("report"),
            "the spin a merge destroys: report (summed in the ledger, as Phantom) or redistribute (a rigid "
            "rotation of the neighbours takes it up exactly)",
            P::one_of({"report", "redistribute"}));
  p.declare("apr.merge_siblings", true,
            "merge pairs two children of one parent first, the kd-tree the rest (false: the kd-tree pairs all)");
  p.declare("apr.h_ramp", 8.0, "h ramp width inside a zone boundary, in coarse smoothing lengths (0: off)",
            P::at_least(0.0));
  p.declare("apr.h_boost", 1.0, "h multiplier at a zone boundary, both sides, back to 1 over the ramp (1: off)",
            P::in_range(1.0, 2.0));
  p.declare("apr.relax_iterations", 20L, "shifting iterations applied to new children only (0: none)",
            P::in_range(0, 50));
  p.declare("apr.relax_gradient_limit", 0.05,
            "children seeing |grad rho| h / rho above this are not relaxed (a shock or contact)", P::greater_than(0.0));
  p.declare("apr.relax_factor", 0.3, "shift per iteration, dx = -relax_factor h^2 grad(rho)/rho",
            P::in_range(0.0, 1.0));
  p.declare("apr.relax_translate", true,
            "relaxation also moves pairs' centres of mass (at the ramped h), restoring the new children's "
            "centre of mass and spin together (false: each pair about its own centre)");
}

inline bool apr_on(const ParamSet& p) { return p.integer("apr.levels") > 0; }

// An upper bound on the particle count with the zone refined (for the size check before a run):
// `n` particles, at most `max_number_density` per unit volume, in a box with these side lengths.
// A split makes two children, so a particle within the boundary of level k (radius R_k, the
// outermost k = 1) is at most 2^k particles; each boundary is widened by the merge buffer
// (children merge only beyond it) plus one mean spacing (a lattice's points in a ball exceed its
// volume times the density by up to a row), and a ball's volume is clipped to the box. Summed over
// the nested balls: n + sum_k N(R_k) (2^k - 2^(k-1)). A derefined zone only removes particles.
inline double apr_count_bound(const ParamSet& p, double n, double max_number_density, const std::vector<double>& lengths) {
  if (!apr_on(p) || p.text("apr.mode") == "derefine") return n;
  const int dim = static_cast<int>(lengths.size());
  const long levels = p.integer("apr.levels");
  const double spacing = std::pow(max_number_density, -1.0 / dim);
  const double pi = std::acos(-1.0);
  double total = n;
  for (long k = 1; k <= levels; ++k) {
    const double r =
        p.real("apr.radius") + (levels - k) * p.real("apr.shell_width") + p.real("apr.buffer") + spacing;
    const double ball = dim == 1 ? 2 * r : dim == 2 ? pi * r * r : 4.0 / 3.0 * pi * r * r * r;
    double clipped = 1.0;
    for (double l : lengths) clipped *= std::min(2 * r, l);
    total += std::min(n, std::min(ball, clipped) * max_number_density) * std::ldexp(1.0, static_cast<int>(k) - 1);
  }
  return total;
}

// Defaults that depend on other parameters, applied before a run (execute_run); a value the user
// set wins.
// - 1D takes the peak gradient: the ramp gives a fine particle the coarse h, 2 fine spacings in
//   1D, where the quintic pairs (two Sod siblings collapsed); in 2D and 3D (1.41 and 1.26
//   spacings) it only adds noise (2D static box v_noise 0.46 -> 1.6%, blip 0.93 -> 1.25%).
inline void resolve_apr_defaults(ParamSet& p) {
  if (!p.has("apr.levels")) return;
  auto unset = [&p](const char* name) { return p.has(name) && !p.specs().at(name).set_by_user; };
  if (p.integer("dim") == 1 && unset("peak_gradient")) p.set_default("peak_gradient", true);
}

template <int D>
Vec<D> apr_centre0(const ParamSet& p, const Box<D>& box) {
  Vec<D> c = 0.5 * (box.lo + box.hi);
  c[0] = p.real("apr.centre_x");
  return c;
}

template <int D>
AprConfig<D> apr_config_from(const ParamSet& p, const Box<D>& box) {
  AprConfig<D> c;
  AprRegion<D> r;
  const double v = p.real("apr.velocity_x");
  r.kind = v != 0.0 ? RegionKind::moving : RegionKind::fixed;
  r.centre = apr_centre0(p, box);
  r.velocity = Vec<D>::Zero();
  r.velocity[0] = v;
  r.inner_radius = p.real("apr.radius");
  r.shell_width = p.real("apr.shell_width");
  r.levels = static_cast<int>(p.integer("apr.levels"));
  c.regions.push_back(r);
  c.mode = p.text("apr.mode") == "derefine" ? AprMode::derefine : AprMode::refine;
  c.max_level = r.levels;
  c.buffer = p.real("apr.buffer");
  c.split_h_factor = p.real("apr.split_h_factor");
  c.split_nn_factor = p.real("apr.split_nn_factor");
  c.split_curvature = p.boolean("apr.split_curvature");
  c.child_alpha = p.boolean("apr.child_alpha_max") ? p.real("alpha_max") : -1.0;
  c.energy_conserving_merge = p.boolean("apr.energy_merge");
  c.angular_mode = p.text("apr.angular") == "redistribute" ? AngularMode::redistribute : AngularMode::report;
  c.merge_siblings = p.boolean("apr.merge_siblings");
  c.relax_iterations = static_cast<int>(p.integer("apr.relax_iterations"));
  c.h_ramp = p.real("apr.h_ramp");
  c.h_boost = p.real("apr.h_boost");
  c.relax_factor = p.real("apr.relax_factor");
  c.relax_gradient_limit = p.real("apr.relax_gradient_limit");
  c.relax_translate = p.boolean("apr.relax_translate");
  return c;
}

// Adds the Apr module when apr.levels > 0 (call from a problem's setup, fresh or restart).
template <int D>
void add_apr_module(const ParamSet& p, Simulation<D>& sim) {
  if (!apr_on(p)) return;
  sim.add_module(std::make_unique<Apr<D>>(apr_config_from<D>(p, sim.box)));
}

// Adds the Apr module with its zone on point mass k (RegionKind::track_point_mass: a planet, a
// perturber) when apr.levels > 0.
template <int D>
void add_apr_zone_on_point_mass(const ParamSet& p, Simulation<D>& sim, std::size_t k) {
  if (!apr_on(p)) return;
  AprConfig<D> cfg = apr_config_from<D>(p, sim.box);
  auto& region = cfg.regions.front();
  region.kind = RegionKind::track_point_mass;
  region.particle_id = sim.point_masses.id[k];
  region.centre = sim.point_masses.pos[k];
  sim.add_module(std::make_unique<Apr<D>>(cfg));
}

// Zone centre at time t and the boundary radii, outermost first.
template <int D>
Vec<D> apr_centre_at(const ParamSet& p, const Box<D>& box, double t) {
  Vec<D> c = apr_centre0(p, box);
  c[0] += p.real("apr.velocity_x") * t;
  box.wrap(c);
  return c;
}

inline std::vector<double> apr_radii(const ParamSet& p) {
  std::vector<double> r;
  const long n = p.integer("apr.levels");
  for (long k = 1; k <= n; ++k) r.push_back(p.real("apr.radius") + (n - k) * p.real("apr.shell_width"));
  return r;
}

// The zone (apr_radii) about c for the report's profiles; empty without APR.
template <int D>
std::vector<ZoneInfo> apr_zone_info_at(const ParamSet& p, const Vec<D>& c) {
  if (!apr_on(p)) return {};
  ZoneInfo z;
  for (int k = 0; k < D; ++k) z.centre.push_back(c[k]);
  z.radii = apr_radii(p);
  return {z};
}

template <int D>
std::vector<ZoneInfo> apr_zone_info(const ParamSet& p, const Simulation<D>& sim) {
  return apr_zone_info_at<D>(p, apr_centre_at<D>(p, sim.box, sim.time));
}

// A run of a disc problem with a zone: dimension, disc.n and apr.levels, then further overrides.
inline RunSpec disc_apr_run(const std::string& label, const std::string& variant, long dim, long n, long levels,
                            std::vector<std::string> extra = {}) {
  std::vector<std::string> o{"dim=" + std::to_string(dim), "disc.n=" + std::to_string(n),
                             "apr.levels=" + std::to_string(levels)};
  o.insert(o.end(), extra.begin(), extra.end());
  return {label, variant, static_cast<double>(n), o};
}

// An ensemble of disc_apr_run: the same run at disc.seed = 0 .. seeds - 1 (the initial azimuths
// rotated), labelled stem_sK, so that every APR-against-fine difference can be set against the fine
// runs' own scatter (the report groups runs by the label without _sK).
inline void add_seed_ensemble(std::vector<RunSpec>& v, const std::string& stem, const std::string& variant, long dim,
                              long n, long levels, const std::vector<std::string>& extra, int seeds) {
  for (int k = 0; k < seeds; ++k) {
    std::vector<std::string> o = extra;
    o.push_back("disc.seed=" + std::to_string(k));
    v.push_back(disc_apr_run(stem + "_s" + std::to_string(k), variant, dim, n, levels, o));
  }
}

// APR's mass and id invariants in a run whose sinks accrete (circumbinary_disc, planet_disc).
inline std::vector<Check> sink_apr_invariant_checks(const std::string& run, const std::vector<Tier>& tiers) {
  return {invariant_check("mass", run, tiers,
                          "every particle's mass times 2^level is the disc's particle mass, exactly, through splits, "
                          "merges and accretion, every 10 steps: 0 violations; children taking m (1/2 +- 2^-20) "
                          "break it at the first check",
                          {"apr_child_mass"}),
          invariant_check("ids", run, tiers,
                          "IDs unique over gas and sinks, every 10 steps: 0 duplicates; two children given one ID "
                          "break it at the first check",
                          {"apr_duplicate_id"})};
}

}  // namespace aprsph::verification
