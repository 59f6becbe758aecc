// The DAE solver on problems with known answers: a linear oscillator (second-order convergence,
// spectral radius ρ∞ at high frequency) and a nonlinear DAE, the pendulum in Cartesian
// coordinates, against an independent RK4 solution of its ODE in the angle.
#include <cmath>

#include <gtest/gtest.h>

#include "common/generalized_alpha.hpp"
#include "reference/dae_solver.hpp"

namespace gmp {
namespace {

/// What these small models share: constant mass m I, no applied-force tangent, no outputs.
class SmallModel : public Model {
 public:
  SmallModel(int n, double m) : n_(n), m_(m) {}
  int n_dof() const override { return n_; }
  void mass(double, const Vector&, Sparse& M) const override {
    M.resize(n_, n_);
    for (int i = 0; i < n_; ++i) M.insert(i, i) = m_;
  }
  void applied_force_tangent(double, const Vector&, const Vector&, Sparse& Kq,
                             Sparse& Cv) const override {
    Kq.resize(n_, n_);
    Cv.resize(n_, n_);
  }
  void constraint_rate(double, const Vector&, Vector& phi_t) const override {
    phi_t = Vector::Zero(n_constraints());
  }
  std::vector<RigidCoordinate> rigid_coordinates() const override { return {}; }
  std::vector<std::string> output_names() const override { return {}; }
  void outputs(double, const Vector&, const Vector&, const Vector&, double*) const override {}
  void initial_state(Vector& q0, Vector& v0) const override {
    q0 = Vector::Zero(n_);
    v0 = Vector::Zero(n_);
  }

 private:
  int n_;
  double m_;
};

/// q̈ + ω² q = 0, no constraints.
class Oscillator : public SmallModel {
 public:
  explicit Oscillator(double omega) : SmallModel(1, 1.0), k_(omega * omega) {}
  int n_constraints() const override { return 0; }
  void internal_force(const Vector& q, Vector& f, Vector* abs_terms) const override {
    f = k_ * q;
    if (abs_terms) *abs_terms = f.cwiseAbs();
  }
  void stiffness(const Vector&, Sparse& K) const override {
    K.resize(1, 1);
    K.insert(0, 0) = k_;
  }
  void applied_force(double, const Vector&, const Vector&, Vector& Q) const override {
    Q = Vector::Zero(1);
  }
  void constraints(double, const Vector&, Vector& phi) const override { phi.resize(0); }
  void constraint_jacobian(double, const Vector&, Sparse& B) const override { B.resize(0, 1); }
  void constraint_acceleration_terms(double, const Vector&, const Vector&,
                                     Vector& c) const override {
    c.resize(0);
  }

