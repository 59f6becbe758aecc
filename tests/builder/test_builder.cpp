// gmp-build's databases against independent computations: the partition does not change the
// result; the reduced eigenfrequencies equal the full model's loaded-part ones (dense Eigen
// solve here) and the closed forms on nodes; the modes are loaded-part modes, continuous in θ,
// with a correct sensitivity; and failures leave no database.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "common/beam_model.hpp"
#include "common/database_schema.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "tests/support/dense_beam.hpp"
#include "tests/support/exec.hpp"
#include "tests/support/h5_reader.hpp"

namespace gmp {
namespace {

const std::string kDb = GMP_DB_DIR;
const std::string kSrc = GMP_SOURCE_DIR;

std::string db(const std::string& name) { return kDb + "/" + name; }

/// ‖a − b‖ / ‖a‖ over the whole dataset (Frobenius).
double relative_difference(const test::Array& a, const test::Array& b) {
  double diff = 0, size = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    diff += (a.data[i] - b.data[i]) * (a.data[i] - b.data[i]);
    size += a.data[i] * a.data[i];
  }
  return size > 0 ? std::sqrt(diff / size) : std::sqrt(diff);
}

Eigen::VectorXd reduced_hz(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  return es.eigenvalues().cwiseSqrt() / (2 * M_PI);
}

void expect_continuous(const std::string& name, int eigenmodes, double static_mac);

/// The slider beam's DOFs are the beam's lateral ones (those of HermiteBeam, first) and its axial
/// translation u (last): the rows of Ψ that HermiteBeam's matrices act on.
Eigen::MatrixXd lateral(const Eigen::MatrixXd& psi, const HermiteBeam& beam) {
  return psi.topRows(beam.n_dof());
}

void expect_same_database(const std::string& x, const std::string& y, double tol = 1e-12) {
  const test::H5Reader a(db(x)), b(db(y));
  const auto names = a.datasets();
  EXPECT_GE(names.size(), 13u);
  for (const std::string& name : names) {
    const test::Array da = a.read(name), dbb = b.read(name);
    ASSERT_EQ(da.dims, dbb.dims) << name;
    const double rel = relative_difference(da, dbb);
    EXPECT_LE(rel, tol) << x << " vs " << y << ": " << name;
    std::printf("  %s vs %s: %-24s %.2e\n", x.c_str(), y.c_str(), name.c_str(), rel);
  }
}

TEST(Builder, PartitionDoesNotChangeTheDatabase) {
  // Groups of one rank: every point is solved by the same serial code, whichever rank holds it.
  expect_same_database("repro_np1.h5", "repro_np2.h5");
  // Points solved by two ranks together factorize with MUMPS, one rank with PETSc's own LU: the
  // two round differently, the shift-and-invert solves and the sensitivities (bordered solves
  // across the slider beam's close pairs) amplify it, measured 9.6e-11 on G1, 1.6e-13 on the
  // frequencies (SLEPc's tolerance is not what binds: -eps_tol 1e-15 gives the same). With MUMPS
  // on one rank too, the rank split alone leaves 1.5e-12 on G1 and 3.1e-12 on Ψ,θ.
  expect_same_database("repro_np1.h5", "repro_np2_k2.h5", 1e-10);
  expect_same_database("repro_np1_mumps.h5", "repro_np2_k2.h5", 1e-11);
  expect_same_database("few_np1.h5", "few_np3.h5");
}

TEST(Builder, SeveralCoordinatesAreTheSameOnEveryPartitionAndLaidOutOnTheirTensorGrid) {
  // A 6 × 7 (theta1, theta2) grid of the two-link arm on 1 and on 2 ranks: bit-identical (every
  // point is walked from the initial pose, so that its rho does not depend on the partition).
  expect_same_database("arm_small_np1.h5", "arm_small_np2.h5", 0.0);
  const test::H5Reader a(db("arm.h5")), f(db("arm_2d.h5"));
  // theta1 invariant: 3 samples at the initial -pi/2 and +-pi/6 from it, times theta2's 33 points.
  const test::Array t1 = a.read("/axes/theta1"), t2 = a.read("/axes/theta2"),
                    th = a.read(db::kTheta);
  ASSERT_EQ(t1.data.size(), 3u);
  EXPECT_NEAR(t1.data[0], -M_PI / 2 - M_PI / 6, 1e-15);
  EXPECT_NEAR(t1.data[2], -M_PI / 2 + M_PI / 6, 1e-15);
  ASSERT_EQ(t2.data.size(), 33u);
  EXPECT_EQ(th.dims, (std::vector<hsize_t>{99, 2}));
  EXPECT_EQ(th.data[2 * 40], t1.data[1]);  // row-major, theta2 fastest: row 40 = (1, 7)
  EXPECT_EQ(th.data[2 * 40 + 1], t2.data[7]);
  const int nd = 6;  // 2 eigenmodes, 4 inertial (theta1'', theta2'', theta1'^2, theta1' theta2')
  EXPECT_EQ(a.read(db::kG1).dims, (std::vector<hsize_t>{99, 2, nd, nd}));
  EXPECT_EQ(a.read(db::kH).dims, (std::vector<hsize_t>{99, 2, 2, nd, nd}));
  EXPECT_EQ(a.read(db::kG2Rigid).dims, (std::vector<hsize_t>{99, 3, nd}));
  EXPECT_EQ(a.read(db::kM0).dims, (std::vector<hsize_t>{99, 2, 2}));
  EXPECT_EQ(a.read(db::kPsiTheta).dims[1], 2u);
  const test::Array ft1 = f.read("/axes/theta1");
  ASSERT_EQ(ft1.data.size(), 32u);  // the full grid: one period from -pi

  // The invariant reduction against the full grid, at every full-grid point of theta1 and every
  // theta2: the full grid's modes, gravity's projection and the outputs' rows are the first
  // harmonics a + b cos + c sin through the invariant database's 3 samples (each mode's sign
  // aligned by its Ψ), and its reduced matrices are the invariant database's middle sample's.
  const test::Array psi = a.read(db::kPsi), fpsi = f.read(db::kPsi), lf = a.read(db::kLoadForce),
                    flf = f.read(db::kLoadForce), Y = a.read(db::kY), fY = f.read(db::kY),
                    K = a.read(db::kStiffness), fK = f.read(db::kStiffness), G1 = a.read(db::kG1),
                    fG1 = f.read(db::kG1);
  const size_t n = psi.dims[1];
  Eigen::Matrix3d V;
  for (int k = 0; k < 3; ++k) V.col(k) << 1.0, std::cos(t1.data[k]), std::sin(t1.data[k]);
  const Eigen::Matrix3d Vi = V.inverse();
  double worst_harmonic = 0.0, worst_invariant = 0.0;
  std::vector<double> g1_errors;
  auto slice = [](const test::Array& x, int row) {  // the values of one point
    const size_t w = x.data.size() / x.dims[0];
    return Eigen::Map<const Eigen::VectorXd>(x.data.data() + row * w, w);
  };
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 33; j += 4) {
      const Eigen::Vector3d w =
          Vi * Eigen::Vector3d(1.0, std::cos(ft1.data[i]), std::sin(ft1.data[i]));
      auto harmonic = [&](const test::Array& x) {
        Eigen::VectorXd v = Eigen::VectorXd::Zero(x.data.size() / x.dims[0]);
        for (int k = 0; k < 3; ++k) v += w(k) * slice(x, k * 33 + j);
        return v;
      };
      const int row = i * 33 + j;
      const Eigen::VectorXd p = harmonic(psi), q = slice(fpsi, row);
      Eigen::VectorXd sign(nd);
      for (int m = 0; m < nd; ++m) {
        double dot = 0;
        for (size_t r = 0; r < n; ++r) dot += p(r * nd + m) * q(r * nd + m);
        sign(m) = dot < 0 ? -1.0 : 1.0;
      }
      auto signed_columns = [&](Eigen::VectorXd v) {  // rows of nδ values: column m times sign m
        for (Eigen::Index r = 0; r < v.size(); ++r) v(r) *= sign(r % nd);
        return v;
      };
      auto rel = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
        return (x - y).norm() / y.norm();
      };
      worst_harmonic = std::max({worst_harmonic, rel(signed_columns(p), q),
                                 rel(signed_columns(harmonic(lf)), slice(flf, row)),
                                 rel(signed_columns(harmonic(Y)), slice(fY, row))});
      const Eigen::MatrixXd S = sign.asDiagonal();
      auto square = [&](const Eigen::VectorXd& v, int b) {
        return Eigen::Map<
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            v.data() + b * nd * nd, nd, nd);
      };
      const Eigen::VectorXd k1 = slice(K, 33 + j), k2 = slice(fK, row), g1 = slice(G1, 33 + j),
                            g2 = slice(fG1, row);
      worst_invariant = std::max(
          worst_invariant, (S * square(k1, 0) * S - square(k2, 0)).norm() / square(k2, 0).norm());
      for (int c = 0; c < 2; ++c)
        g1_errors.push_back((S * square(g1, c) * S - square(g2, c)).norm() / square(g2, c).norm());
    }
  std::sort(g1_errors.begin(), g1_errors.end());
  const double g1_median = g1_errors[g1_errors.size() / 2], g1_worst = g1_errors.back();
  std::printf(
      "  invariant theta1 against the full grid: first harmonics %.2e, K %.2e, G1 median %.2e, "
      "worst %.2e\n",
      worst_harmonic, worst_invariant, g1_median, g1_worst);
  // Round-off: the inertial static modes' 5e-7 (tests/builder/test_several_coordinates.cpp), times
  // the harmonic weights' size far from the samples (up to about 15 half a turn away). G1 holds
  // their sensitivities, whose round-off the M-orthogonalization amplifies most where link 2
  // stands vertical: measured 3e-6 typically, 8.8e-4 at 2 of the 576 (theta1, theta2, i) compared.
  EXPECT_LT(worst_harmonic, 1e-4);
  EXPECT_LT(worst_invariant, 1e-8);
  EXPECT_LT(g1_median, 1e-5);
  EXPECT_LT(g1_worst, 2e-3);
}

