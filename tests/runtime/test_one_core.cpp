// The one core, on its way: the engine of several coordinates (TensorSimulator) steps a database
// of one coordinate, a grid of one axis, and gives what the one-coordinate engine (Simulator)
// gives, on its fixed-size kernels and on its general path. The engines share no code but the
// loader, the interpolation grids' data and the recurrences (AlphaStep), so each checks the
// other's tables, products and back-transformation.
//
// What the engine of several coordinates does not do yet for one coordinate (the drive torque
// and free coordinates, the modal prestress, the one-coordinate engine's cubic slopes and y0
// Hermite: docs/theory.md, "One core") keeps the other databases out of this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/mechanism/mechanism_input.hpp"
#include "runtime/database.hpp"
#include "runtime/simulator.hpp"
#include "runtime/tensor_simulator.hpp"

namespace {

using gmp::rt::Engine;

/// Every output of `steps` steps of both engines in the scenario of the database's input (the
/// coordinate's motion, the loads' histories): the largest difference over time relative to the
/// output's largest value (each output's worst; an output one engine has and the other not: ∞).
double largest_difference(Engine& a, Engine& b, int steps) {
  const gmp::MechanismSpec spec = gmp::parse_mechanism(a.database().input_text, a.database().path);
  const gmp::TimeFunction& motion = spec.coordinates.at(0).motion;
  std::vector<std::pair<int, const gmp::TimeFunction*>> loads;
  const std::vector<std::string>& names = a.input_names();
  for (const gmp::LoadSpec& l : spec.loads)
    for (size_t k = 0; k < names.size(); ++k)
      if (names[k] == l.name) loads.emplace_back(static_cast<int>(k), &l.history);
  const int no = a.database().n_out;
  EXPECT_EQ(a.input_names(), b.input_names());
  double in[3];
  auto set = [&](Engine& e, double t) {
    motion.evaluate(t, in);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(e.set_input(k, in[k]), GMP_OK) << e.message();
    for (const auto& [k, history] : loads)
      EXPECT_EQ(e.set_input(k, history->value(t)), GMP_OK) << e.message();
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
  // path); uniform, split, plain and adaptive grids; its tip load. The spin-up, imposed with
  // stress stiffening: the prestress's stiffness and force; a fixed basis; inertial static modes.
  const char* names[] = {"1eig.h5",          "1eig_1static.h5",    "2eig.h5",
                         "refine_51.h5",     "plain_201.h5",       "adaptive.h5",
                         "half.h5",          "many_modes.h5",      "spin_up.h5",
                         "spin_up_fixed.h5", "spin_up_inertial.h5"};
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
      // The one core must keep every number to 1e-9 of its peak. Measured: the slider beam's
      // within 1.1e-15; the spin-up's within 1.6e-10, on tip_u, its foreshortening (9e-14 m of
      // 6e-4 m, second order in δ), the rest within 5e-14.
      EXPECT_LT(d, 1e-9) << name << (fixed ? " (fixed-size kernels)" : " (general path)");
    }
  }
}

}  // namespace
