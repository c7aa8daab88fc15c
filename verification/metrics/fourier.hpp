// Amplitude and phase of one Fourier mode of a particle field along an axis: the field is binned
// (bin means), transformed with FFTW, and mode `mode` returned as A cos(k x - phase).
#pragma once
#include <fftw3.h>

#include <cmath>
#include <complex>
#include <vector>

namespace aprsph::verification {

struct FourierMode {
  double amplitude = 0.0;
  double phase = 0.0;  // radians, in (-pi, pi]
  // c with A cos(k x - phase) = Re(c e^{i k x}), for adding and subtracting modes.
  std::complex<double> coefficient() const { return std::polar(amplitude, -phase); }
};

inline FourierMode binned_mode(const std::vector<double>& x, const std::vector<double>& f, double lo, double length,
                               int nbins, int mode) {
  std::vector<double> sum(nbins, 0.0), count(nbins, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    int b = static_cast<int>(std::floor((x[i] - lo) / length * nbins));
    b = std::min(std::max(b, 0), nbins - 1);
    sum[b] += f[i];
    count[b] += 1.0;
  }
  std::vector<double> in(nbins);
  for (int b = 0; b < nbins; ++b) in[b] = count[b] > 0 ? sum[b] / count[b] : 0.0;
  std::vector<fftw_complex> out(nbins / 2 + 1);
  fftw_plan plan = fftw_plan_dft_r2c_1d(nbins, in.data(), out.data(), FFTW_ESTIMATE);
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  // Bin centres sit at (b + 1/2) L/n: undo that half-bin shift of the phase.
  const double re = out[mode][0], im = out[mode][1];
  FourierMode m;
  m.amplitude = 2.0 * std::hypot(re, im) / nbins;
  // sum_b f_b e^{-i k x_b'} with x_b' = b L/n; f = A cos(k x - phi) gives angle(-phi + k dx/2 ...)
  const double shift = M_PI * mode / nbins;
  m.phase = std::remainder(-std::atan2(im, re) + shift, 2.0 * M_PI);
  return m;
}

}  // namespace aprsph::verification
