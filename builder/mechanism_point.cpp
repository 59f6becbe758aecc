#include "builder/mechanism_point.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/SparseLU>

#include "builder/saddle.hpp"
#include "builder/veering.hpp"
#include "common/error.hpp"

namespace gmp {

namespace {

using Sparse = Model::Sparse;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// The rows `rows` of A.
Sparse select_rows(const Sparse& A, const std::vector<int>& rows) {
  std::vector<int> where(A.rows(), -1);
  for (size_t i = 0; i < rows.size(); ++i) where[rows[i]] = static_cast<int>(i);
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Sparse::InnerIterator it(A, k); it; ++it)
      if (where[it.row()] >= 0) t.emplace_back(where[it.row()], it.col(), it.value());
  Sparse out(static_cast<int>(rows.size()), A.cols());
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

double m_dot(const Sparse& M, const VectorXd& a, const VectorXd& b) { return a.dot(M * b); }

/// f(r, H_i) for each independent held row r that is a constraint of the model, H_i the Hessian of
/// its Φ_i at q; the rows that hold a free coordinate, and the drives, are linear (no Hessian).
template <class F>
void for_each_row_hessian(const Model& model, const Eigen::VectorXd& q,
                          const std::vector<int>& rows, F f) {
  const int n = model.n_dof(), m = model.n_constraints();
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r] >= m) continue;
    VectorXd e = VectorXd::Zero(m);
    e(rows[r]) = 1.0;
    Sparse H(n, n);
    model.add_constraint_hessian(0.0, q, e, H);
    f(static_cast<int>(r), H);
  }
}

/// ∂y/∂q dir for each column dir of `dirs` (n_out × cols): a five-point central difference of the
/// output function at fixed θ, the step 1e-4 of the configuration's size (exact for the outputs
/// linear in q; ~1e-13 of the nonlinear ones).
MatrixXd output_rates(const Model& model, const VectorXd& q, const MatrixXd& dirs) {
  const int n_out = static_cast<int>(model.output_names().size()), n = model.n_dof();
  const VectorXd v0 = VectorXd::Zero(n), l0 = VectorXd::Zero(model.n_constraints());
  VectorXd y(n_out);
  auto eval = [&](const VectorXd& x) {
    model.outputs(0.0, x, v0, l0, y.data());
    return y;
  };
  const double size = 1.0 + q.lpNorm<Eigen::Infinity>();
  MatrixXd out(n_out, dirs.cols());
  for (int j = 0; j < dirs.cols(); ++j) {
    const double h = 1e-4 * size / std::max(dirs.col(j).lpNorm<Eigen::Infinity>(), 1e-300);
    const VectorXd d = h * dirs.col(j);
    out.col(j) = (eval(q - 2 * d) - 8 * eval(q - d) + 8 * eval(q + d) - eval(q + 2 * d)) / (12 * h);
  }
  return out;
}

}  // namespace

std::string PointModel::where() const {
  std::ostringstream o;
  o << "theta = ";
  if (theta.size() == 1) {
    o << theta(0);
  } else {
    o << "(";
    for (int i = 0; i < theta.size(); ++i) o << (i ? ", " : "") << theta(i);
    o << ")";
  }
  return o.str();
}

PointModel linearize_at(const Model& model, double theta, const VectorXd& z_start) {
  GMP_VERIFY(model.rigid_coordinates().size() == 1, "one value of theta for a model with "
                                                        << model.rigid_coordinates().size()
                                                        << " rigid coordinates");
  return linearize_at(model, VectorXd::Constant(1, theta), z_start);
}

PointModel linearize_at(const Model& model, const VectorXd& theta, const VectorXd& z_start) {
  const int s = static_cast<int>(model.rigid_coordinates().size());
  GMP_VERIFY(theta.size() == s,
             "the model has " << s << " rigid coordinates, the point " << theta.size());
  PointModel p;
  p.theta = theta;
  p.rho = rigid_derivatives(model, theta, z_start);
  const VectorXd& q = p.rho.q;
  model.mass(0.0, q, p.M);
  model.stiffness(q, p.K);
  p.dK.resize(s);
  for (int i = 0; i < s; ++i) model.stiffness_derivative(q, p.rho.q1.col(i), p.dK[i]);
  const Sparse held = held_constraint_jacobian(model, q);
  p.null_space = null_space_basis(held, VectorXd(p.M.diagonal()));
  p.B = select_rows(held, p.null_space.rows);
  // dB/dθ_i along ρ,i, row by row from the constraint Hessian: row r of dB_i is (H_r ρ,i)ᵀ.
  const int n = model.n_dof();
  std::vector<std::vector<Eigen::Triplet<double>>> t(s);
  for_each_row_hessian(model, q, p.null_space.rows, [&](int r, const Sparse& H) {
    for (int i = 0; i < s; ++i) {
      const VectorXd row = H * p.rho.q1.col(i);
      for (int j = 0; j < n; ++j)
        if (row(j) != 0.0) t[i].emplace_back(r, j, row(j));
    }
  });
  p.dB.resize(s);
  for (int i = 0; i < s; ++i) {
    p.dB[i].resize(p.B.rows(), n);
    p.dB[i].setFromTriplets(t[i].begin(), t[i].end());
  }
  // The external loads at unit amplitude and how they turn along each ρ,i.
  const int nl = static_cast<int>(model.load_info().size());
  p.load_f.resize(n, nl);
  p.load_df.assign(s, MatrixXd(n, nl));
  for (int k = 0; k < nl; ++k) {
    VectorXd f, df;
    model.load_force(k, q, f);
    p.load_f.col(k) = f;
    for (int i = 0; i < s; ++i) {
      model.load_force_derivative(k, q, p.rho.q1.col(i), df);
      p.load_df[i].col(k) = df;
    }
  }
  return p;
}

MatrixXd inertial_loads(const PointModel& p) {
  const int s = p.coordinates();
  MatrixXd f(p.M.rows(), inertial_load_count(s));
  f.leftCols(s) = -(p.M * p.rho.q1);
  f.rightCols(f.cols() - s) = -(p.M * p.rho.q2);
  return f;
}

