#include "core/layout.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/version.hpp"

namespace tonus::core {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (name + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ShippedFiles, InstalledPrefixIsFoundFromTheExecutable) {
  const fs::path prefix = FreshDir("tonus-prefix-");
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "tonus");
  const ShippedFiles f =
      ResolveShippedFiles((prefix / "bin" / "tonus").string(), "/nonexistent/src");
  EXPECT_TRUE(f.installed);
  EXPECT_EQ(f.prefix, prefix.string());
  EXPECT_EQ(f.config_dir, (prefix / "etc" / "tonus").string());
  EXPECT_EQ(f.profiles_xml, (prefix / "etc" / "tonus" / "tonus_profiles.xml").string());
  EXPECT_EQ(f.data_dir, (prefix / "share" / "tonus" / "data").string());
  EXPECT_EQ(f.recordings_dir, (prefix / "share" / "tonus" / "recordings").string());
  EXPECT_EQ(f.bin_dir, (prefix / "bin").string());
}

TEST(ShippedFiles, WithoutShareTonusItIsTheBuildTree) {
  const fs::path build = FreshDir("tonus-build-");
  fs::create_directories(build / "bin");
  const ShippedFiles f =
      ResolveShippedFiles((build / "bin" / "tonus").string(), "/nonexistent/src/tonus");
  EXPECT_FALSE(f.installed);
  EXPECT_EQ(f.config_dir, "/nonexistent/src/tonus/deploy/config");
  EXPECT_EQ(f.profiles_xml, "/nonexistent/src/tonus/deploy/qos/tonus_profiles.xml");
  EXPECT_EQ(f.data_dir, "/nonexistent/src/tonus/deploy/data");
  EXPECT_EQ(f.recordings_dir, "/nonexistent/src/tonus/replay/data");
}

TEST(ShippedFiles, SystemPrefixKeepsConfigurationInEtc) {
  EXPECT_EQ(InstalledFiles("/usr").config_dir, "/etc/tonus");
  EXPECT_EQ(InstalledFiles("/usr/").profiles_xml, "/etc/tonus/tonus_profiles.xml");
  EXPECT_EQ(InstalledFiles("/usr").data_dir, "/usr/share/tonus/data");
  EXPECT_EQ(InstalledFiles("/usr/local").config_dir, "/usr/local/etc/tonus");
  EXPECT_EQ(InstalledFiles("/opt/tonus").config_dir, "/opt/tonus/etc/tonus");
}

TEST(ShippedFiles, TheTestBinaryItselfUsesTheSourceTree) {
  EXPECT_FALSE(Shipped().installed);
  EXPECT_TRUE(fs::is_regular_file(Shipped().profiles_xml)) << Shipped().profiles_xml;
  EXPECT_TRUE(fs::is_regular_file(fs::path(Shipped().data_dir) / "thesis_table_4_1.csv"));
  EXPECT_TRUE(fs::is_directory(fs::path(Shipped().recordings_dir) / "session-p5p7"));
}

TEST(Version, LineHasProgramVersionAndRevision) {
  EXPECT_EQ(VersionLine("tonus-x"),
            std::string("tonus-x ") + ProjectVersion() + " (git " + GitRevision() + ")");
  EXPECT_STRNE(ProjectVersion(), "");
  EXPECT_STRNE(GitRevision(), "");
}

}  // namespace
}  // namespace tonus::core
