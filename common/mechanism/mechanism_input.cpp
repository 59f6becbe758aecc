#include "common/mechanism/mechanism_input.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/error.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

const std::vector<InputTable>& input_tables() {
  using K = std::vector<std::string>;
  static const std::vector<InputTable> tables = {
      {"", "",
       K{"model", "ground", "bodies", "joints", "coordinates", "loads", "force_elements", "outputs",
         "integrator", "reduction"}},
      {"model", "", K{"gravity"}},
      {"ground", "", K{"points"}},
      {"bodies.NAME", "beam",
       K{"type", "formulation", "length", "elements", "youngs_modulus", "density", "area",
         "inertia", "start", "angle"}},
      {"bodies.NAME", "rigid", K{"type", "mass", "inertia", "centre", "angle", "points"}},
      {"bodies.NAME", "point_mass", K{"type", "mass", "position"}},
      {"joints.NAME", "", K{"type", "a", "b", "axis"}},
      {"coordinates.NAME", "", K{"joint", "drive", "motion", "motor", "servo", "spring_damper"}},
      {"coordinates.NAME.motor", "", K{"stall_torque", "no_load_speed"}},
      {"coordinates.NAME.servo", "", K{"kp", "kd"}},
      {"coordinates.NAME.spring_damper", "", K{"stiffness", "damping", "rest"}},
      {"time_function", "", K{"kind", "initial", "amplitude", "frequency", "speed", "duration"}},
      {"loads", "", K{"name", "type", "frame", "force", "moment", "history"}},
      {"force_elements.NAME", "", K{"type", "a", "b", "stiffness", "damping", "rest_length"}},
      {"outputs", "coordinate", K{"name", "kind", "coordinate"}},
      {"outputs", "coordinate_rate", K{"name", "kind", "coordinate"}},
      {"outputs", "drive_torque", K{"name", "kind", "coordinate"}},
      {"outputs", "position", K{"name", "kind", "point", "component", "frame", "rotor"}},
      {"outputs", "displacement", K{"name", "kind", "point", "component", "frame", "rotor"}},
      {"outputs", "chord_deflection", K{"name", "kind", "point", "chord"}},
      {"outputs", "rigid_chain_deviation",
       K{"name", "kind", "point", "component", "origin", "chain", "lengths"}},
      {"outputs", "energy", K{"name", "kind"}},
      {"integrator", "", toml_input::kIntegratorKeys},
      {"reduction", "",
       K{"grid_points", "eigenmodes", "eigen_frequency_max", "inertial_static_modes",
         "static_loads", "participation", "participation_min", "stress_stiffening", "prestress",
         "second_order_outputs", "load_stiffening", "periodic", "range", "grid", "basis",
         "reference"}},
      {"reduction.grid.NAME", "", K{"grid_points", "range", "periodic", "invariant"}},
  };
  return tables;
}

const std::vector<std::string>& input_keys(const std::string& section, const std::string& variant) {
  for (const InputTable& t : input_tables())
    if (t.section == section && t.variant == variant) return t.keys;
  GMP_VERIFY(false, "no input table " << section << " " << variant);
  static const std::vector<std::string> none;
  return none;
}

std::vector<std::string> input_keys_any(const std::string& section) {
  std::vector<std::string> keys;
  for (const InputTable& t : input_tables())
    if (t.section == section)
      for (const std::string& k : t.keys)
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;
}

namespace {

using toml_input::fail_at;
using toml_input::fmt;
using toml_input::TableReader;

constexpr long kMaxElements = 10000000;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "\"" : ", \"") + x + "\"";
  return s;
}

/// One of `names` (by position).
int choice(TableReader& t, const std::string& key, const std::vector<std::string>& names) {
  const std::string v = t.string(key);
  const auto it = std::find(names.begin(), names.end(), v);
  if (it == names.end()) t.fail(key, "unknown value \"" + v + "\"; known: " + join(names));
  return static_cast<int>(it - names.begin());
}

void positive(TableReader& t, const std::string& key, double x, const std::string& unit) {
  t.require(x > 0, key, "must be > 0 " + unit + ", got " + fmt(x));
}
void non_negative(TableReader& t, const std::string& key, double x, const std::string& unit) {
  t.require(x >= 0, key, "must be >= 0 " + unit + ", got " + fmt(x));
}

