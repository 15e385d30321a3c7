#include "services/stiffness/stiffness_node.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "services/calibration/calibration_message.hpp"

namespace tonus::stiffness_service {

bool StiffnessNodeConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  if (!(std::isfinite(max_wrench_age_s) && max_wrench_age_s > 0))
    m << "max_wrench_age_s = " << max_wrench_age_s << " must be > 0";
  else if (const double n =
               std::sqrt(robot_base_to_shoulder_rotation[0] * robot_base_to_shoulder_rotation[0] +
                         robot_base_to_shoulder_rotation[1] * robot_base_to_shoulder_rotation[1] +
                         robot_base_to_shoulder_rotation[2] * robot_base_to_shoulder_rotation[2] +
                         robot_base_to_shoulder_rotation[3] * robot_base_to_shoulder_rotation[3]);
           !(std::abs(n - 1.0) <= 1e-6))
    m << "robot_base_to_shoulder_rotation norm = " << n << " must be 1 (within 1e-6)";
  else if (!(std::isfinite(max_hold_s) && max_hold_s >= 0 && max_hold_s <= 10))
    m << "pairing.max_hold_s = " << max_hold_s << " must be in [0, 10] s";
  else if (!(std::isfinite(max_coactivation_age_s) && max_coactivation_age_s > 0))
    m << "pairing.max_coactivation_age_s = " << max_coactivation_age_s << " must be > 0";
  else if (pending_capacity < 1 || pending_capacity > 100000)
    m << "pairing.pending_capacity = " << pending_capacity << " must be in [1, 100000]";
  else if (coactivation_ring < 1 || coactivation_ring > 100000)
    m << "pairing.coactivation_ring = " << coactivation_ring << " must be in [1, 100000]";
  else if (robot_state_ring < 1 || robot_state_ring > 100000)
    m << "pairing.robot_state_ring = " << robot_state_ring << " must be in [1, 100000]";
  else
    return true;
  if (why) *why = m.str();
  return false;
}

namespace {

int64_t ToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

}  // namespace

StiffnessNode::StiffnessNode(const StiffnessNodeConfig& config, dds::Transport& transport,
                             const dds::EndpointOptions& endpoint,
                             std::optional<calibration::CalibrationFile> calibration)
    : config_(config),
      transport_(transport),
      previous_(config.previous_table.empty()
                    ? stiffness::PreviousMethodCoefficients::Thesis()
                    : stiffness::PreviousMethodCoefficients::FromCsv(config.previous_table)),
      coactivations_(static_cast<std::size_t>(config.coactivation_ring)),
      robot_states_(static_cast<std::size_t>(config.robot_state_ring)),
      pending_(static_cast<std::size_t>(config.pending_capacity)),
      lossless_(endpoint.overflow == dds::Overflow::kBackpressure) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument(why);
  auto options = [&endpoint](std::size_t capacity) {
    dds::EndpointOptions o = endpoint;
    o.queue_capacity = std::max(o.queue_capacity, capacity);
    return o;
  };
  posture_sub_ = transport.CreateSubscriber<msg::ArmPosture>(options(64));
  coactivation_sub_ = transport.CreateSubscriber<msg::Coactivation>(options(256));
  if (config_.use_robot_wrench)
    robot_sub_ = transport.CreateSubscriber<msg::RobotState>(options(256));
  publisher_ = transport.CreatePublisher<msg::ArmStiffness>(endpoint);
  if (calibration) {
    ApplyCalibration(*calibration, "file");
  } else {
    // The calibration is never replayed at replay speed: its own profile (transient local).
    dds::EndpointOptions c;
    c.queue_capacity = 4;
    calibration_sub_ = transport.CreateSubscriber<msg::Calibration>(c);
    spdlog::info("waiting for a calibration on {}", msg::kTopicCalibration);
  }
}

std::string StiffnessNode::ArmMismatch(const arm::ArmParameters& arm) const {
  if (!posture_arm_known_) return "";
  const struct {
    const char* name;
    double calibration, posture;
  } lengths[] = {{"upper_arm_length", arm.upper_arm_length, posture_upper_arm_m_},
                 {"forearm_length", arm.forearm_length, posture_forearm_m_}};
  for (const auto& l : lengths)
    if (!(std::abs(l.calibration - l.posture) <= 1e-6)) {
      std::ostringstream s;
      s.precision(10);
      s << "arm." << l.name << " = " << l.calibration
        << " m differs from the posture service's arm (" << l.posture
        << " m, from its postures' elbow and wrist; tolerance 1e-6 m)";
      return s.str();
    }
  return "";
}

