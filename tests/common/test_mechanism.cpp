// The mechanism model (common/mechanism/): its analytic derivatives against finite differences of
// its own functions, and its parts against closed forms.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error.hpp"
#include "common/mechanism/mechanism.hpp"
#include "common/mechanism/mechanism_input.hpp"

namespace gmp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string input(const std::string& name) {
  return std::string(GMP_SOURCE_DIR) + "/inputs/" + name;
}

std::string toml_text(const std::string& name) {
  std::ifstream f(input(name));
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

/// A perturbed state near the initial one: every DOF moved by up to `size`.
VectorXd perturbed(const Mechanism& m, double size, unsigned seed) {
  VectorXd q0, v0;
  m.initial_state(q0, v0);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-size, size);
  for (int i = 0; i < q0.size(); ++i) q0(i) += u(gen);
  return q0;
}

/// Central differences of a vector function, column by column.
template <class F>
MatrixXd fd_jacobian(F f, const VectorXd& x, int rows, double h = 1e-6) {
  MatrixXd J(rows, x.size());
  for (int j = 0; j < x.size(); ++j) {
    VectorXd xp = x, xm = x, fp, fm;
    xp(j) += h, xm(j) -= h;
    f(xp, fp), f(xm, fm);
    J.col(j) = (fp - fm) / (2 * h);
  }
  return J;
}

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

/// Every derivative the solver uses, at a perturbed state, against central differences.
void check_derivatives(const MechanismSpec& spec, double t) {
  SCOPED_TRACE(spec.path);
  const Mechanism m(spec);
  const int n = m.n_dof(), c = m.n_constraints();
  const VectorXd q = perturbed(m, 1e-3, 7), v = perturbed(m, 1.0, 8) - perturbed(m, 0.0, 8);
  // Stiffness.
  Model::Sparse K;
  m.stiffness(q, K);
  const MatrixXd Kfd =
      fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.internal_force(x, f); }, q, n);
  EXPECT_LT(rel_error(MatrixXd(K), Kfd), 1e-6) << "stiffness";
  // Constraint Jacobian.
  Model::Sparse B;
  m.constraint_jacobian(t, q, B);
  const MatrixXd Bfd =
      fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.constraints(t, x, f); }, q, c);
  EXPECT_LT(rel_error(MatrixXd(B), Bfd), 1e-7) << "constraint Jacobian";
  // Constraint Hessian: ∂(Bᵀλ)/∂q.
  const VectorXd lambda = VectorXd::LinSpaced(c, 0.3, 1.7);
  Model::Sparse S(n, n);
  m.add_constraint_hessian(t, q, lambda, S);
  const MatrixXd Hfd = fd_jacobian(
      [&](const VectorXd& x, VectorXd& f) {
        Model::Sparse Bx;
        m.constraint_jacobian(t, x, Bx);
        f = Bx.transpose() * lambda;
      },
      q, n);
  EXPECT_LT(rel_error(MatrixXd(S), Hfd), 1e-6) << "constraint Hessian";
  // Acceleration terms: d²Φ/dt² − B q̈ = vᵀ Φ,qq v + Φ,tt along q + v τ, t + τ, at q̈ = 0.
  VectorXd cterm, phi_t;
  m.constraint_acceleration_terms(t, q, v, cterm);
  m.constraint_rate(t, q, phi_t);
  const double h = 1e-4;
  VectorXd pp, p0, pm;
  m.constraints(t + h, q + h * v, pp);
  m.constraints(t, q, p0);
  m.constraints(t - h, q - h * v, pm);
  EXPECT_LT(rel_error(cterm, (pp - 2 * p0 + pm) / (h * h)), 1e-5) << "acceleration terms";
  VectorXd pt1, pt0;
  m.constraints(t + 1e-6, q, pt1);
  m.constraints(t - 1e-6, q, pt0);
  EXPECT_LT(rel_error(phi_t, (pt1 - pt0) / 2e-6), 1e-7) << "constraint rate";
  // Applied forces.
  Model::Sparse Kq, Cv;
  m.applied_force_tangent(t, q, v, Kq, Cv);
  const MatrixXd Kqfd =
      fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.applied_force(t, x, v, f); }, q, n);
  const MatrixXd Cvfd =
      fd_jacobian([&](const VectorXd& x, VectorXd& f) { m.applied_force(t, q, x, f); }, v, n);
  EXPECT_LT(rel_error(MatrixXd(Kq), -Kqfd), 1e-7) << "applied force, -dQ/dq";
  EXPECT_LT(rel_error(MatrixXd(Cv), -Cvfd), 1e-7) << "applied force, -dQ/dv";
  // Each external load's turn with the configuration along v (the static modes' sensitivities).
  for (int k = 0; k < static_cast<int>(m.load_info().size()); ++k) {
    VectorXd df, fp, fm;
    m.load_force_derivative(k, q, v, df);
    m.load_force(k, q + 1e-6 * v, fp);
    m.load_force(k, q - 1e-6 * v, fm);
    EXPECT_LT(rel_error(df, (fp - fm) / 2e-6), 1e-7)
        << "load " << m.load_info()[k].name << ", df/dq v";
  }
}

