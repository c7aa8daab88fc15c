// SPH kernels W(r,h) = C_d / h^d f(q), q = r/h: cubic M4, quintic M6, Wendland C2/C4/C6.
// Shapes and normalisations: Monaghan (2005, Rep. Prog. Phys. 68, 1703) for the B-splines;
// Wendland (1995) and Dehnen & Aly (2012, MNRAS 425, 1068, table 1) for the Wendland
// functions, here scaled to a compact support of 2h as in Phantom (Price et al. 2018, sec. 2.1.5).
#pragma once
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace aprsph::kernels {

// The shapes are evaluated once or twice per pair in the hot loops; GCC left Quintic::df out of
// line in the force pass of the full build (7% of a 3D Sod step in the call alone), so they are
// inlined by force.
#if defined(__GNUC__)
#define APRSPH_KERNEL_INLINE inline __attribute__((always_inline))
#define APRSPH_KERNEL_INLINE_LAMBDA __attribute__((always_inline))
#else
#define APRSPH_KERNEL_INLINE inline
#define APRSPH_KERNEL_INLINE_LAMBDA
#endif

constexpr double kPi = 3.14159265358979323846;

// max(x, 0) as a select on values, which GCC vectorises as a compare and mask (with
// -fno-trapping-math, see CMakeLists.txt); +0 for x <= 0.
APRSPH_KERNEL_INLINE double pos(double x) { return x > 0.0 ? x : 0.0; }

enum class KernelKind { cubic, quintic, wendland2, wendland4, wendland6 };

// M4 cubic spline, support 2h.
struct Cubic {
  static constexpr double kSupport = 2.0;
  static constexpr const char* kName = "cubic";
  APRSPH_KERNEL_INLINE static double f(double q) {
    if (q < 1.0) return 0.25 * (2 - q) * (2 - q) * (2 - q) - (1 - q) * (1 - q) * (1 - q);
    if (q < 2.0) return 0.25 * (2 - q) * (2 - q) * (2 - q);
    return 0.0;
  }
  APRSPH_KERNEL_INLINE static double df(double q) {
    if (q < 1.0) return -0.75 * (2 - q) * (2 - q) + 3.0 * (1 - q) * (1 - q);
    if (q < 2.0) return -0.75 * (2 - q) * (2 - q);
    return 0.0;
  }
  static constexpr double norm(int d) { return d == 1 ? 2.0 / 3.0 : d == 2 ? 10.0 / (7.0 * kPi) : 1.0 / kPi; }
};

// M6 quintic spline, support 3h.
struct Quintic {
  static constexpr double kSupport = 3.0;
  static constexpr const char* kName = "quintic";
  APRSPH_KERNEL_INLINE static double p5(double x) { return x * x * x * x * x; }
  APRSPH_KERNEL_INLINE static double p4(double x) { return x * x * x * x; }
  APRSPH_KERNEL_INLINE static double f(double q) {
    if (q < 1.0) return p5(3 - q) - 6 * p5(2 - q) + 15 * p5(1 - q);
    if (q < 2.0) return p5(3 - q) - 6 * p5(2 - q);
    if (q < 3.0) return p5(3 - q);
    return 0.0;
  }
  APRSPH_KERNEL_INLINE static double df(double q) {
    if (q < 1.0) return -5 * p4(3 - q) + 30 * p4(2 - q) - 75 * p4(1 - q);
    if (q < 2.0) return -5 * p4(3 - q) + 30 * p4(2 - q);
    if (q < 3.0) return -5 * p4(3 - q);
    return 0.0;
  }
  // The same shapes without branches, for loops the compiler vectorises: (n - q)^k_+ with
  // max(0, n - q). Inside the support each sum adds exact zeros to the branch's terms (x - 6 * 0 +
  // 15 * 0 = x), so f_flat and df_flat return f's and df's bits; beyond it they return +-0.
  APRSPH_KERNEL_INLINE static double f_flat(double q) {
    const double a = pos(3 - q), b = pos(2 - q), c = pos(1 - q);
    return p5(a) - 6 * p5(b) + 15 * p5(c);
  }
  APRSPH_KERNEL_INLINE static double df_flat(double q) {
    const double a = pos(3 - q), b = pos(2 - q), c = pos(1 - q);
    return -5 * p4(a) + 30 * p4(b) - 75 * p4(c);
  }
  static constexpr double norm(int d) {
    return d == 1 ? 1.0 / 120.0 : d == 2 ? 7.0 / (478.0 * kPi) : 1.0 / (120.0 * kPi);
  }
};

// Wendland kernels with x = q/2 in [0,1]. In 1D the C^{2k} function of the 1D family is used
// (Wendland 1995: psi_{1,1}, psi_{2,1}, psi_{3,1}); in 2D and 3D the psi_{3,1..3} family.
// `D1` selects the 1D shape; norms are 1/(H^d) times the Wendland constant with H = 2h.
template <int Order>
struct Wendland {
  static constexpr double kSupport = 2.0;
  static constexpr const char* kName = Order == 2 ? "wendland2" : Order == 4 ? "wendland4" : "wendland6";
  // Multidimensional (2D/3D) shape and derivative in q.
  APRSPH_KERNEL_INLINE static double f3(double q) {
    const double x = 0.5 * q;
    if (x >= 1.0) return 0.0;
    const double a = 1 - x;
    if constexpr (Order == 2) return a * a * a * a * (1 + 4 * x);
    else if constexpr (Order == 4) return a * a * a * a * a * a * (1 + 6 * x + 35.0 / 3.0 * x * x);
    else return a * a * a * a * a * a * a * a * (1 + 8 * x + 25 * x * x + 32 * x * x * x);
  }
  APRSPH_KERNEL_INLINE static double df3(double q) {
    const double x = 0.5 * q;
    if (x >= 1.0) return 0.0;
    const double a = 1 - x;
    // d/dq = 0.5 d/dx
    if constexpr (Order == 2) return 0.5 * (-20 * x * a * a * a);
    else if constexpr (Order == 4) return 0.5 * (-56.0 / 3.0 * x * (1 + 5 * x) * a * a * a * a * a);
    else return 0.5 * (-22 * x * (1 + 7 * x + 16 * x * x) * a * a * a * a * a * a * a);
  }
  APRSPH_KERNEL_INLINE static double f1(double q) {
    const double x = 0.5 * q;
    if (x >= 1.0) return 0.0;
    const double a = 1 - x;
    if constexpr (Order == 2) return a * a * a * (1 + 3 * x);
    else if constexpr (Order == 4) return a * a * a * a * a * (1 + 5 * x + 8 * x * x);
    else return a * a * a * a * a * a * a * (1 + 7 * x + 19 * x * x + 21 * x * x * x);
  }
  APRSPH_KERNEL_INLINE static double df1(double q) {
    const double x = 0.5 * q;
    if (x >= 1.0) return 0.0;
    const double a = 1 - x;
    if constexpr (Order == 2) return 0.5 * (-12 * x * a * a);
    else if constexpr (Order == 4) return 0.5 * (-14 * x * (1 + 4 * x) * a * a * a * a);
    else return 0.5 * (-6 * x * (3 + 18 * x + 35 * x * x) * a * a * a * a * a * a);
  }
  // Without branches (see Quintic::f_flat): a = max(0, 1 - x) gives the same bits inside the
  // support and +-0 beyond it.
  APRSPH_KERNEL_INLINE static double f3_flat(double q) {
    const double x = 0.5 * q, a = pos(1 - x);
    if constexpr (Order == 2) return a * a * a * a * (1 + 4 * x);
    else if constexpr (Order == 4) return a * a * a * a * a * a * (1 + 6 * x + 35.0 / 3.0 * x * x);
    else return a * a * a * a * a * a * a * a * (1 + 8 * x + 25 * x * x + 32 * x * x * x);
  }
  APRSPH_KERNEL_INLINE static double df3_flat(double q) {
    const double x = 0.5 * q, a = pos(1 - x);
    if constexpr (Order == 2) return 0.5 * (-20 * x * a * a * a);
    else if constexpr (Order == 4) return 0.5 * (-56.0 / 3.0 * x * (1 + 5 * x) * a * a * a * a * a);
    else return 0.5 * (-22 * x * (1 + 7 * x + 16 * x * x) * a * a * a * a * a * a * a);
  }
  APRSPH_KERNEL_INLINE static double f1_flat(double q) {
    const double x = 0.5 * q, a = pos(1 - x);
    if constexpr (Order == 2) return a * a * a * (1 + 3 * x);
    else if constexpr (Order == 4) return a * a * a * a * a * (1 + 5 * x + 8 * x * x);
    else return a * a * a * a * a * a * a * (1 + 7 * x + 19 * x * x + 21 * x * x * x);
  }
  APRSPH_KERNEL_INLINE static double df1_flat(double q) {
    const double x = 0.5 * q, a = pos(1 - x);
    if constexpr (Order == 2) return 0.5 * (-12 * x * a * a);
    else if constexpr (Order == 4) return 0.5 * (-14 * x * (1 + 4 * x) * a * a * a * a);
    else return 0.5 * (-6 * x * (3 + 18 * x + 35 * x * x) * a * a * a * a * a * a);
  }
  static constexpr double norm3(int d) {
    // Wendland constants for unit support (Dehnen & Aly 2012, table 1), divided by H^d = 2^d.
    if constexpr (Order == 2) return d == 2 ? 7.0 / kPi / 4.0 : 21.0 / (2.0 * kPi) / 8.0;
    else if constexpr (Order == 4) return d == 2 ? 9.0 / kPi / 4.0 : 495.0 / (32.0 * kPi) / 8.0;
    else return d == 2 ? 78.0 / (7.0 * kPi) / 4.0 : 1365.0 / (64.0 * kPi) / 8.0;
  }
  static constexpr double norm1() {
    if constexpr (Order == 2) return 5.0 / 4.0 / 2.0;
    else if constexpr (Order == 4) return 3.0 / 2.0 / 2.0;
    else return 55.0 / 32.0 / 2.0;
  }
};

// A kernel bound to a dimension: the object the hot loops use.
template <class K, int D>
struct Bound {
  static constexpr double kSupport = K::kSupport;
  APRSPH_KERNEL_INLINE static double f(double q) {
    if constexpr (std::is_same_v<K, Cubic> || std::is_same_v<K, Quintic>) return K::f(q);
    else if constexpr (D == 1) return K::f1(q);
    else return K::f3(q);
  }
  APRSPH_KERNEL_INLINE static double df(double q) {
    if constexpr (std::is_same_v<K, Cubic> || std::is_same_v<K, Quintic>) return K::df(q);
    else if constexpr (D == 1) return K::df1(q);
    else return K::df3(q);
  }
  // Branch-free forms (the same bits inside the support, +-0 beyond); the cubic keeps its branches.
  APRSPH_KERNEL_INLINE static double f_flat(double q) {
    if constexpr (std::is_same_v<K, Cubic>) return K::f(q);
    else if constexpr (std::is_same_v<K, Quintic>) return K::f_flat(q);
    else if constexpr (D == 1) return K::f1_flat(q);
    else return K::f3_flat(q);
  }
  APRSPH_KERNEL_INLINE static double df_flat(double q) {
    if constexpr (std::is_same_v<K, Cubic>) return K::df(q);
    else if constexpr (std::is_same_v<K, Quintic>) return K::df_flat(q);
    else if constexpr (D == 1) return K::df1_flat(q);
    else return K::df3_flat(q);
  }
  static constexpr double norm() {
    if constexpr (std::is_same_v<K, Cubic> || std::is_same_v<K, Quintic>) return K::norm(D);
    else if constexpr (D == 1) return K::norm1();
    else return K::norm3(D);
  }
  static double w(double r, double h) {
    const double hd = ipow(1.0 / h);
    return norm() * hd * f(r / h);
  }
  // dW/dr (negative inside the support).
  static double dw(double r, double h) {
    const double hd = ipow(1.0 / h);
    return norm() * hd / h * df(r / h);
  }
  // dW/dh at fixed r.
  static double dwdh(double r, double h) {
    const double q = r / h;
    const double hd = ipow(1.0 / h);
    return -norm() * hd / h * (D * f(q) + q * df(q));
  }
  static double ipow(double x) {
    if constexpr (D == 1) return x;
    else if constexpr (D == 2) return x * x;
    else return x * x * x;
  }
};

// The force gradient of Thomas & Couchman (1992, MNRAS 257, 11): df(q) inside the peak of |df|
// replaced by the peak value, so a particle closer than the peak still feels the full repulsion and
// pairs cannot form (the B-splines pair once h exceeds ~1.4 spacings; Dehnen & Aly 2012, sec. 3).
// The peak q0 solves d^2f/dq^2 = 0 on (0, support), found by bisection on the sign of the second
// derivative's finite difference, once per kernel and dimension.
template <class K>
struct PeakGradient {
  static double q0() {
    static const double q = [] {
      auto d2 = [](double x) { return K::df(x + 1e-7) - K::df(x - 1e-7); };
      // |df| rises from 0 at q = 0 (df' < 0) to the peak, then falls (df' > 0).
      double lo = 1e-3, hi = K::kSupport - 1e-3;
      for (double x = lo; x < hi; x += 1e-3)
        if (d2(x) > 0.0) {
          hi = x;
          break;
        }
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (d2(mid) < 0.0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }();
    return q;
  }
  APRSPH_KERNEL_INLINE static double df(double q) { return q < q0() ? K::df(q0()) : K::df(q); }
};

inline KernelKind parse_kernel(std::string_view s) {
  if (s == "cubic" || s == "m4") return KernelKind::cubic;
  if (s == "quintic" || s == "m6") return KernelKind::quintic;
  if (s == "wendland2" || s == "c2") return KernelKind::wendland2;
  if (s == "wendland4" || s == "c4") return KernelKind::wendland4;
  if (s == "wendland6" || s == "c6") return KernelKind::wendland6;
  throw std::invalid_argument("unknown kernel '" + std::string(s) +
                              "' (expected cubic, quintic, wendland2, wendland4, wendland6)");
}

inline const char* kernel_name(KernelKind k) {
  switch (k) {
    case KernelKind::cubic: return "cubic";
    case KernelKind::quintic: return "quintic";
    case KernelKind::wendland2: return "wendland2";
    case KernelKind::wendland4: return "wendland4";
    case KernelKind::wendland6: return "wendland6";
  }
  return "?";
}

// Calls f(Bound<K,D>{}) with the kernel type for `kind`, so hot loops are compiled per kernel.
template <int D, class F>
decltype(auto) dispatch(KernelKind kind, F&& f) {
  switch (kind) {
    case KernelKind::cubic: return f(Bound<Cubic, D>{});
    case KernelKind::quintic: return f(Bound<Quintic, D>{});
    case KernelKind::wendland2: return f(Bound<Wendland<2>, D>{});
    case KernelKind::wendland4: return f(Bound<Wendland<4>, D>{});
    case KernelKind::wendland6: break;
  }
  return f(Bound<Wendland<6>, D>{});
}

inline double support_radius(KernelKind kind) { return kind == KernelKind::quintic ? 3.0 : 2.0; }

}  // namespace aprsph::kernels
