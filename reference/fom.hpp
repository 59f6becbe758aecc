// The full-order simulation of a model's scenario, shared by gmp-fom, the tests and benchmarks.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>

#include "reference/dae_solver.hpp"

namespace gmp {

struct FomSummary {
  long steps = 0;        ///< time steps taken
  long newton = 0;       ///< Newton iterations (linear solves) in all
  double max_phi = 0.0;  ///< max over the steps of ‖Φ‖∞ at convergence
  long stagnated = 0;    ///< steps accepted at the residual's round-off floor, above the tolerance
  double seconds = 0.0;  ///< wall time
};

/// Number of fixed steps h that reach t_end (rounded up to whole steps).
inline long step_count(double t_end, double h) {
  return static_cast<long>(std::ceil(t_end / h - 1e-9));
}

/// Integrates any model from its initial state at t = 0 up to t_end (rounded up to whole steps h)
/// with generalized-α (ρ∞). Calls `on_step(state)` at t = 0 and after every step. Progress goes to
/// `progress` (nullptr: silent). @throws gmp::Error if Newton fails.
FomSummary simulate_model(const Model& model, double rho_inf, double h, double t_end,
                          const std::function<void(const DaeState&)>& on_step,
                          std::FILE* progress = nullptr, const NewtonOptions& newton = {});

}  // namespace gmp
