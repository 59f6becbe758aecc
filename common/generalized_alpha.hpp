// Generalized-α coefficients (Chung & Hulbert 1993), shared by the full-order DAE solver and the
// reduced ODE integrator so that both models are integrated with exactly the same scheme.
//
// With ρ∞ the spectral radius at infinite frequency (ρ∞ = 1: no dissipation, ρ∞ = 0: asymptotic
// annihilation):  α_m = (2ρ∞ − 1)/(ρ∞ + 1),  α_f = ρ∞/(ρ∞ + 1),  γ = 1/2 + α_f − α_m,
// β = (γ + 1/2)²/4. These give second-order accuracy and unconditional stability for linear
// problems. The recurrences, in the Arnold & Brüls (2007) form with the acceleration-like
// variable a, are
//   q_{n+1} = q_n + h q̇_n + h² (1/2 − β) a_n + h² β a_{n+1}
//   q̇_{n+1} = q̇_n + h (1 − γ) a_n + h γ a_{n+1}
//   (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) q̈_{n+1} + α_f q̈_n
// and the equations of motion hold exactly at t_{n+1}.
#pragma once

#include "common/error.hpp"

namespace gmp {

struct GeneralizedAlpha {
  double alpha_m, alpha_f, beta, gamma;

  /// @pre 0 ≤ rho_inf ≤ 1.
  static GeneralizedAlpha from_rho_inf(double rho_inf) {
    GMP_VERIFY(rho_inf >= 0.0 && rho_inf <= 1.0, "rho_inf must lie in [0, 1], got " << rho_inf);
    GeneralizedAlpha c{};
    c.alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
    c.alpha_f = rho_inf / (rho_inf + 1.0);
    c.gamma = 0.5 + c.alpha_f - c.alpha_m;
    c.beta = 0.25 * (c.gamma + 0.5) * (c.gamma + 0.5);
    return c;
  }

  /// ∂q̈_{n+1}/∂q_{n+1} along the recurrences, for step h.
  double beta_prime(double h) const { return (1.0 - alpha_m) / ((1.0 - alpha_f) * beta * h * h); }
  /// ∂q̇_{n+1}/∂q_{n+1} along the recurrences, for step h.
  double gamma_prime(double h) const { return gamma / (beta * h); }
};

/// The recurrences of one step size h, written once for every model that steps with them: the
/// full-order DAE (reference/dae_solver.cpp) and the reduced ODE for imposed and free coordinates
/// (runtime/). Their constants are formed once (no division in a step). V is a scalar (a free
/// rigid coordinate) or an Eigen vector (the DOFs, the modal coordinates), fixed-size or not.
/// One step is
///   predict  → q, q̇ at t_{n+1} from the state at t_n, with q̈_{n+1} = 0;
///   correct  → q += x, q̇ += γ′ x, q̈ += β′ x for each Newton correction x;
///   advance  → a_{n+1} from q̈_{n+1}, q̈_n and a_n once the equations hold.
struct AlphaStep {
  double h = 0.0;
  double inv_h = 0.0;                  ///< 1 / h (no division in a step)
  double beta_p = 0.0, gamma_p = 0.0;  ///< ∂q̈/∂q and ∂q̇/∂q along the recurrences
  /// q = q_n + h q̇_n + pd_a a_n + pd_a1 a1, q̇ = q̇_n + pv_a a_n + pv_a1 a1 with the predicted
  /// a1 = af_acc q̈_n − af_a a_n, and a_{n+1} = an_acc q̈ + an_accn q̈_n − an_a a_n.
  double pd_a = 0.0, pd_a1 = 0.0, pv_a = 0.0, pv_a1 = 0.0, af_acc = 0.0, af_a = 0.0;
  double an_acc = 0.0, an_accn = 0.0, an_a = 0.0;

  static AlphaStep of(const GeneralizedAlpha& c, double h) {
    const double m = 1.0 - c.alpha_m;
    AlphaStep s;
    s.h = h;
    s.inv_h = 1.0 / h;
    s.beta_p = c.beta_prime(h);
    s.gamma_p = c.gamma_prime(h);
    s.pd_a = h * h * (0.5 - c.beta), s.pd_a1 = h * h * c.beta;
    s.pv_a = h * (1.0 - c.gamma), s.pv_a1 = h * c.gamma;
    s.af_acc = c.alpha_f / m, s.af_a = c.alpha_m / m;
    s.an_acc = (1.0 - c.alpha_f) / m, s.an_accn = c.alpha_f / m, s.an_a = c.alpha_m / m;
    return s;
  }

  /// q and q̇ at t_{n+1} predicted from q_n, q̇_n, q̈_n, a_n (q̈_{n+1} starts at zero).
  template <class V>
  void predict(const V& q_n, const V& v_n, const V& qdd_n, const V& a_n, V& q, V& v) const {
    const V a1 = af_acc * qdd_n - af_a * a_n;
    q = q_n + h * v_n + pd_a * a_n + pd_a1 * a1;
    v = v_n + pv_a * a_n + pv_a1 * a1;
  }
  /// One Newton correction x of q, carried to q̇ and q̈ along the recurrences.
  template <class V, class X>
  void correct(const X& x, V& q, V& v, V& qdd) const {
    q += x;
    v += gamma_p * x;
    qdd += beta_p * x;
  }
  /// a_n ← a_{n+1} once q̈_{n+1} = qdd satisfies the equations (qdd_n: q̈ at t_n).
  template <class V>
  void advance(const V& qdd, const V& qdd_n, V& a_n) const {
    a_n = an_acc * qdd + an_accn * qdd_n - an_a * a_n;
  }
};

}  // namespace gmp
