#include "runtime/kernels/imposed_kernel.hpp"

#include <type_traits>

#include "runtime/linear_step.hpp"

namespace gmp::rt {

namespace {

/// nδ = N modes (Eigen::Dynamic: any) and Ns coordinates, both known at compile time so that the
/// sums over the coordinates unroll (the general kernel: Eigen::Dynamic and 0, both at run time).
template <int N, int Ns>
class FixedImposedKernel final : public ImposedKernel {
  using V = typename ModeSpace<N>::V;
  using M = typename ModeSpace<N>::M;
  /// Small fixed sizes invert in closed form; the others factorize.
  static constexpr bool kClosedForm = N != Eigen::Dynamic && N <= 4;

 public:
  explicit FixedImposedKernel(const ImposedLayout& l) : l_(l), ms_{l.nd} {
    if constexpr (N == Eigen::Dynamic) lu_ = Eigen::PartialPivLU<M>(l.nd);
  }
  const char* name() const override { return N == Eigen::Dynamic ? "general" : "fixed-size"; }

  // Flattened: Eigen's small fixed-size loops inline into the step instead of being called.
  GMP_KERNEL_FLATTEN bool step(const ImposedTerms& at, const AlphaStep& st, int fixed,
                               ModalState& x, int* iterations) override {
    M Mr, C, Ke;
    V f, tol;
    assemble_equations<N, Ns>(ms_, l_, at, st.inv_h, x.G1, Mr, C, Ke, f, tol);
    const auto F = [&](const V& d, V& force, M& Kt) {
      typename ModeTypes<N>::M tangent;  // symmetric: either storage order
      modal_prestress_terms<N>(at.k34, ms_.nd, d, &tangent, &force, nullptr);
      Kt = tangent;
    };
    const bool ok = l_.modal ? advance<true>(st, fixed, Mr, C, Ke, f, tol, F, x, iterations)
                             : advance<false>(st, fixed, Mr, C, Ke, f, tol, F, x, iterations);
    if (!ok) return false;
    const int s = Ns > 0 ? Ns : l_.s;
    const RowOffsets o(s, ms_.nd);
    for (int i = 0; i < s; ++i) x.G1[i] = ms_.square(at.row + o.G1 + i * ms_.nd * ms_.nd);
    return true;
  }

 private:
  ImposedLayout l_;
  ModeSpace<N> ms_;
  M S_;                        ///< the iteration matrix's inverse where a closed form is used
  Eigen::PartialPivLU<M> lu_;  ///< its factors elsewhere (the general kernel: sized at open)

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
    const int nd = ms_.nd;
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

}  // namespace

std::unique_ptr<ImposedKernel> make_imposed_kernel(const ImposedLayout& layout, bool fixed_size) {
  return choose_kernel<ImposedKernel, FixedImposedKernel>(layout, layout.nd, layout.s, fixed_size);
}

}  // namespace gmp::rt
