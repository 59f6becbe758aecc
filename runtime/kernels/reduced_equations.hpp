// The reduced δ equations at θ, shared by every kernel of the one core (imposed_kernel.cpp,
// free_kernel.cpp): from the rows that TensorSimulator interpolates at θ,
//   Mr δ̈ + C δ̇ + Ke δ = f,  C = 2 Σ_i θ̇_i G1_i,
//   Ke = K + Σ_i θ̈_i G1_i + Σ_i θ̇_i (G1_i − G1_i(t_n)) / h − Σ_ij θ̇_iθ̇_j H_ij
//        (+ Σ_i θ̈_i Kg1_i for an imposed θ_i + Σ_ij θ̇_iθ̇_j Kg2_ij) (+ Σ_k a_k K_k),
//   f = −Σ_i θ̈_i g1_i − Σ_ij θ̇_iθ̇_j g2_ij (− θ̈² p11 − θ̈θ̇² p12 − θ̇⁴ p22) + Σ_k a_k Ψᵀf_k
// (runtime/tensor_simulator.hpp). ModeSpace<N> gives the types of nδ = N modes, fixed-size or
// (N = Eigen::Dynamic) the runtime's fixed-capacity ones, and maps the rows' squares
// (column-major) and vectors; assemble_equations<N, Ns> sums the terms for Ns coordinates, in one order for every
// kernel, so that they agree to round-off.
#pragma once

#include <array>
#include <memory>
#include <type_traits>

#include "common/tensor_grid.hpp"
#include "runtime/engine.hpp"
#include "runtime/linear_step.hpp"

namespace gmp::rt {

/// The largest nδ with fixed-size kernels (for 1 and 2 coordinates; 3 take the general ones). Each
/// size is an instantiation of the same templates, and they cost compile time: the sanitizer and
/// fuzzing builds compile fewer (CMake's GMP_FIXED_KERNEL_MAX).
#ifndef GMP_FIXED_KERNEL_MAX
#define GMP_FIXED_KERNEL_MAX 8
#endif
inline constexpr int kLargestFixedKernel = GMP_FIXED_KERNEL_MAX;

/// A kernel's step flattened (Eigen's small fixed-size loops inlined into it instead of called):
/// for speed, so not under the sanitizers, whose compile time it multiplies.
#if defined(__SANITIZE_ADDRESS__)
#define GMP_KERNEL_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GMP_KERNEL_FLATTEN
#endif
#endif
#ifndef GMP_KERNEL_FLATTEN
#define GMP_KERNEL_FLATTEN [[gnu::flatten]]
#endif

/// Whether nδ modes and s coordinates step on a fixed-size kernel (when they are asked for).
constexpr bool has_fixed_size_kernel(int nd, int s) {
  return nd >= 1 && nd <= kLargestFixedKernel && s <= 2;
}

/// The kernel Kernel<N, s> for nδ = nd and s coordinates (Base its interface, made from l): the
/// fixed-size one where has_fixed_size_kernel says so and fixed_size asks for it, else the general
/// one, Kernel<Eigen::Dynamic, 0>. The one rule both kinds of kernel are chosen by.
template <class Base, template <int, int> class Kernel, class Layout, int N = 1>
std::unique_ptr<Base> choose_kernel(const Layout& l, int nd, int s, bool fixed_size) {
  if constexpr (N <= kLargestFixedKernel) {
    if (fixed_size && nd == N && has_fixed_size_kernel(nd, s)) {
      if (s == 1) return std::make_unique<Kernel<N, 1>>(l);
      return std::make_unique<Kernel<N, 2>>(l);
    }
    return choose_kernel<Base, Kernel, Layout, N + 1>(l, nd, s, fixed_size);
  } else {
    return std::make_unique<Kernel<Eigen::Dynamic, 0>>(l);
  }
}

/// Which terms a database's step has, fixed at open.
struct StepLayout {
  int s = 1;                ///< coordinates
  int nd = 0;               ///< modes
  int n_loads = 0;          ///< external loads
  bool stiffening = false;  ///< the step row ends with Kg1_i, Kg2_ij (stress stiffening)
  bool load_K = false;      ///< the loads' row holds their stiffness K_k after their forces
  bool force = false;       ///< the prestress force p11 p12 p22 of one imposed coordinate
  bool modal = false;       ///< the modal prestress K3, K4 (Newton in δ)
  /// θ̈_i Kg1_i for coordinate i: an imposed one's (a free one's θ̈ would feed the joint's ringing
  /// back: docs/validation.md, "Several free coordinates").
  std::array<bool, kMaxAxes> acceleration_prestress{};
};

/// The rows at θ and the rigid motion of one evaluation.
struct StepTerms {
  /// The step table's row: M, K (nδ² each), G1_i (s nδ²), H_ij (s² nδ²), g1_i (s nδ), g2_ij (one
  /// per pair i ≤ j, nδ each), the tolerance (nδ), then with stiffening Kg1_i (s nδ²) and Kg2_ij
  /// (per pair, nδ²); every square column-major.
  const double* row = nullptr;
  const double* loads = nullptr;  ///< Ψᵀ f_k (n_l nδ), then with load_K the K_k (n_l nδ²)
  const double* amp = nullptr;    ///< the loads' amplitudes a_k
  const double* force = nullptr;  ///< p11 p12 p22 (nδ each), with force
  const double* k34 = nullptr;    ///< K3 then K4 at θ (nδ³ + nδ⁴), with modal
  const double* thd = nullptr;    ///< θ̇_i
  const double* thdd = nullptr;   ///< θ̈_i
};

/// Offsets in the step row of Ns coordinates and nδ modes.
struct RowOffsets {
  int K, G1, H, g1, g2, tol, Kg1, Kg2;
  RowOffsets(int s, int nd) {
    const int nd2 = nd * nd, pairs = s * (s + 1) / 2;
    K = nd2, G1 = 2 * nd2, H = G1 + s * nd2, g1 = H + s * s * nd2, g2 = g1 + s * nd;
    tol = g2 + pairs * nd, Kg1 = tol + nd, Kg2 = Kg1 + s * nd2;
  }
};

/// The index of the pair (i, j), i ≤ j, in the order (0,0) (0,1) … (1,1) … (kinematics.hpp).
constexpr int pair_index(int i, int j, int s) {
  return i <= j ? i * s - i * (i - 1) / 2 + (j - i) : j * s - j * (j - 1) / 2 + (i - j);
}

/// The vectors and matrices of nδ = N modes (N = Eigen::Dynamic: nd at run time).
template <int N>
struct ModeSpace {
  using V = typename ModeTypes<N>::V;
  /// The rows' squares are column-major (TensorSimulator transposes the database's at open), as
  /// the kernels' matrices: a matrix-vector product adds whole columns.
  using M = typename ModeTypes<N>::M;
  int nd;

