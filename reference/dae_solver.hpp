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
// is rebuilt and refactorized at every iteration (full Newton), so nonlinear models converge
// quadratically and a linear model converges in one iteration.
//
// Conditioning: the raw iteration matrix [[β'M + γ'C + K, Bᵀ], [B, 0]] has a condition number
// growing like h⁻⁴. As usual (Bottasso, Bauchau & Cardona 2007) the dynamic rows are scaled by
// 1/β' and the multipliers by β', which gives [[M + (γ'/β')C + K/β', Bᵀ], [B, 0]], whose
// condition number does not depend on h.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "common/generalized_alpha.hpp"

namespace gmp {

/// A second-order DAE as the solver sees it. Implementations own their matrices.
class DaeModel {
 public:
  using Vector = Eigen::VectorXd;
  using Sparse = Eigen::SparseMatrix<double>;
  virtual ~DaeModel() = default;

  virtual int n_dof() const = 0;
  virtual int n_constraints() const = 0;
  /// r = M q̈ + h + V,q − g, without the constraint forces.
  virtual void residual(double t, const Vector& q, const Vector& v, const Vector& a,
                        Vector& r) const = 0;
  /// S = ∂r/∂q + γ' ∂r/∂q̇ + β' ∂r/∂q̈ (n × n), without the constraint forces.
  virtual void iteration_matrix(double t, const Vector& q, const Vector& v, const Vector& a,
                                double beta_p, double gamma_p, Sparse& S) const = 0;
  /// ∂r/∂q̈ = M(q), for consistent initial accelerations.
  virtual void mass(double t, const Vector& q, Sparse& M) const = 0;
  virtual void constraints(double t, const Vector& q, Vector& phi) const = 0;
  /// Φ,q (m × n).
  virtual void constraint_jacobian(double t, const Vector& q, Sparse& B) const = 0;
  /// Adds ∂(Φ,qᵀλ)/∂q to S, for constraints nonlinear in q. The default adds nothing (Φ linear in q).
  virtual void add_constraint_hessian(double /*t*/, const Vector& /*q*/, const Vector& /*lambda*/,
                                      Sparse& /*S*/) const {}
  /// The size of the terms of r before they cancel, ‖ |M||q̈| + |∂V/∂q| + |g| ‖∞ or a bound of it
  /// (N), which sets the round-off floor of the residual. The default, 0, leaves only the absolute
  /// tolerance and the constraint forces.
  virtual double force_scale(double /*t*/, const Vector& /*q*/, const Vector& /*v*/, const Vector& /*a*/) const {
    return 0.0;
  }
  /// The part of d²Φ/dt² that does not multiply q̈: d²Φ/dt² = Φ,q q̈ + c(q, q̇, t).
  virtual void constraint_acceleration_terms(double t, const Vector& q, const Vector& v,
                                             Vector& c) const = 0;
};

/// The state of the integrator at t_n: q, q̇, q̈, the acceleration-like variable a, and λ.
struct DaeState {
  double t = 0.0;
  Eigen::VectorXd q, v, qdd, a, lambda;
};

struct NewtonOptions {
  double tol_residual = 1e-8;     ///< absolute part of the tolerance on ‖r + Φ,qᵀλ‖∞ (N, N·m)
  double rel_residual = 1e-13;    ///< relative part, times F (about 450 ε: sums of many terms)
  double tol_constraint = 1e-10;  ///< on ‖Φ‖∞ (m, rad)
  int max_iterations = 25;
};

class GeneralizedAlphaDae {
 public:
  /// @pre h > 0. Does not take ownership of the model, which must outlive the solver.
  GeneralizedAlphaDae(const DaeModel& model, const GeneralizedAlpha& coeffs, double h,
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
  const DaeModel& model_;
  GeneralizedAlpha c_;
  double h_, beta_p_, gamma_p_;
  NewtonOptions opt_;
  double last_residual_ = 0.0, last_constraint_ = 0.0, last_tolerance_ = 0.0;
  long stagnated_ = 0;
  // Work space, reused from step to step.
  Eigen::VectorXd r_, phi_, rhs_, dx_, force_;
  Eigen::SparseMatrix<double> S_, B_, A_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;

  void assemble_saddle(const Eigen::SparseMatrix<double>& top_left, double scale);
};

}  // namespace gmp
