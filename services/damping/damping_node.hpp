#pragma once
// tonus-damping node: arm/stiffness + arm/posture + arm/coactivation (+ calibration for the arm
// lengths) -> arm/impedance (spec §2.8). D_H from the damping table (damping::DampingLookup) at
// the hand position (forward kinematics of the posture, palm centre) or joint vector, for the
// co-activation level of the coactivation message (hysteresis is upstream); M_H constant from
// the table; K = the stiffness. Pairing by sensor time, see docs/services-control.md (mode:
// replay, the default). mode: live: each stiffness is published as it is taken, with the posture
// of its stamp (else the newest older) and the newest coactivation (|stamp difference| bounded
// by max_coactivation_age_s).

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "arm/arm_parameters.hpp"
#include "arm/kinematics.hpp"
#include "damping/table.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "services/common/pairing_mode.hpp"
#include "services/common/service.hpp"
#include "services/stiffness/stamp_ring.hpp"

namespace tonus::damping_service {

struct DampingNodeConfig {
  service::PairingMode mode = service::PairingMode::kReplay;  // mode: replay | live (above)
  damping::LookupOptions lookup;  // space (hand|joint), k, power, radius: see damping/table.hpp
  // Arm for the forward kinematics of the hand position [m]; replaced by the lengths of the
  // `calibration` topic when arm_from_calibration (the stiffness used the same arm).
  arm::ArmParameters arm = arm::ArmParameters::ThesisSubject();
  bool arm_from_calibration = true;
  // Pairing (as in the stiffness service): a stiffness waits at most this long (sensor time)
  // for the posture and coactivation streams to pass its stamp.
  double max_hold_s = 0.2;
  double max_coactivation_age_s = 0.1;  // s, older (live: farther) paired coactivation -> invalid
  int pending_capacity = 64;
  int posture_ring = 1024;       // 50 Hz: 20 s (a lossless replay can run postures ~5 s ahead)
  int coactivation_ring = 4096;  // 200 Hz: 20 s (the post-MVC burst of a lossless replay)
  bool IsValid(std::string* why) const;
};

struct DampingNodeCounters {
  uint64_t stiffness = 0;
  uint64_t published = 0;
  uint64_t published_invalid = 0;
  uint64_t extrapolated = 0;
  uint64_t no_posture = 0;  // no posture with the stiffness' stamp (nearest older used)
  uint64_t timed_out_pairs = 0;
  uint64_t publish_failures = 0;
};

class DampingNode {
 public:
  // The table is validated here (throws std::invalid_argument naming the problem).
  DampingNode(const DampingNodeConfig& config, damping::DampingTable table,
              dds::Transport& transport, const dds::EndpointOptions& endpoint);

  // `counts` (optional): node-level counts for the status topic (service::NodeCounts).
  int Run(service::ShutdownFlag shutdown, service::NodeCounts* counts = nullptr);
  std::size_t ProcessPending();  // returns impedances published
  void Flush() { Release(true); }
  const DampingNodeCounters& counters() const { return counters_; }
  const arm::ArmParameters& arm() const { return arm_; }

 private:
  // Postures and coactivations into their rings (lossless: without dropping a needed one).
  void TakeInputs();
  void Release(bool flush_all);
  void Emit(const msg::ArmStiffness& stiffness);

  DampingNodeConfig config_;
  dds::Transport& transport_;
  damping::DampingLookup lookup_;
  arm::ArmParameters arm_;
  arm::ArmFrames frames_;
  damping::DampingLookupResult result_;
  std::unique_ptr<dds::Subscriber<msg::ArmStiffness>> stiffness_sub_;
  std::unique_ptr<dds::Subscriber<msg::ArmPosture>> posture_sub_;
  std::unique_ptr<dds::Subscriber<msg::Coactivation>> coactivation_sub_;
  std::unique_ptr<dds::Subscriber<msg::Calibration>> calibration_sub_;
  std::unique_ptr<dds::Publisher<msg::ArmImpedance>> publisher_;
  service::StampRing<msg::ArmPosture> postures_;
  service::StampRing<msg::Coactivation> coactivations_;
  service::StampRing<msg::ArmStiffness> pending_;
  int64_t newest_stiffness_stamp_ = 0;
  // Stamp of the last stiffness paired (ns): older inputs a newer one stands in for may go.
  int64_t released_stamp_ = std::numeric_limits<int64_t>::min();
  bool lossless_ = false;  // backpressure endpoints (--lossless): never time a pairing out
  bool calibration_applied_ = false;  // an arm from the calibration topic is in use
  bool waiting_logged_ = false;
  DampingNodeCounters counters_;
  std::size_t published_this_call_ = 0;
};

}  // namespace tonus::damping_service
