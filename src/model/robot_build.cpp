#include "model/robot_build.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "model/mjcf_edit.hpp"
#include "model/urdf.hpp"

namespace frugal::model {
namespace {

namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kFreeJoint = "frugal_base";
constexpr const char* kFloor = "frugal_floor";
// Joint equalities of mimic joints: a time constant of 2 ms (2 steps of 1 ms, the least MuJoCo keeps
// stable; it raises it to 2 steps for longer ones). MuJoCo's default 0.02 s lets followers lag ~10× more.
constexpr std::array<double, 2> kMimicSolref = {0.002, 1};
constexpr double kLevelTolerance_m = 0.005;     // contact points of the nominal posture: this level
constexpr double kSoleTolerance_m = 0.002;      // contact points vs the foot's collision geometry

template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  return s.str();
}

std::string mm(double metres) {  // "5.0" [mm]
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", metres * 1e3);
  return buf;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string name_of(const mjModel* m, mjtObj type, int id) {
  const char* n = id >= 0 ? mj_id2name(m, type, id) : nullptr;
  return n ? n : cat("#", id);
}

const char* joint_type_name(int type) {
  switch (type) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    case mjJNT_HINGE: return "hinge";
    default: return "unknown";
  }
}

std::string file_name(const std::string& path) { return fs::path(path).filename().string(); }

// Site names frugal gives to the frames and contact points it adds.
std::string frame_site_name(const std::string& role) { return cat("frugal_", role); }
std::string contact_site_name(const std::string& foot, size_t k) { return cat("frugal_", foot, "_contact_", k); }

// A coupling q_follower = offset + multiplier · q_driver (immediate driver).
struct Coupling {
  std::string follower, driver;
  double multiplier = 1, offset = 0;
  std::string source;        // for messages: "kid.urdf <mimic>", "mimic_joints[2]", ...
  bool in_file = false;      // the compiled file already couples them (MJCF equality)
};

// Everything read from the file before frugal's edits.
struct Raw {
  MjModelPtr m;
  std::string edit_text;     // MJCF to edit: the file (includes expanded) or, for a URDF, MuJoCo's save
  std::vector<std::string> assets;  // files the final compile needs in its VFS (URDF meshes)
  urdf::Robot urdf;          // for a URDF
  bool is_urdf = false;
};

struct Context {
  const RobotDescription& d;
  ProblemList& p;
  std::string model_file;    // its file name, for messages
};

// ---------------------------------------------------------------------------------------------
// Compiling the file as it is

std::string compile_fix(const std::string& error, bool urdf) {
  if (error.find("balanceinertia") != std::string::npos)
    return "add \"compiler\": {\"balanceinertia\": true} to the description (MuJoCo then replaces each inertia "
           "that violates A + B ≥ C by its mean)";
  if (error.find("ASCII") != std::string::npos) return "MuJoCo 2.2.2 reads binary STL only: convert the mesh";
  if (error.find("could not open") != std::string::npos || error.find("resource") != std::string::npos)
    return urdf ? "set \"mesh_dir\" to the directory holding the meshes" : "check the paths of the file's assets";
  return "check the model file; MuJoCo's message names the element";
}

bool compile_raw(Context& c, Raw& raw) {
  const RobotDescription& d = c.d;
  raw.is_urdf = d.format == ModelFormat::urdf;
  if (!raw.is_urdf) {
    CompileResult r;
    if (d.compiler.empty()) {
      r = compile_file(d.model_path);
    } else {
      try {
        mjcf::Document doc(read_file(d.model_path), fs::path(d.model_path).parent_path().string());
        for (const auto& [k, v] : d.compiler) doc.set_compiler(k, v);
        r = compile_text(d.model_path, doc.text(), {}, false);
      } catch (const std::exception& e) {
        c.p.add("model", cat("cannot read ", d.model_path, ": ", e.what()), "check the MJCF file");
        return false;
      }
    }
    if (!r.model) {
      c.p.add("model", cat("MuJoCo 2.2.2 cannot compile ", d.model_path, ": ", r.error), compile_fix(r.error, false));
      return false;
    }
    raw.m = std::move(r.model);
    return true;
  }

  const std::string text = read_file(d.model_path);
  std::string error;
  raw.urdf = urdf::parse(text, &error);
  if (!error.empty()) {
    c.p.add("model", cat(d.model_path, ": ", error), "check the URDF file");
    return false;
  }
  // Meshes: MuJoCo strips a URDF's mesh paths to their file names (compiler strippath) and looks them
  // up beside the URDF; frugal puts each one it finds on disk into the VFS instead, by file name.
  const std::string urdf_dir = fs::path(d.model_path).parent_path().string();
  const size_t problems_before = c.p.size();
  std::map<std::string, std::string> by_name;  // lower-cased file name -> path (the VFS folds case)
  bool visuals_readable = true;
  for (const urdf::MeshRef& mesh : raw.urdf.meshes) {
    const std::string ext = lower(fs::path(mesh.filename).extension().string());
    const bool readable = ext == ".stl" || ext == ".obj" || ext == ".msh";
    if (!readable) {
      if (mesh.collision) {
        c.p.add("model", cat("collision mesh \"", mesh.filename, "\" of link \"", mesh.link, "\": MuJoCo 2.2.2 reads STL, OBJ and MSH only"),
                "convert the mesh, keeping its file name, into mesh_dir");
      }
      visuals_readable = visuals_readable && mesh.collision;
      continue;
    }
    std::vector<std::string> tried;
    const std::string path = urdf::resolve_mesh(mesh.filename, urdf_dir, d.mesh_dir, &tried);
    if (path.empty()) {
      std::string where;
      for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
      c.p.add("mesh_dir", cat("mesh \"", mesh.filename, "\" of link \"", mesh.link, "\" not found (looked at ", where, ")"),
              "set \"mesh_dir\" to the directory that holds it (relative to the description)");
      continue;
    }
    const std::string key = lower(fs::path(path).filename().string());
    auto [it, inserted] = by_name.emplace(key, path);
    if (!inserted && fs::path(it->second) != fs::path(path) && read_file(it->second) != read_file(path)) {
      c.p.add("model", cat("meshes ", it->second, " and ", path, " have one file name: MuJoCo 2.2.2 finds URDF meshes by file name only"),
              "give one of them another file name (a copy in mesh_dir)");
      continue;
    }
    if (inserted) raw.assets.push_back(path);
  }
  if (c.p.size() != problems_before) return false;
  std::vector<std::pair<std::string, std::string>> compiler = {
      {"fusestatic", "false"},  // fixed links stay bodies (frames may sit on them), the root keeps its mass
      {"discardvisual", visuals_readable ? "false" : "true"}};  // visuals for pictures (no mass, no contacts)
  for (const auto& kv : d.compiler) compiler.push_back(kv);
  const std::string with_compiler = urdf::with_mujoco_compiler(text, compiler, &error);
  if (!error.empty()) {
    c.p.add("model", cat(d.model_path, ": ", error), "check the URDF file");
    return false;
  }
  CompileResult r = compile_text(d.model_path, with_compiler, raw.assets, true);
  if (!r.model) {
    c.p.add("model", cat("MuJoCo 2.2.2 cannot compile ", d.model_path, ": ", r.error), compile_fix(r.error, true));
    return false;
  }
  raw.m = std::move(r.model);
  raw.edit_text = std::move(r.saved);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Checks on the file as compiled, before frugal's edits

bool is_hinge(const mjModel* m, const std::string& name) {
  const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
  return id >= 0 && m->jnt_type[id] == mjJNT_HINGE;
}

void check_joint_name(Context& c, const mjModel* m, const std::string& name, const std::string& field) {
  const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
  if (id < 0)
    c.p.add(field, cat("unknown joint \"", name, "\": ", c.model_file, " has no joint of that name"),
            "use a joint name of the model file (MuJoCo's compile keeps the file's names)");
  else if (m->jnt_type[id] != mjJNT_HINGE)
    c.p.add(field, cat("joint \"", name, "\" is a ", joint_type_name(m->jnt_type[id]), " joint, not a hinge"),
            "name a hinge (revolute) joint");
}

void check_body_name(Context& c, const mjModel* m, const std::string& name, const std::string& field) {
  if (!name.empty() && mj_name2id(m, mjOBJ_BODY, name.c_str()) < 0)
    c.p.add(field, cat("unknown body \"", name, "\": ", c.model_file, " has no body (URDF: link) of that name"),
            "use a body/link name of the model file; fixed URDF links are bodies of their own");
}

void check_frame(Context& c, const mjModel* m, const FrameSpec& f, const std::string& field) {
  if (!f.site.empty() && mj_name2id(m, mjOBJ_SITE, f.site.c_str()) < 0)
    c.p.add(field + ".site", cat("unknown site \"", f.site, "\": ", c.model_file, " has no site of that name"),
            "use {\"body\": \"<body>\", \"pos\": [x, y, z], \"rpy\": [r, p, y]} (no site needed in the file)");
  check_body_name(c, m, f.body, field + ".body");
}

void check_contacts(Context& c, const mjModel* m, const ContactSpec& s, const std::string& field) {
  for (size_t k = 0; k < s.sites.size(); ++k)
    if (mj_name2id(m, mjOBJ_SITE, s.sites[k].c_str()) < 0)
      c.p.add(cat(field, ".sites[", k, "]"), cat("unknown site \"", s.sites[k], "\": ", c.model_file, " has no site of that name"),
              "give the sole as a rectangle on the foot's body instead: {\"body\", \"center\", \"size\", \"rpy\"}");
  check_body_name(c, m, s.body, field + ".body");
}

// The couplings: the file's (URDF <mimic>, MJCF joint equalities) and the description's.
std::map<std::string, Coupling> collect_couplings(Context& c, const Raw& raw) {
  const mjModel* m = raw.m.get();
  std::map<std::string, Coupling> out;
  if (raw.is_urdf) {
    for (const urdf::Joint& j : raw.urdf.joints) {
      if (!j.has_mimic) continue;
      if (!is_hinge(m, j.mimic_joint) || !is_hinge(m, j.name)) {
        c.p.add("model", cat("<mimic> of joint \"", j.name, "\" names joint \"", j.mimic_joint, "\", which is not a revolute joint of ", c.model_file),
                "the URDF is inconsistent; fix the file's <mimic>, or describe the coupling in \"mimic_joints\"");
        continue;
      }
      out[j.name] = {j.name, j.mimic_joint, j.mimic_multiplier, j.mimic_offset, cat(c.model_file, " <mimic>"), false};
    }
  } else {
    for (int e = 0; e < m->neq; ++e) {
      const std::string ename = name_of(m, mjOBJ_EQUALITY, e);
      if (m->eq_type[e] != mjEQ_JOINT) {
        const char* kinds[] = {"connect", "weld", "joint", "tendon", "distance"};
        c.p.add("model", cat(c.model_file, ": equality constraint ", ename, " is a ", kinds[m->eq_type[e]],
                             " constraint; frugal supports joint couplings (<equality><joint joint1 joint2 polycoef>) only"),
                "use a model without closed kinematic loops or tendon couplings");
        continue;
      }
      if (!m->eq_active[e]) continue;  // inactive in the file: MuJoCo ignores it too
      const int j1 = m->eq_obj1id[e], j2 = m->eq_obj2id[e];
      const double* poly = m->eq_data + mjNEQDATA * e;
      if (j2 < 0) {
        c.p.add("model", cat(c.model_file, ": joint equality ", ename, " locks joint \"", name_of(m, mjOBJ_JOINT, j1), "\" (no joint2)"),
                "frugal supports couplings of two joints only");
        continue;
      }
      if (poly[2] != 0 || poly[3] != 0 || poly[4] != 0) {
        c.p.add("model", cat(c.model_file, ": joint equality ", ename, " is not linear (polycoef ", poly[0], " ", poly[1], " ",
                             poly[2], " ", poly[3], " ", poly[4], ")"),
                "frugal supports linear couplings (polycoef c0 c1 0 0 0) only");
        continue;
      }
      if (m->jnt_type[j1] != mjJNT_HINGE || m->jnt_type[j2] != mjJNT_HINGE) {
        c.p.add("model", cat(c.model_file, ": joint equality ", ename, " couples non-hinge joints"), "frugal supports hinge couplings only");
        continue;
      }
      // MuJoCo's joint equality is relative to qpos0: q1 − q1₀ = c0 + c1 (q2 − q2₀).
      const double r1 = m->qpos0[m->jnt_qposadr[j1]], r2 = m->qpos0[m->jnt_qposadr[j2]];
      const std::string f = name_of(m, mjOBJ_JOINT, j1);
      out[f] = {f, name_of(m, mjOBJ_JOINT, j2), poly[1], r1 + poly[0] - poly[1] * r2, cat(c.model_file, " equality ", ename), true};
    }
  }
  std::set<std::string> described;
  for (size_t i = 0; i < c.d.mimic_joints.size(); ++i) {
    const MimicSpec& s = c.d.mimic_joints[i];
    const std::string field = cat("mimic_joints[", i, "]");
    if (s.joint.empty() || s.driver.empty()) continue;  // reported by the parser
    const size_t before = c.p.size();
    check_joint_name(c, m, s.joint, field + ".joint");
    check_joint_name(c, m, s.driver, field + ".driver");
    if (!described.insert(s.joint).second)
      c.p.add(field + ".joint", cat("joint \"", s.joint, "\" is listed as a follower twice"), "keep one entry per follower");
    if (c.p.size() != before) continue;
    auto it = out.find(s.joint);
    if (it == out.end()) {
      out[s.joint] = {s.joint, s.driver, s.multiplier, s.offset, field, false};
      continue;
    }
    const Coupling& f = it->second;
    if (f.driver != s.driver || std::abs(f.multiplier - s.multiplier) > 1e-9 || std::abs(f.offset - s.offset) > 1e-9)
      c.p.add(field, cat("the description couples \"", s.joint, "\" = ", s.offset, " + ", s.multiplier, " · \"", s.driver, "\", but ",
                         f.source, " says \"", f.follower, "\" = ", f.offset, " + ", f.multiplier, " · \"", f.driver, "\""),
              "remove the entry (the file's coupling is used) or make it agree with the file");
  }
  for (const auto& name : c.d.passive_joints)
    if (out.count(name))
      c.p.add("passive_joints", cat("joint \"", name, "\" is a mimic follower (", out[name].source, "); it cannot be passive as well"),
              "remove it from \"passive_joints\"");
  return out;
}

struct Resolved {                 // a follower in terms of its ultimate (non-follower) driver
  std::string driver;
  double multiplier = 1, offset = 0;
};

std::map<std::string, Resolved> resolve_chains(Context& c, const std::map<std::string, Coupling>& couplings) {
  std::map<std::string, Resolved> out;
  std::set<std::set<std::string>> loops;
  for (const auto& [follower, first] : couplings) {
    Resolved r{first.driver, first.multiplier, first.offset};
    std::vector<std::string> chain = {follower};
    for (auto it = couplings.find(r.driver); it != couplings.end(); it = couplings.find(r.driver)) {
      if (auto at = std::find(chain.begin(), chain.end(), r.driver); at != chain.end()) {
        loops.insert(std::set<std::string>(at, chain.end()));
        r.driver.clear();  // no driver: the problem is reported once per loop below
        break;
      }
      chain.push_back(r.driver);
      // q_f = o + m q_d and q_d = o' + m' q_d' give q_f = (o + m o') + m m' q_d'.
      r.offset += r.multiplier * it->second.offset;
      r.multiplier *= it->second.multiplier;
      r.driver = it->second.driver;
    }
    out[follower] = r;
  }
  for (const auto& loop : loops) {
    std::string list;
    for (const auto& j : loop) list += (list.empty() ? "\"" : ", \"") + j + "\"";
    c.p.add("mimic_joints", cat("the mimic joints ", list, " follow each other in a loop"), "break the loop: one of them must be driven");
  }
  return out;
}

void check_structure(Context& c, const Raw& raw, int base) {
  const mjModel* m = raw.m.get();
  for (int j = 0; j < m->njnt; ++j) {
    const int b = m->jnt_bodyid[j];
    if (m->jnt_type[j] == mjJNT_FREE) {
      if (b != base)
        c.p.add("base_body", cat(c.model_file, " has a free joint on body \"", name_of(m, mjOBJ_BODY, b), "\", which is not the base body"),
                "frugal simulates one floating robot: name that body as \"base_body\", or remove the other free body");
      continue;
    }
    if (m->jnt_type[j] != mjJNT_HINGE)
      c.p.add("model", cat("joint \"", name_of(m, mjOBJ_JOINT, j), "\" is a ", joint_type_name(m->jnt_type[j]),
                           " joint; frugal supports hinge (revolute, continuous) joints besides the floating base"),
              "use a model whose joints are hinges");
    if (base >= 0 && b == base)
      c.p.add("base_body", cat("the base body \"", name_of(m, mjOBJ_BODY, base), "\" has joint \"", name_of(m, mjOBJ_JOINT, j),
                               "\" of its own; the floating base must be a rigid body"),
              "name as \"base_body\" the body above that joint");
    else if (base >= 0 && m->body_rootid[b] != base && m->body_rootid[b] != m->body_rootid[base])
      c.p.add("model", cat("body \"", name_of(m, mjOBJ_BODY, b), "\" has joints but is not part of the robot under \"", name_of(m, mjOBJ_BODY, base), "\""),
              "frugal simulates the robot alone");
  }
  if (m->ntendon > 0)
    c.p.add("model", cat(c.model_file, " has ", m->ntendon, " tendon(s); frugal does not support tendons"), "use a model without tendons");
}

// ---------------------------------------------------------------------------------------------
// The nominal posture and the geometry checks, on the final model

// Lowest world z of a collision geom at the current kinematics; NaN for planes and height fields.
double geom_lowest_z(const mjModel* m, const mjData* d, int g) {
  const double* p = d->geom_xpos + 3 * g;
  const double* R = d->geom_xmat + 9 * g;  // row-major: R[6..8] are the world-z components of the axes
  const double* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_BOX: return p[2] - std::abs(R[6]) * s[0] - std::abs(R[7]) * s[1] - std::abs(R[8]) * s[2];
    case mjGEOM_SPHERE: return p[2] - s[0];
    case mjGEOM_CAPSULE: return p[2] - std::abs(R[8]) * s[1] - s[0];
    case mjGEOM_CYLINDER: return p[2] - std::abs(R[8]) * s[1] - s[0] * std::sqrt(std::max(0.0, 1 - R[8] * R[8]));
    case mjGEOM_ELLIPSOID: return p[2] - std::sqrt(R[6] * R[6] * s[0] * s[0] + R[7] * R[7] * s[1] * s[1] + R[8] * R[8] * s[2] * s[2]);
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      double z = kInf;
      for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
        const float* x = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
        z = std::min(z, p[2] + R[6] * x[0] + R[7] * x[1] + R[8] * x[2]);
      }
      return z;
    }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

bool collides(const mjModel* m, int g) { return m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0; }

void nominal_posture(Context& c, BuiltRobot& r, const std::map<std::string, Resolved>& chains) {
  const mjModel* m = r.m.get();
  const NominalPostureSpec& np = c.d.nominal;
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(m->qpos0, m->nq);
  if (!np.keyframe.empty()) {
    const int key = mj_name2id(m, mjOBJ_KEY, np.keyframe.c_str());
    if (key < 0) {
      c.p.add("nominal_posture.keyframe", cat("unknown keyframe \"", np.keyframe, "\": ", c.model_file, " has no <key> of that name"),
              "give the posture as joint values: \"nominal_posture\": {\"joints\": {\"<joint>\": rad, ...}}");
      return;
    }
    q = Eigen::Map<const Eigen::VectorXd>(m->key_qpos + key * m->nq, m->nq);
    const double n = q.segment<4>(3).norm();
    if (!(n > 0.5)) {
      c.p.add("nominal_posture.keyframe", cat("keyframe \"", np.keyframe, "\": its base quaternion is not a rotation"), "fix the keyframe");
      return;
    }
    q.segment<4>(3) /= n;
  } else {
    std::map<std::string, double> given;
    for (const auto& [name, value] : np.joints) {
      const std::string field = "nominal_posture.joints." + name;
      const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      if (id < 0 || m->jnt_type[id] != mjJNT_HINGE) {
        check_joint_name(c, m, name, field);
        continue;
      }
      if (m->jnt_limited[id] && (value < m->jnt_range[2 * id] - 1e-9 || value > m->jnt_range[2 * id + 1] + 1e-9))
        c.p.add(field, cat(value, " rad is outside the joint's range [", m->jnt_range[2 * id], ", ", m->jnt_range[2 * id + 1], "] rad"),
                "choose a value inside the range");
      given[name] = value;
      q[m->jnt_qposadr[id]] = value;
    }
    for (const auto& [follower, ch] : chains) {  // followers from their drivers
      const int f = mj_name2id(m, mjOBJ_JOINT, follower.c_str()), dr = mj_name2id(m, mjOBJ_JOINT, ch.driver.c_str());
      if (f < 0 || dr < 0) continue;
      const double value = ch.offset + ch.multiplier * q[m->jnt_qposadr[dr]];
      if (auto it = given.find(follower); it != given.end() && std::abs(it->second - value) > 1e-6)
        c.p.add("nominal_posture.joints." + follower,
                cat(it->second, " rad, but it is a mimic follower of \"", ch.driver, "\" and must be ", value, " rad"),
                "drop the follower's value (frugal computes it) or make it agree");
      q[m->jnt_qposadr[f]] = value;
    }
    q.segment<4>(3) = Eigen::Vector4d(np.base_quat[0], np.base_quat[1], np.base_quat[2], np.base_quat[3]);
    q.head<3>() = Eigen::Vector3d(np.base_pos[0], np.base_pos[1], np.base_pos[2]);
  }
  r.nominal_q = q;
  if (r.left_contacts.empty() || r.right_contacts.empty()) return;

  // Contacts at that posture: level, and on the feet's collision geometry.
  mjData* d = mj_makeData(m);
  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
  mj_kinematics(m, d);
  double lowest = kInf, highest = -kInf;
  for (const auto* list : {&r.left_contacts, &r.right_contacts})
    for (int s : *list) {
      lowest = std::min(lowest, d->site_xpos[3 * s + 2]);
      highest = std::max(highest, d->site_xpos[3 * s + 2]);
    }
  if (np.keyframe.empty() && np.base_on_floor) {
    r.nominal_q[2] -= lowest;  // upright over the origin, the lowest contact point at z = 0
    Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = r.nominal_q;
    mj_kinematics(m, d);
  }
  if (highest - lowest > kLevelTolerance_m)
    c.p.add("nominal_posture", cat("the contact points are not level at the nominal posture: they span ", mm(highest - lowest),
                                   " mm in height, so the robot would not stand on both soles"),
            "adjust the posture (e.g. hip pitch + knee + ankle pitch summing to zero keeps the soles flat) or the contact points");
  const std::pair<const char*, const ContactSpec*> feet[] = {{"contacts.left_foot", &c.d.left_foot_contacts},
                                                              {"contacts.right_foot", &c.d.right_foot_contacts}};
  const std::vector<FrameId>* sites[] = {&r.left_contacts, &r.right_contacts};
  for (int k = 0; k < 2; ++k) {
    const int body = m->site_bodyid[sites[k]->front()];
    double zc = kInf, zg = kInf;
    for (int s : *sites[k]) zc = std::min(zc, d->site_xpos[3 * s + 2]);
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == body && collides(m, g))
        if (const double z = geom_lowest_z(m, d, g); !std::isnan(z)) zg = std::min(zg, z);
    if (!std::isfinite(zg)) {
      c.p.add(feet[k].first, cat("body \"", name_of(m, mjOBJ_BODY, body), "\" has no collision geometry: in the simulation nothing of it touches the floor"),
              "put the contact points on the foot's body that has the sole's collision geometry");
    } else if (std::abs(zg - zc) > kSoleTolerance_m) {
      c.p.add(feet[k].first, cat("the contact points are ", mm(std::abs(zg - zc)), " mm ", zg > zc ? "below" : "above",
                                 " the lowest point of body \"", name_of(m, mjOBJ_BODY, body),
                                 "\"'s collision geometry at the nominal posture (the simulated sole ", zg > zc ? "floats above the floor they are on" : "touches the floor before them", ")"),
              "put them on the sole's underside: move them by " + mm(zg - zc) + " mm along the world z at the nominal posture");
    }
  }
  mj_deleteData(d);
}