/// A time function table; `initial_default` applies when the table has no `initial` key.
TimeFunction time_function(const toml::value& v, const std::string& file, const std::string& name,
                           bool* has_initial, double initial_default) {
  TableReader t(v, file, name, input_keys("time_function"));
  TimeFunction f;
  f.kind = static_cast<TimeFunction::Kind>(choice(t, "kind", TimeFunction::kind_names()));
  if (has_initial) *has_initial = t.has("initial");
  f.initial = t.real_or("initial", initial_default);
  const std::vector<std::string> needs = TimeFunction::parameters(f.kind);
  for (const char* k : {"amplitude", "frequency", "speed", "duration"})
    if (t.has(k) && std::find(needs.begin(), needs.end(), k) == needs.end())
      t.fail(k, "is not used by kind \"" + TimeFunction::kind_names()[int(f.kind)] +
                    "\", which takes: initial" + (needs.empty() ? "" : ", " + join(needs)));
  for (const std::string& k : needs) {
    const double x = t.real(k);
    if (k == "amplitude") f.amplitude = x;
    if (k == "frequency") non_negative(t, k, f.frequency = x, "Hz");
    if (k == "speed") f.speed = x;
    if (k == "duration") positive(t, k, f.duration = x, "s");
  }
  return f;
}

/// Checks a frame string against the bodies; fails at `key` of `t` naming what is wrong.
void check_frame(TableReader& t, const std::string& key, const std::string& frame,
                 const MechanismSpec& s, bool beam_only = false) {
  std::string body = frame, point;
  bool at_s = false;
  double arc = 0.0;
  if (const size_t at = frame.find('@'); at != std::string::npos) {
    body = frame.substr(0, at);
    try {
      size_t used = 0;
      arc = std::stod(frame.substr(at + 1), &used);
      t.require(used == frame.size() - at - 1, key,
                "\"" + frame + "\": after @ comes an arc length in m");
    } catch (const std::logic_error&) {
      t.fail(key, "\"" + frame + "\": after @ comes an arc length in m");
    }
    at_s = true;
  } else if (const size_t dot = frame.find('.'); dot != std::string::npos) {
    body = frame.substr(0, dot);
    point = frame.substr(dot + 1);
  }
  if (body == "ground") {
    t.require(!beam_only, key, "must name a beam, got the ground");
    t.require(!at_s, key, "\"" + frame + "\": the ground has named points, not arc lengths");
    if (!point.empty())
      t.require(s.ground_points.count(point) > 0, key,
                "\"" + frame + "\": [ground] points has no point \"" + point + "\"");
    return;
  }
  const auto b = std::find_if(s.bodies.begin(), s.bodies.end(),
                              [&](const BodySpec& x) { return x.name == body; });
  if (b == s.bodies.end()) {
    std::vector<std::string> names = {"ground"};
    for (const BodySpec& x : s.bodies) names.push_back(x.name);
    t.fail(key, "\"" + frame + "\": unknown body \"" + body + "\"; known: " + join(names));
  }
  if (beam_only) {
    t.require(b->type == BodySpec::Type::beam && point.empty() && !at_s, key,
              "must name a beam body (the beam that slides), got \"" + frame + "\"");
    return;
  }
  switch (b->type) {
    case BodySpec::Type::beam:
      if (at_s)
        t.require(
            arc >= 0 && arc <= b->section.length, key,
            "\"" + frame + "\": the arc length must lie in [0, " + fmt(b->section.length) + "] m");
      else
        t.require(point == "start" || point == "end" || point == "mid", key,
                  "\"" + frame + "\": a beam's points are " + body + ".start, " + body + ".end, " +
                      body + ".mid or " + body + "@S (arc length S in m)");
      return;
    case BodySpec::Type::rigid:
      t.require(!at_s, key, "\"" + frame + "\": a rigid body has named points, not arc lengths");
      if (!point.empty())
        t.require(
            b->points.count(point) > 0, key,
            "\"" + frame + "\": body " + body + " has no point \"" + point + "\" (see its points)");
      return;
    case BodySpec::Type::point_mass:
      t.require(point.empty() && !at_s, key,
                "\"" + frame + "\": a point mass is its only point; write \"" + body + "\"");
      return;
  }
}

bool frame_has_angle(const std::string& frame, const MechanismSpec& s) {
  const std::string body = frame.substr(0, frame.find_first_of(".@"));
  for (const BodySpec& b : s.bodies)
    if (b.name == body) return b.type != BodySpec::Type::point_mass;
  return true;  // ground
}

bool valid_name(const std::string& n) {
  return !n.empty() && n.find_first_of(",.@ \t\"") == std::string::npos;
}

