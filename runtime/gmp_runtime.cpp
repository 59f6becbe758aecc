// The C interface of the runtime: every entry point catches everything, so nothing throws across
// the boundary, and reports failures as a status plus a message.
#include "gmp_runtime.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>

#include "common/database_schema.hpp"
#include "common/tensor_grid.hpp"
#include "runtime/simulator.hpp"
#include "runtime/tensor_simulator.hpp"

static_assert(GMP_MAX_MODES == gmp::db::kMaxModes,
              "gmp_runtime.h and the database schema disagree on the mode limit");
static_assert(GMP_MAX_COORDINATES == gmp::kMaxAxes,
              "gmp_status.h and the tensor grid disagree on the coordinate limit");

struct gmp_runtime {
  static constexpr unsigned long kAlive = 0x676d7052554e4e47UL;  // "GMPRUNNG"
  unsigned long magic =
      kAlive;  ///< cleared by gmp_close: a stale pointer is caught on a best-effort basis
  std::unique_ptr<gmp::rt::Engine>
      sim;  ///< Simulator (one coordinate) or TensorSimulator (several)
  /// The database's scenario as gmp_scenario_set leaves it, and where each input comes from in it.
  gmp::Scenario scenario;
  std::vector<gmp::Scenario::Source> scenario_inputs;
};

namespace {

/// A handle that gmp_open made and gmp_close has not freed (NULL and stale handles are not).
bool alive(const gmp_runtime* rt) { return rt && rt->magic == gmp_runtime::kAlive; }

void write_error(char* error, size_t size, const char* text) {
  if (error && size > 0) std::snprintf(error, size, "%s", text);
}

gmp_status null_handle() { return GMP_ERR_ARGUMENT; }

/// GMP_ERR_STATE for a getter of the state called before gmp_reset.
gmp_status no_state(gmp::rt::Engine& s, const char* call) {
  char m[128];
  std::snprintf(m, sizeof m, "%s: no state yet; call gmp_reset first", call);
  s.set_message(m);
  return GMP_ERR_STATE;
}

/// The one-coordinate calls (gmp_reset, gmp_set_inputs, gmp_get_coordinate) are thin wrappers
/// over the calls for any number of coordinates, and this is their one rule: they take a database
/// of one rigid coordinate and refuse any other with GMP_ERR_STATE and what to call instead.
gmp_status one_coordinate(gmp::rt::Engine& s, const char* call, const char* instead) {
  const int n = s.database().n_coordinates;
  if (n == 1) return GMP_OK;
  char m[256];
  std::snprintf(m, sizeof m, "%s: the database has %d rigid coordinates: %s", call, n, instead);
  s.set_message(m);
  return GMP_ERR_STATE;
}

/// GMP_ERR_ARGUMENT with "CALL: NAME = VALUE is not a finite number" for the first value that is
/// not finite, GMP_OK if all are.
gmp_status all_finite(gmp::rt::Engine& s, const char* call, const char* const* names,
                      const double* values, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(values[k])) {
      char m[256];
      std::snprintf(m, sizeof m, "%s: %s = %g is not a finite number", call, names[k], values[k]);
      s.set_message(m);
      return GMP_ERR_ARGUMENT;
    }
  return GMP_OK;
}

/// A wrapper's failure in the name of the call the host made: the message of the inner call
/// `inner` ("gmp_set_input: ...") is given the wrapper's name `outer`.
gmp_status as_call(gmp::rt::Engine& s, gmp_status status, const char* inner, const char* outer) {
  const size_t n = std::strlen(inner);
  const char* m = s.message();
  if (status != GMP_OK && std::strncmp(m, inner, n) == 0 && m[n] == ':') {
    char renamed[512];
    std::snprintf(renamed, sizeof renamed, "%s%s", outer, m + n);
    s.set_message(renamed);
  }
  return status;
}

/// An imposed coordinate's three inputs θ, θ̇, θ̈ (its first three: input_names order).
gmp_status set_coordinate_inputs(gmp::rt::Engine& s, const char* call, const double* in) {
  for (int k = 0; k < 3; ++k) {
    const gmp_status status = as_call(s, s.set_input(k, in[k]), "gmp_set_input", call);
    if (status != GMP_OK) return status;
  }
  return GMP_OK;
}

/// GMP_ERR_STATE if the database stores no scenario (before 2.7).
gmp_status has_scenario(gmp::rt::Engine& s, const char* call) {
  if (s.database().has_scenario) return GMP_OK;
  char m[256];
  std::snprintf(
      m, sizeof m,
      "%s: the database (version 2.%d) stores no scenario; rebuild it with this gmp-build, "
      "or set the inputs yourself",
      call, s.database().version_minor);
  s.set_message(m);
  return GMP_ERR_STATE;
}

}  // namespace

