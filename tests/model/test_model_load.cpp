// Model::load on an MJCF (the small test robot): what it accepts, what it adds to the compiled model
// (free joint, sites for body + offset frames and sole rectangles, joint couplings), and the problems it
// reports, all at once, for descriptions and models it cannot use.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "model/fixtures.hpp"
#include "model/problems.hpp"
#include "model/model.hpp"
#include "model/mujoco_impl.hpp"

namespace frugal::model::testing {
namespace {

namespace fs = std::filesystem;

void replace(std::string& s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
}

// A copy of the test robot in a scratch directory, to be edited by a test.
struct ScratchRobot {
  fs::path dir;
  nlohmann::ordered_json description;
  std::string mjcf;
  ScratchRobot() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::path(::testing::TempDir()) / (std::string("frugal_model_") + info->name());
    fs::create_directories(dir);
    const fs::path src = fs::path(tiny_path()).parent_path();
    description = nlohmann::ordered_json::parse(read_text(src / "robot.json"));
    mjcf = read_text(src / "tiny.xml");
  }
  ~ScratchRobot() { fs::remove_all(dir); }
  std::string write() const {
    std::ofstream(dir / "tiny.xml") << mjcf;
    std::ofstream(dir / "robot.json") << description.dump(2);
    return (dir / "robot.json").string();
  }
};

Eigen::Vector3d site_pos(const mjModel* m, const mjData* d, int site) { return Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site); }
Eigen::Matrix3d site_rot(const mjData* d, int site) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * site);
}

TEST(ModelLoad, UnchangedCopyLoads) {
  ScratchRobot robot;
  const Model model = Model::load(robot.write());
  EXPECT_EQ(model.nj(), 11);
  EXPECT_EQ(model.description().name, "tiny");
  // Values from the test robot's files: group gains, per-joint override, MJCF limits and armature.
  const Joint& knee = model.joints()[model.joint_index("l_knee")];
  EXPECT_EQ(knee.kind, JointKind::servoed);
  EXPECT_EQ(knee.kp, 1500);
  EXPECT_EQ(knee.kv, 20);
  EXPECT_EQ(knee.torque_limit, 90);
  EXPECT_EQ(knee.velocity_limit, 6);
  EXPECT_EQ(knee.lower, 0);
  EXPECT_EQ(knee.upper, 2.2);
  EXPECT_EQ(knee.armature, 0.03);
  const Joint& elbow = model.joints()[model.joint_index("r_elbow")];
  EXPECT_EQ(elbow.kp, 200);
  EXPECT_TRUE(std::isinf(elbow.lower) && elbow.lower < 0);
  EXPECT_TRUE(std::isinf(elbow.upper) && elbow.upper > 0);
  EXPECT_EQ(model.group("left_arm"), (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(model.servoed_joints().size(), 11u);
  EXPECT_TRUE(model.passive_joints().empty());
  EXPECT_TRUE(model.mimic_joints().empty());
  EXPECT_EQ(model.nominal_q()[2], 0.79);
  EXPECT_NEAR(model.total_mass(), 8 + 2 * (3 + 2.5 + 1) + 1.5 + 1 + 1.5 + 1 + 0.4, 1e-12);
  EXPECT_EQ(model.gravity(), Eigen::Vector3d(0.3, -0.2, -9.81));
  EXPECT_EQ(model.timestep(), 0.001);
  EXPECT_EQ(model.contact_points().size(), 8u);
}

// The right foot's frame and sole are given as body + offset and a rectangle; the file has sites at
// the same places (rf_sole, rf_c0..3), which frugal's must match at any configuration.
TEST(ModelLoad, BodyOffsetFramesAndRectanglesMatchTheFilesSites) {
  const Model& model = cached_model(tiny_path());
  const mjModel* m = model.impl().m;
  mjData* d = mj_makeData(m);
  std::mt19937 rng(11);
  const int rf_sole = mj_name2id(m, mjOBJ_SITE, "rf_sole");
  ASSERT_GE(rf_sole, 0);
  EXPECT_NE(model.right_foot(), rf_sole);
  EXPECT_EQ(model.frame_name(model.right_foot()), "frugal_right_foot");
  // Rectangle corners (+x, +y), (+x, −y), (−x, −y), (−x, +y) are the file's c0, c1, c3, c2.
  const char* corners[] = {"rf_c0", "rf_c1", "rf_c3", "rf_c2"};
  ASSERT_EQ(model.right_foot_contacts().size(), 4u);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = random_q(model, rng);
    Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = q;
    mj_kinematics(m, d);
    EXPECT_LT((site_pos(m, d, model.right_foot()) - site_pos(m, d, rf_sole)).norm(), 1e-14);
    EXPECT_LT((site_rot(d, model.right_foot()) - site_rot(d, rf_sole)).norm(), 1e-14);
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((site_pos(m, d, model.right_foot_contacts()[k]) - site_pos(m, d, mj_name2id(m, mjOBJ_SITE, corners[k]))).norm(), 1e-14) << k;
    // The right hand: body r_hand + offset (0.01, −0.02, −0.05), rpy (0.3, −0.4, 1.1) = Rz Ry Rx.
    const int hand = mj_name2id(m, mjOBJ_BODY, "r_hand");
    const Eigen::Matrix3d Rb = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * hand);
    const Eigen::Vector3d pb = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * hand);
    const Eigen::Matrix3d R_off = (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
    EXPECT_LT((site_pos(m, d, model.right_hand()) - (pb + Rb * Eigen::Vector3d(0.01, -0.02, -0.05))).norm(), 1e-14);
    EXPECT_LT((site_rot(d, model.right_hand()) - Rb * R_off).norm(), 1e-14);
  }
  mj_deleteData(d);
}

