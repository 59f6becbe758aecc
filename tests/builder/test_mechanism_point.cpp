// GMP at one θ point of a mechanism (builder/mechanism_point.hpp), against independent
// computations: the stiffness derivative and ρ,θθθ against central differences and a closed form,
// the analytic mode sensitivities against central differences of modes solved independently at
// θ ± h (a dense generalized eigensolver on the null-space basis), the projection's identities.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "builder/mechanism_point.hpp"
#include "builder/refinement.hpp"
#include "builder/veering.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"

namespace gmp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string input(const std::string& name) {
  return std::string(GMP_SOURCE_DIR) + "/inputs/" + name;
}

/// The raw modes of a point by a dense solver on Zᵀ K Z, Zᵀ M Z (independent of SLEPc), with the
/// static responses the mode set needs.
RawModes dense_raw_modes(const PointModel& p, int nev, const ModeSetOptions& o) {
  const Model::Sparse& Z = p.null_space.Z;
  const MatrixXd Kz = MatrixXd(Z.transpose() * p.K * Z), Mz = MatrixXd(Z.transpose() * p.M * Z);
  const Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(Kz, Mz);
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

TEST(MechanismPoint, StiffnessDerivativeMatchesCentralDifferencesOfTheTangent) {
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  VectorXd z;
  m.initial_pose(z);
  const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, 0.7), z);
  // At the rigid configuration (the rod turned and moved) and at a deformed one.
  VectorXd q_def = r.q;
  for (int i = 0; i < q_def.size(); ++i) q_def(i) += 1e-3 * std::sin(3.0 * i);
  for (const VectorXd& q : {r.q, q_def}) {
    Model::Sparse dK, Kp, Km;
    m.stiffness_derivative(q, r.q_theta, dK);
    const double h = 1e-6;
    m.stiffness(q + h * r.q_theta, Kp);
    m.stiffness(q - h * r.q_theta, Km);
    const MatrixXd fd = MatrixXd(Kp - Km) / (2 * h);
    const double err = (MatrixXd(dK) - fd).cwiseAbs().maxCoeff(), size = fd.cwiseAbs().maxCoeff();
    std::printf("  |dK - central difference| / |dK| = %.2e\n", err / size);
    EXPECT_GT(size, 0.0) << "the rod's tangent turns with the crank";
    EXPECT_LT(err / size, 1e-6);
  }
}

TEST(MechanismPoint, ThirdDerivativeOfTheRigidConfigurationMatchesTheSliderCrankClosedForm) {
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  const double L1 = 0.15, L2 = 0.30;
  const int xB = m.body_dof("block");
  auto x2 = [&](long double th) {  // closed form of x_B''(θ)
    const long double s = std::sin(th), c = std::cos(th), D = std::sqrt(L2 * L2 - L1 * L1 * s * s);
    return -L1 * c - L1 * L1 * (c * c - s * s) / D - std::pow(L1, 4) * s * s * c * c / (D * D * D);
  };
  VectorXd z;
  m.initial_pose(z);
  double worst = 0, size = 0;
  for (int i = 0; i < 16; ++i) {
    const double th = 2 * M_PI * (i + 0.3) / 16;
    const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, th), z);
    z = r.z;
    const long double h = 1e-4L;
    const double x3 = static_cast<double>(
        (-x2(th + 2 * h) + 8 * x2(th + h) - 8 * x2(th - h) + x2(th - 2 * h)) / (12 * h));
    worst = std::max(worst, std::abs(r.q_theta3(xB) - x3));
    size = std::max(size, std::abs(x3));
  }
  std::printf("  max |x_B''' - closed form| = %.2e m (max |x_B'''| %.3f m)\n", worst, size);
  EXPECT_LT(worst, 1e-9 * size);
}

/// Column j of b, signed to agree with a (the eigensolver's sign is arbitrary).
VectorXd aligned(const Model::Sparse& M, const VectorXd& a, VectorXd b) {
  if (a.dot(M * b) < 0) b = -b;
  return b;
}

