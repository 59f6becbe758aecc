// A C++ simulator embedding the runtime (jobs/test_embedding.sh): opens a database, holds the
// slider still under the tip load (its "tip" input, 1 N) and steps; prints the tip displacement. Usage: consumer DB.h5
#include <cmath>
#include <cstdio>
#include <memory>

#include "gmp_runtime.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  char err[512];
  gmp_runtime* raw = nullptr;
  if (gmp_open(argv[1], GMP_INTERP_CUBIC, &raw, err, sizeof err) != GMP_OK) {
    std::fprintf(stderr, "gmp_open: %s\n", err);
    return 1;
  }
  auto close = [](gmp_runtime* rt) { gmp_close(&rt); };
  const std::unique_ptr<gmp_runtime, decltype(close)> rt(raw, close);
  double lo = 0, hi = 0, w = 0;
  gmp_theta_range(rt.get(), &lo, &hi);
  const double theta = 0.5 * (lo + hi);
  if (gmp_set_input(rt.get(), gmp_input_index(rt.get(), "tip"), 1.0) != GMP_OK ||
      gmp_reset(rt.get(), 0.0, theta, 0.0, 0.0) != GMP_OK)
    return 1;
  for (int k = 1; k <= 1000; ++k)
    if (gmp_set_inputs(rt.get(), theta, 0.0, 0.0) != GMP_OK || gmp_step(rt.get()) != GMP_OK) {
      std::fprintf(stderr, "step %d: %s\n", k, gmp_error_message(rt.get()));
      return 1;
    }
  gmp_get_outputs(rt.get(), &w, 1);
  std::printf("consumer.cpp: tip w after 1000 steps = %.6e m\n", w);
  return w > 0 && std::isfinite(w) ? 0 : 1;
}
