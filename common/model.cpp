#include "common/model.hpp"

#include <string>

#include "common/error.hpp"

namespace gmp {

void Model::stiffness_derivative(const Vector&, const Vector&, Sparse&) const {
  throw Error(
      "this model does not give the derivative of its stiffness (Model::stiffness_derivative), "
      "which the GMP mode sensitivities need");
}

void Model::geometric_stiffness(const Vector&, const Vector&, Sparse&) const {
  throw Error(
      "this model does not give the geometric stiffness of a stress increment "
      "(Model::geometric_stiffness), which GMP's stress stiffening needs ([reduction] "
      "stress_stiffening = false builds without it)");
}

void Model::load_force(int k, const Vector&, Vector&) const {
  throw Error("this model has no load " + std::to_string(k) + " (Model::load_force)");
}

void Model::load_force_derivative(int k, const Vector&, const Vector&, Vector&) const {
  throw Error("this model does not give how its load " + std::to_string(k) +
              " turns with the configuration (Model::load_force_derivative), which a static mode "
              "for the load "
              "([reduction] static_loads) needs");
}

void Model::transport(const Vector&, const Vector&, const Vector&, const Eigen::MatrixXd&,
                      Eigen::MatrixXd&, Eigen::MatrixXd&) const {
  throw Error(
      "this model cannot carry displacement fields by its bodies' rotations (Model::transport), "
      "which "
      "a fixed basis ([reduction] basis = \"fixed\") needs");
}

std::vector<OutputInfo> Model::output_info() const {
  std::vector<OutputInfo> out;
  for (const std::string& n : output_names())
    out.push_back({n, OutputInfo::Depends::configuration, -1, ""});
  return out;
}

void Model::residual(double t, const Vector& q, const Vector& v, const Vector& a, Vector& r) const {
  Sparse M;
  mass(t, q, M);
  Vector f, Q;
  internal_force(q, f);
  applied_force(t, q, v, Q);
  r = M * a + f - Q;
}

void Model::iteration_matrix(double t, const Vector& q, const Vector& v, const Vector&,
                             double beta_p, double gamma_p, Sparse& S) const {
  Sparse M, K, Kq, Cv;
  mass(t, q, M);
  stiffness(q, K);
  applied_force_tangent(t, q, v, Kq, Cv);
  S = beta_p * M + gamma_p * Cv + K + Kq;
}

double Model::force_scale(double t, const Vector& q, const Vector& v, const Vector& a) const {
  Sparse M;
  mass(t, q, M);
  Vector f, f_abs, Q;
  internal_force(q, f, &f_abs);
  applied_force(t, q, v, Q);
  const Vector terms = Sparse(M.cwiseAbs()) * a.cwiseAbs() + f_abs + Q.cwiseAbs();
  return terms.lpNorm<Eigen::Infinity>();
}

}  // namespace gmp
