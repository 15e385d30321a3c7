#pragma once
// The previous (planar, diagonal) stiffness method, thesis eqs. 4.19-4.21 (spec §2.7):
//
//   K_ii = p00 + p10 x + p01 y + p20 x^2 + p11 x y + p02 y^2 + m_i COC,   i = x, y
//
// hand position (x, y) [m] in the base frame, COC the index of eq. 4.6. It knows nothing of z
// nor of coupling: the 3x3 it returns is diag(K_xx, K_yy, 0).

#include <Eigen/Core>
#include <string>

namespace tonus::stiffness {

struct PreviousMethodAxis {
  double p00 = 0, p10 = 0, p01 = 0, p20 = 0, p11 = 0, p02 = 0;  // [N/m, N/m^2, N/m^3]
  double m = 0;                                                 // [N/m per COC unit]
};

struct PreviousMethodCoefficients {
  PreviousMethodAxis xx;
  PreviousMethodAxis yy;

  // Reads the `coefficient,xx,yy` table of deploy/data/thesis_table_4_2.csv; throws
  // core::InputError naming file, line and field.
  static PreviousMethodCoefficients FromCsv(const std::string& path);
  // The thesis' Table 4.2, for when no file is given.
  static PreviousMethodCoefficients Thesis();
  bool IsValid(std::string* why) const;
};

// Polynomial part of one axis at hand position (x, y) [m].
double PreviousMethodPosture(const PreviousMethodAxis& axis, double x, double y);

// diag(K_xx, K_yy, 0) [N/m].
Eigen::Matrix3d EstimatePrevious(const PreviousMethodCoefficients& coefficients,
                                 const Eigen::Vector2d& hand_xy, double coc);

// COC from the co-activation index p when only p is known: both muscles at the same fraction m
// of MVC give p = 2 m and COC = 100 m, hence COC = 50 p (documented assumption).
constexpr double CocFromBalancedP(double p) { return 50.0 * p; }

}  // namespace tonus::stiffness
