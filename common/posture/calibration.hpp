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
#include <string>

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

// ---- Checks of what the calibration assumes (issue 13; docs/posture.md "Checking the
// calibration"). At q_init both segments are horizontal, so the q_init hold alone cannot see:
//  - a band worn the other way round (sensor x towards the proximal joint): heading + pi and
//    another roll reproduce the same reading exactly (residual 0), and every elevation is then
//    mirrored (elbow off by up to 2 l_u);
//  - a band whose x axis is off the segment axis within the horizontal plane (absorbed by heading);
//  - a tilt of the armband's world frame (its fusion's "up" not quite up), partly absorbed too.
// Two observations resolve them: the accelerometer during the hold (tilt), and a second, known
// reference posture in which the segments are NOT horizontal (reversal, off-axis).

// Angle [rad] between the up direction the orientation claims in the sensor frame (q^-1 z) and
// the one the accelerometer measures at rest (specific force = +g up, sensor frame, any unit):
// the tilt of the armband's world frame. NaN when accel is zero or not finite.
double GravityTiltRad(const Eigen::Quaterniond& measured, const Eigen::Vector3d& accel_sensor);

// Angle [rad] between the segment's distal axis (base frame) that `calibration` infers from the
// reading `measured` and the true one at the known posture `check` (forward kinematics): ~0 for
// a good calibration, twice the segment's inclination at `check` for a reversed band (its
// elevation is mirrored), of the order of the offset for a band off the segment axis.
double SegmentAxisErrorRad(const arm::ArmFrames& check, arm::Segment segment,
                           const Eigen::Quaterniond& measured,
                           const ArmbandCalibration& calibration);

struct CalibrationCheckOptions {
  double max_gravity_tilt_rad = 0.035;  // rad (2 deg): the Myo's fusion holds up within ~1 deg
  double max_axis_error_rad = 0.052;    // rad (3 deg): 10x the synthesiser's 0.3 deg noise; a
                                        // band 5 deg off the axis (wrist error 79 mm) is refused
  // The second posture must incline each segment by at least this from the horizontal, or it
  // cannot show a reversal (the error of a reversed band is ~2x the inclination).
  double min_check_inclination_rad = 0.52;  // rad (30 deg)
  bool IsValid(std::string* why) const;
};

struct CalibrationCheck {
  bool passed = false;
  double gravity_tilt_rad = 0.0;  // rad, GravityTiltRad at the hold (NaN when not observed)
  double axis_error_rad = 0.0;    // rad, SegmentAxisErrorRad at the check posture (NaN: none)
  std::string reason;             // empty when passed; else what failed, with values and bounds
};

// Checks one armband's calibration: the accelerometer's gravity during the hold at the reference
// posture (accel_at_reference: NaN vector = not observed) and, when check_posture is given, the
// reading there (measured_at_check). A check not observed is reported in `reason` as such and
// does not pass: what cannot be resolved is flagged, never assumed.
CalibrationCheck CheckArmbandCalibration(const ArmbandCalibration& calibration,
                                         arm::Segment segment,
                                         const Eigen::Quaterniond& measured_at_reference,
                                         const Eigen::Vector3d& accel_at_reference,
                                         const arm::ArmFrames* check_posture,
                                         const Eigen::Quaterniond& measured_at_check,
                                         const CalibrationCheckOptions& options = {});

}  // namespace tonus::posture
