// gmp-fom on the default case: the constraints hold at every step, the steady response follows
// the quasi-static closed form F (L − θ)³ / (3 EI); and the executable's contract on bad input
// (exit code 2, a message naming the key, no output file).
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/mechanism/mechanism_input.hpp"
#include "reference/fom.hpp"
#include "tests/support/bad_inputs.hpp"
#include "tests/support/exec.hpp"
#include "tests/support/slider_beam_dae.hpp"

namespace gmp {
namespace {

const std::string kInput = std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_1eig_1static.toml";
const std::string kFom = std::string(GMP_BIN_DIR) + "/gmp-fom";

/// The slider beam's tip_w (its first output) at t = 0, h, 2h, ... of the input with `sets`.
std::vector<double> tip_w(const std::vector<std::string>& sets, double t_end, FomSummary* sum) {
  const MechanismSpec spec = read_mechanism(kInput, sets);
  const Mechanism model(spec);
  std::vector<double> w;
  double y[1];
  *sum = simulate_model(model, spec.integrator.rho_inf, spec.integrator.step, t_end,
                        [&](const DaeState& s) {
                          model.outputs(s.t, s.q, s.v, s.lambda, y);
                          w.push_back(y[0]);
                        });
  return w;
}

TEST(Fom, DefaultCaseKeepsConstraintsAndFollowsTheQuasiStaticDeflection) {
  const MechanismSpec spec = read_mechanism(kInput);
  const BeamProperties& beam = spec.bodies.at(0).material;
  const TimeFunction& motion = spec.coordinates.at(0).motion;
  const double EI = beam.youngs_modulus * beam.inertia, F0 = spec.loads.at(0).history.amplitude;
  FomSummary sum;
  const std::vector<double> w = tip_w({}, spec.integrator.t_end, &sum);
  double worst_rel = 0.0;
  for (size_t k = 0; k < w.size(); ++k) {
    const double t = k * spec.integrator.step;
    if (t < 0.2) continue;
    const double ell = beam.length - motion.value(t);
    const double quasi_static = F0 * ell * ell * ell / (3 * EI);
    worst_rel = std::max(worst_rel, std::abs(w[k] - quasi_static) / quasi_static);
  }
  EXPECT_EQ(sum.steps, 15000);
  EXPECT_EQ(w.size(), 15001u);
  EXPECT_LT(sum.max_phi, 1e-10);
  EXPECT_LT(worst_rel, 0.06);
  EXPECT_GE(sum.newton, sum.steps);
}

TEST(Fom, TheSliderBeamAsAMechanismGivesTheDirectModelsResponse) {
  // gmp-fom solves the slider beam as a mechanism (a linear beam pushed through a guide by an
  // imposed slide); the direct DAE B(θ(t)) q = 0 on HermiteBeam's DOFs is the independent
  // reference. The mechanism's slider constraint is nonlinear in the slide θ (w(θ), θ a DOF);
  // Newton starts from the imposed θ (dae_solver.cpp), so it converges in one solve as the direct
  // linear model does, to |Φ| ~ 1e-22. (Starting from the plain predictor it stopped at
  // |Φ| = 1.4e-13 m, inside the paper's 1e-10, which moved tip_w by 2.4e-9 of its peak.)
  const MechanismSpec spec = read_mechanism(kInput);
  const HermiteBeam beam(spec.bodies.at(0).material);
  const TimeFunction& m = spec.coordinates.at(0).motion;
  const TimeFunction& f = spec.loads.at(0).history;
  ASSERT_EQ(m.kind, TimeFunction::Kind::harmonic);
  ASSERT_EQ(f.kind, TimeFunction::Kind::smoothed_step);
  const SliderBeamDae direct(beam, HarmonicMotion{m.initial, m.amplitude, m.frequency},
                             SmoothedStepLoad{f.amplitude, f.duration});
  std::vector<double> w_direct;
  simulate_model(direct, spec.integrator.rho_inf, spec.integrator.step, spec.integrator.t_end,
                 [&](const DaeState& s) { w_direct.push_back(s.q(beam.tip_w_dof())); });
  FomSummary sum;
  const std::vector<double> w_mech = tip_w({}, spec.integrator.t_end, &sum);
  EXPECT_LT(sum.max_phi, 1e-18);
  EXPECT_LT(sum.newton, 1.05 * sum.steps);
  ASSERT_EQ(w_direct.size(), w_mech.size());
  double peak = 0.0, diff = 0.0;
  for (size_t k = 0; k < w_direct.size(); ++k) {
    peak = std::max(peak, std::abs(w_direct[k]));
    diff = std::max(diff, std::abs(w_mech[k] - w_direct[k]));
  }
  std::printf(
      "  max |tip_w| %.6e m; mechanism vs direct: max |diff| %.3e m (%.2e relative); %.3f Newton "
      "iterations per step, max |Phi| %.1e\n",
      peak, diff, diff / peak, double(sum.newton) / sum.steps, sum.max_phi);
  EXPECT_LT(diff, 1e-9 * peak);
}

TEST(Fom, ThirtyThousandElementsConvergeAndTheResponseConvergesUnderRefinement) {
  // 60 002 DOFs: the residual's round-off floor (1.4e-8 N) lies above the absolute tolerance of
  // 1e-8 N, which once stopped the run at t = 0.54 ms. The tolerance now scales with the force
  // terms: the linear model takes one solve per step at every mesh, and the tip response to 1 ms
  // of the 30 000-element model stays with the 3000-element one (the transient's high-frequency
  // content differs between meshes at the level of 3e-3 of its maximum).
  const double t_end = 1e-3;
  std::vector<std::vector<double>> w;
  for (int elements : {300, 3000, 30000}) {
    FomSummary sum;
    ASSERT_NO_THROW(
        w.push_back(tip_w({"bodies.beam.elements=" + std::to_string(elements)}, t_end, &sum)))
        << elements << " elements";
    EXPECT_EQ(sum.steps, 50);
    EXPECT_LT(sum.max_phi, 1e-10);
    EXPECT_LE(sum.newton, sum.steps) << "a linear model needs one solve per step";
    std::printf("  %d elements: %ld Newton iterations, %ld steps stopped at round-off\n", elements,
                sum.newton, sum.stagnated);
  }
  auto difference = [&](int a, int b) {
    double d = 0, size = 0;
    for (size_t k = 0; k < w[a].size(); ++k) {
      d = std::max(d, std::abs(w[a][k] - w[b][k]));
      size = std::max(size, std::abs(w[b][k]));
    }
    return d / size;
  };
  const double coarse = difference(0, 2), middle = difference(1, 2);
  std::printf("  max tip difference to 30000 elements: 300 %.3e, 3000 %.3e\n", coarse, middle);
  EXPECT_LT(middle, 1e-2);
}

using test::exists;
test::Exec run(const std::string& args) { return test::run_command(kFom + " " + args); }

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(FomExecutable, WritesTheCsvOfAShortRun) {
  const std::string out = ::testing::TempDir() + "/fom_short.csv";
  std::remove(out.c_str());
  const test::Exec r = run(kInput + " -o " + out + " --t-end 0.001");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("steps 50"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max |Phi|"), std::string::npos) << r.output;
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "t,tip_w");
  long rows = 0;
  double t = 0, w = 0;
  while (std::getline(f, line)) {
    ++rows;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &t, &w), 2) << line;
  }
  EXPECT_EQ(rows, 51);
  EXPECT_NEAR(t, 0.001, 1e-15);
}

