#include "builder/veering.hpp"

#include <algorithm>
#include <cmath>

#include "builder/saddle.hpp"
#include "common/error.hpp"

namespace gmp {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Sparse = Model::Sparse;

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double smoothstep_slope(double t) { return (t <= 0.0 || t >= 1.0) ? 0.0 : 6.0 * t * (1.0 - t); }

/// The load paths a_p (n × n_p: the external loads, then −M ρ,θ and −M ρ,θθ) and their
/// θ-derivatives.
void load_paths(const PointModel& p, MatrixXd* a, MatrixXd* da) {
  GMP_VERIFY(p.coordinates() == 1,
             p.where() << ": veering pairs are turned for one rigid coordinate only");
  const MatrixXd inertial = inertial_loads(p);
  *a = (MatrixXd(p.M.rows(), p.load_f.cols() + 2) << p.load_f, inertial).finished();
  *da = (MatrixXd(p.M.rows(), p.load_f.cols() + 2) << p.load_df[0], -(p.M * p.rho.q2.col(0)),
         -(p.M * p.rho.q3.col(0)))
            .finished();
}

/// The coupling that turning a pair (eigenvalues λ) by β* leaves between its vectors, over their
/// mean eigenvalue: ½ |sin 2β*| (λ_j − λ_i) / λ̄.
double coupling(double beta_star, const Eigen::Vector2d& lambda) {
  return 0.5 * std::abs(std::sin(2 * beta_star)) * (lambda(1) - lambda(0)) /
         (0.5 * (lambda(0) + lambda(1)));
}

}  // namespace

Veering rotate_veering_pairs(const PointModel& p, RawModes& raw, const VeeringOptions& o) {
  const int nev = static_cast<int>(raw.phi.cols());
  Veering v;
  v.pair_of.assign(nev, -1);
  v.tangled.assign(nev, false);
  MatrixXd a, da;
  load_paths(p, &a, &da);
  MatrixXd phi = raw.phi;
  for (int i = 0; i < nev; ++i) phi.col(i) /= std::sqrt(phi.col(i).dot(p.M * phi.col(i)));
  const VectorXd hz = raw.lambda.cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
  for (int i = 0; i + 1 < nev; ++i) {
    const int j = i + 1;
    if (!(hz(j) < (1.0 + o.cluster_gap) * hz(i))) continue;
    MatrixXd pair(phi.rows(), 2);
    pair << phi.col(i), phi.col(j);
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    for (int q = 0; q < a.cols(); ++q) {
      if (!path_sees(a.col(q), pair)) continue;
      const Eigen::Vector2d u = pair.transpose() * a.col(q);
      P += u * u.transpose() / u.squaredNorm();
    }
    const double trace = P.trace();
    if (!(trace > 0.0)) continue;  // no load sees the pair
    const double d = P(0, 0) - P(1, 1), c = P(0, 1), root = std::sqrt(d * d + 4 * c * c);
    const bool degenerate = hz(j) < (1.0 + 1e-9) * hz(i);
    if (!degenerate && root < o.min_separation * trace) continue;
    const double minor = 0.5 * (trace - root) / trace;  // P's smaller eigenvalue over its trace
    VeeringPair vp;
    vp.i = i;
    vp.j = j;
    vp.phi = pair;
    vp.lambda << raw.lambda(i), raw.lambda(j);
    vp.beta_star =
        std::abs(d) > 1e-300 ? 0.5 * std::atan(2 * c / d) : (c >= 0 ? M_PI / 4 : -M_PI / 4);
    vp.degenerate = degenerate;
    // The three blends: the mixing |β*|, P's minor eigenvalue m, the coupling κ that turning
    // leaves between the vectors (ψ_aᵀ K ψ_b over the mean eigenvalue).
    const double kappa = coupling(vp.beta_star, vp.lambda);
    const double t = (std::abs(vp.beta_star) - o.blend_lo) / (o.blend_hi - o.blend_lo);
    const double tm = (o.minor_hi - minor) / (o.minor_hi - o.minor_lo);
    const double tk = (o.coupling_hi - kappa) / (o.coupling_hi - o.coupling_lo);
    vp.w_beta = smoothstep(t);
    vp.w_minor = smoothstep(tm);
    vp.w_coupling = smoothstep(tk);
    vp.weight = degenerate ? 1.0 : vp.w_beta * vp.w_minor * vp.w_coupling;
    if (vp.weight == 0.0)
      continue;  // nearly pure, seen on both sides, or distinct: the plain eigenvectors are kept
    if (!degenerate) {
      vp.beta_slope = smoothstep_slope(t) / (o.blend_hi - o.blend_lo);
      vp.minor_slope = -smoothstep_slope(tm) / (o.minor_hi - o.minor_lo);
      vp.coupling_slope = -smoothstep_slope(tk) / (o.coupling_hi - o.coupling_lo);
    }
    if (v.pair_of[i] >= 0) {  // i mixes with both neighbours: left plain, an error if kept
      const VeeringPair& before = v.pairs[v.pair_of[i]];
      v.tangled[before.i] = v.tangled[i] = v.tangled[j] = true;
      continue;
    }
    v.pair_of[i] = v.pair_of[j] = static_cast<int>(v.pairs.size());
    v.pairs.push_back(vp);
  }
  // Undo every pair with a tangled member (both its vectors stay plain), then turn the rest.
  for (const VeeringPair& vp : v.pairs)
    if (v.tangled[vp.i] || v.tangled[vp.j]) v.pair_of[vp.i] = v.pair_of[vp.j] = -1;
  for (int k = 0; k < static_cast<int>(v.pairs.size()); ++k) {
    const VeeringPair& vp = v.pairs[k];
    if (v.pair_of[vp.i] != k || v.pair_of[vp.j] != k) continue;
    const double beta = vp.weight * vp.beta_star, cs = std::cos(beta), sn = std::sin(beta);
    raw.phi.col(vp.i) = cs * vp.phi.col(0) + sn * vp.phi.col(1);
    raw.phi.col(vp.j) = -sn * vp.phi.col(0) + cs * vp.phi.col(1);
  }
  return v;
}

