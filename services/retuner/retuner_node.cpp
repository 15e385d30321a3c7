#include "services/retuner/retuner_node.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

namespace tonus::retuner_service {

bool RetunerNodeConfig::IsValid(std::string* why) const {
  std::ostringstream m;
  std::string inner;
  if (!retuner.IsValid(&inner))
    m << inner;  // names retuner.<field> / stability.<field>
  else if (!(std::isfinite(servo_rate_hz) && servo_rate_hz >= 100 && servo_rate_hz <= 10000))
    m << "servo_rate_hz = " << servo_rate_hz << " must be in [100, 10000] Hz";
  else if (publish_every < 1 || publish_every > 1000)
    m << "publish_every = " << publish_every << " must be in [1, 1000] steps";
  else if (!(std::isfinite(live_max_publish_hz) && live_max_publish_hz > 0 &&
             live_max_publish_hz <= servo_rate_hz))
    m << "live_max_publish_hz = " << live_max_publish_hz
      << " must be in (0, servo_rate_hz = " << servo_rate_hz << "] Hz";
  else if (!(std::isfinite(robot_state_max_age_s) && robot_state_max_age_s > 0))
    m << "robot_state_max_age_s = " << robot_state_max_age_s << " must be > 0";
  else if (!link_delay.IsValid(&inner))
    m << inner;
  else if (const double n = Eigen::Vector4d(robot_base_to_shoulder_rotation.data()).norm();
           !(std::abs(n - 1.0) <= 1e-6))
    m << "robot_base_to_shoulder_rotation norm = " << n << " must be 1 (within 1e-6)";
  else
    return true;
  if (why) *why = m.str();
  return false;
}

namespace {

Eigen::Matrix3d Sym(const Eigen::Matrix3d& a) { return 0.5 * (a + a.transpose()); }

double MinEig(const Eigen::Matrix3d& a) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Sym(a), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

void Put(const Eigen::Matrix3d& a, std::array<double, 9>* out) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) (*out)[static_cast<std::size_t>(3 * i + j)] = a(i, j);
}

}  // namespace

RetunerNode::RetunerNode(const RetunerNodeConfig& config, dds::Transport& transport,
                         const dds::EndpointOptions& endpoint)
    : config_(config),
      transport_(transport),
      retuner_(config.retuner),
      link_delay_(config.link_delay) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument(why);
  impedance_sub_ = transport.CreateSubscriber<msg::ArmImpedance>(endpoint);
  // Replayed with the rest: under --lossless it holds the writer back like every other reader
  // (a drop here made a loaded lossless run exit 3); live, the default drops the oldest.
  robot_sub_ = transport.CreateSubscriber<msg::RobotState>(endpoint);
  dds::EndpointOptions command = endpoint;
  command.profile.clear();  // the command is live-only (tonus_command), never replayed
  command.overflow = dds::Overflow::kDropOldest;
  publisher_ = transport.CreatePublisher<msg::AdmittanceCommand>(command);
}

admittance::LinkStatus RetunerNode::link() const {
  if (publisher_lost_) return admittance::LinkStatus::kPublisherLost;
  if (deadline_missed_) return admittance::LinkStatus::kDeadlineMissed;
  return admittance::LinkStatus::kOk;
}

void RetunerNode::DrainEvents() {
  dds::StatusEvent ev;
  while (transport_.events().TryPop(&ev)) {
    if (ev.topic.View() != impedance_sub_->topic()) {
      if (ev.kind == dds::StatusKind::kIncompatibleQos ||
          ev.kind == dds::StatusKind::kQueueOverflow)
        spdlog::warn("{} on {}", dds::ToString(ev.kind), ev.topic.View());
      continue;
    }
    const dds::SubscriberStatus st = impedance_sub_->status();
    switch (ev.kind) {
      case dds::StatusKind::kDeadlineMissed:
        ++counters_.deadline_events;
        deadline_missed_ = true;
        break;
      case dds::StatusKind::kLivelinessLost:
        // The event's writer died; the link is lost when no alive writer is left.
        if (st.alive_writers <= 0) {
          ++counters_.lost_events;
          publisher_lost_ = true;
        }
        break;
      case dds::StatusKind::kUnmatched:
        if (st.matched_writers <= 0) {
          ++counters_.lost_events;
          publisher_lost_ = true;
        }
        break;
      case dds::StatusKind::kIncompatibleQos:
        spdlog::error("incompatible QoS on {}: the estimator's writer cannot match",
                      ev.topic.View());
        break;
      default:
        break;  // matched / regained: the next sample clears the flags
    }
  }
}

