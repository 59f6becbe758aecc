// The slider beam of slider_beam.md written directly as a Model, as gmp-fom solved it before the
// mechanism layer: the beam's material DOFs q with the rheonomic slider constraint
// Φ(q, t) = B(θ(t)) q = 0 and the tip load F(t). The tests keep it as an independent computation
// of what the mechanism form (inputs/slider_beam_*.toml) must reproduce.
//
//   M q̈ + K q + B(θ(t))ᵀ λ = F(t) e_tip,   B(θ(t)) q = 0.
#pragma once

#include "common/beam_model.hpp"
#include "common/model.hpp"
#include "tests/support/slider_beam_scenario.hpp"

namespace gmp {

class SliderBeamDae : public Model {
 public:
  /// Does not take ownership of the beam, which must outlive the model.
  SliderBeamDae(const HermiteBeam& beam, const HarmonicMotion& motion, const SmoothedStepLoad& load)
      : beam_(beam),
        motion_(motion),
        load_(load),
        f_tip_(beam.tip_load()),
        abs_mass_(beam.mass().cwiseAbs()),
        abs_stiffness_(beam.stiffness().cwiseAbs()) {}

  int n_dof() const override { return beam_.n_dof(); }
  int n_constraints() const override { return 2; }

  void residual(double t, const Vector& q, const Vector&, const Vector& a,
                Vector& r) const override {
    r = beam_.mass() * a + beam_.stiffness() * q - load_(t) * f_tip_;
  }
  void iteration_matrix(double, const Vector&, const Vector&, const Vector&, double beta_p, double,
                        Sparse& S) const override {
    S = beta_p * beam_.mass() + beam_.stiffness();
  }
  void mass(double, const Vector&, Sparse& M) const override { M = beam_.mass(); }
  void internal_force(const Vector& q, Vector& f, Vector* abs_terms) const override {
    f = beam_.stiffness() * q;
    if (abs_terms) *abs_terms = abs_stiffness_ * q.cwiseAbs();
  }
  void stiffness(const Vector&, Sparse& K) const override { K = beam_.stiffness(); }
  void applied_force(double t, const Vector&, const Vector&, Vector& Q) const override {
    Q = load_(t) * f_tip_;
  }
  void applied_force_tangent(double, const Vector&, const Vector&, Sparse& Kq,
                             Sparse& Cv) const override {
    Kq.resize(n_dof(), n_dof());
    Cv.resize(n_dof(), n_dof());
  }
  void constraint_rate(double t, const Vector& q, Vector& phi_t) const override {
    // d/dt [B(θ(t)) q] at fixed q = θ̇ B,θ q
    const SliderRows s = beam_.slider_rows(motion_.theta(t));
    phi_t = motion_.theta_dot(t) * s.B_theta * q.segment<4>(s.first_dof);
  }
  std::vector<RigidCoordinate> rigid_coordinates() const override {
    return {{"theta", -1, true, -1, {}}};
  }
  std::vector<std::string> output_names() const override { return {"tip_w"}; }
  void outputs(double, const Vector& q, const Vector&, const Vector&, double* out) const override {
    out[0] = q(beam_.tip_w_dof());
  }
  void initial_state(Vector& q0, Vector& v0) const override {
    q0 = Vector::Zero(n_dof());
    v0 = Vector::Zero(n_dof());
  }
  double force_scale(double t, const Vector& q, const Vector&, const Vector& a) const override {
    const Vector terms = abs_mass_ * a.cwiseAbs() + abs_stiffness_ * q.cwiseAbs() +
                         std::abs(load_(t)) * f_tip_.cwiseAbs();
    return terms.lpNorm<Eigen::Infinity>();
  }
  void constraints(double t, const Vector& q, Vector& phi) const override {
    const SliderRows s = beam_.slider_rows(motion_.theta(t));
    phi = s.B * q.segment<4>(s.first_dof);
  }
  void constraint_jacobian(double t, const Vector&, Sparse& B) const override {
    B = beam_.slider_constraint(motion_.theta(t));
  }
  void constraint_acceleration_terms(double t, const Vector& q, const Vector& v,
                                     Vector& c) const override {
    // d²/dt² [B(θ) q] = B q̈ + 2 θ̇ B,θ q̇ + (θ̈ B,θ + θ̇² B,θθ) q
    const SliderRows s = beam_.slider_rows(motion_.theta(t));
    const double td = motion_.theta_dot(t), tdd = motion_.theta_ddot(t);
    const Eigen::Vector4d qe = q.segment<4>(s.first_dof), ve = v.segment<4>(s.first_dof);
    c = 2.0 * td * s.B_theta * ve + (tdd * s.B_theta + td * td * s.B_theta2) * qe;
  }

 private:
  const HermiteBeam& beam_;
  HarmonicMotion motion_;
  SmoothedStepLoad load_;
  Eigen::VectorXd f_tip_;
  Sparse abs_mass_, abs_stiffness_;  ///< |M|, |K| for force_scale
};

}  // namespace gmp
