// The rigid configuration of a model, GMP's ρ(θ) (paper Eqs. 7–9): every body undeformed, every
// joint closed, the rigid coordinates at θ. Solved by Newton on the model's pose variables z
// (Model::rigid_map) from a start (the initial pose, or the neighbouring grid point), with its
// first three derivatives along one coordinate, ρ,θ (the rigid-body mode Ψqθ), ρ,θθ and ρ,θθθ, from
// the differentiated constraints: Φ,q ρ,θ = 0 and Φ,q ρ,θθ + ρ,θᵀ Φ,qq ρ,θ = 0, and once more for
// the third (needed by the θ-sensitivity of the static deflection under a unit θ̇², whose load is
// −M ρ,θθ). "Along one coordinate" is along any direction d in the rigid coordinates (θ + ε d);
// with several coordinates the mixed derivatives come from the directional ones by polarization
// (rigid_derivatives): ρ,ij = ¼ (ρ_dd(e_i + e_j) − ρ_dd(e_i − e_j)), and for the third
// ρ,ijk = (D(a+b+c) − D(a+b−c) − D(a−b+c) + D(a−b−c)) / 24 with a, b, c = e_i, e_j, e_k (D odd in
// its direction), both exact identities of symmetric multilinear forms.
//
// In the pose variables, with C(z) = Φ(ρ(z)) and z' = dz/dθ: C_z z''' = −3 C_zz(z', z'') −
// C_zzz(z', z', z'), and ρ''' = ρ_z z''' + 3 ρ_zz(z', z'') + ρ_zzz(z', z', z'). The bilinear terms
// come exactly from the model's quadratic forms by polarization; the two cubic terms are the
// derivative of those quadratic forms along z' at fixed θ, taken by a five-point central
// difference in the pose variables (step 1e-3 of θ: truncation ~1e-14, round-off ~1e-13 relative;
// the test checks it against the slider-crank's closed form). Nothing here differentiates along
// the θ grid.
#pragma once

#include <Eigen/Dense>

#include "common/model.hpp"

namespace gmp {

struct RigidConfiguration {
  Eigen::VectorXd z;         ///< the pose variables
  Eigen::VectorXd z_theta;   ///< ∂z/∂θ_k (along the direction d: d/dε z(θ + ε d))
  Eigen::VectorXd q;         ///< ρ(θ)
  Eigen::VectorXd q_theta;   ///< ∂ρ/∂θ_k
  Eigen::VectorXd q_theta2;  ///< ∂²ρ/∂θ_k²
  Eigen::VectorXd q_theta3;  ///< ∂³ρ/∂θ_k³
  int iterations = 0;
};

/// ρ at the rigid coordinates `theta` (one value per rigid coordinate), Newton from the poses
/// `z_start`, derivatives with respect to coordinate `k`. The drive rows are left out (θ is held
/// instead). Without `derivatives`, only z and q (a continuation step). @throws gmp::Error if the
/// model has no rigid parametrization, the loop does not close (no convergence in 50 iterations to
/// |Φ| < tol) or the joints do not fix the poses.
RigidConfiguration rigid_configuration(const Model& model, const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& z_start, int k = 0,
                                       double tol = 1e-13, bool derivatives = true);

/// The same along the direction `direction` in the rigid coordinates (one value per coordinate):
/// the derivatives are d/dε of ρ(θ + ε d) at ε = 0.
RigidConfiguration rigid_configuration(const Model& model, const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& z_start,
                                       const Eigen::VectorXd& direction, double tol = 1e-13,
                                       bool derivatives = true);

/// The index of the pair (i, j), in either order, among the s(s+1)/2 pairs i ≤ j in the order
/// (0,0) (0,1) … (0,s−1) (1,1) (1,2) …; the same for the s(s+1)(s+2)/6 triples i ≤ j ≤ k.
int pair_index(int i, int j, int s);
int triple_index(int i, int j, int k, int s);

/// ρ(θ) with its derivatives in each of the s rigid coordinates: first, second and (optionally)
/// third, the mixed ones by polarization (see the header). One coordinate: the columns are
/// rigid_configuration's q_theta, q_theta2, q_theta3, bit for bit.
struct RigidDerivatives {
  Eigen::VectorXd z, q;  ///< the poses and ρ(θ)
  Eigen::MatrixXd z1;    ///< nz × s: ∂z/∂θ_i
  Eigen::MatrixXd q1;    ///< n × s: ρ,i, the rigid-body modes
  Eigen::MatrixXd q2;    ///< n × s(s+1)/2: ρ,ij, column pair_index(i, j, s)
  Eigen::MatrixXd
      q3;  ///< n × s(s+1)(s+2)/6: ρ,ijk, column triple_index(i, j, k, s) (n × 0 without `third`)
  int iterations = 0;  ///< Newton's, closing the loop from z_start
};
RigidDerivatives rigid_derivatives(const Model& model, const Eigen::VectorXd& theta,
                                   const Eigen::VectorXd& z_start, bool third = true,
                                   double tol = 1e-13);

/// The static deflections under the inertial loads of the rigid motion at ρ(θ), with θ held (issue
/// 11's inertial static modes): K x = f in null(Φ,q), for f = −M ρ,θ (a unit θ̈) and f = −M ρ,θθ
/// (a unit θ̇²). Sparse: x = Z y with Zᵀ K Z y = Zᵀ f (null_space.hpp).
struct InertialStaticModes {
  Eigen::VectorXd acceleration;      ///< per unit θ̈ [m per rad/s² for lengths]
  Eigen::VectorXd velocity_squared;  ///< per unit θ̇²
};
InertialStaticModes inertial_static_modes(const Model& model, const RigidConfiguration& rho);

/// Φ,q at q with every rigid coordinate held: the model's Jacobian, plus a unit row for each free
/// coordinate in q (an imposed one is held by its drive row already). The flexible modes of GMP
/// live in its null space.
Eigen::SparseMatrix<double> held_constraint_jacobian(const Model& model, const Eigen::VectorXd& q);

}  // namespace gmp
