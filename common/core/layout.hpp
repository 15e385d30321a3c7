#pragma once
// Where a Tonus binary finds the files Tonus ships (QoS profiles, default configs, calibration,
// damping table, thesis tables, Myo recordings, the bundled session).
//
// Two layouts, decided from the running executable's own path (/proc/self/exe), never from the
// current directory:
// - installed: the executable is <prefix>/bin/<name> and <prefix>/share/tonus exists. Read-only
//   data in <prefix>/share/tonus/{data,recordings}, configuration in <prefix>/etc/tonus, or in
//   /etc/tonus when the prefix is /usr (FHS: /usr/etc does not exist). Nothing is read from the
//   source or build tree the binary was built from.
// - build tree: anything else (build/bin/<name>, build/tests/<name>). Files come from the source
//   tree the binary was built from (deploy/config, deploy/qos, deploy/data, replay/data).
//
// `cmake --install` (top-level CMakeLists.txt) puts the files where the installed layout looks.

#include <string>

namespace tonus::core {

struct ShippedFiles {
  bool installed = false;      // which of the two layouts above
  std::string prefix;          // installed: <prefix>; build tree: the source tree
  std::string bin_dir;         // the directory of the running executable
  std::string config_dir;      // <service>.yaml, calibration.yaml, damping_table.yaml
  std::string profiles_xml;    // Fast DDS QoS profiles
  std::string data_dir;        // thesis_table_4_{1,2}.csv, thesis_positions.csv, myo-readings/
  std::string recordings_dir;  // session-p5p7/ (the bundled recording)
};

// The two layouts, pure (no file-system access): an installed prefix, a source tree.
ShippedFiles InstalledFiles(const std::string& prefix);
ShippedFiles SourceTreeFiles(const std::string& source_dir);

// The layout for an executable at `exe_path` (absolute, symlinks resolved) built from
// `source_dir`. Pure apart from one existence check of <exe dir>/../share/tonus.
ShippedFiles ResolveShippedFiles(const std::string& exe_path, const std::string& source_dir);

// The layout of the running process (resolved once; thread-safe).
const ShippedFiles& Shipped();

}  // namespace tonus::core
