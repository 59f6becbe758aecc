// The table of malformed input files, shared by the parser's tests (tests/common/test_input.cpp)
// and the executables' (tests/reference/test_fom.cpp): each row breaks one thing in the valid
// default input inputs/slider_beam_1eig_1static.toml (a mechanism).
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
    {"control_character", "length = 0.53", "length = 0.53 # \x01", "control character",
     "length = 0.53 # "},
    {"string_for_integer", "elements = 30", "elements = \"30\"", "bodies.beam.elements",
     "elements ="},
    {"real_for_integer", "elements = 30", "elements = 30.0", "bodies.beam.elements", "elements ="},
    {"zero_elements", "elements = 30", "elements = 0", "bodies.beam.elements", "elements ="},
    {"negative_length", "length = 0.53", "length = -0.53", "bodies.beam.length", "length ="},
    {"zero_area", "area = 4.53e-4", "area = 0.0", "bodies.beam.area", "area ="},
    {"string_inertia", "inertia = 1.427e-8", "inertia = \"big\"", "bodies.beam.inertia",
     "inertia ="},
    {"nan_density", "density = 7800.0", "density = nan", "bodies.beam.density", "density ="},
    {"zero_modulus", "youngs_modulus = 210e9", "youngs_modulus = 0", "bodies.beam.youngs_modulus",
     "youngs_modulus ="},
    {"unknown_formulation", "formulation = \"linear\"", "formulation = \"lineal\"",
     "bodies.beam.formulation", "formulation ="},
    {"unknown_key", "elements = 30", "elements = 30\nlenght = 0.5", "bodies.beam.lenght",
     "lenght ="},
    {"unknown_section", "[joints.slider]", "[joint.slider]", "joint", "[joint.slider]"},
    {"missing_key", "inertia = 1.427e-8       # m^4\n", "", "bodies.beam.inertia", "[bodies.beam]"},
    {"missing_section", "[integrator]\nrho_inf = 0.95\nstep = 2e-5\nt_end = 0.3\n", "",
     "[integrator]", nullptr},
    {"key_as_section", "[integrator]\nrho_inf = 0.95\nstep = 2e-5\nt_end = 0.3\n",
     "integrator = 1\n", "integrator", "integrator = 1"},
    {"unknown_joint_type", "type = \"sliding\"", "type = \"slide\"", "joints.slider.type",
     "type = \"slide\""},
    {"unknown_body_in_joint", "b = \"beam\"", "b = \"rod\"", "joints.slider.b", "b = \"rod\""},
    {"unknown_ground_point", "a = \"ground.guide\"", "a = \"ground.gate\"", "joints.slider.a",
     "a = \"ground.gate\""},
    {"unknown_coordinate_joint", "joint = \"slider\"", "joint = \"slidr\"",
     "coordinates.theta.joint", "joint = \"slidr\""},
    {"unknown_drive", "drive = \"imposed\"", "drive = \"pushed\"", "coordinates.theta.drive",
     "drive = \"pushed\""},
    {"unknown_motion_kind", "kind = \"harmonic\"", "kind = \"sine\"",
     "coordinates.theta.motion.kind", "kind = \"sine\""},
    {"string_motion_amplitude", "amplitude = 0.04", "amplitude = \"big\"",
     "coordinates.theta.motion.amplitude", "amplitude = \"big\""},
    {"unknown_load_type", "type = \"force\"", "type = \"push\"", "loads[0].type",
     "type = \"push\""},
    {"unknown_load_frame", "frame = \"beam.end\"", "frame = \"beam.tail\"", "loads[0].frame",
     "frame = \"beam.tail\""},
    {"inf_load_amplitude", "amplitude = 1.0,", "amplitude = inf,", "loads[0].history.amplitude",
     "amplitude = inf"},
    {"zero_load_duration", "duration = 0.2", "duration = 0.0", "loads[0].history.duration",
     "duration = 0.0"},
    {"unknown_output_kind", "kind = \"displacement\"", "kind = \"deflection\"", "outputs[0].kind",
     "kind = \"deflection\""},
    {"unknown_output_component", "component = \"y\"", "component = \"z\"", "outputs[0].component",
     "component = \"z\""},
    {"string_grid_points", "grid_points = 101", "grid_points = \"many\"", "reduction.grid_points",
     "grid_points ="},
    {"one_grid_point", "grid_points = 101", "grid_points = 1", "reduction.grid_points",
     "grid_points ="},
    {"real_grid_points", "grid_points = 101", "grid_points = 10.5", "reduction.grid_points",
     "grid_points ="},
    {"grid_points_above_the_limit", "grid_points = 101", "grid_points = 200000000",
     "reduction.grid_points", "grid_points ="},
    {"negative_eigenmodes", "eigenmodes = 1", "eigenmodes = -1", "reduction.eigenmodes",
     "eigenmodes ="},
    {"eigenmodes_above_the_database_limit", "eigenmodes = 1", "eigenmodes = 17",
     "reduction.eigenmodes", "eigenmodes ="},
    {"modes_above_the_database_limit", "eigenmodes = 1", "eigenmodes = 16", "reduction.eigenmodes",
     "eigenmodes ="},
    {"count_and_threshold", "grid_points = 101", "grid_points = 101\neigen_frequency_max = 900.0",
     "reduction.eigen_frequency_max", "eigen_frequency_max ="},
    {"negative_frequency_threshold", "eigenmodes = 1 ", "eigen_frequency_max = -5.0 ",
     "reduction.eigen_frequency_max", "eigen_frequency_max ="},
    {"unknown_static_load", "static_loads = [\"tip\"]", "static_loads = [\"root\"]",
     "reduction.static_loads", "static_loads ="},
    {"static_loads_not_array", "static_loads = [\"tip\"]", "static_loads = \"tip\"",
     "reduction.static_loads", "static_loads ="},
    {"range_reversed", "range = [0.15, 0.25]", "range = [0.25, 0.15]", "reduction.range",
     "range ="},
    {"periodic_two_points", "grid_points = 101", "grid_points = 2\nperiodic = true",
     "reduction.grid_points", "grid_points ="},
    {"grid_table_for_one_coordinate", "grid_points = 101",
     "grid_points = 101\ngrid = { theta = { grid_points = 3 } }", "reduction.grid", "grid ="},
    {"missing_t_end", "t_end = 0.3\n", "", "integrator.t_end", "[integrator]"},
    {"unknown_integrator_key", "rho_inf = 0.95", "rho_inf = 0.95\nrho = 0.9", "integrator.rho",
     "rho = 0.9"},
    {"rho_inf_above_one", "rho_inf = 0.95", "rho_inf = 1.5", "integrator.rho_inf", "rho_inf ="},
    {"rho_inf_negative", "rho_inf = 0.95", "rho_inf = -0.1", "integrator.rho_inf", "rho_inf ="},
    {"zero_step", "step = 2e-5", "step = 0.0", "integrator.step", "step ="},
    {"negative_step", "step = 2e-5", "step = -2e-5", "integrator.step", "step ="},
    {"zero_t_end", "t_end = 0.3", "t_end = 0", "integrator.t_end", "t_end ="},
};

/// Names the row in test listings (found by GoogleTest through argument-dependent lookup).
inline void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

}  // namespace gmp::test
