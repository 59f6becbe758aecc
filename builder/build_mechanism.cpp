#include "builder/build_mechanism.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "builder/checkpoint.hpp"
#include "builder/collective.hpp"
#include "builder/database_writer.hpp"
#include "builder/mechanism_point.hpp"
#include "builder/point_solver.hpp"
#include "builder/refinement.hpp"
#include "builder/veering.hpp"
#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "common/interpolation.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "common/progress.hpp"
#include "common/tensor_grid.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

namespace {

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

}  // namespace

MechanismSpec check_mechanism_build(const MechanismBuild& b) {
  MechanismSpec spec = read_mechanism(b.input, b.sets);
  const ReductionSpec& red = spec.reduction;
  if (!red.present)
    throw InputError(
        b.input +
        ": no [reduction] section: gmp-build needs grid_points, eigenmodes and a range "
        "(or periodic = true)");
  if (spec.coordinates.size() > 1) {  // a tensor grid: what it does not do yet
    const std::string what =
        b.input + ": with " + std::to_string(spec.coordinates.size()) + " rigid coordinates ";
    if (b.split_breaks || b.grid_points > 0)
      throw InputError(
          what +
          "the grid is each coordinate's [reduction.grid.NAME] (--split-nodes and --grid-points "
          "are for one coordinate; --refine-tol refines each axis)");
    if (red.eigen_frequency_max > 0)
      throw InputError(
          what + "reduction.eigen_frequency_max is not supported yet: give reduction.eigenmodes");
    if (red.basis != ReductionSpec::Basis::gmp)
      throw InputError(what +
                       "reduction.basis must be \"gmp\" (the fixed basis is for one coordinate)");
    if (red.participation == ReductionSpec::Participation::paths)
      throw InputError(
          what +
          "reduction.participation must be \"none\" (the choice by participation turns veering "
          "pairs, for one coordinate only)");
    if (red.stress_stiffening && red.prestress != ReductionSpec::Prestress::stress)
      throw InputError(
          what +
          "stress stiffening takes the stress part alone: set reduction.prestress = \"stress\" "
          "(or stress_stiffening = false)");
  }
  if (!spec.force_elements.empty())
    throw InputError(b.input +
                     ": force elements between bodies are not reduced yet for mechanisms");
  if (b.split_breaks) {
    const RigidCoordinate c = Mechanism(spec).rigid_coordinates().at(0);
    if (red.periodic || c.breaks.empty())
      throw InputError(
          "--split-nodes: coordinate " + c.name + " of " + b.input +
          " has no breaks to split (a sliding joint's coordinate has: the beam's element nodes)");
  }
  return spec;
}

