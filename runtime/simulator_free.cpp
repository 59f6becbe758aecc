// The reduced equations' coefficients at θ, the θ equation, and the step of a free rigid
// coordinate: η = [θ; δ] integrated together by generalized-α with Newton iterations on the
// 1 + nδ equations (common/database_schema.hpp has them; docs/validation.md "A free coordinate" the
// Jacobian). Nothing here allocates: every matrix has a fixed capacity, sized at construction.
#include <cmath>
#include <type_traits>

#include "runtime/linear_step.hpp"
#include "runtime/simulator.hpp"

namespace gmp::rt {

namespace {
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, GMP_MAX_MODES,
                             GMP_MAX_MODES>;
constexpr int kMaxIterationsFree = 12;

/// The products of the coefficients with δ, δ̇ and δ̈ that the θ equation, the δ equations and
/// their Jacobian share, formed once per evaluation. H, Kg1, Kg2 and the θ-slopes of K, H, Kg1,
/// Kg2 are symmetric, so d·(A v) = (A d)·v for them.
template <class V>
struct Products {
  V Kd, Gd, Hd, K1d, K2d, dKd, dGd, dHd, dK1d, dK2d, d2K1d;  // · δ
  V Gv, Hv, K1v, K2v, dGv, dK1v;                             // · δ̇
  V Ma, dMa, GTa, K1a;                                       // · δ̈ (GTa = G1ᵀ δ̈)
  template <class C>
  Products(const C& c, bool stiffening, const V& d, const V& v, const V& acc)
      : Kd(c.K * d),
        Gd(c.G1 * d),
        Hd(c.H * d),
        dKd(c.dK * d),
        dGd(c.dG1 * d),
        dHd(c.dH * d),
        Gv(c.G1 * v),
        Hv(c.H * v),
        dGv(c.dG1 * v),
        Ma(c.M * acc),
        dMa(c.dM * acc),
        GTa(c.G1.transpose() * acc) {
    if (!stiffening) return;
    K1d = c.Kg1 * d, K2d = c.Kg2 * d, dK1d = c.dKg1 * d, dK2d = c.dKg2 * d;
    K1v = c.Kg1 * v, K2v = c.Kg2 * v, dK1v = c.dKg1 * v, K1a = c.Kg1 * acc;
    if constexpr (C::curved) d2K1d = c.d2Kg1 * d;
  }
};

/// The left-hand side of the θ equation from the coefficients c and their products p at
/// (θ̇, θ̈, δ, δ̇, δ̈), without the forces:
///   (m0 + 2 m1ᵀδ + δᵀHδ) θ̈ + (g1 + G1 δ)ᵀ δ̈ + θ̇² (dm0/2 + dm1ᵀδ + δᵀ dH δ / 2) + 2θ̇ (m1 + H δ)ᵀ δ̇
///   + δᵀ dK δ / 2 + the stress stiffening's share (common/database_schema.hpp).
template <class C, class V>
double theta_equation_lhs(const C& c, const Products<V>& p, bool stiffening, double thd,
                          double thdd, const V& d, const V& v, const V& acc) {
  double tau = (c.m0 + 2 * c.m1.dot(d) + d.dot(p.Hd)) * thdd + (c.g1 + p.Gd).dot(acc) +
               thd * thd * (0.5 * c.dm0 + c.dm1.dot(d) + 0.5 * d.dot(p.dHd)) +
               2 * thd * (c.m1 + p.Hd).dot(v) + 0.5 * d.dot(p.dKd);
  if (stiffening) {
    const double w2 = thd * thd, w3 = w2 * thd, w4 = w2 * w2;
    tau += p.K1d.dot(acc) + p.K1v.dot(v) + 2 * thd * p.dK1d.dot(v) + thdd * d.dot(p.dK1d) -
           thdd * d.dot(p.K2d) - 2 * thd * p.K2d.dot(v) - 0.5 * w2 * d.dot(p.dK2d);
    // The prestress force's share, from its Lagrangian (θ̇³/3) d/dt(p12ᵀδ) − θ̇⁴ p22ᵀδ.
    tau += 4 * w2 * thdd * c.dp12.dot(d) + 2 * thd * thdd * c.p12.dot(v) + 2 * w3 * c.dp12.dot(v) +
           w2 * c.p12.dot(acc) - 12 * w2 * thdd * c.p22.dot(d) - 3 * w4 * c.dp22.dot(d) -
           4 * w3 * c.p22.dot(v);
    if constexpr (C::curved) tau += 0.5 * w2 * d.dot(p.d2K1d) + w4 * c.d2p12.dot(d);
  }
  return tau;
}

/// The block of an η-sized matrix or vector a (θ first, then δ) from row I0, column J0 to its end:
/// the θ row (0, 1), the θ column (1, 0) or the δ block (1, 1); of compile-time size when a's is.
template <int I0, int J0, class A>
auto corner(A& a) {
  constexpr int R = A::RowsAtCompileTime, C = A::ColsAtCompileTime;
  constexpr int BR = I0 ? R - 1 : 1, BC = C == 1 ? 1 : (J0 ? C - 1 : 1);
  if constexpr (R == Eigen::Dynamic)
    return a.block(I0, J0, I0 ? a.rows() - 1 : 1, a.cols() == 1 ? 1 : (J0 ? a.cols() - 1 : 1));
  else
    return a.template block<BR, BC>(I0, J0);
}

/// dst (of the simulator's dynamic, fixed-capacity type) = src, fixed-size or not.
template <class Dst, class Src>
void put(Dst& dst, const Src& src) {
  constexpr int R = Src::RowsAtCompileTime, C = Src::ColsAtCompileTime;
  if constexpr (R == Eigen::Dynamic || C == Eigen::Dynamic)
    dst = src;
  else
    dst.template topLeftCorner<R, C>() = src;
}

/// The coefficients of the fixed-size kernel of a free coordinate: views of the packed table's
/// values v and θ-slopes s at θ (layout in simulator.hpp). Linear interpolation: no second
/// derivatives. The modal prestress's K3 and K4 (with a modal database) follow the kSize values.
template <int N>
struct FreePacked {
  static constexpr bool curved = false;
  static constexpr int N2 = N * N, kSize = 6 * N2 + 7 * N + 2, kModal = N2 * N + N2 * N2;
  using MN = Eigen::Matrix<double, N, N>;  // the packed table's squares are column-major
  using VN = Eigen::Matrix<double, N, 1>;
  Eigen::Map<const MN> M, K, G1, H, Kg1, Kg2, dM, dK, dG1, dH, dKg1, dKg2;
  Eigen::Map<const VN> g1, g2, tol, p11, p12, p22, m1, dg1, dg2, dp12, dp22, dm1;
  double m0, dm0, ddm0;
  const double *k34, *dk34;  ///< K3 and K4 at θ, and their θ-slopes (modal_prestress_terms)
  FreePacked(const double* v, const double* s)
      : M(v),
        K(v + N2),
        G1(v + 2 * N2),
        H(v + 3 * N2),
        Kg1(v + 4 * N2),
        Kg2(v + 5 * N2),
        dM(s),
        dK(s + N2),
        dG1(s + 2 * N2),
        dH(s + 3 * N2),
        dKg1(s + 4 * N2),
        dKg2(s + 5 * N2),
        g1(v + 6 * N2),
        g2(v + 6 * N2 + N),
        tol(v + 6 * N2 + 2 * N),
        p11(v + 6 * N2 + 3 * N),
        p12(v + 6 * N2 + 4 * N),
        p22(v + 6 * N2 + 5 * N),
        m1(v + 6 * N2 + 6 * N),
        dg1(s + 6 * N2),
        dg2(s + 6 * N2 + N),
        dp12(s + 6 * N2 + 4 * N),
        dp22(s + 6 * N2 + 5 * N),
        dm1(s + 6 * N2 + 6 * N),
        m0(v[6 * N2 + 7 * N]),
        dm0(v[6 * N2 + 7 * N + 1]),
        ddm0(s[6 * N2 + 7 * N + 1]),
        k34(v + kSize),
        dk34(s + kSize) {}
};
/// x = J⁻¹ rhs for the bordered system of a free coordinate's step: a closed-form inverse up to
/// 4 × 4, a fixed-size LU above, the work space's LU on the general path (N = Eigen::Dynamic).
template <int N, class JE, class VE, class LU>
void solve_bordered(const JE& J, const VE& rhs, LU& lu, VE& x) {
  if constexpr (N != Eigen::Dynamic && N <= 3) {
    x = J.inverse() * rhs;
  } else if constexpr (N != Eigen::Dynamic) {
    x = J.partialPivLu().solve(rhs);
  } else {
    lu.compute(J);
    x = lu.solve(rhs);
  }
}

/// The δ equations' residual of a free coordinate's step, without the loads: inertia, gyroscopic
/// and stiffness terms, the rigid motion's forces, and the prestress force θ̇⁴ p22 alone (the
/// constructor zeroes p11 and p12 for a free θ, which would feed θ̈ back: docs/theory.md, "Stress
/// stiffening"). dG1hd = (G1 − G1(θ_n)) δ / h.
template <class C, class V>
[[gnu::always_inline]] inline V delta_residual(const C& c, const Products<V>& p, bool stiff,
                                               double thd, double thdd, const V& dG1hd) {
  const double th2 = thd * thd;
  V Ked = p.Kd + thdd * p.Gd + thd * dG1hd - th2 * p.Hd;
  if (stiff) Ked += thdd * p.K1d + th2 * p.K2d;
  V r = p.Ma + (2.0 * thd) * p.Gv + Ked + thdd * c.g1 + th2 * c.g2;
  if (stiff) r += (th2 * th2) * c.p22;
  return r;
}

/// The rates and constants of one Newton iteration of a free coordinate's step.
struct IterationRates {
  double thd, thdd;  ///< θ̇ and θ̈ at the iterate
  double bp, gp;     ///< β′ and γ′ of the recurrences
  double inv_h, cQ;  ///< 1/h, and the force elements' (and host's) ∂Q/∂θ̇
};

/// The θ border of a free coordinate's Jacobian β′ ∂r/∂η̈ + γ′ ∂r/∂η̇ + ∂r/∂η (docs/validation.md,
/// "A free coordinate"), without the force elements' ∂Q/∂θ, the loads and the modal prestress,
/// which the step adds: the corner's mass and damping parts m_tt, c_tt, the θ row (∂r_θ/∂δ) and the
/// θ column (∂r_δ/∂θ). The θ-slopes of the terms second order in δ in the θ row are left out (the
/// residual is exact). dG1hd = (G1 − G1(θ_n)) δ / h.
template <bool kCurved, class C, class V>
[[gnu::always_inline]] inline void theta_border(const C& c, const Products<V>& p, bool stiff,
                                                const IterationRates& q, const V& d, const V& v,
                                                const V& dG1hd, double* m_tt_out, double* c_tt_out,
                                                V* row_out, V* col_out) {
  const double thd = q.thd, thdd = q.thdd, bp = q.bp, gp = q.gp, th2 = thd * thd;
  const V m1Hd = c.m1 + p.Hd;
  double m_tt = c.m0 + 2 * c.m1.dot(d) + d.dot(p.Hd);
  double c_tt =
      2 * thd * (0.5 * c.dm0 + c.dm1.dot(d) + 0.5 * d.dot(p.dHd)) + 2 * m1Hd.dot(v) + q.cQ;
  V row = bp * (c.g1 + p.Gd) + (2 * gp * thd + 2 * thdd) * m1Hd + p.GTa + th2 * (c.dm1 + p.dHd) +
          (2 * thd) * p.Hv + p.dKd;
  V col = bp * (c.g1 + p.Gd) + gp * (2.0 * p.Gv + dG1hd - (2 * thd) * p.Hd + (2 * thd) * c.g2) +
          p.dMa + (2 * thd) * p.dGv + p.dKd + (thdd + thd * q.inv_h) * p.dGd - th2 * p.dHd +
          thdd * c.dg1 + th2 * c.dg2;
  if (stiff) {
    m_tt += d.dot(p.dK1d) - d.dot(p.K2d);
    c_tt += 2 * p.dK1d.dot(v) - 2 * p.K2d.dot(v) - thd * d.dot(p.dK2d);
    row += bp * p.K1d + gp * (2.0 * p.K1v + (2 * thd) * (p.dK1d - p.K2d)) + p.K1a +
           (2 * thd) * (p.dK1v - p.K2v) + (2 * thdd) * (p.dK1d - p.K2d) - th2 * p.dK2d;
    col += bp * p.K1d + gp * (2 * thd) * p.K2d + thdd * p.dK1d + th2 * p.dK2d;
    // The prestress force θ̇⁴ p22, in the δ equations and in the θ equation (p12 is zero for a
    // free θ; the θ-slopes of its θ equation terms are left out).
    const double th3 = th2 * thd, th4 = th2 * th2;
    const double rd = c.p22.dot(d), drd = c.dp22.dot(d), rv = c.p22.dot(v);
    m_tt += -12 * th2 * rd;
    c_tt += -24 * thd * thdd * rd - 12 * th3 * drd - 12 * th2 * rv;
    row += -gp * (4 * th3) * c.p22 - (12 * th2 * thdd) * c.p22 - (3 * th4) * c.dp22;
    col += gp * (4 * th3) * c.p22 + th4 * c.dp22;
    if constexpr (kCurved) {
      c_tt += thd * d.dot(p.d2K1d);
      row += th2 * p.d2K1d;
    }
  }
  *m_tt_out = m_tt, *c_tt_out = c_tt, *row_out = row, *col_out = col;
}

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
  // The prestress force's three vectors p11 p12 p22 (or their slopes) from one table value.
  auto prestress = [&](F f, Vec* p11, Vec* p12, Vec* p22) {
    (P_.*f)(i, t, buf);
    if (p11) *p11 = Eigen::Map<const Vec>(buf, nd);
    if (p12) *p12 = Eigen::Map<const Vec>(buf + nd, nd);
    if (p22) *p22 = Eigen::Map<const Vec>(buf + 2 * nd, nd);
  };
  if (stiffening_) {  // else Kg1, Kg2, P and their slopes stay zero, as set at construction
    square(&Table::value, Kg1_, c.Kg1);
    square(&Table::value, Kg2_, c.Kg2);
    prestress(&Table::value, &c.p11, &c.p12, &c.p22);
  }
  vector(&Table::value, g1_, c.g1);
  vector(&Table::value, g2_, c.g2);
  vector(&Table::value, m1_, c.m1);
  vector(&Table::value, tol_, c.tol);
  m0_.value(i, t, &c.m0);
  dm0_.value(i, t, &c.dm0);
  if (modal_) K34_.value(i, t, k34_.data());
  if (!slopes) return;
  if (modal_) K34_.derivative(i, t, dk34_.data());
  square(&Table::derivative, M_, c.dM);
  square(&Table::derivative, K_, c.dK);
  square(&Table::derivative, G1_, c.dG1);
  square(&Table::derivative, H_, c.dH);
  if (stiffening_) {
    square(&Table::derivative, Kg1_, c.dKg1);
    square(&Table::derivative, Kg2_, c.dKg2);
    square(&Table::second_derivative, Kg1_, c.d2Kg1);
    prestress(&Table::derivative, nullptr, &c.dp12, &c.dp22);
    prestress(&Table::second_derivative, nullptr, &c.d2p12, nullptr);
  }
  vector(&Table::derivative, g1_, c.dg1);
  vector(&Table::derivative, g2_, c.dg2);
  vector(&Table::derivative, m1_, c.dm1);
  dm0_.derivative(i, t, &c.ddm0);
}

double Simulator::theta_lhs(double thd, double thdd, const Vec& d, const Vec& v,
                            const Vec& acc) const {
  double tau = theta_equation_lhs(co_, Products<Vec>(co_, stiffening_, d, v, acc), stiffening_, thd,
                                  thdd, d, v, acc);
  if (modal_) {  // + ∂V/∂θ at fixed δ of the modal prestress's potential
    double dV = 0;
    modal_prestress_terms(dk34_.data(), nd_, d, nullptr, nullptr, &dV);
    tau += dV;
  }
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
  if (stiffening_)  // + the prestress force's θ̇³ d/dt(p12ᵀδ) − 3θ̇⁴ p22ᵀδ (docs/theory.md, "Stress stiffening")
    E += thd * (d.dot(c.Kg1 * v) + 0.5 * thd * d.dot(c.dKg1 * d)) -
         0.5 * thd * thd * d.dot(c.Kg2 * d) +
         thd * thd * thd * (thd * c.dp12.dot(d) + c.p12.dot(v)) -
         3 * thd * thd * thd * thd * c.p22.dot(d);
  if (modal_) {  // the potential's cubic and quartic terms
    double V = 0;
    modal_prestress_terms(k34_.data(), nd_, d, nullptr, nullptr, &V);
    E += V;
  }
  if (db_.law.spring)
    E += 0.5 * db_.law.stiffness * (theta_ - db_.law.rest) * (theta_ - db_.law.rest);
  return E;
}

gmp_status Simulator::reset_free(double t0, double theta, double theta_dot) {
  int i = 0;
  double t = 0.0;
  if (!locate(theta, &i, &t)) return outside_grid("gmp_reset_coordinates", theta, t0);
  coefficients(i, t, false);
  // At δ = δ̇ = 0: [m0 g1ᵀ; g1 M] [θ̈; δ̈] = [Q + F − θ̇² dm0/2; −θ̇² g2 + loads].
  const int nd = nd_;
  double k = 0, c = 0;
  double Q = db_.law.force(theta, theta_dot, in_[1], in_[2], &k, &c) + in_[0];
  if (n_loads_ > 0) {
    load_terms(i, t, false);
    Q += lt_;
  }
  J_(0, 0) = co_.m0;
  J_.block(0, 1, 1, nd) = co_.g1.transpose();
  J_.block(1, 0, nd, 1) = co_.g1;
  J_.block(1, 1, nd, nd) = co_.M;
  const double w2 = theta_dot * theta_dot;
  rE_(0) = Q - 0.5 * w2 * co_.dm0;
  rE_.tail(nd) = -w2 * co_.g2;
  if (stiffening_)
    rE_.tail(nd) -= (w2 * w2) * co_.p22;  // the prestress force (a free θ: θ̇⁴ p22 alone)
  if (n_loads_ > 0) rE_.tail(nd) += lf_;
  luE_.compute(J_);
  xE_ = luE_.solve(rE_);
  if (!xE_.allFinite())
    return fail(GMP_ERR_SOLVER,
                "gmp_reset_coordinates: the initial accelerations are not finite (t = %g s)", t0);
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

template <int N>
gmp_status Simulator::step_free() {
  constexpr bool kFixed = N != Eigen::Dynamic;
  constexpr int kMax = kFixed ? N : GMP_MAX_MODES;
  constexpr int NE = kFixed ? N + 1 : Eigen::Dynamic;
  using V = Eigen::Matrix<double, N, 1, Eigen::ColMajor, kMax, 1>;
  using M = Eigen::Matrix<double, N, N, Eigen::ColMajor, kMax, kMax>;
  using JE = Eigen::Matrix<double, NE, NE, Eigen::ColMajor, kMax + 1, kMax + 1>;
  using VE = Eigen::Matrix<double, NE, 1, Eigen::ColMajor, kMax + 1, 1>;
  const int nd = kFixed ? N : nd_;
  const double h = h_, tn1 = t0_ + static_cast<double>(steps_ + 1) * h;
  // Predictor (the generalized-α recurrences for θ and δ alike), then Newton on the residuals.
  const AlphaStep st = st_;  // a local copy: the stores of the step cannot alias it
  double th = 0.0, thd = 0.0, thdd = 0.0;
  st.predict(theta_, theta_dot_, theta_ddot_, a_theta_, th, thd);
  const V acc_n = acc_, a_n = a_, d_n = d_, v_n = v_;
  V d, v, acc = V::Zero(nd);
  st.predict(d_n, v_n, acc_n, a_n, d, v);
  const M G1prev = G1_prev_;
  M G1_last = G1prev;
  // The fixed-size kernel's coefficients: the packed table's values and slopes at θ (room for the
  // modal prestress's K3 and K4).
  using Packed = FreePacked<kFixed ? N : 1>;
  double packed_v[kFixed ? Packed::kSize + Packed::kModal : 1];
  double packed_s[kFixed ? Packed::kSize + Packed::kModal : 1];
  const double bp = st.beta_p, gp = st.gamma_p;

  // One Newton iteration with the coefficients c at the current θ: 1 when converged, 0 to go on,
  // −1 when out of iterations.
  const int most = fixed_iterations_ > 0 ? fixed_iterations_ : kMaxIterationsFree;
  auto iterate = [&](const auto& c, int it) -> int {
    constexpr bool kCurved = std::decay_t<decltype(c)>::curved;
    const bool stiff = stiffening_;
    double kQ = 0, cQ = 0;
    // The force elements, and the host's force with its gradient about the step's start.
    double Q = db_.law.force(th, thd, in_[1], in_[2], &kQ, &cQ) + in_[0] - host_k_ * (th - theta_) -
               host_c_ * (thd - theta_dot_);
    kQ += host_k_, cQ += host_c_;
    // The external loads: on θ, lt + ltdᵀδ; on δ, lf; at the θ of the coefficients, with their
    // slopes (load_terms, from the loads' own tables on either path).
    const bool loaded = n_loads_ > 0;
    if (loaded) Q += lt_ + ltd_.dot(d);
    const Products<V> p(c, stiff, d, v, acc);
    // Residuals: the δ equations, then the θ equation (its forces on the right). θ̇ dG1/dθ is
    // (G1 − G1(θ_n)) / h along the trajectory, as for an imposed θ.
    const V dG1hd = (p.Gd - G1prev * d) * inv_h_;
    const double th2 = thd * thd;
    V r = delta_residual(c, p, stiff, thd, thdd, dG1hd);
    if (loaded) r -= lf_;
    double r_theta = theta_equation_lhs(c, p, stiff, thd, thdd, d, v, acc) - Q;
    // The modal prestress: its force and tangent at δ, and the θ-slopes of its potential (dV) and
    // force (dF), which the θ row and column take; K3 and K4 from the packed table or co_'s.
    V modal_dF;
    M modal_Kt;
    if (modal_) {
      const double *k34 = k34_.data(), *dk34 = dk34_.data();
      if constexpr (kFixed) k34 = c.k34, dk34 = c.dk34;
      V F;
      double dV = 0;
      modal_prestress_terms<N>(k34, nd, d, &modal_Kt, &F, nullptr);
      modal_prestress_terms<N>(dk34, nd, d, nullptr, &modal_dF, &dV);
      r += F;
      r_theta += dV;
    }
    if (fixed_iterations_ == 0 && it > 0) {
      const double tol_theta =
          1e-10 * (std::abs(c.m0 * thdd) + std::abs(Q) + std::abs(0.5 * th2 * c.dm0)) + 1e-14;
      if (std::abs(r_theta) < tol_theta && (r.array().abs() < c.tol.array()).all()) {
        last_iterations_ = it;
        G1_last = c.G1;
        return 1;
      }
    }
    if (it == most) return -1;

    // The Jacobian β' ∂r/∂η̈ + γ' ∂r/∂η̇ + ∂r/∂η (docs/validation.md, "A free coordinate").
    double m_tt = 0, c_tt = 0;
    V row, col;
    theta_border<kCurved>(c, p, stiff, {thd, thdd, bp, gp, inv_h_, cQ}, d, v, dG1hd, &m_tt, &c_tt,
                          &row, &col);
    if (modal_) row += modal_dF, col += modal_dF;
    double k_tt = c.dm0 * thdd + (c.dg1 + p.dGd).dot(acc) + 0.5 * th2 * c.ddm0 + kQ;
    if (loaded) {
      k_tt -= dlt_ + dltd_.dot(d);
      row -= ltd_;
      col -= dlf_;
    }
    JE J;
    if constexpr (!kFixed) J.resize(nd + 1, nd + 1);
    J(0, 0) = bp * m_tt + gp * c_tt + k_tt;
    corner<0, 1>(J) = row.transpose();
    corner<1, 0>(J) = col;
    auto S = corner<1, 1>(J);
    S = bp * c.M + gp * (2.0 * thd) * c.G1 + c.K + thdd * c.G1 + (thd * inv_h_) * (c.G1 - G1prev) -
        th2 * c.H;
    if (stiff) S += thdd * c.Kg1 + th2 * c.Kg2;
    if (modal_) S += modal_Kt;
    VE rhs, x;
    if constexpr (!kFixed) rhs.resize(nd + 1);
    rhs(0) = -r_theta;
    corner<1, 0>(rhs) = -r;
    solve_bordered<N>(J, rhs, luE_, x);
    st.correct(x(0), th, thd, thdd);
    const V xd = corner<1, 0>(x);
    st.correct(xd, d, v, acc);
    return 0;
  };

  // Fixed iterations: `most` corrections and no check, so the last evaluation is not needed.
  const int evaluations = fixed_iterations_ > 0 ? most : most + 1;
  int state = 0;
  for (int it = 0; it < evaluations && state == 0; ++it) {
    int i = 0;
    double t = 0.0;
    if (!locate(th, &i, &t)) return outside_grid("gmp_step", th, t_ + h_);
    if (n_loads_ > 0) load_terms(i, t, true);
    if constexpr (kFixed) {
      packed_.value(i, t, packed_v);
      packed_.derivative(i, t, packed_s);
      state = iterate(FreePacked<N>(packed_v, packed_s), it);
    } else {
      coefficients(i, t, true);
      state = iterate(co_, it);
    }
  }
  const bool unchecked = fixed_iterations_ > 0 && state == 0;  // `most` corrections done
  if (unchecked) last_iterations_ = most;
  if (!(state == 1 || unchecked) || !d.allFinite() || !std::isfinite(th))
    return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                tn1);

  st.advance(thdd, theta_ddot_, a_theta_);
  V a = a_n;
  st.advance(acc, acc_n, a);
  a_ = a;
  theta_ = th;
  theta_dot_ = thd;
  theta_ddot_ = thdd;
  put(acc_, acc);
  put(d_, d);
  put(v_, v);
  t_ = tn1;
  ++steps_;
  set_cell();
  if (unchecked)
    g1_at_cell<N>();  // G1 at θ_{n+1}, which no evaluation has seen
  else
    put(G1_prev_, G1_last);
  return GMP_OK;
}

template <int N>
void Simulator::g1_at_cell() {
  if constexpr (N != Eigen::Dynamic) {
    constexpr int N2 = N * N;          // G1 is the packed table's third square
    double packed_v[N2 < 2 ? 2 : N2];  // ≥ 2: Eigen's packet copy reads two
    packed_.value(cell_i_, cell_t_, packed_v, 2 * N2, N2);
    G1_prev_ = Eigen::Map<const typename FreePacked<N>::MN>(packed_v);
  } else {
    double buf[GMP_MAX_MODES * GMP_MAX_MODES];
    G1_.value(cell_i_, cell_t_, buf);
    G1_prev_ = Eigen::Map<const RowMat>(buf, nd_, nd_);
  }
}

template <int N>
double Simulator::theta_equation_packed(int i, double t) {
  using P = FreePacked<N>;
  using V = typename P::VN;
  double value[P::kSize + P::kModal], slope[P::kSize + P::kModal];
  packed_.value(i, t, value);
  packed_.derivative(i, t, slope);
  const P c(value, slope);
  const V d = d_, v = v_, acc = acc_;
  double tau = theta_equation_lhs(c, Products<V>(c, stiffening_, d, v, acc), stiffening_,
                                  theta_dot_, theta_ddot_, d, v, acc);
  if (modal_) {  // + ∂V/∂θ at fixed δ, as theta_lhs
    double dV = 0;
    modal_prestress_terms<N>(c.dk34, N, d, nullptr, nullptr, &dV);
    tau += dV;
  }
  return tau;
}

template double Simulator::theta_equation_packed<1>(int, double);
template double Simulator::theta_equation_packed<2>(int, double);
template double Simulator::theta_equation_packed<3>(int, double);
template double Simulator::theta_equation_packed<4>(int, double);
template gmp_status Simulator::step_free<Eigen::Dynamic>();
template gmp_status Simulator::step_free<1>();
template gmp_status Simulator::step_free<2>();
template gmp_status Simulator::step_free<3>();
template gmp_status Simulator::step_free<4>();

}  // namespace gmp::rt