/// A points = { NAME = [x, y], ... } table.
std::map<std::string, Point2> read_points(const toml::value& pts, const std::string& file,
                                          const std::string& qualified) {
  std::vector<std::string> known;
  for (const auto& kv : pts.as_table()) known.push_back(kv.first);
  TableReader p(pts, file, qualified, known);
  std::map<std::string, Point2> out;
  for (const std::string& k : known) {
    if (!valid_name(k)) p.fail(k, "a point name may not contain , . @ spaces or quotes");
    out[k] = p.point(k);
  }
  return out;
}

/// A required section of the file's top level.
const toml::value& section(TableReader& top, const std::string& name, const std::string& key) {
  if (!top.has(key)) fail_at(name, toml::source_location(), "[" + key + "]", "missing section");
  return top.table(key);
}

/// [model] and [ground].
void read_model(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [model], [ground]
  if (top.has("model")) {
    TableReader t(section(top, name, "model"), name, "model", input_keys("model"));
    if (t.has("gravity")) s.gravity = t.point("gravity");
  }
  if (top.has("ground")) {
    TableReader t(section(top, name, "ground"), name, "ground", input_keys("ground"));
    if (t.has("points")) s.ground_points = read_points(t.table("points"), name, "ground.points");
  }
}

/// [bodies.NAME].
void read_bodies(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [bodies.NAME]
  {
    const toml::value& bodies = section(top, name, "bodies");
    for (const auto& [bname, v] : toml_input::in_file_order(bodies)) {
      const std::string q = "bodies." + bname;
      if (!v->is_table()) fail_at(name, v->location(), q, "must be a table [" + q + "]");
      if (!valid_name(bname) || bname == "ground")
        fail_at(name, v->location(), q,
                "a body name may not be \"ground\" or contain , . @ spaces or quotes");
      TableReader t0(*v, name, q, input_keys_any("bodies.NAME"));
      BodySpec b;
      b.name = bname;
      b.type = static_cast<BodySpec::Type>(choice(t0, "type", {"beam", "rigid", "point_mass"}));
      TableReader t(*v, name, q, input_keys("bodies.NAME", t0.string("type")));
      if (b.type == BodySpec::Type::beam) {
        const double L = t.real("length");
        positive(t, "length", L, "m");
        const long ne = t.integer("elements");
        t.require(ne >= 1 && ne <= kMaxElements, "elements",
                  "must be an integer in [1, " + std::to_string(kMaxElements) + "], got " +
                      std::to_string(ne));
        const double E = t.real("youngs_modulus"), rho = t.real("density"), A = t.real("area"),
                     I = t.real("inertia");
        positive(t, "youngs_modulus", E, "Pa");
        positive(t, "density", rho, "kg/m^3");
        positive(t, "area", A, "m^2");
        positive(t, "inertia", I, "m^4");
        b.section = {L, static_cast<int>(ne), E * A, E * I, rho * A};
        b.material = {L, static_cast<int>(ne), A, I, rho, E};
        if (t.has("formulation"))
          b.formulation =
              static_cast<BodySpec::Formulation>(choice(t, "formulation", {"ancf", "linear"}));
        b.start = t.point("start");
        b.angle = t.real("angle");
      } else {
        b.mass = t.real("mass");
        non_negative(t, "mass", b.mass, "kg");
        if (b.type == BodySpec::Type::rigid) {
          b.inertia = t.real("inertia");
          non_negative(t, "inertia", b.inertia, "kg m^2");
          b.centre = t.point("centre");
          b.angle = t.real("angle");
          if (t.has("points")) b.points = read_points(t.table("points"), name, q + ".points");
        } else {
          positive(t, "mass", b.mass, "kg");
          b.centre = t.point("position");
        }
      }
      s.bodies.push_back(b);
    }
    if (s.bodies.empty()) fail_at(name, bodies.location(), "[bodies]", "no bodies");
  }
}

