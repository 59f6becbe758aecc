#include "builder/database_writer.hpp"

#include <hdf5.h>

#include <algorithm>
#include <functional>

#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "common/hdf5_handle.hpp"

namespace gmp {

namespace {

/// An HDF5 identifier owned by common/hdf5_handle.hpp's class; a failed creation throws with
/// HDF5's own reason.
h5::Handle checked(hid_t id, herr_t (*close)(hid_t), const std::string& what) {
  GMP_VERIFY(id >= 0, "HDF5: " << what << " failed (" << h5::error_stack() << ")");
  return h5::Handle(id, close);
}
using Handle = h5::Handle;

void check(herr_t status, const std::string& what) {
  GMP_VERIFY(status >= 0, "HDF5: " << what << " failed (" << h5::error_stack() << ")");
}

void string_attribute(hid_t obj, const char* name, const std::string& value) {
  const Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type, value.size() + 1), "H5Tset_size");
  check(H5Tset_strpad(type, H5T_STR_NULLTERM), "H5Tset_strpad");
  const Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
  const Handle attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
                              H5Aclose, std::string("attribute ") + name);
  check(H5Awrite(attr, type, value.c_str()), std::string("writing attribute ") + name);
}

template <class T>
void scalar_attribute(hid_t obj, const char* name, hid_t type, T value) {
  const Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
  const Handle attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
                              H5Aclose, std::string("attribute ") + name);
  check(H5Awrite(attr, type, &value), std::string("writing attribute ") + name);
}

/// One dataset of shape [n_points × dims...]: this rank writes the given rows (increasing).
void write_dataset(hid_t file, const char* name, std::vector<hsize_t> dims,
                   const std::vector<int>& rows, bool writes, const char* units,
                   const std::function<void(std::vector<double>&)>& fill) {
  const Handle space = checked(H5Screate_simple(dims.size(), dims.data(), nullptr), H5Sclose, name);
  // Chunked with the Fletcher32 checksum, so that damage to the data itself fails the read.
  const Handle dcpl =
      checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dataset creation property list");
  std::vector<hsize_t> chunk = dims;
  chunk[0] = std::min<hsize_t>(dims[0], 16);
  check(H5Pset_chunk(dcpl, chunk.size(), chunk.data()), "H5Pset_chunk");
  check(H5Pset_fletcher32(dcpl), "H5Pset_fletcher32");
  check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "H5Pset_fill_time");
  const Handle dset =
      checked(H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
              H5Dclose, std::string("creating ") + name);
  string_attribute(dset, db::kAttrUnits, units);
  const hsize_t count = rows.size();
  std::vector<hsize_t> cnt = dims;
  std::vector<double> buf;
  if (writes && count > 0) {
    fill(buf);
    check(H5Sselect_none(space), "H5Sselect_none");
    for (size_t r = 0; r < rows.size();) {  // one hyperslab per run of consecutive rows
      size_t e = r + 1;
      while (e < rows.size() && rows[e] == rows[e - 1] + 1) ++e;
      std::vector<hsize_t> start(dims.size(), 0), block = dims;
      start[0] = rows[r];
      block[0] = e - r;
      check(H5Sselect_hyperslab(space, H5S_SELECT_OR, start.data(), nullptr, block.data(), nullptr),
            std::string("selecting ") + name);
      r = e;
    }
    cnt[0] = count;
  } else {
    check(H5Sselect_none(space), "H5Sselect_none");
    cnt[0] = 0;
  }
  const Handle mem =
      checked(H5Screate_simple(cnt.size(), cnt.data(), nullptr), H5Sclose, "memory space");
  if (!(writes && count > 0)) check(H5Sselect_none(mem), "H5Sselect_none");
  const Handle dxpl = checked(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "transfer property list");
  check(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), "H5Pset_dxpl_mpio");
  const double dummy = 0.0;
  check(H5Dwrite(dset, H5T_NATIVE_DOUBLE, mem, space, dxpl, buf.empty() ? &dummy : buf.data()),
        std::string("writing ") + name);
}

