#include "runtime/database.hpp"

#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "common/database_schema.hpp"
#include "common/hdf5_handle.hpp"
#include "common/tensor_grid.hpp"

namespace gmp::rt {

namespace {

using h5::Handle;

struct Reader {
  std::string path;
  hid_t file;

  [[noreturn]] void fail(gmp_status s, const std::string& what) const {
    throw Failure(s, path + ": " + what);
  }

  std::string string_attribute(const char* name) const {
    if (H5Aexists(file, name) <= 0)
      fail(GMP_ERR_FORMAT, std::string("missing attribute '") + name + "'");
    Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
    Handle t(H5Aget_type(a), H5Tclose);
    if (!a.ok() || !t.ok() || H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0)
      fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' is not a fixed-length string");
    const size_t size = H5Tget_size(t);
    if (size == 0 || size > (size_t(1) << 26))
      fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' has a bad size");
    std::string s(size, '\0');
    if (H5Aread(a, t, s.data()) < 0)
      fail(GMP_ERR_FILE, std::string("cannot read attribute '") + name + "'");
    return std::string(s.c_str());
  }

  long integer_attribute(const char* name) const {
    if (H5Aexists(file, name) <= 0)
      fail(GMP_ERR_FORMAT, std::string("missing attribute '") + name + "'");
    Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
    Handle t(H5Aget_type(a), H5Tclose);
    Handle s(H5Aget_space(a), H5Sclose);
    if (!a.ok() || H5Tget_class(t) != H5T_INTEGER || H5Sget_simple_extent_npoints(s) != 1)
      fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' is not an integer");
    long v = 0;
    if (H5Aread(a, H5T_NATIVE_LONG, &v) < 0)
      fail(GMP_ERR_FILE, std::string("cannot read attribute '") + name + "'");
    return v;
  }

