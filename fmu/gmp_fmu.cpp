// gmp-fmu: packages a GMP database and the runtime into an FMI 3.0 co-simulation FMU.
//
// Usage:
//   build/bin/gmp-fmu DB.h5 -o NAME.fmu [--binary PATH]
// Sample run:
//   build/bin/gmp-fmu results/reduced_mechanisms/crank_C_2.h5 -o results/fmu/slider_crank.fmu
//
// The FMU is a zip archive with
//   modelDescription.xml            FMI 3.0: the variables of fmu/fmu_layout.hpp (time, the
//                                   parameters integrator.h and integrator.rho_inf with the
//                                   database's defaults, a free coordinate's start values, the
//                                   database's named inputs and outputs, the rigid coordinate and
//                                   its rate), units, the instantiation token (a digest of the
//                                   database), the default experiment
//   binaries/x86_64-linux/NAME.so   fmu/gmp_fmu_binary.cpp on the static runtime: it needs serial
//                                   HDF5 and the C/C++ runtime libraries only (--binary: another
//                                   build of it; default: gmp_fmu.so in ../lib next to gmp-fmu)
//   resources/database.h5           the database
// NAME, the file's stem, is the model identifier: a C identifier. The FMU is written under a
// temporary name and renamed when complete; a failed run leaves nothing. Exit codes: 0 success,
// 1 a failure while writing, 2 a bad command line or database.
#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <hdf5.h>
#include <CLI/CLI.hpp>

#include "common/error.hpp"
#include "fmu/fmu_layout.hpp"
#include "gmp_runtime.h"

namespace {

namespace fs = std::filesystem;
using gmp::fmu::Variable;

std::string xml_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    switch (c) {
      case '&':
        r += "&amp;";
        break;
      case '<':
        r += "&lt;";
        break;
      case '>':
        r += "&gt;";
        break;
      case '"':
        r += "&quot;";
        break;
      case '\'':
        r += "&apos;";
        break;
      default:
        r += c;
    }
  }
  return r;
}

std::string number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

/// The FMI unit name of a database unit ("N m" is "N.m") and its SI base-unit exponents.
struct Unit {
  std::string name, base;
};
Unit fmi_unit(const std::string& u) {
  static const std::map<std::string, Unit> known = {
      {"m", {"m", "m=\"1\""}},
      {"m/s", {"m/s", "m=\"1\" s=\"-1\""}},
      {"m/s2", {"m/s2", "m=\"1\" s=\"-2\""}},
      {"rad", {"rad", "rad=\"1\""}},
      {"rad/s", {"rad/s", "rad=\"1\" s=\"-1\""}},
      {"rad/s2", {"rad/s2", "rad=\"1\" s=\"-2\""}},
      {"s", {"s", "s=\"1\""}},
      {"N", {"N", "kg=\"1\" m=\"1\" s=\"-2\""}},
      {"N m", {"N.m", "kg=\"1\" m=\"2\" s=\"-2\""}},
      {"J", {"J", "kg=\"1\" m=\"2\" s=\"-2\""}},
  };
  const auto it = known.find(u);
  return it != known.end() ? it->second : Unit{u, ""};
}

/// "free coordinate phi1", "imposed coordinates theta1, theta2", "coordinates theta1 (imposed),
/// theta2 (free)".
std::string coordinates_text(const gmp::fmu::Layout& l) {
  const size_t S = l.coordinates.size();
  const size_t n_free = static_cast<size_t>(std::count(l.free.begin(), l.free.end(), true));
  const bool mixed = n_free > 0 && n_free < S;
  std::string t = mixed ? "" : (n_free ? "free " : "imposed ");
  t += S > 1 ? "coordinates " : "coordinate ";
  for (size_t i = 0; i < S; ++i) {
    t += (i ? ", " : "") + xml_escape(l.coordinates[i]);
    if (mixed) t += l.free[i] ? " (free)" : " (imposed)";
  }
  return t;
}

