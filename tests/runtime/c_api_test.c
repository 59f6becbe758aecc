/* The C interface compiled as C (C99) and linked against the shared runtime: opens a database,
 * sets the tip load to 1 by name, runs its first steps with the slider fixed, checks statuses, the getters before gmp_reset and
 * the handle after gmp_close.
 * Usage: c_api_test DB.h5 */
#include <math.h>
#include <stdio.h>

#include "gmp_runtime.h"

int main(int argc, char** argv) {
  char err[512];
  gmp_runtime* rt = NULL;
  double w = 0.0, lo = 0.0, hi = 0.0;
  int k, tip;
  if (argc != 2) return 2;
  if (gmp_open("/nonexistent.h5", GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_ERR_FILE || rt) {
    fprintf(stderr, "a missing file was not refused\n");
    return 1;
  }
  if (gmp_open(argv[1], GMP_INTERP_CUBIC, &rt, err, sizeof err) != GMP_OK) {
    fprintf(stderr, "gmp_open: %s\n", err);
    return 1;
  }
  gmp_theta_range(rt, &lo, &hi);
  /* No state before gmp_reset: the getters say so. */
  if (gmp_get_outputs(rt, &w, 1) != GMP_ERR_STATE) {
    fprintf(stderr, "gmp_get_outputs before gmp_reset did not return GMP_ERR_STATE\n");
    return 1;
  }
  tip = gmp_input_index(rt, "tip");
  if (tip != 3 || gmp_input_index(rt, "no such input") != -1 ||
      gmp_set_input(rt, tip, 1.0) != GMP_OK) {
    fprintf(stderr, "the tip load is not input 3 or cannot be set\n");
    return 1;
  }
  if (gmp_reset(rt, 0.0, 0.5 * (lo + hi), 0.0, 0.0) != GMP_OK) return 1;
  for (k = 1; k <= 1000; ++k) {
    if (gmp_set_inputs(rt, 0.5 * (lo + hi), 0.0, 0.0) != GMP_OK || gmp_step(rt) != GMP_OK) {
      fprintf(stderr, "step %d: %s\n", k, gmp_error_message(rt));
      return 1;
    }
  }
  gmp_get_outputs(rt, &w, 1);
  printf("c_api_test: %d modes, h = %g s, tip w after 1000 steps = %.6e m\n", gmp_n_modes(rt),
         gmp_step_size(rt), w);
  /* The same by name and through the fused call, with one fixed Newton correction. */
  {
    double in[4], w2 = 0.0;
    if (gmp_n_inputs(rt) != 4 || gmp_coordinate_imposed(rt) != 1) return 1;
    in[0] = 0.5 * (lo + hi), in[1] = 0.0, in[2] = 0.0, in[3] = 1.0;
    if (gmp_set_fixed_iterations(rt, 1) != GMP_OK || gmp_step_io(rt, in, 4, &w2, 1) != GMP_OK ||
        gmp_last_iterations(rt) != 1) {
      fprintf(stderr, "gmp_step_io: %s\n", gmp_error_message(rt));
      return 1;
    }
  }
  if (!(w > 0.0) || !isfinite(w)) return 1;
  if (gmp_set_inputs(rt, hi + 1.0, 0.0, 0.0) != GMP_ERR_RANGE) return 1;
  /* Closing sets the handle to NULL: a second close and later calls are refused, not a crash. */
  gmp_close(&rt);
  if (rt != NULL) return 1;
  gmp_close(&rt);
  gmp_close(NULL);
  if (gmp_step(rt) != GMP_ERR_ARGUMENT || gmp_get_outputs(rt, &w, 1) != GMP_ERR_ARGUMENT) {
    fprintf(stderr, "calls on a closed handle were not refused\n");
    return 1;
  }
  return 0;
}
