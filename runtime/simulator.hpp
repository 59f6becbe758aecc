// The reduced GMP model of a database and its generalized-α integrator.
//
// With θ imposed, q = ρ(θ) + Ψ(θ) δ and the Galerkin projection of the DAE is the ODE
//   Mr δ̈ + 2 θ̇ G1 δ̇ + (Kr + θ̈ (G1 + Kg1) + θ̇² (dG1/dθ − H + Kg2)) δ
//     = −θ̈ g1 − θ̇² g2 − (θ̈² p11 + θ̈θ̇² p12 + θ̇⁴ p22) + Σ a_k f_k
// (common/database_schema.hpp; a_k the amplitudes of the external loads). A periodic coordinate is wrapped into
// its grid's period, and the grid closes with a copy of its first point one period on, so the
// interpolation has no seam. Outputs: y0(θ) + Y(θ) δ for those that depend on the configuration,
// θ̇ for a coordinate rate, and the residual of the θ equation for the drive torque.
// Ψ,θθ itself is never formed: Ψ,θ jumps where the slider crosses an element node, so G1 jumps
// there and dG1/dθ holds a Dirac impulse. The term θ̇² dG1/dθ = θ̇ dG1/dt is formed as
// θ̇_{n+1} (G1(θ_{n+1}) − G1(θ_n)) / h along the trajectory, which sums to exactly the jump of G1
// whatever the grid spacing (a derivative of the interpolant in θ would squeeze the impulse
// into one grid interval, and fail once an interval is crossed in about one step). Each step solves
// the equations at t_{n+1} with the generalized-α recurrences (common/generalized_alpha.hpp),
// the same scheme and constants as the full model, checks the residual against the projected
// tolerance of paper Eq. 27, |r| < |Ψᵀ ε| with ε = 1e-8 N, and back-transforms the outputs.
//
// A free θ is integrated with δ, η = [θ; δ], by Newton on the θ equation and the δ
// equations (runtime/simulator_free.cpp). With nδ ≤ 4 and linear interpolation both kinds of
// coordinate step on fixed-size kernels over one packed table per point (the free one: the same
// template instantiated for N = nδ; the imposed one: runtime/simulator_fixed.cpp), the same
// equations as the general path to round-off; set_fixed_size(false) chooses the general path.
//
// All storage is allocated when the simulator is made; the step works on fixed-capacity Eigen
// matrices (at most GMP_MAX_MODES modes) and never allocates.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <type_traits>
#include <vector>

#include "common/generalized_alpha.hpp"
#include "common/interpolation.hpp"
#include "runtime/database.hpp"
#include "runtime/engine.hpp"

namespace gmp::rt {

using gmp::Grid;
using gmp::Table;

/// η = [θ; δ] of a free coordinate.
using MatE = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                           GMP_MAX_MODES + 1, GMP_MAX_MODES + 1>;
using VecE = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, GMP_MAX_MODES + 1, 1>;

class Simulator final : public Engine {
 public:
  /// Takes the database over. @throws Failure (GMP_ERR_FORMAT) if its input text is invalid.
  Simulator(Database db, gmp_interpolation interpolation);

  const Database& database() const override { return db_; }
  double step_size() const override { return h_; }
  double rho_inf() const override { return rho_inf_; }
  double time() const override { return t_; }
  int n_modes() const override { return nd_; }
  const Vec& delta() const override { return d_; }
  const Vec& delta_dot() const override { return v_; }
  const Grid& grid() const { return grid_; }
  /// Newton iterations of the last step (the equations solved once more to check counts as one).
  int last_iterations() const override { return last_iterations_; }
  /// Whether reset() has given the simulator a state.
  bool started() const override { return started_; }

  /// Whether the rigid coordinate is imposed (θ, θ̇, θ̈ are inputs) or free (its generalized
  /// force is, with the coordinate's own force elements evaluated inside the step).
  bool imposed() const override { return !free_; }
  void coordinates(double* theta, double* theta_dot) const override {
    *theta = theta_, *theta_dot = theta_dot_;
  }
  void coordinate_range(int, double* lo, double* hi) const override {
    *lo = grid_.front(), *hi = grid_.back();
  }
  /// The named inputs: an imposed coordinate's NAME, NAME_dot, NAME_ddot; a free one's NAME_force (the host's generalized force on θ, held
  /// until changed, 0 at first), and with a servo NAME_ref, NAME_ref_dot (its reference).
  const std::vector<std::string>& input_names() const override { return input_names_; }

