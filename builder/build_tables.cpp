// The computations on records that the build's steps share (build_tables.hpp).
#include "builder/build_tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/error.hpp"

namespace gmp::build {

/// Per column j: Ψa_jᵀ M Ψb_j (the sign that makes b follow a) and the mass-weighted MAC.
void compare(const Model::Sparse& M, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
             Eigen::VectorXd* sign, Eigen::VectorXd* mac) {
  const Eigen::MatrixXd Mb = M * b;
  sign->resize(a.cols());
  mac->resize(a.cols());
  for (int j = 0; j < a.cols(); ++j) {
    const double ab = a.col(j).dot(Mb.col(j));
    (*sign)(j) = ab < 0 ? -1.0 : 1.0;
    (*mac)(j) = ab * ab / (a.col(j).dot(M * a.col(j)) * b.col(j).dot(Mb.col(j)));
  }
}

/// A record's tables in one row, as refinement interpolates them: M K, per coordinate i its G1_i
/// H_ii Kg1_i Kg2_ii (nδ² each, row-major), per coordinate g1_i g2_ii (nδ each), then m1's first
/// column Ψ,0ᵀMρ,0 (nδ), m0_00, dm0_0,00, per output its y0 and its row of Y (1 + nδ), per external
/// load its Ψᵀf (nδ). With one coordinate: M K G1 H Kg1 Kg2 g1 g2 m1 m0 dm0, outputs, loads.
size_t flat_size(int nd, int n_out, int n_load, int s) {
  return (2 + 4 * s) * nd * nd + (2 * s + 1) * nd + 2 + n_out * (1 + nd) + n_load * nd;
}
std::vector<double> flatten(const MechanismRecord& r) {
  const int s = static_cast<int>(r.G1.size()), nd = static_cast<int>(r.M.rows());
  std::vector<double> f;
  auto put = [&f](const Eigen::Ref<const Eigen::MatrixXd>& m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) f.push_back(m(i, j));
  };
  put(r.M);
  put(r.K);
  for (int i = 0; i < s;
       ++i) {  // Kg1, Kg2: nδ × nδ blocks stacked by rows, per coordinate and per pair
    put(r.G1[i]);
    put(r.H[i * s + i]);
    put(r.Kg1.middleRows(i * nd, nd));
    put(r.Kg2.middleRows(pair_index(i, i, s) * nd, nd));
  }
  for (int i = 0; i < s; ++i) {
    put(r.g1.col(i).transpose());
    put(r.g2.col(pair_index(i, i, s)).transpose());
  }
  put(r.m1[0].col(0).transpose());
  f.push_back(r.m0(0, 0));
  f.push_back(r.dm0[0](0, 0));
  for (int i = 0; i < r.Y.rows(); ++i) {
    f.push_back(r.y0(i));
    for (int j = 0; j < r.Y.cols(); ++j) f.push_back(r.Y(i, j));
  }
  put(r.load_f);
  return f;
}
/// What refinement measures at a point, from its flattened row: every output's quasi-static
/// response y0 + Y δ to the rigid motion's inertial loads, per coordinate i at its largest rate Ω_i
/// and acceleration α_i over the run, δ = Ke⁻¹ f for (Ke, f) = (K + Ω_i² (Kg2_ii − H_ii), −Ω_i² g2_ii)
/// and (K + α_i (G1_i + Kg1_i), −α_i g1_i), and Y δ for each external load at unit amplitude with
/// each Ke (the slider beam's tip load, where the rigid motion loads nothing). These do not depend
/// on the modes' basis, which may turn fast inside the span (the inertial modes near the extended
/// dead centre) with no effect on the response: measured on the tables themselves, or with the
/// eigenvalues of (K + Ω² (Kg2 − H), M) among the measures, refinement spent its points there and
/// did worse than a uniform grid.
std::vector<double> invariants(const double* f, int nd, int n_out, int n_load, int s,
                               const std::vector<double>& rate, const std::vector<double>& accel) {
  using Eigen::Map;
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int q = nd * nd;
  const Map<const RowMat> K(f + q, nd, nd);
  const double* out = f + (2 + 4 * s) * q + (2 * s + 1) * nd + 2;
  const double* loads = out + n_out * (1 + nd);
  std::vector<double> v;
  for (int i = 0; i < s; ++i) {
    const double* b = f + (2 + 4 * i) * q;
    const Map<const RowMat> G1(b, nd, nd), H(b + q, nd, nd), Kg1(b + 2 * q, nd, nd),
        Kg2(b + 3 * q, nd, nd);
    const Map<const Eigen::VectorXd> g1(f + (2 + 4 * s) * q + 2 * i * nd, nd),
        g2(f + (2 + 4 * s) * q + (2 * i + 1) * nd, nd);
    const double w2 = rate[i] * rate[i], a = accel[i];
    const Eigen::MatrixXd Kw = K + w2 * (Kg2 - H), Ka = K + a * (G1 + Kg1);
    const Eigen::VectorXd d1 = Kw.partialPivLu().solve(-w2 * g2),
                          d2 = Ka.partialPivLu().solve(-a * g1);
    for (const Eigen::VectorXd* d : {&d1, &d2})
      for (int k = 0; k < n_out; ++k) {
        const double* row = out + k * (1 + nd);
        v.push_back(row[0] + Map<const Eigen::VectorXd>(row + 1, nd).dot(*d));
      }
    for (const Eigen::MatrixXd* Ke : {&Kw, &Ka})
      for (int l = 0; l < n_load; ++l) {
        const Eigen::VectorXd d =
            Ke->partialPivLu().solve(Map<const Eigen::VectorXd>(loads + l * nd, nd));
        for (int k = 0; k < n_out; ++k)
          v.push_back(Map<const Eigen::VectorXd>(out + k * (1 + nd) + 1, nd).dot(d));
      }
  }
  return v;
}

