#include "posture/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "arm/armband_model.hpp"
#include "core/quaternion.hpp"
#include "arm/triangle.hpp"
#include "posture/rotation_fit.hpp"

namespace tonus::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

// Appends "; "-separated phrases to a fixed buffer (no allocation; truncates when full).
class ReasonWriter {
 public:
  explicit ReasonWriter(std::array<char, 256>* buffer) : buffer_(buffer) { (*buffer_)[0] = '\0'; }
  void Add(const char* format, ...) __attribute__((format(printf, 2, 3))) {
    if (length_ + 1 >= buffer_->size()) return;
    if (length_ > 0) Append("; ");
    va_list args;
    va_start(args, format);
    const int n =
        std::vsnprintf(buffer_->data() + length_, buffer_->size() - length_, format, args);
    va_end(args);
    if (n > 0) length_ = std::min(buffer_->size() - 1, length_ + static_cast<std::size_t>(n));
  }

 private:
  void Append(const char* text) {
    const int n = std::snprintf(buffer_->data() + length_, buffer_->size() - length_, "%s", text);
    if (n > 0) length_ = std::min(buffer_->size() - 1, length_ + static_cast<std::size_t>(n));
  }
  std::array<char, 256>* buffer_;
  std::size_t length_ = 0;
};

bool AllFinite(const std::array<double, 4>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}

double Norm(const std::array<double, 4>& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
}

bool Stale(int64_t now_ns, int64_t stamp_ns, int64_t max_age_ns) {
  // Both directions: a stamp far in the future is a clock jump, not a fresh sample.
  const int64_t age = now_ns - stamp_ns;
  return age > max_age_ns || age < -max_age_ns;
}

double AgeSeconds(int64_t now_ns, int64_t stamp_ns) {
  return static_cast<double>(now_ns - stamp_ns) * 1e-9;
}

// Checks one armband sample: appends flags and reasons. `stale_flag` names the armband's bit.
void CheckArmband(const char* name, int64_t now_ns, const ArmbandSample& sample,
                  const PostureConfig& config, uint32_t stale_flag, uint32_t* flags,
                  ReasonWriter* reason) {
  if (!AllFinite(sample.orientation)) {
    *flags |= kNotFinite;
    reason->Add("%s quaternion not finite", name);
  } else {
    const double norm = Norm(sample.orientation);
    if (!core::IsUnitQuaternionNorm(norm)) {
      *flags |= kNonUnitQuaternion;
      reason->Add("%s quaternion |q| = %.6g not within %.3g of 1", name, norm,
                  core::kUnitQuaternionTolerance);
    }
  }
  if (Stale(now_ns, sample.stamp_ns, config.max_imu_age_ns)) {
    *flags |= stale_flag;
    reason->Add("%s sample stale: age %.3f s, limit %.3f s", name,
                AgeSeconds(now_ns, sample.stamp_ns),
                static_cast<double>(config.max_imu_age_ns) * 1e-9);
  }
}

void ThrowIfBad(const char* name, const std::vector<ArmbandSample>& samples, double tolerance) {
  if (samples.empty())
    throw std::runtime_error(std::string("posture calibration: no ") + name + " samples");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& o = samples[i].orientation;
    const double norm = Norm(o);
    if (!AllFinite(o) || std::abs(norm - 1.0) > tolerance) {
      std::ostringstream s;
      s << "posture calibration: " << name << " sample " << i << " (stamp " << samples[i].stamp_ns
        << " ns) quaternion (x, y, z, w) = (" << o[0] << ", " << o[1] << ", " << o[2] << ", "
        << o[3] << "), |q| = " << norm << ": expected finite and unit within " << tolerance;
      throw std::runtime_error(s.str());
    }
  }
}

QuaternionAverage AverageSamples(const std::vector<ArmbandSample>& samples) {
  // Calibration only (not per sample): a temporary list is fine here.
  std::vector<Eigen::Quaterniond> q;
  q.reserve(samples.size());
  for (const auto& s : samples) q.push_back(FromXyzw(s.orientation));
  return AverageQuaternions(q.data(), q.size());
}

}  // namespace

