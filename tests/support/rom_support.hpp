// Helpers for the runtime tests: running a database's scenario through the C interface, and the
// error measures of the validation (relative RMS and maximum, low/high-frequency split by FFT).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "common/mechanism/mechanism_input.hpp"
#include "gmp_runtime.h"
#include "reference/fom.hpp"

namespace gmp::test {

/// The first output (the slider beam's tip_w) at t = 0, h, 2h, ... of the scenario stored in the
/// database: its imposed coordinate's motion and each load's history, as gmp-sim runs it.
inline std::vector<double> run_rom(const std::string& db, gmp_interpolation interp,
                                   double t_end = -1) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  if (gmp_open(db.c_str(), interp, &rt, err, sizeof err) != GMP_OK) throw std::runtime_error(err);
  const MechanismSpec spec = parse_mechanism(gmp_input_text(rt), db);
  if (t_end <= 0) t_end = spec.integrator.t_end;
  const double h = gmp_step_size(rt);
  const long steps = step_count(t_end, h);
  const TimeFunction& m = spec.coordinates.at(0).motion;
  std::vector<std::pair<int, const TimeFunction*>> loads;
  for (const LoadSpec& l : spec.loads)
    loads.emplace_back(gmp_input_index(rt, l.name.c_str()), &l.history);
  const int no = gmp_n_outputs(rt);
  std::vector<double> w(steps + 1), y(no);
  double f[3];
  bool ok = true;
  auto set_loads = [&](double t) {
    for (const auto& [k, history] : loads)
      ok = ok && gmp_set_input(rt, k, history->value(t)) == GMP_OK;
  };
  m.evaluate(0.0, f);
  set_loads(0.0);
  ok = ok && gmp_reset(rt, 0.0, f[0], f[1], f[2]) == GMP_OK;
  gmp_get_outputs(rt, y.data(), no);
  w[0] = y[0];
  for (long k = 1; k <= steps && ok; ++k) {
    const double t = k * h;
    m.evaluate(t, f);
    set_loads(t);
    ok = ok && gmp_set_inputs(rt, f[0], f[1], f[2]) == GMP_OK && gmp_step(rt) == GMP_OK;
    gmp_get_outputs(rt, y.data(), no);
    w[k] = y[0];
  }
  if (!ok) {
    const std::string msg = gmp_error_message(rt);
    gmp_close(&rt);
    throw std::runtime_error(msg);
  }
  gmp_close(&rt);
  return w;
}

/// The first output of the full model (gmp-fom's) for the scenario stored in the database.
inline std::vector<double> run_fom(const std::string& db) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  if (gmp_open(db.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK)
    throw std::runtime_error(err);
  const MechanismSpec spec = parse_mechanism(gmp_input_text(rt), db);
  gmp_close(&rt);
  const Mechanism model(spec);
  std::vector<double> w;
  std::vector<double> y(model.output_names().size());
  simulate_model(model, spec.integrator.rho_inf, spec.integrator.step, spec.integrator.t_end,
                 [&](const DaeState& s) {
                   model.outputs(s.t, s.q, s.v, s.lambda, y.data());
                   w.push_back(y[0]);
                 });
  return w;
}

struct ErrorMeasures {
  double rms = 0, max = 0;   ///< relative to the reference's RMS and maximum
  double low = 0, high = 0;  ///< RMS of the error below / above the split frequency, relative
};

/// Error of `rom` against `ref` sampled every h seconds; the split is at `split_hz`.
inline ErrorMeasures error_measures(const std::vector<double>& rom, const std::vector<double>& ref,
                                    double h, double split_hz = 100.0) {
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
