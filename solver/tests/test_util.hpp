// Shared helpers for solver tests: seeded random particle sets and lattices.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "solver/driver/simulation.hpp"

namespace aprsph::test_util {

template <int D>
Vec<D> random_point(std::mt19937_64& rng, const Box<D>& box) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec<D> x;
  for (int k = 0; k < D; ++k) x[k] = box.lo[k] + u(rng) * box.length(k);
  return x;
}

// A cubic lattice of n per side filling the box, with mass giving density rho0.
template <int D>
void fill_lattice(ParticleSet<D>& p, const Box<D>& box, int n, double rho0, double h_fact, double u0) {
  double vol = 1.0;
  for (int k = 0; k < D; ++k) vol *= box.length(k);
  long total = 1;
  for (int k = 0; k < D; ++k) total *= n;
  const double m = rho0 * vol / total;
  const double dx = box.length(0) / n;
  for (long c = 0; c < total; ++c) {
    Vec<D> x;
    long r = c;
    for (int k = 0; k < D; ++k) {
      x[k] = box.lo[k] + (r % n + 0.5) * box.length(k) / n;
      r /= n;
    }
    p.append(x, Vec<D>::Zero(), m, h_fact * dx, u0);
  }
}

// The neighbour-search scenes, each handed to check(pos, h, box, first): random points with one h
// (first = true), then h mixed by factors 2 and 16, then half the points clustered near a corner
// across the periodic edge with small h. The same seed gives the same scenes.
template <int D, class F>
void neighbour_scenes(unsigned seed, bool periodic, F&& check) {
  std::mt19937_64 rng(seed);
  Box<D> box;
  for (int k = 0; k < D; ++k) box.periodic[k] = periodic;
  const int n = D == 1 ? 400 : D == 2 ? 1500 : 3000;
  const double h0 = 0.6 * std::pow(1.0 / n, 1.0 / D);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec<D>> pos;
  std::vector<double> h;
  for (int i = 0; i < n; ++i) {
    pos.push_back(random_point(rng, box));
    h.push_back(h0);
  }
  check(pos, h, box, true);
  for (double factor : {2.0, 16.0}) {
    for (int i = 0; i < n; ++i) h[i] = u(rng) < 0.5 ? h0 : std::min(h0 * factor, 0.2);
    check(pos, h, box, false);
  }
  for (int i = 0; i < n / 2; ++i) {
    for (int k = 0; k < D; ++k) pos[i][k] = std::fmod(0.98 + 0.05 * u(rng), 1.0);
    h[i] = 0.1 * h0;
  }
  check(pos, h, box, false);
}

}  // namespace aprsph::test_util
