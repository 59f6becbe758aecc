#include "builder/mode_set.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <Eigen/SparseLU>

#include "builder/saddle.hpp"
#include "common/error.hpp"

namespace gmp {

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using Real = long double;  // extended precision for the polish of the eigensolver's results
using SparseL = Eigen::SparseMatrix<Real>;
using VectorL = Eigen::Matrix<Real, Eigen::Dynamic, 1>;

/// LU of the saddle-point matrix [[A/scale, Bᵀ], [B, 0]], in double or extended precision.
template <class T>
class SaddleLU {
 public:
  using Mat = Eigen::SparseMatrix<T>;
  using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  SaddleLU(const Mat& A, const Mat& B, double scale) : n_(A.rows()), scale_(scale) {
    std::vector<Eigen::Triplet<T>> t;
    for (int c = 0; c < A.outerSize(); ++c)
      for (typename Mat::InnerIterator it(A, c); it; ++it) t.emplace_back(it.row(), it.col(), it.value() / scale_);
    for (int c = 0; c < B.outerSize(); ++c)
      for (typename Mat::InnerIterator it(B, c); it; ++it) {
        t.emplace_back(n_ + it.row(), it.col(), it.value());
        t.emplace_back(it.col(), n_ + it.row(), it.value());
      }
    Mat S(n_ + B.rows(), n_ + B.rows());
    S.setFromTriplets(t.begin(), t.end());
    lu_.compute(S);
    GMP_VERIFY(lu_.info() == Eigen::Success, "the constrained system is singular");
  }
  /// x of [[A, Bᵀ], [B, 0]] [x; m] = [r1; r2].
  Vec solve(const Vec& r1, const Vec& r2) const {
    Vec rhs(n_ + r2.size());
    rhs << r1 / scale_, r2;
    return lu_.solve(rhs).head(n_);
  }

 private:
  int n_;
  T scale_;
  Eigen::SparseLU<Mat, Eigen::COLAMDOrdering<int>> lu_;
};

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double smoothstep_slope(double t) { return (t <= 0.0 || t >= 1.0) ? 0.0 : 6.0 * t * (1.0 - t); }

/// Bilinear loaded-part mass ∫_θ^L ρA x y ds, by polarization of the kinetic-energy split.
double loaded_mass(const HermiteBeam& beam, double theta, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& y) {
  return 0.25 * (beam.kinetic_energy_split(x + y, theta).second -
                 beam.kinetic_energy_split(x - y, theta).second);
}
double loaded_fraction(const HermiteBeam& beam, double theta, const Eigen::VectorXd& x) {
  const auto [u, l] = beam.kinetic_energy_split(x, theta);
  return l / (u + l);
}

struct Candidate {
  Eigen::VectorXd phi;
  double lambda = 0.0, fraction = 0.0, weight = 0.0;
  int i = -1, j = -1;  ///< raw indices: i alone (plain) or the pair (i, j) it was rotated from
  bool first = true;   ///< which column of the rotated pair
  double beta_star = 0.0;
  bool degenerate = false;
};

}  // namespace

std::string describe_mode_set(int eigenmodes, const std::vector<std::string>& static_names) {
  std::ostringstream os;
  os << eigenmodes << " loaded eigenmode" << (eigenmodes == 1 ? "" : "s");
  for (const auto& s : static_names) os << " + static mode '" << s << "'";
  return os.str();
}

