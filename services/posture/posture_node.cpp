#include "services/posture/posture_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/quaternion.hpp"
#include "services/posture/live_pairing.hpp"

namespace tonus::posture_service {
namespace {

constexpr int64_t kWarnPeriodNs = 5'000'000'000;  // rate limit of per-sample warnings
// Live loop: a sample waiting this long (wall time) is released, and a stream that delivered
// nothing for as long is treated as absent until it delivers again.
constexpr int64_t kPendingWallLimitNs = 1'000'000'000;
// The same under --lossless (backpressure): the replay's streams can lag each other by seconds
// of wall time (one asynchronous sender for all writers); a recording without robot state then
// costs this once at the start.
constexpr int64_t kPendingWallLimitBackpressureNs = 5'000'000'000;
// Stamp of "no forearm sample yet": far in the past, so the estimator flags it stale, without
// overflowing |now - stamp|.
constexpr int64_t kNoSampleStampNs = std::numeric_limits<int64_t>::min() / 4;

// The library's bits are designed to be the message's (posture/types.hpp); checked here.
static_assert(uint32_t{posture::kStaleUpperImu} == uint32_t{msg::kPostureStaleUpperImu},
              "flag bit");
static_assert(uint32_t{posture::kStaleForearmImu} == uint32_t{msg::kPostureStaleForearmImu},
              "flag bit");
static_assert(uint32_t{posture::kNonUnitQuaternion} == uint32_t{msg::kPostureNonUnitQuaternion},
              "flag bit");
static_assert(uint32_t{posture::kNotFinite} == uint32_t{msg::kPostureNotFinite}, "flag bit");
static_assert(uint32_t{posture::kWristAtReference} == uint32_t{msg::kPostureWristAtReference},
              "flag bit");
static_assert(uint32_t{posture::kNotCalibrated} == uint32_t{msg::kPostureNotCalibrated},
              "flag bit");
static_assert(uint32_t{posture::kShoulderSingular} == uint32_t{msg::kPostureShoulderSingular},
              "flag bit");
static_assert(uint32_t{posture::kElbowStraight} == uint32_t{msg::kPostureElbowStraight},
              "flag bit");
static_assert(uint32_t{posture::kStaleRobotState} == uint32_t{msg::kPostureStaleRobotState},
              "flag bit");
static_assert(posture::kInvalidatingFlags == msg::kPostureInvalidating, "invalidating set");
static_assert((kMessageFlagMask & (posture::kWristResidualHigh | posture::kRobotPoseInvalid)) == 0,
              "bits 9, 10 are not message bits");

bool Fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

bool UnitQuaternion(const std::array<double, 4>& q, double tolerance) {
  double n2 = 0.0;
  for (double v : q) {
    if (!std::isfinite(v)) return false;
    n2 += v * v;
  }
  return std::abs(std::sqrt(n2) - 1.0) <= tolerance;
}

template <std::size_t N>
void Copy(const Eigen::Vector3d& v, std::array<double, N>* out) {
  for (std::size_t i = 0; i < 3; ++i) (*out)[i] = v[static_cast<int>(i)];
}

void Vector3(config::ConfigReader& r, const std::string& path, Eigen::Vector3d* v) {
  std::array<double, 3> a{(*v)[0], (*v)[1], (*v)[2]};
  if (r.Numbers(path, &a)) *v = Eigen::Vector3d(a[0], a[1], a[2]);
}

void Quaternion(config::ConfigReader& r, const std::string& path, Eigen::Quaterniond* q) {
  std::array<double, 4> a{q->x(), q->y(), q->z(), q->w()};  // (x, y, z, w) as every message
  if (r.Numbers(path, &a)) *q = Eigen::Quaterniond(a[3], a[0], a[1], a[2]);
}

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// Inclination [rad] of a segment's distal axis (+y of its frame) from the horizontal.
double Inclination(const arm::ArmFrames& frames, arm::Segment segment) {
  return std::asin(std::min(1.0, std::abs(frames.rotation[arm::SegmentFrame(segment)](2, 1))));
}

bool CheckIsValid(const CheckConfig& c, const arm::ArmParameters& arm, double hold_s,
                  std::ostringstream* s) {
  if (!c.posture.allFinite()) {
    *s << "calibration.check.posture must be 7 finite angles (rad)";
  } else if (!(std::isfinite(c.start_s) && c.start_s >= hold_s && c.end_s > c.start_s &&
               c.end_s <= 600.0)) {
    *s << "calibration.check.start_s / end_s = " << c.start_s << " / " << c.end_s
       << " s must satisfy calibration.hold_s = " << hold_s << " <= start_s < end_s <= 600";
  } else if (c.min_samples < 1) {
    *s << "calibration.check.min_samples = " << c.min_samples << " must be >= 1";
  } else if (!(c.max_axis_error_rad > 0.0 && c.max_axis_error_rad < 0.5)) {
    *s << "calibration.check.max_axis_error_rad = " << c.max_axis_error_rad
       << " must be in (0, 0.5)";
  } else if (!(c.min_inclination_rad > 0.0 && c.min_inclination_rad <= 1.5708)) {
    *s << "calibration.check.min_inclination_rad = " << c.min_inclination_rad
       << " must be in (0, pi/2]";
  } else if (!(c.max_spread_rad > 0.0 && c.max_spread_rad < 1.0)) {
    *s << "calibration.check.max_spread_rad = " << c.max_spread_rad << " must be in (0, 1)";
  } else {
    // A posture that leaves a segment near horizontal cannot show a reversal (the error of a
    // reversed band is twice the inclination): refused here rather than passing vacuously.
    arm::ArmFrames frames;
    arm::ForwardKinematics(arm, c.posture, &frames);
    for (arm::Segment seg : {arm::Segment::kUpperArm, arm::Segment::kForearm}) {
      const double inclination = Inclination(frames, seg);
      if (inclination < c.min_inclination_rad) {
        *s << "calibration.check.posture inclines the "
           << (seg == arm::Segment::kUpperArm ? "upper arm" : "forearm") << " by "
           << inclination * kRadToDeg
           << " deg, less than calibration.check.min_inclination_rad = " << c.min_inclination_rad
           << " rad: it could not show a reversed band";
        return false;
      }
    }
    return true;
  }
  return false;
}

}  // namespace

bool PostureNodeConfig::IsValid(std::string* why) const {
  if (!arm.IsValid(why)) return false;  // names arm.<field>
  if (!estimator.IsValid(why)) return false;
  std::ostringstream s;
  // Human segment lengths (arm::ArmParameters::IsHumanSized). That they are the calibration's:
  // the arm comes from the calibration file (services/posture/main.cpp, ApplyCalibrationArm).
  if (!arm.IsHumanSized(why)) return false;
  if (!std::isfinite(hold_s) || hold_s <= 0.0 || hold_s > 600.0)
    s << "calibration.hold_s = " << hold_s << " s must be in (0, 600]";
  else if (min_hold_samples < 1)
    s << "calibration.min_hold_samples = " << min_hold_samples << " must be >= 1";
  else if (!(max_gravity_tilt_rad > 0.0 && max_gravity_tilt_rad < 0.5))
    s << "calibration.max_gravity_tilt_rad = " << max_gravity_tilt_rad << " must be in (0, 0.5)";
  else if (check.mode == CheckMode::kWindow && !CheckIsValid(check, arm, hold_s, &s))
    ;  // s names the field
  else if (!std::isfinite(fixed_upper.heading) || !std::isfinite(fixed_upper.roll))
    s << "calibration.upper_arm.heading_rad / roll_rad = " << fixed_upper.heading << " / "
      << fixed_upper.roll << " must be finite";
  else if (!std::isfinite(fixed_forearm.heading) || !std::isfinite(fixed_forearm.roll))
    s << "calibration.forearm.heading_rad / roll_rad = " << fixed_forearm.heading << " / "
      << fixed_forearm.roll << " must be finite";
  else if (!std::isfinite(imu_rate_hz) || imu_rate_hz <= 0.0 || imu_rate_hz > 10000.0)
    s << "rates.imu_hz = " << imu_rate_hz << " Hz must be in (0, 10000]";
  else if (!std::isfinite(robot_rate_hz) || robot_rate_hz <= 0.0 || robot_rate_hz > 10000.0)
    s << "rates.robot_hz = " << robot_rate_hz << " Hz must be in (0, 10000]";
  else if (!std::isfinite(max_wait_s) || max_wait_s < 0.0 || max_wait_s > 1.2)
    // The queues hold 64 upper samples and 96 forearm samples (1.3 s, 1.9 s at 50 Hz).
    s << "pairing.max_wait_s = " << max_wait_s << " s must be in [0, 1.2]";
  else if (!(std::isfinite(live_max_robot_age_s) && live_max_robot_age_s > 0.0 &&
             live_max_robot_age_s <= 1.0))
    // The robot ring keeps 2 s at 1 kHz; older than 1 s is no pose of this moment anyway.
    s << "pairing.live_max_robot_age_s = " << live_max_robot_age_s << " s must be in (0, 1]";
  else
    return true;
  return Fail(why, s.str());
}

posture::PostureConfig EstimatorConfig(const PostureNodeConfig& config) {
  posture::PostureConfig c = config.estimator;
  if (config.mode == service::PairingMode::kLive)
    c.max_robot_age_ns = std::min(
        c.max_robot_age_ns, static_cast<int64_t>(std::llround(config.live_max_robot_age_s * 1e9)));
  return c;
}

msg::ArmPosture ToMessage(const posture::PostureResult& result, const msg::ImuSample& upper) {
  msg::ArmPosture m;
  m.stamp_ns = upper.stamp_ns;
  m.source_stamp_ns = upper.source_stamp_ns;
  for (std::size_t i = 0; i < 7; ++i) m.q[i] = result.q[static_cast<int>(i)];
  Copy(result.r, &m.r);
  Copy(result.l, &m.l);
  m.alpha = result.alpha;
  Copy(result.elbow, &m.elbow);
  Copy(result.wrist, &m.wrist);
  m.flags = result.flags & kMessageFlagMask;
  m.valid = result.valid;
  return m;
}

PostureNode::PostureNode(const PostureNodeConfig& config, dds::Transport& transport,
                         const dds::EndpointOptions& endpoint)
    : config_(config), transport_(transport), estimator_(config.arm, EstimatorConfig(config)) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument("posture: " + why);
  backpressure_ = endpoint.overflow == dds::Overflow::kBackpressure;
  hold_back_ = backpressure_ && !live();  // live mode never holds a stream back
  imu_sub_ = transport_.CreateSubscriber<msg::ImuSample>(endpoint);
  robot_sub_ = transport_.CreateSubscriber<msg::RobotState>(endpoint);
  publisher_ = transport_.CreatePublisher<msg::ArmPosture>(endpoint);
  if (config_.calibration_mode == CalibrationMode::kFixed) {
    estimator_.SetCalibration(config_.fixed_upper, config_.fixed_forearm);
    spdlog::info(
        "posture: fixed calibration: upper arm heading {:.4f} rad roll {:.4f} rad, "
        "forearm heading {:.4f} rad roll {:.4f} rad",
        config_.fixed_upper.heading, config_.fixed_upper.roll, config_.fixed_forearm.heading,
        config_.fixed_forearm.roll);
  } else {
    // Hold buffers sized once (2x the nominal rate for jitter); extra samples are dropped.
    const auto imu =
        static_cast<std::size_t>(std::ceil(config_.hold_s * config_.imu_rate_hz * 2)) + 16;
    upper_hold_.samples.reserve(imu);
    forearm_hold_.samples.reserve(imu);
    if (config_.check.mode == CheckMode::kWindow) {
      const auto check =
          static_cast<std::size_t>(
              std::ceil((config_.check.end_s - config_.check.start_s) * config_.imu_rate_hz * 2)) +
          16;
      upper_check_.samples.reserve(check);
      forearm_check_.samples.reserve(check);
    }
    robot_hold_.reserve(
        static_cast<std::size_t>(std::ceil(config_.hold_s * config_.robot_rate_hz * 1.2)) + 16);
    spdlog::info(
        "posture: hold calibration: the first {} s of each armband at the reference "
        "posture",
        config_.hold_s);
    if (config_.check.mode == CheckMode::kWindow)
      spdlog::info(
          "posture: calibration check: the check posture held {}..{} s after the hold's "
          "start; applied only when each segment's axis is within {:.2f} deg there",
          config_.check.start_s, config_.check.end_s, config_.check.max_axis_error_rad * kRadToDeg);
  }
}

