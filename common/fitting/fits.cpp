#include "fitting/fits.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "arm/gravity.hpp"
#include "stiffness/size_index.hpp"

namespace tonus::fitting {
namespace {

constexpr int kN = arm::kNumJoints;
constexpr int kEntries = kN * kN;
constexpr int kLowerEntries = kN * (kN + 1) / 2;

SolveSummary Summarise(const std::string& problem, const ceres::Solver::Summary& s) {
  SolveSummary out;
  out.problem = problem;
  out.termination = ceres::TerminationTypeToString(s.termination_type);
  out.iterations = static_cast<int>(s.iterations.size());
  out.initial_cost = s.initial_cost;
  out.final_cost = s.final_cost;
  out.usable = s.IsSolutionUsable();
  out.brief = s.BriefReport();
  return out;
}

ceres::Solver::Options SolverOptions(int max_iterations = 200) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.max_num_consecutive_invalid_steps = 20;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  return options;
}

// eq. 4.4 residual of one trial: Kbar - A_i, 49 entries.
struct KbarResidual {
  explicit KbarResidual(const arm::JointMatrix& a) : a_(a) {}
  template <typename T>
  bool operator()(const T* kbar, T* r) const {
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) r[i * kN + j] = kbar[i * kN + j] - T(a_(i, j));
    return true;
  }
  arm::JointMatrix a_;
};

// eq. 4.11 residual of one trial: c Kbar - A_i.
struct GainResidual {
  GainResidual(const arm::JointMatrix& kbar, const arm::JointMatrix& a) : kbar_(kbar), a_(a) {}
  template <typename T>
  bool operator()(const T* c, T* r) const {
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) r[i * kN + j] = c[0] * T(kbar_(i, j)) - T(a_(i, j));
    return true;
  }
  arm::JointMatrix kbar_, a_;
};

// eq. 4.17 residual of one point: c(p) - c_m with the spec §2.6 form.
struct SizeIndexResidual {
  SizeIndexResidual(double p, double c) : p_(p), c_(c) {}
  template <typename T>
  bool operator()(const T* c1, const T* c2, const T* p0, T* r) const {
    using std::tanh;
    const T dp = T(p_) - p0[0];
    const T value = dp < T(0.0) ? T(1.0) : T(1.0) + c1[0] * tanh(c2[0] * dp / T(2.0));
    r[0] = value - T(c_);
    return true;
  }
  double p_, c_;
};

// General (not necessarily symmetric) Kbar: 49 row-major entries.
template <typename T>
void KbarFromGeneral(const T* x, Eigen::Matrix<T, kN, kN>* kbar) {
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) (*kbar)(i, j) = x[i * kN + j];
}

template <typename T>
void KbarFromLower(const T* l, Eigen::Matrix<T, kN, kN>* kbar) {
  Eigen::Matrix<T, kN, kN> lower = Eigen::Matrix<T, kN, kN>::Zero();
  int k = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j <= i; ++j) lower(i, j) = l[k++];
  *kbar = lower * lower.transpose();
}

// Cartesian residual of one trial: [P^T (c L L^T - G) P]_block - K, P = J+ (7x3).
template <int Dims, bool Psd>
struct CartesianResidual {
  explicit CartesianResidual(const FitTrial& t) : pinv_(t.pinv), g_(t.g), k_(t.k) {}
  template <typename T>
  bool operator()(const T* l, const T* c, T* r) const {
    Eigen::Matrix<T, kN, kN> kbar;
    if (Psd)
      KbarFromLower(l, &kbar);
    else
      KbarFromGeneral(l, &kbar);
    const Eigen::Matrix<T, kN, kN> m = c[0] * kbar - g_.cast<T>();
    const Eigen::Matrix<T, 3, 3> k = pinv_.transpose().cast<T>() * m * pinv_.cast<T>();
    for (int i = 0; i < Dims; ++i)
      for (int j = 0; j < Dims; ++j) r[i * Dims + j] = k(i, j) - T(k_(i, j));
    return true;
  }
  Eigen::Matrix<double, kN, 3> pinv_;
  arm::JointMatrix g_;
  Eigen::Matrix3d k_;
};

