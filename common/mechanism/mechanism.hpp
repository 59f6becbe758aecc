// A planar flexible mechanism as a Model: flexible beams (ANCF, large rotations), rigid bodies and
// point masses, joined by revolute, prismatic, weld and sliding joints, with rigid coordinates
// (joint angles and slides) that are imposed or free, drives and force elements on them, loads,
// and named outputs. Described by a MechanismSpec (read from TOML by mechanism_input.hpp).
//
// Coordinates q: every body's own coordinates (a beam's nodal positions and tangents, a rigid
// body's centre of mass and angle, a point mass's position), then one DOF per rigid coordinate θ
// (massless; a joint's constraint ties it to the bodies). An imposed θ adds the drive constraint
// θ − θ_ref(t) = 0, whose multiplier is the drive's torque (or force) with the sign reversed.
//
// Frames: a joint, a load or an output attaches to a point of a body, written "body.point":
// "ground" (the origin) or "ground.NAME" (a point listed in [ground]), a rigid body's "body"
// (its centre) or "body.NAME" (a point listed in the body), a point mass's "body", a beam's
// "beam.start", "beam.end", "beam.mid" or "beam@S" (arc length S in metres). A frame of a rigid
// body or a beam has an angle (the body's angle, the beam's tangent angle); a point mass's has not.
//
// Joints (between frames a and b):
//   revolute: positions coincide; coordinate: θ = angle(b) − angle(a).
//   prismatic: b stays on the line through a along angle(a) + axis; if both frames have an angle,
//              their relative angle is locked; coordinate: θ = the slide along the axis.
//   weld: positions coincide and the relative angle stays as at t = 0.
//   sliding (the paper's slider): a guide at frame a through which beam b slides, its tangent along
//              angle(a) + axis; coordinate (required): θ = the arc length of b at the guide.
// Force elements: on a coordinate (motor, servo, spring-damper, see CoordinateSpec) or a linear
// spring-damper between two frames (ForceElementSpec).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/beam_model.hpp"
#include "common/coordinate_law.hpp"
#include "common/mechanism/ancf_beam.hpp"
#include "common/model.hpp"
#include "common/scenario.hpp"
#include "common/time_function.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

using Point2 = std::array<double, 2>;

struct BodySpec {
  enum class Type { beam, rigid, point_mass };
  /// ancf: large rotations (ancf_beam.hpp). linear: small lateral deflection w(s) of the straight
  /// reference line (Euler–Bernoulli, beam_model.hpp: DOFs w and le w' per node) plus a rigid
  /// translation u along it: r(s) = start + (s + u) e + w(s) n. The slider beam's model.
  enum class Formulation { ancf, linear };
  std::string name;
  Type type = Type::beam;
  // beam
  Formulation formulation = Formulation::ancf;
  BeamSection section;
  BeamProperties material;  ///< the same beam as given (E, ρ, A, I), for the linear formulation
  Point2 start{0, 0};
  double angle = 0.0;  ///< beam: direction from start; rigid: the body's angle at t = 0 [rad]
  // rigid body and point mass
  double mass = 0.0, inertia = 0.0;      ///< [kg], about the centre [kg m²]
  Point2 centre{0, 0};                   ///< rigid: centre of mass; point mass: position
  std::map<std::string, Point2> points;  ///< rigid: named points in the body frame
};

struct JointSpec {
  enum class Type { revolute, prismatic, weld, sliding };
  std::string name;
  Type type = Type::revolute;
  std::string a, b;   ///< frames
  double axis = 0.0;  ///< prismatic and sliding: the axis angle relative to frame a [rad]
};

/// A rigid coordinate; its force elements (free coordinates) are the CoordinateLaw it extends.
struct CoordinateSpec : CoordinateLaw {
  enum class Drive { imposed, free };
  std::string name, joint;
  Drive drive = Drive::free;
  TimeFunction motion;              ///< imposed: θ(t); servo: the reference profile
  bool motion_has_initial = false;  ///< else motion.initial is θ at t = 0 from the geometry
};