void StiffnessNode::LearnPostureArm(const msg::ArmPosture& posture) {
  if (posture_arm_known_ || !posture.valid) return;
  const Eigen::Vector3d elbow(posture.elbow[0], posture.elbow[1], posture.elbow[2]);
  const Eigen::Vector3d wrist(posture.wrist[0], posture.wrist[1], posture.wrist[2]);
  const double lu = elbow.norm(), lf = (wrist - elbow).norm();
  if (!(lu >= 0.15 && lu <= 0.50 && lf >= 0.12 && lf <= 0.40)) return;
  posture_arm_known_ = true;
  posture_upper_arm_m_ = lu;
  posture_forearm_m_ = lf;
  if (estimator_ != nullptr) {
    const std::string mismatch = ArmMismatch(applied_arm_);
    if (!mismatch.empty()) {
      // Applied before any posture told the arm: its numbers are another person's.
      applied_arm_mismatch_ = true;
      spdlog::error(
          "calibration in use: {}: every stiffness is published invalid until a "
          "calibration of this arm arrives",
          mismatch);
    }
  }
}

void StiffnessNode::ApplyCalibration(const calibration::CalibrationFile& cal,
                                     const std::string& origin) {
  stiffness::ProposedModel model = cal.model;
  model.options.compute_6x6 = config_.compute_6x6;
  std::string why;
  if (!model.IsValid(&why)) {
    ++counters_.rejected_calibrations;
    spdlog::error("calibration from {} rejected: {}", origin, why);
    return;
  }
  // Re-checked against the posture service's arm whenever one arrives (issue 13: the posture
  // service's --calibration check sees only the file at its start).
  const std::string mismatch = ArmMismatch(model.arm);
  if (!mismatch.empty()) {
    ++counters_.rejected_calibrations;
    spdlog::error(
        "calibration '{}' from {} rejected: {}; {}", cal.label, origin, mismatch,
        estimator_ != nullptr ? "the previous calibration is kept" : "still no calibration");
    return;
  }
  try {
    estimator_ = std::make_unique<stiffness::StiffnessEstimator>(model, config_.method, previous_);
    applied_arm_ = model.arm;
    applied_arm_mismatch_ = false;
    ++counters_.calibrations;
    spdlog::info("calibration '{}' from {} applied (method {})", cal.label, origin,
                 stiffness::MethodName(config_.method));
  } catch (const std::exception& e) {
    ++counters_.rejected_calibrations;
    spdlog::error("calibration from {} rejected: {}", origin, e.what());
  }
}

std::size_t StiffnessNode::ProcessPending() {
  published_this_call_ = 0;
  if (calibration_sub_) {
    msg::Calibration c;
    while (calibration_sub_->Take(&c)) {
      if (estimator_ != nullptr && c.version == calibration_version_) continue;  // re-sent
      calibration_version_ = c.version;
      ApplyCalibration(calibration::FromMessage(c),
                       "topic (version " + std::to_string(c.version) + ")");
    }
  }
  TakeInputs();
  if (lossless_) {
    // Lossless replay: a posture waits for its coactivation however long that takes (the
    // coactivation service holds its stream back until the MVC phase is over); while the hold
    // queue is full, postures stay in the middleware's keep-all history (backpressure).
    Release(false);
    msg::ArmPosture p;
    while (pending_.size() < pending_.capacity() && posture_sub_->Take(&p)) {
      OnPosture(p);
      Release(false);
      TakeInputs();  // what was released may have made room in the coactivation ring
      Release(false);
    }
    TakeInputs();
  } else {
    posture_sub_->Drain([this](const msg::ArmPosture& p) { OnPosture(p); });
  }
  Release(false);
  return published_this_call_;
}

void StiffnessNode::TakeInputs() {
  // Lossless: nothing a posture still to come pairs with leaves the ring (stamp_ring.hpp).
  service::FeedRing(&coactivations_, coactivation_sub_.get(), lossless_, released_stamp_);
  // Robot states stay drained: their writer (tonus-robotsim) is a live 1 kHz stream whose
  // samples a held-back reader would only see dropped.
  if (robot_sub_) robot_sub_->Drain([this](const msg::RobotState& s) { robot_states_.Insert(s); });
}

void StiffnessNode::OnPosture(const msg::ArmPosture& posture) {
  ++counters_.postures;
  LearnPostureArm(posture);
  if (config_.mode == service::PairingMode::kLive) {  // never held: the newest inputs now
    Emit(posture);
    return;
  }
  if (!any_posture_ || posture.stamp_ns > newest_posture_stamp_)
    newest_posture_stamp_ = posture.stamp_ns;
  any_posture_ = true;
  // A full hold queue releases its oldest posture now (paired with what there is).
  if (pending_.size() == pending_.capacity()) {
    ++counters_.timed_out_pairs;
    Emit(pending_.oldest());
    pending_.PopOldest();
  }
  pending_.Insert(posture);
}

