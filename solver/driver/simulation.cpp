// The step of Simulation<D> (global, or a block of individual timesteps), instantiated for 1, 2
// and 3 dimensions.
#include "solver/driver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/core/error.hpp"
#include "solver/hydro/density.hpp"
#include "solver/hydro/velocity_gradient.hpp"
#include "solver/integrate/timestep_limiter.hpp"

namespace aprsph {

template <int D>
template <class F>
void Simulation<D>::timed(const char* stage, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  timers.seconds[stage] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// What a domain over several processes does not support yet, refused by initialise and
// prepare_restart with a one-line error.
template <int D>
void refuse_unsupported_domain(const Simulation<D>& sim) {
  if (!sim.domain) return;
  const bool modules_distributed = std::all_of(sim.modules().begin(), sim.modules().end(),
                                               [](const auto& m) { return m->distributed(); });
  const char* unsupported = !modules_distributed                    ? "step modules other than accretion (APR, probes)"
                            : sim.integrator.individual_timesteps    ? "individual timesteps"
                                                                     : nullptr;
  if (unsupported) throw InputError(std::string("a run over several processes does not yet support ") + unsupported);
}

}  // namespace

template <int D>
std::vector<int> Simulation<D>::all_indices() const {
  std::vector<int> idx(particles.size());
  std::iota(idx.begin(), idx.end(), 0);
  return idx;
}

template <int D>
void Simulation<D>::rebuild_tree() {
  if (!domain && particles.size() == 0 && tree_.size() == 0) return;
  if (domain) {
    timed("exchange", [&] {
      resize_timestep_state();
      const double support = kernels::dispatch<D>(hydro.kernel, [](auto k) { return decltype(k)::kSupport; });
      domain->exchange(particles, box, support, ts_.dt_wanted);
      resize_timestep_state();
    });
  }
  timed("tree", [&] {
    tree_.defect_open_own_h = defects.neighbour_opening;
    tree_.build(particles.pos, particles.h, box);
    particles.reorder(tree_.permutation());
    if (ts_.size() == particles.size()) ts_.reorder(tree_.permutation());
    if (domain) domain->reordered(tree_.permutation());
    tree_.relabel_identity();
  });
  moved_since_build_ = 0.0;
}

template <int D>
void Simulation<D>::prepare_restart() {
  if (particles.size() == 0 && point_masses.empty() && !domain) throw InputError("the restart snapshot has no particles");
  validate_point_masses(point_masses, box);
  refuse_unsupported_domain(*this);
  tree_.defect_open_own_h = defects.neighbour_opening;
  tree_.build(particles.pos, particles.h, box);
  moved_since_build_ = 0.0;
  // The point masses' accelerations are a function of their positions: recomputing them gives the
  // stored bits and the criterion the next block needs.
  if (!point_masses.empty()) dt_pm_ = point_mass_accelerations(point_masses, gravity, defects.point_mass_mutual_factor);
}

template <int D>
void Simulation<D>::inherit_accreted_force(std::size_t k, int i) {
  auto& p = particles;
  if (point_masses.fixed[k]) return;
  pm_inherited_.resize(point_masses.size(), Vec<D>::Zero());
  pm_inherited_moment_.resize(point_masses.size(), Vec3::Zero());
  Vec<D> f = p.mass[i] * p.acc[i];
  if (p.enabled(Module::gravity)) f -= p.mass[i] * p.acc_ext[i];
  // Individual timesteps: the step i would have opened is not chosen yet; its last one stands in.
  if (integrator.individual_timesteps && ts_.length.size() == p.size())
    f *= 0.5 * static_cast<double>(ts_.length[i]) * tick_;
  pm_inherited_[k] += f;
  Vec3 x = Vec3::Zero(), f3 = Vec3::Zero();
  x.head<D>() = p.pos[i];
  f3.head<D>() = f;
  pm_inherited_moment_[k] += x.cross(f3);  // the torque about the origin the force had at x_i
}

// The inherited forces' opening half kick of length `half` (global steps; with individual
// timesteps they are already velocity changes and `half` is ignored).
template <int D>
void Simulation<D>::kick_inherited(double half) {
  if (domain && !point_masses.empty()) {
    // Each process inherited the forces of the gas it accreted: every process adds all of them.
    pm_inherited_.resize(point_masses.size(), Vec<D>::Zero());
    pm_inherited_moment_.resize(point_masses.size(), Vec3::Zero());
    std::vector<double> flat;
    for (std::size_t k = 0; k < point_masses.size(); ++k) {
      for (int a = 0; a < D; ++a) flat.push_back(pm_inherited_[k][a]);
      for (int a = 0; a < 3; ++a) flat.push_back(pm_inherited_moment_[k][a]);
    }
    timed("exchange", [&] { domain->sum_over_processes(flat); });
    for (std::size_t k = 0, at = 0; k < point_masses.size(); ++k) {
      for (int a = 0; a < D; ++a) pm_inherited_[k][a] = flat[at++];
      for (int a = 0; a < 3; ++a) pm_inherited_moment_[k][a] = flat[at++];
    }
  }
  if (pm_inherited_.empty()) return;
  const double scale = integrator.individual_timesteps ? 1.0 : half;
  auto& pm = point_masses;
  for (std::size_t k = 0; k < pm_inherited_.size() && k < pm.size(); ++k) {
    pm.vel[k] += (scale / pm.mass[k]) * pm_inherited_[k];
    // The force acts at k, not where i was: the difference of torques becomes k's spin, so the
    // angular momentum is exact too.
    Vec3 xk = Vec3::Zero(), f3 = Vec3::Zero();
    xk.head<D>() = pm.pos[k];
    f3.head<D>() = pm_inherited_[k];
    pm.spin[k] += scale * (pm_inherited_moment_[k] - xk.cross(f3));
  }
  pm_inherited_.clear();
  pm_inherited_moment_.clear();
}

template <int D>
std::size_t Simulation<D>::add_point_mass(const PointMassSpec<D>& s) {
  return point_masses.add(s, particles.ids.take());
}

template <int D>
void Simulation<D>::density_stage(const std::vector<int>& active) {
  local_sound_speeds();
  DensityStats ds;
  timed("density", [&] { ds = compute_density(particles, tree_, box, hydro, vel_pred_, active, defects); });
  timers.counts["density_iterations"] += ds.iterations;
  timers.counts["density_neighbours"] += ds.neighbours;
  timers.counts["density_searches"] += ds.re_searches;
}

template <int D>
void Simulation<D>::local_sound_speeds() {
  if (hydro.eos.local()) timed("eos", [&] { set_local_sound_speeds(hydro.eos, particles, point_masses); });
}

// nu of every particle (sleeping neighbours included: their stress enters the active particles'
// forces) and the velocity gradients of the active ones.
template <int D>
void Simulation<D>::viscosity_stage(const std::vector<int>& active) {
  using SV = HydroConfig::ShearViscosity;
  if (hydro.shear_viscosity == SV::none) return;
  timed("viscosity", [&] {
    auto& p = particles;
    compute_velocity_gradient(p, tree_, hydro, vel_pred_, active);
    nu_.assign(p.size(), hydro.nu * defects.viscosity_factor);
    if (hydro.shear_viscosity == SV::alpha_disc) {
      // nu = alpha_SS c_s H = alpha_SS c_s^2 / Omega_K, Omega_K^2 = M / R^3 about the point masses'
      // centre of mass (cylindrical R in 3D).
      if (point_masses.empty()) throw InputError("the alpha_disc viscosity needs point masses for Omega_K");
      const Vec<D> c = point_masses.centre_of_mass();
      const double m = point_masses.total_mass();
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec<D> d = p.pos[i] - c;
        double r2 = d[0] * d[0];
        if constexpr (D >= 2) r2 += d[1] * d[1];
        const double cs = particle_sound_speed(hydro.eos, p, i, u_pred_[i]);
        nu_[i] = defects.viscosity_factor * hydro.alpha_ss * cs * cs * std::sqrt(r2 * std::sqrt(r2) / m);
      }
    }
  });
}