std::string model_description(const gmp::fmu::Layout& l, gmp_runtime* rt, const std::string& id,
                              const std::string& token) {
  using Cz = Variable::Causality;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"" << xml_escape(id) << "\"\n"
    << "  description=\"GMP reduced model (" << gmp_n_modes(rt) << " modes, " << coordinates_text(l)
    << ") built by gmp-build\"\n"
    << "  generationTool=\"gmp-fmu\" instantiationToken=\"" << token
    << "\" variableNamingConvention=\"structured\">\n\n"
    << "  <CoSimulation modelIdentifier=\"" << xml_escape(id)
    << "\" canHandleVariableCommunicationStepSize=\"" << (l.imposed ? "false" : "true")
    << "\" fixedInternalStepSize=\"" << number(l.h)
    << "\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"false\" "
       "canSerializeFMUState=\"false\" hasEventMode=\"false\"/>\n\n";
  // Units, each once.
  std::map<std::string, std::string> units;
  for (const Variable& v : l.variables)
    if (v.units != "1") units.emplace(fmi_unit(v.units).name, fmi_unit(v.units).base);
  x << "  <UnitDefinitions>\n";
  for (const auto& [name, base] : units) {
    x << "    <Unit name=\"" << xml_escape(name) << "\"";
    if (base.empty())
      x << "/>\n";
    else
      x << "><BaseUnit " << base << "/></Unit>\n";
  }
  x << "  </UnitDefinitions>\n\n"
    << "  <LogCategories>\n    <Category name=\"logStatusError\" description=\"errors: misuse, a "
       "step the runtime "
       "refuses\"/>\n  </LogCategories>\n\n"
    << "  <DefaultExperiment startTime=\"0\" stopTime=\"" << number(l.stop_time) << "\" stepSize=\""
    << number(l.h) << "\"/>\n\n  <ModelVariables>\n";
  for (size_t vr = 0; vr < l.variables.size(); ++vr) {
    const Variable& v = l.variables[vr];
    x << "    <Float64 name=\"" << xml_escape(v.name) << "\" valueReference=\"" << vr << "\"";
    switch (v.causality) {
      case Cz::independent:
        x << " causality=\"independent\" variability=\"continuous\"";
        break;
      case Cz::parameter:
        x << " causality=\"parameter\" variability=\"fixed\" initial=\"exact\"";
        break;
      case Cz::input:
        x << " causality=\"input\" variability=\"continuous\"";
        break;
      case Cz::output:
        x << " causality=\"output\" variability=\"continuous\" initial=\"calculated\"";
        break;
    }
    if (v.units != "1") x << " unit=\"" << xml_escape(fmi_unit(v.units).name) << "\"";
    if (v.has_start) x << " start=\"" << number(v.start) << "\"";
    x << " description=\"" << xml_escape(v.description) << "\"/>\n";
  }
  x << "  </ModelVariables>\n\n  <ModelStructure>\n";
  for (size_t vr = 0; vr < l.variables.size(); ++vr)
    if (l.variables[vr].causality == Cz::output)
      x << "    <Output valueReference=\"" << vr << "\"/>\n";
  for (size_t vr = 0; vr < l.variables.size(); ++vr)
    if (l.variables[vr].causality == Cz::output)
      x << "    <InitialUnknown valueReference=\"" << vr << "\"/>\n";
  x << "  </ModelStructure>\n\n</fmiModelDescription>\n";
  return x.str();
}

