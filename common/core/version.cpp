#include "core/version.hpp"

// Set on this file only (common/core/CMakeLists.txt), so a new revision recompiles one object.
#if !defined(TONUS_PROJECT_VERSION) || !defined(TONUS_GIT_REVISION)
#error "TONUS_PROJECT_VERSION and TONUS_GIT_REVISION must be defined by the build"
#endif

namespace tonus::core {

const char* ProjectVersion() { return TONUS_PROJECT_VERSION; }
const char* GitRevision() { return TONUS_GIT_REVISION; }

std::string VersionLine(const std::string& program) {
  return program + " " + ProjectVersion() + " (git " + GitRevision() + ")";
}

}  // namespace tonus::core
