// gmp-sim: the reduced GMP simulation of the scenario a database was built for.
//
// Opens DB.h5 through the runtime's C interface, rebuilds the scenario (the coordinate's motion or
// a free coordinate's own force elements, the loads' histories, h, t_end) from the input file
// stored in the database, steps the reduced model and writes the case's output columns, as gmp-fom
// does.
//
// Usage:
//   build/bin/gmp-sim DB.h5 -o OUT.csv [--t-end T] [--interp linear|cubic] [--latency] [--set KEY=V ...]
//                     [--paraview OUT.pvd [--frames N]]
// Sample runs:
//   build/bin/gmp-sim results/validation/2eig.h5 -o rom.csv --interp cubic
//   build/bin/gmp-sim results/validation/2eig.h5 -o rom.csv --t-end 10 --latency
//   build/bin/gmp-sim crank.h5 -o rom.csv --set coordinates.phi1.motion.speed=100 --set 'loads[0].history.amplitude=2'
// --set changes the scenario only (coordinates.NAME.motion.*, loads[K].history.*, integrator.*):
// the database holds the model and the grid.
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

/// --set changes the scenario only: the database holds the model and the grid.
void check_scenario_sets(const std::vector<std::string>& sets) {
  for (const std::string& set : sets)
    if ((set.rfind("coordinates.", 0) != 0 || set.find(".motion.") == std::string::npos) &&
        (set.rfind("loads[", 0) != 0 || set.find("].history.") == std::string::npos) &&
        set.rfind("integrator.", 0) != 0)
      throw gmp::InputError(
          "--set " + set +
          ": only coordinates.NAME.motion.*, loads[K].history.* and integrator.* "
          "can change after the build (the database holds the model and the grid)");
}

/// Every coordinate's inputs: an imposed one's NAME, NAME_dot, NAME_ddot (its motion); a free
/// one's -1, NAME_ref, NAME_ref_dot (a servo's reference; -1 without a servo).
std::vector<std::array<int, 3>> coordinate_inputs_of(gmp_runtime* rt, const gmp::Mechanism& model,
                                                     const std::string& db_path) {
  std::vector<std::array<int, 3>> coordinate_inputs;
  for (int i = 0; i < gmp_n_coordinates(rt); ++i) {
    const std::string& name = model.coordinate(i).name;
    std::array<int, 3> k{gmp_input_index(rt, name.c_str()),
                         gmp_input_index(rt, (name + "_dot").c_str()),
                         gmp_input_index(rt, (name + "_ddot").c_str())};
    if (k[0] < 0) {  // free
      k = {-1, gmp_input_index(rt, (name + "_ref").c_str()),
           gmp_input_index(rt, (name + "_ref_dot").c_str())};
      if (gmp_input_index(rt, (name + "_force").c_str()) < 0)
        throw gmp::InputError(db_path + ": coordinate " + name +
                              " of the stored input has no inputs in the database");
    } else if (k[1] < 0 || k[2] < 0) {
      throw gmp::InputError(db_path + ": coordinate " + name +
                            " of the stored input has no inputs in the database");
    }
    coordinate_inputs.push_back(k);
  }
  return coordinate_inputs;
}

