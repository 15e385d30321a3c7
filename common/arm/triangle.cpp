#include "arm/triangle.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace tonus::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;

double SafeAcos(double x) { return std::acos(std::clamp(x, -1.0, 1.0)); }

Eigen::Matrix3d RotX(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

// Any unit vector normal to `r` (used when nothing better is known).
Eigen::Vector3d AnyNormal(const Eigen::Vector3d& r) {
  const Eigen::Vector3d seed = std::abs(r.z()) < 0.9 ? Eigen::Vector3d::UnitZ()
                                                     : Eigen::Vector3d::UnitY();
  return (seed - seed.dot(r) * r).normalized();
}

}  // namespace

ArmTriangle TriangleFromDirections(const Eigen::Vector3d& r, const Eigen::Vector3d& f,
                                   const Eigen::Vector3d& previous_l,
                                   TriangleMappingStatus* status,
                                   const TriangleMappingOptions& options) {
  ArmTriangle triangle;
  triangle.r = r.normalized();
  const Eigen::Vector3d f_unit = f.normalized();
  // Angle between the segments at the elbow: pi when straight (f = r), 0 folded back. atan2
  // keeps full precision near a straight arm, where acos resolves only ~1e-8 rad.
  const Eigen::Vector3d normal = f_unit.cross(triangle.r);
  triangle.alpha = kPi - std::atan2(normal.norm(), triangle.r.dot(f_unit));
  if (normal.norm() >= options.min_plane_sine) {
    triangle.l = normal.normalized();
    if (status) status->plane_held = false;
  } else {
    // Straight (or fully folded) arm: the plane is undefined; keep the previous one.
    Eigen::Vector3d held = previous_l - previous_l.dot(triangle.r) * triangle.r;
    triangle.l = held.norm() > 1e-6 ? held.normalized() : AnyNormal(triangle.r);
    if (status) status->plane_held = true;
  }
  return triangle;
}

void TriangleToJoints(const ArmTriangle& triangle, double q1_hold, JointVector* q,
                      TriangleMappingStatus* status, const TriangleMappingOptions& options) {
  const Eigen::Vector3d& r = triangle.r;
  // Eq. 3.13: longitude of r about x_0 (joint 1's axis).
  const double radius = std::hypot(r.y(), r.z());
  double q1 = q1_hold;
  const bool held = radius < options.min_longitude_radius;
  if (!held) {
    q1 = SafeAcos(-r.y() / radius);
    if (-r.z() < 0.0) q1 = 2.0 * kPi - q1;
  }
  if (status) status->longitude_held = held;
  // Eq. 3.14: latitude in frame 1.
  const Eigen::Vector3d r1 = RotX(q1).transpose() * r;
  const double planar = std::hypot(r1.x(), r1.y());
  const double q2 = planar > 0.0 ? -SafeAcos(r1.x() / planar) : 0.0;
  // Eqs. 3.15-3.19: plane orientation about r, from frame 2's x axis to l.
  const Eigen::Vector3d x2 =
      RotX(q1) * Eigen::Vector3d(-std::sin(-q2), -std::cos(-q2), 0.0);
  const Eigen::Vector3d y2 = r.cross(x2);
  double delta3 = SafeAcos(x2.dot(triangle.l));
  if (y2.dot(triangle.l) < 0.0) delta3 = -delta3;
  (*q)[0] = q1;
  (*q)[1] = q2;
  (*q)[2] = kPi / 2.0 + delta3;
  (*q)[3] = triangle.alpha - kPi;
}

ArmTriangle TriangleFromFrames(const ArmFrames& frames, const Eigen::Vector3d& previous_l,
                               TriangleMappingStatus* status) {
  return TriangleFromDirections(frames.elbow() - frames.origin[0],
                                frames.wrist() - frames.elbow(), previous_l, status);
}

}  // namespace tonus::arm
