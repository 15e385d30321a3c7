#pragma once
// tonus-posture node: myo/imu (both armbands) + robot/state -> arm/posture through
// posture::PostureEstimator (spec §2.4). One message per upper-arm IMU sample.
//
// Sensor-to-segment calibration (calibration.mode):
//  - hold (default): the first hold_s seconds of each armband's samples (from that armband's
//    first sample) are the reference hold at posture.reference_posture (q_init); robot states
//    stamped inside the upper armband's window calibrate handle_to_palm too (option). When both
//    windows are complete (and the robot stream has passed the window, unless it is silent),
//    PostureEstimator::Calibrate; the residuals are logged. Rejected (or
//    too few samples): postures stay invalid (kPostureNotCalibrated) and the next hold_s of
//    samples is tried, and so on.
//  - fixed: heading and roll of each armband from the config; valid from the first sample.
//
// Pairing, deterministic at any replay speed: an upper-arm sample waits (up to 64 queued) until
// the forearm stream has reached its stamp (a forearm sample stamped >= it) and the robot stream
// too, unless that is silent: newest state more than pairing.max_wait_s (1 s) older, or none
// max_wait_s after the first upper sample. Without backpressure a sample is also released when
// an upper sample max_wait_s newer arrives or 64 wait; in the live loop after 1 s of wall time
// (a stream that delivered nothing for as long counts as absent until it delivers again). Under
// --lossless (backpressure) the node instead stops taking IMU samples while 64 wait, and robot
// states more than max_wait_s ahead of the IMU, which holds the replay back until the other
// streams catch up: the output is the same at any replay speed (after a 5 s stall it gives up
// holding back).
// That is mode: replay (the default). mode: live (services/posture/live_pairing.hpp) never
// waits: each upper sample is estimated as it is taken, with the newest forearm sample and the
// robot pose interpolated at its stamp (else the newest), ages bounded and flagged.
// A released sample is paired with the newest forearm sample and robot state stamped <= it (else
// the oldest kept). Ages are measured against the upper sample's stamp (sensor time), never the
// wall clock. Upper samples stamped before the end of the hold window that calibrated the
// estimator are published as not calibrated however late they are released.
//
// Published: q, r, l, alpha, elbow, wrist, flags, valid; stamp_ns = the upper sample's stamp,
// source_stamp_ns = its source_stamp_ns (= its stamp for a raw sample). flags: the library's
// bits 0..8 are msg::PostureFlag's (checked at compile time); bits 9 (wrist residual high) and
// 10 (robot pose invalid) have no message bit and are not published (kMessageFlagMask).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "arm/arm_parameters.hpp"
#include "config/yaml_config.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "posture/calibration.hpp"
#include "posture/estimator.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"

