// Reading and validating a GMP database (common/database_schema.hpp) with serial HDF5.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "gmp_runtime.h"

namespace gmp::rt {

/// A failure with the C API's status code and a message naming the file and the dataset.
class Failure : public std::runtime_error {
 public:
  Failure(gmp_status status, const std::string& what) : std::runtime_error(what), status_(status) {}
  gmp_status status() const { return status_; }

 private:
  gmp_status status_;
};

/// The database in memory. Per-point arrays are row-major with the grid index first.
struct Database {
  std::string path, input_text, mode_set;
  int n_points = 0, n_modes = 0, n_dof = 0, n_out = 0;
  std::vector<double> theta;
  std::vector<double> M, K, G1, H;  ///< [N × nδ × nδ]
  std::vector<double> load;         ///< [N × nδ]
  std::vector<double> output;       ///< [N × n_out × nδ]
  std::vector<double> psi;          ///< [N × n × nδ], empty if the database has none
};

/// Reads and validates: format and version, shapes against each other, finite values, a strictly
/// increasing grid, Mr symmetric positive definite at every point.
/// @throws Failure (GMP_ERR_FILE or GMP_ERR_FORMAT) naming the dataset.
Database load_database(const std::string& path);

}  // namespace gmp::rt
