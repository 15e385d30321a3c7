#pragma once
// One stiffness estimate per sample, by the method the user selects. The `tonus estimate` tool
// and the stiffness service both call this, so offline and live numbers are identical.

#include <optional>
#include <string>

#include "stiffness/previous_method.hpp"
#include "stiffness/proposed_model.hpp"

namespace tonus::stiffness {

enum class Method { kProposed = 0, kPrevious = 1 };

// "proposed" / "previous"; throws std::invalid_argument naming the accepted values.
Method ParseMethod(const std::string& name);
const char* MethodName(Method method);

class StiffnessEstimator {
 public:
  StiffnessEstimator(const ProposedModel& model, Method method,
                     const PreviousMethodCoefficients& previous = PreviousMethodCoefficients::Thesis());

  // `coc`: the previous method's index (eq. 4.6) when known; otherwise COC = 50 p (both muscles
  // equally active). The result stays valid until the next call.
  const StiffnessEstimate& Estimate(const StiffnessInput& input, std::optional<double> coc = {});

  // Valid and not degraded: what the CSV's `valid` column and the retuner trust.
  static bool Trusted(const StiffnessEstimate& estimate) {
    return estimate.valid && !estimate.degraded;
  }

  const ProposedModel& model() const { return model_; }
  Method method() const { return method_; }

 private:
  ProposedModel model_;
  Method method_;
  PreviousMethodCoefficients previous_;
  ProposedWorkspace workspace_;
  StiffnessEstimate estimate_;
};

}  // namespace tonus::stiffness
