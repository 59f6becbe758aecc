#include "common/toml_reader.hpp"

#include <sys/stat.h>
#include <cstring>
#include <fstream>
#include <sstream>

namespace gmp::toml_input {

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
                         (std::ostringstream() << std::hex << int(c)).str() +
                         " (TOML allows none but tab)");
      }
      if (c == 0x7F)
        throw InputError(name + ":" + std::to_string(line) + ": control character DEL");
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
                       (std::ostringstream() << std::hex << int(c)).str() +
                       " (a TOML file is UTF-8 text)");
    i += extra + 1;
  }
}

}  // namespace

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

std::string read_file(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw InputError(path + ": input file does not exist");
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, not an input file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the input file for reading");
  std::ostringstream os;
  os << f.rdbuf();
  if (os.str().find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(path + ": the input file is empty");
  return os.str();
}

toml::value parse(const std::string& text, const std::string& name) {
  check_encoding(text, name);
  try {
    std::istringstream is(text);
    return toml::parse(is, name);
  } catch (const toml::syntax_error& e) {
    throw InputError(name + ": TOML syntax error:\n" + e.what());
  } catch (const std::exception& e) {
    throw InputError(name + ": cannot parse: " + e.what());
  }
}

void apply_overrides(toml::value& root, const std::vector<std::string>& sets,
                     const std::string& name) {
  for (const std::string& set : sets) {
    const std::string option = kSetPrefix + set;
    const size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == set.size())
      throw InputError(option + ": expected KEY=VALUE, e.g. --set bodies.rod.elements=16");
    const std::string key = set.substr(0, eq), text = set.substr(eq + 1);
    toml::value* table = &root;
    std::string path;
    size_t start = 0;
    for (;;) {
      const size_t dot = key.find('.', start);
      std::string part =
          key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      path += (path.empty() ? "" : ".") + part;
      // NAME[K]: element K (from 0) of an array, e.g. of tables: loads[0].history.amplitude.
      long index = -1;
      if (const size_t open = part.find('['); open != std::string::npos && part.back() == ']') {
        const std::string digits = part.substr(open + 1, part.size() - open - 2);
        if (digits.empty() || digits.size() > 9 ||
            digits.find_first_not_of("0123456789") != std::string::npos)
          throw InputError(option + ": " + path + ": the index in [] must be a number from 0");
        index = std::stol(digits);
        part = part.substr(0, open);
      }
      if (!table->is_table() || table->as_table().count(part) == 0)
        throw InputError(option + ": " + name + " has no key " + path +
                         " (--set changes a key that the file has)");
      toml::value* at = &table->as_table().at(part);
      if (index >= 0) {
        if (!at->is_array() || index >= static_cast<long>(at->as_array().size()))
          throw InputError(option + ": " + name + " has no " + path + " (" + part +
                           (at->is_array() ? " has " + std::to_string(at->as_array().size()) +
                                                 " elements, from 0)"
                                           : " is not an array)"));
        at = &at->as_array()[static_cast<size_t>(index)];
      }
      toml::value& next = *at;
      if (dot == std::string::npos) {
        if (next.is_table())
          throw InputError(option + ": " + path + " is a section; give one of its keys");
        check_encoding(text, option);
        toml::value parsed;
        try {
          std::istringstream is("value = " + text + "\n");
          parsed = toml::parse(is, option);
        } catch (const std::exception& e) {
          throw InputError(option + ": the value is not TOML (strings need quotes): " + text);
        }
        next = parsed.as_table().at("value");
        break;
      }
      table = &next;
      start = dot + 1;
    }
  }
}

namespace {

constexpr const char* kRecordedSet = "#@set ";

/// Splits a recorded text into its recorded --set changes (the leading "#@set K=V" lines after the
/// first comment line) and the file's text below them; a text without them is the file itself.
void split_recorded(const std::string& text, std::vector<std::string>& sets, std::string& body) {
  sets.clear();
  body = text;
  if (text.rfind(kRecordedHeader, 0) != 0) return;
  size_t pos = text.find('\n');
  while (pos != std::string::npos &&
         text.compare(pos + 1, std::strlen(kRecordedSet), kRecordedSet) == 0) {
    const size_t start = pos + 1 + std::strlen(kRecordedSet), end = text.find('\n', start);
    sets.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    pos = end;
  }
  body = pos == std::string::npos ? std::string() : text.substr(pos + 1);
}

}  // namespace

std::string effective_text(const std::string& text, const std::vector<std::string>& sets,
                           const std::string& name) {
  std::vector<std::string> all;
  std::string body;
  split_recorded(text, all, body);
  all.insert(all.end(), sets.begin(), sets.end());
  if (all.empty()) return text;
  std::ostringstream os;
  os << kRecordedHeader << " " << name << ", with these --set changes applied on top:\n";
  for (const std::string& s : all) os << kRecordedSet << s << "\n";
  os << body;
  return os.str();
}

Document parse_with_overrides(const std::string& text, const std::string& name,
                              const std::vector<std::string>& sets) {
  Document d;
  std::vector<std::string> recorded;
  std::string body;
  split_recorded(text, recorded, body);
  d.root = parse(body, name);
  apply_overrides(d.root, recorded, name + " (a recorded --set)");
  apply_overrides(d.root, sets, name);
  d.text = effective_text(text, sets, name);
  return d;
}

IntegratorInput read_integrator(const toml::value& section, const std::string& name) {
  TableReader t(section, name, "integrator", kIntegratorKeys);
  IntegratorInput g;
  g.rho_inf = t.real("rho_inf");
  t.require(g.rho_inf >= 0 && g.rho_inf <= 1, "rho_inf",
            "must lie in [0, 1], got " + fmt(g.rho_inf));
  g.step = t.real("step");
  t.require(g.step > 0, "step", "must be > 0 s, got " + fmt(g.step));
  g.t_end = t.real("t_end");
  t.require(g.t_end > 0, "t_end", "must be > 0 s, got " + fmt(g.t_end));
  t.require(g.t_end / g.step <= 1e10, "step",
            "t_end / step = " + fmt(g.t_end / g.step) + " steps is more than 1e10");
  return g;
}

std::vector<std::pair<std::string, const toml::value*>> in_file_order(const toml::value& table) {
  std::vector<std::pair<std::string, const toml::value*>> out;
  for (const auto& kv : table.as_table()) out.emplace_back(kv.first, &kv.second);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto la = a.second->location().line(), lb = b.second->location().line();
    return la != lb ? la < lb : a.first < b.first;
  });
  return out;
}

}  // namespace gmp::toml_input
