#include "runtime/kernels/free_kernel.hpp"

#include <cmath>

namespace gmp::rt {

namespace {

/// nδ = N modes (Eigen::Dynamic: any) and Ns coordinates, both known at compile time (the general
/// kernel: Eigen::Dynamic and 0, both at run time).
template <int N, int Ns>
class FixedFreeKernel final : public FreeKernel {
  using V = typename ModeSpace<N>::V;
  using M = typename ModeSpace<N>::M;
  static constexpr int kEta = N == Eigen::Dynamic ? Eigen::Dynamic : Ns + N;
  using J =
      std::conditional_t<N == Eigen::Dynamic,
                         Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                       GMP_MAX_MODES + kMaxAxes, GMP_MAX_MODES + kMaxAxes>,
                         Eigen::Matrix<double, kEta, kEta>>;
  using VE = std::conditional_t<
      N == Eigen::Dynamic,
      Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, GMP_MAX_MODES + kMaxAxes, 1>,
      Eigen::Matrix<double, kEta, 1>>;

 public:
  explicit FixedFreeKernel(const FreeLayout& l) : l_(l), ms_{l.step.nd} {
    const int n = ns() + l.step.nd;
    J_.setZero(n, n);
    if constexpr (N == Eigen::Dynamic) lu_ = Eigen::PartialPivLU<J>(n);
  }
  const char* name() const override { return N == Eigen::Dynamic ? "general" : "fixed-size"; }

  GMP_KERNEL_FLATTEN void equations(const FreeTerms& at, const std::array<Mat, kMaxAxes>& G1prev,
                                    double inv_h, const Vec& dv, const Vec& vv, const Vec& accv,
                                    bool jacobian, double bp, double gp, double kf, bool all_rows,
                                    double* r, double* scale) override;

  /// J's δ block, a θ row's δ part and a θ column's δ part, sized at compile time where N is.
  auto delta_block() {
    if constexpr (N == Eigen::Dynamic)
      return J_.bottomRightCorner(ms_.nd, ms_.nd);
    else
      return J_.template bottomRightCorner<N, N>();
  }
  auto theta_row(int k) {
    if constexpr (N == Eigen::Dynamic)
      return J_.block(k, ns(), 1, ms_.nd);
    else
      return J_.template block<1, N>(k, Ns);
  }
  auto theta_column(int k) {
    if constexpr (N == Eigen::Dynamic)
      return J_.block(ns(), k, ms_.nd, 1);
    else
      return J_.template block<N, 1>(Ns, k);
  }

  void solve(const double* r, double* x) override {
    lu_.compute(J_);
    if constexpr (N == Eigen::Dynamic) {
      const int n = ns() + ms_.nd;
      Eigen::Map<VE> out(x, n);
      out = -lu_.solve(Eigen::Map<const VE>(r, n));
    } else {
      Eigen::Map<VE> out(x);
      out = -lu_.solve(Eigen::Map<const VE>(r));
    }
  }

