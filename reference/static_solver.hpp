// Static equilibrium of a model: f(q) − Q(t, q, 0) + Φ,qᵀ λ = 0, Φ(q, t) = 0, by Newton with the
// analytic tangent and the load scaled up in increments (the loads and the inertia-free residual
// of the Model interface; the mass is not used).
#pragma once

#include "common/model.hpp"

namespace gmp {

struct StaticResult {
  Eigen::VectorXd q, lambda;
  int iterations = 0;  ///< Newton iterations in all increments
};

/// Solves at time t from q0 (e.g. the initial state), applying the applied forces in `increments`
/// equal steps, to |residual| < tol + 1e-15 F (F the size of the terms it sums, as in the DAE
/// solver, or stagnation within 100 times that) and |Φ| < tol.
/// @throws gmp::Error if an increment does not converge.
StaticResult solve_static(const Model& model, double t, const Eigen::VectorXd& q0,
                          int increments = 10, double tol = 1e-10);

}  // namespace gmp