void PostureNode::FeedHold(HoldWindow* w, const msg::ImuSample& s) {
  if (config_.calibration_mode != CalibrationMode::kHold || estimator_.calibrated()) return;
  if (!w->started) {
    w->started = true;
    w->complete = false;
    w->start_ns = s.stamp_ns;
  }
  // ceil: an integer offset d satisfies d >= hold_s * 1e9 exactly when d >= ceil(hold_s * 1e9).
  const int64_t end = w->start_ns + static_cast<int64_t>(std::ceil(config_.hold_s * 1e9));
  if (!AppendToWindow(w, end, s)) return;
  const Eigen::Vector3d accel(s.accel[0], s.accel[1], s.accel[2]);
  if (accel.allFinite() && accel.squaredNorm() > 0.0) {
    w->accel_sum += accel;
    ++w->accel_count;
  }
}

void PostureNode::FeedCheck(HoldWindow* w, const HoldWindow& hold, const msg::ImuSample& s) {
  if (config_.calibration_mode != CalibrationMode::kHold ||
      config_.check.mode != CheckMode::kWindow || estimator_.calibrated() || !hold.started)
    return;
  const int64_t begin =
      hold.start_ns + static_cast<int64_t>(std::llround(config_.check.start_s * 1e9));
  const int64_t end = hold.start_ns + static_cast<int64_t>(std::llround(config_.check.end_s * 1e9));
  if (!w->started) {
    w->started = true;
    w->complete = false;
    w->start_ns = begin;
  }
  AppendToWindow(w, end, s);
}