template <bool Psd>
struct RidgeResidual {
  explicit RidgeResidual(double weight) : w_(weight) {}
  template <typename T>
  bool operator()(const T* l, T* r) const {
    Eigen::Matrix<T, kN, kN> kbar;
    if (Psd)
      KbarFromLower(l, &kbar);
    else
      KbarFromGeneral(l, &kbar);
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) r[i * kN + j] = T(w_) * kbar(i, j);
    return true;
  }
  double w_;
};

}  // namespace

void PreparePosture(const stiffness::ProposedModel& model, FitTrial* t) {
  arm::ArmFrames frames;
  arm::ForwardKinematics(model.arm, t->q, &frames);
  const arm::BodyPoint point = arm::EndpointPoint(frames, model.options.endpoint);
  t->hand = point.position;
  arm::PointJacobian(frames, point, &t->j);
  t->g = arm::GravityStiffness(model.arm, frames, Eigen::Vector3d::Zero(), model.options.endpoint);
  stiffness::DampedPseudoInverse<3>(t->j, model.options.min_manipulability,
                                    model.options.max_damping, &t->pinv, &t->manipulability);
}

arm::JointMatrix JointSpaceTarget(const FitTrial& t) {
  const auto j = t.j.topRows(t.dims);
  return j.transpose() * t.k.topLeftCorner(t.dims, t.dims) * j + t.g;
}

double BlockNorm(const Eigen::Matrix3d& m, int dims) {
  return m.topLeftCorner(dims, dims).norm();
}

KbarFit FitKbarJointSpace(const std::vector<FitTrial>& trials) {
  if (trials.empty()) throw std::invalid_argument("eq. 4.4: no minimum-activity trials to fit");
  KbarFit fit;
  arm::JointMatrix mean = arm::JointMatrix::Zero();
  double target_norm2 = 0.0;
  for (const auto& t : trials) {
    mean += JointSpaceTarget(t);
    target_norm2 += JointSpaceTarget(t).squaredNorm();
  }
  mean /= static_cast<double>(trials.size());
  // Row-major parameter block; start from the unconstrained optimum with the diagonal clipped.
  double x[kEntries];
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) x[i * kN + j] = i == j ? std::max(mean(i, j), 0.0) : mean(i, j);
  ceres::Problem problem;
  for (const auto& t : trials)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<KbarResidual, kEntries, kEntries>(
            new KbarResidual(JointSpaceTarget(t))),
        nullptr, x);
  for (int i = 0; i < kN; ++i) problem.SetParameterLowerBound(x, i * kN + i, 0.0);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(), &problem, &summary);
  fit.summary = Summarise("kbar_j (eq. 4.4)", summary);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) fit.kbar(i, j) = x[i * kN + j];
  for (int i = 0; i < kN; ++i) fit.active_bounds += (fit.kbar(i, i) <= 1e-12) ? 1 : 0;
  double res2 = 0.0;
  for (const auto& t : trials) res2 += (fit.kbar - JointSpaceTarget(t)).squaredNorm();
  fit.relative_residual = target_norm2 > 0 ? std::sqrt(res2 / target_norm2) : 0.0;
  return fit;
}

