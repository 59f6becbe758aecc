// The scenario a database stores (/scenario, database 2.7) is the one its input describes: for
// every database of the fixture, the runtime's gmp_scenario_inputs, gmp_scenario_start and
// gmp_scenario_end_time equal, bit for bit, what the input parsed again and the full model built
// from it give (the path gmp-sim and the FMU took before: each coordinate's motion as the model
// resolves it, the loads' histories, the initial state); gmp_scenario_set equals the input's --set
// where both apply; and a database before 2.7 is refused by these calls with what to do.
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/database_schema.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "gmp_runtime.h"

namespace gmp {
namespace {

std::string db(const std::string& name) { return std::string(GMP_DB_DIR) + "/" + name; }

struct Handle {
  gmp_runtime* rt = nullptr;
  explicit Handle(const std::string& path) {
    char err[1024];
    if (gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK)
      ADD_FAILURE() << err;
  }
  ~Handle() { gmp_close(&rt); }
};

/// Every input at t as gmp-sim set them from the parsed input and the model: an imposed
/// coordinate's θ, θ̇, θ̈; a free one's force 0 and its servo's reference; the loads' histories.
std::vector<double> inputs_from_the_input(gmp_runtime* rt, const MechanismSpec& spec,
                                          const Mechanism& model, double t) {
  std::vector<double> u(gmp_n_inputs(rt), -99.0);
  for (int i = 0; i < gmp_n_coordinates(rt); ++i) {
    const std::string name = model.coordinate(i).name;
    double g[3];
    model.coordinate(i).motion.evaluate(t, g);
    const int k = gmp_input_index(rt, name.c_str());
    if (k >= 0) {
      for (int j = 0; j < 3; ++j) u[k + j] = g[j];
      continue;
    }
    u[gmp_input_index(rt, (name + "_force").c_str())] = 0.0;
    if (const int r = gmp_input_index(rt, (name + "_ref").c_str()); r >= 0)
      u[r] = g[0], u[r + 1] = g[1];
  }
  for (const LoadSpec& l : spec.loads)
    u.at(gmp_input_index(rt, l.name.c_str())) = l.history.value(t);
  return u;
}

/// The stored scenario against the input's at t = 0, inside, at and past t_end.
void expect_the_input_scenario(gmp_runtime* rt, const MechanismSpec& spec,
                               const std::string& what) {
  SCOPED_TRACE(what);
  const Mechanism model(spec);
  double t_end = 0;
  ASSERT_EQ(gmp_scenario_end_time(rt, &t_end), GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(t_end, spec.integrator.t_end);
  EXPECT_EQ(gmp_step_size(rt), spec.integrator.step);
  EXPECT_EQ(gmp_rho_inf(rt), spec.integrator.rho_inf);
  for (double t : {0.0, 0.013, 0.37 * t_end, t_end, 1.3 * t_end}) {
    std::vector<double> u(gmp_n_inputs(rt));
    ASSERT_EQ(gmp_scenario_inputs(rt, t, u.data(), u.size()), GMP_OK) << gmp_error_message(rt);
    EXPECT_EQ(u, inputs_from_the_input(rt, spec, model, t)) << "t = " << t;
  }
  const int S = gmp_n_coordinates(rt);
  std::vector<double> theta(S), rate(S);
  ASSERT_EQ(gmp_scenario_start(rt, theta.data(), rate.data(), S), GMP_OK);
  Eigen::VectorXd q0, v0;
  model.initial_state(q0, v0);
  for (int i = 0; i < S; ++i) {
    EXPECT_EQ(theta[i], q0(model.rigid_coordinates().at(i).dof));
    EXPECT_EQ(rate[i], v0(model.rigid_coordinates().at(i).dof));
  }
}

TEST(Scenario, EveryDatabaseStoresTheScenarioOfItsInput) {
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GMP_DB_DIR)) {
    if (entry.path().extension() != ".h5") continue;
    const std::string path = entry.path().string();
    char err[1024];
    gmp_runtime* rt = nullptr;
    if (gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK) continue;
    expect_the_input_scenario(rt, parse_mechanism(gmp_input_text(rt), path), path);
    gmp_close(&rt);
    ++compared;
  }
  EXPECT_GE(compared, 60) << "the fixture's databases";
}

TEST(Scenario, ItsChangesAreTheInputsSetWhereBothApply) {
  const std::pair<const char*, std::vector<std::string>> cases[] = {
      {"crank_np1.h5",
       {"coordinates.phi1.motion.speed=100", "coordinates.phi1.motion.duration=0.02"}},
      {"2eig.h5", {"loads[0].history.amplitude=2", "integrator.step=4e-5", "integrator.t_end=0.1"}},
      {"2eig.h5", {"coordinates.theta.motion.frequency=3", "integrator.rho_inf=0.5"}},
      {"arm.h5", {"coordinates.theta2.motion.amplitude=1.0"}},
      {"arm_servo.h5", {"coordinates.theta1.motion.duration=0.5"}},
  };
  for (const auto& [name, sets] : cases) {
    Handle h(db(name));
    ASSERT_NE(h.rt, nullptr);
    std::vector<const char*> list;
    for (const std::string& s : sets) list.push_back(s.c_str());
    ASSERT_EQ(gmp_scenario_set(h.rt, list.data(), list.size()), GMP_OK) << gmp_error_message(h.rt);
    expect_the_input_scenario(h.rt, parse_mechanism(gmp_input_text(h.rt), db(name), sets),
                              std::string(name) + " with " + sets[0]);
  }
}

TEST(Scenario, ARefusedChangeChangesNothing) {
  Handle h(db("2eig.h5"));
  ASSERT_NE(h.rt, nullptr);
  const double step = gmp_step_size(h.rt);
  std::vector<double> before(gmp_n_inputs(h.rt)), after(before.size());
  ASSERT_EQ(gmp_scenario_inputs(h.rt, 0.1, before.data(), before.size()), GMP_OK);
  const char* list[] = {"integrator.step=1e-5", "loads[0].history.amplitude=3",
                        "coordinates.theta.motion.speed=1"};
  EXPECT_EQ(gmp_scenario_set(h.rt, list, 3), GMP_ERR_ARGUMENT);
  const std::string m = gmp_error_message(h.rt);
  EXPECT_NE(m.find("gmp_scenario_set: coordinates.theta.motion.speed: is not used by kind "
                   "\"harmonic\""),
            std::string::npos)
      << m;
  EXPECT_EQ(gmp_step_size(h.rt), step);
  ASSERT_EQ(gmp_scenario_inputs(h.rt, 0.1, after.data(), after.size()), GMP_OK);
  EXPECT_EQ(after, before);
  // A step that makes more than 1e10 steps of t_end, after a good assignment: nothing is kept.
  const char* bad_step[] = {"loads[0].history.amplitude=3", "integrator.step=1e-300"};
  EXPECT_EQ(gmp_scenario_set(h.rt, bad_step, 2), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(h.rt)).find("more than 1e10 steps"), std::string::npos);
  ASSERT_EQ(gmp_scenario_inputs(h.rt, 0.1, after.data(), after.size()), GMP_OK);
  EXPECT_EQ(after, before);
  // An integrator key sets that value and keeps the other as the runtime has it.
  ASSERT_EQ(gmp_set_integrator(h.rt, 1e-5, 0.7), GMP_OK);
  const char* rho[] = {"integrator.rho_inf=0.5"};
  ASSERT_EQ(gmp_scenario_set(h.rt, rho, 1), GMP_OK) << gmp_error_message(h.rt);
  EXPECT_EQ(gmp_step_size(h.rt), 1e-5);
  EXPECT_EQ(gmp_rho_inf(h.rt), 0.5);
  const char* same_step[] = {"integrator.step=2e-5"};  // the scenario's own value, set anew
  ASSERT_EQ(gmp_scenario_set(h.rt, same_step, 1), GMP_OK) << gmp_error_message(h.rt);
  EXPECT_EQ(gmp_step_size(h.rt), 2e-5);
  EXPECT_EQ(gmp_rho_inf(h.rt), 0.5);
  std::vector<double> few(before.size() - 1);
  EXPECT_EQ(gmp_scenario_inputs(h.rt, 0.1, few.data(), few.size()), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_scenario_inputs(h.rt, NAN, after.data(), after.size()), GMP_ERR_ARGUMENT);
}

