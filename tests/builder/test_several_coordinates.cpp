// GMP at a point of a mechanism with several rigid coordinates, on the two-link arm
// (docs/cases.md, θ1 the shoulder, θ2 the elbow), against independent
// computations: the rigid configuration's mixed derivatives against the closed form of the rigid
// chain; each Ψ,i against central differences of modes solved independently at θ ± h e_i (a dense
// generalized eigensolver); the symmetry of the mixed second derivative, ΨᵀMΨ,12 = ΨᵀMΨ,21, from
// central differences of the stored G1_i; and the invariance of the shoulder angle: the whole arm
// turns rigidly with θ1, so the modes turn with the bodies and every reduced matrix stays, while
// gravity's projection is a first harmonic in θ1.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "builder/mechanism_point.hpp"
#include "common/kinematics.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"

namespace gmp {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;

std::string input(const std::string& name) {
  return std::string(GMP_SOURCE_DIR) + "/inputs/" + name;
}

VectorXd initial_pose(const Model& m) {
  VectorXd z;
  m.initial_pose(z);
  return z;
}

VectorXd at(double t1, double t2) { return (VectorXd(2) << t1, t2).finished(); }

/// The raw modes by a dense solver on the null space (independent of SLEPc), with the statics.
RawModes dense_raw_modes(const PointModel& p, int nev, const ModeSetOptions& o) {
  const Model::Sparse& Z = p.null_space.Z;
  const MatrixXd Kz = MatrixXd(Z.transpose() * p.K * Z), Mz = MatrixXd(Z.transpose() * p.M * Z);
  const Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(0.5 * (Kz + Kz.transpose()),
                                                              0.5 * (Mz + Mz.transpose()));
  RawModes raw;
  raw.lambda = es.eigenvalues().head(nev);
  raw.phi = Z * es.eigenvectors().leftCols(nev);
  const MatrixXd f = static_response_loads(p, o);
  // No static responses: no solve (Eigen's triangular solve binds a null reference on an empty
  // right-hand side, which UBSan reports).
  raw.statics = f.cols() ? MatrixXd(Z * Kz.ldlt().solve(MatrixXd(Z.transpose() * f)))
                         : MatrixXd(p.M.rows(), 0);
  return raw;
}

ModeSetOptions arm_modes(bool inertial) {
  ModeSetOptions o;
  o.coordinates = 2;
  o.eigenmodes = 2;
  o.inertial_static = inertial;
  return o;
}

struct ArmPoint {
  PointModel p;
  PointModes modes;
  MechanismRecord r;
};

/// The point's mode set; the inertial static modes of the distinct inertial loads.
ArmPoint arm_point(const Mechanism& m, const VectorXd& theta, ModeSetOptions o) {
  ArmPoint a;
  a.p = linearize_at(m, theta, initial_pose(m));
  if (o.inertial_static) o.inertial_kept = distinct_inertial_loads(a.p);
  a.modes = point_modes(a.p, dense_raw_modes(a.p, o.eigenmodes + 2, o), o);
  a.r = project_point(m, a.p, a.modes);
  return a;
}

/// Signs that make the columns of b follow those of a (M-inner products).
VectorXd signs(const Model::Sparse& M, const MatrixXd& a, const MatrixXd& b) {
  VectorXd s(a.cols());
  for (int j = 0; j < a.cols(); ++j) s(j) = a.col(j).dot(M * b.col(j)) < 0 ? -1.0 : 1.0;
  return s;
}

/// The displacement fields U of the arm turned by the angle d as a whole: every planar vector of
/// q (an ANCF node's position and slope, a rigid body's centre, a point mass) turns, a rigid
/// body's angle does not.
MatrixXd turned(const Mechanism& m, const MatrixXd& U, double d) {
  MatrixXd out = U;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(d).toRotationMatrix();
  for (const BodySpec& b : m.spec().bodies) {
    const int dof0 = m.body_dof(b.name);
    const int pairs = b.type == BodySpec::Type::beam ? 2 * (b.section.elements + 1) : 1;
    for (int k = 0; k < pairs; ++k)
      out.middleRows(dof0 + 2 * k, 2) = R * U.middleRows(dof0 + 2 * k, 2);
  }
  return out;
}

TEST(SeveralCoordinates, TheArmsMixedDerivativesAreTheRigidChains) {
  const Mechanism m(read_mechanism(input("two_link_arm.toml")));
  const int p = m.body_dof("payload");
  auto J = [](const Vector2d& v) { return Vector2d(-v.y(), v.x()); };
  double worst = 0.0;
  for (double t1 : {-1.5707963267948966, 0.3})
    for (double t2 : {0.0, 1.7}) {
      const RigidDerivatives r = rigid_derivatives(m, at(t1, t2), initial_pose(m));
      ASSERT_EQ(r.q1.cols(), 2);
      ASSERT_EQ(r.q2.cols(), 3);
      ASSERT_EQ(r.q3.cols(), 4);
      // The payload at 0.5 (e1 + e12), e1 = e(θ1), e12 = e(θ1 + θ2): every derivative in θ1 turns by
      // J, every one in θ2 acts on the e12 part only.
      const Vector2d e1(std::cos(t1), std::sin(t1)), e12(std::cos(t1 + t2), std::sin(t1 + t2));
      const Vector2d tip = 0.5 * (e1 + e12), b = 0.5 * e12;
      const Vector2d exact1[2] = {J(tip), J(b)};
      const Vector2d exact2[3] = {-tip, -b, -b};                  // (1,1) (1,2) (2,2)
      const Vector2d exact3[4] = {-J(tip), -J(b), -J(b), -J(b)};  // (1,1,1) (1,1,2) (1,2,2) (2,2,2)
      for (int i = 0; i < 2; ++i)
        worst = std::max(worst, (r.q1.col(i).segment<2>(p) - exact1[i]).norm());
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, (r.q2.col(c).segment<2>(p) - exact2[c]).norm());
      for (int c = 0; c < 4; ++c)
        worst = std::max(worst, (r.q3.col(c).segment<2>(p) - exact3[c]).norm());
      EXPECT_EQ(pair_index(1, 0, 2), 1);
      EXPECT_EQ(triple_index(1, 0, 1, 2), 2);
    }
  std::printf("  max |payload derivative - rigid chain| = %.2e m\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(SeveralCoordinates, OneCoordinatesDerivativesAreTheDirectionalOnesBitForBit) {
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  const VectorXd theta = VectorXd::Constant(1, 0.9);
  const RigidConfiguration c = rigid_configuration(m, theta, initial_pose(m));
  const RigidDerivatives d = rigid_derivatives(m, theta, initial_pose(m));
  EXPECT_TRUE(d.q1.col(0) == c.q_theta && d.q2.col(0) == c.q_theta2 && d.q3.col(0) == c.q_theta3 &&
              d.z1.col(0) == c.z_theta);
}

TEST(SeveralCoordinates, EachCoordinatesModeSensitivityMatchesCentralDifferences) {
  const Mechanism m(read_mechanism(input("two_link_arm.toml")));
  const ModeSetOptions o = arm_modes(true);  // 2 eigenmodes + 4 inertial static modes
  const VectorXd theta = at(-0.9, 0.7);
  const ArmPoint c = arm_point(m, theta, o);
  // θ̈1, θ̈2, θ̇1², θ̇1θ̇2; θ̇2² loads link 2 as θ̇1θ̇2 does (its centripetal field about the elbow).
  EXPECT_EQ(distinct_inertial_loads(c.p), (std::vector<int>{0, 1, 2, 3}));
  ASSERT_EQ(c.modes.psi.cols(), 6);
  ASSERT_EQ(c.modes.psi_theta.size(), 2u);
  // The eigenmodes with h = 1e-3: the dense eigensolver's round-off (about 1e-10 of a mode) over h
  // stays below the truncation. The inertial static modes with h = 1e-2: they carry a round-off
  // of up to 5e-7 of the mode (the shoulder test below measures it): the arm's centripetal loads
  // deflect it mostly along the stiff links, and what is left after the M-orthogonalization
  // against the bending modes is small, so that the difference of two of them over h grows as
  // 1/h (1.3e-3 at h = 1e-4, 7.4e-5 at 1e-3, 3.3e-5 at 1e-2).
  double worst[2] = {0.0, 0.0};  // eigenmodes, static modes
  for (const double h : {1e-3, 1e-2})
    for (int i = 0; i < 2; ++i) {
      const VectorXd e = VectorXd::Unit(2, i);
      const ArmPoint a = arm_point(m, theta + h * e, o), b = arm_point(m, theta - h * e, o);
      const VectorXd sa = signs(c.p.M, c.modes.psi, a.modes.psi),
                     sb = signs(c.p.M, c.modes.psi, b.modes.psi);
      for (int j = h < 5e-3 ? 0 : 2; j < (h < 5e-3 ? 2 : 6); ++j) {
        const VectorXd fd = (sa(j) * a.modes.psi.col(j) - sb(j) * b.modes.psi.col(j)) / (2 * h);
        const double err = (c.modes.psi_theta[i].col(j) - fd).norm() /
                           std::max(fd.norm(), c.modes.psi.col(j).norm());
        std::printf("  theta_%d, mode %d, h %g: |psi_theta - central difference| / |psi| = %.2e\n",
                    i + 1, j + 1, h, err);
        worst[j < 2 ? 0 : 1] = std::max(worst[j < 2 ? 0 : 1], err);
      }
    }
  EXPECT_LT(worst[0], 1e-6);
  EXPECT_LT(worst[1], 1e-4);
  // The differentiated held constraints.
  for (int i = 0; i < 2; ++i)
    EXPECT_LT((c.p.B * c.modes.psi_theta[i] + c.p.dB[i] * c.modes.psi).cwiseAbs().maxCoeff(), 1e-8);
  // The two coordinates' sensitivities differ (the test would pass with one copied into the other).
  EXPECT_GT((c.modes.psi_theta[0] - c.modes.psi_theta[1]).norm(),
            0.1 * c.modes.psi_theta[1].norm());
}

TEST(SeveralCoordinates, TheMixedSecondDerivativeIsSymmetric) {
  // ΨᵀMΨ,ij = ∂G1_i/∂θ_j − H_ji, and Ψ,12 = Ψ,21: the two orders agree only if every Ψ,i, the
  // pair terms H and the stored G1 are consistent. The slopes of G1 by central differences.
  const Mechanism m(read_mechanism(input("two_link_arm.toml")));
  const ModeSetOptions o = arm_modes(false);
  const VectorXd theta = at(-0.4, 1.1);
  const ArmPoint c = arm_point(m, theta, o);
  // h = 1e-3: at 1e-4, 1e-5 and 1e-6 the eigensolver's round-off over h takes over (4.6e-6, 9.2e-6, 4.4e-4).
  const double h = 1e-3;
  MatrixXd dG1[2][2];  // dG1[i][j] = ∂G1_i/∂θ_j
  for (int j = 0; j < 2; ++j) {
    const VectorXd e = VectorXd::Unit(2, j);
    ArmPoint a = arm_point(m, theta + h * e, o), b = arm_point(m, theta - h * e, o);
    flip_modes(a.r, signs(c.p.M, c.modes.psi, a.modes.psi));
    flip_modes(b.r, signs(c.p.M, c.modes.psi, b.modes.psi));
    for (int i = 0; i < 2; ++i) dG1[i][j] = (a.r.G1[i] - b.r.G1[i]) / (2 * h);
  }
  const MatrixXd psi12 = dG1[0][1] - c.r.H[1 * 2 + 0], psi21 = dG1[1][0] - c.r.H[0 * 2 + 1];
  const double err = (psi12 - psi21).norm() / psi12.norm();
  std::printf("  |Psi^T M Psi,12 - Psi^T M Psi,21| / |.| = %.2e (|.| = %.3e)\n", err, psi12.norm());
  EXPECT_GT(psi12.norm(), 1e-3 * (c.r.H[0].norm() + c.r.H[3].norm()));
  EXPECT_LT(err, 1e-6);
  // H holds every pair: H[j s + i] = H[i s + j]ᵀ.
  EXPECT_LT((c.r.H[1] - c.r.H[2].transpose()).norm(), 1e-12 * c.r.H[1].norm());
}

TEST(SeveralCoordinates, TheShoulderAngleLeavesEveryReducedMatrixAndTurnsGravityAsAFirstHarmonic) {
  const Mechanism m(read_mechanism(input("two_link_arm.toml")));
  const ModeSetOptions o = arm_modes(true);
  const double a = -1.2, t2 = 0.8;
  const ArmPoint ref = arm_point(m, at(a, t2), o);
  const ArmPoint quarter = arm_point(m, at(a + M_PI / 2, t2), o);
  double worst_modes = 0.0, worst_tables = 0.0, worst_load = 0.0;
  for (double d : {M_PI / 2, 0.37, 2.9}) {
    ArmPoint b = arm_point(m, at(a + d, t2), o);
    // The modes turn with the arm: Ψ(θ1 + d) = T Ψ(θ1), T the rotation of the whole arm by d.
    const MatrixXd T = turned(m, ref.modes.psi, d);
    const VectorXd s = signs(b.p.M, T, b.modes.psi);
    flip_modes(b.r, s);
    worst_modes = std::max(worst_modes, (b.r.psi - T).norm() / T.norm());
    auto rel = [](const MatrixXd& x, const MatrixXd& y) {
      return (x - y).norm() / std::max(y.norm(), 1e-300);
    };
    for (const auto& [x, y] : {std::pair{&b.r.M, &ref.r.M},
                               {&b.r.K, &ref.r.K},
                               {&b.r.g1, &ref.r.g1},
                               {&b.r.g2, &ref.r.g2},
                               {&b.r.m0, &ref.r.m0}})
      worst_tables = std::max(worst_tables, rel(*x, *y));
    for (int i = 0; i < 2; ++i)
      worst_tables =
          std::max({worst_tables, rel(b.r.G1[i], ref.r.G1[i]), rel(b.r.m1[i], ref.r.m1[i])});
    for (int k = 0; k < 4; ++k) worst_tables = std::max(worst_tables, rel(b.r.H[k], ref.r.H[k]));
    // Gravity (load 0): Ψᵀg at θ1 + d is cos d Ψᵀg(θ1) + sin d Ψᵀg(θ1 + π/2), its signs those of ref.
    MatrixXd fq = quarter.r.load_f;
    fq =
        fq * signs(quarter.p.M, turned(m, ref.modes.psi, M_PI / 2), quarter.modes.psi).asDiagonal();
    const MatrixXd harmonic = std::cos(d) * ref.r.load_f + std::sin(d) * fq;
    worst_load = std::max(worst_load, rel(b.r.load_f, harmonic));
    EXPECT_GT(rel(b.r.load_f, ref.r.load_f), 0.1)
        << "gravity's projection changes with the shoulder angle";
  }
  std::printf(
      "  turned by the shoulder: modes %.2e, reduced tables %.2e, gravity against its first "
      "harmonic %.2e\n",
      worst_modes, worst_tables, worst_load);
  // Round-off: the eigenmodes agree to 1e-9; the inertial static modes to 5e-7 (see the sensitivity
  // test), and through them G1 and H to 1e-5.
  EXPECT_LT(worst_modes, 2e-6);
  EXPECT_LT(worst_tables, 1e-4);
  EXPECT_LT(worst_load, 2e-6);
  // The elbow is not invariant: its reduced stiffness changes.
  const ArmPoint bent = arm_point(m, at(a, t2 + 0.5), o);
  EXPECT_GT((bent.r.K - ref.r.K).norm(), 1e-3 * ref.r.K.norm());
}

}  // namespace
}  // namespace gmp
