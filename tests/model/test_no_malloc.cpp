// No heap allocation in the per-step functions. Counts operator new and, because Eigen's runtime
// malloc check is an assert that Release builds compile out, also every malloc / calloc / realloc
// in the process (both from tests/common/no_malloc.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <random>
#include <vector>

#include "common/no_malloc.hpp"
#include "model/fixtures.hpp"
#include "model/model.hpp"

FRUGAL_DEFINE_ALLOCATION_COUNTER

FRUGAL_DEFINE_MALLOC_COUNTER

namespace frugal::model::testing {
namespace {

// Counts operator new and every malloc (Eigen's allocations included) inside its lifetime.
using CountingScope = frugal::testing::NoMallocScope;

TEST(NoMalloc, TheCounterSeesAllocations) {
  long n = 0;
  {
    frugal::testing::NoMallocScope outer;  // (only to show that the counters work; Eigen allowed)
    Eigen::internal::set_is_malloc_allowed(true);
    const long before = frugal::testing::g_mallocs.load();
    Eigen::VectorXd x(1000);
    x.setOnes();
    std::vector<int> ints(3, 1);
    n = outer.allocations();
    EXPECT_GE(frugal::testing::g_mallocs.load() - before, 1);  // the vector's storage, through malloc
    EXPECT_EQ(x.sum() + ints[0], 1001);
  }
  EXPECT_GE(n, 2);
}

class NoMallocTest : public RobotTest {};

TEST_P(NoMallocTest, PerStepFunctions) {
  const Model& model = this->model();
  Data data(model);
  std::mt19937 rng(21);
  const Eigen::VectorXd q = random_q(model, rng), v = random_v(model, rng);
  Eigen::VectorXd q1(model.nq()), v1(model.nv());
  Matrix6X J(6, model.nv());
  Matrix3X Jc(3, model.nv()), anchors(3, model.nj());
  const std::vector<FrameId>& contacts = model.contact_points();
  const FrameId hand = model.left_hand(), lfoot = model.left_foot(), rfoot = model.right_foot();
  double sink = 0;
  long allocations = 0;
  {
    CountingScope scope;
    for (int rep = 0; rep < 3; ++rep) {
      compute_terms(model, data, q, v);
      for (FrameId f : {hand, lfoot, rfoot}) {
        const Pose pose = frame_pose(model, data, f);
        frame_jacobian(model, data, f, J);
        const Vector6 drift = frame_drift(model, data, f);
        const Vector6 vel = frame_velocity(model, data, f);
        sink += pose.p.x() + J(0, 0) + drift[0] + vel[0];
      }
      for (FrameId c : contacts) {
        point_jacobian(model, data, c, Jc);
        sink += Jc(0, 0) + point_drift(model, data, c).x() + point_velocity(model, data, c).x();
      }
      joint_positions(model, data, anchors);
      integrate(model, q, v, 1e-3, q1);
      difference(model, q, q1, 1e-3, v1);
      sink += anchors(0, 0) + v1[0] + data.h[0] + data.M(0, 0) + data.J_com(0, 0) + data.com_drift[0];
      sink += log3(exp3(Eigen::Vector3d(0.1, 0.2, 0.3))).x();
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

INSTANTIATE_TEST_SUITE_P(Robots, NoMallocTest, ::testing::ValuesIn(robot_paths()), robot_label);

}  // namespace
}  // namespace frugal::model::testing
