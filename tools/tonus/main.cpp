// tonus: the offline tool. Same library code as the live services, so offline and live numbers
// are identical (spec §1). Every subcommand has --help; bad input exits non-zero with a message
// naming file, line and field, and never leaves a partial output file.

#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>
#include <map>

#include "core/version.hpp"
#include "tools/tonus/command.hpp"

namespace tonus::cli {

std::vector<CommandEntry>& CommandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

bool RegisterCommand(std::string name, std::string description, CommandSetup setup) {
  CommandRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
  return true;
}

}  // namespace tonus::cli

int main(int argc, char** argv) {
  using namespace tonus::cli;
  CLI::App app{"tonus: human-arm impedance estimation (offline tool)", "tonus"};
  app.require_subcommand(1);
  constexpr int kUsageError = 2;
  app.footer(
      "Exit status: 0 success; 1 bad input or failed run (the message names file, line and field; "
      "no partial output file is left); 2 usage error (unknown command or option, missing "
      "required option, a value the option does not accept, e.g. a file that does not exist).");
  app.set_version_flag("--version", tonus::core::VersionLine("tonus"),
                       "print the version and the git revision built from, and exit");
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->capture_default_str();
  auto& registry = CommandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  std::map<CLI::App*, CommandRunner> runners;
  for (const auto& entry : registry) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    runners[sub] = entry.setup(sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version print and give 0; any usage error (unknown option or command, missing
    // required option, bad value) gives kUsageError, not CLI11's own 105..114 (the footer says so).
    return app.exit(e) == 0 ? 0 : kUsageError;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  for (auto& [sub, runner] : runners) {
    if (!sub->parsed()) continue;
    try {
      return runner();
    } catch (const std::exception& e) {
      std::cerr << "tonus " << sub->get_name() << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