TEST(Mechanism, AnalyticDerivativesMatchFiniteDifferences) {
  for (const char* f : {"slider_crank.toml", "slider_crank_motor.toml", "spin_up.toml",
                        "two_link_arm.toml", "two_link_arm_servo.toml"})
    check_derivatives(read_mechanism(input(f)), 0.03);
}

TEST(Mechanism, EveryJointFrameAndLoadKindHasExactDerivatives) {
  // Not in any case file: a prismatic joint guided by a rotating rigid body, a weld between a rigid
  // body and a beam, sliding joints on an ANCF beam (guided by another beam's end) and on a linear
  // beam, a rigid coordinate between two beams, a point mass on a beam's inner point, forces on
  // offset points, moments on a rigid body and a beam, a motor, a servo, a spring-damper on a
  // coordinate and two between points (one on a rigid body's offset point, one on a beam).
  const std::string text = R"(
[model]
gravity = [0.3, -9.81]
[ground]
points = { P = [0.0, 1.0], G = [0.4, 2.0] }
[bodies.arm]
type = "rigid"
mass = 1.5
inertia = 0.02
centre = [0.1, 1.0]
angle = 0.0
points = { pivot = [-0.1, 0.0], tip = [0.3, 0.0] }
[bodies.slider]
type = "rigid"
mass = 0.4
inertia = 0.001
centre = [0.25, 1.0]
angle = 0.0
[bodies.flex]
type = "beam"
length = 0.6
elements = 3
youngs_modulus = 7e10
density = 2700.0
area = 1e-4
inertia = 1e-9
start = [0.4, 1.0]
angle = 0.0
[bodies.flex2]
type = "beam"
length = 0.5
elements = 2
youngs_modulus = 7e10
density = 2700.0
area = 1e-4
inertia = 1e-9
start = [1.0, 1.0]
angle = 3.141592653589793
[bodies.lin]
type = "beam"
formulation = "linear"
length = 1.0
elements = 4
youngs_modulus = 2e11
density = 7800.0
area = 1e-4
inertia = 1e-9
start = [0.0, 2.0]
angle = 0.0
[bodies.bob]
type = "point_mass"
mass = 0.3
position = [0.75, 1.0]
[joints.pivot]
type = "revolute"
a = "ground.P"
b = "arm.pivot"
[joints.track]
type = "prismatic"
a = "arm"
b = "slider"
axis = 0.0
[joints.clamp]
type = "weld"
a = "arm.tip"
b = "flex.start"
[joints.knee]
type = "revolute"
a = "flex.end"
b = "flex2.start"
[joints.ring]
type = "sliding"
a = "flex2.end"
b = "flex"
axis = 3.141592653589793
[joints.bob]
type = "revolute"
a = "flex2@0.25"
b = "bob"
[joints.guide]
type = "sliding"
a = "ground.G"
b = "lin"
axis = 0.0
[coordinates.phi]
joint = "pivot"
drive = "free"
motor = { stall_torque = 2.0, no_load_speed = 10.0 }
spring_damper = { stiffness = 5.0, damping = 0.1, rest = 0.2 }
[coordinates.x]
joint = "track"
drive = "free"
motion = { kind = "harmonic", amplitude = 0.05, frequency = 2.0 }
servo = { kp = 100.0, kd = 2.0 }
[coordinates.knee]
joint = "knee"
drive = "imposed"
motion = { kind = "smoothed_step", amplitude = 0.1, duration = 0.5 }
[coordinates.s]
joint = "ring"
drive = "free"
[coordinates.g]
joint = "guide"
drive = "imposed"
motion = { kind = "rest_to_rest", amplitude = 0.1, duration = 0.3 }
[[loads]]
type = "force"
frame = "arm.tip"
force = [1.0, 2.0]
history = { kind = "harmonic", initial = 1.0, amplitude = 0.5, frequency = 1.0 }
[[loads]]
type = "moment"
frame = "flex@0.35"
moment = 0.7
[[loads]]
type = "moment"
frame = "slider"
moment = -0.2
[[loads]]
type = "force"
frame = "lin.end"
force = [0.0, 3.0]
[force_elements.strut]
type = "spring_damper"
a = "ground.G"
b = "arm.tip"
stiffness = 300.0
damping = 4.0
rest_length = 0.9
[force_elements.tendon]
type = "spring_damper"
a = "flex@0.2"
b = "bob"
stiffness = 50.0
damping = 0.5
[[outputs]]
name = "phi"
kind = "coordinate"
coordinate = "phi"
[integrator]
rho_inf = 0.9
step = 1e-4
t_end = 0.1
)";
  const MechanismSpec spec = parse_mechanism(text, "all_kinds.toml");
  check_derivatives(spec, 0.21);
}

