// gmp-build: the distributed GMP database builder.
//
// For every point of a grid over a mechanism's rigid coordinate θ it computes the rigid
// configuration ρ(θ), the configuration-dependent mode set (the lowest eigenmodes with the joints
// in place, by count or below a frequency, static modes of named loads and of the rigid motion's
// inertial loads), its analytic θ-sensitivity, and the projected quantities of the reduced model,
// and writes them all into one HDF5 database (v2), collectively from all ranks
// (builder/build_mechanism.hpp; schema: common/database_schema.hpp).
//
// Usage:
//   mpirun -np P build/bin/gmp-build INPUT.toml -o DB.h5 [--grid-points N] [--set KEY=VALUE ...]
//          [--ranks-per-point K] [--force] [--resume] [--no-psi] [--split-nodes|--no-split-nodes]
//          [--refine-tol EPS [--max-points M] [--min-spacing DS] [--refine-interp linear|cubic]]
//          [-- PETSc/SLEPc options: -log_view, -eps_*, -st_*, -options_file F, ...]
// Sample runs:
//   mpirun -np 2 build/bin/gmp-build inputs/slider_crank.toml -o crank.h5
//   mpirun -np 2 build/bin/gmp-build inputs/slider_beam_2eig.toml -o db.h5 --ranks-per-point 2
//   mpirun -np 2 build/bin/gmp-build inputs/slider_beam_2eig.toml -o db.h5 -- -log_view -eps_tol 1e-12
// Our options come first and are checked (an unknown one is an error, exit code 2); PETSc and
// SLEPc read only what follows "--" (and the PETSC_OPTIONS environment variable).
//
// The P ranks form P/K groups of K ranks; each group owns a contiguous block of grid points and
// solves each of them with PETSc objects distributed over the group. Any P and K (K dividing P,
// more ranks than points included) give the same database. With --refine-tol the grid is then
// refined adaptively: intervals whose midpoint the runtime's interpolation misses by more than EPS
// (the outputs' quasi-static responses to the rigid motion's inertial loads and to each external
// load, relative to their largest value on the grid) are bisected, round after round, within
// --max-points and into halves no narrower than --min-spacing (in the coordinate's units; default
// 1e-4 of its range or period); the database then has a non-uniform grid. With several
// coordinates each gridded axis is refined so (the other axes' points kept: the grid stays a tensor
// product), an interval missing the tolerance on any line along its axis. G1 and H jump where a
// sliding joint's guide crosses an element node: on such a coordinate gmp-build replaces the grid
// points near each of these breaks by a pair θ_k ± δ (δ = 1e-7 of the range), a break that the
// interpolation keeps sharp (common/interpolation.hpp); --no-split-nodes keeps the grid plain, and
// --split-nodes asks for the split (refused on a coordinate without breaks). --no-psi leaves out /modes/psi and /modes/psi_theta (large models;
// the runtime then cannot return all DOFs). The file is written under a temporary name in the
// target folder and renamed only when every rank has succeeded; an existing database is kept
// unless --force is given. Every computed point is also checkpointed in DB.h5.partial/
// (builder/checkpoint.hpp): after a crash, a kill or Ctrl-C (SIGINT/SIGTERM stop after the point
// at hand), --resume computes only the missing points. Exit codes: 0 success, 1 a computation or
// I/O failed (the failing rank's message is printed), 2 bad input or command line, 128 + signal
// when interrupted. (--abort-after K makes rank 0 die after K new points: for the tests of
// --resume only.)
#include <slepceps.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "builder/build_mechanism.hpp"
#include "builder/checkpoint.hpp"
#include "common/error.hpp"

