// The one core, on its way: the engine of several coordinates (TensorSimulator) steps a database
// of one coordinate, a grid of one axis, and gives what the one-coordinate engine (Simulator)
// gives, on its fixed-size kernels and on its general path. The engines share no code but the
// loader, the interpolation grids' data and the recurrences (AlphaStep), so each checks the
// other's tables, products and back-transformation.
//
// What the engine of several coordinates does not do yet for one coordinate (the drive torque
// and stress stiffening with a free coordinate, the one-coordinate engine's cubic slopes:
// docs/theory.md, "One core") keeps the other databases out of this test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "reference/fom.hpp"
#include "runtime/database.hpp"
#include "runtime/simulator.hpp"
#include "runtime/tensor_simulator.hpp"

namespace {

using gmp::rt::Engine;

/// Every output of `steps` steps of both engines in the scenario the database stores (the
/// coordinate's motion or servo reference, the loads' histories, its start): the largest
/// difference over time relative to the output's largest value (each output's worst; an output
/// one engine has and the other not: ∞).
/// The scenario an engine's database stores: every input at t (set), and the start (start: a
/// free coordinate where the geometry puts it, with its initial rate).
class ScenarioDriver {
 public:
  explicit ScenarioDriver(const gmp::rt::Database& d)
      : scenario_(d.scenario), sources_(gmp::rt::scenario_sources(d)), u_(sources_.size()) {
    EXPECT_TRUE(d.has_scenario) << d.path;
  }
  bool set(Engine& e, double t) {
    scenario_.inputs(t, sources_, u_.data());
    bool ok = true;
    for (size_t k = 0; k < u_.size(); ++k)
      ok = e.set_input(static_cast<int>(k), u_[k]) == GMP_OK && ok;
    return ok;
  }
  bool start(Engine& e) {
    std::vector<double> theta0, rate0;
    for (const auto& c : scenario_.coordinates)
      theta0.push_back(c.start), rate0.push_back(c.start_rate);
    return set(e, 0.0) && e.reset_coordinates(0.0, theta0.data(), rate0.data()) == GMP_OK;
  }

