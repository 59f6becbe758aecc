// Free rigid coordinates in the tensor engine: η = [θ; δ] with θ ∈ R^s integrated together by
// generalized-α, Newton on the θ equations of the free coordinates and the δ equations (an
// imposed coordinate, if any, keeps its inputs: its row of the iteration matrix is the identity).
//
// The θ equations are Lagrange's for T = ½ θ̇ᵀA θ̇ + θ̇ᵀBᵀ δ̇ + ½ δ̇ᵀM δ̇ with q = ρ(θ) + Ψ(θ) δ,
//   A_ij = m0_ij + (e_ij + e_ji)·δ + δᵀH_ij δ,  B_i = g1_i + G1_i δ,  e_ij = Ψ,iᵀMρ,j (m1),
// and V = ½ δᵀ(K + Σ a_l K_l) δ; the δ equations are the imposed ones (tensor_simulator.hpp).
// Equation k (docs/validation.md "Several free coordinates"; every sum over all j, m):
//   Σ_j A_kj θ̈_j + B_k·δ̈ + Σ_jm θ̇_jθ̇_m [Γ_kjm + C_kjm·δ + δᵀ(∂_mH_kj − ½ ∂_kH_jm) δ]
//   + 2 Σ_j θ̇_j (e_jk + H_jk δ)·δ̇ + ½ δᵀ ∂_k(K + Σ a_l K_l) δ = Q_k + Σ_l a_l (τ_lk + τδ_kl·δ),
//   Γ_kjm = ∂_m m0_kj − ½ ∂_k m0_jm (from the stored dm0, exact),
//   C_kjm = Ψ,kᵀMρ,jm + Ψ,jmᵀMρ,k = m2_k;jm + ∂_m e_jk − m2_j;km (no second derivative of the modes
//   is formed: ∂_m e_jk is the slope of the stored m1),
// the G1 slopes cancelling into H (∂_mG1_k − ∂_kG1_m = H_mk − H_km) and ∂_kM = G1_k + G1_kᵀ
// cancelling the δ̇ᵀG1_kδ̇ of d/dt B_k. The slopes ∂_m of K, H, m1 and the loads' K are those of the
// interpolant (TensorTable::derivative; along an invariant coordinate, zero for the reduced
// matrices and the harmonic weights' slope for the loads). Q_k: the coordinate's force elements
// (common/coordinate_law.hpp), implicit in the step, plus the host's force NAME_force. With stress
// stiffening the δ equations keep the rate prestress Σ θ̇_iθ̇_j Kg2_ij and an imposed coordinate's
// θ̈_i Kg1_i, not a free one's (it made case S unstable: docs/validation.md "Several free coordinates"); the
// θ equations leave out the stiffening's share, second order in δ, so the energy is then not kept.
//
// The iteration matrix is analytic in the rates, the accelerations and δ, without the terms second
// order in δ of the θ rows and without the coefficients' θ-slopes at fixed rates (the residual is
// exact; on the two-link arm's case S Newton takes 2.3 iterations a step, at most 3). The rate
// terms matter: the condensed θ inertia m0 − g1ᵀM⁻¹g1 is about 1e-4 of m0 on the arm, whose
// inertial static modes span most of the rigid motion, so the θ rows' small terms decide Newton's
// rate. Nothing here allocates: fixed-capacity Eigen types and buffers sized at construction.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "runtime/linear_step.hpp"
#include "runtime/tensor_simulator.hpp"

