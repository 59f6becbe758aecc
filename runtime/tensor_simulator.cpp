#include "runtime/tensor_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <utility>

#include "common/database_schema.hpp"
#include "runtime/linear_step.hpp"

namespace gmp::rt {

namespace {
/// The database stores each nδ × nδ square row-major; the kernels read them column-major (a
/// matrix-vector product then adds whole columns): in each point's row of a gathered table, the
/// `count` squares from column `first` on of each (first, count), transposed in place.
std::vector<double> column_major(std::vector<double> t, int width, int nd,
                                 std::initializer_list<std::pair<int, int>> squares) {
  const size_t points = t.size() / static_cast<size_t>(width);
  for (size_t p = 0; p < points; ++p)
    for (const auto& [first, count] : squares)
      for (int k = 0; k < count; ++k) {
        double* q = t.data() + p * width + first + static_cast<size_t>(k) * nd * nd;
        for (int i = 0; i < nd; ++i)
          for (int j = i + 1; j < nd; ++j) std::swap(q[i * nd + j], q[j * nd + i]);
      }
  return t;
}
constexpr double kEpsilonForce =
    1e-8;  // ε of paper Eq. 25 [N], projected as in Eq. 27 (as simulator.cpp)
}  // namespace

TensorSimulator::TensorSimulator(Database db, gmp_interpolation interpolation)
    : db_(std::move(db)), s_(db_.n_coordinates), nd_(db_.n_modes) {
  kind_ = interpolation;
  const std::string where = db_.path + ": ";
  if (s_ < 1 || static_cast<int>(db_.axes.size()) != s_)
    throw Failure(GMP_ERR_FORMAT, where + "the coordinates are not described by their axes");
  for (int i = 0; i < s_; ++i) {
    const CoordinateAxis& x = db_.axes[i];
    free_[i] = !x.imposed;
    law_[i] = x.law;
    any_free_ = any_free_ || free_[i];
    axis_of_[i] = x.invariant ? -1 : static_cast<int>(gridded_.size());
    if (x.invariant) {
      if (invariant_ >= 0)
        throw Failure(GMP_ERR_FORMAT, where + "more than one invariant coordinate");
      invariant_ = i;
    } else {
      gridded_.push_back(i);
    }
  }
  if (gridded_.empty())
    throw Failure(GMP_ERR_FORMAT, where + "every coordinate is invariant: no grid");
  pairs_ = s_ * (s_ + 1) / 2;
  // One coordinate needs no m2: it enters the θ equation as m2_k;jm − m2_j;km, zero for s = 1.
  if (s_ == 1 && db_.m2.empty()) db_.m2.assign(static_cast<size_t>(db_.n_points) * nd_, 0.0);
  if (any_free_ && db_.m2.empty())
    throw Failure(GMP_ERR_FORMAT,
                  where + "a coordinate is free, and the database has no " + db::kM2 +
                      " (the θ equations of several coordinates, database version 2.3): rebuild it "
                      "with this gmp-build");
  n_loads_ = static_cast<int>(db_.load_names.size());
  const Interpolation kind =
      interpolation == GMP_INTERP_CUBIC ? Interpolation::cubic : Interpolation::linear;
  h_ = db_.step;
  rho_inf_ = db_.rho_inf;
  c_ = GeneralizedAlpha::from_rho_inf(rho_inf_);
  st_ = AlphaStep::of(c_, h_);

  // 1. The grid of the gridded axes, and each point's slice (its invariant sample) and place in it.
  lay_out_grid();
  const int N = db_.n_points, no = db_.n_out;

  // 2. The step's table at the middle sample (the invariant tables), with the tolerance of paper
  //    Eq. 27 per mode: ε Σ_k |Ψ_kj|, or ε without Ψ.
  const int nd2 = nd_ * nd_;
  std::vector<double> tol(static_cast<size_t>(N) * nd_, kEpsilonForce);
  for (size_t k = 0; k < db_.psi_l1.size(); ++k) tol[k] = kEpsilonForce * db_.psi_l1[k];
  step_width_ =
      2 * nd2 + s_ * nd2 + s_ * s_ * nd2 + s_ * nd_ + pairs_ * nd_ + nd_ + (s_ + pairs_) * nd2;
  o_K_ = nd2, o_G1_ = 2 * nd2, o_H_ = o_G1_ + s_ * nd2, o_g1_ = o_H_ + s_ * s_ * nd2,
  o_g2_ = o_g1_ + s_ * nd_;
  o_Kg1_ = o_g2_ + pairs_ * nd_ + nd_, o_Kg2_ = o_Kg1_ + s_ * nd2;
  const int middle = invariant_ >= 0 ? 1 : 0;
  step_table_ =
      TensorTable(*grid_,
                  column_major(gather(middle, step_width_,
                                      {{&db_.M, nd2},
                                       {&db_.K, nd2},
                                       {&db_.G1, s_ * nd2},
                                       {&db_.H, s_ * s_ * nd2},
                                       {&db_.g1, s_ * nd_},
                                       {&db_.g2, pairs_ * nd_},
                                       {&tol, nd_},
                                       {&db_.Kg1, s_ * nd2},
                                       {&db_.Kg2, pairs_ * nd2}}),
                               step_width_, nd_, {{0, 2 + s_ + s_ * s_}, {o_Kg1_, s_ + pairs_}}),
                  step_width_, kind);
  for (const std::vector<double>* v : {&db_.Kg1, &db_.Kg2})
    for (double x : *v) stiffening_ = stiffening_ || x != 0.0;
  layout_.stiffening = stiffening_;  // Kg1, Kg2 not all zero
  for (double x : db_.prestress_force) prestress_force_ = prestress_force_ || x != 0.0;
  // One free coordinate with stress stiffening: the one-coordinate engine keeps θ̈ Kg1, the
  // prestress force's θ̇⁴ p22 and the stiffening's share of the θ equation; this one leaves them
  // out for free coordinates (docs/theory.md, "One core"). Until one model is chosen, it refuses.
  if (s_ == 1 && any_free_ && (stiffening_ || prestress_force_))
    throw Failure(GMP_ERR_FORMAT,
                  where +
                      "stress stiffening with a free coordinate: for one coordinate, the "
                      "one-coordinate engine steps it");
  if (prestress_force_) {  // one coordinate's table: [N × 3 × nδ]
    if (s_ > 1 || any_free_)
      throw Failure(GMP_ERR_FORMAT,
                    where + "a prestress force (" + db::kPrestressForce +
                        ") is for one imposed coordinate: the one-coordinate engine steps it");
    force_table_ = TensorTable(*grid_, db_.prestress_force, 3 * nd_, kind);
    force_buf_.assign(3 * static_cast<size_t>(nd_), 0.0);
    stiffening_ = true;
  }
  modal_ = !db_.K3.empty();
  if (modal_) {  // K3 then K4 per point (both symmetric: either storage order reads the same)
    const int n3 = nd2 * nd_, n4 = nd2 * nd2;
    k34_table_ =
        TensorTable(*grid_, gather(middle, n3 + n4, {{&db_.K3, n3}, {&db_.K4, n4}}), n3 + n4, kind);
  }
  theta_equations_ = !db_.m2.empty();
  if (theta_equations_) {  // the rigid inertia's tables, for the θ equations
    free_width_ = s_ * s_ + s_ * s_ * s_ + s_ * s_ * nd_ + s_ * pairs_ * nd_;
    free_table_ = TensorTable(*grid_,
                              gather(middle, free_width_,
                                     {{&db_.m0, s_ * s_},
                                      {&db_.dm0, s_ * s_ * s_},
                                      {&db_.m1, s_ * s_ * nd_},
                                      {&db_.m2, s_ * pairs_ * nd_}}),
                              free_width_, kind);
  }

  // 3. Per slice the loads, the outputs (y0, Y, Y2) and the modes.
  const int y2 = db_.Y2.empty() ? 0 : no * nd2;
  // The loads: Ψᵀ f_k, their stiffness K_k, and for free coordinates their generalized forces on θ.
  o_loadK_ = n_loads_ * nd_;
  o_tau_ = o_loadK_ + (db_.load_K.empty() ? 0 : n_loads_ * nd2);
  o_taud_ = o_tau_ + (theta_equations_ ? s_ * n_loads_ : 0);
  load_width_ = o_taud_ + (theta_equations_ ? s_ * n_loads_ * nd_ : 0);
  output_width_ = no + no * nd_ + y2;
  // Each table takes over its gathered slice (and keeps a pointer to grid_).
  load_tables_.reserve(slices_), output_tables_.reserve(slices_);
  for (int k = 0; k < slices_; ++k) {
    if (n_loads_ > 0) {
      std::vector<std::pair<const std::vector<double>*, int>> lp{{&db_.load_f, n_loads_ * nd_}};
      if (!db_.load_K.empty()) lp.emplace_back(&db_.load_K, n_loads_ * nd2);
      if (theta_equations_)
        lp.emplace_back(&db_.load_tau, s_ * n_loads_),
            lp.emplace_back(&db_.load_tau_delta, s_ * n_loads_ * nd_);
      load_tables_.emplace_back(*grid_,
                                column_major(gather(k, load_width_, lp), load_width_, nd_,
                                             {{o_loadK_, db_.load_K.empty() ? 0 : n_loads_}}),
                                load_width_, kind);
    }
    std::vector<std::pair<const std::vector<double>*, int>> parts{{&db_.y0, no},
                                                                  {&db_.output, no * nd_}};
    if (y2) parts.emplace_back(&db_.Y2, y2);
    output_tables_.emplace_back(*grid_, gather(k, output_width_, parts), output_width_, kind);
  }
  // One coordinate's rigid outputs y0 with their stored slopes dy0 (exact): Hermite, as the
  // one-coordinate engine interpolates them.
  if (s_ == 1 && !db_.dy0.empty()) y0_table_ = TensorTable(*grid_, db_.y0, db_.dy0, no);

  // 4. Outputs and inputs.
  name_outputs_and_inputs();
  // 5. Work space, and the step's kernels.
  size_work_space();
  lay_out_kernels();
}

/// Step 5 of the constructor: which terms the kernels read, and the kernels (fixed-size where
/// they apply).
void TensorSimulator::lay_out_kernels() {
  layout_.s = s_, layout_.nd = nd_, layout_.n_loads = n_loads_;
  layout_.load_K = !db_.load_K.empty();
  layout_.force = prestress_force_;
  layout_.modal = modal_;
  for (int i = 0; i < s_; ++i) layout_.acceleration_prestress[i] = !free_[i];
  imposed_step_width_ = layout_.stiffening ? step_width_ : o_Kg1_;
  imposed_load_width_ = std::max(o_tau_, 1);
  free_layout_.step = layout_;
  free_layout_.free = free_;
  free_layout_.o_loadK = o_loadK_, free_layout_.o_tau = o_tau_, free_layout_.o_taud = o_taud_;
  set_fixed_size(true);
}

/// Step 1 of the constructor: the grid of the gridded axes, the invariant coordinate's harmonic
/// weights, and each point's slice (its invariant sample) and place in the grid.
void TensorSimulator::lay_out_grid() {
  std::vector<TensorGrid::Axis> axes;
  for (int i : gridded_) {
    TensorGrid::Axis a;
    a.points = db_.axes[i].values;
    a.periodic = db_.axes[i].periodic;
    a.period = db_.axes[i].period;
    axes.push_back(std::move(a));
  }
  grid_ = std::make_unique<TensorGrid>(std::move(axes));
  slices_ = invariant_ >= 0 ? 3 : 1;
  if (invariant_ >= 0) {
    Eigen::Matrix3d V;
    for (int k = 0; k < 3; ++k) {
      const double phi = db_.axes[invariant_].values[k];
      V.col(k) << 1.0, std::cos(phi), std::sin(phi);
    }
    harmonic_inverse_ = V.inverse();
  }
  const int N = db_.n_points;
  std::vector<int>& slice = slice_;
  std::vector<int>& place = place_;
  slice.assign(N, 0), place.assign(N, 0);
  for (int p = 0; p < N; ++p) {
    int rest = p, g = 0, gstride = 1, k = 0;
    for (int i = s_ - 1; i >= 0; --i) {
      const int e = static_cast<int>(db_.axes[i].values.size()), digit = rest % e;
      rest /= e;
      if (i == invariant_) {
        k = digit;
      } else {
        g += digit * gstride;
        gstride *= e;
      }
    }
    slice[p] = k, place[p] = g;
  }
}

/// Step 4 of the constructor: each output's kind and coordinate, and the named inputs.
void TensorSimulator::name_outputs_and_inputs() {
  const int no = db_.n_out;
  for (int k = 0; k < no; ++k) {
    const std::string& dep = db_.output_depends[k];
    const std::string c = db_.output_coordinates.empty() ? "" : db_.output_coordinates[k];
    int ci = -1;
    for (int i = 0; i < s_; ++i)
      if (db_.axes[i].name == c) ci = i;
    output_coordinate_.push_back(ci);
    output_kind_.push_back(dep == "configuration"                ? OutputKind::configuration
                           : dep == "coordinate" && ci >= 0      ? OutputKind::coordinate
                           : dep == "coordinate_rate" && ci >= 0 ? OutputKind::coordinate_rate
                           : dep == "time"                       ? OutputKind::time
                           : dep == "energy"                     ? OutputKind::energy
                           : dep == "drive_torque" && ci >= 0 && !free_[ci] && theta_equations_
                               ? OutputKind::drive_torque
                               : OutputKind::unsupported);
  }
  for (int i = 0; i < s_; ++i) {
    in_at_[i] = static_cast<int>(input_names_.size());
    const std::vector<std::string> names =
        db::input_names(db_.axes[i].name, !free_[i], law_[i].servo);
    for (const std::string& name : names) input_names_.push_back(name);
    if (!free_[i])  // an imposed coordinate's 3 inputs anew before each step; a free one's held
      for (int k = 0; k < 3; ++k) required_ |= 1u << (in_at_[i] + k);
  }
  coordinate_inputs_ = static_cast<int>(input_names_.size());
  amp_.assign(n_loads_, 0.0);
  for (int k = 0; k < n_loads_; ++k) {
    if (db_.load_constant[k]) {
      amp_[k] = 1.0;
    } else {
      input_names_.push_back(db_.load_names[k]);
      input_load_.push_back(k);
    }
  }
  in_.assign(input_names_.size(), 0.0);
  amp_saved_ = amp_;
}

/// Step 5 of the constructor: everything the step touches is sized here.
void TensorSimulator::size_work_space() {
  buf_.assign(step_width_, 0.0);
  load_buf_.assign(std::max(load_width_, 1), 0.0);
  out_buf_.assign(output_width_, 0.0);
  slice_buf_.assign(std::max(load_buf_.size(), out_buf_.size()), 0.0);
  for (Mat* m : {&Mr_, &Kr_}) m->setZero(nd_, nd_);
  for (int i = 0; i < kMaxAxes; ++i) G1_[i].setZero(nd_, nd_), G1_prev_[i].setZero(nd_, nd_);
  for (Vec* v : {&f_, &d_, &v_, &acc_, &a_}) v->setZero(nd_);
  lu_ = Eigen::PartialPivLU<Mat>(nd_);
  if (modal_) k34_.assign(k34_table_.size(), 0.0);
  if (theta_equations_) {
    fbuf_.assign(free_width_, 0.0);
    for (int a = 0; a < s_; ++a) {  // an invariant coordinate's slopes of the step tables stay 0
      if (modal_) dk34_[a].assign(k34_table_.size(), 0.0);
      dstep_[a].assign(step_width_, 0.0);
      dfree_[a].assign(free_width_, 0.0);
      dload_[a].assign(std::max(load_width_, 1), 0.0);
    }
    rE_.setZero(s_ + nd_);
    xE_.setZero(s_ + nd_);
  }
}

void TensorSimulator::set_message(const char* m) {
  std::snprintf(message_, sizeof message_, "%s", m);
}

gmp_status TensorSimulator::outside_grid(const char* call, const double* th, double t) {
  for (int i = 0; i < s_; ++i) {
    double lo = 0.0, hi = 0.0;
    coordinate_range(i, &lo, &hi);
    if (db_.axes[i].periodic || (th[i] >= lo && th[i] <= hi)) continue;
    std::snprintf(message_, sizeof message_,
                  "%s: %s = %.17g lies outside the database's grid [%.10g, %.10g] at t = %.10g s",
                  call, db_.axes[i].name.c_str(), th[i], lo, hi, t);
    return GMP_ERR_RANGE;
  }
  std::snprintf(message_, sizeof message_,
                "%s: the coordinates lie outside the database's grid at t = %.10g s", call, t);
  return GMP_ERR_RANGE;
}

gmp_status TensorSimulator::fail(gmp_status s, const char* format, double value) {
  std::snprintf(message_, sizeof message_, format, value);
  return s;
}

void TensorSimulator::coordinates(double* theta, double* theta_dot) const {
  for (int i = 0; i < s_; ++i) theta[i] = th_[i], theta_dot[i] = thd_[i];
}

void TensorSimulator::coordinate_range(int i, double* lo, double* hi) const {
  const CoordinateAxis& x = db_.axes.at(i);
  if (x.invariant) {
    *lo = -HUGE_VAL, *hi = HUGE_VAL;
  } else {
    *lo = x.values.front();
    *hi = x.periodic ? x.values.front() + x.period : x.values.back();
  }
}

bool TensorSimulator::locate(const double* th, TensorCell* cell, double* w) const {
  double g[kMaxAxes];
  for (size_t a = 0; a < gridded_.size(); ++a) g[a] = th[gridded_[a]];
  if (!grid_->locate(g, cell)) return false;
  if (invariant_ >= 0) {
    const Eigen::Vector3d b(1.0, std::cos(th[invariant_]), std::sin(th[invariant_]));
    Eigen::Map<Eigen::Vector3d> weights(w);
    weights.noalias() = harmonic_inverse_ * b;
  } else {
    w[0] = 1.0;
  }
  return true;
}

void TensorSimulator::combine(const std::vector<TensorTable>& tabs, const TensorCell& cell,
                              const double* w, double* out, std::vector<double>& scratch) {
  const int width = tabs[0].size();
  if (slices_ == 1) {
    tabs[0].value(cell, out);
    return;
  }
  std::fill_n(out, width, 0.0);
  for (int k = 0; k < slices_; ++k) {
    tabs[k].value(cell, scratch.data());
    for (int j = 0; j < width; ++j) out[j] += w[k] * scratch[j];
  }
}

void TensorSimulator::interpolate(const TensorCell& cell, const double* w) {
  step_table_.value(cell, buf_.data());
  if (modal_) k34_table_.value(cell, k34_.data());
  if (prestress_force_) force_table_.value(cell, force_buf_.data());
  if (n_loads_ > 0) combine(load_tables_, cell, w, load_buf_.data(), slice_buf_);
}

StepTerms TensorSimulator::step_terms(const double* thd, const double* thdd) const {
  StepTerms at;
  at.row = buf_.data();
  at.thd = thd, at.thdd = thdd;
  if (n_loads_ > 0) at.loads = load_buf_.data(), at.amp = amp_.data();
  if (prestress_force_) at.force = force_buf_.data();
  if (modal_) at.k34 = k34_.data();
  return at;
}

void TensorSimulator::keep_G1() {
  const ModeSpace<Eigen::Dynamic> ms{nd_};
  for (int i = 0; i < s_; ++i) G1_prev_[i] = ms.square(buf_.data() + o_G1_ + i * nd_ * nd_);
}

void TensorSimulator::evaluate(const TensorCell& cell, const double* w, const double* thd,
                               const double* thdd) {
  interpolate(cell, w);
  const StepTerms at = step_terms(thd, thdd);
  const ModeSpace<Eigen::Dynamic> ms{nd_};
  ModeSpace<Eigen::Dynamic>::M Mr, C, Ke;
  Vec f, tol;
  assemble_equations<Eigen::Dynamic, 0>(ms, layout_, at, st_.inv_h, G1_prev_, Mr, C, Ke, f, tol);
  Mr_ = Mr, f_ = f;  // what the reset and the energy read (C, Ke and the tolerance: the kernels')
  Kr_ = ms.square(buf_.data() + o_K_);
  for (int i = 0; i < s_; ++i) G1_[i] = ms.square(buf_.data() + o_G1_ + i * nd_ * nd_);
}

gmp_status TensorSimulator::set_input(int k, double value) {
  if (k < 0 || k >= static_cast<int>(input_names_.size()))
    return fail(GMP_ERR_ARGUMENT,
                "gmp_set_input: no input %g (see gmp_n_inputs and gmp_input_index)", k);
  if (!std::isfinite(value)) {
    std::snprintf(message_, sizeof message_, "gmp_set_input: %s = %g is not a finite number",
                  input_names_[k].c_str(), value);
    return GMP_ERR_ARGUMENT;
  }
  if (k >= coordinate_inputs_) {
    amp_[input_load_[k - coordinate_inputs_]] = value;
    return GMP_OK;
  }
  in_[k] = value;
  pending_ |= 1u << k;
  return GMP_OK;
}

gmp_status TensorSimulator::reset_from_inputs(double t0) {
  if (!std::isfinite(t0))
    return fail(GMP_ERR_ARGUMENT, "gmp_reset_inputs: t0 = %g is not a finite number", t0);
  if (any_free_)
    return fail(GMP_ERR_STATE,
                "gmp_reset_inputs: a coordinate is free: give its initial state with "
                "gmp_reset_coordinates (t0 = %g s)",
                t0);
  if ((pending_ & required_) != required_)
    return fail(GMP_ERR_STATE,
                "gmp_reset_inputs: not every coordinate's inputs are set (t0 = %g s)", t0);
  double th[kMaxAxes] = {}, thd[kMaxAxes] = {}, thdd[kMaxAxes] = {}, w[3] = {};
  for (int i = 0; i < s_; ++i)
    th[i] = in_[in_at_[i]], thd[i] = in_[in_at_[i] + 1], thdd[i] = in_[in_at_[i] + 2];
  TensorCell cell;
  if (!locate(th, &cell, w)) return outside_grid("gmp_reset_inputs", th, t0);
  interpolate(cell, w);
  keep_G1();
  evaluate(cell, w, thd, thdd);  // with G1_prev = G1: no rate term at the start
  t0_ = t_ = t0;
  steps_ = 0;
  for (int i = 0; i < s_; ++i) th_[i] = th[i], thd_[i] = thd[i], thdd_[i] = thdd[i];
  d_.setZero();
  v_.setZero();
  lu_.compute(Mr_);
  acc_ = lu_.solve(f_);  // Mr δ̈0 = f (δ = δ̇ = 0)
  a_ = acc_;
  started_ = true;
  pending_ = 0;
  message_[0] = '\0';
  return GMP_OK;
}

gmp_status TensorSimulator::step() {
  if (!started_)
    return fail(GMP_ERR_STATE,
                any_free_ ? "gmp_step: call gmp_reset_coordinates first (t = %g)"
                          : "gmp_step: call gmp_reset_inputs first (t = %g)",
                t_);
  if ((pending_ & required_) != required_)
    return fail(GMP_ERR_STATE,
                "gmp_step: not every coordinate's input is set for the step after t = %g s", t_);
  return any_free_ ? step_free() : step_imposed();
}

/// Every coordinate imposed: their inputs at t_{n+1}, the tables there, and the kernel's step.
gmp_status TensorSimulator::step_imposed() {
  double th[kMaxAxes] = {}, thd[kMaxAxes] = {}, thdd[kMaxAxes] = {}, w[3] = {};
  for (int i = 0; i < s_; ++i)
    th[i] = in_[in_at_[i]], thd[i] = in_[in_at_[i] + 1], thdd[i] = in_[in_at_[i] + 2];
  TensorCell cell;
  if (!locate(th, &cell, w)) return outside_grid("gmp_step", th, t_ + h_);
  step_table_.value(cell, buf_.data(), imposed_step_width_);
  ImposedTerms at;
  at.row = buf_.data();
  at.thd = thd, at.thdd = thdd;
  if (n_loads_ > 0) {
    if (slices_ == 1)
      load_tables_[0].value(cell, load_buf_.data(), imposed_load_width_);
    else
      combine(load_tables_, cell, w, load_buf_.data(), slice_buf_);
    at.loads = load_buf_.data();
    at.amp = amp_.data();
  }
  if (prestress_force_) {
    force_table_.value(cell, force_buf_.data());
    at.force = force_buf_.data();
  }
  if (modal_) {
    k34_table_.value(cell, k34_.data());
    at.k34 = k34_.data();
  }
  ModalState x{d_, v_, acc_, a_, G1_prev_};
  if (!imposed_kernel_->step(at, st_, fixed_iterations_, x, &last_iterations_))
    return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                t_ + h_);
  t_ = t0_ + static_cast<double>(++steps_) * h_;
  for (int i = 0; i < s_; ++i) th_[i] = th[i], thd_[i] = thd[i], thdd_[i] = thdd[i];
  pending_ = 0;
  return GMP_OK;
}

