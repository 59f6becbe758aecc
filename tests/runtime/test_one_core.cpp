// The one core, on its way: the engine of several coordinates (TensorSimulator) steps a database
// of one coordinate, a grid of one axis, and gives what the one-coordinate engine (Simulator)
// gives, on its fixed-size kernels and on its general path. The engines share no code but the
// loader, the interpolation grids' data and the recurrences (AlphaStep), so each checks the
// other's tables, products and back-transformation.
//
// What the engine of several coordinates does not do yet for one coordinate (measured on the
// fixture, docs/theory.md "One core") keeps the other databases out of this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/database.hpp"
#include "runtime/simulator.hpp"
#include "runtime/tensor_simulator.hpp"

namespace {

using gmp::rt::Engine;

/// The imposed motion: a periodic coordinate turns at 150 rad/s; another sweeps its grid's range
/// and back, θ = lo + (hi − lo)(1 − cos ωt)/2, with its exact rates.
void motion(const Engine& e, double t, double* in) {
  double lo = 0, hi = 0;
  e.coordinate_range(0, &lo, &hi);
  if (e.database().periodic) {
    in[0] = 150.0 * t, in[1] = 150.0, in[2] = 0.0;
    return;
  }
  const double a = 0.5 * (hi - lo), w = 2 * M_PI * 20.0;  // 20 Hz, inside the range at every t
  in[0] = lo + a * (1 - std::cos(w * t)), in[1] = a * w * std::sin(w * t);
  in[2] = a * w * w * std::cos(w * t);
}

/// Every output of `steps` steps of both engines, the loads' amplitudes at 1: the largest
/// difference over time relative to the output's largest value (each output's worst).
double largest_difference(Engine& a, Engine& b, int steps) {
  const int n_in = static_cast<int>(a.input_names().size()), no = a.database().n_out;
  EXPECT_EQ(a.input_names(), b.input_names());
  double in[3];
  auto set = [&](Engine& e, double t) {
    motion(e, t, in);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(e.set_input(k, in[k]), GMP_OK) << e.message();
    for (int k = 3; k < n_in; ++k) EXPECT_EQ(e.set_input(k, 1.0), GMP_OK) << e.message();
  };
  set(a, 0.0), set(b, 0.0);
  EXPECT_EQ(a.reset_from_inputs(0.0), GMP_OK) << a.message();
  EXPECT_EQ(b.reset_from_inputs(0.0), GMP_OK) << b.message();
  std::vector<double> ya(no), yb(no), diff(no, 0.0), peak(no, 0.0);
  for (int n = 1; n <= steps; ++n) {
    const double t = n * a.step_size();
    set(a, t), set(b, t);
    EXPECT_EQ(a.step(), GMP_OK) << a.message();
    EXPECT_EQ(b.step(), GMP_OK) << b.message();
    a.outputs(ya.data()), b.outputs(yb.data());
    for (int k = 0; k < no; ++k) {
      if (std::isnan(ya[k]) != std::isnan(yb[k])) diff[k] = INFINITY;  // one engine has no value
      if (std::isnan(ya[k]) || std::isnan(yb[k])) continue;
      diff[k] = std::max(diff[k], std::abs(ya[k] - yb[k]));
      peak[k] = std::max(peak[k], std::abs(ya[k]));
    }
  }
  double worst = 0;
  for (int k = 0; k < no; ++k) worst = std::max(worst, peak[k] > 0 ? diff[k] / peak[k] : diff[k]);
  return worst;
}

TEST(OneCore, TheEngineOfSeveralCoordinatesStepsOneAsTheOneCoordinateEngineDoes) {
  // The slider beam's mode sets: 1, 2 and 16 modes (the fixed-size kernels and the general
  // path); uniform, split, plain and adaptive grids; its tip load.
  const char* names[] = {"1eig.h5",      "1eig_1static.h5", "2eig.h5", "refine_51.h5",
                         "plain_201.h5", "adaptive.h5",     "half.h5", "many_modes.h5"};
  for (const char* name : names) {
    const std::string path = std::string(GMP_DB_DIR) + "/" + name;
    for (bool fixed : {true, false}) {
      gmp::rt::Simulator one(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
      one.set_fixed_size(fixed);
      gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
      ASSERT_TRUE(one.imposed()) << name;
      const double d = largest_difference(one, several, 2000);
      std::printf("  %-28s %-10s %2d modes: largest difference %.2e of the output's peak\n", name,
                  fixed ? "fixed-size" : "general", one.n_modes(), d);
      EXPECT_LT(d, 1e-12) << name << (fixed ? " (fixed-size kernels)" : " (general path)");
    }
  }
}

}  // namespace