bool PostureNode::AppendToWindow(HoldWindow* w, int64_t end_ns, const msg::ImuSample& s) {
  if (w->complete || s.stamp_ns < w->start_ns) return false;
  if (s.stamp_ns >= end_ns) {
    w->complete = true;
    return false;
  }
  if (!UnitQuaternion(s.orientation, core::kUnitQuaternionTolerance) ||
      w->samples.size() >= w->samples.capacity()) {
    ++counters_.hold_samples_rejected;
    return false;
  }
  posture::ArmbandSample a;
  a.stamp_ns = s.stamp_ns;
  a.orientation = s.orientation;
  w->samples.push_back(a);
  return true;
}

namespace {
// Mean orientation of a still hold: component mean after aligning signs with the first sample
// (q ~ -q), normalised; for the spread of a hold (< a few degrees) it equals the eigenvector mean.
Eigen::Quaterniond MeanOrientation(const std::vector<posture::ArmbandSample>& samples) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  const auto& o0 = samples.front().orientation;
  const Eigen::Vector4d first(o0[0], o0[1], o0[2], o0[3]);
  for (const auto& s : samples) {
    const Eigen::Vector4d v(s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]);
    sum += v.dot(first) < 0.0 ? Eigen::Vector4d(-v) : v;
  }
  sum.normalize();
  return Eigen::Quaterniond(sum[3], sum[0], sum[1], sum[2]);
}
}  // namespace

