#include "model/robot_description.hpp"
#include "model/models_dir.hpp"

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace frugal::model {

// ---------------------------------------------------------------------------------------------
// Problems

namespace {

std::string format_problems(const std::vector<DescriptionProblem>& problems) {
  std::ostringstream s;
  const std::string file = problems.empty() ? std::string() : problems.front().file;
  s << "robot description " << file << ": " << problems.size() << (problems.size() == 1 ? " problem" : " problems");
  for (size_t i = 0; i < problems.size(); ++i) {
    const DescriptionProblem& p = problems[i];
    s << "\n  " << (i + 1) << ". ";
    if (p.file != file) s << p.file << ": ";
    if (!p.field.empty()) s << "field \"" << p.field << "\": ";
    s << p.message;
    if (!p.fix.empty()) s << "\n     fix: " << p.fix;
  }
  return s.str();
}

}  // namespace

DescriptionError::DescriptionError(std::vector<DescriptionProblem> problems)
    : std::runtime_error(format_problems(problems)), problems_(std::move(problems)) {}

void ProblemList::add(std::string field, std::string message, std::string fix) {
  list_.push_back({file_, std::move(field), std::move(message), std::move(fix)});
}

void ProblemList::throw_if_any() const {
  if (!list_.empty()) throw DescriptionError(list_);
}

// ---------------------------------------------------------------------------------------------
// Parsing

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;  // keeps "joints" entries in file order (they override in order)
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

std::string join(const std::string& where, const std::string& key) { return where.empty() ? key : where + "." + key; }

// A reader of one JSON object that records every problem and lets parsing go on.
class Reader {
 public:
  explicit Reader(ProblemList& p) : p_(p) {}
  ProblemList& problems() { return p_; }

  // Unknown keys are typos as often as not: report them with the valid ones.
  void known_keys(const Json& obj, const std::string& where, std::initializer_list<const char*> keys) {
    if (!obj.is_object()) return;
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* k : keys) ok = ok || it.key() == k;
      if (ok) continue;
      std::string valid;
      for (const char* k : keys) valid += std::string(valid.empty() ? "" : ", ") + k;
      p_.add(join(where, it.key()), "unknown field", "remove it or use one of: " + valid);
    }
  }

  // The member, or nullptr (a problem is recorded when it is required).
  const Json* member(const Json& obj, const std::string& key, const std::string& where, bool required,
                     const std::string& fix_if_missing = "") {
    if (!obj.is_object()) return nullptr;
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) p_.add(join(where, key), "missing (required)", fix_if_missing);
      return nullptr;
    }
    return &*it;
  }

  std::optional<std::string> string(const Json* v, const std::string& field, const std::string& example) {
    if (!v) return std::nullopt;
    if (!v->is_string() || v->get<std::string>().empty()) {
      p_.add(field, "expected a non-empty string, got " + v->dump(), "write e.g. " + example);
      return std::nullopt;
    }
    return v->get<std::string>();
  }

  std::optional<double> number(const Json* v, const std::string& field, const std::string& unit, double lo, bool lo_open,
                               double hi = INFINITY) {
    if (!v) return std::nullopt;
    const bool ok_type = v->is_number() && std::isfinite(v->get<double>());
    const double x = ok_type ? v->get<double>() : 0;
    if (!ok_type || x < lo || (lo_open && x == lo) || x > hi) {
      std::string range = std::string(lo_open ? "> " : "≥ ") + fmt(lo);
      if (std::isfinite(hi)) range += " and ≤ " + fmt(hi);
      p_.add(field, "expected a finite number " + range + (unit.empty() ? "" : " [" + unit + "]") + ", got " + v->dump(),
             "write a number " + range);
      return std::nullopt;
    }
    return x;
  }

  template <size_t N>
  std::optional<std::array<double, N>> vector(const Json* v, const std::string& field, const std::string& unit) {
    if (!v) return std::nullopt;
    bool ok = v->is_array() && v->size() == N;
    std::array<double, N> out{};
    for (size_t i = 0; ok && i < N; ++i) {
      ok = (*v)[i].is_number() && std::isfinite((*v)[i].get<double>());
      if (ok) out[i] = (*v)[i].get<double>();
    }
    if (!ok) {
      p_.add(field, "expected " + std::to_string(N) + " finite numbers" + (unit.empty() ? "" : " [" + unit + "]") +
                        ", got " + v->dump(),
             "write [" + std::string(N == 2 ? "a, b" : N == 3 ? "x, y, z" : "w, x, y, z") + "]");
      return std::nullopt;
    }
    return out;
  }

  std::vector<std::string> string_list(const Json* v, const std::string& field) {
    std::vector<std::string> out;
    if (!v) return out;
    if (!v->is_array()) {
      p_.add(field, "expected an array of names, got " + v->dump(), "write [\"name1\", \"name2\", ...]");
      return out;
    }
    for (size_t i = 0; i < v->size(); ++i) {
      const Json& e = (*v)[i];
      if (!e.is_string() || e.get<std::string>().empty())
        p_.add(field + "[" + std::to_string(i) + "]", "expected a non-empty name, got " + e.dump(), "write a name in quotes");
      else
        out.push_back(e.get<std::string>());
    }
    return out;
  }

  static std::string fmt(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

 private:
  ProblemList& p_;
};

