// `aprsph bench`: particle updates per second for the density pass, the force pass and a whole step
// on 3D periodic lattices, and for the 3D Sod problem at Phantom's shock-tube resolution.
#pragma once
#include <string>
#include <vector>

#include "solver/driver/simulation.hpp"

namespace aprsph::verification {

struct BenchOptions {
  std::vector<double> sizes{1e5, 1e6};
  std::string kernel = "wendland2";
  double h_fact = 1.3;
  int steps = 3;
  std::string json_path;
  bool skip_sod = false;
  // The side-by-side table of the performance issue: 3D Sod in Phantom's own setup (82 944
  // particles, t = 0.2) with quintic h_fact 1.0 and Wendland C2 h_fact 1.3, run to the end, against
  // Phantom's figures quoted as constants.
  bool phantom_table = false;
};

int run_bench(const BenchOptions& opt);

// The bench's scene: a 3D periodic cubic lattice of n^3 particles with a small sound-wave velocity,
// so every code path is exercised.
Simulation<3> bench_lattice(int n, const std::string& kernel, double h_fact);

}  // namespace aprsph::verification
