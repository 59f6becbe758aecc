// gmp's FMI 3.0 FMU through a small importer: gmp-fmu packages a database, the importer unzips it
// (libzip), reads modelDescription.xml (libxml2) and checks it against the standard's rules that it
// can check, loads the binary with dlopen, runs a case through the fmi3* functions and compares
// every output bitwise with the same run through the runtime's C API. Also: two instances in one
// process, the binary's dependencies and exports, and misuse (each must give fmi3Error and a
// logged message, never a crash).
#include <dlfcn.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <zip.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fmu/fmi3.h"
#include "gmp_runtime.h"

namespace fs = std::filesystem;

namespace {

const std::string kDb = GMP_DB_DIR;
const std::string kBin = GMP_BIN_DIR;

std::string run(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int rc = pclose(p);
  return rc == 0 ? out : "FAILED(" + std::to_string(rc) + "): " + out;
}

/// Extracts every entry of a zip archive below dir.
void unzip(const std::string& archive, const fs::path& dir) {
  int err = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  ASSERT_NE(z, nullptr) << archive << ": zip_open error " << err;
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    const std::string name = zip_get_name(z, i, 0);
    const fs::path target = dir / name;
    if (!name.empty() && name.back() == '/') {
      fs::create_directories(target);
      continue;
    }
    fs::create_directories(target.parent_path());
    zip_file_t* f = zip_fopen_index(z, i, 0);
    ASSERT_NE(f, nullptr) << name;
    std::ofstream out(target, std::ios::binary);
    char buf[1 << 16];
    zip_int64_t n;
    while ((n = zip_fread(f, buf, sizeof buf)) > 0) out.write(buf, n);
    zip_fclose(f);
  }
  zip_close(z);
}

struct XmlVariable {
  std::string name, causality, variability, initial, unit;
  fmi3ValueReference vr = 0;
  bool has_start = false;
  double start = 0.0;
};

/// What the importer reads from modelDescription.xml.
struct Description {
  std::map<std::string, std::string> root, cosim, experiment;
  std::vector<XmlVariable> variables;
  std::vector<fmi3ValueReference> outputs, initial_unknowns;
  std::set<std::string> units;
  int independent_count = 0;
  const XmlVariable& by_name(const std::string& name) const {
    for (const auto& v : variables)
      if (v.name == name) return v;
    throw std::runtime_error("no variable " + name);
  }
};

std::map<std::string, std::string> attributes(xmlNode* n) {
  std::map<std::string, std::string> a;
  for (xmlAttr* p = n->properties; p; p = p->next) {
    xmlChar* v = xmlNodeListGetString(n->doc, p->children, 1);
    a[reinterpret_cast<const char*>(p->name)] = v ? reinterpret_cast<const char*>(v) : "";
    xmlFree(v);
  }
  return a;
}

Description read_description(const fs::path& file) {
  Description d;
  xmlDoc* doc = xmlReadFile(file.c_str(), nullptr, XML_PARSE_NONET);
  if (!doc) throw std::runtime_error(file.string() + ": not well-formed XML");
  xmlNode* root = xmlDocGetRootElement(doc);
  d.root = attributes(root);
  auto is = [](xmlNode* n, const char* name) {
    return n->type == XML_ELEMENT_NODE &&
           std::strcmp(reinterpret_cast<const char*>(n->name), name) == 0;
  };
  for (xmlNode* n = root->children; n; n = n->next) {
    if (is(n, "CoSimulation")) d.cosim = attributes(n);
    if (is(n, "DefaultExperiment")) d.experiment = attributes(n);
    if (is(n, "UnitDefinitions"))
      for (xmlNode* u = n->children; u; u = u->next)
        if (is(u, "Unit")) d.units.insert(attributes(u)["name"]);
    if (is(n, "ModelVariables"))
      for (xmlNode* v = n->children; v; v = v->next) {
        if (v->type != XML_ELEMENT_NODE) continue;
        EXPECT_TRUE(is(v, "Float64")) << "a variable of type " << v->name;
        auto a = attributes(v);
        XmlVariable x;
        x.name = a["name"], x.causality = a["causality"], x.variability = a["variability"];
        x.initial = a["initial"], x.unit = a["unit"];
        x.vr = static_cast<fmi3ValueReference>(std::stoul(a.at("valueReference")));
        if (a.count("start")) x.has_start = true, x.start = std::stod(a["start"]);
        if (x.causality == "independent") ++d.independent_count;
        d.variables.push_back(x);
      }
    if (is(n, "ModelStructure"))
      for (xmlNode* s = n->children; s; s = s->next) {
        if (is(s, "Output")) d.outputs.push_back(std::stoul(attributes(s)["valueReference"]));
        if (is(s, "InitialUnknown"))
          d.initial_unknowns.push_back(std::stoul(attributes(s)["valueReference"]));
      }
  }
  xmlFreeDoc(doc);
  return d;
}

