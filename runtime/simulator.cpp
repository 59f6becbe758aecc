#include "runtime/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "runtime/linear_step.hpp"

namespace gmp::rt {

namespace {
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, GMP_MAX_MODES,
                             GMP_MAX_MODES>;
constexpr double kEpsilonForce = 1e-8;  // ε of paper Eq. 25 [N], projected as in Eq. 27
}  // namespace

namespace {
/// A periodic grid closes with its first point one period on; per-point data of `stride` values
/// get their first point's copy appended.
std::vector<double> closed(const std::vector<double>& v, size_t stride, bool periodic) {
  std::vector<double> out = v;
  if (periodic) out.insert(out.end(), v.begin(), v.begin() + static_cast<long>(stride));
  return out;
}
std::vector<double> closed_grid(const Database& db) {
  std::vector<double> x = db.theta;
  if (db.periodic) x.push_back(db.theta.front() + db.period);
  return x;
}
}  // namespace

Simulator::Simulator(Database db, gmp_interpolation interpolation)
    : db_(std::move(db)), grid_(closed_grid(db_)), kind_(interpolation), nd_(db_.n_modes) {
  if (db_.n_coordinates != 1)
    throw Failure(
        GMP_ERR_FORMAT,
        db_.path + ": " + std::to_string(db_.n_coordinates) +
            " rigid coordinates: the one-coordinate engine cannot step it (TensorSimulator can)");
  const Interpolation kind =
      interpolation == GMP_INTERP_CUBIC ? Interpolation::cubic : Interpolation::linear;
  h_ = db_.step;
  rho_inf_ = db_.rho_inf;
  c_ = GeneralizedAlpha::from_rho_inf(rho_inf_);
  set_recurrence();
  inv_period_ = db_.periodic ? 1.0 / db_.period : 0.0;

  const int nd = nd_, N = db_.n_points, no = db_.n_out;
  const bool per = db_.periodic;
  auto table = [&](const std::vector<double>& v, int stride, Interpolation k) {
    return Table(grid_, closed(v, stride, per), stride, k, per);
  };
  M_ = table(db_.M, nd * nd, kind);
  K_ = table(db_.K, nd * nd, kind);
  // G1 and H jump where the slider crosses an element node (Ψ,θ does), so a smooth interpolant
  // would only ring there: both options interpolate them linearly, and dG1/dθ of the linear
  // interpolant carries the jump as a finite impulse over one interval.
  G1_ = table(db_.G1, nd * nd, Interpolation::linear);
  H_ = table(db_.H, nd * nd, Interpolation::linear);
  out_ = table(db_.output, no * nd, kind);
  g1_ = table(db_.g1, nd, kind);
  g2_ = table(db_.g2, nd, kind);
  // The outputs' rigid part: with its exact θ-slope (gmp-build writes it), cubic Hermite for both
  // options, fourth order (linear interpolation of y0 was the largest error of x_B on the crank).
  y0_ = db_.dy0.empty() ? table(db_.y0, no, kind)
                        : Table(grid_, closed(db_.y0, no, per), closed(db_.dy0, no, per), no);
  // The outputs' second order in δ (optional): ½ δᵀ Y2_k δ.
  if (!db_.Y2.empty()) y2_ = table(db_.Y2, no * nd * nd, kind);
  output_kind_.assign(no, OutputKind::configuration);
  for (int k = 0; k < no; ++k) {
    const std::string& dep = db_.output_depends[k];
    output_kind_[k] = dep == "coordinate"        ? OutputKind::coordinate
                      : dep == "coordinate_rate" ? OutputKind::coordinate_rate
                      : dep == "drive_torque"    ? OutputKind::drive_torque
                      : dep == "time"            ? OutputKind::time
                      : dep == "energy"          ? OutputKind::energy
                                                 : OutputKind::configuration;
  }
  m0_ = table(db_.m0, 1, kind);
  dm0_ = table(db_.dm0, 1, kind);
  m1_ = table(db_.m1, nd, kind);
  Kg1_ = table(db_.Kg1, nd * nd, kind);
  Kg2_ = table(db_.Kg2, nd * nd, kind);
  // A free coordinate keeps the prestress force's θ̇⁴ p22 alone: θ̈² p11 and θ̈θ̇² p12, forces in
  // its own acceleration, feed θ̈ back through the mass coupling and make the step unstable
  // (docs/validation.md, "A free coordinate").
  if (!db_.imposed)
    for (size_t p = 0; p < static_cast<size_t>(N); ++p)
      std::fill_n(db_.prestress_force.begin() + static_cast<long>(p * 3 * nd), 2 * nd, 0.0);
  P_ = table(db_.prestress_force, 3 * nd, kind);
  modal_ = !db_.K3.empty();
  if (modal_) {  // K3 then K4 per point
    const size_t n3 = static_cast<size_t>(nd) * nd * nd, n4 = n3 * nd;
    std::vector<double> k34(static_cast<size_t>(N) * (n3 + n4));
    for (size_t p = 0; p < static_cast<size_t>(N); ++p) {
      std::copy_n(db_.K3.begin() + static_cast<long>(p * n3), n3,
                  k34.begin() + static_cast<long>(p * (n3 + n4)));
      std::copy_n(db_.K4.begin() + static_cast<long>(p * n4), n4,
                  k34.begin() + static_cast<long>(p * (n3 + n4) + n3));
    }
    K34_ = table(k34, static_cast<int>(n3 + n4), kind);
    k34_.assign(n3 + n4, 0.0);
    dk34_.assign(n3 + n4, 0.0);
  }
  for (const std::vector<double>* v : {&db_.Kg1, &db_.Kg2, &db_.prestress_force})
    for (double x : *v) stiffening_ = stiffening_ || x != 0.0;
  // The inputs (a free coordinate's own force elements are the database's, db_.law).
  free_ = !db_.imposed;
  input_names_ = db::input_names(db_.coordinate, !free_, db_.law.servo);
  required_ = free_ ? 0 : 0x7;
  n_base_inputs_ = static_cast<int>(input_names_.size());
  n_loads_ = static_cast<int>(db_.load_names.size());
  amp_.assign(n_loads_, 0.0);
  for (int k = 0; k < n_loads_; ++k) {
    if (db_.load_constant[k]) {
      amp_[k] = 1.0;
    } else {
      input_names_.push_back(db_.load_names[k]);
      input_load_.push_back(k);
    }
  }
  amp_saved_ = amp_;
  if (n_loads_ > 0) {
    load_f_ = table(db_.load_f, n_loads_ * nd, kind);
    load_tau_ = table(db_.load_tau, n_loads_, kind);
    load_tau_delta_ = table(db_.load_tau_delta, n_loads_ * nd, kind);
    load_buf_.assign(static_cast<size_t>(n_loads_) * nd * (db_.load_K.empty() ? 1 : nd), 0.0);
    if (!db_.load_K.empty()) {
      if (!db_.imposed)
        throw Failure(GMP_ERR_FORMAT,
                      db_.path +
                          ": load stiffening (/loads/K) with a free coordinate is not "
                          "supported yet (its theta equation needs the stiffness's slope)");
      load_K_ = table(db_.load_K, n_loads_ * nd * nd, kind);
    }
  }
  lk_.setZero(nd, nd);

  // Tolerance of paper Eq. 27 per mode: ε Σ_k |Ψ_kj| (ε on every DOF), or ε without Ψ.
  std::vector<double> tol(static_cast<size_t>(N) * nd, kEpsilonForce);
  for (size_t k = 0; k < db_.psi_l1.size(); ++k) tol[k] = kEpsilonForce * db_.psi_l1[k];
  tol_ = table(tol, nd, Interpolation::linear);

  // The packed table of the fixed-size kernels (nδ ≤ 4, linear: every quantity of the step then
  // interpolates alike), in the layout of simulator.hpp, the squares column-major (a fixed-size
  // matrix-vector product then adds whole columns; row-major, its dot products stored each
  // result in halves that the next load stalled on).
  // The loads keep their own tables (load_terms), which the kernels read too. The modal prestress's
  // K3 and K4 follow.
  fixed_size_possible_ = fixed_size_ = nd <= 4 && kind == Interpolation::linear;
  if (fixed_size_) pack_fixed_size_table(tol);
  size_work_space();
}

/// The packed table of the fixed-size kernels: per point every quantity of the step, in the
/// layout of simulator.hpp (`tol`: the Newton tolerance per mode).
void Simulator::pack_fixed_size_table(const std::vector<double>& tol) {
  const int nd = nd_, N = db_.n_points;
  const size_t nd2 = static_cast<size_t>(nd) * nd, n34 = modal_ ? nd2 * nd + nd2 * nd2 : 0,
               stride = 6 * nd2 + 7 * nd + 2 + n34;
  std::vector<double> packed(static_cast<size_t>(N) * stride);
  const std::vector<double>* squares[] = {&db_.M, &db_.K, &db_.G1, &db_.H, &db_.Kg1, &db_.Kg2};
  const std::vector<double>* vectors[] = {&db_.g1, &db_.g2, &tol, &db_.m1};
  const std::vector<double>* scalars[] = {&db_.m0, &db_.dm0};
  auto put = [](const std::vector<double>* from, size_t p, size_t n, double*& out) {
    std::copy(from->begin() + p * n, from->begin() + (p + 1) * n, out);
    out += n;
  };
  for (size_t p = 0; p < static_cast<size_t>(N); ++p) {
    double* out = &packed[p * stride];
    for (const std::vector<double>* m : squares) {  // column-major: the kernels' products vectorize
      put(m, p, nd2, out);
      Eigen::Map<Eigen::MatrixXd>(out - nd2, nd, nd).transposeInPlace();
    }
    for (const std::vector<double>* v : vectors) {
      put(v, p, nd, out);
      if (v == &tol)
        put(&db_.prestress_force, p, 3 * static_cast<size_t>(nd), out);  // p11 p12 p22 after tol
    }
    for (const std::vector<double>* v : scalars) put(v, p, 1, out);
    if (modal_) {  // K3 then K4, symmetric: any storage order
      put(&db_.K3, p, nd2 * nd, out);
      put(&db_.K4, p, nd2 * nd2, out);
    }
  }
  packed_ = Table(grid_, closed(packed, stride, db_.periodic), static_cast<int>(stride),
                  Interpolation::linear, db_.periodic);
  packed_buffer_.assign(stride, 0.0);
}

/// Work space: everything the step touches is sized here.
void Simulator::size_work_space() {
  const int nd = nd_, no = db_.n_out;
  for (Mat* m : {&Mr_, &Kr_, &G1r_, &G1_prev_, &Hr_, &C_, &Ke_, &S_, &Kg1r_, &Kg2r_})
    m->setZero(nd, nd);
  for (Vec* v :
       {&d_, &v_, &acc_, &a_, &f_, &tol_v_, &r_, &x_, &g1r_, &g2r_, &lf_, &dlf_, &ltd_, &dltd_})
    v->setZero(nd);
  lu_ = Eigen::PartialPivLU<Mat>(nd);
  for (Mat* m : {&co_.M, &co_.K, &co_.G1, &co_.H, &co_.Kg1, &co_.Kg2, &co_.dM, &co_.dK, &co_.dG1,
                 &co_.dH, &co_.dKg1, &co_.dKg2, &co_.d2Kg1})
    m->setZero(nd, nd);
  for (Vec* v : {&co_.g1, &co_.g2, &co_.m1, &co_.dg1, &co_.dg2, &co_.dm1, &co_.tol, &co_.p11,
                 &co_.p12, &co_.p22, &co_.dp12, &co_.dp22, &co_.d2p12})
    v->setZero(nd);
  J_.setZero(nd + 1, nd + 1);
  rE_.setZero(nd + 1);
  xE_.setZero(nd + 1);
  luE_ = Eigen::PartialPivLU<MatE>(nd + 1);
  scratch_out_.assign(static_cast<size_t>(no) * nd, 0.0);
  scratch_y0_.assign(static_cast<size_t>(std::max(no, 1)), 0.0);
  scratch_y2_.assign(db_.Y2.empty() ? 0 : static_cast<size_t>(no) * nd * nd, 0.0);
}

void Simulator::load_dofs() {
  if (psi_loaded_) return;
  const std::vector<double> psi = read_psi(db_);
  const int n = db_.n_dof, nd = nd_;
  psi_ =
      Table(grid_, closed(psi, static_cast<size_t>(n) * nd, db_.periodic), n * nd,
            kind_ == GMP_INTERP_CUBIC ? Interpolation::cubic : Interpolation::linear, db_.periodic);
  scratch_psi_.assign(static_cast<size_t>(n) * nd, 0.0);
  psi_loaded_ = true;
}

void Simulator::set_message(const char* m) { std::snprintf(message_, sizeof message_, "%s", m); }

gmp_status Simulator::fail_input(const char* call, const char* name, double value) {
  std::snprintf(message_, sizeof message_, "%s: %s = %g is not a finite number", call, name, value);
  return GMP_ERR_ARGUMENT;
}

gmp_status Simulator::outside_grid(const char* call, double theta, double t) {
  double lo = 0.0, hi = 0.0;
  coordinate_range(0, &lo, &hi);
  const int n = std::snprintf(message_, sizeof message_,
                              "%s: %s = %.17g lies outside the database's grid [%.10g, %.10g]",
                              call, db_.coordinate.c_str(), theta, lo, hi);
  if (t >= 0.0 && n > 0 && static_cast<size_t>(n) < sizeof message_)
    std::snprintf(message_ + n, sizeof message_ - n, " at t = %.10g s", t);
  return GMP_ERR_RANGE;
}

gmp_status Simulator::fail(gmp_status s, const char* format, double value) {
  std::snprintf(message_, sizeof message_, format, value);
  return s;
}

bool Simulator::locate(double theta, int* i, double* t) {
  if (db_.periodic && std::isfinite(theta)) {  // into [θ0, θ0 + period)
    const double x0 = db_.theta.front(), P = db_.period, s = theta - x0;
    if (!(s >= 0.0 && s < P)) theta = x0 + s - P * std::floor(s * inv_period_);
  }
  return grid_.locate(theta, i, t);
}

void Simulator::evaluate(int i, double t, double theta_dot, double theta_ddot) {
  double buf[GMP_MAX_MODES * GMP_MAX_MODES];
  const int nd = nd_;
  auto square = [&](const Table& tab, Mat& m) {
    tab.value(i, t, buf);
    m = Eigen::Map<const RowMat>(buf, nd, nd);
  };
  square(M_, Mr_);
  square(K_, Kr_);
  square(G1_, G1r_);
  square(H_, Hr_);
  // The rigid motion's inertia.
  g1_.value(i, t, buf);
  g1r_ = Eigen::Map<const Vec>(buf, nd);
  g2_.value(i, t, buf);
  g2r_ = Eigen::Map<const Vec>(buf, nd);
  f_ = -theta_ddot * g1r_ - (theta_dot * theta_dot) * g2r_;
  if (n_loads_ > 0) load_terms(i, t, false);
  if (n_loads_ > 0) f_ += lf_;
  tol_.value(i, t, buf);
  tol_v_ = Eigen::Map<const Vec>(buf, nd);
  C_ = (2.0 * theta_dot) * G1r_;
  // θ̇² dG1/dθ = θ̇ dG1/dt, by the backward difference along the trajectory (see the header).
  Ke_ = Kr_ + theta_ddot * G1r_ + (theta_dot / h_) * (G1r_ - G1_prev_) -
        (theta_dot * theta_dot) * Hr_;
  if (!db_.load_K.empty()) Ke_ += lk_;        // the loads' prestress
  if (modal_) K34_.value(i, t, k34_.data());  // the modal prestress, at δ in the step's iterations
  if (stiffening_) {  // the stiffness and the force of the inertial prestress
    square(Kg1_, Kg1r_);
    square(Kg2_, Kg2r_);
    const double w2 = theta_dot * theta_dot;
    Ke_ += theta_ddot * Kg1r_ + w2 * Kg2r_;
    P_.value(i, t, buf);
    const Eigen::Map<const Vec> p11(buf, nd), p12(buf + nd, nd), p22(buf + 2 * nd, nd);
    f_ -= (theta_ddot * theta_ddot) * p11 + (theta_ddot * w2) * p12 + (w2 * w2) * p22;
  }
}

gmp_status Simulator::reset(double t0, double theta, double theta_dot, double theta_ddot) {
  const std::pair<const char*, double> in[] = {
      {"t0", t0}, {"theta", theta}, {"theta_dot", theta_dot}, {"theta_ddot", theta_ddot}};
  for (const auto& [name, value] : in)
    if (!std::isfinite(value)) return fail_input("gmp_reset_coordinates", name, value);
  if (free_) return reset_free(t0, theta, theta_dot);
  int i = 0;
  double t = 0.0;
  if (!locate(theta, &i, &t)) return outside_grid("gmp_reset_inputs", theta, t0);
  evaluate(i, t, theta_dot, theta_ddot);
  G1_prev_ = G1r_;
  t0_ = t_ = t0;
  steps_ = 0;
  theta_ = theta;
  theta_dot_ = theta_dot;
  theta_ddot_ = theta_ddot;
  d_.setZero();
  v_.setZero();
  lu_.compute(Mr_);
  acc_ = lu_.solve(f_);  // Mr δ̈0 = f (δ = δ̇ = 0)
  a_ = acc_;
  started_ = true;
  pending_ = 0;
  cell_i_ = i, cell_t_ = t;
  message_[0] = '\0';
  return GMP_OK;
}

gmp_status Simulator::reset_from_inputs(double t0) {
  if (free_)
    return fail(
        GMP_ERR_STATE,
        "gmp_reset_inputs: the coordinate is free: start it with gmp_reset_coordinates (t0 = %g s)",
        t0);
  if ((pending_ & required_) != required_)
    return fail(GMP_ERR_STATE,
                "gmp_reset_inputs: not every input of the coordinate is set (t0 = %g s)", t0);
  return reset(t0, in_[0], in_[1], in_[2]);
}

gmp_status Simulator::set_input(int k, double value) {
  if (k < 0 || k >= static_cast<int>(input_names_.size()))
    return fail(GMP_ERR_ARGUMENT,
                "gmp_set_input: no input %g (see gmp_n_inputs and gmp_input_index)", k);
  if (!std::isfinite(value)) return fail_input("gmp_set_input", input_names_[k].c_str(), value);
  if (k >= n_base_inputs_) {  // a load's amplitude, held until changed
    amp_[input_load_[k - n_base_inputs_]] = value;
    return GMP_OK;
  }
  if (!free_ && k == 0) {
    int i = 0;
    double t = 0.0;
    if (!locate(value, &i, &t))
      return outside_grid("gmp_set_input", value, started_ ? t_ + h_ : -1.0);
    in_cell_i_ = i, in_cell_t_ = t, in_cell_ = true;
  }
  in_[k] = value;
  pending_ |= 1u << k;
  return GMP_OK;
}

gmp_status Simulator::step() {
  if (!started_) return fail(GMP_ERR_STATE, "gmp_step: call gmp_reset first (t = %g)", t_);
  if (free_) {
    if (!fixed_size_) return step_free<Eigen::Dynamic>();
    return with_fixed_size([this](auto n) { return step_free<decltype(n)::value>(); });
  }
  if ((pending_ & required_) != required_)
    return fail(GMP_ERR_STATE,
                "gmp_step: not every input of the coordinate is set for the step after t = %g s",
                t_);
  // The kernel's linear step is one correction (fixed or checked); with the modal prestress it
  // iterates as the general path does.
  if (fixed_size_ && (fixed_iterations_ <= 1 || modal_))
    return with_fixed_size([this](auto n) { return step_fixed<decltype(n)::value>(); });
  int i = 0;
  double t = 0.0;
  if (!locate(in_[0], &i, &t)) return outside_grid("gmp_step", in_[0], t_ + h_);
  evaluate(i, t, in_[1], in_[2]);

  // Predictor, then Newton iterations (the reduced ODE is linear: one solve, one check).
  const double h = h_;
  auto modal = [this](const Vec& d, Vec& F, Mat& Kt) {
    modal_prestress_terms(k34_.data(), nd_, d, &Kt, &F, nullptr);
  };
  const bool converged =
      modal_ ? linear_alpha_step(st_, Mr_, C_, Ke_, f_, tol_v_, fixed_iterations_, d_, v_, acc_, a_,
                                 S_, lu_, r_, x_, &last_iterations_,
                                 NonlinearForce<decltype(modal)>{modal})
             : linear_alpha_step(st_, Mr_, C_, Ke_, f_, tol_v_, fixed_iterations_, d_, v_, acc_, a_,
                                 S_, lu_, r_, x_, &last_iterations_);
  if (!converged)
    return fail(GMP_ERR_SOLVER, "gmp_step: the reduced equations did not converge at t = %g s",
                t_ + h);
  G1_prev_ = G1r_;
  t_ = t0_ + static_cast<double>(++steps_) * h;  // no drift from repeated addition
  theta_ = in_[0];
  theta_dot_ = in_[1];
  theta_ddot_ = in_[2];
  pending_ = 0;
  cell_i_ = i, cell_t_ = t;
  return GMP_OK;
}

void Simulator::set_recurrence() {
  st_ = AlphaStep::of(c_, h_);
  inv_h_ = 1.0 / h_;
}

void Simulator::set_cell() { locate(theta_, &cell_i_, &cell_t_); }

gmp_status Simulator::step_io(const double* inputs, double* outputs_out) {
  const int n = static_cast<int>(input_names_.size());
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(inputs[k]))
      return fail_input("gmp_step_io", input_names_[k].c_str(), inputs[k]);
  double saved[4];
  std::copy(in_, in_ + 4, saved);
  std::copy(inputs, inputs + n_base_inputs_, in_);
  std::copy(amp_.begin(), amp_.end(), amp_saved_.begin());
  for (int k = n_base_inputs_; k < n; ++k) amp_[input_load_[k - n_base_inputs_]] = inputs[k];
  in_cell_ = false;  // θ not located yet: the step does it
  pending_ = required_;
  const gmp_status s = step();
  if (s != GMP_OK) {
    std::copy(saved, saved + 4, in_);  // a failed step leaves the inputs as they were
    std::copy(amp_saved_.begin(), amp_saved_.end(), amp_.begin());
    return s;
  }
  outputs(outputs_out);
  return GMP_OK;
}

