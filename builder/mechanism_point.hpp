// GMP at one grid point of a mechanism with rigid coordinates θ (s of them): the
// model linearized at the rigid configuration ρ(θ) with θ held, the mode set Ψ(θ) with its analytic
// sensitivities Ψ,i = ∂Ψ/∂θ_i, and the projected quantities of the reduced equations (database v2).
// Pure Eigen on the model interface (no PETSc, no MPI): the eigenpairs come from the caller (SLEPc
// in gmp-build, a dense solver in the tests). Below, "θ" and ",θ" stand for each coordinate θ_i and
// ,i; with several coordinates every sensitivity and every rigid-motion load is taken per
// coordinate (per pair for the second derivatives), and what is written for one coordinate holds
// per coordinate. The veering-pair rotation, the stress stiffening and the fixed basis are for one
// coordinate only (refused with several).
//
// Modes. With B the constraint Jacobian at ρ(θ) with θ held (common/kinematics.hpp), the
// eigenmodes solve (K − λM)φ + Bᵀμ = 0, Bφ = 0, φᵀMφ = 1 (paper Eqs. 13–15), K the tangent
// stiffness at the undeformed ρ(θ): the lowest ones, or the lowest that the loads and outputs
// reach (participation, below); the inertial static modes (an option) solve K x + Bᵀμ = f,
// B x = 0 for the loads of a unit θ̈ (f = −M ρ,θ) and a unit θ̇² (f = −M ρ,θθ). Eigenmodes are
// mass-normalized; an inertial mode is scaled to unit mass norm too (its sign and size carry no
// meaning but must be smooth in θ: the load is). With s coordinates the inertial loads are −M ρ,i
// (a unit θ̈_i) and −M ρ,ij, i ≤ j (a unit θ̇_i θ̇_j, twice for i ≠ j): s + s(s+1)/2 of them. The paper's static modes (an option) solve the
// same system for the named external loads at unit amplitude, f = f_k(ρ) (Model::load_force).
//
// Sensitivities, differentiating those systems along θ (K' = dK/dθ and B' = dB/dθ along ρ,θ, both
// exact: Model::stiffness_derivative and the constraint Hessian):
//   [K − λM  Bᵀ  −Mφ] [φ' ]   [−K'φ − B'ᵀμ]
//   [B       0    0 ] [μ' ] = [−B'φ       ]        (an eigenmode; simple eigenvalues only)
//   [−φᵀM    0    0 ] [λ' ]   [ 0         ]
//   [K Bᵀ; B 0] [x'; μ'] = [f' − K'x − B'ᵀμ; −B'x],  f' = −M ρ,θθ, −M ρ,θθθ or ∂f_k/∂q ρ,θ,
// then the normalization's derivative for the inertial modes. Signs are fixed by the builder's
// tracking along the grid (flip_modes), not here.
//
// Projection, for q = ρ(θ) + Ψ(θ) δ with a constant M (common/database_schema.hpp has the
// reduced equations they make):
//   M_δδ = ΨᵀMΨ, K_δδ = ΨᵀKΨ, G1 = ΨᵀMΨ,θ, H = Ψ,θᵀMΨ,θ, g1 = ΨᵀMρ,θ, g2 = ΨᵀMρ,θθ,
//   m0 = ρ,θᵀMρ,θ, dm0 = 2 ρ,θᵀMρ,θθ, m1 = Ψ,θᵀMρ,θ,
// the external loads (Model::load_info) at unit amplitude, f_k at ρ(θ): Ψᵀ f_k, ρ,θᵀ f_k and Ψ,θᵀ f_k
// (the generalized forces on δ and θ of q = ρ + Ψ δ, to first order in δ: exact for the
// constant f of gravity and of forces at beam points and point masses),
// and the outputs linearized about ρ(θ): y ≈ y0(θ) + Y(θ) δ, with the exact θ-slope of the rigid
// part, dy0/dθ = ∂y/∂q ρ,θ (the chain rule along the rigid-body mode, not a difference along the
// grid), so that the runtime interpolates y0 to fourth order.
//
// Stress stiffening (an option). The elastic forces of the reduced model are linear about the
// undeformed ρ(θ), which misses the stiffness that the rigid motion's inertial loads give a
// body through the stress they cause (a spinning blade stiffens). Let u1 and u2 be the static
// responses, θ held, to a unit θ̈ and a unit θ̇² (the inertial static responses above, before
// any normalization: K u + Bᵀμ = f, B u = 0, f = −Mρ,θ and −Mρ,θθ), so that the quasi-static
// prestress displacement is u = θ̈ u1 + θ̇² u2. The strain energy's third derivative at ρ(θ), dK[u]
// (Model::stiffness_derivative), gives the stiffness of the prestressed body, K + dK[u], and its
// elastic force at u + v, K(u + v) + ½ dK[u] u + dK[u] v + O(v²). Projected:
//   Kg1 = Ψᵀ dK[u1] Ψ, Kg2 = Ψᵀ dK[u2] Ψ, scaled by θ̈ and θ̇² at run time, except on the rows and
//   columns of the inertial static modes (the carriers of the prestress), which take only its
//   stress part Kσ[u] (Model::geometric_stiffness: the stress increment of u times the strains'
//   second derivatives). There the displacement part of dK couples the prestress's own stretch to
//   its bending through EA and locks the mode (the full model's fourth-order terms balance it).
// Written about the reduced quasi-static response δ_qs = θ̈ c1 + θ̇² c2 (K c_s = −g_s), the reduced
// elastic force is K δ + Kg (δ − δ_qs) + ½ Ψᵀ dK[u] u, Kg = θ̈ Kg1 + θ̇² Kg2, so the equations gain the
// prestress force P = −Kg δ_qs + ½ Ψᵀ dK[u] u, a quadratic form in (θ̈, θ̇²):
//   P = θ̈² p11 + θ̈θ̇² p12 + θ̇⁴ p22,   p11 = −Kg1 c1 + ½ Ψᵀ dK[u1] u1,
//   p12 = −(Kg1 c2 + Kg2 c1) + Ψᵀ dK[u1] u2,   p22 = −Kg2 c2 + ½ Ψᵀ dK[u2] u2
// (MechanismRecord::prestress_force). Without P, Kg δ counts the prestress's own force twice. The
// displacement part matters where a bending mode carries axial strain: the crank rod's bending
// frequency at 150 rad/s rises by +0.69 Hz in the full model, +0.17 Hz with Kσ alone (docs/validation.md,
// "A free coordinate"). common/database_schema.hpp has the equations, docs/theory.md the derivation from a
// Lagrangian, which also gives the θ equation's terms.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "builder/raw_modes.hpp"
#include "common/kinematics.hpp"
#include "common/model.hpp"
#include "common/null_space.hpp"