template <int D>
double Simulation<D>::gravity_stage(const std::vector<int>& active) {
  if (point_masses.empty()) return INFINITY;
  double dt = INFINITY;
  timed("gravity", [&] {
    particles.enable(Module::gravity);
    resize_timestep_state();
    dt = add_point_mass_gravity(particles, point_masses, gravity, active, &ts_.dt_wanted, hydro.c_force,
                                defects.point_mass_pull_factor);
    dt_pm_ = point_mass_accelerations(point_masses, gravity, defects.point_mass_mutual_factor);
  });
  return dt;
}

// The point masses' own orbits over dt, subcycled (RESPA: Tuckerman, Berne & Martyna 1992; the
// sink substepping of Price et al. 2018, sec. 2.3.3): their mutual pull is the fast force, n =
// ceil(dt / dt_pm) kick-drift-kick substeps of dt / n, while the gas's pull (the slow force) is
// the mirror of the gas kicks around it. A binary inside a disc then takes the steps its orbit
// needs without shortening the gas's; alone (no gas) the outer step is dt_pm itself and n = 1.
template <int D>
void Simulation<D>::advance_point_masses(double dt) {
  if (!has_mobile_point_masses()) return;
  auto& pm = point_masses;
  const int n = std::isfinite(dt_pm_) && dt_pm_ > 0.0 ? std::max(1, static_cast<int>(std::ceil(dt / dt_pm_ * (1.0 - 1e-12)))) : 1;
  const double h = dt / n;
  for (int s = 0; s < n; ++s) {
    for (std::size_t k = 0; k < pm.size(); ++k)
      if (!pm.fixed[k]) {
        pm.vel[k] += 0.5 * h * pm.acc[k];
        pm.pos[k] += h * pm.vel[k];
      }
    point_mass_accelerations(pm, gravity, defects.point_mass_mutual_factor);
    for (std::size_t k = 0; k < pm.size(); ++k)
      if (!pm.fixed[k]) pm.vel[k] += 0.5 * h * pm.acc[k];
  }
  dt_pm_ = point_mass_accelerations(pm, gravity, defects.point_mass_mutual_factor);
  timers.counts["point_mass_substeps"] += n;
}