/// Creates the file collectively with the root attributes that every version has.
Handle create_file(MPI_Comm comm, const std::string& path, const DatabaseHeader& h, int version) {
  H5Eset_auto2(H5E_DEFAULT, nullptr,
               nullptr);  // errors come back as status codes, with our message
  const Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access property list");
  check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "H5Pset_fapl_mpio");
  check(H5Pset_all_coll_metadata_ops(fapl, true), "H5Pset_all_coll_metadata_ops");
  check(H5Pset_coll_metadata_write(fapl, true), "H5Pset_coll_metadata_write");
  // The newest file format: its superblock, object headers (attributes included) and indices
  // carry checksums, so damaged metadata is refused on open instead of read as something else.
  check(H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "H5Pset_libver_bounds");
  Handle file = checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose,
                        "creating " + path);
  string_attribute(file, db::kAttrFormat, db::kFormat);
  scalar_attribute(file, db::kAttrVersion, H5T_NATIVE_INT, version);
  scalar_attribute(file, db::kAttrVersionMinor, H5T_NATIVE_INT, db::kVersionMinor);
  string_attribute(file, db::kAttrInput, h.input_text);
  string_attribute(file, db::kAttrModeSet, h.mode_set);
  scalar_attribute(file, db::kAttrNDof, H5T_NATIVE_INT, h.n_dof);
  scalar_attribute(file, db::kAttrNModes, H5T_NATIVE_INT, h.n_modes);
  scalar_attribute(file, db::kAttrRanks, H5T_NATIVE_INT, h.ranks);
  scalar_attribute(file, db::kAttrRanksPerPoint, H5T_NATIVE_INT, h.ranks_per_point);
  scalar_attribute(file, db::kAttrBuildSeconds, H5T_NATIVE_DOUBLE, h.build_seconds);
  return file;
}

Handle create_group(hid_t file, const char* name) {
  return checked(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, name);
}

/// A time function as the group NAME of `parent`: its kind and parameters as attributes.
void write_function(hid_t parent, const char* name, const TimeFunction& f) {
  const Handle g = create_group(parent, name);
  string_attribute(g, db::kAttrKind, TimeFunction::kind_names()[static_cast<int>(f.kind)]);
  TimeFunction copy = f;
  for (const char* p : db::kFunctionParameters)
    scalar_attribute(g, p, H5T_NATIVE_DOUBLE, *copy.parameter(p));
}

/// /scenario (common/database_schema.hpp): the scenario as data, attributes only.
void write_scenario(hid_t file, const Scenario& s) {
  const Handle g = create_group(file, db::kGroupScenario);
  scalar_attribute(g, db::kAttrTEnd, H5T_NATIVE_DOUBLE, s.t_end);
  const Handle gc = create_group(file, db::kGroupScenarioCoordinates);
  std::string names;
  for (const Scenario::Coordinate& c : s.coordinates) {
    names += c.name + "\n";
    const Handle gi = create_group(gc, c.name.c_str());
    scalar_attribute(gi, db::kAttrStart, H5T_NATIVE_DOUBLE, c.start);
    scalar_attribute(gi, db::kAttrStartRate, H5T_NATIVE_DOUBLE, c.start_rate);
    if (c.has_motion) write_function(gi, db::kMotion, c.motion);
  }
  string_attribute(gc, db::kAttrNames, names);
  const Handle gl = create_group(file, db::kGroupScenarioLoads);
  names.clear();
  for (const Scenario::Load& l : s.loads) {
    names += l.name + "\n";
    const Handle gk = create_group(gl, l.name.c_str());
    write_function(gk, db::kHistory, l.history);
  }
  string_attribute(gl, db::kAttrNames, names);
}

/// Row-major copy of a per-point matrix, vector (one row) or scalar of records of any type.
template <class Rec>
std::function<void(std::vector<double>&)> rows_of_records(
    const std::vector<Rec>& recs, std::function<Eigen::MatrixXd(const Rec&)> get) {
  return [&recs, get](std::vector<double>& buf) {
    for (const Rec& r : recs) {
      const Eigen::MatrixXd m = get(r);
      for (int i = 0; i < m.rows(); ++i)
        for (int j = 0; j < m.cols(); ++j) buf.push_back(m(i, j));
    }
  };
}

}  // namespace