  double real_attribute(const char* name) const {
    if (H5Aexists(file, name) <= 0)
      fail(GMP_ERR_FORMAT, std::string("missing attribute '") + name + "'");
    Handle a(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
    Handle t(H5Aget_type(a), H5Tclose);
    Handle s(H5Aget_space(a), H5Sclose);
    if (!a.ok() || H5Tget_class(t) != H5T_FLOAT || H5Sget_simple_extent_npoints(s) != 1)
      fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' is not a number");
    double v = 0;
    if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
      fail(GMP_ERR_FILE, std::string("cannot read attribute '") + name + "'");
    if (!std::isfinite(v))
      fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' is not finite");
    return v;
  }

  bool has(const char* name) const {
    return H5Lexists(file, name, H5P_DEFAULT) > 0 && H5Oexists_by_name(file, name, H5P_DEFAULT) > 0;
  }

  /// Reads a float dataset whose shape must be `dims` (0 = any, returned in dims).
  std::vector<double> dataset(const char* name, std::vector<hsize_t>& dims) const {
    if (!has(name)) fail(GMP_ERR_FORMAT, std::string("missing dataset ") + name);
    Handle d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
    if (!d.ok()) fail(GMP_ERR_FORMAT, std::string("cannot open dataset ") + name);
    Handle t(H5Dget_type(d), H5Tclose);
    if (H5Tget_class(t) != H5T_FLOAT)
      fail(GMP_ERR_FORMAT, std::string(name) + " is not a floating-point dataset");
    Handle s(H5Dget_space(d), H5Sclose);
    const int nd = H5Sget_simple_extent_ndims(s);
    if (nd != static_cast<int>(dims.size()))
      fail(GMP_ERR_FORMAT, std::string(name) + " has " + std::to_string(nd) +
                               " dimensions, expected " + std::to_string(dims.size()));
    std::vector<hsize_t> got(nd);
    H5Sget_simple_extent_dims(s, got.data(), nullptr);
    size_t count = 1;
    for (int k = 0; k < nd; ++k) {
      if (dims[k] != 0 && got[k] != dims[k])
        fail(GMP_ERR_FORMAT, std::string(name) + " has extent " + std::to_string(got[k]) +
                                 " in dimension " + std::to_string(k) + ", expected " +
                                 std::to_string(dims[k]));
      dims[k] = got[k];
      if (got[k] == 0 || got[k] > (hsize_t(1) << 31))
        fail(GMP_ERR_FORMAT, std::string(name) + " has a bad extent");
      count *= got[k];
    }
    if (count > (size_t(1) << 31)) fail(GMP_ERR_FORMAT, std::string(name) + " is too large");
    std::vector<double> v(count);
    if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(GMP_ERR_FILE,
           std::string("cannot read dataset ") + name + " (HDF5: " + h5::error_stack() + ")");
    for (double x : v)
      if (!std::isfinite(x)) fail(GMP_ERR_FORMAT, std::string(name) + " holds a NaN or Inf value");
    return v;
  }
};

/// The database file, read-only. @pre quiet HDF5 errors (h5::QuietErrors) in the caller.
/// Opens path read-only; *stamp receives its identity (Database::FileStamp).
Handle open_file(const std::string& path, Database::FileStamp* stamp) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw Failure(GMP_ERR_FILE, path + ": no such file");
  if (!S_ISREG(st.st_mode)) throw Failure(GMP_ERR_FILE, path + ": not a regular file");
  *stamp = {static_cast<unsigned long long>(st.st_dev), static_cast<unsigned long long>(st.st_ino),
            static_cast<unsigned long long>(st.st_size),
            static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec};
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  // HDF5's own reason: a lock held by a writer, a damaged superblock, a failed checksum ...
  if (!file.ok())
    throw Failure(GMP_ERR_FILE, path + ": cannot open (HDF5: " + h5::error_stack() + ")");
  return file;
}

/// The file's minor version (database_schema.hpp, kVersionMinor): its attribute version_minor,
/// or, for a file written before that attribute (2.0 to 2.5), the lowest minor version consistent
/// with what the file holds. Decided here once; the loader branches on the version from there on.
int minor_version(const Reader& r) {
  if (H5Aexists(r.file, db::kAttrVersionMinor) > 0) {
    const long m = r.integer_attribute(db::kAttrVersionMinor);
    if (m < 0 || m > db::kVersionMinor)
      r.fail(GMP_ERR_FORMAT,
             "database version " + std::to_string(db::kVersion) + "." + std::to_string(m) +
                 ", this runtime reads up to " + std::to_string(db::kVersion) + "." +
                 std::to_string(db::kVersionMinor) +
                 ": read it with a newer gmp runtime or rebuild it with this gmp-build");
    return static_cast<int>(m);
  }
  if (r.has(db::kK3) || r.has(db::kK4)) return 5;
  if (r.has(db::kPsiL1)) return 4;
  if (r.has(db::kM2)) return 3;
  if (H5Aexists(r.file, db::kAttrNCoordinates) > 0) return 2;
  if (r.has(db::kPrestressForce)) return 1;
  return 0;
}

/// Step 1: the format and the major version (database_schema.hpp). Returns the version.
long check_version(const Reader& r) {
  const hid_t file = r.file;
  if (H5Aexists(file, db::kAttrFormat) <= 0 || r.string_attribute(db::kAttrFormat) != db::kFormat)
    r.fail(GMP_ERR_FORMAT, std::string("not a GMP database (attribute '") + db::kAttrFormat +
                               "' is not \"" + db::kFormat + "\")");
  const long version = r.integer_attribute(db::kAttrVersion);
  if (version == 1)
    r.fail(GMP_ERR_FORMAT,
           "a version-1 database (the slider beam's own format, retired); rebuild it "
           "with this gmp-build from the mechanism form of its input (inputs/slider_beam_*.toml)");
  if (version != db::kVersion)
    r.fail(GMP_ERR_FORMAT, "database version " + std::to_string(version) +
                               ", this runtime reads version " + std::to_string(db::kVersion) +
                               "; rebuild it with this gmp-build");
  return version;
}

/// A database's sizes, and the shape of its datasets.
struct Shape {
  hsize_t N = 0, nd = 0, s = 1, pairs = 1, n_out = 0;
  /// A per-coordinate dataset: the grid index, then (several coordinates) `coordinate`, then
  /// `rest`.
  std::vector<hsize_t> cd(std::vector<hsize_t> coordinate, std::vector<hsize_t> rest) const {
    std::vector<hsize_t> v{N};
    if (s > 1) v.insert(v.end(), coordinate.begin(), coordinate.end());
    v.insert(v.end(), rest.begin(), rest.end());
    return v;
  }
};

/// The grid /theta and the sizes. With s > 1 coordinates the per-coordinate datasets carry the
/// coordinate dimensions after the grid index (Shape::cd).
Shape read_grid(const Reader& r, int minor, long n_modes, Database& d) {
  const long S = minor >= 2 ? r.integer_attribute(db::kAttrNCoordinates) : 1;
  if (S < 1 || S > kMaxAxes)
    r.fail(GMP_ERR_FORMAT, "n_coordinates = " + std::to_string(S) + " outside [1, " +
                               std::to_string(kMaxAxes) + "]");
  d.n_coordinates = static_cast<int>(S);
  std::vector<hsize_t> dims =
      S == 1 ? std::vector<hsize_t>{0} : std::vector<hsize_t>{0, hsize_t(S)};
  d.theta = r.dataset(db::kTheta, dims);
  Shape z;
  z.N = dims[0], z.nd = n_modes, z.s = S, z.pairs = S * (S + 1) / 2;
  const hsize_t N = z.N;
  if (N < 2) r.fail(GMP_ERR_FORMAT, std::string(db::kTheta) + " has fewer than 2 grid points");
  if (S == 1)
    for (hsize_t p = 1; p < N; ++p)
      if (!(d.theta[p] > d.theta[p - 1]))
        r.fail(GMP_ERR_FORMAT, std::string(db::kTheta) + " is not strictly increasing at index " +
                                   std::to_string(p));
  return z;
}

/// /reduced: the reduced equations' tables, as the minor version holds them.
void read_reduced(const Reader& r, int minor, const Shape& z, Database& d) {
  const hsize_t N = z.N, nd = z.nd, s = z.s, pairs = z.pairs;
  const long S = static_cast<long>(z.s);
  auto cd = [&z](std::vector<hsize_t> c, std::vector<hsize_t> rest) { return z.cd(c, rest); };
  auto square = [&](const char* name) {
    std::vector<hsize_t> s{N, nd, nd};
    return r.dataset(name, s);
  };
  d.M = square(db::kMass);
  d.K = square(db::kStiffness);
  {
    std::vector<hsize_t> s1 = cd({s}, {nd, nd}), s2 = cd({s, s}, {nd, nd});
    d.G1 = r.dataset(db::kG1, s1);
    d.H = r.dataset(db::kH, s2);
  }
  std::vector<hsize_t> so{N, 0, nd};
  // The rigid coordinates, the rigid inertia terms, the outputs by name.
  {
    std::vector<hsize_t> a = cd({s}, {nd}), b = cd({pairs}, {nd}), c = cd({s, s}, {nd});
    d.g1 = r.dataset(db::kG1Rigid, a);
    d.g2 = r.dataset(db::kG2Rigid, b);
    d.m1 = r.dataset(db::kM1, c);
  }
  if (!r.has(db::kKg1))
    r.fail(GMP_ERR_FORMAT, std::string("missing dataset ") + db::kKg1 +
                               " (a database from before stress stiffening): rebuild it with this "
                               "gmp-build");
  {
    std::vector<hsize_t> a = cd({s}, {nd, nd}), b = cd({pairs}, {nd, nd});
    d.Kg1 = r.dataset(db::kKg1, a);
    d.Kg2 = r.dataset(db::kKg2, b);
  }
  if (minor >= 5 && (r.has(db::kK3) || r.has(db::kK4))) {  // prestress = "modal"
    if (S > 1)
      r.fail(GMP_ERR_FORMAT,
             std::string(db::kK3) + " with several rigid coordinates is not supported");
    std::vector<hsize_t> s3{N, nd, nd, nd}, s4{N, nd, nd, nd, nd};
    d.K3 = r.dataset(db::kK3, s3);
    d.K4 = r.dataset(db::kK4, s4);
  }
  // Absent from 2.0 (whose Kg are the stress part alone) and without stress stiffening: zero.
  if (minor >= 1 && r.has(db::kPrestressForce)) {
    std::vector<hsize_t> sp{N, 3, nd};
    d.prestress_force = r.dataset(db::kPrestressForce, sp);
  } else {
    d.prestress_force.assign(N * 3 * nd, 0.0);
  }
  {
    std::vector<hsize_t> a = cd({s, s}, {}), b = cd({s, s, s}, {});
    d.m0 = r.dataset(db::kM0, a);
    d.dm0 = r.dataset(db::kDM0, b);
    if (S > 1 && minor >= 3) {  // without it (2.2) free coordinates are refused
      std::vector<hsize_t> c2{N, s, pairs, nd};
      d.m2 = r.dataset(db::kM2, c2);
    }
  }
}

/// /outputs' datasets; sets z.n_out.
void read_output_tables(const Reader& r, Shape& z, Database& d) {
  const hsize_t N = z.N, nd = z.nd, s = z.s;
  auto cd = [&z](std::vector<hsize_t> c, std::vector<hsize_t> rest) { return z.cd(c, rest); };
  std::vector<hsize_t> so{N, 0, nd};
  d.output = r.dataset(db::kY, so);
  std::vector<hsize_t> sy{N, so[1]};
  d.y0 = r.dataset(db::kY0, sy);
  if (r.has(db::kDY0)) {
    std::vector<hsize_t> sd = cd({s}, {so[1]});
    d.dy0 = r.dataset(db::kDY0, sd);
  }
  if (r.has(db::kY2)) {
    std::vector<hsize_t> s2{N, so[1], nd, nd};
    d.Y2 = r.dataset(db::kY2, s2);
  }
  z.n_out = so[1];
}

/// One line per entry of a names attribute.
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  size_t at = 0;
  for (size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1)
    v.push_back(text.substr(at, nl - at));
  return v;
}

Handle open_object(const Reader& r, const char* name) {
  Handle o(H5Oopen(r.file, name, H5P_DEFAULT), H5Oclose);
  if (!o.ok()) r.fail(GMP_ERR_FORMAT, std::string("cannot open ") + name);
  return o;
}

/// A free coordinate's force elements, from the attributes of its /theta or /axes/NAME.
void read_law(const Reader& a, CoordinateLaw& l) {
  l.motor = a.integer_attribute(db::kAttrMotor) != 0;
  l.servo = a.integer_attribute(db::kAttrServo) != 0;
  l.spring = a.integer_attribute(db::kAttrSpring) != 0;
  l.stall_torque = a.real_attribute(db::kAttrStallTorque);
  l.no_load_speed = a.real_attribute(db::kAttrNoLoadSpeed);
  l.kp = a.real_attribute(db::kAttrKp);
  l.kd = a.real_attribute(db::kAttrKd);
  l.stiffness = a.real_attribute(db::kAttrStiffness);
  l.damping = a.real_attribute(db::kAttrDamping);
  l.rest = a.real_attribute(db::kAttrRest);  // real_attribute refuses a non-finite value
  if (l.motor && l.no_load_speed == 0) a.fail(GMP_ERR_FORMAT, "the motor's no_load_speed is 0");
}

/// The rigid coordinates: one /theta with its attributes, or several /axes/NAME whose row-major
/// tensor product /theta must be.
void read_coordinates(const Reader& r, const Shape& z, Database& d) {
  const hsize_t N = z.N;
  const long S = static_cast<long>(z.s);
  const std::string& path = r.path;
  auto object = [&r](const char* name) { return open_object(r, name); };
  if (S > 1) {  // the axes, and the points as their row-major tensor product
    const Handle ga = object(db::kGroupAxes);
    const Reader g{path + ": " + db::kGroupAxes, ga};
    const std::vector<std::string> names = lines(g.string_attribute(db::kAttrNames));
    if (static_cast<long>(names.size()) != S)
      g.fail(GMP_ERR_FORMAT, "attribute 'names' lists " + std::to_string(names.size()) +
                                 " axes for " + std::to_string(S) + " coordinates");
    hsize_t count = 1;
    for (const std::string& name : names) {
      CoordinateAxis x;
      x.name = name;
      const std::string where = std::string(db::kGroupAxes) + "/" + name;
      std::vector<hsize_t> da{0};
      x.values = r.dataset(where.c_str(), da);
      const Handle ax = object(where.c_str());
      const Reader a{path + ": " + where, ax};
      x.units = a.string_attribute(db::kAttrUnits);
      x.imposed = a.integer_attribute(db::kAttrImposed) != 0;
      x.periodic = a.integer_attribute(db::kAttrPeriodic) != 0;
      x.invariant = a.integer_attribute(db::kAttrInvariant) != 0;
      x.period = a.real_attribute(db::kAttrPeriod);
      read_law(a, x.law);
      if (x.values.size() < (x.invariant ? 3u : 2u) || (x.invariant && x.values.size() != 3))
        a.fail(GMP_ERR_FORMAT, "an axis has at least 2 points (an invariant one exactly 3)");
      for (size_t k = 1; k < x.values.size(); ++k)
        if (!(x.values[k] > x.values[k - 1]))
          a.fail(GMP_ERR_FORMAT, "the axis is not strictly increasing");
      if (x.periodic && !(x.period > x.values.back() - x.values.front()))
        a.fail(GMP_ERR_FORMAT, "the period does not exceed the axis's span");
      count *= x.values.size();
      d.axes.push_back(std::move(x));
    }
    if (count != N)
      r.fail(GMP_ERR_FORMAT, std::string(db::kTheta) + " has " + std::to_string(N) +
                                 " points, its axes make " + std::to_string(count));
    for (hsize_t p = 0; p < N; ++p) {
      hsize_t rest = p;
      for (long i = S - 1; i >= 0; --i) {
        const std::vector<double>& v = d.axes[i].values;
        if (d.theta[p * S + i] != v[rest % v.size()])
          r.fail(GMP_ERR_FORMAT, std::string(db::kTheta) + " row " + std::to_string(p) +
                                     " is not the axes' row-major tensor product");
        rest /= v.size();
      }
    }
    d.coordinate = d.axes[0].name;
    d.coordinate_units = d.axes[0].units;
    d.imposed = std::all_of(d.axes.begin(), d.axes.end(),
                            [](const CoordinateAxis& x) { return x.imposed; });
    d.periodic = false;
  } else {
    const Handle th = object(db::kTheta);
    const Reader a{path + ": " + db::kTheta, th};
    d.coordinate = a.string_attribute(db::kAttrName);
    d.coordinate_units = a.string_attribute(db::kAttrUnits);
    d.imposed = a.integer_attribute(db::kAttrImposed) != 0;
    d.periodic = a.integer_attribute(db::kAttrPeriodic) != 0;
    d.period = a.real_attribute(db::kAttrPeriod);
    read_law(a, d.law);
    if (d.periodic && !(d.period > d.theta.back() - d.theta.front()))
      a.fail(GMP_ERR_FORMAT,
             "the period " + std::to_string(d.period) + " does not exceed the grid's span");
    // One coordinate is a grid of one axis: the same description as several.
    CoordinateAxis x;
    x.name = d.coordinate, x.units = d.coordinate_units;
    x.values = d.theta;
    x.imposed = d.imposed, x.periodic = d.periodic, x.period = d.period;
    x.law = d.law;
    d.axes.push_back(std::move(x));
  }
}

/// /outputs' attributes: names, units, dependences and (since 2.2) coordinates, one per output.
void read_output_attributes(const Reader& r, int minor, const Shape& z, Database& d) {
  const std::string& path = r.path;
  const Handle out = open_object(r, db::kGroupOutputs);
  const Reader a{path + ": " + db::kGroupOutputs, out};
  auto lines = [&](const char* name) {
    std::vector<std::string> v;
    const std::string text = a.string_attribute(name);
    size_t at = 0;
    for (size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1)
      v.push_back(text.substr(at, nl - at));
    if (v.size() != z.n_out)
      a.fail(GMP_ERR_FORMAT, std::string("attribute '") + name + "' names " +
                                 std::to_string(v.size()) + " outputs, the datasets hold " +
                                 std::to_string(z.n_out));
    return v;
  };
  d.output_names = lines(db::kAttrNames);
  d.output_units = lines(db::kAttrUnits);
  d.output_depends = lines(db::kAttrDepends);
  if (minor >= 2) d.output_coordinates = lines(db::kAttrOutputCoordinates);
  for (const std::string& dep : d.output_depends)
    if (dep != "configuration" && dep != "coordinate" && dep != "coordinate_rate" &&
        dep != "drive_torque" && dep != "energy" && dep != "time")
      a.fail(GMP_ERR_FORMAT, "unknown output dependence \"" + dep + "\"");
}

/// /loads, when the database has external loads (each dataset then required).
void read_loads(const Reader& r, const Shape& z, Database& d) {
  if (H5Lexists(r.file, db::kGroupLoads, H5P_DEFAULT) <= 0) return;
  const hsize_t N = z.N, nd = z.nd, s = z.s;
  auto cd = [&z](std::vector<hsize_t> c, std::vector<hsize_t> rest) { return z.cd(c, rest); };
  const std::string& path = r.path;
  const Handle lg = open_object(r, db::kGroupLoads);
  const Reader a{path + ": " + db::kGroupLoads, lg};
  d.load_names = lines(a.string_attribute(db::kAttrNames));
  const std::vector<std::string> constant = lines(a.string_attribute(db::kAttrConstant));
  if (constant.size() != d.load_names.size())
    a.fail(GMP_ERR_FORMAT, "attributes 'names' and 'constant' list different numbers of loads");
  for (const std::string& c : constant) {
    if (c != "0" && c != "1")
      a.fail(GMP_ERR_FORMAT, "attribute 'constant' holds \"" + c + "\", not 0 or 1");
    d.load_constant.push_back(c == "1" ? 1 : 0);
  }
  const hsize_t nl = d.load_names.size();
  std::vector<hsize_t> sf{N, nl, nd}, st = cd({s}, {nl}), std_ = cd({s}, {nl, nd});
  d.load_f = r.dataset(db::kLoadForce, sf);
  d.load_tau = r.dataset(db::kLoadTau, st);
  d.load_tau_delta = r.dataset(db::kLoadTauDelta, std_);
  if (r.has(db::kLoadStiffness)) {
    std::vector<hsize_t> sk{N, nl, nd, nd};
    d.load_K = r.dataset(db::kLoadStiffness, sk);
  }
}

/// The named inputs that the builder recorded are those this runtime will offer: a damaged name,
/// flag or load list is refused here rather than giving other inputs.
void check_inputs(const Reader& r, const Shape& z, const Database& d) {
  const long S = static_cast<long>(z.s);
  std::vector<std::string> load_inputs;
  for (size_t k = 0; k < d.load_names.size(); ++k)
    if (!d.load_constant[k]) load_inputs.push_back(d.load_names[k]);
  std::string expected;
  if (S == 1) {
    for (const std::string& name :
         db::input_names(d.coordinate, d.imposed, d.law.servo, load_inputs))
      expected += name + "\n";
  } else {
    for (long i = 0; i < S; ++i) {
      const CoordinateAxis& x = d.axes[i];
      for (const std::string& name :
           db::input_names(x.name, x.imposed, x.law.servo,
                           i + 1 == S ? load_inputs : std::vector<std::string>{}))
        expected += name + "\n";
    }
  }
  if (r.string_attribute(db::kAttrInputs) != expected)
    r.fail(GMP_ERR_FORMAT,
           std::string("attribute '") + db::kAttrInputs +
               "' does not list the inputs that the coordinate and the loads define");
}

/// The integrator's defaults and the Newton tolerance's weights Σ_k |Ψ_kj| (since 2.4 stored; Ψ
/// stays in the file until read_psi asks for it: a database of 10⁴ points and thousands of DOFs
/// holds gigabytes of it).
void read_integrator_and_tolerance(const Reader& r, int minor, const Shape& z, long n_dof,
                                   Database& d) {
  const hsize_t N = z.N, nd = z.nd;
  d.step = r.real_attribute(db::kAttrStep);
  d.rho_inf = r.real_attribute(db::kAttrRhoInf);
  if (!(d.step > 0) || !(d.rho_inf >= 0 && d.rho_inf <= 1))
    r.fail(GMP_ERR_FORMAT, "step = " + std::to_string(d.step) + " s or rho_inf = " +
                               std::to_string(d.rho_inf) + " outside (0, inf) and [0, 1]");
  d.has_psi = r.has(db::kPsi);
  if (minor >= 4) {
    std::vector<hsize_t> sw{N, nd};
    d.psi_l1 = r.dataset(db::kPsiL1, sw);
  } else if (d.has_psi) {  // before 2.4: the sums from Ψ itself, once
    std::vector<hsize_t> sp{N, hsize_t(n_dof), nd};
    const std::vector<double> psi = r.dataset(db::kPsi, sp);
    d.psi_l1.assign(N * nd, 0.0);
    for (hsize_t p = 0; p < N; ++p)
      for (hsize_t k = 0; k < hsize_t(n_dof); ++k)
        for (hsize_t j = 0; j < nd; ++j)
          d.psi_l1[p * nd + j] += std::abs(psi[(p * n_dof + k) * nd + j]);
  }
}

/// A time function's group NAME in `parent` (database_schema.hpp, the scenario).
TimeFunction read_function(const Reader& parent, const char* name) {
  const Handle g = open_object(parent, name);
  const Reader a{parent.path + "/" + name, g};
  const std::string kind = a.string_attribute(db::kAttrKind);
  const std::vector<std::string>& kinds = TimeFunction::kind_names();
  const auto it = std::find(kinds.begin(), kinds.end(), kind);
  if (it == kinds.end()) a.fail(GMP_ERR_FORMAT, "unknown kind \"" + kind + "\"");
  TimeFunction f;
  f.kind = static_cast<TimeFunction::Kind>(it - kinds.begin());
  for (const char* p : db::kFunctionParameters) *f.parameter(p) = a.real_attribute(p);
  return f;
}

/// /scenario (since 2.7): the input's scenario as data, checked against the coordinates, their
/// drives and the loads' inputs; before 2.7 the database stores none.
void read_scenario(const Reader& r, int minor, Database& d) {
  if (minor < 7) return;
  const Handle g = open_object(r, db::kGroupScenario);
  Scenario& s = d.scenario;
  s.t_end = Reader{r.path + ": " + db::kGroupScenario, g}.real_attribute(db::kAttrTEnd);
  s.step = d.step, s.rho_inf = d.rho_inf;
  const Handle gc = open_object(r, db::kGroupScenarioCoordinates);
  const Reader c{r.path + ": " + db::kGroupScenarioCoordinates, gc};
  const std::vector<std::string> names = lines(c.string_attribute(db::kAttrNames));
  if (names.size() != d.axes.size())
    c.fail(GMP_ERR_FORMAT, "lists " + std::to_string(names.size()) +
                               " coordinates, the database has " + std::to_string(d.axes.size()));
  for (size_t i = 0; i < names.size(); ++i) {
    const CoordinateAxis& x = d.axes[i];
    if (names[i] != x.name)
      c.fail(GMP_ERR_FORMAT,
             "coordinate " + std::to_string(i) + " is \"" + names[i] + "\", not " + x.name);
    const Handle gi = open_object(c, names[i].c_str());
    const Reader a{c.path + "/" + names[i], gi};
    Scenario::Coordinate sc;
    sc.name = names[i];
    sc.imposed = x.imposed;
    sc.start = a.real_attribute(db::kAttrStart),
    sc.start_rate = a.real_attribute(db::kAttrStartRate);
    sc.has_motion = a.has(db::kMotion);
    if (sc.has_motion != (x.imposed || x.law.servo))
      a.fail(GMP_ERR_FORMAT, sc.has_motion ? "a motion for a free coordinate without a servo"
                                           : "no motion, which its drive needs");
    if (sc.has_motion) sc.motion = read_function(a, db::kMotion);
    s.coordinates.push_back(sc);
  }
  const Handle gl = open_object(r, db::kGroupScenarioLoads);
  const Reader l{r.path + ": " + db::kGroupScenarioLoads, gl};
  std::vector<std::string> inputs;
  for (size_t k = 0; k < d.load_names.size(); ++k)
    if (!d.load_constant[k]) inputs.push_back(d.load_names[k]);
  if (lines(l.string_attribute(db::kAttrNames)) != inputs)
    l.fail(GMP_ERR_FORMAT, "does not list the loads' inputs of /loads");
  for (const std::string& name : inputs) {
    const Handle gk = open_object(l, name.c_str());
    s.loads.push_back({name, read_function(Reader{l.path + "/" + name, gk}, db::kHistory)});
  }
  try {
    s.check(r.path + ": " + db::kGroupScenario + ":");
  } catch (const InputError& e) {
    throw Failure(GMP_ERR_FORMAT, e.what());
  }
  d.has_scenario = true;
}

/// Step 3: Mr symmetric positive definite at every point.
void check_mass(const Reader& r, const Shape& z, const Database& d) {
  const hsize_t N = z.N, nd = z.nd;
  const long S = static_cast<long>(z.s);
  for (hsize_t p = 0; p < N; ++p) {
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        M(d.M.data() + p * nd * nd, nd, nd);
    if ((M - M.transpose()).norm() > 1e-9 * M.norm() ||
        Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success)
      r.fail(GMP_ERR_FORMAT,
             std::string(db::kMass) + " is not symmetric positive definite at grid point " +
                 std::to_string(p) + " (theta = " + std::to_string(d.theta[p * S]) + ")");
  }
}

}  // namespace
Database load_database(const std::string& path) {
  h5::QuietErrors quiet;
  Database::FileStamp stamp;
  const Handle file = open_file(path, &stamp);
  Reader r{path, file};

  // 1. Format and version.
  const long version = check_version(r);
  const int minor = minor_version(r);
  Database d;
  d.version_minor = minor;
  d.stamp = stamp;
  d.path = path;
  d.version = static_cast<int>(version);
  d.input_text = r.string_attribute(db::kAttrInput);
  d.mode_set = r.string_attribute(db::kAttrModeSet);
  const long n_dof = r.integer_attribute(db::kAttrNDof),
             n_modes = r.integer_attribute(db::kAttrNModes);
  if (n_modes < 1 || n_modes > GMP_MAX_MODES)
    r.fail(GMP_ERR_FORMAT, "n_modes = " + std::to_string(n_modes) + " outside [1, " +
                               std::to_string(GMP_MAX_MODES) + "]");
  if (n_dof < 1) r.fail(GMP_ERR_FORMAT, "n_dof = " + std::to_string(n_dof) + " is not positive");

  // 2. Datasets and attributes, with shapes checked against each other.
  Shape z = read_grid(r, minor, n_modes, d);
  read_reduced(r, minor, z, d);
  read_output_tables(r, z, d);
  read_coordinates(r, z, d);
  read_output_attributes(r, minor, z, d);
  read_loads(r, z, d);
  check_inputs(r, z, d);
  read_integrator_and_tolerance(r, minor, z, n_dof, d);
  read_scenario(r, minor, d);
  d.n_points = static_cast<int>(z.N);
  d.n_modes = static_cast<int>(z.nd);
  d.n_dof = static_cast<int>(n_dof);
  d.n_out = static_cast<int>(z.n_out);

  // 3. Mr symmetric positive definite at every point.
  check_mass(r, z, d);
  return d;
}

