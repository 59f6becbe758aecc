// The input files: the shipped inputs parse to the case's numbers, and a table of malformed
// files each fails with a message naming the file, the line and the key.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error.hpp"
#include "common/input.hpp"
#include "tests/support/bad_inputs.hpp"

namespace gmp {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

const std::string kDefault = std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_1eig_1static.toml";

TEST(Input, ShippedInputsCarryTheCaseNumbers) {
  const Input in = read_input(kDefault);
  EXPECT_EQ(in.beam.length, 0.53);
  EXPECT_EQ(in.beam.elements, 30);
  EXPECT_EQ(in.beam.area, 4.53e-4);
  EXPECT_EQ(in.beam.inertia, 1.427e-8);
  EXPECT_EQ(in.beam.density, 7800.0);
  EXPECT_EQ(in.beam.youngs_modulus, 210e9);
  EXPECT_EQ(in.theta_min, 0.15);
  EXPECT_EQ(in.theta_max, 0.25);
  EXPECT_EQ(in.motion.mean, 0.20);
  EXPECT_EQ(in.motion.amplitude, 0.04);
  EXPECT_EQ(in.motion.frequency, 10.0);
  EXPECT_EQ(in.load.amplitude, 1.0);
  EXPECT_EQ(in.load.rise_time, 0.2);
  EXPECT_EQ(in.reduction.eigenmodes, 1);
  EXPECT_EQ(in.reduction.static_modes, std::vector<std::string>{"tip"});
  EXPECT_EQ(in.reduction.grid_points, 101);
  EXPECT_EQ(in.integrator.rho_inf, 0.95);
  EXPECT_EQ(in.integrator.step, 2e-5);
  EXPECT_EQ(in.integrator.t_end, 0.3);
  EXPECT_EQ(in.text, slurp(kDefault));

  const Input a = read_input(std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_1eig.toml");
  EXPECT_EQ(a.reduction.eigenmodes, 1);
  EXPECT_TRUE(a.reduction.static_modes.empty());
  const Input b = read_input(std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_2eig.toml");
  EXPECT_EQ(b.reduction.eigenmodes, 2);
  EXPECT_TRUE(b.reduction.static_modes.empty());
}

TEST(Input, IntegersAreAcceptedForRealKeysAndAThresholdForEigenmodes) {
  std::string t = slurp(kDefault);
  t.replace(t.find("length = 0.53"), 13, "length = 1");
  t.replace(t.find("eigenmodes = 1"), 14, "eigen_frequency_max = 2000.0");
  const Input in = parse_input(t, "x.toml");
  EXPECT_EQ(in.beam.length, 1.0);
  EXPECT_EQ(in.reduction.eigenmodes, -1);
  EXPECT_EQ(in.reduction.eigen_frequency_max, 2000.0);
}

/// The message of parsing the default input with `find` replaced by `replace`.
std::string refusal(const std::string& find, const std::string& replace) {
  std::string t = slurp(kDefault);
  t.replace(t.find(find), find.size(), replace);
  try {
    parse_input(t, "x.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Input, MessagesStateTheAcceptedRange) {
  // The database's mode limit (the runtime's GMP_MAX_MODES) is checked where the input is read.
  EXPECT_NE(refusal("eigenmodes = 1", "eigenmodes = 17").find("[0, 16]"), std::string::npos);
  EXPECT_NE(refusal("eigenmodes = 1", "eigenmodes = 16").find("at most 16 modes"), std::string::npos);
  EXPECT_NE(refusal("elements = 30", "elements = 20000000").find("[1, 10000000]"), std::string::npos);
  EXPECT_NE(refusal("elements = 30", "elements = 0").find("[1, 10000000]"), std::string::npos);
  EXPECT_NE(refusal("grid_points = 101", "grid_points = 1").find("[2, 100000000]"), std::string::npos);
  // 15 eigenmodes and the static mode make 16: accepted.
  EXPECT_EQ(refusal("eigenmodes = 1", "eigenmodes = 15"), "accepted");
}

using test::BadCase;
using test::kBad;

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, FailsNamingFileLineAndKey) {
  const BadCase& c = GetParam();
  std::string text = slurp(kDefault);
  const size_t at = text.find(c.find);
  ASSERT_NE(at, std::string::npos) << "test table out of date: " << c.find;
  text.replace(at, std::string(c.find).size(), c.replace);
  std::string msg;
  try {
    parse_input(text, "bad.toml");
    FAIL() << "accepted a malformed input: " << c.name;
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  if (c.line_of) {
    const size_t pos = text.find(c.line_of);
    ASSERT_NE(pos, std::string::npos);
    const long line = 1 + std::count(text.begin(), text.begin() + pos, '\n');
    const bool named = msg.find("bad.toml:" + std::to_string(line) + ":") != std::string::npos ||
                       msg.find("bad.toml:" + std::to_string(line) + "\n") != std::string::npos ||
                       msg.find(" " + std::to_string(line) + " | ") != std::string::npos;
    EXPECT_TRUE(named) << "line " << line << " not named in: " << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::ValuesIn(kBad),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Input, MissingEmptyAndDirectoryInputsAreRefused) {
  EXPECT_THROW(read_input("/nonexistent/input.toml"), InputError);
  EXPECT_THROW(read_input(GMP_SOURCE_DIR), InputError);
  const std::string empty = ::testing::TempDir() + "/empty.toml";
  std::ofstream(empty).close();
  try {
    read_input(empty);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
}

TEST(Input, SetChangesValuesAndTheRecordedTextReproducesThem) {
  const Input in = read_input(kDefault, {"beam.elements=60", "integrator.step=1e-5", "motion.amplitude=0.03"});
  EXPECT_EQ(in.beam.elements, 60);
  EXPECT_EQ(in.integrator.step, 1e-5);
  EXPECT_EQ(in.motion.amplitude, 0.03);
  // The text a database records parses to the same input, and says what was changed.
  EXPECT_EQ(in.text.rfind("# gmp: the input " + kDefault + ", with these --set changes applied on top:\n"
                          "#@set beam.elements=60\n#@set integrator.step=1e-5\n#@set motion.amplitude=0.03\n",
                          0),
            0u);
  // The file's own text follows, unchanged.
  const std::string file = slurp(kDefault);
  EXPECT_EQ(in.text.substr(in.text.size() - file.size()), file);
  const Input again = parse_input(in.text, "recorded");
  EXPECT_EQ(again.beam.elements, 60);
  EXPECT_EQ(again.integrator.step, 1e-5);
  EXPECT_EQ(again.motion.amplitude, 0.03);
  EXPECT_EQ(again.beam.youngs_modulus, in.beam.youngs_modulus);
  EXPECT_EQ(again.integrator.t_end, in.integrator.t_end);
  // A recorded text changed once more records every change; the last one wins.
  const Input twice = parse_input(in.text, "recorded", {"beam.elements=40"});
  EXPECT_EQ(twice.beam.elements, 40);
  EXPECT_EQ(twice.integrator.step, 1e-5);
  EXPECT_NE(twice.text.find("#@set motion.amplitude=0.03\n#@set beam.elements=40\n"), std::string::npos);
  EXPECT_EQ(parse_input(twice.text, "recorded twice").beam.elements, 40);
  // Without changes the file's text is kept as it is.
  EXPECT_EQ(read_input(kDefault).text, slurp(kDefault));
  auto message = [&](const std::string& set) {
    try {
      read_input(kDefault, {set});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("beam.element=60").find("--set beam.element=60: " + kDefault + " has no key beam.element"),
            std::string::npos);
  EXPECT_NE(message("beam.elements=0").find("--set beam.elements=0: beam.elements: must be an integer in [1, "),
            std::string::npos)
      << message("beam.elements=0");
  EXPECT_NE(message("motion.type=harmonic").find("the value is not TOML (strings need quotes)"), std::string::npos);
}

}  // namespace
}  // namespace gmp
