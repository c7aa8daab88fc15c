// AprConfig<D>: every setting of adaptive particle refinement, with validation that names the bad field.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "solver/apr/apr_region.hpp"
#include "solver/core/defects.hpp"
#include "solver/core/error.hpp"
#include "solver/kernels/kernels.hpp"

namespace aprsph {

// Nealon & Price (2025) rule 3: refinement has default level 0 and finer zones; derefinement has
// default level max_level and coarser zones. One direction per simulation, as in Phantom.
enum class AprMode : std::uint8_t { refine, derefine };

// What a merge does with the pair's internal spin sum_k m_k (x_k - x_c) x (v_k - v_c), which a
// single particle cannot carry.
enum class AngularMode : std::uint8_t {
  report,        // merge anyway; the spin destroyed is summed in the ledger (Phantom's behaviour)
  redistribute,  // hand the spin to nearby particles as a rigid rotation (apr_spin.hpp); exact
};

template <int D>
struct AprConfig {
  std::vector<AprRegion<D>> regions;
  AprMode mode = AprMode::refine;
  int max_level = 10;  // finest level allowed; the default level in derefine mode
  // Put the kinetic energy destroyed by a merge, mu/2 |v1 - v2|^2, into the merged particle's
  // internal energy so kinetic + thermal is conserved to round-off.
  bool energy_conserving_merge = true;
  AngularMode angular_mode = AngularMode::report;
  // Hysteresis: a pair merges only if its centre of mass is at least `buffer` beyond the zone
  // boundary, so children that hover at the boundary are not merged straight back.
  double buffer = 0.0;
  // Split separation d = min(split_h_factor h, split_nn_factor r_nn) between the two children.
  double split_h_factor = 0.2;
  double split_nn_factor = 0.35;
  // Curvature correction (split_curvature_shift in apr_split.hpp): both children of a split also
  // move by (a^2/2) div(t t), a = d/2, for the split direction field t of the zone (tangent
  // planes of concentric spheres), which cancels the second-order density change of splitting
  // along a field that turns; the shifts of all children of one update then lose their net
  // centre of mass and spin (restore_centre_and_spin). Off: Nealon & Price's placement.
  bool split_curvature = false;
  // Viscosity alpha new children start with at least (negative: the parent's). The catalogue
  // uses alpha_max: the switch then decays it over ~h / (0.1 c_s), and the split noise with it
  // (1D Sod in the zone: L1(v) 1.45e-2 -> 9.1e-3, L1(rho) 5.80e-3 -> 4.99e-3).
  double child_alpha = -1.0;
  // Neighbours searched within this many h for the spin redistribution.
  double spin_radius_h = 2.0;
  // A pair found by the merge tree is merged only if its two particles are closer than
  // merge_radius_h times the smaller h. With individual timesteps only the synchronised particles
  // are candidates, and two-per-leaf pairing of a sparse set can pick particles far apart, whose
  // centre of mass may sit on another particle (a 1D derefine run then collapsed h to 1e-13).
  double merge_radius_h = 1.5;
  // Siblings first: two candidates of one level with the same parent are paired before the
  // kd-tree pairs the rest. Children that travelled together (a zone sweeping through a gas) then
  // merge back into their parent's place; the tree alone paired non-siblings in 2D and 3D whose
  // centre of mass could fall a third of a spacing from another particle (Mach-2 sweep: 2D peak
  // blip 18.9 -> 3.1%, 3D 14.1 -> 1.6%, v_noise 2.0 -> 0.44% and 1.1 -> 0.15%).
  bool merge_siblings = true;
  // h ramp: a particle within h_ramp coarse smoothing lengths inside its zone boundary takes a
  // larger h, up to that of the next coarser level at the boundary (smoothstep in depth), so its
  // kernel samples the coarse particles beyond as well as they sample it. 0: off.
  double h_ramp = 0.0;
  // With the ramp on: h multiplier at the boundary on both sides, smoothstep back to 1 over the
  // ramp width (set_h_scale). 1: off.
  double h_boost = 1.0;
  // Relaxation of new children only (apr_relax.hpp): `relax_iterations` shifting steps
  // dx = -relax_factor h^2 grad(rho)/rho (Lind et al. 2012) of each pair's separation, at the
  // children's own h, and with relax_translate of its centre of mass too, at the h the ramp gives
  // them, after which the centre of mass and angular momentum of all new children together are
  // restored. Momentum is untouched. 0: off.
  int relax_iterations = 0;
  double relax_factor = 0.1;
  bool relax_translate = true;
  // Children whose kernel sees |grad rho| h / rho above this are not shifted (see apr_relax.hpp).
  double relax_gradient_limit = INFINITY;
  // Kernel used by the relaxation's density estimate (Apr<D> copies the simulation's).
  kernels::KernelKind kernel = kernels::KernelKind::quintic;
  // Test-only: injected defects (Apr<D> copies the simulation's); all off in production.
  InjectedDefects defects;