/// A point's modes in few numbers, to track their signs between neighbours without Ψ: the rows of Ψ
/// and of MΨ at up to 64 DOFs spread over the model (all of them for a small model), [2r × nδ]
/// row-major. Σ_rows (MΨ_a)(Ψ_b) + (Ψ_a)(MΨ_b) is then Ψ_aᵀMΨ_b sampled, whose sign between
/// neighbours, where Ψ_b ≈ ±Ψ_a, is that of the full product.
std::vector<double> fingerprint(const MechanismRecord& r, const Model::Sparse& M) {
  const Eigen::Index n = r.psi.rows(), rows = std::min<Eigen::Index>(n, 64);
  const Eigen::MatrixXd MP = M * r.psi;
  std::vector<double> f;
  for (const Eigen::MatrixXd* m : {&r.psi, &MP})
    for (Eigen::Index k = 0; k < rows; ++k)
      for (Eigen::Index j = 0; j < m->cols(); ++j) f.push_back((*m)(k * n / rows, j));
  return f;
}
/// The sign per mode that makes b's fingerprint (at `at` in its row) follow a's.
Eigen::VectorXd fingerprint_sign(const double* a, const double* b, int rows, int nd) {
  Eigen::VectorXd sign(nd);
  for (int j = 0; j < nd; ++j) {
    double ab = 0.0;
    for (int k = 0; k < rows; ++k)
      ab += a[(rows + k) * nd + j] * b[k * nd + j] + a[k * nd + j] * b[(rows + k) * nd + j];
    sign(j) = ab < 0 ? -1.0 : 1.0;
  }
  return sign;
}
/// A flattened row (flatten, then a fingerprint of `rows`) with its modes' signs changed by `sign`.
void flip_flat(std::vector<double>& f, const Eigen::VectorXd& sign, int nd, int n_out, int n_load,
               int s, int rows) {
  const int q = nd * nd;
  size_t at = 0;
  for (int m = 0; m < 2 + 4 * s; ++m, at += q)  // the squares: S A S
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) f[at + i * nd + j] *= sign(i) * sign(j);
  for (int v = 0; v < 2 * s + 1; ++v, at += nd)  // g1_i g2_ii, m1: S v
    for (int i = 0; i < nd; ++i) f[at + i] *= sign(i);
  at += 2;                                       // m0, dm0
  for (int k = 0; k < n_out; ++k, at += 1 + nd)  // y0, then its row of Y: Y S
    for (int j = 0; j < nd; ++j) f[at + 1 + j] *= sign(j);
  for (int l = 0; l < n_load + 2 * rows; ++l, at += nd)  // Ψᵀf rows, the fingerprint's rows
    for (int j = 0; j < nd; ++j) f[at + j] *= sign(j);
}

/// Every rank's `mine`, concatenated in rank order, on every rank.
std::vector<double> all_gather(MPI_Comm comm, const std::vector<double>& mine) {
  int size;
  MPI_Comm_size(comm, &size);
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(size), offsets(size, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  int total = 0;
  for (int r = 0; r < size; ++r) offsets[r] = total, total += counts[r];
  std::vector<double> all(total);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
                 MPI_DOUBLE, comm);
  return all;
}