/// [joints.NAME].
void read_joints(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [joints.NAME]
  if (top.has("joints")) {
    const toml::value& joints = section(top, name, "joints");
    for (const auto& [jname, v] : toml_input::in_file_order(joints)) {
      const std::string q = "joints." + jname;
      if (!v->is_table()) fail_at(name, v->location(), q, "must be a table [" + q + "]");
      TableReader t(*v, name, q, input_keys("joints.NAME"));
      JointSpec j;
      j.name = jname;
      j.type = static_cast<JointSpec::Type>(
          choice(t, "type", {"revolute", "prismatic", "weld", "sliding"}));
      j.a = t.string("a");
      j.b = t.string("b");
      check_frame(t, "a", j.a, s);
      check_frame(t, "b", j.b, s, j.type == JointSpec::Type::sliding);
      const bool axis = j.type == JointSpec::Type::prismatic || j.type == JointSpec::Type::sliding;
      if (t.has("axis")) {
        t.require(axis, "axis", "only prismatic and sliding joints have an axis");
        j.axis = t.real("axis");
      }
      if (axis)
        t.require(frame_has_angle(j.a, s), "a",
                  "the guide of a " + t.string("type") +
                      " joint must be a frame with an angle (ground, rigid body or beam)");
      s.joints.push_back(j);
    }
  }
}

/// [coordinates.NAME], then the check that every sliding joint has one.
void read_coordinates(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [coordinates.NAME]
  if (top.has("coordinates")) {
    const toml::value& coords = section(top, name, "coordinates");
    std::set<std::string> used_joints;
    for (const auto& [cname, v] : toml_input::in_file_order(coords)) {
      const std::string q = "coordinates." + cname;
      if (!v->is_table()) fail_at(name, v->location(), q, "must be a table [" + q + "]");
      if (!valid_name(cname))
        fail_at(name, v->location(), q, "a coordinate name may not contain , . @ spaces or quotes");
      TableReader t(*v, name, q, input_keys("coordinates.NAME"));
      CoordinateSpec c;
      c.name = cname;
      c.joint = t.string("joint");
      const auto j = std::find_if(s.joints.begin(), s.joints.end(),
                                  [&](const JointSpec& x) { return x.name == c.joint; });
      if (j == s.joints.end()) t.fail("joint", "unknown joint \"" + c.joint + "\"");
      t.require(j->type != JointSpec::Type::weld, "joint", "a weld has no coordinate");
      t.require(used_joints.insert(c.joint).second, "joint",
                "joint " + c.joint + " already has a coordinate");
      if (j->type == JointSpec::Type::revolute)
        t.require(frame_has_angle(j->a, s) && frame_has_angle(j->b, s), "joint",
                  "the angle of revolute joint " + c.joint +
                      " needs frames with an angle (not a point mass)");
      c.drive = static_cast<CoordinateSpec::Drive>(choice(t, "drive", {"imposed", "free"}));
      const bool imposed = c.drive == CoordinateSpec::Drive::imposed;
      if (t.has("motion"))
        c.motion =
            time_function(t.table("motion"), name, q + ".motion", &c.motion_has_initial, 0.0);
      if (t.has("motor")) {
        t.require(!imposed, "motor", "an imposed coordinate has no motor (its drive imposes it)");
        TableReader m(t.table("motor"), name, q + ".motor", input_keys("coordinates.NAME.motor"));
        c.motor = true;
        c.stall_torque = m.real("stall_torque");
        c.no_load_speed = m.real("no_load_speed");
        m.require(c.no_load_speed != 0, "no_load_speed", "must not be 0");
      }
      if (t.has("servo")) {
        t.require(!imposed, "servo", "an imposed coordinate has no servo (its drive imposes it)");
        t.require(t.has("motion"), "servo",
                  "a servo tracks the coordinate's motion = { ... }, which is missing");
        TableReader m(t.table("servo"), name, q + ".servo", input_keys("coordinates.NAME.servo"));
        c.servo = true;
        non_negative(m, "kp", c.kp = m.real("kp"), "N m/rad");
        non_negative(m, "kd", c.kd = m.real("kd"), "N m s/rad");
      }
      if (t.has("spring_damper")) {
        TableReader m(t.table("spring_damper"), name, q + ".spring_damper",
                      input_keys("coordinates.NAME.spring_damper"));
        c.spring = true;
        non_negative(m, "stiffness", c.stiffness = m.real("stiffness"), "(N m/rad or N/m)");
        non_negative(m, "damping", c.damping = m.real("damping"), "(N m s/rad or N s/m)");
        c.rest = m.real_or("rest", 0.0);
      }
      if (imposed)
        t.require(t.has("motion"), "drive",
                  "an imposed coordinate needs motion = { kind = ..., ... }");
      if (!imposed && t.has("motion") && !c.servo)
        t.fail("motion", "a free coordinate uses a motion only for its servo");
      s.coordinates.push_back(c);
    }
  }

  for (const JointSpec& j : s.joints)
    if (j.type == JointSpec::Type::sliding &&
        std::none_of(s.coordinates.begin(), s.coordinates.end(),
                     [&](const CoordinateSpec& c) { return c.joint == j.name; }))
      fail_at(name, top.at("joints").location(), "joints." + j.name,
              "a sliding joint needs a coordinate (the arc length at the guide) in [coordinates]");
}

