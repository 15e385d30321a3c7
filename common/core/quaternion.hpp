#pragma once
// The one unit-quaternion tolerance of Tonus (spec §2.4): a quaternion whose norm differs from 1
// by more than this is invalid wherever it enters (recording readers, the posture estimator, the
// posture service, robot poses). Within it, quaternions are used as given (normalised where a
// rotation is computed); nothing renormalises a quaternion outside it into a valid one.

#include <cmath>

namespace tonus::core {

constexpr double kUnitQuaternionTolerance = 1e-3;  // [-] | |q| - 1 | allowed

// True when `norm` (|q|) is finite and within kUnitQuaternionTolerance of 1.
inline bool IsUnitQuaternionNorm(double norm) {
  return std::isfinite(norm) && std::abs(norm - 1.0) <= kUnitQuaternionTolerance;
}

}  // namespace tonus::core
