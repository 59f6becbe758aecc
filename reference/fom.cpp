#include "reference/fom.hpp"

#include <algorithm>
#include <cmath>

#include "common/progress.hpp"

namespace gmp {

FomSummary simulate_model(const Model& model, double rho_inf, double h, double t_end,
                          const std::function<void(const DaeState&)>& on_step, std::FILE* progress,
                          const NewtonOptions& newton) {
  FomSummary sum;
  sum.steps = step_count(t_end, h);
  GeneralizedAlphaDae solver(model, GeneralizedAlpha::from_rho_inf(rho_inf), h, newton);
  Eigen::VectorXd q0, v0;
  model.initial_state(q0, v0);
  DaeState s = solver.initialize(0.0, q0, v0);
  on_step(s);
  Progress bar("gmp-fom", sum.steps, progress);
  for (long k = 1; k <= sum.steps; ++k) {
    sum.newton += solver.step(s);
    s.t = k * h;  // no drift of t from repeated addition
    sum.max_phi = std::max(sum.max_phi, solver.last_constraint_norm());
    on_step(s);
    bar.update(k);
  }
  sum.seconds = bar.seconds();
  sum.stagnated = solver.stagnated_steps();
  return sum;
}

}  // namespace gmp
