#include "stiffness/proposed_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <sstream>

namespace tonus::stiffness {
namespace {

template <class Value>
bool Fail(std::string* why, const char* field, const Value& value, const char* rule) {
  if (why) {
    std::ostringstream s;
    s << field << " = " << value << " " << rule;
    *why = s.str();
  }
  return false;
}

void Reject(StiffnessEstimate* out, const std::string& reason) {
  out->valid = false;
  out->degraded = false;
  out->reason = reason;
  out->k.setZero();
  out->k6.setZero();
  out->c = 1.0;
  out->manipulability = 0.0;
}

}  // namespace

bool ProposedModelOptions::IsValid(std::string* why) const {
  if (!(min_manipulability >= 0.0) || !std::isfinite(min_manipulability))
    return Fail(why, "min_manipulability", min_manipulability, "must be finite and >= 0");
  if (!(max_damping >= 0.0) || !std::isfinite(max_damping))
    return Fail(why, "max_damping", max_damping, "must be finite and >= 0");
  if (!(max_endpoint_stiffness > 0.0) || !std::isfinite(max_endpoint_stiffness))
    return Fail(why, "max_endpoint_stiffness", max_endpoint_stiffness, "must be finite and > 0");
  if (!(min_manipulability_6 >= 0.0) || !std::isfinite(min_manipulability_6))
    return Fail(why, "min_manipulability_6", min_manipulability_6, "must be finite and >= 0");
  if (!(max_damping_6 >= 0.0) || !std::isfinite(max_damping_6))
    return Fail(why, "max_damping_6", max_damping_6, "must be finite and >= 0");
  return true;
}

bool ProposedModel::IsValid(std::string* why) const {
  if (!arm.IsValid(why)) return false;
  if (!size_index.IsValid(why)) return false;
  if (!options.IsValid(why)) return false;
  if (!kbar_j.allFinite()) return Fail(why, "kbar_j", "(non-finite entries)", "must be finite");
  for (int i = 0; i < arm::kNumJoints; ++i)
    if (kbar_j(i, i) < 0.0) {
      std::ostringstream field;
      field << "kbar_j[" << i << "][" << i << "]";
      return Fail(why, field.str().c_str(), kbar_j(i, i), "must be >= 0 (eq. 4.3)");
    }
  return true;
}

template <int Rows>
bool DampedPseudoInverse(const Eigen::Matrix<double, Rows, arm::kNumJoints>& j,
                         double min_manipulability, double max_damping,
                         Eigen::Matrix<double, arm::kNumJoints, Rows>* pinv,
                         double* manipulability) {
  using Square = Eigen::Matrix<double, Rows, Rows>;
  Square jjt = j * j.transpose();
  const double det = jjt.determinant();
  const double w = det > 0.0 ? std::sqrt(det) : 0.0;
  *manipulability = w;
  bool damped = false;
  if (w < min_manipulability) {
    // lambda^2 grows from 0 at the threshold to max_damping^2 at w = 0: continuous in q.
    const double ratio = min_manipulability > 0.0 ? w / min_manipulability : 1.0;
    jjt.diagonal().array() += max_damping * max_damping * (1.0 - ratio * ratio);
    damped = true;
  }
  // J J^T (+ lambda^2 I) is symmetric positive (semi)definite; LDLT is robust if it is singular.
  *pinv = j.transpose() * jjt.ldlt().solve(Square::Identity());
  return damped;
}

template bool DampedPseudoInverse<3>(const Eigen::Matrix<double, 3, arm::kNumJoints>&, double,
                                     double, Eigen::Matrix<double, arm::kNumJoints, 3>*, double*);
template bool DampedPseudoInverse<6>(const Eigen::Matrix<double, 6, arm::kNumJoints>&, double,
                                     double, Eigen::Matrix<double, arm::kNumJoints, 6>*, double*);

void EstimateProposed(const ProposedModel& model, const StiffnessInput& input,
                      ProposedWorkspace* ws, StiffnessEstimate* out) {
  if (!input.q.allFinite()) return Reject(out, "joint angles q are not finite");
  if (!std::isfinite(input.p)) return Reject(out, "co-activation index p is not finite");
  if (!input.f0.allFinite()) return Reject(out, "handle force f0 is not finite");

  arm::ForwardKinematics(model.arm, input.q, &ws->frames);
  const arm::BodyPoint endpoint = arm::EndpointPoint(ws->frames, model.options.endpoint);
  arm::PointJacobian(ws->frames, endpoint, &ws->j3);
  out->endpoint = endpoint.position;
  out->c = SizeIndex(input.p, model.size_index);
  ws->joint_stiffness =
      out->c * model.kbar_j -
      arm::GravityStiffness(model.arm, ws->frames, input.f0, model.options.endpoint);
  out->degraded =
      DampedPseudoInverse<3>(ws->j3, model.options.min_manipulability, model.options.max_damping,
                             &ws->pinv3, &out->manipulability);
  out->k.noalias() = ws->pinv3.transpose() * ws->joint_stiffness * ws->pinv3;
  if (model.options.compute_6x6) {
    arm::EndpointGeometricJacobian(ws->frames, model.options.endpoint, &ws->j6);
    double w6 = 0.0;
    out->degraded |= DampedPseudoInverse<6>(ws->j6, model.options.min_manipulability_6,
                                            model.options.max_damping_6, &ws->pinv6, &w6);
    out->k6.noalias() = ws->pinv6.transpose() * ws->joint_stiffness * ws->pinv6;
  } else {
    out->k6.setZero();
  }
  out->valid = true;
  const double k_max = Eigen::SelfAdjointEigenSolver<Matrix3>(0.5 * (out->k + out->k.transpose()),
                                                              Eigen::EigenvaluesOnly)
                           .eigenvalues()(2);
  if (!(k_max <= model.options.max_endpoint_stiffness)) {
    out->degraded = true;
    out->reason =
        "implausible endpoint stiffness above max_endpoint_stiffness (near-singular "
        "posture)";
  } else if (out->degraded) {
    out->reason = "near-singular posture: damped pseudo-inverse";
  } else {
    out->reason.clear();
  }
}

}  // namespace tonus::stiffness