const char* FlagName(uint32_t bit) {
  switch (bit) {
    case kStaleUpperImu:
      return "stale_upper_imu";
    case kStaleForearmImu:
      return "stale_forearm_imu";
    case kNonUnitQuaternion:
      return "non_unit_quaternion";
    case kNotFinite:
      return "not_finite";
    case kWristAtReference:
      return "wrist_at_reference";
    case kNotCalibrated:
      return "not_calibrated";
    case kShoulderSingular:
      return "shoulder_singular";
    case kElbowStraight:
      return "elbow_straight";
    case kStaleRobotState:
      return "stale_robot_state";
    case kWristResidualHigh:
      return "wrist_residual_high";
    case kRobotPoseInvalid:
      return "robot_pose_invalid";
    default:
      return "unknown";
  }
}

std::string_view PostureResult::Reason() const {
  std::size_t n = 0;
  while (n < reason.size() && reason[n] != '\0') ++n;
  return std::string_view(reason.data(), n);
}

PostureEstimator::PostureEstimator(const arm::ArmParameters& arm, const PostureConfig& config)
    : arm_(arm), config_(config) {
  std::string why;
  if (!arm_.IsValid(&why)) throw std::runtime_error("posture estimator: " + why);
  if (!config_.IsValid(&why)) throw std::runtime_error("posture estimator: " + why);
  arm::ForwardKinematics(arm_, config_.reference_posture, &reference_frames_);
  handle_to_palm_ = config_.handle_to_palm_rotation.normalized().toRotationMatrix();
  robot_to_arm_ = config_.robot_base_to_shoulder_rotation.normalized().toRotationMatrix();
  ResetHistory();
}

void PostureEstimator::FillReference(PostureResult* result) const {
  const arm::ArmFrames& f = reference_frames_;
  result->q = config_.reference_posture;
  arm::TriangleMappingStatus status;
  const arm::ArmTriangle triangle = arm::TriangleFromFrames(f, f.rotation[3].col(2), &status);
  result->r = triangle.r;
  result->l = triangle.l;
  result->alpha = triangle.alpha;
  result->elbow = f.elbow();
  result->wrist = f.wrist();
  result->palm = f.palm();
  result->forearm_twist_residual_rad = 0.0;
  result->wrist_residual_rad = 0.0;
  result->palm_position_residual_m = 0.0;
}

void PostureEstimator::ResetHistory() {
  held_q1_ = config_.reference_posture[0];
  previous_q6_ = config_.reference_posture[5];
  previous_l_ = reference_frames_.rotation[3].col(2);  // l = z_3 (elbow flexion axis)
  last_valid_ = PostureResult();
  FillReference(&last_valid_);
}

void PostureEstimator::SetCalibration(const ArmbandCalibration& upper,
                                      const ArmbandCalibration& forearm) {
  if (!std::isfinite(upper.heading) || !std::isfinite(upper.roll) ||
      !std::isfinite(forearm.heading) || !std::isfinite(forearm.roll)) {
    std::ostringstream s;
    s << "posture calibration: heading/roll must be finite, got upper (" << upper.heading << ", "
      << upper.roll << ") forearm (" << forearm.heading << ", " << forearm.roll << ") rad";
    throw std::runtime_error(s.str());
  }
  upper_ = upper;
  forearm_ = forearm;
  calibrated_ = true;
  ResetHistory();
}

void PostureEstimator::SetHandleToPalm(const Eigen::Quaterniond& rotation,
                                       const Eigen::Vector3d& translation_m) {
  PostureConfig next = config_;
  next.handle_to_palm_rotation = rotation;
  next.handle_to_palm_translation = translation_m;
  std::string why;
  if (!next.IsValid(&why)) throw std::runtime_error("posture estimator: " + why);
  config_ = next;
  handle_to_palm_ = rotation.normalized().toRotationMatrix();
}

