#include "common/null_space.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "common/error.hpp"

namespace gmp {

NullSpaceBasis null_space_basis(const Eigen::SparseMatrix<double>& B,
                                const Eigen::VectorXd& mass_diagonal) {
  const int m = static_cast<int>(B.rows()), n = static_cast<int>(B.cols());
  GMP_VERIFY(mass_diagonal.size() == n,
             "mass diagonal of size " << mass_diagonal.size() << " for " << n << " DOFs");
  // 1. The touched columns and the dense block of B on them.
  std::vector<int> touched;
  for (int k = 0; k < B.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(B, k); it; ++it)
      if (it.value() != 0.0) touched.push_back(static_cast<int>(it.col()));
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  const int nt = static_cast<int>(touched.size());
  std::map<int, int> local;
  for (int j = 0; j < nt; ++j) local[touched[j]] = j;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, nt);
  for (int k = 0; k < B.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(B, k); it; ++it)
      A(it.row(), local[it.col()]) += it.value();
  // 2. Gaussian elimination with full pivoting on the scaled block; massless columns first.
  const double scale = A.cwiseAbs().maxCoeff();
  Eigen::VectorXd weight(nt);
  for (int j = 0; j < nt; ++j) weight(j) = mass_diagonal(touched[j]) == 0.0 ? 1e3 : 1.0;
  Eigen::MatrixXd W = A;
  std::vector<int> pivot_col;
  std::vector<bool> used_row(m, false), used_col(nt, false);
  NullSpaceBasis out;
  for (int step = 0; step < m; ++step) {
    double best = 0.0;
    int br = -1, bc = -1;
    for (int i = 0; i < m; ++i) {
      if (used_row[i]) continue;
      for (int j = 0; j < nt; ++j)
        if (!used_col[j] && std::abs(W(i, j)) * weight(j) > best)
          best = std::abs(W(i, j)) * weight(j), br = i, bc = j;
    }
    if (br < 0 || std::abs(W(br, bc)) <= 1e-12 * scale) break;  // the remaining rows are dependent
    used_row[br] = used_col[bc] = true;
    pivot_col.push_back(bc);
    for (int i = 0; i < m; ++i)
      if (i != br && W(i, bc) != 0.0) W.row(i) -= (W(i, bc) / W(br, bc)) * W.row(br);
  }
  out.rank = static_cast<int>(pivot_col.size());
  // 3. E = −B_p⁻¹ B_f on the independent rows (solved on the original block, not the eliminated one).
  std::vector<int> rows, free_local;
  for (int i = 0; i < m; ++i)
    if (used_row[i]) rows.push_back(i);
  out.rows = rows;
  for (int j = 0; j < nt; ++j)
    if (!used_col[j]) free_local.push_back(j);
  Eigen::MatrixXd Bp(out.rank, out.rank), Bf(out.rank, free_local.size());
  for (int i = 0; i < out.rank; ++i) {
    for (int j = 0; j < out.rank; ++j) Bp(i, j) = A(rows[i], pivot_col[j]);
    for (size_t j = 0; j < free_local.size(); ++j) Bf(i, j) = A(rows[i], free_local[j]);
  }
  // Bp is square and nonsingular by the pivot choice: partial pivoting suffices.
  const Eigen::MatrixXd E = free_local.empty() || out.rank == 0
                                ? Eigen::MatrixXd(out.rank, free_local.size())
                                : Eigen::MatrixXd(-Bp.partialPivLu().solve(Bf));
  // 4. Z: one column per DOF that is not a pivot.
  std::vector<int> column(n, -1);
  std::vector<bool> is_pivot(n, false);
  for (int j : pivot_col) is_pivot[touched[j]] = true, out.pivots.push_back(touched[j]);
  int nc = 0;
  for (int d = 0; d < n; ++d)
    if (!is_pivot[d]) column[d] = nc++;
  std::vector<Eigen::Triplet<double>> t;
  for (int d = 0; d < n; ++d)
    if (!is_pivot[d]) t.emplace_back(d, column[d], 1.0);
  for (int i = 0; i < out.rank; ++i)
    for (size_t j = 0; j < free_local.size(); ++j)
      if (E(i, j) != 0.0)
        t.emplace_back(touched[pivot_col[i]], column[touched[free_local[j]]], E(i, j));
  out.Z.resize(n, nc);
  out.Z.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace gmp
