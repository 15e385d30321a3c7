#include "services/damping/damping_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "services/common/calibration_arm.hpp"

namespace tonus::damping_service {

bool DampingNodeConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  std::string inner;
  if (!lookup.IsValid(&inner))
    m << inner;  // already names lookup.<field>
  else if (!arm.IsValid(&inner))
    m << inner;  // already names arm.<field>
  else if (!(std::isfinite(max_hold_s) && max_hold_s >= 0 && max_hold_s <= 10))
    m << "pairing.max_hold_s = " << max_hold_s << " must be in [0, 10] s";
  else if (!(std::isfinite(max_coactivation_age_s) && max_coactivation_age_s > 0))
    m << "pairing.max_coactivation_age_s = " << max_coactivation_age_s << " must be > 0";
  else if (pending_capacity < 1 || pending_capacity > 100000)
    m << "pairing.pending_capacity = " << pending_capacity << " must be in [1, 100000]";
  else if (posture_ring < 1 || posture_ring > 100000)
    m << "pairing.posture_ring = " << posture_ring << " must be in [1, 100000]";
  else if (coactivation_ring < 1 || coactivation_ring > 100000)
    m << "pairing.coactivation_ring = " << coactivation_ring << " must be in [1, 100000]";
  else
    return true;
  if (why) *why = m.str();
  return false;
}

namespace {
int64_t ToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
}  // namespace

DampingNode::DampingNode(const DampingNodeConfig& config, damping::DampingTable table,
                         dds::Transport& transport, const dds::EndpointOptions& endpoint)
    : config_(config),
      transport_(transport),
      lookup_(std::move(table), config.lookup),
      arm_(config.arm),
      postures_(static_cast<std::size_t>(config.posture_ring)),
      coactivations_(static_cast<std::size_t>(config.coactivation_ring)),
      pending_(static_cast<std::size_t>(config.pending_capacity)),
      lossless_(endpoint.overflow == dds::Overflow::kBackpressure) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument(why);
  auto options = [&endpoint](std::size_t capacity) {
    dds::EndpointOptions o = endpoint;
    o.queue_capacity = std::max(o.queue_capacity, capacity);
    return o;
  };
  stiffness_sub_ = transport.CreateSubscriber<msg::ArmStiffness>(options(64));
  posture_sub_ = transport.CreateSubscriber<msg::ArmPosture>(options(64));
  coactivation_sub_ = transport.CreateSubscriber<msg::Coactivation>(options(256));
  if (config_.arm_from_calibration) {
    dds::EndpointOptions c;
    c.queue_capacity = 4;
    calibration_sub_ = transport.CreateSubscriber<msg::Calibration>(c);
  }
  publisher_ = transport.CreatePublisher<msg::ArmImpedance>(endpoint);
}

std::size_t DampingNode::ProcessPending() {
  published_this_call_ = 0;
  if (calibration_sub_) {
    msg::Calibration c;
    while (calibration_sub_->Take(&c)) {
      const arm::ArmParameters a = service::ArmOfCalibration(arm_, c);
      std::string why;
      if (a.IsValid(&why)) {
        arm_ = a;
        calibration_applied_ = true;
        spdlog::info("arm lengths from calibration version {}: l_u {} l_l {} l_h {} m", c.version,
                     a.upper_arm_length, a.forearm_length, a.hand_length);
      } else {
        spdlog::error("calibration version {} ignored for the arm: {}", c.version, why);
      }
    }
  }
  TakeInputs();
  const auto on_stiffness = [this](const msg::ArmStiffness& s) {
    ++counters_.stiffness;
    if (config_.mode == service::PairingMode::kLive) {  // never held: the newest inputs now
      Emit(s);
      return;
    }
    if (counters_.stiffness == 1 || s.stamp_ns > newest_stiffness_stamp_)
      newest_stiffness_stamp_ = s.stamp_ns;
    if (pending_.size() == pending_.capacity()) {
      ++counters_.timed_out_pairs;
      Emit(pending_.oldest());
      pending_.PopOldest();
    }
    pending_.Insert(s);
  };
  if (lossless_) {
    // Lossless replay: the output must not depend on when the calibration's arm arrived (the
    // stiffness service waits for a calibration too), so no stiffness is taken before one did.
    if (calibration_sub_ && !calibration_applied_) {
      if (!waiting_logged_) spdlog::info("lossless: waiting for a calibration on its topic");
      waiting_logged_ = true;
      return published_this_call_;
    }
    // Then wait for the pairing inputs however long it takes, leaving stiffness samples in the
    // middleware's keep-all history while the hold queue is full.
    Release(false);
    msg::ArmStiffness s;
    while (pending_.size() < pending_.capacity() && stiffness_sub_->Take(&s)) {
      on_stiffness(s);
      Release(false);
      TakeInputs();  // what was released may have made room in the rings
      Release(false);
    }
    TakeInputs();
  } else {
    stiffness_sub_->Drain(on_stiffness);
  }
  Release(false);
  return published_this_call_;
}