std::string PostureNode::GravityCheck() const {
  std::ostringstream problems, unchecked;
  const struct {
    const char* name;
    const HoldWindow& w;
  } bands[] = {{"upper-arm", upper_hold_}, {"forearm", forearm_hold_}};
  for (const auto& b : bands) {
    if (b.w.accel_count == 0 || b.w.samples.empty()) {
      unchecked << (unchecked.tellp() > 0 ? ", " : "") << b.name;
      continue;
    }
    const double tilt =
        posture::GravityTiltRad(MeanOrientation(b.w.samples), b.w.accel_sum / b.w.accel_count);
    if (!(tilt <= config_.max_gravity_tilt_rad))
      problems << (problems.tellp() > 0 ? "; " : "") << b.name << " armband's world frame tilted "
               << tilt * 180.0 / 3.14159265358979323846
               << " deg from its accelerometer's gravity (calibration.max_gravity_tilt_rad = "
               << config_.max_gravity_tilt_rad << " rad)";
  }
  if (problems.tellp() > 0) return problems.str();
  if (unchecked.tellp() > 0)
    spdlog::warn(
        "posture: no accelerometer in the hold of the {} armband: world-frame tilt not "
        "checked",
        unchecked.str());
  return "";
}

void PostureNode::TryCalibrate() {
  if (config_.calibration_mode != CalibrationMode::kHold || estimator_.calibrated()) return;
  if (!upper_hold_.complete || !forearm_hold_.complete) return;
  const bool check = config_.check.mode == CheckMode::kWindow;
  const auto hold_ns = static_cast<int64_t>(std::llround(config_.hold_s * 1e9));
  const int64_t window_end = upper_hold_.start_ns + hold_ns;
  if (fit_pending_) {
    // The hold fitted; apply it only when the check posture confirms it.
    if (!upper_check_.complete || !forearm_check_.complete) return;
    const int64_t check_end =
        upper_hold_.start_ns + static_cast<int64_t>(std::llround(config_.check.end_s * 1e9));
    const std::string problem = AxisCheck(pending_fit_);
    posture::CalibrationSummary summary = pending_fit_;
    if (problem.empty()) {
      const bool use_robot = config_.handle_to_palm_from_hold && !robot_hold_.empty();
      summary = estimator_.Calibrate(upper_hold_.samples, forearm_hold_.samples,
                                     use_robot ? &robot_hold_ : nullptr);
      std::ostringstream m;
      m.precision(3);
      m << summary.message << "; check posture: segment axes within "
        << last_check_.upper_axis_error_rad * kRadToDeg << " (upper arm) and "
        << last_check_.forearm_axis_error_rad * kRadToDeg << " (forearm) deg, limit "
        << config_.check.max_axis_error_rad * kRadToDeg << " deg";
      summary.message = m.str();
    } else {
      summary.applied = false;
      summary.message = problem;
      ++(last_check_.resolved ? counters_.checks_rejected : counters_.checks_unresolved);
    }
    FinishAttempt(summary, check_end);
    return;
  }
  // The robot stream must have passed the window too (its states calibrate handle_to_palm),
  // unless it is silent: the same rule as the pairing.
  if (config_.handle_to_palm_from_hold && !RobotReached(window_end)) return;
  ++counters_.calibration_attempts;
  posture::CalibrationSummary summary;
  const std::size_t nu = upper_hold_.samples.size(), nf = forearm_hold_.samples.size();
  const auto min = static_cast<std::size_t>(config_.min_hold_samples);
  if (nu < min || nf < min) {
    summary.applied = false;
    summary.message = "too few samples in the hold window: upper arm " + std::to_string(nu) +
                      ", forearm " + std::to_string(nf) +
                      ", calibration.min_hold_samples = " + std::to_string(min);
  } else {
    // The robot states inside the upper armband's window.
    const int64_t begin = upper_hold_.start_ns;
    robot_hold_.erase(std::remove_if(robot_hold_.begin(), robot_hold_.end(),
                                     [&](const posture::RobotPose& r) {
                                       return r.stamp_ns < begin || r.stamp_ns - begin >= hold_ns;
                                     }),
                      robot_hold_.end());
    const bool use_robot = config_.handle_to_palm_from_hold && !robot_hold_.empty();
    const std::string tilt = GravityCheck();
    if (!tilt.empty()) {
      summary.applied = false;
      summary.message = tilt;
    } else {
      try {
        if (check) {
          // Fit only (a scratch estimator): applied after the check window.
          posture::PostureEstimator trial(config_.arm, config_.estimator);
          summary = trial.Calibrate(upper_hold_.samples, forearm_hold_.samples,
                                    use_robot ? &robot_hold_ : nullptr);
        } else {
          summary = estimator_.Calibrate(upper_hold_.samples, forearm_hold_.samples,
                                         use_robot ? &robot_hold_ : nullptr);
        }
      } catch (const std::exception& e) {
        summary.applied = false;
        summary.message = e.what();
      }
    }
  }
  if (check && summary.applied) {
    fit_pending_ = true;  // keep the hold's samples and robot states for the final Calibrate
    pending_fit_ = summary;
    spdlog::info("posture: hold fitted ({}); waiting for the check posture ({}..{} s)",
                 summary.message, config_.check.start_s, config_.check.end_s);
    TryCalibrate();  // the check windows may be complete already (samples out of order)
    return;
  }
  FinishAttempt(summary, window_end);
}