struct LoadSpec {
  enum class Type { force, moment };
  std::string name;  ///< the runtime's input of its amplitude (default load1, load2, ...)
  Type type = Type::force;
  std::string frame;
  Point2 force{0, 0};    ///< world components [N]
  double moment = 0.0;   ///< [N m]
  TimeFunction history;  ///< multiplies the force or moment (constant 1 by default)
};

/// A linear spring-damper between two frames: force N = k (ℓ − ℓ0) + c ℓ̇ along the line a → b,
/// pulling the points together when N > 0 (ℓ the distance, ℓ0 its rest length).
struct ForceElementSpec {
  std::string name, a, b;
  double stiffness = 0.0, damping = 0.0;  ///< [N/m], [N s/m]
  double rest_length = -1.0;              ///< [m]; < 0: the distance at t = 0
};

struct OutputSpec {
  enum class Kind {
    time,
    coordinate,
    coordinate_rate,
    drive_torque,
    position,
    displacement,
    chord_deflection,
    rigid_chain_deviation,
    energy
  };
  std::string name;
  Kind kind = Kind::coordinate;
  std::string coordinate;  ///< coordinate, coordinate_rate, drive_torque
  std::string point;       ///< position, displacement, chord_deflection, rigid_chain_deviation
  int component = 0;       ///< 0: x, 1: y
  std::string frame;       ///< position, displacement: express in this frame (default: world)
  std::string rotor;       ///< ... or in the rotor frame of this coordinate's joint
  std::string chord_from, chord_to;  ///< chord_deflection
  Point2 origin{0, 0};               ///< rigid_chain_deviation
  std::vector<std::string> chain;    ///< rigid_chain_deviation: coordinates, summed angles
  std::vector<double> lengths;       ///< rigid_chain_deviation: link lengths
};

/// The grid of one rigid coordinate in gmp-build ([reduction] for one coordinate, [reduction.grid.NAME]
/// for each of several).
struct AxisSpec {
  std::string coordinate;  ///< its name
  int grid_points = 0;     ///< uniform points (an invariant axis: the 3 samples)
  bool periodic = false;   ///< the points cover one period [range[0], range[0] + 2π) and wrap
  /// The coordinate moves the whole mechanism rigidly (a ground pivot): every reduced matrix is the
  /// same at every value and the rest is a first harmonic in it, so 3 samples, at the initial value
  /// and ±π/6 from it, hold it exactly; gmp-build checks the matrices agree.
  bool invariant = false;
  double range[2] = {0.0, 0.0};  ///< [rad or m] (an invariant axis: the samples' extremes)
};