  Eigen::Map<const M> square(const double* p) const {
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const M>(p, nd, nd);
    else
      return Eigen::Map<const M>(p);
  }
  Eigen::Map<const V> vector(const double* p) const {
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const V>(p, nd);
    else
      return Eigen::Map<const V>(p);
  }
  /// A matrix of the runtime's fixed-capacity storage, as nδ × nδ.
  auto stored(const Mat& G) const { return square(G.data()); }
  /// A vector of the runtime's fixed-capacity storage, as nδ.
  auto stored(const Vec& v) const {
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const V>(v.data(), nd);
    else
      return Eigen::Map<const V>(v.data());
  }
};

/// Mr, C, Ke, f and the tolerance at θ (the equations above), for Ns coordinates (0: l.s, known at
/// run time: the general kernel's); G1prev holds G1_i at t_n.
template <int N, int Ns>
void assemble_equations(const ModeSpace<N>& ms, const StepLayout& l, const StepTerms& at,
                        double inv_h, const std::array<Mat, kMaxAxes>& G1prev,
                        typename ModeSpace<N>::M& Mr, typename ModeSpace<N>::M& C,
                        typename ModeSpace<N>::M& Ke, typename ModeSpace<N>::V& f,
                        typename ModeSpace<N>::V& tol) {
  const int s = Ns > 0 ? Ns : l.s;
  const int nd = ms.nd, nd2 = nd * nd;
  const RowOffsets o(s, nd);
  const double* b = at.row;
  const double *thd = at.thd, *thdd = at.thdd;
  Mr = ms.square(b);
  Ke = ms.square(b + o.K);
  tol = ms.vector(b + o.tol);
  C.setZero(nd, nd);
  f.setZero(nd);
  for (int i = 0; i < s; ++i) {
    const auto Gi = ms.square(b + o.G1 + i * nd2);
    C += (2.0 * thd[i]) * Gi;
    Ke += thdd[i] * Gi + (thd[i] * inv_h) * (Gi - ms.stored(G1prev[i]));
    f -= thdd[i] * ms.vector(b + o.g1 + i * nd);
    for (int j = 0; j < s; ++j) Ke -= (thd[i] * thd[j]) * ms.square(b + o.H + (i * s + j) * nd2);
    if (l.stiffening && l.acceleration_prestress[i]) Ke += thdd[i] * ms.square(b + o.Kg1 + i * nd2);
    for (int j = i; j < s; ++j) {
      const int pair = pair_index(i, j, s);
      const double w2 = (i == j ? 1.0 : 2.0) * thd[i] * thd[j];
      f -= w2 * ms.vector(b + o.g2 + pair * nd);
      if (l.stiffening) Ke += w2 * ms.square(b + o.Kg2 + pair * nd2);
    }
  }
  if (l.force) {  // one imposed coordinate: −(θ̈² p11 + θ̈θ̇² p12 + θ̇⁴ p22)
    const double a = thdd[0], w2 = thd[0] * thd[0];
    f -= (a * a) * ms.vector(at.force) + (a * w2) * ms.vector(at.force + nd) +
         (w2 * w2) * ms.vector(at.force + 2 * nd);
  }
  for (int k = 0; k < l.n_loads; ++k) f += at.amp[k] * ms.vector(at.loads + k * nd);
  if (l.load_K)  // the loads' prestress: Σ_k a_k K_k
    for (int k = 0; k < l.n_loads; ++k)
      Ke += at.amp[k] * ms.square(at.loads + l.n_loads * nd + k * nd2);
}

}  // namespace gmp::rt