std::string PostureNode::AxisCheck(const posture::CalibrationSummary& fit) {
  last_check_ = CheckOutcome{};
  last_check_.done = true;
  arm::ArmFrames frames;
  arm::ForwardKinematics(config_.arm, config_.check.posture, &frames);
  std::ostringstream problems;
  problems.precision(3);
  bool resolved = true, passed = true;
  const struct {
    const char* name;
    arm::Segment segment;
    const HoldWindow& w;
    const posture::ArmbandCalibration& calibration;
    double* error;
    bool* reversed;
  } bands[] = {{"upper-arm", arm::Segment::kUpperArm, upper_check_, fit.upper,
                &last_check_.upper_axis_error_rad, &last_check_.upper_reversed},
               {"forearm", arm::Segment::kForearm, forearm_check_, fit.forearm,
                &last_check_.forearm_axis_error_rad, &last_check_.forearm_reversed}};
  const auto add = [&problems]() {
    if (problems.tellp() > 0) problems << "; ";
  };
  for (const auto& b : bands) {
    *b.error = std::numeric_limits<double>::quiet_NaN();
    if (b.w.samples.size() < static_cast<std::size_t>(config_.check.min_samples)) {
      add();
      problems << b.name << " armband: " << b.w.samples.size()
               << " samples in the check window (calibration.check.min_samples = "
               << config_.check.min_samples
               << "): a reversed band or one off the segment axis is not excluded, calibration "
                  "not applied";
      resolved = false;
      continue;
    }
    const Eigen::Quaterniond mean = MeanOrientation(b.w.samples);
    double spread = 0.0;
    for (const auto& a : b.w.samples) {
      const Eigen::Quaterniond q(a.orientation[3], a.orientation[0], a.orientation[1],
                                 a.orientation[2]);
      spread = std::max(spread, q.normalized().angularDistance(mean));
    }
    if (spread > config_.check.max_spread_rad) {
      add();
      problems << b.name << " armband moved during the check window: a sample "
               << spread * kRadToDeg << " deg from their mean (calibration.check.max_spread_rad = "
               << config_.check.max_spread_rad * kRadToDeg
               << " deg): the check posture was not held, calibration not applied";
      resolved = false;
      continue;
    }
    *b.error = posture::SegmentAxisErrorRad(frames, b.segment, mean, b.calibration);
    const double inclination = Inclination(frames, b.segment);
    if (*b.error > config_.check.max_axis_error_rad) {
      passed = false;
      *b.reversed = *b.error > 1.5 * inclination;
      add();
      problems << b.name
               << " armband rejected: at the check posture its calibrated segment axis is "
               << *b.error * kRadToDeg << " deg off the true one (calibration.check."
               << "max_axis_error_rad = " << config_.check.max_axis_error_rad * kRadToDeg << " deg)"
               << (*b.reversed ? ", about twice the segment's inclination: the band is worn the "
                                 "other way round (LED towards the shoulder); turn it round"
                               : ": the band sits off the segment axis; straighten it");
    }
  }
  last_check_.resolved = resolved;
  last_check_.passed = resolved && passed;
  return problems.str();
}

void PostureNode::FinishAttempt(posture::CalibrationSummary summary, int64_t valid_from_ns) {
  last_calibration_ = summary;
  if (summary.applied) {
    ++counters_.calibrations_applied;
    calibrated_from_ns_ = valid_from_ns;
    spdlog::info("posture: calibration applied (window from {} ns): {}", upper_hold_.start_ns,
                 summary.message);
    // One horizontal reference cannot tell a band worn the other way round (docs/posture.md).
    if (config_.check.mode == CheckMode::kOff)
      spdlog::warn(
          "posture: calibration from the q_init hold only: a band worn the other way round or "
          "off the segment axis is not excluded (calibration.check.mode off; docs/posture.md)");
  } else {
    spdlog::warn(
        "posture: calibration rejected (window from {} ns): {}; postures stay invalid, "
        "retrying on the next {} s",
        upper_hold_.start_ns, summary.message, config_.hold_s);
  }
  // Either way the windows are done: free them (applied) or start over (rejected; the robot
  // states are filtered by the next window's times).
  for (HoldWindow* w : {&upper_hold_, &forearm_hold_, &upper_check_, &forearm_check_}) {
    w->started = w->complete = false;
    w->samples.clear();
    w->accel_sum.setZero();
    w->accel_count = 0;
  }
  fit_pending_ = false;
  if (summary.applied) robot_hold_.clear();
}

bool PostureNode::RobotReached(int64_t t) const {
  // Silent robot: declared absent by the live loop (no state for 1 s of wall time), or, without
  // backpressure, its newest state more than max_wait_s behind t, or none at all max_wait_s
  // after the first upper sample. A lagging or late-starting stream within max_wait_s (with
  // backpressure: however far behind) is waited for, so the pairing does not depend on the
  // delivery timing.
  if (robot_absent_) return true;
  const auto max_wait_ns = static_cast<int64_t>(std::llround(config_.max_wait_s * 1e9));
  if (!have_robot_) return !backpressure_ && newest_upper_ns_ - first_upper_ns_ > max_wait_ns;
  return newest_robot_ns_ >= t || (!backpressure_ && newest_robot_ns_ < t - max_wait_ns);
}

bool PostureNode::Ready(const msg::ImuSample& upper) const {
  const int64_t t = upper.stamp_ns;
  const bool forearm = forearm_absent_ || (have_forearm_ && newest_forearm_ns_ >= t);
  return forearm && RobotReached(t);
}

