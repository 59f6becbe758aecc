// The GMP database: dataset and attribute names, shapes and version, defined once for the builder
// (which writes it with parallel HDF5) and the runtime (which reads it with serial HDF5).
//
// Version 2: a mechanism with rigid coordinates θ (builder/mechanism_point.hpp). Nθ grid points,
// n full DOFs, nδ modes, n_out outputs, n_l external loads, n_freq computed eigenfrequencies per
// point. Arrays are row-major with the grid index first; every dataset has a units attribute.
//
// Several coordinates (s = 2 or 3, root attribute n_coordinates; absent: 1). The points are the
// row-major tensor product of the axes /axes/NAME (the last axis fastest), /theta [Nθ × s] their
// coordinates. An axis with attribute invariant = 1 is a coordinate that turns the whole
// mechanism rigidly: 3 samples, at its initial value and ±π/6 from it; every reduced matrix is the
// same at the 3 (gmp-build checks it) and the loads', the outputs' and the modes' tables are first
// harmonics in it, a + b cos θ + c sin θ, exact through the 3 samples. Each per-coordinate dataset
// below carries the coordinate dimensions, marked (s), (s × s), (P) with P = s(s+1)/2 pairs
// (i, j), i ≤ j, in the order (0,0) (0,1) … (1,1) …, right after the grid index; with one
// coordinate they are left out, so a one-coordinate database is as it was before 2026-12-23:
//   /reduced/G1 [Nθ (× s) × nδ × nδ] (ΨᵀMΨ,i), H [Nθ (× s × s) × nδ × nδ] (Ψ,iᵀMΨ,j),
//   g1 [Nθ (× s) × nδ] (ΨᵀMρ,i), g2 [Nθ (× P) × nδ] (ΨᵀMρ,ij), m1 [Nθ (× s × s) × nδ] (Ψ,iᵀMρ,j),
//   m0 [Nθ (× s × s)] (ρ,iᵀMρ,j), dm0 [Nθ (× s × s × s)] (∂m0_ij/∂θ_k, index k first),
//   m2 [Nθ × s × P × nδ] (Ψ,aᵀMρ,bc; several coordinates only: the θ equations below),
//   Kg1 [Nθ (× s) × nδ × nδ] and Kg2 [Nθ (× P) × nδ × nδ] (several: Ψᵀ Kσ[u] Ψ of a unit θ̈_i and
//   θ̇_iθ̇_j, the stress part alone), /outputs/dy0 [Nθ (× s) × n_out], /loads/tau [Nθ (× s) × n_l],
//   /loads/tau_delta [Nθ (× s) × n_l × nδ], /modes/psi_theta [Nθ (× s) × n × nδ].
// The reduced equations for δ with every θ_i imposed:
//   M δ̈ + 2 Σ θ̇_i G1_i δ̇ + (K + Σ θ̈_i G1_i + Σ θ̇_i dG1_i/dt − Σ_ij θ̇_iθ̇_j H_ij
//     + Σ θ̈_i Kg1_i + Σ_ij θ̇_iθ̇_j Kg2_ij + Σ a_k K_k) δ = −Σ θ̈_i g1_i − Σ_ij θ̇_iθ̇_j g2_ij + Σ a_k f_k,
// (g2_ij, Kg2_ij for i ≠ j counted twice in the sums over all i, j: stored once per pair).
// The θ equation of a free coordinate k among several (runtime/tensor_simulator_free.cpp; README,
// "Several free coordinates"; without stress stiffening, which the runtime refuses there):
//   Σ_j A_kj θ̈_j + (g1_k + G1_k δ)·δ̈ + Σ_jm θ̇_jθ̇_m [Γ_kjm + C_kjm·δ + δᵀ(∂_mH_kj − ½ ∂_kH_jm) δ]
//     + 2 Σ_j θ̇_j (m1_jk + H_jk δ)·δ̇ + ½ δᵀ ∂_k(K + Σ a_l K_l) δ = Q_k + Σ a_l (tau_lk + tau_delta_kl·δ),
//   A_kj = m0_kj + (m1_kj + m1_jk)·δ + δᵀH_kj δ, Γ_kjm = dm0_m,kj − ½ dm0_k,jm,
//   C_kjm = m2_k;jm + ∂_m m1_jk − m2_j;km (= Ψ,kᵀMρ,jm + Ψ,jmᵀMρ,k), m1_ij = Ψ,iᵀMρ,j.
// Version-1 databases (the slider beam's own format, before 2026-12-18) are refused by the runtime
// with a message that says how to rebuild them.
//
//   /                      attributes: format = "gmp-database", version = 2, input (the input
//                          file's text; with --set changes, below "#@set KEY=VALUE" header
//                          lines: toml_reader.hpp, effective_text), mode_set (human-readable),
//                          n_dof, n_modes, ranks, ranks_per_point, build_seconds, n_outputs, step
//                          and rho_inf (the input's integrator: the runtime's defaults),
//                          stress_stiffening (1/0), inputs (the runtime's named inputs, one per
//                          line: input_names)
//   /theta                 [Nθ]              the grid of the rigid coordinate, strictly increasing
//                                            (periodic: one period, without its end)
//   /theta attributes      name, units, imposed (1/0), periodic (1/0), period, range_min, range_max,
//                          and a free coordinate's force elements (common/coordinate_law.hpp):
//                          motor (1/0), stall_torque [N m], no_load_speed [rad/s]; servo (1/0),
//                          kp [N m/rad], kd [N m s/rad]; spring (1/0), stiffness, damping, rest
//   /reduced/M, K, G1, H   [Nθ × nδ × nδ]    ΨᵀMΨ, ΨᵀKΨ, ΨᵀMΨ,θ, Ψ,θᵀMΨ,θ
//   /reduced/Kg1, Kg2      [Nθ × nδ × nδ]    Ψᵀ dK[u1] Ψ, Ψᵀ dK[u2] Ψ: the stiffness of the prestress
//                                            of a unit θ̈ and a unit θ̇² (its stress part Kσ alone on
//                                            the rows and columns of the inertial static modes; zero
//                                            when built without stress stiffening)
//   /reduced/prestress_force [Nθ × 3 × nδ]  p11, p12, p22: the prestress force per unit θ̈², θ̈θ̇² and
//                                            θ̇⁴ (only with stress stiffening; absent, zero: the
//                                            databases built before 2026-12-18, whose Kg are Kσ)
//   /reduced/K3            [Nθ × nδ × nδ × nδ] optional ([reduction] prestress = "modal", one
//                                            coordinate; then Kg1, Kg2 are zero and prestress_force
//                                            absent): ψ_iᵀ dK[ψ_k] ψ_j at [k][i][j], the strain
//                                            energy's third derivative along the modes
//   /reduced/K4            [Nθ × nδ × nδ × nδ × nδ] with K3: its fourth, at [k][l][i][j]. Both
//                                            symmetric in all indices. The δ equations' elastic force
//                                            is K δ + ½ K3[δ, δ] + ⅙ K4[δ, δ, δ], from the potential
//                                            ½ δᵀKδ + ⅙ K3[δ,δ,δ] + 1/24 K4[δ,δ,δ,δ], whose θ-slope
//                                            at fixed δ enters a free coordinate's θ equation
//   /reduced/g1, g2, m1    [Nθ × nδ]         ΨᵀMρ,θ, ΨᵀMρ,θθ, Ψ,θᵀMρ,θ
//   /reduced/m0, dm0       [Nθ]              ρ,θᵀMρ,θ and its θ-derivative 2ρ,θᵀMρ,θθ
//   /outputs/y0            [Nθ × n_out]      the outputs at ρ(θ)
//   /outputs/Y             [Nθ × n_out × nδ] their linearization in δ
//   /outputs/dy0           [Nθ × n_out]      dy0/dθ = ∂y/∂q ρ,θ, the exact θ-slope of y0 (the runtime
//                                            interpolates y0 by cubic Hermite polynomials with it;
//                                            optional: without it, as the other tables)
//   /outputs/Y2            [Nθ × n_out × nδ × nδ] optional ([reduction] second_order_outputs): each
//                                            output's Hessian in δ, y ≈ y0 + Y δ + ½ δᵀ Y2 δ, from the
//                                            static modal derivatives (builder/mechanism_point.hpp)
//   /outputs attributes    names, units, coordinates (the coordinate an output reads, or an empty
//                          line), depends (one line per output; depends is
//                          "configuration" (y0 + Y δ), "coordinate" (θ), "coordinate_rate"
//                          (θ̇), "drive_torque" (the θ equation's residual), "time" or "energy"
//                          (the reduced model's: ½η̇ᵀM_ηη η̇ + ½δᵀKδ + the stiffening's
//                          θ̇ d/dt(½δᵀKg1δ) − ½θ̇²δᵀKg2δ + θ̇³ d/dt(p12ᵀδ) − 3θ̇⁴ p22ᵀδ + a
//                          coordinate spring's ½k(θ − rest)²))
//   /loads (only with loads) the external loads Q = Σ_k a_k(t) f_k(q) (Model::load_info): gravity
//                          first (constant: a = 1), then each [[loads]] (a: the runtime's input of
//                          that name); attributes names and constant (one per line)
//   /loads/f               [Nθ × n_l × nδ]   Ψᵀ f_k(ρ): the δ equations' right-hand side per unit a_k
//   /loads/tau             [Nθ × n_l]        ρ,θᵀ f_k(ρ): the generalized force on θ ...
//   /loads/tau_delta       [Nθ × n_l × nδ]   Ψ,θᵀ f_k(ρ): ... and its part linear in δ (f's change
//                                            with q, zero for forces at beam points and point
//                                            masses, is left out)
//   /loads/K               [Nθ × n_l × nδ × nδ] optional ([reduction] load_stiffening): Ψᵀ Kσ[u_k] Ψ,
//                                            the geometric stiffness of the stress of load k at unit
//                                            amplitude (u_k its static response, θ held): the δ
//                                            equations' stiffness gains Σ a_k K_k
//   /modes attributes      kinds: what each mode is, one line per mode, in order: "eigenmode K"
//                          (the K-th lowest), "inertial theta''" and "inertial theta'^2" (the static
//                          deflections under a unit θ̈ and θ̇²), "static NAME" (under load NAME at unit
//                          amplitude: the paper's static modes); each static mode is M-orthogonalized
//                          against the modes before it and mass-normalized
//   /modes/psi             [Nθ × n × nδ]     Ψ(θ) (absent with gmp-build --no-psi)
//   /modes/psi_theta       [Nθ × n × nδ]     Ψ,θ(θ), the analytic sensitivity (absent with --no-psi)
//   /modes/psi_l1          [Nθ × nδ]         Σ_k |Ψ_kj|, each mode's column sum of |Ψ| (written with
//                                            and without --no-psi): the runtime's Newton tolerance
//                                            per mode, ε Σ_k |Ψ_kj| (paper Eq. 27), without reading Ψ
//   /modes/frequency_hz    [Nθ × n_freq]     the lowest constrained eigenfrequencies (plain, also
//                                            where a veering pair is turned)
//   /modes/rotation        [Nθ × nδ]         a turned veering pair's rotation weight w in (0, 1]
//                                            (builder/veering.hpp), 0 for a plain eigenmode and every
//                                            static mode
//   /modes/mac             [Nθ × nδ]         mass-weighted MAC with the previous grid point (1 at the
//                                            first; a periodic grid's first with its last)
// The reduced equations for δ with θ imposed (q = ρ(θ) + Ψ(θ) δ, M constant):
//   M δ̈ + 2θ̇ G1 δ̇ + (K + θ̈ (G1 + Kg1) + θ̇² (dG1/dθ − H + Kg2)) δ + θ̈² p11 + θ̈θ̇² p12 + θ̇⁴ p22
//     = −θ̈ g1 − θ̇² g2 + Σ a_k f_k
// (a free θ keeps θ̇⁴ p22 alone: θ̈² p11 has no Lagrangian of θ, θ̇, and θ̈θ̇² p12 makes the mass
// matrix of η indefinite at speed; README, "Stress stiffening"),
// and the θ equation (its residual is the drive torque when θ is imposed):
//   (m0 + 2 m1ᵀδ + δᵀHδ) θ̈ + (g1 + G1 δ)ᵀ δ̈ + θ̇² (dm0/2 + dm1ᵀδ + δᵀ dH δ / 2)
//     + 2θ̇ (m1 + H δ)ᵀ δ̇ + δᵀ dK δ / 2
//     + δᵀKg1δ̈ + δ̇ᵀKg1δ̇ + 2θ̇ δᵀdKg1 δ̇ + θ̈ δᵀdKg1 δ + θ̇² δᵀ d²Kg1 δ / 2
//     − θ̈ δᵀKg2δ − 2θ̇ δᵀKg2δ̇ − θ̇² δᵀ dKg2 δ / 2
//     + 4θ̇²θ̈ dp12ᵀδ + 2θ̇θ̈ p12ᵀδ̇ + θ̇⁴ d²p12ᵀδ + 2θ̇³ dp12ᵀδ̇ + θ̇² p12ᵀδ̈
//     − 12θ̇²θ̈ p22ᵀδ − 3θ̇⁴ dp22ᵀδ − 4θ̇³ p22ᵀδ̇ = τ + Σ a_k (tau_k + tau_deltaᵀ_k δ),
// the d-quantities being θ-slopes of the stored ones (the identity of the slider beam's Ψᵀ M Ψ,θθ
// = dG1/dθ − H, and ½ δᵀ dK δ = ∂/∂θ of the reduced strain energy, which keeps energy); the
// Kg terms come from the stiffening's Lagrangian θ̇ d/dt(½δᵀKg1δ) − ½θ̇² δᵀKg2δ, the p terms from
// (θ̇³/3) d/dt(p12ᵀδ) − θ̇⁴ p22ᵀδ (README).
#pragma once

