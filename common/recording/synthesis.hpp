#pragma once
// Session synthesiser: a recording of the thesis' movement (P5 -> P7 and back, spec §2.9/§2.11)
// with known truth, in the formats a real session has (Myo CSV set per armband + robot-state
// CSV), so the whole pipeline can be run and checked end to end.
//
// Scenario (times from SynthesisOptions):
//   calibration  hold at q_init (arm::InitialConfiguration()), rest EMG     calibration_hold_s
//   mvc          hold at q_init, maximal co-contraction (activation 1)      mvc_s
//   settle       hold at q_init, rest                                       settle_s
//   (optional, check_hold_s > 0: to_check move_s, check hold check_hold_s, from_check move_s:
//    minimum-jerk joint moves q_init -> check_posture -> q_init, rest)
//   approach     minimum-jerk move of the palm from q_init's palm to P5     move_s
//   repetition i (level = levels[i % levels.size()] throughout):
//                hold P5 hold_s, move P5 -> P7 move_s, hold P7 hold_s, move P7 -> P5 move_s
//   final        hold P5, rest                                              hold_s
// Hand positions are in the horizontal plane through the shoulder (z = 0), base frame; postures
// by arm::SolvePlanarIk (elbow outside, wrist straight), q_init itself during the q_init holds.
//
// Sensors:
// - IMU (imu_rate_hz): arm::ArmbandOrientation of each armband with its mounting (heading of the
//   armband's world frame + roll about the segment), heading drifting at
//   heading_drift_deg_per_min, times a seeded random rotation of orientation_noise_deg RMS angle.
//   Gyro: the noise-free, drift-free orientation's body rate (deg/s in the CSV). Accelerometer:
//   specific force (acceleration of the armband's position minus gravity) in the sensor frame (g
//   in the CSV): 1 g along the sensor's up axis at rest.
// - EMG (emg_rate_hz): real Myo samples of deploy/data/myo-readings (MIT licence, copied into
//   the output): rest = consecutive samples of 0.txt (rest throughout); activation m in [0, 1]
//   adds round(m * mvc_gain * g * a) to every channel, a = consecutive samples of the 'fist'
//   (label 7) segments of 7.txt (0.5 s trimmed at each label change), g = EmgSource::active_gain
//   (amplitude made stationary at 1 s), clamped to int8. The two
//   channels with the highest fist-vs-rest RMS contrast play biceps and triceps.
// - Robot state (robot_rate_hz): handle pose = palm (frame 7) pose * handle_in_palm, expressed
//   in the robot base (robot_base_in_shoulder, identity by default); velocity by central
//   differences; wrench zero-mean Gaussian noise (force of handle on hand, robot base frame).
// - truth.csv (truth_rate_hz): t,q1..q7,p,level with t [s] since start_stamp_ns, q [rad],
//   p = 2 m (spec §2.5: both muscles at fraction m of MVC), level 0 rest, 1 mid, 2 high, 3 mvc.
// Deterministic for a given seed (std::mt19937_64 streams derived from it).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "arm/arm_parameters.hpp"
#include "arm/armband_model.hpp"
#include "arm/kinematics.hpp"
#include "recording/records.hpp"

namespace tonus::recording {

enum class ActivationLevel : int { kRest = 0, kMid = 1, kHigh = 2, kMvc = 3 };

struct ArmbandSynthesis {
  std::string directory = "upper_arm";  // output subdirectory of the armband's Myo CSV set
  arm::ArmbandMounting mounting;        // heading [rad], roll [rad]
  double position_fraction = 0.5;       // where it sits along its segment, from the proximal
                                        // joint [1] (accelerometer lever arm)
  // rad, a wearing error: the band turned about its segment's DH z axis (the elbow flexion axis
  // for the upper arm) before the mounting: pi = worn the other way round (sensor x towards the
  // proximal joint), a few degrees = off the segment axis. At q_init both are invisible to the
  // hold (issue 13; the posture service's check posture sees them). 0: the model exactly.
  double mount_turn_rad = 0.0;
};

struct SynthesisOptions {
  std::string output_dir;                     // created if missing; existing files are replaced
  std::string myo_readings_dir;               // e.g. deploy/data/myo-readings (holds LICENSE and
                                              // right-10000-1/{0,7}.txt); required
  std::string myo_session = "right-10000-1";  // session subdirectory of myo_readings_dir
  uint64_t seed = 12345;
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();

  Eigen::Vector2d p5{0.1, 0.3};     // m, base frame, shoulder height (the lead may adjust)
  Eigen::Vector2d p7{0.2, 0.2};     // m
  double calibration_hold_s = 3.0;  // s at q_init, rest (sensor-to-segment calibration)
  double mvc_s = 2.0;               // s at q_init, maximal co-contraction (MVC calibration)
  double settle_s = 1.0;            // s at q_init, rest, after the MVC
  // s at the check posture (the posture service's second reference posture, calibration.check),
  // reached from q_init and left back to it by minimum-jerk joint moves of move_s each, after the
  // settle phase; 0: no check phase (the bundled session).
  double check_hold_s = 0.0;
  arm::JointVector check_posture = DefaultCheckPosture();  // rad
  double move_s = 1.5;                                     // s per minimum-jerk move
  double hold_s = 1.0;                                     // s per hold at P5 / P7
  int repetitions = 3;                                     // P5 -> P7 -> P5 cycles
  std::vector<ActivationLevel> levels = {ActivationLevel::kRest, ActivationLevel::kMid,
                                         ActivationLevel::kHigh};  // per repetition, cycled
  double mid_activation = 0.3;   // fraction of MVC of level mid [1]
  double high_activation = 0.7;  // fraction of MVC of level high [1]
  double mvc_gain = 1.0;         // scale of the real fist samples that counts as MVC [1]
  std::array<int, 2> emg_channels = {-1, -1};  // 0-based (biceps, triceps) channels to report;
                                               // -1: highest fist-vs-rest contrast
  // Pods the upper armband is worn turned by (0..7): material channel c is written to channel
  // (c + shift) % 8 of the upper_arm set, so the muscles' channels move with it (a subject's
  // band is never placed like the recording's). 0: the material's order (the bundled session).
  int emg_pod_shift = 0;