LevelGain FitLevelGain(const arm::JointMatrix& kbar, const std::vector<FitTrial>& trials) {
  if (trials.empty()) throw std::invalid_argument("eq. 4.11: no trials at this level");
  LevelGain gain;
  gain.level = trials.front().level;
  gain.trials = static_cast<int>(trials.size());
  double num = 0.0, target_norm2 = 0.0;
  for (const auto& t : trials) {
    gain.p += t.p / static_cast<double>(trials.size());
    gain.coc += t.coc / static_cast<double>(trials.size());
    num += (kbar.array() * JointSpaceTarget(t).array()).sum();
    target_norm2 += JointSpaceTarget(t).squaredNorm();
  }
  const double kbar2 = kbar.squaredNorm();
  double c = kbar2 > 0 ? std::max(1.0, num / (static_cast<double>(trials.size()) * kbar2)) : 1.0;
  ceres::Problem problem;
  for (const auto& t : trials)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GainResidual, kEntries, 1>(
                                 new GainResidual(kbar, JointSpaceTarget(t))),
                             nullptr, &c);
  problem.SetParameterLowerBound(&c, 0, 1.0);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(), &problem, &summary);
  std::ostringstream name;
  name << "c(level " << gain.level << ") (eq. 4.11)";
  gain.summary = Summarise(name.str(), summary);
  gain.c = c;
  gain.at_bound = c <= 1.0 + 1e-9;
  double res2 = 0.0;
  for (const auto& t : trials) res2 += (c * kbar - JointSpaceTarget(t)).squaredNorm();
  gain.relative_residual = target_norm2 > 0 ? std::sqrt(res2 / target_norm2) : 0.0;
  return gain;
}

SizeIndexFit FitSizeIndex(const std::vector<double>& p, const std::vector<double>& c, double p0,
                          const SizeIndexFitOptions& options) {
  if (p.size() != c.size() || p.empty())
    throw std::invalid_argument("eq. 4.17: need matching, non-empty p and c lists");
  SizeIndexFit fit;
  // Start: c1 a bit above the largest gain, c2 so that the largest p reaches ~76 % of c1.
  double c_max = 1.0, p_max = p0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    c_max = std::max(c_max, c[i]);
    p_max = std::max(p_max, p[i]);
  }
  double c1 = std::max(1.3 * (c_max - 1.0), 1e-3);
  double c2 = p_max > p0 ? 2.0 / (p_max - p0) : 1.0;
  double pp0 = p0;
  ceres::Problem problem;
  for (std::size_t i = 0; i < p.size(); ++i)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SizeIndexResidual, 1, 1, 1, 1>(
            new SizeIndexResidual(p[i], c[i])),
        nullptr, &c1, &c2, &pp0);
  problem.SetParameterLowerBound(&c1, 0, 0.0);
  problem.SetParameterUpperBound(&c1, 0, options.c1_max);
  problem.SetParameterLowerBound(&c2, 0, 0.0);
  problem.SetParameterUpperBound(&c2, 0, options.c2_max);
  if (!options.fit_p0) problem.SetParameterBlockConstant(&pp0);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(500), &problem, &summary);
  fit.summary = Summarise("c1, c2 (eq. 4.17)", summary);
  fit.params.c1 = c1;
  fit.params.c2 = c2;
  fit.params.p0 = pp0;
  double res2 = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    res2 += std::pow(stiffness::SizeIndex(p[i], fit.params) - c[i], 2);
  fit.rms = std::sqrt(res2 / static_cast<double>(p.size()));
  std::ostringstream w;
  if (c1 >= 0.999 * options.c1_max || (c2 * (p_max - pp0) / 2.0 < 0.1 && c1 > 10.0 * (c_max - 1.0))) {
    w << "degenerate c(p) fit: c1 = " << c1 << " at/near its bound with c2 = " << c2
      << " (c1*c2/2 = " << c1 * c2 / 2 << " per unit p): the (p, c) points are linear or convex, "
      << "the saturating form only fits them in its linear limit";
    fit.warnings.push_back(w.str());
    w.str("");
  }
  if (c2 >= 0.999 * options.c2_max) {
    w << "degenerate c(p) fit: c2 = " << c2 << " at its bound (a step in p)";
    fit.warnings.push_back(w.str());
    w.str("");
  }
  if (c1 <= 1e-9 || c2 <= 1e-9) {
    w << "c(p) fit is flat (c1 = " << c1 << ", c2 = " << c2 << "): c stays 1 at every level";
    fit.warnings.push_back(w.str());
    w.str("");
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    if (c[i] <= 1.0 + 1e-9 && p[i] > pp0) {
      w << "c = 1 (its bound) at p = " << p[i] << ": that level adds no stiffness";
      fit.warnings.push_back(w.str());
      w.str("");
    }
  return fit;
}

