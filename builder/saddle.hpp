// Saddle-point solves of a mechanism's mode set (mechanism_point.hpp, veering.hpp): the bordered systems of the analytic mode sensitivities and
// the least-squares constraint multipliers.
#pragma once

#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace gmp {

/// Solves the bordered system
///   [A   Bᵀ  −W] [x]   [r1]
///   [B   0    0] [m] = [r2]
///   [−Wᵀ 0    0] [l]   [0 ]
/// for x (n), with A (n × n) sparse, B (m × n) of full row rank, W (n × k) dense columns (k may be
/// 0). Rows are scaled by `scale` (a typical size of A) for conditioning.
/// @throws gmp::Error naming the point (`where`, e.g. "theta = 0.3") and `what` if the system is singular.
Eigen::VectorXd bordered_solve(const Eigen::SparseMatrix<double>& A,
                               const Eigen::SparseMatrix<double>& B, const Eigen::MatrixXd& W,
                               const Eigen::VectorXd& r1, const Eigen::VectorXd& r2, double scale,
                               const std::string& where, const char* what);
/// The same for several right-hand sides (the columns of r1 and r2), one factorization.
Eigen::MatrixXd bordered_solve_many(const Eigen::SparseMatrix<double>& A,
                                    const Eigen::SparseMatrix<double>& B, const Eigen::MatrixXd& W,
                                    const Eigen::MatrixXd& r1, const Eigen::MatrixXd& r2,
                                    double scale, const std::string& where, const char* what);

/// μ with Bᵀμ = r in the least-squares sense (r lies in the range of Bᵀ up to round-off).
Eigen::VectorXd multipliers(const Eigen::SparseMatrix<double>& B, const Eigen::VectorXd& r);

}  // namespace gmp
