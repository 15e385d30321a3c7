// tonus-bench: prints figures; the last line of each benchmark is machine-readable key=value.
#include <iostream>
#include <map>

#include "core/version.hpp"
#include "tools/bench/bench.hpp"

namespace tonus::bench {
std::vector<BenchEntry>& BenchRegistry() {
  static std::vector<BenchEntry> registry;
  return registry;
}
bool RegisterBench(std::string name, std::string description, BenchSetup setup) {
  BenchRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
  return true;
}
}  // namespace tonus::bench

int main(int argc, char** argv) {
  using namespace tonus::bench;
  CLI::App app{"tonus-bench: speed and latency figures of Tonus", "tonus-bench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", tonus::core::VersionLine("tonus-bench"),
                       "print the version and the git revision built from, and exit");
  std::map<CLI::App*, BenchRunner> runners;
  for (const auto& entry : BenchRegistry()) {
    CLI::App* sub = app.add_subcommand(entry.name, entry.description);
    runners[sub] = entry.setup(sub);
  }
  CLI11_PARSE(app, argc, argv);
  for (auto& [sub, run] : runners)
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "tonus-bench " << sub->get_name() << ": error: " << e.what() << "\n";
        return 1;
      }
    }
  return 2;
}
