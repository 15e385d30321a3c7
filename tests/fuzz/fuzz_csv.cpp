// libFuzzer target: every CSV reader of outside data. The first byte picks the reader (and
// strict or lenient mode where there is one); the rest is the file (for a Myo CSV set: up to four
// files separated by NUL bytes). Errors must be exceptions derived from std::exception; a crash,
// a sanitizer report, a leak or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "core/csv.hpp"
#include "emg/myo_readings.hpp"
#include "fitting/trials.hpp"
#include "fuzz_files.hpp"
#include "identification/perturbation.hpp"
#include "recording/myo_csv.hpp"
#include "recording/robot_state_csv.hpp"

using namespace tonus;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const uint8_t which = data[0];
  ++data;
  --size;
  auto& dir = fuzz::FuzzDir::Get();
  recording::ReadOptions options;
  options.strict = (which & 0x80) != 0;
  options.max_issues_kept = 8;
  try {
    switch (which % 8) {
      case 0: {  // Myo Data Capture set: emg, orientation, accelerometer, gyro
        const auto parts = fuzz::SplitParts(data, size, 4);
        const char* names[] = {"emg-1.csv", "orientation-1.csv", "accelerometer-1.csv",
                               "gyro-1.csv"};
        recording::MyoCsvPaths paths;
        std::string* fields[] = {&paths.emg, &paths.orientation, &paths.accelerometer, &paths.gyro};
        for (int i = 0; i < 4; ++i) {
          const auto& p = parts[static_cast<std::size_t>(i)];
          // An empty part: the set has no such file (exercises the "missing" paths too).
          if (!p.empty())
            *fields[i] = dir.Write(names[i], reinterpret_cast<const uint8_t*>(p.data()), p.size());
        }
        recording::ReadMyoCsvSet(paths, options);
        break;
      }
      case 1: {
        recording::ReadReport report;
        recording::ReadMyoEmgCsv(dir.Write("in.csv", data, size), options, &report);
        break;
      }
      case 2:
        recording::ReadRobotStateCsv(dir.Write("in.csv", data, size), options);
        break;
      case 3:
        emg::ReadMyoReadings(dir.Write("in.csv", data, size));
        break;
      case 4:
        fitting::ReadTrials(dir.Write("in.csv", data, size));
        break;
      case 5:
        fitting::ReadPositions(dir.Write("in.csv", data, size));
        break;
      case 6:
        identification::ReadPerturbationCsv(dir.Write("in.csv", data, size));
        break;
      case 7:
        core::ReadCsv(dir.Write("in.csv", data, size), {"t", "x"});
        break;
    }
  } catch (const std::exception&) {
    // Refused input: the expected outcome for most of it.
  }
  return 0;
}