  /// The following return GMP_OK or a status with message(); on failure the state is unchanged.
  gmp_status reset_coordinates(double t0, const double* theta, const double* theta_dot) override {
    return free_ ? reset(t0, theta[0], theta_dot[0], 0.0) : reset_from_inputs(t0);
  }
  /// An imposed coordinate from its inputs NAME, NAME_dot, NAME_ddot (a free one: gmp_reset).
  gmp_status reset_from_inputs(double t0) override;
  gmp_status set_input(int k, double value) override;
  gmp_status step() override;
  /// The fused call: every input (input_names() order), one step, every output, with one θ lookup
  /// for an imposed coordinate. @pre n_in == input_names().size(), outputs has n_out values.
  gmp_status step_io(const double* inputs, double* outputs) override;
  /// The step size and ρ∞ from now on (the database's are the defaults); the state is dropped, so
  /// gmp_reset must follow.
  gmp_status set_integrator(double h, double rho_inf) override;
  /// n > 0: every step does exactly n Newton corrections and does not check the residual (a
  /// bounded cost for hard real time); 0: iterate to the tolerance (the default).
  gmp_status set_fixed_iterations(int n) override;
  gmp_status set_force_gradient(int i, double k, double c) override;
  /// Whether the fixed-size kernels step where they apply (the default) or the general path
  /// always (the reference the kernels are checked against).
  void set_fixed_size(bool on) override { fixed_size_ = on && fixed_size_possible_; }
  /// outputs[n_out] of the current state.
  void outputs(double* out) override;
  void load_dofs() override;
  /// q[n_dof] = Ψ(θ) δ of the current state. @pre has_psi().
  void dofs(double* q) override;
  bool has_psi() const override { return psi_loaded_; }

  /// The message of the last failure ("" if none); a fixed buffer, so failing never allocates.
  const char* message() const override { return message_; }
  void set_message(const char* m) override;

 private:
  Database db_;
  Grid grid_;
  gmp_interpolation kind_;  ///< the interpolation asked at open (Ψ's, when load_dofs reads it)
  bool psi_loaded_ = false;
  Table M_, K_, G1_, H_, out_, tol_, psi_;
  Table g1_, g2_, y0_, m0_, dm0_, m1_;
  Table y2_;                 ///< the outputs' Hessians in δ (/outputs/Y2), if stored
  Table Kg1_, Kg2_;          ///< stress stiffening per unit θ̈ and θ̇²
  Table P_;                  ///< the prestress force p11 p12 p22 (3nδ per point; zero if absent)
  bool stiffening_ = false;  ///< Kg1, Kg2, P are not all zero
  enum class OutputKind { configuration, coordinate, coordinate_rate, drive_torque, time, energy };
  std::vector<OutputKind> output_kind_;
  GeneralizedAlpha c_{};
  double h_ = 0.0, rho_inf_ = 0.0;
  AlphaStep st_{};  ///< the generalized-α recurrences for h (common/generalized_alpha.hpp)
  double inv_h_ = 0.0, inv_period_ = 0.0;
  void set_recurrence();
  void pack_fixed_size_table(const std::vector<double>& tol);
  void size_work_space();
  // θ's cell as set_input found it (a step reuses it instead of a second lookup).
  int in_cell_i_ = 0;
  double in_cell_t_ = 0.0;
  bool in_cell_ = false;
  int nd_ = 0;
  // State at t_n.
  double t0_ = 0.0, t_ = 0.0, theta_ = 0.0, theta_dot_ = 0.0, theta_ddot_ = 0.0;
  long steps_ = 0;
  int last_iterations_ = 0, fixed_iterations_ = 0;
  double host_k_ = 0.0, host_c_ = 0.0;  ///< the host force's gradient (set_force_gradient)
  // Where θ of the current state lies on the grid (found by the step, reused by the outputs).
  int cell_i_ = 0;
  double cell_t_ = 0.0;
  void set_cell();
  Vec d_, v_, acc_, a_;
  bool started_ = false;
  // Inputs at t_{n+1}: in_[k] for input k; an imposed coordinate needs all of its values anew
  // before each step (pending_ has bit k set when input k was given).
  std::vector<std::string> input_names_;
  double in_[3] = {0, 0, 0};
  // The external loads (/loads): their amplitudes (a constant one 1; an input's held until
  // changed, 0 at first), the inputs from n_base_inputs_ on are amplitudes (of load input_load_[k]),
  // the tables, and their sums at the current θ: Σ a_k Ψᵀ f_k, Σ a_k ρ,θᵀ f_k, Σ a_k Ψ,θᵀ f_k and
  // the θ-slopes of the three.
  int n_loads_ = 0, n_base_inputs_ = 0;
  std::vector<int> input_load_;
  std::vector<double> amp_, amp_saved_, load_buf_;
  Table load_f_, load_tau_, load_tau_delta_;
  Table load_K_;  ///< the loads' geometric stiffness (/loads/K), if stored
  Vec lf_, dlf_, ltd_, dltd_;
  Mat lk_;  ///< Σ a_k K_k at the current θ (zero without /loads/K)
  double lt_ = 0.0, dlt_ = 0.0;
  /// The sums above at interval i, local coordinate t (slopes too when `slopes`).
  void load_terms(int i, double t, bool slopes);
  unsigned pending_ = 0, required_ = 0;
  // A free coordinate: its force elements, the α-acceleration of θ, and the
  // interpolated coefficients of the reduced equations with their θ-slopes.
  bool free_ = false;
  double a_theta_ = 0.0;
  /// The coefficients at θ of the general path; the fixed-size kernels read the same names from
  /// the packed table (FreePacked in simulator_free.cpp), so one template serves both.
  struct Coefficients {
    static constexpr bool curved = true;  ///< has second θ-derivatives (cubic interpolation)
    Mat M, K, G1, H, Kg1, Kg2, dM, dK, dG1, dH, dKg1, dKg2, d2Kg1;
    Vec g1, g2, m1, dg1, dg2, dm1, tol;
    Vec p11, p12, p22, dp12, dp22,
        d2p12;  ///< the prestress force and the θ-slopes that a free θ needs
    double m0 = 0, dm0 = 0, ddm0 = 0;
  } co_;
  MatE J_;
  VecE rE_, xE_;
  Eigen::PartialPivLU<MatE> luE_;
  // Work space, sized at construction.
  Mat Mr_, Kr_, G1r_, G1_prev_, Hr_, C_, Ke_, S_, Kg1r_, Kg2r_;
  Vec f_, tol_v_, r_, x_, g1r_, g2r_;
  Eigen::PartialPivLU<Mat> lu_;
  char message_[512] = "";
  std::vector<double> scratch_out_, scratch_psi_, scratch_y0_, scratch_y2_;