namespace {

/// The inertial loads' derivatives along coordinate k (M constant): −M ρ,ik, then −M ρ,ijk.
MatrixXd inertial_load_rates(const PointModel& p, int k) {
  const int s = p.coordinates();
  MatrixXd f(p.M.rows(), inertial_load_count(s));
  for (int i = 0; i < s; ++i) f.col(i) = -(p.M * p.rho.q2.col(pair_index(i, k, s)));
  for (int i = 0; i < s; ++i)
    for (int j = i; j < s; ++j)
      f.col(s + pair_index(i, j, s)) = -(p.M * p.rho.q3.col(triple_index(i, j, k, s)));
  return f;
}

}  // namespace

std::vector<int> distinct_inertial_loads(const PointModel& p) {
  const MatrixXd f = inertial_loads(p);
  double largest = 0.0;
  for (int j = 0; j < f.cols(); ++j) largest = std::max(largest, f.col(j).norm());
  std::vector<int> kept;
  for (int j = 0; j < f.cols(); ++j) {
    bool same = false;
    for (int i : kept) same = same || (f.col(j) - f.col(i)).norm() <= 1e-10 * largest;
    if (!same) kept.push_back(j);
  }
  return kept;
}

std::vector<bool> prestress_carriers(const ModeSetOptions& o) {
  std::vector<bool> c(mode_count(o), false);
  if (o.inertial_static && o.stress_stiffening &&
      !o.prestress_modal)  // modal: the energy holds every stress
    for (int j = 0; j < inertial_kept_count(o); ++j) c[o.eigenmodes + j] = true;
  return c;
}

namespace {

/// The columns of the inertial loads (or their rates) that the mode set keeps.
MatrixXd kept_inertial(const MatrixXd& f, const ModeSetOptions& o) {
  if (o.inertial_kept.empty()) return f;
  MatrixXd out(f.rows(), o.inertial_kept.size());
  for (size_t j = 0; j < o.inertial_kept.size(); ++j) {
    GMP_VERIFY(o.inertial_kept[j] >= 0 && o.inertial_kept[j] < f.cols(),
               "no inertial load " << o.inertial_kept[j]);
    out.col(j) = f.col(o.inertial_kept[j]);
  }
  return out;
}

}  // namespace

MatrixXd static_response_loads(const PointModel& p, const ModeSetOptions& o) {
  GMP_VERIFY(o.coordinates == p.coordinates(),
             "the mode set is for " << o.coordinates << " rigid coordinates, the point has "
                                    << p.coordinates());
  const int nr = inertial_responses(o), nl = static_cast<int>(o.static_loads.size());
  const int nk = o.load_stiffening ? static_cast<int>(p.load_f.cols()) : 0;
  MatrixXd f(p.M.rows(), nr + nl + nk);
  if (nr) f.leftCols(nr) = kept_inertial(inertial_loads(p), o);
  for (int j = 0; j < nl; ++j) {
    const int k = o.static_loads[j];
    GMP_VERIFY(k >= 0 && k < p.load_f.cols(),
               "static mode for load " << k << ": the model has " << p.load_f.cols());
    f.col(nr + j) = p.load_f.col(k);
  }
  if (nk) f.rightCols(nk) = p.load_f;
  return f;
}

bool path_sees(const VectorXd& a, const MatrixXd& phi) {
  const double na = a.norm();
  for (int c = 0; c < phi.cols(); ++c)
    if (std::abs(a.dot(phi.col(c))) > 1e-9 * na * phi.col(c).norm()) return true;
  return false;
}

VectorXd participation(const Model& model, const PointModel& p, const RawModes& raw) {
  const int nev = static_cast<int>(raw.phi.cols());
  MatrixXd phi = raw.phi;
  for (int i = 0; i < nev; ++i) phi.col(i) /= std::sqrt(m_dot(p.M, phi.col(i), phi.col(i)));
  // Each path's projections aᵀφ_i, one row per path: the loads', then the outputs' rates.
  const MatrixXd inertial = inertial_loads(p);
  const MatrixXd loads =
      (MatrixXd(p.M.rows(), p.load_f.cols() + inertial.cols()) << p.load_f, inertial).finished();
  const std::vector<OutputInfo> info = model.output_info();
  const MatrixXd rates = output_rates(model, p.rho.q, phi);
  std::vector<int> configuration;
  for (size_t k = 0; k < info.size(); ++k)
    if (info[k].depends == OutputInfo::Depends::configuration)
      configuration.push_back(static_cast<int>(k));
  MatrixXd a(loads.cols() + configuration.size(), nev);
  a.topRows(loads.cols()) = loads.transpose() * phi;
  for (size_t k = 0; k < configuration.size(); ++k)
    a.row(loads.cols() + k) = rates.row(configuration[k]);
  VectorXd part = VectorXd::Zero(nev);
  bool any = false;
  for (int r = 0; r < a.rows(); ++r) {
    const VectorXd e =
        a.row(r)
            .transpose()
            .cwiseAbs2();  // twice the kinetic energy of a unit impulse along the path
    const double sum = e.sum();
    if (!(sum > 0.0)) continue;
    // A load that no mode sees up to round-off (the slider beam's inertial loads, axial, against
    // lateral modes): its shares would be the noise's, so it is left out. Seen means some
    // |fᵀφ_i| above 1e-9 |f| |φ_i| (Euclidean, per mode).
    if (r < loads.cols() && !path_sees(loads.col(r), phi)) continue;
    any = true;
    part = part.cwiseMax(e / sum);
  }
  return any ? part : VectorXd::Ones(nev);
}

PointModes gmp_modes(const Model& model, const PointModel& p, RawModes raw,
                     const ModeSetOptions& o) {
  if (!(o.participation_min > 0)) return point_modes(p, raw, o);
  GMP_VERIFY(p.coordinates() == 1,
             p.where() << ": the choice of eigenmodes by participation turns veering pairs, "
                          "which is for one rigid coordinate only");
  const Veering veering = rotate_veering_pairs(p, raw);
  const VectorXd part = participation(model, p, raw);
  return point_modes(p, raw, o, &part, &veering);
}

