// The interpolation of tabulated quantities in θ (common/interpolation.hpp), which the runtime
// and the builder's refinement share: exactness on polynomials, breaks, convergence order. Needs
// no database (label "unit").
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "common/interpolation.hpp"

namespace gmp {
namespace {

/// The largest error of a one-value table against f on [0, 1], sampled every 0.001.
template <class F>
double max_error_on_unit_interval(const Grid& grid, const Table& table, F f) {
  double err = 0;
  for (double s = 0; s <= 1; s += 0.001) {
    int i = 0;
    double t = 0, y;
    EXPECT_TRUE(grid.locate(s, &i, &t));
    table.value(i, t, &y);
    err = std::max(err, std::abs(y - f(s)));
  }
  return err;
}

TEST(Interpolation, LinearIsExactOnLinesAndCubicOnCubics) {
  for (bool uniform : {true, false}) {
    std::vector<double> x;
    for (int i = 0; i < 9; ++i) x.push_back(uniform ? 0.1 * i : 0.1 * i + 0.013 * std::sin(i));
    const Grid grid(x);
    EXPECT_EQ(grid.uniform(), uniform);
    auto f1 = [](double s) { return 2 - 3 * s; };
    auto f3 = [](double s) { return 1 + s - 2 * s * s + 4 * s * s * s; };
    auto d3 = [](double s) { return 1 - 4 * s + 12 * s * s; };
    std::vector<double> v1, v3;
    for (double s : x) {
      v1.push_back(f1(s));
      v3.push_back(f3(s));
    }
    // Cubic Hermite with parabola slopes is exact for quadratics; for a cubic it is third order.
    const Table lin(grid, v1, 1, Interpolation::linear), cub(grid, v3, 1, Interpolation::cubic);
    for (double s = x.front(); s <= x.back(); s += 0.0173) {
      int i;
      double t, y, dy;
      ASSERT_TRUE(grid.locate(s, &i, &t));
      EXPECT_GE(s, x[i] - 1e-15);
      EXPECT_LE(s, x[i + 1] + 1e-15);
      lin.value(i, t, &y);
      EXPECT_NEAR(y, f1(s), 1e-13);
      lin.derivative(i, t, &dy);
      EXPECT_NEAR(dy, -3, 1e-12);
      cub.value(i, t, &y);
      EXPECT_NEAR(y, f3(s), 4 * 0.1 * 0.1 * 0.1);
      cub.derivative(i, t, &dy);
      EXPECT_NEAR(dy, d3(s), 12 * 0.1 * 0.1);
    }
    int i;
    double t;
    EXPECT_FALSE(grid.locate(x.front() - 1e-6, &i, &t));
    EXPECT_FALSE(grid.locate(x.back() + 1e-6, &i, &t));
    EXPECT_FALSE(grid.locate(std::nan(""), &i, &t));
  }
}

TEST(Interpolation, ABreakKeepsAJumpSharpAndEachSideExact) {
  // Two quadratics that differ in value and slope at 0.5, on points either side of 0.5 and a
  // gap of 2e-7 (a break: below 1e-6 of the range) or of 2e-2 (an ordinary interval).
  auto f = [](double s) { return s < 0.5 ? 1 + s - 2 * s * s : -3 + 4 * s + s * s; };
  for (double gap : {2e-7, 2e-2}) {
    std::vector<double> x, v;
    for (int i = 0; i <= 8; ++i) x.push_back((0.5 - gap / 2) * i / 8);
    for (int i = 0; i <= 8; ++i) x.push_back(0.5 + gap / 2 + (0.5 - gap / 2) * i / 8);
    for (double s : x) v.push_back(f(s));
    const Grid grid(x);
    EXPECT_EQ(grid.is_break(8), gap < 1e-6);
    for (int i = 0; i + 1 < grid.size(); ++i) {
      if (i != 8) {
        EXPECT_FALSE(grid.is_break(i)) << i;
      }
    }
    const Table lin(grid, v, 1, Interpolation::linear), cub(grid, v, 1, Interpolation::cubic);
    double worst = 0;
    for (double s = 0; s <= 1; s += 0.00731) {
      if (std::abs(s - 0.5) <= gap / 2) continue;
      int i;
      double t, y;
      ASSERT_TRUE(grid.locate(s, &i, &t));
      cub.value(i, t, &y);
      worst = std::max(worst, std::abs(y - f(s)));
    }
    if (gap < 1e-6) {
      EXPECT_LT(worst, 1e-12)
          << "cubic Hermite with one-sided parabola slopes is exact on each side";
      // Inside the break: the straight line between the two one-sided values.
      int i;
      double t, y;
      ASSERT_TRUE(grid.locate(0.5, &i, &t));
      EXPECT_EQ(i, 8);
      EXPECT_NEAR(t, 0.5, 1e-8);
      cub.value(i, t, &y);
      EXPECT_NEAR(y, (1 - t) * f(x[8]) + t * f(x[9]), 1e-12);
      lin.value(i, t, &y);
      EXPECT_NEAR(y, (1 - t) * f(x[8]) + t * f(x[9]), 1e-12);
    } else {
      EXPECT_GT(worst, 1e-3) << "slopes taken across the jump spoil the neighbouring intervals";
    }
  }
}

TEST(Interpolation, CubicConvergesAtThirdOrder) {
  auto f = [](double s) { return std::sin(3 * s); };
  double prev = 0;
  for (int n : {11, 21, 41}) {
    std::vector<double> x, v;
    for (int i = 0; i < n; ++i) {
      x.push_back(static_cast<double>(i) / (n - 1));
      v.push_back(f(x.back()));
    }
    const Grid grid(x);
    const Table cub(grid, v, 1, Interpolation::cubic);
    const double err = max_error_on_unit_interval(grid, cub, f);
    if (prev > 0) {
      EXPECT_GT(prev / err, 6.0) << n;  // 2³ = 8 for third order
    }
    prev = err;
  }
}

TEST(Interpolation, HermiteWithExactSlopesIsExactOnCubicsAndFourthOrder) {
  // A cubic with its exact slopes is reproduced exactly on any grid; sin(3s) converges at fourth
  // order, within the classical bound h^4/384 max|f^(4)| = 81 h^4/384.
  auto f3 = [](double s) { return 1 + s - 2 * s * s + 4 * s * s * s; };
  auto d3 = [](double s) { return 1 - 4 * s + 12 * s * s; };
  std::vector<double> x, v, m;
  for (int i = 0; i < 7; ++i) x.push_back(0.1 * i + 0.02 * std::sin(i));
  for (double s : x) v.push_back(f3(s)), m.push_back(d3(s));
  const Grid g3(x);
  const Table exact(g3, v, m, 1);
  for (double s = x.front(); s <= x.back(); s += 0.0137) {
    int i = 0;
    double t = 0, y;
    ASSERT_TRUE(g3.locate(s, &i, &t));
    exact.value(i, t, &y);
    EXPECT_NEAR(y, f3(s), 1e-13);
  }
  double prev = 0;
  for (int n : {11, 21, 41}) {
    std::vector<double> xs, vs, ms;
    for (int i = 0; i < n; ++i) {
      xs.push_back(static_cast<double>(i) / (n - 1));
      vs.push_back(std::sin(3 * xs.back()));
      ms.push_back(3 * std::cos(3 * xs.back()));
    }
    const Grid grid(xs);
    const Table herm(grid, vs, ms, 1);
    const double err =
        max_error_on_unit_interval(grid, herm, [](double x) { return std::sin(3 * x); });
    const double h = 1.0 / (n - 1);
    EXPECT_LE(err, std::pow(h, 4) * 81 / 384 * (1 + 1e-9)) << n;
    if (prev > 0) {
      EXPECT_GT(prev / err, 14.0) << n;  // 2^4 = 16 for fourth order
    }
    prev = err;
  }
}

TEST(Interpolation, APeriodicTableHasNoSeamAndSecondDerivativesAreExactOnQuadratics) {
  // sin(θ + 0.7) on one closed period: the slope at the seam from both sides, so the derivative is
  // continuous across it and the error near the seam falls at third order like the interior's.
  double prev = 0;
  for (int n : {16, 32, 64}) {
    std::vector<double> x, v;
    for (int i = 0; i <= n; ++i) {
      x.push_back(2 * M_PI * i / n);
      v.push_back(std::sin(x.back() + 0.7));
    }
    const Grid grid(x);
    const Table per(grid, v, 1, Interpolation::cubic, true), open(grid, v, 1, Interpolation::cubic);
    double left, right, open_left, open_right;
    per.derivative(n - 1, 1.0, &left);
    per.derivative(0, 0.0, &right);
    open.derivative(n - 1, 1.0, &open_left);
    open.derivative(0, 0.0, &open_right);
    EXPECT_NEAR(left, right, 1e-15) << n;
    EXPECT_NEAR(right, std::cos(0.7), 7.0 / (n * n))
        << "the parabola across the seam: error h² f''' / 6";
    EXPECT_GT(std::abs(open_left - open_right), 10 * std::abs(left - right))
        << "one-sided slopes differ";
    double err = 0;
    for (int i : {0, n - 1})
      for (double t = 0; t <= 1; t += 0.01) {
        double y;
        per.value(i, t, &y);
        err = std::max(err, std::abs(y - std::sin(x[i] + t * (x[i + 1] - x[i]) + 0.7)));
      }
    if (prev > 0) {
      EXPECT_GT(prev / err, 6.0) << n;  // 2³ = 8 for third order
    }
    prev = err;
  }
  std::vector<double> x, v;
  for (int i = 0; i < 7; ++i)
    x.push_back(0.2 * i + 0.03 * std::cos(i)), v.push_back(3 * x.back() * x.back() - x.back());
  const Grid grid(x);
  const Table cub(grid, v, 1, Interpolation::cubic), lin(grid, v, 1, Interpolation::linear);
  for (int i = 0; i < 6; ++i)
    for (double t : {0.0, 0.4, 1.0}) {
      double d2;
      cub.second_derivative(i, t, &d2);
      EXPECT_NEAR(d2, 6.0, 1e-11) << i;
      lin.second_derivative(i, t, &d2);
      EXPECT_EQ(d2, 0.0);
    }
}

// ---- Error statuses -------------------------------------------------------------------------

}  // namespace
}  // namespace gmp
