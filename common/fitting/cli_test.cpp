// End to end on the thesis table: tonus calibrate -> LoadCalibration -> tonus estimate ->
// tonus simulate (CSV and PNG figures).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"

namespace {

const std::string kBin = TONUS_BIN_DIR;
const std::string kSource = TONUS_SOURCE_DIR;

int RunTonus(const std::string& args) {
  return std::system((kBin + "/tonus " + args + " > /dev/null 2>&1").c_str());
}

TEST(FittingCli, ThesisTableEndToEnd) {
  const std::string dir = testing::TempDir() + "/fitting_cli";
  std::filesystem::create_directories(dir);
  const std::string cal_path = dir + "/cal.yaml";
  ASSERT_EQ(RunTonus("calibrate --trials " + kSource + "/deploy/data/thesis_table_4_1.csv --positions " +
                kSource + "/deploy/data/thesis_positions.csv --output " + cal_path),
            0);
  const auto cal = tonus::calibration::LoadCalibration(cal_path);
  ASSERT_EQ(cal.trials.size(), 24u);  // 6 postures x 4 levels
  for (const auto& t : cal.trials) {
    EXPECT_LT(t.reach_residual, 1e-9);
    EXPECT_GT(t.fit_residual, 0.0);
    EXPECT_LT(t.fit_residual, 2.0);
  }
  EXPECT_NE(cal.fit_yaml.find("lopo"), std::string::npos);
  EXPECT_NE(cal.source.find("eq. 4.4"), std::string::npos);
  EXPECT_GT(cal.model.size_index.c1, 0.0);

  // tonus estimate on the trial postures.
  std::ofstream in(dir + "/in.csv");
  in << "t,q1,q2,q3,q4,q5,q6,q7,p\n";
  for (std::size_t i = 0; i < cal.trials.size(); ++i) {
    in << i;
    for (int j = 0; j < 7; ++j) in << ',' << tonus::core::FormatDouble(cal.trials[i].q[j]);
    in << ',' << cal.trials[i].p << '\n';
  }
  in.close();
  ASSERT_EQ(RunTonus("estimate --calibration " + cal_path + " --input " + dir + "/in.csv --output " +
                dir + "/out.csv"),
            0);
  const auto out = tonus::core::ReadCsv(dir + "/out.csv", {"kxx", "valid"});
  EXPECT_EQ(out.rows.size(), cal.trials.size());

  // tonus simulate.
  const std::string sim = dir + "/sim";
  ASSERT_EQ(RunTonus("simulate --calibration " + cal_path + " --scenario thesis-4.2 --output " + sim), 0);
  const auto csv = tonus::core::ReadCsv(sim + "/stiffness.csv",
                                        {"t", "x", "y", "p", "coc", "proposed_kxx", "previous_kyy"});
  EXPECT_EQ(csv.rows.size(), 51u);            // 0..0.5 s every 0.01 s
  EXPECT_EQ(csv.header.size(), 7u + 9 + 1 + 9);
  EXPECT_NEAR(csv.rows[20][csv.Require("p")], 1.0, 1e-12);  // raised at 0.2 s (level 0.5)
  EXPECT_NEAR(csv.rows[30][csv.Require("p")], 0.0, 1e-12);  // reset at 0.3 s
  for (const char* png : {"stiffness_previous.png", "stiffness_proposed.png",
                          "stiffness_ellipses.png"}) {
    const std::string path = sim + "/" + png;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 10000u) << path;
    std::ifstream f(path, std::ios::binary);
    char sig[8] = {};
    f.read(sig, 8);
    EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  }
}

TEST(FittingCli, BadInputNamesRowAndWritesNothing) {
  const std::string dir = testing::TempDir() + "/fitting_cli_bad";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad.csv") << "posture,level,kxx,kxy,kyx,kyy\n5,0,1,2,3,inf\n";
  const std::string log = dir + "/log.txt";
  const int rc = std::system((kBin + "/tonus calibrate --trials " + dir + "/bad.csv --output " +
                              dir + "/cal.yaml > " + log + " 2>&1").c_str());
  EXPECT_NE(rc, 0);
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  EXPECT_NE(text.str().find("bad.csv:2"), std::string::npos) << text.str();
  EXPECT_FALSE(std::filesystem::exists(dir + "/cal.yaml"));
}

}  // namespace
