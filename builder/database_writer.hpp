// Writes the GMP database (common/database_schema.hpp) collectively from all ranks with parallel
// HDF5: one file, each writing rank its own hyperslab of contiguous grid points, collective
// metadata and transfers (the pattern of libROM's HDFDatabaseMPIO).
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "builder/mechanism_point.hpp"
#include "common/coordinate_law.hpp"
#include "common/scenario.hpp"

namespace gmp {

/// The root attributes of a database.
struct DatabaseHeader {
  std::string input_text, mode_set;
  int n_dof = 0, n_modes = 0, n_out = 1, n_freq = 0, n_points = 0;
  int ranks = 1, ranks_per_point = 1;
  bool write_psi = true;  ///< /modes/psi and /modes/psi_theta
  double build_seconds = 0.0;
};

/// One rigid coordinate of a database: /theta's attributes (one coordinate) or /axes/NAME's.
struct CoordinateHeader {
  std::string name, units;
  bool imposed = true, periodic = false, invariant = false;
  double period = 0.0, range_min = 0.0, range_max = 0.0;
  CoordinateLaw law;           ///< a free coordinate's force elements
  std::vector<double> values;  ///< its axis (several coordinates: /axes/NAME)
};

/// Database v2 (a mechanism): the root attributes, the rigid coordinates, the outputs and the loads.
struct MechanismHeader {
  DatabaseHeader base;                        ///< n_out is the number of outputs
  std::vector<CoordinateHeader> coordinates;  ///< s of them
  std::vector<OutputInfo> outputs;
  double step = 0.0, rho_inf = 0.0;
  bool stress_stiffening =
      false;                     ///< /reduced/Kg1 and Kg2 hold the geometric stiffness (else zeros)
  bool modal_prestress = false;  ///< /reduced/K3 and K4 (the records' K3, K4): prestress = "modal"
  std::vector<LoadInfo> loads;   ///< the external loads (/loads), Model::load_info
  std::vector<std::string> mode_kinds;  ///< what each mode is (/modes attribute kinds)
  bool second_order_outputs = false;    ///< /outputs/Y2 (the records' Y2)
  bool load_stiffening = false;         ///< /loads/K (the records' load_K)
  Scenario scenario;                    ///< /scenario: the input's, as the model resolves it
};

/// Collective on `comm`. Ranks with `writes` = true contribute `records` for the grid rows
/// `rows` (increasing; contiguous runs become one hyperslab each); the others join with an empty
/// selection (common/database_schema.hpp, version 2).
/// @throws gmp::Error on any HDF5 failure (the caller removes the file).
void write_mechanism_database(MPI_Comm comm, const std::string& path, const MechanismHeader& header,
                              const std::vector<int>& rows,
                              const std::vector<MechanismRecord>& records, bool writes);

}  // namespace gmp
