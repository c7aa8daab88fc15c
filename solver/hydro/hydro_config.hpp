// Numerical settings of the hydrodynamics: kernel, smoothing length, dissipation switches.
#pragma once
#include "solver/kernels/kernels.hpp"
#include "solver/physics/eos.hpp"

namespace aprsph {

// Below this many particles a pass runs on one thread: waking a team costs more than it saves.
constexpr int kParallelThreshold = 4000;
// The same for the neighbour passes (density, force, velocity gradient), whose cost per particle
// is its pair loop: about 5 us in 3D, so two threads pay off from about a hundred particles
// (a substep with 925 of 97 336 particles active ran on one thread below the general threshold).
// 1D pair loops are short, so 1D keeps the general threshold.
template <int D>
constexpr int kParallelPairThreshold = D == 3 ? 128 : D == 2 ? 512 : kParallelThreshold;

// Density and force passes walk the tree once per cell of at most this many particles and
// filter a per-cell candidate cache for each particle (see NeighbourTree::collect_*).
constexpr int kCellSize = 24;

// The artificial viscosity's shear viscosity coefficient per unit alpha c_s h in d dimensions
// with disc_viscosity (see HydroConfig::disc_viscosity): 1 / (2 (d + 2)).
inline double disc_viscosity_coefficient(int d) { return 1.0 / (2.0 * (d + 2)); }

struct HydroConfig {
  kernels::KernelKind kernel = kernels::KernelKind::quintic;
  double h_fact = 1.0;        // h = h_fact (m/rho)^(1/d), or h_fact n^(-1/d) (number_density_h)
  // Smoothing lengths from the particle number density n_i = sum_j W(r_ij, h_i) rather than from
  // rho_i/m_i, with the density still the mass-weighted sum (Hopkins 2013, MNRAS 428, 2840, sec. 2:
  // the h-determining weight x~ = 1, the volume weight x = m). With unequal masses (APR) h then
  // varies smoothly across a mass jump instead of jumping with m^(1/d), which reduces the
  // scatter-versus-gather pressure imbalance behind the density blip at a refinement boundary.
  // Identical to the mass-based h for equal masses. Adds the per-particle field psi (allocated
  // by the first density pass: Module::number_density).
  bool number_density_h = false;
  // Thomas & Couchman (1992) gradient in the force and energy equations (kernels::PeakGradient):
  // both use the same pair terms, so momentum and energy stay conserved exactly; the density sum is
  // untouched. For APR's h ramp, which gives fine particles up to the coarse h (2 fine spacings
  // in 1D), where the quintic pairs.
  bool peak_gradient = false;
  double h_tolerance = 1e-6;  // relative convergence of the h-rho iteration (Phantom: 1e-4)
  Eos eos;
  // Artificial viscosity (Monaghan 1997 signal velocity, Price et al. 2018 eqs. 40-42).
  double alpha_min = 0.0;
  double alpha_max = 1.0;
  double beta = 2.0;
  bool viscosity_switch = true;  // Cullen & Dehnen (2010); off means alpha = alpha_max always
  double alpha_decay = 0.1;      // sigma in tau = h / (sigma c_s), Price et al. 2018 eq. 46
  // The artificial viscosity as a disc viscosity (Lodato & Price 2010, MNRAS 405, 1212, sec. 3;
  // Phantom's disc_viscosity): q_a = -1/2 rho_a (alpha_a c_a - beta v.rhat) (h_a / r) v.rhat for
  // approaching and receding pairs alike (beta only when approaching), alpha = alpha_max (no
  // switch). Its continuum limit is a shear viscosity nu = alpha c_s h / (2 (d + 2)) whatever the
  // kernel, i.e. alpha_SS = alpha_AV h / (10 H) in 3D and h / (8 H) in 2D (the h / r factor makes
  // the kernel moment integrate to d exactly; Lodato & Price 2010 eqs. 34-38; Murray 1996).
  bool disc_viscosity = false;
  // Physical shear viscosity (Navier-Stokes, traceless; no bulk term) with two first derivatives
  // (Flebbe et al. 1994; Lodato & Price 2010, sec. 3.2): nu constant, or alpha_SS c_s H with
  // H = c_s / Omega_K about the point masses. Its timestep: dt < c_visc h^2 / nu (Phantom: 0.4
  // C_force = 0.1).
  enum class ShearViscosity { none, constant, alpha_disc };
  ShearViscosity shear_viscosity = ShearViscosity::none;
  double nu = 0.0;        // constant kinematic viscosity
  double alpha_ss = 0.0;  // Shakura-Sunyaev alpha of the alpha_disc prescription
  double c_visc = 0.1;
  // Artificial conductivity (Price 2008, J. Comp. Phys. 227, 10040), alpha_u = 1 with
  // v_sig^u = sqrt(|P_a - P_b| / rho_ab).
  double alpha_u = 1.0;
  // Timestep factors (Price et al. 2018 eqs. 71-73).
  double c_courant = 0.3;
  double c_force = 0.25;
  // Cell-cached neighbour search (false: one tree walk per particle; the same results, slower).
  bool neighbour_cells = true;
};

}  // namespace aprsph
