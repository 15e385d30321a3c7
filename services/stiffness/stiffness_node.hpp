#pragma once
// tonus-stiffness node: arm/posture + arm/coactivation (+ robot/state wrench) + calibration ->
// arm/stiffness, through stiffness::StiffnessEstimator (the same code path as `tonus estimate`).
// One worker thread; ProcessPending() is the synchronous step the unit tests drive.
// Pairing of posture and coactivation: see stamp_ring.hpp and docs/services-control.md. That is
// mode: replay (default). mode: live: each posture is estimated as it is taken, with the newest
// coactivation (and robot state) there is, |stamp difference| bounded by max_coactivation_age_s
// (max_wrench_age_s), else the stiffness is published invalid.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "arm/arm_parameters.hpp"
#include "calibration/calibration_file.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/stiffness/stamp_ring.hpp"
#include "stiffness/estimator.hpp"

namespace tonus::stiffness_service {

struct StiffnessNodeConfig {
  service::PairingMode mode = service::PairingMode::kReplay;  // mode: replay | live (above)
  stiffness::Method method = stiffness::Method::kProposed;    // proposed (eq. 3.12) | previous
  std::string previous_table;  // CSV of the previous method's coefficients; "" = thesis Table 4.2
  bool compute_6x6 = false;    // also publish the 6x6 (k6, has_6x6) from the geometric Jacobian
  // f0 (spec §2.3): false = 0 (spec default); true = force of the latest robot/state at or
  // before the posture stamp (wrench[0..2], rotated to the base frame if in the sensor frame).
  bool use_robot_wrench = false;
  double max_wrench_age_s = 0.05;  // s, older robot state -> stiffness invalid (with the wrench)
  // Rotation robot base -> arm base (shoulder) frame, quaternion (x, y, z, w), v_arm = R v_robot:
  // the same transform as posture.yaml's robot_base_to_shoulder_rotation (set both). f0 is the
  // robot's force rotated by it into the frame K_C is computed in (spec §2.1).
  std::array<double, 4> robot_base_to_shoulder_rotation{0, 0, 0, 1};
  // Pairing: a posture waits at most this long (sensor time: newest posture stamp - its stamp)
  // for the coactivation stream to pass its stamp; then it is paired with what there is.
  double max_hold_s = 0.2;
  // s, the paired coactivation may be at most this much older than the posture (live mode: this
  // far from it, older or newer), else the stiffness is invalid.
  double max_coactivation_age_s = 0.1;
  int pending_capacity = 64;     // postures held at most (50 Hz x 0.2 s = 10; room for bursts)
  int coactivation_ring = 4096;  // coactivation samples kept (200 Hz: 20 s; a lossless replay
                                 // releases ~5 s of them at once after the MVC phase)
  int robot_state_ring = 512;    // robot states kept (for use_robot_wrench)
  bool IsValid(std::string* why) const;
};

struct StiffnessNodeCounters {
  uint64_t postures = 0;                // posture samples taken
  uint64_t published = 0;               // stiffness messages published
  uint64_t published_invalid = 0;       // ... of which valid = false
  uint64_t dropped_no_calibration = 0;  // postures released before any calibration
  uint64_t calibrations = 0;            // calibrations applied
  uint64_t rejected_calibrations = 0;   // invalid, or another arm than the postures' (kept old)
  uint64_t arm_mismatch_postures = 0;   // postures published invalid: calibration arm != theirs
  uint64_t timed_out_pairs = 0;         // postures released by max_hold_s, not by completeness
  uint64_t publish_failures = 0;
};

class StiffnessNode {
 public:
  // `calibration`: a file given on the command line / config (then the topic is not
  // subscribed); nullopt = wait for the `calibration` topic (transient local).
  StiffnessNode(const StiffnessNodeConfig& config, dds::Transport& transport,
                const dds::EndpointOptions& endpoint,
                std::optional<calibration::CalibrationFile> calibration = {});

  // Worker loop until shutdown; returns 0.
  // `counts` (optional): node-level counts for the status topic (service::NodeCounts).
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  // Takes everything queued (calibration first, then coactivation/robot state, then postures)
  // and publishes every posture whose pairing is final. Returns the number published.
  std::size_t ProcessPending();

  // Publishes every held posture now (end of input), paired with what there is.
  void Flush() { Release(true); }

  bool has_calibration() const { return estimator_ != nullptr; }
  const StiffnessNodeCounters& counters() const { return counters_; }
  // The estimator in use (tests compare against a separate instance built the same way).
  const stiffness::StiffnessEstimator* estimator() const { return estimator_.get(); }

 private:
  void ApplyCalibration(const calibration::CalibrationFile& cal, const std::string& origin);
  // The posture service's arm as its postures carry it (|elbow| = l_u, |wrist - elbow| = l_f:
  // the positions are its forward kinematics with its arm, shoulder at the origin). Learnt from
  // the first valid posture whose lengths are human (0.15-0.50 m, 0.12-0.40 m: the posture
  // service's own bounds); a posture without positions (zeros) tells nothing.
  void LearnPostureArm(const msg::ArmPosture& posture);
  // "" when the calibration's segment lengths are the postures' (1e-6 m) or those are unknown.
  std::string ArmMismatch(const arm::ArmParameters& arm) const;
  void OnPosture(const msg::ArmPosture& posture);
  // Publishes held postures whose pairing is final (flush_all: every held one).
  // Coactivations (lossless: without dropping a needed one) and robot states into their rings.
  void TakeInputs();
  void Release(bool flush_all);
  void Emit(const msg::ArmPosture& posture);

  StiffnessNodeConfig config_;
  dds::Transport& transport_;
  stiffness::PreviousMethodCoefficients previous_;
  std::unique_ptr<stiffness::StiffnessEstimator> estimator_;
  std::unique_ptr<dds::Subscriber<msg::ArmPosture>> posture_sub_;
  std::unique_ptr<dds::Subscriber<msg::Coactivation>> coactivation_sub_;
  std::unique_ptr<dds::Subscriber<msg::RobotState>> robot_sub_;
  std::unique_ptr<dds::Subscriber<msg::Calibration>> calibration_sub_;
  std::unique_ptr<dds::Publisher<msg::ArmStiffness>> publisher_;
  service::StampRing<msg::Coactivation> coactivations_;
  service::StampRing<msg::RobotState> robot_states_;
  service::StampRing<msg::ArmPosture> pending_;
  int64_t newest_posture_stamp_ = 0;
  // Stamp of the last posture paired (ns): older inputs a newer one stands in for may go.
  int64_t released_stamp_ = std::numeric_limits<int64_t>::min();
  bool lossless_ = false;  // backpressure endpoints (--lossless): never time a pairing out
  bool any_posture_ = false;
  uint32_t calibration_version_ = 0;
  bool posture_arm_known_ = false;
  double posture_upper_arm_m_ = 0.0, posture_forearm_m_ = 0.0;  // m, from the postures
  arm::ArmParameters applied_arm_;                              // the arm of the calibration in use
  bool applied_arm_mismatch_ = false;  // it differs from the postures' (stiffness invalid)
  StiffnessNodeCounters counters_;
  std::size_t published_this_call_ = 0;
  int64_t last_warn_ns_ = 0;
};

}  // namespace tonus::stiffness_service
