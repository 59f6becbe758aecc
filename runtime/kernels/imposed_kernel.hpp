// The step of imposed coordinates as kernel strategies over the one reduced model: from the
// tables that TensorSimulator interpolates at θ_{n+1}, a kernel assembles the reduced equations
//   Mr δ̈ + C δ̇ + Ke δ (+ F(δ)) = f
// (runtime/tensor_simulator.hpp gives the terms) and takes one generalized-α step of them with the
// recurrences of common/generalized_alpha.hpp. Two strategies, chosen once at open by
// make_imposed_kernel:
//   FixedImposedKernel<N, s>  nδ = N ∈ {1, …, 8}, s ∈ {1, 2}: fixed-size Eigen, a closed-form inverse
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
#include "runtime/kernels/reduced_equations.hpp"

namespace gmp::rt {

using ImposedLayout = StepLayout;
using ImposedTerms = StepTerms;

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

/// The fixed-size kernel for nδ ≤ 8 and 1 or 2 coordinates when fixed_size, else the general one.
std::unique_ptr<ImposedKernel> make_imposed_kernel(const ImposedLayout& layout, bool fixed_size);

}  // namespace gmp::rt
