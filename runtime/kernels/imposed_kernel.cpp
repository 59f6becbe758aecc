#include "runtime/kernels/imposed_kernel.hpp"

#include <type_traits>

#include "runtime/linear_step.hpp"

namespace gmp::rt {

namespace {

constexpr int kLargestFixed = 8;  ///< the largest nδ with a fixed-size kernel

/// nδ = N modes (Eigen::Dynamic: any) and Ns coordinates, both known at compile time so that the
/// sums over the coordinates unroll.
template <int N, int Ns>
class FixedImposedKernel final : public ImposedKernel {
  using V = typename ModeTypes<N>::V;
  /// The tables' squares are row-major, so the kernel's are too: their sums vectorize.
  static constexpr int kOrder = N == 1 ? Eigen::ColMajor : Eigen::RowMajor;
  using M = std::conditional_t<N == Eigen::Dynamic,
                               Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor,
                                             GMP_MAX_MODES, GMP_MAX_MODES>,
                               Eigen::Matrix<double, N, N, kOrder>>;
  using RowM = M;
  /// Small fixed sizes invert in closed form; the others factorize.
  static constexpr bool kClosedForm = N != Eigen::Dynamic && N <= 4;

 public:
  explicit FixedImposedKernel(const ImposedLayout& l) : l_(l), nd_(l.nd) {
    if constexpr (N == Eigen::Dynamic) lu_ = Eigen::PartialPivLU<M>(nd_);
  }
  const char* name() const override { return N == Eigen::Dynamic ? "general" : "fixed-size"; }

  // Flattened: Eigen's small fixed-size loops inline into the step instead of being called.
  [[gnu::flatten]] bool step(const ImposedTerms& at, const AlphaStep& st, int fixed, ModalState& x,
                             int* iterations) override {
    M Mr, C, Ke;
    V f, tol;
    assemble(at, st.inv_h, x.G1, Mr, C, Ke, f, tol);
    const auto F = [&](const V& d, V& force, M& Kt) {
      typename ModeTypes<N>::M tangent;  // symmetric: either storage order
      modal_prestress_terms<N>(at.k34, nd_, d, &tangent, &force, nullptr);
      Kt = tangent;
    };
    const bool ok = l_.modal ? advance<true>(st, fixed, Mr, C, Ke, f, tol, F, x, iterations)
                             : advance<false>(st, fixed, Mr, C, Ke, f, tol, F, x, iterations);
    if (!ok) return false;
    const double* G1 = at.row + 2 * nd_ * nd_;
    for (int i = 0; i < Ns; ++i) x.G1[i] = square(G1 + i * nd_ * nd_);
    return true;
  }

 private:
  ImposedLayout l_;
  int nd_;
  M S_;                     ///< the iteration matrix (the general kernel: sized at open)
  Eigen::PartialPivLU<M> lu_;  ///< its factors where no closed form is used

  Eigen::Map<const RowM> square(const double* p) const {
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const RowM>(p, nd_, nd_);
    else
      return Eigen::Map<const RowM>(p);
  }
  Eigen::Map<const V> vector(const double* p) const {
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const V>(p, nd_);
    else
      return Eigen::Map<const V>(p);
  }
  /// G1_i at t_n, from the runtime's fixed-capacity (column-major) storage.
  auto previous(const Mat& G) const {
    using ColM = typename ModeTypes<N>::M;
    if constexpr (N == Eigen::Dynamic)
      return Eigen::Map<const ColM>(G.data(), nd_, nd_);
    else
      return Eigen::Map<const ColM>(G.data());
  }

  /// The equations' matrices and force at t_{n+1} (runtime/tensor_simulator.hpp), in the order
  /// the general kernel and the free step's evaluate() sum them.
  void assemble(const ImposedTerms& at, double inv_h, const std::array<Mat, kMaxAxes>& G1prev, M& Mr,
                M& C, M& Ke, V& f, V& tol) const {
    constexpr int s = Ns, pairs = Ns * (Ns + 1) / 2;
    const int nd = nd_, nd2 = nd * nd;
    const double* b = at.row;
    const double* G1 = b + 2 * nd2;
    const double* H = G1 + s * nd2;
    const double* g1 = H + s * s * nd2;
    const double* g2 = g1 + s * nd;
    const double* Kg1 = g2 + pairs * nd + nd;
    const double* Kg2 = Kg1 + s * nd2;
    const double *thd = at.thd, *thdd = at.thdd;
    Mr = square(b);
    Ke = square(b + nd2);
    tol = vector(g2 + pairs * nd);
    C.setZero(nd, nd);
    f.setZero(nd);
    for (int i = 0; i < s; ++i) {
      const auto Gi = square(G1 + i * nd2);
      C += (2.0 * thd[i]) * Gi;
      Ke += thdd[i] * Gi + (thd[i] * inv_h) * (Gi - previous(G1prev[i]));
      f -= thdd[i] * vector(g1 + i * nd);
      for (int j = 0; j < s; ++j) Ke -= (thd[i] * thd[j]) * square(H + (i * s + j) * nd2);
      if (l_.stiffening && l_.acceleration_prestress[i]) Ke += thdd[i] * square(Kg1 + i * nd2);
      for (int j = i; j < s; ++j) {
        const int pair = i * s - i * (i - 1) / 2 + (j - i);  // kinematics.hpp, pair_index
        const double w2 = (i == j ? 1.0 : 2.0) * thd[i] * thd[j];
        f -= w2 * vector(g2 + pair * nd);
        if (l_.stiffening) Ke += w2 * square(Kg2 + pair * nd2);
      }
    }
    if (l_.force) {  // one imposed coordinate: −(θ̈² p11 + θ̈θ̇² p12 + θ̇⁴ p22)
      const double a = thdd[0], w2 = thd[0] * thd[0];
      f -= (a * a) * vector(at.force) + (a * w2) * vector(at.force + nd) +
           (w2 * w2) * vector(at.force + 2 * nd);
    }
    for (int k = 0; k < l_.n_loads; ++k) f += at.amp[k] * vector(at.loads + k * nd);
    if (l_.load_K)  // the loads' prestress: Σ_k a_k K_k
      for (int k = 0; k < l_.n_loads; ++k)
        Ke += at.amp[k] * square(at.loads + l_.n_loads * nd + k * nd2);
  }