/// [[loads]].
void read_loads(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [[loads]]
  if (top.has("loads")) {
    const toml::value& loads = top.at("loads");
    if (!loads.is_array()) top.fail("loads", "must be an array of tables [[loads]]");
    for (size_t i = 0; i < loads.as_array().size(); ++i) {
      const toml::value& v = loads.as_array()[i];
      const std::string q = "loads[" + std::to_string(i) + "]";
      if (!v.is_table()) fail_at(name, v.location(), q, "must be a table");
      TableReader t(v, name, q, input_keys("loads"));
      LoadSpec l;
      l.name = t.has("name") ? t.string("name") : "load" + std::to_string(i + 1);
      t.require(!l.name.empty() && l.name.find_first_of(" \t\n=,") == std::string::npos, "name",
                "must be a non-empty name without spaces, '=' or ','");
      for (const LoadSpec& other : s.loads)
        t.require(other.name != l.name, "name", "\"" + l.name + "\" names two loads");
      t.require(l.name != "gravity", "name",
                "\"gravity\" is the model's gravity (the input's gravity key)");
      l.type = static_cast<LoadSpec::Type>(choice(t, "type", {"force", "moment"}));
      l.frame = t.string("frame");
      check_frame(t, "frame", l.frame, s);
      if (l.type == LoadSpec::Type::force) {
        t.require(!t.has("moment"), "moment", "a force load takes force = [fx, fy]");
        l.force = t.point("force");
      } else {
        t.require(!t.has("force"), "force", "a moment load takes moment = M");
        t.require(frame_has_angle(l.frame, s), "frame", "a moment needs a frame with an angle");
        l.moment = t.real("moment");
      }
      l.history.initial = 1.0;
      if (t.has("history"))
        l.history = time_function(t.table("history"), name, q + ".history", nullptr, 0.0);
      s.loads.push_back(l);
    }
  }
}

/// [force_elements.NAME].
void read_force_elements(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [force_elements.NAME]
  if (top.has("force_elements")) {
    const toml::value& fes = section(top, name, "force_elements");
    for (const auto& [fname, v] : toml_input::in_file_order(fes)) {
      const std::string q = "force_elements." + fname;
      if (!v->is_table()) fail_at(name, v->location(), q, "must be a table [" + q + "]");
      TableReader t(*v, name, q, input_keys("force_elements.NAME"));
      choice(t, "type", {"spring_damper"});
      ForceElementSpec f;
      f.name = fname;
      f.a = t.string("a");
      f.b = t.string("b");
      check_frame(t, "a", f.a, s);
      check_frame(t, "b", f.b, s);
      non_negative(t, "stiffness", f.stiffness = t.real("stiffness"), "N/m");
      non_negative(t, "damping", f.damping = t.real("damping"), "N s/m");
      if (t.has("rest_length"))
        non_negative(t, "rest_length", f.rest_length = t.real("rest_length"), "m");
      s.force_elements.push_back(f);
    }
  }
}

