// Grad-h SPH momentum and internal-energy equations with artificial viscosity and conductivity
// (Price 2012, J. Comp. Phys. 231, 759, eqs. 66 and 79; Price et al. 2018, PASA 35, e031,
// eqs. 34-43), plus the Courant and force timestep criteria (Price et al. 2018, eqs. 71-73).
#pragma once
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "solver/core/defects.hpp"
#include "solver/core/error.hpp"
#include "solver/hydro/hydro_config.hpp"
#include "solver/neighbours/neighbour_tree.hpp"
#include "solver/particles/particle_set.hpp"
#include "solver/physics/eos.hpp"

namespace aprsph {

struct ForceResult {
  double dt_min = INFINITY;  // minimum over updated particles of the Courant and force criteria
  // Each criterion's own minimum, to tell which one set the step.
  double dt_courant = INFINITY, dt_force = INFINITY, dt_viscous = INFINITY;
  long pairs = 0;
};

// The per-particle terms every pair reads, kept by the caller between passes: fresh arrays of N
// doubles on every pass cost their page faults each time (measured: 10 ms of a 1%-active substep's
// 18 ms force pass at 97 336 particles, 0.6 ms with the arrays kept).
template <int D>
struct ForceWorkspace {
  std::vector<double> pro, orho, cs, pres, hinv, gnorm, avc;
  std::vector<typename ParticleSet<D>::MatD> tvisc;
};

// One particle's pair terms, laid out for the two-loop pair path of compute_forces: the
// separation, the acceleration's coefficient m_j g / r, m_j du and the signal speed of each pair.
template <int D>
struct PairTerms {
  std::vector<double> dx[D], coef, mdu, vsig;
  void resize(int n) {
    if (static_cast<int>(coef.size()) >= n) return;
    for (auto& v : dx) v.resize(n);
    coef.resize(n);
    mdu.resize(n);
    vsig.resize(n);
  }
};

// Computes acc, dudt (and the per-particle timestep) for `active` particles using velocities
// `vel` and internal energies `u` (the predicted values at the force time). With a physical shear
// viscosity (cfg.shear_viscosity), `nu` holds every particle's kinematic viscosity and p.dvdx
// their velocity gradients (compute_velocity_gradient). `ws` (optional) keeps the scratch arrays.
template <int D>
ForceResult compute_forces(ParticleSet<D>& p, const NeighbourTree<D>& tree, const HydroConfig& cfg,
                           const std::vector<Vec<D>>& vel, const std::vector<double>& u,
                           const std::vector<int>& active, std::vector<double>* dt_out = nullptr,
                           const InjectedDefects& defects = {}, const std::vector<double>* nu = nullptr,
                           ForceWorkspace<D>* ws = nullptr) {
  return kernels::dispatch<D>(cfg.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    using MatD = typename ParticleSet<D>::MatD;
    ForceResult total;
    const int n_active = static_cast<int>(active.size());
    const bool evolve_u = cfg.eos.evolves_u();
    const double beta = cfg.beta;
    const double norm_factor = defects.kernel_norm_factor;
    const bool conduct = evolve_u && cfg.alpha_u > 0.0;
    const double alpha_u = cfg.alpha_u * defects.conductivity_factor;
    const double visc_signal = defects.viscosity_signal_factor(cfg.eos.gamma);
    // Per-particle quantities used by every pair, computed once: P/(Omega rho^2), 1/(Omega rho), c, P.
    // With number-density smoothing lengths Omega is 1 here and the grad-h term enters per pair
    // as (1 + psi_a/m_b) (Hopkins 2013, MNRAS 428, 2840, sec. 2; see density.hpp).
    const bool number = cfg.number_density_h;
    // The peak gradient's q0 and df(q0), once per pass (kernels::PeakGradient); q0 = 0 when off.
    const double peak_q0 = cfg.peak_gradient ? kernels::PeakGradient<K>::q0() : 0.0;
    const double peak_df = K::df(peak_q0);
    // Inlined by force: GCC left it out of line in the full build (8% of a 3D Sod step).
    auto dfq = [peak_q0, peak_df](double q) APRSPH_KERNEL_INLINE_LAMBDA { return q < peak_q0 ? peak_df : K::df(q); };
    const std::size_t n = p.size();
    const bool disc = cfg.disc_viscosity;
    // The two-loop pair path (force_one) covers the usual physics; the rest goes through `pair`.
    // It reads the velocities as a flat array of D doubles each.
    static_assert(sizeof(Vec<D>) == D * sizeof(double));
    const bool flat = !disc && !defects.break_symmetry;
    const bool viscous = cfg.shear_viscosity != HydroConfig::ShearViscosity::none;
    if (viscous && (!nu || nu->size() != n || p.dvdx.size() != n))
      throw InputError("the physical viscosity needs every particle's nu and velocity gradient");
    ForceWorkspace<D> local;
    ForceWorkspace<D>& w = ws ? *ws : local;
    // Every entry below n is written before it is read, so resizing alone is enough.
    for (auto* a : {&w.pro, &w.orho, &w.cs, &w.pres, &w.hinv, &w.gnorm, &w.avc}) a->resize(n);
    auto &pro = w.pro, &orho = w.orho, &cs = w.cs, &pres = w.pres, &hinv = w.hinv, &gnorm = w.gnorm, &avc = w.avc;
    // Physical viscosity: T_j = sigma_j / (Omega_j rho_j^2), sigma = rho nu (grad v + grad v^T -
    // (2/d) div v I) (traceless shear stress), so the pair term is m_j (T_i dW_i + T_j dW_j) rhat.
    std::vector<MatD>& tvisc = w.tvisc;
    tvisc.resize(viscous ? n : 0);
#pragma omp parallel for schedule(static) if (n > static_cast<std::size_t>(kParallelThreshold))
    for (std::size_t j = 0; j < n; ++j) {
      const double omega = (defects.drop_grad_h || number) ? 1.0 : p.omega[j];
      pres[j] = particle_pressure(cfg.eos, p, j, u[j]);
      cs[j] = particle_sound_speed(cfg.eos, p, j, u[j]);
      avc[j] = p.alpha[j] * cs[j] * visc_signal;  // alpha c: the linear part of the signal speed
      pro[j] = pres[j] / (omega * p.rho[j] * p.rho[j]);
      orho[j] = 1.0 / (omega * p.rho[j]);
      hinv[j] = 1.0 / p.h[j];
      gnorm[j] = K::norm() * K::ipow(hinv[j]) * hinv[j] * norm_factor;  // dW/dr = gnorm df(q)
      if (viscous) {
        const MatD& g = p.dvdx[j];
        tvisc[j] = ((*nu)[j] / (omega * p.rho[j])) *
                   (g + g.transpose() - (2.0 / D) * g.trace() * MatD::Identity());
      }
    }
    const bool use_cells = cfg.neighbour_cells && tree.size() == p.size();
    std::vector<int> cell_nodes, offsets, members;
    if (use_cells) tree.group_by_cell(active, kCellSize, cell_nodes, offsets, members);
    const int n_groups = use_cells ? static_cast<int>(cell_nodes.size()) : n_active;
    const double half_lmin = 0.5 * tree.box().min_periodic_length();
    // Named shared: clang 14 does not capture into the region what only the generic lambda uses.
#pragma omp parallel if (n_active > kParallelPairThreshold<D>) shared(vel, dt_out)
    {
      std::vector<Neighbour<D>> nb;
      CellCache<D> cache;
      std::vector<int> sel;
      PairTerms<D> terms;
      double dt_local = INFINITY, dtc_local = INFINITY, dtf_local = INFINITY, dtv_local = INFINITY;
      long pairs_local = 0;
      auto force_one = [&](int i, CellCache<D>* cc, auto number_tag, auto viscous_tag) {
        constexpr bool kNumber = decltype(number_tag)::value;
        constexpr bool kViscous = decltype(viscous_tag)::value;
        if (p.fixed[i]) {
          p.acc[i].setZero();
          p.dudt[i] = 0.0;
          if (dt_out) (*dt_out)[i] = INFINITY;
          return;
        }
        const double h_i = p.h[i];
        const double P_i = pres[i], c_i = cs[i], pro_i = pro[i], orho_i = orho[i];
        const double avc_i = avc[i];
        const double hi_inv = 1.0 / h_i;
        const double gnorm_i = K::norm() * K::ipow(hi_inv) * hi_inv * norm_factor;
        Vec<D> acc = Vec<D>::Zero();
        double dudt = 0.0, vsig_max = c_i;
        const Vec<D> v_i = vel[i];
        const double rho_i = p.rho[i], u_i = u[i];
        const double m_i = p.mass[i];
        const double psi_i = kNumber && !defects.drop_grad_h ? p.psi[i] : 0.0;
        const MatD tvisc_i = kViscous ? tvisc[i] : MatD::Zero();
        Vec<D> acc_visc = Vec<D>::Zero();
        auto pair = [&](int j, double r2, const Vec<D>& dx) {
          if (j == i) return;
          ++pairs_local;
          const double r = std::sqrt(r2);
          const double rinv = 1.0 / r;
          const double m_j = p.mass[j];
          // dW/dr at h_i and h_j (zero outside each support), with the grad-h factors
          // (1 + psi_i/m_j) and (1 + psi_j/m_i) of number-density smoothing lengths folded in.
          double dwi = gnorm_i * dfq(r * hi_inv);
          double dwj = gnorm[j] * dfq(r * hinv[j]);
          if constexpr (kNumber) {
            dwi *= 1.0 + psi_i / m_j;
            if (!defects.drop_grad_h) dwj *= 1.0 + p.psi[j] / m_i;
          }
          const double c_j = cs[j];
          const double vdotr = (v_i - vel[j]).dot(dx) * rinv;
          double g = defects.break_symmetry ? 2.0 * pro_i * dwi : pro_i * dwi + pro[j] * dwj;  // along rhat
          double du = pro_i * vdotr * dwi;
          if (disc) {
            // Disc viscosity (HydroConfig::disc_viscosity): receding pairs too, times h_a / r.
            const double bv = vdotr < 0.0 ? beta * vdotr : 0.0;
            const double qi = -0.5 * (avc_i - bv) * h_i * rinv * vdotr * orho_i;
            const double qj = -0.5 * (avc[j] - bv) * p.h[j] * rinv * vdotr * orho[j];
            g += qi * dwi + qj * dwj;
            du += qi * vdotr * dwi;
          } else if (vdotr < 0.0) {
            // q_a / (rho_a^2 Omega_a) with q_a = -1/2 rho_a v_sig,a v_ab.rhat (Price et al. 2018 eq. 40)
            const double qi = -0.5 * (avc_i - beta * vdotr) * vdotr * orho_i;
            const double qj = -0.5 * (avc[j] - beta * vdotr) * vdotr * orho[j];
            g += qi * dwi + qj * dwj;
            du += qi * vdotr * dwi;
          }
          if constexpr (kViscous) acc_visc += (m_j * rinv) * ((dwi * tvisc_i + dwj * tvisc[j]) * dx);
          if (conduct) {
            const double rho_ij = 0.5 * (rho_i + p.rho[j]);
            const double vsig_u = std::sqrt(std::abs(P_i - pres[j]) / rho_ij);
            du += alpha_u * vsig_u * (u_i - u[j]) * 0.5 * (dwi * orho_i + dwj * orho[j]);
          }
          acc -= (m_j * g * rinv) * dx;
          dudt += m_j * du;
          vsig_max = std::max(vsig_max, std::max(c_i, c_j) + beta * std::max(0.0, -vdotr));
        };
        bool flat_done = false;
        if constexpr (!kNumber && !kViscous) {
          if (cc && flat) {
            // The common case in two loops: every pair's terms first, in a loop without branches
            // that the compiler vectorises (the same expressions as `pair`, selects for its
            // conditions), then the sums in cache order, as `pair` makes them: the same bits.
            const Vec<D> xi = p.pos[i];
            cc->select_symmetric(xi, h_i, K::kSupport, sel);
            const int ns = static_cast<int>(sel.size());
            terms.resize(ns);
            const int* __restrict sv = sel.data();
            const int* __restrict jv = cc->j.data();
            const double* __restrict r2v = cc->r2.data();
            // One named pointer per axis (an array of pointers read in the loop kept it scalar).
            const double* __restrict x0 = cc->x[0].data();
            const double* __restrict x1 = cc->x[D > 1 ? 1 : 0].data();
            const double* __restrict x2 = cc->x[D > 2 ? 2 : 0].data();
            const double* __restrict s0 = cc->s[0].data();
            const double* __restrict s1 = cc->s[D > 1 ? 1 : 0].data();
            const double* __restrict s2 = cc->s[D > 2 ? 2 : 0].data();
            double* __restrict o0 = terms.dx[0].data();
            double* __restrict o1 = terms.dx[D > 1 ? 1 : 0].data();
            double* __restrict o2 = terms.dx[D > 2 ? 2 : 0].data();
            double* __restrict oa = terms.coef.data();
            double* __restrict ou = terms.mdu.data();
            double* __restrict os = terms.vsig.data();
            const double* __restrict vv = vel.data()->data();
            const double* __restrict mv = p.mass.data();
            const double* __restrict rhov = p.rho.data();
            const double* __restrict uv = u.data();
            const double* __restrict gn = gnorm.data();
            const double* __restrict hv = hinv.data();
            const double* __restrict csv = cs.data();
            const double* __restrict prov = pro.data();
            const double* __restrict orv = orho.data();
            const double* __restrict avv = avc.data();
            const double* __restrict pv = pres.data();
            // Captured values as locals: loads through the closure under a condition are not
            // if-converted, and the loop stays scalar.
            const double pq0 = peak_q0, pdf = peak_df, au = alpha_u, bt = beta;
            // The particle's own position and velocity as plain doubles (Eigen's element access
            // in the loop kept it scalar).
            const double xi0 = xi[0], xi1 = xi[D > 1 ? 1 : 0], xi2 = xi[D > 2 ? 2 : 0];
            const double vi0 = v_i[0], vi1 = v_i[D > 1 ? 1 : 0], vi2 = v_i[D > 2 ? 2 : 0];
            // Conductivity as a compile-time choice: a select on a run-time flag kept it scalar.
            auto fill = [&](auto conduct_tag) APRSPH_KERNEL_INLINE_LAMBDA {
              constexpr bool kConduct = decltype(conduct_tag)::value;
              // The outputs are this thread's own arrays, apart from everything the loop reads
              // (GCC does not take __restrict on locals as proof).
#pragma GCC ivdep
              for (int a = 0; a < ns; ++a) {
                const int k = sv[a];
                const int j = jv[k];
                double d[D];
                d[0] = (xi0 - x0[k]) - s0[k];
                if constexpr (D > 1) d[1] = (xi1 - x1[k]) - s1[k];
                if constexpr (D > 2) d[2] = (xi2 - x2[k]) - s2[k];
                const double r = std::sqrt(r2v[k]);
                const double rinv = 1.0 / r;
                const double m_j = mv[j];
                const double qi_r = r * hi_inv, qj_r = r * hv[j];
                const double dwi = gnorm_i * (qi_r < pq0 ? pdf : K::df_flat(qi_r));
                const double dwj = gn[j] * (qj_r < pq0 ? pdf : K::df_flat(qj_r));
                const double c_j = csv[j];
                double vd = (vi0 - vv[D * j]) * d[0];
                if constexpr (D > 1) vd = vd + (vi1 - vv[D * j + 1]) * d[1];
                if constexpr (D > 2) vd = vd + (vi2 - vv[D * j + 2]) * d[2];
                const double vdotr = vd * rinv;
                double g = pro_i * dwi + prov[j] * dwj;
                double du = pro_i * vdotr * dwi;
                const double qi = -0.5 * (avc_i - bt * vdotr) * vdotr * orho_i;
                const double qj = -0.5 * (avv[j] - bt * vdotr) * vdotr * orv[j];
                const bool closing = vdotr < 0.0;
                g = closing ? g + (qi * dwi + qj * dwj) : g;
                du = closing ? du + qi * vdotr * dwi : du;
                if constexpr (kConduct) {
                  const double rho_ij = 0.5 * (rho_i + rhov[j]);
                  const double vsig_u = std::sqrt(std::abs(P_i - pv[j]) / rho_ij);
                  du += au * vsig_u * (u_i - uv[j]) * 0.5 * (dwi * orho_i + dwj * orv[j]);
                }
                o0[a] = d[0];
                if constexpr (D > 1) o1[a] = d[1];
                if constexpr (D > 2) o2[a] = d[2];
                oa[a] = m_j * g * rinv;
                ou[a] = m_j * du;
                const double cmax = c_i < c_j ? c_j : c_i;
                const double close = -vdotr > 0.0 ? -vdotr : 0.0;
                os[a] = cmax + bt * close;
              }
            };
            if (conduct) fill(std::true_type{});
            else fill(std::false_type{});
            for (int a = 0; a < ns; ++a) {
              if (jv[sv[a]] == i) continue;
              ++pairs_local;
              acc[0] -= oa[a] * o0[a];
              if constexpr (D > 1) acc[1] -= oa[a] * o1[a];
              if constexpr (D > 2) acc[2] -= oa[a] * o2[a];
              dudt += ou[a];
              vsig_max = std::max(vsig_max, os[a]);
            }
            flat_done = true;
          }
        }
        if (flat_done) {
        } else if (cc) {
          // The cache entries within support max(h_i, h_j), in tree order as symmetric() gives them.
          const Vec<D> xi = p.pos[i];
          cc->select_symmetric(xi, h_i, K::kSupport, sel);
          for (int k : sel) pair(cc->j[k], cc->r2[k], cc->dx(xi, k));
        } else {
          tree.symmetric(p.pos[i], h_i, K::kSupport, nb);
          for (const auto& nbr : nb) pair(nbr.j, nbr.r2, nbr.dx);
        }
        if constexpr (kViscous) {
          // Heating sigma : grad v / rho, which with the same gradient returns exactly the kinetic
          // energy the pair terms take (both sums run over the same neighbours and velocities).
          const MatD& gi = p.dvdx[i];
          const MatD shear = gi + gi.transpose() - (2.0 / D) * gi.trace() * MatD::Identity();
          dudt += (*nu)[i] * shear.cwiseProduct(gi).sum();
          acc += acc_visc;
        }
        p.acc[i] = acc;
        p.dudt[i] = evolve_u ? dudt : 0.0;
        const double a_mag = acc.norm();
        const double dt_c = cfg.c_courant * h_i / vsig_max;
        const double dt_f = a_mag > 0.0 ? cfg.c_force * std::sqrt(h_i / a_mag) : INFINITY;
        double dt_v = INFINITY;
        if constexpr (kViscous)
          if ((*nu)[i] > 0.0) dt_v = cfg.c_visc * h_i * h_i / (*nu)[i];
        const double dt_i = std::min({dt_c, dt_f, dt_v});
        dtc_local = std::min(dtc_local, dt_c);
        dtf_local = std::min(dtf_local, dt_f);
        dtv_local = std::min(dtv_local, dt_v);
        if (dt_out) (*dt_out)[i] = dt_i;
        dt_local = std::min(dt_local, dt_i);
      };
#pragma omp for schedule(dynamic, 1)
      for (int g = 0; g < n_groups; ++g) {
        // The compile-time variants: number-density h, physical viscosity.
        auto one = [&](int i, CellCache<D>* cc) {
          if (viscous) {
            if (number) force_one(i, cc, std::true_type{}, std::true_type{});
            else force_one(i, cc, std::false_type{}, std::true_type{});
          } else {
            if (number) force_one(i, cc, std::true_type{}, std::false_type{});
            else force_one(i, cc, std::false_type{}, std::false_type{});
          }
        };
        if (!use_cells) {
          one(active[g], nullptr);
          continue;
        }
        const int b = offsets[g], e = offsets[g + 1];
        Vec<D> lo, hi;
        double hq;
        cell_extent(p.pos, p.h, members, b, e, lo, hi, hq);
        // A radius beyond half a periodic length could see two images of one particle.
        const bool cached = K::kSupport * std::max(hq, tree.hmax()) < half_lmin;
        if (cached) tree.collect_symmetric(lo, hi, hq, K::kSupport, cache);
        for (int a = b; a < e; ++a) one(members[a], cached ? &cache : nullptr);
      }
#pragma omp critical
      {
        total.dt_min = std::min(total.dt_min, dt_local);
        total.dt_courant = std::min(total.dt_courant, dtc_local);
        total.dt_force = std::min(total.dt_force, dtf_local);
        total.dt_viscous = std::min(total.dt_viscous, dtv_local);
        total.pairs += pairs_local;
      }
    }
    return total;
  });
}

