// The step of an imposed coordinate with fixed-size kernels: for nδ ≤ 4 and linear interpolation
// (chosen at construction), every per-point quantity of the step lies in one packed table, so a
// step is one lookup of θ, one interpolation of 6nδ² + 7nδ contiguous values, and Eigen's
// fixed-size arithmetic (a closed-form inverse for the iteration matrix). The same equations as
// Simulator::step's general path, to round-off (tested). With the modal prestress the elastic
// force is nonlinear in δ: K3 and K4 follow in the packed table, and Newton iterates.
#include <cmath>

#include "runtime/linear_step.hpp"
#include "runtime/simulator.hpp"

namespace gmp::rt {

template <int N>
gmp_status Simulator::step_fixed() {
  using MN = Eigen::Matrix<double, N, N>;  // the packed table's squares are column-major
  using VN = Eigen::Matrix<double, N, 1>;
  using MapV = Eigen::Map<VN>;
  // The state in place (sized nδ = N at open): no copies through dynamic-size assignments.
  MapV acc_s(acc_.data()), a_s(a_.data()), d_s(d_.data()), v_s(v_.data());
  Eigen::Map<Eigen::Matrix<double, N, N>> G1prev(G1_prev_.data());
  int i = in_cell_i_;
  double t = in_cell_t_;
  if (!in_cell_ && !locate(in_[0], &i, &t)) return outside_grid("gmp_step", in_[0], t_ + h_);
  constexpr int N2 = N * N;
  double* b = packed_buffer_.data();
  packed_.linear_value<6 * N2 + 6 * N>(i, t, b);
  const Eigen::Map<const MN> M(b), K(b + N2), G1(b + 2 * N2), H(b + 3 * N2), Kg1(b + 4 * N2),
      Kg2(b + 5 * N2);
  const Eigen::Map<const VN> g1(b + 6 * N2), g2(b + 6 * N2 + N), tol(b + 6 * N2 + 2 * N);
  const double thd = in_[1], thdd = in_[2], h = h_;
  const MN C = (2.0 * thd) * G1;
  MN Ke = K + thdd * (G1 + Kg1) + (thd * inv_h_) * (G1 - G1prev) + (thd * thd) * (Kg2 - H);
  VN f = -thdd * g1 - (thd * thd) * g2;
  if (stiffening_) {  // the prestress force
    const Eigen::Map<const VN> p11(b + 6 * N2 + 3 * N), p12(b + 6 * N2 + 4 * N),
        p22(b + 6 * N2 + 5 * N);
    const double w2 = thd * thd;
    f -= (thdd * thdd) * p11 + (thdd * w2) * p12 + (w2 * w2) * p22;
  }
  if (n_loads_ > 0) {  // the external loads, from their own tables
    load_terms(i, t, false);
    f += Eigen::Map<const VN>(lf_.data());
    if (!db_.load_K.empty())
      Ke += Eigen::Map<const MN>(lk_.data());  // lk_ is nδ × nδ, column-major
  }

  const VN acc_n = acc_s, a_n = a_s, d_n = d_s, v_n = v_s;
  const AlphaStep st = st_;  // a local copy: the stores of the step cannot alias it
  VN d, v, acc = VN::Zero();
  st.predict(d_n, v_n, acc_n, a_n, d, v);
  if (modal_) {  // Newton on M δ̈ + C δ̇ + Ke δ + F(δ) = f, as linear_alpha_step does
    constexpr int kBase = 6 * N2 + 7 * N + 2, kModal = N2 * N + N2 * N2;
    packed_.value(i, t, b + kBase, kBase, kModal);  // K3 and K4 at θ
    const int most = fixed_iterations_ > 0 ? fixed_iterations_ : 12;
    bool converged = false;
    for (int it = 0; it <= most; ++it) {
      if (fixed_iterations_ > 0 && it == most) {  // a bounded cost: no check
        converged = true;
        last_iterations_ = it;
        break;
      }
      VN F;
      MN Kt;
      modal_prestress_terms<N>(b + kBase, N, d, &Kt, &F, nullptr);
      const VN r = M * acc + C * v + Ke * d - f + F;
      if (it > 0 && (r.array().abs() < tol.array()).all()) {
        converged = true;
        last_iterations_ = it;
        break;
      }
      if (it == most) break;
      const MN S = st.beta_p * M + st.gamma_p * C + Ke + Kt;
      const VN x = -(S.inverse() * r);
      st.correct(x, d, v, acc);
    }
    if (!converged || !d.allFinite())
      return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                  t_ + h);
  } else {
    // One Newton correction solves the linear equations; then the residual check of paper Eq. 27.
    const VN r0 = C * v + Ke * d - f;
    const MN S = st.beta_p * M + st.gamma_p * C + Ke;
    const VN x = -(S.inverse() * r0);
    st.correct(x, d, v, acc);
    if (fixed_iterations_ != 1) {
      // The residual after the correction, M δ̈ + C δ̇ + Ke δ − f with δ̈ = β′x, δ̇ = δ̇_p + γ′x,
      // δ = δ_p + x, is r0 + S x exactly (the equations are linear): one product instead of three.
      const VN r = r0 + S * x;
      if (!((r.array().abs() < tol.array()).all()) || !d.allFinite())
        return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                    t_ + h);
    }
    last_iterations_ = 1;
  }
  VN a = a_n;
  st.advance(acc, acc_n, a);
  a_s = a;
  acc_s = acc;
  d_s = d;
  v_s = v;
  G1prev = G1;
  t_ = t0_ + static_cast<double>(++steps_) * h;
  theta_ = in_[0];
  theta_dot_ = in_[1];
  theta_ddot_ = in_[2];
  pending_ = 0;
  in_cell_ = false;
  cell_i_ = i, cell_t_ = t;
  return GMP_OK;
}

template gmp_status Simulator::step_fixed<1>();
template gmp_status Simulator::step_fixed<2>();
template gmp_status Simulator::step_fixed<3>();
template gmp_status Simulator::step_fixed<4>();

}  // namespace gmp::rt