namespace gmp {

/// The model at ρ(θ) with θ held, and its derivatives in each rigid coordinate θ_i along ρ,i.
struct PointModel {
  Eigen::VectorXd theta;                 ///< the s rigid coordinates
  RigidDerivatives rho;                  ///< ρ(θ) and its derivatives (kinematics.hpp)
  Model::Sparse M, K;                    ///< mass, tangent stiffness at ρ(θ)
  std::vector<Model::Sparse> dK;         ///< per coordinate i: dK/dθ_i along ρ,i
  Model::Sparse B;                       ///< independent rows of the held constraint Jacobian
  std::vector<Model::Sparse> dB;         ///< per coordinate: dB/dθ_i
  NullSpaceBasis null_space;             ///< of the held Jacobian: the modes are Z y
  Eigen::MatrixXd load_f;                ///< n × n_l: the loads f_k(ρ) of Model::load_info
  std::vector<Eigen::MatrixXd> load_df;  ///< per coordinate, n × n_l: ∂f_k/∂q ρ,i
  int coordinates() const { return static_cast<int>(theta.size()); }
  /// "theta = 0.3" (one coordinate) or "theta = (0.3, 1.2)", for messages.
  std::string where() const;
};

/// ρ(θ) by Newton from the poses `z_start`, then everything above. @throws gmp::Error naming θ.
PointModel linearize_at(const Model& model, const Eigen::VectorXd& theta,
                        const Eigen::VectorXd& z_start);
/// The same for a model with one rigid coordinate.
PointModel linearize_at(const Model& model, double theta, const Eigen::VectorXd& z_start);

/// The number of inertial loads of s coordinates: s + s(s+1)/2 (2 for one).
inline int inertial_load_count(int s) { return s + s * (s + 1) / 2; }

/// The loads of the inertial static modes at a point: −M ρ,i for each coordinate, then −M ρ,ij
/// for the pairs i ≤ j (pair_index order); one coordinate: −M ρ,θ and −M ρ,θθ (n × 2).
Eigen::MatrixXd inertial_loads(const PointModel& p);

/// The inertial loads of the point (inertial_loads order) that are not the same as an earlier one
/// (to 1e-10 of the largest): with several coordinates some pairs load alike structurally, for
/// example the two-link arm's θ̇1θ̇2 and θ̇2² (link 2's centripetal field, the same whatever θ),
/// whose static modes would be one mode twice. The builder decides them once, at its first point.
std::vector<int> distinct_inertial_loads(const PointModel& p);

struct ModeSetOptions {
  int coordinates = 1;  ///< s, the rigid coordinates (the number of inertial loads)
  /// The inertial loads whose static responses the point needs (indices in inertial_loads; empty:
  /// all): distinct_inertial_loads of a point.
  std::vector<int> inertial_kept;
  int eigenmodes = 2;  ///< the constrained eigenmodes kept
  /// 0: the lowest eigenmodes; > 0: the lowest whose participation (below) reaches it.
  double participation_min = 0.0;
  bool inertial_static = false;  ///< + the static deflections under a unit θ̈ and a unit θ̇²
  std::vector<int>
      static_loads;  ///< + the static deflections under these loads (indices in Model::load_info)
  std::vector<std::string> static_load_names;  ///< their names, for messages (optional)
  /// A kept eigenvalue closer than this (relative, in frequency) to its neighbour is refused: the
  /// sensitivity of a veering pair needs the pair rotation, not implemented for mechanisms yet.
  double min_gap = 1e-3;
  bool stress_stiffening = false;  ///< project the geometric stiffness of the inertial prestress
  /// with stress stiffening: Kg from the whole dK[u] and the prestress force (true), or Kσ[u] alone
  bool prestress_tangent = true;
  /// with stress stiffening: the prestress carried by the modal amplitudes instead (MechanismRecord::K3,
  /// K4; no Kg1, Kg2, prestress force): needs the inertial static modes, one coordinate
  bool prestress_modal = false;
  bool second_order_outputs = false;  ///< the outputs' second order in δ (MechanismRecord::Y2)
  /// The geometric stiffness of each external load's prestress (MechanismRecord::load_K): gravity
  /// stiffens a hanging arm and softens a standing one, which a model linear about the undeformed
  /// ρ(θ) misses.
  bool load_stiffening = false;
};

/// The eigenpairs a point computes: two more than kept, and with participation twice as many (at
/// most the nz of the held null space), since the modes that a load or output does not see are
/// skipped.
inline int eigenpairs_needed(const ModeSetOptions& o, int nz) {
  return o.participation_min > 0 ? std::min(2 * o.eigenmodes + 2, nz) : o.eigenmodes + 2;
}

/// Whether the point needs the static responses to inertial_loads (as modes or as prestress).
inline bool needs_inertial_responses(const ModeSetOptions& o) {
  return o.inertial_static || o.stress_stiffening;
}

/// The inertial loads of the mode set: inertial_kept, or all of the coordinates'.
inline int inertial_kept_count(const ModeSetOptions& o) {
  return o.inertial_kept.empty() ? inertial_load_count(o.coordinates)
                                 : static_cast<int>(o.inertial_kept.size());
}

/// The inertial loads whose static responses the point needs (static_response_loads).
inline int inertial_responses(const ModeSetOptions& o) {
  return needs_inertial_responses(o) ? inertial_kept_count(o) : 0;
}

/// The modes of the set: eigenmodes, inertial static modes, load static modes.
inline int mode_count(const ModeSetOptions& o) {
  return o.eigenmodes + (o.inertial_static ? inertial_kept_count(o) : 0) +
         static_cast<int>(o.static_loads.size());
}

/// Per mode of the set: whether the reduced equations hold its stress (PointModes::carries_prestress).
std::vector<bool> prestress_carriers(const ModeSetOptions& o);

/// The loads whose static responses the point needs (RawModes::statics): inertial_loads(p) (the
/// columns of o.inertial_kept) when needs_inertial_responses(o), then the static loads' f_k(ρ),
/// then with load_stiffening every external load's f_k(ρ) (n × columns).
Eigen::MatrixXd static_response_loads(const PointModel& p, const ModeSetOptions& o);

struct PointModes {
  Eigen::MatrixXd psi;  ///< n × nδ: eigenmodes first, then the inertial modes, then the loads'
  std::vector<Eigen::MatrixXd> psi_theta;  ///< per coordinate i, n × nδ: Ψ,i
  Eigen::VectorXd frequency_hz;            ///< of every eigenpair given, in the order of frequency
  /// nδ: the rotation weight w of a turned veering pair's mode (builder/veering.hpp), 0 for a plain
  /// eigenmode and every static mode
  Eigen::VectorXd rotation;
  Eigen::MatrixXd prestress;  ///< n × 2: u1, u2 (stress stiffening), else n × 0
  Eigen::MatrixXd
      load_prestress;  ///< n × n_l: each external load's static response u_k (load stiffening), else n × 0
  /// Per mode: whether the reduced equations hold its stress already, as the stress stiffening's
  /// Kg1, Kg2 (the inertial static modes, with stress stiffening): see project_point.
  std::vector<bool> carries_prestress;
  bool prestress_tangent = true;  ///< ModeSetOptions::prestress_tangent
  bool prestress_modal = false;   ///< ModeSetOptions::prestress_modal (then prestress is n × 0)
};

/// The participation of each eigenpair of `raw` in the point's load and output paths: the largest
/// share it takes, among the eigenpairs given, of the kinetic energy that a unit impulse along a
/// path gives them,
///   share_i(a) = (aᵀφ_i)² / Σ_m (aᵀφ_m)²   (φ mass-normalized; not weighted by 1/λ, which would
///   make every high mode's share small),
/// over the paths a = each external load at unit amplitude (Model::load_info), the two inertial
/// loads −M ρ,θ and −M ρ,θθ, and each configuration output y (a = ∂y/∂q: aᵀφ is y's rate along φ,
/// by the same difference as the projection's Y). A mode that no load excites and no output sees
/// (the slider beam's part behind the guide) has a small participation; with the mode set's
/// participation_min, point_modes skips it. Paths that no mode sees are left out (for a load: no
/// |fᵀφ_i| above 1e-9 |f| |φ_i|, round-off); with no path at all every participation is 1.
Eigen::VectorXd participation(const Model& model, const PointModel& p, const RawModes& raw);

/// Whether load path a sees any column of phi above round-off: some |aᵀφ| above 1e-9 |a| |φ|
/// (Euclidean). participation and the veering pairs' path matrix leave out paths that do not.
bool path_sees(const Eigen::VectorXd& a, const Eigen::MatrixXd& phi);

struct Veering;  // builder/veering.hpp

/// The mode set and its sensitivity from the raw modes (raw.statics: the responses to
/// static_response_loads(p, options)). With options.participation_min > 0, `part` is
/// participation(model, p, raw) and the eigenmodes kept are the lowest whose participation reaches
/// it. With `veering` (rotate_veering_pairs on raw), the turned pairs take their exact
/// derivatives. @throws gmp::Error naming θ.
PointModes point_modes(const PointModel& p, const RawModes& raw, const ModeSetOptions& options,
                       const Eigen::VectorXd* part = nullptr, const Veering* veering = nullptr);

/// GMP's mode set at a point: with participation (options.participation_min > 0), the veering
/// pairs of `raw` turned (builder/veering.hpp) and the eigenmodes chosen by participation among
/// them; else the lowest eigenmodes.
PointModes gmp_modes(const Model& model, const PointModel& p, RawModes raw,
                     const ModeSetOptions& options);

/// The fixed basis at a point ([reduction] basis = "fixed": what a body-level reduction does, for
/// the comparison with GMP): the modes psi_ref computed once at the poses z_ref, carried to ρ(θ)
/// by each body's rotation (Model::transport) and projected M-orthogonally onto the held joints'
/// null space, Ψ = P T Ψ*:
///   [M Bᵀ; B 0] [ψ; m] = [M Tψ*; 0],
/// and Ψ,θ from the same system differentiated along θ (M constant, (Tψ*)' from the poses' rate):
///   [M Bᵀ; B 0] [ψ'; m'] = [M (Tψ*)' − B'ᵀ m; −B' ψ].
/// With `turn` false the modes are not carried (T = I: frozen in the world frame). The frequencies
/// and the prestress (stress stiffening) are the point's own, from `raw`.
PointModes fixed_basis_modes(const Model& model, const PointModel& p, const RawModes& raw,
                             const ModeSetOptions& options, const Eigen::MatrixXd& psi_ref,
                             const Eigen::VectorXd& z_ref, bool turn = true);

/// Everything database v2 holds for one grid point. Per coordinate i (s of them, index i in the
/// vectors and columns): one coordinate has s = 1 and the entries [0].
struct MechanismRecord {
  double theta = 0.0;               ///< the grid coordinate (one-coordinate builds: θ)
  Eigen::VectorXd thetas;           ///< the s rigid coordinates of the point
  Eigen::MatrixXd M, K;             ///< nδ × nδ
  std::vector<Eigen::MatrixXd> G1;  ///< per coordinate i: ΨᵀMΨ,i
  std::vector<Eigen::MatrixXd>
      H;  ///< per pair, s × s of them, H[i s + j] = Ψ,iᵀMΨ,j (H[j s + i] = H[i s + j]ᵀ)
  /// nδ × nδ: the stress stiffening per unit θ̈ and θ̇², Ψᵀ dK[u_s] Ψ (Ψᵀ Kσ[u_s] Ψ on the rows and
  /// columns of the prestress's carriers); zero without stress stiffening
  Eigen::MatrixXd Kg1, Kg2;
  /// 3 × nδ: the prestress force per unit θ̈², θ̈θ̇² and θ̇⁴ (rows p11, p12, p22; zero without stress
  /// stiffening)
  Eigen::MatrixXd prestress_force;
  /// With ModeSetOptions::prestress_modal (else empty), the strain energy's third and fourth
  /// derivatives along the modes, V(δ) = ½ δᵀKδ + ⅙ K3[δ,δ,δ] + 1/24 K4[δ,δ,δ,δ]:
  /// K3(k, i nδ + j) = ψ_iᵀ dK[ψ_k] ψ_j (nδ × nδ²) and K4(k nδ + l, i nδ + j) = ψ_iᵀ (∂dK[ψ_k]/∂q · ψ_l) ψ_j
  /// (nδ² × nδ²), both symmetric in all their indices.
  Eigen::MatrixXd K3, K4;
  Eigen::MatrixXd g1;               ///< nδ × s: ΨᵀMρ,i
  Eigen::MatrixXd g2;               ///< nδ × s(s+1)/2: ΨᵀMρ,ij (column pair_index)
  std::vector<Eigen::MatrixXd> m1;  ///< per coordinate i, nδ × s: column j = Ψ,iᵀMρ,j
  /// Several coordinates (else empty): per coordinate a, nδ × s(s+1)/2: column pair_index(b, c) =
  /// Ψ,aᵀMρ,bc, which the θ equations of free coordinates need (common/database_schema.hpp)
  std::vector<Eigen::MatrixXd> m2;
  Eigen::MatrixXd m0;                ///< s × s: ρ,iᵀMρ,j
  std::vector<Eigen::MatrixXd> dm0;  ///< per coordinate k, s × s: ∂m0/∂θ_k = ρ,ikᵀMρ,j + ρ,iᵀMρ,jk
  Eigen::VectorXd y0;                ///< n_out
  Eigen::MatrixXd
      dy0;  ///< n_out × s: ∂y0/∂θ_i = ∂y/∂q ρ,i (the runtime's Hermite interpolation of y0)
  Eigen::MatrixXd Y;  ///< n_out × nδ
  /// n_out × nδ²: row k the Hessian of output k in δ, row-major (second-order outputs; else
  /// n_out × 0), so that y ≈ y0 + Y δ + ½ δᵀ Y2_k δ
  Eigen::MatrixXd Y2;
  Eigen::MatrixXd load_f;  ///< n_l × nδ: row k = (Ψᵀ f_k(ρ))ᵀ, the loads of Model::load_info
  Eigen::MatrixXd load_tau;  ///< n_l × s: ρ,iᵀ f_k(ρ)
  /// Per external load k, nδ × nδ: Ψᵀ Kσ[u_k] Ψ, the geometric stiffness of the stress that the
  /// load at unit amplitude causes (u_k its static response, θ held; Model::geometric_stiffness),
  /// scaled at run time by its amplitude (load stiffening; else empty)
  std::vector<Eigen::MatrixXd> load_K;
  std::vector<Eigen::MatrixXd>
      load_tau_delta;  ///< per coordinate i, n_l × nδ: row k = (Ψ,iᵀ f_k(ρ))ᵀ
  Eigen::MatrixXd psi;
  std::vector<Eigen::MatrixXd> psi_theta;  ///< per coordinate: Ψ,i
  Eigen::VectorXd frequency_hz;            ///< n_freq
  Eigen::VectorXd rotation;                ///< nδ: PointModes::rotation
  Eigen::VectorXd mac;  ///< nδ: mass-weighted MAC with the previous grid point (1 at the first)
};

/// The prestress carried by the modal amplitudes (ModeSetOptions::prestress_modal): r->K3 and r->K4
/// of the modes Psi at the point's ρ(θ) (MechanismRecord), symmetrized over their indices. With
/// `condense`, K4 also holds the stiff directions outside the span, relaxed quasi-statically with
/// the joints held (the modal derivatives X_ij, K-orthogonal to Ψ): without them the rod's
/// stretch, which the few modes cannot relax, locks its bending (docs/theory.md, "The modal prestress").
/// Without, K3 and K4 are the strain energy's Taylor series along the modes.
void modal_prestress(const Model& model, const PointModel& p, const Eigen::MatrixXd& Psi,
                     MechanismRecord* r, bool condense = true);

/// The projected quantities of the point. The outputs that depend on the configuration only
/// (OutputInfo::Depends::configuration) are linearized about ρ(θ); the others get y0 = 0, Y = 0
/// (the runtime forms them from θ̇ or the θ equation).
///
/// Second-order outputs (an option). A linear y0 + Y δ misses what is second order in the modal
/// amplitudes, such as a bending beam's foreshortening, −½∫w'², which no q = ρ + Ψ δ holds. With
/// the static modal derivatives X_ij (Idelsohn & Cardona 1985), the second-order displacement
/// that the stiff directions take when the modes deflect, θ and the joints held,
///   K X_ij + Bᵀμ = −dK[ψ_i] ψ_j,   B X_ij = −Φ,qq[ψ_i, ψ_j],
/// the configuration is q ≈ ρ + Ψ δ + ½ Σ X_ij δ_i δ_j, and each output gains ½ δᵀ Y2 δ with
///   Y2_ij = ∂y/∂q X_ij + ∂²y/∂q²[ψ_i, ψ_j],
/// for every pair of modes. With stress stiffening the equations hold the stress of the inertial
/// modes already (Kg1, Kg2: modes.carries_prestress), so their part of dK[ψ_i] ψ_j, the geometric
/// stiffness Kσ[ψ_i] ψ_j, is left out (kept, it counts the stiffening twice: the spin-up's tip_w
/// went from 9e-4 to 106 % error). With the prestress force (prestress_tangent), the equations
/// hold the second-order response of the quasi-static deflection inside the span already, as its
/// Galerkin projection Ψ (ΨᵀKΨ)⁻¹ ΨᵀK X, so X is replaced by the rest, X − Ψ (ΨᵀKΨ)⁻¹ ΨᵀK X (whole,
/// the crank's x_B counted the rod's foreshortening twice: 2.5e-5 against 1.1e-6). Only the outputs: the reduced
/// equations stay those of q = ρ + Ψ δ.
MechanismRecord project_point(const Model& model, const PointModel& p, const PointModes& modes,
                              bool second_order_outputs = false);

/// Multiplies column j of the modes by sign[j] and every projected quantity accordingly.
void flip_modes(MechanismRecord& r, const Eigen::VectorXd& sign);

}  // namespace gmp
