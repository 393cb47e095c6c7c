// frames.torso of a robot description (optional): the walk's torso orientation task frame. The shipped
// robots give it (the humanoid a site, the kid a body with an offset), and it resolves to a site at the
// torso; a description without it has none.
#include <gtest/gtest.h>

#include <string>

#include "model/model.hpp"

using namespace frugal::model;

TEST(TorsoFrame, ShippedRobotsGiveItAtTheirTorso) {
  for (const char* robot : {"humanoid", "kid"}) {
    SCOPED_TRACE(robot);
    const Model model = Model::load(std::string(FRUGAL_SOURCE_DIR) + "/models/" + robot + "/robot.json");
    ASSERT_GE(model.torso(), 0);
    EXPECT_NE(model.torso(), model.left_foot());
    Data data(model);
    const Eigen::VectorXd q = model.nominal_q();
    compute_terms(model, data, q, Eigen::VectorXd::Zero(model.nv()));
    // Above the feet and the CoM's neighbourhood: the torso, not a foot or a hand.
    const Pose torso = frame_pose(model, data, model.torso()), foot = frame_pose(model, data, model.left_foot());
    EXPECT_GT(torso.p.z() - foot.p.z(), 0.3);
  }
}
