// Steps 3 and 6 of gmp-build (build_steps.hpp): the groups, the partition of a list of points into
// blocks, and each point's solve.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "builder/build_steps.hpp"
#include "builder/build_tables.hpp"
#include "builder/collective.hpp"
#include "common/error.hpp"
#include "common/progress.hpp"
#include "common/tensor_grid.hpp"

namespace gmp {

// Groups of K ranks; every list of points is cut into contiguous blocks, one per group.
void MechanismBuilder::form_groups() {
  K_ = b_.ranks_per_point;
  groups_ = size_ / K_;
  g_ = rank_ / K_;
  MPI_Comm_split(world_, g_, rank_, &group_);
  MPI_Comm_rank(group_, &grank_);
  MPI_Comm_split(world_, grank_, rank_, &column_);  // the ranks of equal place in every group
  checkpoint_ = std::make_unique<Checkpoint>(b_.output, b_.resume, rank_, grank_ == 0);
  if (rank_ == 0) checkpoint_->report(b_.resume);
  model_.mass(0.0, q0_, M_);  // constant (ANCF): tracking needs it also when every point is resumed
  solver_ = std::make_unique<MechanismSolver>(group_);  // once: it registers PETSc's log stages
}

// The first point of group h's block of a list of `count` (h = groups: the list's end).
int MechanismBuilder::block(int count, int h) const {
  return static_cast<int>(contiguous_block(count, groups_, h).first);
}

// The poses at θ = to, walked from the poses z at θ = from in steps of at most 0.1 (the last
// step is linearize_at's).
Eigen::VectorXd MechanismBuilder::walk(Eigen::VectorXd z, const Eigen::VectorXd& from,
                                       const Eigen::VectorXd& to) const {
  const int steps = static_cast<int>(std::ceil((to - from).lpNorm<Eigen::Infinity>() / 0.1));
  for (int s = 1; s < steps; ++s)
    z = rigid_configuration(model_, Eigen::VectorXd(from + (to - from) * s / steps), z, 0, 1e-13,
                            false)
            .z;
  return z;
}

// A point's coordinates for messages: "phi1 = 0.3" or "theta1 = 0.3, theta2 = 1.2".
std::string MechanismBuilder::point_name(const Eigen::VectorXd& th) const {
  std::string out;
  for (int i = 0; i < S_; ++i)
    out += (i ? ", " : "") + coords_[i].name + " = " + std::to_string(th(i));
  return out;
}

// A point's eigenpairs and, when the mode set needs them, its static responses.
RawModes MechanismBuilder::solve(const PointModel& pm) {
  return solver_->solve(pm, nev_, static_response_loads(pm, mo_), times_);
}

void MechanismBuilder::sync_failure() {
  if (any_failed(world_, err_)) throw Error("");
}

// This group's block of the list `thetas`, appended to recs_ (from this run's refinement, from the
// checkpoint of an interrupted run, or computed). Each point is reached from the
// initial pose along the straight line in the coordinates, in steps of at most 0.1, so that
// every point closes the loop on the initial pose's branch and its ρ, to the last bit, depends
// on the point alone, whatever the grid and the partition (walked from its neighbour, the block's
// first point would start Newton elsewhere and differ in the last bits, which the two-link arm's
// ill-conditioned inertial static modes magnify to 1e-5).
void MechanismBuilder::compute(const std::vector<Eigen::VectorXd>& thetas,
                               const std::string& label) {
  const int q0b = block(static_cast<int>(thetas.size()), g_),
            q1b = block(static_cast<int>(thetas.size()), g_ + 1);
  try {
    Progress progress(label, q1b - q0b, rank_ == 0 ? stderr : nullptr);
    for (int p = q0b; p < q1b; ++p) {
      if (const auto done = refined_.find(Checkpoint::key(thetas[p]));
          done != refined_.end()) {                // this run's
        recs_.push_back(std::move(done->second));  // each point once in the final pass
        refined_.erase(done);
        progress.update(p - q0b + 1);
        continue;
      }
      const auto kept = checkpoint_->previous().find(Checkpoint::key(thetas[p]));
      if (kept != checkpoint_->previous().end() && kept->second.psi.rows() == n_ &&
          kept->second.psi.cols() == nd_ &&
          kept->second.Y2.cols() == (mo_.second_order_outputs ? nd_ * nd_ : 0) &&
          kept->second.frequency_hz.size() == nev_) {  // computed by an earlier, interrupted run
        recs_.push_back(kept->second);
        progress.update(p - q0b + 1);
        continue;
      }
      if (b_.stop && *b_.stop)
        throw Error("interrupted by signal " + std::to_string(*b_.stop) + " before " +
                    point_name(thetas[p]) + "; the points computed so far are kept in " +
                    Checkpoint::folder_for(b_.output) + ": run again with --resume");
      const PointModel pm = linearize_at(model_, thetas[p], walk(z0_, theta0_, thetas[p]));
      const RawModes raw = solve(pm);
      const double ts = MPI_Wtime();
      const PointModes modes =
          fixed_ ? fixed_basis_modes(model_, pm, raw, mo_, psi_ref_, z_ref_, turn_)
                 : gmp_modes(model_, pm, raw, mo_);
      times_.selection += MPI_Wtime() - ts;
      const double tp = MPI_Wtime();
      recs_.push_back(project_point(model_, pm, modes, mo_.second_order_outputs));
      times_.projection += MPI_Wtime() - tp;
      checkpoint_->append(recs_.back());
      progress.update(p - q0b + 1);
      if (b_.abort_after && rank_ == 0 && ++new_points_ >= b_.abort_after)
        std::_Exit(9);  // tests only
    }
  } catch (const std::exception& e) {
    err_ = e.what();
  }
  if (any_failed(world_, err_)) throw Error("");
}

void MechanismBuilder::compute_path() {
  compute(path_, "gmp-build (rank 0's block)");
  p0_ = block(N_, g_);
  p1_ = block(N_, g_ + 1);
}

}  // namespace gmp
