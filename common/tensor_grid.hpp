// Tensor-product grids over s = 1 … 3 rigid coordinates, and the interpolation of
// per-point arrays on them, for the runtime and the builder alike. Each axis is a Grid
// (interpolation.hpp: O(1) location on a uniform axis, breaks); a periodic axis holds one period
// without its end and wraps. Points are numbered row-major, the last axis fastest:
//   p = ((i_0 n_1 + i_1) n_2 + i_2).
//
// Multilinear interpolation is exact for every function that is affine in each coordinate
// separately (a + b x + c y + d x y ...). Tensor-product cubic Hermite interpolation takes at each
// point the value and, for every set of axes, the mixed derivative over that set, each estimated
// axis by axis with the three-point parabolas of interpolation.hpp (one-sided at an axis's ends
// and beside breaks; across the seam of a periodic axis); it is exact for every function that is
// quadratic in each coordinate separately (x² y² included), and C¹ away from breaks. Along a
// break the interpolant is linear in that coordinate, as in one dimension. Evaluation writes into
// caller-provided storage and never allocates.
//
// contiguous_block cuts a list of points into balanced contiguous blocks, one per group of ranks.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/interpolation.hpp"

namespace gmp {

/// The most rigid coordinates a grid has.
inline constexpr int kMaxAxes = 3;

/// The block [first, last) of `count` points that group g of `groups` owns: contiguous, in order,
/// sizes differing by at most one (a group may own none when there are more groups than points).
inline std::pair<long, long> contiguous_block(long count, int groups, int g) {
  auto first = [&](int k) {
    return static_cast<long>((static_cast<long double>(count) * k) / groups);
  };
  return {first(g), first(g + 1)};
}

/// Where a point lies: per axis, the interval i and the local coordinate t ∈ [0, 1].
struct TensorCell {
  std::array<int, kMaxAxes> i{};
  std::array<double, kMaxAxes> t{};
};

class TensorGrid {
 public:
  struct Axis {
    std::vector<double>
        points;  ///< strictly increasing; a periodic axis: one period without its end
    bool periodic = false;
    double period = 0.0;  ///< periodic: > points.back() − points.front()
  };

  /// @throws std::invalid_argument for no axis or more than kMaxAxes, an axis of fewer than two
  /// points or not increasing, a period not beyond the axis's span, or a
  /// periodic axis with breaks.
  explicit TensorGrid(std::vector<Axis> axes) : axes_(std::move(axes)) {
    if (axes_.empty() || axes_.size() > kMaxAxes)
      throw std::invalid_argument("a tensor grid has 1 to 3 axes");
    for (const Axis& a : axes_) {
      const size_t n = a.points.size();
      if (n < 2) throw std::invalid_argument("an axis needs 2 points");
      for (size_t k = 1; k < n; ++k)
        if (!(a.points[k] > a.points[k - 1]))
          throw std::invalid_argument("an axis's points must increase strictly");
      std::vector<double> closed = a.points;
      if (a.periodic) {
        if (!(a.period > a.points.back() - a.points.front()))
          throw std::invalid_argument("a periodic axis's period must exceed its span");
        closed.push_back(a.points.front() + a.period);
      }
      grids_.emplace_back(std::move(closed));
      if (a.periodic)
        for (int k = 0; k + 1 < grids_.back().size(); ++k)
          if (grids_.back().is_break(k))
            throw std::invalid_argument("a periodic axis may not have breaks");
    }
    for (const Axis& a : axes_) inv_period_.push_back(a.periodic ? 1.0 / a.period : 0.0);
    stride_.assign(axes_.size(), 1);
    for (int d = static_cast<int>(axes_.size()) - 2; d >= 0; --d)
      stride_[d] = stride_[d + 1] * count(d + 1);
  }

  int dims() const { return static_cast<int>(axes_.size()); }
  /// Points of axis d (a periodic axis without its closing copy).
  int count(int d) const { return static_cast<int>(axes_[d].points.size()); }
  long points() const { return stride_[0] * count(0); }
  bool periodic(int d) const { return axes_[d].periodic; }
  /// Axis d as a Grid (a periodic axis closed one period on).
  const Grid& axis(int d) const { return grids_[d]; }
  /// The flat index of the point with axis indices idx (a periodic axis's index n is its 0).
  long index(const int* idx) const {
    long p = 0;
    for (int d = 0; d < dims(); ++d) p += stride_[d] * (idx[d] == count(d) ? 0 : idx[d]);
    return p;
  }
  long stride(int d) const { return stride_[d]; }

  /// The cell holding θ (dims() coordinates); a periodic coordinate is first wrapped into its
  /// period. False outside the grid on a non-periodic axis.
  bool locate(const double* theta, TensorCell* cell) const {
    for (int d = 0; d < dims(); ++d) {
      double x = theta[d];
      const Axis& a = axes_[d];
      if (a.periodic && std::isfinite(x)) {
        const double s = x - a.points.front();
        if (!(s >= 0.0 && s < a.period))
          x = a.points.front() + s - a.period * std::floor(s * inv_period_[d]);
      }
      if (!grids_[d].locate(x, &cell->i[d], &cell->t[d])) return false;
    }
    return true;
  }

