// One generalized-α step of the reduced ODE of an imposed coordinate (or several), linear in δ
// (or with a nonlinear elastic force F(δ), the modal prestress):
//   M δ̈ + C δ̇ + Ke δ (+ F(δ)) = f at t_{n+1},
// with the same recurrences and constants as the full model (common/generalized_alpha.hpp): the
// predictor, one Newton correction (which solves the linear equations) and the residual check of
// paper Eq. 27, |r| < tol per mode, or exactly `fixed` corrections without the check (a bounded
// cost for hard real time). Shared by Simulator (one coordinate, general path) and TensorSimulator;
// no allocation (fixed-capacity Eigen types, work space passed in).
#pragma once

#include <type_traits>

#include "common/generalized_alpha.hpp"
#include "runtime/engine.hpp"

namespace gmp::rt {

/// No elastic force beyond Ke δ: the equations are linear.
struct Linear {
  static constexpr bool active = false;
  void operator()(const Vec&, Vec&, Mat&) const {}
};

/// A nonlinear elastic force from a callable f(δ, F, Kt).
template <class Fn>
struct NonlinearForce {
  static constexpr bool active = true;
  Fn f;
  void operator()(const Vec& d, Vec& F, Mat& Kt) const { f(d, F, Kt); }
};

/// The vector and matrix types of nδ = N modes: fixed-size, or the runtime's fixed-capacity Vec and
/// Mat for N = Eigen::Dynamic.
template <int N>
struct ModeTypes {
  using V = Eigen::Matrix<double, N, 1>;
  using M = Eigen::Matrix<double, N, N>;
};
template <>
struct ModeTypes<Eigen::Dynamic> {
  using V = Vec;
  using M = Mat;
};

/// The modal prestress's terms from one row k of its table (K3 [k][i][j] then K4 [k][l][i][j], at θ or
/// a θ-slope): the tangent Kt = K3[δ] + ½ K4[δ, δ], the force F = ½ K3[δ, δ] + ⅙ K4[δ, δ, δ]
/// (= ∂V/∂δ) and the potential V = ⅙ K3[δ,δ,δ] + 1/24 K4[δ,δ,δ,δ]; any of them may be null. The
/// tensors are symmetric, so either storage order of a block reads the same. N = nδ on the
/// fixed-size kernels, Eigen::Dynamic on the general path. No allocation.
template <int N = Eigen::Dynamic>
inline void modal_prestress_terms(const double* k, int nd, const typename ModeTypes<N>::V& d,
                                  typename ModeTypes<N>::M* Kt, typename ModeTypes<N>::V* F,
                                  double* V) {
  using M = typename ModeTypes<N>::M;
  using Block =
      std::conditional_t<N == Eigen::Dynamic, Eigen::MatrixXd, Eigen::Matrix<double, N, N>>;
  if constexpr (N != Eigen::Dynamic) nd = N;
  const int n2 = nd * nd, n3 = n2 * nd;
  M A = M::Zero(nd, nd), B = M::Zero(nd, nd);  // K3[δ], K4[δ, δ]
  for (int a = 0; a < nd; ++a) {
    A += d(a) * Eigen::Map<const Block>(k + a * n2, nd, nd);
    for (int b = 0; b < nd; ++b)
      B += (d(a) * d(b)) * Eigen::Map<const Block>(k + n3 + (a * nd + b) * n2, nd, nd);
  }
  const typename ModeTypes<N>::V Ad = A * d, Bd = B * d;
  if (Kt) *Kt = A + 0.5 * B;
  if (F) *F = 0.5 * Ad + Bd / 6.0;
  if (V) *V = d.dot(Ad) / 6.0 + d.dot(Bd) / 24.0;
}

/// One step of the recurrences st (common/generalized_alpha.hpp) from the state (d, v, acc, a)
/// at t_n (δ, δ̇, δ̈ and the acceleration-like variable of the recurrences), advanced to t_{n+1} on
/// success; S, lu, r, x are work space sized nδ. Returns false (the state unchanged) if the
/// residual check fails after the iterations or δ is not finite; iterations receives the Newton
/// corrections done.
/// With a nonlinear elastic force (Nonlinear::active; the modal prestress), nl(δ, F, Kt) gives the
/// force F(δ) added to Ke δ and its tangent Kt; every iteration then re-forms the iteration
/// matrix (Newton), up to 12 of them.
template <class Nonlinear = Linear>
inline bool linear_alpha_step(const AlphaStep& recurrence, const Mat& M, const Mat& C,
                              const Mat& Ke, const Vec& f, const Vec& tol, int fixed, Vec& d_n,
                              Vec& v_n, Vec& acc_n, Vec& a_n, Mat& S, Eigen::PartialPivLU<Mat>& lu,
                              Vec& r, Vec& x, int* iterations, const Nonlinear& nl = {}) {
  constexpr int kMaxIterations = Nonlinear::active ? 12 : 3;
  const AlphaStep st = recurrence;  // a local copy: the stores of the step cannot alias it
  const Eigen::Index nd = d_n.size();
  Vec F;
  Mat Kt;
  Vec d, v, acc = Vec::Zero(nd);
  st.predict(d_n, v_n, acc_n, a_n, d, v);
  bool converged = false;
  const int most = fixed > 0 ? fixed : kMaxIterations;
  for (int it = 0; it <= most; ++it) {
    if (fixed > 0 && it == most) {  // a bounded cost: no check
      converged = true;
      *iterations = it;
      break;
    }
    r.noalias() = M * acc;
    r.noalias() += C * v;
    r.noalias() += Ke * d;
    r -= f;
    if constexpr (Nonlinear::active) {
      nl(d, F, Kt);
      r += F;
    }
    if (it > 0 && (r.array().abs() < tol.array()).all()) {
      converged = true;
      *iterations = it;
      break;
    }
    if (it == most) break;
    if (Nonlinear::active || it == 0) {
      S = st.beta_p * M + st.gamma_p * C + Ke;
      if constexpr (Nonlinear::active) S += Kt;
      lu.compute(S);
    }
    x = lu.solve(-r);
    st.correct(x, d, v, acc);
  }
  if (!converged || !d.allFinite()) return false;
  st.advance(acc, acc_n, a_n);
  acc_n = acc;
  d_n = d;
  v_n = v;
  return true;
}

}  // namespace gmp::rt