// The limiter shortened sleeping particle j's opening half kick by dkick (< 0): the point masses
// take the opposite correction, and the drift they made with it since the step began (`elapsed`),
// the latter after this substep's opening kicks, whose mirror must see the positions the particles
// starting now were evaluated with. The correction uses the pulls of j's opening kick: j's
// position then (x_before - elapsed v_j, its velocity being constant while it slept) and the point
// masses' positions at that sync point (pm_history_), so the correcting impulses are central and
// angular momentum is kept; with only mobile point masses the pulls are shifted to sum to the kept
// acc_ext_j (round-off), which keeps the momentum exact.
template <int D>
void Simulation<D>::mirror_wake(int j, double dkick, double elapsed, const Vec<D>& x_before) {
  auto& p = particles;
  auto& pm = point_masses;
  const std::size_t K = pm.size();
  const auto it = pm_history_.find(ts_.t_begin[j]);
  const bool known = it != pm_history_.end();
  const Vec<D> x_begin = x_before - elapsed * (p.vel[j] - dkick * p.acc[j]);
  std::vector<Vec<D>> w(K);  // the pull of k on j was -M_k w_k
  Vec<D> residual = -p.acc_ext[j];
  bool all_mobile = true;
  for (std::size_t k = 0; k < K; ++k) {
    const Vec<D> d = known ? Vec<D>(x_begin - it->second[k]) : Vec<D>(x_before - pm.pos[k]);
    w[k] = softened_pull(gravity.softening, d.norm(), pm.softening[k]).g_over_r * d;
    residual -= pm.mass[k] * w[k];
    all_mobile = all_mobile && !pm.fixed[k];
  }
  pm_wake_shift_.resize(K, Vec<D>::Zero());
  for (std::size_t k = 0; k < K; ++k) {
    if (pm.fixed[k]) continue;
    if (all_mobile) w[k] += residual / (static_cast<double>(K) * pm.mass[k]);
    const Vec<D> dv = (dkick * p.mass[j]) * w[k];
    pm.vel[k] += dv;
    pm_wake_shift_[k] += elapsed * dv;
  }
}


template <int D>
void Simulation<D>::restore_timestep_state(std::vector<double> dt_wanted, std::vector<std::int8_t> bin) {
  if (dt_wanted.size() != particles.size() || bin.size() != particles.size())
    throw InputError("the restart timestep state does not match the particle count");
  ts_ = TimestepState{};
  resize_timestep_state();
  ts_.dt_wanted = std::move(dt_wanted);
  ts_.bin = std::move(bin);
}

template <int D>
void Simulation<D>::derivatives(double dt_switch) {
  if (particles.size() == 0 && !domain) {  // point masses alone (a share may be empty for a while)
    gravity_stage({});
    dt_next = std::min(dt_pm_, dt_max);
    return;
  }
  std::vector<int> active = owned_indices();
  for (;;) {
    divv_old_ = particles.divv;
    const std::vector<double> h_start = domain ? particles.h : std::vector<double>{};
    if (!domain) {
      density_stage(active);
      break;
    }
    // With a domain every process must reach the collective check, so a failed pass is caught here.
    std::string failure;
    try {
      density_stage(active);
    } catch (const StabilityError& e) {
      failure = e.what();
    }
    typename Domain<D>::Reach reach{};
    timed("exchange", [&] { reach = domain->reach_exceeded(particles, !failure.empty()); });
    if (reach == Domain<D>::Reach::given_up)
      throw StabilityError(failure.empty() ? "the density pass failed on another process" : failure);
    if (reach == Domain<D>::Reach::enough) break;
    // An h outgrew the ghosts' reach, or the pass failed for want of ghosts somewhere: the same
    // density pass again, from the same start, with ghosts chosen for a longer reach.
    ++timers.counts["ghost_reach_redone"];
    particles.h = h_start;
    particles.divv = divv_old_;
    drop_ghosts();
    rebuild_tree();
    predict_all(pred_half_dt_);
    active = owned_indices();
  }
  timed("switch", [&] {
    update_viscosity_switch(particles, hydro, u_pred_, divv_old_, dt_switch, active, defects, &ts_.dt_wanted);
  });
  if (domain) timed("exchange", [&] { domain->refresh_ghosts(particles); });
  // The tree's h must follow the new smoothing lengths for the symmetric force query.
  timed("tree", [&] { tree_.refit(particles.pos, particles.h); });
  viscosity_stage(active);
  // The force pass reads the velocity gradient of the ghosts too.
  if (domain && hydro.shear_viscosity != HydroConfig::ShearViscosity::none)
    timed("exchange", [&] { domain->refresh_ghosts(particles); });
  ForceResult fr;
  resize_timestep_state();
  timed("force", [&] {
    fr = compute_forces(particles, tree_, hydro, vel_pred_, u_pred_, active, &ts_.dt_wanted, defects, &nu_,
                       &force_ws_);
  });
  timers.counts["force_pairs"] += fr.pairs;
  const double dt_gravity = gravity_stage(active);
  double dt_min = std::min(fr.dt_min, dt_gravity);  // the point masses subcycle
  if (domain) {
    drop_ghosts();
    timed("exchange", [&] { dt_min = domain->min_over_processes(dt_min); });
  }
  if (!(dt_min > 0.0) || !std::isfinite(dt_min))
    throw StabilityError("timestep is not positive and finite at t = " + std::to_string(time));
  dt_next = std::min(dt_min, dt_max);
  // Which criterion sets the next step, counted as Phantom's run summary counts them.
  const std::pair<double, const char*> criteria[] = {{fr.dt_courant, "dt_set_by_courant"},
                                                     {fr.dt_force, "dt_set_by_force"},
                                                     {fr.dt_viscous, "dt_set_by_viscosity"},
                                                     {dt_gravity, "dt_set_by_gravity"},
                                                     {dt_max, "dt_set_by_dt_max"}};
  const auto* binding = std::min_element(std::begin(criteria), std::end(criteria),
                                         [](const auto& a, const auto& b) { return a.first < b.first; });
  ++timers.counts[binding->second];
  particle_updates += static_cast<long>(active.size());
}

template <int D>
void Simulation<D>::initialise() {
  // Point masses alone (an N-body run) are allowed.
  if (particles.size() == 0 && point_masses.empty() && !domain) throw InputError("the simulation has no particles");
  validate_point_masses(point_masses, box);
  refuse_unsupported_domain(*this);
  refresh_derivatives();
}

