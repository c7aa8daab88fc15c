// Neumaier's compensated sum (Z. Angew. Math. Mech. 54, 39, 1974): the total of N terms is good
// to ~1 ulp instead of ~N ulp, so conservation diagnostics measure the physics, not the summation.
#pragma once
#include <cmath>

namespace aprsph {

struct CompensatedSum {
  double s = 0.0, c = 0.0;
  void add(double x) {
    const double t = s + x;
    c += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
    s = t;
  }
  double value() const { return s + c; }
};

}  // namespace aprsph