void PostureNode::Release(bool force) {
  const auto max_wait_ns = static_cast<int64_t>(std::llround(config_.max_wait_s * 1e9));
  while (pending_.count > 0) {
    const msg::ImuSample upper = pending_.At(0).sample;
    const bool ready = Ready(upper);
    // With backpressure (lossless replay) the IMU stream is held back instead (ProcessPending).
    if (!ready && !force && (hold_back_ || newest_upper_ns_ - upper.stamp_ns <= max_wait_ns)) break;
    if (!ready) ++counters_.forced_pairings;
    pending_.PopOldest();
    Estimate(upper);
  }
}

void PostureNode::Estimate(const msg::ImuSample& upper) {
  posture::ArmbandSample u;
  u.stamp_ns = upper.stamp_ns;
  u.orientation = upper.orientation;
  const int64_t t = upper.stamp_ns;
  // Newest forearm sample / robot state stamped <= t, else the oldest kept (all are newer).
  posture::ArmbandSample f;
  f.stamp_ns = kNoSampleStampNs;
  if (forearm_.count > 0 && !live()) {
    f = forearm_.At(0);
    for (std::size_t i = forearm_.count; i-- > 0;)
      if (forearm_.At(i).stamp_ns <= t) {
        f = forearm_.At(i);
        break;
      }
  }
  const posture::RobotPose* robot = nullptr;
  posture::RobotPose live_robot;
  if (live()) {
    // Live: the newest of each stream, the robot pose interpolated at t where it can be (ages
    // bounded by the estimator: live_pairing.hpp).
    if (forearm_.count > 0) f = forearm_.At(forearm_.count - 1);
    if (LiveRobotPose(robot_, t, &live_robot)) robot = &live_robot;
  } else if (robot_.count > 0) {
    robot = &robot_.At(0);
    for (std::size_t i = robot_.count; i-- > 0;)
      if (robot_.At(i).stamp_ns <= t) {
        robot = &robot_.At(i);
        break;
      }
  }
  const posture::PostureResult result = estimator_.Estimate(t, u, f, robot);
  msg::ArmPosture m = ToMessage(result, upper);
  if (!estimator_.calibrated()) {
    uncalibrated_ = m;  // the reference posture's numbers, flagged (before any calibration)
  } else if (t < calibrated_from_ns_) {
    // Released after the calibration but stamped inside the hold: not calibrated, whatever the
    // arrival timing (so a replay at any speed gives the same messages).
    m = uncalibrated_;
    m.stamp_ns = upper.stamp_ns;
    m.source_stamp_ns = upper.source_stamp_ns;
    m.flags = msg::kPostureNotCalibrated;
    m.valid = false;
  }
  if (result.flags & ~kMessageFlagMask) ++counters_.dropped_flag_bits;
  if (!m.valid && (m.flags & msg::kPostureNotCalibrated) == 0) {
    const int64_t now = service::SteadyNowNs();
    if (now - last_warn_steady_ns_ > kWarnPeriodNs) {
      last_warn_steady_ns_ = now;
      spdlog::warn("posture: invalid at {} ns: {} ({})", t, result.Reason(),
                   msg::PostureFlagNames(m.flags));
    }
  }
  if (publisher_->Publish(m)) {
    ++counters_.published;
    ++published_this_call_;
    if (m.valid) ++counters_.published_valid;
  } else {
    ++counters_.publish_failures;
  }
}

void PostureNode::OnImu(const msg::ImuSample& s) {
  ++counters_.imu_received;
  if (s.armband == static_cast<uint8_t>(msg::Armband::kUpperArm)) {
    ++counters_.upper_samples;
    if (counters_.upper_samples == 1) first_upper_ns_ = newest_upper_ns_ = s.stamp_ns;
    newest_upper_ns_ = std::max(newest_upper_ns_, s.stamp_ns);
    FeedHold(&upper_hold_, s);
    FeedCheck(&upper_check_, upper_hold_, s);
    TryCalibrate();
    if (live()) {  // never waits: paired with what there is now
      Estimate(s);
      return;
    }
    if (pending_.full()) {  // 64 waiting: the oldest goes with what there is
      ++counters_.forced_pairings;
      const msg::ImuSample oldest = pending_.At(0).sample;
      pending_.PopOldest();
      Estimate(oldest);
    }
    pending_.Push(Pending{s, service::SteadyNowNs()});
  } else if (s.armband == static_cast<uint8_t>(msg::Armband::kForearm)) {
    ++counters_.forearm_samples;
    posture::ArmbandSample a;
    a.stamp_ns = s.stamp_ns;
    a.orientation = s.orientation;
    forearm_.Push(a);
    newest_forearm_ns_ = have_forearm_ ? std::max(newest_forearm_ns_, s.stamp_ns) : s.stamp_ns;
    have_forearm_ = true;
    forearm_absent_ = false;
    last_forearm_steady_ns_ = service::SteadyNowNs();
    FeedHold(&forearm_hold_, s);
    FeedCheck(&forearm_check_, forearm_hold_, s);
    TryCalibrate();
  } else {
    ++counters_.unknown_armband;
    return;
  }
  Release(false);
}