template <int D>
void Simulation<D>::refresh_derivatives() {
  rebuild_tree();
  predict_all(0.0);
  derivatives(0.0);
}

template <int D>
void Simulation<D>::predict_all(double half_dt) {
  pred_half_dt_ = half_dt;
  auto& p = particles;
  if (half_dt == 0.0) {  // a copy: v + 0 a would turn -0 into +0
    vel_pred_ = p.vel;
    u_pred_ = p.u;
    return;
  }
  const std::size_t n = p.size();
  const bool evolve_u = hydro.eos.evolves_u();
  vel_pred_.resize(n);
  u_pred_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    vel_pred_[i] = p.fixed[i] ? p.vel[i] : Vec<D>(p.vel[i] + half_dt * p.acc[i]);
    u_pred_[i] = (p.fixed[i] || !evolve_u) ? p.u[i] : p.u[i] + half_dt * p.dudt[i];
  }
}

template <int D>
std::vector<int> Simulation<D>::owned_indices() const {
  if (!domain) return all_indices();
  const std::vector<char>& ghost = domain->ghost_mask();
  std::vector<int> idx;
  idx.reserve(particles.size());
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (i >= ghost.size() || !ghost[i]) idx.push_back(static_cast<int>(i));
  return idx;
}

template <int D>
void Simulation<D>::drop_ghosts() {
  const std::vector<char> ghost = domain->ghost_mask();
  if (ghost.size() != particles.size()) throw std::logic_error("the domain's ghost mask does not match the particles");
  particles.remove_if(ghost);
  // Global steps keep only the bins and the criteria (individual timesteps are refused above).
  auto keep_owned = [&](auto& v) {
    std::size_t w = 0;
    for (std::size_t r = 0; r < v.size(); ++r)
      if (!ghost[r]) v[w++] = v[r];
    v.resize(w);
  };
  keep_owned(ts_.dt_wanted);
  keep_owned(ts_.bin);
  domain->ghosts_dropped();
}

template <int D>
double Simulation<D>::step(double dt_limit) {
  return integrator.individual_timesteps ? block_step(dt_limit) : global_step(dt_limit);
}

template <int D>
double Simulation<D>::global_step(double dt_limit) {
  auto& p = particles;
  resize_timestep_state();
  const bool changed = apply_modules();  // modules may also lower dt_next (e.g. a lockstep twin)
  double dt = follow_dt_limit && std::isfinite(dt_limit) ? dt_limit : std::min(dt_next, dt_limit);
  if (!follow_dt_limit && dt_limit < dt_next) ++timers.counts["dt_cut_by_output"];
  if (changed)  // new particles (APR children: h smaller by 2^(1/d) per level) bound the step
    for (std::size_t i = 0; i < p.size(); ++i)
      if (ts_.bin[i] < 0) {
        ts_.bin[i] = 0;
        if (!follow_dt_limit) dt = std::min(dt, ts_.dt_wanted[i]);
      }
  const std::size_t n = p.size();
  const bool evolve_u = hydro.eos.evolves_u();
  const bool mobile = has_mobile_point_masses();
  // The point masses take the opposite of every gas kick; with a domain, of every process's gas
  // (the particles owned when it is called: the exchange moves some between the two kicks).
  auto mirror = [&] {
    if (!mobile) return;
    const auto half = [&](int) { return 0.5 * dt; };
    if (!domain) {
      mirror_gas_kicks(p, point_masses, gravity, all_indices(), half);
      return;
    }
    std::vector<Vec<D>> kicks;
    mirror_gas_kicks(p, point_masses, gravity, all_indices(), half, &kicks);
    std::vector<double> flat(kicks.size() * D);
    for (std::size_t k = 0; k < kicks.size(); ++k)
      for (int a = 0; a < D; ++a) flat[k * D + a] = kicks[k][a];
    timed("exchange", [&] { domain->sum_over_processes(flat); });
    for (std::size_t k = 0; k < kicks.size(); ++k)
      for (int a = 0; a < D; ++a) point_masses.vel[k][a] += flat[k * D + a];
  };
  timed("kick_drift", [&] {
    mirror();
    kick_inherited(0.5 * dt);
    advance_point_masses(dt);
    if (n == 0) return;  // point masses alone: not even a one-thread OpenMP region (microseconds)
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
      if (p.fixed[i]) continue;
      p.vel[i] += 0.5 * dt * p.acc[i];
      if (evolve_u) p.u[i] += 0.5 * dt * p.dudt[i];
      p.pos[i] += dt * p.vel[i];
      box.wrap(p.pos[i]);
    }
  });
  rebuild_tree();
  // Predicted velocity and energy at the end of the step, used in the derivatives.
  predict_all(0.5 * dt);
  derivatives(dt);
  timed("kick_drift", [&] {
    mirror();
    const std::size_t n_now = p.size();  // with a domain, the particles owned after the exchange
    if (n_now == 0) return;
#pragma omp parallel for schedule(static) if (n_now > kParallelThreshold)
    for (std::size_t i = 0; i < n_now; ++i) {
      if (p.fixed[i]) continue;
      p.vel[i] += 0.5 * dt * p.acc[i];
      if (evolve_u) p.u[i] += 0.5 * dt * p.dudt[i];
    }
  });
  time += dt;
  ++step_count;
  return dt;
}

