// gmp-build: the distributed GMP database builder.
//
// For every point of a uniform θ grid it computes the configuration-dependent mode set (the
// lowest eigenmodes of the loaded part with the slider clamped, plus static constraint modes),
// its analytic θ-sensitivity, and the projected matrices of the reduced model, and writes them
// all into one HDF5 database, collectively from all ranks (schema: common/database_schema.hpp).
//
// Usage:
//   mpirun -np P build/bin/gmp-build INPUT.toml -o DB.h5 [--grid-points N] [--set KEY=VALUE ...]
//          [--ranks-per-point K] [--force] [--resume] [--no-psi] [--split-nodes]
//          [--refine-tol EPS [--max-points M] [--min-spacing DS] [--refine-interp linear|cubic]]
//          [-- PETSc/SLEPc options: -log_view, -eps_*, -st_*, -options_file F, ...]
// Sample runs:
//   mpirun -np 2 build/bin/gmp-build inputs/slider_beam_1eig_1static.toml -o db.h5
//   mpirun -np 2 build/bin/gmp-build inputs/slider_beam_2eig.toml -o db.h5 --ranks-per-point 2
//   mpirun -np 2 build/bin/gmp-build inputs/slider_beam_2eig.toml -o db.h5 -- -log_view -eps_tol 1e-12
// Our options come first and are checked (an unknown one is an error, exit code 2); PETSc and
// SLEPc read only what follows "--" (and the PETSC_OPTIONS environment variable).
//
// The P ranks form P/K groups of K ranks; each group owns a contiguous block of grid points and
// solves each of them with PETSc objects distributed over the group. Any P and K (K dividing P,
// more ranks than points included) give the same database. With --refine-tol the grid is then
// refined adaptively: intervals whose midpoint the runtime's interpolation misses by more than EPS
// (Frobenius error of Mr, Kr, the load or the outputs relative to the largest norm of that
// quantity on the grid; of G1 and H through the terms they add to the reduced equations for the
// input's motion, in units of Kr) are bisected, round after round, within --max-points and into
// halves no narrower than --min-spacing (default 1e-4 of the θ range); the database then has a
// non-uniform grid. G1 and H jump where the slider crosses an element node:
// --split-nodes (implied by --refine-tol) replaces the grid points near each node inside the
// range by a pair θ_k ± δ (δ = 1e-7 of the range), a break that the interpolation keeps sharp
// (common/interpolation.hpp), so that no grid spacing smears the jumps and refinement is spent
// on the smooth variation. --no-psi leaves out /modes/psi
// and /modes/psi_theta (large models; the runtime then cannot return all DOFs). The file is written under a
// temporary name in the target folder and renamed only when every rank has succeeded; an
// existing database is kept unless --force is given. Every computed point is also checkpointed in
// DB.h5.partial/ (builder/checkpoint.hpp): after a crash, a kill or Ctrl-C (SIGINT/SIGTERM stop
// after the point at hand), --resume computes only the missing points. Exit codes: 0 success,
// 1 a computation or I/O failed (the failing rank's message is printed), 2 bad input or command
// line, 128 + signal when interrupted. (--abort-after K makes rank 0 die after K new points: for
// the tests of --resume only.)
//
// A mechanism input (database v2, builder/build_mechanism.hpp) takes --refine-tol, --max-points,
// --min-spacing (in the coordinate's units; default 1e-4 of its range or period) and
// --refine-interp too, measured on the outputs' quasi-static responses to the rigid motion's
// inertial loads and to each external load, and is checkpointed and resumed alike;
// --split-nodes splits its grid at the coordinate's breaks (a sliding joint's element nodes).
#include <slepceps.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "builder/build_mechanism.hpp"
#include "builder/refinement.hpp"
#include "builder/checkpoint.hpp"
#include "builder/collective.hpp"
#include "builder/database_writer.hpp"
#include "builder/mode_set.hpp"
#include "builder/petsc_check.hpp"
#include "builder/point_solver.hpp"
#include "common/beam_model.hpp"
#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "common/input.hpp"
#include "common/interpolation.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/toml_reader.hpp"
#include "common/progress.hpp"

