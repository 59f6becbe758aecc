// The scenario a database was built for, as data: each coordinate's state at t = 0, an imposed
// coordinate's motion or a free one's servo reference, the loads' histories, the end time and the
// integrator. The builder resolves it from the input and the model (a motion without `initial`
// starts where the geometry puts its coordinate) and stores it in the database's /scenario
// (docs/database-format.md); gmp-sim, the FMU and Python replay it through the runtime
// (gmp_scenario_inputs) and change it by the one rule of Scenario::set, never by parsing the input
// again. Header-only: the runtime compiles it and parses no input file.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/error.hpp"
#include "common/time_function.hpp"

namespace gmp {

struct Scenario {
  struct Coordinate {
    std::string name;
    bool imposed = true;
    bool has_motion = false;  ///< an imposed coordinate's motion, a free one's servo reference
    TimeFunction motion;
    /// θ and θ̇ at t = 0: the geometry's θ; an imposed coordinate's rate is its motion's, a free
    /// one's what the joints make of the imposed rates (the model's consistent initial velocity).
    double start = 0.0, start_rate = 0.0;
  };
  struct Load {
    std::string name;  ///< the runtime's input of its amplitude
    TimeFunction history;
  };
  std::vector<Coordinate> coordinates;
  std::vector<Load> loads;
  double t_end = 0.0;                ///< [s]
  double step = 0.0, rho_inf = 0.0;  ///< the integrator [s], [1]

  /// Where a runtime input comes from: function `function` (coordinate i's motion for i below the
  /// coordinates' count, load k's history at the count plus k) and its derivative (0 to 2);
  /// function −1 for none (a free coordinate's force: 0).
  struct Source {
    int function = -1, derivative = 0;
  };

  /// Every input at time t, by its source, into out[sources.size()]. Each function is evaluated
  /// once for the inputs in a row that read it. No allocation.
  void inputs(double t, const std::vector<Source>& sources, double* out) const {
    const int nc = static_cast<int>(coordinates.size());
    double d[3] = {0.0, 0.0, 0.0};
    int evaluated = -1;
    for (size_t k = 0; k < sources.size(); ++k) {
      const Source& src = sources[k];
      if (src.function < 0) {
        out[k] = 0.0;
        continue;
      }
      if (src.function != evaluated) {
        if (src.function < nc)
          coordinates[src.function].motion.evaluate(t, d);
        else
          loads[src.function - nc].history.evaluate(t, d);
        evaluated = src.function;
      }
      out[k] = d[src.derivative];
    }
  }

  /// The keys that `set` takes, for messages and the docs.
  static std::string keys() {
    return "integrator.step, integrator.rho_inf, integrator.t_end, coordinates.NAME.motion.FIELD "
           "(a coordinate with a motion) and loads[K].history.FIELD or loads.NAME.history.FIELD, "
           "FIELD one of kind, initial, amplitude, frequency, speed, duration";
  }

  /// Applies KEY=VALUE assignments all or nothing: on any error the scenario is unchanged and the
  /// message names `where`, the assignment and what is wrong. A changed kind keeps the parameters
  /// the new kind shares with the old one and needs the others among the assignments; a parameter
  /// the function's kind does not take is refused, as the input file refuses it. An imposed
  /// motion's rate at t = 0 may change only if every coordinate is imposed (a free coordinate's
  /// start rate follows from it through the joints, which the runtime does not hold).
  void set(const std::vector<std::string>& assignments, const std::string& where) {
    Scenario s = *this;
    std::vector<std::set<std::string>> given(s.coordinates.size() + s.loads.size());
    std::vector<int> kind_assignment(given.size(), -1);
    for (size_t a = 0; a < assignments.size(); ++a) {
      const std::string& text = assignments[a];
      auto fail = [&](const std::string& what) -> void {
        throw InputError(where + " " + text + ": " + what);
      };
      const size_t eq = text.find('=');
      if (eq == std::string::npos || eq == 0) fail("not KEY=VALUE");
      const std::string key = text.substr(0, eq), value = unquoted(text.substr(eq + 1));
      if (key == "integrator.step" || key == "integrator.rho_inf" || key == "integrator.t_end") {
        double& x = key == "integrator.step"    ? s.step
                    : key == "integrator.t_end" ? s.t_end
                                                : s.rho_inf;
        if (!number(value, &x)) fail("not a finite number");
        continue;
      }
      const auto [function, field] = s.function_of(key, &fail);
      TimeFunction& f = function < static_cast<int>(s.coordinates.size())
                            ? s.coordinates[function].motion
                            : s.loads[function - s.coordinates.size()].history;
      given[function].insert(field);
      if (field == "kind") {
        const auto& names = TimeFunction::kind_names();
        const auto it = std::find(names.begin(), names.end(), value);
        if (it == names.end()) fail("unknown kind; the kinds are " + join(names));
        f.kind = static_cast<TimeFunction::Kind>(it - names.begin());
        kind_assignment[function] = static_cast<int>(a);
      } else if (!number(value, f.parameter(field))) {
        fail("not a finite number");
      }
    }
    for (size_t i = 0; i < given.size(); ++i)
      check_parameters(s, i, *this, given[i],
                       kind_assignment[i] < 0 ? "" : assignments[kind_assignment[i]], where);
    s.check(where);
    s.follow_start_rates(*this, where);
    *this = std::move(s);
  }