extern "C" {

gmp_status gmp_open(const char* path, gmp_interpolation interpolation, gmp_runtime** out,
                    char* error, size_t error_size) {
  write_error(error, error_size, "");
  if (!out) {
    write_error(error, error_size, "gmp_open: out is NULL");
    return GMP_ERR_ARGUMENT;
  }
  *out = nullptr;
  if (!path) {
    write_error(error, error_size, "gmp_open: path is NULL");
    return GMP_ERR_ARGUMENT;
  }
  if (interpolation != GMP_INTERP_LINEAR && interpolation != GMP_INTERP_CUBIC) {
    write_error(error, error_size,
                "gmp_open: unknown interpolation (use GMP_INTERP_LINEAR or GMP_INTERP_CUBIC)");
    return GMP_ERR_ARGUMENT;
  }
  try {
    auto rt = std::make_unique<gmp_runtime>();
    gmp::rt::Database db = gmp::rt::load_database(path);
    if (db.n_coordinates > 1)
      rt->sim = std::make_unique<gmp::rt::TensorSimulator>(std::move(db), interpolation);
    else
      rt->sim = std::make_unique<gmp::rt::Simulator>(std::move(db), interpolation);
    rt->scenario = rt->sim->database().scenario;
    rt->scenario_inputs = gmp::rt::scenario_sources(rt->sim->database());
    if (rt->scenario_inputs.size() != rt->sim->input_names().size())
      throw gmp::rt::Failure(GMP_ERR_FORMAT,
                             std::string(path) + ": the scenario's inputs are not the runtime's");
    *out = rt.release();
    return GMP_OK;
  } catch (const gmp::rt::Failure& e) {
    write_error(error, error_size, e.what());
    return e.status();
  } catch (const std::bad_alloc&) {
    write_error(error, error_size, "gmp_open: out of memory");
    return GMP_ERR_FILE;
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
    return GMP_ERR_FORMAT;
  } catch (...) {
    write_error(error, error_size, "gmp_open: unknown failure");
    return GMP_ERR_FORMAT;
  }
}

void gmp_close(gmp_runtime** rt) {
  if (!rt || !alive(*rt)) return;
  (*rt)->magic = 0;
  delete *rt;
  *rt = nullptr;
}

const char* gmp_error_message(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->message() : "gmp: NULL or closed handle";
}

int gmp_n_modes(const gmp_runtime* rt) { return alive(rt) ? rt->sim->n_modes() : 0; }
int gmp_n_dofs(const gmp_runtime* rt) { return alive(rt) ? rt->sim->database().n_dof : 0; }
int gmp_n_outputs(const gmp_runtime* rt) { return alive(rt) ? rt->sim->database().n_out : 0; }
const char* gmp_output_name(const gmp_runtime* rt, int k) {
  if (!alive(rt) || k < 0 || k >= rt->sim->database().n_out) return "";
  const auto& names = rt->sim->database().output_names;
  return k < static_cast<int>(names.size()) ? names[k].c_str() : "tip_w";
}
const char* gmp_output_units(const gmp_runtime* rt, int k) {
  if (!alive(rt) || k < 0 || k >= rt->sim->database().n_out) return "";
  const auto& units = rt->sim->database().output_units;
  return k < static_cast<int>(units.size()) ? units[k].c_str() : "m";
}
const char* gmp_coordinate_name(const gmp_runtime* rt) {
  if (!alive(rt)) return "";
  const auto& d = rt->sim->database();
  return d.coordinate.c_str();
}
const char* gmp_coordinate_units(const gmp_runtime* rt) {
  if (!alive(rt)) return "";
  const auto& d = rt->sim->database();
  return d.coordinate_units.c_str();
}
const char* gmp_coordinate_units_at(const gmp_runtime* rt, int i) {
  if (!alive(rt) || i < 0 || i >= static_cast<int>(rt->sim->database().axes.size())) return "";
  return rt->sim->database().axes[i].units.c_str();
}
int gmp_database_version(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->database().version : 0;
}
double gmp_step_size(const gmp_runtime* rt) { return alive(rt) ? rt->sim->step_size() : NAN; }
double gmp_rho_inf(const gmp_runtime* rt) { return alive(rt) ? rt->sim->rho_inf() : NAN; }
double gmp_time(const gmp_runtime* rt) {
  return alive(rt) && rt->sim->started() ? rt->sim->time() : NAN;
}
const char* gmp_mode_set(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->database().mode_set.c_str() : "";
}
const char* gmp_input_text(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->database().input_text.c_str() : "";
}

gmp_status gmp_theta_range(const gmp_runtime* rt, double* theta_min, double* theta_max) {
  if (!alive(rt) || !theta_min || !theta_max) return null_handle();
  rt->sim->coordinate_range(0, theta_min, theta_max);
  return GMP_OK;
}

int gmp_n_coordinates(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->database().n_coordinates : 0;
}

const char* gmp_coordinate_name_at(const gmp_runtime* rt, int i) {
  if (!alive(rt) || i < 0 || i >= gmp_n_coordinates(rt)) return "";
  const auto& d = rt->sim->database();
  return d.n_coordinates == 1 ? d.coordinate.c_str() : d.axes[i].name.c_str();
}

gmp_status gmp_coordinate_range_at(const gmp_runtime* rt, int i, double* lo, double* hi) {
  if (!alive(rt) || !lo || !hi || i < 0 || i >= gmp_n_coordinates(rt)) return null_handle();
  rt->sim->coordinate_range(i, lo, hi);
  return GMP_OK;
}

gmp_status gmp_reset_inputs(gmp_runtime* rt, double t0) {
  if (!alive(rt)) return null_handle();
  return rt->sim->reset_from_inputs(t0);
}

gmp_status gmp_reset_coordinates(gmp_runtime* rt, double t0, const double* theta,
                                 const double* theta_dot, size_t n) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!theta || !theta_dot || n < static_cast<size_t>(s.database().n_coordinates)) {
    s.set_message("gmp_reset_coordinates: NULL or too small arrays (gmp_n_coordinates)");
    return GMP_ERR_ARGUMENT;
  }
  return s.reset_coordinates(t0, theta, theta_dot);
}