 private:
  double k_;
};

/// A point mass m on a massless rod of length l, gravity g: q = (x, y), Φ = (x² + y² − l²)/2.
class Pendulum : public SmallModel {
 public:
  static constexpr double m = 2.0, l = 0.7, g = 9.81;
  Pendulum() : SmallModel(2, m) {}
  int n_constraints() const override { return 1; }
  void internal_force(const Vector&, Vector& f, Vector* abs_terms) const override {
    f = Vector::Zero(2);
    if (abs_terms) *abs_terms = f;
  }
  void stiffness(const Vector&, Sparse& K) const override { K.resize(2, 2); }
  void applied_force(double, const Vector&, const Vector&, Vector& Q) const override {
    Q = Vector::Zero(2);
    Q(1) = -m * g;
  }
  void add_constraint_hessian(double, const Vector&, const Vector& lambda,
                              Sparse& S) const override {
    S.coeffRef(0, 0) += lambda(0);
    S.coeffRef(1, 1) += lambda(0);
  }
  void constraints(double, const Vector& q, Vector& phi) const override {
    phi.resize(1);
    phi(0) = 0.5 * (q.squaredNorm() - l * l);
  }
  void constraint_jacobian(double, const Vector& q, Sparse& B) const override {
    B.resize(1, 2);
    B.insert(0, 0) = q(0);
    B.insert(0, 1) = q(1);
  }
  void constraint_acceleration_terms(double, const Vector&, const Vector& v,
                                     Vector& c) const override {
    c.resize(1);
    c(0) = v.squaredNorm();
  }
};

double oscillator_error(double h) {
  const double omega = 2 * M_PI * 1.3, T = 1.0;
  Oscillator osc(omega);
  GeneralizedAlphaDae solver(osc, GeneralizedAlpha::from_rho_inf(0.9), h);
  DaeState s = solver.initialize(0.0, Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Zero(1));
  const long n = std::lround(T / h);
  for (long k = 0; k < n; ++k) solver.step(s);
  return std::abs(s.q(0) - std::cos(omega * T));
}

TEST(GeneralizedAlphaDae, OscillatorConvergesAtSecondOrder) {
  double previous = oscillator_error(1.0 / 50);
  for (double h : {1.0 / 100, 1.0 / 200, 1.0 / 400}) {
    const double e = oscillator_error(h);
    const double order = std::log2(previous / e);
    EXPECT_NEAR(order, 2.0, 0.1) << "h = " << h;
    previous = e;
  }
}

/// (At ρ∞ = 0 the map is a 3 × 3 Jordan block near 0, whose computed eigenvalues move by the cube
/// root of a perturbation: ω h must be large, 1e6 gives (1e-12)^(1/3) = 1e-4.)
/// Spectral radius of the one-step map (q, q̇, a) → (q, q̇, a) at ω h, built column by column.
double spectral_radius(double rho_inf, double omega_h) {
  const double h = 1.0, omega = omega_h / h;
  Oscillator osc(omega);
  NewtonOptions opt;
  opt.tol_residual = 1e-12 * omega * omega;  // residuals scale with the stiffness
  GeneralizedAlphaDae solver(osc, GeneralizedAlpha::from_rho_inf(rho_inf), h, opt);
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    DaeState s;
    s.q = Eigen::VectorXd::Constant(1, j == 0 ? 1.0 : 0.0);
    s.v = Eigen::VectorXd::Constant(1, j == 1 ? 1.0 : 0.0);
    s.a = Eigen::VectorXd::Constant(1, j == 2 ? 1.0 : 0.0);
    s.qdd = -omega * omega * s.q;  // the equation of motion holds at t_n
    s.lambda.resize(0);
    solver.step(s);
    A.col(j) << s.q(0), s.v(0), s.a(0);
  }
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(GeneralizedAlphaDae, SpectralRadiusAtHighFrequencyEqualsRhoInf) {
  for (double rho : {0.0, 0.5, 0.8, 0.95, 1.0}) {
    EXPECT_NEAR(spectral_radius(rho, 1e6), rho, 1e-3) << "rho_inf = " << rho;
    EXPECT_GT(spectral_radius(rho, 1e-3), 1.0 - 1e-6) << "no damping at low frequency";
  }
}

/// φ̈ = −(g/l) sin φ by RK4 with a small step: the pendulum's angle, independently of the DAE.
double pendulum_angle_rk4(double phi0, double T) {
  const double c = Pendulum::g / Pendulum::l;
  const int n = 200000;
  const double dt = T / n;
  double p = phi0, w = 0.0;
  for (int i = 0; i < n; ++i) {
    const double k1p = w, k1w = -c * std::sin(p);
    const double k2p = w + 0.5 * dt * k1w, k2w = -c * std::sin(p + 0.5 * dt * k1p);
    const double k3p = w + 0.5 * dt * k2w, k3w = -c * std::sin(p + 0.5 * dt * k2p);
    const double k4p = w + dt * k3w, k4w = -c * std::sin(p + dt * k3p);
    p += dt / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    w += dt / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
  }
  return p;
}

TEST(GeneralizedAlphaDae, NonlinearPendulumDaeConvergesAtSecondOrderAndKeepsItsConstraint) {
  const double phi0 = 1.0, T = 1.0, l = Pendulum::l;
  const double phi_T = pendulum_angle_rk4(phi0, T);
  const Eigen::Vector2d exact(l * std::sin(phi_T), -l * std::cos(phi_T));
  Pendulum model;
  double previous = 0.0;
  for (double h : {1e-2, 5e-3, 2.5e-3, 1.25e-3}) {
    GeneralizedAlphaDae solver(model, GeneralizedAlpha::from_rho_inf(0.95), h);
    DaeState s = solver.initialize(0.0, Eigen::Vector2d(l * std::sin(phi0), -l * std::cos(phi0)),
                                   Eigen::Vector2d::Zero());
    const long n = std::lround(T / h);
    long iterations = 0;
    for (long k = 0; k < n; ++k) {
      iterations += solver.step(s);
      ASSERT_LT(solver.last_constraint_norm(), 1e-10);
      ASSERT_LT(solver.last_residual_norm(), 1e-8);
    }
    EXPECT_GT(iterations, n) << "a nonlinear problem needs more than one iteration per step";
    EXPECT_LT(iterations, 6 * n);
    const double e = (s.q - exact).norm();
    if (previous > 0) {
      EXPECT_NEAR(std::log2(previous / e), 2.0, 0.25) << "h = " << h;
    }
    previous = e;
  }
}

/// The oscillator with a residual floor: every evaluation adds ±noise (alternating), which Newton
/// cannot remove, as round-off in a large model.
class NoisyOscillator : public Oscillator {
 public:
  NoisyOscillator(double omega, double noise) : Oscillator(omega), noise_(noise) {}
  void residual(double t, const Vector& q, const Vector& v, const Vector& a,
                Vector& r) const override {
    Oscillator::residual(t, q, v, a, r);
    sign_ = -sign_;
    r(0) += sign_ * noise_;
  }

