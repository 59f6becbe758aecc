#include "common/input.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/database_schema.hpp"
#include "common/error.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

namespace {

using toml_input::fail_at;
using toml_input::TableReader;

// Upper bounds that keep sizes in int and memory finite; every message states them.
constexpr long kMaxElements = 10000000;
constexpr long kMaxGridPoints = 100000000;

using toml_input::fmt;
}  // namespace

const std::vector<std::string>& static_mode_names() {
  static const std::vector<std::string> names = {"tip"};
  return names;
}

Input parse_input(const std::string& text, const std::string& name, const std::vector<std::string>& sets) {
  const toml_input::Document doc = toml_input::parse_with_overrides(text, name, sets);
  const toml::value& root = doc.root;

  Input in;
  in.path = name;
  in.text = doc.text;
  TableReader top(root, name, "",
                  {"beam", "slider", "motion", "load", "reduction", "integrator"});
  auto section = [&](const std::string& s) -> const toml::value& {
    if (!top.has(s)) fail_at(name, toml::source_location(), "[" + s + "]", "missing section");
    const toml::value& v = top.at(s);
    if (!v.is_table()) top.fail(s, "must be a section [" + s + "], not a plain key");
    return v;
  };

  // [beam]
  {
    TableReader t(section("beam"), name, "beam",
                  {"length", "elements", "area", "inertia", "density", "youngs_modulus"});
    BeamProperties& b = in.beam;
    b.length = t.real("length");
    t.require(b.length > 0, "length", "must be > 0 m, got " + fmt(b.length));
    const long ne = t.integer("elements");
    t.require(ne >= 1 && ne <= kMaxElements, "elements",
              "must be an integer in [1, " + std::to_string(kMaxElements) + "], got " + std::to_string(ne));
    b.elements = static_cast<int>(ne);
    for (auto [key, ptr, unit] : {std::tuple{"area", &b.area, "m^2"},
                                  std::tuple{"inertia", &b.inertia, "m^4"},
                                  std::tuple{"density", &b.density, "kg/m^3"},
                                  std::tuple{"youngs_modulus", &b.youngs_modulus, "Pa"}}) {
      *ptr = t.real(key);
      t.require(*ptr > 0, key, std::string("must be > 0 ") + unit + ", got " + fmt(*ptr));
    }
  }
  // [slider]
  {
    TableReader t(section("slider"), name, "slider", {"theta_min", "theta_max"});
    in.theta_min = t.real("theta_min");
    in.theta_max = t.real("theta_max");
    t.require(in.theta_min > 0, "theta_min",
              "must be > 0 (the slider must stay inside the beam), got " + fmt(in.theta_min));
    t.require(in.theta_max < in.beam.length, "theta_max",
              "must be < beam.length = " + fmt(in.beam.length) +
                  " (the slider must stay inside the beam), got " + fmt(in.theta_max));
    t.require(in.theta_min < in.theta_max, "theta_max",
              "must be > theta_min = " + fmt(in.theta_min) + ", got " + fmt(in.theta_max));
  }
  // [motion]
  {
    TableReader t(section("motion"), name, "motion", {"type", "mean", "amplitude", "frequency"});
    const std::string type = t.string("type");
    t.require(type == "harmonic", "type", "unknown motion type \"" + type + "\"; known: \"harmonic\"");
    in.motion.mean = t.real("mean");
    in.motion.amplitude = t.real("amplitude");
    in.motion.frequency = t.real("frequency");
    t.require(in.motion.amplitude >= 0, "amplitude", "must be >= 0 m, got " + fmt(in.motion.amplitude));
    t.require(in.motion.frequency >= 0, "frequency", "must be >= 0 Hz, got " + fmt(in.motion.frequency));
    const double lo = in.motion.mean - in.motion.amplitude, hi = in.motion.mean + in.motion.amplitude;
    t.require(lo >= in.theta_min && hi <= in.theta_max, "mean",
              "the motion covers theta in [" + fmt(lo) + ", " + fmt(hi) +
                  "] m, which leaves the slider range [theta_min, theta_max] = [" +
                  fmt(in.theta_min) + ", " + fmt(in.theta_max) + "]");
  }
  // [load]
  {
    TableReader t(section("load"), name, "load", {"type", "amplitude", "rise_time"});
    const std::string type = t.string("type");
    t.require(type == "smoothed_step", "type",
              "unknown load type \"" + type + "\"; known: \"smoothed_step\"");
    in.load.amplitude = t.real("amplitude");
    in.load.rise_time = t.real("rise_time");
    t.require(in.load.rise_time > 0, "rise_time", "must be > 0 s, got " + fmt(in.load.rise_time));
  }
  // [reduction]
  {
    TableReader t(section("reduction"), name, "reduction",
                  {"eigenmodes", "eigen_frequency_max", "static_modes", "grid_points"});
    ReductionInput& r = in.reduction;
    const bool by_count = t.has("eigenmodes"), by_freq = t.has("eigen_frequency_max");
    if (by_count && by_freq)
      t.fail("eigen_frequency_max", "give either eigenmodes or eigen_frequency_max, not both");
    if (by_count) {
      const long k = t.integer("eigenmodes");
      t.require(k >= 0 && k <= db::kMaxModes, "eigenmodes",
                "must be an integer in [0, " + std::to_string(db::kMaxModes) + "] (a database holds at most " +
                    std::to_string(db::kMaxModes) + " modes), got " + std::to_string(k));
      r.eigenmodes = static_cast<int>(k);
    } else if (by_freq) {
      r.eigen_frequency_max = t.real("eigen_frequency_max");
      t.require(r.eigen_frequency_max > 0, "eigen_frequency_max",
                "must be > 0 Hz, got " + fmt(r.eigen_frequency_max));
    } else {
      t.at("eigenmodes");  // reports the missing key
    }
    r.static_modes = t.strings("static_modes");
    const auto& known = static_mode_names();
    for (size_t i = 0; i < r.static_modes.size(); ++i) {
      const std::string& m = r.static_modes[i];
      t.require(std::find(known.begin(), known.end(), m) != known.end(), "static_modes",
                "unknown static mode \"" + m + "\"; known: \"tip\"");
      t.require(std::count(r.static_modes.begin(), r.static_modes.end(), m) == 1, "static_modes",
                "static mode \"" + m + "\" is listed twice");
    }
    t.require(r.eigenmodes != 0 || !r.static_modes.empty(), "static_modes",
              "the mode set is empty: eigenmodes = 0 and no static modes");
    if (r.eigenmodes > 0)
      t.require(r.eigenmodes + static_cast<long>(r.static_modes.size()) <= db::kMaxModes, "static_modes",
                std::to_string(r.eigenmodes) + " eigenmodes + " + std::to_string(r.static_modes.size()) +
                    " static modes: a database holds at most " + std::to_string(db::kMaxModes) + " modes");
    const long n = t.integer("grid_points");
    t.require(n >= 2 && n <= kMaxGridPoints, "grid_points",
              "must be an integer in [2, " + std::to_string(kMaxGridPoints) + "], got " + std::to_string(n));
    r.grid_points = static_cast<int>(n);
  }
  in.integrator = toml_input::read_integrator(section("integrator"), name);
  return in;
}

Input read_input(const std::string& path, const std::vector<std::string>& sets) {
  return parse_input(toml_input::read_file(path), path, sets);
}

}  // namespace gmp