namespace gmp::rt {

namespace {
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, GMP_MAX_MODES,
                             GMP_MAX_MODES>;
constexpr int kMaxIterationsFree = 12;

/// The index of the pair (i, j), i ≤ j, in the order (0,0) (0,1) … (1,1) … (kinematics.hpp).
int pair_of(int i, int j, int s) {
  if (i > j) std::swap(i, j);
  return i * s - i * (i - 1) / 2 + (j - i);
}
}  // namespace

void TensorSimulator::weight_slope(const double* th, double* dw) const {
  if (invariant_ < 0) {
    dw[0] = 0.0;
    return;
  }
  const Eigen::Vector3d b(0.0, -std::sin(th[invariant_]), std::cos(th[invariant_]));
  Eigen::Map<Eigen::Vector3d>(dw).noalias() = harmonic_inverse_ * b;
}

void TensorSimulator::slopes(const TensorCell& cell, const double* w, const double* dw) {
  int order[kMaxAxes] = {};
  for (int a = 0; a < s_; ++a) {
    const int g = axis_of_[a];
    if (g >= 0) {
      order[g] = 1;
      step_table_.derivative(cell, order, dstep_[a].data());
      free_table_.derivative(cell, order, dfree_[a].data());
      if (modal_) k34_table_.derivative(cell, order, dk34_[a].data());
      order[g] = 0;
    }
    if (n_loads_ == 0) continue;
    std::fill(dload_[a].begin(), dload_[a].end(), 0.0);
    for (int k = 0; k < slices_; ++k) {
      double wk;
      if (g >= 0) {
        order[g] = 1;
        load_tables_[k].derivative(cell, order, slice_buf_.data());
        order[g] = 0;
        wk = slices_ == 1 ? 1.0 : w[k];
      } else {  // the first harmonic's slope
        load_tables_[k].value(cell, slice_buf_.data());
        wk = dw[k];
      }
      for (int j = 0; j < load_width_; ++j) dload_[a][j] += wk * slice_buf_[j];
    }
  }
}

void TensorSimulator::free_equations(const double* th, const double* thd, const double* thdd,
                                     const Vec& d, const Vec& v, const Vec& acc, bool jacobian,
                                     double bp, double gp, double kf, bool all_rows) {
  const int s = s_, nd = nd_, nd2 = nd * nd, P = pairs_, nl = n_loads_;
  const double* b = buf_.data();
  const double* m0 = fbuf_.data();
  const double* dm0 = m0 + s * s;
  const double* m1 = dm0 + s * s * s;
  const double* m2 = m1 + s * s * nd;
  const int o_m1 = s * s + s * s * s;  // m1's place in a row of the free table (and its slopes)
  const double* lb = load_buf_.data();
  auto SQ = [nd](const double* p) { return Eigen::Map<const RowMat>(p, nd, nd); };
  auto VC = [nd](const double* p) { return Eigen::Map<const Vec>(p, nd); };
  auto e = [&](int i, int j) { return VC(m1 + (i * s + j) * nd); };
  auto W = [&](int a, int i, int j) { return VC(m2 + (a * P + pair_of(i, j, s)) * nd); };
  auto H = [&](const double* base, int i, int j) { return SQ(base + o_H_ + (i * s + j) * nd2); };
  auto Kg2 = [&](int i, int j) { return SQ(b + o_Kg2_ + pair_of(i, j, s) * nd2); };
  const bool loadK = !db_.load_K.empty();

  // The δ equations (evaluate() assembled them at this θ, θ̇, θ̈).
  rE_.tail(nd).noalias() = Mr_ * acc;
  rE_.tail(nd).noalias() += C_ * v;
  rE_.tail(nd).noalias() += Ke_ * d;
  rE_.tail(nd) -= f_;
  if (jacobian) {
    JE_.setZero();
    JE_.bottomRightCorner(nd, nd) = bp * Mr_ + gp * C_ + kf * Ke_;
  }
  if (modal_) {  // the modal prestress's force F(δ) and tangent (linear_step.hpp)
    Vec F;
    Mat Kt;
    modal_prestress_terms(k34_.data(), nd, d, &Kt, &F, nullptr);
    rE_.tail(nd) += F;
    if (jacobian) JE_.bottomRightCorner(nd, nd) += kf * Kt;
  }

  for (int k = 0; k < s; ++k) {
    if (!free_[k] && !all_rows) {  // imposed: its correction is 0
      rE_(k) = 0.0;
      if (jacobian) JE_(k, k) = 1.0;
      continue;
    }
    double r = 0.0, scale = 0.0;
    Vec row = Vec::Zero(nd);  // ∂r_k/∂δ (times kf), with the rate and acceleration parts
    double gam[kMaxAxes * kMaxAxes];  // the coefficient of θ̇_jθ̇_m
    const Vec G1d = G1_[k] * d;
    const Vec g1k = VC(b + o_g1_ + k * nd);
    for (int j = 0; j < s; ++j) {
      const Vec Hd = H(b, k, j) * d;
      const double A = m0[k * s + j] + (e(k, j) + e(j, k)).dot(d) + d.dot(Hd);
      r += A * thdd[j];
      scale += std::abs(m0[k * s + j] * thdd[j]);
      row += kf * thdd[j] * (e(k, j) + e(j, k) + Hd + H(b, j, k) * d);
      if (jacobian) JE_(k, j) += bp * A;
    }
    r += (g1k + G1d).dot(acc);
    scale += std::abs(g1k.dot(acc));
    row += bp * (g1k + G1d) + kf * (G1_[k].transpose() * acc);
    // The θ̇_jθ̇_m terms, gam[j s + m] their coefficient.
    for (int j = 0; j < s; ++j)
      for (int m = 0; m < s; ++m) {
        const double G0 = dm0[(m * s + k) * s + j] - 0.5 * dm0[(k * s + j) * s + m];
        const Vec C = W(k, j, m) + VC(dfree_[m].data() + o_m1 + (j * s + k) * nd) - W(j, k, m);
        gam[j * s + m] = G0 + C.dot(d) + d.dot(H(dstep_[m].data(), k, j) * d) -
                         0.5 * d.dot(H(dstep_[k].data(), j, m) * d);
        scale += std::abs(thd[j] * thd[m] * G0);
        row += kf * thd[j] * thd[m] * C;
      }
    for (int j = 0; j < s; ++j) {
      const Vec ev = e(j, k) + H(b, j, k) * d;
      r += 2 * thd[j] * ev.dot(v);
      row += gp * (2 * thd[j]) * ev + kf * (2 * thd[j]) * (H(b, j, k).transpose() * v);
    }
    const Vec dKd = SQ(dstep_[k].data() + o_K_) * d;
    r += 0.5 * d.dot(dKd);
    row += kf * dKd;
    if (modal_) {  // + ∂V/∂θ_k at fixed δ of the modal prestress's cubic and quartic terms
      double dV = 0.0;
      Vec dF;
      modal_prestress_terms(dk34_[k].data(), nd, d, nullptr, &dF, &dV);
      r += dV;
      row += kf * dF;
    }
    for (int l = 0; l < nl; ++l) {
      const double a = amp_[l];
      if (a == 0.0) continue;
      if (loadK) {
        const Vec dKl = SQ(dload_[k].data() + o_loadK_ + l * nd2) * d;
        r += 0.5 * a * d.dot(dKl);
        row += kf * a * dKl;
      }
      const double tau = lb[o_tau_ + k * nl + l];
      const Vec taud = VC(lb + o_taud_ + (k * nl + l) * nd);
      r -= a * (tau + taud.dot(d));
      scale += std::abs(a * tau);
      row -= kf * a * taud;
    }
    for (int j = 0; j < s; ++j)
      for (int m = 0; m < s; ++m) r += thd[j] * thd[m] * gam[j * s + m];
    // The coordinate's force elements and the host's force.
    // (An imposed coordinate's row, for its drive torque: no force; its inputs are θ, θ̇, θ̈.)
    const int at = in_at_[k];
    const double ref = law_[k].servo ? in_[at + 1] : 0.0,
                 ref_dot = law_[k].servo ? in_[at + 2] : 0.0;
    double kq = 0.0, cq = 0.0;  // −∂Q/∂θ, −∂Q/∂θ̇
    // The force elements, and the host's force with its gradient about the step's start (at the
    // reset th_ is th: no share).
    const double Q = !free_[k]
                         ? 0.0
                         : law_[k].force(th[k], thd[k], ref, ref_dot, &kq, &cq) + in_[at] -
                               host_k_[k] * (th[k] - th_[k]) - host_c_[k] * (thd[k] - thd_[k]);
    kq += host_k_[k], cq += host_c_[k];
    r -= Q;
    scale += std::abs(Q);
    rE_(k) = r;
    scale_[k] = scale;
    if (!jacobian) continue;
    // The θ row: ∂/∂θ̇_l of the rate terms, the force elements' stiffness and damping.
    for (int l = 0; l < s; ++l) {
      double c = 2 * (e(l, k) + H(b, l, k) * d).dot(v);
      for (int m = 0; m < s; ++m) c += thd[m] * (gam[l * s + m] + gam[m * s + l]);
      JE_(k, l) += gp * c;
    }
    JE_(k, k) += kf * kq + gp * cq;
    JE_.block(k, s, 1, nd) = row.transpose();
  }
  if (!jacobian) return;
  // The δ equations' columns of θ_k: their θ̈_k and θ̇_k terms.
  for (int k = 0; k < s; ++k) {
    Vec col = bp * (VC(b + o_g1_ + k * nd) + G1_[k] * d) +
              gp * ((2.0 * G1_[k]) * v + ((G1_[k] - G1_prev_[k]) / h_) * d);
    for (int j = 0; j < s; ++j) {
      col -= gp * thd[j] * (H(b, k, j) * d + H(b, j, k) * d);
      col += gp * (2 * thd[j]) * VC(b + o_g2_ + pair_of(k, j, s) * nd);
      if (stiffening_) col += gp * (2 * thd[j]) * (Kg2(k, j) * d);
    }
    JE_.block(s, k, nd, 1) = col;
  }
}

gmp_status TensorSimulator::reset_coordinates(double t0, const double* theta,
                                              const double* theta_dot) {
  if (!any_free_) return reset_from_inputs(t0);
  if (!std::isfinite(t0))
    return fail(GMP_ERR_ARGUMENT, "gmp_reset_coordinates: t0 = %g is not a finite number", t0);
  if ((pending_ & required_) != required_)
    return fail(GMP_ERR_STATE,
                "gmp_reset_coordinates: not every imposed coordinate's inputs are set (t0 = %g s)",
                t0);
  double th[kMaxAxes] = {}, thd[kMaxAxes] = {}, thdd[kMaxAxes] = {}, w[3] = {}, dw[3] = {};
  for (int i = 0; i < s_; ++i) {
    if (free_[i]) {
      if (!std::isfinite(theta[i]) || !std::isfinite(theta_dot[i])) {
        std::snprintf(message_, sizeof message_,
                      "gmp_reset_coordinates: %s = %g, rate %g: not finite",
                      db_.axes[i].name.c_str(), theta[i], theta_dot[i]);
        return GMP_ERR_ARGUMENT;
      }
      th[i] = theta[i], thd[i] = theta_dot[i];
    } else {
      th[i] = in_[in_at_[i]], thd[i] = in_[in_at_[i] + 1], thdd[i] = in_[in_at_[i] + 2];
    }
  }
  TensorCell cell;
  if (!locate(th, &cell, w)) return outside_grid("gmp_reset_coordinates", th, t0);
  weight_slope(th, dw);
  for (int i = 0; i < s_; ++i)
    th_[i] = th[i], thd_[i] = thd[i];  // the host force's gradient: no share
  for (int i = 0; i < s_; ++i) G1_prev_[i].setZero();
  evaluate(cell, w, thd, thdd);
  for (int i = 0; i < s_; ++i) G1_prev_[i] = G1_[i];
  evaluate(cell, w, thd, thdd);  // with G1_prev = G1: no rate term at the start
  free_table_.value(cell, fbuf_.data());
  slopes(cell, w, dw);
  // At δ = δ̇ = 0 the equations are linear in the accelerations: M_ηη [θ̈; δ̈] = forces.
  const Vec zero = Vec::Zero(nd_);
  free_equations(th, thd, thdd, zero, zero, zero, true, 1.0, 0.0, 0.0);
  luE_.compute(JE_);
  xE_ = luE_.solve(-rE_);
  if (!xE_.allFinite())
    return fail(GMP_ERR_SOLVER,
                "gmp_reset_coordinates: the initial accelerations are not finite (t0 = %g s)", t0);
  t0_ = t_ = t0;
  steps_ = 0;
  for (int i = 0; i < s_; ++i) {
    th_[i] = th[i], thd_[i] = thd[i];
    thdd_[i] = free_[i] ? xE_(i) : thdd[i];
    a_th_[i] = thdd_[i];
  }
  d_.setZero();
  v_.setZero();
  acc_ = xE_.tail(nd_);
  a_ = acc_;
  started_ = true;
  pending_ = 0;
  message_[0] = '\0';
  return GMP_OK;
}

gmp_status TensorSimulator::step_free() {
  const AlphaStep st = st_;  // a local copy: the stores of the step cannot alias it
  const double h = h_;
  const double tn1 = t0_ + static_cast<double>(steps_ + 1) * h;
  // Predictor: the recurrences for the free θ and for δ; the imposed θ from the inputs.
  double th[kMaxAxes] = {}, thd[kMaxAxes] = {}, thdd[kMaxAxes] = {}, w[3] = {}, dw[3] = {};
  for (int i = 0; i < s_; ++i) {
    if (free_[i]) {
      st.predict(th_[i], thd_[i], thdd_[i], a_th_[i], th[i], thd[i]);
    } else {
      th[i] = in_[in_at_[i]], thd[i] = in_[in_at_[i] + 1], thdd[i] = in_[in_at_[i] + 2];
    }
  }
  Vec d, v, acc = Vec::Zero(nd_);
  st.predict(d_, v_, acc_, a_, d, v);
  const int most = fixed_iterations_ > 0 ? fixed_iterations_ : kMaxIterationsFree;
  bool converged = false;
  TensorCell cell;
  for (int it = 0; it <= most; ++it) {
    if (fixed_iterations_ > 0 && it == most) {  // a bounded cost: `most` corrections, no check
      converged = true;
      last_iterations_ = it;
      break;
    }
    if (!locate(th, &cell, w)) return outside_grid("gmp_step", th, tn1);
    weight_slope(th, dw);
    evaluate(cell, w, thd, thdd);
    free_table_.value(cell, fbuf_.data());
    slopes(cell, w, dw);
    free_equations(th, thd, thdd, d, v, acc, true, st.beta_p, st.gamma_p, 1.0);
    if (fixed_iterations_ == 0 && it > 0) {
      bool ok = (rE_.tail(nd_).array().abs() < tol_.array()).all();
      for (int k = 0; k < s_ && ok; ++k)
        if (free_[k]) ok = std::abs(rE_(k)) < 1e-10 * scale_[k] + 1e-14;
      if (ok) {
        converged = true;
        last_iterations_ = it;
        break;
      }
    }
    if (it == most) break;
    luE_.compute(JE_);
    xE_ = luE_.solve(-rE_);
    for (int i = 0; i < s_; ++i)
      if (free_[i]) st.correct(xE_(i), th[i], thd[i], thdd[i]);
    st.correct(xE_.tail(nd_), d, v, acc);
  }
  bool finite = d.allFinite();
  for (int i = 0; i < s_; ++i) finite = finite && std::isfinite(th[i]) && std::isfinite(thd[i]);
  if (!converged || !finite)
    return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                tn1);
  if (fixed_iterations_ > 0) {  // G1 at θ_{n+1}, which no evaluation has seen
    if (!locate(th, &cell, w)) return outside_grid("gmp_step", th, tn1);
    evaluate(cell, w, thd, thdd);
  }
  for (int i = 0; i < s_; ++i) {
    st.advance(thdd[i], thdd_[i], a_th_[i]);
    th_[i] = th[i], thd_[i] = thd[i], thdd_[i] = thdd[i];
    G1_prev_[i] = G1_[i];
  }
  st.advance(acc, acc_, a_);
  acc_ = acc;
  d_ = d;
  v_ = v;
  t_ = tn1;
  ++steps_;
  pending_ = 0;
  return GMP_OK;
}

