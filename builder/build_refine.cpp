// Steps 5 and 7 of gmp-build (build_steps.hpp): adaptive refinement of the grid, by rounds of bisection
// (builder/refinement.hpp), for one coordinate and for each axis of a tensor grid.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "builder/build_steps.hpp"
#include "builder/build_tables.hpp"
#include "builder/collective.hpp"
#include "builder/refinement.hpp"
#include "common/error.hpp"
#include "common/interpolation.hpp"
#include "common/tensor_grid.hpp"

namespace gmp {

using build::all_gather;
using build::compare;
using build::fingerprint;
using build::fingerprint_sign;
using build::flat_size;
using build::flatten;
using build::flip_flat;
using build::invariants;

/// The points, computed (compute), their flattened tables and fingerprints gathered into `summary`
/// on every rank, and their records kept in refined_ for the final pass.
void MechanismBuilder::measure_tensor(const std::vector<Eigen::VectorXd>& points,
                                      const std::string& label, int stride,
                                      std::map<std::vector<double>, std::vector<double>>& summary) {
  const size_t before = recs_.size();
  compute(points, label);
  std::vector<double> mine;
  if (grank_ == 0)
    for (size_t r = before; r < recs_.size(); ++r) {
      const std::vector<double> f = flatten(recs_[r]), p = fingerprint(recs_[r], M_);
      mine.insert(mine.end(), recs_[r].thetas.data(), recs_[r].thetas.data() + S_);
      mine.insert(mine.end(), f.begin(), f.end());
      mine.insert(mine.end(), p.begin(), p.end());
    }
  const std::vector<double> got = all_gather(world_, mine);
  for (size_t at = 0; at < got.size(); at += S_ + stride)
    summary[std::vector<double>(got.begin() + at, got.begin() + at + S_)] =
        std::vector<double>(got.begin() + at + S_, got.begin() + at + S_ + stride);
  for (size_t r = before; r < recs_.size(); ++r)
    refined_.emplace(Checkpoint::key(recs_[r].thetas), std::move(recs_[r]));
  recs_.resize(before);
}

// 2'. Adaptive refinement of a tensor grid (several coordinates, refine_tol > 0), per axis: a
//     round inserts midpoints into a gridded axis's point list, every other axis kept, so the
//     grid stays a tensor product, which the runtime's interpolation needs (cells refined alone
//     would leave hanging points). An interval of an axis misses the tolerance when, on any line
//     along the axis through the other axes' points, the interpolation of the neighbours misses
//     the quasi-static responses (invariants) at the midpoint. Every point is walked from the
//     initial pose, so a point is the same whichever grid it is computed for: the rounds' records
//     are kept (`refined`) for the final pass, which tracks the modes along the final grid.
void MechanismBuilder::refine_tensor_grid() {
  if (!(S_ > 1 && b_.refine_tol > 0)) return;
  const int n_out = static_cast<int>(model_.output_info().size()),
            n_load = static_cast<int>(load_info_.size());
  const int width = static_cast<int>(flat_size(nd_, n_out, n_load, S_));
  const int fp_rows = std::min(n_, 64),
            stride = width + 2 * fp_rows * nd_;  // the tables, then the fingerprint
  // Each coordinate's largest rate and acceleration over the run: from its motion if imposed or
  // servo-driven (sampled), from its motor's no-load speed, else 0.
  std::vector<double> rate(S_, 0.0), accel(S_, 0.0);
  for (int i = 0; i < S_; ++i) {
    const CoordinateSpec& cs = spec_.coordinates.at(i);
    if (coords_[i].imposed || cs.servo) {
      for (int k = 0; k <= 2000; ++k) {
        double f[3];
        cs.motion.evaluate(spec_.integrator.t_end * k / 2000, f);
        rate[i] = std::max(rate[i], std::abs(f[1]));
        accel[i] = std::max(accel[i], std::abs(f[2]));
      }
    } else if (cs.motor) {
      rate[i] = cs.no_load_speed;
    }
  }
  std::map<std::vector<double>, std::vector<double>>
      summary;  // every point so far: its flattened tables
  measure_tensor(path_, "gmp-build refinement, the first grid (rank 0's block)", stride, summary);
  std::vector<std::vector<Candidate>> candidates(S_);
  std::vector<double> spacing(S_, 0.0);
  for (int a = 0; a < S_; ++a) {
    const AxisSpec& x = red_.axes[a];
    if (x.invariant) continue;
    const double span_a = x.periodic ? 2 * M_PI : x.range[1] - x.range[0];
    spacing[a] = b_.min_spacing > 0 ? b_.min_spacing : 1e-4 * span_a;
    const int n_a = static_cast<int>(axes_[a].size());
    for (int p = 0; p < (x.periodic ? n_a : n_a - 1); ++p) {
      const double right = p + 1 < n_a ? axes_[a][p + 1] : axes_[a][0] + 2 * M_PI;
      if (right - axes_[a][p] >= 2 * spacing[a]) candidates[a].emplace_back(axes_[a][p], 1e300);
    }
  }
  if (rank_ == 0)
    std::fprintf(
        stderr,
        "  refinement per axis measures the outputs' quasi-static responses (the coordinates' "
        "largest rates and accelerations over the run)\n");
  for (int round = 1;; ++round) {
    bool any = false;
    for (int a = 0; a < S_; ++a)
      any = refine_tensor_axis(a, round, candidates, spacing, rate, accel, summary) || any;
    if (!any) break;
  }
  tensor_path();
  N_ = static_cast<int>(path_.size());
  if (rank_ == 0) {
    std::string grids;
    for (int i = 0; i < S_; ++i) grids += (i ? " x " : "") + std::to_string(axes_[i].size());
    std::fprintf(stderr, "  refined grid: %s = %d points\n", grids.c_str(), N_);
  }
}

/// One round on axis a of a tensor grid: its candidates' midpoints on every line along it,
/// measured, judged and inserted; false if the axis had nothing to refine.
bool MechanismBuilder::refine_tensor_axis(
    int a, int round, std::vector<std::vector<Candidate>>& candidates,
    const std::vector<double>& spacing, const std::vector<double>& rate,
    const std::vector<double>& accel, std::map<std::vector<double>, std::vector<double>>& summary) {
  const int n_out = static_cast<int>(model_.output_info().size()),
            n_load = static_cast<int>(load_info_.size());
  const int width = static_cast<int>(flat_size(nd_, n_out, n_load, S_));
  const int fp_rows = std::min(n_, 64),
            stride = width + 2 * fp_rows * nd_;  // the tables, then the fingerprint
  // Every point of the grid whose coordinate a is x and the others those of `line` (indices into
  // their axes, a's own ignored).
  auto at = [&](const std::vector<int>& line, int a, double x) {
    std::vector<double> th(S_);
    for (int i = 0; i < S_; ++i) th[i] = i == a ? x : axes_[i][line[i]];
    return th;
  };
  if (candidates[a].empty()) return false;
  const bool periodic = red_.axes[a].periodic;
  long others = 1, total = 1;
  for (int i = 0; i < S_; ++i)
    total *= static_cast<long>(axes_[i].size()),
        others *= i == a ? 1 : static_cast<long>(axes_[i].size());
  const int room = static_cast<int>((b_.max_points - total) / others);
  if (room <= 0) {
    candidates[a].clear();
    return false;
  }
  select_candidates(candidates[a], room);
  std::sort(candidates[a].begin(), candidates[a].end());
  // The axis closed one period on, the midpoints and their intervals.
  std::vector<double> xs = axes_[a];
  if (periodic) xs.push_back(axes_[a][0] + 2 * M_PI);
  std::vector<double> mids, lefts, rights;
  for (const Candidate& c : candidates[a]) {
    const size_t i = std::lower_bound(xs.begin(), xs.end(), c.first) - xs.begin();
    lefts.push_back(xs[i]);
    rights.push_back(xs[i + 1]);
    mids.push_back(0.5 * (xs[i] + xs[i + 1]));
  }
  // Every line along axis a (the other axes' points, row-major), and the midpoints on each.
  std::vector<std::vector<int>> lines(1, std::vector<int>(S_, 0));
  for (int i = 0; i < S_; ++i) {
    if (i == a) continue;
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& l : lines)
      for (int k = 0; k < static_cast<int>(axes_[i].size()); ++k)
        next.push_back(l), next.back()[i] = k;
    lines = std::move(next);
  }
  std::vector<Eigen::VectorXd> points;
  for (const std::vector<int>& l : lines)
    for (double m : mids) {
      const std::vector<double> th = at(l, a, m);
      points.push_back(Eigen::Map<const Eigen::VectorXd>(th.data(), S_));
    }
  measure_tensor(points,
                 "gmp-build refinement round " + std::to_string(round) + ", " + coords_[a].name +
                     " (rank 0's block)",
                 stride, summary);
  // The scales: each response's largest size on the grid; then each interval's error, the
  // worst over the lines.
  std::vector<double> scale;
  for (const auto& [th, f] : summary) {
    const std::vector<double> v = invariants(f.data(), nd_, n_out, n_load, S_, rate, accel);
    scale.resize(v.size(), 0.0);
    for (size_t j = 0; j < v.size(); ++j) scale[j] = std::max(scale[j], std::abs(v[j]));
  }
  std::vector<double> error(mids.size(), 0.0), value(stride);
  const Grid line_grid(xs);
  for (const std::vector<int>& l : lines) {
    // The line's tables in one basis: each point's modes follow the previous one's (the
    // modes are tracked here as the final pass tracks them along its path).
    std::vector<std::vector<double>> line;
    for (double x : xs) {
      line.push_back(summary.at(at(l, a, x == xs.back() && periodic ? axes_[a][0] : x)));
      if (line.size() > 1)
        flip_flat(line.back(),
                  fingerprint_sign(line[line.size() - 2].data() + width, line.back().data() + width,
                                   fp_rows, nd_),
                  nd_, n_out, n_load, S_, fp_rows);
    }
    std::vector<double> flat;
    for (const std::vector<double>& f : line) flat.insert(flat.end(), f.begin(), f.end());
    const Table table(line_grid, flat, stride,
                      b_.refine_cubic ? Interpolation::cubic : Interpolation::linear, periodic);
    for (size_t k = 0; k < mids.size(); ++k) {
      int i = 0;
      double t = 0.0;
      line_grid.locate(mids[k], &i, &t);
      table.value(i, t, value.data());
      const std::vector<double> xi = invariants(value.data(), nd_, n_out, n_load, S_, rate, accel);
      std::vector<double> exact = summary.at(at(l, a, mids[k]));  // following its left neighbour
      const size_t left = std::lower_bound(xs.begin(), xs.end(), lefts[k]) - xs.begin();
      flip_flat(exact,
                fingerprint_sign(line[left].data() + width, exact.data() + width, fp_rows, nd_),
                nd_, n_out, n_load, S_, fp_rows);
      const std::vector<double> xe = invariants(exact.data(), nd_, n_out, n_load, S_, rate, accel);
      for (size_t j = 0; j < xe.size(); ++j)
        if (scale[j] > 0) error[k] = std::max(error[k], std::abs(xi[j] - xe[j]) / scale[j]);
    }
  }
  Bisection verdict(b_.refine_tol, spacing[a]);
  for (size_t k = 0; k < mids.size(); ++k) verdict.judge(lefts[k], mids[k], rights[k], error[k]);
  axes_[a].insert(axes_[a].end(), mids.begin(), mids.end());
  std::sort(axes_[a].begin(), axes_[a].end());
  long points_now = 1;
  for (int i = 0; i < S_; ++i) points_now *= static_cast<long>(axes_[i].size());
  if (rank_ == 0) {
    std::fprintf(stderr, "  (%s) ", coords_[a].name.c_str());
    verdict.report(round, mids.size(), static_cast<size_t>(points_now));
  }
  candidates[a] = std::move(verdict.next);
  return true;
}

