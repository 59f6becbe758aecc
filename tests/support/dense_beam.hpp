// Independent dense computations on the beam model for the tests (Eigen's dense solvers only):
// constrained eigenfrequencies with the slider clamped, and the static tip deflection.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "common/beam_model.hpp"

namespace gmp::test {

/// Orthonormal basis of the null space of the 2 × n slider rows at θ (by SVD).
inline Eigen::MatrixXd slider_null_space(const HermiteBeam& beam, double theta) {
  const Eigen::MatrixXd B = Eigen::MatrixXd(beam.slider_constraint(theta));
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(B.cols() - 2);
}

/// Eigenfrequencies [Hz] and mode shapes (columns, in full DOFs) with the slider clamped at θ.
struct DenseModes {
  Eigen::VectorXd hz;
  Eigen::MatrixXd shapes;
};
inline DenseModes clamped_modes(const HermiteBeam& beam, double theta) {
  const Eigen::MatrixXd Z = slider_null_space(beam, theta);
  const Eigen::MatrixXd M = Eigen::MatrixXd(beam.mass()), K = Eigen::MatrixXd(beam.stiffness());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Z.transpose() * K * Z,
                                                               Z.transpose() * M * Z);
  DenseModes m;
  m.hz = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2.0 * M_PI);
  m.shapes = Z * es.eigenvectors();
  return m;
}

/// Tip deflection under a unit tip force with the slider clamped at θ ([[K, Bᵀ], [B, 0]] solve).
inline double static_tip_deflection(const HermiteBeam& beam, double theta) {
  const int n = beam.n_dof();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 2, n + 2);
  const Eigen::MatrixXd B = Eigen::MatrixXd(beam.slider_constraint(theta));
  A.topLeftCorner(n, n) = Eigen::MatrixXd(beam.stiffness());
  A.topRightCorner(n, 2) = B.transpose();
  A.bottomLeftCorner(2, n) = B;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 2);
  rhs.head(n) = beam.tip_load();
  return A.fullPivLu().solve(rhs)(beam.tip_w_dof());
}

/// Clamped–free Euler–Bernoulli beam of length ℓ: f_k = (β_k ℓ)² / (2π ℓ²) √(EI / ρA).
inline double clamped_free_hz(const BeamProperties& p, double ell, int k) {
  static const double beta_l[] = {1.875104068711961, 4.694091132974175, 7.854757438237613,
                                  10.99554073487547};
  return beta_l[k] * beta_l[k] / (2.0 * M_PI * ell * ell) *
         std::sqrt(p.youngs_modulus * p.inertia / (p.density * p.area));
}

/// The slider beam of slider_beam.md with `elements` elements.
inline BeamProperties case_beam(int elements = 30) {
  BeamProperties p;
  p.length = 0.53;
  p.elements = elements;
  p.area = 4.53e-4;
  p.inertia = 1.427e-8;
  p.density = 7800.0;
  p.youngs_modulus = 210e9;
  return p;
}

}  // namespace gmp::test