// ---- Individual timesteps -------------------------------------------------------------------
// A block starts with every particle synchronised. Each substep: (1) modules such as APR act on
// the particles starting a step; (2) those particles take their bins (limited against their
// neighbours, waking sleepers) and (3) their opening half kick; (4) every particle drifts to the
// next sync point; (5) density and forces for the particles whose step ends there, with the
// others' velocities and energies predicted to that time; (6) their closing half kick.
// The tree is built once per block, at its last substep where every particle is active (as a
// global step builds once), and refitted in between, so a substep's cost follows its active
// particles apart from streaming O(N) passes (drift, prediction, refit).

template <int D>
std::vector<int> Simulation<D>::synchronised_particles() const {
  if (!integrator.individual_timesteps || ts_.size() != particles.size()) return all_indices();
  std::vector<int> s;
  for (std::size_t i = 0; i < ts_.size(); ++i)
    if (ts_.t_end(i) == tick_now_) s.push_back(static_cast<int>(i));
  return s;
}

template <int D>
std::vector<long> Simulation<D>::bin_counts() const {
  std::vector<long> c;
  for (std::size_t i = 0; i < ts_.size(); ++i) {
    const int b = ts_.bin[i];
    if (static_cast<int>(c.size()) <= b) c.resize(b + 1, 0);
    ++c[b];
  }
  return c;
}

template <int D>
double Simulation<D>::block_step(double dt_limit) {
  auto& p = particles;
  if (ts_.size() != p.size()) refresh_derivatives();  // e.g. after a restart: dt criteria needed
  resize_timestep_state();  // the per-step arrays, absent after global steps
  double dt_lo = INFINITY, dt_hi = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    dt_lo = std::min(dt_lo, ts_.dt_wanted[i]);
    dt_hi = std::max(dt_hi, ts_.dt_wanted[i]);
  }
  if (p.size() == 0) dt_lo = dt_hi = dt_pm_;  // point masses alone step at their own rate
  if (!(dt_lo > 0.0) || !std::isfinite(dt_lo))
    throw StabilityError("timestep is not positive and finite at t = " + std::to_string(time));
  const double block = std::min({bins::block_length(dt_lo, dt_hi), dt_limit, dt_max});
  tick_ = block / static_cast<double>(bins::kBlockTicks);
  tick_now_ = 0;
  std::fill(ts_.t_begin.begin(), ts_.t_begin.end(), 0);
  std::fill(ts_.length.begin(), ts_.length.end(), 0);  // every particle starts a step at tick 0
  ts_.rho_last = p.rho;
  ts_.h_last = p.h;
  h_min_block_ = p.size() ? *std::min_element(p.h.begin(), p.h.end()) : 0.0;
  pm_history_.clear();
  block_t0_ = time;
  while (tick_now_ < bins::kBlockTicks) substep(block);
  time = block_t0_ + block;
  ++step_count;
  dt_next = p.size() == 0 ? dt_pm_ : INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) dt_next = std::min(dt_next, ts_.dt_wanted[i]);
  dt_next = std::min(dt_next, dt_max);
  return block;
}

template <int D>
void Simulation<D>::substep(double block) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::map<std::string, double> stages0 = record_substeps ? timers.seconds : std::map<std::string, double>{};
  const bool changed = apply_modules();
  std::vector<ParticleId> fresh_ids;
  for (int i : fresh_) fresh_ids.push_back(particles.id[i]);
  // The last substep of a block rebuilt the tree at these positions (as did initialise and a
  // restart), so a block starts without a build unless particles changed or moved since.
  if (changed || (tick_now_ == 0 && moved_since_build_ > 0.0)) rebuild_tree();
  if (changed && !fresh_ids.empty() && !defects.apr_unsynchronised)
    refresh_around(indices_of(fresh_ids));  // (the build reordered the particles)
  const std::vector<int> starting = synchronised_particles();
  choose_bins(block, changed);
  if (has_mobile_point_masses()) pm_history_[tick_now_] = point_masses.pos;  // for mirror_wake
  half_kick(starting);
  kick_inherited(0.0);
  for (std::size_t k = 0; k < pm_wake_shift_.size(); ++k) point_masses.pos[k] += pm_wake_shift_[k];
  pm_wake_shift_.clear();
  const Tick next = next_sync_tick();
  advance_point_masses(static_cast<double>(next - tick_now_) * tick_);  // subcycled over [now, next]
  const std::vector<int> active = drift_to_next_sync(next);
  predict();
  active_derivatives(active);
  half_kick(active);
  ++timers.counts["substeps"];
  if (record_substeps) {
    SubstepRecord r{static_cast<long>(active.size()),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), timers.seconds};
    for (const auto& [stage, sec] : stages0) r.stages[stage] -= sec;
    substep_log.push_back(std::move(r));
  }
}