TEST(Builder, AMechanismDatabaseIsTheSameOnEveryPartitionAndTracksItsModesRoundTheTurn) {
  // Two partitions put the block boundary elsewhere: the sign tracking across blocks (a product
  // scan) must give the same signs as one block's sweep, or the datasets would differ.
  expect_same_database("crank_np1.h5", "crank_np2.h5");
  expect_same_database("crank_few_np1.h5", "crank_few_np3.h5");
  const test::H5Reader a(db("crank_np2.h5"));
  EXPECT_EQ(a.number_attribute(db::kAttrVersion), db::kVersion);
  EXPECT_EQ(a.number_attribute(db::kAttrNModes), 4);
  // The named inputs, readable without the code: an imposed crank angle and its rates; the free
  // crank of case M takes a generalized force.
  EXPECT_EQ(a.string_attribute(db::kAttrInputs), "phi1\nphi1_dot\nphi1_ddot\n");
  EXPECT_EQ(test::H5Reader(db("crank_motor.h5")).string_attribute(db::kAttrInputs), "phi1_force\n");
  // What each mode is: the default mode set, and one eigenmode with the push's static mode.
  EXPECT_EQ(a.string_attribute(db::kAttrKinds, db::kGroupModes),
            "eigenmode 1\neigenmode 2\ninertial theta''\ninertial theta'^2\n");
  EXPECT_EQ(
      test::H5Reader(db("crank_push_static.h5")).string_attribute(db::kAttrKinds, db::kGroupModes),
      "eigenmode 1\nstatic push\n");
  const test::Array theta = a.read(db::kTheta), mac = a.read(db::kMac), hz = a.read(db::kFrequency);
  ASSERT_EQ(theta.dims[0], 64u);
  EXPECT_NEAR(theta.data[1] - theta.data[0], 2 * M_PI / 64, 1e-15) << "one period, without its end";
  // Neighbours agree in sign (MAC near 1 for the eigenmodes), and the first bending frequency of
  // the rod stays near its pinned-pinned 203 Hz all round the turn.
  const size_t nd = 4, nf = hz.dims[1];
  for (size_t p = 0; p < 64; ++p) {
    for (size_t j = 0; j < 2; ++j)
      EXPECT_GT(mac.data[p * nd + j], 0.99) << "point " << p << " mode " << j;
    EXPECT_NEAR(hz.data[p * nf], 203.2, 3.0) << "point " << p;
  }
}

TEST(Builder, TheSpinUpsFixedBasisIsItsGmpBasis) {
  // One beam clamped to a turning hub: its modes at every hub angle are those of the initial
  // angle turned with the hub, so the fixed basis carried by the bodies' rotations gives GMP's
  // database (up to the modes' signs, which tracking makes agree, and round-off). Each table is
  // compared in units of its kind's scale: G1, H with M, Kg1, Kg2 with K, g2 with g1 (G1, Kg1 and
  // g2 are zero here but for round-off: the turning modes stay transverse to their rotation rate,
  // the unit θ̈ load's prestress, and the centripetal load).
  const test::H5Reader a(db("spin_up.h5")), b(db("spin_up_fixed.h5"));
  EXPECT_NE(b.string_attribute(db::kAttrModeSet).find("fixed basis"), std::string::npos);
  auto norm = [](const test::Array& x) {
    double s = 0;
    for (double v : x.data) s += v * v;
    return std::sqrt(s);
  };
  const double sM = norm(a.read(db::kMass)), sK = norm(a.read(db::kStiffness)),
               sg = norm(a.read(db::kG1Rigid));
  const std::pair<const char*, double> tables[] = {
      {db::kMass, sM}, {db::kG1, sM},  {db::kH, sM},       {db::kStiffness, sK},
      {db::kKg1, sK},  {db::kKg2, sK}, {db::kG1Rigid, sg}, {db::kG2Rigid, sg}};
  for (const auto& [name, scale] : tables) {
    const test::Array x = a.read(name), y = b.read(name);
    double d = 0;
    for (size_t i = 0; i < x.data.size(); ++i)
      d += (x.data[i] - y.data[i]) * (x.data[i] - y.data[i]);
    std::printf("  spin-up, fixed basis against GMP: %-16s %.2e\n", name, std::sqrt(d) / scale);
    EXPECT_LT(std::sqrt(d) / scale, 1e-8) << name;
  }
}

/// The crank's outputs' quasi-static responses at point p of a database, or of its tables
/// interpolated linearly at θ (wrapped into the period) between its points: y0 + Y δ for
/// δ = (K + Ω² (Kg2 − H))⁻¹ (−Ω² g2) and δ = (K + α (G1 + Kg1))⁻¹ (−α g1). Written here from the
/// schema, apart from the builder's own measure.
struct QuasiStatic {
  const test::H5Reader& r;
  test::Array theta, K, G1, H, Kg1, Kg2, g1, g2, y0, Y;
  explicit QuasiStatic(const test::H5Reader& reader)
      : r(reader),
        theta(r.read(db::kTheta)),
        K(r.read(db::kStiffness)),
        G1(r.read(db::kG1)),
        H(r.read(db::kH)),
        Kg1(r.read(db::kKg1)),
        Kg2(r.read(db::kKg2)),
        g1(r.read(db::kG1Rigid)),
        g2(r.read(db::kG2Rigid)),
        y0(r.read(db::kY0)),
        Y(r.read(db::kY)) {}
  Eigen::VectorXd at(double th, double W, double A) const {
    const int N = theta.points();
    th = theta.data[0] + std::fmod(th - theta.data[0] + 4 * M_PI, 2 * M_PI);
    int i = N - 1;
    while (i > 0 && theta.data[i] > th) --i;
    const double x0 = theta.data[i], x1 = i + 1 < N ? theta.data[i + 1] : theta.data[0] + 2 * M_PI;
    const double t = (th - x0) / (x1 - x0);
    const int j = (i + 1) % N;
    auto lerp = [&](const test::Array& a) -> Eigen::MatrixXd {
      return (1 - t) * a.at(i) + t * a.at(j);
    };
    const Eigen::MatrixXd k = lerp(K), y = lerp(Y);
    const Eigen::VectorXd d1 = (k + W * W * (lerp(Kg2) - lerp(H))).lu().solve(-W * W * lerp(g2));
    const Eigen::VectorXd d2 = (k + A * (lerp(G1) + lerp(Kg1))).lu().solve(-A * lerp(g1));
    Eigen::VectorXd out(2 * y.rows());
    out << lerp(y0) + y * d1, lerp(y0) + y * d2;
    return out;
  }
};

TEST(Builder, AMechanismGridRefinedAdaptivelyMeetsItsToleranceBetweenItsPoints) {
  // The crank refined from 16 points to 1e-2 of each output's quasi-static response to the rigid
  // motion's inertial loads (at the motion's largest rate and acceleration). Checked at the 256
  // points of a uniform grid, built apart, against the refined grid's linear interpolation (the
  // builder measures at its intervals' midpoints only; measured 2.5e-3 elsewhere).
  expect_same_database("crank_refined_np1.h5", "crank_refined_np2.h5");
  const test::H5Reader refined_file(db("crank_refined_np2.h5")), fine_file(db("crank_256.h5"));
  const QuasiStatic refined(refined_file), fine(fine_file);
  const int N = refined.theta.points();
  EXPECT_GT(N, 16);
  EXPECT_LT(N, 256);
  // The motion's largest rate and acceleration (the speed ramp of the case: 150 rad/s, reached in
  // 0.05 s along 1 − cos).
  const MechanismSpec spec = parse_mechanism(fine_file.string_attribute(db::kAttrInput), "crank");
  double W = 0, A = 0;
  for (int k = 0; k <= 2000; ++k) {
    double f[3];
    spec.coordinates.at(0).motion.evaluate(spec.integrator.t_end * k / 2000, f);
    W = std::max(W, std::abs(f[1])), A = std::max(A, std::abs(f[2]));
  }
  EXPECT_NEAR(W, 150.0, 1e-9);
  const int M = fine.theta.points();
  std::vector<Eigen::VectorXd> exact;
  Eigen::VectorXd scale;
  for (int p = 0; p < M; ++p) {
    exact.push_back(fine.at(fine.theta.data[p], W, A));
    scale = p == 0 ? Eigen::VectorXd(exact[0].cwiseAbs())
                   : Eigen::VectorXd(scale.cwiseMax(exact[p].cwiseAbs()));
  }
  scale = scale.cwiseMax(1e-300);  // an output that is zero everywhere (none here) has no error
  double worst = 0;
  for (int p = 0; p < M; ++p) {
    const Eigen::VectorXd e =
        (refined.at(fine.theta.data[p], W, A) - exact[p]).cwiseQuotient(scale);
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
  }
  std::printf(
      "  refined crank: %d points, worst relative error of the quasi-static outputs %.2e "
      "(tolerance 1e-2)\n",
      N, worst);
  EXPECT_LT(worst, 1e-2);
}

