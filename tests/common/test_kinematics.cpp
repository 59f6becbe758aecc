// The rigid configuration ρ(θ) and its θ-derivatives (common/kinematics.hpp) against closed forms:
// the slider-crank's slider position, the slider beam's slide, the two-link arm's rigid chain.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "common/beam_model.hpp"
#include "common/kinematics.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/null_space.hpp"

namespace gmp {
namespace {

using Eigen::VectorXd;

std::string input(const std::string& name) {
  return std::string(GMP_SOURCE_DIR) + "/inputs/" + name;
}

TEST(Kinematics, SliderCrankClosesItsLoopAtEveryCrankAngle) {
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  const double L1 = 0.15, L2 = 0.30;
  const int xB = m.body_dof("block");
  VectorXd z;
  m.initial_pose(z);
  double worst[3] = {0, 0, 0}, worst_fd = 0.0;
  // Once round, each point from its neighbour (as the builder will walk its grid).
  for (int i = 0; i <= 64; ++i) {
    const double th = 2 * M_PI * i / 64, s = std::sin(th), c = std::cos(th),
                 D = std::sqrt(L2 * L2 - L1 * L1 * s * s);
    const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
    z = r.z;
    const double x = L1 * c + D, x1 = -L1 * s - L1 * L1 * s * c / D,
                 x2 = -L1 * c - L1 * L1 * (c * c - s * s) / D -
                      std::pow(L1, 4) * s * s * c * c / (D * D * D);
    worst[0] = std::max(worst[0], std::abs(r.q(xB) - x));
    worst[1] = std::max(worst[1], std::abs(r.q_theta(xB) - x1));
    worst[2] = std::max(worst[2], std::abs(r.q_theta2(xB) - x2));
    EXPECT_LT(m.strain_energy(r.q), 1e-18) << "the bodies stay undeformed";
    if (i % 16 == 3) {  // ρ,θ of every DOF against central differences of ρ
      const double h = 1e-6;
      const VectorXd qp = rigid_configuration(m, VectorXd::Constant(1, th + h), z).q,
                     qm = rigid_configuration(m, VectorXd::Constant(1, th - h), z).q;
      worst_fd = std::max(worst_fd, ((qp - qm) / (2 * h) - r.q_theta).lpNorm<Eigen::Infinity>());
    }
  }
  std::printf(
      "  slider-crank over a turn: max |x_B - closed form| %.2e m, of its first derivative %.2e, "
      "second "
      "%.2e; |rho_theta - central differences| %.2e\n",
      worst[0], worst[1], worst[2], worst_fd);
  EXPECT_LT(worst[0], 1e-12);
  EXPECT_LT(worst[1], 1e-10);
  EXPECT_LT(worst[2], 1e-9);
  EXPECT_LT(worst_fd, 1e-8);
}

TEST(Kinematics, TheSliderBeamSlidesWithItsCoordinate) {
  const Mechanism m(read_mechanism(input("slider_beam_2eig.toml")));
  VectorXd z;
  m.initial_pose(z);
  const int s = m.coordinate_dof("theta"),
            u = m.body_dof("beam") + 62;  // after the 62 lateral DOFs
  for (double th : {0.16, 0.2, 0.24}) {
    const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
    EXPECT_NEAR(r.q(s), th, 1e-15);
    EXPECT_NEAR(r.q(u), 0.20 - th, 1e-14);  // the guide holds material point θ at x = 0.20
    EXPECT_NEAR(r.q_theta(u), -1.0, 1e-14);
    EXPECT_LT(r.q.head(62).lpNorm<Eigen::Infinity>(), 1e-15);
    EXPECT_LT(r.q_theta2.lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(Kinematics, TheTwoLinkArmIsARigidChainInBothCoordinates) {
  const Mechanism m(read_mechanism(input("two_link_arm.toml")));
  VectorXd z;
  m.initial_pose(z);
  const int p = m.body_dof("payload");
  for (double t1 : {-1.5707963267948966, -0.8, 0.3})
    for (double t2 : {0.0, 0.5, 1.7}) {
      for (int k = 0; k < 2; ++k) {
        const RigidConfiguration r =
            rigid_configuration(m, (VectorXd(2) << t1, t2).finished(), z, k);
        const Eigen::Vector2d e1(std::cos(t1), std::sin(t1)),
            e12(std::cos(t1 + t2), std::sin(t1 + t2));
        const Eigen::Vector2d tip = 0.5 * (e1 + e12);
        const Eigen::Vector2d d1 =
            0.5 * (Eigen::Vector2d(-e1.y(), e1.x()) + Eigen::Vector2d(-e12.y(), e12.x()));
        const Eigen::Vector2d d2 = 0.5 * Eigen::Vector2d(-e12.y(), e12.x());
        EXPECT_LT((r.q.segment<2>(p) - tip).norm(), 1e-12) << t1 << ", " << t2;
        EXPECT_LT((r.q_theta.segment<2>(p) - (k == 0 ? d1 : d2)).norm(), 1e-11)
            << t1 << ", " << t2 << ", k " << k;
        // ∂²/∂θ2² of 0.5 e(θ1 + θ2) is −0.5 e12; ∂²/∂θ1² is −tip.
        EXPECT_LT((r.q_theta2.segment<2>(p) -
                   (k == 0 ? Eigen::Vector2d(-tip) : Eigen::Vector2d(-0.5 * e12)))
                      .norm(),
                  1e-10);
      }
    }
}

/// The lowest `count` eigenvalues of (Zᵀ K Z, Zᵀ M Z), dense.
VectorXd reduced_eigenvalues(const Model::Sparse& K, const Model::Sparse& M, const Model::Sparse& Z,
                             int count) {
  const Eigen::MatrixXd Kz = Eigen::MatrixXd(Z.transpose() * K * Z),
                        Mz = Eigen::MatrixXd(Z.transpose() * M * Z);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Kz + Kz.transpose()),
                                                               0.5 * (Mz + Mz.transpose()));
  return es.eigenvalues().head(count);
}

/// The same from a dense kernel of B (FullPivLU), the independent computation.
VectorXd kernel_eigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M,
                            const Eigen::MatrixXd& B, int count) {
  const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::MatrixXd>(B).kernel();
  const Eigen::MatrixXd Kn = N.transpose() * K * N, Mn = N.transpose() * M * N;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Kn + Kn.transpose()),
                                                               0.5 * (Mn + Mn.transpose()));
  return es.eigenvalues().head(count);
}

