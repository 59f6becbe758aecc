// The rigid configuration of a model, GMP's ρ(θ) (paper Eqs. 7–9): every body undeformed, every
// joint closed, the rigid coordinates at θ. Solved by Newton on the model's pose variables z
// (Model::rigid_map) from a start (the initial pose, or the neighbouring grid point), with its
// first two derivatives along one coordinate, ρ,θ (the rigid-body mode Ψqθ) and ρ,θθ, from the
// differentiated constraints: Φ,q ρ,θ = 0 and Φ,q ρ,θθ + ρ,θᵀ Φ,qq ρ,θ = 0.
#pragma once

#include <Eigen/Dense>

#include "common/model.hpp"

namespace gmp {

struct RigidConfiguration {
  Eigen::VectorXd z;         ///< the pose variables
  Eigen::VectorXd q;         ///< ρ(θ)
  Eigen::VectorXd q_theta;   ///< ∂ρ/∂θ_k
  Eigen::VectorXd q_theta2;  ///< ∂²ρ/∂θ_k²
  int iterations = 0;
};

/// ρ at the rigid coordinates `theta` (one value per rigid coordinate), Newton from the poses
/// `z_start`, derivatives with respect to coordinate `k`. The drive rows are left out (θ is held
/// instead). @throws gmp::Error if the model has no rigid parametrization, the loop does not close
/// (no convergence in 50 iterations to |Φ| < tol) or the joints do not fix the poses.
RigidConfiguration rigid_configuration(const Model& model, const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& z_start, int k = 0, double tol = 1e-13);

/// The static deflections under the inertial loads of the rigid motion at ρ(θ), with θ held (issue
/// 11's inertial static modes): K x = f in null(Φ,q), for f = −M ρ,θ (a unit θ̈) and f = −M ρ,θθ
/// (a unit θ̇²). Sparse: x = Z y with Zᵀ K Z y = Zᵀ f (null_space.hpp).
struct InertialStaticModes {
  Eigen::VectorXd acceleration;      ///< per unit θ̈ [m per rad/s² for lengths]
  Eigen::VectorXd velocity_squared;  ///< per unit θ̇²
};
InertialStaticModes inertial_static_modes(const Model& model, const RigidConfiguration& rho);

}  // namespace gmp
