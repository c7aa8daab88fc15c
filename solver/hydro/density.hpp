// Density and smoothing length solved together (grad-h SPH): rho_i = sum_j m_j W(r_ij, h_i) and
// h_i = h_fact (m_i/rho_i)^(1/d), by Newton-Raphson with a bisection fallback (Price 2012,
// J. Comp. Phys. 231, 759, sec. 3.1.1-3.1.3; Springel & Hernquist 2002 for Omega). Optionally
// h_i = h_fact n_i^(-1/d) from the number density n_i = sum_j W(r_ij, h_i) (Hopkins 2013,
// MNRAS 428, 2840, sec. 2), with rho_i still the mass-weighted sum; see HydroConfig.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "solver/core/defects.hpp"
#include "solver/core/error.hpp"
#include "solver/hydro/hydro_config.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"

namespace aprsph {

template <int D>
inline double density_from_h(double m, double h, double h_fact) {
  const double q = h_fact / h;
  return D == 1 ? m * q : D == 2 ? m * q * q : m * q * q * q;
}

// Neighbours are gathered within this factor of the kernel radius, so h may grow a little
// during the iteration without a new search. Only the cost depends on it, not the results (the sums
// take the candidates with r < support h in tree order). An h that grows past it is re-filtered from
// the cell cache or, beyond the cache, re-gathered from the tree. Measured on a jittered 3D lattice,
// quintic, one thread (density pass per particle): 1.05 3.41 us, 1.03 3.28, 1.02 3.06, 1.01 3.02,
// 1.0 3.80 (re-searches); 1.02 leaves room for the growth of h in an expansion.
constexpr double kSearchFactor = 1.02;

struct DensityStats {
  long iterations = 0;    // total Newton/bisection iterations
  long neighbours = 0;    // total neighbours within the kernel support
  long re_searches = 0;   // tree re-walks because h outgrew the cached search radius
};

namespace detail {

// One particle's neighbour candidates reduced to what the h iteration needs: distance, mass and
// m_j (v_i - v_j).(x_i - x_j) / r for the velocity divergence (mvr; vr is the same without m_j,
// filled only for number-density smoothing lengths).
struct Candidates {
  std::vector<double> r, m, mvr, vr;
  mutable std::vector<double> f, df;  // scratch of density_sums: the kernel at each candidate
  bool with_vr = false;
  bool drop_self = false;  // test-only (InjectedDefects::density_no_self): leave out the particle itself
  template <int D>
  void fill(const ParticleSet<D>& p, const std::vector<Vec<D>>& vel, int i, const std::vector<Neighbour<D>>& nb) {
    r.clear();
    m.clear();
    mvr.clear();
    vr.clear();
    for (const auto& n : nb) {
      if (drop_self && n.j == i) continue;
      const double rr = std::sqrt(n.r2);
      const double vdx = (vel[i] - vel[n.j]).dot(n.dx);
      r.push_back(rr);
      m.push_back(p.mass[n.j]);
      mvr.push_back(rr > 0.0 ? p.mass[n.j] * vdx / rr : 0.0);
      if (with_vr) vr.push_back(rr > 0.0 ? vdx / rr : 0.0);
    }
  }
  // The same from a cell cache: the entries within `search` of particle i, in cache order.
  template <int D>
  void fill_cached(const ParticleSet<D>& p, const std::vector<Vec<D>>& vel, int i, CellCache<D>& c,
                   double search) {
    r.clear();
    m.clear();
    mvr.clear();
    const Vec<D> xi = p.pos[i];
    const Vec<D> vi = vel[i];
    c.select(xi, search * search, sel);
    if (drop_self) sel.erase(std::remove_if(sel.begin(), sel.end(), [&](int k) { return c.j[k] == i; }), sel.end());
    const int ns = static_cast<int>(sel.size());
    r.resize(ns);
    m.resize(ns);
    mvr.resize(ns);
    vr.resize(with_vr ? ns : 0);
    for (int a = 0; a < ns; ++a) {
      const int k = sel[a];
      const Vec<D> dx = c.dx(xi, k);
      const int j = c.j[k];
      const double rr = std::sqrt(c.r2[k]);
      r[a] = rr;
      m[a] = p.mass[j];
      const double vdx = (vi - vel[j]).dot(dx);
      mvr[a] = rr > 0.0 ? p.mass[j] * vdx / rr : 0.0;
      if (with_vr) vr[a] = rr > 0.0 ? vdx / rr : 0.0;
    }
  }
  std::vector<int> sel;
};

struct Sums {
  double rho = 0.0, drho_dh = 0.0, divv_raw = 0.0;  // divv_raw = sum m_j v_ij.rhat dW/dr
  double n = 0.0, dn_dh = 0.0, divv_n_raw = 0.0;    // the same without m_j (kNumber only)
  int count = 0;
};

// Kernel sums at trial h: rho(h), d rho/dh (Price 2012 eq. 28) and the divergence sum; with
// kNumber also the number density n(h), dn/dh and the unweighted divergence sum.
template <class K, int D, bool kNumber = false>
inline Sums density_sums(const Candidates& c, double h) {
  Sums s;
  const double hinv = 1.0 / h;
  double f_sum = 0.0, dh_sum = 0.0, dv_sum = 0.0;
  double nf_sum = 0.0, ndh_sum = 0.0, ndv_sum = 0.0;
  // The kernel's values first, in a loop of their own that the compiler vectorises (branch-free
  // shapes with the same bits); the sums then run in candidate order as before.
  const std::size_t n = c.r.size();
  c.f.resize(n);
  c.df.resize(n);
  double* __restrict fv = c.f.data();
  double* __restrict dfv = c.df.data();
  const double* __restrict rv = c.r.data();
  for (std::size_t k = 0; k < n; ++k) {
    const double q = rv[k] * hinv;
    fv[k] = K::f_flat(q);
    dfv[k] = K::df_flat(q);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double q = c.r[k] * hinv;
    if (q >= K::kSupport) continue;
    const double f = fv[k], df = dfv[k];
    f_sum += c.m[k] * f;
    dh_sum += c.m[k] * (D * f + q * df);
    dv_sum += c.mvr[k] * df;
    if constexpr (kNumber) {
      nf_sum += f;
      ndh_sum += D * f + q * df;
      ndv_sum += c.vr[k] * df;
    }
    ++s.count;
  }
  const double norm_hd = K::norm() * K::ipow(hinv);
  s.rho = norm_hd * f_sum;
  s.drho_dh = -norm_hd * hinv * dh_sum;
  s.divv_raw = norm_hd * hinv * dv_sum;
  if constexpr (kNumber) {
    s.n = norm_hd * nf_sum;
    s.dn_dh = -norm_hd * hinv * ndh_sum;
    s.divv_n_raw = norm_hd * hinv * ndv_sum;
  }
  return s;
}

}  // namespace detail

// Updates h, rho, omega and divv (with velocities `vel`) for the particles in `active`.
// Particles are processed by tree cell: one tree walk per cell fills a cache of candidates for all
// its particles, each particle then filters the cache by distance. The candidates come in tree order
// either way, so the sums (and results) are the same as with a per-particle gather.
template <int D>
DensityStats compute_density(ParticleSet<D>& p, const NeighbourTree<D>& tree, const Box<D>& box,
                             const HydroConfig& cfg, const std::vector<Vec<D>>& vel,
                             const std::vector<int>& active, const InjectedDefects& defects = {}) {
  return kernels::dispatch<D>(cfg.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    DensityStats total;
    const double h_max = 0.5 * box.min_periodic_length() / K::kSupport;
    const double half_lmin = 0.5 * tree.box().min_periodic_length();
    const int n_active = static_cast<int>(active.size());
    const bool use_cells = cfg.neighbour_cells && tree.size() == p.size();
    std::vector<int> cell_nodes, offsets, members;
    if (use_cells) tree.group_by_cell(active, kCellSize, cell_nodes, offsets, members);
    const int n_groups = use_cells ? static_cast<int>(cell_nodes.size()) : n_active;
    const bool number = cfg.number_density_h;
    const bool with_scale = p.h_scale.size() == p.size();
    if (number) p.enable_number_density();
    std::string failure;
    // vel named shared: clang 14 does not capture into the region what only nested lambdas use.
#pragma omp parallel if (n_active > kParallelPairThreshold<D>) shared(vel)
    {
      std::vector<Neighbour<D>> nb;
      detail::Candidates cand;
      cand.with_vr = number;
      cand.drop_self = defects.density_no_self;
      CellCache<D> cache;
      DensityStats local;
      // One particle's h-rho iteration; candidates from the cell cache while the search radius
      // stays within it (cache_radius), else from a tree gather.
      auto solve = [&](int i, CellCache<D>* cc, double cache_radius) {
        const double m = p.mass[i];
        // A per-particle constant on the h constraint (APR's h ramp): rho h^d = scale m h_fact^d.
        const double scale = with_scale ? p.h_scale[i] : 1.0;
        double h = p.h[i];
        double search = kSearchFactor * K::kSupport * h;
        auto find = [&] {
          if (cc && search <= cache_radius) {
            cand.fill_cached(p, vel, i, *cc, search);
          } else {
            tree.gather(p.pos[i], search, nb);
            cand.fill(p, vel, i, nb);
          }
          ++local.re_searches;
        };
        find();
        double hlo = 0.0, hhi = INFINITY;
        bool converged = false;
        detail::Sums sums;
        for (int it = 0; it < 100; ++it) {
          ++local.iterations;
          // The root of f(h) = sum - target(h): rho against h_fact^d m / h^d, or n against h_fact^d / h^d.
          sums = number ? detail::density_sums<K, D, true>(cand, h) : detail::density_sums<K, D>(cand, h);
          const double target = density_from_h<D>((number ? 1.0 : m) * scale, h, cfg.h_fact);
          const double f = (number ? sums.n : sums.rho) - target;
          const double fp = (number ? sums.dn_dh : sums.drho_dh) + D * target / h;
          if (f < 0) hlo = std::max(hlo, h); else hhi = std::min(hhi, h);
          double h_new = (fp > 0) ? h - f / fp : -1.0;
          // Bisection fallback when Newton leaves the bracket or the step is wild.
          if (!(h_new > hlo && h_new < hhi) || h_new < 0.5 * h || h_new > 2.0 * h) {
            h_new = std::isfinite(hhi) ? 0.5 * (hlo + hhi) : 2.0 * std::max(h, hlo);
          }
          // A trial h may not exceed the periodic limit; only a converged h beyond it is an error.
          if (h_new > h_max) h_new = 0.5 * (h + h_max);
          const double change = std::abs(h_new - h) / (defects.h_tolerance_absolute ? 1.0 : h);
          if (change < cfg.h_tolerance) {
            converged = true;
            break;  // keep h at which the sums were taken, so rho, Omega and div v agree exactly
          }
          h = h_new;
          if (K::kSupport * h > search) {
            search = kSearchFactor * K::kSupport * h;
            find();
          }
        }
        if (!converged || !std::isfinite(h) || h >= h_max) {
#pragma omp critical
          failure = "h-rho iteration did not converge for particle id " + std::to_string(p.id[i]) +
                    (h >= 0.99 * h_max ? " (h exceeds half the periodic box over the kernel support)" : "");
          return;
        }
        p.h[i] = h;
        local.neighbours += sums.count;
        if (number) {
          // Hopkins 2013 sec. 2 with x~ = 1 (h from n) and x = m (rho the mass sum):
          // d rho_i/dx = sum_j (m_j + psi_i) grad W_ij(h_i), psi_i = -(h_i/(d n_i Omega_n,i)) d rho_i/dh,
          // Omega_n,i = 1 + (h_i/(d n_i)) dn_i/dh. Equal masses give m_j + psi_i = m/Omega_i (grad-h).
          const double n = density_from_h<D>(scale, h, cfg.h_fact);
          const double omega_n = 1.0 + h / (D * n) * sums.dn_dh;
          const double psi = -h / (D * n * omega_n) * sums.drho_dh;
          p.rho[i] = sums.rho;
          p.omega[i] = omega_n;
          p.psi[i] = psi;
          // div v_i = -(1/rho_i) sum_j (m_j + psi_i) v_ij . grad_i W_ij(h_i), from d rho_i/dt.
          p.divv[i] = -(sums.divv_raw + psi * sums.divv_n_raw) / sums.rho;
          return;
        }
        const double rho = density_from_h<D>(m * scale, h, cfg.h_fact);
        const double omega = 1.0 + h / (D * rho) * sums.drho_dh;
        p.rho[i] = rho;
        p.omega[i] = omega;
        // div v_i = -(1/(Omega_i rho_i)) sum_j m_j v_ij . grad_i W_ij(h_i)  (Price 2012 eq. 26)
        p.divv[i] = -sums.divv_raw / (omega * rho);
      };
#pragma omp for schedule(dynamic, 1)
      for (int g = 0; g < n_groups; ++g) {
        if (!use_cells) {
          solve(active[g], nullptr, 0.0);
          continue;
        }
        // The cell's query box and largest search radius, from the particles' own positions and h.
        const int b = offsets[g], e = offsets[g + 1];
        Vec<D> lo, hi;
        double hq;
        cell_extent(p.pos, p.h, members, b, e, lo, hi, hq);
        const double radius = kSearchFactor * K::kSupport * hq;
        // A radius beyond half a periodic length could see two images of one particle.
        const bool cached = radius < half_lmin;
        if (cached) tree.collect_gather(lo, hi, radius, cache);
        for (int a = b; a < e; ++a) solve(members[a], cached ? &cache : nullptr, radius);
      }
#pragma omp critical
      {
        total.iterations += local.iterations;
        total.neighbours += local.neighbours;
        total.re_searches += local.re_searches;
      }
    }
    if (!failure.empty()) throw StabilityError(failure);
    return total;
  });
}

}  // namespace aprsph
