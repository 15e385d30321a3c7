#include "posture/rotation_fit.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace tonus::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d Skew(const Eigen::Vector3d& n) {
  Eigen::Matrix3d s;
  s << 0.0, -n.z(), n.y(),  //
      n.z(), 0.0, -n.x(),   //
      -n.y(), n.x(), 0.0;
  return s;
}

// R_n(theta) = P0 + cos(theta) P1 + sin(theta) P2 (Rodrigues split by trig term).
struct AxisParts {
  Eigen::Matrix3d p[3];
  explicit AxisParts(const Eigen::Vector3d& n) {
    p[0] = n * n.transpose();
    p[1] = Eigen::Matrix3d::Identity() - p[0];
    p[2] = Skew(n);
  }
};

// f(theta_a, theta_b) = trace(D^T R_a C R_b) = u^T M v, u = (1, cos a, sin a), v = (1, cos b,
// sin b): the objective is bilinear in the two circles, so each coordinate step is closed form.
double Value(const Eigen::Matrix3d& m, double a, double b) {
  const Eigen::Vector3d u(1.0, std::cos(a), std::sin(a));
  const Eigen::Vector3d v(1.0, std::cos(b), std::sin(b));
  return u.dot(m * v);
}

double BestB(const Eigen::Matrix3d& m, double a) {
  const Eigen::Vector3d u(1.0, std::cos(a), std::sin(a));
  const Eigen::Vector3d w = m.transpose() * u;
  return std::atan2(w[2], w[1]);
}

double BestA(const Eigen::Matrix3d& m, double b) {
  const Eigen::Vector3d v(1.0, std::cos(b), std::sin(b));
  const Eigen::Vector3d z = m * v;
  return std::atan2(z[2], z[1]);
}

// Angle turning v1 into v2 about `axis` (both projected onto the plane normal to it); false when
// either projection is too short to define a direction.
bool AngleAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                double* angle) {
  const Eigen::Vector3d p1 = v1 - axis.dot(v1) * axis;
  const Eigen::Vector3d p2 = v2 - axis.dot(v2) * axis;
  if (p1.norm() < 1e-6 || p2.norm() < 1e-6) return false;
  *angle = std::atan2(axis.dot(p1.cross(p2)), p1.dot(p2));
  return true;
}

}  // namespace

double RotationAngle(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q(rotation);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double QuaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond e = a.conjugate() * b;
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

double WrapAngle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * kPi);  // [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

QuaternionAverage AverageQuaternions(const Eigen::Quaterniond* samples, std::size_t n) {
  QuaternionAverage out;
  if (n == 0) return out;
  Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d v = samples[i].normalized().coeffs();
    scatter += v * v.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(scatter);
  Eigen::Vector4d mean = solver.eigenvectors().col(3);  // eigenvalues ascending
  if (mean[3] < 0.0) mean = -mean;                      // coeffs() order is (x, y, z, w)
  out.mean = Eigen::Quaterniond(mean[3], mean[0], mean[1], mean[2]).normalized();
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double angle = QuaternionDistance(out.mean, samples[i].normalized());
    out.max_deviation_rad = std::max(out.max_deviation_rad, angle);
    sum_sq += angle * angle;
  }
  out.rms_deviation_rad = std::sqrt(sum_sq / static_cast<double>(n));
  return out;
}

TwoAxisFit FitTwoAxisRotation(const Eigen::Vector3d& axis_a, const Eigen::Matrix3d& c,
                              const Eigen::Vector3d& axis_b, const Eigen::Matrix3d& d,
                              bool global_search, double initial_a) {
  const AxisParts pa(axis_a), pb(axis_b);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = (d.transpose() * pa.p[i] * c * pb.p[j]).trace();

  // Start: in the consistent case d b = R_a c b (R_b leaves b alone), which fixes theta_a.
  double a = initial_a;
  if (!AngleAbout(axis_a, c * axis_b, d * axis_b, &a)) a = initial_a;
  double b = BestB(m, a);
  if (global_search) {
    // The objective can have several local maxima when d is far from the model: scan theta_a
    // (theta_b optimal for each) and keep the best before refining.
    double best = Value(m, a, b);
    constexpr int kSteps = 360;
    for (int k = 0; k < kSteps; ++k) {
      const double ta = -kPi + 2.0 * kPi * (k + 0.5) / kSteps;
      const double tb = BestB(m, ta);
      const double value = Value(m, ta, tb);
      if (value > best) {
        best = value;
        a = ta;
        b = tb;
      }
    }
  }

  // Refine: Newton on the 2x2 Hessian when it is negative definite and the step improves the
  // objective, else one exact coordinate-ascent sweep (monotone, never diverges).
  TwoAxisFit fit;
  double value = Value(m, a, b);
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
    const Eigen::Vector3d u(1.0, ca, sa), du(0.0, -sa, ca), ddu(0.0, -ca, -sa);
    const Eigen::Vector3d v(1.0, cb, sb), dv(0.0, -sb, cb), ddv(0.0, -cb, -sb);
    const Eigen::Vector2d g(du.dot(m * v), u.dot(m * dv));
    fit.iterations = iteration;
    if (g.norm() < 1e-14) break;
    Eigen::Matrix2d h;
    h(0, 0) = ddu.dot(m * v);
    h(1, 1) = u.dot(m * ddv);
    h(0, 1) = h(1, 0) = du.dot(m * dv);
    bool stepped = false;
    if (h(0, 0) < 0.0 && h.determinant() > 0.0) {
      Eigen::Vector2d step = -h.inverse() * g;
      if (step.norm() > 0.5) step *= 0.5 / step.norm();
      const double trial = Value(m, a + step[0], b + step[1]);
      if (trial >= value) {
        a += step[0];
        b += step[1];
        value = trial;
        stepped = true;
        if (step.norm() < 1e-15) break;
      }
    }
    if (!stepped) {
      a = BestA(m, b);
      b = BestB(m, a);
      const double next = Value(m, a, b);
      if (next - value < 1e-16 && next >= value) {
        value = next;
        break;
      }
      value = next;
    }
  }
  fit.theta_a = WrapAngle(a);
  fit.theta_b = WrapAngle(b);
  const Eigen::Matrix3d model = Eigen::AngleAxisd(fit.theta_a, axis_a).toRotationMatrix() * c *
                                Eigen::AngleAxisd(fit.theta_b, axis_b).toRotationMatrix();
  fit.residual_rad = RotationAngle(model.transpose() * d);
  return fit;
}

}  // namespace tonus::posture
