// The mechanism model and its full-order solution against numbers from outside the code: exact
// circles and the elastica (statics), closed-form beam frequencies, rigid-motion invariance,
// energy conservation at the integrator's order, and the cases' checks (slider-crank kinematics,
// work balance and Simeon's deflection; spin-up stiffening and centrifugal stretch; the two-link
// arm's joint torques against the moment of gravity).
#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "reference/dae_solver.hpp"
#include "reference/fom.hpp"
#include "reference/static_solver.hpp"

namespace gmp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string input(const std::string& name) {
  return std::string(GMP_SOURCE_DIR) + "/inputs/" + name;
}

/// A unit cantilever (L = 1 m, EI = 1 N m², EA = 1e5 N, ρA = 1 kg/m) of n elements, clamped at
/// the origin along x, with `extra` TOML (loads, joints) appended.
std::string cantilever(int n, const std::string& root, const std::string& extra) {
  return "[ground]\npoints = { L = [1.0, 0.0] }\n"
         "[bodies.beam]\ntype = \"beam\"\nlength = 1.0\nelements = " +
         std::to_string(n) +
         "\nyoungs_modulus = 1e7\ndensity = 100.0\narea = 1e-2\ninertia = 1e-7\nstart = [0.0, "
         "0.0]\nangle = 0.0\n"
         "[joints.root]\ntype = \"" +
         root + "\"\na = \"ground\"\nb = \"beam.start\"\n" + extra +
         "[[outputs]]\nname = \"x\"\nkind = \"position\"\npoint = \"beam.end\"\ncomponent = \"x\"\n"
         "[integrator]\nrho_inf = 1.0\nstep = 1e-3\nt_end = 1.0\n";
}

Eigen::Vector2d static_tip(int n, const std::string& load, int increments) {
  const Mechanism m(parse_mechanism(cantilever(n, "weld", load), "cantilever"));
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  const StaticResult r = solve_static(m, 0.0, q0, increments);
  return m.frame_position("beam.end", r.q);
}

TEST(MechanismStatics, ATipMomentBendsTheCantileverIntoACircle) {
  // κ = M / EI; the tip of the circle of length L: (sin κL / κ, (1 − cos κL) / κ).
  std::printf("  kappa L   elements   |tip error| [m]   order\n");
  for (double kl : {M_PI / 2, M_PI, 2 * M_PI}) {
    double previous = 0.0;
    for (int n : {4, 8, 16, 32}) {
      const std::string load =
          "[[loads]]\ntype = \"moment\"\nframe = \"beam.end\"\nmoment = " + std::to_string(kl) +
          "\n";
      const Eigen::Vector2d tip = static_tip(n, load, 8 * int(std::ceil(kl)));
      const Eigen::Vector2d exact(std::sin(kl) / kl, (1 - std::cos(kl)) / kl);
      const double e = (tip - exact).norm();
      const double order = previous > 0 ? std::log2(previous / e) : 0.0;
      std::printf("  %6.3f   %8d   %15.3e   %5.2f\n", kl, n, e, order);
      if (n == 32) {
        EXPECT_LT(e, 1e-3 * kl) << "kappa L = " << kl;
      }
      // (below 1e-6 m the static solver's tolerance shows: 1.7e-7 m at κL = π/2, 32 elements)
      if (previous > 0 && e > 1e-6) {
        EXPECT_GT(order, 3.5) << "kappa L = " << kl << ", n = " << n;
      }
      previous = e;
    }
  }
}

/// The elastica of a cantilever under a dead transverse tip force with P L²/EI = α, by shooting:
/// EI θ'' = P cos θ, θ(0) = 0, θ'(L) = 0 (θ the tangent angle), then x, y by quadrature. RK4.
Eigen::Vector2d elastica_tip(double alpha) {
  auto shoot = [&](double c, Eigen::Vector2d* tip) {
    const int steps = 4000;
    const double h = 1.0 / steps;
    Eigen::Vector4d y(0.0, c, 0.0, 0.0);  // θ, θ', x, y
    auto f = [&](const Eigen::Vector4d& z) {
      return Eigen::Vector4d(z(1), alpha * std::cos(z(0)), std::cos(z(0)), std::sin(z(0)));
    };
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector4d k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2),
                            k4 = f(y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    if (tip) *tip = y.tail<2>();
    return y(1);
  };
  double c0 = -alpha, c1 = -0.9 * alpha, f0 = shoot(c0, nullptr), f1 = shoot(c1, nullptr);
  for (int it = 0; it < 50 && std::abs(f1) > 1e-14; ++it) {
    const double c2 = c1 - f1 * (c1 - c0) / (f1 - f0);
    c0 = c1, f0 = f1, c1 = c2, f1 = shoot(c1, nullptr);
  }
  Eigen::Vector2d tip;
  shoot(c1, &tip);
  return tip;
}

