#include "stiffness/previous_method.hpp"

#include <cmath>
#include <fstream>

#include "core/csv.hpp"
#include "core/text_file.hpp"

namespace tonus::stiffness {

PreviousMethodCoefficients PreviousMethodCoefficients::Thesis() {
  PreviousMethodCoefficients c;
  c.xx = {5381.0, 11860.0, -10600.0, 5195.0, -21640.0, -5539.0, 10.2912};
  c.yy = {4497.0, 13570.0, -10110.0, 12260.0, -23800.0, 6562.0, 19.809};
  return c;
}

PreviousMethodCoefficients PreviousMethodCoefficients::FromCsv(const std::string& path) {
  // The table has a text first column; read it as text rows.
  std::ifstream probe = core::OpenForReading(path);
  PreviousMethodCoefficients c;
  bool seen[7] = {false, false, false, false, false, false, false};
  const char* names[7] = {"p00", "p10", "p01", "p20", "p11", "p02", "m"};
  std::string line;
  std::size_t line_number = 0;
  bool header = false;
  while (std::getline(probe, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "coefficient,xx,yy")
        throw core::InputError(path, line_number, "header",
                               "expected 'coefficient,xx,yy', got '" + line + "'");
      header = true;
      continue;
    }
    const auto comma = line.find(',');
    if (comma == std::string::npos)
      throw core::InputError(path, line_number, "coefficient", "row has no comma");
    const std::string name = line.substr(0, comma);
    const auto values = core::ParseNumericFields(line.substr(comma + 1), path, line_number);
    if (values.size() != 2)
      throw core::InputError(path, line_number, "xx,yy",
                             "expected 2 values, got " + std::to_string(values.size()));
    int index = -1;
    for (int i = 0; i < 7; ++i)
      if (name == names[i]) index = i;
    if (index < 0) throw core::InputError(path, line_number, "coefficient", "unknown '" + name + "'");
    if (seen[index]) throw core::InputError(path, line_number, "coefficient", "duplicate '" + name + "'");
    for (double v : values)
      if (!std::isfinite(v)) throw core::InputError(path, line_number, name, "not finite");
    seen[index] = true;
    double* xx[7] = {&c.xx.p00, &c.xx.p10, &c.xx.p01, &c.xx.p20, &c.xx.p11, &c.xx.p02, &c.xx.m};
    double* yy[7] = {&c.yy.p00, &c.yy.p10, &c.yy.p01, &c.yy.p20, &c.yy.p11, &c.yy.p02, &c.yy.m};
    *xx[index] = values[0];
    *yy[index] = values[1];
  }
  for (int i = 0; i < 7; ++i)
    if (!seen[i]) throw core::InputError(path, line_number, names[i], "coefficient missing");
  return c;
}

bool PreviousMethodCoefficients::IsValid(std::string* why) const {
  const double all[] = {xx.p00, xx.p10, xx.p01, xx.p20, xx.p11, xx.p02, xx.m,
                        yy.p00, yy.p10, yy.p01, yy.p20, yy.p11, yy.p02, yy.m};
  for (double v : all)
    if (!std::isfinite(v)) {
      if (why) *why = "previous-method coefficients must be finite";
      return false;
    }
  return true;
}

double PreviousMethodPosture(const PreviousMethodAxis& a, double x, double y) {
  return a.p00 + a.p10 * x + a.p01 * y + a.p20 * x * x + a.p11 * x * y + a.p02 * y * y;
}

Eigen::Matrix3d EstimatePrevious(const PreviousMethodCoefficients& c, const Eigen::Vector2d& hand,
                                 double coc) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero();
  k(0, 0) = PreviousMethodPosture(c.xx, hand.x(), hand.y()) + c.xx.m * coc;
  k(1, 1) = PreviousMethodPosture(c.yy, hand.x(), hand.y()) + c.yy.m * coc;
  return k;
}

}  // namespace tonus::stiffness