// ---------------------------------------------------------------------------------------------
// Joints: kind, gains, limits

void resolve_joints(Context& c, BuiltRobot& r, const Raw& raw, const std::map<std::string, Resolved>& chains) {
  const mjModel* m = r.m.get();
  const std::set<std::string> passive(c.d.passive_joints.begin(), c.d.passive_joints.end());
  std::map<std::string, std::vector<std::string>> missing;  // field -> joints
  std::map<std::string, int> index;
  for (int id = 0; id < m->njnt; ++id) {
    if (m->jnt_type[id] != mjJNT_HINGE) continue;
    Joint j;
    j.name = name_of(m, mjOBJ_JOINT, id);
    j.q_index = m->jnt_qposadr[id];
    j.v_index = m->jnt_dofadr[id];
    j.kind = chains.count(j.name) ? JointKind::mimic : passive.count(j.name) ? JointKind::passive : JointKind::servoed;
    j.lower = m->jnt_limited[id] ? m->jnt_range[2 * id] : -kInf;
    j.upper = m->jnt_limited[id] ? m->jnt_range[2 * id + 1] : kInf;
    j.armature = m->dof_armature[j.v_index];
    std::map<std::string, std::string> set_by;
    const JointSpec spec = c.d.joint(j.name, &set_by);
    const urdf::Joint* uj = raw.is_urdf ? raw.urdf.joint(j.name) : nullptr;

    // Defaults of the limits from the model file: URDF <limit effort velocity>, MJCF actuator ranges.
    double file_torque = kInf, file_velocity = kInf;
    std::string torque_source;
    if (uj && uj->effort) {
      file_torque = *uj->effort;
      torque_source = "its URDF <limit effort>";
    }
    if (uj && uj->velocity && *uj->velocity > 0) file_velocity = *uj->velocity;
    for (int a = 0; a < m->nu && !uj; ++a) {
      if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != id) continue;
      const double gear = std::abs(m->actuator_gear[6 * a]);
      if (m->actuator_forcelimited[a]) {
        file_torque = std::min(-m->actuator_forcerange[2 * a], m->actuator_forcerange[2 * a + 1]);
        torque_source = "its actuator's forcerange";
      } else if (m->actuator_ctrllimited[a] && m->actuator_gaintype[a] == mjGAIN_FIXED && m->actuator_biastype[a] == mjBIAS_NONE) {
        file_torque = gear * m->actuator_gainprm[mjNGAIN * a] * std::min(-m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
        torque_source = "its motor's ctrlrange × gear";
      }
    }
    const std::string own = "joints." + j.name;
    if (j.kind == JointKind::servoed) {
      j.kp = spec.kp;
      j.kv = spec.kv;
      if (std::isnan(spec.kp)) missing["kp"].push_back(j.name);
      if (std::isnan(spec.kv)) missing["kv"].push_back(j.name);
      j.torque_limit = !std::isnan(spec.torque_limit) ? spec.torque_limit : file_torque;
      j.velocity_limit = !std::isnan(spec.velocity_limit) ? spec.velocity_limit : file_velocity;
      if (std::isnan(spec.torque_limit) && file_torque == 0)
        c.p.add("passive_joints", cat("joint \"", j.name, "\" is servoed, but ", torque_source, " is 0 N·m (a joint without a motor?)"),
                cat("list \"", j.name, "\" in \"passive_joints\", or set its \"torque_limit\" in \"joints\""));
      else if (!std::isfinite(j.torque_limit))
        missing["torque_limit"].push_back(j.name);
      if (!std::isfinite(j.velocity_limit)) missing["velocity_limit"].push_back(j.name);
    } else {
      for (const char* f : {"kp", "kv", "torque_limit"})
        if (set_by.count(f) && set_by[f] == own)
          c.p.add(own + "." + f, cat("joint \"", j.name, "\" is ", j.kind == JointKind::mimic ? "a mimic follower" : "passive",
                                      ": frugal's servo does not drive it, so its ", f, " has no effect"),
                  cat("remove \"", f, "\" from its entry", j.kind == JointKind::passive ? ", or remove it from \"passive_joints\" to servo it" : ""));
      j.velocity_limit = !std::isnan(spec.velocity_limit) ? spec.velocity_limit : file_velocity;
    }
    index[j.name] = static_cast<int>(r.joints.size());
    r.joints.push_back(j);
    r.joint_mj_id.push_back(id);
  }
  for (const auto& [field, joints] : missing) {
    std::string list;
    for (size_t k = 0; k < joints.size(); ++k) list += (k ? ", " : "") + std::string("\"") + joints[k] + "\"";
    const bool limit = field == "torque_limit" || field == "velocity_limit";
    // A URDF names its motors in <transmission>s: those of these joints without one are likely passive.
    std::string no_motor;
    bool any_transmission = false;
    for (const urdf::Joint& uj : raw.urdf.joints) any_transmission = any_transmission || uj.has_transmission;
    for (const auto& name : joints)
      if (const urdf::Joint* uj = raw.urdf.joint(name); any_transmission && uj && !uj->has_transmission)
        no_motor += (no_motor.empty() ? "\"" : ", \"") + name + "\"";
    c.p.add("joints", cat("\"", field, "\" is set for no servoed joint of: ", list,
                          limit ? (field == "torque_limit" ? " (and the model file gives no torque limit for them)"
                                                           : " (and the model file gives no velocity limit for them)")
                                : ""),
            cat("add \"", field, "\" to an entry that covers them (a \"@<group>\" entry, \"@default\" or their own)",
                limit ? "" : ", or list joints without a motor in \"passive_joints\"",
                no_motor.empty() ? "" : cat(" (", no_motor, " ha", no_motor.find(',') == std::string::npos ? "s" : "ve",
                                            " no <transmission> in the URDF)")));
  }
  for (Joint& j : r.joints) {
    if (j.kind != JointKind::mimic) continue;
    const Resolved& ch = chains.at(j.name);
    j.driver = index.count(ch.driver) ? index[ch.driver] : -1;  // -1 in a loop (reported)
    j.multiplier = ch.multiplier;
    j.offset = ch.offset;
  }
  for (int k = 0; k < static_cast<int>(r.joints.size()); ++k)
    (r.joints[k].kind == JointKind::servoed ? r.servoed : r.joints[k].kind == JointKind::passive ? r.passive : r.mimic).push_back(k);
}

