// The steps of gmp-build, over the state they share. build_mechanism (build_mechanism.cpp) runs
// them in order; each step is defined in a file of its own:
//   build_grid.cpp      1. the input, each coordinate's axis, the path the groups walk
//   build_modes.cpp     2. and 4. the mode set, the threshold rule, a fixed basis
//   build_points.cpp    3. and 6. the groups, the partition of a list of points, each point's solve
//   build_refine.cpp    5. and 7. adaptive refinement (each axis of a tensor grid; one coordinate)
//   build_tracking.cpp  7. the modes tracked along the grid, the MAC, the invariant axes
//   build_write.cpp     8. the database written collectively and renamed into place, the report
// builder/build_mechanism.hpp describes what the build does; build_tables.hpp holds the
// computations on records that the steps share.
#pragma once

#include <mpi.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "builder/build_mechanism.hpp"
#include "builder/checkpoint.hpp"
#include "builder/mechanism_point.hpp"
#include "builder/point_solver.hpp"
#include "builder/refinement.hpp"
#include "common/mechanism/mechanism.hpp"

namespace gmp {

class MechanismBuilder {
 public:
  /// 1. Reads and checks the input, builds the model, each axis's points and the walk's path.
  ///    Collective on `world`.
  MechanismBuilder(MPI_Comm world, const MechanismBuild& b);
  ~MechanismBuilder();
  MechanismBuilder(const MechanismBuilder&) = delete;
  MechanismBuilder& operator=(const MechanismBuilder&) = delete;

  /// 2. The mode set from [reduction] (its size checked), then the plan printed by rank 0.
  void choose_mode_set();
  void print_plan() const;
  /// 3. The groups of ranks_per_point ranks, the checkpoint and the solver.
  void form_groups();
  /// 4. The paper's threshold rule: as many eigenmodes as lie below eigen_frequency_max
  ///    somewhere on the first grid. Collective.
  void apply_threshold_rule();
  /// 4. A fixed basis: the modes at the reference, on every group alike. Collective.
  void compute_fixed_basis();
  /// 5. Adaptive refinement of each axis of a tensor grid (several coordinates). Collective.
  void refine_tensor_grid();
  /// 6. This group's block of the final path, computed or taken from the checkpoint.
  void compute_path();
  /// 7. The modes' signs along the path: within the block, then across blocks.
  void track_path();
  /// 7. A tensor grid: the records in row order, the worst MAC, the invariant axes' check.
  void finish_tensor_grid();
  /// 7. One coordinate: adaptive refinement, then every point against its neighbour.
  void refine_and_check_neighbours();
  /// 7. The worst MAC between neighbours over the grid, with a warning below 0.5. Collective.
  void warn_if_modes_change();
  /// 8. Writes the database under a temporary name and renames it; then the report.
  void write_database();
  void report() const;
  bool several_coordinates() const { return S_ > 1; }

 private:
  // The step helpers, in the files of their steps.
  void tensor_path();
  /// Warns where an imposed motion of the input's scenario leaves the grid before t_end (a grid
  /// that excludes a coordinate's start is refused before: check_mechanism_build).
  void check_scenario_in_grid() const;
  int block(int count, int h) const;
  Eigen::VectorXd walk(Eigen::VectorXd z, const Eigen::VectorXd& from,
                       const Eigen::VectorXd& to) const;
  std::string point_name(const Eigen::VectorXd& th) const;
  RawModes solve(const PointModel& pm);
  void compute(const std::vector<Eigen::VectorXd>& thetas, const std::string& label);
  void measure_tensor(const std::vector<Eigen::VectorXd>& points, const std::string& label,
                      int stride, std::map<std::vector<double>, std::vector<double>>& summary);
  bool refine_tensor_axis(int a, int round, std::vector<std::vector<Candidate>>& candidates,
                          const std::vector<double>& spacing, const std::vector<double>& rate,
                          const std::vector<double>& accel,
                          std::map<std::vector<double>, std::vector<double>>& summary);
  void gather_one(size_t from);
  std::map<int, Eigen::MatrixXd> exchange(const std::vector<double>& want,
                                          const std::vector<int>& src, const std::vector<int>& dst);
  void refine_one_coordinate();
  void check_neighbours_one_coordinate();
  /// Throws Error("") on every rank if `err` is set on any (each failing rank has printed it).
  void sync_failure();

  // The run.
  const MechanismBuild& b_;
  MPI_Comm world_;
  int rank_ = 0, size_ = 1;
  double t_start_ = 0;
  // 1. The input, the model and the grid.
  const MechanismSpec spec_;
  const ReductionSpec& red_;
  const Mechanism model_;
  const std::vector<RigidCoordinate> coords_;
  const int S_;
  int uniform_ = 0, n_ = 0;
  Eigen::VectorXd z0_, q0_, v0_, theta0_;
  std::vector<std::vector<double>> axes_;  ///< each coordinate's points
  std::vector<double> grid_;               ///< one coordinate: its points (split at breaks)
  double min_spacing_ = 0;
  int split_ = 0;                      ///< breaks split
  std::vector<Eigen::VectorXd> path_;  ///< the points in the order the groups walk them
  std::vector<int> path_row_;          ///< several coordinates: each one's database row
  int N_ = 0;                          ///< points on the path
  // 2. The mode set.
  ModeSetOptions mo_;
  std::vector<LoadInfo> load_info_;
  int nz_ = 0, nd_ = 0, nev_ = 0;
  std::string mode_set_;
  bool fixed_ = false, turn_ = false;
  Eigen::MatrixXd psi_ref_;
  Eigen::VectorXd z_ref_;
  // 3. The groups and the points.
  int K_ = 1, groups_ = 1, g_ = 0, grank_ = 0;
  MPI_Comm group_ = MPI_COMM_NULL, column_ = MPI_COMM_NULL;
  std::unique_ptr<Checkpoint> checkpoint_;
  std::unique_ptr<MechanismSolver> solver_;
  Model::Sparse M_;
  StageTimes times_;
  long new_points_ = 0;
  std::string err_;
  std::vector<MechanismRecord> recs_;  ///< this group's points, from every round
  std::map<std::vector<double>, MechanismRecord> refined_;  ///< a tensor refinement's points
  int p0_ = 0, p1_ = 0;                                     ///< this group's block of the path
  // 5. One coordinate: every point so far, sorted, its group and its flattened tables.
  std::vector<double> all_;
  std::vector<int> owner_of_;
  std::vector<std::vector<double>> summary_;
  std::vector<int> rows_;  ///< each record's database row
  int N_all_ = 0;
  double worst_mac_ = 1.0, worst_all_ = 1.0;
};

}  // namespace gmp