gmp_status gmp_get_coordinates(const gmp_runtime* rt, double* theta, double* theta_dot, size_t n) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!s.started()) return no_state(s, "gmp_get_coordinates");
  if (!theta || !theta_dot || n < static_cast<size_t>(s.database().n_coordinates)) {
    s.set_message("gmp_get_coordinates: NULL or too small arrays (gmp_n_coordinates)");
    return GMP_ERR_ARGUMENT;
  }
  s.coordinates(theta, theta_dot);
  return GMP_OK;
}

int gmp_last_iterations(const gmp_runtime* rt) {
  return alive(rt) ? rt->sim->last_iterations() : 0;
}

int gmp_coordinate_imposed(const gmp_runtime* rt) {
  return alive(rt) && rt->sim->imposed() ? 1 : 0;
}

int gmp_n_inputs(const gmp_runtime* rt) {
  return alive(rt) ? static_cast<int>(rt->sim->input_names().size()) : 0;
}

const char* gmp_input_name(const gmp_runtime* rt, int k) {
  if (!alive(rt) || k < 0 || k >= gmp_n_inputs(rt)) return "";
  return rt->sim->input_names()[k].c_str();
}

int gmp_input_index(const gmp_runtime* rt, const char* name) {
  if (!alive(rt) || !name) return -1;
  const auto& names = rt->sim->input_names();
  for (size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

gmp_status gmp_set_input(gmp_runtime* rt, int k, double value) {
  if (!alive(rt)) return null_handle();
  return rt->sim->set_input(k, value);
}

gmp_status gmp_reset(gmp_runtime* rt, double t0, double theta, double theta_dot,
                     double theta_ddot) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  static const char* const names[] = {"t0", "theta", "theta_dot", "theta_ddot"};
  const double values[] = {t0, theta, theta_dot, theta_ddot};
  gmp_status status = one_coordinate(
      s, "gmp_reset", "set each one's inputs (gmp_set_input) and call gmp_reset_inputs");
  if (status == GMP_OK) status = all_finite(s, "gmp_reset", names, values, 4);
  if (status != GMP_OK) return status;
  if (!s.imposed())  // a free coordinate: its θ̈ comes from the equations
    return as_call(s, s.reset_coordinates(t0, &theta, &theta_dot), "gmp_reset_coordinates",
                   "gmp_reset");
  status = set_coordinate_inputs(s, "gmp_reset", values + 1);
  return status == GMP_OK ? as_call(s, s.reset_from_inputs(t0), "gmp_reset_inputs", "gmp_reset")
                          : status;
}

gmp_status gmp_set_inputs(gmp_runtime* rt, double theta, double theta_dot, double theta_ddot) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  static const char* const names[] = {"theta", "theta_dot", "theta_ddot"};
  const double values[] = {theta, theta_dot, theta_ddot};
  gmp_status status =
      one_coordinate(s, "gmp_set_inputs", "set each one's inputs with gmp_set_input");
  if (status != GMP_OK) return status;
  if (!s.imposed()) {
    s.set_message(
        "gmp_set_inputs: the coordinate is free: give its generalized force with gmp_set_input "
        "(input NAME_force)");
    return GMP_ERR_STATE;
  }
  status = all_finite(s, "gmp_set_inputs", names, values, 3);
  return status == GMP_OK ? set_coordinate_inputs(s, "gmp_set_inputs", values) : status;
}

