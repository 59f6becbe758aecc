// The reduced GMP model of a database with rigid coordinates θ ∈ R^s, each imposed or free, and
// its generalized-α integrator. gmp_open gives it the databases of several coordinates; it steps
// one of one coordinate too, a grid of one axis, where it has every feature the database uses
// (docs/theory.md, "One core": the test against the one-coordinate engine and what is left).
//
// With q = ρ(θ) + Ψ(θ) δ the Galerkin projection is the ODE (common/database_schema.hpp)
//   Mr δ̈ + 2 Σ_i θ̇_i G1_i δ̇ + (Kr + Σ_i θ̈_i G1_i + Σ_i θ̇_i dG1_i/dt − Σ_ij θ̇_i θ̇_j H_ij) δ
//     = −Σ_i θ̈_i g1_i − Σ_ij θ̇_i θ̇_j g2_ij + Σ_k a_k f_k,
// from Ψᵀ M Ψ,ij = ∂G1_i/∂θ_j − H_ji: the second derivative of the modes is never formed, and
// Σ_ij θ̇_i θ̇_j ∂G1_i/∂θ_j = Σ_i θ̇_i dG1_i/dt is the backward difference of each G1_i along the
// trajectory, as for one coordinate (runtime/simulator.hpp).
//
// The tables are interpolated on the tensor grid of the coordinates that have one (TensorTable:
// multilinear or tensor cubic Hermite; a periodic axis wraps). An invariant coordinate
// (database_schema.hpp, /axes/NAME attribute invariant) has no grid: every reduced matrix is the
// same at its 3 samples (gmp-build checked it) and is read at the middle one; the loads', the
// outputs' and the modes' tables are first harmonics in it, a + b cos θ + c sin θ, and are the
// exact combination of the 3 samples with weights from the 3 × 3 system of the samples' angles.
//
// With stress stiffening (the stress part, /reduced/Kg1 per θ̈_i and Kg2 per θ̇_iθ̇_j) the stiffness
// gains Σ_i θ̈_i Kg1_i (imposed θ_i only) + Σ_ij θ̇_i θ̇_j Kg2_ij. With load stiffening (/loads/K) the stiffness gains Σ_k a_k K_k, the geometric stiffness of the
// loads' prestress (first harmonics in an invariant coordinate, as the loads).
//
// Free coordinates (tensor_simulator_free.cpp): η = [θ; δ] by Newton on the free θ equations and
// the δ equations together, the θ equations from the Lagrangian of q = ρ(θ) + Ψ(θ) δ
// (common/database_schema.hpp) with each coordinate's force elements (motor, PD servo,
// spring-damper) inside the step; the imposed ones, if any, keep their inputs.
//
// Outputs: y0 + Y δ (+ ½ δᵀ Y2 δ) for those of the configuration, θ_k and θ̇_k for coordinates
// and rates, the time, an imposed coordinate's drive torque (its θ equation's residual, without the
// stress stiffening's share, second order in δ), and the energy of a free mechanism without loads.
//
// A step interpolates the tables at θ into fixed buffers (only the columns it reads) and hands
// them to its kernel (runtime/kernels/): the imposed step's, or the free equations', over which
// step_free runs Newton; fixed-size for nδ ≤ 8 and s ≤ 2, or general, chosen at open. All storage is
// allocated at construction; a step never allocates.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "common/coordinate_law.hpp"
#include "common/generalized_alpha.hpp"
#include "common/tensor_grid.hpp"
#include "runtime/engine.hpp"
#include "runtime/kernels/free_kernel.hpp"
#include "runtime/kernels/imposed_kernel.hpp"

namespace gmp::rt {

class TensorSimulator final : public Engine {
 public:
  /// Takes the database over. @throws Failure (GMP_ERR_FORMAT) for what it cannot step: more than
  /// one invariant coordinate; a free coordinate in a database without /reduced/m2.
  TensorSimulator(Database db, gmp_interpolation interpolation);

  const Database& database() const override { return db_; }
  double step_size() const override { return h_; }
  double rho_inf() const override { return rho_inf_; }
  double time() const override { return t_; }
  int n_modes() const override { return nd_; }
  const Vec& delta() const override { return d_; }
  const Vec& delta_dot() const override { return v_; }
  int last_iterations() const override { return last_iterations_; }
  bool started() const override { return started_; }
  bool imposed() const override { return !any_free_; }
  void coordinates(double* theta, double* theta_dot) const override;
  void coordinate_range(int i, double* lo, double* hi) const override;
  const std::vector<std::string>& input_names() const override { return input_names_; }

