// gmp-bench: what a step costs, reduced (GMP) against full (DAE), on the default case.
//
// Usage:
//   build/bin/gmp-bench [--databases DIR] [Google Benchmark flags, e.g. --benchmark_min_time=0.2]
// DIR holds 1eig.h5, 1eig_1static.h5 and 2eig.h5 (jobs/validate.sh writes them to
// results/validation); default: results/validation.
//
// Each reduced benchmark steps the default scenario (θ(t), the tip load's F(t)) through the C
// interface, linear and cubic interpolation, the scenario evaluated inside the timed loop; the
// full benchmark steps the index-3 DAE with generalized-α and
// Newton. At the end a table gives ns per step and the full/reduced ratio. The fom/ benchmarks
// step the full-order slider-crank (case C) and two-link arm (case P) at 8, 32 and 128 elements
// per flexible link, with Newton iterations per step and nonzeros per DOF as counters.
// Only some: --benchmark_filter=fom/
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/mechanism/mechanism_input.hpp"
#include "gmp_runtime.h"
#include "reference/dae_solver.hpp"
#include "reference/fom.hpp"
#include "runtime/database.hpp"
#include "runtime/tensor_simulator.hpp"

namespace {

std::string g_dir = "results/validation";
std::string g_inputs = GMP_SOURCE_DIR "/inputs";

void reduced_step(benchmark::State& state, const std::string& set, gmp_interpolation interp) {
  const std::string path = g_dir + "/" + set + ".h5";
  char err[512];
  gmp_runtime* rt = nullptr;
  if (gmp_open(path.c_str(), interp, &rt, err, sizeof err) != GMP_OK) {
    state.SkipWithError(err);
    return;
  }
  const gmp::MechanismSpec spec = gmp::parse_mechanism(gmp_input_text(rt), path);
  if (spec.loads.empty() || !gmp_coordinate_imposed(rt)) {
    state.SkipWithError(
        (path + ": not the slider beam (an imposed coordinate and a load)").c_str());
    gmp_close(&rt);
    return;
  }
  const gmp::TimeFunction& motion = spec.coordinates.at(0).motion;
  const gmp::TimeFunction& load = spec.loads.at(0).history;
  const int tip = gmp_input_index(rt, spec.loads.at(0).name.c_str());
  const double h = gmp_step_size(rt);
  const long steps = static_cast<long>(std::llround(spec.integrator.t_end / h));
  double f[3];
  motion.evaluate(0.0, f);
  gmp_reset(rt, 0, f[0], f[1], f[2]);
  long k = 0;
  double w = 0;
  for (auto _ : state) {
    if (++k > steps) {  // start the scenario again (not timed apart: one reset per 15000 steps)
      k = 1;
      motion.evaluate(0.0, f);
      gmp_reset(rt, 0, f[0], f[1], f[2]);
    }
    const double t = k * h;
    motion.evaluate(t, f);
    gmp_set_inputs(rt, f[0], f[1], f[2]);
    gmp_set_input(rt, tip, load.value(t));
    gmp_step(rt);
    gmp_get_outputs(rt, &w, 1);
    benchmark::DoNotOptimize(w);
  }
  gmp_close(&rt);
}

/// A mechanism database through the fused call gmp_step_io, its inputs computed before
/// the timed loop (an imposed coordinate: 4096 steps of θ = Ω t at Ω = 150 rad/s, over and over; a
/// free one: no host force). Only the step is timed, not the scenario.
/// The variants: `step`, the inputs by index and gmp_step alone, Newton to the tolerance; `step_io`,
/// the fused call (every output, the drive torque's θ equation included); `one_correction`, gmp_step
/// with one fixed Newton correction (the bounded cost of hard real time); `general`, as `step` with
/// the fixed-size kernels off (what they gain).
enum class StepVariant { step, step_io, one_correction, general };
void mechanism_reduced_step(benchmark::State& state, const std::string& path, StepVariant variant) {
  char err[512];
  gmp_runtime* rt = nullptr;
  if (gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) {
    state.SkipWithError(err);
    return;
  }
  const bool with_outputs = variant == StepVariant::step_io;
  if (variant == StepVariant::one_correction) gmp_set_fixed_iterations(rt, 1);
  if (variant == StepVariant::general) gmp_use_fixed_size_kernels(rt, 0);
  const int ni = gmp_n_inputs(rt), no = gmp_n_outputs(rt);
  const bool imposed = gmp_coordinate_imposed(rt) != 0;
  const double h = gmp_step_size(rt), W = 150.0;
  constexpr int kSteps = 4096;
  std::vector<double> in(static_cast<size_t>(kSteps) * ni, 0.0), y(no);
  for (int k = 0; k < kSteps && imposed; ++k) in[k * ni] = W * (k + 1) * h, in[k * ni + 1] = W;
  int k = kSteps;
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    if (k == kSteps) {  // back to the start (one reset per 4096 steps, not timed apart)
      k = 0;
      gmp_reset(rt, 0.0, 0.0, imposed ? W : 0.0, 0.0);
    }
    const double* x = &in[static_cast<size_t>(k++) * ni];
    if (with_outputs) {
      gmp_step_io(rt, x, ni, y.data(), no);
    } else {
      for (int j = 0; j < ni; ++j) gmp_set_input(rt, j, x[j]);
      gmp_step(rt);
    }
    iterations += gmp_last_iterations(rt);
    ++steps;
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["modes"] = gmp_n_modes(rt);
  state.counters["newton/step"] = double(iterations) / std::max(steps, 1L);
  gmp_close(&rt);
}

/// The `core` variant: the same database and inputs as `step`, stepped by the engine of several
/// coordinates (the one core, TensorSimulator) directly, whatever engine gmp_open would choose:
/// what moving a database onto the one core costs or gains.
void mechanism_core_step(benchmark::State& state, const std::string& path) {
  std::unique_ptr<gmp::rt::TensorSimulator> e;
  try {
    e = std::make_unique<gmp::rt::TensorSimulator>(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
  } catch (const std::exception& x) {
    state.SkipWithError(x.what());
    return;
  }
  const int ni = static_cast<int>(e->input_names().size());
  const bool imposed = e->imposed();
  const double h = e->step_size(), W = 150.0;
  constexpr int kSteps = 4096;
  std::vector<double> in(static_cast<size_t>(kSteps) * ni, 0.0);
  for (int k = 0; k < kSteps && imposed; ++k) in[k * ni] = W * (k + 1) * h, in[k * ni + 1] = W;
  int k = kSteps;
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    if (k == kSteps) {  // back to the start, as `step`
      k = 0;
      const double theta = 0.0, rate = imposed ? W : 0.0;
      if (imposed) e->set_input(0, theta), e->set_input(1, rate), e->set_input(2, 0.0);
      e->reset_coordinates(0.0, &theta, &rate);
    }
    const double* x = &in[static_cast<size_t>(k++) * ni];
    for (int j = 0; j < ni; ++j) e->set_input(j, x[j]);
    e->step();
    iterations += e->last_iterations();
    ++steps;
    benchmark::DoNotOptimize(e->delta().data());
  }
  state.counters["modes"] = e->n_modes();
  state.counters["newton/step"] = double(iterations) / std::max(steps, 1L);
}

/// Steps a model's DAE with generalized-α and Newton, from its initial state over and over (back to
/// t = 0 after `steps` steps). Counters: Newton iterations per step, DOFs, and the nonzeros of the
/// saddle-point iteration matrix per DOF (memory: constant when memory is linear in the DOFs).
void dae_steps(benchmark::State& state, const gmp::Model& model, double rho_inf, double h,
               long steps) {
  gmp::GeneralizedAlphaDae solver(model, gmp::GeneralizedAlpha::from_rho_inf(rho_inf), h);
  Eigen::VectorXd q0, v0;
  model.initial_state(q0, v0);
  gmp::DaeState s = solver.initialize(0, q0, v0);
  long k = 0, newton = 0, taken = 0;
  for (auto _ : state) {
    if (++k > steps) {
      k = 1;
      s = solver.initialize(0, q0, v0);
    }
    newton += solver.step(s);
    ++taken;
    benchmark::DoNotOptimize(s.q.data());
  }
  gmp::Model::Sparse S, B;
  model.iteration_matrix(s.t, s.q, s.v, s.qdd, 1.0, 1.0, S);
  model.constraint_jacobian(s.t, s.q, B);
  state.counters["newton/step"] = double(newton) / std::max(taken, 1L);
  state.counters["dofs"] = model.n_dof();
  state.counters["nnz/dof"] = double(S.nonZeros() + 2 * B.nonZeros()) / model.n_dof();
}

/// The default case's full model (the slider beam, inputs/slider_beam_1eig_1static.toml).
void full_step(benchmark::State& state) {
  const gmp::MechanismSpec spec = gmp::read_mechanism(g_inputs + "/slider_beam_1eig_1static.toml");
  const gmp::Mechanism model(spec);
  dae_steps(state, model, spec.integrator.rho_inf, spec.integrator.step,
            static_cast<long>(std::llround(spec.integrator.t_end / spec.integrator.step)));
}

/// A mechanism case of inputs/ with `elements` per flexible link (each of `links`).
void mechanism_step(benchmark::State& state, const std::string& file,
                    const std::vector<std::string>& links) {
  std::vector<std::string> sets;
  for (const std::string& l : links)
    sets.push_back("bodies." + l + ".elements=" + std::to_string(state.range(0)));
  const gmp::MechanismSpec spec = gmp::read_mechanism(g_inputs + "/" + file, sets);
  const gmp::Mechanism model(spec);
  dae_steps(state, model, spec.integrator.rho_inf, spec.integrator.step,
            gmp::step_count(spec.integrator.t_end, spec.integrator.step));
}

/// Console output plus a closing table of ns per step and the full/reduced ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (!r.error_occurred && r.iterations > 0) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto full = ns_.find("full/dae_step");
    std::printf("\n%-36s %12s %14s\n", "step", "ns per step", "full / this");
    for (const auto& [name, ns] : ns_)
      std::printf("%-36s %12.1f %14.1f\n", name.c_str(), ns,
                  full == ns_.end() ? NAN : full->second / ns);
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--databases" && i + 1 < argc) {
      g_dir = argv[++i];
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  for (const char* set : {"1eig", "1eig_1static", "2eig"})
    for (auto [name, interp] :
         {std::pair{"linear", GMP_INTERP_LINEAR}, std::pair{"cubic", GMP_INTERP_CUBIC}})
      benchmark::RegisterBenchmark((std::string("reduced/") + set + "/" + name).c_str(),
                                   [set = std::string(set), interp = interp](benchmark::State& st) {
                                     reduced_step(st, set, interp);
                                   });
  // Mechanism databases in DIR (jobs/bench_mechanisms.sh writes imposed_N.h5 and free_N.h5 for
  // N eigenmodes, and modal_4.h5: case M's input, 2 eigenmodes + 2 inertial, the modal
  // prestress); the missing ones are skipped.
  for (const char* kind : {"imposed", "free", "modal"})
    for (int nd : {1, 2, 4, 8, 16}) {
      const std::string file = g_dir + "/" + kind + "_" + std::to_string(nd) + ".h5";
      if (std::FILE* f = std::fopen(file.c_str(), "r")) {
        std::fclose(f);
        for (auto [name, variant] :
             {std::pair{"step", StepVariant::step}, std::pair{"step_io", StepVariant::step_io},
              std::pair{"one_correction", StepVariant::one_correction},
              std::pair{"general", StepVariant::general}})
          benchmark::RegisterBenchmark((std::string("mechanism/") + kind + "/" + name + "/" +
                                        (nd < 10 ? "0" : "") + std::to_string(nd))
                                           .c_str(),
                                       [file, variant = variant](benchmark::State& st) {
                                         mechanism_reduced_step(st, file, variant);
                                       });
        benchmark::RegisterBenchmark(
            (std::string("mechanism/") + kind + "/core/" + (nd < 10 ? "0" : "") +
             std::to_string(nd))
                .c_str(),
            [file](benchmark::State& st) { mechanism_core_step(st, file); });
      }
    }
  benchmark::RegisterBenchmark("full/dae_step", full_step);
  benchmark::RegisterBenchmark(
      "fom/slider_crank",
      [](benchmark::State& st) { mechanism_step(st, "slider_crank.toml", {"rod"}); })
      ->Arg(8)
      ->Arg(32)
      ->Arg(128);
  benchmark::RegisterBenchmark("fom/two_link_arm",
                               [](benchmark::State& st) {
                                 mechanism_step(st, "two_link_arm.toml", {"link1", "link2"});
                               })
      ->Arg(8)
      ->Arg(32)
      ->Arg(128);
  benchmark::Initialize(&n, args.data());
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
