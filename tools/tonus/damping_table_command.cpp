// tonus damping-table: builds the damping lookup table (spec §2.8). Without trial files it
// produces the shipped default: the project's own identification run on synthetic perturbation
// data of a literature-typical arm, labelled as such in the file.

#include <iostream>

#include "core/csv.hpp"
#include "core/layout.hpp"
#include "damping/builder.hpp"
#include "damping/table.hpp"
#include "identification/imp_yaml.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {
namespace {

struct DampingTableArgs {
  std::string output;
  bool synthetic_default = false;
  std::vector<std::string> trials;  // x,y,z,level,IMP.yaml
  std::string positions;            // posture,x,y[,z] CSV for the synthetic default's grid
};

std::vector<Eigen::Vector3d> ReadPositions(const std::string& path) {
  const core::CsvTable table = core::ReadCsv(path, {"x", "y"});
  const std::size_t x = table.Require("x"), y = table.Require("y");
  const auto z = table.Find("z");
  std::vector<Eigen::Vector3d> positions;
  for (std::size_t row = 0; row < table.rows.size(); ++row) {
    for (std::size_t col = 0; col < table.header.size(); ++col) table.RequireFinite(row, col);
    positions.emplace_back(table.rows[row][x], table.rows[row][y], z ? table.rows[row][*z] : 0.0);
  }
  if (positions.empty()) throw core::InputError(path, table.header_line, "x", "no positions");
  return positions;
}

std::string ShippedPositions() { return core::Shipped().data_dir + "/thesis_positions.csv"; }

int Run(const DampingTableArgs& args) {
  if (args.synthetic_default == !args.trials.empty())
    throw std::invalid_argument("give either --synthetic-default or one or more --trial");
  damping::BuildResult result;
  if (args.synthetic_default) {
    damping::DefaultTableOptions options;
    // Default grid: the shipped thesis layout, so that the plain command rebuilds the shipped
    // deploy/config/damping_table.yaml.
    options.positions = ReadPositions(args.positions.empty() ? ShippedPositions() : args.positions);
    result = damping::WriteDefaultDampingTable(args.output, options);
  } else {
    std::vector<damping::IdentifiedTrial> trials;
    for (const auto& spec : args.trials) {
      // x,y,z,level,path
      std::vector<std::string> parts;
      std::size_t start = 0;
      for (int i = 0; i < 4; ++i) {
        const auto comma = spec.find(',', start);
        if (comma == std::string::npos)
          throw std::invalid_argument("--trial '" + spec + "': expected x,y,z,level,IMP.yaml");
        parts.push_back(spec.substr(start, comma - start));
        start = comma + 1;
      }
      parts.push_back(spec.substr(start));
      damping::IdentifiedTrial trial;
      try {
        trial.hand_position_m =
            Eigen::Vector3d(std::stod(parts[0]), std::stod(parts[1]), std::stod(parts[2]));
        trial.level = std::stoi(parts[3]);
      } catch (const std::exception&) {
        throw std::invalid_argument("--trial '" + spec + "': x, y, z, level must be numbers");
      }
      trial.result = identification::ReadImpedanceYaml(parts[4]);
      trial.label = parts[4];
      trials.push_back(trial);
    }
    result = damping::BuildDampingTable(trials, {{"source", "identified trials (tonus identify)"}});
    damping::WriteDampingTable(args.output, result.table);
  }
  std::cout << "wrote " << args.output << " with " << result.table.entries.size() << " entries\n";
  return 0;
}

CommandRunner Setup(CLI::App* app) {
  auto args = std::make_shared<DampingTableArgs>();
  app->add_option("--output", args->output, "damping table YAML to write")->required();
  app->add_flag("--synthetic-default", args->synthetic_default,
                "the shipped default: synthetic literature-typical arm, identified by tonus");
  app->add_option("--positions", args->positions,
                  "hand positions (posture,x,y[,z] CSV, m) of the synthetic default's grid "
                  "(default: the shipped layout, " +
                      ShippedPositions() + ")")
      ->check(CLI::ExistingFile);
  app->add_option("--trial", args->trials,
                  "one identified trial: x,y,z,level,IMP.yaml (m, 0 low/1 mid/2 high)");
  return [args] { return Run(*args); };
}

const bool kRegistered = RegisterCommand(
    "damping-table", "build the damping lookup table from identified trials", Setup);

}  // namespace
}  // namespace tonus::cli