// An MJCF split into files: the right leg in an <include>d file, a mesh under the compiler's meshdir.
// frugal's edits (sites for the right foot's frame and sole) reach the included body, and the meshes
// are still found where the file says.
TEST(ModelLoad, IncludesAndMeshesOfAnMjcfAreKept) {
  ScratchRobot robot;
  const size_t begin = robot.mjcf.find("      <body name=\"r_thigh\"");
  const size_t end = robot.mjcf.find("      <body name=\"l_upper_arm\"");
  ASSERT_NE(begin, std::string::npos);
  fs::create_directories(robot.dir / "parts");
  fs::create_directories(robot.dir / "assets/meshes");
  std::ofstream(robot.dir / "parts/right_leg.xml") << "<mujocoinclude>\n" << robot.mjcf.substr(begin, end - begin) << "</mujocoinclude>\n";
  robot.mjcf.replace(begin, end - begin, "      <include file=\"parts/right_leg.xml\"/>\n");
  fs::copy_file(std::string(FRUGAL_SOURCE_DIR) + "/models/kid/meshes/head.stl", robot.dir / "assets/meshes/head.stl");
  replace(robot.mjcf, "<compiler angle=\"radian\"", "<compiler meshdir=\"assets/meshes\" angle=\"radian\"");
  replace(robot.mjcf, "<worldbody>", "<asset><mesh name=\"head\" file=\"head.stl\"/></asset>\n  <worldbody>");
  replace(robot.mjcf, "<geom type=\"box\" size=\"0.1 0.15 0.1\" contype=\"0\" conaffinity=\"0\"/>",
          "<geom type=\"box\" size=\"0.1 0.15 0.1\" contype=\"0\" conaffinity=\"0\"/>\n      "
          "<geom type=\"mesh\" mesh=\"head\" pos=\"0 0 0.2\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>");
  const std::string path = robot.write();
  const std::string included = read_text(robot.dir / "parts/right_leg.xml");
  const Model model = Model::load(path);
  EXPECT_EQ(read_text(robot.dir / "parts/right_leg.xml"), included);
  const mjModel* m = model.impl().m;
  EXPECT_EQ(m->nmesh, 1);
  EXPECT_EQ(model.nj(), 11);
  EXPECT_EQ(model.frame_name(model.right_foot()), "frugal_right_foot");
  mjData* d = mj_makeData(m);
  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = model.nominal_q();
  mj_kinematics(m, d);
  EXPECT_LT((site_pos(m, d, model.right_foot()) - site_pos(m, d, mj_name2id(m, mjOBJ_SITE, "rf_sole"))).norm(), 1e-14);
  mj_deleteData(d);
}

