#include "stiffness/size_index.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tonus::stiffness {
namespace {

TEST(SizeIndex, HandComputedValues) {
  const SizeIndexParameters params{0.8, 3.0, 0.1};
  // c(0.5) = 1 + 0.8 (1 - e^{-1.2}) / (1 + e^{-1.2})
  const double e = std::exp(-3.0 * 0.4);
  EXPECT_NEAR(SizeIndex(0.5, params), 1.0 + 0.8 * (1 - e) / (1 + e), 1e-15);
  EXPECT_DOUBLE_EQ(SizeIndex(0.1, params), 1.0);
  EXPECT_DOUBLE_EQ(SizeIndex(-3.0, params), 1.0);
  EXPECT_NEAR(SizeIndex(1e3, params), 1.8, 1e-12);
}

TEST(SizeIndex, IsAtLeastOneAndNonDecreasing) {
  const SizeIndexParameters params{1.5, 2.0, 0.0};
  double previous = SizeIndex(-1.0, params);
  for (double p = -1.0; p < 4.0; p += 0.01) {
    const double c = SizeIndex(p, params);
    EXPECT_GE(c, 1.0);
    EXPECT_GE(c, previous - 1e-15);
    previous = c;
  }
}

TEST(SizeIndex, DerivativeMatchesCentralDifference) {
  const SizeIndexParameters params{0.7, 4.0, 0.2};
  for (double p = 0.25; p < 3.0; p += 0.1) {
    const double h = 1e-6;
    const double numeric = (SizeIndex(p + h, params) - SizeIndex(p - h, params)) / (2 * h);
    EXPECT_NEAR(SizeIndexDerivative(p, params), numeric, 1e-8);
  }
}

TEST(SizeIndex, NegativeParametersAreRejectedByName) {
  std::string why;
  EXPECT_FALSE((SizeIndexParameters{-1.0, 1.0, 0.0}).IsValid(&why));
  EXPECT_NE(why.find("c1"), std::string::npos);
  EXPECT_FALSE((SizeIndexParameters{1.0, NAN, 0.0}).IsValid(&why));
  EXPECT_NE(why.find("c2"), std::string::npos);
  EXPECT_TRUE((SizeIndexParameters{1.0, 1.0, 0.0}).IsValid(&why));
}

}  // namespace
}  // namespace tonus::stiffness
