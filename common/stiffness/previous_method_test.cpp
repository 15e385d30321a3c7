#include "stiffness/previous_method.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/csv.hpp"

namespace tonus::stiffness {
namespace {

// Eqs. 4.19-4.21 by hand at (x, y) = (0.1, 0.3) m, COC = 20, Table 4.2:
//   K_xx = 5381 + 1186 - 3180 + 51.95 - 649.2 - 498.51 + 205.824 = 2497.064
//   K_yy = 4497 + 1357 - 3033 + 122.6 - 714 + 590.58 + 396.18  = 3216.36
TEST(PreviousMethod, MatchesHandComputedValues) {
  const auto k = EstimatePrevious(PreviousMethodCoefficients::Thesis(), {0.1, 0.3}, 20.0);
  EXPECT_NEAR(k(0, 0), 2497.064, 1e-9);
  EXPECT_NEAR(k(1, 1), 3216.36, 1e-9);
  EXPECT_EQ(k(0, 1), 0.0);
  EXPECT_EQ(k(2, 2), 0.0);
}

TEST(PreviousMethod, ReadsTheThesisTable) {
  const auto from_file =
      PreviousMethodCoefficients::FromCsv(TONUS_DATA_DIR "/thesis_table_4_2.csv");
  const auto thesis = PreviousMethodCoefficients::Thesis();
  const auto a = EstimatePrevious(from_file, {0.15, 0.25}, 33.0);
  const auto b = EstimatePrevious(thesis, {0.15, 0.25}, 33.0);
  EXPECT_TRUE(a.isApprox(b, 1e-15));
}

TEST(PreviousMethod, BadTableNamesLineAndField) {
  const std::string path = ::testing::TempDir() + "bad_table_4_2.csv";
  std::ofstream(path) << "coefficient,xx,yy\np00,1,2\np10,x,3\n";
  try {
    PreviousMethodCoefficients::FromCsv(path);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
  std::ofstream(path) << "coefficient,xx,yy\np00,1,2\n";
  EXPECT_THROW(PreviousMethodCoefficients::FromCsv(path), core::InputError);
}

TEST(PreviousMethod, CocFromBalancedCoactivation) {
  // Both envelopes at m = 0.3: p = 0.6, COC = (0.3/0.3) * (0.6/2) * 100 = 30.
  EXPECT_DOUBLE_EQ(CocFromBalancedP(0.6), 30.0);
}

}  // namespace
}  // namespace tonus::stiffness
