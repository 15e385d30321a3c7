#include "viz/scene.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "arm/kinematics.hpp"

namespace tonus::viz {

Skeleton ArmSkeleton(const arm::ArmParameters& arm, const std::array<double, 7>& q) {
  arm::JointVector qv;
  for (int i = 0; i < arm::kNumJoints; ++i) qv(i) = q[static_cast<std::size_t>(i)];
  arm::ArmFrames frames;
  arm::ForwardKinematics(arm, qv, &frames);
  Skeleton s;
  s.shoulder = Eigen::Vector3d::Zero();  // the base origin is the shoulder centre (spec §2.1)
  s.elbow = frames.elbow();
  s.wrist = frames.wrist();
  s.palm = frames.palm();
  return s;
}

namespace {

Eigen::Matrix3d FromRowMajor(const std::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  return m;
}

bool AllFinite(const std::array<double, 9>& a) {
  return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

Ellipsoid PrincipalEllipsoid(const std::array<double, 9>& row_major, const Eigen::Vector3d& centre,
                             double metres_per_unit) {
  Ellipsoid e;
  e.centre = centre;
  e.finite = AllFinite(row_major);
  if (!e.finite) return e;
  const Eigen::Matrix3d a = FromRowMajor(row_major);
  const Eigen::Matrix3d s = 0.5 * (a + a.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(s);
  e.eigenvalues = solver.eigenvalues();  // ascending
  e.axes = solver.eigenvectors();
  if (e.axes.determinant() < 0.0) e.axes.col(2) = -e.axes.col(2);  // a rotation, not a reflection
  e.orientation = Eigen::Quaterniond(e.axes).normalized();
  e.size = e.eigenvalues.cwiseAbs() * metres_per_unit;
  e.definite = e.eigenvalues.minCoeff() > 0.0;
  return e;
}

Ellipse2d TopViewEllipse(const std::array<double, 9>& row_major, double metres_per_unit) {
  Ellipse2d e;
  if (!AllFinite(row_major)) return e;
  const double xx = row_major[0], yy = row_major[4];
  const double xy = 0.5 * (row_major[1] + row_major[3]);
  // Closed form of the symmetric 2x2 eigenproblem: mean +- radius.
  const double mean = 0.5 * (xx + yy);
  const double radius = std::hypot(0.5 * (xx - yy), xy);
  e.major_value = mean + radius;
  e.minor_value = mean - radius;
  double angle = 0.5 * std::atan2(2.0 * xy, xx - yy);  // direction of the larger eigenvalue
  if (angle <= -M_PI / 2) angle += M_PI;
  e.angle_rad = angle;
  e.major = std::abs(e.major_value) * metres_per_unit / 2.0;
  e.minor = std::abs(e.minor_value) * metres_per_unit / 2.0;
  return e;
}

Rgba ColourByActivation(double p, double p_low, double p_high, double alpha) {
  if (!std::isfinite(p)) return Rgba{0.5, 0.5, 0.5, alpha};
  const double span = p_high - p_low;
  const double t =
      span > 0.0 ? std::clamp((p - p_low) / span, 0.0, 1.0) : (p >= p_high ? 1.0 : 0.0);
  // Relaxed blue (0.2, 0.5, 1.0) to stiff red (1.0, 0.2, 0.1).
  return Rgba{0.2 + 0.8 * t, 0.5 - 0.3 * t, 1.0 - 0.9 * t, alpha};
}

}  // namespace tonus::viz
