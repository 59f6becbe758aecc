// The reduced equations' coefficients at θ, the θ equation, and the step of a free rigid
// coordinate: η = [θ; δ] integrated together by generalized-α with Newton iterations on the
// 1 + nδ equations (common/database_schema.hpp has them; README "A free coordinate" the
// Jacobian). Nothing here allocates: every matrix has a fixed capacity, sized at construction.
#include <cmath>

#include "runtime/simulator.hpp"

namespace gmp::rt {

namespace {
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, GMP_MAX_MODES,
                             GMP_MAX_MODES>;
constexpr int kMaxIterationsFree = 12;
}  // namespace

void Simulator::coefficients(int i, double t, bool slopes) {
  double buf[GMP_MAX_MODES * GMP_MAX_MODES];
  const int nd = nd_;
  using F = void (Table::*)(int, double, double*) const;
  auto square = [&](F f, const Table& tab, Mat& m) {
    (tab.*f)(i, t, buf);
    m = Eigen::Map<const RowMat>(buf, nd, nd);
  };
  auto vector = [&](F f, const Table& tab, Vec& v) {
    (tab.*f)(i, t, buf);
    v = Eigen::Map<const Vec>(buf, nd);
  };
  Coefficients& c = co_;
  square(&Table::value, M_, c.M);
  square(&Table::value, K_, c.K);
  square(&Table::value, G1_, c.G1);
  square(&Table::value, H_, c.H);
  square(&Table::value, Kg1_, c.Kg1);
  square(&Table::value, Kg2_, c.Kg2);
  vector(&Table::value, g1_, c.g1);
  vector(&Table::value, g2_, c.g2);
  vector(&Table::value, m1_, c.m1);
  m0_.value(i, t, &c.m0);
  dm0_.value(i, t, &c.dm0);
  if (!slopes) return;
  square(&Table::derivative, M_, c.dM);
  square(&Table::derivative, K_, c.dK);
  square(&Table::derivative, G1_, c.dG1);
  square(&Table::derivative, H_, c.dH);
  square(&Table::derivative, Kg1_, c.dKg1);
  square(&Table::derivative, Kg2_, c.dKg2);
  square(&Table::second_derivative, Kg1_, c.d2Kg1);
  vector(&Table::derivative, g1_, c.dg1);
  vector(&Table::derivative, g2_, c.dg2);
  vector(&Table::derivative, m1_, c.dm1);
  dm0_.derivative(i, t, &c.ddm0);
}

double Simulator::theta_lhs(double thd, double thdd, const Vec& d, const Vec& v,
                            const Vec& acc) const {
  // (m0 + 2 m1ᵀδ + δᵀHδ) θ̈ + (g1 + G1 δ)ᵀ δ̈ + θ̇² (dm0/2 + dm1ᵀδ + δᵀ dH δ / 2) + 2θ̇ (m1 + H δ)ᵀ δ̇
  //   + δᵀ dK δ / 2 + the stress stiffening's share (common/database_schema.hpp).
  const Coefficients& c = co_;
  const Vec Hd = c.H * d;
  double tau = (c.m0 + 2 * c.m1.dot(d) + d.dot(Hd)) * thdd + (c.g1 + c.G1 * d).dot(acc) +
               thd * thd * (0.5 * c.dm0 + c.dm1.dot(d) + 0.5 * d.dot(c.dH * d)) +
               2 * thd * (c.m1 + Hd).dot(v) + 0.5 * d.dot(c.dK * d);
  if (stiffening_)
    tau += d.dot(c.Kg1 * acc) + v.dot(c.Kg1 * v) + 2 * thd * d.dot(c.dKg1 * v) +
           thdd * d.dot(c.dKg1 * d) + 0.5 * thd * thd * d.dot(c.d2Kg1 * d) -
           thdd * d.dot(c.Kg2 * d) - 2 * thd * d.dot(c.Kg2 * v) -
           0.5 * thd * thd * d.dot(c.dKg2 * d);
  return tau;
}

double Simulator::energy() const {
  // T = ½θ̇² (m0 + 2m1ᵀδ + δᵀHδ) + θ̇ δ̇ᵀ(g1 + G1δ) + ½δ̇ᵀMδ̇, V = ½δᵀKδ, and the stiffening's
  // Lagrangian θ̇ d/dt(½δᵀKg1δ) − ½θ̇²δᵀKg2δ (homogeneous quadratic in the rates, so its share of
  // the Jacobi integral is itself).
  const Coefficients& c = co_;
  const Vec& d = d_;
  const Vec& v = v_;
  const double thd = theta_dot_;
  double E = 0.5 * thd * thd * (c.m0 + 2 * c.m1.dot(d) + d.dot(c.H * d)) +
             thd * v.dot(c.g1 + c.G1 * d) + 0.5 * v.dot(c.M * v) + 0.5 * d.dot(c.K * d);
  if (stiffening_)
    E += thd * (d.dot(c.Kg1 * v) + 0.5 * thd * d.dot(c.dKg1 * d)) -
         0.5 * thd * thd * d.dot(c.Kg2 * d);
  if (db_.law.spring)
    E += 0.5 * db_.law.stiffness * (theta_ - db_.law.rest) * (theta_ - db_.law.rest);
  return E;
}

gmp_status Simulator::reset_free(double t0, double theta, double theta_dot) {
  int i = 0;
  double t = 0.0;
  if (!locate(theta, &i, &t))
    return fail(GMP_ERR_RANGE, "gmp_reset: theta = %.17g lies outside the database's grid", theta);
  coefficients(i, t, false);
  // At δ = δ̇ = 0: [m0 g1ᵀ; g1 M] [θ̈; δ̈] = [Q + F − θ̇² dm0/2; −θ̇² g2].
  const int nd = nd_;
  double k = 0, c = 0;
  const double Q = db_.law.force(theta, theta_dot, in_[1], in_[2], &k, &c) + in_[0];
  J_(0, 0) = co_.m0;
  J_.block(0, 1, 1, nd) = co_.g1.transpose();
  J_.block(1, 0, nd, 1) = co_.g1;
  J_.block(1, 1, nd, nd) = co_.M;
  rE_(0) = Q - 0.5 * theta_dot * theta_dot * co_.dm0;
  rE_.tail(nd) = -(theta_dot * theta_dot) * co_.g2;
  luE_.compute(J_);
  xE_ = luE_.solve(rE_);
  if (!xE_.allFinite())
    return fail(GMP_ERR_SOLVER, "gmp_reset: the initial accelerations are not finite (t = %g s)",
                t0);
  t0_ = t_ = t0;
  steps_ = 0;
  theta_ = theta;
  theta_dot_ = theta_dot;
  theta_ddot_ = a_theta_ = xE_(0);
  d_.setZero();
  v_.setZero();
  acc_ = xE_.tail(nd);
  a_ = acc_;
  G1_prev_ = co_.G1;
  started_ = true;
  pending_ = 0;
  cell_i_ = i, cell_t_ = t;
  message_[0] = '\0';
  return GMP_OK;
}

gmp_status Simulator::step_free() {
  const int nd = nd_;
  const double h = h_, tn1 = t0_ + static_cast<double>(steps_ + 1) * h;
  // Predictor (the generalized-α recurrences for θ and δ alike), then Newton on the residuals.
  const double a1t = (c_.alpha_f * theta_ddot_ - c_.alpha_m * a_theta_) / (1.0 - c_.alpha_m);
  double th = theta_ + h * theta_dot_ + h * h * ((0.5 - c_.beta) * a_theta_ + c_.beta * a1t);
  double thd = theta_dot_ + h * ((1.0 - c_.gamma) * a_theta_ + c_.gamma * a1t);
  double thdd = 0.0;
  const Vec a1 = (c_.alpha_f * acc_ - c_.alpha_m * a_) / (1.0 - c_.alpha_m);
  Vec d = d_ + h * v_ + (h * h * (0.5 - c_.beta)) * a_ + (h * h * c_.beta) * a1;
  Vec v = v_ + (h * (1.0 - c_.gamma)) * a_ + (h * c_.gamma) * a1;
  Vec acc = Vec::Zero(nd);
  const Coefficients& c = co_;
  bool converged = false;
  const int most = fixed_iterations_ > 0 ? fixed_iterations_ : kMaxIterationsFree;
  for (int it = 0; it <= most; ++it) {
    int i = 0;
    double t = 0.0;
    if (!locate(th, &i, &t))
      return fail(GMP_ERR_RANGE, "gmp_step: theta = %.17g leaves the database's grid", th);
    coefficients(i, t, true);
    double kQ = 0, cQ = 0;
    const double Q = db_.law.force(th, thd, in_[1], in_[2], &kQ, &cQ) + in_[0];
    // Residuals: the δ equations, then the θ equation (its forces on the right).
    const Mat dG1h = (c.G1 - G1_prev_) / h;  // θ̇ dG1/dθ along the trajectory, as for an imposed θ
    Ke_ = c.K + thdd * (c.G1 + c.Kg1) + thd * dG1h - (thd * thd) * c.H + (thd * thd) * c.Kg2;
    r_.noalias() = c.M * acc;
    r_.noalias() += (2.0 * thd) * (c.G1 * v);
    r_.noalias() += Ke_ * d;
    r_ += thdd * c.g1 + (thd * thd) * c.g2;
    const double lhs = theta_lhs(thd, thdd, d, v, acc);
    const double r_theta = lhs - Q;
    const double tol_theta =
        1e-10 * (std::abs(c.m0 * thdd) + std::abs(Q) + std::abs(0.5 * thd * thd * c.dm0)) + 1e-14;
    double tb[GMP_MAX_MODES];
    tol_.value(i, t, tb);
    tol_v_ = Eigen::Map<const Vec>(tb, nd);
    const bool done = fixed_iterations_ > 0 ? it == most
                                            : it > 0 && std::abs(r_theta) < tol_theta &&
                                                  (r_.array().abs() < tol_v_.array()).all();
    if (done) {
      converged = true;
      last_iterations_ = it;
      break;
    }
    if (it == most) break;

    // The Jacobian β' ∂r/∂η̈ + γ' ∂r/∂η̇ + ∂r/∂η (README, "A free coordinate"); the θ-slopes of
    // the terms second order in δ in the θ row are left out (the residual is exact).
    const Vec Gd = c.G1 * d, Hd = c.H * d, K1d = c.Kg1 * d, K2d = c.Kg2 * d;
    const double bp = beta_p_, gp = gamma_p_;
    // θ row.
    const double m_tt =
        c.m0 + 2 * c.m1.dot(d) + d.dot(Hd) + (stiffening_ ? d.dot(c.dKg1 * d) - d.dot(K2d) : 0.0);
    double c_tt = 2 * thd * (0.5 * c.dm0 + c.dm1.dot(d) + 0.5 * d.dot(c.dH * d)) +
                  2 * (c.m1 + Hd).dot(v) + cQ;
    Vec row = bp * (c.g1 + Gd) + (2 * gp * thd) * (c.m1 + Hd) + (2 * thdd) * (c.m1 + Hd) +
              c.G1.transpose() * acc + (thd * thd) * (c.dm1 + c.dH * d) + (2 * thd) * (c.H * v) +
              c.dK * d;
    if (stiffening_) {
      c_tt += 2 * d.dot(c.dKg1 * v) + thd * d.dot(c.d2Kg1 * d) - 2 * d.dot(c.Kg2 * v) -
              thd * d.dot(c.dKg2 * d);
      row += bp * K1d + gp * (2.0 * (c.Kg1 * v) + (2 * thd) * (c.dKg1 * d) - (2 * thd) * K2d) +
             c.Kg1 * acc + (2 * thd) * (c.dKg1 * v) + (2 * thdd) * (c.dKg1 * d) +
             (thd * thd) * (c.d2Kg1 * d) - (2 * thdd) * K2d - (2 * thd) * (c.Kg2 * v) -
             (thd * thd) * (c.dKg2 * d);
    }
    const double k_tt = c.dm0 * thdd + (c.dg1 + c.dG1 * d).dot(acc) + 0.5 * thd * thd * c.ddm0 + kQ;
    J_(0, 0) = bp * m_tt + gp * c_tt + k_tt;
    J_.block(0, 1, 1, nd) = row.transpose();
    // δ rows.
    const Vec col =
        bp * (c.g1 + Gd + K1d) +
        gp * (2.0 * (c.G1 * v) + dG1h * d - (2 * thd) * Hd + (2 * thd) * K2d + (2 * thd) * c.g2) +
        c.dM * acc + (2 * thd) * (c.dG1 * v) +
        (c.dK + thdd * (c.dG1 + c.dKg1) + (thd / h) * c.dG1 - (thd * thd) * c.dH +
         (thd * thd) * c.dKg2) *
            d +
        thdd * c.dg1 + (thd * thd) * c.dg2;
    J_.block(1, 0, nd, 1) = col;
    J_.block(1, 1, nd, nd) = bp * c.M + gp * (2.0 * thd) * c.G1 + Ke_;
    rE_(0) = -r_theta;
    rE_.tail(nd) = -r_;
    luE_.compute(J_);
    xE_ = luE_.solve(rE_);
    th += xE_(0);
    thd += gp * xE_(0);
    thdd += bp * xE_(0);
    d += xE_.tail(nd);
    v += gp * xE_.tail(nd);
    acc += bp * xE_.tail(nd);
  }
  if (!converged || !d.allFinite() || !std::isfinite(th))
    return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                tn1);

  a_theta_ = ((1.0 - c_.alpha_f) * thdd + c_.alpha_f * theta_ddot_ - c_.alpha_m * a_theta_) /
             (1.0 - c_.alpha_m);
  a_ = ((1.0 - c_.alpha_f) * acc + c_.alpha_f * acc_ - c_.alpha_m * a_) / (1.0 - c_.alpha_m);
  theta_ = th;
  theta_dot_ = thd;
  theta_ddot_ = thdd;
  acc_ = acc;
  d_ = d;
  v_ = v;
  G1_prev_ = c.G1;
  t_ = tn1;
  ++steps_;
  set_cell();
  return GMP_OK;
}

}  // namespace gmp::rt