// Runs the modules on the synchronised particles. Returns true if particles were added, removed
// or replaced (new ids): their step state is carried over by id, and new ones start a step now,
// marked bin -1, with their own first timestep estimate.
template <int D>
bool Simulation<D>::apply_modules() {
  fresh_.clear();
  if (modules_.empty()) return false;
  const std::vector<ParticleId> ids_before = particles.id;
  const std::vector<double> pm_mass_before = point_masses.mass;
  const std::vector<Vec<D>> pm_pos_before = point_masses.pos;
  for (auto& m : modules_) timed(m->name(), [&] { m->before_step(*this); });
  const bool pm_changed = point_masses.mass != pm_mass_before || point_masses.pos != pm_pos_before;
  // A point mass accreted: the particles about to open a step kick with its new pull (and mirror
  // exactly that), and the point masses' own accelerations follow.
  if (pm_changed) dt_pm_ = point_mass_accelerations(point_masses, gravity, defects.point_mass_mutual_factor);
  if (particles.id == ids_before) {
    if (pm_changed) refresh_point_mass_gravity(particles, point_masses, gravity, synchronised_particles());
    return false;
  }
  std::vector<int>& fresh = fresh_;
  timed("remap", [&] { fresh = ts_.remap(ids_before, particles.id); });
  for (int i : fresh) {
    ts_.bin[i] = -1;  // marks "new": choose_bins puts it on the shortest bin in use
    if (!ts_.individual) continue;
    ts_.t_begin[i] = tick_now_;
    ts_.length[i] = 0;
    ts_.rho_last[i] = particles.rho[i];
    ts_.h_last[i] = particles.h[i];
  }
  // New particles (APR children, merged ones) carry an inherited pull from another position.
  if (!point_masses.empty() && particles.enabled(Module::gravity))
    refresh_point_mass_gravity(particles, point_masses, gravity, pm_changed ? synchronised_particles() : fresh);
  for (int i : fresh) ts_.dt_wanted[i] = fresh_timestep(i);
  return true;
}

// After a split or merge (individual timesteps): density again for the new particles and all they
// enter, forces for those and their own neighbours, at this sync point. With inherited forces, a
// child's shorter steps and a neighbour's longer one integrate the jump from the parent's force to
// the children's with different weights: a first-order loss of momentum and energy (1.1e-6 of
// sum m (|v| + c_s) in the first block of the 2D Mach-0.1 sweep, where every particle was
// synchronised). Refreshed, both sides of every changed pair open their steps on the same forces,
// and multi-rate steps differ again at third order. The APR module holds an event back until its
// own interaction partners start a step (apr_update.cpp); a sleeper farther out keeps its forces
// and is counted (timers.counts["apr_refresh_asleep"]).
template <int D>
std::vector<int> Simulation<D>::indices_of(std::vector<ParticleId> ids) const {
  std::sort(ids.begin(), ids.end());
  std::vector<int> idx;
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (std::binary_search(ids.begin(), ids.end(), particles.id[i])) idx.push_back(static_cast<int>(i));
  return idx;
}

template <int D>
void Simulation<D>::refresh_around(const std::vector<int>& fresh) {  // fresh: ascending
  auto& p = particles;
  const std::size_t n = p.size();
  const double support = kernels::support_radius(hydro.kernel);
  std::vector<Neighbour<D>> nb;
  std::vector<char> mark(n, 0);
  // Everything within a kernel of `from` (each query's h times `reach`), sleepers left out and
  // counted; `mark` keeps what earlier calls took.
  auto grow = [&](const std::vector<int>& from, double reach) {
    std::vector<int> out;
    for (int i : from) {
      if (!mark[i]) mark[i] = 1, out.push_back(i);
      tree_.symmetric(p.pos[i], reach * p.h[i], support, nb);
      for (const auto& q : nb)
        if (!mark[q.j]) mark[q.j] = 1, out.push_back(q.j);
    }
    std::vector<int> awake;
    for (int i : out) {
      if (ts_.t_end(i) == tick_now_) awake.push_back(i);
      else ++timers.counts["apr_refresh_asleep"];
    }
    std::sort(awake.begin(), awake.end());
    return awake;
  };
  // Velocities and energies now: a sleeper's prediction, a starting particle's own full-step value.
  predict();
  for (std::size_t i = 0; i < n; ++i)
    if (ts_.t_end(i) == tick_now_) vel_pred_[i] = p.vel[i], u_pred_[i] = p.u[i];
  local_sound_speeds();
  std::vector<int> ring1;
  std::vector<double> h_before;
  timed("apr_refresh", [&] {
    // Ring 1: every particle whose density sum a new particle enters (its kernel reaches it).
    ring1 = grow(fresh, 1.0);
    for (int i : ring1) h_before.push_back(p.h[i]);
    const DensityStats ds = compute_density(p, tree_, box, hydro, vel_pred_, ring1, defects);
    timers.counts["density_iterations"] += ds.iterations;
    for (int i : ring1) ts_.rho_last[i] = p.rho[i], ts_.h_last[i] = p.h[i];
    tree_.refit(p.pos, p.h);
  });
  viscosity_stage(ring1);
  std::vector<int> ring2;
  std::vector<double> dt_kept;  // ring 2's timesteps before the refresh
  ForceResult fr;
  timed("apr_refresh", [&] {
    // Ring 2: the pairs of ring 1 at its new h or its old, whichever reaches farther. It holds the
    // pairs the removed particles had too (a parent's kernel, 2^(1/D) the children's, reached
    // about two of theirs; a merged pair lay inside the merged kernel).
    ring2 = ring1;
    for (std::size_t k = 0; k < ring1.size(); ++k) {
      const int i = ring1[k];
      const std::vector<int> outer = grow({i}, std::max(1.0, h_before[k] / p.h[i]));
      ring2.insert(ring2.end(), outer.begin(), outer.end());
    }
    std::sort(ring2.begin(), ring2.end());
    for (int i : ring2) dt_kept.push_back(ts_.dt_wanted[i]);
    fr = compute_forces(p, tree_, hydro, vel_pred_, u_pred_, ring2, &ts_.dt_wanted, defects, &nu_, &force_ws_);
  });
  gravity_stage(ring2);  // (its timestep criterion too)
  // Only the new particles take the refreshed timestep: the block's length was set from the
  // others' (in a lattice many within round-off of it), so their bins stay as the block chose.
  for (std::size_t k = 0; k < ring2.size(); ++k)
    if (!std::binary_search(fresh.begin(), fresh.end(), ring2[k])) ts_.dt_wanted[ring2[k]] = dt_kept[k];
  if (!(fr.dt_min > 0.0) || std::isnan(fr.dt_min))
    throw StabilityError("timestep is not positive after refinement at t = " + std::to_string(time));
  timers.counts["apr_refreshed"] += static_cast<long>(ring2.size());
}

