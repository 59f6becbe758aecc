#include "builder/build_mechanism.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "builder/collective.hpp"
#include "builder/database_writer.hpp"
#include "builder/mechanism_point.hpp"
#include "builder/point_solver.hpp"
#include "common/error.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/progress.hpp"

namespace gmp {

namespace {

/// Per column j: Ψa_jᵀ M Ψb_j (the sign that makes b follow a) and the mass-weighted MAC.
void compare(const Model::Sparse& M, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::VectorXd* sign,
             Eigen::VectorXd* mac) {
  const Eigen::MatrixXd Mb = M * b;
  sign->resize(a.cols());
  mac->resize(a.cols());
  for (int j = 0; j < a.cols(); ++j) {
    const double ab = a.col(j).dot(Mb.col(j));
    (*sign)(j) = ab < 0 ? -1.0 : 1.0;
    (*mac)(j) = ab * ab / (a.col(j).dot(M * a.col(j)) * b.col(j).dot(Mb.col(j)));
  }
}

}  // namespace

void build_mechanism(MPI_Comm world, const MechanismBuild& b) {
  const double t_start = MPI_Wtime();
  int rank, size;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);

  // 1. The input and its reduction.
  const MechanismSpec spec = read_mechanism(b.input, b.sets);
  const ReductionSpec& red = spec.reduction;
  if (!red.present)
    throw InputError(b.input + ": no [reduction] section: gmp-build needs grid_points, eigenmodes and a range "
                               "(or periodic = true)");
  const Mechanism model(spec);
  const std::vector<RigidCoordinate> coords = model.rigid_coordinates();
  if (coords.size() != 1)
    throw InputError(b.input + ": gmp-build reduces one rigid coordinate (several are issue 12's)");
  if (!spec.loads.empty() || !spec.force_elements.empty() || spec.gravity[0] != 0.0 || spec.gravity[1] != 0.0)
    throw InputError(b.input + ": loads, gravity and force elements between bodies are not reduced yet for mechanisms");
  const int N = b.grid_points > 0 ? b.grid_points : red.grid_points;
  if (b.ranks_per_point < 1 || size % b.ranks_per_point)
    throw InputError("--ranks-per-point " + std::to_string(b.ranks_per_point) + " does not divide the " +
                     std::to_string(size) + " ranks");
  std::vector<double> grid(N);
  for (int p = 0; p < N; ++p)
    grid[p] = red.periodic ? red.range[0] + 2 * M_PI * p / N
                           : (p == N - 1 ? red.range[1] : red.range[0] + (red.range[1] - red.range[0]) * p / (N - 1));
  ModeSetOptions mo;
  mo.eigenmodes = red.eigenmodes;
  mo.inertial_static = red.inertial_static_modes;
  mo.stress_stiffening = red.stress_stiffening;
  const int n = model.n_dof(), nd = mo.eigenmodes + (mo.inertial_static ? 2 : 0);
  const int nev = mo.eigenmodes + 2;
  const std::string mode_set = std::to_string(mo.eigenmodes) + " eigenmode" + (mo.eigenmodes == 1 ? "" : "s") +
                               (mo.inertial_static ? " + 2 inertial static modes (unit theta'' and theta'^2)" : "") +
                               (mo.stress_stiffening ? ", stress stiffening" : ", no stress stiffening");
  const int K = b.ranks_per_point, groups = size / K, g = rank / K;
  if (rank == 0)
    std::fprintf(stderr,
                 "gmp-build: mechanism %s -> %s\n  %d DOFs, %d constraints; coordinate %s on %d points of [%g, %g]%s\n"
                 "  mode set: %s\n  %d ranks in %d groups of %d\n",
                 b.input.c_str(), b.output.c_str(), n, model.n_constraints(), coords[0].name.c_str(), N, red.range[0],
                 red.range[1], red.periodic ? " (periodic)" : "", mode_set.c_str(), size, groups, K);

