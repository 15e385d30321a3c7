// A new subject end to end through the `tonus` tool (issue 14, docs/subject.md):
//   subject init (measured lengths) -> mvc on a synthesised calibration session with the band
//   turned by 2 pods -> for 6 postures x 4 levels: perturb (the synthetic arm whose K is the
//   known model's) + identify --trials -> calibrate --subject.
// Checked against the known answers: the arm written, the channels moved by 2 pods, every
// identified K within 5 % of the truth, the calibration keeps the subject's arm, subject: and
// emg:, and its estimates at the trial postures are closer to the truth than the thesis
// subject's calibration (the figures are printed; eq. 4.4 does not recover Kbar_J exactly
// across postures, docs/calibration.md "Synthetic recovery").
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "arm/planar_ik.hpp"
#include "calibration/calibration_file.hpp"
#include "core/csv.hpp"
#include "fitting/trials.hpp"
#include "stiffness/proposed_model.hpp"

namespace tonus {
namespace {

namespace fs = std::filesystem;

std::string Bin(const std::string& name) { return std::string(TONUS_BIN_DIR) + "/" + name; }
std::string Source(const std::string& path) { return std::string(TONUS_SOURCE_DIR) + "/" + path; }

class SubjectChain : public ::testing::Test {
 protected:
  fs::path dir_ =
      fs::path(::testing::TempDir()) / ("tonus_subject_chain_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  // Runs a command; returns its exit code, output in *out.
  int Run(const std::string& command, std::string* out = nullptr) const {
    const std::string log = P("run.log");
    const int status = std::system((command + " >" + log + " 2>&1").c_str());
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    if (out) *out = s.str();
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (code != 0 && !out) ADD_FAILURE() << command << "\n" << s.str();
    return code;
  }
};

std::string Row9(const Eigen::Matrix3d& k) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < 9; ++i) s << (i ? "," : "") << k(i / 3, i % 3);
  return s.str();
}

TEST_F(SubjectChain, InitMvcIdentifyCalibrate) {
  const std::string cal = P("subject.yaml");
  // 1. The arm: 1.80 m, 75 kg, upper arm and forearm measured.
  ASSERT_EQ(Run(Bin("tonus") +
                " subject init --height 1.80 --mass 75 --upper-arm-length 0.33 "
                "--forearm-length 0.27 --output " +
                cal),
            0);
  std::string out;
  EXPECT_NE(Run(Bin("tonus") + " subject init --height 1.80 --mass 75 --output " + cal, &out), 0);
  EXPECT_NE(out.find("exists"), std::string::npos) << out;
  EXPECT_NE(
      Run(Bin("tonus") + " subject init --height 180 --mass 75 --output " + P("x.yaml"), &out), 0);
  EXPECT_NE(out.find("--height 180 m is outside [1, 2.5] m"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(P("x.yaml")));
  const auto init = calibration::LoadCalibration(cal);
  EXPECT_EQ(init.model.arm.upper_arm_length, 0.33);
  EXPECT_EQ(init.model.arm.forearm_length, 0.27);
  EXPECT_NEAR(init.model.arm.hand_length, 0.054 * 1.80, 1e-12);  // not measured: spec §2.2
  EXPECT_NEAR(init.model.arm.upper_arm_mass, 0.028 * 75, 1e-12);
  EXPECT_NEAR(init.model.arm.upper_arm_com, 0.436 * 0.33, 1e-12);
  ASSERT_TRUE(init.subject.has_value());
  EXPECT_EQ(init.subject->measured,
            (std::vector<std::string>{"upper_arm_length", "forearm_length"}));

  // 2. EMG: a calibration session with the band turned by 2 pods (channels 7/0 -> 1/2).
  ASSERT_EQ(Run(Bin("tonus") + " synthesize --output " + P("session") +
                " --repetitions 1 --emg-pod-shift 2 --height 1.80 --body-mass 75"),
            0);
  ASSERT_EQ(Run(Bin("tonus") + " mvc " + P("session") + " --calibration " + cal, &out), 0) << out;
  std::printf("%s", out.c_str());
  const auto with_emg = calibration::LoadCalibration(cal);
  ASSERT_TRUE(with_emg.emg.has_value());
  EXPECT_EQ(with_emg.emg->biceps_channel, 1);
  EXPECT_EQ(with_emg.emg->triceps_channel, 2);
  EXPECT_EQ(with_emg.model.arm.upper_arm_length, 0.33);  // the arm untouched

  // 3. Trials: the known model (subject's arm, a seeded PD Kbar_J, c1 = 1.2, c2 = 1.5) at the
  // thesis layout's used postures, perturbed and identified.
  stiffness::ProposedModel truth;
  truth.arm = init.model.arm;
  std::mt19937_64 rng(14);
  std::normal_distribution<double> n01(0.0, 1.0);
  arm::JointMatrix a;
  for (int i = 0; i < 49; ++i) a(i) = n01(rng);
  truth.kbar_j = 4.0 * a * a.transpose() + 40.0 * arm::JointMatrix::Identity();
  truth.size_index = {1.2, 1.5, 0.0};
  const auto layout = fitting::ThesisLayout();
  const std::string trials = P("trials.csv");
  std::vector<std::pair<int, double>> done;
  std::vector<Eigen::Matrix3d> true_k;
  std::vector<arm::JointVector> qs;
  double worst = 0.0;
  for (int posture : {2, 3, 5, 6, 7, 10}) {
    const Eigen::Vector3d hand = layout.hand.at(posture);
    const auto ik = arm::SolvePlanarIk(truth.arm, hand.head<2>());
    ASSERT_TRUE(ik.reachable) << ik.reason;
    for (double level : {0.0, 0.25, 0.5, 0.75}) {
      stiffness::StiffnessInput in;
      in.q = ik.q;
      in.p = 2.0 * level;
      stiffness::StiffnessEstimate est;
      stiffness::ProposedWorkspace ws;
      stiffness::EstimateProposed(truth, in, &ws, &est);
      ASSERT_TRUE(est.valid) << est.reason;
      const Eigen::Matrix3d k = est.k;
      ASSERT_GT(k.diagonal().minCoeff(), 0.0) << posture << " " << level << "\n" << k;
      const std::string pert = P("pert.csv");
      ASSERT_EQ(Run(Bin("tonus") + " perturb --output " + pert + " --rate 200 --duration 40 " +
                    "--mass 1.5,1.5,1.5 --damping 20,20,20 --stiffness " + Row9(k)),
                0);
      ASSERT_EQ(Run(Bin("tonus") + " identify --perturbation " + pert + " --output " +
                    P("imp.yaml") + " --trials " + trials + " --posture " +
                    std::to_string(posture) + " --level " + std::to_string(level)),
                0);
      true_k.push_back(k);
      qs.push_back(ik.q);
      done.push_back({posture, level});
    }
  }
  const auto table = fitting::ReadTrials(trials);
  ASSERT_EQ(table.rows.size(), done.size());
  EXPECT_EQ(table.dims, 3);
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    EXPECT_EQ(table.rows[i].posture, done[i].first);
    EXPECT_DOUBLE_EQ(table.rows[i].level, done[i].second);
    const double e = (table.rows[i].k - true_k[i]).norm() / true_k[i].norm();
    worst = std::max(worst, e);
    EXPECT_LT(e, 0.05) << "trial " << i << "\n" << table.rows[i].k << "\nvs\n" << true_k[i];
  }
  std::printf("identified K: worst relative error %.4f over %zu trials\n", worst, done.size());

  // 4. Fit the subject: its arm, its subject: and emg: kept, same file.
  ASSERT_EQ(Run(Bin("tonus") + " calibrate --quiet --subject " + cal + " --trials " + trials +
                " --positions " + Source("deploy/data/thesis_positions.csv") + " --output " + cal),
            0);
  const auto fitted = calibration::LoadCalibration(cal);
  EXPECT_EQ(fitted.model.arm.upper_arm_length, 0.33);
  ASSERT_TRUE(fitted.emg.has_value() && fitted.subject.has_value());
  EXPECT_EQ(fitted.emg->biceps_channel, 1);
  EXPECT_EQ(fitted.subject->height, 1.80);
  EXPECT_NE(fitted.model.kbar_j, init.model.kbar_j);  // no longer the thesis subject's
  auto error_of = [&](const stiffness::ProposedModel& model) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      stiffness::StiffnessInput in;
      in.q = qs[i];
      in.p = 2.0 * done[i].second;
      stiffness::StiffnessEstimate est;
      stiffness::ProposedWorkspace ws;
      stiffness::EstimateProposed(model, in, &ws, &est);
      num += (est.k - true_k[i]).squaredNorm();
      den += true_k[i].squaredNorm();
    }
    return std::sqrt(num / den);
  };
  stiffness::ProposedModel thesis_on_subject = init.model;  // thesis Kbar_J, subject's arm
  const double fitted_error = error_of(fitted.model), thesis_error = error_of(thesis_on_subject);
  std::printf("estimates vs truth at the trials: subject's calibration %.4f, thesis Kbar_J %.4f\n",
              fitted_error, thesis_error);
  EXPECT_LT(fitted_error, 0.05);  // the bar (measured 0.017)
  EXPECT_LT(fitted_error, thesis_error);
  // The estimator loads the file (tonus estimate, the stiffness service's library).
  {
    std::ofstream in(P("in.csv"));
    in << "t,q1,q2,q3,q4,q5,q6,q7,p\n0";
    for (int j = 0; j < 7; ++j) in << "," << qs[0][j];
    in << ",0.5\n";
  }
  EXPECT_EQ(Run(Bin("tonus") + " estimate --calibration " + cal + " --input " + P("in.csv") +
                " --output " + P("out.csv")),
            0);
}

}  // namespace
}  // namespace tonus
