// The real-time contract: set_inputs, step and get_outputs do no heap allocation.
//
// Three independent witnesses: a counting replacement of the global operator new, a counting wrap
// of malloc/calloc/realloc (the test links the runtime statically with -Wl,--wrap=...), and
// Eigen's own guard (the runtime is compiled with EIGEN_RUNTIME_NO_MALLOC and assertions on, so
// an Eigen allocation while the guard is down aborts the test).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "gmp_runtime.h"

namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace

extern "C" {
void* __real_malloc(size_t);
void* __real_calloc(size_t, size_t);
void* __real_realloc(void*, size_t);
void* __wrap_malloc(size_t n) {
  if (g_counting) ++g_allocations;
  return __real_malloc(n);
}
void* __wrap_calloc(size_t n, size_t s) {
  if (g_counting) ++g_allocations;
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, size_t n) {
  if (g_counting) ++g_allocations;
  return __real_realloc(p, n);
}
}

void* operator new(size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = __real_malloc(n ? n : 1)) return p;  // counted once, here
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

namespace {

void run_steps(const char* name, gmp_interpolation interp) {
  const std::string path = std::string(GMP_DB_DIR) + "/" + name;
  char err[512];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(path.c_str(), interp, &rt, err, sizeof err), GMP_OK) << err;
  const int tip = gmp_input_index(rt, "tip");
  ASSERT_GE(tip, 0);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.2, 0.0, 0.0), GMP_OK);
  ASSERT_EQ(gmp_load_dofs(rt), GMP_OK)
      << gmp_error_message(rt);  // a set-up call: before the witnesses
  std::vector<double> q(gmp_n_dofs(rt));
  double w = 0, d[GMP_MAX_MODES], v[GMP_MAX_MODES];
  // The witnesses are armed only around the real-time calls.
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  gmp_status worst = GMP_OK;
  for (int k = 1; k <= 2000; ++k) {
    const double t = k * 2e-5;
    const double theta = 0.2 + 0.04 * std::sin(62.83185307179586 * t);
    if (gmp_set_inputs(rt, theta, 2.5 * std::cos(62.83185307179586 * t),
                       -157.9 * std::sin(62.83185307179586 * t)) != GMP_OK ||
        gmp_set_input(rt, tip, t) != GMP_OK || gmp_step(rt) != GMP_OK ||
        gmp_get_outputs(rt, &w, 1) != GMP_OK || gmp_get_state(rt, d, v, GMP_MAX_MODES) != GMP_OK ||
        gmp_get_dofs(rt, q.data(), q.size()) != GMP_OK)
      worst = GMP_ERR_SOLVER;
  }
  // A refused input must not allocate either (its message goes to a fixed buffer).
  gmp_set_inputs(rt, 10.0, 0, 0);
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  EXPECT_EQ(worst, GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(g_allocations, 0) << name << ": heap allocations in the step loop";
  EXPECT_NE(w, 0.0);
  gmp_close(&rt);
}

/// The witnesses armed for its lifetime: counts every allocation and makes Eigen's assert on one.
struct Armed {
  Armed() {
    g_allocations = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~Armed() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
  }
};

/// Opens a test database. @pre it exists (the fixture builds it).
gmp_runtime* open_database(const char* name, gmp_interpolation interp) {
  const std::string path = std::string(GMP_DB_DIR) + "/" + name;
  char err[512];
  gmp_runtime* rt = nullptr;
  EXPECT_EQ(gmp_open(path.c_str(), interp, &rt, err, sizeof err), GMP_OK) << err;
  return rt;
}

/// A mechanism database (version 2): the crank turning at 150 rad/s over its periodic grid, every
/// output read each step (the drive torque evaluates the θ equation).
void run_mechanism_steps(const char* name) {
  gmp_runtime* rt = open_database(name, GMP_INTERP_LINEAR);
  ASSERT_TRUE(rt);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 150.0, 0.0), GMP_OK);
  const int no = gmp_n_outputs(rt);
  std::vector<double> y(no);
  gmp_status worst = GMP_OK;
  {
    const Armed armed;
    for (int k = 1; k <= 2000; ++k) {  // 6 rad: across the grid's seam
      const double t = k * 2e-5;
      if (gmp_set_inputs(rt, 150.0 * t, 150.0, 0.0) != GMP_OK || gmp_step(rt) != GMP_OK ||
          gmp_get_outputs(rt, y.data(), no) != GMP_OK)
        worst = GMP_ERR_SOLVER;
    }
    for (int k = 2001; k <= 3000; ++k) {  // the fused call
      const double in[3] = {150.0 * k * 2e-5, 150.0, 0.0};
      if (gmp_step_io(rt, in, 3, y.data(), no) != GMP_OK) worst = GMP_ERR_SOLVER;
    }
    gmp_set_inputs(rt, NAN, 0, 0);
  }
  EXPECT_EQ(worst, GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(g_allocations, 0) << name << ": heap allocations in the step loop";
  gmp_close(&rt);
}

