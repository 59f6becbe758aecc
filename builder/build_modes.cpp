// Steps 2 and 4 of gmp-build (build_steps.hpp): the mode set, the threshold rule and a fixed basis.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "builder/build_steps.hpp"
#include "builder/build_tables.hpp"
#include "builder/collective.hpp"
#include "builder/veering.hpp"
#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "common/progress.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

using build::describe;

void MechanismBuilder::choose_mode_set() {
  mo_.coordinates = S_;
  mo_.eigenmodes = red_.eigenmodes;
  mo_.inertial_static = red_.inertial_static_modes;
  mo_.stress_stiffening = red_.stress_stiffening;
  mo_.prestress_tangent = red_.prestress == ReductionSpec::Prestress::tangent;
  mo_.prestress_modal = red_.prestress == ReductionSpec::Prestress::modal;
  mo_.second_order_outputs = red_.second_order_outputs;
  mo_.load_stiffening = red_.load_stiffening;
  if (red_.participation == ReductionSpec::Participation::paths)
    mo_.participation_min = red_.participation_min;
  load_info_ = model_.load_info();
  for (const std::string& name : red_.static_loads)
    for (size_t k = 0; k < load_info_.size(); ++k)
      if (load_info_[k].name == name) mo_.static_loads.push_back(static_cast<int>(k));
  GMP_VERIFY(mo_.static_loads.size() == red_.static_loads.size(),
             "a static load is not among the model's loads");
  mo_.static_load_names = red_.static_loads;
  n_ = model_.n_dof();
  // The eigenpairs of every point: the held null space has the same dimension nz everywhere. With
  // several coordinates some inertial loads may be alike (distinct_inertial_loads): decided here,
  // at the initial configuration, the same on every rank.
  {
    const PointModel p0 = linearize_at(model_, theta0_, z0_);
    nz_ = static_cast<int>(p0.null_space.Z.cols());
    if (S_ > 1 && needs_inertial_responses(mo_)) mo_.inertial_kept = distinct_inertial_loads(p0);
  }
  nd_ = mode_count(mo_);
  if (nd_ > db::kMaxModes)
    throw InputError(b_.input + ": the mode set has " + std::to_string(nd_) + " modes (" +
                     std::to_string(mode_count(mo_) - mo_.eigenmodes) +
                     " static), a database holds at most " + std::to_string(db::kMaxModes) +
                     "; keep fewer eigenmodes");
  nev_ = eigenpairs_needed(mo_, nz_);
  mode_set_ = red_.eigen_frequency_max > 0
                  ? "the eigenmodes below " + toml_input::fmt(red_.eigen_frequency_max) +
                        " Hz somewhere on the grid"
                  : describe(mo_, red_, coords_[0].name);
  fixed_ = red_.basis != ReductionSpec::Basis::gmp;
  turn_ = red_.basis == ReductionSpec::Basis::fixed;
}

void MechanismBuilder::print_plan() const {
  const int K = b_.ranks_per_point, groups = size_ / K;
  if (rank_ == 0 && S_ > 1) {
    std::string grids;
    for (int i = 0; i < S_; ++i) {
      char buf[160];
      const AxisSpec& x = red_.axes[i];
      if (x.invariant)
        std::snprintf(buf, sizeof buf, "%s invariant (3 samples, %g +- pi/6)",
                      coords_[i].name.c_str(), theta0_(i));
      else
        std::snprintf(buf, sizeof buf, "%s on %d points of [%g, %g]%s", coords_[i].name.c_str(),
                      x.grid_points, x.range[0], x.range[1], x.periodic ? " (periodic)" : "");
      grids += (i ? " x " : "") + std::string(buf);
    }
    std::fprintf(stderr,
                 "gmp-build: mechanism %s -> %s\n  %d DOFs, %d constraints; %d rigid coordinates, "
                 "%d points: %s\n"
                 "  mode set: %s\n  %d ranks in %d groups of %d\n",
                 b_.input.c_str(), b_.output.c_str(), n_, model_.n_constraints(), S_, N_,
                 grids.c_str(), mode_set_.c_str(), size_, size_ / b_.ranks_per_point,
                 b_.ranks_per_point);
  }
  if (rank_ == 0 && S_ == 1)
    std::fprintf(stderr,
                 "gmp-build: mechanism %s -> %s\n  %d DOFs, %d constraints; coordinate %s on %d "
                 "points of [%g, %g]%s%s\n"
                 "  mode set: %s\n  %d ranks in %d groups of %d\n",
                 b_.input.c_str(), b_.output.c_str(), n_, model_.n_constraints(),
                 coords_[0].name.c_str(), N_, red_.range[0], red_.range[1],
                 red_.periodic ? " (periodic)" : "",
                 split_ ? (" (" + std::to_string(uniform_) + " uniform, split at " +
                           std::to_string(split_) + " element nodes)")
                              .c_str()
                        : "",
                 mode_set_.c_str(), size_, groups, K);
}