// The floor: the file's (auto), one frugal adds (add; auto without one), or an error (model without one).
// frugal's floor, under the file's own collision filters, takes every bit the robot's geoms have.
TEST(ModelLoad, Floor) {
  ScratchRobot robot;
  EXPECT_LT(mj_name2id(Model::load(robot.write()).impl().m, mjOBJ_GEOM, "frugal_floor"), 0);
  robot.description["floor"] = "add";
  EXPECT_GE(mj_name2id(Model::load(robot.write()).impl().m, mjOBJ_GEOM, "frugal_floor"), 0);
  replace(robot.mjcf, "<geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\"/>", "");
  robot.description["floor"] = "model";
  const auto problems = load_problems(robot.write());
  ASSERT_EQ(problems.size(), 1u) << dump(problems);
  EXPECT_EQ(problems[0].field, "floor");
  robot.description.erase("floor");
  const Model model = Model::load(robot.write());
  const mjModel* m = model.impl().m;
  const int floor = mj_name2id(m, mjOBJ_GEOM, "frugal_floor");
  ASSERT_GE(floor, 0);
  EXPECT_EQ(m->geom_type[floor], mjGEOM_PLANE);
  for (int g = 0; g < m->ngeom; ++g)  // every robot geom that collides at all collides with the floor
    if (g != floor && (m->geom_contype[g] || m->geom_conaffinity[g]))
      EXPECT_TRUE((m->geom_contype[floor] & m->geom_conaffinity[g]) || (m->geom_contype[g] & m->geom_conaffinity[floor])) << g;
}

// Limits the description does not give come from the file's actuators: forcerange, else a motor's
// ctrlrange × gear; with neither, it is a problem.
TEST(ModelLoad, TorqueLimitsDefaultToTheFilesActuators) {
  ScratchRobot robot;
  robot.description["joints"]["@default"].erase("torque_limit");
  robot.description["joints"]["@legs"]["torque_limit"] = 50;
  robot.description["joints"]["@left_arm"] = {{"torque_limit", 20}};
  replace(robot.mjcf, "</actuator>",
          "  <motor joint=\"r_elbow\" gear=\"2\" ctrllimited=\"true\" ctrlrange=\"-7 8\"/>\n"
          "    <motor joint=\"r_shoulder_pitch\" forcelimited=\"true\" forcerange=\"-15 12\"/>\n  </actuator>");
  {
    const Model model = Model::load(robot.write());
    EXPECT_EQ(model.joints()[model.joint_index("r_elbow")].torque_limit, 14);          // 2 × min(7, 8)
    EXPECT_EQ(model.joints()[model.joint_index("r_shoulder_pitch")].torque_limit, 12);  // min(15, 12)
    EXPECT_EQ(model.joints()[model.joint_index("l_hip")].torque_limit, 50);            // the description's
  }
  replace(robot.mjcf, "    <motor joint=\"r_shoulder_pitch\" forcelimited=\"true\" forcerange=\"-15 12\"/>\n", "");
  const auto problems = load_problems(robot.write());
  ASSERT_EQ(problems.size(), 1u) << dump(problems);
  EXPECT_NE(problems[0].message.find("\"torque_limit\" is set for no servoed joint of: \"r_shoulder_pitch\" (and the model file"),
            std::string::npos) << problems[0].message;
}

