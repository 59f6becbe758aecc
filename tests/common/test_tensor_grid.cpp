// Tensor-product grids over several rigid coordinates (common/tensor_grid.hpp): the balanced
// contiguous blocks of the builder's partition, multilinear and tensor cubic interpolation
// against functions whose interpolants are exact, breaks, periodic wrapping without a seam, and
// the convergence order on a smooth function. Needs no database (label "unit").
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "common/tensor_grid.hpp"

namespace gmp {
namespace {

using Fn = std::function<double(const double*)>;

/// Values of f (and 2 f + 1, a second column) at every grid point, row-major.
std::vector<double> sample(const TensorGrid& g, const Fn& f) {
  std::vector<double> v;
  std::vector<int> idx(g.dims(), 0);
  for (long p = 0; p < g.points(); ++p) {
    long r = p;
    double x[kMaxAxes];
    for (int d = g.dims() - 1; d >= 0; --d) {
      idx[d] = static_cast<int>(r % g.count(d));
      r /= g.count(d);
    }
    for (int d = 0; d < g.dims(); ++d) x[d] = g.axis(d).at(idx[d]);
    v.push_back(f(x));
    v.push_back(2 * f(x) + 1);
  }
  return v;
}

/// The largest error of the table's derivative of orders `order` (all 0: its value) against df
/// (and its second column against 2 df + offset) at `n` random points of the box `lo`..`hi`.
double max_derivative_error(const TensorGrid& g, const TensorTable& t, const int* order,
                            const Fn& df, const std::vector<double>& lo,
                            const std::vector<double>& hi, int n = 500, double offset = 0.0,
                            unsigned seed = 11) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    double x[kMaxAxes];
    for (int d = 0; d < g.dims(); ++d) x[d] = lo[d] + (hi[d] - lo[d]) * u(rng);
    TensorCell c;
    EXPECT_TRUE(g.locate(x, &c));
    double y[2];
    t.derivative(c, order, y);
    worst = std::max({worst, std::abs(y[0] - df(x)), std::abs(y[1] - (2 * df(x) + offset))});
  }
  return worst;
}

/// The largest error of the table against f (and 2 f + 1) at `n` random points of the box `lo`..`hi`.
double max_error(const TensorGrid& g, const TensorTable& t, const Fn& f,
                 const std::vector<double>& lo, const std::vector<double>& hi, int n = 2000) {
  const int value[kMaxAxes] = {};
  return max_derivative_error(g, t, value, f, lo, hi, n, 1.0, 7);
}

TensorGrid::Axis axis(std::vector<double> x) { return {std::move(x), false, 0.0}; }

TEST(TensorGrid, ContiguousBlocksAreBalancedAndCoverEveryPointOnce) {
  for (long count : {0L, 1L, 2L, 7L, 33L * 33L, 65L * 65L * 9L})
    for (int groups : {1, 2, 3, 5, 8, 64}) {
      long next = 0, smallest = count, largest = 0;
      for (int g = 0; g < groups; ++g) {
        const auto [first, last] = contiguous_block(count, groups, g);
        EXPECT_EQ(first, next) << count << " points, " << groups << " groups";
        next = last;
        smallest = std::min(smallest, last - first);
        largest = std::max(largest, last - first);
      }
      EXPECT_EQ(next, count);
      EXPECT_LE(largest - smallest, 1) << count << " points, " << groups << " groups";
    }
}

