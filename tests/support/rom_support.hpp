// Helpers for the runtime tests: running a database's scenario through the C interface, and the
// error measures of the validation (relative RMS and maximum, low/high-frequency split by FFT).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "common/input.hpp"
#include "gmp_runtime.h"
#include "reference/fom.hpp"

namespace gmp::test {

/// Tip displacement at t = 0, h, 2h, ... of the scenario stored in the database.
inline std::vector<double> run_rom(const std::string& db, gmp_interpolation interp, double t_end = -1) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  if (gmp_open(db.c_str(), interp, &rt, err, sizeof err) != GMP_OK) throw std::runtime_error(err);
  const Input in = parse_input(gmp_input_text(rt), db);
  if (t_end <= 0) t_end = in.integrator.t_end;
  const double h = gmp_step_size(rt);
  const long steps = step_count(t_end, h);
  const HarmonicMotion& m = in.motion;
  std::vector<double> w(steps + 1);
  gmp_reset(rt, 0.0, m.theta(0), m.theta_dot(0), m.theta_ddot(0), in.load(0));
  gmp_get_outputs(rt, &w[0], 1);
  for (long k = 1; k <= steps; ++k) {
    const double t = k * h;
    if (gmp_set_inputs(rt, m.theta(t), m.theta_dot(t), m.theta_ddot(t), in.load(t)) != GMP_OK ||
        gmp_step(rt) != GMP_OK) {
      const std::string msg = gmp_error_message(rt);
      gmp_close(&rt);
      throw std::runtime_error(msg);
    }
    gmp_get_outputs(rt, &w[k], 1);
  }
  gmp_close(&rt);
  return w;
}

/// Tip displacement of the full model for the scenario stored in the database.
inline std::vector<double> run_fom(const std::string& db) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  if (gmp_open(db.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) throw std::runtime_error(err);
  const Input in = parse_input(gmp_input_text(rt), db);
  gmp_close(&rt);
  std::vector<double> w;
  simulate_fom(in, in.integrator.t_end, [&](const DaeState& s, int tip) { w.push_back(s.q(tip)); });
  return w;
}

struct ErrorMeasures {
  double rms = 0, max = 0;  ///< relative to the reference's RMS and maximum
  double low = 0, high = 0; ///< RMS of the error below / above the split frequency, relative
};

/// Error of `rom` against `ref` sampled every h seconds; the split is at `split_hz`.
inline ErrorMeasures error_measures(const std::vector<double>& rom, const std::vector<double>& ref, double h,
                                    double split_hz = 100.0) {
  const size_t n = ref.size();
  if (rom.size() != n) throw std::runtime_error("series of different lengths");
  std::vector<double> e(n);
  double ref_sq = 0, ref_max = 0, e_sq = 0, e_max = 0;
  for (size_t i = 0; i < n; ++i) {
    e[i] = rom[i] - ref[i];
    ref_sq += ref[i] * ref[i];
    ref_max = std::max(ref_max, std::abs(ref[i]));
    e_sq += e[i] * e[i];
    e_max = std::max(e_max, std::abs(e[i]));
  }
  // Low-pass: the straight line through the end values plus the FFT low-pass of the rest (which
  // is then periodic, so the cut does not ring at the ends), as jobs/validate.py does.
  std::vector<double> rest(n), ramp(n);
  for (size_t i = 0; i < n; ++i) {
    ramp[i] = e[0] + (e[n - 1] - e[0]) * static_cast<double>(i) / static_cast<double>(n - 1);
    rest[i] = e[i] - ramp[i];
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, rest);
  for (size_t k = 0; k < spec.size(); ++k) {
    const size_t kk = std::min(k, n - k);  // frequency index of bin k
    if (kk / (n * h) >= split_hz) spec[k] = 0;
  }
  std::vector<double> low;
  fft.inv(low, spec);
  for (size_t i = 0; i < n; ++i) low[i] += ramp[i];
  double lo_sq = 0, hi_sq = 0;
  for (size_t i = 0; i < n; ++i) {
    lo_sq += low[i] * low[i];
    hi_sq += (e[i] - low[i]) * (e[i] - low[i]);
  }
  ErrorMeasures m;
  m.rms = std::sqrt(e_sq / ref_sq);
  m.max = e_max / ref_max;
  m.low = std::sqrt(lo_sq / ref_sq);
  m.high = std::sqrt(hi_sq / ref_sq);
  return m;
}

}  // namespace gmp::test
