// Interpolation of per-point database arrays in θ, shared by the runtime (which steps with it)
// and the builder (whose adaptive refinement measures its error). The interval is found in O(1)
// on a uniform grid (O(log N) bisection otherwise), and each array is interpolated piecewise
// linearly (the paper's choice) or by cubic Hermite polynomials with three-point slopes (C¹,
// third order), or, where the database stores a quantity's exact θ-slope, by cubic Hermite
// polynomials with those slopes (fourth order). Evaluation writes into caller-provided storage and never allocates.
//
// An interval narrower than kBreakFraction of the grid's range is a break: the quantities may
// jump across it (G1 and H where the slider crosses an element node; gmp-build --split-nodes
// puts such a pair of points θ_k ± δ around every node). It is interpolated linearly, and the
// cubic slopes of the points on either side come from their own side only, so a jump or a kink
// of the data inside a break does not spoil the neighbouring intervals.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace gmp {

enum class Interpolation { linear, cubic };

/// Intervals narrower than this fraction of the θ range are breaks (see above).
inline constexpr double kBreakFraction = 1e-6;

class Grid {
 public:
  /// @pre at least two strictly increasing points (the database loader checks this).
  explicit Grid(std::vector<double> theta) : x_(std::move(theta)) {
    const int n = static_cast<int>(x_.size());
    const double h = (x_.back() - x_.front()) / (n - 1);
    uniform_ = true;
    for (int i = 0; i + 1 < n && uniform_; ++i)
      uniform_ = std::abs((x_[i + 1] - x_[i]) - h) <= 1e-9 * h;
    h_ = h;
    inv_h_ = 1.0 / h;
    break_width_ = kBreakFraction * (x_.back() - x_.front());
  }

  /// The interval i (θ in [x_i, x_{i+1}]) and the local coordinate t ∈ [0, 1]; false outside.
  bool locate(double theta, int* i, double* t) const {
    const int n = static_cast<int>(x_.size());
    const double slack = 1e-12 * (x_.back() - x_.front());
    if (!(theta >= x_.front() - slack && theta <= x_.back() + slack)) return false;
    int k;
    if (uniform_) {
      k = static_cast<int>((theta - x_.front()) * inv_h_);
      k = std::clamp(k, 0, n - 2);
      // Round-off may put θ just beside the interval computed from the uniform spacing.
      if (theta < x_[k] && k > 0) --k;
      if (theta > x_[k + 1] && k < n - 2) ++k;
    } else {
      k = static_cast<int>(std::upper_bound(x_.begin(), x_.end(), theta) - x_.begin()) - 1;
      k = std::clamp(k, 0, n - 2);
    }
    *i = k;
    // On a uniform grid the spacing's inverse, computed once (no division in a step).
    const double inv_w = uniform_ ? inv_h_ : 1.0 / (x_[k + 1] - x_[k]);
    *t = std::clamp((theta - x_[k]) * inv_w, 0.0, 1.0);
    return true;
  }
  double width(int i) const { return x_[i + 1] - x_[i]; }
  /// Whether interval i is a break (narrower than kBreakFraction of the range).
  bool is_break(int i) const { return x_[i + 1] - x_[i] < break_width_; }
  int size() const { return static_cast<int>(x_.size()); }
  bool uniform() const { return uniform_; }
  double front() const { return x_.front(); }
  double back() const { return x_.back(); }
  double at(int i) const { return x_[i]; }

 private:
  std::vector<double> x_;
  double h_ = 0.0, inv_h_ = 0.0;
  double break_width_ = 0.0;
  bool uniform_ = true;
};

/// d/dx at x of the parabola through (xa, ya), (xb, yb), (xc, yc): the cubic slopes' estimate.
inline double parabola_slope(double xa, double xb, double xc, double ya, double yb, double yc,
                             double x) {
  return ya * ((x - xb) + (x - xc)) / ((xa - xb) * (xa - xc)) +
         yb * ((x - xa) + (x - xc)) / ((xb - xa) * (xb - xc)) +
         yc * ((x - xa) + (x - xb)) / ((xc - xa) * (xc - xb));
}

/// One per-point array of `size` values, interpolated on a Grid.
class Table {
 public:
  Table() = default;
  /// Copies `values` ([N × size]); computes the cubic slopes at construction. A `periodic` grid
  /// is closed (its last point is its first one period on, with the same values): the slope there
  /// comes from both sides of the seam, so the cubic interpolant is C¹ all round.
  Table(const Grid& grid, const std::vector<double>& values, int size, Interpolation kind,
        bool periodic = false)
      : grid_(&grid), v_(values), size_(size), cubic_(kind == Interpolation::cubic) {
    if (!cubic_) return;
    const int n = grid.size();
    m_.assign(v_.size(), 0.0);
    // Each piece (the points between two breaks, or an end and a break) gets its own slopes.
    for (int lo = 0; lo < n;) {
      int hi = lo;
      while (hi + 1 < n && !grid.is_break(hi)) ++hi;
      for (int i = lo; i <= hi; ++i)
        for (int j = 0; j < size; ++j) m_[i * size + j] = slope(grid, lo, hi, i, j);
      lo = hi + 1;
    }
    if (periodic && n >= 3 && !grid.is_break(0) && !grid.is_break(n - 2)) {
      // The parabola through the last point before the seam (one period back), the first, the second.
      const double ha = grid.width(n - 2), hb = grid.width(0);
      for (int j = 0; j < size; ++j) {
        const double ya = v(n - 2, j), yb = v(0, j), yc = v(1, j);
        const double m = (-hb / (ha * (ha + hb))) * ya + ((hb - ha) / (ha * hb)) * yb +
                         (ha / (hb * (ha + hb))) * yc;
        m_[j] = m_[static_cast<size_t>(n - 1) * size + j] = m;
      }
    }
  }