namespace {

/// The name of static mode s in messages: inertial static mode s + 1, or the static mode of load
/// l (l ≥ 0), by its name if it has one.
std::string static_mode_name(const ModeSetOptions& o, int s, int l) {
  if (l < 0) return "inertial static mode " + std::to_string(s + 1);
  return "static mode of load " + (l < static_cast<int>(o.static_load_names.size())
                                       ? "\"" + o.static_load_names[l] + "\""
                                       : std::to_string(o.static_loads[l]));
}

/// Column `col` of out's modes from x (with its θ-slopes dx): M-orthogonalized against the columns
/// before it (Gram–Schmidt, differentiated by the product rule) and mass-normalized, refused if
/// almost nothing of it (1e-10 of `before`, its norm before) lies outside their span.
void put_orthonormal(const Sparse& M, int col, VectorXd x, std::vector<VectorXd> dx, double before,
                     const std::string& theta, const std::string& what, PointModes* out) {
  const int sc = static_cast<int>(dx.size());
  for (int j = 0; j < col; ++j) {
    const VectorXd& pj = out->psi.col(j);
    const double a = m_dot(M, pj, x);
    for (int i = 0; i < sc; ++i) {
      const VectorXd& dpj = out->psi_theta[i].col(j);
      const double da = m_dot(M, dpj, x) + m_dot(M, pj, dx[i]);
      dx[i] -= da * pj + a * dpj;
    }
    x -= a * pj;
  }
  const double norm = std::sqrt(m_dot(M, x, x));
  GMP_VERIFY(norm > 1e-10 * before,
             theta << ": the " << what << " lies in the span of the modes before it");
  out->psi.col(col) = x / norm;
  for (int i = 0; i < sc; ++i) {
    const double dnorm = m_dot(M, x, dx[i]) / norm;
    out->psi_theta[i].col(col) = dx[i] / norm - x * (dnorm / (norm * norm));
  }
}

}  // namespace

PointModes point_modes(const PointModel& p, const RawModes& raw, const ModeSetOptions& o,
                       const VectorXd* part, const Veering* veering) {
  const int n = p.M.rows(), k = o.eigenmodes, nev = raw.phi.cols();
  const int sc = p.coordinates(), ni = inertial_kept_count(o);
  const int nl = static_cast<int>(o.static_loads.size()), ns = (o.inertial_static ? ni : 0) + nl,
            nd = k + ns;
  const int nr = inertial_responses(o) + nl;
  const std::string theta = p.where();
  GMP_VERIFY(!veering || sc == 1,
             theta << ": veering pairs are turned for one rigid coordinate only");
  GMP_VERIFY(!o.stress_stiffening || sc == 1 || !o.prestress_tangent,
             theta << ": with several rigid coordinates stress stiffening takes the stress part "
                      "alone (prestress = \"stress\")");
  GMP_VERIFY(raw.phi.rows() == n && raw.lambda.size() == nev, "raw modes have the wrong shape");
  GMP_VERIFY(nev > k, theta << ": " << nev << " eigenpairs for " << k
                            << " kept eigenmodes (one more is needed to check the gap)");
  const int nk = o.load_stiffening ? static_cast<int>(p.load_f.cols()) : 0;
  GMP_VERIFY(raw.statics.rows() == n && raw.statics.cols() == nr + nk,
             "expected " << nr + nk << " static responses, got " << raw.statics.cols());
  const Sparse& M = p.M;
  const Sparse& K = p.K;
  const double scale = std::max(K.coeffs().cwiseAbs().maxCoeff(), 1e-300);
  PointModes out;
  out.psi.resize(n, nd);
  out.psi_theta.assign(sc, MatrixXd(n, nd));
  out.rotation = VectorXd::Zero(nd);
  out.frequency_hz = raw.lambda.cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
  out.prestress = o.stress_stiffening && !o.prestress_modal ? MatrixXd(raw.statics.leftCols(2))
                                                            : MatrixXd(n, 0);
  if (o.stress_stiffening && sc > 1) {
    // Every inertial load's response, in inertial_loads order: a load left out as the same as a
    // kept one (distinct_inertial_loads) takes that one's.
    const MatrixXd all = inertial_loads(p);
    std::vector<int> kept = o.inertial_kept;  // the columns of raw.statics: the kept loads, or all
    if (kept.empty())
      for (int L = 0; L < all.cols(); ++L) kept.push_back(L);
    GMP_VERIFY(static_cast<int>(kept.size()) == ni,
               theta << ": " << kept.size() << " kept inertial loads for " << ni);
    out.prestress.resize(n, all.cols());
    for (int L = 0; L < all.cols(); ++L) {
      int j = 0;
      double best = HUGE_VAL;
      for (size_t c = 0; c < kept.size(); ++c) {
        const double d = (all.col(L) - all.col(kept[c])).norm();
        if (d < best) best = d, j = static_cast<int>(c);
      }
      out.prestress.col(L) = raw.statics.col(j);
    }
  }
  out.load_prestress = MatrixXd(raw.statics.rightCols(nk));
  out.carries_prestress = prestress_carriers(o);
  out.prestress_tangent = o.prestress_tangent;
  out.prestress_modal = o.prestress_modal;

  // 1. Eigenmodes: which ones, then mass-normalize, Rayleigh quotient, refuse a veering pair,
  //    differentiate.
  std::vector<int> kept;
  if (o.participation_min > 0) {
    GMP_VERIFY(part && part->size() == nev,
               theta << ": the selection by participation needs " << nev << " participations");
    for (int i = 0; i < nev && static_cast<int>(kept.size()) < k; ++i)
      if ((*part)(i) >= o.participation_min) kept.push_back(i);
    GMP_VERIFY(static_cast<int>(kept.size()) == k && (k == 0 || kept.back() + 1 < nev),
               theta << ": " << kept.size() << " of the " << nev
                     << " lowest eigenmodes reach the participation " << o.participation_min
                     << " in a load or output"
                     << (static_cast<int>(kept.size()) == k
                             ? ", and the last of them is the highest computed"
                             : "")
                     << "; keep fewer eigenmodes, or lower [reduction] participation_min");
  } else {
    for (int i = 0; i < k; ++i) kept.push_back(i);
  }
  std::vector<MatrixXd> pair_derivatives(veering ? veering->pairs.size() : 0);
  for (int c = 0; c < k; ++c) {
    const int e = kept[c];
    VectorXd phi = raw.phi.col(e);
    phi /= std::sqrt(m_dot(M, phi, phi));
    const double lambda = m_dot(K, phi, phi);
    const double f = out.frequency_hz(e);
    if (veering) {
      GMP_VERIFY(!veering->tangled.at(e),
                 theta << ": eigenmode " << e + 1 << " at " << f
                       << " Hz veers with both of its neighbours; clusters of more than "
                          "two modes are not supported (keep a different number of "
                          "eigenmodes)");
      if (const int v = veering->pair_of.at(e); v >= 0) {  // a turned pair (veering.hpp)
        const VeeringPair& vp = veering->pairs[v];
        if (pair_derivatives[v].size() == 0) pair_derivatives[v] = veering_pair_derivatives(p, vp);
        out.rotation(c) = vp.weight;
        out.psi.col(c) = phi;
        out.psi_theta[0].col(c) = pair_derivatives[v].col(e == vp.i ? 0 : 1);
        continue;
      }
    }
    for (int d : {e - 1, e + 1}) {
      if (d < 0 || d >= nev) continue;
      GMP_VERIFY(
          std::abs(out.frequency_hz(d) - f) > o.min_gap * f,
          theta << ": eigenmode " << e + 1 << " at " << f << " Hz and its neighbour at "
                << out.frequency_hz(d) << " Hz are closer than " << o.min_gap
                << " relative: a veering pair, not supported for mechanisms yet (keep a different "
                   "number of eigenmodes)");
    }
    const Sparse A = K - lambda * M;
    const VectorXd mu = multipliers(p.B, -(A * phi));
    out.psi.col(c) = phi;
    for (int i = 0; i < sc; ++i)
      out.psi_theta[i].col(c) =
          bordered_solve(A, p.B, M * phi, -(p.dK[i] * phi) - p.dB[i].transpose() * mu,
                         -(p.dB[i] * phi), scale, theta, "eigenmode");
  }

  // 2. Static modes, the inertial ones (unit θ̈_i, unit θ̇_iθ̇_j) and then the loads' (the paper's):
  //    K x + Bᵀμ = f, B x = 0, and the same system differentiated. Then M-orthogonalized against
  //    the columns before them (Gram–Schmidt, differentiated by the product rule) and
  //    mass-normalized: the span is unchanged and M_δδ stays well conditioned (the θ̈ deflection is
  //    close to the first bending mode).
  if (ns > 0) {
    const MatrixXd f = static_response_loads(p, o);
    std::vector<MatrixXd> df(sc, MatrixXd(n, f.cols()));  // per coordinate: the loads' rates
    for (int i = 0; i < sc; ++i) {
      if (needs_inertial_responses(o))
        df[i].leftCols(ni) = kept_inertial(inertial_load_rates(p, i), o);
      for (int j = 0; j < nl; ++j) df[i].col(nr - nl + j) = p.load_df[i].col(o.static_loads[j]);
    }
    for (int s = 0; s < ns; ++s) {
      const int l = s - (ns - nl);               // the static load, if s is one
      const int from = l < 0 ? s : nr - nl + l;  // its column of raw.statics
      const std::string what = static_mode_name(o, s, l);
      VectorXd x = raw.statics.col(from);
      GMP_VERIFY((K * x).norm() > 1e-10 * f.col(from).norm(),
                 theta << ": the " << what << " is zero: with the coordinate"
                       << (sc == 1 ? "" : "s")
                       << " held the joints carry the load and nothing deforms");
      const VectorXd mu = multipliers(p.B, f.col(from) - K * x);
      std::vector<VectorXd> dx(sc);
      for (int i = 0; i < sc; ++i)
        dx[i] = bordered_solve(K, p.B, MatrixXd(n, 0),
                               df[i].col(from) - p.dK[i] * x - p.dB[i].transpose() * mu,
                               -(p.dB[i] * x), scale, theta, what.c_str());
      const double before = std::sqrt(m_dot(M, raw.statics.col(from), raw.statics.col(from)));
      put_orthonormal(M, k + s, x, dx, before, theta, what, &out);
    }
  }
  return out;
}