TEST(MechanismStatics, ADeadTipForceGivesTheElastica) {
  const Eigen::Vector2d exact = elastica_tip(1.0);
  std::printf("  elastica, P L^2/EI = 1: deflection %.6f L, shortening %.6f L\n", -exact.y(),
              1 - exact.x());
  // The published deflection, 0.30172 L (Mattiasson 1981), checks the shooting itself.
  EXPECT_NEAR(-exact.y(), 0.30172, 1e-5);
  double previous = 0.0;
  for (int n : {2, 4, 8, 16}) {
    const Eigen::Vector2d tip = static_tip(
        n, "[[loads]]\ntype = \"force\"\nframe = \"beam.end\"\nforce = [0.0, -1.0]\n", 5);
    // The axial stretch under the force's axial part, P sinθ / EA ≲ 1e-5, is part of the model.
    const double e = (tip - exact).norm();
    std::printf("  elements %2d: deflection %.7f, shortening %.7f, |error| %.3e\n", n, -tip.y(),
                1 - tip.x(), e);
    if (previous > 0) {
      EXPECT_LT(e, previous) << n;
    }
    previous = e;
  }
  EXPECT_LT(previous, 2e-5);
}

/// The lowest constrained eigenfrequencies [rad/s] about the initial state (dense; small models).
VectorXd frequencies(const Mechanism& m, int count) {
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  Model::Sparse K, M, B;
  m.stiffness(q0, K);
  m.mass(0.0, q0, M);
  m.constraint_jacobian(0.0, q0, B);
  const MatrixXd N = Eigen::FullPivLU<MatrixXd>(MatrixXd(B)).kernel();
  const MatrixXd Kr = N.transpose() * MatrixXd(K) * N, Mr = N.transpose() * MatrixXd(M) * N;
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(0.5 * (Kr + Kr.transpose()),
                                                        0.5 * (Mr + Mr.transpose()));
  return es.eigenvalues().head(count).cwiseSqrt();
}

TEST(MechanismDynamics, BeamFrequenciesMatchTheClosedForms) {
  // EI = 1, ρA = 1, L = 1: pinned–pinned ω_k = (kπ)², clamped–free ω_k = β_k², β = 1.8751, 4.6941.
  const std::string pinned_end =
      "[joints.tip]\ntype = \"revolute\"\na = \"ground.L\"\nb = \"beam.end\"\n";
  const double pp_exact[2] = {M_PI * M_PI, 4 * M_PI * M_PI};
  const double cf_exact[2] = {1.875104068711961 * 1.875104068711961,
                              4.694091132974175 * 4.694091132974175};
  VectorXd pp_prev, cf_prev;
  for (int n : {4, 8, 16}) {
    const VectorXd pp =
        frequencies(Mechanism(parse_mechanism(cantilever(n, "revolute", pinned_end), "pp")), 2);
    const VectorXd cf = frequencies(Mechanism(parse_mechanism(cantilever(n, "weld", ""), "cf")), 2);
    for (int k = 0; k < 2; ++k) {
      const double epp = pp(k) / pp_exact[k] - 1, ecf = cf(k) / cf_exact[k] - 1;
      std::printf(
          "  %2d elements, mode %d: pinned-pinned %.8f (exact %.8f, rel. error %.2e), clamped-free "
          "%.8f "
          "(exact %.8f, %.2e) rad/s\n",
          n, k + 1, pp(k), pp_exact[k], epp, cf(k), cf_exact[k], ecf);
      EXPECT_GT(epp, -1e-12);  // consistent mass: the discrete frequencies lie above the exact ones
      EXPECT_GT(ecf, -1e-12);
      if (n == 16) {
        EXPECT_LT(epp, 2e-5);
        EXPECT_LT(ecf, 1e-5);
      }
      if (n > 4) {  // cubic elements: frequency errors fall as h⁴
        EXPECT_GT(std::log2((pp_prev(k) / pp_exact[k] - 1) / epp), 3.7)
            << n << " elements, mode " << k + 1;
        EXPECT_GT(std::log2((cf_prev(k) / cf_exact[k] - 1) / ecf), 3.7)
            << n << " elements, mode " << k + 1;
      }
    }
    pp_prev = pp, cf_prev = cf;
  }
}

