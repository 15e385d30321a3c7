#pragma once
// Forward model of what a Myo armband's IMU reports for a given arm configuration. The replay
// synthesiser uses it to make recordings; the posture estimator inverts it (sensor-to-segment
// calibration). One convention for both, stated here:
//
//   q_band = Rz(heading) * R_k(q) * Rz(pi/2) * Rx(roll)
//
// - R_k: orientation of the segment's body frame: the upper arm is DH frame 3 (it turns with the
//   humeral rotation q3), the forearm is DH frame 5 (it turns with the forearm twist q5). In both
//   frames the segment axis, pointing distally (shoulder->elbow, elbow->wrist), is +y.
// - Rz(pi/2) * Rx(roll): the mounting. The armband's x axis lies along the segment pointing
//   distally (as the Myo is worn, LED towards the hand), turned by `roll` about that axis.
// - Rz(heading): the armband's own world frame is gravity aligned (z up, from its accelerometer)
//   but its heading about z is arbitrary and drifts; it differs between the two armbands.

#include <Eigen/Geometry>

#include "arm/kinematics.hpp"

namespace tonus::arm {

enum class Segment { kUpperArm = 0, kForearm = 1 };

struct ArmbandMounting {
  double heading = 0.0;  // [rad] heading of the armband's world frame about base z
  double roll = 0.0;     // [rad] turn of the armband about the segment axis
};

// DH frame whose rotation is the segment's body frame (3 upper arm, 5 forearm).
int SegmentFrame(Segment segment);

// Rotation from the segment body frame to the armband's sensor frame (the mounting part).
Eigen::Quaterniond MountingRotation(double roll);

// What the armband reports for this configuration (unit quaternion, sensor -> armband world).
Eigen::Quaterniond ArmbandOrientation(const ArmFrames& frames, Segment segment,
                                      const ArmbandMounting& mounting);

}  // namespace tonus::arm