void DampingNode::TakeInputs() {
  // Lossless: nothing a stiffness still to come pairs with leaves the rings (stamp_ring.hpp).
  service::FeedRing(&postures_, posture_sub_.get(), lossless_, released_stamp_);
  service::FeedRing(&coactivations_, coactivation_sub_.get(), lossless_, released_stamp_);
}

void DampingNode::Release(bool flush_all) {
  const int64_t hold_ns = ToNs(config_.max_hold_s);
  while (!pending_.empty()) {
    const msg::ArmStiffness& s = pending_.oldest();
    const bool complete = !postures_.empty() && postures_.newest_stamp() >= s.stamp_ns &&
                          !coactivations_.empty() && coactivations_.newest_stamp() >= s.stamp_ns;
    const bool timed_out = !lossless_ && newest_stiffness_stamp_ - s.stamp_ns > hold_ns;
    if (!(complete || timed_out || flush_all)) break;
    if (!complete) ++counters_.timed_out_pairs;
    Emit(s);
    pending_.PopOldest();
  }
}

void DampingNode::Emit(const msg::ArmStiffness& s) {
  released_stamp_ = std::max(released_stamp_, s.stamp_ns);
  msg::ArmImpedance out;
  out.stamp_ns = s.stamp_ns;
  out.source_stamp_ns = s.source_stamp_ns;
  out.k = s.k;
  // The stiffness carries the posture's stamp: the posture with that stamp is the one it was
  // computed from. If it is missing (lost), the newest older one stands in, counted.
  const msg::ArmPosture* p = postures_.Exact(s.stamp_ns);
  if (p == nullptr) {
    p = postures_.LatestAtOrBefore(s.stamp_ns);
    ++counters_.no_posture;
  }
  const bool live = config_.mode == service::PairingMode::kLive;
  const msg::Coactivation* c = service::Paired(coactivations_, s.stamp_ns, live);
  const bool level_ok =
      c != nullptr && c->valid &&
      service::PairedAgeWithin(s.stamp_ns, c->stamp_ns, ToNs(config_.max_coactivation_age_s), live);
  bool lookup_ok = false;
  if (p != nullptr && level_ok) {
    out.level = c->level;
    if (config_.lookup.space == damping::LookupSpace::kJoint) {
      damping::JointVector q;
      for (int j = 0; j < 7; ++j) q[j] = p->q[static_cast<std::size_t>(j)];
      lookup_.LookupJoints(q, c->level, &result_);
    } else {
      arm::JointVector q;
      for (int j = 0; j < 7; ++j) q[j] = p->q[static_cast<std::size_t>(j)];
      arm::ForwardKinematics(arm_, q, &frames_);
      lookup_.LookupHand(frames_.palm(), c->level, &result_);
    }
    if (result_.valid) {
      lookup_ok = true;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          out.d[static_cast<std::size_t>(3 * i + j)] = result_.d(i, j);
          out.m[static_cast<std::size_t>(3 * i + j)] = result_.m(i, j);
        }
      out.extrapolated = result_.extrapolated;
      if (result_.extrapolated) ++counters_.extrapolated;
    }
  }
  out.valid = s.valid && lookup_ok && p != nullptr && p->valid;
  if (!out.valid) ++counters_.published_invalid;
  if (publisher_->Publish(out)) {
    ++counters_.published;
    ++published_this_call_;
  } else {
    ++counters_.publish_failures;
  }
}

int DampingNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.stiffness, counters_.published, counters_.published_invalid,
                  counters_.publish_failures);
  };
  while (!shutdown.requested()) {
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    service::LogStatusEvents(transport_, "damping");
    ProcessPending();
    report();
  }
  Release(true);
  report();
  publisher_->WaitForAcknowledgments(std::chrono::milliseconds(500));
  // Failures: writes DDS refused (under --lossless, blocked past max_blocking_time): LOST.
  spdlog::log(counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
              "stiffness {}, published {} ({} invalid, {} extrapolated), publish failures {}, "
              "timed-out pairs {}",
              counters_.stiffness, counters_.published, counters_.published_invalid,
              counters_.extrapolated, counters_.publish_failures, counters_.timed_out_pairs);
  return 0;
}

}  // namespace tonus::damping_service
