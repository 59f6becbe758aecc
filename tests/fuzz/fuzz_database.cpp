// libFuzzer target: the database loader and a few steps of the runtime, through the C interface.
// Any file must be refused with a status or open and step without a crash or sanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "gmp_runtime.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/gmp_fuzz_db_" + std::to_string(getpid()) + ".h5";
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  char err[512];
  gmp_runtime* rt = nullptr;
  if (gmp_open(path.c_str(), GMP_INTERP_CUBIC, &rt, err, sizeof err) == GMP_OK) {
    double lo = 0, hi = 0, w = 0;
    gmp_theta_range(rt, &lo, &hi);
    if (gmp_reset(rt, 0, 0.5 * (lo + hi), 0, 0) == GMP_OK)
      for (int k = 0; k < 20; ++k) {
        if (gmp_set_inputs(rt, lo + (hi - lo) * k / 19.0, 1.0, 0.0) != GMP_OK ||
            gmp_step(rt) != GMP_OK)
          break;
        gmp_get_outputs(rt, &w, 1);
      }
    gmp_close(&rt);
  }
  return 0;
}