ModeSet build_mode_set(const HermiteBeam& beam, double theta, const RawModes& raw,
                       const ModeSelection& sel) {
  const int n = beam.n_dof(), nev = raw.phi.cols();
  GMP_VERIFY(raw.phi.rows() == n && raw.lambda.size() == nev, "raw modes have the wrong shape");
  const Sparse& M = beam.mass();
  const Sparse& K = beam.stiffness();
  const Sparse B = beam.slider_constraint(theta, 0), Bt = beam.slider_constraint(theta, 1);
  const int tip = beam.tip_w_dof();

  // 1. Polish each eigenpair by two steps of inverse iteration on the full constrained system
  //    in extended precision, then round to double. The eigensolver's result depends on its
  //    tolerance and parallel layout at the 1e-13 level (a veering pair's vectors are
  //    ill-conditioned); after the polish the inputs of everything below agree to the last bit
  //    or so, which keeps databases built on different partitions equal to ~1e-14.
  //    Exactly degenerate pairs are made M-orthogonal again. Then mass-normalize, fix a
  //    deterministic sign, classify.
  Eigen::MatrixXd phi = raw.phi;
  Eigen::VectorXd lambda = raw.lambda;
  const double scale = K.coeffs().cwiseAbs().maxCoeff();
  {
    const SparseL Ml = M.cast<Real>(), Kl = K.cast<Real>(), Bl = B.cast<Real>();
    std::vector<VectorL> done;
    for (int i = 0; i < nev; ++i) {
      VectorL x = phi.col(i).cast<Real>();
      Real lam = lambda(i);
      const Real sigma = lam * (1.0L - 1e-7L);
      const SaddleLU<Real> lu(Kl - sigma * Ml, Bl, scale);
      for (int it = 0; it < 2; ++it) {
        x = lu.solve(Ml * x, VectorL::Zero(2));
        for (int j = i - 1; j >= 0 && lambda(i) < (1.0 + 1e-9) * lambda(j); --j)
          x -= done[j] * done[j].dot(Ml * x);  // Gram–Schmidt within a degenerate group
        x /= std::sqrt(x.dot(Ml * x));
      }
      lam = x.dot(Kl * x);
      done.push_back(x);
      phi.col(i) = x.cast<double>();
      lambda(i) = static_cast<double>(lam);
    }
  }
  Eigen::VectorXd hz(nev), frac(nev);
  for (int i = 0; i < nev; ++i) {
    Eigen::Index at;
    phi.col(i).cwiseAbs().maxCoeff(&at);
    if (phi(at, i) < 0) phi.col(i) = -phi.col(i);
    hz(i) = std::sqrt(std::max(lambda(i), 0.0)) / (2 * M_PI);
    frac(i) = loaded_fraction(beam, theta, phi.col(i));
  }

  // 2. Clusters (pairs) and their rotation. Two neighbours closer than cluster_gap form a pair
  //    when they are mixed enough to be rotated at all (w > 0) or exactly degenerate; a mode that
  //    would pair with both of its neighbours is refused.
  struct Pair {
    double beta_star = 0.0, weight = 0.0;
    bool degenerate = false;
  };
  std::vector<int> partner(nev, -1);
  std::vector<Pair> pair_of(nev);
  std::vector<bool> tangled(nev, false);
  for (int i = 0; i + 1 < nev; ++i) {
    if (!(hz(i + 1) < (1.0 + sel.cluster_gap) * hz(i))) continue;
    const int j = i + 1;
    const double c11 = loaded_mass(beam, theta, phi.col(i), phi.col(i));
    const double c22 = loaded_mass(beam, theta, phi.col(j), phi.col(j));
    const double c12 = loaded_mass(beam, theta, phi.col(i), phi.col(j));
    const double d = c11 - c22;
    // Only a pair whose loaded-part mass separates under rotation is a veering pair of the two
    // sides: the eigenvalues of the 2 × 2 C differ by `separation`. Two neighbours that live on
    // the same side (common among high modes, whose spacing falls below cluster_gap) have C
    // eigenvalues both near 1 or both near 0; their plain eigenvectors are well defined (the
    // frequencies differ by several per cent) and no rotation could make one of them loaded.
    const double separation = std::sqrt(d * d + 4 * c12 * c12);
    const bool degenerate = hz(j) < (1.0 + 1e-9) * hz(i);
    if (!degenerate && separation < sel.min_separation) continue;
    Pair pr;
    pr.beta_star = std::abs(d) > 1e-300 ? 0.5 * std::atan(2 * c12 / d) : (c12 >= 0 ? M_PI / 4 : -M_PI / 4);
    pr.degenerate = degenerate;
    pr.weight = pr.degenerate ? 1.0
                              : smoothstep((std::abs(pr.beta_star) - sel.blend_lo) / (sel.blend_hi - sel.blend_lo));
    if (pr.weight == 0.0) continue;  // nearly pure: the plain eigenvectors are kept
    if (partner[i] >= 0) {  // i mixes with both neighbours: an error if one of them is selected
      tangled[i - 1] = tangled[i] = tangled[j] = true;
      continue;
    }
    partner[i] = j;
    partner[j] = i;
    pair_of[i] = pr;
  }
  std::vector<Candidate> cand;
  for (int i = 0; i < nev; ++i) {
    if (partner[i] < 0) {
      Candidate c;
      c.phi = phi.col(i);
      c.lambda = lambda(i);
      c.fraction = frac(i);
      c.i = i;
      cand.push_back(c);
    } else if (partner[i] > i) {
      const int j = partner[i];
      const Pair& pr = pair_of[i];
      const double beta = pr.weight * pr.beta_star, cs = std::cos(beta), sn = std::sin(beta);
      for (int col = 0; col < 2; ++col) {
        Candidate c;
        c.phi = col == 0 ? Eigen::VectorXd(cs * phi.col(i) + sn * phi.col(j))
                         : Eigen::VectorXd(-sn * phi.col(i) + cs * phi.col(j));
        c.lambda = c.phi.dot(K * c.phi);  // Rayleigh quotient (M-normalized)
        c.fraction = loaded_fraction(beam, theta, c.phi);
        c.weight = pr.weight;
        c.i = i;
        c.j = j;
        c.first = col == 0;
        c.beta_star = pr.beta_star;
        c.degenerate = pr.degenerate;
        cand.push_back(c);
      }
    }
  }

  // 3. Select the first k loaded modes by frequency.
  std::vector<int> loaded;
  for (int c = 0; c < static_cast<int>(cand.size()); ++c)
    if (cand[c].fraction > 0.5) loaded.push_back(c);
  std::stable_sort(loaded.begin(), loaded.end(),
                   [&](int a, int b) { return cand[a].lambda < cand[b].lambda; });
  ModeSet out;
  out.loaded_hz.resize(loaded.size());
  for (size_t c = 0; c < loaded.size(); ++c)
    out.loaded_hz(c) = std::sqrt(std::max(cand[loaded[c]].lambda, 0.0)) / (2 * M_PI);
  const int k = sel.eigenmodes;
  if (static_cast<int>(loaded.size()) < k) {
    out.need_more_modes = true;
    return out;
  }
  int highest_raw = -1;
  for (int c = 0; c < k; ++c) {
    const Candidate& m = cand[loaded[c]];
    highest_raw = std::max({highest_raw, m.i, m.j});
    GMP_VERIFY(!tangled[m.i] && (m.j < 0 || !tangled[m.j]),
               "theta = " << theta << ": the selected mode at " << hz(m.i)
                          << " Hz mixes with both of its neighbours; clusters of more than two modes are "
                             "not supported (refine the mesh or keep fewer modes)");
  }
  if (highest_raw + 1 >= nev) {  // the next mode, which may pair with the last one kept, is unknown
    out.need_more_modes = true;
    return out;
  }

  // 4. Eigenmodes with their sensitivities.
  const int ns = static_cast<int>(sel.static_dofs.size()), nd = k + ns;
  out.psi.resize(n, nd);
  out.psi_theta.resize(n, nd);
  out.loaded_fraction.resize(nd);
  out.rotation.resize(nd);
  // P⊥-part of an eigenvector's derivative: the bordered solve with every column of `border`
  // (the vector itself, or its pair) held M-orthogonal; μ is the vector's slider reaction.
  auto derivative = [&](const Eigen::VectorXd& p, double lam, const Eigen::MatrixXd& border,
                        Eigen::VectorXd* mu_out) {
    const Sparse A = K - lam * M;
    const Eigen::VectorXd mu = multipliers(B, -(A * p));
    if (mu_out) *mu_out = mu;
    return bordered_solve(A, B, M * border, -(Bt.transpose() * mu), -(Bt * p), scale, theta,
                          "eigenmode");
  };
  for (int c = 0; c < k; ++c) {
    const Candidate& m = cand[loaded[c]];
    const Eigen::VectorXd p = m.phi;
    Eigen::VectorXd dp;
    if (m.j < 0) {
      dp = derivative(p, m.lambda, p, nullptr);
    } else {
      // A rotated pair φ_A = cos β φi + sin β φj, φ_B = −sin β φi + cos β φj, β = w(β*) β*.
      // Its derivative is the part outside the pair's subspace (well conditioned: bordered by
      // both vectors) plus a rotation rate within it, rate = (1 − g) a + g ω_C, where a is the
      // plain eigenvectors' rate (∝ 1/(λj − λi), not needed when fully rotated), ω_C the rate of
      // the loaded/unloaded basis that diagonalizes C (from ψaᵀ M_L ψb ≡ 0), and
      // g = w + s'(t) |β*| / (blend_hi − blend_lo).
      const Eigen::VectorXd pi = phi.col(m.i), pj = phi.col(m.j);
      Eigen::MatrixXd pair(n, 2);
      pair << pi, pj;
      Eigen::VectorXd mui, muj;
      const Eigen::VectorXd yi = derivative(pi, lambda(m.i), pair, &mui);
      const Eigen::VectorXd yj = derivative(pj, lambda(m.j), pair, &muj);
      const double t = (std::abs(m.beta_star) - sel.blend_lo) / (sel.blend_hi - sel.blend_lo);
      const double g = m.degenerate ? 1.0
                                    : m.weight + smoothstep_slope(t) * std::abs(m.beta_star) /
                                                     (sel.blend_hi - sel.blend_lo);
      double a = 0.0;
      if (g != 1.0)
        a = -(mui.dot(Bt * pj) + muj.dot(Bt * pi)) / (lambda(m.j) - lambda(m.i));
      const double cs_ = std::cos(m.beta_star), sn_ = std::sin(m.beta_star);
      const Eigen::VectorXd psa = cs_ * pi + sn_ * pj, psb = -sn_ * pi + cs_ * pj;
      const Eigen::VectorXd ya = cs_ * yi + sn_ * yj, yb = -sn_ * yi + cs_ * yj;
      const double caa = loaded_mass(beam, theta, psa, psa), cbb = loaded_mass(beam, theta, psb, psb);
      GMP_VERIFY(std::abs(caa - cbb) > 0.2, "theta = " << theta << ": the pair at " << hz(m.i) << " and "
                                                      << hz(m.j) << " Hz does not separate into loaded and unloaded parts");
      const double omega_c = (loaded_mass(beam, theta, ya, psb) + loaded_mass(beam, theta, psa, yb)) / (caa - cbb);
      const double rate = (1.0 - g) * a + g * omega_c;
      const double beta = m.weight * m.beta_star, cs = std::cos(beta), sn = std::sin(beta);
      const Eigen::VectorXd pA = cs * pi + sn * pj, pB = -sn * pi + cs * pj;
      if (m.first)
        dp = cs * yi + sn * yj + rate * pB;
      else
        dp = -sn * yi + cs * yj - rate * pA;
    }
    const double sign = p(tip) < 0 ? -1.0 : 1.0;
    out.psi.col(c) = sign * p;
    out.psi_theta.col(c) = sign * dp;
    out.loaded_fraction(c) = m.fraction;
    out.rotation(c) = m.weight;
  }

  // 5. Static constraint modes: unit displacement at their DOF. The eigensolver side's solution
  //    is refined twice on the full system in extended precision (same reason as the polish);
  //    the sensitivity comes from the same system in double precision.
  GMP_VERIFY(raw.statics.cols() == ns, "expected " << ns << " static responses");
  if (ns > 0) {
    const SparseL Kl = K.cast<Real>(), Bl = B.cast<Real>();
    const SaddleLU<Real> refine(Kl, Bl, scale);
    const SaddleLU<double> sensitivity(K, B, scale);
    const Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic> Bd(Bl);
    const Eigen::Matrix<Real, 2, 2> BBt = Bd * Bd.transpose();
    for (int s = 0; s < ns; ++s) {
      const int dof = sel.static_dofs[s];
      Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
      f(dof) = 1.0;
      VectorL xl = raw.statics.col(s).cast<Real>();
      const VectorL fl = f.cast<Real>();
      for (int it = 0; it < 2; ++it) {
        const VectorL r = fl - Kl * xl;
        const Eigen::Matrix<Real, 2, 1> mu0 = BBt.ldlt().solve(Bl * r);
        xl += refine.solve(r - Bl.transpose() * mu0, -(Bl * xl));
      }
      const Eigen::VectorXd x = xl.cast<double>();
      const Eigen::VectorXd mu = multipliers(B, f - K * x);
      const Eigen::VectorXd dx = sensitivity.solve(-(Bt.transpose() * mu), -(Bt * x));
      GMP_VERIFY(std::abs(x(dof)) > 0, "theta = " << theta << ": static mode with zero displacement at its DOF");
      out.psi.col(k + s) = x / x(dof);
      out.psi_theta.col(k + s) = dx / x(dof) - x * (dx(dof) / (x(dof) * x(dof)));
      out.loaded_fraction(k + s) = loaded_fraction(beam, theta, x);
      out.rotation(k + s) = 0.0;
    }
  }
  return out;
}

}  // namespace gmp
