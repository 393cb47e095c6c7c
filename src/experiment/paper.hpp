#pragma once
// The paper's numbers, in one place: "Motion Accuracy and Computational Effort in QP-based Robot
// Control" (Chefchaouni et al.). The closed loop judges every run by Table I; the studies start
// from its standard controller and Table III, and the report sets frugal's results beside the
// paper's findings. (Table II's weights and gains are the controller's defaults, in
// control::ControllerConfig.)
#include <optional>

namespace frugal::experiment {

// Table I: the desired motion accuracy, met when the maximum of each error over a run is below it.
inline constexpr double kHandPositionThreshold_m = 1e-3;
inline constexpr double kHandOrientationThreshold_rad = 1e-3;
inline constexpr double kComThreshold_m = 1e-2;
inline constexpr double kPostureThreshold_m = 1e-2;

namespace paper {

// Table III: per control frequency f, the hand gain k, the highest update ratio r by the 5 % rule and
// the update frequency f_u = f / r.
struct Table3Row {
  double f_hz, k;   // [Hz], [1/s²]
  int r;
  double f_u_hz;    // [Hz]
};
inline constexpr Table3Row kTable3[] = {
    {200, 18000, 22, 9.1}, {150, 10000, 16, 9.4}, {100, 4000, 12, 8.3}, {50, 1150, 5, 10}, {25, 280, 3, 8.3}};
// The row of f, if Table III has one.
inline std::optional<Table3Row> table3_row(double f_hz) {
  for (const Table3Row& row : kTable3)
    if (row.f_hz == f_hz) return row;
  return std::nullopt;
}

// The standard controller, every study's reference: f = 200 Hz with Table III's hand gain, G and C
// refreshed every period (r = 1).
inline constexpr double kStandardFrequency_hz = 200;
inline constexpr double kStandardHandGain = 18000;

// Sec. III, Fig. 3: uniform noise U(−I_σ, I_σ) on the QP solution.
inline constexpr double kNoiseNoVisibleEffectUpTo = 1e-2;  // "little to no visible effect"
inline constexpr double kNoiseMeetsAllUpTo = 1e0;          // Table I met by the hand and the posture
inline constexpr double kNoiseComMeetsUpTo = 1e-1;         // and by the CoM

// Sec. IV-A, Fig. 4: G and C refreshed every r-th period at 200 Hz.
inline constexpr int kUpdateRatio = 22;                     // no visible effect up to it
inline constexpr double kUpdateFrequency_hz = 9.1;          // f_u = f / r
inline constexpr double kRatioEffortReductionMoreThan = 15;

// Sec. IV-B: the effort reduction at equal Table I accuracy (QP time per second of motion, measured
// on an Intel Core i7-13800H with jrl-qp).
inline constexpr double kReferenceQp_ms_per_s = 91.9;
inline constexpr double kCheapestQp_ms_per_s = 3.3;
inline constexpr double kEffortReductionMoreThan = 27;
inline constexpr double kCheapestFrequency_hz = 50, kCheapestHandGain = 1150;
inline constexpr int kCheapestUpdateRatio = 5;
inline constexpr const char* kCpu = "Intel Core i7-13800H";

}  // namespace paper
}  // namespace frugal::experiment