namespace tonus::posture_service {

enum class CalibrationMode { kHold, kFixed };
enum class CheckMode { kOff, kWindow };

// The second reference posture of the hold calibration (issue 13; docs/posture.md "Checking the
// calibration"): at q_init both segments are horizontal, so a band worn the other way round or
// off the segment axis fits the hold exactly. In window mode the subject, after the hold, holds
// `posture` (both segments inclined) during [start_s, end_s) after the hold window's start; the
// hold's fit must predict each segment's axis there (posture::SegmentAxisErrorRad) or the
// calibration is not applied: rejected beyond max_axis_error_rad (reversed: named as such),
// flagged as unresolved when the window has too few samples or the arm moved in it.
struct CheckConfig {
  CheckMode mode = CheckMode::kOff;  // off: hold only, applied with a warning (the bundled
                                     // session has no check hold)
  // rad, q1..q7: q_init with the upper arm lowered 40 deg (q2 = -0.7) and turned about its axis
  // so the forearm points ~43 deg up (q3 = pi/2 + 1.1): both segments inclined >= 30 deg.
  arm::JointVector posture = DefaultPosture();
  double start_s = 8.0;  // s after the hold window's start (synthesiser --check-hold: the check
  double end_s = 10.0;   // hold is 7.5..10.5 s; 0.5 s margins for the move's end and a late band)
  int min_samples = 10;  // per armband in the window; fewer: unresolved, not applied
  double max_axis_error_rad = 0.052;  // rad (3 deg): 10x the synthesiser's 0.3 deg noise
  double min_inclination_rad = 0.52;  // rad (30 deg): each segment at `posture` (config check)
  double max_spread_rad = 0.087;      // rad (5 deg): a sample further from the window's mean
                                      // orientation means the arm moved: unresolved
  static arm::JointVector DefaultPosture() {
    arm::JointVector q = arm::InitialConfiguration();
    q[1] = -0.7;
    q[2] += 1.1;
    return q;
  }
};

// Result of the last check (window mode): axis errors at the check posture, NaN when not measured.
struct CheckOutcome {
  bool done = false;      // a check window was evaluated
  bool resolved = false;  // both bands measured (enough samples, arm still)
  bool passed = false;    // resolved and both within max_axis_error_rad
  bool upper_reversed = false, forearm_reversed = false;  // error > 1.5 x the inclination
  double upper_axis_error_rad = 0.0, forearm_axis_error_rad = 0.0;
};

struct PostureNodeConfig {
  // The arm is the calibration file's (one source of truth: ApplyCalibrationArm). An `arm:`
  // block in the posture config is the old form, still read (arm_from_config) and checked.
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  bool arm_from_config = false;      // the config file had an arm: block
  posture::PostureConfig estimator;  // library defaults
  CalibrationMode calibration_mode = CalibrationMode::kHold;
  double hold_s = 2.5;  // s of each armband's samples from its first one (synthesiser: 3 s hold)
  int min_hold_samples = 10;  // per armband in a window (2.5 s at 50 Hz = 125); fewer: retry
  bool handle_to_palm_from_hold = true;  // robot states in the hold calibrate handle_to_palm
  // rad (2 deg): a hold whose mean accelerometer reading (gravity, sensor frame) is further than
  // this from the up its mean orientation claims (posture::GravityTiltRad) is rejected: the
  // armband's world frame is tilted. Samples without accelerometer (all 0) leave it unchecked.
  double max_gravity_tilt_rad = 0.035;
  CheckConfig check;                          // second reference posture (calibration.check.*)
  posture::ArmbandCalibration fixed_upper;    // fixed mode: heading, roll [rad] (rest unused)
  posture::ArmbandCalibration fixed_forearm;  // fixed mode: heading, roll [rad]
  double imu_rate_hz = 50.0;      // Hz, nominal per armband (sizes the hold buffers only)
  double robot_rate_hz = 1000.0;  // Hz, highest expected robot rate (sizes the hold buffer only)
  double max_wait_s = 0.25;       // s of sensor time an upper sample waits for the other streams
  service::PairingMode mode = service::PairingMode::kReplay;  // mode: replay | live (above)
  // s, live mode: the robot pose used (interpolated at the upper stamp, else the newest) may be
  // at most this old (else kPostureStaleRobotState, wrist held at the reference): 5 periods of
  // the recording's 100 Hz robot state. The estimator's bound becomes the smaller of this and
  // posture.max_robot_age_ns. Replay mode does not use it.
  double live_max_robot_age_s = 0.05;
  bool IsValid(std::string* why) const;  // names the field (YAML path) and value
};

struct PostureNodeCounters {
  uint64_t imu_received = 0, robot_received = 0;
  uint64_t upper_samples = 0, forearm_samples = 0, unknown_armband = 0;
  uint64_t published = 0, published_valid = 0, publish_failures = 0;
  uint64_t calibration_attempts = 0, calibrations_applied = 0;
  uint64_t checks_rejected = 0;        // check window: a band's axis beyond the bound (not applied)
  uint64_t checks_unresolved = 0;      // check window: too few samples / arm moving (not applied)
  uint64_t hold_samples_rejected = 0;  // non-unit / NaN quaternions left out of a hold window
  uint64_t forced_pairings = 0;        // upper samples released before the forearm caught up
  uint64_t dropped_flag_bits = 0;      // estimates with bits 9/10 set (not in the message)
};

// Library flag bits that the message carries (bits 0..8).
inline constexpr uint32_t kMessageFlagMask =
    msg::kPostureStaleUpperImu | msg::kPostureStaleForearmImu | msg::kPostureNonUnitQuaternion |
    msg::kPostureNotFinite | msg::kPostureWristAtReference | msg::kPostureNotCalibrated |
    msg::kPostureShoulderSingular | msg::kPostureElbowStraight | msg::kPostureStaleRobotState;

// The message for one estimate of the upper sample `upper` (exposed for tests).
msg::ArmPosture ToMessage(const posture::PostureResult& result, const msg::ImuSample& upper);

class PostureNode {
 public:
  // Throws std::invalid_argument (config) or std::runtime_error (estimator setup).
  PostureNode(const PostureNodeConfig& config, dds::Transport& transport,
              const dds::EndpointOptions& endpoint);

