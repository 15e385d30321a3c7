#pragma once
// tonus-retuner node: arm/impedance (+ robot/state, monitored) -> controller/admittance through
// admittance::Retuner (spec §2.10), stepped at the servo rate (1 kHz) on the steady clock and
// published every `publish_every`-th step (100 Hz). LinkStatus from DDS events on arm/impedance:
// deadline missed -> kDeadlineMissed; liveliness lost or unmatched with no writer left ->
// kPublisherLost; both cleared by the next impedance sample. Staleness is measured on the steady
// clock of ARRIVAL (each estimate is re-stamped with its arrival time before Step): the stamps of
// a replay are sensor time and say nothing about the link's health now.
// mode: replay (default) is the above. mode: live: the loop also wakes when a sample arrives
// (condition variable, not the 1 ms sleep) and steps at once, and a step that took a new
// impedance is published (at most live_max_publish_hz), besides every publish_every-th step.
// Every published step runs the same exact check and segment limit as in replay mode.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "admittance/link_delay.hpp"
#include "admittance/retuner.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"

namespace tonus::retuner_service {

struct RetunerNodeConfig {
  admittance::RetunerConfig retuner;  // law, bounds, rates, fail-safe: docs/admittance.md
  double servo_rate_hz = 1000.0;      // Hz, Step() rate (the passivity condition uses its period)
  int publish_every = 10;             // steps per published command (1 kHz / 10 = 100 Hz)
  service::PairingMode mode = service::PairingMode::kReplay;  // mode: replay | live (above)
  // Hz, live mode: most commands per second published for new impedances (the posture rate is
  // ~50 Hz; a burst is published at this rate, the newest estimate winning).
  double live_max_publish_hz = 250.0;
  double robot_state_max_age_s = 0.1;  // s, robot/state older than this is logged as stale
  // The robot state's age at arrival (system clock - its stamp) is the measured link delay the
  // stability check adds to retuner.stability.loop_delay_s (admittance/link_delay.hpp).
  admittance::LinkDelayConfig link_delay;
  // Rotation robot base -> arm base (shoulder) frame, quaternion (x, y, z, w), v_shoulder =
  // R v_robot: the same value as posture.yaml / stiffness.yaml. The command is published in
  // both frames (m_d_robot, d_d_robot, k_d_robot = R' A R).
  std::array<double, 4> robot_base_to_shoulder_rotation{0, 0, 0, 1};
  bool IsValid(std::string* why) const;
};

struct RetunerNodeCounters {
  uint64_t steps = 0;
  uint64_t published = 0;
  uint64_t publish_failures = 0;
  uint64_t impedances = 0;          // impedance samples taken
  uint64_t impedances_skipped = 0;  // superseded within one step (only the newest is used)
  uint64_t deadline_events = 0;
  uint64_t lost_events = 0;  // liveliness lost / unmatched events that set kPublisherLost
  uint64_t robot_states = 0;
  double link_delay_s = 0.0;        // s, the measured link delay the last step's check added
  uint64_t live_steps = 0;          // live mode: steps run at an arrival, between the servo steps
  uint64_t live_published = 0;      // live mode: commands published for a new impedance
  uint64_t overruns = 0;            // steps more than 5 periods late (timer reset)
  uint64_t checked_steps = 0;       // retuner steps that ran the exact check (the published ones)
  uint64_t unstable_steps = 0;      // checked retuner steps with stability_ok = false
  uint64_t unstable_published = 0;  // published sets that failed the check (limited segments)
  uint64_t segment_limited = 0;     // published sets held back for segment passivity
  double min_segment_passivity = 1e300;  // N s/m, min published passivity_margin
};

// What the last published command was built from, for tests and logs.
struct PublishedSet {
  int64_t steady_ns = 0;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
};

class RetunerNode {
 public:
  RetunerNode(const RetunerNodeConfig& config, dds::Transport& transport,
              const dds::EndpointOptions& endpoint);