/// A zip archive written under a temporary name and renamed by commit(); removed otherwise.
class ZipWriter {
 public:
  explicit ZipWriter(const std::string& path)
      : path_(path), tmp_(path + ".tmp." + std::to_string(getpid())) {
    int err = 0;
    z_ = zip_open(tmp_.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!z_) {
      zip_error_t e;
      zip_error_init_with_code(&e, err);
      const std::string what = zip_error_strerror(&e);
      zip_error_fini(&e);
      throw gmp::InputError(path + ": cannot be created (" + what + ")");
    }
  }
  ~ZipWriter() {
    if (z_) zip_discard(z_);
    if (!committed_) std::remove(tmp_.c_str());
  }
  void add_directory(const std::string& name) {
    if (zip_dir_add(z_, name.c_str(), ZIP_FL_ENC_UTF_8) < 0) fail(name);
  }
  void add_text(const std::string& name, const std::string& text) {
    texts_.push_back(text);  // libzip reads the buffer at zip_close
    zip_source_t* s = zip_source_buffer(z_, texts_.back().data(), texts_.back().size(), 0);
    if (!s || zip_file_add(z_, name.c_str(), s, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) < 0) {
      if (s) zip_source_free(s);
      fail(name);
    }
  }
  void add_file(const std::string& name, const std::string& file) {
    if (!fs::is_regular_file(file))
      throw gmp::InputError(file + ": no such file (for " + name + " in " + path_ + ")");
    zip_source_t* s = zip_source_file(z_, file.c_str(), 0, 0);
    if (!s || zip_file_add(z_, name.c_str(), s, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) < 0) {
      if (s) zip_source_free(s);
      fail(name);
    }
  }
  void commit() {
    if (zip_close(z_) < 0) fail("(closing)");
    z_ = nullptr;
    fs::rename(tmp_, path_);
    committed_ = true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw gmp::Error(path_ + ": " + what + ": " + zip_strerror(z_));
  }
  std::string path_, tmp_;
  zip_t* z_ = nullptr;
  bool committed_ = false;
  std::vector<std::string> texts_;
};

/// gmp_fmu.so in ../lib next to this executable (the build tree's and an installation's layout).
std::string default_binary() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("gmp_fmu.so")
            : (exe.parent_path().parent_path() / "lib" / "gmp_fmu.so").string();
}

}  // namespace

int main(int argc, char** argv) {
  // 1. Command line.
  CLI::App app{
      "gmp-fmu: packages a GMP database and the runtime into an FMI 3.0 co-simulation FMU"};
  std::string db_path, out_path, binary = default_binary();
  app.add_option("database", db_path, "GMP database (HDF5) from gmp-build")->required();
  app.add_option("-o,--output", out_path,
                 "the FMU to write, NAME.fmu (NAME: a C identifier, the model identifier)")
      ->required();
  app.add_option("--binary", binary,
                 "the FMU binary to package (default: gmp_fmu.so in ../lib next to gmp-fmu)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the runtime reports failures in its own messages

  try {
    // 2. The model identifier, from the file name.
    const fs::path out(out_path);
    const std::string id = out.stem().string();
    if (out.extension() != ".fmu")
      throw gmp::InputError(out_path + ": the FMU's name must end in .fmu");
    if (!std::regex_match(id, std::regex("[A-Za-z_][A-Za-z0-9_]*")))
      throw gmp::InputError(
          out_path + ": the name '" + id +
          "' is the FMU's model identifier and must be a C identifier (letters, digits, _)");

    // 3. The database, through the runtime (every check of gmp_open), and its variables.
    char err[1024];
    gmp_runtime* rt = nullptr;
    if (gmp_open(db_path.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err) != GMP_OK)
      throw gmp::InputError(err);
    struct Closer {
      gmp_runtime* rt;
      ~Closer() { gmp_close(&rt); }
    } closer{rt};
    const gmp::fmu::Layout layout = gmp::fmu::layout(rt, db_path);
    const std::string xml =
        model_description(layout, rt, id, gmp::fmu::instantiation_token(db_path));

    // 4. The archive.
    ZipWriter zip(out_path);
    zip.add_text("modelDescription.xml", xml);
    zip.add_directory("binaries");
    zip.add_directory("binaries/x86_64-linux");
    zip.add_file("binaries/x86_64-linux/" + id + ".so", binary);
    zip.add_directory("resources");
    zip.add_file("resources/database.h5", db_path);
    zip.commit();
    std::fprintf(
        stderr,
        "gmp-fmu: wrote %s (%zu variables: %d inputs, %d outputs + %d coordinates; h = %g s)\n",
        out_path.c_str(), layout.variables.size(), gmp_n_inputs(rt), layout.n_outputs,
        gmp_n_coordinates(rt), layout.h);
    return 0;
  } catch (const gmp::InputError& e) {
    std::fprintf(stderr, "gmp-fmu: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gmp-fmu: error: %s\n", e.what());
    return 1;
  }
}