gmp_status gmp_check_step_size(gmp_runtime* rt, double h) {
  if (!alive(rt)) return null_handle();
  const double expected = rt->sim->step_size();
  if (!(std::isfinite(h) && std::abs(h - expected) <= 1e-12 * expected)) {
    char m[256];
    std::snprintf(m, sizeof m,
                  "gmp_check_step_size: h = %.17g s, but the database was built for h = %.17g s", h,
                  expected);
    rt->sim->set_message(m);
    return GMP_ERR_ARGUMENT;
  }
  return GMP_OK;
}

gmp_status gmp_step(gmp_runtime* rt) {
  if (!alive(rt)) return null_handle();
  return rt->sim->step();
}

gmp_status gmp_step_io(gmp_runtime* rt, const double* inputs, size_t n_in, double* outputs,
                       size_t n_out) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!inputs || !outputs || n_in != s.input_names().size() ||
      n_out < static_cast<size_t>(s.database().n_out)) {
    s.set_message(
        "gmp_step_io: NULL arrays, n_in other than gmp_n_inputs, or n_out below gmp_n_outputs");
    return GMP_ERR_ARGUMENT;
  }
  if (!s.started()) return no_state(s, "gmp_step_io");
  return s.step_io(inputs, outputs);
}

gmp_status gmp_scenario_inputs(const gmp_runtime* rt, double t, double* inputs, size_t n) {
  if (!alive(rt) || !inputs) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (const gmp_status st = has_scenario(s, "gmp_scenario_inputs"); st != GMP_OK) return st;
  if (!std::isfinite(t)) {
    s.set_message("gmp_scenario_inputs: t is not a finite number");
    return GMP_ERR_ARGUMENT;
  }
  if (n < rt->scenario_inputs.size()) {
    s.set_message("gmp_scenario_inputs: n is less than gmp_n_inputs");
    return GMP_ERR_ARGUMENT;
  }
  rt->scenario.inputs(t, rt->scenario_inputs, inputs);
  return GMP_OK;
}

gmp_status gmp_scenario_start(const gmp_runtime* rt, double* theta, double* theta_dot, size_t n) {
  if (!alive(rt) || !theta || !theta_dot) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (const gmp_status st = has_scenario(s, "gmp_scenario_start"); st != GMP_OK) return st;
  if (n < rt->scenario.coordinates.size()) {
    s.set_message("gmp_scenario_start: n is less than gmp_n_coordinates");
    return GMP_ERR_ARGUMENT;
  }
  for (size_t i = 0; i < rt->scenario.coordinates.size(); ++i)
    theta[i] = rt->scenario.coordinates[i].start,
    theta_dot[i] = rt->scenario.coordinates[i].start_rate;
  return GMP_OK;
}

gmp_status gmp_scenario_end_time(const gmp_runtime* rt, double* t_end) {
  if (!alive(rt) || !t_end) return null_handle();
  if (const gmp_status st = has_scenario(*rt->sim, "gmp_scenario_end_time"); st != GMP_OK)
    return st;
  *t_end = rt->scenario.t_end;
  return GMP_OK;
}

