#include "fmu/fmu_layout.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <set>

#include "common/error.hpp"

namespace gmp::fmu {

namespace {

using C = Variable::Causality;
using R = Variable::Role;

Variable variable(std::string name, std::string units, std::string description, C causality, R role,
                  int index, bool has_start, double start) {
  Variable v;
  v.name = std::move(name), v.units = std::move(units), v.description = std::move(description);
  v.causality = causality, v.role = role, v.index = index, v.has_start = has_start, v.start = start;
  return v;
}

/// The units of an input, from its name's suffix and its coordinate's units ("" if it is not one
/// of that coordinate's).
std::string input_units(const std::string& name, const std::string& coordinate,
                        const std::string& u) {
  const bool linear = u == "m";
  if (name == coordinate || name == coordinate + "_ref") return u;
  if (name == coordinate + "_dot" || name == coordinate + "_ref_dot") return u + "/s";
  if (name == coordinate + "_ddot") return u + "/s2";
  if (name == coordinate + "_force") return linear ? "N" : "N m";
  return "";
}

}  // namespace

Layout layout(gmp_runtime* rt, const std::string& db_path) {
  Layout l;
  const int S = gmp_n_coordinates(rt);
  std::vector<std::string> units;
  l.imposed = false;
  for (int i = 0; i < S; ++i) {
    l.coordinates.push_back(gmp_coordinate_name_at(rt, i));
    units.push_back(gmp_coordinate_units_at(rt, i));
    // A coordinate is imposed if its name is an input (its θ), free if NAME_force is.
    const bool free = gmp_input_index(rt, (l.coordinates[i] + "_force").c_str()) >= 0;
    l.free.push_back(free);
    l.imposed = l.imposed || !free;
  }
  l.h = gmp_step_size(rt), l.rho_inf = gmp_rho_inf(rt);
  l.n_outputs = gmp_n_outputs(rt);

  // The inputs' values at t = 0, the free coordinates' initial state and the stop time, from the
  // database's scenario as gmp-sim replays it.
  std::vector<double> input_start(gmp_n_inputs(rt), 0.0), theta0(S), theta_dot0(S);
  if (gmp_scenario_inputs(rt, 0.0, input_start.data(), input_start.size()) != GMP_OK ||
      gmp_scenario_start(rt, theta0.data(), theta_dot0.data(), S) != GMP_OK ||
      gmp_scenario_end_time(rt, &l.stop_time) != GMP_OK)
    throw Error(db_path + ": " + gmp_error_message(rt));

  // 1. Time and the parameters.
  l.variables.push_back(
      variable("time", "s", "simulation time", C::independent, R::time, -1, false, 0.0));
  l.variables.push_back(
      variable("integrator.h", "s",
               "the reduced model's time step; communication steps are whole multiples of it",
               C::parameter, R::step, -1, true, l.h));
  l.variables.push_back(variable("integrator.rho_inf", "1",
                                 "generalized-alpha spectral radius at infinity, in [0, 1]",
                                 C::parameter, R::rho_inf, -1, true, l.rho_inf));
  for (int i = 0; i < S; ++i) {
    if (!l.free[i]) continue;
    const std::string& c = l.coordinates[i];
    l.variables.push_back(variable("start." + c, units[i], "a free coordinate at the start time",
                                   C::parameter, R::start_theta, -1, true, theta0[i]));
    l.variables.back().coordinate = i;
    l.variables.push_back(variable("start." + c + "_dot", units[i] + "/s",
                                   "its rate at the start time", C::parameter, R::start_theta_dot,
                                   -1, true, theta_dot0[i]));
    l.variables.back().coordinate = i;
  }
  // 2. The runtime's named inputs: a coordinate's, or a load's amplitude.
  for (int k = 0; k < gmp_n_inputs(rt); ++k) {
    const std::string name = gmp_input_name(rt, k);
    const std::string when =
        l.imposed ? "at the end of each communication step" : "held over each communication step";
    std::string u, what = "a load's amplitude (the multiplier of its force or moment), " + when;
    for (int i = 0; i < S && u.empty(); ++i)
      if (!(u = input_units(name, l.coordinates[i], units[i])).empty())
        what = l.free[i] ? "held over each communication step"
                         : "imposed motion at the end of each communication step";
    l.variables.push_back(variable("inputs." + name, u.empty() ? "1" : u, what, C::input, R::input,
                                   k, true, input_start[k]));
  }
  // 3. The outputs and the coordinates' state.
  for (int k = 0; k < l.n_outputs; ++k) {
    std::string out_units = gmp_output_units(rt, k);
    l.variables.push_back(variable(std::string("outputs.") + gmp_output_name(rt, k),
                                   out_units == "1" ? "1" : out_units, "the case's output",
                                   C::output, R::output, k, false, 0.0));
  }
  for (int i = 0; i < S; ++i) {
    const std::string& c = l.coordinates[i];
    l.variables.push_back(variable("coordinate." + c, units[i], "a rigid coordinate", C::output,
                                   R::coordinate, -1, false, 0.0));
    l.variables.back().coordinate = i;
    l.variables.push_back(variable("coordinate." + c + "_dot", units[i] + "/s", "its rate",
                                   C::output, R::coordinate_rate, -1, false, 0.0));
    l.variables.back().coordinate = i;
  }
  return l;
}

std::string instantiation_token(const std::string& db_path) {
  std::ifstream f(db_path, std::ios::binary);
  if (!f) throw Error(db_path + ": cannot be read (for the FMU's instantiation token)");
  // Two FNV-1a digests of 64 bits with different offset bases.
  std::uint64_t a = 0xcbf29ce484222325ULL, b = 0x84222325cbf29ce4ULL;
  const std::uint64_t prime = 0x100000001b3ULL;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < f.gcount(); ++i) {
      const auto byte = static_cast<unsigned char>(buf[i]);
      a = (a ^ byte) * prime;
      b = (b ^ byte) * prime;
    }
  }
  if (f.bad()) throw Error(db_path + ": read error (for the FMU's instantiation token)");
  char s[40];
  std::snprintf(s, sizeof s, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xffff),
                static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return s;
}

}  // namespace gmp::fmu
