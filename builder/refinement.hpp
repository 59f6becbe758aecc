// The bookkeeping of grids for gmp-build (build_mechanism.cpp): the first grid split at breaks,
// and adaptive refinement by bisection.
// A candidate is an interval (by its left end) with its parent's error; a round computes the
// midpoint of every candidate, and an interval whose midpoint misses the tolerance gives its two
// halves to the next round, unless they would be narrower than twice the minimum spacing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <utility>
#include <vector>

#include "common/interpolation.hpp"

namespace gmp {

/// The first grid `x` (sorted) split at the coordinate's breaks (RigidCoordinate::breaks): every
/// break strictly inside [x.front(), x.back()] gets the pair b ± δ (δ = 1e-7 of the range, far below
/// the interpolation's break width, common/interpolation.hpp) instead of the grid's points within
/// `min_spacing` of it (the ends stay). `pairs` counts the breaks split.
inline std::vector<double> split_at_breaks(const std::vector<double>& x,
                                           const std::vector<double>& breaks, double min_spacing,
                                           int* pairs) {
  const double delta = 1e-7 * (x.back() - x.front());
  std::vector<double> inside;
  for (double b : breaks)
    if (b - delta > x.front() && b + delta < x.back()) inside.push_back(b);
  std::vector<double> out;
  for (size_t p = 0; p < x.size(); ++p) {
    const bool near = std::any_of(inside.begin(), inside.end(),
                                  [&](double b) { return std::abs(x[p] - b) < min_spacing; });
    if (!near || p == 0 || p + 1 == x.size()) out.push_back(x[p]);
  }
  for (double b : inside) {
    out.push_back(b - delta);
    out.push_back(b + delta);
  }
  std::sort(out.begin(), out.end());
  *pairs = static_cast<int>(inside.size());
  return out;
}

/// (left end, parent error) of an interval to bisect.
using Candidate = std::pair<double, double>;

/// This round's candidates: the largest parent errors first, at most `room` of them.
inline void select_candidates(std::vector<Candidate>& candidates, int room) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.second > b.second; });
  if (static_cast<int>(candidates.size()) > room)
    candidates.resize(static_cast<size_t>(std::max(room, 0)));
}

/// The verdicts of one round on its intervals.
struct Bisection {
  Bisection(double tolerance, double spacing) : tol(tolerance), min_spacing(spacing) {}
  double tol, min_spacing;
  std::vector<Candidate> next;  ///< the next round's candidates
  double worst = 0.0;           ///< the largest midpoint error of the round
  int stuck = 0;                ///< intervals above the tolerance that cannot be halved

  /// The interval [left, right] whose midpoint `mid` the interpolation misses by `error`.
  void judge(double left, double mid, double right, double error) {
    worst = std::max(worst, error);
    if (error <= tol) return;
    if (0.5 * (right - left) >= 2 * min_spacing) {
      next.emplace_back(left, error);
      next.emplace_back(mid, error);
    } else {
      ++stuck;
    }
  }

  /// The round's line on stderr (rank 0 calls it).
  void report(int round, size_t midpoints, size_t points) const {
    std::fprintf(
        stderr,
        "gmp-build: refinement round %d: %zu midpoints, %zu grid points, largest error %.3e; "
        "%d interval(s) above the tolerance at the minimum spacing\n",
        round, midpoints, points, worst, stuck);
  }
};

/// What the runtime's interpolation of a grid's per-point rows gives at θ, into out: `table`'s
/// kind for every value but [linear_begin, linear_end) (G1 and H), which the runtime always
/// interpolates linearly (`linear` is the same data, linear).
inline void interpolate_as_runtime(const Grid& grid, const Table& table, const Table& linear,
                                   double theta, int linear_begin, int linear_end,
                                   std::vector<double>& out, std::vector<double>& scratch) {
  int i = 0;
  double t = 0.0;
  grid.locate(theta, &i, &t);
  out.resize(static_cast<size_t>(table.size()));
  scratch.resize(out.size());
  table.value(i, t, out.data());
  linear.value(i, t, scratch.data());
  std::copy(scratch.begin() + linear_begin, scratch.begin() + linear_end,
            out.begin() + linear_begin);
}

/// Sorts a group's records by θ and returns each one's row in the sorted grid of every point.
template <class Record>
std::vector<int> rows_in_grid(const std::vector<double>& grid, std::vector<Record>& recs) {
  std::sort(recs.begin(), recs.end(),
            [](const Record& a, const Record& b) { return a.theta < b.theta; });
  std::vector<int> rows(recs.size());
  for (size_t r = 0; r < recs.size(); ++r)
    rows[r] =
        static_cast<int>(std::lower_bound(grid.begin(), grid.end(), recs[r].theta) - grid.begin());
  return rows;
}

}  // namespace gmp