PointModes fixed_basis_modes(const Model& model, const PointModel& p, const RawModes& raw,
                             const ModeSetOptions& o, const MatrixXd& psi_ref,
                             const VectorXd& z_ref, bool turn) {
  const int n = p.M.rows(), nd = static_cast<int>(psi_ref.cols());
  GMP_VERIFY(psi_ref.rows() == n,
             "the fixed basis has " << psi_ref.rows() << " rows for " << n << " DOFs");
  GMP_VERIFY(p.coordinates() == 1, p.where()
                                       << ": the fixed basis is for one rigid coordinate only");
  MatrixXd T = psi_ref, dT = MatrixXd::Zero(n, nd);
  if (turn) model.transport(z_ref, p.rho.z, p.rho.z1.col(0), psi_ref, T, dT);
  const double scale = std::max(p.M.coeffs().cwiseAbs().maxCoeff(), 1e-300);
  PointModes out;
  out.psi.resize(n, nd);
  out.psi_theta.assign(1, MatrixXd(n, nd));
  out.rotation = VectorXd::Zero(nd);
  out.frequency_hz = raw.lambda.cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
  out.prestress = o.stress_stiffening && !o.prestress_modal ? MatrixXd(raw.statics.leftCols(2))
                                                            : MatrixXd(n, 0);
  out.load_prestress = MatrixXd(raw.statics.rightCols(o.load_stiffening ? p.load_f.cols() : 0));
  out.carries_prestress = prestress_carriers(o);
  out.prestress_tangent = o.prestress_tangent;
  out.prestress_modal = o.prestress_modal;
  out.carries_prestress.resize(nd, false);
  const VectorXd zero = VectorXd::Zero(p.B.rows());
  for (int c = 0; c < nd; ++c) {
    const VectorXd psi = bordered_solve(p.M, p.B, MatrixXd(n, 0), p.M * T.col(c), zero, scale,
                                        p.where(), "fixed basis");
    const VectorXd m = multipliers(p.B, p.M * (T.col(c) - psi));
    out.psi.col(c) = psi;
    out.psi_theta[0].col(c) =
        bordered_solve(p.M, p.B, MatrixXd(n, 0), p.M * dT.col(c) - p.dB[0].transpose() * m,
                       -(p.dB[0] * psi), scale, p.where(), "fixed basis sensitivity");
  }
  return out;
}