 private:
  std::vector<Axis> axes_;
  std::vector<Grid> grids_;
  std::vector<double> inv_period_;  ///< 1 / period of a periodic axis (no division in a step)
  std::vector<long> stride_;
};

/// One per-point array of `size` values on a TensorGrid ([points × size], row-major).
class TensorTable {
 public:
  TensorTable() = default;
  /// values: [points × size] (taken over when moved in).
  TensorTable(const TensorGrid& grid, std::vector<double> values, int size, Interpolation kind)
      : grid_(&grid), size_(size), cubic_(kind == Interpolation::cubic) {
    if (values.size() != static_cast<size_t>(grid.points()) * size)
      throw std::invalid_argument("a tensor table needs points × size values");
    const int s = grid.dims();
    d_.assign(cubic_ ? (1u << s) : 1u, std::vector<double>());
    d_[0] = std::move(values);
    if (!cubic_) return;
    // The mixed derivative over each set of axes: the one over the set without its highest axis,
    // differentiated along that axis.
    for (unsigned mask = 1; mask < (1u << s); ++mask) {
      int top = 0;
      for (int d = 0; d < s; ++d)
        if (mask & (1u << d)) top = d;
      d_[mask] = differentiate(d_[mask & ~(1u << top)], top);
    }
  }

  /// Cubic Hermite along the one axis of `grid` with the given slopes ([points × size], d/dθ of
  /// each value: exact sensitivities, not estimated from neighbours); breaks stay linear.
  TensorTable(const TensorGrid& grid, std::vector<double> values, std::vector<double> slopes,
              int size)
      : grid_(&grid), size_(size), cubic_(true) {
    if (grid.dims() != 1 || values.size() != static_cast<size_t>(grid.points()) * size ||
        slopes.size() != values.size())
      throw std::invalid_argument("given slopes need one axis, and points × size of each");
    d_ = {std::move(values), std::move(slopes)};
  }

  int size() const { return size_; }

  /// The interpolant in `cell`, into out[size].
  void value(const TensorCell& cell, double* out) const {
    const std::array<int, kMaxAxes> none{};
    derivative(cell, none.data(), out);
  }
  /// The first `count` values of the interpolant in `cell` (0 < count ≤ size), into out[count]:
  /// the columns a step needs when the others are not.
  void value(const TensorCell& cell, double* out, int count) const {
    const std::array<int, kMaxAxes> none{};
    derivative(cell, none.data(), out, count);
  }

  /// A derivative of the interpolant in `cell`, into out[size]: of order order[d] ∈ {0, 1, 2}
  /// along each axis d (all 0: the value). Within a cell the interpolant is a polynomial (linear
  /// or cubic per axis), so its derivatives are exact ones of it; linear interpolation has no
  /// second derivative along an axis (0).
  void derivative(const TensorCell& cell, const int* order, double* out) const {
    derivative(cell, order, out, size_);
  }
  /// The same for the `count` values from column `first` on, into out[first, first + count) (the
  /// other values of out untouched): the columns a step needs when the others are not.
  void derivative(const TensorCell& cell, const int* order, double* out, int count,
                  int first = 0) const {
    const int s = grid_->dims();
    if (!cubic_ && std::all_of(order, order + s, [](int o) { return o == 0; })) {
      linear_value(cell, out + first, count, first);
      return;
    }
    const int end = first + count;
    for (int j = first; j < end; ++j) out[j] = 0.0;
    // Per axis the weights of the cell's lower and upper point, for the value and (cubic) the slope.
    std::array<std::array<double, 2>, kMaxAxes> wv{}, ws{};
    for (int d = 0; d < s; ++d) {
      const double t = cell.t[d], w = grid_->axis(d).width(cell.i[d]);
      const int o = order[d];
      ws[d] = {0.0, 0.0};
      if (!cubic_ || grid_->axis(d).is_break(cell.i[d])) {
        wv[d] = o == 0   ? std::array<double, 2>{1.0 - t, t}
                : o == 1 ? std::array<double, 2>{-1.0 / w, 1.0 / w}
                         : std::array<double, 2>{0.0, 0.0};
      } else {  // the Hermite basis and its derivatives in θ = θ_i + w t
        const double t2 = t * t, t3 = t2 * t;
        if (o == 0) {
          wv[d] = {2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2};
          ws[d] = {w * (t3 - 2 * t2 + t), w * (t3 - t2)};
        } else if (o == 1) {
          wv[d] = {(6 * t2 - 6 * t) / w, (-6 * t2 + 6 * t) / w};
          ws[d] = {3 * t2 - 4 * t + 1, 3 * t2 - 2 * t};
        } else {
          wv[d] = {(12 * t - 6) / (w * w), (-12 * t + 6) / (w * w)};
          ws[d] = {(6 * t - 4) / w, (6 * t - 2) / w};
        }
      }
    }
    const unsigned corners = 1u << s, masks = static_cast<unsigned>(d_.size());
    for (unsigned c = 0; c < corners; ++c) {
      int idx[kMaxAxes];
      for (int d = 0; d < s; ++d) idx[d] = cell.i[d] + ((c >> d) & 1u);
      const size_t at = static_cast<size_t>(grid_->index(idx)) * size_;
      for (unsigned mask = 0; mask < masks; ++mask) {
        double w = 1.0;
        for (int d = 0; d < s && w != 0.0; ++d) {
          const unsigned up = (c >> d) & 1u;
          w *= (mask & (1u << d)) ? ws[d][up] : wv[d][up];
        }
        if (w == 0.0) continue;
        const double* v = d_[mask].data() + at;
        for (int j = first; j < end; ++j) out[j] += w * v[j];
      }
    }
  }

