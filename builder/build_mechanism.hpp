// gmp-build's work: a GMP database over a mechanism's rigid coordinates (the steps and their files:
// builder/build_steps.hpp).
//
// The grid (the input's [reduction]: a range, or one period that wraps; split at the coordinate's
// breaks with split_breaks, and always when refining) is cut into contiguous
// blocks, one per group of ranks (with more groups than points, some
// blocks are empty). Each group walks its block: ρ(θ) by Newton from the previous point in steps
// of at most 0.1 of the coordinate (the block's first point from the initial pose), so that every
// point closes the loop on the initial pose's branch whatever the grid and the partition, the modes with SLEPc (MechanismSolver), their sensitivities and the projection
// (builder/mechanism_point.hpp). Then the modes are tracked along the whole grid: the sign of
// each mode follows its neighbour (Ψ_kᵀ M Ψ_{k−1} > 0), within a block directly and across blocks
// by a product scan of the blocks' relative signs; a periodic grid must close with every sign
// positive across the seam, and a MAC below 0.5 between neighbours (modes that cross or veer) is
// reported.
//
// With refine_tol > 0 the grid is then refined adaptively: in rounds,
// the midpoint of every candidate interval is computed (the midpoints cut into blocks over the
// groups), its modes aligned with its left neighbour's, and compared with what the runtime's
// interpolation of the grid without it gives there. The measure is each output's quasi-static
// response to the rigid motion's inertial loads at the coordinate's largest rate and acceleration,
// and to each external load at unit amplitude (none depends on the modes' basis), relative to its
// largest value on the grid; the
// halves of an interval whose worst error exceeds the tolerance are the next round's candidates
// (largest first within max_points; none narrower than min_spacing).
// Several coordinates: each gridded axis is refined so, in turn (its midpoints times every other
// axis's points: the grid stays the tensor product the runtime interpolates), an interval's error
// being the worst on the lines along its axis; the modes along a line are aligned from neighbour to
// neighbour through a fingerprint of Ψ (its rows at up to 64 DOFs). The rounds' points are kept for
// the final pass, which computes only what they lack and tracks the modes along the final grid.
// With [reduction] eigen_frequency_max (the paper's threshold rule) a first pass over the grid
// counts the eigenmodes below it at each point and the build keeps the largest count.
// Every computed point is appended to the checkpoint (builder/checkpoint.hpp; the caller prepares
// its folder), and --resume takes the points found there instead of computing them again.
// Finally all ranks write the database collectively, it is renamed into place and the checkpoint
// removed.
#pragma once

#include <mpi.h>

#include <csignal>

#include <string>
#include <vector>

#include "common/mechanism/mechanism.hpp"

namespace gmp {

struct MechanismBuild {
  std::string input, output;
  std::vector<std::string> sets;
  int grid_points = 0;  ///< 0: the input's
  int ranks_per_point = 1;
  bool write_psi = true;
  double refine_tol = 0.0;    ///< 0: the uniform grid only
  int max_points = 1000;      ///< at most this many points when refining
  double min_spacing = 0.0;   ///< no refined interval narrower (0: 1e-4 of the range)
  bool refine_cubic = false;  ///< refinement measures cubic interpolation (else linear)
  /// Whether the first grid is split at the coordinate's breaks (RigidCoordinate::breaks): a
  /// sliding joint's element nodes, where G1 and H jump. `automatic` (the default) splits when
  /// the coordinate has breaks: on a plain grid the interval holding a node smears its jump, and
  /// refining such a grid can make the reduced model worse; `split` asks for it (refused on a
  /// coordinate without breaks); `keep` leaves the grid plain.
  enum class Breaks { automatic, split, keep };
  Breaks breaks = Breaks::automatic;
  bool resume = false;  ///< take the points of the checkpoint (prepared by the caller)
  int abort_after = 0;  ///< tests only: rank 0 dies after this many new points
  const volatile std::sig_atomic_t* stop =
      nullptr;  ///< set by a signal: stop before the next point
};

/// The input, checked for what gmp-build reduces (before anything is written: the caller then
/// prepares the checkpoint). @throws InputError naming the file and what is not supported.
MechanismSpec check_mechanism_build(const MechanismBuild& b);

/// Builds the database; every rank calls it. @throws InputError (bad input) or Error (a failed
/// computation or write, with every failing rank's message already printed); no file is left
/// behind on failure.
void build_mechanism(MPI_Comm world, const MechanismBuild& b);

}  // namespace gmp