namespace {

/// The root attributes of a mechanism database beyond every version's (create_file), its named
/// inputs and its scenario.
void write_root_attributes(hid_t file, const MechanismHeader& mh) {
  const int S = static_cast<int>(mh.coordinates.size());
  scalar_attribute(file, db::kAttrNCoordinates, H5T_NATIVE_INT, S);
  scalar_attribute(file, db::kAttrNOutputs, H5T_NATIVE_INT, static_cast<int>(mh.outputs.size()));
  scalar_attribute(file, db::kAttrStep, H5T_NATIVE_DOUBLE, mh.step);
  scalar_attribute(file, db::kAttrRhoInf, H5T_NATIVE_DOUBLE, mh.rho_inf);
  scalar_attribute(file, db::kAttrStressStiffening, H5T_NATIVE_INT, mh.stress_stiffening ? 1 : 0);
  std::string inputs;
  std::vector<std::string> load_inputs;
  for (const LoadInfo& l : mh.loads)
    if (!l.constant) load_inputs.push_back(l.name);
  for (int i = 0; i < S; ++i) {
    const CoordinateHeader& c = mh.coordinates[i];
    for (const std::string& name : db::input_names(
             c.name, c.imposed, c.law.servo, i + 1 == S ? load_inputs : std::vector<std::string>{}))
      inputs += name + "\n";
  }
  string_attribute(file, db::kAttrInputs, inputs);
  write_scenario(file, mh.scenario);
}

/// The groups /reduced, /modes, /outputs, and the attributes of the outputs and the modes.
void write_groups(hid_t file, const MechanismHeader& mh) {
  const Handle g1 = create_group(file, db::kGroupReduced), g2 = create_group(file, db::kGroupModes),
               g3 = create_group(file, db::kGroupOutputs);
  std::string names, units, depends;
  for (const OutputInfo& o : mh.outputs) {
    names += o.name + "\n";
    units += (o.units.empty() ? "1" : o.units) + "\n";
    using D = OutputInfo::Depends;
    depends += std::string(o.depends == D::configuration     ? "configuration"
                           : o.depends == D::coordinate      ? "coordinate"
                           : o.depends == D::coordinate_rate ? "coordinate_rate"
                           : o.depends == D::drive_torque    ? "drive_torque"
                           : o.depends == D::energy          ? "energy"
                                                             : "time") +
               "\n";
  }
  string_attribute(g3, db::kAttrNames, names);
  string_attribute(g3, db::kAttrUnits, units);
  string_attribute(g3, db::kAttrDepends, depends);
  std::string output_coordinates;  // the coordinate of a coordinate, rate or drive-torque output
  for (const OutputInfo& o : mh.outputs)
    output_coordinates +=
        (o.coordinate >= 0 && o.coordinate < static_cast<int>(mh.coordinates.size())
             ? mh.coordinates[o.coordinate].name
             : std::string()) +
        "\n";
  string_attribute(g3, db::kAttrOutputCoordinates, output_coordinates);
  std::string kinds;
  for (const std::string& k : mh.mode_kinds) kinds += k + "\n";
  string_attribute(g2, db::kAttrKinds, kinds);
}

/// A coordinate's attributes on its /theta or /axes/NAME.
void coordinate_attributes(hid_t obj, const CoordinateHeader& c) {
  string_attribute(obj, db::kAttrName, c.name);
  scalar_attribute(obj, db::kAttrImposed, H5T_NATIVE_INT, c.imposed ? 1 : 0);
  scalar_attribute(obj, db::kAttrPeriodic, H5T_NATIVE_INT, c.periodic ? 1 : 0);
  scalar_attribute(obj, db::kAttrPeriod, H5T_NATIVE_DOUBLE, c.period);
  scalar_attribute(obj, db::kAttrRangeMin, H5T_NATIVE_DOUBLE, c.range_min);
  scalar_attribute(obj, db::kAttrRangeMax, H5T_NATIVE_DOUBLE, c.range_max);
  const CoordinateLaw& l = c.law;
  for (const auto& [name, on] :
       {std::pair{db::kAttrMotor, l.motor}, {db::kAttrServo, l.servo}, {db::kAttrSpring, l.spring}})
    scalar_attribute(obj, name, H5T_NATIVE_INT, on ? 1 : 0);
  for (const auto& [name, x] : {std::pair{db::kAttrStallTorque, l.stall_torque},
                                {db::kAttrNoLoadSpeed, l.no_load_speed},
                                {db::kAttrKp, l.kp},
                                {db::kAttrKd, l.kd},
                                {db::kAttrStiffness, l.stiffness},
                                {db::kAttrDamping, l.damping},
                                {db::kAttrRest, l.rest}})
    scalar_attribute(obj, name, H5T_NATIVE_DOUBLE, x);
}

/// Per-coordinate matrices stacked row-wise: the row-major copy is [s × rows × cols].
Eigen::MatrixXd stack(const std::vector<Eigen::MatrixXd>& list) {
  Eigen::Index rows = 0;
  for (const Eigen::MatrixXd& m : list) rows += m.rows();
  Eigen::MatrixXd out(rows, list.empty() ? 0 : list[0].cols());
  Eigen::Index at = 0;
  for (const Eigen::MatrixXd& m : list) out.middleRows(at, m.rows()) = m, at += m.rows();
  return out;
}
Eigen::MatrixXd row(const Eigen::VectorXd& v) { return Eigen::MatrixXd(v.transpose()); }
Eigen::MatrixXd scalar(double x) { return Eigen::MatrixXd::Constant(1, 1, x); }

/// The per-point datasets, each written collectively from the records (write_dataset): the
/// coordinates, the reduced tables, the outputs', the loads' and the modes'.
struct Tables {
  using R = const MechanismRecord&;
  hid_t file;
  const MechanismHeader& mh;
  const std::vector<int>& rows;
  const std::vector<MechanismRecord>& recs;
  bool writes;
  int S;
  hsize_t N, nd, n, no, s, pairs;
  std::string u, per, per2;  ///< the coordinate unit ("coordinate unit" for several), " per " it