  // Worker loop until shutdown; returns 0. `counts` (may be null) gets the node-level counts
  // for the status topic: inputs = IMU samples + robot states taken, outputs = published,
  // invalid = published with valid = false, failures = writes DDS refused.
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  // Takes everything queued (robot states first, then IMU) and publishes every upper sample
  // whose pairing is final. Returns messages published.
  std::size_t ProcessPending();
  // Publishes a waiting upper sample now (end of stream; the live loop's wall-time limit).
  std::size_t Flush();

  bool calibrated() const { return estimator_.calibrated(); }
  const posture::PostureEstimator& estimator() const { return estimator_; }
  const posture::CalibrationSummary& last_calibration() const { return last_calibration_; }
  const CheckOutcome& last_check() const { return last_check_; }
  const PostureNodeCounters& counters() const { return counters_; }

 private:
  struct HoldWindow {
    bool started = false;
    bool complete = false;
    int64_t start_ns = 0;
    std::vector<posture::ArmbandSample> samples;          // reserved at construction
    Eigen::Vector3d accel_sum = Eigen::Vector3d::Zero();  // m/s^2, sensor frame, over samples
    int accel_count = 0;                                  // samples with an accelerometer reading
  };
  template <class T, std::size_t N>
  struct Ring {  // newest N items in arrival order; no allocation
    std::array<T, N> items{};
    std::size_t next = 0, count = 0;
    void Push(const T& t) {
      items[next] = t;
      next = (next + 1) % N;
      if (count < N) ++count;
    }
    void PopOldest() {
      if (count > 0) --count;
    }
    bool full() const { return count == N; }
    const T& At(std::size_t i) const { return items[(next + N - count + i) % N]; }  // 0 oldest
  };

  void OnImu(const msg::ImuSample& s);
  void OnRobot(const msg::RobotState& s);
  void FeedHold(HoldWindow* w, const msg::ImuSample& s);
  void TryCalibrate();
  // Check window: the samples at the check posture, [hold start + start_s, + end_s).
  void FeedCheck(HoldWindow* w, const HoldWindow& hold, const msg::ImuSample& s);
  // The part both windows share: s is kept when inside [w->start_ns, end_ns), a unit quaternion
  // and within capacity (else counted as rejected); the first sample at or after end_ns
  // completes the window. True when s was kept.
  bool AppendToWindow(HoldWindow* w, int64_t end_ns, const msg::ImuSample& s);
  // The check of `fit` (the hold's) at the check posture: "" when passed, else the problem
  // (values and bounds); fills last_check_.
  std::string AxisCheck(const posture::CalibrationSummary& fit);
  void FinishAttempt(posture::CalibrationSummary summary, int64_t valid_from_ns);
  // "" when both holds' accelerometer agrees with their orientation within max_gravity_tilt_rad
  // (or a band has no accelerometer: warned, unchecked); else the problem with the values.
  std::string GravityCheck() const;
  struct Pending {
    msg::ImuSample sample;
    int64_t arrived_steady_ns = 0;  // live wall-time limit only
  };
  bool Ready(const msg::ImuSample& upper) const;
  bool RobotReached(int64_t t) const;  // robot stream at or past t, or silent
  // Releases waiting upper samples in order: the ready ones, and any older than max_wait_s
  // behind the newest upper stamp (or all with force).
  void Release(bool force);
  void Estimate(const msg::ImuSample& upper);
  bool live() const { return config_.mode == service::PairingMode::kLive; }