TEST(TensorGrid, MultilinearIsExactOnFunctionsAffineInEachCoordinate) {
  // A uniform axis, a non-uniform one and a third uniform one.
  const TensorGrid g({axis({0.0, 0.25, 0.5, 0.75, 1.0}), axis({-1.0, -0.3, 0.1, 0.8, 2.0}),
                      axis({0.0, 1.0, 2.0})});
  EXPECT_EQ(g.points(), 5 * 5 * 3);
  EXPECT_TRUE(g.axis(0).uniform());
  EXPECT_FALSE(g.axis(1).uniform());
  const Fn f = [](const double* x) {
    return 1 + 2 * x[0] - 3 * x[1] + 0.5 * x[2] + 4 * x[0] * x[1] - x[1] * x[2] +
           0.7 * x[0] * x[1] * x[2];
  };
  const TensorTable t(g, sample(g, f), 2, Interpolation::linear);
  EXPECT_LT(max_error(g, t, f, {0, -1, 0}, {1, 2, 2}), 1e-13);
  // ... and not on a quadratic (the test can fail).
  const Fn q = [](const double* x) { return x[0] * x[0]; };
  EXPECT_GT(max_error(g, TensorTable(g, sample(g, q), 2, Interpolation::linear), q, {0, -1, 0},
                      {1, 2, 2}),
            1e-3);
  // Outside a non-periodic axis: refused.
  TensorCell c;
  const double out[3] = {0.5, 2.5, 1.0};
  EXPECT_FALSE(g.locate(out, &c));
}

TEST(TensorGrid, CubicIsExactOnFunctionsQuadraticInEachCoordinate) {
  for (int s : {1, 2, 3}) {
    std::vector<TensorGrid::Axis> axes = {axis({0.0, 0.2, 0.35, 0.6, 0.8, 1.0}),
                                          axis({-1.0, -0.5, 0.0, 0.5, 1.0}),
                                          axis({0.0, 0.3, 1.0, 1.2})};
    axes.resize(s);
    const TensorGrid g(axes);
    const Fn f = [s](const double* x) {
      const double a = x[0], b = s > 1 ? x[1] : 0.3, c = s > 2 ? x[2] : -0.2;
      return 1 + a - 2 * a * a + (3 - b + b * b) * (0.5 + a * a) * (1 + c * c) +
             a * a * b * b * c * c - 2 * a * b * c;
    };
    const TensorTable t(g, sample(g, f), 2, Interpolation::cubic);
    const std::vector<double> lo = {0, -1, 0}, hi = {1, 1, 1.2};
    const double e = max_error(g, t, f, lo, hi);
    std::printf("  %d axes: cubic error on a tensor quadratic %.2e\n", s, e);
    EXPECT_LT(e, 1e-12) << s << " axes";
    // A cubic in one coordinate is not reproduced (the test can fail).
    const Fn c3 = [](const double* x) { return x[0] * x[0] * x[0]; };
    EXPECT_GT(max_error(g, TensorTable(g, sample(g, c3), 2, Interpolation::cubic), c3, lo, hi),
              1e-5);
  }
}

// The free coordinates' equations take the tables' slopes (and the stress stiffening's second
// derivatives) from the interpolant: where the interpolant is exact, so are its derivatives.
TEST(TensorGrid, DerivativesAreExactWhereTheInterpolantIs) {
  const TensorGrid g({axis({0.0, 0.2, 0.35, 0.6, 0.8, 1.0}), axis({-1.0, -0.5, 0.0, 0.5, 1.0})});
  const std::vector<double> lo = {0, -1}, hi = {1, 1};
  // Multilinear on a function affine in each coordinate: f = 1 + 2a − 3b + 4ab.
  const Fn f = [](const double* x) { return 1 + 2 * x[0] - 3 * x[1] + 4 * x[0] * x[1]; };
  const TensorTable tl(g, sample(g, f), 2, Interpolation::linear);
  const int da[2] = {1, 0}, db[2] = {0, 1}, dab[2] = {1, 1}, daa[2] = {2, 0};
  EXPECT_LT(max_derivative_error(
                g, tl, da, [](const double* x) { return 2 + 4 * x[1]; }, lo, hi),
            1e-12);
  EXPECT_LT(max_derivative_error(
                g, tl, db, [](const double* x) { return -3 + 4 * x[0]; }, lo, hi),
            1e-12);
  EXPECT_LT(max_derivative_error(
                g, tl, dab, [](const double*) { return 4.0; }, lo, hi),
            1e-11);
  EXPECT_LT(max_derivative_error(
                g, tl, daa, [](const double*) { return 0.0; }, lo, hi),
            1e-12);
  // Cubic on a tensor quadratic q = (1 + a − 2a²)(3 − b + b²): first, mixed and second derivatives.
  const Fn q = [](const double* x) {
    return (1 + x[0] - 2 * x[0] * x[0]) * (3 - x[1] + x[1] * x[1]);
  };
  const TensorTable tc(g, sample(g, q), 2, Interpolation::cubic);
  const Fn qa = [](const double* x) { return (1 - 4 * x[0]) * (3 - x[1] + x[1] * x[1]); };
  const Fn qb = [](const double* x) { return (1 + x[0] - 2 * x[0] * x[0]) * (-1 + 2 * x[1]); };
  const Fn qab = [](const double* x) { return (1 - 4 * x[0]) * (-1 + 2 * x[1]); };
  const Fn qaa = [](const double* x) { return -4 * (3 - x[1] + x[1] * x[1]); };
  EXPECT_LT(max_derivative_error(g, tc, da, qa, lo, hi), 1e-11);
  EXPECT_LT(max_derivative_error(g, tc, db, qb, lo, hi), 1e-11);
  EXPECT_LT(max_derivative_error(g, tc, dab, qab, lo, hi), 1e-10);
  EXPECT_LT(max_derivative_error(g, tc, daa, qaa, lo, hi), 1e-9);
  // The test can fail: a wrong derivative (of the other axis) is far off.
  EXPECT_GT(max_derivative_error(g, tc, db, qa, lo, hi), 0.1);
}