CartesianFit FitCartesian(const std::vector<FitTrial>& trials, const arm::JointMatrix& kbar_start,
                          const CartesianFitOptions& options) {
  if (trials.empty()) throw std::invalid_argument("Cartesian fit: no trials");
  // Seed: the symmetric part of the start, eigenvalues floored so that L is well defined.
  Eigen::SelfAdjointEigenSolver<arm::JointMatrix> eig(0.5 * (kbar_start + kbar_start.transpose()));
  Eigen::Matrix<double, kN, 1> ev = eig.eigenvalues();
  const double floor = std::max(1e-3 * ev.cwiseAbs().maxCoeff(), 1e-3);
  for (int i = 0; i < kN; ++i) ev[i] = std::max(ev[i], floor);
  const arm::JointMatrix seed = eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose();
  const arm::JointMatrix l0 = seed.llt().matrixL();
  double l[kEntries];  // PSD: the 28 lower-triangular entries of L; general: Kbar row-major
  if (options.psd) {
    int k = 0;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j <= i; ++j) l[k++] = l0(i, j);
  } else {
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) l[i * kN + j] = kbar_start(i, j);
  }
  std::map<double, std::size_t> level_index;
  for (const auto& t : trials) level_index[t.level] = 0;
  std::vector<double> c(level_index.size(), 1.0);
  {
    std::size_t k = 0;
    for (auto& [level, index] : level_index) index = k++;
  }
  ceres::Problem problem;
  for (const auto& t : trials) {
    double* ci = &c[level_index[t.level]];
    ceres::CostFunction* cost = nullptr;
    if (options.psd)
      cost = t.dims == 2 ? static_cast<ceres::CostFunction*>(
                               new ceres::AutoDiffCostFunction<CartesianResidual<2, true>, 4,
                                                               kLowerEntries, 1>(
                                   new CartesianResidual<2, true>(t)))
                         : new ceres::AutoDiffCostFunction<CartesianResidual<3, true>, 9,
                                                           kLowerEntries, 1>(
                               new CartesianResidual<3, true>(t));
    else
      cost = t.dims == 2 ? static_cast<ceres::CostFunction*>(
                               new ceres::AutoDiffCostFunction<CartesianResidual<2, false>, 4,
                                                               kEntries, 1>(
                                   new CartesianResidual<2, false>(t)))
                         : new ceres::AutoDiffCostFunction<CartesianResidual<3, false>, 9,
                                                           kEntries, 1>(
                               new CartesianResidual<3, false>(t));
    problem.AddResidualBlock(cost, nullptr, l, ci);
  }
  if (options.ridge > 0) {
    ceres::CostFunction* ridge =
        options.psd ? static_cast<ceres::CostFunction*>(
                          new ceres::AutoDiffCostFunction<RidgeResidual<true>, kEntries,
                                                          kLowerEntries>(
                              new RidgeResidual<true>(std::sqrt(options.ridge))))
                    : new ceres::AutoDiffCostFunction<RidgeResidual<false>, kEntries, kEntries>(
                          new RidgeResidual<false>(std::sqrt(options.ridge)));
    problem.AddResidualBlock(ridge, nullptr, l);
  }
  if (!options.psd)
    for (int i = 0; i < kN; ++i) problem.SetParameterLowerBound(l, i * kN + i, 0.0);
  problem.SetParameterBlockConstant(&c[0]);  // c = 1 at the minimum level (defines Kbar's scale)
  for (std::size_t k = 1; k < c.size(); ++k) {
    c[k] = 1.5;
    problem.SetParameterLowerBound(&c[k], 0, 1.0);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(options.max_iterations), &problem, &summary);
  CartesianFit fit;
  fit.summary = Summarise(options.psd ? "kbar_j (PSD) + c(m), Cartesian"
                                      : "kbar_j (general) + c(m), Cartesian",
                          summary);
  if (options.psd)
    KbarFromLower(l, &fit.kbar);
  else
    KbarFromGeneral(l, &fit.kbar);
  for (const auto& [level, index] : level_index) {
    LevelGain g;
    g.level = level;
    g.c = c[index];
    g.at_bound = index > 0 && c[index] <= 1.0 + 1e-9;
    for (const auto& t : trials)
      if (t.level == level) {
        g.p += t.p;
        g.coc += t.coc;
        ++g.trials;
      }
    g.p /= g.trials;
    g.coc /= g.trials;
    g.summary = fit.summary;
    fit.gains.push_back(g);
  }
  double err2 = 0.0, norm2 = 0.0;
  for (const auto& t : trials) {
    const double ci = c[level_index[t.level]];
    const Eigen::Matrix3d k = t.pinv.transpose() * (ci * fit.kbar - t.g) * t.pinv;
    err2 += std::pow(BlockNorm(k - t.k, t.dims), 2);
    norm2 += std::pow(BlockNorm(t.k, t.dims), 2);
  }
  fit.relative_error = std::sqrt(err2 / norm2);
  for (auto& g : fit.gains) {
    double e2 = 0.0, n2 = 0.0;
    for (const auto& t : trials)
      if (t.level == g.level) {
        const Eigen::Matrix3d k = t.pinv.transpose() * (g.c * fit.kbar - t.g) * t.pinv;
        e2 += std::pow(BlockNorm(k - t.k, t.dims), 2);
        n2 += std::pow(BlockNorm(t.k, t.dims), 2);
      }
    g.relative_residual = std::sqrt(e2 / n2);  // Cartesian, not joint space, for this fit
  }
  return fit;
}

