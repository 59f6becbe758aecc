// The runtime against the full model and independent computations: the paper's three mode sets,
// convergence under grid refinement, the fixed slider as a classic modal superposition, the
// interpolation's exactness, and the error statuses of damaged databases and bad inputs.
#include <hdf5.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "common/database_schema.hpp"
#include "common/interpolation.hpp"
#include "common/mechanism/mechanism_input.hpp"
#include "tests/support/dense_beam.hpp"
#include "tests/support/exec.hpp"
#include "tests/support/h5_reader.hpp"
#include "tests/support/rom_support.hpp"

namespace gmp {
namespace {

const std::string kDb = GMP_DB_DIR;
std::string db(const std::string& name) { return kDb + "/" + name; }
constexpr double kH = 2e-5;

TEST(Runtime, ThePapersThreeModeSetsAgainstTheFullModel) {
  const std::vector<double> fom = test::run_fom(db("1eig.h5"));
  test::ErrorMeasures e[3];
  const char* names[3] = {"1eig.h5", "1eig_1static.h5", "2eig.h5"};
  for (int i = 0; i < 3; ++i) {
    e[i] = test::error_measures(test::run_rom(db(names[i]), GMP_INTERP_LINEAR), fom, kH);
    std::printf("  %-16s RMS %.3f %%  max %.3f %%  below 100 Hz %.3f %%  above %.3f %%\n", names[i],
                100 * e[i].rms, 100 * e[i].max, 100 * e[i].low, 100 * e[i].high);
  }
  // 1eig: a clear low-frequency error (the static stiffness is overestimated).
  EXPECT_GT(e[0].low, 0.01);
  EXPECT_GT(e[0].low, 3 * e[0].high);
  // 1eig_1static: the static mode removes most of it.
  EXPECT_LT(e[1].rms, 0.005);
  EXPECT_LT(e[1].low, 0.1 * e[0].low);
  // 2eig: lowers both parts relative to 1eig.
  EXPECT_LT(e[2].rms, 0.01);
  EXPECT_LT(e[2].low, e[0].low);
  EXPECT_LT(e[2].high, e[0].high);
}

TEST(Runtime, RefiningTheGridConverges) {
  // Uniform grids of 11, 51 and 201 points, split at the element nodes as gmp-build does by
  // default: their interpolation error (against the same model on 2561 points) falls with every
  // refinement, and so does their error against the full model, towards the mode set's own (that
  // of the 2561-point grid). Refinement must not make the reduced model worse: on plain grids,
  // whose intervals smear the jumps of G1 and H at the nodes, it did (linear: 1.05 %, 0.184 %,
  // 0.213 %; split: 1.83 %, 0.240 %, 0.181 %, measured).
  const std::vector<double> fom = test::run_fom(db("refine_11.h5"));
  for (gmp_interpolation interp : {GMP_INTERP_LINEAR, GMP_INTERP_CUBIC}) {
    const std::vector<double> fine = test::run_rom(db("split_2561.h5"), interp);
    const double floor = test::error_measures(fine, fom, kH).rms;
    double interpolation[3], full[3];
    const int points[3] = {11, 51, 201};
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> rom =
          test::run_rom(db("refine_" + std::to_string(points[i]) + ".h5"), interp);
      interpolation[i] = test::error_measures(rom, fine, kH).rms;
      full[i] = test::error_measures(rom, fom, kH).rms;
      std::printf(
          "  %s, %3d points: interpolation error %.4f %%, error against gmp-fom %.4f %% (mode "
          "set's %.4f %%)\n",
          interp == GMP_INTERP_CUBIC ? "cubic " : "linear", points[i], 100 * interpolation[i],
          100 * full[i], 100 * floor);
    }
    EXPECT_LT(interpolation[1], 0.5 * interpolation[0]);
    EXPECT_LT(interpolation[2], 0.5 * interpolation[1]);
    EXPECT_LT(full[1], full[0]);
    EXPECT_LT(full[2], full[1]);
    EXPECT_LT(full[2], 1.1 * floor) << "201 points reach the mode set's own error";
  }
}

TEST(Runtime, GridsSplitAtTheNodesConvergeAtSecondOrder) {
  // The interpolation error alone: against the same model on a fine split grid (2561 points).
  // G1 and H jump at the element nodes; on a plain grid the interval holding a node smears its
  // jump, so the error falls irregularly and at first order at best. With every node split the
  // data are smooth between the breaks and the error falls as h² (G1 and H are linear with
  // either interpolation, so cubic is second order too) once the grid resolves the fastest turns
  // of the mode set: the veering pair's blend near θ = 0.152 and the static mode, M-orthogonalized
  // against the eigenmode, near 0.25 (MAC 0.887 over 1 mm). Measured ratios per halving, from 81
  // points: linear 2.97, 3.92, 3.95, 4.84; cubic 3.08, 2.41, 3.69, 4.83 (the last against 1281).
  for (gmp_interpolation interp : {GMP_INTERP_LINEAR, GMP_INTERP_CUBIC}) {
    const std::vector<double> ref = test::run_rom(db("split_2561.h5"), interp);
    double e[3];
    const int points[3] = {161, 321, 641};
    for (int i = 0; i < 3; ++i) {
      e[i] = test::error_measures(
                 test::run_rom(db("split_" + std::to_string(points[i]) + ".h5"), interp), ref, kH)
                 .rms;
      std::printf("  %s, %3d points split at the nodes: interpolation error %.5f %%\n",
                  interp == GMP_INTERP_CUBIC ? "cubic " : "linear", points[i], 100 * e[i]);
    }
    EXPECT_GT(e[1] / e[2], 3.0);  // 4 for second order
    if (interp == GMP_INTERP_LINEAR) {
      EXPECT_GT(e[0] / e[1], 3.0);
    }
    const double plain =
        test::error_measures(test::run_rom(db("plain_201.h5"), interp), ref, kH).rms;
    std::printf("  %s, 201 points, plain grid: interpolation error %.5f %%\n",
                interp == GMP_INTERP_CUBIC ? "cubic " : "linear", 100 * plain);
    EXPECT_LT(e[0], 0.5 * plain);  // 161 uniform points (+ 12 at the nodes) beat 201 plain ones
  }
}

TEST(Runtime, NonUniformAdaptiveGridRunsAsWellAsTheUniformOne) {
  const std::vector<double> fom = test::run_fom(db("adaptive.h5"));
  const test::ErrorMeasures a =
      test::error_measures(test::run_rom(db("adaptive.h5"), GMP_INTERP_LINEAR), fom, kH);
  const test::ErrorMeasures u =
      test::error_measures(test::run_rom(db("repro_np1.h5"), GMP_INTERP_LINEAR), fom, kH);
  std::printf("  2eig + tip: RMS error %.4f %% adaptive, %.4f %% on 41 uniform points\n",
              100 * a.rms, 100 * u.rms);
  // The adaptive grid (--refine-tol 1e-4, nodes split: about 300 points) is bisected from 11 points
  // and located by bisection in the runtime; measured 0.05 % against 0.36 %.
  EXPECT_LT(a.rms, 0.25 * u.rms);
  EXPECT_LT(a.rms, 0.001);
}

/// The reduced model with θ fixed, from the database's modes at θ (their lateral rows: the beam's
/// DOFs come first, its axial translation last) but the full FE matrices, by an independent
/// generalized-α loop: Mr δ̈ + Kr δ = F(t) Ψᵀ f, w = Ψ(tip, :) δ.
std::vector<double> modal_superposition(const Eigen::MatrixXd& psi_all, const HermiteBeam& beam,
                                        const MechanismSpec& in) {
  const Eigen::MatrixXd psi = psi_all.topRows(beam.n_dof());
  const TimeFunction& load = in.loads.at(0).history;
  const Eigen::MatrixXd Mr = psi.transpose() * (beam.mass() * psi);
  const Eigen::MatrixXd Kr = psi.transpose() * (beam.stiffness() * psi);
  const Eigen::VectorXd p = psi.transpose() * beam.tip_load();
  const Eigen::RowVectorXd out = psi.row(beam.tip_w_dof());
  const double rho = in.integrator.rho_inf, h = in.integrator.step;
  const double am = (2 * rho - 1) / (rho + 1), af = rho / (rho + 1), g = 0.5 + af - am,
               b = 0.25 * (g + 0.5) * (g + 0.5);
  const int nd = psi.cols();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(nd), v = d, acc = Mr.ldlt().solve(p * load.value(0.0)),
                  a = acc;
  // d_{n+1} = d̂ + h² β (1 − αf)/(1 − αm) q̈_{n+1}, with d̂ from the known part of the step.
  const double c = h * h * b * (1 - af) / (1 - am), cv = h * g * (1 - af) / (1 - am);
  const Eigen::MatrixXd S = Mr + c * Kr;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(S);
  const long steps = step_count(in.integrator.t_end, h);
  std::vector<double> w(steps + 1);
  w[0] = out.dot(d);
  for (long k = 1; k <= steps; ++k) {
    const Eigen::VectorXd a_known = (af * acc - am * a) / (1 - am);
    const Eigen::VectorXd d_hat = d + h * v + h * h * (0.5 - b) * a + h * h * b * a_known;
    const Eigen::VectorXd v_hat = v + h * (1 - g) * a + h * g * a_known;
    const Eigen::VectorXd acc1 = lu.solve(p * load.value(k * h) - Kr * d_hat);
    d = d_hat + c * acc1;
    v = v_hat + cv * acc1;
    a = a_known + (1 - af) / (1 - am) * acc1;
    acc = acc1;
    w[k] = out.dot(d);
  }
  return w;
}

TEST(Runtime, FixedSliderIsAClassicModalSuperpositionThatConvergesWithMoreModes) {
  const HermiteBeam beam(test::case_beam());
  double previous = 1e300;
  for (int k : {1, 2, 4, 8}) {
    const std::string name = db("fixed_" + std::to_string(k) + ".h5");
    const test::H5Reader r(name);
    const test::Array theta = r.read(db::kTheta), psi = r.read(db::kPsi);
    ASSERT_NEAR(theta.data[5], 0.20, 1e-15);
    char err[256];
    gmp_runtime* rt = nullptr;
    ASSERT_EQ(gmp_open(name.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
    const MechanismSpec in = parse_mechanism(gmp_input_text(rt), name);
    gmp_close(&rt);
    ASSERT_EQ(in.coordinates.at(0).motion.amplitude, 0.0);
    const std::vector<double> rom = test::run_rom(name, GMP_INTERP_LINEAR);
    const std::vector<double> ref = modal_superposition(psi.at(5), beam, in);
    double diff = 0, size = 0;
    for (size_t i = 0; i < rom.size(); ++i) {
      diff = std::max(diff, std::abs(rom[i] - ref[i]));
      size = std::max(size, std::abs(ref[i]));
    }
    EXPECT_LT(diff, 1e-10 * size) << k << " modes";
    const double e = test::error_measures(rom, test::run_fom(name), kH).rms;
    std::printf("  %d eigenmodes: RMS error against gmp-fom %.4f %%\n", k, 100 * e);
    EXPECT_LT(e, previous) << k << " modes";
    previous = e;
  }
}

std::string copy_of(const std::string& name, const std::string& to) {
  const std::string out = ::testing::TempDir() + "/" + to;
  std::ifstream in(db(name), std::ios::binary);
  std::ofstream(out, std::ios::binary) << in.rdbuf();
  return out;
}

gmp_status open_status(const std::string& path, std::string* message) {
  char err[1024];
  gmp_runtime* rt = nullptr;
  const gmp_status s = gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err);
  *message = err;
  if (s == GMP_OK) {
    EXPECT_NE(rt, nullptr);
    gmp_close(&rt);
  } else {
    EXPECT_EQ(rt, nullptr);
  }
  return s;
}

/// Opens a copy for writing with HDF5 and applies `edit` to it.
void edit_copy(const std::string& path, void (*edit)(hid_t)) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  edit(f);
  H5Fclose(f);
}

void overwrite_value(hid_t f, const char* name, size_t index, double value) {
  const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t s = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<double> v(n);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  v[index] = value;
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
}

TEST(RuntimeErrors, DamagedOrForeignDatabasesAreRefusedWithAStatusNamingTheProblem) {
  std::string msg;
  EXPECT_EQ(open_status("/nonexistent/db.h5", &msg), GMP_ERR_FILE);
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;

  // Not HDF5 at all.
  const std::string text = ::testing::TempDir() + "/not_hdf5.h5";
  std::ofstream(text) << "this is not a database\n";
  EXPECT_EQ(open_status(text, &msg), GMP_ERR_FILE) << msg;

  // Truncated: half of the file.
  {
    const std::string full = copy_of("2eig.h5", "full.h5"),
                      cut = ::testing::TempDir() + "/truncated.h5";
    struct stat st {};
    stat(full.c_str(), &st);
    std::ifstream in(full, std::ios::binary);
    std::vector<char> bytes(st.st_size / 2);
    in.read(bytes.data(), bytes.size());
    std::ofstream(cut, std::ios::binary).write(bytes.data(), bytes.size());
    EXPECT_NE(open_status(cut, &msg), GMP_OK);
    EXPECT_FALSE(msg.empty());
  }

  // An HDF5 file that is not a GMP database.
  {
    const std::string other = ::testing::TempDir() + "/other.h5";
    const hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    EXPECT_EQ(open_status(other, &msg), GMP_ERR_FORMAT);
    EXPECT_NE(msg.find("not a GMP database"), std::string::npos) << msg;
  }

  struct Case {
    const char* name;
    void (*edit)(hid_t);
    const char* expect;
  };
  const Case cases[] = {
      {"wrong_version",
       [](hid_t f) {
         const hid_t a = H5Aopen(f, db::kAttrVersion, H5P_DEFAULT);
         const int v = 3;  // a version this runtime does not know
         H5Awrite(a, H5T_NATIVE_INT, &v);
         H5Aclose(a);
       },
       "database version 3, this runtime reads version 2; rebuild it"},
      {"version_1",  // the slider beam's retired format: refused with how to rebuild it
       [](hid_t f) {
         const hid_t a = H5Aopen(f, db::kAttrVersion, H5P_DEFAULT);
         const int v = 1;
         H5Awrite(a, H5T_NATIVE_INT, &v);
         H5Aclose(a);
       },
       "a version-1 database (the slider beam's own format, retired); rebuild it "
       "with this gmp-build "
       "from the mechanism form of its input (inputs/slider_beam_*.toml)"},
      {"missing_rigid_dataset", [](hid_t f) { H5Ldelete(f, db::kG1Rigid, H5P_DEFAULT); },
       "/reduced/g1"},
      {"missing_dataset", [](hid_t f) { H5Ldelete(f, db::kG1, H5P_DEFAULT); }, "/reduced/G1"},
      {"wrong_type",
       [](hid_t f) {
         H5Ldelete(f, db::kStiffness, H5P_DEFAULT);
         const hsize_t dims[3] = {101, 2, 2};
         const hid_t s = H5Screate_simple(3, dims, nullptr);
         const hid_t d = H5Dcreate2(f, db::kStiffness, H5T_NATIVE_INT, s, H5P_DEFAULT, H5P_DEFAULT,
                                    H5P_DEFAULT);
         std::vector<int> ones(101 * 4, 1);
         H5Dwrite(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, ones.data());
         H5Dclose(d);
         H5Sclose(s);
       },
       "not a floating-point dataset"},
      {"nan_value", [](hid_t f) { overwrite_value(f, db::kStiffness, 3, std::nan("")); },
       "/reduced/K"},
      {"non_increasing_grid", [](hid_t f) { overwrite_value(f, db::kTheta, 4, 0.1); }, "/theta"},
      {"mass_not_positive", [](hid_t f) { overwrite_value(f, db::kMass, 0, -5.0); }, "/reduced/M"},
      {"wrong_shape",
       [](hid_t f) {
         H5Ldelete(f, db::kG2Rigid, H5P_DEFAULT);
         const hsize_t dims[2] = {3, 2};
         const hid_t s = H5Screate_simple(2, dims, nullptr);
         const hid_t d = H5Dcreate2(f, db::kG2Rigid, H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT,
                                    H5P_DEFAULT);
         const double zeros[6] = {0, 0, 0, 0, 0, 0};
         H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros);
         H5Dclose(d);
         H5Sclose(s);
       },
       "/reduced/g2"},
  };
  for (const Case& c : cases) {
    const std::string path = copy_of("2eig.h5", std::string(c.name) + ".h5");
    edit_copy(path, c.edit);
    EXPECT_EQ(open_status(path, &msg), GMP_ERR_FORMAT) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
  }
}