void check_sensitivities(const MechanismSpec& spec, double theta, const ModeSetOptions& o,
                         double tol, double h = 1e-4) {
  const std::string file = spec.path;
  const Mechanism m(spec);
  VectorXd z;
  m.initial_pose(z);
  const int nev =
      eigenpairs_needed(o, static_cast<int>(linearize_at(m, theta, z).null_space.Z.cols()));
  auto modes_at = [&](double th, PointModel* pm) {
    *pm = linearize_at(m, th, z);
    return gmp_modes(m, *pm, dense_raw_modes(*pm, nev, o), o);
  };
  PointModel p, pp, pm;
  const PointModes c = modes_at(theta, &p);
  // On the crank h = 1e-4 sits at the floor of the central difference: its truncation (∝ h²,
  // 1.8e-5 at h = 1e-3) meets the eigensolver's round-off (∝ 1/h, 5e-6 at h = 1e-6) near 1e-7.
  const PointModes a = modes_at(theta + h, &pp), b = modes_at(theta - h, &pm);
  double worst = 0.0;
  for (int j = 0; j < c.psi.cols(); ++j) {
    const VectorXd plus = aligned(p.M, c.psi.col(j), a.psi.col(j));
    const VectorXd minus = aligned(p.M, c.psi.col(j), b.psi.col(j));
    const VectorXd fd = (plus - minus) / (2 * h);
    const double err =
        (c.psi_theta[0].col(j) - fd).norm() / std::max(fd.norm(), c.psi.col(j).norm());
    std::printf("  %s theta %.4f: mode %d, |psi_theta - central difference| / |psi| = %.2e\n",
                file.c_str(), theta, j + 1, err);
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, tol);
  // The modes satisfy the held constraints, and their derivatives the differentiated ones.
  EXPECT_LT((p.B * c.psi).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((p.B * c.psi_theta[0] + p.dB[0] * c.psi).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(MechanismPoint, SliderCrankModeSensitivitiesMatchCentralDifferences) {
  ModeSetOptions o;
  o.eigenmodes = 4;
  o.inertial_static = true;
  for (double th : {0.4, 2.0, 4.5})
    check_sensitivities(read_mechanism(input("slider_crank.toml")), th, o, 1e-6);
}

// The slider beam as a mechanism: its lowest eigenmodes alternate between the part beyond the
// guide, which the tip load excites and the tip output sees, and the part behind it, which neither
// does (the guide clamps the beam). With participation the kept modes are the loaded part's: their
// frequencies are the clamped–free closed forms of the length L − θ (within 3 %: the guide inside
// an element stiffens a little, as in the slider beam's own tests), the plain lowest two include
// the other part's first mode (the closed form of the length θ), and the selected modes'
// sensitivities match central differences.
TEST(MechanismPoint, ASlidingCoordinatesBreaksAreTheBeamsElementNodesAndTheGridSplitsThere) {
  // The slider beam: 30 elements over L = 0.53 m, so the 29 inner nodes k L / 30.
  const std::vector<double> breaks =
      Mechanism(read_mechanism(input("slider_beam_2eig.toml"))).rigid_coordinates()[0].breaks;
  ASSERT_EQ(breaks.size(), 29u);
  for (int k = 1; k <= 29; ++k) EXPECT_NEAR(breaks[k - 1], 0.53 * k / 30, 1e-15);
  EXPECT_TRUE(
      Mechanism(read_mechanism(input("slider_crank.toml"))).rigid_coordinates()[0].breaks.empty());
  // On [0, 1] by 0.25, breaks at 0.5 (a grid point, which goes), 0.6 (none near) and 1.0 (the end:
  // not inside); a spacing of 0.01.
  int pairs = -1;
  const std::vector<double> x =
      split_at_breaks({0.0, 0.25, 0.5, 0.75, 1.0}, {0.5, 0.6, 1.0}, 0.01, &pairs);
  EXPECT_EQ(pairs, 2);
  const std::vector<double> expected = {0.0,        0.25,       0.5 - 1e-7, 0.5 + 1e-7,
                                        0.6 - 1e-7, 0.6 + 1e-7, 0.75,       1.0};
  ASSERT_EQ(x.size(), expected.size());
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], expected[i], 1e-16) << i;
}

TEST(MechanismPoint, ParticipationKeepsTheSliderBeamsLoadedModes) {
  const MechanismSpec spec = read_mechanism(input("slider_beam_2eig.toml"));
  const Mechanism m(spec);
  const VectorXd z = [&] {
    VectorXd z0;
    m.initial_pose(z0);
    return z0;
  }();
  const BeamProperties& beam = spec.bodies.front().material;
  const double L = beam.length,
               c = std::sqrt(beam.youngs_modulus * beam.inertia / (beam.density * beam.area));
  auto clamped_free = [&](double beta, double l) { return beta * beta / (2 * M_PI * l * l) * c; };
  const double b1 = 1.8751040687, b2 = 4.6940911330;  // the roots of cos β cosh β = −1
  ASSERT_EQ(spec.bodies.front().name, "beam");
  ASSERT_DOUBLE_EQ(L, 0.53);
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.participation_min = 0.01;
  ModeSetOptions plain = o;
  plain.participation_min = 0.0;
  for (double th : {0.16, 0.2, 0.24}) {
    const PointModel p = linearize_at(m, th, z);
    const int nev = eigenpairs_needed(o, static_cast<int>(p.null_space.Z.cols()));
    ASSERT_EQ(nev, 6);
    const RawModes raw = dense_raw_modes(p, nev, o);
    const VectorXd part = participation(m, p, raw);
    const PointModes kept = point_modes(p, raw, o, &part), lowest = point_modes(p, raw, plain);
    auto hz = [&](const PointModes& s, int j) {
      return std::sqrt(s.psi.col(j).dot(p.K * s.psi.col(j)) /
                       s.psi.col(j).dot(p.M * s.psi.col(j))) /
             (2 * M_PI);
    };
    std::printf(
        "  theta %.2f: kept %.1f, %.1f Hz (loaded part %.1f, %.1f); lowest %.1f, %.1f Hz (other "
        "part %.1f)\n",
        th, hz(kept, 0), hz(kept, 1), clamped_free(b1, L - th), clamped_free(b2, L - th),
        hz(lowest, 0), hz(lowest, 1), clamped_free(b1, th));
    EXPECT_NEAR(hz(kept, 0) / clamped_free(b1, L - th), 1.0, 0.03);
    EXPECT_NEAR(hz(kept, 1) / clamped_free(b2, L - th), 1.0, 0.03);
    EXPECT_NEAR(hz(lowest, 1) / clamped_free(b1, th), 1.0, 0.03)
        << "the plain second mode is the other part's first";
    EXPECT_LT(part(1), 1e-3) << "the other part's first mode";
    EXPECT_GT(part(0), 0.1);
    EXPECT_GT(part(2), 0.1);
  }
  // The slider's modes turn on the scale of an element (17.7 mm), not of a radian. Measured
  // |ψ,θ − central difference| / |ψ| of the two modes: h = 1e-4 m 2.5e-4, 1.9e-4; 3e-5 m 2.2e-5,
  // 1.7e-5 (the h² order); 1e-5 m 1.7e-6, 1.9e-6; below, the round-off floor (3.5e-6 at 3e-6 m).
  check_sensitivities(spec, 0.2, o, 5e-6, 1e-5);
  // With the tip load's static mode (M-orthogonal to the eigenmodes, mass-normalized). Near the
  // range's end that mode is the small rest of the tip's static deflection after its eigenmode
  // parts, and it turns fast with θ (MAC 0.887 between neighbours 1 mm apart): at θ = 0.2475 the
  // central difference converges at h² to the analytic derivative (measured h = 1e-4 7.7e-2,
  // 3e-5 7.0e-3, 1e-5 7.8e-4, 3e-6 7.0e-5, 1e-6 7.8e-6).
  ModeSetOptions ot = o;
  ot.static_loads = {0};
  for (double th : {0.1675, 0.2}) check_sensitivities(spec, th, ot, 1e-5, 1e-5);
  check_sensitivities(spec, 0.2475, ot, 2e-5, 1e-6);
}

TEST(MechanismPoint, TheSliderBeamsVeeringPairIsTurnedSoThatTheModeSetStaysContinuous) {
  // Near θ = 0.1515 m the loaded part's second mode and the first mode behind the guide (coupled
  // through the element holding the guide) veer: their plain eigenvectors swap character within
  // a few tenths of a millimetre. Kept among plain eigenvectors by participation, the set's second
  // mode jumps (MAC with its neighbour below 0.5 somewhere on 81 points of [0.149, 0.157]); with
  // the pair turned (builder/veering.hpp) every neighbour's MAC stays above 0.99, and the turned
  // vectors' analytic sensitivities match central differences of the same construction.
  const MechanismSpec spec = read_mechanism(input("slider_beam_2eig.toml"));
  const Mechanism m(spec);
  VectorXd z;
  m.initial_pose(z);
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.participation_min = 0.01;
  auto sets = [&](double th, PointModes* turned, PointModes* plain) {
    const PointModel p = linearize_at(m, th, z);
    const RawModes raw =
        dense_raw_modes(p, eigenpairs_needed(o, static_cast<int>(p.null_space.Z.cols())), o);
    *turned = gmp_modes(m, p, raw, o);
    const VectorXd part = participation(m, p, raw);
    *plain = point_modes(p, raw, o, &part);
    return p.M;
  };
  double worst_turned = 1, worst_plain = 1;
  PointModes prev_t, prev_p;
  for (int k = 0; k <= 80; ++k) {
    PointModes t, pl;
    const Model::Sparse M = sets(0.149 + 0.008 * k / 80, &t, &pl);
    if (k > 0)
      for (int j = 0; j < 2; ++j) {
        auto mac = [&](const VectorXd& a, const VectorXd& b) {
          const double ab = a.dot(M * b);
          return ab * ab / (a.dot(M * a) * b.dot(M * b));
        };
        worst_turned = std::min(worst_turned, mac(prev_t.psi.col(j), t.psi.col(j)));
        worst_plain = std::min(worst_plain, mac(prev_p.psi.col(j), pl.psi.col(j)));
      }
    prev_t = t;
    prev_p = pl;
  }
  std::printf("  least MAC between neighbours on [0.149, 0.157]: turned %.6f, plain %.6f\n",
              worst_turned, worst_plain);
  EXPECT_GT(worst_turned, 0.99);
  EXPECT_LT(worst_plain, 0.5)
      << "the plain set no longer jumps here: the test does not see the veering";
  // Turned fully at 0.1505 and 0.1515 m; at 0.1553 m the blends in |β*| and in κ are part way
  // (w = 0.17): their slopes enter. There w falls from 1 to 0 within 2 mm, and the central
  // difference's truncation dominates down to h = 1e-6 m (measured at 0.1575 m with the former
  // windows: h = 3e-5 9.7e-4, 1e-5 1.1e-4, 3e-6 9.5e-6, 1e-6 6.8e-7: the h² order; at 1e-6 the
  // eigensolver's round-off reaches 5e-6 on the first mode).
  for (double th : {0.1505, 0.1515, 0.1553}) {
    const PointModel p = linearize_at(m, th, z);
    RawModes raw = dense_raw_modes(p, 6, o);
    const Veering v = rotate_veering_pairs(p, raw);
    ASSERT_GE(v.pair_of[1], 0) << "theta " << th << ": the veering pair is not turned";
    const VeeringPair& vp = v.pairs[v.pair_of[1]];
    EXPECT_EQ(vp.i, 1);
    EXPECT_TRUE(th < 0.152 ? vp.weight == 1.0 : vp.weight > 0.1 && vp.weight < 0.9)
        << th << ": w = " << vp.weight;
    check_sensitivities(spec, th, o, 1e-5, th < 0.152 ? 1e-5 : 1e-6);
  }
}

TEST(MechanismPoint, ATurnedPairsDerivativeHoldsInsideItsBlends) {
  // The crank's fourth and fifth eigenmodes (2871 and 3265 Hz) are both seen by the two inertial
  // loads (P's minor eigenvalue over its trace m = 0.03 … 0.16) and turning them would leave a
  // coupling κ ≈ 0.07 between them, so the default options leave them plain. With the blends in m
  // and κ widened to [0, 0.3] (and in |β*| to [0.05, 0.5]) they are turned part way, and both
  // turned vectors' derivatives, with the slopes of all three blends, match central differences of
  // the same rotation.
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  VectorXd z;
  m.initial_pose(z);
  VeeringOptions vo;
  vo.minor_lo = 0.0;
  vo.minor_hi = 0.3;
  vo.coupling_lo = 0.0;
  vo.coupling_hi = 0.3;
  vo.blend_lo = 0.05;
  vo.blend_hi = 0.5;
  ModeSetOptions o;
  o.eigenmodes = 5;
  auto turned = [&](double th, PointModel* p, VeeringPair* pair) {
    *p = linearize_at(m, th, z);
    RawModes raw = dense_raw_modes(*p, 8, o);
    const Veering v = rotate_veering_pairs(*p, raw, vo);
    if (v.pair_of[3] < 0) return MatrixXd();
    *pair = v.pairs[v.pair_of[3]];
    return MatrixXd(raw.phi.middleCols(3, 2));
  };
  int blended = 0;
  for (double th : {0.1, 2.95, 6.08}) {
    PointModel p, pp, pm;
    VeeringPair vp, vpp, vpm;
    const MatrixXd c = turned(th, &p, &vp);
    ASSERT_EQ(c.cols(), 2) << "theta " << th << ": the pair is not turned";
    EXPECT_EQ(vp.i, 3);
    blended += vp.w_beta > 0.05 && vp.w_beta < 0.95 && vp.w_minor > 0.05 && vp.w_minor < 0.95 &&
               vp.w_coupling > 0.05 && vp.w_coupling < 0.95;
    const double h = 1e-5;
    const MatrixXd a = turned(th + h, &pp, &vpp), b = turned(th - h, &pm, &vpm);
    ASSERT_EQ(a.cols(), 2);
    ASSERT_EQ(b.cols(), 2);
    const MatrixXd d = veering_pair_derivatives(p, vp);
    for (int j = 0; j < 2; ++j) {
      const VectorXd fd =
          (aligned(p.M, c.col(j), a.col(j)) - aligned(p.M, c.col(j), b.col(j))) / (2 * h);
      const double err = (d.col(j) - fd).norm() / std::max(fd.norm(), c.col(j).norm());
      std::printf(
          "  crank theta %.2f: w_beta %.3f, w_minor %.3f, w_coupling %.3f; turned vector %d: "
          "|derivative - central difference| / |psi| = %.2e\n",
          th, vp.w_beta, vp.w_minor, vp.w_coupling, j + 1, err);
      EXPECT_LT(err, 1e-6);
    }
  }
  EXPECT_GT(blended, 0) << "no point lies inside the blend in m";
}

VectorXd initial_pose(const Model& m) {
  VectorXd z;
  m.initial_pose(z);
  return z;
}

/// The slider-crank with gravity, a force on the block (a piston: it compresses the rod) and a
/// moment on the rod (it turns with the rod's slope: a generalized force that depends on q).
MechanismSpec loaded_crank() {
  std::ifstream f(input("slider_crank.toml"));
  std::ostringstream text;
  text << f.rdbuf()
       << "\n[model]\ngravity = [0.0, -9.81]\n\n[[loads]]\nname = \"piston\"\ntype = "
          "\"force\"\nframe = \"block\"\n"
          "force = [-30.0, 0.0]\n\n[[loads]]\nname = \"twist\"\ntype = \"moment\"\nframe = "
          "\"rod@0.07\"\nmoment = 2.0\n";
  return parse_mechanism(text.str(), "loaded_crank.toml");
}

TEST(MechanismPoint, LoadStaticModesHaveExactSensitivities) {
  // The paper's static modes for the three loads (0 gravity, 1 piston, 2 twist), after two eigenmodes
  // and the inertial modes, against central differences of modes solved at θ ± h.
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.inertial_static = true;
  o.stress_stiffening = true;
  o.static_loads = {2, 0, 1};
  for (double th : {0.4, 2.0, 4.5}) check_sensitivities(loaded_crank(), th, o, 1e-6);
}

TEST(MechanismPoint, ALoadsStaticModeMakesItsStaticResponseExact) {
  // What the paper's static modes are for: the reduced static response to a load in their span,
  // Ψ (ΨᵀKΨ)⁻¹ Ψᵀ f, is the full model's linear static response to it (with the joints held, by
  // the dense solve on the null space), whatever else the set holds; with eigenmodes alone it is not.
  const MechanismSpec spec = loaded_crank();
  const Mechanism m(spec);
  const PointModel p = linearize_at(m, 1.3, initial_pose(m));
  const Model::Sparse& Z = p.null_space.Z;
  const MatrixXd Kz = MatrixXd(Z.transpose() * p.K * Z);
  for (int k = 0; k < 3; ++k) {
    const VectorXd exact = Z * Kz.ldlt().solve(VectorXd(Z.transpose() * p.load_f.col(k)));
    for (bool with : {false, true}) {
      ModeSetOptions o;
      o.eigenmodes = 2;
      o.stress_stiffening = false;
      if (with) o.static_loads = {k};
      const PointModes modes = point_modes(p, dense_raw_modes(p, 3, o), o);
      const MatrixXd Kr = modes.psi.transpose() * (p.K * modes.psi);
      const VectorXd x = modes.psi * Kr.ldlt().solve(modes.psi.transpose() * p.load_f.col(k));
      const double err = (x - exact).norm() / exact.norm();
      std::printf(
          "  load %d, %s its static mode: |reduced - full static response| / |full| = %.2e\n", k,
          with ? "with" : "without", err);
      if (with) {
        EXPECT_LT(err, 1e-10) << "load " << k;
      } else {
        EXPECT_GT(err, 1e-3) << "load " << k
                             << ": two eigenmodes already hold it, so the test shows nothing";
      }
    }
  }
}

/// The slider-crank's default mode set: 2 eigenmodes and the inertial static modes.
ModeSetOptions two_eigenmodes_and_inertial() {
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.inertial_static = true;
  return o;
}

TEST(MechanismPoint, AFixedBasisIsAdmissibleEverywhereAndItsSensitivityIsExact) {
  // The crank's modes at φ1 = 0.3 (2 eigenmodes + 2 inertial) kept for other configurations,
  // carried by the bodies' rotations (basis = "fixed") or not (frozen). At the reference they are
  // the modes themselves; elsewhere they satisfy the held joints (the projection), and Ψ,θ from
  // the differentiated projection and rotation matches central differences of the whole
  // construction (measured 1e-9).
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  const VectorXd z = initial_pose(m);
  const ModeSetOptions o = two_eigenmodes_and_inertial();
  const PointModel ref = linearize_at(m, 0.3, z);
  const RawModes raw_ref = dense_raw_modes(ref, 4, o);
  const MatrixXd psi_ref = point_modes(ref, raw_ref, o).psi;
  for (bool turn : {true, false}) {
    const PointModes same = fixed_basis_modes(m, ref, raw_ref, o, psi_ref, ref.rho.z, turn);
    EXPECT_LT((same.psi - psi_ref).cwiseAbs().maxCoeff(), 1e-12 * psi_ref.cwiseAbs().maxCoeff());
    for (double theta : {1.2, 4.0}) {
      auto at = [&](double th, PointModel* pm) {
        *pm = linearize_at(m, th, z);
        return fixed_basis_modes(m, *pm, dense_raw_modes(*pm, 4, o), o, psi_ref, ref.rho.z, turn);
      };
      PointModel p, pp, pm;
      const PointModes c = at(theta, &p), a = at(theta + 1e-5, &pp), b = at(theta - 1e-5, &pm);
      const MatrixXd fd = (a.psi - b.psi) / 2e-5;
      const double err = (c.psi_theta[0] - fd).norm() / std::max(fd.norm(), c.psi.norm());
      std::printf(
          "  fixed basis (%s) at theta %.1f: |psi_theta - central difference| / |.| = %.2e\n",
          turn ? "turned" : "frozen", theta, err);
      EXPECT_LT(err, 1e-7);
      EXPECT_LT((p.B * c.psi).cwiseAbs().maxCoeff(), 1e-10 * c.psi.cwiseAbs().maxCoeff());
      if (!turn) {
        // With the crank held, the crank tip A is fixed and the block B slides along x whatever
        // φ1: the held joints do not change in the world frame, so frozen modes are admissible
        // as they are (and wrong once the rod has turned: docs/validation.md, "GMP against a fixed basis").
        EXPECT_LT((c.psi - psi_ref).cwiseAbs().maxCoeff(), 1e-12 * psi_ref.cwiseAbs().maxCoeff());
        EXPECT_LT(c.psi_theta[0].cwiseAbs().maxCoeff(), 1e-9 * psi_ref.cwiseAbs().maxCoeff());
      }
    }
  }
}

/// The full model's nonlinear static solution with θ and the joints held, under the constant load
/// f: Newton on [f_int(q) + Bᵀλ − f; the held constraints' change from ρ] from q = ρ + u0.
VectorXd held_static_solution(const Model& m, const PointModel& p, const VectorXd& f,
                              const VectorXd& u0) {
  const int n = m.n_dof(), mc = m.n_constraints(), nb = static_cast<int>(p.null_space.rows.size());
  const std::vector<RigidCoordinate> coords = m.rigid_coordinates();
  VectorXd phi0;
  m.constraints(0.0, p.rho.q, phi0);
  VectorXd q = p.rho.q + u0, lambda = VectorXd::Zero(nb);
  for (int it = 0; it < 30; ++it) {
    VectorXd fi, phi, lfull = VectorXd::Zero(mc);
    m.internal_force(q, fi);
    m.constraints(0.0, q, phi);
    Model::Sparse K, Bq, Hs(n, n);
    m.stiffness(q, K);
    const Model::Sparse held = held_constraint_jacobian(m, q);
    MatrixXd J = MatrixXd::Zero(n + nb, n + nb);
    VectorXd R(n + nb);
    const MatrixXd Bd(held);
    for (int r = 0; r < nb; ++r) {
      const int k = p.null_space.rows[r];
      J.block(n + r, 0, 1, n) = Bd.row(k);
      J.block(0, n + r, n, 1) = Bd.row(k).transpose();
      if (k < mc) {
        lfull(k) = lambda(r);
        R(n + r) = phi(k) - phi0(k);
      } else {  // a held free coordinate
        int dof = -1;
        for (const RigidCoordinate& c : coords)
          if (!c.imposed && c.dof >= 0) dof = c.dof;
        R(n + r) = q(dof) - p.rho.q(dof);
      }
    }
    m.add_constraint_hessian(0.0, q, lfull, Hs);
    J.topLeftCorner(n, n) = MatrixXd(K) + MatrixXd(Hs);
    R.head(n) = fi + J.block(0, n, n, nb) * lambda - f;
    const VectorXd dx = J.fullPivLu().solve(-R);
    q += dx.head(n);
    lambda += dx.tail(nb);
    if (dx.head(n).lpNorm<Eigen::Infinity>() < 1e-15 * (1.0 + q.lpNorm<Eigen::Infinity>())) break;
  }
  return q;
}

TEST(MechanismPoint, SecondOrderOutputsFollowTheNonlinearStaticSolutionToThirdOrder) {
  // Under the load f = K Ψ d ε, whose linear response is Ψ d ε, the nonlinear static solution (θ
  // and the joints held) is q = ρ + Ψ d ε + ½ X[d, d] ε² + O(ε³) (the modal derivatives of
  // builder/mechanism_point.hpp). So the outputs with ½ ε² dᵀ Y2 d err by O(ε³) against it, and
  // the linearized ones by O(ε²): the order of each, from three ε halving, on the crank's w_mid and
  // x_B and the spin-up's tip_u (the foreshortening) and tip_w. Measured at the smallest ε, linear /
  // second order: w_mid 2.7e-6 / 8.9e-9, x_B 3.4e-6 / 2.6e-8, tip_u 6.0e-8 / 1.2e-15.
  for (const char* file : {"slider_crank.toml", "spin_up.toml"}) {
    const Mechanism m(read_mechanism(input(file)));
    ModeSetOptions o;
    o.eigenmodes = 2;
    o.stress_stiffening = false;
    const PointModel p = linearize_at(m, 0.8, initial_pose(m));
    const PointModes modes = point_modes(p, dense_raw_modes(p, 3, o), o);
    const MechanismRecord r = project_point(m, p, modes, true);
    const VectorXd d = (VectorXd(2) << 1.0, 0.6).finished();
    const VectorXd u = modes.psi * d;
    const double base = 2e-3 / u.lpNorm<Eigen::Infinity>();  // the largest DOF moves 2 mm (or rad)
    const std::vector<OutputInfo> info = m.output_info();
    const int n_out = static_cast<int>(info.size());
    std::vector<VectorXd> e1, e2;
    for (double scale : {1.0, 0.5, 0.25}) {
      const double eps = base * scale;
      const VectorXd q = held_static_solution(m, p, eps * (p.K * u), eps * u);
      VectorXd y(n_out);
      m.outputs(0.0, q, VectorXd::Zero(m.n_dof()), VectorXd::Zero(m.n_constraints()), y.data());
      VectorXd a(n_out), b(n_out);
      for (int k = 0; k < n_out; ++k) {
        Eigen::Matrix2d Y2k;
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) Y2k(i, j) = r.Y2(k, i * 2 + j);
        const double lin = r.y0(k) + eps * r.Y.row(k).dot(d);
        a(k) = std::abs(y(k) - lin);
        b(k) = std::abs(y(k) - lin - 0.5 * eps * eps * d.dot(Y2k * d));
      }
      e1.push_back(a);
      e2.push_back(b);
    }
    for (int k = 0; k < n_out; ++k) {
      if (info[k].depends != OutputInfo::Depends::configuration) continue;
      const double o1 = std::log2(e1[1](k) / e1[2](k)), o2 = std::log2(e2[1](k) / e2[2](k));
      std::printf("  %s %-6s linear: error %.2e (order %.2f); second order: %.2e (order %.2f)\n",
                  file, info[k].name.c_str(), e1[2](k), o1, e2[2](k), o2);
      // An output linear in q near ρ (the spin-up's tip_w, in the hub's frame) has no second order
      // to capture: its linearization is already third order, and stays so.
      EXPECT_GT(o2, 2.8) << file << " " << info[k].name;
      if (o1 < 2.5) {
        EXPECT_LT(e2[2](k), 0.01 * e1[2](k)) << file << " " << info[k].name;
      }
    }
  }
}

