#include "reference/dae_solver.hpp"

#include <algorithm>
#include <limits>

#include <cmath>
#include <vector>

#include "common/error.hpp"

namespace gmp {

GeneralizedAlphaDae::GeneralizedAlphaDae(const Model& model, const GeneralizedAlpha& coeffs,
                                         double h, const NewtonOptions& options)
    : model_(model), c_(coeffs), h_(h), opt_(options) {
  GMP_VERIFY(h > 0 && std::isfinite(h), "the time step must be positive, got " << h);
  st_ = AlphaStep::of(c_, h);
  for (const RigidCoordinate& c : model.rigid_coordinates())
    if (c.dof >= 0 && c.drive_row >= 0) imposed_.push_back({c.dof, c.drive_row});
}

void GeneralizedAlphaDae::assemble_saddle(const Eigen::SparseMatrix<double>& top_left,
                                          double scale) {
  // A = [[top_left * scale, Bᵀ], [B, 0]]
  const int n = model_.n_dof(), m = model_.n_constraints();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(top_left.nonZeros() + 2 * B_.nonZeros() + m);
  for (int k = 0; k < top_left.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(top_left, k); it; ++it)
      t.emplace_back(it.row(), it.col(), scale * it.value());
  for (int k = 0; k < B_.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(B_, k); it; ++it) {
      t.emplace_back(n + it.row(), it.col(), it.value());
      t.emplace_back(it.col(), n + it.row(), it.value());
    }
  A_.resize(n + m, n + m);
  A_.setFromTriplets(t.begin(), t.end());
  A_.makeCompressed();
  // The ordering depends on the pattern only: analyse again only when the pattern changes (for a
  // mechanism, when a sliding joint moves into another element).
  const bool same_pattern =
      A_.nonZeros() == static_cast<Eigen::Index>(pattern_inner_.size()) &&
      std::equal(A_.outerIndexPtr(), A_.outerIndexPtr() + A_.outerSize() + 1,
                 pattern_outer_.begin(), pattern_outer_.end()) &&
      std::equal(A_.innerIndexPtr(), A_.innerIndexPtr() + A_.nonZeros(), pattern_inner_.begin());
  if (!same_pattern) {
    lu_.analyzePattern(A_);
    pattern_outer_.assign(A_.outerIndexPtr(), A_.outerIndexPtr() + A_.outerSize() + 1);
    pattern_inner_.assign(A_.innerIndexPtr(), A_.innerIndexPtr() + A_.nonZeros());
  }
  lu_.factorize(A_);
  GMP_VERIFY(lu_.info() == Eigen::Success,
             "the iteration matrix is singular (are the constraints independent?): "
                 << lu_.lastErrorMessage());
}

DaeState GeneralizedAlphaDae::initialize(double t0, const Eigen::VectorXd& q0,
                                         const Eigen::VectorXd& v0) {
  const int n = model_.n_dof(), m = model_.n_constraints();
  GMP_VERIFY(q0.size() == n && v0.size() == n, "initial state has the wrong size");
  DaeState s;
  s.t = t0;
  s.q = q0;
  s.v = v0;
  // [[M, Bᵀ], [B, 0]] [q̈; λ] = [−r(q, q̇, 0); −c]
  Eigen::SparseMatrix<double> M;
  model_.mass(t0, q0, M);
  model_.constraint_jacobian(t0, q0, B_);
  assemble_saddle(M, 1.0);
  Eigen::VectorXd r, c;
  model_.residual(t0, q0, v0, Eigen::VectorXd::Zero(n), r);
  model_.constraint_acceleration_terms(t0, q0, v0, c);
  Eigen::VectorXd rhs(n + m);
  rhs << -r, -c;
  const Eigen::VectorXd x = lu_.solve(rhs);
  s.qdd = x.head(n);
  s.lambda = x.tail(m);
  s.a = s.qdd;
  return s;
}

int GeneralizedAlphaDae::step(DaeState& s) {
  const int n = model_.n_dof(), m = model_.n_constraints();
  const double h = h_, t1 = s.t + h;
  // Predictor: q̈_{n+1} = 0, a and q, q̇ from the recurrences.
  Eigen::VectorXd q, v, qdd = Eigen::VectorXd::Zero(n);
  st_.predict(s.q, s.v, s.qdd, s.a, q, v);
  Eigen::VectorXd lambda = s.lambda;
  // Imposed rigid coordinates start Newton at their imposed value: their drive rows, θ − θ_ref(t),
  // are linear with a unit coefficient, so this is the Newton update of those rows alone. With θ
  // right, a mechanism's other constraints are close to linear and Newton needs one solve less.
  if (!imposed_.empty()) {
    model_.constraints(t1, q, phi_);
    for (const auto& [dof, row] : imposed_) {
      const double d = -phi_(row);
      st_.correct(d, q(dof), v(dof), qdd(dof));
    }
  }

  rhs_.resize(n + m);
  double previous_res = std::numeric_limits<double>::infinity(), before_previous_res = previous_res;
  for (int it = 0;; ++it) {
    model_.residual(t1, q, v, qdd, r_);
    model_.constraints(t1, q, phi_);
    model_.constraint_jacobian(t1, q, B_);
    force_ = B_.transpose() * lambda;
    r_ += force_;
    const double F = model_.force_scale(t1, q, v, qdd) + force_.lpNorm<Eigen::Infinity>();
    const double tol = opt_.tol_residual + opt_.rel_residual * F;
    const double res = r_.lpNorm<Eigen::Infinity>(), con = phi_.lpNorm<Eigen::Infinity>();
    GMP_VERIFY(std::isfinite(res) && std::isfinite(con),
               "Newton diverged at t = " << t1 << " (non-finite residual)");
    // Stagnation at round-off: close to the tolerance, and no longer falling.
    const bool stagnated = it >= 2 && res < 100 * tol && res >= 0.5 * before_previous_res;
    if ((res < tol || stagnated) && con < opt_.tol_constraint) {
      if (res >= tol) ++stagnated_;
      last_residual_ = res;
      last_constraint_ = con;
      last_tolerance_ = tol;
      st_.advance(qdd, s.qdd, s.a);
      s.t = t1;
      s.q = std::move(q);
      s.v = std::move(v);
      s.qdd = std::move(qdd);
      s.lambda = std::move(lambda);
      return it;
    }
    GMP_VERIFY(it < opt_.max_iterations,
               "Newton did not converge at t = " << t1 << " s within " << opt_.max_iterations
                                                 << " iterations: |residual| = " << res
                                                 << " (tolerance " << tol
                                                 << "), |constraints| = " << con);
    before_previous_res = previous_res;
    previous_res = res;
    model_.iteration_matrix(t1, q, v, qdd, st_.beta_p, st_.gamma_p, S_);
    model_.add_constraint_hessian(t1, q, lambda, S_);
    assemble_saddle(S_, 1.0 / st_.beta_p);
    rhs_ << -r_ / st_.beta_p, -phi_;
    dx_ = lu_.solve(rhs_);
    st_.correct(dx_.head(n), q, v, qdd);
    lambda += st_.beta_p * dx_.tail(m);
  }
}

}  // namespace gmp
