// The scenario as data (common/scenario.hpp) and its one rule for changes: each change checked
// against the time functions' closed forms (docs/cases.md), all or nothing, order-independent, and
// refused with the key and the reason where the input file would refuse it.
#include "common/scenario.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace gmp {
namespace {

using K = TimeFunction::Kind;

/// A slider beam's scenario: the slide θ imposed, harmonic about 0.2 m; a tip load stepping to
/// 1 over 0.2 s; with `free`, also a free angle φ without a servo.
Scenario slider(bool free = false) {
  Scenario s;
  Scenario::Coordinate theta;
  theta.name = "theta", theta.has_motion = true, theta.start = 0.2;
  theta.motion.kind = K::harmonic, theta.motion.initial = 0.2, theta.motion.amplitude = 0.04,
  theta.motion.frequency = 10.0;
  Scenario::Coordinate phi;
  phi.name = "phi", phi.imposed = false, phi.start = 0.5, phi.start_rate = 3.0;
  s.coordinates = {theta};
  if (free) s.coordinates.push_back(phi);
  TimeFunction step;
  step.kind = K::smoothed_step, step.amplitude = 1.0, step.duration = 0.2;
  s.loads = {{"tip", step}};
  s.t_end = 0.3, s.step = 2e-5, s.rho_inf = 0.9;
  return s;
}

/// f, ḟ, f̈ of a function at t.
std::vector<double> at(const TimeFunction& f, double t) {
  double d[3];
  f.evaluate(t, d);
  return {d[0], d[1], d[2]};
}

std::string error_of(Scenario& s, const std::vector<std::string>& sets) {
  try {
    s.set(sets, "--set");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, ANewAmplitudeAndFrequencyGiveTheHarmonicClosedForm) {
  Scenario s = slider();
  s.set({"coordinates.theta.motion.amplitude=0.05", "coordinates.theta.motion.frequency=5"},
        "--set");
  const double t = 0.013, w = 2 * M_PI * 5;
  const std::vector<double> got = at(s.coordinates[0].motion, t);
  EXPECT_DOUBLE_EQ(got[0], 0.2 + 0.05 * std::sin(w * t));
  EXPECT_DOUBLE_EQ(got[1], 0.05 * w * std::cos(w * t));
  EXPECT_DOUBLE_EQ(got[2], -0.05 * w * w * std::sin(w * t));
}

TEST(Scenario, AChangedKindNeedsTheParametersItDoesNotShareAndNothingChangesWithout) {
  Scenario s = slider();
  const std::string e = error_of(
      s, {"coordinates.theta.motion.kind=speed_ramp_cosine", "coordinates.theta.motion.speed=0.5"});
  EXPECT_NE(e.find("kind \"speed_ramp_cosine\" also needs duration"), std::string::npos) << e;
  EXPECT_NE(e.find("--set coordinates.theta.motion.kind=speed_ramp_cosine"), std::string::npos)
      << e;
  EXPECT_EQ(at(s.coordinates[0].motion, 0.013), at(slider().coordinates[0].motion, 0.013))
      << "a refused change leaves the scenario as it was";
  // Given both, in either order: ḟ = v (1 − cos(π t / T)) / 2 up to T, f(0) = initial.
  Scenario a = slider(), b = slider();
  a.set({"coordinates.theta.motion.kind=\"speed_ramp_cosine\"",
         "coordinates.theta.motion.speed=0.5", "coordinates.theta.motion.duration=0.1"},
        "--set");
  b.set({"coordinates.theta.motion.duration=0.1", "coordinates.theta.motion.speed=0.5",
         "coordinates.theta.motion.kind=speed_ramp_cosine"},
        "--set");
  const double t = 0.04, w = M_PI / 0.1;
  EXPECT_DOUBLE_EQ(at(a.coordinates[0].motion, t)[0], 0.2 + 0.25 * (t - std::sin(w * t) / w));
  EXPECT_DOUBLE_EQ(at(a.coordinates[0].motion, t)[1], 0.25 * (1 - std::cos(w * t)));
  EXPECT_EQ(at(a.coordinates[0].motion, t), at(b.coordinates[0].motion, t)) << "order-independent";
  EXPECT_EQ(a.coordinates[0].motion.amplitude, 0.0) << "the old kind's amplitude is dropped";
}

TEST(Scenario, AKindThatSharesTheParametersKeepsThem) {
  Scenario s = slider();
  s.set({"loads.tip.history.kind=rest_to_rest"}, "--set");  // amplitude and duration kept
  const double tau = 0.07 / 0.2;
  EXPECT_DOUBLE_EQ(at(s.loads[0].history, 0.07)[0],
                   10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5));
  EXPECT_DOUBLE_EQ(at(s.loads[0].history, 0.5)[0], 1.0);
}

TEST(Scenario, ALoadIsNamedByIndexOrByName) {
  Scenario a = slider(), b = slider();
  a.set({"loads[0].history.amplitude=2"}, "--set");
  b.set({"loads.tip.history.amplitude=2"}, "--set");
  EXPECT_DOUBLE_EQ(at(a.loads[0].history, 0.1)[0], 2 * 0.5 * (1 - std::cos(M_PI * 0.1 / 0.2)));
  EXPECT_EQ(at(a.loads[0].history, 0.1), at(b.loads[0].history, 0.1));
  Scenario c = slider();
  EXPECT_NE(error_of(c, {"loads[1].history.amplitude=2"}).find("not a key of the scenario"),
            std::string::npos);
}

TEST(Scenario, WhatTheInputFileRefusesIsRefusedWithTheKeyAndTheReason) {
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"loads[0].history.frequency=2"},
       "loads[0].history.frequency: is not used by kind \"smoothed_step\", which takes: initial, "
       "amplitude, duration"},
      {{"coordinates.theta.motion.initial=0.3"},
       "coordinates.theta.motion: starts at 0.3, but the coordinate is at 0.2 at t = 0"},
      {{"coordinates.phi.motion.amplitude=1"}, "not a key of the scenario"},
      {{"bodies.beam.E=3"}, "bodies.beam.E=3: not a key of the scenario; it takes integrator.step"},
      {{"coordinates.theta.motion.amplitude=abc"}, "not a finite number"},
      {{"coordinates.theta.motion.amplitude=nan"}, "not a finite number"},
      {{"coordinates.theta.motion.amplitude=1e400"}, "not a finite number"},
      {{"coordinates.theta.motion.kind=sine"}, "unknown kind; the kinds are constant, harmonic"},
      {{"coordinates.theta.motion.frequency=-1"}, "frequency: must be >= 0 Hz, got -1"},
      {{"loads[0].history.duration=0"}, "duration: must be > 0 s, got 0"},
      {{"integrator.step=0"}, "integrator.step: must be > 0 s, got 0"},
      {{"integrator.rho_inf=1.5"}, "integrator.rho_inf: must lie in [0, 1], got 1.5"},
      {{"integrator.t_end=-2"}, "integrator.t_end: must be > 0 s, got -2"},
      {{"integrator.step"}, "integrator.step: not KEY=VALUE"},
      // all or nothing: a good assignment before a bad one is not kept
      {{"integrator.step=1e-5", "integrator.rho_inf=2"}, "integrator.rho_inf: must lie in [0, 1]"},
  };
  for (const auto& [sets, want] : cases) {
    Scenario s = slider();
    const std::string e = error_of(s, sets);
    EXPECT_NE(e.find(want), std::string::npos) << "got: " << e << "\nwanted: " << want;
    EXPECT_EQ(e.rfind("--set", 0), 0u) << e;
    EXPECT_EQ(s.step, 2e-5);
    EXPECT_EQ(s.rho_inf, 0.9);
    EXPECT_EQ(at(s.coordinates[0].motion, 0.013), at(slider().coordinates[0].motion, 0.013));
    EXPECT_EQ(at(s.loads[0].history, 0.1), at(slider().loads[0].history, 0.1));
  }
}

