// Step 1 of gmp-build (build_steps.hpp): the input, each coordinate's axis and the path.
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

namespace gmp {

MechanismBuilder::MechanismBuilder(MPI_Comm world, const MechanismBuild& b)
    : b_(b),
      world_(world),
      t_start_(MPI_Wtime()),
      spec_(check_mechanism_build(b)),
      red_(spec_.reduction),
      model_(spec_),
      coords_(model_.rigid_coordinates()),
      S_(static_cast<int>(coords_.size())) {
  MPI_Comm_rank(world_, &rank_);
  MPI_Comm_size(world_, &size_);
  uniform_ = b_.grid_points > 0 ? b_.grid_points : red_.grid_points;
  if (b_.ranks_per_point < 1 || size_ % b_.ranks_per_point)
    throw InputError("--ranks-per-point " + std::to_string(b_.ranks_per_point) +
                     " does not divide the " + std::to_string(size_) + " ranks");
  model_.initial_pose(z0_);
  model_.initial_state(q0_, v0_);
  theta0_.resize(S_);
  for (int i = 0; i < S_; ++i) theta0_(i) = q0_(coords_[i].dof);
  // Each axis's points: uniform, one period, or an invariant coordinate's 3 samples.
  axes_.resize(S_);
  for (int i = 0; i < S_; ++i) {
    const AxisSpec& x = red_.axes.at(i);
    const int n_a = S_ == 1 ? uniform_ : x.grid_points;
    for (int p = 0; p < n_a; ++p)
      axes_[i].push_back(x.invariant    ? theta0_(i) + (p - 1) * M_PI / 6
                         : x.periodic   ? x.range[0] + 2 * M_PI * p / n_a
                         : p == n_a - 1 ? x.range[1]
                                        : x.range[0] + (x.range[1] - x.range[0]) * p / (n_a - 1));
  }
  check_scenario_in_grid();
  grid_ = axes_[0];
  // The breaks of the coordinate (a sliding joint's element nodes) split unless the grid is to
  // stay plain: the interpolation then keeps each jump of G1 and H sharp, and refinement is spent
  // on the smooth variation, not on the kinks.
  const double span = red_.periodic ? 2 * M_PI : red_.range[1] - red_.range[0];
  min_spacing_ = b_.min_spacing > 0 ? b_.min_spacing : 1e-4 * span;
  if (b_.breaks != MechanismBuild::Breaks::keep && !red_.periodic && !coords_[0].breaks.empty())
    grid_ = split_at_breaks(grid_, coords_[0].breaks, min_spacing_, &split_);
  if (S_ == 1)
    for (size_t p = 0; p < grid_.size(); ++p)
      path_.push_back(Eigen::VectorXd::Constant(1, grid_[p]));
  else
    tensor_path();
  N_ = S_ == 1 ? static_cast<int>(grid_.size()) : static_cast<int>(path_.size());
}

void MechanismBuilder::check_scenario_in_grid() const {
  if (rank_ != 0) return;
  const Scenario scenario = model_.scenario();
  for (int i = 0; i < S_; ++i) {
    const AxisSpec& x = red_.axes.at(i);
    const Scenario::Coordinate& c = scenario.coordinates.at(i);
    if (x.periodic || x.invariant || !c.imposed) continue;  // (the start: check_mechanism_build)
    const double lo = axes_[i].front(), hi = axes_[i].back();
    const std::string key = S_ == 1 ? "reduction.range" : "reduction.grid." + c.name + ".range";
    // The imposed motion over the scenario, sampled at its steps (at most 10^5 samples).
    const long n = std::min(100000L, std::max(1L, std::lround(scenario.t_end / scenario.step)));
    for (long k = 0; k <= n; ++k) {
      const double t = scenario.t_end * static_cast<double>(k) / static_cast<double>(n),
                   th = c.motion.value(t);
      if (th >= lo && th <= hi) continue;
      std::fprintf(stderr,
                   "gmp-build: warning: coordinates.%s.motion leaves the grid [%.10g, %.10g] at "
                   "t = %.6g s (%s = %.10g): the input's scenario stops there when gmp-sim runs "
                   "it; widen %s to run it to t_end\n",
                   c.name.c_str(), lo, hi, t, c.name.c_str(), th, key.c_str());
      break;
    }
  }
}

MechanismBuilder::~MechanismBuilder() {
  if (group_ != MPI_COMM_NULL) MPI_Comm_free(&group_);
  if (column_ != MPI_COMM_NULL) MPI_Comm_free(&column_);
}

// The points in the order the groups walk them: the tensor grid's boustrophedon (a reflected
// Gray order: consecutive points are neighbours on one axis, so that the continuation of ρ and
// the tracking of the modes go from neighbour to neighbour), and each point's database row
// (row-major over the axes, the last fastest).
void MechanismBuilder::tensor_path() {
  path_.clear();
  path_row_.clear();
  std::vector<int> extent(S_);
  for (int i = 0; i < S_; ++i) extent[i] = static_cast<int>(axes_[i].size());
  size_t count = 1;
  for (int e : extent) count *= static_cast<size_t>(e);
  for (size_t k = 0; k < count; ++k) {
    std::vector<int> digit(S_);
    size_t rest = k;
    for (int i = S_ - 1; i >= 0; --i)
      digit[i] = static_cast<int>(rest % extent[i]), rest /= extent[i];
    int parity = 0, row = 0;
    Eigen::VectorXd th(S_);
    for (int i = 0; i < S_; ++i) {
      const int e = parity % 2 ? extent[i] - 1 - digit[i] : digit[i];
      parity += digit[i];
      row = row * extent[i] + e;
      th(i) = axes_[i][e];
    }
    path_.push_back(th);
    path_row_.push_back(row);
  }
}

}  // namespace gmp