TEST(MechanismDynamics, ARigidRotationOfTheUndeformedBeamHasNoElasticForce) {
  const BeamSection s{1.0, 8, 1e5, 1.0, 1.0};
  const AncfBeam beam(s);
  for (double angle : {0.0, 0.3, M_PI / 2, 2.0, M_PI, 4.0, 5.5, 2 * M_PI, 100.0}) {
    const VectorXd q = beam.straight({0.7, -1.3}, angle);
    double worst = 0.0, energy = 0.0;
    for (int e = 0; e < s.elements; ++e) {
      AncfBeam::Vec8 f;
      beam.element_force(q.segment<8>(4 * e), f, nullptr);
      worst = std::max(worst, f.lpNorm<Eigen::Infinity>());
      energy += beam.element_energy(q.segment<8>(4 * e));
    }
    // A strain of 1e-12 would give forces of EA·1e-12 = 1e-7 N: this is round-off.
    EXPECT_LT(worst, 1e-9) << "angle " << angle;
    EXPECT_LT(energy, 1e-20) << "angle " << angle;
  }
}

TEST(MechanismDynamics, AFreeBeamSpunAtConstantRateOnlyStretchesCentrifugally) {
  // A free undeformed beam (no joints) started in rigid rotation at ω about its centre. The exact
  // motion stays a rotation with the centrifugal stretch N(x) = ρAω²(L²/4 − x²)/2: starting
  // unstretched, its strain energy oscillates between 0 and 4 U_s, U_s = (ρAω²)² L⁵ / (240 EA),
  // and no bending appears. Generalized-α with ρ∞ = 1, 2 s (about 0.3 turns).
  const double omega = 1.0, L = 1.0, EA = 1e5, rhoA = 1.0;
  const std::string text =
      "[bodies.beam]\ntype = \"beam\"\nlength = 1.0\nelements = 8\nyoungs_modulus = 1e7\ndensity = "
      "100.0\n"
      "area = 1e-2\ninertia = 1e-7\nstart = [-0.5, 0.0]\nangle = 0.0\n"
      "[[outputs]]\nname = \"x\"\nkind = \"position\"\npoint = \"beam.end\"\ncomponent = \"x\"\n"
      "[integrator]\nrho_inf = 1.0\nstep = 1e-3\nt_end = 2.0\n";
  const Mechanism m(parse_mechanism(text, "spin"));
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  for (int i = 0; i < q0.size(); i += 2)
    v0.segment<2>(i) = omega * Eigen::Vector2d(-q0(i + 1), q0(i));  // ω × r
  GeneralizedAlphaDae solver(m, GeneralizedAlpha::from_rho_inf(1.0), 1e-3);
  DaeState s = solver.initialize(0.0, q0, v0);
  const double Us = std::pow(rhoA * omega * omega, 2) * std::pow(L, 5) / (240 * EA);
  const double T0 = m.kinetic_energy(v0);
  double U_max = 0.0, angle_err = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    solver.step(s);
    U_max = std::max(U_max, m.strain_energy(s.q));
    const Eigen::Vector2d tip = m.frame_position("beam.end", s.q),
                          root = m.frame_position("beam.start", s.q);
    const Eigen::Vector2d d = tip - root;
    angle_err = std::max(
        angle_err, std::abs(std::remainder(std::atan2(d.y(), d.x()) - omega * s.t, 2 * M_PI)));
  }
  std::printf(
      "  spinning free beam: max strain energy %.3e J (bound 4 U_s = %.3e J), kinetic %.4e J, "
      "chord angle "
      "off the rigid rotation by %.2e rad\n",
      U_max, 4 * Us, T0, angle_err);
  EXPECT_LT(U_max, 4.4 * Us);  // 10 % for the discretization of the axial vibration
  EXPECT_GT(U_max, 0.5 * Us);  // the stretch is there
  // The integrator's phase error, O((ωh)² ω t) = 2e-6 rad here (measured 4.7e-6).
  EXPECT_LT(angle_err, 5 * std::pow(omega * 1e-3, 2) * omega * 2.0);
}