TEST(Builder, TheSpinningArmIsUnstableWithoutStressStiffeningAndStableWithIt) {
  // The spin-up's first bending mode: ω1 = 1.8751² √(EI / (ρA L⁴)) = 3.80 rad/s (closed form of the
  // clamped-free beam). At the final speed Ω = 6 rad/s the rotation's softening −Ω² H (H ≈ 1 for an
  // in-plane mode of unit modal mass) exceeds ω1²; the stiffening Ω² Kg2 (Southwell coefficient
  // 1.193) brings it back: ω1² + Ω² (Kg2 − H) > 0 (about (4.6 rad/s)²).
  const test::H5Reader a(db("spin_up.h5")), b(db("spin_up_unstiffened.h5"));
  EXPECT_EQ(a.number_attribute(db::kAttrStressStiffening), 1);
  EXPECT_EQ(b.number_attribute(db::kAttrStressStiffening), 0);
  const double omega1 = std::pow(1.8751040687, 2) * std::sqrt(1.4e4 / (1.2 * 1e4)), W = 6.0;
  const test::Array K = a.read(db::kStiffness), H = a.read(db::kH), Kg2 = a.read(db::kKg2),
                    Kg2b = b.read(db::kKg2);
  for (int p = 0; p < K.points(); ++p) {
    EXPECT_NEAR(std::sqrt(K.at(p)(0, 0)), omega1, 1e-4 * omega1) << "point " << p;
    const double soft = K.at(p)(0, 0) - W * W * H.at(p)(0, 0),
                 stiff = soft + W * W * Kg2.at(p)(0, 0);
    if (p == 0)
      std::printf("  mode 1 at 6 rad/s: K - W^2 H = %.3f, + W^2 Kg2 = %.3f (rad/s)^2\n", soft,
                  stiff);
    EXPECT_LT(soft, 0.0) << "point " << p;
    EXPECT_GT(stiff, 0.0) << "point " << p;
    EXPECT_EQ(Kg2b.at(p).norm(), 0.0) << "built without stress stiffening";
    // A rigid rotation of the whole system: the stiffening is the same at every hub angle.
    EXPECT_NEAR(Kg2.at(p)(0, 0), Kg2.at(0)(0, 0), 1e-9 * Kg2.at(0)(0, 0)) << "point " << p;
  }
}

TEST(Builder, ThresholdRuleKeepsEveryLoadedModeBelowTheFrequencySomewhereOnTheGrid) {
  const test::H5Reader t(db("threshold.h5")), e(db("2eig.h5"));
  EXPECT_EQ(t.number_attribute(db::kAttrNModes), 2);
  EXPECT_LE(relative_difference(e.read(db::kPsi), t.read(db::kPsi)), 1e-12);
  EXPECT_LE(relative_difference(e.read(db::kStiffness), t.read(db::kStiffness)), 1e-12);
  // The second loaded mode is below 900 Hz at the start of the grid only.
  const test::Array K = t.read(db::kStiffness), M = t.read(db::kMass);
  EXPECT_LT(reduced_hz(K.at(0), M.at(0))(1), 900.0);
  EXPECT_GT(reduced_hz(K.at(K.points() - 1), M.at(M.points() - 1))(1), 900.0);
}

TEST(Builder, AMechanismsThresholdRuleKeepsEveryEigenmodeBelowTheFrequencySomewhereOnTheGrid) {
  // crank_threshold.h5 keeps the eigenmodes below 2850 Hz at any crank angle; the count is taken
  // here from another build's eigenfrequencies (crank_np2.h5 stores its 6 lowest at every point).
  const test::H5Reader t(db("crank_threshold.h5")), e(db("crank_np2.h5"));
  const test::Array f = e.read(db::kFrequency);
  std::vector<int> counts;
  for (int p = 0; p < f.points(); ++p) {
    const Eigen::VectorXd row = f.at(p).col(0);
    ASSERT_GT(row(row.size() - 1), 2850.0)
        << "the stored eigenfrequencies do not reach the threshold";
    counts.push_back(static_cast<int>((row.array() < 2850.0).count()));
  }
  const int below = *std::max_element(counts.begin(), counts.end());
  EXPECT_EQ(below, 4);
  // The stretching mode dips below 2850 Hz on part of the turn only: elsewhere 3 are below.
  EXPECT_GT(std::count(counts.begin(), counts.end(), 3), 0);
  EXPECT_GT(std::count(counts.begin(), counts.end(), 4), 0);
  EXPECT_EQ(t.number_attribute(db::kAttrNModes), below + 2);  // + the two inertial static modes
  EXPECT_EQ(
      t.string_attribute(db::kAttrKinds, db::kGroupModes),
      "eigenmode 1\neigenmode 2\neigenmode 3\neigenmode 4\ninertial theta''\ninertial theta'^2\n");
}

TEST(Builder, ASlidingJointsGridIsSplitAtTheBeamsElementNodes) {
  // inputs/slider_beam_2eig.toml on 11 points of [0.15, 0.25] m with --split-nodes: the nodes k L / 30
  // (L = 0.53 m) inside the range, k = 9 ... 14, each become the pair node ± 1e-7 of the range (a
  // uniform point within 1e-4 of the range of a node would go: none is here).
  const test::H5Reader a(db("slider_beam_split.h5"));
  const std::vector<double> theta = a.read(db::kTheta).data;
  std::vector<double> expected;
  for (int p = 0; p < 11; ++p) expected.push_back(p == 10 ? 0.25 : 0.15 + 0.01 * p);
  for (int k = 9; k <= 14; ++k)
    for (double side : {-1.0, 1.0}) expected.push_back(0.53 * k / 30 + side * 1e-8);
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(theta.size(), expected.size());
  for (size_t i = 0; i < theta.size(); ++i)
    EXPECT_NEAR(theta[i], expected[i], 1e-15) << "point " << i;
}

TEST(Builder, AdaptiveGridSplitsEveryNodeAndEachRowIsItsPoint) {
  const test::H5Reader a(db("adaptive.h5"));
  const test::Array ta = a.read(db::kTheta), hz = a.read(db::kFrequency), M = a.read(db::kMass),
                    G1 = a.read(db::kG1);
  const std::vector<double>& x = ta.data;
  ASSERT_GT(ta.points(), 11);
  for (int p = 1; p < ta.points(); ++p) ASSERT_GT(x[p], x[p - 1]) << "strictly increasing";
  // The 11 starting points are kept (none is within the minimum spacing of a node).
  for (int p = 0; p < 11; ++p)
    EXPECT_TRUE(
        std::binary_search(x.begin(), x.end(), p == 10 ? 0.25 : 0.15 + (0.25 - 0.15) * p / 10))
        << p;
  // Every element node inside the range is split into θ_k ± 1e-7 · range, and G1 jumps across it
  // while Mr is continuous.
  const HermiteBeam beam(test::case_beam());
  const double delta = 1e-7 * (0.25 - 0.15);
  int pairs = 0;
  for (int k = 1; k < 30; ++k) {
    const double node = k * beam.element_length();
    if (node <= 0.15 || node >= 0.25) continue;
    const auto it = std::lower_bound(x.begin(), x.end(), node);
    ASSERT_TRUE(it != x.begin() && it != x.end()) << node;
    const int r = static_cast<int>(it - x.begin()), l = r - 1;
    EXPECT_NEAR(x[l], node - delta, 1e-15) << "node " << node;
    EXPECT_NEAR(x[r], node + delta, 1e-15) << "node " << node;
    EXPECT_LT((M.at(r) - M.at(l)).norm(), 1e-5 * M.at(r).norm()) << "node " << node;
    const double jump = (G1.at(r) - G1.at(l)).norm() / std::max(G1.at(r).norm(), G1.at(l).norm());
    std::printf("  node %.5f m: relative jump of G1 %.3f\n", node, jump);
    EXPECT_GT(jump, 0.05) << "node " << node;
    ++pairs;
  }
  EXPECT_EQ(pairs, 6);  // nodes at 9, 10, ..., 14 element lengths
  // Apart from the pairs, no spacing below --min-spacing (default 1e-4 of the range).
  for (int p = 1; p < ta.points(); ++p) {
    if (x[p] - x[p - 1] > 2.5 * delta) {
      EXPECT_GE(x[p] - x[p - 1], 1e-5 * (1 - 1e-9)) << x[p];
    }
  }
  // Each row was computed at its θ, whichever round and rank computed it: the stored lowest
  // eigenfrequencies are those of a dense solve of the full model there.
  for (int p = 0; p < ta.points(); ++p) {
    const Eigen::VectorXd dense = test::clamped_modes(beam, x[p]).hz.head(hz.at(p).size());
    ASSERT_LT((hz.at(p) - dense).norm(), 1e-8 * dense.norm()) << "theta " << x[p];
  }
  std::printf("  adaptive grid: %d points, %d nodes split\n", ta.points(), pairs);
  // Continuity holds on the refined grid too.
  expect_continuous("adaptive.h5", 2, 0.7);
}