namespace {

/// The mean of t over every order of its indices: t[idx] over nδ^rank entries, idx's digits in
/// base nδ, most significant first (K3: k i j; K4: k l i j).
void symmetrize(double* t, int nd, int rank) {
  long total = 1;
  for (int a = 0; a < rank; ++a) total *= nd;
  std::vector<double> mean(static_cast<size_t>(total));
  std::vector<int> digits(rank);
  for (long e = 0; e < total; ++e) {
    for (long rest = e, a = rank - 1; a >= 0; --a)
      digits[a] = static_cast<int>(rest % nd), rest /= nd;
    std::vector<int> perm = digits;
    std::sort(perm.begin(), perm.end());
    double sum = 0;
    int count = 0;
    do {
      long at = 0;
      for (int a = 0; a < rank; ++a) at = at * nd + perm[a];
      sum += t[at], ++count;
    } while (std::next_permutation(perm.begin(), perm.end()));
    mean[e] = sum / count;
  }
  std::copy(mean.begin(), mean.end(), t);
}

/// The modal derivatives X_ij (i ≤ j, in pair order) with θ and the joints held, in one
/// factorization: K X_ij + Bᵀμ = −R_ij, B X_ij = −Φ,qq[ψ_i, ψ_j] (R: n × the pairs).
MatrixXd modal_derivatives(const Model& model, const PointModel& p, const MatrixXd& Psi,
                           const MatrixXd& R) {
  const int nd = static_cast<int>(Psi.cols()), n = static_cast<int>(Psi.rows());
  MatrixXd R2 = MatrixXd::Zero(p.B.rows(), R.cols());
  for_each_row_hessian(model, p.rho.q, p.null_space.rows,
                       [&](int row, const Sparse& H) {  // Φ,qq[ψ_i, ψ_j]
                         const MatrixXd HPsi = H * Psi;
                         for (int i = 0, c = 0; i < nd; ++i)
                           for (int j = i; j < nd; ++j, ++c)
                             R2(row, c) = -Psi.col(i).dot(HPsi.col(j));
                       });
  const double scale = std::max(p.K.coeffs().cwiseAbs().maxCoeff(), 1e-300);
  return bordered_solve_many(p.K, p.B, MatrixXd(n, 0), -R, R2, scale, p.where(),
                             "modal derivatives");
}

}  // namespace

void modal_prestress(const Model& model, const PointModel& p, const MatrixXd& Psi,
                     MechanismRecord* r, bool condense) {
  const int nd = static_cast<int>(Psi.cols());
  Sparse dK;
  // K3 exactly: ψ_iᵀ dK[ψ_k] ψ_j at ρ(θ).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> K3(nd, nd * nd);
  std::vector<MatrixXd> dKPsi(nd);  // dK[ψ_k] Ψ
  for (int k = 0; k < nd; ++k) {
    model.stiffness_derivative(p.rho.q, Psi.col(k), dK);
    dKPsi[k] = dK * Psi;
    const MatrixXd A = Psi.transpose() * dKPsi[k];
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) K3(k, i * nd + j) = A(i, j);
  }
  // K4: the slope of ψ_iᵀ dK[ψ_k] ψ_j along each ψ_l, by the fourth-order central difference of dK
  // at ρ ± h ψ_l, ρ ± 2h ψ_l (the model gives dK at any q, not its slope). dK is linear in q for a
  // quadratic strain (the beams' axial Green strain), where the difference is exact to round-off.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> K4 =
      Eigen::MatrixXd::Zero(nd * nd, nd * nd);
  const double size = 1.0 + p.rho.q.lpNorm<Eigen::Infinity>();
  const double offsets[4] = {-2, -1, 1, 2}, weights[4] = {1.0 / 12, -8.0 / 12, 8.0 / 12, -1.0 / 12};
  for (int l = 0; l < nd; ++l) {
    const double h = 1e-3 * size / std::max(Psi.col(l).lpNorm<Eigen::Infinity>(), 1e-300);
    for (int o = 0; o < 4; ++o) {
      const VectorXd q = p.rho.q + (offsets[o] * h) * Psi.col(l);
      for (int k = 0; k < nd; ++k) {
        model.stiffness_derivative(q, Psi.col(k), dK);
        const MatrixXd A = (weights[o] / h) * (Psi.transpose() * (dK * Psi));
        for (int i = 0; i < nd; ++i)
          for (int j = 0; j < nd; ++j) K4(k * nd + l, i * nd + j) += A(i, j);
      }
    }
  }
  if (condense) {
    // The stiff directions outside the span relax, held by the joints: q = ρ + Ψδ + w with
    // w = ½ Σ X_ij δ_i δ_j, the modal derivatives (K X_ij + Bᵀμ = −dK[ψ_i]ψ_j, B X_ij = −Φ,qq[ψ_i, ψ_j])
    // taken K-orthogonal to Ψ (which leaves B X_ij). The potential along them gains
    // ½ wᵀKw + ½ R[δ,δ]ᵀ w, R_ij = dK[ψ_i]ψ_j, quartic in δ: K4 += sym(3 X_ijᵀ K X_kl + 6 R_ijᵀ X_kl).
    const int pairs = nd * (nd + 1) / 2, n = static_cast<int>(Psi.rows());
    MatrixXd R(n, pairs);
    std::vector<std::pair<int, int>> pair_of;
    for (int i = 0, c = 0; i < nd; ++i)
      for (int j = i; j < nd; ++j, ++c) R.col(c) = dKPsi[i].col(j), pair_of.emplace_back(i, j);
    MatrixXd X = modal_derivatives(model, p, Psi, R);
    const MatrixXd Kr = Psi.transpose() * (p.K * Psi);
    X -= Psi * Kr.ldlt().solve(Psi.transpose() * (p.K * X));
    const MatrixXd KX = p.K * X,
                   Q = 3.0 * X.transpose() * KX + 6.0 * R.transpose() * X;  // pairs × pairs
    std::vector<int> index(nd * nd);
    for (int c = 0; c < pairs; ++c) {
      const auto [i, j] = pair_of[c];
      index[i * nd + j] = index[j * nd + i] = c;
    }
    for (int k = 0; k < nd; ++k)
      for (int l = 0; l < nd; ++l)
        for (int i = 0; i < nd; ++i)
          for (int j = 0; j < nd; ++j)
            K4(k * nd + l, i * nd + j) += Q(index[i * nd + j], index[k * nd + l]);
  }
  symmetrize(K3.data(), nd, 3);
  symmetrize(K4.data(), nd, 4);
  r->K3 = K3;
  r->K4 = K4;
}

