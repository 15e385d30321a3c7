#pragma once
// Sensor-to-segment calibration of one Myo armband (spec §2.4), inverting the forward model of
// arm/armband_model.hpp:
//
//   q_band = Rz(heading) * R_k(q) * Rz(pi/2) * Rx(roll)     (k = 3 upper arm, 5 forearm)
//
// Assumptions: the armband's world frame is gravity aligned (z up, from its accelerometer) and
// only its heading about z is unknown; the sensor x axis lies along the segment, distally. With
// the arm held at a known reference posture, R_k is known from the forward kinematics, and the
// two unknowns (heading, roll) are fitted to the measured orientation (3 DOF): one DOF is left
// over as the residual, the tilt of the sensor x axis out of the segment's inclination, which
// the model does not have. See docs/posture.md for what one posture cannot determine.

#include <Eigen/Geometry>
#include <cstddef>

#include "arm/armband_model.hpp"
#include "arm/kinematics.hpp"

namespace tonus::posture {

struct ArmbandCalibration {
  double heading = 0.0;         // rad, heading of the armband's world frame about base z
  double roll = 0.0;            // rad, turn of the armband about the segment axis
  double residual_rad = 0.0;    // rad, angle between the (averaged) measured orientation and
                                // the fitted model's at the reference posture
  double spread_rad = 0.0;      // rad, largest angle of a calibration sample from their average
  double rms_spread_rad = 0.0;  // rad, RMS of those angles
  std::size_t samples = 0;      // how many samples were averaged
};

// Fits heading and roll of one armband from its averaged orientation `measured` (unit quaternion,
// sensor -> armband world) recorded at the posture whose frames are `reference`.
ArmbandCalibration FitArmband(const arm::ArmFrames& reference, arm::Segment segment,
                              const Eigen::Quaterniond& measured);

// The segment body frame (rotation of DH frame 3 or 5 in the base frame) that the armband's
// reading implies: Rz(-heading) * q_band * (Rz(pi/2) Rx(roll))^-1. No allocation.
Eigen::Matrix3d SegmentRotation(const Eigen::Quaterniond& measured,
                                const ArmbandCalibration& calibration);

}  // namespace tonus::posture
