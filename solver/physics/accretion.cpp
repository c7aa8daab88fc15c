// Accretion onto point masses (Bate, Bonnell & Price 1995), instantiated for 1, 2 and 3 dimensions.
#include "solver/physics/accretion.hpp"

#include <algorithm>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "solver/core/error.hpp"
#include "solver/driver/conserved.hpp"

namespace aprsph {

namespace {

template <int D>
Vec3 as3(const Vec<D>& v) {
  Vec3 w = Vec3::Zero();
  for (int a = 0; a < D; ++a) w[a] = v[a];
  return w;
}

// Kinetic + thermal + gravitational energy of gas and point masses (the accretion sink term is
// the difference across an accretion event; the state between is the same but for it); over
// several processes, of every process's gas.
template <int D>
double energy_of(const Simulation<D>& sim) {
  if (sim.domain)
    return conserved_totals_shared(sim.particles, sim.point_masses, sim.gravity,
                                   [&](const std::vector<double>& x) { return sim.domain->gather_everywhere(x); })
        .total_energy();
  return conserved_totals(sim.particles, sim.point_masses, sim.gravity).total_energy();
}

// One gas particle taken by point mass k, as the point masses' update needs it.
template <int D>
struct AccretionEvent {
  ParticleId id = 0;
  int k = -1;
  double mass = 0.0;
  Vec<D> pos = Vec<D>::Zero(), vel = Vec<D>::Zero();
};

// Every process's events, in id order, on every process (the order does not depend on how the
// gas is shared out). Events travel as doubles (the id's bits copied, not converted), padded to
// the longest list with id 0, which no particle has.
template <int D>
std::vector<AccretionEvent<D>> events_of_every_process(Domain<D>& domain, const std::vector<AccretionEvent<D>>& mine) {
  constexpr std::size_t per = 3 + 2 * D;
  const std::size_t most = static_cast<std::size_t>(-domain.min_over_processes(-static_cast<double>(mine.size())));
  std::vector<double> flat(most * per, 0.0);
  for (std::size_t e = 0; e < mine.size(); ++e) {
    double* f = &flat[e * per];
    std::memcpy(&f[0], &mine[e].id, sizeof(double));
    f[1] = mine[e].k;
    f[2] = mine[e].mass;
    for (int a = 0; a < D; ++a) f[3 + a] = mine[e].pos[a], f[3 + D + a] = mine[e].vel[a];
  }
  const std::vector<double> all = domain.gather_everywhere(flat);
  std::vector<AccretionEvent<D>> out;
  for (std::size_t at = 0; at + per <= all.size(); at += per) {
    AccretionEvent<D> ev;
    std::memcpy(&ev.id, &all[at], sizeof(double));
    if (ev.id == 0) continue;
    ev.k = static_cast<int>(all[at + 1]);
    ev.mass = all[at + 2];
    for (int a = 0; a < D; ++a) ev.pos[a] = all[at + 3 + a], ev.vel[a] = all[at + 3 + D + a];
    out.push_back(ev);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

}  // namespace

template <int D>
int accreting_point_mass(const ParticleSet<D>& p, const PointMassSet<D>& pm, std::size_t i) {
  const Vec<D>& x = p.pos[i];
  const Vec<D>& v = p.vel[i];
  for (std::size_t k = 0; k < pm.size(); ++k) {
    if (!(pm.r_acc[k] > 0.0)) continue;
    const Vec<D> d = x - pm.pos[k];
    const double r2 = d.squaredNorm();
    if (r2 >= pm.r_acc[k] * pm.r_acc[k]) continue;
    if (r2 < pm.r_acc_inner[k] * pm.r_acc_inner[k]) return static_cast<int>(k);
    const Vec<D> dv = v - pm.vel[k];
    const double v2 = dv.squaredNorm(), rv = d.dot(dv);
    // |d x dv|^2 = r^2 v^2 - (d.dv)^2 against j_acc^2 = M r_acc (G = 1).
    if (!(r2 * v2 - rv * rv < pm.mass[k] * pm.r_acc[k])) continue;
    const double e = 0.5 * v2 - pm.mass[k] / std::sqrt(r2);
    if (!(e < 0.0)) continue;
    bool most_bound = true;
    for (std::size_t l = 0; l < pm.size() && most_bound; ++l) {
      if (l == k) continue;
      const Vec<D> dl = x - pm.pos[l];
      const double el = 0.5 * (v - pm.vel[l]).squaredNorm() - pm.mass[l] / dl.norm();
      most_bound = !(el < e);
    }
    if (most_bound) return static_cast<int>(k);
  }
  return -1;
}

template <int D>
void Accretion<D>::before_step(Simulation<D>& sim) {
  auto& p = sim.particles;
  auto& pm = sim.point_masses;
  this_step_.clear();
  if (pm.empty()) return;
  const std::vector<int> candidates = sim.synchronised_particles();
  const int n = static_cast<int>(candidates.size());
  std::vector<int> target(n, -1);
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
  for (int a = 0; a < n; ++a)
    if (!p.fixed[candidates[a]]) target[a] = accreting_point_mass(p, pm, candidates[a]);
  bool any = false;
  for (int t : target) any = any || t >= 0;
  if (sim.domain) any = sim.domain->min_over_processes(any ? 0.0 : 1.0) == 0.0;  // every process together
  if (!any) return;

  const double e_before = energy_of(sim);
  std::vector<char> drop(p.size(), 0);
  std::vector<long> n_step(pm.size(), 0);
  std::vector<double> dm_step(pm.size(), 0.0);
  // In candidate (index) order, so the sums are the same whatever the thread count; each accreted
  // particle's force goes to its point mass (summed over the processes at the kick).
  std::vector<AccretionEvent<D>> events;
  for (int a = 0; a < n; ++a) {
    const int k = target[a];
    if (k < 0) continue;
    const int i = candidates[a];
    events.push_back({p.id[i], k, p.mass[i], p.pos[i], p.vel[i]});
    sim.inherit_accreted_force(static_cast<std::size_t>(k), i);
    drop[i] = 1;
  }
  if (sim.domain) events = events_of_every_process(*sim.domain, events);
  for (const AccretionEvent<D>& ev : events) {
    const int k = ev.k;
    this_step_.push_back({ev.id, ev.mass, as3<D>(ev.pos), as3<D>(ev.vel)});
    const double m = ev.mass * sim.defects.accretion_mass_factor, M = pm.mass[k], M1 = M + m;
    const Vec3 l_before = M * as3<D>(pm.pos[k]).cross(as3<D>(pm.vel[k])) + m * as3<D>(ev.pos).cross(as3<D>(ev.vel));
    if (!pm.fixed[k]) {
      pm.pos[k] = (M * pm.pos[k] + m * ev.pos) / M1;
      pm.vel[k] = (M * pm.vel[k] + m * ev.vel) / M1;
    }
    pm.mass[k] = M1;
    // What the new orbital angular momentum does not carry is the point mass's spin.
    if (!sim.defects.accretion_no_spin) pm.spin[k] += l_before - M1 * as3<D>(pm.pos[k]).cross(as3<D>(pm.vel[k]));
    pm.accreted_mass[k] += m;
    pm.n_accreted[k] += 1;
    n_step[k] += 1;
    dm_step[k] += m;
  }
  p.remove_if(drop);
  energy_removed_ += e_before - energy_of(sim);
  for (std::size_t k = 0; k < pm.size(); ++k)
    if (n_step[k] > 0)
      rows_.push_back({sim.time, pm.id[k], n_step[k], dm_step[k], pm.accreted_mass[k], pm.mass[k], as3<D>(pm.pos[k]),
                       as3<D>(pm.vel[k]), pm.spin[k], energy_removed_});
}

template <int D>
std::vector<SeriesFile> Accretion<D>::series_files() const {
  return {{"accretion.csv", "time,id,n_step,dm_step,accreted_mass,mass,x,y,z,vx,vy,vz,sx,sy,sz,energy_removed"}};
}

template <int D>
void Accretion<D>::take_series_rows(std::map<std::string, std::vector<std::string>>& rows) {
  auto& out = rows["accretion.csv"];
  for (; emitted_ < rows_.size(); ++emitted_) {
    const AccretionRow& r = rows_[emitted_];
    std::ostringstream os;
    os << std::setprecision(17) << r.time << ',' << r.id << ',' << r.n_step << ',' << r.dm_step << ','
       << r.accreted_mass << ',' << r.mass;
    for (const Vec3* v : {&r.pos, &r.vel, &r.spin})
      for (int a = 0; a < 3; ++a) os << ',' << (*v)[a];
    os << ',' << r.energy_removed;
    out.push_back(os.str());
  }
}

template class Accretion<1>;
template class Accretion<2>;
template class Accretion<3>;
template int accreting_point_mass<1>(const ParticleSet<1>&, const PointMassSet<1>&, std::size_t);
template int accreting_point_mass<2>(const ParticleSet<2>&, const PointMassSet<2>&, std::size_t);
template int accreting_point_mass<3>(const ParticleSet<3>&, const PointMassSet<3>&, std::size_t);

}  // namespace aprsph
