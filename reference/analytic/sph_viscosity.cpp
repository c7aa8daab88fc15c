// Kernel moments and the sound-wave damping rate of the SPH artificial viscosity's continuum limit.
#include "reference/analytic/sph_viscosity.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "reference/analytic/kernels.hpp"
#include "reference/analytic/quadrature.hpp"

namespace aprsph::reference {

namespace {

// Surface of the unit sphere in d dimensions: 2, 2 pi, 4 pi.
double surface(int d) {
  const double pi = std::acos(-1.0);
  return d == 1 ? 2.0 : d == 2 ? 2.0 * pi : 4.0 * pi;
}

}  // namespace

double kernel_mean_distance(const std::string& kernel, int dim) {
  const Kernel k = Kernel::from_name(kernel, dim);
  // Panels of width 1/4 align with the pieces' joins (q = 1, 2 or the Wendland support), so the
  // 16-point rule integrates each polynomial piece exactly.
  const int panels = static_cast<int>(k.support() * 4);
  return surface(dim) * integrate([&](double q) { return k.w(q, 1.0) * std::pow(q, dim); }, 0.0, k.support(), panels, 16);
}

double av_shear_coefficient(const std::string& kernel, int dim) {
  const double d = dim;
  return (d + 1.0) * kernel_mean_distance(kernel, dim) / (2.0 * d * (d + 2.0));
}

double av_sound_damping_rate(const std::string& kernel, int dim, double alpha, double c, double h, double k) {
  return 0.75 * av_shear_coefficient(kernel, dim) * alpha * c * h * k * k;
}

double av_sound_damping_rate_lattice(const std::string& kernel, int dim, double alpha, double c, double h, double k,
                                     double dx) {
  const Kernel w = Kernel::from_name(kernel, dim);
  const double reach = w.support() * h;
  const int n = static_cast<int>(std::ceil(reach / dx));
  // Lattice vectors r = dx (i, j, l) within the support, with their (r_x / r)^2 W'(r) dx^d.
  std::vector<double> rx, weight;
  const int ny = dim > 1 ? n : 0, nz = dim > 2 ? n : 0;
  for (int i = -n; i <= n; ++i)
    for (int j = -ny; j <= ny; ++j)
      for (int l = -nz; l <= nz; ++l) {
        const double x = i * dx, r = dx * std::sqrt(double(i * i + j * j + l * l));
        if (i == 0 || !(r < reach)) continue;
        rx.push_back(x);
        weight.push_back(std::pow(dx, dim) * (x * x) / (r * r) * w.dw_dr(r, h));
      }
  // <v a> over the particles of one wavelength, v = cos(k x_a) at x_a = (a + 1/2) dx.
  const int m = static_cast<int>(std::lround(2.0 * std::acos(-1.0) / (k * dx)));
  double power = 0.0;
  for (int a = 0; a < m; ++a) {
    const double xa = (a + 0.5) * dx, v = std::cos(k * xa);
    double acc = 0.0;
    for (std::size_t b = 0; b < rx.size(); ++b) {
      const double dv = v - std::cos(k * (xa - rx[b]));
      if (dv * rx[b] < 0.0) acc += dv * weight[b];
    }
    power += v * acc / m;
  }
  return -alpha * c * power;
}

}  // namespace aprsph::reference