TEST(Builder, RootAttributesDescribeTheDatabase) {
  const test::H5Reader r(db("1eig_1static.h5"));
  EXPECT_EQ(r.string_attribute(db::kAttrFormat), db::kFormat);
  EXPECT_EQ(r.number_attribute(db::kAttrVersion), db::kVersion);
  EXPECT_EQ(r.number_attribute(db::kAttrNDof),
            64);  // 62 lateral DOFs of 30 elements, u and the slide
  EXPECT_EQ(r.number_attribute(db::kAttrNModes), 2);
  EXPECT_EQ(r.number_attribute(db::kAttrRanks), 2);
  EXPECT_GT(r.number_attribute(db::kAttrBuildSeconds), 0.0);
  EXPECT_NE(r.string_attribute(db::kAttrModeSet).find("the static mode of tip"), std::string::npos);
  std::ifstream f(kSrc + "/inputs/slider_beam_1eig_1static.toml");
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_EQ(r.string_attribute(db::kAttrInput), text.str());
  // The input's 101 points of [0.15, 0.25], split at the six element nodes k L / 30 inside (L =
  // 0.53 m): the points within 1e-4 of the range of a node give way to the pair node ± 1e-7 of
  // the range (0.159 and 0.212 are grid points, the other four lie between them).
  std::vector<double> expect;
  const double node_length = 0.53 / 30, delta = 1e-7 * 0.1;
  std::vector<double> nodes;
  for (int k = 1; k < 30; ++k)
    if (k * node_length > 0.15 && k * node_length < 0.25) nodes.push_back(k * node_length);
  ASSERT_EQ(nodes.size(), 6u);
  for (int p = 0; p <= 100; ++p) {
    const double x = p == 100 ? 0.25 : 0.15 + 0.1 * p / 100;
    bool near = false;
    for (double n : nodes) near = near || std::abs(x - n) < 1e-4 * 0.1;
    if (!near) expect.push_back(x);
  }
  for (double n : nodes) expect.push_back(n - delta), expect.push_back(n + delta);
  std::sort(expect.begin(), expect.end());
  const test::Array theta = r.read(db::kTheta);
  ASSERT_EQ(theta.points(), 111);
  ASSERT_EQ(expect.size(), 111u);
  for (int p = 0; p < 111; ++p) EXPECT_NEAR(theta.data[p], expect[p], 1e-15) << "point " << p;
  EXPECT_EQ(theta.data.front(), 0.15);
  EXPECT_EQ(theta.data.back(), 0.25);
}

/// Loaded-part eigenfrequencies of the full model at θ by a dense solve (most energy beyond θ).
std::vector<double> dense_loaded_hz(const HermiteBeam& beam, double theta, int count) {
  const test::DenseModes m = test::clamped_modes(beam, theta);
  std::vector<double> out;
  for (int i = 0; i < m.hz.size() && static_cast<int>(out.size()) < count; ++i) {
    const auto [u, l] = beam.kinetic_energy_split(m.shapes.col(i), theta);
    if (l > u) out.push_back(m.hz(i));
  }
  return out;
}

TEST(Builder, ReducedFrequenciesAreTheFullModelsLoadedPartFrequencies) {
  const test::H5Reader r(db("2eig.h5"));
  const HermiteBeam beam(test::case_beam());
  const test::Array theta = r.read(db::kTheta), M = r.read(db::kMass), K = r.read(db::kStiffness),
                    rot = r.read(db::kRotation);
  int plain = 0, nodes = 0;
  for (int p = 0; p < theta.points(); ++p) {
    const Eigen::VectorXd hz = reduced_hz(K.at(p), M.at(p));
    const double th = theta.data[p];
    if (rot.at(p).cwiseAbs().maxCoeff() == 0.0) {
      const std::vector<double> full = dense_loaded_hz(beam, th, 2);
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(hz(i), full[i], 1e-8 * full[i]) << "theta " << th;
      ++plain;
    }
    const double x = th / beam.element_length();
    if (std::abs(x - std::round(x)) < 1e-6) {  // a node ± 1e-8 m: the split pair
      for (int i = 0; i < 2; ++i) {
        const double exact = test::clamped_free_hz(beam.properties(), 0.53 - th, i);
        EXPECT_NEAR(hz(i), exact, 1e-4 * exact) << "node at theta " << th;
      }
      ++nodes;
    }
  }
  EXPECT_GE(plain, 85) << "most grid points should hold plain eigenmodes";
  EXPECT_EQ(nodes, 12) << "the default grid splits each of the six nodes in its range";
}

TEST(Builder, SixteenModesAtThreeHundredElementsAreTheFullModelsLoadedPartModes) {
  // Each plain (unrotated) selected mode is one of the 16 lowest loaded-part eigenmodes of a
  // dense solve at its θ: its Rayleigh quotient is that mode's frequency. Rotated modes (veering
  // pairs, a few per point among 16) are mixtures and are checked by their loaded fraction only.
  const test::H5Reader r(db("many_modes.h5"));
  const HermiteBeam beam(test::case_beam(300));
  const test::Array theta = r.read(db::kTheta), M = r.read(db::kMass), K = r.read(db::kStiffness),
                    rot = r.read(db::kRotation), psi = r.read(db::kPsi);
  ASSERT_EQ(M.dims[1], 16u);
  int plain = 0;
  for (int p = 0; p < theta.points(); ++p) {
    const Eigen::MatrixXd P = lateral(psi.at(p), beam);
    for (int j = 0; j < 16; ++j) {
      const auto [u, l] = beam.kinetic_energy_split(P.col(j), theta.data[p]);
      EXPECT_GT(l / (u + l), 0.5) << "theta " << theta.data[p] << " mode " << j;
    }
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M.at(p)).info(), Eigen::Success)
        << "theta " << theta.data[p];
    if (p % 5) continue;  // dense solves at three points
    // The dense solve's eigenvalues carry round-off of order ε λmax (1e-6 relative at 113 Hz with
    // 602 DOFs); the Rayleigh quotients of its eigenvectors, second order in their error, do not.
    const test::DenseModes dm = test::clamped_modes(beam, theta.data[p]);
    std::vector<double> full;
    for (int i = 0; i < dm.hz.size() && full.size() < 17; ++i) {
      const Eigen::VectorXd x = dm.shapes.col(i);
      const auto [u, l] = beam.kinetic_energy_split(x, theta.data[p]);
      if (l > u)
        full.push_back(std::sqrt(x.dot(beam.stiffness() * x) / x.dot(beam.mass() * x)) /
                       (2 * M_PI));
    }
    ASSERT_EQ(full.size(), 17u);
    const Eigen::MatrixXd Kp = K.at(p), Mp = M.at(p);
    for (int j = 0; j < 16; ++j) {
      if (rot.at(p)(j) != 0.0) continue;
      const double hz = std::sqrt(Kp(j, j) / Mp(j, j)) / (2 * M_PI);
      double nearest = 1e300;
      for (int i = 0; i < 17; ++i) nearest = std::min(nearest, std::abs(full[i] - hz) / full[i]);
      EXPECT_LT(nearest, 1e-8) << "theta " << theta.data[p] << " mode " << j << " at " << hz
                               << " Hz";
      ++plain;
    }
  }
  EXPECT_GE(plain, 40) << "most of the 3 x 16 modes are plain eigenmodes";
}

/// The selected eigenmodes' share of kinetic energy in the loaded part (beyond the guide): plain
/// eigenmodes at least 0.98; turned veering pairs (a loaded mode mixed with one behind the guide,
/// builder/veering.hpp) at least `turned_min`.
void expect_loaded_modes(const std::string& name, int eigenmodes, double turned_min) {
  const test::H5Reader r(db(name));
  const HermiteBeam beam(test::case_beam());
  const test::Array theta = r.read(db::kTheta), psi = r.read(db::kPsi), rot = r.read(db::kRotation);
  double worst = 1.0, worst_turned = 1.0;
  int turned = 0;
  for (int p = 0; p < theta.points(); ++p) {
    const Eigen::MatrixXd P = lateral(psi.at(p), beam);
    for (int j = 0; j < eigenmodes; ++j) {
      const auto [u, l] = beam.kinetic_energy_split(P.col(j), theta.data[p]);
      turned += rot.at(p)(j) > 0;
      double& least = rot.at(p)(j) > 0 ? worst_turned : worst;
      least = std::min(least, l / (u + l));
    }
  }
  std::printf("  %s: least loaded share %.4f of the plain modes, %.4f of %d turned ones\n",
              name.c_str(), worst, worst_turned, turned);
  EXPECT_GE(worst, 0.98) << name;
  EXPECT_GE(worst_turned, turned_min) << name;
}