TEST(MechanismDynamics, AMassOnASpringDamperOscillatesAsTheClosedForm) {
  // m = 2 kg hung from the ground by k = 800 N/m, c = 4 N s/m (ζ = c / (2√(km)) = 0.05), released
  // at the spring's rest length under gravity: y(t) = −δ (1 − e^{−ζω t}(cos ω_d t + ζω/ω_d sin ω_d t)),
  // δ = m g / k. The spring stays vertical, so the motion is one-dimensional.
  const double m = 2.0, k = 800.0, c = 4.0, g = 9.81;
  const std::string text =
      "[model]\ngravity = [0.0, -9.81]\n[ground]\npoints = { top = [0.0, 1.0] }\n"
      "[bodies.mass]\ntype = \"point_mass\"\nmass = 2.0\nposition = [0.0, 0.0]\n"
      "[force_elements.spring]\ntype = \"spring_damper\"\na = \"ground.top\"\nb = "
      "\"mass\"\nstiffness = 800.0\n"
      "damping = 4.0\n"
      "[[outputs]]\nname = \"y\"\nkind = \"position\"\npoint = \"mass\"\ncomponent = \"y\"\n"
      "[integrator]\nrho_inf = 1.0\nstep = 1e-4\nt_end = 1.0\n";
  const Mechanism model(parse_mechanism(text, "spring"));
  const double w = std::sqrt(k / m), zeta = c / (2 * std::sqrt(k * m)),
               wd = w * std::sqrt(1 - zeta * zeta);
  const double delta = m * g / k;
  double err = 0.0, y = 0.0;
  simulate_model(model, 1.0, 1e-4, 1.0, [&](const DaeState& s) {
    model.outputs(s.t, s.q, s.v, s.lambda, &y);
    const double exact =
        -delta *
        (1 - std::exp(-zeta * w * s.t) * (std::cos(wd * s.t) + zeta * w / wd * std::sin(wd * s.t)));
    err = std::max(err, std::abs(y - exact));
  });
  std::printf(
      "  mass on a spring-damper: max |y - closed form| = %.3e m (static deflection %.4f m)\n", err,
      delta);
  EXPECT_LT(err, 1e-5 * delta);  // the integrator's O((ωh)²) error: measured 2.4e-6 δ at ω h = 2e-3
}

/// A flexible pendulum: a beam pinned at the origin, horizontal at rest, a tip mass, gravity; no
/// drive, no damping. Returns max |E(t) − E(0)| / E_scale over 0.5 s with ρ∞ = 1.
double pendulum_energy_drift(double h) {
  const std::string text =
      "[model]\ngravity = [0.0, -9.81]\n"
      "[bodies.beam]\ntype = \"beam\"\nlength = 1.0\nelements = 4\nyoungs_modulus = 1e7\ndensity = "
      "100.0\n"
      "area = 1e-2\ninertia = 1e-5\nstart = [0.0, 0.0]\nangle = 0.0\n"
      "[bodies.bob]\ntype = \"point_mass\"\nmass = 0.5\nposition = [1.0, 0.0]\n"
      "[joints.pivot]\ntype = \"revolute\"\na = \"ground\"\nb = \"beam.start\"\n"
      "[joints.bob]\ntype = \"revolute\"\na = \"beam.end\"\nb = \"bob\"\n"
      "[coordinates.phi]\njoint = \"pivot\"\ndrive = \"free\"\n"
      "[[outputs]]\nname = \"phi\"\nkind = \"coordinate\"\ncoordinate = \"phi\"\n"
      "[integrator]\nrho_inf = 1.0\nstep = 1e-3\nt_end = 0.5\n";
  const Mechanism m(parse_mechanism(text, "pendulum"));
  double e0 = 0.0, drift = 0.0, scale = 0.0;
  simulate_model(m, 1.0, h, 0.5, [&](const DaeState& s) {
    const double e = m.kinetic_energy(s.v) + m.strain_energy(s.q) + m.gravity_potential(s.q);
    if (s.t == 0.0) e0 = e;
    scale = std::max(scale, m.kinetic_energy(s.v));
    drift = std::max(drift, std::abs(e - e0));
  });
  return drift / scale;
}