/// The mode set in words, for the log and the database's mode_set attribute.
std::string describe(const ModeSetOptions& mo, const ReductionSpec& red,
                     const std::string& coordinate) {
  std::string d = std::to_string(mo.eigenmodes) + " eigenmode" + (mo.eigenmodes == 1 ? "" : "s");
  if (mo.participation_min > 0 && mo.eigenmodes > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " (participation >= %g)", mo.participation_min);
    d += buf;
  }
  if (mo.inertial_static && mo.coordinates == 1)
    d += " + 2 inertial static modes (unit theta'' and theta'^2)";
  if (mo.inertial_static && mo.coordinates > 1)
    d += " + " + std::to_string(inertial_kept_count(mo)) +
         " inertial static modes (unit coordinate accelerations and "
         "rate products)";
  for (const std::string& name : red.static_loads) d += " + the static mode of " + name;
  d += !mo.stress_stiffening ? ", no stress stiffening"
       : mo.prestress_modal
           ? ", stress stiffening (modal: the strain energy's cubic and quartic terms in delta)"
       : mo.prestress_tangent ? ", stress stiffening (tangent)"
                              : ", stress stiffening (stress part)";
  if (mo.second_order_outputs) d += ", second-order outputs";
  if (mo.load_stiffening) d += ", load stiffening";
  if (red.basis != ReductionSpec::Basis::gmp)
    d += "; fixed basis: the modes at " + coordinate + " = " +
         (red.has_reference ? std::to_string(red.reference) : "its initial value") +
         (red.basis == ReductionSpec::Basis::fixed ? ", carried by the bodies' rotations"
                                                   : ", frozen in the world frame");
  return d;
}

/// The inertial loads in inertial_loads order, in words: one coordinate "theta''" and "theta'^2";
/// several "NAME''" per coordinate, then "NAME'^2" and "NAME1' NAME2'" per pair.
std::vector<std::string> inertial_names(const std::vector<RigidCoordinate>& c) {
  const int s = static_cast<int>(c.size());
  if (s == 1) return {"theta''", "theta'^2"};
  std::vector<std::string> out;
  for (int i = 0; i < s; ++i) out.push_back(c[i].name + "''");
  for (int i = 0; i < s; ++i)
    for (int j = i; j < s; ++j)
      out.push_back(i == j ? c[i].name + "'^2" : c[i].name + "' " + c[j].name + "'");
  return out;
}

/// What each mode is, in the order of the mode set (database_schema.hpp, /modes attribute kinds).
std::vector<std::string> mode_kinds(const ModeSetOptions& mo, const ReductionSpec& red,
                                    const std::vector<RigidCoordinate>& coords) {
  std::vector<std::string> k;
  for (int j = 1; j <= mo.eigenmodes; ++j) k.push_back("eigenmode " + std::to_string(j));
  if (mo.inertial_static) {
    const std::vector<std::string> names = inertial_names(coords);
    if (mo.inertial_kept.empty())
      for (const std::string& n : names) k.push_back("inertial " + n);
    else
      for (int j : mo.inertial_kept) k.push_back("inertial " + names.at(j));
  }
  for (const std::string& name : red.static_loads) k.push_back("static " + name);
  return k;
}

/// The tables that an invariant coordinate leaves unchanged, in one row: M K, then per coordinate
/// G1_i, per pair H_ij, g1, g2, m0, per coordinate m1_i and m2_i (row-major).
std::vector<double> invariant_tables(const MechanismRecord& r) {
  std::vector<double> f;
  auto put = [&f](const Eigen::MatrixXd& m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) f.push_back(m(i, j));
  };
  put(r.M);
  put(r.K);
  for (const Eigen::MatrixXd& m : r.G1) put(m);
  for (const Eigen::MatrixXd& m : r.H) put(m);
  put(r.g1);
  put(r.g2);
  put(r.m0);
  for (const Eigen::MatrixXd& m : r.m1) put(m);
  for (const Eigen::MatrixXd& m : r.m2) put(m);
  return f;
}

