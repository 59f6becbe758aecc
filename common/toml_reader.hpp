// Reading TOML input files: the checks every input file of gmp gets (the mechanism input,
// mechanism/mechanism_input.hpp, is read with them).
//
// A bad file raises gmp::InputError whose message names the file, the line and the key, and shows
// the line, e.g.
//   inputs/x.toml:31: reduction.grid_points: must be an integer >= 2, got 1
// A value changed from the command line (--set KEY=VALUE) is named by that option instead.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <toml.hpp>

#include "common/error.hpp"

namespace gmp::toml_input {

/// The prefix of the "file name" of values given by --set, so that messages can name the option.
inline const std::string kSetPrefix = "--set ";

/// Raises an InputError "FILE:LINE: KEY: WHAT", followed by the offending source line.
[[noreturn]] inline void fail_at(const std::string& file, const toml::source_location& loc,
                                 const std::string& key, const std::string& what) {
  std::ostringstream os;
  const bool from_set = loc.file_name().rfind(kSetPrefix, 0) == 0;
  if (from_set) {
    os << file << ": " << loc.file_name() << ": " << key << ": " << what;
    throw InputError(os.str());
  }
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
                           " (a typo?); " +
                           (name_.empty() ? "the file takes: " : "[" + name_ + "] takes: ") + list);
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

  bool boolean(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_boolean()) fail(key, "must be true or false, got " + type_name(v));
    return v.as_boolean();
  }

  /// A real number if the key is there, else `fallback`.
  double real_or(const std::string& key, double fallback) {
    return has(key) ? real(key) : fallback;
  }

  /// A point or vector [x, y] of two numbers.
  std::array<double, 2> point(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_array() || v.as_array().size() != 2)
      fail(key, "must be an array of two numbers [x, y], got " + type_name(v));
    std::array<double, 2> p{};
    for (int i = 0; i < 2; ++i) {
      const toml::value& e = v.as_array()[i];
      if (e.is_floating())
        p[i] = e.as_floating();
      else if (e.is_integer())
        p[i] = static_cast<double>(e.as_integer());
      else
        fail(key, "must be an array of two numbers [x, y], got " + type_name(v));
      if (!std::isfinite(p[i])) fail(key, "must be finite, got " + toml::format(v));
    }
    return p;
  }

  std::vector<double> reals(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_array()) fail(key, "must be an array of numbers, got " + type_name(v));
    std::vector<double> out;
    for (const toml::value& e : v.as_array()) {
      if (e.is_floating())
        out.push_back(e.as_floating());
      else if (e.is_integer())
        out.push_back(static_cast<double>(e.as_integer()));
      else
        fail(key, "must be an array of numbers, found " + type_name(e));
      if (!std::isfinite(out.back())) fail(key, "must be finite, got " + toml::format(v));
    }
    return out;
  }

  /// A sub-table (a [section] or an inline { ... }).
  const toml::value& table(const std::string& key) {
    const toml::value& v = at(key);
    if (!v.is_table())
      fail(key, "must be a table, e.g. [" + qualified(key) + "] or { ... }, got " + type_name(v));
    return v;
  }

  /// The full name of a key of this table, for messages ("bodies.rod.length").
  std::string qualified(const std::string& key) const {
    return name_.empty() ? key : name_ + "." + key;
  }
  const std::string& file() const { return file_; }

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

  static std::string type_name(const toml::value& v) {
    std::ostringstream os;
    os << v.type() << " " << toml::format(v);
    return os.str();
  }
};

/// Reads a whole input file. @throws InputError if it is missing, a directory, unreadable or empty.
std::string read_file(const std::string& path);

/// Checks the encoding (UTF-8 without control characters; toml11 3.7 reads past its buffer on
/// some invalid bytes) and parses. @throws InputError naming `name`.
toml::value parse(const std::string& text, const std::string& name);

/// Applies "--set KEY=VALUE" changes: KEY is a dotted path to a key that the file has (a typo is
/// an error, not a new key; NAME[K] is element K of an array, e.g. loads[0].history.amplitude),
/// VALUE a TOML value ("16", "2e-5", "\"motor\"", "[0, -9.81]").
/// @throws InputError naming the option.
void apply_overrides(toml::value& root, const std::vector<std::string>& sets,
                     const std::string& name);

/// The text that a run records as its input: `text` itself without changes, else the file's text
/// unchanged (its comments and its order kept) below a header that names the file and lists the
/// changes, one "#@set KEY=VALUE" comment line each:
///   # gmp: the input FILE, with these --set changes applied on top:
///   #@set reduction.eigenmodes=2
///   ... the file ...
/// parse_with_overrides applies the recorded changes again, so parsing the recorded text gives
/// what the run used, in the file's order (which fixes the model's DOF numbering: a text written
/// back out by toml11 would list the tables in hash order). A recorded text with more changes
/// records them all.
inline constexpr const char* kRecordedHeader = "# gmp: the input";
std::string effective_text(const std::string& text, const std::vector<std::string>& sets,
                           const std::string& name);

/// Entries of a table in the order of their lines in the file.
std::vector<std::pair<std::string, const toml::value*>> in_file_order(const toml::value& table);

/// The [integrator] section that every input has.
struct IntegratorInput {
  double rho_inf = 0.0;  ///< generalized-α spectral radius at infinite frequency
  double step = 0.0;     ///< fixed time step h [s]
  double t_end = 0.0;    ///< end of the simulated interval [s]
};

/// The checked [integrator] section (rho_inf, step, t_end) that every input schema shares.
/// The keys of [integrator].
inline const std::vector<std::string> kIntegratorKeys = {"rho_inf", "step", "t_end"};
IntegratorInput read_integrator(const toml::value& section, const std::string& name);

/// The parsed document with the --set changes applied, and the text a run records (effective_text).
struct Document {
  toml::value root;
  std::string text;
};
Document parse_with_overrides(const std::string& text, const std::string& name,
                              const std::vector<std::string>& sets);

/// A number for messages (10 significant digits).
std::string fmt(double x);

}  // namespace gmp::toml_input
