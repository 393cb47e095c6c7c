#include "model/servo_reference.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace frugal::model {

ServoReference::ServoReference(int nj)
    : q0(Eigen::VectorXd::Zero(nj)),
      v0(Eigen::VectorXd::Zero(nj)),
      qdd(Eigen::VectorXd::Zero(nj)),
      tau_ff(Eigen::VectorXd::Zero(nj)) {}

ServoReference ServoReference::hold(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const Eigen::Ref<const Eigen::VectorXd>& tau_ff) {
  ServoReference r(static_cast<int>(q.size()));
  r.q0 = q;
  r.v0 = v;
  r.tau_ff = tau_ff;
  r.sampling = Sampling::Held;
  return r;
}

void check(const ServoReference& r, int nj) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("frugal::model::ServoReference: " + what); };
  const auto vector = [&](const Eigen::VectorXd& x, const char* name) {
    if (x.size() != nj) fail(std::string(name) + " has " + std::to_string(x.size()) + " entries, expected " + std::to_string(nj));
    if (!x.allFinite()) fail(std::string(name) + " has a NaN or infinite entry");
  };
  vector(r.q0, "q0");
  vector(r.v0, "v0");
  vector(r.qdd, "qdd");
  vector(r.tau_ff, "tau_ff");
  if (!std::isfinite(r.period_s) || r.period_s < 0) fail("period_s must be finite and >= 0, got " + std::to_string(r.period_s));
  if (r.sampling == ServoReference::Sampling::Held && !(r.hold_s >= 0 && r.hold_s <= r.period_s))
    fail("hold_s must be in [0, period_s = " + std::to_string(r.period_s) + "], got " + std::to_string(r.hold_s));
}

}  // namespace frugal::model
