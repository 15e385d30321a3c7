#pragma once
// PostureEstimator: the arm's joint configuration q1..q7 from the two armbands' quaternions and
// the robot's end-effector orientation (spec §2.4, thesis §3.4). Chain per sample:
//
//   armband quaternions --(calibration: heading, roll)--> segment frames R_3, R_5 (base frame)
//   r = R_3 y, f = R_5 y --TriangleFromDirections--> (r, l, alpha) --TriangleToJoints--> q1..q4
//   twist of R_5 about the forearm relative to FK frame 4 --> q5
//   robot EE orientation * handle_to_palm = frame 7 --two-axis fit given R_5--> q6, q7
//
// Pure: no DDS, no allocation in Estimate(). Not thread safe (one worker owns it).

#include <string>
#include <vector>

#include "arm/arm_parameters.hpp"
#include "arm/kinematics.hpp"
#include "posture/calibration.hpp"
#include "posture/config.hpp"
#include "posture/types.hpp"

namespace tonus::posture {

struct CalibrationSummary {
  ArmbandCalibration upper;                // upper-arm armband
  ArmbandCalibration forearm;              // forearm armband
  bool handle_to_palm_calibrated = false;  // robot poses were given and used
  Eigen::Quaterniond handle_to_palm_rotation = Eigen::Quaterniond::Identity();  // palm in EE
  Eigen::Vector3d handle_to_palm_translation = Eigen::Vector3d::Zero();         // m, EE frame
  double robot_spread_rad = 0.0;  // rad, largest angle of a robot orientation from their average
  bool applied = false;           // false: a residual exceeded max_calibration_residual_rad, the
                         // estimator keeps its previous calibration (or stays uncalibrated)
  std::string message;  // what was done, with the residuals (degrees)
};

class PostureEstimator {
 public:
  // Throws std::runtime_error when the arm parameters or the config are not valid.
  PostureEstimator(const arm::ArmParameters& arm, const PostureConfig& config);

  // Sensor-to-segment calibration with the arm held at config.reference_posture: averages each
  // armband's samples (eigenvector method) and fits its heading and roll. With robot poses
  // (hand on the handle, wrist at the reference q6, q7) it also calibrates handle_to_palm.
  // Throws std::runtime_error on an empty list or a non-finite / non-unit quaternion (setup
  // error, the message names the sample). Applies the result only when both residuals are
  // within max_calibration_residual_rad; resets the estimator's history when it applies.
  CalibrationSummary Calibrate(const std::vector<ArmbandSample>& upper,
                               const std::vector<ArmbandSample>& forearm,
                               const std::vector<RobotPose>* robot = nullptr);

  // Installs a calibration obtained elsewhere (e.g. loaded from a file) and resets the history.
  void SetCalibration(const ArmbandCalibration& upper, const ArmbandCalibration& forearm);
  void SetHandleToPalm(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation_m);

  // One sample. `now_ns` is the time the ages are measured against (same clock as the stamps);
  // `robot` may be null (no robot state: wrist held at the reference posture, flagged).
  PostureResult Estimate(int64_t now_ns, const ArmbandSample& upper, const ArmbandSample& forearm,
                         const RobotPose* robot);

  // Forgets the history (held q1, last valid estimate); keeps the calibration.
  void ResetHistory();

  bool calibrated() const { return calibrated_; }
  const ArmbandCalibration& upper_calibration() const { return upper_; }
  const ArmbandCalibration& forearm_calibration() const { return forearm_; }
  const PostureConfig& config() const { return config_; }
  const arm::ArmParameters& arm() const { return arm_; }

 private:
  // The reference posture's numbers, the output before the first valid estimate.
  void FillReference(PostureResult* result) const;

  arm::ArmParameters arm_;
  PostureConfig config_;
  arm::ArmFrames reference_frames_;
  bool calibrated_ = false;
  ArmbandCalibration upper_;
  ArmbandCalibration forearm_;
  Eigen::Matrix3d handle_to_palm_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d robot_to_arm_ = Eigen::Matrix3d::Identity();
  // History, updated by valid estimates only.
  double held_q1_ = 0.0;      // rad, q1 used when the longitude is undefined
  double previous_q6_ = 0.0;  // rad, start of the wrist fit when it is degenerate
  Eigen::Vector3d previous_l_ = -Eigen::Vector3d::UnitZ();
  PostureResult last_valid_;
  arm::ArmFrames frames_;  // workspace
};

}  // namespace tonus::posture
