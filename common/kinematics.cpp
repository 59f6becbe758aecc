#include "common/kinematics.hpp"

#include <algorithm>
#include <vector>

#include <Eigen/SparseLU>

#include "common/error.hpp"
#include "common/null_space.hpp"

namespace gmp {

namespace {

/// The constraint rows that are not drives.
std::vector<int> joint_rows(const Model& m) {
  std::vector<bool> drive(m.n_constraints(), false);
  for (const RigidCoordinate& c : m.rigid_coordinates())
    if (c.drive_row >= 0) drive[c.drive_row] = true;
  std::vector<int> rows;
  for (int i = 0; i < m.n_constraints(); ++i)
    if (!drive[i]) rows.push_back(i);
  return rows;
}

}  // namespace

RigidConfiguration rigid_configuration(const Model& model, const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& z_start, int k, double tol,
                                       bool derivatives) {
  const int s = static_cast<int>(model.coordinate_poses().size());
  GMP_VERIFY(k >= 0 && k < s, "no rigid coordinate " << k);
  return rigid_configuration(model, theta, z_start, Eigen::VectorXd::Unit(s, k), tol, derivatives);
}

RigidConfiguration rigid_configuration(const Model& model, const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& z_start,
                                       const Eigen::VectorXd& direction, double tol,
                                       bool derivatives) {
  const int nz = model.n_pose();
  GMP_VERIFY(nz > 0, "the model has no rigid parametrization (Model::n_pose() = 0)");
  const std::vector<int> cz = model.coordinate_poses();
  GMP_VERIFY(theta.size() == static_cast<Eigen::Index>(cz.size()),
             "one value per rigid coordinate: " << cz.size() << " expected, got " << theta.size());
  GMP_VERIFY(direction.size() == theta.size(), "a direction in the rigid coordinates has "
                                                   << theta.size() << " components, got "
                                                   << direction.size());
  const std::vector<int> rows = joint_rows(model);
  std::vector<int> free;
  for (int i = 0; i < nz; ++i)
    if (std::find(cz.begin(), cz.end(), i) == cz.end()) free.push_back(i);
  const int m = static_cast<int>(rows.size()), nf = static_cast<int>(free.size());

  RigidConfiguration r;
  r.z = z_start;
  for (size_t i = 0; i < cz.size(); ++i) r.z(cz[i]) = theta(i);
  Eigen::VectorXd phi;
  Model::Sparse B, J;
  // A = B_rows ρ,z restricted to the free poses (dense: a few per body), and the residual.
  auto linearize = [&](Eigen::MatrixXd& A, Eigen::VectorXd& res, Eigen::MatrixXd* BJ_full) {
    model.rigid_map(r.z, r.q, &J);
    model.constraints(0.0, r.q, phi);
    model.constraint_jacobian(0.0, r.q, B);
    const Eigen::MatrixXd BJ = Eigen::MatrixXd(B * J);
    A.resize(m, nf);
    res.resize(m);
    for (int i = 0; i < m; ++i) {
      res(i) = phi(rows[i]);
      for (int j = 0; j < nf; ++j) A(i, j) = BJ(rows[i], free[j]);
    }
    if (BJ_full) *BJ_full = BJ;
  };
  Eigen::MatrixXd A, BJ;
  Eigen::VectorXd res;
  for (;; ++r.iterations) {
    linearize(A, res, nullptr);
    if (res.lpNorm<Eigen::Infinity>() < tol) break;
    GMP_VERIFY(r.iterations < 50, "the kinematic loop does not close at theta = "
                                      << theta.transpose()
                                      << ": |Phi| = " << res.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd dz = A.completeOrthogonalDecomposition().solve(-res);
    for (int j = 0; j < nf; ++j) r.z(free[j]) += dz(j);
  }
  linearize(A, res, &BJ);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  GMP_VERIFY(cod.rank() == nf, "the joints do not fix the rigid poses at theta = "
                                   << theta.transpose() << " (rank " << cod.rank() << " of " << nf
                                   << ")");
  if (!derivatives) return r;
  // z' : A z'_free = −Σ_k d_k (B ρ,z)[:, θ_k]
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m), zp = Eigen::VectorXd::Zero(nz);
  for (size_t k = 0; k < cz.size(); ++k)
    if (direction(k) != 0.0)
      for (int i = 0; i < m; ++i) rhs(i) -= direction(k) * BJ(rows[i], cz[k]);
  const Eigen::VectorXd zp_free = cod.solve(rhs);
  for (int j = 0; j < nf; ++j) zp(free[j]) = zp_free(j);
  for (size_t k = 0; k < cz.size(); ++k) zp(cz[k]) = direction(k);
  r.z_theta = zp;
  r.q_theta = J * zp;
  // z'': A z''_free = −(B ρ_zz(z', z') + q'ᵀ Φ,qq q')
  Eigen::VectorXd second, c;
  model.rigid_map_second(r.z, zp, second);
  model.constraint_acceleration_terms(0.0, r.q, r.q_theta, c);
  const Eigen::VectorXd Bs = B * second;
  for (int i = 0; i < m; ++i) rhs(i) = -(Bs(rows[i]) + c(rows[i]));
  const Eigen::VectorXd zpp_free = cod.solve(rhs);
  Eigen::VectorXd zpp = Eigen::VectorXd::Zero(nz);
  for (int j = 0; j < nf; ++j) zpp(free[j]) = zpp_free(j);
  r.q_theta2 = J * zpp + second;

  // z''': A z'''_free = −(3 C_zz(z', z'') + C_zzz(z', z', z')), see the header. F(z, a) = C_zz(a, a)
  // on the joint rows, S(z, a) = ρ_zz(a, a).
  auto F = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& a) {
    Eigen::VectorXd q, s, cc;
    Model::Sparse Bz, Jz;
    model.rigid_map(z, q, &Jz);
    model.constraint_jacobian(0.0, q, Bz);
    model.rigid_map_second(z, a, s);
    model.constraint_acceleration_terms(0.0, q, Jz * a, cc);
    Eigen::VectorXd out = Bz * s + cc, o(m);
    for (int i = 0; i < m; ++i) o(i) = out(rows[i]);
    return o;
  };
  auto S = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& a) {
    Eigen::VectorXd s;
    model.rigid_map_second(z, a, s);
    return s;
  };
  const double h = 1e-3;
  auto along = [&](const auto& f) {  // d/dε f(z + ε z', z') at ε = 0, five-point central
    return Eigen::VectorXd(
        (f(Eigen::VectorXd(r.z - 2 * h * zp), zp) - 8 * f(Eigen::VectorXd(r.z - h * zp), zp) +
         8 * f(Eigen::VectorXd(r.z + h * zp), zp) - f(Eigen::VectorXd(r.z + 2 * h * zp), zp)) /
        (12 * h));
  };
  const Eigen::VectorXd Czz12 = 0.25 * (F(r.z, zp + zpp) - F(r.z, zp - zpp));
  const Eigen::VectorXd zppp_free = cod.solve(-(3 * Czz12 + along(F)));
  Eigen::VectorXd zppp = Eigen::VectorXd::Zero(nz);
  for (int j = 0; j < nf; ++j) zppp(free[j]) = zppp_free(j);
  const Eigen::VectorXd rho_zz12 = 0.25 * (S(r.z, zp + zpp) - S(r.z, zp - zpp));
  r.q_theta3 = J * zppp + 3 * rho_zz12 + along(S);
  return r;
}