/// The FMI functions the importer calls, resolved with dlsym.
struct Fmi {
  void* handle = nullptr;
#define GMP_FMI_FN(name) decltype(&::name) name = nullptr;
  GMP_FMI_FN(fmi3GetVersion)
  GMP_FMI_FN(fmi3InstantiateCoSimulation)
  GMP_FMI_FN(fmi3InstantiateModelExchange)
  GMP_FMI_FN(fmi3FreeInstance)
  GMP_FMI_FN(fmi3EnterInitializationMode)
  GMP_FMI_FN(fmi3ExitInitializationMode)
  GMP_FMI_FN(fmi3Terminate)
  GMP_FMI_FN(fmi3Reset)
  GMP_FMI_FN(fmi3GetFloat64)
  GMP_FMI_FN(fmi3SetFloat64)
  GMP_FMI_FN(fmi3GetInt32)
  GMP_FMI_FN(fmi3DoStep)
  GMP_FMI_FN(fmi3GetFMUState)
#undef GMP_FMI_FN
};

/// The log: every message the FMU sent through the callback, per instance environment.
struct Log {
  std::vector<std::string> messages;
  std::string all() const {
    std::string s;
    for (const auto& m : messages) s += m + "\n";
    return s;
  }
};
void log_callback(fmi3InstanceEnvironment env, fmi3Status, fmi3String category,
                  fmi3String message) {
  static_cast<Log*>(env)->messages.push_back(std::string(category) + ": " + message);
}

/// An FMU packaged from a database, unzipped and loaded.
struct Fmu {
  fs::path dir;
  Description xml;
  Fmi fmi;
  std::string resources;