  // 2. Groups of K ranks, each with a contiguous block of points.
  MPI_Comm group, column;
  MPI_Comm_split(world, g, rank, &group);
  int grank;
  MPI_Comm_rank(group, &grank);
  MPI_Comm_split(world, grank, rank, &column);  // the ranks of equal place in every group
  const int p0 = static_cast<int>(static_cast<long>(N) * g / groups);
  const int p1 = static_cast<int>(static_cast<long>(N) * (g + 1) / groups);
  std::vector<MechanismRecord> recs;
  std::string err;
  Model::Sparse M;
  StageTimes times;
  try {
    Eigen::VectorXd z0, q0, v0;
    model.initial_pose(z0);
    model.initial_state(q0, v0);
    const double theta0 = q0(coords[0].dof);
    MechanismSolver solver(group);
    Progress progress("gmp-build (rank 0's block)", p1 - p0, rank == 0 ? stderr : nullptr);
    // Each point is reached from the last in steps of at most 0.1 (the block's first from the
    // initial pose), so that every point, whatever the grid and the partition, closes the loop on
    // the initial pose's branch.
    Eigen::VectorXd z = z0;
    double at = theta0;
    for (int p = p0; p < p1; ++p) {
      const int steps = static_cast<int>(std::ceil(std::abs(grid[p] - at) / 0.1));
      for (int s = 1; s < steps; ++s)
        z = rigid_configuration(model, Eigen::VectorXd::Constant(1, at + (grid[p] - at) * s / steps), z).z;
      at = grid[p];
      const PointModel pm = linearize_at(model, grid[p], z);
      z = pm.rho.z;
      const Eigen::MatrixXd loads = needs_inertial_responses(mo) ? inertial_loads(pm) : Eigen::MatrixXd(n, 0);
      const RawModes raw = solver.solve(pm, nev, loads, times);
      const double ts = MPI_Wtime();
      const PointModes modes = point_modes(pm, raw, mo);
      times.selection += MPI_Wtime() - ts;
      const double tp = MPI_Wtime();
      recs.push_back(project_point(model, pm, modes));
      times.projection += MPI_Wtime() - tp;
      M = pm.M;
      progress.update(p - p0 + 1);
    }
  } catch (const std::exception& e) {
    err = e.what();
  }
  if (any_failed(world, err)) throw Error("");