  double emg_rate_hz = 200.0;                    // Myo EMG
  double imu_rate_hz = 50.0;                     // Myo orientation / accel / gyro
  double robot_rate_hz = 200.0;                  // robot state, 100..500
  double truth_rate_hz = 100.0;                  // truth.csv
  int64_t start_stamp_ns = 1700000000000000000;  // ns since epoch of the first sample

  ArmbandSynthesis upper{"upper_arm", {0.6, 0.2}, 0.5};
  ArmbandSynthesis forearm{"forearm", {-0.9, -0.3}, 0.3};
  double orientation_noise_deg = 0.3;      // RMS rotation angle of the orientation noise [deg]
  double heading_drift_deg_per_min = 0.0;  // heading drift of both armbands [deg/min]
  double accel_noise_g = 0.005;            // per-axis std [g]
  double gyro_noise_dps = 0.3;             // per-axis std [deg/s]
  double force_noise_n = 0.2;              // per-axis std [N]
  double torque_noise_nm = 0.02;           // per-axis std [N m]
  Eigen::Isometry3d robot_base_in_shoulder = Eigen::Isometry3d::Identity();  // robot base pose
                                                                             // in the base frame
  Eigen::Isometry3d handle_in_palm = Eigen::Isometry3d::Identity();  // handle pose in frame 7

  bool IsValid(std::string* why) const;

  // q_init with the upper arm lowered 40 deg (q2 = -0.7 rad) and turned about its axis so the
  // forearm points ~43 deg up (q3 = pi/2 + 1.1 rad): docs/posture.md's check posture.
  static arm::JointVector DefaultCheckPosture() {
    arm::JointVector q = arm::InitialConfiguration();
    q[1] = -0.7;
    q[2] += 1.1;
    return q;
  }
};

// One phase of the scenario.
struct SynthesisPhase {
  std::string name;      // calibration, mvc, settle, approach, hold_p5, to_p7, hold_p7, ...
  double start_s = 0.0;  // s since start
  double end_s = 0.0;
  ActivationLevel level = ActivationLevel::kRest;
  int repetition = -1;                             // -1 outside the repetitions
  bool at_reference = false;                       // posture is q_init
  Eigen::Vector2d from = Eigen::Vector2d::Zero();  // palm [m], start of the phase
  Eigen::Vector2d to = Eigen::Vector2d::Zero();    // palm [m], end (== from for holds)
  // Joint-space phase (the check posture and the moves to and from it): q by minimum jerk from
  // q_from to q_to; from/to are then q_init's palm (informational).
  bool joint_space = false;
  arm::JointVector q_from = arm::JointVector::Zero();  // rad
  arm::JointVector q_to = arm::JointVector::Zero();    // rad
};

struct SessionScenario {
  std::vector<SynthesisPhase> phases;
  double duration_s = 0.0;
};

// Throws std::invalid_argument (IsValid message) or std::runtime_error (unreachable P5/P7).
SessionScenario BuildScenario(const SynthesisOptions& options);

// The scenario at time t [s] (clamped to [0, duration]).
struct ScenarioState {
  const SynthesisPhase* phase = nullptr;
  Eigen::Vector2d palm = Eigen::Vector2d::Zero();  // target palm position [m]
  double activation = 0.0;                         // fraction of MVC [1]
  arm::JointVector q = arm::JointVector::Zero();   // posture [rad]
};
ScenarioState EvaluateScenario(const SessionScenario& scenario, const SynthesisOptions& options,
                               double t_s);

// Minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau clamped to [0, 1].
double MinimumJerk(double tau);

// Real EMG material and the channel choice.
struct EmgSource {
  std::vector<std::array<int8_t, kEmgChannels>> rest;    // 0.txt samples
  std::vector<std::array<int8_t, kEmgChannels>> active;  // 7.txt fist samples, trimmed
  // Per active sample and channel: RMS of the whole fist material / its RMS over the 1 s
  // (centred, cyclic) around the sample. The real fists vary in strength by tens of percent
  // between segments; applied to `active` it makes "activation m" mean m times one stationary
  // MVC amplitude, so the truth p = 2m holds for envelopes (issue 13), not only on average.
  std::vector<std::array<double, kEmgChannels>> active_gain;
  std::array<double, kEmgChannels> contrast{};  // RMS(fist) / RMS(rest of 7.txt) per channel
  std::array<int, 2> channels{};                // two highest contrasts, highest first
};
// Throws core::InputError naming the file and line for unreadable input.
EmgSource LoadEmgSource(const std::string& session_dir);

struct SynthesisSummary {
  std::string upper_dir, forearm_dir;  // the Myo CSV sets (prefix "")
  std::string robot_state_csv, truth_csv, session_yaml, license;
  std::array<int, 2> emg_channels{};  // biceps, triceps (0-based; emg<c+1> in the CSV)
  std::array<double, kEmgChannels> contrast{};
  std::size_t emg_samples = 0, imu_samples = 0, robot_samples = 0, truth_samples = 0;  // per
                                                                                       // armband
  SessionScenario scenario;
};

// Writes the session into options.output_dir (see the file comment). Throws on bad options or I/O.
SynthesisSummary SynthesizeSession(const SynthesisOptions& options);

}  // namespace tonus::recording
