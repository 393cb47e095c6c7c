// A URDF robot from its unedited file: frugal's own reading of what MuJoCo 2.2.2 drops (<mimic>,
// <limit effort velocity>), the in-memory compile (fixed links kept, meshes found), the shipped kid
// robot as Model::load makes it, and the description's problems on a copy of it.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>
#include <sstream>

#include "model/fixtures.hpp"
#include "model/problems.hpp"
#include "model/model.hpp"
#include "model/mujoco_impl.hpp"
#include "model/mujoco_loader.hpp"
#include "model/urdf.hpp"

namespace frugal::model::testing {
namespace {

namespace fs = std::filesystem;

std::string kid_dir() { return std::string(FRUGAL_SOURCE_DIR) + "/models/kid"; }
std::string kid_path() { return kid_dir() + "/robot.json"; }

// A copy of the kid (URDF, mesh, description) in a scratch directory, to be edited by a test.
struct ScratchKid {
  fs::path dir;
  nlohmann::ordered_json description;
  std::string urdf;
  ScratchKid() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::path(::testing::TempDir()) / (std::string("frugal_kid_") + info->name());
    fs::create_directories(dir / "meshes");
    fs::copy_file(kid_dir() + "/meshes/head.stl", dir / "meshes/head.stl", fs::copy_options::overwrite_existing);
    description = nlohmann::ordered_json::parse(read_text(kid_path()));
    urdf = read_text(kid_dir() + "/kid.urdf");
  }
  ~ScratchKid() { fs::remove_all(dir); }
  std::string write() const {
    std::ofstream(dir / "kid.urdf") << urdf;
    std::ofstream(dir / "robot.json") << description.dump(2);
    return (dir / "robot.json").string();
  }
};

// ---------------------------------------------------------------------------------------------
// frugal's URDF reader

TEST(Urdf, ReadsWhatMujocoDrops) {
  std::string error;
  const urdf::Robot r = urdf::parse(R"(<robot name="r">
      <link name="base"/><link name="a"/><link name="b"/><link name="c"/>
      <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><limit lower="-1" upper="1" effort="12" velocity="3"/>
        <dynamics damping="0.1" friction="0.02"/></joint>
      <joint name="jb" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="5" velocity="4"/>
        <mimic joint="ja"/></joint>
      <joint name="jc" type="continuous"><parent link="b"/><child link="c"/><mimic joint="jb" multiplier="-2" offset="0.5"/></joint>
      <transmission name="t"><joint name="ja"><hardwareInterface>x</hardwareInterface></joint></transmission>
    </robot>)", &error);
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(r.name, "r");
  EXPECT_EQ(r.root_link, "base");
  ASSERT_EQ(r.joints.size(), 3u);
  EXPECT_EQ(*r.joint("ja")->effort, 12);
  EXPECT_EQ(*r.joint("ja")->velocity, 3);
  EXPECT_EQ(*r.joint("ja")->friction, 0.02);
  EXPECT_TRUE(r.joint("ja")->has_transmission);
  EXPECT_FALSE(r.joint("jb")->has_transmission);
  EXPECT_TRUE(r.joint("jb")->has_mimic);
  EXPECT_EQ(r.joint("jb")->mimic_joint, "ja");
  EXPECT_EQ(r.joint("jb")->mimic_multiplier, 1);  // URDF's defaults
  EXPECT_EQ(r.joint("jb")->mimic_offset, 0);
  EXPECT_EQ(r.joint("jc")->mimic_multiplier, -2);
  EXPECT_EQ(r.joint("jc")->mimic_offset, 0.5);
  EXPECT_FALSE(r.joint("jc")->effort.has_value());
  EXPECT_FALSE(r.joint("ja")->has_mimic);

  urdf::parse("<robot><link name=\"a\"/><link name=\"b\"/></robot>", &error);
  EXPECT_NE(error.find("both roots"), std::string::npos) << error;
  error.clear();
  urdf::parse("<mujoco/>", &error);
  EXPECT_NE(error.find("<robot>"), std::string::npos) << error;
}

TEST(Urdf, TheMujocoElementIsAddedOrCompleted) {
  std::string error;
  const std::string a = urdf::with_mujoco_compiler("<robot name=\"r\"><link name=\"a\"/></robot>", {{"fusestatic", "false"}}, &error);
  EXPECT_NE(a.find("<mujoco>"), std::string::npos) << a;
  EXPECT_NE(a.find("<compiler fusestatic=\"false\"/>"), std::string::npos) << a;
  const std::string b = urdf::with_mujoco_compiler(
      "<robot name=\"r\"><mujoco><compiler meshdir=\"m\" fusestatic=\"true\"/></mujoco><link name=\"a\"/></robot>",
      {{"fusestatic", "false"}}, &error);
  EXPECT_NE(b.find("meshdir=\"m\""), std::string::npos) << b;  // the file's own attributes stay
  EXPECT_NE(b.find("fusestatic=\"false\""), std::string::npos) << b;
  EXPECT_EQ(b.find("fusestatic=\"true\""), std::string::npos) << b;
}

TEST(Urdf, MeshesAreFoundUnderMeshDirOrBesideTheUrdf) {
  const fs::path dir = fs::path(::testing::TempDir()) / "frugal_urdf_meshes";
  fs::create_directories(dir / "robot/urdf");
  fs::create_directories(dir / "robot/meshes/sub");
  std::ofstream(dir / "robot/meshes/sub/a.stl") << "x";
  std::ofstream(dir / "robot/urdf/b.stl") << "x";
  const std::string urdf_dir = (dir / "robot/urdf").string(), mesh_dir = (dir / "robot/meshes").string();
  std::vector<std::string> tried;
  EXPECT_EQ(urdf::resolve_mesh("package://robot/meshes/sub/a.stl", urdf_dir, mesh_dir, nullptr),
            (dir / "robot/meshes/sub/a.stl").string());  // the package's root is the URDF directory's parent
  EXPECT_EQ(urdf::resolve_mesh("package://robot/sub/a.stl", urdf_dir, mesh_dir, nullptr), (dir / "robot/meshes/sub/a.stl").string());
  EXPECT_EQ(urdf::resolve_mesh("b.stl", urdf_dir, mesh_dir, nullptr), (dir / "robot/urdf/b.stl").string());
  EXPECT_EQ(urdf::resolve_mesh("file://" + (dir / "robot/urdf/b.stl").string(), urdf_dir, mesh_dir, nullptr),
            (dir / "robot/urdf/b.stl").string());
  EXPECT_EQ(urdf::resolve_mesh("package://robot/meshes/c.stl", urdf_dir, mesh_dir, &tried), "");
  EXPECT_EQ(tried.size(), 4u);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// The shipped kid

TEST(Kid, LoadsFromItsUnmodifiedUrdf) {
  const std::string before = read_text(kid_dir() + "/kid.urdf");
  const Model& model = cached_model(kid_path());
  EXPECT_EQ(read_text(kid_dir() + "/kid.urdf"), before);
  const mjModel* m = model.impl().m;
  EXPECT_EQ(model.nj(), 36);
  EXPECT_EQ(model.nq(), 43);
  EXPECT_EQ(model.nv(), 42);
  EXPECT_EQ(m->nbody, 41);  // 40 links (fixed ones kept, the root's mass too) + the world
  EXPECT_NEAR(model.total_mass(), 35.04, 1e-9);
  EXPECT_EQ(m->jnt_type[0], mjJNT_FREE);
  EXPECT_EQ(m->jnt_bodyid[0], mj_name2id(m, mjOBJ_BODY, "pelvis"));
  EXPECT_EQ(model.servoed_joints().size(), 28u);
  EXPECT_EQ(model.passive_joints().size(), 2u);
  EXPECT_EQ(model.mimic_joints().size(), 6u);
  EXPECT_EQ(m->neq, 6);
  EXPECT_GE(mj_name2id(m, mjOBJ_GEOM, "frugal_floor"), 0);  // the URDF has none
  EXPECT_EQ(m->nmesh, 1);                                    // the head's visual mesh, found by package://

  auto joint = [&](const char* name) -> const Joint& { return model.joints()[model.joint_index(name)]; };
  // <limit effort velocity> (MuJoCo drops them), the description's armature, the URDF's range.
  EXPECT_EQ(joint("l_knee").kind, JointKind::servoed);
  EXPECT_EQ(joint("l_knee").torque_limit, 60);
  EXPECT_EQ(joint("l_knee").velocity_limit, 8);
  EXPECT_EQ(joint("l_knee").armature, 0.03);
  EXPECT_EQ(joint("l_knee").kp, 1000);
  EXPECT_EQ(joint("l_knee").lower, 0);
  EXPECT_EQ(joint("l_knee").upper, 2.2);
  EXPECT_EQ(joint("neck_yaw").torque_limit, 5);
  EXPECT_EQ(joint("l_grip").kp, 5);
  // Passive toes: no servo, their URDF velocity limit.
  EXPECT_EQ(joint("l_toe").kind, JointKind::passive);
  EXPECT_EQ(joint("l_toe").torque_limit, 0);
  EXPECT_EQ(joint("l_toe").kp, 0);
  EXPECT_EQ(joint("l_toe").velocity_limit, 20);
  // Mimic followers from the URDF's <mimic>, chains resolved to the driver:
  // l_grip_b = −l_grip, l_grip_b_tip = −0.5 l_grip_b + 0.1 = 0.5 l_grip + 0.1.
  const Joint& b = joint("l_grip_b");
  EXPECT_EQ(b.kind, JointKind::mimic);
  EXPECT_EQ(b.driver, model.joint_index("l_grip"));
  EXPECT_EQ(b.multiplier, -1);
  EXPECT_EQ(b.offset, 0);
  const Joint& bt = joint("r_grip_b_tip");
  EXPECT_EQ(bt.driver, model.joint_index("r_grip"));
  EXPECT_EQ(bt.multiplier, 0.5);
  EXPECT_NEAR(bt.offset, 0.1, 1e-15);
  const Joint& at = joint("l_grip_a_tip");
  EXPECT_EQ(at.driver, model.joint_index("l_grip"));
  EXPECT_EQ(at.multiplier, -0.5);
  EXPECT_EQ(at.offset, -0.1);
  EXPECT_EQ(at.torque_limit, 0);
  for (int k : model.mimic_joints()) EXPECT_EQ(model.joints()[model.joints()[k].driver].kind, JointKind::servoed);
  // Joints come in MuJoCo's tree order, not the file's: by name, always.
  EXPECT_LT(model.joint_index("l_grip_a_tip"), model.joint_index("l_grip_b"));
  // frictionloss from <dynamics friction> stays in the model (the simulator's); the URDF sets no armature, the description does.
  EXPECT_EQ(m->dof_frictionloss[joint("l_knee").v_index], 0.05);
}

TEST(Kid, NominalPostureStandsOnTheSoles) {
  const Model& model = cached_model(kid_path());
  Data data(model);  // at the nominal posture
  const Eigen::VectorXd& q = model.nominal_q();
  EXPECT_EQ(q.segment<4>(3), Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(q[model.joints()[model.joint_index("l_knee")].q_index], 0.7);
  for (int k : model.mimic_joints()) {  // followers from their drivers
    const Joint& f = model.joints()[k];
    EXPECT_NEAR(q[f.q_index], f.offset + f.multiplier * q[model.joints()[f.driver].q_index], 1e-15) << f.name;
  }
  ASSERT_EQ(model.contact_points().size(), 8u);
  for (FrameId c : model.contact_points()) EXPECT_NEAR(frame_pose(model, data, c).p.z(), 0, 1e-9);
  EXPECT_NEAR(q[2], 0.667, 0.002);  // the pelvis height of models/kid/README.md
  // The hand frame: l_palm + (0, 0, −0.06) m, where the README puts it.
  const Pose hand = frame_pose(model, data, model.left_hand());
  EXPECT_LT((hand.p - Eigen::Vector3d(0.272, 0.162, 0.883)).norm(), 2e-3) << hand.p.transpose();
  const mjModel* m = model.impl().m;
  const int palm = mj_name2id(m, mjOBJ_BODY, "l_palm");
  const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data.impl().d->xmat + 9 * palm);
  EXPECT_LT((hand.p - (Eigen::Map<const Eigen::Vector3d>(data.impl().d->xpos + 3 * palm) + R * Eigen::Vector3d(0, 0, -0.06))).norm(), 1e-15);
  EXPECT_LT((hand.R - R).norm(), 1e-15);
}

// MuJoCo 2.2.2 saves 6 significant digits: the round-tripped model frugal uses is the URDF's to that
// precision (masses, inertias, the mass matrix).
TEST(Kid, RoundTripKeepsTheUrdfsDynamicsTo6Digits) {
  const Model& model = cached_model(kid_path());
  const mjModel* m = model.impl().m;
  std::string error;
  const std::string urdf_text = urdf::with_mujoco_compiler(read_text(kid_dir() + "/kid.urdf"), {{"fusestatic", "false"}}, &error);
  CompileResult direct = compile_text(kid_dir() + "/kid.urdf", urdf_text, {kid_dir() + "/meshes/head.stl"}, false);
  ASSERT_TRUE(direct.model) << direct.error;
  const mjModel* u = direct.model.get();
  ASSERT_EQ(u->nbody, m->nbody);
  for (int b = 1; b < m->nbody; ++b) {
    EXPECT_STREQ(mj_id2name(u, mjOBJ_BODY, b), mj_id2name(m, mjOBJ_BODY, b));
    EXPECT_NEAR(m->body_mass[b], u->body_mass[b], 1e-6 * u->body_mass[b]);
  }
  // Joint-space mass matrices at random joint angles (the URDF's model is welded at the root).
  mjData* du = mj_makeData(u);
  Data data(model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-0.5, 0.5);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd q = model.nominal_q();
    for (const Joint& j : model.joints()) {
      q[j.q_index] = std::clamp(ang(rng), j.lower, j.upper);
      du->qpos[u->jnt_qposadr[mj_name2id(u, mjOBJ_JOINT, j.name.c_str())]] = q[j.q_index];
    }
    compute_terms(model, data, q, Eigen::VectorXd::Zero(model.nv()));
    mj_kinematics(u, du);
    mj_comPos(u, du);
    mj_crb(u, du);
    Eigen::MatrixXd Mu(u->nv, u->nv);
    mj_fullM(u, Mu.data(), du->qM);
    Eigen::MatrixXd Mm(u->nv, u->nv);  // frugal's joint block, in the URDF model's dof order, armature removed
    for (const Joint& a : model.joints())
      for (const Joint& b : model.joints()) {
        const int ia = u->jnt_dofadr[mj_name2id(u, mjOBJ_JOINT, a.name.c_str())];
        const int ib = u->jnt_dofadr[mj_name2id(u, mjOBJ_JOINT, b.name.c_str())];
        Mm(ia, ib) = data.M(a.v_index, b.v_index) - (ia == ib ? a.armature : 0.0);
      }
    EXPECT_LT((Mm - Mu).norm(), 1e-5 * Mu.norm()) << (Mm - Mu).norm() << " of " << Mu.norm();
  }
  mj_deleteData(du);
}

// ---------------------------------------------------------------------------------------------
// Problems of a kid description, on a copy

TEST(KidProblems, MissingLeftArmGroup) {
  ScratchKid kid;
  kid.description["joint_groups"].erase("left_arm");
  const auto problems = load_problems(kid.write());
  const auto* p = find(problems, "joint_groups.left_arm", "the scenario needs the group \"left_arm\"");
  ASSERT_TRUE(p) << dump(problems);
  EXPECT_EQ(p->file, (kid.dir / "robot.json").string());
}

TEST(KidProblems, UnknownBodiesAndJoints) {
  ScratchKid kid;
  kid.description["frames"]["left_hand"]["body"] = "l_plam";
  kid.description["contacts"]["right_foot"]["body"] = "r_feet";
  kid.description["joint_groups"]["knee"] = {"l_knee", "r_kneee"};
  kid.description["nominal_posture"]["joints"]["l_hip_pich"] = 0.1;
  const auto problems = load_problems(kid.write());
  EXPECT_EQ(problems.size(), 6u) << dump(problems);
  EXPECT_TRUE(find(problems, "frames.left_hand.body", "unknown body \"l_plam\"")) << dump(problems);
  // The group's typo leaves r_knee without gains: said too.
  EXPECT_TRUE(find(problems, "joints", "\"kp\" is set for no servoed joint of: \"r_knee\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "contacts.right_foot.body", "unknown body \"r_feet\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "joint_groups.knee[1]", "unknown joint \"r_kneee\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "nominal_posture.joints.l_hip_pich", "unknown joint")) << dump(problems);
}

TEST(KidProblems, GainsTooHighForThePhysicsStep) {
  ScratchKid kid;
  kid.description["joints"]["@knee"]["kp"] = 300000;  // kp h²/I > 1 at h = 1 ms (I ≈ 0.14 kg·m²)
  const auto problems = load_problems(kid.write());
  ASSERT_EQ(problems.size(), 2u) << dump(problems);  // both knees
  const auto* p = find(problems, "joints.@knee.kp", "joint \"l_knee\": kp = 300000 N·m/rad is too stiff for the physics step h = 0.001 s");
  ASSERT_TRUE(p) << dump(problems);
  EXPECT_NE(p->fix.find("armature"), std::string::npos);
  EXPECT_NE(p->fix.find("physics step ≤"), std::string::npos);
}

TEST(KidProblems, APassiveJointLeftOutOfPassiveJoints) {
  ScratchKid kid;
  kid.description["passive_joints"] = {"r_toe"};  // l_toe: servoed, yet its URDF effort is 0 and no entry gives it gains
  const auto problems = load_problems(kid.write());
  EXPECT_TRUE(find(problems, "passive_joints", "joint \"l_toe\" is servoed, but its URDF <limit effort> is 0 N·m")) << dump(problems);
  const auto* kp = find(problems, "joints", "\"kp\" is set for no servoed joint of: \"l_toe\"");
  ASSERT_TRUE(kp) << dump(problems);
  EXPECT_NE(kp->fix.find("(\"l_toe\" has no <transmission> in the URDF)"), std::string::npos) << kp->fix;
}

TEST(KidProblems, MimicTheDescriptionGetsWrong) {
  ScratchKid kid;
  kid.description["mimic_joints"][0]["multiplier"] = -0.9;                       // the URDF says −1
  kid.description["mimic_joints"].push_back({{"joint", "l_grip"}, {"driver", "l_grip_b_tip"}});  // a loop
  kid.description["joints"]["l_grip_b"] = {{"kp", 3}};                           // a follower has no servo
  const auto problems = load_problems(kid.write());
  EXPECT_TRUE(find(problems, "mimic_joints[0]", "kid.urdf <mimic> says \"l_grip_b\" = 0 + -1 · \"l_grip\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "mimic_joints", "loop")) << dump(problems);
  EXPECT_TRUE(find(problems, "joints.l_grip_b.kp", "mimic follower")) << dump(problems);
}

TEST(KidProblems, MissingMesh) {
  ScratchKid kid;
  fs::remove(kid.dir / "meshes/head.stl");
  const auto problems = load_problems(kid.write());
  const auto* p = find(problems, "mesh_dir", "mesh \"package://frugal_kid/meshes/head.stl\" of link \"head\" not found");
  ASSERT_TRUE(p) << dump(problems);
}

TEST(KidProblems, EveryProblemAtOnce) {
  ScratchKid kid;
  kid.description["joint_groups"].erase("left_arm");              // description only
  kid.description["simulation"]["cone"] = "round";                // description only
  kid.description["frames"]["left_foot"]["body"] = "l_fot";       // against the URDF
  kid.description["joint_groups"]["knee"] = {"l_knee", "r_kne"};  // against the URDF
  kid.description["passive_joints"] = {"r_toe"};                  // l_toe: effort 0 and no gains
  kid.description["mimic_joints"][3]["offset"] = 0.2;             // disagrees with the URDF
  const auto problems = load_problems(kid.write());
  EXPECT_TRUE(find(problems, "joint_groups.left_arm", "missing")) << dump(problems);
  EXPECT_TRUE(find(problems, "simulation.cone", "unknown value")) << dump(problems);
  EXPECT_TRUE(find(problems, "frames.left_foot.body", "unknown body \"l_fot\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "joint_groups.knee[1]", "unknown joint \"r_kne\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "passive_joints", "\"l_toe\" is servoed")) << dump(problems);
  EXPECT_TRUE(find(problems, "mimic_joints[3]", "r_grip_b")) << dump(problems);
  EXPECT_GE(problems.size(), 7u) << dump(problems);
  try {
    Model::load(kid.write());
  } catch (const DescriptionError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find("robot description " + (kid.dir / "robot.json").string() + ": " + std::to_string(problems.size()) + " problems"), 0u) << msg;
  }
}

}  // namespace
}  // namespace frugal::model::testing

namespace frugal::model::testing {
namespace {

// The URDF has no collision filters: frugal's let the floor touch every collision geom, and the
// robot not itself (self_collision false); visual geoms stay out; the soles get sole_contact.
TEST(Kid, CollisionFiltersAndSoleContact) {
  const Model& model = cached_model(kid_path());
  const mjModel* m = model.impl().m;
  const int floor = mj_name2id(m, mjOBJ_GEOM, "frugal_floor");
  ASSERT_GE(floor, 0);
  EXPECT_EQ(m->geom_contype[floor], 1);
  EXPECT_EQ(m->geom_conaffinity[floor], 2);
  EXPECT_EQ(m->geom_solref[mjNREF * floor], 0.004);
  std::set<int> floor_bodies;
  for (const char* b : {"l_foot", "l_toe", "r_foot", "r_toe"}) floor_bodies.insert(mj_name2id(m, mjOBJ_BODY, b));
  int collision = 0, visual = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (g == floor) continue;
    if (m->geom_group[g] == 1) {  // the URDF's <visual>s
      ++visual;
      EXPECT_EQ(m->geom_contype[g], 0);
      EXPECT_EQ(m->geom_conaffinity[g], 0);
      continue;
    }
    ++collision;
    EXPECT_EQ(m->geom_contype[g], 2);
    EXPECT_EQ(m->geom_conaffinity[g], 1);
    const bool sole = floor_bodies.count(m->geom_bodyid[g]) > 0;
    EXPECT_EQ(m->geom_solref[mjNREF * g], sole ? 0.004 : 0.02) << mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]);
    EXPECT_EQ(m->geom_friction[3 * g], sole ? 0.9 : 1.0);
  }
  EXPECT_EQ(collision, 37);  // the URDF's <collision>s
  EXPECT_EQ(visual, 38);
}

TEST(Kid, SelfCollisionAndJointFrictionOptions) {
  ScratchKid kid;
  kid.description["simulation"]["self_collision"] = true;
  kid.description["simulation"]["joint_friction"] = "off";
  const Model model = Model::load(kid.write());
  const mjModel* m = model.impl().m;
  const int torso_geom = m->body_geomadr[mj_name2id(m, mjOBJ_BODY, "torso")] + 2;  // its first collision box
  EXPECT_EQ(m->geom_contype[torso_geom], 2);
  EXPECT_EQ(m->geom_conaffinity[torso_geom], 3);
  for (int i = 0; i < m->nv; ++i) EXPECT_EQ(m->dof_frictionloss[i], 0) << i;
}

// The <compiler> attributes of the description reach MuJoCo: an inertia violating A + B ≥ C fails
// to compile with a fix that names the attribute, and compiles with it.
TEST(KidProblems, CompilerAttributesOfTheDescription) {
  ScratchKid kid;
  const std::string palm = "<inertia ixx=\"0.0001125\" ixy=\"0\" ixz=\"0\" iyy=\"0.00018\" iyz=\"0\" izz=\"0.0001125\"/>";
  const size_t at = kid.urdf.find(palm);
  ASSERT_NE(at, std::string::npos);
  kid.urdf.replace(at, palm.size(), "<inertia ixx=\"0.0001\" ixy=\"0\" ixz=\"0\" iyy=\"0.0001\" iyz=\"0\" izz=\"0.0005\"/>");
  const auto problems = load_problems(kid.write());
  ASSERT_EQ(problems.size(), 1u) << dump(problems);
  EXPECT_EQ(problems[0].field, "model");
  EXPECT_NE(problems[0].message.find("A + B >= C"), std::string::npos) << problems[0].message;
  EXPECT_NE(problems[0].fix.find("\"compiler\": {\"balanceinertia\": true}"), std::string::npos) << problems[0].fix;
  kid.description["compiler"] = {{"balanceinertia", true}};
  EXPECT_TRUE(load_problems(kid.write()).empty()) << dump(load_problems(kid.write()));
}

}  // namespace
}  // namespace frugal::model::testing

namespace frugal::model::testing {
namespace {

// Models loaded from several threads at once (as the studies do) are the same model: every compile,
// with its VFS and mj_saveLastXML, runs under one lock.
TEST(Kid, ConcurrentLoadsAreTheSameModel) {
  constexpr int kThreads = 4;
  std::vector<std::unique_ptr<Model>> models(kThreads);
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      try {
        models[t] = std::make_unique<Model>(Model::load(t % 2 ? kid_path() : humanoid_path()));
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_TRUE(models[t]) << errors[t];
    const Model& reference = cached_model(t % 2 ? kid_path() : humanoid_path());
    Data a(*models[t]), b(reference);
    EXPECT_EQ(models[t]->nominal_q(), reference.nominal_q());
    EXPECT_EQ(a.M, b.M);
    EXPECT_EQ(a.h, b.h);
  }
}

}  // namespace
}  // namespace frugal::model::testing
