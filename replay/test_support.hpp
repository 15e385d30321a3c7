#pragma once
// Test helpers of replay/ (tests only): temporary directories, a small synthesized session, an
// independent CSV parser (plain text splitting, not the recording library) to compute what a
// replay must publish, and child processes.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "messages/messages.hpp"
#include "recording/synthesis.hpp"

extern char** environ;

namespace tonus::replay::testing {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = fs::temp_directory_path() / ("tonus_replay_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    if (std::getenv("TONUS_KEEP_TEST_DIRS") == nullptr) fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& child) const { return (path_ / child).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A 3.5 s session (calibration 0.5 s, MVC 0.5 s, settle 0.25 s, approach 0.5 s, one repetition at
// high co-activation, final 0.25 s): 701 EMG and 176 IMU rows per armband, 701 robot rows.
inline recording::SynthesisOptions SmallSessionOptions(const std::string& dir, uint64_t seed) {
  recording::SynthesisOptions o;
  o.output_dir = dir;
  o.myo_readings_dir = std::string(TONUS_DATA_DIR) + "/myo-readings";
  o.seed = seed;
  o.calibration_hold_s = 0.5;
  o.mvc_s = 0.5;
  o.settle_s = 0.25;
  o.move_s = 0.5;
  o.hold_s = 0.25;
  o.repetitions = 1;
  o.levels = {recording::ActivationLevel::kHigh};
  return o;
}

inline recording::SynthesisSummary SynthesizeSmall(const std::string& dir, uint64_t seed = 7) {
  return recording::SynthesizeSession(SmallSessionOptions(dir, seed));
}

// The only file of `dir` whose name starts with `kind` + "-".
inline std::string FindFile(const std::string& dir, const std::string& kind) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kind + "-", 0) == 0) return e.path().string();
  }
  return "";
}

// Rows of a CSV file as text fields (header dropped), split at commas. Independent of the
// recording library on purpose.
inline std::vector<std::vector<std::string>> CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

// Replaces line `line` (1-based, header = 1) of a file with `text`.
inline void ReplaceLine(const std::string& path, std::size_t line, const std::string& text) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  in.close();
  lines.at(line - 1) = text;
  std::ofstream out(path, std::ios::trunc);
  for (const auto& x : lines) out << x << "\n";
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child process with stdout/stderr redirected to files.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& out_path,
        const std::string& err_path)
      : out_path_(out_path), err_path_(err_path) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  bool running() const { return pid_ > 0 && !exited_; }
  // Non-blocking: true once the child exited (exit_code() then valid).
  bool Poll() {
    if (!running()) return exited_;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    return exited_;
  }
  // Waits up to timeout; kills the child after it (exit code -1).
  int Wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!Poll()) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid_, SIGKILL);
        int status = 0;
        ::waitpid(pid_, &status, 0);
        exited_ = true;
        code_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return code_;
  }
  void Signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  int exit_code() const { return code_; }
  std::string out() const { return ReadText(out_path_); }
  std::string err() const { return ReadText(err_path_); }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
  std::string out_path_, err_path_;
};

// What a replay of a synthesized session must publish, computed from the CSV text alone: per
// topic, in stamp order (ties: upper arm first), with seq = row index per armband.
struct ExpectedSession {
  std::vector<msg::EmgSample> emg;
  std::vector<msg::ImuSample> imu;
  std::vector<msg::RobotState> robot;
};