TEST(Scenario, ACoordinateOffTheGridIsNamedWithItsGridAndTheTime) {
  // The two-link arm's elbow θ2 on [-0.3, π/2 + 0.3]: at reset and in a step (h = 1e-4 s).
  Handle h(db("arm.h5"));
  ASSERT_NE(h.rt, nullptr);
  std::vector<double> u(gmp_n_inputs(h.rt));
  ASSERT_EQ(gmp_scenario_inputs(h.rt, 0.0, u.data(), u.size()), GMP_OK);
  const int k = gmp_input_index(h.rt, "theta2");
  auto set_all = [&](double theta2) {
    for (size_t j = 0; j < u.size(); ++j)
      gmp_set_input(h.rt, static_cast<int>(j), static_cast<int>(j) == k ? theta2 : u[j]);
  };
  set_all(3.0);
  EXPECT_EQ(gmp_reset_inputs(h.rt, 0.0), GMP_ERR_RANGE);
  EXPECT_STREQ(gmp_error_message(h.rt),
               "gmp_reset_inputs: theta2 = 3 lies outside the database's grid [-0.3, "
               "1.870796327] at t = 0 s");
  set_all(u[k]);
  ASSERT_EQ(gmp_reset_inputs(h.rt, 0.0), GMP_OK) << gmp_error_message(h.rt);
  set_all(-0.5);
  EXPECT_EQ(gmp_step(h.rt), GMP_ERR_RANGE);
  EXPECT_STREQ(gmp_error_message(h.rt),
               "gmp_step: theta2 = -0.5 lies outside the database's grid [-0.3, 1.870796327] at "
               "t = 0.0001 s");
}