TEST(MechanismDynamics, AFreeMechanismConservesEnergyAtSecondOrder) {
  const double d1 = pendulum_energy_drift(2e-3), d2 = pendulum_energy_drift(1e-3),
               d3 = pendulum_energy_drift(5e-4);
  std::printf(
      "  energy drift / max kinetic energy: h = 2e-3: %.3e, 1e-3: %.3e, 5e-4: %.3e (orders %.2f, "
      "%.2f)\n",
      d1, d2, d3, std::log2(d1 / d2), std::log2(d2 / d3));
  EXPECT_LT(d2, 1e-3);
  EXPECT_GT(std::log2(d2 / d3), 1.8);
}

/// Runs a case (with --set changes) and calls `row(t, outputs, state)` at every step.
FomSummary run_case(
    const std::string& file, const std::vector<std::string>& sets, double t_end,
    const std::function<void(const Mechanism&, const DaeState&, const std::vector<double>&)>& row) {
  const MechanismSpec spec = read_mechanism(input(file), sets);
  const Mechanism m(spec);
  std::vector<double> y(m.output_names().size());
  return simulate_model(m, spec.integrator.rho_inf, spec.integrator.step, t_end,
                        [&](const DaeState& s) {
                          m.outputs(s.t, s.q, s.v, s.lambda, y.data());
                          row(m, s, y);
                        });
}

TEST(MechanismCases, SliderCrankFollowsItsKinematicsAndTheDriveDoesTheWork) {
  // Case C to φ1 = 15 rad (t = 0.125 s). Outputs: phi1, w_mid, x_B, torque.
  const double L1 = 0.15, L2 = 0.30;
  double x_err = 0.0, w_peak = 0.0, work = 0.0, prev_power = 0.0, w_at_15 = 0.0, x_at_15 = 0.0,
         energy = 0.0;
  run_case("slider_crank.toml", {}, 0.125,
           [&](const Mechanism& m, const DaeState& s, const std::vector<double>& y) {
             const double phi = y[0];
             const double x_rigid =
                 L1 * std::cos(phi) + std::sqrt(L2 * L2 - L1 * L1 * std::sin(phi) * std::sin(phi));
             x_err = std::max(x_err, std::abs(y[2] - x_rigid));
             w_peak = std::max(w_peak, std::abs(y[1]));
             const double power = y[3] * s.v(m.coordinate_dof("phi1"));
             if (s.t > 0) work += 0.5 * 2e-5 * (power + prev_power);
             prev_power = power;
             w_at_15 = y[1], x_at_15 = y[2];
             energy = m.kinetic_energy(s.v) + m.strain_energy(s.q);
           });
  std::printf(
      "  at phi1 = 15 rad: w_mid = %.4e m (Simeon's model: 1.893e-4), x_B = %.6f m (0.16974)\n",
      w_at_15, x_at_15);
  std::printf(
      "  peak |w_mid| %.3e m (estimate 1.3e-3), max |x_B - rigid| %.2e m, drive work %.6f J, "
      "energy %.6f J\n",
      w_peak, x_err, work, energy);
  // The rod's axial deformation under ~70 N: x_B within 0.1 mm of the rigid mechanism's.
  EXPECT_LT(x_err, 1e-4);
  EXPECT_NEAR(x_at_15, 0.16974, 1e-4);
  // Deflection: order and sign of Simeon's (different start and rod model), and of the estimate.
  EXPECT_GT(w_at_15, 0.5 * 1.893e-4);
  EXPECT_LT(w_at_15, 2.0 * 1.893e-4);
  EXPECT_GT(w_peak, 0.5 * 1.3e-3);
  EXPECT_LT(w_peak, 2.0 * 1.3e-3);
  // The drive's work is the mechanism's energy, less what ρ∞ = 0.9 dissipates (high modes only).
  EXPECT_NEAR(work / energy, 1.0, 2e-3);
}

