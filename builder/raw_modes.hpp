// What the eigensolver and the static solves of one θ point deliver (builder/point_solver.hpp),
// gathered as full-DOF vectors, for a mechanism's mode set (mechanism_point.hpp).
#pragma once

#include <Eigen/Dense>

namespace gmp {

struct RawModes {
  Eigen::VectorXd lambda;  ///< ω² of the constrained eigenpairs, ascending
  Eigen::MatrixXd phi;     ///< n × nev constrained eigenvectors
  Eigen::MatrixXd
      statics;  ///< n × n_static static responses K x = f in the constraints' null space
};

}  // namespace gmp