// A new particle's step before its first force evaluation: the Courant and force criteria (Price et
// al. 2018, eqs. 71-73) from its own h, sound speed and inherited acceleration, with v_sig = c_s.
// Without it, children three levels down (h / 8 in 1D) took their parent's step and blew up.
template <int D>
double Simulation<D>::fresh_timestep(int i) const {
  const auto& p = particles;
  if (p.fixed[i]) return INFINITY;
  const double c = particle_sound_speed(hydro.eos, p, i, p.u[i]);
  double dt = c > 0.0 ? hydro.c_courant * p.h[i] / c : INFINITY;
  const double a = p.acc[i].norm();
  if (a > 0.0) dt = std::min(dt, hydro.c_force * std::sqrt(p.h[i] / a));
  double g_over_r_max = 0.0;  // the orbital criterion of gravity_stage
  for (std::size_t k = 0; k < point_masses.size(); ++k) {
    double gr = 0.0;
    point_mass_pull(point_masses, k, p.pos[i], gravity.softening, &gr);
    g_over_r_max = std::max(g_over_r_max, gr);
  }
  if (g_over_r_max > 0.0) dt = std::min(dt, gravity.c_orbit / std::sqrt(g_over_r_max));
  return dt;
}

// Bins for the particles starting a step now (Price et al. 2018 sec. 2.3.2): the criterion's dt
// rounded down to a bin; longer bins only at their sync points; new particles (APR children and
// merged ones) on the shortest bin in use. Then the limiter, which may also wake sleepers.
template <int D>
void Simulation<D>::choose_bins(double block, bool fresh_particles) {
  timed("bins", [&] {
    auto& p = particles;
    const std::size_t n = p.size();
    int deepest = 0;
    if (fresh_particles)
      for (std::size_t i = 0; i < n; ++i) deepest = std::max<int>(deepest, ts_.bin[i]);
    std::vector<int> bin(ts_.bin.begin(), ts_.bin.end());
    std::vector<char> is_starting(n, 0);
    std::vector<int> starting;
    for (std::size_t i = 0; i < n; ++i) {
      if (ts_.t_end(i) != tick_now_) continue;
      is_starting[i] = 1;
      starting.push_back(static_cast<int>(i));
      if (p.fixed[i]) {
        bin[i] = 0;
        continue;
      }
      const int wanted = bins::bin_for(ts_.dt_wanted[i], block);
      bin[i] = ts_.bin[i] < 0 ? bins::new_particle_bin(wanted, deepest, tick_now_)
               : tick_now_ == 0 ? wanted
                                : bins::next_bin(ts_.bin[i], wanted, tick_now_);
    }
    // (No particle starts a step here when those that would were just accreted.)
    if (integrator.limiter && !starting.empty()) {
      std::vector<int> wake;
      const double support = kernels::support_radius(hydro.kernel);
      const int slack = defects.limiter_slack ? 1 : 0;
      limit_bins_to_fixpoint(p, tree_, support, starting, is_starting, integrator.max_bin_difference() + slack, bin,
                             wake);
      const bool evolve_u = hydro.eos.evolves_u();
      long woken = 0;
      const bool mobile = has_mobile_point_masses();
      for (std::size_t j = 0; j < n && !defects.limiter_no_wake; ++j) {
        if (wake[j] <= ts_.bin[j]) continue;
        const double elapsed = static_cast<double>(tick_now_ - ts_.t_begin[j]) * tick_;
        const Vec<D> x_before = p.pos[j];
        const double dkick =
            wake_particle(p, ts_, static_cast<int>(j), std::min(wake[j], bins::kMaxBin), tick_now_, tick_, evolve_u);
        if (mobile) mirror_wake(j, dkick, elapsed, x_before);
        box.wrap(p.pos[j]);
        ++woken;
      }
      timers.counts["woken"] += woken;
    }
    int max_bin = 0;
    for (int i : starting) {
      ts_.bin[i] = static_cast<std::int8_t>(std::min(bin[i], bins::kMaxBin));
      ts_.t_begin[i] = tick_now_;
      ts_.length[i] = bins::ticks_of(ts_.bin[i]);
      max_bin = std::max<int>(max_bin, ts_.bin[i]);
    }
    long& deepest_seen = timers.counts["max_bin"];
    deepest_seen = std::max<long>(deepest_seen, max_bin);
    if (audit_limiter > 0 && integrator.limiter)
      audit_limiter_bins(p, tree_, kernels::support_radius(hydro.kernel), starting, is_starting, ts_.bin,
                         integrator.max_bin_difference(), audit_limiter, step_count, limiter_audit);
  });
}

template <int D>
void Simulation<D>::half_kick(const std::vector<int>& which) {
  timed("kick_drift", [&] {
    auto& p = particles;
    const bool evolve_u = hydro.eos.evolves_u();
    if (has_mobile_point_masses())
      mirror_gas_kicks(p, point_masses, gravity, which,
                       [&](int i) { return 0.5 * static_cast<double>(ts_.length[i]) * tick_; });
    for (int i : which) {
      if (p.fixed[i]) continue;
      const double half = 0.5 * static_cast<double>(ts_.length[i]) * tick_;
      p.vel[i] += half * p.acc[i];
      if (evolve_u) p.u[i] += half * p.dudt[i];
    }
  });
}

