// The step of Simulation<D> (global, or a block of individual timesteps), instantiated for 1, 2
// and 3 dimensions.
#include "solver/driver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/apr/apr.hpp"
#include "solver/core/error.hpp"
#include "solver/hydro/density.hpp"
#include "solver/integrate/timestep_limiter.hpp"

namespace aprsph {

template <int D>
template <class F>
void Simulation<D>::timed(const char* stage, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  timers.seconds[stage] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int D>
std::vector<int> Simulation<D>::all_indices() const {
  std::vector<int> idx(particles.size());
  std::iota(idx.begin(), idx.end(), 0);
  return idx;
}

template <int D>
void Simulation<D>::rebuild_tree() {
  timed("tree", [&] {
    tree_.build(particles.pos, particles.h, box);
    particles.reorder(tree_.permutation());
    if (ts_.size() == particles.size()) ts_.reorder(tree_.permutation());
    tree_.relabel_identity();
  });
  moved_since_build_ = 0.0;
}

template <int D>
void Simulation<D>::prepare_restart() {
  if (particles.size() == 0) throw InputError("the restart snapshot has no particles");
  tree_.build(particles.pos, particles.h, box);
  moved_since_build_ = 0.0;
}

template <int D>
void Simulation<D>::restore_timestep_state(std::vector<double> dt_wanted, std::vector<std::int8_t> bin) {
  if (dt_wanted.size() != particles.size() || bin.size() != particles.size())
    throw InputError("the restart timestep state does not match the particle count");
  ts_ = TimestepState{};
  ts_.resize(particles.size());
  ts_.dt_wanted = std::move(dt_wanted);
  ts_.bin = std::move(bin);
}

template <int D>
void Simulation<D>::derivatives(double dt_switch) {
  const std::vector<int> active = all_indices();
  divv_old_ = particles.divv;
  DensityStats ds;
  timed("density", [&] { ds = compute_density(particles, tree_, box, hydro, vel_pred_, active); });
  timers.counts["density_iterations"] += ds.iterations;
  timers.counts["density_neighbours"] += ds.neighbours;
  timers.counts["density_searches"] += ds.re_searches;
  // The tree's h must follow the new smoothing lengths for the symmetric force query.
  timed("tree", [&] { tree_.refit(particles.pos, particles.h); });
  timed("switch", [&] { update_viscosity_switch(particles, hydro, u_pred_, divv_old_, dt_switch, active, defects); });
  ForceResult fr;
  ts_.resize(particles.size());
  timed("force", [&] { fr = compute_forces(particles, tree_, hydro, vel_pred_, u_pred_, active, &ts_.dt_wanted, defects); });
  timers.counts["force_pairs"] += fr.pairs;
  if (!(fr.dt_min > 0.0) || !std::isfinite(fr.dt_min))
    throw StabilityError("timestep is not positive and finite at t = " + std::to_string(time));
  dt_next = std::min(fr.dt_min, dt_max);
  particle_updates += static_cast<long>(active.size());
}

template <int D>
void Simulation<D>::initialise() {
  if (particles.size() == 0) throw InputError("the simulation has no particles");
  rebuild_tree();
  vel_pred_ = particles.vel;
  u_pred_ = particles.u;
  derivatives(0.0);
}

template <int D>
void Simulation<D>::refresh_derivatives() {
  rebuild_tree();
  vel_pred_ = particles.vel;
  u_pred_ = particles.u;
  derivatives(0.0);
}

template <int D>
double Simulation<D>::step(double dt_limit) {
  return integrator.individual_timesteps ? block_step(dt_limit) : global_step(dt_limit);
}

template <int D>
double Simulation<D>::global_step(double dt_limit) {
  auto& p = particles;
  ts_.resize(p.size());
  const bool changed = apply_modules();  // modules may also lower dt_next (e.g. a lockstep twin)
  double dt = follow_dt_limit && std::isfinite(dt_limit) ? dt_limit : std::min(dt_next, dt_limit);
  if (changed)  // new particles (APR children: h smaller by 2^(1/d) per level) bound the step
    for (std::size_t i = 0; i < p.size(); ++i)
      if (ts_.bin[i] < 0) {
        ts_.bin[i] = 0;
        if (!follow_dt_limit) dt = std::min(dt, ts_.dt_wanted[i]);
      }
  const std::size_t n = p.size();
  const bool evolve_u = hydro.eos.evolves_u();
  timed("kick_drift", [&] {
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
  // Predicted velocity and energy at the end of the step, used in the derivatives
  // (Price et al. 2018, eqs. 77-78).
  vel_pred_.resize(n);
  u_pred_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    vel_pred_[i] = p.fixed[i] ? p.vel[i] : Vec<D>(p.vel[i] + 0.5 * dt * p.acc[i]);
    u_pred_[i] = (p.fixed[i] || !evolve_u) ? p.u[i] : p.u[i] + 0.5 * dt * p.dudt[i];
  }
  derivatives(dt);
  timed("kick_drift", [&] {
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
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
  double dt_lo = INFINITY, dt_hi = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    dt_lo = std::min(dt_lo, ts_.dt_wanted[i]);
    dt_hi = std::max(dt_hi, ts_.dt_wanted[i]);
  }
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
  for (auto& m : modules_)
    if (auto* apr = dynamic_cast<Apr<D>*>(m.get()); apr && !apr->active_particles)
      apr->active_particles = [](const Simulation<D>& s) { return s.synchronised_particles(); };
  block_t0_ = time;
  while (tick_now_ < bins::kBlockTicks) substep(block);
  time = block_t0_ + block;
  ++step_count;
  dt_next = INFINITY;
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
  // The last substep of a block rebuilt the tree at these positions (as did initialise and a
  // restart), so a block starts without a build unless particles changed or moved since.
  if (changed || (tick_now_ == 0 && moved_since_build_ > 0.0)) rebuild_tree();
  const std::vector<int> starting = synchronised_particles();
  choose_bins(block, changed);
  half_kick(starting);
  const std::vector<int> active = drift_to_next_sync();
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
  if (modules_.empty()) return false;
  const std::vector<ParticleId> ids_before = particles.id;
  for (auto& m : modules_) timed(m->name(), [&] { m->before_step(*this); });
  if (particles.id == ids_before) return false;
  for (int i : ts_.remap(ids_before, particles.id)) {
    ts_.t_begin[i] = tick_now_;
    ts_.length[i] = 0;
    ts_.bin[i] = -1;  // marks "new": choose_bins puts it on the shortest bin in use
    ts_.rho_last[i] = particles.rho[i];
    ts_.h_last[i] = particles.h[i];
    ts_.dt_wanted[i] = fresh_timestep(i);
  }
  return true;
}

// A new particle's step before its first force evaluation: the Courant and force criteria (Price et
// al. 2018, eqs. 71-73) from its own h, sound speed and inherited acceleration, with v_sig = c_s.
// Without it, children three levels down (h / 8 in 1D) took their parent's step and blew up.
template <int D>
double Simulation<D>::fresh_timestep(int i) const {
  const auto& p = particles;
  if (p.fixed[i]) return INFINITY;
  const double c = hydro.eos.sound_speed(p.rho[i], p.u[i]);
  double dt = c > 0.0 ? hydro.c_courant * p.h[i] / c : INFINITY;
  const double a = p.acc[i].norm();
  if (a > 0.0) dt = std::min(dt, hydro.c_force * std::sqrt(p.h[i] / a));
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
    if (integrator.limiter) {
      std::vector<int> wake;
      const double support = kernels::support_radius(hydro.kernel);
      limit_bins_to_fixpoint(p, tree_, support, starting, is_starting, integrator.max_bin_difference(), bin, wake);
      const bool evolve_u = hydro.eos.evolves_u();
      long woken = 0;
      for (std::size_t j = 0; j < n; ++j) {
        if (wake[j] <= ts_.bin[j]) continue;
        wake_particle(p, ts_, static_cast<int>(j), std::min(wake[j], bins::kMaxBin), tick_now_, tick_, evolve_u);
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
  });
}

template <int D>
void Simulation<D>::half_kick(const std::vector<int>& which) {
  timed("kick_drift", [&] {
    auto& p = particles;
    const bool evolve_u = hydro.eos.evolves_u();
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
std::vector<int> Simulation<D>::drift_to_next_sync() {
  auto& p = particles;
  const std::size_t n = p.size();
  Tick next = bins::kBlockTicks;
  for (std::size_t i = 0; i < n; ++i) next = std::min(next, ts_.t_end(i));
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
  DensityStats ds;
  timed("density", [&] { ds = compute_density(p, tree_, box, hydro, vel_pred_, active); });
  timers.counts["density_iterations"] += ds.iterations;
  timers.counts["density_neighbours"] += ds.neighbours;
  timers.counts["density_searches"] += ds.re_searches;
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
      update_viscosity_switch(p, hydro, u_pred_, divv_old_, static_cast<double>(len) * tick_, idx, defects);
  });
  ForceResult fr;
  timed("force", [&] { fr = compute_forces(p, tree_, hydro, vel_pred_, u_pred_, active, &ts_.dt_wanted, defects); });
  timers.counts["force_pairs"] += fr.pairs;
  if (!(fr.dt_min > 0.0) || std::isnan(fr.dt_min))
    throw StabilityError("timestep is not positive at t = " + std::to_string(time));
  particle_updates += static_cast<long>(active.size());
}


template class Simulation<1>;
template class Simulation<2>;
template class Simulation<3>;

}  // namespace aprsph