void TensorSimulator::set_fixed_size(bool on) {
  if (!any_free_) imposed_kernel_ = make_imposed_kernel(layout_, on);
  if (theta_equations_) free_kernel_ = make_free_kernel(free_layout_, on);
}

gmp_status TensorSimulator::step_io(const double* inputs, double* out) {
  const int n = static_cast<int>(input_names_.size());
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(inputs[k])) {
      std::snprintf(message_, sizeof message_, "gmp_step_io: %s = %g is not a finite number",
                    input_names_[k].c_str(), inputs[k]);
      return GMP_ERR_ARGUMENT;
    }
  double saved_in[3 * kMaxAxes];
  std::copy_n(in_.data(), coordinate_inputs_, saved_in);
  std::copy(amp_.begin(), amp_.end(), amp_saved_.begin());
  const unsigned saved_pending = pending_;
  for (int k = 0; k < n; ++k) set_input(k, inputs[k]);
  const gmp_status s = step();
  if (s != GMP_OK) {  // a failed step leaves the inputs as they were
    std::copy_n(saved_in, coordinate_inputs_, in_.data());
    std::copy(amp_saved_.begin(), amp_saved_.end(), amp_.begin());
    pending_ = saved_pending;
    return s;
  }
  outputs(out);
  return GMP_OK;
}