TEST(NullSpace, SliderCrankModesWithTheCrankHeldAtAnyAngle) {
  // At ρ(θ) the constraints with the drive row (θ held): B Z = 0, Zᵀ M Z positive definite with
  // the massless crank and θ eliminated, and the eigenvalues of the dense kernel's.
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  VectorXd z;
  m.initial_pose(z);
  for (double th : {0.0, 0.7, 2.5, 4.0}) {
    const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
    z = r.z;
    Model::Sparse B, K, M;
    m.constraint_jacobian(0.0, r.q, B);
    m.stiffness(r.q, K);
    m.mass(0.0, r.q, M);
    const NullSpaceBasis ns = null_space_basis(B, VectorXd(M.diagonal()));
    EXPECT_EQ(ns.rank, m.n_constraints());
    EXPECT_EQ(ns.Z.cols(), m.n_dof() - m.n_constraints());
    EXPECT_LT(Eigen::MatrixXd(B * ns.Z).lpNorm<Eigen::Infinity>(), 1e-13);
    const VectorXd lz = reduced_eigenvalues(K, M, ns.Z, 3);
    const VectorXd ln =
        kernel_eigenvalues(Eigen::MatrixXd(K), Eigen::MatrixXd(M), Eigen::MatrixXd(B), 3);
    EXPECT_GT(lz(0), 0.0) << "theta = " << th;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(lz(k) / ln(k), 1.0, 1e-9) << "theta = " << th << ", mode " << k;
    std::printf("  slider-crank, crank held at %.1f rad: %.3f, %.3f, %.3f Hz\n", th,
                std::sqrt(lz(0)) / (2 * M_PI), std::sqrt(lz(1)) / (2 * M_PI),
                std::sqrt(lz(2)) / (2 * M_PI));
  }
}

