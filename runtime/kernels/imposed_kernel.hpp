// The step of imposed coordinates as kernel strategies over the one reduced model: from the
// tables that TensorSimulator interpolates at θ_{n+1}, a kernel assembles the reduced equations
//   Mr δ̈ + C δ̇ + Ke δ (+ F(δ)) = f
// (runtime/tensor_simulator.hpp gives the terms) and takes one generalized-α step of them with the
// recurrences of common/generalized_alpha.hpp. Two strategies, chosen once at open by
// make_imposed_kernel:
//   FixedImposedKernel<N>  nδ = N ∈ {1, …, 8}: fixed-size Eigen on the stack, a closed-form inverse
//                          for N ≤ 4 and a fixed-size LU above;
//   FixedImposedKernel<Eigen::Dynamic>, the general kernel: any nδ ≤ GMP_MAX_MODES, the runtime's
//                          fixed-capacity matrices and an LU sized at open.
// Both compute the same equations in the same order, so they agree to round-off
// (tests/runtime/test_kernels.cpp). Neither allocates or throws in a step.
#pragma once

#include <array>
#include <memory>

#include "common/generalized_alpha.hpp"
#include "common/tensor_grid.hpp"
#include "runtime/engine.hpp"

namespace gmp::rt {

/// Which terms a database's imposed step has, fixed at open.
struct ImposedLayout {
  int s = 1;            ///< coordinates
  int nd = 0;           ///< modes
  int n_loads = 0;      ///< external loads
  bool stiffening = false;  ///< the step table's row ends with Kg1_i, Kg2_ij (stress stiffening)
  bool load_K = false;      ///< the loads' row holds their stiffness K_k after their forces
  bool force = false;       ///< the prestress force p11 p12 p22 of one imposed coordinate
  bool modal = false;       ///< the modal prestress K3, K4 (Newton in δ)
  /// θ̈_i Kg1_i for coordinate i: an imposed one's (a free one's θ̈ would feed the joint's ringing
  /// back: docs/validation.md, "Several free coordinates").
  std::array<bool, kMaxAxes> acceleration_prestress{};
};

/// The tables at θ_{n+1} and the inputs of one step.
struct ImposedTerms {
  /// The step table's row: M, K (nδ² each), G1_i (s nδ²), H_ij (s² nδ²), g1_i (s nδ), g2_ij (one
  /// per pair i ≤ j, nδ each), the tolerance (nδ), then with stiffening Kg1_i (s nδ²) and Kg2_ij
  /// (per pair, nδ²); every square row-major.
  const double* row = nullptr;
  const double* loads = nullptr;  ///< Ψᵀ f_k (n_l nδ), then with load_K the K_k (n_l nδ²)
  const double* amp = nullptr;    ///< the loads' amplitudes a_k
  const double* force = nullptr;  ///< p11 p12 p22 (nδ each), with force
  const double* k34 = nullptr;    ///< K3 then K4 at θ (nδ³ + nδ⁴), with modal
  const double* thd = nullptr;    ///< θ̇_i at t_{n+1}
  const double* thdd = nullptr;   ///< θ̈_i at t_{n+1}
};

/// The state of the modes at t_n, advanced to t_{n+1} by a successful step.
struct ModalState {
  Vec& d;    ///< δ
  Vec& v;    ///< δ̇
  Vec& acc;  ///< δ̈
  Vec& a;    ///< the recurrences' acceleration-like variable
  /// G1_i at t_n (s of them): the backward difference of the rate term θ̇_i dG1_i/dt; G1_i at
  /// t_{n+1} on success.
  std::array<Mat, kMaxAxes>& G1;
};

class ImposedKernel {
 public:
  virtual ~ImposedKernel() = default;
  /// "fixed-size" or "general", for benchmarks and messages.
  virtual const char* name() const = 0;
  /// One step of size st.h: Newton to the projected tolerance (paper Eq. 27), |r_j| < tol_j, or
  /// with fixed > 0 exactly `fixed` corrections without the check (a bounded cost). Returns false,
  /// the state unchanged, if the check fails or δ is not finite; iterations receives the corrections.
  virtual bool step(const ImposedTerms& at, const AlphaStep& st, int fixed, ModalState& x,
                    int* iterations) = 0;
};

/// The fixed-size kernel for nδ ≤ 8 when fixed_size, else the general one.
std::unique_ptr<ImposedKernel> make_imposed_kernel(const ImposedLayout& layout, bool fixed_size);

}  // namespace gmp::rt