  // 3. Tracking: signs within the block, then across blocks by a product scan (each rank gets
  //    the last Ψ of the same place in the previous group), then the seam of a periodic grid.
  double worst_mac = 1.0;
  for (size_t r = 1; r < recs.size(); ++r) {
    Eigen::VectorXd sign, mac;
    compare(M, recs[r - 1].psi, recs[r].psi, &sign, &mac);
    flip_modes(recs[r], sign);
    recs[r].mac = mac;
    worst_mac = std::min(worst_mac, mac.minCoeff());
  }
  Eigen::VectorXd relative = Eigen::VectorXd::Ones(nd), correction(nd);
  {
    Eigen::MatrixXd prev(n, nd);
    std::vector<MPI_Request> req;
    const bool has = !recs.empty();
    // The neighbour across a block boundary is the group owning the next (previous) point; with
    // more groups than points some blocks are empty and are skipped.
    auto owner = [&](int point) {
      int h = 0;
      while (static_cast<long>(N) * (h + 1) / groups <= point) ++h;
      return h;
    };
    if (has && p1 < N) {
      req.emplace_back();
      MPI_Isend(recs.back().psi.data(), n * nd, MPI_DOUBLE, owner(p1) * K + grank, 7, world, &req.back());
    }
    if (has && p0 > 0) {
      req.emplace_back();
      MPI_Irecv(prev.data(), n * nd, MPI_DOUBLE, owner(p0 - 1) * K + grank, 7, world, &req.back());
    }
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
    if (has && p0 > 0) {
      Eigen::VectorXd mac;
      compare(M, prev, recs.front().psi, &relative, &mac);
      recs.front().mac = mac;
      worst_mac = std::min(worst_mac, mac.minCoeff());
    }
    MPI_Scan(relative.data(), correction.data(), nd, MPI_DOUBLE, MPI_PROD, column);
    for (MechanismRecord& r : recs) flip_modes(r, correction);
  }
  if (red.periodic) {  // the last point against the first, across the seam
    Eigen::MatrixXd first(n, nd);
    int root = 0;  // the first rank of the group with point 0 (the first non-empty block)
    while (static_cast<long>(N) * (root / K + 1) / groups <= 0) root += K;
    if (rank == root) first = recs.front().psi;
    MPI_Bcast(first.data(), n * nd, MPI_DOUBLE, root, world);
    int bad = 0;
    std::string what;
    if (grank == 0 && p1 == N && !recs.empty()) {
      Eigen::VectorXd sign, mac;
      compare(M, recs.back().psi, first, &sign, &mac);
      worst_mac = std::min(worst_mac, mac.minCoeff());
      for (int j = 0; j < nd; ++j)
        if (sign(j) < 0) bad = 1, what += " " + std::to_string(j + 1);
    }
    int any = 0;
    MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, world);
    if (any && bad) err = "the tracked mode(s)" + what + " come back with the opposite sign after one period: a mode crossing inside the period?";
    if (any_failed(world, err)) throw Error("");
  }
  double worst_all = 1.0;
  MPI_Allreduce(&worst_mac, &worst_all, 1, MPI_DOUBLE, MPI_MIN, world);
  if (rank == 0 && worst_all < 0.5)
    std::fprintf(stderr, "  warning: a mode changes between neighbouring points (MAC %.3f): modes cross or veer; "
                         "refine the grid or keep another number of modes\n", worst_all);

  // 4. Write collectively under a temporary name, then rename.
  MechanismHeader h;
  h.base.input_text = spec.text;
  h.base.mode_set = mode_set;
  h.base.n_dof = n;
  h.base.n_modes = nd;
  h.base.n_freq = nev;
  h.base.n_points = N;
  h.base.ranks = size;
  h.base.ranks_per_point = K;
  h.base.write_psi = b.write_psi;
  h.base.build_seconds = MPI_Wtime() - t_start;
  h.coordinate = coords[0].name;
  h.outputs = model.output_info();
  h.base.n_out = static_cast<int>(h.outputs.size());
  for (const OutputInfo& o : h.outputs)
    if (o.depends == OutputInfo::Depends::coordinate && o.coordinate == 0) h.coordinate_units = o.units;
  if (h.coordinate_units.empty()) h.coordinate_units = red.periodic ? "rad" : "1";
  h.imposed = coords[0].imposed;
  h.periodic = red.periodic;
  h.period = red.periodic ? 2 * M_PI : 0.0;
  h.range_min = red.range[0];
  h.range_max = red.range[1];
  h.stress_stiffening = mo.stress_stiffening;
  h.law = model.coordinate(0);
  h.step = spec.integrator.step;
  h.rho_inf = spec.integrator.rho_inf;
  std::vector<int> rows(recs.size());
  for (size_t r = 0; r < recs.size(); ++r) rows[r] = p0 + static_cast<int>(r);
  long pid = rank == 0 ? static_cast<long>(getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_LONG, 0, world);
  const std::string tmp = b.output + ".tmp." + std::to_string(pid);
  const double tw = MPI_Wtime();
  try {
    write_mechanism_database(world, tmp, h, rows, recs, grank == 0);
  } catch (const std::exception& e) {
    err = e.what();
  }
  times.write = MPI_Wtime() - tw;
  bool failed = any_failed(world, err);
  if (!failed && rank == 0 && std::rename(tmp.c_str(), b.output.c_str()) != 0)
    err = "renaming " + tmp + " to " + b.output + " failed";
  failed = failed || any_failed(world, err);
  if (failed && rank == 0) std::remove(tmp.c_str());
  MPI_Comm_free(&group);
  MPI_Comm_free(&column);
  if (failed) throw Error("");

  // 5. Report.
  double mine[5] = {times.assembly, times.eigensolve, times.static_modes, times.selection + times.projection, times.write},
         worst[5];
  MPI_Reduce(mine, worst, 5, MPI_DOUBLE, MPI_MAX, 0, world);
  if (rank == 0)
    std::fprintf(stderr,
                 "gmp-build: wrote %s (%d points, %d modes: %s)\n  stages (slowest rank) [s]: assembly %.3f, "
                 "eigensolve %.3f, static modes %.3f, sensitivity and projection %.3f, write %.3f\n"
                 "  wall time %.3f s; min MAC with the neighbour %.6f\n",
                 b.output.c_str(), N, nd, mode_set.c_str(), worst[0], worst[1], worst[2], worst[3], worst[4],
                 MPI_Wtime() - t_start, worst_all);
}

}  // namespace gmp
