// gmp-fom: the full-order reference simulation of the slider beam.
//
// Solves the original index-3 DAE (paper Eqs. 1–2) of the input's scenario, the beam pushed
// through the slider with θ(t) imposed and the tip load F(t), with generalized-α (ρ∞ and h from
// [integrator]) and Newton iterations to |dynamic residual| < 1e-8 N and |Φ| < 1e-10 at every
// step (paper Eqs. 25–26). Every reduced result is judged against this.
//
// Usage:
//   build/bin/gmp-fom INPUT.toml -o OUT.csv [--t-end T]
// Sample run:
//   build/bin/gmp-fom inputs/slider_beam_1eig_1static.toml -o results/fom.csv
//
// Output: CSV with the header `t,tip_w` and one row per step from t = 0 (17 significant digits).
// The file appears only when the run has succeeded. Summary on stderr: steps, Newton iterations,
// wall time, max |Φ|. Exit codes: 0 success, 1 the solver failed, 2 bad input or command line.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "common/input.hpp"
#include "common/output_file.hpp"
#include "reference/fom.hpp"

int main(int argc, char** argv) {
  // 1. Parse the command line.
  CLI::App app{"gmp-fom: full-order generalized-alpha reference solution of the slider beam DAE"};
  std::string input_path, output_path;
  double t_end = -1.0;
  app.add_option("input", input_path, "input file (TOML)")->required();
  app.add_option("-o,--output", output_path, "output CSV (t,tip_w)")->required();
  app.add_option("--t-end", t_end, "end time [s], overrides [integrator] t_end");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    // 2. Read and check the input; open the output (bad input exits with 2, nothing written).
    const gmp::Input in = gmp::read_input(input_path);
    if (app.count("--t-end") && !(t_end > 0 && std::isfinite(t_end)))
      throw gmp::InputError("--t-end: must be > 0 s, got " + std::to_string(t_end));
    if (t_end <= 0) t_end = in.integrator.t_end;
    const double h = in.integrator.step;
    const long steps = gmp::step_count(t_end, h);
    std::fprintf(stderr,
                 "gmp-fom: input %s\n  beam: L = %g m, %d elements, %d DOFs\n"
                 "  motion: theta(t) = %g + %g sin(2 pi %g t) m; load: %g N, rise %g s\n"
                 "  integrator: rho_inf = %g, h = %g s, t_end = %g s (%ld steps)\n",
                 input_path.c_str(), in.beam.length, in.beam.elements, 2 * (in.beam.elements + 1),
                 in.motion.mean, in.motion.amplitude, in.motion.frequency, in.load.amplitude,
                 in.load.rise_time, in.integrator.rho_inf, h, t_end, steps);
    gmp::OutputFile out(output_path);

    // 3. Integrate from rest, writing one row per step.
    std::fprintf(out.stream(), "t,tip_w\n");
    const gmp::FomSummary sum = gmp::simulate_fom(
        in, t_end,
        [&](const gmp::DaeState& s, int tip) {
          std::fprintf(out.stream(), "%.17g,%.17g\n", s.t, s.q(tip));
        },
        stderr);
    out.commit();

    // 4. Summary.
    std::fprintf(stderr,
                 "gmp-fom: wrote %s\n  steps %ld, Newton iterations %ld, wall time %.3f s, "
                 "max |Phi| %.3e, steps stopped at round-off %ld\n",
                 output_path.c_str(), sum.steps, sum.newton, sum.seconds, sum.max_phi, sum.stagnated);
    return 0;
  } catch (const gmp::InputError& e) {
    std::cerr << "gmp-fom: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gmp-fom: error: " << e.what() << "\n";
    return 1;
  }
}
