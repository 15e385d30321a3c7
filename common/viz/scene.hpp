#pragma once
// What tonus-viz draws, computed from plain numbers (no DDS, no JSON): the arm skeleton from the
// joint angles through the forward kinematics (spec §2.1), and ellipsoids from 3x3 matrices
// (endpoint stiffness K_C in N/m, robot damping D_d in N s/m), all in the base frame (shoulder
// centre, z up, x right, y forward), metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "arm/arm_parameters.hpp"

namespace tonus::viz {

// Shoulder centre (the base origin), elbow (frame 3), wrist centre (frame 5), palm centre
// (frame 7), metres, base frame.
struct Skeleton {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();
};
Skeleton ArmSkeleton(const arm::ArmParameters& arm, const std::array<double, 7>& q);

// Principal axes of the symmetric part S = (A + A^T)/2 of a row-major 3x3 matrix.
//  - axes: columns are unit eigenvectors, right-handed (det +1), eigenvalues ascending;
//  - orientation: the rotation whose columns are `axes` (maps the ellipsoid's own x, y, z onto
//    them), as Foxglove's pose quaternion wants;
//  - size: full lengths (diameters) along the axes = |eigenvalue| * metres_per_unit, m;
//  - definite: every eigenvalue > 0 (a non-conservative or indefinite K gives false; the
//    ellipsoid is drawn with |eigenvalues| then).
struct Ellipsoid {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // units of the matrix
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // m
  bool finite = false;                             // every entry of the matrix finite
  bool definite = false;
};
Ellipsoid PrincipalEllipsoid(const std::array<double, 9>& row_major, const Eigen::Vector3d& centre,
                             double metres_per_unit);

// The same in the horizontal plane (top view): principal axes of the symmetric xy block,
// semi-axes |eigenvalue| * metres_per_unit / 2 (m), angle of the major axis from +x towards +y
// (rad, in (-pi/2, pi/2]).
struct Ellipse2d {
  double major = 0.0, minor = 0.0;              // semi-axes, m
  double major_value = 0.0, minor_value = 0.0;  // eigenvalues of the xy block, units of A
  double angle_rad = 0.0;
};
Ellipse2d TopViewEllipse(const std::array<double, 9>& row_major, double metres_per_unit);

// RGBA in 0..1: a linear blend from `relaxed` (p <= p_low) to `stiff` (p >= p_high) by the
// co-activation index p. A non-finite p gives grey.
struct Rgba {
  double r = 0, g = 0, b = 0, a = 1;
};
Rgba ColourByActivation(double p, double p_low, double p_high, double alpha);

}  // namespace tonus::viz