  bool locate(double theta, int* i, double* t);
  /// The state at t0 from θ, θ̇ and (an imposed coordinate) θ̈, at rest in the modes; a free
  /// coordinate's θ̈ comes from the equations (theta_ddot is not used).
  gmp_status reset(double t0, double theta, double theta_dot, double theta_ddot);
  /// out[n_rows] = rows(θ) δ at the current θ, rows interpolated into `scratch` (no allocation).
  void back_transform(const Table& rows, std::vector<double>& scratch, int n_rows, double* out);
  void evaluate(int i, double t, double theta_dot, double theta_ddot);
  /// The residual of the θ equation at the current state: the drive torque of an imposed θ.
  double theta_equation(int i, double t);
  /// The same from the packed table (the fixed-size kernels, N = nδ).
  template <int N>
  double theta_equation_packed(int i, double t);
  /// co_ at interval i, local coordinate t (slopes too when `slopes`).
  void coefficients(int i, double t, bool slopes);
  /// The reduced model's mechanical energy at the current state (the Jacobi integral of its
  /// Lagrangian, conserved when nothing drives it), from co_ with slopes.
  double energy() const;
  /// The left-hand side of the θ equation from co_ at (θ̇, θ̈, δ, δ̇, δ̈), without the forces.
  double theta_lhs(double thd, double thdd, const Vec& d, const Vec& v, const Vec& acc) const;
  gmp_status reset_free(double t0, double theta, double theta_dot);
  /// The step of a free coordinate: N = Eigen::Dynamic on the per-quantity tables, N = nδ ≤ 4 on
  /// the packed one.
  template <int N>
  gmp_status step_free();
  /// G1_prev_ ← G1 at the current cell (a step of fixed iterations ends without evaluating it).
  template <int N>
  void g1_at_cell();
  // The fixed-size kernels: nδ ≤ 4 with linear interpolation, from one packed table per point,
  // [M K G1 H Kg1 Kg2 (nδ² each, column-major) g1 g2 tol p11 p12 p22 m1 (nδ each) m0 dm0], then
  // with the modal prestress K3 K4 (nδ³ + nδ⁴).
  bool fixed_size_possible_ = false, fixed_size_ = false;
  Table packed_;
  std::vector<double> packed_buffer_;
  template <int N>
  gmp_status step_fixed();
  /// f(std::integral_constant<int, N>{}) with N = nδ ∈ {1, …, 4}: the fixed-size kernels' dispatch.
  template <class F>
  decltype(auto) with_fixed_size(F&& f) const {
    switch (nd_) {
      case 1:
        return f(std::integral_constant<int, 1>{});
      case 2:
        return f(std::integral_constant<int, 2>{});
      case 3:
        return f(std::integral_constant<int, 3>{});
      default:
        return f(std::integral_constant<int, 4>{});
    }
  }
  gmp_status fail(gmp_status s, const char* format, double value);
  /// GMP_ERR_RANGE: "CALL: NAME = θ lies outside the database's grid [lo, hi] at t = T s" (t < 0:
  /// without the time).
  gmp_status outside_grid(const char* call, double theta, double t);
  /// GMP_ERR_ARGUMENT with "CALL: NAME = VALUE is not a finite number".
  gmp_status fail_input(const char* call, const char* name, double value);

  // The modal prestress ([reduction] prestress = "modal"): the potential's cubic and quartic terms
  // in δ, from /reduced/K3 and K4 (one table of nδ³ + nδ⁴ per point for the general path; the
  // fixed-size kernels read them from the packed table).
  bool modal_ = false;
  Table K34_;
  std::vector<double> k34_,
      dk34_;  ///< K34_ at θ and its θ-slope (evaluate, coefficients): modal_prestress_terms
};

}  // namespace gmp::rt
