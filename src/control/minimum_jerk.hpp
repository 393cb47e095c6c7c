#pragma once
// The quintic minimum-jerk rest-to-rest profile on τ ∈ [0, 1], σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵: σ(0) = 0,
// σ(1) = 1, and its first and second derivatives vanish at both ends (the square's sides, the swing
// foot). Clamped outside [0, 1] (NaN gives the start).
namespace frugal::control {

struct Profile { double s, ds, dds; };  // σ, dσ/dτ, d²σ/dτ²

inline Profile minimum_jerk(double tau) {
  if (!(tau > 0)) return {0, 0, 0};
  if (tau >= 1) return {1, 0, 0};
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10 - 15 * tau + 6 * t2),       // 10τ³ − 15τ⁴ + 6τ⁵
          30 * t2 * (1 - 2 * tau + t2),        // 30τ²(1 − τ)²
          60 * tau * (1 - 3 * tau + 2 * t2)};  // 60τ(1 − τ)(1 − 2τ)
}

}  // namespace frugal::control