bool RetunerNode::ImpedanceWaiting() const {
  return impedance_sub_->status().received != impedances_at_tick_;
}

const admittance::AdmittanceCommand& RetunerNode::Tick(int64_t now_ns) {
  // Live: the retuner needs time to advance (its per-step passivity divides by the step); a
  // wake-up within the same nanosecond as the last step waits for the next one.
  if (config_.mode == service::PairingMode::kLive && ticked_ && now_ns <= last_tick_ns_)
    return last_cmd_;
  ticked_ = true;
  last_tick_ns_ = now_ns;
  DrainEvents();
  impedances_at_tick_ = impedance_sub_->status().received;
  std::optional<admittance::ArmImpedance> estimate;
  msg::ArmImpedance m;
  while (impedance_sub_->Take(&m)) {
    ++counters_.impedances;
    if (estimate) ++counters_.impedances_skipped;
    admittance::ArmImpedance a;
    a.stamp_ns = now_ns;  // arrival on the steady clock (see header)
    a.source_stamp_ns = m.source_stamp_ns;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const std::size_t k = static_cast<std::size_t>(3 * i + j);
        a.k(i, j) = m.k[k];
        a.d(i, j) = m.d[k];
        a.m(i, j) = m.m[k];
      }
    a.valid = m.valid;
    estimate = a;
    // A sample proves a live, matched writer that met its deadline.
    deadline_missed_ = false;
    publisher_lost_ = false;
  }
  msg::RobotState rs;
  bool robot_taken = false;
  int64_t system_now_ns = 0;
  while (robot_sub_->Take(&rs)) {
    if (!robot_taken) system_now_ns = service::SystemNowNs();  // one clock read per step
    robot_taken = true;
    link_delay_.Add(now_ns, static_cast<double>(system_now_ns - rs.stamp_ns) * 1e-9);
    ++counters_.robot_states;
    last_robot_arrival_ns_ = now_ns;
    robot_seen_ = true;
    robot_stale_logged_ = false;
  }
  if (robot_seen_ && !robot_stale_logged_ &&
      static_cast<double>(now_ns - last_robot_arrival_ns_) * 1e-9 > config_.robot_state_max_age_s) {
    robot_stale_logged_ = true;
    spdlog::warn("robot/state stale (> {} s): monitoring only, the law does not use it",
                 config_.robot_state_max_age_s);
  }

  // The exact check (~0.3 ms per arm) runs only on the steps that are published (100 Hz), not
  // at the servo rate: the steps in between repeat the last checked choice and are never
  // published, so no published set is unchecked.
  const bool live = config_.mode == service::PairingMode::kLive;
  if (live && estimate) unpublished_impedance_ = true;
  // Live: a new impedance is published at this step unless the last one published for a new
  // impedance went out less than 1 / live_max_publish_hz ago (then at the first step after it).
  // The periodic command does not delay it (it comes publish_every steps after any command).
  const bool live_due =
      live && unpublished_impedance_ &&
      (!live_published_once_ ||
       static_cast<double>(now_ns - last_live_publish_ns_) * config_.live_max_publish_hz >= 1e9);
  const bool publish_now =
      since_publish_ + 1 >= config_.publish_every || !published_once_ || live_due;
  counters_.link_delay_s = link_delay_.DelayS(now_ns);
  retuner_.SetLinkDelay(counters_.link_delay_s);
  last_cmd_ = retuner_.Step(now_ns, estimate, link(), publish_now);
  ++counters_.steps;
  if (last_cmd_.stability_checked) ++counters_.checked_steps;
  if (last_cmd_.mode != last_mode_ || last_cmd_.reason != last_reason_) {
    if (last_cmd_.mode != last_mode_)
      spdlog::info("mode {} -> {} ({}: {})", admittance::ToString(last_mode_),
                   admittance::ToString(last_cmd_.mode), admittance::ToString(last_cmd_.reason),
                   last_cmd_.reason_text);
    last_mode_ = last_cmd_.mode;
    last_reason_ = last_cmd_.reason;
  }
  if (last_cmd_.stability_checked && !last_cmd_.stability_ok) ++counters_.unstable_steps;

  ++since_publish_;
  if (publish_now) {
    since_publish_ = 0;
    if (live_due) {
      ++counters_.live_published;
      live_published_once_ = true;
      last_live_publish_ns_ = now_ns;
    }
    unpublished_impedance_ = false;
    msg::AdmittanceCommand out = ToMessage(last_cmd_, config_.retuner, now_ns);
    PublishedSet now_set{now_ns, last_cmd_.m_d, last_cmd_.d_d};
    if (published_once_) {
      // The robot interpolates linearly between published sets. The retuner's per-step
      // passivity does not make that segment passive when D and M rise together within the
      // period, so the published set is itself limited: the largest step s toward the
      // retuner's set that keeps the segment passive with the retuner's reserve.
      const double s = LimitSegment(last_published_, &now_set, config_.retuner.passivity_fraction);
      if (s < 1.0) {
        ++counters_.segment_limited;
        Put(now_set.m, &out.m_d);
        Put(now_set.d, &out.d_d);
        const admittance::StabilityReport rep = retuner_.CheckSet({now_set.m, now_set.d});
        double margin = rep.delay_margin_ratio - config_.retuner.stability.delay_margin_factor;
        if (!std::isfinite(margin)) margin = 1e6;
        margin = std::min(margin, 1e6);
        if (!rep.ok) {
          margin = std::min(margin, 0.0);
          ++counters_.unstable_published;
        }
        out.stability_margin = margin;
      }
      out.passivity_margin = SegmentPassivity(last_published_, now_set);
      counters_.min_segment_passivity =
          std::min(counters_.min_segment_passivity, out.passivity_margin);
    }
    FillRobotFrame(config_.robot_base_to_shoulder_rotation, &out);
    last_published_ = now_set;
    published_once_ = true;
    if (publisher_->Publish(out))
      ++counters_.published;
    else
      ++counters_.publish_failures;
  }
  return last_cmd_;
}