gmp_status TensorSimulator::set_integrator(double h, double rho_inf) {
  if (!(std::isfinite(h) && h > 0.0))
    return fail(GMP_ERR_ARGUMENT, "gmp_set_integrator: h = %g s is not a positive number", h);
  if (!(rho_inf >= 0.0 && rho_inf <= 1.0))
    return fail(GMP_ERR_ARGUMENT, "gmp_set_integrator: rho_inf = %g lies outside [0, 1]", rho_inf);
  h_ = h;
  rho_inf_ = rho_inf;
  c_ = GeneralizedAlpha::from_rho_inf(rho_inf_);
  st_ = AlphaStep::of(c_, h_);
  started_ = false;
  return GMP_OK;
}

gmp_status TensorSimulator::set_force_gradient(int i, double k, double c) {
  if (i < 0 || i >= s_ || !free_[i])
    return fail(GMP_ERR_ARGUMENT,
                "gmp_set_force_gradient: coordinate %g is not a free coordinate of the database",
                i);
  if (!(k >= 0.0 && c >= 0.0 && std::isfinite(k) && std::isfinite(c)))
    return fail(
        GMP_ERR_ARGUMENT,
        "gmp_set_force_gradient: the stiffness and damping must be finite and >= 0 (k = %g)", k);
  host_k_[i] = k, host_c_[i] = c;
  return GMP_OK;
}

