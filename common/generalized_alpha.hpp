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

}  // namespace gmp
