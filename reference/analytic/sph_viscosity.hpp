// The continuum limit of SPH artificial viscosity in its signal-velocity form (Monaghan 1997; Price
// et al. 2018 eq. 40), as a shear and a bulk viscosity proportional to alpha c_s h with a kernel- and
// dimension-specific coefficient, and the damping rate it gives a linear sound wave.
//
// Derivation (the same expansion as Murray 1996, MNRAS 279, 402, sec. 3; Lodato & Price 2010,
// MNRAS 405, 1212, sec. 3; Monaghan 2005, Rep. Prog. Phys. 68, 1703, sec. 4.3): with q_a/rho_a^2 =
// -1/2 alpha c v_ab.rhat / rho_a on both particles, a_a = alpha c sum_b (m_b/rho) (v_ab.rhat) rhat
// W'(r_ab). Expanding v_ab = (r.grad) v - 1/2 (r.grad)^2 v and integrating over the kernel,
// a = nu [lap v + 2 grad(div v)] with nu = -1/2 alpha c I4 and I4 = int r^2 W'(r) d^d r / (d(d+2))
// = -(d+1) <r> / (d(d+2)), <r> = int r W d^d r the kernel's mean distance (by parts):
//   nu = alpha c h (d+1) <q> / (2 d (d+2)),   zeta/rho = (1 + 2/d) nu,
// <q> = <r>/h. For the 3D cubic spline <q> = 31/35, so nu = (62/525) alpha c h, twice Lodato &
// Price's 31/525 since here the signal velocity of the pair is 2 c (q on both particles); the
// Monaghan & Gingold form with h v.r / r^2 instead of v.rhat gives their h / (2(d+2)), i.e. 1/10
// (3D) and Murray's 1/8 (2D). A longitudinal plane wave feels D_L = 3 nu (lap + 2 grad div acting
// on v_x(x)), so its amplitude decays as exp(-D_L k^2 t / 2) when every pair is viscous. SPH applies
// the viscosity to approaching pairs only (v_ab.r_ab < 0): in a plane wave that is where d v_x/dx
// < 0, half of each period, and the dissipated power <v a> = -D_L k^2 A^2 <cos^2 phi H(sin phi)>
// halves, so the rate is Gamma = D_L k^2 / 4 = (3/4) nu k^2. Without the expansion in r (the
// kernel integral at finite k h) the rate is lower by only about (k h)^2 / 6 (0.16% at k h = 0.1,
// quintic). On the lattice itself, with h = dx, the pair sum is 2.4% (1D) to 3.1% (3D) above the
// integral; av_sound_damping_rate_lattice gives it, and the SPH viscous force of a lattice wave at
// t = 0 reproduces it to round-off. A run's decay rate falls below it with time: the viscosity on
// half of each period drives the wave's harmonics, which travel at nearly the same speed (resonantly,
// detuned only by the dispersion, O((k h)^2)), and the settled rate is 6% (k h = 0.1) to 10% (k h
// = 0.2) below (3/4) nu k^2.
#pragma once

#include <string>

namespace aprsph::reference {

// <q> = int (r/h) W(r, h) d^d r, in units of h (quadrature on the reference kernels).
double kernel_mean_distance(const std::string& kernel, int dim);

// nu / (alpha c h) of the signal-velocity form (see above).
double av_shear_coefficient(const std::string& kernel, int dim);

// Amplitude damping rate of a linear sound wave of wavenumber k under a constant alpha, the
// viscosity on approaching pairs only: Gamma = (3/4) nu k^2.
double av_sound_damping_rate(const std::string& kernel, int dim, double alpha, double c, double h, double k);

// The instantaneous rate of the profile v = A cos(k x) on the cubic lattice of spacing dx itself
// (the particle sum with m / rho = dx^d, Omega = 1, the viscosity on approaching pairs), for a
// wavelength of a whole number of spacings: -<v a>_particles / A^2.
double av_sound_damping_rate_lattice(const std::string& kernel, int dim, double alpha, double c, double h, double k,
                                     double dx);

}  // namespace aprsph::reference