  Tables(hid_t f, const MechanismHeader& h, const std::vector<int>& r,
         const std::vector<MechanismRecord>& records, bool w)
      : file(f),
        mh(h),
        rows(r),
        recs(records),
        writes(w),
        S(static_cast<int>(h.coordinates.size())),
        N(h.base.n_points),
        nd(h.base.n_modes),
        n(h.base.n_dof),
        no(h.outputs.size()),
        s(S),
        pairs(S * (S + 1) / 2),
        u(S == 1 ? h.coordinates[0].units : "coordinate unit"),
        per(" per " + u),
        per2(" per " + u + "^2") {}
  std::function<void(std::vector<double>&)> of(std::function<Eigen::MatrixXd(R)> get) const {
    return rows_of_records<MechanismRecord>(recs, std::move(get));
  }
  void put(const char* name, const std::vector<hsize_t>& dims, const std::string& units,
           const std::function<void(std::vector<double>&)>& fill) const {
    write_dataset(file, name, dims, rows, writes, units.c_str(), fill);
  }
  /// The coordinate dimensions follow the grid index, and are left out with one coordinate.
  std::vector<hsize_t> dims(std::vector<hsize_t> coordinate, std::vector<hsize_t> rest) const {
    std::vector<hsize_t> d{N};
    if (S > 1) d.insert(d.end(), coordinate.begin(), coordinate.end());
    d.insert(d.end(), rest.begin(), rest.end());
    return d;
  }