TEST(TensorGrid, ABreakKeepsAJumpSharpAndEachSideExact) {
  // Axis 0 breaks at 0.5 (a pair 0.5 ± 1e-8, as gmp-build --split-nodes puts at a node): f jumps
  // there and is quadratic on each side; axis 1 is smooth.
  const double d = 1e-8;
  const TensorGrid g(
      {axis({0.0, 0.2, 0.4, 0.5 - d, 0.5 + d, 0.6, 0.8, 1.0}), axis({0.0, 0.5, 1.0, 1.5})});
  ASSERT_TRUE(g.axis(0).is_break(3));
  const Fn f = [](const double* x) {
    const double side = x[0] < 0.5 ? 1.0 : -2.0;
    return side * (1 + x[0] * x[0]) * (2 - x[1] + x[1] * x[1]);
  };
  const TensorTable t(g, sample(g, f), 2, Interpolation::cubic);
  EXPECT_LT(max_error(g, t, f, {0.0, 0.0}, {0.5 - 2 * d, 1.5}), 1e-12);
  EXPECT_LT(max_error(g, t, f, {0.5 + 2 * d, 0.0}, {1.0, 1.5}), 1e-12);
}

TEST(TensorGrid, APeriodicAxisWrapsWithoutASeamAndConvergesAtItsOrder) {
  // θ1 periodic on [0, 2π) with uniform points, θ2 plain; f smooth and 2π-periodic in θ1.
  const Fn f = [](const double* x) {
    return std::sin(x[0]) * (1 + x[1] * x[1]) + std::cos(2 * x[0]) * x[1];
  };
  double previous[2] = {0, 0};
  for (int n : {16, 32, 64}) {
    std::vector<double> th(n), y;
    for (int k = 0; k < n; ++k) th[k] = 2 * M_PI * k / n;
    for (int k = 0; k <= n / 4; ++k) y.push_back(-1.0 + 2.0 * k / (n / 4));
    const TensorGrid g({{th, true, 2 * M_PI}, axis(y)});
    EXPECT_EQ(g.points(), static_cast<long>(n) * (n / 4 + 1));
    for (Interpolation kind : {Interpolation::linear, Interpolation::cubic}) {
      const TensorTable t(g, sample(g, f), 2, kind);
      // One period on, and any whole number of periods back, gives the same value.
      for (double a : {0.3, 6.1, 2 * M_PI - 1e-9}) {
        TensorCell c0, c1, c2;
        const double x0[2] = {a, 0.4}, x1[2] = {a + 2 * M_PI, 0.4}, x2[2] = {a - 6 * M_PI, 0.4};
        ASSERT_TRUE(g.locate(x0, &c0) && g.locate(x1, &c1) && g.locate(x2, &c2));
        double v0[2], v1[2], v2[2];
        t.value(c0, v0), t.value(c1, v1), t.value(c2, v2);
        EXPECT_NEAR(v0[0], v1[0], 1e-12);
        EXPECT_NEAR(v0[0], v2[0], 1e-12);
      }
      // No seam: across θ1 = 0 the interpolant is continuous, and (cubic) so is its slope.
      auto at = [&](double a) {
        TensorCell c;
        const double x[2] = {a, 0.4};
        EXPECT_TRUE(g.locate(x, &c));
        double v[2];
        t.value(c, v);
        return v[0];
      };
      const double e = 1e-7;
      EXPECT_NEAR(at(-e), at(e), 1e-6);
      if (kind == Interpolation::cubic) {
        const double h = 2 * M_PI / n;
        const double left = (at(-e) - at(-h / 2)) / (h / 2 - e),
                     right = (at(h / 2) - at(e)) / (h / 2 - e);
        const double mid = (at(h / 4) - at(-h / 4)) / (h / 2);  // a secant across the seam
        EXPECT_NEAR(left, mid, 0.2 * std::abs(mid) + 0.05);
        EXPECT_NEAR(right, mid, 0.2 * std::abs(mid) + 0.05);
      }
      const double err = max_error(g, t, f, {-3.0, -1.0}, {9.0, 1.0});
      const int k = kind == Interpolation::cubic;
      if (previous[k] > 0) {
        const double ratio = previous[k] / err;
        std::printf("  periodic, %s, %d points: error %.3e, ratio %.2f\n", k ? "cubic " : "linear",
                    n, err, ratio);
        // Third order (8 per halving) and second (4); measured 8.7, 8.5 and 3.5 (16 to 32 points,
        // before the asymptotic range), 4.3.
        EXPECT_GT(ratio, k ? 6.0 : 3.2) << n << " points";
      }
      previous[k] = err;
    }
  }
}

