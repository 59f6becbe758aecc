#include "common/mechanism/ancf_beam.hpp"

#include <cmath>

#include <unsupported/Eigen/AutoDiff>

#include "common/error.hpp"

namespace gmp {

namespace {

// 5-point Gauss–Legendre rule on [0, 1]: exact to degree 9 (the mass, degree 6, exactly).
constexpr int kGauss = 5;
const double kGaussX[kGauss] = {0.04691007703066800, 0.23076534494715845, 0.5, 0.76923465505284155,
                                0.95308992296933200};
const double kGaussW[kGauss] = {0.11846344252809454, 0.23931433524968324, 0.28444444444444444,
                                0.23931433524968324, 0.11846344252809454};

/// h_k(ξ) and its ξ-derivatives: row d holds d^d h / dξ^d.
Eigen::Matrix4d hermite(double x) {
  Eigen::Matrix4d h;
  const double x2 = x * x, x3 = x2 * x;
  h.row(0) << 1 - 3 * x2 + 2 * x3, x - 2 * x2 + x3, 3 * x2 - 2 * x3, -x2 + x3;
  h.row(1) << -6 * x + 6 * x2, 1 - 4 * x + 3 * x2, 6 * x - 6 * x2, -2 * x + 3 * x2;
  h.row(2) << -6 + 12 * x, -4 + 6 * x, 6 - 12 * x, -2 + 6 * x;
  h.row(3) << 12, 6, -12, 6;
  return h;
}

/// J a: a rotated by +90°.
template <class S>
Eigen::Matrix<S, 2, 1> perp(const Eigen::Matrix<S, 2, 1>& a) {
  return {-a.y(), a.x()};
}

/// The strains ε, κ at one Gauss point and their first and second derivatives with respect to
/// the element DOFs e, for a scalar type T: double, or a forward-mode dual number for the exact
/// directional derivative of the tangent (element_stiffness_derivative).
template <class T>
struct StrainTerms {
  using V8 = Eigen::Matrix<T, 8, 1>;
  using M8 = Eigen::Matrix<T, 8, 8>;
  T eps, kappa;
  V8 d_eps, d_kappa;
  M8 dd_eps, dd_kappa;