  gmp_status reset_from_inputs(double t0) override;
  gmp_status reset_coordinates(double t0, const double* theta, const double* theta_dot) override;
  gmp_status set_input(int k, double value) override;
  gmp_status step() override;
  gmp_status step_io(const double* inputs, double* outputs) override;
  gmp_status set_integrator(double h, double rho_inf) override;
  gmp_status set_fixed_iterations(int n) override;
  gmp_status set_force_gradient(int i, double k, double c) override;
  /// The step's kernels: fixed-size for nδ ≤ 8 and s ≤ 2 (the default) or the general ones
  /// (runtime/kernels/imposed_kernel.hpp, free_kernel.hpp).
  void set_fixed_size(bool on) override;
  /// The step's kernel's name: "fixed-size" or "general".
  const char* kernel_name() const {
    return imposed_kernel_ ? imposed_kernel_->name() : free_kernel_ ? free_kernel_->name() : "";
  }
  void outputs(double* out) override;
  void load_dofs() override;
  void dofs(double* q) override;
  bool has_psi() const override { return !psi_tables_.empty(); }
  const char* message() const override { return message_; }
  void set_message(const char* m) override;
  /// The energy T + V of the current state (with the springs' potential): what a free mechanism
  /// without damping or loads keeps. NaN without a free coordinate, with stress stiffening (its
  /// share of the θ equations is left out), and with an external load's amplitude not 0 (the rigid
  /// configuration's potential under the loads is not stored).
  double energy();

 private:
  void lay_out_grid();
  void name_outputs_and_inputs();
  void size_work_space();
  void lay_out_kernels();
  Database db_;
  int s_ = 0, nd_ = 0, pairs_ = 0, n_loads_ = 0;
  bool stiffening_ = false;           ///< Kg1, Kg2 are not all zero
  std::unique_ptr<TensorGrid> grid_;  ///< the axes that have a grid (not the invariant one)
  std::vector<int> gridded_;          ///< their coordinates
  int invariant_ = -1;                ///< the invariant coordinate, if any
  Eigen::Matrix3d harmonic_inverse_;  ///< the inverse of [1; cos φ_k; sin φ_k] over its 3 samples
  int slices_ = 1;                    ///< 3 with an invariant coordinate, else 1
  /// The tables the step reads, per point: M K (nδ² each), G1_i (s nδ²), H_ij (s² nδ²), g1_i (s nδ),
  /// g2_ij (pairs nδ), the tolerance (nδ): at the invariant coordinate's middle sample.
  TensorTable step_table_;
  /// The prestress force p11 p12 p22 per unit θ̈², θ̈θ̇², θ̇⁴ (/reduced/prestress_force: one
  /// imposed coordinate with stress stiffening), and its value at θ.
  TensorTable force_table_;
  TensorTable y0_table_;  ///< one coordinate's y0, Hermite with its stored slopes dy0 (if any)
  bool prestress_force_ = false;
  std::vector<double> force_buf_;
  /// The modal prestress (/reduced/K3, K4): the potential's cubic and quartic terms in δ, one table
  /// of nδ³ + nδ⁴ per point; at θ (k34_) and its slopes along each θ_a (dk34_, free coordinates).
  bool modal_ = false;
  TensorTable k34_table_;
  std::vector<double> k34_;
  std::array<std::vector<double>, kMaxAxes> dk34_;
  /// Per slice (invariant sample): the loads' Ψᵀ f_k (n_l nδ), and the outputs' y0, Y, Y2.
  /// Per slice Ψ (n nδ), once load_dofs has read it.
  std::vector<TensorTable> load_tables_, output_tables_, psi_tables_;
  std::vector<int> slice_,
      place_;  ///< each database point's slice and its index in the slice's grid
  gmp_interpolation kind_ = GMP_INTERP_LINEAR;  ///< the interpolation asked at open
  /// Copies per point of `width` values from the database's arrays into slice k's table.
  std::vector<double> gather(
      int k, int width, const std::vector<std::pair<const std::vector<double>*, int>>& parts) const;
  int step_width_ = 0, output_width_ = 0, load_width_ = 0;
  /// The columns of the step's and the loads' rows that an imposed step reads (without the
  /// stiffening's when it is zero, without the loads' torques on θ).
  int imposed_step_width_ = 0, imposed_load_width_ = 0;
  StepLayout layout_{};
  FreeLayout free_layout_{};
  std::unique_ptr<ImposedKernel> imposed_kernel_;  ///< every coordinate imposed
  std::unique_ptr<FreeKernel> free_kernel_;        ///< the θ equations (free ones, drive torques)
  gmp_status step_imposed();
  enum class OutputKind {
    configuration,
    coordinate,
    coordinate_rate,
    time,
    energy,
    drive_torque,
    unsupported
  };
  std::vector<OutputKind> output_kind_;
  std::vector<int> output_coordinate_;
  GeneralizedAlpha c_{};
  double h_ = 0.0, rho_inf_ = 0.0;
  AlphaStep st_{};  ///< the generalized-α recurrences for h (common/generalized_alpha.hpp)
  int last_iterations_ = 0, fixed_iterations_ = 0;
  bool started_ = false;
  double t0_ = 0.0, t_ = 0.0;
  long steps_ = 0;
  std::array<double, kMaxAxes> th_{}, thd_{}, thdd_{};  ///< the coordinates at t_n
  Vec d_, v_, acc_, a_;
  // Inputs: per coordinate NAME, NAME_dot, NAME_ddot (3s of them, all needed anew each step),
  // then the loads' amplitudes (held).
  std::vector<std::string> input_names_;
  std::vector<double> in_;
  unsigned pending_ = 0, required_ = 0;
  std::vector<int> input_load_;
  std::vector<double> amp_, amp_saved_;
  // Work space.
  std::vector<double> buf_, load_buf_, out_buf_, psi_buf_, slice_buf_;
  Mat Mr_, Kr_;  // at the θ evaluate() saw: the reset's and the energy's
  std::array<Mat, kMaxAxes> G1_, G1_prev_;
  Vec f_;
  Eigen::PartialPivLU<Mat> lu_;
  char message_[512] = "";

