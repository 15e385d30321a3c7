#pragma once
// What `--version` prints for every Tonus binary: the project version (top-level
// CMakeLists.txt project()) and the git revision the build was configured from
// (`git describe --always --dirty` at configure time, "unknown" when the source is not a git
// checkout or git is missing).

#include <string>

namespace tonus::core {

const char* ProjectVersion();  // e.g. "0.1.0"
const char* GitRevision();     // e.g. "4ebb24a", "4ebb24a-dirty" or "unknown"
// "<program> <version> (git <revision>)", the one line every binary prints for --version.
std::string VersionLine(const std::string& program);

}  // namespace tonus::core