void PostureNode::OnRobot(const msg::RobotState& s) {
  ++counters_.robot_received;
  posture::RobotPose p;
  p.stamp_ns = s.stamp_ns;
  p.position = s.position;
  p.orientation = s.orientation;
  robot_.Push(p);
  newest_robot_ns_ = have_robot_ ? std::max(newest_robot_ns_, s.stamp_ns) : s.stamp_ns;
  have_robot_ = true;
  robot_absent_ = false;
  last_robot_steady_ns_ = service::SteadyNowNs();
  // Until calibrated, every usable robot state is kept (whatever the arrival order relative to
  // the IMU); TryCalibrate takes those inside the upper armband's window. When the buffer is full
  // the states older than hold_s behind the newest are dropped (no allocation).
  // (Not while a fitted hold waits for its check posture: its states are the ones kept.)
  if (config_.calibration_mode == CalibrationMode::kHold && !estimator_.calibrated() &&
      !fit_pending_) {
    bool finite = true;
    for (double v : s.position) finite = finite && std::isfinite(v);
    if (finite && UnitQuaternion(s.orientation, core::kUnitQuaternionTolerance)) {
      if (robot_hold_.size() == robot_hold_.capacity()) {
        const auto hold_ns = static_cast<int64_t>(std::llround(config_.hold_s * 1e9));
        const int64_t oldest_kept = newest_robot_ns_ - hold_ns;
        robot_hold_.erase(
            std::remove_if(robot_hold_.begin(), robot_hold_.end(),
                           [&](const posture::RobotPose& r) { return r.stamp_ns < oldest_kept; }),
            robot_hold_.end());
      }
      if (robot_hold_.size() < robot_hold_.capacity()) robot_hold_.push_back(p);
    }
    TryCalibrate();
  }
  Release(false);
}

std::size_t PostureNode::ProcessPending() {
  published_this_call_ = 0;
  const auto max_wait_ns = static_cast<int64_t>(std::llround(config_.max_wait_s * 1e9));
  msg::RobotState r;
  while (true) {
    // Lossless replay: do not run more than max_wait_s ahead of the IMU stream (the ring of robot
    // states must still hold the ones the waiting upper samples need).
    if (hold_back_ && have_robot_ &&
        (counters_.upper_samples == 0 ? robot_.count >= robot_.items.size() / 2
                                      : newest_robot_ns_ > newest_upper_ns_ + max_wait_ns))
      break;
    if (!robot_sub_->Take(&r)) break;
    OnRobot(r);
  }
  msg::ImuSample m;
  while (true) {
    if (hold_back_ && pending_.full()) {
      // Lossless replay: leave the IMU samples in the reader's history (which paces the replay)
      // until the other streams catch up, rather than pair with what there is.
      Release(false);
      if (pending_.full()) break;
    }
    if (!imu_sub_->Take(&m)) break;
    OnImu(m);
  }
  return published_this_call_;
}

std::size_t PostureNode::Flush() {
  published_this_call_ = 0;
  TryCalibrate();
  Release(true);
  return published_this_call_;
}

int PostureNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.imu_received + counters_.robot_received, counters_.published,
                  counters_.published - counters_.published_valid, counters_.publish_failures);
  };
  while (!shutdown.requested()) {
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    ProcessPending();
    report();
    const int64_t now = service::SteadyNowNs();
    const int64_t limit = backpressure_ ? kPendingWallLimitBackpressureNs : kPendingWallLimitNs;
    if (pending_.count > 0 && now - pending_.At(0).arrived_steady_ns > limit) {
      // A stream that delivered nothing for as long is absent until it delivers again.
      if (!have_robot_ || now - last_robot_steady_ns_ > limit) robot_absent_ = true;
      if (!have_forearm_ || now - last_forearm_steady_ns_ > limit) forearm_absent_ = true;
      if (hold_back_)
        spdlog::warn("posture: the input streams stalled for {} s: no longer holding them back",
                     static_cast<double>(limit) * 1e-9);
      hold_back_ = false;  // a stall: stop holding streams back (pair with what there is)
      Flush();
    }
    service::LogStatusEvents(transport_, "posture");
  }
  Flush();
  report();
  // Publish failures: writes DDS refused (under --lossless, blocked past max_blocking_time).
  spdlog::log(counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
              "posture: {} IMU samples ({} upper, {} forearm), {} robot states; {} published "
              "({} valid), {} publish failures; calibrations {} of {} attempts; {} forced "
              "pairings",
              counters_.imu_received, counters_.upper_samples, counters_.forearm_samples,
              counters_.robot_received, counters_.published, counters_.published_valid,
              counters_.publish_failures, counters_.calibrations_applied,
              counters_.calibration_attempts, counters_.forced_pairings);
  return 0;
}