TEST(TensorGrid, APeriodicAxisOfTwoPointsIsTheTwoChordsOfItsPeriod) {
  // Points 0 and 2 on a period of 5: between them the chord from f(0) to f(2), then from 2 to 5 ≡ 0
  // the chord back to f(0), whose slope the derivative gives; a period on or back is the same.
  const TensorGrid g({{{0.0, 2.0}, true, 5.0}});
  const std::vector<double> f = {1.0, 7.0};
  const TensorTable t(g, f, 1, Interpolation::linear);
  for (const auto& [x, want, slope] :
       {std::tuple{0.5, 2.5, 3.0}, {3.5, 4.0, -2.0}, {3.5 - 5.0, 4.0, -2.0}, {12.0, 7.0, -2.0}}) {
    TensorCell c;
    ASSERT_TRUE(g.locate(&x, &c)) << x;
    double v, d;
    const int order[1] = {1};
    t.value(c, &v);
    t.derivative(c, order, &d);
    EXPECT_NEAR(v, want, 1e-14) << x;
    EXPECT_NEAR(d, slope, 1e-14) << x;
  }
}

TEST(TensorGrid, BadAxesAreRefused) {
  EXPECT_THROW(TensorGrid({}), std::invalid_argument);
  EXPECT_THROW(TensorGrid({axis({0, 1}), axis({0, 1}), axis({0, 1}), axis({0, 1})}),
               std::invalid_argument);
  EXPECT_THROW(TensorGrid({axis({0.0})}), std::invalid_argument);
  EXPECT_THROW(TensorGrid({axis({0.0, 0.0, 1.0})}), std::invalid_argument);
  EXPECT_THROW(TensorGrid({{{0.0, 1.0, 2.0}, true, 2.0}}),
               std::invalid_argument);  // period not beyond the span
  const TensorGrid g({axis({0, 1})});
  EXPECT_THROW(TensorTable(g, std::vector<double>(3), 2, Interpolation::linear),
               std::invalid_argument);
}

}  // namespace
}  // namespace gmp
