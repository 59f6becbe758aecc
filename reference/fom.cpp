#include "reference/fom.hpp"

#include <algorithm>
#include <cmath>

#include "common/beam_model.hpp"
#include "common/progress.hpp"
#include "common/mechanism/mechanism_input.hpp"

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

FomSummary simulate_fom(const Input& in, double t_end,
                        const std::function<void(const DaeState&, int)>& on_step,
                        std::FILE* progress) {
  const Mechanism model(slider_beam_mechanism(in));
  // The linear beam is the mechanism's only body: its lateral DOFs come first, as in HermiteBeam.
  const int tip = HermiteBeam(in.beam).tip_w_dof();
  return simulate_model(model, in.integrator.rho_inf, in.integrator.step, t_end,
                        [&](const DaeState& s) { on_step(s, tip); }, progress);
}

}  // namespace gmp