/// [[outputs]].
void read_outputs(TableReader& top, const std::string& name, MechanismSpec& s) {
  // [[outputs]]
  {
    if (!top.has("outputs"))
      fail_at(name, toml::source_location(), "[[outputs]]", "missing: a run needs outputs");
    const toml::value& outs = top.at("outputs");
    if (!outs.is_array()) top.fail("outputs", "must be an array of tables [[outputs]]");
    std::set<std::string> names = {"t"};
    const std::vector<std::string> kinds = {
        "coordinate",   "coordinate_rate",  "drive_torque",          "position",
        "displacement", "chord_deflection", "rigid_chain_deviation", "energy"};
    for (size_t i = 0; i < outs.as_array().size(); ++i) {
      const toml::value& v = outs.as_array()[i];
      const std::string q = "outputs[" + std::to_string(i) + "]";
      if (!v.is_table()) fail_at(name, v.location(), q, "must be a table");
      TableReader t0(v, name, q, input_keys_any("outputs"));
      OutputSpec o;
      o.name = t0.string("name");
      t0.require(valid_name(o.name), "name",
                 "an output name may not be empty or contain , . @ spaces or quotes");
      t0.require(names.insert(o.name).second, "name",
                 "output \"" + o.name + "\" is listed twice (t is always the first column)");
      o.kind = static_cast<OutputSpec::Kind>(choice(t0, "kind", kinds) + 1);
      using K = OutputSpec::Kind;
      TableReader t(v, name, q, input_keys("outputs", t0.string("kind")));
      auto coordinate = [&](const std::string& key) {
        const std::string c = t.string(key);
        if (std::none_of(s.coordinates.begin(), s.coordinates.end(),
                         [&](const CoordinateSpec& x) { return x.name == c; }))
          t.fail(key, "unknown coordinate \"" + c + "\"");
        return c;
      };
      if (t.has("coordinate") || o.kind == K::coordinate || o.kind == K::coordinate_rate ||
          o.kind == K::drive_torque)
        o.coordinate = coordinate("coordinate");
      if (o.kind >= K::position && o.kind != K::energy) {
        o.point = t.string("point");
        check_frame(t, "point", o.point, s);
      }
      if (o.kind == K::position || o.kind == K::displacement || o.kind == K::rigid_chain_deviation)
        o.component = choice(t, "component", {"x", "y"});
      if (t.has("frame")) {
        t.require(!t.has("rotor"), "rotor", "give frame or rotor, not both");
        o.frame = t.string("frame");
        check_frame(t, "frame", o.frame, s);
        t.require(frame_has_angle(o.frame, s), "frame", "must be a frame with an angle");
      }
      if (t.has("rotor")) {
        o.rotor = coordinate("rotor");
        const CoordinateSpec& c =
            *std::find_if(s.coordinates.begin(), s.coordinates.end(),
                          [&](const CoordinateSpec& x) { return x.name == o.rotor; });
        const JointSpec& j = *std::find_if(s.joints.begin(), s.joints.end(),
                                           [&](const JointSpec& x) { return x.name == c.joint; });
        t.require(j.type == JointSpec::Type::revolute, "rotor",
                  "the rotor frame is that of a revolute joint's coordinate");
      }
      if (o.kind == K::chord_deflection) {
        const std::vector<std::string> chord = t.strings("chord");
        t.require(chord.size() == 2, "chord", "must be two frames [from, to]");
        check_frame(t, "chord", chord[0], s);
        check_frame(t, "chord", chord[1], s);
        o.chord_from = chord[0], o.chord_to = chord[1];
      }
      if (o.kind == K::rigid_chain_deviation) {
        if (t.has("origin")) o.origin = t.point("origin");
        o.chain = t.strings("chain");
        for (const std::string& c : o.chain)
          t.require(std::any_of(s.coordinates.begin(), s.coordinates.end(),
                                [&](const CoordinateSpec& x) { return x.name == c; }),
                    "chain", "unknown coordinate \"" + c + "\"");
        o.lengths = t.reals("lengths");
        t.require(o.lengths.size() == o.chain.size() && !o.chain.empty(), "lengths",
                  "must have one length per coordinate of chain (" +
                      std::to_string(o.chain.size()) + ")");
      }
      s.outputs.push_back(o);
    }
  }
}

/// One coordinate's grid: [reduction]'s grid_points, range and periodic for one coordinate, a
/// [reduction.grid.NAME] table for each of several.
AxisSpec read_axis(TableReader& a, const std::string& coordinate) {
  AxisSpec x;
  x.coordinate = coordinate;
  x.invariant = a.has("invariant") && a.boolean("invariant");
  // An invariant coordinate's grid_points, range and periodic (optional) are read and checked
  // all the same: the grid of the full tensor build, with --set reduction.grid.NAME.invariant=false.
  if (x.invariant && !a.has("grid_points")) {
    for (const char* k : {"range", "periodic"})
      if (a.has(k))
        a.fail(k, "an invariant coordinate's grid (for invariant = false) needs grid_points too");
    x.grid_points = 3;
    return x;
  }
  const long np = a.integer("grid_points");
  if (np < 2 || np > 100000000)
    a.fail("grid_points", "must lie in [2, 100000000], got " + std::to_string(np));
  x.grid_points = static_cast<int>(np);
  x.periodic = a.has("periodic") && a.boolean("periodic");
  if (x.periodic && np < 3)
    a.fail("grid_points", "a periodic grid needs at least 3 points, got " + std::to_string(np));
  if (x.periodic) {
    if (a.has("range")) {
      const std::vector<double> v = a.reals("range");
      if (v.size() != 1)
        a.fail("range", "with periodic = true, give the start only: range = [min]");
      x.range[0] = v[0];
    }
    x.range[1] = x.range[0] + 2 * M_PI;
  } else {
    const std::vector<double> v = a.reals("range");
    if (v.size() != 2 || !(v[0] < v[1])) a.fail("range", "must be [min, max] with min < max");
    x.range[0] = v[0], x.range[1] = v[1];
  }
  if (x.invariant)
    x.grid_points = 3,
    x.periodic = false;  // its 3 samples (the grid above is for invariant = false)
  return x;
}

