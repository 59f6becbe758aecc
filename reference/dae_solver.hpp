// Generalized-α for second-order index-3 DAEs (Arnold & Brüls 2007), the full-order reference.
//
//   r(q, q̇, q̈, t) + Φ,q(q, t)ᵀ λ = 0,   Φ(q, t) = 0,   r = M(q) q̈ + h(q, q̇) + V,q − g(t)
//
// Each step solves the equations at t_{n+1} by Newton iterations on (q_{n+1}, λ_{n+1}), with the
// generalized-α recurrences (common/generalized_alpha.hpp) linking q̇ and q̈ to q, until
// ‖r + Φ,qᵀλ‖∞ < tol_residual + rel_residual F and ‖Φ‖∞ < tol_constraint (paper Eqs. 25–26).
// F (the model's force_scale plus ‖Φ,qᵀλ‖∞) is the size of the terms the residual sums before they
// cancel, e.g. ‖ |M||q̈| + |K||q| + |g| ‖∞: the residual's round-off floor is a few ε F, and F
// grows with the mesh (stiffness ∝ 1/le³), so an absolute tolerance alone is out of reach for
// fine meshes (the floor is 1.4e-8 N at 60 002 DOFs). Newton also accepts a step that has
// stagnated at round-off: the constraints hold, the residual is within 100 times the tolerance
// and did not fall by half in the last two iterations. The iteration matrix
// is rebuilt and refactorized at every iteration (full Newton; the sparse LU's ordering is reused
// while the pattern stays), so nonlinear models converge quadratically and a linear model
// converges in one iteration. The model is any gmp::Model (common/model.hpp); Newton starts with
// its imposed rigid coordinates at their imposed values (their drive rows are linear).
//
// Conditioning: the raw iteration matrix [[β'M + γ'C + K, Bᵀ], [B, 0]] has a condition number
// growing like h⁻⁴. As usual (Bottasso, Bauchau & Cardona 2007) the dynamic rows are scaled by
// 1/β' and the multipliers by β', which gives [[M + (γ'/β')C + K/β', Bᵀ], [B, 0]], whose
// condition number does not depend on h.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <vector>

#include "common/generalized_alpha.hpp"
#include "common/model.hpp"

namespace gmp {

/// The state of the integrator at t_n: q, q̇, q̈, the acceleration-like variable a, and λ.
struct DaeState {
  double t = 0.0;
  Eigen::VectorXd q, v, qdd, a, lambda;
};

struct NewtonOptions {
  double tol_residual = 1e-8;  ///< absolute part of the tolerance on ‖r + Φ,qᵀλ‖∞ (N, N·m)
  double rel_residual = 1e-13;    ///< relative part, times F (about 450 ε: sums of many terms)
  double tol_constraint = 1e-10;  ///< on ‖Φ‖∞ (m, rad)
  int max_iterations = 25;
};

class GeneralizedAlphaDae {
 public:
  /// @pre h > 0. Does not take ownership of the model, which must outlive the solver.
  GeneralizedAlphaDae(const Model& model, const GeneralizedAlpha& coeffs, double h,
                      const NewtonOptions& options = {});

  /// The state at t0 from q0, q̇0: q̈0 and λ0 from the acceleration-level constraints, a0 = q̈0.
  /// q0 and q̇0 must satisfy the position and velocity constraints.
  DaeState initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);

  /// Advances s from t_n to t_n + h. Returns the number of Newton iterations (linear solves).
  /// @throws gmp::Error if Newton does not converge within max_iterations; s is then unchanged.
  int step(DaeState& s);

  /// Norms at the converged end of the last step.
  double last_residual_norm() const { return last_residual_; }
  /// The residual tolerance of the last step (tol_residual + rel_residual F).
  double last_tolerance() const { return last_tolerance_; }
  /// Steps so far that ended by stagnation at round-off rather than below the tolerance.
  long stagnated_steps() const { return stagnated_; }
  double last_constraint_norm() const { return last_constraint_; }
  double step_size() const { return h_; }

 private:
  const Model& model_;
  GeneralizedAlpha c_;
  double h_;
  AlphaStep st_;  ///< the recurrences for h, the same component the reduced model steps with
  NewtonOptions opt_;
  double last_residual_ = 0.0, last_constraint_ = 0.0, last_tolerance_ = 0.0;
  long stagnated_ = 0;
  // Work space, reused from step to step.
  Eigen::VectorXd r_, phi_, rhs_, dx_, force_;
  Eigen::SparseMatrix<double> S_, B_, A_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  std::vector<int> pattern_outer_, pattern_inner_;  ///< the pattern lu_ was analysed for
  std::vector<std::pair<int, int>> imposed_;  ///< (DOF, drive row) of the imposed coordinates in q

  void assemble_saddle(const Eigen::SparseMatrix<double>& top_left, double scale);
};

}  // namespace gmp