  /// Cubic Hermite interpolation with the given slopes ([N × size], d/dθ of each value at each
  /// point: exact sensitivities, not estimated from neighbours), fourth order; breaks stay linear.
  Table(const Grid& grid, const std::vector<double>& values, const std::vector<double>& slopes,
        int size)
      : grid_(&grid), v_(values), m_(slopes), size_(size), cubic_(true) {}

  int size() const { return size_; }

  /// Value at local coordinate t of interval i, into out[size].
  void value(int i, double t, double* out) const {
    if (!cubic_ || grid_->is_break(i)) {
      for (int j = 0; j < size_; ++j) out[j] = (1.0 - t) * v(i, j) + t * v(i + 1, j);
      return;
    }
    const double w = grid_->width(i), t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                 h11 = t3 - t2;
    for (int j = 0; j < size_; ++j)
      out[j] = h00 * v(i, j) + h10 * w * m(i, j) + h01 * v(i + 1, j) + h11 * w * m(i + 1, j);
  }

  /// The first W ≤ size() values of a linear table, W known at compile time: a loop that the
  /// compiler unrolls and vectorizes, for the runtime's fixed-size kernels.
  template <int W>
  void linear_value(int i, double t, double* out) const {
    const double* a = v_.data() + static_cast<size_t>(i) * size_;
    const double* b = a + size_;
    for (int j = 0; j < W; ++j) out[j] = (1.0 - t) * a[j] + t * b[j];
  }

  /// Values first … first + count − 1 only, into out[count].
  void value(int i, double t, double* out, int first, int count) const {
    if (!cubic_ || grid_->is_break(i)) {
      for (int j = first; j < first + count; ++j)
        out[j - first] = (1.0 - t) * v(i, j) + t * v(i + 1, j);
      return;
    }
    const double w = grid_->width(i), t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                 h11 = t3 - t2;
    for (int j = first; j < first + count; ++j)
      out[j - first] =
          h00 * v(i, j) + h10 * w * m(i, j) + h01 * v(i + 1, j) + h11 * w * m(i + 1, j);
  }

  /// d/dθ of the interpolant at local coordinate t of interval i, into out[size].
  void derivative(int i, double t, double* out) const {
    const double inv_w = 1.0 / grid_->width(i);
    if (!cubic_ || grid_->is_break(i)) {
      for (int j = 0; j < size_; ++j) out[j] = (v(i + 1, j) - v(i, j)) * inv_w;
      return;
    }
    const double t2 = t * t;
    const double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1, d01 = -6 * t2 + 6 * t,
                 d11 = 3 * t2 - 2 * t;
    for (int j = 0; j < size_; ++j)
      out[j] = (d00 * v(i, j) + d01 * v(i + 1, j)) * inv_w + d10 * m(i, j) + d11 * m(i + 1, j);
  }

  /// d²/dθ² of the interpolant inside interval i, into out[size] (0 for the linear one).
  void second_derivative(int i, double t, double* out) const {
    if (!cubic_ || grid_->is_break(i)) {
      for (int j = 0; j < size_; ++j) out[j] = 0.0;
      return;
    }
    const double w = grid_->width(i);
    const double e00 = 12 * t - 6, e10 = 6 * t - 4, e01 = 6 - 12 * t, e11 = 6 * t - 2;
    for (int j = 0; j < size_; ++j)
      out[j] =
          (e00 * v(i, j) + e01 * v(i + 1, j)) / (w * w) + (e10 * m(i, j) + e11 * m(i + 1, j)) / w;
  }

 private:
  const Grid* grid_ = nullptr;
  std::vector<double> v_, m_;
  int size_ = 0;
  bool cubic_ = false;
  double v(int i, int j) const { return v_[static_cast<size_t>(i) * size_ + j]; }
  double m(int i, int j) const { return m_[static_cast<size_t>(i) * size_ + j]; }

  /// Slope at point i of the piece lo..hi: the parabola through three neighbouring points of the
  /// piece (one-sided at its ends), the secant of a two-point piece, 0 for a lone point (both of
  /// its intervals are breaks, interpolated linearly).
  double slope(const Grid& grid, int lo, int hi, int i, int j) const {
    if (hi == lo) return 0.0;
    if (hi == lo + 1) return (v(hi, j) - v(lo, j)) / grid.width(lo);
    const int a = std::clamp(i - 1, lo, hi - 2), b = a + 1, c = a + 2;
    return parabola_slope(grid.at(a), grid.at(b), grid.at(c), v(a, j), v(b, j), v(c, j),
                          grid.at(i));
  }
};

}  // namespace gmp