TEST(FomExecutable, EachMechanismCaseWritesTheColumnsOfItsCaseFile) {
  // The headers of docs/cases.md, in their order.
  const std::pair<const char*, const char*> cases[] = {
      {"slider_crank", "t,phi1,w_mid,x_B,torque"},
      {"slider_crank_motor", "t,phi1,phi1_dot,w_mid,x_B"},
      {"spin_up", "t,theta,tip_w,tip_u"},
      {"two_link_arm", "t,theta1,theta2,tip_x,tip_y,tip_dx,tip_dy,torque1,torque2"},
      {"two_link_arm_servo", "t,theta1,theta2,tip_x,tip_y,tip_dx,tip_dy"}};
  for (const auto& [name, header] : cases) {
    const std::string out = ::testing::TempDir() + "/" + name + ".csv";
    std::remove(out.c_str());
    const test::Exec r =
        run(std::string(GMP_SOURCE_DIR) + "/inputs/" + name + ".toml -o " + out + " --t-end 0.002");
    ASSERT_EQ(r.code, 0) << name << ": " << r.output;
    EXPECT_NE(r.output.find("Newton iterations"), std::string::npos) << r.output;
    std::ifstream f(out);
    std::string line;
    std::getline(f, line);
    EXPECT_EQ(line, header) << name;
    // One value per column.
    std::getline(f, line);
    const std::string h(header);
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), std::count(h.begin(), h.end(), ','));
  }
  // A mechanism input with a bad value: exit code 2, the key named, nothing written; a bad --set too.
  const std::string out = ::testing::TempDir() + "/bad_mechanism.csv";
  std::remove(out.c_str());
  const std::string crank = std::string(GMP_SOURCE_DIR) + "/inputs/slider_crank.toml";
  const test::Exec bad = run(crank + " -o " + out + " --set bodies.rod.density=-1");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bodies.rod.density: must be > 0 kg/m^3, got -1"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(exists(out));
  const test::Exec typo = run(crank + " -o " + out + " --set bodies.rod.elemnts=4");
  EXPECT_EQ(typo.code, 2) << typo.output;
  EXPECT_NE(typo.output.find("has no key bodies.rod.elemnts"), std::string::npos) << typo.output;
  EXPECT_FALSE(exists(out));
}

