// Struct-of-arrays particle storage; append, remove, reorder and I/O are generated from the field list.
#pragma once
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

#include "solver/core/vec.hpp"
#include "solver/particles/fields.hpp"

namespace aprsph {

// Hands out particle IDs. Stride and offset let a future MPI rank own a disjoint stripe of IDs
// without a global counter.
struct IdAllocator {
  ParticleId next = 1;
  ParticleId stride = 1;
  ParticleId take() {
    const ParticleId v = next;
    next += stride;
    return v;
  }
};

template <int D>
class ParticleSet {
 public:
  using VecD = Vec<D>;

#define APRSPH_DECLARE_FIELD(member, type, is_vec, h5, unit, role, module) std::vector<type> member;
  APRSPH_PARTICLE_FIELDS(APRSPH_DECLARE_FIELD)
#undef APRSPH_DECLARE_FIELD

  IdAllocator ids;

  explicit ParticleSet(bool with_apr = false) : apr_enabled_(with_apr) {}

  bool enabled(Module m) const {
    return m == Module::core || (m == Module::apr && apr_enabled_) ||
           (m == Module::number_density && number_density_enabled_);
  }
  bool apr_enabled() const { return apr_enabled_; }
  void enable_apr() {
    if (apr_enabled_) return;
    apr_enabled_ = true;
    level.assign(size(), 0);
    parent_id.assign(size(), 0);
    h_scale.assign(size(), 1.0);
  }
  bool number_density_enabled() const { return number_density_enabled_; }
  void enable_number_density() {
    if (number_density_enabled_) return;
    number_density_enabled_ = true;
    psi.assign(size(), 0.0);
  }

  std::size_t size() const { return pos.size(); }

  // Calls f(info, vector) for every field of the enabled modules, in list order.
  template <class F>
  void for_each_field(F&& f) {
#define APRSPH_VISIT_FIELD(member, type, is_vec, h5, unit, role, module) \
  if (enabled(module)) f(FieldInfo{#member, h5, unit, role, module, is_vec}, member);
    APRSPH_PARTICLE_FIELDS(APRSPH_VISIT_FIELD)
#undef APRSPH_VISIT_FIELD
  }
  template <class F>
  void for_each_field(F&& f) const {
    const_cast<ParticleSet*>(this)->for_each_field(
        [&](const FieldInfo& info, const auto& v) { f(info, v); });
  }

  void resize(std::size_t n) {
    for_each_field([n](const FieldInfo&, auto& v) { v.resize(n); });
  }

  // Appends a copy of particle `src` (all fields), returning the new index.
  std::size_t append_copy(std::size_t src) {
    for_each_field([src](const FieldInfo&, auto& v) { v.push_back(v[src]); });
    return size() - 1;
  }

  // Appends one particle with the core state set and everything else zero.
  std::size_t append(const VecD& x, const VecD& v, double m, double hh, double uu, bool is_fixed = false) {
    const std::size_t i = size();
    resize(i + 1);
    pos[i] = x;
    vel[i] = v;
    mass[i] = m;
    h[i] = hh;
    u[i] = uu;
    id[i] = ids.take();
    fixed[i] = is_fixed ? 1 : 0;
    acc[i].setZero();
    rho[i] = 0.0;
    omega[i] = 1.0;
    if (apr_enabled_) h_scale[i] = 1.0;  // the h ramp's factor: 1 is no ramp
    return i;
  }

  // Removes the particles flagged in `drop` (size() entries), keeping the order of the rest.
  void remove_if(const std::vector<char>& drop) {
    for_each_field([&](const FieldInfo&, auto& v) {
      std::size_t w = 0;
      for (std::size_t r = 0; r < v.size(); ++r)
        if (!drop[r]) v[w++] = v[r];
      v.resize(w);
    });
  }

  // New order: particle k of the result is particle order[k] of the input.
  void reorder(const std::vector<std::size_t>& order) {
    for_each_field([&](const FieldInfo&, auto& v) {
      auto tmp = v;
      for (std::size_t k = 0; k < order.size(); ++k) v[k] = tmp[order[k]];
    });
  }

 private:
  bool apr_enabled_ = false;
  bool number_density_enabled_ = false;
};

}  // namespace aprsph
