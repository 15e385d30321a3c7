#pragma once
// The human arm triangle (thesis §3.4, spec §2.4): shoulder, elbow and wrist span a triangle
// described by the upper-arm direction r, the elbow angle alpha and the plane normal l; it maps
// one to one to q1..q4 (eqs. 3.13-3.19), read with frame 0 = the base frame and
// l = f x r / |f x r| (f = unit forearm direction). With that reading the forward kinematics of
// the result puts the elbow at l_u r and the wrist at l_u r + l_l f exactly.

#include <Eigen/Core>

#include "arm/kinematics.hpp"

namespace tonus::arm {

struct ArmTriangle {
  Eigen::Vector3d r = Eigen::Vector3d::UnitX();   // unit upper-arm direction (base frame)
  Eigen::Vector3d l = -Eigen::Vector3d::UnitZ();  // unit normal of the arm plane
  double alpha = 0.0;                              // elbow angle [rad], pi when straight
};

// Singular cases of the mapping, reported so callers can flag the posture.
struct TriangleMappingStatus {
  bool longitude_held = false;  // r along joint 1's axis (+-x): q1 undefined, held, q3 absorbs
  bool plane_held = false;      // arm straight (alpha ~ pi): l undefined, previous l used
};

// Tolerances of the singular cases.
struct TriangleMappingOptions {
  double min_longitude_radius = 1e-9;  // sqrt(r_y^2 + r_z^2) below this: q1 held [unit vector]
  double min_plane_sine = 1e-9;        // |f x r| below this: l held [unit vector]
};

// Triangle of two unit segment directions (upper arm r, forearm f). `previous_l` is used when the
// arm is straight (it is projected onto the plane normal to r; any normal if that degenerates).
ArmTriangle TriangleFromDirections(const Eigen::Vector3d& r, const Eigen::Vector3d& f,
                                   const Eigen::Vector3d& previous_l,
                                   TriangleMappingStatus* status,
                                   const TriangleMappingOptions& options = {});

// q1..q4 from the triangle (eqs. 3.13-3.19). `q1_hold` [rad] is used when r lies along joint 1's
// axis (typically the previous q1; the thesis' q_init has q1 = pi/2 there). Output entries 0..3
// of `q` are written, 4..6 are left alone. Finite for every finite input.
void TriangleToJoints(const ArmTriangle& triangle, double q1_hold, JointVector* q,
                      TriangleMappingStatus* status, const TriangleMappingOptions& options = {});

// The triangle of a configuration (forward direction), from its frames.
ArmTriangle TriangleFromFrames(const ArmFrames& frames, const Eigen::Vector3d& previous_l,
                               TriangleMappingStatus* status);

}  // namespace tonus::arm
