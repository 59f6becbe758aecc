// The mechanism input file (TOML): schema, parser and checks. Every key is declared and checked in
// mechanism_input.cpp; a bad file raises gmp::InputError naming the file, the line, the key and
// what is accepted (toml_reader.hpp). The schema, by example (inputs/slider_crank.toml):
//
//   [model]        gravity = [0, -9.81]                       (optional)
//   [ground]       points = { O = [0, 0] }                    (optional)
//   [bodies.NAME]  type = "beam":       length, elements, youngs_modulus, density, area, inertia,
//                                       start = [x, y], angle
//                  type = "rigid":      mass, inertia (about the centre), centre = [x, y], angle,
//                                       points = { tip = [x, y] } (in the body frame)
//                  type = "point_mass": mass, position = [x, y]
//   [joints.NAME]  type = "revolute" | "prismatic" | "weld" | "sliding", a = FRAME, b = FRAME,
//                  axis (prismatic, sliding)
//   [coordinates.NAME]  joint, drive = "imposed" | "free", motion = { kind, ... },
//                  motor = { stall_torque, no_load_speed }, servo = { kp, kd } (tracks motion),
//                  spring_damper = { stiffness, damping, rest }
//   [[loads]]      name (default load1, load2, ...: the reduced model's input of its amplitude),
//                  type = "force" (force = [fx, fy]) | "moment" (moment), frame,
//                  history = { kind, ... } (a multiplier; default 1)
//   [force_elements.NAME]  type = "spring_damper", a = FRAME, b = FRAME, stiffness, damping,
//                  rest_length (default: the distance at t = 0)
//   [[outputs]]    name, kind = "coordinate" | "coordinate_rate" | "drive_torque" | "position" |
//                  "displacement" | "chord_deflection" | "rigid_chain_deviation" | "energy" (kinetic,
//                  strain, gravity and the coordinates' springs: Mechanism::energy), and its keys
//   [integrator]   rho_inf, step, t_end
//   [reduction]    (gmp-build) grid_points, eigenmodes (or eigen_frequency_max [Hz]: as many as lie
//                  below it somewhere on the grid), inertial_static_modes = true | false,
//                  static_loads = [names of [[loads]] or "gravity"] (a static mode per load),
//                  participation = "paths" (default: the lowest eigenmodes whose share of a unit
//                  impulse's energy along a load or an output reaches participation_min, default
//                  0.01) | "none" (the lowest eigenmodes),
//                  stress_stiffening = true (default) | false, prestress = "tangent" (default: the
//                  whole dK[u] with its consistent force) | "stress" (Kσ[u] alone) | "modal" (the
//                  prestress carried by the modal amplitudes: the strain energy's cubic and quartic
//                  terms in δ; needs inertial_static_modes, one coordinate),
//                  second_order_outputs = false (default) | true (½ δᵀ Y2 δ from modal derivatives),
//                  periodic = true (the grid covers [range[0], range[0] + 2π) and wraps; range[0]
//                  defaults to 0) or range = [min, max],
//                  basis = "gmp" (default) | "fixed" (the modes of the configuration at
//                  θ = reference, default the coordinate's initial value, carried by the bodies'
//                  rotations for the whole motion) | "frozen" (the same, not turned),
//                  load_stiffening = false (default) | true (the geometric stiffness of the
//                  external loads' prestress, gravity's included)
//   [reduction.grid.NAME]  (several rigid coordinates, one per coordinate) grid_points, range,
//                  periodic as above, or invariant = true (the coordinate turns the whole
//                  mechanism rigidly: 3 samples at its initial value and ±π/6; grid_points and
//                  range may stay, for invariant = false)
//
// FRAME strings are described in mechanism.hpp. Time functions (motion, history) take kind =
// "constant" | "harmonic" | "smoothed_step" | "speed_ramp_cosine" | "speed_ramp_cycloidal" |
// "rest_to_rest" with initial, amplitude, frequency, speed, duration as the kind needs.
#pragma once

#include <string>
#include <vector>

#include "common/mechanism/mechanism.hpp"

namespace gmp {

/// One table of the input file and the keys the parser accepts in it: the parser's own list, from
/// which it takes its checks and against which docs/input-reference.md is tested. `section` is the
/// table's path with NAME for a user's name ("bodies.NAME"; "" the file's top level;
/// "time_function" every motion = { ... } and history = { ... }); `variant` the value of its
/// type or kind key where the keys depend on it, else "".
struct InputTable {
  std::string section, variant;
  std::vector<std::string> keys;
};
/// Every table, in the order of the input reference.
const std::vector<InputTable>& input_tables();
/// The keys of one table; `variant` as in InputTable.
const std::vector<std::string>& input_keys(const std::string& section,
                                           const std::string& variant = "");
/// The keys of a table over all its variants (what may appear before the variant is known).
std::vector<std::string> input_keys_any(const std::string& section);

/// Reads and checks a mechanism file, after applying --set KEY=VALUE changes (`sets`).
/// @throws gmp::InputError naming file, line and key (or the --set option).
MechanismSpec read_mechanism(const std::string& path, const std::vector<std::string>& sets = {});

/// Parses and checks mechanism text; `name` stands for the file in messages. A slider-beam input
/// of the first format ([beam], [slider]) is refused with a message that names its replacement.
MechanismSpec parse_mechanism(const std::string& text, const std::string& name,
                              const std::vector<std::string>& sets = {});

}  // namespace gmp