TEST(Builder, SelectedEigenmodesLiveInTheLoadedPart) {
  expect_loaded_modes("2eig.h5", 2, 0.95);
  expect_loaded_modes("1eig_1static.h5", 1, 0.95);
  expect_loaded_modes("half.h5", 2, 0.95);  // its grid contains θ = L/2
}

/// Mr symmetric positive definite at every point, and every mode continuous between neighbours:
/// no sign flip, and a MAC of at least 0.98 for the eigenmodes (the first `eigenmodes` columns),
/// `static_mac` for the static modes. A static mode M-orthogonalized against the eigenmodes (as
/// the builder makes it) turns fast where the tip's static response is nearly in their span, at
/// the range's ends: measured MAC 0.887 over 1 mm (1eig_1static.h5 on a plain grid near θ = 0.25;
/// 0.849 over the 0.67 mm from the node at 0.2473 to 0.248 on the split grid) and 0.744 on the
/// adaptive grid (two eigenmodes), where the same mode unorthogonalized stayed above 0.98; a mode
/// that jumps to another one has a MAC near 0.
void expect_continuous(const std::string& name, int eigenmodes, double static_mac) {
  const test::H5Reader r(db(name));
  const HermiteBeam beam(test::case_beam());
  const test::Array psi = r.read(db::kPsi), M = r.read(db::kMass);
  const Eigen::MatrixXd Mf = beam.mass();
  double worst_static = 1.0;
  for (int p = 0; p < psi.points(); ++p) {
    const Eigen::MatrixXd Mr = M.at(p);
    EXPECT_LT((Mr - Mr.transpose()).norm(), 1e-12 * Mr.norm()) << name << " point " << p;
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(Mr).info(), Eigen::Success) << name << " point " << p;
    if (p == 0) continue;
    const Eigen::MatrixXd a = lateral(psi.at(p - 1), beam), b = lateral(psi.at(p), beam);
    for (int j = 0; j < a.cols(); ++j) {
      const double ab = a.col(j).dot(Mf * b.col(j));
      const double mac = ab * ab / (a.col(j).dot(Mf * a.col(j)) * b.col(j).dot(Mf * b.col(j)));
      if (j >= eigenmodes) worst_static = std::min(worst_static, mac);
      EXPECT_GE(mac, j < eigenmodes ? 0.98 : static_mac)
          << name << " mode " << j << " between points " << p - 1 << " and " << p;
      EXPECT_GT(ab, 0.0) << name << " mode " << j << " flips sign at point " << p;
    }
  }
  if (eigenmodes < static_cast<int>(psi.dims[2]))
    std::printf("  %s: least MAC of a static mode with its neighbour %.4f\n", name.c_str(),
                worst_static);
}

TEST(Builder, ModesAreContinuousAndTheReducedMassIsPositiveDefinite) {
  expect_continuous("2eig.h5", 2, 1.0);
  expect_continuous("1eig_1static.h5", 1, 0.8);
  expect_continuous("half.h5", 2, 1.0);
}