void StiffnessNode::Release(bool flush_all) {
  const int64_t hold_ns = ToNs(config_.max_hold_s);
  while (!pending_.empty()) {
    const msg::ArmPosture& p = pending_.oldest();
    const bool complete = !coactivations_.empty() && coactivations_.newest_stamp() >= p.stamp_ns &&
                          (!config_.use_robot_wrench ||
                           (!robot_states_.empty() && robot_states_.newest_stamp() >= p.stamp_ns));
    const bool timed_out = !lossless_ && newest_posture_stamp_ - p.stamp_ns > hold_ns;
    if (!(complete || timed_out || flush_all)) break;
    if (!complete) ++counters_.timed_out_pairs;
    Emit(p);
    pending_.PopOldest();
  }
}

void StiffnessNode::Emit(const msg::ArmPosture& posture) {
  released_stamp_ = std::max(released_stamp_, posture.stamp_ns);
  if (estimator_ == nullptr) {
    ++counters_.dropped_no_calibration;
    const int64_t now = dds::SteadyNowNs();
    if (now - last_warn_ns_ > 1'000'000'000) {
      last_warn_ns_ = now;
      spdlog::warn("no calibration yet: {} posture(s) dropped so far",
                   counters_.dropped_no_calibration);
    }
    return;
  }
  msg::ArmStiffness out;
  out.stamp_ns = posture.stamp_ns;
  out.source_stamp_ns = posture.source_stamp_ns;
  out.method = static_cast<uint8_t>(config_.method);
  out.has_6x6 = config_.compute_6x6;
  const bool live = config_.mode == service::PairingMode::kLive;
  // Live: the newest coactivation, whichever side of the posture's stamp it is on.
  const msg::Coactivation* c = service::Paired(coactivations_, posture.stamp_ns, live);
  bool inputs_ok = posture.valid && c != nullptr && c->valid &&
                   service::PairedAgeWithin(posture.stamp_ns, c->stamp_ns,
                                            ToNs(config_.max_coactivation_age_s), live);
  if (applied_arm_mismatch_) {
    ++counters_.arm_mismatch_postures;
    inputs_ok = false;
  }
  stiffness::StiffnessInput input;
  for (int j = 0; j < 7; ++j) input.q[j] = posture.q[static_cast<std::size_t>(j)];
  input.p = c != nullptr ? c->p : 0.0;
  if (config_.use_robot_wrench && inputs_ok) {
    const msg::RobotState* s = service::Paired(robot_states_, posture.stamp_ns, live);
    if (s == nullptr || !service::PairedAgeWithin(posture.stamp_ns, s->stamp_ns,
                                                  ToNs(config_.max_wrench_age_s), live)) {
      inputs_ok = false;
    } else {
      Eigen::Vector3d f(s->wrench[0], s->wrench[1], s->wrench[2]);
      if (s->wrench_frame == static_cast<uint8_t>(msg::WrenchFrame::kSensor)) {
        const Eigen::Quaterniond q(s->orientation[3], s->orientation[0], s->orientation[1],
                                   s->orientation[2]);
        f = q.normalized() * f;  // sensor frame = end-effector frame -> robot base frame
      }
      const auto& r = config_.robot_base_to_shoulder_rotation;
      input.f0 = Eigen::Quaterniond(r[3], r[0], r[1], r[2]) * f;  // robot base -> shoulder frame
    }
  }
  out.p = input.p;
  if (inputs_ok) {
    const std::optional<double> coc = c->coc;
    const stiffness::StiffnessEstimate& e = estimator_->Estimate(input, coc);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.k[static_cast<std::size_t>(3 * i + j)] = e.k(i, j);
    if (config_.compute_6x6)
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) out.k6[static_cast<std::size_t>(6 * i + j)] = e.k6(i, j);
    out.c = e.c;
    out.manipulability = e.manipulability;
    out.degraded = e.degraded;
    out.valid = stiffness::StiffnessEstimator::Trusted(e);
  }
  // Invalid inputs: an invalid stiffness (zeros, valid = false) is still published so that
  // downstream (damping -> retuner) sees the gap at the posture rate instead of silence.
  if (!out.valid) ++counters_.published_invalid;
  if (publisher_->Publish(out)) {
    ++counters_.published;
    ++published_this_call_;
  } else {
    ++counters_.publish_failures;
  }
}

int StiffnessNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.postures, counters_.published, counters_.published_invalid,
                  counters_.publish_failures);
  };
  while (!shutdown.requested()) {
    // Wakes on any sample or event; 20 ms bounds the shutdown latency.
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    service::LogStatusEvents(transport_, "stiffness");
    ProcessPending();
    report();
  }
  // End of input (e.g. replay finished and we are stopped): publish what is still held.
  Release(true);
  report();
  publisher_->WaitForAcknowledgments(std::chrono::milliseconds(500));
  // Failures: writes DDS refused (under --lossless, blocked past max_blocking_time): LOST.
  spdlog::log(counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
              "postures {}, published {} ({} invalid), publish failures {}, timed-out pairs {}, no "
              "calibration {}",
              counters_.postures, counters_.published, counters_.published_invalid,
              counters_.publish_failures, counters_.timed_out_pairs,
              counters_.dropped_no_calibration);
  return 0;
}

}  // namespace tonus::stiffness_service
