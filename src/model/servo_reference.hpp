#pragma once
// The servo reference: what the whole-body controller hands to the joint servos for one control
// period, and what the simulator (or a robot's servo loop) samples at every servo tick.
//
// Over a period of length T, with s ∈ [0, T] the time since the period started, joint j follows
//     q^u_j(s) = q0_j + q̇0_j s + ½ q̈_j s²        [rad]
//     q̇^u_j(s) = q̇0_j + q̈_j s                     [rad/s]
//     τ_ff,j                                        [N·m], constant over the period
// (the double integration of the controller's joint accelerations, exact for q̈ constant over
// the period). The servo law τ = clamp(kp (q^u − q) + kv (q̇^u − q̇) + τ_ff, ±τ_max) belongs to the
// one who applies it; this file only says which reference it reads at which instant:
//   ServoRate: the polynomial at the tick's own s, so the servo's PD error stays zero while the
//              robot follows q̈, whatever the period's length (docs/controller.md);
//   Held:      the polynomial at s = hold_s for the whole period (a zero-order hold).
// Beyond the period (a late controller) the reference stays at s = T rather than extrapolating q̈.
//
// A plain value type in src/model, so that control (which produces it) and sim (which samples it)
// both see it without depending on each other. No MuJoCo; sample() does not allocate.
#include <Eigen/Core>

namespace frugal::model {

struct ServoReference {
  enum class Sampling { ServoRate, Held };

  Eigen::VectorXd q0;      // nj, joint positions at s = 0 [rad]
  Eigen::VectorXd v0;      // nj, joint velocities at s = 0 [rad/s]
  Eigen::VectorXd qdd;     // nj, joint accelerations over the period [rad/s²]
  Eigen::VectorXd tau_ff;  // nj, feed-forward torques [N·m]
  double period_s = 0;     // T ≥ 0
  Sampling sampling = Sampling::ServoRate;
  double hold_s = 0;       // Held: the instant of the period whose values are held, in [0, T]

  ServoReference() = default;
  explicit ServoReference(int nj);  // zeros, ServoRate, T = 0

  // A reference that holds (q, q̇) with feed-forward τ: Held at s = 0 with q̈ = 0, T = 0.
  static ServoReference hold(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                             const Eigen::Ref<const Eigen::VectorXd>& tau_ff);

  int size() const { return static_cast<int>(q0.size()); }

  // The references s seconds into the period (s is clamped to [0, T]; Held ignores it). Writes nj
  // values each; no heap allocation.
  void sample(double s, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> v) const {
    const double t = sampling == Sampling::Held ? hold_s : (s < 0 ? 0.0 : (s > period_s ? period_s : s));
    q = q0 + t * v0 + (0.5 * t * t) * qdd;
    v = v0 + t * qdd;
  }
};

// Throws std::invalid_argument naming the member for a reference a servo loop of nj joints cannot
// follow: a vector whose size is not nj or that holds NaN/Inf, a period that is negative or not
// finite, hold_s outside [0, T].
void check(const ServoReference& reference, int nj);

}  // namespace frugal::model