/// Relative errors ‖ΨᵀM (Ψ(θ+) − Ψ(θ−))/(2Δθ) − G1‖ / (‖MΨ‖ ‖Ψ,θ‖) at the grid points whose
/// stencil holds no node (Ψ,θ jumps there) and does not straddle the rotation blend. (Not over
/// ‖G1‖: with M-orthonormal modes G1 is skew, and small where the modes barely turn.)
std::vector<double> g1_fd_errors(const std::string& name, double* worst_theta = nullptr) {
  const test::H5Reader r(db(name));
  const HermiteBeam beam(test::case_beam());
  const test::Array theta = r.read(db::kTheta), psi = r.read(db::kPsi), G1 = r.read(db::kG1),
                    rot = r.read(db::kRotation), dpsi = r.read(db::kPsiTheta);
  std::vector<double> errors;
  for (int p = 1; p + 1 < theta.points(); ++p) {
    const double a = theta.data[p - 1] / beam.element_length(),
                 b = theta.data[p + 1] / beam.element_length();
    if (std::floor(a) != std::floor(b) || rot.at(p - 1) != rot.at(p + 1)) continue;
    const Eigen::MatrixXd MPsi = beam.mass() * lateral(psi.at(p), beam);
    const Eigen::MatrixXd fd = MPsi.transpose() * lateral(psi.at(p + 1) - psi.at(p - 1), beam) /
                               (theta.data[p + 1] - theta.data[p - 1]);
    errors.push_back((fd - G1.at(p)).norm() / (MPsi.norm() * lateral(dpsi.at(p), beam).norm()));
    if (worst_theta && errors.back() >= *std::max_element(errors.begin(), errors.end()))
      *worst_theta = theta.data[p];
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

TEST(Builder, G1AgreesWithCentredDifferencesOfPsiAwayFromNodes) {
  // Same mode set (two eigenmodes and the static mode) at Δθ = 2.5e-3 and 1e-4: the centred
  // differences converge to the stored G1 at second order.
  double worst_at = 0.0;
  const std::vector<double> coarse = g1_fd_errors("repro_np1.h5"),
                            fine = g1_fd_errors("fine.h5", &worst_at);
  ASSERT_GE(coarse.size(), 20u);
  ASSERT_GE(fine.size(), 900u);
  const double median_coarse = coarse[coarse.size() / 2], median_fine = fine[fine.size() / 2];
  std::printf(
      "  G1 vs centred differences: median %.2e at 41 points, %.2e at 1001 (max %.2e at theta "
      "%.4f)\n",
      median_coarse, median_fine, fine.back(), worst_at);
  EXPECT_LT(median_fine, 1e-3);
  // The largest where the static mode turns fastest, near the range's end (its own centred
  // difference at this step misses Ψ,θ by 7.7e-2 at θ = 0.2475: PsiThetaIsTheDerivativeOfPsi).
  EXPECT_LT(fine.back(), 0.1);
  EXPECT_GT(worst_at, 0.24);
  EXPECT_GT(median_coarse / median_fine, 0.5 * 25.0 * 25.0 / 10.0) << "second order in Δθ";
}

/// Dense, independent Ψ of the plain eigenmodes (first `k` loaded, mass-normalized) and the static
/// tip mode made as the builder makes a load's static mode: the static response to the tip load,
/// M-orthogonalized against the eigenmodes and mass-normalized. Each column's sign is that of
/// `like` (the stored Ψ at a nearby θ).
Eigen::MatrixXd dense_psi(const HermiteBeam& beam, double theta, int k, bool tip_static,
                          const Eigen::MatrixXd& like) {
  const test::DenseModes m = test::clamped_modes(beam, theta);
  const Eigen::SparseMatrix<double>& M = beam.mass();
  Eigen::MatrixXd out(beam.n_dof(), k + (tip_static ? 1 : 0));
  int c = 0;
  for (int i = 0; i < m.hz.size() && c < k; ++i) {
    const auto [u, l] = beam.kinetic_energy_split(m.shapes.col(i), theta);
    if (l <= u) continue;
    Eigen::VectorXd v = m.shapes.col(i);
    out.col(c++) = v / std::sqrt(v.dot(M * v));
  }
  if (tip_static) {
    const Eigen::MatrixXd Z = test::slider_null_space(beam, theta);
    const Eigen::VectorXd y = (Z.transpose() * Eigen::MatrixXd(beam.stiffness()) * Z)
                                  .ldlt()
                                  .solve(Z.transpose() * beam.tip_load());
    Eigen::VectorXd x = Z * y;
    for (int j = 0; j < k; ++j) x -= out.col(j) * out.col(j).dot(M * x);
    out.col(k) = x / std::sqrt(x.dot(M * x));
  }
  for (int j = 0; j < out.cols(); ++j)
    if (out.col(j).dot(M * like.col(j)) < 0) out.col(j) = -out.col(j);
  return out;
}

TEST(Builder, PsiThetaIsTheDerivativeOfPsi) {
  const test::H5Reader r(db("repro_np1.h5"));  // two eigenmodes and the static tip mode
  const HermiteBeam beam(test::case_beam());
  const test::Array theta = r.read(db::kTheta), psi = r.read(db::kPsi),
                    dpsi = r.read(db::kPsiTheta), rot = r.read(db::kRotation);
  int checked = 0;
  double worst_static = 0.0;
  int checked_static = 0;
  for (int p = 0; p < theta.points(); ++p) {
    const double th = theta.data[p];
    const Eigen::MatrixXd P = lateral(psi.at(p), beam), D = lateral(dpsi.at(p), beam);
    // The constraint B(θ) Ψ(θ) = 0 holds for all θ, so B Ψ,θ = −B,θ Ψ.
    const Eigen::MatrixXd B = Eigen::MatrixXd(beam.slider_constraint(th, 0));
    const Eigen::MatrixXd Bt = Eigen::MatrixXd(beam.slider_constraint(th, 1));
    EXPECT_LT((B * D + Bt * P).norm(), 1e-8 * (Bt * P).norm()) << "theta " << th;
    // The stored Ψ is the dense one (as the builder makes it), and Ψ,θ its centred difference,
    // for plain modes inside an element.
    const double d = 3e-6, x = th / beam.element_length();
    if (rot.at(p).cwiseAbs().maxCoeff() > 0 || std::floor(x - 1e-3) != std::floor(x + 1e-3))
      continue;
    EXPECT_LT((dense_psi(beam, th, 2, true, P) - P).norm(), 1e-7 * P.norm()) << "theta " << th;
    auto centred = [&](double h) {
      return Eigen::MatrixXd(
          (dense_psi(beam, th + h, 2, true, P) - dense_psi(beam, th - h, 2, true, P)) / (2 * h));
    };
    const Eigen::MatrixXd fd = centred(d);
    for (int j = 0; j < 2; ++j)
      EXPECT_LT((fd.col(j) - D.col(j)).norm(), 3e-5 * D.col(j).norm())
          << "theta " << th << " mode " << j;
    // The static mode, M-orthogonalized against the eigenmodes, is a small difference of nearly
    // parallel vectors: the dense solve's round-off in it, divided by the step, is 1e-4 of its
    // derivative at a step of 1e-5 (measured), and near the range's end it also turns fast (MAC
    // 0.887 over 1 mm). Richardson's extrapolation of steps 1e-4 and 2e-4 removes the h² term with
    // steps at which the round-off is 1e-5 of it (worst 4.4e-5, 0.5 mm from a node).
    ++checked;
    const double le = beam.element_length();
    if (std::floor((th - 4e-4) / le) != std::floor((th + 4e-4) / le))
      continue;  // a node inside the stencil
    const Eigen::VectorXd rich = (4 * centred(1e-4).col(2) - centred(2e-4).col(2)) / 3;
    ++checked_static;
    worst_static = std::max(worst_static, (rich - D.col(2)).norm() / D.col(2).norm());
    EXPECT_LT((rich - D.col(2)).norm(), 1e-4 * D.col(2).norm()) << "theta " << th << " static mode";
  }
  std::printf(
      "  the static mode's Psi_theta against the dense Richardson difference: worst %.2e at %d "
      "points\n",
      worst_static, checked_static);
  EXPECT_GE(checked, 20);
  EXPECT_GE(checked_static, 15);
}

using test::Exec;
using test::exists;
/// gmp-build under the launcher FindMPI found ("mpiexec [flags] -n"): args start with the rank count.
Exec run(const std::string& args) {
  return test::run_command(std::string(GMP_MPIEXEC) + " " + args);
}

TEST(BuilderExecutable, AMechanismInputRefusesWhatItDoesNotSupportAndBadReductions) {
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string out = ::testing::TempDir() + "/crank_fail.h5";
  std::remove(out.c_str());
  // A mechanism input without [reduction]: case S's with that section cut out.
  const std::string no_reduction = ::testing::TempDir() + "/arm_no_reduction.toml";
  {
    std::ifstream in(kSrc + "/inputs/two_link_arm_servo.toml");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t a = text.find("\n[reduction]"), b = text.find("\n[integrator]");
    ASSERT_TRUE(a != std::string::npos && b != std::string::npos && a < b);
    std::ofstream(no_reduction) << text.substr(0, a) << text.substr(b);
  }
  const struct {
    std::string args, expect, file = "slider_crank.toml";
  } cases[] = {
      {"--split-nodes", "--split-nodes: coordinate phi1 of " + kSrc +
                            "/inputs/slider_crank.toml has no breaks to split"},
      {"--set 'reduction.basis=\"body\"'",
       "reduction.basis: unknown value \"body\"; known: \"gmp\", \"fixed\", \"frozen\""},
      {"--set reduction.eigenmodes=40",
       "reduction.eigenmodes: must lie in [0, 14] (at most 16 modes in all), got 40"},
      {"--set reduction.grid_points=1", "reduction.grid_points: must lie in [2, 100000000], got 1"},
      {"--set reduction.periodic=false", "reduction.range: missing key"},
      {"--set reduction.stress_stiffening=3",
       "reduction.stress_stiffening: must be true or false, got integer 3"},
      {"", "no [reduction] section", no_reduction},
      // Several rigid coordinates: what the tensor grid does not do yet, and a bad grid.
      {"--set reduction.participation='\"paths\"'", "reduction.participation must be \"none\"",
       "two_link_arm.toml"},
      {"--set reduction.prestress='\"tangent\"'", "stress stiffening takes the stress part alone",
       "two_link_arm.toml"},
      {"--split-nodes", "--split-nodes and --grid-points are for one coordinate",
       "two_link_arm.toml"},
      {"--set reduction.grid.theta2.grid_points=1",
       "reduction.grid.theta2.grid_points: must lie in [2, 100000000], got 1", "two_link_arm.toml"},
      {"--set reduction.grid.theta1.invariant=false --set reduction.grid.theta1.range=[0.5,0.1]",
       "reduction.grid.theta1.range: with periodic = true, give the start only: range = [min]",
       "two_link_arm.toml"},
      {"--set reduction.grid.theta2.range=[0.5,0.1]",
       "reduction.grid.theta2.range: must be [min, max] with min < max", "two_link_arm.toml"},
      // A grid that excludes where the coordinate starts: free (the arm's elbow, at 0), imposed
      // (the slider beam's slide, at 0.2 m).
      {"--set reduction.grid.theta2.range=[0.2,1.8]",
       "reduction.grid.theta2.range: coordinate theta2 starts at 0 (where the geometry puts it at "
       "t = 0), outside the grid [0.2, 1.8]: widen the range to include it",
       "two_link_arm_servo.toml"},
      {"--set reduction.range=[0.21,0.25]",
       "reduction.range: coordinate theta starts at 0.2 (where the geometry puts it at t = 0), "
       "outside the grid [0.21, 0.25]",
       "slider_beam_2eig.toml"},
  };
  for (const auto& c : cases) {
    const std::string input = c.file[0] == '/' ? c.file : kSrc + "/inputs/" + c.file;
    const Exec e = run("2 " + build + " " + input + " -o " + out + " " + c.args);
    EXPECT_EQ(e.code, 2) << c.args << "\n" << e.output;
    EXPECT_NE(e.output.find(c.expect), std::string::npos) << c.args << "\n" << e.output;
    EXPECT_FALSE(exists(out)) << c.args;
    EXPECT_FALSE(exists(out + ".partial")) << c.args << ": a refused input leaves no checkpoint";
  }
}

TEST(BuilderExecutable, AGridTheInputsMotionLeavesIsWarnedAndTheRunSaysWhereItLeaves) {
  // The slider beam on [0.17, 0.25] m: its slide θ = 0.2 + 0.04 sin(20πt) first falls below 0.17
  // at t* = (π + asin(3/4)) / (20π) = 0.063497 s; gmp-build warns and builds, and the run stops
  // at the first step past t* (h = 2e-5 s), naming the coordinate, the grid and the time.
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string db = ::testing::TempDir() + "/narrow.h5", out = db + ".csv";
  std::remove(db.c_str()), std::remove(out.c_str());
  const Exec b = run("2 " + build + " " + kSrc + "/inputs/slider_beam_2eig.toml -o " + db +
                     " --set reduction.range=[0.17,0.25] --set reduction.grid_points=11");
  ASSERT_EQ(b.code, 0) << b.output;
  const double t_star = (M_PI + std::asin(0.75)) / (20 * M_PI);
  auto time_in = [](const std::string& text, const std::string& after) {
    const size_t at = text.find(after);
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + after.size()));
  };
  EXPECT_NE(b.output.find("warning: coordinates.theta.motion leaves the grid [0.17, 0.25] at t = "),
            std::string::npos)
      << b.output;
  const double warned = time_in(b.output, "leaves the grid [0.17, 0.25] at t = ");
  EXPECT_GE(warned, t_star);
  EXPECT_LT(warned, t_star + 2e-5);
  const Exec sim = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-sim " + db + " -o " + out);
  EXPECT_EQ(sim.code, 1) << sim.output;
  EXPECT_NE(sim.output.find("theta = 0.1699"), std::string::npos) << sim.output;
  const double stopped =
      time_in(sim.output, "lies outside the database's grid [0.17, 0.25] at t = ");
  EXPECT_GE(stopped, t_star) << sim.output;
  EXPECT_LT(stopped, t_star + 2e-5) << sim.output;
  EXPECT_FALSE(exists(out)) << "a failed run writes nothing";
  std::remove(db.c_str());
}