  void coordinates() const {
    if (S == 1) {
      put(db::kTheta, {N}, u.c_str(), of([&](R r) { return scalar(r.theta); }));
      const Handle th = checked(H5Dopen2(file, db::kTheta, H5P_DEFAULT), H5Dclose, db::kTheta);
      coordinate_attributes(th, mh.coordinates[0]);
    } else {
      put(db::kTheta, {N, s}, "each coordinate's (/axes/NAME)",
          of([&](R r) { return row(r.thetas); }));
      const Handle ga = create_group(file, db::kGroupAxes);
      std::string names;
      for (const CoordinateHeader& c : mh.coordinates) {
        names += c.name + "\n";
        const hsize_t na = c.values.size();
        const Handle space = checked(H5Screate_simple(1, &na, nullptr), H5Sclose, "axis space");
        const std::string name = std::string(db::kGroupAxes) + "/" + c.name;
        const Handle d = checked(H5Dcreate2(file, name.c_str(), H5T_NATIVE_DOUBLE, space,
                                            H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                 H5Dclose, "creating " + name);
        check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.values.data()),
              "writing " + name);
        string_attribute(d, db::kAttrUnits, c.units);
        coordinate_attributes(d, c);
        scalar_attribute(d, db::kAttrInvariant, H5T_NATIVE_INT, c.invariant ? 1 : 0);
      }
      string_attribute(ga, db::kAttrNames, names);
    }
  }

  void reduced() const {
    const char* modal = "SI in modal coordinates (every mode of unit modal mass, kg^(1/2))";
    put(db::kMass, {N, nd, nd}, modal, of([](R r) { return r.M; }));
    put(db::kStiffness, {N, nd, nd}, modal, of([](R r) { return r.K; }));
    put(db::kG1, dims({s}, {nd, nd}), ("modal" + per).c_str(),
        of([&](R r) { return stack(r.G1); }));
    put(db::kH, dims({s, s}, {nd, nd}), ("modal" + per2).c_str(),
        of([&](R r) { return stack(r.H); }));
    const std::string kg = mh.stress_stiffening ? "" : " (zero: built without stress stiffening)";
    put(db::kKg1, dims({s}, {nd, nd}),
        ("modal stiffness (as K) per " + u + "/s^2 of theta''" + kg).c_str(),
        of([](R r) { return r.Kg1; }));
    put(db::kKg2, dims({pairs}, {nd, nd}),
        ("modal stiffness (as K) per (" + u + "/s)^2 of theta'^2" + kg).c_str(),
        of([](R r) { return r.Kg2; }));
    if (mh.stress_stiffening)
      put(db::kPrestressForce, {N, 3, nd},
          ("modal force (as K times a modal coordinate) per " + u +
           "^2/s^4: rows theta''^2, theta'' theta'^2, "
           "theta'^4")
              .c_str(),
          of([](R r) { return r.prestress_force; }));
    if (mh.modal_prestress) {
      put(db::kK3, {N, nd, nd, nd}, "modal stiffness (as K) per modal unit",
          of([](R r) { return r.K3; }));
      put(db::kK4, {N, nd, nd, nd, nd}, "modal stiffness (as K) per modal unit squared",
          of([](R r) { return r.K4; }));
    }
    put(db::kG1Rigid, dims({s}, {nd}), ("kg^(1/2) m" + per).c_str(),
        of([&](R r) { return Eigen::MatrixXd(r.g1.transpose()); }));
    put(db::kG2Rigid, dims({pairs}, {nd}), ("kg^(1/2) m" + per2).c_str(),
        of([&](R r) { return Eigen::MatrixXd(r.g2.transpose()); }));
    put(db::kM1, dims({s, s}, {nd}), ("kg^(1/2) m" + per2).c_str(), of([&](R r) {
          std::vector<Eigen::MatrixXd> t;
          for (const Eigen::MatrixXd& m : r.m1) t.push_back(m.transpose());  // row j: Ψ,iᵀMρ,j
          return stack(t);
        }));
    if (s > 1)
      put(db::kM2, {N, s, pairs, nd}, ("kg^(1/2) m" + per2).c_str(), of([&](R r) {
            std::vector<Eigen::MatrixXd> t;
            for (const Eigen::MatrixXd& m : r.m2)
              t.push_back(m.transpose());  // row pair(b, c): Ψ,aᵀMρ,bc
            return stack(t);
          }));
    put(db::kM0, dims({s, s}, {}), ("kg m^2" + per2).c_str(), of([&](R r) { return r.m0; }));
    put(db::kDM0, dims({s, s, s}, {}), ("kg m^2 per " + u + "^3").c_str(),
        of([&](R r) { return stack(r.dm0); }));
  }

