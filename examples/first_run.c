/* The README's first run from C: opens the database of the motor-driven slider-crank (case M),
 * steps its 0.15 s and prints the last w_mid, which equals the last row of gmp-sim's output.
 *   mpirun -np 2 build/bin/gmp-build inputs/slider_crank_motor.toml -o crank.h5
 *   cc -std=c99 examples/first_run.c $(pkg-config --cflags --libs gmp_runtime) -o first_run
 *   ./first_run */
#include <gmp_runtime.h>
#include <stdio.h>

int main(void) {
  char err[512];
  gmp_runtime* rt = NULL;
  if (gmp_open("crank.h5", GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) {
    fprintf(stderr, "%s\n", err); /* names the file and what is wrong with it */
    return 1;
  }
  /* t0 = 0, the free crank's angle phi1 and rate; undeformed and at rest in the modes */
  const double phi1 = 0.0, phi1_dot = 0.0;
  gmp_reset_coordinates(rt, 0.0, &phi1, &phi1_dot, 1);
  double y[4];                     /* phi1, phi1_dot, w_mid, x_B: see gmp_output_name */
  for (int n = 0; n < 7500; ++n) { /* 0.15 s at the database's h = 2e-5 s */
    if (gmp_step(rt) != GMP_OK) {  /* a status and a message, never an abort */
      fprintf(stderr, "%s\n", gmp_error_message(rt));
      break;
    }
    gmp_get_outputs(rt, y, 4);
  }
  printf("t = %g s: w_mid = %.6g m\n", gmp_time(rt), y[2]);
  gmp_close(&rt);
  return 0;
}
