// Tests of the calibration fits: synthetic recovery through the model, closed forms of the
// thesis' problems, validation messages, and the shipped layout file.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "arm/planar_ik.hpp"
#include "core/csv.hpp"
#include "fitting/calibrate.hpp"
#include "stiffness/size_index.hpp"

namespace tonus::fitting {
namespace {

const int kUsed[] = {2, 3, 5, 6, 7, 10};
const double kLevels[] = {0.0, 0.25, 0.5, 0.75};

arm::JointMatrix RandomPd(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  arm::JointMatrix a;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) a(i, j) = n(rng);
  // [N m/rad]: tens, like a human shoulder/elbow at rest.
  return 8.0 * a * a.transpose() + 20.0 * arm::JointMatrix::Identity();
}

// Trials generated through the model itself (what the estimator would predict).
std::vector<FitTrial> Synthetic(const stiffness::ProposedModel& truth, int dims) {
  std::vector<FitTrial> trials;
  const PositionTable layout = ThesisLayout();
  for (int posture : kUsed)
    for (double level : kLevels) {
      FitTrial t;
      t.posture = posture;
      t.level = level;
      t.p = PFromLevel(level);
      t.coc = CocFromLevel(level);
      t.dims = dims;
      t.q = arm::SolvePlanarIk(truth.arm, layout.hand.at(posture).head<2>()).q;
      PreparePosture(truth, &t);
      t.k = PredictProposed(truth, t);
      trials.push_back(t);
    }
  return trials;
}

stiffness::ProposedModel Truth(std::mt19937_64& rng) {
  stiffness::ProposedModel m;
  m.arm = arm::ArmParameters::ThesisSubject();
  m.kbar_j = RandomPd(rng);
  m.size_index = {1.2, 1.5, 0.0};
  return m;
}

double RelativeError(const std::vector<FitTrial>& trials, const stiffness::ProposedModel& model) {
  double e2 = 0, n2 = 0;
  for (const auto& t : trials) {
    e2 += std::pow(BlockNorm(PredictProposed(model, t) - t.k, t.dims), 2);
    n2 += std::pow(BlockNorm(t.k, t.dims), 2);
  }
  return std::sqrt(e2 / n2);
}

void CheckCartesianRecovery(int dims, bool psd) {
  std::mt19937_64 rng(12345);
  const stiffness::ProposedModel truth = Truth(rng);
  const auto trials = Synthetic(truth, dims);
  std::vector<FitTrial> rest;
  for (const auto& t : trials)
    if (t.level == 0.0) rest.push_back(t);
  CartesianFitOptions o;
  o.ridge = 0.0;
  o.psd = psd;
  const CartesianFit fit = FitCartesian(trials, FitKbarJointSpace(rest).kbar, o);
  ASSERT_TRUE(fit.summary.usable) << fit.summary.brief;
  // The per-level gains are identified (c = 1 at rest fixes the scale of Kbar).
  for (const auto& g : fit.gains)
    EXPECT_NEAR(g.c, stiffness::SizeIndex(g.p, truth.size_index), 1e-4) << "level " << g.level;
  EXPECT_LT(fit.relative_error, 1e-5);
  // Kbar itself is not: only its projection on each trial's Jacobian row space is seen.
  for (const auto& t : trials) {
    const auto pt = t.pinv.leftCols(t.dims).transpose();  // dims x 7
    const Eigen::MatrixXd seen_fit = pt * fit.kbar * pt.transpose();
    const Eigen::MatrixXd seen_true = pt * truth.kbar_j * pt.transpose();
    EXPECT_LT((seen_fit - seen_true).norm() / seen_true.norm(), 1e-4) << "posture " << t.posture;
  }
  // The size index from the gains (eq. 4.17).
  std::vector<double> p, c;
  for (std::size_t k = 1; k < fit.gains.size(); ++k) {
    p.push_back(fit.gains[k].p);
    c.push_back(fit.gains[k].c);
  }
  const SizeIndexFit si = FitSizeIndex(p, c, 0.0);
  EXPECT_NEAR(si.params.c1, truth.size_index.c1, 1e-3);
  EXPECT_NEAR(si.params.c2, truth.size_index.c2, 1e-3);
  // And the calibrated model reproduces the trials.
  stiffness::ProposedModel model = truth;
  model.kbar_j = fit.kbar;
  model.size_index = si.params;
  EXPECT_LT(RelativeError(trials, model), 1e-4);
}

TEST(FittingRecovery, CartesianPlanarPsd) { CheckCartesianRecovery(2, true); }
TEST(FittingRecovery, CartesianPlanarGeneral) { CheckCartesianRecovery(2, false); }
TEST(FittingRecovery, CartesianFull3x3) { CheckCartesianRecovery(3, true); }

TEST(FittingRecovery, Eq44IsTheClampedMeanOfJointSpaceTargets) {
  std::mt19937_64 rng(7);
  const auto truth = Truth(rng);
  auto trials = Synthetic(truth, 2);
  std::vector<FitTrial> rest;
  for (const auto& t : trials)
    if (t.level == 0.0) rest.push_back(t);
  // Independent: the per-entry optimum of sum_i (x - a_i)^2 is the mean; diag bound clamps it.
  arm::JointMatrix mean = arm::JointMatrix::Zero();
  for (const auto& t : rest) {
    const auto j = t.j.topRows(2);
    mean += (j.transpose() * t.k.topLeftCorner(2, 2) * j + t.g) / static_cast<double>(rest.size());
  }
  for (int i = 0; i < 7; ++i) mean(i, i) = std::max(mean(i, i), 0.0);
  const KbarFit fit = FitKbarJointSpace(rest);
  EXPECT_LT((fit.kbar - mean).norm(), 1e-9 * mean.norm());
  EXPECT_EQ(fit.summary.termination, "CONVERGENCE");
  // eq. 4.11: c = <Kbar, sum A_i> / (n |Kbar|^2), clamped at 1.
  std::vector<FitTrial> mid;
  for (const auto& t : trials)
    if (t.level == 0.5) mid.push_back(t);
  double num = 0;
  for (const auto& t : mid) num += (fit.kbar.array() * JointSpaceTarget(t).array()).sum();
  const double c = std::max(1.0, num / (static_cast<double>(mid.size()) * fit.kbar.squaredNorm()));
  EXPECT_NEAR(FitLevelGain(fit.kbar, mid).c, c, 1e-9 * c);
}

TEST(FittingRecovery, ThesisEstimatorIsExactAtASinglePosture) {
  // With one posture, J^T K J + G averaged over one trial maps back to K exactly (J J+ = I).
  std::mt19937_64 rng(11);
  const auto truth = Truth(rng);
  std::vector<FitTrial> one;
  for (const auto& t : Synthetic(truth, 2))
    if (t.posture == 6 && t.level == 0.0) one.push_back(t);
  stiffness::ProposedModel model = truth;
  model.kbar_j = FitKbarJointSpace(one).kbar;
  model.size_index = {0, 0, 0};
  EXPECT_LT(RelativeError(one, model), 1e-9);
}

TEST(FittingRecovery, SizeIndexExactAndDegenerate) {
  const stiffness::SizeIndexParameters truth{0.8, 2.0, 0.1};
  std::vector<double> p{0.5, 1.0, 1.5, 2.0}, c;
  for (double x : p) c.push_back(stiffness::SizeIndex(x, truth));
  const SizeIndexFit fit = FitSizeIndex(p, c, 0.1);
  EXPECT_NEAR(fit.params.c1, 0.8, 1e-6);
  EXPECT_NEAR(fit.params.c2, 2.0, 1e-6);
  EXPECT_TRUE(fit.warnings.empty());
  // Linear points: the saturating form only fits in its c1 -> inf limit, which must be flagged.
  const SizeIndexFit linear = FitSizeIndex({0.5, 1.0, 1.5}, {1.25, 1.5, 1.75}, 0.0);
  ASSERT_FALSE(linear.warnings.empty());
  EXPECT_NE(linear.warnings[0].find("degenerate"), std::string::npos);
}

TEST(FittingPrevious, RefitRecoversCoefficients) {
  std::vector<FitTrial> trials;
  stiffness::PreviousMethodCoefficients truth = stiffness::PreviousMethodCoefficients::Thesis();
  const PositionTable layout = ThesisLayout();
  for (int posture = 0; posture < 12; ++posture)
    for (double level : kLevels) {
      FitTrial t;
      t.hand = layout.hand.at(posture);
      t.coc = CocFromLevel(level);
      t.k = PredictPrevious(truth, t);
      trials.push_back(t);
    }
  const auto fit = FitPrevious(trials, true);
  EXPECT_NEAR(fit.xx.p11, truth.xx.p11, 1e-6 * std::abs(truth.xx.p11));
  EXPECT_NEAR(fit.yy.m, truth.yy.m, 1e-8);
}

// --- Input validation names the row.

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kHeader = "posture,level,kxx,kxy,kyx,kyy\n";

std::string ErrorOf(const std::string& trials, const CalibrateOptions& options = {},
                    const PositionTable& positions = ThesisLayout()) {
  try {
    CalibrateInputs in;
    in.trials = ReadTrials(trials);
    in.positions = positions;
    Calibrate(in, options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(FittingValidation, NonFiniteNamesLine) {
  const auto path = WriteTemp("nan.csv", std::string(kHeader) + "5,0,400,900,160,1200\n5,0.5,nan,1,1,1\n");
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find("nan.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("kxx"), std::string::npos) << e;
}

TEST(FittingValidation, MissingLevelNamesPosture) {
  const auto path = WriteTemp("missing.csv", std::string(kHeader) +
                                                 "5,0,400,900,160,1200\n5,0.5,800,1300,170,1600\n"
                                                 "6,0,240,1300,-150,1800\n");
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find("missing.csv:4"), std::string::npos) << e;
  EXPECT_NE(e.find("posture 6 has no row at level 0.5"), std::string::npos) << e;
}

TEST(FittingValidation, UnreachableNamesLine) {
  PositionTable far = ThesisLayout();
  far.hand[6] = Eigen::Vector3d(-0.9, 0.3, 0.0);
  const auto path = WriteTemp("far.csv", std::string(kHeader) +
                                             "5,0,400,900,160,1200\n6,0,240,1300,-150,1800\n");
  const std::string e = ErrorOf(path, {}, far);
  EXPECT_NE(e.find("far.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("unreachable"), std::string::npos) << e;
}

TEST(FittingValidation, SingularNamesLine) {
  // Measured q at q_init, which is singular (joints 1 and 3 aligned: manipulability 0); the
  // planar IK itself keeps 0.05 rad of elbow flexion and cannot produce one.
  std::ostringstream text;
  text << "posture,level,kxx,kxy,kyx,kyy,q1,q2,q3,q4,q5,q6,q7\n";
  const arm::JointVector q_init = arm::InitialConfiguration();
  const arm::JointVector q_ok = arm::SolvePlanarIk(arm::ArmParameters::ThesisSubject(),
                                                   Eigen::Vector2d(-0.3, 0.3)).q;
  for (const auto& [posture, q] : {std::make_pair(6, q_ok), std::make_pair(9, q_init)}) {
    text << posture << ",0,400,900,160,1200";
    for (int j = 0; j < 7; ++j) text << ',' << core::FormatDouble(q[j]);
    text << "\n";
  }
  const auto path = WriteTemp("singular.csv", text.str());
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find("singular.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("singular"), std::string::npos) << e;
}

TEST(FittingValidation, DuplicatesErrorPolicyAndDrop) {
  const auto path = WriteTemp("dup.csv", std::string(kHeader) +
                                             "5,0,400,900,160,1200\n5,0.5,800,1300,170,1600\n"
                                             "6,0,400,900,160,1200\n6,0.5,900,1400,-100,2000\n"
                                             "7,0,580,1100,160,1380\n7,0.5,1200,1700,320,1790\n");
  CalibrateOptions o;
  o.duplicates = DuplicatePolicy::kError;
  const std::string e = ErrorOf(path, o);
  EXPECT_NE(e.find("dup.csv:2"), std::string::npos) << e;
  EXPECT_NE(e.find("dup.csv:4"), std::string::npos) << e;
  CalibrateInputs in;
  in.trials = ReadTrials(path);
  in.positions = ThesisLayout();
  o.duplicates = DuplicatePolicy::kKeep;
  EXPECT_EQ(Calibrate(in, o).report.trials.size(), 6u);
  o.duplicates = DuplicatePolicy::kDrop;
  const auto dropped = Calibrate(in, o);
  EXPECT_EQ(dropped.report.trials.size(), 4u);
}

TEST(FittingData, ThesisTableDuplicatesAreFound) {
  const TrialTable t = ReadTrials(std::string(TONUS_DATA_DIR) + "/thesis_table_4_1.csv");
  const auto groups = FindDuplicateMeasurements(t);
  ASSERT_EQ(groups.size(), 4u);  // P2/P3 at 25, 50, 75 %; P4/P5 at 0 %
  EXPECT_EQ(t.rows[groups[3][0]].posture, 4);
  EXPECT_EQ(t.rows[groups[3][1]].posture, 5);
}

TEST(FittingData, ShippedLayoutMatchesBuiltIn) {
  const PositionTable file =
      ReadPositions(std::string(TONUS_SOURCE_DIR) + "/deploy/data/thesis_positions.csv");
  const PositionTable built_in = ThesisLayout();
  ASSERT_EQ(file.hand.size(), built_in.hand.size());
  const auto arm = arm::ArmParameters::ThesisSubject();
  for (const auto& [posture, hand] : built_in.hand) {
    EXPECT_LT((file.hand.at(posture) - hand).norm(), 1e-12) << posture;
    // Reachable, 10 cm grid, anterior to the coronal plane.
    EXPECT_TRUE(arm::SolvePlanarIk(arm, hand.head<2>()).reachable) << posture;
    EXPECT_GT(hand.y(), 0.0);
  }
  EXPECT_NEAR((built_in.hand.at(5) - built_in.hand.at(6)).norm(), 0.1, 1e-12);
  EXPECT_NEAR((built_in.hand.at(6) - built_in.hand.at(7)).norm(), 0.1, 1e-12);
}

}  // namespace
}  // namespace tonus::fitting