TEST(ModelLoad, TheModelFileIsNeverWritten) {
  ScratchRobot robot;
  const std::string path = robot.write();
  const std::string before = read_text(robot.dir / "tiny.xml");
  const auto time_before = fs::last_write_time(robot.dir / "tiny.xml");
  const auto files_before = std::distance(fs::directory_iterator(robot.dir), fs::directory_iterator());
  Model::load(path);
  EXPECT_EQ(read_text(robot.dir / "tiny.xml"), before);
  EXPECT_EQ(fs::last_write_time(robot.dir / "tiny.xml"), time_before);
  EXPECT_EQ(std::distance(fs::directory_iterator(robot.dir), fs::directory_iterator()), files_before);  // nothing written beside it
}

TEST(ModelLoad, MalformedMjcfReportsMujocosMessage) {
  ScratchRobot robot;
  replace(robot.mjcf, "<body name=\"l_shank\"", "<bodyy name=\"l_shank\"");
  const auto problems = load_problems(robot.write());
  ASSERT_EQ(problems.size(), 1u) << dump(problems);
  EXPECT_EQ(problems[0].field, "model");
  EXPECT_NE(problems[0].message.find("cannot compile"), std::string::npos) << problems[0].message;
  EXPECT_NE(problems[0].message.find("bodyy"), std::string::npos) << problems[0].message;  // MuJoCo's parser names the element
}

TEST(ModelLoad, RejectsJointsOtherThanHinges) {
  ScratchRobot robot;
  replace(robot.mjcf, "<joint name=\"l_ankle\" axis=\"1 0.2 0\" range=\"-0.6 0.6\"", "<joint name=\"l_ankle\" type=\"ball\"");
  replace(robot.mjcf, "-0.6076 0.606 0.0009  ", "-0.6076 0.606 1 0 0 0  ");  // the ankle now takes a quaternion
  const auto problems = load_problems(robot.write());
  EXPECT_TRUE(find(problems, "model", "joint \"l_ankle\" is a ball joint")) << dump(problems);
  EXPECT_TRUE(find(problems, "joint_groups.legs[2]", "not a hinge")) << dump(problems);
}

// A fixed-base MJCF (no free joint): frugal adds the free joint on the base body, and the keyframe
// gets the base's 7 numbers in front.
TEST(ModelLoad, AFixedBaseGetsItsFreeJoint) {
  ScratchRobot robot;
  replace(robot.mjcf, "<freejoint name=\"root\"/>", "");
  replace(robot.mjcf, "0.01 0.02 0.79  1 0 0 0   ", "");
  const Model model = Model::load(robot.write());
  const mjModel* m = model.impl().m;
  EXPECT_EQ(model.nq(), 18);
  EXPECT_EQ(m->jnt_type[0], mjJNT_FREE);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, 0), "frugal_base");
  EXPECT_EQ(m->jnt_bodyid[0], mj_name2id(m, mjOBJ_BODY, "base"));
  EXPECT_EQ(model.nominal_q().head<7>(), (Eigen::Matrix<double, 7, 1>() << 0, 0, 0, 1, 0, 0, 0).finished());
  EXPECT_EQ(model.nominal_q()[7], -0.6076);
}

// Every name of the description is checked against the model, and all the problems come in one error.
TEST(ModelLoad, UnknownNamesAreAllReportedAtOnce) {
  ScratchRobot robot;
  robot.description["frames"]["left_hand"] = {{"site", "no_palm"}};
  robot.description["frames"]["right_hand"]["body"] = "r_hnd";
  robot.description["contacts"]["left_foot"]["sites"][2] = "lf_c9";
  robot.description["joint_groups"]["legs"].push_back("l_toe");
  robot.description["joints"]["r_kne"] = {{"kp", 1}};
  robot.description["nominal_posture"]["keyframe"] = "sit";
  robot.description["torso_body"] = "chest";
  robot.description["passive_joints"] = {"l_wrist"};
  const auto problems = load_problems(robot.write());
  EXPECT_EQ(problems.size(), 8u) << dump(problems);
  EXPECT_TRUE(find(problems, "frames.left_hand.site", "unknown site \"no_palm\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "frames.right_hand.body", "unknown body \"r_hnd\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "contacts.left_foot.sites[2]", "\"lf_c9\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "joint_groups.legs[6]", "unknown joint \"l_toe\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "joints.r_kne", "unknown joint \"r_kne\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "nominal_posture.keyframe", "unknown keyframe \"sit\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "torso_body", "unknown body \"chest\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "passive_joints[0]", "unknown joint \"l_wrist\"")) << dump(problems);
  for (const auto& p : problems) {
    EXPECT_EQ(p.file, (robot.dir / "robot.json").lexically_normal().string());
    EXPECT_FALSE(p.fix.empty()) << p.field;
  }
}