double TensorSimulator::energy() {
  if (!any_free_ || !started_ || stiffening_) return std::nan("");
  for (double a : amp_)
    if (a != 0.0) return std::nan("");
  TensorCell cell;
  double w[3] = {}, dw[3] = {};
  if (!locate(th_.data(), &cell, w)) return std::nan("");
  weight_slope(th_.data(), dw);
  evaluate(cell, w, thd_.data(), thdd_.data());
  free_table_.value(cell, fbuf_.data());
  slopes(cell, w, dw);
  const int s = s_, nd = nd_, nd2 = nd * nd;
  const double* b = buf_.data();
  const double* m0 = fbuf_.data();
  const double* m1 = m0 + s * s + s * s * s;
  auto SQ = [nd](const double* p) { return Eigen::Map<const RowMat>(p, nd, nd); };
  auto VC = [nd](const double* p) { return Eigen::Map<const Vec>(p, nd); };
  const Vec& d = d_;
  const Vec& v = v_;
  double T = 0.5 * v.dot(Mr_ * v), V = 0.5 * d.dot(Kr_ * d);
  if (modal_) {  // + the potential's cubic and quartic terms
    double Vm = 0.0;
    modal_prestress_terms(k34_.data(), nd, d, nullptr, nullptr, &Vm);
    V += Vm;
  }
  for (int i = 0; i < s; ++i) {
    T += thd_[i] * (VC(b + o_g1_ + i * nd) + G1_[i] * d).dot(v);
    for (int j = 0; j < s; ++j) {
      const double A = m0[i * s + j] +
                       (VC(m1 + (i * s + j) * nd) + VC(m1 + (j * s + i) * nd)).dot(d) +
                       d.dot(SQ(b + o_H_ + (i * s + j) * nd2) * d);
      T += 0.5 * thd_[i] * thd_[j] * A;
    }
    if (law_[i].spring)
      V += 0.5 * law_[i].stiffness * (th_[i] - law_[i].rest) * (th_[i] - law_[i].rest);
  }
  return T + V;
}

}  // namespace gmp::rt
