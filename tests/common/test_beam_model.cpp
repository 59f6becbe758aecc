// The FE model against closed forms: element matrices, rigid-body modes, constraint rows,
// clamped–free eigenfrequencies and the static tip deflection (slider_beam.md).
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "common/beam_model.hpp"
#include "common/error.hpp"
#include "tests/support/dense_beam.hpp"

namespace gmp {
namespace {

using test::case_beam;
using test::clamped_free_hz;

TEST(HermiteBeam, ElementMatricesMatchTextbookClosedForms) {
  const double rA = 3.7, EI = 2900.0, l = 0.0177;
  Eigen::Matrix4d m, k;
  m << 156, 22 * l, 54, -13 * l, 22 * l, 4 * l * l, 13 * l, -3 * l * l, 54, 13 * l, 156, -22 * l,
      -13 * l, -3 * l * l, -22 * l, 4 * l * l;
  m *= rA * l / 420.0;
  k << 12, 6 * l, -12, 6 * l, 6 * l, 4 * l * l, -6 * l, 2 * l * l, -12, -6 * l, 12, -6 * l, 6 * l,
      2 * l * l, -6 * l, 4 * l * l;
  k *= EI / (l * l * l);
  // The textbook DOFs are (w, w'); ours are (w, le w'): q_text = D q with D = diag(1, 1/le, ...).
  const Eigen::Matrix4d D = Eigen::Vector4d(1, 1 / l, 1, 1 / l).asDiagonal();
  m = D * m * D;
  k = D * k * D;
  EXPECT_LT((HermiteBeam::element_mass(rA, l) - m).norm(), 1e-13 * m.norm());
  EXPECT_LT((HermiteBeam::element_stiffness(EI, l) - k).norm(), 1e-13 * k.norm());
}

TEST(HermiteBeam, FreeFreeBeamHasExactlyTwoZeroEigenvalues) {
  const HermiteBeam beam(case_beam());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(beam.stiffness()),
                                                               Eigen::MatrixXd(beam.mass()));
  const Eigen::VectorXd ev = es.eigenvalues();
  const double scale = ev.cwiseAbs().maxCoeff();
  EXPECT_LT(std::abs(ev(0)), 1e-12 * scale);
  EXPECT_LT(std::abs(ev(1)), 1e-12 * scale);
  // First elastic free–free mode: β L = 4.730040745.
  const auto& p = beam.properties();
  const double f1 = 4.730040745 * 4.730040745 / (2 * M_PI * p.length * p.length) *
                    std::sqrt(p.youngs_modulus * p.inertia / (p.density * p.area));
  EXPECT_NEAR(std::sqrt(ev(2)) / (2 * M_PI), f1, 1e-5 * f1);
}

TEST(HermiteBeam, SliderRowsInterpolateCubicsExactlyWithTheirDerivatives) {
  // Nodal values of w(s) = 1 + 2s − 3s² + 5s³ make every element reproduce w exactly.
  const HermiteBeam beam(case_beam());
  auto w = [](double s) { return 1 + 2 * s - 3 * s * s + 5 * s * s * s; };
  auto w1 = [](double s) { return 2 - 6 * s + 15 * s * s; };
  auto w2 = [](double s) { return -6 + 30 * s; };
  Eigen::VectorXd q(beam.n_dof());
  for (int i = 0; i <= beam.properties().elements; ++i) {
    const double s = i * beam.element_length();
    q(2 * i) = w(s);
    q(2 * i + 1) = beam.element_length() * w1(s);  // the rotation DOF is le w'
  }
  for (double theta : {0.0, 0.0001, 0.159, 0.2, 0.53 / 2, 0.3456, 0.53}) {
    const SliderRows r = beam.slider_rows(theta);
    const Eigen::Vector4d qe = q.segment<4>(r.first_dof);
    EXPECT_NEAR((r.B * qe)(0), w(theta), 1e-12) << theta;
    EXPECT_NEAR((r.B * qe)(1), w1(theta), 1e-12) << theta;
    EXPECT_NEAR((r.B_theta * qe)(0), w1(theta), 1e-11) << theta;
    EXPECT_NEAR((r.B_theta * qe)(1), w2(theta), 1e-9) << theta;
    EXPECT_NEAR((r.B_theta2 * qe)(0), w2(theta), 1e-9) << theta;
    EXPECT_NEAR((r.B_theta2 * qe)(1), 30.0, 1e-7) << theta;
    EXPECT_NEAR(beam.deflection(q, theta), w(theta), 1e-12);
  }
}

TEST(HermiteBeam, ConstraintDerivativesMatchCentredDifferencesInsideElements) {
  const HermiteBeam beam(case_beam());
  const double d = 1e-6;
  for (double theta : {0.151, 0.2, 0.2345}) {
    const Eigen::MatrixXd B = Eigen::MatrixXd(beam.slider_constraint(theta, 1));
    const Eigen::MatrixXd fd = (Eigen::MatrixXd(beam.slider_constraint(theta + d)) -
                                Eigen::MatrixXd(beam.slider_constraint(theta - d))) /
                               (2 * d);
    EXPECT_LT((B - fd).norm(), 1e-6 * B.norm()) << theta;
    const Eigen::MatrixXd B2 = Eigen::MatrixXd(beam.slider_constraint(theta, 2));
    const Eigen::MatrixXd fd2 = (Eigen::MatrixXd(beam.slider_constraint(theta + d, 1)) -
                                 Eigen::MatrixXd(beam.slider_constraint(theta - d, 1))) /
                                (2 * d);
    EXPECT_LT((B2 - fd2).norm(), 1e-6 * B2.norm()) << theta;
  }
}

TEST(HermiteBeam, SliderOutsideTheBeamIsRejected) {
  const HermiteBeam beam(case_beam());
  EXPECT_THROW(beam.slider_rows(-1e-9), Error);
  EXPECT_THROW(beam.slider_rows(0.53 + 1e-9), Error);
  EXPECT_THROW(beam.slider_rows(std::nan("")), Error);
}

TEST(HermiteBeam, KineticEnergySplitOfRigidMotionsIsExact) {
  const HermiteBeam beam(case_beam());
  const auto& p = beam.properties();
  const double rA = p.density * p.area;
  Eigen::VectorXd one = Eigen::VectorXd::Zero(beam.n_dof()), lin = one;
  for (int i = 0; i <= p.elements; ++i) {
    one(2 * i) = 1.0;
    lin(2 * i) = i * beam.element_length();
    lin(2 * i + 1) = beam.element_length();  // le w' with w' = 1
  }
  for (double theta : {0.159, 0.2, 0.41}) {
    const auto [u, l] = beam.kinetic_energy_split(one, theta);
    EXPECT_NEAR(u, rA * theta, 1e-12);
    EXPECT_NEAR(l, rA * (p.length - theta), 1e-12);
    const auto [u2, l2] = beam.kinetic_energy_split(lin, theta);
    EXPECT_NEAR(u2, rA * std::pow(theta, 3) / 3, 1e-12);
    EXPECT_NEAR(l2, rA * (std::pow(p.length, 3) - std::pow(theta, 3)) / 3, 1e-12);
  }
}

// The lowest four clamped frequencies against the sorted closed forms of both sides (loaded
// ℓ = L − θ, unloaded ℓ = θ, three modes each so that the lowest four are all covered).
// Returns the largest relative deviation (discrete − closed form) / closed form, and the smallest.
std::pair<double, double> frequency_deviation(int elements, double theta) {
  const HermiteBeam beam(case_beam(elements));
  const auto& p = beam.properties();
  std::vector<double> exact;
  for (int k = 0; k < 3; ++k) {
    exact.push_back(clamped_free_hz(p, p.length - theta, k));
    exact.push_back(clamped_free_hz(p, theta, k));
  }
  std::sort(exact.begin(), exact.end());
  const test::DenseModes m = test::clamped_modes(beam, theta);
  double hi = -1e300, lo = 1e300;
  for (int k = 0; k < 4; ++k) {
    const double rel = (m.hz(k) - exact[k]) / exact[k];
    hi = std::max(hi, rel);
    lo = std::min(lo, rel);
  }
  return {hi, lo};
}

TEST(HermiteBeam, ClampedFrequenciesOnANodeMatchClosedForms) {
  const double le = 0.53 / 30;
  for (int node : {9, 12, 15}) {  // θ = 0.159, 0.212 (grid points of the default grid), L/2
    const auto [hi, lo] = frequency_deviation(30, node * le);
    EXPECT_LT(std::max(std::abs(hi), std::abs(lo)), 1e-4) << "node " << node;
  }
}

TEST(HermiteBeam, ClampedFrequenciesInsideAnElementAreStifferWithinThreePercent) {
  for (double theta = 0.15; theta <= 0.25 + 1e-12; theta += 0.0025) {
    const auto [hi, lo] = frequency_deviation(30, theta);
    EXPECT_GT(lo, -1e-6) << "theta " << theta;  // discrete model is never softer
    EXPECT_LT(hi, 0.03) << "theta " << theta;
  }
}

TEST(HermiteBeam, ClampedFrequencyGapShrinksUnderMeshRefinement) {
  for (double theta : {0.16, 0.20, 0.24}) {
    const double coarse = frequency_deviation(30, theta).first;
    const double fine = frequency_deviation(300, theta).first;
    EXPECT_LT(fine, 0.0015) << theta;
    EXPECT_LT(fine, 0.2 * coarse) << theta;
  }
}

TEST(HermiteBeam, StaticTipDeflectionOnANodeIsExact) {
  const HermiteBeam beam(case_beam());
  const auto& p = beam.properties();
  for (int node : {9, 12, 20}) {
    const double theta = node * beam.element_length(), ell = p.length - theta;
    const double exact = std::pow(ell, 3) / (3 * p.youngs_modulus * p.inertia);
    EXPECT_NEAR(test::static_tip_deflection(beam, theta), exact, 1e-9 * exact) << node;
  }
}

TEST(HermiteBeam, StaticTipDeflectionInsideAnElementIsStifferAndConverges) {
  const double theta = 0.20, ell = 0.53 - theta;
  const BeamProperties p = case_beam();
  const double exact = std::pow(ell, 3) / (3 * p.youngs_modulus * p.inertia);
  double previous = 1.0;
  for (int ne : {30, 60, 120, 240}) {
    const double gap =
        (exact - test::static_tip_deflection(HermiteBeam(case_beam(ne)), theta)) / exact;
    EXPECT_GT(gap, 0.0) << ne;
    if (ne == 30) {
      EXPECT_NEAR(gap, 0.012, 0.004);
    }
    EXPECT_LT(gap, previous) << ne;
    previous = gap;
  }
}

}  // namespace
}  // namespace gmp