MatrixXd veering_pair_derivatives(const PointModel& p, const VeeringPair& vp) {
  GMP_VERIFY(p.coordinates() == 1,
             p.where() << ": veering pairs are turned for one rigid coordinate only");
  const Sparse& dK = p.dK[0];
  const Sparse& dB = p.dB[0];
  const int n = static_cast<int>(p.M.rows());
  const Sparse& M = p.M;
  const Sparse& K = p.K;
  const double scale = std::max(K.coeffs().cwiseAbs().maxCoeff(), 1e-300);
  const MatrixXd border = M * vp.phi;
  // 1. Each plain vector's part outside the pair, and its multipliers.
  MatrixXd y(n, 2), mu(p.B.rows(), 2);
  for (int c = 0; c < 2; ++c) {
    const Sparse A = K - vp.lambda(c) * M;
    const VectorXd& x = vp.phi.col(c);
    mu.col(c) = multipliers(p.B, -(A * x));
    y.col(c) = bordered_solve(A, p.B, border, -(dK * x) - dB.transpose() * mu.col(c), -(dB * x),
                              scale, p.where(), "veering pair");
  }
  const VectorXd &phi_i = vp.phi.col(0), &phi_j = vp.phi.col(1);
  // 2. The plain pair's own rate (undefined when degenerate, and not needed: turned fully) and
  //    the eigenvalues' derivatives λ' = φᵀ dK φ + 2 μᵀ dB φ.
  double a = 0.0;
  if (!vp.degenerate)
    a = -(phi_j.dot(dK * phi_i) + mu.col(0).dot(dB * phi_j) + mu.col(1).dot(dB * phi_i)) /
        (vp.lambda(1) - vp.lambda(0));
  Eigen::Vector2d dlambda;
  for (int c = 0; c < 2; ++c)
    dlambda(c) = vp.phi.col(c).dot(dK * vp.phi.col(c)) + 2 * mu.col(c).dot(dB * vp.phi.col(c));
  // 3. The separating basis's rate ω, from d/dθ (ψ_aᵀ W ψ_b) = 0.
  const double cs_ = std::cos(vp.beta_star), sn_ = std::sin(vp.beta_star);
  const VectorXd psa = cs_ * phi_i + sn_ * phi_j, psb = -sn_ * phi_i + cs_ * phi_j;
  const VectorXd ya = cs_ * y.col(0) + sn_ * y.col(1), yb = -sn_ * y.col(0) + cs_ * y.col(1);
  MatrixXd paths, dpaths;
  load_paths(p, &paths, &dpaths);
  // dPaa, dPbb: the diagonal's θ-derivatives (ω drops out of them), for the blend in P's minor
  // eigenvalue; the trace (the paths that see the pair) is constant.
  double Paa = 0, Pbb = 0, num = 0, dPaa = 0, dPbb = 0, trace = 0;
  for (int q = 0; q < paths.cols(); ++q) {
    if (!path_sees(paths.col(q), vp.phi)) continue;
    const double ua = paths.col(q).dot(psa), ub = paths.col(q).dot(psb);
    const double va = paths.col(q).dot(ya), vb = paths.col(q).dot(yb);
    const double dua = dpaths.col(q).dot(psa), dub = dpaths.col(q).dot(psb);
    const double s = ua * ua + ub * ub, ds = 2 * (ua * (dua + va) + ub * (dub + vb));
    const double w = 1.0 / s, dw = -ds / (s * s);
    Paa += w * ua * ua;
    Pbb += w * ub * ub;
    num += w * (va * ub + ua * vb + dua * ub + ua * dub) + dw * ua * ub;
    dPaa += 2 * w * ua * (va + dua) + dw * ua * ua;
    dPbb += 2 * w * ub * (vb + dub) + dw * ub * ub;
    trace += 1.0;
  }
  GMP_VERIFY(std::abs(Paa - Pbb) > 0.2 * (Paa + Pbb),
             p.where() << ": the pair at " << std::sqrt(std::max(vp.lambda(0), 0.0)) / (2 * M_PI)
                       << " and " << std::sqrt(std::max(vp.lambda(1), 0.0)) / (2 * M_PI)
                       << " Hz does not separate into what the loads see and what they do not");
  const double omega = num / (Paa - Pbb);
  // 4. The blended pair.
  // 4. The pair turns at a + β', β = w β* with w = w_β w_m w_κ: β' = w' β* + w β*', β*' = ω − a,
  //    and w' from the three blends' slopes (m' from P's diagonal, κ' from β*' and λ').
  double rate =
      omega;  // degenerate: turned fully, β + the plain angle turns with the separating basis
  if (!vp.degenerate) {
    const double dbeta_star = omega - a, sign = vp.beta_star < 0 ? -1.0 : 1.0,
                 ab = std::abs(vp.beta_star);
    const double dminor = (Paa < Pbb ? dPaa : dPbb) / trace;
    const double mean = 0.5 * (vp.lambda(0) + vp.lambda(1)),
                 dmean = 0.5 * (dlambda(0) + dlambda(1));
    const double r = (vp.lambda(1) - vp.lambda(0)) / mean;
    const double dr =
        ((dlambda(1) - dlambda(0)) * mean - (vp.lambda(1) - vp.lambda(0)) * dmean) / (mean * mean);
    const double dkappa = std::cos(2 * ab) * sign * dbeta_star * r + 0.5 * std::sin(2 * ab) * dr;
    const double dw = vp.beta_slope * sign * dbeta_star * vp.w_minor * vp.w_coupling +
                      vp.w_beta * vp.minor_slope * dminor * vp.w_coupling +
                      vp.w_beta * vp.w_minor * vp.coupling_slope * dkappa;
    rate = a + dw * vp.beta_star + vp.weight * dbeta_star;
  }
  const double beta = vp.weight * vp.beta_star, cs = std::cos(beta), sn = std::sin(beta);
  const VectorXd pA = cs * phi_i + sn * phi_j, pB = -sn * phi_i + cs * phi_j;
  MatrixXd out(n, 2);
  out.col(0) = cs * y.col(0) + sn * y.col(1) + rate * pB;
  out.col(1) = -sn * y.col(0) + cs * y.col(1) - rate * pA;
  return out;
}

}  // namespace gmp