#include <string>
#include <vector>

namespace gmp::db {

inline constexpr const char* kFormat = "gmp-database";
inline constexpr int kVersion = 2;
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

inline constexpr const char* kAttrNOutputs = "n_outputs";
inline constexpr const char* kAttrStep = "step";
inline constexpr const char* kAttrRhoInf = "rho_inf";
inline constexpr const char* kAttrStressStiffening = "stress_stiffening";
// Attributes of /theta.
inline constexpr const char* kAttrName = "name";
inline constexpr const char* kAttrImposed = "imposed";
inline constexpr const char* kAttrPeriodic = "periodic";
inline constexpr const char* kAttrPeriod = "period";
inline constexpr const char* kAttrRangeMin = "range_min";
inline constexpr const char* kAttrRangeMax = "range_max";
// A free coordinate's force elements (attributes of /theta).
inline constexpr const char* kAttrMotor = "motor";
inline constexpr const char* kAttrStallTorque = "stall_torque";
inline constexpr const char* kAttrNoLoadSpeed = "no_load_speed";
inline constexpr const char* kAttrServo = "servo";
inline constexpr const char* kAttrKp = "kp";
inline constexpr const char* kAttrKd = "kd";
inline constexpr const char* kAttrSpring = "spring";
inline constexpr const char* kAttrStiffness = "stiffness";
inline constexpr const char* kAttrDamping = "damping";
inline constexpr const char* kAttrRest = "rest";
/// Root attribute: the number s of rigid coordinates (absent: 1, the databases before 2026-12-23).
inline constexpr const char* kAttrNCoordinates = "n_coordinates";
/// Several coordinates: the group of their axes, /axes/NAME, and each axis's attribute invariant.
inline constexpr const char* kGroupAxes = "/axes";
inline constexpr const char* kAttrInvariant = "invariant";
/// Root attribute: the runtime's named inputs, one per line (input_names below).
inline constexpr const char* kAttrInputs = "inputs";

/// The named inputs of a database, in the runtime's order: an imposed coordinate NAME
/// takes NAME, NAME_dot, NAME_ddot; a free one NAME_force (the host's generalized force), and
/// NAME_ref, NAME_ref_dot when it has a servo. One definition for the writer and the runtime.
/// Then the amplitudes of the time-varying loads (/loads), by their names.
inline std::vector<std::string> input_names(const std::string& coordinate, bool imposed, bool servo,
                                            const std::vector<std::string>& load_inputs = {}) {
  std::vector<std::string> names;
  if (imposed)
    names = {coordinate, coordinate + "_dot", coordinate + "_ddot"};
  else if (servo)
    names = {coordinate + "_force", coordinate + "_ref", coordinate + "_ref_dot"};
  else
    names = {coordinate + "_force"};
  names.insert(names.end(), load_inputs.begin(), load_inputs.end());
  return names;
}

// Attributes of /outputs: one line per output.
inline constexpr const char* kAttrNames = "names";
inline constexpr const char* kAttrDepends = "depends";
/// /outputs: per output the coordinate it reads (coordinate, coordinate_rate, drive_torque), else
/// an empty line (absent before 2026-12-23; several coordinates need it).
inline constexpr const char* kAttrOutputCoordinates = "coordinates";

// Groups and datasets.
inline constexpr const char* kGroupReduced = "/reduced";
inline constexpr const char* kGroupModes = "/modes";
inline constexpr const char* kTheta = "/theta";
inline constexpr const char* kMass = "/reduced/M";
inline constexpr const char* kStiffness = "/reduced/K";
inline constexpr const char* kG1 = "/reduced/G1";
inline constexpr const char* kH = "/reduced/H";
inline constexpr const char* kPsi = "/modes/psi";
inline constexpr const char* kPsiTheta = "/modes/psi_theta";
inline constexpr const char* kPsiL1 = "/modes/psi_l1";
inline constexpr const char* kFrequency = "/modes/frequency_hz";
inline constexpr const char* kRotation = "/modes/rotation";
inline constexpr const char* kMac = "/modes/mac";
inline constexpr const char* kGroupOutputs = "/outputs";
inline constexpr const char* kG1Rigid = "/reduced/g1";
inline constexpr const char* kG2Rigid = "/reduced/g2";
inline constexpr const char* kM1 = "/reduced/m1";
inline constexpr const char* kM0 = "/reduced/m0";
inline constexpr const char* kM2 = "/reduced/m2";
inline constexpr const char* kDM0 = "/reduced/dm0";
inline constexpr const char* kKg1 = "/reduced/Kg1";
inline constexpr const char* kKg2 = "/reduced/Kg2";
inline constexpr const char* kPrestressForce = "/reduced/prestress_force";
inline constexpr const char* kK3 = "/reduced/K3";
inline constexpr const char* kK4 = "/reduced/K4";
inline constexpr const char* kY0 = "/outputs/y0";
inline constexpr const char* kY = "/outputs/Y";
inline constexpr const char* kDY0 = "/outputs/dy0";
inline constexpr const char* kY2 = "/outputs/Y2";
inline constexpr const char* kGroupLoads = "/loads";
inline constexpr const char* kLoadForce = "/loads/f";
inline constexpr const char* kLoadTau = "/loads/tau";
inline constexpr const char* kLoadTauDelta = "/loads/tau_delta";
inline constexpr const char* kLoadStiffness = "/loads/K";
/// Attribute of /loads: one 1/0 per line, whether load k is constant (gravity: amplitude 1, not an input).
inline constexpr const char* kAttrConstant = "constant";
inline constexpr const char* kAttrKinds = "kinds";  ///< /modes: what each mode is

}  // namespace gmp::db
