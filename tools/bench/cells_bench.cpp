// tonus-bench cells [N]: N operator/robot cells (docs/dds.md, "Cells") on one DDS domain on this
// machine, each a whole pipeline (the six services) fed by its own tonus-replay of the bundled
// recording in real time, with its stamps moved to the present (--restamp). This process
// subscribes to every cell's controller/admittance on one participant and measures arrival time
// - source_stamp_ns per cell, as `tonus-bench pipeline` does for one. CPU time and resident
// memory of every process come from /proc/<pid>/stat and /proc/<pid>/status (proc_stats.hpp).
// Without N: the curve N = 1, 2, 4, 8. Figures are printed, never asserted.
// Last line: cells=.. latency_p50_us=.. latency_p99_us=.. cpu_per_cell_pct=.. rss_per_cell_mb=..
//            (comma-separated, one value per N; latency of the worst cell)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "core/layout.hpp"
#include "dds/domain_lease.hpp"
#include "dds/fastdds_transport.hpp"
#include "tools/bench/bench.hpp"
#include "tools/bench/proc_stats.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {
namespace {

struct Args {
  int domain = -1;  // -1: TONUS_DOMAIN_ID, else a free id leased on this host
  std::string recording = core::Shipped().recordings_dir + "/session-p5p7";
  std::string participant_profile = "tonus_participant_shm";
  std::vector<int> cells;  // empty: 1, 2, 4, 8
};

const char* const kCellServices[] = {"calibration", "posture", "coactivation",
                                     "stiffness",   "damping", "retuner"};

// One process of the run: which cell, which program, and what /proc says about it.
struct Member {
  std::string cell, name;
  std::unique_ptr<launch::ChildProcess> process;
  ProcStats first, last;  // at the start of the measured window, and the last reading
  double peak_mb = 0.0;   // largest VmRSS seen while measuring
};

std::vector<std::string> CellArgv(const Args& args, const std::string& program,
                                  const std::string& cell) {
  return {core::Shipped().bin_dir + "/tonus-" + program,
          "--domain",
          std::to_string(args.domain),
          "--participant-profile",
          args.participant_profile,
          "--cell",
          cell,
          "--log-level",
          "warn"};
}

std::vector<std::string> ServiceArgv(const Args& args, const std::string& name,
                                     const std::string& cell) {
  const std::string config_dir = core::Shipped().config_dir;
  std::vector<std::string> argv = CellArgv(args, name, cell);
  // calibration.yaml is the calibration itself; the service's settings have another name.
  const std::string config =
      config_dir + "/" + (name == "calibration" ? "calibration_service" : name) + ".yaml";
  if (std::ifstream(config).good()) argv.insert(argv.end(), {"--config", config});
  if (name == "calibration")
    argv.insert(argv.end(), {"--calibration", config_dir + "/calibration.yaml"});
  if (name == "damping") argv.insert(argv.end(), {"--table", config_dir + "/damping_table.yaml"});
  return argv;
}

std::vector<std::string> ReplayArgv(const Args& args, const std::string& cell) {
  std::vector<std::string> argv = CellArgv(args, "replay", cell);
  argv.insert(argv.end(), {"--myo-upper", args.recording + "/upper_arm", "--myo-forearm",
                           args.recording + "/forearm", "--robot",
                           args.recording + "/robot_state.csv", "--speed", "1", "--restamp",
                           "--wait-subscribers", "1", "--wait-timeout", "120", "--no-progress"});
  return argv;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct CurvePoint {
  int cells = 0;
  double p50_us = NAN, p99_us = NAN;  // the worst cell's
  double cpu_per_cell_pct = 0.0;      // mean over cells, % of one core, services + replay
  double rss_per_cell_mb = 0.0;       // mean over cells, sum of the peak RSS of its processes
};

CurvePoint RunCells(const Args& args, int n, const std::string& dir) {
  std::cout << "\n== " << n << " cell" << (n > 1 ? "s" : "") << " on domain " << args.domain
            << " (load average before: " << LoadAverage() << ")\n";
  std::vector<std::string> cells;
  for (int i = 1; i <= n; ++i) cells.push_back("c" + std::to_string(i));
  std::vector<Member> members;
  const auto start = [&](const std::string& cell, const std::string& name,
                         std::vector<std::string> argv) {
    Member m;
    m.cell = cell;
    m.name = name;
    m.process = std::make_unique<launch::ChildProcess>(
        std::move(argv), dir + "/" + std::to_string(n) + "_" + cell + "_" + name + ".log");
    members.push_back(std::move(m));
  };
  for (const auto& cell : cells)
    for (const char* name : kCellServices) {
      start(cell, name, ServiceArgv(args, name, cell));
      // calibration is transient-local: started first, its late joiners get it at once.
      if (std::string(name) == "calibration")
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  dds::DdsConfig config;
  config.domain_id = args.domain;
  config.profiles_xml = core::Shipped().profiles_xml;
  config.participant_profile = args.participant_profile;
  config.participant_name = "tonus_bench_cells";
  dds::FastDdsTransport transport(config);
  std::vector<std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>>> admittance;
  for (const auto& cell : cells) {
    dds::EndpointOptions o;
    o.cell = cell;
    admittance.push_back(transport.CreateSubscriber<msg::AdmittanceCommand>(o));
  }
  // Every retuner publishes on its own tick from the start (fallback): matched = wired.
  const bool wired = launch::WaitUntil(
      [&] {
        for (auto& a : admittance)
          if (a->status().matched_writers == 0) return false;
        return true;
      },
      std::chrono::seconds(120));
  for (auto& m : members)
    if (!m.process->Running())
      throw std::runtime_error(m.process->CommandLine() + " exited at start:\n" + m.process->Log());
  if (!wired) throw std::runtime_error("a cell's retuner did not match within 120 s");
  for (const auto& cell : cells) start(cell, "replay", ReplayArgv(args, cell));
  for (auto& m : members) m.first = m.last = ReadProcStats(m.process->pid());
  const double t0 = NowNs();
  std::vector<std::vector<double>> latency_us(cells.size());
  std::vector<int64_t> last_source(cells.size(), 0);
  double next_sample = 0.0;
  const auto replays_running = [&] {
    for (auto& m : members)
      if (m.name == "replay" && m.process->Running()) return true;
    return false;
  };
  while (replays_running()) {
    transport.activity().WaitFor(std::chrono::milliseconds(20));
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    for (std::size_t c = 0; c < cells.size(); ++c)
      admittance[c]->Drain([&](const msg::AdmittanceCommand& m) {
        // Each sensor sample once: the first command that derives from it.
        if (m.source_stamp_ns > last_source[c]) {
          latency_us[c].push_back(static_cast<double>(now - m.source_stamp_ns) / 1e3);
          last_source[c] = m.source_stamp_ns;
        }
      });
    // /proc every 0.5 s: a replay's last reading is at most that old when it exits.
    if (NowNs() >= next_sample) {
      next_sample = NowNs() + 0.5e9;
      for (auto& m : members) {
        const ProcStats s = ReadProcStats(m.process->pid());
        if (!s.ok) continue;
        m.last = s;
        m.peak_mb = std::max(m.peak_mb, s.rss_mb);
      }
    }
  }
  const double wall_s = (NowNs() - t0) / 1e9;
  for (auto& m : members)
    if (m.name != "replay") {
      const ProcStats s = ReadProcStats(m.process->pid());
      if (s.ok) m.last = s;
    }
  int failed_replays = 0;
  for (auto& m : members)
    if (m.name == "replay" && m.process->Stop() != 0) ++failed_replays;
  for (auto it = members.rbegin(); it != members.rend(); ++it) it->process->Stop();
  if (failed_replays > 0)
    std::cout << "  (" << failed_replays << " replays exited non-zero; logs in " << dir << ")\n";

  CurvePoint point;
  point.cells = n;
  std::printf("  %-6s %9s %9s %9s %12s %12s\n", "cell", "commands", "p50_us", "p99_us", "cpu_%core",
              "rss_sum_MB");
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double cpu = 0.0, rss = 0.0;
    for (const auto& m : members)
      if (m.cell == cells[c]) {
        cpu += (m.last.cpu_s - m.first.cpu_s) / wall_s * 100.0;
        rss += m.peak_mb;
      }
    const double p50 = Percentile(latency_us[c], 0.5), p99 = Percentile(latency_us[c], 0.99);
    std::printf("  %-6s %9zu %9.0f %9.0f %12.1f %12.1f\n", cells[c].c_str(), latency_us[c].size(),
                p50, p99, cpu, rss);
    if (!(p50 <= point.p50_us)) point.p50_us = p50;  // the worst cell (NaN first)
    if (!(p99 <= point.p99_us)) point.p99_us = p99;
    point.cpu_per_cell_pct += cpu / n;
    point.rss_per_cell_mb += rss / n;
  }
  std::printf("  %-13s %12s %12s %12s\n", "process", "rss_MB", "peak_rss_MB", "cpu_%core");
  std::vector<std::string> names(std::begin(kCellServices), std::end(kCellServices));
  names.push_back("replay");
  for (const auto& name : names) {
    double rss = 0.0, hwm = 0.0, cpu = 0.0;
    for (const auto& m : members)
      if (m.name == name) {
        rss += m.peak_mb / n;
        hwm = std::max(hwm, m.last.peak_mb);
        cpu += (m.last.cpu_s - m.first.cpu_s) / wall_s * 100.0 / n;
      }
    std::printf("  %-13s %12.1f %12.1f %12.2f\n", name.c_str(), rss, hwm, cpu);
  }
  std::cout << "  (per process: mean over the cells of the largest VmRSS seen, the largest VmHWM, "
               "CPU over the "
            << wall_s << " s replay; load average after: " << LoadAverage() << ")\n";
  return point;
}

std::string Join(const std::vector<CurvePoint>& points, double CurvePoint::*field, int digits) {
  std::string s;
  for (const auto& p : points) {
    char v[32];
    std::snprintf(v, sizeof v, "%.*f", digits, p.*field);
    s += (s.empty() ? "" : ",") + std::string(v);
  }
  return s;
}

int Run(const Args& args) {
  const std::string dir = launch::MakeTempDir("bench_cells");
  std::cout << "logs in " << dir << "; " << std::thread::hardware_concurrency()
            << " cores; recording " << args.recording << "\n";
  std::vector<int> counts = args.cells;
  if (counts.empty()) counts = {1, 2, 4, 8};
  std::vector<CurvePoint> points;
  for (int n : counts) points.push_back(RunCells(args, n, dir));
  std::cout << "\ncells  p50_us(worst)  p99_us(worst)  cpu_%core/cell  rss_MB/cell\n";
  for (const auto& p : points)
    std::printf("%5d %14.0f %14.0f %15.1f %12.1f\n", p.cells, p.p50_us, p.p99_us,
                p.cpu_per_cell_pct, p.rss_per_cell_mb);
  std::string cells;
  for (const auto& p : points) cells += (cells.empty() ? "" : ",") + std::to_string(p.cells);
  std::cout << "cells=" << cells << " latency_p50_us=" << Join(points, &CurvePoint::p50_us, 0)
            << " latency_p99_us=" << Join(points, &CurvePoint::p99_us, 0)
            << " cpu_per_cell_pct=" << Join(points, &CurvePoint::cpu_per_cell_pct, 1)
            << " rss_per_cell_mb=" << Join(points, &CurvePoint::rss_per_cell_mb, 1) << "\n";
  return 0;
}

const bool kRegistered = RegisterBench(
    "cells",
    "N cells on one domain replaying in real time: latency per cell, CPU per cell, RSS per "
    "service (no N: N = 1, 2, 4, 8)",
    [](CLI::App* app) {
      auto args = std::make_shared<Args>();
      app->add_option("N", args->cells, "how many cells (1..32; several: one run each)")
          ->check(CLI::Range(1, 32));
      // The services' rule (dds::CheckDomainIdText): an explicit -1 is an error, not "unset".
      app->add_option("--domain", args->domain,
                      "DDS domain id 0..232 (default: TONUS_DOMAIN_ID, else a free leased id)")
          ->check(CLI::Validator([](std::string& text) { return dds::CheckDomainIdText(text); },
                                 "0..232"));
      app->add_option("--recording", args->recording, "Myo CSV session directory")
          ->capture_default_str();
      app->add_option("--participant-profile", args->participant_profile,
                      "transport: tonus_participant_shm or tonus_participant_udp_localhost")
          ->capture_default_str();
      return [args] {
        dds::DomainLease lease;  // held while the benchmark runs
        Args resolved = *args;
        if (resolved.domain < 0) {
          const char* env = std::getenv("TONUS_DOMAIN_ID");
          if (env != nullptr && *env != '\0') {
            resolved.domain = std::atoi(env);
          } else {
            lease = dds::DomainLease::Acquire(1);
            resolved.domain = lease.base();
          }
        }
        return Run(resolved);
      };
    });

}  // namespace
}  // namespace tonus::bench