TEST(MechanismCases, SliderCrankRodBendsAtThePinnedPinnedFrequencyInAnyCrankPosition) {
  // The case file's check: with the crank held and the block free along its guide, the rod's first
  // bending frequency is the pinned–pinned one, f = π/(2 L2²) √(EI/ρA) ≈ 203 Hz; the block only
  // lowers the axial modes. At φ1 = 0 and, with the mechanism drawn there (--set), at φ1 = 1 rad.
  const double L1 = 0.15, L2 = 0.30, EI = 2.0e11 * 3.41333e-10, rhoA = 7870 * 6.4e-5;
  const double f_exact = M_PI / (2 * L2 * L2) * std::sqrt(EI / rhoA);
  double f0 = 0.0;
  for (double phi : {0.0, 1.0}) {
    const double ax = L1 * std::cos(phi), ay = L1 * std::sin(phi);
    const double bx = ax + std::sqrt(L2 * L2 - ay * ay), rod = std::atan2(-ay, bx - ax);
    auto str = [](double x) {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", x);
      return std::string(b);
    };
    const MechanismSpec spec = read_mechanism(
        input("slider_crank.toml"),
        {"bodies.crank.angle=" + str(phi), "bodies.rod.start=[" + str(ax) + ", " + str(ay) + "]",
         "bodies.rod.angle=" + str(rod), "bodies.block.position=[" + str(bx) + ", 0.0]",
         "bodies.rod.elements=16"});
    const Mechanism m(spec);
    std::vector<double> f;
    const VectorXd w = frequencies(m, 3);
    for (int k = 0; k < 3; ++k) f.push_back(w(k) / (2 * M_PI));
    std::printf(
        "  slider-crank at phi1 = %.1f rad, crank held: lowest frequencies %.3f, %.3f, %.3f Hz "
        "(pinned-pinned bending %.3f Hz)\n",
        phi, f[0], f[1], f[2], f_exact);
    if (phi == 0.0) {  // the rod along the guide: exactly pinned–pinned (16 elements)
      EXPECT_NEAR(f[0] / f_exact, 1.0, 1e-5);
      EXPECT_NEAR(f[1] / (4 * f_exact), 1.0, 1e-4);  // the second bending mode, (2π)²
      f0 = f[0];
    } else {
      // Inclined, the rod's transverse motion at B has a part along the guide, so the block takes
      // part through the rod's axial compliance: a little lower (measured 1.3e-4).
      EXPECT_LT(f[0], f0);
      EXPECT_NEAR(f[0] / f_exact, 1.0, 1e-3);
    }
  }
}

