#pragma once
// An independent subscriber of Tonus' estimate and command topics: writes what arrives, with
// the arrival time, to CSV files and prints a summary. Used by the README's main job, the
// multi-process tests and `tonus-bench pipeline`.

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "dds/transport.hpp"
#include "services/common/service.hpp"

namespace tonus::monitor {

struct MonitorOptions {
  std::string output_dir;         // CSV files go here (must exist or be creatable)
  double duration_s = 0.0;        // [s] stop after this long (0: no limit)
  double idle_timeout_s = 0.0;    // [s] stop when nothing arrived for this long after the first
  uint64_t until_stiffness = 0;   // stop after this many arm/stiffness messages (0: no limit)
  uint64_t until_admittance = 0;  // stop after this many controller/admittance messages
};

struct TopicCounts {
  uint64_t posture = 0, coactivation = 0, stiffness = 0, impedance = 0, admittance = 0;
  uint64_t stiffness_valid = 0, admittance_fallback = 0;
};

class MonitorNode {
 public:
  MonitorNode(const MonitorOptions& options, dds::Transport& transport,
              const service::ServiceContext& context);
  // Runs until shutdown or a stop condition. Returns 0, or 1 when nothing at all arrived or an
  // --until-* count was not reached (the user asked for data and got none / too little).
  int Run(service::ShutdownFlag shutdown);
  const TopicCounts& counts() const { return counts_; }
  // Human-readable summary of what arrived (also written to summary.yaml).
  std::string Summary() const;

 private:
  void Drain();
  void DrainEvents();
  void DrainStatus();
  MonitorOptions options_;
  dds::Transport& transport_;
  std::unique_ptr<dds::Subscriber<msg::ArmPosture>> posture_;
  std::unique_ptr<dds::Subscriber<msg::Coactivation>> coactivation_;
  std::unique_ptr<dds::Subscriber<msg::ArmStiffness>> stiffness_;
  std::unique_ptr<dds::Subscriber<msg::ArmImpedance>> impedance_;
  std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>> admittance_;
  std::unique_ptr<dds::Subscriber<msg::ProcessStatus>> status_;  // rt/tonus/status, not counted
  std::ofstream posture_csv_, coactivation_csv_, stiffness_csv_, impedance_csv_, admittance_csv_;
  std::ofstream reasons_csv_;  // mode/reason changes of controller/admittance (text)
  std::ofstream events_csv_;   // transport status events (matched, unmatched, lost, overflow...)
  std::ofstream status_csv_;   // every process' status (rt/tonus/status)
  std::map<std::string, msg::ProcessStatus> last_status_;  // by "process pid"
  uint64_t statuses_ = 0;
  service::NodeCounts* node_counts_ = nullptr;
  std::map<std::string, uint64_t> event_counts_;  // by StatusKind name
  std::string last_reason_;
  uint8_t last_mode_ = 255;
  TopicCounts counts_;
  // Running statistics for the summary.
  struct Stat {
    double min = 1e300, max = -1e300, sum = 0.0;
    uint64_t n = 0;
    void Add(double v) {
      min = v < min ? v : min;
      max = v > max ? v : max;
      sum += v;
      ++n;
    }
  };
  std::map<std::string, Stat> stats_;
  int64_t last_arrival_ns_ = 0;
  int domain_ = 0;  // for messages
};

}  // namespace tonus::monitor