gmp_status TensorSimulator::set_fixed_iterations(int n) {
  if (n < 0 || n > 50)
    return fail(GMP_ERR_ARGUMENT, "gmp_set_fixed_iterations: n = %g outside [0, 50]", n);
  fixed_iterations_ = n;
  return GMP_OK;
}

void TensorSimulator::outputs(double* out) {
  const int no = db_.n_out, nd = nd_;
  TensorCell cell;
  double w[3];
  if (!locate(th_.data(), &cell, w)) {  // cannot happen after a step, which located θ
    std::fill_n(out, no, std::nan(""));
    return;
  }
  combine(output_tables_, cell, w, out_buf_.data(), slice_buf_);
  if (y0_table_.size() > 0) y0_table_.value(cell, out_buf_.data());  // y0 first in the buffer
  const double* y0 = out_buf_.data();
  const double* Y = y0 + no;
  const double* Y2 = db_.Y2.empty() ? nullptr : Y + no * nd;
  // The drive torques: every θ equation's residual at the state, once (the tables at θ and their
  // slopes; the outputs' tables are read above, the step's are read again).
  if (std::find(output_kind_.begin(), output_kind_.end(), OutputKind::drive_torque) !=
      output_kind_.end()) {
    double dw[3] = {};
    weight_slope(th_.data(), dw);
    interpolate(cell, w);
    free_table_.value(cell, fbuf_.data());
    slopes(cell, w, dw);
    free_equations(th_.data(), thd_.data(), thdd_.data(), d_, v_, acc_, false, st_.beta_p,
                   st_.gamma_p, 1.0, true);
  }
  for (int k = 0; k < no; ++k) {
    switch (output_kind_[k]) {
      case OutputKind::configuration: {
        double y = y0[k];
        for (int j = 0; j < nd; ++j) y += Y[k * nd + j] * d_(j);
        if (Y2)
          for (int i = 0; i < nd; ++i)
            for (int j = 0; j < nd; ++j) y += 0.5 * d_(i) * Y2[(k * nd + i) * nd + j] * d_(j);
        out[k] = y;
        break;
      }
      case OutputKind::coordinate:
        out[k] = th_[output_coordinate_[k]];
        break;
      case OutputKind::coordinate_rate:
        out[k] = thd_[output_coordinate_[k]];
        break;
      case OutputKind::time:
        out[k] = t_;
        break;
      case OutputKind::energy:
        out[k] = energy();
        break;
      case OutputKind::drive_torque:
        out[k] = rE_(output_coordinate_[k]);
        break;
      case OutputKind::unsupported:
        out[k] = std::nan("");
        break;
    }
  }
}

