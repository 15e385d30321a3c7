#include "core/layout.hpp"

#include <filesystem>
#include <system_error>

#ifndef TONUS_SOURCE_DIR
#error "TONUS_SOURCE_DIR must name the source tree (set by common/core/CMakeLists.txt)"
#endif

namespace tonus::core {
namespace fs = std::filesystem;

ShippedFiles InstalledFiles(const std::string& prefix_dir) {
  fs::path prefix = fs::path(prefix_dir).lexically_normal();
  if (!prefix.has_filename() && prefix.has_parent_path() && prefix != prefix.root_path())
    prefix = prefix.parent_path();  // "/usr/" is "/usr"
  ShippedFiles files;
  files.installed = true;
  files.prefix = prefix.string();
  files.bin_dir = (prefix / "bin").string();
  const fs::path share = prefix / "share" / "tonus";
  const fs::path etc = prefix == "/usr" ? fs::path("/etc/tonus") : prefix / "etc" / "tonus";
  files.config_dir = etc.string();
  files.profiles_xml = (etc / "tonus_profiles.xml").string();
  files.data_dir = (share / "data").string();
  files.recordings_dir = (share / "recordings").string();
  return files;
}

ShippedFiles SourceTreeFiles(const std::string& source_dir) {
  const fs::path src(source_dir);
  ShippedFiles files;
  files.prefix = src.string();
  files.config_dir = (src / "deploy" / "config").string();
  files.profiles_xml = (src / "deploy" / "qos" / "tonus_profiles.xml").string();
  files.data_dir = (src / "deploy" / "data").string();
  files.recordings_dir = (src / "replay" / "data").string();
  return files;
}

ShippedFiles ResolveShippedFiles(const std::string& exe_path, const std::string& source_dir) {
  const fs::path exe_dir = fs::path(exe_path).parent_path();
  const fs::path prefix = exe_dir.parent_path();
  std::error_code ec;
  ShippedFiles files =
      exe_dir.filename() == "bin" && fs::is_directory(prefix / "share" / "tonus", ec)
          ? InstalledFiles(prefix.string())
          : SourceTreeFiles(source_dir);
  files.bin_dir = exe_dir.string();
  return files;
}

const ShippedFiles& Shipped() {
  static const ShippedFiles files = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    // Without /proc (not Linux, or hidden) there is no executable path: the build-tree layout.
    return ResolveShippedFiles(ec ? std::string() : exe.string(), TONUS_SOURCE_DIR);
  }();
  return files;
}

}  // namespace tonus::core