/// One coordinate: rounds of bisection of the grid's intervals (builder/build_mechanism.hpp).
void MechanismBuilder::refine_one_coordinate() {
  if (!(b_.refine_tol > 0)) return;
  const int n_out = static_cast<int>(model_.output_info().size());
  const int n_load = static_cast<int>(load_info_.size());
  // The coordinate's largest rate and acceleration over the run: from its motion if imposed
  // (sampled), else from its motor's no-load speed (the acceleration then unknown: 0).
  double rate_max = 0, accel_max = 0;
  const CoordinateSpec& cs = spec_.coordinates.at(0);
  if (coords_[0].imposed) {
    for (int k = 0; k <= 2000; ++k) {
      double f[3];
      cs.motion.evaluate(spec_.integrator.t_end * k / 2000, f);
      rate_max = std::max(rate_max, std::abs(f[1]));
      accel_max = std::max(accel_max, std::abs(f[2]));
    }
  } else if (cs.motor) {
    rate_max = cs.no_load_speed;
  }
  if (rank_ == 0)
    std::fprintf(stderr,
                 "  refinement measures the outputs' quasi-static responses at rate %g and "
                 "acceleration %g\n",
                 rate_max, accel_max);
  std::vector<Candidate> candidates;
  const int intervals0 = red_.periodic ? N_ : N_ - 1;
  for (int p = 0; p < intervals0; ++p) {
    const double right = p + 1 < N_ ? grid_[p + 1] : grid_[0] + 2 * M_PI;
    if (right - grid_[p] >= 2 * min_spacing_) candidates.emplace_back(grid_[p], 1e300);
  }
  int rounds = 0;
  while (!candidates.empty()) {
    const int room = b_.max_points - static_cast<int>(all_.size());
    if (room <= 0) break;
    select_candidates(candidates, room);
    std::sort(candidates.begin(), candidates.end());  // by position: the midpoints' blocks
    // The grid before this round, closed one period on for a periodic coordinate.
    std::vector<double> coarse_x = all_;
    std::vector<double> flat;
    for (const auto& v : summary_) flat.insert(flat.end(), v.begin(), v.end());
    if (red_.periodic) {
      coarse_x.push_back(all_.front() + 2 * M_PI);
      flat.insert(flat.end(), summary_.front().begin(), summary_.front().end());
    }
    std::vector<double> mids, lefts, rights;
    std::vector<int> left_owner;
    for (const auto& c : candidates) {
      const size_t i =
          std::lower_bound(coarse_x.begin(), coarse_x.end(), c.first) - coarse_x.begin();
      lefts.push_back(coarse_x[i]);
      rights.push_back(coarse_x[i + 1]);
      mids.push_back(0.5 * (coarse_x[i] + coarse_x[i + 1]));
      left_owner.push_back(owner_of_[i]);
    }
    ++rounds;
    const size_t before = recs_.size();
    {
      std::vector<Eigen::VectorXd> points;
      for (double x : mids) points.push_back(Eigen::VectorXd::Constant(1, x));
      compute(points, "gmp-build refinement round " + std::to_string(rounds));
    }
    // Each midpoint's modes follow its left neighbour's (already tracked).
    std::vector<int> dst(mids.size());
    for (size_t k = 0; k < mids.size(); ++k) {
      int h = 0;
      while (block(static_cast<int>(mids.size()), h + 1) <= static_cast<int>(k)) ++h;
      dst[k] = h;
    }
    try {
      const std::map<int, Eigen::MatrixXd> left = exchange(lefts, left_owner, dst);
      const int q0b = block(static_cast<int>(mids.size()), g_);
      for (size_t r = before; r < recs_.size(); ++r) {
        Eigen::VectorXd sign, mac;
        compare(M_, left.at(q0b + static_cast<int>(r - before)), recs_[r].psi, &sign, &mac);
        flip_modes(recs_[r], sign);
      }
    } catch (const std::exception& e) {
      err_ = e.what();
    }
    if (any_failed(world_, err_)) throw Error("");
    gather_one(before);
    // The error of each interval: the worst relative error of a table at its midpoint.
    const Grid coarse(coarse_x);
    const int width = static_cast<int>(flat_size(nd_, n_out, n_load, 1));
    const Table table(coarse, flat, width,
                      b_.refine_cubic ? Interpolation::cubic : Interpolation::linear,
                      red_.periodic);
    const Table table_linear(coarse, flat, width, Interpolation::linear);
    // The scales: each output's largest quasi-static response on the grid (per load case).
    std::vector<double> scale;
    for (const auto& v : summary_) {
      const std::vector<double> x =
          invariants(v.data(), nd_, n_out, n_load, 1, {rate_max}, {accel_max});
      scale.resize(x.size(), 0.0);
      for (size_t j = 0; j < x.size(); ++j) scale[j] = std::max(scale[j], std::abs(x[j]));
    }
    std::vector<double> interp(width), interp_linear(width);
    Bisection round(b_.refine_tol, min_spacing_);
    const int q2 = nd_ * nd_;
    for (size_t k = 0; k < mids.size(); ++k) {
      interpolate_as_runtime(coarse, table, table_linear, mids[k], 2 * q2, 4 * q2, interp,
                             interp_linear);
      const std::vector<double>& exact =
          summary_[std::lower_bound(all_.begin(), all_.end(), mids[k]) - all_.begin()];
      const std::vector<double> xe =
          invariants(exact.data(), nd_, n_out, n_load, 1, {rate_max}, {accel_max});
      const std::vector<double> xi =
          invariants(interp.data(), nd_, n_out, n_load, 1, {rate_max}, {accel_max});
      double e = 0;
      for (size_t j = 0; j < xe.size(); ++j)
        if (scale[j] > 0) e = std::max(e, std::abs(xi[j] - xe[j]) / scale[j]);
      round.judge(lefts[k], mids[k], rights[k], e);
    }
    if (rank_ == 0) round.report(rounds, mids.size(), all_.size());
    candidates = std::move(round.next);
  }
}

}  // namespace gmp
