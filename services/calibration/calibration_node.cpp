#include "services/calibration/calibration_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <system_error>

#include "services/calibration/calibration_message.hpp"

namespace tonus::calibration_service {

bool CalibrationNodeConfig::IsValid(std::string* why) const {
  std::ostringstream s;
  if (calibration_file.empty()) {
    s << "calibration_file is empty: give --calibration FILE";
  } else if (!std::isfinite(poll_s) || poll_s <= 0.0 || poll_s > 3600.0) {
    s << "poll_s = " << poll_s << " s must be finite, > 0 and <= 3600";
  } else {
    return true;
  }
  if (why) *why = s.str();
  return false;
}

CalibrationNodeConfig ReadConfig(config::ConfigReader& r, const std::string& flag) {
  CalibrationNodeConfig config;
  r.String("calibration_file", &config.calibration_file);
  r.Number("poll_s", &config.poll_s);
  r.Finish();
  if (!flag.empty()) config.calibration_file = flag;
  if (config.calibration_file.empty())
    config.calibration_file = service::ConfigDir() + "/calibration.yaml";
  r.Validate(config);
  return config;
}

bool SameCalibration(const msg::Calibration& a, const msg::Calibration& b) {
  msg::Calibration x = a, y = b;
  x.stamp_ns = y.stamp_ns = 0;
  x.source_stamp_ns = y.source_stamp_ns = 0;
  x.version = y.version = 0;
  return x == y;
}

CalibrationNode::CalibrationNode(const CalibrationNodeConfig& config, dds::Transport& transport,
                                 const dds::EndpointOptions& endpoint, Clock clock)
    : config_(config), clock_(std::move(clock)), transport_(transport) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument("calibration service: " + why);
  if (!clock_) clock_ = [] { return service::SystemNowNs(); };
  seen_ = Look();
  // Load before creating the writer: a bad initial file publishes nothing at all.
  calibration::CalibrationFile file = calibration::LoadCalibration(config_.calibration_file);
  msg::Calibration probe = calibration::ToMessage(file, 0);  // throws when not representable
  (void)probe;
  publisher_ = transport_.CreatePublisher<msg::Calibration>(endpoint);
  Publish(file, "initial");
}

CalibrationNode::FileStamp CalibrationNode::Look() const {
  FileStamp stamp;
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(config_.calibration_file, ec);
  if (ec) return stamp;
  const auto size = std::filesystem::file_size(config_.calibration_file, ec);
  if (ec) return stamp;
  stamp.exists = true;
  stamp.mtime = mtime;
  stamp.size = size;
  return stamp;
}

void CalibrationNode::Publish(const calibration::CalibrationFile& file, const std::string& why) {
  const msg::Calibration m = calibration::ToMessage(file, clock_(), version_ + 1);
  if (version_ > 0 && SameCalibration(m, current_)) {
    ++counters_.unchanged;
    spdlog::info("calibration: {} changed on disk but its content is the same: not re-published",
                 config_.calibration_file);
    return;
  }
  ++version_;
  current_ = m;
  current_file_ = file;
  if (!publisher_->Publish(current_)) {
    ++counters_.publish_failures;
    spdlog::error("calibration: publishing version {} failed (DDS refused the sample)", version_);
  } else {
    ++counters_.published;
  }
  if (m.label.Str() != file.label)
    spdlog::warn("calibration: label truncated to {} characters in the message",
                 msg::BoundedString<127>::kMaxLength);
  spdlog::info(
      "calibration: published version {} ({}) from {}: label '{}', c1 {} c2 {} p0 {}, "
      "l_u {} m, l_l {} m",
      version_, why, config_.calibration_file, m.label.Str(), m.c1, m.c2, m.p0, m.upper_arm_length,
      m.forearm_length);
}

bool CalibrationNode::CheckFile() {
  const FileStamp now = Look();
  if (now == seen_) return false;
  seen_ = now;
  if (!now.exists) {
    if (!missing_logged_)
      spdlog::warn("calibration: {} disappeared; keeping version {}", config_.calibration_file,
                   version_);
    missing_logged_ = true;
    return false;
  }
  missing_logged_ = false;
  const uint32_t before = version_;
  try {
    const calibration::CalibrationFile file =
        calibration::LoadCalibration(config_.calibration_file);
    Publish(file, "file changed");
  } catch (const std::exception& e) {
    ++counters_.reload_failures;
    spdlog::error("calibration: changed file rejected, keeping version {}: {}", version_, e.what());
    return false;
  }
  return version_ != before;
}

int CalibrationNode::Run(service::ShutdownFlag shutdown) {
  const auto period = std::chrono::duration<double>(config_.poll_s);
  auto next_poll = std::chrono::steady_clock::now() + period;
  while (!shutdown.requested()) {
    transport_.activity().WaitFor(std::chrono::milliseconds(20));
    dds::StatusEvent event;
    while (transport_.events().TryPop(&event)) {
      if (event.kind == dds::StatusKind::kMatched || event.kind == dds::StatusKind::kUnmatched ||
          event.kind == dds::StatusKind::kIncompatibleQos)
        spdlog::info("calibration: {} on {} (now {} matched)", dds::ToString(event.kind),
                     event.topic.View(), event.current_count);
    }
    if (std::chrono::steady_clock::now() >= next_poll) {
      CheckFile();
      next_poll = std::chrono::steady_clock::now() + period;
    }
  }
  return 0;
}

}  // namespace tonus::calibration_service
