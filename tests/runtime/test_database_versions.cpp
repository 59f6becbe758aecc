// The database format's versions (docs/database-format.md): a file of each supported minor
// version is read, with the version the loader decides, and gives the same run as the file this
// builder wrote; a newer minor version and another major version are refused with what to do.
// The older files are made from the fixture's databases by taking away what later versions added
// (and the version_minor attribute, which files before 2.6 do not have).
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/database_schema.hpp"
#include "gmp_runtime.h"
#include "runtime/database.hpp"

namespace gmp {
namespace {

std::string db(const std::string& name) { return std::string(GMP_DB_DIR) + "/" + name; }

/// A copy of fixture database `name` with the datasets or groups `drop` and the root attributes
/// `attrs` removed, each group attribute `group_attrs` (group, attribute) removed, and, if
/// `minor` >= 0, the attribute version_minor set to it. /scenario (2.7) is always dropped.
std::string downgraded(const std::string& name, const std::string& to,
                       std::vector<const char*> drop, const std::vector<const char*>& attrs,
                       const std::vector<std::pair<const char*, const char*>>& group_attrs = {},
                       int minor = -1) {
  drop.push_back(db::kGroupScenario);
  const std::string out = ::testing::TempDir() + "/" + to;
  {
    std::ifstream in(db(name), std::ios::binary);
    std::ofstream(out, std::ios::binary) << in.rdbuf();
  }
  const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0) << out;
  for (const char* d : drop) EXPECT_GE(H5Ldelete(f, d, H5P_DEFAULT), 0) << d;
  for (const char* a : attrs) EXPECT_GE(H5Adelete(f, a), 0) << a;
  for (const auto& [g, a] : group_attrs) EXPECT_GE(H5Adelete_by_name(f, g, a, H5P_DEFAULT), 0) << a;
  if (minor >= 0) {
    const hid_t a = H5Aopen(f, db::kAttrVersionMinor, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_INT, &minor), 0);
    H5Aclose(a);
  }
  H5Fclose(f);
  return out;
}

/// Every output of the first `steps` steps of the database's run: each imposed coordinate held
/// at the middle of its range and moved by a sine, each free one started at rest there.
std::vector<double> run(const std::string& path, int steps, gmp_status* status) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  std::vector<double> y;
  if ((*status = gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err)) != GMP_OK) {
    ADD_FAILURE() << err;
    return y;
  }
  const int s = gmp_n_coordinates(rt);
  std::vector<double> mid(s), zero(s, 0.0);
  for (int i = 0; i < s; ++i) {
    double lo, hi;
    gmp_coordinate_range_at(rt, i, &lo, &hi);
    mid[i] = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.3;
  }
  auto set_imposed = [&](double t) {
    for (int i = 0; i < s; ++i) {
      const std::string name = gmp_coordinate_name_at(rt, i);
      const int k = gmp_input_index(rt, name.c_str());
      if (k < 0) continue;  // a free coordinate
      gmp_set_input(rt, k, mid[i] + 0.1 * std::sin(20 * t));
      gmp_set_input(rt, gmp_input_index(rt, (name + "_dot").c_str()), 2 * std::cos(20 * t));
      gmp_set_input(rt, gmp_input_index(rt, (name + "_ddot").c_str()), -40 * std::sin(20 * t));
    }
  };
  set_imposed(0);
  *status = gmp_reset_coordinates(rt, 0, mid.data(), zero.data(), s);
  std::vector<double> out(gmp_n_outputs(rt));
  for (int n = 1; n <= steps && *status == GMP_OK; ++n) {
    set_imposed(n * gmp_step_size(rt));
    if ((*status = gmp_step(rt)) != GMP_OK) break;
    gmp_get_outputs(rt, out.data(), out.size());
    y.insert(y.end(), out.begin(), out.end());
  }
  if (*status != GMP_OK) ADD_FAILURE() << path << ": " << gmp_error_message(rt);
  gmp_close(&rt);
  return y;
}

struct Version {
  const char* what;
  int minor;
  std::string path;
  const char* original;
};

