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
constexpr int kMaxIterationsFree = 12;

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
  const int nd2 = nd_ * nd_, o_m1 = s_ * s_ + s_ * s_ * s_;  // m1's place in the inertia row
  for (int a = 0; a < s_; ++a) {
    const int g = axis_of_[a];
    if (g >= 0) {
      // Only the slopes the θ equations read: K's and H's, m1's, the loads' K's, K3 and K4.
      order[g] = 1;
      step_table_.derivative(cell, order, dstep_[a].data(), nd2, o_K_);
      step_table_.derivative(cell, order, dstep_[a].data(), s_ * s_ * nd2, o_H_);
      free_table_.derivative(cell, order, dfree_[a].data(), s_ * s_ * nd_, o_m1);
      if (modal_) k34_table_.derivative(cell, order, dk34_[a].data());
      order[g] = 0;
    }
    if (db_.load_K.empty()) continue;  // the loads' stiffness is the only slope of theirs read
    const int first = o_loadK_, count = o_tau_ - o_loadK_;
    std::fill_n(dload_[a].begin() + first, count, 0.0);
    for (int k = 0; k < slices_; ++k) {
      double wk;
      if (g >= 0) {
        order[g] = 1;
        load_tables_[k].derivative(cell, order, slice_buf_.data(), count, first);
        order[g] = 0;
        wk = slices_ == 1 ? 1.0 : w[k];
      } else {  // the first harmonic's slope
        const int none[kMaxAxes] = {};
        load_tables_[k].derivative(cell, none, slice_buf_.data(), count, first);
        wk = dw[k];
      }
      for (int j = first; j < first + count; ++j) dload_[a][j] += wk * slice_buf_[j];
    }
  }
}

void TensorSimulator::free_equations(const double* th, const double* thd, const double* thdd,
                                     const Vec& d, const Vec& v, const Vec& acc, bool jacobian,
                                     double bp, double gp, double kf, bool all_rows) {
  FreeTerms at;
  at.step = step_terms(thd, thdd);
  if (n_loads_ > 0) at.step.loads = load_buf_.data();  // the whole row: the torques on θ too
  at.inertia = fbuf_.data();
  for (int a = 0; a < s_; ++a) {
    at.d_step[a] = dstep_[a].data(), at.d_inertia[a] = dfree_[a].data();
    at.d_loads[a] = dload_[a].data();
    if (modal_) at.d_k34[a] = dk34_[a].data();
  }
  // The force elements, and the host's force with its gradient about the step's start (at the
  // reset th_ is th: no share). An imposed coordinate: none (its inputs are θ, θ̇, θ̈).
  for (int k = 0; k < s_; ++k) {
    if (!free_[k]) continue;
    const int in = in_at_[k];
    const double ref = law_[k].servo ? in_[in + 1] : 0.0,
                 ref_dot = law_[k].servo ? in_[in + 2] : 0.0;
    double kq = 0.0, cq = 0.0;  // −∂Q/∂θ, −∂Q/∂θ̇
    at.Q[k] = law_[k].force(th[k], thd[k], ref, ref_dot, &kq, &cq) + in_[in] -
              host_k_[k] * (th[k] - th_[k]) - host_c_[k] * (thd[k] - thd_[k]);
    at.kq[k] = kq + host_k_[k], at.cq[k] = cq + host_c_[k];
  }
  free_kernel_->equations(at, G1_prev_, st_.inv_h, d, v, acc, jacobian, bp, gp, kf, all_rows,
                          rE_.data(), scale_.data());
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
  interpolate(cell, w);
  keep_G1();  // no rate term at the start
  free_table_.value(cell, fbuf_.data());
  slopes(cell, w, dw);
  // At δ = δ̇ = 0 the equations are linear in the accelerations: M_ηη [θ̈; δ̈] = forces.
  const Vec zero = Vec::Zero(nd_);
  free_equations(th, thd, thdd, zero, zero, zero, true, 1.0, 0.0, 0.0);
  free_kernel_->solve(rE_.data(), xE_.data());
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
    interpolate(cell, w);
    free_table_.value(cell, fbuf_.data());
    slopes(cell, w, dw);
    free_equations(th, thd, thdd, d, v, acc, true, st.beta_p, st.gamma_p, 1.0);
    if (fixed_iterations_ == 0 && it > 0) {
      const Eigen::Map<const Vec> tol(buf_.data() + o_g2_ + pairs_ * nd_, nd_);
      bool ok = (rE_.tail(nd_).array().abs() < tol.array()).all();
      for (int k = 0; k < s_ && ok; ++k)
        if (free_[k]) ok = std::abs(rE_(k)) < 1e-10 * scale_[k] + 1e-14;
      if (ok) {
        converged = true;
        last_iterations_ = it;
        break;
      }
    }
    if (it == most) break;
    free_kernel_->solve(rE_.data(), xE_.data());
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
    interpolate(cell, w);
  }
  keep_G1();
  for (int i = 0; i < s_; ++i) {
    st.advance(thdd[i], thdd_[i], a_th_[i]);
    th_[i] = th[i], thd_[i] = thd[i], thdd_[i] = thdd[i];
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
  auto SQ = [nd](const double* p) { return Eigen::Map<const Mat>(p, nd, nd); };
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