TEST(Scenario, ADatabaseBeforeItIsRefusedWithWhatToDo) {
  // 2.6: the fixture's file without /scenario and with version_minor 6.
  const std::string path = ::testing::TempDir() + "/no_scenario.h5";
  {
    std::ifstream in(db("crank_np1.h5"), std::ios::binary);
    std::ofstream(path, std::ios::binary) << in.rdbuf();
  }
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Ldelete(f, db::kGroupScenario, H5P_DEFAULT), 0);
  const hid_t a = H5Aopen(f, db::kAttrVersionMinor, H5P_DEFAULT);
  const int six = 6;
  H5Awrite(a, H5T_NATIVE_INT, &six);
  H5Aclose(a);
  H5Fclose(f);
  Handle h(path);
  ASSERT_NE(h.rt, nullptr) << "the runtime still opens and steps it";
  double t_end = -1;
  EXPECT_EQ(gmp_scenario_end_time(h.rt, &t_end), GMP_ERR_STATE);
  const std::string m = gmp_error_message(h.rt);
  EXPECT_NE(m.find("gmp_scenario_end_time: the database (version 2.6) stores no scenario; "
                   "rebuild it with this gmp-build"),
            std::string::npos)
      << m;
  const std::string cmd = std::string(GMP_BIN_DIR) + "/gmp-sim " + path + " -o " +
                          ::testing::TempDir() + "/no_scenario.csv 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_EQ(WEXITSTATUS(pclose(p)), 2) << out;
  EXPECT_NE(out.find("stores no scenario"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/no_scenario.csv"));
}

}  // namespace
}  // namespace gmp