/// One output of a case over [0, t_end], every `stride`-th step (so that runs at h and h/2 align).
std::vector<double> case_output(const std::string& file, std::vector<std::string> sets,
                                double t_end, int column, int stride = 1) {
  std::vector<double> y;
  long k = 0;
  run_case(file, sets, t_end,
           [&](const Mechanism&, const DaeState&, const std::vector<double>& out) {
             if (k++ % stride == 0) y.push_back(out[column]);
           });
  return y;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(MechanismConvergence, MeshAndStepRefinementConvergeOnTheCases) {
  struct Study {
    const char* file;
    std::vector<std::string> links;
    const char* name;
    double t_end, h;
    int column;
  };
  // The slider-crank through its start (w_mid), the spin-up past its peak (tip_w), the two-link arm
  // through its move (tip_dx).
  const Study studies[] = {
      {"slider_crank.toml", {"rod"}, "slider-crank w_mid", 0.06, 2e-5, 1},
      {"spin_up.toml", {"beam"}, "spin-up tip_w", 8.0, 1e-3, 1},
      {"two_link_arm.toml", {"link1", "link2"}, "two-link tip_dx", 0.5, 1e-4, 4}};
  for (const Study& st : studies) {
    auto mesh = [&](int n) {
      std::vector<std::string> sets;
      for (const std::string& l : st.links)
        sets.push_back("bodies." + l + ".elements=" + std::to_string(n));
      return sets;
    };
    const auto y4 = case_output(st.file, mesh(4), st.t_end, st.column),
               y8 = case_output(st.file, mesh(8), st.t_end, st.column),
               y16 = case_output(st.file, mesh(16), st.t_end, st.column),
               y32 = case_output(st.file, mesh(32), st.t_end, st.column);
    const double e4 = max_diff(y4, y32), e8 = max_diff(y8, y32), e16 = max_diff(y16, y32);
    // Step: h, h/2, h/4 on 8 elements, compared at the steps of h.
    auto step = [&](int div) {
      std::vector<std::string> sets = mesh(8);
      char b[64];
      std::snprintf(b, sizeof b, "integrator.step=%.17g", st.h / div);
      sets.push_back(b);
      return case_output(st.file, sets, st.t_end, st.column, div);
    };
    const auto s1 = step(1), s2 = step(2), s4 = step(4);
    const double d1 = max_diff(s1, s2), d2 = max_diff(s2, s4);
    std::printf(
        "  %s: mesh 4/8/16 vs 32: %.3e %.3e %.3e (orders %.2f, %.2f); step h vs h/2 %.3e, h/2 vs "
        "h/4 %.3e "
        "(order %.2f)\n",
        st.name, e4, e8, e16, std::log2(e4 / e8), std::log2(e8 / e16), d1, d2, std::log2(d1 / d2));
    EXPECT_GT(std::log2(e4 / e8), 1.5) << st.name;
    EXPECT_GT(std::log2(e8 / e16), 1.5) << st.name;
    if (st.column == 4) {
      // The two-link arm's start is an equilibrium only to within the links' axial stretch under
      // gravity (below a micrometre, the case file says); the fast axial vibration it starts is
      // not resolved by any of these steps and sets a floor of 2.3e-7 m (measured) on the step's
      // share: below a micrometre at every step.
      EXPECT_LT(d1, 1e-6) << st.name;
      EXPECT_LT(d2, 1e-6) << st.name;
    } else {
      EXPECT_NEAR(std::log2(d1 / d2), 2.0, 0.3) << st.name;  // generalized-α is second order
    }
  }
}

TEST(MechanismCases, SpinUpStaysBoundedWithTheCentrifugalStretch) {
  double peak = 0.0, late = 0.0, u_sum = 0.0;
  long u_count = 0;
  run_case("spin_up.toml", {}, 30.0,
           [&](const Mechanism&, const DaeState& s, const std::vector<double>& y) {
             peak = std::max(peak, std::abs(y[1]));
             if (s.t > 20.0) {
               late = std::max(late, std::abs(y[1]));
               u_sum += y[2], ++u_count;
             }
           });
  // A rotating bar stretches by ρA Ω² L³ / (3 EA) at its tip.
  const double stretch = 1.2 * 36.0 * 1000.0 / (3 * 2.8e7);
  std::printf(
      "  spin-up: peak |tip_w| %.4f m (quasi-static estimate without stiffening 0.63), |tip_w| "
      "after 20 s "
      "<= %.4f m, mean tip_u after 20 s %.4e m (closed form %.4e)\n",
      peak, late, u_sum / u_count, stretch);
  EXPECT_GT(peak, 0.4);
  EXPECT_LT(peak, 0.63);
  EXPECT_LT(late, 0.02);
  EXPECT_NEAR(u_sum / u_count / stretch, 1.0, 0.01);
}

/// The spin-up model with elastic forces linear about the undeformed configuration rotating with
/// the hub: f = R K0 Rᵀ (q − R q0), R the hub rotation on every nodal vector (no geometric
/// stiffening). The tangent leaves out ∂R/∂θ (θ is imposed; Newton still converges).
class LinearizedSpinUp : public Mechanism {
 public:
  explicit LinearizedSpinUp(const MechanismSpec& s) : Mechanism(s) {
    Vector v0;
    initial_state(q0_, v0);
    Mechanism::stiffness(q0_, K0_);
    theta_ = coordinate_dof("theta");
  }
  void internal_force(const Vector& q, Vector& f, Vector* abs_terms) const override {
    const Vector R_t_dq = rotate(q, -q(theta_)) - q0_;  // Rᵀ q − q0
    f = rotate(K0_ * mask(R_t_dq), q(theta_));
    if (abs_terms) *abs_terms = f.cwiseAbs();
  }
  void stiffness(const Vector& q, Sparse& K) const override {
    const int n = n_dof();
    Eigen::MatrixXd R = Eigen::MatrixXd::Identity(n, n);
    const double c = std::cos(q(theta_)), s = std::sin(q(theta_));
    for (int i = 0; i + 1 < theta_; i += 2) R.block(i, i, 2, 2) << c, -s, s, c;
    K = (R * Eigen::MatrixXd(K0_) * R.transpose()).sparseView();
  }

 private:
  Vector q0_;
  Sparse K0_;
  int theta_ = 0;
  Vector rotate(const Vector& x, double a) const {
    Vector y = x;
    const double c = std::cos(a), s = std::sin(a);
    for (int i = 0; i + 1 < theta_; i += 2)
      y.segment<2>(i) << c * x(i) - s * x(i + 1), s * x(i) + c * x(i + 1);
    return y;
  }
  Vector mask(Vector x) const {
    x(theta_) = 0.0;
    return x;
  }
};

TEST(MechanismCases, SpinUpWithLinearElasticForcesDiverges) {
  const MechanismSpec spec = read_mechanism(input("spin_up.toml"));
  const LinearizedSpinUp m(spec);
  std::vector<double> y(3);
  double peak = 0.0, t_diverged = -1.0;
  try {
    simulate_model(m, 0.9, 1e-3, 30.0, [&](const DaeState& s) {
      m.outputs(s.t, s.q, s.v, s.lambda, y.data());
      peak = std::max(peak, std::abs(y[1]));
      if (peak > 10.0 && t_diverged < 0) {
        t_diverged = s.t;
        throw std::runtime_error("diverged");
      }
    });
  } catch (const std::exception&) {
    if (t_diverged < 0) t_diverged = -2.0;  // Newton failed first: diverged as well
  }
  std::printf(
      "  linearized elastic forces: |tip_w| passed 10 m (the beam's length) at t = %.3f s; peak "
      "%.3g m\n",
      t_diverged, peak);
  EXPECT_NE(t_diverged, -1.0) << "the linear model stayed bounded: peak |tip_w| = " << peak;
}

TEST(MechanismCases, TwoLinkArmTorquesBalanceTheMomentOfGravity) {
  // Case P's final pose, held: link 1 horizontal, link 2 up; static equilibrium under gravity.
  const std::vector<std::string> pose = {"bodies.link1.angle=0.0",
                                         "bodies.elbow.centre=[0.5, 0.0]",
                                         "bodies.elbow.angle=0.0",
                                         "bodies.link2.start=[0.5, 0.0]",
                                         "bodies.link2.angle=1.5707963267948966",
                                         "bodies.payload.position=[0.5, 0.5]",
                                         "coordinates.theta1.motion.amplitude=0.0",
                                         "coordinates.theta2.motion.amplitude=0.0"};
  const MechanismSpec spec = read_mechanism(input("two_link_arm.toml"), pose);
  const Mechanism m(spec);
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  const StaticResult r = solve_static(m, 0.0, q0, 5);
  std::vector<double> y(m.output_names().size());
  m.outputs(0.0, r.q, v0, r.lambda, y.data());
  // The moment of gravity about a point p of the masses beyond it, from the deformed positions
  // (beams by 5-point Gauss on each element), independent of the multipliers.
  const double g = 9.81, rhoA = 2700 * 1.2e-4;
  auto beam_moment = [&](const std::string& name, const Eigen::Vector2d& p) {
    const AncfBeam& b = m.beam(name);
    const int d = m.body_dof(name);
    const double xg[5] = {0.04691007703066800, 0.23076534494715845, 0.5, 0.76923465505284155,
                          0.95308992296933200};
    const double wg[5] = {0.11846344252809454, 0.23931433524968324, 0.28444444444444444,
                          0.23931433524968324, 0.11846344252809454};
    double M = 0.0;
    for (int e = 0; e < b.elements(); ++e)
      for (int k = 0; k < 5; ++k)
        M += wg[k] * b.element_length() * rhoA * g *
             ((b.shape(xg[k], 0) * r.q.segment<8>(d + 4 * e)).x() - p.x());
    return M;
  };
  const Eigen::Vector2d O(0, 0), E = m.frame_position("link2.start", r.q),
                                 P = m.frame_position("payload", r.q);
  const double M1 = beam_moment("link1", O) + beam_moment("link2", O) +
                    0.5 * g * m.frame_position("elbow", r.q).x() + 0.2 * g * P.x();
  const double M2 = beam_moment("link2", E) + 0.2 * g * (P.x() - E.x());
  const double rigid1 = g * (rhoA * 0.5 * 0.25 + 0.5 * 0.5 + rhoA * 0.5 * 0.5 + 0.2 * 0.5);
  std::printf(
      "  held pose: torque1 %.6f N m (moment of gravity %.6f, rigid arm %.6f), torque2 %.6f N m "
      "(%.6f), "
      "payload off by (%.4f, %.4f) m\n",
      y[6], M1, rigid1, y[7], M2, y[4], y[5]);
  EXPECT_NEAR(y[6], M1, 1e-8 * M1);
  EXPECT_NEAR(y[7], M2, 1e-8 * std::abs(M1));
  // Link 1 sags and tilts link 2 outward: a little above the rigid arm's torque.
  EXPECT_GT(y[6], rigid1);
  EXPECT_LT(y[6], 1.1 * rigid1);
}

}  // namespace
}  // namespace gmp
