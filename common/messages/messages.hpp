// Plain message structs of every Tonus topic (spec §1, §3). No DDS here: the maths libraries,
// the offline tool and the tests use these; common/dds converts them to and from the types that
// fastddsgen generates from idl/*.idl (field for field, same order, same widths).
//
// Conventions of every struct:
//  - stamp_ns: sensor time of this message, int64 nanoseconds (the clock of the sensor sample
//    stream, e.g. the acquisition host's steady clock, or the recording's time on replay).
//  - source_stamp_ns: stamp_ns of the sensor sample this message derives from (equal to
//    stamp_ns for raw sensor samples), so latency can be measured anywhere in the pipeline.
//  - Matrices are fixed arrays, row-major, SI units; quaternions are (x, y, z, w).
//  - Base frame = shoulder centre, z up, x to the subject's right, y forward (spec §2.1).
// Every struct is trivially copyable and fixed-size: copying one allocates nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

namespace tonus::msg {

// A bounded, NUL-terminated text field (IDL string<N>). Fixed storage, no allocation.
template <std::size_t N>
struct BoundedString {
  static constexpr std::size_t kMaxLength = N;  // characters, without the terminating NUL
  std::array<char, N + 1> data{};

  // Copies text, truncated to N characters; returns false when it had to truncate.
  bool Set(std::string_view text) {
    const std::size_t n = text.size() < N ? text.size() : N;
    for (std::size_t i = 0; i < n; ++i) data[i] = text[i];
    for (std::size_t i = n; i <= N; ++i) data[i] = '\0';
    return n == text.size();
  }
  std::string_view View() const {
    std::size_t n = 0;
    while (n < N && data[n] != '\0') ++n;
    return std::string_view(data.data(), n);
  }
  std::string Str() const { return std::string(View()); }
};

template <std::size_t N>
bool operator==(const BoundedString<N>& a, const BoundedString<N>& b) {
  return a.View() == b.View();
}
template <std::size_t N>
bool operator!=(const BoundedString<N>& a, const BoundedString<N>& b) {
  return !(a == b);
}

// Which Myo armband a sample comes from.
enum class Armband : uint8_t { kUpperArm = 0, kForearm = 1 };

// rt/tonus/myo/emg — one raw EMG sample of one armband (Myo: 8 channels, ~200 Hz).
struct EmgSample {
  int64_t stamp_ns = 0;         // ns, sensor time of this sample
  int64_t source_stamp_ns = 0;  // ns, = stamp_ns for a raw sample
  uint8_t armband = 0;          // 0 upper arm, 1 forearm (Armband)
  uint32_t seq = 0;  // per-armband sample counter, wraps; gaps = lost samples ("sequence" is an
                     // IDL keyword)
  std::array<int8_t, 8> emg{};  // raw ADC counts, -128..127, channels 1..8 of the armband
};

// rt/tonus/myo/imu — one IMU sample of one armband (Myo: ~50 Hz).
struct ImuSample {
  int64_t stamp_ns = 0;                           // ns, sensor time
  int64_t source_stamp_ns = 0;                    // ns, = stamp_ns for a raw sample
  uint8_t armband = 0;                            // 0 upper arm, 1 forearm (Armband)
  uint32_t seq = 0;                               // per-armband sample counter
  std::array<double, 4> orientation{0, 0, 0, 1};  // unit quaternion (x, y, z, w): armband
                                                  // frame in the armband's own (drifting)
                                                  // world frame
  std::array<double, 3> accel{};                  // m/s^2, armband frame (Myo gives g: x 9.81)
  std::array<double, 3> gyro{};                   // rad/s, armband frame (Myo gives deg/s)
};

// Frame in which RobotState::wrench is expressed.
enum class WrenchFrame : uint8_t { kBase = 0, kSensor = 1 };

// rt/tonus/robot/state — robot end-effector state (robot driver or simulator).
struct RobotState {
  int64_t stamp_ns = 0;                           // ns, sensor time of the robot state
  int64_t source_stamp_ns = 0;                    // ns, = stamp_ns for a raw sample
  std::array<double, 3> position{};               // m, end effector in the robot base frame
  std::array<double, 4> orientation{0, 0, 0, 1};  // quaternion (x, y, z, w), robot base frame
  std::array<double, 3> linear_velocity{};        // m/s, robot base frame
  std::array<double, 6> wrench{};                 // F/T sensor: (fx, fy, fz) N, (tx, ty, tz) N m,
                                                  // force the handle applies on the hand
  uint8_t wrench_frame = 0;                       // frame of wrench (WrenchFrame): 0 robot base
                                                  // frame, 1 F/T sensor frame
};

// Reasons in ArmPosture::flags; each is one bit. Some invalidate the posture (kInvalidating),
// the others are informational.
enum PostureFlag : uint32_t {
  kPostureStaleUpperImu = 1u << 0,      // upper-arm IMU older than the configured age
  kPostureStaleForearmImu = 1u << 1,    // forearm IMU older than the configured age
  kPostureNonUnitQuaternion = 1u << 2,  // | |q| - 1 | > 1e-3 on an input quaternion
  kPostureNotFinite = 1u << 3,          // NaN or inf in an input or in the result
  kPostureWristAtReference = 1u << 4,   // no robot state: q6, q7 held at the reference posture
  kPostureNotCalibrated = 1u << 5,      // no sensor-to-segment calibration yet
  kPostureShoulderSingular = 1u << 6,   // r along joint 1's axis: q1 held, q3 absorbs it
  kPostureElbowStraight = 1u << 7,      // alpha ~ pi: arm plane normal l held
  kPostureStaleRobotState = 1u << 8,    // robot state older than the configured age
};
inline constexpr uint32_t kPostureInvalidating = kPostureStaleUpperImu | kPostureStaleForearmImu |
                                                 kPostureNonUnitQuaternion | kPostureNotFinite |
                                                 kPostureNotCalibrated;

// rt/tonus/arm/posture — the arm's joint configuration from the armbands (spec §2.4).
struct ArmPosture {
  int64_t stamp_ns = 0;           // ns, stamp of the newest input used
  int64_t source_stamp_ns = 0;    // ns, stamp of the upper-arm IMU sample it derives from
  std::array<double, 7> q{};      // rad, q1..q7 (spec §2.1 DH convention)
  std::array<double, 3> r{};      // unit upper-arm direction, base frame
  std::array<double, 3> l{};      // unit normal of the arm plane, base frame
  double alpha = 0.0;             // rad, elbow angle between upper arm and forearm (pi straight)
  std::array<double, 3> elbow{};  // m, elbow centre in the base frame
  std::array<double, 3> wrist{};  // m, wrist centre in the base frame
  uint32_t flags = 0;             // PostureFlag bits: every reason that applies
  bool valid = false;             // false when any kPostureInvalidating bit is set
};

// Co-activation level used by the damping table (hysteresis thresholds on p).
enum class Level : uint8_t { kLow = 0, kMid = 1, kHigh = 2 };

// rt/tonus/arm/coactivation — muscle co-activation from the upper-arm EMG (spec §2.5).
struct Coactivation {
  int64_t stamp_ns = 0;           // ns, stamp of the newest EMG sample used
  int64_t source_stamp_ns = 0;    // ns, stamp of the EMG sample it derives from
  double p = 0.0;                 // index p of eq. 3.20 (sum of both envelopes, fraction of MVC)
  double coc = 0.0;               // COC of eq. 4.6 (previous method's index, percent scale)
  double envelope_biceps = 0.0;   // fraction of MVC (1 = MVC)
  double envelope_triceps = 0.0;  // fraction of MVC (1 = MVC)
  uint8_t level = 0;              // 0 low, 1 mid, 2 high (Level)
  bool valid = false;             // false until a full window W_s has been seen
};

// Which estimator produced an ArmStiffness.
enum class StiffnessMethod : uint8_t { kProposed = 0, kPrevious = 1 };

// rt/tonus/arm/stiffness — endpoint stiffness (spec §2.6, §2.7).
struct ArmStiffness {
  int64_t stamp_ns = 0;         // ns
  int64_t source_stamp_ns = 0;  // ns, sensor sample it derives from
  std::array<double, 9> k{};    // N/m, 3x3 translational stiffness, row-major, base frame
  bool has_6x6 = false;         // k6 filled
  std::array<double, 36> k6{};  // 6x6 row-major, base frame, rows/cols (x, y, z, rx, ry, rz):
                                // N/m, N/rad, N m/m, N m/rad blocks
  double c = 1.0;               // size-adjusting index c(p) (spec §2.6), >= 1
  double p = 0.0;               // co-activation index used
  double manipulability = 0.0;  // sqrt(det(J J^T)) of the position Jacobian, m^3
  uint8_t method = 0;           // 0 proposed, 1 previous (StiffnessMethod)
  bool valid = false;           // inputs valid and result finite
  bool degraded = false;        // damped least squares near a singularity
};

// rt/tonus/arm/impedance — the arm's M, D, K (spec §2.8).
struct ArmImpedance {
  int64_t stamp_ns = 0;         // ns
  int64_t source_stamp_ns = 0;  // ns
  std::array<double, 9> m{};    // kg, 3x3 endpoint inertia, row-major, base frame
  std::array<double, 9> d{};    // N s/m, 3x3 endpoint damping, row-major, base frame
  std::array<double, 9> k{};    // N/m, 3x3 endpoint stiffness, row-major, base frame
  uint8_t level = 0;            // co-activation level used for D (Level)
  bool extrapolated = false;    // posture outside the calibrated region: nearest entry used
  bool valid = false;
};

// Retuner mode.
enum class AdmittanceMode : uint8_t { kAdaptive = 0, kFallback = 1 };

// rt/tonus/controller/admittance — admittance parameters for the robot (spec §2.10).
struct AdmittanceCommand {
  int64_t stamp_ns = 0;           // ns
  int64_t source_stamp_ns = 0;    // ns
  std::array<double, 9> m_d{};    // kg, 3x3 desired inertia, row-major, base frame
  std::array<double, 9> d_d{};    // N s/m, 3x3 desired damping, row-major, base frame
  std::array<double, 9> k_d{};    // N/m, 3x3 desired stiffness, row-major, base frame
  uint8_t mode = 0;               // 0 adaptive, 1 fallback (AdmittanceMode)
  BoundedString<127> reason;      // why this mode (e.g. "impedance deadline missed")
  double stability_margin = 0.0;  // stability check margin of this set (> 0 stable), see docs
  double passivity_margin = 0.0;  // min eigenvalue of D_d - 1/2 dM_d/dt, N s/m (>= 0 passive)
  // The same set in the robot base frame, A_robot = R' A R, R = robot_base_to_shoulder
  // (v_shoulder = R v_robot; retuner.yaml = posture.yaml / stiffness.yaml). Row-major.
  std::array<double, 9> m_d_robot{};  // kg
  std::array<double, 9> d_d_robot{};  // N s/m
  std::array<double, 9> k_d_robot{};  // N/m
};

// rt/tonus/calibration — everything the stiffness estimator needs (durable, late joiners get it).
struct Calibration {
  int64_t stamp_ns = 0;             // ns, when the calibration was produced
  int64_t source_stamp_ns = 0;      // ns, = stamp_ns (no sensor sample behind it)
  double upper_arm_length = 0.0;    // m, l_u
  double forearm_length = 0.0;      // m, l_l
  double hand_length = 0.0;         // m, l_h (a-offset of DH row 7: wrist to palm centre)
  double upper_arm_mass = 0.0;      // kg
  double upper_arm_com = 0.0;       // m, from the shoulder along the upper arm
  double forearm_mass = 0.0;        // kg, forearm + hand
  double forearm_com = 0.0;         // m, from the elbow along the forearm
  std::array<double, 49> kbar_j{};  // N m/rad, 7x7 joint stiffness at minimum activity, row-major
  double c1 = 0.0;                  // size-adjusting index gain (spec §2.6)
  double c2 = 0.0;                  // size-adjusting index slope, 1/index
  double p0 = 0.0;                  // index at minimum activity
  uint32_t version = 0;             // calibration counter, increases with every new one
  BoundedString<127> label;         // human-readable origin, e.g. "thesis table 4.1, 2026-12-13"
};

// rt/tonus/status — what one process reports about itself at 1 Hz and once on exit
// (services/common/status.hpp). Diagnostics, not data: replay and record ignore it.
struct ProcessStatus {
  int64_t stamp_ns = 0;         // ns since the Unix epoch (system clock) when the counts were taken
  int64_t source_stamp_ns = 0;  // ns, = stamp_ns
  BoundedString<31> process;    // process name, e.g. "stiffness", "replay", "monitor"
  uint32_t pid = 0;             // operating-system process id
  uint32_t seq = 0;             // status counter of this process, 0 first
  double uptime_s = 0.0;        // s since the process made its transport
  bool exiting = false;         // the last status, sent once on exit
  int32_t exit_code = -1;       // exit code when exiting, else -1
  // Transport totals (dds::TransportCounters), cumulative; the status topic itself not counted.
  uint64_t published = 0;
  uint64_t publish_failed = 0;
  uint64_t received = 0;
  uint64_t dropped = 0;
  uint64_t sample_lost = 0;
  uint64_t unmatched = 0;
  uint64_t listener_errors = 0;
  uint64_t events_dropped = 0;
  // Node-level counts (service::NodeCounts), cumulative; -1 = not reported by this process.
  int64_t inputs = -1;    // input samples processed
  int64_t outputs = -1;   // samples published
  int64_t invalid = -1;   // outputs flagged invalid
  int64_t failures = -1;  // failed publishes (incl. writes blocked past max_blocking_time), ...
};

// rt/tonus/myo/status — what tonus-myo reports about one armband every status period and once
// on exit (docs/acquisition.md). Diagnostics, not data: replay and record ignore it.
enum class MyoLink : uint8_t { kDown = 0, kConnecting = 1, kStreaming = 2 };
struct MyoStatus {
  int64_t stamp_ns = 0;         // ns since the Unix epoch (system clock) when the counts were taken
  int64_t source_stamp_ns = 0;  // ns, = stamp_ns
  uint8_t armband = 0;          // 0 upper arm, 1 forearm (Armband)
  BoundedString<17> address;    // "AA:BB:CC:DD:EE:FF"
  uint8_t link = 0;             // MyoLink
  int32_t battery = -1;         // percent 0..100, -1 unknown
  int32_t rssi = 0;             // dBm (negative), 0 unknown
  uint32_t seq = 0;             // status counter of this armband, 0 first
  bool exiting = false;         // the last status, sent once on exit
  double emg_rate_hz = 0.0;     // fitted EMG rate, 0 before the fit
  double imu_rate_hz = 0.0;     // fitted IMU rate, 0 before the fit
  double emg_jitter_ms = 0.0;   // ms, RMS EMG arrival delay about the fitted line
  // Cumulative since the process started.
  uint64_t emg_samples = 0;       // EMG samples published
  uint64_t imu_samples = 0;       // IMU samples published
  uint64_t emg_missing = 0;       // EMG samples known lost (seq jumps)
  uint64_t imu_missing = 0;       // IMU samples known lost
  uint64_t gaps = 0;              // stalls longer than 3 periods, EMG + IMU
  uint64_t malformed = 0;         // notifications that did not decode (skipped)
  uint64_t reconnects = 0;        // links re-established after a drop
  uint64_t connect_failures = 0;  // failed connection attempts (timeout, wrong UUIDs, ...)
};

// Every data message type, in one list (used to instantiate per-type code: replay, record).
#define TONUS_MSG_FOR_EACH_TYPE(X) \
  X(EmgSample)                     \
  X(ImuSample)                     \
  X(RobotState)                    \
  X(ArmPosture)                    \
  X(Coactivation)                  \
  X(ArmStiffness)                  \
  X(ArmImpedance)                  \
  X(AdmittanceCommand)             \
  X(Calibration)

// Every type on the wire: the data types and the diagnostics (transports, CDR, conversion).
#define TONUS_MSG_FOR_EACH_WIRE_TYPE(X) \
  TONUS_MSG_FOR_EACH_TYPE(X)            \
  X(ProcessStatus)                      \
  X(MyoStatus)

#define TONUS_MSG_CHECK_TRIVIAL(T)                                   \
  static_assert(std::is_trivially_copyable_v<T>, #T " must be POD"); \
  static_assert(std::is_standard_layout_v<T>, #T " must be standard layout");
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_MSG_CHECK_TRIVIAL)
#undef TONUS_MSG_CHECK_TRIVIAL

// Field-wise equality (exact, NaN != NaN as for doubles). Declared for every type.
#define TONUS_MSG_DECLARE_EQ(T)            \
  bool operator==(const T& a, const T& b); \
  inline bool operator!=(const T& a, const T& b) { return !(a == b); }
TONUS_MSG_FOR_EACH_WIRE_TYPE(TONUS_MSG_DECLARE_EQ)
#undef TONUS_MSG_DECLARE_EQ

// Names of the bits set in a PostureFlag mask, comma-separated, e.g. "stale_upper_imu,nan".
std::string PostureFlagNames(uint32_t flags);

}  // namespace tonus::msg