TEST(RuntimeErrors, BadStepInputsAreRefusedAndLeaveTheStateAsItWas) {
  char err[256];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(db("2eig.h5").c_str(), GMP_INTERP_CUBIC, &rt, err, sizeof err), GMP_OK) << err;
  EXPECT_EQ(gmp_step(rt), GMP_ERR_STATE);  // before gmp_reset
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.2, 0.0, 0.0), GMP_OK);
  EXPECT_EQ(gmp_step(rt), GMP_ERR_STATE);  // no inputs set
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(gmp_set_inputs(rt, 0.2 + 1e-5 * k, 0.5, 0.0), GMP_OK);
    ASSERT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
  }
  double d0[GMP_MAX_MODES], v0[GMP_MAX_MODES], d1[GMP_MAX_MODES], v1[GMP_MAX_MODES], w0, w1;
  gmp_get_state(rt, d0, v0, GMP_MAX_MODES);
  gmp_get_outputs(rt, &w0, 1);
  const double t0 = gmp_time(rt);
  double lo, hi;
  gmp_theta_range(rt, &lo, &hi);
  EXPECT_EQ(gmp_set_inputs(rt, hi + 1e-6, 0, 0), GMP_ERR_RANGE);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("outside"), std::string::npos);
  EXPECT_EQ(gmp_set_inputs(rt, lo - 1e-6, 0, 0), GMP_ERR_RANGE);
  // A non-finite input is refused with its own name in the message, whichever it is.
  EXPECT_EQ(gmp_set_inputs(rt, std::nan(""), 0, 0), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("gmp_set_inputs: theta = nan"),
            std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_set_inputs(rt, 0.2, INFINITY, 0), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("theta_dot = inf"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_set_inputs(rt, 0.2, 0, -INFINITY), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("theta_ddot = -inf"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_set_input(rt, gmp_input_index(rt, "tip"), std::nan("")), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("gmp_set_input: tip = nan"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_step(rt), GMP_ERR_STATE);  // the refused inputs were not taken
  gmp_get_state(rt, d1, v1, GMP_MAX_MODES);
  gmp_get_outputs(rt, &w1, 1);
  EXPECT_EQ(gmp_time(rt), t0);
  EXPECT_EQ(w0, w1);
  for (int j = 0; j < gmp_n_modes(rt); ++j) {
    EXPECT_EQ(d0[j], d1[j]);
    EXPECT_EQ(v0[j], v1[j]);
  }
  EXPECT_EQ(gmp_check_step_size(rt, 2e-5), GMP_OK);
  EXPECT_EQ(gmp_check_step_size(rt, 1e-5), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("built for h"), std::string::npos);
  EXPECT_EQ(gmp_check_step_size(rt, std::nan("")), GMP_ERR_ARGUMENT);
  double small[1];
  EXPECT_EQ(gmp_get_state(rt, small, small, 1), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_get_outputs(rt, nullptr, 1), GMP_ERR_ARGUMENT);
  std::vector<double> q(gmp_n_dofs(rt));
  ASSERT_EQ(gmp_load_dofs(rt), GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(gmp_get_dofs(rt, q.data(), q.size()), GMP_OK);
  // The back-transformed DOFs give the same tip displacement as the output rows.
  const HermiteBeam beam(test::case_beam());
  EXPECT_NEAR(q[beam.tip_w_dof()], w1, 1e-12 * std::abs(w1));
  gmp_close(&rt);
  EXPECT_EQ(rt, nullptr) << "gmp_close(&rt) sets the handle to NULL";
  gmp_close(&rt);  // a second close does nothing
  EXPECT_EQ(gmp_step(rt), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_get_outputs(rt, &w1, 1), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_step(nullptr), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_open(nullptr, GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_ERR_ARGUMENT);
  EXPECT_EQ(rt, nullptr);
}

TEST(RuntimeErrors, TheStateGettersRefuseToAnswerBeforeReset) {
  char err[256];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(db("2eig.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  double w = 42.0, d[GMP_MAX_MODES], v[GMP_MAX_MODES];
  std::vector<double> q(gmp_n_dofs(rt));
  EXPECT_EQ(gmp_get_outputs(rt, &w, 1), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("gmp_reset"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(w, 42.0) << "nothing written";
  EXPECT_EQ(gmp_get_state(rt, d, v, GMP_MAX_MODES), GMP_ERR_STATE);
  EXPECT_EQ(gmp_get_dofs(rt, q.data(), q.size()), GMP_ERR_STATE);
  EXPECT_TRUE(std::isnan(gmp_time(rt)));
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.2, 0.0, 0.0), GMP_OK);
  EXPECT_EQ(gmp_get_outputs(rt, &w, 1), GMP_OK);
  EXPECT_EQ(w, 0.0);
  gmp_close(&rt);
}

TEST(RuntimeErrors, AFileLockedByAWriterIsReportedWithHdf5sReason) {
  // Another process holds a copy open for writing (HDF5 locks the file); the runtime's message
  // passes on HDF5's reason instead of calling the file damaged.
  const std::string path = ::testing::TempDir() + "/locked.h5";
  std::ifstream src(db("few_np1.h5"), std::ios::binary);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << src.rdbuf();
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const char c = f >= 0 ? 'y' : 'n';
    if (write(ready[1], &c, 1) != 1) _exit(1);
    pause();  // until killed
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y') << "the writer could not open the copy";
  char err[512];
  gmp_runtime* rt = nullptr;
  const gmp_status s = gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err);
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  EXPECT_EQ(s, GMP_ERR_FILE);
  const std::string m = err;
  EXPECT_NE(m.find("lock"), std::string::npos) << m;
  EXPECT_EQ(m.find("damaged"), std::string::npos) << m;
  std::printf("  %s\n", m.c_str());
  // The writer was killed with the file open: HDF5 now says so (the file's consistency flags are
  // set), and after h5clear, as its message suggests, the same file opens.
  EXPECT_EQ(gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_ERR_FILE);
  EXPECT_NE(std::string(err).find("h5clear"), std::string::npos) << err;
  ASSERT_EQ(std::system(("h5clear -s " + path).c_str()), 0);
  EXPECT_EQ(gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  gmp_close(&rt);
}

/// The first output over 200 steps of a sliding θ with every load at 1, then the DOFs at the end
/// (empty if it does not open).
std::vector<double> first_steps(const std::string& path, std::string* input, gmp_status* status) {
  char err[512];
  gmp_runtime* rt = nullptr;
  *status = gmp_open(path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err);
  std::vector<double> w;
  if (*status != GMP_OK) {
    EXPECT_NE(err[0], '\0') << "a refusal must say why";
    return w;
  }
  *input = gmp_input_text(rt);
  double lo, hi;
  gmp_theta_range(rt, &lo, &hi);
  for (int k = 3; k < gmp_n_inputs(rt); ++k) gmp_set_input(rt, k, 1.0);  // the loads' amplitudes
  gmp_reset(rt, 0, 0.5 * (lo + hi), 0, 0);
  for (int k = 1; k <= 200; ++k) {
    const double theta = 0.5 * (lo + hi) + 0.25 * (hi - lo) * std::sin(0.05 * k);
    if (gmp_set_inputs(rt, theta, 1.0, 0.0) != GMP_OK || gmp_step(rt) != GMP_OK) break;
    double y;
    gmp_get_outputs(rt, &y, 1);
    w.push_back(y);
  }
  // Then the modes: a damage that gmp_open does not see, because it leaves them in the file, is
  // refused by gmp_load_dofs or changes nothing of the back-transformation either.
  if ((*status = gmp_load_dofs(rt)) != GMP_OK) {
    EXPECT_NE(gmp_error_message(rt)[0], '\0') << "a refusal must say why";
  } else {
    std::vector<double> q(gmp_n_dofs(rt));
    gmp_get_dofs(rt, q.data(), q.size());
    w.insert(w.end(), q.begin(), q.end());
  }
  gmp_close(&rt);
  return w;
}

TEST(RuntimeApi, TheModesStayInTheFileUntilGmpLoadDofsReadsThem) {
  // A NaN in /modes/psi: gmp_open does not see it (it reads no Ψ), gmp_load_dofs refuses it.
  const std::string bad = copy_of("2eig.h5", "psi_nan.h5");
  edit_copy(bad, [](hid_t f) { overwrite_value(f, db::kPsi, 7, std::nan("")); });
  char err[512];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(bad.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.2, 0.0, 0.0), GMP_OK);
  std::vector<double> q(gmp_n_dofs(rt));
  EXPECT_EQ(gmp_get_dofs(rt, q.data(), q.size()), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("call gmp_load_dofs first"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_load_dofs(rt), GMP_ERR_FORMAT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("/modes/psi holds a NaN"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_get_dofs(rt, q.data(), q.size()), GMP_ERR_STATE) << "nothing half-read";
  EXPECT_EQ(gmp_load_dofs(nullptr), GMP_ERR_ARGUMENT);
  gmp_close(&rt);

  // Without Ψ (gmp-build --no-psi): a clear refusal, and the same Newton tolerance as with it
  // (/modes/psi_l1 is written either way), so the same steps as the database with Ψ.
  const std::string none = copy_of("2eig.h5", "psi_none.h5");
  edit_copy(none, [](hid_t f) {
    H5Ldelete(f, db::kPsi, H5P_DEFAULT);
    H5Ldelete(f, db::kPsiTheta, H5P_DEFAULT);
  });
  std::string input;
  gmp_status s_with, s_none;
  const std::vector<double> with_psi = first_steps(db("2eig.h5"), &input, &s_with);
  const std::vector<double> no_psi = first_steps(none, &input, &s_none);
  EXPECT_EQ(s_with, GMP_OK);
  EXPECT_EQ(s_none, GMP_ERR_FORMAT) << "gmp_load_dofs without /modes/psi";
  ASSERT_EQ(no_psi.size(), 200u);
  EXPECT_EQ(std::vector<double>(with_psi.begin(), with_psi.begin() + 200), no_psi);

  // A database from before /modes/psi_l1 (version 2.2): the tolerance's weights from Ψ itself,
  // the same steps.
  const std::string old = copy_of("2eig.h5", "psi_l1_none.h5");
  edit_copy(old, [](hid_t f) {
    H5Ldelete(f, db::kPsiL1, H5P_DEFAULT);
    H5Adelete(f, db::kAttrVersionMinor);
  });
  gmp_status s_old;
  EXPECT_EQ(first_steps(old, &input, &s_old), with_psi);
  EXPECT_EQ(s_old, GMP_OK);

  // The database rebuilt in place after gmp_open (another file renamed over it, as gmp-build puts
  // its output in place; here with the same sizes, 1eig_1static over 2eig): its Ψ would not be the
  // tables' modes, so gmp_load_dofs refuses it; the untouched file is read.
  const std::string kept = copy_of("2eig.h5", "psi_kept.h5"),
                    other = copy_of("1eig_1static.h5", "psi_other.h5");
  ASSERT_EQ(gmp_open(kept.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  gmp_runtime *untouched = nullptr, *same_sizes = nullptr;
  ASSERT_EQ(gmp_open(db("2eig.h5").c_str(), GMP_INTERP_LINEAR, &untouched, err, sizeof err), GMP_OK)
      << err;
  ASSERT_EQ(gmp_open(other.c_str(), GMP_INTERP_LINEAR, &same_sizes, err, sizeof err), GMP_OK)
      << err;
  ASSERT_EQ(gmp_n_dofs(rt), gmp_n_dofs(same_sizes)) << "Ψ's shape alone would not tell them apart";
  ASSERT_EQ(gmp_n_modes(rt), gmp_n_modes(same_sizes));
  gmp_close(&same_sizes);
  ASSERT_EQ(std::rename(other.c_str(), kept.c_str()), 0);
  EXPECT_EQ(gmp_load_dofs(rt), GMP_ERR_FILE);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("changed since gmp_open"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(gmp_load_dofs(untouched), GMP_OK) << gmp_error_message(untouched);
  gmp_close(&rt);
  gmp_close(&untouched);
  ASSERT_EQ(gmp_open(kept.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  EXPECT_EQ(gmp_load_dofs(rt), GMP_OK) << "opened again, it reads: " << gmp_error_message(rt);
  gmp_close(&rt);
}

TEST(RuntimeErrors, EveryTruncationAndByteFlipIsRefusedOrHarmless) {
  // A small database (2 points, 3 modes); every damaged copy must be refused with a status and a
  // message, or, if it opens, give exactly the undamaged results: never a crash or a silent change.
  const std::string good = db("few_np1.h5");
  std::ifstream in(good, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::string input0;
  gmp_status s0;
  const std::vector<double> ref = first_steps(good, &input0, &s0);
  ASSERT_EQ(s0, GMP_OK);
  ASSERT_GT(ref.size(), 200u) << "200 outputs, then the DOFs";
  const std::string path = ::testing::TempDir() + "/damaged.h5";
  int refused = 0, harmless = 0, tried = 0;
  auto check = [&](const std::vector<char>& b, const std::string& what) {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(b.data(), b.size());
    std::string input;
    gmp_status s;
    const std::vector<double> w = first_steps(path, &input, &s);
    ++tried;
    // Every HDF5 identifier the loader opened is closed again, on the error paths too.
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0)
        << what << ": HDF5 identifiers left open";
    if (s != GMP_OK) {
      ++refused;
      return;
    }
    EXPECT_EQ(input, input0) << what << ": opened with a different input text";
    EXPECT_EQ(w, ref) << what << ": opened and gave different results";
    ++harmless;
  };
  for (size_t cut = 0; cut < bytes.size(); cut += std::max<size_t>(1, bytes.size() / 97))
    check(std::vector<char>(bytes.begin(), bytes.begin() + cut),
          "truncated at " + std::to_string(cut));
  for (size_t cut = bytes.size() - 64; cut < bytes.size(); ++cut)
    check(std::vector<char>(bytes.begin(), bytes.begin() + cut),
          "truncated at " + std::to_string(cut));
  unsigned long state = 12345;
  for (int k = 0; k < 400; ++k) {
    state = state * 6364136223846793005UL + 1442695040888963407UL;
    const size_t at = (state >> 17) % bytes.size();
    std::vector<char> b = bytes;
    b[at] = static_cast<char>(b[at] ^ (1 + (state >> 5) % 255));
    check(b, "byte " + std::to_string(at) + " changed");
  }
  std::printf("  %d damaged copies: %d refused, %d harmless (the change hit unused bytes)\n", tried,
              refused, harmless);
  EXPECT_GT(refused, tried / 2);
}

// ---- gmp-sim ----------------------------------------------------------------------------------

using test::Exec;
Exec run(const std::string& args) {
  return test::run_command(std::string(GMP_BIN_DIR) + "/gmp-sim " + args);
}

TEST(GmpSim, WritesTheSameRowsAsTheLibraryAndReportsItsCost) {
  const std::string out = ::testing::TempDir() + "/rom.csv";
  std::remove(out.c_str());
  const Exec e = run(db("1eig_1static.h5") + " -o " + out + " --t-end 0.01 --interp cubic");
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_NE(e.output.find("us per step"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("steps 500"), std::string::npos) << e.output;
  const std::vector<double> lib = test::run_rom(db("1eig_1static.h5"), GMP_INTERP_CUBIC, 0.01);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "t,tip_w");
  size_t k = 0;
  while (std::getline(f, line)) {
    double t, w;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &t, &w), 2);
    ASSERT_LT(k, lib.size());
    EXPECT_EQ(w, lib[k]) << "row " << k;  // 17 significant digits round-trip exactly
    ++k;
  }
  EXPECT_EQ(k, lib.size());

  std::remove(out.c_str());
  Exec bad = run("/nonexistent.h5 -o " + out);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("no such file"), std::string::npos) << bad.output;
  // A damaged root object header: refused, and nothing from HDF5's exit handlers on stderr.
  {
    std::ifstream in(db("few_np1.h5"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes[69] = static_cast<char>(bytes[69] ^ 0x5a);
    std::ofstream(::testing::TempDir() + "/root_damaged.h5", std::ios::binary) << bytes;
  }
  bad = run(::testing::TempDir() + "/root_damaged.h5 -o " + out);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_EQ(bad.output.find("HDF5:"), std::string::npos) << bad.output;
  bad = run(db("2eig.h5") + " -o " + out + " --interp quadratic");
  EXPECT_EQ(bad.code, 2) << bad.output;
  struct stat st {};
  EXPECT_NE(stat(out.c_str(), &st), 0) << "no output on failure";
}

/// Columns of a CSV file with a header row.
std::map<std::string, std::vector<double>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::string line, name;
  std::getline(f, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  while (std::getline(header, name, ',')) names.push_back(name);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(f, line)) {
    std::stringstream row(line);
    std::string cell;
    // strtod, not stod: a subnormal value (the arm's theta1 settling after its move) is a number, not
    // an out_of_range error.
    for (size_t k = 0; k < names.size() && std::getline(row, cell, ','); ++k)
      cols[names[k]].push_back(std::strtod(cell.c_str(), nullptr));
  }
  return cols;
}

/// RMS of a − b over RMS of b (the tables' error measure).
double relative_rms(const std::vector<double>& a, const std::vector<double>& b) {
  double e2 = 0, f2 = 0;
  for (size_t k = 0; k < b.size(); ++k) e2 += std::pow(a[k] - b[k], 2), f2 += b[k] * b[k];
  return std::sqrt(e2 / f2);
}

using Csv = std::map<std::string, std::vector<double>>;
/// gmp-sim on a test database and gmp-fom on an input of inputs/, their columns (empty on failure,
/// which is reported).
std::pair<Csv, Csv> reduced_and_full(const std::string& database, const std::string& input,
                                     const std::string& input_dir = std::string(GMP_SOURCE_DIR) +
                                                                    "/inputs") {
  // Named after the test and the database: ctest runs tests in parallel, in the same TempDir.
  const std::string tag = ::testing::TempDir() + "/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                          database;
  const std::string rom = tag + "_rom.csv", fom = tag + "_fom.csv";
  const Exec e = run(db(database) + " -o " + rom);
  const Exec f = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + input_dir + "/" +
                                   input + ".toml -o " + fom);
  if (e.code != 0 || f.code != 0) {
    ADD_FAILURE() << e.output << f.output;
    return {};
  }
  auto r = read_csv(rom), q = read_csv(fom);
  EXPECT_EQ(r["t"].size(), q["t"].size());
  return {r, q};
}

TEST(Runtime, TheRigidPartOfTheOutputsIsInterpolatedWithItsExactSlope) {
  // The crank at rest (delta = 0) at angles between the 64 grid points: the runtime's x_B is y0(phi1)
  // interpolated by cubic Hermite polynomials with the stored dy0/dphi1, within the fourth-order
  // bound h^4/384 max|x_B''''| of the closed form x_B = L1 cos(phi) + sqrt(L2^2 - L1^2 sin^2(phi)).
  // Linear interpolation of y0 (before dy0 was stored) gave up to h^2/8 max|x_B''| = 2.7e-4 m.
  const double L1 = 0.15, L2 = 0.30;
  auto x_B = [&](double p) {
    return L1 * std::cos(p) + std::sqrt(L2 * L2 - L1 * L1 * std::sin(p) * std::sin(p));
  };
  double d4 = 0.0;
  const double e = 1e-2;
  for (double p = 0; p < 2 * M_PI; p += 1e-3)
    d4 = std::max(d4, std::abs(x_B(p - 2 * e) - 4 * x_B(p - e) + 6 * x_B(p) - 4 * x_B(p + e) +
                               x_B(p + 2 * e)) /
                          std::pow(e, 4));
  for (gmp_interpolation kind : {GMP_INTERP_LINEAR, GMP_INTERP_CUBIC}) {
    gmp_runtime* rt = nullptr;
    char err[512];
    ASSERT_EQ(gmp_open(db("crank_np2.h5").c_str(), kind, &rt, err, sizeof err), GMP_OK) << err;
    const double h = 2 * M_PI / 64;
    int k = -1;
    for (int j = 0; j < gmp_n_outputs(rt); ++j)
      if (std::string(gmp_output_name(rt, j)) == "x_B") k = j;
    ASSERT_GE(k, 0);
    double worst = 0.0;
    std::vector<double> y(gmp_n_outputs(rt));
    for (double p = 0.0; p < 2 * M_PI; p += 0.0123) {
      ASSERT_EQ(gmp_reset(rt, 0.0, p, 0.0, 0.0), GMP_OK) << gmp_error_message(rt);
      ASSERT_EQ(gmp_get_outputs(rt, y.data(), y.size()), GMP_OK);
      worst = std::max(worst, std::abs(y[k] - x_B(p)));
    }
    const double bound = std::pow(h, 4) / 384 * d4;
    std::printf("  x_B at rest between grid points: error %.2e m, fourth-order bound %.2e m\n",
                worst, bound);
    EXPECT_LE(worst, 1.05 * bound);
    EXPECT_GT(worst, 0.0);
    gmp_close(&rt);
  }
}

TEST(GmpSim, TheSliderCrankReducedAgainstItsFullModel) {
  // Case C (imposed crank angle), 2 eigenmodes + the inertial static modes + stress stiffening on
  // 64 points of a turn, against gmp-fom on the same input. Measured: phi1 exact, x_B 2.7e-5
  // (3.5e-4 when y0 was interpolated linearly), torque 1.1e-2 and w_mid 3.1e-3 RMS relative to the
  // full model's RMS (5.4e-2 without the stiffening). w_mid is held to the target, 1 %; x_B
  // and the torque to about three times what they reach (the torque's error is the grid's: 8.8e-4
  // on 256 points).
  auto [r, q] = reduced_and_full("crank_np2.h5", "slider_crank");
  ASSERT_FALSE(q.empty());
  const std::string rom = ::testing::TempDir() + "/crank_rom.csv";
  for (const char* c : {"phi1", "w_mid", "x_B", "torque"}) {
    const double rel = relative_rms(r[c], q[c]);
    std::printf("  slider-crank C, %-6s RMS error / RMS of the full model %.3e\n", c, rel);
    const double bound = std::string(c) == "phi1"     ? 1e-14
                         : std::string(c) == "x_B"    ? 1e-4
                         : std::string(c) == "torque" ? 3e-2
                                                      : 1e-2;
    EXPECT_LT(rel, bound) << c;
  }
  // The scenario may change after the build (the crank's speed), the model may not.
  const Exec slower = run(db("crank_np2.h5") + " -o " + rom +
                          " --t-end 0.01 --set coordinates.phi1.motion.speed=75");
  EXPECT_EQ(slower.code, 0) << slower.output;
  const Exec refused = run(db("crank_np2.h5") + " -o " + rom + " --set bodies.rod.elements=4");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("not a key of the scenario; it takes integrator.step"),
            std::string::npos)
      << refused.output;
  // The step is the simulator's: h/4 runs (4 times the rows over 0.001 s).
  const Exec quarter =
      run(db("crank_np2.h5") + " -o " + rom + " --t-end 0.001 --set integrator.step=5e-6");
  ASSERT_EQ(quarter.code, 0) << quarter.output;
  EXPECT_EQ(read_csv(rom)["t"].size(), 201u);
}

TEST(GmpSim, ExternalLoadsReducedAgainstTheFullModel) {
  // Gravity and a 20 N push at the rod's middle on case C, a 30 N piston load on case M's block:
  // the reduced model against gmp-fom on the same input, and each load's effect (the loaded full
  // model against the unloaded one) ten times larger than the error. Measured: C w_mid 3.2e-3
  // (the push's effect 0.20), torque 1.3e-2 (3.2e-2); M (its input's modal prestress) phi1 3.1e-4
  // (0.12), phi1_dot 9.6e-4 (0.23), w_mid 8.8e-3 (1.1; 2.4e-2 with the tangent prestress), x_B
  // 6.1e-4 (0.23).
  struct Case {
    const char *db, *input, *unloaded;
    std::vector<std::pair<std::string, double>> bounds;
    std::string load_input;
  };
  const Case cases[] = {{"crank_loaded.h5",
                         "crank_loaded",
                         "slider_crank",
                         {{"w_mid", 1e-2}, {"x_B", 1e-4}, {"torque", 3e-2}},
                         "push"},
                        {"motor_loaded.h5",
                         "motor_loaded",
                         "slider_crank_motor",
                         {{"phi1", 1e-3}, {"phi1_dot", 3e-3}, {"w_mid", 1.5e-2}, {"x_B", 2e-3}},
                         "piston"}};
  for (const Case& c : cases) {
    auto [r, q] = reduced_and_full(c.db, c.input, kDb);
    ASSERT_FALSE(q.empty());
    const std::string plain = ::testing::TempDir() + "/" + c.input + "_unloaded.csv";
    ASSERT_EQ(test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                                "/inputs/" + c.unloaded + ".toml -o " + plain)
                  .code,
              0);
    Csv u = read_csv(plain);
    for (const auto& [name, bound] : c.bounds) {
      const double rel = relative_rms(r[name], q[name]), effect = relative_rms(u[name], q[name]);
      std::printf("  %s, %-8s RMS error / RMS of the full model %.3e (the loads' effect %.3e)\n",
                  c.input, name.c_str(), rel, effect);
      EXPECT_LT(rel, bound) << c.input << " " << name;
      // (On case C the loads move x_B and the torque by little more than the reduction's error.)
      if (std::string(c.input) == "motor_loaded" || name == "w_mid") {
        EXPECT_GT(effect, 10 * rel) << c.input << " " << name;
      }
    }
    // The amplitude of a [[loads]] entry is a named input; gravity is not (its amplitude is 1).
    gmp_runtime* rt = nullptr;
    char err[512];
    ASSERT_EQ(gmp_open(db(c.db).c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
    EXPECT_GE(gmp_input_index(rt, c.load_input.c_str()), 0);
    EXPECT_LT(gmp_input_index(rt, "gravity"), 0);
    gmp_close(&rt);
  }
}

TEST(GmpSim, ALoadsStaticModeTakesItsQuasiStaticResponseToTheFullModel) {
  // The paper's static modes on a mechanism: a push at the rod's quarter (a smoothed step to 20 N
  // in 0.05 s), one eigenmode, with and without the push's static mode, against gmp-fom; w_q is the
  // deflection at the push. Crank held at 0: the response is quasi-static, which the static mode
  // holds exactly and the bending mode does not (measured w_q 1.2e-1 without, 1.0e-5 with). Crank
  // turning (case C): 5.6e-2 without, 3.0e-3 with, the level of case C's other errors.
  struct Case {
    const char* input;
    double without, with;  // bounds: the error without the static mode is above, with it below
  } cases[] = {{"crank_held_push", 5e-2, 1e-4}, {"crank_push", 2e-2, 1e-2}};
  for (const Case& c : cases) {
    auto [e, q] = reduced_and_full(std::string(c.input) + "_eig.h5", c.input, kDb);
    auto [s, q2] = reduced_and_full(std::string(c.input) + "_static.h5", c.input, kDb);
    ASSERT_FALSE(q.empty());
    ASSERT_FALSE(q2.empty());
    const double without = relative_rms(e["w_q"], q["w_q"]),
                 with = relative_rms(s["w_q"], q["w_q"]);
    std::printf(
        "  %s, w_q RMS error / RMS of the full model: 1 eigenmode %.3e, + the push's static mode "
        "%.3e\n",
        c.input, without, with);
    EXPECT_GT(without, c.without) << c.input;
    EXPECT_LT(with, c.with) << c.input;
  }
}

TEST(GmpSim, SecondOrderOutputsHoldTheCranksForeshortening) {
  // With the stiffening's stress part alone, case C's x_B floor (2.7e-5 of its RMS) is the rod's
  // foreshortening, second order in the modes; the second-order outputs take it to 3.3e-7
  // (measured). w_mid gets worse, 3.1e-3 to 6.4e-3 (docs/validation.md, "Second-order outputs"): bounded here,
  // not claimed. With the whole dK[u] (the default), the prestress force holds the foreshortening
  // of the quasi-static deflection in the equations: x_B is at 1.7e-6 with outputs linear in δ, and
  // the second-order outputs, which then take only the modal derivatives' part that the equations'
  // Galerkin response does not hold, give 1.1e-6 and leave w_mid about as it is (2.4e-3; with the
  // whole modal derivatives 2.5e-5, 5.9e-3).
  auto [r, q] = reduced_and_full("crank_second_order.h5", "slider_crank");
  auto [r1, q1] = reduced_and_full("crank_stress.h5", "slider_crank");
  auto [rt, qt] = reduced_and_full("crank_np2.h5", "slider_crank");
  auto [rt2, qt2] = reduced_and_full("crank_second_order_tangent.h5", "slider_crank");
  ASSERT_FALSE(q.empty());
  ASSERT_FALSE(q1.empty());
  ASSERT_FALSE(qt.empty());
  ASSERT_FALSE(qt2.empty());
  const double x2 = relative_rms(r["x_B"], q["x_B"]), x1 = relative_rms(r1["x_B"], q1["x_B"]);
  const double w2 = relative_rms(r["w_mid"], q["w_mid"]), xt = relative_rms(rt["x_B"], qt["x_B"]);
  const double xt2 = relative_rms(rt2["x_B"], qt2["x_B"]),
               wt2 = relative_rms(rt2["w_mid"], qt2["w_mid"]);
  std::printf(
      "  slider-crank C, x_B: stress part, linear outputs %.3e, second order %.3e (w_mid %.3e); "
      "whole dK[u], "
      "linear outputs %.3e, second order %.3e (w_mid %.3e)\n",
      x1, x2, w2, xt, xt2, wt2);
  EXPECT_LT(x2, 2e-6);
  EXPECT_GT(x1, 1e-5);
  EXPECT_LT(w2, 1e-2);
  EXPECT_LT(xt, 3e-6);
  EXPECT_LT(xt2, 2e-6);
  EXPECT_LT(wt2, 3e-3);
}

TEST(GmpSim, TheWholeStiffeningHoldsTheCranksFreeVibrationUnderRotation) {
  // Case C started in 0.01 s instead of 0.05 s: the start leaves the rod vibrating at 203 Hz for
  // the rest of the run, so w_mid follows the full model only if the reduced rod's frequency under
  // rotation is right to about 1e-4. With the whole dK[u] and its prestress force (the default)
  // the error was 5.0e-3 of the full model's RMS (measured); with the stress part alone 0.13,
  // the rod stiffening by +0.17 Hz at 150 rad/s against the full model's +0.69 (docs/validation.md, "A free
  // coordinate").
  const std::string dir = ::testing::TempDir(),
                    fast = " --set coordinates.phi1.motion.duration=0.01";
  const Exec f = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                                   "/inputs/slider_crank.toml -o " + dir + "/fast_fom.csv" + fast);
  ASSERT_EQ(f.code, 0) << f.output;
  const Csv q = read_csv(dir + "/fast_fom.csv");
  double e[2] = {0, 0};
  const char* dbs[] = {"crank_np2.h5", "crank_stress.h5"};
  for (int k = 0; k < 2; ++k) {
    const Exec r = run(db(dbs[k]) + " -o " + dir + "/fast_rom.csv" + fast);
    ASSERT_EQ(r.code, 0) << r.output;
    Csv rom = read_csv(dir + "/fast_rom.csv");
    ASSERT_EQ(rom["t"].size(), q.at("t").size());
    e[k] = relative_rms(rom["w_mid"], q.at("w_mid"));
  }
  std::printf(
      "  slider-crank C started in 0.01 s, w_mid RMS error / RMS of the full model: whole dK[u] "
      "%.3e, stress "
      "part alone %.3e\n",
      e[0], e[1]);
  EXPECT_LT(e[0], 1e-2) << "the 1 % target, on the harder start";
  EXPECT_GT(e[1], 5e-2) << "the stress part alone misses the rod's frequency under rotation";
}

TEST(GmpSim, TheSpinUpNeedsItsStressStiffening) {
  // The spin-up (2 eigenmodes, 16 points of a turn) against gmp-fom over its 30 s: with the
  // stiffening of the centrifugal prestress tip_w is within the 2 % RMS target (measured
  // 4.6e-3; 4 eigenmodes 7e-4); without it the reduced model diverges once the hub turns faster
  // than the first bending frequency (3.80 rad/s), and gmp-sim fails without writing its output.
  auto [r, q] = reduced_and_full("spin_up.h5", "spin_up");
  ASSERT_FALSE(q.empty());
  double peak = 0;
  for (double w : r["tip_w"]) peak = std::max(peak, std::abs(w));
  const double rel = relative_rms(r["tip_w"], q["tip_w"]);
  std::printf("  spin-up, tip_w RMS error / RMS of the full model %.3e (peak %.3f m)\n", rel, peak);
  EXPECT_LT(rel, 2e-2);
  EXPECT_LT(peak, 0.63)
      << "below the quasi-static lag of the peak angular acceleration (case file)";
  // tip_u is the foreshortening of the bending, −½∫w'², second order in the modes: the input's
  // second-order outputs hold it (measured 6.1e-2; linear in δ it was 100 %), and with the
  // inertial static modes, which hold the centrifugal stretch too, tip_u and tip_w are at 1e-3 (with
  // the stiffening's stress part: with the whole dK[u] the prestress force holds the
  // foreshortening too, and tip_u counts it twice, 0.82: docs/validation.md).
  const double u_rel = relative_rms(r["tip_u"], q["tip_u"]);
  std::printf("  spin-up, tip_u RMS error / RMS of the full model %.3e\n", u_rel);
  EXPECT_LT(u_rel, 0.1);
  auto [ri, qi] = reduced_and_full("spin_up_inertial.h5", "spin_up");
  ASSERT_FALSE(qi.empty());
  const double wi = relative_rms(ri["tip_w"], qi["tip_w"]),
               ui = relative_rms(ri["tip_u"], qi["tip_u"]);
  std::printf("  spin-up with the inertial modes: tip_w %.3e, tip_u %.3e\n", wi, ui);
  EXPECT_LT(wi, 2e-3);
  EXPECT_LT(ui, 5e-3);

  const std::string bad = ::testing::TempDir() + "/spin_rom_unstiffened.csv";
  std::remove(bad.c_str());
  const Exec u = run(db("spin_up_unstiffened.h5") + " -o " + bad);
  EXPECT_NE(u.code, 0) << u.output;
  EXPECT_NE(u.output.find("did not converge"), std::string::npos) << u.output;
  EXPECT_FALSE(std::ifstream(bad).good()) << "no output from a failed run";
}

TEST(GmpSim, GmpAgainstAFixedBasisOnTheSliderCrank) {
  // Case C with the modes of the initial configuration (φ1 = 0) kept for the whole turn. Carried
  // by the bodies' rotations and made admissible at each point (a body-level reduction), they do
  // as well as GMP here (measured w_mid 2.9e-3 against GMP's 3.1e-3): in the rod's own frame its
  // modes hardly change round the turn. Frozen in the world frame they are admissible (the held
  // joints do not move) but wrong once the rod has turned: w_mid 99 %, the torque 380 %. (The fixed
  // basis's torque went from 9.1e-3 to 3.4e-2 with the whole dK[u] of the stiffening; GMP's from
  // 1.1e-2 to 1.2e-2: docs/validation.md.)
  struct Run {
    const char* db;
    double w_mid, torque;  // bounds
    bool below;
  } runs[] = {{"crank_fixed.h5", 1e-2, 5e-2, true}, {"crank_frozen.h5", 0.5, 1.0, false}};
  for (const Run& run_ : runs) {
    auto [r, q] = reduced_and_full(run_.db, "slider_crank");
    ASSERT_FALSE(q.empty());
    const double w = relative_rms(r["w_mid"], q["w_mid"]),
                 tau = relative_rms(r["torque"], q["torque"]);
    std::printf("  slider-crank C, %s: w_mid %.3e, x_B %.3e, torque %.3e\n", run_.db, w,
                relative_rms(r["x_B"], q["x_B"]), tau);
    if (run_.below) {
      EXPECT_LT(w, run_.w_mid) << run_.db;
      EXPECT_LT(tau, run_.torque) << run_.db;
    } else {
      EXPECT_GT(w, run_.w_mid) << run_.db;
      EXPECT_GT(tau, run_.torque) << run_.db;
    }
  }
}

TEST(GmpSim, TheSliderCrankUnderItsMotorReducedAgainstItsFullModel) {
  // Case M: the crank free, T = 10 (1 − φ̇1/150) N m; the runtime integrates φ1 with the modes
  // (the input's: 2 eigenmodes + 2 inertial, the modal prestress, 64 points). Measured (RMS error /
  // RMS of the full model): φ1 1.8e-4, φ̇1 6.2e-4, x_B 3.4e-4, w_mid 7.9e-3: under the 1 % target.
  auto [r, q] = reduced_and_full("crank_motor.h5", "slider_crank_motor");
  ASSERT_FALSE(q.empty());
  const Exec e = run(db("crank_motor.h5") + " -o " + ::testing::TempDir() + "/motor_rom_again.csv");
  EXPECT_NE(e.output.find("coordinate phi1 free"), std::string::npos) << e.output;
  EXPECT_NE(e.output.find("4 modes: 2 eigenmodes (participation >= 0.01) + 2 inertial static modes "
                          "(unit theta'' and theta'^2), stress stiffening (modal"),
            std::string::npos)
      << "gmp-sim says which: " << e.output;
  const test::H5Reader file(db("crank_motor.h5"));
  EXPECT_TRUE(file.has("/reduced/K3") && file.has("/reduced/K4"))
      << "the input's prestress is the modal one";
  const std::pair<const char*, double> bounds[] = {
      {"phi1", 1e-3}, {"phi1_dot", 3e-3}, {"x_B", 2e-3}, {"w_mid", 1e-2}};
  for (const auto& [c, bound] : bounds) {
    const double rel = relative_rms(r[c], q[c]);
    std::printf("  slider-crank M, %-8s RMS error / RMS of the full model %.3e\n", c, rel);
    EXPECT_LT(rel, bound) << c;
  }
  EXPECT_GT(q["phi1"].back(), 10.0) << "the motor turns the crank about twice in 0.15 s";
}

TEST(GmpSim, TheTangentPrestressMissesOnePercentOnCaseMAndTheModalOneHoldsCaseC) {
  // prestress = "modal": the strain energy's cubic and quartic terms in δ (K3, K4, the stiff
  // directions condensed) instead of Kg θ̈, Kg θ̇². A free step can hold all of it; the tangent
  // prestress loses its θ̈ terms there (docs/theory.md, "The modal prestress"). So on case M it is what
  // takes w_mid under the 1 % target (the test above: 7.9e-3); with the tangent prestress, w_mid is
  // at 1.4e-2 and the rest as close. On case C (imposed) both hold every term: modal w_mid 2.5e-3
  // (tangent 2.3e-3), x_B 1.5e-6, torque 1.2e-2. RMS error / RMS of the full model.
  struct Case {
    const char* db;
    const char* input;
    std::vector<std::pair<const char*, double>> bounds;
    double w_mid_above;  ///< w_mid's error lies above this (0: no lower bound)
  } cases[] = {
      {"crank_motor_tangent.h5",
       "slider_crank_motor",
       {{"w_mid", 2e-2}, {"phi1", 1e-3}, {"phi1_dot", 3e-3}, {"x_B", 2e-3}},
       1e-2},
      {"crank_modal.h5", "slider_crank", {{"w_mid", 4e-3}, {"x_B", 1e-5}, {"torque", 2e-2}}, 0}};
  for (const Case& c : cases) {
    auto [r, q] = reduced_and_full(c.db, c.input);
    ASSERT_FALSE(q.empty()) << c.db;
    for (const auto& [name, bound] : c.bounds) {
      const double rel = relative_rms(r[name], q[name]);
      std::printf("  %s, %-8s RMS error / RMS of the full model %.3e\n", c.db, name, rel);
      EXPECT_LT(rel, bound) << c.db << " " << name;
    }
    EXPECT_GT(relative_rms(r["w_mid"], q["w_mid"]), c.w_mid_above)
        << c.db << ": the tangent prestress misses 1 % on M";
  }
}

TEST(GmpSim, AFreeMechanismKeepsItsEnergyAsTheFullModelDoes) {
  // The crank on an undamped spring (45 J at the start, swinging through 6 rad at up to 150 rad/s),
  // rho_inf = 1, no motor: the full model keeps its energy to 2e-6 (measured). The reduced model's
  // energy output is the Jacobi integral of its Lagrangian (the stiffening included: case M's
  // modal prestress, its potential's cubic and quartic terms, and the tangent one). It has no drift
  // (2e-6 at the end) but wanders by 8.7e-4 with linear interpolation on 64 points: the stored
  // slopes (dm0, the θ-slopes in the θ equation) and the interpolants agree only to O(Δθ²). It falls
  // at second order with the grid (5.6e-5 on 256 points) and to 5e-5 with cubic interpolation.
  const std::string dir = ::testing::TempDir();
  const Exec f = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " +
                                   db("crank_spring.toml") + " -o " + dir + "/spring_fom.csv");
  ASSERT_EQ(f.code, 0) << f.output;
  auto wander = [](const std::vector<double>& E) {
    double w = 0;
    for (double e : E) w = std::max(w, std::abs(e - E[0]) / E[0]);
    return w;
  };
  const std::vector<double> full = read_csv(dir + "/spring_fom.csv")["energy"];
  ASSERT_NEAR(full.front(), 45.0, 1e-9) << "½ k rest² at rest";
  struct Run {
    std::string db, args;
    double bound;
  } runs[] = {
      {"crank_spring.h5", "", 2e-3},
      {"crank_spring_256.h5", "", 2e-4},
      {"crank_spring.h5", " --interp cubic", 2e-4},
      // The tangent prestress: no drift either. The prestress's terms are small on this slow
      // swing (the modal force halved changes the wander by 1e-5): the case M tests above are
      // what check them.
      {"crank_spring_tangent.h5", "", 2e-3}};
  std::vector<double> w;
  for (const Run& r : runs) {
    const Exec e = run(db(r.db) + " -o " + dir + "/spring_rom.csv" + r.args);
    ASSERT_EQ(e.code, 0) << e.output;
    const std::vector<double> E = read_csv(dir + "/spring_rom.csv")["energy"];
    ASSERT_EQ(E.size(), full.size());
    EXPECT_NEAR(E.front(), 45.0, 1e-9);
    w.push_back(wander(E));
    std::printf("  %s%s: energy wanders by %.2e (full model %.2e), drift at the end %.2e\n",
                r.db.c_str(), r.args.c_str(), w.back(), wander(full),
                (E.back() - E.front()) / E.front());
    EXPECT_LT(w.back(), r.bound) << r.db << r.args;
    EXPECT_LT(std::abs(E.back() - E.front()) / E.front(), 1e-5) << "no drift: " << r.db << r.args;
  }
  EXPECT_LT(wander(full), 1e-5);
  EXPECT_GT(w[0] / w[1], 8.0) << "second order in the grid spacing (16 for 4 times the points)";
}

TEST(RuntimeApi, InputsByNameAndAFreeCoordinatesRules) {
  char err[512];
  gmp_runtime* rt = nullptr;
  // The slider beam: its imposed slide θ and rates by name, then its tip load's amplitude.
  ASSERT_EQ(gmp_open(db("2eig.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  EXPECT_EQ(gmp_n_inputs(rt), 4);
  EXPECT_STREQ(gmp_input_name(rt, 0), "theta");
  EXPECT_EQ(gmp_input_index(rt, "tip"), 3);
  EXPECT_EQ(gmp_coordinate_imposed(rt), 1);
  gmp_close(&rt);
  ASSERT_EQ(gmp_open(db("crank_np2.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  ASSERT_EQ(gmp_n_inputs(rt), 3);
  EXPECT_STREQ(gmp_input_name(rt, 0), "phi1");
  EXPECT_STREQ(gmp_input_name(rt, 2), "phi1_ddot");
  EXPECT_STREQ(gmp_input_name(rt, 3), "");
  EXPECT_EQ(gmp_input_index(rt, "phi1_dot"), 1);
  EXPECT_EQ(gmp_input_index(rt, "phi1_force"), -1);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 150.0, 0.0), GMP_OK);
  // By index, the same step as gmp_set_inputs; a step with an input missing is refused.
  EXPECT_EQ(gmp_set_input(rt, 0, 150.0 * 2e-5), GMP_OK);
  EXPECT_EQ(gmp_set_input(rt, 1, 150.0), GMP_OK);
  EXPECT_EQ(gmp_step(rt), GMP_ERR_STATE) << "phi1_ddot not given";
  EXPECT_NE(std::string(gmp_error_message(rt)).find("not every input"), std::string::npos);
  EXPECT_EQ(gmp_set_input(rt, 2, 0.0), GMP_OK);
  EXPECT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
  EXPECT_EQ(gmp_set_input(rt, 9, 0.0), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_set_input(rt, 1, NAN), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("phi1_dot = nan"), std::string::npos)
      << gmp_error_message(rt);
  gmp_close(&rt);
  // A free coordinate: its force by name, gmp_set_inputs refused, θ̈ from the equations. At rest
  // the motor's stall torque T = 10 N m accelerates the crank against the reduced inertia at
  // θ = 0, the Schur complement m0 − g1ᵀ M⁻¹ g1 (the modes lag behind, so less than the rigid m0),
  // read here from the database: φ1(h) ≈ ½ θ̈ h².
  ASSERT_EQ(gmp_open(db("crank_motor.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  EXPECT_EQ(gmp_coordinate_imposed(rt), 0);
  ASSERT_EQ(gmp_n_inputs(rt), 1);
  EXPECT_STREQ(gmp_input_name(rt, 0), "phi1_force");
  EXPECT_EQ(gmp_set_inputs(rt, 0.0, 0.0, 0.0), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("the coordinate is free"), std::string::npos);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK);
  const test::H5Reader file(db("crank_motor.h5"));
  const double m0 = file.read(db::kM0).data[0];
  const Eigen::MatrixXd M = file.read(db::kMass).at(0);
  const Eigen::VectorXd g1 = file.read(db::kG1Rigid).at(0);
  const double inertia = m0 - g1.dot(M.ldlt().solve(g1));
  EXPECT_GT(m0, 0.002727) << "the crank's J_O and the rod's share";
  EXPECT_LT(inertia, m0);
  ASSERT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
  std::vector<double> y(gmp_n_outputs(rt));
  gmp_get_outputs(rt, y.data(), y.size());
  const double h = gmp_step_size(rt), expect = 0.5 * 10.0 / inertia * h * h;
  std::printf(
      "  free crank after one step: phi1 = %.6e, 1/2 T/(m0 - g1'M^-1 g1) h^2 = %.6e (rigid %.6e)\n",
      y[0], expect, 0.5 * 10.0 / m0 * h * h);
  EXPECT_NEAR(y[0], expect, 5e-3 * expect);  // measured 1e-3: the first step of generalized-α
  gmp_close(&rt);
  // The host's force adds to the motor's: with −10 N m the crank stays put.
  ASSERT_EQ(gmp_open(db("crank_motor.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  ASSERT_EQ(gmp_set_input(rt, 0, -10.0), GMP_OK);
  ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
  gmp_get_outputs(rt, y.data(), y.size());
  EXPECT_LT(std::abs(y[0]), 1e-9) << "motor torque 10 N m at rest, host -10 N m";
  gmp_close(&rt);
}

TEST(RuntimeApi, TheOneCoordinateCallsAreWrappersOverTheGeneralOnes) {
  char err[512];
  auto open = [&](const char* name) {
    gmp_runtime* rt = nullptr;
    EXPECT_EQ(gmp_open(db(name).c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
    return rt;
  };
  auto outputs = [](gmp_runtime* rt) {
    std::vector<double> y(gmp_n_outputs(rt));
    EXPECT_EQ(gmp_get_outputs(rt, y.data(), y.size()), GMP_OK) << gmp_error_message(rt);
    return y;
  };
  // An imposed crank at 150 rad/s: gmp_reset and gmp_set_inputs against gmp_set_input on phi1,
  // phi1_dot, phi1_ddot with gmp_reset_inputs, bit for bit.
  gmp_runtime *a = open("crank_np2.h5"), *g = open("crank_np2.h5");
  ASSERT_TRUE(a && g);
  const double W = 150.0, h = gmp_step_size(a);
  ASSERT_EQ(gmp_reset(a, 0.0, 0.0, W, 0.0), GMP_OK) << gmp_error_message(a);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(gmp_set_input(g, k, k == 1 ? W : 0.0), GMP_OK);
  ASSERT_EQ(gmp_reset_inputs(g, 0.0), GMP_OK) << gmp_error_message(g);
  for (int n = 1; n <= 400; ++n) {
    const double in[3] = {W * n * h, W, 0.0};
    ASSERT_EQ(gmp_set_inputs(a, in[0], in[1], in[2]), GMP_OK) << gmp_error_message(a);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(gmp_set_input(g, k, in[k]), GMP_OK);
    ASSERT_EQ(gmp_step(a), GMP_OK) << gmp_error_message(a);
    ASSERT_EQ(gmp_step(g), GMP_OK) << gmp_error_message(g);
  }
  EXPECT_EQ(outputs(a), outputs(g));
  double th = 0, thd = 0, ths[GMP_MAX_COORDINATES], thds[GMP_MAX_COORDINATES];
  ASSERT_EQ(gmp_get_coordinate(a, &th, &thd), GMP_OK);
  ASSERT_EQ(gmp_get_coordinates(g, ths, thds, GMP_MAX_COORDINATES), GMP_OK);
  EXPECT_EQ(th, ths[0]);
  EXPECT_EQ(thd, thds[0]);
  EXPECT_NEAR(th, W * 400 * h, 1e-12) << "an imposed coordinate is its last input";
  gmp_close(&a), gmp_close(&g);

  // A free crank under its motor: gmp_reset against gmp_reset_coordinates.
  a = open("crank_motor.h5"), g = open("crank_motor.h5");
  ASSERT_TRUE(a && g);
  const double th0 = 0.1, thd0 = 5.0;
  ASSERT_EQ(gmp_reset(a, 0.0, th0, thd0, 123.0), GMP_OK) << "theta_ddot is not used";
  ASSERT_EQ(gmp_reset_coordinates(g, 0.0, &th0, &thd0, 1), GMP_OK) << gmp_error_message(g);
  for (int n = 0; n < 300; ++n) {
    ASSERT_EQ(gmp_step(a), GMP_OK) << gmp_error_message(a);
    ASSERT_EQ(gmp_step(g), GMP_OK) << gmp_error_message(g);
  }
  EXPECT_EQ(outputs(a), outputs(g));
  EXPECT_EQ(gmp_set_inputs(a, 0.0, 0.0, 0.0), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(a)).find("NAME_force"), std::string::npos)
      << gmp_error_message(a);
  gmp_close(&a), gmp_close(&g);

  // A failure in a wrapper names the call the host made, not the one inside; the state is kept.
  a = open("2eig.h5");
  ASSERT_TRUE(a);
  double lo = 0, hi = 0;
  ASSERT_EQ(gmp_theta_range(a, &lo, &hi), GMP_OK);
  EXPECT_EQ(gmp_reset(a, 0.0, hi + 1.0, 0.0, 0.0), GMP_ERR_RANGE);
  EXPECT_EQ(std::string(gmp_error_message(a)).rfind("gmp_reset: theta", 0), 0u)
      << gmp_error_message(a);
  ASSERT_EQ(gmp_reset(a, 0.0, lo, 0.0, 0.0), GMP_OK) << gmp_error_message(a);
  EXPECT_EQ(gmp_set_inputs(a, hi + 1.0, 0.0, 0.0), GMP_ERR_RANGE);
  EXPECT_EQ(std::string(gmp_error_message(a)).rfind("gmp_set_inputs: theta", 0), 0u)
      << gmp_error_message(a);
  EXPECT_EQ(gmp_reset(a, NAN, lo, 0.0, 0.0), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(a)).find("gmp_reset: t0 = nan"), std::string::npos)
      << gmp_error_message(a);
  EXPECT_EQ(gmp_time(a), 0.0) << "the failed calls kept the state";
  gmp_close(&a);

  // Several coordinates: the one-coordinate calls are refused by one rule, with what to call.
  a = open("arm.h5");
  ASSERT_TRUE(a);
  EXPECT_EQ(gmp_set_inputs(a, 0.0, 0.0, 0.0), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(a)).find("2 rigid coordinates: set each one's inputs"),
            std::string::npos)
      << gmp_error_message(a);
  gmp_close(&a);
}

TEST(RuntimeApi, AHostForceWithItsGradientIsTheForceElementInTheStep) {
  // Case M's motor, T = T_s (1 − θ̇/Ω0), computed by the host from θ̇_n and given with its gradient
  // (damping T_s/Ω0) on a database whose own motor has no torque: the step takes
  // T(θ̇_n) − (T_s/Ω0)(θ̇ − θ̇_n) = T(θ̇), the motor law itself, so the two runs are the same
  // equations (to Newton's tolerance). Without the gradient the torque lags a step: O(h) apart.
  char err[512];
  gmp_runtime *law = nullptr, *host = nullptr;
  ASSERT_EQ(gmp_open(db("crank_motor.h5").c_str(), GMP_INTERP_LINEAR, &law, err, sizeof err),
            GMP_OK)
      << err;
  ASSERT_EQ(gmp_open(db("crank_motor_off.h5").c_str(), GMP_INTERP_LINEAR, &host, err, sizeof err),
            GMP_OK)
      << err;
  const double Ts = 10.0, W0 = 150.0;
  EXPECT_EQ(gmp_set_force_gradient(host, 0, -1.0, 0.0), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_set_force_gradient(host, 1, 0.0, 0.0), GMP_ERR_ARGUMENT) << "one coordinate";
  auto run = [&](gmp_runtime* rt, bool by_host, int steps) {
    EXPECT_EQ(gmp_set_input(rt, 0, by_host ? Ts : 0.0), GMP_OK);
    EXPECT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK) << gmp_error_message(rt);
    double th = 0, thd = 0;
    for (int k = 0; k < steps; ++k) {
      gmp_get_coordinate(rt, &th, &thd);
      if (by_host) gmp_set_input(rt, 0, Ts * (1.0 - thd / W0));
      EXPECT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
    }
    gmp_get_coordinate(rt, &th, &thd);
    return std::pair<double, double>(th, thd);
  };
  const int steps = 4000;
  const auto [th_law, w_law] = run(law, false, steps);
  ASSERT_EQ(gmp_set_force_gradient(host, 0, 0.0, Ts / W0), GMP_OK) << gmp_error_message(host);
  const auto [th_host, w_host] = run(host, true, steps);
  ASSERT_EQ(gmp_set_force_gradient(host, 0, 0.0, 0.0), GMP_OK);
  const auto [th_explicit, w_explicit] = run(host, true, steps);
  std::printf("  host motor: phi1 %.12f (law) %.12f (host, gradient) %.12f (host, explicit)\n",
              th_law, th_host, th_explicit);
  EXPECT_GT(th_law, 1.0) << "the crank turns";
  EXPECT_NEAR(th_host, th_law, 1e-8 * th_law);
  EXPECT_NEAR(w_host, w_law, 1e-8 * w_law);
  EXPECT_GT(std::abs(th_explicit - th_law), 100 * std::abs(th_host - th_law))
      << "the gradient matters";
  gmp_close(&law);
  gmp_close(&host);
}

/// Runs the slider-crank C database for `steps` steps of h with its stored motion; returns output
/// `column` (w_mid by default).
std::vector<double> run_crank(gmp_runtime* rt, double h, long steps, bool fused, int column = 1) {
  const MechanismSpec spec = parse_mechanism(gmp_input_text(rt), "crank");
  const TimeFunction& m = spec.coordinates.at(0).motion;
  double f[3];
  m.evaluate(0.0, f);
  EXPECT_EQ(gmp_reset(rt, 0.0, f[0], f[1], f[2]), GMP_OK) << gmp_error_message(rt);
  std::vector<double> w{0.0}, y(gmp_n_outputs(rt));
  for (long k = 1; k <= steps; ++k) {
    m.evaluate(k * h, f);
    const gmp_status s = fused ? gmp_step_io(rt, f, 3, y.data(), y.size())
                               : (gmp_set_inputs(rt, f[0], f[1], f[2]), gmp_step(rt));
    EXPECT_EQ(s, GMP_OK) << gmp_error_message(rt);
    if (!fused) gmp_get_outputs(rt, y.data(), y.size());
    w.push_back(y[column]);
  }
  return w;
}

TEST(RuntimeApi, TheSimulatorChoosesItsStepAndCanFixItsIterations) {
  char err[512];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(db("crank_np2.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  const double h = gmp_step_size(rt);
  const long n = 7500;  // 0.15 s
  const std::vector<double> plain = run_crank(rt, h, n, false);
  // The fused call gives the same numbers; one Newton correction is exact for an imposed θ.
  EXPECT_EQ(run_crank(rt, h, n, true), plain);
  ASSERT_EQ(gmp_set_fixed_iterations(rt, 1), GMP_OK);
  EXPECT_EQ(run_crank(rt, h, n, true), plain);
  EXPECT_EQ(gmp_last_iterations(rt), 1);
  EXPECT_EQ(gmp_set_fixed_iterations(rt, -1), GMP_ERR_ARGUMENT);
  // Two corrections take the general path (dynamic sizes, per-quantity tables, an LU); the
  // default one, for nδ ≤ 4 and linear interpolation, the fixed-size kernel on the packed table
  // (runtime/simulator_fixed.cpp). The same equations: equal to round-off over the whole run.
  ASSERT_EQ(gmp_set_fixed_iterations(rt, 2), GMP_OK);
  const std::vector<double> general = run_crank(rt, h, n, true);
  double worst = 0, peak = 0;
  for (size_t k = 0; k < plain.size(); ++k)
    worst = std::max(worst, std::abs(general[k] - plain[k])),
    peak = std::max(peak, std::abs(plain[k]));
  std::printf(
      "  fixed-size kernel against the general step: max |w_mid difference| = %.2e of %.2e m\n",
      worst, peak);
  EXPECT_LT(worst, 1e-10 * peak);
  ASSERT_EQ(gmp_set_fixed_iterations(rt, 0), GMP_OK);
  // The drive torque (the θ equation's residual, from the packed table's values and slopes on the
  // fixed-size path) against the general path's.
  int torque = -1;
  for (int j = 0; j < gmp_n_outputs(rt); ++j)
    if (std::string(gmp_output_name(rt, j)) == "torque") torque = j;
  ASSERT_GE(torque, 0);
  const std::vector<double> tau = run_crank(rt, h, n, true, torque);
  ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 0), GMP_OK);
  const std::vector<double> tau_general = run_crank(rt, h, n, true, torque);
  ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 1), GMP_OK);
  double tau_worst = 0, tau_peak = 0;
  for (size_t k = 0; k < tau.size(); ++k)
    tau_worst = std::max(tau_worst, std::abs(tau[k] - tau_general[k])),
    tau_peak = std::max(tau_peak, std::abs(tau[k]));
  std::printf(
      "  fixed-size kernel against the general step: max |torque difference| = %.2e of %.2e N m\n",
      tau_worst, tau_peak);
  EXPECT_LT(tau_worst, 1e-10 * tau_peak);
  // Half the step: the reduced model against the full one at the same h/2 (an independent run),
  // as close as at h (w_mid 3.1e-3).
  EXPECT_EQ(gmp_set_integrator(rt, 0.0, 0.9), GMP_ERR_ARGUMENT);
  EXPECT_EQ(gmp_set_integrator(rt, h, 1.5), GMP_ERR_ARGUMENT);
  ASSERT_EQ(gmp_set_integrator(rt, h / 2, 0.9), GMP_OK);
  EXPECT_EQ(gmp_step(rt), GMP_ERR_STATE) << "the state is dropped: reset first";
  EXPECT_EQ(gmp_step_size(rt), h / 2);
  const std::vector<double> half = run_crank(rt, h / 2, 2 * n, true);
  const std::string fom = ::testing::TempDir() + "/crank_fom_half.csv";
  const Exec f =
      test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                        "/inputs/slider_crank.toml -o " + fom + " --set integrator.step=1e-5");
  ASSERT_EQ(f.code, 0) << f.output;
  const std::vector<double> ref = read_csv(fom)["w_mid"];
  ASSERT_EQ(ref.size(), half.size());
  std::printf("  slider-crank C at h/2: w_mid RMS error / RMS %.3e\n", relative_rms(half, ref));
  EXPECT_LT(relative_rms(half, ref), 1e-2);
  // A fused call with the wrong number of inputs, or a θ off a non-periodic grid, changes nothing.
  double in[3] = {0, 0, 0}, y[8] = {7, 7, 7, 7, 7, 7, 7, 7};
  EXPECT_EQ(gmp_step_io(rt, in, 2, y, 8), GMP_ERR_ARGUMENT);
  in[1] = NAN;
  EXPECT_EQ(gmp_step_io(rt, in, 3, y, 8), GMP_ERR_ARGUMENT);
  EXPECT_NE(std::string(gmp_error_message(rt)).find("phi1_dot = nan"), std::string::npos)
      << gmp_error_message(rt);
  EXPECT_EQ(y[0], 7.0);
  gmp_close(&rt);

  // A free coordinate: two fixed corrections are what the adaptive iteration takes on case M.
  ASSERT_EQ(gmp_open(db("crank_motor.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  std::vector<double> a(gmp_n_outputs(rt)), b(a.size());
  for (int fixed : {0, 2}) {
    ASSERT_EQ(gmp_set_fixed_iterations(rt, fixed), GMP_OK);
    ASSERT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK);
    const double force = 0.0;
    for (int k = 0; k < 2000; ++k)
      ASSERT_EQ(gmp_step_io(rt, &force, 1, (fixed ? b : a).data(), a.size()), GMP_OK);
    EXPECT_EQ(gmp_last_iterations(rt), 2);
  }
  EXPECT_EQ(a, b);
  gmp_close(&rt);
}

/// Case M's database from rest for `steps` steps of the fused call; every output of every step.
std::vector<std::vector<double>> run_motor(gmp_runtime* rt, long steps) {
  std::vector<std::vector<double>> y;
  EXPECT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, 0.0), GMP_OK) << gmp_error_message(rt);
  std::vector<double> out(gmp_n_outputs(rt));
  const double force = 0.0;
  for (long k = 0; k < steps; ++k) {
    EXPECT_EQ(gmp_step_io(rt, &force, 1, out.data(), out.size()), GMP_OK) << gmp_error_message(rt);
    y.push_back(out);
  }
  return y;
}

/// max_k |a_k[j] − b_k[j]| / max_k |b_k[j]| over the outputs j.
double worst_relative(const std::vector<std::vector<double>>& a,
                      const std::vector<std::vector<double>>& b) {
  double worst = 0;
  for (size_t j = 0; j < b.front().size(); ++j) {
    double diff = 0, peak = 0;
    for (size_t k = 0; k < b.size(); ++k)
      diff = std::max(diff, std::abs(a[k][j] - b[k][j])), peak = std::max(peak, std::abs(b[k][j]));
    if (peak > 0) worst = std::max(worst, diff / peak);
  }
  return worst;
}

TEST(RuntimeApi, TheFreeCoordinatesFixedSizeKernelIsTheGeneralPath) {
  // Case M (2 eigenmodes + 2 inertial modes, linear interpolation) over the whole run of 0.15 s:
  // the fixed-size kernel on the packed table against the general path (per-quantity tables,
  // dynamic sizes, an LU), every output (φ1, w_mid, x_B, φ̇1, torque): the same equations. With
  // the tangent prestress and with the modal one (K3 and K4 in the packed table).
  char err[512];
  gmp_runtime* rt = nullptr;
  const long n = 7500;
  for (const char* name : {"crank_motor.h5", "crank_motor_tangent.h5"}) {
    ASSERT_EQ(gmp_open(db(name).c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
    const auto fixed = run_motor(rt, n);
    ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 0), GMP_OK);
    const auto general = run_motor(rt, n);
    const double d = worst_relative(fixed, general);
    std::printf("  %s, fixed-size kernel against the general path: %.2e of each output's peak\n",
                name, d);
    EXPECT_LT(d, 1e-9) << name;
    EXPECT_GT(fixed.back()[0], 10.0) << "the motor turned the crank";
    gmp_close(&rt);
  }
  ASSERT_EQ(gmp_open(db("crank_motor.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  const auto fixed = run_motor(rt, n);
  // A bounded cost: one correction per step instead of the two that converge. Measured 2.6e-6 of
  // the outputs' peaks (2.1e-5 with the tangent prestress), far under the reduced model's own
  // error against the full one (w_mid 7.9e-3).
  ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 1), GMP_OK);
  ASSERT_EQ(gmp_set_fixed_iterations(rt, 1), GMP_OK);
  const double one = worst_relative(run_motor(rt, n), fixed);
  std::printf(
      "  case M, one Newton correction per step against converged steps: %.2e of the peak\n", one);
  EXPECT_LT(one, 1e-3);
  EXPECT_EQ(gmp_last_iterations(rt), 1);
  gmp_close(&rt);
}

TEST(RuntimeApi, TheImposedKernelCarriesTheModalPrestressAsTheGeneralPathDoes) {
  // Case C with the modal prestress (2 eigenmodes + 2 inertial, linear interpolation), 0.15 s:
  // the imposed coordinate's fixed-size kernel, whose Newton iterations take K3 and K4 from the
  // packed table, against the general path (linear_alpha_step on the per-quantity tables), on
  // w_mid and on the drive torque (the θ equation with ∂V/∂θ).
  char err[512];
  gmp_runtime* rt = nullptr;
  ASSERT_EQ(gmp_open(db("crank_modal.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK)
      << err;
  const double h = gmp_step_size(rt);
  const long n = 7500;
  int torque = -1;
  for (int j = 0; j < gmp_n_outputs(rt); ++j)
    if (std::string(gmp_output_name(rt, j)) == "torque") torque = j;
  ASSERT_GE(torque, 0);
  for (int column : {1, torque}) {
    ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 1), GMP_OK);
    const std::vector<double> fixed = run_crank(rt, h, n, true, column);
    const int iterations = gmp_last_iterations(rt);
    ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 0), GMP_OK);
    const std::vector<double> general = run_crank(rt, h, n, true, column);
    EXPECT_EQ(gmp_last_iterations(rt), iterations);
    double worst = 0, peak = 0;
    for (size_t k = 0; k < fixed.size(); ++k)
      worst = std::max(worst, std::abs(fixed[k] - general[k])),
      peak = std::max(peak, std::abs(general[k]));
    std::printf(
        "  case C, modal: kernel against the general path, output %d: %.2e of its peak %.3e\n",
        column, worst / peak, peak);
    EXPECT_LT(worst, 1e-9 * peak) << "output " << column;
  }
  // Iterated (the elastic force is nonlinear in δ), and with one correction per step: measured
  // 4e-12 of the peak, since the step's nonlinearity is that small against the linear part here.
  ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 1), GMP_OK);
  const std::vector<double> converged = run_crank(rt, h, n, true);
  ASSERT_EQ(gmp_set_fixed_iterations(rt, 1), GMP_OK);
  const std::vector<double> one = run_crank(rt, h, n, true);
  EXPECT_EQ(gmp_last_iterations(rt), 1);
  double worst = 0, peak = 0;
  for (size_t k = 0; k < one.size(); ++k)
    worst = std::max(worst, std::abs(one[k] - converged[k])),
    peak = std::max(peak, std::abs(converged[k]));
  std::printf(
      "  case C, modal: one correction per step against converged steps: %.2e of the peak\n",
      worst / peak);
  EXPECT_LT(worst, 1e-9 * peak);
  EXPECT_GT(worst, 0.0) << "one correction does not solve the nonlinear step exactly";
  gmp_close(&rt);
}

TEST(RuntimeApi, TheFixedSizeKernelsCarryTheLoadsAsTheGeneralPathDoes) {
  // The loaded crank (imposed: gravity and the push; and with the loads' prestress stiffness) and
  // the loaded motor (free: the piston), every input set by name, every output of 4000 steps: the
  // fixed-size kernels against the general path.
  for (const char* name : {"crank_loaded.h5", "crank_loaded_stiff.h5", "motor_loaded.h5"}) {
    char err[512];
    gmp_runtime* rt = nullptr;
    ASSERT_EQ(gmp_open(db(name).c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
    const bool imposed = gmp_coordinate_imposed(rt) != 0;
    const int ni = gmp_n_inputs(rt), load = gmp_input_index(rt, imposed ? "push" : "piston");
    ASSERT_GE(load, 0);
    const double h = gmp_step_size(rt), alpha = 3000.0;  // imposed: θ = α t² / 2 from rest
    auto run_all = [&]() {
      std::vector<std::vector<double>> y;
      // The amplitude is held until changed, and the initial accelerations use it: 0 at t = 0.
      EXPECT_EQ(gmp_set_input(rt, load, 0.0), GMP_OK);
      EXPECT_EQ(gmp_reset(rt, 0.0, 0.0, 0.0, imposed ? alpha : 0.0), GMP_OK)
          << gmp_error_message(rt);
      std::vector<double> in(ni, 0.0), out(gmp_n_outputs(rt));
      for (long k = 1; k <= 4000; ++k) {
        const double t = k * h;
        if (imposed) in[0] = 0.5 * alpha * t * t, in[1] = alpha * t, in[2] = alpha;
        in[load] = std::min(1.0, t / 0.02);
        EXPECT_EQ(gmp_step_io(rt, in.data(), in.size(), out.data(), out.size()), GMP_OK)
            << gmp_error_message(rt);
        y.push_back(out);
      }
      return y;
    };
    const auto fixed = run_all();
    ASSERT_EQ(gmp_use_fixed_size_kernels(rt, 0), GMP_OK);
    const auto general = run_all();
    const double d = worst_relative(fixed, general);
    std::printf("  %s, fixed-size kernels against the general path: %.2e of each output's peak\n",
                name, d);
    EXPECT_LT(d, 1e-9) << name;
    if (std::string(name) == "crank_loaded_stiff.h5") {  // the stiffness acts: the outputs move
      gmp_runtime* plain = nullptr;
      ASSERT_EQ(gmp_open(db("crank_loaded.h5").c_str(), GMP_INTERP_LINEAR, &plain, err, sizeof err),
                GMP_OK)
          << err;
      std::swap(rt, plain);
      const auto unstiffened = run_all();
      std::swap(rt, plain);
      gmp_close(&plain);
      const double moved = worst_relative(unstiffened, general);
      std::printf(
          "  the loads' prestress stiffness moves the crank's outputs by %.2e of their peak\n",
          moved);
      EXPECT_GT(moved, 1e-6);
    }
    gmp_close(&rt);
  }
  // A free coordinate with the loads' stiffness is refused at open, with what is missing.
  char err[512];
  gmp_runtime* rt = nullptr;
  EXPECT_EQ(gmp_open(db("motor_loaded_stiff.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err),
            GMP_ERR_FORMAT);
  EXPECT_NE(std::string(err).find("load stiffening (/loads/K) with a free coordinate"),
            std::string::npos)
      << err;
}

TEST(GmpSim, SetChangesTheScenarioButNotWhatTheDatabaseHolds) {
  const std::string out = ::testing::TempDir() + "/rom_set.csv";
  std::remove(out.c_str());
  const Exec refused =
      run(db("1eig_1static.h5") + " -o " + out + " --t-end 0.01 --set bodies.beam.elements=3");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(
      refused.output.find(
          "--set bodies.beam.elements=3: not a key of the scenario; it takes integrator.step"),
      std::string::npos)
      << refused.output;
  EXPECT_FALSE(std::ifstream(out).good());
  // Twice the load: the reduced model is linear in it from rest.
  const Exec e = run(db("1eig_1static.h5") + " -o " + out +
                     " --t-end 0.01 --set loads[0].history.amplitude=2.0");
  ASSERT_EQ(e.code, 0) << e.output;
  const std::vector<double> once = test::run_rom(db("1eig_1static.h5"), GMP_INTERP_LINEAR, 0.01);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  size_t k = 0;
  double worst = 0.0, peak = 0.0;
  while (std::getline(f, line) && k < once.size()) {
    const double w = std::stod(line.substr(line.find(',') + 1));
    worst = std::max(worst, std::abs(w - 2.0 * once[k]));
    peak = std::max(peak, std::abs(once[k]));
    ++k;
  }
  EXPECT_EQ(k, once.size());
  EXPECT_LT(worst, 1e-9 * peak);
}

}  // namespace
}  // namespace gmp

namespace gmp {
namespace {

TEST(GmpSim, TheTwoLinkArmReducedAgainstItsFullModel) {
  // Case P of docs/cases.md: both joints imposed, theta1 invariant (3 samples)
  // on theta2's grid, 2 eigenmodes and the 4 inertial static modes, with the inertial prestress's
  // stress part, gravity's prestress (load stiffening) and second-order outputs. Measured against
  // gmp-fom: tip_dx 6.1 %, tip_dy 3.8 % RMS; the payload's position 0.96 % and 0.40 %. What is left
  // is the full model's geometric nonlinearity (links bent by 0.2 m at 1 m): a gentle move, below,
  // is at 0.06 % (docs/theory.md, "Several rigid coordinates").
  auto [r, q] = reduced_and_full("arm.h5", "two_link_arm");
  ASSERT_FALSE(q.empty());
  const double dx = relative_rms(r["tip_dx"], q["tip_dx"]),
               dy = relative_rms(r["tip_dy"], q["tip_dy"]);
  const double x = relative_rms(r["tip_x"], q["tip_x"]), y = relative_rms(r["tip_y"], q["tip_y"]);
  std::printf(
      "  arm, case P: tip_dx %.3e, tip_dy %.3e, tip_x %.3e, tip_y %.3e (RMS error / RMS of the "
      "full model)\n",
      dx, dy, x, y);
  EXPECT_LT(dx, 0.08);
  EXPECT_LT(dy, 0.05);
  EXPECT_LT(x, 0.015);
  EXPECT_LT(y, 0.006);
  EXPECT_LT(relative_rms(r["theta2"], q["theta2"]), 1e-12)
      << "the imposed motion, as the full model's";
  // The drive torques, each θ equation's residual at the state (tensor_simulator_free.cpp):
  // measured 5.2 % and 10.2 % (torque2 at the final pose is all flexible: link 2 stands up, and
  // its torque is link 1's sag tilting it); with links 1000 times stiffer 0.18 % and 0.26 % (the
  // stiff links' ringing, which the torque carries and 6 modes do not all span).
  const double t1 = relative_rms(r["torque1"], q["torque1"]),
               t2 = relative_rms(r["torque2"], q["torque2"]);
  const std::string stiff =
      " --set bodies.link1.youngs_modulus=7e13 --set bodies.link2.youngs_modulus=7e13";
  const std::string tag = ::testing::TempDir() + "/arm_stiff_torques";
  const Exec es = run(db("arm_stiff.h5") + " -o " + tag + "_rom.csv");
  const Exec fs = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                                    "/inputs/two_link_arm.toml -o " + tag + "_fom.csv" + stiff);
  ASSERT_EQ(es.code, 0) << es.output;
  ASSERT_EQ(fs.code, 0) << fs.output;
  Csv rs = read_csv(tag + "_rom.csv"), qs = read_csv(tag + "_fom.csv");
  const double s1 = relative_rms(rs["torque1"], qs["torque1"]),
               s2 = relative_rms(rs["torque2"], qs["torque2"]);
  std::printf("  arm, case P drive torques: %.3e, %.3e; with stiff links %.3e, %.3e\n", t1, t2, s1,
              s2);
  EXPECT_LT(t1, 0.07);
  EXPECT_LT(t2, 0.13);
  EXPECT_LT(s1, 5e-3);
  EXPECT_LT(s2, 5e-3);
  // The full (theta1, theta2) grid, 32 x 33 points: the same results up to its interpolation in
  // theta1, which the invariant database does not need (measured 3.1e-3 of each other).
  auto [r2, q2] = reduced_and_full("arm_2d.h5", "two_link_arm");
  ASSERT_FALSE(q2.empty());
  const double grid_dx = relative_rms(r2["tip_dx"], r["tip_dx"]);
  std::printf("  arm, the full grid against the invariant one: tip_dx %.3e\n", grid_dx);
  EXPECT_LT(grid_dx, 1e-2);

  // A gentle move (0.2 rad in 2 s): the links deflect by 2 cm under gravity, and the reduced model
  // follows the full one to 6e-4 with gravity's prestress; without it, to 15 % (the hanging links'
  // tension stiffens them: a model linear about the undeformed configuration misses it).
  const std::string set =
      " --set coordinates.theta1.motion.amplitude=0.2 --set coordinates.theta2.motion.amplitude=0.2"
      " --set coordinates.theta1.motion.duration=2.0 --set coordinates.theta2.motion.duration=2.0";
  const std::string dir = ::testing::TempDir();
  const Exec f =
      test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                        "/inputs/two_link_arm.toml -o " + dir + "/arm_gentle_fom.csv" + set);
  ASSERT_EQ(f.code, 0) << f.output;
  const Csv full = read_csv(dir + "/arm_gentle_fom.csv");
  double gentle[2];
  for (int k = 0; k < 2; ++k) {
    const std::string out = dir + "/arm_gentle_rom" + std::to_string(k) + ".csv";
    const Exec e = run(db(k == 0 ? "arm.h5" : "arm_unloaded.h5") + " -o " + out + set);
    ASSERT_EQ(e.code, 0) << e.output;
    gentle[k] = relative_rms(read_csv(out)["tip_dx"], full.at("tip_dx"));
  }
  std::printf("  arm, gentle move: tip_dx %.3e with gravity's prestress, %.3e without\n", gentle[0],
              gentle[1]);
  EXPECT_LT(gentle[0], 2e-3);
  EXPECT_GT(gentle[1], 0.05);
}

/// The two-link arm's joint angles and the payload's deviation, reduced r against full q.
struct ArmErrors {
  double t1, t2, dx, dy;
  ArmErrors(Csv& r, Csv& q, const char* what)
      : t1(relative_rms(r["theta1"], q["theta1"])),
        t2(relative_rms(r["theta2"], q["theta2"])),
        dx(relative_rms(r["tip_dx"], q["tip_dx"])),
        dy(relative_rms(r["tip_dy"], q["tip_dy"])) {
    std::printf("  arm, %s: theta1 %.3e, theta2 %.3e, tip_dx %.3e, tip_dy %.3e\n", what, t1, t2, dx,
                dy);
  }
};

TEST(GmpSim, TheTwoLinkArmWithFreeJointsReducedAgainstItsFullModel) {
  // Case S of docs/cases.md: both joints free, each driven by its PD servo inside
  // the step. The θ equations (tensor_simulator_free.cpp) against gmp-fom's DAE, first with links
  // 1000 times stiffer, where the reduced model is the rigid arm's equations and must agree with
  // the full one (measured theta1 1.3e-5, theta2 4.6e-6, tip_x 1.4e-4 RMS relative).
  const std::string stiff =
      " --set bodies.link1.youngs_modulus=7e13 --set bodies.link2.youngs_modulus=7e13";
  const std::string dir = ::testing::TempDir() + "/free_arm_";
  // The database holds the model (gmp-sim takes the motion's --set only): the full model's links.
  auto pair = [&](const std::string& database, const std::string& set, const std::string& tag,
                  const std::string& model = "") {
    const Exec e = run(db(database) + " -o " + dir + tag + "_rom.csv" + set);
    const Exec f = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                                     "/inputs/two_link_arm_servo.toml -o " + dir + tag +
                                     "_fom.csv" + set + model);
    EXPECT_EQ(e.code, 0) << e.output;
    EXPECT_EQ(f.code, 0) << f.output;
    return std::pair<Csv, Csv>(read_csv(dir + tag + "_rom.csv"), read_csv(dir + tag + "_fom.csv"));
  };
  {
    auto [r, q] = pair("arm_servo_stiff.h5", "", "stiff", stiff);
    ASSERT_FALSE(q.empty());
    const double t1 = relative_rms(r["theta1"], q["theta1"]),
                 t2 = relative_rms(r["theta2"], q["theta2"]);
    const double dx = relative_rms(r["tip_x"], q["tip_x"]);
    std::printf("  arm, case S with stiff links: theta1 %.3e, theta2 %.3e, tip_x %.3e\n", t1, t2,
                dx);
    EXPECT_LT(t1, 1e-4);
    EXPECT_LT(t2, 1e-4);
    EXPECT_LT(dx, 5e-4);
  }
  // The case itself, links bent by up to 0.18 m on a 1 m arm, with the inertial prestress's rate
  // part (a free joint's θ̈ Kg1 is left out: it made the equations unstable): measured theta1
  // 0.37 %, theta2 0.16 %, tip_dx 9.7 %, tip_dy 7.0 %; without the inertial prestress (and outputs
  // linear in δ) 1.7 %, 0.42 %, 19 %, 31 %. What is left is the full model's geometric
  // nonlinearity, as in case P (docs/validation.md, "Several free coordinates").
  {
    auto [r, q] = pair("arm_servo.h5", "", "case");
    ASSERT_FALSE(q.empty());
    const ArmErrors e(r, q, "case S");
    const Exec plain = run(db("arm_servo_plain.h5") + " -o " + dir + "plain_rom.csv");
    ASSERT_EQ(plain.code, 0) << plain.output;
    Csv p = read_csv(dir + "plain_rom.csv");
    const ArmErrors without(p, q, "case S without the inertial prestress");
    EXPECT_LT(e.t1, 0.006);
    EXPECT_LT(e.t2, 0.003);
    EXPECT_LT(e.dx, 0.12);
    EXPECT_LT(e.dy, 0.09);
    EXPECT_GT(without.dx, 1.5 * e.dx) << "the rate prestress matters";
  }
  // A gentle move (0.2 rad in 2 s): measured theta1 1.5e-6, theta2 1.4e-5, tip_dx 5.2e-4, tip_dy 7.0e-4.
  {
    const std::string gentle =
        " --set coordinates.theta1.motion.amplitude=0.2 --set "
        "coordinates.theta2.motion.amplitude=0.2"
        " --set coordinates.theta1.motion.duration=2.0 --set "
        "coordinates.theta2.motion.duration=2.0";
    auto [r, q] = pair("arm_servo.h5", gentle, "gentle");
    ASSERT_FALSE(q.empty());
    const ArmErrors e(r, q, "case S gentle");
    EXPECT_LT(e.t1, 1e-4);
    EXPECT_LT(e.t2, 1e-4);
    EXPECT_LT(e.dx, 2e-3);
    EXPECT_LT(e.dy, 3e-3);
  }
}

TEST(GmpSim, AnImposedJointAmongFreeOnes) {
  // tests/runtime/arm_mixed.toml: the shoulder imposed (case P's profile), the elbow free on its
  // servo. Newton takes the free θ2 and δ, the imposed θ1 keeps its inputs (its row the identity).
  // Measured against gmp-fom: theta1 2.9e-16 (the imposed motion), theta2 1.3e-3, tip_dx 6.5 %,
  // tip_dy 4.4 % (between case P's 6.1 / 3.8 % and case S's 9.7 / 7.0 %).
  auto [r, q] =
      reduced_and_full("arm_mixed.h5", "arm_mixed", std::string(GMP_SOURCE_DIR) + "/tests/runtime");
  ASSERT_FALSE(q.empty());
  const ArmErrors e(r, q, "theta1 imposed and theta2 free");
  EXPECT_LT(e.t1, 1e-12);
  EXPECT_LT(e.t2, 3e-3);
  EXPECT_LT(e.dx, 0.08);
  EXPECT_LT(e.dy, 0.06);
}

TEST(GmpSim, AHostServoThroughTheCInterfaceAgainstTheServoInTheStep) {
  // runtime/examples/host_servo.c computes each joint's PD torque from the runtime's θ and θ̇ and
  // gives it, with its gradient, as NAME_force; the database's own gains are 0. It must follow the
  // servo that the step evaluates itself (the reference at t_n against t_{n+1}: measured 2.0e-4 and
  // 1.1e-4 on the angles, 7.2e-4 on tip_dx, RMS relative).
  const std::string dir = ::testing::TempDir() + "/host_servo_";
  const Exec h = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-host-servo " +
                                   db("arm_servo_host.h5") + " " + dir + "host.csv");
  ASSERT_EQ(h.code, 0) << h.output;
  const Exec e = run(db("arm_servo.h5") + " -o " + dir + "step.csv");
  ASSERT_EQ(e.code, 0) << e.output;
  Csv host = read_csv(dir + "host.csv"), step = read_csv(dir + "step.csv");
  ASSERT_EQ(host["t"].size(), step["t"].size());
  for (const char* c : {"theta1", "theta2", "tip_dx", "tip_dy"}) {
    const double rel = relative_rms(host[c], step[c]);
    std::printf("  host servo against the step's: %-6s %.3e\n", c, rel);
    EXPECT_LT(rel, std::string(c).rfind("theta", 0) == 0 ? 1e-3 : 3e-3) << c;
  }
  // A wrong database (an imposed coordinate) is refused with a message.
  const Exec wrong = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-host-servo " +
                                       db("arm.h5") + " " + dir + "x.csv");
  EXPECT_NE(wrong.code, 0);
  EXPECT_NE(wrong.output.find("theta1_force"), std::string::npos) << wrong.output;
}

TEST(GmpSim, AFreeArmWithoutLoadsOrDampingKeepsItsEnergy) {
  // tests/runtime/free_arm_energy.toml: the arm without gravity, each joint on an undamped spring,
  // released from rest; ρ∞ = 1. Its energy T + V is a first integral: gmp-fom keeps it to 9.3e-7,
  // the reduced model with cubic interpolation to 3.4e-4 over 1 s (what is left: the interpolated
  // tables' slopes against the interpolated stored derivatives, dm0 and the identities of the θ
  // equations; linear interpolation 5.3e-3). The test fails if a term of the θ equations is missing
  // or has its factor wrong (measured: Γ's ½ as 0.4 drifts by 4.5, the m1 slope left out by 6.3e-3).
  const std::string dir = ::testing::TempDir() + "/free_arm_energy_";
  auto drift = [](const std::vector<double>& E) {
    double worst = 0.0;
    for (double e : E) worst = std::max(worst, std::abs(e - E[0]));
    return worst / E[0];
  };
  const Exec e = run(db("free_arm_energy.h5") + " -o " + dir + "rom.csv --interp cubic");
  ASSERT_EQ(e.code, 0) << e.output;
  const Exec f = test::run_command(std::string(GMP_BIN_DIR) + "/gmp-fom " + GMP_SOURCE_DIR +
                                   "/tests/runtime/free_arm_energy.toml -o " + dir + "fom.csv");
  ASSERT_EQ(f.code, 0) << f.output;
  Csv r = read_csv(dir + "rom.csv"), q = read_csv(dir + "fom.csv");
  ASSERT_FALSE(r["energy"].empty());
  double swing = 0.0;
  for (double t : r["theta2"]) swing = std::max(swing, std::abs(t));
  const double reduced = drift(r["energy"]), full = drift(q["energy"]);
  std::printf(
      "  free arm: energy %.4e J (reduced) %.4e J (full); drift %.2e reduced, %.2e full; theta2 "
      "swings %.3f rad\n",
      r["energy"][0], q["energy"][0], reduced, full, swing);
  EXPECT_GT(swing, 0.2) << "the arm moves";
  EXPECT_NEAR(r["energy"][0], q["energy"][0], 1e-9 * q["energy"][0])
      << "the springs' energy at the start";
  EXPECT_LT(reduced, 1e-3);
}

TEST(RuntimeApi, SeveralCoordinatesByNameAndTheInvariantOneAgainstTheFullGrid) {
  char err[512];
  gmp_runtime *a = nullptr, *g = nullptr;
  ASSERT_EQ(gmp_open(db("arm.h5").c_str(), GMP_INTERP_LINEAR, &a, err, sizeof err), GMP_OK) << err;
  ASSERT_EQ(gmp_open(db("arm_2d.h5").c_str(), GMP_INTERP_LINEAR, &g, err, sizeof err), GMP_OK)
      << err;
  EXPECT_EQ(gmp_n_coordinates(a), 2);
  EXPECT_STREQ(gmp_coordinate_name_at(a, 1), "theta2");
  EXPECT_STREQ(gmp_coordinate_name_at(a, 2), "");
  EXPECT_EQ(gmp_n_inputs(a), 6);
  EXPECT_EQ(gmp_input_index(a, "theta2_ddot"), 5);
  double lo = 0, hi = 0;
  ASSERT_EQ(gmp_coordinate_range_at(a, 0, &lo, &hi), GMP_OK);
  EXPECT_TRUE(std::isinf(lo) && std::isinf(hi)) << "an invariant coordinate covers every angle";
  ASSERT_EQ(gmp_coordinate_range_at(g, 0, &lo, &hi), GMP_OK);
  EXPECT_NEAR(lo, -M_PI, 1e-15);
  EXPECT_NEAR(hi, M_PI, 1e-14);
  // One coordinate's calls are refused with a message; a step before every input is set too.
  EXPECT_EQ(gmp_reset(a, 0.0, 0.0, 0.0, 0.0), GMP_ERR_STATE);
  EXPECT_NE(std::string(gmp_error_message(a)).find("gmp_reset_inputs"), std::string::npos)
      << gmp_error_message(a);
  EXPECT_EQ(gmp_reset_inputs(a, 0.0), GMP_ERR_STATE);

  // Held still under gravity at a point of the full grid, the two databases give the same motion
  // (no interpolation at a grid point, and the invariant one is exact in theta1); between the full
  // grid's points of theta1 they differ by its interpolation error.
  auto hold = [](gmp_runtime* rt, double t1, double t2) {
    const double in[6] = {t1, 0.0, 0.0, t2, 0.0, 0.0};
    for (int k = 0; k < 6; ++k) EXPECT_EQ(gmp_set_input(rt, k, in[k]), GMP_OK);
    EXPECT_EQ(gmp_reset_inputs(rt, 0.0), GMP_OK) << gmp_error_message(rt);
    std::vector<double> y(gmp_n_outputs(rt)), dx;
    int tip_dx = 0;
    while (std::string(gmp_output_name(rt, tip_dx)) != "tip_dx") ++tip_dx;
    for (int s = 0; s < 2000; ++s) {
      for (int k = 0; k < 6; ++k) gmp_set_input(rt, k, in[k]);
      EXPECT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
      gmp_get_outputs(rt, y.data(), y.size());
      dx.push_back(y[tip_dx]);
    }
    double th[2], thd[2];
    EXPECT_EQ(gmp_get_coordinates(rt, th, thd, 2), GMP_OK);
    EXPECT_EQ(th[1], t2);
    return dx;
  };
  const double node1 = -M_PI + 2 * M_PI * 5 / 32, node2 = -0.3 + (M_PI / 2 + 0.6) * 12 / 32;
  const double at_node = relative_rms(hold(a, node1, node2), hold(g, node1, node2));
  const double between =
      relative_rms(hold(a, node1 + M_PI / 32, node2), hold(g, node1 + M_PI / 32, node2));
  std::printf(
      "  held under gravity: the invariant database against the full grid %.2e at a grid point, "
      "%.2e between\n",
      at_node, between);
  EXPECT_LT(at_node, 1e-6);
  EXPECT_GT(between, 10 * at_node);
  gmp_close(&a);
  gmp_close(&g);
}

}  // namespace
}  // namespace gmp