 private:
  const TensorGrid* grid_ = nullptr;
  int size_ = 0;
  bool cubic_ = false;

  /// The multilinear interpolant's value, the step's case: the same sums as derivative()'s, in
  /// the same order (so the same bits), without its Hermite weights.
  void linear_value(const TensorCell& cell, double* out, int count, int first) const {
    const int s = grid_->dims();
    const double* f = d_[0].data() + first;
    if (s == 1) {
      int up = cell.i[0] + 1;
      const double* a = f + static_cast<size_t>(grid_->index(cell.i.data())) * size_;
      const double* b = f + static_cast<size_t>(grid_->index(&up)) * size_;
      const double wa = 1.0 - cell.t[0], wb = cell.t[0];
      if (wb == 0.0)
        for (int j = 0; j < count; ++j) out[j] = 0.0 + wa * a[j];
      else if (wa == 0.0)
        for (int j = 0; j < count; ++j) out[j] = 0.0 + wb * b[j];
      else
        for (int j = 0; j < count; ++j) out[j] = 0.0 + wa * a[j] + wb * b[j];
      return;
    }
    for (int j = 0; j < count; ++j) out[j] = 0.0;
    for (unsigned c = 0; c < (1u << s); ++c) {
      int idx[kMaxAxes];
      double w = 1.0;
      for (int d = 0; d < s && w != 0.0; ++d) {
        const unsigned up = (c >> d) & 1u;
        idx[d] = cell.i[d] + static_cast<int>(up);
        w *= up ? cell.t[d] : 1.0 - cell.t[d];
      }
      if (w == 0.0) continue;
      for (int d = 0; d < s; ++d) idx[d] = cell.i[d] + static_cast<int>((c >> d) & 1u);
      const double* v = f + static_cast<size_t>(grid_->index(idx)) * size_;
      for (int j = 0; j < count; ++j) out[j] += w * v[j];
    }
  }
  std::vector<std::vector<double>> d_;  ///< per set of axes (bit d: axis d), the mixed derivative

  /// The derivative along axis d of `f` at every point: the three-point parabola within each piece
  /// between breaks (one-sided at its ends; the secant of a two-point piece; 0 for a lone point),
  /// cyclic on a periodic axis.
  std::vector<double> differentiate(const std::vector<double>& f, int d) const {
    const TensorGrid& g = *grid_;
    const Grid& ax = g.axis(d);
    const int n = g.count(d);
    const long stride = g.stride(d), lines = g.points() / n;
    std::vector<double> out(f.size(), 0.0);
    std::vector<double> x(n), y(n);
    for (int k = 0; k < n; ++k) x[k] = ax.at(k);
    const double period = g.periodic(d) ? ax.at(n) - ax.at(0) : 0.0;
    for (long line = 0; line < lines; ++line) {
      // The line's first point: every index but d's, from `line` (the other axes in order).
      const long base = (line / stride) * stride * n + line % stride;
      for (int j = 0; j < size_; ++j) {
        for (int k = 0; k < n; ++k) y[k] = f[static_cast<size_t>(base + k * stride) * size_ + j];
        for (int k = 0; k < n; ++k) {
          double m;
          if (period > 0.0) {
            const int a = (k + n - 1) % n, c = (k + 1) % n;
            const double xa = k == 0 ? x[a] - period : x[a], xc = k == n - 1 ? x[c] + period : x[c];
            m = parabola_slope(xa, x[k], xc, y[a], y[k], y[c], x[k]);
          } else {
            int lo = k, hi = k;
            while (lo > 0 && !ax.is_break(lo - 1)) --lo;
            while (hi + 1 < n && !ax.is_break(hi)) ++hi;
            if (hi == lo) {
              m = 0.0;
            } else if (hi == lo + 1) {
              m = (y[hi] - y[lo]) / (x[hi] - x[lo]);
            } else {
              const int a = std::clamp(k - 1, lo, hi - 2);
              m = parabola_slope(x[a], x[a + 1], x[a + 2], y[a], y[a + 1], y[a + 2], x[k]);
            }
          }
          out[static_cast<size_t>(base + k * stride) * size_ + j] = m;
        }
      }
    }
    return out;
  }
};

}  // namespace gmp
