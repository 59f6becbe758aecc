// gmp-fom: the full-order reference simulation of a flexible mechanism.
//
// Solves the original index-3 DAE of the input's model with generalized-α (ρ∞ and h from
// [integrator]) and Newton iterations with the analytic tangent, to |dynamic residual| <
// 1e-8 N + 1e-13 F and |Φ| < 1e-10 at every step (reference/dae_solver.hpp). Every reduced result
// is judged against this. The input is a mechanism (common/mechanism/mechanism_input.hpp; the slider
// beam of the paper is one: inputs/slider_beam_*.toml).
//
// Usage:
//   build/bin/gmp-fom INPUT.toml -o OUT.csv [--t-end T] [--set KEY=VALUE ...] [--paraview OUT.pvd [--frames N]]
// Sample runs:
//   build/bin/gmp-fom inputs/slider_crank.toml -o results/slider_crank_fom.csv
//   build/bin/gmp-fom inputs/slider_crank.toml -o r.csv --set bodies.rod.elements=16 --set integrator.step=1e-5
//
// Output: CSV with the header `t,` and the model's outputs in the input's order (for the slider
// beam `t,tip_w`), one row per step from t = 0, 17 significant digits. The file appears only when
// the run has succeeded. --paraview also writes the deformed mechanism over time for ParaView
// (common/mechanism/paraview_series.hpp: OUT.pvd and the frames in OUT/, N of them, 100 by
// default, evenly spaced in steps), also only when the run succeeds. Summary on stderr: DOFs, steps, Newton iterations, wall time, max |Φ|.
// Exit codes: 0 success, 1 the solver failed, 2 bad input or command line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/mechanism/paraview_series.hpp"
#include "common/output_file.hpp"
#include "reference/fom.hpp"

namespace {

/// A model read from an input file, with what the run needs of the file.
struct LoadedModel {
  std::unique_ptr<gmp::Mechanism> model;
  double rho_inf = 0.0, step = 0.0, t_end = 0.0;
  std::string description;
};

LoadedModel load(const std::string& path, const std::vector<std::string>& sets) {
  LoadedModel m;
  char line[512];
  const gmp::MechanismSpec spec = gmp::read_mechanism(path, sets);
  m.model = std::make_unique<gmp::Mechanism>(spec);
  m.rho_inf = spec.integrator.rho_inf, m.step = spec.integrator.step,
  m.t_end = spec.integrator.t_end;
  std::snprintf(
      line, sizeof line,
      "  mechanism: %zu bodies, %zu joints, %zu rigid coordinates, %d DOFs, %d constraints\n",
      spec.bodies.size(), spec.joints.size(), spec.coordinates.size(), m.model->n_dof(),
      m.model->n_constraints());
  m.description = line;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  // 1. Parse the command line.
  CLI::App app{"gmp-fom: full-order generalized-alpha reference solution of a mechanism's DAE"};
  std::string input_path, output_path;
  double t_end = -1.0;
  std::vector<std::string> sets;
  app.add_option("input", input_path, "input file (TOML)")->required();
  app.add_option("-o,--output", output_path, "output CSV (t and the model's outputs)")->required();
  app.add_option("--t-end", t_end, "end time [s], overrides [integrator] t_end");
  app.add_option(
      "--set", sets,
      "change a value of the input, KEY=VALUE (e.g. bodies.rod.elements=16); repeatable");
  std::string paraview_path;
  long frames = 100;
  app.add_option("--paraview", paraview_path,
                 "also write the deformed mechanism over time for ParaView (OUT.pvd)");
  app.add_option("--frames", frames, "frames of the ParaView series (evenly spaced in steps)")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    // 2. Read and check the input, build the model; open the output (bad input exits with 2,
    // nothing written).
    const LoadedModel m = load(input_path, sets);
    if (app.count("--t-end") && !(t_end > 0 && std::isfinite(t_end)))
      throw gmp::InputError("--t-end: must be > 0 s, got " + std::to_string(t_end));
    if (t_end <= 0) t_end = m.t_end;
    const long steps = gmp::step_count(t_end, m.step);
    std::fprintf(
        stderr,
        "gmp-fom: input %s\n%s  integrator: rho_inf = %g, h = %g s, t_end = %g s (%ld steps)\n",
        input_path.c_str(), m.description.c_str(), m.rho_inf, m.step, t_end, steps);
    gmp::OutputFile out(output_path);
    std::unique_ptr<gmp::ParaviewSeries> series;
    if (!paraview_path.empty())
      series = std::make_unique<gmp::ParaviewSeries>(*m.model, paraview_path,
                                                     std::max(1L, steps / frames));

    // 3. Integrate, writing one row per step (and the series' frames).
    const std::vector<std::string> names = m.model->output_names();
    std::fprintf(out.stream(), "t");
    for (const std::string& n : names) std::fprintf(out.stream(), ",%s", n.c_str());
    std::fprintf(out.stream(), "\n");
    std::vector<double> y(names.size());
    long step = 0;
    const gmp::FomSummary sum = gmp::simulate_model(
        *m.model, m.rho_inf, m.step, t_end,
        [&](const gmp::DaeState& s) {
          if (series && series->due(step))
            series->add(step, s.t, s.q, series->rigid(series->coordinates(s.q)));
          ++step;
          m.model->outputs(s.t, s.q, s.v, s.lambda, y.data());
          std::fprintf(out.stream(), "%.17g", s.t);
          for (double v : y) std::fprintf(out.stream(), ",%.17g", v);
          std::fprintf(out.stream(), "\n");
        },
        stderr);
    if (series) series->commit();
    out.commit();

    // 4. Summary.
    std::fprintf(
        stderr,
        "gmp-fom: wrote %s\n  steps %ld, Newton iterations %ld (%.2f per step), wall time %.3f s, "
        "max |Phi| %.3e, steps stopped at round-off %ld\n",
        output_path.c_str(), sum.steps, sum.newton, double(sum.newton) / std::max(sum.steps, 1L),
        sum.seconds, sum.max_phi, sum.stagnated);
    if (series)
      std::fprintf(stderr, "  ParaView: %s (%ld frames)\n", paraview_path.c_str(),
                   series->frames());
    return 0;
  } catch (const gmp::InputError& e) {
    std::cerr << "gmp-fom: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gmp-fom: error: " << e.what() << "\n";
    return 1;
  }
}
