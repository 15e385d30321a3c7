#include "services/coactivation/coactivation_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <sstream>

namespace tonus::coactivation_service {
namespace {

constexpr int64_t kNsPerS = 1'000'000'000;
constexpr int64_t kWarnPeriodNs = 5 * kNsPerS;  // rate limit of per-sample warnings

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

bool Fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

}  // namespace

bool CoactivationNodeConfig::IsValid(std::string* why) const {
  // In window mode the MVC values come from the session: only the rest must be valid.
  emg::CoactivationConfig p = processor;
  if (mvc_mode == MvcMode::kWindow) p.mvc_biceps = p.mvc_triceps = 1.0;
  if (!p.IsValid(why)) return false;
  std::ostringstream s;
  if (armband < 0 || armband > 1) {
    s << "armband = " << armband << " must be 0 (upper arm) or 1 (forearm)";
    return Fail(why, s.str());
  }
  if (mvc_mode == MvcMode::kFixed) return true;
  if (!std::isfinite(mvc_start_s) || mvc_start_s < 0.0) {
    s << "mvc.start_s = " << mvc_start_s << " s must be finite and >= 0";
  } else if (!std::isfinite(mvc_end_s) || mvc_end_s < mvc_start_s + 1.0 || mvc_end_s > 600.0) {
    // ComputeMvc needs >= 1 s after its skip; 10 min bounds the start-up buffer.
    s << "mvc.end_s = " << mvc_end_s << " s must be >= mvc.start_s + 1 s = " << mvc_start_s + 1.0
      << " s and <= 600 s";
  } else if (!std::isfinite(mvc_lead_s) || mvc_lead_s < 0.0) {
    s << "mvc.lead_s = " << mvc_lead_s << " s must be finite and >= 0";
  } else if (!(mvc_edge_s >= 0.0 && mvc_edge_s <= 0.5 * (mvc_end_s - mvc_start_s) - 0.5)) {
    // ComputeMvc needs >= 1 s after lead + edge.
    s << "mvc.edge_s = " << mvc_edge_s << " s must be in [0, (mvc.end_s - mvc.start_s)/2 - 0.5 s]";
  } else if (rest_from_window && !(rest_quantile > 0.0 && rest_quantile < 1.0)) {
    s << "rest.quantile = " << rest_quantile << " must be in (0, 1)";
  } else if (rest_from_window && !(rest_start_s >= 0.0 && rest_end_s >= rest_start_s + 1.0 &&
                                   rest_end_s <= mvc_start_s)) {
    // ComputeRestLevel needs >= 1 s after its skip; the rest must be known with the MVC.
    s << "rest.start_s = " << rest_start_s << " s, rest.end_s = " << rest_end_s
      << " s: need 0 <= start_s, start_s + 1 s <= end_s <= mvc.start_s = " << mvc_start_s << " s";
  } else {
    return true;
  }
  return Fail(why, s.str());
}

msg::Coactivation ToMessage(const emg::CoactivationResult& result, const msg::EmgSample& sample) {
  msg::Coactivation m;
  m.stamp_ns = sample.stamp_ns;
  m.source_stamp_ns = sample.source_stamp_ns;
  m.valid = result.valid;
  if (result.valid) {
    m.p = result.p;
    m.coc = result.coc;
    m.level = static_cast<uint8_t>(result.level);
  }
  m.envelope_biceps = std::isfinite(result.envelope_biceps) ? result.envelope_biceps : 0.0;
  m.envelope_triceps = std::isfinite(result.envelope_triceps) ? result.envelope_triceps : 0.0;
  return m;
}

CoactivationNode::CoactivationNode(const CoactivationNodeConfig& config, dds::Transport& transport,
                                   const dds::EndpointOptions& endpoint)
    : config_(config), transport_(transport) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument("coactivation: " + why);
  dds::EndpointOptions in = endpoint, out = endpoint;
  subscriber_ = transport_.CreateSubscriber<msg::EmgSample>(in);
  publisher_ = transport_.CreatePublisher<msg::Coactivation>(out);
  if (config_.mvc_mode == MvcMode::kFixed) {
    processor_.emplace(config_.processor);
    spdlog::info("coactivation: fixed MVC biceps (ch {}) {} counts, triceps (ch {}) {} counts",
                 config_.processor.biceps_channel, config_.processor.mvc_biceps,
                 config_.processor.triceps_channel, config_.processor.mvc_triceps);
  } else {
    // Both armbands may share the topic: room for both at the nominal rate, plus jitter.
    const double rate = config_.processor.envelope.sample_rate_hz;
    buffer_.reserve(static_cast<std::size_t>(std::ceil((config_.mvc_end_s + 1.0) * rate * 1.25)));
    spdlog::info(
        "coactivation: MVC from the window [{}, {}] s after the first EMG sample "
        "(biceps ch {}, triceps ch {}); nothing is published before it ends",
        config_.mvc_start_s, config_.mvc_end_s, config_.processor.biceps_channel,
        config_.processor.triceps_channel);
  }
}

