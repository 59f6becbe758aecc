#include "builder/saddle.hpp"

#include <vector>

#include <Eigen/SparseLU>

#include "common/error.hpp"

namespace gmp {

using Sparse = Eigen::SparseMatrix<double>;

Eigen::VectorXd bordered_solve(const Sparse& A, const Sparse& B, const Eigen::MatrixXd& W,
                               const Eigen::VectorXd& r1, const Eigen::VectorXd& r2, double scale,
                               const std::string& where, const char* what) {
  return bordered_solve_many(A, B, W, Eigen::MatrixXd(r1), Eigen::MatrixXd(r2), scale, where, what)
      .col(0);
}

Eigen::MatrixXd bordered_solve_many(const Sparse& A, const Sparse& B, const Eigen::MatrixXd& W,
                                    const Eigen::MatrixXd& r1, const Eigen::MatrixXd& r2,
                                    double scale, const std::string& where, const char* what) {
  const int n = A.rows(), m = B.rows(), k = W.cols();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(A.nonZeros() + 2 * B.nonZeros() + 2 * n * k);
  for (int c = 0; c < A.outerSize(); ++c)
    for (Sparse::InnerIterator it(A, c); it; ++it)
      t.emplace_back(it.row(), it.col(), it.value() / scale);
  for (int c = 0; c < B.outerSize(); ++c)
    for (Sparse::InnerIterator it(B, c); it; ++it) {
      t.emplace_back(n + it.row(), it.col(), it.value());
      t.emplace_back(it.col(), n + it.row(), it.value());
    }
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < n; ++i)
      if (W(i, j) != 0.0) {
        t.emplace_back(i, n + m + j, -W(i, j) / scale);
        t.emplace_back(n + m + j, i, -W(i, j) / scale);
      }
  Sparse S(n + m + k, n + m + k);
  S.setFromTriplets(t.begin(), t.end());
  Eigen::SparseLU<Sparse, Eigen::COLAMDOrdering<int>> lu(S);
  GMP_VERIFY(lu.info() == Eigen::Success,
             where << ": the sensitivity system of the " << what << " is singular");
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + m + k, r1.cols());
  rhs.topRows(n) = r1 / scale;
  rhs.middleRows(n, m) = r2;
  return lu.solve(rhs).topRows(n);
}

Eigen::VectorXd multipliers(const Sparse& B, const Eigen::VectorXd& r) {
  const Eigen::MatrixXd Bd(B);
  return (Bd * Bd.transpose()).ldlt().solve(Bd * r);
}

}  // namespace gmp
