// The finite element matrices of a linear Euler–Bernoulli beam: the body of the mechanisms' linear
// beam formulation (mechanism/mechanism.hpp), the slider beam's (docs/cases.md).
//
// A planar Euler–Bernoulli beam, lateral dynamics only, of `elements` identical two-noded Hermite
// (cubic) elements with consistent mass. Node i sits at s_i = i L / elements; its DOFs are
// (w_i, le w'_i) at global indices (2i, 2i+1), le the element length: the rotation is carried as
// a length, so that all DOFs share one unit and the matrices are well scaled (this lowers the
// round-off of the eigenvectors about a thousandfold at 30 elements). A slider at material coordinate s = θ imposes
// w(θ) = 0 and w'(θ) = 0 through the shape functions of the element that contains θ:
// B(θ) q = 0 with B(θ) a 2 × n matrix that is nonzero on four DOFs only.
//
// At a node the element to the right is used (the last element at s = L). B itself is the same
// from both sides (Hermite interpolation is C¹); B,θ and B,θθ are one-sided there, because the
// rotation row w'(θ) is only continuous in θ across an element boundary.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace gmp {

struct BeamProperties {
  double length = 0.0;          ///< L [m]
  int elements = 0;             ///< number of identical elements
  double area = 0.0;            ///< A [m²]
  double inertia = 0.0;         ///< I [m⁴]
  double density = 0.0;         ///< ρ [kg/m³]
  double youngs_modulus = 0.0;  ///< E [Pa]
};

/// The slider rows of B(θ), B,θ and B,θθ restricted to the DOFs of the element containing θ.
struct SliderRows {
  int element = 0;                ///< element index containing θ
  int first_dof = 0;              ///< global index of that element's first DOF (w of its left node)
  double xi = 0.0;                ///< local coordinate of θ in the element, in [0, 1]
  Eigen::Matrix<double, 2, 4> B;  ///< rows: w(θ), w'(θ)
  Eigen::Matrix<double, 2, 4> B_theta;   ///< dB/dθ
  Eigen::Matrix<double, 2, 4> B_theta2;  ///< d²B/dθ²
};

class HermiteBeam {
 public:
  /// @pre all properties > 0 and elements ≥ 1 (checked, throws gmp::Error).
  explicit HermiteBeam(const BeamProperties& p);

  const BeamProperties& properties() const { return p_; }
  int n_dof() const { return 2 * (p_.elements + 1); }
  double element_length() const { return le_; }
  /// Global DOF of the lateral displacement at the loaded end s = L.
  int tip_w_dof() const { return 2 * p_.elements; }

  /// Consistent mass and bending stiffness, n × n, assembled once at construction.
  const Eigen::SparseMatrix<double>& mass() const { return M_; }
  const Eigen::SparseMatrix<double>& stiffness() const { return K_; }

  /// Element matrices for element length le, by Gauss quadrature of the shape functions.
  static Eigen::Matrix4d element_mass(double rho_area, double le);
  static Eigen::Matrix4d element_stiffness(double e_inertia, double le);

  /// Hermite shape functions at local coordinate xi ∈ [0, 1] and their first three derivatives
  /// with respect to s: row k holds d^k N / ds^k.
  static Eigen::Matrix4d shape_functions(double xi, double le);

  /// @pre 0 ≤ θ ≤ L (checked). θ within 1e-12 element lengths of a node is taken on the node.
  SliderRows slider_rows(double theta) const;

  /// B(θ) (derivative = 0), B,θ (1) or B,θθ (2) as a sparse 2 × n matrix.
  Eigen::SparseMatrix<double> slider_constraint(double theta, int derivative = 0) const;

  /// Generalized load of a unit lateral force at s = L.
  Eigen::VectorXd tip_load() const;

  /// w(s) of the DOF vector q, for 0 ≤ s ≤ L.
  double deflection(const Eigen::VectorXd& q, double s) const;

  /// ∫ ρA w² ds over [0, θ] (first) and [θ, L] (second): twice the kinetic energy of a unit-speed
  /// motion along q on the unloaded and loaded side of the slider.
  std::pair<double, double> kinetic_energy_split(const Eigen::VectorXd& q, double theta) const;

 private:
  BeamProperties p_;
  double le_ = 0.0;
  Eigen::SparseMatrix<double> M_, K_;

  int element_of(double s, double* xi) const;
  double segment_mass_norm(const Eigen::VectorXd& q, int e, double xi0, double xi1) const;
};

}  // namespace gmp
