#include "common/beam_model.hpp"

#include <cmath>
#include <vector>

#include "common/error.hpp"

namespace gmp {

namespace {

// 4-point Gauss–Legendre rule on [0, 1]: exact to degree 7, enough for the mass integrand (degree 6).
constexpr int kGaussPoints = 4;
const double kGaussXi[kGaussPoints] = {
    0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.3399810435848563,
    0.5 + 0.5 * 0.8611363115940526};
const double kGaussW[kGaussPoints] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                      0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};

}  // namespace

HermiteBeam::HermiteBeam(const BeamProperties& p) : p_(p) {
  GMP_VERIFY(p.length > 0 && p.area > 0 && p.inertia > 0 && p.density > 0 && p.youngs_modulus > 0,
             "beam properties must be positive");
  GMP_VERIFY(p.elements >= 1, "the beam needs at least one element, got " << p.elements);
  le_ = p.length / p.elements;
  const Eigen::Matrix4d me = element_mass(p.density * p.area, le_);
  const Eigen::Matrix4d ke = element_stiffness(p.youngs_modulus * p.inertia, le_);
  std::vector<Eigen::Triplet<double>> tm, tk;
  tm.reserve(16 * p.elements);
  tk.reserve(16 * p.elements);
  for (int e = 0; e < p.elements; ++e)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        tm.emplace_back(2 * e + i, 2 * e + j, me(i, j));
        tk.emplace_back(2 * e + i, 2 * e + j, ke(i, j));
      }
  M_.resize(n_dof(), n_dof());
  K_.resize(n_dof(), n_dof());
  M_.setFromTriplets(tm.begin(), tm.end());
  K_.setFromTriplets(tk.begin(), tk.end());
}

Eigen::Matrix4d HermiteBeam::shape_functions(double xi, double le) {
  // Hermite cubics for the DOFs (w_0, le w'_0, w_1, le w'_1) of an element.
  const double x2 = xi * xi, x3 = x2 * xi, l2 = le * le, l3 = l2 * le;
  Eigen::Matrix4d N;
  N.row(0) << 1 - 3 * x2 + 2 * x3, xi - 2 * x2 + x3, 3 * x2 - 2 * x3, -x2 + x3;
  // d/ds = (1/le) d/dxi.
  N.row(1) << (-6 * xi + 6 * x2) / le, (1 - 4 * xi + 3 * x2) / le, (6 * xi - 6 * x2) / le,
      (-2 * xi + 3 * x2) / le;
  N.row(2) << (-6 + 12 * xi) / l2, (-4 + 6 * xi) / l2, (6 - 12 * xi) / l2, (-2 + 6 * xi) / l2;
  N.row(3) << 12 / l3, 6 / l3, -12 / l3, 6 / l3;
  return N;
}

Eigen::Matrix4d HermiteBeam::element_mass(double rho_area, double le) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (int g = 0; g < kGaussPoints; ++g) {
    const Eigen::Vector4d n = shape_functions(kGaussXi[g], le).row(0).transpose();
    m += (rho_area * le * kGaussW[g]) * n * n.transpose();
  }
  return m;
}

Eigen::Matrix4d HermiteBeam::element_stiffness(double e_inertia, double le) {
  Eigen::Matrix4d k = Eigen::Matrix4d::Zero();
  for (int g = 0; g < kGaussPoints; ++g) {
    const Eigen::Vector4d b = shape_functions(kGaussXi[g], le).row(2).transpose();
    k += (e_inertia * le * kGaussW[g]) * b * b.transpose();
  }
  return k;
}

int HermiteBeam::element_of(double s, double* xi) const {
  GMP_VERIFY(
      std::isfinite(s) && s >= 0.0 && s <= p_.length,
      "material coordinate s = " << s << " m lies outside the beam [0, " << p_.length << "]");
  const double x = s / le_;
  double node = std::round(x);
  int e;
  double local;
  if (std::abs(x - node) < 1e-12) {  // on a node: use the element to its right
    e = static_cast<int>(node);
    local = 0.0;
    if (e == p_.elements) {
      e = p_.elements - 1;
      local = 1.0;
    }
  } else {
    e = std::min(static_cast<int>(std::floor(x)), p_.elements - 1);
    local = x - e;
  }
  *xi = local;
  return e;
}

SliderRows HermiteBeam::slider_rows(double theta) const {
  SliderRows r;
  r.element = element_of(theta, &r.xi);
  r.first_dof = 2 * r.element;
  const Eigen::Matrix4d N = shape_functions(r.xi, le_);
  r.B = N.topRows<2>();
  r.B_theta = N.middleRows<2>(1);
  r.B_theta2 = N.bottomRows<2>();
  return r;
}

Eigen::SparseMatrix<double> HermiteBeam::slider_constraint(double theta, int derivative) const {
  GMP_VERIFY(derivative >= 0 && derivative <= 2, "derivative order must be 0, 1 or 2");
  const SliderRows r = slider_rows(theta);
  const Eigen::Matrix<double, 2, 4>& b = derivative == 0   ? r.B
                                         : derivative == 1 ? r.B_theta
                                                           : r.B_theta2;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j) t.emplace_back(i, r.first_dof + j, b(i, j));
  Eigen::SparseMatrix<double> B(2, n_dof());
  B.setFromTriplets(t.begin(), t.end());
  return B;
}

Eigen::VectorXd HermiteBeam::tip_load() const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dof());
  f(tip_w_dof()) = 1.0;
  return f;
}

double HermiteBeam::deflection(const Eigen::VectorXd& q, double s) const {
  GMP_VERIFY(q.size() == n_dof(),
             "DOF vector has " << q.size() << " entries, expected " << n_dof());
  double xi;
  const int e = element_of(s, &xi);
  return shape_functions(xi, le_).row(0).dot(q.segment<4>(2 * e));
}

double HermiteBeam::segment_mass_norm(const Eigen::VectorXd& q, int e, double xi0,
                                      double xi1) const {
  // ∫ ρA w² ds over local [xi0, xi1] of element e (w is cubic: 4 Gauss points are exact).
  double sum = 0.0;
  for (int g = 0; g < kGaussPoints; ++g) {
    const double xi = xi0 + (xi1 - xi0) * kGaussXi[g];
    const double w = shape_functions(xi, le_).row(0).dot(q.segment<4>(2 * e));
    sum += kGaussW[g] * w * w;
  }
  return p_.density * p_.area * le_ * (xi1 - xi0) * sum;
}

std::pair<double, double> HermiteBeam::kinetic_energy_split(const Eigen::VectorXd& q,
                                                            double theta) const {
  GMP_VERIFY(q.size() == n_dof(),
             "DOF vector has " << q.size() << " entries, expected " << n_dof());
  double xi;
  const int ec = element_of(theta, &xi);
  double before = 0.0, after = 0.0;
  for (int e = 0; e < ec; ++e) before += segment_mass_norm(q, e, 0.0, 1.0);
  for (int e = ec + 1; e < p_.elements; ++e) after += segment_mass_norm(q, e, 0.0, 1.0);
  if (xi > 0.0) before += segment_mass_norm(q, ec, 0.0, xi);
  if (xi < 1.0) after += segment_mass_norm(q, ec, xi, 1.0);
  return {before, after};
}

}  // namespace gmp
