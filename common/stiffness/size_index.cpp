#include "stiffness/size_index.hpp"

#include <cmath>
#include <sstream>

namespace tonus::stiffness {

bool SizeIndexParameters::IsValid(std::string* why) const {
  const struct {
    const char* name;
    double value;
    bool must_be_non_negative;
  } fields[] = {{"c1", c1, true}, {"c2", c2, true}, {"p0", p0, false}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value) || (f.must_be_non_negative && f.value < 0.0)) {
      if (why) {
        std::ostringstream s;
        s << f.name << " = " << f.value
          << (f.must_be_non_negative ? " must be finite and >= 0" : " must be finite");
        *why = s.str();
      }
      return false;
    }
  }
  return true;
}

double SizeIndex(double p, const SizeIndexParameters& params) {
  if (!(p > params.p0)) return 1.0;
  return 1.0 + params.c1 * std::tanh(0.5 * params.c2 * (p - params.p0));
}

double SizeIndexDerivative(double p, const SizeIndexParameters& params) {
  if (!(p > params.p0)) return 0.0;
  const double t = std::tanh(0.5 * params.c2 * (p - params.p0));
  return params.c1 * 0.5 * params.c2 * (1.0 - t * t);
}

}  // namespace tonus::stiffness