  /// The integrator's and the functions' ranges, and that each motion starts where its coordinate
  /// does at t = 0 (the geometry's θ).
  void check(const std::string& where) const {
    if (!(step > 0)) throw InputError(where + " integrator.step: must be > 0 s, got " + g(step));
    if (!(rho_inf >= 0 && rho_inf <= 1))
      throw InputError(where + " integrator.rho_inf: must lie in [0, 1], got " + g(rho_inf));
    if (!(t_end > 0)) throw InputError(where + " integrator.t_end: must be > 0 s, got " + g(t_end));
    if (t_end / step > 1e10)
      throw InputError(where + " integrator.step: t_end / step is more than 1e10 steps");
    for (const Coordinate& c : coordinates) {
      if (!c.has_motion) continue;
      check_function(c.motion, where + " coordinates." + c.name + ".motion");
      const double start = c.motion.value(0.0);
      if (std::abs(start - c.start) > 1e-9 * (1.0 + std::abs(c.start)))
        throw InputError(where + " coordinates." + c.name + ".motion: starts at " + g(start) +
                         ", but the coordinate is at " + g(c.start) + " at t = 0 (the geometry's)");
    }
    for (size_t k = 0; k < loads.size(); ++k)
      check_function(loads[k].history, where + " loads[" + std::to_string(k) + "].history");
  }

 private:
  /// Each imposed coordinate's start rate, its motion's rate at t = 0; refused if it moved while
  /// a coordinate is free.
  void follow_start_rates(const Scenario& before, const std::string& where) {
    const bool any_free = std::any_of(coordinates.begin(), coordinates.end(),
                                      [](const Coordinate& c) { return !c.imposed; });
    for (size_t i = 0; i < coordinates.size(); ++i) {
      Coordinate& c = coordinates[i];
      if (!c.imposed) continue;
      double now[3], then[3];
      c.motion.evaluate(0.0, now);
      before.coordinates[i].motion.evaluate(0.0, then);
      if (now[1] == then[1]) continue;
      if (any_free)
        throw InputError(where + " coordinates." + c.name +
                         ".motion: its rate at t = 0 moves from " + g(then[1]) + " to " +
                         g(now[1]) +
                         ", which changes the free coordinates' start rates through the joints; "
                         "rebuild the database with the new motion");
      c.start_rate = now[1];
    }
  }
  static std::string g(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", x);
    return b;
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  static std::string unquoted(std::string v) {
    if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front())
      v = v.substr(1, v.size() - 2);
    return v;
  }
  static bool number(const std::string& text, double* x) {
    if (text.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v)) return false;
    *x = v;
    return true;
  }
  static void check_function(const TimeFunction& f, const std::string& what) {
    if (!(f.frequency >= 0))
      throw InputError(what + ".frequency: must be >= 0 Hz, got " + g(f.frequency));
    if (!(f.duration > 0))
      throw InputError(what + ".duration: must be > 0 s, got " + g(f.duration));
  }

  /// The function a key names (its index: the coordinates', then the loads') and the field.
  template <class Fail>
  std::pair<int, std::string> function_of(const std::string& key, Fail* fail) const {
    const size_t dot = key.rfind('.');
    const std::string field = dot == std::string::npos ? "" : key.substr(dot + 1),
                      head = dot == std::string::npos ? key : key.substr(0, dot);
    static const std::vector<std::string> fields = {"kind",      "initial", "amplitude",
                                                    "frequency", "speed",   "duration"};
    if (std::find(fields.begin(), fields.end(), field) == fields.end())
      (*fail)("not a key of the scenario; it takes " + keys());
    for (size_t i = 0; i < coordinates.size(); ++i)
      if (head == "coordinates." + coordinates[i].name + ".motion") {
        if (!coordinates[i].has_motion)
          (*fail)("coordinate " + coordinates[i].name +
                  " has no motion (a free coordinate without "
                  "a servo)");
        return {static_cast<int>(i), field};
      }
    for (size_t k = 0; k < loads.size(); ++k)
      if (head == "loads[" + std::to_string(k) + "].history" ||
          head == "loads." + loads[k].name + ".history")
        return {static_cast<int>(coordinates.size() + k), field};
    (*fail)("not a key of the scenario; it takes " + keys());
    return {};
  }

  /// Function i of `s` after its assignments `given`: every given parameter is one its kind takes;
  /// after a change of kind (`kind_text`), every parameter it takes was given or was taken by the
  /// kind before (in `before`). A kind change drops the parameters the new kind does not take.
  static void check_parameters(Scenario& s, size_t i, const Scenario& before,
                               const std::set<std::string>& given, const std::string& kind_text,
                               const std::string& where) {
    const size_t nc = s.coordinates.size();
    TimeFunction& f = i < nc ? s.coordinates[i].motion : s.loads[i - nc].history;
    const TimeFunction& old = i < nc ? before.coordinates[i].motion : before.loads[i - nc].history;
    const std::vector<std::string> takes = TimeFunction::parameters(f.kind),
                                   took = TimeFunction::parameters(old.kind);
    const std::string kind = TimeFunction::kind_names()[static_cast<int>(f.kind)];
    const std::string key = i < nc ? "coordinates." + s.coordinates[i].name + ".motion"
                                   : "loads[" + std::to_string(i - nc) + "].history";
    for (const std::string& g : given)
      if (g != "kind" && g != "initial" && std::find(takes.begin(), takes.end(), g) == takes.end())
        throw InputError(where + " " + key + "." + g + ": is not used by kind \"" + kind +
                         "\", which takes: initial" + (takes.empty() ? "" : ", " + join(takes)));
    if (kind_text.empty() || f.kind == old.kind) return;
    TimeFunction fresh;
    fresh.kind = f.kind, fresh.initial = f.initial;
    for (const std::string& p : takes) {
      if (!given.count(p) && std::find(took.begin(), took.end(), p) == took.end())
        throw InputError(where + " " + kind_text + ": kind \"" + kind + "\" also needs " + p +
                         " (set it too)");
      *fresh.parameter(p) = *f.parameter(p);
    }
    f = fresh;
  }
};

}  // namespace gmp
