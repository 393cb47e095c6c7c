// One solver build of the in-process A/B comparison (scripts/solver_ab.sh): compiled once per
// build with -Dfrugal=frugal_<V> and -Dab_variant=ab_variant_<V>, so that two versions of src/qp
// link into one program and run on the same problems, alternating, in the same process.
#include <chrono>
#include <vector>

#include "ab/ab.hpp"
#include "qp/solver.hpp"

namespace {

struct State {
  const std::vector<AbProblem>* problems = nullptr;
  frugal::qp::Solver solver;
  std::vector<frugal::qp::ActiveConstraint> warm;
  bool have_warm = false;
  bool factorized = false;
};

void* open(const std::vector<AbProblem>* problems) {
  auto* s = new State;
  s->problems = problems;
  const AbProblem& p = problems->front();
  s->solver.setup(static_cast<int>(p.a.size()), static_cast<int>(p.l.size()));
  s->warm.reserve(p.a.size() + p.l.size());
  return s;
}

AbStep step(void* state, int k, int update_ratio, bool warm) {
  using Clock = std::chrono::steady_clock;
  auto& s = *static_cast<State*>(state);
  const AbProblem& p = (*s.problems)[static_cast<std::size_t>(k)];
  const bool due = k % update_ratio == 0 || !s.factorized;
  const auto t0 = Clock::now();
  if (due) {
    s.solver.factorize(p.G, p.C);  // (bool before the Status return: factorized() reads the same in both)
    s.factorized = s.solver.factorized();
  }
  const auto t1 = Clock::now();
  const auto status = s.solver.solve(p.a, p.l, p.u, p.xl, p.xu, warm && s.have_warm ? &s.warm : nullptr);
  const auto t2 = Clock::now();
  s.have_warm = status == frugal::qp::Status::Optimal;
  if (s.have_warm) s.warm.assign(s.solver.active_set().begin(), s.solver.active_set().end());
  AbStep r;
  r.total_us = std::chrono::duration<double, std::micro>(t2 - t0).count();
  r.factorize_us = due ? std::chrono::duration<double, std::micro>(t1 - t0).count() : 0.0;
  r.iterations = s.solver.info().iterations;
  r.optimal = s.have_warm;
  return r;
}

}  // namespace

extern "C" AbVariant ab_variant() { return {&open, &step}; }