double RetunerNode::LimitSegment(const PublishedSet& a, PublishedSet* b, double fraction) {
  const double t = static_cast<double>(b->steady_ns - a.steady_ns) * 1e-9;
  if (!(t > 0)) return 1.0;
  const Eigen::Matrix3d dm = b->m - a.m, dd = b->d - a.d;
  const Eigen::Matrix3d reserve = (1.0 - fraction) * Sym(a.d);
  // Both end conditions are affine in s and hold at s = 0 (D_a >= reserve): the feasible s form
  // an interval [0, s*]. Bisection on it (each test: two 3x3 eigenvalue problems).
  auto ok = [&](double s) {
    const Eigen::Matrix3d half = Sym(s * dm) / (2.0 * t);
    return MinEig(a.d - half - reserve) >= 0.0 && MinEig(a.d + s * dd - half - reserve) >= 0.0;
  };
  if (ok(1.0)) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  b->m = a.m + lo * dm;
  b->d = a.d + lo * dd;
  return lo;
}

msg::AdmittanceCommand RetunerNode::ToMessage(const admittance::AdmittanceCommand& cmd,
                                              const admittance::RetunerConfig& config,
                                              int64_t stamp_ns) {
  msg::AdmittanceCommand out;
  out.stamp_ns = stamp_ns;
  out.source_stamp_ns = cmd.source_stamp_ns;
  Put(cmd.m_d, &out.m_d);
  Put(cmd.d_d, &out.d_d);
  Put(cmd.k_d, &out.k_d);
  const bool adaptive = cmd.mode == admittance::Mode::kAdaptive;
  out.mode = static_cast<uint8_t>(adaptive ? msg::AdmittanceMode::kAdaptive
                                           : msg::AdmittanceMode::kFallback);
  std::string reason = adaptive ? "adaptive" : admittance::ToString(cmd.mode);
  if (cmd.reason != admittance::Reason::kNone) {
    reason += std::string(" ") + admittance::ToString(cmd.reason);
    if (cmd.reason_text != nullptr && *cmd.reason_text != '\0')
      reason += std::string(": ") + cmd.reason_text;
  }
  out.reason.Set(reason);
  // T*/T - delay_margin_factor: > 0 when the delay-margin condition holds with its factor; forced
  // <= 0 when the set failed the check for another reason (hf gain, undelayed instability).
  // Capped at 1e6 (no crossover: infinite margin).
  double margin = cmd.delay_margin_ratio - config.stability.delay_margin_factor;
  if (!std::isfinite(margin)) margin = 1e6;
  margin = std::min(margin, 1e6);
  if (!cmd.stability_ok) margin = std::min(margin, 0.0);
  out.stability_margin = margin;
  out.passivity_margin = cmd.passivity_margin;
  return out;
}

