#include "reference/fom.hpp"

#include <algorithm>
#include <cmath>

#include "common/beam_model.hpp"
#include "common/progress.hpp"
#include "reference/slider_beam_dae.hpp"

namespace gmp {

FomSummary simulate_fom(const Input& in, double t_end,
                        const std::function<void(const DaeState&, int)>& on_step,
                        std::FILE* progress) {
  const double h = in.integrator.step;
  FomSummary sum;
  sum.steps = step_count(t_end, h);
  const HermiteBeam beam(in.beam);
  const SliderBeamDae model(beam, in.motion, in.load);
  GeneralizedAlphaDae solver(model, GeneralizedAlpha::from_rho_inf(in.integrator.rho_inf), h);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(beam.n_dof());
  DaeState s = solver.initialize(0.0, zero, zero);
  on_step(s, beam.tip_w_dof());
  Progress bar("gmp-fom", sum.steps, progress);
  for (long k = 1; k <= sum.steps; ++k) {
    sum.newton += solver.step(s);
    s.t = k * h;  // no drift of t from repeated addition
    sum.max_phi = std::max(sum.max_phi, solver.last_constraint_norm());
    on_step(s, beam.tip_w_dof());
    bar.update(k);
  }
  sum.seconds = bar.seconds();
  sum.stagnated = solver.stagnated_steps();
  return sum;
}

}  // namespace gmp