// rpy as in URDF: R = Rz(yaw) Ry(pitch) Rx(roll), as a quaternion (w, x, y, z).
Quat quat_from_rpy(const Vec3& rpy) {
  const double cr = std::cos(rpy[0] / 2), sr = std::sin(rpy[0] / 2);
  const double cp = std::cos(rpy[1] / 2), sp = std::sin(rpy[1] / 2);
  const double cy = std::cos(rpy[2] / 2), sy = std::sin(rpy[2] / 2);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

Vec3 rotate(const Quat& q, const Vec3& v) {  // q v q*
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  return {r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2], r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
          r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2]};
}

// "rpy" [rad] or "quat" (w, x, y, z), not both; identity if neither.
Quat orientation(Reader& r, const Json& obj, const std::string& where) {
  const Json* rpy = r.member(obj, "rpy", where, false);
  const Json* quat = r.member(obj, "quat", where, false);
  if (rpy && quat) {
    r.problems().add(where, "both \"rpy\" and \"quat\" given", "keep one of them");
    return {1, 0, 0, 0};
  }
  if (rpy) {
    if (auto v = r.vector<3>(rpy, join(where, "rpy"), "rad")) return quat_from_rpy(*v);
  } else if (quat) {
    if (auto v = r.vector<4>(quat, join(where, "quat"), "")) {
      const double n = std::sqrt((*v)[0] * (*v)[0] + (*v)[1] * (*v)[1] + (*v)[2] * (*v)[2] + (*v)[3] * (*v)[3]);
      if (std::abs(n - 1) > 1e-6) {
        r.problems().add(join(where, "quat"), "not a unit quaternion (norm " + Reader::fmt(n) + ")",
                         "write a unit quaternion (w, x, y, z), or use \"rpy\" [rad]");
      } else {
        return {(*v)[0] / n, (*v)[1] / n, (*v)[2] / n, (*v)[3] / n};
      }
    }
  }
  return {1, 0, 0, 0};
}

FrameSpec parse_frame(Reader& r, const Json* v, const std::string& where) {
  FrameSpec f;
  if (!v) return f;
  if (v->is_string()) {
    r.problems().add(where, "a plain name is the old schema (an MJCF site name)",
                     "write {\"site\": " + v->dump() + "} for a site, or {\"body\": \"<body>\", \"pos\": [x, y, z], \"rpy\": [r, p, y]}");
    return f;
  }
  if (!v->is_object()) {
    r.problems().add(where, "expected an object, got " + v->dump(),
                     "write {\"body\": \"<body>\", \"pos\": [x, y, z], \"rpy\": [r, p, y]} or {\"site\": \"<site>\"}");
    return f;
  }
  r.known_keys(*v, where, {"site", "body", "pos", "rpy", "quat"});
  const Json* site = r.member(*v, "site", where, false);
  const Json* body = r.member(*v, "body", where, false);
  if (site && body) {
    r.problems().add(where, "both \"site\" and \"body\" given", "a frame is a site, or a body with \"pos\"/\"rpy\": keep one");
    return f;
  }
  if (!site && !body) {
    r.problems().add(where, "neither \"site\" nor \"body\" given",
                     "write {\"body\": \"<body>\", \"pos\": [x, y, z], \"rpy\": [r, p, y]} or {\"site\": \"<site>\"}");
    return f;
  }
  if (site) {
    if (r.member(*v, "pos", where, false) || r.member(*v, "rpy", where, false) || r.member(*v, "quat", where, false))
      r.problems().add(where, "\"pos\"/\"rpy\"/\"quat\" given with a \"site\"", "a site is its own pose: drop them, or use \"body\"");
    f.site = r.string(site, join(where, "site"), "\"lh_palm\"").value_or("");
    return f;
  }
  f.body = r.string(body, join(where, "body"), "\"l_palm\"").value_or("");
  if (auto p = r.vector<3>(r.member(*v, "pos", where, false), join(where, "pos"), "m")) f.pos = *p;
  f.quat = orientation(r, *v, where);
  return f;
}