int pair_index(int i, int j, int s) {
  if (i > j) std::swap(i, j);
  return i * s - i * (i - 1) / 2 + (j - i);  // (0,0) (0,1) … (0,s−1) (1,1) …
}

int triple_index(int i, int j, int k, int s) {
  int a[3] = {i, j, k};
  std::sort(a, a + 3);
  int index = 0;
  for (int x = 0; x < s; ++x)
    for (int y = x; y < s; ++y)
      for (int z = y; z < s; ++z, ++index)
        if (x == a[0] && y == a[1] && z == a[2]) return index;
  return -1;
}

RigidDerivatives rigid_derivatives(const Model& model, const Eigen::VectorXd& theta,
                                   const Eigen::VectorXd& z_start, bool third, double tol) {
  const int s = static_cast<int>(theta.size());
  RigidDerivatives out;
  auto along = [&](const Eigen::VectorXd& d, const Eigen::VectorXd& z) {
    return rigid_configuration(model, theta, z, d, tol, true);
  };
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(s, s);
  std::vector<RigidConfiguration> unit;
  for (int i = 0; i < s; ++i) unit.push_back(along(I.col(i), i == 0 ? z_start : unit[0].z));
  const RigidConfiguration& r0 = unit[0];
  out.z = r0.z;
  out.q = r0.q;
  out.iterations = r0.iterations;
  const int n = static_cast<int>(r0.q.size()), nz = static_cast<int>(r0.z.size());
  out.z1.resize(nz, s);
  out.q1.resize(n, s);
  out.q2.resize(n, s * (s + 1) / 2);
  for (int i = 0; i < s; ++i) {
    out.z1.col(i) = unit[i].z_theta;
    out.q1.col(i) = unit[i].q_theta;
    out.q2.col(pair_index(i, i, s)) = unit[i].q_theta2;
  }
  // ρ,ij = ¼ (ρ_dd(e_i + e_j) − ρ_dd(e_i − e_j)), ρ_dd the second derivative along d.
  for (int i = 0; i < s; ++i)
    for (int j = i + 1; j < s; ++j)
      out.q2.col(pair_index(i, j, s)) = 0.25 * (along(I.col(i) + I.col(j), out.z).q_theta2 -
                                                along(I.col(i) - I.col(j), out.z).q_theta2);
  if (!third) return out;
  // ρ,ijk = (D(a+b+c) − D(a+b−c) − D(a−b+c) + D(a−b−c)) / 24 for a = e_i, b = e_j, c = e_k, D the
  // third derivative along a direction (odd in it): the polarization of a symmetric trilinear form.
  out.q3.resize(n, s * (s + 1) * (s + 2) / 6);
  for (int i = 0; i < s; ++i)
    for (int j = i; j < s; ++j)
      for (int k = j; k < s; ++k) {
        Eigen::VectorXd d3;
        if (i == j && j == k) {
          d3 = unit[i].q_theta3;
        } else {
          const Eigen::VectorXd a = I.col(i), b = I.col(j), c = I.col(k);
          d3 = (along(a + b + c, out.z).q_theta3 - along(a + b - c, out.z).q_theta3 -
                along(a - b + c, out.z).q_theta3 + along(a - b - c, out.z).q_theta3) /
               24.0;
        }
        out.q3.col(triple_index(i, j, k, s)) = d3;
      }
  return out;
}

