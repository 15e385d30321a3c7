// tonus simulate: the thesis' comparison scenario (§4.2, spec §2.11) run through both stiffness
// methods, written as DIR/stiffness.csv and gnuplot figures (thesis Figs. 4.6, 4.7 and the
// stiffness ellipses along the path).

#include <filesystem>
#include <iostream>

#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"
#include "core/layout.hpp"
#include "fitting/simulate.hpp"
#include "fitting/trials.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

struct SimulateArgs {
  std::string calibration;
  std::string scenario = "thesis-4.2";
  std::string output;
  std::string positions;
  std::string previous_table;
  std::string gnuplot = "gnuplot";
  double raised_level = 0.5;
  double base_level = 0.0;
  bool no_plots = false;
};

int RunSimulate(const SimulateArgs& args) {
  // No --calibration: the shipped one (deploy/config in the build tree, etc/tonus installed).
  const std::string calibration_path = args.calibration.empty()
                                           ? core::Shipped().config_dir + "/calibration.yaml"
                                           : args.calibration;
  const calibration::CalibrationFile cal = calibration::LoadCalibration(calibration_path);
  const fitting::PositionTable layout =
      args.positions.empty() ? fitting::ThesisLayout() : fitting::ReadPositions(args.positions);
  for (int p : {5, 7})
    if (!layout.hand.count(p))
      throw std::runtime_error((args.positions.empty() ? layout.file : args.positions) +
                               ": posture " + std::to_string(p) + " (path end) is missing");
  fitting::ThesisScenarioOptions options;
  options.start = layout.hand.at(5).head<2>();
  options.end = layout.hand.at(7).head<2>();
  options.raised_level = args.raised_level;
  options.base_level = args.base_level;
  const auto previous = args.previous_table.empty()
                            ? stiffness::PreviousMethodCoefficients::Thesis()
                            : stiffness::PreviousMethodCoefficients::FromCsv(args.previous_table);
  const auto samples = fitting::SimulateThesisScenario(cal.model, previous, options);
  std::filesystem::create_directories(args.output);
  core::WriteFileAtomically(args.output + "/stiffness.csv", fitting::SimulationCsv(samples));
  std::cout << "wrote " << args.output << "/stiffness.csv (" << samples.size() << " samples)\n";
  if (!args.no_plots)
    for (const auto& f : fitting::PlotSimulation(samples, options, args.output, args.gnuplot))
      std::cout << "wrote " << f << "\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto args = std::make_shared<SimulateArgs>();
  app->add_option("--calibration", args->calibration,
                  "calibration YAML (default: the shipped calibration.yaml, " +
                      core::Shipped().config_dir + ")")
      ->check(CLI::ExistingFile);
  app->add_option("--scenario", args->scenario, "thesis-4.2: P5 -> P7 in 0.5 s, dt 0.01 s")
      ->check(CLI::IsMember({"thesis-4.2"}))
      ->capture_default_str();
  app->add_option("--output", args->output, "directory for stiffness.csv, plots.gp, *.png")
      ->required();
  app->add_option("--positions", args->positions,
                  "posture layout CSV (P5, P7 used; default: the built-in thesis layout)")
      ->check(CLI::ExistingFile);
  app->add_option("--previous-table", args->previous_table,
                  "previous-method coefficients (default: thesis Table 4.2)")
      ->check(CLI::ExistingFile);
  app->add_option("--raised-level", args->raised_level,
                  "nominal level in [0.2, 0.3) s (p = 2 level, COC = 100 level)")
      ->capture_default_str();
  app->add_option("--base-level", args->base_level, "nominal level outside it")
      ->capture_default_str();
  app->add_option("--gnuplot", args->gnuplot, "gnuplot executable")->capture_default_str();
  app->add_flag("--no-plots", args->no_plots, "only write the CSV");
  return [args] { return RunSimulate(*args); };
}

const bool kRegistered = RegisterCommand(
    "simulate", "run a stiffness scenario (thesis §4.2) through both methods, CSV + plots", Setup);

}  // namespace
}  // namespace tonus::cli