namespace {

/// Whether mode j carries the inertial prestress (PointModes::carries_prestress).
bool carries_prestress(const PointModes& modes, int j) {
  return j < static_cast<int>(modes.carries_prestress.size()) && modes.carries_prestress[j];
}

/// The record's stress stiffening: Kg1, Kg2 and the prestress force (project_point).
void project_stiffening(const Model& model, const PointModel& p, const PointModes& modes,
                        const MatrixXd& MPsi, MechanismRecord* r_out) {
  MechanismRecord& r = *r_out;
  const int sc = p.coordinates();
  const MatrixXd& Psi = modes.psi;
  // The stress stiffening (see the header): Kg_s = Ψᵀ dK[u_s] Ψ on the block of the modes that do
  // not carry the prestress, Ψᵀ Kσ[u_s] Ψ where a carrier is involved, and the prestress force
  // P = −Kg δ_qs + ½ Ψᵀ dK[u] u in the monomials θ̈², θ̈θ̇², θ̇⁴.
  const int nd = static_cast<int>(Psi.cols());
  auto carrier = [&modes](int j) { return carries_prestress(modes, j); };
  r.Kg1 = MatrixXd::Zero(sc * nd, nd);  // several coordinates: s and s(s+1)/2 blocks (see below)
  r.Kg2 = MatrixXd::Zero(sc * (sc + 1) / 2 * nd, nd);
  r.prestress_force = MatrixXd::Zero(3, nd);
  MatrixXd e(nd, 3);  // Ψᵀ dK[u1] u1, Ψᵀ dK[u1] u2 (= Ψᵀ dK[u2] u1), Ψᵀ dK[u2] u2
  if (modes.prestress.cols() > 0 && sc > 1) {
    // Several coordinates, the stress part: Kg1 holds Ψᵀ Kσ[u_i] Ψ per unit θ̈_i and Kg2 Ψᵀ Kσ[u_ij] Ψ
    // per unit θ̇_iθ̇_j (pair_index order), stacked by rows.
    const int pairs = sc * (sc + 1) / 2;
    GMP_VERIFY(modes.prestress.cols() == sc + pairs, p.where() << ": " << modes.prestress.cols()
                                                               << " prestress fields for "
                                                               << sc + pairs << " inertial loads");
    r.Kg1 = MatrixXd::Zero(sc * nd, nd);
    r.Kg2 = MatrixXd::Zero(pairs * nd, nd);
    Sparse Ksu;
    for (int L = 0; L < sc + pairs; ++L) {
      model.geometric_stiffness(p.rho.q, modes.prestress.col(L), Ksu);
      const MatrixXd Kg = Psi.transpose() * (Ksu * Psi);
      (L < sc ? r.Kg1 : r.Kg2).middleRows((L < sc ? L : L - sc) * nd, nd) =
          0.5 * (Kg + Kg.transpose());
    }
  } else if (modes.prestress.cols() > 0) {
    GMP_VERIFY(modes.prestress.cols() == 2,
               "the prestress has " << modes.prestress.cols() << " fields, not 2 (u1, u2)");
    Sparse dKu, Ksu;
    for (int s = 0; s < 2; ++s) {
      const VectorXd& u = modes.prestress.col(s);
      model.geometric_stiffness(p.rho.q, u, Ksu);
      MatrixXd& Kg = s == 0 ? r.Kg1 : r.Kg2;
      Kg = Psi.transpose() * (Ksu * Psi);
      if (modes.prestress_tangent) {  // dK[u] off the carriers' rows and columns, and Ψᵀ dK[u_s] u
        model.stiffness_derivative(p.rho.q, u, dKu);
        const MatrixXd Kd = Psi.transpose() * (dKu * Psi);
        for (int i = 0; i < nd; ++i)
          for (int j = 0; j < nd; ++j)
            if (!carrier(i) && !carrier(j)) Kg(i, j) = Kd(i, j);
        const MatrixXd dKuU = dKu * modes.prestress;
        if (s == 0)
          e.col(0) = Psi.transpose() * dKuU.col(0), e.col(1) = Psi.transpose() * dKuU.col(1);
        else
          e.col(2) = Psi.transpose() * dKuU.col(1);
      }
      Kg = 0.5 * (Kg + Kg.transpose());  // symmetric up to round-off
    }
  }
  if (modes.prestress.cols() > 0 &&
      modes.prestress_tangent) {  // prestress = "stress": no prestress force
    // δ_qs = θ̈ c1 + θ̇² c2, the reduced static response: K c_s = −g_s.
    const Eigen::LDLT<MatrixXd> Kr(r.K);
    GMP_VERIFY(Kr.info() == Eigen::Success && Kr.isPositive(),
               p.where() << ": the reduced stiffness is not positive definite (stress stiffening)");
    const VectorXd c1 = Kr.solve(-(MPsi.transpose() * p.rho.q1.col(0))),
                   c2 = Kr.solve(-(MPsi.transpose() * p.rho.q2.col(0)));
    r.prestress_force.row(0) = (-(r.Kg1 * c1) + 0.5 * e.col(0)).transpose();
    r.prestress_force.row(1) = (-(r.Kg1 * c2 + r.Kg2 * c1) + e.col(1)).transpose();
    r.prestress_force.row(2) = (-(r.Kg2 * c2) + 0.5 * e.col(2)).transpose();
  }
}

/// The record's outputs: y0, dy0, Y, and with `second_order_outputs` Y2 (project_point).
void project_outputs(const Model& model, const PointModel& p, const PointModes& modes,
                     bool second_order_outputs, MechanismRecord* r_out) {
  MechanismRecord& r = *r_out;
  const int sc = p.coordinates(), nd = static_cast<int>(modes.psi.cols());
  const MatrixXd& Psi = modes.psi;
  const MatrixXd& r1 = p.rho.q1;
  auto carrier = [&modes](int j) { return carries_prestress(modes, j); };
  // Outputs: y0 = y(ρ) and, for the configuration outputs, Y = ∂y/∂q Ψ by a five-point central
  // difference of the output function along each mode at fixed θ (exact for the outputs linear in
  // q; the step, 1e-4 of the configuration's size, leaves ~1e-13 of the nonlinear ones).
  const std::vector<OutputInfo> info = model.output_info();
  const int n_out = static_cast<int>(info.size()), n = model.n_dof();
  r.y0 = VectorXd::Zero(n_out);
  r.Y = MatrixXd::Zero(n_out, Psi.cols());
  const VectorXd v0 = VectorXd::Zero(n), l0 = VectorXd::Zero(model.n_constraints());
  VectorXd y(n_out);
  auto eval = [&](const VectorXd& q) {
    model.outputs(0.0, q, v0, l0, y.data());
    return y;
  };
  const VectorXd y0 = eval(p.rho.q);
  const double size = 1.0 + p.rho.q.lpNorm<Eigen::Infinity>();
  auto along = [&](const VectorXd& dir) {
    return VectorXd(output_rates(model, p.rho.q, dir).col(0));
  };
  // ∂y0/∂θ_i: the same difference along the rigid-body modes ρ,i.
  const MatrixXd dy0 = output_rates(model, p.rho.q, r1);
  r.dy0 = MatrixXd::Zero(n_out, sc);
  const MatrixXd rates = output_rates(model, p.rho.q, Psi);
  for (int j = 0; j < Psi.cols(); ++j)
    for (int i = 0; i < n_out; ++i)
      if (info[i].depends == OutputInfo::Depends::configuration) r.Y(i, j) = rates(i, j);
  for (int i = 0; i < n_out; ++i)
    if (info[i].depends == OutputInfo::Depends::configuration)
      r.y0(i) = y0(i), r.dy0.row(i) = dy0.row(i);

  // Second-order outputs (see the header): the modal derivatives X_ij, i ≤ j, in one factorization.
  r.Y2 = MatrixXd::Zero(n_out, second_order_outputs ? nd * nd : 0);
  if (second_order_outputs) {
    const int pairs = nd * (nd + 1) / 2;
    MatrixXd R1(n, pairs);
    Sparse dKi;
    std::vector<MatrixXd> KsPsi(nd);  // Kσ[ψ_i] Ψ of the modes whose stress the equations hold
    Sparse Ks;
    for (int i = 0; i < nd; ++i)
      if (carrier(i)) {
        model.geometric_stiffness(p.rho.q, Psi.col(i), Ks);
        KsPsi[i] = Ks * Psi;
      }
    for (int i = 0, c = 0; i < nd; ++i) {
      model.stiffness_derivative(p.rho.q, Psi.col(i), dKi);
      const MatrixXd dKPsi = dKi * Psi;
      for (int j = i; j < nd; ++j, ++c) {
        R1.col(c) = -dKPsi.col(j);
        if (carrier(i)) R1.col(c) += KsPsi[i].col(j);  // Kσ[ψ_i] ψ_j
        if (carrier(j)) R1.col(c) += KsPsi[j].col(i);  // Kσ[ψ_j] ψ_i
      }
    }
    MatrixXd X = modal_derivatives(model, p, Psi, -R1);
    // With the prestress force the equations hold the second-order response of the quasi-static
    // deflection inside the span already, as their Galerkin (K-orthogonal) projection of it (see the
    // header): the outputs take the rest of X.
    if ((modes.prestress.cols() > 0 && modes.prestress_tangent) ||
        modes.prestress_modal)  // δ holds the rest
      X -= Psi * r.K.ldlt().solve(Psi.transpose() * (p.K * X));
    // ∂²y/∂q²[a, b] = (D²y[a + b] − D²y[a − b]) / 4, D² a five-point second difference along a direction.
    auto second = [&](const VectorXd& dir) {
      const double h = 1e-3 * size / std::max(dir.lpNorm<Eigen::Infinity>(), 1e-300);
      const VectorXd d = h * dir;
      return VectorXd((-eval(p.rho.q - 2 * d) + 16 * eval(p.rho.q - d) - 30 * y0 +
                       16 * eval(p.rho.q + d) - eval(p.rho.q + 2 * d)) /
                      (12 * h * h));
    };
    for (int i = 0, c = 0; i < nd; ++i)
      for (int j = i; j < nd; ++j, ++c) {
        const VectorXd y2 = along(X.col(c)) + 0.25 * (second(Psi.col(i) + Psi.col(j)) -
                                                      second(Psi.col(i) - Psi.col(j)));
        for (int k = 0; k < n_out; ++k)
          if (info[k].depends == OutputInfo::Depends::configuration)
            r.Y2(k, i * nd + j) = r.Y2(k, j * nd + i) = y2(k);
      }
  }
}

}  // namespace

