// gmp-bench: what a step costs, reduced (GMP) against full (DAE), on the default case.
//
// Usage:
//   build/bin/gmp-bench [--databases DIR] [Google Benchmark flags, e.g. --benchmark_min_time=0.2]
// DIR holds 1eig.h5, 1eig_1static.h5 and 2eig.h5 (jobs/validate.sh writes them to
// results/validation); default: results/validation.
//
// Each reduced benchmark steps the default scenario (θ(t), F(t)) through the C interface, linear
// and cubic interpolation; the full benchmark steps the index-3 DAE with generalized-α and
// Newton. At the end a table gives ns per step and the full/reduced ratio.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "common/beam_model.hpp"
#include "common/input.hpp"
#include "gmp_runtime.h"
#include "reference/dae_solver.hpp"
#include "reference/slider_beam_dae.hpp"

namespace {

std::string g_dir = "results/validation";

void reduced_step(benchmark::State& state, const std::string& set, gmp_interpolation interp) {
  const std::string path = g_dir + "/" + set + ".h5";
  char err[512];
  gmp_runtime* rt = nullptr;
  if (gmp_open(path.c_str(), interp, &rt, err, sizeof err) != GMP_OK) {
    state.SkipWithError(err);
    return;
  }
  const gmp::Input in = gmp::parse_input(gmp_input_text(rt), path);
  const gmp::HarmonicMotion& m = in.motion;
  const double h = gmp_step_size(rt);
  const long steps = static_cast<long>(std::llround(in.integrator.t_end / h));
  gmp_reset(rt, 0, m.theta(0), m.theta_dot(0), m.theta_ddot(0), 0);
  long k = 0;
  double w = 0;
  for (auto _ : state) {
    if (++k > steps) {  // start the scenario again (not timed apart: one reset per 15000 steps)
      k = 1;
      gmp_reset(rt, 0, m.theta(0), m.theta_dot(0), m.theta_ddot(0), 0);
    }
    const double t = k * h;
    gmp_set_inputs(rt, m.theta(t), m.theta_dot(t), m.theta_ddot(t), in.load(t));
    gmp_step(rt);
    gmp_get_outputs(rt, &w, 1);
    benchmark::DoNotOptimize(w);
  }
  gmp_close(&rt);
}

void full_step(benchmark::State& state) {
  const gmp::Input in = gmp::parse_input(
      "[beam]\nlength = 0.53\nelements = 30\narea = 4.53e-4\ninertia = 1.427e-8\ndensity = 7800.0\n"
      "youngs_modulus = 210e9\n[slider]\ntheta_min = 0.15\ntheta_max = 0.25\n[motion]\ntype = \"harmonic\"\n"
      "mean = 0.20\namplitude = 0.04\nfrequency = 10.0\n[load]\ntype = \"smoothed_step\"\namplitude = 1.0\n"
      "rise_time = 0.2\n[reduction]\neigenmodes = 1\nstatic_modes = [\"tip\"]\ngrid_points = 101\n"
      "[integrator]\nrho_inf = 0.95\nstep = 2e-5\nt_end = 0.3\n",
      "default case");
  const gmp::HermiteBeam beam(in.beam);
  const gmp::SliderBeamDae model(beam, in.motion, in.load);
  gmp::GeneralizedAlphaDae solver(model, gmp::GeneralizedAlpha::from_rho_inf(in.integrator.rho_inf),
                                  in.integrator.step);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(beam.n_dof());
  gmp::DaeState s = solver.initialize(0, zero, zero);
  const long steps = static_cast<long>(std::llround(in.integrator.t_end / in.integrator.step));
  long k = 0;
  for (auto _ : state) {
    if (++k > steps) {
      k = 1;
      s = solver.initialize(0, zero, zero);
    }
    solver.step(s);
    benchmark::DoNotOptimize(s.q.data());
  }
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
      std::printf("%-36s %12.1f %14.1f\n", name.c_str(), ns, full == ns_.end() ? NAN : full->second / ns);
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
    for (auto [name, interp] : {std::pair{"linear", GMP_INTERP_LINEAR}, std::pair{"cubic", GMP_INTERP_CUBIC}})
      benchmark::RegisterBenchmark((std::string("reduced/") + set + "/" + name).c_str(),
                                   [set = std::string(set), interp = interp](benchmark::State& st) {
                                     reduced_step(st, set, interp);
                                   });
  benchmark::RegisterBenchmark("full/dae_step", full_step);
  benchmark::Initialize(&n, args.data());
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