namespace {

struct Options {
  std::string input, output;
  std::vector<std::string> sets;  // --set KEY=VALUE changes of the input
  int grid_points = 0;  // 0: from the input
  int ranks_per_point = 1;
  double refine_tol = 0.0;  // 0: no adaptive refinement
  int max_points = 1000;
  double min_spacing = 0.0;  // 0: 1e-4 of the θ range
  std::string refine_interp = "linear";
  bool force = false, no_psi = false, resume = false, split_nodes = false;
  int abort_after = 0;  // test only: rank 0 dies after this many new points
};

/// Our options (CLI11), from the arguments before the first "--"; PETSc took the ones after it.
/// Returns -1 to go on, else the exit code (0 after --help, 2 for a bad command line); only rank 0
/// prints.
int parse_options(int argc, char** argv, int rank, Options* o) {
  CLI::App app{"gmp-build: the GMP database builder (MPI, PETSc, SLEPc, parallel HDF5)"};
  app.footer(
      "PETSc and SLEPc options go after \"--\", e.g.\n"
      "  mpirun -np 2 gmp-build IN.toml -o DB.h5 -- -log_view -eps_tol 1e-12\n"
      "(or in the PETSC_OPTIONS environment variable).\n");
  app.add_option("input", o->input, "input file (TOML)")->required();
  app.add_option("-o,--output", o->output, "the database to write (HDF5)")->required();
  app.add_option("--set", o->sets, "change a value of the input, KEY=VALUE (e.g. beam.elements=60); repeatable; "
                                   "the database records the changed input");
  app.add_option("--grid-points", o->grid_points, "points of the uniform theta grid (overrides the input)")
      ->check(CLI::Range(2, 100000000));
  app.add_option("--ranks-per-point", o->ranks_per_point, "ranks that solve one grid point together (K)")
      ->check(CLI::Range(1, 1 << 20));
  app.add_flag("--force", o->force, "replace an existing database or checkpoint");
  app.add_flag("--resume", o->resume, "go on from the checkpoint of an interrupted build");
  app.add_flag("--no-psi", o->no_psi, "leave /modes/psi and /modes/psi_theta out of the database");
  app.add_flag("--split-nodes", o->split_nodes, "split the grid at the element nodes (a break at each)");
  CLI::Option* tol = app.add_option("--refine-tol", o->refine_tol, "adaptive refinement to this relative error")
                         ->check(CLI::Range(0.0, 1.0) & CLI::PositiveNumber);
  app.add_option("--max-points", o->max_points, "at most this many grid points when refining")
      ->check(CLI::Range(2, 100000000))->needs(tol);
  app.add_option("--min-spacing", o->min_spacing, "no refined interval narrower than this (the coordinate's units)")
      ->check(CLI::PositiveNumber);
  app.add_option("--refine-interp", o->refine_interp, "the interpolation refinement measures")
      ->check(CLI::IsMember({"linear", "cubic"}))->needs(tol);
  app.add_option("--abort-after", o->abort_after, "tests only: rank 0 dies after this many new points")
      ->check(CLI::PositiveNumber)->group("");
  std::ostringstream out, err;
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e, out, err);
    if (rank == 0) {
      std::fputs(out.str().c_str(), stdout);
      std::fputs(err.str().c_str(), stderr);
      if (rc && argc > 1)
        for (int i = 1; i < argc; ++i)
          if (argv[i][0] == '-' && argv[i][1] != '-' && std::strcmp(argv[i], "-o") != 0 &&
              std::strcmp(argv[i], "-h") != 0) {
            std::fprintf(stderr, "gmp-build: '%s' looks like a PETSc option: those go after \"--\"\n", argv[i]);
            break;
          }
    }
    return rc == 0 ? 0 : 2;
  }
}

/// Ends PETSc and SLEPc (and MPI), after popping the error handler that main pushed.
void finalize() {
  PetscPopErrorHandler();
  SlepcFinalize();
}

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

bool exists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

/// Mass-weighted MAC of two mode sets, column by column.
Eigen::VectorXd mac(const gmp::HermiteBeam& beam, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::VectorXd m(a.cols());
  for (int j = 0; j < a.cols(); ++j) {
    const double ab = a.col(j).dot(beam.mass() * b.col(j));
    m(j) = ab * ab / (a.col(j).dot(beam.mass() * a.col(j)) * b.col(j).dot(beam.mass() * b.col(j)));
  }
  return m;
}

/// The first grid: N uniform points on [θmin, θmax]; with `split`, every element node θ_k strictly
/// inside the range gets the pair θ_k ± δ (δ = 1e-7 of the range, far below the interpolation's
/// break width) instead of the uniform points within `min_spacing` of it. `nodes` counts the pairs.
std::vector<double> initial_grid(const gmp::Input& in, int N, bool split, double min_spacing, double le,
                                 int* nodes) {
  const double range = in.theta_max - in.theta_min;
  std::vector<double> x(N);
  for (int p = 0; p < N; ++p) x[p] = p == N - 1 ? in.theta_max : in.theta_min + range * p / (N - 1);
  *nodes = 0;
  if (!split) return x;
  std::vector<double> knots;
  for (int k = 1; k < in.beam.elements; ++k) knots.push_back(k * le);
  return gmp::split_at_breaks(x, knots, min_spacing, nodes);
}

