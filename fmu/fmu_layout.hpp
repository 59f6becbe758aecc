// The variables of gmp's FMU, defined once for the packager (gmp-fmu, which writes them into
// modelDescription.xml) and the FMU binary (which serves fmi3Get/SetFloat64 by value reference):
// both derive them from the database through the runtime's C API, so they cannot disagree.
//
// Value references are the positions in Layout::variables:
//   0                 time                       independent
//   integrator.h      the step size h [s]        parameter, fixed, start: the database's
//   integrator.rho_inf                           parameter, fixed, start: the database's ρ∞
//   start.NAME, start.NAME_dot                   parameter, fixed (each free coordinate): θ, θ̇ at
//                                                the start time, start: the stored scenario's
//   inputs.K          the runtime's named inputs input, continuous, start: their values at t = 0
//                                                (imposed motion, servo reference; a force: 0)
//   outputs.K         the database's named outputs  output, continuous, initial calculated
//   coordinate.NAME, coordinate.NAME_dot         output: each rigid coordinate's state
#pragma once

#include <string>
#include <vector>

#include "gmp_runtime.h"

namespace gmp::fmu {

struct Variable {
  enum class Causality { independent, parameter, input, output };
  enum class Role {
    time,
    step,
    rho_inf,
    start_theta,
    start_theta_dot,
    input,
    output,
    coordinate,
    coordinate_rate
  };
  std::string name, units, description;
  Causality causality = Causality::output;
  Role role = Role::output;
  int index = -1;       ///< the runtime's input or output index (Role::input, Role::output)
  int coordinate = -1;  ///< the coordinate of start_theta, start_theta_dot, coordinate, its rate
  bool has_start = false;
  double start = 0.0;
};

struct Layout {
  std::vector<Variable> variables;       ///< value reference = position
  std::vector<std::string> coordinates;  ///< the rigid coordinates' names
  std::vector<bool> free;                ///< per coordinate: free (else imposed)
  bool imposed = true;  ///< a coordinate is imposed: its inputs are its motion at each step's end
  double h = 0.0, rho_inf = 0.0;  ///< the database's defaults
  double stop_time = 0.0;         ///< the input's end time, for <DefaultExperiment>
  int n_outputs = 0;
};

/// The FMU's variables for the database open in rt. @throws gmp::Error if the stored input cannot
/// be read (then the database is not one gmp-build wrote).
Layout layout(gmp_runtime* rt, const std::string& db_path);

/// The instantiation token: a digest of the database's bytes in the form of a GUID, so that an FMU
/// whose database was replaced refuses to instantiate. @throws gmp::Error if the file cannot be read.
std::string instantiation_token(const std::string& db_path);

}  // namespace gmp::fmu