ContactSpec parse_contacts(Reader& r, const Json* v, const std::string& where) {
  ContactSpec c;
  if (!v) return c;
  const std::string forms =
      "write {\"body\": \"<foot>\", \"center\": [x, y, z], \"size\": [length_x, width_y], \"rpy\": [r, p, y]} (a sole "
      "rectangle), {\"body\": \"<foot>\", \"points\": [[x, y, z], ...]} or {\"sites\": [\"<site>\", ...]}";
  if (v->is_array()) {
    r.problems().add(where, "a list of site names is the old schema", "write {\"sites\": " + v->dump() + "}");
    return c;
  }
  if (!v->is_object()) {
    r.problems().add(where, "expected an object, got " + v->dump(), forms);
    return c;
  }
  r.known_keys(*v, where, {"sites", "body", "points", "center", "size", "rpy", "quat"});
  const Json* sites = r.member(*v, "sites", where, false);
  const Json* body = r.member(*v, "body", where, false);
  const Json* points = r.member(*v, "points", where, false);
  const Json* center = r.member(*v, "center", where, false);
  const Json* size = r.member(*v, "size", where, false);
  const int forms_given = (sites ? 1 : 0) + (points ? 1 : 0) + ((center || size) ? 1 : 0);
  if (forms_given != 1) {
    r.problems().add(where, forms_given == 0 ? "no contact points given" : "more than one of \"sites\", \"points\", a rectangle given",
                     forms);
    return c;
  }
  if (sites) {
    if (body) r.problems().add(join(where, "body"), "not used with \"sites\"", "drop it");
    c.sites = r.string_list(sites, join(where, "sites"));
    if (c.sites.empty() && sites->is_array())
      r.problems().add(join(where, "sites"), "no sites listed", "list the sole's contact sites");
    return c;
  }
  if (!body) {
    r.problems().add(join(where, "body"), "missing (required with \"points\" or a rectangle)", "name the foot's body, e.g. \"body\": \"l_foot\"");
  } else {
    c.body = r.string(body, join(where, "body"), "\"l_foot\"").value_or("");
  }
  if (points) {
    if (!points->is_array() || points->empty()) {
      r.problems().add(join(where, "points"), "expected a non-empty array of [x, y, z] points [m, body frame]", forms);
      return c;
    }
    for (size_t i = 0; i < points->size(); ++i)
      if (auto p = r.vector<3>(&(*points)[i], join(where, "points") + "[" + std::to_string(i) + "]", "m")) c.points.push_back(*p);
    return c;
  }
  auto ctr = r.vector<3>(center, join(where, "center"), "m");
  if (!center) r.problems().add(join(where, "center"), "missing (the sole rectangle's center, body frame) ", "add \"center\": [x, y, z] [m]");
  auto sz = r.vector<2>(size, join(where, "size"), "m");
  if (!size) r.problems().add(join(where, "size"), "missing (the sole rectangle's length along x and width along y)", "add \"size\": [x, y] [m]");
  if (sz && ((*sz)[0] <= 0 || (*sz)[1] <= 0)) {
    r.problems().add(join(where, "size"), "expected two positive lengths [m]", "write the sole's length and width, e.g. [0.22, 0.12]");
    sz.reset();
  }
  const Quat q = orientation(r, *v, where);
  if (ctr && sz) {
    // Corners in the rectangle's frame: (+x, +y), (+x, −y), (−x, −y), (−x, +y).
    const double hx = (*sz)[0] / 2, hy = (*sz)[1] / 2;
    for (const auto& [sx, sy] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}}) {
      const Vec3 local = rotate(q, {sx * hx, sy * hy, 0});
      c.points.push_back({(*ctr)[0] + local[0], (*ctr)[1] + local[1], (*ctr)[2] + local[2]});
    }
  }
  return c;
}