gmp_status Simulator::set_integrator(double h, double rho_inf) {
  if (!(std::isfinite(h) && h > 0.0))
    return fail(GMP_ERR_ARGUMENT, "gmp_set_integrator: h = %g s is not a positive number", h);
  if (!(rho_inf >= 0.0 && rho_inf <= 1.0))
    return fail(GMP_ERR_ARGUMENT, "gmp_set_integrator: rho_inf = %g lies outside [0, 1]", rho_inf);
  h_ = h;
  rho_inf_ = rho_inf;
  c_ = GeneralizedAlpha::from_rho_inf(rho_inf_);
  set_recurrence();
  started_ = false;
  return GMP_OK;
}

gmp_status Simulator::set_force_gradient(int i, double k, double c) {
  if (i != 0 || !free_)
    return fail(GMP_ERR_ARGUMENT,
                "gmp_set_force_gradient: coordinate %g is not a free coordinate of the database",
                i);
  if (!(k >= 0.0 && c >= 0.0 && std::isfinite(k) && std::isfinite(c)))
    return fail(
        GMP_ERR_ARGUMENT,
        "gmp_set_force_gradient: the stiffness and damping must be finite and >= 0 (k = %g)", k);
  host_k_ = k, host_c_ = c;
  return GMP_OK;
}

