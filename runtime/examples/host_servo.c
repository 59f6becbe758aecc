/* A host program that drives the reduced two-link arm through the plain C interface: its own PD
 * servo on each joint (case S of docs/cases.md, Kp = 60 N m/rad, Kd = 3 N m s/rad,
 * tracking the rest-to-rest profile of case P), computed from the runtime's θ and θ̇ and given as
 * each joint's generalized force NAME_force. This is how a controller is tested against the
 * reduced model: the controller runs in the host, at the host's rate, and sees the model's state.
 * The database's own servo gains must be 0 (then NAME_force is the whole joint torque):
 *   mpirun -np 2 build/bin/gmp-build inputs/two_link_arm_servo.toml -o arm_host.h5 \
 *     --set coordinates.theta1.servo.kp=0 --set coordinates.theta1.servo.kd=0 \
 *     --set coordinates.theta2.servo.kp=0 --set coordinates.theta2.servo.kd=0
 *   build/bin/gmp-host-servo arm_host.h5 OUT.csv
 * writes t and the database's outputs every step of the database's h for 2 s.
 * The host computes each torque from the state at the step's start and tells the runtime its
 * gradient, the servo's gains (gmp_set_force_gradient): the step then takes the torque implicitly,
 * as the database's own servo. Taken as it is (explicitly), the torque diverges on this arm, whose
 * joints see a condensed inertia of about 4e-5 kg m² (docs/validation.md "Several free coordinates"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gmp_runtime.h"

/* The reference θ_ref(t) = θ0 + Δ s(t/T), s = 10τ³ − 15τ⁴ + 6τ⁵ (then 1), and its rate. */
static void reference(double t, double theta0, double amplitude, double duration, double* ref,
                      double* rate) {
  const double tau = t / duration;
  if (tau >= 1.0) {
    *ref = theta0 + amplitude;
    *rate = 0.0;
    return;
  }
  *ref = theta0 + amplitude * tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
  *rate = amplitude / duration * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

int main(int argc, char** argv) {
  const double kp = 60.0, kd = 3.0, amplitude = 1.5707963267948966, duration = 1.0, t_end = 2.0;
  const double theta0[2] = {-1.5707963267948966, 0.0};
  char err[512];
  gmp_runtime* rt = NULL;
  int force[2], i, no;
  long k, steps;
  double h, theta[2], rate[2], zero[2] = {0.0, 0.0}, *y;
  FILE* out;
  if (argc != 3) {
    fprintf(stderr, "usage: %s DB.h5 OUT.csv\n", argv[0]);
    return 2;
  }
  /* 1. Open the database and look the inputs up once. */
  if (gmp_open(argv[1], GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) {
    fprintf(stderr, "gmp_open: %s\n", err);
    return 1;
  }
  if (gmp_n_coordinates(rt) != 2) {
    fprintf(stderr, "%s: the two-link arm has 2 rigid coordinates, this database %d\n", argv[1],
            gmp_n_coordinates(rt));
    gmp_close(&rt);
    return 1;
  }
  for (i = 0; i < 2; ++i) {
    char name[128];
    snprintf(name, sizeof name, "%s_force", gmp_coordinate_name_at(rt, i));
    if ((force[i] = gmp_input_index(rt, name)) < 0) {
      fprintf(stderr, "%s: no input %s (the joints must be free)\n", argv[1], name);
      gmp_close(&rt);
      return 1;
    }
    if (gmp_set_force_gradient(rt, i, kp, kd) != GMP_OK) {
      fprintf(stderr, "gmp_set_force_gradient: %s\n", gmp_error_message(rt));
      gmp_close(&rt);
      return 1;
    }
  }
  no = gmp_n_outputs(rt);
  y = malloc(sizeof(double) * (size_t)(no > 0 ? no : 1));
  out = fopen(argv[2], "w");
  if (!y || !out) {
    fprintf(stderr, "cannot write %s\n", argv[2]);
    free(y);
    gmp_close(&rt);
    return 1;
  }
  /* 2. Start hanging at rest, undeformed. */
  h = gmp_step_size(rt);
  steps = lround(t_end / h);
  if (gmp_reset_coordinates(rt, 0.0, theta0, zero, 2) != GMP_OK) {
    fprintf(stderr, "gmp_reset_coordinates: %s\n", gmp_error_message(rt));
    fclose(out);
    free(y);
    gmp_close(&rt);
    return 1;
  }
  fprintf(out, "t");
  for (i = 0; i < no; ++i) fprintf(out, ",%s", gmp_output_name(rt, i));
  fprintf(out, "\n");
  /* 3. The control loop: the servo's torques from the model's state, then one step. */
  for (k = 0; k <= steps; ++k) {
    const double t = k * h;
    gmp_get_outputs(rt, y, (size_t)no);
    fprintf(out, "%.17g", t);
    for (i = 0; i < no; ++i) fprintf(out, ",%.17g", y[i]);
    fprintf(out, "\n");
    if (k == steps) break;
    gmp_get_coordinates(rt, theta, rate, 2);
    for (i = 0; i < 2; ++i) {
      double ref, ref_rate;
      reference(t, theta0[i], amplitude, duration, &ref, &ref_rate);
      gmp_set_input(rt, force[i], kp * (ref - theta[i]) + kd * (ref_rate - rate[i]));
    }
    if (gmp_step(rt) != GMP_OK) {
      fprintf(stderr, "t = %g s: %s\n", t + h, gmp_error_message(rt));
      fclose(out);
      free(y);
      gmp_close(&rt);
      return 1;
    }
  }
  fclose(out);
  free(y);
  gmp_close(&rt);
  return 0;
}