MechanismRecord project_point(const Model& model, const PointModel& p, const PointModes& modes,
                              bool second_order_outputs) {
  MechanismRecord r;
  const int sc = p.coordinates();
  const MatrixXd& Psi = modes.psi;
  const std::vector<MatrixXd>& dPsi = modes.psi_theta;
  GMP_VERIFY(static_cast<int>(dPsi.size()) == sc, p.where() << ": the modes have sensitivities in "
                                                            << dPsi.size()
                                                            << " coordinates, the point " << sc);
  GMP_VERIFY(
      modes.prestress.cols() == 0 || sc == 1 || !modes.prestress_tangent,
      p.where()
          << ": with several rigid coordinates stress stiffening takes the stress part alone");
  r.theta = p.theta(0);
  r.thetas = p.theta;
  const MatrixXd MPsi = p.M * Psi;
  r.M = Psi.transpose() * MPsi;
  r.K = Psi.transpose() * (p.K * Psi);
  std::vector<MatrixXd> MdPsi(sc);
  r.G1.resize(sc);
  r.H.resize(sc * sc);
  for (int i = 0; i < sc; ++i) {
    MdPsi[i] = p.M * dPsi[i];
    r.G1[i] = MPsi.transpose() * dPsi[i];
  }
  for (int i = 0; i < sc; ++i)
    for (int j = 0; j < sc; ++j) r.H[i * sc + j] = dPsi[i].transpose() * MdPsi[j];
  project_stiffening(model, p, modes, MPsi, &r);
  if (modes.prestress_modal) modal_prestress(model, p, Psi, &r);
  const MatrixXd& r1 = p.rho.q1;
  r.g1 = MPsi.transpose() * r1;
  r.g2 = MPsi.transpose() * p.rho.q2;
  const MatrixXd Mr1 = p.M * r1;
  r.m1.resize(sc);
  for (int i = 0; i < sc; ++i) r.m1[i] = dPsi[i].transpose() * Mr1;
  r.m2.clear();
  if (sc > 1) {
    const MatrixXd Mr2 = p.M * p.rho.q2;
    for (int i = 0; i < sc; ++i) r.m2.push_back(dPsi[i].transpose() * Mr2);
  }
  r.m0 = r1.transpose() * Mr1;
  // ∂m0_ij/∂θ_k = ρ,ikᵀMρ,j + ρ,iᵀMρ,jk: C(i, j) = ρ,ikᵀMρ,j, then C + Cᵀ (one coordinate: 2 ρ,θᵀMρ,θθ).
  r.dm0.resize(sc);
  for (int k = 0; k < sc; ++k) {
    MatrixXd C(sc, sc);
    for (int i = 0; i < sc; ++i)
      for (int j = 0; j < sc; ++j) C(i, j) = Mr1.col(j).dot(p.rho.q2.col(pair_index(i, k, sc)));
    r.dm0[k] = sc == 1 ? MatrixXd::Constant(1, 1, 2.0 * Mr1.col(0).dot(p.rho.q2.col(0)))
                       : MatrixXd(C + C.transpose());
  }
  // The external loads at unit amplitude, at ρ(θ).
  r.load_f = (Psi.transpose() * p.load_f).transpose();
  r.load_tau = p.load_f.transpose() * r1;
  r.load_tau_delta.resize(sc);
  for (int i = 0; i < sc; ++i) r.load_tau_delta[i] = (dPsi[i].transpose() * p.load_f).transpose();
  // Load stiffening: the stress part alone (the whole dK[u_k] couples the prestress's stretch to
  // the bending through EA and locks, as for the inertial prestress; on the two-link arm at
  // (−π/2 + 0.2, 0.2) the held static tip deflection under gravity is −3.194 cm nonlinear, −3.605
  // linear, −3.174 with Kσ[u_g] and −0.076 with dK[u_g]).
  r.load_K.clear();
  if (modes.load_prestress.cols() > 0) {
    GMP_VERIFY(modes.load_prestress.cols() == p.load_f.cols(),
               p.where() << ": " << modes.load_prestress.cols() << " load prestresses for "
                         << p.load_f.cols() << " loads");
    Sparse Ks;
    for (int k = 0; k < p.load_f.cols(); ++k) {
      model.geometric_stiffness(p.rho.q, modes.load_prestress.col(k), Ks);
      const MatrixXd Kk = Psi.transpose() * (Ks * Psi);
      r.load_K.push_back(0.5 * (Kk + Kk.transpose()));
    }
  }
  r.psi = Psi;
  r.psi_theta = dPsi;
  r.frequency_hz = modes.frequency_hz;
  r.rotation = modes.rotation;
  r.mac = VectorXd::Ones(Psi.cols());
  Eigen::LLT<MatrixXd> llt(r.M);
  GMP_VERIFY(llt.info() == Eigen::Success,
             p.where() << ": the reduced mass matrix is not positive definite "
                          "(the modes are linearly dependent)");

  project_outputs(model, p, modes, second_order_outputs, &r);
  return r;
}