void CoactivationNode::Publish(const msg::Coactivation& m) {
  if (publisher_->Publish(m)) {
    ++counters_.published;
    ++published_this_call_;
    if (m.valid) ++counters_.published_valid;
  } else {
    ++counters_.publish_failures;
    const int64_t now = service::SteadyNowNs();
    if (now - last_warn_steady_ns_ > kWarnPeriodNs) {
      last_warn_steady_ns_ = now;
      spdlog::warn("coactivation: DDS refused a sample ({} so far)", counters_.publish_failures);
    }
  }
}

void CoactivationNode::PublishInvalid(const msg::EmgSample& sample) {
  msg::Coactivation m;
  m.stamp_ns = sample.stamp_ns;
  m.source_stamp_ns = sample.source_stamp_ns;
  m.valid = false;
  Publish(m);
}

void CoactivationNode::Process(const msg::EmgSample& sample) {
  if (!processor_) {
    PublishInvalid(sample);
    return;
  }
  const emg::CoactivationResult r = processor_->Step(sample.emg, sample.stamp_ns);
  const char* problem = nullptr;
  switch (r.status) {
    case emg::CoactivationStatus::kGap:
      ++counters_.gaps;
      problem = "gap in the EMG stamps: filters restarted";
      break;
    case emg::CoactivationStatus::kNonFiniteInput:
      ++counters_.non_finite;
      problem = "non-finite EMG input: filters restarted";
      break;
    case emg::CoactivationStatus::kStampNotIncreasing:
      ++counters_.not_increasing;
      problem = "EMG stamp not increasing: sample ignored";
      break;
    default:
      break;
  }
  if (problem != nullptr) {
    const int64_t now = service::SteadyNowNs();
    if (now - last_warn_steady_ns_ > kWarnPeriodNs) {
      last_warn_steady_ns_ = now;
      spdlog::warn("coactivation: {} (stamp {} ns; gaps {}, non-finite {}, not increasing {})",
                   problem, sample.stamp_ns, counters_.gaps, counters_.non_finite,
                   counters_.not_increasing);
    }
  }
  Publish(ToMessage(r, sample));
}

