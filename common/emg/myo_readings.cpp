#include "emg/myo_readings.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::emg {

MyoRecording ReadMyoReadings(const std::string& path) {
  std::ifstream in = core::OpenForReading(path);
  MyoRecording rec;
  rec.file = path;
  std::string line;
  std::size_t line_number = 0;
  constexpr std::size_t kFields = kMyoChannels + 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    const std::vector<double> values = core::ParseNumericFields(line, path, line_number);
    if (values.size() != kFields)
      throw core::InputError(path, line_number, "-",
                             "expected " + std::to_string(kFields) +
                                 " fields (8 EMG + label), got " + std::to_string(values.size()));
    RawEmgSample sample{};
    for (std::size_t c = 0; c < kMyoChannels; ++c) {
      const double v = values[c];
      const std::string field = "emg" + std::to_string(c);
      if (!std::isfinite(v) || v != std::floor(v))
        throw core::InputError(path, line_number, field,
                               "value " + core::FormatDouble(v) + " is not an integer");
      if (v < -128.0 || v > 127.0)
        throw core::InputError(path, line_number, field,
                               "value " + core::FormatDouble(v) + " outside int8 range -128..127");
      sample[c] = static_cast<std::int8_t>(v);
    }
    const double label = values[kMyoChannels];
    if (!std::isfinite(label) || label != std::floor(label) || label < 0.0 || label > 1e6)
      throw core::InputError(
          path, line_number, "label",
          "value " + core::FormatDouble(label) + " is not a non-negative integer label");
    rec.samples.push_back(sample);
    rec.labels.push_back(static_cast<int>(label));
    rec.line_numbers.push_back(line_number);
  }
  if (rec.samples.empty()) throw core::InputError(path, line_number, "-", "no samples in file");
  return rec;
}

MyoRecording Slice(const MyoRecording& recording, std::size_t begin, std::size_t end) {
  if (begin > end || end > recording.samples.size())
    throw std::out_of_range("Slice [" + std::to_string(begin) + ", " + std::to_string(end) +
                            ") of " + recording.file + " with " +
                            std::to_string(recording.samples.size()) + " samples");
  MyoRecording out;
  out.file = recording.file;
  out.samples.assign(recording.samples.begin() + begin, recording.samples.begin() + end);
  out.labels.assign(recording.labels.begin() + begin, recording.labels.begin() + end);
  out.line_numbers.assign(recording.line_numbers.begin() + begin,
                          recording.line_numbers.begin() + end);
  return out;
}

}  // namespace tonus::emg
