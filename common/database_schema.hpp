// The GMP database: dataset and attribute names, shapes and version, defined once for the builder
// (which writes it with parallel HDF5) and the runtime (which reads it with serial HDF5). Every
// dataset, its shape, units and the minor version that added it are in docs/database-format.md;
// the equations the tables enter are in docs/theory.md. A change to the format adds a minor
// version here (kVersionMinor and the history below), in the writer, in the loader's branches and
// in the documentation, and the test that reads a file of each supported version.
#pragma once

#include <string>
#include <vector>

namespace gmp::db {

inline constexpr const char* kFormat = "gmp-database";
/// The major version: a file of another major version is refused (version 1, the slider beam's
/// own format, with how to rebuild it).
inline constexpr int kVersion = 2;
/// The minor version this builder writes and the newest this runtime reads. Each minor version
/// adds to the one before; a reader of minor m reads every file of minor <= m.
///   0  one rigid coordinate: the mechanism's tables, named inputs, /outputs/dy0, Kg1 and Kg2
///   1  /reduced/prestress_force, and Kg1, Kg2 from the whole dK[u] (before: its stress part)
///   2  several rigid coordinates: root n_coordinates, /axes, the coordinate dimensions, the
///      outputs' attribute coordinates
///   3  /reduced/m2 (several coordinates: the θ equations of free ones)
///   4  /modes/psi_l1 (the Newton tolerance without reading Ψ)
///   5  /reduced/K3, /reduced/K4 (optional: prestress = "modal")
///   6  the root attribute version_minor (before it, the loader infers the minor version once from
///      what the file holds: infer_minor_version in runtime/database.cpp)
///   7  /scenario: the input's scenario as data (common/scenario.hpp), so that nothing parses the
///      input again to replay it
inline constexpr int kVersionMinor = 7;
/// Most modes (nδ) a database may hold: the runtime's fixed-capacity step is sized for it
/// (GMP_MAX_MODES in gmp_runtime.h, checked equal at compile time), and the input is refused
/// beyond it.
inline constexpr int kMaxModes = 16;

// Root attributes.
inline constexpr const char* kAttrFormat = "format";
inline constexpr const char* kAttrVersion = "version";
inline constexpr const char* kAttrVersionMinor = "version_minor";
inline constexpr const char* kAttrInput = "input";
inline constexpr const char* kAttrModeSet = "mode_set";
inline constexpr const char* kAttrNDof = "n_dof";
inline constexpr const char* kAttrNModes = "n_modes";
inline constexpr const char* kAttrRanks = "ranks";
inline constexpr const char* kAttrRanksPerPoint = "ranks_per_point";
inline constexpr const char* kAttrBuildSeconds = "build_seconds";
/// Attribute on every dataset: its units.
inline constexpr const char* kAttrUnits = "units";

inline constexpr const char* kAttrNOutputs = "n_outputs";
inline constexpr const char* kAttrStep = "step";
inline constexpr const char* kAttrRhoInf = "rho_inf";
inline constexpr const char* kAttrStressStiffening = "stress_stiffening";
// Attributes of /theta.
inline constexpr const char* kAttrName = "name";
inline constexpr const char* kAttrImposed = "imposed";
inline constexpr const char* kAttrPeriodic = "periodic";
inline constexpr const char* kAttrPeriod = "period";
inline constexpr const char* kAttrRangeMin = "range_min";
inline constexpr const char* kAttrRangeMax = "range_max";
// A free coordinate's force elements (attributes of /theta).
inline constexpr const char* kAttrMotor = "motor";
inline constexpr const char* kAttrStallTorque = "stall_torque";
inline constexpr const char* kAttrNoLoadSpeed = "no_load_speed";
inline constexpr const char* kAttrServo = "servo";
inline constexpr const char* kAttrKp = "kp";
inline constexpr const char* kAttrKd = "kd";
inline constexpr const char* kAttrSpring = "spring";
inline constexpr const char* kAttrStiffness = "stiffness";
inline constexpr const char* kAttrDamping = "damping";
inline constexpr const char* kAttrRest = "rest";
/// Root attribute: the number s of rigid coordinates (since minor version 2).
inline constexpr const char* kAttrNCoordinates = "n_coordinates";
/// Several coordinates: the group of their axes, /axes/NAME, and each axis's attribute invariant.
inline constexpr const char* kGroupAxes = "/axes";
inline constexpr const char* kAttrInvariant = "invariant";
/// Root attribute: the runtime's named inputs, one per line (input_names below).
inline constexpr const char* kAttrInputs = "inputs";

/// The named inputs of a database, in the runtime's order: an imposed coordinate NAME
/// takes NAME, NAME_dot, NAME_ddot; a free one NAME_force (the host's generalized force), and
/// NAME_ref, NAME_ref_dot when it has a servo. One definition for the writer and the runtime.
/// Then the amplitudes of the time-varying loads (/loads), by their names.
inline std::vector<std::string> input_names(const std::string& coordinate, bool imposed, bool servo,
                                            const std::vector<std::string>& load_inputs = {}) {
  std::vector<std::string> names;
  if (imposed)
    names = {coordinate, coordinate + "_dot", coordinate + "_ddot"};
  else if (servo)
    names = {coordinate + "_force", coordinate + "_ref", coordinate + "_ref_dot"};
  else
    names = {coordinate + "_force"};
  names.insert(names.end(), load_inputs.begin(), load_inputs.end());
  return names;
}

// Attributes of /outputs: one line per output.
inline constexpr const char* kAttrNames = "names";
inline constexpr const char* kAttrDepends = "depends";
/// /outputs: per output the coordinate it reads (coordinate, coordinate_rate, drive_torque), else
/// an empty line (since minor version 2).
inline constexpr const char* kAttrOutputCoordinates = "coordinates";

// Groups and datasets.
inline constexpr const char* kGroupReduced = "/reduced";
inline constexpr const char* kGroupModes = "/modes";
inline constexpr const char* kTheta = "/theta";
inline constexpr const char* kMass = "/reduced/M";
inline constexpr const char* kStiffness = "/reduced/K";
inline constexpr const char* kG1 = "/reduced/G1";
inline constexpr const char* kH = "/reduced/H";
inline constexpr const char* kPsi = "/modes/psi";
inline constexpr const char* kPsiTheta = "/modes/psi_theta";
inline constexpr const char* kPsiL1 = "/modes/psi_l1";
inline constexpr const char* kFrequency = "/modes/frequency_hz";
inline constexpr const char* kRotation = "/modes/rotation";
inline constexpr const char* kMac = "/modes/mac";
inline constexpr const char* kGroupOutputs = "/outputs";
inline constexpr const char* kG1Rigid = "/reduced/g1";
inline constexpr const char* kG2Rigid = "/reduced/g2";
inline constexpr const char* kM1 = "/reduced/m1";
inline constexpr const char* kM0 = "/reduced/m0";
inline constexpr const char* kM2 = "/reduced/m2";
inline constexpr const char* kDM0 = "/reduced/dm0";
inline constexpr const char* kKg1 = "/reduced/Kg1";
inline constexpr const char* kKg2 = "/reduced/Kg2";
inline constexpr const char* kPrestressForce = "/reduced/prestress_force";
inline constexpr const char* kK3 = "/reduced/K3";
inline constexpr const char* kK4 = "/reduced/K4";
inline constexpr const char* kY0 = "/outputs/y0";
inline constexpr const char* kY = "/outputs/Y";
inline constexpr const char* kDY0 = "/outputs/dy0";
inline constexpr const char* kY2 = "/outputs/Y2";
inline constexpr const char* kGroupLoads = "/loads";
inline constexpr const char* kLoadForce = "/loads/f";
inline constexpr const char* kLoadTau = "/loads/tau";
inline constexpr const char* kLoadTauDelta = "/loads/tau_delta";
inline constexpr const char* kLoadStiffness = "/loads/K";
/// Attribute of /loads: one 1/0 per line, whether load k is constant (gravity: amplitude 1, not an input).
inline constexpr const char* kAttrConstant = "constant";
inline constexpr const char* kAttrKinds = "kinds";

// The scenario (since minor version 7): /scenario with the attribute t_end;
// /scenario/coordinates (attribute names, one per line, in the coordinates' order) with a group
// per coordinate, attributes start and start_rate, and a subgroup motion if it has one;
// /scenario/loads (attribute names, the loads' inputs) with a group per load and its subgroup
// history. A time function's group: the attribute kind (TimeFunction::kind_names) and the
// doubles initial, amplitude, frequency, speed, duration.
inline constexpr const char* kGroupScenario = "/scenario";
inline constexpr const char* kGroupScenarioCoordinates = "/scenario/coordinates";
inline constexpr const char* kGroupScenarioLoads = "/scenario/loads";
inline constexpr const char* kAttrTEnd = "t_end";
inline constexpr const char* kAttrStart = "start";
inline constexpr const char* kAttrStartRate = "start_rate";
inline constexpr const char* kAttrKind = "kind";
inline constexpr const char* kMotion = "motion";
inline constexpr const char* kHistory = "history";
inline constexpr const char* kFunctionParameters[] = {"initial", "amplitude", "frequency", "speed",
                                                      "duration"};  ///< /modes: what each mode is

}  // namespace gmp::db
