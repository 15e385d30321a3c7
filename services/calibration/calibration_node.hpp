#pragma once
// tonus-calibration node: publishes the calibration file (common/calibration) as msg::Calibration
// on `calibration` (profile tonus_calibration: reliable, transient local, keep last 1), so a
// stiffness service that starts later still gets it. The writer must stay alive for that, so the
// node runs until shutdown, polling the file's modification time every poll_s and re-publishing
// when it changed; a new file that does not load is logged and the old calibration kept.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "calibration/calibration_file.hpp"
#include "config/yaml_config.hpp"
#include "dds/transport.hpp"
#include "messages/messages.hpp"
#include "services/common/service.hpp"

namespace tonus::calibration_service {

struct CalibrationNodeConfig {
  std::string calibration_file;          // path of the calibration YAML (tonus-calibration/1)
  double poll_s = 1.0;                   // s, period of the modification-time check, > 0
  bool IsValid(std::string* why) const;  // names the field and value
};

struct CalibrationNodeCounters {
  uint64_t published = 0;        // calibrations published (version of the last one)
  uint64_t reload_failures = 0;  // changed files that did not load (old calibration kept)
  uint64_t unchanged = 0;        // files touched but with the same content (not re-published)
  uint64_t publish_failures = 0;
};

class CalibrationNode {
 public:
  using Clock = std::function<int64_t()>;  // ns; stamps of the published calibrations
  // Loads and publishes the file. Throws calibration::CalibrationError (naming file and field)
  // when the initial file does not load: a setup error, the service exits 1.
  // `clock` stamps each new calibration (default: system clock, the message originates here).
  CalibrationNode(const CalibrationNodeConfig& config, dds::Transport& transport,
                  const dds::EndpointOptions& endpoint, Clock clock = {});

  // Worker loop until shutdown: every poll_s CheckFile(). Returns 0.
  int Run(service::ShutdownFlag shutdown);
  // One poll: when the file's mtime or size changed since the last look, reload it and publish
  // it if it loads and differs. Never throws. Returns true when a new calibration was published.
  bool CheckFile();

  const msg::Calibration& current() const { return current_; }
  const calibration::CalibrationFile& current_file() const { return current_file_; }
  const CalibrationNodeCounters& counters() const { return counters_; }

 private:
  struct FileStamp {
    bool exists = false;
    std::filesystem::file_time_type mtime{};
    std::uintmax_t size = 0;
    bool operator==(const FileStamp& o) const {
      return exists == o.exists && mtime == o.mtime && size == o.size;
    }
  };
  FileStamp Look() const;
  void Publish(const calibration::CalibrationFile& file, const std::string& why);

  CalibrationNodeConfig config_;
  Clock clock_;
  dds::Transport& transport_;
  std::unique_ptr<dds::Publisher<msg::Calibration>> publisher_;
  calibration::CalibrationFile current_file_;
  msg::Calibration current_;
  FileStamp seen_;
  uint32_t version_ = 0;
  CalibrationNodeCounters counters_;
  bool missing_logged_ = false;
};

// The service's YAML (calibration_file, poll_s; unknown keys are errors); `flag` (--calibration)
// overrides calibration_file; both empty: deploy/config/calibration.yaml. Calls r.Finish();
// throws config::ConfigError naming the field.
CalibrationNodeConfig ReadConfig(config::ConfigReader& r, const std::string& flag);

// Same content, stamps and version aside (decides whether a touched file is re-published).
bool SameCalibration(const msg::Calibration& a, const msg::Calibration& b);

}  // namespace tonus::calibration_service
