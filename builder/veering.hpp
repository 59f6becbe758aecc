// Veering pairs of a mechanism's eigenmodes at one θ: rotated so that the mode set follows what
// the loads excite, with the rotation's exact θ-derivative. Pure Eigen, like mechanism_point.hpp.
//
// Where two parts of a mechanism are weakly coupled their eigenfrequencies veer: over a short
// span of θ the plain eigenvectors of the pair turn by 90° and swap character (the slider beam:
// the loaded part's second mode and the first mode behind the guide, coupled through the element
// that holds the guide, near θ = 0.1515 m). A mode set chosen among plain eigenvectors by
// participation then jumps from one to the other. Inside such a pair we turn the vectors instead
// by the angle β* that separates what the loads see from what they do not:
//   W = Σ_p a_p a_pᵀ / s_p,  s_p = (a_pᵀφ_i)² + (a_pᵀφ_j)²,  P = [φ_i φ_j]ᵀ W [φ_i φ_j] (2 × 2),
// over the load paths a_p (the external loads at unit amplitude and the inertial loads −M ρ,θ,
// −M ρ,θθ, each normalized on the pair so that P does not depend on the loads' units); β*
// diagonalizes P, the first rotated vector taking the larger eigenvalue. (With one path, as on the
// slider beam, the second rotated vector is the pair's combination that the load does not see.)
// As the slider beam's own builder did before mechanisms (v1): a pair is two neighbours closer than
// cluster_gap (relative frequency) whose P eigenvalues, over their sum, differ by at least
// min_separation; the rotation β = w β* blends from none (|β*| ≤ blend_lo) to full (|β*| ≥
// blend_hi) by a smoothstep w_β, so Ψ stays continuous in θ and nearly pure pairs stay plain
// eigenmodes. A second smoothstep w_m (w = w_β w_m) turns only pairs of which one combination no
// load sees: P's smaller eigenvalue over its trace, m, below minor_lo (full) to minor_hi (none);
// two neighbours that the loads see both are distinct modes, and turned they stop being
// eigenmodes. A third, w_κ, turns only pairs whose turned vectors stay near eigenvectors: the
// coupling κ = ½ |sin 2β*| (λ_j − λ_i) / λ̄ left between them below coupling_lo (full) to
// coupling_hi (none); with one load path (m = 0 always) it is what tells a veering pair from two
// distinct modes that the load sees both. An exactly degenerate pair is always turned fully; a
// mode that would pair with both of its neighbours is left plain and marked tangled (an error if
// kept).
//
// Derivatives. Each plain vector's derivative is split into its part outside the pair, y (the
// bordered solve with both vectors held M-orthogonal: well conditioned however close the pair),
// and the rate a at which φ_i turns towards φ_j,
//   a = −(φ_jᵀ dK φ_i + μ_iᵀ dB φ_j + μ_jᵀ dB φ_i) / (λ_j − λ_i)       (M constant).
// The fully rotated basis ψ_a, ψ_b turns at ω, from d/dθ (ψ_aᵀ W ψ_b) = 0:
//   ω = (y_aᵀ W ψ_b + ψ_aᵀ W y_b + ψ_aᵀ W' ψ_b) / (P_aa − P_bb),
// W' from the paths' derivatives (∂f/∂q ρ,θ, −M ρ,θθ, −M ρ,θθθ) and s_p' (in which ω cancels).
// The blended pair turns at a + β', β = w β*: β' = w' β* + w (ω − a), w' from the three blends'
// slopes (m' from the diagonal of P in the fully turned basis, in which ω drops out; κ' from
// β*' = ω − a and the eigenvalues' λ' = φᵀ dK φ + 2 μᵀ dB φ), and
//   ψ_A' = y_A + rate ψ_B,   ψ_B' = y_B − rate ψ_A.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "builder/mechanism_point.hpp"
#include "builder/raw_modes.hpp"

namespace gmp {

struct VeeringOptions {
  double cluster_gap = 0.15;    ///< relative frequency gap that makes neighbours a pair
  double min_separation = 0.5;  ///< P's eigenvalues, over their sum, differ by at least this
  /// |β*| [rad] of no and of full rotation: a pair mixed by less than 0.15 rad has plain
  /// eigenvectors that turn slowly enough to interpolate (the slider beam at 300 elements: high
  /// neighbours 13 % apart mixed by 0.08 rad, which turned would tangle with the next pair).
  double blend_lo = 0.15, blend_hi = 0.30;
  /// P's smaller eigenvalue over its trace, m, of full and of no rotation: a veering pair has a
  /// side that no load sees (m ≈ 0; with one path m = 0); the slider-crank's neighbours at 13 %,
  /// both seen by both inertial loads, have m ≥ 0.025 and stay plain eigenmodes.
  double minor_lo = 0.005, minor_hi = 0.015;
  /// The coupling κ = ½ |sin 2β*| (λ_j − λ_i) / λ̄ that turning leaves between the two vectors, of
  /// full and of no rotation. A weakly coupled (veering) pair keeps κ small across its veering
  /// (the slider beam's: 0.019 at its centre, 0.025 on its flank); two distinct modes that the
  /// loads see both would be turned into vectors far from eigenvectors (the crank's 4th and 5th:
  /// κ ≈ 0.065).
  double coupling_lo = 0.02, coupling_hi = 0.04;
};

struct VeeringPair {
  int i = -1, j = -1;      ///< the raw eigenpairs (j = i + 1)
  Eigen::MatrixXd phi;     ///< n × 2: the plain vectors, M-normalized
  Eigen::Vector2d lambda;  ///< their eigenvalues ω²
  double beta_star = 0.0;  ///< the separating angle [rad]
  double weight = 0.0;     ///< w = w_β w_m w_κ in (0, 1]: β = w β*
  double w_beta = 0.0, w_minor = 0.0, w_coupling = 0.0;  ///< the blend's factors in |β*|, m and κ
  double beta_slope = 0.0, minor_slope = 0.0,
         coupling_slope = 0.0;  ///< dw_β/d|β*|, dw_m/dm, dw_κ/dκ
  bool degenerate = false;
};

struct Veering {
  std::vector<VeeringPair> pairs;
  std::vector<int> pair_of;   ///< per raw eigenpair: the index of its pair, or −1
  std::vector<bool> tangled;  ///< per raw eigenpair: it would pair with both neighbours
};

/// Finds the veering pairs among raw's eigenpairs and turns them in place (raw.phi: the rotated
/// vectors, M-normalized; raw.lambda keeps the plain eigenvalues, which the database stores as the
/// eigenfrequencies). Without load paths (none seen) nothing is turned.
Veering rotate_veering_pairs(const PointModel& p, RawModes& raw, const VeeringOptions& o = {});

/// The θ-derivatives of a pair's two rotated vectors (n × 2, in the order of raw after
/// rotate_veering_pairs). @throws gmp::Error naming θ if a system is singular.
Eigen::MatrixXd veering_pair_derivatives(const PointModel& p, const VeeringPair& pair);

}  // namespace gmp
