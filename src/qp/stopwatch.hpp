#pragma once
// The project's one timer: a steady (monotonic) clock started at construction or restart(). Header
// only and free of allocation, so the solver, the controller, the closed loop, the studies and the
// benchmarks can all time with it (it sits in qp, the layer every timed one depends on).
#include <chrono>

namespace frugal::qp {

class Stopwatch {
 public:
  using Clock = std::chrono::steady_clock;
  Stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double elapsed_us() const { return std::chrono::duration<double, std::micro>(Clock::now() - start_).count(); }
  Clock::time_point started() const { return start_; }

 private:
  Clock::time_point start_;
};

}  // namespace frugal::qp