std::vector<Scenario::Source> scenario_sources(const Database& d) {
  std::vector<Scenario::Source> k;
  const int nc = static_cast<int>(d.axes.size());
  for (int i = 0; i < nc; ++i) {
    if (d.axes[i].imposed)
      k.insert(k.end(), {{i, 0}, {i, 1}, {i, 2}});
    else if (d.axes[i].law.servo)
      k.insert(k.end(), {{-1, 0}, {i, 0}, {i, 1}});
    else
      k.push_back({-1, 0});
  }
  int load = 0;
  for (size_t l = 0; l < d.load_names.size(); ++l)
    if (!d.load_constant[l]) k.push_back({nc + load++, 0});
  return k;
}

std::vector<double> read_psi(const Database& db) {
  h5::QuietErrors quiet;
  Database::FileStamp now;
  const Handle file = open_file(db.path, &now);
  if (!(now == db.stamp))  // rebuilt or replaced: its Ψ would not be the tables' modes
    throw Failure(GMP_ERR_FILE,
                  db.path +
                      ": the file changed since gmp_open (rebuilt or replaced?): close the "
                      "runtime and open the database again to read its modes");
  const Reader r{db.path, file};
  if (!r.has(db::kPsi))
    r.fail(GMP_ERR_FORMAT,
           std::string("no dataset ") + db::kPsi +
               ": the database was built with gmp-build --no-psi; rebuild it without --no-psi");
  std::vector<hsize_t> sp{hsize_t(db.n_points), hsize_t(db.n_dof), hsize_t(db.n_modes)};
  return r.dataset(db::kPsi, sp);
}

}  // namespace gmp::rt
