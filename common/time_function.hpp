// Scalar functions of time with their first two derivatives: the imposed motions, reference
// profiles and load histories of the cases (docs/cases.md).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace gmp {

struct TimeFunction {
  enum class Kind {
    constant,  ///< f = initial
    harmonic,  ///< f = initial + amplitude sin(2π frequency t)
    smoothed_step,  ///< f = initial + amplitude (1 − cos(π t / duration)) / 2, then initial + amplitude
    speed_ramp_cosine,  ///< ḟ = speed (1 − cos(π t / duration)) / 2, then speed; f(0) = initial
    speed_ramp_cycloidal,  ///< ḟ = speed (t/T − sin(2π t/T) / 2π), then speed; f(0) = initial
    rest_to_rest,  ///< f = initial + amplitude s(t / duration), s = 10τ³ − 15τ⁴ + 6τ⁵, then s = 1
  };
  Kind kind = Kind::constant;
  double initial = 0.0, amplitude = 0.0, frequency = 0.0, speed = 0.0, duration = 1.0;

  /// Names as the input files spell them, in Kind order.
  static const std::vector<std::string>& kind_names() {
    static const std::vector<std::string> n = {
        "constant",    "harmonic", "smoothed_step", "speed_ramp_cosine", "speed_ramp_cycloidal",
        "rest_to_rest"};
    return n;
  }

  /// The parameters a kind takes besides `initial`, as the input files spell them.
  static std::vector<std::string> parameters(Kind k) {
    switch (k) {
      case Kind::harmonic:
        return {"amplitude", "frequency"};
      case Kind::smoothed_step:
      case Kind::rest_to_rest:
        return {"amplitude", "duration"};
      case Kind::speed_ramp_cosine:
      case Kind::speed_ramp_cycloidal:
        return {"speed", "duration"};
      case Kind::constant:
        break;
    }
    return {};
  }

  /// The parameter of that name (initial, amplitude, frequency, speed, duration); nullptr if none.
  double* parameter(const std::string& name) {
    if (name == "initial") return &initial;
    if (name == "amplitude") return &amplitude;
    if (name == "frequency") return &frequency;
    if (name == "speed") return &speed;
    if (name == "duration") return &duration;
    return nullptr;
  }

  /// f(t), ḟ(t), f̈(t) into d[0..2].
  void evaluate(double t, double d[3]) const {
    const double T = duration;
    d[0] = initial, d[1] = 0.0, d[2] = 0.0;
    switch (kind) {
      case Kind::constant:
        d[0] = initial, d[1] = 0.0, d[2] = 0.0;
        return;
      case Kind::harmonic: {
        const double w = 2.0 * M_PI * frequency;
        d[0] = initial + amplitude * std::sin(w * t);
        d[1] = amplitude * w * std::cos(w * t);
        d[2] = -amplitude * w * w * std::sin(w * t);
        return;
      }
      case Kind::smoothed_step:
        if (t <= 0.0) {
          d[0] = initial, d[1] = 0.0, d[2] = 0.0;
        } else if (t >= T) {
          d[0] = initial + amplitude, d[1] = 0.0, d[2] = 0.0;
        } else {
          const double w = M_PI / T;
          d[0] = initial + 0.5 * amplitude * (1.0 - std::cos(w * t));
          d[1] = 0.5 * amplitude * w * std::sin(w * t);
          d[2] = 0.5 * amplitude * w * w * std::cos(w * t);
        }
        return;
      case Kind::speed_ramp_cosine: {
        const double w = M_PI / T;
        if (t <= T) {
          d[0] = initial + 0.5 * speed * (t - std::sin(w * t) / w);
          d[1] = 0.5 * speed * (1.0 - std::cos(w * t));
          d[2] = 0.5 * speed * w * std::sin(w * t);
        } else {
          d[0] = initial + 0.5 * speed * T + speed * (t - T);
          d[1] = speed, d[2] = 0.0;
        }
        return;
      }
      case Kind::speed_ramp_cycloidal: {
        const double w = 2.0 * M_PI / T;
        if (t <= T) {
          d[0] = initial + speed / T * (0.5 * t * t + (std::cos(w * t) - 1.0) / (w * w));
          d[1] = speed / T * (t - std::sin(w * t) / w);
          d[2] = speed / T * (1.0 - std::cos(w * t));
        } else {
          d[0] = initial + speed * (t - 0.5 * T);
          d[1] = speed, d[2] = 0.0;
        }
        return;
      }
      case Kind::rest_to_rest: {
        const double tau = std::min(std::max(t / T, 0.0), 1.0);
        const double t2 = tau * tau, t3 = t2 * tau;
        d[0] = initial + amplitude * (10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2);
        d[1] = amplitude / T * (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2);
        d[2] = amplitude / (T * T) * (60.0 * tau - 180.0 * t2 + 120.0 * t3);
        return;
      }
    }
  }
  double value(double t) const {
    double d[3];
    evaluate(t, d);
    return d[0];
  }
};

}  // namespace gmp