  PostureNodeConfig config_;
  dds::Transport& transport_;
  posture::PostureEstimator estimator_;
  std::unique_ptr<dds::Subscriber<msg::ImuSample>> imu_sub_;
  std::unique_ptr<dds::Subscriber<msg::RobotState>> robot_sub_;
  std::unique_ptr<dds::Publisher<msg::ArmPosture>> publisher_;
  Ring<posture::ArmbandSample, 96> forearm_;  // 96 x 20 ms = 1.9 s at 50 Hz
  Ring<posture::RobotPose, 2048> robot_;      // 2048 x 1 ms = 2 s at 1 kHz
  bool have_forearm_ = false, have_robot_ = false;
  int64_t newest_forearm_ns_ = 0, newest_robot_ns_ = 0;
  Ring<Pending, 64> pending_;  // 64 x 20 ms = 1.3 s at 50 Hz
  int64_t newest_upper_ns_ = 0, first_upper_ns_ = 0;
  bool backpressure_ = false;  // --lossless endpoints
  bool hold_back_ = false;     // hold streams back instead of forcing pairs (until a stall)
  bool robot_absent_ = false, forearm_absent_ = false;  // live loop: no sample for 1 s wall
  int64_t last_robot_steady_ns_ = 0, last_forearm_steady_ns_ = 0;
  int64_t calibrated_from_ns_ = 0;  // upper stamps before this: published as not calibrated
  msg::ArmPosture uncalibrated_;    // what an uncalibrated estimate looks like (reference posture)
  HoldWindow upper_hold_, forearm_hold_;
  HoldWindow upper_check_, forearm_check_;  // check mode window only
  bool fit_pending_ = false;                // hold fitted, waiting for the check windows
  posture::CalibrationSummary pending_fit_;
  CheckOutcome last_check_;
  std::vector<posture::RobotPose> robot_hold_;  // reserved at construction
  posture::CalibrationSummary last_calibration_;
  PostureNodeCounters counters_;
  std::size_t published_this_call_ = 0;
  int64_t last_warn_steady_ns_ = 0;
};

// The estimator's config for a node config: in live mode the robot age bound is the smaller of
// posture.max_robot_age_ns and pairing.live_max_robot_age_s.
posture::PostureConfig EstimatorConfig(const PostureNodeConfig& config);

// The service's YAML (every field optional: defaults of PostureNodeConfig; unknown keys, bad values
// and an invalid result throw config::ConfigError naming the field). Calls r.Finish().
// `mode_flag`: the --mode flag ("" = the config's mode).
PostureNodeConfig ReadConfig(config::ConfigReader& r, const std::string& mode_flag = "");

// Takes the arm from the calibration file `calibration_path` (its arm: block, spec §4.2): the
// posture's elbow and wrist must be computed for the arm the stiffness is estimated for. An
// arm: block the config still has (the old form) must equal it within 1e-6 m per length, else
// std::invalid_argument naming both values and the file; equal, it is redundant (warned by the
// caller: `*redundant_config_arm`). Then the config is validated again (human-sized lengths).
void ApplyCalibrationArm(const arm::ArmParameters& calibration_arm,
                         const std::string& calibration_path, PostureNodeConfig* config,
                         bool* redundant_config_arm);

}  // namespace tonus::posture_service