  // Timer loop at servo_rate_hz on the steady clock (sleep_until) until shutdown; returns 0.
  // Servo loop until shutdown; returns 0. `counts` (may be null): inputs = impedance samples
  // taken, outputs = commands published, invalid = published sets that failed the stability
  // check (held-back segments), failures = writes DDS refused.
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  // One servo step at now_ns (steady clock, ns): takes the events and samples queued so far
  // (their arrival time = now_ns), steps the retuner, publishes every publish_every-th step (live
  // mode also a step with a new impedance, rate-limited). Returns the retuner's command of this
  // step. Live mode: a now_ns not after the previous step's is ignored (previous command returned).
  const admittance::AdmittanceCommand& Tick(int64_t now_ns);
  // Live mode: whether an impedance arrived since the last Tick took them.
  bool ImpedanceWaiting() const;

  admittance::LinkStatus link() const;
  const RetunerNodeCounters& counters() const { return counters_; }
  const RetunerNodeConfig& config() const { return config_; }

  // The message for a command (exposed for tests): mode adaptive only when the retuner is
  // adaptive (startup and fallback -> fallback), reason "<reason>: <text>".
  static msg::AdmittanceCommand ToMessage(const admittance::AdmittanceCommand& cmd,
                                          const admittance::RetunerConfig& config,
                                          int64_t stamp_ns);
  // Passivity of the linearly interpolated segment between two published sets T s apart:
  // min over both ends of lambda_min(D - (M_b - M_a)/(2T)). The condition is affine in the
  // interpolation parameter, so holding at both ends holds on the whole segment (N s/m).
  // Fills out's *_robot matrices from its shoulder-frame ones: A_robot = R' A R, R from the
  // quaternion (x, y, z, w) robot_base_to_shoulder_rotation.
  static void FillRobotFrame(const std::array<double, 4>& robot_base_to_shoulder,
                             msg::AdmittanceCommand* out);
  static double SegmentPassivity(const PublishedSet& a, const PublishedSet& b);
  // Replaces b's set by a + s (b - a) with the largest s in [0, 1] for which the segment a -> b
  // keeps lambda_min(D - (M_b - M_a)/(2T)) >= (1 - fraction) lambda of D_a at both ends; returns
  // s. A convex combination of two sets within the linear bounds stays within them.
  static double LimitSegment(const PublishedSet& a, PublishedSet* b, double fraction);

 private:
  void DrainEvents();

  RetunerNodeConfig config_;
  dds::Transport& transport_;
  admittance::Retuner retuner_;
  admittance::LinkDelayEstimator link_delay_;
  std::unique_ptr<dds::Subscriber<msg::ArmImpedance>> impedance_sub_;
  std::unique_ptr<dds::Subscriber<msg::RobotState>> robot_sub_;
  std::unique_ptr<dds::Publisher<msg::AdmittanceCommand>> publisher_;
  bool deadline_missed_ = false;
  bool publisher_lost_ = false;
  int64_t last_robot_arrival_ns_ = 0;
  bool robot_seen_ = false;
  bool robot_stale_logged_ = false;
  admittance::AdmittanceCommand last_cmd_;
  PublishedSet last_published_;
  bool published_once_ = false;
  int since_publish_ = 0;
  int64_t last_tick_ns_ = 0;
  bool ticked_ = false;
  int64_t last_live_publish_ns_ = 0;  // live: the last command published for a new impedance
  bool live_published_once_ = false;
  bool unpublished_impedance_ = false;  // live: taken, not yet published (rate limit)
  uint64_t impedances_at_tick_ = 0;     // impedance_sub_ received count when last taken
  admittance::Mode last_mode_ = admittance::Mode::kStartup;
  admittance::Reason last_reason_ = admittance::Reason::kNoEstimateYet;
  RetunerNodeCounters counters_;
};

}  // namespace tonus::retuner_service