/// How gmp-build reduces the mechanism (GMP over its rigid coordinates).
struct ReductionSpec {
  bool present = false;  ///< the input has a [reduction] section
  int grid_points = 0;   ///< points of the θ grid
  int eigenmodes = 0;    ///< lowest constrained eigenmodes kept
  /// > 0: the paper's threshold rule instead of a count [Hz]: gmp-build keeps as many eigenmodes
  /// as lie below it at any point of the first grid (eigenmodes is then 0 here)
  double eigen_frequency_max = 0.0;
  bool inertial_static_modes = false;  ///< + the static deflections under a unit θ̈ and θ̇²
  /// + the static deflections under these loads at unit amplitude (the paper's static modes):
  /// names of [[loads]], or "gravity"
  std::vector<std::string> static_loads;
  /// The modes in all: the eigenmodes, 2 inertial static modes when asked, one per static load.
  int modes() const {
    return eigenmodes + (inertial_static_modes ? 2 : 0) + static_cast<int>(static_loads.size());
  }
  /// Which eigenmodes are kept: the lowest ones (none), or the lowest whose participation in a
  /// load or output path reaches participation_min (paths; docs/theory.md, "Which eigenmodes").
  enum class Participation { paths, none };
  Participation participation = Participation::paths;
  double participation_min =
      0.01;  ///< paths: the share of a path's impulse energy a kept mode takes at least
  bool stress_stiffening =
      true;  ///< the geometric stiffness of the rigid motion's inertial prestress
  /// tangent: Kg from the whole dK[u] of the quasi-static prestress, scaled by θ̈ and θ̇², with its
  /// force; stress: Kσ[u] alone; modal: the prestress carried by the modal amplitudes, the strain
  /// energy's cubic and quartic terms in δ (MechanismRecord::K3, K4)
  enum class Prestress { tangent, stress, modal };
  Prestress prestress = Prestress::tangent;
  bool second_order_outputs =
      false;  ///< the outputs' second order in δ, from the modal derivatives
  bool load_stiffening =
      false;              ///< the geometric stiffness of the external loads' prestress (gravity)
  bool periodic = false;  ///< the grid covers one period [range[0], range[0] + 2π) and wraps
  double range[2] = {0.0, 0.0};  ///< θ range [rad or m]
  /// One per rigid coordinate, in the order of [coordinates]; with one coordinate axes[0] holds
  /// grid_points, periodic and range above (the one-coordinate builder reads those).
  std::vector<AxisSpec> axes;
  /// gmp: the modes of every grid point (GMP); fixed: the modes of one configuration, carried by
  /// each body's rotation and made admissible at every point (a body-level reduction, to compare);
  /// frozen: the same without the rotation (modes frozen in the world frame).
  enum class Basis { gmp, fixed, frozen };
  Basis basis = Basis::gmp;
  bool has_reference =
      false;               ///< fixed, frozen: reference given, else the coordinate's initial value
  double reference = 0.0;  ///< fixed, frozen: θ of the configuration whose modes are kept
};

using IntegratorSpec =
    toml_input::IntegratorInput;  ///< the same [integrator] section as every input

struct MechanismSpec {
  std::string path, text;  ///< where it was read from, and the input text
  Point2 gravity{0, 0};
  std::map<std::string, Point2> ground_points;
  std::vector<BodySpec> bodies;
  std::vector<JointSpec> joints;
  std::vector<CoordinateSpec> coordinates;
  std::vector<LoadSpec> loads;
  std::vector<ForceElementSpec> force_elements;
  std::vector<OutputSpec> outputs;
  IntegratorSpec integrator;
  ReductionSpec reduction;
};

class Mechanism : public Model {
 public:
  /// @throws gmp::InputError if the initial configuration violates a joint or an imposed motion.
  explicit Mechanism(const MechanismSpec& spec);
  ~Mechanism() override;

  int n_dof() const override { return n_dof_; }
  int n_constraints() const override { return n_rows_; }
  void mass(double t, const Vector& q, Sparse& M) const override;
  void internal_force(const Vector& q, Vector& f, Vector* abs_terms = nullptr) const override;
  void stiffness(const Vector& q, Sparse& K) const override;
  void stiffness_derivative(const Vector& q, const Vector& dq, Sparse& dK) const override;
  void geometric_stiffness(const Vector& q, const Vector& dq, Sparse& Kg) const override;
  void applied_force(double t, const Vector& q, const Vector& v, Vector& Q) const override;
  void applied_force_tangent(double t, const Vector& q, const Vector& v, Sparse& Kq,
                             Sparse& Cv) const override;
  /// Gravity (if not zero: "gravity", constant) and then the [[loads]] in input order, their
  /// amplitudes the loads' histories.
  std::vector<LoadInfo> load_info() const override;
  void load_force(int k, const Vector& q, Vector& f) const override;
  void load_force_derivative(int k, const Vector& q, const Vector& dq, Vector& df) const override;
  void constraints(double t, const Vector& q, Vector& phi) const override;
  void constraint_jacobian(double t, const Vector& q, Sparse& B) const override;
  void add_constraint_hessian(double t, const Vector& q, const Vector& lambda,
                              Sparse& S) const override;
  void constraint_acceleration_terms(double t, const Vector& q, const Vector& v,
                                     Vector& c) const override;
  void constraint_rate(double t, const Vector& q, Vector& phi_t) const override;
  // Faster equivalents of the composed forms (constant M and |M|, cached |K| of linear beams).
  void residual(double t, const Vector& q, const Vector& v, const Vector& a,
                Vector& r) const override;
  void iteration_matrix(double t, const Vector& q, const Vector& v, const Vector& a, double beta_p,
                        double gamma_p, Sparse& S) const override;
  double force_scale(double t, const Vector& q, const Vector& v, const Vector& a) const override;
  std::vector<RigidCoordinate> rigid_coordinates() const override;
  std::vector<std::string> output_names() const override;
  std::vector<OutputInfo> output_info() const override;
  void outputs(double t, const Vector& q, const Vector& v, const Vector& lambda,
               double* out) const override;
  void initial_state(Vector& q0, Vector& v0) const override;