/// The check of the invariant coordinates (AxisSpec::invariant) once the modes are tracked: at the
/// 3 samples of an invariant axis, every other coordinate alike, each table of invariant_tables
/// agrees to 1e-3 of its largest entry over the grid (round-off: up to about 1e-5 on the two-link
/// arm, whose inertial static modes are ill-conditioned; tests/builder/test_several_coordinates.cpp).
/// Collective; the leaders (`leader`) hold the records at database rows `rows`.
/// @throws InputError naming the coordinate and the worst point if they do not agree.
void check_invariant_axes(MPI_Comm world, bool leader, const ReductionSpec& red, int nd,
                          const std::vector<int>& extent, const std::vector<int>& rows,
                          const std::vector<MechanismRecord>& recs, const std::string& input,
                          bool report) {
  const int S = static_cast<int>(extent.size());
  if (std::none_of(red.axes.begin(), red.axes.end(), [](const AxisSpec& x) { return x.invariant; }))
    return;
  std::vector<double> mine;
  std::vector<size_t> starts;
  size_t width = 0;
  if (leader)
    for (size_t r = 0; r < recs.size(); ++r) {
      const std::vector<double> f = invariant_tables(recs[r]);
      width = f.size();
      mine.push_back(rows[r]);
      mine.insert(mine.end(), f.begin(), f.end());
    }
  unsigned long w = width;
  MPI_Allreduce(MPI_IN_PLACE, &w, 1, MPI_UNSIGNED_LONG, MPI_MAX, world);
  const std::vector<double> got = all_gather(world, mine);
  std::map<int, std::vector<double>> table;  // by row
  for (size_t at = 0; at < got.size(); at += 1 + w)
    table[static_cast<int>(got[at])] =
        std::vector<double>(got.begin() + at + 1, got.begin() + at + 1 + w);
  // Each table's size, its largest entry over the grid; the tables' places in a row follow from nδ
  // and s alone (invariant_tables), the same on every rank, records or not.
  {
    const size_t q = static_cast<size_t>(nd) * nd, P = S * (S + 1) / 2;
    std::vector<size_t> lengths{q, q};
    for (int i = 0; i < S; ++i) lengths.push_back(q);
    for (int i = 0; i < S * S; ++i) lengths.push_back(q);
    lengths.insert(lengths.end(),
                   {static_cast<size_t>(nd) * S, nd * P, static_cast<size_t>(S) * S});
    for (int i = 0; i < S; ++i) lengths.push_back(static_cast<size_t>(nd) * S);
    if (S > 1)
      for (int i = 0; i < S; ++i) lengths.push_back(nd * P);
    starts.clear();
    size_t at = 0;
    for (size_t len : lengths) starts.push_back(at), at += len;
    GMP_VERIFY(at == w || table.empty(),
               "the invariant tables hold " << w << " values per point, expected " << at);
  }
  std::vector<int> which(w, 0);
  for (size_t t = 0; t < starts.size(); ++t)
    for (size_t k = starts[t]; k < (t + 1 < starts.size() ? starts[t + 1] : w); ++k)
      which[k] = static_cast<int>(t);
  std::vector<double> size(starts.size(), 0.0);
  for (const auto& [row, f] : table)
    for (size_t k = 0; k < f.size(); ++k) size[which[k]] = std::max(size[which[k]], std::abs(f[k]));
  for (int a = 0; a < S; ++a) {
    if (!red.axes[a].invariant) continue;
    int stride = 1;
    for (int i = a + 1; i < S; ++i) stride *= extent[i];
    double rel = 0.0;
    int worst_row = 0;
    for (const auto& [row, f] : table) {
      if ((row / stride) % extent[a] != 1) continue;  // the middle sample, against the two others
      for (int d : {-1, 1}) {
        const std::vector<double>& o = table.at(row + d * stride);
        for (size_t k = 0; k < f.size(); ++k) {
          const double e = std::abs(o[k] - f[k]) / std::max(size[which[k]], 1e-300);
          if (e > rel) rel = e, worst_row = row;
        }
      }
    }
    if (report)
      std::fprintf(
          stderr,
          "  invariant %s: the reduced matrices at its 3 samples agree to %.1e of their size\n",
          red.axes[a].coordinate.c_str(), rel);
    if (!(rel <= 1e-3))
      throw InputError(input + ": reduction.grid." + red.axes[a].coordinate +
                       ".invariant = true, but the reduced matrices "
                       "change with it by " +
                       std::to_string(rel) + " of their size (at database row " +
                       std::to_string(worst_row) +
                       "): it does not move the whole mechanism rigidly; give it a grid");
  }
}

}  // namespace gmp::build