/// The reduction's grid: its axes and point count.
void read_reduction_grid(TableReader& t, const std::string& name, MechanismSpec& s) {
  ReductionSpec& r = s.reduction;
  const bool several = s.coordinates.size() > 1;
  if (several) {
    for (const char* k : {"grid_points", "range", "periodic"})
      if (t.has(k))
        t.fail(k,
               "with several rigid coordinates each has its grid in [reduction.grid.NAME] "
               "(grid_points, range, "
               "periodic, or invariant = true)");
    const toml::value& grids = t.at("grid");
    if (!grids.is_table())
      t.fail("grid", "must be a table of the coordinates' grids, [reduction.grid.NAME]");
    std::vector<std::string> names;
    for (const CoordinateSpec& c : s.coordinates) names.push_back(c.name);
    TableReader all(grids, name, "reduction.grid", names);
    for (const CoordinateSpec& c : s.coordinates) {
      if (!all.has(c.name))
        all.fail(c.name,
                 "missing: every rigid coordinate needs its grid (grid_points and range, or "
                 "invariant = true)");
      TableReader a(all.at(c.name), name, "reduction.grid." + c.name,
                    input_keys("reduction.grid.NAME"));
      r.axes.push_back(read_axis(a, c.name));
    }
    if (std::all_of(r.axes.begin(), r.axes.end(), [](const AxisSpec& x) { return x.invariant; }))
      all.fail(s.coordinates[0].name, "every coordinate is invariant: at least one needs a grid");
    r.grid_points = 1;
    for (const AxisSpec& x : r.axes) r.grid_points *= x.grid_points;
  } else {
    if (t.has("grid"))
      t.fail("grid", "is for several rigid coordinates; with one, give grid_points and range here");
    if (s.coordinates.size() == 1) {
      r.axes.push_back(read_axis(t, s.coordinates[0].name));
      r.grid_points = r.axes[0].grid_points;
      r.periodic = r.axes[0].periodic;
      r.range[0] = r.axes[0].range[0], r.range[1] = r.axes[0].range[1];
    }
  }
}