/// The ParaView series of a run (--paraview): the back-transformation q = ρ(θ) + Ψ(θ) δ, with ρ(θ)
/// from the model's kinematics and Ψ(θ) δ from the runtime (the database's /modes/psi,
/// interpolated as the step interpolates); none without a path.
std::unique_ptr<gmp::ParaviewSeries> open_paraview(gmp_runtime* rt, const gmp::Mechanism& model,
                                                   const std::string& db_path,
                                                   const std::string& paraview_path, long every) {
  if (paraview_path.empty()) return nullptr;
  if (gmp_n_dofs(rt) != model.n_dof())
    throw gmp::InputError(db_path + ": the database has " + std::to_string(gmp_n_dofs(rt)) +
                          " DOFs, the model of its input " + std::to_string(model.n_dof()));
  const auto reading = std::chrono::steady_clock::now();
  if (gmp_load_dofs(rt) != GMP_OK)  // before any output is written
    throw gmp::InputError("--paraview: " + std::string(gmp_error_message(rt)));
  std::fprintf(stderr, "gmp-sim: read the modes (/modes/psi) in %.3f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - reading).count());
  return std::make_unique<gmp::ParaviewSeries>(model, paraview_path, every);
}

/// The scenario of the stored mechanism input (the imposed coordinate's motion, the loads'
/// histories), every output of the case in the columns gmp-fom writes (t and the outputs' names).
int simulate(gmp_runtime* rt, const std::string& db_path, const std::string& out_path,
             const std::vector<std::string>& sets, bool has_t_end, double t_end,
             const std::string& paraview_path, long frames, bool latency) {
  check_scenario_sets(sets);
  const gmp::MechanismSpec spec =
      gmp::parse_mechanism(gmp_input_text(rt), db_path + " (attribute 'input')", sets);
  if (has_t_end && !(t_end > 0 && std::isfinite(t_end)))
    throw gmp::InputError("--t-end: must be > 0 s");
  if (!has_t_end) t_end = spec.integrator.t_end;
  // The simulator's step and ρ∞ (the database's unless --set integrator.* changes them).
  if (gmp_set_integrator(rt, spec.integrator.step, spec.integrator.rho_inf) != GMP_OK)
    throw gmp::Error(gmp_error_message(rt));
  const double h = gmp_step_size(rt);
  const long steps = gmp::step_count(t_end, h);
  // The model as the full one sees it: the initial state, and the motion (imposed: θ(t); a free
  // coordinate's servo: its reference) starting where the geometry puts θ.
  const gmp::Mechanism model(spec);
  const gmp::CoordinateSpec& coord = model.coordinate(0);
  const bool imposed = gmp_coordinate_imposed(rt) != 0;
  const int no = gmp_n_outputs(rt), S = gmp_n_coordinates(rt);
  std::string names = coord.name;
  for (int i = 1; i < S; ++i) names += ", " + model.coordinate(i).name;
  const gmp::ReductionSpec& red =
      spec.reduction;  // as built (the input's text, with the build's --set)
  const char* prestress = !red.stress_stiffening ? ""
                          : red.prestress == gmp::ReductionSpec::Prestress::modal
                              ? ", the modal prestress"
                          : red.prestress == gmp::ReductionSpec::Prestress::stress
                              ? ", the stress part of the prestress"
                              : ", the tangent prestress";
  std::fprintf(stderr,
               "gmp-sim: %s (mechanism, coordinate%s %s %s), %d modes%s, h = %g s, %ld steps\n",
               db_path.c_str(), S > 1 ? "s" : "", names.c_str(), imposed ? "imposed" : "free",
               gmp_n_modes(rt), prestress, h, steps);
  // Every coordinate: an imposed one's inputs NAME, NAME_dot, NAME_ddot from its motion; a free
  // one's servo reference NAME_ref, NAME_ref_dot from it (no host force: 0), if it has a servo.
  const std::vector<std::array<int, 3>> coordinate_inputs =
      coordinate_inputs_of(rt, model, db_path);
  auto set_coordinates = [&](double t) {
    for (int i = 0; i < static_cast<int>(coordinate_inputs.size()); ++i) {
      double g[3];
      model.coordinate(i).motion.evaluate(t, g);
      const std::array<int, 3>& k = coordinate_inputs[i];
      for (int j = 0; j < 3; ++j) {
        // A free coordinate's reference: θ_ref, θ̇_ref at slots 1 and 2 (none without a servo).
        const double value = k[0] < 0 ? (j == 0 ? 0.0 : g[j - 1]) : g[j];
        if (k[j] >= 0 && gmp_set_input(rt, k[j], value) != GMP_OK)
          throw gmp::Error(gmp_error_message(rt));
      }
    }
  };
  // The loads' amplitudes: their histories in the stored input.
  std::vector<std::pair<int, const gmp::TimeFunction*>> loads;
  for (const gmp::LoadSpec& l : spec.loads)
    if (const int k = gmp_input_index(rt, l.name.c_str()); k >= 0)
      loads.emplace_back(k, &l.history);
  auto set_loads = [&](double t) {
    for (const auto& [k, history] : loads)
      if (gmp_set_input(rt, k, history->value(t)) != GMP_OK)
        throw gmp::Error(gmp_error_message(rt));
  };
  gmp::OutputFile out(out_path);
  // The ParaView series (--paraview), read before any output is written.
  const std::unique_ptr<gmp::ParaviewSeries> series =
      open_paraview(rt, model, db_path, paraview_path, std::max(1L, steps / frames));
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
  set_loads(0.0);
  set_coordinates(0.0);
  {  // a free coordinate starts where the geometry puts it, with its initial rate
    Eigen::VectorXd q0, v0, theta0(S), rate0(S);
    model.initial_state(q0, v0);
    for (int i = 0; i < S; ++i) {
      const int dof = model.rigid_coordinates().at(i).dof;
      theta0(i) = q0(dof), rate0(i) = v0(dof);
    }
    if (gmp_reset_coordinates(rt, 0.0, theta0.data(), rate0.data(), S) != GMP_OK)
      throw gmp::Error(gmp_error_message(rt));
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
    set_coordinates(t);
    set_loads(t);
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