void CoactivationNode::Finalize() {
  const int64_t begin_ns =
      first_stamp_ns_ + Ns(std::max(0.0, config_.mvc_start_s - config_.mvc_lead_s));
  const int64_t end_ns = first_stamp_ns_ + Ns(config_.mvc_end_s);
  const double lead_s =
      config_.mvc_start_s - std::max(0.0, config_.mvc_start_s - config_.mvc_lead_s);
  const int b = config_.processor.biceps_channel, t = config_.processor.triceps_channel;
  // The two muscles' channels only: the others are replaced by the biceps channel, so a dead pod
  // that is not used cannot fail ComputeMvc (which requires every channel's MVC > 0).
  std::vector<emg::RawEmgSample> window;
  window.reserve(buffer_.size());
  for (const msg::EmgSample& s : buffer_) {
    if (s.stamp_ns < begin_ns || s.stamp_ns >= end_ns) continue;
    emg::RawEmgSample raw;
    raw.fill(s.emg[static_cast<std::size_t>(b)]);
    raw[static_cast<std::size_t>(t)] = s.emg[static_cast<std::size_t>(t)];
    window.push_back(raw);
  }
  try {
    emg::MvcConfig mvc;
    mvc.skip_s = lead_s + config_.mvc_edge_s;
    const emg::ChannelValues values = emg::ComputeMvc(window, config_.processor.envelope, mvc);
    emg::CoactivationConfig c = config_.processor;
    c.mvc_biceps = values[static_cast<std::size_t>(b)];
    c.mvc_triceps = values[static_cast<std::size_t>(t)];
    if (config_.rest_from_window) {
      std::vector<emg::RawEmgSample> rest;
      const int64_t rest_end_ns = first_stamp_ns_ + Ns(config_.rest_end_s);
      for (const msg::EmgSample& s : buffer_) {
        if (s.stamp_ns >= rest_end_ns) break;
        emg::RawEmgSample raw;
        raw.fill(s.emg[static_cast<std::size_t>(b)]);
        raw[static_cast<std::size_t>(t)] = s.emg[static_cast<std::size_t>(t)];
        rest.push_back(raw);
      }
      emg::MvcConfig rest_window;
      rest_window.skip_s = config_.rest_start_s;
      const emg::ChannelValues floor = emg::ComputeRestLevel(rest, config_.processor.envelope,
                                                             rest_window, config_.rest_quantile);
      c.rest_biceps = floor[static_cast<std::size_t>(b)];
      c.rest_triceps = floor[static_cast<std::size_t>(t)];
      spdlog::info(
          "coactivation: rest floor from {} samples ({:.3f}..{:.3f} s): biceps {:.4g} "
          "counts, triceps {:.4g} counts",
          rest.size(), config_.rest_start_s, config_.rest_end_s, c.rest_biceps, c.rest_triceps);
    }
    std::string why;
    if (!c.IsValid(&why)) throw std::runtime_error(why);
    config_.processor = c;
    processor_.emplace(c);
    spdlog::info(
        "coactivation: MVC from {} samples ({:.3f}..{:.3f} s, first {:.3f} s skipped): "
        "biceps (ch {}) {:.4g} counts, triceps (ch {}) {:.4g} counts",
        window.size(), static_cast<double>(begin_ns - first_stamp_ns_) * 1e-9, config_.mvc_end_s,
        lead_s, b, c.mvc_biceps, t, c.mvc_triceps);
  } catch (const std::exception& e) {
    mvc_failed_ = true;
    // The unused channels mirror the biceps one: name the muscle's channel, not the copy's.
    std::string what = e.what();
    const std::string key = "MVC of channel ";
    if (const auto at = what.find(key); at != std::string::npos) {
      const std::size_t digit = at + key.size();
      const bool triceps = digit < what.size() && what[digit] - '0' == t;
      what = what.substr(0, at) + "MVC of the " + (triceps ? "triceps" : "biceps") + " channel " +
             std::to_string(triceps ? t : b) + what.substr(digit + 1);
    }
    spdlog::error(
        "coactivation: MVC window [{}, {}] s failed ({} samples): {}; every sample is "
        "published invalid",
        config_.mvc_start_s, config_.mvc_end_s, window.size(), what);
  }
  // From the start: the buffered samples (the one that completed the window included).
  for (const msg::EmgSample& s : buffer_) Process(s);
  buffer_.clear();
  buffer_.shrink_to_fit();
}