  void outputs() const {
    put(db::kY0, {N, no}, "the outputs' units (/outputs attribute units)",
        of([&](R r) { return row(r.y0); }));
    put(db::kY, {N, no, nd}, "the outputs' units per modal unit", of([](R r) { return r.Y; }));
    put(db::kDY0, dims({s}, {no}), ("the outputs' units" + per).c_str(),
        of([&](R r) { return Eigen::MatrixXd(r.dy0.transpose()); }));
    if (mh.second_order_outputs)
      put(db::kY2, {N, no, nd, nd}, "the outputs' units per modal unit^2",
          of([](R r) { return r.Y2; }));
  }

  void loads() const {
    if (!mh.loads.empty()) {
      const Handle g4 = create_group(file, db::kGroupLoads);
      std::string load_names, constant;
      for (const LoadInfo& l : mh.loads)
        load_names += l.name + "\n", constant += (l.constant ? "1\n" : "0\n");
      string_attribute(g4, db::kAttrNames, load_names);
      string_attribute(g4, db::kAttrConstant, constant);
      const hsize_t nl = mh.loads.size();
      const std::string force = u == "m" ? "N" : "N m";
      put(db::kLoadForce, {N, nl, nd}, "N kg^(-1/2) (a modal force) per unit amplitude",
          of([](R r) { return r.load_f; }));
      put(db::kLoadTau, dims({s}, {nl}), (force + " per unit amplitude").c_str(),
          of([&](R r) { return Eigen::MatrixXd(r.load_tau.transpose()); }));
      put(db::kLoadTauDelta, dims({s}, {nl, nd}),
          (force + " per modal unit per unit amplitude").c_str(),
          of([&](R r) { return stack(r.load_tau_delta); }));
      if (mh.load_stiffening)
        put(db::kLoadStiffness, {N, nl, nd, nd}, "modal stiffness (as K) per unit amplitude",
            of([&](R r) { return stack(r.load_K); }));
    }
  }

  void modes() const {
    const DatabaseHeader& h = mh.base;
    if (h.write_psi) {
      put(db::kPsi, {N, n, nd}, "DOF units per modal unit", of([](R r) { return r.psi; }));
      put(db::kPsiTheta, dims({s}, {n, nd}), ("DOF units per modal unit" + per).c_str(),
          of([&](R r) { return stack(r.psi_theta); }));
    }
    put(db::kPsiL1, {N, nd}, "DOF units per modal unit",
        of([](R r) { return Eigen::MatrixXd(r.psi.cwiseAbs().colwise().sum()); }));
    put(db::kFrequency, {N, hsize_t(h.n_freq)}, "Hz", of([&](R r) { return row(r.frequency_hz); }));
    put(db::kRotation, {N, nd}, "1", of([&](R r) { return row(r.rotation); }));
    put(db::kMac, {N, nd}, "1", of([&](R r) { return row(r.mac); }));
  }
};

}  // namespace

void write_mechanism_database(MPI_Comm comm, const std::string& path, const MechanismHeader& mh,
                              const std::vector<int>& rows,
                              const std::vector<MechanismRecord>& recs, bool writes) {
  const DatabaseHeader& h = mh.base;
  const int S = static_cast<int>(mh.coordinates.size());
  GMP_VERIFY(S >= 1, "a database needs a rigid coordinate");
  for (const MechanismRecord& r :
       recs)  // before the file is created: nothing is written for a bad record
    GMP_VERIFY(static_cast<int>(r.G1.size()) == S && r.thetas.size() == S,
               "the database has " << S << " rigid coordinates; the record at theta = " << r.theta
                                   << " has " << r.thetas.size());
  // 1. The file, its root attributes and groups.
  const Handle file = create_file(comm, path, h, db::kVersion);
  write_root_attributes(file, mh);
  write_groups(file, mh);
  // 2. The per-point datasets, in the schema's order.
  const Tables t(file, mh, rows, recs, writes);
  t.coordinates();
  t.reduced();
  t.outputs();
  t.loads();
  t.modes();
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flushing " + path);
}

}  // namespace gmp