void flip_modes(MechanismRecord& r, const VectorXd& sign) {
  const Eigen::DiagonalMatrix<double, Eigen::Dynamic> S(sign);
  const Eigen::Index nb = sign.size();
  for (MatrixXd* m : {&r.M, &r.K}) *m = S * *m * S;
  for (MatrixXd* m :
       {&r.Kg1, &r.Kg2})  // nδ × nδ blocks stacked by rows (several coordinates: several)
    for (Eigen::Index b = 0; b < m->rows() / nb; ++b)
      m->middleRows(b * nb, nb) = S * m->middleRows(b * nb, nb) * S;
  for (std::vector<MatrixXd>* ms : {&r.G1, &r.H})
    for (MatrixXd& m : *ms) m = S * m * S;
  for (MatrixXd* m : {&r.g1, &r.g2}) *m = S * *m;
  for (MatrixXd& m : r.m1) m = S * m;
  for (MatrixXd& m : r.m2) m = S * m;
  r.Y = r.Y * S;
  const int nd = static_cast<int>(sign.size());
  if (r.Y2.cols() > 0)  // each output's Hessian in δ: S Y2_k S
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) r.Y2.col(i * nd + j) *= sign(i) * sign(j);
  r.prestress_force = r.prestress_force * S;
  for (int k = 0; k < r.K3.rows() && r.K3.cols() == nd * nd; ++k)  // each index's sign
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) r.K3(k, i * nd + j) *= sign(k) * sign(i) * sign(j);
  for (int kl = 0; kl < r.K4.rows() && r.K4.cols() == nd * nd; ++kl)
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j)
        r.K4(kl, i * nd + j) *= sign(kl / nd) * sign(kl % nd) * sign(i) * sign(j);
  r.load_f = r.load_f * S;
  for (MatrixXd& m : r.load_tau_delta) m = m * S;
  for (MatrixXd& m : r.load_K) m = S * m * S;
  r.psi = r.psi * S;
  for (MatrixXd& m : r.psi_theta) m = m * S;
}

}  // namespace gmp