// ---------------------------------------------------------------------------------------------
// Floor, collision filters, contact parameters

void setup_contacts(Context& c, BuiltRobot& r, bool frugal_filters) {
  mjModel* m = r.m.get();
  const int added_floor = mj_name2id(m, mjOBJ_GEOM, kFloor);
  const SimulationSpec& sim = c.d.simulation;
  std::vector<char> floor_body(m->nbody, 0);
  for (int b : r.floor_contact_bodies) floor_body[b] = 1;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == 0 && m->geom_type[g] == mjGEOM_PLANE) r.floor_geoms.push_back(g);
  // Bits: 1 = floor, 2 = robot. Floor against every collision geom of the robot; robot against robot
  // only with self_collision (MuJoCo still skips parent-child and welded pairs).
  const bool self = sim.self_collision.value_or(false);
  if (!frugal_filters && added_floor >= 0) {
    // The file's own filters: frugal's floor takes every bit the robot's collision geoms have.
    int contype = 0, conaffinity = 0;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] != 0) {
        contype |= m->geom_conaffinity[g];
        conaffinity |= m->geom_contype[g];
      }
    m->geom_contype[added_floor] = contype;
    m->geom_conaffinity[added_floor] = conaffinity;
  }
  for (int g = 0; g < m->ngeom; ++g) {
    const bool is_floor = std::find(r.floor_geoms.begin(), r.floor_geoms.end(), g) != r.floor_geoms.end();
    if (frugal_filters) {
      if (is_floor) {
        m->geom_contype[g] = 1;
        m->geom_conaffinity[g] = 2;
      } else if (m->geom_bodyid[g] != 0 && collides(m, g)) {  // visual geoms (0, 0) stay out of it
        m->geom_contype[g] = 2;
        m->geom_conaffinity[g] = self ? 3 : 1;
      }
    }
    if (sim.sole_contact && (is_floor || (floor_body[m->geom_bodyid[g]] && collides(m, g)))) {
      for (int k = 0; k < 3; ++k) m->geom_friction[3 * g + k] = sim.sole_contact->friction[k];
      for (int k = 0; k < 2; ++k) m->geom_solref[mjNREF * g + k] = sim.sole_contact->solref[k];
      for (int k = 0; k < 3; ++k) m->geom_solimp[mjNIMP * g + k] = sim.sole_contact->solimp[k];
    }
  }
  if (!sim.joint_friction)
    for (int i = 0; i < m->nv; ++i) m->dof_frictionloss[i] = 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

