// A sparse basis of the null space of a constraint Jacobian: q = Z y satisfies B q = 0 for all y.
// GMP's flexible modes live there (paper Eqs. 13–15, θ held by its drive row).
//
// B is eliminated by its touched columns only: the m rows touch few DOFs (joints are local), so
// B restricted to them is a small dense block, factorized with full pivoting to pick m pivot DOFs.
// Those are expressed through the others, q_p = E q_f with E = −B_p⁻¹ B_f; every other DOF is its
// own column of Z. Massless DOFs (rigid coordinates, a massless crank) are preferred as pivots, so
// that Zᵀ M Z stays positive definite. Z has n − rank(B) columns and at most 1 + m nonzeros per
// row.
#pragma once

#include <vector>

#include <Eigen/SparseCore>

namespace gmp {

struct NullSpaceBasis {
  Eigen::SparseMatrix<double> Z;  ///< n × (n − rank B)
  std::vector<int> pivots;        ///< the eliminated DOFs
  std::vector<int> rows;          ///< the independent rows of B (the pivot rows), increasing
  int rank = 0;                   ///< rank of B (rows beyond it are dependent and dropped)
};

/// @param B the constraint Jacobian (m × n); @param mass_diagonal M's diagonal (zero: massless DOF).
NullSpaceBasis null_space_basis(const Eigen::SparseMatrix<double>& B,
                                const Eigen::VectorXd& mass_diagonal);

}  // namespace gmp