/// The message of the InputError that reading `file` with `sets` raises ("" if none).
std::string input_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_mechanism(text, "m.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MechanismInput, SetChangesAValueAndRefusesUnknownKeys) {
  const MechanismSpec s = read_mechanism(input("slider_crank.toml"),
                                         {"bodies.rod.elements=16", "integrator.step=1e-5"});
  EXPECT_EQ(s.bodies[1].section.elements, 16);
  EXPECT_EQ(s.integrator.step, 1e-5);
  const std::string text = toml_text("slider_crank.toml");
  EXPECT_NE(input_error(text, {"bodies.rod.elemnts=16"})
                .find("--set bodies.rod.elemnts=16: m.toml has no key bodies.rod.elemnts"),
            std::string::npos);
  EXPECT_NE(input_error(text, {"bodies.rod.elements=0"})
                .find("--set bodies.rod.elements=0: bodies.rod.elements: must be an integer in [1, "
                      "10000000], got 0"),
            std::string::npos)
      << input_error(text, {"bodies.rod.elements=0"});
  EXPECT_NE(input_error(text, {"bodies.rod.elements"}).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(input_error(text, {"bodies.rod=3"}).find("is a section"), std::string::npos);
  // The modal prestress needs the inertial static modes, whose amplitudes carry it.
  const std::string modal =
      input_error(text, {"reduction.prestress=\"modal\"", "reduction.inertial_static_modes=false"});
  EXPECT_NE(modal.find("reduction.prestress: \"modal\" needs inertial_static_modes = true"),
            std::string::npos)
      << modal;
  EXPECT_EQ(input_error(text, {"reduction.prestress=\"modal\""}), "");
}

TEST(MechanismInput, TheRecordedTextOfAChangedInputKeepsTheFileOrderAndSoTheDofNumbering) {
  // A database records the input as run; its readers (gmp-sim, the FMU, ParaView output) rebuild the
  // model from it, and Psi's rows must mean the same DOFs. The bodies, joints and DOFs in the order
  // of the file, as the unchanged input has them.
  const MechanismSpec changed =
      read_mechanism(input("slider_crank.toml"), {"reduction.eigenmodes=1"});
  const MechanismSpec again = parse_mechanism(changed.text, "recorded");
  const MechanismSpec plain = read_mechanism(input("slider_crank.toml"));
  ASSERT_EQ(again.bodies.size(), plain.bodies.size());
  for (size_t b = 0; b < plain.bodies.size(); ++b)
    EXPECT_EQ(again.bodies[b].name, plain.bodies[b].name);
  for (size_t j = 0; j < plain.joints.size(); ++j)
    EXPECT_EQ(again.joints[j].name, plain.joints[j].name);
  EXPECT_EQ(again.reduction.eigenmodes, 1);
  const Mechanism m_again(again), m_plain(plain);
  for (const BodySpec& b : plain.bodies)
    EXPECT_EQ(m_again.body_dof(b.name), m_plain.body_dof(b.name)) << b.name;
}

TEST(MechanismInput, TheLoadsSumToTheAppliedForce) {
  // Gravity and two named loads on the slider-crank: Q(t, q) = Σ_k a_k(t) f_k(q) with a = 1 for
  // gravity and a_k the history, at a deformed q (the loads' split that GMP projects).
  const std::string text =
      toml_text("slider_crank.toml") +
      "\n[model]\ngravity = [0.0, -9.81]\n\n[[loads]]\nname = \"push\"\ntype = \"force\"\n"
      "frame = \"rod.mid\"\nforce = [1.0, -20.0]\nhistory = { kind = \"harmonic\", amplitude = "
      "2.0, "
      "frequency = 5.0 }\n\n[[loads]]\ntype = \"moment\"\nframe = \"rod@0.1\"\nmoment = 3.0\n";
  const MechanismSpec spec = parse_mechanism(text, "loaded.toml");
  const Mechanism m(spec);
  const std::vector<LoadInfo> info = m.load_info();
  ASSERT_EQ(info.size(), 3u);
  EXPECT_EQ(info[0].name, "gravity");
  EXPECT_TRUE(info[0].constant);
  EXPECT_EQ(info[1].name, "push");
  EXPECT_EQ(info[2].name, "load2");  // the default name: the second [[loads]]
  Eigen::VectorXd q0, v0;
  m.initial_state(q0, v0);
  Eigen::VectorXd q = q0;
  for (int i = 0; i < q.size(); ++i) q(i) += 1e-3 * std::sin(1.0 + i);
  const double t = 0.013;
  Eigen::VectorXd Q, f, sum = Eigen::VectorXd::Zero(q.size());
  m.applied_force(t, q, v0, Q);
  for (int k = 0; k < 3; ++k) {
    m.load_force(k, q, f);
    sum += (k == 0 ? 1.0 : spec.loads[k - 1].history.value(t)) * f;
  }
  EXPECT_LT((Q - sum).lpNorm<Eigen::Infinity>(), 1e-12 * Q.lpNorm<Eigen::Infinity>());
  EXPECT_GT(Q.lpNorm<Eigen::Infinity>(), 1.0);
  // Two loads of one name, and the reserved name, are refused.
  EXPECT_NE(input_error(text + "\n[[loads]]\nname = \"push\"\ntype = \"force\"\nframe = "
                               "\"block\"\nforce = [1.0, 0.0]\n",
                        {})
                .find("names two loads"),
            std::string::npos);
  EXPECT_NE(input_error(text + "\n[[loads]]\nname = \"gravity\"\ntype = \"force\"\nframe = "
                               "\"block\"\nforce = [1.0, 0.0]\n",
                        {})
                .find("the model's gravity"),
            std::string::npos);
  // The static modes' loads are named; an unknown name is refused with the ones there are.
  EXPECT_EQ(parse_mechanism(text, "loaded.toml", {"reduction.static_loads=[\"push\",\"gravity\"]"})
                .reduction.modes(),
            2 + 2 + 2);
  const std::string e = input_error(text, {"reduction.static_loads=[\"pull\"]"});
  EXPECT_NE(e.find("reduction.static_loads: \"pull\" is not a load of this input (it has "
                   "\"gravity\", \"push\", "
                   "\"load2\")"),
            std::string::npos)
      << e;
  EXPECT_NE(input_error(text, {"reduction.static_loads=[\"push\",\"push\"]"})
                .find("\"push\" is named twice"),
            std::string::npos);
  EXPECT_NE(input_error(text, {"reduction.static_loads=[\"push\"]", "reduction.eigenmodes=14"})
                .find("[0, 13]"),
            std::string::npos);
}

TEST(MechanismInput, TheEigenmodesSelectionIsReadAndItsBadValuesAreRefused) {
  const std::string text = toml_text("slider_crank.toml");  // [reduction] is its last section
  const MechanismSpec plain = parse_mechanism(text, "m.toml");
  EXPECT_EQ(plain.reduction.participation, ReductionSpec::Participation::paths);
  EXPECT_EQ(plain.reduction.participation_min, 0.01);
  EXPECT_EQ(
      parse_mechanism(text + "participation_min = 1e-3\n", "m.toml").reduction.participation_min,
      1e-3);
  EXPECT_EQ(parse_mechanism(text + "participation = \"none\"\n", "m.toml").reduction.participation,
            ReductionSpec::Participation::none);
  const std::string e1 = input_error(text + "participation = \"loads\"\n");
  EXPECT_NE(e1.find("reduction.participation"), std::string::npos) << e1;
  EXPECT_NE(e1.find("\"paths\""), std::string::npos) << e1;
  const std::string e2 = input_error(text + "participation_min = 1.5\n");
  EXPECT_NE(e2.find("reduction.participation_min: must lie in (0, 1), got 1.5"), std::string::npos)
      << e2;
  const std::string e3 = input_error(text + "participation = \"none\"\nparticipation_min = 0.1\n");
  EXPECT_NE(e3.find("is for participation = \"paths\" only"), std::string::npos) << e3;
}

TEST(MechanismInput, TheThresholdRuleReplacesTheEigenmodeCount) {
  std::string text = toml_text("slider_crank.toml");  // [reduction] is its last section
  const size_t at = text.find("\neigenmodes = 2\n");
  ASSERT_NE(at, std::string::npos);
  const std::string threshold = "\neigen_frequency_max = 900.0\n";
  text.replace(at, 16, threshold);
  const ReductionSpec r = parse_mechanism(text, "m.toml").reduction;
  EXPECT_EQ(r.eigen_frequency_max, 900.0);
  EXPECT_EQ(r.eigenmodes, 0);  // the builder counts them
  const std::string e1 = input_error(text, {"reduction.eigen_frequency_max=-1.0"});
  EXPECT_NE(e1.find("reduction.eigen_frequency_max: must lie in (0, 1e12) Hz, got -1"),
            std::string::npos)
      << e1;
  const std::string e2 = input_error(text + "eigenmodes = 2\n");
  EXPECT_NE(e2.find("give either eigenmodes or eigen_frequency_max, not both"), std::string::npos)
      << e2;
  text.replace(at, threshold.size(), "\n");
  const std::string e3 = input_error(text);
  EXPECT_NE(e3.find("reduction.eigenmodes: missing key"), std::string::npos) << e3;
}

TEST(MechanismInput, ThePrestressChoiceIsReadAndItsBadValuesAreRefused) {
  const std::string text = toml_text("slider_crank.toml");  // [reduction] is its last section
  EXPECT_EQ(parse_mechanism(text, "m.toml").reduction.prestress, ReductionSpec::Prestress::tangent);
  EXPECT_EQ(parse_mechanism(text, "m.toml", {"reduction.prestress=\"stress\""}).reduction.prestress,
            ReductionSpec::Prestress::stress);
  const std::string e1 = input_error(text, {"reduction.prestress=\"full\""});
  EXPECT_NE(e1.find("reduction.prestress"), std::string::npos) << e1;
  EXPECT_NE(e1.find("\"tangent\""), std::string::npos) << e1;
}

TEST(MechanismInput, BadReferencesNameTheLineTheKeyAndWhatIsKnown) {
  const std::string text = toml_text("slider_crank.toml");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const std::string e1 = input_error(replaced("b = \"rod.start\"", "b = \"rod.begin\""));
  EXPECT_NE(e1.find("m.toml:39: joints.A.b: \"rod.begin\": a beam's points are rod.start, rod.end, "
                    "rod.mid or rod@S"),
            std::string::npos)
      << e1;
  const std::string e2 = input_error(replaced("a = \"crank.A\"", "a = \"crank.B\""));
  EXPECT_NE(e2.find("joints.A.a: \"crank.B\": body crank has no point \"B\""), std::string::npos)
      << e2;
  const std::string e3 = input_error(replaced("joint = \"O\"", "joint = \"P\""));
  EXPECT_NE(e3.find("coordinates.phi1.joint: unknown joint \"P\""), std::string::npos) << e3;
  const std::string e4 = input_error(replaced("kind = \"speed_ramp_cosine\"", "kind = \"ramp\""));
  EXPECT_NE(e4.find("coordinates.phi1.motion.kind: unknown value \"ramp\"; known: \"constant\""),
            std::string::npos)
      << e4;
  const std::string e5 = input_error(replaced("position = [0.45, 0.0]", "position = [0.46, 0.0]"));
  EXPECT_EQ(e5, "");  // parses; the geometry is checked when the model is built:
  try {
    Mechanism m(
        parse_mechanism(replaced("position = [0.45, 0.0]", "position = [0.46, 0.0]"), "m.toml"));
    ADD_FAILURE() << "a block 1 cm off the rod's end was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the configuration at t = 0 violates joint B by 0.01"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gmp