/// The projected quantities of the reduced model at θ from its mode set (paper Eqs. 19–24 for
/// an imposed θ): Mr, Kr, G1 = ΨᵀMΨ,θ, H = Ψ,θᵀMΨ,θ, the load and the output rows.
gmp::PointRecord project(const gmp::HermiteBeam& beam, double theta, const gmp::ModeSet& ms,
                         const gmp::RawModes& raw, int n_freq) {
  gmp::PointRecord r;
  r.theta = theta;
  const Eigen::MatrixXd MPsi = beam.mass() * ms.psi;
  r.M = ms.psi.transpose() * MPsi;
  r.K = ms.psi.transpose() * (beam.stiffness() * ms.psi);
  r.G1 = MPsi.transpose() * ms.psi_theta;
  r.H = ms.psi_theta.transpose() * (beam.mass() * ms.psi_theta);
  r.load = ms.psi.transpose() * beam.tip_load();
  r.output = ms.psi.row(beam.tip_w_dof());
  r.psi = ms.psi;
  r.psi_theta = ms.psi_theta;
  r.frequency_hz = raw.lambda.head(n_freq).cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
  r.loaded_fraction = ms.loaded_fraction;
  r.rotation = ms.rotation;
  Eigen::LLT<Eigen::MatrixXd> llt(r.M);
  GMP_VERIFY(llt.info() == Eigen::Success,
             "theta = " << theta << " m: the reduced mass matrix is not positive definite "
                        "(the modes are linearly dependent)");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // 1. Initialize MPI, PETSc and SLEPc with the arguments after "--" (ours come before it);
  //    PETSc errors come back to us as codes.
  int ours = argc;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--") {
      ours = i;
      break;
    }
  std::vector<char*> petsc_argv{argv[0]};
  for (int i = ours + 1; i < argc; ++i) petsc_argv.push_back(argv[i]);
  petsc_argv.push_back(nullptr);
  int petsc_argc = static_cast<int>(petsc_argv.size()) - 1;
  char** petsc_args = petsc_argv.data();
  if (SlepcInitialize(&petsc_argc, &petsc_args, nullptr, nullptr)) return 1;
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  // Ours, not PETSc's: stop after the point at hand, keeping the checkpoint.
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  int rank, size, code = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  const double t_start = MPI_Wtime();
  std::string tmp_path, opt_output;

  try {
    // 2. Options and input (every rank reads the same file and reaches the same verdict).
    Options opt;
    if (const int rc = parse_options(ours, argv, rank, &opt); rc >= 0) {
      finalize();
      return rc;
    }
    opt_output = opt.output;
    std::string bad;
    gmp::Input in;
    bool mechanism = false;  // a mechanism input (issue 11): database v2, by builder/build_mechanism.hpp
    try {
      mechanism = gmp::is_mechanism_input(gmp::toml_input::read_file(opt.input), opt.input);
      if (mechanism) {
        gmp::MechanismBuild check;
        check.input = opt.input;
        check.sets = opt.sets;
        check.split_breaks = opt.split_nodes;
        in.text = gmp::check_mechanism_build(check).text;  // for the checkpoint's manifest
      } else {
        in = gmp::read_input(opt.input, opt.sets);
        if (opt.grid_points) in.reduction.grid_points = opt.grid_points;
        if (opt.min_spacing <= 0) opt.min_spacing = 1e-4 * (in.theta_max - in.theta_min);
        if (opt.refine_tol > 0) opt.split_nodes = true;  // refinement is for the smooth variation
      }
      if (size % opt.ranks_per_point)
        throw gmp::InputError("--ranks-per-point " + std::to_string(opt.ranks_per_point) +
                              " does not divide the " + std::to_string(size) + " ranks");
      if (exists(opt.output) && !opt.force)
        throw gmp::InputError(opt.output + ": exists; pass --force to replace it");
      struct stat st {};
      const std::string dir = opt.output.find('/') == std::string::npos
                                  ? "." : opt.output.substr(0, opt.output.rfind('/') + (opt.output.rfind('/') == 0));
      if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || access(dir.c_str(), W_OK) != 0)
        throw gmp::InputError(opt.output + ": cannot write into folder '" + dir + "'");
    } catch (const gmp::InputError& e) {
      bad = e.what();
    }
    if (!bad.empty()) {
      if (rank == 0) std::fprintf(stderr, "gmp-build: error: %s\n", bad.c_str());
      finalize();
      return 2;
    }
    // The checkpoint folder: everything that changes the result goes into its manifest.
    std::ostringstream manifest;
    manifest << in.text << "\n# gmp-build: grid_points " << (mechanism ? opt.grid_points : in.reduction.grid_points)
             << " refine_tol " << opt.refine_tol
             << " max_points " << opt.max_points << " min_spacing " << opt.min_spacing << " refine_interp "
             << opt.refine_interp << " split_nodes " << opt.split_nodes << "\n";
    if (rank == 0) {
      try {
        gmp::Checkpoint::prepare(opt.output, manifest.str(), opt.resume, opt.force);
      } catch (const gmp::InputError& e) {
        bad = e.what();
      }
    }
    int bad_len = static_cast<int>(bad.size());
    MPI_Bcast(&bad_len, 1, MPI_INT, 0, PETSC_COMM_WORLD);
    bad.resize(bad_len);
    MPI_Bcast(bad.data(), bad_len, MPI_CHAR, 0, PETSC_COMM_WORLD);
    if (!bad.empty()) {
      if (rank == 0) std::fprintf(stderr, "gmp-build: error: %s\n", bad.c_str());
      finalize();
      return 2;
    }

    if (mechanism) {
      gmp::MechanismBuild mb;
      mb.input = opt.input;
      mb.output = opt.output;
      mb.sets = opt.sets;
      mb.grid_points = opt.grid_points;
      mb.ranks_per_point = opt.ranks_per_point;
      mb.write_psi = !opt.no_psi;
      mb.refine_tol = opt.refine_tol;
      mb.max_points = opt.max_points;
      mb.min_spacing = opt.min_spacing;
      mb.refine_cubic = opt.refine_interp == "cubic";
      mb.split_breaks = opt.split_nodes;
      mb.resume = opt.resume;
      mb.abort_after = opt.abort_after;
      mb.stop = &g_signal;
      gmp::build_mechanism(PETSC_COMM_WORLD, mb);
      finalize();
      return 0;
    }
    const gmp::HermiteBeam beam(in.beam);
    const int K = opt.ranks_per_point, groups = size / K;
    int split = 0;
    const std::vector<double> initial = initial_grid(in, in.reduction.grid_points, opt.split_nodes,
                                                     opt.min_spacing, beam.element_length(), &split);
    const int N = static_cast<int>(initial.size());
    std::vector<int> static_dofs;
    for (const auto& s : in.reduction.static_modes)
      if (s == "tip") static_dofs.push_back(beam.tip_w_dof());
    if (rank == 0)
      std::fprintf(stderr,
                   "gmp-build: input %s -> %s\n  beam: %d elements, %d DOFs; theta grid: %d points "
                   "on [%g, %g] m%s\n  mode set: %s\n  %d ranks in %d groups of %d\n",
                   opt.input.c_str(), opt.output.c_str(), in.beam.elements, beam.n_dof(), N,
                   in.theta_min, in.theta_max,
                   opt.split_nodes ? (" (" + std::to_string(in.reduction.grid_points) + " uniform, split at " +
                                      std::to_string(split) + " element nodes)").c_str() : "",
                   in.reduction.eigenmodes >= 0
                       ? gmp::describe_mode_set(in.reduction.eigenmodes, in.reduction.static_modes).c_str()
                       : ("loaded eigenmodes below " + std::to_string(in.reduction.eigen_frequency_max) + " Hz").c_str(),
                   size, groups, K);

    // 3. Groups of K ranks. Every list of θ points to compute is cut into contiguous blocks, one
    //    per group; all ranks of a group hold the results of its block.
    MPI_Comm group;
    MPI_Comm_split(PETSC_COMM_WORLD, rank / K, rank, &group);
    int grank;
    MPI_Comm_rank(group, &grank);
    const int g = rank / K;
    auto block_first = [&](int count, int gg) { return static_cast<int>((static_cast<long>(count) * gg) / groups); };

    gmp::Checkpoint checkpoint(opt.output, opt.resume, rank, grank == 0);
    if (rank == 0) checkpoint.report(opt.resume);
    long new_points = 0;

    gmp::StageTimes times;
    std::vector<gmp::PointRecord> recs;  // this group's points, from every round
    std::string err;
    int k_modes = in.reduction.eigenmodes;
    gmp::ModeSelection sel;
    sel.static_dofs = static_dofs;
    const int n = beam.n_dof();
    std::vector<double> grid;  // every θ computed so far, sorted (identical on all ranks)
    std::vector<std::vector<double>> summary;  // per point of `grid`: what refinement compares
    int rounds = 0;
    {
      gmp::PointSolver solver(group, beam, static_dofs);
      auto mode_set_at = [&](double theta, int k, gmp::RawModes* raw_out) {
        sel.eigenmodes = k;
        int nev = std::min(2 * std::max(k, 1) + 4, n - 2);
        for (;;) {
          gmp::RawModes raw = solver.solve(theta, nev, times);
          const double ts = MPI_Wtime();
          gmp::ModeSet ms = gmp::build_mode_set(beam, theta, raw, sel);
          times.selection += MPI_Wtime() - ts;
          const double top = std::sqrt(raw.lambda(nev - 1)) / (2 * M_PI);
          const bool enough_for_threshold =
              k > 0 || in.reduction.eigen_frequency_max <= 0 ||
              top > (1 + sel.cluster_gap) * in.reduction.eigen_frequency_max;
          if (!ms.need_more_modes && enough_for_threshold) {
            if (raw_out) *raw_out = std::move(raw);
            return ms;
          }
          if (nev == n - 2)
            throw gmp::Error("theta = " + std::to_string(theta) + " m: all " + std::to_string(nev) +
                             " eigenpairs do not contain the requested loaded modes");
          nev = std::min(2 * nev, n - 2);
        }
      };
      try {
        // 4. The threshold rule: keep every loaded mode that is below f somewhere on the grid.
        if (k_modes < 0) {
          int local = 0;
          for (int p = block_first(N, g); p < block_first(N, g + 1); ++p) {
            const gmp::ModeSet ms = mode_set_at(initial[p], 0, nullptr);
            int below = 0;
            for (int i = 0; i < ms.loaded_hz.size(); ++i) below += ms.loaded_hz(i) < in.reduction.eigen_frequency_max;
            local = std::max(local, below);
          }
          k_modes = local;
        }
      } catch (const std::exception& e) {
        err = e.what();
      }
      if (in.reduction.eigenmodes < 0) {
        if (gmp::any_failed(PETSC_COMM_WORLD, err)) throw gmp::Error("");
        int kmax = 0;
        MPI_Allreduce(&k_modes, &kmax, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
        k_modes = kmax;
        if (k_modes == 0 && static_dofs.empty())
          throw gmp::InputError("no loaded eigenmode lies below eigen_frequency_max = " +
                                std::to_string(in.reduction.eigen_frequency_max) + " Hz and there are no static modes");
        if (k_modes + static_cast<int>(static_dofs.size()) > gmp::db::kMaxModes)
          throw gmp::InputError(opt.input + ": reduction.eigen_frequency_max = " +
                                std::to_string(in.reduction.eigen_frequency_max) + " Hz keeps " + std::to_string(k_modes) +
                                " loaded eigenmodes + " + std::to_string(static_dofs.size()) +
                                " static modes: a database holds at most " + std::to_string(gmp::db::kMaxModes) +
                                " modes; lower the threshold");
        if (rank == 0) std::fprintf(stderr, "  threshold rule: %d loaded eigenmode(s)\n", k_modes);
      }
      const int nd = k_modes + static_cast<int>(static_dofs.size());
      const int n_freq = std::min(2 * std::max(k_modes, 1) + 4, n - 2);

      // 5. The mode set, its sensitivity and the projection at every point of a list.
      PetscLogStage stage_projection = 0;
      GMP_PETSC(PetscLogStageRegister("GMP projection", &stage_projection));
      auto compute = [&](const std::vector<double>& thetas, const char* label) {
        const int q0 = block_first(static_cast<int>(thetas.size()), g);
        const int q1 = block_first(static_cast<int>(thetas.size()), g + 1);
        gmp::Progress progress(label, q1 - q0, rank == 0 ? stderr : nullptr);
        try {
          for (int p = q0; p < q1; ++p) {
            const double theta = thetas[p];
            const auto kept = checkpoint.previous().find(theta);
            if (kept != checkpoint.previous().end() && kept->second.psi.rows() == n &&
                kept->second.psi.cols() == nd && kept->second.frequency_hz.size() == n_freq) {  // computed by an earlier, interrupted run
              recs.push_back(kept->second);
              progress.update(p - q0 + 1);
              continue;
            }
            if (g_signal)
              throw gmp::Error("interrupted by signal " + std::to_string(g_signal) + " before theta = " +
                               std::to_string(theta) + " m; the points computed so far are kept in " +
                               gmp::Checkpoint::folder_for(opt.output) + ": run again with --resume");
            gmp::RawModes raw;
            const gmp::ModeSet ms = mode_set_at(theta, k_modes, &raw);
            gmp::PointRecord r;
            {
              const gmp::StageScope stage(stage_projection, &times.projection);
              r = project(beam, theta, ms, raw, n_freq);
            }
            checkpoint.append(r);
            recs.push_back(std::move(r));
            progress.update(p - q0 + 1);
            if (opt.abort_after && rank == 0 && ++new_points >= opt.abort_after) std::_Exit(9);  // tests only
          }
        } catch (const std::exception& e) {
          err = e.what();
        }
        if (gmp::any_failed(PETSC_COMM_WORLD, err)) throw gmp::Error("");
      };
      // What refinement compares, for the points computed last: θ, Mr, Kr, G1, H, load, output, gathered
      // from the group leaders to every rank and merged into `grid` and `summary`.
      const int per = 1 + 4 * nd * nd + nd + nd;
      auto gather = [&](size_t from) {
        std::vector<double> mine;
        if (grank == 0)
          for (size_t r = from; r < recs.size(); ++r) {
            const gmp::PointRecord& x = recs[r];
            mine.push_back(x.theta);
            for (const Eigen::MatrixXd* m : {&x.M, &x.K, &x.G1, &x.H})
              for (int i = 0; i < nd; ++i)
                for (int j = 0; j < nd; ++j) mine.push_back((*m)(i, j));
            for (int j = 0; j < nd; ++j) mine.push_back(x.load(j));
            for (int j = 0; j < nd; ++j) mine.push_back(x.output(0, j));
          }
        int count = static_cast<int>(mine.size());
        std::vector<int> counts(size), offsets(size, 0);
        MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, PETSC_COMM_WORLD);
        int total = 0;
        for (int r = 0; r < size; ++r) {
          offsets[r] = total;
          total += counts[r];
        }
        std::vector<double> all(total);
        MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE,
                       PETSC_COMM_WORLD);
        for (int at = 0; at < total; at += per) {
          const double th = all[at];
          const size_t pos = std::lower_bound(grid.begin(), grid.end(), th) - grid.begin();
          grid.insert(grid.begin() + pos, th);
          summary.insert(summary.begin() + pos, std::vector<double>(all.begin() + at + 1, all.begin() + at + per));
        }
      };

      // 6. The first grid (uniform, split at the nodes with --split-nodes), then (--refine-tol)
      //    rounds of bisection: the midpoint of every candidate interval is computed, compared with
      //    what the runtime's interpolation on the grid without it gives there, and the halves of
      //    each interval whose error exceeds the tolerance become the next round's candidates
      //    (largest errors first within --max-points; no half narrower than --min-spacing).
      compute(initial, "gmp-build (rank 0's block)");
      gather(0);
      if (opt.refine_tol > 0) {
        std::vector<gmp::Candidate> candidates;
        for (int p = 0; p + 1 < N; ++p)
          if (initial[p + 1] - initial[p] >= 2 * opt.min_spacing) candidates.emplace_back(initial[p], 1e300);
        const gmp::Interpolation kind =
            opt.refine_interp == "cubic" ? gmp::Interpolation::cubic : gmp::Interpolation::linear;
        while (!candidates.empty()) {
          const int room = opt.max_points - static_cast<int>(grid.size());
          if (room <= 0) break;
          gmp::select_candidates(candidates, room);
          std::vector<double> mids;
          std::vector<std::pair<double, double>> intervals;
          for (const auto& c : candidates) {
            const size_t i = std::lower_bound(grid.begin(), grid.end(), c.first) - grid.begin();
            intervals.emplace_back(grid[i], grid[i + 1]);
            mids.push_back(0.5 * (grid[i] + grid[i + 1]));
          }
          std::vector<size_t> order(mids.size());
          std::iota(order.begin(), order.end(), 0);
          std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return mids[a] < mids[b]; });
          std::vector<double> sorted_mids;
          for (size_t o : order) sorted_mids.push_back(mids[o]);
          // The interpolation of the grid as it was before this round.
          const gmp::Grid coarse(grid);
          std::vector<double> flat;
          for (const auto& v : summary) flat.insert(flat.end(), v.begin(), v.end());
          // As the runtime does: G1 and H linear whatever the interpolation of the rest.
          const gmp::Table table(coarse, flat, per - 1, kind);
          const gmp::Table table_linear(coarse, flat, per - 1, gmp::Interpolation::linear);
          std::vector<double> interp_linear(per - 1);
          ++rounds;
          const size_t before = recs.size();
          compute(sorted_mids, ("gmp-build refinement round " + std::to_string(rounds)).c_str());
          gather(before);
          // Error of each interval: the largest Frobenius error of Mr, Kr, the load and the output
          // rows, each relative to the quantity's largest norm on the grid, and of G1 and H weighted
          // by what they add to the reduced equations (see below). The jumps of G1 and H at the
          // element nodes sit in the breaks, which are never candidates.
          gmp::Bisection round(opt.refine_tol, opt.min_spacing);
          std::vector<double> interp(per - 1);
          const int q = nd * nd;
          const int parts[6][2] = {{0, q}, {q, 2 * q}, {4 * q, 4 * q + nd}, {4 * q + nd, 4 * q + 2 * nd},
                                   {2 * q, 3 * q}, {3 * q, 4 * q}};
          double scale[6];
          for (int part = 0; part < 6; ++part) {
            scale[part] = 0;
            for (const auto& v : summary) {
              double x2 = 0;
              for (int j = parts[part][0]; j < parts[part][1]; ++j) x2 += v[j] * v[j];
              scale[part] = std::max(scale[part], std::sqrt(x2));
            }
            scale[part] = std::max(scale[part], 1e-300);
          }
          // G1 and H enter the stiffness and damping of the reduced equations as θ̈ G1, θ̇² H and
          // 2 θ̇ G1 δ̇ (δ̇ ~ ω δ, ω² ~ ‖Kr‖ / ‖Mr‖): with the input's largest θ̇ and θ̈ their errors
          // are measured in units of ‖Kr‖, like an error of Kr. A slider at rest (amplitude 0)
          // makes them irrelevant.
          const double v_max = in.motion.amplitude * in.motion.omega();
          const double a_max = v_max * in.motion.omega();
          const double omega = std::sqrt(scale[1] / scale[0]);
          scale[4] = scale[1] / std::max(2 * v_max * omega + a_max, 1e-300);
          scale[5] = scale[1] / std::max(v_max * v_max, 1e-300);
          for (size_t c = 0; c < mids.size(); ++c) {
            const double m = mids[c];
            gmp::interpolate_as_runtime(coarse, table, table_linear, m, 2 * q, 4 * q, interp, interp_linear);
            const std::vector<double>& exact =
                summary[std::lower_bound(grid.begin(), grid.end(), m) - grid.begin()];
            double e = 0;
            for (int part = 0; part < 6; ++part) {
              double d2 = 0;
              for (int j = parts[part][0]; j < parts[part][1]; ++j) d2 += (interp[j] - exact[j]) * (interp[j] - exact[j]);
              e = std::max(e, std::sqrt(d2) / scale[part]);
            }
            round.judge(intervals[c].first, m, intervals[c].second, e);
          }
          if (rank == 0) round.report(rounds, mids.size(), grid.size());
          candidates = std::move(round.next);
        }
      }
    }

    // 7. Global order: each record's row in the sorted grid; MAC with the previous grid point,
    //    whose Ψ comes from the group that computed it.
    const int N_all = static_cast<int>(grid.size());
    const std::vector<int> rows = gmp::rows_in_grid(grid, recs);
    std::vector<int> owner(N_all, -1), mine_owner(N_all, -1);
    if (grank == 0)
      for (int row : rows) mine_owner[row] = rank;
    MPI_Allreduce(mine_owner.data(), owner.data(), N_all, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
    const int nd_all = recs.empty() ? 0 : static_cast<int>(recs[0].psi.cols());
    int nd_max = 0;
    MPI_Allreduce(&nd_all, &nd_max, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
    const int count = n * nd_max;
    std::vector<MPI_Request> req;
    std::vector<Eigen::MatrixXd> prev(recs.size());
    if (grank == 0)
      for (size_t r = 0; r < recs.size(); ++r) {
        const int row = rows[r];
        if (row > 0 && owner[row - 1] != rank) {
          prev[r].resize(n, nd_max);
          req.emplace_back();
          MPI_Irecv(prev[r].data(), count, MPI_DOUBLE, owner[row - 1], row, PETSC_COMM_WORLD, &req.back());
        }
        if (row + 1 < N_all && owner[row + 1] != rank) {
          req.emplace_back();
          MPI_Isend(recs[r].psi.data(), count, MPI_DOUBLE, owner[row + 1], row + 1, PETSC_COMM_WORLD, &req.back());
        }
      }
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
    double worst_mac = 1.0;
    for (size_t r = 0; r < recs.size(); ++r) {
      const int row = rows[r];
      if (row == 0) {
        recs[r].mac = Eigen::VectorXd::Ones(nd_max);
      } else {
        const bool local = r > 0 && rows[r - 1] == row - 1;
        recs[r].mac = grank == 0 || local ? mac(beam, recs[r].psi, local ? recs[r - 1].psi : prev[r])
                                          : Eigen::VectorXd::Ones(nd_max);  // only leaders write
      }
      worst_mac = std::min(worst_mac, recs[r].mac.minCoeff());
    }
    double worst_all = 1.0;
    MPI_Reduce(&worst_mac, &worst_all, 1, MPI_DOUBLE, MPI_MIN, 0, PETSC_COMM_WORLD);

    // 8. Write the database collectively under a temporary name, then rename.
    gmp::DatabaseHeader hdr;
    hdr.input_text = in.text;
    hdr.mode_set = gmp::describe_mode_set(k_modes, in.reduction.static_modes);
    hdr.n_dof = n;
    hdr.n_modes = nd_max;
    hdr.n_freq = std::min(2 * std::max(k_modes, 1) + 4, n - 2);
    hdr.n_points = N_all;
    hdr.ranks = size;
    hdr.ranks_per_point = K;
    hdr.write_psi = !opt.no_psi;
    hdr.build_seconds = MPI_Wtime() - t_start;
    long pid = rank == 0 ? static_cast<long>(getpid()) : 0;
    MPI_Bcast(&pid, 1, MPI_LONG, 0, PETSC_COMM_WORLD);
    tmp_path = opt.output + ".tmp." + std::to_string(pid);
    PetscLogStage stage_write = 0;
    GMP_PETSC(PetscLogStageRegister("GMP write", &stage_write));
    try {
      const gmp::StageScope stage(stage_write, &times.write);
      gmp::write_database(PETSC_COMM_WORLD, tmp_path, hdr, rows, recs, grank == 0);
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (gmp::any_failed(PETSC_COMM_WORLD, err)) throw gmp::Error("");
    if (rank == 0 && std::rename(tmp_path.c_str(), opt.output.c_str()) != 0)
      err = "renaming " + tmp_path + " to " + opt.output + " failed";
    if (gmp::any_failed(PETSC_COMM_WORLD, err)) throw gmp::Error("");
    tmp_path.clear();
    if (rank == 0) gmp::Checkpoint::remove(opt.output);  // the database is in place

    // 9. Report: time per stage (slowest rank), per point, and the peak memory of a rank.
    double mine[6] = {times.assembly, times.eigensolve, times.static_modes, times.selection,
                      times.projection, times.write},
           worst[6];
    MPI_Reduce(mine, worst, 6, MPI_DOUBLE, MPI_MAX, 0, PETSC_COMM_WORLD);
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    long peak_kb = ru.ru_maxrss, peak_all = 0;
    MPI_Reduce(&peak_kb, &peak_all, 1, MPI_LONG, MPI_MAX, 0, PETSC_COMM_WORLD);
    if (rank == 0) {
      const double total = MPI_Wtime() - t_start;
      std::fprintf(stderr,
                   "gmp-build: wrote %s (%d points%s, %d modes: %s)\n"
                   "  stages (slowest rank) [s]: assembly %.3f, eigensolve %.3f, static modes %.3f, "
                   "selection and sensitivity %.3f, projection %.3f, write %.3f\n"
                   "  wall time %.3f s, %.2f ms per point per group; min MAC with the neighbour %.6f; "
                   "peak memory per rank %.1f MB\n",
                   opt.output.c_str(), N_all,
                   opt.refine_tol > 0 ? (", adaptive after " + std::to_string(rounds) + " rounds").c_str() : "",
                   nd_max, hdr.mode_set.c_str(), worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], total,
                   1e3 * total * groups / N_all, worst_all, peak_all / 1024.0);
    }
    MPI_Comm_free(&group);
  } catch (const gmp::InputError& e) {
    if (rank == 0) std::fprintf(stderr, "gmp-build: error: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    if (rank == 0 && *e.what()) std::fprintf(stderr, "gmp-build: error: %s\n", e.what());
    code = 1;
  }
  if (!tmp_path.empty() && rank == 0) std::remove(tmp_path.c_str());
  if (code == 1 && g_signal) code = 128 + g_signal;
  if (code && rank == 0) {
    std::fprintf(stderr, "gmp-build: failed; no database written\n");
    if (code != 2 && exists(gmp::Checkpoint::folder_for(opt_output)))
      std::fprintf(stderr, "gmp-build: the points computed so far are kept in %s; --resume goes on from them\n",
                   gmp::Checkpoint::folder_for(opt_output).c_str());
  }
  finalize();
  return code;
}