  int default_level() const { return mode == AprMode::refine ? 0 : max_level; }

  // Throws InputError naming the first bad field.
  //
  // Zones are not bounded by the periodic lengths. AprRegion::depth tests the minimum-image
  // distance r to the centre, which is the distance to the centre's nearest periodic image, so a
  // zone of any radius R is the union of the sphere and its periodic images: in a periodic tube
  // narrower than 2 R, a slab with curved caps that covers the whole cross-section where R exceeds
  // the distance to the section's farthest point. Everything downstream uses that one test:
  // - membership, and the split normal (the nearest image's radial direction: the union's outward
  //   normal, except on the creases where two images meet, where it is one side's);
  // - the merge buffer: growing every image by the buffer (refine mode) grows the union by exactly
  //   the buffer; shrinking them (derefine) shrinks it by at least the buffer, i.e. merges less;
  // - the h-ramp depth R - r: exact where the nearest boundary point lies on the nearest image's
  //   sphere, an underestimate near a crease (the ramp reaches a little deeper there).
  // What is ill-posed is a radius, shell width or buffer that is not finite: depth() forms
  // inner_radius + (levels - k) shell_width +- margin, an infinite term gives 0 * inf or
  // inf - inf = NaN, and NaN compares as "outside" (one level with shell_width = inf had no zone).
  void validate() const {
    auto fail = [](const std::string& field, const std::string& why) {
      throw InputError("apr." + field + " " + why);
    };
    if (max_level < 1 || max_level > 60) fail("max_level", "must be in [1, 60] (mass ratio 2^max_level)");
    if (!(buffer >= 0.0 && std::isfinite(buffer))) fail("buffer", "must be finite and >= 0");
    if (!(split_h_factor > 0.0)) fail("split_h_factor", "must be > 0");
    // 0.5 r_nn puts 1D children exactly on the lattice of half the spacing.
    if (!(split_nn_factor > 0.0 && split_nn_factor <= 0.5)) fail("split_nn_factor", "must be in (0, 0.5]");
    if (relax_iterations < 0) fail("relax_iterations", "must be >= 0");
    if (!(relax_factor >= 0.0 && relax_factor <= 1.0)) fail("relax_factor", "must be in [0, 1]");
    if (!(spin_radius_h > 0.0)) fail("spin_radius_h", "must be > 0");
    if (!(merge_radius_h > 0.0)) fail("merge_radius_h", "must be > 0");
    if (!(h_ramp >= 0.0)) fail("h_ramp", "must be >= 0");
    if (!(h_boost >= 1.0 && h_boost <= 2.0)) fail("h_boost", "must be in [1, 2]");
    if (!(relax_gradient_limit > 0.0)) fail("relax_gradient_limit", "must be > 0");
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const auto& g = regions[r];
      const std::string f = "regions[" + std::to_string(r) + "].";
      if (g.levels < 1 || g.levels > max_level) fail(f + "levels", "must be in [1, max_level]");
      if (!(g.inner_radius > 0.0 && std::isfinite(g.inner_radius))) fail(f + "inner_radius", "must be finite and > 0");
      if (g.levels > 1 && !(g.shell_width > 0.0)) fail(f + "shell_width", "must be > 0 with several levels");
      if (!std::isfinite(g.shell_width))
        fail(f + "shell_width", "must be finite, also with one level (0 * inf = NaN would empty the innermost zone)");
      if (g.kind == RegionKind::track_point && !g.point) fail(f + "point", "must be set for a track_point region");
      if ((g.kind == RegionKind::track_particle || g.kind == RegionKind::track_point_mass) && g.particle_id == 0)
        fail(f + "particle_id", "must be set for a region that tracks a particle or point mass");
    }
  }
};

}  // namespace aprsph