TEST(Database, ReadsAFileOfEachSupportedVersion) {
  using P = std::pair<const char*, const char*>;
  const char* vm = db::kAttrVersionMinor;
  const Version versions[] = {
      // 2.7 as this builder writes it: one coordinate, several, the modal prestress.
      {"2.7, one coordinate", 7, db("2eig.h5"), "2eig.h5"},
      {"2.7, the modal prestress", 7, db("crank_motor.h5"), "crank_motor.h5"},
      {"2.7, two free coordinates", 7, db("arm_servo.h5"), "arm_servo.h5"},
      {"2.6", 6, downgraded("arm_servo.h5", "v6.h5", {}, {}, {}, 6), "arm_servo.h5"},
      {"2.5", 5, downgraded("crank_motor.h5", "v5.h5", {}, {vm}), "crank_motor.h5"},
      {"2.4", 4, downgraded("arm_servo.h5", "v4.h5", {}, {vm}), "arm_servo.h5"},
      {"2.3", 3, downgraded("arm_servo.h5", "v3.h5", {db::kPsiL1}, {vm}), "arm_servo.h5"},
      {"2.2", 2, downgraded("2eig.h5", "v2.h5", {db::kPsiL1}, {vm}), "2eig.h5"},
      {"2.1", 1,
       downgraded("crank_motor_tangent.h5", "v1.h5", {db::kPsiL1}, {vm, db::kAttrNCoordinates},
                  {P{db::kGroupOutputs, db::kAttrOutputCoordinates}}),
       "crank_motor_tangent.h5"},
      {"2.0", 0,
       downgraded("2eig.h5", "v0.h5", {db::kPsiL1}, {vm, db::kAttrNCoordinates},
                  {P{db::kGroupOutputs, db::kAttrOutputCoordinates}}),
       "2eig.h5"},
  };
  for (const Version& v : versions) {
    SCOPED_TRACE(v.what);
    const rt::Database d = rt::load_database(v.path);
    EXPECT_EQ(d.version, 2);
    EXPECT_EQ(d.version_minor, v.minor);
    EXPECT_EQ(d.has_scenario, v.minor >= 7) << "the scenario is stored since 2.7";
    gmp_status a, b;
    const std::vector<double> got = run(v.path, 100, &a), want = run(db(v.original), 100, &b);
    ASSERT_EQ(a, GMP_OK);
    ASSERT_EQ(b, GMP_OK);
    ASSERT_FALSE(want.empty());
    EXPECT_EQ(got, want) << "what an older file lacks is derived exactly, or was zero";
  }

  // Several free coordinates need /reduced/m2 (2.3): a 2.2 file of them opens and refuses them.
  const std::string v2 = downgraded("arm_servo.h5", "v2_free.h5", {db::kPsiL1, db::kM2}, {vm});
  EXPECT_EQ(rt::load_database(v2).version_minor, 2);
  char err[1024];
  gmp_runtime* handle = nullptr;
  const gmp_status s = gmp_open(v2.c_str(), GMP_INTERP_LINEAR, &handle, err, sizeof err);
  EXPECT_EQ(s, GMP_ERR_FORMAT);
  EXPECT_NE(std::string(err).find("database version 2.3"), std::string::npos) << err;
  gmp_close(&handle);
}

TEST(Database, ANewerMinorVersionIsRefusedWithWhatToDo) {
  const std::string path = ::testing::TempDir() + "/v7.h5";
  {
    std::ifstream in(db("2eig.h5"), std::ios::binary);
    std::ofstream(path, std::ios::binary) << in.rdbuf();
  }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, db::kAttrVersionMinor, H5P_DEFAULT);
  const int newer = db::kVersionMinor + 1;
  H5Awrite(a, H5T_NATIVE_INT, &newer);
  H5Aclose(a);
  H5Fclose(f);
  char err[1024];
  gmp_runtime* handle = nullptr;
  EXPECT_EQ(gmp_open(path.c_str(), GMP_INTERP_LINEAR, &handle, err, sizeof err), GMP_ERR_FORMAT);
  EXPECT_EQ(handle, nullptr);
  const std::string want = "database version 2." + std::to_string(newer) +
                           ", this runtime reads up to 2." + std::to_string(db::kVersionMinor);
  EXPECT_NE(std::string(err).find(want), std::string::npos) << err;
  EXPECT_NE(std::string(err).find("v7.h5"), std::string::npos) << "the file is named: " << err;
}

}  // namespace
}  // namespace gmp