JointSpec parse_spec(Reader& r, const Json& v, const std::string& where) {
  JointSpec s{kUnset, kUnset, kUnset, kUnset, kUnset};
  if (!v.is_object()) {
    r.problems().add(where, "expected an object, got " + v.dump(),
                     "write {\"kp\": N·m/rad, \"kv\": N·m·s/rad, \"armature\": kg·m², \"torque_limit\": N·m, \"velocity_limit\": rad/s}");
    return s;
  }
  r.known_keys(v, where, {"kp", "kv", "armature", "torque_limit", "velocity_limit"});
  auto get = [&](const char* key, const char* unit, double& out, bool positive) {
    if (auto x = r.number(r.member(v, key, where, false), join(where, key), unit, 0, positive)) out = *x;
  };
  get("kp", "N·m/rad", s.kp, false);
  get("kv", "N·m·s/rad", s.kv, false);
  get("armature", "kg·m²", s.armature, false);
  get("torque_limit", "N·m", s.torque_limit, true);
  get("velocity_limit", "rad/s", s.velocity_limit, true);
  return s;
}

void override_with(JointSpec& s, const JointSpec& e, const std::string& key, std::map<std::string, std::string>* set_by) {
  auto one = [&](double& field, double value, const char* name) {
    if (std::isnan(value)) return;
    field = value;
    if (set_by) (*set_by)[name] = "joints." + key;
  };
  one(s.kp, e.kp, "kp");
  one(s.kv, e.kv, "kv");
  one(s.armature, e.armature, "armature");
  one(s.torque_limit, e.torque_limit, "torque_limit");
  one(s.velocity_limit, e.velocity_limit, "velocity_limit");
}

void parse_simulation(Reader& r, const Json* v, SimulationSpec& s) {
  if (!v) return;
  const std::string w = "simulation";
  if (!v->is_object()) {
    r.problems().add(w, "expected an object, got " + v->dump(), "see docs/robot_description.md for its fields");
    return;
  }
  r.known_keys(*v, w,
               {"timestep_s", "integrator", "cone", "impratio", "self_collision", "sole_contact", "mimic_solref", "joint_friction"});
  s.timestep_s = r.number(r.member(*v, "timestep_s", w, false), w + ".timestep_s", "s", 0, true, 0.1);
  auto choice = [&](const char* key, std::initializer_list<const char*> options) -> std::string {
    auto x = r.string(r.member(*v, key, w, false), join(w, key), std::string("\"") + *options.begin() + "\"");
    if (!x) return "";
    std::string valid;
    for (const char* o : options) {
      if (*x == o) return *x;
      valid += std::string(valid.empty() ? "" : ", ") + "\"" + o + "\"";
    }
    r.problems().add(join(w, key), "unknown value \"" + *x + "\"", "use one of " + valid);
    return "";
  };
  s.integrator = choice("integrator", {"Euler", "RK4", "implicit"});
  s.cone = choice("cone", {"pyramidal", "elliptic"});
  s.impratio = r.number(r.member(*v, "impratio", w, false), w + ".impratio", "", 0, true);
  if (const Json* sc = r.member(*v, "self_collision", w, false)) {
    if (sc->is_boolean()) s.self_collision = sc->get<bool>();
    else r.problems().add(w + ".self_collision", "expected true or false, got " + sc->dump(), "write true or false");
  }
  if (const std::string x = choice("joint_friction", {"model", "off"}); !x.empty()) s.joint_friction = x == "model";
  if (const Json* sole = r.member(*v, "sole_contact", w, false)) {
    const std::string ws = w + ".sole_contact";
    if (!sole->is_object()) {
      r.problems().add(ws, "expected an object {friction, solref, solimp}, got " + sole->dump(), "see docs/robot_description.md");
    } else {
      r.known_keys(*sole, ws, {"friction", "solref", "solimp"});
      SoleContactSpec c;
      if (auto f = r.vector<3>(r.member(*sole, "friction", ws, false), ws + ".friction", "")) {
        if ((*f)[0] <= 0 || (*f)[1] < 0 || (*f)[2] < 0)
          r.problems().add(ws + ".friction", "expected a positive sliding friction and non-negative torsional, rolling ones",
                           "e.g. [0.9, 0.005, 0.0001]");
        else
          c.friction = *f;
      }
      if (auto f = r.vector<2>(r.member(*sole, "solref", ws, false), ws + ".solref", "s, 1")) c.solref = *f;
      if (auto f = r.vector<3>(r.member(*sole, "solimp", ws, false), ws + ".solimp", "")) c.solimp = *f;
      s.sole_contact = c;
    }
  }
  if (auto ms = r.vector<2>(r.member(*v, "mimic_solref", w, false), w + ".mimic_solref", "s, 1")) {
    if ((*ms)[0] <= 0) r.problems().add(w + ".mimic_solref", "expected a positive time constant [s] first", "e.g. [0.005, 1]");
    else s.mimic_solref = *ms;
  }
}

}  // namespace