TEST(RealTime, AMechanismStepAndItsOutputsDoNotAllocate) { run_mechanism_steps("crank_np2.h5"); }
TEST(RealTime, SecondOrderOutputsDoNotAllocate) { run_mechanism_steps("crank_second_order.h5"); }

/// Case M: the crank free under its motor, Newton on θ and δ together, every output each step,
/// the host's force changed by index; with cubic interpolation on the general path, with linear
/// on the fixed-size kernel; with the modal prestress (the general path, its K3, K4 terms).
void run_free_steps(gmp_interpolation kind, const char* name = "crank_motor.h5") {
  gmp_runtime* rt = open_database(name, kind);
  ASSERT_TRUE(rt);
  const int force = gmp_input_index(rt, "phi1_force");
  ASSERT_GE(force, 0);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK);
  const int no = gmp_n_outputs(rt);
  std::vector<double> y(no);
  gmp_status worst = GMP_OK;
  {
    const Armed armed;
    for (int k = 1; k <= 3000; ++k)
      if (gmp_set_input(rt, force, 0.1 * std::sin(1e-2 * k)) != GMP_OK || gmp_step(rt) != GMP_OK ||
          gmp_get_outputs(rt, y.data(), no) != GMP_OK)
        worst = GMP_ERR_SOLVER;
    // The fused call with a fixed number of corrections (the hard real-time set-up).
    gmp_set_fixed_iterations(rt, 2);
    for (int k = 1; k <= 1000; ++k) {
      const double f = 0.05;
      if (gmp_step_io(rt, &f, 1, y.data(), no) != GMP_OK) worst = GMP_ERR_SOLVER;
    }
    gmp_set_input(rt, force, NAN);
    gmp_set_input(rt, 7, 0.0);
  }
  EXPECT_EQ(worst, GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(g_allocations, 0) << "heap allocations in the free coordinate's step loop";
  EXPECT_GT(y[0], 0.5) << "the motor turned the crank";
  gmp_close(&rt);
}

