// What the C interface (gmp_runtime.cpp) asks of a reduced model: one interface, two engines.
// Simulator (runtime/simulator.hpp) steps a database of one rigid coordinate, imposed or free,
// with its fixed-size kernels; TensorSimulator (runtime/tensor_simulator.hpp), the one core, steps
// a database of any number of coordinates, imposed or free, on their tensor grid, with the kernels
// of runtime/kernels/. Neither allocates or throws in a step.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "gmp_status.h"
#include "runtime/database.hpp"

namespace gmp::rt {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, GMP_MAX_MODES,
                          GMP_MAX_MODES>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, GMP_MAX_MODES, 1>;

class Engine {
 public:
  virtual ~Engine() = default;

  virtual const Database& database() const = 0;
  virtual double step_size() const = 0;
  virtual double rho_inf() const = 0;
  virtual double time() const = 0;
  virtual int n_modes() const = 0;
  virtual const Vec& delta() const = 0;
  virtual const Vec& delta_dot() const = 0;
  virtual int last_iterations() const = 0;
  /// Whether a reset has given the engine a state.
  virtual bool started() const = 0;
  /// Whether every rigid coordinate is imposed.
  virtual bool imposed() const = 0;
  /// Every rigid coordinate and its rate, into theta[s] and theta_dot[s].
  virtual void coordinates(double* theta, double* theta_dot) const = 0;
  /// The range of coordinate i that the database covers (an invariant coordinate: all of it).
  virtual void coordinate_range(int i, double* lo, double* hi) const = 0;
  /// The named inputs (common/database_schema.hpp, input_names).
  virtual const std::vector<std::string>& input_names() const = 0;

  /// The following return GMP_OK or a status with message(); on failure the state is unchanged.
  /// The one-coordinate calls of the C interface (gmp_reset, gmp_set_inputs, gmp_get_coordinate)
  /// are wrappers over these in gmp_runtime.cpp: an engine has one way to start and one to set
  /// inputs, whatever its number of coordinates.
  /// The state at t0 from the inputs set so far (every imposed coordinate's NAME, NAME_dot,
  /// NAME_ddot), at rest in the modes.
  virtual gmp_status reset_from_inputs(double t0) = 0;
  /// The state at t0 with every free coordinate i at theta[i], theta_dot[i] and every imposed one at
  /// its inputs (set first), at rest in the modes. @pre theta, theta_dot have s values.
  virtual gmp_status reset_coordinates(double t0, const double* theta, const double* theta_dot) = 0;
  /// Input k (0 ≤ k < input_names().size()) for the next step.
  virtual gmp_status set_input(int k, double value) = 0;
  virtual gmp_status step() = 0;
  /// Every input, one step, every output. @pre inputs has input_names().size() values, outputs n_out.
  virtual gmp_status step_io(const double* inputs, double* outputs) = 0;
  virtual gmp_status set_integrator(double h, double rho_inf) = 0;
  virtual gmp_status set_fixed_iterations(int n) = 0;
  /// The host force's gradient on free coordinate i: its NAME_force taken in a step as
  /// F − k (θ − θ_n) − c (θ̇ − θ̇_n), about the state at the step's start (k, c ≥ 0).
  virtual gmp_status set_force_gradient(int i, double k, double c) = 0;
  virtual void set_fixed_size(bool on) = 0;
  virtual void outputs(double* out) = 0;
  /// Reads Ψ from the database's file and tables it, once (I/O and allocation: a set-up call, as
  /// the constructor; the state is kept). @throws Failure (GMP_ERR_FORMAT if the file has none).
  virtual void load_dofs() = 0;
  /// q[n_dof] = Ψ(θ) δ of the current state. @pre has_psi().
  virtual void dofs(double* q) = 0;
  /// Whether load_dofs has read Ψ.
  virtual bool has_psi() const = 0;
  virtual const char* message() const = 0;
  virtual void set_message(const char* m) = 0;
};

}  // namespace gmp::rt