// Every field optional (defaults: PostureNodeConfig, i.e. the library's); names as in the
// shipped deploy/config/posture.yaml. posture.* names are those PostureConfig::IsValid reports.
PostureNodeConfig ReadConfig(config::ConfigReader& r, const std::string& mode_flag) {
  PostureNodeConfig c;
  c.mode = service::ReadPairingMode(r, mode_flag);
  auto& a = c.arm;
  c.arm_from_config = r.Has("arm");
  r.Number("arm.upper_arm_length", &a.upper_arm_length);
  r.Number("arm.forearm_length", &a.forearm_length);
  r.Number("arm.hand_length", &a.hand_length);
  r.Number("arm.upper_arm_mass", &a.upper_arm_mass);
  r.Number("arm.upper_arm_com", &a.upper_arm_com);
  r.Number("arm.forearm_mass", &a.forearm_mass);
  r.Number("arm.forearm_com", &a.forearm_com);
  auto& e = c.estimator;
  std::array<double, 7> ref{};
  for (int i = 0; i < 7; ++i) ref[static_cast<std::size_t>(i)] = e.reference_posture[i];
  if (r.Numbers("posture.reference_posture", &ref))
    for (int i = 0; i < 7; ++i) e.reference_posture[i] = ref[static_cast<std::size_t>(i)];
  int64_t ns = e.max_imu_age_ns;
  if (r.Integer("posture.max_imu_age_ns", &ns)) e.max_imu_age_ns = ns;
  ns = e.max_robot_age_ns;
  if (r.Integer("posture.max_robot_age_ns", &ns)) e.max_robot_age_ns = ns;
  r.Number("posture.max_wrist_residual_rad", &e.max_wrist_residual_rad);
  r.Number("posture.max_calibration_residual_rad", &e.max_calibration_residual_rad);
  r.Number("posture.longitude_min_radius", &e.longitude_min_radius);
  r.Number("posture.shoulder_near_singular_radius", &e.shoulder_near_singular_radius);
  r.Number("posture.straight_arm_min_sine", &e.straight_arm_min_sine);
  r.Bool("posture.straight_arm_plane_from_upper_twist", &e.straight_arm_plane_from_upper_twist);
  Quaternion(r, "posture.handle_to_palm_rotation", &e.handle_to_palm_rotation);
  Vector3(r, "posture.handle_to_palm_translation", &e.handle_to_palm_translation);
  Quaternion(r, "posture.robot_base_to_shoulder_rotation", &e.robot_base_to_shoulder_rotation);
  Vector3(r, "posture.robot_base_to_shoulder_translation", &e.robot_base_to_shoulder_translation);

  std::string mode = "hold";
  r.Choice("calibration.mode", {"hold", "fixed"}, &mode);
  c.calibration_mode = mode == "fixed" ? CalibrationMode::kFixed : CalibrationMode::kHold;
  r.Number("calibration.hold_s", &c.hold_s);
  r.Integer("calibration.min_hold_samples", &c.min_hold_samples);
  r.Bool("calibration.handle_to_palm_from_hold", &c.handle_to_palm_from_hold);
  r.Number("calibration.max_gravity_tilt_rad", &c.max_gravity_tilt_rad);
  std::string check = "off";
  r.Choice("calibration.check.mode", {"off", "window"}, &check);
  c.check.mode = check == "window" ? CheckMode::kWindow : CheckMode::kOff;
  std::array<double, 7> cq{};
  for (int i = 0; i < 7; ++i) cq[static_cast<std::size_t>(i)] = c.check.posture[i];
  if (r.Numbers("calibration.check.posture", &cq))
    for (int i = 0; i < 7; ++i) c.check.posture[i] = cq[static_cast<std::size_t>(i)];
  r.Number("calibration.check.start_s", &c.check.start_s);
  r.Number("calibration.check.end_s", &c.check.end_s);
  r.Integer("calibration.check.min_samples", &c.check.min_samples);
  r.Number("calibration.check.max_axis_error_rad", &c.check.max_axis_error_rad);
  r.Number("calibration.check.min_inclination_rad", &c.check.min_inclination_rad);
  r.Number("calibration.check.max_spread_rad", &c.check.max_spread_rad);
  r.Number("calibration.upper_arm.heading_rad", &c.fixed_upper.heading);
  r.Number("calibration.upper_arm.roll_rad", &c.fixed_upper.roll);
  r.Number("calibration.forearm.heading_rad", &c.fixed_forearm.heading);
  r.Number("calibration.forearm.roll_rad", &c.fixed_forearm.roll);
  r.Number("rates.imu_hz", &c.imu_rate_hz);
  r.Number("rates.robot_hz", &c.robot_rate_hz);
  r.Number("pairing.max_wait_s", &c.max_wait_s);
  r.Number("pairing.live_max_robot_age_s", &c.live_max_robot_age_s);
  r.Finish();
  r.Validate(c);
  return c;
}

void ApplyCalibrationArm(const arm::ArmParameters& calibration_arm,
                         const std::string& calibration_path, PostureNodeConfig* config,
                         bool* redundant_config_arm) {
  *redundant_config_arm = false;
  if (config->arm_from_config) {
    const struct {
      const char* name;
      double posture, calibration;
    } lengths[] = {
        {"upper_arm_length", config->arm.upper_arm_length, calibration_arm.upper_arm_length},
        {"forearm_length", config->arm.forearm_length, calibration_arm.forearm_length},
        {"hand_length", config->arm.hand_length, calibration_arm.hand_length}};
    for (const auto& l : lengths)
      if (std::abs(l.posture - l.calibration) > 1e-6) {
        std::ostringstream s;
        s.precision(10);
        s << "posture: arm." << l.name << " = " << l.posture << " m differs from the calibration's "
          << l.calibration << " m (" << calibration_path
          << "): the arm comes from the calibration; remove the arm: block from the posture "
             "config (tolerance 1e-6 m)";
        throw std::invalid_argument(s.str());
      }
    *redundant_config_arm = true;
  }
  config->arm = calibration_arm;
  std::string why;
  if (!config->IsValid(&why))
    throw std::invalid_argument("posture: the calibration's arm (" + calibration_path +
                                "): " + why);
}

}  // namespace tonus::posture_service
