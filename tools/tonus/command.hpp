#pragma once
// Subcommands of the `tonus` offline tool register themselves here: each <name>_command.cpp
// defines its options on the CLI11 subcommand it is handed and returns the function that runs it.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace tonus::cli {

// Runs the parsed command; returns the process exit code (0 success, 1 bad input, 2 usage).
using CommandRunner = std::function<int()>;
using CommandSetup = std::function<CommandRunner(CLI::App* subcommand)>;

struct CommandEntry {
  std::string name;
  std::string description;
  CommandSetup setup;
};

std::vector<CommandEntry>& CommandRegistry();

// Use at namespace scope in a command's .cpp: static const bool registered = RegisterCommand(...).
bool RegisterCommand(std::string name, std::string description, CommandSetup setup);

}  // namespace tonus::cli
