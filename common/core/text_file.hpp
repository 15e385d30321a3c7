#pragma once
// Opening input files with one message for every file Tonus cannot read:
//   "<file>: cannot open (No such file or directory)"
// (the system's reason, from errno), whatever the reader (CSV, YAML, recordings).

#include <fstream>
#include <optional>
#include <string>

namespace tonus::core {

// Why `path` cannot be read as a file: "cannot open (<reason>)", or nullopt when it can. A
// directory is "cannot open (Is a directory)" (std::ifstream would open it and read nothing).
std::optional<std::string> WhyUnreadable(const std::string& path);

// "<path>: cannot open (<reason>)" for a path WhyUnreadable() refuses.
std::string CannotOpenMessage(const std::string& path, const std::string& why);

// Throws InputError "<path>: cannot open (<reason>)" when WhyUnreadable() refuses `path`.
void RequireReadable(const std::string& path);

// An open stream on `path`; throws InputError "<path>: cannot open (<reason>)" otherwise.
std::ifstream OpenForReading(const std::string& path);

// The whole content of `path`; throws InputError "<path>: cannot open (<reason>)" when it cannot
// be opened and "<path>: read failed (<reason>)" when reading fails half-way.
std::string ReadTextFile(const std::string& path);

}  // namespace tonus::core