void CoactivationNode::OnSample(const msg::EmgSample& sample) {
  ++counters_.received;
  if (sample.armband != config_.armband) {
    ++counters_.ignored_armband;
    return;
  }
  if (processor_ || mvc_failed_) {
    Process(sample);
    return;
  }
  // Window mode, MVC not known yet.
  if (!have_first_) {
    have_first_ = true;
    first_stamp_ns_ = sample.stamp_ns;
  }
  buffer_.push_back(sample);
  if (sample.stamp_ns - first_stamp_ns_ >= Ns(config_.mvc_end_s)) Finalize();
}

std::size_t CoactivationNode::ProcessPending() {
  published_this_call_ = 0;
  subscriber_->Drain([this](const msg::EmgSample& s) { OnSample(s); });
  return published_this_call_;
}

int CoactivationNode::Run(service::ShutdownFlag shutdown, service::NodeCounts* counts) {
  const auto report = [&] {
    if (counts != nullptr)
      counts->Set(counters_.received, counters_.published,
                  counters_.published - counters_.published_valid, counters_.publish_failures);
  };
  while (!shutdown.requested()) {
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    ProcessPending();
    report();
    service::LogStatusEvents(transport_, "coactivation");
  }
  report();
  if (!processor_ && !mvc_failed_ && config_.mvc_mode == MvcMode::kWindow)
    spdlog::warn(
        "coactivation: stopped before the MVC window ended ({} samples buffered, "
        "nothing published)",
        buffer_.size());
  spdlog::log(counters_.publish_failures > 0 ? spdlog::level::warn : spdlog::level::info,
              "coactivation: {} samples in, {} published ({} valid), {} publish failures",
              counters_.received, counters_.published, counters_.published_valid,
              counters_.publish_failures);
  return 0;
}

// Every field optional (defaults: CoactivationNodeConfig); names as in the shipped
// deploy/config/coactivation.yaml. The emg.* names are those the library's IsValid() reports.
CoactivationNodeConfig ReadConfig(config::ConfigReader& r) {
  CoactivationNodeConfig c;
  auto& p = c.processor;
  r.Number("emg.envelope.sample_rate_hz", &p.envelope.sample_rate_hz);
  r.Number("emg.envelope.highpass_hz", &p.envelope.highpass_hz);
  r.Number("emg.envelope.lowpass_hz", &p.envelope.lowpass_hz);
  r.Integer("emg.biceps_channel", &p.biceps_channel);
  r.Integer("emg.triceps_channel", &p.triceps_channel);
  r.Number("emg.mvc_biceps", &p.mvc_biceps);
  r.Number("emg.mvc_triceps", &p.mvc_triceps);
  r.Number("emg.rest_biceps", &p.rest_biceps);
  r.Number("emg.rest_triceps", &p.rest_triceps);
  r.Integer("emg.window_samples", &p.window_samples);
  r.Integer("emg.coc_window_samples", &p.coc_window_samples);
  r.Number("emg.settle_s", &p.settle_s);
  r.Number("emg.max_gap_s", &p.max_gap_s);
  r.Number("emg.level.low_mid_p", &p.level.low_mid_p);
  r.Number("emg.level.mid_high_p", &p.level.mid_high_p);
  r.Number("emg.level.hysteresis_p", &p.level.hysteresis_p);
  std::string mode = "window";
  r.Choice("mvc.mode", {"window", "fixed"}, &mode);
  c.mvc_mode = mode == "fixed" ? MvcMode::kFixed : MvcMode::kWindow;
  r.Number("mvc.start_s", &c.mvc_start_s);
  r.Number("mvc.end_s", &c.mvc_end_s);
  r.Number("mvc.lead_s", &c.mvc_lead_s);
  r.Bool("rest.from_window", &c.rest_from_window);
  r.Number("rest.start_s", &c.rest_start_s);
  r.Number("rest.end_s", &c.rest_end_s);
  r.Number("rest.quantile", &c.rest_quantile);
  r.Number("mvc.edge_s", &c.mvc_edge_s);
  r.Integer("armband", &c.armband);
  r.Finish();
  r.Validate(c);
  return c;
}

}  // namespace tonus::coactivation_service
