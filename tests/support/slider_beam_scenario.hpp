// The slider beam's imposed slide θ(t) and tip load F(t) (slider_beam.md), for the direct DAE of
// the tests (slider_beam_dae.hpp); the inputs describe them as time functions (common/time_function.hpp).
#pragma once

#include <cmath>

namespace gmp {

/// θ(t) = mean + amplitude sin(2π frequency t), with its first two time derivatives.
struct HarmonicMotion {
  double mean = 0.0, amplitude = 0.0, frequency = 0.0;

  double omega() const { return 2.0 * M_PI * frequency; }
  double theta(double t) const { return mean + amplitude * std::sin(omega() * t); }
  double theta_dot(double t) const { return amplitude * omega() * std::cos(omega() * t); }
  double theta_ddot(double t) const {
    return -amplitude * omega() * omega() * std::sin(omega() * t);
  }
};

/// F(t) = F0 (1 − cos(π t / rise_time)) / 2 for t < rise_time, F0 after.
struct SmoothedStepLoad {
  double amplitude = 0.0, rise_time = 1.0;

  double operator()(double t) const {
    if (t <= 0.0) return 0.0;
    if (t >= rise_time) return amplitude;
    return 0.5 * amplitude * (1.0 - std::cos(M_PI * t / rise_time));
  }
};

}  // namespace gmp