  StrainTerms(const AncfBeam::Mat28& S1d, const AncfBeam::Mat28& S2d, const V8& e) {
    using V2 = Eigen::Matrix<T, 2, 1>;
    const Eigen::Matrix<T, 2, 8> S1 = S1d.cast<T>(), S2 = S2d.cast<T>();
    Eigen::Matrix<T, 2, 2> Jm;
    Jm << T(0), T(-1), T(1), T(0);
    const V2 r1 = S1 * e, r2 = S2 * e;
    const T g = r1.squaredNorm();
    eps = 0.5 * (g - 1.0);
    const T c = r1.x() * r2.y() - r1.y() * r2.x();
    kappa = c / g;
    d_eps = S1.transpose() * r1;  // ∂g/∂e = 2 d_eps
    const V8 d_c = S1.transpose() * (-perp<T>(r2)) + S2.transpose() * perp<T>(r1);
    d_kappa = d_c / g - 2.0 * c / (g * g) * d_eps;
    dd_eps = S1.transpose() * S1;
    const M8 dd_c = -S1.transpose() * Jm * S2 + S2.transpose() * Jm * S1;
    // κ = c / g, with ∂g = 2 ∂ε and ∂²g = 2 ∂²ε.
    dd_kappa = dd_c / g - 2.0 / (g * g) * (d_c * d_eps.transpose() + d_eps * d_c.transpose()) +
               8.0 * c / (g * g * g) * d_eps * d_eps.transpose() - 2.0 * c / (g * g) * dd_eps;
  }
};

/// The tangent ∂²(½ EA ε² + ½ EI κ²)/∂e² at one Gauss point (weights folded into wEA, wEI).
template <class T>
Eigen::Matrix<T, 8, 8> tangent_at(const AncfBeam::Mat28& S1, const AncfBeam::Mat28& S2,
                                  const Eigen::Matrix<T, 8, 1>& e, double wEA, double wEI) {
  const StrainTerms<T> s(S1, S2, e);
  return wEA * (s.d_eps * s.d_eps.transpose() + s.eps * s.dd_eps) +
         wEI * (s.d_kappa * s.d_kappa.transpose() + s.kappa * s.dd_kappa);
}

}  // namespace

AncfBeam::AncfBeam(const BeamSection& s) : p_(s) {
  GMP_VERIFY(s.length > 0 && s.elements >= 1 && s.EA > 0 && s.EI > 0 && s.rhoA > 0,
             "beam properties must be positive (length " << s.length << ", elements " << s.elements
                                                         << ", EA " << s.EA << ", EI " << s.EI
                                                         << ", rhoA " << s.rhoA << ")");
  le_ = s.length / s.elements;
  for (int g = 0; g < kGauss; ++g)
    gauss_S1_[g] = shape(kGaussX[g], 1), gauss_S2_[g] = shape(kGaussX[g], 2);
  mass_.setZero();
  for (int g = 0; g < kGauss; ++g) {
    const Mat28 S = shape(kGaussX[g], 0);
    mass_ += (kGaussW[g] * le_ * p_.rhoA) * S.transpose() * S;
  }
}

int AncfBeam::locate(double s, double* xi) const {
  const double tol = 1e-12 * le_;
  GMP_VERIFY(s >= -tol && s <= p_.length + tol,
             "arc length s = " << s << " m lies outside the beam [0, " << p_.length << "] m");
  int e = static_cast<int>(std::floor(s / le_));
  double x = s / le_ - e;
  if (x > 1.0 - 1e-12) ++e, x = 0.0;  // on a node: the element to the right
  if (e >= p_.elements) e = p_.elements - 1, x = 1.0;
  if (e < 0) e = 0, x = 0.0;
  *xi = std::min(std::max(x, 0.0), 1.0);
  return e;
}

AncfBeam::Mat28 AncfBeam::shape(double xi, int d) const {
  const Eigen::Matrix4d h = hermite(xi);
  const double scale = d == 0   ? 1.0
                       : d == 1 ? 1.0 / le_
                       : d == 2 ? 1.0 / (le_ * le_)
                                : 1.0 / (le_ * le_ * le_);
  Mat28 S = Mat28::Zero();
  for (int k = 0; k < 4; ++k) S(0, 2 * k) = S(1, 2 * k + 1) = scale * h(d, k);
  return S;
}

AncfBeam::Vec8 AncfBeam::element_gravity(const Eigen::Vector2d& g) const {
  Vec8 f = Vec8::Zero();
  for (int k = 0; k < kGauss; ++k)
    f += (kGaussW[k] * le_ * p_.rhoA) * shape(kGaussX[k], 0).transpose() * g;
  return f;
}

void AncfBeam::element_force(const Vec8& e, Vec8& f, Mat8* K, Vec8* abs_terms) const {
  f.setZero();
  if (K) K->setZero();
  if (abs_terms) abs_terms->setZero();
  Eigen::Matrix2d Jm;
  Jm << 0, -1, 1, 0;
  for (int k = 0; k < kGauss; ++k) {
    const double w = kGaussW[k] * le_;
    const Mat28 &S1 = gauss_S1_[k], &S2 = gauss_S2_[k];
    const Eigen::Vector2d r1 = S1 * e, r2 = S2 * e;
    const double g = r1.squaredNorm(), eps = 0.5 * (g - 1.0);
    const double c = r1.x() * r2.y() - r1.y() * r2.x();
    const double kappa = c / g;
    const Vec8 d_eps = S1.transpose() * r1;  // ∂ε/∂e; ∂g/∂e = 2 d_eps
    const Vec8 d_c = S1.transpose() * (-perp<double>(r2)) + S2.transpose() * perp<double>(r1);
    const Vec8 d_kappa = d_c / g - 2.0 * c / (g * g) * d_eps;
    f += (w * p_.EA * eps) * d_eps + (w * p_.EI * kappa) * d_kappa;
    if (abs_terms) {
      // The size of the terms before they cancel: r' and r'' are sums of nodal values much larger
      // than their result (absolute positions), so their round-off is ε_mach times |S'||e|, and
      // ε = (r'·r' − 1)/2 inherits it times |r'|.
      const Mat28 A1 = S1.cwiseAbs(), A2 = S2.cwiseAbs();
      const Eigen::Vector2d r1a = A1 * e.cwiseAbs(), r2a = A2 * e.cwiseAbs();
      const double eps_terms = 0.5 * (r1a.norm() * r1.norm() + 1.0);
      const double kappa_terms = (r1a.x() * r2a.y() + r1a.y() * r2a.x()) / g;
      *abs_terms += (w * p_.EA * eps_terms) * (A1.transpose() * r1.cwiseAbs()) +
                    (w * p_.EI * kappa_terms / g) * (A1.transpose() * r2a + A2.transpose() * r1a);
    }
    if (K) *K += tangent_at(S1, S2, e, w * p_.EA, w * p_.EI);
  }
}

void AncfBeam::element_stiffness_derivative(const Vec8& e, const Vec8& de, Mat8& dK) const {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  Eigen::Matrix<Dual, 8, 1> x;
  for (int i = 0; i < 8; ++i) x(i) = Dual(e(i), Eigen::Matrix<double, 1, 1>(de(i)));
  dK.setZero();
  for (int k = 0; k < kGauss; ++k) {
    const double w = kGaussW[k] * le_;
    const Eigen::Matrix<Dual, 8, 8> Kd =
        tangent_at<Dual>(gauss_S1_[k], gauss_S2_[k], x, w * p_.EA, w * p_.EI);
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) dK(i, j) += Kd(i, j).derivatives()(0);
  }
}

void AncfBeam::element_geometric_stiffness(const Vec8& e, const Vec8& de, Mat8& Kg) const {
  Kg.setZero();
  for (int k = 0; k < kGauss; ++k) {
    const double w = kGaussW[k] * le_;
    const StrainTerms<double> s(gauss_S1_[k], gauss_S2_[k], e);
    Kg += (w * p_.EA * s.d_eps.dot(de)) * s.dd_eps + (w * p_.EI * s.d_kappa.dot(de)) * s.dd_kappa;
  }
}

double AncfBeam::element_energy(const Vec8& e) const {
  double U = 0.0;
  for (int k = 0; k < kGauss; ++k) {
    const Eigen::Vector2d r1 = gauss_S1_[k] * e, r2 = gauss_S2_[k] * e;
    const double g = r1.squaredNorm(), eps = 0.5 * (g - 1.0);
    const double kappa = (r1.x() * r2.y() - r1.y() * r2.x()) / g;
    U += kGaussW[k] * le_ * 0.5 * (p_.EA * eps * eps + p_.EI * kappa * kappa);
  }
  return U;
}

Eigen::VectorXd AncfBeam::straight(const Eigen::Vector2d& start, double angle) const {
  const Eigen::Vector2d t(std::cos(angle), std::sin(angle));
  Eigen::VectorXd q(n_dof());
  for (int i = 0; i <= p_.elements; ++i) {
    q.segment<2>(4 * i) = start + (i * le_) * t;
    q.segment<2>(4 * i + 2) = le_ * t;
  }
  return q;
}

}  // namespace gmp
