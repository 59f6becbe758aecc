// The model interface: what every layer (the full-order solver, the builder, the tests) asks of a
// flexible multibody model, and the only way they reach one.
//
// A model is a second-order index-3 DAE in the coordinates q (n of them):
//   M(q) q̈ + f(q) − Q(t, q, q̇) + Φ,qᵀ λ = 0,   Φ(q, t) = 0   (m constraints)
// with M the mass matrix, f the internal (elastic) forces, Q the applied generalized forces (loads,
// drives, force elements) and Φ the kinematic constraints. Everything is sparse: nothing of size
// n × n is ever dense. A model also names its outputs and says which of its coordinates are the
// rigid coordinates θ of GMP, each imposed (by a rheonomic constraint) or free.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace gmp {

/// A rigid coordinate θ of GMP.
struct RigidCoordinate {
  std::string name;
  int dof = -1;          ///< its index in q, or -1 when θ is a time function outside q
  bool imposed = false;  ///< θ(t) is imposed by a drive constraint (else it is free)
  int drive_row = -1;    ///< for imposed coordinates in q: the row of Φ that imposes it
  /// Values of θ at which the model's matrices at ρ(θ) are not smooth in θ, sorted (a sliding
  /// joint's guide at one of the beam's element nodes): the reduced quantities have kinks there,
  /// which gmp-build can keep sharp by a break in the grid (--split-nodes).
  std::vector<double> breaks;
};

/// A named output and what it depends on: the reduced model of GMP linearizes configuration
/// outputs about ρ(θ) and forms the others from the rigid coordinates and their equation.
struct OutputInfo {
  enum class Depends { configuration, coordinate, coordinate_rate, drive_torque, time, energy };
  std::string name;
  Depends depends = Depends::configuration;
  int coordinate =
      -1;  ///< coordinate, coordinate_rate, drive_torque: the index in rigid_coordinates()
  std::string units;  ///< SI, e.g. "m", "rad", "N m"
};

/// An external load: its generalized force is an amplitude a(t) times f(q). GMP projects f at the
/// rigid configuration and the runtime takes a time-varying amplitude as a named input.
struct LoadInfo {
  std::string name;
  bool constant = false;  ///< amplitude 1 at all times (gravity), not an input
};

class Model {
 public:
  using Vector = Eigen::VectorXd;
  using Sparse = Eigen::SparseMatrix<double>;
  virtual ~Model() = default;

  virtual int n_dof() const = 0;
  virtual int n_constraints() const = 0;

  // --- Inertia, internal forces, applied forces -------------------------------------------
  /// M(q), n × n.
  virtual void mass(double t, const Vector& q, Sparse& M) const = 0;
  /// f(q), the internal (elastic) forces; `abs_terms` (when not null) receives the sum of the
  /// absolute values of what f sums, for the round-off scale of the residual.
  virtual void internal_force(const Vector& q, Vector& f, Vector* abs_terms = nullptr) const = 0;
  /// ∂f/∂q, n × n.
  virtual void stiffness(const Vector& q, Sparse& K) const = 0;
  /// dK = d/dε (∂f/∂q)(q + ε dq) at ε = 0, n × n: how the tangent stiffness turns with the
  /// configuration (GMP's mode sensitivities need it along ρ,θ). The default refuses: a model
  /// that GMP reduces must give it exactly.
  virtual void stiffness_derivative(const Vector& q, const Vector& dq, Sparse& dK) const;
  /// The geometric stiffness of the stress increment that dq causes at q, n × n: the part of
  /// stiffness_derivative that comes from the change of the stresses alone (for strain measures
  /// ε(q) with stress resultants N = D ε: Σ (D ∂ε/∂q·dq) ∂²ε/∂q²). GMP's stress stiffening
  /// needs it for the prestress of the rigid motion's inertial loads. The default refuses.
  virtual void geometric_stiffness(const Vector& q, const Vector& dq, Sparse& Kg) const;
  /// Q(t, q, q̇), the applied generalized forces.
  virtual void applied_force(double t, const Vector& q, const Vector& v, Vector& Q) const = 0;
  /// The external loads within Q (gravity, point forces and moments): Q = Σ_k a_k(t) f_k(q) + the
  /// force elements. The default: none.
  virtual std::vector<LoadInfo> load_info() const { return {}; }
  /// f_k(q), load k's generalized force at unit amplitude. The default refuses.
  virtual void load_force(int k, const Vector& q, Vector& f) const;
  /// df = ∂f_k/∂q dq, how load k's generalized force turns with the configuration (GMP's static
  /// modes for a load need it along ρ,θ; zero for gravity and forces fixed in the world). The
  /// default refuses.
  virtual void load_force_derivative(int k, const Vector& q, const Vector& dq, Vector& df) const;
  /// −∂Q/∂q (Kq) and −∂Q/∂q̇ (Cv), n × n each.
  virtual void applied_force_tangent(double t, const Vector& q, const Vector& v, Sparse& Kq,
                                     Sparse& Cv) const = 0;

