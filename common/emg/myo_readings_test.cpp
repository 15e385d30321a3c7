#include "emg/myo_readings.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "core/csv.hpp"

namespace tonus::emg {
namespace {

std::string WriteTemp(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + "emg_" + name + std::to_string(::getpid());
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

TEST(EmgMyoReadings, ParsesCrlfBlankLinesAndMissingFinalNewline) {
  const auto path = WriteTemp("ok.txt", "0,-1,10,9,1,1,0,-1,0\r\n\r\n-128,127,0,0,0,0,0,-3,2");
  const MyoRecording rec = ReadMyoReadings(path);
  ASSERT_EQ(rec.samples.size(), 2u);
  EXPECT_EQ(rec.samples[0][2], 10);
  EXPECT_EQ(rec.samples[1][0], -128);
  EXPECT_EQ(rec.samples[1][1], 127);
  EXPECT_EQ(rec.samples[1][7], -3);
  EXPECT_EQ(rec.labels[1], 2);
  EXPECT_EQ(rec.line_numbers[1], 3u);
}

void ExpectError(const std::string& content, std::size_t line, const std::string& field,
                 const std::string& text) {
  const auto path = WriteTemp("bad.txt", content);
  try {
    ReadMyoReadings(path);
    FAIL() << "no error for " << content;
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    // Line 0 (the file as a whole) is not printed: "<file>: problem".
    const std::string where = line ? path + ":" + std::to_string(line) + ": " : path + ": ";
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
}

TEST(EmgMyoReadings, ErrorsNameFileLineAndField) {
  const std::string good = "0,0,0,0,0,0,0,0,0\n";
  ExpectError(good + "0,0,0,0,0,0,0,0\n", 2, "-", "expected 9 fields");
  ExpectError(good + good + "0,0,x,0,0,0,0,0,0\n", 3, "#3", "not a number");
  ExpectError(good + "0,0,0,128,0,0,0,0,0\n", 2, "emg3", "outside int8 range");
  ExpectError(good + "0,0,0,0,0,0,0,-129,0\n", 2, "emg7", "outside int8 range");
  ExpectError(good + "0,1.5,0,0,0,0,0,0,0\n", 2, "emg1", "not an integer");
  ExpectError(good + "0,0,0,0,0,0,0,0,-1\n", 2, "label", "non-negative integer");
  ExpectError(good + "0,0,0,0,0,0,nan,0,0\n", 2, "emg6", "not an integer");
  ExpectError("\n\n", 2, "-", "no samples");
  ExpectError("", 0, "-", "no samples");
}

TEST(EmgMyoReadings, MissingFileThrows) {
  EXPECT_THROW(ReadMyoReadings("/nonexistent/emg.txt"), core::InputError);
}

TEST(EmgMyoReadings, SliceKeepsLabelsAndLines) {
  const auto path =
      WriteTemp("slice.txt", "1,0,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0,1\n3,0,0,0,0,0,0,0,1\n");
  const MyoRecording rec = ReadMyoReadings(path);
  const MyoRecording part = Slice(rec, 1, 3);
  ASSERT_EQ(part.samples.size(), 2u);
  EXPECT_EQ(part.samples[0][0], 2);
  EXPECT_EQ(part.labels[0], 1);
  EXPECT_EQ(part.line_numbers[1], 3u);
  EXPECT_THROW(Slice(rec, 2, 4), std::out_of_range);
}

}  // namespace
}  // namespace tonus::emg
