#include "core/text_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/csv.hpp"

namespace tonus::core {
namespace {

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// The expected text is built from strerror here, independently of the code under test.
std::string Expected(const std::string& path, int error) {
  return path + ": cannot open (" + std::strerror(error) + ")";
}

TEST(TextFile, MissingFileSaysWhatItIs) {
  const std::string path = ::testing::TempDir() + "tonus-no-such-file.csv";
  std::filesystem::remove(path);
  EXPECT_EQ(Message([&] { ReadTextFile(path); }), Expected(path, ENOENT));
  EXPECT_EQ(Message([&] { ReadCsv(path); }), Expected(path, ENOENT));
  EXPECT_EQ(Message([&] { RequireReadable(path); }), Expected(path, ENOENT));
  // The message names no line and no field: there is none.
  EXPECT_EQ(Message([&] { ReadCsv(path); }).find("field"), std::string::npos);
  EXPECT_EQ(Message([&] { ReadCsv(path); }).find(":0"), std::string::npos);
}

TEST(TextFile, DirectoryIsRefusedWithItsReason) {
  const std::string dir = ::testing::TempDir();
  EXPECT_EQ(Message([&] { ReadTextFile(dir); }), Expected(dir, EISDIR));
  EXPECT_EQ(Message([&] { ReadCsv(dir); }), Expected(dir, EISDIR));
}

TEST(TextFile, ReadsTheWholeFile) {
  const std::string path = ::testing::TempDir() + "tonus-text-" + std::to_string(::getpid());
  std::ofstream(path) << "a: 1\nb: [2, 3]\n";
  EXPECT_FALSE(WhyUnreadable(path).has_value());
  EXPECT_EQ(ReadTextFile(path), "a: 1\nb: [2, 3]\n");
  EXPECT_TRUE(WhyUnreadable("").has_value());
}

}  // namespace
}  // namespace tonus::core