/// [reduction] (gmp-build): the grid, the modes, the prestress, the basis.
void read_reduction(TableReader& top, const std::string& name, MechanismSpec& s) {
  if (!top.has("reduction")) return;
  TableReader t(section(top, name, "reduction"), name, "reduction", input_keys("reduction"));
  ReductionSpec& r = s.reduction;
  r.present = true;
  const bool several = s.coordinates.size() > 1;
  read_reduction_grid(t, name, s);
  const bool by_count = t.has("eigenmodes"), by_frequency = t.has("eigen_frequency_max");
  if (by_count && by_frequency)
    t.fail("eigen_frequency_max", "give either eigenmodes or eigen_frequency_max, not both");
  const long ne =
      by_frequency ? 0 : t.integer("eigenmodes");  // (missing: the error names eigenmodes)
  if (by_frequency) {
    r.eigen_frequency_max = t.real("eigen_frequency_max");
    if (!(r.eigen_frequency_max > 0.0 && r.eigen_frequency_max < 1e12))
      t.fail("eigen_frequency_max", "must lie in (0, 1e12) Hz, got " + fmt(r.eigen_frequency_max));
  }
  r.inertial_static_modes = t.has("inertial_static_modes") && t.boolean("inertial_static_modes");
  if (t.has("static_loads")) {
    const bool gravity = s.gravity[0] != 0.0 || s.gravity[1] != 0.0;
    std::string known = gravity ? "\"gravity\"" : "";
    for (const LoadSpec& l : s.loads) known += (known.empty() ? "\"" : ", \"") + l.name + "\"";
    for (const std::string& name : t.strings("static_loads")) {
      const bool found = (name == "gravity" && gravity) ||
                         std::any_of(s.loads.begin(), s.loads.end(),
                                     [&](const LoadSpec& l) { return l.name == name; });
      if (!found)
        t.fail("static_loads",
               "\"" + name + "\" is not a load of this input (" +
                   (known.empty() ? std::string("it has none") : "it has " + known) + ")");
      if (std::find(r.static_loads.begin(), r.static_loads.end(), name) != r.static_loads.end())
        t.fail("static_loads", "\"" + name + "\" is named twice");
      r.static_loads.push_back(name);
    }
  }
  const long others = r.modes();
  if (ne < 0 || ne > 16 - others)
    t.fail("eigenmodes", "must lie in [0, " + std::to_string(16 - others) +
                             "] (at most 16 modes in all), got " + std::to_string(ne));
  r.eigenmodes = static_cast<int>(ne);
  if (r.modes() == 0 && by_count)
    t.fail("eigenmodes", "0 eigenmodes and no static modes leave no mode");
  if (t.has("participation"))
    r.participation =
        static_cast<ReductionSpec::Participation>(choice(t, "participation", {"paths", "none"}));
  if (t.has("participation_min")) {
    if (r.participation == ReductionSpec::Participation::none)
      t.fail("participation_min", "is for participation = \"paths\" only");
    r.participation_min = t.real("participation_min");
    if (!(r.participation_min > 0.0 && r.participation_min < 1.0))
      t.fail("participation_min", "must lie in (0, 1), got " + fmt(r.participation_min));
  }
  r.stress_stiffening = !t.has("stress_stiffening") || t.boolean("stress_stiffening");
  if (t.has("prestress"))  // (without stress stiffening it has nothing to choose)
    r.prestress = static_cast<ReductionSpec::Prestress>(
        choice(t, "prestress", {"tangent", "stress", "modal"}));
  if (r.prestress == ReductionSpec::Prestress::modal) {
    if (!r.stress_stiffening)
      t.fail("prestress",
             "\"modal\" is a kind of stress stiffening, and stress_stiffening = false");
    if (!r.inertial_static_modes)
      t.fail("prestress",
             "\"modal\" needs inertial_static_modes = true: the inertial modes' amplitudes carry "
             "the prestress");
    if (several) t.fail("prestress", "\"modal\" is for one rigid coordinate (not yet for several)");
  }
  r.second_order_outputs = t.has("second_order_outputs") && t.boolean("second_order_outputs");
  r.load_stiffening = t.has("load_stiffening") && t.boolean("load_stiffening");
  if (r.load_stiffening && s.loads.empty() && s.gravity[0] == 0.0 && s.gravity[1] == 0.0)
    t.fail("load_stiffening",
           "the mechanism has no external load (no gravity, no [[loads]]) to stiffen it");
  if (r.second_order_outputs && r.eigenmodes == 0)
    t.fail("second_order_outputs",
           "comes from the eigenmodes' modal derivatives, and eigenmodes = 0");
  if (t.has("basis"))
    r.basis = static_cast<ReductionSpec::Basis>(choice(t, "basis", {"gmp", "fixed", "frozen"}));
  if (t.has("reference")) {
    if (r.basis == ReductionSpec::Basis::gmp)
      t.fail("reference", "is for basis = \"fixed\" or \"frozen\" only");
    r.has_reference = true;
    r.reference = t.real("reference");
  }
  if (s.coordinates.empty())
    t.fail("grid_points", "the mechanism has no rigid coordinate to reduce over");
}

}  // namespace

MechanismSpec parse_mechanism(const std::string& text, const std::string& name,
                              const std::vector<std::string>& sets) {
  const toml_input::Document doc = toml_input::parse_with_overrides(text, name, sets);
  const toml::value& root = doc.root;
  MechanismSpec s;
  s.path = name;
  s.text = doc.text;
  if (root.is_table() && root.as_table().count("bodies") == 0 &&
      root.as_table().count("beam") > 0 && root.as_table().count("slider") > 0)
    throw InputError(
        name +
        ": a slider-beam input of the first format ([beam], [slider], [motion], [load]), retired: "
        "write it as a mechanism, as inputs/slider_beam_2eig.toml does");
  TableReader top(root, name, "", input_keys(""));

  read_model(top, name, s);
  read_bodies(top, name, s);
  read_joints(top, name, s);
  read_coordinates(top, name, s);
  read_loads(top, name, s);
  read_force_elements(top, name, s);
  read_outputs(top, name, s);
  s.integrator = toml_input::read_integrator(section(top, name, "integrator"), name);
  read_reduction(top, name, s);
  return s;
}

MechanismSpec read_mechanism(const std::string& path, const std::vector<std::string>& sets) {
  return parse_mechanism(toml_input::read_file(path), path, sets);
}

}  // namespace gmp