TEST(Scenario, AnImposedRateAtTheStartMovesOnlyWhenNoCoordinateIsFree) {
  Scenario s = slider();  // θ̇(0) = A 2π f
  s.set({"coordinates.theta.motion.frequency=5"}, "--set");
  EXPECT_DOUBLE_EQ(s.coordinates[0].start_rate, 0.04 * 2 * M_PI * 5);
  Scenario m = slider(true);
  const std::string e = error_of(m, {"coordinates.theta.motion.frequency=5"});
  EXPECT_NE(e.find("coordinates.theta.motion: its rate at t = 0 moves from 2.513274123 to "
                   "1.256637061, which changes the free coordinates' start rates"),
            std::string::npos)
      << e;
  EXPECT_NE(
      error_of(m, {"coordinates.phi.motion.amplitude=1"}).find("coordinate phi has no motion"),
      std::string::npos);
  m.set({"coordinates.theta.motion.amplitude=0.02", "coordinates.theta.motion.frequency=20"},
        "--set");  // the same rate at t = 0
  EXPECT_EQ(m.coordinates[1].start_rate, 3.0);
}

TEST(Scenario, TheIntegratorAndTheEndTimeChangeByTheSameRule) {
  Scenario s = slider();
  s.set({"integrator.step=1e-4", "integrator.rho_inf=0.5", "integrator.t_end=2"}, "--set");
  EXPECT_EQ(s.step, 1e-4);
  EXPECT_EQ(s.rho_inf, 0.5);
  EXPECT_EQ(s.t_end, 2.0);
}

}  // namespace
}  // namespace gmp
