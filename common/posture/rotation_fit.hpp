#pragma once
// Small rotation tools of the posture estimator: quaternion conversion at the API boundary,
// quaternion averaging (eigenvector method) and the best fit of a two-axis rotation
// R_a(theta_a) * C * R_b(theta_b) to a measured rotation D. The same two-angle fit solves the
// armband calibration (heading about world z, roll about the sensor x axis) and the wrist IK
// (q6 about z_5, q7 about z_6).

#include <Eigen/Geometry>
#include <array>
#include <cstddef>

namespace tonus::posture {

// (x, y, z, w) as Myo exports and as the messages carry them <-> Eigen (w first internally).
inline Eigen::Quaterniond FromXyzw(const std::array<double, 4>& xyzw) {
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
}
inline std::array<double, 4> ToXyzw(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

// Angle of a rotation matrix [rad], in [0, pi]; accurate at small angles (uses the quaternion).
double RotationAngle(const Eigen::Matrix3d& rotation);

// Angle between two unit quaternions' rotations [rad], in [0, pi] (q and -q are the same).
double QuaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Wraps an angle to (-pi, pi] [rad].
double WrapAngle(double angle);

struct QuaternionAverage {
  Eigen::Quaterniond mean = Eigen::Quaterniond::Identity();  // unit, w >= 0
  double max_deviation_rad = 0.0;  // largest angle of a sample from the mean
  double rms_deviation_rad = 0.0;  // root mean square of those angles
};

// Average of unit quaternions by the eigenvector method (Markley et al. 2007): the eigenvector of
// the largest eigenvalue of sum q q^T. Insensitive to the signs of the inputs (q ~ -q), unlike a
// component mean. `n` >= 1; the inputs are normalised first.
QuaternionAverage AverageQuaternions(const Eigen::Quaterniond* samples, std::size_t n);

struct TwoAxisFit {
  double theta_a = 0.0;       // [rad], wrapped to (-pi, pi]
  double theta_b = 0.0;       // [rad], wrapped to (-pi, pi]
  double residual_rad = 0.0;  // angle of (R_a C R_b)^T D: the part no choice of angles explains
  int iterations = 0;         // Newton / coordinate-ascent steps taken
};

// Least-squares (chordal, max trace) fit of R_a(theta_a) * c * R_b(theta_b) to `d`, with unit
// axes a, b (fixed in the frames they turn). Starts from the closed-form solution of the
// consistent case (Paden-Kahan subproblem: d b must equal R_a c b), or from `initial_a` when
// that is degenerate (c b along a); `global_search` scans theta_a first (calibration, not the hot
// path). No allocation.
TwoAxisFit FitTwoAxisRotation(const Eigen::Vector3d& axis_a, const Eigen::Matrix3d& c,
                              const Eigen::Vector3d& axis_b, const Eigen::Matrix3d& d,
                              bool global_search, double initial_a = 0.0);

}  // namespace tonus::posture