// Drifts every particle to the next sync point (the earliest end of a step) and returns the
// particles whose step ends there. The tree is rebuilt when every particle is active there (the
// end of the block, paid once per block like a global step's build), or when at least
// 1/kRebuildShare are active and particles may have moved a quarter of the block's smallest h;
// otherwise it is refitted (always exact, only slower as boxes loosen), so a substep with few
// active particles pays no O(N log N) build.
template <int D>
Tick Simulation<D>::next_sync_tick() const {
  Tick next = bins::kBlockTicks;
  for (std::size_t i = 0; i < particles.size(); ++i) next = std::min(next, ts_.t_end(i));
  return next;
}

template <int D>
std::vector<int> Simulation<D>::drift_to_next_sync(Tick next) {
  auto& p = particles;
  const std::size_t n = p.size();
  const double dt = static_cast<double>(next - tick_now_) * tick_;
  double v2max = 0.0;
  timed("kick_drift", [&] {
#pragma omp parallel for schedule(static) reduction(max : v2max) if (n > kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
      if (p.fixed[i]) continue;
      p.pos[i] += dt * p.vel[i];
      box.wrap(p.pos[i]);
      v2max = std::max(v2max, p.vel[i].squaredNorm());
    }
  });
  tick_now_ = next;
  time = block_t0_ + static_cast<double>(tick_now_) * tick_;
  moved_since_build_ += dt * std::sqrt(v2max);
  std::size_t n_active = 0;
  for (std::size_t i = 0; i < n; ++i) n_active += ts_.t_end(i) == next;
  const bool many = n_active * kRebuildShare >= n;
  if (next == bins::kBlockTicks || (many && moved_since_build_ > 0.25 * h_min_block_)) {
    rebuild_tree();
    ++timers.counts["tree_rebuilds"];
  } else {
    timed("tree", [&] { tree_.refit(p.pos, p.h); });
  }
  std::vector<int> active;
  active.reserve(n_active);
  for (std::size_t i = 0; i < n; ++i)
    if (ts_.t_end(i) == next) active.push_back(static_cast<int>(i));
  return active;
}

// Velocities and energies at the current time (Price et al. 2018, eqs. 77-78): the half-step
// values plus the last derivative over the time since mid-step; exactly the end-of-step
// prediction for the particles whose step ends now. A sleeping particle's density and h follow
// the continuity equation from its last evaluation, d ln rho/dt = -div v, so the forces on its
// active neighbours see it at the current time to second order.
template <int D>
void Simulation<D>::predict() {
  timed("predict", [&] {
    auto& p = particles;
    const std::size_t n = p.size();
    const bool evolve_u = hydro.eos.evolves_u();
    vel_pred_.resize(n);
    u_pred_.resize(n);
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
      const double since_begin = static_cast<double>(tick_now_ - ts_.t_begin[i]) * tick_;
      const double since_mid = since_begin - 0.5 * static_cast<double>(ts_.length[i]) * tick_;
      vel_pred_[i] = p.fixed[i] ? p.vel[i] : Vec<D>(p.vel[i] + since_mid * p.acc[i]);
      u_pred_[i] = (p.fixed[i] || !evolve_u) ? p.u[i] : p.u[i] + since_mid * p.dudt[i];
      if (ts_.t_end(i) != tick_now_ && !p.fixed[i]) {
        // h grows by exp(div v t / D), rho falls by its D-th power (one exp per particle).
        const double grow = std::exp(p.divv[i] * since_begin / D);
        double shrink = 1.0 / grow;
        for (int k = 1; k < D; ++k) shrink /= grow;
        p.rho[i] = ts_.rho_last[i] * shrink;
        p.h[i] = ts_.h_last[i] * grow;
      }
    }
  });
}

template <int D>
void Simulation<D>::active_derivatives(const std::vector<int>& active) {
  auto& p = particles;
  divv_old_.resize(p.size());
  for (int i : active) divv_old_[i] = p.divv[i];
  density_stage(active);
  for (int i : active) {
    ts_.rho_last[i] = p.rho[i];
    ts_.h_last[i] = p.h[i];
  }
  timed("tree", [&] { tree_.refit(p.pos, p.h); });
  // The switch integrates over each particle's own step, so it runs once per step length.
  timed("switch", [&] {
    std::map<Tick, std::vector<int>> by_length;
    for (int i : active) by_length[ts_.length[i]].push_back(i);
    for (const auto& [len, idx] : by_length)
      update_viscosity_switch(p, hydro, u_pred_, divv_old_, static_cast<double>(len) * tick_, idx, defects,
                              &ts_.dt_wanted);
  });
  viscosity_stage(active);
  ForceResult fr;
  timed("force", [&] {
    fr = compute_forces(p, tree_, hydro, vel_pred_, u_pred_, active, &ts_.dt_wanted, defects, &nu_,
                       &force_ws_);
  });
  timers.counts["force_pairs"] += fr.pairs;
  const double dt_gravity = gravity_stage(active);
  if (!(std::min(fr.dt_min, dt_gravity) > 0.0) || std::isnan(fr.dt_min))
    throw StabilityError("timestep is not positive at t = " + std::to_string(time));
  particle_updates += static_cast<long>(active.size());
}


template class Simulation<1>;
template class Simulation<2>;
template class Simulation<3>;

}  // namespace aprsph