TEST(FomExecutable, BadInputExitsWithTwoNamesTheKeyAndWritesNothing) {
  std::ifstream f(kInput);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string bad = ss.str();
  bad.replace(bad.find("rho_inf = 0.95"), 14, "rho_inf = 1.5");
  const std::string bad_path = temp_file("bad_rho.toml", bad);
  const std::string empty_path = temp_file("empty.toml", "");
  const std::string syntax_path = temp_file("syntax.toml", "[bodies.beam\nlength = 0.53\n");
  const std::string out = ::testing::TempDir() + "/fom_bad.csv";
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {bad_path + " -o " + out, "integrator.rho_inf"},
      {empty_path + " -o " + out, "empty"},
      {syntax_path + " -o " + out, "syntax"},
      {"/nonexistent/input.toml -o " + out, "does not exist"},
      {std::string(GMP_SOURCE_DIR) + " -o " + out, "directory"},
      {kInput + " -o /nonexistent/folder/out.csv", "/nonexistent/folder/out.csv"},
      {kInput + " -o " + out + " --t-end -1", "--t-end"},
      {kInput, "--output"},
  };
  for (const Case& c : cases) {
    std::remove(out.c_str());
    const test::Exec r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(exists(out)) << c.args;
  }
}

TEST(FomExecutable, EveryRowOfTheBadInputTableExitsWithTwoAndWritesNothing) {
  std::ifstream f(kInput);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string out = ::testing::TempDir() + "/fom_table.csv";
  int rows = 0;
  for (const test::BadCase& c : test::kBad) {
    std::string text = ss.str();
    const size_t at = text.find(c.find);
    ASSERT_NE(at, std::string::npos) << c.name;
    text.replace(at, std::string(c.find).size(), c.replace);
    const std::string path = ::testing::TempDir() + "/bad_" + c.name + ".toml";
    std::ofstream(path) << text;
    std::remove(out.c_str());
    const test::Exec r = run(path + " -o " + out);
    EXPECT_EQ(r.code, 2) << c.name << "\n" << r.output;
    EXPECT_NE(r.output.find(c.key), std::string::npos) << c.name << "\n" << r.output;
    EXPECT_NE(r.output.find(path), std::string::npos) << c.name << "\n" << r.output;
    EXPECT_FALSE(exists(out)) << c.name;
    ++rows;
  }
  EXPECT_GE(rows, 40);
}

}  // namespace
}  // namespace gmp
