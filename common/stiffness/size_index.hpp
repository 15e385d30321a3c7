#pragma once
// The size-adjusting co-contraction index c(p) of spec §2.6 (the form the thesis' fit objective
// 4.13 fits; eq. 3.25 as printed decreases with p and contradicts c >= 1):
//
//   c(p) = 1 + c1 (1 - e^{-c2 (p - p0)}) / (1 + e^{-c2 (p - p0)})   for p >= p0, else 1
//        = 1 + c1 tanh(c2 (p - p0) / 2)
//
// c1 is the asymptotic gain (c -> 1 + c1 for large p), c2 [1/index] how fast it is reached,
// p0 the index at minimum activity.

#include <string>

namespace tonus::stiffness {

struct SizeIndexParameters {
  double c1 = 0.0;  // [1] asymptotic extra gain, >= 0
  double c2 = 0.0;  // [1/index] rate, >= 0
  double p0 = 0.0;  // [index] co-activation index at minimum activity (0 reproduces the thesis)

  bool IsValid(std::string* why) const;
};

// c(p) >= 1, monotone non-decreasing in p.
double SizeIndex(double p, const SizeIndexParameters& params);

// dc/dp (for fits and sensitivity).
double SizeIndexDerivative(double p, const SizeIndexParameters& params);

}  // namespace tonus::stiffness
