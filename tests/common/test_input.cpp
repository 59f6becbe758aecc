// The slider beam's input files (mechanisms): the shipped inputs parse to the case's numbers, the
// first format is refused with its replacement, --set changes values (array elements too) and is
// recorded, and a table of malformed files each fails with a message naming the file, the line and
// the key.
#include <algorithm>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error.hpp"
#include "common/mechanism/mechanism_input.hpp"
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
  // docs/cases.md, as a mechanism: a linear beam through a guide on the ground.
  const MechanismSpec in = read_mechanism(kDefault);
  ASSERT_EQ(in.bodies.size(), 1u);
  const BodySpec& b = in.bodies[0];
  EXPECT_EQ(b.name, "beam");
  EXPECT_EQ(b.formulation, BodySpec::Formulation::linear);
  EXPECT_EQ(b.material.length, 0.53);
  EXPECT_EQ(b.material.elements, 30);
  EXPECT_EQ(b.material.area, 4.53e-4);
  EXPECT_EQ(b.material.inertia, 1.427e-8);
  EXPECT_EQ(b.material.density, 7800.0);
  EXPECT_EQ(b.material.youngs_modulus, 210e9);
  ASSERT_EQ(in.joints.size(), 1u);
  EXPECT_EQ(in.joints[0].type, JointSpec::Type::sliding);
  ASSERT_EQ(in.coordinates.size(), 1u);
  const TimeFunction& m = in.coordinates[0].motion;
  EXPECT_EQ(m.kind, TimeFunction::Kind::harmonic);
  EXPECT_EQ(m.initial, 0.20);
  EXPECT_EQ(m.amplitude, 0.04);
  EXPECT_EQ(m.frequency, 10.0);
  ASSERT_EQ(in.loads.size(), 1u);
  EXPECT_EQ(in.loads[0].name, "tip");
  EXPECT_EQ(in.loads[0].history.kind, TimeFunction::Kind::smoothed_step);
  EXPECT_EQ(in.loads[0].history.amplitude, 1.0);
  EXPECT_EQ(in.loads[0].history.duration, 0.2);
  EXPECT_EQ(in.reduction.eigenmodes, 1);
  EXPECT_EQ(in.reduction.static_loads, std::vector<std::string>{"tip"});
  EXPECT_EQ(in.reduction.grid_points, 101);
  EXPECT_EQ(in.reduction.range[0], 0.15);
  EXPECT_EQ(in.reduction.range[1], 0.25);
  EXPECT_FALSE(in.reduction.stress_stiffening);
  EXPECT_EQ(in.integrator.rho_inf, 0.95);
  EXPECT_EQ(in.integrator.step, 2e-5);
  EXPECT_EQ(in.integrator.t_end, 0.3);
  EXPECT_EQ(in.text, slurp(kDefault));

  // The three mode sets differ only in [reduction].
  const MechanismSpec a =
      read_mechanism(std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_1eig.toml");
  EXPECT_EQ(a.reduction.eigenmodes, 1);
  EXPECT_TRUE(a.reduction.static_loads.empty());
  const MechanismSpec c =
      read_mechanism(std::string(GMP_SOURCE_DIR) + "/inputs/slider_beam_2eig.toml");
  EXPECT_EQ(c.reduction.eigenmodes, 2);
  EXPECT_TRUE(c.reduction.static_loads.empty());
  auto model_part = [](const std::string& text) {
    return text.substr(text.find("\n[ground]"),
                       text.find("\n[reduction]") - text.find("\n[ground]"));
  };
  EXPECT_EQ(model_part(a.text), model_part(in.text));
  EXPECT_EQ(model_part(c.text), model_part(in.text));
}

