// gmp-sim: the reduced GMP simulation of the scenario a database was built for.
//
// Opens DB.h5 through the runtime's C interface, replays the scenario the database stores (the
// coordinates' motions or servo references, the loads' histories, h, t_end: gmp_scenario_inputs),
// steps the reduced model and writes the case's output columns, as gmp-fom does. It parses no
// input file and builds no full model, unless --paraview asks for the deformed mechanism.
//
// Usage:
//   build/bin/gmp-sim DB.h5 -o OUT.csv [--t-end T] [--interp linear|cubic] [--latency] [--set KEY=V ...]
//                     [--paraview OUT.pvd [--frames N]]
// Sample runs:
//   build/bin/gmp-sim results/validation/2eig.h5 -o rom.csv --interp cubic
//   build/bin/gmp-sim results/validation/2eig.h5 -o rom.csv --t-end 10 --latency
//   build/bin/gmp-sim crank.h5 -o rom.csv --set coordinates.phi1.motion.speed=100 --set 'loads[0].history.amplitude=2'
// --set changes the scenario and the integrator only (coordinates.NAME.motion.*, loads[K].history.*,
// integrator.*), by the runtime's rule (gmp_scenario_set): the database holds the model and the grid.
// --latency reports the distribution of the time per step (median, 99th and 99.9th percentiles,
// max) against the step h that real time allows.
//
// --paraview (a database with /modes/psi) also writes the deformed mechanism over time
// as gmp-fom does (common/mechanism/paraview_series.hpp), from q = ρ(θ) + Ψ(θ) δ: only then are the
// modes read from the file (gmp_load_dofs).
//
// Output: the same CSV as gmp-fom (header `t,` and the outputs' names, one row per step from t = 0,
// 17 significant digits), written only if the run succeeds. On stderr: the time gmp_open took (and
// reading the modes), steps, wall time, µs per step (the time in gmp_step alone). Exit codes: 0
// success, 1 the simulation failed, 2 bad command line or database.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include <hdf5.h>
#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/mechanism/paraview_series.hpp"
#include "common/output_file.hpp"
#include "gmp_runtime.h"
#include "reference/fom.hpp"  // step_count