BuiltRobot build_robot(const RobotDescription& d, ProblemList& problems) {
  BuiltRobot r;
  Context c{d, problems, file_name(d.model_path)};
  if (d.model_path.empty() || !fs::is_regular_file(d.model_path)) return r;  // reported by the parser
  Raw raw;
  if (!compile_raw(c, raw)) return r;
  const mjModel* m0 = raw.m.get();

  // Names against the file as compiled.
  check_body_name(c, m0, d.base_body, "base_body");
  check_body_name(c, m0, d.torso_body, "torso_body");
  const int base0 = d.base_body.empty() ? -1 : mj_name2id(m0, mjOBJ_BODY, d.base_body.c_str());
  bool add_free_joint = false;
  if (base0 >= 0) {
    const bool has_free = m0->body_jntnum[base0] == 1 && m0->jnt_type[m0->body_jntadr[base0]] == mjJNT_FREE;
    if (!has_free && m0->body_parentid[base0] != 0) {
      int top = base0;
      while (m0->body_parentid[top] != 0) top = m0->body_parentid[top];
      c.p.add("base_body", cat("body \"", d.base_body, "\" is not a child of the world (its parent is \"",
                               name_of(m0, mjOBJ_BODY, m0->body_parentid[base0]), "\"); MuJoCo allows a free joint on top-level bodies only"),
              cat("name the model's top-level body \"", name_of(m0, mjOBJ_BODY, top), "\" as \"base_body\""));
    }
    add_free_joint = !has_free;
  }
  check_structure(c, raw, base0);
  for (const auto& [field, f] : {std::pair{"frames.left_hand", &d.left_hand}, {"frames.right_hand", &d.right_hand},
                                 {"frames.left_foot", &d.left_foot}, {"frames.right_foot", &d.right_foot},
                                 {"frames.torso", &d.torso}})
    check_frame(c, m0, *f, field);
  check_contacts(c, m0, d.left_foot_contacts, "contacts.left_foot");
  check_contacts(c, m0, d.right_foot_contacts, "contacts.right_foot");
  for (size_t k = 0; k < d.floor_contact_bodies.size(); ++k) check_body_name(c, m0, d.floor_contact_bodies[k], cat("floor_contact_bodies[", k, "]"));
  for (const auto& [group, members] : d.joint_groups)
    for (size_t k = 0; k < members.size(); ++k) check_joint_name(c, m0, members[k], cat("joint_groups.", group, "[", k, "]"));
  for (size_t k = 0; k < d.passive_joints.size(); ++k) check_joint_name(c, m0, d.passive_joints[k], cat("passive_joints[", k, "]"));
  for (const auto& [key, spec] : d.joint_entries)
    if (key[0] != '@') check_joint_name(c, m0, key, "joints." + key);
  if (!d.nominal.keyframe.empty() && raw.is_urdf)
    c.p.add("nominal_posture.keyframe", "a URDF has no keyframes", "give the posture as joint values: {\"joints\": {\"<joint>\": rad, ...}}");
  const std::map<std::string, Coupling> couplings = collect_couplings(c, raw);
  const std::map<std::string, Resolved> chains = resolve_chains(c, couplings);

  int planes = 0;
  for (int g = 0; g < m0->ngeom; ++g) planes += m0->geom_bodyid[g] == 0 && m0->geom_type[g] == mjGEOM_PLANE;
  if (d.floor == FloorMode::model && planes == 0)
    c.p.add("floor", cat(c.model_file, " has no plane in its world body"), "use \"floor\": \"add\" (or \"auto\"): frugal adds one");
  const bool add_floor = d.floor == FloorMode::add || (d.floor == FloorMode::automatic && planes == 0);

  // The edits, each skipped where its names were wrong (already reported).
  std::vector<std::pair<std::string, const FrameSpec*>> body_frames;
  for (const auto& [role, f] : {std::pair{"left_hand", &d.left_hand}, {"right_hand", &d.right_hand},
                                {"left_foot", &d.left_foot}, {"right_foot", &d.right_foot}, {"torso", &d.torso}})
    if (!f->body.empty() && mj_name2id(m0, mjOBJ_BODY, f->body.c_str()) >= 0) body_frames.emplace_back(role, f);
  std::vector<std::pair<std::string, const ContactSpec*>> body_contacts;
  for (const auto& [foot, s] : {std::pair{"left_foot", &d.left_foot_contacts}, {"right_foot", &d.right_foot_contacts}})
    if (!s->body.empty() && mj_name2id(m0, mjOBJ_BODY, s->body.c_str()) >= 0) body_contacts.emplace_back(foot, s);
  std::vector<std::pair<std::string, double>> armature;
  for (int id = 0; id < m0->njnt; ++id)
    if (m0->jnt_type[id] == mjJNT_HINGE)
      if (const double a = d.joint(name_of(m0, mjOBJ_JOINT, id)).armature; !std::isnan(a)) armature.emplace_back(name_of(m0, mjOBJ_JOINT, id), a);
  const SimulationSpec& sim = d.simulation;
  bool new_couplings = false, file_couplings = false;
  for (const auto& [f, cp] : couplings) (cp.in_file ? file_couplings : new_couplings) = true;
  const bool options = sim.timestep_s || !sim.integrator.empty() || !sim.cone.empty() || sim.impratio;
  const bool edit = raw.is_urdf || add_free_joint || add_floor || !body_frames.empty() || !body_contacts.empty() ||
                    new_couplings || (file_couplings && sim.mimic_solref) || !armature.empty() || options;

  if (!edit) {
    r.m = std::move(raw.m);
  } else {
    try {
      mjcf::Document doc(raw.is_urdf ? raw.edit_text : read_file(d.model_path), fs::path(d.model_path).parent_path().string());
      if (!raw.is_urdf)
        for (const auto& [k, v] : d.compiler) doc.set_compiler(k, v);
      // The compiled file has these bodies and joints; its text must too (a name MuJoCo made up, e.g.
      // by a <replicate>, would not be there).
      auto in_text = [&](bool found, const std::string& what, const std::string& field) {
        if (!found)
          c.p.add(field, cat(what, " is in the compiled model but not in the text of ", c.model_file, ", so frugal cannot edit it"),
                  "name an element the file itself defines");
      };
      if (add_free_joint && base0 >= 0 && m0->body_parentid[base0] == 0) {
        in_text(doc.add_free_joint(d.base_body, kFreeJoint), cat("body \"", d.base_body, "\""), "base_body");
        // Bodies come out in tree order, so the base's free joint is qpos 0..6 if no body before it moves.
        doc.prepend_base_to_keys("0 0 0 1 0 0 0");
      }
      if (add_floor) doc.add_floor(kFloor);
      for (const auto& [role, f] : body_frames)
        in_text(doc.add_site(f->body, frame_site_name(role), f->pos, f->quat), cat("body \"", f->body, "\""), "frames." + role + ".body");
      for (const auto& [foot, s] : body_contacts) {
        bool found = true;
        for (size_t k = 0; k < s->points.size(); ++k) found = doc.add_site(s->body, contact_site_name(foot, k), s->points[k], {1, 0, 0, 0}) && found;
        in_text(found, cat("body \"", s->body, "\""), "contacts." + foot + ".body");
      }
      for (const auto& [f, cp] : couplings) {
        if (cp.in_file) {
          if (sim.mimic_solref) doc.set_joint_equality_solref(f, *sim.mimic_solref);
          continue;
        }
        const int jf = mj_name2id(m0, mjOBJ_JOINT, cp.follower.c_str()), jd = mj_name2id(m0, mjOBJ_JOINT, cp.driver.c_str());
        const double rf = m0->qpos0[m0->jnt_qposadr[jf]], rd = m0->qpos0[m0->jnt_qposadr[jd]];
        doc.add_joint_equality("frugal_mimic_" + f, cp.follower, cp.driver, cp.offset + cp.multiplier * rd - rf, cp.multiplier,
                               sim.mimic_solref.value_or(kMimicSolref));
      }
      for (const auto& [joint, a] : armature)
        in_text(doc.set_joint_attribute(joint, "armature", mjcf::number_text(a)), cat("joint \"", joint, "\""), "joints");
      if (sim.timestep_s) doc.set_option("timestep", mjcf::number_text(*sim.timestep_s));
      if (!sim.integrator.empty()) doc.set_option("integrator", sim.integrator);
      if (!sim.cone.empty()) doc.set_option("cone", sim.cone);
      if (sim.impratio) doc.set_option("impratio", mjcf::number_text(*sim.impratio));
      // A URDF's save has no directory of its own: name it beside the URDF (the VFS holds its meshes).
      const std::string as = raw.is_urdf ? (fs::path(d.model_path).replace_extension(".frugal.xml")).string() : d.model_path;
      CompileResult res = compile_text(as, doc.text(), raw.assets, false);
      if (!res.model) {
        c.p.add("model", cat("the model frugal makes from ", c.model_file, " does not compile: ", res.error),
                "report this with the model file: frugal's additions (free joint, floor, sites, equalities) should always compile");
        return r;
      }
      r.m = std::move(res.model);
    } catch (const std::exception& e) {
      c.p.add("model", cat("cannot edit ", c.model_file, ": ", e.what()), "check the model file");
      return r;
    }
  }
  mjModel* m = r.m.get();

  // Resolution on the final model.
  r.base_body = base0 >= 0 ? mj_name2id(m, mjOBJ_BODY, d.base_body.c_str()) : -1;
  r.torso_body = d.torso_body.empty() ? -1 : mj_name2id(m, mjOBJ_BODY, d.torso_body.c_str());
  if (r.base_body >= 0 && (m->njnt < 1 || m->jnt_type[0] != mjJNT_FREE || m->jnt_bodyid[0] != r.base_body))
    c.p.add("base_body", cat("the free joint of \"", d.base_body, "\" is not the model's first joint (a body before it in ", c.model_file, " has joints)"),
            "frugal's state layout needs the floating base first; reorder the file's bodies");
  auto site_of = [&](const FrameSpec& f, const std::string& role) {
    const std::string n = !f.site.empty() ? f.site : frame_site_name(role);
    return f.given() ? mj_name2id(m, mjOBJ_SITE, n.c_str()) : -1;
  };
  r.left_hand = site_of(d.left_hand, "left_hand");
  r.right_hand = site_of(d.right_hand, "right_hand");
  r.left_foot = site_of(d.left_foot, "left_foot");
  r.right_foot = site_of(d.right_foot, "right_foot");
  r.torso = site_of(d.torso, "torso");
  std::set<int> contact_bodies;
  for (const auto& [foot, s, out] : {std::tuple{"left_foot", &d.left_foot_contacts, &r.left_contacts},
                                     {"right_foot", &d.right_foot_contacts, &r.right_contacts}}) {
    const size_t n = s->sites.empty() ? s->points.size() : s->sites.size();
    for (size_t k = 0; k < n; ++k) {
      const int id = mj_name2id(m, mjOBJ_SITE, (s->sites.empty() ? contact_site_name(foot, k) : s->sites[k]).c_str());
      if (id < 0) {
        out->clear();
        break;
      }
      out->push_back(id);
      contact_bodies.insert(m->site_bodyid[id]);
    }
  }
  if (d.floor_contact_bodies.empty()) {
    r.floor_contact_bodies.assign(contact_bodies.begin(), contact_bodies.end());
  } else {
    for (const auto& b : d.floor_contact_bodies)
      if (const int id = mj_name2id(m, mjOBJ_BODY, b.c_str()); id >= 0) r.floor_contact_bodies.push_back(id);
  }
  setup_contacts(c, r, raw.is_urdf || sim.self_collision.has_value());
  resolve_joints(c, r, raw, chains);
  nominal_posture(c, r, chains);
  // The simulator checks its servos at its own step; here only when the description names the step.
  if (sim.timestep_s) check_servo_stiffness(d, r, *sim.timestep_s, problems);
  return r;
}