gmp_status Simulator::set_fixed_iterations(int n) {
  if (n < 0 || n > 50)
    return fail(GMP_ERR_ARGUMENT, "gmp_set_fixed_iterations: n = %g outside [0, 50]", n);
  fixed_iterations_ = n;
  return GMP_OK;
}

void Simulator::back_transform(const Table& rows, std::vector<double>& scratch, int n_rows,
                               double* out) {
  rows.value(cell_i_, cell_t_, scratch.data());
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(
      scratch.data(), n_rows, nd_);
  Eigen::Map<Eigen::VectorXd>(out, n_rows).noalias() = R * d_;
}

double Simulator::theta_equation(int i, double t) {
  double tau = 0.0;
  if (fixed_size_) {
    tau = with_fixed_size([&](auto n) { return theta_equation_packed<decltype(n)::value>(i, t); });
  } else {
    coefficients(i, t, true);
    tau = theta_lhs(theta_dot_, theta_ddot_, d_, v_, acc_);
  }
  if (n_loads_ > 0) {  // the loads' share of the generalized force on θ is not the drive's
    load_terms(i, t, false);
    tau -= lt_ + ltd_.dot(d_);
  }
  return tau;
}

void Simulator::load_terms(int i, double t, bool slopes) {
  const int nd = nd_, nl = n_loads_;
  double* buf = load_buf_.data();
  auto sum_rows = [&](Vec& out) {  // Σ_k a_k row k of an [n_l × nδ] table value in buf
    out.setZero();
    for (int k = 0; k < nl; ++k)
      out += amp_[k] * Eigen::Map<const Vec>(buf + static_cast<size_t>(k) * nd, nd);
  };
  auto sum = [&]() {
    double s = 0.0;
    for (int k = 0; k < nl; ++k) s += amp_[k] * buf[k];
    return s;
  };
  using F = void (Table::*)(int, double, double*) const;
  auto fill = [&](F f, Vec& on_delta, Vec& on_theta_delta,
                  double& on_theta) {  // values or θ-slopes
    (load_f_.*f)(i, t, buf);
    sum_rows(on_delta);
    (load_tau_delta_.*f)(i, t, buf);
    sum_rows(on_theta_delta);
    (load_tau_.*f)(i, t, buf);
    on_theta = sum();
  };
  fill(&Table::value, lf_, ltd_, lt_);
  if (slopes) fill(&Table::derivative, dlf_, dltd_, dlt_);
  if (!db_.load_K.empty()) {  // Σ_k a_k K_k (row-major squares, symmetric)
    load_K_.value(i, t, buf);
    lk_.setZero();
    for (int k = 0; k < nl; ++k)
      lk_ += amp_[k] * Eigen::Map<const RowMat>(buf + static_cast<size_t>(k) * nd * nd, nd, nd);
  }
}