namespace {

/// --set changes the database's scenario and integrator by the runtime's one rule
/// (gmp_scenario_set, all or nothing); its messages are given the option's name.
void set_scenario(gmp_runtime* rt, const std::vector<std::string>& sets) {
  std::vector<const char*> list;
  for (const std::string& set : sets) list.push_back(set.c_str());
  if (gmp_scenario_set(rt, list.data(), list.size()) == GMP_OK) return;
  std::string m = gmp_error_message(rt);
  const std::string call = "gmp_scenario_set: ";
  if (m.rfind(call, 0) == 0) m = "--set " + m.substr(call.size());
  throw gmp::InputError(m);
}

/// The coordinates' names, "phi1" or "phi1, phi2".
std::string coordinate_names(gmp_runtime* rt) {
  std::string names;
  for (int i = 0; i < gmp_n_coordinates(rt); ++i)
    names += (i ? ", " : "") + std::string(gmp_coordinate_name_at(rt, i));
  return names;
}

/// The ParaView series of a run (--paraview): the back-transformation q = ρ(θ) + Ψ(θ) δ, with ρ(θ)
/// from the model's kinematics and Ψ(θ) δ from the runtime (the database's /modes/psi,
/// interpolated as the step interpolates); none without a path.
/// Only this builds the full model, from the stored input (with the scenario's --set, which the
/// kinematics do not read).
struct Paraview {
  std::unique_ptr<gmp::Mechanism> model;  ///< the series reads its kinematics
  std::unique_ptr<gmp::ParaviewSeries> series;
};
Paraview open_paraview(gmp_runtime* rt, const std::string& db_path,
                       const std::string& paraview_path, long every) {
  if (paraview_path.empty()) return {};
  Paraview p;
  p.model = std::make_unique<gmp::Mechanism>(
      gmp::parse_mechanism(gmp_input_text(rt), db_path + " (attribute 'input')"));
  if (gmp_n_dofs(rt) != p.model->n_dof())
    throw gmp::InputError(db_path + ": the database has " + std::to_string(gmp_n_dofs(rt)) +
                          " DOFs, the model of its input " + std::to_string(p.model->n_dof()));
  const auto reading = std::chrono::steady_clock::now();
  if (gmp_load_dofs(rt) != GMP_OK)  // before any output is written
    throw gmp::InputError("--paraview: " + std::string(gmp_error_message(rt)));
  std::fprintf(stderr, "gmp-sim: read the modes (/modes/psi) in %.3f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - reading).count());
  p.series = std::make_unique<gmp::ParaviewSeries>(*p.model, paraview_path, every);
  return p;
}

/// The database's scenario (gmp_scenario_inputs: the coordinates' motions and servo references,
/// the loads' histories), every output of the case in the columns gmp-fom writes (t and the
/// outputs' names).
int simulate(gmp_runtime* rt, const std::string& db_path, const std::string& out_path,
             const std::vector<std::string>& sets, bool has_t_end, double t_end,
             const std::string& paraview_path, long frames, bool latency) {
  auto ok = [rt](gmp_status s) {
    if (s != GMP_OK) throw gmp::Error(gmp_error_message(rt));
  };
  double stored_t_end = 0.0;  // and a database before 2.7, which stores no scenario, is refused
  if (gmp_scenario_end_time(rt, &stored_t_end) != GMP_OK)
    throw gmp::InputError(gmp_error_message(rt));
  set_scenario(rt, sets);
  if (has_t_end && !(t_end > 0 && std::isfinite(t_end)))
    throw gmp::InputError("--t-end: must be > 0 s");
  if (!has_t_end) ok(gmp_scenario_end_time(rt, &t_end));
  const double h = gmp_step_size(rt);
  const long steps = gmp::step_count(t_end, h);
  const bool imposed = gmp_coordinate_imposed(rt) != 0;
  const int no = gmp_n_outputs(rt), S = gmp_n_coordinates(rt), ni = gmp_n_inputs(rt);
  std::fprintf(stderr,
               "gmp-sim: %s (mechanism, coordinate%s %s %s), %d modes: %s; h = %g s, %ld steps\n",
               db_path.c_str(), S > 1 ? "s" : "", coordinate_names(rt).c_str(),
               imposed ? "imposed" : "free", gmp_n_modes(rt), gmp_mode_set(rt), h, steps);
  // Every input from the scenario: an imposed coordinate's motion, a free one's servo reference
  // (its host force 0), the loads' amplitudes.
  std::vector<double> u(ni);
  auto set_inputs = [&](double t) {
    ok(gmp_scenario_inputs(rt, t, u.data(), u.size()));
    for (int k = 0; k < ni; ++k) ok(gmp_set_input(rt, k, u[k]));
  };
  gmp::OutputFile out(out_path);
  // The ParaView series (--paraview), read before any output is written.
  const Paraview paraview = open_paraview(rt, db_path, paraview_path, std::max(1L, steps / frames));
  gmp::ParaviewSeries* series = paraview.series.get();
  Eigen::VectorXd psi_delta(gmp_n_dofs(rt));
  auto frame = [&](long k, double t) {
    if (!series || !series->due(k)) return;
    Eigen::VectorXd theta(S), theta_dot(S);
    gmp_get_coordinates(rt, theta.data(), theta_dot.data(), S);
    if (gmp_get_dofs(rt, psi_delta.data(), psi_delta.size()) != GMP_OK)
      throw gmp::Error("--paraview: " + std::string(gmp_error_message(rt)));
    const Eigen::VectorXd& rho = series->rigid(theta);
    series->add(k, t, rho + psi_delta, rho);
  };
  std::vector<double> y(no);
  auto row = [&](double t) {
    gmp_get_outputs(rt, y.data(), no);
    std::fprintf(out.stream(), "%.17g", t);
    for (double v : y) std::fprintf(out.stream(), ",%.17g", v);
    std::fprintf(out.stream(), "\n");
  };
  std::fprintf(out.stream(), "t");
  for (int k = 0; k < no; ++k) std::fprintf(out.stream(), ",%s", gmp_output_name(rt, k));
  std::fprintf(out.stream(), "\n");
  set_inputs(0.0);
  {  // a free coordinate starts where the geometry puts it, with its initial rate
    std::vector<double> theta0(S), rate0(S);
    ok(gmp_scenario_start(rt, theta0.data(), rate0.data(), S));
    ok(gmp_reset_coordinates(rt, 0.0, theta0.data(), rate0.data(), S));
  }
  row(0.0);
  frame(0, 0.0);
  using Clock = std::chrono::steady_clock;
  double step_seconds = 0.0;
  long iterations = 0;
  int most = 0;
  std::vector<double> per_step;
  if (latency) per_step.reserve(steps);
  const auto start = Clock::now();
  for (long k = 1; k <= steps; ++k) {
    const double t = k * h;
    set_inputs(t);
    const auto t0 = Clock::now();
    const gmp_status s = gmp_step(rt);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    step_seconds += dt;
    if (latency) per_step.push_back(dt);
    if (s != GMP_OK) throw gmp::Error(gmp_error_message(rt));
    iterations += gmp_last_iterations(rt);
    most = std::max(most, gmp_last_iterations(rt));
    row(t);
    frame(k, t);
  }
  if (series) series->commit();
  out.commit();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::fprintf(stderr,
               "gmp-sim: wrote %s\n  steps %ld, wall time %.3f s, %.3f us per step, Newton "
               "iterations %.2f per step "
               "(at most %d)\n",
               out_path.c_str(), steps, wall, 1e6 * step_seconds / steps,
               static_cast<double>(iterations) / steps, most);
  if (series)
    std::fprintf(stderr, "  ParaView: %s (%ld frames)\n", paraview_path.c_str(), series->frames());
  if (latency && !per_step.empty()) {
    std::sort(per_step.begin(), per_step.end());
    auto q = [&](double p) {
      return 1e6 *
             per_step[std::min(per_step.size() - 1, static_cast<size_t>(p * per_step.size()))];
    };
    std::fprintf(
        stderr,
        "  latency per step [us]: median %.3f, 99th %.3f, 99.9th %.3f, max %.3f; real time allows "
        "%.1f us (h), max/h = %.3f\n",
        q(0.5), q(0.99), q(0.999), 1e6 * per_step.back(), 1e6 * h, per_step.back() / h);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // 1. Command line.
  CLI::App app{"gmp-sim: reduced (GMP) simulation of the scenario stored in a database"};
  std::string db_path, out_path, interp = "linear";
  std::vector<std::string> sets;
  double t_end = -1.0;
  app.add_option("database", db_path, "GMP database (HDF5) from gmp-build")->required();
  app.add_option("-o,--output", out_path, "output CSV (t and the outputs)")->required();
  app.add_option("--t-end", t_end, "end time [s], overrides the input's [integrator] t_end");
  app.add_option("--interp", interp, "interpolation in theta")
      ->check(CLI::IsMember({"linear", "cubic"}));
  bool latency = false;
  app.add_flag("--latency", latency, "report the distribution of the time per step");
  std::string paraview_path;
  long frames = 100;
  app.add_option("--paraview", paraview_path,
                 "also write the deformed mechanism over time for ParaView (OUT.pvd; "
                 "a database with /modes/psi)");
  app.add_option("--frames", frames, "frames of the ParaView series (evenly spaced in steps)")
      ->check(CLI::PositiveNumber);
  app.add_option(
      "--set", sets,
      "change the scenario, KEY=VALUE with KEY in coordinates.NAME.motion.*, "
      "loads[K].history.* or integrator.* (e.g. loads[0].history.amplitude=2); repeatable");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  // 2. Open the database (all checks happen here). HDF5's automatic error printing is switched
  //    off for the whole process: the runtime reports every failure in its own message, and
  //    HDF5 1.10 leaks an internal block when it fails to read a damaged object header (upstream
  //    issue HDFGroup/hdf5#3790, fixed in 1.14.4), which it would otherwise report at exit as
  //    "HDF5: infinite loop closing library" although every identifier is closed.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  char err[1024];
  gmp_runtime* rt = nullptr;
  const auto opening = std::chrono::steady_clock::now();
  if (gmp_open(db_path.c_str(), interp == "cubic" ? GMP_INTERP_CUBIC : GMP_INTERP_LINEAR, &rt, err,
               sizeof err) != GMP_OK) {
    std::fprintf(stderr, "gmp-sim: error: %s\n", err);
    return 2;
  }
  std::fprintf(stderr, "gmp-sim: opened %s in %.3f s\n", db_path.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - opening).count());
  struct Closer {
    gmp_runtime* rt;
    ~Closer() { gmp_close(&rt); }
  } closer{rt};

  try {
    // 3. The scenario of the stored input, stepped; only gmp_step is timed.
    return simulate(rt, db_path, out_path, sets, app.count("--t-end") > 0, t_end, paraview_path,
                    frames, latency);
  } catch (const gmp::InputError& e) {
    std::fprintf(stderr, "gmp-sim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gmp-sim: error: %s\n", e.what());
    return 1;
  }
}
