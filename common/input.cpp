#include "common/input.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include <toml.hpp>

#include "common/database_schema.hpp"
#include "common/error.hpp"

namespace gmp {

namespace {

/// Raises an InputError "FILE:LINE: KEY: WHAT", followed by the offending source line.
[[noreturn]] void fail_at(const std::string& file, const toml::source_location& loc,
                          const std::string& key, const std::string& what) {
  std::ostringstream os;
  os << file;
  if (loc.line() > 0) os << ":" << loc.line();
  os << ": " << key << ": " << what;
  if (loc.line() > 0 && !loc.line_str().empty())
    os << "\n  " << loc.line() << " | " << loc.line_str();
  throw InputError(os.str());
}

/// One table of the input file: typed, checked access to its keys, and a final check that no
/// key was left unread (an unknown key is almost always a typo).
class TableReader {
 public:
  /// Declares the keys the table may hold; any other key is reported at once (a typo is more
  /// helpful to point at than the "missing key" it causes).
  TableReader(const toml::value& table, std::string file, std::string name,
              std::vector<std::string> known)
      : table_(table), file_(std::move(file)), name_(std::move(name)), known_(std::move(known)) {
    for (const auto& kv : table_.as_table())
      if (std::find(known_.begin(), known_.end(), kv.first) == known_.end()) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        fail(kv.first, std::string("unknown ") + (name_.empty() ? "section" : "key") +
                           " (a typo?); " + (name_.empty() ? "the file takes: " : "[" + name_ + "] takes: ") +
                           list);
      }
  }

  bool has(const std::string& key) const { return table_.as_table().count(key) > 0; }

  const toml::value& at(const std::string& key) {
    if (!has(key)) fail_at(file_, table_.location(), qualified(key), "missing key");
    return table_.as_table().at(key);
  }

  /// A finite real number; an integer is accepted (length = 1 means 1.0).
  double real(const std::string& key) {
    const toml::value& v = at(key);
    double x;
    if (v.is_floating())
      x = v.as_floating();
    else if (v.is_integer())
      x = static_cast<double>(v.as_integer());
    else
      fail(key, "must be a number, got " + type_name(v));
    if (!std::isfinite(x)) fail(key, "must be finite, got " + toml::format(v));
    return x;
  }

  long integer(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_integer()) fail(key, "must be an integer, got " + type_name(v));
    return static_cast<long>(v.as_integer());
  }

  std::string string(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_string()) fail(key, "must be a string, got " + type_name(v));
    return v.as_string().str;
  }

  std::vector<std::string> strings(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_array()) fail(key, "must be an array of strings, got " + type_name(v));
    std::vector<std::string> out;
    for (const toml::value& e : v.as_array()) {
      if (!e.is_string()) fail(key, "must be an array of strings, found " + type_name(e));
      out.push_back(e.as_string().str);
    }
    return out;
  }

  /// Fails at the line of `key` (which must exist).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    fail_at(file_, table_.as_table().at(key).location(), qualified(key), what);
  }
  void require(bool ok, const std::string& key, const std::string& what) const {
    if (!ok) fail(key, what);
  }

 private:
  const toml::value& table_;
  std::string file_, name_;
  std::vector<std::string> known_;

  std::string qualified(const std::string& key) const {
    return name_.empty() ? key : name_ + "." + key;
  }
  static std::string type_name(const toml::value& v) {
    std::ostringstream os;
    os << v.type() << " " << toml::format(v);
    return os.str();
  }
};

// Upper bounds that keep sizes in int and memory finite; every message states them.
constexpr long kMaxElements = 10000000;
constexpr long kMaxGridPoints = 100000000;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

}  // namespace

const std::vector<std::string>& static_mode_names() {
  static const std::vector<std::string> names = {"tip"};
  return names;
}

namespace {

/// TOML files are UTF-8 without control characters other than tab, CR and LF. Checked before
/// toml11 sees the text: its parser (3.7) reads past the end of its buffer on some invalid bytes.
void check_encoding(const std::string& text, const std::string& name) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  long line = 1;
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    int extra = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the first continuation byte
    if (c < 0x80) {
      if (c == '\n') ++line;
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
        throw InputError(name + ":" + std::to_string(line) + ": control character 0x" +
                         (std::ostringstream() << std::hex << int(c)).str() + " (TOML allows none but tab)");
      }
      if (c == 0x7F) throw InputError(name + ":" + std::to_string(line) + ": control character DEL");
      ++i;
      continue;
    }
    if (c >= 0xC2 && c <= 0xDF) {
      extra = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      extra = -1;
    }
    bool ok = extra > 0;
    for (int k = 1; ok && k <= extra; ++k) {
      if (i + k >= n) {
        ok = false;
        break;
      }
      const unsigned char d = p[i + k];
      ok = k == 1 ? (d >= lo && d <= hi) : (d >= 0x80 && d <= 0xBF);
    }
    if (!ok)
      throw InputError(name + ":" + std::to_string(line) + ": invalid UTF-8 byte 0x" +
                       (std::ostringstream() << std::hex << int(c)).str() + " (a TOML file is UTF-8 text)");
    i += extra + 1;
  }
}

}  // namespace

Input parse_input(const std::string& text, const std::string& name) {
  check_encoding(text, name);
  toml::value root;
  try {
    std::istringstream is(text);
    root = toml::parse(is, name);
  } catch (const toml::syntax_error& e) {
    throw InputError(name + ": TOML syntax error:\n" + e.what());
  } catch (const std::exception& e) {
    throw InputError(name + ": cannot parse: " + e.what());
  }

  Input in;
  in.path = name;
  in.text = text;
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
  // [integrator]
  {
    TableReader t(section("integrator"), name, "integrator", {"rho_inf", "step", "t_end"});
    IntegratorInput& g = in.integrator;
    g.rho_inf = t.real("rho_inf");
    t.require(g.rho_inf >= 0 && g.rho_inf <= 1, "rho_inf", "must lie in [0, 1], got " + fmt(g.rho_inf));
    g.step = t.real("step");
    t.require(g.step > 0, "step", "must be > 0 s, got " + fmt(g.step));
    g.t_end = t.real("t_end");
    t.require(g.t_end > 0, "t_end", "must be > 0 s, got " + fmt(g.t_end));
    t.require(g.t_end / g.step <= 1e10, "step",
              "t_end / step = " + fmt(g.t_end / g.step) + " steps is more than 1e10");
  }
  return in;
}

Input read_input(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw InputError(path + ": input file does not exist");
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, not an input file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the input file for reading");
  std::ostringstream os;
  os << f.rdbuf();
  if (os.str().find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(path + ": the input file is empty");
  return parse_input(os.str(), path);
}

}  // namespace gmp