/// Several coordinates (the two-link arm, theta1 invariant, gravity with its prestress, stress
/// stiffening, second-order outputs): every input by index, the step, every output, the state and
/// the DOFs; the fused call; with linear and cubic interpolation.
void run_arm_steps(gmp_interpolation kind) {
  gmp_runtime* rt = open_database("arm.h5", kind);
  ASSERT_TRUE(rt);
  ASSERT_EQ(gmp_n_inputs(rt), 6);
  auto inputs = [](double t, double* in) {
    for (int i = 0; i < 2; ++i) {
      in[3 * i] = (i == 0 ? -M_PI / 2 : 0.0) + 0.3 * std::sin(2 * t);
      in[3 * i + 1] = 0.6 * std::cos(2 * t);
      in[3 * i + 2] = -1.2 * std::sin(2 * t);
    }
  };
  double in[6];
  inputs(0.0, in);
  for (int k = 0; k < 6; ++k) ASSERT_EQ(gmp_set_input(rt, k, in[k]), GMP_OK);
  ASSERT_EQ(gmp_reset_inputs(rt, 0.0), GMP_OK) << gmp_error_message(rt);
  ASSERT_EQ(gmp_load_dofs(rt), GMP_OK) << gmp_error_message(rt);
  std::vector<double> y(gmp_n_outputs(rt)), q(gmp_n_dofs(rt));
  double d[GMP_MAX_MODES], v[GMP_MAX_MODES], th[2], thd[2];
  gmp_status worst = GMP_OK;
  {
    const Armed armed;
    for (int s = 1; s <= 1000; ++s) {
      inputs(s * 1e-4, in);
      for (int k = 0; k < 6; ++k)
        if (gmp_set_input(rt, k, in[k]) != GMP_OK) worst = GMP_ERR_ARGUMENT;
      if (gmp_step(rt) != GMP_OK || gmp_get_outputs(rt, y.data(), y.size()) != GMP_OK ||
          gmp_get_state(rt, d, v, GMP_MAX_MODES) != GMP_OK ||
          gmp_get_dofs(rt, q.data(), q.size()) != GMP_OK ||
          gmp_get_coordinates(rt, th, thd, 2) != GMP_OK)
        worst = GMP_ERR_SOLVER;
    }
    for (int s = 1001; s <= 2000; ++s) {
      inputs(s * 1e-4, in);
      if (gmp_step_io(rt, in, 6, y.data(), y.size()) != GMP_OK) worst = GMP_ERR_SOLVER;
    }
    gmp_set_input(rt, 0, NAN);
    gmp_reset(rt, 0.0, 0.0, 0.0, 0.0);  // refused: several coordinates
  }
  EXPECT_EQ(worst, GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(g_allocations, 0) << "heap allocations in the several coordinates' step loop";
  EXPECT_NE(y[4], 0.0) << "the arm deflects";
  gmp_close(&rt);
}

TEST(RealTime, SeveralCoordinatesStepsDoNotAllocate) {
  run_arm_steps(GMP_INTERP_LINEAR);
  run_arm_steps(GMP_INTERP_CUBIC);
}

/// Case S, both joints free (servos in the step, the host's torque and its gradient as inputs):
/// Newton on the θ and δ equations, the fixed-iteration option and the fused call.
TEST(RealTime, SeveralFreeCoordinatesStepsDoNotAllocate) {
  for (gmp_interpolation kind : {GMP_INTERP_LINEAR, GMP_INTERP_CUBIC}) {
    gmp_runtime* rt = open_database("arm_servo.h5", kind);
    ASSERT_TRUE(rt);
    const int n = gmp_n_inputs(rt);
    ASSERT_EQ(n, 6);  // per joint NAME_force, NAME_ref, NAME_ref_dot
    const double theta0[2] = {-M_PI / 2, 0.0}, rate0[2] = {0.0, 0.0};
    auto inputs = [&](double t, double* in) {
      for (int i = 0; i < 2; ++i)
        in[3 * i] = 0.01, in[3 * i + 1] = theta0[i] + 0.3 * t, in[3 * i + 2] = 0.3;
    };
    double in[6];
    inputs(0.0, in);
    for (int k = 0; k < n; ++k) ASSERT_EQ(gmp_set_input(rt, k, in[k]), GMP_OK);
    ASSERT_EQ(gmp_set_force_gradient(rt, 1, 5.0, 0.1), GMP_OK);
    ASSERT_EQ(gmp_reset_coordinates(rt, 0.0, theta0, rate0, 2), GMP_OK) << gmp_error_message(rt);
    std::vector<double> y(gmp_n_outputs(rt));
    double th[2], thd[2];
    gmp_status worst = GMP_OK;
    {
      const Armed armed;
      for (int s = 1; s <= 500; ++s) {
        inputs(s * 1e-4, in);
        for (int k = 0; k < n; ++k)
          if (gmp_set_input(rt, k, in[k]) != GMP_OK) worst = GMP_ERR_ARGUMENT;
        if (gmp_step(rt) != GMP_OK || gmp_get_outputs(rt, y.data(), y.size()) != GMP_OK ||
            gmp_get_coordinates(rt, th, thd, 2) != GMP_OK)
          worst = GMP_ERR_SOLVER;
      }
      if (gmp_set_fixed_iterations(rt, 2) != GMP_OK) worst = GMP_ERR_ARGUMENT;
      for (int s = 501; s <= 1000; ++s) {
        inputs(s * 1e-4, in);
        if (gmp_step_io(rt, in, 6, y.data(), y.size()) != GMP_OK) worst = GMP_ERR_SOLVER;
      }
    }
    EXPECT_EQ(worst, GMP_OK) << gmp_error_message(rt);
    EXPECT_EQ(g_allocations, 0) << "heap allocations in the free coordinates' step loop";
    EXPECT_GT(th[0], theta0[0] + 0.01) << "the servo turns the shoulder";
    gmp_close(&rt);
  }
}

// Case M's database has the modal prestress (its input's): cubic steps on the general path, linear
// ones on the fixed-size kernel, both with K3 and K4.
TEST(RealTime, AFreeCoordinatesStepDoesNotAllocate) { run_free_steps(GMP_INTERP_CUBIC); }
TEST(RealTime, AFreeCoordinatesFixedSizeStepDoesNotAllocate) { run_free_steps(GMP_INTERP_LINEAR); }
TEST(RealTime, TheOtherPrestressStepsDoNotAllocate) {
  run_free_steps(GMP_INTERP_LINEAR, "crank_motor_tangent.h5");
  run_free_steps(GMP_INTERP_CUBIC, "crank_motor_tangent.h5");
  run_mechanism_steps("crank_modal.h5");  // an imposed coordinate's modal steps
}

/// External loads (their amplitudes set by name-index, the fused call with every input): case C
/// with gravity and a push (imposed), case M with a piston load (free, its modal prestress).
TEST(RealTime, StepsWithExternalLoadsDoNotAllocate) {
  gmp_runtime* c = open_database("crank_loaded.h5", GMP_INTERP_LINEAR);
  gmp_runtime* m = open_database("motor_loaded.h5", GMP_INTERP_LINEAR);
  ASSERT_TRUE(c && m);
  const int push = gmp_input_index(c, "push"), piston = gmp_input_index(m, "piston");
  ASSERT_EQ(gmp_n_inputs(c), 4);
  ASSERT_GE(push, 0);
  ASSERT_GE(piston, 0);
  ASSERT_EQ(gmp_reset(c, 0.0, 0.0, 150.0, 0.0), GMP_OK);
  ASSERT_EQ(gmp_reset(m, 0.0, 0.0, 0.0, 0.0), GMP_OK);
  std::vector<double> y(8);
  gmp_status worst = GMP_OK;
  {
    const Armed armed;
    for (int k = 1; k <= 1000; ++k) {
      const double t = k * 2e-5;
      if (gmp_set_inputs(c, 150.0 * t, 150.0, 0.0) != GMP_OK ||
          gmp_set_input(c, push, std::sin(t)) != GMP_OK || gmp_step(c) != GMP_OK ||
          gmp_get_outputs(c, y.data(), y.size()) != GMP_OK)
        worst = GMP_ERR_SOLVER;
      if (gmp_set_input(m, piston, 1.0) != GMP_OK || gmp_step(m) != GMP_OK ||
          gmp_get_outputs(m, y.data(), y.size()) != GMP_OK)
        worst = GMP_ERR_SOLVER;
    }
    for (int k = 1001; k <= 1500; ++k) {
      const double in[4] = {150.0 * k * 2e-5, 150.0, 0.0, 1.0}, inm[2] = {0.0, 1.0};
      if (gmp_step_io(c, in, 4, y.data(), y.size()) != GMP_OK ||
          gmp_step_io(m, inm, 2, y.data(), y.size()) != GMP_OK)
        worst = GMP_ERR_SOLVER;
    }
  }
  EXPECT_EQ(worst, GMP_OK) << gmp_error_message(c) << gmp_error_message(m);
  EXPECT_EQ(g_allocations, 0) << "heap allocations in the steps with loads";
  gmp_close(&c);
  gmp_close(&m);
}

TEST(RealTime, StepDoesNotAllocateLinear) { run_steps("1eig_1static.h5", GMP_INTERP_LINEAR); }
TEST(RealTime, StepDoesNotAllocateCubic) { run_steps("2eig.h5", GMP_INTERP_CUBIC); }

TEST(RealTime, TheWitnessesSeeAnAllocation) {
  // The counters are not dead: an allocation while armed is counted.
  // (Through volatile function pointers, so the compiler cannot elide the allocations.)
  void* (*volatile do_malloc)(size_t) = &std::malloc;
  void* (*volatile do_new)(size_t) = &::operator new;
  g_allocations = 0;
  g_counting = true;
  void* p = do_malloc(64);
  void* i = do_new(16);
  g_counting = false;
  std::free(p);
  ::operator delete(i);
  EXPECT_EQ(g_allocations, 2);
}

}  // namespace