 private:
  const gmp::Scenario& scenario_;
  std::vector<gmp::Scenario::Source> sources_;
  std::vector<double> u_;
};

double largest_difference(Engine& a, Engine& b, int steps, std::string* which) {
  ScenarioDriver drive(a.database());
  const int no = a.database().n_out;
  EXPECT_EQ(a.input_names(), b.input_names());
  EXPECT_TRUE(drive.start(a)) << a.message();
  EXPECT_TRUE(drive.start(b)) << b.message();
  std::vector<double> ya(no), yb(no), diff(no, 0.0), peak(no, 0.0);
  for (int n = 1; n <= steps; ++n) {
    const double t = n * a.step_size();
    EXPECT_TRUE(drive.set(a, t) && drive.set(b, t));
    EXPECT_EQ(a.step(), GMP_OK) << a.message();
    EXPECT_EQ(b.step(), GMP_OK) << b.message();
    a.outputs(ya.data()), b.outputs(yb.data());
    for (int k = 0; k < no; ++k) {
      if (a.database().output_names[k] == "torque") continue;          // see the test below
      if (std::isnan(ya[k]) != std::isnan(yb[k])) diff[k] = INFINITY;  // one engine has no value
      if (std::isnan(ya[k]) || std::isnan(yb[k])) continue;
      diff[k] = std::max(diff[k], std::abs(ya[k] - yb[k]));
      peak[k] = std::max(peak[k], std::abs(ya[k]));
    }
  }
  double worst = 0;
  for (int k = 0; k < no; ++k) {
    const double e = peak[k] > 0 ? diff[k] / peak[k] : diff[k];
    if (e >= worst) worst = e, *which = a.database().output_names[k];
  }
  return worst;
}

/// Whether `e` steps `steps` steps of its database's scenario with every output finite.
bool steps_its_scenario(Engine& e, int steps) {
  ScenarioDriver drive(e.database());
  std::vector<double> y(e.database().n_out);
  if (!drive.start(e)) return false;
  for (int n = 1; n <= steps; ++n) {
    if (!drive.set(e, n * e.step_size()) || e.step() != GMP_OK) return false;
    e.outputs(y.data());
    for (int k = 0; k < e.database().n_out; ++k)
      if (e.database().output_names[k] != "energy" && !std::isfinite(y[k])) return false;
  }
  return true;
}

/// Why the engine of several coordinates refuses a database of one, by the rule it states at
/// open: "" if it should step it.
std::string expected_refusal(const gmp::rt::Database& d) {
  bool stiff = false;
  for (const std::vector<double>* v : {&d.prestress_force, &d.Kg1, &d.Kg2})
    for (double x : *v) stiff = stiff || x != 0.0;
  if (stiff && !d.imposed) return "stress stiffening with a free coordinate";
  return "";
}

/// Why the one-coordinate engine refuses one that the engine of several steps: "" if it steps it.
std::string refused_by_the_one_coordinate_engine(const gmp::rt::Database& d) {
  return !d.load_K.empty() && !d.imposed ? "load stiffening (/loads/K) with a free coordinate" : "";
}

TEST(OneCore, TheEngineOfSeveralCoordinatesStepsOneAsTheOneCoordinateEngineDoes) {
  // Every database of one coordinate the fixture builds: the slider beam's (1 to 16 modes;
  // uniform, split, plain, adaptive and fine grids; its tip load), the spin-up's (stress
  // stiffening's stiffness and prestress force, a fixed basis, inertial static modes) and the
  // slider-crank's (imposed: the tangent and the stress prestress, second-order outputs, loads,
  // fixed and frozen bases; its rigid output x_B Hermite with its slopes; free under its motor
  // and on a spring, without stress stiffening), on the one-coordinate
  // engine's fixed-size kernels and on its general path. The drive torque is left out: the
  // engines' θ equations differ in the stress stiffening's share (measured 2.7e-3 of the peak
  // with the tangent prestress, 4e-4 with the stress part). What the engine refuses must be what
  // its rules say (stress stiffening with a free coordinate: docs/theory.md). With the modal
  // prestress both iterate Newton on the elastic force, to the δ tolerance.
  int compared = 0, refused = 0, only_several = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GMP_DB_DIR)) {
    const std::string path = entry.path().string(), name = entry.path().filename().string();
    if (entry.path().extension() != ".h5") continue;
    const gmp::rt::Database d = gmp::rt::load_database(path);
    if (d.n_coordinates != 1) continue;
    const std::string why = expected_refusal(d);
    if (!why.empty()) {
      try {
        gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
        ADD_FAILURE() << name << ": opened, though " << why << " should be refused";
      } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << name << ": " << e.what();
        std::printf("  %-28s refused: %s\n", name.c_str(), why.c_str());
      }
      ++refused;
      continue;
    }
    if (const std::string one = refused_by_the_one_coordinate_engine(d); !one.empty()) {
      try {
        gmp::rt::Simulator refusing(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
        ADD_FAILURE() << name << ": the one-coordinate engine opened it, though " << one;
      } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find(one), std::string::npos) << name << ": " << e.what();
      }
      gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
      EXPECT_TRUE(steps_its_scenario(several, 2000)) << name;
      std::printf("  %-28s only the engine of several steps it (%s)\n", name.c_str(), one.c_str());
      ++only_several;
      continue;
    }
    for (bool fixed : {true, false}) {
      gmp::rt::Simulator one(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
      one.set_fixed_size(fixed);
      gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
      std::string which;
      const double diff = largest_difference(one, several, 2000, &which);
      std::printf("  %-28s %-10s %2d modes: largest difference %.2e of the peak (%s)\n",
                  name.c_str(), fixed ? "fixed-size" : "general", one.n_modes(), diff,
                  which.c_str());
      // Imposed: one linear solve a step, measured within 2.1e-15 of each output's peak
      // (crank_second_order's w_mid). Free: Newton to the θ equation's tolerance (1e-10 of its
      // terms), each engine in its own order, measured 4.3e-13 (motor) and 4.2e-12 (spring).
      const double tol = one.imposed() ? 1e-12 : 1e-10;
      EXPECT_LT(diff, tol) << name << (fixed ? " (fixed-size kernels)" : " (general path)");
    }
    ++compared;
  }
  std::printf("  %d databases compared, %d refused, %d stepped by the engine of several alone\n",
              compared, refused, only_several);
  EXPECT_GE(compared, 40);
}