TEST(MechanismPoint, TheProjectionHoldsItsIdentities) {
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  const VectorXd z = initial_pose(m);
  const ModeSetOptions o = two_eigenmodes_and_inertial();
  const PointModel p = linearize_at(m, 1.1, z);
  const PointModes modes = point_modes(p, dense_raw_modes(p, 4, o), o);
  const MechanismRecord r = project_point(m, p, modes);
  // Eigenmodes: unit modal mass, ω² on the diagonal of K_δδ; the first is the rod's first bending
  // mode, near the pinned-pinned 203 Hz (the block and the crank's tip make the ends pins).
  EXPECT_NEAR(r.M(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(r.M(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(std::sqrt(r.K(0, 0)) / (2 * M_PI), modes.frequency_hz(0),
              1e-9 * modes.frequency_hz(0));
  EXPECT_NEAR(modes.frequency_hz(0), 203.2, 2.0);
  // The inertial modes are M-orthonormal to the rest.
  EXPECT_LT((r.M - MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff(), 1e-10);
  // m0 = |ρ,θ|²_M: the block's x_B'² m_B plus the rod's rigid kinetic energy (nonzero).
  EXPECT_GT(r.m0(0, 0), 0.075552 * std::pow(p.rho.q1(m.body_dof("block")), 2));
  // The outputs at ρ: no chord deflection, x_B on the closed loop, and x_B's row is Ψ's; φ1 is θ
  // itself, which the runtime forms (as the torque, from the θ equation).
  EXPECT_EQ(r.y0(0), 0.0);
  EXPECT_NEAR(r.y0(1), 0.0, 1e-12);
  EXPECT_NEAR(r.y0(2), p.rho.q(m.body_dof("block")), 1e-14);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(r.Y(2, j), modes.psi(m.body_dof("block"), j), 1e-9);
  EXPECT_EQ(r.Y(3, 0), 0.0) << "the drive torque is no configuration output";
}

TEST(MechanismPoint, ARigidMotionCausesNoGeometricStiffness) {
  // The stress increment of a rigid rotation is zero at the undeformed configuration, and so is
  // its geometric stiffness.
  const Mechanism m(read_mechanism(input("spin_up.toml")));
  VectorXd z;
  m.initial_pose(z);
  const RigidConfiguration r = rigid_configuration(m, VectorXd::Constant(1, 0.8), z);
  Model::Sparse Kg, K;
  m.geometric_stiffness(r.q, r.q_theta, Kg);
  m.stiffness(r.q, K);
  EXPECT_LT(MatrixXd(Kg).cwiseAbs().maxCoeff(), 1e-12 * MatrixXd(K).cwiseAbs().maxCoeff());
}

TEST(MechanismPoint, TheSpinningArmsStiffeningMatchesTheExactModesSouthwellCoefficient) {
  // The spin-up's beam (L = 10 m, ρA = 1.2 kg/m, clamped at the hub): a unit θ̇² loads it with the
  // centrifugal force, whose axial force is N(x) = ρA (L² − x²)/2 per (rad/s)². The geometric
  // stiffness it gives the first bending mode, relative to its modal mass, is the Southwell
  // coefficient ∫ N φ'² dx / ∫ ρA φ² dx of the exact clamped-free mode φ (≈ 1.193), computed here
  // by quadrature of the closed-form mode; the builder's Kg2(0, 0) with the FE mode (unit modal
  // mass) must match it (measured: 2.3e-8 relative with 8 elements) with prestress = "stress".
  // With the whole dK[u] (prestress = "tangent") it gains the displacement part of the bending
  // energy: the beam's bending strain κ = (r' × r'')/|r'|² changes with the stretch u,
  // κ_{φ,u} = −(u' φ')', so K_u(φ, φ) = 2 EI ∫ φ'' κ_{φ,u} with u' = N/EA, which per modal mass is
  // (2I/A) ∫ [x φ' φ'' − ½ (L² − x²) φ''²] dx / ∫ φ² dx (I/A = 5e-4 m², −3.6e-5 of the Southwell
  // coefficient).
  const double L = 10.0, beta = 1.8751040687119611 / L;
  const double sigma =
      (std::cosh(beta * L) + std::cos(beta * L)) / (std::sinh(beta * L) + std::sin(beta * L));
  auto dphi = [&](double x) {
    return beta * (std::sinh(beta * x) + std::sin(beta * x) -
                   sigma * (std::cosh(beta * x) - std::cos(beta * x)));
  };
  auto ddphi = [&](double x) {
    return beta * beta *
           (std::cosh(beta * x) + std::cos(beta * x) -
            sigma * (std::sinh(beta * x) + std::sin(beta * x)));
  };
  auto phi = [&](double x) {
    return std::cosh(beta * x) - std::cos(beta * x) -
           sigma * (std::sinh(beta * x) - std::sin(beta * x));
  };
  double num = 0, den = 0, bend = 0;
  const int n = 20000;  // Simpson's rule: error ~1e-15 relative
  for (int k = 0; k <= n; ++k) {
    const double x = L * k / n, w = (k == 0 || k == n ? 1 : k % 2 ? 4 : 2) * L / (3.0 * n);
    num += w * 0.5 * (L * L - x * x) * dphi(x) * dphi(x);
    den += w * phi(x) * phi(x);
    bend += w * (x * dphi(x) * ddphi(x) - 0.5 * (L * L - x * x) * ddphi(x) * ddphi(x));
  }
  const double southwell = num / den, I_over_A = 2.0e-7 / 4.0e-4,
               tangent = southwell + 2 * I_over_A * bend / den;
  std::printf(
      "  Southwell coefficient of the exact first mode %.9f, with the bending's displacement part "
      "%.9f\n",
      southwell, tangent);
  EXPECT_NEAR(southwell, 1.193, 1e-3) << "the quadrature of the closed form";

  const Mechanism m(read_mechanism(input("spin_up.toml")));
  VectorXd z;
  m.initial_pose(z);
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.stress_stiffening = true;
  ModeSetOptions os = o;
  os.prestress_tangent = false;
  for (double th : {0.0, 2.5}) {
    const PointModel p = linearize_at(m, th, z);
    const PointModes modes = point_modes(p, dense_raw_modes(p, 3, o), o);
    const MechanismRecord r = project_point(m, p, modes);
    const MechanismRecord rs = project_point(m, p, point_modes(p, dense_raw_modes(p, 3, os), os));
    std::printf(
        "  theta = %.1f: Kg2(0,0) / M(0,0) = %.9f (stress part %.9f), Kg1(0,0) = %.3e, |Kg2 - "
        "Kg2'| = %.1e\n",
        th, r.Kg2(0, 0) / r.M(0, 0), rs.Kg2(0, 0) / rs.M(0, 0), r.Kg1(0, 0),
        (r.Kg2 - r.Kg2.transpose()).norm());
    EXPECT_NEAR(rs.Kg2(0, 0) / rs.M(0, 0), southwell, 1e-6 * southwell) << "theta = " << th;
    EXPECT_NEAR(r.Kg2(0, 0) / r.M(0, 0), tangent, 1e-6 * southwell) << "theta = " << th;
    // A rigid rotation of the whole system: the reduced stiffening does not depend on θ.
    if (th > 0) continue;
    const PointModel p2 = linearize_at(m, 2.5, z);
    const MechanismRecord r2 = project_point(m, p2, point_modes(p2, dense_raw_modes(p2, 3, o), o));
    EXPECT_NEAR(std::abs(r2.Kg2(0, 1)), std::abs(r.Kg2(0, 1)), 1e-9 * r.Kg2(0, 0));
    EXPECT_NEAR(r2.Kg2(1, 1), r.Kg2(1, 1), 1e-9 * r.Kg2(1, 1));
  }
}

}  // namespace
}  // namespace gmp

namespace gmp {
namespace {

TEST(MechanismPoint, ThePrestressForceAndStiffnessFollowTheFullModelToSecondOrder) {
  // The crank with its default mode set (2 eigenmodes + the 2 inertial static modes, so that the
  // prestress u = a u1 + b u2 lies in the span). At q = ρ + ε u, against the model's own elastic
  // force and tangent (Model::internal_force, Model::stiffness at q, not the derivatives the
  // builder projects):
  // - the reduced elastic force at δ with Ψ δ = ε u, K δ + ε Kg δ + ε² P(a, b), errs by O(ε³);
  //   K δ alone by O(ε²);
  // - the eigenmodes' block of the tangent, Ψᵀ K(q) Ψ against K + ε Kg, errs by O(ε²); with the
  //   stress part alone (prestress = "stress") by O(ε): the rod's bending modes carry axial strain.
  // Measured at the smallest ε (the largest DOF moving 5 µm), u = u1: force 2.4e-5 (linear 5.2e-2),
  // tangent 53 (stress part 1.0e3, of K's 1.6e6).
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.inertial_static = true;
  o.stress_stiffening = true;
  ModeSetOptions os = o;
  os.prestress_tangent = false;
  const PointModel p = linearize_at(m, 0.8, initial_pose(m));
  const PointModes modes = point_modes(p, dense_raw_modes(p, 4, o), o);
  const MechanismRecord r = project_point(m, p, modes),
                        rs = project_point(m, p, point_modes(p, dense_raw_modes(p, 4, os), os));
  const MatrixXd& Psi = modes.psi;
  for (const auto& [a, b] : {std::pair{1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
    const VectorXd u = a * modes.prestress.col(0) + b * modes.prestress.col(1);
    const VectorXd du =
        r.M.ldlt().solve(Psi.transpose() * (p.M * u));  // Ψ du = u: the M-projection
    ASSERT_LT((Psi * du - u).norm(), 1e-9 * u.norm()) << "the prestress lies in the span";
    const double base = 2e-5 / u.lpNorm<Eigen::Infinity>();  // the largest DOF moves 20 µm
    const MatrixXd Kg = a * r.Kg1 + b * r.Kg2, Kgs = a * rs.Kg1 + b * rs.Kg2;
    const VectorXd P = a * a * r.prestress_force.row(0).transpose() +
                       a * b * r.prestress_force.row(1).transpose() +
                       b * b * r.prestress_force.row(2).transpose();
    std::vector<double> ef, ef_lin, ek, ek_stress;
    for (double scale : {1.0, 0.5, 0.25}) {
      const double eps = base * scale;
      const VectorXd q = p.rho.q + eps * u, d = eps * du;
      VectorXd f;
      m.internal_force(q, f);
      const VectorXd exact = Psi.transpose() * f;
      ef.push_back((r.K * d + eps * (Kg * d) + eps * eps * P - exact).norm());
      ef_lin.push_back((r.K * d - exact).norm());
      Model::Sparse Kq;
      m.stiffness(q, Kq);
      const MatrixXd KE = (Psi.transpose() * (Kq * Psi)).topLeftCorner(2, 2);
      ek.push_back((r.K.topLeftCorner(2, 2) + eps * Kg.topLeftCorner(2, 2) - KE).norm());
      ek_stress.push_back((rs.K.topLeftCorner(2, 2) + eps * Kgs.topLeftCorner(2, 2) - KE).norm());
    }
    auto order = [](const std::vector<double>& e) { return std::log2(e[1] / e[2]); };
    std::printf(
        "  (a, b) = (%g, %g): force %.2e (order %.2f), linear %.2e (order %.2f); eigenmodes' "
        "tangent %.2e "
        "(order %.2f), stress part alone %.2e (order %.2f)\n",
        a, b, ef[2], order(ef), ef_lin[2], order(ef_lin), ek[2], order(ek), ek_stress[2],
        order(ek_stress));
    EXPECT_GT(order(ef), 2.8) << a << ", " << b;
    EXPECT_LT(ef[2], 0.1 * ef_lin[2]) << a << ", " << b;
    EXPECT_GT(order(ek), 1.8) << a << ", " << b;
    EXPECT_LT(order(ek_stress), 1.2) << "the stress part misses a first-order term";
    EXPECT_LT(ek[2], 0.1 * ek_stress[2]) << a << ", " << b;
  }
}

}  // namespace
}  // namespace gmp

namespace gmp {
namespace {

TEST(MechanismPoint, TheModalPrestressIsTheStrainEnergysTaylorSeriesAlongTheModes) {
  // prestress = "modal": at q = ρ + Ψ d on the crank (2 eigenmodes + 2 inertial static modes),
  // against the model's own elastic force and tangent (Model::internal_force, Model::stiffness at
  // q): the reduced force K d + ½ K3[d, d] + ⅙ K4[d, d, d] errs by O(|d|⁴), without K4 by O(|d|³),
  // and the tangent K + K3[d] + ½ K4[d, d] by O(|d|³). K3 comes from dK exactly, K4 from a
  // difference of dK in q: the orders check both.
  const Mechanism m(read_mechanism(input("slider_crank.toml")));
  ModeSetOptions o;
  o.eigenmodes = 2;
  o.inertial_static = true;
  o.stress_stiffening = true;
  o.prestress_tangent = false;
  o.prestress_modal = true;
  const PointModel p = linearize_at(m, 0.8, initial_pose(m));
  const PointModes modes = point_modes(p, dense_raw_modes(p, 4, o), o);
  const MechanismRecord built = project_point(m, p, modes);
  const MatrixXd& Psi = modes.psi;
  const int nd = static_cast<int>(Psi.cols());
  ASSERT_EQ(built.K3.rows(), nd);
  ASSERT_EQ(built.K4.rows(), nd * nd);
  EXPECT_EQ(built.Kg1.norm() + built.Kg2.norm() + built.prestress_force.norm(), 0.0)
      << "no θ̈, θ̇² prestress beside it";
  MechanismRecord r = built;  // the Taylor series itself, without the condensed stiff directions
  modal_prestress(m, p, Psi, &r, false);
  EXPECT_EQ((r.K3 - built.K3).norm(), 0.0) << "the condensation changes the quartic terms alone";
  // The stiff directions' relaxation softens: it lowers the quartic energy along every direction.
  for (const VectorXd& dir : {VectorXd(VectorXd::Unit(4, 0)), VectorXd(VectorXd::Ones(4))}) {
    VectorXd dd(nd * nd);  // dir ⊗ dir: K4[dir, dir, dir, dir] = ddᵀ K4 dd
    for (int k = 0; k < nd; ++k)
      for (int l = 0; l < nd; ++l) dd(k * nd + l) = dir(k) * dir(l);
    EXPECT_LT(dd.dot(built.K4 * dd), dd.dot(r.K4 * dd));
  }
  auto terms = [&](const VectorXd& d, VectorXd* f3, VectorXd* f4, MatrixXd* k3, MatrixXd* k4) {
    MatrixXd A = MatrixXd::Zero(nd, nd), B = MatrixXd::Zero(nd, nd);
    for (int a = 0; a < nd; ++a)
      for (int i = 0; i < nd; ++i)
        for (int j = 0; j < nd; ++j) {
          A(i, j) += d(a) * r.K3(a, i * nd + j);
          for (int b = 0; b < nd; ++b) B(i, j) += d(a) * d(b) * r.K4(a * nd + b, i * nd + j);
        }
    *f3 = 0.5 * A * d, *f4 = B * d / 6.0, *k3 = A, *k4 = 0.5 * B;
  };
  // Directions: an eigenmode with an inertial mode (bending with stretch), and all four.
  const std::vector<VectorXd> directions = {(VectorXd(4) << 1, 0, 1, 0).finished(),
                                            VectorXd::Ones(4)};
  for (const VectorXd& dir : directions) {
    const double base = 2e-3 / (Psi * dir).lpNorm<Eigen::Infinity>();  // the largest DOF moves 2 mm
    std::vector<double> e4, e3, ek;
    for (double scale : {1.0, 0.5, 0.25}) {
      const VectorXd d = base * scale * dir, q = p.rho.q + Psi * d;
      VectorXd f, f3, f4;
      MatrixXd k3, k4;
      m.internal_force(q, f);
      terms(d, &f3, &f4, &k3, &k4);
      const VectorXd exact = Psi.transpose() * f;
      e4.push_back((r.K * d + f3 + f4 - exact).norm());
      e3.push_back((r.K * d + f3 - exact).norm());
      Model::Sparse Kq;
      m.stiffness(q, Kq);
      ek.push_back((r.K + k3 + k4 - Psi.transpose() * (Kq * Psi)).norm());
    }
    auto order = [](const std::vector<double>& e) { return std::log2(e[1] / e[2]); };
    std::printf(
        "  force with K4 %.2e (order %.2f), without %.2e (order %.2f); tangent %.2e (order %.2f)\n",
        e4[2], order(e4), e3[2], order(e3), ek[2], order(ek));
    EXPECT_GT(order(e4), 3.7);
    EXPECT_GT(order(e3), 2.8);
    EXPECT_GT(order(ek), 2.8);
    EXPECT_LT(e4[2], 0.1 * e3[2]);
  }
}

}  // namespace
}  // namespace gmp
