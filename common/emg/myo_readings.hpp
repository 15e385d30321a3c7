#pragma once
// Reader for the "myo-readings" text recordings
// (deploy/data/myo-readings/<session>/<label>.txt): one sample per line, the eight raw EMG
// channels of a Myo armband as signed bytes (-128..127) then an integer gesture label (0 = rest),
// comma separated, no header, no timestamps, nominally 200 Hz. CRLF line endings and a missing
// final newline are accepted; blank lines are skipped.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tonus::emg {

constexpr std::size_t kMyoChannels = 8;
constexpr double kMyoEmgRateHz = 200.0;  // Myo raw EMG stream rate

using RawEmgSample = std::array<std::int8_t, kMyoChannels>;  // int8 counts, channel 0..7

struct MyoRecording {
  std::string file;                       // path it was read from (for messages)
  std::vector<RawEmgSample> samples;      // one per line
  std::vector<int> labels;                // gesture label per sample (0 = rest)
  std::vector<std::size_t> line_numbers;  // 1-based file line of each sample
};

// Reads a recording; throws core::InputError "<file>:<line>: field '<name>': <problem>" for a
// missing file, a wrong field count, a non-number, a non-integer, a sample outside -128..127
// (fields 'emg0'..'emg7', 0-based like the channel indices) or a negative label ('label').
// Throws as well when the file holds no sample.
MyoRecording ReadMyoReadings(const std::string& path);

// Samples [begin, end) of a recording as a new recording (labels and line numbers kept).
MyoRecording Slice(const MyoRecording& recording, std::size_t begin, std::size_t end);

}  // namespace tonus::emg