TEST(BuilderExecutable, FailuresLeaveNoDatabaseAndExitNonZero) {
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/slider_beam_2eig.toml";
  const std::string out = ::testing::TempDir() + "/fail.h5";
  std::remove(out.c_str());
  std::system(
      ("rm -rf " + out + ".partial").c_str());  // left by an earlier, failed run of this test

  // An eigensolver limited to one iteration of a small basis cannot converge. The solve throws
  // half-way, and PETSc's -malloc_dump lists at PetscFinalize whatever was not freed: nothing.
  Exec e =
      run("2 " + build + " " + input + " -o " + out + " -- -eps_max_it 1 -eps_ncv 9 -malloc_dump");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("eigensolver converged"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("theta ="), std::string::npos) << e.output;
  EXPECT_FALSE(std::regex_search(e.output, std::regex(R"(\[ *[0-9]+\] *[0-9]+ bytes )")))
      << "PETSc objects leaked on the error path:\n"
      << e.output;
  EXPECT_FALSE(exists(out));
  std::system(("rm -rf " + out + ".partial").c_str());

  // Bad input: exit code 2, the key named, nothing written.
  std::ifstream f(input);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string bad = ss.str();
  bad.replace(bad.find("rho_inf = 0.95"), 14, "rho_inf = 1.5");
  const std::string bad_path = ::testing::TempDir() + "/bad_builder.toml";
  std::ofstream(bad_path) << bad;
  e = run("2 " + build + " " + bad_path + " -o " + out);
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("integrator.rho_inf"), std::string::npos) << e.output;
  EXPECT_FALSE(exists(out));

  e = run("2 " + build + " " + input + " -o " + out + " --ranks-per-point 3");
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_FALSE(exists(out));

  // A coordinate declared invariant that is not (the arm's elbow, θ2, bends it): the build stops at
  // the check of its samples, names it, and writes no database.
  e = run("2 " + build + " " + kSrc + "/inputs/two_link_arm.toml -o " + out +
          " --set reduction.grid.theta1.invariant=false --set reduction.grid.theta1.grid_points=4"
          " --set reduction.grid.theta2.invariant=true");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_NE(e.output.find(
                "reduction.grid.theta2.invariant = true, but the reduced matrices change with it"),
            std::string::npos)
      << e.output;
  EXPECT_FALSE(exists(out));
  std::system(("rm -rf " + out + ".partial").c_str());

  // A static mode for a load that the held joints carry alone (a force on the held crank): the
  // build stops and says why, and writes no database.
  std::ifstream crank(kSrc + "/inputs/slider_crank.toml");
  std::stringstream cs;
  cs << crank.rdbuf()
     << "\n[[loads]]\nname = \"tip\"\ntype = \"force\"\nframe = \"crank.A\"\nforce = [0.0, "
        "-20.0]\n";
  const std::string tip_path = ::testing::TempDir() + "/crank_tip_load.toml";
  std::ofstream(tip_path) << cs.str();
  e = run("2 " + build + " " + tip_path + " -o " + out +
          " --set 'reduction.static_loads=[\"tip\"]'");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_NE(
      e.output.find(
          "the static mode of load \"tip\" is zero: with the coordinate held the joints carry the "
          "load and nothing deforms"),
      std::string::npos)
      << e.output;
  EXPECT_FALSE(exists(out));
  std::system(("rm -rf " + out + ".partial").c_str());

  // An existing database is kept unless --force.
  std::ofstream(out) << "keep me";
  e = run("1 " + build + " " + input + " -o " + out);
  EXPECT_EQ(e.code, 2) << e.output;
  std::ifstream kept(out);
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "keep me");
  e = run("1 " + build + " " + input + " -o " + out + " --force --grid-points 3");
  EXPECT_EQ(e.code, 0) << e.output;
  EXPECT_EQ(std::system(("h5dump -H " + out + " > /dev/null").c_str()), 0);
  std::remove(out.c_str());
}

TEST(BuilderExecutable, OurOptionsAreCheckedAndPetscOptionsFollowTheDoubleDash) {
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/slider_beam_2eig.toml";
  const std::string out = ::testing::TempDir() + "/options.h5";
  std::remove(out.c_str());
  std::system(("rm -rf " + out + ".partial").c_str());
  // Misspelt options are errors, not silently ignored (this once built 101 points).
  Exec e = run("1 " + build + " " + input + " -o " + out + " --grid-point 3 --forse");
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("--forse"), std::string::npos) << e.output;
  EXPECT_FALSE(exists(out));
  // A PETSc option before "--" is refused with a hint (it once swallowed the input file's name).
  e = run("1 " + build + " -log_view " + input + " -o " + out);
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("go after \"--\""), std::string::npos) << e.output;
  // Values are checked with the range in the message.
  e = run("1 " + build + " " + input + " -o " + out + " --grid-points 1");
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("--grid-points"), std::string::npos) << e.output;
  EXPECT_FALSE(exists(out));
  // After "--" PETSc gets its options: -log_view prints our stages.
  e = run("2 " + build + " " + input + " -o " + out + " --grid-points 3 -- -log_view");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("GMP eigensolve"), std::string::npos) << e.output;
  EXPECT_TRUE(exists(out));
  std::remove(out.c_str());
}

/// The checkpoint files (points_<rank>_<pid>) of an interrupted build.
std::vector<std::string> checkpoint_files(const std::string& partial) {
  std::vector<std::string> files;
  FILE* ls = popen(("ls " + partial + "/points_* 2>/dev/null").c_str(), "r");
  char line[4096];
  while (ls && std::fgets(line, sizeof line, ls))
    files.emplace_back(std::string(line, std::strlen(line) - 1));
  if (ls) pclose(ls);
  return files;
}

TEST(BuilderExecutable, ADamagedCheckpointIsReportedAndItsPointsComputedAgain) {
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/slider_beam_2eig.toml";
  const std::string out = ::testing::TempDir() + "/damaged_checkpoint.h5",
                    partial = out + ".partial";
  std::remove(out.c_str());
  std::system(("rm -rf " + partial).c_str());
  Exec e = run("2 " + build + " " + input + " -o " + out + " --abort-after 15");
  ASSERT_NE(e.code, 0) << e.output;
  const std::vector<std::string> files = checkpoint_files(partial);
  ASSERT_GE(files.size(), 1u);
  // 1. The length of a file's first record overflows when 24 bytes are added to it (this once
  //    made the reader run off the end of its buffer).
  {
    std::fstream f(files[0], std::ios::binary | std::ios::in | std::ios::out);
    const uint64_t huge = ~uint64_t(0) - 7;
    f.seekp(8);
    f.write(reinterpret_cast<const char*>(&huge), 8);
  }
  // 2. A changed byte inside a record of the last file (its checksum fails).
  {
    std::fstream f(files.back(), std::ios::binary | std::ios::in | std::ios::out);
    f.seekg(0, std::ios::end);
    const std::streamoff size = f.tellg();
    f.seekg(size / 2);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x5a);
    f.seekp(size / 2);
    f.write(&c, 1);
  }
  // 3. A foreign file with our magic and a length beyond its end, and one of random bytes.
  std::ofstream(partial + "/points_99_1", std::ios::binary)
      << "GMPPNT03\xff\xff\xff\xff\xff\xff\xff\x7f";
  std::ofstream(partial + "/points_98_1", std::ios::binary) << std::string(1000, '\x42');
  e = run("2 " + build + " " + input + " -o " + out + " --resume");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("damaged, truncated or foreign records"), std::string::npos) << e.output;
  const test::H5Reader a(out), b(db("2eig.h5"));
  for (const std::string& name : b.datasets())
    EXPECT_EQ(relative_difference(a.read(name), b.read(name)), 0.0) << name;
  std::remove(out.c_str());
}

TEST(BuilderExecutable, ABuildKilledPartWayResumesToTheSameDatabase) {
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/slider_beam_2eig.toml";
  const std::string out = ::testing::TempDir() + "/resumed.h5", partial = out + ".partial";
  std::remove(out.c_str());
  std::system(("rm -rf " + partial).c_str());
  // Rank 0 dies (like a killed process) after 15 points.
  Exec e = run("2 " + build + " " + input + " -o " + out + " --abort-after 15");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_FALSE(exists(out));
  EXPECT_TRUE(exists(partial));
  // A plain rerun refuses to throw the points away; --resume goes on from them.
  e = run("2 " + build + " " + input + " -o " + out);
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("--resume"), std::string::npos) << e.output;
  e = run("2 " + build + " " + input + " -o " + out + " --resume");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("resuming:"), std::string::npos) << e.output;
  EXPECT_FALSE(exists(partial)) << "the checkpoint goes once the database is in place";
  const test::H5Reader a(out), b(db("2eig.h5"));
  for (const std::string& name : b.datasets())
    EXPECT_EQ(relative_difference(a.read(name), b.read(name)), 0.0) << name;
  std::remove(out.c_str());
}