namespace {

struct Options {
  std::string input, output;
  std::vector<std::string> sets;  // --set KEY=VALUE changes of the input
  int grid_points = 0;            // 0: from the input
  int ranks_per_point = 1;
  double refine_tol = 0.0;  // 0: no adaptive refinement
  int max_points = 1000;
  double min_spacing = 0.0;  // 0: 1e-4 of the θ range
  std::string refine_interp = "linear";
  bool force = false, no_psi = false, resume = false, split_nodes = false, no_split_nodes = false;
  int abort_after = 0;  // test only: rank 0 dies after this many new points
  gmp::MechanismBuild::Breaks breaks() const {
    using B = gmp::MechanismBuild::Breaks;
    return split_nodes ? B::split : no_split_nodes ? B::keep : B::automatic;
  }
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
  app.add_option(
      "--set", o->sets,
      "change a value of the input, KEY=VALUE (e.g. bodies.rod.elements=16); repeatable; "
      "the database records the changed input");
  app.add_option("--grid-points", o->grid_points,
                 "points of the uniform theta grid (overrides the input)")
      ->check(CLI::Range(2, 100000000));
  app.add_option("--ranks-per-point", o->ranks_per_point,
                 "ranks that solve one grid point together (K)")
      ->check(CLI::Range(1, 1 << 20));
  app.add_flag("--force", o->force, "replace an existing database or checkpoint");
  app.add_flag("--resume", o->resume, "go on from the checkpoint of an interrupted build");
  app.add_flag("--no-psi", o->no_psi, "leave /modes/psi and /modes/psi_theta out of the database");
  CLI::Option* split = app.add_flag(
      "--split-nodes", o->split_nodes,
      "split the grid at the element nodes, a break at each (the default where there are any)");
  app.add_flag("--no-split-nodes", o->no_split_nodes,
               "keep the grid plain at the element nodes (their jumps smeared)")
      ->excludes(split);
  CLI::Option* tol =
      app.add_option("--refine-tol", o->refine_tol, "adaptive refinement to this relative error")
          ->check(CLI::Range(0.0, 1.0) & CLI::PositiveNumber);
  app.add_option("--max-points", o->max_points, "at most this many grid points when refining")
      ->check(CLI::Range(2, 100000000))
      ->needs(tol);
  app.add_option("--min-spacing", o->min_spacing,
                 "no refined interval narrower than this (the coordinate's units)")
      ->check(CLI::PositiveNumber);
  app.add_option("--refine-interp", o->refine_interp, "the interpolation refinement measures")
      ->check(CLI::IsMember({"linear", "cubic"}))
      ->needs(tol);
  app.add_option("--abort-after", o->abort_after,
                 "tests only: rank 0 dies after this many new points")
      ->check(CLI::PositiveNumber)
      ->group("");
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
            std::fprintf(stderr,
                         "gmp-build: '%s' looks like a PETSc option: those go after \"--\"\n",
                         argv[i]);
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
  std::string opt_output;

  try {
    // 2. Options and input (every rank reads the same file and reaches the same verdict).
    Options opt;
    if (const int rc = parse_options(ours, argv, rank, &opt); rc >= 0) {
      finalize();
      return rc;
    }
    opt_output = opt.output;
    std::string bad, input_text;
    try {
      gmp::MechanismBuild check;
      check.input = opt.input;
      check.sets = opt.sets;
      check.breaks = opt.breaks();
      check.refine_tol = opt.refine_tol;
      check.grid_points = opt.grid_points;
      input_text = gmp::check_mechanism_build(check).text;  // for the checkpoint's manifest
      if (size % opt.ranks_per_point)
        throw gmp::InputError("--ranks-per-point " + std::to_string(opt.ranks_per_point) +
                              " does not divide the " + std::to_string(size) + " ranks");
      if (exists(opt.output) && !opt.force)
        throw gmp::InputError(opt.output + ": exists; pass --force to replace it");
      struct stat st {};
      const std::string dir =
          opt.output.find('/') == std::string::npos
              ? "."
              : opt.output.substr(0, opt.output.rfind('/') + (opt.output.rfind('/') == 0));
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
    manifest << input_text << "\n# gmp-build: grid_points " << opt.grid_points << " refine_tol "
             << opt.refine_tol << " max_points " << opt.max_points << " min_spacing "
             << opt.min_spacing << " refine_interp " << opt.refine_interp << " breaks "
             << static_cast<int>(opt.breaks()) << "\n";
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

    // 3. The build (builder/build_mechanism.hpp).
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
    mb.breaks = opt.breaks();
    mb.resume = opt.resume;
    mb.abort_after = opt.abort_after;
    mb.stop = &g_signal;
    gmp::build_mechanism(PETSC_COMM_WORLD, mb);
  } catch (const gmp::InputError& e) {
    if (rank == 0) std::fprintf(stderr, "gmp-build: error: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    if (rank == 0 && *e.what()) std::fprintf(stderr, "gmp-build: error: %s\n", e.what());
    code = 1;
  }
  if (code == 1 && g_signal) code = 128 + g_signal;
  if (code && rank == 0) {
    std::fprintf(stderr, "gmp-build: failed; no database written\n");
    if (code != 2 && exists(gmp::Checkpoint::folder_for(opt_output)))
      std::fprintf(
          stderr,
          "gmp-build: the points computed so far are kept in %s; --resume goes on from them\n",
          gmp::Checkpoint::folder_for(opt_output).c_str());
  }
  finalize();
  return code;
}