void Simulator::outputs(double* out) {
  back_transform(out_, scratch_out_, db_.n_out, out);
  const int i = cell_i_;
  const double t = cell_t_;
  y0_.value(i, t, scratch_y0_.data());
  if (!scratch_y2_.empty()) {  // + ½ δᵀ Y2_k δ (Y2_k symmetric, row-major)
    y2_.value(i, t, scratch_y2_.data());
    const int nd = nd_;
    for (int k = 0; k < db_.n_out; ++k)
      scratch_y0_[k] +=
          0.5 * d_.dot(Eigen::Map<const RowMat>(
                           scratch_y2_.data() + static_cast<size_t>(k) * nd * nd, nd, nd) *
                       d_);
  }
  for (int k = 0; k < db_.n_out; ++k) switch (output_kind_[k]) {
      case OutputKind::configuration:
        out[k] += scratch_y0_[k];
        break;
      case OutputKind::coordinate:
        out[k] = theta_;
        break;
      case OutputKind::coordinate_rate:
        out[k] = theta_dot_;
        break;
      case OutputKind::drive_torque:
        out[k] = theta_equation(i, t);
        break;
      case OutputKind::time:
        out[k] = t_;
        break;
      case OutputKind::energy:
        coefficients(i, t, true);
        out[k] = energy();
        break;
    }
}

void Simulator::dofs(double* q) { back_transform(psi_, scratch_psi_, db_.n_dof, q); }

}  // namespace gmp::rt
