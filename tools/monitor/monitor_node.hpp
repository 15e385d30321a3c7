#pragma once
// An independent subscriber of Tonus' estimate and command topics: writes what arrives, with
// the arrival time, to CSV files and prints a summary. Used by the README's main job, the
// multi-process tests and `tonus-bench pipeline`.

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dds/transport.hpp"
#include "services/common/service.hpp"

namespace tonus::monitor {

struct MonitorOptions {
  std::string output_dir;         // CSV files go here (must exist or be creatable)
  double duration_s = 0.0;        // [s] stop after this long (0: no limit)
  double idle_timeout_s = 0.0;    // [s] stop when nothing arrived for this long after the first
  uint64_t until_stiffness = 0;   // stop after this many arm/stiffness messages (0: no limit)
  uint64_t until_admittance = 0;  // stop after this many controller/admittance messages
  // --cells a,b: one node per cell on the one participant, each writing DIR/<cell>/ (empty: one
  // node in the process' own cell, writing DIR/ as before).
  std::vector<std::string> cells;
};

struct TopicCounts {
  uint64_t posture = 0, coactivation = 0, stiffness = 0, impedance = 0, admittance = 0;
  uint64_t stiffness_valid = 0, admittance_fallback = 0;
};

// What one cell's topics bring: CSV files in `output_dir`, counts and statistics. The Monitor
// below drives one or several of them.
class MonitorNode {
 public:
  // cell: unset = the transport's cell; else that cell's topics (EndpointOptions::cell).
  MonitorNode(std::string output_dir, dds::Transport& transport,
              const service::ServiceContext& context, std::optional<std::string> cell);
  // Takes what is queued and writes it; true when a sample arrived.
  bool Drain();
  void DrainStatus();
  void RecordEvent(const dds::StatusEvent& e);
  // Flushes every file and writes summary.yaml.
  void Finish();
  const TopicCounts& counts() const { return counts_; }
  uint64_t total() const {
    return counts_.posture + counts_.coactivation + counts_.stiffness + counts_.impedance +
           counts_.admittance;
  }
  // Human-readable summary of what arrived (also written to summary.yaml).
  std::string Summary() const;
  const std::string& cell() const { return cell_; }  // "" = the default cell
  const std::string& output_dir() const { return output_dir_; }

 private:
  std::string output_dir_;
  std::string cell_;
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
};

// The monitor process: its nodes (one per cell of --cells, or one), the stop conditions and the
// transport events, which it hands to the node of the event's cell.
class Monitor {
 public:
  Monitor(const MonitorOptions& options, dds::Transport& transport,
          const service::ServiceContext& context);
  // Runs until shutdown or a stop condition. Returns 0, or 1 when nothing arrived (in some cell)
  // or an --until-* count was not reached in every cell (the user asked for data and got none
  // or too little).
  int Run(service::ShutdownFlag shutdown);
  std::string Summary() const;
  const std::vector<std::unique_ptr<MonitorNode>>& nodes() const { return nodes_; }

 private:
  bool DrainAll();
  void DrainEvents();
  bool CountsReached() const;
  uint64_t Total() const;
  MonitorOptions options_;
  dds::Transport& transport_;
  service::NodeCounts* node_counts_;
  std::vector<std::unique_ptr<MonitorNode>> nodes_;
  int64_t last_arrival_ns_ = 0;
  int domain_ = 0;  // for messages
};

}  // namespace tonus::monitor