bool RobotDescription::in_group(const std::string& group, const std::string& joint_name) const {
  auto g = joint_groups.find(group);
  if (g == joint_groups.end()) return false;
  for (const auto& j : g->second)
    if (j == joint_name) return true;
  return false;
}

JointSpec RobotDescription::joint(const std::string& joint_name, std::map<std::string, std::string>* set_by) const {
  JointSpec s{kUnset, kUnset, kUnset, kUnset, kUnset};
  // Precedence: @default < @group (in file order) < the joint's own entry, whatever the file order.
  for (const auto& [key, e] : joint_entries)
    if (key == "@default") override_with(s, e, key, set_by);
  for (const auto& [key, e] : joint_entries)
    if (key.size() > 1 && key[0] == '@' && key != "@default" && in_group(key.substr(1), joint_name))
      override_with(s, e, key, set_by);
  for (const auto& [key, e] : joint_entries)
    if (key == joint_name) override_with(s, e, key, set_by);
  return s;
}

RobotDescription parse_robot_description(const std::string& path, ProblemList& problems_out) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  const std::string name = ec ? path : abs.lexically_normal().string();
  ProblemList problems(name);
  Reader r(problems);
  RobotDescription d;
  d.path = name;
  auto finish = [&]() {
    for (const auto& p : problems.list()) problems_out.add(p.field, p.message, p.fix);
    return d;
  };
  if (fs::is_directory(name, ec)) {
    problems.add("", "is a directory, not a robot description file", "give its robot.json (--robot DIR/robot.json)");
    return finish();
  }
  std::ifstream in(name);
  if (!in) {
    problems.add("", "cannot open the file", "check the path (--robot)");
    return finish();
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Json j;
  try {
    j = Json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    problems.add("", std::string("invalid JSON: ") + e.what(), "fix the syntax at the position given");
    return finish();
  } catch (const nlohmann::json::out_of_range& e) {
    // 406: a number beyond the range of a double; nlohmann names the token, not where it is.
    const std::string what = e.what();
    const auto q0 = what.find('\''), q1 = what.rfind('\'');
    const std::string token = q0 != std::string::npos && q1 > q0 ? what.substr(q0 + 1, q1 - q0 - 1) : "?";
    const auto at = text.find(token);
    const std::string line = at == std::string::npos ? "" : " (line " + std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n')) + ")";
    problems.add("", "number " + token + line + " is outside the range of a double (magnitude up to 1.8e308)",
                 "write a finite number in the field's range");
    return finish();
  }
  if (!j.is_object()) {
    problems.add("", "expected a JSON object at top level", "see docs/robot_description.md");
    return finish();
  }
  const fs::path dir = fs::path(name).parent_path();

  // Fields of the first schema, renamed or reshaped since: say where they went.
  if (j.contains("mjcf"))
    problems.add("mjcf", "renamed", "write \"model\": " + j["mjcf"].dump() + " (an MJCF .xml or a URDF .urdf)");
  if (j.contains("nominal_keyframe"))
    problems.add("nominal_keyframe", "moved", "write \"nominal_posture\": {\"keyframe\": " + j["nominal_keyframe"].dump() + "}");
  Json rest = j;
  rest.erase("mjcf");
  rest.erase("nominal_keyframe");
  r.known_keys(rest, "",
               {"schema", "name", "model", "mesh_dir", "base_body", "torso_body", "floor", "frames", "contacts",
                "floor_contact_bodies", "nominal_posture", "joint_groups", "passive_joints", "mimic_joints", "joints",
                "compiler", "simulation", "fall_height_m"});

  if (auto s = r.string(r.member(j, "schema", "", false), "schema", "\"frugal-robot/2\""); s && *s != "frugal-robot/2")
    problems.add("schema", "unknown schema \"" + *s + "\"", "write \"frugal-robot/2\" (this loader's schema) or drop the field");
  d.name = r.string(r.member(j, "name", "", true, "add \"name\": \"<robot>\""), "name", "\"my_robot\"").value_or("");

  if (auto m = r.string(r.member(j, "model", "", !j.contains("mjcf"), "add \"model\": \"<file>.urdf\" or \"<file>.xml\", relative to this file"),
                        "model", "\"robot.urdf\"")) {
    const fs::path p = fs::path(*m).is_absolute() ? fs::path(*m) : dir / *m;
    d.model_path = p.lexically_normal().string();
    std::string ext = p.extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".urdf") d.format = ModelFormat::urdf;
    else if (ext == ".xml" || ext == ".mjcf") d.format = ModelFormat::mjcf;
    else problems.add("model", "unknown model format \"" + ext + "\"", "name an MJCF (.xml) or a URDF (.urdf) file");
    if (!fs::is_regular_file(p, ec))
      problems.add("model", "no such file: " + d.model_path, "give the model's path relative to this file");
  }
  d.mesh_dir = d.model_path.empty() ? dir.string() : fs::path(d.model_path).parent_path().string();
  if (auto m = r.string(r.member(j, "mesh_dir", "", false), "mesh_dir", "\"meshes\"")) {
    const fs::path p = fs::path(*m).is_absolute() ? fs::path(*m) : dir / *m;
    d.mesh_dir = p.lexically_normal().string();
    if (!fs::is_directory(p, ec)) problems.add("mesh_dir", "no such directory: " + d.mesh_dir, "give the mesh directory relative to this file");
  }
  d.base_body = r.string(r.member(j, "base_body", "", true, "name the floating base's body, e.g. \"base_body\": \"pelvis\""),
                         "base_body", "\"pelvis\"").value_or("");
  d.torso_body = r.string(r.member(j, "torso_body", "", true, "name the body pushes are applied to, e.g. \"torso_body\": \"torso\""),
                          "torso_body", "\"torso\"").value_or("");
  if (auto f = r.string(r.member(j, "floor", "", false), "floor", "\"auto\"")) {
    if (*f == "auto") d.floor = FloorMode::automatic;
    else if (*f == "add") d.floor = FloorMode::add;
    else if (*f == "model") d.floor = FloorMode::model;
    else problems.add("floor", "unknown value \"" + *f + "\"", "use \"auto\" (default), \"add\" or \"model\"");
  }

  // Frames: the scenario needs the left hand (the square's task frame) and both feet.
  if (const Json* frames = r.member(j, "frames", "", true, "add \"frames\": {\"left_hand\": ..., \"left_foot\": ..., \"right_foot\": ...}")) {
    if (!frames->is_object()) {
      problems.add("frames", "expected an object, got " + frames->dump(), "see docs/robot_description.md");
    } else {
      r.known_keys(*frames, "frames", {"left_hand", "right_hand", "left_foot", "right_foot", "torso"});
      const std::string body_fix = "add {\"body\": \"<body>\", \"pos\": [x, y, z], \"rpy\": [r, p, y]} or {\"site\": \"<site>\"}";
      d.left_hand = parse_frame(r, r.member(*frames, "left_hand", "frames", true,
                                            body_fix + "; the scenario needs it: the hand task's frame (the square)"),
                                "frames.left_hand");
      d.right_hand = parse_frame(r, r.member(*frames, "right_hand", "frames", false), "frames.right_hand");
      d.torso = parse_frame(r, r.member(*frames, "torso", "frames", false), "frames.torso");
      d.left_foot = parse_frame(r, r.member(*frames, "left_foot", "frames", true,
                                            body_fix + "; the scenario needs it: the left foot's contact task frame (sole center)"),
                                "frames.left_foot");
      d.right_foot = parse_frame(r, r.member(*frames, "right_foot", "frames", true,
                                             body_fix + "; the scenario needs it: the right foot's contact task frame (sole center)"),
                                 "frames.right_foot");
    }
  }
  if (const Json* contacts = r.member(j, "contacts", "", true, "add \"contacts\": {\"left_foot\": ..., \"right_foot\": ...}")) {
    if (!contacts->is_object()) {
      problems.add("contacts", "expected an object, got " + contacts->dump(), "see docs/robot_description.md");
    } else {
      r.known_keys(*contacts, "contacts", {"left_foot", "right_foot"});
      const std::string fix = "add the sole's contact points (a rectangle on the foot's body); the scenario stands on them";
      d.left_foot_contacts = parse_contacts(r, r.member(*contacts, "left_foot", "contacts", true, fix), "contacts.left_foot");
      d.right_foot_contacts = parse_contacts(r, r.member(*contacts, "right_foot", "contacts", true, fix), "contacts.right_foot");
    }
  }
  d.floor_contact_bodies = r.string_list(r.member(j, "floor_contact_bodies", "", false), "floor_contact_bodies");

  if (const Json* np = r.member(j, "nominal_posture", "", !j.contains("nominal_keyframe"),
                                "add \"nominal_posture\": {\"joints\": {\"<joint>\": rad, ...}} or {\"keyframe\": \"<key>\"}")) {
    const std::string w = "nominal_posture";
    if (!np->is_object()) {
      problems.add(w, "expected an object, got " + np->dump(), "write {\"joints\": {...}} or {\"keyframe\": \"<key>\"}");
    } else {
      r.known_keys(*np, w, {"keyframe", "joints", "base"});
      const Json* key = r.member(*np, "keyframe", w, false);
      const Json* joints = r.member(*np, "joints", w, false);
      const Json* base = r.member(*np, "base", w, false);
      if (key && joints) problems.add(w, "both \"keyframe\" and \"joints\" given", "keep one of them");
      if (!key && !joints) problems.add(w, "neither \"keyframe\" nor \"joints\" given", "write {\"joints\": {\"<joint>\": rad, ...}}");
      if (key) {
        d.nominal.keyframe = r.string(key, w + ".keyframe", "\"stand\"").value_or("");
        d.nominal.base_on_floor = false;  // the keyframe's own base pose (the simulator puts it on the floor)
        if (base) problems.add(w + ".base", "not used with a keyframe (its qpos holds the base pose)", "drop it");
      }
      if (joints) {
        if (!joints->is_object()) {
          problems.add(w + ".joints", "expected an object of joint name → value [rad]", "write {\"l_knee\": 0.6, ...}");
        } else {
          for (auto it = joints->begin(); it != joints->end(); ++it)
            if (auto x = r.number(&*it, w + ".joints." + it.key(), "rad", -1e3, false, 1e3)) d.nominal.joints.emplace_back(it.key(), *x);
        }
      }
      if (base && !key) {
        if (base->is_string()) {
          if (base->get<std::string>() != "on_floor")
            problems.add(w + ".base", "unknown value " + base->dump(), "write \"on_floor\" or {\"pos\": [x, y, z], \"quat\": [w, x, y, z]}");
        } else if (base->is_object()) {
          r.known_keys(*base, w + ".base", {"pos", "quat", "rpy"});
          d.nominal.base_on_floor = false;
          if (auto p = r.vector<3>(r.member(*base, "pos", w + ".base", true, "add \"pos\": [x, y, z] [m, world]"), w + ".base.pos", "m"))
            d.nominal.base_pos = *p;
          d.nominal.base_quat = orientation(r, *base, w + ".base");
        } else {
          problems.add(w + ".base", "expected \"on_floor\" or {\"pos\", \"quat\"}, got " + base->dump(), "write \"on_floor\"");
        }
      }
    }
  }

  // Joint groups: the scenario needs "left_arm" (the posture weights of the left arm, the posture measure).
  if (const Json* groups = r.member(j, "joint_groups", "", true,
                                    "add \"joint_groups\": {\"left_arm\": [\"<joint>\", ...], ...}; the scenario needs \"left_arm\"")) {
    if (!groups->is_object()) {
      problems.add("joint_groups", "expected an object of group name → [joint names]", "write {\"left_arm\": [\"l_shoulder_pitch\", ...]}");
    } else {
      for (auto it = groups->begin(); it != groups->end(); ++it) {
        if (it.key().empty() || it.key()[0] == '@') {
          problems.add("joint_groups." + it.key(), "a group name must not be empty or start with '@'", "rename the group");
          continue;
        }
        d.joint_groups[it.key()] = r.string_list(&*it, "joint_groups." + it.key());
      }
      for (const char* g : kScenarioGroups)
        if (!d.joint_groups.count(g))
          problems.add(std::string("joint_groups.") + g,
                       std::string("missing: the scenario needs the group \"") + g +
                           "\" (the posture task weights the left arm's joints apart, and the posture measure leaves them out)",
                       std::string("add \"") + g + "\": [the left arm's joints, shoulder to wrist (and hand)] to \"joint_groups\"");
    }
  }
  d.passive_joints = r.string_list(r.member(j, "passive_joints", "", false), "passive_joints");

  if (const Json* mimics = r.member(j, "mimic_joints", "", false)) {
    if (!mimics->is_array()) {
      problems.add("mimic_joints", "expected an array of {joint, driver, multiplier, offset}", "see docs/robot_description.md");
    } else {
      for (size_t i = 0; i < mimics->size(); ++i) {
        const std::string w = "mimic_joints[" + std::to_string(i) + "]";
        const Json& e = (*mimics)[i];
        if (!e.is_object()) {
          problems.add(w, "expected an object, got " + e.dump(), "write {\"joint\": \"<follower>\", \"driver\": \"<joint>\", \"multiplier\": 1, \"offset\": 0}");
          continue;
        }
        r.known_keys(e, w, {"joint", "driver", "multiplier", "offset"});
        MimicSpec m;
        m.joint = r.string(r.member(e, "joint", w, true, "name the follower joint"), w + ".joint", "\"l_grip_b\"").value_or("");
        m.driver = r.string(r.member(e, "driver", w, true, "name the joint it follows"), w + ".driver", "\"l_grip\"").value_or("");
        if (auto x = r.number(r.member(e, "multiplier", w, false), w + ".multiplier", "", -1e6, false, 1e6)) m.multiplier = *x;
        if (auto x = r.number(r.member(e, "offset", w, false), w + ".offset", "rad", -1e3, false, 1e3)) m.offset = *x;
        if (!m.joint.empty() && m.joint == m.driver)
          problems.add(w, "joint \"" + m.joint + "\" follows itself", "name another joint as its driver");
        d.mimic_joints.push_back(m);
      }
    }
  }

  if (const Json* joints = r.member(j, "joints", "", true,
                                    "add \"joints\": {\"@<group>\": {\"kp\": ..., \"kv\": ...}, ...} with the servo gains")) {
    if (!joints->is_object()) {
      problems.add("joints", "expected an object of entries", "write {\"@legs\": {\"kp\": 1000, \"kv\": 15}, \"l_knee\": {...}}");
    } else {
      for (auto it = joints->begin(); it != joints->end(); ++it) {
        const std::string& key = it.key();
        if (key.size() > 1 && key[0] == '@' && key != "@default" && !d.joint_groups.count(key.substr(1)))
          problems.add("joints." + key, "no joint group \"" + key.substr(1) + "\" in \"joint_groups\"",
                       "add the group to \"joint_groups\", or fix the name");
        d.joint_entries.emplace_back(key, parse_spec(r, *it, "joints." + key));
      }
    }
  }

  if (const Json* comp = r.member(j, "compiler", "", false)) {
    if (!comp->is_object()) {
      problems.add("compiler", "expected an object of MuJoCo <compiler> attributes", "e.g. {\"balanceinertia\": true}");
    } else {
      for (auto it = comp->begin(); it != comp->end(); ++it) {
        const std::string f = "compiler." + it.key();
        if (it->is_string()) d.compiler.emplace_back(it.key(), it->get<std::string>());
        else if (it->is_boolean()) d.compiler.emplace_back(it.key(), it->get<bool>() ? "true" : "false");
        else if (it->is_number()) d.compiler.emplace_back(it.key(), it->dump());
        else problems.add(f, "expected a string, number or boolean", "write the attribute's value as MuJoCo reads it");
        if (it.key() == "fusestatic" && d.format == ModelFormat::urdf)
          problems.add(f, "frugal compiles a URDF with fusestatic=\"false\" (fused links lose their names and the root its mass)",
                       "drop it");
      }
    }
  }
  parse_simulation(r, r.member(j, "simulation", "", false), d.simulation);

  if (auto x = r.number(r.member(j, "fall_height_m", "", false), "fall_height_m", "m", -1e3, false, 1e3)) d.fall_height_m = *x;
  return finish();
}

RobotDescription load_robot_description(const std::string& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  ProblemList problems(ec ? path : abs.lexically_normal().string());
  RobotDescription d = parse_robot_description(path, problems);
  problems.throw_if_any();
  return d;
}

std::string default_robot_path() { return models_dir() + "/humanoid/robot.json"; }

}  // namespace frugal::model