void build_mechanism(MPI_Comm world, const MechanismBuild& b) {
  const double t_start = MPI_Wtime();
  int rank, size;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &size);

  // 1. The input and its reduction.
  const MechanismSpec spec = check_mechanism_build(b);
  const ReductionSpec& red = spec.reduction;
  const Mechanism model(spec);
  const std::vector<RigidCoordinate> coords = model.rigid_coordinates();
  const int uniform = b.grid_points > 0 ? b.grid_points : red.grid_points;
  if (b.ranks_per_point < 1 || size % b.ranks_per_point)
    throw InputError("--ranks-per-point " + std::to_string(b.ranks_per_point) +
                     " does not divide the " + std::to_string(size) + " ranks");
  const int S = static_cast<int>(coords.size());
  Eigen::VectorXd z0, q0, v0;
  model.initial_pose(z0);
  model.initial_state(q0, v0);
  Eigen::VectorXd theta0(S);
  for (int i = 0; i < S; ++i) theta0(i) = q0(coords[i].dof);
  // Each axis's points: uniform, one period, or an invariant coordinate's 3 samples.
  std::vector<std::vector<double>> axes(S);
  for (int i = 0; i < S; ++i) {
    const AxisSpec& x = red.axes.at(i);
    const int n_a = S == 1 ? uniform : x.grid_points;
    for (int p = 0; p < n_a; ++p)
      axes[i].push_back(x.invariant    ? theta0(i) + (p - 1) * M_PI / 6
                        : x.periodic   ? x.range[0] + 2 * M_PI * p / n_a
                        : p == n_a - 1 ? x.range[1]
                                       : x.range[0] + (x.range[1] - x.range[0]) * p / (n_a - 1));
  }
  std::vector<double> grid = axes[0];
  // The breaks of the coordinate (a sliding joint's element nodes) split, on request or when
  // refining: refinement is then spent on the smooth variation, not on the kinks.
  const double span = red.periodic ? 2 * M_PI : red.range[1] - red.range[0];
  const double min_spacing = b.min_spacing > 0 ? b.min_spacing : 1e-4 * span;
  int split = 0;
  if ((b.split_breaks || b.refine_tol > 0) && !red.periodic && !coords[0].breaks.empty())
    grid = split_at_breaks(grid, coords[0].breaks, min_spacing, &split);
  // The points in the order the groups walk them: the tensor grid's boustrophedon (a reflected
  // Gray order: consecutive points are neighbours on one axis, so that the continuation of ρ and
  // the tracking of the modes go from neighbour to neighbour), and each point's database row
  // (row-major over the axes, the last fastest).
  std::vector<Eigen::VectorXd> path;
  std::vector<int> path_row;
  auto tensor_path = [&] {
    path.clear();
    path_row.clear();
    std::vector<int> extent(S);
    for (int i = 0; i < S; ++i) extent[i] = static_cast<int>(axes[i].size());
    size_t count = 1;
    for (int e : extent) count *= static_cast<size_t>(e);
    for (size_t k = 0; k < count; ++k) {
      std::vector<int> digit(S);
      size_t rest = k;
      for (int i = S - 1; i >= 0; --i)
        digit[i] = static_cast<int>(rest % extent[i]), rest /= extent[i];
      int parity = 0, row = 0;
      Eigen::VectorXd th(S);
      for (int i = 0; i < S; ++i) {
        const int e = parity % 2 ? extent[i] - 1 - digit[i] : digit[i];
        parity += digit[i];
        row = row * extent[i] + e;
        th(i) = axes[i][e];
      }
      path.push_back(th);
      path_row.push_back(row);
    }
  };
  if (S == 1)
    for (size_t p = 0; p < grid.size(); ++p) path.push_back(Eigen::VectorXd::Constant(1, grid[p]));
  else
    tensor_path();
  int N = S == 1 ? static_cast<int>(grid.size()) : static_cast<int>(path.size());
  ModeSetOptions mo;
  mo.coordinates = S;
  mo.eigenmodes = red.eigenmodes;
  mo.inertial_static = red.inertial_static_modes;
  mo.stress_stiffening = red.stress_stiffening;
  mo.prestress_tangent = red.prestress == ReductionSpec::Prestress::tangent;
  mo.prestress_modal = red.prestress == ReductionSpec::Prestress::modal;
  mo.second_order_outputs = red.second_order_outputs;
  mo.load_stiffening = red.load_stiffening;
  if (red.participation == ReductionSpec::Participation::paths)
    mo.participation_min = red.participation_min;
  const std::vector<LoadInfo> load_info = model.load_info();
  for (const std::string& name : red.static_loads)
    for (size_t k = 0; k < load_info.size(); ++k)
      if (load_info[k].name == name) mo.static_loads.push_back(static_cast<int>(k));
  GMP_VERIFY(mo.static_loads.size() == red.static_loads.size(),
             "a static load is not among the model's loads");
  mo.static_load_names = red.static_loads;
  const int n = model.n_dof();
  // The eigenpairs of every point: the held null space has the same dimension nz everywhere. With
  // several coordinates some inertial loads may be alike (distinct_inertial_loads): decided here,
  // at the initial configuration, the same on every rank.
  int nz = 0;
  {
    const PointModel p0 = linearize_at(model, theta0, z0);
    nz = static_cast<int>(p0.null_space.Z.cols());
    if (S > 1 && needs_inertial_responses(mo)) mo.inertial_kept = distinct_inertial_loads(p0);
  }
  int nd = mode_count(mo);
  if (nd > db::kMaxModes)
    throw InputError(b.input + ": the mode set has " + std::to_string(nd) + " modes (" +
                     std::to_string(mode_count(mo) - mo.eigenmodes) +
                     " static), a database holds at most " + std::to_string(db::kMaxModes) +
                     "; keep fewer eigenmodes");
  int nev = eigenpairs_needed(mo, nz);
  const bool threshold = red.eigen_frequency_max > 0;
  std::string mode_set = threshold
                             ? "the eigenmodes below " + toml_input::fmt(red.eigen_frequency_max) +
                                   " Hz somewhere on the grid"
                             : describe(mo, red, coords[0].name);
  const int K = b.ranks_per_point, groups = size / K, g = rank / K;
  if (rank == 0 && S > 1) {
    std::string grids;
    for (int i = 0; i < S; ++i) {
      char buf[160];
      const AxisSpec& x = red.axes[i];
      if (x.invariant)
        std::snprintf(buf, sizeof buf, "%s invariant (3 samples, %g +- pi/6)",
                      coords[i].name.c_str(), theta0(i));
      else
        std::snprintf(buf, sizeof buf, "%s on %d points of [%g, %g]%s", coords[i].name.c_str(),
                      x.grid_points, x.range[0], x.range[1], x.periodic ? " (periodic)" : "");
      grids += (i ? " x " : "") + std::string(buf);
    }
    std::fprintf(stderr,
                 "gmp-build: mechanism %s -> %s\n  %d DOFs, %d constraints; %d rigid coordinates, "
                 "%d points: %s\n"
                 "  mode set: %s\n  %d ranks in %d groups of %d\n",
                 b.input.c_str(), b.output.c_str(), n, model.n_constraints(), S, N, grids.c_str(),
                 mode_set.c_str(), size, size / b.ranks_per_point, b.ranks_per_point);
  }
  if (rank == 0 && S == 1)
    std::fprintf(stderr,
                 "gmp-build: mechanism %s -> %s\n  %d DOFs, %d constraints; coordinate %s on %d "
                 "points of [%g, %g]%s%s\n"
                 "  mode set: %s\n  %d ranks in %d groups of %d\n",
                 b.input.c_str(), b.output.c_str(), n, model.n_constraints(),
                 coords[0].name.c_str(), N, red.range[0], red.range[1],
                 red.periodic ? " (periodic)" : "",
                 split ? (" (" + std::to_string(uniform) + " uniform, split at " +
                          std::to_string(split) + " element nodes)")
                             .c_str()
                       : "",
                 mode_set.c_str(), size, groups, K);

  // 2. Groups of K ranks; every list of points is cut into contiguous blocks, one per group.
  MPI_Comm group, column;
  MPI_Comm_split(world, g, rank, &group);
  int grank;
  MPI_Comm_rank(group, &grank);
  MPI_Comm_split(world, grank, rank, &column);  // the ranks of equal place in every group
  // The first point of group h's block of a list of `count` (h = groups: the list's end).
  auto block = [&](int count, int h) {
    return static_cast<int>(contiguous_block(count, groups, h).first);
  };
  std::vector<MechanismRecord> recs;  // this group's points, from every round
  std::string err;
  Model::Sparse M;
  StageTimes times;
  Checkpoint checkpoint(b.output, b.resume, rank, grank == 0);
  if (rank == 0) checkpoint.report(b.resume);
  long new_points = 0;
  model.mass(0.0, q0, M);  // constant (ANCF): tracking needs it also when every point is resumed
  // This group's block of the list `thetas`, appended to recs. Each point is reached from the
  // initial pose along the straight line in the coordinates, in steps of at most 0.1, so that
  // every point closes the loop on the initial pose's branch and its ρ, to the last bit, depends
  // on the point alone, whatever the grid and the partition (walked from its neighbour, the block's
  // first point would start Newton elsewhere and differ in the last bits, which the two-link arm's
  // ill-conditioned inertial static modes magnify to 1e-5).
  MechanismSolver solver(group);  // once: it registers PETSc's log stages
  // The poses at θ = to, walked from the poses z at θ = from in steps of at most 0.1 (the last
  // step is linearize_at's).
  auto walk = [&](Eigen::VectorXd z, const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    const int steps = static_cast<int>(std::ceil((to - from).lpNorm<Eigen::Infinity>() / 0.1));
    for (int s = 1; s < steps; ++s)
      z = rigid_configuration(model, Eigen::VectorXd(from + (to - from) * s / steps), z, 0, 1e-13,
                              false)
              .z;
    return z;
  };
  // A point's coordinates for messages: "phi1 = 0.3" or "theta1 = 0.3, theta2 = 1.2".
  auto point_name = [&](const Eigen::VectorXd& th) {
    std::string out;
    for (int i = 0; i < S; ++i)
      out += (i ? ", " : "") + coords[i].name + " = " + std::to_string(th(i));
    return out;
  };
  // A point's eigenpairs and, when the mode set needs them, its static responses.
  auto solve = [&](const PointModel& pm) {
    return solver.solve(pm, nev, static_response_loads(pm, mo), times);
  };
  // The paper's threshold rule: as many eigenmodes as lie below eigen_frequency_max at any point
  // of the first grid (counting, with participation, only those that reach participation_min),
  // from eigenpairs enough that the highest computed lies above the threshold.
  if (threshold) {
    int below = 0;
    try {
      Progress progress("gmp-build: threshold rule (rank 0's block)", block(N, g + 1) - block(N, g),
                        rank == 0 ? stderr : nullptr);
      for (int p = block(N, g); p < block(N, g + 1); ++p) {
        const PointModel pm = linearize_at(model, path[p], walk(z0, theta0, path[p]));
        for (int want = std::min(8, nz);; want = std::min(2 * want, nz)) {
          RawModes raw = solver.solve(pm, want, Eigen::MatrixXd(n, 0), times);
          if (std::sqrt(std::max(raw.lambda(want - 1), 0.0)) / (2 * M_PI) <=
                  red.eigen_frequency_max &&
              want < nz)
            continue;
          Eigen::VectorXd part = Eigen::VectorXd::Ones(want);
          if (mo.participation_min > 0) {  // as gmp_modes chooses them
            rotate_veering_pairs(pm, raw);
            part = participation(model, pm, raw);
          }
          const Eigen::VectorXd hz = raw.lambda.cwiseMax(0.0).cwiseSqrt() / (2 * M_PI);
          int count = 0;
          for (int i = 0; i < want; ++i)
            count += hz(i) < red.eigen_frequency_max && part(i) >= mo.participation_min;
          below = std::max(below, count);
          break;
        }
        progress.update(p - block(N, g) + 1);
      }
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (any_failed(world, err)) throw Error("");
    MPI_Allreduce(MPI_IN_PLACE, &below, 1, MPI_INT, MPI_MAX, world);
    mo.eigenmodes = below;
    nd = mode_count(mo);
    if (nd == 0)
      throw InputError(b.input + ": reduction.eigen_frequency_max = " +
                       toml_input::fmt(red.eigen_frequency_max) +
                       " Hz: no eigenmode lies below it and there are no static modes");
    if (nd > db::kMaxModes)
      throw InputError(b.input + ": reduction.eigen_frequency_max = " +
                       toml_input::fmt(red.eigen_frequency_max) + " Hz keeps " +
                       std::to_string(mo.eigenmodes) + " eigenmodes, " + std::to_string(nd) +
                       " modes in all: a database holds at most " + std::to_string(db::kMaxModes) +
                       "; lower the threshold");
    nev = eigenpairs_needed(mo, nz);
    mode_set = describe(mo, red, coords[0].name);
    if (rank == 0)
      std::fprintf(stderr, "  threshold rule: %d eigenmode(s); mode set: %s\n", mo.eigenmodes,
                   mode_set.c_str());
  }
  // A fixed basis: the modes at θ = reference, computed by every group alike (reached from the
  // initial pose as any point is), kept for every point.
  const bool fixed = red.basis != ReductionSpec::Basis::gmp,
             turn = red.basis == ReductionSpec::Basis::fixed;
  Eigen::MatrixXd psi_ref;
  Eigen::VectorXd z_ref;
  if (fixed) {
    try {
      const Eigen::VectorXd target =
          red.has_reference ? Eigen::VectorXd::Constant(1, red.reference) : theta0;
      const PointModel pm = linearize_at(model, target, walk(z0, theta0, target));
      psi_ref = gmp_modes(model, pm, solve(pm), mo).psi;
      z_ref = pm.rho.z;
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (any_failed(world, err)) throw Error("");
  }
  std::map<std::vector<double>, MechanismRecord>
      refined;  // this group's points of a tensor grid's refinement
  auto compute = [&](const std::vector<Eigen::VectorXd>& thetas, const std::string& label) {
    const int q0b = block(static_cast<int>(thetas.size()), g),
              q1b = block(static_cast<int>(thetas.size()), g + 1);
    try {
      Progress progress(label, q1b - q0b, rank == 0 ? stderr : nullptr);
      for (int p = q0b; p < q1b; ++p) {
        if (const auto done = refined.find(Checkpoint::key(thetas[p]));
            done != refined.end()) {                // this run's
          recs.push_back(std::move(done->second));  // each point once in the final pass
          refined.erase(done);
          progress.update(p - q0b + 1);
          continue;
        }
        const auto kept = checkpoint.previous().find(Checkpoint::key(thetas[p]));
        if (kept != checkpoint.previous().end() && kept->second.psi.rows() == n &&
            kept->second.psi.cols() == nd &&
            kept->second.Y2.cols() == (mo.second_order_outputs ? nd * nd : 0) &&
            kept->second.frequency_hz.size() == nev) {  // computed by an earlier, interrupted run
          recs.push_back(kept->second);
          progress.update(p - q0b + 1);
          continue;
        }
        if (b.stop && *b.stop)
          throw Error("interrupted by signal " + std::to_string(*b.stop) + " before " +
                      point_name(thetas[p]) + "; the points computed so far are kept in " +
                      Checkpoint::folder_for(b.output) + ": run again with --resume");
        const PointModel pm = linearize_at(model, thetas[p], walk(z0, theta0, thetas[p]));
        const RawModes raw = solve(pm);
        const double ts = MPI_Wtime();
        const PointModes modes = fixed ? fixed_basis_modes(model, pm, raw, mo, psi_ref, z_ref, turn)
                                       : gmp_modes(model, pm, raw, mo);
        times.selection += MPI_Wtime() - ts;
        const double tp = MPI_Wtime();
        recs.push_back(project_point(model, pm, modes, mo.second_order_outputs));
        times.projection += MPI_Wtime() - tp;
        checkpoint.append(recs.back());
        progress.update(p - q0b + 1);
        if (b.abort_after && rank == 0 && ++new_points >= b.abort_after)
          std::_Exit(9);  // tests only
      }
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (any_failed(world, err)) throw Error("");
  };
  // 2'. Adaptive refinement of a tensor grid (several coordinates, refine_tol > 0), per axis: a
  //     round inserts midpoints into a gridded axis's point list, every other axis kept, so the
  //     grid stays a tensor product, which the runtime's interpolation needs (cells refined alone
  //     would leave hanging points). An interval of an axis misses the tolerance when, on any line
  //     along the axis through the other axes' points, the interpolation of the neighbours misses
  //     the quasi-static responses (invariants) at the midpoint. Every point is walked from the
  //     initial pose, so a point is the same whichever grid it is computed for: the rounds' records
  //     are kept (`refined`) for the final pass, which tracks the modes along the final grid.
  if (S > 1 && b.refine_tol > 0) {
    const int n_out = static_cast<int>(model.output_info().size()),
              n_load = static_cast<int>(load_info.size());
    const int width = static_cast<int>(flat_size(nd, n_out, n_load, S));
    const int fp_rows = std::min(n, 64),
              stride = width + 2 * fp_rows * nd;  // the tables, then the fingerprint
    // Each coordinate's largest rate and acceleration over the run: from its motion if imposed or
    // servo-driven (sampled), from its motor's no-load speed, else 0.
    std::vector<double> rate(S, 0.0), accel(S, 0.0);
    for (int i = 0; i < S; ++i) {
      const CoordinateSpec& cs = spec.coordinates.at(i);
      if (coords[i].imposed || cs.servo) {
        for (int k = 0; k <= 2000; ++k) {
          double f[3];
          cs.motion.evaluate(spec.integrator.t_end * k / 2000, f);
          rate[i] = std::max(rate[i], std::abs(f[1]));
          accel[i] = std::max(accel[i], std::abs(f[2]));
        }
      } else if (cs.motor) {
        rate[i] = cs.no_load_speed;
      }
    }
    std::map<std::vector<double>, std::vector<double>>
        summary;  // every point so far: its flattened tables
    auto measure = [&](const std::vector<Eigen::VectorXd>& points, const std::string& label) {
      const size_t before = recs.size();
      compute(points, label);
      std::vector<double> mine;
      if (grank == 0)
        for (size_t r = before; r < recs.size(); ++r) {
          const std::vector<double> f = flatten(recs[r]), p = fingerprint(recs[r], M);
          mine.insert(mine.end(), recs[r].thetas.data(), recs[r].thetas.data() + S);
          mine.insert(mine.end(), f.begin(), f.end());
          mine.insert(mine.end(), p.begin(), p.end());
        }
      const std::vector<double> got = all_gather(world, mine);
      for (size_t at = 0; at < got.size(); at += S + stride)
        summary[std::vector<double>(got.begin() + at, got.begin() + at + S)] =
            std::vector<double>(got.begin() + at + S, got.begin() + at + S + stride);
      for (size_t r = before; r < recs.size(); ++r)
        refined.emplace(Checkpoint::key(recs[r].thetas), std::move(recs[r]));
      recs.resize(before);
    };
    measure(path, "gmp-build refinement, the first grid (rank 0's block)");
    // Every point of the grid whose coordinate a is x and the others those of `line` (indices into
    // their axes, a's own ignored).
    auto at = [&](const std::vector<int>& line, int a, double x) {
      std::vector<double> th(S);
      for (int i = 0; i < S; ++i) th[i] = i == a ? x : axes[i][line[i]];
      return th;
    };
    std::vector<std::vector<Candidate>> candidates(S);
    std::vector<double> spacing(S, 0.0);
    for (int a = 0; a < S; ++a) {
      const AxisSpec& x = red.axes[a];
      if (x.invariant) continue;
      const double span_a = x.periodic ? 2 * M_PI : x.range[1] - x.range[0];
      spacing[a] = b.min_spacing > 0 ? b.min_spacing : 1e-4 * span_a;
      const int n_a = static_cast<int>(axes[a].size());
      for (int p = 0; p < (x.periodic ? n_a : n_a - 1); ++p) {
        const double right = p + 1 < n_a ? axes[a][p + 1] : axes[a][0] + 2 * M_PI;
        if (right - axes[a][p] >= 2 * spacing[a]) candidates[a].emplace_back(axes[a][p], 1e300);
      }
    }
    if (rank == 0)
      std::fprintf(
          stderr,
          "  refinement per axis measures the outputs' quasi-static responses (the coordinates' "
          "largest rates and accelerations over the run)\n");
    for (int round = 1;; ++round) {
      bool any = false;
      for (int a = 0; a < S; ++a) {
        if (candidates[a].empty()) continue;
        const bool periodic = red.axes[a].periodic;
        long others = 1, total = 1;
        for (int i = 0; i < S; ++i)
          total *= static_cast<long>(axes[i].size()),
              others *= i == a ? 1 : static_cast<long>(axes[i].size());
        const int room = static_cast<int>((b.max_points - total) / others);
        if (room <= 0) {
          candidates[a].clear();
          continue;
        }
        any = true;
        select_candidates(candidates[a], room);
        std::sort(candidates[a].begin(), candidates[a].end());
        // The axis closed one period on, the midpoints and their intervals.
        std::vector<double> xs = axes[a];
        if (periodic) xs.push_back(axes[a][0] + 2 * M_PI);
        std::vector<double> mids, lefts, rights;
        for (const Candidate& c : candidates[a]) {
          const size_t i = std::lower_bound(xs.begin(), xs.end(), c.first) - xs.begin();
          lefts.push_back(xs[i]);
          rights.push_back(xs[i + 1]);
          mids.push_back(0.5 * (xs[i] + xs[i + 1]));
        }
        // Every line along axis a (the other axes' points, row-major), and the midpoints on each.
        std::vector<std::vector<int>> lines(1, std::vector<int>(S, 0));
        for (int i = 0; i < S; ++i) {
          if (i == a) continue;
          std::vector<std::vector<int>> next;
          for (const std::vector<int>& l : lines)
            for (int k = 0; k < static_cast<int>(axes[i].size()); ++k)
              next.push_back(l), next.back()[i] = k;
          lines = std::move(next);
        }
        std::vector<Eigen::VectorXd> points;
        for (const std::vector<int>& l : lines)
          for (double m : mids) {
            const std::vector<double> th = at(l, a, m);
            points.push_back(Eigen::Map<const Eigen::VectorXd>(th.data(), S));
          }
        measure(points, "gmp-build refinement round " + std::to_string(round) + ", " +
                            coords[a].name + " (rank 0's block)");
        // The scales: each response's largest size on the grid; then each interval's error, the
        // worst over the lines.
        std::vector<double> scale;
        for (const auto& [th, f] : summary) {
          const std::vector<double> v = invariants(f.data(), nd, n_out, n_load, S, rate, accel);
          scale.resize(v.size(), 0.0);
          for (size_t j = 0; j < v.size(); ++j) scale[j] = std::max(scale[j], std::abs(v[j]));
        }
        std::vector<double> error(mids.size(), 0.0), value(stride);
        const Grid line_grid(xs);
        for (const std::vector<int>& l : lines) {
          // The line's tables in one basis: each point's modes follow the previous one's (the
          // modes are tracked here as the final pass tracks them along its path).
          std::vector<std::vector<double>> line;
          for (double x : xs) {
            line.push_back(summary.at(at(l, a, x == xs.back() && periodic ? axes[a][0] : x)));
            if (line.size() > 1)
              flip_flat(line.back(),
                        fingerprint_sign(line[line.size() - 2].data() + width,
                                         line.back().data() + width, fp_rows, nd),
                        nd, n_out, n_load, S, fp_rows);
          }
          std::vector<double> flat;
          for (const std::vector<double>& f : line) flat.insert(flat.end(), f.begin(), f.end());
          const Table table(line_grid, flat, stride,
                            b.refine_cubic ? Interpolation::cubic : Interpolation::linear,
                            periodic);
          for (size_t k = 0; k < mids.size(); ++k) {
            int i = 0;
            double t = 0.0;
            line_grid.locate(mids[k], &i, &t);
            table.value(i, t, value.data());
            const std::vector<double> xi =
                invariants(value.data(), nd, n_out, n_load, S, rate, accel);
            std::vector<double> exact =
                summary.at(at(l, a, mids[k]));  // following its left neighbour
            const size_t left = std::lower_bound(xs.begin(), xs.end(), lefts[k]) - xs.begin();
            flip_flat(
                exact,
                fingerprint_sign(line[left].data() + width, exact.data() + width, fp_rows, nd), nd,
                n_out, n_load, S, fp_rows);
            const std::vector<double> xe =
                invariants(exact.data(), nd, n_out, n_load, S, rate, accel);
            for (size_t j = 0; j < xe.size(); ++j)
              if (scale[j] > 0) error[k] = std::max(error[k], std::abs(xi[j] - xe[j]) / scale[j]);
          }
        }
        Bisection verdict(b.refine_tol, spacing[a]);
        for (size_t k = 0; k < mids.size(); ++k)
          verdict.judge(lefts[k], mids[k], rights[k], error[k]);
        axes[a].insert(axes[a].end(), mids.begin(), mids.end());
        std::sort(axes[a].begin(), axes[a].end());
        long points_now = 1;
        for (int i = 0; i < S; ++i) points_now *= static_cast<long>(axes[i].size());
        if (rank == 0) {
          std::fprintf(stderr, "  (%s) ", coords[a].name.c_str());
          verdict.report(round, mids.size(), static_cast<size_t>(points_now));
        }
        candidates[a] = std::move(verdict.next);
      }
      if (!any) break;
    }
    tensor_path();
    N = static_cast<int>(path.size());
    if (rank == 0) {
      std::string grids;
      for (int i = 0; i < S; ++i) grids += (i ? " x " : "") + std::to_string(axes[i].size());
      std::fprintf(stderr, "  refined grid: %s = %d points\n", grids.c_str(), N);
    }
  }
  compute(path, "gmp-build (rank 0's block)");
  const int p0 = block(N, g), p1 = block(N, g + 1);

  // 3. Tracking: signs within the block, then across blocks by a product scan (each rank gets
  //    the last Ψ of the same place in the previous group).
  for (size_t r = 1; r < recs.size(); ++r) {
    Eigen::VectorXd sign, mac;
    compare(M, recs[r - 1].psi, recs[r].psi, &sign, &mac);
    flip_modes(recs[r], sign);
    if (S > 1)
      recs[r].mac = mac;  // along the path (one coordinate: against the grid neighbour, step 5)
  }
  {
    Eigen::VectorXd relative = Eigen::VectorXd::Ones(nd), correction(nd);
    Eigen::MatrixXd prev(n, nd);
    std::vector<MPI_Request> req;
    const bool has = !recs.empty();
    // The neighbour across a block boundary is the group owning the next (previous) point; with
    // more groups than points some blocks are empty and are skipped.
    auto owner = [&](int point) {
      int h = 0;
      while (block(N, h + 1) <= point) ++h;
      return h;
    };
    if (has && p1 < N) {
      req.emplace_back();
      MPI_Isend(recs.back().psi.data(), n * nd, MPI_DOUBLE, owner(p1) * K + grank, 7, world,
                &req.back());
    }
    if (has && p0 > 0) {
      req.emplace_back();
      MPI_Irecv(prev.data(), n * nd, MPI_DOUBLE, owner(p0 - 1) * K + grank, 7, world, &req.back());
    }
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
    if (has && p0 > 0) {
      Eigen::VectorXd mac;
      compare(M, prev, recs.front().psi, &relative, &mac);
      if (S > 1) recs.front().mac = mac;
    }
    MPI_Scan(relative.data(), correction.data(), nd, MPI_DOUBLE, MPI_PROD, column);
    for (MechanismRecord& r : recs) flip_modes(r, correction);
  }

  std::vector<int> rows;  // each record's row in the database
  int N_all = N;
  double worst_mac = 1.0;
  if (S > 1) {
    // 4'. A tensor grid: the rows of the block's records, in increasing order for the writer; the
    //     worst MAC along the path; and the invariant coordinates' check.
    for (size_t r = 0; r < recs.size(); ++r) rows.push_back(path_row[p0 + r]);
    std::vector<size_t> order(recs.size());
    for (size_t r = 0; r < order.size(); ++r) order[r] = r;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return rows[a] < rows[c]; });
    std::vector<MechanismRecord> sorted;
    std::vector<int> sorted_rows;
    for (size_t r : order) sorted.push_back(std::move(recs[r])), sorted_rows.push_back(rows[r]);
    recs = std::move(sorted);
    rows = std::move(sorted_rows);
    for (const MechanismRecord& r : recs) worst_mac = std::min(worst_mac, r.mac.minCoeff());
    std::vector<int> extent(S);
    for (int i = 0; i < S; ++i) extent[i] = static_cast<int>(axes[i].size());
    try {
      check_invariant_axes(world, grank == 0, red, nd, extent, rows, recs, spec.path, rank == 0);
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (any_failed(world, err)) throw Error("");
  } else {
    // Every rank keeps the sorted grid, the group owning each point and what refinement compares
    // there (the records' tables, flattened), gathered from the groups' leaders.
    std::vector<double> all;                   // θ of every point computed so far, sorted
    std::vector<int> owner_of;                 // the group holding it
    std::vector<std::vector<double>> summary;  // its tables
    const int n_out = static_cast<int>(model.output_info().size());
    const int n_load = static_cast<int>(load_info.size());
    auto gather = [&](size_t from) {
      std::vector<double> mine;
      if (grank == 0)
        for (size_t r = from; r < recs.size(); ++r) {
          const std::vector<double> f = flatten(recs[r]);
          mine.push_back(recs[r].theta);
          mine.push_back(g);
          mine.insert(mine.end(), f.begin(), f.end());
        }
      std::vector<double> got = all_gather(world, mine);
      const size_t per = 2 + flat_size(nd, n_out, n_load, 1);
      for (size_t at = 0; at < got.size(); at += per) {
        const size_t pos = std::lower_bound(all.begin(), all.end(), got[at]) - all.begin();
        all.insert(all.begin() + pos, got[at]);
        owner_of.insert(owner_of.begin() + pos, static_cast<int>(got[at + 1]));
        summary.insert(summary.begin() + pos,
                       std::vector<double>(got.begin() + at + 2, got.begin() + at + per));
      }
    };
    gather(0);
    // The Ψ of the points want[k] (by θ, held by group src[k]) sent to every rank of group dst[k]
    // (from the rank of equal place); on each rank, its requests' Ψ by k. Tags repeat past the
    // 32767 that MPI guarantees, which is safe: messages between two ranks with one tag arrive in
    // the order sent, and both sides go through the requests in the same order.
    auto exchange = [&](const std::vector<double>& want, const std::vector<int>& src,
                        const std::vector<int>& dst) {
      std::map<int, Eigen::MatrixXd> got;
      std::vector<MPI_Request> req;
      for (size_t k = 0; k < want.size(); ++k) {
        const int from = src[k] * K + grank, to = dst[k] * K + grank;
        if (g == src[k]) {
          const auto it = std::find_if(recs.begin(), recs.end(), [&](const MechanismRecord& r) {
            return r.theta == want[k];
          });
          if (it == recs.end())
            throw Error("internal: point " + std::to_string(want[k]) + " is not held by its owner");
          if (to == rank) {
            got[static_cast<int>(k)] = it->psi;
          } else {
            req.emplace_back();
            MPI_Isend(it->psi.data(), n * nd, MPI_DOUBLE, to, static_cast<int>(k % 32767), world,
                      &req.back());
          }
        }
        if (g == dst[k] && from != rank) {
          Eigen::MatrixXd& m = got[static_cast<int>(k)];
          m.resize(n, nd);
          req.emplace_back();
          MPI_Irecv(m.data(), n * nd, MPI_DOUBLE, from, static_cast<int>(k % 32767), world,
                    &req.back());
        }
      }
      MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
      return got;
    };

    // 4. Adaptive refinement (refine_tol > 0): rounds of bisection (see the header).
    if (b.refine_tol > 0) {
      // The coordinate's largest rate and acceleration over the run: from its motion if imposed
      // (sampled), else from its motor's no-load speed (the acceleration then unknown: 0).
      double rate_max = 0, accel_max = 0;
      const CoordinateSpec& cs = spec.coordinates.at(0);
      if (coords[0].imposed) {
        for (int k = 0; k <= 2000; ++k) {
          double f[3];
          cs.motion.evaluate(spec.integrator.t_end * k / 2000, f);
          rate_max = std::max(rate_max, std::abs(f[1]));
          accel_max = std::max(accel_max, std::abs(f[2]));
        }
      } else if (cs.motor) {
        rate_max = cs.no_load_speed;
      }
      if (rank == 0)
        std::fprintf(stderr,
                     "  refinement measures the outputs' quasi-static responses at rate %g and "
                     "acceleration %g\n",
                     rate_max, accel_max);
      std::vector<Candidate> candidates;
      const int intervals0 = red.periodic ? N : N - 1;
      for (int p = 0; p < intervals0; ++p) {
        const double right = p + 1 < N ? grid[p + 1] : grid[0] + 2 * M_PI;
        if (right - grid[p] >= 2 * min_spacing) candidates.emplace_back(grid[p], 1e300);
      }
      int rounds = 0;
      while (!candidates.empty()) {
        const int room = b.max_points - static_cast<int>(all.size());
        if (room <= 0) break;
        select_candidates(candidates, room);
        std::sort(candidates.begin(), candidates.end());  // by position: the midpoints' blocks
        // The grid before this round, closed one period on for a periodic coordinate.
        std::vector<double> coarse_x = all;
        std::vector<double> flat;
        for (const auto& v : summary) flat.insert(flat.end(), v.begin(), v.end());
        if (red.periodic) {
          coarse_x.push_back(all.front() + 2 * M_PI);
          flat.insert(flat.end(), summary.front().begin(), summary.front().end());
        }
        std::vector<double> mids, lefts, rights;
        std::vector<int> left_owner;
        for (const auto& c : candidates) {
          const size_t i =
              std::lower_bound(coarse_x.begin(), coarse_x.end(), c.first) - coarse_x.begin();
          lefts.push_back(coarse_x[i]);
          rights.push_back(coarse_x[i + 1]);
          mids.push_back(0.5 * (coarse_x[i] + coarse_x[i + 1]));
          left_owner.push_back(owner_of[i]);
        }
        ++rounds;
        const size_t before = recs.size();
        {
          std::vector<Eigen::VectorXd> points;
          for (double x : mids) points.push_back(Eigen::VectorXd::Constant(1, x));
          compute(points, "gmp-build refinement round " + std::to_string(rounds));
        }
        // Each midpoint's modes follow its left neighbour's (already tracked).
        std::vector<int> dst(mids.size());
        for (size_t k = 0; k < mids.size(); ++k) {
          int h = 0;
          while (block(static_cast<int>(mids.size()), h + 1) <= static_cast<int>(k)) ++h;
          dst[k] = h;
        }
        try {
          const std::map<int, Eigen::MatrixXd> left = exchange(lefts, left_owner, dst);
          const int q0b = block(static_cast<int>(mids.size()), g);
          for (size_t r = before; r < recs.size(); ++r) {
            Eigen::VectorXd sign, mac;
            compare(M, left.at(q0b + static_cast<int>(r - before)), recs[r].psi, &sign, &mac);
            flip_modes(recs[r], sign);
          }
        } catch (const std::exception& e) {
          err = e.what();
        }
        if (any_failed(world, err)) throw Error("");
        gather(before);
        // The error of each interval: the worst relative error of a table at its midpoint.
        const Grid coarse(coarse_x);
        const int width = static_cast<int>(flat_size(nd, n_out, n_load, 1));
        const Table table(coarse, flat, width,
                          b.refine_cubic ? Interpolation::cubic : Interpolation::linear,
                          red.periodic);
        const Table table_linear(coarse, flat, width, Interpolation::linear);
        // The scales: each output's largest quasi-static response on the grid (per load case).
        std::vector<double> scale;
        for (const auto& v : summary) {
          const std::vector<double> x =
              invariants(v.data(), nd, n_out, n_load, 1, {rate_max}, {accel_max});
          scale.resize(x.size(), 0.0);
          for (size_t j = 0; j < x.size(); ++j) scale[j] = std::max(scale[j], std::abs(x[j]));
        }
        std::vector<double> interp(width), interp_linear(width);
        Bisection round(b.refine_tol, min_spacing);
        const int q2 = nd * nd;
        for (size_t k = 0; k < mids.size(); ++k) {
          interpolate_as_runtime(coarse, table, table_linear, mids[k], 2 * q2, 4 * q2, interp,
                                 interp_linear);
          const std::vector<double>& exact =
              summary[std::lower_bound(all.begin(), all.end(), mids[k]) - all.begin()];
          const std::vector<double> xe =
              invariants(exact.data(), nd, n_out, n_load, 1, {rate_max}, {accel_max});
          const std::vector<double> xi =
              invariants(interp.data(), nd, n_out, n_load, 1, {rate_max}, {accel_max});
          double e = 0;
          for (size_t j = 0; j < xe.size(); ++j)
            if (scale[j] > 0) e = std::max(e, std::abs(xi[j] - xe[j]) / scale[j]);
          round.judge(lefts[k], mids[k], rights[k], e);
        }
        if (rank == 0) round.report(rounds, mids.size(), all.size());
        candidates = std::move(round.next);
      }
    }
    N_all = static_cast<int>(all.size());

    // 5. Every point against the one before it (the last across the seam of a periodic grid): the
    //    MAC, and a periodic grid must close with every sign positive.
    rows = rows_in_grid(all, recs);
    {
      std::vector<double> want;
      std::vector<int> src, dst, row_of;
      for (int row = 0; row < N_all; ++row) {
        const int before = row > 0 ? row - 1 : (red.periodic && N_all > 1 ? N_all - 1 : -1);
        if (before < 0) continue;
        want.push_back(all[before]);
        src.push_back(owner_of[before]);
        dst.push_back(owner_of[row]);
        row_of.push_back(row);
      }
      std::string what;
      try {
        const std::map<int, Eigen::MatrixXd> prev = exchange(want, src, dst);
        for (const auto& [k, psi] : prev) {
          const int row = row_of[k];
          const size_t r = std::lower_bound(rows.begin(), rows.end(), row) - rows.begin();
          Eigen::VectorXd sign, mac;
          compare(M, psi, recs[r].psi, &sign, &mac);
          worst_mac = std::min(worst_mac, mac.minCoeff());
          if (row > 0) {
            recs[r].mac = mac;
          } else {  // the seam
            recs[r].mac = Eigen::VectorXd::Ones(nd);
            for (int j = 0; j < nd; ++j)
              if (sign(j) < 0) what += " " + std::to_string(j + 1);
          }
        }
        for (size_t r = 0; r < recs.size(); ++r)
          if (rows[r] == 0 && !red.periodic) recs[r].mac = Eigen::VectorXd::Ones(nd);
      } catch (const std::exception& e) {
        err = e.what();
      }
      if (!what.empty() && grank == 0)
        err = "the tracked mode(s)" + what +
              " come back with the opposite sign after one period: a mode crossing inside the "
              "period?";
      if (any_failed(world, err)) throw Error("");
    }
  }  // one coordinate
  double worst_all = 1.0;
  MPI_Allreduce(&worst_mac, &worst_all, 1, MPI_DOUBLE, MPI_MIN, world);
  if (rank == 0 && worst_all < 0.5)
    std::fprintf(
        stderr,
        "  warning: a mode changes between neighbouring points (MAC %.3f): modes cross or veer; "
        "refine the grid or keep another number of modes\n",
        worst_all);

  // 6. Write collectively under a temporary name, then rename.
  MechanismHeader h;
  h.base.input_text = spec.text;
  h.base.mode_set = mode_set;
  h.base.n_dof = n;
  h.base.n_modes = nd;
  h.base.n_freq = nev;
  h.base.n_points = N_all;
  h.base.ranks = size;
  h.base.ranks_per_point = K;
  h.base.write_psi = b.write_psi;
  h.base.build_seconds = MPI_Wtime() - t_start;
  h.outputs = model.output_info();
  h.base.n_out = static_cast<int>(h.outputs.size());
  for (int i = 0; i < S; ++i) {
    CoordinateHeader c;
    c.name = coords[i].name;
    for (const OutputInfo& o : h.outputs)
      if (o.depends == OutputInfo::Depends::coordinate && o.coordinate == i) c.units = o.units;
    const AxisSpec& x = red.axes.at(i);
    if (c.units.empty()) c.units = x.periodic || x.invariant ? "rad" : "1";
    c.imposed = coords[i].imposed;
    c.periodic = x.periodic;
    c.invariant = x.invariant;
    c.period = x.periodic ? 2 * M_PI : 0.0;
    c.range_min = S == 1 ? red.range[0] : axes[i].front();
    c.range_max = S == 1 ? red.range[1] : (x.periodic ? x.range[1] : axes[i].back());
    c.law = model.coordinate(i);
    c.values = axes[i];
    h.coordinates.push_back(c);
  }
  h.stress_stiffening = mo.stress_stiffening && !mo.prestress_modal;
  h.modal_prestress = mo.prestress_modal;
  h.loads = model.load_info();
  h.mode_kinds = mode_kinds(mo, red, coords);
  h.second_order_outputs = mo.second_order_outputs;
  h.load_stiffening = mo.load_stiffening;
  h.step = spec.integrator.step;
  h.rho_inf = spec.integrator.rho_inf;
  long pid = rank == 0 ? static_cast<long>(getpid()) : 0;
  MPI_Bcast(&pid, 1, MPI_LONG, 0, world);
  const std::string tmp = b.output + ".tmp." + std::to_string(pid);
  const double tw = MPI_Wtime();
  try {
    write_mechanism_database(world, tmp, h, rows, recs, grank == 0);
  } catch (const std::exception& e) {
    err = e.what();
  }
  times.write = MPI_Wtime() - tw;
  bool failed = any_failed(world, err);
  if (!failed && rank == 0 && std::rename(tmp.c_str(), b.output.c_str()) != 0)
    err = "renaming " + tmp + " to " + b.output + " failed";
  failed = failed || any_failed(world, err);
  if (failed && rank == 0) std::remove(tmp.c_str());
  if (!failed && rank == 0) Checkpoint::remove(b.output);  // the database is in place
  MPI_Comm_free(&group);
  MPI_Comm_free(&column);
  if (failed) throw Error("");

  // 7. Report.
  double mine[5] = {times.assembly, times.eigensolve, times.static_modes,
                    times.selection + times.projection, times.write},
         worst[5];
  MPI_Reduce(mine, worst, 5, MPI_DOUBLE, MPI_MAX, 0, world);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  long peak_kb = ru.ru_maxrss, peak_all = 0;  // Linux: kilobytes
  MPI_Reduce(&peak_kb, &peak_all, 1, MPI_LONG, MPI_MAX, 0, world);
  if (rank == 0)
    std::fprintf(
        stderr,
        "gmp-build: wrote %s (%d points, %d modes: %s)\n  stages (slowest rank) [s]: assembly "
        "%.3f, "
        "eigensolve %.3f, static modes %.3f, sensitivity and projection %.3f, write %.3f\n"
        "  wall time %.3f s; min MAC with the neighbour %.6f; peak memory per rank %.1f MB\n",
        b.output.c_str(), N_all, nd, mode_set.c_str(), worst[0], worst[1], worst[2], worst[3],
        worst[4], MPI_Wtime() - t_start, worst_all, peak_all / 1024.0);
}

}  // namespace gmp