CalibrationSummary PostureEstimator::Calibrate(const std::vector<ArmbandSample>& upper,
                                               const std::vector<ArmbandSample>& forearm,
                                               const std::vector<RobotPose>* robot) {
  ThrowIfBad("upper-arm", upper, core::kUnitQuaternionTolerance);
  ThrowIfBad("forearm", forearm, core::kUnitQuaternionTolerance);
  CalibrationSummary summary;
  const QuaternionAverage upper_mean = AverageSamples(upper);
  const QuaternionAverage fore_mean = AverageSamples(forearm);
  summary.upper = FitArmband(reference_frames_, arm::Segment::kUpperArm, upper_mean.mean);
  summary.forearm = FitArmband(reference_frames_, arm::Segment::kForearm, fore_mean.mean);
  summary.upper.spread_rad = upper_mean.max_deviation_rad;
  summary.upper.rms_spread_rad = upper_mean.rms_deviation_rad;
  summary.upper.samples = upper.size();
  summary.forearm.spread_rad = fore_mean.max_deviation_rad;
  summary.forearm.rms_spread_rad = fore_mean.rms_deviation_rad;
  summary.forearm.samples = forearm.size();

  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "upper arm: heading " << summary.upper.heading * kRadToDeg << " deg, roll "
    << summary.upper.roll * kRadToDeg << " deg, residual " << summary.upper.residual_rad * kRadToDeg
    << " deg, spread " << summary.upper.spread_rad * kRadToDeg << " deg (" << upper.size()
    << " samples); forearm: heading " << summary.forearm.heading * kRadToDeg << " deg, roll "
    << summary.forearm.roll * kRadToDeg << " deg, residual "
    << summary.forearm.residual_rad * kRadToDeg << " deg, spread "
    << summary.forearm.spread_rad * kRadToDeg << " deg (" << forearm.size() << " samples)";

  if (robot != nullptr && !robot->empty()) {
    std::vector<Eigen::Quaterniond> orientations;
    orientations.reserve(robot->size());
    Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < robot->size(); ++i) {
      const RobotPose& pose = (*robot)[i];
      const double norm = Norm(pose.orientation);
      const Eigen::Vector3d p(pose.position[0], pose.position[1], pose.position[2]);
      if (!AllFinite(pose.orientation) || !p.allFinite() ||
          !core::IsUnitQuaternionNorm(norm)) {
        std::ostringstream e;
        e << "posture calibration: robot pose " << i << " (stamp " << pose.stamp_ns
          << " ns) not finite or quaternion |q| = " << norm << " not unit within "
          << core::kUnitQuaternionTolerance;
        throw std::runtime_error(e.str());
      }
      orientations.push_back(FromXyzw(pose.orientation));
      position_sum += p;
    }
    const QuaternionAverage ee_mean = AverageQuaternions(orientations.data(), orientations.size());
    const Eigen::Vector3d ee_position_robot = position_sum / static_cast<double>(robot->size());
    // Frame 7 at the reference = EE * handle_to_palm, so handle_to_palm = EE^-1 * frame 7.
    const Eigen::Matrix3d ee_arm = robot_to_arm_ * ee_mean.mean.toRotationMatrix();
    const Eigen::Vector3d ee_position_arm =
        robot_to_arm_ * ee_position_robot + config_.robot_base_to_shoulder_translation;
    summary.handle_to_palm_rotation =
        Eigen::Quaterniond(ee_arm.transpose() * reference_frames_.rotation[7]).normalized();
    summary.handle_to_palm_translation =
        ee_arm.transpose() * (reference_frames_.palm() - ee_position_arm);
    summary.robot_spread_rad = ee_mean.max_deviation_rad;
    summary.handle_to_palm_calibrated = true;
    s << "; handle_to_palm from " << robot->size() << " robot poses (spread "
      << summary.robot_spread_rad * kRadToDeg << " deg)";
  } else {
    summary.handle_to_palm_rotation = config_.handle_to_palm_rotation;
    summary.handle_to_palm_translation = config_.handle_to_palm_translation;
  }

  const double limit = config_.max_calibration_residual_rad;
  if (summary.upper.residual_rad > limit || summary.forearm.residual_rad > limit) {
    s << "; REJECTED: residual above max_calibration_residual_rad = " << limit * kRadToDeg
      << " deg (armband tilted on the segment, or the arm not at the reference posture)";
    summary.applied = false;
  } else {
    upper_ = summary.upper;
    forearm_ = summary.forearm;
    calibrated_ = true;
    if (summary.handle_to_palm_calibrated)
      SetHandleToPalm(summary.handle_to_palm_rotation, summary.handle_to_palm_translation);
    ResetHistory();
    summary.applied = true;
  }
  summary.message = s.str();
  return summary;
}