TEST(OneCore, ItsFixedSizeKernelsStepAsItsGeneralKernel) {
  // Every database the fixture builds that the one core opens, of one coordinate or several (the
  // two-link arm's cases P and S and their mix), imposed or free, 1 to 16 modes, with loads, their
  // stiffness, stress stiffening, the prestress force and the modal prestress: the one core on the
  // kernels chosen at open (fixed-size for nδ ≤ 8: runtime/kernels/) against its general kernels,
  // every output over the stored scenario. Both sum the same terms in the same order, so they
  // differ by the round-off of fixed-size against dynamic-size products. With a free coordinate
  // both take the same 4 corrections a step (a stopping test could tip one way in one kernel and
  // the other in the other), and the mechanism's dynamics carry the round-off on: measured up to
  // 7.2e-12 of the peak (arm_servo_host), 1e-10 allowed.
  int fixed_size = 0, general = 0, free = 0;
  for (const auto& entry : std::filesystem::directory_iterator(GMP_DB_DIR)) {
    const std::string path = entry.path().string(), name = entry.path().filename().string();
    if (entry.path().extension() != ".h5") continue;
    const gmp::rt::Database d = gmp::rt::load_database(path);
    if (d.n_coordinates == 1 && !expected_refusal(d).empty()) continue;
    gmp::rt::TensorSimulator chosen(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
    gmp::rt::TensorSimulator reference(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
    reference.set_fixed_size(false);
    if (!chosen.imposed()) {  // the same corrections in both: no stopping test to tip either way
      EXPECT_EQ(chosen.set_fixed_iterations(4), GMP_OK);
      EXPECT_EQ(reference.set_fixed_iterations(4), GMP_OK);
    }
    EXPECT_STREQ(reference.kernel_name(), "general");
    const bool fixed = gmp::rt::has_fixed_size_kernel(d.n_modes, d.n_coordinates);
    EXPECT_STREQ(chosen.kernel_name(), fixed ? "fixed-size" : "general") << name;
    if (!fixed) {
      ++general;
      continue;
    }
    std::string which;
    const double diff = largest_difference(reference, chosen, 1500, &which);
    std::printf(
        "  %-24s %d coordinate(s), %s, %2d modes: largest difference %.2e of the peak (%s)\n",
        name.c_str(), d.n_coordinates, chosen.imposed() ? "imposed" : "free", d.n_modes, diff,
        which.c_str());
    EXPECT_LT(diff, chosen.imposed() ? 1e-12 : 1e-10) << name;
    ++fixed_size;
    free += chosen.imposed() ? 0 : 1;
  }
  std::printf(
      "  %d databases on fixed-size kernels compared (%d with a free coordinate), %d on the "
      "general one alone\n",
      fixed_size, free, general);
  // The sanitizer and fuzzing builds compile the fixed-size kernels of 1 and 2 modes only
  // (GMP_FIXED_KERNEL_MAX), and no free test database has so few modes.
  if (gmp::rt::kLargestFixedKernel >= 8) {
    EXPECT_GE(fixed_size, 60);
    EXPECT_GE(free, 10);
  } else {
    EXPECT_GE(fixed_size, 20);
  }
}

}  // namespace

namespace {

/// The drive torque of an imposed coordinate over the database's scenario: through `e`, or
/// (e == nullptr) from the full model of its input.
std::vector<double> torque_series(const std::string& path, Engine* e, int steps) {
  const gmp::MechanismSpec spec =
      gmp::parse_mechanism(gmp::rt::load_database(path).input_text, path);
  const gmp::Mechanism model(spec);
  const std::vector<std::string> names = model.output_names();
  const int k = static_cast<int>(std::find(names.begin(), names.end(), "torque") - names.begin());
  std::vector<double> out;
  if (!e) {
    std::vector<double> y(names.size());
    gmp::simulate_model(model, spec.integrator.rho_inf, spec.integrator.step,
                        steps * spec.integrator.step, [&](const gmp::DaeState& s) {
                          model.outputs(s.t, s.q, s.v, s.lambda, y.data());
                          out.push_back(y[k]);
                        });
    return out;
  }
  const gmp::TimeFunction& motion = spec.coordinates.at(0).motion;
  std::vector<double> y(e->database().n_out);
  double in[3];
  for (int n = 0; n <= steps; ++n) {
    motion.evaluate(n * e->step_size(), in);
    for (int j = 0; j < 3; ++j) e->set_input(j, in[j]);
    if (n == 0)
      EXPECT_EQ(e->reset_from_inputs(0.0), GMP_OK) << e->message();
    else
      EXPECT_EQ(e->step(), GMP_OK) << e->message();
    e->outputs(y.data());
    out.push_back(y[k]);
  }
  return out;
}

double relative_rms(const std::vector<double>& a, const std::vector<double>& ref) {
  double e = 0, r = 0;
  for (size_t i = 0; i < ref.size(); ++i)
    e += (a[i] - ref[i]) * (a[i] - ref[i]), r += ref[i] * ref[i];
  return std::sqrt(e / r);
}

TEST(OneCore, TheTwoEnginesDriveTorquesAgainstTheFullModel) {
  // Case C's drive torque through each engine's θ equation, against gmp-fom's over its 0.15 s:
  // the one-coordinate engine's keeps the stress stiffening's share (second order in δ), the
  // other's leaves it out. Measured: 1.24 % against 0.90 % (tangent prestress), 1.09 % against
  // 1.07 % (its stress part): the share does not bring the torque closer, and the one core can
  // leave it out for every coordinate count.
  for (const char* name : {"crank_np1.h5", "crank_stress.h5"}) {
    const std::string path = std::string(GMP_DB_DIR) + "/" + name;
    const int steps = 7500;
    const std::vector<double> fom = torque_series(path, nullptr, steps);
    gmp::rt::Simulator one(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
    gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_LINEAR);
    const std::vector<double> a = torque_series(path, &one, steps),
                              b = torque_series(path, &several, steps);
    ASSERT_EQ(a.size(), fom.size());
    ASSERT_EQ(b.size(), fom.size());
    const double ea = relative_rms(a, fom), eb = relative_rms(b, fom);
    std::printf(
        "  %s: torque RMS error against gmp-fom: one-coordinate engine %.4f %%, the other %.4f "
        "%%\n",
        name, 100 * ea, 100 * eb);
    EXPECT_LT(ea, 0.015);
    EXPECT_LE(eb, ea) << name;
  }
}

}  // namespace

namespace {

/// Every output at t = 0, h, ... of `steps` steps of `e` in the scenario its database stores.
std::vector<std::vector<double>> output_series(Engine& e, int steps) {
  ScenarioDriver drive(e.database());
  std::vector<double> y(e.database().n_out);
  std::vector<std::vector<double>> out;
  EXPECT_TRUE(drive.start(e)) << e.message();
  e.outputs(y.data());
  out.push_back(y);
  for (int n = 1; n <= steps; ++n) {
    EXPECT_TRUE(drive.set(e, n * e.step_size()));
    EXPECT_EQ(e.step(), GMP_OK) << e.message();
    e.outputs(y.data());
    out.push_back(y);
  }
  return out;
}

TEST(OneCore, ItsCubicRuleIsAsAccurateAsTheOneCoordinateEnginesAgainstTheFullModel) {
  // The engines interpolate cubic differently (docs/theory.md, "One core"): the one core takes
  // every table of the step cubic, the one-coordinate engine keeps G1, H and the tolerance linear.
  // Against gmp-fom over each input's scenario (RMS error of the flexible output, relative to its
  // RMS), measured one-coordinate engine / one core: the slider beam 1eig_1static 1.769e-3 /
  // 1.767e-3, at 51 split points 1.779e-3 / 1.863e-3; case C 6.28e-4 / 6.25e-4, case M 1.907e-3 /
  // 1.910e-3, C with the modal prestress 3.06e-4 / 3.02e-4. Neither rule is the more accurate, so
  // the one core keeps its own, the one rule for every table.
  const std::pair<const char*, const char*> cases[] = {{"1eig_1static.h5", "tip_w"},
                                                       {"refine_51.h5", "tip_w"},
                                                       {"crank_np1.h5", "w_mid"},
                                                       {"crank_motor.h5", "w_mid"},
                                                       {"crank_modal.h5", "w_mid"}};
  for (const auto& [name, output] : cases) {
    const std::string path = std::string(GMP_DB_DIR) + "/" + name;
    const gmp::rt::Database d = gmp::rt::load_database(path);
    const int o = static_cast<int>(std::find(d.output_names.begin(), d.output_names.end(), output) -
                                   d.output_names.begin());
    ASSERT_LT(o, d.n_out) << name;
    const gmp::MechanismSpec spec = gmp::parse_mechanism(d.input_text, path);
    const gmp::Mechanism model(spec);
    std::vector<double> full, y(model.output_names().size());
    gmp::simulate_model(model, spec.integrator.rho_inf, spec.integrator.step, spec.integrator.t_end,
                        [&](const gmp::DaeState& s) {
                          model.outputs(s.t, s.q, s.v, s.lambda, y.data());
                          full.push_back(y[o]);
                        });
    const int steps = static_cast<int>(full.size()) - 1;
    gmp::rt::Simulator one(gmp::rt::load_database(path), GMP_INTERP_CUBIC);
    gmp::rt::TensorSimulator several(gmp::rt::load_database(path), GMP_INTERP_CUBIC);
    std::vector<double> a, b;
    for (const std::vector<double>& row : output_series(one, steps)) a.push_back(row[o]);
    for (const std::vector<double>& row : output_series(several, steps)) b.push_back(row[o]);
    const double ea = relative_rms(a, full), eb = relative_rms(b, full);
    std::printf("  %-16s %-6s cubic against gmp-fom: one-coordinate engine %.4e, one core %.4e\n",
                name, output, ea, eb);
    EXPECT_LT(eb, 1.1 * ea) << name;
    EXPECT_LT(ea, 1.1 * eb) << name;
  }
}

}  // namespace
