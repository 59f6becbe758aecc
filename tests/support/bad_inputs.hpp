// The table of malformed input files, shared by the parser's tests (tests/common/test_input.cpp)
// and the executables' (tests/reference/test_fom.cpp): each row breaks one thing in the valid
// default input inputs/slider_beam_1eig_1static.toml.
#pragma once

#include <ostream>

namespace gmp::test {

struct BadCase {
  const char* name;
  const char* find;     // text of the valid file to replace ...
  const char* replace;  // ... by this
  const char* key;      // the message must name this key
  const char* line_of;  // ... and the line holding this text (nullptr: no line to name)
};

// Each row breaks one thing in the valid default input.
inline const BadCase kBad[] = {
    {"syntax_error", "length = 0.53", "length = = 0.53", "length", "length = = 0.53"},
    {"invalid_utf8", "length = 0.53", "length = 0.53 # caf\xe9", "UTF-8", "length = 0.53 # caf"},
    {"control_character", "length = 0.53", "length = 0.53 # \x01", "control character", "length = 0.53 # "},
    {"string_for_integer", "elements = 30", "elements = \"30\"", "beam.elements", "elements ="},
    {"real_for_integer", "elements = 30", "elements = 30.0", "beam.elements", "elements ="},
    {"zero_elements", "elements = 30", "elements = 0", "beam.elements", "elements ="},
    {"negative_length", "length = 0.53", "length = -0.53", "beam.length", "length ="},
    {"zero_area", "area = 4.53e-4", "area = 0.0", "beam.area", "area ="},
    {"string_inertia", "inertia = 1.427e-8", "inertia = \"big\"", "beam.inertia", "inertia ="},
    {"nan_density", "density = 7800.0", "density = nan", "beam.density", "density ="},
    {"zero_modulus", "youngs_modulus = 210e9", "youngs_modulus = 0", "beam.youngs_modulus",
     "youngs_modulus ="},
    {"unknown_key", "elements = 30", "elements = 30\nlenght = 0.5", "beam.lenght", "lenght ="},
    {"unknown_section", "[slider]", "[slidr]", "slidr", "[slidr]"},
    {"missing_key", "inertia = 1.427e-8", "", "beam.inertia", "[beam]"},
    {"missing_section", "[load]                   # tip force F0 (1 - cos(pi t / rise_time)) / 2, then F0\ntype = \"smoothed_step\"\namplitude = 1.0          # N\nrise_time = 0.2          # s\n",
     "", "[load]", nullptr},
    {"key_as_section", "[integrator]\nrho_inf = 0.95\nstep = 2e-5              # s\nt_end = 0.3              # s\n",
     "integrator = 1\n", "integrator", "integrator = 1"},
    {"theta_min_above_max", "theta_min = 0.15", "theta_min = 0.3", "slider.theta_max", "theta_max ="},
    {"theta_min_outside_beam", "theta_min = 0.15", "theta_min = 0.0", "slider.theta_min",
     "theta_min ="},
    {"theta_max_outside_beam", "theta_max = 0.25", "theta_max = 0.6", "slider.theta_max",
     "theta_max ="},
    {"motion_leaves_range", "amplitude = 0.04", "amplitude = 0.06", "motion.mean", "mean ="},
    {"motion_type", "type = \"harmonic\"", "type = \"linear\"", "motion.type", "type = \"linear\""},
    {"negative_frequency", "frequency = 10.0", "frequency = -10.0", "motion.frequency",
     "frequency ="},
    {"load_type", "type = \"smoothed_step\"", "type = \"step\"", "load.type", "type = \"step\""},
    {"string_load_amplitude", "amplitude = 1.0 ", "amplitude = \"one\" ", "load.amplitude", "amplitude = \"one\""},
    {"inf_load_amplitude", "amplitude = 1.0 ", "amplitude = inf ", "load.amplitude", "amplitude = inf"},
    {"negative_motion_amplitude", "amplitude = 0.04", "amplitude = -0.04", "motion.amplitude", "amplitude = -0.04"},
    {"string_mean", "mean = 0.20", "mean = \"middle\"", "motion.mean", "mean = \"middle\""},
    {"missing_motion_type", "type = \"harmonic\"\n", "", "motion.type", "[motion]"},
    {"negative_frequency_threshold", "eigenmodes = 1 ", "eigen_frequency_max = -5.0 ", "reduction.eigen_frequency_max",
     "eigen_frequency_max ="},
    {"string_grid_points", "grid_points = 101", "grid_points = \"many\"", "reduction.grid_points", "grid_points ="},
    {"missing_t_end", "t_end = 0.3              # s\n", "", "integrator.t_end", "[integrator]"},
    {"unknown_integrator_key", "rho_inf = 0.95", "rho_inf = 0.95\nrho = 0.9", "integrator.rho", "rho = 0.9"},
    {"zero_rise_time", "rise_time = 0.2", "rise_time = 0.0", "load.rise_time", "rise_time ="},
    {"one_grid_point", "grid_points = 101", "grid_points = 1", "reduction.grid_points",
     "grid_points ="},
    {"real_grid_points", "grid_points = 101", "grid_points = 10.5", "reduction.grid_points",
     "grid_points ="},
    {"negative_eigenmodes", "eigenmodes = 1", "eigenmodes = -1", "reduction.eigenmodes",
     "eigenmodes ="},
    {"unknown_static_mode", "static_modes = [\"tip\"]", "static_modes = [\"root\"]",
     "reduction.static_modes", "static_modes ="},
    {"static_modes_not_array", "static_modes = [\"tip\"]", "static_modes = \"tip\"",
     "reduction.static_modes", "static_modes ="},
    {"empty_mode_set", "eigenmodes = 1           # eigenmodes of the loaded part\nstatic_modes = [\"tip\"]",
     "eigenmodes = 0\nstatic_modes = []", "reduction.static_modes", "static_modes ="},
    {"count_and_threshold", "grid_points = 101", "grid_points = 101\neigen_frequency_max = 900.0",
     "reduction.eigen_frequency_max", "eigen_frequency_max ="},
    {"eigenmodes_above_the_database_limit", "eigenmodes = 1", "eigenmodes = 17", "reduction.eigenmodes",
     "eigenmodes ="},
    {"modes_above_the_database_limit", "eigenmodes = 1", "eigenmodes = 16", "reduction.static_modes",
     "static_modes ="},
    {"elements_above_the_limit", "elements = 30", "elements = 20000000", "beam.elements", "elements ="},
    {"grid_points_above_the_limit", "grid_points = 101", "grid_points = 200000000", "reduction.grid_points",
     "grid_points ="},
    {"rho_inf_above_one", "rho_inf = 0.95", "rho_inf = 1.5", "integrator.rho_inf", "rho_inf ="},
    {"rho_inf_negative", "rho_inf = 0.95", "rho_inf = -0.1", "integrator.rho_inf", "rho_inf ="},
    {"zero_step", "step = 2e-5", "step = 0.0", "integrator.step", "step ="},
    {"negative_step", "step = 2e-5", "step = -2e-5", "integrator.step", "step ="},
    {"zero_t_end", "t_end = 0.3", "t_end = 0", "integrator.t_end", "t_end ="},
};


/// Names the row in test listings (found by GoogleTest through argument-dependent lookup).
inline void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

}  // namespace gmp::test
