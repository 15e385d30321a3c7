// tonus-robotsim-demo: runs the default closed-loop scenario with the retuner, a fixed low and a
// fixed high damping, writes one CSV per run into --output and prints the measured figures.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "core/version.hpp"
#include "robotsim/scenario.hpp"

int main(int argc, char** argv) {
  using namespace tonus::robotsim;
  CLI::App app{"Closed-loop admittance retuning demo (simulated arm + robot)",
               "tonus-robotsim-demo"};
  app.set_version_flag("--version", tonus::core::VersionLine("tonus-robotsim-demo"),
                       "print the version and the git revision built from, and exit");
  std::string out_dir = "robotsim-out";
  double delay_s = 0.03;
  app.add_option("--output", out_dir, "directory for retuned.csv, fixed_low.csv, fixed_high.csv")
      ->capture_default_str();
  app.add_option("--delay", delay_s, "loop delay in s (multiple of 1 ms)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::filesystem::create_directories(out_dir);
    ScenarioConfig base = DefaultScenario(ControllerKind::kRetuned);
    base.robot.loop_delay_s = delay_s;
    base.retuner.stability.loop_delay_s = delay_s;
    struct Run {
      const char* name;
      ScenarioConfig cfg;
    } runs[3] = {{"retuned", base}, {"fixed_low", base}, {"fixed_high", base}};
    runs[1].cfg.controller = ControllerKind::kFixed;
    runs[1].cfg.fixed = FixedLowSet(base);
    runs[2].cfg.controller = ControllerKind::kFixed;
    runs[2].cfg.fixed = FixedHighSet(base);
    std::printf("%-11s %9s %9s %9s %10s %10s %9s %8s %9s\n", "run", "rmsF[N]", "peakF[N]",
                "work[J]", "early[m/s]", "late[m/s]", "growth", "diverged", "minT*[s]");
    for (const Run& r : runs) {
      const ScenarioResult res = RunScenario(r.cfg);
      WriteScenarioCsv(out_dir + "/" + r.name + ".csv", res);
      std::printf("%-11s %9.3f %9.3f %9.4f %10.2e %10.2e %9.3g %8d %9.4f\n", r.name,
                  res.relaxed_rms_force_n, res.relaxed_peak_force_n, res.relaxed_work_j,
                  res.early_peak_speed_m_s, res.late_peak_speed_m_s, res.growth_ratio,
                  res.diverged ? 1 : 0, res.min_delay_margin_s);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tonus-robotsim-demo: %s\n", e.what());
    return 1;
  }
  return 0;
}