 private:
  /// The δ equations' columns of each θ_k in the iteration matrix: their θ̈_k and θ̇_k terms
  /// (Hd: each H_ij δ).
  void theta_columns(const FreeTerms& at, const std::array<Mat, kMaxAxes>& G1prev, double inv_h,
                     const Eigen::Map<const V>& d, const Eigen::Map<const V>& v, const V* Hd,
                     double bp, double gp);
  FreeLayout l_;
  int ns() const { return Ns > 0 ? Ns : l_.step.s; }
  ModeSpace<N> ms_;
  J J_;
  Eigen::PartialPivLU<J> lu_;
};

template <int N, int Ns>
void FixedFreeKernel<N, Ns>::equations(const FreeTerms& at, const std::array<Mat, kMaxAxes>& G1prev,
                                       double inv_h, const Vec& dv, const Vec& vv, const Vec& accv,
                                       bool jacobian, double bp, double gp, double kf,
                                       bool all_rows, double* r_out, double* scale_out) {
  const int s = ns(), P = s * (s + 1) / 2;
  const ModeSpace<N>& ms = ms_;
  const int nd = ms.nd, nd2 = nd * nd, nl = l_.step.n_loads;
  const RowOffsets o(s, nd);
  const double* b = at.step.row;
  const double* m0 = at.inertia;
  const double* dm0 = m0 + s * s;
  const double* m1 = dm0 + s * s * s;
  const double* m2 = m1 + s * s * nd;
  const int o_m1 = s * s + s * s * s;  // m1's place in a row of the inertia table (and its slopes)
  const double* lb = at.step.loads;
  const double *thd = at.step.thd, *thdd = at.step.thdd;
  const auto d = ms.stored(dv), v = ms.stored(vv), acc = ms.stored(accv);
  auto SQ = [&](const double* p) { return ms.square(p); };
  auto VC = [&](const double* p) { return ms.vector(p); };
  auto e = [&](int i, int j) { return VC(m1 + (i * s + j) * nd); };
  auto W = [&](int a, int i, int j) { return VC(m2 + (a * P + pair_index(i, j, s)) * nd); };
  auto H = [&](const double* base, int i, int j) { return SQ(base + o.H + (i * s + j) * nd2); };
  auto G1 = [&](int k) { return SQ(b + o.G1 + k * nd2); };

  // The δ equations.
  M Mr, C, Ke;
  V f, tol;
  assemble_equations<N, Ns>(ms, l_.step, at.step, inv_h, G1prev, Mr, C, Ke, f, tol);
  V rd = Mr * acc;
  rd.noalias() += C * v;
  rd.noalias() += Ke * d;
  rd -= f;
  if (jacobian) {
    J_.setZero();
    delta_block() = bp * Mr + gp * C + kf * Ke;
  }
  if (l_.step.modal) {  // the modal prestress's force F(δ) and tangent (linear_step.hpp)
    V F;
    typename ModeTypes<N>::M Kt;
    const V dd = d;
    modal_prestress_terms<N>(at.step.k34, nd, dd, &Kt, &F, nullptr);
    rd += F;
    if (jacobian) delta_block() += kf * Kt;
  }
  for (int j = 0; j < nd; ++j) r_out[s + j] = rd(j);

  // The θ equations (runtime/tensor_simulator_free.cpp), with each product H_ij δ and each
  // quadratic form δᵀ ∂_m H_ij δ formed once.
  std::array<V, kMaxAxes * kMaxAxes> Hd;
  double dHdd[kMaxAxes * kMaxAxes * kMaxAxes];  // δᵀ ∂_m H_ij δ at [(m s + i) s + j]
  for (int i = 0; i < s; ++i)
    for (int j = 0; j < s; ++j) Hd[i * s + j] = H(b, i, j) * d;
  for (int m = 0; m < s; ++m)
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) dHdd[(m * s + i) * s + j] = d.dot(H(at.d_step[m], i, j) * d);
  for (int k = 0; k < s; ++k) {
    if (!l_.free[k] && !all_rows) {  // imposed: its correction is 0
      r_out[k] = 0.0;
      if (jacobian) J_(k, k) = 1.0;
      continue;
    }
    double r = 0.0, sc = 0.0;
    V row = V::Zero(nd);  // ∂r_k/∂δ (times kf), with the rate and acceleration parts
    double gam[kMaxAxes * kMaxAxes];  // the coefficient of θ̇_jθ̇_m
    const V G1d = G1(k) * d;
    const auto g1k = VC(b + o.g1 + k * nd);
    for (int j = 0; j < s; ++j) {
      const V& Hkj = Hd[k * s + j];
      const double A = m0[k * s + j] + (e(k, j) + e(j, k)).dot(d) + d.dot(Hkj);
      r += A * thdd[j];
      sc += std::abs(m0[k * s + j] * thdd[j]);
      row += kf * thdd[j] * (e(k, j) + e(j, k) + Hkj + Hd[j * s + k]);
      if (jacobian) J_(k, j) += bp * A;
    }
    r += (g1k + G1d).dot(acc);
    sc += std::abs(g1k.dot(acc));
    row += bp * (g1k + G1d) + kf * (G1(k).transpose() * acc);
    // The θ̇_jθ̇_m terms, gam[j s + m] their coefficient.
    for (int j = 0; j < s; ++j)
      for (int m = 0; m < s; ++m) {
        const double G0 = dm0[(m * s + k) * s + j] - 0.5 * dm0[(k * s + j) * s + m];
        const V Cc = W(k, j, m) + VC(at.d_inertia[m] + o_m1 + (j * s + k) * nd) - W(j, k, m);
        gam[j * s + m] =
            G0 + Cc.dot(d) + dHdd[(m * s + k) * s + j] - 0.5 * dHdd[(k * s + j) * s + m];
        sc += std::abs(thd[j] * thd[m] * G0);
        row += kf * thd[j] * thd[m] * Cc;
      }
    for (int j = 0; j < s; ++j) {
      const V ev = e(j, k) + Hd[j * s + k];
      r += 2 * thd[j] * ev.dot(v);
      row += gp * (2 * thd[j]) * ev + kf * (2 * thd[j]) * (H(b, j, k).transpose() * v);
    }
    const V dKd = SQ(at.d_step[k] + o.K) * d;
    r += 0.5 * d.dot(dKd);
    row += kf * dKd;
    if (l_.step.modal) {  // + ∂V/∂θ_k at fixed δ of the modal prestress's cubic and quartic terms
      double dV = 0.0;
      V dF;
      const V dd = d;
      modal_prestress_terms<N>(at.d_k34[k], nd, dd, nullptr, &dF, &dV);
      r += dV;
      row += kf * dF;
    }
    for (int l = 0; l < nl; ++l) {
      const double a = at.step.amp[l];
      if (a == 0.0) continue;
      if (l_.step.load_K) {
        const V dKl = SQ(at.d_loads[k] + l_.o_loadK + l * nd2) * d;
        r += 0.5 * a * d.dot(dKl);
        row += kf * a * dKl;
      }
      const double tau = lb[l_.o_tau + k * nl + l];
      const auto taud = VC(lb + l_.o_taud + (k * nl + l) * nd);
      r -= a * (tau + taud.dot(d));
      sc += std::abs(a * tau);
      row -= kf * a * taud;
    }
    for (int j = 0; j < s; ++j)
      for (int m = 0; m < s; ++m) r += thd[j] * thd[m] * gam[j * s + m];
    // The coordinate's force elements and the host's force (an imposed coordinate's row, for its
    // drive torque: none).
    const double Q = l_.free[k] ? at.Q[k] : 0.0;
    r -= Q;
    sc += std::abs(Q);
    r_out[k] = r;
    scale_out[k] = sc;
    if (!jacobian) continue;
    // The θ row: ∂/∂θ̇_l of the rate terms, the force elements' stiffness and damping.
    for (int l = 0; l < s; ++l) {
      double c = 2 * (e(l, k) + Hd[l * s + k]).dot(v);
      for (int m = 0; m < s; ++m) c += thd[m] * (gam[l * s + m] + gam[m * s + l]);
      J_(k, l) += gp * c;
    }
    J_(k, k) += kf * at.kq[k] + gp * at.cq[k];
    theta_row(k) = row.transpose();
  }
  if (jacobian) theta_columns(at, G1prev, inv_h, d, v, Hd.data(), bp, gp);
}

template <int N, int Ns>
void FixedFreeKernel<N, Ns>::theta_columns(const FreeTerms& at,
                                           const std::array<Mat, kMaxAxes>& G1prev, double inv_h,
                                           const Eigen::Map<const V>& d,
                                           const Eigen::Map<const V>& v, const V* Hd, double bp,
                                           double gp) {
  const ModeSpace<N>& ms = ms_;
  const int s = ns(), nd = ms.nd, nd2 = nd * nd;
  const RowOffsets o(s, nd);
  const double* b = at.step.row;
  const double* thd = at.step.thd;
  for (int k = 0; k < s; ++k) {
    const auto G1 = ms.square(b + o.G1 + k * nd2);
    V col = bp * (ms.vector(b + o.g1 + k * nd) + G1 * d) +
            gp * ((2.0 * G1) * v + ((G1 - ms.stored(G1prev[k])) * inv_h) * d);
    for (int j = 0; j < s; ++j) {
      col -= gp * thd[j] * (Hd[k * s + j] + Hd[j * s + k]);
      col += gp * (2 * thd[j]) * ms.vector(b + o.g2 + pair_index(k, j, s) * nd);
      if (l_.step.stiffening)
        col += gp * (2 * thd[j]) * (ms.square(b + o.Kg2 + pair_index(k, j, s) * nd2) * d);
    }
    theta_column(k) = col;
  }
}

}  // namespace

std::unique_ptr<FreeKernel> make_free_kernel(const FreeLayout& layout, bool fixed_size) {
  return choose_kernel<FreeKernel, FixedFreeKernel>(layout, layout.step.nd, layout.step.s,
                                                    fixed_size);
}

}  // namespace gmp::rt
