#pragma once
// Fuzz-target helper: the readers under test take paths, so each input is written to files in
// one private directory (mkdtemp under $TMPDIR, removed at exit).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace tonus::fuzz {

class FuzzDir {
 public:
  static FuzzDir& Get() {
    static FuzzDir dir;
    return dir;
  }
  const std::string& path() const { return path_; }
  // Writes bytes to <dir>/<name> (replacing it); returns the path.
  std::string Write(const std::string& name, const uint8_t* data, std::size_t size) {
    const std::string p = path_ + "/" + name;
    if (FILE* f = std::fopen(p.c_str(), "wb")) {
      if (size > 0) std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
    return p;
  }
  ~FuzzDir() {
    // Small and flat: the names the targets use.
    for (const char* n : kNames) std::remove((path_ + "/" + n).c_str());
    ::rmdir(path_.c_str());
  }

  // Every file name a target may write (removed at exit).
  static constexpr const char* kNames[] = {
      "in.csv",  "emg-1.csv",     "orientation-1.csv", "accelerometer-1.csv", "gyro-1.csv",
      "in.yaml", "metadata.yaml", "bag_0.db3",         "bag_0.db3-journal"};

 private:
  FuzzDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string t = std::string(tmp && *tmp ? tmp : "/tmp") + "/tonus_fuzz_XXXXXX";
    std::vector<char> buf(t.begin(), t.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr) std::abort();
    path_ = buf.data();
  }
  std::string path_;
};

// Splits the input at NUL bytes into at most `n` parts (the rest stays in the last one).
inline std::vector<std::string> SplitParts(const uint8_t* data, std::size_t size, std::size_t n) {
  std::vector<std::string> parts(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && parts.size() < n) {
      parts.emplace_back();
      continue;
    }
    parts.back().push_back(static_cast<char>(data[i]));
  }
  parts.resize(n);
  return parts;
}

}  // namespace tonus::fuzz