 private:
  double noise_;
  mutable double sign_ = 1.0;
};

TEST(GeneralizedAlphaDae, NewtonStopsAtAResidualFloorNearTheToleranceButNotFarAboveIt) {
  const GeneralizedAlpha c = GeneralizedAlpha::from_rho_inf(0.95);
  // A floor of 5e-8 (twice that after a correction) lies within 100 times the tolerance of 1e-8:
  // the steps stop there and are counted.
  const NoisyOscillator near(10.0, 5e-8);
  GeneralizedAlphaDae solver(near, c, 1e-2);
  DaeState s = solver.initialize(0.0, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1));
  for (int k = 0; k < 10; ++k) ASSERT_NO_THROW(solver.step(s)) << "step " << k;
  EXPECT_EQ(solver.stagnated_steps(), 10);
  EXPECT_NEAR(s.q(0), std::cos(10.0 * 0.1), 0.05);  // still the oscillator
  // A floor of 1e-5 is a failure to converge, not round-off.
  const NoisyOscillator far(10.0, 1e-5);
  GeneralizedAlphaDae failing(far, c, 1e-2);
  DaeState f = failing.initialize(0.0, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1));
  EXPECT_THROW(failing.step(f), Error);
}

TEST(GeneralizedAlphaDae, NewtonFailureLeavesTheStateUnchanged) {
  Pendulum model;
  NewtonOptions opt;
  opt.max_iterations = 1;
  opt.tol_residual = 1e-300;  // unreachable
  GeneralizedAlphaDae solver(model, GeneralizedAlpha::from_rho_inf(0.95), 1e-2, opt);
  DaeState s = solver.initialize(0.0, Eigen::Vector2d(0.5, -0.49), Eigen::Vector2d::Zero());
  const DaeState before = s;
  EXPECT_THROW(solver.step(s), Error);
  EXPECT_EQ(s.t, before.t);
  EXPECT_EQ(s.q, before.q);
  EXPECT_EQ(s.lambda, before.lambda);
}

}  // namespace
}  // namespace gmp