// Cullen & Dehnen (2010, MNRAS 408, 669) viscosity switch, eqs. 12-14, with the limiter xi = 1
// and the source A = max(-d(div v)/dt, 0) taken as a time difference of div v over the step.
// `dt_wanted` (each particle's own criterion step), if given, floors the difference's interval
// at dt_wanted / 1024: a sliver of a step (one cut to reach a stop a hair after a step's end)
// divides div v's noise (the h-rho tolerance's) by almost nothing, and alpha jumped to alpha_max
// (galilean_invariance aprbox_d3_m1: 1.0 after a twin's extra step). The limiter does shorten
// physical steps 16x and more below dt_wanted (a floor at dt_wanted / 16 moved the 2D Toro-3
// shock from 2.9e-3 to 2.1e-3 of its travel); at 1024x every smoke check outside the APR
// problems reads as without the floor.
template <int D>
void update_viscosity_switch(ParticleSet<D>& p, const HydroConfig& cfg, const std::vector<double>& u,
                             const std::vector<double>& divv_old, double dt, const std::vector<int>& active,
                             const InjectedDefects& defects = {}, const std::vector<double>* dt_wanted = nullptr) {
  const int n_active = static_cast<int>(active.size());
#pragma omp parallel for schedule(static) if (n_active > kParallelThreshold)
  for (int a = 0; a < n_active; ++a) {
    const int i = active[a];
    if (!cfg.viscosity_switch || cfg.disc_viscosity || defects.no_viscosity_switch) {
      p.alpha[i] = cfg.alpha_max;
      continue;
    }
    const double c = particle_sound_speed(cfg.eos, p, i, u[i]);
    const double h = p.h[i];
    double interval = dt;
    if (dt_wanted && static_cast<std::size_t>(i) < dt_wanted->size() && std::isfinite((*dt_wanted)[i]))
      interval = std::max(dt, (*dt_wanted)[i] / 1024.0);
    const double ddivv = interval > 0.0 ? (p.divv[i] - divv_old[i]) / interval : 0.0;
    const double A = std::max(defects.switch_source_sign ? ddivv : -ddivv, 0.0);
    const double alpha_loc = c > 0.0 ? cfg.alpha_max * h * h * A / (h * h * A + c * c) : cfg.alpha_max;
    double alpha = p.alpha[i];
    if (alpha_loc >= alpha) {
      alpha = alpha_loc;
    } else if (c > 0.0 && dt > 0.0) {
      const double tau = h / (cfg.alpha_decay * c);
      alpha = alpha_loc + (alpha - alpha_loc) * std::exp(-dt / tau);
    }
    p.alpha[i] = std::max(alpha, cfg.alpha_min);
  }
}

}  // namespace aprsph