std::vector<double> TensorSimulator::gather(
    int k, int width, const std::vector<std::pair<const std::vector<double>*, int>>& parts) const {
  std::vector<double> out(grid_->points() * static_cast<size_t>(width));
  for (int p = 0; p < db_.n_points; ++p) {
    if (slice_[p] != k) continue;
    double* o = out.data() + static_cast<size_t>(place_[p]) * width;
    for (const auto& [v, w] : parts) {
      std::copy_n(v->data() + static_cast<size_t>(p) * w, w, o);
      o += w;
    }
  }
  return out;
}

void TensorSimulator::load_dofs() {
  if (has_psi()) return;
  const std::vector<double> psi = read_psi(db_);
  const int width = db_.n_dof * nd_;
  const Interpolation kind =
      kind_ == GMP_INTERP_CUBIC ? Interpolation::cubic : Interpolation::linear;
  std::vector<TensorTable> tables;
  tables.reserve(slices_);
  for (int k = 0; k < slices_; ++k)
    tables.emplace_back(*grid_, gather(k, width, {{&psi, width}}), width, kind);
  psi_buf_.assign(static_cast<size_t>(width), 0.0);
  psi_tables_ = std::move(tables);
}

void TensorSimulator::dofs(double* q) {
  const int n = db_.n_dof;
  TensorCell cell;
  double w[3];
  if (!has_psi() || !locate(th_.data(), &cell, w)) {
    std::fill_n(q, n, std::nan(""));
    return;
  }
  // Each slice's modes at θ times δ, summed with the invariant coordinate's weights.
  std::fill_n(q, n, 0.0);
  for (int k = 0; k < slices_; ++k) {
    psi_tables_[k].value(cell, psi_buf_.data());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        P(psi_buf_.data(), n, nd_);
    Eigen::Map<Eigen::VectorXd>(q, n).noalias() += (slices_ == 1 ? 1.0 : w[k]) * (P * d_);
  }
}

}  // namespace gmp::rt
