// What MuJoCo 2.2.2 does with a URDF, checked on models/kid/kid.urdf, and models/kid/robot.json
// checked against it: the MJCF round trip (URDF -> mj_saveLastXML -> + free joint, floor, mimic
// equalities -> mj_loadXML), the description's names, mimic list, passive joints and sole rectangles,
// standing 2 s with PD torques through qfrc_applied (no actuators), and the left hand's square by IK.
// A research tool for the loader stage of issue 18, not part of frugal's build.
//
// Build: g++ -O2 -std=c++17 -o /tmp/check_urdf models/kid/check/check_urdf.cc -lmujoco
// Run:   /tmp/check_urdf models/kid        (reads kid.urdf, meshes/ and robot.json there; writes only in /tmp/kidcheck)
// Exit status 1 when a check fails; the "load FAILED" lines of sections 1-2 are findings, not checks.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

std::string g_out = "/tmp/kidcheck";

void warn(const char* msg) { std::printf("    [mju_user_warning] %s\n", msg); }

std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) { std::fprintf(stderr, "cannot read %s\n", p.c_str()); std::exit(2); }
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
void write_file(const std::string& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string attr(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const size_t a = tag.find(key);
  if (a == std::string::npos) return "";
  const size_t b = tag.find('"', a + key.size());
  return tag.substr(a + key.size(), b - a - key.size());
}

// The URDF's own facts, by plain text scanning (enough for this generated file).
struct UrdfJoint {
  std::string name, type, parent, child;
  double effort = 0, velocity = 0;
  bool has_limit = false, mimic = false;
  std::string mimic_driver;
  double multiplier = 1, offset = 0;
};
struct UrdfFacts {
  std::vector<UrdfJoint> joints;  // file order
  std::map<std::string, double> link_mass;
  std::vector<std::string> links;  // file order
  std::set<std::string> transmitted;
  double total_mass = 0;
};

UrdfFacts scan_urdf(const std::string& t) {
  UrdfFacts u;
  size_t pos = 0;
  while ((pos = t.find("<link name=\"", pos)) != std::string::npos) {
    const size_t end_tag = t.find('>', pos);
    const std::string name = attr(t.substr(pos, end_tag - pos), "name");
    u.links.push_back(name);
    const bool selfclosing = t[end_tag - 1] == '/';
    const size_t close = selfclosing ? end_tag : t.find("</link>", pos);
    const std::string body = t.substr(pos, close - pos);
    const size_t m = body.find("<mass value=\"");
    double mass = m == std::string::npos ? 0 : std::atof(body.c_str() + m + 13);
    u.link_mass[name] = mass;
    u.total_mass += mass;
    pos = close;
  }
  pos = 0;
  while ((pos = t.find("<joint name=\"", pos)) != std::string::npos) {
    const size_t end_tag = t.find('>', pos);
    const std::string tag = t.substr(pos, end_tag - pos);
    const size_t close = t.find("</joint>", pos);
    const std::string body = t.substr(pos, close - pos);
    if (tag.find("type=\"") == std::string::npos) {  // a <transmission>'s <joint name="...">
      pos = close;
      continue;
    }
    UrdfJoint j;
    j.name = attr(tag, "name");
    j.type = attr(tag, "type");
    auto sub = [&](const char* el) {
      const size_t a = body.find(std::string("<") + el + " ");
      return a == std::string::npos ? std::string() : body.substr(a, body.find('>', a) - a);
    };
    j.parent = attr(sub("parent"), "link");
    j.child = attr(sub("child"), "link");
    const std::string lim = sub("limit");
    if (!lim.empty()) {
      j.has_limit = true;
      j.effort = std::atof(attr(lim, "effort").c_str());
      j.velocity = std::atof(attr(lim, "velocity").c_str());
    }
    const std::string mim = sub("mimic");
    if (!mim.empty()) {
      j.mimic = true;
      j.mimic_driver = attr(mim, "joint");
      const std::string mu = attr(mim, "multiplier"), of = attr(mim, "offset");
      j.multiplier = mu.empty() ? 1.0 : std::atof(mu.c_str());  // URDF defaults: multiplier 1, offset 0
      j.offset = of.empty() ? 0.0 : std::atof(of.c_str());
    }
    u.joints.push_back(j);
    pos = close;
  }
  pos = 0;
  while ((pos = t.find("<transmission", pos)) != std::string::npos) {
    const size_t close = t.find("</transmission>", pos);
    const std::string body = t.substr(pos, close - pos);
    const size_t a = body.find("<joint name=\"");
    if (a != std::string::npos) u.transmitted.insert(attr(body.substr(a, body.find('>', a) - a), "name"));
    pos = close;
  }
  return u;
}

// Inserts <mujoco>...</mujoco> right after the <robot ...> tag.
std::string with_mujoco(const std::string& urdf, const std::string& inner) {
  const size_t r = urdf.find("<robot");
  const size_t e = urdf.find('>', r) + 1;
  return urdf.substr(0, e) + "\n  <mujoco>" + inner + "</mujoco>" + urdf.substr(e);
}

mjModel* load(const std::string& path, std::string* error, const mjVFS* vfs = nullptr) {
  char err[2000] = "";
  mjModel* m = mj_loadXML(path.c_str(), vfs, err, sizeof err);
  if (error) *error = err;
  return m;
}

std::string body_list(const mjModel* m) {
  std::string s;
  for (int b = 0; b < m->nbody; ++b) s += std::string(b ? " " : "") + mj_id2name(m, mjOBJ_BODY, b);
  return s;
}

void print_counts(const char* what, const mjModel* m) {
  std::printf("  %s: nbody %d njnt %d nq %d nv %d ngeom %d nmesh %d nu %d neq %d total mass %.4f kg; body 1 '%s' has %d joint(s)\n",
              what, m->nbody, m->njnt, m->nq, m->nv, m->ngeom, m->nmesh, m->nu, m->neq, m->body_subtreemass[0],
              mj_id2name(m, mjOBJ_BODY, 1), m->body_jntnum[1]);
}

// ---------------------------------------------------------------------------------------------
// robot.json (the description proposed for issue 18), read with nlohmann::ordered_json so that
// "joints" entries apply in file order.

using Json = nlohmann::ordered_json;

struct Frame { std::string body; double pos[3] = {0, 0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; };
struct Rect { std::string body; double center[3] = {0, 0, 0}, size[2] = {0, 0}, R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; };
struct Mimic { std::string joint, driver; double multiplier = 1, offset = 0; };
struct Servo { double kp = NAN, kv = NAN, armature = 0, torque_limit = NAN; };

// URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll), row-major.
void rpy_to_mat(const Json& rpy, double* R) {
  const double r = rpy.at(0), p = rpy.at(1), y = rpy.at(2);
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p), cy = std::cos(y), sy = std::sin(y);
  const double M[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                       sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                       -sp,     cp * sr,                cp * cr};
  std::memcpy(R, M, sizeof M);
}

struct Description {
  std::string name, model, base_body, torso_body;
  std::map<std::string, Frame> frames;
  std::map<std::string, Rect> contacts;
  std::vector<std::string> floor_contact_bodies, passive;
  std::vector<std::pair<std::string, double>> nominal;
  std::map<std::string, std::vector<std::string>> groups;
  std::vector<Mimic> mimic;
  std::vector<std::pair<std::string, Servo>> entries;
  Json simulation;
  double fall_height = 0;

  bool in_group(const std::string& g, const std::string& j) const {
    const auto it = groups.find(g);
    return it != groups.end() && std::find(it->second.begin(), it->second.end(), j) != it->second.end();
  }
  // "@group" entries containing the joint in file order, then the joint's own entry; later fields override.
  Servo servo(const std::string& joint) const {
    Servo s;
    for (const auto& [key, e] : entries)
      if (key == joint || (key[0] == '@' && in_group(key.substr(1), joint))) {
        if (!std::isnan(e.kp)) s.kp = e.kp;
        if (!std::isnan(e.kv)) s.kv = e.kv;
        if (!std::isnan(e.armature)) s.armature = e.armature;
        if (!std::isnan(e.torque_limit)) s.torque_limit = e.torque_limit;
      }
    return s;
  }
};

Description read_description(const std::string& path) {
  std::ifstream f(path);
  if (!f) { std::fprintf(stderr, "cannot read %s\n", path.c_str()); std::exit(2); }
  const Json j = Json::parse(f);
  Description d;
  d.name = j.at("name");
  d.model = j.at("model");
  d.base_body = j.at("base_body");
  d.torso_body = j.at("torso_body");
  for (const auto& [k, v] : j.at("frames").items()) {
    Frame fr;
    fr.body = v.at("body");
    for (int i = 0; i < 3; ++i) fr.pos[i] = v.at("pos").at(i);
    if (v.contains("rpy")) rpy_to_mat(v.at("rpy"), fr.R);
    d.frames[k] = fr;
  }
  for (const auto& [k, v] : j.at("contacts").items()) {
    Rect r;
    r.body = v.at("body");
    for (int i = 0; i < 3; ++i) r.center[i] = v.at("center").at(i);
    for (int i = 0; i < 2; ++i) r.size[i] = v.at("size").at(i);
    if (v.contains("rpy")) rpy_to_mat(v.at("rpy"), r.R);
    d.contacts[k] = r;
  }
  d.floor_contact_bodies = j.at("floor_contact_bodies").get<std::vector<std::string>>();
  d.passive = j.at("passive_joints").get<std::vector<std::string>>();
  for (const auto& [k, v] : j.at("nominal_posture").at("joints").items()) d.nominal.emplace_back(k, v.get<double>());
  for (const auto& [k, v] : j.at("joint_groups").items()) d.groups[k] = v.get<std::vector<std::string>>();
  for (const auto& v : j.at("mimic_joints")) d.mimic.push_back({v.at("joint"), v.at("driver"), v.at("multiplier"), v.at("offset")});
  for (const auto& [k, v] : j.at("joints").items()) {
    Servo s;
    s.armature = NAN;
    if (v.contains("kp")) s.kp = v.at("kp");
    if (v.contains("kv")) s.kv = v.at("kv");
    if (v.contains("armature")) s.armature = v.at("armature");
    if (v.contains("torque_limit")) s.torque_limit = v.at("torque_limit");
    d.entries.emplace_back(k, s);
  }
  d.simulation = j.at("simulation");
  d.fall_height = j.at("fall_height_m");
  return d;
}

// Corners of a contact rectangle in the body frame.
void rect_corners(const Rect& r, double out[4][3]) {
  for (int c = 0; c < 4; ++c) {
    const double local[3] = {(c == 0 || c == 3 ? 0.5 : -0.5) * r.size[0], (c < 2 ? 0.5 : -0.5) * r.size[1], 0};
    double rot[3];
    mju_mulMatVec(rot, r.R, local, 3, 3);
    for (int k = 0; k < 3; ++k) out[c][k] = r.center[k] + rot[k];
  }
}

int g_failures = 0;
void expect(bool ok, const std::string& what) {
  std::printf("  [%s] %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok) ++g_failures;
}

// ---------------------------------------------------------------------------------------------

void section(const char* title) { std::printf("\n== %s\n", title); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) { std::fprintf(stderr, "usage: %s MODELS_KID_DIR\n", argv[0]); return 2; }
  const std::string dir = argv[1];
  const std::string urdf_path = dir + "/kid.urdf";
  const std::string urdf = read_file(urdf_path);
  const UrdfFacts facts = scan_urdf(urdf);
  const Description desc = read_description(dir + "/robot.json");
  std::system(("mkdir -p " + g_out).c_str());
  mju_user_warning = warn;
  std::printf("MuJoCo %d (mj_version)\n", mj_version());
  std::string err;

  // -------------------------------------------------------------------------------------------
  section("1. kid.urdf as it is (mj_loadXML on the .urdf, no <mujoco> element)");
  int n_movable = 0, n_fixed = 0, n_mimic = 0;
  for (const auto& j : facts.joints) {
    if (j.type == "fixed") ++n_fixed; else ++n_movable;
    if (j.mimic) ++n_mimic;
  }
  std::printf("  URDF: %zu links, %d movable joints, %d fixed joints, %d <mimic>, %zu <transmission>, link masses sum %.4f kg\n",
              facts.links.size(), n_movable, n_fixed, n_mimic, facts.transmitted.size(), facts.total_mass);
  mjModel* m0 = load(urdf_path, &err);
  if (!m0) { std::printf("  LOAD FAILED: %s\n", err.c_str()); return 1; }
  if (!err.empty()) std::printf("  load message: %s\n", err.c_str());
  print_counts("loaded", m0);
  std::printf("  bodies: %s\n", body_list(m0).c_str());
  {
    std::string missing;
    for (const auto& l : facts.links)
      if (mj_name2id(m0, mjOBJ_BODY, l.c_str()) < 0) missing += " " + l + " (" + std::to_string(facts.link_mass.at(l)) + " kg)";
    std::printf("  URDF links without a body of that name:%s\n", missing.c_str());
    double world_geoms = 0;
    for (int g = 0; g < m0->ngeom; ++g) world_geoms += m0->geom_bodyid[g] == 0;
    std::printf("  world body: mass %g, %g geom(s) (the root link's collision box sits on the world)\n", m0->body_mass[0], world_geoms);
    for (const char* b : {"torso", "head"}) {
      const int id = mj_name2id(m0, mjOBJ_BODY, b);
      std::printf("  body %-6s mass %.4g kg, %d geoms (URDF link alone: %.4g kg)\n", b, m0->body_mass[id], m0->body_geomnum[id],
                  facts.link_mass.at(b));
    }
  }
  {
    std::string order;
    for (int j = 0; j < m0->njnt; ++j) order += std::string(j ? " " : "") + mj_id2name(m0, mjOBJ_JOINT, j);
    std::string file_order;
    for (const auto& j : facts.joints)
      if (j.type != "fixed") file_order += (file_order.empty() ? "" : " ") + j.name;
    std::printf("  joint order (qpos): %s\n  joint order (file): %s\n  same order: %s\n", order.c_str(), file_order.c_str(),
                order == file_order ? "yes" : "no");
  }
  {
    int ncoll = 0, nvis = 0;
    for (size_t p = 0; (p = urdf.find("<collision>", p)) != std::string::npos; ++p) ++ncoll;
    for (size_t p = 0; (p = urdf.find("<visual>", p)) != std::string::npos; ++p) ++nvis;
    std::set<std::pair<int, int>> filt;
    std::set<int> groups;
    for (int g = 0; g < m0->ngeom; ++g) { filt.insert({m0->geom_contype[g], m0->geom_conaffinity[g]}); groups.insert(m0->geom_group[g]); }
    std::printf("  geoms: %d (URDF: %d <collision>, %d <visual>); contype/conaffinity pairs:", m0->ngeom, ncoll, nvis);
    for (auto [a, b] : filt) std::printf(" %d/%d", a, b);
    std::printf("; groups:");
    for (int g : groups) std::printf(" %d", g);
    std::printf("\n");
  }
  std::printf("  <mimic>: %d in the URDF, neq = %d, ntendon = %d (no warning printed above = dropped silently)\n", n_mimic, m0->neq,
              m0->ntendon);
  std::printf("  actuators: nu = %d for %zu <transmission> elements\n", m0->nu, facts.transmitted.size());
  std::printf("  option: timestep %g s, integrator %d (0 Euler), cone %d (0 pyramidal); nuser_jnt %d\n", m0->opt.timestep,
              m0->opt.integrator, m0->opt.cone, m0->nuser_jnt);
  for (const char* jn : {"l_knee", "l_toe", "l_grip_b"}) {
    const int j = mj_name2id(m0, mjOBJ_JOINT, jn), dof = m0->jnt_dofadr[j];
    const UrdfJoint* uj = nullptr;
    for (const auto& x : facts.joints) if (x.name == jn) uj = &x;
    std::printf("  joint %-8s: URDF effort %g velocity %g -> limited %d range [%g, %g], damping %g, frictionloss %g, armature %g\n", jn,
                uj->effort, uj->velocity, m0->jnt_limited[j], m0->jnt_range[2 * j], m0->jnt_range[2 * j + 1], m0->dof_damping[dof],
                m0->dof_frictionloss[dof], m0->dof_armature[dof]);
  }
  {
    char e2[1000] = "";
    const std::string saved = g_out + "/kid_default_saved.xml";
    if (!mj_saveLastXML(saved.c_str(), m0, e2, sizeof e2)) std::printf("  mj_saveLastXML failed: %s\n", e2);
    const std::string s = read_file(saved);
    std::printf("  mj_saveLastXML -> %s: contains <body name=\"pelvis\": %s; 'effort'/'velocity'/'actuator'/'equality' in it: %s/%s/%s/%s\n",
                saved.c_str(), s.find("<body name=\"pelvis\"") != std::string::npos ? "yes" : "no",
                s.find("effort") != std::string::npos ? "yes" : "no", s.find("velocity") != std::string::npos ? "yes" : "no",
                s.find("actuator") != std::string::npos ? "yes" : "no", s.find("equality") != std::string::npos ? "yes" : "no");
    const size_t k = s.find("<joint name=\"l_knee\"");
    std::printf("  its l_knee: %s\n", s.substr(k, s.find('>', k) - k + 1).c_str());
    const size_t w = s.find("<worldbody>");
    std::printf("  its worldbody starts: %s\n", s.substr(w, s.find("<body", w) - w).c_str());
  }

  // -------------------------------------------------------------------------------------------
  section("2. the <mujoco><compiler .../></mujoco> extension (copies of kid.urdf in " "/tmp/kidcheck/variants, meshes/ beside them)");
  const std::string vdir = g_out + "/variants";
  std::system(("mkdir -p " + vdir + " && rm -rf " + vdir + "/meshes && cp -r " + dir + "/meshes " + vdir + "/").c_str());
  struct Variant { const char* name; std::string inner; };
  const std::vector<Variant> variants = {
      {"fusestatic_false", "<compiler fusestatic=\"false\"/>"},
      {"discardvisual_false", "<compiler discardvisual=\"false\"/>"},
      {"discardvisual_false_strippath", "<compiler discardvisual=\"false\" strippath=\"true\"/>"},
      {"discardvisual_false_strippath_meshdir", "<compiler discardvisual=\"false\" strippath=\"true\" meshdir=\"meshes\"/>"},
      {"discardvisual_false_nostrippath_meshdir", "<compiler discardvisual=\"false\" strippath=\"false\" meshdir=\"meshes\"/>"},
      {"option_timestep", "<option timestep=\"0.001\" cone=\"elliptic\"/>"},
      {"angle_degree", "<compiler angle=\"degree\"/>"},
  };
  for (const auto& v : variants) {
    const std::string p = vdir + "/kid_" + v.name + ".urdf";
    write_file(p, with_mujoco(urdf, v.inner));
    mjModel* m = load(p, &err);
    std::printf("  %s  [%s]\n", v.name, v.inner.c_str());
    if (!m) { std::printf("    load FAILED: %s\n", err.c_str()); continue; }
    print_counts("  loaded", m);
    if (std::string(v.name) == "fusestatic_false") {
      std::printf("    bodies: %s\n", body_list(m).c_str());
      for (const char* b : {"pelvis", "battery", "imu_link", "camera_link"}) {
        const int id = mj_name2id(m, mjOBJ_BODY, b);
        std::printf("    body %-11s parent %-6s joints %d mass %g weldid->%s\n", b, mj_id2name(m, mjOBJ_BODY, m->body_parentid[id]),
                    m->body_jntnum[id], m->body_mass[id], mj_id2name(m, mjOBJ_BODY, m->body_weldid[id]));
      }
    }
    if (m->nmesh) {
      int geoms_mesh = 0;
      for (int g = 0; g < m->ngeom; ++g) geoms_mesh += m->geom_type[g] == mjGEOM_MESH;
      std::printf("    mesh '%s' (%d vertices), %d mesh geoms; geom groups of visuals: ", mj_id2name(m, mjOBJ_MESH, 0), m->mesh_vertnum[0], geoms_mesh);
      int vis = 0, vis_coll = 0;
      for (int g = 0; g < m->ngeom; ++g) if (m->geom_group[g] == 1) { ++vis; vis_coll += m->geom_contype[g] || m->geom_conaffinity[g]; }
      std::printf("%d geoms in group 1, %d of them colliding\n", vis, vis_coll);
    }
    if (std::string(v.name) == "option_timestep") std::printf("    timestep %g cone %d\n", m->opt.timestep, m->opt.cone);
    if (std::string(v.name) == "angle_degree") {
      const int j = mj_name2id(m, mjOBJ_JOINT, "l_knee");
      std::printf("    l_knee range [%g, %g] (radian kept: URDF forces radians)\n", m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
    }
    mj_deleteModel(m);
  }
  {  // balanceinertia: an inertia violating A + B >= C (common in CAD exports)
    std::string bad = urdf;
    const size_t l = bad.find("<link name=\"l_palm\">");
    const size_t a = bad.find("<inertia ", l), b = bad.find("/>", a);
    bad.replace(a, b - a, "<inertia ixx=\"0.0001\" ixy=\"0\" ixz=\"0\" iyy=\"0.0001\" iyz=\"0\" izz=\"0.0005\"");
    for (const char* inner : {"", "<compiler balanceinertia=\"true\"/>"}) {
      const std::string p = vdir + (inner[0] ? "/kid_badinertia_balance.urdf" : "/kid_badinertia.urdf");
      write_file(p, inner[0] ? with_mujoco(bad, inner) : bad);
      mjModel* m = load(p, &err);
      std::printf("  l_palm inertia (1e-4, 1e-4, 5e-4) %s: ", inner[0] ? "with balanceinertia=\"true\"" : "as is");
      if (!m) { std::printf("load FAILED: %s\n", err.c_str()); continue; }
      const int id = mj_name2id(m, mjOBJ_BODY, "l_palm");
      std::printf("loads, body_inertia = (%g, %g, %g)\n", m->body_inertia[3 * id], m->body_inertia[3 * id + 1], m->body_inertia[3 * id + 2]);
      mj_deleteModel(m);
    }
  }
  {  // a floating joint from a link named "world", or from a massless dummy root
    const size_t r = urdf.find("<link name=\"pelvis\">");
    for (const char* root : {"world", "base"}) {
      std::string f = urdf;
      f.insert(r, std::string("<link name=\"") + root + "\"/>\n  <joint name=\"floating_base\" type=\"floating\">\n    <parent link=\"" +
                      root + "\"/>\n    <child link=\"pelvis\"/>\n  </joint>\n  ");
      for (const char* inner : {"", "<compiler fusestatic=\"false\"/>"}) {
        const std::string p = vdir + "/kid_floating_" + root + (inner[0] ? "_nofuse" : "") + ".urdf";
        write_file(p, inner[0] ? with_mujoco(f, inner) : f);
        mjModel* m = load(p, &err);
        std::printf("  link '%s' + <joint type=\"floating\"> to pelvis%s: ", root, inner[0] ? " (fusestatic false)" : "");
        if (!m) { std::printf("load FAILED: %s\n", err.c_str()); continue; }
        const int pel = mj_name2id(m, mjOBJ_BODY, "pelvis");
        std::printf("loads; joint 0 '%s' type %d (0 = free) on body '%s'; pelvis parent '%s', mass %g; nq %d; bodies 0..2: %s %s %s\n",
                    mj_id2name(m, mjOBJ_JOINT, 0), m->jnt_type[0], mj_id2name(m, mjOBJ_BODY, m->jnt_bodyid[0]),
                    pel >= 0 ? mj_id2name(m, mjOBJ_BODY, m->body_parentid[pel]) : "-", pel >= 0 ? m->body_mass[pel] : -1, m->nq,
                    mj_id2name(m, mjOBJ_BODY, 0), mj_id2name(m, mjOBJ_BODY, 1), mj_id2name(m, mjOBJ_BODY, 2));
        mj_deleteModel(m);
      }
    }
  }
  {  // the extension without touching the file: an in-memory copy in a VFS
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const std::string text = with_mujoco(urdf, "<compiler fusestatic=\"false\" discardvisual=\"false\" strippath=\"true\" meshdir=\"meshes\"/>");
    mj_makeEmptyFileVFS(vfs.get(), "kid_vfs.urdf", static_cast<int>(text.size()));
    std::memcpy(vfs->filedata[vfs->nfile - 1], text.data(), text.size());
    const int add_dir = mj_addFileVFS(vfs.get(), (dir + "/meshes/").c_str(), "head.stl");
    std::printf("  VFS: mj_addFileVFS(vfs, \"<kid>/meshes/\", \"head.stl\") -> %d (2.2.2 reads the bare file name from the working directory)\n", add_dir);
    const int add = mj_addFileVFS(vfs.get(), nullptr, (dir + "/meshes/head.stl").c_str());
    std::printf("  VFS: mj_addFileVFS(vfs, NULL, \"<kid>/meshes/head.stl\") -> %d, stored as '%s'; with kid_vfs.urdf = kid.urdf + <mujoco> in memory:\n", add,
                vfs->filename[vfs->nfile - 1]);
    for (const char* name : {"kid_vfs.urdf", "/nonexistent/dir/kid_vfs.urdf"}) {
      mjModel* m = load(name, &err, vfs.get());
      std::printf("    mj_loadXML(\"%s\", vfs): ", name);
      if (!m) { std::printf("load FAILED: %s\n", err.c_str()); continue; }
      print_counts("loads", m);
      mj_deleteModel(m);
    }
    std::printf("  VFS names: mj_findFileVFS 'head.stl' %d, 'HEAD.STL' %d, 'some/dir/head.stl' %d (index, -1 = not found): path stripped, case folded\n",
                mj_findFileVFS(vfs.get(), "head.stl"), mj_findFileVFS(vfs.get(), "HEAD.STL"), mj_findFileVFS(vfs.get(), "some/dir/head.stl"));
    mj_deleteVFS(vfs.get());
  }
  {  // ASCII STL (common in published robots) vs 2.2.2's STL reader
    write_file(vdir + "/tetra_ascii.stl",
               "solid t\n"
               "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
               "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
               "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
               "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n");
    write_file(vdir + "/tetra.xml", "<mujoco><asset><mesh name=\"t\" file=\"tetra_ascii.stl\"/></asset><worldbody><body><freejoint/>"
                                    "<geom type=\"mesh\" mesh=\"t\"/></body></worldbody></mujoco>");
    mjModel* m = load(vdir + "/tetra.xml", &err);
    std::printf("  an ASCII STL mesh: %s\n", m ? "loads" : ("load FAILED: " + err).c_str());
    if (m) mj_deleteModel(m);
  }
  mj_deleteModel(m0);

  // -------------------------------------------------------------------------------------------
  section("3. self-collision with the URDF's collision filters (every geom contype 1 / conaffinity 1), nominal posture, no floor");
  {
    std::string e3;
    mjModel* m = load(urdf_path, &e3);  // welded, fused: enough for the geometry
    mjData* d = mj_makeData(m);
    for (const auto& [jn, val] : desc.nominal) d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, jn.c_str())]] = val;
    mj_forward(m, d);
    std::set<std::string> pairs;
    for (int c = 0; c < d->ncon; ++c)
      pairs.insert(std::string(mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom1])) + "-" +
                   mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom2]));
    std::printf("  %d contacts between the robot's own links:", d->ncon);
    for (const auto& p : pairs) std::printf(" %s", p.c_str());
    std::printf("\n  (parent-child pairs are filtered by MuJoCo; njmax %d, nconmax %d from 2.2.2's defaults)\n", m->njmax, m->nconmax);
    // legs crossed (hip roll -0.3 / +0.3): the links do collide with each other
    for (const auto& [jn, val] : std::map<std::string, double>{{"l_hip_roll", -0.3}, {"r_hip_roll", 0.3}})
      d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, jn.c_str())]] = val;
    mj_forward(m, d);
    pairs.clear();
    for (int c = 0; c < d->ncon; ++c)
      pairs.insert(std::string(mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom1])) + "-" +
                   mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[d->contact[c].geom2]));
    std::printf("  legs crossed (hip roll -0.3 / +0.3 rad): %d contacts between links:", d->ncon);
    for (const auto& p : pairs) std::printf(" %s", p.c_str());
    std::printf("\n");
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = 0.3 * std::sin(1.7 * i + 0.4);
    std::printf("  an arbitrary pose (q_i = 0.3 sin(1.7 i + 0.4)), mj_forward:\n");
    mj_forward(m, d);
    std::printf("  ... %d contacts (nconmax %d)\n", d->ncon, m->nconmax);
    mj_deleteData(d);
    mj_deleteModel(m);
  }

  // -------------------------------------------------------------------------------------------
  section("4. round trip, as frugal's loader could do it without touching the robot's files: kid.urdf + <mujoco><compiler "
          "fusestatic=\"false\" discardvisual=\"false\"/></mujoco> and head.stl in a VFS -> mj_saveLastXML to a temporary file -> "
          "+ free joint, floor, mimic equalities, option -> mj_loadXML from the VFS");
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  auto vfs_put = [&](const std::string& name, const std::string& text) {
    const int i = mj_findFileVFS(vfs.get(), name.c_str());
    if (i >= 0) mj_deleteFileVFS(vfs.get(), name.c_str());
    mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size()));
    std::memcpy(vfs->filedata[vfs->nfile - 1], text.data(), text.size());
  };
  mj_addFileVFS(vfs.get(), nullptr, (dir + "/meshes/head.stl").c_str());
  vfs_put("kid.urdf", with_mujoco(urdf, "<compiler fusestatic=\"false\" discardvisual=\"false\" strippath=\"true\"/>"));
  mjModel* mu = load("kid.urdf", &err, vfs.get());  // the URDF's own model (welded root): reference for the comparison
  if (!mu) { std::printf("  load FAILED: %s\n", err.c_str()); return 1; }
  print_counts("URDF model", mu);
  std::string saved_text;
  {
    char e2[1000] = "";
    const std::string saved = g_out + "/kid_saved.xml";
    if (!mj_saveLastXML(saved.c_str(), mu, e2, sizeof e2)) { std::printf("  mj_saveLastXML FAILED: %s\n", e2); return 1; }
    saved_text = read_file(saved);
    const size_t p = saved_text.find("<body name=\"pelvis\"");
    const size_t q = saved_text.find("<body", p + 5);
    std::printf("  saved %s (%zu bytes): starts\n%s\n  ...its pelvis:\n  %s\n", saved.c_str(), saved_text.size(),
                saved_text.substr(0, saved_text.find("<default")).c_str(), saved_text.substr(p, q - p).c_str());
    const size_t hv = saved_text.find("mesh=\"head\"");
    const size_t hs = saved_text.rfind("<geom", hv);
    std::printf("  its head visual: %s\n", saved_text.substr(hs, saved_text.find('>', hs) - hs + 1).c_str());
    const size_t ma = saved_text.find("<mesh ");
    std::printf("  its mesh asset: %s (no meshdir: the saved file finds head.stl only beside itself or in a VFS)\n",
                saved_text.substr(ma, saved_text.find('>', ma) - ma + 1).c_str());
  }
  std::string mjcf = saved_text;
  {
    const size_t p = mjcf.find("<body name=\"pelvis\"");
    const size_t e = mjcf.find('>', p) + 1;
    mjcf.insert(e, "\n      <freejoint name=\"root\"/>");
    const size_t w = mjcf.find("<worldbody>") + std::strlen("<worldbody>");
    mjcf.insert(w, "\n    <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\"/>");
    // <mimic> -> joint equality. MuJoCo's: q1 - q1_0 = c0 + c1 (q2 - q2_0) + ...; URDF joints have qpos0 = 0.
    std::string eq = "  <equality>\n";
    for (const auto& j : facts.joints)
      if (j.mimic) {
        char line[400];
        std::snprintf(line, sizeof line, "    <joint name=\"mimic_%s\" joint1=\"%s\" joint2=\"%s\" polycoef=\"%.17g %.17g 0 0 0\" solref=\"0.005 1\"/>\n",
                      j.name.c_str(), j.name.c_str(), j.mimic_driver.c_str(), j.offset, j.multiplier);
        eq += line;
      }
    eq += "  </equality>\n";
    mjcf.insert(mjcf.rfind("</mujoco>"), eq);
    const size_t c = mjcf.find("<compiler");
    mjcf.insert(mjcf.find('>', c) + 1, "\n  <option timestep=\"0.001\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"10\"/>");
    write_file(g_out + "/kid_frugal.xml", mjcf);
    vfs_put("kid_frugal.xml", mjcf);
  }
  mjModel* m = load("kid_frugal.xml", &err, vfs.get());
  if (!m) { std::printf("  round-trip load FAILED: %s\n", err.c_str()); return 1; }
  print_counts("round-trip model", m);
  const int pelvis = mj_name2id(m, mjOBJ_BODY, "pelvis");
  std::printf("  joint 0 '%s' type %s on body '%s', qpos %d..%d; pelvis mass %g (URDF %g); qpos0 of the URDF joints all 0: %s\n",
              mj_id2name(m, mjOBJ_JOINT, 0), m->jnt_type[0] == mjJNT_FREE ? "free" : "NOT FREE", mj_id2name(m, mjOBJ_BODY, m->jnt_bodyid[0]),
              m->jnt_qposadr[0], m->jnt_qposadr[0] + 6, m->body_mass[pelvis], facts.link_mass.at("pelvis"),
              [&] { for (int i = 7; i < m->nq; ++i) if (m->qpos0[i] != 0) return "no"; return "yes"; }());
  {
    double dmass = 0, dinertia = 0, dipos = 0, diquat = 0, dpos = 0, dquat = 0;
    int unmatched = 0;
    for (int b = 0; b < mu->nbody; ++b) {
      const int c = mj_name2id(m, mjOBJ_BODY, mj_id2name(mu, mjOBJ_BODY, b));
      if (c < 0) { ++unmatched; continue; }
      dmass = std::max(dmass, std::abs(mu->body_mass[b] - m->body_mass[c]));
      for (int k = 0; k < 3; ++k) {
        dinertia = std::max(dinertia, std::abs(mu->body_inertia[3 * b + k] - m->body_inertia[3 * c + k]) / std::max(1e-12, mu->body_inertia[3 * b + k]));
        dipos = std::max(dipos, std::abs(mu->body_ipos[3 * b + k] - m->body_ipos[3 * c + k]));
        dpos = std::max(dpos, std::abs(mu->body_pos[3 * b + k] - m->body_pos[3 * c + k]));
      }
      double dot = 0, dotq = 0;
      for (int k = 0; k < 4; ++k) { dot += mu->body_iquat[4 * b + k] * m->body_iquat[4 * c + k]; dotq += mu->body_quat[4 * b + k] * m->body_quat[4 * c + k]; }
      diquat = std::max(diquat, 1 - std::abs(dot));
      dquat = std::max(dquat, 1 - std::abs(dotq));
    }
    std::printf("  URDF model vs round trip, body by body: %d unmatched; max |dmass| %.3g kg, relative |dinertia| %.3g, |dipos| %.3g m, "
                "1-|<iquat,iquat'>| %.3g, |dpos| %.3g m, 1-|<quat,quat'>| %.3g\n", unmatched, dmass, dinertia, dipos, diquat, dpos, dquat);
    std::printf("  pelvis inertia after the round trip: diag (%g %g %g) at ipos (%g %g %g), iquat (%g %g %g %g) "
                "(URDF: full tensor with ixz = 0.001, written as principal moments + frame)\n", m->body_inertia[3 * pelvis],
                m->body_inertia[3 * pelvis + 1], m->body_inertia[3 * pelvis + 2], m->body_ipos[3 * pelvis], m->body_ipos[3 * pelvis + 1],
                m->body_ipos[3 * pelvis + 2], m->body_iquat[4 * pelvis], m->body_iquat[4 * pelvis + 1], m->body_iquat[4 * pelvis + 2],
                m->body_iquat[4 * pelvis + 3]);
    int same = 1;
    for (int j = 0; j < mu->njnt; ++j) same &= std::strcmp(mj_id2name(mu, mjOBJ_JOINT, j), mj_id2name(m, mjOBJ_JOINT, j + 1)) == 0;
    std::printf("  joint order of the round trip = URDF model's order after 'root': %s\n", same ? "yes" : "no");
    mjData* du = mj_makeData(mu);
    mjData* d = mj_makeData(m);
    for (int i = 0; i < mu->nq; ++i) du->qpos[i] = 0.3 * std::sin(1.7 * i + 0.4);
    d->qpos[3] = 1;
    for (int i = 0; i < mu->nq; ++i) d->qpos[7 + i] = du->qpos[i];
    mj_kinematics(mu, du); mj_comPos(mu, du); mj_crb(mu, du);
    mj_kinematics(m, d); mj_comPos(m, d); mj_crb(m, d);
    std::vector<double> Mu(mu->nv * mu->nv), M(m->nv * m->nv);
    mj_fullM(mu, Mu.data(), du->qM);
    mj_fullM(m, M.data(), d->qM);
    double dM = 0, Mmax = 0;
    for (int i = 0; i < mu->nv; ++i)
      for (int k = 0; k < mu->nv; ++k) {
        dM = std::max(dM, std::abs(Mu[i * mu->nv + k] - M[(6 + i) * m->nv + 6 + k]));
        Mmax = std::max(Mmax, std::abs(Mu[i * mu->nv + k]));
      }
    std::printf("  joint-space mass matrix at a random q: max |M_urdf - M_roundtrip (joint block)| = %.3g (max |M| %.3g)\n", dM, Mmax);
    mj_deleteData(du);
    mj_deleteData(d);
    int nvis = 0, nmeshgeom = 0;
    for (int g = 0; g < m->ngeom; ++g) { nvis += m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0; nmeshgeom += m->geom_type[g] == mjGEOM_MESH; }
    std::printf("  geoms: %d, of which %d visual (contype 0, conaffinity 0, group 1), %d mesh; equality constraints %d (type %d = joint)\n",
                m->ngeom, nvis, nmeshgeom, m->neq, m->neq ? m->eq_type[0] : -1);
    mjData* d0 = mj_makeData(m);
    std::printf("  mj_forward at qpos0 (base at the origin, legs through the floor), the URDF's collision filters unchanged:\n");
    mj_forward(m, d0);
    std::printf("  ... %d contacts (nconmax %d)\n", d0->ncon, m->nconmax);
    mj_deleteData(d0);
  }

  // -------------------------------------------------------------------------------------------
  section("5. robot.json against the model (what the loader stage must validate)");
  auto joint_id = [&](const std::string& n) { return mj_name2id(m, mjOBJ_JOINT, n.c_str()); };
  auto body_id = [&](const std::string& n) { return mj_name2id(m, mjOBJ_BODY, n.c_str()); };
  {
    std::string unknown;
    for (const auto& [g, js] : desc.groups)
      for (const auto& jn : js) if (joint_id(jn) < 0) unknown += " " + g + ":" + jn;
    for (const auto& [jn, v] : desc.nominal) if (joint_id(jn) < 0) unknown += " nominal:" + jn;
    for (const auto& jn : desc.passive) if (joint_id(jn) < 0) unknown += " passive:" + jn;
    expect(unknown.empty(), "every joint robot.json names exists in the model" + unknown);
    std::string ub;
    for (const auto& [k, f] : desc.frames) if (body_id(f.body) < 0) ub += " " + k + ":" + f.body;
    for (const auto& [k, r] : desc.contacts) if (body_id(r.body) < 0) ub += " " + k + ":" + r.body;
    for (const auto& b : desc.floor_contact_bodies) if (body_id(b) < 0) ub += " floor_contact:" + b;
    for (const auto& b : {desc.base_body, desc.torso_body}) if (body_id(b) < 0) ub += " " + b;
    expect(ub.empty(), "every body robot.json names exists in the model (frames, contacts, base, torso)" + ub);
    expect(desc.groups.count("left_arm") && desc.frames.count("left_hand") && desc.contacts.count("left_foot") &&
               desc.contacts.count("right_foot"), "the scenario's names are there: group left_arm, frame left_hand, contacts left_foot/right_foot");
    // the mimic list must be the URDF's, exactly
    std::set<std::string> from_urdf, from_desc;
    char buf[300];
    for (const auto& j : facts.joints)
      if (j.mimic) { std::snprintf(buf, sizeof buf, "%s=%g*%s%+g", j.name.c_str(), j.multiplier, j.mimic_driver.c_str(), j.offset); from_urdf.insert(buf); }
    for (const auto& x : desc.mimic) { std::snprintf(buf, sizeof buf, "%s=%g*%s%+g", x.joint.c_str(), x.multiplier, x.driver.c_str(), x.offset); from_desc.insert(buf); }
    std::string list;
    for (const auto& x : from_urdf) list += " " + x;
    expect(from_urdf == from_desc, "mimic_joints = the URDF's <mimic> elements:" + list);
    // passive = not a mimic follower, no <transmission>, effort 0
    std::set<std::string> untransmitted;
    for (const auto& j : facts.joints)
      if (j.type != "fixed" && !j.mimic && !facts.transmitted.count(j.name)) untransmitted.insert(j.name);
    expect(untransmitted == std::set<std::string>(desc.passive.begin(), desc.passive.end()),
           "passive_joints = the URDF joints with neither a <transmission> nor a <mimic>");
  }
  // servoed joints: every movable joint that is neither passive nor a mimic follower
  std::vector<double> kp(m->nv, 0), kv(m->nv, 0), effort(m->nv, 0);
  std::vector<int> servoed(m->nv, 0);
  {
    std::set<std::string> followers, passive(desc.passive.begin(), desc.passive.end());
    for (const auto& x : desc.mimic) followers.insert(x.joint);
    std::string missing;
    int n_servo = 0;
    for (int j = 1; j < m->njnt; ++j) {
      const std::string jn = mj_id2name(m, mjOBJ_JOINT, j);
      if (followers.count(jn) || passive.count(jn)) continue;
      const Servo s = desc.servo(jn);
      const int dof = m->jnt_dofadr[j];
      if (std::isnan(s.kp) || std::isnan(s.kv)) { missing += " " + jn; continue; }
      kp[dof] = s.kp; kv[dof] = s.kv; servoed[dof] = 1; ++n_servo;
      m->dof_armature[dof] = s.armature;  // the URDF has no armature
      for (const auto& uj : facts.joints) if (uj.name == jn) effort[dof] = std::isnan(s.torque_limit) ? uj.effort : s.torque_limit;
    }
    expect(missing.empty(), "every servoed joint has kp and kv (" + std::to_string(n_servo) + " servoed)" + missing);
  }

  // -------------------------------------------------------------------------------------------
  section("6. standing on the floor: nominal posture of robot.json, PD torques through qfrc_applied (nu = 0), toes passive, "
          "mimic by the equalities");
  const Json& sim = desc.simulation;
  m->opt.timestep = sim.at("timestep_s");
  m->opt.integrator = sim.at("integrator") == "Euler" ? mjINT_EULER : mjINT_RK4;
  m->opt.cone = sim.at("cone") == "elliptic" ? mjCONE_ELLIPTIC : mjCONE_PYRAMIDAL;
  m->opt.impratio = sim.at("impratio");
  for (int e = 0; e < m->neq; ++e)
    for (int k = 0; k < 2; ++k) m->eq_solref[2 * e + k] = sim.at("mimic_solref").at(k);
  const double h = m->opt.timestep;
  // Contacts: the floor touches the floor-contact bodies and every other link (a fall); links never touch each other
  // (self_collision false). Only collision geoms change; visual geoms (contype = conaffinity = 0) stay out of it.
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
  std::set<int> foot_bodies;
  for (const auto& b : desc.floor_contact_bodies) foot_bodies.insert(body_id(b));
  const Json& sc = sim.at("sole_contact");
  for (int g = 0; g < m->ngeom; ++g) {
    if (g != floor && m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;
    const bool foot = foot_bodies.count(m->geom_bodyid[g]) > 0;
    if (g == floor) { m->geom_contype[g] = 1; m->geom_conaffinity[g] = 3; }
    else if (foot) { m->geom_contype[g] = 1; m->geom_conaffinity[g] = 1; }
    else { m->geom_contype[g] = 2; m->geom_conaffinity[g] = 0; }
    if (g == floor || foot) {
      for (int k = 0; k < 3; ++k) m->geom_friction[3 * g + k] = sc.at("friction").at(k);
      for (int k = 0; k < 2; ++k) m->geom_solref[2 * g + k] = sc.at("solref").at(k);
      for (int k = 0; k < 3; ++k) m->geom_solimp[5 * g + k] = sc.at("solimp").at(k);
    }
  }
  mjData* d = mj_makeData(m);
  mj_setConst(m, d);  // armature changed: recompute what the compiler derived from it
  mj_resetData(m, d);
  for (const auto& [jn, val] : desc.nominal) d->qpos[m->jnt_qposadr[joint_id(jn)]] = val;
  for (size_t pass = 0; pass < desc.mimic.size(); ++pass)  // followers from their drivers (a mimic of a mimic needs more passes)
    for (const auto& x : desc.mimic) d->qpos[m->jnt_qposadr[joint_id(x.joint)]] = x.offset + x.multiplier * d->qpos[m->jnt_qposadr[joint_id(x.driver)]];
  // base "on_floor": upright over the origin, lowered so that the lowest sole-rectangle corner is at z = 0
  d->qpos[2] = 0;
  mj_kinematics(m, d);
  auto world_point = [&](int body, const double* local, double* out) {
    mju_mulMatVec(out, d->xmat + 9 * body, local, 3, 3);
    for (int k = 0; k < 3; ++k) out[k] += d->xpos[3 * body + k];
  };
  double lowest = 1e9;
  for (const auto& [k, r] : desc.contacts) {
    double corners[4][3];
    rect_corners(r, corners);
    for (auto& c : corners) { double w[3]; world_point(body_id(r.body), c, w); lowest = std::min(lowest, w[2]); }
  }
  d->qpos[2] = -lowest;
  const std::vector<double> q0(d->qpos, d->qpos + m->nq);
  mj_forward(m, d);
  const int pelvis_body = body_id(desc.base_body);
  const double z0 = d->xpos[3 * pelvis_body + 2];
  double com0[3];
  mju_copy3(com0, d->subtree_com + 3 * pelvis_body);
  {
    double top = -1e9;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == body_id("head") && m->geom_type[g] == mjGEOM_BOX) top = std::max(top, d->geom_xpos[3 * g + 2] + m->geom_size[3 * g + 2]);
    std::printf("  nominal: pelvis z %.4f m, CoM (%.4f %.4f %.4f) m, head top %.4f m, total mass %.3f kg\n", z0, com0[0], com0[1], com0[2], top,
                m->body_subtreemass[pelvis_body]);
  }
  for (const auto& [k, r] : desc.contacts) {
    // the rectangle must lie on the bottom face of a collision box of its body
    double corners[4][3], zmin = 1e9, zmax = -1e9, geom_bottom = 1e9;
    rect_corners(r, corners);
    const int b = body_id(r.body);
    for (auto& c : corners) { double w[3]; world_point(b, c, w); zmin = std::min(zmin, w[2]); zmax = std::max(zmax, w[2]); }
    int inside = 0;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != b || m->geom_type[g] != mjGEOM_BOX || m->geom_contype[g] == 0) continue;
      geom_bottom = std::min(geom_bottom, d->geom_xpos[3 * g + 2] - m->geom_size[3 * g + 2]);  // upright boxes at the nominal
      for (auto& c : corners) {
        double w[3], rel[3], loc[3];
        world_point(b, c, w);
        for (int q = 0; q < 3; ++q) rel[q] = w[q] - d->geom_xpos[3 * g + q];
        mju_mulMatTVec(loc, d->geom_xmat + 9 * g, rel, 3, 3);
        inside += std::abs(loc[0]) <= m->geom_size[3 * g] + 1e-9 && std::abs(loc[1]) <= m->geom_size[3 * g + 1] + 1e-9;
      }
    }
    char line[300];
    std::snprintf(line, sizeof line, "contacts.%s: corners at z in [%.2e, %.2e] m, sole box bottom at %.2e m, %d of 4 corners on the box's footprint",
                  k.c_str(), zmin, zmax, geom_bottom, inside);
    expect(std::abs(zmin) < 1e-9 && std::abs(zmax) < 1e-9 && std::abs(geom_bottom) < 1e-9 && inside == 4, line);
  }
  {  // explicit-servo stability at this step, as frugal's simulator checks it: kp h^2 / M_ii <= 1, kv h / M_ii <= 1
    std::printf("  servo step ratios at the nominal posture (h = %g s, M_ii with the armature of robot.json), per group:\n", h);
    double worst = 0;
    for (const auto& [key, e] : desc.entries) {
      if (key[0] != '@') continue;
      double rp = 0, rv = 0, Imin = 1e9;
      for (const auto& jn : desc.groups.at(key.substr(1))) {
        const int dof = m->jnt_dofadr[joint_id(jn)];
        const double I = d->qM[m->dof_Madr[dof]];
        rp = std::max(rp, kp[dof] * h * h / I); rv = std::max(rv, kv[dof] * h / I); Imin = std::min(Imin, I);
      }
      worst = std::max(worst, std::max(rp, rv));
      std::printf("    %-10s kp %6g kv %5g armature %6g: min M_ii %.4g kg m^2, kp h^2/M_ii <= %.4f, kv h/M_ii <= %.3f\n", key.c_str(), e.kp, e.kv,
                  e.armature, Imin, rp, rv);
    }
    expect(worst <= 1, "every servo passes frugal's explicit-servo check (ratios <= 1)");
  }
  const int feet[2] = {body_id(desc.contacts.at("left_foot").body), body_id(desc.contacts.at("right_foot").body)};
  struct Push { const char* name; double impulse[3]; bool must_stand; bool default_solref = false; };
  for (const Push& push : {Push{"no push, 2 s, MuJoCo's default equality solref 0.02 1", {0, 0, 0}, false, true},
                           Push{"no push, 2 s", {0, 0, 0}, true}, Push{"5 N s forward on the torso at t = 1 s, 3 s", {5, 0, 0}, false},
                           Push{"5 N s sideways on the torso at t = 1 s, 3 s", {0, 5, 0}, false},
                           Push{"10 N s forward on the torso at t = 1 s, 3 s", {10, 0, 0}, false}}) {
    for (int e = 0; e < m->neq; ++e) {
      m->eq_solref[2 * e] = push.default_solref ? 0.02 : sim.at("mimic_solref").at(0).get<double>();
      m->eq_solref[2 * e + 1] = push.default_solref ? 1.0 : sim.at("mimic_solref").at(1).get<double>();
    }
    mj_resetData(m, d);
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = q0[i];
    mj_forward(m, d);
    double max_drop = 0, max_tilt = 0, max_dev = 0, max_com_xy = 0, max_slip = 0, mimic_late = 0, mimic_first = 0, max_tau_ratio = 0;
    double toe_min = 0, toe_max = 0;
    std::string dev_joint, tau_joint;
    int bad_contacts = 0, min_foot_contacts = 1 << 30;
    double foot0[2][3];
    for (int f = 0; f < 2; ++f) mju_copy3(foot0[f], d->xpos + 3 * feet[f]);
    const int torso = body_id(desc.torso_body);
    const int steps = static_cast<int>(std::lround((push.impulse[0] || push.impulse[1] ? 3.0 : 2.0) / h));
    for (int s = 0; s < steps; ++s) {
      mju_zero(d->qfrc_applied, m->nv);
      mju_zero(d->xfrc_applied, 6 * m->nbody);
      const double t = s * h;
      if (t >= 1.0 && t < 1.1)
        for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * torso + k] = push.impulse[k] / 0.1;
      for (int j = 1; j < m->njnt; ++j) {
        const int dof = m->jnt_dofadr[j], qa = m->jnt_qposadr[j];
        if (!servoed[dof]) continue;  // passive and mimic joints get no torque
        double tau = kp[dof] * (q0[qa] - d->qpos[qa]) - kv[dof] * d->qvel[dof];
        tau = std::max(-effort[dof], std::min(effort[dof], tau));
        if (std::abs(tau) / effort[dof] > max_tau_ratio) { max_tau_ratio = std::abs(tau) / effort[dof]; tau_joint = mj_id2name(m, mjOBJ_JOINT, j); }
        d->qfrc_applied[dof] = tau;
      }
      mj_step(m, d);
      max_drop = std::max(max_drop, std::abs(d->xpos[3 * pelvis_body + 2] - z0));
      max_tilt = std::max(max_tilt, std::acos(std::min(1.0, d->xmat[9 * pelvis_body + 8])));
      max_com_xy = std::max(max_com_xy, std::hypot(d->subtree_com[3 * pelvis_body] - com0[0], d->subtree_com[3 * pelvis_body + 1] - com0[1]));
      for (int f = 0; f < 2; ++f)
        max_slip = std::max(max_slip, std::hypot(d->xpos[3 * feet[f]] - foot0[f][0], d->xpos[3 * feet[f] + 1] - foot0[f][1]));
      for (int j = 1; j < m->njnt; ++j) {
        const int qa = m->jnt_qposadr[j];
        if (!servoed[m->jnt_dofadr[j]]) continue;
        const double e = std::abs(d->qpos[qa] - q0[qa]);
        if (e > max_dev) { max_dev = e; dev_joint = mj_id2name(m, mjOBJ_JOINT, j); }
      }
      for (const auto& x : desc.mimic) {
        const double r = std::abs(d->qpos[m->jnt_qposadr[joint_id(x.joint)]] - (x.offset + x.multiplier * d->qpos[m->jnt_qposadr[joint_id(x.driver)]]));
        double& slot = t < 0.1 ? mimic_first : mimic_late;
        slot = std::max(slot, r);
      }
      for (const auto& tn : desc.passive) {
        const double qt = d->qpos[m->jnt_qposadr[joint_id(tn)]];
        toe_min = std::min(toe_min, qt);
        toe_max = std::max(toe_max, qt);
      }
      int foot_contacts = 0;
      for (int c = 0; c < d->ncon; ++c) {
        const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
        const int other = g1 == floor ? g2 : g2 == floor ? g1 : -1;
        if (other < 0) continue;
        if (foot_bodies.count(m->geom_bodyid[other])) ++foot_contacts; else ++bad_contacts;
      }
      if (s > 10) min_foot_contacts = std::min(min_foot_contacts, foot_contacts);
    }
    const bool stood = max_drop < 0.02 && max_tilt < 0.05 && bad_contacts == 0 && d->xpos[3 * pelvis_body + 2] > desc.fall_height;
    std::printf("  [%s] pelvis z %.4f m at the end (max |dz| %.2f mm), max tilt %.4f rad, CoM xy moved <= %.2f mm, feet slid <= %.3f mm\n",
                push.name, d->xpos[3 * pelvis_body + 2], 1e3 * max_drop, max_tilt, 1e3 * max_com_xy, 1e3 * max_slip);
    std::printf("    max |q - q0| of a servoed joint %.4f rad (%s); max |tau|/effort %.2f (%s); passive toes within [%.4f, %.4f] rad\n", max_dev,
                dev_joint.c_str(), max_tau_ratio, tau_joint.c_str(), toe_min, toe_max);
    std::printf("    mimic residual |q_f - (offset + multiplier q_d)|: max %.2e rad in the first 0.1 s, %.2e rad after; floor contacts: "
                "feet >= %d, other links %d\n", mimic_first, mimic_late, min_foot_contacts, bad_contacts);
    if (push.must_stand)
      expect(stood, "stands: pelvis within 2 cm of its start, tilt < 0.05 rad, only the feet on the floor, above fall_height_m");
    else
      std::printf("    %s\n", stood ? "stood" : "FELL (information, not a check)");
  }

  // -------------------------------------------------------------------------------------------
  section("7. the left hand's 0.15 m vertical square (world y-z plane: up, then outward +y) by IK on the left arm's 6 joints only");
  {
    mj_resetData(m, d);
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = q0[i];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    const Frame& hf = desc.frames.at("left_hand");
    const int hand = body_id(hf.body);
    auto hand_pose = [&](double* p, double* R) {
      world_point(hand, hf.pos, p);
      mju_mulMatMat(R, d->xmat + 9 * hand, hf.R, 3, 3, 3);
    };
    double p0[3], R0[9], Rtmp[9];
    hand_pose(p0, R0);
    std::printf("  nominal hand frame (%s + (%g %g %g)): p0 = (%.4f %.4f %.4f) m; fingers point along (%.2f %.2f %.2f)\n", hf.body.c_str(),
                hf.pos[0], hf.pos[1], hf.pos[2], p0[0], p0[1], p0[2], -R0[2], -R0[5], -R0[8]);
    std::vector<int> arm;
    for (const auto& jn : desc.groups.at("left_arm"))
      if (jn.find("grip") == std::string::npos) arm.push_back(joint_id(jn));
    const int n = static_cast<int>(arm.size());
    std::vector<double> margin(n, 1e9), qmin(n, 1e9), qmax(n, -1e9);
    double max_ep = 0, max_eo = 0;
    const double side = 0.15;
    const int per_side = 30;
    std::vector<double> jacp(3 * m->nv), jacr(3 * m->nv);
    for (int k = 0; k <= 4 * per_side; ++k) {
      const int edge = std::min(k / per_side, 3);
      const double t = k == 4 * per_side ? 1.0 : (k - edge * per_side) / double(per_side);
      const double cy[5] = {0, 0, side, side, 0}, cz[5] = {0, side, side, 0, 0};
      const double target[3] = {p0[0], p0[1] + cy[edge] + t * (cy[edge + 1] - cy[edge]), p0[2] + cz[edge] + t * (cz[edge + 1] - cz[edge])};
      double ep = 0, eo = 0;
      for (int it = 0; it < 200; ++it) {
        mj_kinematics(m, d);
        mj_comPos(m, d);
        double p[3], e[6];
        hand_pose(p, Rtmp);
        for (int c = 0; c < 3; ++c) e[c] = target[c] - p[c];
        double q_cur[4], q_ref[4], q_err[4], q_inv[4];
        mju_mat2Quat(q_cur, Rtmp);
        mju_mat2Quat(q_ref, R0);
        mju_negQuat(q_inv, q_cur);
        mju_mulQuat(q_err, q_ref, q_inv);
        mju_quat2Vel(e + 3, q_err, 1);
        ep = mju_norm3(e);
        eo = mju_norm3(e + 3);
        if (ep < 1e-9 && eo < 1e-9) break;
        mj_jac(m, d, jacp.data(), jacr.data(), p, hand);
        std::vector<double> A(n * n, 0.0), b(n, 0.0), dq(n);
        for (int r = 0; r < 6; ++r) {
          const double* row = r < 3 ? &jacp[r * m->nv] : &jacr[(r - 3) * m->nv];
          for (int a = 0; a < n; ++a) {
            b[a] += row[m->jnt_dofadr[arm[a]]] * e[r];
            for (int c = 0; c < n; ++c) A[a * n + c] += row[m->jnt_dofadr[arm[a]]] * row[m->jnt_dofadr[arm[c]]];
          }
        }
        for (int a = 0; a < n; ++a) A[a * n + a] += 1e-8;  // damped least squares
        mju_cholFactor(A.data(), n, 0);
        mju_cholSolve(dq.data(), A.data(), b.data(), n);
        for (int a = 0; a < n; ++a) d->qpos[m->jnt_qposadr[arm[a]]] += dq[a];
      }
      max_ep = std::max(max_ep, ep);
      max_eo = std::max(max_eo, eo);
      for (int a = 0; a < n; ++a) {
        const int j = arm[a];
        const double q = d->qpos[m->jnt_qposadr[j]];
        qmin[a] = std::min(qmin[a], q);
        qmax[a] = std::max(qmax[a], q);
        margin[a] = std::min(margin[a], std::min(q - m->jnt_range[2 * j], m->jnt_range[2 * j + 1] - q));
      }
    }
    double min_margin = 1e9;
    for (int a = 0; a < n; ++a) {
      const int j = arm[a];
      min_margin = std::min(min_margin, margin[a]);
      std::printf("    %-16s q in [%7.3f, %7.3f], range [%5.2f, %5.2f], smallest margin to a limit %.3f rad\n", mj_id2name(m, mjOBJ_JOINT, j),
                  qmin[a], qmax[a], m->jnt_range[2 * j], m->jnt_range[2 * j + 1], margin[a]);
    }
    char line[300];
    std::snprintf(line, sizeof line, "%d points around the square reached: max position error %.1e m, orientation error %.1e rad, "
                  "every arm joint >= %.2f rad inside its limits", 4 * per_side + 1, max_ep, max_eo, min_margin);
    expect(max_ep < 1e-6 && max_eo < 1e-6 && min_margin > 0.1, line);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  mj_deleteModel(mu);
  mj_deleteVFS(vfs.get());
  std::printf("\n%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