TEST(NullSpace, TheSliderBeamMechanismHasThePapersConstrainedModes) {
  // The slider beam as a mechanism at ρ(θ), with θ held, against HermiteBeam's K, M and the
  // slider rows B(θ) on the 62 lateral DOFs alone: the same constrained eigenvalues.
  const MechanismSpec spec = read_mechanism(input("slider_beam_1eig.toml"));
  const Mechanism m(spec);
  const HermiteBeam beam(spec.bodies.at(0).material);
  VectorXd z;
  m.initial_pose(z);
  for (double th : {0.15, 0.2, 0.2177, 0.25}) {
    const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
    Model::Sparse B, K, M;
    m.constraint_jacobian(0.0, r.q, B);
    m.stiffness(r.q, K);
    m.mass(0.0, r.q, M);
    const NullSpaceBasis ns = null_space_basis(B, VectorXd(M.diagonal()));
    EXPECT_LT(Eigen::MatrixXd(B * ns.Z).lpNorm<Eigen::Infinity>(), 1e-12);
    const VectorXd lz = reduced_eigenvalues(K, M, ns.Z, 4);
    const VectorXd lb =
        kernel_eigenvalues(Eigen::MatrixXd(beam.stiffness()), Eigen::MatrixXd(beam.mass()),
                           Eigen::MatrixXd(beam.slider_constraint(th)), 4);
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(lz(k) / lb(k), 1.0, 1e-9) << "theta = " << th << ", mode " << k;
  }
}

TEST(InertialStaticModes, TheSpinUpBeamsAgainstTheCantileverClosedForms) {
  // The spin-up beam clamped to its hub: a unit θ̈ loads it with −ρA x transversely, whose static
  // tip deflection is −11 ρA L⁵ / (120 EI) (the case file's estimate per rad/s²); a unit θ̇² with
  // the centrifugal ρA x axially, tip stretch ρA L³ / (3 EA). At any hub angle, read in the hub
  // frame. Hermite elements with consistent loads give the exact static deflection at the nodes of
  // an Euler–Bernoulli beam (Tong 1969), so both are exact at the tip on every mesh.
  const double rhoA = 1.2, EA = 2.8e7, EI = 1.4e4, L = 10.0;
  const double w_exact = -11 * rhoA * std::pow(L, 5) / (120 * EI),
               u_exact = rhoA * L * L * L / (3 * EA);
  for (int n : {2, 4, 8, 16}) {
    const Mechanism m(
        read_mechanism(input("spin_up.toml"), {"bodies.beam.elements=" + std::to_string(n)}));
    VectorXd z;
    m.initial_pose(z);
    for (double th : {0.0, 2.0}) {
      const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
      const InertialStaticModes s = inertial_static_modes(m, r);
      const int tip = m.body_dof("beam") + 4 * n;
      const Eigen::Vector2d e(std::cos(th), std::sin(th)), nrm(-std::sin(th), std::cos(th));
      const double w = nrm.dot(s.acceleration.segment<2>(tip)),
                   u = e.dot(s.velocity_squared.segment<2>(tip));
      const double ew = std::abs(w / w_exact - 1), eu = std::abs(u / u_exact - 1);
      std::printf(
          "  %2d elements, hub at %.0f rad: theta_ddot mode tip %.6f m (exact %.6f, %.1e), "
          "theta_dot^2 mode "
          "tip stretch %.6e m (exact %.6e, %.1e)\n",
          n, th, w, w_exact, ew, u, u_exact, eu);
      EXPECT_LT(eu, 1e-9) << n;
      EXPECT_LT(ew, 1e-9) << n;
    }
  }
}

}  // namespace
}  // namespace gmp
