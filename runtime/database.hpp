// Reading and validating a GMP database (common/database_schema.hpp) with serial HDF5.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "common/coordinate_law.hpp"
#include "common/scenario.hpp"
#include "gmp_status.h"

namespace gmp::rt {

/// A failure with the C API's status code and a message naming the file and the dataset.
class Failure : public std::runtime_error {
 public:
  Failure(gmp_status status, const std::string& what) : std::runtime_error(what), status_(status) {}
  gmp_status status() const { return status_; }

 private:
  gmp_status status_;
};

/// One rigid coordinate: /axes/NAME of a database with several, /theta of a database with one.
struct CoordinateAxis {
  std::string name, units;
  std::vector<double> values;  ///< the axis (an invariant coordinate: its 3 samples)
  bool imposed = true, periodic = false, invariant = false;
  double period = 0.0;
  CoordinateLaw law;
};

/// The database in memory (version 2.m, m ≤ db::kVersionMinor). Per-point arrays are row-major with the grid index first,
/// then (several coordinates) the coordinate dimensions of common/database_schema.hpp.
struct Database {
  std::string path, input_text, mode_set;
  /// The file as opened (device, inode, size, modification time in ns): read_psi reads Ψ later, from
  /// the same file only.
  struct FileStamp {
    unsigned long long device = 0, inode = 0, size = 0;
    long long mtime_ns = 0;
    bool operator==(const FileStamp& o) const {
      return device == o.device && inode == o.inode && size == o.size && mtime_ns == o.mtime_ns;
    }
  } stamp;
  int version = 2;
  int version_minor = 0;  ///< database_schema.hpp: kVersionMinor and its history
  int n_points = 0, n_modes = 0, n_dof = 0, n_out = 0;
  std::vector<double> theta;
  std::vector<double> M, K, G1, H;  ///< [N × nδ × nδ]
  std::vector<double> output;       ///< [N × n_out × nδ]: Y
  bool has_psi = false;             ///< the file holds /modes/psi (read by read_psi, on request)
  std::vector<double>
      psi_l1;  ///< [N × nδ]: Σ_k |Ψ_kj| (the Newton tolerance's weights); empty without Ψ
  std::vector<double> g1, g2, m1;  ///< [N × nδ]
  std::vector<double> Kg1, Kg2;  ///< [N × nδ × nδ]: stress stiffening per unit θ̈ and θ̇²
  std::vector<double>
      prestress_force;  ///< [N × 3 × nδ]: p11, p12, p22 per unit θ̈², θ̈θ̇², θ̇⁴ (zero if absent)
  std::vector<double> K3, K4;  ///< [N × nδ³], [N × nδ⁴]: the modal prestress (empty if absent)
  std::vector<double> m0, dm0;  ///< [N]
  std::vector<double> m2;       ///< [N × s × P × nδ] (several coordinates; empty if absent)
  std::vector<double> y0;       ///< [N × n_out]
  std::vector<double> dy0;      ///< [N × n_out], dy0/dθ; empty if the database has none
  std::vector<double> Y2;  ///< [N × n_out × nδ × nδ], the outputs' Hessians in δ; empty if none
  // The external loads (/loads; none: empty): names, constant (gravity: amplitude 1, not an input).
  std::vector<std::string> load_names;
  std::vector<int> load_constant;
  std::vector<double> load_f, load_tau_delta;  ///< [N × n_l × nδ]: Ψᵀ f_k, Ψ,θᵀ f_k
  std::vector<double> load_tau;                ///< [N × n_l]: ρ,θᵀ f_k
  std::vector<double>
      load_K;  ///< [N × n_l × nδ × nδ]: Ψᵀ Kσ[u_k] Ψ (load stiffening); empty if absent
  std::vector<std::string> output_names, output_units, output_depends;
  std::vector<std::string>
      output_coordinates;  ///< per output its coordinate's name, or "" (empty if absent)
  /// s, the rigid coordinates, and axes describing each (one axis for one coordinate); with
  /// several, theta is [N × s] (the one-coordinate fields below then hold the first coordinate's)
  int n_coordinates = 1;
  std::vector<CoordinateAxis> axes;
  std::string coordinate, coordinate_units;
  bool imposed = true, periodic = false;
  CoordinateLaw law;  ///< a free coordinate's force elements
  double period = 0.0, step = 0.0, rho_inf = 0.0;
  /// The scenario it was built for (/scenario, since 2.7; before, none: has_scenario false).
  bool has_scenario = false;
  Scenario scenario;
};

/// Reads and validates: format and version, shapes against each other, finite values, a strictly
/// increasing grid, Mr symmetric positive definite at every point. Everything but Ψ (read_psi).
/// @throws Failure (GMP_ERR_FILE or GMP_ERR_FORMAT) naming the dataset.
Database load_database(const std::string& path);

/// Each of the database's inputs (db::input_names order) as a source in its scenario.
std::vector<Scenario::Source> scenario_sources(const Database& d);

/// Ψ of a database that load_database read, from its file: [N × n × nδ], finite.
/// @throws Failure (GMP_ERR_FILE, or GMP_ERR_FORMAT without /modes/psi or with another shape).
std::vector<double> read_psi(const Database& db);

}  // namespace gmp::rt
