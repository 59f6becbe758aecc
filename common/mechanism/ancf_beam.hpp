// A planar flexible beam for large rotations and small strains: the absolute nodal coordinate
// formulation (ANCF) of the gradient-deficient beam, cubic Hermite elements (Gerstmayr & Shabana
// 2006, "Analysis of thin beams and cables using the absolute nodal coordinate formulation").
//
// Each node carries its position r and its tangent r' = ∂r/∂s (s the arc length of the undeformed
// beam), stored as (x, y, le x', le y'): the tangent is scaled by the element length le, so that
// all DOFs are lengths and the matrices stay well scaled on fine meshes (as in beam_model.hpp).
// Along an element r(ξ) = Σ_k h_k(ξ) e_k, ξ = s/le ∈ [0, 1], with the Hermite cubics h_k.
//
// Strain energy U = ∫ ½ EA ε² + ½ EI κ² ds, with the Green strain ε = (r'·r' − 1)/2 and the
// bending strain κ = (r' × r'') / |r'|², the rate of rotation of the tangent per unit undeformed
// length, dφ/ds. (The geometric curvature (r' × r'')/|r'|³ would couple bending and stretch: a
// tip moment would stretch the beam by EI κ²/EA and miss the exact circle by that much; with
// dφ/ds a pure moment gives ε = 0 and the exact circle.) Both are invariant under rigid motions, so a rigid
// rotation of the undeformed beam (|r'| = 1, r'' = 0) has zero strain and zero elastic force for
// any angle. The mass matrix ∫ ρA SᵀS ds is constant: the inertial forces have no velocity terms,
// and the reduced mass of GMP is exactly polynomial (quadratic) in the modal coordinates.
#pragma once

#include <Eigen/Dense>

namespace gmp {

struct BeamSection {
  double length = 0.0;  ///< L [m]
  int elements = 0;
  double EA = 0.0, EI = 0.0, rhoA = 0.0;  ///< [N], [N m²], [kg/m]
};

class AncfBeam {
 public:
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  using Mat8 = Eigen::Matrix<double, 8, 8>;
  using Mat28 = Eigen::Matrix<double, 2, 8>;

  /// @pre all properties > 0 and elements ≥ 1 (checked, throws gmp::Error).
  explicit AncfBeam(const BeamSection& section);

  const BeamSection& section() const { return p_; }
  int n_dof() const { return 4 * (p_.elements + 1); }
  int elements() const { return p_.elements; }
  double element_length() const { return le_; }

  /// The element containing arc length s and the local coordinate ξ there (the right-hand element
  /// at a node, the last one at s = L). @pre 0 ≤ s ≤ L, within round-off (checked).
  int locate(double s, double* xi) const;

  /// Shape matrices at ξ: S = [h_k I] and its derivatives with respect to s (derivative 0…3).
  Mat28 shape(double xi, int derivative) const;

  /// Element mass ∫ ρA SᵀS ds (the same for every element).
  const Mat8& element_mass() const { return mass_; }
  /// Generalized load of a uniform force per length g·ρA (gravity g) on one element.
  Vec8 element_gravity(const Eigen::Vector2d& g) const;

  /// Elastic force of one element, f = ∂U_e/∂e, its tangent ∂f/∂e (K, when not null) and the
  /// sum of the absolute values of the terms f sums (abs_terms, when not null).
  void element_force(const Vec8& e, Vec8& f, Mat8* K, Vec8* abs_terms = nullptr) const;
  /// dK = d/dε K(e + ε de) at ε = 0, exact (forward-mode automatic differentiation of the
  /// tangent): what the θ-sensitivity of GMP's modes needs of a body that rotates with θ.
  void element_stiffness_derivative(const Vec8& e, const Vec8& de, Mat8& dK) const;
  /// The geometric stiffness of the stress increment that de causes at e:
  /// Kg = ∫ EA (∂ε/∂e·de) ∂²ε/∂e² + EI (∂κ/∂e·de) ∂²κ/∂e² ds, the part of dK[de] that comes from
  /// the change of the stress resultants alone (GMP's stress stiffening, builder/mechanism_point.hpp).
  void element_geometric_stiffness(const Vec8& e, const Vec8& de, Mat8& Kg) const;
  /// Strain energy of one element.
  double element_energy(const Vec8& e) const;

  /// The DOFs of the straight undeformed beam from `start` along the angle `angle`.
  Eigen::VectorXd straight(const Eigen::Vector2d& start, double angle) const;

 private:
  BeamSection p_;
  double le_ = 0.0;
  Mat8 mass_;
  Mat28 gauss_S1_[5], gauss_S2_[5];  ///< S' and S'' at the Gauss points, computed once
};

}  // namespace gmp
