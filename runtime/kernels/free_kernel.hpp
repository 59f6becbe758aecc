// The equations of free coordinates as kernel strategies over the one reduced model: with
// η = [θ; δ], the residual of the free θ equations and the δ equations at an iterate, and their
// iteration matrix, from the rows TensorSimulator interpolates there (the θ equations are
// Lagrange's for the kinetic energy of q = ρ(θ) + Ψ(θ) δ: runtime/tensor_simulator_free.cpp gives
// them). TensorSimulator runs Newton over them; a kernel assembles and solves. Two strategies,
// chosen once at open by make_free_kernel:
//   FixedFreeKernel<N, s>  nδ = N ∈ {1, …, 8}, s ∈ {1, 2} coordinates: fixed-size Eigen;
//   the general kernel      any nδ ≤ GMP_MAX_MODES: the runtime's fixed-capacity matrices.
// Both sum the same terms in the same order (tests/runtime/test_one_core.cpp compares them).
// Neither allocates or throws.
#pragma once

#include <array>
#include <memory>

#include "runtime/kernels/reduced_equations.hpp"

namespace gmp::rt {

/// What the free equations read beyond the step's layout.
struct FreeLayout {
  StepLayout step;
  std::array<bool, kMaxAxes> free{};  ///< which coordinates are free
  /// In the loads' row: their stiffness K_k (with step.load_K), then their generalized forces on θ
  /// τ_kl (s n_l) and τδ_kl (s n_l nδ).
  int o_loadK = 0, o_tau = 0, o_taud = 0;
};

/// The rows at an iterate θ (the step's, the loads' whole, the rigid inertia's m0 dm0 m1 m2) and
/// their slopes along each coordinate (zero along an invariant one for the reduced matrices), and
/// each coordinate's generalized force.
struct FreeTerms {
  StepTerms step;
  const double* inertia = nullptr;  ///< m0 (s²), dm0 (s³), m1 (s² nδ), m2 (s pairs nδ)
  std::array<const double*, kMaxAxes> d_step{}, d_inertia{}, d_loads{}, d_k34{};
  /// Q_k: the coordinate's force elements and the host's force (0 for an imposed one), and
  /// kq_k = −∂Q_k/∂θ_k, cq_k = −∂Q_k/∂θ̇_k.
  std::array<double, kMaxAxes> Q{}, kq{}, cq{};
};

class FreeKernel {
 public:
  virtual ~FreeKernel() = default;
  /// "fixed-size" or "general".
  virtual const char* name() const = 0;
  /// The residual r[s + nδ] (the θ equations, then δ) at (θ̇, θ̈ in at.step; δ, δ̇, δ̈), the size
  /// of each θ equation's terms scale[s], and with jacobian the iteration matrix
  /// bp ∂r/∂η̈ + gp ∂r/∂η̇ + kf ∂r/∂δ (∂r/∂θ at fixed rates left out). An imposed coordinate's row
  /// is the identity with r = 0, or with all_rows (no jacobian) its θ equation without force: the
  /// drive's torque. G1prev: G1_i at t_n.
  virtual void equations(const FreeTerms& at, const std::array<Mat, kMaxAxes>& G1prev, double inv_h,
                         const Vec& d, const Vec& v, const Vec& acc, bool jacobian, double bp,
                         double gp, double kf, bool all_rows, double* r, double* scale) = 0;
  /// x[s + nδ] = −J⁻¹ r with the last iteration matrix.
  virtual void solve(const double* r, double* x) = 0;
};

/// The fixed-size kernel for nδ ≤ 8 and 1 or 2 coordinates when fixed_size, else the general one.
std::unique_ptr<FreeKernel> make_free_kernel(const FreeLayout& layout, bool fixed_size);

}  // namespace gmp::rt
