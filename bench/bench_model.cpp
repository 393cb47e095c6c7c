// Benchmarks of the controller's model terms on the shipped humanoid (48 DoF).
//   BM_AllControllerTerms: one state's worth of everything the whole-body controller reads —
//     compute_terms (kinematics, M, h, CoM + Jacobian + drift) + left-hand pose/Jacobian/drift
//     + both feet pose/Jacobian/drift + the 8 sole-corner point Jacobians and drifts.
//   BM_ComputeTerms: compute_terms alone; BM_ComputeTermsParts: with M and/or h skipped, every
//     frame placed or only the controller's.
// Each runs 10 repetitions and reports mean/median/stddev; the target is ≤ 25 µs median (Release).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "model/model.hpp"
#include "model/mujoco_impl.hpp"

namespace {

using namespace frugal::model;

struct Fixture {
  Model model = Model::load(default_robot_path());
  Data data{model};
  Eigen::VectorXd q, v;
  Fixture() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    q = model.nominal_q();
    for (int j = 0; j < model.nj(); ++j) q[7 + j] += 0.1 * u(rng);
    v.resize(model.nv());
    for (int i = 0; i < model.nv(); ++i) v[i] = 0.5 * u(rng);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_AllControllerTerms(benchmark::State& state) {
  Fixture& f = fixture();
  const Model& model = f.model;
  Data& data = f.data;
  Matrix6X J_hand(6, model.nv()), J_lfoot(6, model.nv()), J_rfoot(6, model.nv());
  std::vector<Matrix3X> J_contacts(model.contact_points().size(), Matrix3X(3, model.nv()));
  std::vector<Eigen::Vector3d> drift_contacts(model.contact_points().size());
  for (auto _ : state) {
    compute_terms(model, data, f.q, f.v);
    const Pose hand = frame_pose(model, data, model.left_hand());
    frame_jacobian(model, data, model.left_hand(), J_hand);
    const Vector6 hand_drift = frame_drift(model, data, model.left_hand());
    const Pose lfoot = frame_pose(model, data, model.left_foot());
    frame_jacobian(model, data, model.left_foot(), J_lfoot);
    const Vector6 lfoot_drift = frame_drift(model, data, model.left_foot());
    const Pose rfoot = frame_pose(model, data, model.right_foot());
    frame_jacobian(model, data, model.right_foot(), J_rfoot);
    const Vector6 rfoot_drift = frame_drift(model, data, model.right_foot());
    for (size_t k = 0; k < model.contact_points().size(); ++k) {
      point_jacobian(model, data, model.contact_points()[k], J_contacts[k]);
      drift_contacts[k] = point_drift(model, data, model.contact_points()[k]);
    }
    benchmark::DoNotOptimize(hand);
    benchmark::DoNotOptimize(lfoot);
    benchmark::DoNotOptimize(rfoot);
    benchmark::DoNotOptimize(hand_drift);
    benchmark::DoNotOptimize(lfoot_drift);
    benchmark::DoNotOptimize(rfoot_drift);
    benchmark::DoNotOptimize(J_hand.data());
    benchmark::DoNotOptimize(J_lfoot.data());
    benchmark::DoNotOptimize(J_rfoot.data());
    benchmark::DoNotOptimize(J_contacts.data());
    benchmark::DoNotOptimize(drift_contacts.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_AllControllerTerms)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

void BM_ComputeTerms(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    compute_terms(f.model, f.data, f.q, f.v);
    benchmark::DoNotOptimize(f.data.M.data());
    benchmark::DoNotOptimize(f.data.h.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ComputeTerms)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

// compute_terms with parts skipped (docs/levers.md, stale model terms): args (M, h), 1 = computed;
// frames 0: every frame placed, 1: the controller's of a frozen period (left hand, both feet).
void BM_ComputeTermsParts(benchmark::State& state) {
  Fixture& f = fixture();
  static const std::vector<FrameId> controller_frames = {f.model.left_hand(), f.model.left_foot(), f.model.right_foot()};
  const TermSelection parts{state.range(0) != 0, state.range(1) != 0, state.range(2) != 0 ? &controller_frames : nullptr};
  for (auto _ : state) {
    compute_terms(f.model, f.data, f.q, f.v, parts);
    benchmark::DoNotOptimize(f.data.M.data());
    benchmark::DoNotOptimize(f.data.h.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ComputeTermsParts)
    ->ArgNames({"M", "h", "frames"})
    ->Args({1, 1, 0})
    ->Args({0, 1, 0})
    ->Args({0, 0, 0})
    ->Args({1, 1, 1})
    ->Args({0, 1, 1})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

void BM_FrameJacobian(benchmark::State& state) {
  Fixture& f = fixture();
  Matrix6X J(6, f.model.nv());
  for (auto _ : state) {
    frame_jacobian(f.model, f.data, f.model.left_hand(), J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FrameJacobian)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

// Where compute_terms' time goes: the MuJoCo stages one at a time (state already set).
void BM_MujocoStage(benchmark::State& state) {
  Fixture& f = fixture();
  compute_terms(f.model, f.data, f.q, f.v);
  const mjModel* m = f.model.impl().m;
  mjData* d = f.data.impl().d;
  const int stage = static_cast<int>(state.range(0));
  static const char* names[] = {"mj_kinematics",  "mj_comPos",  "mj_crb", "mj_fullM",
                                "mj_comVel", "mj_passive", "mj_rne", "mj_kinematics of the bodies only (compute_terms)"};
  state.SetLabel(names[stage]);
  for (auto _ : state) {
    switch (stage) {
      case 0: mj_kinematics(m, d); break;
      case 1: mj_comPos(m, d); break;
      case 2: mj_crb(m, d); break;
      case 3: mj_fullM(m, f.data.M.data(), d->qM); break;
      case 4: mj_comVel(m, d); break;
      case 5: mj_passive(m, d); break;
      case 6: mj_rne(m, d, 0, f.data.h.data()); break;
      case 7: mj_kinematics(&f.model.impl().bodies_only, d); break;
    }
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MujocoStage)->DenseRange(0, 7)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
