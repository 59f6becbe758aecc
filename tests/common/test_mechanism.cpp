// The mechanism model (common/mechanism/): its analytic derivatives against finite differences of
// its own functions, and its parts against closed forms.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"

namespace gmp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string input(const std::string& name) { return std::string(GMP_SOURCE_DIR) + "/inputs/" + name; }

/// A perturbed state near the initial one: every DOF moved by up to `size`.
VectorXd perturbed(const Mechanism& m, double size, unsigned seed) {
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-size, size);
  for (int i = 0; i < q0.size(); ++i) q0(i) += u(gen);
  return q0;
}

/// Central differences of a vector function, column by column.
template <class F>
MatrixXd fd_jacobian(F f, const VectorXd& x, int rows, double h = 1e-6) {
  MatrixXd J(rows, x.size());
  for (int j = 0; j < x.size(); ++j) {
    VectorXd xp = x, xm = x, fp, fm;
    xp(j) += h, xm(j) -= h;
    f(xp, fp), f(xm, fm);
    J.col(j) = (fp - fm) / (2 * h);
  }
  return J;
}

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

/// Every derivative the solver uses, at a perturbed state, against central differences.
void check_derivatives(const std::string& file, double t) {
  SCOPED_TRACE(file);
  const Mechanism m(read_mechanism(input(file)));
  const int n = m.n_dof(), c = m.n_constraints();
  const VectorXd q = perturbed(m, 1e-3, 7), v = perturbed(m, 1.0, 8) - perturbed(m, 0.0, 8);
  // Stiffness.
  Model::Sparse K;
  m.stiffness(q, K);
  const MatrixXd Kfd = fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.internal_force(x, f); }, q, n);
  EXPECT_LT(rel_error(MatrixXd(K), Kfd), 1e-6) << "stiffness";
  // Constraint Jacobian.
  Model::Sparse B;
  m.constraint_jacobian(t, q, B);
  const MatrixXd Bfd = fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.constraints(t, x, f); }, q, c);
  EXPECT_LT(rel_error(MatrixXd(B), Bfd), 1e-7) << "constraint Jacobian";
  // Constraint Hessian: ∂(Bᵀλ)/∂q.
  const VectorXd lambda = VectorXd::LinSpaced(c, 0.3, 1.7);
  Model::Sparse S(n, n);
  m.add_constraint_hessian(t, q, lambda, S);
  const MatrixXd Hfd = fd_jacobian(
      [&](const VectorXd& x, VectorXd& f) {
        Model::Sparse Bx;
        m.constraint_jacobian(t, x, Bx);
        f = Bx.transpose() * lambda;
      },
      q, n);
  EXPECT_LT(rel_error(MatrixXd(S), Hfd), 1e-6) << "constraint Hessian";
  // Acceleration terms: d²Φ/dt² − B q̈ = vᵀ Φ,qq v + Φ,tt along q + v τ, t + τ, at q̈ = 0.
  VectorXd cterm, phi_t;
  m.constraint_acceleration_terms(t, q, v, cterm);
  m.constraint_rate(t, q, phi_t);
  const double h = 1e-4;
  VectorXd pp, p0, pm;
  m.constraints(t + h, q + h * v, pp);
  m.constraints(t, q, p0);
  m.constraints(t - h, q - h * v, pm);
  EXPECT_LT(rel_error(cterm, (pp - 2 * p0 + pm) / (h * h)), 1e-5) << "acceleration terms";
  VectorXd pt1, pt0;
  m.constraints(t + 1e-6, q, pt1);
  m.constraints(t - 1e-6, q, pt0);
  EXPECT_LT(rel_error(phi_t, (pt1 - pt0) / 2e-6), 1e-7) << "constraint rate";
  // Applied forces.
  Model::Sparse Kq, Cv;
  m.applied_force_tangent(t, q, v, Kq, Cv);
  const MatrixXd Kqfd = fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.applied_force(t, x, v, f); }, q, n);
  const MatrixXd Cvfd = fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.applied_force(t, q, x, f); }, v, n);
  EXPECT_LT(rel_error(MatrixXd(Kq), -Kqfd), 1e-7) << "applied force, -dQ/dq";
  EXPECT_LT(rel_error(MatrixXd(Cv), -Cvfd), 1e-7) << "applied force, -dQ/dv";
}

TEST(Mechanism, AnalyticDerivativesMatchFiniteDifferences) {
  for (const char* f : {"slider_crank.toml"}) check_derivatives(f, 0.03);
}

}  // namespace
}  // namespace gmp