// The paper's threshold rule: as many eigenmodes as lie below eigen_frequency_max at any point
// of the first grid (counting, with participation, only those that reach participation_min),
// from eigenpairs enough that the highest computed lies above the threshold.
void MechanismBuilder::apply_threshold_rule() {
  if (red_.eigen_frequency_max <= 0) return;
  int below = 0;
  try {
    Progress progress("gmp-build: threshold rule (rank 0's block)",
                      block(N_, g_ + 1) - block(N_, g_), rank_ == 0 ? stderr : nullptr);
    for (int p = block(N_, g_); p < block(N_, g_ + 1); ++p) {
      const PointModel pm = linearize_at(model_, path_[p], walk(z0_, theta0_, path_[p]));
      for (int want = std::min(8, nz_);; want = std::min(2 * want, nz_)) {
        RawModes raw = solver_->solve(pm, want, Eigen::MatrixXd(n_, 0), times_);
        if (std::sqrt(std::max(raw.lambda(want - 1), 0.0)) / (2 * M_PI) <=
                red_.eigen_frequency_max &&
            want < nz_)
          continue;
        Eigen::VectorXd part = Eigen::VectorXd::Ones(want);
        if (mo_.participation_min > 0) {  // as gmp_modes chooses them
          rotate_veering_pairs(pm, raw);
          part = participation(model_, pm, raw);
        }
        const Eigen::VectorXd hz = raw.lambda.cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
        int count = 0;
        for (int i = 0; i < want; ++i)
          count += hz(i) < red_.eigen_frequency_max && part(i) >= mo_.participation_min;
        below = std::max(below, count);
        break;
      }
      progress.update(p - block(N_, g_) + 1);
    }
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  if (any_failed(world_, err_)) throw Error("");
  MPI_Allreduce(MPI_IN_PLACE, &below, 1, MPI_INT, MPI_MAX, world_);
  mo_.eigenmodes = below;
  nd_ = mode_count(mo_);
  if (nd_ == 0)
    throw InputError(b_.input + ": reduction.eigen_frequency_max = " +
                     toml_input::fmt(red_.eigen_frequency_max) +
                     " Hz: no eigenmode lies below it and there are no static modes");
  if (nd_ > db::kMaxModes)
    throw InputError(b_.input + ": reduction.eigen_frequency_max = " +
                     toml_input::fmt(red_.eigen_frequency_max) + " Hz keeps " +
                     std::to_string(mo_.eigenmodes) + " eigenmodes, " + std::to_string(nd_) +
                     " modes in all: a database holds at most " + std::to_string(db::kMaxModes) +
                     "; lower the threshold");
  nev_ = eigenpairs_needed(mo_, nz_);
  mode_set_ = describe(mo_, red_, coords_[0].name);
  if (rank_ == 0)
    std::fprintf(stderr, "  threshold rule: %d eigenmode(s); mode set: %s\n", mo_.eigenmodes,
                 mode_set_.c_str());
}

// A fixed basis: the modes at θ = reference, computed by every group alike (reached from the
// initial pose as any point is), kept for every point.
void MechanismBuilder::compute_fixed_basis() {
  if (!fixed_) return;
  try {
    const Eigen::VectorXd target =
        red_.has_reference ? Eigen::VectorXd::Constant(1, red_.reference) : theta0_;
    const PointModel pm = linearize_at(model_, target, walk(z0_, theta0_, target));
    psi_ref_ = gmp_modes(model_, pm, solve(pm), mo_).psi;
    z_ref_ = pm.rho.z;
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  if (any_failed(world_, err_)) throw Error("");
}

}  // namespace gmp
