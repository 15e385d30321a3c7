#include "stiffness/estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace tonus::stiffness {

Method ParseMethod(const std::string& name) {
  if (name == "proposed") return Method::kProposed;
  if (name == "previous") return Method::kPrevious;
  throw std::invalid_argument("method '" + name + "' is not 'proposed' or 'previous'");
}

const char* MethodName(Method method) {
  return method == Method::kProposed ? "proposed" : "previous";
}

StiffnessEstimator::StiffnessEstimator(const ProposedModel& model, Method method,
                                       const PreviousMethodCoefficients& previous)
    : model_(model), method_(method), previous_(previous) {
  std::string why;
  if (!model_.IsValid(&why)) throw std::invalid_argument("stiffness model: " + why);
  if (!previous_.IsValid(&why)) throw std::invalid_argument(why);
}

const StiffnessEstimate& StiffnessEstimator::Estimate(const StiffnessInput& input,
                                                      std::optional<double> coc) {
  // The proposed model also provides the posture quantities (endpoint, manipulability) that the
  // previous method reports alongside.
  EstimateProposed(model_, input, &workspace_, &estimate_);
  if (method_ == Method::kPrevious && estimate_.valid) {
    const double index = coc ? *coc : CocFromBalancedP(input.p);
    if (!std::isfinite(index)) {
      estimate_.valid = false;
      estimate_.reason = "co-contraction index COC is not finite";
      estimate_.k.setZero();
      return estimate_;
    }
    estimate_.k = EstimatePrevious(previous_, estimate_.endpoint.head<2>(), index);
    estimate_.k6.setZero();
  }
  return estimate_;
}

}  // namespace tonus::stiffness
