// The GMP database: dataset and attribute names, shapes and version, defined once for the builder
// (which writes it with parallel HDF5) and the runtime (which reads it with serial HDF5).
//
// Version 1. Nθ grid points, n full DOFs, nδ modes, n_out output DOFs (here the tip w),
// n_freq computed eigenfrequencies per point. Arrays are row-major with the grid index first.
//
//   /                      attributes: format = "gmp-database", version = 1, input (the input
//                          file's text), mode_set (human-readable), n_dof, n_modes, ranks,
//                          ranks_per_point, build_seconds
//   /theta                 [Nθ]              slider position θ [m], strictly increasing
//   /reduced/M             [Nθ × nδ × nδ]    Mr = Ψᵀ M Ψ
//   /reduced/K             [Nθ × nδ × nδ]    Kr = Ψᵀ K Ψ
//   /reduced/G1            [Nθ × nδ × nδ]    G1 = Ψᵀ M Ψ,θ
//   /reduced/H             [Nθ × nδ × nδ]    H  = Ψ,θᵀ M Ψ,θ
//   /reduced/load          [Nθ × nδ]         Ψᵀ f for a unit tip force
//   /reduced/output        [Nθ × n_out × nδ] rows of Ψ at the output DOFs (tip w)
//   /modes/psi             [Nθ × n × nδ]     Ψ(θ)
//   /modes/psi_theta       [Nθ × n × nδ]     Ψ,θ(θ) (analytic sensitivity)
//   /modes/frequency_hz    [Nθ × n_freq]     lowest constrained eigenfrequencies (all parts)
//   /modes/loaded_fraction [Nθ × nδ]         share of each mode's kinetic energy in the loaded part
//   /modes/rotation        [Nθ × nδ]         cluster rotation weight (0: a plain eigenmode or a
//                                            static mode; 1: fully rotated in its cluster)
//   /modes/mac             [Nθ × nδ]         mass-weighted MAC with the previous grid point (1 at
//                                            the first)
//
// The reduced equations with θ imposed are
//   Mr δ̈ + 2 θ̇ G1 δ̇ + (θ̈ G1 + θ̇² (dG1/dθ − H) + Kr) δ = F(t) load,   w_out = output δ.
// Units are SI; modal coordinates carry the modes' normalization: eigenmodes are mass-normalized
// (ψᵀ M ψ = 1 kg), static modes have a unit displacement at their DOF.
#pragma once

namespace gmp::db {

inline constexpr const char* kFormat = "gmp-database";
inline constexpr int kVersion = 1;
/// Most modes (nδ) a database may hold: the runtime's fixed-capacity step is sized for it
/// (GMP_MAX_MODES in gmp_runtime.h, checked equal at compile time), and the input is refused
/// beyond it.
inline constexpr int kMaxModes = 16;

// Root attributes.
inline constexpr const char* kAttrFormat = "format";
inline constexpr const char* kAttrVersion = "version";
inline constexpr const char* kAttrInput = "input";
inline constexpr const char* kAttrModeSet = "mode_set";
inline constexpr const char* kAttrNDof = "n_dof";
inline constexpr const char* kAttrNModes = "n_modes";
inline constexpr const char* kAttrRanks = "ranks";
inline constexpr const char* kAttrRanksPerPoint = "ranks_per_point";
inline constexpr const char* kAttrBuildSeconds = "build_seconds";
/// Attribute on every dataset: its units.
inline constexpr const char* kAttrUnits = "units";

// Groups and datasets.
inline constexpr const char* kGroupReduced = "/reduced";
inline constexpr const char* kGroupModes = "/modes";
inline constexpr const char* kTheta = "/theta";
inline constexpr const char* kMass = "/reduced/M";
inline constexpr const char* kStiffness = "/reduced/K";
inline constexpr const char* kG1 = "/reduced/G1";
inline constexpr const char* kH = "/reduced/H";
inline constexpr const char* kLoad = "/reduced/load";
inline constexpr const char* kOutput = "/reduced/output";
inline constexpr const char* kPsi = "/modes/psi";
inline constexpr const char* kPsiTheta = "/modes/psi_theta";
inline constexpr const char* kFrequency = "/modes/frequency_hz";
inline constexpr const char* kLoadedFraction = "/modes/loaded_fraction";
inline constexpr const char* kRotation = "/modes/rotation";
inline constexpr const char* kMac = "/modes/mac";

}  // namespace gmp::db