TEST(ModelLoad, TheBaseMustBeATopLevelRigidBody) {
  ScratchRobot robot;
  robot.description["base_body"] = "l_thigh";
  const auto problems = load_problems(robot.write());
  EXPECT_TRUE(find(problems, "base_body", "free joint on body \"base\", which is not the base body")) << dump(problems);
  EXPECT_TRUE(find(problems, "base_body", "has joint \"l_hip\" of its own")) << dump(problems);
}

// An MJCF joint equality is a mimic coupling (q1 − ref1 = c0 + c1 (q2 − ref2)); the description can
// add couplings and must agree with the file's; other equalities are refused by name.
TEST(ModelLoad, JointEqualitiesAreMimicCouplings) {
  ScratchRobot robot;
  replace(robot.mjcf, "<joint name=\"l_elbow\" axis=\"0 0.6 0.8\"", "<joint name=\"l_elbow\" ref=\"0.2\" axis=\"0 0.6 0.8\"");
  replace(robot.mjcf, "</actuator>",
          "</actuator>\n  <equality><joint name=\"elbow_from_shoulder\" joint1=\"l_elbow\" joint2=\"l_shoulder_roll\" "
          "polycoef=\"0.1 -0.5 0 0 0\"/></equality>");
  robot.description["mimic_joints"] = {{{"joint", "r_elbow"}, {"driver", "r_shoulder_pitch"}, {"multiplier", 2}, {"offset", -0.3}}};
  const Model model = Model::load(robot.write());
  const Joint& le = model.joints()[model.joint_index("l_elbow")];
  EXPECT_EQ(le.kind, JointKind::mimic);
  EXPECT_EQ(le.driver, model.joint_index("l_shoulder_roll"));
  EXPECT_EQ(le.multiplier, -0.5);
  EXPECT_NEAR(le.offset, 0.2 + 0.1, 1e-15);  // relative to the follower's ref
  EXPECT_EQ(le.kp, 0);
  EXPECT_EQ(le.torque_limit, 0);
  const Joint& re = model.joints()[model.joint_index("r_elbow")];
  EXPECT_EQ(re.kind, JointKind::mimic);
  EXPECT_EQ(re.driver, model.joint_index("r_shoulder_pitch"));
  EXPECT_EQ(model.mimic_joints(), (std::vector<int>{model.joint_index("l_elbow"), model.joint_index("r_elbow")}));
  // frugal added an equality for the description's coupling, with a stiff solref.
  const mjModel* m = model.impl().m;
  ASSERT_EQ(m->neq, 2);
  const int eq = mj_name2id(m, mjOBJ_EQUALITY, "frugal_mimic_r_elbow");
  ASSERT_GE(eq, 0);
  EXPECT_EQ(m->eq_data[mjNEQDATA * eq + 0], -0.3);
  EXPECT_EQ(m->eq_data[mjNEQDATA * eq + 1], 2);
  EXPECT_EQ(m->eq_solref[mjNREF * eq], 0.002);

  // Disagreeing with the file, and an equality that is no joint coupling.
  robot.description["mimic_joints"].push_back({{"joint", "l_elbow"}, {"driver", "l_shoulder_roll"}, {"multiplier", -0.4}});
  replace(robot.mjcf, "</equality>", "<connect body1=\"l_forearm\" body2=\"r_forearm\" anchor=\"0 0 0\"/></equality>");
  const auto problems = load_problems(robot.write());
  EXPECT_EQ(problems.size(), 2u) << dump(problems);
  EXPECT_TRUE(find(problems, "mimic_joints[1]", "says \"l_elbow\" = 0.3 + -0.5 · \"l_shoulder_roll\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "model", "is a connect constraint")) << dump(problems);
}

TEST(ModelLoad, MimicLoopsAndPassiveFollowersAreRefused) {
  ScratchRobot robot;
  robot.description["mimic_joints"] = {{{"joint", "r_elbow"}, {"driver", "r_shoulder_pitch"}},
                                       {{"joint", "r_shoulder_pitch"}, {"driver", "r_elbow"}}};
  robot.description["passive_joints"] = {"r_elbow"};
  const auto problems = load_problems(robot.write());
  EXPECT_TRUE(find(problems, "mimic_joints", "loop")) << dump(problems);
  EXPECT_TRUE(find(problems, "passive_joints", "\"r_elbow\" is a mimic follower")) << dump(problems);
}

TEST(ModelLoad, PassiveJointsHaveNoServo) {
  ScratchRobot robot;
  robot.description["passive_joints"] = {"r_elbow"};
  {
    const Model model = Model::load(robot.write());
    const Joint& e = model.joints()[model.joint_index("r_elbow")];
    EXPECT_EQ(e.kind, JointKind::passive);
    EXPECT_EQ(e.kp, 0);
    EXPECT_EQ(e.kv, 0);
    EXPECT_EQ(e.torque_limit, 0);
    EXPECT_EQ(e.velocity_limit, 8);  // from @default
    EXPECT_EQ(model.passive_joints(), std::vector<int>{model.joint_index("r_elbow")});
  }
  robot.description["joints"]["r_elbow"] = {{"kp", 10}};  // a gain on its own entry has no effect: said so
  const auto problems = load_problems(robot.write());
  ASSERT_EQ(problems.size(), 1u) << dump(problems);
  EXPECT_EQ(problems[0].field, "joints.r_elbow.kp");
  EXPECT_NE(problems[0].message.find("passive"), std::string::npos);
}

// Joints without gains, or without a torque limit when the file gives none, are listed per field.
TEST(ModelLoad, MissingGainsAndLimitsNameTheJoints) {
  ScratchRobot robot;
  robot.description["joints"] = {{"@legs", {{"kp", 1500}, {"kv", 20}, {"torque_limit", 50}}}};
  const auto problems = load_problems(robot.write());
  EXPECT_EQ(problems.size(), 4u) << dump(problems);
  const auto* kp = find(problems, "joints", "\"kp\" is set for no servoed joint of: \"l_shoulder_pitch\", \"l_shoulder_roll\", \"l_elbow\"");
  ASSERT_TRUE(kp) << dump(problems);
  EXPECT_NE(kp->fix.find("passive_joints"), std::string::npos);
  EXPECT_TRUE(find(problems, "joints", "\"velocity_limit\" is set for no servoed joint of: \"l_hip\"")) << dump(problems);
  EXPECT_TRUE(find(problems, "joints", "\"torque_limit\" is set for no servoed joint of: \"l_shoulder_pitch\"")) << dump(problems);
}

// With a physics step in the description, the servo gains are checked at load: the gain, the joint,
// the entry that set it, and both ways out.
TEST(ModelLoad, ServoTooStiffForTheStepNamesGainJointAndFixes) {
  ScratchRobot robot;
  robot.description["simulation"] = {{"timestep_s", 0.01}};
  const auto problems = load_problems(robot.write());
  const auto* p = find(problems, "joints.@legs.kp", "joint \"l_ankle\": kp = 1500");
  ASSERT_TRUE(p) << dump(problems);
  EXPECT_NE(p->message.find("too stiff for the physics step h = 0.01 s"), std::string::npos) << p->message;
  EXPECT_NE(p->fix.find("armature"), std::string::npos) << p->fix;
  EXPECT_NE(p->fix.find("physics step ≤"), std::string::npos) << p->fix;
  EXPECT_TRUE(find(problems, "joints.l_ankle.kv", "joint \"l_ankle\": kv = 2 ")) << dump(problems);
  EXPECT_TRUE(find(problems, "joints.@default.kv", "joint \"l_elbow\": kv = 8 ")) << dump(problems);
  // The armature the fix asks for is enough: with it, l_ankle's kp passes.
  const double needed = std::stod(p->fix.substr(p->fix.find("≥ ") + 4));
  robot.description["joints"]["l_ankle"] = {{"armature", needed * 1.001}, {"kv", 1}};
  EXPECT_FALSE(find(load_problems(robot.write()), "joints.@legs.kp", "joint \"l_ankle\"")) << dump(load_problems(robot.write()));
  robot.description["simulation"]["timestep_s"] = 0.001;  // the file's step: fine
  EXPECT_TRUE(load_problems(robot.write()).empty()) << dump(load_problems(robot.write()));
}

TEST(ModelLoad, ArmatureAndOptionsOfTheDescriptionReplaceTheFiles) {
  ScratchRobot robot;
  robot.description["joints"]["l_knee"]["armature"] = 0.25;
  robot.description["simulation"] = {{"timestep_s", 0.0005}, {"cone", "elliptic"}, {"impratio", 4}, {"integrator", "RK4"}};
  const Model model = Model::load(robot.write());
  const mjModel* m = model.impl().m;
  EXPECT_EQ(model.joints()[model.joint_index("l_knee")].armature, 0.25);
  EXPECT_EQ(m->dof_armature[model.joints()[model.joint_index("l_knee")].v_index], 0.25);
  EXPECT_EQ(model.joints()[model.joint_index("l_hip")].armature, 0.05);  // the file's
  EXPECT_EQ(model.timestep(), 0.0005);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_EQ(m->opt.impratio, 4);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
}

TEST(ModelLoad, NominalPostureFromJointValues) {
  ScratchRobot robot;
  robot.description["nominal_posture"] = {{"joints", {{"l_hip", -0.6076}, {"l_knee", 0.606}, {"l_ankle", 0.0009},
                                                      {"r_hip", -0.5878}, {"r_knee", 0.5942}, {"r_ankle", -0.0999}}}};
  const Model model = Model::load(robot.write());
  EXPECT_EQ(model.nominal_q()[model.joints()[model.joint_index("l_knee")].q_index], 0.606);
  EXPECT_EQ(model.nominal_q()[model.joints()[model.joint_index("l_elbow")].q_index], 0);  // unlisted
  EXPECT_EQ(model.nominal_q().segment<4>(3), Eigen::Vector4d(1, 0, 0, 0));                 // upright
  // On the floor: the lowest contact point at z = 0.
  Data data(model);
  double lowest = INFINITY;
  for (FrameId f : model.contact_points()) lowest = std::min(lowest, frame_pose(model, data, f).p.z());
  EXPECT_NEAR(lowest, 0, 1e-12);
  robot.description["nominal_posture"]["joints"]["l_knee"] = 2.5;  // outside [0, 2.2]
  robot.description["nominal_posture"]["joints"]["r_ankle"] = 0.2;  // a sole no longer level
  const auto problems = load_problems(robot.write());
  EXPECT_TRUE(find(problems, "nominal_posture.joints.l_knee", "outside the joint's range")) << dump(problems);
  EXPECT_TRUE(find(problems, "nominal_posture", "not level")) << dump(problems);
}

TEST(ModelLoad, ContactPointsOffTheSoleAreReported) {
  ScratchRobot robot;
  robot.description["contacts"]["right_foot"]["center"] = {0.03, 0, -0.055};  // 5 mm inside the sole box
  const auto problems = load_problems(robot.write());
  const auto* p = find(problems, "contacts.right_foot", "5.0 mm above the lowest point of body \"r_foot\"");
  ASSERT_TRUE(p) << dump(problems);
  EXPECT_NE(p->fix.find("move them by -5.0 mm"), std::string::npos) << p->fix;
}

}  // namespace
}  // namespace frugal::model::testing
