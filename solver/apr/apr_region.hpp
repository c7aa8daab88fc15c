// AprRegion<D>: nested refinement zones (spheres, discs, intervals) about a centre that is fixed,
// moves, or follows a particle, a point or the centre of mass; maps a position to a zone depth.
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>

#include "solver/core/box.hpp"
#include "solver/core/vec.hpp"
#include "solver/particles/particle_set.hpp"
#include "solver/particles/point_mass_set.hpp"

namespace aprsph {

// How the centre of a region is found at time t.
enum class RegionKind : std::uint8_t {
  fixed,           // centre
  moving,          // centre + velocity t, wrapped on periodic axes
  track_particle,  // the position of the particle whose id is `particle_id`
  track_point,     // point(t): a position supplied by the caller
  centre_of_mass,  // centre of mass of all particles (circular mean on periodic axes)
  track_point_mass,     // the point mass whose id is `particle_id` (a star, a planet, a perturber)
  point_mass_com,       // the centre of mass of the point masses (a binary's)
};

template <int D>
struct AprRegion {
  RegionKind kind = RegionKind::fixed;
  Vec<D> centre = Vec<D>::Zero();
  Vec<D> velocity = Vec<D>::Zero();
  ParticleId particle_id = 0;
  std::function<Vec<D>(double)> point;
  // Zone k (k = 1..levels) has radius inner_radius + (levels - k) shell_width, so the innermost
  // zone (radius inner_radius) has depth `levels` and each shell outwards one less.
  double inner_radius = 0.1;
  double shell_width = 0.1;
  int levels = 1;

  // Where the centre sits at time t (the state of `p`, or of the point masses `pm`, is used by the
  // tracking kinds). A tracked particle that was split or merged is followed through parent_id to
  // a descendant, so `particle_id` and `centre` are updated to the last position seen.
  Vec<D> update_centre(const ParticleSet<D>& p, const Box<D>& box, double t, const PointMassSet<D>* pm = nullptr);

  // Number of zones containing x whose radii are offset by dr (dr > 0 grows every zone; used for
  // the merge hysteresis). Also returns the outward unit normal n = (x - c)/|x - c| and r = |x - c|. Test-only:
  // `raw_distance` (InjectedDefects::apr_zone_raw_distance) measures x - c without the minimum
  // image, right only while the zone keeps clear of the periodic edges.
  int depth(const Vec<D>& x, const Vec<D>& c, const Box<D>& box, double dr, Vec<D>* normal = nullptr,
            bool raw_distance = false, double* distance = nullptr) const {
    const Vec<D> s = raw_distance ? Vec<D>(x - c) : box.separation(x, c);
    const double r = s.norm();
    if (distance) *distance = r;
    if (normal) {
      if (r > 0.0) *normal = s / r;
      else *normal = Vec<D>::UnitX();  // at the centre every direction is normal to the boundary
    }
    int d = 0;
    for (int k = 1; k <= levels; ++k)
      if (r < inner_radius + (levels - k) * shell_width + dr) d = k;
    return d;
  }

  double outer_radius() const { return inner_radius + (levels - 1) * shell_width; }
};

namespace detail {

// Centre of mass with the circular mean on periodic axes (Bai & Breen 2008, J. Graphics Tools 13),
// so a clump straddling a periodic edge has its centre inside the clump.
template <int D>
Vec<D> centre_of_mass(const ParticleSet<D>& p, const Box<D>& box) {
  Vec<D> lin = Vec<D>::Zero(), cs = Vec<D>::Zero(), sn = Vec<D>::Zero();
  double m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    m += p.mass[i];
    for (int k = 0; k < D; ++k) {
      if (!box.periodic[k]) {
        lin[k] += p.mass[i] * p.pos[i][k];
        continue;
      }
      const double theta = 2.0 * M_PI * (p.pos[i][k] - box.lo[k]) / box.length(k);
      cs[k] += p.mass[i] * std::cos(theta);
      sn[k] += p.mass[i] * std::sin(theta);
    }
  }
  Vec<D> c;
  for (int k = 0; k < D; ++k) {
    if (!box.periodic[k]) {
      c[k] = m > 0.0 ? lin[k] / m : 0.0;
      continue;
    }
    double theta = std::atan2(sn[k], cs[k]);
    if (theta < 0.0) theta += 2.0 * M_PI;
    c[k] = box.lo[k] + theta / (2.0 * M_PI) * box.length(k);
  }
  box.wrap(c);
  return c;
}

}  // namespace detail

template <int D>
Vec<D> AprRegion<D>::update_centre(const ParticleSet<D>& p, const Box<D>& box, double t, const PointMassSet<D>* pm) {
  Vec<D> c = centre;
  switch (kind) {
    case RegionKind::track_point_mass:
      if (pm)
        for (std::size_t k = 0; k < pm->size(); ++k)
          if (pm->id[k] == particle_id) return centre = pm->pos[k];
      break;  // not found (or no point masses): stay where it was last seen
    case RegionKind::point_mass_com:
      if (pm && !pm->empty()) return centre = pm->centre_of_mass();
      break;
    case RegionKind::fixed:
      break;
    case RegionKind::moving:
      c = centre + velocity * t;
      break;
    case RegionKind::track_particle:
      // O(N) per update for the one tracked particle, never per particle.
      for (int hop = 0; hop < 128; ++hop) {
        for (std::size_t i = 0; i < p.size(); ++i)
          if (p.id[i] == particle_id) return centre = p.pos[i];
        bool found = false;
        for (std::size_t i = 0; i < p.size() && !found && p.apr_enabled(); ++i)
          if (p.parent_id[i] == particle_id) particle_id = p.id[i], found = true;
        if (!found) break;  // gone for good: stay at the last position seen
      }
      break;
    case RegionKind::track_point:
      c = point(t);
      break;
    case RegionKind::centre_of_mass:
      return detail::centre_of_mass(p, box);
  }
  box.wrap(c);
  return c;
}

}  // namespace aprsph