TEST(BuilderExecutable, ATensorGridBuildKilledPartWayResumesToTheSameDatabase) {
  // The arm's small full (theta1, theta2) grid, 6 x 7 (make_databases.sh builds it without
  // interruption): rank 0 dies after 10 points; the checkpoint keys each point by both coordinates,
  // and the resumed build gives the same database, bit for bit.
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/two_link_arm.toml";
  const std::string args =
      " --set reduction.grid.theta1.invariant=false --set reduction.grid.theta1.grid_points=6"
      " --set reduction.grid.theta2.grid_points=7";
  const std::string out = ::testing::TempDir() + "/arm_resumed.h5", partial = out + ".partial";
  std::remove(out.c_str());
  std::system(("rm -rf " + partial).c_str());
  Exec e = run("2 " + build + " " + input + " -o " + out + args + " --abort-after 10");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_FALSE(exists(out));
  EXPECT_TRUE(exists(partial));
  e = run("2 " + build + " " + input + " -o " + out + args + " --resume");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("resuming:"), std::string::npos) << e.output;
  EXPECT_FALSE(exists(partial));
  const test::H5Reader a(out), b(db("arm_small_np2.h5"));
  for (const std::string& name : b.datasets())
    EXPECT_EQ(relative_difference(a.read(name), b.read(name)), 0.0) << name;
  std::remove(out.c_str());
}

TEST(BuilderExecutable, ATensorGridIsRefinedPerAxisAndItsPointsAreThoseOfAnyGrid) {
  // The arm from 9 points of theta2 (theta1 invariant), refined to 1e-2: midpoints go into theta2's
  // list, the grid stays the tensor product of /axes (the runtime needs it), the last round's
  // midpoints meet the tolerance, and a point is the same whichever grid it was computed for
  // (every point is walked from the initial pose): at the 9 first points, the refined database's
  // basis-free tables are bit for bit the 9-point database's.
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/two_link_arm.toml",
                    nine = " --set reduction.grid.theta2.grid_points=9";
  const std::string out = ::testing::TempDir() + "/arm_refined.h5",
                    coarse = ::testing::TempDir() + "/arm_nine.h5";
  Exec e =
      run("2 " + build + " " + input + " -o " + out + " --force" + nine + " --refine-tol 1e-2");
  ASSERT_EQ(e.code, 0) << e.output;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(e.output, m, std::regex("refined grid: 3 x ([0-9]+) = ([0-9]+) points")))
      << e.output;
  const int n2 = std::stoi(m[1]);
  EXPECT_GT(n2, 9);
  // The last round's largest error, below the tolerance.
  double last = 1.0;
  const std::regex largest("largest error ([0-9.e+-]+)");
  for (std::sregex_iterator it(e.output.begin(), e.output.end(), largest), end; it != end; ++it)
    last = std::stod((*it)[1]);
  EXPECT_LT(last, 1e-2) << e.output;
  e = run("2 " + build + " " + input + " -o " + coarse + " --force" + nine);
  ASSERT_EQ(e.code, 0) << e.output;
  const test::H5Reader r(out), c(coarse);
  const test::Array axis = r.read("/axes/theta2"), theta = r.read(db::kTheta),
                    theta9 = c.read(db::kTheta);
  ASSERT_EQ(static_cast<int>(axis.data.size()), n2);
  EXPECT_TRUE(std::is_sorted(axis.data.begin(), axis.data.end()));
  ASSERT_EQ(theta.points(), 3 * n2);
  for (int p = 0; p < theta.points(); ++p)
    EXPECT_EQ(theta.data[2 * p + 1], axis.data[p % n2]) << "row-major, theta2 fastest";
  const test::Array m0 = r.read(db::kM0), m0_9 = c.read(db::kM0), K = r.read(db::kStiffness),
                    K9 = c.read(db::kStiffness), y0 = r.read(db::kY0), y0_9 = c.read(db::kY0);
  int shared = 0;
  for (int q = 0; q < theta9.points(); ++q)
    for (int p = 0; p < theta.points(); ++p) {
      if (theta.data[2 * p] != theta9.data[2 * q] ||
          theta.data[2 * p + 1] != theta9.data[2 * q + 1])
        continue;
      ++shared;
      for (int k = 0; k < 4; ++k)
        EXPECT_EQ(m0.data[4 * p + k], m0_9.data[4 * q + k]) << "m0 at row " << p;
      EXPECT_EQ(K.at(p).diagonal(), K9.at(q).diagonal()) << "K's diagonal at row " << p;
      EXPECT_EQ(y0.at(p), y0_9.at(q)) << "y0 at row " << p;
    }
  EXPECT_EQ(shared, 27) << "the 9-point grid's points are all in the refined one";
  std::remove(out.c_str());
  std::remove(coarse.c_str());
}

TEST(BuilderExecutable, AMechanismBuildKilledPartWayResumesToTheSameDatabase) {
  // The crank refined from 16 points to 1e-2 (tests/builder/make_databases.sh builds the same
  // without interruption): rank 0 dies after 30 new points, in the second refinement round. The
  // resumed build takes the checkpoint's points (uniform and refined) and gives the same database.
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  const std::string input = kSrc + "/inputs/slider_crank.toml",
                    args = " --grid-points 16 --refine-tol 1e-2";
  const std::string out = ::testing::TempDir() + "/crank_resumed.h5", partial = out + ".partial";
  std::remove(out.c_str());
  std::system(("rm -rf " + partial).c_str());
  Exec e = run("2 " + build + " " + input + " -o " + out + args + " --abort-after 30");
  EXPECT_NE(e.code, 0) << e.output;
  EXPECT_FALSE(exists(out));
  EXPECT_TRUE(exists(partial));
  e = run("2 " + build + " " + input + " -o " + out + args);
  EXPECT_EQ(e.code, 2) << e.output;
  EXPECT_NE(e.output.find("--resume"), std::string::npos) << e.output;
  e = run("2 " + build + " " + input + " -o " + out + args + " --resume");
  ASSERT_EQ(e.code, 0) << e.output;
  const std::smatch m = [&] {
    std::smatch x;
    std::regex_search(e.output, x, std::regex("resuming: ([0-9]+) points"));
    return x;
  }();
  ASSERT_EQ(m.size(), 2u) << e.output;
  EXPECT_GE(std::stoi(m[1]), 30) << "rank 0's 30 points and what rank 1 had done by then";
  EXPECT_FALSE(exists(partial)) << "the checkpoint goes once the database is in place";
  const test::H5Reader a(out), b(db("crank_refined_np2.h5"));
  for (const std::string& name : b.datasets()) {
    const test::Array x = a.read(name), y = b.read(name);
    ASSERT_EQ(x.dims, y.dims) << name;
    EXPECT_LE(relative_difference(x, y), 1e-12) << name;
  }
  std::remove(out.c_str());
}

TEST(BuilderExecutable, SigtermStopsAfterThePointAtHandAndTheBuildResumes) {
  // A model large enough to be caught mid-build: 3000 elements, 241 points (about 3.5 s on 2 ranks).
  std::ifstream f(kSrc + "/inputs/slider_beam_1eig_1static.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("elements = 30"), 13, "elements = 3000");
  const std::string input = ::testing::TempDir() + "/big.toml",
                    out = ::testing::TempDir() + "/big.h5", partial = out + ".partial",
                    ref = ::testing::TempDir() + "/big_ref.h5";
  std::ofstream(input) << text;
  std::remove(out.c_str());
  std::remove(ref.c_str());
  std::system(("rm -rf " + partial + " " + ref + ".partial").c_str());
  const std::string build = std::string(GMP_BIN_DIR) + "/gmp-build";
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(GMP_MPIEXEC) + " 2 " + build + " " + input +
                            " -o " + out + " --grid-points 241";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), (char*)nullptr);
    _exit(127);
  }
  // Wait until a few points are on disk, then ask the job to stop.
  for (int i = 0; i < 400; ++i) {
    FILE* ls = popen(("cat " + partial + "/points_* 2>/dev/null | wc -c").c_str(), "r");
    long bytes = 0;
    if (ls) {
      if (std::fscanf(ls, "%ld", &bytes) != 1) bytes = 0;
      pclose(ls);
    }
    if (bytes > 2 * 3000 * 8 * 2 * 2 * 4) break;  // a few records of Ψ and Ψ,θ
    usleep(10000);
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  if (exists(out))  // (mpirun may report the signal it forwarded after the ranks succeeded)
    GTEST_SKIP() << "the build finished before the signal arrived (machine too fast for this test)";
  std::printf("  interrupted build: %s %d\n", WIFEXITED(status) ? "exit code" : "signal",
              WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
  EXPECT_FALSE(exists(out));
  ASSERT_TRUE(exists(partial));
  Exec e = run("2 " + build + " " + input + " -o " + out + " --grid-points 241 --resume");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("resuming:"), std::string::npos) << e.output;
  e = run("2 " + build + " " + input + " -o " + ref + " --grid-points 241");
  ASSERT_EQ(e.code, 0) << e.output;
  const test::H5Reader a(out), b(ref);
  for (const std::string& name : b.datasets())
    EXPECT_EQ(relative_difference(a.read(name), b.read(name)), 0.0) << name;
  std::remove(out.c_str());
  std::remove(ref.c_str());
}

}  // namespace
}  // namespace gmp
