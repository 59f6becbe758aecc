// gmp-build for a mechanism input (issue 11): database v2 over its one rigid coordinate.
//
// The grid (the input's [reduction]: a range, or one period that wraps) is cut into contiguous
// blocks, one per group of ranks, as for the slider beam (with more groups than points, some
// blocks are empty). Each group walks its block: ρ(θ) by Newton from the previous point in steps
// of at most 0.1 of the coordinate (the block's first point from the initial pose), so that every
// point closes the loop on the initial pose's branch whatever the grid and the partition, the modes with SLEPc (MechanismSolver), their sensitivities and the projection
// (builder/mechanism_point.hpp). Then the modes are tracked along the whole grid: the sign of
// each mode follows its neighbour (Ψ_kᵀ M Ψ_{k−1} > 0), within a block directly and across blocks
// by a product scan of the blocks' relative signs; a periodic grid must close with every sign
// positive across the seam, and a MAC below 0.5 between neighbours (modes that cross or veer) is
// reported.
//
// With refine_tol > 0 the grid is then refined adaptively, as for the slider beam: in rounds,
// the midpoint of every candidate interval is computed (the midpoints cut into blocks over the
// groups), its modes aligned with its left neighbour's, and compared with what the runtime's
// interpolation of the grid without it gives there. The measure is each output's quasi-static
// response to the rigid motion's inertial loads at the coordinate's largest rate and acceleration
// (which does not depend on the modes' basis), relative to its largest value on the grid; the
// halves of an interval whose worst error exceeds the tolerance are the next round's candidates
// (largest first within max_points; none narrower than min_spacing).
// Finally all ranks write the database collectively and it is renamed into place.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

namespace gmp {

struct MechanismBuild {
  std::string input, output;
  std::vector<std::string> sets;
  int grid_points = 0;  ///< 0: the input's
  int ranks_per_point = 1;
  bool write_psi = true;
  double refine_tol = 0.0;         ///< 0: the uniform grid only
  int max_points = 1000;           ///< at most this many points when refining
  double min_spacing = 0.0;        ///< no refined interval narrower (0: 1e-4 of the range)
  bool refine_cubic = false;       ///< refinement measures cubic interpolation (else linear)
};

/// Builds the database; every rank calls it. @throws InputError (bad input) or Error (a failed
/// computation or write, with every failing rank's message already printed); no file is left
/// behind on failure.
void build_mechanism(MPI_Comm world, const MechanismBuild& b);

}  // namespace gmp