  // --- Constraints ------------------------------------------------------------------------
  virtual void constraints(double t, const Vector& q, Vector& phi) const = 0;
  /// Φ,q (m × n).
  virtual void constraint_jacobian(double t, const Vector& q, Sparse& B) const = 0;
  /// Adds ∂(Φ,qᵀλ)/∂q to S (constraints nonlinear in q). The default adds nothing.
  virtual void add_constraint_hessian(double /*t*/, const Vector& /*q*/, const Vector& /*lambda*/,
                                      Sparse& /*S*/) const {}
  /// c with d²Φ/dt² = Φ,q q̈ + c(q, q̇, t).
  virtual void constraint_acceleration_terms(double t, const Vector& q, const Vector& v,
                                             Vector& c) const = 0;
  /// Φ,t, so that dΦ/dt = Φ,q q̇ + Φ,t (consistent initial velocities).
  virtual void constraint_rate(double t, const Vector& q, Vector& phi_t) const = 0;

  // --- What the layers read off --------------------------------------------------------
  virtual std::vector<RigidCoordinate> rigid_coordinates() const = 0;
  virtual std::vector<std::string> output_names() const = 0;
  /// What each output depends on, and its units. The default: every output a function of the
  /// configuration q, units unknown ("").
  virtual std::vector<OutputInfo> output_info() const;
  /// The outputs (output_names().size() of them) at a state, λ the constraint multipliers.
  virtual void outputs(double t, const Vector& q, const Vector& v, const Vector& lambda,
                       double* out) const = 0;
  /// The initial state; q0 and v0 satisfy the position and velocity constraints.
  virtual void initial_state(Vector& q0, Vector& v0) const = 0;

  // --- The rigid parametrization: GMP's rigid configuration ρ (paper Eqs. 7–9) -------------
  // Pose variables z: each body's rigid pose and each rigid coordinate. q = ρ(z) places every body
  // undeformed at its pose. A model without one (n_pose() = 0) cannot give ρ(θ).
  virtual int n_pose() const { return 0; }
  /// z of the initial state.
  virtual void initial_pose(Vector& z) const { z.resize(0); }
  /// q = ρ(z) and, when J is not null, ∂ρ/∂z (n × n_pose).
  virtual void rigid_map(const Vector& /*z*/, Vector& q, Sparse* /*J*/) const { q.resize(0); }
  /// Σ_ij ∂²ρ/∂z_i∂z_j a_i a_j.
  virtual void rigid_map_second(const Vector& /*z*/, const Vector& /*a*/, Vector& out) const {
    out.resize(0);
  }
  /// The index in z of each rigid coordinate, in the order of rigid_coordinates().
  virtual std::vector<int> coordinate_poses() const { return {}; }
  /// Carries the displacement fields U (n × k) given on the rigid configuration at poses z_from to
  /// the one at poses z_to, each body turned by the change of its pose angle (what a body-level,
  /// floating-frame reduction does with modes computed once), into `out`; with dz_to (a rate of
  /// z_to) the rate of the result into `dout`. The default refuses.
  virtual void transport(const Vector& z_from, const Vector& z_to, const Vector& dz_to,
                         const Eigen::MatrixXd& U, Eigen::MatrixXd& out,
                         Eigen::MatrixXd& dout) const;

  // --- Composed from the above (what the time integrators use); a model may override them
  // --- with faster equivalents, never with anything else.
  /// r = M q̈ + f − Q, without the constraint forces.
  virtual void residual(double t, const Vector& q, const Vector& v, const Vector& a,
                        Vector& r) const;
  /// S = β' M + γ' (−∂Q/∂q̇) + ∂f/∂q − ∂Q/∂q, without the constraint forces.
  virtual void iteration_matrix(double t, const Vector& q, const Vector& v, const Vector& a,
                                double beta_p, double gamma_p, Sparse& S) const;
  /// The size of the terms the residual sums before they cancel, ‖ |M||q̈| + |f terms| + |Q| ‖∞,
  /// which sets its round-off floor.
  virtual double force_scale(double t, const Vector& q, const Vector& v, const Vector& a) const;
};

}  // namespace gmp
