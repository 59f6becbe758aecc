// From the constrained eigenpairs and static responses at one θ to the GMP mode set Ψ(θ) and its
// analytic sensitivity Ψ,θ. Pure Eigen (no PETSc, no MPI), so every rank of a group, and every
// partition of the grid, makes the same decisions from the same data.
//
// Selection. A mode belongs to the loaded part when more than half of its kinetic energy lies
// beyond the slider (s > θ). `eigenmodes = k` keeps the first k loaded modes by frequency.
//
// Clusters and veering. Two consecutive eigenfrequencies closer than `cluster_gap` (relative)
// form a cluster. Where the loaded and unloaded parts are weakly coupled their modes veer: a
// plain eigenvector of such a pair is a mixture of both sides. Inside a cluster the pair is
// rotated by the angle β* that separates the sides best (it diagonalizes the loaded-part mass
// C = Φᵀ M_L Φ; a pair whose C eigenvalues differ by less than min_separation lives on one side
// and is left as it is), blended smoothly from no rotation (|β*| ≤ blend_lo) to full rotation
// (|β*| ≥ blend_hi), so Ψ stays continuous in θ and nearly pure pairs stay plain eigenmodes.
// An exactly degenerate pair (θ = L/2 on a node) is always rotated fully, which makes the result
// independent of the arbitrary mixture the eigensolver returns. Clusters of three or more
// modes are refused.
//
// Signs. Each selected eigenmode has a positive tip displacement; static modes are normalized to
// a unit displacement at their DOF. Both rules are local, so order and sign are consistent from
// one grid point to the next without looking at the neighbours.
//
// Sensitivities. For a plain eigenmode (λ, φ, μ) of (K − λM)φ + Bᵀμ = 0, Bφ = 0, φᵀMφ = 1:
//   [K − λM  Bᵀ  −Mφ] [φ' ]   [−B'ᵀμ]
//   [B       0    0 ] [μ' ] = [−B'φ ]
//   [−φᵀM    0    0 ] [λ' ]   [  0  ]
// For a static response x of [K Bᵀ; B 0][x; μ] = [f; 0]: [K Bᵀ; B 0][x'; μ'] = [−B'ᵀμ; −B'x].
// A rotated pair adds β'(θ) from C'. B' is B,θ, one-sided (from the right) on a node.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "builder/raw_modes.hpp"
#include "common/beam_model.hpp"

namespace gmp {

struct ModeSelection {
  int eigenmodes = 1;              ///< loaded-part eigenmodes to keep
  std::vector<int> static_dofs;    ///< DOFs of the static constraint modes
  double cluster_gap = 0.15;       ///< relative frequency gap that makes a pair a cluster
  double blend_lo = 0.05, blend_hi = 0.12;  ///< rotation angles [rad] of the blend
  double min_separation = 0.5;     ///< C's eigenvalues of a veering pair differ by at least this
};

struct ModeSet {
  Eigen::MatrixXd psi, psi_theta;   ///< n × nδ: eigenmodes first, then static modes
  Eigen::VectorXd loaded_fraction;  ///< nδ
  Eigen::VectorXd rotation;         ///< nδ: blend weight of the cluster rotation (0: plain)
  Eigen::VectorXd loaded_hz;        ///< frequencies of all loaded modes found (Rayleigh quotients)
  bool need_more_modes = false;     ///< the eigenpairs given do not settle the selection
};

/// Builds Ψ(θ), Ψ,θ(θ) from the raw modes. @throws gmp::Error naming θ on a cluster of three or
/// more modes or a singular sensitivity system.
ModeSet build_mode_set(const HermiteBeam& beam, double theta, const RawModes& raw,
                       const ModeSelection& sel);

/// A human-readable name of the mode set, e.g. "1 loaded eigenmode + static tip".
std::string describe_mode_set(int eigenmodes, const std::vector<std::string>& static_names);

}  // namespace gmp
