// Power-of-two timestep bins for individual (block) timesteps (Price et al. 2018, PASA 35, e031,
// sec. 2.3.2): bin b steps dt_block / 2^b, times are integer ticks of dt_block / 2^kMaxBin.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace aprsph {

// How a Simulation steps: one global timestep (exact round-off conservation, the default), or
// individual bins with the Saitoh & Makino (2009) limiter.
struct IntegratorConfig {
  bool individual_timesteps = false;
  bool limiter = true;
  // No particle steps more than this factor longer than a neighbour (a power of two, >= 2).
  double limiter_factor = 4.0;
  int max_bin_difference() const { return static_cast<int>(std::lround(std::log2(limiter_factor))); }
};

using Tick = std::int64_t;

namespace bins {

// Deepest bin below the block: 2^40 ticks per block keeps tick counts exact in a double.
constexpr int kMaxBin = 40;
constexpr Tick kBlockTicks = Tick{1} << kMaxBin;

inline Tick ticks_of(int bin) { return Tick{1} << (kMaxBin - bin); }

// The longest bin whose step does not exceed dt (rounded down to a power of two of the block).
inline int bin_for(double dt, double dt_block) {
  if (!(dt < dt_block)) return 0;
  if (!(dt > 0.0)) return kMaxBin;
  const int b = static_cast<int>(std::ceil(std::log2(dt_block / dt)));
  return std::min(std::max(b, 0), kMaxBin);
}

// True when `t` is a synchronisation point of `bin` (a particle may start a step of that bin).
inline bool aligned(Tick t, int bin) { return t % ticks_of(bin) == 0; }

// The bin a particle takes when it starts a step at tick t: as deep as its criterion asks
// (a shorter bin is always allowed), or longer only as far as t is a sync point of the new bin.
inline int next_bin(int old_bin, int wanted, Tick t) {
  if (wanted >= old_bin) return wanted;
  int b = wanted;
  while (b < old_bin && !aligned(t, b)) ++b;
  return b;
}

// The bin of a particle created at tick t (an APR child or merged particle): at least as deep as
// its criterion and the deepest bin in use, and deep enough that t is one of its sync points, so
// its step ends inside the block like every other.
inline int new_particle_bin(int wanted, int deepest, Tick t) {
  int b = std::max(wanted, deepest);
  while (b < kMaxBin && !aligned(t, b)) ++b;
  return b;
}

// The block length: the shortest desired step times the largest power of two that keeps the
// longest bin within the longest desired step, so the shortest particle steps exactly its own
// dt (as a global step would) and a uniform problem gets one bin.
inline double block_length(double dt_min, double dt_max_desired) {
  if (!(dt_max_desired > dt_min)) return dt_min;
  const double ratio = std::log2(dt_max_desired / dt_min);  // +inf if a particle wants no limit
  const int levels = ratio >= kMaxBin ? kMaxBin : static_cast<int>(std::floor(ratio));
  return std::ldexp(dt_min, levels);
}

}  // namespace bins

// Per-particle step state, indexed like the particles: bin, the tick the current step began and
// its length in ticks (a power of two, or shortened by a wake-up), the criterion's dt, and the
// density and h of the last evaluation (from which a sleeping particle's are predicted).
struct TimestepState {
  std::vector<std::int8_t> bin;
  std::vector<Tick> t_begin, length;
  std::vector<double> dt_wanted, rho_last, h_last;
  // False for global steps, which need only bin and dt_wanted: t_begin, length, rho_last and
  // h_last stay empty (32 of the 41 bytes per particle).
  bool individual = true;

  std::size_t size() const { return bin.size(); }
  void resize(std::size_t n) {
    bin.resize(n, 0);
    dt_wanted.resize(n, INFINITY);
    if (!individual) {
      for (auto* v : {&t_begin, &length}) std::vector<Tick>().swap(*v);
      for (auto* v : {&rho_last, &h_last}) std::vector<double>().swap(*v);
      return;
    }
    t_begin.resize(n, 0);
    length.resize(n, bins::kBlockTicks);
    rho_last.resize(n, 0.0);
    h_last.resize(n, 0.0);
  }
  Tick t_end(std::size_t i) const { return t_begin[i] + length[i]; }

  // New order: entry k takes old entry order[k] (as ParticleSet::reorder).
  template <class Index>
  void reorder(const std::vector<Index>& order) {
    permute(bin, order);
    permute(t_begin, order);
    permute(length, order);
    permute(dt_wanted, order);
    permute(rho_last, order);
    permute(h_last, order);
  }

  // After particles were added or removed (APR): carries state over by particle id; returns
  // the indices whose id is new (children, merged particles), which get the defaults.
  template <class Id>
  std::vector<int> remap(const std::vector<Id>& old_ids, const std::vector<Id>& new_ids) {
    const std::vector<std::ptrdiff_t> from = old_index(old_ids, new_ids);
    TimestepState out;
    out.individual = individual;
    out.resize(new_ids.size());
    std::vector<int> fresh;
    for (std::size_t k = 0; k < new_ids.size(); ++k) {
      const std::ptrdiff_t o = from[k];
      if (o < 0) {
        fresh.push_back(static_cast<int>(k));
        continue;
      }
      out.bin[k] = bin[o];
      out.dt_wanted[k] = dt_wanted[o];
      if (!individual) continue;
      out.t_begin[k] = t_begin[o];
      out.length[k] = length[o];
      out.rho_last[k] = rho_last[o];
      out.h_last[k] = h_last[o];
    }
    *this = std::move(out);
    return fresh;
  }

 private:
  // For each new id its index among the old ids, -1 if it is new. The particles a module keeps
  // stay in order and new ids exceed every old one (the id counter only grows), so one walk over
  // both lists pairs them; a list that breaks either rule takes a hash map. The walk is linear and
  // needs no map: a hash map of 10^6 ids cost 26 ms, 1% of a step, and 40 bytes per particle.
  template <class Id>
  static std::vector<std::ptrdiff_t> old_index(const std::vector<Id>& old_ids, const std::vector<Id>& new_ids) {
    std::vector<std::ptrdiff_t> from(new_ids.size(), -1);
    if (old_ids.empty()) return from;
    const Id newest_old = *std::max_element(old_ids.begin(), old_ids.end());
    std::size_t w = 0;
    bool walked = true;
    for (std::size_t k = 0; k < new_ids.size() && walked; ++k) {
      if (new_ids[k] > newest_old) continue;
      while (w < old_ids.size() && old_ids[w] != new_ids[k]) ++w;
      if (w == old_ids.size()) walked = false;
      else from[k] = static_cast<std::ptrdiff_t>(w++);
    }
    if (walked) return from;
    std::unordered_map<Id, std::size_t> where;
    where.reserve(old_ids.size());
    for (std::size_t k = 0; k < old_ids.size(); ++k) where.emplace(old_ids[k], k);
    for (std::size_t k = 0; k < new_ids.size(); ++k) {
      const auto it = where.find(new_ids[k]);
      from[k] = it == where.end() ? -1 : static_cast<std::ptrdiff_t>(it->second);
    }
    return from;
  }
  template <class T, class Index>
  static void permute(std::vector<T>& v, const std::vector<Index>& order) {
    if (v.empty()) return;  // an array global steps do not keep
    std::vector<T> tmp(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
    v.swap(tmp);
  }
};

}  // namespace aprsph