void RetunerNode::FillRobotFrame(const std::array<double, 4>& q, msg::AdmittanceCommand* out) {
  const Eigen::Matrix3d r = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
  // F_robot = R' F_shoulder and x_shoulder = R x_robot, so A_robot = R' A_shoulder R.
  auto rotate = [&](const std::array<double, 9>& a, std::array<double, 9>* b) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)];
    Put(r.transpose() * m * r, b);
  };
  rotate(out->m_d, &out->m_d_robot);
  rotate(out->d_d, &out->d_d_robot);
  rotate(out->k_d, &out->k_d_robot);
}

double RetunerNode::SegmentPassivity(const PublishedSet& a, const PublishedSet& b) {
  const double t = static_cast<double>(b.steady_ns - a.steady_ns) * 1e-9;
  if (!(t > 0)) return MinEig(b.d);
  const Eigen::Matrix3d half_rate = Sym(b.m - a.m) / (2.0 * t);
  return std::min(MinEig(a.d - half_rate), MinEig(b.d - half_rate));
}

int RetunerNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.impedances, counters_.published, counters_.unstable_published,
                  counters_.publish_failures);
  };
  using clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::nanoseconds(static_cast<int64_t>(std::llround(1e9 / config_.servo_rate_hz)));
  const auto steady_ns = [](clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  };
  const bool live = config_.mode == service::PairingMode::kLive;
  auto next = clock::now();
  while (!shutdown.requested()) {
    next += period;
    if (live) {
      // Until the next servo step, wake on every arrival (the transport's condition variable) and
      // step at once when it brought an impedance: it is published now, not at the next step.
      for (auto now = clock::now(); now < next && !shutdown.requested(); now = clock::now()) {
        if (!transport_.activity().WaitFor(next - now) || !ImpedanceWaiting()) continue;
        ++counters_.live_steps;
        Tick(steady_ns(clock::now()));
        report();
      }
    } else {
      std::this_thread::sleep_until(next);
    }
    const auto now = clock::now();
    if (now - next > 5 * period) {  // descheduled: do not burst to catch up, resync the timer
      ++counters_.overruns;
      next = now;
    }
    Tick(steady_ns(now));
    report();
  }
  publisher_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  report();
  spdlog::log(
      counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
      "steps {}, published {} ({} publish failures), impedances {} ({} superseded), deadline "
      "events {}, lost events {}, "
      "overruns {}, unstable steps {}, limited segments {} (unstable {}), min segment passivity {} "
      "N s/m; mode {} ({} steps at an arrival, {} published for a new impedance)",
      counters_.steps, counters_.published, counters_.publish_failures, counters_.impedances,
      counters_.impedances_skipped, counters_.deadline_events, counters_.lost_events,
      counters_.overruns, counters_.unstable_steps, counters_.segment_limited,
      counters_.unstable_published, counters_.min_segment_passivity,
      service::ToString(config_.mode), counters_.live_steps, counters_.live_published);
  return 0;
}

}  // namespace tonus::retuner_service