  /// x = −S⁻¹ r, S factorized anew when `factor`.
  void solve(const M& S, bool factor, const V& r, V& x) {
    if constexpr (kClosedForm) {
      if (factor) S_ = S.inverse();
      x.noalias() = -(S_ * r);
    } else {
      if (factor) lu_.compute(S);
      x = -lu_.solve(r);
    }
  }

  /// The predictor and the corrections (linear: r after a correction is r + S x exactly, one
  /// product instead of three; modal: the residual and tangent anew each iteration).
  template <bool kModal, class Force>
  bool advance(const AlphaStep& st, int fixed, const M& Mr, const M& C, const M& Ke, const V& f,
               const V& tol, const Force& F, ModalState& x, int* iterations) {
    constexpr int kMaxIterations = kModal ? 12 : 3;
    const int nd = nd_;
    V d_n = x.d, v_n = x.v, acc_n = x.acc, a_n = x.a;
    V d, v, acc = V::Zero(nd), r, dx, force;
    M Kt, S;
    st.predict(d_n, v_n, acc_n, a_n, d, v);
    const auto residual = [&] {
      r.noalias() = Mr * acc;
      r.noalias() += C * v;
      r.noalias() += Ke * d;
      r -= f;
      if constexpr (kModal) {
        F(d, force, Kt);
        r += force;
      }
    };
    if constexpr (kModal) {
      residual();
    } else {  // the predictor's δ̈ is 0
      r.noalias() = C * v;
      r.noalias() += Ke * d;
      r -= f;
    }
    const int most = fixed > 0 ? fixed : kMaxIterations;
    bool converged = false;
    for (int it = 0;; ++it) {
      if (fixed > 0 && it == most) {  // a bounded cost: no check
        converged = true;
        *iterations = it;
        break;
      }
      if (it > 0 && (r.array().abs() < tol.array()).all()) {
        converged = true;
        *iterations = it;
        break;
      }
      if (it == most) break;
      const bool factor = kModal || it == 0;
      if (factor) {
        S = st.beta_p * Mr + st.gamma_p * C + Ke;
        if constexpr (kModal) S += Kt;
      }
      solve(S, factor, r, dx);
      st.correct(dx, d, v, acc);
      if (fixed > 0 && it + 1 == most) continue;  // no check follows: no residual needed
      if constexpr (kModal)
        residual();
      else
        r.noalias() += S * dx;
    }
    if (!converged || !d.allFinite()) return false;
    st.advance(acc, acc_n, a_n);
    x.d = d, x.v = v, x.acc = acc, x.a = a_n;
    return true;
  }
};

template <int N>
std::unique_ptr<ImposedKernel> with_coordinates(const ImposedLayout& l) {
  switch (l.s) {
    case 1:
      return std::make_unique<FixedImposedKernel<N, 1>>(l);
    case 2:
      return std::make_unique<FixedImposedKernel<N, 2>>(l);
    default:
      static_assert(kMaxAxes == 3, "a kernel per coordinate count");
      return std::make_unique<FixedImposedKernel<N, 3>>(l);
  }
}

template <int N>
std::unique_ptr<ImposedKernel> fixed_or_larger(const ImposedLayout& l) {
  if constexpr (N > kLargestFixed) {
    return with_coordinates<Eigen::Dynamic>(l);
  } else {
    if (l.nd == N) return with_coordinates<N>(l);
    return fixed_or_larger<N + 1>(l);
  }
}

}  // namespace

std::unique_ptr<ImposedKernel> make_imposed_kernel(const ImposedLayout& layout, bool fixed_size) {
  return fixed_size ? fixed_or_larger<1>(layout) : with_coordinates<Eigen::Dynamic>(layout);
}

}  // namespace gmp::rt