  /// Poses: an ANCF beam (x, y, angle) of its start, a linear beam its axial translation u, a rigid
  /// body (x, y, φ), a point mass (x, y), a rigid coordinate its value.
  int n_pose() const override;
  void initial_pose(Vector& z) const override;
  void rigid_map(const Vector& z, Vector& q, Sparse* J) const override;
  void rigid_map_second(const Vector& z, const Vector& a, Vector& out) const override;
  std::vector<int> coordinate_poses() const override;
  /// A beam turns its nodal positions and slopes by the change of its pose angle, a rigid body its
  /// translation (its angle DOF is a rotation already); point masses and coordinates do not turn.
  void transport(const Vector& z_from, const Vector& z_to, const Vector& dz_to,
                 const Eigen::MatrixXd& U, Eigen::MatrixXd& out,
                 Eigen::MatrixXd& dout) const override;

  const MechanismSpec& spec() const { return spec_; }
  /// The mechanical energy at (q, q̇): kinetic ½ q̇ᵀMq̇, strain, gravity's potential (0 at the
  /// initial pose) and the coordinates' springs. Loads, springs between bodies and dampers do
  /// work on it (output kind "energy").
  double energy(const Vector& q, const Vector& v) const;
  /// Coordinate i as the model uses it (a servo's profile starts where the geometry puts θ).
  const CoordinateSpec& coordinate(int i) const;
  /// The input's scenario as data (common/scenario.hpp): the coordinates' state at t = 0 and
  /// motions as the model uses them, the loads' histories, t_end and the integrator.
  Scenario scenario() const;
  /// The generalized force of coordinate c's force elements at time t (CoordinateLaw::force with
  /// the servo's reference from c.motion).
  static double coordinate_force(const CoordinateSpec& c, double t, double th, double thd,
                                 double* k, double* d);
  /// Strain energy of all beams, kinetic energy ½ q̇ᵀ M q̇, and the potential of gravity.
  double strain_energy(const Vector& q) const;
  double kinetic_energy(const Vector& v) const;
  double gravity_potential(const Vector& q) const;
  /// The index in q of a rigid coordinate, and the first DOF of a body (throws if unknown).
  int coordinate_dof(const std::string& name) const;
  int body_dof(const std::string& name) const;
  /// The beam of a body (throws if it is not a beam).
  const AncfBeam& beam(const std::string& name) const;
  /// Position of a frame at q.
  Eigen::Vector2d frame_position(const std::string& frame, const Vector& q) const;

  struct Impl;

 private:
  void add_bodies();  ///< the constructor's steps 1 to 3
  void add_joints();  ///< its steps 4 and 5
  MechanismSpec spec_;
  int n_dof_ = 0, n_rows_ = 0;
  std::unique_ptr<Impl> impl_;
  /// Assembles an element matrix of every ANCF beam that depends on (q, dq).
  void beam_matrices(const Vector& q, const Vector& dq, Sparse& A,
                     void (AncfBeam::*element)(const AncfBeam::Vec8&, const AncfBeam::Vec8&,
                                               AncfBeam::Mat8&) const) const;
};

}  // namespace gmp
