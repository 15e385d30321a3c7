// tonus-bench cells [N]: N operator/robot cells (docs/dds.md, "Cells") on one DDS domain on this
// machine, each a whole pipeline (the six services, started as `tonus-bench pipeline` starts
// them: pipeline_support.hpp, with --cell cK) fed by its own tonus-replay of the bundled
// recording in real time, its stamps moved to the present (--restamp). This process subscribes
// to every cell's controller/admittance on one participant (one reader per cell,
// EndpointOptions::cell) and measures arrival time - source_stamp_ns per cell, as the pipeline
// benchmark does for one. CPU time and resident memory of every process come from /proc
// (ReadProcStats), sampled every 0.5 s while the replays run. Without N: N = 1, 2, 4, 8.
// Figures are printed, never asserted.
// Last line: cells=.. latency_p50_us=.. latency_p99_us=.. cpu_per_cell_pct=.. rss_per_cell_mb=..
//            (comma-separated, one value per N; latency of the worst cell; CPU and RSS of the
//            six services of a cell, without its replay)

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "dds/fastdds_transport.hpp"
#include "tools/bench/bench.hpp"
#include "tools/bench/pipeline_support.hpp"
#include "tools/launch/process.hpp"

namespace tonus::bench {
namespace {

struct Args {
  PipelineArgs pipeline;
  std::vector<int> cells;  // empty: 1, 2, 4, 8
};

// One process of the run: its cell, its program and what /proc says about it.
struct Member {
  std::string cell, name;
  pid_t pid = -1;
  ProcStats first, last;  // at the start of the measured window, and the last reading
  double peak_mb = 0.0;   // largest VmRSS seen while measuring
};

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

int64_t SystemNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct CurvePoint {
  int cells = 0;
  double p50_us = NAN, p99_us = NAN;  // the worst cell's
  double cpu_per_cell_pct = 0.0;      // mean over cells, % of one core, the six services
  double rss_per_cell_mb = 0.0;       // mean over cells, sum of the peak VmRSS of the services
};

// % of one core a member used over `wall_s`.
double CpuPct(const Member& m, double wall_s) {
  return (m.last.cpu_s - m.first.cpu_s) / wall_s * 100.0;
}

void PrintTables(const std::vector<std::string>& cells, const std::vector<Member>& members,
                 const std::vector<std::vector<double>>& latency_us, double wall_s,
                 CurvePoint* point) {
  const double n = static_cast<double>(cells.size());
  std::printf("  %-6s %9s %9s %9s %14s %14s %14s\n", "cell", "commands", "p50_us", "p99_us",
              "cpu_%core", "+replay_%core", "rss_sum_MB");
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double cpu = 0.0, replay_cpu = 0.0, rss = 0.0;
    for (const auto& m : members)
      if (m.cell == cells[c]) {
        if (m.name == "replay") {
          replay_cpu += CpuPct(m, wall_s);
          continue;
        }
        cpu += CpuPct(m, wall_s);
        rss += m.peak_mb;
      }
    const double p50 = Percentile(latency_us[c], 0.5), p99 = Percentile(latency_us[c], 0.99);
    std::printf("  %-6s %9zu %9.0f %9.0f %14.1f %14.1f %14.1f\n", cells[c].c_str(),
                latency_us[c].size(), p50, p99, cpu, cpu + replay_cpu, rss);
    if (!(p50 <= point->p50_us)) point->p50_us = p50;  // the worst cell (NaN first)
    if (!(p99 <= point->p99_us)) point->p99_us = p99;
    point->cpu_per_cell_pct += cpu / n;
    point->rss_per_cell_mb += rss / n;
  }
  std::printf("  %-13s %12s %12s %12s\n", "process", "rss_MB", "peak_rss_MB", "cpu_%core");
  std::vector<std::string> names = Pipeline::Names();
  names.push_back("replay");
  for (const auto& name : names) {
    double rss = 0.0, hwm = 0.0, cpu = 0.0;
    for (const auto& m : members)
      if (m.name == name) {
        rss += m.peak_mb / n;
        hwm = std::max(hwm, m.last.peak_mb);
        cpu += CpuPct(m, wall_s) / n;
      }
    std::printf("  %-13s %12.1f %12.1f %12.2f\n", name.c_str(), rss, hwm, cpu);
  }
  std::cout << "  (per process: mean over the cells of the largest VmRSS seen, the largest VmHWM "
               "of any cell, mean CPU over the "
            << wall_s << " s replay; load average after: " << LoadAverage() << ")\n";
}

CurvePoint RunCells(const Args& args, int n, const std::string& dir) {
  std::cout << "\n== " << n << " cell" << (n > 1 ? "s" : "") << " on domain "
            << args.pipeline.domain << " (load average before: " << LoadAverage() << ")\n";
  const std::string run_dir = dir + "/" + std::to_string(n) + "_cells";
  std::filesystem::create_directories(run_dir);
  std::vector<std::string> cells;
  std::vector<PipelineArgs> cell_args;
  std::vector<std::unique_ptr<Pipeline>> pipelines;  // each returns once its services are wired
  for (int i = 1; i <= n; ++i) {
    cells.push_back("c" + std::to_string(i));
    cell_args.push_back(args.pipeline);
    cell_args.back().cell = cells.back();
    pipelines.push_back(std::make_unique<Pipeline>(cell_args.back(), false, run_dir));
  }
  dds::DdsConfig config = BenchDdsConfig(args.pipeline);
  config.participant_name = "tonus_bench_cells";
  dds::FastDdsTransport transport(config);
  std::vector<std::unique_ptr<dds::Subscriber<msg::AdmittanceCommand>>> admittance;
  for (const auto& cell : cells) {
    dds::EndpointOptions o;
    o.cell = cell;
    admittance.push_back(transport.CreateSubscriber<msg::AdmittanceCommand>(o));
  }
  // Every retuner publishes on its own tick from the start (fallback): matched = wired.
  const bool matched = launch::WaitUntil(
      [&] {
        for (auto& a : admittance)
          if (a->status().matched_writers == 0) return false;
        return true;
      },
      std::chrono::seconds(60));
  if (!matched) throw std::runtime_error("a cell's retuner did not match within 60 s");
  std::vector<std::unique_ptr<launch::ChildProcess>> replays;
  std::vector<Member> members;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (const auto& name : Pipeline::Names())
      members.push_back({cells[c], name, pipelines[c]->Pid(name), {}, {}, 0.0});
    auto argv = ReplayArgs(cell_args[c]);
    argv.insert(argv.end(), {"--speed", "1", "--restamp", "--wait-subscribers", "1",
                             "--wait-timeout", "60", "--no-progress"});
    replays.push_back(
        std::make_unique<launch::ChildProcess>(argv, run_dir + "/" + cells[c] + "_replay.log"));
    members.push_back({cells[c], "replay", replays.back()->pid(), {}, {}, 0.0});
  }
  for (auto& m : members) m.first = m.last = ReadProcStats(m.pid);
  const double t0 = NowNs();
  std::vector<std::vector<double>> latency_us(cells.size());
  std::vector<int64_t> last_source(cells.size(), 0);
  double next_sample = 0.0;
  const auto replays_running = [&] {
    for (auto& r : replays)
      if (r->Running()) return true;
    return false;
  };
  while (replays_running()) {
    transport.activity().WaitFor(std::chrono::milliseconds(20));
    const int64_t now = SystemNs();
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
        const ProcStats s = ReadProcStats(m.pid);
        if (!s.ok) continue;
        m.last = s;
        m.peak_mb = std::max(m.peak_mb, s.rss_mb);
      }
    }
  }
  const double wall_s = (NowNs() - t0) / 1e9;
  for (auto& m : members)
    if (m.name != "replay") {
      const ProcStats s = ReadProcStats(m.pid);
      if (s.ok) m.last = s;
    }
  int failed_replays = 0;
  for (auto& r : replays)
    if (r->Stop() != 0) ++failed_replays;
  // Downstream cells first, each downstream service first (Pipeline's destructor).
  while (!pipelines.empty()) pipelines.pop_back();
  if (failed_replays > 0)
    std::cout << "  (" << failed_replays << " replays exited non-zero; logs in " << run_dir
              << ")\n";
  CurvePoint point;
  point.cells = n;
  PrintTables(cells, members, latency_us, wall_s, &point);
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
            << " cores; recording " << args.pipeline.recording << "\n";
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
      AddPipelineOptions(app, &args->pipeline);
      return [args] {
        dds::DomainLease lease;  // held while the benchmark runs
        Args resolved = *args;
        resolved.pipeline.domain = ResolveDomain(resolved.pipeline.domain, &lease);
        return Run(resolved);
      };
    });

}  // namespace
}  // namespace tonus::bench