Eigen::Matrix3d PredictProposed(const stiffness::ProposedModel& model, const FitTrial& trial) {
  stiffness::ProposedWorkspace ws;
  stiffness::StiffnessEstimate est;
  stiffness::StiffnessInput in;
  in.q = trial.q;
  in.p = trial.p;
  stiffness::EstimateProposed(model, in, &ws, &est);
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  out.topLeftCorner(trial.dims, trial.dims) = est.k.topLeftCorner(trial.dims, trial.dims);
  return out;
}

Eigen::Matrix3d PredictPrevious(const stiffness::PreviousMethodCoefficients& coefficients,
                                const FitTrial& trial) {
  return stiffness::EstimatePrevious(coefficients, trial.hand.head<2>(), trial.coc);
}

stiffness::PreviousMethodCoefficients FitPrevious(const std::vector<FitTrial>& trials,
                                                  bool quadratic) {
  if (trials.empty()) throw std::invalid_argument("previous-method refit: no trials");
  const int n = static_cast<int>(trials.size());
  const int cols = quadratic ? 7 : 4;
  Eigen::MatrixXd a(n, cols);
  Eigen::VectorXd bx(n), by(n);
  for (int i = 0; i < n; ++i) {
    const double x = trials[i].hand.x(), y = trials[i].hand.y();
    if (quadratic)
      a.row(i) << 1, x, y, x * x, x * y, y * y, trials[i].coc;
    else
      a.row(i) << 1, x, y, trials[i].coc;
    bx[i] = trials[i].k(0, 0);
    by[i] = trials[i].k(1, 1);
  }
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(a);
  const Eigen::VectorXd sx = cod.solve(bx), sy = cod.solve(by);
  stiffness::PreviousMethodCoefficients out;
  auto fill = [&](const Eigen::VectorXd& s, stiffness::PreviousMethodAxis* axis) {
    axis->p00 = s[0];
    axis->p10 = s[1];
    axis->p01 = s[2];
    if (quadratic) {
      axis->p20 = s[3];
      axis->p11 = s[4];
      axis->p02 = s[5];
      axis->m = s[6];
    } else {
      axis->m = s[3];
    }
  };
  fill(sx, &out.xx);
  fill(sy, &out.yy);
  return out;
}

}  // namespace tonus::fitting
