// The force elements of a free rigid coordinate θ (a joint angle or slide): a motor, a PD servo
// and a linear spring-damper, summed. One definition for the full model (common/mechanism) and the
// reduced runtime, which reads the parameters from the database (common/database_schema.hpp).
// Header-only; evaluating it never allocates.
#pragma once

namespace gmp {

struct CoordinateLaw {
  bool motor = false;
  double stall_torque = 0.0, no_load_speed = 0.0;  ///< T = T_stall (1 − θ̇ / Ω_0)
  bool servo = false;
  double kp = 0.0, kd = 0.0;  ///< T = Kp (θ_ref − θ) + Kd (θ̇_ref − θ̇)
  bool spring = false;
  double stiffness = 0.0, damping = 0.0, rest = 0.0;  ///< T = −k (θ − rest) − c θ̇

  bool any() const { return motor || servo || spring; }

  /// The generalized force at θ, θ̇ with the servo's reference θ_ref, θ̇_ref; k = −∂Q/∂θ and
  /// d = −∂Q/∂θ̇.
  double force(double th, double thd, double ref, double ref_dot, double* k, double* d) const {
    double Q = 0.0;
    *k = *d = 0.0;
    if (motor) {
      Q += stall_torque * (1.0 - thd / no_load_speed);
      *d += stall_torque / no_load_speed;
    }
    if (servo) {
      Q += kp * (ref - th) + kd * (ref_dot - thd);
      *k += kp, *d += kd;
    }
    if (spring) {
      Q += -stiffness * (th - rest) - damping * thd;
      *k += stiffness, *d += damping;
    }
    return Q;
  }
};

}  // namespace gmp