  Fmu(const std::string& db, const std::string& id) {
    char tmpl[] = "/tmp/gmp_fmu_test_XXXXXX";
    dir = mkdtemp(tmpl);
    const std::string fmu = (dir / (id + ".fmu")).string();
    const std::string out = run(kBin + "/gmp-fmu " + db + " -o " + fmu);
    if (out.rfind("FAILED", 0) == 0) throw std::runtime_error("gmp-fmu: " + out);
    unzip(fmu, dir / "x");
    xml = read_description(dir / "x" / "modelDescription.xml");
    resources = (dir / "x" / "resources").string() + "/";
    const fs::path so =
        dir / "x" / "binaries" / "x86_64-linux" / (xml.cosim.at("modelIdentifier") + ".so");
    fmi.handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!fmi.handle) throw std::runtime_error(std::string("dlopen: ") + dlerror());
#define GMP_FMI_RESOLVE(name)                                                \
  fmi.name = reinterpret_cast<decltype(fmi.name)>(dlsym(fmi.handle, #name)); \
  if (!fmi.name) throw std::runtime_error(so.string() + ": does not export " #name);
    GMP_FMI_RESOLVE(fmi3GetVersion)
    GMP_FMI_RESOLVE(fmi3InstantiateCoSimulation)
    GMP_FMI_RESOLVE(fmi3InstantiateModelExchange)
    GMP_FMI_RESOLVE(fmi3FreeInstance)
    GMP_FMI_RESOLVE(fmi3EnterInitializationMode)
    GMP_FMI_RESOLVE(fmi3ExitInitializationMode)
    GMP_FMI_RESOLVE(fmi3Terminate)
    GMP_FMI_RESOLVE(fmi3Reset)
    GMP_FMI_RESOLVE(fmi3GetFloat64)
    GMP_FMI_RESOLVE(fmi3SetFloat64)
    GMP_FMI_RESOLVE(fmi3GetInt32)
    GMP_FMI_RESOLVE(fmi3DoStep)
    GMP_FMI_RESOLVE(fmi3GetFMUState)
#undef GMP_FMI_RESOLVE
  }
  ~Fmu() {
    if (fmi.handle) dlclose(fmi.handle);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fmi3Instance instantiate(const char* name, Log* log, const std::string& token = "") const {
    return fmi.fmi3InstantiateCoSimulation(
        name, (token.empty() ? xml.root.at("instantiationToken") : token).c_str(),
        resources.c_str(), false, false, false, false, nullptr, 0, log, log_callback, nullptr);
  }
  fmi3ValueReference vr(const std::string& name) const { return xml.by_name(name).vr; }
  std::string so_path() const {
    return (dir / "x" / "binaries" / "x86_64-linux" / (xml.cosim.at("modelIdentifier") + ".so"))
        .string();
  }
};

double get(const Fmu& f, fmi3Instance in, fmi3ValueReference vr) {
  double v = NAN;
  EXPECT_EQ(f.fmi.fmi3GetFloat64(in, &vr, 1, &v, 1), fmi3OK);
  return v;
}
fmi3Status set(const Fmu& f, fmi3Instance in, fmi3ValueReference vr, double v) {
  return f.fmi.fmi3SetFloat64(in, &vr, 1, &v, 1);
}
fmi3Status do_step(const Fmu& f, fmi3Instance in, double t, double H) {
  fmi3Boolean event = true, terminate = true, early = true;
  double last = NAN;
  return f.fmi.fmi3DoStep(in, t, H, true, &event, &terminate, &early, &last);
}

// --- The description: what the standard requires and the importer can check. ---------------------

void check_description(const Fmu& f) {
  const Description& d = f.xml;
  EXPECT_EQ(d.root.at("fmiVersion"), "3.0");
  EXPECT_EQ(d.cosim.count("modelIdentifier"), 1u);
  // The instantiation token has the form of a GUID.
  const std::string token = d.root.at("instantiationToken");
  EXPECT_EQ(token.size(), 38u) << token;
  EXPECT_EQ(token.front(), '{');
  EXPECT_EQ(token.back(), '}');
  EXPECT_EQ(d.independent_count, 1) << "exactly one independent variable";
  std::set<fmi3ValueReference> vrs;
  std::set<std::string> names;
  for (const XmlVariable& v : d.variables) {
    EXPECT_TRUE(vrs.insert(v.vr).second) << "value reference " << v.vr << " twice";
    EXPECT_TRUE(names.insert(v.name).second) << "name " << v.name << " twice";
    // Causality and variability combinations (FMI 3.0, table of section 2.4.7.4).
    if (v.causality == "independent") {
      EXPECT_EQ(v.variability, "continuous") << v.name;
      EXPECT_FALSE(v.has_start) << v.name << ": an independent variable has no start value";
    } else if (v.causality == "parameter") {
      EXPECT_TRUE(v.variability == "fixed" || v.variability == "tunable") << v.name;
      EXPECT_TRUE(v.has_start) << v.name << ": a parameter needs a start value";
      EXPECT_TRUE(v.initial.empty() || v.initial == "exact") << v.name;
    } else if (v.causality == "input") {
      EXPECT_TRUE(v.variability == "continuous" || v.variability == "discrete") << v.name;
      EXPECT_TRUE(v.has_start) << v.name << ": an input needs a start value";
    } else if (v.causality == "output") {
      EXPECT_NE(v.variability, "fixed") << v.name;
      EXPECT_NE(v.variability, "tunable") << v.name;
      EXPECT_TRUE(v.initial == "calculated" || v.initial == "approx" || v.initial == "exact")
          << v.name;
      EXPECT_EQ(v.has_start, v.initial != "calculated")
          << v.name << ": start iff initial is not calculated";
    } else {
      ADD_FAILURE() << v.name << ": causality " << v.causality;
    }
    if (!v.unit.empty()) {
      EXPECT_EQ(d.units.count(v.unit), 1u) << v.name << ": unit " << v.unit << " not defined";
    }
  }
  // Every output is listed in ModelStructure/Output, in the order of ModelVariables, and each with
  // initial = calculated as an InitialUnknown.
  std::vector<fmi3ValueReference> outputs, calculated;
  for (const XmlVariable& v : d.variables)
    if (v.causality == "output") {
      outputs.push_back(v.vr);
      if (v.initial == "calculated") calculated.push_back(v.vr);
    }
  EXPECT_EQ(d.outputs, outputs);
  EXPECT_EQ(d.initial_unknowns, calculated);
  EXPECT_DOUBLE_EQ(std::stod(d.experiment.at("stepSize")), d.by_name("integrator.h").start);
  // Well-formed by xmllint too.
  const std::string lint =
      run("xmllint --noout " + (f.dir / "x" / "modelDescription.xml").string());
  EXPECT_EQ(lint, "") << lint;
}

TEST(Fmu, DescriptionFollowsTheStandardForAFreeAndAnImposedCoordinate) {
  const Fmu m(kDb + "/crank_motor.h5", "crank_M");
  check_description(m);
  const Fmu c(kDb + "/crank_np2.h5", "crank_C");
  check_description(c);
  const Fmu b(kDb + "/1eig_1static.h5", "slider_beam");
  check_description(b);
  // The inputs are the database's, the outputs its outputs and the coordinate's state.
  gmp_runtime* rt = nullptr;
  char err[512];
  ASSERT_EQ(gmp_open((kDb + "/crank_np2.h5").c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err),
            GMP_OK)
      << err;
  for (int k = 0; k < gmp_n_inputs(rt); ++k)
    EXPECT_EQ(c.xml.by_name(std::string("inputs.") + gmp_input_name(rt, k)).causality, "input");
  for (int k = 0; k < gmp_n_outputs(rt); ++k)
    EXPECT_EQ(c.xml.by_name(std::string("outputs.") + gmp_output_name(rt, k)).causality, "output");
  EXPECT_EQ(c.xml.by_name("coordinate.phi1").unit, "rad");
  EXPECT_EQ(c.xml.by_name("integrator.rho_inf").start, gmp_rho_inf(rt));
  EXPECT_EQ(c.xml.cosim.at("canHandleVariableCommunicationStepSize"), "false");
  // A load's amplitude is an input (start: its history at t = 0); gravity is part of the model.
  const Fmu l(kDb + "/crank_loaded.h5", "crank_loaded");
  check_description(l);
  EXPECT_EQ(l.xml.by_name("inputs.push").causality, "input");
  EXPECT_EQ(l.xml.by_name("inputs.push").start, 0.0);
  EXPECT_THROW(l.xml.by_name("inputs.gravity"), std::runtime_error);
  EXPECT_EQ(m.xml.cosim.at("canHandleVariableCommunicationStepSize"), "true");
  gmp_close(&rt);
}

TEST(Fmu, BinaryNeedsSerialHdf5AndTheCRuntimeOnlyAndExportsFmi3Only) {
  const Fmu m(kDb + "/crank_motor.h5", "crank_M");
  const std::string needed = run("readelf -d " + m.so_path());
  std::set<std::string> libs;
  for (size_t p = needed.find("Shared library: ["); p != std::string::npos;
       p = needed.find("Shared library: [", p + 1))
    libs.insert(needed.substr(p + 17, needed.find(']', p) - p - 17));
  const std::set<std::string> allowed = {"libhdf5_serial.so.103", "libstdc++.so.6", "libm.so.6",
                                         "libgcc_s.so.1", "libc.so.6"};
  EXPECT_FALSE(libs.empty()) << needed;
  for (const auto& l : libs) EXPECT_EQ(allowed.count(l), 1u) << "the FMU binary needs " << l;
  const std::string symbols = run("nm -D --defined-only " + m.so_path());
  int fmi3 = 0;
  size_t start = 0;
  for (size_t end; (end = symbols.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = symbols.substr(start, end - start);
    const std::string name = line.substr(line.rfind(' ') + 1);
    EXPECT_EQ(name.rfind("fmi3", 0), 0u) << "exported: " << name;
    fmi3 += name.rfind("fmi3", 0) == 0;
  }
  // Every function of FMI 3.0 (counted from the standard's list): 11 of instantiation and modes, 28
  // getters and setters (13 types and clocks), 10 of dependencies, FMU state and derivatives, 12 of
  // configuration, intervals and discrete states, 10 of model exchange, 3 of co-simulation, 1 of
  // scheduled execution.
  EXPECT_EQ(fmi3, 75) << symbols;
  EXPECT_STREQ(m.fmi.fmi3GetVersion(), "3.0");
}

// --- Runs against the C API. ------------------------------------------------------------------------

/// The reference for any number of coordinates: the same inputs through the general C calls.
/// Returns every step's outputs and each coordinate's θ and θ̇, as the FMU orders its outputs.
std::vector<double> c_api_run_general(const std::string& db,
                                      const std::vector<std::vector<double>>& inputs, int substeps,
                                      const std::vector<double>& theta0,
                                      const std::vector<double>& rate0) {
  gmp_runtime* rt = nullptr;
  char err[512];
  EXPECT_EQ(gmp_open(db.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  const int ni = gmp_n_inputs(rt), no = gmp_n_outputs(rt), S = gmp_n_coordinates(rt);
  std::vector<double> rows, y(no), th(S), thd(S);
  auto record = [&] {
    EXPECT_EQ(gmp_get_outputs(rt, y.data(), no), GMP_OK);
    EXPECT_EQ(gmp_get_coordinates(rt, th.data(), thd.data(), S), GMP_OK);
    rows.insert(rows.end(), y.begin(), y.end());
    for (int i = 0; i < S; ++i) rows.push_back(th[i]), rows.push_back(thd[i]);
  };
  for (int k = 0; k < ni; ++k) gmp_set_input(rt, k, inputs[0][k]);
  EXPECT_EQ(gmp_reset_coordinates(rt, 0.0, theta0.data(), rate0.data(), S), GMP_OK)
      << gmp_error_message(rt);
  record();
  for (size_t n = 1; n < inputs.size(); ++n) {
    for (int s = 0; s < substeps; ++s) {
      for (int k = 0; k < ni; ++k) EXPECT_EQ(gmp_set_input(rt, k, inputs[n][k]), GMP_OK);
      EXPECT_EQ(gmp_step(rt), GMP_OK) << gmp_error_message(rt);
    }
    record();
  }
  gmp_close(&rt);
  return rows;
}

/// The FMU's run with the same inputs: inputs[0] during initialization, inputs[n] before the n-th
/// communication step of `substeps` internal steps.
std::vector<double> fmu_run(const Fmu& f, fmi3Instance in,
                            const std::vector<std::vector<double>>& inputs, int substeps,
                            Log& log) {
  std::vector<fmi3ValueReference> in_vr, out_vr;
  for (const auto& v : f.xml.variables) {
    if (v.causality == "input") in_vr.push_back(v.vr);
    if (v.causality == "output") out_vr.push_back(v.vr);
  }
  const double h = get(f, in, f.vr("integrator.h"));
  std::vector<double> rows, y(out_vr.size());
  EXPECT_EQ(f.fmi.fmi3EnterInitializationMode(in, false, 0.0, 0.0, false, 0.0), fmi3OK)
      << log.all();
  EXPECT_EQ(f.fmi.fmi3SetFloat64(in, in_vr.data(), in_vr.size(), inputs[0].data(), in_vr.size()),
            fmi3OK);
  EXPECT_EQ(f.fmi.fmi3ExitInitializationMode(in), fmi3OK) << log.all();
  EXPECT_EQ(f.fmi.fmi3GetFloat64(in, out_vr.data(), out_vr.size(), y.data(), y.size()), fmi3OK);
  rows.insert(rows.end(), y.begin(), y.end());
  double t = 0.0;
  for (size_t n = 1; n < inputs.size(); ++n) {
    EXPECT_EQ(f.fmi.fmi3SetFloat64(in, in_vr.data(), in_vr.size(), inputs[n].data(), in_vr.size()),
              fmi3OK);
    EXPECT_EQ(do_step(f, in, t, substeps * h), fmi3OK) << log.all();
    t += substeps * h;
    EXPECT_EQ(f.fmi.fmi3GetFloat64(in, out_vr.data(), out_vr.size(), y.data(), y.size()), fmi3OK);
    rows.insert(rows.end(), y.begin(), y.end());
  }
  EXPECT_NEAR(get(f, in, f.vr("time")), t, 1e-12);
  EXPECT_EQ(f.fmi.fmi3Terminate(in), fmi3OK);
  return rows;
}

/// A host torque on the free crank: held over communication steps, varying between them.
std::vector<std::vector<double>> torques(int n, double amplitude) {
  std::vector<std::vector<double>> u;
  for (int k = 0; k <= n; ++k) u.push_back({amplitude * std::sin(0.05 * k)});
  return u;
}

/// The imposed crank: θ = 5000 t² (θ̇ = 10⁴ t, θ̈ = 10⁴ rad/s²), at the end of each step.
std::vector<std::vector<double>> crank_motion(int n, double h) {
  std::vector<std::vector<double>> u;
  for (int k = 0; k <= n; ++k) {
    const double t = k * h;
    u.push_back({5000.0 * t * t, 1e4 * t, 1e4});
  }
  return u;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(Fmu, FreeCoordinateRunEqualsTheCApiBitwise) {
  const std::string db = kDb + "/crank_motor.h5";
  const Fmu f(db, "crank_M");
  Log log;
  fmi3Instance in = f.instantiate("M", &log);
  ASSERT_NE(in, nullptr) << log.all();
  // Start values: what the FMU reports before initialization is what the XML says.
  for (const auto& v : f.xml.variables)
    if (v.has_start) {
      EXPECT_EQ(get(f, in, v.vr), v.start) << v.name;
    }
  const double th0 = f.xml.by_name("start.phi1").start,
               thd0 = f.xml.by_name("start.phi1_dot").start;
  for (int substeps : {1, 4}) {
    const auto u = torques(300 / substeps, 0.5);
    const std::vector<double> a = fmu_run(f, in, u, substeps, log);
    const std::vector<double> b = c_api_run_general(db, u, substeps, {th0}, {thd0});
    EXPECT_TRUE(bitwise_equal(a, b)) << "communication steps of " << substeps << " h";
    // The crank turned under its motor (a run that did something).
    EXPECT_GT(a[a.size() - 2], 0.01) << "phi1 at the end";
    ASSERT_EQ(f.fmi.fmi3Reset(in), fmi3OK);
  }
  f.fmi.fmi3FreeInstance(in);
  EXPECT_TRUE(log.messages.empty()) << log.all();
}

TEST(Fmu, ImposedCoordinateRunEqualsTheCApiBitwise) {
  const std::string db = kDb + "/crank_np2.h5";
  const Fmu f(db, "crank_C");
  Log log;
  fmi3Instance in = f.instantiate("C", &log);
  ASSERT_NE(in, nullptr) << log.all();
  const double h = get(f, in, f.vr("integrator.h"));
  const auto u = crank_motion(400, h);
  const std::vector<double> a = fmu_run(f, in, u, 1, log);
  const std::vector<double> b = c_api_run_general(db, u, 1, {0.0}, {0.0});
  EXPECT_TRUE(bitwise_equal(a, b));
  // The coordinate outputs are the imposed motion.
  const size_t row = a.size() / u.size();
  EXPECT_EQ(a[a.size() - 2], u.back()[0]);
  EXPECT_EQ(a[a.size() - 1], u.back()[1]);
  EXPECT_EQ(row, f.xml.outputs.size());
  f.fmi.fmi3FreeInstance(in);

  // With gravity and a load whose amplitude is the fourth input.
  const std::string dbl = kDb + "/crank_loaded.h5";
  const Fmu fl(dbl, "crank_loaded");
  fmi3Instance il = fl.instantiate("loaded", &log);
  ASSERT_NE(il, nullptr) << log.all();
  auto ul = crank_motion(400, h);
  for (size_t k = 0; k < ul.size(); ++k) ul[k].push_back(0.5 + 0.5 * std::sin(0.01 * k));
  const std::vector<double> al = fmu_run(fl, il, ul, 1, log);
  EXPECT_TRUE(bitwise_equal(al, c_api_run_general(dbl, ul, 1, {0.0}, {0.0})));
  EXPECT_FALSE(bitwise_equal(al, a)) << "the loads change the outputs";
  fl.fmi.fmi3FreeInstance(il);
}

TEST(Fmu, TwoInstancesInOneProcessAreIndependent) {
  const std::string db = kDb + "/crank_motor.h5";
  const Fmu f(db, "crank_M");
  Log log_a, log_b;
  fmi3Instance a = f.instantiate("a", &log_a), b = f.instantiate("b", &log_b);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  const double th0 = f.xml.by_name("start.phi1").start,
               thd0 = f.xml.by_name("start.phi1_dot").start;
  // Different inputs, and b starts from another angle; steps interleaved.
  const auto ua = torques(200, 0.5), ub = torques(200, -2.0);
  ASSERT_EQ(set(f, b, f.vr("start.phi1"), 1.0), fmi3OK);
  const double h = get(f, a, f.vr("integrator.h"));
  const fmi3ValueReference force = f.vr("inputs.phi1_force");
  std::vector<fmi3ValueReference> out_vr = f.xml.outputs;
  std::vector<double> ra, rb, y(out_vr.size());
  for (fmi3Instance in : {a, b}) {
    ASSERT_EQ(f.fmi.fmi3EnterInitializationMode(in, false, 0.0, 0.0, false, 0.0), fmi3OK);
    ASSERT_EQ(set(f, in, force, in == a ? ua[0][0] : ub[0][0]), fmi3OK);
    ASSERT_EQ(f.fmi.fmi3ExitInitializationMode(in), fmi3OK);
  }
  auto record = [&](fmi3Instance in, std::vector<double>& r) {
    ASSERT_EQ(f.fmi.fmi3GetFloat64(in, out_vr.data(), out_vr.size(), y.data(), y.size()), fmi3OK);
    r.insert(r.end(), y.begin(), y.end());
  };
  record(a, ra), record(b, rb);
  for (size_t n = 1; n < ua.size(); ++n) {
    const double t = (n - 1) * h;
    ASSERT_EQ(set(f, a, force, ua[n][0]), fmi3OK);
    ASSERT_EQ(set(f, b, force, ub[n][0]), fmi3OK);
    ASSERT_EQ(do_step(f, a, t, h), fmi3OK);
    ASSERT_EQ(do_step(f, b, t, h), fmi3OK);
    record(a, ra), record(b, rb);
  }
  EXPECT_TRUE(bitwise_equal(ra, c_api_run_general(db, ua, 1, {th0}, {thd0})));
  EXPECT_TRUE(bitwise_equal(rb, c_api_run_general(db, ub, 1, {1.0}, {thd0})));
  EXPECT_FALSE(bitwise_equal(ra, rb));
  f.fmi.fmi3FreeInstance(a);
  f.fmi.fmi3FreeInstance(b);
}

// --- Misuse: fmi3Error and a logged message, never a crash. ------------------------------------------

bool logged(const Log& log, const std::string& part) {
  for (const auto& m : log.messages)
    if (m.find(part) != std::string::npos) return true;
  return false;
}

/// The database's stored scenario at the communication points n H, n = 0 … steps (every input),
/// and its start; a host torque sin(0.05 n) × `torque` added on each free coordinate's force.
std::vector<std::vector<double>> scenario_inputs(const std::string& db, int steps, double H,
                                                 double torque, std::vector<double>* theta0,
                                                 std::vector<double>* rate0) {
  gmp_runtime* rt = nullptr;
  char err[512];
  EXPECT_EQ(gmp_open(db.c_str(), GMP_INTERP_LINEAR, &rt, err, sizeof err), GMP_OK) << err;
  const int S = gmp_n_coordinates(rt);
  theta0->assign(S, 0.0), rate0->assign(S, 0.0);
  EXPECT_EQ(gmp_scenario_start(rt, theta0->data(), rate0->data(), S), GMP_OK);
  std::vector<std::vector<double>> u;
  for (int n = 0; n <= steps; ++n) {
    std::vector<double> row(gmp_n_inputs(rt));
    EXPECT_EQ(gmp_scenario_inputs(rt, n * H, row.data(), row.size()), GMP_OK);
    for (size_t k = 0; k < row.size(); ++k)
      if (std::string(gmp_input_name(rt, static_cast<int>(k))).find("_force") != std::string::npos)
        row[k] += torque * std::sin(0.05 * n);
    u.push_back(row);
  }
  gmp_close(&rt);
  return u;
}

TEST(Fmu, SeveralCoordinatesFreeOrImposedRunAsTheCApiBitwise) {
  // Case S: the two-link arm's joints both free, each servo tracking the stored reference, plus a
  // host torque on each; communication steps of h and of 4h.
  const std::string db = kDb + "/arm_servo.h5";
  const Fmu f(db, "arm_S");
  check_description(f);
  EXPECT_EQ(f.xml.by_name("coordinate.theta2").unit, "rad");
  EXPECT_EQ(f.xml.by_name("coordinate.theta1_dot").unit, "rad/s");
  EXPECT_EQ(f.xml.by_name("inputs.theta2_force").unit, "N.m");
  EXPECT_NEAR(f.xml.by_name("start.theta1").start, -M_PI / 2, 1e-12);
  EXPECT_EQ(f.xml.by_name("start.theta2").start, 0.0);
  EXPECT_EQ(f.xml.cosim.at("canHandleVariableCommunicationStepSize"), "true");
  Log log;
  fmi3Instance in = f.instantiate("S", &log);
  ASSERT_NE(in, nullptr) << log.all();
  const double h = get(f, in, f.vr("integrator.h"));
  for (int substeps : {1, 4}) {
    std::vector<double> th0, rate0;
    const auto u = scenario_inputs(db, 800 / substeps, substeps * h, 0.5, &th0, &rate0);
    const std::vector<double> a = fmu_run(f, in, u, substeps, log);
    const std::vector<double> b = c_api_run_general(db, u, substeps, th0, rate0);
    EXPECT_TRUE(bitwise_equal(a, b)) << "communication steps of " << substeps << " h";
    EXPECT_GT(a[a.size() - 2], 0.003) << "theta2 turned with its servo (reference 0.0071 rad)";
    ASSERT_EQ(f.fmi.fmi3Reset(in), fmi3OK);
  }
  f.fmi.fmi3FreeInstance(in);

  // Case P: both joints imposed, their stored motions at the end of each step.
  const std::string dbp = kDb + "/arm.h5";
  const Fmu p(dbp, "arm_P");
  check_description(p);
  EXPECT_EQ(p.xml.cosim.at("canHandleVariableCommunicationStepSize"), "false");
  EXPECT_THROW(p.xml.by_name("start.theta1"), std::runtime_error) << "no start for imposed ones";
  fmi3Instance ip = p.instantiate("P", &log);
  ASSERT_NE(ip, nullptr) << log.all();
  std::vector<double> th0, rate0;
  const auto u = scenario_inputs(dbp, 800, h, 0.0, &th0, &rate0);
  const std::vector<double> a = fmu_run(p, ip, u, 1, log);
  EXPECT_TRUE(bitwise_equal(a, c_api_run_general(dbp, u, 1, th0, rate0)));
  EXPECT_EQ(a[a.size() - 2], u.back()[3]) << "theta2 is its imposed motion";
  p.fmi.fmi3FreeInstance(ip);
  EXPECT_TRUE(log.messages.empty()) << log.all();
}

TEST(Fmu, MisuseIsAnErrorWithAMessage) {
  const Fmu m(kDb + "/crank_motor.h5", "crank_M");
  const Fmu c(kDb + "/crank_np2.h5", "crank_C");
  Log log;
  // A wrong token, no resources, model exchange.
  EXPECT_EQ(m.instantiate("x", &log, "{00000000-0000-0000-0000-000000000000}"), nullptr);
  EXPECT_TRUE(logged(log, "does not match")) << log.all();
  EXPECT_EQ(m.fmi.fmi3InstantiateCoSimulation("x", m.xml.root.at("instantiationToken").c_str(),
                                              nullptr, false, false, false, false, nullptr, 0, &log,
                                              log_callback, nullptr),
            nullptr);
  EXPECT_EQ(m.fmi.fmi3InstantiateModelExchange("x", "", m.resources.c_str(), false, false, &log,
                                               log_callback),
            nullptr);
  EXPECT_TRUE(logged(log, "co-simulation only"));

  fmi3Instance in = m.instantiate("M", &log);
  ASSERT_NE(in, nullptr);
  const double h = get(m, in, m.vr("integrator.h"));
  log.messages.clear();
  // Out of order: a step before initialization; an output before it.
  EXPECT_EQ(do_step(m, in, 0.0, h), fmi3Error);
  EXPECT_TRUE(logged(log, "fmi3DoStep: not allowed in Instantiated")) << log.all();
  fmi3ValueReference out = m.vr("outputs.w_mid");
  double y = 0.0;
  EXPECT_EQ(m.fmi.fmi3GetFloat64(in, &out, 1, &y, 1), fmi3Error);
  // Unknown value references, setting an output, bad parameter values, a type without variables.
  fmi3ValueReference bad = 9999;
  EXPECT_EQ(m.fmi.fmi3GetFloat64(in, &bad, 1, &y, 1), fmi3Error);
  EXPECT_TRUE(logged(log, "unknown value reference 9999"));
  EXPECT_EQ(set(m, in, out, 1.0), fmi3Error);
  EXPECT_EQ(set(m, in, m.vr("integrator.h"), -1.0), fmi3Error);
  EXPECT_EQ(set(m, in, m.vr("integrator.rho_inf"), 1.5), fmi3Error);
  EXPECT_EQ(set(m, in, m.vr("inputs.phi1_force"), NAN), fmi3Error);
  fmi3Int32 i32 = 0;
  EXPECT_EQ(m.fmi.fmi3GetInt32(in, &bad, 1, &i32, 1), fmi3Error);
  fmi3FMUState state = nullptr;
  EXPECT_EQ(m.fmi.fmi3GetFMUState(in, &state), fmi3Error);
  EXPECT_TRUE(logged(log, "not supported"));
  // After initialization: a parameter is fixed; a step that is not a multiple of h; a wrong time.
  ASSERT_EQ(m.fmi.fmi3EnterInitializationMode(in, false, 0.0, 0.0, false, 0.0), fmi3OK);
  ASSERT_EQ(m.fmi.fmi3ExitInitializationMode(in), fmi3OK);
  EXPECT_EQ(set(m, in, m.vr("integrator.h"), h / 2), fmi3Error);
  EXPECT_TRUE(logged(log, "fixed parameter"));
  EXPECT_EQ(do_step(m, in, 1.0, h), fmi3Error);
  EXPECT_TRUE(logged(log, "currentCommunicationPoint")) << log.all();
  ASSERT_EQ(m.fmi.fmi3Reset(in), fmi3OK);
  ASSERT_EQ(m.fmi.fmi3EnterInitializationMode(in, false, 0.0, 0.0, false, 0.0), fmi3OK);
  ASSERT_EQ(m.fmi.fmi3ExitInitializationMode(in), fmi3OK);
  EXPECT_EQ(do_step(m, in, 0.0, 1.5 * h), fmi3Error);
  EXPECT_TRUE(logged(log, "not a whole multiple")) << log.all();
  m.fmi.fmi3FreeInstance(in);

  // An imposed coordinate's communication step must be h.
  fmi3Instance ic = c.instantiate("C", &log);
  ASSERT_NE(ic, nullptr);
  ASSERT_EQ(c.fmi.fmi3EnterInitializationMode(ic, false, 0.0, 0.0, false, 0.0), fmi3OK);
  ASSERT_EQ(c.fmi.fmi3ExitInitializationMode(ic), fmi3OK);
  EXPECT_EQ(do_step(c, ic, 0.0, 2 * get(c, ic, c.vr("integrator.h"))), fmi3Error);
  EXPECT_TRUE(logged(log, "must be integrator.h")) << log.all();
  c.fmi.fmi3FreeInstance(ic);
}

TEST(Fmu, ThetaOutsideTheGridIsAnErrorAndResetRecovers) {
  // The slider beam's database: θ in [0.15, 0.25] m, not periodic.
  const std::string db = kDb + "/1eig_1static.h5";
  const Fmu f(db, "slider_beam");
  Log log;
  fmi3Instance in = f.instantiate("beam", &log);
  ASSERT_NE(in, nullptr) << log.all();
  const double h = get(f, in, f.vr("integrator.h"));
  ASSERT_EQ(f.fmi.fmi3EnterInitializationMode(in, false, 0.0, 0.0, false, 0.0), fmi3OK);
  ASSERT_EQ(f.fmi.fmi3ExitInitializationMode(in), fmi3OK) << log.all();
  ASSERT_EQ(set(f, in, f.vr("inputs.theta"), 0.30), fmi3OK);
  EXPECT_EQ(do_step(f, in, 0.0, h), fmi3Error);
  EXPECT_TRUE(logged(log,
                     "gmp_set_input: theta = 0.29999999999999999 lies outside the "
                     "database's grid [0.15, 0.25] at t = 2e-05 s"))
      << "the coordinate, its grid and the step's time: " << log.all();
  // The error state: only reset (or free) is allowed, and a run after the reset is as a fresh one.
  EXPECT_EQ(do_step(f, in, 0.0, h), fmi3Error);
  EXPECT_TRUE(logged(log, "error state"));
  ASSERT_EQ(f.fmi.fmi3Reset(in), fmi3OK);
  std::vector<std::vector<double>> u;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * h;
    u.push_back({0.2 + 0.01 * std::sin(100 * t), std::cos(100 * t), -100 * std::sin(100 * t),
                 t > 0 ? 1.0 : 0.0});
  }
  EXPECT_TRUE(bitwise_equal(fmu_run(f, in, u, 1, log), c_api_run_general(db, u, 1, {0.0}, {0.0})));
  f.fmi.fmi3FreeInstance(in);
}

}  // namespace