inline ExpectedSession ExpectedFromCsv(const std::string& session_dir) {
  ExpectedSession x;
  const std::string bands[2] = {session_dir + "/upper_arm", session_dir + "/forearm"};
  for (uint8_t b = 0; b < 2; ++b) {
    const auto emg = CsvRows(FindFile(bands[b], "emg"));
    for (std::size_t i = 0; i < emg.size(); ++i) {
      msg::EmgSample m;
      m.stamp_ns = std::stoll(emg[i][0]) * 1000;
      m.source_stamp_ns = m.stamp_ns;
      m.armband = b;
      m.seq = static_cast<uint32_t>(i);
      for (int c = 0; c < 8; ++c) m.emg[c] = static_cast<int8_t>(std::stoi(emg[i][c + 1]));
      x.emg.push_back(m);
    }
    const auto q = CsvRows(FindFile(bands[b], "orientation"));
    const auto a = CsvRows(FindFile(bands[b], "accelerometer"));
    const auto g = CsvRows(FindFile(bands[b], "gyro"));
    for (std::size_t i = 0; i < q.size(); ++i) {
      msg::ImuSample m;
      m.stamp_ns = std::stoll(q[i][0]) * 1000;
      m.source_stamp_ns = m.stamp_ns;
      m.armband = b;
      m.seq = static_cast<uint32_t>(i);
      double n = 0;
      for (int k = 0; k < 4; ++k) n += std::stod(q[i][k + 1]) * std::stod(q[i][k + 1]);
      for (int k = 0; k < 4; ++k) m.orientation[k] = std::stod(q[i][k + 1]) / std::sqrt(n);
      // The synthesiser writes accelerometer and gyro rows with the orientation rows' stamps.
      for (int k = 0; k < 3; ++k) m.accel[k] = std::stod(a.at(i)[k + 1]) * 9.80665;
      for (int k = 0; k < 3; ++k) m.gyro[k] = std::stod(g.at(i)[k + 1]) * M_PI / 180.0;
      x.imu.push_back(m);
    }
  }
  const auto by_stamp = [](const auto& l, const auto& r) { return l.stamp_ns < r.stamp_ns; };
  std::stable_sort(x.emg.begin(), x.emg.end(), by_stamp);
  std::stable_sort(x.imu.begin(), x.imu.end(), by_stamp);
  for (const auto& r : CsvRows(session_dir + "/robot_state.csv")) {
    msg::RobotState m;
    m.stamp_ns = std::stoll(r[0]);
    m.source_stamp_ns = m.stamp_ns;
    for (int k = 0; k < 3; ++k) m.position[k] = std::stod(r[1 + k]);
    for (int k = 0; k < 4; ++k) m.orientation[k] = std::stod(r[4 + k]);
    for (int k = 0; k < 3; ++k) m.linear_velocity[k] = std::stod(r[8 + k]);
    for (int k = 0; k < 6; ++k) m.wrench[k] = std::stod(r[11 + k]);
    x.robot.push_back(m);
  }
  return x;
}

// Field-wise closeness (doubles within tol; integers and stamps exact). Returns "" or the first
// difference.
inline std::string Diff(const msg::EmgSample& a, const msg::EmgSample& b, double = 0) {
  if (a.stamp_ns != b.stamp_ns || a.source_stamp_ns != b.source_stamp_ns)
    return "stamp " + std::to_string(a.stamp_ns) + " vs " + std::to_string(b.stamp_ns);
  if (a.armband != b.armband || a.seq != b.seq)
    return "armband/seq " + std::to_string(a.armband) + "/" + std::to_string(a.seq) + " vs " +
           std::to_string(b.armband) + "/" + std::to_string(b.seq);
  if (a.emg != b.emg) return "emg values";
  return "";
}
template <std::size_t N>
bool Near(const std::array<double, N>& a, const std::array<double, N>& b, double tol) {
  for (std::size_t i = 0; i < N; ++i)
    if (!(std::abs(a[i] - b[i]) <= tol * std::max(1.0, std::abs(b[i])))) return false;
  return true;
}
inline std::string Diff(const msg::ImuSample& a, const msg::ImuSample& b, double tol) {
  if (a.stamp_ns != b.stamp_ns || a.source_stamp_ns != b.source_stamp_ns)
    return "stamp " + std::to_string(a.stamp_ns) + " vs " + std::to_string(b.stamp_ns);
  if (a.armband != b.armband || a.seq != b.seq)
    return "armband/seq " + std::to_string(a.armband) + "/" + std::to_string(a.seq) + " vs " +
           std::to_string(b.armband) + "/" + std::to_string(b.seq);
  if (!Near(a.orientation, b.orientation, tol)) return "orientation";
  if (!Near(a.accel, b.accel, tol)) return "accel";
  if (!Near(a.gyro, b.gyro, tol)) return "gyro";
  return "";
}
inline std::string Diff(const msg::RobotState& a, const msg::RobotState& b, double tol) {
  if (a.stamp_ns != b.stamp_ns || a.source_stamp_ns != b.source_stamp_ns)
    return "stamp " + std::to_string(a.stamp_ns) + " vs " + std::to_string(b.stamp_ns);
  if (!Near(a.position, b.position, tol)) return "position";
  if (!Near(a.orientation, b.orientation, tol)) return "orientation";
  if (!Near(a.linear_velocity, b.linear_velocity, tol)) return "linear_velocity";
  if (!Near(a.wrench, b.wrench, tol)) return "wrench";
  if (a.wrench_frame != b.wrench_frame) return "wrench_frame";
  return "";
}

// First difference of two sequences ("" when equal in length and every element).
template <class Msg>
std::string SequenceDiff(const std::vector<Msg>& got, const std::vector<Msg>& want, double tol) {
  if (got.size() != want.size())
    return "count " + std::to_string(got.size()) + " vs " + std::to_string(want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const std::string d = Diff(got[i], want[i], tol);
    if (!d.empty()) return "sample " + std::to_string(i) + ": " + d;
  }
  return "";
}

}  // namespace tonus::replay::testing
