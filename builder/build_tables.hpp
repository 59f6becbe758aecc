// The computations on a point's records that gmp-build's steps share (build_steps.hpp): tracking
// signs and MACs, the flattened tables refinement interpolates and what it measures on them, the
// mode set in words, and the invariant axes' check.
#pragma once

#include <mpi.h>

#include <string>
#include <vector>

#include "builder/mechanism_point.hpp"
#include "common/mechanism/mechanism.hpp"

namespace gmp::build {

/// Per column j: Ψa_jᵀ M Ψb_j (the sign that makes b follow a) and the mass-weighted MAC.
void compare(const Model::Sparse& M, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
             Eigen::VectorXd* sign, Eigen::VectorXd* mac);

/// A record's tables in one row, as refinement interpolates them: M K, per coordinate i its G1_i
/// H_ii Kg1_i Kg2_ii (nδ² each, row-major), per coordinate g1_i g2_ii (nδ each), then m1's first
/// column Ψ,0ᵀMρ,0 (nδ), m0_00, dm0_0,00, per output its y0 and its row of Y (1 + nδ), per external
/// load its Ψᵀf (nδ). With one coordinate: M K G1 H Kg1 Kg2 g1 g2 m1 m0 dm0, outputs, loads.
size_t flat_size(int nd, int n_out, int n_load, int s);

std::vector<double> flatten(const MechanismRecord& r);

/// What refinement measures at a point, from its flattened row: every output's quasi-static
/// response y0 + Y δ to the rigid motion's inertial loads, per coordinate i at its largest rate Ω_i
/// and acceleration α_i over the run, δ = Ke⁻¹ f for (Ke, f) = (K + Ω_i² (Kg2_ii − H_ii), −Ω_i² g2_ii)
/// and (K + α_i (G1_i + Kg1_i), −α_i g1_i), and Y δ for each external load at unit amplitude with
/// each Ke (the slider beam's tip load, where the rigid motion loads nothing). These do not depend
/// on the modes' basis, which may turn fast inside the span (the inertial modes near the extended
/// dead centre) with no effect on the response: measured on the tables themselves, or with the
/// eigenvalues of (K + Ω² (Kg2 − H), M) among the measures, refinement spent its points there and
/// did worse than a uniform grid.
std::vector<double> invariants(const double* f, int nd, int n_out, int n_load, int s,
                               const std::vector<double>& rate, const std::vector<double>& accel);

/// A point's modes in few numbers, to track their signs between neighbours without Ψ: the rows of Ψ
/// and of MΨ at up to 64 DOFs spread over the model (all of them for a small model), [2r × nδ]
/// row-major. Σ_rows (MΨ_a)(Ψ_b) + (Ψ_a)(MΨ_b) is then Ψ_aᵀMΨ_b sampled, whose sign between
/// neighbours, where Ψ_b ≈ ±Ψ_a, is that of the full product.
std::vector<double> fingerprint(const MechanismRecord& r, const Model::Sparse& M);

/// The sign per mode that makes b's fingerprint (at `at` in its row) follow a's.
Eigen::VectorXd fingerprint_sign(const double* a, const double* b, int rows, int nd);

/// A flattened row (flatten, then a fingerprint of `rows`) with its modes' signs changed by `sign`.
void flip_flat(std::vector<double>& f, const Eigen::VectorXd& sign, int nd, int n_out, int n_load,
               int s, int rows);

/// Every rank's `mine`, concatenated in rank order, on every rank.
std::vector<double> all_gather(MPI_Comm comm, const std::vector<double>& mine);

/// The mode set in words, for the log and the database's mode_set attribute.
std::string describe(const ModeSetOptions& mo, const ReductionSpec& red,
                     const std::string& coordinate);

/// The inertial loads in inertial_loads order, in words: one coordinate "theta''" and "theta'^2";
/// several "NAME''" per coordinate, then "NAME'^2" and "NAME1' NAME2'" per pair.
std::vector<std::string> inertial_names(const std::vector<RigidCoordinate>& c);

/// What each mode is, in the order of the mode set (database_schema.hpp, /modes attribute kinds).
std::vector<std::string> mode_kinds(const ModeSetOptions& mo, const ReductionSpec& red,
                                    const std::vector<RigidCoordinate>& coords);

/// The tables that an invariant coordinate leaves unchanged, in one row: M K, then per coordinate
/// G1_i, per pair H_ij, g1, g2, m0, per coordinate m1_i and m2_i (row-major).
std::vector<double> invariant_tables(const MechanismRecord& r);

/// The check of the invariant coordinates (AxisSpec::invariant) once the modes are tracked: at the
/// 3 samples of an invariant axis, every other coordinate alike, each table of invariant_tables
/// agrees to 1e-3 of its largest entry over the grid (round-off: up to about 1e-5 on the two-link
/// arm, whose inertial static modes are ill-conditioned; tests/builder/test_several_coordinates.cpp).
/// Collective; the leaders (`leader`) hold the records at database rows `rows`.
/// @throws InputError naming the coordinate and the worst point if they do not agree.
void check_invariant_axes(MPI_Comm world, bool leader, const ReductionSpec& red, int nd,
                          const std::vector<int>& extent, const std::vector<int>& rows,
                          const std::vector<MechanismRecord>& recs, const std::string& input,
                          bool report);

}  // namespace gmp::build