gmp_status gmp_scenario_set(gmp_runtime* rt, const char* const* assignments, size_t n) {
  if (!alive(rt) || (n > 0 && !assignments)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (const gmp_status st = has_scenario(s, "gmp_scenario_set"); st != GMP_OK) return st;
  try {
    std::vector<std::string> list;
    for (size_t k = 0; k < n; ++k) {
      if (!assignments[k]) {
        s.set_message("gmp_scenario_set: an assignment is NULL");
        return GMP_ERR_ARGUMENT;
      }
      list.emplace_back(assignments[k]);
    }
    gmp::Scenario changed = rt->scenario;
    changed.set(list, "gmp_scenario_set:");
    // An integrator key sets that value on the integrator; the other keeps the runtime's own
    // (which gmp_set_integrator may have changed).
    bool step = false, rho = false;
    for (const std::string& a : list) {
      const std::string key = a.substr(0, a.find('='));
      step = step || key == "integrator.step", rho = rho || key == "integrator.rho_inf";
    }
    if (step || rho)
      if (const gmp_status st = s.set_integrator(step ? changed.step : s.step_size(),
                                                 rho ? changed.rho_inf : s.rho_inf());
          st != GMP_OK)
        return st;
    rt->scenario = std::move(changed);
    return GMP_OK;
  } catch (const gmp::InputError& e) {
    s.set_message(e.what());
    return GMP_ERR_ARGUMENT;
  } catch (const std::exception& e) {
    s.set_message((std::string("gmp_scenario_set: ") + e.what()).c_str());
    return GMP_ERR_ARGUMENT;
  }
}

gmp_status gmp_set_integrator(gmp_runtime* rt, double h, double rho_inf) {
  if (!alive(rt)) return null_handle();
  return rt->sim->set_integrator(h, rho_inf);
}

gmp_status gmp_set_fixed_iterations(gmp_runtime* rt, int n) {
  if (!alive(rt)) return null_handle();
  return rt->sim->set_fixed_iterations(n);
}

gmp_status gmp_set_force_gradient(gmp_runtime* rt, int coordinate, double stiffness,
                                  double damping) {
  if (!alive(rt)) return null_handle();
  return rt->sim->set_force_gradient(coordinate, stiffness, damping);
}

gmp_status gmp_use_fixed_size_kernels(gmp_runtime* rt, int on) {
  if (!alive(rt)) return null_handle();
  rt->sim->set_fixed_size(on != 0);
  return GMP_OK;
}

gmp_status gmp_get_outputs(const gmp_runtime* rt, double* outputs, size_t n) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!s.started()) return no_state(s, "gmp_get_outputs");
  if (!outputs || n < static_cast<size_t>(s.database().n_out)) {
    s.set_message("gmp_get_outputs: NULL or too small output array");
    return GMP_ERR_ARGUMENT;
  }
  s.outputs(outputs);
  return GMP_OK;
}

gmp_status gmp_get_coordinate(const gmp_runtime* rt, double* theta, double* theta_dot) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!s.started()) return no_state(s, "gmp_get_coordinate");
  if (!theta || !theta_dot) {
    s.set_message("gmp_get_coordinate: NULL pointer");
    return GMP_ERR_ARGUMENT;
  }
  double th[GMP_MAX_COORDINATES], thd[GMP_MAX_COORDINATES];  // the first of them
  s.coordinates(th, thd);
  *theta = th[0];
  *theta_dot = thd[0];
  return GMP_OK;
}

gmp_status gmp_get_state(const gmp_runtime* rt, double* delta, double* delta_dot, size_t n) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!s.started()) return no_state(s, "gmp_get_state");
  if (!delta || !delta_dot || n < static_cast<size_t>(s.n_modes())) {
    s.set_message("gmp_get_state: NULL or too small arrays");
    return GMP_ERR_ARGUMENT;
  }
  for (int j = 0; j < s.n_modes(); ++j) {
    delta[j] = s.delta()(j);
    delta_dot[j] = s.delta_dot()(j);
  }
  return GMP_OK;
}

gmp_status gmp_load_dofs(gmp_runtime* rt) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  try {
    s.load_dofs();
    return GMP_OK;
  } catch (const gmp::rt::Failure& e) {
    s.set_message(e.what());
    return e.status();
  } catch (const std::bad_alloc&) {
    s.set_message("gmp_load_dofs: out of memory for /modes/psi");
    return GMP_ERR_FILE;
  }
}

gmp_status gmp_get_dofs(const gmp_runtime* rt, double* q, size_t n) {
  if (!alive(rt)) return null_handle();
  gmp::rt::Engine& s = *rt->sim;
  if (!s.has_psi()) {
    s.set_message(s.database().has_psi
                      ? "gmp_get_dofs: the modes are not read yet; call gmp_load_dofs first"
                      : "gmp_get_dofs: the database has no /modes/psi (built with --no-psi)");
    return GMP_ERR_STATE;
  }
  if (!s.started()) return no_state(s, "gmp_get_dofs");
  if (!q || n < static_cast<size_t>(s.database().n_dof)) {
    s.set_message("gmp_get_dofs: NULL or too small array");
    return GMP_ERR_ARGUMENT;
  }
  s.dofs(q);
  return GMP_OK;
}

}  // extern "C"