TEST(Input, TheFirstSliderBeamFormatIsRefusedWithItsReplacement) {
  const std::string old =
      "[beam]\nlength = 0.53\nelements = 30\n[slider]\ntheta_min = 0.15\ntheta_max = 0.25\n";
  try {
    parse_mechanism(old, "old.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("old.toml: a slider-beam input of the first format"), std::string::npos) << m;
    EXPECT_NE(m.find("inputs/slider_beam_2eig.toml"), std::string::npos) << m;
  }
}

TEST(Input, IntegersAreAcceptedForRealKeysAndAThresholdForEigenmodes) {
  std::string t = slurp(kDefault);
  t.replace(t.find("length = 0.53"), 13, "length = 1");
  t.replace(t.find("eigenmodes = 1"), 14, "eigen_frequency_max = 2000.0");
  const MechanismSpec in = parse_mechanism(t, "x.toml");
  EXPECT_EQ(in.bodies[0].material.length, 1.0);
  EXPECT_EQ(in.reduction.eigen_frequency_max, 2000.0);
}

/// The message of parsing the default input with `find` replaced by `replace`.
std::string refusal(const std::string& find, const std::string& replace) {
  std::string t = slurp(kDefault);
  t.replace(t.find(find), find.size(), replace);
  try {
    parse_mechanism(t, "x.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Input, MessagesStateTheAcceptedRange) {
  // The database's mode limit (the runtime's GMP_MAX_MODES) is checked where the input is read.
  EXPECT_NE(refusal("eigenmodes = 1", "eigenmodes = 17").find("[0, 15]"), std::string::npos);
  EXPECT_NE(refusal("eigenmodes = 1", "eigenmodes = 16").find("at most 16 modes"),
            std::string::npos);
  EXPECT_NE(refusal("grid_points = 101", "grid_points = 1").find("[2, 100000000]"),
            std::string::npos);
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
    parse_mechanism(text, "bad.toml");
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
  EXPECT_THROW(read_mechanism("/nonexistent/input.toml"), InputError);
  EXPECT_THROW(read_mechanism(GMP_SOURCE_DIR), InputError);
  const std::string empty = ::testing::TempDir() + "/empty.toml";
  std::ofstream(empty).close();
  try {
    read_mechanism(empty);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
}

TEST(Input, SetChangesValuesAndTheRecordedTextReproducesThem) {
  const std::vector<std::string> sets = {"bodies.beam.elements=60", "integrator.step=1e-5",
                                         "coordinates.theta.motion.amplitude=0.03",
                                         "loads[0].history.amplitude=2.0"};
  const MechanismSpec in = read_mechanism(kDefault, sets);
  EXPECT_EQ(in.bodies[0].material.elements, 60);
  EXPECT_EQ(in.integrator.step, 1e-5);
  EXPECT_EQ(in.coordinates[0].motion.amplitude, 0.03);
  EXPECT_EQ(in.loads[0].history.amplitude, 2.0);
  // The text a database records parses to the same input, and says what was changed.
  EXPECT_EQ(in.text.rfind("# gmp: the input " + kDefault +
                              ", with these --set changes applied on top:\n"
                              "#@set bodies.beam.elements=60\n#@set integrator.step=1e-5\n"
                              "#@set coordinates.theta.motion.amplitude=0.03\n#@set "
                              "loads[0].history.amplitude=2.0\n",
                          0),
            0u);
  // The file's own text follows, unchanged.
  const std::string file = slurp(kDefault);
  EXPECT_EQ(in.text.substr(in.text.size() - file.size()), file);
  const MechanismSpec again = parse_mechanism(in.text, "recorded");
  EXPECT_EQ(again.bodies[0].material.elements, 60);
  EXPECT_EQ(again.integrator.step, 1e-5);
  EXPECT_EQ(again.coordinates[0].motion.amplitude, 0.03);
  EXPECT_EQ(again.loads[0].history.amplitude, 2.0);
  EXPECT_EQ(again.bodies[0].material.youngs_modulus, in.bodies[0].material.youngs_modulus);
  EXPECT_EQ(again.integrator.t_end, in.integrator.t_end);
  // A recorded text changed once more records every change; the last one wins.
  const MechanismSpec twice = parse_mechanism(in.text, "recorded", {"bodies.beam.elements=40"});
  EXPECT_EQ(twice.bodies[0].material.elements, 40);
  EXPECT_EQ(twice.integrator.step, 1e-5);
  EXPECT_NE(
      twice.text.find("#@set loads[0].history.amplitude=2.0\n#@set bodies.beam.elements=40\n"),
      std::string::npos);
  EXPECT_EQ(parse_mechanism(twice.text, "recorded twice").bodies[0].material.elements, 40);
  // Without changes the file's text is kept as it is.
  EXPECT_EQ(read_mechanism(kDefault).text, slurp(kDefault));
  auto message = [&](const std::string& set) {
    try {
      read_mechanism(kDefault, {set});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      message("bodies.beam.element=60")
          .find("--set bodies.beam.element=60: " + kDefault + " has no key bodies.beam.element"),
      std::string::npos);
  EXPECT_NE(message("bodies.beam.elements=0").find("bodies.beam.elements"), std::string::npos)
      << message("bodies.beam.elements=0");
  EXPECT_NE(message("coordinates.theta.drive=imposed")
                .find("the value is not TOML (strings need quotes)"),
            std::string::npos);
  // An array's element by index: out of range, or a key that is not an array, is named.
  EXPECT_NE(message("loads[1].history.amplitude=2")
                .find("has no loads[1] (loads has 1 elements, from 0)"),
            std::string::npos)
      << message("loads[1].history.amplitude=2");
  EXPECT_NE(message("integrator[0].step=1").find("integrator is not an array"), std::string::npos)
      << message("integrator[0].step=1");
  EXPECT_NE(message("loads[x].name=\"a\"").find("the index in [] must be a number from 0"),
            std::string::npos)
      << message("loads[x].name=\"a\"");
}

}  // namespace
}  // namespace gmp

// ---- The input reference (docs/input-reference.md) against the parser's own table of keys ------

namespace gmp {
namespace {

/// The key tables of the input reference: each `<!-- table: "SECTION" "VARIANT" -->` marker and
/// the first-column keys of the Markdown table below it, in order.
std::vector<InputTable> reference_tables(const std::string& text) {
  std::vector<InputTable> tables;
  std::istringstream in(text);
  std::string line;
  InputTable* open = nullptr;
  while (std::getline(in, line)) {
    if (line.rfind("<!-- table: ", 0) == 0) {
      const size_t a = line.find('"'), b = line.find('"', a + 1), c = line.find('"', b + 1),
                   d = line.find('"', c + 1);
      EXPECT_NE(d, std::string::npos) << line;
      if (d == std::string::npos) continue;
      tables.push_back({line.substr(a + 1, b - a - 1), line.substr(c + 1, d - c - 1), {}});
      open = &tables.back();
    } else if (open && line.rfind("| `", 0) == 0) {
      // "| `a`, `b` | ..." documents two keys in one row.
      const std::string cell = line.substr(1, line.find('|', 1) - 1);
      for (size_t at = cell.find('`'); at != std::string::npos;) {
        const size_t end = cell.find('`', at + 1);
        open->keys.push_back(cell.substr(at + 1, end - at - 1));
        at = cell.find('`', end + 1);
      }
    } else if (open && line.empty() && !open->keys.empty()) {
      open = nullptr;
    }
  }
  return tables;
}

TEST(InputReference, DocumentsEveryKeyOfEveryTableTheParserReads) {
  const std::string text = slurp(std::string(GMP_SOURCE_DIR) + "/docs/input-reference.md");
  ASSERT_FALSE(text.empty()) << "docs/input-reference.md";
  const std::vector<InputTable> doc = reference_tables(text);
  // Every table of the parser once, with exactly its keys.
  for (const InputTable& p : input_tables()) {
    const auto d = std::find_if(doc.begin(), doc.end(), [&](const InputTable& t) {
      return t.section == p.section && t.variant == p.variant;
    });
    ASSERT_NE(d, doc.end()) << "the reference has no table \"" << p.section << "\" \"" << p.variant
                            << "\"";
    std::vector<std::string> a = p.keys, b = d->keys;
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(b, a) << "keys of \"" << p.section << "\" \"" << p.variant << "\"";
  }
  // And no table the parser does not have.
  EXPECT_EQ(doc.size(), input_tables().size());
}

TEST(InputReference, TheParserRefusesAKeyOutsideItsTable) {
  // The table is what the parser checks: a key of another body type is refused for this one.
  const std::string crank = slurp(std::string(GMP_SOURCE_DIR) + "/inputs/slider_crank.toml");
  try {
    parse_mechanism(crank, "crank.toml", {"bodies.rod.mass=1"});
    FAIL() << "a beam took a rigid body's key";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bodies.rod.mass"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gmp
