#pragma once
// Benchmarks of tonus-bench register here, like the tonus subcommands.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace tonus::bench {

using BenchRunner = std::function<int()>;
using BenchSetup = std::function<BenchRunner(CLI::App*)>;
bool RegisterBench(std::string name, std::string description, BenchSetup setup);

struct BenchEntry {
  std::string name, description;
  BenchSetup setup;
};
std::vector<BenchEntry>& BenchRegistry();

// Median of a sample (copied: the caller keeps its order).
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<long>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// The q-quantile (0..1) of a sample, nearest rank; NaN when empty.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

inline double NowNs() {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now().time_since_epoch())
                                 .count());
}

}  // namespace tonus::bench
