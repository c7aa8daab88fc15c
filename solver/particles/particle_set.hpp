// Struct-of-arrays particle storage; append, remove, reorder and I/O are generated from the field list.
#pragma once
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <type_traits>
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
  using MatD = Eigen::Matrix<double, D, D>;

#define APRSPH_DECLARE_FIELD(member, type, is_vec, h5, unit, role, module, valid) std::vector<type> member;
  APRSPH_PARTICLE_FIELDS(APRSPH_DECLARE_FIELD)
#undef APRSPH_DECLARE_FIELD

  IdAllocator ids;

  explicit ParticleSet(bool with_apr = false) {
    if (with_apr) enable(Module::apr);
  }

  bool enabled(Module m) const { return m == Module::core || (modules_ & bit(m)) != 0; }
  // Allocates the fields of module m for the current particles (APR: level 0, no parent, h_scale
  // 1, i.e. no h ramp; everything else zero). A no-op when already enabled.
  void enable(Module m) {
    if (enabled(m)) return;
    modules_ |= bit(m);
    const std::size_t n = size();
    for_each_field([&](const FieldInfo& info, auto& v) {
      if (info.module != m) return;
      using T = typename std::decay_t<decltype(v)>::value_type;
      if constexpr (std::is_arithmetic_v<T>) v.assign(n, T(0));
      else v.assign(n, T::Zero());
    });
    if (m == Module::apr) h_scale.assign(n, 1.0);
  }
  bool apr_enabled() const { return enabled(Module::apr); }
  void enable_apr() { enable(Module::apr); }
  bool number_density_enabled() const { return enabled(Module::number_density); }
  void enable_number_density() { enable(Module::number_density); }

  std::size_t size() const { return pos.size(); }

  // Calls f(info, vector) for every field of the enabled modules, in list order.
  template <class F>
  void for_each_field(F&& f) {
#define APRSPH_VISIT_FIELD(member, type, is_vec, h5, unit, role, module, valid) \
  if (enabled(module)) f(FieldInfo{#member, h5, unit, role, module, is_vec, valid}, member);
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
    if (apr_enabled()) h_scale[i] = 1.0;  // the h ramp's factor: 1 is no ramp
    if (enabled(Module::gravity)) acc_ext[i].setZero();
    if (enabled(Module::viscosity)) dvdx[i].setZero();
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
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(order.size());
    for_each_field([&](const FieldInfo&, auto& v) {
      const auto tmp = v;
      // A gather: each entry written once, so the threads' shares give the same result.
#pragma omp parallel for schedule(static) if (n > 20000)
      for (std::ptrdiff_t k = 0; k < n; ++k) v[k] = tmp[order[k]];
    });
  }

 private:
  std::uint32_t modules_ = 0;
  static std::uint32_t bit(Module m) { return std::uint32_t{1} << static_cast<unsigned>(m); }
};

}  // namespace aprsph