Model::Sparse held_constraint_jacobian(const Model& model, const Eigen::VectorXd& q) {
  Model::Sparse B;
  model.constraint_jacobian(0.0, q, B);
  std::vector<int> held;
  for (const RigidCoordinate& c : model.rigid_coordinates())
    if (!c.imposed && c.dof >= 0) held.push_back(c.dof);
  if (held.empty()) return B;
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < B.outerSize(); ++k)
    for (Model::Sparse::InnerIterator it(B, k); it; ++it)
      t.emplace_back(it.row(), it.col(), it.value());
  for (size_t i = 0; i < held.size(); ++i)
    t.emplace_back(B.rows() + static_cast<int>(i), held[i], 1.0);
  Model::Sparse out(B.rows() + static_cast<int>(held.size()), B.cols());
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

InertialStaticModes inertial_static_modes(const Model& model, const RigidConfiguration& rho) {
  Model::Sparse K, M;
  const Model::Sparse B = held_constraint_jacobian(model, rho.q);
  model.stiffness(rho.q, K);
  model.mass(0.0, rho.q, M);
  const NullSpaceBasis ns = null_space_basis(B, Eigen::VectorXd(M.diagonal()));
  const Model::Sparse Kz = ns.Z.transpose() * K * ns.Z;
  Eigen::SparseLU<Model::Sparse> lu(Kz);
  GMP_VERIFY(lu.info() == Eigen::Success,
             "the stiffness with the rigid coordinates held is singular (a free "
             "rigid motion left?)");
  InertialStaticModes out;
  const Eigen::VectorXd f1 = -(M * rho.q_theta), f2 = -(M * rho.q_theta2);
  out.acceleration = ns.Z * lu.solve(Eigen::VectorXd(ns.Z.transpose() * f1));
  out.velocity_squared = ns.Z * lu.solve(Eigen::VectorXd(ns.Z.transpose() * f2));
  return out;
}

}  // namespace gmp
