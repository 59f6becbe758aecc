// The input file: its schema, its parser (toml11) and its checks.
//
// Every key of the file is declared here and checked in input.cpp; a bad file raises
// gmp::InputError whose message names the file, the line and the key, e.g.
//   inputs/x.toml:31: reduction.grid_points: must be an integer >= 2, got 1
// Unknown keys and sections are errors too (they are usually typos).
#pragma once

#include <string>
#include <vector>

#include "common/beam_model.hpp"
#include "common/scenario.hpp"

namespace gmp {

struct ReductionInput {
  int eigenmodes = -1;               ///< number of loaded-part eigenmodes; -1 when a threshold is used
  double eigen_frequency_max = 0.0;  ///< [Hz] keep all loaded-part modes below this; 0 when unused
  std::vector<std::string> static_modes;  ///< static constraint modes, by loaded DOF name ("tip")
  int grid_points = 0;               ///< points of the uniform θ grid of the database
};

struct IntegratorInput {
  double rho_inf = 0.0;  ///< generalized-α spectral radius at infinite frequency
  double step = 0.0;     ///< fixed time step h [s]
  double t_end = 0.0;    ///< end of the simulated interval [s]
};

struct Input {
  std::string path;  ///< where the input was read from (for messages)
  std::string text;  ///< the full text of the file, with any --set changes (stored in the database)
  BeamProperties beam;
  double theta_min = 0.0, theta_max = 0.0;  ///< database range of θ [m]
  HarmonicMotion motion;
  SmoothedStepLoad load;
  ReductionInput reduction;
  IntegratorInput integrator;
};

/// Reads and checks an input file, after applying --set KEY=VALUE changes (`sets`, see
/// toml_reader.hpp). @throws gmp::InputError naming file, line and key (or the --set option).
Input read_input(const std::string& path, const std::vector<std::string>& sets = {});

/// Parses and checks input text; `name` stands for the file in messages (e.g. a database path).
Input parse_input(const std::string& text, const std::string& name, const std::vector<std::string>& sets = {});

/// Names accepted in [reduction] static_modes.
const std::vector<std::string>& static_mode_names();

}  // namespace gmp