BuiltRobot load_and_build_robot(const std::string& description_path, RobotDescription* description) {
  std::error_code ec;
  const fs::path abs = fs::absolute(description_path, ec);
  ProblemList problems(ec ? description_path : abs.lexically_normal().string());
  *description = parse_robot_description(description_path, problems);
  BuiltRobot r = build_robot(*description, problems);
  problems.throw_if_any();
  return r;
}

void check_servo_stiffness(const RobotDescription& d, const BuiltRobot& r, double h, ProblemList& problems) {
  const mjModel* m = r.m.get();
  if (!m || r.nominal_q.size() != m->nq) return;
  mjData* data = mj_makeData(m);
  Eigen::Map<Eigen::VectorXd>(data->qpos, m->nq) = r.nominal_q;
  mj_kinematics(m, data);
  mj_comPos(m, data);
  mj_crb(m, data);  // qM, armature included
  for (int k : r.servoed) {
    const Joint& j = r.joints[k];
    const double inertia = data->qM[m->dof_Madr[j.v_index]];
    std::map<std::string, std::string> set_by;
    d.joint(j.name, &set_by);
    const double own_inertia = inertia - j.armature;
    auto report = [&](const char* gain, double value, const char* unit, double ratio, double armature_needed, double step_max) {
      problems.add(set_by.count(gain) ? set_by[gain] + "." + gain : "joints",
                   cat("joint \"", j.name, "\": ", gain, " = ", value, " ", unit, " is too stiff for the physics step h = ", h, " s: ", gain,
                       std::string(gain) == "kp" ? "·h²/I = " : "·h/I = ", ratio, " > 1, with I = ", inertia,
                       " kg·m² the joint's inertia at the nominal posture (armature ", j.armature, " included)"),
                   cat("raise the joint's armature to ≥ ", armature_needed, " kg·m² (\"armature\" in its \"joints\" entry; the rotor inertia a geared motor "
                       "reflects), or use a physics step ≤ ", step_max, " s, or lower ", gain));
    };
    if (const double ratio = j.kp * h * h / inertia; ratio > 1)
      report("kp", j.kp, "N·m/rad", ratio, j.kp * h * h - own_inertia, std::sqrt(inertia / j.kp));
    if (const double ratio = j.kv * h / inertia; ratio > 1)
      report("kv", j.kv, "N·m·s/rad", ratio, j.kv * h - own_inertia, inertia / j.kv);
  }
  mj_deleteData(data);
}

}  // namespace frugal::model
