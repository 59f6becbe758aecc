// The Python module `gmp` (pybind11): the runtime for notebooks and controller prototyping.
//
//   import gmp
//   db = gmp.read_database("crank.h5")        # the grid and every reduced table as numpy arrays
//   rt = gmp.Runtime("crank.h5")              # a simulator (the C API's gmp_runtime)
//   rt.reset(theta=0.0, theta_dot=0.0)
//   y = rt.step([phi1, phi1_dot, phi1_ddot])  # one step of the fused call: the outputs
//   Y = rt.run(U)                             # U[n_steps × n_inputs] -> Y[n_steps × n_outputs], the loop in C++
//
// It wraps the C API (runtime/include/gmp_runtime.h) and, for read_database, the runtime's own
// loader (runtime/database.hpp), so the numbers are the runtime's. Every failure becomes a
// gmp.Error carrying the runtime's message; a wrong array shape is a ValueError. Build: CMake
// next to the runtime (python/CMakeLists.txt); tests: tests/python/test_gmp.py from ctest.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "gmp_runtime.h"
#include "runtime/database.hpp"

namespace py = pybind11;

namespace {

/// gmp.Error, registered in the module below.
PyObject* g_error = nullptr;

[[noreturn]] void raise(const std::string& message) {
  PyErr_SetString(g_error, message.c_str());
  throw py::error_already_set();
}

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A copy of per-point data as an array of the given shape (the loader has checked the sizes).
Array array_of(const std::vector<double>& v, const std::vector<py::ssize_t>& shape) {
  py::ssize_t count = 1;
  for (py::ssize_t s : shape) count *= s;
  if (static_cast<py::ssize_t>(v.size()) != count)
    raise("internal: " + std::to_string(v.size()) + " values for an array of " +
          std::to_string(count));
  Array a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// The simulator of one database: the C API's handle, owned (closed on destruction).
class Runtime {
 public:
  Runtime(const std::string& path, const std::string& interpolation) {
    gmp_interpolation kind = GMP_INTERP_LINEAR;
    if (interpolation == "cubic")
      kind = GMP_INTERP_CUBIC;
    else if (interpolation != "linear")
      throw py::value_error("interpolation must be \"linear\" or \"cubic\", got \"" +
                            interpolation + "\"");
    char err[1024] = "";
    if (gmp_open(path.c_str(), kind, &rt_, err, sizeof err) != GMP_OK) raise(err);
  }
  ~Runtime() { gmp_close(&rt_); }
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  std::vector<std::string> inputs() const {
    std::vector<std::string> v;
    for (int k = 0; k < gmp_n_inputs(rt_); ++k) v.emplace_back(gmp_input_name(rt_, k));
    return v;
  }
  std::vector<std::string> outputs() const {
    std::vector<std::string> v;
    for (int k = 0; k < gmp_n_outputs(rt_); ++k) v.emplace_back(gmp_output_name(rt_, k));
    return v;
  }
  py::tuple theta_range() const {
    double lo = 0, hi = 0;
    gmp_theta_range(rt_, &lo, &hi);
    return py::make_tuple(lo, hi);
  }

  void check(gmp_status s) const {
    if (s != GMP_OK) raise(gmp_error_message(rt_));
  }
  void reset(double t0, double theta, double theta_dot, double theta_ddot) {
    check(gmp_reset(rt_, t0, theta, theta_dot, theta_ddot));
  }
  /// Several coordinates: the free ones at theta, theta_dot (one value per coordinate), the
  /// imposed ones at their inputs (set_input first).
  void reset_coordinates(double t0, const std::vector<double>& theta,
                         const std::vector<double>& theta_dot) {
    const size_t s = static_cast<size_t>(gmp_n_coordinates(rt_));
    if (theta.size() != s || theta_dot.size() != s)
      throw py::value_error("reset_coordinates: " + std::to_string(s) +
                            " values each of theta and theta_dot expected");
    check(gmp_reset_coordinates(rt_, t0, theta.data(), theta_dot.data(), s));
  }
  void reset_inputs(double t0) { check(gmp_reset_inputs(rt_, t0)); }
  void set_force_gradient(const std::string& coordinate, double stiffness, double damping) {
    for (int i = 0; i < gmp_n_coordinates(rt_); ++i)
      if (coordinate == gmp_coordinate_name_at(rt_, i))
        return check(gmp_set_force_gradient(rt_, i, stiffness, damping));
    throw py::key_error("no coordinate \"" + coordinate + "\"");
  }
  py::tuple coordinates() const {
    Array th(gmp_n_coordinates(rt_)), thd(gmp_n_coordinates(rt_));
    check(gmp_get_coordinates(rt_, th.mutable_data(), thd.mutable_data(),
                              static_cast<size_t>(th.size())));
    return py::make_tuple(th, thd);
  }
  void set_integrator(double h, double rho_inf) { check(gmp_set_integrator(rt_, h, rho_inf)); }
  void set_fixed_iterations(int n) { check(gmp_set_fixed_iterations(rt_, n)); }
  void set_input(const std::string& name, double value) {
    const int k = gmp_input_index(rt_, name.c_str());
    if (k < 0)
      throw py::key_error("no input \"" + name + "\" (the inputs are " + join(inputs()) + ")");
    check(gmp_set_input(rt_, k, value));
  }

  /// One step of the fused call with every input, in the order of `inputs`; the outputs.
  Array step(const Array& u) {
    const py::ssize_t ni = gmp_n_inputs(rt_), no = gmp_n_outputs(rt_);
    if (u.ndim() != 1 || u.shape(0) != ni)
      throw py::value_error("step: " + std::to_string(ni) + " inputs expected (" + join(inputs()) +
                            "), got shape " + shape_of(u));
    Array y(no);
    check(gmp_step_io(rt_, u.data(), static_cast<size_t>(ni), y.mutable_data(),
                      static_cast<size_t>(no)));
    return y;
  }

  /// Steps once per row of U[n_steps × n_inputs]; Y[n_steps × n_outputs]. The loop runs in C++
  /// without the GIL. A failing step raises gmp.Error saying which step; the state is then that
  /// of the last good step.
  Array run(const Array& U) {
    const py::ssize_t ni = gmp_n_inputs(rt_), no = gmp_n_outputs(rt_);
    if (U.ndim() != 2 || U.shape(1) != ni)
      throw py::value_error("run: an array of shape (n_steps, " + std::to_string(ni) +
                            ") expected (" + join(inputs()) + "), got shape " + shape_of(U));
    const py::ssize_t n = U.shape(0);
    Array Y({n, no});
    const double* u = U.data();
    double* y = Y.mutable_data();
    py::ssize_t failed = -1;
    {
      py::gil_scoped_release release;
      for (py::ssize_t k = 0; k < n; ++k)
        if (gmp_step_io(rt_, u + k * ni, static_cast<size_t>(ni), y + k * no,
                        static_cast<size_t>(no)) != GMP_OK) {
          failed = k;
          break;
        }
    }
    if (failed >= 0)
      raise("run: step " + std::to_string(failed) + " (row " + std::to_string(failed) +
            " of U): " + gmp_error_message(rt_));
    return Y;
  }

  Array output_values() const {
    Array y(gmp_n_outputs(rt_));
    check(gmp_get_outputs(rt_, y.mutable_data(), static_cast<size_t>(y.size())));
    return y;
  }
  py::tuple state() const {
    Array d(gmp_n_modes(rt_)), v(gmp_n_modes(rt_));
    check(gmp_get_state(rt_, d.mutable_data(), v.mutable_data(), static_cast<size_t>(d.size())));
    return py::make_tuple(d, v);
  }
  Array dofs() const {
    check(gmp_load_dofs(rt_));  // the modes, read from the file on the first call
    Array q(gmp_n_dofs(rt_));
    check(gmp_get_dofs(rt_, q.mutable_data(), static_cast<size_t>(q.size())));
    return q;
  }
  /// The stored scenario's inputs at each time of t (one row per time, in the order of `inputs`).
  Array scenario_inputs(const Array& t) const {
    const py::ssize_t ni = gmp_n_inputs(rt_), n = t.size();
    Array U({n, ni});
    for (py::ssize_t k = 0; k < n; ++k)  // t is C-contiguous: its values in order, any shape
      check(gmp_scenario_inputs(rt_, t.data()[k], U.mutable_data() + k * ni,
                                static_cast<size_t>(ni)));
    return U;
  }
  py::tuple scenario_start() const {
    Array th(gmp_n_coordinates(rt_)), thd(gmp_n_coordinates(rt_));
    check(gmp_scenario_start(rt_, th.mutable_data(), thd.mutable_data(),
                             static_cast<size_t>(th.size())));
    return py::make_tuple(th, thd);
  }
  double scenario_end_time() const {
    double t_end = 0.0;
    check(gmp_scenario_end_time(rt_, &t_end));
    return t_end;
  }
  void set_scenario(const std::vector<std::string>& assignments) {
    std::vector<const char*> list;
    for (const std::string& a : assignments) list.push_back(a.c_str());
    check(gmp_scenario_set(rt_, list.data(), list.size()));
  }
  gmp_runtime* handle() const { return rt_; }

 private:
  gmp_runtime* rt_ = nullptr;
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  static std::string shape_of(const Array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
};

/// The database as the runtime reads it (validated): the grid, every per-point table with the
/// grid index first, and what describes them.
py::dict read_database(const std::string& path) {
  gmp::rt::Database d;
  try {
    d = gmp::rt::load_database(path);
  } catch (const std::exception& e) {
    raise(e.what());
  }
  const py::ssize_t N = d.n_points, nd = d.n_modes, no = d.n_out, n = d.n_dof, s = d.n_coordinates,
                    P = s * (s + 1) / 2;
  // The shape of a per-point table: the grid index, then (several coordinates) its coordinate
  // dimensions, then the rest (common/database_schema.hpp).
  auto shape = [&](std::vector<py::ssize_t> coordinate, std::vector<py::ssize_t> rest) {
    std::vector<py::ssize_t> v{N};
    if (s > 1) v.insert(v.end(), coordinate.begin(), coordinate.end());
    v.insert(v.end(), rest.begin(), rest.end());
    return v;
  };
  py::dict out;
  out["path"] = d.path;
  out["version"] = d.version;
  out["version_minor"] = d.version_minor;
  out["mode_set"] = d.mode_set;
  out["input"] = d.input_text;
  out["n_coordinates"] = d.n_coordinates;
  out["theta"] = array_of(d.theta, shape({s}, {}));
  if (s > 1) {
    py::dict axes;
    for (const gmp::rt::CoordinateAxis& x : d.axes)
      axes[x.name.c_str()] = py::array_t<double>(x.values.size(), x.values.data());
    out["axes"] = axes;
  }
  for (auto [name, v] : {std::pair{"M", &d.M}, std::pair{"K", &d.K}})
    if (!v->empty()) out[name] = array_of(*v, {N, nd, nd});
  if (!d.G1.empty()) out["G1"] = array_of(d.G1, shape({s}, {nd, nd}));
  if (!d.H.empty()) out["H"] = array_of(d.H, shape({s, s}, {nd, nd}));
  if (!d.Kg1.empty()) out["Kg1"] = array_of(d.Kg1, shape({s}, {nd, nd}));
  if (!d.Kg2.empty()) out["Kg2"] = array_of(d.Kg2, shape({P}, {nd, nd}));
  if (!d.prestress_force.empty()) out["prestress_force"] = array_of(d.prestress_force, {N, 3, nd});
  if (!d.K3.empty())
    out["K3"] = array_of(d.K3, {N, nd, nd, nd}), out["K4"] = array_of(d.K4, {N, nd, nd, nd, nd});
  if (!d.g1.empty()) out["g1"] = array_of(d.g1, shape({s}, {nd}));
  if (!d.g2.empty()) out["g2"] = array_of(d.g2, shape({P}, {nd}));
  if (!d.m1.empty()) out["m1"] = array_of(d.m1, shape({s, s}, {nd}));
  if (!d.m0.empty()) out["m0"] = array_of(d.m0, shape({s, s}, {}));
  if (!d.dm0.empty()) out["dm0"] = array_of(d.dm0, shape({s, s, s}, {}));
  if (!d.m2.empty()) out["m2"] = array_of(d.m2, {N, s, P, nd});
  out["Y"] = array_of(d.output, {N, no, nd});
  if (!d.y0.empty()) out["y0"] = array_of(d.y0, {N, no});
  if (!d.dy0.empty()) out["dy0"] = array_of(d.dy0, shape({s}, {no}));
  if (d.has_psi) out["psi"] = array_of(gmp::rt::read_psi(d), {N, n, nd});
  out["outputs"] = d.output_names;
  out["output_units"] = d.output_units;
  out["coordinate"] = d.coordinate;
  out["imposed"] = d.imposed;
  out["periodic"] = d.periodic;
  out["period"] = d.period;
  return out;
}

}  // namespace

PYBIND11_MODULE(gmp, m) {
  m.doc() = "GMP's runtime: reduced flexible-mechanism models from a gmp-build database";
  static py::exception<std::runtime_error> error(m, "Error");
  g_error = error.ptr();
  m.def("read_database", &read_database, py::arg("path"),
        "The grid and every reduced table of a database as numpy arrays (grid index first), "
        "validated as the "
        "runtime does.");
  py::class_<Runtime>(m, "Runtime",
                      "A reduced simulator of one database (the C API's gmp_runtime).")
      .def(py::init<const std::string&, const std::string&>(), py::arg("path"),
           py::arg("interpolation") = "linear")
      .def_property_readonly("version",
                             [](const Runtime& r) { return gmp_database_version(r.handle()); })
      .def_property_readonly("n_modes", [](const Runtime& r) { return gmp_n_modes(r.handle()); })
      .def_property_readonly("n_dofs", [](const Runtime& r) { return gmp_n_dofs(r.handle()); })
      .def_property_readonly("inputs", &Runtime::inputs,
                             "the input names, in the order step and run take them")
      .def_property_readonly("outputs", &Runtime::outputs,
                             "the output names, in the order step and run give them")
      .def_property_readonly(
          "imposed", [](const Runtime& r) { return gmp_coordinate_imposed(r.handle()) != 0; })
      .def_property_readonly("step_size",
                             [](const Runtime& r) { return gmp_step_size(r.handle()); })
      .def_property_readonly("rho_inf", [](const Runtime& r) { return gmp_rho_inf(r.handle()); })
      .def_property_readonly("theta_range", &Runtime::theta_range)
      .def_property_readonly(
          "input_text", [](const Runtime& r) { return std::string(gmp_input_text(r.handle())); })
      .def_property_readonly("time", [](const Runtime& r) { return gmp_time(r.handle()); })
      .def_property_readonly("last_iterations",
                             [](const Runtime& r) { return gmp_last_iterations(r.handle()); })
      .def("reset", &Runtime::reset, py::arg("t0") = 0.0, py::arg("theta") = 0.0,
           py::arg("theta_dot") = 0.0, py::arg("theta_ddot") = 0.0,
           "The state at t0 (a free coordinate starts from theta and theta_dot).")
      .def("reset_coordinates", &Runtime::reset_coordinates, py::arg("t0"), py::arg("theta"),
           py::arg("theta_dot"),
           "Several coordinates: the state at t0, each free one at theta[i], theta_dot[i], each "
           "imposed one at its "
           "inputs (set_input first).")
      .def("reset_inputs", &Runtime::reset_inputs, py::arg("t0") = 0.0,
           "The state at t0 from the inputs set so far (every coordinate imposed).")
      .def("set_force_gradient", &Runtime::set_force_gradient, py::arg("coordinate"),
           py::arg("stiffness"), py::arg("damping"),
           "A free coordinate's host force taken implicitly, with this gradient about the step's "
           "start.")
      .def("coordinates", &Runtime::coordinates, "(theta, theta_dot) of every rigid coordinate.")
      .def_property_readonly("n_coordinates",
                             [](const Runtime& r) { return gmp_n_coordinates(r.handle()); })
      .def("set_integrator", &Runtime::set_integrator, py::arg("h"), py::arg("rho_inf"),
           "The step size and rho_inf from now on; reset must follow.")
      .def("set_fixed_iterations", &Runtime::set_fixed_iterations, py::arg("n"))
      .def("set_input", &Runtime::set_input, py::arg("name"), py::arg("value"))
      .def("step", &Runtime::step, py::arg("inputs"), "One step with every input; the outputs.")
      .def("run", &Runtime::run, py::arg("inputs"),
           "One step per row of inputs[n_steps, n_inputs]; the outputs [n_steps, n_outputs].")
      .def("scenario_inputs", &Runtime::scenario_inputs, py::arg("t"),
           "The stored scenario's inputs at the times t: [len(t), n_inputs], for run.")
      .def("scenario_start", &Runtime::scenario_start,
           "(theta, theta_dot) of every coordinate at t = 0 in the stored scenario.")
      .def_property_readonly("scenario_end_time", &Runtime::scenario_end_time,
                             "the stored scenario's t_end [s]")
      .def("set_scenario", &Runtime::set_scenario, py::arg("assignments"),
           "Changes the stored scenario by KEY=VALUE assignments, all or nothing (gmp-sim's "
           "--set).")
      .def("output_values", &Runtime::output_values, "The outputs of the current state.")
      .def("state", &Runtime::state, "(delta, delta_dot) of the current state.")
      .def("dofs", &Runtime::dofs,
           "q = Psi(theta) delta of the current state (needs /modes/psi, read from the file on the "
           "first call).");
}
