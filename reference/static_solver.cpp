#include "reference/static_solver.hpp"

#include <cmath>
#include <vector>

#include <Eigen/SparseLU>

#include "common/error.hpp"

namespace gmp {

StaticResult solve_static(const Model& model, double t, const Eigen::VectorXd& q0, int increments,
                          double tol) {
  const int n = model.n_dof(), m = model.n_constraints();
  StaticResult r;
  r.q = q0;
  r.lambda = Eigen::VectorXd::Zero(m);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd f, f_abs, Q, phi, rhs(n + m);
  Model::Sparse K, Kq, Cv, B;
  for (int inc = 1; inc <= increments; ++inc) {
    const double load = double(inc) / increments;
    double previous = INFINITY, before_previous = INFINITY;
    for (int it = 0;; ++it) {
      model.internal_force(r.q, f, &f_abs);
      model.applied_force(t, r.q, zero, Q);
      model.constraints(t, r.q, phi);
      model.constraint_jacobian(t, r.q, B);
      const Eigen::VectorXd reaction = B.transpose() * r.lambda, res = f - load * Q + reaction;
      // The size of the terms the residual sums (its round-off floor is a few ε times this).
      const double scale = 1.0 + f_abs.lpNorm<Eigen::Infinity>() + Q.lpNorm<Eigen::Infinity>() +
                           reaction.lpNorm<Eigen::Infinity>();
      const double rn = res.lpNorm<Eigen::Infinity>(), bound = tol + 1e-15 * scale;
      // Converged, or (as in the DAE solver) stagnated at round-off close to the bound. The
      // relative part, 1e-15 F (a few ε F), is 100 times tighter than the DAE solver's: a static
      // solution is the reference for multipliers (torques) to 1e-8.
      const bool stagnated = it >= 2 && rn < 100 * bound && rn >= 0.5 * before_previous;
      if ((rn < bound || stagnated) && phi.lpNorm<Eigen::Infinity>() < tol) break;
      before_previous = previous, previous = rn;
      GMP_VERIFY(it < 50, "static Newton did not converge in increment "
                              << inc << ": |residual| = " << res.lpNorm<Eigen::Infinity>());
      model.stiffness(r.q, K);
      model.applied_force_tangent(t, r.q, zero, Kq, Cv);
      Model::Sparse S = K + load * Kq;
      model.add_constraint_hessian(t, r.q, r.lambda, S);
      std::vector<Eigen::Triplet<double>> tr;
      for (int k = 0; k < S.outerSize(); ++k)
        for (Model::Sparse::InnerIterator i(S, k); i; ++i)
          tr.emplace_back(i.row(), i.col(), i.value());
      for (int k = 0; k < B.outerSize(); ++k)
        for (Model::Sparse::InnerIterator i(B, k); i; ++i) {
          tr.emplace_back(n + i.row(), i.col(), i.value());
          tr.emplace_back(i.col(), n + i.row(), i.value());
        }
      Model::Sparse A(n + m, n + m);
      A.setFromTriplets(tr.begin(), tr.end());
      Eigen::SparseLU<Model::Sparse> lu(A);
      GMP_VERIFY(lu.info() == Eigen::Success, "static tangent is singular (is the model held?)");
      rhs << -res, -phi;
      const Eigen::VectorXd dx = lu.solve(rhs);
      r.q += dx.head(n);
      r.lambda += dx.tail(m);
      ++r.iterations;
    }
  }
  return r;
}

}  // namespace gmp