  // Free coordinates.
  using MatE = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                             GMP_MAX_MODES + kMaxAxes, GMP_MAX_MODES + kMaxAxes>;
  using VecE =
      Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, GMP_MAX_MODES + kMaxAxes, 1>;
  bool any_free_ = false;
  bool theta_equations_ = false;  ///< the θ equations' tables are there (m2: database version 2.3)
  std::array<bool, kMaxAxes> free_{};
  std::array<CoordinateLaw, kMaxAxes> law_{};
  std::array<int, kMaxAxes> in_at_{};  ///< coordinate i's first input
  int coordinate_inputs_ = 0;          ///< the inputs of the coordinates (then the loads')
  int axis_of_[kMaxAxes] = {};         ///< coordinate i's axis on the grid, −1 if invariant
  /// Per point m0 (s²), dm0 (s³), m1 (s² nδ), m2 (s P nδ), at the middle sample.
  TensorTable free_table_;
  int free_width_ = 0;
  // Offsets in the step table's row (values or slopes) and the load table's.
  int o_K_ = 0, o_G1_ = 0, o_H_ = 0, o_g1_ = 0, o_g2_ = 0, o_Kg1_ = 0, o_Kg2_ = 0;
  int o_loadK_ = 0, o_tau_ = 0, o_taud_ = 0;
  std::vector<double> fbuf_;  ///< free_table_ at θ
  std::array<std::vector<double>, kMaxAxes> dstep_, dfree_,
      dload_;                            ///< their slopes along each θ_a
  std::array<double, kMaxAxes> a_th_{};  ///< the coordinates' acceleration-like variables
  VecE rE_, xE_;                         ///< the free system's residual and correction
  std::array<double, kMaxAxes> scale_{};
  std::array<double, kMaxAxes> host_k_{},
      host_c_{};  ///< the host forces' gradients (set_force_gradient)  ///< the θ equations' size, for their convergence check

  gmp_status fail(gmp_status s, const char* format, double value);
  /// GMP_ERR_RANGE: "CALL: NAME = θ lies outside the database's grid [lo, hi] at t = T s", for the
  /// first coordinate of th off its axis.
  gmp_status outside_grid(const char* call, const double* th, double t);
  /// The slopes along every coordinate of the tables at `cell` (weights w, their θ-derivative dw).
  void slopes(const TensorCell& cell, const double* w, const double* dw);
  /// The free system's residual rE_ (θ equations, then δ) at the state (th, thd, thdd, d, v, acc),
  /// after evaluate() and slopes(), and with jacobian its iteration matrix JE_ = bp ∂r/∂η̈ +
  /// gp ∂r/∂η̇ + kf ∂r/∂δ (∂r/∂θ at fixed rates left out); an imposed coordinate's row is the
  /// identity (its correction 0).
  /// With all_rows (no jacobian) every coordinate's θ equation, an imposed one's without force: its
  /// residual is the drive's torque.
  void free_equations(const double* th, const double* thd, const double* thdd, const Vec& d,
                      const Vec& v, const Vec& acc, bool jacobian, double bp, double gp, double kf,
                      bool all_rows = false);
  gmp_status step_free();
  /// The invariant coordinate's harmonic weights' θ-derivative at th, into dw[3].
  void weight_slope(const double* th, double* dw) const;
  /// The cell of coordinates th on the grid and the invariant coordinate's weights w[3].
  bool locate(const double* th, TensorCell* cell, double* w) const;
  /// The tables at `cell` (the invariant coordinate's weights w) into buf_, load_buf_, force_buf_,
  /// k34_: what the kernels read.
  void interpolate(const TensorCell& cell, const double* w);
  /// Pointers to what interpolate() gave, with the rates (th, thd).
  StepTerms step_terms(const double* thd, const double* thdd) const;
  /// G1_prev_ ← G1 of buf_ (at the θ interpolate() saw).
  void keep_G1();
  /// interpolate(), then the equations' matrices and force at (θ̇, θ̈) into Mr_ … f_ (the reset
  /// and the energy; a step's kernel assembles them itself).
  void evaluate(const TensorCell& cell, const double* w, const double* thd, const double* thdd);
  /// Table `tabs` combined over the slices with weights w, into out[width].
  void combine(const std::vector<TensorTable>& tabs, const TensorCell& cell, const double* w,
               double* out, std::vector<double>& scratch);
};

}  // namespace gmp::rt