PostureResult PostureEstimator::Estimate(int64_t now_ns, const ArmbandSample& upper,
                                         const ArmbandSample& forearm, const RobotPose* robot) {
  PostureResult result;
  ReasonWriter reason(&result.reason);
  uint32_t flags = 0;
  result.source_stamp_ns = upper.stamp_ns;
  result.stamp_ns = std::max(upper.stamp_ns, forearm.stamp_ns);

  // 1. Inputs. Any invalidating reason: return the last valid numbers with valid = false.
  if (!calibrated_) {
    flags |= kNotCalibrated;
    reason.Add("not calibrated");
  }
  CheckArmband("upper-arm", now_ns, upper, config_, kStaleUpperImu, &flags, &reason);
  CheckArmband("forearm", now_ns, forearm, config_, kStaleForearmImu, &flags, &reason);
  auto invalid = [&](uint32_t why) {
    const int64_t stamp = result.stamp_ns, source = result.source_stamp_ns;
    const auto text = result.reason;
    result = last_valid_;
    result.stamp_ns = stamp;
    result.source_stamp_ns = source;
    result.reason = text;
    result.flags = why;
    result.valid = false;
    return result;
  };
  if (flags & kInvalidatingFlags) return invalid(flags);

  // 2. Segment frames in the base frame, from the calibrated armband model.
  const Eigen::Matrix3d r3 = SegmentRotation(FromXyzw(upper.orientation).normalized(), upper_);
  const Eigen::Matrix3d r5 = SegmentRotation(FromXyzw(forearm.orientation).normalized(), forearm_);
  const Eigen::Vector3d r_dir = r3.col(1);  // segment axis, distal, is y of frames 3 and 5
  const Eigen::Vector3d f_dir = r5.col(1);

  // 3. Triangle and q1..q4.
  arm::TriangleMappingOptions options;
  options.min_longitude_radius = config_.longitude_min_radius;
  options.min_plane_sine = config_.straight_arm_min_sine;
  // Held plane normal of a straight arm: the upper-arm armband's own twist (l = z_3 of the
  // measured segment frame) or the previous estimate.
  const Eigen::Vector3d held_l =
      config_.straight_arm_plane_from_upper_twist ? Eigen::Vector3d(r3.col(2)) : previous_l_;
  arm::TriangleMappingStatus status;
  arm::ArmTriangle triangle = arm::TriangleFromDirections(r_dir, f_dir, held_l, &status, options);
  // alpha by atan2: the library's acos(r . f) resolves only ~1.5e-8 rad near a straight arm
  // (wrist off by ~4e-9 m there); atan2 is exact to round-off at every angle.
  triangle.alpha = kPi - std::atan2(f_dir.cross(r_dir).norm(), f_dir.dot(r_dir));
  const bool plane_held = status.plane_held;
  arm::JointVector q = config_.reference_posture;
  arm::TriangleToJoints(triangle, held_q1_, &q, &status, options);
  if (status.longitude_held) {
    flags |= kShoulderSingular;
    reason.Add("shoulder singular: upper arm along joint 1's axis, q1 held at %.4f rad", q[0]);
  } else if (std::hypot(triangle.r.y(), triangle.r.z()) < config_.shoulder_near_singular_radius) {
    flags |= kShoulderSingular;
    reason.Add("shoulder near singular: upper arm %.1f deg from joint 1's axis, q1/q3 ill-defined",
               std::asin(std::hypot(triangle.r.y(), triangle.r.z())) * kRadToDeg);
  }
  if (plane_held) {
    flags |= kElbowStraight;
    reason.Add("elbow straight: arm plane from %s",
               config_.straight_arm_plane_from_upper_twist ? "upper-arm twist" : "previous l");
  }

  // 4. q5: frame 5 = frame 4 * Rz(q5) * Rx(pi/2) (DH row 5); the best z turn matching the
  //    measured forearm frame (max trace; exact when the model holds).
  arm::ForwardKinematics(arm_, q, &frames_);
  const Eigen::Matrix3d rx_half_pi_t =
      Eigen::AngleAxisd(-kPi / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d twist = frames_.rotation[4].transpose() * r5 * rx_half_pi_t;
  q[4] = WrapAngle(std::atan2(twist(1, 0) - twist(0, 1), twist(0, 0) + twist(1, 1)));
  result.forearm_twist_residual_rad = RotationAngle(
      Eigen::AngleAxisd(q[4], Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose() * twist);

  // 5. q6, q7 from the robot, else held at the reference posture.
  bool wrist_from_robot = false;
  Eigen::Matrix3d palm_target = Eigen::Matrix3d::Identity();
  Eigen::Vector3d palm_from_robot = Eigen::Vector3d::Zero();
  if (robot == nullptr) {
    flags |= kWristAtReference;
    reason.Add("no robot state: wrist held at the reference posture");
  } else {
    const Eigen::Vector3d p(robot->position[0], robot->position[1], robot->position[2]);
    const double norm = Norm(robot->orientation);
    if (!AllFinite(robot->orientation) || !p.allFinite() ||
        !core::IsUnitQuaternionNorm(norm)) {
      flags |= kRobotPoseInvalid | kWristAtReference;
      reason.Add("robot pose not finite or |q| = %.6g not unit: wrist held at the reference", norm);
    } else if (Stale(now_ns, robot->stamp_ns, config_.max_robot_age_ns)) {
      flags |= kStaleRobotState | kWristAtReference;
      reason.Add("robot pose stale: age %.3f s, limit %.3f s: wrist held at the reference",
                 AgeSeconds(now_ns, robot->stamp_ns),
                 static_cast<double>(config_.max_robot_age_ns) * 1e-9);
    } else {
      const Eigen::Matrix3d ee =
          robot_to_arm_ * FromXyzw(robot->orientation).normalized().toRotationMatrix();
      palm_target = ee * handle_to_palm_;
      palm_from_robot = robot_to_arm_ * p + config_.robot_base_to_shoulder_translation +
                        ee * config_.handle_to_palm_translation;
      wrist_from_robot = true;
      result.stamp_ns = std::max(result.stamp_ns, robot->stamp_ns);
    }
  }
  arm::ForwardKinematics(arm_, q, &frames_);  // frame 5 with the estimated q5
  if (wrist_from_robot) {
    // Frame 7 = frame 5 * Rz(q6) Rx(-pi/2) * Rz(q7) Tx(l_h) Rx(pi) (DH rows 6, 7); Rx(pi) is
    // its own inverse.
    const Eigen::Matrix3d rx_pi = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    const Eigen::Matrix3d d = frames_.rotation[5].transpose() * palm_target * rx_pi;
    const TwoAxisFit fit =
        FitTwoAxisRotation(Eigen::Vector3d::UnitZ(), rx_half_pi_t, Eigen::Vector3d::UnitZ(), d,
                           /*global_search=*/false, previous_q6_);
    q[5] = fit.theta_a;
    q[6] = fit.theta_b;
    result.wrist_residual_rad = fit.residual_rad;
    if (fit.residual_rad > config_.max_wrist_residual_rad) {
      flags |= kWristResidualHigh;
      reason.Add("wrist IK residual %.1f deg above %.1f deg", fit.residual_rad * kRadToDeg,
                 config_.max_wrist_residual_rad * kRadToDeg);
    }
  }
  arm::ForwardKinematics(arm_, q, &frames_);
  if (wrist_from_robot) result.palm_position_residual_m = (frames_.palm() - palm_from_robot).norm();

  result.q = q;
  result.r = triangle.r;
  result.l = triangle.l;
  result.alpha = triangle.alpha;
  result.elbow = frames_.elbow();
  result.wrist = frames_.wrist();
  result.palm = frames_.palm();
  if (!(q.allFinite() && result.r.allFinite() && result.l.allFinite() &&
        std::isfinite(result.alpha) && result.palm.allFinite())) {
    reason.Add("result not finite");
    return invalid(flags | kNotFinite);
  }
  result.flags = flags;
  result.valid = true;
  if (flags == 0) reason.Add("ok");
  held_q1_ = q[0];
  previous_q6_ = q[5];
  previous_l_ = triangle.l;
  last_valid_ = result;
  return result;
}

}  // namespace tonus::posture
