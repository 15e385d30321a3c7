#include "core/csv.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

namespace tonus::core {
namespace {

std::string WriteTemp(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + name + std::to_string(::getpid());
  std::ofstream(path) << content;
  return path;
}

TEST(Csv, ReadsHeaderCommentsAndRows) {
  const auto path = WriteTemp("ok.csv", "# a comment\nt,x\n0,1.5\n\n1,-2e3\n");
  const CsvTable table = ReadCsv(path, {"x"});
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.comments.at(0), "a comment");
  EXPECT_EQ(table.Require("x"), 1u);
  EXPECT_DOUBLE_EQ(table.rows[1][1], -2000.0);
  EXPECT_EQ(table.line_numbers[1], 5u);
}

TEST(Csv, BadNumberNamesFileLineAndField) {
  const auto path = WriteTemp("bad.csv", "t,x\n0,1\n1,abc\n");
  try {
    ReadCsv(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "x");
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(Csv, ShortRowAndMissingColumnAreRejected) {
  EXPECT_THROW(ReadCsv(WriteTemp("short.csv", "t,x\n0\n")), InputError);
  EXPECT_THROW(ReadCsv(WriteTemp("miss.csv", "t,x\n0,1\n"), {"y"}), InputError);
  EXPECT_THROW(ReadCsv("/nonexistent/file.csv"), InputError);
}

std::string MessageOf(const std::string& path) {
  try {
    ReadCsv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Csv, RowLengthMessagesNameTheMissingColumnOrTheExtraField) {
  const auto short_row = WriteTemp("short2.csv", "# c\nt,x,y\n0,1\n");
  EXPECT_EQ(MessageOf(short_row), short_row +
                                      ":3: field 'y': missing: the row has 2 fields, the "
                                      "header (line 2) has 3 columns");
  const auto long_row = WriteTemp("long.csv", "t,x\n0,1,2\n");
  EXPECT_EQ(MessageOf(long_row),
            long_row + ":2: the row has 3 fields, the header (line 1) names only 2 columns");
  const auto empty = WriteTemp("empty.csv", "# only a comment\n");
  EXPECT_EQ(MessageOf(empty), empty + ": no header line (only comments or blank lines)");
}

TEST(Csv, InputErrorOmitsLineZeroAndEmptyField) {
  EXPECT_STREQ(InputError("f.csv", 0, "", "p").what(), "f.csv: p");
  EXPECT_STREQ(InputError("f.csv", 0, "-", "p").what(), "f.csv: p");
  EXPECT_STREQ(InputError("f.csv", 4, "", "p").what(), "f.csv:4: p");
  EXPECT_STREQ(InputError("f.csv", 4, "x", "p").what(), "f.csv:4: field 'x': p");
}

TEST(Csv, NonFiniteIsParsedThenRejectedOnRequest) {
  const CsvTable table = ReadCsv(WriteTemp("nan.csv", "t,x\n0,nan\n"));
  EXPECT_TRUE(std::isnan(table.rows[0][1]));
  EXPECT_THROW(table.RequireFinite(0, 1), InputError);
}

// A subnormal written with %.17g (e.g. by tonus-monitor) reads back as the same double; a value
// beyond the double range is refused.
TEST(Csv, SubnormalsRoundTripOverflowIsRefused) {
  const double tiny = -2.074820977484381e-308;  // below DBL_MIN: strtod reports ERANGE
  const std::string text = "t,x\n0," + FormatDouble(tiny) + "\n1,4.9406564584124654e-324\n";
  const CsvTable table = ReadCsv(WriteTemp("sub.csv", text));
  EXPECT_EQ(table.rows[0][1], tiny);
  EXPECT_EQ(table.rows[1][1], std::nextafter(0.0, 1.0));
  EXPECT_THROW(ReadCsv(WriteTemp("over.csv", "t,x\n0,1e400\n")), InputError);
}

TEST(Csv, AtomicWriteReplacesWholeFile) {
  const std::string path = ::testing::TempDir() + "atomic.txt";
  WriteFileAtomically(path, "first");
  WriteFileAtomically(path, "second");
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "second");
  EXPECT_EQ(FormatDouble(0.1), "0.10000000000000001");
}

}  // namespace
}  // namespace tonus::core
